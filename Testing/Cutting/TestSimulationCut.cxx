// Cutting inside the simulation: a blade below a small tool plunges into a
// block fixed at its base and drags through it, the physics stepping at
// 1 ms. Checked each step against quantities computed here: the organ's
// rest volume and mass (conserved), finiteness, detection on the cut organ
// equal to brute force, the cutting resistance (against the motion, only in
// tissue) and the cut reaching the model's surface; scene keys refused with
// a named error; a scene without cutting builds none of it.
#include "hssCollisionKernel.h"
#include "hssCutTestMesh.h"
#include "hssCutTestScene.h"
#include "hssPhysicsRunner.h"
#include "hssSimulation.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

namespace
{
using hss::cut::test::Block;

void Scene(hss::response::Simulation& sim, bool cut, int cells = 5)
{
  hss::cut::test::BlockAndTool(sim, cells,
    { { "device", "virtual" }, { "cut.enabled", cut ? "true" : "false" },
      { "cut.blade", "0,-0.008,-0.012, 0,0.008,-0.012" }, { "cut.start_force", "0.3" },
      { "cut.toughness", "100" } });
}

double RestVolume(hss::response::Simulation& sim)
{
  const auto& x0 = sim.GetModel().RestPositions();
  const auto off = sim.GetOrganOffset(0);
  const auto& t = sim.GetOrganTets(0);
  double v = 0;
  for (size_t c = 0; c < t.size(); c += 4)
  {
    const glm::dvec3 a = x0[off + t[c]], b = x0[off + t[c + 1]], d = x0[off + t[c + 2]],
                     e = x0[off + t[c + 3]];
    v += glm::dot(glm::cross(b - a, d - a), e - a) / 6.0;
  }
  return v;
}
} // namespace

