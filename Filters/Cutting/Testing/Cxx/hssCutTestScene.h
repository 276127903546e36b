// The simulation tests' scene: a 4 cm block of tets (hssCutTestMesh.h) with
// its bottom fixed, as organ "block", and a 4 mm tool cube above it.
#ifndef hssCutTestScene_h
#define hssCutTestScene_h

#include "hssCutTestMesh.h"
#include "hssSimulation.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace hss::cut::test
{
using SceneKeys = std::vector<std::pair<std::string, std::string>>;

/// The block (cells^3 cubes, minimum corner at the origin, the points at
/// z = 0 fixed) and the tool cube centred at (0.015, 0.020, 0.060), then the
/// scene keys `keys`; a key the simulation refuses fails the test, naming it.
inline void BlockAndTool(hss::response::Simulation& sim, int cells, const SceneKeys& keys)
{
  const Mesh organ = Block(cells, 0.04, { 0, 0, 0 });
  std::vector<std::uint8_t> fixed(organ.Points.size() / 3, 0);
  for (size_t i = 0; i < fixed.size(); ++i)
    fixed[i] = organ.Points[3 * i + 2] < 1e-12 ? 1 : 0;
  sim.Settings().Organs = { "block" };
  sim.AddOrgan("block", organ.Points, organ.Tets, fixed);
  const Mesh tool = Block(1, 0.004, { 0.013, 0.018, 0.058 });
  sim.SetTool(tool.Points, tool.Tets);
  std::string err;
  for (const auto& [k, v] : keys)
    ASSERT_TRUE(sim.Set(k, v, &err)) << k << ": " << err;
}
} // namespace hss::cut::test

#endif
