// Small tetrahedral meshes for the collision tests.
#ifndef hssCollisionTestMeshes_h
#define hssCollisionTestMeshes_h

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <cstdint>
#include <random>
#include <vector>

namespace hss::test
{
struct Mesh
{
  std::vector<double> Points;
  std::vector<std::int64_t> Tets;
  std::int64_t NumberOfPoints() const { return static_cast<std::int64_t>(this->Points.size() / 3); }
  std::int64_t NumberOfTets() const { return static_cast<std::int64_t>(this->Tets.size() / 4); }
};

/// A cube of n x n x n vertices spanning [0, size]^3, each cell cut into the
/// 6 tets around its main diagonal (conforming between cells).
inline Mesh CubeMesh(int n, double size)
{
  Mesh m;
  const double h = size / (n - 1);
  auto id = [n](int i, int j, int k)
  { return i + std::int64_t{ n } * (j + std::int64_t{ n } * k); };
  for (int k = 0; k < n; ++k)
  {
    for (int j = 0; j < n; ++j)
    {
      for (int i = 0; i < n; ++i)
      {
        m.Points.insert(m.Points.end(), { i * h, j * h, k * h });
      }
    }
  }
  for (int k = 0; k + 1 < n; ++k)
  {
    for (int j = 0; j + 1 < n; ++j)
    {
      for (int i = 0; i + 1 < n; ++i)
      {
        const std::int64_t v[8] = { id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k),
          id(i, j + 1, k), id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1),
          id(i, j + 1, k + 1) };
        // Paths from v0 to v6 through the cube: each gives one tet.
        const int paths[6][2] = { { 1, 2 }, { 2, 3 }, { 3, 7 }, { 7, 4 }, { 4, 5 }, { 5, 1 } };
        for (const auto& p : paths)
        {
          std::int64_t t[4] = { v[0], v[p[0]], v[p[1]], v[6] };
          // Orient positively.
          const double* a = &m.Points[3 * t[0]];
          const double* b = &m.Points[3 * t[1]];
          const double* c = &m.Points[3 * t[2]];
          const double* d = &m.Points[3 * t[3]];
          const glm::dvec3 e1(b[0] - a[0], b[1] - a[1], b[2] - a[2]);
          const glm::dvec3 e2(c[0] - a[0], c[1] - a[1], c[2] - a[2]);
          const glm::dvec3 e3(d[0] - a[0], d[1] - a[1], d[2] - a[2]);
          if (glm::dot(glm::cross(e1, e2), e3) < 0)
          {
            std::swap(t[1], t[2]);
          }
          m.Tets.insert(m.Tets.end(), t, t + 4);
        }
      }
    }
  }
  return m;
}

/// Applies x -> R (s x) + t with a random rotation.
inline void RandomRigid(Mesh& m, std::mt19937_64& rng, double scale, double offsetRange)
{
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  glm::dvec3 axis(u(rng), u(rng), u(rng));
  if (glm::length(axis) < 1e-3)
  {
    axis = glm::dvec3(0, 0, 1);
  }
  const double angle = 3.14159265358979 * u(rng);
  const glm::dmat4 r = glm::rotate(glm::dmat4(1.0), angle, glm::normalize(axis));
  const glm::dvec3 t(u(rng) * offsetRange, u(rng) * offsetRange, u(rng) * offsetRange);
  for (size_t i = 0; i < m.Points.size(); i += 3)
  {
    const glm::dvec4 p(m.Points[i] * scale, m.Points[i + 1] * scale, m.Points[i + 2] * scale, 1);
    const glm::dvec4 q = r * p;
    m.Points[i] = q.x + t.x;
    m.Points[i + 1] = q.y + t.y;
    m.Points[i + 2] = q.z + t.z;
  }
}

/// Swaps two ids of every tet: all tets become inverted (negative volume).
inline void Invert(Mesh& m)
{
  for (size_t i = 0; i < m.Tets.size(); i += 4)
  {
    std::swap(m.Tets[i + 1], m.Tets[i + 2]);
  }
}
} // namespace hss::test

#endif
