#include "hssExcisionScore.h"

#include "hssTetCut.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <ostream>

namespace hss::score
{
using glm::dvec3;

namespace
{
dvec3 P(const OrganState& m, std::int64_t i)
{
  return dvec3(m.Points[3 * i], m.Points[3 * i + 1], m.Points[3 * i + 2]);
}

std::int64_t NumberOfPoints(const OrganState& m)
{
  return static_cast<std::int64_t>(m.Points.size() / 3);
}

/// Ericson, Real-Time Collision Detection 5.1.5.
dvec3 ClosestOnTriangle(const dvec3& p, const dvec3& a, const dvec3& b, const dvec3& c)
{
  const dvec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0)
    return a;
  const dvec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3)
    return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0)
    return a + (d1 / (d1 - d3)) * ab;
  const dvec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6)
    return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0)
    return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0))
  {
    // A degenerate triangle: its longest edge.
    dvec3 best = a;
    double bd = 1e300;
    const dvec3 e[3][2] = { { a, b }, { b, c }, { c, a } };
    for (const auto& s : e)
    {
      const dvec3 d = s[1] - s[0];
      const double l2 = glm::dot(d, d);
      const double t = l2 > 0 ? std::clamp(glm::dot(p - s[0], d) / l2, 0.0, 1.0) : 0.0;
      const dvec3 q = s[0] + t * d;
      if (glm::dot(q - p, q - p) < bd)
        bd = glm::dot(q - p, q - p), best = q;
    }
    return best;
  }
  const double v = vb / denom, w = vc / denom;
  return a + ab * v + ac * w;
}

/// Ericson 5.1.9: squared distance between segments p1q1 and p2q2.
double SegmentDistance2(const dvec3& p1, const dvec3& q1, const dvec3& p2, const dvec3& q2)
{
  const dvec3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = glm::dot(d1, d1), e = glm::dot(d2, d2), f = glm::dot(d2, r);
  double s = 0, t = 0;
  const double eps = 1e-300;
  if (a <= eps && e <= eps)
    return glm::dot(r, r);
  if (a <= eps)
    t = std::clamp(f / e, 0.0, 1.0);
  else
  {
    const double c = glm::dot(d1, r);
    if (e <= eps)
      s = std::clamp(-c / a, 0.0, 1.0);
    else
    {
      const double b = glm::dot(d1, d2), denom = a * e - b * b;
      s = denom > 0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0)
        t = 0, s = std::clamp(-c / a, 0.0, 1.0);
      else if (t > 1)
        t = 1, s = std::clamp((b - c) / a, 0.0, 1.0);
    }
  }
  const dvec3 c1 = p1 + d1 * s, c2 = p2 + d2 * t;
  return glm::dot(c1 - c2, c1 - c2);
}

/// Whether segment pq meets triangle abc (Moller-Trumbore, both sides).
bool SegmentMeetsTriangle(
  const dvec3& p, const dvec3& q, const dvec3& a, const dvec3& b, const dvec3& c)
{
  const dvec3 d = q - p, e1 = b - a, e2 = c - a;
  const dvec3 h = glm::cross(d, e2);
  const double det = glm::dot(e1, h);
  const double scale = glm::length(e1) * glm::length(e2) * glm::length(d);
  if (!(std::abs(det) > 1e-14 * scale))
    return false; // parallel: the edge distances decide
  const double inv = 1.0 / det;
  const dvec3 s = p - a;
  const double u = glm::dot(s, h) * inv;
  if (u < 0 || u > 1)
    return false;
  const dvec3 qv = glm::cross(s, e1);
  const double v = glm::dot(d, qv) * inv;
  if (v < 0 || u + v > 1)
    return false;
  const double t = glm::dot(e2, qv) * inv;
  return t >= 0 && t <= 1;
}

double TetVolume(const dvec3& a, const dvec3& b, const dvec3& c, const dvec3& d)
{
  return std::abs(glm::dot(glm::cross(b - a, c - a), d - a)) / 6.0;
}

double Area(const dvec3& a, const dvec3& b, const dvec3& c)
{
  return 0.5 * glm::length(glm::cross(b - a, c - a));
}

