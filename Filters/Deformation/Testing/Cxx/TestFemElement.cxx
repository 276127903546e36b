// The FEM element kernel and the FEM bodies of TetModel: forces as the
// energy's gradient and stiffness as the forces' derivative (central finite
// differences), the rotation of F, rest and rotation invariance, the small-
// strain limit against Hooke's energy, bad (E, nu) named, and the solvers:
// backward Euler's Newton steps against the discrete equation they solve,
// XPBD and backward Euler settling at the static solve's equilibrium.
#include "hssFemElement.h"
#include "hssFemValidation.h"
#include "hssTetModel.h"

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/matrix.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace hss::deform;
using glm::dmat3;
using glm::dvec3;

namespace
{
const dvec3 kRest[4] = { dvec3(0, 0, 0), dvec3(0.01, 0, 0), dvec3(0.002, 0.012, 0),
  dvec3(0.003, 0.004, 0.011) };

fem::Element MakeTet(MaterialModel model, double E = 1e4, double nu = 0.4)
{
  fem::Element e;
  EXPECT_TRUE(fem::MakeElement(kRest, e));
  EXPECT_TRUE(fem::SetMaterial(e, model, E, nu));
  return e;
}

/// The rest tet under a random deformation gradient near identity (scale s).
void Deformed(std::mt19937& rng, double s, dvec3 x[4])
{
  std::uniform_real_distribution<double> u(-s, s);
  dmat3 F(1.0);
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r)
      F[c][r] += u(rng);
  for (int k = 0; k < 4; ++k)
  {
    x[k] = F * kRest[k] + dvec3(0.001, -0.002, 0.003);
  }
}

dmat3 RotationAbout(double angle, dvec3 axis)
{
  return dmat3(glm::rotate(glm::dmat4(1.0), angle, glm::normalize(axis)));
}

double Frob(const dmat3& a)
{
  return std::sqrt(glm::dot(a[0], a[0]) + glm::dot(a[1], a[1]) + glm::dot(a[2], a[2]));
}

const MaterialModel kLaws[2] = { MaterialModel::Corotational, MaterialModel::NeoHookean };
} // namespace

TEST(FemElement, LameParametersAndNames)
{
  double mu, lambda;
  ASSERT_TRUE(fem::LameParameters(3000, 0.45, mu, lambda));
  EXPECT_NEAR(mu, 3000 / 2.9, 1e-9);
  EXPECT_NEAR(lambda, 3000 * 0.45 / (1.45 * 0.1), 1e-7);
  EXPECT_FALSE(fem::LameParameters(3000, 0.5, mu, lambda));
  EXPECT_FALSE(fem::LameParameters(-1, 0.3, mu, lambda));
  EXPECT_FALSE(fem::LameParameters(3000, -1.0, mu, lambda));
  MaterialModel m;
  ASSERT_TRUE(ParseMaterialModel("Neo-Hookean", m));
  EXPECT_EQ(m, MaterialModel::NeoHookean);
  ASSERT_TRUE(ParseMaterialModel("corotational", m));
  EXPECT_STREQ(MaterialModelName(m), "corotational");
  EXPECT_FALSE(ParseMaterialModel("hooke", m));
  fem::Element e;
  EXPECT_FALSE(fem::SetMaterial(e, MaterialModel::Teschner, 1e3, 0.3));
}

// fem::SmallestHeight against the heights from volume and face areas
// (h_i = 3 V / A_i) on random tets, slivers among them.
TEST(FemElement, SmallestHeightIsTheShortestVertexToFaceDistance)
{
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.01, 0.01);
  for (int n = 0; n < 200; ++n)
  {
    dvec3 x[4];
    for (auto& p : x)
      p = dvec3(u(rng), u(rng), u(rng));
    if (n % 4 == 0)
      x[3] =
        (x[0] + x[1] + x[2]) / 3.0 + 1e-5 * glm::normalize(glm::cross(x[1] - x[0], x[2] - x[0]));
    const double v6 = glm::dot(glm::cross(x[1] - x[0], x[2] - x[0]), x[3] - x[0]);
    if (v6 < 0)
      std::swap(x[1], x[2]);
    fem::Element e;
    if (!fem::MakeElement(x, e))
      continue;
    const double vol = std::fabs(v6) / 6;
    double h = 1e300;
    for (int i = 0; i < 4; ++i)
    {
      const dvec3& a = x[(i + 1) % 4];
      const dvec3& b = x[(i + 2) % 4];
      const dvec3& c = x[(i + 3) % 4];
      h = std::min(h, 3 * vol / (0.5 * glm::length(glm::cross(b - a, c - a))));
    }
    EXPECT_NEAR(fem::SmallestHeight(e), h, 1e-9 * h) << "tet " << n;
  }
}

