// The batched FEM projection (hssXpbdFemBatch.h) against independent checks:
// the batching is a permutation whose batches share no vertex (brute
// force), and one sweep of the batched kernel gives what the scalar kernel
// gives applied one tet after the other in the batch order, with a hole and
// a corotational tet among the batches; and each instruction set's clone
// gives the scalar kernel's bits; the scalar kernel's trust region (cut-made
// tets). fem::Log, which both use, against std::log.
#include "hssTestMeshes.h"
#include "hssXpbdFemBatch.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <set>
#include <vector>

namespace
{
using hss::deform::MaterialModel;
namespace fem = hss::deform::fem;
namespace xpbd = hss::deform::xpbd;

struct Fixture
{
  std::vector<xpbd::FemTet> Tets;
  std::vector<std::int32_t> Ids;
  std::vector<glm::dvec3> X;
  std::vector<double> W;
};

/// A 6^3-cube block of neo-Hookean tets (E = 13.9 kPa, nu = 0.45), its
/// vertices moved by up to 15 % of a cell, inverse masses in [0, 2000) 1/kg with
/// some vertices fixed.
Fixture MakeFixture()
{
  const double h = 0.005;
  const auto mesh = hss::test::CubeOfTets(6, h);
  Fixture f;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.15 * h, 0.15 * h), mass(0.0, 2e3);
  for (std::int64_t i = 0; i < mesh.NumberOfPoints(); ++i)
  {
    const glm::dvec3 p(mesh.Points[3 * i], mesh.Points[3 * i + 1], mesh.Points[3 * i + 2]);
    f.X.push_back(p + glm::dvec3(jitter(rng), jitter(rng), jitter(rng)));
    f.W.push_back(i % 11 == 0 ? 0.0 : mass(rng));
  }
  for (std::int64_t t = 0; t < mesh.NumberOfTets(); ++t)
  {
    glm::dvec3 rest[4];
    xpbd::FemTet r{};
    for (int k = 0; k < 4; ++k)
    {
      const std::int64_t v = mesh.Tets[4 * t + k];
      rest[k] = glm::dvec3(mesh.Points[3 * v], mesh.Points[3 * v + 1], mesh.Points[3 * v + 2]);
      r.V[k] = static_cast<std::int32_t>(v);
      f.Ids.push_back(r.V[k]);
    }
    EXPECT_TRUE(fem::MakeElement(rest, r.E));
    EXPECT_TRUE(fem::SetMaterial(r.E, MaterialModel::NeoHookean, 13.9e3, 0.45));
    r.Alpha = 1 + 0.75 * r.E.Mu / r.E.Lambda;
    f.Tets.push_back(r);
  }
  return f;
}

/// The fixture's tets in the batch order of one group; `batched` of them in batches.
std::vector<xpbd::FemTet> InBatchOrder(const Fixture& f, std::size_t& batched)
{
  const std::size_t n = f.Tets.size();
  std::vector<std::int32_t> order(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    order[i] = static_cast<std::int32_t>(i);
  }
  batched = xpbd::BatchFemTets(f.Ids, order, 0, n);
  std::vector<xpbd::FemTet> tets(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    tets[i] = f.Tets[order[i]];
  }
  return tets;
}

/// Batches [0, batched) on every instruction set the machine has, then the
/// rest one by one: each must give positions xRef and multipliers lambdaRef
/// bit for bit (the scalar sweep's).
void ExpectEveryInstructionSetGives(const Fixture& f, const std::vector<xpbd::FemTet>& tets,
  std::size_t batched, double invH2, const std::vector<glm::dvec3>& xRef,
  const std::vector<double>& lambdaRef)
{
  const std::size_t n = tets.size();
  int ran = 0;
  for (auto isa :
    { xpbd::FemBatchIsa::Baseline, xpbd::FemBatchIsa::Avx2, xpbd::FemBatchIsa::Avx512 })
  {
    std::vector<double> lambda(n, 0.0);
    std::vector<glm::dvec3> x = f.X;
    if (!xpbd::ProjectFemBatchesWith(
          isa, tets.data(), invH2, lambda.data(), 0, batched, x.data(), f.W.data()))
    {
      continue; // not on this machine
    }
    ++ran;
    xpbd::ProjectFemTets(tets.data(), invH2, lambda.data(), batched, n, x.data(), f.W.data());
    EXPECT_EQ(0, std::memcmp(x.data(), xRef.data(), x.size() * sizeof(glm::dvec3)))
      << "positions, instruction set " << static_cast<int>(isa);
    EXPECT_EQ(0, std::memcmp(lambda.data(), lambdaRef.data(), n * sizeof(double)))
      << "multipliers, instruction set " << static_cast<int>(isa);
  }
  EXPECT_GE(ran, 1);
}

