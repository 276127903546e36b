// Progressive cutting of a tetrahedral mesh by a blade: the cutting edge is a
// segment, and what it sweeps between two physics steps (a quad, two
// triangles) is that step's cut surface. Plain C++ with GLM, no VTK pipeline:
// a physics thread calls it between steps.
//
// Split mode (progressive, after edge-splitting schemes in the line of
// Bielser et al. with the node snapping of Steinemann et al.; see README.md):
//  1. every mesh edge the step's surface crosses is found (a walk from the
//     tets the blade touched last step, or a scan when it was outside);
//  2. a crossing within `SnapFraction` of an edge's end snaps to that node
//     (the node is put on the cut, not moved), otherwise the edge is split
//     at the crossing in every tet around it, the new node on the cut;
//  3. an interior face whose three nodes are on the cut, between two tets
//     that each have a node off it, is a cut face;
//  4. each node on the cut is duplicated once per group of its tets that
//     share faces other than cut faces: the two sides separate, and where
//     the cut ends (the blade's front) nothing separates yet.
// Splitting conserves volume exactly (the pieces tile the tet, in the rest
// and the deformed shape alike: new nodes sit on the edges), so masses from
// a density conserve mass. No node moves, so nothing inverts; a split that
// would make a piece flatter than `MinDihedralDeg` snaps instead, or, where
// neither end may snap, leaves the edge whole: every tet the cutter makes
// has dihedral angles of at least MinDihedralDeg (rest shape), so the mesh
// never gets worse than min(MinDihedralDeg, the input's own smallest).
//
// Remove mode (the baseline): every tet the step's surface crosses is deleted.
//
// Ids: tets keep their slot unless removed; a split tet keeps its slot for
// one piece and the others are appended; removed tets are swapped with the
// last one (StepResult::Moved says which). Points are only appended. Every
// step reports what changed so that a tissue model, a collision detector
// and a renderer update only that.
#ifndef hssTetCut_h
#define hssTetCut_h

#include "hssFiltersCuttingModule.h" // export macro

