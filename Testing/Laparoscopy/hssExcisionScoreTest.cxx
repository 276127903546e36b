// The excision score (hssExcisionScore.h) on hand-made meshes whose answers
// are known: pieces and volumes of cubes, gaps between parallel faces,
// areas of cube faces, triangle distances against dense sampling.
#include "hssExcisionScore.h"
#include "hssCutTestMesh.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <sstream>

using glm::dvec3;
using hss::cut::test::Block;
using namespace hss::score;

namespace
{
/// A Block as an OrganState with its boundary triangles (faces used once).
OrganState Organ(int n, double L, dvec3 origin)
{
  const auto m = Block(n, L, origin);
  OrganState o;
  o.Points = m.Points;
  o.Tets = m.Tets;
  std::map<std::array<std::int64_t, 3>, std::pair<int, std::array<std::int64_t, 3>>> faces;
  const int f[4][3] = { { 0, 1, 2 }, { 0, 1, 3 }, { 0, 2, 3 }, { 1, 2, 3 } };
  for (size_t t = 0; t < o.Tets.size(); t += 4)
    for (const auto& fi : f)
    {
      std::array<std::int64_t, 3> tri = { o.Tets[t + fi[0]], o.Tets[t + fi[1]], o.Tets[t + fi[2]] };
      auto key = tri;
      std::sort(key.begin(), key.end());
      auto& e = faces[key];
      e.first += 1;
      e.second = tri;
    }
  for (const auto& [k, e] : faces)
    if (e.first == 1)
      o.Surface.push_back(e.second);
  o.SurfaceCut.assign(o.Surface.size(), 0);
  return o;
}

dvec3 Point(const OrganState& o, std::int64_t i)
{
  return dvec3(o.Points[3 * i], o.Points[3 * i + 1], o.Points[3 * i + 2]);
}

/// Marks the surface triangles whose three points satisfy `where`; returns how many.
template<typename F>
int MarkCut(OrganState& o, F where)
{
  int n = 0;
  for (size_t f = 0; f < o.Surface.size(); ++f)
  {
    const auto& s = o.Surface[f];
    if (where(Point(o, s[0])) && where(Point(o, s[1])) && where(Point(o, s[2])))
      o.SurfaceCut[f] = 1, ++n;
  }
  return n;
}

/// Host: the kidney A (10 mm cube at the origin, its bottom held) and a free
/// piece B (10 mm cube at x = 30 mm), as one organ.
ExcisionInput TwoPieces()
{
  ExcisionInput in;
  OrganState a = Organ(2, 0.01, dvec3(0.0)), b = Organ(2, 0.01, dvec3(0.03, 0, 0));
  const std::int64_t na = static_cast<std::int64_t>(a.Points.size() / 3);
  in.Host = a;
  in.Host.Points.insert(in.Host.Points.end(), b.Points.begin(), b.Points.end());
  for (std::int64_t v : b.Tets)
    in.Host.Tets.push_back(v + na);
  for (auto s : b.Surface)
    in.Host.Surface.push_back({ s[0] + na, s[1] + na, s[2] + na });
  in.Host.SurfaceCut.assign(in.Host.Surface.size(), 0);
  in.HostFixed.assign(in.Host.Points.size() / 3, 0);
  for (std::int64_t v = 0; v < na; ++v)
    in.HostFixed[v] = Point(in.Host, v).z == 0 ? 1 : 0;
  // The tumour: a 4 mm cube on top of B.
  in.Tumour = Organ(1, 0.004, dvec3(0.033, 0.003, 0.010));
  in.TumourRestPoints = static_cast<std::int64_t>(in.Tumour.Points.size() / 3);
  in.TumourRestCentroid = dvec3(0.035, 0.005, 0.012);
  // Attached to B's top middle point.
  for (std::int64_t v = na; v < static_cast<std::int64_t>(in.Host.Points.size() / 3); ++v)
    if (glm::length(Point(in.Host, v) - dvec3(0.035, 0.005, 0.01)) < 1e-12)
      in.Attached.push_back(v);
  return in;
}
} // namespace