TEST(FemElement, RotationIsThePolarFactor)
{
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 50; ++i)
  {
    const dmat3 Q = RotationAbout(3 * u(rng), dvec3(u(rng), u(rng), u(rng)) + dvec3(0, 0, 1e-3));
    // S symmetric positive definite
    dmat3 A;
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r)
        A[c][r] = 0.4 * u(rng);
    const dmat3 S = glm::transpose(A) * A + dmat3(0.2);
    const dmat3 R = fem::Rotation(Q * S);
    EXPECT_LT(Frob(R - Q), 1e-9) << i;
    EXPECT_NEAR(glm::determinant(R), 1.0, 1e-12);
  }
  // Nearly flat and strongly stretched (stretches 1e-4 to 30 along a turned
  // frame): the polar iteration still recovers Q.
  const dmat3 P = RotationAbout(0.7, dvec3(1, -2, 0.5));
  const dmat3 Sd =
    P * dmat3(dvec3(1e-4, 0, 0), dvec3(0, 1, 0), dvec3(0, 0, 30)) * glm::transpose(P);
  const dmat3 Q2 = RotationAbout(2.5, dvec3(0.3, 1, -1));
  EXPECT_LT(Frob(fem::Rotation(Q2 * Sd) - Q2), 1e-9);
  // Inverted: still a rotation, the one of the flipped SVD (F = diag(1, 1, -0.5) -> I).
  const dmat3 R = fem::Rotation(dmat3(dvec3(1, 0, 0), dvec3(0, 1, 0), dvec3(0, 0, -0.5)));
  EXPECT_LT(Frob(R - dmat3(1.0)), 1e-12);
}

TEST(FemElement, ForcesAreMinusTheEnergyGradient)
{
  std::mt19937 rng(5);
  for (MaterialModel law : kLaws)
  {
    const fem::Element e = MakeTet(law);
    for (int trial = 0; trial < 10; ++trial)
    {
      dvec3 x[4];
      Deformed(rng, 0.3, x);
      dvec3 f[4];
      const double energy = fem::Forces(e, x, f);
      EXPECT_NEAR(energy, fem::Energy(e, x), 1e-12 * std::fabs(energy) + 1e-18);
      const double eps = 1e-8;
      double scale = 0;
      for (int k = 0; k < 4; ++k)
        scale = std::max(scale, glm::length(f[k]));
      for (int k = 0; k < 4; ++k)
      {
        for (int d = 0; d < 3; ++d)
        {
          dvec3 xp[4], xm[4];
          std::copy(x, x + 4, xp);
          std::copy(x, x + 4, xm);
          xp[k][d] += eps;
          xm[k][d] -= eps;
          const double g = (fem::Energy(e, xp) - fem::Energy(e, xm)) / (2 * eps);
          EXPECT_NEAR(f[k][d], -g, 1e-5 * scale) << MaterialModelName(law) << " " << k << d;
        }
      }
    }
  }
}

