// The training session's wiring of the threads' controls on the logical
// clock: the force-threshold control moves the haptic loop's clamp both
// ways, never above the device's own limit; option changes reach the
// simulation through the physics side; the snapshot is what the scene shows.
#include "hssTrainingSession.h"
#include "hssAppView.h"
#include "hssSimulation.h"

#include <gtest/gtest.h>

#include "vtkCamera.h"
#include "vtkNew.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include <glm/geometric.hpp>

namespace
{
hss::app::SessionOptions Options()
{
  hss::app::SessionOptions o;
  const char* data = std::getenv("HSS_TEST_DATA_DIR");
  o.DataDir = data ? data : "";
  o.UseHardware = false;
  o.RealTimePriority = false;
  return o;
}
} // namespace

TEST(TrainingSession, ThresholdMovesTheClampBothWaysUnderTheDeviceLimit)
{
  hss::app::TrainingSession s;
  std::string error;
  ASSERT_TRUE(s.Setup(Options(), error)) << error;
  // The clinical preset maps to 0-2 N; the virtual device's own limit is 3 N.
  EXPECT_DOUBLE_EQ(s.Device().MaxForce(), 2.0);
  EXPECT_DOUBLE_EQ(s.Device().HardMaxForce(), 3.0);
  hss::app::ResponseOptions o = s.Scene().GetOptions();
  for (const auto& [asked, expected] : std::initializer_list<std::pair<double, double>>{
         { 1.0, 1.0 }, { 2.5, 2.5 }, { 10.0, 3.0 }, { 0.5, 0.5 } })
  {
    o.ForceThreshold = asked;
    ASSERT_TRUE(s.SetOptions(o, error)) << error;
    EXPECT_DOUBLE_EQ(s.Device().MaxForce(), expected) << "asked " << asked;
    EXPECT_DOUBLE_EQ(s.Device().GetFilter().ForceThreshold, asked);
  }
  o.ForceThreshold = -1;
  EXPECT_FALSE(s.SetOptions(o, error));
  EXPECT_DOUBLE_EQ(s.Device().MaxForce(), 0.5); // a refused value changes nothing
}

TEST(TrainingSession, OptionsReachThePhysicsAndSnapshotsTheScene)
{
  hss::app::TrainingSession s;
  std::string error;
  ASSERT_TRUE(s.Setup(Options(), error)) << error;
  s.Device().SetTrajectory(s.DefaultScript());
  hss::app::ResponseOptions o = s.Scene().GetOptions();
  o.Deformation = "penalty";
  ASSERT_TRUE(s.SetOptions(o, error)) << error;
  s.Advance(0.1, [](const hss::haptic::LoopState&) {});
  EXPECT_EQ(
    s.Scene().GetSimulation().Settings().Deformation, hss::response::DeformationResponse::Penalty);
  EXPECT_TRUE(s.Frame(0.1));
  EXPECT_FALSE(s.Frame(0.1)); // nothing new since
  // One step before each 1 ms tick, ticks at 0, 1, ..., 100 ms.
  EXPECT_EQ(s.Scene().GetStep(), 101u);
  EXPECT_NEAR(s.Scene().GetTime(), 0.101, 1e-9);
  // The tool follows the scripted device, which covers the approach
  // distance in its first second.
  double start[3];
  std::copy(s.Scene().GetToolStart(), s.Scene().GetToolStart() + 3, start);
  const double* c = s.Scene().GetToolCenter();
  const double* n = s.Scene().GetPushDirection();
  const double along =
    (c[0] - start[0]) * n[0] + (c[1] - start[1]) * n[1] + (c[2] - start[2]) * n[2];
  // The physics step at tick k reads the pose of tick k-1: 0.099 s of the script.
  EXPECT_NEAR(along, 0.099 * s.Scene().GetApproachDistance(), 1e-9);
}

