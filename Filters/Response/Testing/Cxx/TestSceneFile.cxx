// Simulation::LoadScene on scene files written by the test: explicit keys win
// over response.preset and tissue.stiffness whatever their order in the file,
// and every JSON type in every place is either a setting or a named error
// (never an exception).
#include "hssSimulation.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <unistd.h>

using namespace hss::response;

namespace
{
/// Writes `json` to a file of its own under the test's temporary directory.
std::string WriteScene(const std::string& json)
{
  static int count = 0;
  const std::string path = ::testing::TempDir() + "hssSceneFile_" + std::to_string(::getpid()) +
    "_" + std::to_string(count++) + ".json";
  std::ofstream f(path, std::ios::binary);
  f << json;
  return path;
}

/// LoadScene on `json`; the result, with the message in `error`. Fails the
/// test if LoadScene throws.
bool Load(Simulation& sim, const std::string& json, std::string& error)
{
  const std::string path = WriteScene(json);
  bool ok = false;
  error.clear();
  EXPECT_NO_THROW(ok = sim.LoadScene(path, &error)) << json.substr(0, 200);
  std::remove(path.c_str());
  return ok;
}

/// Expects `json` to be refused with a message containing each of `parts`.
void ExpectRefused(const std::string& json, std::initializer_list<const char*> parts)
{
  Simulation sim;
  std::string error;
  EXPECT_FALSE(Load(sim, json, error)) << json.substr(0, 200);
  std::cout << error << "\n";
  for (const char* part : parts)
  {
    EXPECT_NE(error.find(part), std::string::npos)
      << "scene " << json.substr(0, 200) << "\nmessage \"" << error << "\" does not name \"" << part
      << "\"";
  }
}

std::string ReadFile(const std::string& path)
{
  std::ifstream f(path);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

void Replace(std::string& s, const std::string& from, const std::string& to)
{
  const auto at = s.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  s.replace(at, from.size(), to);
}
}

TEST(SceneFile, PresetAloneSetsItsValues)
{
  Simulation sim;
  std::string e;
  ASSERT_TRUE(sim.Set("response.deformation", "penalty", &e)) << e;
  ASSERT_TRUE(sim.Set("force.threshold", "7", &e)) << e;
  ASSERT_TRUE(Load(sim, R"({"response": {"preset": "clinical"}})", e)) << e;
  const SimulationSettings& s = sim.Settings();
  EXPECT_EQ(s.ForceMap.ForceThreshold, 2.0);
  EXPECT_EQ(s.ForceMap.Mapping, ForceMapping::A3Norm);
  EXPECT_EQ(s.Deformation, DeformationResponse::Contact);
  EXPECT_EQ(s.Feedback, FeedbackResponse::Spring);
}

TEST(SceneFile, ExplicitKeysWinOverThePreset)
{
  // Nested, dotted at the top level, before and after the preset in the file.
  const char* scenes[] = {
    R"({"response": {"preset": "clinical", "deformation": "penalty", "feedback": "penalty"},
        "force": {"threshold": 1.0, "mapping": "A1"}})",
    R"({"force.threshold": 1.0, "force.mapping": "A1", "response.deformation": "penalty",
        "response.feedback": "penalty", "response.preset": "clinical"})",
    R"({"response.feedback": "penalty", "response.preset": "clinical",
        "response": {"deformation": "penalty"}, "force.mapping": "A1",
        "force": {"threshold": 1.0}})",
    R"({"Response": {"Preset": "clinical"}, "FORCE.THRESHOLD": 1.0, "force.mapping": "a1",
        "response.deformation": "penalty", "response.feedback": "penalty"})",
  };
  for (const char* json : scenes)
  {
    Simulation sim;
    std::string e;
    ASSERT_TRUE(Load(sim, json, e)) << e;
    const SimulationSettings& s = sim.Settings();
    EXPECT_EQ(s.ForceMap.ForceThreshold, 1.0) << json;
    EXPECT_EQ(s.ForceMap.Mapping, ForceMapping::A1) << json;
    EXPECT_EQ(s.Deformation, DeformationResponse::Penalty) << json;
    EXPECT_EQ(s.Feedback, FeedbackResponse::Penalty) << json;
  }
}

