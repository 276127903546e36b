// Backtracking, the three deformation responses, the feedback forces and the
// stability sweep of the simulation, on small meshes built in code.
#include "hssBacktrack.h"
#include "hssPort.h"
#include "hssSimulation.h"
#include "hssTestMeshes.h"
#include "hssTetModel.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <set>

using namespace hss::response;
using glm::dvec3;

namespace
{
struct Block
{
  hss::deform::TetModel Model;
  std::vector<dvec3> Points;
  std::vector<std::int64_t> Tets;
};

void BuildBlock(Block& b, int n, double h, double ox = 0, double oy = 0, double oz = 0)
{
  const auto mesh = hss::test::CubeOfTets(n, h, ox, oy, oz);
  b.Model.AddBody(mesh.Points.data(), mesh.NumberOfPoints(), mesh.Tets.data(), mesh.NumberOfTets(),
    hss::deform::Material());
  ASSERT_TRUE(b.Model.Finalize());
  b.Points = b.Model.Positions();
  b.Tets = mesh.Tets;
}

/// Organ: 4 x 4 x 4 cells of 5 mm (bottom fixed); tool: 2 x 2 x 2 cells of 2 mm
/// centred 2 mm above the organ's top (its base at `toolZ`); pushed down by
/// `travel`. `positive`: every organ tet of positive volume (as the cutter
/// wants them).
void MakeScene(Simulation& sim, double scale = 1.0, double density = 1050, double toolZ = 0.022,
  bool positive = false)
{
  auto organ = hss::test::CubeOfTets(4, 0.005 * scale);
  auto at = [&](std::int64_t i)
  { return dvec3(organ.Points[3 * i], organ.Points[3 * i + 1], organ.Points[3 * i + 2]); };
  for (size_t t = 0; positive && t + 3 < organ.Tets.size(); t += 4)
  {
    const dvec3 a = at(organ.Tets[t]);
    if (glm::dot(glm::cross(at(organ.Tets[t + 1]) - a, at(organ.Tets[t + 2]) - a),
          at(organ.Tets[t + 3]) - a) < 0)
      std::swap(organ.Tets[t + 2], organ.Tets[t + 3]);
  }
  std::vector<std::uint8_t> fixed(organ.NumberOfPoints(), 0);
  for (std::int64_t i = 0; i < organ.NumberOfPoints(); ++i)
    fixed[i] = organ.Points[3 * i + 2] == 0.0;
  sim.AddOrgan("organ", organ.Points, organ.Tets, fixed);
  const auto tool =
    hss::test::CubeOfTets(2, 0.002 * scale, 0.008 * scale, 0.008 * scale, toolZ * scale);
  sim.SetTool(tool.Points, tool.Tets);
  std::string e;
  ASSERT_TRUE(sim.Set("tool.speed", std::to_string(0.05 * scale), &e)) << e;
  ASSERT_TRUE(sim.Set("tool.travel", std::to_string(0.006 * scale), &e)) << e;
  ASSERT_TRUE(sim.Set("tissue.density", std::to_string(density), &e)) << e;
}

/// Settings by key, then Initialize(); fails the test on any error.
void InitializeWith(Simulation& sim, std::initializer_list<std::pair<const char*, const char*>> kv)
{
  std::string e;
  for (const auto& [key, value] : kv)
    ASSERT_TRUE(sim.Set(key, value, &e)) << e;
  ASSERT_TRUE(sim.Initialize(&e)) << e;
}

struct RunResult
{
  bool Finite = true;
  double EnergyMax = 0, Bound = 0, DisplacementMax = 0, DeviceMax = 0, PenetrationAfter = 0;
  double FeedbackMax = 0;
  int ContactSteps = 0;
  // The energy balance computed here, independent of the step's own
  // bookkeeping (GetEnergy, GetWorkDone): E(t) from the model's state
  // (StateEnergy) against E(0) plus W(t), the tool's work summed step by
  // step (ToolWork). Excess is the largest E(t) - E(0) - W(t) beyond the
  // rounding allowance BalanceSlack; ExcessStep the step (-1: none).
  double Excess = 0, StateEnergyMax = 0, WorkMax = 0;
  int ExcessStep = -1;
};

/// Kinetic plus elastic energy of the organs (J) from the model's state:
/// 1/2 sum m v^2 over the vertices from their masses and velocities, plus
/// the material's energy function of the positions (TetModel::PotentialEnergy,
/// at the nominal stiffness whatever the integrator).
double StateEnergy(Simulation& sim)
{
  hss::deform::TetModel& model = sim.GetModel();
  const std::vector<double>& m = model.Masses();
  const std::vector<dvec3>& v = model.Velocities();
  double kinetic = 0;
  for (size_t i = 0; i < v.size(); ++i)
    if (model.InverseMasses()[i] > 0) // fixed vertices do not move
      kinetic += 0.5 * m[i] * glm::dot(v[i], v[i]);
  return kinetic + model.PotentialEnergy();
}

/// The work (J) the tool did on the organs in the last step: the force the
/// step applied to the organs (the sum of its contact forces on the organ
/// vertices, Simulation::GetContactForces: the tool pushes with that force)
/// times the tool's displacement over the step. With the force at the end of
/// the step, a push whose force grows counts at least its work.
double ToolWork(const Simulation& sim, const dvec3& toolBefore, const dvec3& toolAfter)
{
  dvec3 f(0.0);
  for (const dvec3& fv : sim.GetContactForces())
    f += fv;
  return glm::dot(f, toolAfter - toolBefore);
}

/// Rounding allowance of the balance (J): both sides are sums of a few
/// thousand double terms (kinetic energy of 125 vertices, the energy of 384
/// tets, the work of every step), each good to a relative 1e-16, so a
/// relative 1e-12 of the energies in play covers their rounding; the
/// absolute 1e-24 J covers the first contact steps, where E and W are
/// below 1e-12 J and their rounding is not relative to either.
double BalanceSlack(double e0, double e, double work)
{
  return 1e-12 * (e0 + e + std::fabs(work)) + 1e-24;
}

dvec3 ToolPosition(const Simulation& sim)
{
  double p[3];
  sim.GetToolPosition(p);
  return dvec3(p[0], p[1], p[2]);
}

RunResult RunSteps(Simulation& sim, int steps, double dt)
{
  RunResult r;
  const double e0 = StateEnergy(sim);
  double work = 0;
  for (int s = 0; s < steps; ++s)
  {
    const dvec3 before = ToolPosition(sim);
    r.Finite = sim.Step(dt) && sim.IsFinite() && r.Finite;
    work += ToolWork(sim, before, ToolPosition(sim));
    const double e = StateEnergy(sim);
    const double excess = e - (e0 + work) - BalanceSlack(e0, e, work);
    if (excess > r.Excess)
    {
      r.Excess = excess;
      r.ExcessStep = s;
    }
    r.StateEnergyMax = std::max(r.StateEnergyMax, e);
    r.WorkMax = std::max(r.WorkMax, work);
    r.EnergyMax = std::max(r.EnergyMax, sim.GetEnergy());
    r.DisplacementMax = std::max(r.DisplacementMax, sim.GetMaxDisplacement());
    double d[3], f[3];
    sim.GetDeviceForce(d);
    sim.GetFeedbackForce(f);
    r.DeviceMax = std::max(r.DeviceMax, glm::length(dvec3(d[0], d[1], d[2])));
    r.FeedbackMax = std::max(r.FeedbackMax, glm::length(dvec3(f[0], f[1], f[2])));
    if (sim.GetStatistics().Contacts > 0)
    {
      ++r.ContactSteps;
      r.PenetrationAfter = std::max(r.PenetrationAfter, sim.GetStatistics().PenetrationAfter);
    }
  }
  r.Bound = sim.GetInitialEnergy() + sim.GetWorkDone();
  return r;
}
} // namespace

