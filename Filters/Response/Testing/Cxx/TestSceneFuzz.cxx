// Fuzz test of the scene file loader (Simulation::LoadScene and the Set()
// keys it applies) on mutants of Data/scenes/training.json and small scenes
// of dotted keys, arrays and strings. The scenes are written to a memfd and
// loaded through /proc/self/fd (LoadScene reads files; nothing touches the
// disk). Oracles: no exception; a refused scene says why, naming the file;
// an accepted one has every setting in its documented range, and each
// numeric key that the scene names once (found here by walking the JSON
// with jsoncpp, keys case-folded) holds exactly the scene's number: a JSON
// number, or a string that is wholly a number (a string that is not, e.g.
// "1\u00002", must be refused).
#include "hssFuzz.h"
#include "hssSimulation.h"

#include <vtk_jsoncpp.h>

#include <sys/mman.h>
#include <unistd.h>

#include <cctype>
#include <cmath>
#include <map>

using namespace hss::response;

namespace
{
/// Leaves of the JSON as lower-case dotted keys (every occurrence).
void Leaves(
  const Json::Value& v, const std::string& prefix, std::multimap<std::string, Json::Value>& out)
{
  if (v.isObject())
  {
    for (const auto& name : v.getMemberNames())
    {
      std::string k = name;
      for (char& c : k)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      Leaves(v[name], prefix.empty() ? k : prefix + "." + k, out);
    }
  }
  else
    out.emplace(prefix, v);
}

struct NumericKey
{
  const char* Key;
  double SimulationSettings::*Field;
};

void CheckSettings(const std::string& text, const SimulationSettings& s)
{
  auto range = [](const char* what, double v, double lo, double hi, bool openLow)
  {
    if (!std::isfinite(v) || v > hi || v < lo || (openLow && v == lo))
      hss::fuzz::Fail(std::string(what) + " = " + std::to_string(v) + " is out of its range");
  };
  const double inf = HUGE_VAL;
  range("scene.scale", s.Scale, 0, inf, true);
  range("tissue.density", s.Tissue.Density, 0, inf, true);
  range("tissue.distance_stiffness", s.Tissue.DistanceStiffness, 0, inf, false);
  range("tissue.volume_stiffness", s.Tissue.VolumeStiffness, 0, inf, false);
  range("tissue.area_stiffness", s.Tissue.AreaStiffness, 0, inf, false);
  range("tissue.damping", s.Tissue.Damping, 0, inf, false);
  range("integrator.iterations", s.Integrator.Iterations, 1, 10000, false);
  range("integrator.substeps", s.Integrator.Substeps, 1, 10000, false);
  range("integrator.tolerance", s.Integrator.Tolerance, 0, inf, true);
  range("response.step_amount", s.Backtrack.StepAmount, 0, 60, false);
  range("response.contact_iterations", s.ContactIterations, 1, 100000, false);
  range("force.threshold", s.ForceMap.ForceThreshold, 0, inf, true);
  range("force.common_force", s.ForceMap.CommonForce, 0, inf, true);
  range("physics.rate_hz", s.PhysicsRateHz, 250, 2000, false);
  range("tool.speed", s.ToolSpeed, 0, inf, false);
  if (s.Organs.empty())
    hss::fuzz::Fail("no organs");

  Json::Value root;
  Json::CharReaderBuilder b;
  std::string errs;
  std::unique_ptr<Json::CharReader> r(b.newCharReader());
  if (!r->parse(text.data(), text.data() + text.size(), &root, &errs))
  {
    hss::fuzz::Fail("the scene was accepted, jsoncpp here does not parse it: " + errs);
    return;
  }
  std::multimap<std::string, Json::Value> leaves;
  Leaves(root, "", leaves);
  static const NumericKey keys[] = { { "scene.scale", &SimulationSettings::Scale },
    { "tumour.stiffness_factor", &SimulationSettings::TumourStiffnessFactor },
    { "tumour.attach_stiffness", &SimulationSettings::AttachStiffness },
    { "response.penalty_stiffness", &SimulationSettings::PenaltyStiffness },
    { "response.penalty_damping", &SimulationSettings::PenaltyDamping },
    { "response.spring_stiffness", &SimulationSettings::SpringStiffness },
    { "response.max_substep", &SimulationSettings::MaxSubstep },
    { "tool.speed", &SimulationSettings::ToolSpeed },
    { "tool.travel", &SimulationSettings::ToolTravel },
    { "physics.rate_hz", &SimulationSettings::PhysicsRateHz },
    { "haptic.damping", &SimulationSettings::HapticDamping } };
  for (const NumericKey& k : keys)
  {
    if (leaves.count(k.Key) != 1)
      continue;
    const Json::Value& v = leaves.find(k.Key)->second;
    double want = 0;
    if (v.isNumeric())
      want = v.asDouble();
    else if (v.isString())
    {
      const std::string str = v.asString();
      char* end = nullptr;
      want = std::strtod(str.c_str(), &end);
      if (str.empty() || end != str.c_str() + str.size())
      {
        hss::fuzz::Fail(std::string(k.Key) + ": the string '" + hss::fuzz::detail::Escape(str) +
          "' is not a number, and was accepted");
        continue;
      }
    }
    else
      continue; // booleans: refused by Set, or a shorthand's business
    if (s.*k.Field != want)
      hss::fuzz::Fail(std::string(k.Key) + " is " + std::to_string(s.*k.Field) +
        ", the scene says " + std::to_string(want));
  }
}
} // namespace

