// The session script reader and writer (hssSessionScript.h): both headers,
// sampling between rows, named errors for bad input, the writer's output
// read back.
#include "hssSessionScript.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <unistd.h>

using hss::app::SessionScript;
using hss::app::SessionWriter;

TEST(SessionScript, InstrumentRowsAndSampling)
{
  SessionScript s;
  std::string e;
  ASSERT_TRUE(s.Parse("# a comment\nt,pitch,yaw,insertion,roll,jaw,instrument\n"
                      "0,0,0,0.1,0,0,scalpel\n\n1, 0.2 ,-0.4,0.12,1,1,grasper\r\n",
    e))
    << e;
  EXPECT_EQ(s.GetKind(), SessionScript::Kind::Instrument);
  ASSERT_EQ(s.Rows().size(), 2u);
  EXPECT_DOUBLE_EQ(s.Duration(), 1);
  const auto r = s.Sample(0.25);
  EXPECT_NEAR(r.V[0], 0.05, 1e-15);
  EXPECT_NEAR(r.V[1], -0.1, 1e-15);
  EXPECT_NEAR(r.V[2], 0.105, 1e-15);
  EXPECT_NEAR(r.Jaw, 0.25, 1e-15);
  EXPECT_EQ(r.Instrument, "scalpel"); // the last row at or before t
  EXPECT_EQ(s.Sample(1.0).Instrument, "grasper");
  EXPECT_EQ(s.Sample(-5).V[2], 0.1); // held outside
  EXPECT_EQ(s.Sample(5).V[2], 0.12);
}

TEST(SessionScript, DeviceRowsNormaliseTheQuaternion)
{
  SessionScript s;
  std::string e;
  ASSERT_TRUE(s.Parse("t,x,y,z,qw,qx,qy,qz,jaw,instrument\n0,0,0,0,2,0,0,0,0,probe\n"
                      "1,0.01,0,0,0,0,0,3,0,probe\n",
    e))
    << e;
  EXPECT_EQ(s.GetKind(), SessionScript::Kind::Device);
  const auto r = s.Sample(0.5);
  EXPECT_NEAR(r.V[0], 0.005, 1e-15);
  // Half-way between identity and 180 degrees about z: 90 degrees.
  EXPECT_NEAR(r.V[3], std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(r.V[6], std::sqrt(0.5), 1e-12);
}

TEST(SessionScript, BadInputIsNamed)
{
  const std::pair<const char*, const char*> cases[] = {
    { "", "empty session script" },
    { "t,x,y,z\n0,0,0,0\n", "line 1: bad header 't,x,y,z'" },
    { "t,pitch,yaw,insertion,roll,jaw,instrument\n", "no rows after the header" },
    { "t,pitch,yaw,insertion,roll,jaw,instrument\n0,0,0,0.1,0,0\n", "line 2: expected 7 fields" },
    { "t,pitch,yaw,insertion,roll,jaw,instrument\n0,nan,0,0.1,0,0,probe\n",
      "line 2, column 'pitch': 'nan' is not a finite number" },
    { "t,pitch,yaw,insertion,roll,jaw,instrument\n0,0,0,abc,0,0,probe\n",
      "column 'insertion': 'abc'" },
    { "t,pitch,yaw,insertion,roll,jaw,instrument\n0,0,0,0.1,0,0,probe\n# x\n0,0,0,0.1,0,0,probe\n",
      "line 4: time 0 s does not increase" },
    { "t,pitch,yaw,insertion,roll,jaw,instrument\n1,0,0,0.1,0,0,probe\n0.5,0,0,0.1,0,0,probe\n",
      "line 3: time 0.5 s does not increase" },
    { "t,pitch,yaw,insertion,roll,jaw,instrument\n0,0,0,0.1,0,1.5,probe\n",
      "column 'jaw': 1.5 is outside [0, 1]" },
    { "t,pitch,yaw,insertion,roll,jaw,instrument\n0,0,0,0.1,0,0,laser\n",
      "unknown instrument 'laser'" },
    { "t,x,y,z,qw,qx,qy,qz,jaw,instrument\n0,0,0,0,0,0,0,0,0,probe\n", "line 2: the orientation" },
    { "t,pitch,yaw,insertion,roll,jaw,instrument\n-1,0,0,0.1,0,0,probe\n", "negative" },
  };
  for (const auto& [text, message] : cases)
  {
    SessionScript s;
    std::string e;
    EXPECT_FALSE(s.Parse(text, e)) << text;
    EXPECT_NE(e.find(message), std::string::npos) << "'" << e << "' lacks '" << message << "'";
    EXPECT_TRUE(s.Rows().empty());
  }
}

TEST(SessionScript, WriterOutputReadsBack)
{
  const std::string path =
    ::testing::TempDir() + "hssSessionRecord_" + std::to_string(::getpid()) + ".csv";
  {
    SessionWriter w;
    std::string e;
    ASSERT_TRUE(w.Open(path, SessionScript::Kind::Device, e)) << e;
    SessionScript::Row r;
    r.Instrument = "probe";
    r.V[3] = 1;
    for (int i = 0; i < 5; ++i)
    {
      r.T = i / 30.0;
      r.V[0] = 0.1 / 3 * i;
      w.Write(r);
    }
  }
  SessionScript s;
  std::string e;
  ASSERT_TRUE(s.Load(path, e)) << e;
  std::remove(path.c_str());
  ASSERT_EQ(s.Rows().size(), 5u);
  EXPECT_EQ(s.Rows()[3].T, 3 / 30.0);       // round-trip precision
  EXPECT_EQ(s.Rows()[4].V[0], 0.1 / 3 * 4); // bit for bit
}
