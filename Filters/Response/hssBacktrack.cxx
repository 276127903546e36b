#include "hssBacktrack.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hss::response
{
using glm::dvec3;

namespace
{
bool InTet(const dvec3& p, const dvec3& a, const dvec3& b, const dvec3& c, const dvec3& d)
{
  const double v = glm::dot(b - a, glm::cross(c - a, d - a));
  if (v == 0 || !std::isfinite(v))
  {
    return false;
  }
  const double w1 = glm::dot(p - a, glm::cross(c - a, d - a)) / v;
  const double w2 = glm::dot(b - a, glm::cross(p - a, d - a)) / v;
  const double w3 = glm::dot(b - a, glm::cross(c - a, p - a)) / v;
  const double w0 = 1.0 - w1 - w2 - w3;
  return w0 >= 0 && w1 >= 0 && w2 >= 0 && w3 >= 0;
}

/// Closest point of triangle (a, b, c) to p, as barycentric weights (Ericson).
void ClosestOnTriangle(const dvec3& p, const dvec3& a, const dvec3& b, const dvec3& c, double w[3])
{
  const dvec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0)
  {
    w[0] = 1, w[1] = 0, w[2] = 0;
    return;
  }
  const dvec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3)
  {
    w[0] = 0, w[1] = 1, w[2] = 0;
    return;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0)
  {
    const double v = d1 / (d1 - d3);
    w[0] = 1 - v, w[1] = v, w[2] = 0;
    return;
  }
  const dvec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6)
  {
    w[0] = 0, w[1] = 0, w[2] = 1;
    return;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0)
  {
    const double v = d2 / (d2 - d6);
    w[0] = 1 - v, w[1] = 0, w[2] = v;
    return;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
  {
    const double v = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    w[0] = 0, w[1] = 1 - v, w[2] = v;
    return;
  }
  const double den = 1.0 / (va + vb + vc);
  const double v = vb * den, u = vc * den;
  w[0] = 1 - v - u, w[1] = v, w[2] = u;
}
} // namespace

std::uint64_t SurfaceQuery::Key(long i, long j, long k) const
{
  const auto m = [](long v) { return static_cast<std::uint64_t>(v + (1L << 20)) & 0x1FFFFFu; };
  return (m(i) << 42) | (m(j) << 21) | m(k);
}

void SurfaceQuery::CellRange(const dvec3& lo, const dvec3& hi, long r[6]) const
{
  for (int c = 0; c < 3; ++c)
  {
    const double a = std::floor((lo[c] - this->Origin[c]) / this->Cell);
    const double b = std::floor((hi[c] - this->Origin[c]) / this->Cell);
    r[c] = static_cast<long>(std::max(-1e6, std::min(1e6, a)));
    r[c + 3] = static_cast<long>(std::max(-1e6, std::min(1e6, b)));
  }
}

namespace
{
std::uint64_t Mix(std::uint64_t k)
{
  k ^= k >> 33;
  k *= 0xff51afd7ed558ccdULL;
  k ^= k >> 33;
  return k;
}
} // namespace

void SurfaceQuery::CellHash::Link()
{
  const size_t n = this->Keys.size();
  size_t size = 16;
  while (size < 2 * n)
  {
    size *= 2;
  }
  if (this->Head.size() < size)
  {
    this->Head.assign(size, -1);
    this->HeadStamp.assign(size, 0);
    this->Stamp = 0;
  }
  this->Mask = size - 1;
  if (++this->Stamp == 0)
  {
    std::fill(this->HeadStamp.begin(), this->HeadStamp.end(), 0);
    this->Stamp = 1;
  }
  this->Next.resize(n);
  for (size_t e = 0; e < n; ++e)
  {
    const std::uint64_t b = Mix(this->Keys[e]) & this->Mask;
    this->Next[e] = this->HeadStamp[b] == this->Stamp ? this->Head[b] : -1;
    this->Head[b] = static_cast<std::int64_t>(e);
    this->HeadStamp[b] = this->Stamp;
  }
}

template<typename F>
void SurfaceQuery::ForCells(const CellHash& hash, const long r[6], F&& f) const
{
  for (std::int64_t id : hash.Big)
  {
    f(id);
  }
  if (hash.Keys.empty())
  {
    return;
  }
  for (long k = r[2]; k <= r[5]; ++k)
  {
    for (long j = r[1]; j <= r[4]; ++j)
    {
      for (long i = r[0]; i <= r[3]; ++i)
      {
        const std::uint64_t key = this->Key(i, j, k);
        const std::uint64_t b = Mix(key) & hash.Mask;
        if (hash.HeadStamp[b] != hash.Stamp)
        {
          continue;
        }
        for (std::int64_t e = hash.Head[b]; e >= 0; e = hash.Next[e])
        {
          if (hash.Keys[e] == key)
          {
            f(hash.Ids[e]);
          }
        }
      }
    }
  }
}

