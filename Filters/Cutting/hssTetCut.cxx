#include "hssTetCut.h"

#include "hssMeshQuality.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>

namespace hss::cut
{
namespace
{
// Faces of a tet as vertex positions, face k opposite vertex k, each ordered
// so that its normal points away from vertex k for a positive tet.
constexpr int FaceVerts[4][3] = { { 1, 2, 3 }, { 0, 3, 2 }, { 0, 1, 3 }, { 0, 2, 1 } };
constexpr int EdgeVerts[6][2] = { { 0, 1 }, { 0, 2 }, { 0, 3 }, { 1, 2 }, { 1, 3 }, { 2, 3 } };

double Volume6(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3& d)
{
  return glm::dot(glm::cross(b - a, c - a), d - a);
}

bool Finite(const glm::dvec3& p)
{
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

double MinDihedral(
  const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3& d)
{
  const double pa[3] = { a.x, a.y, a.z }, pb[3] = { b.x, b.y, b.z }, pc[3] = { c.x, c.y, c.z },
               pd[3] = { d.x, d.y, d.z };
  double ang[6];
  if (!hss::meshing::TetDihedralAngles(pa, pb, pc, pd, ang))
  {
    return 0.0;
  }
  return *std::min_element(ang, ang + 6);
}

bool Degenerate(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3& d)
{
  const double pa[3] = { a.x, a.y, a.z }, pb[3] = { b.x, b.y, b.z }, pc[3] = { c.x, c.y, c.z },
               pd[3] = { d.x, d.y, d.z };
  return hss::meshing::IsDegenerateTet(pa, pb, pc, pd);
}

struct Box
{
  glm::dvec3 Lo{ std::numeric_limits<double>::max() }, Hi{ -std::numeric_limits<double>::max() };
  void Add(const glm::dvec3& p)
  {
    this->Lo = glm::min(this->Lo, p);
    this->Hi = glm::max(this->Hi, p);
  }
  bool Overlaps(const Box& o) const
  {
    return this->Lo.x <= o.Hi.x && o.Lo.x <= this->Hi.x && this->Lo.y <= o.Hi.y &&
      o.Lo.y <= this->Hi.y && this->Lo.z <= o.Hi.z && o.Lo.z <= this->Hi.z;
  }
};

// Segment p-q against triangle (a, b, c): the parameter along p-q, or -1.
double SegmentTriangle(const glm::dvec3& p, const glm::dvec3& q, const glm::dvec3* tri, double eps)
{
  const glm::dvec3 n = glm::cross(tri[1] - tri[0], tri[2] - tri[0]);
  const double nn = glm::length(n);
  if (!(nn > 0))
  {
    return -1;
  }
  double dp = glm::dot(n, p - tri[0]) / nn, dq = glm::dot(n, q - tri[0]) / nn;
  if (std::abs(dp) <= eps)
  {
    dp = 0;
  }
  if (std::abs(dq) <= eps)
  {
    dq = 0;
  }
  if ((dp > 0 && dq > 0) || (dp < 0 && dq < 0) || (dp == 0 && dq == 0))
  {
    return -1;
  }
  const double t = dp / (dp - dq);
  const glm::dvec3 x = p + t * (q - p);
  // Inside test by the signs of the sub-triangle normals along n.
  const double tol = -1e-12 * nn * nn;
  for (int e = 0; e < 3; ++e)
  {
    if (glm::dot(n, glm::cross(tri[(e + 1) % 3] - tri[e], x - tri[e])) < tol)
    {
      return -1;
    }
  }
  return t;
}
} // namespace

const char* ModeName(Mode m)
{
  return m == Mode::Remove ? "remove" : "split";
}

bool ParseMode(const std::string& s, Mode& m)
{
  if (s == "split")
  {
    m = Mode::Split;
    return true;
  }
  if (s == "remove")
  {
    m = Mode::Remove;
    return true;
  }
  return false;
}

bool TetCutter::SetMesh(const double* rest, const double* current, std::int64_t numberOfPoints,
  const std::int64_t* tets, std::int64_t numberOfTets, std::string* error)
{
  auto fail = [&](const std::string& m)
  {
    if (error)
    {
      *error = m;
    }
    return false;
  };
  if (numberOfPoints <= 0 || numberOfTets <= 0 || !rest || !tets)
  {
    return fail("the mesh is empty (" + std::to_string(numberOfPoints) + " points, " +
      std::to_string(numberOfTets) + " tetrahedra)");
  }
  std::vector<glm::dvec3> x0(numberOfPoints), x(numberOfPoints);
  for (std::int64_t i = 0; i < numberOfPoints; ++i)
  {
    x0[i] = glm::dvec3(rest[3 * i], rest[3 * i + 1], rest[3 * i + 2]);
    x[i] = current ? glm::dvec3(current[3 * i], current[3 * i + 1], current[3 * i + 2]) : x0[i];
    if (!Finite(x0[i]) || !Finite(x[i]))
    {
      return fail("point " + std::to_string(i) + " has a NaN or infinite coordinate");
    }
  }
  std::vector<std::array<std::int64_t, 4>> t(numberOfTets);
  double edgeSum = 0;
  for (std::int64_t c = 0; c < numberOfTets; ++c)
  {
    for (int k = 0; k < 4; ++k)
    {
      t[c][k] = tets[4 * c + k];
      if (t[c][k] < 0 || t[c][k] >= numberOfPoints)
      {
        return fail("tetrahedron " + std::to_string(c) + " names point " + std::to_string(t[c][k]) +
          ", outside [0, " + std::to_string(numberOfPoints) + ")");
      }
    }
    const auto& v = t[c];
    for (const std::vector<glm::dvec3>* p : { &x0, &x })
    {
      const auto& P = *p;
      if (Degenerate(P[v[0]], P[v[1]], P[v[2]], P[v[3]]))
      {
        return fail("tetrahedron " + std::to_string(c) + " has zero volume");
      }
      if (Volume6(P[v[0]], P[v[1]], P[v[2]], P[v[3]]) < 0)
      {
        return fail("tetrahedron " + std::to_string(c) + " is inverted (negative volume)");
      }
    }
    for (const auto& e : EdgeVerts)
    {
      edgeSum += glm::length(x0[v[e[0]]] - x0[v[e[1]]]);
    }
  }
  this->X0 = std::move(x0);
  this->X = std::move(x);
  this->T = std::move(t);
  // Room to grow, so that the first cuts move no large array (on this
  // machine's virtual memory a fresh megabyte costs milliseconds).
  const auto morePoints = static_cast<size_t>(numberOfPoints + numberOfPoints / 2 + 64);
  const auto moreTets = static_cast<size_t>(numberOfTets + numberOfTets / 2 + 64);
  this->X0.reserve(morePoints);
  this->X.reserve(morePoints);
  this->T.reserve(moreTets);
  this->MeanEdge = edgeSum / (6.0 * static_cast<double>(numberOfTets));
  this->FaceMask.assign(numberOfTets, 0);
  this->On.assign(numberOfPoints, 0);
  this->Fixed.clear();
  this->TetOrigin.resize(numberOfTets);
  std::iota(this->TetOrigin.begin(), this->TetOrigin.end(), 0);
  this->PointParent.resize(numberOfPoints);
  std::iota(this->PointParent.begin(), this->PointParent.end(), 0);
  this->Star.assign(numberOfPoints, {});
  for (std::int64_t c = 0; c < numberOfTets; ++c)
  {
    this->Attach(c);
  }
  this->Front.clear();
  this->Mark.assign(numberOfTets, 0);
  this->TouchMark.assign(numberOfTets, 0);
  this->FaceMask.reserve(moreTets);
  this->Mark.reserve(moreTets);
  this->TetOrigin.reserve(moreTets);
  this->TouchMark.reserve(moreTets);
  this->On.reserve(morePoints);
  this->PointParent.reserve(morePoints);
  this->Star.reserve(morePoints);
  this->BuildGrid();
  return true;
}

namespace
{
constexpr std::int64_t GridRange = std::int64_t(1) << 20; // cells per axis each side of 0
std::int64_t GridCell(double x, double h)
{
  const double c = std::floor(x / h);
  return c < -double(GridRange)
    ? -GridRange
    : (c > double(GridRange - 1) ? GridRange - 1 : static_cast<std::int64_t>(c));
}
std::uint64_t GridKey(std::int64_t i, std::int64_t j, std::int64_t k)
{
  return (static_cast<std::uint64_t>(i + GridRange) << 42) |
    (static_cast<std::uint64_t>(j + GridRange) << 21) | static_cast<std::uint64_t>(k + GridRange);
}
} // namespace

void TetCutter::BuildGrid()
{
  this->Grid.Cells.clear();
  this->Grid.H = this->MeanEdge;
  this->Grid.Valid = this->Grid.H > 0 && std::isfinite(this->Grid.H);
  if (!this->Grid.Valid)
  {
    return;
  }
  this->Grid.Cells.reserve(this->T.size());
  for (std::int64_t t = 0; t < this->GetNumberOfTets(); ++t)
  {
    this->GridInsert(t);
  }
}

void TetCutter::GridInsert(std::int64_t t)
{
  Box b;
  for (std::int64_t v : this->T[t])
  {
    b.Add(this->X[v]);
  }
  const double h = this->Grid.H;
  const std::int64_t lo[3] = { GridCell(b.Lo.x, h), GridCell(b.Lo.y, h), GridCell(b.Lo.z, h) };
  const std::int64_t hi[3] = { GridCell(b.Hi.x, h), GridCell(b.Hi.y, h), GridCell(b.Hi.z, h) };
  if ((hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1) * (hi[2] - lo[2] + 1) > 4096)
  {
    this->Grid.Valid = false; // a tet far larger than the mean: the grid does not pay
    return;
  }
  for (std::int64_t i = lo[0]; i <= hi[0]; ++i)
    for (std::int64_t j = lo[1]; j <= hi[1]; ++j)
      for (std::int64_t k = lo[2]; k <= hi[2]; ++k)
        this->Grid.Cells[GridKey(i, j, k)].push_back(t);
}

/// The tets whose box meets [lo, hi], from the grid, into Cand (exact: the
/// grid holds every tet in every cell its box covers, and stale entries are
/// filtered by the box test). False when the sweep covers more cells than
/// the grid has (then a scan costs less).
bool TetCutter::GridQuery(const glm::dvec3& lo, const glm::dvec3& hi, StepResult& r)
{
  const double h = this->Grid.H;
  const std::int64_t a[3] = { GridCell(lo.x, h), GridCell(lo.y, h), GridCell(lo.z, h) };
  const std::int64_t b[3] = { GridCell(hi.x, h), GridCell(hi.y, h), GridCell(hi.z, h) };
  const double cells = double(b[0] - a[0] + 1) * double(b[1] - a[1] + 1) * double(b[2] - a[2] + 1);
  if (cells > double(this->Grid.Cells.size()))
  {
    return false;
  }
  Box quad;
  quad.Lo = lo;
  quad.Hi = hi;
  const auto nt = this->GetNumberOfTets();
  for (std::int64_t i = a[0]; i <= b[0]; ++i)
    for (std::int64_t j = a[1]; j <= b[1]; ++j)
      for (std::int64_t k = a[2]; k <= b[2]; ++k)
      {
        const auto it = this->Grid.Cells.find(GridKey(i, j, k));
        if (it == this->Grid.Cells.end())
        {
          continue;
        }
        for (std::int64_t t : it->second)
        {
          if (t >= nt || this->Mark[t] == this->Stamp)
          {
            continue;
          }
          this->Mark[t] = this->Stamp;
          ++r.Visited;
          Box tb;
          for (std::int64_t v : this->T[t])
          {
            tb.Add(this->X[v]);
          }
          if (tb.Overlaps(quad))
          {
            this->Cand.push_back(t);
          }
        }
      }
  return true;
}

void TetCutter::Attach(std::int64_t t)
{
  for (std::int64_t v : this->T[t])
  {
    this->Star[v].push_back(t);
  }
}

void TetCutter::Detach(std::int64_t t)
{
  for (std::int64_t v : this->T[t])
  {
    auto& s = this->Star[v];
    auto it = std::find(s.begin(), s.end(), t);
    if (it != s.end())
    {
      *it = s.back();
      s.pop_back();
    }
  }
}

void TetCutter::Touch(std::int64_t t)
{
  if (static_cast<size_t>(t) >= this->TouchMark.size())
  {
    this->TouchMark.resize(this->T.size() + 64, 0);
  }
  if (this->TouchMark[t] != this->TouchStamp)
  {
    this->TouchMark[t] = this->TouchStamp;
    this->Touched.push_back(t);
  }
}

void TetCutter::SetTet(std::int64_t t, const std::array<std::int64_t, 4>& v, StepResult& r)
{
  this->Detach(t);
  this->T[t] = v;
  this->Attach(t);
  this->Touch(t);
  r.ChangedTets.push_back(t);
}

std::int64_t TetCutter::AddTet(
  const std::array<std::int64_t, 4>& v, std::int64_t origin, StepResult& r)
{
  const auto t = static_cast<std::int64_t>(this->T.size());
  this->T.push_back(v);
  this->FaceMask.push_back(0);
  this->TetOrigin.push_back(origin);
  this->Mark.push_back(0);
  this->Attach(t);
  this->Touch(t);
  r.ChangedTets.push_back(t);
  ++r.TetsAdded;
  return t;
}

void TetCutter::RemoveTet(std::int64_t t, StepResult& r)
{
  const auto last = static_cast<std::int64_t>(this->T.size()) - 1;
  this->Detach(t);
  if (t != last)
  {
    this->Detach(last);
    this->T[t] = this->T[last];
    this->FaceMask[t] = this->FaceMask[last];
    this->TetOrigin[t] = this->TetOrigin[last];
    this->Attach(t);
    r.Moved.emplace_back(last, t);
    r.ChangedTets.push_back(t);
  }
  this->T.pop_back();
  this->FaceMask.pop_back();
  this->TetOrigin.pop_back();
  this->Mark.pop_back();
  ++r.TetsRemoved;
}

std::int64_t TetCutter::NeighbourAcross(std::int64_t t, int face) const
{
  const auto& v = this->T[t];
  const std::int64_t a = v[FaceVerts[face][0]], b = v[FaceVerts[face][1]],
                     c = v[FaceVerts[face][2]];
  for (std::int64_t n : this->Star[a])
  {
    if (n == t)
    {
      continue;
    }
    const auto& w = this->T[n];
    int shared = 0;
    for (std::int64_t x : w)
    {
      shared += (x == a || x == b || x == c) ? 1 : 0;
    }
    if (shared == 3)
    {
      return n;
    }
  }
  return -1;
}

int TetCutter::FaceUses(std::int64_t a, std::int64_t b, std::int64_t c) const
{
  if (a < 0 || a >= this->GetNumberOfPoints())
  {
    return 0;
  }
  int uses = 0;
  for (std::int64_t t : this->Star[a])
  {
    const auto& w = this->T[t];
    const bool hasB = w[0] == b || w[1] == b || w[2] == b || w[3] == b;
    const bool hasC = w[0] == c || w[1] == c || w[2] == c || w[3] == c;
    uses += hasB && hasC ? 1 : 0;
  }
  return uses;
}

bool TetCutter::IsCutFace(std::int64_t a, std::int64_t b, std::int64_t c) const
{
  if (a < 0 || a >= this->GetNumberOfPoints())
  {
    return false;
  }
  for (std::int64_t t : this->Star[a])
  {
    const auto& w = this->T[t];
    for (int f = 0; f < 4; ++f)
    {
      // Face f is opposite w[f]: it is (a, b, c) when w[f] is none of them
      // and the other three are.
      if (w[f] == a || w[f] == b || w[f] == c)
      {
        continue;
      }
      int found = 0;
      for (int k = 0; k < 4; ++k)
      {
        found += k != f && (w[k] == a || w[k] == b || w[k] == c) ? 1 : 0;
      }
      if (found == 3 && ((this->FaceMask[t] >> f) & 1u))
      {
        return true;
      }
    }
  }
  return false;
}

bool TetCutter::Valid(const Blade& b, std::string& why) const
{
  if (!Finite(b.A) || !Finite(b.B))
  {
    why = "the blade has a NaN or infinite coordinate";
    return false;
  }
  const double length = glm::length(b.B - b.A);
  if (!(length > 1e-9 * this->MeanEdge))
  {
    why = "the blade has zero length";
    return false;
  }
  if (!std::isfinite(length))
  {
    why = "the blade's length is not a finite number (coordinates too large)";
    return false;
  }
  return true;
}

void TetCutter::Candidates(const Blade& from, const Blade& to,
  const std::vector<std::int64_t>* seeds, bool complete, StepResult& r)
{
  Box quad;
  for (const glm::dvec3& p : { from.A, from.B, to.A, to.B })
  {
    quad.Add(p);
  }
  const glm::dvec3 pad(1e-9 * this->MeanEdge);
  quad.Lo -= pad;
  quad.Hi += pad;
  auto tetBox = [&](std::int64_t t)
  {
    Box b;
    for (std::int64_t v : this->T[t])
    {
      b.Add(this->X[v]);
    }
    return b;
  };
  this->Cand.clear();
  if (++this->Stamp == 0)
  {
    std::fill(this->Mark.begin(), this->Mark.end(), 0);
    this->Stamp = 1;
  }
  std::vector<std::int64_t>& queue = this->Queue;
  queue.clear();
  auto push = [&](std::int64_t t)
  {
    if (t >= 0 && t < static_cast<std::int64_t>(this->T.size()) && this->Mark[t] != this->Stamp)
    {
      this->Mark[t] = this->Stamp;
      queue.push_back(t);
    }
  };
  if (complete && seeds)
  {
    // The caller's region holds every tet that can meet the sweep.
    for (std::int64_t t : *seeds)
    {
      if (t >= 0 && t < static_cast<std::int64_t>(this->T.size()) && this->Mark[t] != this->Stamp)
      {
        this->Mark[t] = this->Stamp;
        ++r.Visited;
        if (tetBox(t).Overlaps(quad))
        {
          this->Cand.push_back(t);
        }
      }
    }
    return;
  }
  if (this->Grid.Valid && this->GridQuery(quad.Lo, quad.Hi, r))
  {
    return; // every tet whose box meets the sweep
  }
  for (std::int64_t t : this->Front)
  {
    push(t);
  }
  if (seeds)
  {
    for (std::int64_t t : *seeds)
    {
      push(t);
    }
  }
  for (size_t q = 0; q < queue.size(); ++q)
  {
    const std::int64_t t = queue[q];
    ++r.Visited;
    if (!tetBox(t).Overlaps(quad))
    {
      continue;
    }
    this->Cand.push_back(t);
    for (std::int64_t v : this->T[t])
    {
      for (std::int64_t n : this->Star[v])
      {
        push(n);
      }
    }
  }
  if (this->Cand.empty())
  {
    // No seed near the blade: it has just entered (or jumped). Scan once;
    // from here on the walk follows it.
    r.Scanned = true;
    for (std::int64_t t = 0; t < static_cast<std::int64_t>(this->T.size()); ++t)
    {
      ++r.Visited;
      if (tetBox(t).Overlaps(quad))
      {
        this->Cand.push_back(t);
      }
    }
  }
}

void TetCutter::FindCrossings(const glm::dvec3 tri[2][3], std::vector<EdgeHit>& hits) const
{
  auto& edges = this->EdgeScratch;
  edges.clear();
  for (std::int64_t t : this->Cand)
  {
    const auto& v = this->T[t];
    for (const auto& e : EdgeVerts)
    {
      edges.emplace_back(std::min(v[e[0]], v[e[1]]), std::max(v[e[0]], v[e[1]]));
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  const double eps = 1e-9 * this->MeanEdge;
  for (const auto& [i, j] : edges)
  {
    for (int k = 0; k < 2; ++k)
    {
      const double t = SegmentTriangle(this->X[i], this->X[j], tri[k], eps);
      if (t >= 0 && t <= 1)
      {
        hits.push_back({ i, j, t });
        break;
      }
    }
  }
}

StepResult TetCutter::Cut(
  const Blade& from, const Blade& to, const std::vector<std::int64_t>* seeds, bool seedsComplete)
{
  const auto t0 = std::chrono::steady_clock::now();
  StepResult r;
  r.FirstNewPoint = this->GetNumberOfPoints();
  r.NumberOfTetsBefore = this->GetNumberOfTets();
  std::string why;
  if (!this->Valid(from, why) || !this->Valid(to, why))
  {
    r.Ok = false;
    r.Error = why;
    return r;
  }
  if (this->T.empty())
  {
    return r; // everything has been cut away: nothing left to cut
  }
  if (++this->TouchStamp == 0)
  {
    std::fill(this->TouchMark.begin(), this->TouchMark.end(), 0);
    this->TouchStamp = 1;
  }
  this->Touched.clear();
  this->Candidates(from, to, seeds, seedsComplete, r);

  const glm::dvec3 tri[2][3] = { { from.A, from.B, to.B }, { from.A, to.B, to.A } };
  std::vector<EdgeHit> hits;
  this->FindCrossings(tri, hits);

  if (this->S.CutMode == Mode::Remove)
  {
    // Every candidate tet with a crossed edge, a blade corner inside it, or a
    // blade edge through one of its faces goes.
    std::vector<std::int64_t> gone;
    auto crossed = [&](std::int64_t t)
    {
      const auto& v = this->T[t];
      for (const auto& h : hits)
      {
        int n = 0;
        for (std::int64_t x : v)
        {
          n += (x == h.I || x == h.J) ? 1 : 0;
        }
        if (n == 2)
        {
          return true;
        }
      }
      const glm::dvec3 p[4] = { this->X[v[0]], this->X[v[1]], this->X[v[2]], this->X[v[3]] };
      for (const glm::dvec3& c : { from.A, from.B, to.A, to.B })
      {
        bool inside = true;
        for (int f = 0; f < 4 && inside; ++f)
        {
          const glm::dvec3 q[3] = { p[FaceVerts[f][0]], p[FaceVerts[f][1]], p[FaceVerts[f][2]] };
          inside = Volume6(q[0], q[1], q[2], c) <= 0;
        }
        if (inside)
        {
          return true;
        }
      }
      const glm::dvec3 segs[5][2] = { { from.A, from.B }, { from.B, to.B }, { to.B, to.A },
        { to.A, from.A }, { from.A, to.B } };
      for (const auto& s : segs)
      {
        for (int f = 0; f < 4; ++f)
        {
          const glm::dvec3 q[3] = { p[FaceVerts[f][0]], p[FaceVerts[f][1]], p[FaceVerts[f][2]] };
          const double u = SegmentTriangle(s[0], s[1], q, 0.0);
          if (u >= 0 && u <= 1)
          {
            return true;
          }
        }
      }
      return false;
    };
    for (std::int64_t t : this->Cand)
    {
      if (crossed(t))
      {
        gone.push_back(t);
      }
    }
    std::sort(gone.rbegin(), gone.rend());
    std::vector<std::int64_t> near;
    // Survivors around the removed tets: if a removal cut a piece off, it
    // is the piece of one of them.
    for (std::int64_t t : gone)
    {
      const auto& v = this->T[t];
      r.VolumeRemoved +=
        Volume6(this->X0[v[0]], this->X0[v[1]], this->X0[v[2]], this->X0[v[3]]) / 6.0;
      for (std::int64_t x : v)
      {
        near.push_back(x);
      }
      this->RemoveTet(t, r);
    }
    this->Front.clear();
    for (std::int64_t x : near)
    {
      for (std::int64_t n : this->Star[x])
      {
        this->Front.push_back(n);
      }
    }
    std::sort(this->Front.begin(), this->Front.end());
    this->Front.erase(std::unique(this->Front.begin(), this->Front.end()), this->Front.end());
    for (size_t i = 1; i < this->Front.size(); ++i)
    {
      this->SplitPairs.emplace_back(this->Front[0], this->Front[i]);
    }
    if (this->Front.empty())
    {
      this->Front = this->Cand;
      this->Front.erase(std::remove_if(this->Front.begin(), this->Front.end(),
                          [&](std::int64_t t) { return t >= this->GetNumberOfTets(); }),
        this->Front.end());
    }
    if (r.TetsRemoved > 0)
    {
      this->HandleFragments(r);
    }
  }
  else
  {
    const double tau = std::clamp(this->S.SnapFraction, 0.0, 0.45);
    // A node may go on the cut unless a tet around it would then have all
    // four nodes on it (flat against the cut: no side to belong to).
    auto snapAllowed = [&](std::int64_t n)
    {
      for (std::int64_t t : this->Star[n])
      {
        int on = 0;
        for (std::int64_t x : this->T[t])
        {
          on += (x != n && this->On[x]) ? 1 : 0;
        }
        if (on == 3)
        {
          return false;
        }
      }
      return true;
    };
    auto snap = [&](std::int64_t n)
    {
      this->On[n] = 1;
      ++r.NodesSnapped;
      for (std::int64_t t : this->Star[n])
      {
        this->Touch(t);
      }
    };
    // Snaps first (so that no edge is split next to a node that goes on the
    // cut), in edge order: deterministic.
    for (const EdgeHit& h : hits)
    {
      if (this->On[h.I] || this->On[h.J])
      {
        continue;
      }
      const std::int64_t n = h.T < tau ? h.I : (h.T > 1 - tau ? h.J : -1);
      if (n >= 0 && snapAllowed(n))
      {
        snap(n);
      }
    }
    for (const EdgeHit& h : hits)
    {
      if (this->On[h.I] || this->On[h.J])
      {
        continue;
      }
      if (!this->SplitAllowed(h))
      {
        // Snap to the nearer node, else the farther one; if neither may go
        // on the cut, leave the edge whole (a bridge the next steps may
        // cut) rather than make a sliver.
        ++r.SplitsRefused;
        const std::int64_t n = h.T < 0.5 ? h.I : h.J, o = n == h.I ? h.J : h.I;
        if (snapAllowed(n))
        {
          snap(n);
        }
        else if (snapAllowed(o))
        {
          snap(o);
        }
        else
        {
          ++r.EdgesLeft;
        }
        continue;
      }
      if (h.T <= 0 || h.T >= 1)
      {
        continue; // the crossing is a node that may not snap: nothing to split
      }
      this->SplitEdge(h, r);
    }
    this->MarkCutFaces(r);
    this->SeparateNodes(r);
    if (r.NodesDuplicated > 0)
    {
      this->HandleFragments(r);
    }
    this->Front = this->Cand;
    for (std::int64_t t : r.ChangedTets)
    {
      this->Front.push_back(t);
    }
    const auto nt = this->GetNumberOfTets();
    this->Front.erase(std::remove_if(this->Front.begin(), this->Front.end(),
                        [nt](std::int64_t t) { return t >= nt; }),
      this->Front.end());
  }
  std::sort(r.ChangedTets.begin(), r.ChangedTets.end());
  r.ChangedTets.erase(std::unique(r.ChangedTets.begin(), r.ChangedTets.end()), r.ChangedTets.end());
  const auto nt = this->GetNumberOfTets();
  r.ChangedTets.erase(std::remove_if(r.ChangedTets.begin(), r.ChangedTets.end(),
                        [nt](std::int64_t t) { return t >= nt; }),
    r.ChangedTets.end());
  for (std::int64_t t : r.ChangedTets)
  {
    if (t >= r.NumberOfTetsBefore || this->S.CutMode == Mode::Split)
    {
      const auto& v = this->T[t];
      r.MinNewDihedralDeg = std::min(r.MinNewDihedralDeg,
        MinDihedral(this->X0[v[0]], this->X0[v[1]], this->X0[v[2]], this->X0[v[3]]));
    }
  }
  if (this->Grid.Valid)
  {
    // The tets this step wrote, at their places (the old entries of a
    // rewritten slot stay: the box test drops them).
    for (std::int64_t t : r.ChangedTets)
    {
      this->GridInsert(t);
    }
  }
  r.Ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

bool TetCutter::SplitAllowed(const EdgeHit& h) const
{
  const glm::dvec3 p = this->X0[h.I] + h.T * (this->X0[h.J] - this->X0[h.I]);
  for (std::int64_t t : this->Star[h.I])
  {
    const auto& v = this->T[t];
    int a = -1, b = -1;
    for (int k = 0; k < 4; ++k)
    {
      a = v[k] == h.I ? k : a;
      b = v[k] == h.J ? k : b;
    }
    if (b < 0)
    {
      continue;
    }
    for (int piece = 0; piece < 2; ++piece)
    {
      glm::dvec3 q[4] = { this->X0[v[0]], this->X0[v[1]], this->X0[v[2]], this->X0[v[3]] };
      q[piece == 0 ? b : a] = p;
      if (MinDihedral(q[0], q[1], q[2], q[3]) < this->S.MinDihedralDeg)
      {
        return false;
      }
    }
  }
  return true;
}

void TetCutter::SplitEdge(const EdgeHit& h, StepResult& r)
{
  const std::int64_t p = this->GetNumberOfPoints();
  this->X0.push_back(this->X0[h.I] + h.T * (this->X0[h.J] - this->X0[h.I]));
  this->X.push_back(this->X[h.I] + h.T * (this->X[h.J] - this->X[h.I]));
  this->On.push_back(1);
  this->PointParent.push_back(this->PointParent[h.I]);
  if (!this->Fixed.empty())
  {
    this->Fixed.push_back(this->Fixed[h.I] && this->Fixed[h.J] ? 1 : 0);
  }
  this->Star.emplace_back();
  r.NewPoints.push_back({ h.I, h.J, h.T });
  ++r.EdgesSplit;
  std::vector<std::int64_t> around;
  for (std::int64_t t : this->Star[h.I])
  {
    const auto& v = this->T[t];
    if (std::find(v.begin(), v.end(), h.J) != v.end())
    {
      around.push_back(t);
    }
  }
  for (std::int64_t t : around)
  {
    const auto v = this->T[t];
    int a = 0, b = 0;
    for (int k = 0; k < 4; ++k)
    {
      a = v[k] == h.I ? k : a;
      b = v[k] == h.J ? k : b;
    }
    // Replacing J by p (or I by p) keeps the orientation: p lies on I-J.
    auto first = v, second = v;
    first[b] = p;
    second[a] = p;
    const std::uint8_t mask = this->FaceMask[t];
    this->SetTet(t, first, r);
    this->FaceMask[t] = static_cast<std::uint8_t>(mask & ~(1u << a));
    const std::int64_t n = this->AddTet(second, this->TetOrigin[t], r);
    this->FaceMask[n] = static_cast<std::uint8_t>(mask & ~(1u << b));
  }
}

void TetCutter::MarkCutFaces(StepResult& r)
{
  for (size_t i = 0; i < this->Touched.size(); ++i)
  {
    const std::int64_t t = this->Touched[i];
    if (t >= this->GetNumberOfTets())
    {
      continue;
    }
    const auto& v = this->T[t];
    for (int f = 0; f < 4; ++f)
    {
      if ((this->FaceMask[t] >> f) & 1u || this->On[v[f]] ||
        !(this->On[v[FaceVerts[f][0]]] && this->On[v[FaceVerts[f][1]]] &&
          this->On[v[FaceVerts[f][2]]]))
      {
        continue;
      }
      const std::int64_t n = this->NeighbourAcross(t, f);
      if (n < 0)
      {
        continue;
      }
      const auto& w = this->T[n];
      int g = -1;
      for (int k = 0; k < 4; ++k)
      {
        if (w[k] != v[FaceVerts[f][0]] && w[k] != v[FaceVerts[f][1]] && w[k] != v[FaceVerts[f][2]])
        {
          g = k;
        }
      }
      if (g < 0 || this->On[w[g]])
      {
        continue;
      }
      this->FaceMask[t] |= static_cast<std::uint8_t>(1u << f);
      this->FaceMask[n] |= static_cast<std::uint8_t>(1u << g);
      this->Touch(n);
      ++r.CutFaces;
    }
  }
}

void TetCutter::SeparateNodes(StepResult& r)
{
  // Nodes of cut faces in the touched tets.
  std::vector<std::int64_t> nodes;
  for (std::int64_t t : this->Touched)
  {
    if (t >= this->GetNumberOfTets() || this->FaceMask[t] == 0)
    {
      continue;
    }
    for (int f = 0; f < 4; ++f)
    {
      if ((this->FaceMask[t] >> f) & 1u)
      {
        for (int k : FaceVerts[f])
        {
          nodes.push_back(this->T[t][k]);
        }
      }
    }
  }
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  std::vector<int> parent;
  std::vector<std::int64_t> star;
  for (std::int64_t n : nodes)
  {
    star = this->Star[n];
    std::sort(star.begin(), star.end());
    const int k = static_cast<int>(star.size());
    parent.resize(k);
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](int x)
    {
      while (parent[x] != x)
      {
        x = parent[x] = parent[parent[x]];
      }
      return x;
    };
    for (int a = 0; a < k; ++a)
    {
      const auto& va = this->T[star[a]];
      for (int fa = 0; fa < 4; ++fa)
      {
        if (va[fa] == n || ((this->FaceMask[star[a]] >> fa) & 1u))
        {
          continue; // the face must contain n and not be a cut face
        }
        for (int b = a + 1; b < k; ++b)
        {
          const auto& vb = this->T[star[b]];
          int shared = 0;
          for (int j : FaceVerts[fa])
          {
            shared += std::find(vb.begin(), vb.end(), va[j]) != vb.end() ? 1 : 0;
          }
          if (shared == 3)
          {
            parent[find(a)] = find(b);
          }
        }
      }
    }
    // Components: the one with the lowest tet keeps n, the others get copies.
    std::vector<int> root(k);
    for (int a = 0; a < k; ++a)
    {
      root[a] = find(a);
    }
    const int keep = root[0];
    for (int a = 0; a < k; ++a)
    {
      if (root[a] != keep && root[a] == a)
      {
        this->SplitPairs.emplace_back(star[0], star[a]);
      }
    }
    std::vector<std::pair<int, std::int64_t>> copyOf; // root -> new node
    for (int a = 0; a < k; ++a)
    {
      if (root[a] == keep)
      {
        continue;
      }
      std::int64_t q = -1;
      for (const auto& [rt, id] : copyOf)
      {
        q = rt == root[a] ? id : q;
      }
      if (q < 0)
      {
        q = this->GetNumberOfPoints();
        this->X0.push_back(this->X0[n]);
        this->X.push_back(this->X[n]);
        this->On.push_back(1);
        this->PointParent.push_back(this->PointParent[n]);
        if (!this->Fixed.empty())
        {
          this->Fixed.push_back(this->Fixed[n]);
        }
        this->Star.emplace_back();
        r.NewPoints.push_back({ n, -1, -1.0 });
        ++r.NodesDuplicated;
        copyOf.emplace_back(root[a], q);
      }
      auto v = this->T[star[a]];
      std::replace(v.begin(), v.end(), n, q);
      const std::uint8_t mask = this->FaceMask[star[a]];
      this->SetTet(star[a], v, r);
      this->FaceMask[star[a]] = mask;
    }
  }
}

int TetCutter::Pieces(std::vector<int>* pieceOfTet) const
{
  const auto nt = static_cast<std::int64_t>(this->T.size());
  std::vector<int> piece(nt, -1);
  int count = 0;
  std::vector<std::int64_t> stack;
  for (std::int64_t s = 0; s < nt; ++s)
  {
    if (piece[s] >= 0)
    {
      continue;
    }
    piece[s] = count;
    stack.assign(1, s);
    while (!stack.empty())
    {
      const std::int64_t t = stack.back();
      stack.pop_back();
      for (std::int64_t v : this->T[t])
      {
        for (std::int64_t n : this->Star[v])
        {
          if (piece[n] < 0)
          {
            piece[n] = count;
            stack.push_back(n);
          }
        }
      }
    }
    ++count;
  }
  if (pieceOfTet)
  {
    *pieceOfTet = std::move(piece);
  }
  return count;
}

int TetCutter::Search(std::int64_t a, std::int64_t b, std::vector<std::int64_t>& closed)
{
  // Two walks over tets sharing a node, from a and from b, the one that has
  // seen fewer tets going first: they meet (connected: every tet seen is in
  // one piece) or one runs out, and what it saw is a piece of its own. The
  // cost is the smaller of the two pieces, or about the path between a and
  // b around the cut, not the mesh.
  if (++this->SearchStamp >= 0x7fffffffu)
  {
    std::fill(this->SideMark.begin(), this->SideMark.end(), 0);
    this->SearchStamp = 1;
  }
  const std::uint32_t sa = 2 * this->SearchStamp, sb = sa + 1;
  if (this->SideMark.size() < this->T.size())
  {
    this->SideMark.resize(this->T.size(), 0);
  }
  std::vector<std::int64_t> qa{ a }, qb{ b };
  size_t ha = 0, hb = 0;
  this->SideMark[a] = sa;
  this->SideMark[b] = sb;
  while (ha < qa.size() && hb < qb.size())
  {
    const bool fromA = qa.size() <= qb.size();
    auto& q = fromA ? qa : qb;
    size_t& h = fromA ? ha : hb;
    const std::uint32_t mine = fromA ? sa : sb, theirs = fromA ? sb : sa;
    const std::int64_t t = q[h++];
    for (std::int64_t v : this->T[t])
    {
      for (std::int64_t n : this->Star[v])
      {
        if (this->SideMark[n] == theirs)
        {
          for (const auto* side : { &qa, &qb })
          {
            for (std::int64_t x : *side)
            {
              this->KnownMark[x] = this->KnownStamp;
            }
          }
          return 0;
        }
        if (this->SideMark[n] != mine)
        {
          this->SideMark[n] = mine;
          q.push_back(n);
        }
      }
    }
  }
  const bool aClosed = ha >= qa.size();
  closed = aClosed ? qa : qb;
  return aClosed ? 1 : 2;
}

void TetCutter::Component(std::int64_t seed, std::vector<std::int64_t>& piece)
{
  this->SideMark.resize(this->T.size(), 0);
  if (++this->SearchStamp >= 0x7fffffffu)
  {
    std::fill(this->SideMark.begin(), this->SideMark.end(), 0);
    this->SearchStamp = 1;
  }
  const std::uint32_t s = 2 * this->SearchStamp;
  piece.assign(1, seed);
  this->SideMark[seed] = s;
  for (size_t h = 0; h < piece.size(); ++h)
  {
    for (std::int64_t v : this->T[piece[h]])
    {
      for (std::int64_t n : this->Star[v])
      {
        if (this->SideMark[n] != s)
        {
          this->SideMark[n] = s;
          piece.push_back(n);
        }
      }
    }
  }
}

void TetCutter::HandleFragments(StepResult& r)
{
  // Only the places this step separated can have cut a piece off: for each
  // (tet on one side, tet on the other) pair, are they still connected?
  const auto nt = this->T.size();
  this->KnownMark.resize(nt, 0);
  this->FragmentMark.resize(nt, 0);
  if (++this->KnownStamp == 0)
  {
    std::fill(this->KnownMark.begin(), this->KnownMark.end(), 0);
    std::fill(this->FragmentMark.begin(), this->FragmentMark.end(), 0);
    this->KnownStamp = 1;
  }
  auto anchored = [this](const std::vector<std::int64_t>& piece)
  {
    for (std::int64_t t : piece)
    {
      for (std::int64_t v : this->T[t])
      {
        if (!this->Fixed.empty() && this->Fixed[v])
        {
          return true;
        }
      }
    }
    return false;
  };
  std::vector<std::int64_t> gone, closed, other;
  for (const auto& [a, b] : this->SplitPairs)
  {
    if (a >= static_cast<std::int64_t>(nt) || b >= static_cast<std::int64_t>(nt) ||
      (this->KnownMark[a] == this->KnownStamp && this->KnownMark[b] == this->KnownStamp) ||
      this->FragmentMark[a] == this->KnownStamp || this->FragmentMark[b] == this->KnownStamp)
    {
      continue;
    }
    const int side = this->Search(a, b, closed);
    if (side == 0)
    {
      continue;
    }
    // Without fixed nodes the closed side (never the larger) is the
    // fragment; with them, whichever side holds none.
    const std::vector<std::int64_t>* fragment = nullptr;
    if (this->Fixed.empty() || !anchored(closed))
    {
      fragment = &closed;
    }
    else
    {
      this->Component(side == 1 ? b : a, other);
      fragment = anchored(other) ? nullptr : &other;
    }
    if (!fragment)
    {
      continue;
    }
    ++r.Fragments;
    for (std::int64_t t : *fragment)
    {
      this->FragmentMark[t] = this->KnownStamp;
      gone.push_back(t);
    }
  }
  this->SplitPairs.clear();
  if (!this->S.RemoveFragments || gone.empty())
  {
    return;
  }
  std::sort(gone.rbegin(), gone.rend());
  gone.erase(std::unique(gone.begin(), gone.end()), gone.end());
  for (std::int64_t t : gone)
  {
    const auto& v = this->T[t];
    r.VolumeRemoved +=
      Volume6(this->X0[v[0]], this->X0[v[1]], this->X0[v[2]], this->X0[v[3]]) / 6.0;
    this->RemoveTet(t, r);
    ++r.FragmentTetsRemoved;
  }
}

double TetCutter::FractionInside(const Blade& blade, int samples) const
{
  if (samples < 1 || this->Cand.empty())
  {
    return 0.0;
  }
  const auto nt = static_cast<std::int64_t>(this->T.size());
  int in = 0;
  for (int k = 0; k < samples; ++k)
  {
    const double u = samples == 1 ? 0.5 : static_cast<double>(k) / (samples - 1);
    const glm::dvec3 p = blade.A + u * (blade.B - blade.A);
    for (std::int64_t t : this->Cand)
    {
      if (t >= nt)
      {
        continue;
      }
      const auto& v = this->T[t];
      const glm::dvec3 q[4] = { this->X[v[0]], this->X[v[1]], this->X[v[2]], this->X[v[3]] };
      bool inside = true;
      for (int f = 0; f < 4 && inside; ++f)
      {
        inside = Volume6(q[FaceVerts[f][0]], q[FaceVerts[f][1]], q[FaceVerts[f][2]], p) <= 0;
      }
      if (inside)
      {
        ++in;
        break;
      }
    }
  }
  return static_cast<double>(in) / samples;
}

double TetCutter::RestVolume() const
{
  double v = 0;
  for (const auto& t : this->T)
  {
    v += Volume6(this->X0[t[0]], this->X0[t[1]], this->X0[t[2]], this->X0[t[3]]) / 6.0;
  }
  return v;
}

double TetCutter::MinDihedralDeg() const
{
  double m = 180;
  for (const auto& t : this->T)
  {
    m = std::min(m, MinDihedral(this->X0[t[0]], this->X0[t[1]], this->X0[t[2]], this->X0[t[3]]));
  }
  return m;
}

void TetCutter::BoundaryFaces(
  std::vector<std::array<std::int64_t, 3>>& faces, std::vector<std::uint8_t>* cut) const
{
  faces.clear();
  if (cut)
  {
    cut->clear();
  }
  for (std::int64_t t = 0; t < static_cast<std::int64_t>(this->T.size()); ++t)
  {
    for (int f = 0; f < 4; ++f)
    {
      if (this->NeighbourAcross(t, f) >= 0)
      {
        continue;
      }
      const auto& v = this->T[t];
      faces.push_back({ v[FaceVerts[f][0]], v[FaceVerts[f][1]], v[FaceVerts[f][2]] });
      if (cut)
      {
        cut->push_back((this->FaceMask[t] >> f) & 1u);
      }
    }
  }
}
} // namespace hss::cut
