// Tests of the generated meshes (hss data): sizes, quality re-checked from the
// .vtu files, the Fixed patch, caching and determinism.
//
// HSS_TEST_DATA_DIR: the directory the fixture `hss data` wrote.
// HSS_TEST_WORK_DIR: a scratch directory of this test.
#include "hssData.h"
#include "hssDataShapes.h"
#include "hssMeshQuality.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkCellTypes.h"
#include "vtkIdList.h"
#include "vtkMath.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGrid.h"
#include "vtkXMLUnstructuredGridReader.h"

#include <vtk_jsoncpp.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <vector>

namespace fs = std::filesystem;

namespace
{
fs::path DataDir()
{
  const char* d = std::getenv("HSS_TEST_DATA_DIR");
  return d ? fs::path(d) : fs::path();
}

fs::path WorkDir(const std::string& name)
{
  const char* d = std::getenv("HSS_TEST_WORK_DIR");
  fs::path p = fs::path(d ? d : "hssDataTest.work") / name;
  fs::remove_all(p);
  return p;
}

std::string Bytes(const fs::path& f)
{
  std::ifstream in(f, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

Json::Value ReadJson(const fs::path& f)
{
  std::ifstream in(f);
  Json::Value v;
  Json::CharReaderBuilder b;
  std::string errs;
  EXPECT_TRUE(Json::parseFromStream(b, in, &v, &errs)) << f << ": " << errs;
  return v;
}

vtkSmartPointer<vtkUnstructuredGrid> ReadGrid(const fs::path& f)
{
  vtkNew<vtkXMLUnstructuredGridReader> r;
  r->SetFileName(f.string().c_str());
  r->Update();
  auto g = vtkSmartPointer<vtkUnstructuredGrid>::New();
  g->ShallowCopy(r->GetOutput());
  return g;
}

const Json::Value& Manifest()
{
  static const Json::Value m = ReadJson(DataDir() / "manifest.json");
  return m;
}

std::map<std::string, std::int64_t> SceneTotals(const std::string& scene)
{
  std::map<std::string, std::int64_t> t{ { "objects", 0 }, { "points", 0 }, { "tets", 0 } };
  for (const auto& n : Manifest()["scenes"][scene])
  {
    const Json::Value& e = Manifest()["meshes"][n.asString()];
    EXPECT_TRUE(e.isObject()) << scene << " names " << n.asString() << ", not in meshes";
    t["objects"] += 1;
    t["points"] += e["points"].asInt64();
    t["tets"] += e["tets"].asInt64();
  }
  return t;
}

void ExpectNear(std::int64_t got, double want, double tolerance, const std::string& what)
{
  EXPECT_LE(std::fabs(got - want), tolerance * want)
    << what << ": " << got << " vs " << want << " +- " << 100 * tolerance << " %";
}
}

TEST(Manifest, ExactSyntheticScenes)
{
  ASSERT_FALSE(DataDir().empty()) << "HSS_TEST_DATA_DIR not set";
  ASSERT_TRUE(Manifest()["complete"].asBool());
  EXPECT_EQ(Manifest()["units"].asString(), "m");
  struct Want
  {
    const char* Scene;
    int Objects, Points, Tets, PointsEach, TetsEach;
  };
  const Want wants[] = { { "B", 100, 6400, 16200, 64, 162 }, { "C", 36, 972, 1728, 27, 48 },
    { "D", 9, 243, 432, 27, 48 }, { "teschner_A", 100, 1200, 1000, 12, 10 },
    { "teschner_B", 8, 1936, 4000, 242, 500 }, { "teschner_C", 20, 4840, 10000, 242, 500 },
    { "teschner_E", 100, 24200, 50000, 242, 500 } };
  for (const Want& w : wants)
  {
    auto t = SceneTotals(w.Scene);
    EXPECT_EQ(t["objects"], w.Objects) << w.Scene;
    EXPECT_EQ(t["points"], w.Points) << w.Scene;
    EXPECT_EQ(t["tets"], w.Tets) << w.Scene;
    for (const auto& n : Manifest()["scenes"][w.Scene])
    {
      const Json::Value& e = Manifest()["meshes"][n.asString()];
      EXPECT_EQ(e["points"].asInt(), w.PointsEach) << n.asString();
      EXPECT_EQ(e["tets"].asInt(), w.TetsEach) << n.asString();
    }
  }
}

TEST(Manifest, ClinicalAndTrainingSizes)
{
  const Json::Value& m = Manifest()["meshes"];
  ExpectNear(m["kidney"]["points"].asInt64(), 1922, 0.15, "kidney points");
  ExpectNear(m["kidney"]["tets"].asInt64(), 6538, 0.15, "kidney tets");
  ExpectNear(m["tumour"]["points"].asInt64(), 206, 0.10, "tumour points");
  ExpectNear(m["tumour"]["tets"].asInt64(), 583, 0.10, "tumour tets");
  ExpectNear(m["tool"]["points"].asInt64(), 54, 0.10, "tool points");
  ExpectNear(m["tool"]["tets"].asInt64(), 164, 0.10, "tool tets");
  auto a = SceneTotals("A");
  EXPECT_EQ(a["objects"], 2);
  ExpectNear(a["points"], 14120, 0.10, "scene A points");
  ExpectNear(a["tets"], 49082, 0.10, "scene A tets");
  std::vector<std::string> training;
  for (const auto& n : Manifest()["scenes"]["training"])
  {
    training.push_back(n.asString());
  }
  EXPECT_EQ(training, (std::vector<std::string>{ "kidney", "tumour", "tool" }));
  // Scene A overlaps (contacts for the detection benchmark).
  EXPECT_GT(m["kidney_fine"]["points_inside_liver"].asInt64(), 0);
}

// Every file: what the manifest says, re-computed from the .vtu itself.
TEST(Files, MatchManifestAndAreValid)
{
  const Json::Value& meshes = Manifest()["meshes"];
  ASSERT_GT(meshes.size(), 300u);
  for (const auto& name : meshes.getMemberNames())
  {
    const Json::Value& e = meshes[name];
    EXPECT_EQ(e["inverted"].asInt64(), 0) << name;
    EXPECT_EQ(e["degenerate"].asInt64(), 0) << name;
    auto g = ReadGrid(DataDir() / e["file"].asString());
    ASSERT_EQ(g->GetNumberOfPoints(), e["points"].asInt64()) << name;
    ASSERT_EQ(g->GetNumberOfCells(), e["tets"].asInt64()) << name;
    for (vtkIdType c = 0; c < g->GetNumberOfCells(); ++c)
    {
      ASSERT_EQ(g->GetCellType(c), VTK_TETRA) << name << " cell " << c;
    }
    std::vector<double> pts(3 * g->GetNumberOfPoints());
    for (vtkIdType i = 0; i < g->GetNumberOfPoints(); ++i)
    {
      g->GetPoint(i, &pts[3 * i]);
    }
    std::vector<std::int64_t> tets;
    auto it = vtk::TakeSmartPointer(g->GetCells()->NewIterator());
    for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell())
    {
      vtkIdType n;
      const vtkIdType* ids;
      it->GetCurrentCell(n, ids);
      tets.insert(tets.end(), ids, ids + n);
    }
    const auto q = hss::meshing::ComputeTetQuality(
      pts.data(), g->GetNumberOfPoints(), tets.data(), g->GetNumberOfCells());
    EXPECT_EQ(q.Inverted, 0) << name;
    EXPECT_EQ(q.Degenerate, 0) << name;
    EXPECT_EQ(q.BadIds, 0) << name;
    EXPECT_GT(q.MinVolume, 0) << name;
    EXPECT_NEAR(q.MinDihedralDeg, e["min_dihedral_deg"].asDouble(), 1e-9) << name;
    EXPECT_NEAR(q.MaxDihedralDeg, e["max_dihedral_deg"].asDouble(), 1e-9) << name;
    // Sane angles: blocks are exact (45..90 deg for 6 tets, 54.7..90 for 5);
    // TetGen meshes of the CT surfaces keep their slivers above 1 degree.
    EXPECT_GT(q.MinDihedralDeg, 1.0) << name;
    EXPECT_LT(q.MaxDihedralDeg, 179.0) << name;
    if (e["kind"].asString() == "layout_block")
    {
      EXPECT_GT(q.MinDihedralDeg, 44.9) << name;
      EXPECT_LT(q.MaxDihedralDeg, 90.1) << name;
    }
    // Metres: every object is smaller than 30 cm and larger than 1 mm.
    double b[6];
    g->GetBounds(b);
    const double extent = std::max({ b[1] - b[0], b[3] - b[2], b[5] - b[4] });
    EXPECT_LT(extent, 0.3) << name;
    EXPECT_GT(extent, 0.001) << name;
  }
}

TEST(Files, KidneyFixedPatch)
{
  for (const char* name : { "kidney", "kidney_fine", "kidney_local" })
  {
    auto g = ReadGrid(DataDir() / (std::string(name) + ".vtu"));
    auto* fixed = vtkUnsignedCharArray::SafeDownCast(g->GetPointData()->GetArray("Fixed"));
    ASSERT_NE(fixed, nullptr) << name << " has no uint8 point array Fixed";
    std::int64_t count = 0;
    for (vtkIdType i = 0; i < fixed->GetNumberOfValues(); ++i)
    {
      count += fixed->GetValue(i) != 0;
    }
    // A small patch: some points, at most 5 % of the mesh.
    EXPECT_GE(count, 10) << name;
    EXPECT_LE(count, g->GetNumberOfPoints() / 20) << name;
    EXPECT_EQ(count, Manifest()["meshes"][name]["fixed_points"].asInt64()) << name;
  }
}

namespace
{
/// Boundary edges of a tet grid (faces used once), each once.
std::vector<std::pair<vtkIdType, vtkIdType>> SurfaceEdges(vtkUnstructuredGrid* g)
{
  std::map<std::array<vtkIdType, 3>, int> faces;
  const vtkIdType F[4][3] = { { 1, 2, 3 }, { 0, 2, 3 }, { 0, 1, 3 }, { 0, 1, 2 } };
  for (vtkIdType c = 0; c < g->GetNumberOfCells(); ++c)
  {
    vtkNew<vtkIdList> ids;
    g->GetCellPoints(c, ids);
    for (const auto& f : F)
    {
      std::array<vtkIdType, 3> k = { ids->GetId(f[0]), ids->GetId(f[1]), ids->GetId(f[2]) };
      std::sort(k.begin(), k.end());
      ++faces[k];
    }
  }
  std::set<std::pair<vtkIdType, vtkIdType>> edges;
  for (const auto& [k, n] : faces)
  {
    if (n == 1)
    {
      edges.insert({ k[0], k[1] });
      edges.insert({ k[0], k[2] });
      edges.insert({ k[1], k[2] });
    }
  }
  return { edges.begin(), edges.end() };
}

double TetVolume(vtkUnstructuredGrid* g)
{
  double v = 0;
  for (vtkIdType c = 0; c < g->GetNumberOfCells(); ++c)
  {
    vtkNew<vtkIdList> ids;
    g->GetCellPoints(c, ids);
    double p[4][3];
    for (int k = 0; k < 4; ++k)
      g->GetPoint(ids->GetId(k), p[k]);
    double a[3], b[3], d[3], x[3];
    for (int k = 0; k < 3; ++k)
    {
      a[k] = p[1][k] - p[0][k];
      b[k] = p[2][k] - p[0][k];
      d[k] = p[3][k] - p[0][k];
    }
    vtkMath::Cross(a, b, x);
    v += vtkMath::Dot(x, d) / 6.0;
  }
  return v;
}
} // namespace

// The training kidney refined where the tool works: every surface edge
// within 8 mm of the tumour is at most 2 mm (half the tool's radius), the
// shape is the coarse kidney's (same volume: its triangles were only
// split), and it is smaller than the uniformly fine kidney.
TEST(Files, KidneyLocalIsFineNearTheTumour)
{
  auto local = ReadGrid(DataDir() / "kidney_local.vtu");
  auto coarse = ReadGrid(DataDir() / "kidney.vtu");
  auto fine = ReadGrid(DataDir() / "kidney_fine.vtu");
  auto tumour = ReadGrid(DataDir() / "tumour.vtu");
  int near = 0;
  double longest = 0;
  for (const auto& [a, b] : SurfaceEdges(local))
  {
    double p[3], q[3], m[3], t[3];
    local->GetPoint(a, p);
    local->GetPoint(b, q);
    for (int k = 0; k < 3; ++k)
      m[k] = 0.5 * (p[k] + q[k]);
    double d2 = 1e300;
    for (vtkIdType j = 0; j < tumour->GetNumberOfPoints(); ++j)
    {
      tumour->GetPoint(j, t);
      d2 = std::min(d2, vtkMath::Distance2BetweenPoints(m, t));
    }
    if (d2 < 0.008 * 0.008)
    {
      ++near;
      longest = std::max(longest, std::sqrt(vtkMath::Distance2BetweenPoints(p, q)));
    }
  }
  EXPECT_GT(near, 500) << "too few surface edges near the tumour";
  EXPECT_LE(longest, 0.002 + 1e-12) << "a surface edge near the tumour is longer than 2 mm";
  EXPECT_NEAR(TetVolume(local), TetVolume(coarse), 1e-9 * TetVolume(coarse));
  EXPECT_LT(local->GetNumberOfPoints(), 0.7 * fine->GetNumberOfPoints());
}

TEST(Surface, RefineSplitsToTheSizeAndKeepsTheShape)
{
  // An ellipsoid refined to 1 mm near its +x pole, 4 mm elsewhere.
  auto s = hss::data::MakeEllipsoidSurface({ 0.02, 0.015, 0.01 }, 2);
  auto size = [](const hss::data::Vec3& p) { return p[0] > 0.012 ? 0.001 : 0.004; };
  auto measure = [](vtkPolyData* pd, double& area, double& volume)
  {
    area = volume = 0;
    auto it = vtk::TakeSmartPointer(pd->GetPolys()->NewIterator());
    for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell())
    {
      vtkIdType n;
      const vtkIdType* ids;
      it->GetCurrentCell(n, ids);
      double a[3], b[3], c[3], u[3], v[3], x[3];
      pd->GetPoint(ids[0], a);
      pd->GetPoint(ids[1], b);
      pd->GetPoint(ids[2], c);
      for (int k = 0; k < 3; ++k)
      {
        u[k] = b[k] - a[k];
        v[k] = c[k] - a[k];
      }
      vtkMath::Cross(u, v, x);
      area += 0.5 * vtkMath::Norm(x);
      volume += vtkMath::Dot(a, x) / 6.0; // divergence theorem, oriented triangles
    }
  };
  double a0, v0, a1, v1;
  measure(s, a0, v0);
  const vtkIdType before = s->GetNumberOfPoints();
  const vtkIdType added = hss::data::RefineSurface(s, size);
  measure(s, a1, v1);
  EXPECT_EQ(s->GetNumberOfPoints(), before + added);
  EXPECT_GT(added, 100);
  EXPECT_NEAR(a1, a0, 1e-12 * a0) << "the shape changed";
  EXPECT_NEAR(v1, v0, 1e-12 * std::fabs(v0)) << "the shape or the orientation changed";
  // Closed and manifold, and every edge within its size.
  std::map<std::pair<vtkIdType, vtkIdType>, int> uses;
  auto it = vtk::TakeSmartPointer(s->GetPolys()->NewIterator());
  for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell())
  {
    vtkIdType n;
    const vtkIdType* ids;
    it->GetCurrentCell(n, ids);
    ASSERT_EQ(n, 3);
    for (int k = 0; k < 3; ++k)
    {
      const vtkIdType p = std::min(ids[k], ids[(k + 1) % 3]),
                      q = std::max(ids[k], ids[(k + 1) % 3]);
      ++uses[{ p, q }];
      hss::data::Vec3 x, y, m;
      s->GetPoint(p, x.data());
      s->GetPoint(q, y.data());
      for (int j = 0; j < 3; ++j)
        m[j] = 0.5 * (x[j] + y[j]);
      EXPECT_LE(std::sqrt(vtkMath::Distance2BetweenPoints(x.data(), y.data())), size(m) + 1e-15);
    }
  }
  for (const auto& [e, n] : uses)
    ASSERT_EQ(n, 2) << "edge " << e.first << "-" << e.second << " is used " << n << " times";
}