TEST(ExcisionScore, FreePieceIsSeparatedAndItsVolumeRemoved)
{
  ExcisionInput in = TwoPieces();
  ASSERT_EQ(in.Attached.size(), 1u);
  ExcisionGeometry g = MeasureExcision(in);
  EXPECT_TRUE(g.Separated);
  EXPECT_EQ(g.Fragments, 1);
  EXPECT_NEAR(g.HealthyRemoved, 1e-6, 1e-18); // B: 10 mm cube = 1000 mm^3
  EXPECT_FALSE(g.Breached);
  EXPECT_EQ(g.BreachArea, 0);
  EXPECT_TRUE(std::isinf(g.Margin)); // nothing cut
  EXPECT_FALSE(g.Lifted);
  EXPECT_FALSE(g.Done());
  // Attached to the kidney as well: not separated.
  in.Attached.push_back(4); // a point of A
  EXPECT_FALSE(MeasureExcision(in).Separated);
  // Nothing attached at all: not separated either (nothing to free).
  in.Attached.clear();
  EXPECT_FALSE(MeasureExcision(in).Separated);
  // Removed volume (remove mode) adds.
  in = TwoPieces();
  in.RemovedVolume = 2e-7;
  EXPECT_NEAR(MeasureExcision(in).HealthyRemoved, 1.2e-6, 1e-18);
}

TEST(ExcisionScore, TumourTissueInAFreePieceIsNotHealthy)
{
  ExcisionInput in = TwoPieces();
  // A tumour covering B's upper half exactly (z 5..15 mm over B's x, y):
  // B's top layer of tets is tumour, its lower 500 mm^3 healthy.
  in.Tumour = Organ(1, 0.01, dvec3(0.03, 0, 0.005));
  in.TumourRestPoints = 8;
  EXPECT_NEAR(MeasureExcision(in).HealthyRemoved, 0.5e-6, 1e-18);
}

TEST(ExcisionScore, MarginIsTheGapBetweenCutFacesAndTumour)
{
  ExcisionInput in = TwoPieces();
  // The tumour 3 mm above A's top (z = 13..17 mm), over A's middle.
  in.Tumour = Organ(1, 0.004, dvec3(0.003, 0.003, 0.013));
  // A's top faces are cut faces: the gap is 3 mm.
  ASSERT_GT(MarkCut(in.Host, [](const dvec3& p) { return p.z == 0.01 && p.x <= 0.01; }), 0);
  ExcisionGeometry g = MeasureExcision(in);
  EXPECT_NEAR(g.Margin, 0.003, 1e-15);
  EXPECT_GT(g.HostCutFaces, 0);
  // Only A's side face x = 0 cut: from its nearest point (0, y, 10 mm) to the
  // tumour's corner edge (3 mm, y, 13 mm): sqrt(3^2 + 3^2) mm.
  std::fill(in.Host.SurfaceCut.begin(), in.Host.SurfaceCut.end(), 0);
  ASSERT_GT(MarkCut(in.Host, [](const dvec3& p) { return p.x == 0; }), 0);
  EXPECT_NEAR(MeasureExcision(in).Margin, std::sqrt(2.0) * 0.003, 1e-15);
  // A cut face inside the tumour: margin 0.
  in.Tumour = Organ(1, 0.012, dvec3(-0.001, -0.001, 0.005));
  EXPECT_EQ(MeasureExcision(in).Margin, 0);
}

TEST(ExcisionScore, BreachIsTheAreaOfTheTumoursCutFaces)
{
  ExcisionInput in = TwoPieces();
  // The tumour's top face (4 x 4 mm, two triangles) cut.
  EXPECT_EQ(MarkCut(in.Tumour, [](const dvec3& p) { return std::abs(p.z - 0.014) < 1e-15; }), 2);
  ExcisionGeometry g = MeasureExcision(in);
  EXPECT_TRUE(g.Breached);
  EXPECT_NEAR(g.BreachArea, 16e-6, 1e-18);
}

