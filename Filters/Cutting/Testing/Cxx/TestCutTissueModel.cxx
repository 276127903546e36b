// A cut applied to the tissue model incrementally (TetModel::EditBody)
// against the same cut mesh built from scratch: masses, surface, energy and
// elastic forces must agree, for both material families; and the two sides
// of a through cut move apart; and slivers a partial cut leaves do not run away.
#include "hssCutTestMesh.h"
#include "hssTetCut.h"
#include "hssTetModel.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

namespace
{
using hss::cut::test::Block;
using hss::cut::test::Mesh;

// The cutter's step applied to body 0 of the model.
void Apply(
  hss::deform::TetModel& model, const hss::cut::TetCutter& c, const hss::cut::StepResult& r)
{
  hss::deform::TetModel::BodyEdit e;
  const auto off = model.BodyOffset(0);
  for (std::int64_t p = r.FirstNewPoint; p < c.GetNumberOfPoints(); ++p)
  {
    const auto& o = r.NewPoints[p - r.FirstNewPoint];
    e.NewRest.push_back(c.RestPositions()[p]);
    e.NewPosition.push_back(c.CurrentPositions()[p]);
    const glm::dvec3 vi = model.Velocities()[off + o.I];
    e.NewVelocity.push_back(o.T < 0 ? vi : vi + o.T * (model.Velocities()[off + o.J] - vi));
    e.NewFixed.push_back(0);
  }
  std::vector<std::int64_t> flat;
  for (const auto& t : c.Tets())
    flat.insert(flat.end(), t.begin(), t.end());
  e.Tets = flat.data();
  e.NumberOfTets = c.GetNumberOfTets();
  e.Changed = r.ChangedTets;
  std::string err;
  ASSERT_TRUE(model.EditBody(0, e, &err)) << err;
}

/// The block's points at x = 0, held.
std::vector<std::uint8_t> HeldAtXZero(const Mesh& m)
{
  std::vector<std::uint8_t> fixed(m.Points.size() / 3, 0);
  for (std::size_t i = 0; i < fixed.size(); ++i)
    fixed[i] = m.Points[3 * i] < 1e-12 ? 1 : 0;
  return fixed;
}

/// The cutter's mesh as a model built from scratch.
bool Rebuild(
  const hss::cut::TetCutter& c, const hss::deform::Material& mat, hss::deform::TetModel& ref)
{
  std::vector<double> rest;
  for (const auto& p : c.RestPositions())
    rest.insert(rest.end(), { p.x, p.y, p.z });
  std::vector<std::int64_t> flat;
  for (const auto& t : c.Tets())
    flat.insert(flat.end(), t.begin(), t.end());
  ref.AddBody(rest.data(), c.GetNumberOfPoints(), flat.data(), c.GetNumberOfTets(), mat);
  std::string err;
  EXPECT_TRUE(ref.Finalize(&err)) << err;
  return err.empty();
}

void CompareWithRebuild(
  hss::deform::TetModel& model, const hss::cut::TetCutter& c, const hss::deform::Material& mat)
{
  hss::deform::TetModel ref;
  ASSERT_TRUE(Rebuild(c, mat, ref));
  const std::int64_t n = c.GetNumberOfPoints();
  ASSERT_EQ(model.BodyNumberOfPoints(0), n);
  // Masses.
  double mm = 0, mr = 0;
  for (std::int64_t i = 0; i < n; ++i)
  {
    EXPECT_NEAR(model.Masses()[i], ref.Masses()[i], 1e-12 * (ref.Masses()[i] + 1e-30))
      << "vertex " << i;
    mm += model.Masses()[i];
    mr += ref.Masses()[i];
  }
  EXPECT_NEAR(mm, mr, 1e-12 * mr);
  // Surface: the same oriented triangles.
  auto canon = [](std::array<std::int64_t, 3> t)
  {
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
    return t;
  };
  std::set<std::array<std::int64_t, 3>> a, b;
  for (const auto& t : model.BodySurface(0))
    a.insert(canon(t));
  for (const auto& t : ref.BodySurface(0))
    b.insert(canon(t));
  EXPECT_EQ(a, b);
  // Deform both the same way: the same energy and elastic forces.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1e-3, 1e-3);
  for (std::int64_t i = 0; i < n; ++i)
  {
    const glm::dvec3 d(u(rng), u(rng), u(rng));
    model.Positions()[i] = c.RestPositions()[i] + d;
    ref.Positions()[i] = c.RestPositions()[i] + d;
  }
  EXPECT_NEAR(model.PotentialEnergy(), ref.PotentialEnergy(), 1e-9 * ref.PotentialEnergy());
  std::vector<glm::dvec3> fm, fr;
  model.ComputeElasticForces(fm);
  ref.ComputeElasticForces(fr);
  double scale = 0;
  for (std::int64_t i = 0; i < n; ++i)
    scale = std::max(scale, glm::length(fr[i]));
  for (std::int64_t i = 0; i < n; ++i)
    ASSERT_NEAR(glm::length(fm[i] - fr[i]), 0.0, 1e-9 * scale) << "vertex " << i;
  // The packed constraint arrays XPBD runs on: one tiny step from rest
  // speed moves each vertex by about h^2 f / m whatever the constraints'
  // order (which differs between the two models: two Gauss-Seidel orders
  // differ by a part in 1e6 at 1e-6 s, less as h^2), so both must move alike.
  hss::deform::IntegratorSettings it;
  it.Method = hss::deform::Integrator::XPBD;
  it.Iterations = 1;
  model.SetSettings(it);
  ref.SetSettings(it);
  std::vector<glm::dvec3> before(ref.Positions().begin(), ref.Positions().begin() + n);
  for (std::int64_t i = 0; i < n; ++i)
    model.Velocities()[i] = ref.Velocities()[i] = glm::dvec3(0.0);
  model.Step(1e-7);
  ref.Step(1e-7);
  double moved = 0, diff = 0;
  for (std::int64_t i = 0; i < n; ++i)
  {
    moved = std::max(moved, glm::length(ref.Positions()[i] - before[i]));
    diff = std::max(diff, glm::length(model.Positions()[i] - ref.Positions()[i]));
  }
  ASSERT_GT(moved, 0.0);
  EXPECT_LT(diff, 1e-6 * moved) << "XPBD on the edited model differs from the rebuilt one";
  std::string why;
  EXPECT_TRUE(model.CheckXpbdSchedule(&why)) << why;
  for (std::int64_t i = 0; i < n; ++i)
  {
    model.Positions()[i] = c.RestPositions()[i];
    model.Velocities()[i] = glm::dvec3(0.0);
  }
}
} // namespace