#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace hss::cut
{
enum class Mode : int
{
  Split = 0, ///< split crossed tets along the cut and separate the sides
  Remove = 1 ///< delete crossed tets
};
HSSFILTERSCUTTING_EXPORT const char* ModeName(Mode m);
/// "split" or "remove"; false if unknown.
HSSFILTERSCUTTING_EXPORT bool ParseMode(const std::string& s, Mode& m);

struct Settings
{
  Mode CutMode = Mode::Split;
  /// A crossing closer than this fraction of its edge to an end node snaps
  /// to the node instead of splitting the edge (0 .. 0.45).
  double SnapFraction = 0.25;
  /// A split is refused, and the crossing snapped where possible, when a
  /// piece would have a dihedral angle below this (degrees) in the rest shape.
  double MinDihedralDeg = 3.0;
  /// Pieces cut off the main body: kept (simulated as pieces of their own)
  /// or removed from the mesh.
  bool RemoveFragments = false;
};

/// The cutting edge at one instant (world coordinates, m).
struct Blade
{
  glm::dvec3 A{ 0.0 }, B{ 0.0 };
};

/// How a new point came to be: on edge (I, J) at I + T (J - I), or a copy of I.
struct PointOrigin
{
  std::int64_t I = -1, J = -1;
  double T = 0; ///< < 0: a copy of I (a node duplicated by a separation)
};

/// What one Cut() changed. Tet ids refer to the mesh after the step.
struct StepResult
{
  bool Ok = true;
  std::string Error; ///< why the step was refused (then nothing changed)
  int EdgesSplit = 0, NodesSnapped = 0, CutFaces = 0, NodesDuplicated = 0;
  int TetsRemoved = 0, TetsAdded = 0, Fragments = 0, FragmentTetsRemoved = 0;
  int SplitsRefused = 0;          ///< splits below the dihedral bound (snapped instead, or left)
  int EdgesLeft = 0;              ///< crossed edges neither split nor snapped (quality first)
  int Visited = 0;                ///< tets the step looked at (its cost driver)
  bool Scanned = false;           ///< the step scanned all tets (no seed from the last step)
  double VolumeRemoved = 0;       ///< rest volume (m^3), remove mode and removed fragments
  double MinNewDihedralDeg = 180; ///< smallest dihedral of the tets made this step (rest shape)
  double Ms = 0;
  std::int64_t FirstNewPoint = 0;        ///< points [FirstNewPoint, NumberOfPoints) are new
  std::vector<PointOrigin> NewPoints;    ///< one per new point, in order
  std::vector<std::int64_t> ChangedTets; ///< slots written this step (new or rewritten)
  std::vector<std::pair<std::int64_t, std::int64_t>> Moved; ///< (from, to): a tet moved slot
  std::int64_t NumberOfTetsBefore = 0;
};

/// A tet mesh being cut. Positions: the rest shape (what the masses and the
/// quality refer to) and the current (deformed) shape the blade cuts.
class HSSFILTERSCUTTING_EXPORT TetCutter
{
public:
  /// Takes the mesh: rest coordinates (3 per point), current coordinates
  /// (nullptr: the rest ones), tets (4 ids each, positively oriented).
  /// Refuses (false, message) non-finite points, ids out of range, inverted
  /// or zero-volume tets (|6V| <= 1e-12 L^3) and empty meshes.
  bool SetMesh(const double* rest, const double* current, std::int64_t numberOfPoints,
    const std::int64_t* tets, std::int64_t numberOfTets, std::string* error);
  void SetSettings(const Settings& s) { this->S = s; }
  const Settings& GetSettings() const { return this->S; }
  /// Optional: flags (one per point) of nodes that never move; a piece with
  /// none of them is a fragment when it is cut off.
  void SetFixed(const std::vector<std::uint8_t>& fixed) { this->Fixed = fixed; }

  /// One step: the blade moved from `from` to `to`. Refuses non-finite
  /// blades and zero-length blades; a blade that misses the mesh changes
  /// nothing. `seeds` (optional) are tets the caller knows are near the
  /// blade (e.g. the tool's contacts): they are walked from as well. With
  /// `seedsComplete` the caller vouches that every tet whose box can meet
  /// the sweep is a seed (a region around the tool that holds the blade):
  /// only they are looked at, and the step never scans the mesh.
  StepResult Cut(const Blade& from, const Blade& to,
    const std::vector<std::int64_t>* seeds = nullptr, bool seedsComplete = false);
  /// Fraction (0..1) of `samples` points evenly along the blade that lie in
  /// a tet the last Cut() looked at (those whose box met its sweep): how
  /// much of the blade is in tissue, for the cutting resistance.
  double FractionInside(const Blade& blade, int samples = 9) const;
  /// The blade left the tissue: the next Cut() starts a new stroke.
  void EndStroke() { this->Front.clear(); }

  /// Writes the current (deformed) position of a point before a Cut(). The
  /// tet index made by SetMesh (a grid of the tets' boxes) then no longer
  /// holds: steps without complete seeds walk from the last step's tets,
  /// and scan the mesh when that finds nothing.
  std::vector<glm::dvec3>& CurrentPositions()
  {
    this->Grid.Valid = false;
    return this->X;
  }
  const std::vector<glm::dvec3>& CurrentPositions() const { return this->X; }
  const std::vector<glm::dvec3>& RestPositions() const { return this->X0; }
  const std::vector<std::array<std::int64_t, 4>>& Tets() const { return this->T; }
  std::int64_t GetNumberOfPoints() const { return static_cast<std::int64_t>(this->X0.size()); }
  std::int64_t GetNumberOfTets() const { return static_cast<std::int64_t>(this->T.size()); }
  /// Per tet: bit k set when the face opposite vertex k is a cut face.
  const std::vector<std::uint8_t>& CutFaceMask() const { return this->FaceMask; }
  /// The input tet each tet came from, and the input point each point came
  /// from (an edge's first end for points made on an edge).
  const std::vector<std::int64_t>& OriginalTet() const { return this->TetOrigin; }
  const std::vector<std::int64_t>& OriginalPoint() const { return this->PointParent; }
  /// Nodes on the cut surface.
  const std::vector<std::uint8_t>& OnCut() const { return this->On; }

  /// Rest volume (m^3) of all tets.
  double RestVolume() const;
  /// Smallest dihedral angle (degrees, rest shape) over all tets.
  double MinDihedralDeg() const;
  /// Boundary faces (outward, ids) and per face whether it is a cut face.
  void BoundaryFaces(
    std::vector<std::array<std::int64_t, 3>>& faces, std::vector<std::uint8_t>* cut) const;
  /// How many tets have the face (a, b, c) (any order): 1 on the boundary.
  int FaceUses(std::int64_t a, std::int64_t b, std::int64_t c) const;
  /// Whether a tet with the face (a, b, c) (any order) marks it as a cut
  /// face (CutFaceMask); false when no tet has it. Costs a's star.
  bool IsCutFace(std::int64_t a, std::int64_t b, std::int64_t c) const;
  /// Connected pieces (tets sharing a node): the piece id of every tet.
  int Pieces(std::vector<int>* pieceOfTet) const;

private:
  struct EdgeHit
  {
    std::int64_t I, J; ///< I < J
    double T;          ///< crossing at I + T (J - I)
  };
  bool Valid(const Blade& b, std::string& why) const;
  void Candidates(const Blade& from, const Blade& to, const std::vector<std::int64_t>* seeds,
    bool complete, StepResult& r);
  void FindCrossings(const glm::dvec3 tri[2][3], std::vector<EdgeHit>& hits) const;
  bool SplitAllowed(const EdgeHit& h) const;
  void SplitEdge(const EdgeHit& h, StepResult& r);
  void MarkCutFaces(StepResult& r);
  void SeparateNodes(StepResult& r);
  void HandleFragments(StepResult& r);
  int Search(std::int64_t a, std::int64_t b, std::vector<std::int64_t>& closed);
  void Component(std::int64_t seed, std::vector<std::int64_t>& piece);
  void RemoveTet(std::int64_t t, StepResult& r);
  std::int64_t AddTet(const std::array<std::int64_t, 4>& v, std::int64_t origin, StepResult& r);
  void SetTet(std::int64_t t, const std::array<std::int64_t, 4>& v, StepResult& r);
  void Detach(std::int64_t t);
  void Attach(std::int64_t t);
  std::int64_t NeighbourAcross(std::int64_t t, int face) const;
  void Touch(std::int64_t t);
  void BuildGrid();
  void GridInsert(std::int64_t t);
  bool GridQuery(const glm::dvec3& lo, const glm::dvec3& hi, StepResult& r);

  Settings S;
  std::vector<glm::dvec3> X0, X;
  std::vector<std::array<std::int64_t, 4>> T;
  std::vector<std::uint8_t> FaceMask, On, Fixed;
  std::vector<std::int64_t> TetOrigin, PointParent;
  std::vector<std::vector<std::int64_t>> Star; ///< point -> incident tets
  std::vector<std::int64_t> Front;             ///< tets the blade touched last step
  /// While the positions are those SetMesh was given (or the cutter's own
  /// edits of them), a uniform grid of the tets' boxes finds a step's
  /// candidates exactly, in time proportional to the sweep.
  struct TetGrid
  {
    bool Valid = false;
    double H = 0; ///< cell side
    std::unordered_map<std::uint64_t, std::vector<std::int64_t>> Cells;
  } Grid;
  double MeanEdge = 0;
  // scratch
  std::vector<std::uint32_t> Mark;
  std::uint32_t Stamp = 0;
  std::vector<std::int64_t> Cand, Touched, Queue;
  mutable std::vector<std::pair<std::int64_t, std::int64_t>> EdgeScratch;
  std::vector<std::uint32_t> TouchMark;
  std::uint32_t TouchStamp = 0;
  /// (tet, tet) on the two sides of a separation made this step.
  std::vector<std::pair<std::int64_t, std::int64_t>> SplitPairs;
  std::vector<std::uint32_t> SideMark, KnownMark, FragmentMark;
  std::uint32_t SearchStamp = 0, KnownStamp = 0;
};
} // namespace hss::cut

#endif
