#include "hssXpbdKernels.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace hss::deform::xpbd
{
using glm::dvec3;

namespace
{
// A range is swept as Streams interleaved runs (c, c + len, c + 2 len, ...
// then c + 1, ...): consecutive constraints of one run share vertices (the
// packed order is spatial), those of different runs rarely do, so the core
// overlaps Streams projections instead of waiting on each one's stores. The
// order is fixed, so this is one Gauss-Seidel order like the plain one.
constexpr std::size_t Streams = 2;

template<class F>
inline void Interleaved(std::size_t begin, std::size_t end, F&& f)
{
  if (end <= begin)
  {
    return;
  }
  const std::size_t len = (end - begin + Streams - 1) / Streams;
  for (std::size_t i = 0; i < len; ++i)
  {
    for (std::size_t s = 0; s < Streams; ++s)
    {
      const std::size_t c = begin + s * len + i;
      if (c < end)
      {
        f(c);
      }
    }
  }
}
} // namespace

void ProjectEdges(const Edge* edges, const double* ef, double* lambda, std::size_t begin,
  std::size_t end, dvec3* x, const double* w)
{
  Interleaved(begin, end,
    [&](std::size_t c)
    {
      const Edge& e = edges[c];
      if (e.I < 0)
      {
        return;
      }
      const dvec3 d = x[e.J] - x[e.I];
      const double L2 = glm::dot(d, d);
      if (!(L2 > 0))
      {
        return;
      }
      const double invL = 1.0 / std::sqrt(L2);
      const double dl = (e.Rest - L2 * invL - ef[2 * c] * lambda[c]) * ef[2 * c + 1];
      lambda[c] += dl;
      const dvec3 corr = (dl * invL) * d;
      x[e.I] -= w[e.I] * corr;
      x[e.J] += w[e.J] * corr;
    });
}

void ProjectTets(const Tet* tets, double invH2, double* lambda, std::size_t begin, std::size_t end,
  dvec3* x, const double* w)
{
  Interleaved(begin, end,
    [&](std::size_t c)
    {
      const Tet& t = tets[c];
      if (t.V[0] < 0)
      {
        return;
      }
      const dvec3 x0 = x[t.V[0]];
      const dvec3 a = x[t.V[1]] - x0, b = x[t.V[2]] - x0, cc = x[t.V[3]] - x0;
      const dvec3 g1 = glm::cross(b, cc), g2 = glm::cross(cc, a), g3 = glm::cross(a, b);
      const dvec3 g0 = -(g1 + g2 + g3);
      // C = (V - V0) / V0 with V = a.(b x c) / 6; gradient g_k / (6 V0).
      const double C = glm::dot(a, g1) * t.InvRest6 - 1.0;
      const double w0 = w[t.V[0]], w1 = w[t.V[1]], w2 = w[t.V[2]], w3 = w[t.V[3]];
      const double denom = t.InvRest6 * t.InvRest6 *
        (w0 * glm::dot(g0, g0) + w1 * glm::dot(g1, g1) + w2 * glm::dot(g2, g2) +
          w3 * glm::dot(g3, g3));
      const double alpha = t.Compliance * invH2;
      const double dl = (-C - alpha * lambda[c]) / (denom + alpha);
      if (!std::isfinite(dl))
      {
        return;
      }
      lambda[c] += dl;
      const double f = dl * t.InvRest6;
      x[t.V[0]] += (w0 * f) * g0;
      x[t.V[1]] += (w1 * f) * g1;
      x[t.V[2]] += (w2 * f) * g2;
      x[t.V[3]] += (w3 * f) * g3;
    });
}

void ProjectTris(const Tri* tris, double invH2, double* lambda, std::size_t begin, std::size_t end,
  dvec3* x, const double* w)
{
  Interleaved(begin, end,
    [&](std::size_t c)
    {
      const Tri& t = tris[c];
      if (t.V[0] < 0)
      {
        return;
      }
      const dvec3 p0 = x[t.V[0]], p1 = x[t.V[1]], p2 = x[t.V[2]];
      const dvec3 nrm = glm::cross(p1 - p0, p2 - p0);
      const double len2 = glm::dot(nrm, nrm);
      if (!(len2 > 0))
      {
        return;
      }
      // C = (A - A0) / A0, A = |n| / 2; gradient (u x edge) / (2 A0).
      const double len = std::sqrt(len2);
      const dvec3 u = nrm * (1.0 / len);
      const dvec3 g0 = glm::cross(u, p2 - p1), g1 = glm::cross(u, p0 - p2),
                  g2 = glm::cross(u, p1 - p0);
      const double s = 0.5 * t.InvRest;
      const double C = len * s - 1.0;
      const double w0 = w[t.V[0]], w1 = w[t.V[1]], w2 = w[t.V[2]];
      const double denom =
        s * s * (w0 * glm::dot(g0, g0) + w1 * glm::dot(g1, g1) + w2 * glm::dot(g2, g2));
      const double alpha = t.Compliance * invH2;
      const double dl = (-C - alpha * lambda[c]) / (denom + alpha);
      if (!std::isfinite(dl))
      {
        return;
      }
      lambda[c] += dl;
      const double f = dl * s;
      x[t.V[0]] += (w0 * f) * g0;
      x[t.V[1]] += (w1 * f) * g1;
      x[t.V[2]] += (w2 * f) * g2;
    });
}

__attribute__((flatten)) void ProjectFemTets(const FemTet* tets, double invH2, double* lambda,
  std::size_t begin, std::size_t end, dvec3* x, const double* w)
{
  // In plain order: an element's arithmetic is long enough for the core to
  // overlap the next one's loads, and interleaved runs measured slower.
  for (std::size_t c = begin; c < end; ++c)
  {
    ProjectFemTet(tets[c], invH2, lambda[c], x, w);
  }
}

void PartitionVertices(const dvec3* x, std::size_t n, const std::vector<double>& weight,
  const std::vector<std::uint8_t>& eligible, std::vector<std::int8_t>& part)
{
  part.assign(n, -1);
  dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  std::vector<std::int32_t> ids;
  for (std::size_t v = 0; v < n; ++v)
  {
    if (eligible[v])
    {
      lo = glm::min(lo, x[v]);
      hi = glm::max(hi, x[v]);
      ids.push_back(static_cast<std::int32_t>(v));
    }
  }
  if (ids.empty())
  {
    return;
  }
  const dvec3 size = hi - lo;
  const int axis = size.x >= size.y && size.x >= size.z ? 0 : (size.y >= size.z ? 1 : 2);
  // Sorted along the axis (ties by id: deterministic), the first half of
  // the weight is part 0.
  std::sort(ids.begin(), ids.end(),
    [&](std::int32_t a, std::int32_t b)
    { return x[a][axis] < x[b][axis] || (x[a][axis] == x[b][axis] && a < b); });
  double total = 0;
  for (std::int32_t v : ids)
  {
    total += weight[v];
  }
  double sum = 0;
  for (std::int32_t v : ids)
  {
    part[v] = sum < 0.5 * total ? 0 : 1;
    sum += weight[v];
  }
}

void Schedule(const std::vector<std::int32_t>& ids, int k, const std::vector<std::int8_t>& part,
  std::vector<std::int32_t>& order, Groups& groups)
{
  const std::size_t count = k > 0 ? ids.size() / k : 0;
  // Group of each constraint: the part all its vertices share, else serial.
  std::vector<std::int8_t> group(count, Parts);
  std::size_t inGroup[Parts + 1] = {};
  for (std::size_t c = 0; c < count; ++c)
  {
    const std::int32_t* v = ids.data() + k * c;
    int g = v[0] >= 0 && static_cast<std::size_t>(v[0]) < part.size() ? part[v[0]] : -1;
    for (int j = 1; j < k && g >= 0; ++j)
    {
      g = v[j] >= 0 && static_cast<std::size_t>(v[j]) < part.size() && part[v[j]] == g ? g : -1;
    }
    group[c] = static_cast<std::int8_t>(g < 0 ? Parts : g);
    ++inGroup[group[c]];
  }
  // Stable in the index within a group: the packed order (and so the
  // order two models that differ by a local edit sweep in) is kept.
  groups[0] = 0;
  for (int g = 1; g <= Parts; ++g)
  {
    groups[g] = groups[g - 1] + inGroup[g - 1];
  }
  std::size_t next[Parts + 1];
  std::copy(groups.begin(), groups.end(), next);
  order.assign(count, 0);
  for (std::size_t c = 0; c < count; ++c)
  {
    order[next[group[c]]++] = static_cast<std::int32_t>(c);
  }
}
} // namespace hss::deform::xpbd