TEST(Backtrack, ErrorBoundHonoured)
{
  Block b;
  BuildBlock(b, 2, 0.5); // unit cube
  SurfaceQuery q;
  q.Build(b.Points.data(), b.Tets.data(), static_cast<std::int64_t>(b.Tets.size() / 4),
    b.Model.BodySurface(0), 0.5);
  EXPECT_TRUE(q.Inside(dvec3(0.3, 0.4, 0.5)));
  EXPECT_FALSE(q.Inside(dvec3(1.3, 0.4, 0.5)));
  const dvec3 from(0.37, 0.41, 1.6), to(0.52, 0.45, 0.7); // crosses z = 1
  const double tTrue = (1.6 - 1.0) / (1.6 - 0.7);
  const dvec3 truth = from + tTrue * (to - from);
  for (int steps = 1; steps <= 20; ++steps)
  {
    BacktrackSettings s;
    s.StepAmount = steps;
    const auto r = Backtrack(q, from, to, s);
    ASSERT_TRUE(r.Hit);
    EXPECT_FALSE(r.Tunnelled);
    EXPECT_NEAR(r.ErrorBound, glm::length(to - from) * std::ldexp(1.0, -steps), 1e-15);
    EXPECT_LE(glm::length(r.Point - truth), r.ErrorBound + 1e-15) << steps;
    EXPECT_NEAR(r.Normal.z, 1.0, 1e-12);
    EXPECT_NEAR(r.Depth, glm::length(to - truth), r.ErrorBound + 1e-15);
  }
  BacktrackSettings eps;
  eps.StepAmount = 50;
  eps.Epsilon = 1e-3;
  const auto r = Backtrack(q, from, to, eps);
  EXPECT_LT(r.Steps, 50);
  EXPECT_LE(glm::length(r.Point - truth), 1e-3);
}

TEST(Backtrack, TunnellingCaught)
{
  Block b;
  BuildBlock(b, 1, 0.01); // a 1 cm cube, one cell thick
  SurfaceQuery q;
  q.Build(b.Points.data(), b.Tets.data(), static_cast<std::int64_t>(b.Tets.size() / 4),
    b.Model.BodySurface(0), 0.01);
  const dvec3 from(0.004, 0.006, 0.05), to(0.005, 0.005, -0.05); // passes right through
  EXPECT_FALSE(q.Inside(to));
  const auto r = Backtrack(q, from, to, BacktrackSettings());
  ASSERT_TRUE(r.Hit);
  EXPECT_TRUE(r.Tunnelled);
  EXPECT_NEAR(r.Point.z, 0.01, 1e-12); // the entry face, not the exit face
  EXPECT_NEAR(r.Normal.z, 1.0, 1e-12);
  const auto miss = Backtrack(q, dvec3(0.02, 0, 0.05), dvec3(0.02, 0, -0.05), BacktrackSettings());
  EXPECT_FALSE(miss.Hit);
}

