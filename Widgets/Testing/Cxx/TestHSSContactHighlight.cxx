// Regression image of vtkHSSContactHighlight: a tetrahedral block pressed by a
// sphere at one top corner, coloured by point flags (left, smooth) and by
// tetrahedron flags (right, flat), with the sphere as a wireframe.
#include "hssWidgetsTestScene.h"
#include "vtkActor.h"
#include "vtkCamera.h"
#include "vtkDataSetSurfaceFilter.h"
#include "vtkHSSContactHighlight.h"
#include "vtkNew.h"
#include "vtkPolyDataMapper.h"
#include "vtkProperty.h"
#include "vtkRenderWindow.h"
#include "vtkRenderWindowInteractor.h"
#include "vtkRenderer.h"
#include "vtkSphereSource.h"
#include "vtkTesting.h"
#include "vtkUnstructuredGrid.h"
#include <gtest/gtest.h>

TEST(ContactHighlight, RegressionImage)
{
  hss::widgets::test::UseTestingInteractor();
  const double center[3] = { 0.06, 0.04, 0.03 };
  const double radius = 0.025;
  auto grid = hss::widgets::test::FlaggedBlock(center, radius);

  vtkNew<vtkHSSContactHighlight> hl;
  hl->SetInputData(grid);
  hl->Update();
  ASSERT_TRUE(hl->GetNumberOfContactPoints() != 0 && hl->GetNumberOfContactCells() != 0)
    << "no contacts highlighted";
  vtkNew<vtkDataSetSurfaceFilter> surface;
  surface->SetInputConnection(hl->GetOutputPort());

  vtkNew<vtkRenderWindow> win;
  win->SetMultiSamples(0);
  win->SetSize(600, 300);
  vtkNew<vtkRenderWindowInteractor> iren;
  iren->SetRenderWindow(win);
  vtkNew<vtkCamera> camera;
  camera->SetFocalPoint(0.042, 0.024, 0.02);
  camera->SetPosition(0.138, -0.108, 0.158);
  camera->SetViewUp(0, 0, 1);

  for (int side = 0; side < 2; ++side)
  {
    vtkNew<vtkRenderer> ren;
    ren->SetViewport(0.5 * side, 0, 0.5 * side + 0.5, 1);
    ren->SetBackground(0.1, 0.12, 0.16);
    ren->SetActiveCamera(camera);
    win->AddRenderer(ren);

    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputConnection(surface->GetOutputPort());
    vtkHSSContactHighlight::ConfigureMapper(
      mapper, side == 0 ? vtkHSSContactHighlight::POINTS : vtkHSSContactHighlight::CELLS);
    vtkNew<vtkActor> mesh;
    mesh->SetMapper(mapper);
    mesh->GetProperty()->EdgeVisibilityOn();
    mesh->GetProperty()->SetEdgeColor(0.2, 0.2, 0.2);
    ren->AddActor(mesh);

    vtkNew<vtkSphereSource> sphere;
    sphere->SetCenter(center[0], center[1], center[2]);
    sphere->SetRadius(radius);
    sphere->SetThetaResolution(16);
    sphere->SetPhiResolution(8);
    vtkNew<vtkPolyDataMapper> sm;
    sm->SetInputConnection(sphere->GetOutputPort());
    vtkNew<vtkActor> tool;
    tool->SetMapper(sm);
    tool->GetProperty()->SetRepresentationToWireframe();
    tool->GetProperty()->SetColor(0.8, 0.8, 0.9);
    ren->AddActor(tool);
  }
  win->Render();

  EXPECT_EQ(
    hss::widgets::test::CompareWithBaseline(win, "TestHSSContactHighlight"), vtkTesting::PASSED)
    << "the image differs from Widgets/Testing/Data/Baseline/TestHSSContactHighlight.png";
}
