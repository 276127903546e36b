// Where the app's meshes come from: the directory `hss data --out DIR` fills
// (manifest.json + one .vtu per mesh). By default <bindir>/../Data, made on
// demand by running the sibling `hss data --out` when its manifest is missing.
#ifndef hssAppData_h
#define hssAppData_h

#include "vtkSmartPointer.h"

#include <map>
#include <string>
#include <vector>

class vtkUnstructuredGrid;

namespace hss::app
{
/// Directory of the running executable (from /proc/self/exe).
std::string ExecutableDir();

/// Returns the data directory to use: `dir` if given, else <bindir>/../Data.
/// If it has no manifest.json, runs `<bindir>/hss data --out DIR` (its output
/// goes to stderr). False with a message when that fails.
bool EnsureDataDir(const std::string& dir, std::string& resolved, std::string& error);

struct SceneMeshes
{
  std::vector<std::string> Names;
  std::vector<vtkSmartPointer<vtkUnstructuredGrid>> Grids;
  std::map<std::string, std::string> ManifestInfo; ///< e.g. "tool.anchor_normal" -> "x y z"
};

/// Reads the meshes of `scene` (e.g. "training") listed in DIR/manifest.json.
bool LoadManifestScene(
  const std::string& dir, const std::string& scene, SceneMeshes& out, std::string& error);
} // namespace hss::app

#endif