void SurfaceQuery::Build(const glm::dvec3* points, const std::int64_t* tets,
  std::int64_t numberOfTets, const std::vector<std::array<std::int64_t, 3>>& surface,
  double cellSize, const glm::dvec3* lo, const glm::dvec3* hi)
{
  this->Points = points;
  this->Tets = tets;
  this->Surface = &surface;
  this->Cell = cellSize > 0 && std::isfinite(cellSize) ? cellSize : 1.0;
  this->TetCells.Clear();
  this->TriCells.Clear();
  this->KeptTris.clear();
  this->Origin = lo ? *lo : dvec3(0.0);
  auto overlaps = [&](const dvec3& a, const dvec3& b)
  {
    return !lo ||
      (a.x <= hi->x && b.x >= lo->x && a.y <= hi->y && b.y >= lo->y && a.z <= hi->z &&
        b.z >= lo->z);
  };
  auto insert = [&](CellHash& list, const dvec3& a, const dvec3& b, std::int64_t id)
  {
    long r[6];
    this->CellRange(a, b, r);
    // Elements over more than 64 cells (huge or degenerate input) go to a
    // list every query visits: bounded cost, still exact.
    const double cells =
      double(r[3] - r[0] + 1) * double(r[4] - r[1] + 1) * double(r[5] - r[2] + 1);
    if (!(cells <= 64))
    {
      list.Big.push_back(id);
      return;
    }
    for (long k = r[2]; k <= r[5]; ++k)
      for (long j = r[1]; j <= r[4]; ++j)
        for (long i = r[0]; i <= r[3]; ++i)
        {
          list.Keys.push_back(this->Key(i, j, k));
          list.Ids.push_back(id);
        }
  };
  for (std::int64_t t = 0; t < numberOfTets; ++t)
  {
    dvec3 a(points[tets[4 * t]]), b = a;
    for (int k = 1; k < 4; ++k)
    {
      a = glm::min(a, points[tets[4 * t + k]]);
      b = glm::max(b, points[tets[4 * t + k]]);
    }
    if (overlaps(a, b))
    {
      insert(this->TetCells, a, b, t);
    }
  }
  for (std::int64_t s = 0; s < static_cast<std::int64_t>(surface.size()); ++s)
  {
    dvec3 a(points[surface[s][0]]), b = a;
    for (int k = 1; k < 3; ++k)
    {
      a = glm::min(a, points[surface[s][k]]);
      b = glm::max(b, points[surface[s][k]]);
    }
    if (overlaps(a, b))
    {
      insert(this->TriCells, a, b, s);
      this->KeptTris.push_back(s);
    }
  }
  this->TetCells.Link();
  this->TriCells.Link();
  this->Seen.assign(surface.size(), -1);
}

bool SurfaceQuery::Inside(const dvec3& p) const
{
  long r[6];
  this->CellRange(p, p, r);
  bool inside = false;
  this->ForCells(this->TetCells, r,
    [&](std::int64_t t)
    {
      if (!inside)
      {
        const std::int64_t* v = this->Tets + 4 * t;
        inside =
          InTet(p, this->Points[v[0]], this->Points[v[1]], this->Points[v[2]], this->Points[v[3]]);
      }
    });
  return inside;
}

dvec3 SurfaceQuery::Normal(std::int64_t tri) const
{
  const auto& s = (*this->Surface)[tri];
  const dvec3 n =
    glm::cross(this->Points[s[1]] - this->Points[s[0]], this->Points[s[2]] - this->Points[s[0]]);
  const double l = glm::length(n);
  return l > 0 ? n / l : dvec3(0.0);
}

dvec3 SurfaceQuery::SurfacePoint(std::int64_t tri, const double bary[3]) const
{
  const auto& s = (*this->Surface)[tri];
  return bary[0] * this->Points[s[0]] + bary[1] * this->Points[s[1]] + bary[2] * this->Points[s[2]];
}