TEST(Simulation, SettingsByName)
{
  Simulation sim;
  std::string e;
  EXPECT_TRUE(sim.Set("response.preset", "clinical", &e));
  EXPECT_EQ(sim.Settings().Deformation, DeformationResponse::Contact);
  EXPECT_EQ(sim.Settings().Feedback, FeedbackResponse::Spring);
  EXPECT_EQ(sim.Settings().ForceMap.ForceThreshold, 2.0);
  EXPECT_FALSE(sim.Set("response.deformation", "glue", &e));
  EXPECT_NE(e.find("penalty, contact or spring"), std::string::npos);
  EXPECT_FALSE(sim.Set("no.such.key", "1", &e));
  EXPECT_NE(e.find("unknown key"), std::string::npos);
  EXPECT_FALSE(sim.Set("tissue.stiffness", "-3", &e));
  EXPECT_FALSE(sim.Set("tissue.stiffness", "nan", &e));
  EXPECT_TRUE(sim.Set("integrator", "implicit", &e));
  EXPECT_FALSE(sim.Initialize(&e)); // no meshes in the current directory
  EXPECT_NE(e.find("not found"), std::string::npos);
}

TEST(Simulation, TumourStiffnessFactorScalesEveryLaw)
{
  // The second organ (the tumour) is tumour.stiffness_factor times as stiff
  // as the first under every law: E for the FEM laws, the three moduli for
  // the Teschner energies.
  for (const char* law : { "neohookean", "corotational", "teschner" })
  {
    Simulation sim;
    MakeScene(sim);
    const auto lump = hss::test::CubeOfTets(2, 0.003, 0.02, 0.02, 0.0);
    sim.AddOrgan("tumour", lump.Points, lump.Tets, {});
    ASSERT_NO_FATAL_FAILURE(InitializeWith(sim,
      { { "tissue.model", law }, { "tissue.youngs_modulus", "13900" },
        { "tissue.stiffness", "2000" }, { "tumour.stiffness_factor", "3" } }));
    const auto& kidney = sim.GetModel().GetBodyMaterial(0);
    const auto& tumour = sim.GetModel().GetBodyMaterial(1);
    EXPECT_EQ(kidney.YoungsModulus, 13900) << law;
    EXPECT_EQ(tumour.YoungsModulus, 3 * 13900) << law;
    EXPECT_EQ(tumour.DistanceStiffness, 3 * kidney.DistanceStiffness) << law;
    EXPECT_EQ(tumour.VolumeStiffness, 3 * kidney.VolumeStiffness) << law;
    EXPECT_EQ(tumour.AreaStiffness, 3 * kidney.AreaStiffness) << law;
  }
}

TEST(Simulation, EachDeformationOption)
{
  for (const char* def : { "penalty", "contact", "spring" })
  {
    for (const char* fb : { "penalty", "deformable", "spring" })
    {
      Simulation sim;
      MakeScene(sim);
      ASSERT_NO_FATAL_FAILURE(
        InitializeWith(sim, { { "response.deformation", def }, { "response.feedback", fb } }));
      const RunResult r = RunSteps(sim, 160, 0.001);
      ASSERT_TRUE(r.Finite) << def << "/" << fb;
      EXPECT_GT(r.ContactSteps, 10) << def;
      // The tool went 4 mm below the organ's top: the organ gave way.
      EXPECT_GT(r.DisplacementMax, 1e-3) << def;
      EXPECT_LT(r.DisplacementMax, 0.02) << def;
      EXPECT_GT(r.FeedbackMax, 0.0) << def << "/" << fb;
      EXPECT_LE(r.DeviceMax, 2.0) << def << "/" << fb;
      if (std::string(def) == "contact")
      {
        // No penetration of the contact set beyond the stated tolerance (1e-3 tool edge).
        EXPECT_LE(r.PenetrationAfter, 1e-3 * 0.0024 + 1e-12) << fb;
      }
      else
      {
        EXPECT_LT(r.PenetrationAfter, 0.004) << def;
      }
    }
  }
}

TEST(Simulation, ContactSolveReportsWhetherItConverged)
{
  // The same push with the contact solve held to one sweep and a tolerance
  // no solve meets (1e-300 m), then with the defaults (100 sweeps, 1e-3
  // tool edge): the first stops above its tolerance and says so, the second
  // meets it every step. The residual is the
  // penetration the step leaves (the largest violation of the contact set).
  int unconverged[2] = { 0, 0 }, contactSteps[2] = { 0, 0 };
  for (int run = 0; run < 2; ++run)
  {
    Simulation sim;
    MakeScene(sim);
    if (run == 0)
    {
      ASSERT_NO_FATAL_FAILURE(InitializeWith(sim,
        { { "response.deformation", "contact" }, { "response.contact_tolerance", "1e-300" },
          { "response.contact_iterations", "1" }, { "integrator.iterations", "1" } }));
    }
    else
    {
      ASSERT_NO_FATAL_FAILURE(InitializeWith(sim, { { "response.deformation", "contact" } }));
    }
    const double tol = sim.GetContactTolerance();
    for (int s = 0; s < 160; ++s)
    {
      ASSERT_TRUE(sim.Step(0.001));
      const StepStatistics& st = sim.GetStatistics();
      EXPECT_EQ(st.ContactConverged, st.ContactResidual <= tol) << "step " << s;
      EXPECT_EQ(st.ContactUnconverged, st.ContactConverged ? 0 : 1) << "step " << s;
      EXPECT_LE(st.ContactIterations, run == 0 ? 1 : 100);
      if (st.Contacts > 0)
      {
        EXPECT_NEAR(st.ContactResidual, st.PenetrationAfter, 1e-15) << "step " << s;
        ++contactSteps[run];
      }
      unconverged[run] += st.ContactUnconverged;
    }
  }
  ASSERT_GT(contactSteps[0], 10);
  EXPECT_GT(unconverged[0], 10); // (a step whose projection is exact leaves 0)
  EXPECT_EQ(unconverged[1], 0);
}

