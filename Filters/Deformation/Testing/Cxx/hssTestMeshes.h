// Small tetrahedral meshes built in code for unit tests (no generated data).
#ifndef hssTestMeshes_h
#define hssTestMeshes_h

#include <cstdint>
#include <vector>

namespace hss::test
{
struct TetMesh
{
  std::vector<double> Points;     // 3 per point
  std::vector<std::int64_t> Tets; // 4 per tet
  std::int64_t NumberOfPoints() const { return static_cast<std::int64_t>(Points.size() / 3); }
  std::int64_t NumberOfTets() const { return static_cast<std::int64_t>(Tets.size() / 4); }
};

/// An n x n x n block of cubes (edge h, lower corner at origin), 6 tets per cube.
inline TetMesh CubeOfTets(int n, double h, double ox = 0, double oy = 0, double oz = 0)
{
  TetMesh m;
  const int p = n + 1;
  for (int k = 0; k < p; ++k)
  {
    for (int j = 0; j < p; ++j)
    {
      for (int i = 0; i < p; ++i)
      {
        m.Points.push_back(ox + i * h);
        m.Points.push_back(oy + j * h);
        m.Points.push_back(oz + k * h);
      }
    }
  }
  auto id = [p](int i, int j, int k) { return static_cast<std::int64_t>(i + p * (j + p * k)); };
  // Kuhn subdivision of each cube along the main diagonal 0 -> 7.
  static const int paths[6][3] = { { 0, 1, 2 }, { 0, 2, 1 }, { 1, 0, 2 }, { 1, 2, 0 }, { 2, 0, 1 },
    { 2, 1, 0 } };
  for (int k = 0; k < n; ++k)
  {
    for (int j = 0; j < n; ++j)
    {
      for (int i = 0; i < n; ++i)
      {
        for (const auto& path : paths)
        {
          int c[3] = { i, j, k };
          std::int64_t v[4];
          v[0] = id(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s)
          {
            ++c[path[s]];
            v[s + 1] = id(c[0], c[1], c[2]);
          }
          m.Tets.insert(m.Tets.end(), v, v + 4);
        }
      }
    }
  }
  return m;
}
} // namespace hss::test

#endif
