// The soft-tissue model: mesh set-up, forces as the energy gradient, the
// stiff-setting stability of XPBD and implicit Euler, the statics they agree
// on, and the VTK filter.
#include "hssTestMeshes.h"
#include "hssTetModel.h"
#include "vtkHSSTissueModel.h"

#include "vtkCellArray.h"
#include "vtkCommand.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkTestErrorObserver.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGrid.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <cmath>

using namespace hss::deform;

namespace
{
Material Stiff(double k, double density = 1000)
{
  Material m;
  m.Density = density;
  m.DistanceStiffness = k;
  m.VolumeStiffness = 10 * k;
  m.AreaStiffness = k;
  m.Damping = 2.0;
  return m;
}

/// A 3x3x3 block of 1 cm cubes, bottom layer (z = 0) fixed.
TetModel Block(const Material& m, Integrator method, int iterations = 10, int substeps = 1)
{
  const auto mesh = hss::test::CubeOfTets(3, 0.01);
  std::vector<std::uint8_t> fixed(mesh.NumberOfPoints(), 0);
  for (std::int64_t i = 0; i < mesh.NumberOfPoints(); ++i)
  {
    fixed[i] = mesh.Points[3 * i + 2] == 0.0;
  }
  TetModel model;
  model.AddBody(mesh.Points.data(), mesh.NumberOfPoints(), mesh.Tets.data(), mesh.NumberOfTets(), m,
    fixed.data());
  std::string error;
  EXPECT_TRUE(model.Finalize(&error)) << error;
  IntegratorSettings s;
  s.Method = method;
  s.Iterations = iterations;
  s.Substeps = substeps;
  model.SetSettings(s);
  return model;
}

/// A rigid ceiling over vertex v at `at`: a Contact anchor, n = -z.
Anchor Ceiling(std::int64_t v, const glm::dvec3& at)
{
  Anchor a;
  a.Vertex[0] = v;
  a.Weight[0] = 1;
  a.Type = Anchor::Contact;
  a.Direction = glm::dvec3(0, 0, -1);
  a.Target = at;
  a.Stiffness = 1; // unused: a contact has no spring
  return a;
}

double TotalEnergy(const TetModel& m)
{
  return m.PotentialEnergy() + m.KineticEnergy();
}
} // namespace

TEST(TetModel, SetUp)
{
  const auto mesh = hss::test::CubeOfTets(2, 0.5);
  TetModel model;
  model.AddBody(mesh.Points.data(), mesh.NumberOfPoints(), mesh.Tets.data(), mesh.NumberOfTets(),
    Stiff(1e3, 800));
  ASSERT_TRUE(model.Finalize());
  double mass = 0;
  for (double m : model.Masses())
  {
    mass += m;
  }
  EXPECT_NEAR(mass, 800.0 * 1.0, 1e-9);
  // 6 faces x 4 squares x 2 triangles on the surface, outward.
  EXPECT_EQ(model.BodySurface(0).size(), 48u);
  const auto& x = model.Positions();
  for (const auto& t : model.BodySurface(0))
  {
    const glm::dvec3 n = glm::cross(x[t[1]] - x[t[0]], x[t[2]] - x[t[0]]);
    const glm::dvec3 c = (x[t[0]] + x[t[1]] + x[t[2]]) / 3.0 - glm::dvec3(0.5);
    EXPECT_GT(glm::dot(n, c), 0.0);
  }
  EXPECT_EQ(model.PotentialEnergy(), 0.0);
  EXPECT_EQ(model.GetNumberOfDegenerateElements(), 0);

  Integrator m;
  EXPECT_TRUE(ParseIntegrator("implicit", m));
  EXPECT_EQ(m, Integrator::ImplicitEuler);
  EXPECT_FALSE(ParseIntegrator("rk4", m));

  TetModel bad;
  const std::int64_t tet[4] = { 0, 1, 2, 7 };
  const double pts[9] = { 0, 0, 0, 1, 0, 0, 0, 1, 0 };
  bad.AddBody(pts, 3, tet, 1, Material());
  std::string error;
  EXPECT_FALSE(bad.Finalize(&error));
  EXPECT_NE(error.find("point 7"), std::string::npos);
}