TEST(Simulation, StabilitySweep)
{
  for (const char* def : { "penalty", "contact", "spring" })
  {
    for (double k : { 1e2, 1e4, 1e7 })
    {
      for (double dt : { 0.001, 0.033 })
      {
        Simulation sim;
        MakeScene(sim);
        const std::string ks = std::to_string(k);
        ASSERT_NO_FATAL_FAILURE(InitializeWith(sim,
          { { "response.deformation", def }, { "tissue.stiffness", ks.c_str() },
            { "integrator", "implicit" } }));
        const RunResult r = RunSteps(sim, dt > 0.01 ? 12 : 150, dt);
        ASSERT_TRUE(r.Finite) << def << " k " << k << " dt " << dt;
        // The step's own bound (GetEnergy against GetInitialEnergy +
        // GetWorkDone), a diagnostic, and the independent balance
        // (EnergyNeverExceedsTheToolsWork) for every response.
        EXPECT_LE(r.EnergyMax, r.Bound * 1.05 + 1e-9) << def << " k " << k << " dt " << dt;
        EXPECT_EQ(r.ExcessStep, -1)
          << def << " "
          << "k " << k << " dt " << dt << ": E(t) - E(0) - W(t) = " << r.Excess << " J at step "
          << r.ExcessStep;
        EXPECT_LT(r.DisplacementMax, 0.02) << def << " k " << k << " dt " << dt;
        EXPECT_LE(r.DeviceMax, 2.0);
      }
    }
  }
}

TEST(Simulation, StabilitySweepXPBD)
{
  // XPBD at every stiffness: finite, bounded, and its energy (kinetic plus
  // the energy of the forces its solve applied, Simulation::GetEnergy) never
  // above the initial energy plus the work done on the organs, both the
  // step's own figures (a diagnostic: at 10 iterations the nominal energy
  // of a stiff solve exceeds the tool's work, so the independent balance,
  // EnergyNeverExceedsTheToolsWork, runs the converged solve).
  for (const char* def : { "penalty", "contact", "spring" })
  {
    for (double k : { 1e2, 1e7 })
    {
      for (double dt : { 0.001, 0.033 })
      {
        Simulation sim;
        MakeScene(sim);
        const std::string ks = std::to_string(k);
        ASSERT_NO_FATAL_FAILURE(InitializeWith(
          sim, { { "response.deformation", def }, { "tissue.stiffness", ks.c_str() } }));
        const RunResult r = RunSteps(sim, dt > 0.01 ? 12 : 100, dt);
        ASSERT_TRUE(r.Finite) << def << " k " << k << " dt " << dt;
        EXPECT_GT(r.ContactSteps, 0) << def << " k " << k << " dt " << dt;
        EXPECT_LE(r.EnergyMax, r.Bound * (1 + 1e-9) + 1e-15) << def << " k " << k << " dt " << dt;
        EXPECT_LT(r.DisplacementMax, 0.02) << def << " k " << k << " dt " << dt;
        EXPECT_LE(r.DeviceMax, 2.0);
      }
    }
  }
}

TEST(Simulation, XPBDEnergyIsTheNominalOneWhenConverged)
{
  // Enough sub-steps make the XPBD solve converge: then the energy of its
  // forces and the nominal elastic energy of the positions agree.
  Simulation sim;
  MakeScene(sim);
  InitializeWith(sim,
    { { "response.deformation", "spring" }, { "tissue.stiffness", "1e3" },
      { "integrator.iterations", "1" }, { "integrator.substeps", "32" } });
  const RunResult r = RunSteps(sim, 100, 0.001);
  ASSERT_TRUE(r.Finite);
  ASSERT_GT(r.ContactSteps, 10);
  const double nominal = sim.GetNominalEnergy();
  ASSERT_GT(nominal, 0.0);
  EXPECT_NEAR(sim.GetEnergy(), nominal, 0.1 * nominal);
}

