// vtkHSSTetGenMesher: a closed sphere gives positive, non-degenerate tets
// filling the sphere; open, non-manifold, non-triangle, NaN and
// self-intersecting surfaces give errors naming the problem; a TetGen crash
// is contained; the output is deterministic.
#include "hssMeshingTestUtil.h"
#include "vtkHSSTetGenMesher.h"
#include "vtkHSSTetQuality.h"
#include <gtest/gtest.h>

#include "vtkAppendPolyData.h"
#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkCellTypes.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkIdList.h"
#include "vtkMassProperties.h"
#include "vtkMath.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSphereSource.h"
#include "vtkTriangleFilter.h"
#include "vtkUnstructuredGrid.h"

#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <string>

namespace
{
using hss::meshing::test::Errors;

vtkSmartPointer<vtkPolyData> Sphere(double cx, double radius, int res)
{
  vtkNew<vtkSphereSource> s;
  s->SetCenter(cx, 0.0, 0.0);
  s->SetRadius(radius);
  s->SetThetaResolution(res);
  s->SetPhiResolution(res);
  vtkNew<vtkTriangleFilter> tri;
  tri->SetInputConnection(s->GetOutputPort());
  tri->Update();
  return tri->GetOutput();
}

/// A copy of `in` without its first polygon, with an extra polygon, or both.
vtkSmartPointer<vtkPolyData> Edit(
  vtkPolyData* in, bool dropFirst, const vtkIdType* extra, vtkIdType nExtra)
{
  auto out = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPoints> pts;
  pts->DeepCopy(in->GetPoints());
  out->SetPoints(pts);
  vtkNew<vtkCellArray> polys;
  auto it = vtk::TakeSmartPointer(in->GetPolys()->NewIterator());
  for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell())
  {
    if (dropFirst && it->GetCurrentCellId() == 0)
    {
      continue;
    }
    polys->InsertNextCell(it->GetCurrentCell());
  }
  if (extra)
  {
    polys->InsertNextCell(nExtra, extra);
  }
  out->SetPolys(polys);
  return out;
}

/// Runs the mesher on `surface` expecting an error that names `expect`.
bool ExpectError(vtkHSSTetGenMesher* m, vtkPolyData* surface, const std::string& expect)
{
  Errors e(m);
  m->SetInputData(surface);
  m->Update();
  const std::string msg = m->GetErrorMessage();
  std::cout << "expected failure: " << msg << "\n";
  if (!e.Any() || msg.find(expect) == std::string::npos ||
    e.Message().find(expect) == std::string::npos)
  {
    std::cerr << "no error naming \"" << expect << "\" (got \"" << msg << "\")\n";
    return false;
  }
  if (m->GetOutput()->GetNumberOfCells() != 0)
  {
    std::cerr << "output not empty after an error\n";
    return false;
  }
  return true;
}
}

