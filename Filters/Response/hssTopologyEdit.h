// An organ's topology as a stream of edits, for a consumer that keeps its
// own copy (the renderer, on another thread): what one cut step changed in
// the tets and the surface, and OrganTopology, a copy that applies them in
// time proportional to the edit, never to the organ.
//
// Plain C++: the physics thread makes the edits (Simulation), the GUI
// applies them (SceneController, the render surface).
#ifndef hssTopologyEdit_h
#define hssTopologyEdit_h

#include "hssFiltersResponseModule.h" // For export macro

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

namespace hss::response
{
using Triangle = std::array<std::int64_t, 3>;

/// What one topology change did to an organ (local ids). An edit is either
/// a patch of the version before it (Version - 1) or, with Reset, the whole
/// topology (as loaded, after a restart, or when a consumer fell behind).
struct TopologyEdit
{
  std::uint64_t Version = 0; ///< the organ's topology version after the edit
  bool Reset = false;        ///< the tets and surface below are all of them
  std::int64_t NumberOfTets = 0;
  std::int64_t NumberOfPoints = 0;
  std::vector<std::int64_t> Slots;      ///< tet slots written (Reset: empty, all are)
  std::vector<std::int64_t> Tets;       ///< 4 per slot (Reset: 4 per tet)
  std::vector<Triangle> SurfaceRemoved; ///< boundary triangles gone (as they were)
  std::vector<Triangle> SurfaceAdded;   ///< boundary triangles come (outward)
  /// Cut-face flags of boundary triangles (any order of ids): every added
  /// one, and those of the written tets whose flag may have changed.
  std::vector<Triangle> FlagFaces;
  std::vector<std::uint8_t> Flags; ///< 1: a cut face
};

/// The copy: tets by slot, and the boundary in two lists, the outer surface
/// and the cut faces, each kept by swap-remove so that an edit rewrites
/// only the entries it touches. Which entries changed is kept for the
/// consumer's own arrays (render cells) until it takes them.
class HSSFILTERSRESPONSE_EXPORT OrganTopology
{
public:
  /// Applies an edit: a Reset, or a patch of exactly the version held.
  /// False (nothing changed) with the reason for anything else.
  bool Apply(const TopologyEdit& e, std::string* why = nullptr);

  std::uint64_t Version() const { return this->V; }
  std::int64_t NumberOfPoints() const { return this->Points; }
  const std::vector<std::int64_t>& Tets() const { return this->T; } ///< 4 per tet
  enum List
  {
    Outer = 0,
    Cut = 1
  };
  const std::vector<Triangle>& Surface(List l) const { return this->S[l]; }

  /// What changed since the last Take: entries to rewrite (indices into
  /// Tets()/4 or Surface(l); any at or past the current size are stale and
  /// skipped), or `Whole` when everything should be rewritten.
  struct Changes
  {
    bool Whole = false;
    std::vector<std::int64_t> Indices;
  };
  Changes TakeTetChanges() { return Take(this->TetDirty); }
  Changes TakeSurfaceChanges(List l) { return Take(this->SurfaceDirty[l]); }

private:
  struct Dirty
  {
    bool Whole = true;
    std::vector<std::int64_t> Indices;
  };
  struct Where
  {
    int List;
    std::int64_t Index;
  };
  struct KeyHash
  {
    std::size_t operator()(const Triangle& k) const
    {
      return static_cast<std::size_t>((k[0] * 73856093) ^ (k[1] * 19349663) ^ (k[2] * 83492791));
    }
  };
  static Triangle Key(const Triangle& t);
  static Changes Take(Dirty& d);
  void Mark(Dirty& d, std::int64_t index, std::int64_t size);
  void Insert(const Triangle& t, int list);
  bool Erase(const Triangle& key, Triangle* was = nullptr);

  std::uint64_t V = 0;
  std::int64_t Points = 0;
  std::vector<std::int64_t> T;
  std::vector<Triangle> S[2];
  std::unordered_map<Triangle, Where, KeyHash> Index; ///< sorted ids -> entry
  Dirty TetDirty, SurfaceDirty[2];
};
/// Where a consumer on another thread says which version of each organ's
/// topology its copy holds, so that the producer can forget the edits
/// before it. Wait-free on both sides.
class TopologyAcks
{
public:
  explicit TopologyAcks(int organs)
    : N(organs)
    , A(new std::atomic<std::uint64_t>[static_cast<size_t>(organs > 0 ? organs : 1)])
  {
    for (int i = 0; i < this->N; ++i)
    {
      this->A[i].store(0, std::memory_order_relaxed);
    }
  }
  int Size() const { return this->N; }
  void Store(int i, std::uint64_t version) { this->A[i].store(version, std::memory_order_release); }
  std::uint64_t Load(int i) const { return this->A[i].load(std::memory_order_acquire); }

private:
  int N;
  std::unique_ptr<std::atomic<std::uint64_t>[]> A;
};
} // namespace hss::response

#endif
