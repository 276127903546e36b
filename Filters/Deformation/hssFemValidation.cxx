#include "hssFemValidation.h"

#include "hssTetModel.h"

#include <glm/geometric.hpp>

#include <chrono>
#include <cmath>

namespace hss::deform::validation
{
using glm::dvec3;

namespace
{
constexpr double kGravity = 9.81;
constexpr double kDensity = 1000.0;

Material FemMaterial(MaterialModel model, double E, double nu)
{
  Material m;
  m.Model = model;
  m.YoungsModulus = E;
  m.PoissonRatio = nu;
  m.Density = kDensity;
  m.Damping = 0;
  return m;
}

/// Solves `model` to equilibrium under `external`, filling the result's solver fields.
void Solve(TetModel& model, const std::vector<dvec3>& external, MeshResult& r)
{
  IntegratorSettings s;
  s.Tolerance = 1e-9; // CG relative residual per Newton step
  model.SetSettings(s);
  const auto t0 = std::chrono::steady_clock::now();
  SolveReport rep;
  model.SolveStatic(external.data(), 30, 1e-7, 100000, &rep);
  r.CostMs =
    std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  r.NewtonIterations = rep.NewtonIterations;
  r.LinearIterations = rep.LinearIterations;
  r.Converged = rep.Converged;
}

/// One body of the mesh; false when the model refuses it.
bool Build(TetModel& m, const std::vector<double>& pts, const std::vector<std::int64_t>& tets,
  const std::vector<std::uint8_t>& fixed, const Material& material, MeshResult& r)
{
  m.AddBody(pts.data(), static_cast<std::int64_t>(pts.size() / 3), tets.data(),
    static_cast<std::int64_t>(tets.size() / 4), material, fixed.data());
  r.Tets = static_cast<std::int64_t>(tets.size() / 4);
  return m.Finalize();
}

void Finish(CaseResult& c)
{
  c.Pass =
    !c.Meshes.empty() && c.Meshes.back().Converged && c.Meshes.back().ErrorRel <= c.ToleranceRel;
}
} // namespace

void Box(
  int nx, int ny, int nz, double h, std::vector<double>& points, std::vector<std::int64_t>& tets)
{
  points.clear();
  tets.clear();
  for (int k = 0; k <= nz; ++k)
  {
    for (int j = 0; j <= ny; ++j)
    {
      for (int i = 0; i <= nx; ++i)
      {
        points.insert(points.end(), { i * h, j * h, k * h });
      }
    }
  }
  auto id = [&](int i, int j, int k)
  { return static_cast<std::int64_t>(i + (nx + 1) * (j + (ny + 1) * k)); };
  static const int paths[6][3] = { { 0, 1, 2 }, { 0, 2, 1 }, { 1, 0, 2 }, { 1, 2, 0 }, { 2, 0, 1 },
    { 2, 1, 0 } };
  for (int k = 0; k < nz; ++k)
  {
    for (int j = 0; j < ny; ++j)
    {
      for (int i = 0; i < nx; ++i)
      {
        for (const auto& path : paths)
        {
          int c[3] = { i, j, k };
          tets.push_back(id(c[0], c[1], c[2]));
          for (int s = 0; s < 3; ++s)
          {
            ++c[path[s]];
            tets.push_back(id(c[0], c[1], c[2]));
          }
        }
      }
    }
  }
}

CaseResult Uniaxial(
  MaterialModel model, double E, double nu, double strain, const std::vector<int>& resolutions)
{
  CaseResult c;
  c.Case = strain < 0 ? "compression" : "extension";
  c.Law = "uniaxial nominal stress P = E * strain (Hooke's law of E, nu)";
  c.Model = model;
  c.YoungsModulus = E;
  c.PoissonRatio = nu;
  c.ToleranceRel = 0.02;
  const double L = 0.01, P = E * strain;
  for (int n : resolutions)
  {
    MeshResult r;
    r.Resolution = n;
    std::vector<double> pts;
    std::vector<std::int64_t> tets;
    Box(n, n, n, L / n, pts, tets);
    const std::int64_t np = static_cast<std::int64_t>(pts.size() / 3);
    std::vector<std::uint8_t> fixed(np, 0);
    for (std::int64_t i = 0; i < np; ++i)
    {
      for (int d = 0; d < 3; ++d)
      {
        pts[3 * i + d] -= L / 2; // centred: the fixed centre vertex stays put
      }
      fixed[i] =
        std::fabs(pts[3 * i]) + std::fabs(pts[3 * i + 1]) + std::fabs(pts[3 * i + 2]) < 1e-9 * L;
    }
    TetModel m;
    if (!Build(m, pts, tets, fixed, FemMaterial(model, E, nu), r))
    {
      continue;
    }
    // The traction P on the faces z = +-L/2 as consistent nodal forces (A / 3 per corner).
    std::vector<dvec3> ext(np, dvec3(0.0));
    const auto& x0 = m.RestPositions();
    for (const auto& tri : m.BodySurface(0))
    {
      const double z = x0[tri[0]].z;
      if (std::fabs(std::fabs(z) - L / 2) > 1e-9 * L || std::fabs(x0[tri[1]].z - z) > 1e-9 * L ||
        std::fabs(x0[tri[2]].z - z) > 1e-9 * L)
      {
        continue;
      }
      const double area =
        0.5 * glm::length(glm::cross(x0[tri[1]] - x0[tri[0]], x0[tri[2]] - x0[tri[0]]));
      for (int k = 0; k < 3; ++k)
      {
        ext[tri[k]].z += (z > 0 ? 1.0 : -1.0) * P * area / 3.0;
      }
    }
    // Rotations about the fixed centre would be free (and, under compressive
    // dead loads, unstable): preloaded pairs of opposite one-sided anchors
    // hold x and y of the two axial end vertices and y of one lateral
    // vertex. Uniaxial stress moves none of them in those directions, so
    // the pairs cancel exactly at the solution.
    std::vector<Anchor> anchors;
    auto hold = [&](std::int64_t v, dvec3 n)
    {
      for (double sign : { 1.0, -1.0 })
      {
        Anchor a;
        a.Vertex[0] = v;
        a.Weight[0] = 1;
        a.Type = Anchor::Normal;
        a.Direction = sign * n;
        a.Target = x0[v] + 1e-3 * L * a.Direction;
        a.Stiffness = E * L;
        anchors.push_back(a);
      }
    };
    for (std::int64_t i = 0; i < np; ++i)
    {
      const dvec3& p = x0[i];
      const bool axis = std::fabs(p.x) < 1e-9 * L && std::fabs(p.y) < 1e-9 * L;
      if (axis && std::fabs(std::fabs(p.z) - L / 2) < 1e-9 * L)
      {
        hold(i, dvec3(1, 0, 0));
        hold(i, dvec3(0, 1, 0));
      }
      if (std::fabs(p.x - L / 2) < 1e-9 * L && std::fabs(p.y) < 1e-9 * L &&
        std::fabs(p.z) < 1e-9 * L)
      {
        hold(i, dvec3(0, 1, 0));
      }
    }
    m.SetAnchors(anchors);
    Solve(m, ext, r);
    double top = 0, bottom = 0;
    int nt = 0, nb = 0;
    for (std::int64_t i = 0; i < np; ++i)
    {
      if (std::fabs(x0[i].z - L / 2) < 1e-9 * L)
        top += m.Positions()[i].z, ++nt;
      else if (std::fabs(x0[i].z + L / 2) < 1e-9 * L)
        bottom += m.Positions()[i].z, ++nb;
    }
    const double eps = (top / nt - bottom / nb) / L - 1.0;
    r.Measured = P;
    r.Expected = E * eps;
    r.ErrorRel = std::fabs(r.Measured - r.Expected) / std::fabs(r.Expected);
    c.Meshes.push_back(r);
  }
  Finish(c);
  return c;
}

CaseResult Cantilever(MaterialModel model, double E, double nu, const std::vector<int>& resolutions)
{
  CaseResult c;
  c.Case = "cantilever";
  c.Law = "Euler-Bernoulli tip deflection under own weight q L^4 / (8 E I), q = rho g h^2, "
          "I = h^4 / 12";
  c.Model = model;
  c.YoungsModulus = E;
  c.PoissonRatio = nu;
  c.ToleranceRel = 0.05;
  const double h = 0.01, L = 10 * h;
  const double q = kDensity * kGravity * h * h, I = h * h * h * h / 12.0;
  for (int n : resolutions)
  {
    MeshResult r;
    r.Resolution = n;
    std::vector<double> pts;
    std::vector<std::int64_t> tets;
    Box(10 * n, n, n, h / n, pts, tets);
    const std::int64_t np = static_cast<std::int64_t>(pts.size() / 3);
    std::vector<std::uint8_t> fixed(np, 0);
    for (std::int64_t i = 0; i < np; ++i)
    {
      fixed[i] = pts[3 * i] < 1e-9 * h;
    }
    TetModel m;
    if (!Build(m, pts, tets, fixed, FemMaterial(model, E, nu), r))
    {
      continue;
    }
    std::vector<dvec3> ext(np);
    for (std::int64_t i = 0; i < np; ++i)
    {
      ext[i] = dvec3(0, 0, -kGravity * m.Masses()[i]);
    }
    Solve(m, ext, r);
    double tip = 0;
    int count = 0;
    for (std::int64_t i = 0; i < np; ++i)
    {
      if (std::fabs(m.RestPositions()[i].x - L) < 1e-9 * L)
      {
        tip += m.RestPositions()[i].z - m.Positions()[i].z;
        ++count;
      }
    }
    r.Measured = tip / count;
    r.Expected = q * L * L * L * L / (8 * E * I);
    r.ErrorRel = std::fabs(r.Measured - r.Expected) / r.Expected;
    c.Meshes.push_back(r);
  }
  Finish(c);
  return c;
}
} // namespace hss::deform::validation