TEST(CutTissueModel, IncrementalEditEqualsRebuild)
{
  const Mesh m = Block(4, 0.04);
  for (auto law : { hss::deform::MaterialModel::Teschner, hss::deform::MaterialModel::Corotational,
         hss::deform::MaterialModel::NeoHookean })
  {
    for (auto mode : { hss::cut::Mode::Split, hss::cut::Mode::Remove })
    {
      hss::deform::Material mat;
      mat.Model = law;
      hss::deform::TetModel model;
      const auto np = static_cast<std::int64_t>(m.Points.size() / 3);
      const auto nt = static_cast<std::int64_t>(m.Tets.size() / 4);
      model.AddBody(m.Points.data(), np, m.Tets.data(), nt, mat);
      model.ReserveBodyPoints(0, 2000);
      std::string err;
      ASSERT_TRUE(model.Finalize(&err)) << err;
      hss::cut::TetCutter c;
      ASSERT_TRUE(c.SetMesh(m.Points.data(), nullptr, np, m.Tets.data(), nt, &err));
      hss::cut::Settings s;
      s.CutMode = mode;
      c.SetSettings(s);
      int dup = 0;
      // An oblique stroke through the top half, in 30 steps.
      for (int k = 0; k < 30; ++k)
      {
        const double z0 = 0.045 - 0.03 * k / 30, z1 = 0.045 - 0.03 * (k + 1) / 30;
        const hss::cut::Blade a{ { 0.013 + 0.1 * z0, -0.01, z0 }, { 0.017 + 0.1 * z0, 0.05, z0 } };
        const hss::cut::Blade b{ { 0.013 + 0.1 * z1, -0.01, z1 }, { 0.017 + 0.1 * z1, 0.05, z1 } };
        const auto r = c.Cut(a, b);
        ASSERT_TRUE(r.Ok) << r.Error;
        Apply(model, c, r);
        dup += r.NodesDuplicated;
        if (k % 10 == 9)
          CompareWithRebuild(model, c, mat);
      }
      EXPECT_GT(c.GetNumberOfTets(), mode == hss::cut::Mode::Split ? nt : 0);
      EXPECT_LT(c.GetNumberOfTets(), mode == hss::cut::Mode::Remove ? nt : 1 << 30);
      EXPECT_GT(dup + (mode == hss::cut::Mode::Remove ? 1 : 0), 0);
    }
  }
}