TEST(TetModel, ForcesAreTheNegativeEnergyGradient)
{
  TetModel model = Block(Stiff(1e4), Integrator::XPBD);
  auto& x = model.Positions();
  for (size_t i = 0; i < x.size(); ++i)
  {
    x[i] += 0.002 * glm::dvec3(std::sin(3.0 * i), std::cos(5.0 * i), std::sin(7.0 * i + 1));
  }
  std::vector<glm::dvec3> f;
  model.ComputeElasticForces(f);
  const double h = 1e-7;
  double maxErr = 0, maxF = 0;
  for (size_t i = 0; i < x.size(); i += 7)
  {
    for (int c = 0; c < 3; ++c)
    {
      const double keep = x[i][c];
      x[i][c] = keep + h;
      const double ep = model.PotentialEnergy();
      x[i][c] = keep - h;
      const double em = model.PotentialEnergy();
      x[i][c] = keep;
      const double fd = -(ep - em) / (2 * h);
      maxErr = std::max(maxErr, std::fabs(fd - f[i][c]));
      maxF = std::max(maxF, std::fabs(f[i][c]));
    }
  }
  EXPECT_GT(maxF, 0.0);
  EXPECT_LT(maxErr, 1e-5 * maxF + 1e-9);
}

TEST(TetModel, StiffSettingsStayStable)
{
  for (Integrator method : { Integrator::XPBD, Integrator::ImplicitEuler })
  {
    for (double dt : { 0.001, 0.033 })
    {
      for (double k : { 1e2, 1e5, 1e7 })
      {
        TetModel model = Block(Stiff(k), method);
        // Squash the top layer by 30 % and let go.
        for (auto& p : model.Positions())
        {
          p.z *= p.z > 0.025 ? 0.7 : 1.0;
        }
        const double e0 = TotalEnergy(model);
        double emax = 0;
        for (int s = 0; s < 60; ++s)
        {
          model.Step(dt);
          emax = std::max(emax, TotalEnergy(model));
        }
        ASSERT_TRUE(model.IsFinite()) << IntegratorName(method) << " dt " << dt << " k " << k;
        EXPECT_LE(emax, e0 * (1 + 1e-6)) << IntegratorName(method) << " dt " << dt << " k " << k;
        EXPECT_LT(model.MaxDisplacement(), 0.03);
      }
    }
  }
}

TEST(TetModel, VerletIsOnlyStableForSmallSteps)
{
  TetModel soft = Block(Stiff(1e2), Integrator::Verlet);
  soft.Positions().back().z += 0.002;
  const double e0 = TotalEnergy(soft);
  for (int s = 0; s < 200; ++s)
  {
    soft.Step(0.001);
  }
  EXPECT_TRUE(soft.IsFinite());
  EXPECT_LE(TotalEnergy(soft), e0 * 1.01);

  TetModel stiff = Block(Stiff(1e7), Integrator::Verlet);
  stiff.Positions().back().z += 0.002;
  const double e1 = TotalEnergy(stiff);
  for (int s = 0; s < 20; ++s)
  {
    stiff.Step(0.033);
  }
  EXPECT_TRUE(!stiff.IsFinite() || TotalEnergy(stiff) > 1e3 * e1)
    << "explicit Verlet is expected to blow up at 1e7 Pa and 33 ms";
}