TEST(XpbdFemBatch, BatchesArePermutationsOfDisjointTets)
{
  const Fixture f = MakeFixture();
  const std::size_t n = f.Tets.size();
  // Two groups, as in a schedule: [0, 300) and [300, n).
  std::vector<std::int32_t> order(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    order[i] = static_cast<std::int32_t>(i);
  }
  const std::size_t split = 300;
  const std::size_t b0 = xpbd::BatchFemTets(f.Ids, order, 0, split);
  const std::size_t b1 = xpbd::BatchFemTets(f.Ids, order, split, n);
  EXPECT_EQ(b0 % xpbd::FemLanes, 0u);
  EXPECT_EQ(b1 % xpbd::FemLanes, 0u);
  // Almost everything is batched.
  EXPECT_GE(b0 + b1, 9 * n / 10) << b0 << " + " << b1 << " of " << n;
  // Each group holds the same constraints as before.
  std::vector<std::int32_t> g0(order.begin(), order.begin() + split);
  std::vector<std::int32_t> g1(order.begin() + split, order.end());
  std::sort(g0.begin(), g0.end());
  std::sort(g1.begin(), g1.end());
  for (std::size_t i = 0; i < n; ++i)
  {
    EXPECT_EQ(i < split ? g0[i] : g1[i - split], static_cast<std::int32_t>(i));
  }
  for (const auto& [start, count] : { std::pair{ std::size_t(0), b0 }, std::pair{ split, b1 } })
  {
    for (std::size_t b = start; b < start + count; b += xpbd::FemLanes)
    {
      std::set<std::int32_t> seen;
      for (std::size_t l = 0; l < xpbd::FemLanes; ++l)
      {
        for (int k = 0; k < 4; ++k)
        {
          EXPECT_TRUE(seen.insert(f.Ids[4 * order[b + l] + k]).second)
            << "batch at " << b << " shares vertex " << f.Ids[4 * order[b + l] + k];
        }
      }
    }
  }
}

