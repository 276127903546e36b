// Scoring "excise the tumour with a margin": a plain C++ kernel (no VTK
// pipeline, no Qt), fed the meshes as they are (after cuts) and the
// instrument's motion. Every metric is defined in docs/training.md.
//
// The tumour is an organ mesh of its own, attached to the host organ (the
// kidney) by springs, as the scenes build it (Data/scenes/*.json, meshes.attach_to).
// That makes the two questions of the task exact: a cut face of the tumour's
// own mesh is a cut through tumour tissue (the breach), and the margin is the
// distance between two triangle sets (the host's cut faces and the tumour's
// surface), with no label boundary inside one mesh to reconstruct.
#ifndef hssExcisionScore_h
#define hssExcisionScore_h

#include "hssFiltersResponseModule.h" // export macro

#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <iosfwd>
#include <limits>
#include <string>
#include <vector>

namespace hss::cut
{
class TetCutter;
}

namespace hss::score
{
/// A tet mesh with its boundary (ids into Points), as the simulation has it.
struct OrganState
{
  std::vector<double> Points;                       ///< 3 per point, m (current)
  std::vector<std::int64_t> Tets;                   ///< 4 per tet
  std::vector<std::array<std::int64_t, 3>> Surface; ///< boundary triangles
  std::vector<std::uint8_t> SurfaceCut;             ///< 1 per triangle: a cut face (may be empty)
};

struct ExcisionInput
{
  OrganState Host;   ///< the kidney
  OrganState Tumour; ///< the tumour
  /// Host points held by the scene (the hilum): a host piece holding one
  /// is the kidney; every other piece has been cut free. Ids past its end
  /// (points made by cuts) are not held.
  std::vector<std::uint8_t> HostFixed;
  /// Host points the tumour is attached to (AttachedHostPoints).
  std::vector<std::int64_t> Attached;
  /// The tumour's centroid before the session (m), and how far it must move
  /// to count as lifted free (m).
  glm::dvec3 TumourRestCentroid{ 0.0 };
  std::int64_t TumourRestPoints = 0; ///< the centroid is of the first this many points
  double LiftDistance = 0.005;
  /// Host volume that cuts removed (cut.mode remove or cut.fragments
  /// remove: the loaded volume less the volume left), m^3; counted as healthy.
  double RemovedVolume = 0;
};

struct ExcisionGeometry
{
  bool Separated = false;    ///< no attached host point is in the kidney's piece
  double LiftedDistance = 0; ///< m, the tumour centroid from its rest
  bool Lifted = false;
  bool Done() const { return this->Separated && this->Lifted; }
  int Fragments = 0;                                       ///< host pieces holding no fixed point
  double HealthyRemoved = 0;                               ///< m^3, see docs/training.md
  double Margin = std::numeric_limits<double>::infinity(); ///< m; inf: no host cut
  /// m: the host's cut faces to the tumour's surface in the meshes given
  /// (Margin's value from MeasureExcision; the app's score replaces Margin
  /// by the edge's closest approach while cutting and keeps this).
  double MarginMeshes = std::numeric_limits<double>::infinity();
  int HostCutFaces = 0;
  bool Breached = false;
  double BreachArea = 0; ///< m^2
};

/// The host points the scene's attachment springs hold: hssSimulation
/// attaches each tumour point to its nearest host point when that is within
/// one mean edge of the host (`reach`).
HSSFILTERSRESPONSE_EXPORT std::vector<std::int64_t> AttachedHostPoints(
  const OrganState& host, const OrganState& tumour, double reach);

HSSFILTERSRESPONSE_EXPORT ExcisionGeometry MeasureExcision(const ExcisionInput& in);

/// The boundary triangles of a tet mesh (faces of one tet only), as the
/// tets list them.
HSSFILTERSRESPONSE_EXPORT std::vector<std::array<std::int64_t, 3>> BoundaryTriangles(
  const std::vector<std::int64_t>& tets);
/// Per surface triangle (local ids of the cutter's mesh): 1 when it is a
/// face the cutter marked as a cut face. All 0 without a cutter.
HSSFILTERSRESPONSE_EXPORT std::vector<std::uint8_t> CutSurfaceFlags(
  const hss::cut::TetCutter* cutter, const std::vector<std::array<std::int64_t, 3>>& surface);
/// Sum of |tet volumes| (m^3) and the mean edge length (m) of a mesh.
HSSFILTERSRESPONSE_EXPORT double MeshVolume(const OrganState& m);
HSSFILTERSRESPONSE_EXPORT double MeanEdge(const OrganState& m);

/// Exact distance between two triangles (0 when they meet).
HSSFILTERSRESPONSE_EXPORT double TriangleDistance(const glm::dvec3 a[3], const glm::dvec3 b[3]);
/// Whether p is inside one of the tets (barycentric coordinates >= -1e-12).
HSSFILTERSRESPONSE_EXPORT bool InsideTets(const OrganState& m, const glm::dvec3& p);

/// One instrument's motion, sampled per frame: its path length and economy
/// of motion (docs/training.md): the straight distance between the
/// positions where it started or stopped touching tissue (and the first and
/// last sample), over the path length; 1 for a straight path, smaller for
/// wandering; 1 for no motion.
class MotionTrack
{
public:
  void Reset() { *this = MotionTrack(); }
  /// Non-finite positions are skipped.
  void Add(const glm::dvec3& position, bool touching);
  double PathLength() const { return this->Path; }
  double Economy() const;
  double StraightLength() const;

private:
  bool Started = false;
  bool Touching = false;
  glm::dvec3 Last{ 0.0 }, Event{ 0.0 };
  double Path = 0, Straight = 0;
};

/// Episodes and time a value spends above a limit (samples in time order).
class OverLimit
{
public:
  void Reset() { *this = OverLimit(); }
  void Add(double t, double value, double limit);
  int Count() const { return this->Episodes; }
  double Seconds() const { return this->Time; }

private:
  bool Started = false, Above = false;
  double LastT = 0;
  int Episodes = 0;
  double Time = 0;
};

struct InstrumentScore
{
  std::string Name;
  double PathLength = 0; ///< m
  double Economy = 1;
};

struct ExcisionScore
{
  std::string Task = "excision";
  double Time = 0; ///< s
  ExcisionGeometry Geometry;
  std::vector<InstrumentScore> Instruments;
  int ForcesOverLimit = 0;
  double SecondsOverLimit = 0;
  double HealthyForceLimit = 1.0; ///< N
};

/// The score as JSON (keys and units in docs/training.md): done, time_s,
/// tumour_breached, breach_area_mm2, margin_mm (null when nothing was cut),
/// healthy_removed_mm3, path_length_mm and economy_of_motion (per
/// instrument), forces_over_limit {count, seconds, limit_N}, and the parts of done.
HSSFILTERSRESPONSE_EXPORT void WriteScoreJson(std::ostream& os, const ExcisionScore& s);
/// The same as `metric,value` lines.
HSSFILTERSRESPONSE_EXPORT void WriteScoreCsv(std::ostream& os, const ExcisionScore& s);
} // namespace hss::score

#endif
