// hss::data::Generate: makes every mesh of the project (DefaultCatalog) into a
// directory, one .vtu file an object, plus DIR/manifest.json.
//
// Usage:
//   hss::data::Options options;
//   options.OutDir = "out";
//   hss::data::Result r = hss::data::Generate(options);
//   if (!r.Ok) { std::cerr << r.Error; }
//
// Deterministic: files are written with vtkXMLUnstructuredGridWriter in raw
// binary appended mode without compression, vtkSMPTools runs sequentially
// while generating, and TetGen is deterministic; two runs give identical
// bytes. Cached: a mesh whose file exists, whose bytes match the hash kept in
// the manifest and whose settings hash (generator version + settings + the
// hashes of its input meshes) is unchanged is not made again. Every mesh is
// checked: a mesh with inverted or zero-volume tets, or off its target size,
// is an error.
//
// Clinical meshes come from the label image liver.inr.gz of Debian's
// libcgal-demo package (its data.tar.gz is unpacked into DIR/cache).
#ifndef hssData_h
#define hssData_h

#include <cstdint>
#include <iosfwd>
#include <map>
#include <string>
#include <vector>

namespace hss::data
{
/// Version of the generators, part of every settings hash: bump it whenever a
/// generator changes what it makes, so caches are re-made.
constexpr const char* GeneratorVersion = "hss-data-2";

struct Options
{
  std::string OutDir;
  /// The tarball holding data/images/liver.inr.gz.
  std::string CGALData = "/usr/share/doc/libcgal-dev/data.tar.gz";
  /// A label image to use instead of the tarball's (e.g. an unpacked copy).
  std::string LabelImage;
  bool Clinical = true;        ///< false: synthetic meshes only
  bool Force = false;          ///< ignore the cache
  std::ostream* Log = nullptr; ///< progress lines, or nullptr
};

struct MeshResult
{
  std::string Name;
  std::string File; ///< relative to OutDir
  std::int64_t Points = 0;
  std::int64_t Tets = 0;
  double MinDihedralDeg = 0;
  double MaxDihedralDeg = 0;
  std::int64_t Inverted = 0;
  std::int64_t Degenerate = 0;
  bool Cached = false;
  double Seconds = 0; ///< time to make it (0 when cached)
};

struct Result
{
  bool Ok = false;
  std::string Error;
  std::string ManifestPath;
  std::vector<MeshResult> Meshes;
  std::map<std::string, std::vector<std::string>> Scenes; ///< scene -> mesh names
  double Seconds = 0;
};

Result Generate(const Options& options);

/// 64-bit FNV-1a hash of bytes, as 16 hex digits.
std::string HashBytes(const std::string& bytes);
}

#endif