// Six through cuts, each 0.4 of a cell from the centre node, box it in:
// every edge at the centre is split (none snaps, and the centre is on no
// cut, so it is never duplicated), and the elements at it outgrow the room
// its index range had (a third more, plus 8), so the range moves; the
// edited model still equals the rebuilt one after every cut.
TEST(CutTissueModel, CutsAroundANodeOutgrowItsIndexRange)
{
  const Mesh m = Block(4, 0.04); // cells of 10 mm
  const auto np = static_cast<std::int64_t>(m.Points.size() / 3);
  const auto nt = static_cast<std::int64_t>(m.Tets.size() / 4);
  hss::deform::Material mat;
  hss::deform::TetModel model;
  model.AddBody(m.Points.data(), np, m.Tets.data(), nt, mat);
  model.ReserveBodyPoints(0, 4000);
  std::string err;
  ASSERT_TRUE(model.Finalize(&err)) << err;
  hss::cut::TetCutter c;
  ASSERT_TRUE(c.SetMesh(m.Points.data(), nullptr, np, m.Tets.data(), nt, &err));
  // The centre node (2, 2, 2) of the 5^3 grid, and the elements at it: its
  // edges and tets (it is inside: no surface triangle).
  const std::int64_t centre = (2 * 5 + 2) * 5 + 2;
  auto incidences = [&](std::int64_t v)
  {
    std::set<std::int64_t> nodes;
    std::int64_t tets = 0;
    for (const auto& t : c.Tets())
    {
      if (std::find(t.begin(), t.end(), v) != t.end())
      {
        ++tets;
        nodes.insert(t.begin(), t.end());
      }
    }
    return tets + static_cast<std::int64_t>(nodes.size()) - 1;
  };
  const std::int64_t before = incidences(centre);
  for (int axis = 0; axis < 3; ++axis)
  {
    for (double offset : { 0.004, -0.004 })
    {
      // The plane {x_axis = 0.02 + offset}: the blade spans the next axis,
      // and sweeps along the third, in 10 steps across the block.
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      auto blade = [&](double s)
      {
        glm::dvec3 a(0.0), b(0.0);
        a[axis] = b[axis] = 0.02 + offset;
        a[u] = -0.005;
        b[u] = 0.045;
        a[w] = b[w] = -0.005 + 0.05 * s;
        return hss::cut::Blade{ a, b };
      };
      for (int k = 0; k < 10; ++k)
      {
        const auto r = c.Cut(blade(k / 10.0), blade((k + 1) / 10.0));
        ASSERT_TRUE(r.Ok) << r.Error;
        Apply(model, c, r);
      }
      c.EndStroke();
      SCOPED_TRACE("after the cut at axis " + std::to_string(axis));
      std::string why;
      EXPECT_TRUE(model.CheckXpbdSchedule(&why)) << why;
      CompareWithRebuild(model, c, mat);
    }
  }
  const std::int64_t after = incidences(centre);
  EXPECT_GT(after, before + 8 + before / 3) << before << " -> " << after;
}

