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

// Found by hss.haptic.fuzz.Trajectory: 2.7813423231340017e-309 (what the
// reader's own rows print as) was "not a finite number" because strtod sets
// ERANGE on underflow, while 0x1p-1030, the same kind of number, was read.
TEST(Trajectory, SubnormalNumbersReadInEverySpelling)
{
  Trajectory tr;
  std::string e;
  ASSERT_TRUE(tr.Parse("t,x,y,z\n0,2.7813423231340017e-309,0x1p-1074,1e-400\n", e)) << e;
  EXPECT_EQ(tr.Rows()[0].X, 2.7813423231340017e-309);
  EXPECT_EQ(tr.Rows()[0].Y, 4.9406564584124654e-324); // 2^-1074, the smallest double
  EXPECT_EQ(tr.Rows()[0].Z, 0.0);                     // rounds to zero
  EXPECT_FALSE(tr.Parse("t,x,y,z\n0,1e309,0,0\n", e));
  EXPECT_NE(e.find("'1e309' is not a finite number"), std::string::npos) << e;
  const char nul[] = "t,x,y,z\n0,1\0"
                     "5,0,0\n";
  EXPECT_FALSE(tr.Parse(std::string(nul, sizeof(nul) - 1), e)) << "a NUL ends no number";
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

// Found by hss.haptic.fuzz.SessionCsv: the buttons were a double cast to
// uint32_t, so 1.5 read as 1 and 4294967296 (undefined behaviour) as 0.
TEST(Session, ButtonsAreAnExactIntegerOf32Bits)
{
  const std::string h = std::string(SessionCsvHeader) + "\n0,0,0,0,1,0,0,0,0,0,0,";
  std::vector<SessionSample> s;
  std::string e;
  ASSERT_TRUE(ParseSessionCsv(h + "4294967295,0,0,0\n", s, e)) << e;
  EXPECT_EQ(s[0].Pose.Buttons, 4294967295u);
  for (const char* bad : { "1.5", "-1", "4294967296", "1e10" })
  {
    EXPECT_FALSE(ParseSessionCsv(h + bad + ",0,0,0\n", s, e)) << bad;
    EXPECT_NE(e.find("line 2: the buttons (value 12)"), std::string::npos) << bad << ": " << e;
  }
  EXPECT_FALSE(ParseSessionCsv(h + " 1,0,0,0\n", s, e)) << "a blank before a number";
  EXPECT_NE(e.find("value 12"), std::string::npos) << e;
}

// Found by hss.haptic.fuzz.SessionCsv: a recorded subnormal force was
// written by SessionRecorder and then refused by ParseSessionCsv (ERANGE).
TEST(Session, WhatTheRecorderWritesReadsBack)
{
  SessionRecorder rec;
  SessionSample a;
  a.Force[0] = 4.9406564584124654e-324;
  a.Pose.Position[2] = -2.2250738585072014e-309;
  a.Pose.Buttons = 0x80000001u;
  rec.Record(a);
  std::vector<SessionSample> s;
  std::string e;
  ASSERT_TRUE(ParseSessionCsv(rec.ToCsv(), s, e)) << e;
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].Force[0], a.Force[0]);
  EXPECT_EQ(s[0].Pose.Position[2], a.Pose.Position[2]);
  EXPECT_EQ(s[0].Pose.Buttons, a.Pose.Buttons);
}
