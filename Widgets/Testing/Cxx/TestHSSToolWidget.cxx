// vtkHSSToolWidget driven by synthetic mouse events: a drag on the tool moves
// it with the cursor (by the world size of the dragged pixels at its depth),
// each move reports the new center in InteractionEvent, a press beside the
// tool leaves it alone, the wheel pushes it along the view direction, and the
// workspace clamps it. The final image shows the tool where it was dragged.
#include "hssWidgetsTestScene.h"
#include "vtkActor.h"
#include "vtkCallbackCommand.h"
#include "vtkCamera.h"
#include "vtkCommand.h"
#include "vtkCubeSource.h"
#include "vtkHSSToolRepresentation.h"
#include "vtkHSSToolWidget.h"
#include "vtkInteractorObserver.h"
#include "vtkMath.h"
#include "vtkNew.h"
#include "vtkPolyDataMapper.h"
#include "vtkProperty.h"
#include "vtkRenderWindow.h"
#include "vtkRenderWindowInteractor.h"
#include "vtkRenderer.h"
#include "vtkTesting.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace
{
struct Seen
{
  int Moves = 0;
  double Last[3] = { 0, 0, 0 };
};

void OnInteraction(vtkObject*, unsigned long, void* clientData, void* callData)
{
  auto* seen = static_cast<Seen*>(clientData);
  const auto* c = static_cast<const double*>(callData);
  ++seen->Moves;
  for (int i = 0; i < 3; ++i)
  {
    seen->Last[i] = c[i];
  }
}

void Mouse(vtkRenderWindowInteractor* iren, int x, int y, unsigned long event)
{
  iren->SetEventInformation(x, y, 0, 0);
  iren->InvokeEvent(event);
}
}

TEST(ToolWidget, DragWheelWorkspaceAndImage)
{
  hss::widgets::test::UseTestingInteractor();
  vtkNew<vtkRenderWindow> win;
  win->SetMultiSamples(0);
  win->SetSize(400, 400);
  vtkNew<vtkRenderer> ren;
  ren->SetBackground(0.1, 0.12, 0.16);
  win->AddRenderer(ren);
  vtkNew<vtkRenderWindowInteractor> iren;
  iren->SetRenderWindow(win);

  // A floor for reference, 10 cm wide, and the camera 0.2 m from the tool.
  vtkNew<vtkCubeSource> floor;
  floor->SetBounds(-0.05, 0.05, -0.05, 0.05, -0.012, -0.01);
  vtkNew<vtkPolyDataMapper> fm;
  fm->SetInputConnection(floor->GetOutputPort());
  vtkNew<vtkActor> floorActor;
  floorActor->SetMapper(fm);
  floorActor->GetProperty()->SetColor(0.4, 0.5, 0.6);
  ren->AddActor(floorActor);
  vtkCamera* cam = ren->GetActiveCamera();
  cam->SetFocalPoint(0, 0, 0);
  cam->SetPosition(0, 0, 0.2);
  cam->SetViewUp(0, 1, 0);
  cam->SetViewAngle(30);
  ren->ResetCameraClippingRange(-0.1, 0.1, -0.1, 0.1, -0.1, 0.1);

  vtkNew<vtkHSSToolRepresentation> rep;
  rep->SetCenter(0, 0, 0);
  rep->SetRadius(0.008);
  rep->SetPushStep(0.002);
  vtkNew<vtkHSSToolWidget> widget;
  widget->SetInteractor(iren);
  widget->SetRepresentation(rep);
  win->Render();
  widget->EnabledOn();
  win->Render();

  Seen seen;
  vtkNew<vtkCallbackCommand> cb;
  cb->SetCallback(OnInteraction);
  cb->SetClientData(&seen);
  widget->AddObserver(vtkCommand::InteractionEvent, cb);

  double d[4];
  vtkInteractorObserver::ComputeWorldToDisplay(ren, 0, 0, 0, d);
  const int x0 = static_cast<int>(std::lround(d[0]));
  const int y0 = static_cast<int>(std::lround(d[1]));

  // Beside the tool: no grab, no motion.
  Mouse(iren, x0 + 120, y0, vtkCommand::LeftButtonPressEvent);
  Mouse(iren, x0 + 150, y0 + 30, vtkCommand::MouseMoveEvent);
  Mouse(iren, x0 + 150, y0 + 30, vtkCommand::LeftButtonReleaseEvent);
  ASSERT_FALSE(seen.Moves != 0 || rep->GetCenter()[0] != 0 || rep->GetCenter()[1] != 0)
    << "a press beside the tool moved it";

  // Drag the tool 60 px right and 40 px up in two moves.
  Mouse(iren, x0, y0, vtkCommand::LeftButtonPressEvent);
  ASSERT_FALSE(widget->GetWidgetState() != vtkHSSToolWidget::Active)
    << "a press on the tool did not grab it";
  Mouse(iren, x0 + 30, y0 + 20, vtkCommand::MouseMoveEvent);
  Mouse(iren, x0 + 60, y0 + 40, vtkCommand::MouseMoveEvent);
  Mouse(iren, x0 + 60, y0 + 40, vtkCommand::LeftButtonReleaseEvent);
  // World size of one pixel at the tool's depth: 2 * 0.2 * tan(15 deg) / 400.
  const double pixel = 2.0 * 0.2 * std::tan(vtkMath::RadiansFromDegrees(15.0)) / 400.0;
  const double* c = rep->GetCenter();
  std::printf(
    "after drag: (%g, %g, %g), expected (%g, %g, 0)\n", c[0], c[1], c[2], 60 * pixel, 40 * pixel);
  ASSERT_FALSE(std::fabs(c[0] - 60 * pixel) > 0.5 * pixel ||
    std::fabs(c[1] - 40 * pixel) > 0.5 * pixel || std::fabs(c[2]) > 1e-9)
    << "the drag did not follow the cursor";
  ASSERT_FALSE(
    seen.Moves != 2 || seen.Last[0] != c[0] || seen.Last[1] != c[1] || seen.Last[2] != c[2])
    << "InteractionEvent did not report each move with the new center";

  // The wheel over the tool pushes it away from the camera (-z here) by one step.
  vtkInteractorObserver::ComputeWorldToDisplay(ren, c[0], c[1], c[2], d);
  const double before[3] = { c[0], c[1], c[2] };
  Mouse(iren, static_cast<int>(std::lround(d[0])), static_cast<int>(std::lround(d[1])),
    vtkCommand::MouseWheelBackwardEvent);
  ASSERT_FALSE(
    std::fabs(c[2] - (before[2] - 0.002)) > 1e-12 || c[0] != before[0] || seen.Moves != 3)
    << "the wheel did not push the tool along the view direction";

  // The workspace clamps the center.
  rep->SetWorkspaceBounds(-0.01, 0.01, -0.01, 0.01, -0.01, 0.01);
  rep->SetCenter(0.5, -0.5, 0.0);
  ASSERT_FALSE(rep->GetCenter()[0] != 0.01 || rep->GetCenter()[1] != -0.01)
    << "the workspace did not clamp the center";
  rep->SetWorkspaceBounds(1, -1, 1, -1, 1, -1);
  rep->SetCenter(before[0], before[1], before[2] - 0.002);
  win->Render();

  EXPECT_EQ(hss::widgets::test::CompareWithBaseline(win, "TestHSSToolWidget"), vtkTesting::PASSED)
    << "the image differs from Widgets/Testing/Data/Baseline/TestHSSToolWidget.png";
}
