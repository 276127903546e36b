// vtkHSSCollisionResponse on small grids built in code: a block fixed at its
// base, a cube tool driven into it through its input grid.
#include "vtkHSSCollisionResponse.h"

#include "hssTestMeshes.h"

#include "vtkCellArray.h"
#include "vtkCellType.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkExecutive.h"
#include "vtkFieldData.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkTestErrorObserver.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGrid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace
{
vtkSmartPointer<vtkUnstructuredGrid> Grid(const hss::test::TetMesh& m, bool fixBase)
{
  auto g = vtkSmartPointer<vtkUnstructuredGrid>::New();
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  for (std::int64_t i = 0; i < m.NumberOfPoints(); ++i)
    pts->InsertNextPoint(&m.Points[3 * i]);
  g->SetPoints(pts);
  for (std::int64_t t = 0; t < m.NumberOfTets(); ++t)
  {
    vtkIdType ids[4];
    for (int k = 0; k < 4; ++k)
      ids[k] = m.Tets[4 * t + k];
    g->InsertNextCell(VTK_TETRA, 4, ids);
  }
  if (fixBase)
  {
    vtkNew<vtkUnsignedCharArray> fixed;
    fixed->SetName("Fixed");
    for (std::int64_t i = 0; i < m.NumberOfPoints(); ++i)
      fixed->InsertNextValue(m.Points[3 * i + 2] == 0.0 ? 1 : 0);
    g->GetPointData()->AddArray(fixed);
  }
  return g;
}

void Translate(vtkUnstructuredGrid* g, const hss::test::TetMesh& m, double dz)
{
  for (std::int64_t i = 0; i < m.NumberOfPoints(); ++i)
    g->GetPoints()->SetPoint(i, m.Points[3 * i], m.Points[3 * i + 1], m.Points[3 * i + 2] + dz);
  g->GetPoints()->Modified();
  g->Modified();
}

double Norm(const double v[3])
{
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}
} // namespace