TEST(TetModel, IntegratorsAgreeOnStatics)
{
  // Pull the top layer up with 0.05 N per vertex until it settles.
  std::vector<double> tops;
  for (Integrator method : { Integrator::ImplicitEuler, Integrator::XPBD })
  {
    // XPBD's stiffness depends on its iteration count: converge it with sub-steps.
    TetModel model = Block(Stiff(2e3), method, 20, method == Integrator::XPBD ? 10 : 1);
    std::vector<glm::dvec3> ext(model.GetNumberOfPoints(), glm::dvec3(0.0));
    for (size_t i = 0; i < ext.size(); ++i)
    {
      if (model.RestPositions()[i].z > 0.025)
      {
        ext[i].z = 0.05;
      }
    }
    for (int s = 0; s < 150; ++s)
    {
      model.Step(0.01, ext.data());
    }
    ASSERT_TRUE(model.IsFinite());
    EXPECT_LT(model.KineticEnergy(), 1e-9);
    // Static equilibrium: elastic forces balance the pull at the free vertices.
    std::vector<glm::dvec3> f;
    model.ComputeElasticForces(f);
    double residual = 0;
    for (size_t i = 0; i < ext.size(); ++i)
    {
      if (model.InverseMasses()[i] > 0)
      {
        residual = std::max(residual, glm::length(f[i] + ext[i]));
      }
    }
    EXPECT_LT(residual, 0.01) << IntegratorName(method);
    tops.push_back(model.Positions().back().z - model.RestPositions().back().z);
  }
  EXPECT_GT(tops[0], 1e-4);
  EXPECT_NEAR(tops[0], tops[1], 0.05 * tops[0]);
}

TEST(TetModel, ContactAnchorsHoldTheirPointsWithTheForceItTakes)
{
  // The top layer pulled up by 0.05 N per vertex against a ceiling at its
  // rest height (a Contact anchor on each top vertex, n = -z), and a floor
  // far below a middle vertex (n = +z, never reached): the top stays at the
  // ceiling, each ceiling holds it with the pull (the elastic forces vanish
  // at rest), and the floor applies nothing. Backward Euler and XPBD
  // (converged by sub-steps).
  for (Integrator method : { Integrator::ImplicitEuler, Integrator::XPBD })
  {
    TetModel model = Block(Stiff(2e3), method, 20, method == Integrator::XPBD ? 10 : 1);
    std::vector<glm::dvec3> ext(model.GetNumberOfPoints(), glm::dvec3(0.0));
    std::vector<Anchor> anchors;
    std::int64_t middle = -1;
    for (std::int64_t i = 0; i < model.GetNumberOfPoints(); ++i)
    {
      const glm::dvec3 x = model.RestPositions()[i];
      if (x.z > 0.025)
      {
        ext[i].z = 0.05;
        anchors.push_back(Ceiling(i, x));
      }
      else if (x.z > 0.005 && x.z < 0.015 && middle < 0)
      {
        middle = i;
      }
    }
    ASSERT_GE(middle, 0);
    Anchor floor;
    floor.Vertex[0] = middle;
    floor.Weight[0] = 1;
    floor.Type = Anchor::Contact;
    floor.Direction = glm::dvec3(0, 0, 1);
    floor.Target = glm::dvec3(0, 0, -1);
    anchors.push_back(floor);
    model.SetAnchors(anchors);
    for (int s = 0; s < 150; ++s)
    {
      model.Step(0.01, ext.data());
    }
    ASSERT_TRUE(model.IsFinite()) << IntegratorName(method);
    for (size_t a = 0; a + 1 < anchors.size(); ++a)
    {
      const std::int64_t v = anchors[a].Vertex[0];
      EXPECT_LE(model.Positions()[v].z, anchors[a].Target.z + 1e-9) << IntegratorName(method);
      const glm::dvec3 f = model.AnchorAppliedForce(a, 0.01);
      EXPECT_NEAR(f.z, -0.05, 0.05 * 0.01) << IntegratorName(method) << " vertex " << v;
      EXPECT_NEAR(glm::length(glm::dvec3(f.x, f.y, 0.0)), 0.0, 1e-12) << IntegratorName(method);
      EXPECT_EQ(glm::length(model.AnchorForce(anchors[a])), 0.0) << "a contact has no spring";
    }
    EXPECT_EQ(glm::length(model.AnchorAppliedForce(anchors.size() - 1, 0.01)), 0.0)
      << IntegratorName(method) << ": the floor was never reached";
  }
}

