// The cutting kernel against what a cut must keep: volume (exactly, split
// mode), orientation and size of every tet, a closed outward boundary
// (divergence theorem), the cut area of a planar cut through a block (hand
// computation), the pieces, and collision detection equal to brute force
// on the cut mesh.
#include "hssCollisionKernel.h"
#include "hssCutTestMesh.h"
#include "hssTetCut.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace
{
using hss::cut::Blade;
using hss::cut::TetCutter;

using hss::cut::test::Block;
using hss::cut::test::Mesh;

double Vol6(const std::vector<glm::dvec3>& x, const std::array<std::int64_t, 4>& t)
{
  return glm::dot(glm::cross(x[t[1]] - x[t[0]], x[t[2]] - x[t[0]]), x[t[3]] - x[t[0]]);
}

struct Surface
{
  double Volume = 0;    ///< 1/3 sum c.n A over boundary faces (divergence theorem)
  double PlainArea = 0; ///< boundary faces not marked cut
  double CutArea = 0;
};

Surface Measure(const TetCutter& c)
{
  std::vector<std::array<std::int64_t, 3>> faces;
  std::vector<std::uint8_t> cut;
  c.BoundaryFaces(faces, &cut);
  Surface s;
  const auto& x = c.RestPositions();
  for (size_t f = 0; f < faces.size(); ++f)
  {
    const glm::dvec3 a = x[faces[f][0]], b = x[faces[f][1]], d = x[faces[f][2]];
    const glm::dvec3 n2 = glm::cross(b - a, d - a); // 2 A n
    s.Volume += glm::dot((a + b + d) / 3.0, n2) / 6.0;
    (cut[f] ? s.CutArea : s.PlainArea) += 0.5 * glm::length(n2);
  }
  return s;
}

// Every invariant of a cut step that does not depend on the scene.
void CheckInvariants(const TetCutter& c, double volume0, double area0, bool split)
{
  const auto& x0 = c.RestPositions();
  const auto& x = c.CurrentPositions();
  for (std::int64_t t = 0; t < c.GetNumberOfTets(); ++t)
  {
    const auto& v = c.Tets()[t];
    double L = 0;
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j)
        L = std::max(L, glm::length(x0[v[i]] - x0[v[j]]));
    ASSERT_GT(Vol6(x0, v), 1e-12 * L * L * L) << "tet " << t << " degenerate or inverted (rest)";
    ASSERT_GT(Vol6(x, v), 0.0) << "tet " << t << " inverted (current)";
  }
  const Surface s = Measure(c);
  EXPECT_NEAR(s.Volume, c.RestVolume(), 1e-9 * volume0) << "boundary not closed or not outward";
  if (split)
  {
    EXPECT_NEAR(c.RestVolume(), volume0, 1e-9 * volume0);
    EXPECT_NEAR(s.PlainArea, area0, 1e-9 * area0) << "the outer surface changed";
  }
}

TetCutter Cutter(const Mesh& m, hss::cut::Mode mode = hss::cut::Mode::Split)
{
  TetCutter c;
  std::string err;
  EXPECT_TRUE(c.SetMesh(m.Points.data(), nullptr, static_cast<std::int64_t>(m.Points.size() / 3),
    m.Tets.data(), static_cast<std::int64_t>(m.Tets.size() / 4), &err))
    << err;
  hss::cut::Settings s;
  s.CutMode = mode;
  c.SetSettings(s);
  return c;
}

// A blade across the whole block (along y), swept down in z from above to
// below, at x = x0: a plane cut through everything.
void SweepThrough(TetCutter& c, double x, int steps, double tiltX = 0)
{
  for (int s = 0; s < steps; ++s)
  {
    const double z0 = 1.2 - 1.4 * s / steps, z1 = 1.2 - 1.4 * (s + 1) / steps;
    Blade a{ { x + tiltX * z0, -0.2, z0 }, { x + tiltX * z0, 1.2, z0 } };
    Blade b{ { x + tiltX * z1, -0.2, z1 }, { x + tiltX * z1, 1.2, z1 } };
    const auto r = c.Cut(a, b);
    ASSERT_TRUE(r.Ok) << r.Error;
  }
}
} // namespace