TEST(SceneFile, TrainingSceneEditedKeepsTheEdits)
{
  // The reproduction of issue 22: training.json with force.threshold 1.0 and
  // response.deformation penalty ran with 2.0 N and contact.
  std::string json = ReadFile(HSS_SOURCE_DIR "/Data/scenes/training.json");
  ASSERT_FALSE(json.empty());
  Replace(json, R"("threshold": 2.0)", R"("threshold": 1.0)");
  Replace(json, R"("preset": "clinical",)", R"("preset": "clinical", "deformation": "penalty",)");
  Simulation sim;
  std::string e;
  ASSERT_TRUE(Load(sim, json, e)) << e;
  const SimulationSettings& s = sim.Settings();
  EXPECT_EQ(s.ForceMap.ForceThreshold, 1.0);
  EXPECT_EQ(s.Deformation, DeformationResponse::Penalty);
  EXPECT_EQ(s.Feedback, FeedbackResponse::Spring); // from the preset
  EXPECT_EQ(s.ForceMap.Mapping, ForceMapping::A3Norm);
}

TEST(SceneFile, ExplicitStiffnessesWinOverTissueStiffness)
{
  // tissue.stiffness sets the three stiffnesses: like a preset, it yields to
  // the explicit ones (area and distance sort before it, volume after).
  Simulation sim;
  std::string e;
  ASSERT_TRUE(Load(sim,
    R"({"tissue": {"area_stiffness": 11, "distance_stiffness": 22, "stiffness": 3000,
        "volume_stiffness": 33}})",
    e))
    << e;
  EXPECT_EQ(sim.Settings().Tissue.AreaStiffness, 11);
  EXPECT_EQ(sim.Settings().Tissue.DistanceStiffness, 22);
  EXPECT_EQ(sim.Settings().Tissue.VolumeStiffness, 33);
  Simulation only;
  ASSERT_TRUE(Load(only, R"({"tissue": {"stiffness": 3000}})", e)) << e;
  EXPECT_EQ(only.Settings().Tissue.DistanceStiffness, 3000);
  EXPECT_EQ(only.Settings().Tissue.VolumeStiffness, 30000);
  EXPECT_EQ(only.Settings().Tissue.AreaStiffness, 1000);
}

TEST(SceneFile, SetAfterTheSceneWins)
{
  // What hss simulate and the app do with --set: Set() after LoadScene().
  Simulation sim;
  std::string e;
  ASSERT_TRUE(Load(sim,
    R"({"response": {"preset": "clinical", "deformation": "penalty"}, "force.threshold": 1.0})", e))
    << e;
  ASSERT_TRUE(sim.Set("force.threshold", "1.5", &e)) << e;
  ASSERT_TRUE(sim.Set("response.deformation", "spring", &e)) << e;
  EXPECT_EQ(sim.Settings().ForceMap.ForceThreshold, 1.5);
  EXPECT_EQ(sim.Settings().Deformation, DeformationResponse::Spring);
  // A preset given later on the command line is applied later, and wins.
  ASSERT_TRUE(sim.Set("response.preset", "clinical", &e)) << e;
  EXPECT_EQ(sim.Settings().ForceMap.ForceThreshold, 2.0);
  EXPECT_EQ(sim.Settings().Deformation, DeformationResponse::Contact);
}

TEST(SceneFile, ScalarsAndListsStillLoad)
{
  Simulation sim;
  std::string e;
  ASSERT_TRUE(Load(sim,
    R"({"meshes": {"organs": ["liver", "gall", 3, true]}, "tissue.damping": 0.1,
        "tissue.density": 1050, "tool.scripted": false, "tool.speed": 1e-3,
        "description": "x", "meshes.tool": "tool"})",
    e))
    << e;
  const SimulationSettings& s = sim.Settings();
  EXPECT_EQ(s.Organs, (std::vector<std::string>{ "liver", "gall", "3", "true" }));
  EXPECT_EQ(s.Tissue.Damping, 0.1);
  EXPECT_EQ(s.Tissue.Density, 1050);
  EXPECT_FALSE(s.ScriptedTool);
  EXPECT_EQ(s.ToolSpeed, 1e-3);
  Simulation one;
  ASSERT_TRUE(Load(one, R"({"meshes.organs": "kidney,tumour", "tissue": {}})", e)) << e;
  EXPECT_EQ(one.Settings().Organs, (std::vector<std::string>{ "kidney", "tumour" }));
}