bool SurfaceQuery::FirstCrossing(
  const dvec3& a, const dvec3& b, double& tBest, std::int64_t& triBest, double bary[3]) const
{
  long r[6];
  this->CellRange(glm::min(a, b), glm::max(a, b), r);
  const double cells = double(r[3] - r[0] + 1) * double(r[4] - r[1] + 1) * double(r[5] - r[2] + 1);
  ++this->Stamp;
  tBest = 2.0;
  triBest = -1;
  const dvec3 d = b - a;
  auto test = [&](std::int64_t s)
  {
    if (this->Seen[s] == this->Stamp)
    {
      return;
    }
    this->Seen[s] = this->Stamp;
    const auto& tri = (*this->Surface)[s];
    const dvec3 p0 = this->Points[tri[0]], e1 = this->Points[tri[1]] - p0,
                e2 = this->Points[tri[2]] - p0;
    // Moller-Trumbore, both facings (a tunnelling vertex leaves through a back face).
    const dvec3 pv = glm::cross(d, e2);
    const double det = glm::dot(e1, pv);
    if (det == 0 || !std::isfinite(det))
    {
      return;
    }
    const dvec3 tv = a - p0;
    const double u = glm::dot(tv, pv) / det;
    if (u < 0 || u > 1)
    {
      return;
    }
    const dvec3 qv = glm::cross(tv, e1);
    const double v = glm::dot(d, qv) / det;
    if (v < 0 || u + v > 1)
    {
      return;
    }
    const double t = glm::dot(e2, qv) / det;
    // Entering only: motion against the outward normal.
    if (t >= 0 && t <= 1 && t < tBest && glm::dot(glm::cross(e1, e2), d) < 0)
    {
      tBest = t;
      triBest = s;
      bary[0] = 1 - u - v;
      bary[1] = u;
      bary[2] = v;
    }
  };
  if (cells > static_cast<double>(this->KeptTris.size()))
  {
    for (std::int64_t s : this->KeptTris)
    {
      test(s);
    }
  }
  else
  {
    this->ForCells(this->TriCells, r, test);
  }
  return triBest >= 0;
}

bool SurfaceQuery::Nearest(const dvec3& p, std::int64_t& triBest, double bary[3]) const
{
  double best = 1e300;
  triBest = -1;
  for (std::int64_t s : this->KeptTris)
  {
    const auto& tri = (*this->Surface)[s];
    double w[3];
    ClosestOnTriangle(p, this->Points[tri[0]], this->Points[tri[1]], this->Points[tri[2]], w);
    const dvec3 q =
      w[0] * this->Points[tri[0]] + w[1] * this->Points[tri[1]] + w[2] * this->Points[tri[2]];
    const double d2 = glm::dot(q - p, q - p);
    if (d2 < best)
    {
      best = d2;
      triBest = s;
      bary[0] = w[0], bary[1] = w[1], bary[2] = w[2];
    }
  }
  return triBest >= 0;
}

BacktrackResult Backtrack(
  const SurfaceQuery& query, const dvec3& from, const dvec3& to, const BacktrackSettings& settings)
{
  BacktrackResult r;
  const double length = glm::length(to - from);
  if (!query.Inside(to))
  {
    // Tunnelling: the vertex may have crossed the object within one step.
    double t;
    if (length > 0 && query.FirstCrossing(from, to, t, r.Face, r.Bary))
    {
      r.Hit = r.Tunnelled = true;
      r.Point = from + t * (to - from);
      r.Normal = query.Normal(r.Face);
      r.Depth = (1 - t) * length;
    }
    return r;
  }
  r.Hit = true;
  dvec3 lo = from, hi = to;
  if (query.Inside(from) || !(length > 0))
  {
    // No collision-free start: fall back on the nearest surface point.
    if (query.Nearest(to, r.Face, r.Bary))
    {
      r.Normal = query.Normal(r.Face);
      r.Point = query.SurfacePoint(r.Face, r.Bary);
      r.Depth = glm::length(to - r.Point);
    }
    r.Hit = r.Face >= 0;
    r.ErrorBound = 0;
    return r;
  }
  const int steps = std::max(0, std::min(settings.StepAmount, 60));
  int k = 0;
  for (; k < steps; ++k)
  {
    if (settings.Epsilon > 0 && glm::length(hi - lo) < settings.Epsilon)
    {
      break;
    }
    const dvec3 mid = 0.5 * (lo + hi);
    if (query.Inside(mid))
    {
      hi = mid;
    }
    else
    {
      lo = mid;
    }
  }
  r.Steps = k;
  r.ErrorBound = length * std::ldexp(1.0, -k);
  r.Point = 0.5 * (lo + hi);
  r.Depth = glm::length(to - r.Point);
  double t;
  if (query.FirstCrossing(lo, hi, t, r.Face, r.Bary) ||
    query.FirstCrossing(from, to, t, r.Face, r.Bary) || query.Nearest(r.Point, r.Face, r.Bary))
  {
    r.Normal = query.Normal(r.Face);
  }
  return r;
}
} // namespace hss::response