TEST(TetCut, PlaneThroughBlockSeparatesTwoPiecesWithExactVolumeAndArea)
{
  const Mesh m = Block(4, 1.0);
  for (int steps : { 1, 7, 40 })
  {
    for (double x : { 0.37, 0.5, 0.52 }) // off the grid, on a grid plane, near one
    {
      TetCutter c = Cutter(m);
      const double v0 = c.RestVolume();
      SweepThrough(c, x, steps);
      CheckInvariants(c, v0, 6.0, true);
      EXPECT_EQ(c.Pieces(nullptr), 2) << "x " << x << " steps " << steps;
      // Both sides of a plane cut through a unit cube: 2 x 1 m^2 of cut face.
      EXPECT_NEAR(Measure(c).CutArea, 2.0, 1e-9) << "x " << x << " steps " << steps;
      EXPECT_GE(c.MinDihedralDeg(), 3.0);
    }
  }
}

TEST(TetCut, TiltedPlaneCutConservesVolumeAndKeepsQuality)
{
  const Mesh m = Block(5, 1.0);
  TetCutter c = Cutter(m);
  const double v0 = c.RestVolume();
  const double q0 = c.MinDihedralDeg();
  SweepThrough(c, 0.41, 25, 0.3);
  CheckInvariants(c, v0, 6.0, true);
  EXPECT_EQ(c.Pieces(nullptr), 2);
  // The plane x = 0.41 + 0.3 z through the unit cube: area sqrt(1 + 0.3^2),
  // up to the snapping (the cut passes through nodes within a quarter edge).
  EXPECT_NEAR(Measure(c).CutArea / 2.0, std::sqrt(1.09), 0.05);
  EXPECT_GE(c.MinDihedralDeg(), std::min(3.0, q0));
}

TEST(TetCut, PartialCutOpensWithoutSeparating)
{
  const Mesh m = Block(6, 1.0);
  TetCutter c = Cutter(m);
  const double v0 = c.RestVolume();
  // Down to z = 0.5 only: the block is notched, not split.
  for (int s = 0; s < 20; ++s)
  {
    const double z0 = 1.2 - 0.7 * s / 20, z1 = 1.2 - 0.7 * (s + 1) / 20;
    const auto r =
      c.Cut({ { 0.45, -0.2, z0 }, { 0.45, 1.2, z0 } }, { { 0.45, -0.2, z1 }, { 0.45, 1.2, z1 } });
    ASSERT_TRUE(r.Ok);
    CheckInvariants(c, v0, 6.0, true);
  }
  EXPECT_EQ(c.Pieces(nullptr), 1);
  const double area = Measure(c).CutArea / 2.0;
  EXPECT_GT(area, 0.3); // about 1 x 0.5, less what stays joined at the front
  EXPECT_LT(area, 0.5 + 1e-9);
}

TEST(TetCut, RandomCutsKeepEveryInvariant)
{
  const Mesh m = Block(5, 1.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.2, 1.2), d(-0.08, 0.08);
  for (int trial = 0; trial < 8; ++trial)
  {
    TetCutter c = Cutter(m);
    const double v0 = c.RestVolume(), q0 = c.MinDihedralDeg();
    Blade b{ { u(rng), u(rng), u(rng) }, { u(rng), u(rng), u(rng) } };
    for (int s = 0; s < 30; ++s)
    {
      Blade n{ b.A + glm::dvec3(d(rng), d(rng), d(rng)), b.B + glm::dvec3(d(rng), d(rng), d(rng)) };
      const auto r = c.Cut(b, n);
      ASSERT_TRUE(r.Ok) << r.Error;
      EXPECT_GE(r.MinNewDihedralDeg, 3.0);
      b = n;
    }
    CheckInvariants(c, v0, 6.0, true);
    EXPECT_GE(c.MinDihedralDeg(), std::min(3.0, q0)) << "trial " << trial;
  }
}

TEST(TetCut, RemoveModeDeletesCrossedTets)
{
  const Mesh m = Block(4, 1.0);
  TetCutter c = Cutter(m, hss::cut::Mode::Remove);
  const double v0 = c.RestVolume();
  double removed = 0;
  for (int s = 0; s < 10; ++s)
  {
    const double z0 = 1.2 - 1.4 * s / 10, z1 = 1.2 - 1.4 * (s + 1) / 10;
    const auto r =
      c.Cut({ { 0.37, -0.2, z0 }, { 0.37, 1.2, z0 } }, { { 0.37, -0.2, z1 }, { 0.37, 1.2, z1 } });
    ASSERT_TRUE(r.Ok);
    removed += r.VolumeRemoved;
  }
  CheckInvariants(c, v0, 6.0, false);
  EXPECT_NEAR(c.RestVolume() + removed, v0, 1e-12);
  EXPECT_EQ(c.Pieces(nullptr), 2);
  // A plane through one column of cubes takes at most that column's tets.
  EXPECT_GT(removed, 0.0);
  EXPECT_LE(removed, 0.25 + 1e-12);
}