TEST(FemElement, StiffnessIsTheForceDerivative)
{
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  // Neo-Hookean: the exact Hessian where not filtered; corotational: exact at rest
  // (the warped stiffness is exact there) and positive semi-definite everywhere.
  int exact = 0, filtered = 0;
  for (MaterialModel law : kLaws)
  {
    const fem::Element e = MakeTet(law);
    for (int trial = 0; trial < 40; ++trial)
    {
      dvec3 x[4];
      if (law == MaterialModel::NeoHookean)
        Deformed(rng, 0.3, x);
      else
        std::copy(kRest, kRest + 4, x);
      dvec3 p[4];
      for (auto& v : p)
        v = dvec3(u(rng), u(rng), u(rng));
      const fem::Linearization l = fem::Linearize(e, x);
      dvec3 kp[4] = { dvec3(0.0), dvec3(0.0), dvec3(0.0), dvec3(0.0) };
      fem::AddStiffnessProduct(e, l, p, kp);
      const double eps = 1e-7;
      dvec3 xp[4], xm[4], fp[4], fm[4];
      for (int k = 0; k < 4; ++k)
      {
        xp[k] = x[k] + eps * p[k];
        xm[k] = x[k] - eps * p[k];
      }
      fem::Forces(e, xp, fp);
      fem::Forces(e, xm, fm);
      double scale = 0;
      for (int k = 0; k < 4; ++k)
        scale = std::max(scale, glm::length(kp[k]));
      if (l.Filtered) // positive semi-definite instead of exact
      {
        double pkp = 0;
        for (int k = 0; k < 4; ++k)
          pkp += glm::dot(p[k], kp[k]);
        EXPECT_GE(pkp, 0.0);
        ++filtered;
        continue;
      }
      ++exact;
      for (int k = 0; k < 4; ++k)
      {
        const dvec3 fd = -(fp[k] - fm[k]) / (2 * eps);
        EXPECT_LT(glm::length(kp[k] - fd), 1e-5 * scale) << MaterialModelName(law) << " " << k;
      }
    }
  }
  EXPECT_GT(exact, 45); // the rest-state corotational ones and most neo-Hookean ones
  EXPECT_GT(filtered, 0);
  const fem::Element co = MakeTet(MaterialModel::Corotational);
  for (int trial = 0; trial < 20; ++trial)
  {
    dvec3 x[4], p[4];
    Deformed(rng, 0.6, x);
    for (auto& v : p)
      v = dvec3(u(rng), u(rng), u(rng));
    dvec3 kp[4] = { dvec3(0.0), dvec3(0.0), dvec3(0.0), dvec3(0.0) };
    fem::AddStiffnessProduct(co, fem::Linearize(co, x), p, kp);
    double pkp = 0;
    for (int k = 0; k < 4; ++k)
      pkp += glm::dot(p[k], kp[k]);
    EXPECT_GE(pkp, 0.0);
  }
}

TEST(FemElement, RestAndRotationsCarryNoStress)
{
  for (MaterialModel law : kLaws)
  {
    const fem::Element e = MakeTet(law);
    for (double angle : { 0.0, 0.7, 2.5 })
    {
      const dmat3 Q = RotationAbout(angle, dvec3(1, 2, 3));
      dvec3 x[4], f[4];
      for (int k = 0; k < 4; ++k)
        x[k] = Q * kRest[k] + dvec3(1, 2, 3);
      EXPECT_NEAR(fem::Forces(e, x, f), 0.0, 1e-15) << MaterialModelName(law);
      for (const dvec3& v : f)
        EXPECT_LT(glm::length(v), 1e-12);
    }
  }
}

TEST(FemElement, SmallStrainEnergyIsHookes)
{
  // Psi(I + H) = mu |sym H|^2 + lambda / 2 (tr H)^2 + O(|H|^3) with the Lame
  // parameters of (E, nu), for both laws.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  const double E = 5e4, nu = 0.3;
  double mu, lambda;
  ASSERT_TRUE(fem::LameParameters(E, nu, mu, lambda));
  for (MaterialModel law : kLaws)
  {
    const fem::Element e = MakeTet(law, E, nu);
    for (int trial = 0; trial < 10; ++trial)
    {
      dmat3 H;
      for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r)
          H[c][r] = 1e-4 * u(rng);
      const dmat3 sym = 0.5 * (H + glm::transpose(H));
      const double tr = H[0][0] + H[1][1] + H[2][2];
      const double hooke = mu * Frob(sym) * Frob(sym) + 0.5 * lambda * tr * tr;
      EXPECT_NEAR(fem::EnergyDensity(e, dmat3(1.0) + H), hooke, 1e-3 * hooke)
        << MaterialModelName(law);
    }
  }
}

