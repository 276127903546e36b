// The cutting tests' mesh: a box of n^3 cubes of side L/n, 6 tets each (the
// Kuhn split around each cube's main diagonal, conforming), positively
// oriented, with its minimum corner at `origin`.
#ifndef hssCutTestMesh_h
#define hssCutTestMesh_h

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <cstdint>
#include <utility>
#include <vector>

namespace hss::cut::test
{
struct Mesh
{
  std::vector<double> Points;
  std::vector<std::int64_t> Tets;
};

inline Mesh Block(int n, double L, glm::dvec3 origin = glm::dvec3(0.0))
{
  Mesh m;
  const double h = L / n;
  auto id = [n](int i, int j, int k)
  { return (static_cast<std::int64_t>(k) * (n + 1) + j) * (n + 1) + i; };
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i)
        m.Points.insert(m.Points.end(), { origin.x + i * h, origin.y + j * h, origin.z + k * h });
  auto P = [&m](std::int64_t q)
  { return glm::dvec3(m.Points[3 * q], m.Points[3 * q + 1], m.Points[3 * q + 2]); };
  const int perms[6][3] = { { 0, 1, 2 }, { 0, 2, 1 }, { 1, 0, 2 }, { 1, 2, 0 }, { 2, 0, 1 },
    { 2, 1, 0 } };
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        for (const auto& p : perms)
        {
          int c[3] = { i, j, k };
          std::int64_t v[4] = { id(i, j, k), 0, 0, 0 };
          for (int s = 0; s < 3; ++s)
          {
            c[p[s]] += 1;
            v[s + 1] = id(c[0], c[1], c[2]);
          }
          if (glm::dot(glm::cross(P(v[1]) - P(v[0]), P(v[2]) - P(v[0])), P(v[3]) - P(v[0])) < 0)
            std::swap(v[2], v[3]);
          m.Tets.insert(m.Tets.end(), v, v + 4);
        }
  return m;
}
} // namespace hss::cut::test

#endif