TEST(SimulationCut, PlungeAndDragThroughABlock)
{
  hss::response::Simulation sim;
  Scene(sim, true);
  std::string err;
  ASSERT_TRUE(sim.Initialize(&err)) << err;
  ASSERT_NE(sim.GetOrganCutter(0), nullptr);
  const double v0 = RestVolume(sim);
  EXPECT_NEAR(v0, 0.04 * 0.04 * 0.04, 1e-15);
  double m0 = 0;
  for (double m : sim.GetModel().Masses())
    m0 += m;
  const size_t surface0 = sim.GetOrganSurface(0).size();
  // Tool centre starts at z = 0.06 (blade at 0.048): down 12 mm in 0.4 s
  // (blade to 0.036, 4 mm into the block), then 15 mm along +x in 0.5 s.
  glm::dvec3 p(0.015, 0.02, 0.06);
  int cutSteps = 0, airSteps = 0;
  for (int s = 0; s < 900; ++s)
  {
    const glm::dvec3 v = s < 400 ? glm::dvec3(0, 0, -0.03) : glm::dvec3(0.03, 0, 0);
    p += 1e-3 * v;
    const double target[3] = { p.x, p.y, p.z };
    sim.SetToolTarget(target);
    ASSERT_TRUE(sim.Step(1e-3)) << "step " << s << ": " << sim.GetLastError();
    ASSERT_TRUE(sim.IsFinite());
    const auto& st = sim.GetStatistics();
    const double bladeTip = p.z - 0.012;
    if (bladeTip > 0.0405)
    {
      EXPECT_EQ(st.CutForce, 0.0) << "step " << s << ": resistance in the air";
      ++airSteps;
    }
    else if (bladeTip < 0.0395)
    {
      // In tissue: at least the start force, at most start + toughness x blade.
      EXPECT_GE(st.CutForce, 0.3 - 1e-12) << "step " << s;
      EXPECT_LE(st.CutForce, 0.3 + 100 * 0.016 + 1e-12) << "step " << s;
      double f[3];
      sim.GetFeedbackForce(f);
      EXPECT_LT(glm::dot(glm::dvec3(f[0], f[1], f[2]), v), 0.0)
        << "step " << s << ": not against the motion";
      ++cutSteps;
    }
    if (s % 100 == 99)
    {
      EXPECT_NEAR(RestVolume(sim), v0, 1e-9 * v0) << "step " << s;
      double m = 0;
      for (double x : sim.GetModel().Masses())
        m += x;
      EXPECT_NEAR(m, m0, 1e-9 * m0) << "step " << s;
      double d[3];
      sim.GetDeviceForce(d);
      EXPECT_TRUE(std::isfinite(d[0] + d[1] + d[2]));
      // Detection on the cut organ as it is now, against brute force.
      const auto& t = sim.GetOrganTets(0);
      std::vector<hss::collision::Object> objs(2);
      objs[0].Points = sim.GetOrganPoints(0);
      objs[0].NumberOfPoints = sim.GetOrganNumberOfPoints(0);
      objs[0].Tets = t.data();
      objs[0].NumberOfTets = static_cast<std::int64_t>(t.size() / 4);
      std::vector<double> tp;
      for (const auto& q : sim.GetToolPoints())
        tp.insert(tp.end(), { q.x, q.y, q.z - 0.015 }); // pushed into the block
      objs[1].Points = tp.data();
      objs[1].NumberOfPoints = static_cast<std::int64_t>(tp.size() / 3);
      objs[1].Tets = sim.GetToolTets().data();
      objs[1].NumberOfTets = static_cast<std::int64_t>(sim.GetToolTets().size() / 4);
      std::vector<hss::collision::Contact> ref, got;
      hss::collision::Detector brute, hier;
      hss::collision::Settings bs;
      bs.Algorithm = hss::collision::Method::BruteForce;
      brute.SetSettings(bs);
      ASSERT_TRUE(brute.Detect(objs, ref).Ok);
      ASSERT_TRUE(hier.Detect(objs, got).Ok);
      ASSERT_EQ(got.size(), ref.size()) << "step " << s;
      for (size_t i = 0; i < got.size(); ++i)
        ASSERT_TRUE(got[i].VertexObject == ref[i].VertexObject &&
          got[i].VertexId == ref[i].VertexId && got[i].TetId == ref[i].TetId);
    }
  }
  EXPECT_GT(airSteps, 50);
  EXPECT_GT(cutSteps, 500);
  const auto* cutter = sim.GetOrganCutter(0);
  EXPECT_EQ(cutter->GetNumberOfTets() * 4, static_cast<std::int64_t>(sim.GetOrganTets(0).size()));
  EXPECT_GT(cutter->GetNumberOfPoints(), 6 * 6 * 6);
  EXPECT_EQ(sim.GetOrganNumberOfPoints(0), cutter->GetNumberOfPoints());
  EXPECT_GT(sim.GetOrganSurface(0).size(), surface0) << "the cut opened no surface";

  // Reset undoes the cuts: the organ as loaded, and it can be cut again.
  const auto version = sim.GetOrganTopologyVersion(0);
  sim.Reset();
  EXPECT_GT(sim.GetOrganTopologyVersion(0), version); // the renderer sees the change
  EXPECT_EQ(sim.GetOrganNumberOfPoints(0), 6 * 6 * 6);
  EXPECT_EQ(sim.GetOrganTets(0), Block(5, 0.04, { 0, 0, 0 }).Tets);
  EXPECT_EQ(sim.GetOrganSurface(0).size(), surface0);
  EXPECT_NEAR(RestVolume(sim), v0, 1e-12 * v0);
  double mr = 0;
  for (double x : sim.GetModel().Masses())
    mr += x;
  EXPECT_NEAR(mr, m0, 1e-12 * m0);
  p = glm::dvec3(0.015, 0.02, 0.06);
  for (int s = 0; s < 500; ++s)
  {
    p += 1e-3 * (s < 400 ? glm::dvec3(0, 0, -0.03) : glm::dvec3(0.03, 0, 0));
    const double target[3] = { p.x, p.y, p.z };
    sim.SetToolTarget(target);
    ASSERT_TRUE(sim.Step(1e-3)) << sim.GetLastError();
  }
  EXPECT_GT(sim.GetOrganNumberOfPoints(0), 6 * 6 * 6);
  EXPECT_NEAR(RestVolume(sim), v0, 1e-9 * v0);
}

