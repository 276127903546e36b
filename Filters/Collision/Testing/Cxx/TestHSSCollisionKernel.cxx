// The collision kernel against brute force on randomised scenes, the face
// rule on exact ties, the pair mask, re-hash skipping and bad input.
#include "hssCollisionKernel.h"
#include "hssCollisionTestMeshes.h"

#include <gtest/gtest.h>
#include <vtkSMPTools.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <sstream>
#include <tuple>

namespace
{
using namespace hss::collision;
using hss::test::Mesh;

using Key = std::tuple<int, std::int64_t, int, std::int64_t>;

/// The threaded passes run on two threads.
class CollisionKernel : public ::testing::Test
{
protected:
  static void SetUpTestSuite() { vtkSMPTools::Initialize(2); }
};

std::vector<Object> Views(const std::vector<Mesh>& meshes)
{
  std::vector<Object> v;
  for (const auto& m : meshes)
  {
    Object o;
    o.Points = m.Points.data();
    o.NumberOfPoints = m.NumberOfPoints();
    o.Tets = m.Tets.data();
    o.NumberOfTets = m.NumberOfTets();
    v.push_back(o);
  }
  return v;
}

std::vector<Key> KeysOf(const std::vector<Contact>& contacts)
{
  std::vector<Key> keys;
  keys.reserve(contacts.size());
  for (const auto& x : contacts)
  {
    keys.emplace_back(x.VertexObject, x.VertexId, x.TetObject, x.TetId);
  }
  return keys;
}

std::vector<Key> RunDetector(
  const std::vector<Object>& objects, Settings s, Statistics* stats = nullptr)
{
  Detector d;
  d.SetSettings(s);
  std::vector<Contact> c;
  const Status st = d.Detect(objects, c);
  EXPECT_TRUE(st.Ok) << "detection error: " << st.Message;
  if (stats)
  {
    *stats = d.GetStatistics();
  }
  for (const auto& x : c)
  {
    const double sum = x.Barycentric[0] + x.Barycentric[1] + x.Barycentric[2] + x.Barycentric[3];
    EXPECT_TRUE(
      !(std::abs(sum - 1.0) > 1e-9 || *std::min_element(x.Barycentric, x.Barycentric + 4) < -1e-12))
      << "barycentric weights off (sum " << sum << ")";
  }
  return KeysOf(c);
}

/// Compares a method's contacts with brute force: missed, extra, duplicates.
void Compare(const std::vector<Key>& ref, const std::vector<Key>& got, const std::string& what)
{
  std::set<Key> r(ref.begin(), ref.end());
  std::set<Key> g(got.begin(), got.end());
  EXPECT_TRUE(r.size() == ref.size()) << what << ": brute force reported duplicates";
  EXPECT_TRUE(g.size() == got.size())
    << what << ": " << got.size() - g.size() << " duplicate contacts";
  std::vector<Key> missed;
  std::vector<Key> extra;
  std::set_difference(r.begin(), r.end(), g.begin(), g.end(), std::back_inserter(missed));
  std::set_difference(g.begin(), g.end(), r.begin(), r.end(), std::back_inserter(extra));
  EXPECT_TRUE(missed.empty()) << what << ": missed " << missed.size() << " of " << ref.size();
  EXPECT_TRUE(extra.empty()) << what << ": " << extra.size() << " extra contacts";
  EXPECT_TRUE(std::is_sorted(got.begin(), got.end())) << what << ": contacts not sorted";
}

void CheckAllMethods(
  const std::vector<Mesh>& meshes, bool self, const std::string& what, std::int64_t minContacts = 1)
{
  const auto objects = Views(meshes);
  Settings s;
  s.SelfCollision = self;
  s.Algorithm = Method::BruteForce;
  s.Threaded = false;
  const auto ref = RunDetector(objects, s);
  EXPECT_TRUE(static_cast<std::int64_t>(ref.size()) >= minContacts)
    << what << ": scene has only " << ref.size() << " contacts";
  // With a known topology the detector culls clusters of tets; without, it
  // tests every tet: both must equal brute force.
  auto known = objects;
  for (auto& o : known)
  {
    o.TopologyVersion = 1;
  }
  for (bool threaded : { false, true })
  {
    s.Threaded = threaded;
    const auto label = [&](const char* method)
    { return std::string(what).append(method).append(threaded ? " threaded" : " serial"); };
    s.Algorithm = Method::Hierarchical;
    Compare(ref, RunDetector(objects, s), label(": hierarchical"));
    Compare(ref, RunDetector(known, s), label(": hierarchical, known topology"));
    s.Algorithm = Method::Uniform;
    s.CellSize = 0;
    Compare(ref, RunDetector(objects, s), label(": uniform"));
    Compare(ref, RunDetector(known, s), label(": uniform, known topology"));
    // Either side hashed, whatever Auto would choose for the scene.
    for (const HashedSide side : { HashedSide::Tets, HashedSide::Vertices })
    {
      s.Hashed = side;
      const char* by = side == HashedSide::Tets ? ", tets hashed" : ", vertices hashed";
      for (const Method m : { Method::Hierarchical, Method::Uniform })
      {
        s.Algorithm = m;
        const std::string name = label(m == Method::Uniform ? ": uniform" : ": hierarchical");
        Compare(ref, RunDetector(objects, s), name + by);
        Compare(ref, RunDetector(known, s), name + by + ", known topology");
      }
    }
    s.Hashed = HashedSide::Auto;
  }
  // Uniform at several cell sizes, hierarchical with a tiny table (forces
  // many hash collisions).
  Statistics st;
  s.Algorithm = Method::Uniform;
  RunDetector(objects, s, &st);
  for (double f : { 0.3, 2.0, 5.0 })
  {
    s.CellSize = st.CellSize * f;
    std::ostringstream name;
    name << what << ": uniform x" << f;
    Compare(ref, RunDetector(objects, s), name.str());
  }
  s.Algorithm = Method::Hierarchical;
  s.CellSize = 0;
  s.TableSize = 7;
  Compare(ref, RunDetector(objects, s), what + ": hierarchical, table size 7");
}

TEST_F(CollisionKernel, RandomScenes)
{
  std::mt19937_64 rng(12345);
  std::uniform_int_distribution<int> res(2, 5);
  std::uniform_real_distribution<double> unit(0.5, 1.5);
  for (double scale : { 1e-6, 1e-3, 1.0, 1e3, 1e6 })
  {
    for (int trial = 0; trial < 3; ++trial)
    {
      std::vector<Mesh> meshes;
      for (int o = 0; o < 4; ++o)
      {
        Mesh m = hss::test::CubeMesh(res(rng), unit(rng));
        hss::test::RandomRigid(m, rng, scale, 0.6 * scale);
        if (o == 3)
        {
          hss::test::Invert(m);
        }
        meshes.push_back(std::move(m));
      }
      std::ostringstream what;
      what << "random scene, scale " << scale << ", trial " << trial;
      CheckAllMethods(meshes, false, what.str());
      CheckAllMethods(meshes, true, what.str() + ", self");
    }
  }
}

TEST_F(CollisionKernel, ManySmallAgainstOneBig)
{
  std::mt19937_64 rng(7);
  std::vector<Mesh> meshes;
  meshes.push_back(hss::test::CubeMesh(6, 10.0));
  for (int i = 0; i < 40; ++i)
  {
    Mesh m = hss::test::CubeMesh(2, 0.2);
    hss::test::RandomRigid(m, rng, 1.0, 5.0);
    for (size_t k = 0; k < m.Points.size(); ++k)
    {
      m.Points[k] += 5.0;
    }
    meshes.push_back(std::move(m));
  }
  CheckAllMethods(meshes, false, "many small objects in one big one", 100);
}

/// Two large overlapping objects: tens of thousands of entries per table,
/// split over many chunks of the threaded passes.
TEST_F(CollisionKernel, LargeTables)
{
  std::vector<Mesh> meshes;
  meshes.push_back(hss::test::CubeMesh(14, 1.0));
  Mesh moved = hss::test::CubeMesh(13, 1.0);
  const double shift[3] = { 0.31, 0.23, 0.17 };
  for (size_t k = 0; k < moved.Points.size(); ++k)
  {
    moved.Points[k] += shift[k % 3];
  }
  meshes.push_back(std::move(moved));
  CheckAllMethods(meshes, false, "large tables", 1000);
}

/// One object alone with self-collision, its mesh folded onto itself (two
/// overlapping cubes in one point and tet array), plus a vertex of no tet
/// and a flat tet: only its own vertices query its table (the dense path of
/// self-collision), and every method must equal brute force.
TEST_F(CollisionKernel, OneObjectFoldedOntoItself)
{
  std::mt19937_64 rng(2020);
  Mesh m = hss::test::CubeMesh(6, 1.0);
  Mesh fold = hss::test::CubeMesh(5, 0.8);
  hss::test::RandomRigid(fold, rng, 1.0, 0.3);
  const auto offset = m.NumberOfPoints();
  m.Points.insert(m.Points.end(), fold.Points.begin(), fold.Points.end());
  for (const std::int64_t id : fold.Tets)
  {
    m.Tets.push_back(id + offset);
  }
  // A vertex inside the first cube in no tet, then a flat tet (z = 0.53).
  const auto lone = m.NumberOfPoints();
  m.Points.insert(m.Points.end(),
    { 0.45, 0.45, 0.45, 0.51, 0.52, 0.53, 0.61, 0.52, 0.53, 0.51, 0.62, 0.53, 0.56, 0.57, 0.53 });
  m.Tets.insert(m.Tets.end(), { lone + 1, lone + 2, lone + 3, lone + 4 });
  CheckAllMethods({ m }, true, "one object folded onto itself", 20);
}

/// A unit cube mesh of 8^3 points stretched 16 times along `axis`, then
/// moved by `shift`.
Mesh Bar(int axis, const double shift[3])
{
  Mesh m = hss::test::CubeMesh(8, 1.0);
  for (size_t k = 0; k < m.Points.size(); ++k)
  {
    const auto c = static_cast<int>(k % 3);
    m.Points[k] = (c == axis ? 16.0 : 1.0) * m.Points[k] + shift[c];
  }
  return m;
}

/// Two parallel bars sixteen times longer than wide, overlapping along
/// their length, for each axis: the grid over the region the partners'
/// vertices reach has its full 64 cells along the bars (cell indices past
/// 32 on that axis), for the outcode path (unknown topology) and the
/// clusters alike.
TEST_F(CollisionKernel, LongBars)
{
  for (int axis = 0; axis < 3; ++axis)
  {
    const double none[3] = { 0, 0, 0 };
    const double shift[3] = { 0.37, 0.21, 0.13 };
    std::vector<Mesh> meshes{ Bar(axis, none), Bar(axis, shift) };
    CheckAllMethods(meshes, false, "long bars along axis " + std::to_string(axis), 300);
  }
}

/// A long bar probed by two small cubes at its two ends, for each axis:
/// the grid over the reached region has 64 cells along the bar, and only
/// those at its two ends hold vertices. A tet at the far end whose cells
/// were read wrongly (say, modulo 32) would be tested against empty cells
/// and not hashed, and its contacts missed.
TEST_F(CollisionKernel, BarProbedAtItsEnds)
{
  for (int axis = 0; axis < 3; ++axis)
  {
    const double none[3] = { 0, 0, 0 };
    Mesh probes;
    for (double at : { 0.3, 15.2 })
    {
      const Mesh cube = hss::test::CubeMesh(3, 0.5);
      const auto base = probes.NumberOfPoints();
      for (size_t k = 0; k < cube.Points.size(); ++k)
      {
        probes.Points.push_back(cube.Points[k] + (static_cast<int>(k % 3) == axis ? at : 0.2));
      }
      for (const std::int64_t id : cube.Tets)
      {
        probes.Tets.push_back(base + id);
      }
    }
    std::vector<Mesh> meshes{ Bar(axis, none), std::move(probes) };
    CheckAllMethods(meshes, false, "bar probed at its ends, axis " + std::to_string(axis), 40);
  }
}

/// One object whose tets are 1e-10 m and 1e10 m across: their levels lie
/// more than 64 apart, so the build finds its levels by search.
TEST_F(CollisionKernel, LevelsFarApart)
{
  const auto twoTets = [](double shift)
  {
    Mesh m;
    for (double size : { 1e-10, 1e10 })
    {
      const double o = (size > 1 ? 3e10 : 0.0) + shift * size;
      const auto base = static_cast<std::int64_t>(m.Points.size() / 3);
      m.Points.insert(m.Points.end(), { o, o, o, o + size, o, o, o, o + size, o, o, o, o + size });
      m.Tets.insert(m.Tets.end(), { base, base + 1, base + 2, base + 3 });
    }
    return m;
  };
  // The second object's first point sits inside each tet of the first.
  std::vector<Mesh> meshes{ twoTets(0.0), twoTets(0.1) };
  CheckAllMethods(meshes, false, "levels far apart", 2);
}

/// Gives a points-only probe object one tet far from everything, so that it
/// is a valid object; returns the tet's first point id (the probe points
/// are the ids below it).
std::int64_t AddFarTet(Mesh& probe)
{
  const std::int64_t base = probe.NumberOfPoints();
  probe.Points.insert(
    probe.Points.end(), { 100, 100, 100, 101, 100, 100, 100, 101, 100, 100, 100, 101 });
  probe.Tets = { base, base + 1, base + 2, base + 3 };
  return base;
}

/// One object with tets at several levels around the origin, probed at
/// dyadic points: on cell and quantisation boundaries of every level, at
/// zero and negative zero, and just below zero (where a cell's fraction
/// rounds), with subnormal coordinates among them. The hierarchy's query
/// takes most levels' cells and quantised positions from one fixed-point
/// coordinate, and must agree with the build's exactly.
TEST_F(CollisionKernel, DyadicPointsAcrossLevels)
{
  Mesh levels;
  for (double size : { 4.0, 0.5, 1.0 / 32 })
  {
    Mesh c = hss::test::CubeMesh(5, size);
    for (auto& x : c.Points)
    {
      x -= size / 2;
    }
    const auto base = levels.NumberOfPoints();
    levels.Points.insert(levels.Points.end(), c.Points.begin(), c.Points.end());
    for (auto id : c.Tets)
    {
      levels.Tets.push_back(id + base);
    }
  }
  Mesh probe;
  std::mt19937_64 rng(2024);
  std::uniform_int_distribution<int> q(-4 * 512, 4 * 512); // 1/1024 steps in [-2, 2]
  const double special[] = { 0.0, -0.0, -0x1p-60, 0x1p-60, -1e-310, 1e-310, -1.0 / 256,
    -1.0 / 256 - 0x1p-60, -0x1p-13, -0x1p-13 - 0x1p-70, 1.0 / 64, -1.0 / 64 };
  for (int i = 0; i < 4000; ++i)
  {
    double p[3];
    for (double& x : p)
    {
      x = q(rng) / 1024.0;
    }
    if (i % 3 == 0)
    {
      p[i % 2] = special[static_cast<size_t>(i / 3) % std::size(special)];
    }
    if (i % 7 == 0)
    {
      p[2] = special[static_cast<size_t>(i / 7) % std::size(special)];
      p[0] = p[2];
    }
    probe.Points.insert(probe.Points.end(), p, p + 3);
  }
  AddFarTet(probe);
  CheckAllMethods({ levels, probe }, false, "dyadic points across levels", 3000);
  Mesh inv = levels;
  hss::test::Invert(inv);
  CheckAllMethods({ inv, probe }, false, "dyadic points across levels, inverted", 3000);
}

/// Two tets sharing an axis-aligned face at x_k = -2^-16 - 2^-64, probed
/// on that face: in cell units of the tets' level that coordinate lies just
/// below a 1/256 step of the cell below zero, where subtracting the cell in
/// floating point would round up to the step. A face point belongs to one
/// of the two tets (whose AABB starts or ends at the face); both vertex
/// labellings are tried, so that each tet gets the face once.
TEST_F(CollisionKernel, RoundingTiesBelowZero)
{
  const double c0 = -0x1p-16 - 0x1p-64;
  const double h = 0x1p-9;
  Mesh pairs;
  Mesh probe;
  for (int k = 0; k < 3; ++k)
  {
    const int j1 = (k + 1) % 3;
    const int j2 = (k + 2) % 3;
    for (int labelling = 0; labelling < 2; ++labelling)
    {
      double a[3];
      a[j1] = 0.25 * (1 + labelling);
      a[j2] = 0.5 * (1 + k);
      a[k] = c0;
      const auto at = [&](int axis, double d)
      {
        double p[3] = { a[0], a[1], a[2] };
        p[axis] += d;
        return std::vector<double>(p, p + 3);
      };
      const auto base = pairs.NumberOfPoints();
      std::vector<std::vector<double>> pts = { at(k, 0), at(j1, h), at(j2, h), at(k, h),
        at(k, -h) };
      if (labelling == 1)
      {
        std::swap(pts[1], pts[2]);
      }
      for (const auto& p : pts)
      {
        pairs.Points.insert(pairs.Points.end(), p.begin(), p.end());
      }
      pairs.Tets.insert(pairs.Tets.end(), { base, base + 1, base + 2, base + 3 });
      pairs.Tets.insert(pairs.Tets.end(), { base, base + 2, base + 1, base + 4 });
      for (const double u : { 0.25, 0.125, 0.5 })
      {
        double p[3] = { a[0], a[1], a[2] };
        p[j1] += u * h;
        p[j2] += 0.25 * h;
        probe.Points.insert(probe.Points.end(), p, p + 3);
      }
    }
  }
  AddFarTet(probe);
  CheckAllMethods({ pairs, probe }, false, "rounding ties below zero", 18);
}

/// Points exactly on the shared faces, edges and vertices of a cube mesh
/// (dyadic coordinates: the plane tests are exact zeros) are inside exactly
/// one tet.
TEST_F(CollisionKernel, FaceTies)
{
  Mesh big = hss::test::CubeMesh(5, 4.0); // unit cells, integer vertices
  Mesh probe;
  std::mt19937_64 rng(99);
  std::uniform_int_distribution<int> q(1, 4 * 16 - 1); // sixteenths inside (0, 4)
  for (int i = 0; i < 3000; ++i)
  {
    double p[3] = { q(rng) / 16.0, q(rng) / 16.0, q(rng) / 16.0 };
    // Put every other point on a grid plane, some on a diagonal plane.
    if (i % 2 == 0)
    {
      p[i % 3] = std::floor(p[i % 3]);
      if (p[i % 3] == 0)
      {
        p[i % 3] = 1;
      }
    }
    if (i % 5 == 0)
    {
      p[1] = p[0]; // on the x = y diagonal planes of the 6-tet split
    }
    if (i % 7 == 0)
    {
      p[0] = std::max(1.0, std::floor(p[0])); // with the above: on edges
      p[2] = std::max(1.0, std::floor(p[2]));
    }
    if (i % 11 == 0)
    {
      p[0] = 1 + i % 3; // exactly on interior mesh vertices
      p[1] = 1 + (i / 3) % 3;
      p[2] = 1 + (i / 9) % 3;
    }
    probe.Points.insert(probe.Points.end(), p, p + 3);
  }
  const std::int64_t base = AddFarTet(probe);
  const std::vector<Mesh> meshes = { big, probe };
  const auto objects = Views(meshes);
  for (Method m : { Method::BruteForce, Method::Hierarchical, Method::Uniform })
  {
    Settings s;
    s.Algorithm = m;
    const auto keys = RunDetector(objects, s);
    std::vector<int> count(static_cast<size_t>(probe.NumberOfPoints()), 0);
    for (const auto& k : keys)
    {
      if (std::get<0>(k) == 1)
      {
        ++count[static_cast<size_t>(std::get<1>(k))];
      }
    }
    int wrong = 0;
    for (std::int64_t v = 0; v < base; ++v)
    {
      wrong += count[static_cast<size_t>(v)] != 1;
    }
    EXPECT_TRUE(wrong == 0) << MethodName(m) << ": " << wrong << " of " << base
                            << " points on faces not in exactly one tet";
  }
  // The same with the big mesh inverted.
  Mesh inv = big;
  hss::test::Invert(inv);
  const std::vector<Mesh> invMeshes = { inv, probe };
  const auto keys = RunDetector(Views(invMeshes), Settings());
  EXPECT_TRUE(static_cast<std::int64_t>(keys.size()) >= base)
    << "inverted mesh: points lost on faces";
}

TEST_F(CollisionKernel, PairMaskAndRehash)
{
  std::mt19937_64 rng(3);
  std::vector<Mesh> meshes;
  for (int o = 0; o < 3; ++o)
  {
    Mesh m = hss::test::CubeMesh(4, 1.0);
    hss::test::RandomRigid(m, rng, 1.0, 0.1);
    meshes.push_back(std::move(m));
  }
  meshes[2] = meshes[0];
  for (size_t k = 0; k < meshes[2].Points.size(); k += 3)
  {
    meshes[2].Points[k] += 0.31;
  }
  auto objects = Views(meshes);
  for (size_t i = 0; i < objects.size(); ++i)
  {
    objects[i].Version = 100 + i;
  }
  Detector d;
  std::vector<Contact> all;
  EXPECT_TRUE(d.Detect(objects, all).Ok) << "detect";
  EXPECT_TRUE(d.GetStatistics().RehashedObjects == 3) << "first step hashes all objects";
  d.SetPairEnabled(0, 1, false);
  d.SetPairEnabled(1, 2, false);
  std::vector<Contact> some;
  EXPECT_TRUE(d.Detect(objects, some).Ok) << "detect";
  EXPECT_TRUE(d.GetStatistics().RehashedObjects == 0) << "unchanged objects are not re-hashed";
  bool onlyPair02 = true;
  std::size_t expected = 0;
  for (const auto& c : all)
  {
    const int a = std::min(c.VertexObject, c.TetObject);
    const int b = std::max(c.VertexObject, c.TetObject);
    expected += (a == 0 && b == 2);
  }
  for (const auto& c : some)
  {
    onlyPair02 &=
      std::min(c.VertexObject, c.TetObject) == 0 && std::max(c.VertexObject, c.TetObject) == 2;
  }
  EXPECT_TRUE(onlyPair02) << "pair mask leaves only pair 0-2";
  EXPECT_TRUE(some.size() == expected && expected > 0)
    << "pair mask keeps all of pair 0-2's contacts: " << some.size() << " vs " << expected;
  // Move object 1: only it is re-hashed.
  for (auto& x : meshes[1].Points)
  {
    x += 0.01;
  }
  objects[1].Version = 999;
  EXPECT_TRUE(d.Detect(objects, some).Ok) << "detect";
  EXPECT_TRUE(d.GetStatistics().RehashedObjects == 1) << "only the moved object is re-hashed";
}

/// A static organ and a tool moving through it: the organ is hashed once
/// (or once more in full when the tool leaves the first region; that table
/// is kept, with sorted buckets), the tool every step, and every step equals
/// brute force. With a tiny table most cells share buckets, a tet's own
/// cells among them; a cell size below the tets' makes those entries hold
/// every vertex.
void StaticOrganMovingTool(Method method, double cellSize, std::uint64_t tableSize)
{
  Mesh organ = hss::test::CubeMesh(8, 1.0);
  if (tableSize)
  {
    // Turned about its centre, so that tets are not aligned with the cells.
    const double c = std::cos(0.3);
    const double sn = std::sin(0.3);
    for (size_t k = 0; k < organ.Points.size(); k += 3)
    {
      const double x = organ.Points[k] - 0.5;
      const double y = organ.Points[k + 1] - 0.5;
      organ.Points[k] = 0.5 + c * x - sn * y;
      organ.Points[k + 1] = 0.5 + sn * x + c * y;
    }
  }
  Mesh tool0 = hss::test::CubeMesh(3, 0.2);
  Detector d;
  Settings ds;
  ds.Algorithm = method;
  ds.CellSize = cellSize;
  ds.TableSize = tableSize;
  d.SetSettings(ds);
  Settings bs;
  bs.Algorithm = Method::BruteForce;
  std::int64_t organHashes = 0;
  const std::string table = std::string(" (") + MethodName(method) + ", cell size " +
    std::to_string(cellSize) + ", table size " + std::to_string(tableSize) + ")";
  for (int step = 0; step < 40; ++step)
  {
    Mesh tool = tool0;
    const double t = -0.3 + 1.6 * step / 40.0;
    for (size_t k = 0; k < tool.Points.size(); k += 3)
    {
      tool.Points[k] += t;
      tool.Points[k + 1] += 0.4 + 0.1 * std::sin(step);
      tool.Points[k + 2] += 0.45;
    }
    const std::vector<Mesh> meshes = { organ, tool };
    auto objects = Views(meshes);
    objects[0].Points = organ.Points.data(); // the same arrays every step
    objects[0].Tets = organ.Tets.data();
    objects[0].Version = 1;
    objects[1].Version = 100 + static_cast<std::uint64_t>(step);
    std::vector<Contact> c;
    EXPECT_TRUE(d.Detect(objects, c).Ok) << "detect";
    organHashes += d.GetStatistics().RehashedObjects - 1;
    const std::vector<Key> got = KeysOf(c);
    Compare(RunDetector(objects, bs), got, "moving tool, step " + std::to_string(step) + table);
  }
  EXPECT_TRUE(organHashes <= 2) << "static organ re-hashed " << organHashes << " times" << table;
}

/// Objects whose topology stays while their points move far from where the
/// tets were first clustered (rigid motions, then the points shuffled):
/// every step equals brute force, serial and threaded.
TEST_F(CollisionKernel, DeformingKnownTopology)
{
  std::mt19937_64 rng(77);
  std::vector<Mesh> rest = { hss::test::CubeMesh(6, 1.0), hss::test::CubeMesh(4, 0.6),
    hss::test::CubeMesh(3, 0.3) };
  for (bool threaded : { false, true })
  {
    Detector d;
    Settings s;
    s.Threaded = threaded;
    d.SetSettings(s);
    Settings bs;
    bs.Algorithm = Method::BruteForce;
    std::vector<Mesh> meshes = rest;
    std::int64_t total = 0;
    for (int step = 0; step < 30; ++step)
    {
      for (size_t i = 1; i < meshes.size(); ++i)
      {
        meshes[i].Points = rest[i].Points;
        hss::test::RandomRigid(meshes[i], rng, 1.0, 0.5);
        if (step >= 20)
        {
          // Each point swaps places with a random other: clusters scatter.
          std::vector<double>& p = meshes[i].Points;
          const auto n = static_cast<std::int64_t>(p.size() / 3);
          std::uniform_int_distribution<std::int64_t> pick(0, n - 1);
          for (std::int64_t v = 0; v < n; ++v)
          {
            const std::int64_t w = pick(rng);
            for (int k = 0; k < 3; ++k)
            {
              std::swap(p[static_cast<size_t>(3 * v + k)], p[static_cast<size_t>(3 * w + k)]);
            }
          }
        }
      }
      auto objects = Views(meshes);
      for (size_t i = 0; i < objects.size(); ++i)
      {
        objects[i].TopologyVersion = 5;
        objects[i].Version = i == 0 ? 1 : 10 + static_cast<std::uint64_t>(step);
      }
      std::vector<Contact> c;
      EXPECT_TRUE(d.Detect(objects, c).Ok) << "detect";
      const std::vector<Key> got = KeysOf(c);
      const auto ref = RunDetector(objects, bs);
      total += static_cast<std::int64_t>(ref.size());
      Compare(ref, got,
        std::string("deforming, known topology, step ") + std::to_string(step) +
          (threaded ? " threaded" : " serial"));
    }
    EXPECT_TRUE(total > 100) << "deforming scenes have contacts: " << total;
  }
}

/// A cutting module changes an object's tets between steps (removes some,
/// adds others, or rewrites some in place with the same array and count)
/// and bumps TopologyVersion; its points' Version may stay. Every step of
/// every method equals brute force.
TEST_F(CollisionKernel, ChangingTopology)
{
  for (const Method method : { Method::Hierarchical, Method::Uniform })
  {
    for (bool threaded : { false, true })
    {
      for (bool self : { false, true })
      {
        std::mt19937_64 rng(99);
        std::vector<Mesh> meshes = { hss::test::CubeMesh(6, 1.0), hss::test::CubeMesh(4, 0.7),
          hss::test::CubeMesh(3, 0.4) };
        hss::test::RandomRigid(meshes[1], rng, 1.0, 0.4);
        hss::test::RandomRigid(meshes[2], rng, 1.0, 0.4);
        for (auto& m : meshes)
        {
          m.Tets.reserve(2 * m.Tets.size()); // in-place edits keep the array
        }
        Detector d;
        Settings s;
        s.Algorithm = method;
        s.Threaded = threaded;
        s.SelfCollision = self;
        s.CellSize = method == Method::Uniform ? 0.15 : 0.0;
        d.SetSettings(s);
        Settings bs = s;
        bs.Algorithm = Method::BruteForce;
        std::vector<std::uint64_t> topology = { 1, 1, 1 };
        std::int64_t total = 0;
        for (int step = 0; step < 24; ++step)
        {
          for (size_t i = 0; i < meshes.size(); ++i)
          {
            Mesh& m = meshes[i];
            const auto nt = static_cast<std::int64_t>(m.Tets.size() / 4);
            const auto np = static_cast<std::int64_t>(m.Points.size() / 3);
            std::uniform_int_distribution<std::int64_t> tet(0, nt - 1);
            std::uniform_int_distribution<std::int64_t> point(0, np - 1);
            const int kind = (step + static_cast<int>(i)) % 4;
            if (kind == 0 && nt > 8)
            {
              // Remove a few random tets (the last ones move into their places).
              for (int r = 0; r < 5; ++r)
              {
                const auto t = static_cast<size_t>(tet(rng) % (nt - r));
                const size_t last = m.Tets.size() / 4 - 1;
                std::copy(m.Tets.begin() + static_cast<std::ptrdiff_t>(4 * last),
                  m.Tets.begin() + static_cast<std::ptrdiff_t>(4 * last + 4),
                  m.Tets.begin() + static_cast<std::ptrdiff_t>(4 * t));
                m.Tets.resize(4 * last);
              }
            }
            else if (kind == 1 && m.Tets.size() + 40 <= m.Tets.capacity())
            {
              // Add tets on random points of the mesh (any shape, inverted
              // or flat ones included).
              for (int r = 0; r < 10; ++r)
              {
                for (int k = 0; k < 4; ++k)
                {
                  m.Tets.push_back(point(rng));
                }
              }
            }
            else if (kind == 2)
            {
              // Same array, same count: some tets rewritten in place.
              for (int r = 0; r < 6; ++r)
              {
                const auto t = static_cast<size_t>(tet(rng));
                for (int k = 0; k < 4; ++k)
                {
                  m.Tets[4 * t + static_cast<size_t>(k)] = point(rng);
                }
              }
            }
            else
            {
              continue; // this object keeps its topology this step
            }
            ++topology[i];
          }
          if (step % 3 == 0)
          {
            // Object 2 moves; 0 and 1 keep their points (and Version).
            meshes[2].Points = hss::test::CubeMesh(3, 0.4).Points;
            hss::test::RandomRigid(meshes[2], rng, 1.0, 0.4);
          }
          auto objects = Views(meshes);
          for (size_t i = 0; i < objects.size(); ++i)
          {
            objects[i].TopologyVersion = topology[i];
            objects[i].Version = i < 2 ? 1 : 100 + static_cast<std::uint64_t>(step / 3);
          }
          std::vector<Contact> c;
          const Status st = d.Detect(objects, c);
          EXPECT_TRUE(st.Ok) << "changing topology: " << st.Message;
          const auto ref = RunDetector(objects, bs);
          total += static_cast<std::int64_t>(ref.size());
          std::ostringstream what;
          what << "changing topology, " << MethodName(method)
               << (threaded ? " threaded" : " serial") << (self ? " self" : "") << ", step "
               << step;
          Compare(ref, KeysOf(c), what.str());
        }
        EXPECT_TRUE(total > 100) << "changing-topology scenes have contacts: " << total;
      }
    }
  }
}

/// Unchanged objects, a query mask whose contents change between steps (as
/// distributed pieces do): every step equals brute force with the same mask.
TEST_F(CollisionKernel, ChangingMaskOnUnchangedObjects)
{
  std::mt19937_64 rng(21);
  std::vector<Mesh> meshes;
  for (int o = 0; o < 3; ++o)
  {
    Mesh m = hss::test::CubeMesh(5, 1.0);
    hss::test::RandomRigid(m, rng, 1.0, 0.2);
    meshes.push_back(std::move(m));
  }
  auto objects = Views(meshes);
  std::vector<std::vector<std::uint8_t>> masks(objects.size());
  for (size_t i = 0; i < objects.size(); ++i)
  {
    objects[i].Version = 7 + i;
    masks[i].assign(static_cast<size_t>(objects[i].NumberOfPoints), 0);
    objects[i].QueryMask = masks[i].data(); // the same address every step
  }
  Detector d;
  Settings bs;
  bs.Algorithm = Method::BruteForce;
  std::uniform_int_distribution<int> bit(0, 1);
  for (int step = 0; step < 12; ++step)
  {
    for (auto& m : masks)
    {
      for (auto& x : m)
      {
        x = static_cast<std::uint8_t>(bit(rng));
      }
    }
    std::vector<Contact> c;
    EXPECT_TRUE(d.Detect(objects, c).Ok) << "detect";
    const std::vector<Key> got = KeysOf(c);
    Compare(RunDetector(objects, bs), got, "changing mask, step " + std::to_string(step));
  }
}

TEST_F(CollisionKernel, SurfaceOnlyMisses)
{
  // A big cube fully inside a bigger one: interior vertices are missed when
  // only surface vertices are queried.
  Mesh outer = hss::test::CubeMesh(3, 10.0);
  Mesh inner = hss::test::CubeMesh(5, 2.0);
  for (auto& x : inner.Points)
  {
    x += 4.1;
  }
  const std::vector<Mesh> meshes = { outer, inner };
  auto objects = Views(meshes);
  const auto full = RunDetector(objects, Settings());
  const auto mask =
    SurfaceVertexMask(inner.Tets.data(), inner.NumberOfTets(), inner.NumberOfPoints());
  std::int64_t surface = 0;
  for (auto m : mask)
  {
    surface += m;
  }
  EXPECT_TRUE(surface == 125 - 27) << "surface vertices of a 5^3 cube: got " << surface;
  objects[1].QueryMask = mask.data();
  const auto partial = RunDetector(objects, Settings());
  EXPECT_TRUE(partial.size() < full.size()) << "surface-only queries miss interior vertices";
  // Vertex range restriction (distributed runs): union of pieces = whole.
  objects[1].QueryMask = nullptr;
  std::vector<Key> joined;
  for (int piece = 0; piece < 3; ++piece)
  {
    auto o = objects;
    for (auto& x : o)
    {
      x.QueryBegin = x.NumberOfPoints * piece / 3;
      x.QueryEnd = x.NumberOfPoints * (piece + 1) / 3;
    }
    const auto part = RunDetector(o, Settings());
    joined.insert(joined.end(), part.begin(), part.end());
  }
  std::sort(joined.begin(), joined.end());
  Compare(full, joined, "three vertex pieces joined");
  // The same with a known topology through one detector: each piece's range
  // replaces the previous one's query order.
  Detector d;
  joined.clear();
  for (int round = 0; round < 2; ++round)
  {
    for (int piece = 0; piece < 3; ++piece)
    {
      auto o = objects;
      for (auto& x : o)
      {
        x.QueryBegin = x.NumberOfPoints * piece / 3;
        x.QueryEnd = x.NumberOfPoints * (piece + 1) / 3;
        x.TopologyVersion = 3;
      }
      std::vector<Contact> c;
      EXPECT_TRUE(d.Detect(o, c).Ok) << "detect a piece";
      const std::vector<Key> part = KeysOf(c);
      joined.insert(joined.end(), part.begin(), part.end());
    }
  }
  std::sort(joined.begin(), joined.end());
  std::vector<Key> twice;
  for (const Key& k : full)
  {
    twice.push_back(k);
    twice.push_back(k);
  }
  EXPECT_TRUE(joined == twice) << "pieces through one detector, known topology, twice: "
                               << joined.size() << " contacts against " << twice.size();
}

TEST_F(CollisionKernel, BadInput)
{
  Mesh m = hss::test::CubeMesh(3, 1.0);
  Mesh nan = m;
  nan.Points[5] = std::nan("");
  Detector d;
  std::vector<Contact> c;
  Status st = d.Detect(Views({ m, nan }), c);
  EXPECT_TRUE(!st.Ok && st.Message.find("NaN") != std::string::npos)
    << "NaN point is an error: " << st.Message;
  EXPECT_NE(st.Message.find("object 1: point 1 "), std::string::npos) << st.Message;
  for (double bad : { HUGE_VAL, -HUGE_VAL })
  {
    Mesh inf = m;
    inf.Points[3 * 17 + 1] = bad;
    st = d.Detect(Views({ inf, m }), c);
    EXPECT_TRUE(
      !st.Ok && st.Message.find("object 0: point 17 has a NaN or infinite") != std::string::npos)
      << st.Message;
  }
  Mesh bad = m;
  bad.Tets[7] = 1000;
  st = d.Detect(Views({ m, bad }), c);
  EXPECT_TRUE(!st.Ok && st.Message.find("point") != std::string::npos)
    << "bad tet index is an error";
  // Zero-volume tets are skipped and counted.
  Mesh flat = m;
  flat.Points.insert(
    flat.Points.end(), { 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.6, 0.5, 0.5, 0.7, 0.5, 0.5 });
  const std::int64_t b = flat.NumberOfPoints() - 4;
  flat.Tets.insert(flat.Tets.end(), { b, b + 1, b + 2, b + 3 });
  st = d.Detect(Views({ m, flat }), c);
  EXPECT_TRUE(st.Ok && d.GetStatistics().DegenerateTets == 1) << "one zero-volume tet skipped";
  // Empty objects give no contacts and no error.
  st = d.Detect(Views({ Mesh(), m }), c);
  EXPECT_TRUE(st.Ok && c.empty()) << "empty object";
  st = d.Detect({}, c);
  EXPECT_TRUE(st.Ok && c.empty()) << "no objects";
  // A cell size far too small for the scene: a clear error, not wrong cells.
  Settings s;
  s.Algorithm = Method::Uniform;
  s.CellSize = 1e-9;
  d.SetSettings(s);
  st = d.Detect(Views({ m, m }), c);
  EXPECT_TRUE(!st.Ok && st.Message.find("cell size") != std::string::npos)
    << "uniform cell size too small is an error: " << st.Message;
  // Every tet fails: the message names the first one, whatever the threads.
  EXPECT_TRUE(st.Message.find("object 0: tet 0 spans ") != std::string::npos &&
    st.Message.find("cell size 1e-09 m") != std::string::npos)
    << "names object 0, tet 0 and the size: " << st.Message;
  s.Threaded = false;
  d.SetSettings(s);
  Status serial = d.Detect(Views({ m, m }), c);
  EXPECT_TRUE(!serial.Ok && serial.Message == st.Message)
    << "same error threaded and serial: " << serial.Message;
  // Micrometre tets a thousand kilometres from the origin.
  std::mt19937_64 rng(5);
  std::vector<Mesh> far;
  for (int i = 0; i < 3; ++i)
  {
    Mesh f = hss::test::CubeMesh(3, 1e-6);
    hss::test::RandomRigid(f, rng, 1.0, 3e-7);
    for (auto& x : f.Points)
    {
      x += 1e6;
    }
    far.push_back(std::move(f));
  }
  CheckAllMethods(far, false, "1e-6 m tets at 1e6 m");
}
TEST_F(CollisionKernel, StaticOrganMovingTool)
{
  StaticOrganMovingTool(Method::Hierarchical, 0, 0);
}

TEST_F(CollisionKernel, StaticOrganMovingToolTinyTable)
{
  StaticOrganMovingTool(Method::Hierarchical, 0, 2);
}

// Cells smaller than the tets: a tet covers whole cells, whose entries
// pass for any vertex when their hashes collide with the vertex's cell.
TEST_F(CollisionKernel, StaticOrganMovingToolSmallCells)
{
  StaticOrganMovingTool(Method::Uniform, 0.04, 2);
}

/// Two cubes of tets a few units in the last place across, 8192 m from the
/// origin (every coordinate exact: the spacing is 8 ulp, the shift 3), on a
/// uniform grid of 1e-12 m: cell coordinates beyond 2^52, where pass 1 counts
/// a tet's cells and pass 2 writes its entries the general way (the fast
/// way takes its cells from one floor of 256 x / cell, exact only below
/// 2^52). Each tet spans about 15 cells per axis. Also the usual methods on
/// the same scene (cells near 2^49 for the hierarchy).
TEST_F(CollisionKernel, CellCoordinatesBeyond2To52)
{
  const double ulp = std::ldexp(1.0, -39); // of numbers in [2^13, 2^14)
  const auto cube = [ulp](double shift)
  {
    Mesh m = hss::test::CubeMesh(3, 16 * ulp);
    for (double& x : m.Points)
    {
      x += 8192.0 + shift;
    }
    return m;
  };
  const std::vector<Mesh> meshes{ cube(0), cube(3 * ulp) };
  const auto objects = Views(meshes);
  Settings s;
  s.Algorithm = Method::BruteForce;
  s.Threaded = false;
  const auto ref = RunDetector(objects, s);
  EXPECT_GE(ref.size(), 8U);
  s.Algorithm = Method::Uniform;
  s.CellSize = 1e-12;
  ASSERT_GE(8192.0 / s.CellSize, std::ldexp(1.0, 52));
  for (bool threaded : { false, true })
  {
    s.Threaded = threaded;
    Statistics st;
    Compare(ref, RunDetector(objects, s, &st),
      std::string("uniform 1e-12 far from the origin") + (threaded ? " threaded" : " serial"));
    EXPECT_GT(st.HashEntries, 100000); // many cells per tet and axis
  }
  CheckAllMethods(meshes, false, "tiny tets far from the origin", 8);
}
} // namespace