int main(int argc, char** argv)
{
  const auto opt = hss::fuzz::ParseArgs(argc, argv);
  const int fd = memfd_create("hss-scene-fuzz", 0);
  if (fd < 0)
  {
    std::perror("memfd_create");
    return 2;
  }
  const std::string path = "/proc/self/fd/" + std::to_string(fd);
  std::vector<std::string> dict = { "{", "}", "[", "]", "\"", ":", ",", "null", "true", "false",
    "{}", "[]", "\"\\u0000\"", "\\u0000", "\\ud800", "\"a\": ", "1e999", "-0.0", "//", "/*",
    std::string(1200, '['), std::string(1200, '{') };
  for (const char* k :
    { "data.dir", "meshes.organs", "meshes.tool", "response.preset", "tissue.stiffness",
      "integrator", "integrator.method", "force.threshold", "force.mapping", "response.deformation",
      "collision.method", "haptic.server", "physics.pin", "tool.scripted", "response.step_amount",
      "response.contact_iterations", "FORCE", "Tissue" })
    dict.push_back(std::string("\"") + k + "\": ");
  const int rc = hss::fuzz::Run(
    "scene", opt,
    { hss::fuzz::ReadFile(HSS_SOURCE_DIR "/Data/scenes/training.json"),
      "{\"force.threshold\": 1.5, \"response.preset\": \"clinical\", \"scene.scale\": \"0.5\"}",
      "{\"meshes\": {\"organs\": [\"liver\", 1, true]}, \"tissue\": {\"stiffness\": 2e3}}",
      "{\"integrator\": {\"method\": \"implicit\", \"iterations\": 3}, \"physics\": "
      "{\"rate_hz\": 500, \"pin\": false}, \"haptic\": {\"damping\": 0, \"server\": \"none\"}}",
      "{\"Response\": {\"Deformation\": \"SPRING\", \"step_amount\": 60, \"epsilon\": 1e-9}, "
      "\"tool\": {\"scripted\": \"off\", \"speed\": 0.02}, \"data.dir\": \"meshes\"}" },
    dict,
    [&](const std::string& text)
    {
      if (::ftruncate(fd, 0) != 0 ||
        ::pwrite(fd, text.data(), text.size(), 0) != static_cast<ssize_t>(text.size()))
      {
        hss::fuzz::Fail("cannot write the memfd");
        return false;
      }
      Simulation sim;
      std::string error;
      if (!sim.LoadScene(path, &error))
      {
        if (error.find(path) == std::string::npos)
          hss::fuzz::Fail("the message does not name the file: " + error);
        return false;
      }
      CheckSettings(text, sim.Settings());
      return true;
    },
    0.01, 0.01);
  ::close(fd);
  return rc;
}