TEST(SimulationCut, TheNearRegionCutEqualsTheWholeOrganCut)
{
  // The same stroke with the cutter looking at the near-tool tets only
  // (cut.local, the default) and at the whole organ: the same mesh.
  std::vector<std::int64_t> tets[2];
  std::vector<double> points[2];
  int localSteps = 0, changedSteps = 0;
  for (int pass = 0; pass < 2; ++pass)
  {
    hss::response::Simulation sim;
    Scene(sim, true);
    std::string err;
    ASSERT_TRUE(sim.Set("cut.local", pass == 0 ? "true" : "false", &err));
    ASSERT_TRUE(sim.Initialize(&err)) << err;
    glm::dvec3 p(0.015, 0.02, 0.06);
    for (int s = 0; s < 700; ++s)
    {
      p += 1e-3 * (s < 400 ? glm::dvec3(0, 0, -0.03) : glm::dvec3(0.03, 0, 0));
      const double target[3] = { p.x, p.y, p.z };
      sim.SetToolTarget(target);
      ASSERT_TRUE(sim.Step(1e-3)) << sim.GetLastError();
      if (pass == 0 && sim.GetStatistics().CutTetsChanged > 0)
      {
        ++changedSteps;
        localSteps += sim.GetStatistics().CutLocal ? 1 : 0;
      }
    }
    tets[pass] = sim.GetOrganTets(0);
    points[pass].assign(
      sim.GetOrganPoints(0), sim.GetOrganPoints(0) + 3 * sim.GetOrganNumberOfPoints(0));
  }
  EXPECT_GT(changedSteps, 0);
  EXPECT_EQ(localSteps, changedSteps); // every cut of the stroke was a local one
  EXPECT_EQ(tets[0], tets[1]);
  EXPECT_EQ(points[0], points[1]);
}

TEST(SimulationCut, ACutPatchesTheNearRegionLikeARebuild)
{
  // The same stroke with the near-tool lists patched after each cut (the
  // default) and rebuilt from the whole organ after each cut: the same mesh,
  // the same contacts each step, the same motion; the patched run rebuilds
  // the lists less often.
  std::vector<std::int64_t> tets[2];
  std::vector<glm::dvec3> x[2];
  std::vector<std::vector<std::pair<std::int64_t, std::int64_t>>> contacts[2];
  int rebuilds[2] = { 0, 0 }, cuts = 0;
  for (int pass = 0; pass < 2; ++pass)
  {
    hss::response::Simulation sim;
    Scene(sim, true, 8);
    std::string err;
    ASSERT_TRUE(sim.Initialize(&err)) << err;
    glm::dvec3 p(0.015, 0.02, 0.06);
    for (int s = 0; s < 300; ++s)
    {
      p += 1e-3 * (s < 120 ? glm::dvec3(0, 0, -0.08) : glm::dvec3(0.08, 0, 0)); // 8 cm/s
      const double target[3] = { p.x, p.y, p.z };
      sim.SetToolTarget(target);
      ASSERT_TRUE(sim.Step(1e-3)) << sim.GetLastError();
      rebuilds[pass] += sim.GetStatistics().NearRegionRebuilt ? 1 : 0;
      if (sim.GetStatistics().CutTetsChanged > 0)
      {
        cuts += pass == 0 ? 1 : 0;
        if (pass == 1)
        {
          sim.InvalidateNearRegion();
        }
      }
      std::vector<std::pair<std::int64_t, std::int64_t>> c;
      for (const auto& cp : sim.GetContacts())
      {
        c.emplace_back(cp.Kind, cp.Vertex);
      }
      std::sort(c.begin(), c.end());
      contacts[pass].push_back(c);
    }
    tets[pass] = sim.GetOrganTets(0);
    x[pass] = sim.GetModel().Positions();
  }
  ASSERT_GE(cuts, 4);
  EXPECT_LE(rebuilds[0] + cuts, rebuilds[1]) << rebuilds[0] << " " << rebuilds[1] << " " << cuts;
  EXPECT_EQ(tets[0], tets[1]);
  for (size_t s = 0; s < contacts[0].size(); ++s)
  {
    ASSERT_EQ(contacts[0][s], contacts[1][s]) << "step " << s;
  }
  ASSERT_EQ(x[0].size(), x[1].size());
  double d = 0;
  for (size_t i = 0; i < x[0].size(); ++i)
  {
    d = std::max(d, glm::length(x[0][i] - x[1][i]));
  }
  EXPECT_LT(d, 1e-9); // m, in a 40 mm block (summation order only)
}