TEST(TetGenMesher, SphereAndBadSurfaces)
{
  vtkSmartPointer<vtkPolyData> sphere = Sphere(0.0, 1.0, 16);

  // 1. Closed sphere.
  vtkNew<vtkHSSTetGenMesher> mesher;
  Errors e(mesher);
  mesher->SetInputData(sphere);
  mesher->SetRadiusEdgeRatio(1.5);
  mesher->SetTargetEdgeLength(0.3);
  mesher->Update();
  ASSERT_TRUE(!e.Any());
  ASSERT_TRUE(std::string(mesher->GetErrorMessage()).empty());
  std::cout << "switches " << mesher->GetSwitches() << "\n";
  ASSERT_TRUE(std::string(mesher->GetSwitches()).find("pzq1.5a") == 0);
  ASSERT_TRUE(
    std::fabs(mesher->GetEffectiveMaxTetVolume() - 0.027 / (6.0 * std::sqrt(2.0))) < 1e-15);
  vtkUnstructuredGrid* grid = mesher->GetOutput();
  const vtkIdType nt = grid->GetNumberOfCells();
  std::cout << grid->GetNumberOfPoints() << " points, " << nt << " tets\n";
  ASSERT_TRUE(nt > 0);
  vtkNew<vtkCellTypes> types;
  grid->GetCellTypes(types);
  ASSERT_TRUE(types->GetNumberOfTypes() == 1 && types->GetCellType(0) == VTK_TETRA);

  vtkNew<vtkHSSTetQuality> quality;
  ASSERT_TRUE(quality->Compute(grid));
  std::cout << "dihedral " << quality->GetMinDihedralDeg() << " .. " << quality->GetMaxDihedralDeg()
            << "\n";
  ASSERT_TRUE(quality->GetNumberOfTets() == nt);
  ASSERT_TRUE(quality->GetInverted() == 0);
  ASSERT_TRUE(quality->GetDegenerate() == 0);
  ASSERT_TRUE(quality->GetMinVolume() > 0.0);
  ASSERT_TRUE(quality->GetMinDihedralDeg() > 1.0 && quality->GetMaxDihedralDeg() < 179.0);
  // The volume bound holds for every tet.
  {
    double vmax = 0.0;
    for (vtkIdType c = 0; c < nt; ++c)
    {
      vtkNew<vtkIdList> ids;
      grid->GetCellPoints(c, ids);
      double p[4][3];
      for (int k = 0; k < 4; ++k)
      {
        grid->GetPoint(ids->GetId(k), p[k]);
      }
      vmax = std::max(vmax, hss::meshing::SignedTetVolume(p[0], p[1], p[2], p[3]));
    }
    ASSERT_TRUE(vmax <= mesher->GetEffectiveMaxTetVolume() * (1.0 + 1e-9));
  }
  // The tets fill the surface exactly: same bounds, same volume.
  double sb[6], gb[6];
  sphere->GetBounds(sb);
  grid->GetBounds(gb);
  for (int i = 0; i < 6; ++i)
  {
    ASSERT_TRUE(std::fabs(sb[i] - gb[i]) < 1e-9);
  }
  vtkNew<vtkMassProperties> mass;
  mass->SetInputData(sphere);
  mass->Update();
  ASSERT_TRUE(
    std::fabs(quality->GetTotalVolume() - mass->GetVolume()) < 1e-9 * mass->GetVolume() + 1e-12);
  // Boundary points are flagged; the sphere's own points are all on it.
  vtkDataArray* boundary = grid->GetPointData()->GetArray("Boundary");
  ASSERT_TRUE(boundary != nullptr);
  vtkIdType nb = 0;
  for (vtkIdType i = 0; i < grid->GetNumberOfPoints(); ++i)
  {
    nb += boundary->GetTuple1(i) != 0.0 ? 1 : 0;
  }
  ASSERT_TRUE(nb >= sphere->GetNumberOfPoints() && nb < grid->GetNumberOfPoints());

  // 2. Deterministic, in or out of a child process.
  {
    vtkNew<vtkHSSTetGenMesher> again;
    again->SetInputData(sphere);
    again->SetRadiusEdgeRatio(1.5);
    again->SetTargetEdgeLength(0.3);
    again->UseSubprocessOff();
    again->Update();
    vtkUnstructuredGrid* g2 = again->GetOutput();
    ASSERT_TRUE(g2->GetNumberOfPoints() == grid->GetNumberOfPoints());
    ASSERT_TRUE(g2->GetNumberOfCells() == nt);
    for (vtkIdType i = 0; i < g2->GetNumberOfPoints(); ++i)
    {
      double a[3], b[3];
      grid->GetPoint(i, a);
      g2->GetPoint(i, b);
      ASSERT_TRUE(a[0] == b[0] && a[1] == b[1] && a[2] == b[2]);
    }
    for (vtkIdType c = 0; c < nt; ++c)
    {
      vtkNew<vtkIdList> a, b;
      grid->GetCellPoints(c, a);
      g2->GetCellPoints(c, b);
      for (int k = 0; k < 4; ++k)
      {
        ASSERT_TRUE(a->GetId(k) == b->GetId(k));
      }
    }
  }

  // 3. Open surface: one triangle removed, three boundary edges.
  {
    vtkNew<vtkHSSTetGenMesher> m;
    ASSERT_TRUE(ExpectError(m, Edit(sphere, true, nullptr, 0), "open surface: 3 boundary edges"));
    ASSERT_TRUE(m->GetNumberOfBoundaryEdges() == 3);
  }
  // 4. Non-manifold: a fin triangle on an edge of the sphere.
  {
    vtkIdType tri[3];
    vtkNew<vtkIdList> first;
    sphere->GetCellPoints(0, first);
    tri[0] = first->GetId(0);
    tri[1] = first->GetId(1);
    vtkNew<vtkPoints> pts;
    pts->DeepCopy(sphere->GetPoints());
    tri[2] = pts->InsertNextPoint(3.0, 3.0, 3.0);
    vtkSmartPointer<vtkPolyData> fin = Edit(sphere, false, tri, 3);
    fin->SetPoints(pts);
    vtkNew<vtkHSSTetGenMesher> m;
    ASSERT_TRUE(ExpectError(m, fin, "non-manifold surface: 1 non-manifold edges"));
    ASSERT_TRUE(m->GetNumberOfNonManifoldEdges() == 1);
  }
  // 5. Not triangles only.
  {
    vtkNew<vtkPolyData> square;
    vtkNew<vtkPoints> pts;
    pts->InsertNextPoint(0, 0, 0);
    pts->InsertNextPoint(1, 0, 0);
    pts->InsertNextPoint(1, 1, 0);
    pts->InsertNextPoint(0, 1, 0);
    square->SetPoints(pts);
    vtkNew<vtkCellArray> polys;
    const vtkIdType q[4] = { 0, 1, 2, 3 };
    polys->InsertNextCell(4, q);
    square->SetPolys(polys);
    vtkNew<vtkHSSTetGenMesher> m;
    ASSERT_TRUE(ExpectError(m, square, "not triangles only"));
  }
  // 6. NaN coordinates.
  {
    vtkSmartPointer<vtkPolyData> bad = Edit(sphere, false, nullptr, 0);
    bad->GetPoints()->SetPoint(5, std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0);
    vtkNew<vtkHSSTetGenMesher> m;
    ASSERT_TRUE(ExpectError(m, bad, "NaN or infinite"));
  }
  // 7. Empty input.
  {
    vtkNew<vtkPolyData> empty;
    vtkNew<vtkHSSTetGenMesher> m;
    ASSERT_TRUE(ExpectError(m, empty, "empty input"));
  }
  // 8. Self-intersecting: two overlapping closed spheres in one polydata.
  vtkNew<vtkAppendPolyData> two;
  two->AddInputData(Sphere(0.0, 1.0, 12));
  two->AddInputData(Sphere(0.8, 1.0, 12));
  two->Update();
  {
    vtkNew<vtkHSSTetGenMesher> m;
    ASSERT_TRUE(ExpectError(m, two->GetOutput(), "self-intersecting surface"));
    ASSERT_TRUE(m->GetNumberOfIntersectingFaces() > 0);
  }
  // 9. The same without the check: TetGen itself fails (it may crash), in
  //    the child process; this process goes on.
  {
    vtkNew<vtkHSSTetGenMesher> m;
    m->CheckSelfIntersectionsOff();
    ASSERT_TRUE(ExpectError(m, two->GetOutput(), "TetGen"));
  }
  // 10. A quality bound below 1 is refused before TetGen runs.
  {
    vtkNew<vtkHSSTetGenMesher> m;
    m->SetRadiusEdgeRatio(0.5);
    ASSERT_TRUE(ExpectError(m, sphere, "RadiusEdgeRatio"));
  }
  // 11. The first filter still works after all that.
  mesher->SetTargetEdgeLength(0.0);
  mesher->SetMaxTetVolume(0.05);
  mesher->SetExtraSwitches("O7/7");
  mesher->Update();
  ASSERT_TRUE(!e.Any());
  ASSERT_TRUE(std::string(mesher->GetSwitches()) == "pzq1.5a0.05O7/7Q");
  ASSERT_TRUE(mesher->GetOutput()->GetNumberOfCells() > 0);

  // 12. The child process is the helper executable, started by posix_spawn
  //     (exec, not a fork of this process): stand-ins set by
  //     HSS_TETGEN_HELPER that crash, exit or hang are contained and named,
  //     with the last line they printed; the stand-in really ran (it wrote
  //     the request's first bytes, the magic "HSSTGRQ2", to a file).
  {
    const std::string dir = std::string(HSS_MESHING_TEST_DIR) + "/TestHSSTetGenMesher_";
    struct Helper
    {
      const char* Name;
      const char* Script;
      const char* Expect;
    };
    const Helper helpers[] = {
      { "crash.sh", "echo segfaulting now\nkill -SEGV $$\n",
        "TetGen crashed with signal 11 (Segmentation fault) on this surface (TetGen's last "
        "message: \"segfaulting now\")" },
      { "exit.sh", "echo giving up >&2\nexit 3\n",
        "TetGen exited with status 3 on this surface (TetGen's last message: \"giving up\")" },
      { "hang.sh", "exec sleep 30\n", "TetGen did not finish within 0.5" },
      { "short.sh", "printf abc >&3\n",
        "the TetGen process returned an incomplete result (3 bytes)" },
    };
    for (const Helper& h : helpers)
    {
      const std::string path = dir + h.Name, seen = path + ".request";
      std::remove(seen.c_str());
      {
        std::ofstream f(path);
        f << "#!/bin/sh\nhead -c 8 > '" << seen << "'\n" << h.Script;
      }
      ASSERT_TRUE(::chmod(path.c_str(), 0755) == 0);
      ASSERT_TRUE(::setenv("HSS_TETGEN_HELPER", path.c_str(), 1) == 0);
      vtkNew<vtkHSSTetGenMesher> m;
      m->SetTimeLimit(0.5);
      ASSERT_TRUE(ExpectError(m, sphere, h.Expect));
      std::ifstream f(seen);
      std::string magic;
      f >> magic;
      ASSERT_TRUE(magic == "HSSTGRQ2");
    }
    ASSERT_TRUE(::unsetenv("HSS_TETGEN_HELPER") == 0);
    vtkNew<vtkHSSTetGenMesher> m; // the real helper again
    m->SetInputData(sphere);
    Errors e(m);
    m->Update();
    ASSERT_TRUE(!e.Any() && m->GetOutput()->GetNumberOfCells() > 0);
  }
}

