// TetModel's topology edits (cutting): points taken from a body's reserve,
// tets rewritten, added and removed, with the masses, rest state, edges and
// surface triangles of the touched tets updated. The per-body maps that make
// this local (edge and face use counts) are built at the first edit.
#include "hssTetModel.h"
#include "hssXpbdFemBatch.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

namespace hss::deform
{
namespace
{
using glm::dvec3;

// Faces of a positive tet, face k opposite vertex k, outward.
constexpr int OutwardFace[4][3] = { { 1, 2, 3 }, { 0, 3, 2 }, { 0, 1, 3 }, { 0, 2, 1 } };

std::uint64_t EdgeKey(std::int64_t i, std::int64_t j)
{
  if (i > j)
  {
    std::swap(i, j);
  }
  return (static_cast<std::uint64_t>(i) << 32) | static_cast<std::uint64_t>(j);
}

double Volume6(const dvec3& a, const dvec3& b, const dvec3& c, const dvec3& d)
{
  return glm::dot(glm::cross(b - a, c - a), d - a);
}
} // namespace

struct TetModel::EditIndex
{
  struct FaceUse
  {
    int Count = 0;
    std::array<std::int64_t, 3> Oriented[2]{}; ///< as each using tet sees it (outward)
    std::int64_t Tri = -1;                     ///< index into Tris, or -1
    std::int64_t Surface = -1;                 ///< index into the body's Surface, or -1
  };
  struct EdgeUse
  {
    int Count = 0;
    std::int64_t Edge = -1; ///< index into Edges, or -1 (degenerate: none)
  };
  /// A face by its sorted vertex ids. Hashed, not ordered: nothing walks
  /// the map in order, and each of a cut's hundred-odd lookups walked some
  /// 16 levels of a tree of 50k faces (kidney_fine).
  struct FaceHash
  {
    std::size_t operator()(const std::array<std::int64_t, 3>& k) const
    {
      std::uint64_t h = static_cast<std::uint64_t>(k[0]) * 0x9e3779b97f4a7c15ull;
      h ^= static_cast<std::uint64_t>(k[1]) * 0xc2b2ae3d27d4eb4full + (h << 6) + (h >> 2);
      h ^= static_cast<std::uint64_t>(k[2]) * 0x165667b19e3779f9ull + (h << 6) + (h >> 2);
      return static_cast<std::size_t>(h ^ (h >> 29));
    }
  };
  std::unordered_map<std::uint64_t, EdgeUse> Edges;
  std::unordered_map<std::array<std::int64_t, 3>, FaceUse, FaceHash> Faces;
  std::vector<std::int64_t> SlotTet; ///< local tet slot -> index into Tets
};

void TetModel::ReserveBodyPoints(int body, std::int64_t count)
{
  if (body < 0 || body != this->GetNumberOfBodies() - 1 || count <= 0)
  {
    return; // only the body added last can grow in place
  }
  Body& b = this->Bodies[body];
  const dvec3 at = b.NumberOfPoints > 0 ? this->X[b.Offset] : dvec3(0.0);
  for (std::int64_t i = 0; i < count; ++i)
  {
    this->X.push_back(at);
    this->Fixed.push_back(1);
    this->VertexBody.push_back(body);
  }
  b.Reserve += count;
  this->Finalized = false;
}

void TetModel::BuildEditIndex(int body)
{
  if (this->EditIndices.size() < this->Bodies.size())
  {
    this->EditIndices.resize(this->Bodies.size());
  }
  auto idx = std::make_shared<EditIndex>();
  const Body& b = this->Bodies[body];
  idx->Faces.reserve(3 * b.LocalTets.size() / 4 + 64); // about two faces a tet, room for cuts
  for (size_t t = 0; t < this->Tets.size(); ++t)
  {
    if (this->Tets[t].Body == body)
    {
      idx->SlotTet.push_back(static_cast<std::int64_t>(t));
    }
  }
  for (size_t e = 0; e < this->Edges.size(); ++e)
  {
    if (this->Edges[e].Body == body)
    {
      idx->Edges[EdgeKey(this->Edges[e].I, this->Edges[e].J)].Edge = static_cast<std::int64_t>(e);
    }
  }
  std::map<std::array<std::int64_t, 3>, std::int64_t> triOf;
  for (size_t t = 0; t < this->Tris.size(); ++t)
  {
    if (this->Tris[t].Body == body)
    {
      std::array<std::int64_t, 3> k = { this->Tris[t].V[0], this->Tris[t].V[1],
        this->Tris[t].V[2] };
      std::sort(k.begin(), k.end());
      triOf[k] = static_cast<std::int64_t>(t);
    }
  }
  const auto nt = static_cast<std::int64_t>(b.LocalTets.size() / 4);
  for (std::int64_t s = 0; s < nt; ++s)
  {
    std::int64_t v[4];
    for (int k = 0; k < 4; ++k)
    {
      v[k] = b.LocalTets[4 * s + k] + b.Offset;
    }
    for (int a = 0; a < 4; ++a)
    {
      for (int c = a + 1; c < 4; ++c)
      {
        ++idx->Edges[EdgeKey(v[a], v[c])].Count;
      }
    }
    for (const auto& f : OutwardFace)
    {
      std::array<std::int64_t, 3> o = { v[f[0]], v[f[1]], v[f[2]] }, k = o;
      std::sort(k.begin(), k.end());
      auto& use = idx->Faces[k];
      if (use.Count < 2)
      {
        use.Oriented[use.Count] = o;
      }
      ++use.Count;
    }
  }
  for (size_t s = 0; s < b.Surface.size(); ++s)
  {
    std::array<std::int64_t, 3> k = b.Surface[s];
    std::sort(k.begin(), k.end());
    auto it = idx->Faces.find(k);
    if (it != idx->Faces.end())
    {
      it->second.Surface = static_cast<std::int64_t>(s);
      auto tri = triOf.find(k);
      it->second.Tri = tri == triOf.end() ? -1 : tri->second;
    }
  }
  this->EditIndices[body] = idx;
  // Room for the elements and packed entries cuts add, so that the first
  // cuts move no large array and rehash no large map (on a virtual machine a
  // fresh megabyte costs milliseconds: the first cut of kidney_fine took
  // 11-20 ms without this).
  auto grow = [](auto& v) { v.reserve(v.size() + v.size() / 2 + 64); };
  grow(this->Tets);
  grow(this->Edges);
  grow(this->Tris);
  grow(this->TetFem);
  grow(this->TetHot);
  grow(this->EdgeHot);
  grow(this->TriHot);
  grow(this->TetStamp);
  grow(this->EdgeStamp);
  grow(this->TriStamp);
  grow(this->HotEdges);
  grow(this->HotTets);
  grow(this->HotTris);
  grow(this->HotFems);
  grow(this->HotEdgeOf);
  grow(this->HotFemOf);
  grow(this->HotTetOf);
  grow(this->HotTriOf);
  grow(idx->SlotTet);
  idx->Edges.reserve(idx->Edges.size() + idx->Edges.size() / 2 + 64);
  idx->Faces.reserve(idx->Faces.size() + idx->Faces.size() / 2 + 64);
}

bool TetModel::EditBody(int body, const BodyEdit& e, std::string* error)
{
  auto fail = [error](const std::string& m)
  {
    if (error)
    {
      *error = "tet model edit: " + m;
    }
    return false;
  };
  if (!this->Finalized || body < 0 || body >= this->GetNumberOfBodies())
  {
    return fail("no such body, or the model is not finalised");
  }
  Body& b = this->Bodies[body];
  const auto added = static_cast<std::int64_t>(e.NewRest.size());
  if (e.NewPosition.size() != e.NewRest.size() || e.NewVelocity.size() != e.NewRest.size() ||
    e.NewFixed.size() != e.NewRest.size())
  {
    return fail("new point arrays differ in length");
  }
  if (added > b.Reserve)
  {
    return fail("body " + std::to_string(body) + " has room for " + std::to_string(b.Reserve) +
      " more points, the cut needs " + std::to_string(added));
  }
  const std::int64_t nAfter = b.NumberOfPoints + added;
  if (e.KeepPoints >= 0 && (added > 0 || e.KeepPoints > b.NumberOfPoints))
  {
    return fail("KeepPoints undoes points: it takes no new ones and at most the body's");
  }
  const std::int64_t nValid = e.KeepPoints >= 0 ? e.KeepPoints : nAfter;
  const std::int64_t oldCount = static_cast<std::int64_t>(b.LocalTets.size() / 4);
  // Check the new tets before changing anything.
  std::vector<std::int64_t> slots = e.Changed;
  for (std::int64_t s = e.NumberOfTets; s < oldCount; ++s)
  {
    slots.push_back(s);
  }
  std::sort(slots.begin(), slots.end());
  slots.erase(std::unique(slots.begin(), slots.end()), slots.end());
  auto rest = [&](std::int64_t local)
  {
    return local < b.NumberOfPoints ? this->X0[b.Offset + local]
                                    : e.NewRest[local - b.NumberOfPoints];
  };
  for (std::int64_t s : slots)
  {
    if (s < 0 || (s >= e.NumberOfTets && s >= oldCount))
    {
      return fail("tet slot " + std::to_string(s) + " out of range");
    }
    if (s >= e.NumberOfTets)
    {
      continue;
    }
    const std::int64_t* v = e.Tets + 4 * s;
    for (int k = 0; k < 4; ++k)
    {
      if (v[k] < 0 || v[k] >= nValid)
      {
        return fail("tet " + std::to_string(s) + " names point " + std::to_string(v[k]));
      }
    }
    if (!(Volume6(rest(v[0]), rest(v[1]), rest(v[2]), rest(v[3])) > 0))
    {
      return fail("tet " + std::to_string(s) + " is flat or inverted");
    }
  }
  if (this->EditIndices.size() <= static_cast<size_t>(body) || !this->EditIndices[body])
  {
    this->BuildEditIndex(body);
  }
  if (static_cast<std::int64_t>(this->EditIndices[body]->SlotTet.size()) != oldCount)
  {
    return fail("body " + std::to_string(body) + " has zero-volume tets: it cannot be cut");
  }
  EditIndex& idx = *this->EditIndices[body];

  // Points from the reserve.
  for (std::int64_t k = 0; k < added; ++k)
  {
    const std::int64_t g = b.Offset + b.NumberOfPoints + k;
    this->X0[g] = e.NewRest[k];
    this->X[g] = e.NewPosition[k];
    this->V[g] = e.NewVelocity[k];
    this->Fixed[g] = e.NewFixed[k];
    this->Mass[g] = 0;
  }
  b.NumberOfPoints = nAfter;
  b.Reserve -= added;

  std::vector<std::int64_t> touchedVerts;
  std::vector<std::uint64_t> touchedEdges;
  std::vector<std::array<std::int64_t, 3>> touchedFaces;
  auto use = [&](const std::int64_t* local, int sign)
  {
    std::int64_t v[4];
    for (int k = 0; k < 4; ++k)
    {
      v[k] = local[k] + b.Offset;
      touchedVerts.push_back(v[k]);
    }
    for (int a = 0; a < 4; ++a)
    {
      for (int c = a + 1; c < 4; ++c)
      {
        const auto key = EdgeKey(v[a], v[c]);
        idx.Edges[key].Count += sign;
        touchedEdges.push_back(key);
      }
    }
    for (const auto& f : OutwardFace)
    {
      std::array<std::int64_t, 3> o = { v[f[0]], v[f[1]], v[f[2]] }, k = o;
      std::sort(k.begin(), k.end());
      auto& u = idx.Faces[k];
      if (sign > 0)
      {
        if (u.Count < 2)
        {
          u.Oriented[u.Count] = o;
        }
        ++u.Count;
      }
      else
      {
        if (u.Count == 2 && u.Oriented[0] == o)
        {
          u.Oriented[0] = u.Oriented[1];
        }
        --u.Count;
      }
      touchedFaces.push_back(k);
    }
  };
  // Remove what the slots held, then add what they hold now.
  for (std::int64_t s : slots)
  {
    if (s < oldCount)
    {
      use(&b.LocalTets[4 * s], -1);
    }
  }
  b.LocalTets.resize(4 * static_cast<size_t>(e.NumberOfTets));
  for (std::int64_t s : slots)
  {
    if (s < e.NumberOfTets)
    {
      std::copy(e.Tets + 4 * s, e.Tets + 4 * s + 4, b.LocalTets.begin() + 4 * s);
      use(&b.LocalTets[4 * s], +1);
    }
  }

  // Tets: rewrite the records of the slots, append new ones, drop removed;
  // the vertex -> element index follows each change.
  auto tetCode = [](std::int64_t t) { return TetCode + t; };
  auto attachTet = [&](std::int64_t t)
  {
    for (std::int64_t v : this->Tets[t].V)
    {
      this->IncAdd(v, tetCode(t));
    }
  };
  auto detachTet = [&](std::int64_t t)
  {
    for (std::int64_t v : this->Tets[t].V)
    {
      this->IncRemove(v, tetCode(t));
    }
  };
  auto tetRecord = [&](std::int64_t s)
  {
    Tet t{};
    for (int k = 0; k < 4; ++k)
    {
      t.V[k] = b.LocalTets[4 * s + k] + b.Offset;
    }
    t.Rest = Volume6(this->X0[t.V[0]], this->X0[t.V[1]], this->X0[t.V[2]], this->X0[t.V[3]]) / 6.0;
    t.Body = body;
    const dvec3 xs[4] = { this->X0[t.V[0]], this->X0[t.V[1]], this->X0[t.V[2]], this->X0[t.V[3]] };
    fem::MakeElement(xs, t.Fem);
    // A tet an edit made can be a sliver (dihedral angles down to the cut's
    // minimum): the linearisation of its projection holds over a small part
    // of its height only, and a full step can throw a light vertex through
    // the opposite face, back and forth from step to step, faster each time
    // (seen on a cut kidney_local pulled by the grasper: 1000 m/s). Such tets
    // take a trust region, a quarter of their smallest height per
    // projection, on the scalar path (never batched).
    t.Fem.MaxStep = static_cast<float>(0.25 * fem::SmallestHeight(t.Fem));
    return t;
  };
  std::vector<std::int64_t> dropTets;
  for (std::int64_t s : slots)
  {
    if (s < e.NumberOfTets)
    {
      if (s < static_cast<std::int64_t>(idx.SlotTet.size()))
      {
        const std::int64_t t = idx.SlotTet[s];
        detachTet(t);
        this->Tets[t] = tetRecord(s);
        attachTet(t);
      }
      else
      {
        idx.SlotTet.resize(s + 1, -1);
        const auto t = static_cast<std::int64_t>(this->Tets.size());
        idx.SlotTet[s] = t;
        this->Tets.push_back(tetRecord(s));
        this->TetHot.push_back(-1);
        this->TetFem.push_back(-1);
        this->TetStamp.push_back(0);
        attachTet(t);
      }
    }
    else if (s < static_cast<std::int64_t>(idx.SlotTet.size()))
    {
      dropTets.push_back(idx.SlotTet[s]);
    }
  }
  idx.SlotTet.resize(e.NumberOfTets);
  // Swap-remove dropped records (highest index first), fixing the slot maps,
  // the packed arrays and the index entries of the records that move.
  std::sort(dropTets.rbegin(), dropTets.rend());
  for (std::int64_t t : dropTets)
  {
    const auto last = static_cast<std::int64_t>(this->Tets.size()) - 1;
    this->Tets[t].Movable = false;
    this->Tets[t].IsFem = false;
    this->SyncTet(t); // out of the packed arrays
    detachTet(t);
    if (t != last)
    {
      this->Tets[t] = this->Tets[last];
      this->TetHot[t] = this->TetHot[last];
      this->TetFem[t] = this->TetFem[last];
      if (this->TetHot[t] >= 0)
      {
        this->HotTetOf[this->TetHot[t]] = static_cast<std::int32_t>(t);
      }
      if (this->TetFem[t] >= 0)
      {
        this->HotFemOf[this->TetFem[t]] = static_cast<std::int32_t>(t);
      }
      for (std::int64_t v : this->Tets[t].V)
      {
        this->IncReplace(v, tetCode(last), tetCode(t));
      }
      const int ob = this->Tets[t].Body;
      if (ob >= 0 && static_cast<size_t>(ob) < this->EditIndices.size() && this->EditIndices[ob])
      {
        for (auto& m : this->EditIndices[ob]->SlotTet)
        {
          m = m == last ? t : m;
        }
      }
    }
    this->Tets.pop_back();
    this->TetHot.pop_back();
    this->TetFem.pop_back();
    this->TetStamp.pop_back();
  }

  // Edges: drop unused, add new.
  std::sort(touchedEdges.begin(), touchedEdges.end());
  touchedEdges.erase(std::unique(touchedEdges.begin(), touchedEdges.end()), touchedEdges.end());
  std::vector<std::int64_t> dropEdges;
  for (std::uint64_t key : touchedEdges)
  {
    auto it = idx.Edges.find(key);
    if (it->second.Count <= 0)
    {
      if (it->second.Edge >= 0)
      {
        dropEdges.push_back(it->second.Edge);
      }
      idx.Edges.erase(it);
    }
    else if (it->second.Edge < 0)
    {
      const std::int64_t i = static_cast<std::int64_t>(key >> 32),
                         j = static_cast<std::int64_t>(key & 0xffffffffu);
      const double d0 = glm::length(this->X0[i] - this->X0[j]);
      if (d0 > 0)
      {
        const auto c = static_cast<std::int64_t>(this->Edges.size());
        it->second.Edge = c;
        this->Edges.push_back({ i, j, d0, 0.0, body });
        this->EdgeHot.push_back(-1);
        this->EdgeStamp.push_back(0);
        this->IncAdd(i, c);
        this->IncAdd(j, c);
      }
    }
  }
  std::sort(dropEdges.rbegin(), dropEdges.rend());
  for (std::int64_t d : dropEdges)
  {
    const auto last = static_cast<std::int64_t>(this->Edges.size()) - 1;
    this->Edges[d].WSum = 0;
    this->SyncEdge(d);
    this->IncRemove(this->Edges[d].I, d);
    this->IncRemove(this->Edges[d].J, d);
    if (d != last)
    {
      this->Edges[d] = this->Edges[last];
      this->EdgeHot[d] = this->EdgeHot[last];
      if (this->EdgeHot[d] >= 0)
      {
        this->HotEdgeOf[this->EdgeHot[d]] = static_cast<std::int32_t>(d);
      }
      const Edge& moved = this->Edges[d];
      this->IncReplace(moved.I, last, d);
      this->IncReplace(moved.J, last, d);
      if (moved.Body >= 0 && static_cast<size_t>(moved.Body) < this->EditIndices.size() &&
        this->EditIndices[moved.Body])
      {
        auto it = this->EditIndices[moved.Body]->Edges.find(EdgeKey(moved.I, moved.J));
        if (it != this->EditIndices[moved.Body]->Edges.end())
        {
          it->second.Edge = d;
        }
      }
    }
    this->Edges.pop_back();
    this->EdgeHot.pop_back();
    this->EdgeStamp.pop_back();
  }

  // Faces: a face used once is on the surface (with an area element), else not.
  std::sort(touchedFaces.begin(), touchedFaces.end());
  touchedFaces.erase(std::unique(touchedFaces.begin(), touchedFaces.end()), touchedFaces.end());
  this->SurfaceAdded.clear();
  this->SurfaceRemoved.clear();
  std::vector<std::int64_t> dropTris, dropSurface;
  for (const auto& k : touchedFaces)
  {
    auto it = idx.Faces.find(k);
    auto& u = it->second;
    const bool onSurface = u.Count == 1;
    const std::array<std::int64_t, 3> want = u.Oriented[0];
    const bool has = u.Surface >= 0;
    const bool same = has && b.Surface[u.Surface] == want;
    if (has && (!onSurface || !same))
    {
      dropSurface.push_back(u.Surface);
      this->SurfaceRemoved.push_back(b.Surface[u.Surface]);
      u.Surface = -1;
      if (u.Tri >= 0)
      {
        dropTris.push_back(u.Tri);
        u.Tri = -1;
      }
    }
    if (onSurface && u.Surface < 0)
    {
      u.Surface = static_cast<std::int64_t>(b.Surface.size());
      b.Surface.push_back(want);
      this->SurfaceAdded.push_back(want);
      const dvec3 n =
        glm::cross(this->X0[want[1]] - this->X0[want[0]], this->X0[want[2]] - this->X0[want[0]]);
      const double area = 0.5 * glm::length(n);
      if (area > 0)
      {
        const auto c = static_cast<std::int64_t>(this->Tris.size());
        u.Tri = c;
        this->Tris.push_back({ { want[0], want[1], want[2] }, area, 0.0, body });
        this->TriHot.push_back(-1);
        this->TriStamp.push_back(0);
        for (std::int64_t v : want)
        {
          this->IncAdd(v, TriCode + c);
        }
      }
    }
    if (u.Count <= 0)
    {
      idx.Faces.erase(it);
    }
  }
  // Swap-remove surface entries and area elements, fixing the face records.
  auto faceOf = [&](const std::int64_t* v)
  {
    std::array<std::int64_t, 3> k = { v[0], v[1], v[2] };
    std::sort(k.begin(), k.end());
    return idx.Faces.find(k);
  };
  std::sort(dropSurface.rbegin(), dropSurface.rend());
  for (std::int64_t d : dropSurface)
  {
    const auto last = static_cast<std::int64_t>(b.Surface.size()) - 1;
    if (d != last)
    {
      b.Surface[d] = b.Surface[last];
      auto it = faceOf(b.Surface[d].data());
      if (it != idx.Faces.end())
      {
        it->second.Surface = d;
      }
    }
    b.Surface.pop_back();
  }
  std::sort(dropTris.rbegin(), dropTris.rend());
  for (std::int64_t d : dropTris)
  {
    const auto last = static_cast<std::int64_t>(this->Tris.size()) - 1;
    this->Tris[d].Movable = false;
    this->SyncTri(d);
    for (std::int64_t v : this->Tris[d].V)
    {
      this->IncRemove(v, TriCode + d);
    }
    if (d != last)
    {
      this->Tris[d] = this->Tris[last];
      this->TriHot[d] = this->TriHot[last];
      if (this->TriHot[d] >= 0)
      {
        this->HotTriOf[this->TriHot[d]] = static_cast<std::int32_t>(d);
      }
      for (std::int64_t v : this->Tris[d].V)
      {
        this->IncReplace(v, TriCode + last, TriCode + d);
      }
      const int ob = this->Tris[d].Body;
      if (ob >= 0 && static_cast<size_t>(ob) < this->EditIndices.size() && this->EditIndices[ob])
      {
        std::array<std::int64_t, 3> k = { this->Tris[d].V[0], this->Tris[d].V[1],
          this->Tris[d].V[2] };
        std::sort(k.begin(), k.end());
        auto it = this->EditIndices[ob]->Faces.find(k);
        if (it != this->EditIndices[ob]->Faces.end())
        {
          it->second.Tri = d;
        }
      }
    }
    this->Tris.pop_back();
    this->TriHot.pop_back();
    this->TriStamp.pop_back();
  }

  // Points given back to the reserve: fixed, massless, in no element.
  if (e.KeepPoints >= 0 && e.KeepPoints < b.NumberOfPoints)
  {
    const dvec3 at = this->X0[b.Offset];
    for (std::int64_t g = b.Offset + e.KeepPoints; g < b.Offset + b.NumberOfPoints; ++g)
    {
      this->X[g] = this->X0[g] = at;
      this->V[g] = dvec3(0.0);
      this->Fixed[g] = 1;
      this->Mass[g] = 0;
      this->InvMass[g] = 0;
    }
    b.Reserve += b.NumberOfPoints - e.KeepPoints;
    b.NumberOfPoints = e.KeepPoints;
    touchedVerts.erase(std::remove_if(touchedVerts.begin(), touchedVerts.end(),
                         [&](std::int64_t v) { return v >= b.Offset + b.NumberOfPoints; }),
      touchedVerts.end());
  }
  // Masses of the touched vertices from their tets now (lumped, a quarter
  // of each tet's rest mass); a vertex left in no tet is held still.
  std::sort(touchedVerts.begin(), touchedVerts.end());
  touchedVerts.erase(std::unique(touchedVerts.begin(), touchedVerts.end()), touchedVerts.end());
  for (std::int64_t v : touchedVerts)
  {
    double m = 0;
    const std::int64_t* inc = this->Incidence.data() + this->IncidenceStart[v];
    for (std::int64_t k = 0; k < this->IncidenceCount[v]; ++k)
    {
      if (inc[k] >= TetCode && inc[k] < TriCode)
      {
        const Tet& t = this->Tets[inc[k] - TetCode];
        m += this->Bodies[t.Body].Mat.Density * std::fabs(t.Rest) / 4.0;
      }
    }
    this->Mass[v] = m;
    this->InvMass[v] = m > 0 && !this->Fixed[v] ? 1.0 / m : 0.0;
  }
  // Every element at a touched vertex: its stiffness (inverse masses, rest
  // shape) and its packed entry, each once.
  if (++this->Stamp == 0)
  {
    for (auto* st : { &this->EdgeStamp, &this->TetStamp, &this->TriStamp, &this->VertexStamp })
    {
      std::fill(st->begin(), st->end(), 0);
    }
    this->Stamp = 1;
  }
  for (std::int64_t v : touchedVerts)
  {
    const std::int64_t* inc = this->Incidence.data() + this->IncidenceStart[v];
    for (std::int64_t k = 0; k < this->IncidenceCount[v]; ++k)
    {
      const std::int64_t el = inc[k];
      if (el < TetCode)
      {
        if (this->EdgeStamp[el] != this->Stamp)
        {
          this->EdgeStamp[el] = this->Stamp;
          this->RefreshEdge(el);
          this->SyncEdge(el);
        }
      }
      else if (el < TriCode)
      {
        if (this->TetStamp[el - TetCode] != this->Stamp)
        {
          this->TetStamp[el - TetCode] = this->Stamp;
          this->RefreshTet(el - TetCode);
          this->SyncTet(el - TetCode);
        }
      }
      else if (this->TriStamp[el - TriCode] != this->Stamp)
      {
        this->TriStamp[el - TriCode] = this->Stamp;
        this->RefreshTri(el - TriCode);
        this->SyncTri(el - TriCode);
      }
    }
  }
  this->BatchFemTail();
  this->UpdateLiveRanges();
  this->LambdaH = 0; // the multipliers belong to the old constraints
  return true;
}
void TetModel::IncAdd(std::int64_t v, std::int64_t code)
{
  if (this->IncidenceCount[v] >= this->IncidenceRoom[v])
  {
    // Full: the range moves to the end with twice the room (its old place
    // stays unused), so that an edit never rebuilds the whole index.
    const std::int64_t from = this->IncidenceStart[v];
    const std::int64_t room = 2 * this->IncidenceRoom[v] + 8;
    const auto to = static_cast<std::int64_t>(this->Incidence.size());
    this->Incidence.resize(static_cast<size_t>(to + room), -1);
    std::copy(this->Incidence.begin() + from,
      this->Incidence.begin() + from + this->IncidenceCount[v], this->Incidence.begin() + to);
    std::fill(
      this->Incidence.begin() + from, this->Incidence.begin() + from + this->IncidenceRoom[v], -1);
    this->IncidenceStart[v] = to;
    this->IncidenceRoom[v] = room;
  }
  this->Incidence[this->IncidenceStart[v] + this->IncidenceCount[v]++] = code;
}

void TetModel::IncRemove(std::int64_t v, std::int64_t code)
{
  std::int64_t* inc = this->Incidence.data() + this->IncidenceStart[v];
  for (std::int64_t k = 0; k < this->IncidenceCount[v]; ++k)
  {
    if (inc[k] == code)
    {
      inc[k] = inc[--this->IncidenceCount[v]];
      inc[this->IncidenceCount[v]] = -1;
      return;
    }
  }
}

void TetModel::IncReplace(std::int64_t v, std::int64_t from, std::int64_t to)
{
  std::int64_t* inc = this->Incidence.data() + this->IncidenceStart[v];
  for (std::int64_t k = 0; k < this->IncidenceCount[v]; ++k)
  {
    if (inc[k] == from)
    {
      inc[k] = to;
      return;
    }
  }
}

namespace
{
// Packed entry upkeep: put element c in (or update it in) the packed array
// when `want`, take it out otherwise; `of` maps packed -> element and `at`
// element -> packed. Taking out leaves a hole that the kernels skip (holes
// at the serial end are dropped); an entry whose vertices no longer fit its
// parallel part (`fits`) moves to the serial end (hssXpbdKernels.h).
template<class Packed, class Make, class Fits>
void SyncPacked(std::vector<Packed>& packed, std::vector<std::int32_t>& of,
  std::vector<std::int32_t>& at, const xpbd::Groups& groups, size_t c, bool want,
  const Packed& hole, Make&& make, Fits&& fits)
{
  std::int32_t& h = at[c];
  if (want)
  {
    const Packed p = make();
    if (h >= 0 && fits(static_cast<size_t>(h), p))
    {
      packed[h] = p;
      return;
    }
    if (h >= 0)
    {
      packed[h] = hole;
      of[h] = -1;
    }
    h = static_cast<std::int32_t>(packed.size());
    packed.push_back(p);
    of.push_back(static_cast<std::int32_t>(c));
    return;
  }
  if (h < 0)
  {
    return;
  }
  packed[h] = hole;
  of[h] = -1;
  h = -1;
  while (packed.size() > groups[xpbd::Parts] && of.back() < 0)
  {
    packed.pop_back();
    of.pop_back();
  }
}
} // namespace

void TetModel::SyncEdge(size_t c)
{
  const Edge& e = this->Edges[c];
  const bool factors = this->EdgeStepH > 0 && this->EdgeFactors.size() == 2 * this->HotEdges.size();
  SyncPacked(
    this->HotEdges, this->HotEdgeOf, this->EdgeHot, this->EdgeGroups, c, e.WSum > 0,
    xpbd::EdgeHole(),
    [&] {
      return HotEdge{ this->Slot[e.I], this->Slot[e.J], e.Rest, e.Compliance, e.WSum };
    },
    [&](size_t h, const HotEdge& p) { return this->FitsPart(h, this->EdgeGroups, &p.I, 2); });
  if (!factors)
  {
    this->EdgeStepH = 0; // XPBD recomputes every edge's factors
    return;
  }
  // Keep the per-edge XPBD factors (alpha, 1 / (WSum + alpha)) in step.
  this->EdgeFactors.resize(2 * this->HotEdges.size());
  const std::int32_t h = this->EdgeHot[c];
  if (h >= 0)
  {
    const double alpha = e.Compliance / (this->EdgeStepH * this->EdgeStepH);
    this->EdgeFactors[2 * h] = alpha;
    this->EdgeFactors[2 * h + 1] = 1.0 / (e.WSum + alpha);
  }
}

void TetModel::SyncTet(size_t c)
{
  const Tet& t = this->Tets[c];
  SyncPacked(
    this->HotTets, this->HotTetOf, this->TetHot, this->TetGroups, c, t.Movable, xpbd::TetHole(),
    [&]
    {
      return HotTet{ { this->Slot[t.V[0]], this->Slot[t.V[1]], this->Slot[t.V[2]],
                       this->Slot[t.V[3]] },
        t.InvRest6, t.Compliance };
    },
    [&](size_t h, const HotTet& p) { return this->FitsPart(h, this->TetGroups, p.V, 4); });
  const std::int32_t was = c < this->TetFem.size() ? this->TetFem[c] : -1;
  SyncPacked(
    this->HotFems, this->HotFemOf, this->TetFem, this->FemGroups, c, this->FemMovable(c),
    xpbd::FemTetHole(),
    [&]
    {
      return HotFem{ { this->Slot[t.V[0]], this->Slot[t.V[1]], this->Slot[t.V[2]],
                       this->Slot[t.V[3]] },
        1 + 0.75 * t.Fem.Mu / t.Fem.Lambda, t.Fem };
    },
    [&](size_t h, const HotFem& p) { return this->FitsFem(h, p.V); });
  // Holes dropped from the serial end may have shortened its batches.
  const size_t serial = this->HotFems.size() - this->FemGroups[xpbd::Parts];
  this->FemBatched[xpbd::Parts] =
    std::min(this->FemBatched[xpbd::Parts], serial / xpbd::FemLanes * xpbd::FemLanes);
  // The batches' packed copy: the lane the entry left and the one it took.
  this->RepackFemLane(was);
  this->RepackFemLane(this->TetFem[c]);
}

void TetModel::RepackFemLane(std::int32_t h)
{
  if (h < 0 || static_cast<size_t>(h) >= this->HotFems.size())
  {
    return;
  }
  const int g = xpbd::GroupOf(this->FemGroups, static_cast<size_t>(h));
  const size_t at = static_cast<size_t>(h) - this->FemGroups[g];
  if (at >= this->FemBatched[g])
  {
    return;
  }
  const size_t b = this->FemRestBase[g] + at / xpbd::FemLanes;
  if (b < this->FemRest.size())
  {
    xpbd::PackFemLane(this->HotFems[h], at % xpbd::FemLanes, this->FemRest[b]);
  }
}

void TetModel::SyncTri(size_t c)
{
  const Tri& t = this->Tris[c];
  SyncPacked(
    this->HotTris, this->HotTriOf, this->TriHot, this->TriGroups, c, t.Movable, xpbd::TriHole(),
    [&]
    {
      return HotTri{ { this->Slot[t.V[0]], this->Slot[t.V[1]], this->Slot[t.V[2]] }, t.InvRest,
        t.Compliance };
    },
    [&](size_t h, const HotTri& p) { return this->FitsPart(h, this->TriGroups, p.V, 3); });
}
} // namespace hss::deform