TEST(CollisionResponse, ToolPushesOrgan)
{
  for (const char* deformation : { "penalty", "contact", "spring" })
  {
    const auto organMesh = hss::test::CubeOfTets(4, 0.005); // 2 cm block, base at z = 0
    const auto toolMesh = hss::test::CubeOfTets(1, 0.004, 0.008, 0.008, 0.0205);
    auto organ = Grid(organMesh, true);
    auto tool = Grid(toolMesh, false);
    vtkNew<vtkHSSCollisionResponse> f;
    f->SetInputData(0, organ);
    f->SetToolData(tool);
    f->SetDeformation(deformation);
    f->SetFeedback("spring");
    f->SetTimeStep(0.001);
    f->SetNumberOfSteps(5);
    f->SetForceThreshold(2.0);
    double feltMax = 0, deviceMax = 0, forceSum = 0, dispMax = 0;
    int contactUpdates = 0;
    for (int u = 0; u < 40; ++u)
    {
      Translate(tool, toolMesh, -0.0001 * u); // 0.1 mm per update, down into the block
      f->Update();
      vtkMultiBlockDataSet* out = f->GetOutput();
      ASSERT_EQ(out->GetNumberOfBlocks(), 2u);
      auto* g = vtkUnstructuredGrid::SafeDownCast(out->GetBlock(0));
      ASSERT_NE(g, nullptr);
      ASSERT_EQ(g->GetNumberOfPoints(), organ->GetNumberOfPoints());
      vtkDataArray* disp = g->GetPointData()->GetArray("Displacement");
      vtkDataArray* force = g->GetPointData()->GetArray("ContactForce");
      ASSERT_NE(disp, nullptr);
      ASSERT_NE(force, nullptr);
      for (vtkIdType p = 0; p < g->GetNumberOfPoints(); ++p)
      {
        double d[3], fc[3];
        disp->GetTuple(p, d);
        force->GetTuple(p, fc);
        ASSERT_TRUE(std::isfinite(Norm(d)) && std::isfinite(Norm(fc)));
        dispMax = std::max(dispMax, Norm(d));
        forceSum += Norm(fc);
        if (organMesh.Points[3 * p + 2] == 0.0)
          ASSERT_EQ(Norm(d), 0.0) << "a fixed vertex moved";
      }
      vtkDataArray* fb = out->GetFieldData()->GetArray("FeedbackForce");
      vtkDataArray* dev = out->GetFieldData()->GetArray("DeviceForce");
      ASSERT_NE(fb, nullptr);
      ASSERT_NE(dev, nullptr);
      double fv[3], dv[3];
      fb->GetTuple(0, fv);
      dev->GetTuple(0, dv);
      EXPECT_DOUBLE_EQ(fv[2], f->GetFeedbackForce()[2]);
      // The contact solve's report: converged (the default 100 sweeps), and
      // its residual is the penetration it left.
      vtkDataArray* conv = out->GetFieldData()->GetArray("ContactConverged");
      vtkDataArray* res = out->GetFieldData()->GetArray("ContactResidual");
      vtkDataArray* pen = out->GetFieldData()->GetArray("PenetrationAfter");
      ASSERT_TRUE(conv && res && pen && out->GetFieldData()->GetArray("ContactIterations"));
      EXPECT_EQ(conv->GetTuple1(0), 1.0);
      if (std::string(deformation) == "contact" && f->GetNumberOfContacts() > 0)
      {
        EXPECT_NEAR(res->GetTuple1(0), pen->GetTuple1(0), 1e-15);
      }
      feltMax = std::max(feltMax, Norm(fv));
      deviceMax = std::max(deviceMax, Norm(dv));
      contactUpdates += f->GetNumberOfContacts() > 0;
      // The tool block is where the simulation put it: the input's place.
      auto* t = vtkUnstructuredGrid::SafeDownCast(out->GetBlock(1));
      ASSERT_NE(t, nullptr);
      double tp[3], ip[3];
      t->GetPoint(0, tp);
      tool->GetPoint(0, ip);
      EXPECT_NEAR(tp[2], ip[2], 1e-12);
    }
    EXPECT_GT(contactUpdates, 10) << deformation;
    EXPECT_GT(dispMax, 1e-4) << deformation << ": the organ did not deform";
    EXPECT_LT(dispMax, 0.02) << deformation;
    EXPECT_GT(forceSum, 0.0) << deformation << ": no contact force";
    EXPECT_GT(feltMax, 0.0) << deformation << ": no feedback force";
    EXPECT_LE(deviceMax, 2.0) << deformation;
    EXPECT_NEAR(f->GetSimulationTime(), 40 * 5 * 0.001, 1e-12);
    // A settings change rebuilds from rest.
    f->SetTissueStiffness(5000);
    f->SetNumberOfSteps(1);
    Translate(tool, toolMesh, 0.01);
    f->Update();
    EXPECT_NEAR(f->GetSimulationTime(), 0.001, 1e-12) << deformation;
  }
}

