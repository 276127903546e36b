// The simulation's tool through a port (ports.*, instrument.* keys): the tool
// goes to the tip of the shaft, Reset brings the instrument back, and bad
// scene keys are named errors with the file.
#include "hssCutTestScene.h"
#include "hssPort.h"
#include "hssSimulation.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <unistd.h>

using glm::dvec3;
using hss::response::Simulation;

namespace
{
/// A 4 cm block (bottom fixed) and a 4 mm tool cube centred at (0.015,
/// 0.020, 0.060); the port 0.1 m above the tool, its axis down.
void Scene(Simulation& sim)
{
  hss::cut::test::BlockAndTool(sim, 4,
    { { "ports.right.position", "0.015, 0.02, 0.16" }, { "ports.right.axis", "0,0,-1" },
      { "ports.left.position", "-0.05,0,0.15" }, { "instrument.port", "right" },
      { "instrument.length", "0.3" } });
}

std::string LoadError(const std::string& json)
{
  const std::string path =
    ::testing::TempDir() + "hssInstrumentScene_" + std::to_string(::getpid()) + ".json";
  {
    std::ofstream f(path);
    f << json;
  }
  Simulation sim;
  std::string e;
  EXPECT_FALSE(sim.LoadScene(path, &e)) << json;
  EXPECT_NE(e.find(path), std::string::npos) << e;
  std::remove(path.c_str());
  return e;
}
} // namespace

TEST(SimulationInstrument, ToolFollowsTheTipThroughThePort)
{
  Simulation sim;
  Scene(sim);
  std::string err;
  ASSERT_TRUE(sim.Initialize(&err)) << err;
  ASSERT_TRUE(sim.HasPort());
  // The start: a shaft straight down, 0.1 m in.
  const hss::port::Dof start = sim.GetInstrumentStart();
  EXPECT_NEAR(start.Pitch, 0, 1e-12);
  EXPECT_NEAR(start.Yaw, 0, 1e-12);
  EXPECT_NEAR(start.Insertion, 0.1, 1e-12);
  // Yaw 2 degrees, 5 mm deeper: the tip at P + 0.105 (sin y U + cos y A).
  hss::port::Dof d = start;
  d.Yaw = 2 * 3.14159265358979 / 180;
  d.Insertion = 0.105;
  sim.SetInstrument(d);
  dvec3 u, v, a;
  hss::port::PortFrame(sim.GetPort(), u, v, a);
  const dvec3 tip = dvec3(0.015, 0.02, 0.16) + 0.105 * (std::sin(d.Yaw) * u + std::cos(d.Yaw) * a);
  for (int i = 0; i < 200; ++i)
    ASSERT_TRUE(sim.Step(1e-3)) << sim.GetLastError();
  double p[3];
  sim.GetToolPosition(p);
  EXPECT_NEAR(glm::length(dvec3(p[0], p[1], p[2]) - tip), 0, 1e-9);
  EXPECT_NEAR(sim.GetInstrument().Yaw, d.Yaw, 0);
  // Reset: the instrument and the tool at the start.
  sim.Reset();
  EXPECT_EQ(sim.GetInstrument().Insertion, start.Insertion);
  EXPECT_EQ(sim.GetInstrument().Yaw, start.Yaw);
  sim.GetToolPosition(p);
  EXPECT_NEAR(glm::length(dvec3(p[0], p[1], p[2]) - dvec3(0.015, 0.02, 0.06)), 0, 1e-12);
}

TEST(SimulationInstrument, WithoutAPortTheToolIsFree)
{
  Simulation sim;
  Scene(sim);
  std::string err;
  ASSERT_TRUE(sim.Set("instrument.port", "none", &err)) << err;
  ASSERT_TRUE(sim.Initialize(&err)) << err;
  EXPECT_FALSE(sim.HasPort());
}

TEST(SimulationInstrument, BadPortsAreNamed)
{
  {
    Simulation sim;
    Scene(sim);
    std::string err;
    ASSERT_TRUE(sim.Set("instrument.port", "middle", &err));
    EXPECT_FALSE(sim.Initialize(&err));
    EXPECT_NE(err.find("instrument.port names 'middle'"), std::string::npos) << err;
  }
  {
    // The port below the tool (the tool outside the wall).
    Simulation sim;
    Scene(sim);
    std::string err;
    ASSERT_TRUE(sim.Set("ports.right.axis", "0,0,1", &err));
    EXPECT_FALSE(sim.Initialize(&err));
    EXPECT_NE(err.find("not inside the wall of port 'right'"), std::string::npos) << err;
  }
  {
    // Too short to reach the tool.
    Simulation sim;
    Scene(sim);
    std::string err;
    ASSERT_TRUE(sim.Set("instrument.length", "0.05", &err));
    EXPECT_FALSE(sim.Initialize(&err));
    EXPECT_NE(err.find("more than instrument.length"), std::string::npos) << err;
  }
  {
    // A scope through a port the scene lacks; optics other than 0 or 30.
    Simulation sim;
    Scene(sim);
    std::string err;
    ASSERT_TRUE(sim.Set("scope.port", "umbilical", &err));
    EXPECT_FALSE(sim.Set("scope.angle", "45", &err));
    EXPECT_NE(err.find("0 or 30"), std::string::npos) << err;
    EXPECT_FALSE(sim.Initialize(&err));
    EXPECT_NE(err.find("scope.port names 'umbilical'"), std::string::npos) << err;
  }
  Simulation sim;
  std::string err;
  EXPECT_FALSE(sim.Set("ports.right.position", "1,2", &err));
  EXPECT_NE(err.find("ports.right.position"), std::string::npos) << err;
  EXPECT_FALSE(sim.Set("ports.right.axis", "0,0,0", &err));
  EXPECT_NE(err.find("non-zero axis"), std::string::npos) << err;
  EXPECT_FALSE(sim.Set("ports.right.colour", "red", &err));
  EXPECT_NE(err.find("unknown key"), std::string::npos) << err;
  EXPECT_FALSE(sim.Set("instrument.length", "-1", &err));
  EXPECT_NE(err.find("instrument.length"), std::string::npos) << err;
}