TEST(TetCut, FragmentsKeptOrRemoved)
{
  const Mesh m = Block(4, 1.0);
  for (bool remove : { false, true })
  {
    TetCutter c = Cutter(m);
    auto s = c.GetSettings();
    s.RemoveFragments = remove;
    c.SetSettings(s);
    std::vector<std::uint8_t> fixed(m.Points.size() / 3, 0);
    for (size_t i = 0; i < fixed.size(); ++i)
      fixed[i] = m.Points[3 * i] < 1e-12 ? 1 : 0; // the face x = 0 is held
    c.SetFixed(fixed);
    const double v0 = c.RestVolume();
    int fragments = 0;
    for (int step = 0; step < 10; ++step)
    {
      const double z0 = 1.2 - 1.4 * step / 10, z1 = 1.2 - 1.4 * (step + 1) / 10;
      fragments +=
        c.Cut({ { 0.6, -0.2, z0 }, { 0.6, 1.2, z0 } }, { { 0.6, -0.2, z1 }, { 0.6, 1.2, z1 } })
          .Fragments;
    }
    EXPECT_GE(fragments, 1);
    if (remove)
    {
      // The free part beyond x = 0.6 (snapped to the grid plane x = 0.5 or 0.75).
      EXPECT_EQ(c.Pieces(nullptr), 1);
      EXPECT_LT(c.RestVolume(), 0.76 * v0);
      EXPECT_GT(c.RestVolume(), 0.49 * v0);
    }
    else
    {
      EXPECT_EQ(c.Pieces(nullptr), 2);
      EXPECT_NEAR(c.RestVolume(), v0, 1e-12);
    }
  }
}

TEST(TetCut, DeformedMeshIsCutWhereItIsNow)
{
  Mesh m = Block(4, 1.0);
  std::vector<double> cur = m.Points;
  for (size_t i = 0; i < cur.size(); i += 3)
    cur[i] *= 2.0; // stretched twice along x
  TetCutter c;
  std::string err;
  ASSERT_TRUE(c.SetMesh(m.Points.data(), cur.data(), static_cast<std::int64_t>(cur.size() / 3),
    m.Tets.data(), static_cast<std::int64_t>(m.Tets.size() / 4), &err));
  const double v0 = c.RestVolume();
  SweepThrough(c, 0.74, 10); // x = 0.74 now is x = 0.37 at rest
  CheckInvariants(c, v0, 6.0, true);
  EXPECT_EQ(c.Pieces(nullptr), 2);
  for (std::int64_t p = 0; p < c.GetNumberOfPoints(); ++p)
    if (c.OnCut()[p])
    {
      EXPECT_NEAR(c.RestPositions()[p].x, 0.37, 0.25 * 0.25 + 1e-9); // within the snap
      EXPECT_NEAR(c.CurrentPositions()[p].x, 2.0 * c.RestPositions()[p].x, 1e-12);
    }
}

