// vtkHSSTissueCut and the blade path parser: the filter's output against
// the kernel's invariants computed here from the output grid alone (every
// cell a positive VTK_TETRA, volume kept, ids mapping back), and bad input
// refused with the input passed through unchanged.
#include "hssBladePath.h"
#include "vtkHSSTissueCut.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkHexahedron.h>
#include <vtkIdTypeArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkTetra.h>
#include <vtkUnstructuredGrid.h>

#include <gtest/gtest.h>

#include <cmath>

namespace
{
// Unit cube of 5 tets (a classic decomposition), positive orientation.
vtkNew<vtkUnstructuredGrid> Cube()
{
  vtkNew<vtkUnstructuredGrid> g;
  vtkNew<vtkPoints> p;
  for (int i = 0; i < 8; ++i)
  {
    p->InsertNextPoint(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  }
  g->SetPoints(p);
  const vtkIdType tets[5][4] = { { 0, 1, 2, 4 }, { 1, 3, 2, 7 }, { 1, 2, 4, 7 }, { 2, 4, 7, 6 },
    { 1, 4, 5, 7 } };
  for (auto t : tets)
  {
    double a[3], b[3], c[3], d[3];
    p->GetPoint(t[0], a);
    p->GetPoint(t[1], b);
    p->GetPoint(t[2], c);
    p->GetPoint(t[3], d);
    vtkIdType v[4] = { t[0], t[1], t[2], t[3] };
    if (vtkTetra::ComputeVolume(a, b, c, d) < 0)
    {
      std::swap(v[2], v[3]);
    }
    g->InsertNextCell(VTK_TETRA, 4, v);
  }
  return g;
}

vtkNew<vtkPolyData> Path(double x, int steps)
{
  vtkNew<vtkPolyData> pd;
  vtkNew<vtkPoints> p;
  vtkNew<vtkCellArray> lines;
  for (int s = 0; s <= steps; ++s)
  {
    const double z = 1.3 - 1.6 * s / steps;
    const vtkIdType ids[2] = { p->InsertNextPoint(x, -0.2, z),
      p->InsertNextPoint(x + 0.05, 1.2, z) };
    lines->InsertNextCell(2, ids);
  }
  pd->SetPoints(p);
  pd->SetLines(lines);
  return pd;
}

double Field(vtkUnstructuredGrid* g, const char* name)
{
  vtkDataArray* a = g->GetFieldData()->GetArray(name);
  return a ? a->GetTuple1(0) : std::nan("");
}

double Volume(vtkUnstructuredGrid* g, double* minV)
{
  double v = 0;
  *minV = 1e300;
  for (vtkIdType c = 0; c < g->GetNumberOfCells(); ++c)
  {
    EXPECT_EQ(g->GetCellType(c), VTK_TETRA);
    vtkIdType n;
    const vtkIdType* ids;
    g->GetCellPoints(c, n, ids);
    double a[3], b[3], cc[3], d[3];
    g->GetPoint(ids[0], a);
    g->GetPoint(ids[1], b);
    g->GetPoint(ids[2], cc);
    g->GetPoint(ids[3], d);
    const double vol = vtkTetra::ComputeVolume(a, b, cc, d);
    *minV = std::min(*minV, vol);
    v += vol;
  }
  return v;
}
} // namespace

TEST(TissueCutFilter, SplitKeepsVolumeAndMapsBack)
{
  auto cube = Cube();
  auto path = Path(0.4, 12);
  vtkNew<vtkHSSTissueCut> cut;
  cut->SetInputData(0, cube);
  cut->SetInputData(1, path);
  cut->Update();
  vtkUnstructuredGrid* out = cut->GetOutput();
  ASSERT_STREQ(cut->GetLastError(), "");
  double minV = 0;
  EXPECT_NEAR(Volume(out, &minV), 1.0, 1e-12);
  EXPECT_GT(minV, 0.0);
  EXPECT_GT(out->GetNumberOfCells(), 5);
  EXPECT_EQ(Field(out, "TetsBefore"), 5);
  EXPECT_EQ(Field(out, "TetsAfter"), out->GetNumberOfCells());
  EXPECT_EQ(Field(out, "PointsAfter"), out->GetNumberOfPoints());
  EXPECT_NEAR(Field(out, "VolumeAfter"), 1.0, 1e-12);
  EXPECT_GT(Field(out, "TetsSplit"), 0);
  auto* oc = vtkIdTypeArray::SafeDownCast(out->GetCellData()->GetArray("OriginalCellId"));
  auto* op = vtkIdTypeArray::SafeDownCast(out->GetPointData()->GetArray("OriginalPointId"));
  ASSERT_TRUE(oc && op);
  // Each output tet lies inside the input tet it names: the centroid's
  // barycentric coordinates there are all >= 0.
  for (vtkIdType c = 0; c < out->GetNumberOfCells(); ++c)
  {
    double centre[3] = { 0, 0, 0 }, p[3];
    vtkIdType n;
    const vtkIdType* ids;
    out->GetCellPoints(c, n, ids);
    for (int k = 0; k < 4; ++k)
    {
      out->GetPoint(ids[k], p);
      for (int j = 0; j < 3; ++j)
        centre[j] += 0.25 * p[j];
    }
    vtkTetra* parent = vtkTetra::SafeDownCast(cube->GetCell(oc->GetValue(c)));
    double pc[3], w[4], dist;
    int sub;
    ASSERT_EQ(parent->EvaluatePosition(centre, nullptr, sub, pc, dist, w), 1) << "cell " << c;
  }
  ASSERT_TRUE(out->GetCellData()->GetArray("CutFaces"));
  ASSERT_EQ(out->GetFieldData()->GetArray("CutStepMs")->GetNumberOfTuples(), 12);
}

TEST(TissueCutFilter, RemoveDeletesAndBadInputPassesThrough)
{
  auto cube = Cube();
  vtkNew<vtkHSSTissueCut> cut;
  cut->SetInputData(0, cube);
  cut->SetInputData(1, Path(0.4, 4));
  cut->SetModeToRemove();
  cut->Update();
  ASSERT_STREQ(cut->GetLastError(), "");
  EXPECT_EQ(cut->GetOutput()->GetNumberOfCells() + Field(cut->GetOutput(), "TetsRemoved"), 5);
  EXPECT_GT(Field(cut->GetOutput(), "TetsRemoved"), 0);

  cut->GlobalWarningDisplayOff();
  auto nan = Path(0.4, 4);
  nan->GetPoints()->SetPoint(3, std::nan(""), 0, 0);
  cut->SetInputData(1, nan);
  cut->Update();
  EXPECT_NE(std::string(cut->GetLastError()).find("NaN"), std::string::npos);
  EXPECT_EQ(cut->GetOutput()->GetNumberOfCells(), 5);

  vtkNew<vtkUnstructuredGrid> hex;
  hex->DeepCopy(cube);
  const vtkIdType h[8] = { 0, 1, 3, 2, 4, 5, 7, 6 };
  hex->InsertNextCell(VTK_HEXAHEDRON, 8, h);
  cut->SetInputData(0, hex);
  cut->SetInputData(1, Path(0.4, 4));
  cut->Update();
  EXPECT_NE(std::string(cut->GetLastError()).find("tetra"), std::string::npos)
    << cut->GetLastError();
  EXPECT_EQ(cut->GetOutput()->GetNumberOfCells(), 6);

  vtkNew<vtkUnstructuredGrid> inverted;
  inverted->DeepCopy(cube);
  vtkIdType v[4] = { 0, 2, 1, 4 };
  inverted->InsertNextCell(VTK_TETRA, 4, v);
  cut->SetInputData(0, inverted);
  cut->Update();
  EXPECT_NE(std::string(cut->GetLastError()).find("inverted"), std::string::npos);
  cut->GlobalWarningDisplayOn();
}

TEST(BladePath, ParsesAndNamesEveryProblem)
{
  std::vector<hss::cut::BladeSample> path;
  std::string err;
  ASSERT_TRUE(hss::cut::ParseBladeCsv(
    "t,x0,y0,z0,x1,y1,z1\n0,0,0,0,1,0,0\n0.001, 0,0,1e-3, 1,0,1e-3\n", path, &err))
    << err;
  ASSERT_EQ(path.size(), 2u);
  EXPECT_DOUBLE_EQ(path[1].Edge.A.z, 1e-3);
  EXPECT_DOUBLE_EQ(path[1].Time, 0.001);
  const std::pair<const char*, const char*> bad[] = {
    { "", "no header" },
    { "t,x,y,z\n0,0,0,0\n", "header" },
    { "t,x0,y0,z0,x1,y1,z1\n0,0,0,0,1,0,0\n", "at least two rows" },
    { "t,x0,y0,z0,x1,y1,z1\n0,0,0,0,1,0,0\n1,0,0,0,1,0\n", "7 fields" },
    { "t,x0,y0,z0,x1,y1,z1\n0,0,0,0,1,0,0\n1,0,0,0,1,0,0,5\n", "7 fields" },
    { "t,x0,y0,z0,x1,y1,z1\n0,0,0,0,1,0,0\n1,nan,0,0,1,0,0\n", "not a finite number" },
    { "t,x0,y0,z0,x1,y1,z1\n0,0,0,0,1,0,0\n1,0,0,0,1e999,0,0\n", "not a finite number" },
    { "t,x0,y0,z0,x1,y1,z1\n0,0,0,0,1,0,0\n1,0,0,0,1,0,0x\n", "not a finite number" },
    { "t,x0,y0,z0,x1,y1,z1\n0,0,0,0,1,0,0\n0,0,0,1,1,0,1\n", "time does not increase" },
    { "t,x0,y0,z0,x1,y1,z1\n0,0,0,0,1,0,0\n1,2,2,2,2,2,2\n", "zero length" },
  };
  for (const auto& [text, what] : bad)
  {
    path.assign(1, {});
    EXPECT_FALSE(hss::cut::ParseBladeCsv(text, path, &err)) << text;
    EXPECT_NE(err.find(what), std::string::npos) << text << " -> " << err;
    EXPECT_TRUE(path.empty());
  }
}
