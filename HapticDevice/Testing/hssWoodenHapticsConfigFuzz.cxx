// Fuzz test of the WoodenHaptics configuration reader
// (woodenhaptics::ParseConfig) on mutants of JSON files of its keys.
// Oracles: no exception; a rejected input leaves the configuration as it
// was and says why; an accepted one gives finite values, each key that the
// text names (found here by a plain text search) the only place a value may
// differ from the defaults, and the positive keys > 0.
#include "hssFuzz.h"
#include "hssWoodenHaptics.h"

#include <cmath>
#include <cstring>

using namespace hss::haptic;

namespace
{
constexpr size_t kFields = sizeof(woodenhaptics::Config) / sizeof(double);

const double* Values(const woodenhaptics::Config& c)
{
  return reinterpret_cast<const double*>(&c);
}

std::string Json(const std::vector<std::pair<std::string, std::string>>& kv)
{
  std::string s = "{\n";
  for (size_t i = 0; i < kv.size(); ++i)
    s += "  \"" + kv[i].first + "\": " + kv[i].second + (i + 1 < kv.size() ? ",\n" : "\n");
  return s + "}\n";
}

bool Target(const std::string& text)
{
  woodenhaptics::Config c;
  std::memset(&c, 0, sizeof(c));
  c.GConstant = -123.0; // a value no accepted file can leave
  const woodenhaptics::Config before = c;
  std::string error;
  if (!woodenhaptics::ParseConfig(text, c, error))
  {
    if (error.empty())
      hss::fuzz::Fail("rejected without an error");
    if (std::memcmp(&c, &before, sizeof(c)) != 0)
      hss::fuzz::Fail("a rejected file changed the configuration");
    return false;
  }
  const woodenhaptics::Config d = woodenhaptics::DefaultConfig();
  const auto& keys = woodenhaptics::ConfigKeys();
  for (size_t i = 0; i < kFields; ++i)
    if (!std::isfinite(Values(c)[i]))
      hss::fuzz::Fail("an accepted file gives a non-finite value");
  // Keys are laid out in the struct's order (hssWoodenHaptics.h).
  if (keys.size() != kFields)
    hss::fuzz::Fail("ConfigKeys() has " + std::to_string(keys.size()) + " keys for " +
      std::to_string(kFields) + " fields");
  for (size_t i = 0; i < keys.size() && i < kFields; ++i)
  {
    const bool named = text.find("\"" + keys[i] + "\"") != std::string::npos;
    if (!named && Values(c)[i] != Values(d)[i])
      hss::fuzz::Fail(keys[i] + " changed without being in the file");
  }
  for (int a = 0; a < 3; ++a)
    if (!(c.DiameterCapstan[a] > 0 && c.DiameterBody[a] > 0 && c.CountsPerRev[a] > 0 &&
          c.TorqueConstant[a] > 0))
      hss::fuzz::Fail("an accepted file has a diameter, torque constant or cpr <= 0");
  return true;
}
} // namespace

int main(int argc, char** argv)
{
  const auto opt = hss::fuzz::ParseArgs(argc, argv);
  const woodenhaptics::Config d = woodenhaptics::DefaultConfig();
  const auto& keys = woodenhaptics::ConfigKeys();
  std::vector<std::pair<std::string, std::string>> all;
  for (size_t i = 0; i < keys.size() && i < kFields; ++i)
  {
    char v[32];
    std::snprintf(v, sizeof(v), "%.17g", Values(d)[i]);
    all.emplace_back(keys[i], v);
  }
  const std::vector<std::pair<std::string, std::string>> some = { { "diameter_capstan_a",
                                                                    "0.0093" },
    { "workspace_origin_x", "-0.02" }, { "max_linear_force", "8" }, { "cpr_encoder_b", "4000" } };
  std::vector<std::string> dict = { "{", "}", "[", "]", "\"", ":", ",", "null", "true", "false",
    "\"\\u0000\"", "1e999", "-0.0", "//", "/*", "\"x\": 1", std::string(1100, '['),
    "{\"a\": {\"a\": {\"a\": {\"a\": {\"a\": {\"a\": {\"a\": {\"a\": " };
  for (const auto& k : keys)
    dict.push_back("\"" + k + "\"");
  return hss::fuzz::Run("woodenhaptics-config", opt, { Json(all), Json(some), "{}" }, dict, Target);
}