namespace
{
/// A 2 x 2 x 2 block of 5 mm cubes, its base fixed.
TetModel FemBlock(MaterialModel law, double E, double nu, double damping)
{
  std::vector<double> pts;
  std::vector<std::int64_t> tets;
  validation::Box(2, 2, 2, 0.005, pts, tets);
  std::vector<std::uint8_t> fixed(pts.size() / 3);
  for (size_t i = 0; i < fixed.size(); ++i)
    fixed[i] = pts[3 * i + 2] == 0.0;
  Material m;
  m.Model = law;
  m.YoungsModulus = E;
  m.PoissonRatio = nu;
  m.Density = 1000;
  m.Damping = damping;
  TetModel model;
  model.AddBody(pts.data(), static_cast<std::int64_t>(fixed.size()), tets.data(),
    static_cast<std::int64_t>(tets.size() / 4), m, fixed.data());
  std::string error;
  EXPECT_TRUE(model.Finalize(&error)) << error;
  return model;
}

std::vector<dvec3> Gravity(const TetModel& m, double g = 9.81)
{
  std::vector<dvec3> f(m.GetNumberOfPoints());
  for (size_t i = 0; i < f.size(); ++i)
    f[i] = dvec3(0, 0, -g * m.Masses()[i]);
  return f;
}

double MaxDistance(const std::vector<dvec3>& a, const std::vector<dvec3>& b)
{
  double d = 0;
  for (size_t i = 0; i < a.size(); ++i)
    d = std::max(d, glm::length(a[i] - b[i]));
  return d;
}
} // namespace

TEST(FemModel, BadMaterialIsNamed)
{
  std::vector<double> pts;
  std::vector<std::int64_t> tets;
  validation::Box(1, 1, 1, 0.01, pts, tets);
  Material m;
  m.Model = MaterialModel::NeoHookean;
  m.PoissonRatio = 0.5;
  TetModel model;
  model.AddBody(pts.data(), 8, tets.data(), 6, m);
  std::string error;
  EXPECT_FALSE(model.Finalize(&error));
  EXPECT_NE(error.find("Poisson"), std::string::npos) << error;
  EXPECT_NE(error.find("neohookean"), std::string::npos) << error;
}

TEST(FemModel, ModelForcesAndEnergyMatchTheElements)
{
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1e-3, 1e-3);
  for (MaterialModel law : kLaws)
  {
    TetModel m = FemBlock(law, 2e4, 0.45, 0);
    for (size_t i = 0; i < m.Positions().size(); ++i)
      if (m.InverseMasses()[i] > 0)
        m.Positions()[i] += dvec3(u(rng), u(rng), u(rng));
    std::vector<dvec3> f, fa;
    m.ComputeElasticForces(f);
    std::vector<std::int64_t> ids = { 3, 13, 26 };
    m.ComputeElasticForcesAt(ids.data(), ids.size(), fa);
    for (size_t k = 0; k < ids.size(); ++k)
      EXPECT_LT(glm::length(fa[k] - f[ids[k]]), 1e-12 * glm::length(f[ids[k]]) + 1e-15);
    // -dE/dx of the total energy by central differences at vertex 13 (free, interior top).
    const double eps = 1e-9;
    for (int d = 0; d < 3; ++d)
    {
      const dvec3 keep = m.Positions()[13];
      m.Positions()[13][d] = keep[d] + eps;
      const double ep = m.PotentialEnergy();
      m.Positions()[13][d] = keep[d] - eps;
      const double em = m.PotentialEnergy();
      m.Positions()[13] = keep;
      EXPECT_NEAR(f[13][d], -(ep - em) / (2 * eps), 1e-5 * glm::length(f[13]));
    }
  }
}

TEST(FemModel, BackwardEulerNewtonSolvesTheStepEquation)
{
  // One step of 10 ms from a pulled state: the Newton residual falls with its
  // iterations, and the converged step satisfies M (v+ - v) = h (f(x+) - c M v+ + g)
  // checked with the model's forces at the result.
  const double h = 0.01, c = 3.0;
  TetModel m = FemBlock(MaterialModel::NeoHookean, 3e3, 0.45, c);
  const std::vector<dvec3> g = Gravity(m, 200.0);
  for (size_t i = 0; i < m.Positions().size(); ++i)
    if (m.InverseMasses()[i] > 0)
      m.Positions()[i].x += 0.002 * m.Positions()[i].z / 0.01;
  const std::vector<dvec3> x0 = m.Positions(), v0 = m.Velocities();
  double last = 1e300;
  for (int newton : { 2, 4, 8, 40 })
  {
    m.Positions() = x0;
    m.Velocities() = v0;
    IntegratorSettings s;
    s.Method = Integrator::ImplicitEuler;
    s.Iterations = 200; // CG limit 1000
    s.Tolerance = 1e-10;
    s.NewtonIterations = newton;
    s.NewtonTolerance = 1e-12;
    m.SetSettings(s);
    m.Step(h, g.data());
    const SolveReport& r = m.GetLastSolve();
    EXPECT_GT(r.InitialResidual, 0);
    EXPECT_GE(r.Residual, 0);
    EXPECT_LE(r.Residual, last * 1.0001) << newton;
    last = r.Residual;
  }
  EXPECT_LT(last, 1e-6 * m.GetLastSolve().InitialResidual);
  std::vector<dvec3> f;
  m.ComputeElasticForces(f);
  double worst = 0, scale = 0;
  for (size_t i = 0; i < f.size(); ++i)
  {
    if (m.InverseMasses()[i] == 0)
      continue;
    const dvec3 v = m.Velocities()[i];
    EXPECT_LT(glm::length(m.Positions()[i] - x0[i] - h * v), 1e-15);
    const dvec3 lhs = m.Masses()[i] * (v - v0[i]);
    const dvec3 rhs = h * (f[i] - c * m.Masses()[i] * v + g[i]);
    worst = std::max(worst, glm::length(lhs - rhs));
    scale = std::max(scale, glm::length(lhs));
  }
  EXPECT_LT(worst, 1e-6 * scale);
}

