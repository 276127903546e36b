// TetModel's topology edits (cutting): points taken from a body's reserve,
// tets rewritten, added and removed, with the masses, rest state, edges and
// surface triangles of the touched tets updated. The per-body maps that make
// this local (edge and face use counts) are built at the first edit.
#include "hssTetModel.h"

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
  std::unordered_map<std::uint64_t, EdgeUse> Edges;
  std::map<std::array<std::int64_t, 3>, FaceUse> Faces;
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
    if (static_cast<std::int64_t>(this->EditIndices[body]->SlotTet.size()) != oldCount)
    {
      this->EditIndices[body].reset();
      return fail("body " + std::to_string(body) + " has zero-volume tets: it cannot be cut");
    }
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

  // Tets: rewrite the records of the slots, append new ones, drop removed.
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
    return t;
  };
  std::vector<std::int64_t> dropTets;
  for (std::int64_t s : slots)
  {
    if (s < e.NumberOfTets)
    {
      if (s < static_cast<std::int64_t>(idx.SlotTet.size()))
      {
        this->Tets[idx.SlotTet[s]] = tetRecord(s);
      }
      else
      {
        idx.SlotTet.resize(s + 1, -1);
        idx.SlotTet[s] = static_cast<std::int64_t>(this->Tets.size());
        this->Tets.push_back(tetRecord(s));
      }
    }
    else if (s < static_cast<std::int64_t>(idx.SlotTet.size()))
    {
      dropTets.push_back(idx.SlotTet[s]);
    }
  }
  idx.SlotTet.resize(e.NumberOfTets);
  // Swap-remove dropped records (highest index first), fixing the slot maps
  // of the records that move.
  std::sort(dropTets.rbegin(), dropTets.rend());
  for (std::int64_t t : dropTets)
  {
    const auto last = static_cast<std::int64_t>(this->Tets.size()) - 1;
    if (t != last)
    {
      this->Tets[t] = this->Tets[last];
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
        it->second.Edge = static_cast<std::int64_t>(this->Edges.size());
        this->Edges.push_back({ i, j, d0, 0.0, body });
      }
    }
  }
  std::sort(dropEdges.rbegin(), dropEdges.rend());
  for (std::int64_t d : dropEdges)
  {
    const auto last = static_cast<std::int64_t>(this->Edges.size()) - 1;
    if (d != last)
    {
      this->Edges[d] = this->Edges[last];
      const Edge& moved = this->Edges[d];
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
  }

  // Faces: a face used once is on the surface (with an area element), else not.
  std::sort(touchedFaces.begin(), touchedFaces.end());
  touchedFaces.erase(std::unique(touchedFaces.begin(), touchedFaces.end()), touchedFaces.end());
  this->SurfaceAdded.clear();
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
        u.Tri = static_cast<std::int64_t>(this->Tris.size());
        this->Tris.push_back({ { want[0], want[1], want[2] }, area, 0.0, body });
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
    if (d != last)
    {
      this->Tris[d] = this->Tris[last];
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
  // The vertex -> element index, then the masses, then the packed solver
  // arrays (they hold inverse-mass sums).
  this->BuildIncidence();
  // Masses of the touched vertices from their tets now (lumped, a quarter
  // of each tet's rest mass); a vertex left in no tet is held still.
  std::sort(touchedVerts.begin(), touchedVerts.end());
  touchedVerts.erase(std::unique(touchedVerts.begin(), touchedVerts.end()), touchedVerts.end());
  const auto ne = static_cast<std::int64_t>(this->Edges.size());
  const auto ntets = static_cast<std::int64_t>(this->Tets.size());
  for (std::int64_t v : touchedVerts)
  {
    double m = 0;
    for (std::int64_t k = this->IncidenceStart[v]; k < this->IncidenceStart[v + 1]; ++k)
    {
      const std::int64_t el = this->Incidence[k];
      if (el >= ne && el < ne + ntets)
      {
        m += this->Bodies[this->Tets[el - ne].Body].Mat.Density *
          std::fabs(this->Tets[el - ne].Rest) / 4.0;
      }
    }
    const double inv = m > 0 && !this->Fixed[v] ? 1.0 / m : 0.0;
    this->Mass[v] = m;
    this->InvMass[v] = inv;
  }
  this->UpdateStiffness();
  return true;
}
} // namespace hss::deform
