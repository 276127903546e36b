// Trajectory CSV, the virtual device, session recording and replay.
#include "hssHapticLoop.h"
#include "hssSessionRecorder.h"

#include <gtest/gtest.h>

using namespace hss::haptic;

TEST(Trajectory, InterpolatesLinearly)
{
  Trajectory tr;
  std::string error;
  ASSERT_TRUE(tr.Parse("t,x,y,z\n0,0,0,0\n1,0.1,-0.2,0\n3, 0.1 ,-0.2,0.4\r\n", error)) << error;
  ASSERT_EQ(tr.Rows().size(), 3u);
  double p[3], v[3];
  tr.Evaluate(0.5, p, v);
  EXPECT_NEAR(p[0], 0.05, 1e-12);
  EXPECT_NEAR(p[1], -0.1, 1e-12);
  EXPECT_NEAR(v[0], 0.1, 1e-12);
  tr.Evaluate(2.0, p, v);
  EXPECT_NEAR(p[2], 0.2, 1e-12);
  EXPECT_NEAR(v[2], 0.2, 1e-12);
  tr.Evaluate(-1.0, p, v);
  EXPECT_EQ(p[0], 0.0);
  tr.Evaluate(10.0, p, v);
  EXPECT_NEAR(p[2], 0.4, 1e-12);
  EXPECT_EQ(v[2], 0.0);
  EXPECT_EQ(tr.Duration(), 3.0);
}

TEST(Trajectory, ClearErrors)
{
  Trajectory tr;
  std::string e;
  EXPECT_FALSE(tr.Parse("", e));
  EXPECT_NE(e.find("header"), std::string::npos) << e;
  EXPECT_FALSE(tr.Parse("time,x,y,z\n0,0,0,0\n", e));
  EXPECT_NE(e.find("line 1"), std::string::npos) << e;
  EXPECT_NE(e.find("t,x,y,z"), std::string::npos) << e;
  EXPECT_FALSE(tr.Parse("t,x,y,z\n", e));
  EXPECT_NE(e.find("no rows"), std::string::npos) << e;
  EXPECT_FALSE(tr.Parse("t,x,y,z\n0,0,0\n", e));
  EXPECT_NE(e.find("line 2: expected 4 values"), std::string::npos) << e;
  EXPECT_FALSE(tr.Parse("t,x,y,z\n0,0,0,0\n1,0,abc,0\n", e));
  EXPECT_NE(e.find("line 3: 'abc'"), std::string::npos) << e;
  EXPECT_FALSE(tr.Parse("t,x,y,z\n0,0,0,0\n1,0,nan,0\n", e));
  EXPECT_NE(e.find("line 3"), std::string::npos) << e;
  EXPECT_FALSE(tr.Parse("t,x,y,z\n0,0,0,0\n1,0,0,0\n1,1,1,1\n", e));
  EXPECT_NE(e.find("line 4: t=1 does not increase"), std::string::npos) << e;
  EXPECT_FALSE(tr.Parse("t,x,y,z\n0,0,0,0,5\n", e));
  EXPECT_FALSE(tr.Load("/nonexistent/traj.csv", e));
  EXPECT_NE(e.find("cannot open"), std::string::npos) << e;
}

TEST(VirtualDevice, FollowsATrajectoryOrASetPose)
{
  VirtualDevice dev;
  DevicePose p;
  p.Position[1] = 0.02;
  p.Buttons = 5;
  dev.SetPose(p);
  DevicePose out;
  ASSERT_EQ(dev.Read(0.3, out), DeviceStatus::Ok);
  EXPECT_EQ(out.Position[1], 0.02);
  EXPECT_EQ(out.Buttons, 5u);
  Trajectory tr;
  std::string e;
  ASSERT_TRUE(tr.Parse("t,x,y,z\n0,0,0,0\n1,1,0,0\n", e));
  dev.SetTrajectory(tr);
  ASSERT_EQ(dev.Read(0.25, out), DeviceStatus::Ok);
  EXPECT_NEAR(out.Position[0], 0.25, 1e-12);
  EXPECT_NEAR(out.Velocity[0], 1.0, 1e-12);
  EXPECT_EQ(out.Buttons, 5u) << "buttons still come from the set pose";
  dev.SetConnected(false);
  EXPECT_EQ(dev.Read(0.5, out), DeviceStatus::Disconnected);
  const double f[3] = { 1, 2, 3 };
  EXPECT_FALSE(dev.WriteForce(f));
  EXPECT_EQ(dev.Info().Driver, "virtual");
}