TEST(ExcisionScore, LiftedWhenTheTumourMovedFarEnough)
{
  ExcisionInput in = TwoPieces();
  in.LiftDistance = 0.005;
  for (size_t i = 2; i < in.Tumour.Points.size(); i += 3)
    in.Tumour.Points[i] += 0.006;
  ExcisionGeometry g = MeasureExcision(in);
  EXPECT_NEAR(g.LiftedDistance, 0.006, 1e-15);
  EXPECT_TRUE(g.Lifted);
  EXPECT_TRUE(g.Done()); // separated and lifted
  for (size_t i = 2; i < in.Tumour.Points.size(); i += 3)
    in.Tumour.Points[i] -= 0.002;
  EXPECT_FALSE(MeasureExcision(in).Lifted);
}

TEST(ExcisionScore, BoundaryVolumeAndEdge)
{
  // A 2 x 2 x 2 block of 6 tets a cube: 6 faces x 4 squares x 2 triangles.
  const OrganState o = Organ(2, 0.01, dvec3(0.0));
  const auto b = BoundaryTriangles(o.Tets);
  EXPECT_EQ(b.size(), 48u);
  EXPECT_EQ(b.size(), o.Surface.size()); // the test's own count of faces used once
  EXPECT_NEAR(MeshVolume(o), 1e-6, 1e-18);
  // Kuhn tets of a 5 mm cube: edges 5 mm (3 of 6), 5 sqrt 2 (2), 5 sqrt 3 (1).
  EXPECT_NEAR(MeanEdge(o), 0.005 * (3 + 2 * std::sqrt(2.0) + std::sqrt(3.0)) / 6, 1e-15);
}

TEST(ExcisionScore, AttachedPointsAreEachTumourPointsNearestWithinReach)
{
  const ExcisionInput in = TwoPieces();
  // The tumour's corners (x 33..37, y 3..7, z 10..14 mm): the nearest host
  // point of each bottom corner is B's top middle point (35, 5, 10), 2.83 mm
  // away; the top corners' nearest (the same point) is 4.9 mm away.
  auto a = AttachedHostPoints(in.Host, in.Tumour, 0.0029);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0], in.Attached[0]);
  EXPECT_TRUE(AttachedHostPoints(in.Host, in.Tumour, 0.0028).empty());
  a = AttachedHostPoints(in.Host, in.Tumour, 0.005);
  EXPECT_EQ(a.size(), 1u); // still only the nearest point of each
}

TEST(ExcisionScore, TriangleDistanceAgainstDenseSampling)
{
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  auto sample = [](const dvec3 t[3], int i, int j, int n)
  {
    const double a = static_cast<double>(i) / n, b = static_cast<double>(j) / n;
    return t[0] + a * (t[1] - t[0]) + b * (t[2] - t[0]);
  };
  for (int trial = 0; trial < 60; ++trial)
  {
    dvec3 a[3], b[3];
    const dvec3 shift(u(rng) * 2, u(rng) * 2, u(rng) * 2);
    for (int k = 0; k < 3; ++k)
    {
      a[k] = dvec3(u(rng), u(rng), u(rng));
      b[k] = dvec3(u(rng), u(rng), u(rng)) + shift;
    }
    const double d = TriangleDistance(a, b);
    const int n = 60;
    double brute = 1e300;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j)
      {
        const dvec3 p = sample(a, i, j, n);
        for (int k = 0; k <= n; k += 1)
          for (int l = 0; k + l <= n; l += 1)
            brute = std::min(brute, glm::length(p - sample(b, k, l, n)));
      }
    // The exact distance is never above the sampled one, and the sampling
    // comes within its spacing (edges up to 2 sqrt(3) / n).
    EXPECT_LE(d, brute + 1e-12) << trial;
    EXPECT_GE(d, brute - 2 * 3.5 / n) << trial;
  }
  // Two triangles crossing: 0.
  const dvec3 a[3] = { { -1, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 } };
  const dvec3 b[3] = { { 0, 0.5, -1 }, { 0, 0.5, 1 }, { 0.2, -1, 0 } };
  EXPECT_EQ(TriangleDistance(a, b), 0);
  // Parallel, 2 apart.
  const dvec3 c[3] = { { -1, 0, 2 }, { 1, 0, 2 }, { 0, 1, 2 } };
  EXPECT_NEAR(TriangleDistance(a, c), 2, 1e-15);
}