TEST(TetCut, BadInputIsRefusedAndChangesNothing)
{
  const Mesh m = Block(2, 1.0);
  TetCutter c = Cutter(m);
  const auto tets = c.Tets();
  const double nan = std::nan("");
  auto r = c.Cut({ { nan, 0, 0 }, { 1, 0, 0 } }, { { 0, 0, 0 }, { 1, 0, 0 } });
  EXPECT_FALSE(r.Ok);
  EXPECT_NE(r.Error.find("NaN"), std::string::npos);
  r = c.Cut({ { 0.5, 0.5, 2 }, { 0.5, 0.5, 2 } }, { { 0.5, 0.5, -1 }, { 0.5, 0.5, -1 } });
  EXPECT_FALSE(r.Ok);
  EXPECT_NE(r.Error.find("zero length"), std::string::npos);
  EXPECT_EQ(c.Tets(), tets);
  r = c.Cut({ { -1e308, 0, 0 }, { 1e308, 0, 0 } }, { { 0, 0, 0 }, { 1, 0, 0 } });
  EXPECT_FALSE(r.Ok);
  EXPECT_NE(r.Error.find("not a finite number"), std::string::npos) << r.Error;
  // Huge but finite: no crash, and whatever it does keeps the mesh valid.
  {
    TetCutter h = Cutter(m);
    const double v0 = h.RestVolume();
    r = h.Cut(
      { { -1e150, 0.5, 0.5 }, { 1e150, 0.5, 0.5 } }, { { -1e150, 0.6, 0.5 }, { 1e150, 0.6, 0.5 } });
    EXPECT_TRUE(r.Ok);
    CheckInvariants(h, v0, 6.0, true);
  }
  // A blade that misses: no change, no error.
  r = c.Cut({ { 3, 0, 0 }, { 3, 1, 0 } }, { { 3, 0, 1 }, { 3, 1, 1 } });
  EXPECT_TRUE(r.Ok);
  EXPECT_EQ(r.TetsAdded + r.TetsRemoved + r.EdgesSplit, 0);
  EXPECT_EQ(c.Tets(), tets);
  // A blade that does not move sweeps nothing.
  r = c.Cut({ { 0.5, -1, 0.5 }, { 0.5, 2, 0.5 } }, { { 0.5, -1, 0.5 }, { 0.5, 2, 0.5 } });
  EXPECT_TRUE(r.Ok);
  EXPECT_EQ(c.Tets(), tets);

  TetCutter d;
  std::string err;
  EXPECT_FALSE(d.SetMesh(nullptr, nullptr, 0, nullptr, 0, &err));
  EXPECT_NE(err.find("empty"), std::string::npos);
  Mesh bad = m;
  std::swap(bad.Tets[2], bad.Tets[3]);
  EXPECT_FALSE(
    d.SetMesh(bad.Points.data(), nullptr, static_cast<std::int64_t>(bad.Points.size() / 3),
      bad.Tets.data(), static_cast<std::int64_t>(bad.Tets.size() / 4), &err));
  EXPECT_NE(err.find("inverted"), std::string::npos);
  bad = m;
  bad.Tets[3] = bad.Tets[0];
  EXPECT_FALSE(
    d.SetMesh(bad.Points.data(), nullptr, static_cast<std::int64_t>(bad.Points.size() / 3),
      bad.Tets.data(), static_cast<std::int64_t>(bad.Tets.size() / 4), &err));
  EXPECT_NE(err.find("zero volume"), std::string::npos);
  bad = m;
  bad.Points[4] = nan;
  EXPECT_FALSE(
    d.SetMesh(bad.Points.data(), nullptr, static_cast<std::int64_t>(bad.Points.size() / 3),
      bad.Tets.data(), static_cast<std::int64_t>(bad.Tets.size() / 4), &err));
  EXPECT_NE(err.find("NaN"), std::string::npos);
  bad = m;
  bad.Tets[5] = 1000;
  EXPECT_FALSE(
    d.SetMesh(bad.Points.data(), nullptr, static_cast<std::int64_t>(bad.Points.size() / 3),
      bad.Tets.data(), static_cast<std::int64_t>(bad.Tets.size() / 4), &err));
  EXPECT_NE(err.find("outside"), std::string::npos);
}

TEST(TetCut, StepWorkFollowsTheBladeNotTheMesh)
{
  // The same blade path through a block and through one 8x larger with the
  // same cells around it: no step scans the mesh (entering the tissue, or
  // moving outside it, included), and the tets a step looks at stay the
  // same, whatever the size (the tet grid SetMesh makes).
  int visited[2] = { 0, 0 };
  int outside[2] = { 0, 0 };
  int k = 0;
  for (int n : { 6, 12 })
  {
    const Mesh m = Block(n, n / 6.0); // same cell size, 8x the tets
    TetCutter c = Cutter(m);
    int maxVisit = 0, scans = 0;
    // Outside the tissue first (above it), then down through it.
    const auto o =
      c.Cut({ { 0.43, 0.2, 2.5 }, { 0.43, 0.7, 2.5 } }, { { 0.43, 0.2, 2.4 }, { 0.43, 0.7, 2.4 } });
    ASSERT_TRUE(o.Ok);
    EXPECT_TRUE(o.ChangedTets.empty());
    outside[k] = o.Visited;
    scans += o.Scanned ? 1 : 0;
    for (int s = 0; s < 30; ++s)
    {
      const double z0 = 0.9 - 0.6 * s / 30, z1 = 0.9 - 0.6 * (s + 1) / 30;
      const auto r =
        c.Cut({ { 0.43, 0.2, z0 }, { 0.43, 0.7, z0 } }, { { 0.43, 0.2, z1 }, { 0.43, 0.7, z1 } });
      ASSERT_TRUE(r.Ok);
      maxVisit = std::max(maxVisit, r.Visited);
      scans += r.Scanned ? 1 : 0;
    }
    EXPECT_EQ(scans, 0);
    visited[k++] = maxVisit;
  }
  EXPECT_EQ(outside[0], 0);
  EXPECT_EQ(outside[1], 0);
  EXPECT_LE(visited[1], visited[0] + 10);
  EXPECT_LT(visited[1], 400); // of 10368 tets
}