TEST(TrainingSession, ThroughThePortTheHandHoldsTheHandle)
{
  hss::app::SessionOptions o = Options();
  o.SceneFile = HSS_SCENES_DIR "/palpation.json";
  hss::app::TrainingSession s;
  std::string error;
  ASSERT_TRUE(s.Setup(o, error)) << error;
  ASSERT_TRUE(s.HasPort());
  EXPECT_EQ(s.Scene().GetSimulation().Settings().Task.Type, "palpation");
  // The device at its origin: the tip at the tool's start.
  const double zero[3] = { 0, 0, 0 };
  double w[3];
  s.DeviceToWorld(zero, w);
  const double* start = s.Scene().GetToolStart();
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(w[k], start[k], 1e-9);
  // The hand 1 mm sideways (perpendicular to the shaft): the tip moves the
  // other way by insertion / handle distance (0.12 / 0.18) of it.
  const hss::port::Pose pose = s.PoseForTip(start);
  const glm::dvec3 side = pose.Side;
  const double d[3] = { 1e-3 * side.x, 1e-3 * side.y, 1e-3 * side.z };
  s.DeviceToWorld(d, w);
  const glm::dvec3 move = glm::dvec3(w[0], w[1], w[2]) - glm::dvec3(start[0], start[1], start[2]);
  EXPECT_NEAR(glm::dot(move, side), -1e-3 * pose.Insertion / pose.HandleDistance, 1e-7);
  EXPECT_NEAR(pose.Insertion / pose.HandleDistance, 0.12 / 0.18, 1e-3);
  // WorldToDevice inverts it (the mouse drags the tip).
  double back[3];
  s.WorldToDevice(w, back);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(back[k], d[k], 1e-12);
  // The scripted push presses the tumour: contact reaches the haptic loop
  // through the lever (a force on the device, within its limit).
  s.Device().SetTrajectory(s.DefaultScript());
  double maxForce = 0;
  s.Advance(2.2,
    [&](const hss::haptic::LoopState& st)
    {
      maxForce = std::max(maxForce,
        std::sqrt(st.FilteredForce[0] * st.FilteredForce[0] +
          st.FilteredForce[1] * st.FilteredForce[1] + st.FilteredForce[2] * st.FilteredForce[2]));
    });
  EXPECT_GT(maxForce, 0.1);
  EXPECT_LE(maxForce, s.Device().MaxForce() + 1e-9);
}

TEST(TrainingSession, TheLaparoscopeTurnsAboutItsPort)
{
  hss::app::SessionOptions o = Options();
  o.SceneFile = HSS_SCENES_DIR "/palpation.json";
  hss::app::TrainingSession s;
  std::string error;
  ASSERT_TRUE(s.Setup(o, error)) << error;
  vtkNew<vtkRenderWindow> window;
  vtkNew<vtkRenderer> renderer;
  window->AddRenderer(renderer);
  hss::app::AppView view;
  view.Build(renderer, &s.Scene(), 2.0);
  ASSERT_TRUE(view.HasLaparoscope());
  const auto& scope = s.Scene().GetSimulation().Settings().Scope;
  const hss::response::PortSettings* port = nullptr;
  for (const auto& p : s.Scene().GetSimulation().Settings().Instrument.Ports)
    if (p.Name == scope.Port)
      port = &p;
  ASSERT_NE(port, nullptr);
  const glm::dvec3 P(port->Position[0], port->Position[1], port->Position[2]);
  const glm::dvec3 A = glm::normalize(glm::dvec3(port->Axis[0], port->Axis[1], port->Axis[2]));
  auto eye = [&]
  {
    double e[3];
    renderer->GetActiveCamera()->GetPosition(e);
    return glm::dvec3(e[0], e[1], e[2]);
  };
  // At the start the camera is at the scope's tip on the port's axis.
  EXPECT_NEAR(glm::length(eye() - (P + scope.Insertion * A)), 0, 1e-9);
  EXPECT_NEAR(renderer->GetActiveCamera()->GetViewAngle(), scope.ViewAngle, 1e-12);
  // Turned 0.1 rad and 1 cm deeper: the tip on a shaft 0.1 rad off the axis,
  // insertion + 1 cm from the port.
  ASSERT_TRUE(view.MoveScope(0.1, 0, 0.01));
  const glm::dvec3 w = eye() - P;
  EXPECT_NEAR(glm::length(w), scope.Insertion + 0.01, 1e-9);
  EXPECT_NEAR(std::acos(glm::dot(glm::normalize(w), A)), 0.1, 1e-9);
}