TEST(FemModel, BackwardEulerAtRestConvergesAtOnce)
{
  // A body at rest with no load: its residual is rounding only (no motion
  // to measure it against), so a tight Newton tolerance is met by the first
  // step instead of spending every Newton step on noise; the body stays put.
  for (MaterialModel law : kLaws)
  {
    TetModel m = FemBlock(law, 3e3, 0.45, 5.0);
    IntegratorSettings s;
    s.Method = Integrator::ImplicitEuler;
    s.Iterations = 200;
    s.Tolerance = 1e-8;
    s.NewtonIterations = 20;
    s.NewtonTolerance = 1e-8;
    m.SetSettings(s);
    for (int i = 0; i < 3; ++i)
    {
      m.Step(0.001);
      const SolveReport& r = m.GetLastSolve();
      EXPECT_TRUE(r.Converged) << MaterialModelName(law) << " residual " << r.Residual;
      EXPECT_EQ(r.NewtonIterations, 1) << MaterialModelName(law);
    }
    EXPECT_LT(MaxDistance(m.Positions(), m.RestPositions()), 1e-15);
  }
}

TEST(FemModel, IntegratorsSettleAtTheStaticEquilibrium)
{
  for (MaterialModel law : kLaws)
  {
    TetModel st = FemBlock(law, 3e3, 0.3, 0);
    const std::vector<dvec3> g = Gravity(st);
    SolveReport rep;
    ASSERT_TRUE(st.SolveStatic(g.data(), 30, 1e-10, 10000, &rep)) << rep.Residual;
    EXPECT_LE(rep.NewtonIterations, 8);
    const double sag = MaxDistance(st.Positions(), st.RestPositions());
    EXPECT_GT(sag, 1e-5);
    // Backward Euler converges to it; XPBD's steady state approaches it as
    // its sub-steps shrink.
    double last = 1e300;
    for (int xpbdSubsteps : { 0, 1, 4 })
    {
      const Integrator method = xpbdSubsteps ? Integrator::XPBD : Integrator::ImplicitEuler;
      TetModel dyn = FemBlock(law, 3e3, 0.3, 30.0);
      IntegratorSettings s;
      s.Method = method;
      s.Iterations = xpbdSubsteps ? 10 : 50;
      s.Substeps = std::max(1, xpbdSubsteps);
      s.NewtonIterations = 3;
      dyn.SetSettings(s);
      for (int i = 0; i < 500; ++i)
        dyn.Step(0.004, g.data());
      const double d = MaxDistance(dyn.Positions(), st.Positions());
      std::printf("%s %s %d sub-steps: %.3g of the sag\n", MaterialModelName(law),
        IntegratorName(method), s.Substeps, d / sag);
      if (xpbdSubsteps == 0)
        EXPECT_LT(d, 1e-6 * sag) << MaterialModelName(law);
      else if (xpbdSubsteps > 1)
        EXPECT_LT(d, last) << MaterialModelName(law) << " " << xpbdSubsteps;
      if (xpbdSubsteps == 4)
        EXPECT_LT(d, 0.05 * sag) << MaterialModelName(law);
      if (xpbdSubsteps)
        last = d;
    }
  }
}