// The FEM entries a cut makes join the serial group unbatched; once they
// add up, TetModel batches them (BatchFemTail). Three through cuts of a
// neo-Hookean block of 10^3 cells: afterwards the edited model projects
// about as few of its tets one by one as the same mesh scheduled from
// scratch, although the cuts made far more entries than that, and its
// sweep still equals the rebuilt model's (CompareWithRebuild).
TEST(CutTissueModel, CutMadeFemTetsAreBatched)
{
  const Mesh m = Block(10, 0.05);
  const auto np = static_cast<std::int64_t>(m.Points.size() / 3);
  const auto nt = static_cast<std::int64_t>(m.Tets.size() / 4);
  hss::deform::Material mat;
  mat.Model = hss::deform::MaterialModel::NeoHookean;
  hss::deform::TetModel model;
  model.AddBody(m.Points.data(), np, m.Tets.data(), nt, mat);
  model.ReserveBodyPoints(0, 4000);
  std::string err;
  ASSERT_TRUE(model.Finalize(&err)) << err;
  std::size_t batched0 = 0, single0 = 0;
  model.GetXpbdFemBatching(batched0, single0);
  ASSERT_EQ(batched0 + single0, static_cast<std::size_t>(nt));
  hss::cut::TetCutter c;
  ASSERT_TRUE(c.SetMesh(m.Points.data(), nullptr, np, m.Tets.data(), nt, &err)) << err;
  for (double x : { 0.0122, 0.0253, 0.0371 })
  {
    for (int k = 0; k < 20; ++k)
    {
      const double z0 = 0.055 - 0.06 * k / 20, z1 = 0.055 - 0.06 * (k + 1) / 20;
      const auto r = c.Cut({ { x, -0.01, z0 }, { x + 0.003, 0.06, z0 } },
        { { x, -0.01, z1 }, { x + 0.003, 0.06, z1 } });
      ASSERT_TRUE(r.Ok) << r.Error;
      Apply(model, c, r);
    }
    c.EndStroke();
  }
  // The entries the cuts made or moved: more than the tail ever holds.
  const auto made = static_cast<std::size_t>(c.GetNumberOfTets() - nt);
  ASSERT_GT(made, std::size_t(600));
  std::size_t batched = 0, single = 0;
  model.GetXpbdFemBatching(batched, single);
  EXPECT_EQ(batched + single, static_cast<std::size_t>(c.GetNumberOfTets()));
  // The same cut mesh scheduled from scratch.
  hss::deform::TetModel ref;
  ASSERT_TRUE(Rebuild(c, mat, ref));
  std::size_t refBatched = 0, refSingle = 0;
  ref.GetXpbdFemBatching(refBatched, refSingle);
  EXPECT_LE(single, refSingle + 128)
    << "of " << batched + single << " entries, " << made << " made by the cuts";
  CompareWithRebuild(model, c, mat);
}

TEST(CutTissueModel, ThroughCutLetsTheSidesSeparate)
{
  const Mesh m = Block(4, 0.04);
  const auto np = static_cast<std::int64_t>(m.Points.size() / 3);
  const auto nt = static_cast<std::int64_t>(m.Tets.size() / 4);
  const std::vector<std::uint8_t> fixed = HeldAtXZero(m);
  hss::deform::TetModel model;
  model.AddBody(m.Points.data(), np, m.Tets.data(), nt, hss::deform::Material(), fixed.data());
  model.ReserveBodyPoints(0, 2000);
  std::string err;
  ASSERT_TRUE(model.Finalize(&err));
  hss::cut::TetCutter c;
  ASSERT_TRUE(c.SetMesh(m.Points.data(), nullptr, np, m.Tets.data(), nt, &err));
  c.SetFixed(fixed);
  for (int k = 0; k < 20; ++k)
  {
    const double z0 = 0.05 - 0.06 * k / 20, z1 = 0.05 - 0.06 * (k + 1) / 20;
    const auto r = c.Cut(
      { { 0.021, -0.01, z0 }, { 0.021, 0.05, z0 } }, { { 0.021, -0.01, z1 }, { 0.021, 0.05, z1 } });
    ASSERT_TRUE(r.Ok);
    Apply(model, c, r);
  }
  ASSERT_EQ(c.Pieces(nullptr), 2);
  // Pull the free side (x > 0.021) along +x for 0.2 s: it moves away, the
  // held side stays where it was (no element joins them).
  std::vector<glm::dvec3> f(model.GetNumberOfPoints(), glm::dvec3(0.0));
  const auto& x0 = c.RestPositions();
  for (std::int64_t i = 0; i < c.GetNumberOfPoints(); ++i)
    if (x0[i].x > 0.03)
      f[i] = glm::dvec3(1e-3, 0, 0);
  for (int s = 0; s < 200; ++s)
    model.Step(1e-3, f.data());
  ASSERT_TRUE(model.IsFinite());
  double held = 0, freeMin = 1e9;
  for (std::int64_t i = 0; i < c.GetNumberOfPoints(); ++i)
  {
    const double dx = model.Positions()[i].x - x0[i].x;
    if (x0[i].x < 0.015)
      held = std::max(held, std::abs(dx));
    if (x0[i].x > 0.03)
      freeMin = std::min(freeMin, dx);
  }
  EXPECT_LT(held, 1e-6);
  EXPECT_GT(freeMin, 1e-3);
}