TEST(TetModel, NewtonWithContactsConvergesAndTheSolveMeetsThem)
{
  // A ceiling (a Contact anchor on each top vertex, n = -z) pressed 2 mm
  // into the block over 0.1 s, backward Euler solved tight (Newton to 1e-8,
  // CG to 1e-10): every step's Newton solve converges within a few
  // iterations, and its own end positions meet every contact (before the
  // projection a caller runs after it) to rounding. Checked against the
  // constraint itself, z <= the ceiling's height, not the solver's report.
  Material corotational = Stiff(2e3);
  corotational.Model = MaterialModel::Corotational;
  corotational.YoungsModulus = 5e3;
  for (const Material& m : { Stiff(2e3), corotational })
  {
    TetModel model = Block(m, Integrator::ImplicitEuler, 200);
    IntegratorSettings s = model.GetSettings();
    s.NewtonIterations = 20;
    s.NewtonTolerance = 1e-8;
    s.Tolerance = 1e-10;
    model.SetSettings(s);
    std::vector<Anchor> anchors;
    for (std::int64_t i = 0; i < model.GetNumberOfPoints(); ++i)
    {
      const glm::dvec3 x = model.RestPositions()[i];
      if (x.z > 0.025)
      {
        anchors.push_back(Ceiling(i, x));
      }
    }
    ASSERT_EQ(anchors.size(), 16u);
    int worst = 0;
    for (int step = 1; step <= 100; ++step)
    {
      const double ceiling = 0.03 - 2e-5 * step;
      for (Anchor& a : anchors)
      {
        a.Target.z = ceiling;
      }
      model.SetAnchors(anchors);
      model.Step(0.001);
      const SolveReport& rep = model.GetLastSolve();
      ASSERT_TRUE(rep.Converged) << static_cast<int>(m.Model) << " step " << step
                                 << ": Newton residual " << rep.Residual << " after "
                                 << rep.NewtonIterations;
      worst = std::max(worst, rep.NewtonIterations);
      for (const Anchor& a : anchors)
      {
        ASSERT_LE(model.Positions()[a.Vertex[0]].z, ceiling + 1e-12) << "step " << step;
      }
    }
    EXPECT_LE(worst, 6) << "Newton steps at most";
    // The ceiling holds the top: the contact forces push down.
    double down = 0;
    for (size_t a = 0; a < anchors.size(); ++a)
    {
      down += model.AnchorAppliedForce(a, 0.001).z;
    }
    EXPECT_LT(down, 0.0);
  }
}

TEST(TetModel, ForceEnergyOfAConvergedSolveIsThePotentialEnergy)
{
  // Pulled top layer at equilibrium, XPBD converged by sub-steps: the energy
  // of the forces its solve applied equals the elastic energy of the positions.
  TetModel model = Block(Stiff(2e3), Integrator::XPBD, 20, 10);
  EXPECT_LT(model.ForceEnergy(), 0.0) << "no solve yet: no force energy";
  std::vector<glm::dvec3> ext(model.GetNumberOfPoints(), glm::dvec3(0.0));
  for (size_t i = 0; i < ext.size(); ++i)
  {
    ext[i].z = model.RestPositions()[i].z > 0.025 ? 0.05 : 0.0;
  }
  for (int s = 0; s < 150; ++s)
  {
    model.Step(0.01, ext.data());
  }
  const double u = model.PotentialEnergy();
  ASSERT_GT(u, 1e-6);
  EXPECT_NEAR(model.ForceEnergy(), u, 0.01 * u);
  // One iteration, one sub-step, 1e7 Pa: far from converged, the force
  // energy stays below the nominal one.
  TetModel stiff = Block(Stiff(1e7), Integrator::XPBD, 1, 1);
  for (int s = 0; s < 20; ++s)
  {
    stiff.Step(0.033, ext.data());
  }
  EXPECT_GE(stiff.ForceEnergy(), 0.0);
  EXPECT_LT(stiff.ForceEnergy(), stiff.PotentialEnergy());
  model.ResetToRest();
  EXPECT_LT(model.ForceEnergy(), 0.0) << "multipliers of another state";
  TetModel implicit = Block(Stiff(2e3), Integrator::ImplicitEuler);
  implicit.Step(0.01, ext.data());
  EXPECT_LT(implicit.ForceEnergy(), 0.0) << "implicit Euler has no multipliers";
}

