// Simulation::Set reads its numbers with hss::ParseFiniteNumber (hssParse.h):
// the whole value, no blank before or after it. It used to skip a leading
// blank (" 0.5" was 0.5) while refusing a trailing one ("0.5 ").
#include "hssSimulation.h"

#include <gtest/gtest.h>

#include <string>

namespace
{
struct Case
{
  const char* Key;
  const char* Good;
  const char* Expected; ///< what the refusal says it expected
};
const Case kCases[] = {
  { "scene.scale", "0.5", "expected a finite number > 0" },
  { "tissue.damping", "2", "expected a finite number >= 0" },
  { "integrator.iterations", "12", "expected an integer in 1..10000" },
  { "tissue.poisson_ratio", "0.3", "expected a Poisson's ratio in (-1, 0.5)" },
  { "physics.rate_hz", "500", "expected a rate in 250..2000 Hz" },
  { "instrument.length", "0.3", "expected a finite number" },
};
} // namespace

TEST(SettingNumbers, ABlankBeforeOrAfterTheNumberIsRefusedAlike)
{
  for (const Case& c : kCases)
  {
    hss::response::Simulation sim;
    std::string error;
    EXPECT_TRUE(sim.Set(c.Key, c.Good, &error)) << c.Key << ": " << error;
    for (const std::string& pad : { std::string(" "), std::string("\t"), std::string("\n") })
    {
      for (const std::string& value : { pad + c.Good, c.Good + pad })
      {
        error.clear();
        EXPECT_FALSE(sim.Set(c.Key, value, &error)) << c.Key << "='" << value << "' accepted";
        EXPECT_NE(error.find(c.Expected), std::string::npos) << c.Key << ": " << error;
      }
    }
  }
}

TEST(SettingNumbers, TheValuesSetAreTheNumbersWritten)
{
  hss::response::Simulation sim;
  std::string error;
  ASSERT_TRUE(sim.Set("scene.scale", "0x1p-3", &error)) << error; // hexadecimal: 1/8
  EXPECT_EQ(sim.Settings().Scale, 0.125);
  ASSERT_TRUE(sim.Set("integrator.iterations", "1e2", &error)) << error;
  EXPECT_EQ(sim.Settings().Integrator.Iterations, 100);
  ASSERT_TRUE(sim.Set("cut.blade", "0, 0,0,0.01 ,0,0", &error)) << error; // spaces in lists
  EXPECT_EQ(sim.Settings().Cut.Blade[3], 0.01);
}