struct UnionFind
{
  std::vector<std::int64_t> Parent;
  explicit UnionFind(std::int64_t n)
    : Parent(static_cast<size_t>(n))
  {
    std::iota(this->Parent.begin(), this->Parent.end(), 0);
  }
  std::int64_t Find(std::int64_t x)
  {
    while (this->Parent[x] != x)
      x = this->Parent[x] = this->Parent[this->Parent[x]];
    return x;
  }
  void Join(std::int64_t a, std::int64_t b) { this->Parent[this->Find(a)] = this->Find(b); }
};

bool Finite(const dvec3& v)
{
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
} // namespace

std::vector<std::array<std::int64_t, 3>> BoundaryTriangles(const std::vector<std::int64_t>& tets)
{
  struct Face
  {
    std::array<std::int64_t, 3> Key, Tri;
  };
  std::vector<Face> faces;
  faces.reserve(tets.size());
  static const int F[4][3] = { { 1, 2, 3 }, { 0, 3, 2 }, { 0, 1, 3 }, { 0, 2, 1 } };
  for (size_t t = 0; t + 3 < tets.size(); t += 4)
    for (const auto& f : F)
    {
      Face x;
      x.Tri = { tets[t + f[0]], tets[t + f[1]], tets[t + f[2]] };
      x.Key = x.Tri;
      std::sort(x.Key.begin(), x.Key.end());
      faces.push_back(x);
    }
  std::sort(faces.begin(), faces.end(), [](const Face& a, const Face& b) { return a.Key < b.Key; });
  std::vector<std::array<std::int64_t, 3>> out;
  for (size_t i = 0; i < faces.size();)
  {
    size_t j = i + 1;
    while (j < faces.size() && faces[j].Key == faces[i].Key)
      ++j;
    if (j == i + 1)
      out.push_back(faces[i].Tri);
    i = j;
  }
  return out;
}

std::vector<std::uint8_t> CutSurfaceFlags(
  const hss::cut::TetCutter* cutter, const std::vector<std::array<std::int64_t, 3>>& surface)
{
  std::vector<std::uint8_t> flags(surface.size(), 0);
  if (!cutter)
    return flags;
  // The cut faces as sorted point triples (bit f of a tet's mask: the face
  // opposite its vertex f), looked up for each surface triangle.
  static const int F[4][3] = { { 1, 2, 3 }, { 0, 3, 2 }, { 0, 1, 3 }, { 0, 2, 1 } };
  std::vector<std::array<std::int64_t, 3>> cut;
  for (std::int64_t t = 0; t < cutter->GetNumberOfTets(); ++t)
  {
    const std::uint8_t mask = cutter->CutFaceMask()[t];
    for (int f = 0; f < 4 && mask; ++f)
      if ((mask >> f) & 1u)
      {
        const auto& v = cutter->Tets()[t];
        std::array<std::int64_t, 3> k = { v[F[f][0]], v[F[f][1]], v[F[f][2]] };
        std::sort(k.begin(), k.end());
        cut.push_back(k);
      }
  }
  std::sort(cut.begin(), cut.end());
  for (size_t i = 0; i < surface.size(); ++i)
  {
    std::array<std::int64_t, 3> k = surface[i];
    std::sort(k.begin(), k.end());
    flags[i] = std::binary_search(cut.begin(), cut.end(), k) ? 1 : 0;
  }
  return flags;
}

double MeshVolume(const OrganState& m)
{
  double v = 0;
  for (size_t t = 0; t + 3 < m.Tets.size(); t += 4)
    v += TetVolume(P(m, m.Tets[t]), P(m, m.Tets[t + 1]), P(m, m.Tets[t + 2]), P(m, m.Tets[t + 3]));
  return v;
}

double MeanEdge(const OrganState& m)
{
  double sum = 0;
  std::int64_t n = 0;
  for (size_t t = 0; t + 3 < m.Tets.size(); t += 4)
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b)
      {
        sum += glm::length(P(m, m.Tets[t + a]) - P(m, m.Tets[t + b]));
        ++n;
      }
  return n ? sum / static_cast<double>(n) : 0.0;
}