// Moved positions (the caller wrote CurrentPositions) void the tet grid: the
// cutter then walks from the last step's tets (scanning when that finds
// nothing) and cuts the same tets as a cutter that never had the grid.
TEST(TetCut, MovedPositionsCutLikeTheGrid)
{
  const Mesh m = Block(6, 1.0);
  TetCutter a = Cutter(m), b = Cutter(m);
  b.CurrentPositions(); // a write access: b has no grid from here on
  int scans = 0;
  for (int s = 0; s < 20; ++s)
  {
    const double z0 = 1.1 - 0.05 * s, z1 = 1.1 - 0.05 * (s + 1);
    const Blade f{ { 0.31, 0.1, z0 }, { 0.52, 0.8, z0 } }, t{ { 0.33, 0.1, z1 }, { 0.5, 0.8, z1 } };
    const auto ra = a.Cut(f, t);
    const auto rb = b.Cut(f, t);
    ASSERT_TRUE(ra.Ok && rb.Ok);
    EXPECT_FALSE(ra.Scanned);
    scans += rb.Scanned ? 1 : 0;
    ASSERT_EQ(ra.ChangedTets, rb.ChangedTets) << "step " << s;
    ASSERT_EQ(a.GetNumberOfPoints(), b.GetNumberOfPoints());
  }
  EXPECT_GE(scans, 1); // b found the tissue by scanning
  EXPECT_EQ(a.Tets(), b.Tets());
}

// The contacts of the reference method.
std::vector<hss::collision::Contact> BruteForce(const std::vector<hss::collision::Object>& objs)
{
  std::vector<hss::collision::Contact> ref;
  hss::collision::Detector brute;
  hss::collision::Settings bs;
  bs.Algorithm = hss::collision::Method::BruteForce;
  brute.SetSettings(bs);
  EXPECT_TRUE(brute.Detect(objs, ref).Ok);
  return ref;
}

TEST(TetCut, DetectionOnTheCutMeshEqualsBruteForce)
{
  const Mesh m = Block(5, 1.0);
  const Mesh tool = Block(2, 0.4, { 0.3, 0.3, 0.75 });
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.2, 1.2), d(-0.1, 0.1), w(-0.01, 0.01);
  for (int trial = 0; trial < 4; ++trial)
  {
    TetCutter c = Cutter(m);
    Blade b{ { u(rng), u(rng), 1.3 }, { u(rng), u(rng), 1.3 } };
    for (int s = 0; s < 20; ++s)
    {
      Blade n{ b.A + glm::dvec3(d(rng), d(rng), -0.08), b.B + glm::dvec3(d(rng), d(rng), -0.08) };
      ASSERT_TRUE(c.Cut(b, n).Ok);
      b = n;
      // Random motion of the cut mesh, then detection three ways.
      std::vector<double> pts;
      for (const auto& p : c.CurrentPositions())
      {
        pts.push_back(p.x + w(rng));
        pts.push_back(p.y + w(rng));
        pts.push_back(p.z + w(rng));
      }
      std::vector<std::int64_t> tets;
      for (const auto& t : c.Tets())
        tets.insert(tets.end(), t.begin(), t.end());
      std::vector<hss::collision::Object> objs(2);
      objs[0].Points = pts.data();
      objs[0].NumberOfPoints = static_cast<std::int64_t>(pts.size() / 3);
      objs[0].Tets = tets.data();
      objs[0].NumberOfTets = static_cast<std::int64_t>(tets.size() / 4);
      objs[0].Version = objs[0].TopologyVersion = static_cast<std::uint64_t>(100 * trial + s + 1);
      objs[1].Points = tool.Points.data();
      objs[1].NumberOfPoints = static_cast<std::int64_t>(tool.Points.size() / 3);
      objs[1].Tets = tool.Tets.data();
      objs[1].NumberOfTets = static_cast<std::int64_t>(tool.Tets.size() / 4);
      const std::vector<hss::collision::Contact> ref = BruteForce(objs);
      for (auto method : { hss::collision::Method::Hierarchical, hss::collision::Method::Uniform })
      {
        static hss::collision::Detector det[2];
        hss::collision::Settings st;
        st.Algorithm = method;
        det[static_cast<int>(method)].SetSettings(st);
        std::vector<hss::collision::Contact> got;
        ASSERT_TRUE(det[static_cast<int>(method)].Detect(objs, got).Ok);
        ASSERT_EQ(got.size(), ref.size()) << hss::collision::MethodName(method);
        for (size_t i = 0; i < got.size(); ++i)
        {
          ASSERT_EQ(got[i].VertexObject, ref[i].VertexObject);
          ASSERT_EQ(got[i].VertexId, ref[i].VertexId);
          ASSERT_EQ(got[i].TetObject, ref[i].TetObject);
          ASSERT_EQ(got[i].TetId, ref[i].TetId);
        }
      }
    }
  }
}