TEST(TetModel, VtkFilter)
{
  const auto mesh = hss::test::CubeOfTets(2, 0.01);
  vtkNew<vtkUnstructuredGrid> grid;
  vtkNew<vtkPoints> pts;
  vtkNew<vtkUnsignedCharArray> fixed;
  fixed->SetName("Fixed");
  vtkNew<vtkDoubleArray> ext;
  ext->SetName("ExternalForce");
  ext->SetNumberOfComponents(3);
  for (std::int64_t i = 0; i < mesh.NumberOfPoints(); ++i)
  {
    pts->InsertNextPoint(&mesh.Points[3 * i]);
    fixed->InsertNextValue(mesh.Points[3 * i + 2] == 0.0);
    ext->InsertNextTuple3(0, 0, mesh.Points[3 * i + 2] > 0.015 ? 0.01 : 0.0);
  }
  grid->SetPoints(pts);
  grid->GetPointData()->AddArray(fixed);
  grid->GetPointData()->AddArray(ext);
  for (std::int64_t t = 0; t < mesh.NumberOfTets(); ++t)
  {
    vtkIdType ids[4];
    for (int k = 0; k < 4; ++k)
    {
      ids[k] = mesh.Tets[4 * t + k];
    }
    grid->InsertNextCell(VTK_TETRA, 4, ids);
  }
  vtkNew<vtkHSSTissueModel> filter;
  filter->SetInputData(grid);
  filter->SetIntegrator("implicit");
  filter->SetTimeStep(0.01);
  filter->SetNumberOfSteps(50);
  filter->Update();
  vtkUnstructuredGrid* out = filter->GetOutput();
  ASSERT_EQ(out->GetNumberOfPoints(), grid->GetNumberOfPoints());
  vtkDataArray* disp = out->GetPointData()->GetArray("Displacement");
  ASSERT_NE(disp, nullptr);
  EXPECT_EQ(disp->GetComponent(0, 2), 0.0);                         // fixed
  EXPECT_GT(disp->GetComponent(mesh.NumberOfPoints() - 1, 2), 0.0); // pulled up
  EXPECT_GT(out->GetFieldData()->GetArray("PotentialEnergy")->GetComponent(0, 0), 0.0);
}

TEST(TetModel, VtkFilterNamesInvertedTetsAndReportsItsCost)
{
  // One tet given with negative volume: a warning with the count, the step's
  // cost in the field data next to the energies.
  vtkNew<vtkUnstructuredGrid> grid;
  vtkNew<vtkPoints> pts;
  pts->InsertNextPoint(0, 0, 0);
  pts->InsertNextPoint(0.01, 0, 0);
  pts->InsertNextPoint(0, 0.01, 0);
  pts->InsertNextPoint(0, 0, 0.01);
  grid->SetPoints(pts);
  const vtkIdType ids[4] = { 0, 2, 1, 3 };
  grid->InsertNextCell(VTK_TETRA, 4, ids);
  vtkNew<vtkHSSTissueModel> filter;
  vtkNew<vtkTest::ErrorObserver> obs;
  filter->AddObserver(vtkCommand::WarningEvent, obs);
  filter->AddObserver(vtkCommand::ErrorEvent, obs);
  filter->SetInputData(grid);
  filter->SetNumberOfSteps(3);
  filter->Update();
  EXPECT_FALSE(obs->GetError());
  ASSERT_TRUE(obs->GetWarning());
  EXPECT_NE(obs->GetWarningMessage().find("1 tetrahedra are inverted"), std::string::npos)
    << obs->GetWarningMessage();
  vtkDataArray* cost = filter->GetOutput()->GetFieldData()->GetArray("StepMs");
  ASSERT_NE(cost, nullptr);
  EXPECT_GE(cost->GetComponent(0, 0), 0.0);
  EXPECT_TRUE(std::isfinite(cost->GetComponent(0, 0)));
}

