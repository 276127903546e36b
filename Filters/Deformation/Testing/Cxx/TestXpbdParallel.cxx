// XPBD's two-part sweep (hssXpbdKernels.h): two threads give the same
// result as one, bit for bit, before and after topology edits; the parts
// hold most of the constraints and share no vertex (CheckXpbdSchedule: why
// the two threads cannot race). The second thread (SweepPartner) hands
// every part over exactly once. Label threads: the TSan pass runs it.
#include "hssTestMeshes.h"
#include "hssTetModel.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace
{
using hss::deform::Anchor;
using hss::deform::Integrator;
using hss::deform::IntegratorSettings;
using hss::deform::Material;
using hss::deform::MaterialModel;
using hss::deform::TetModel;

/// A 12^3-cube block (2197 points, 10368 tets) of 5 mm cubes with its bottom
/// fixed, and a second body (a 2^3 block) on top of it tied by attachments.
/// `reserve` points of room for edits on body 0. `law`: the Teschner
/// energies, or an FEM law (the scenes' kidney: E = 13.9 kPa, nu = 0.45).
void MakeScene(
  TetModel& model, int threads, std::int64_t reserve, MaterialModel law = MaterialModel::Teschner)
{
  const auto block = hss::test::CubeOfTets(12, 0.005);
  std::vector<std::uint8_t> fixed(block.NumberOfPoints(), 0);
  for (std::int64_t i = 0; i < block.NumberOfPoints(); ++i)
  {
    fixed[i] = block.Points[3 * i + 2] == 0.0;
  }
  Material m;
  m.DistanceStiffness = 3e3;
  m.VolumeStiffness = 3e4;
  m.AreaStiffness = 1e3;
  m.Model = law;
  m.YoungsModulus = 13.9e3;
  m.PoissonRatio = 0.45;
  model.AddBody(block.Points.data(), block.NumberOfPoints(), block.Tets.data(),
    block.NumberOfTets(), m, fixed.data());
  if (reserve > 0)
  {
    model.ReserveBodyPoints(0, reserve);
  }
  const auto top = hss::test::CubeOfTets(2, 0.005, 0.02, 0.02, 0.06);
  const int b =
    model.AddBody(top.Points.data(), top.NumberOfPoints(), top.Tets.data(), top.NumberOfTets(), m);
  // Tie the top block's bottom corners to the block's top face below them.
  const std::int64_t p = 13;
  auto blockId = [&](int i, int j, int k)
  { return static_cast<std::int64_t>(i + p * (j + p * k)); };
  model.AddAttachment(model.BodyOffset(b) + 0, blockId(4, 4, 12), 50);
  model.AddAttachment(model.BodyOffset(b) + 2, blockId(8, 4, 12), 50);
  std::string error;
  ASSERT_TRUE(model.Finalize(&error)) << error;
  IntegratorSettings s;
  s.Method = Integrator::XPBD;
  s.Iterations = 3;
  s.Threads = threads;
  model.SetSettings(s);
}

/// A tool pressing on the block's top: one-sided anchors on the top
/// vertices near (x, y), target below them.
std::vector<Anchor> Press(const TetModel& model, double depth)
{
  std::vector<Anchor> anchors;
  for (std::int64_t i = 0; i < model.BodyNumberOfPoints(0); ++i)
  {
    const glm::dvec3& x = model.RestPositions()[i];
    if (x.z == 0.06 && glm::length(glm::dvec2(x.x - 0.03, x.y - 0.03)) < 0.012)
    {
      Anchor a;
      a.Vertex[0] = i;
      a.Weight[0] = 1;
      a.Type = Anchor::Normal;
      a.Direction = glm::dvec3(0, 0, 1);
      a.Target = glm::dvec3(x.x, x.y, x.z - depth);
      a.Stiffness = 200;
      a.Damping = 0.5;
      anchors.push_back(a);
    }
  }
  return anchors;
}

void Push(TetModel& model, int steps, double depth)
{
  std::vector<glm::dvec3> gravity(model.GetNumberOfPoints());
  for (size_t i = 0; i < gravity.size(); ++i)
  {
    gravity[i] = glm::dvec3(0, 0, -9.81) * model.Masses()[i];
  }
  for (int s = 0; s < steps; ++s)
  {
    model.SetAnchors(Press(model, depth * (s + 1) / steps));
    model.Step(0.001, gravity.data());
  }
}

void ExpectSameBits(TetModel& a, TetModel& b)
{
  ASSERT_EQ(a.GetNumberOfPoints(), b.GetNumberOfPoints());
  const size_t bytes = a.Positions().size() * sizeof(glm::dvec3);
  EXPECT_EQ(0, std::memcmp(a.Positions().data(), b.Positions().data(), bytes))
    << "positions differ between one and two threads";
  EXPECT_EQ(0, std::memcmp(a.Velocities().data(), b.Velocities().data(), bytes));
  for (size_t i = 0; i < a.GetAnchors().size(); ++i)
  {
    EXPECT_EQ(a.AnchorAppliedForce(i, 0.001), b.AnchorAppliedForce(i, 0.001)) << "anchor " << i;
  }
  EXPECT_EQ(a.ForceEnergy(), b.ForceEnergy());
}

void TwoThreadsGiveTheBitsOfOne(MaterialModel law)
{
  TetModel one, two;
  MakeScene(one, 1, 0, law);
  MakeScene(two, 2, 0, law);
  std::size_t parallel = 0, serial = 0;
  two.GetXpbdSchedule(parallel, serial);
  // The plane between the parts crosses one layer of cubes: most
  // constraints are in the parts.
  EXPECT_GT(parallel, 8 * serial) << parallel << " parallel, " << serial << " serial";
  std::string why;
  EXPECT_TRUE(two.CheckXpbdSchedule(&why)) << why;
  Push(one, 120, 0.004);
  two.PrepareStep(); // wakes the second thread (made by the first parallel sweep)
  Push(two, 120, 0.004);
  ASSERT_TRUE(one.IsFinite());
  EXPECT_GT(one.MaxDisplacement(), 1e-3); // it did deform
  ExpectSameBits(one, two);
  // Every sweep ran both parts; on two CPUs the second thread took part of
  // them (it spins between back-to-back steps).
  EXPECT_EQ(one.GetSweepsShared() + one.GetSweepsAlone(), 0u);
  if (std::thread::hardware_concurrency() > 1)
  {
    EXPECT_EQ(two.GetSweepsShared() + two.GetSweepsAlone(), 120u * 3u);
    EXPECT_GT(two.GetSweepsShared(), 0u);
  }
}

void EditedModelTwoThreadsGiveTheBitsOfOne(MaterialModel law)
{
  TetModel one, two;
  MakeScene(one, 1, 8, law);
  MakeScene(two, 2, 8, law);
  Push(one, 40, 0.003);
  Push(two, 40, 0.003);
  // An edit: three tets taken out (the last ones moved into their slots),
  // and a tet split at its centroid (a reserve point) into four.
  const std::vector<std::int64_t>& tets = one.BodyTets(0);
  std::vector<std::int64_t> flat(tets.begin(), tets.end());
  const std::int64_t nt = static_cast<std::int64_t>(flat.size() / 4);
  TetModel::BodyEdit e;
  const std::int64_t removed[3] = { 100, 3000, 7000 };
  for (int r = 0; r < 3; ++r)
  {
    std::copy(
      flat.begin() + 4 * (nt - 1 - r), flat.begin() + 4 * (nt - r), flat.begin() + 4 * removed[r]);
    e.Changed.push_back(removed[r]);
  }
  flat.resize(4 * (nt - 3));
  // The block's tets come in both orientations; the edit takes positive ones.
  auto orient = [&](std::int64_t* t)
  {
    const auto& x = one.RestPositions();
    const glm::dvec3 a = x[t[1]] - x[t[0]], b = x[t[2]] - x[t[0]], d = x[t[3]] - x[t[0]];
    if (glm::dot(a, glm::cross(b, d)) < 0)
    {
      std::swap(t[1], t[2]);
    }
  };
  for (std::int64_t r : removed)
  {
    orient(flat.data() + 4 * r);
  }
  const std::int64_t split = 5000, np = one.BodyNumberOfPoints(0);
  std::int64_t v[4] = { flat[4 * split], flat[4 * split + 1], flat[4 * split + 2],
    flat[4 * split + 3] };
  orient(v);
  glm::dvec3 rest(0.0), pos(0.0);
  for (std::int64_t k : v)
  {
    rest += 0.25 * one.RestPositions()[k];
    pos += 0.25 * one.Positions()[k];
  }
  e.NewRest.push_back(rest);
  e.NewPosition.push_back(pos);
  e.NewVelocity.push_back(glm::dvec3(0.0));
  e.NewFixed.push_back(0);
  const std::int64_t c = np; // the new point's local id
  for (int k = 0; k < 4; ++k)
  {
    std::int64_t t[4] = { v[0], v[1], v[2], v[3] };
    t[k] = c;
    if (k == 0)
    {
      std::copy(t, t + 4, flat.begin() + 4 * split);
    }
    else
    {
      flat.insert(flat.end(), t, t + 4);
    }
  }
  e.Changed.push_back(split);
  std::sort(e.Changed.begin(), e.Changed.end());
  e.Tets = flat.data();
  e.NumberOfTets = static_cast<std::int64_t>(flat.size() / 4);
  std::string error;
  ASSERT_TRUE(one.EditBody(0, e, &error)) << error;
  ASSERT_TRUE(two.EditBody(0, e, &error)) << error;
  // The parts still share no vertex (what makes the two threads race-free).
  EXPECT_TRUE(two.CheckXpbdSchedule(&error)) << error;
  ExpectSameBits(one, two);
  Push(one, 60, 0.004);
  Push(two, 60, 0.004);
  ASSERT_TRUE(one.IsFinite());
  ExpectSameBits(one, two);
}

// The Teschner energies and the scenes' law (the FEM laws share the kernel).
constexpr MaterialModel kLaws[] = { MaterialModel::Teschner, MaterialModel::NeoHookean };

TEST(XpbdParallel, TwoThreadsGiveTheBitsOfOne)
{
  for (MaterialModel law : kLaws)
  {
    SCOPED_TRACE(hss::deform::MaterialModelName(law));
    TwoThreadsGiveTheBitsOfOne(law);
  }
}

TEST(XpbdParallel, EditedModelTwoThreadsGiveTheBitsOfOne)
{
  for (MaterialModel law : kLaws)
  {
    SCOPED_TRACE(hss::deform::MaterialModelName(law));
    EditedModelTwoThreadsGiveTheBitsOfOne(law);
  }
}

TEST(SweepPartner, EveryPartRunsOnceAndTheCallerNeverWaitsForASleepingPartner)
{
  // Jobs back to back (the partner spinning), after a wake, and after a
  // pause longer than its spin (the partner asleep: the caller runs both
  // parts, or the partner wakes and takes part 1). Each part of each job
  // runs exactly once, the partner's part finished when Run returns.
  for (double spin : { 1e-3, 1e-6 })
  {
    SCOPED_TRACE(spin);
    hss::deform::SweepPartner partner(spin, spin);
    constexpr int Jobs = 3000;
    std::vector<int> runs(2 * Jobs, 0);
    for (int j = 0; j < Jobs; ++j)
    {
      if (j % 100 == 50)
      {
        partner.Wake();
      }
      if (j % 500 == 250)
      {
        std::this_thread::sleep_for(std::chrono::milliseconds(3));
      }
      auto part = [&](int p) { ++runs[2 * j + p]; };
      partner.Run(part);
      ASSERT_EQ(runs[2 * j], 1) << "job " << j;
      ASSERT_EQ(runs[2 * j + 1], 1) << "job " << j;
    }
    EXPECT_EQ(partner.GetShared() + partner.GetAlone(), static_cast<std::uint64_t>(Jobs));
  }
  // Made and destroyed at once, and destroyed while asleep: no hang.
  {
    hss::deform::SweepPartner fresh;
  }
  {
    hss::deform::SweepPartner sleeper(1e-6, 1e-6);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

TEST(SweepPartner, ACopiedModelGetsItsOwnSecondThread)
{
  TetModel two;
  MakeScene(two, 2, 0);
  Push(two, 5, 0.004);
  TetModel copy = two;
  Push(copy, 5, 0.004);
  Push(two, 5, 0.004);
  ExpectSameBits(two, copy);
  if (std::thread::hardware_concurrency() > 1)
  {
    EXPECT_EQ(copy.GetSweepsShared() + copy.GetSweepsAlone(), 5u * 3u);
  }
}

} // namespace