// The detector told which tets each cut step changed (Object::ChangedSince)
// patches its clusters instead of re-deriving the object's topology: the
// contacts still equal brute force after every cut and motion, in both cut
// modes, and only the changed tets are re-derived.
TEST(TetCut, DetectionWithTopologyEditsEqualsBruteForce)
{
  const Mesh m = Block(6, 1.0);
  const Mesh tool = Block(2, 0.5, { 0.25, 0.25, 0.7 });
  for (const hss::cut::Mode mode : { hss::cut::Mode::Split, hss::cut::Mode::Remove })
  {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0.1, 0.9), d(-0.06, 0.06), w(-0.01, 0.01);
    TetCutter c = Cutter(m, mode);
    hss::collision::Detector det[2];
    for (int k = 0; k < 2; ++k)
    {
      hss::collision::Settings st;
      st.Algorithm = k ? hss::collision::Method::Uniform : hss::collision::Method::Hierarchical;
      st.Threaded = k == 0;
      det[k].SetSettings(st);
    }
    std::uint64_t topology = 1;
    std::vector<std::int64_t> changed, tets;
    std::int64_t patchedSteps = 0;
    Blade b{ { u(rng), u(rng), 1.2 }, { u(rng), u(rng), 1.2 } };
    for (int s = 0; s < 40; ++s)
    {
      if (s % 10 == 0)
      {
        c.EndStroke(); // a new stroke somewhere else
        b = Blade{ { u(rng), u(rng), 1.2 }, { u(rng), u(rng), 1.2 } };
      }
      Blade n{ b.A + glm::dvec3(d(rng), d(rng), -0.06), b.B + glm::dvec3(d(rng), d(rng), -0.06) };
      const auto r = c.Cut(b, n);
      ASSERT_TRUE(r.Ok) << r.Error;
      b = n;
      const std::uint64_t before = topology;
      if (!r.ChangedTets.empty() || c.GetNumberOfTets() != r.NumberOfTetsBefore)
      {
        ++topology;
      }
      changed = r.ChangedTets;
      std::vector<double> pts;
      for (const auto& p : c.CurrentPositions())
      {
        pts.insert(pts.end(), { p.x + w(rng), p.y + w(rng), p.z + w(rng) });
      }
      // The array stays where it is while the topology does (the detector
      // trusts an unchanged version only for the same array).
      tets.resize(4 * c.Tets().size());
      for (size_t q = 0; q < c.Tets().size(); ++q)
        std::copy(c.Tets()[q].begin(), c.Tets()[q].end(), tets.begin() + 4 * q);
      std::vector<hss::collision::Object> objs(2);
      objs[0].Points = pts.data();
      objs[0].NumberOfPoints = static_cast<std::int64_t>(pts.size() / 3);
      objs[0].Tets = tets.data();
      objs[0].NumberOfTets = static_cast<std::int64_t>(tets.size() / 4);
      objs[0].Version = static_cast<std::uint64_t>(s + 1);
      objs[0].TopologyVersion = topology;
      objs[1].Points = tool.Points.data();
      objs[1].NumberOfPoints = static_cast<std::int64_t>(tool.Points.size() / 3);
      objs[1].Tets = tool.Tets.data();
      objs[1].NumberOfTets = static_cast<std::int64_t>(tool.Tets.size() / 4);
      objs[1].Version = objs[1].TopologyVersion = 1;
      if (topology != before)
      {
        objs[0].ChangedSince = before;
        objs[0].ChangedTets = changed.data();
        objs[0].NumberOfChangedTets = static_cast<std::int64_t>(changed.size());
      }
      const std::vector<hss::collision::Contact> ref = BruteForce(objs);
      ASSERT_FALSE(ref.empty());
      for (int k = 0; k < 2; ++k)
      {
        std::vector<hss::collision::Contact> got;
        const auto st = det[k].Detect(objs, got);
        ASSERT_TRUE(st.Ok) << st.Message;
        ASSERT_EQ(got.size(), ref.size()) << "step " << s << " method " << k;
        for (size_t i = 0; i < got.size(); ++i)
        {
          ASSERT_EQ(got[i].VertexObject, ref[i].VertexObject);
          ASSERT_EQ(got[i].VertexId, ref[i].VertexId);
          ASSERT_EQ(got[i].TetObject, ref[i].TetObject);
          ASSERT_EQ(got[i].TetId, ref[i].TetId);
        }
        const std::int64_t derived = det[k].GetStatistics().TopologyTets;
        if (s == 0)
        {
          // The first topology, all of it, the tool's too.
          EXPECT_EQ(derived, objs[0].NumberOfTets + objs[1].NumberOfTets);
        }
        else if (topology != before)
        {
          // Only the step's edit: its changed slots and those it freed.
          const std::int64_t freed =
            std::max<std::int64_t>(r.NumberOfTetsBefore - objs[0].NumberOfTets, 0);
          EXPECT_EQ(derived, static_cast<std::int64_t>(changed.size()) + freed);
          EXPECT_LT(derived, objs[0].NumberOfTets / 4);
          patchedSteps += k == 0 ? 1 : 0;
        }
        else
        {
          EXPECT_EQ(derived, 0);
        }
      }
    }
    EXPECT_GE(patchedSteps, 10) << hss::cut::ModeName(mode);
  }
}