TEST(Simulation, EnergyNeverExceedsTheToolsWork)
{
  // The organ's energy, computed here from the model's masses, velocities
  // and energy function (StateEnergy), never exceeds its start plus the
  // work the tool did on it, integrated here from the contact forces the
  // steps applied and the tool's displacement (ToolWork): checked after
  // every step, not against the step's own bound.
  // Why it must hold: the spring and penalty responses couple the organ to
  // the tool by springs (zero-length, or one-sided along the contact
  // normal; their energy is not the organ's). A backward Euler step with
  // the tool already moved by dp applies the end-of-step force F; for a
  // convex elastic energy the organ's energy grows by at most F.dx and the
  // springs' by at most F.(dp - dx), so organ and springs together by at
  // most F.dp, the step's ToolWork. The penalty's damping acts on the organ
  // point's own velocity (a dashpot to the world: it only takes energy
  // out), so the step reports the penalty spring as the tool's force; with
  // the damping counted as the tool's, the balance failed by 3.7e-6 J at
  // 1e2 Pa. Implicit Euler is such a step (1 and 33 ms); so is XPBD when
  // its solve converges, with one sub-step and 100 iterations at 1 ms. At
  // its default 10 iterations the stiff solve leaves strain whose nominal
  // energy exceeds the tool's work (0.026 J against 0.0036 J at 1e7 Pa, see
  // GetEnergy); at 33 ms even 1000 iterations leave 0.44 J against 0.9 mJ
  // at 1e7 Pa, so XPBD is checked at 1 ms. Stiffnesses 1e2, 1e4 and 1e7 Pa.
  // Contact holds each contact point on the tool's surface as a rigid
  // one-sided constraint of the model's solve (TetModel's Contact anchors)
  // and reports the constraint's force, plus that of the projection after
  // the solve, which takes what the solve's tolerance left. The same
  // argument holds: the constraint's force F at the end of the step, on a
  // point that starts outside the tool where it was and ends on its
  // surface, moves it by at most what the tool moved along n, so
  // F.dx <= F.dp. It needs every point that pushed to stay in the set
  // while it is at the surface (Simulation's held contacts) and to keep
  // its material point: without them at 1 ms, 1e4 Pa, the flickering set
  // put in 1.9 mJ over the tool's work (implicit) and 5.2 mJ (XPBD);
  // projected after a solve that did not know of it (the organ sprang back
  // under the tool in the solve, the projection pushed the contact
  // vertices back alone, by up to 5.5 mm), 8.7 J at 1e7 Pa.
  struct Case
  {
    const char* Integrator;
    const char* Iterations;
    double Dt;
  };
  for (const char* def : { "spring", "penalty", "contact" })
  {
    for (const Case& c : { Case{ "implicit", "10", 0.001 }, Case{ "implicit", "10", 0.033 },
           Case{ "xpbd", "100", 0.001 } })
    {
      for (double k : { 1e2, 1e4, 1e7 })
      {
        Simulation sim;
        MakeScene(sim);
        const std::string ks = std::to_string(k);
        ASSERT_NO_FATAL_FAILURE(InitializeWith(sim,
          { { "response.deformation", def }, { "tissue.stiffness", ks.c_str() },
            { "integrator", c.Integrator }, { "integrator.iterations", c.Iterations } }));
        const RunResult r = RunSteps(sim, c.Dt > 0.01 ? 12 : 150, c.Dt);
        const std::string what =
          std::string(def) + " " + c.Integrator + " k " + ks + " dt " + std::to_string(c.Dt);
        ASSERT_TRUE(r.Finite) << what;
        ASSERT_GT(r.ContactSteps, 0) << what;
        EXPECT_GT(r.WorkMax, 0.0) << what << ": the tool pushed the organ";
        EXPECT_GT(r.StateEnergyMax, 0.0) << what;
        EXPECT_EQ(r.ExcessStep, -1) << what << ": E(t) - E(0) - W(t) = " << r.Excess
                                    << " J above the slack at step " << r.ExcessStep;
        // The energy computed here is the model's kinetic plus nominal energy.
        EXPECT_NEAR(StateEnergy(sim), sim.GetNominalEnergy(), 1e-12 * sim.GetNominalEnergy())
          << what;
      }
    }
  }
}

TEST(Simulation, ContactForceIsWhatHoldsTheOrgan)
{
  // The contact response, the tool pushed in and held: once the organ is at
  // rest the force the step reports on the organ (GetContactForces, what
  // the tool pushes with and the device should feel) balances the organ's
  // elastic forces on its free vertices, computed here. Projected after the
  // solve, the contact held the organ with 6 N where it pushed back with a
  // fraction of that (1e4 Pa): the inertia of the projection's jumps.
  // Backward Euler at 1e4 and 1e7 Pa; XPBD at 1e4 Pa: at 1e7 Pa its 100
  // iterations are far from converged, and neither its contact force nor
  // its nominal elastic force is the solution's (7079 N against 2.7 N at
  // 100 iterations, 2446 N against 1483 N at 5000).
  for (const char* integrator : { "implicit", "xpbd" })
  {
    for (const char* k : { "1e4", "1e7" })
    {
      if (std::string(integrator) == "xpbd" && std::string(k) == "1e7")
        continue;
      Simulation sim;
      MakeScene(sim);
      ASSERT_NO_FATAL_FAILURE(InitializeWith(sim,
        { { "response.deformation", "contact" }, { "tissue.stiffness", k },
          { "integrator", integrator }, { "integrator.iterations", "100" } }));
      const RunResult r = RunSteps(sim, 600, 0.001);
      ASSERT_TRUE(r.Finite);
      std::vector<dvec3> elastic;
      sim.GetModel().ComputeElasticForces(elastic);
      dvec3 contact(0.0), held(0.0);
      for (const dvec3& f : sim.GetContactForces())
        contact += f;
      for (size_t v = 0; v < elastic.size(); ++v)
        if (sim.GetModel().InverseMasses()[v] > 0)
          held += elastic[v];
      const std::string what = std::string(integrator) + " k " + k;
      EXPECT_GT(-contact.z, 0.01) << what << ": the tool pushes down";
      EXPECT_NEAR(glm::length(contact + held), 0.0, 0.01 * glm::length(contact))
        << what << ": contact " << contact.z << " N, elastic " << held.z << " N";
    }
  }
}

