// Every scene of Data/scenes loads and initialises on the generated meshes
// (hss data), and the trainer's scenes say what their task and port are.
#include "hssSimulation.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>

using hss::response::Simulation;

TEST(Scenes, EverySceneLoadsAndInitialises)
{
  const char* data = std::getenv("HSS_TEST_DATA_DIR");
  ASSERT_NE(data, nullptr) << "HSS_TEST_DATA_DIR is not set";
  std::set<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(HSS_SCENES_DIR))
  {
    if (e.path().extension() != ".json")
      continue;
    Simulation sim;
    std::string err;
    ASSERT_TRUE(sim.LoadScene(e.path().string(), &err)) << err;
    ASSERT_TRUE(sim.Set("data.dir", data, &err)) << err;
    ASSERT_TRUE(sim.Initialize(&err)) << e.path() << ": " << err;
    ASSERT_TRUE(sim.Step(1e-3)) << e.path() << ": " << sim.GetLastError();
    const std::string name = e.path().stem().string();
    names.insert(name);
    const auto& s = sim.Settings();
    if (name == "palpation" || name == "excision")
    {
      EXPECT_TRUE(sim.HasPort()) << name;
      EXPECT_EQ(s.Task.Type, name);
      EXPECT_EQ(sim.GetOrganName(1), "tumour");
    }
    if (name == "excision")
    {
      EXPECT_EQ(sim.GetOrganName(0), "kidney_fine");
      EXPECT_NE(sim.GetOrganCutter(0), nullptr);
      EXPECT_EQ(sim.GetInstrumentKind(), "scalpel");
    }
    if (name == "palpation")
    {
      EXPECT_EQ(s.Scope.Port, "scope");
      EXPECT_EQ(s.Scope.Angle, 30);
    }
    if (name == "figure7")
      EXPECT_EQ(s.Task.Type, "figure7");
  }
  for (const char* required : { "training", "incision", "palpation", "excision", "figure7" })
    EXPECT_EQ(names.count(required), 1u) << required;
}