// A bad edit is refused by name and a later full topology is accepted.
TEST(TetCut, DetectionRefusesABadTopologyEdit)
{
  const Mesh m = Block(3, 1.0);
  std::vector<hss::collision::Object> objs(1);
  objs[0].Points = m.Points.data();
  objs[0].NumberOfPoints = static_cast<std::int64_t>(m.Points.size() / 3);
  objs[0].Tets = m.Tets.data();
  objs[0].NumberOfTets = static_cast<std::int64_t>(m.Tets.size() / 4);
  objs[0].Version = objs[0].TopologyVersion = 1;
  hss::collision::Detector det;
  std::vector<hss::collision::Contact> got;
  ASSERT_TRUE(det.Detect(objs, got).Ok);
  std::vector<std::int64_t> tets = m.Tets;
  tets[4 * 5 + 2] = 1000; // out of range, and listed as changed
  const std::int64_t slot[1] = { 5 };
  objs[0].Tets = tets.data();
  objs[0].Version = 2;
  objs[0].TopologyVersion = 2;
  objs[0].ChangedSince = 1;
  objs[0].ChangedTets = slot;
  objs[0].NumberOfChangedTets = 1;
  const auto st = det.Detect(objs, got);
  ASSERT_FALSE(st.Ok);
  EXPECT_NE(st.Message.find("tet 5 refers to point 1000"), std::string::npos) << st.Message;
  // A change the list does not name (a new slot) makes the topology count as new.
  tets = m.Tets;
  tets.insert(tets.end(), { 0, 1, 4, 16 });
  objs[0].Tets = tets.data();
  objs[0].NumberOfTets += 1;
  objs[0].Version = objs[0].TopologyVersion = 3;
  objs[0].ChangedSince = 2;
  objs[0].NumberOfChangedTets = 0;
  ASSERT_TRUE(det.Detect(objs, got).Ok);
  EXPECT_EQ(det.GetStatistics().TopologyTets, objs[0].NumberOfTets);
}