TEST(Simulation, PenaltyForceIsTheSpringsNotTheDamping)
{
  // The penalty response (implicit Euler): the force the step reports on
  // each organ vertex is, by hand from the step's contacts and the end
  // positions, the sum over its contacts of its weight times the spring's
  // k max(0, -n.(p - reference)) n, whatever the damping (0 or 50 N s/m);
  // the damping changes the motion only.
  for (const char* damping : { "0", "50" })
  {
    Simulation sim;
    MakeScene(sim);
    ASSERT_NO_FATAL_FAILURE(InitializeWith(sim,
      { { "response.deformation", "penalty" }, { "integrator", "implicit" },
        { "response.penalty_damping", damping }, { "response.penalty_stiffness", "200" } }));
    const auto& X = sim.GetModel().Positions();
    int checked = 0;
    double largest = 0;
    for (int s = 0; s < 150; ++s)
    {
      ASSERT_TRUE(sim.Step(0.001));
      const std::vector<ContactPoint>& contacts = sim.GetContacts();
      if (contacts.empty())
        continue;
      std::vector<dvec3> expected(X.size(), dvec3(0.0));
      for (const ContactPoint& c : contacts)
      {
        dvec3 p(0.0);
        for (int k = 0; k < 4; ++k)
          if (c.Ids[k] >= 0)
            p += c.W[k] * X[c.Ids[k]];
        const dvec3 ref = c.Kind == 0 ? c.Reference : sim.GetToolPoints()[c.Vertex];
        const double depth = std::max(0.0, -glm::dot(c.Direction, p - ref));
        for (int k = 0; k < 4; ++k)
          if (c.Ids[k] >= 0)
            expected[c.Ids[k]] += c.W[k] * 200 * depth * c.Direction;
      }
      const std::vector<dvec3>& reported = sim.GetContactForces();
      for (size_t v = 0; v < X.size(); ++v)
      {
        EXPECT_NEAR(
          glm::length(reported[v] - expected[v]), 0.0, 1e-9 * (1 + glm::length(expected[v])))
          << "damping " << damping << " step " << s << " vertex " << v;
        largest = std::max(largest, glm::length(expected[v]));
      }
      ++checked;
    }
    EXPECT_GT(checked, 10) << "damping " << damping;
    EXPECT_GT(largest, 0.1) << "damping " << damping << ": the springs pushed";
  }
}

TEST(Simulation, ExplicitDivergenceIsContained)
{
  // Verlet at 1e7 Pa and 33 ms is far beyond its stability limit: the step
  // that blows up is detected and undone, nothing non-finite comes out, and
  // the model stops until Reset().
  Simulation sim;
  MakeScene(sim);
  InitializeWith(sim,
    { { "integrator", "verlet" }, { "tissue.stiffness", "1e7" },
      { "response.deformation", "penalty" } });
  int failed = 0;
  for (int s = 0; s < 40; ++s)
  {
    failed += !sim.Step(0.033);
    ASSERT_TRUE(sim.IsFinite()) << "step " << s;
    EXPECT_LT(sim.GetMaxDisplacement(), sim.GetSceneSize()) << "step " << s;
    double d[3];
    sim.GetDeviceForce(d);
    EXPECT_LE(glm::length(dvec3(d[0], d[1], d[2])), 2.0);
  }
  EXPECT_TRUE(sim.HasDiverged());
  EXPECT_GT(failed, 0);
  EXPECT_NE(sim.GetLastError().find("diverged"), std::string::npos) << sim.GetLastError();
  double f[3];
  sim.GetFeedbackForce(f);
  EXPECT_EQ(glm::length(dvec3(f[0], f[1], f[2])), 0.0) << "a diverged model gives no force";
  sim.Reset();
  EXPECT_FALSE(sim.HasDiverged());
  EXPECT_EQ(sim.GetMaxDisplacement(), 0.0);
}

// Near-incompressible neo-Hookean tissue under XPBD, the tool pressing
// 6 mm in: without the stiff-volume bound (hssXpbdKernels.h) a motion grew
// from rounding step by step until the divergence check stopped the model
// (the block at 0.499 within 6 s). With it the model runs 6 s at 0.49 and
// 0.499, as at the scenes' 0.45, no vertex further than the tool's travel
// and twice the tool's size from rest.
TEST(Simulation, NearIncompressibleNeoHookeanXpbdStaysBounded)
{
  for (const char* nu : { "0.499", "0.49", "0.45" })
  {
    Simulation sim;
    MakeScene(sim);
    InitializeWith(sim,
      { { "tissue.model", "neohookean" }, { "tissue.youngs_modulus", "13900" },
        { "tissue.poisson_ratio", nu }, { "integrator", "xpbd" },
        { "integrator.iterations", "1" } });
    std::string why;
    EXPECT_TRUE(sim.GetModel().CheckXpbdSchedule(&why)) << nu << ": " << why;
    double moved = 0;
    for (int s = 0; s < 6000 && !sim.HasDiverged(); ++s)
    {
      sim.Step(0.001);
      moved = std::max(moved, sim.GetMaxDisplacement());
    }
    EXPECT_FALSE(sim.HasDiverged()) << nu << ": " << sim.GetLastError();
    EXPECT_LT(moved, 0.006 + 0.008) << nu;
  }
}

