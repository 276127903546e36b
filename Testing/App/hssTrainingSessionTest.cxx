// The training session's wiring of the threads' controls on the logical
// clock: the force-threshold control moves the haptic loop's clamp both
// ways, never above the device's own limit; option changes reach the
// simulation through the physics side; the snapshot is what the scene shows;
// a 6-DOF device's twist is the instrument's roll; the gauge shows the force
// sent to the device; the excision's margin is the sweep of the blade as
// the instrument holds it.
#include "hssTrainingSession.h"
#include "hssAppView.h"
#include "hssExcisionScore.h"
#include "hssSimulation.h"

#include <gtest/gtest.h>

#include "vtkCamera.h"
#include "vtkHSSForceGaugeRepresentation.h"
#include "vtkNew.h"
#include "vtkPoints.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkUnstructuredGrid.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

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

hss::app::SessionOptions PalpationOptions()
{
  hss::app::SessionOptions o = Options();
  o.SceneFile = HSS_SCENES_DIR "/palpation.json";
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
  const hss::app::SessionOptions o = PalpationOptions();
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
  const hss::app::SessionOptions o = PalpationOptions();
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

TEST(TrainingSession, TheDeviceTwistIsTheRollAboutTheDeviceUp)
{
  // By hand: a rotation of a about y is (cos a/2, 0, sin a/2, 0); a swing of
  // b about x composed with it either way keeps y = cos b/2 sin a/2 and
  // w = cos b/2 cos a/2, so the twist is a.
  const double a = 0.4, b = 0.7;
  const double twist[4] = { std::cos(a / 2), 0, std::sin(a / 2), 0 };
  EXPECT_NEAR(hss::app::DeviceSession::Twist(twist), a, 1e-12);
  const double cs = std::cos(b / 2), ss = std::sin(b / 2), ct = std::cos(a / 2),
               st = std::sin(a / 2);
  const double swingThenTwist[4] = { cs * ct, ct * ss, cs * st, ss * st };
  const double twistThenSwing[4] = { cs * ct, ct * ss, cs * st, -ss * st };
  EXPECT_NEAR(hss::app::DeviceSession::Twist(swingThenTwist), a, 1e-12);
  EXPECT_NEAR(hss::app::DeviceSession::Twist(twistThenSwing), a, 1e-12);
  const double swing[4] = { cs, ss, 0, 0 };
  EXPECT_NEAR(hss::app::DeviceSession::Twist(swing), 0, 1e-12);
  // -q is the same rotation, and the length does not matter.
  const double negated[4] = { -3 * twist[0], 0, -3 * twist[2], 0 };
  EXPECT_NEAR(hss::app::DeviceSession::Twist(negated), a, 1e-12);
  const double minus[4] = { std::cos(a / 2), 0, -std::sin(a / 2), 0 };
  EXPECT_NEAR(hss::app::DeviceSession::Twist(minus), -a, 1e-12);
  const double zero[4] = { 0, 0, 0, 0 };
  EXPECT_EQ(hss::app::DeviceSession::Twist(zero), 0);
}

TEST(TrainingSession, TheSpaceMouseTwistRollsTheInstrument)
{
  // A 6-DOF device through the port (the virtual device standing in for the
  // SpaceMouse): its twist about the device's up turns the instrument about
  // its shaft by the same angle, the tip staying where the handle puts it.
  const hss::app::SessionOptions o = PalpationOptions();
  hss::app::TrainingSession s;
  std::string error;
  ASSERT_TRUE(s.Setup(o, error)) << error;
  ASSERT_TRUE(s.HasPort());
  const double roll = 0.3;
  hss::haptic::DevicePose pose;
  pose.Position[0] = 0.002; // 2 mm sideways: the tip moves too
  pose.Orientation[0] = std::cos(roll / 2);
  pose.Orientation[2] = std::sin(roll / 2);
  s.Device().SetVirtualPose(pose);
  s.Advance(0.01, [](const hss::haptic::LoopState&) {});
  const hss::response::Simulation& sim = s.Scene().GetSimulation();
  EXPECT_NEAR(sim.GetInstrument().Roll, roll, 1e-12);
  // The jaw plane (Pose::Side) is the unrolled one turned by 0.3 rad about
  // the shaft; the tip is where the handle alone puts it.
  hss::port::Dof unrolled = sim.GetInstrument();
  unrolled.Roll = 0;
  const hss::port::Pose rolled =
    hss::port::InstrumentPose(s.Port(), sim.GetInstrument(), s.PortLimits());
  const hss::port::Pose flat = hss::port::InstrumentPose(s.Port(), unrolled, s.PortLimits());
  EXPECT_NEAR(std::acos(std::clamp(glm::dot(rolled.Side, flat.Side), -1.0, 1.0)), roll, 1e-9);
  EXPECT_NEAR(glm::dot(rolled.Side, rolled.Shaft), 0, 1e-12);
  double tip[3];
  s.DeviceToWorld(pose.Position, tip);
  EXPECT_NEAR(glm::length(rolled.Tip - glm::dvec3(tip[0], tip[1], tip[2])), 0, 1e-12);

  // A recorded 6-DOF session script (what --record writes) rolls it too.
  hss::app::SessionScript script;
  const std::string csv = "t,x,y,z,qw,qx,qy,qz,jaw,instrument\n"
                          "0,0,0,0,1,0,0,0,0,probe\n"
                          "1,0,0,0," +
    std::to_string(std::cos(0.25)) + ",0," + std::to_string(std::sin(0.25)) + ",0,0,probe\n";
  ASSERT_TRUE(script.Parse(csv, error)) << error;
  hss::app::TrainingSession replay;
  ASSERT_TRUE(replay.Setup(o, error)) << error;
  ASSERT_TRUE(replay.SetSessionScript(script, error)) << error;
  replay.Advance(1.0, [](const hss::haptic::LoopState&) {});
  // The last step at 1 s reads the last row: a twist of 0.5 rad (the script
  // interpolates the quaternion's numbers linearly: at the end they are the row's).
  EXPECT_NEAR(replay.Scene().GetSimulation().GetInstrument().Roll,
    2 * std::atan2(std::sin(0.25), std::cos(0.25)), 1e-5);
}

TEST(TrainingSession, TheGaugeShowsTheForceSentToTheDeviceWhenTheEnvelopeClamps)
{
  // A filter range of 10 N on a 3 N device: the filter's output goes above
  // the device's limit, and the safety envelope clamps what is sent. The
  // gauge (fed as the headless frames and the window feed it) must show the
  // force the virtual device was last sent, never the filter's output.
  hss::app::TrainingSession s;
  std::string error;
  ASSERT_TRUE(s.Setup(Options(), error)) << error;
  hss::app::ResponseOptions o = s.Scene().GetOptions();
  o.ForceThreshold = 10;
  o.CommonForce = 0.5;
  ASSERT_TRUE(s.SetOptions(o, error)) << error;
  ASSERT_DOUBLE_EQ(s.Device().MaxForce(), 3.0);
  s.Device().SetTrajectory(s.DefaultScript(0.012));
  vtkNew<vtkRenderWindow> window;
  window->SetOffScreenRendering(1);
  vtkNew<vtkRenderer> renderer;
  window->AddRenderer(renderer);
  hss::app::AppView view;
  view.Build(renderer, &s.Scene(), s.Device().MaxForce());
  int clamped = 0;
  for (int frame = 1; frame <= 75; ++frame)
  {
    const double t = frame / 30.0;
    s.Advance(t, [](const hss::haptic::LoopState&) {});
    s.Frame(t);
    double shown[3];
    s.LatestDeviceForce(shown);
    view.Update(shown);
    double sent[3];
    ASSERT_TRUE(s.Device().VirtualLastForce(sent));
    const hss::haptic::LoopState state = s.Device().Latest();
    const double* filtered = state.FilteredForce;
    const double norm = std::sqrt(sent[0] * sent[0] + sent[1] * sent[1] + sent[2] * sent[2]);
    const double before =
      std::sqrt(filtered[0] * filtered[0] + filtered[1] * filtered[1] + filtered[2] * filtered[2]);
    EXPECT_NEAR(view.GetGauge()->GetMagnitude(), norm, 1e-12) << "t " << t;
    for (int k = 0; k < 3; ++k)
      EXPECT_DOUBLE_EQ(shown[k], sent[k]);
    if (before > 3.0 + 1e-6)
    {
      ++clamped;
      EXPECT_NEAR(norm, 3.0, 1e-9) << "the envelope holds the sent force at the limit";
    }
  }
  EXPECT_GT(clamped, 0) << "the push never went above the device's limit";
}

namespace
{
/// The distance from the tumour as the scene shows it (its outer and cut
/// faces) to the quad an edge swept from `from` to `to` (world; split into
/// two triangles as the excision tracker splits it).
double SweepToTumour(
  const hss::app::SceneController& scene, const glm::dvec3 (&from)[2], const glm::dvec3 (&to)[2])
{
  using Topology = hss::response::OrganTopology;
  vtkPoints* pts = scene.GetObject(hss::app::SceneController::Tumour)->GetPoints();
  const Topology& topo = scene.GetTopology(hss::app::SceneController::Tumour);
  const glm::dvec3 quad[2][3] = { { from[0], from[1], to[1] }, { from[0], to[1], to[0] } };
  double d = std::numeric_limits<double>::infinity();
  for (const Topology::List l : { Topology::Outer, Topology::Cut })
  {
    for (const auto& tri : topo.Surface(l))
    {
      glm::dvec3 t[3];
      for (int k = 0; k < 3; ++k)
      {
        pts->GetPoint(tri[k], &t[k].x);
      }
      for (const auto& q : quad)
      {
        d = std::min(d, hss::score::TriangleDistance(q, t));
      }
    }
  }
  return d;
}
} // namespace

TEST(TrainingSession, TheExcisionMarginIsTheSweepOfTheRolledBlade)
{
  // The excision scene's scalpel, its edge in the plane 2 mm below the
  // tumour's lowest point (as the demo script starts), goes out of the
  // kidney, turns 60 degrees about its shaft there and cuts back in along
  // the unrolled edge's normal, toward the tumour, to 12 mm from its centre:
  // the turned edge reaches 2.4 mm further ahead than the unrolled one
  // would. The margin the tracker reports is the distance from the tumour
  // to the sweep of the edge as the simulation holds it
  // (Simulation::GetBlade) between the frames that cut.
  hss::app::SessionOptions o = Options();
  o.SceneFile = HSS_SCENES_DIR "/excision.json";
  hss::app::TrainingSession s;
  std::string error;
  ASSERT_TRUE(s.Setup(o, error)) << error;
  ASSERT_TRUE(s.HasPort());
  hss::response::Simulation& sim = s.Scene().GetSimulation();
  const double* e = sim.Settings().Cut.Blade;
  const glm::dvec3 edge[2] = { glm::dvec3(e[0], e[1], e[2]), glm::dvec3(e[3], e[4], e[5]) };
  const glm::dvec3 mid = 0.5 * (edge[0] + edge[1]);
  const glm::dvec3 n = -glm::normalize(mid); // out of the tissue, along the shaft
  const glm::dvec3 a = glm::normalize(edge[1] - edge[0]);
  const glm::dvec3 b = glm::cross(n, a);
  const double* tp = sim.GetOrganPoints(1);
  double low = std::numeric_limits<double>::infinity();
  glm::dvec3 lo(low), hi(-low);
  for (std::int64_t v = 0; v < sim.GetOrganNumberOfPoints(1); ++v)
  {
    const glm::dvec3 x(tp[3 * v], tp[3 * v + 1], tp[3 * v + 2]);
    low = std::min(low, glm::dot(x, n));
    lo = glm::min(lo, x);
    hi = glm::max(hi, x);
  }
  const glm::dvec3 centre = 0.5 * (lo + hi);
  const double* ts = s.Scene().GetToolStart();
  const glm::dvec3 start(ts[0], ts[1], ts[2]);
  // The tip that puts the edge's middle in the plane, (x, y) from the
  // tumour's centre along a and b.
  const glm::dvec3 inPlane = start + (low - 0.002 - glm::dot(start + mid, n)) * n;
  auto at = [&](double x, double y)
  {
    return inPlane + (glm::dot(centre - inPlane, a) + x) * a +
      (glm::dot(centre - inPlane, b) + y) * b;
  };
  struct Way
  {
    double T;
    glm::dvec3 Tip;
    double Roll;
  };
  const double turn = std::acos(-1.0) / 3;
  const glm::dvec3 corner = at(-0.026, -0.027), out = at(0.0, -0.027), stop = at(0.0, -0.012);
  const double t1 = glm::length(corner - start) / 0.1, t2 = t1 + glm::length(out - corner) / 0.1,
               t3 = t2 + 0.1, t4 = t3 + glm::length(stop - out) / 0.015, t5 = t4 + 0.1;
  const std::vector<Way> way = { { 0, start, 0 }, { t1, corner, 0 }, { t2, out, turn },
    { t3, out, turn }, { t4, stop, turn }, { t5, stop, turn } };
  std::ostringstream csv;
  csv.precision(17);
  csv << hss::app::SessionScript::InstrumentHeader() << "\n";
  const glm::dvec3 port = s.Port().Position;
  for (int i = 0; i * 0.01 <= t5 + 1e-9; ++i)
  {
    const double t = i * 0.01;
    size_t k = 0;
    while (k + 2 < way.size() && way[k + 1].T < t)
      ++k;
    const double f = std::clamp((t - way[k].T) / (way[k + 1].T - way[k].T), 0.0, 1.0);
    const glm::dvec3 tip = way[k].Tip + f * (way[k + 1].Tip - way[k].Tip);
    const double roll = way[k].Roll + f * (way[k + 1].Roll - way[k].Roll);
    const hss::port::Dof d = hss::port::FromDirection(
      s.Port(), tip - port, glm::length(tip - port), roll, 0, s.PortLimits());
    csv << t << "," << d.Pitch << "," << d.Yaw << "," << d.Insertion << "," << d.Roll
        << ",0,scalpel\n";
  }
  hss::app::SessionScript script;
  ASSERT_TRUE(script.Parse(csv.str(), error)) << error;
  ASSERT_TRUE(s.SetSessionScript(script, error)) << error;

  // Out of the kidney, turned; the record starts there.
  const double frame = 1.0 / 30;
  double t = 0;
  auto next = [&]
  {
    t += frame;
    s.Advance(t, [](const hss::haptic::LoopState&) {});
    s.Frame(t);
  };
  while (t < t3)
    next();
  ASSERT_NEAR(sim.GetInstrument().Roll, turn, 1e-9);
  s.Excision().Reset();
  // Back into the kidney: the sweeps of the frames that cut.
  double rolled = std::numeric_limits<double>::infinity(), unrolled = rolled;
  glm::dvec3 lastTip(0.0), lastBlade[2];
  std::uint64_t versions[2] = { 0, 0 };
  bool first = true;
  int cuts = 0;
  while (t < t5)
  {
    next();
    double c[3], bladeA[3], bladeB[3];
    sim.GetToolPosition(c);
    sim.GetBlade(bladeA, bladeB);
    const glm::dvec3 tip(c[0], c[1], c[2]);
    const glm::dvec3 blade[2] = { glm::dvec3(bladeA[0], bladeA[1], bladeA[2]),
      glm::dvec3(bladeB[0], bladeB[1], bladeB[2]) };
    bool cut = false;
    for (int i = 0; i < 2; ++i)
    {
      cut = cut || s.Scene().GetTopologyVersion(i) != versions[i];
      versions[i] = s.Scene().GetTopologyVersion(i);
    }
    if (cut && !first)
    {
      ++cuts;
      rolled = std::min(rolled,
        SweepToTumour(s.Scene(), { lastTip + lastBlade[0], lastTip + lastBlade[1] },
          { tip + blade[0], tip + blade[1] }));
      unrolled = std::min(unrolled,
        SweepToTumour(
          s.Scene(), { lastTip + edge[0], lastTip + edge[1] }, { tip + edge[0], tip + edge[1] }));
    }
    first = false;
    lastTip = tip;
    lastBlade[0] = blade[0];
    lastBlade[1] = blade[1];
  }
  ASSERT_GE(cuts, 2);
  const hss::score::ExcisionScore score = s.Score(t);
  EXPECT_FALSE(score.Geometry.Breached);
  EXPECT_NEAR(score.Geometry.Margin, rolled, 1e-12);
  // The unrolled edge's sweep is another margin: the one cut.blade gives.
  EXPECT_GT(std::abs(rolled - unrolled), 5e-4)
    << "rolled " << rolled << " m, unrolled " << unrolled << " m";
}