TEST(Session, RecordAndReplayThroughTheLoop)
{
  // Run the loop on a trajectory against a wall, record, replay, compare.
  VirtualDevice dev;
  Trajectory tr;
  std::string e;
  ASSERT_TRUE(tr.Parse("t,x,y,z\n0,0,0,0.01\n0.2,0,0,-0.01\n", e));
  dev.SetTrajectory(tr);
  LoopConfig cfg;
  cfg.RampInSeconds = 0;
  HapticLoop loop(&dev, cfg);
  loop.SetFilter(std::make_unique<ClampFilter>(1e9));
  SimulationState wall;
  wall.NumContacts = 1;
  wall.Contacts[0] = ContactPlane{ { 0, 0, 0 }, { 0, 0, 1 }, 100, 0 };
  SessionRecorder rec;
  for (int i = 0; i <= 200; ++i)
  {
    if (i % 10 == 0)
    {
      loop.PublishSimulation(wall);
    }
    loop.Tick(i * 0.001);
    rec.Record(loop.Latest());
  }
  EXPECT_NEAR(rec.Data().back().Force[2], 1.0, 1e-9);
  const std::string csv = rec.ToCsv();
  ReplayDevice replay;
  ASSERT_TRUE(replay.Parse(csv, e)) << e;
  EXPECT_NEAR(replay.Duration(), 0.2, 1e-12);
  DevicePose p;
  ASSERT_EQ(replay.Read(0.1005, p), DeviceStatus::Ok);
  EXPECT_NEAR(p.Position[2], 0.01 - 0.02 * 0.1005 / 0.2, 1e-9);
  double f[3];
  replay.RecordedForce(0.2, f);
  EXPECT_NEAR(f[2], 1.0, 1e-9);
  // Replaying through a second loop gives the same forces.
  VirtualDevice sink;
  struct Replayed : Device
  {
    ReplayDevice* R;
    DeviceInfo Info() const override { return R->Info(); }
    bool CanOutputForce() const override { return true; }
    DeviceStatus Read(double t, DevicePose& pose) override { return R->Read(t, pose); }
    double Last[3] = { 0, 0, 0 };
    bool WriteForce(const double x[3]) override
    {
      Last[0] = x[0], Last[1] = x[1], Last[2] = x[2];
      return true;
    }
  } dev2;
  dev2.R = &replay;
  HapticLoop loop2(&dev2, cfg);
  loop2.SetFilter(std::make_unique<ClampFilter>(1e9));
  for (int i = 0; i <= 200; ++i)
  {
    if (i % 10 == 0)
    {
      loop2.PublishSimulation(wall);
    }
    loop2.Tick(i * 0.001);
    replay.RecordedForce(i * 0.001, f);
    ASSERT_NEAR(dev2.Last[2], f[2], 1e-9) << "tick " << i;
  }
}

TEST(Session, BadFilesAreErrors)
{
  std::vector<SessionSample> s;
  std::string e;
  EXPECT_FALSE(ParseSessionCsv("t,x,y,z\n0,0,0,0\n", s, e));
  EXPECT_NE(e.find("header"), std::string::npos) << e;
  std::string text = std::string(SessionCsvHeader) + "\n0,0,0,0,1,0,0,0,0,0,0,0,0,0\n";
  EXPECT_FALSE(ParseSessionCsv(text, s, e));
  EXPECT_NE(e.find("line 2"), std::string::npos) << e;
  text = std::string(SessionCsvHeader) +
    "\n1,0,0,0,1,0,0,0,0,0,0,0,0,0,0\n0.5,0,0,0,1,0,0,0,0,0,0,0,0,0,0\n";
  EXPECT_FALSE(ParseSessionCsv(text, s, e));
  EXPECT_NE(e.find("does not increase"), std::string::npos) << e;
}
