// Regression image of vtkHSSForceGaugeRepresentation: left a 1.2 N force
// (green, under the 2 N limit), right a 2.4 N force (red, over the limit),
// each as an arrow at the tool and a gauge bar with the limit tick.
#include "hssWidgetsTestScene.h"
#include "vtkActor.h"
#include "vtkCamera.h"
#include "vtkHSSForceGaugeRepresentation.h"
#include "vtkNew.h"
#include "vtkPolyDataMapper.h"
#include "vtkProperty.h"
#include "vtkRenderWindow.h"
#include "vtkRenderWindowInteractor.h"
#include "vtkRenderer.h"
#include "vtkSphereSource.h"
#include "vtkTesting.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace
{
bool Near(double a, double b)
{
  return std::fabs(a - b) < 1e-12;
}
}

TEST(ForceGauge, RegressionImage)
{
  hss::widgets::test::UseTestingInteractor();
  const double forces[2][3] = { { 0.72, 0.96, 0.0 }, { -1.2, -1.2, 1.6 * std::sqrt(1.5) } };
  const double magnitudes[2] = { 1.2, std::sqrt(1.44 + 1.44 + 2.56 * 1.5) };

  vtkNew<vtkRenderWindow> win;
  win->SetMultiSamples(0);
  win->SetSize(640, 320);
  vtkNew<vtkRenderWindowInteractor> iren;
  iren->SetRenderWindow(win);

  for (int side = 0; side < 2; ++side)
  {
    vtkNew<vtkRenderer> ren;
    ren->SetViewport(0.5 * side, 0, 0.5 * side + 0.5, 1);
    ren->SetBackground(0.1, 0.12, 0.16);
    win->AddRenderer(ren);

    vtkNew<vtkSphereSource> sphere;
    sphere->SetRadius(0.005);
    sphere->SetThetaResolution(24);
    sphere->SetPhiResolution(12);
    vtkNew<vtkPolyDataMapper> sm;
    sm->SetInputConnection(sphere->GetOutputPort());
    vtkNew<vtkActor> tool;
    tool->SetMapper(sm);
    tool->GetProperty()->SetColor(0.75, 0.75, 0.8);
    ren->AddActor(tool);

    vtkNew<vtkHSSForceGaugeRepresentation> gauge;
    gauge->SetForce(forces[side][0], forces[side][1], forces[side][2]);
    gauge->SetOrigin(0, 0, 0);
    gauge->SetForceLimit(2.0);
    gauge->SetArrowScale(0.01);
    gauge->SetPosition(0.08, 0.08);
    gauge->SetSize(0.84, 0.06);
    ren->AddViewProp(gauge);

    const bool over = side == 1;
    ASSERT_TRUE(Near(gauge->GetMagnitude(), magnitudes[side]) && gauge->GetOverLimit() == over &&
      Near(gauge->GetFillFraction(), std::min(1.0, magnitudes[side] / 2.5)))
      << "gauge " << side << ": |F| " << gauge->GetMagnitude() << " over " << gauge->GetOverLimit()
      << " fill " << gauge->GetFillFraction();
    vtkCamera* cam = ren->GetActiveCamera();
    cam->SetFocalPoint(0, 0, 0.003);
    cam->SetPosition(0.05, -0.08, 0.05);
    cam->SetViewUp(0, 0, 1);
    ren->ResetCameraClippingRange(-0.03, 0.03, -0.03, 0.03, -0.03, 0.03);
  }
  win->Render();

  EXPECT_EQ(hss::widgets::test::CompareWithBaseline(win, "TestHSSForceGauge"), vtkTesting::PASSED)
    << "the image differs from Widgets/Testing/Data/Baseline/TestHSSForceGauge.png";
}