TEST(SimulationCut, ScenePaysOnlyForWhatItUsesAndNamesBadKeys)
{
  hss::response::Simulation plain;
  Scene(plain, false);
  std::string err;
  ASSERT_TRUE(plain.Initialize(&err)) << err;
  EXPECT_EQ(plain.GetOrganCutter(0), nullptr);
  EXPECT_EQ(plain.GetModel().GetNumberOfPoints(), 6 * 6 * 6) << "points reserved without cutting";

  hss::response::Simulation sim;
  EXPECT_FALSE(sim.Set("cut.mode", "carve", &err));
  EXPECT_NE(err.find("split or remove"), std::string::npos) << err;
  EXPECT_FALSE(sim.Set("cut.blade", "0,0,0,1,1", &err));
  EXPECT_NE(err.find("six"), std::string::npos) << err;
  EXPECT_FALSE(sim.Set("cut.blade", "1,1,1,1,1,1", &err));
  EXPECT_FALSE(sim.Set("cut.blade", "0,0,nan,1,1,1", &err));
  EXPECT_FALSE(sim.Set("cut.fragments", "maybe", &err));

  hss::response::Simulation noBlade;
  Scene(noBlade, true);
  noBlade.Settings().Cut.HasBlade = false;
  EXPECT_FALSE(noBlade.Initialize(&err));
  EXPECT_NE(err.find("cut.blade"), std::string::npos) << err;

  hss::response::Simulation wrongOrgan;
  Scene(wrongOrgan, true);
  ASSERT_TRUE(wrongOrgan.Set("cut.organs", "liver", &err));
  EXPECT_FALSE(wrongOrgan.Initialize(&err));
  EXPECT_NE(err.find("liver"), std::string::npos) << err;
}

TEST(SimulationCut, ThePhysicsRunnerCountsTheStepsThatCut)
{
  // The plunge and drag of PlungeAndDragThroughABlock driven through the
  // physics runner on its logical clock: the steps it counts as cutting lie
  // between those with the blade's tip 0.5 mm below the block's top and
  // those with it 0.5 mm above (the tip's height from the script).
  hss::response::Simulation sim;
  Scene(sim, true);
  std::string err;
  ASSERT_TRUE(sim.Initialize(&err)) << err;
  hss::response::PhysicsRunner runner(sim);
  auto at = [](int s)
  {
    return glm::dvec3(0.015, 0.02, 0.06) + 1e-3 * std::min(s + 1, 400) * glm::dvec3(0, 0, -0.03) +
      1e-3 * std::max(s + 1 - 400, 0) * glm::dvec3(0.03, 0, 0);
  };
  runner.SetToolSource(
    [&](double stamp, double target[3])
    {
      const glm::dvec3 p = at(static_cast<int>(std::lround(stamp * 1e3)));
      target[0] = p.x;
      target[1] = p.y;
      target[2] = p.z;
      return true;
    });
  std::uint64_t deep = 0, near = 0;
  for (int s = 0; s < 600; ++s)
  {
    runner.StepAt(s * 1e-3);
    ASSERT_EQ(runner.State(), hss::response::PhysicsState::Running) << sim.GetLastError();
    const double bladeTip = at(s).z - 0.012;
    deep += bladeTip < 0.0395;
    near += bladeTip <= 0.0405;
  }
  EXPECT_GT(deep, 200u);
  EXPECT_GE(runner.Statistics().CutSteps, deep);
  EXPECT_LE(runner.Statistics().CutSteps, near);
  EXPECT_EQ(runner.Statistics().Steps, 600u);
}