// The cut reserve (placeholder points a cut takes) changes nothing a step
// computes: two bodies of neo-Hookean and Teschner tissue, each followed by
// a reserve, step with the bits of the same bodies without one, and the
// reserve stays where it was put, at rest. The step's per-vertex loops skip
// the reserve (TetModel::LiveVertices): this checks they skip nothing else.
TEST(TetModel, CutReserveChangesNoStep)
{
  const auto a = hss::test::CubeOfTets(6, 0.005);
  const auto b = hss::test::CubeOfTets(4, 0.005, 0.04, 0.0, 0.0);
  Material neo = Stiff(3e3);
  neo.Model = MaterialModel::NeoHookean;
  neo.YoungsModulus = 13.9e3;
  neo.PoissonRatio = 0.45;
  const Material teschner = Stiff(3e3);
  auto make = [&](TetModel& m, std::int64_t reserve)
  {
    auto held = [](const hss::test::TetMesh& mesh)
    {
      std::vector<std::uint8_t> f(mesh.NumberOfPoints(), 0);
      for (std::int64_t i = 0; i < mesh.NumberOfPoints(); ++i)
        f[i] = mesh.Points[3 * i + 2] == 0.0;
      return f;
    };
    const auto fa = held(a), fb = held(b);
    m.AddBody(a.Points.data(), a.NumberOfPoints(), a.Tets.data(), a.NumberOfTets(), neo, fa.data());
    if (reserve)
      m.ReserveBodyPoints(0, reserve);
    m.AddBody(
      b.Points.data(), b.NumberOfPoints(), b.Tets.data(), b.NumberOfTets(), teschner, fb.data());
    if (reserve)
      m.ReserveBodyPoints(1, reserve / 2);
    std::string error;
    ASSERT_TRUE(m.Finalize(&error)) << error;
    IntegratorSettings s;
    s.Method = Integrator::XPBD;
    s.Iterations = 2;
    m.SetSettings(s);
  };
  TetModel plain, reserved;
  make(plain, 0);
  make(reserved, 300);
  ASSERT_EQ(reserved.GetNumberOfPoints(), plain.GetNumberOfPoints() + 450);
  const std::vector<glm::dvec3> reserveAt(
    reserved.Positions().begin() + a.NumberOfPoints(), reserved.Positions().end());
  // Push both blocks' tops sideways and down for 200 steps.
  std::vector<glm::dvec3> fp(plain.GetNumberOfPoints(), glm::dvec3(0.0));
  std::vector<glm::dvec3> fr(reserved.GetNumberOfPoints(), glm::dvec3(0.0));
  for (int body = 0; body < 2; ++body)
  {
    const auto& mesh = body ? b : a;
    for (std::int64_t i = 0; i < mesh.NumberOfPoints(); ++i)
      if (mesh.Points[3 * i + 2] > 0.019)
      {
        fp[plain.BodyOffset(body) + i] = glm::dvec3(0.02, 0.01, -0.03);
        fr[reserved.BodyOffset(body) + i] = glm::dvec3(0.02, 0.01, -0.03);
      }
  }
  for (int step = 0; step < 200; ++step)
  {
    plain.Step(1e-3, fp.data());
    reserved.Step(1e-3, fr.data());
  }
  double moved = 0;
  for (int body = 0; body < 2; ++body)
    for (std::int64_t i = 0; i < plain.BodyNumberOfPoints(body); ++i)
    {
      const glm::dvec3 p = plain.Positions()[plain.BodyOffset(body) + i];
      const glm::dvec3 r = reserved.Positions()[reserved.BodyOffset(body) + i];
      ASSERT_EQ(p, r) << "body " << body << " vertex " << i;
      ASSERT_EQ(plain.Velocities()[plain.BodyOffset(body) + i],
        reserved.Velocities()[reserved.BodyOffset(body) + i]);
      moved = std::max(moved, glm::length(p - plain.RestPositions()[plain.BodyOffset(body) + i]));
    }
  EXPECT_GT(moved, 1e-3);
  EXPECT_EQ(plain.KineticEnergy(), reserved.KineticEnergy());
  for (int body = 0; body < 2; ++body)
    for (std::int64_t k = 0; k < reserved.BodyReserve(body); ++k)
    {
      const std::int64_t v = reserved.BodyOffset(body) + reserved.BodyNumberOfPoints(body) + k;
      ASSERT_EQ(reserved.Positions()[v], reserveAt[v - a.NumberOfPoints()]);
      ASSERT_EQ(reserved.Velocities()[v], glm::dvec3(0.0));
    }
}