TEST(Simulation, Extremes)
{
  const double inf = 1e300;
  (void)inf;
  struct Case
  {
    const char* Name;
    double Scale, Density;
    std::vector<std::pair<std::string, std::string>> Sets;
    bool Teleport;
  };
  const std::vector<Case> cases = {
    { "1e6 N push", 1, 1050,
      { { "response.deformation", "penalty" }, { "response.feedback", "penalty" },
        { "response.penalty_stiffness", "1e9" } },
      false },
    { "teleport", 1, 1050, { { "response.deformation", "spring" } }, true },
    { "teleport contact", 1, 1050, { { "response.deformation", "contact" } }, true },
    { "1e-9 kg masses", 1, 1050 * 1e-9 / 1.6e-5, { { "response.deformation", "contact" } }, false },
    { "1000x smaller", 1e-3, 1050, { { "response.deformation", "contact" } }, false },
    { "1000x larger", 1e3, 1050, { { "response.deformation", "penalty" } }, false },
  };
  for (const Case& c : cases)
  {
    Simulation sim;
    MakeScene(sim, c.Scale, c.Density);
    std::string e;
    for (const auto& kv : c.Sets)
      ASSERT_TRUE(sim.Set(kv.first, kv.second, &e)) << e;
    ASSERT_TRUE(sim.Initialize(&e)) << e;
    RunResult r;
    if (c.Teleport)
    {
      const double below[3] = { 0.01, 0.01, -0.01 }; // through the organ in one step
      sim.SetToolTarget(below);
      r = RunSteps(sim, 30, 0.001);
    }
    else
    {
      r = RunSteps(sim, 150, 0.001);
    }
    ASSERT_TRUE(r.Finite) << c.Name;
    EXPECT_LT(r.DisplacementMax, 0.05 * c.Scale) << c.Name;
    EXPECT_LE(r.DeviceMax, 2.0) << c.Name;
    if (std::string(c.Name) == "1e6 N push")
      EXPECT_GT(r.FeedbackMax, 1e5) << "the raw force is huge, the device force is bounded";
  }
}

TEST(Simulation, DegenerateInput)
{
  // Coincident vertices and a near-degenerate tet in the organ.
  auto organ = hss::test::CubeOfTets(3, 0.005);
  const std::int64_t n = organ.NumberOfPoints();
  organ.Points.insert(organ.Points.end(),
    { 0.0, 0.0, 0.015, 0.0, 0.0, 0.015, 0.005, 0.0, 0.015, 0.0025, 1e-12, 0.015 });
  organ.Tets.insert(organ.Tets.end(), { n, n + 1, n + 2, n + 3 });
  std::vector<std::uint8_t> fixed(organ.NumberOfPoints(), 0);
  for (std::int64_t i = 0; i < n; ++i)
    fixed[i] = organ.Points[3 * i + 2] == 0.0;
  Simulation sim;
  sim.AddOrgan("organ", organ.Points, organ.Tets, fixed);
  const auto tool = hss::test::CubeOfTets(1, 0.003, 0.0, 0.0, 0.017);
  sim.SetTool(tool.Points, tool.Tets);
  std::string e;
  ASSERT_TRUE(sim.Set("tool.speed", "0.05", &e));
  ASSERT_TRUE(sim.Initialize(&e)) << e;
  EXPECT_GT(sim.GetModel().GetNumberOfDegenerateElements(), 0);
  const RunResult r = RunSteps(sim, 150, 0.001);
  EXPECT_TRUE(r.Finite);
  EXPECT_LT(r.DisplacementMax, 0.05);
  EXPECT_LE(r.DeviceMax, 2.0);
}

namespace
{
/// MakeScene's organ and tool 8 mm higher (its centre at z = 32 mm), the
/// tool through a port straight above it (the shaft along -z, 68 mm in),
/// a scalpel whose blade, 12 mm along x, is 10 mm below the tool's centre:
/// at the start its edge is 2 mm above the organ's top.
void MakeScalpelScene(Simulation& sim)
{
  MakeScene(sim, 1.0, 1050, 0.030, true);
  ASSERT_NO_FATAL_FAILURE(InitializeWith(sim,
    { { "ports.main.position", "0.01, 0.01, 0.1" }, { "ports.main.axis", "0, 0, -1" },
      { "instrument.port", "main" }, { "cut.enabled", "true" },
      { "cut.blade", "-0.006, 0, -0.01, 0.006, 0, -0.01" } }));
  ASSERT_TRUE(sim.HasPort());
  ASSERT_EQ(sim.GetInstrumentKind(), "scalpel");
}

dvec3 Blade(const Simulation& sim, int end)
{
  double a[3], b[3];
  sim.GetBlade(a, b);
  return end == 0 ? dvec3(a[0], a[1], a[2]) : dvec3(b[0], b[1], b[2]);
}
} // namespace

