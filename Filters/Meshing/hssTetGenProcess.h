// Internal to HSS::FiltersMeshing: TetGen runs, in this process or in a
// child process (the helper executable hss-tetgen) whose crash, exit() or
// time-out becomes an error message. Used by vtkHSSTetGenMesher and
// vtkHSSLabelSurface.
#ifndef hssTetGenProcess_h
#define hssTetGenProcess_h

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace hss::meshing::detail
{
/// A closed triangle surface: xyz triples and 0-based point ids.
struct Surface
{
  std::vector<double> Points;
  std::vector<std::array<int, 3>> Triangles;
  /// Optional: the edge length wanted at each point (TetGen's sizing
  /// function at the input points, used with the "m" switch).
  std::vector<double> Sizes;
};

struct TetGenRequest
{
  std::string Switches;           ///< e.g. "pzq2Q"; its numbers are overridden below
  double MaxVolume = 0.0;         ///< > 0: exact "a" bound
  double Ratio = 0.0;             ///< > 0: exact "q" radius-edge bound
  double MinDihedral = 0.0;       ///< > 0: exact "q/" angle bound
  bool CheckIntersections = true; ///< run "dQz" first and stop if faces intersect
  bool Mesh = true;               ///< false: only the intersection check
};

/// What a TetGen run gives back.
struct TetGenResult
{
  enum Status : std::int32_t
  {
    Ok = 0,
    Intersecting = 1,     ///< the "d" check found intersecting faces
    TetGenError = 2,      ///< TetGen threw an error code
    UnknownException = 3, ///< TetGen threw something else
    Empty = 4             ///< TetGen returned no tetrahedra
  };
  std::int32_t StatusCode = Ok;
  std::int32_t TetGenCode = 0;
  std::int64_t IntersectingFaces = 0;
  std::vector<double> Points;
  std::vector<std::int32_t> Tets;
};

/// Words for TetGen's error codes (1 out of memory, 3 self-intersection, ...).
const char* TetGenCodeText(int code);

/// Runs TetGen here; TetGen's exceptions are caught, its crashes are not.
TetGenResult RunTetGen(const Surface& s, const TetGenRequest& request);

/// Runs TetGen in a child process: the helper executable hss-tetgen, started
/// with posix_spawn (no fork of this process: safe in threaded and MPI
/// hosts such as ParaView). On a crash, exit(), time-out (timeLimit > 0
/// seconds) or broken result, `err` names it; else `err` is empty.
/// `progress` (may be empty) is called about every 0.2 s with the elapsed time.
TetGenResult RunTetGenInChild(const Surface& s, const TetGenRequest& request, double timeLimit,
  const std::function<void(double)>& progress, std::string& err);

/// The helper's path: $HSS_TETGEN_HELPER, else hss-tetgen in ../libexec,
/// ../bin or the directory of this library, else the build tree's. Empty if
/// none is executable; `searched` lists the paths tried.
std::string FindTetGenHelper(std::string& searched);

/// The helper's whole work (hss-tetgen's main): reads a request from
/// requestFd, runs RunTetGen, writes the result to resultFd. Returns the
/// exit code (2: a bad request, named on stderr).
int RunTetGenHelper(int requestFd, int resultFd);
}

#endif