namespace
{
// Cut tets can be slivers with light vertices. A block of the scenes'
// kidney law (neo-Hookean, E = 13.9 kPa, nu = 0.45; one XPBD iteration, as
// in the scenes) held at x = 0, cut part way by an oblique stroke, then its
// free top corner pulled hard (8 N, the grasper's limit) for 1 s. The
// fastest vertex must stay as fast as in the same pull on the uncut block.
// Without the trust region on cut-made tets (TetModel::EditBody) a light
// vertex of a sliver flips through the opposite face and back, step after
// step: 7-13 m/s here against 4.5 m/s uncut (and 1000 m/s on a cut kidney).
double FastestVertexUnderAPull(const Mesh& m, bool cut, double offset)
{
  const auto np = static_cast<std::int64_t>(m.Points.size() / 3);
  const auto nt = static_cast<std::int64_t>(m.Tets.size() / 4);
  const std::vector<std::uint8_t> fixed = HeldAtXZero(m);
  hss::deform::Material mat;
  mat.Model = hss::deform::MaterialModel::NeoHookean;
  mat.YoungsModulus = 13.9e3;
  mat.PoissonRatio = 0.45;
  hss::deform::TetModel model;
  model.AddBody(m.Points.data(), np, m.Tets.data(), nt, mat, fixed.data());
  model.ReserveBodyPoints(0, 4000);
  std::string err;
  EXPECT_TRUE(model.Finalize(&err)) << err;
  hss::deform::IntegratorSettings it;
  it.Method = hss::deform::Integrator::XPBD;
  it.Iterations = 1;
  model.SetSettings(it);
  hss::cut::TetCutter c;
  EXPECT_TRUE(c.SetMesh(m.Points.data(), nullptr, np, m.Tets.data(), nt, &err)) << err;
  c.SetFixed(fixed);
  // The stroke: a plane tilted in x against z and y, from above the block
  // down to 25 mm below its top (40 % of its height).
  auto bx = [&](double z, double y) { return 0.0305 + offset + 0.13 * (0.065 - z) + 0.037 * y; };
  for (int k = 0; cut && k < 24; ++k)
  {
    const double z0 = 0.065 - 0.04 * k / 24, z1 = 0.065 - 0.04 * (k + 1) / 24;
    const hss::cut::Blade a{ { bx(z0, -0.01), -0.01, z0 }, { bx(z0, 0.07), 0.07, z0 } };
    const hss::cut::Blade b{ { bx(z1, -0.01), -0.01, z1 }, { bx(z1, 0.07), 0.07, z1 } };
    const auto r = c.Cut(a, b);
    EXPECT_TRUE(r.Ok) << r.Error;
    Apply(model, c, r);
  }
  if (cut)
  {
    EXPECT_GT(c.GetNumberOfTets(), nt);
    EXPECT_EQ(c.Pieces(nullptr), 1);
    EXPECT_TRUE(model.CheckXpbdSchedule(&err)) << err;
  }
  const auto& x0 = c.RestPositions();
  auto pulled = [&](std::int64_t i) { return x0[i].x > 0.045 && x0[i].z > 0.045; };
  int n = 0;
  for (std::int64_t i = 0; i < c.GetNumberOfPoints(); ++i)
    n += pulled(i) ? 1 : 0;
  std::vector<glm::dvec3> f(model.GetNumberOfPoints(), glm::dvec3(0.0));
  for (std::int64_t i = 0; i < c.GetNumberOfPoints(); ++i)
    if (pulled(i))
      f[i] = glm::dvec3(4.0, 0, 7.0) / static_cast<double>(n); // 8.06 N in all
  double vmax = 0;
  for (int s = 0; s < 1000; ++s)
  {
    model.Step(1e-3, f.data());
    for (std::int64_t i = 0; i < c.GetNumberOfPoints(); ++i)
      vmax = std::max(vmax, glm::length(model.Velocities()[i]));
  }
  EXPECT_TRUE(model.IsFinite());
  return vmax;
}
} // namespace

TEST(CutTissueModel, SliversOfAPartialCutStayAsFastAsTheUncutBlock)
{
  const Mesh m = Block(6, 0.06); // cells of 10 mm
  const double uncut = FastestVertexUnderAPull(m, false, 0.0);
  ASSERT_GT(uncut, 1.0);
  for (double offset : { 0.0, 0.0004, 0.0011, -0.0007, 0.0023 })
  {
    SCOPED_TRACE("blade offset " + std::to_string(offset) + " m");
    EXPECT_LT(FastestVertexUnderAPull(m, true, offset), 1.1 * uncut);
  }
}
