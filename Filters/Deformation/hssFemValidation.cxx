#include "hssFemValidation.h"

#include "hssTetModel.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace hss::deform::validation
{
using glm::dvec3;

namespace
{
constexpr double kGravity = 9.81;
constexpr double kDensity = 1000.0;
// The Hertz block: L = kHertzSize x the core's half-width, kHertzShells
// cells from the core to the block's edge (each about 1.45 x the last).
constexpr double kHertzSize = 20.0;
constexpr int kHertzShells = 8;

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

/// A pair of opposite preloaded one-sided anchors holding vertex v's motion
/// along n (they cancel at rest; stiffness 2 k within `preload` of it).
void HoldAlong(std::vector<Anchor>& anchors, const dvec3& rest, std::int64_t v, const dvec3& n,
  double k, double preload)
{
  for (double sign : { 1.0, -1.0 })
  {
    Anchor a;
    a.Vertex[0] = v;
    a.Weight[0] = 1;
    a.Type = Anchor::Normal;
    a.Direction = sign * n;
    a.Target = rest + preload * a.Direction;
    a.Stiffness = k;
    anchors.push_back(a);
  }
}

CaseResult NewCase(const std::string& name, const std::string& law, MaterialModel model, double E,
  double nu, double tolerance)
{
  CaseResult c;
  c.Case = name;
  c.Law = law;
  c.Model = model;
  c.YoungsModulus = E;
  c.PoissonRatio = nu;
  c.ToleranceRel = tolerance;
  return c;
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
  CaseResult c = NewCase(strain < 0 ? "compression" : "extension",
    "uniaxial nominal stress P = E * strain (Hooke's law of E, nu)", model, E, nu, 0.02);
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
    auto hold = [&](std::int64_t v, dvec3 n) { HoldAlong(anchors, x0[v], v, n, E * L, 1e-3 * L); };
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
  CaseResult c = NewCase("cantilever",
    "Euler-Bernoulli tip deflection under own weight q L^4 / (8 E I), q = rho g h^2, "
    "I = h^4 / 12",
    model, E, nu, 0.05);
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

void HertzBlock(int coreCells, int shellCells, double core, double size,
  std::vector<double>& points, std::vector<std::int64_t>& tets)
{
  const int n = coreCells + shellCells;
  Box(n, n, n, 1.0, points, tets);
  const double growth = std::log(size / core) / std::max(1, shellCells);
  for (size_t i = 0; i < points.size(); i += 3)
  {
    points[i + 2] -= n; // cell indices: [0, n]^2 x [-n, 0]
    const double rho =
      std::max({ std::fabs(points[i]), std::fabs(points[i + 1]), std::fabs(points[i + 2]) });
    const double scale =
      rho <= coreCells ? core / coreCells : core * std::exp(growth * (rho - coreCells)) / rho;
    for (int d = 0; d < 3; ++d)
    {
      points[i + d] *= scale;
    }
  }
}

CaseResult Hertz(MaterialModel model, double E, double nu, const std::vector<int>& resolutions,
  const std::vector<double>& depthsOverRadius)
{
  CaseResult c = NewCase("hertz",
    "Hertz contact of a frictionless rigid sphere on an elastic half-space: "
    "F = 4/3 E / (1 - nu^2) sqrt(R) d^(3/2)",
    model, E, nu, 0.10);
  const double R = 0.005;
  c.Radius = R;
  if (depthsOverRadius.empty())
  {
    return c;
  }
  const double dMax = depthsOverRadius.back() * R;
  const double core = 1.35 * std::sqrt(R * dMax); // 1.35 x the deepest contact radius
  const double L = core * kHertzSize;
  const double eStar = E / (1 - nu * nu);
  for (int n : resolutions)
  {
    if (n < 1)
    {
      continue;
    }
    bool allConverged = true;
    MeshResult r;
    r.Resolution = n;
    r.HMin = core / n;
    std::vector<double> pts;
    std::vector<std::int64_t> tets;
    HertzBlock(n, kHertzShells, core, L, pts, tets);
    const std::int64_t np = static_cast<std::int64_t>(pts.size() / 3);
    std::vector<std::uint8_t> fixed(np, 0);
    for (std::int64_t i = 0; i < np; ++i)
    {
      fixed[i] = pts[3 * i + 2] < -L * (1 - 1e-9);
    }
    TetModel m;
    if (!Build(m, pts, tets, fixed, FemMaterial(model, E, nu), r))
    {
      continue;
    }
    IntegratorSettings settings;
    settings.Tolerance = 1e-4; // inexact Newton: each step's CG loosely, Newton to 1e-6
    m.SetSettings(settings);
    const auto& x0 = m.RestPositions();
    // Symmetry planes x = 0 and y = 0: the normal displacement held, with a
    // stiffness of 10 E times the vertex's own cell size (from its lumped volume).
    std::vector<Anchor> symmetry;
    std::vector<std::int64_t> contact; // top-surface vertices the sphere may touch
    const double eps = 1e-9 * L;
    for (std::int64_t i = 0; i < np; ++i)
    {
      if (fixed[i])
      {
        continue;
      }
      const double size = std::cbrt(4.0 * m.Masses()[i] / kDensity);
      for (int axis = 0; axis < 2; ++axis)
      {
        if (std::fabs(x0[i][axis]) < eps)
        {
          dvec3 nrm(0.0);
          nrm[axis] = 1;
          HoldAlong(symmetry, x0[i], i, nrm, 10 * E * size, 0.1 * dMax);
        }
      }
      if (std::fabs(x0[i].z) < eps && std::hypot(x0[i].x, x0[i].y) < core)
      {
        contact.push_back(i);
      }
    }
    // Augmented Lagrangian: anchor j pushes along the sphere's normal at its
    // vertex with max(0, lambda_j + k (R - |p - c|)), lambda_j its last force.
    const double k = 10 * E * r.HMin;
    std::vector<double> lambda(contact.size(), 0.0);
    const auto t0 = std::chrono::steady_clock::now();
    double last = 0; // the last depth solved
    for (double dr : depthsOverRadius)
    {
      const double d = dr * R;
      if (last > 0)
      {
        // Start from the last depth's solution scaled to this one (the
        // Hertz displacements grow as d, the forces as d^1.5).
        for (std::int64_t i = 0; i < np; ++i)
        {
          m.Positions()[i] = x0[i] + (d / last) * (m.Positions()[i] - x0[i]);
        }
        for (double& l : lambda)
        {
          l *= std::pow(d / last, 1.5);
        }
      }
      last = d;
      const dvec3 centre(0, 0, R - d);
      double force = 0, previous = -1, penetration = 0;
      bool settled = false;
      for (int outer = 0; outer < 40 && !settled; ++outer)
      {
        std::vector<Anchor> anchors = symmetry;
        for (size_t j = 0; j < contact.size(); ++j)
        {
          const dvec3 p = m.Positions()[contact[j]] - centre;
          const double len = glm::length(p);
          Anchor a;
          a.Vertex[0] = contact[j];
          a.Weight[0] = 1;
          a.Type = Anchor::Normal;
          a.Direction = len > 1e-12 * R ? p / len : dvec3(0, 0, -1);
          a.Target = centre + (R + lambda[j] / k) * a.Direction;
          a.Stiffness = k;
          anchors.push_back(a);
        }
        m.SetAnchors(anchors);
        SolveReport rep;
        m.SolveStatic(nullptr, 30, 1e-4, 100000, &rep);
        r.NewtonIterations += rep.NewtonIterations;
        r.LinearIterations += rep.LinearIterations;
        allConverged = allConverged && rep.Converged;
        force = 0;
        penetration = 0;
        for (size_t j = 0; j < contact.size(); ++j)
        {
          const Anchor& a = anchors[symmetry.size() + j];
          const dvec3 f = m.AnchorForce(a);
          lambda[j] = glm::length(f);
          force -= 4 * f.z; // the quarter's share: the sphere takes the opposite force
          penetration = std::max(penetration, R - glm::length(m.Positions()[contact[j]] - centre));
        }
        settled = penetration <= 2e-3 * d && std::fabs(force - previous) <= 1e-3 * force;
        previous = force;
        ++r.ContactIterations;
      }
      allConverged = allConverged && settled;
      HertzSample s;
      s.Depth = d;
      s.Force = force;
      s.Expected = 4.0 / 3.0 * eStar * std::sqrt(R) * std::pow(d, 1.5);
      r.Samples.push_back(s);
      r.ErrorRel = std::max(r.ErrorRel, std::fabs(s.Force - s.Expected) / s.Expected);
    }
    r.CostMs =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    r.Converged = allConverged;
    r.Measured = r.Samples.back().Force;
    r.Expected = r.Samples.back().Expected;
    c.Meshes.push_back(r);
  }
  Finish(c);
  return c;
}
} // namespace hss::deform::validation