TEST(SceneFile, ObjectsInArraysAreNamedErrors)
{
  // Both reproductions of issue 22 (Json::LogicError, exit 134, before).
  ExpectRefused(R"({"meshes": {"organs": [{"a": 1}, "tumour"]}})",
    { "meshes.organs[0]", "found an object", "expected a string, number or boolean" });
  ExpectRefused(R"({"tissue.damping": {"x": [1, {"y": 2}]}})",
    { "tissue.damping", "found an object", "expected a finite number" });
  ExpectRefused(R"({"tissue": {"other": {"x": [1, {"y": 2}]}}})",
    { "tissue.other.x[1]", "found an object", "expected a string, number or boolean" });
  ExpectRefused(R"({"meshes.organs": ["kidney", ["tumour"]]})",
    { "meshes.organs[1]", "found an array", "expected a string, number or boolean" });
  ExpectRefused(R"({"meshes.organs": ["kidney", null]})",
    { "meshes.organs[1]", "found null", "expected a string, number or boolean" });
}

TEST(SceneFile, ObjectsAndNullWhereAValueBelongsAreNamedErrors)
{
  ExpectRefused(
    R"({"tissue": {"damping": {"x": 1}}})", { "tissue.damping", "found an object", "expected" });
  ExpectRefused(R"({"response.preset": {}})", { "response.preset", "found an object" });
  ExpectRefused(R"({"meshes": {"organs": {"kidney": 1}}})", { "meshes.organs", "found an object" });
  ExpectRefused(R"({"tissue": {"damping": null}})", { "tissue.damping", "found null", "expected" });
  ExpectRefused(R"({"data.dir": null})", { "data.dir", "found null" });
  ExpectRefused(R"({"tissue": null})", { "tissue", "found null" });
}

TEST(SceneFile, WrongScalarTypesAreNamedErrors)
{
  ExpectRefused(R"({"tissue.damping": [1, 2]})",
    { "tissue.damping", "found an array", "expected a single value" });
  ExpectRefused(R"({"tissue.damping": true})",
    { "tissue.damping", "found a boolean", "expected a finite number" });
  ExpectRefused(
    R"({"tissue.damping": "soft"})", { "tissue.damping", "found a string", "expected a finite" });
  ExpectRefused(R"({"tool.scripted": 2})", { "tool.scripted", "found a number", "expected true" });
  ExpectRefused(R"({"meshes.organs": []})", { "meshes.organs", "found an array", "at least one" });
  ExpectRefused(R"({"no": {"such": 1}})", { "no.such", "unknown key" });
}

TEST(SceneFile, BadDocumentsAreNamedErrors)
{
  ExpectRefused(R"([1, 2])", { "not a JSON object" });
  ExpectRefused(R"("x")", { "not a JSON object" });
  ExpectRefused(R"({"a": )", { "not a JSON object" });
  // Deeper than the parser's nesting limit.
  ExpectRefused(std::string(5000, '[') + std::string(5000, ']'), { "not a JSON object" });
  ExpectRefused(
    "{\"a\": " + std::string(5000, '[') + std::string(5000, ']') + "}", { "not a JSON object" });
}

// Found by hss.response.fuzz.Scene: a string value with a NUL inside
// ("0.5\u0000") read as the number before the NUL.
TEST(SceneFile, ANulInsideANumberIsNoNumber)
{
  ExpectRefused(R"({"scene.scale": "0.5\u0000"})", { "scene.scale", "expected a finite number" });
  ExpectRefused(R"({"force.threshold": "1\u00002"})", { "force.threshold", "expected a finite" });
  Simulation sim;
  std::string error;
  ASSERT_TRUE(Load(sim, R"({"scene.scale": "0.5"})", error)) << error;
  EXPECT_EQ(sim.Settings().Scale, 0.5);
}

// Found by hss.response.fuzz.Scene: tissue.stiffness 1e308 set the volume
// stiffness (10x) to infinity.
TEST(SceneFile, TissueStiffnessWhoseVolumeStiffnessOverflowsIsRefused)
{
  ExpectRefused(R"({"tissue": {"stiffness": 1e308}})", { "tissue.stiffness", "10x" });
  Simulation sim;
  std::string error;
  ASSERT_TRUE(Load(sim, R"({"tissue": {"stiffness": 1e307}})", error)) << error;
  EXPECT_EQ(sim.Settings().Tissue.VolumeStiffness, 10 * 1e307);
}