TEST(ExcisionScore, PathLengthAndEconomyOfMotion)
{
  MotionTrack m;
  EXPECT_EQ(m.Economy(), 1);
  // Straight 10 mm in 11 samples: economy 1.
  for (int i = 0; i <= 10; ++i)
    m.Add(dvec3(1e-3 * i, 0, 0), false);
  EXPECT_NEAR(m.PathLength(), 0.01, 1e-15);
  EXPECT_NEAR(m.Economy(), 1, 1e-12);
  // In 10 mm, touch, back out 10 mm: the touch is an event, economy 1.
  m.Reset();
  for (int i = 0; i <= 10; ++i)
    m.Add(dvec3(1e-3 * i, 0, 0), i == 10);
  for (int i = 9; i >= 0; --i)
    m.Add(dvec3(1e-3 * i, 0, 0), false);
  EXPECT_NEAR(m.PathLength(), 0.02, 1e-15);
  EXPECT_NEAR(m.Economy(), 1, 1e-12);
  // A zig-zag of 3 mm steps sideways while going 4 mm forward each: path 5
  // per step, straight 4 per step: economy 0.8.
  m.Reset();
  for (int i = 0; i <= 8; ++i)
    m.Add(dvec3(4e-3 * i, (i % 2) * 3e-3, 0), false);
  EXPECT_NEAR(m.PathLength(), 8 * 5e-3, 1e-15);
  EXPECT_NEAR(m.Economy(), 32.0 / 40.0, 1e-12);
  // NaN samples are skipped.
  m.Add(dvec3(std::nan(""), 0, 0), false);
  EXPECT_NEAR(m.PathLength(), 8 * 5e-3, 1e-15);
}

TEST(ExcisionScore, ForcesOverTheLimit)
{
  OverLimit o;
  const double t[] = { 0, 0.1, 0.2, 0.3, 0.4, 0.5 };
  const double f[] = { 0, 1.5, 2.0, 0.5, 1.2, 0 };
  for (int i = 0; i < 6; ++i)
    o.Add(t[i], f[i], 1.0);
  EXPECT_EQ(o.Count(), 2);
  EXPECT_NEAR(o.Seconds(), 0.3, 1e-12); // 0.1 to 0.3 and 0.4 to 0.5
}

TEST(ExcisionScore, JsonHasEveryKey)
{
  ExcisionScore s;
  s.Time = 12.5;
  s.Geometry = MeasureExcision(TwoPieces());
  s.Instruments.push_back({ "scalpel", 0.1234, 0.5 });
  s.ForcesOverLimit = 2;
  s.SecondsOverLimit = 0.3;
  std::ostringstream os;
  WriteScoreJson(os, s);
  const std::string j = os.str();
  for (const char* key : { "\"done\": false", "\"time_s\": 12.5", "\"tumour_breached\": false",
         "\"breach_area_mm2\": 0", "\"margin_mm\": null", "\"healthy_removed_mm3\": 1000",
         "\"path_length_mm\": {\"scalpel\": 123.4}", "\"economy_of_motion\": {\"scalpel\": 0.5}",
         "\"forces_over_limit\": {\"count\": 2, \"seconds\": 0.3" })
    EXPECT_NE(j.find(key), std::string::npos) << key << "\n" << j;
}