// A sizing array makes the mesh fine where it asks: a unit sphere asking
// 0.08 near x = +1 and 0.5 elsewhere gets its shortest edges there (the
// tets within 0.3 of that pole average under half the edge of those within
// 0.3 of the other), through the helper process as in this process; bad
// arrays are refused by name and leave no output.
TEST(TetGenMesher, SizingArrayRefinesWhereItAsks)
{
  vtkSmartPointer<vtkPolyData> sphere = Sphere(0.0, 1.0, 16);
  vtkNew<vtkDoubleArray> sizes;
  sizes->SetName("Sizes");
  sizes->SetNumberOfTuples(sphere->GetNumberOfPoints());
  for (vtkIdType i = 0; i < sphere->GetNumberOfPoints(); ++i)
  {
    double p[3];
    sphere->GetPoint(i, p);
    sizes->SetValue(i, p[0] > 0.7 ? 0.08 : 0.5);
  }
  sphere->GetPointData()->AddArray(sizes);
  auto meanEdgeNear = [](vtkUnstructuredGrid* g, double x)
  {
    double sum = 0;
    int n = 0;
    for (vtkIdType c = 0; c < g->GetNumberOfCells(); ++c)
    {
      vtkNew<vtkIdList> ids;
      g->GetCellPoints(c, ids);
      double p[4][3], centre[3] = { 0, 0, 0 };
      for (int k = 0; k < 4; ++k)
      {
        g->GetPoint(ids->GetId(k), p[k]);
        for (int j = 0; j < 3; ++j)
          centre[j] += 0.25 * p[k][j];
      }
      const double pole[3] = { x, 0, 0 };
      if (vtkMath::Distance2BetweenPoints(centre, pole) > 0.09)
        continue;
      for (int a = 0; a < 4; ++a)
        for (int b = a + 1; b < 4; ++b)
        {
          sum += std::sqrt(vtkMath::Distance2BetweenPoints(p[a], p[b]));
          ++n;
        }
    }
    return n ? sum / n : 0.0;
  };
  for (bool child : { true, false })
  {
    vtkNew<vtkHSSTetGenMesher> mesher;
    Errors e(mesher);
    mesher->SetInputData(sphere);
    mesher->SetRadiusEdgeRatio(1.5);
    mesher->SetSizingArrayName("Sizes");
    mesher->SetUseSubprocess(child);
    mesher->Update();
    ASSERT_FALSE(e.Any()) << mesher->GetErrorMessage();
    EXPECT_NE(std::string(mesher->GetSwitches()).find('m'), std::string::npos);
    vtkUnstructuredGrid* g = mesher->GetOutput();
    const double fine = meanEdgeNear(g, 0.9), coarse = meanEdgeNear(g, -0.9);
    std::cout << (child ? "helper" : "in process") << ": " << g->GetNumberOfCells()
              << " tets, mean edge " << fine << " near +x, " << coarse << " near -x\n";
    ASSERT_GT(fine, 0.0);
    EXPECT_LT(fine, 0.5 * coarse);
  }
  // Bad sizing: missing, three components, zero, NaN.
  vtkNew<vtkDoubleArray> vec;
  vec->SetName("Vec");
  vec->SetNumberOfComponents(3);
  vec->SetNumberOfTuples(sphere->GetNumberOfPoints());
  vec->Fill(0.1);
  sphere->GetPointData()->AddArray(vec);
  const double bad[2] = { 0.0, std::numeric_limits<double>::quiet_NaN() };
  for (int c = 0; c < 4; ++c)
  {
    vtkNew<vtkHSSTetGenMesher> mesher;
    Errors e(mesher);
    mesher->SetInputData(sphere);
    std::string name = c == 0 ? "Missing" : c == 1 ? "Vec" : "Sizes";
    if (c >= 2)
      sizes->SetValue(3, bad[c - 2]);
    mesher->SetSizingArrayName(name.c_str());
    mesher->Update();
    EXPECT_TRUE(e.Any()) << name;
    const std::string why = mesher->GetErrorMessage();
    EXPECT_NE(why.find("sizing array '" + name + "'"), std::string::npos) << why;
    EXPECT_EQ(mesher->GetOutput()->GetNumberOfCells(), 0);
  }
}