TEST(Simulation, TheBladeTurnsWithTheRollAboutTheShaft)
{
  Simulation sim;
  ASSERT_NO_FATAL_FAILURE(MakeScalpelScene(sim));
  const dvec3 a0(-0.006, 0, -0.01), b0(0.006, 0, -0.01);
  EXPECT_EQ(Blade(sim, 0), a0); // roll 0: cut.blade as given
  EXPECT_EQ(Blade(sim, 1), b0);
  // A quarter turn about the shaft (0, 0, -1), right-handed: x goes to -y,
  // y to x, z stays (by hand: (0,0,-1) x (1,0,0) = (0,-1,0)).
  hss::port::Dof d = sim.GetInstrumentStart();
  d.Roll = std::acos(-1.0) / 2;
  sim.SetInstrument(d);
  EXPECT_NEAR(glm::length(Blade(sim, 0) - dvec3(0, 0.006, -0.01)), 0.0, 1e-15);
  EXPECT_NEAR(glm::length(Blade(sim, 1) - dvec3(0, -0.006, -0.01)), 0.0, 1e-15);
  // A tilted shaft and roll 0.7: the rotation composed by hand in the
  // shaft's frame (e1 the jaw plane's side at roll 0, e2 = shaft x e1):
  // v = a e1 + b e2 + c k goes to a (cos e1 + sin e2) + b (cos e2 - sin e1) + c k.
  d.Pitch = 0.3;
  d.Yaw = -0.2;
  d.Roll = 0.7;
  sim.SetInstrument(d);
  const hss::port::Dof level{ d.Pitch, d.Yaw, d.Insertion, 0.0, 0.0 };
  const hss::port::Pose pose =
    hss::port::InstrumentPose(sim.GetPort(), level, sim.GetInstrumentLimits());
  const dvec3 k = pose.Shaft, e1 = pose.Side, e2 = glm::cross(k, e1);
  ASSERT_NEAR(glm::dot(k, e1), 0.0, 1e-15);
  const double c = std::cos(0.7), s = std::sin(0.7);
  for (int end = 0; end < 2; ++end)
  {
    const dvec3 v = end == 0 ? a0 : b0;
    const double x = glm::dot(v, e1), y = glm::dot(v, e2), z = glm::dot(v, k);
    const dvec3 hand = x * (c * e1 + s * e2) + y * (c * e2 - s * e1) + z * k;
    EXPECT_NEAR(glm::length(Blade(sim, end) - hand), 0.0, 1e-15) << "end " << end;
  }
  // The same turn carries the jaw plane's side (hssPort.h) where the pose puts it.
  EXPECT_NEAR(glm::length(RollAboutAxis(e1, k, 0.7) -
                hss::port::InstrumentPose(sim.GetPort(), d, sim.GetInstrumentLimits()).Side),
    0.0, 1e-15);
}

TEST(Simulation, ARolledBladeCutsAcrossAnotherPlane)
{
  // The scalpel plunged 10 mm into the organ along its shaft, once at roll
  // 0 (the blade along x: the cut is the plane y = 10 mm through the blade)
  // and once rolled a quarter turn (the blade along y: the plane x = 10 mm).
  // The cut faces' vertices, at rest, lie within 0.5 mm of that plane and
  // spread along the other axis.
  for (int rolled = 0; rolled < 2; ++rolled)
  {
    Simulation sim;
    ASSERT_NO_FATAL_FAILURE(MakeScalpelScene(sim));
    // The blade turns first, 2 mm above the organ (a blade turned in
    // tissue cuts as it turns).
    hss::port::Dof d = sim.GetInstrumentStart();
    d.Roll = rolled ? std::acos(-1.0) / 2 : 0.0;
    sim.SetInstrument(d);
    ASSERT_TRUE(sim.Step(0.001)) << sim.GetLastError();
    EXPECT_EQ(sim.GetStatistics().CutTetsChanged, 0);
    for (int s = 0; s < 140; ++s)
    {
      d.Insertion += 1e-4;
      sim.SetInstrument(d);
      ASSERT_TRUE(sim.Step(0.001)) << sim.GetLastError();
    }
    const TopologyEdit all = sim.GetOrganTopology(0);
    const auto& rest = sim.GetModel().RestPositions();
    const std::int64_t off = sim.GetOrganOffset(0);
    std::set<std::int64_t> onCut;
    for (size_t f = 0; f < all.FlagFaces.size(); ++f)
      if (all.Flags[f])
        onCut.insert(all.FlagFaces[f].begin(), all.FlagFaces[f].end());
    ASSERT_GT(onCut.size(), 4u) << "rolled " << rolled << ": the blade cut nothing";
    double offPlane = 0, along = 0;
    for (std::int64_t v : onCut)
    {
      const dvec3 p = rest[off + v];
      offPlane = std::max(offPlane, std::fabs((rolled ? p.x : p.y) - 0.01));
      along = std::max(along, std::fabs((rolled ? p.y : p.x) - 0.01));
    }
    EXPECT_LE(offPlane, 5e-4) << "rolled " << rolled;
    EXPECT_GE(along, 4e-3) << "rolled " << rolled;
  }
}