double TriangleDistance(const dvec3 a[3], const dvec3 b[3])
{
  for (int i = 0; i < 3; ++i)
  {
    if (SegmentMeetsTriangle(a[i], a[(i + 1) % 3], b[0], b[1], b[2]) ||
      SegmentMeetsTriangle(b[i], b[(i + 1) % 3], a[0], a[1], a[2]))
      return 0;
  }
  double best2 = 1e300;
  for (int i = 0; i < 3; ++i)
  {
    const dvec3 qa = ClosestOnTriangle(a[i], b[0], b[1], b[2]);
    const dvec3 qb = ClosestOnTriangle(b[i], a[0], a[1], a[2]);
    best2 = std::min({ best2, glm::dot(qa - a[i], qa - a[i]), glm::dot(qb - b[i], qb - b[i]) });
    for (int j = 0; j < 3; ++j)
      best2 = std::min(best2, SegmentDistance2(a[i], a[(i + 1) % 3], b[j], b[(j + 1) % 3]));
  }
  return std::sqrt(best2);
}

bool InsideTets(const OrganState& m, const dvec3& p)
{
  for (size_t t = 0; t + 3 < m.Tets.size(); t += 4)
  {
    const dvec3 a = P(m, m.Tets[t]), b = P(m, m.Tets[t + 1]), c = P(m, m.Tets[t + 2]),
                d = P(m, m.Tets[t + 3]);
    const dvec3 lo = glm::min(glm::min(a, b), glm::min(c, d));
    const dvec3 hi = glm::max(glm::max(a, b), glm::max(c, d));
    if (p.x < lo.x || p.y < lo.y || p.z < lo.z || p.x > hi.x || p.y > hi.y || p.z > hi.z)
      continue;
    const double v = glm::dot(glm::cross(b - a, c - a), d - a);
    if (!(std::abs(v) > 0))
      continue;
    const double l1 = glm::dot(glm::cross(b - p, c - p), d - p) / v;
    const double l2 = glm::dot(glm::cross(p - a, c - a), d - a) / v;
    const double l3 = glm::dot(glm::cross(b - a, p - a), d - a) / v;
    const double l4 = 1 - l1 - l2 - l3;
    const double e = -1e-12;
    if (l1 >= e && l2 >= e && l3 >= e && l4 >= e)
      return true;
  }
  return false;
}