TEST(CollisionResponse, AnotherMeshOfTheSameSizeStartsAfresh)
{
  // Organ A, then organ B: as many points and cells, its points 5 cm over
  // (another grid object); then A again with its tets rewritten in place
  // (the same object, new cells). Each time the simulation starts from the
  // new input's rest (time of one update) and puts the organ where it is.
  const auto meshA = hss::test::CubeOfTets(3, 0.005);
  auto meshB = meshA;
  for (size_t i = 0; i < meshB.Points.size(); i += 3)
    meshB.Points[i] += 0.05;
  const auto toolMesh = hss::test::CubeOfTets(1, 0.004, 0.2, 0.2, 0.2); // far away
  auto a = Grid(meshA, true), b = Grid(meshB, true), tool = Grid(toolMesh, false);
  vtkNew<vtkHSSCollisionResponse> f;
  f->SetToolData(tool);
  f->SetTimeStep(0.001);
  f->SetNumberOfSteps(3);
  auto firstPointX = [&]()
  {
    auto* g = vtkUnstructuredGrid::SafeDownCast(f->GetOutput()->GetBlock(0));
    double p[3];
    g->GetPoint(0, p);
    return p[0];
  };
  f->SetInputData(0, a);
  for (int u = 0; u < 4; ++u)
  {
    tool->Modified();
    f->Update();
  }
  EXPECT_NEAR(f->GetSimulationTime(), 4 * 3 * 0.001, 1e-12);
  EXPECT_NEAR(firstPointX(), meshA.Points[0], 1e-6);
  // A new grid of the same tool tets (a pipeline moving the tool) keeps it.
  f->SetToolData(Grid(toolMesh, false));
  f->Update();
  EXPECT_NEAR(f->GetSimulationTime(), 5 * 3 * 0.001, 1e-12) << "a moved tool restarted it";
  f->SetInputData(0, b);
  f->Update();
  EXPECT_NEAR(f->GetSimulationTime(), 3 * 0.001, 1e-12) << "B kept A's simulation";
  EXPECT_NEAR(firstPointX(), meshB.Points[0], 1e-6);
  // A again, its cells replaced by the same tets with their first two
  // corners swapped and the last two (same volume sign, new cell array).
  f->SetInputData(0, a);
  f->Update();
  vtkNew<vtkCellArray> cells;
  for (std::int64_t t = 0; t < meshA.NumberOfTets(); ++t)
  {
    const vtkIdType ids[4] = { meshA.Tets[4 * t + 1], meshA.Tets[4 * t], meshA.Tets[4 * t + 3],
      meshA.Tets[4 * t + 2] };
    cells->InsertNextCell(4, ids);
  }
  a->SetCells(VTK_TETRA, cells);
  f->Update();
  EXPECT_NEAR(f->GetSimulationTime(), 3 * 0.001, 1e-12) << "new cells kept the old simulation";
}

TEST(CollisionResponse, BadInputNamesTheProblem)
{
  const auto organMesh = hss::test::CubeOfTets(2, 0.005);
  auto organ = Grid(organMesh, true);
  vtkNew<vtkUnstructuredGrid> empty; // a tool without tetrahedra
  vtkNew<vtkPoints> pts;
  pts->InsertNextPoint(0, 0, 0);
  empty->SetPoints(pts);
  vtkNew<vtkHSSCollisionResponse> f;
  vtkNew<vtkTest::ErrorObserver> errors, execErrors;
  f->AddObserver(vtkCommand::ErrorEvent, errors);
  f->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, execErrors);
  f->SetInputData(0, organ);
  f->SetToolData(empty);
  f->Update();
  ASSERT_TRUE(errors->GetError());
  EXPECT_NE(errors->GetErrorMessage().find("the tool has no tetrahedra"), std::string::npos)
    << errors->GetErrorMessage();
  errors->Clear();
  auto tool = Grid(hss::test::CubeOfTets(1, 0.004, 0, 0, 0.03), false);
  f->SetToolData(tool);
  f->SetDeformation("lasso");
  f->Update();
  ASSERT_TRUE(errors->GetError());
  EXPECT_NE(errors->GetErrorMessage().find("use penalty, contact or spring"), std::string::npos)
    << errors->GetErrorMessage();
  errors->Clear();
  // A cell that is not a tetrahedron is named, not silently dropped.
  f->SetDeformation("contact");
  auto mixed = Grid(organMesh, true);
  vtkIdType quad[4] = { 0, 1, 2, 3 };
  mixed->InsertNextCell(VTK_QUAD, 4, quad);
  f->SetInputData(0, mixed);
  f->Update();
  ASSERT_TRUE(errors->GetError());
  EXPECT_NE(errors->GetErrorMessage().find("not tetrahedra (1 vtkQuad"), std::string::npos)
    << errors->GetErrorMessage();
}