TEST(SimulationInstrument, SceneFileErrorsNameTheKeyAndTheFile)
{
  // Unknown key, wrong types, a short list: each names the key.
  std::string e = LoadError(R"({"instrument": {"port": "right", "colour": "red"}})");
  EXPECT_NE(e.find("instrument.colour"), std::string::npos) << e;
  e = LoadError(R"({"ports": {"right": {"position": "up"}}})");
  EXPECT_NE(e.find("ports.right.position"), std::string::npos) << e;
  e = LoadError(R"({"ports": {"right": {"position": [0, 0]}}})");
  EXPECT_NE(e.find("ports.right.position"), std::string::npos) << e;
  e = LoadError(R"({"ports": {"right": {"position": {"x": 1}}}})");
  EXPECT_NE(e.find("ports.right.position"), std::string::npos) << e;
  e = LoadError(R"({"instrument": {"length": [0.3]}})");
  EXPECT_NE(e.find("instrument.length"), std::string::npos) << e;
  e = LoadError(R"({"instrument": {"max_angle": true}})");
  EXPECT_NE(e.find("instrument.max_angle"), std::string::npos) << e;
  // A well-formed port list loads.
  const std::string path = ::testing::TempDir() + "hssInstrumentSceneOk.json";
  {
    std::ofstream f(path);
    f << R"({"ports": {"right": {"position": [0.01, 0.02, 0.3], "axis": [0, 0, -1]},
             "scope": {"position": [0, 0, 0.3]}}, "instrument": {"port": "right"}})";
  }
  Simulation sim;
  std::string err;
  ASSERT_TRUE(sim.LoadScene(path, &err)) << err;
  std::remove(path.c_str());
  const auto& ports = sim.Settings().Instrument.Ports;
  ASSERT_EQ(ports.size(), 2u);
  EXPECT_EQ(sim.Settings().Instrument.Port, "right");
  bool found = false;
  for (const auto& p : ports)
    if (p.Name == "right")
    {
      found = true;
      EXPECT_EQ(p.Position[2], 0.3);
      EXPECT_TRUE(p.HasPosition);
    }
  EXPECT_TRUE(found);
}

TEST(SimulationInstrument, TheGrasperHoldsWhatItClosesOnUnderItsForceLimit)
{
  Simulation sim;
  Scene(sim);
  std::string err;
  ASSERT_TRUE(sim.Set("instrument.grasp_radius", "0.004", &err)) << err;
  ASSERT_TRUE(sim.Set("instrument.grasp_force", "20", &err)) << err;
  ASSERT_TRUE(sim.Initialize(&err)) << err;
  EXPECT_EQ(sim.GetInstrumentKind(), "probe");
  // Down onto the block's top (z = 0.04): the tool's centre 2 mm above it.
  hss::port::Dof d = sim.GetInstrumentStart();
  d.Insertion += 0.018;
  sim.SetInstrument(d);
  for (int i = 0; i < 300; ++i)
    ASSERT_TRUE(sim.Step(1e-3)) << sim.GetLastError();
  // The probe does not grasp.
  EXPECT_EQ(sim.SetGrasp(true), 0);
  ASSERT_TRUE(sim.SetInstrumentKind("grasper"));
  EXPECT_FALSE(sim.SetInstrumentKind("laser"));
  const int held = sim.SetGrasp(true);
  ASSERT_GT(held, 0);
  // The held points: within the tool's radius (2 sqrt 3 mm) + 4 mm of its centre.
  double c[3];
  sim.GetToolPosition(c);
  const double* x = sim.GetOrganPoints(0);
  std::vector<std::int64_t> ids;
  for (std::int64_t v = 0; v < sim.GetOrganNumberOfPoints(0); ++v)
    if (glm::length(dvec3(x[3 * v], x[3 * v + 1], x[3 * v + 2]) - dvec3(c[0], c[1], c[2])) <=
      0.002 * std::sqrt(3.0) + 0.004)
      ids.push_back(v);
  EXPECT_EQ(static_cast<size_t>(held), ids.size());
  const double z0 = x[3 * ids[0] + 2];
  // Lift 3 mm slowly: the held points follow.
  d.Insertion -= 0.003;
  sim.SetInstrument(d);
  for (int i = 0; i < 500; ++i)
    ASSERT_TRUE(sim.Step(1e-3)) << sim.GetLastError();
  EXPECT_GT(sim.GetNumberOfGraspedPoints(), 0);
  EXPECT_GT(sim.GetOrganPoints(0)[3 * ids[0] + 2] - z0, 0.0015);
  // A jerk of 5 cm asks for more than the grasp force: everything slips.
  d.Insertion -= 0.05;
  sim.SetInstrument(d);
  ASSERT_TRUE(sim.Step(1e-3));
  ASSERT_TRUE(sim.Step(1e-3));
  EXPECT_EQ(sim.GetNumberOfGraspedPoints(), 0);
  // Opening lets go; Reset lets go.
  EXPECT_EQ(sim.SetGrasp(false), 0);
  sim.SetGrasp(true);
  sim.Reset();
  EXPECT_EQ(sim.GetNumberOfGraspedPoints(), 0);
}