std::vector<std::int64_t> AttachedHostPoints(
  const OrganState& host, const OrganState& tumour, double reach)
{
  // As the simulation attaches them: each tumour point to its nearest host
  // point (the first of equals), when that is within reach.
  std::vector<std::int64_t> out;
  const std::int64_t nh = NumberOfPoints(host), nt = NumberOfPoints(tumour);
  for (std::int64_t t = 0; t < nt; ++t)
  {
    const dvec3 x = P(tumour, t);
    double best = 1e300;
    std::int64_t id = -1;
    for (std::int64_t h = 0; h < nh; ++h)
    {
      const dvec3 d = P(host, h) - x;
      const double d2 = glm::dot(d, d);
      if (d2 < best)
        best = d2, id = h;
    }
    if (id >= 0 && std::sqrt(best) <= reach)
      out.push_back(id);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

ExcisionGeometry MeasureExcision(const ExcisionInput& in)
{
  ExcisionGeometry g;
  const OrganState& host = in.Host;
  const OrganState& tum = in.Tumour;
  const std::int64_t nh = NumberOfPoints(host);
  // The host's pieces: points joined through tets; a piece holding a fixed
  // point is the kidney.
  UnionFind uf(nh);
  std::vector<std::uint8_t> used(static_cast<size_t>(nh), 0);
  for (size_t t = 0; t + 3 < host.Tets.size(); t += 4)
  {
    for (int k = 0; k < 4; ++k)
      used[host.Tets[t + k]] = 1;
    for (int k = 1; k < 4; ++k)
      uf.Join(host.Tets[t], host.Tets[t + k]);
  }
  std::vector<std::uint8_t> held(static_cast<size_t>(nh), 0), root(static_cast<size_t>(nh), 0);
  for (std::int64_t v = 0; v < nh && v < static_cast<std::int64_t>(in.HostFixed.size()); ++v)
    if (in.HostFixed[v] && used[v])
      held[uf.Find(v)] = 1;
  for (std::int64_t v = 0; v < nh; ++v)
    if (used[v])
      root[uf.Find(v)] = 1;
  for (std::int64_t v = 0; v < nh; ++v)
    g.Fragments += root[v] && !held[v] ? 1 : 0;
  // Separated: no attached point in a held piece (a point no tet uses any
  // more holds nothing).
  g.Separated = !in.Attached.empty();
  for (std::int64_t v : in.Attached)
    if (v >= 0 && v < nh && used[v] && held[uf.Find(v)])
      g.Separated = false;
  // Healthy tissue removed: the free pieces' tets outside the tumour, and
  // what cuts took out.
  double removed = std::max(0.0, std::isfinite(in.RemovedVolume) ? in.RemovedVolume : 0.0);
  for (size_t t = 0; t + 3 < host.Tets.size(); t += 4)
  {
    if (held[uf.Find(host.Tets[t])])
      continue;
    const dvec3 a = P(host, host.Tets[t]), b = P(host, host.Tets[t + 1]),
                c = P(host, host.Tets[t + 2]), d = P(host, host.Tets[t + 3]);
    if (!InsideTets(tum, 0.25 * (a + b + c + d)))
      removed += TetVolume(a, b, c, d);
  }
  g.HealthyRemoved = removed;
  // Breach: the tumour's own cut faces.
  for (size_t f = 0; f < tum.Surface.size() && f < tum.SurfaceCut.size(); ++f)
    if (tum.SurfaceCut[f])
    {
      const auto& s = tum.Surface[f];
      g.BreachArea += Area(P(tum, s[0]), P(tum, s[1]), P(tum, s[2]));
    }
  g.Breached = g.BreachArea > 0;
  // Margin: the host's cut faces against the tumour's surface (0 for a cut
  // face inside the tumour); bounding spheres skip far pairs.
  struct Sphere
  {
    dvec3 C;
    double R;
  };
  std::vector<Sphere> tumourSpheres(tum.Surface.size());
  for (size_t f = 0; f < tum.Surface.size(); ++f)
  {
    const auto& s = tum.Surface[f];
    const dvec3 a = P(tum, s[0]), b = P(tum, s[1]), c = P(tum, s[2]);
    const dvec3 m = (a + b + c) / 3.0;
    tumourSpheres[f] = { m,
      std::max({ glm::length(a - m), glm::length(b - m), glm::length(c - m) }) };
  }
  double margin = std::numeric_limits<double>::infinity();
  for (size_t f = 0; f < host.Surface.size() && f < host.SurfaceCut.size(); ++f)
  {
    if (!host.SurfaceCut[f])
      continue;
    ++g.HostCutFaces;
    const auto& s = host.Surface[f];
    const dvec3 a[3] = { P(host, s[0]), P(host, s[1]), P(host, s[2]) };
    if (!Finite(a[0]) || !Finite(a[1]) || !Finite(a[2]))
      continue;
    if (InsideTets(tum, (a[0] + a[1] + a[2]) / 3.0) || InsideTets(tum, a[0]))
    {
      margin = 0;
      break;
    }
    const dvec3 m = (a[0] + a[1] + a[2]) / 3.0;
    const double r =
      std::max({ glm::length(a[0] - m), glm::length(a[1] - m), glm::length(a[2] - m) });
    for (size_t t = 0; t < tum.Surface.size(); ++t)
    {
      if (glm::length(tumourSpheres[t].C - m) - r - tumourSpheres[t].R >= margin)
        continue;
      const auto& q = tum.Surface[t];
      const dvec3 b[3] = { P(tum, q[0]), P(tum, q[1]), P(tum, q[2]) };
      margin = std::min(margin, TriangleDistance(a, b));
    }
  }
  g.Margin = g.MarginMeshes = margin;
  // Lifted: the tumour's centroid (of its loaded points) against its rest.
  const std::int64_t n = std::min(NumberOfPoints(tum), in.TumourRestPoints);
  if (n > 0)
  {
    dvec3 c(0.0);
    for (std::int64_t i = 0; i < n; ++i)
      c += P(tum, i);
    c /= static_cast<double>(n);
    g.LiftedDistance = glm::length(c - in.TumourRestCentroid);
    g.Lifted = g.LiftedDistance >= in.LiftDistance;
  }
  return g;
}

void MotionTrack::Add(const dvec3& p, bool touching)
{
  if (!Finite(p))
    return;
  if (!this->Started)
  {
    this->Started = true;
    this->Last = this->Event = p;
    this->Touching = touching;
    return;
  }
  this->Path += glm::length(p - this->Last);
  this->Last = p;
  if (touching != this->Touching)
  {
    this->Straight += glm::length(p - this->Event);
    this->Event = p;
    this->Touching = touching;
  }
}

double MotionTrack::StraightLength() const
{
  return this->Straight + glm::length(this->Last - this->Event);
}

double MotionTrack::Economy() const
{
  return this->Path > 0 ? std::min(1.0, this->StraightLength() / this->Path) : 1.0;
}

void OverLimit::Add(double t, double value, double limit)
{
  if (!std::isfinite(t))
    return;
  const bool above = std::isfinite(value) && value > limit;
  if (this->Started && t > this->LastT && this->Above)
    this->Time += t - this->LastT;
  if (above && (!this->Started || !this->Above))
    ++this->Episodes;
  if (!this->Started || t > this->LastT)
    this->LastT = t;
  this->Above = above;
  this->Started = true;
}

namespace
{
void Number(std::ostream& os, double v)
{
  if (std::isfinite(v))
    os << v;
  else
    os << "null";
}
} // namespace

void WriteScoreJson(std::ostream& os, const ExcisionScore& s)
{
  const ExcisionGeometry& g = s.Geometry;
  const auto old = os.precision(9);
  os << "{\n  \"task\": \"" << s.Task << "\",\n";
  os << "  \"done\": " << (g.Done() ? "true" : "false") << ",\n";
  os << "  \"separated\": " << (g.Separated ? "true" : "false") << ",\n";
  os << "  \"lifted\": " << (g.Lifted ? "true" : "false") << ",\n";
  os << "  \"lifted_mm\": ";
  Number(os, 1e3 * g.LiftedDistance);
  os << ",\n  \"time_s\": ";
  Number(os, s.Time);
  os << ",\n  \"tumour_breached\": " << (g.Breached ? "true" : "false") << ",\n";
  os << "  \"breach_area_mm2\": ";
  Number(os, 1e6 * g.BreachArea);
  os << ",\n  \"margin_mm\": ";
  Number(os, 1e3 * g.Margin);
  os << ",\n  \"margin_meshes_mm\": ";
  Number(os, 1e3 * g.MarginMeshes);
  os << ",\n  \"healthy_removed_mm3\": ";
  Number(os, 1e9 * g.HealthyRemoved);
  os << ",\n  \"fragments\": " << g.Fragments << ",\n";
  os << "  \"host_cut_faces\": " << g.HostCutFaces << ",\n";
  os << "  \"path_length_mm\": {";
  for (size_t i = 0; i < s.Instruments.size(); ++i)
  {
    os << (i ? ", " : "") << "\"" << s.Instruments[i].Name << "\": ";
    Number(os, 1e3 * s.Instruments[i].PathLength);
  }
  os << "},\n  \"economy_of_motion\": {";
  for (size_t i = 0; i < s.Instruments.size(); ++i)
  {
    os << (i ? ", " : "") << "\"" << s.Instruments[i].Name << "\": ";
    Number(os, s.Instruments[i].Economy);
  }
  os << "},\n  \"forces_over_limit\": {\"count\": " << s.ForcesOverLimit << ", \"seconds\": ";
  Number(os, s.SecondsOverLimit);
  os << ", \"limit_N\": ";
  Number(os, s.HealthyForceLimit);
  os << "}\n}\n";
  os.precision(old);
}

void WriteScoreCsv(std::ostream& os, const ExcisionScore& s)
{
  const ExcisionGeometry& g = s.Geometry;
  const auto old = os.precision(9);
  os << "metric,value\n";
  os << "task," << s.Task << "\n";
  os << "done," << (g.Done() ? 1 : 0) << "\n";
  os << "separated," << (g.Separated ? 1 : 0) << "\n";
  os << "lifted_mm," << 1e3 * g.LiftedDistance << "\n";
  os << "time_s," << s.Time << "\n";
  os << "tumour_breached," << (g.Breached ? 1 : 0) << "\n";
  os << "breach_area_mm2," << 1e6 * g.BreachArea << "\n";
  os << "margin_mm,";
  if (std::isfinite(g.Margin))
    os << 1e3 * g.Margin;
  os << "\nhealthy_removed_mm3," << 1e9 * g.HealthyRemoved << "\n";
  for (const InstrumentScore& i : s.Instruments)
  {
    os << "path_length_mm." << i.Name << "," << 1e3 * i.PathLength << "\n";
    os << "economy_of_motion." << i.Name << "," << i.Economy << "\n";
  }
  os << "forces_over_limit.count," << s.ForcesOverLimit << "\n";
  os << "forces_over_limit.seconds," << s.SecondsOverLimit << "\n";
  os.precision(old);
}
} // namespace hss::score