// Cache: a second run makes nothing and touches nothing; a deleted or
// altered file is made again, byte for byte as before.
TEST(Generate, CacheReusesAndRepairs)
{
  const fs::path dir = WorkDir("cache");
  hss::data::Options o;
  o.OutDir = dir.string();
  o.Clinical = false;
  auto r1 = hss::data::Generate(o);
  ASSERT_TRUE(r1.Ok) << r1.Error;
  std::map<std::string, fs::file_time_type> times;
  std::map<std::string, std::string> bytes;
  for (const auto& f : fs::directory_iterator(dir))
  {
    times[f.path().filename().string()] = fs::last_write_time(f.path());
    bytes[f.path().filename().string()] = Bytes(f.path());
  }
  ASSERT_GT(times.size(), 300u);

  auto r2 = hss::data::Generate(o);
  ASSERT_TRUE(r2.Ok) << r2.Error;
  for (const auto& m : r2.Meshes)
  {
    EXPECT_TRUE(m.Cached) << m.Name;
  }
  for (const auto& kv : times)
  {
    EXPECT_EQ(fs::last_write_time(dir / kv.first), kv.second) << kv.first << " was rewritten";
  }

  fs::remove(dir / "D_004.vtu");
  {
    std::fstream f(dir / "C_000.vtu", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(-40, std::ios::end);
    f.put('\x7f');
  }
  auto r3 = hss::data::Generate(o);
  ASSERT_TRUE(r3.Ok) << r3.Error;
  int made = 0;
  for (const auto& m : r3.Meshes)
  {
    made += !m.Cached;
    if (!m.Cached)
    {
      EXPECT_TRUE(m.Name == "D_004" || m.Name == "C_000") << m.Name;
    }
  }
  EXPECT_EQ(made, 2);
  for (const auto& kv : bytes)
  {
    EXPECT_EQ(Bytes(dir / kv.first), kv.second) << kv.first;
  }
  EXPECT_EQ(fs::last_write_time(dir / "B_000.vtu"), times["B_000.vtu"]);
}

// Determinism: everything made again from nothing equals the fixture's files.
TEST(Generate, DeterministicFromScratch)
{
  const fs::path dir = WorkDir("fresh");
  hss::data::Options o;
  o.OutDir = dir.string();
  auto r = hss::data::Generate(o);
  ASSERT_TRUE(r.Ok) << r.Error;
  std::vector<std::string> files = { "manifest.json" };
  for (const auto& name : Manifest()["meshes"].getMemberNames())
  {
    files.push_back(Manifest()["meshes"][name]["file"].asString());
  }
  int compared = 0;
  for (const auto& name : files)
  {
    ASSERT_TRUE(fs::exists(dir / name)) << name;
    EXPECT_TRUE(Bytes(DataDir() / name) == Bytes(dir / name)) << name << " differs";
    ++compared;
  }
  EXPECT_EQ(compared, static_cast<int>(Manifest()["meshes"].size()) + 1);
  fs::remove_all(dir);
}

TEST(Generate, BadInputIsAnError)
{
  hss::data::Options o;
  o.OutDir = WorkDir("bad").string();
  o.CGALData = "/nonexistent/data.tar.gz";
  auto r = hss::data::Generate(o);
  EXPECT_FALSE(r.Ok);
  EXPECT_NE(r.Error.find("libcgal-demo"), std::string::npos) << r.Error;

  o.LabelImage = "/nonexistent/liver.inr.gz";
  r = hss::data::Generate(o);
  EXPECT_FALSE(r.Ok);
  EXPECT_NE(r.Error.find("/nonexistent/liver.inr.gz does not exist"), std::string::npos) << r.Error;

  hss::data::Options none;
  EXPECT_FALSE(hss::data::Generate(none).Ok);
}