TEST(XpbdFemBatch, OneSweepEqualsTheScalarKernelInBatchOrder)
{
  Fixture f = MakeFixture();
  const std::size_t n = f.Tets.size();
  std::size_t batched = 0;
  std::vector<xpbd::FemTet> tets = InBatchOrder(f, batched);
  ASSERT_GE(batched, 3 * xpbd::FemLanes);
  // A hole in the first batch, a corotational tet in the second.
  tets[3] = xpbd::FemTetHole();
  ASSERT_TRUE(
    fem::SetMaterial(tets[xpbd::FemLanes + 2].E, MaterialModel::Corotational, 13.9e3, 0.45));
  const double invH2 = 1e6; // 1 ms steps
  std::vector<double> lambdaA(n, 0.0), lambdaB(n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
  {
    lambdaA[i] = lambdaB[i] = -1e-9 * static_cast<double>(i % 5); // a warm start
  }
  std::vector<glm::dvec3> xA = f.X, xB = f.X;
  for (int sweep = 0; sweep < 2; ++sweep)
  {
    xpbd::ProjectFemBatches(tets.data(), invH2, lambdaA.data(), 0, batched, xA.data(), f.W.data());
    xpbd::ProjectFemTets(tets.data(), invH2, lambdaA.data(), batched, n, xA.data(), f.W.data());
    xpbd::ProjectFemTets(tets.data(), invH2, lambdaB.data(), 0, n, xB.data(), f.W.data());
  }
  double moved = 0, dx = 0, dl = 0, lmax = 0;
  for (std::size_t v = 0; v < f.X.size(); ++v)
  {
    moved = std::max(moved, glm::length(xB[v] - f.X[v]));
    dx = std::max(dx, glm::length(xA[v] - xB[v]));
  }
  for (std::size_t i = 0; i < n; ++i)
  {
    lmax = std::max(lmax, std::abs(lambdaB[i]));
    dl = std::max(dl, std::abs(lambdaA[i] - lambdaB[i]));
  }
  ASSERT_GT(moved, 1e-5); // the sweep does something
  EXPECT_LE(dx, 1e-14 * 0.03) << "largest position difference (m), block 3 cm";
  EXPECT_LE(dl, 1e-14 * lmax) << "largest multiplier difference";
  EXPECT_EQ(lambdaA[3], lambdaB[3]); // the hole kept its multiplier
}

TEST(XpbdFemBatch, EveryInstructionSetGivesTheScalarBits)
{
  Fixture f = MakeFixture();
  const std::size_t n = f.Tets.size();
  std::size_t batched = 0;
  const std::vector<xpbd::FemTet> tets = InBatchOrder(f, batched);
  const double invH2 = 1e6;
  std::vector<double> lambdaRef(n, 0.0);
  std::vector<glm::dvec3> xRef = f.X;
  xpbd::ProjectFemTets(tets.data(), invH2, lambdaRef.data(), 0, n, xRef.data(), f.W.data());
  ExpectEveryInstructionSetGives(f, tets, batched, invH2, xRef, lambdaRef);
}
/// Units in the last place between a and b (finite doubles of one sign).
double Ulps(double a, double b)
{
  const double u =
    std::nextafter(std::fabs(b), std::numeric_limits<double>::infinity()) - std::fabs(b);
  return std::fabs(a - b) / u;
}

// The batched kernel applies ProjectFemTet's two bounds (the trust region of
// cut-made tets, the stiff-volume bound of near-incompressible neo-Hookean
// tets) lane by lane with the scalar code's bits, so those tets are batched
// too. Half the tets get a trust region of a tenth of their smallest height
// and a third are at nu = 0.499, over a jittered block squeezed by 30 %: the
// bounds must bite (the unbounded sweep differs), and every instruction set
// must give the scalar sweep's positions and multipliers bit for bit.
TEST(XpbdFemBatch, BoundedTetsBatchWithTheScalarBits)
{
  Fixture f = MakeFixture();
  const std::size_t n = f.Tets.size();
  for (std::size_t i = 0; i < n; ++i)
  {
    xpbd::FemTet& t = f.Tets[i];
    if (i % 3 == 0)
    {
      ASSERT_TRUE(fem::SetMaterial(t.E, MaterialModel::NeoHookean, 13.9e3, 0.499));
      t.Alpha = 1 + 0.75 * t.E.Mu / t.E.Lambda;
      ASSERT_TRUE(xpbd::StiffVolume(t.E));
    }
    if (i % 2 == 0)
    {
      t.E.MaxStep = static_cast<float>(0.1 * fem::SmallestHeight(t.E));
    }
  }
  for (glm::dvec3& p : f.X)
  {
    p.z *= 0.7;
  }
  std::size_t batched = 0;
  const std::vector<xpbd::FemTet> tets = InBatchOrder(f, batched);
  ASSERT_GE(batched, 9 * n / 10);
  const double invH2 = 1e6;
  auto scalarSweep = [&](const std::vector<xpbd::FemTet>& ts, std::vector<glm::dvec3>& x,
                       std::vector<double>& lambda)
  {
    x = f.X;
    lambda.assign(n, 0.0);
    xpbd::ProjectFemTets(ts.data(), invH2, lambda.data(), 0, n, x.data(), f.W.data());
  };
  std::vector<glm::dvec3> xRef, xFree;
  std::vector<double> lambdaRef, lambdaFree;
  scalarSweep(tets, xRef, lambdaRef);
  std::vector<xpbd::FemTet> unbounded = tets;
  for (xpbd::FemTet& t : unbounded)
  {
    t.E.MaxStep = 0;
  }
  scalarSweep(unbounded, xFree, lambdaFree);
  double bite = 0;
  for (std::size_t v = 0; v < f.X.size(); ++v)
  {
    bite = std::max(bite, glm::length(xRef[v] - xFree[v]));
  }
  ASSERT_GT(bite, 1e-6) << "the trust region must change the sweep for the test to bite";
  ExpectEveryInstructionSetGives(f, tets, batched, invH2, xRef, lambdaRef);
}

// The trust region of a cut-made tet (fem::Element::MaxStep): one scalar
// projection of a sliver whose light vertex has been pushed through the
// opposite face moves no vertex further than MaxStep, and moves each vertex
// along the unbounded projection's direction, all shortened by one factor
// (the step's multiplier is scaled, not the moves clipped one by one).
TEST(XpbdFemBatch, TrustRegionBoundsTheScalarProjection)
{
  // A sliver: vertex 3 is 0.4 mm above the base triangle's plane (edges 5 mm).
  const glm::dvec3 rest[4] = { { 0, 0, 0 }, { 0.005, 0, 0 }, { 0.001, 0.005, 0 },
    { 0.002, 0.0015, 0.0004 } };
  xpbd::FemTet t{};
  for (int k = 0; k < 4; ++k)
    t.V[k] = k;
  ASSERT_TRUE(fem::MakeElement(rest, t.E));
  ASSERT_TRUE(fem::SetMaterial(t.E, MaterialModel::NeoHookean, 13.9e3, 0.45));
  t.Alpha = 1 + 0.75 * t.E.Mu / t.E.Lambda;
  const double height = fem::SmallestHeight(t.E);
  ASSERT_NEAR(height, 0.0004, 1e-12);       // vertex 3 above the base plane z = 0
  const double w[4] = { 20, 20, 20, 2000 }; // vertex 3 light
  std::vector<glm::dvec3> x0(rest, rest + 4);
  x0[3].z = -0.0006; // through the opposite face: inverted
  auto project = [&](float maxStep, double& lambda)
  {
    xpbd::FemTet u = t;
    u.E.MaxStep = maxStep;
    std::vector<glm::dvec3> x = x0;
    lambda = 0;
    xpbd::ProjectFemTet(u, 1e6, lambda, x.data(), w);
    for (int k = 0; k < 4; ++k)
      x[k] -= x0[k];
    return x;
  };
  double lFree = 0, lCap = 0;
  const auto free = project(0.0F, lFree);
  const float cap = static_cast<float>(0.25 * height);
  const auto capped = project(cap, lCap);
  double freeMax = 0, capMax = 0;
  for (int k = 0; k < 4; ++k)
  {
    freeMax = std::max(freeMax, glm::length(free[k]));
    capMax = std::max(capMax, glm::length(capped[k]));
  }
  ASSERT_GT(freeMax, 2.0 * cap) << "the unbounded step must exceed the region for the test to bite";
  EXPECT_NEAR(capMax, cap, 1e-6 * cap);
  const double ratio = cap / freeMax;
  for (int k = 0; k < 4; ++k)
  {
    EXPECT_NEAR(glm::length(capped[k] - ratio * free[k]), 0.0, 1e-9 * cap) << "vertex " << k;
  }
  EXPECT_NEAR(lCap, ratio * lFree, 1e-9 * std::fabs(lFree));
  // Inside the region nothing changes: the same projection, bit for bit.
  double lBig = 0;
  const auto big = project(static_cast<float>(10 * freeMax), lBig);
  for (int k = 0; k < 4; ++k)
  {
    EXPECT_EQ(big[k], free[k]) << "vertex " << k;
  }
  EXPECT_EQ(lBig, lFree);
}

TEST(FemLog, WithinOneUlpOfStdLogAndStdLogsValuesOutsideTheNormalRange)
{
  // Near 1 (the neo-Hookean argument (I_C + 1) / 4 at rest), over the
  // arguments the energy meets, across many binades, and at the split
  // point sqrt(2) and the binade ends.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> nearOne(-1e-3, 1e-3), wide(0.25, 64.0), expo(-1000, 1000);
  std::vector<double> xs = { 1.0, 2.0, 0.5, 0.25, 4.0, std::sqrt(2.0),
    std::nextafter(std::sqrt(2.0), 0.0), std::nextafter(std::sqrt(2.0), 2.0), std::sqrt(0.5),
    DBL_MIN, DBL_MAX, 1 + DBL_EPSILON, 1 - DBL_EPSILON / 2 };
  for (int i = 0; i < 200000; ++i)
  {
    xs.push_back(1 + nearOne(rng));
    xs.push_back(wide(rng));
    xs.push_back(std::exp2(expo(rng)));
  }
  double worst = 0, worstX = 0;
  for (double x : xs)
  {
    const double a = fem::Log(x), b = std::log(x);
    if (b == 0)
    {
      EXPECT_EQ(a, 0.0) << "log(1)";
      continue;
    }
    const double u = Ulps(a, b);
    if (u > worst)
    {
      worst = u;
      worstX = x;
    }
  }
  EXPECT_LE(worst, 1.0) << "at x = " << worstX;
  std::printf(
    "fem::Log: largest error %.2f ulp (x = %.17g) over %zu arguments\n", worst, worstX, xs.size());
  // Outside the normal range: std::log's values.
  for (double x : { 0.0, -0.0, -1.0, DBL_MIN / 4, DBL_TRUE_MIN,
         std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity() })
  {
    const double a = fem::Log(x), b = std::log(x);
    EXPECT_TRUE(a == b || (std::isnan(a) && std::isnan(b))) << x;
  }
  EXPECT_TRUE(std::isnan(fem::Log(std::numeric_limits<double>::quiet_NaN())));
}
} // namespace
