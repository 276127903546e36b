#include "hssDataDense.h"

#include "hssDataBlocks.h"

#include "vtkUnstructuredGrid.h"

#include <cmath>
#include <cstdio>

namespace hss::data
{
namespace
{
/// A JSON array of three numbers.
Json::Value Triple(double x, double y, double z)
{
  Json::Value v(Json::arrayValue);
  for (const double c : { x, y, z })
  {
    v.append(c);
  }
  return v;
}

/// Rotates the points about `centre` by `angleDeg` about `axis` (Rodrigues),
/// then moves them by `move`. False for a zero or non-finite axis.
bool RotateAboutAxis(vtkUnstructuredGrid* grid, const double centre[3], const Json::Value& axis,
  double angleDeg, const double move[3])
{
  double u[3] = { axis[0].asDouble(), axis[1].asDouble(), axis[2].asDouble() };
  const double len = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
  if (!(len > 0) || !std::isfinite(len) || !std::isfinite(angleDeg))
  {
    return false;
  }
  for (double& x : u)
  {
    x /= len;
  }
  const double a = angleDeg * std::acos(-1.0) / 180.0;
  const double c = std::cos(a);
  const double s = std::sin(a);
  const double t = 1 - c;
  const double r[3][3] = {
    { c + u[0] * u[0] * t, u[0] * u[1] * t - u[2] * s, u[0] * u[2] * t + u[1] * s },
    { u[1] * u[0] * t + u[2] * s, c + u[1] * u[1] * t, u[1] * u[2] * t - u[0] * s },
    { u[2] * u[0] * t - u[1] * s, u[2] * u[1] * t + u[0] * s, c + u[2] * u[2] * t },
  };
  TransformPoints(grid, centre, r, move);
  return true;
}

void AddCubes(Catalog& c, int n)
{
  const std::string scene = "cubes" + std::to_string(n);
  const long long points = static_cast<long long>(n + 1) * (n + 1) * (n + 1);
  const long long tets = 6LL * n * n * n;
  Json::Value s;
  s["cells"] = n;
  s["size_m"] = 0.1;
  s["axis"] = Triple(1, 2, 3);
  s["angle_deg"] = 0.0;
  s["translation_m"] = Triple(0, 0, 0);
  MeshRecipe a{ scene + "_a", kind::DenseCube, s, {}, points, tets, 0.0 };
  s["angle_deg"] = 27.0;
  s["translation_m"] = Triple(0.05, 0.013, 0.007);
  MeshRecipe b{ scene + "_b", kind::DenseCube, s, {}, points, tets, 0.0 };
  c.Meshes.push_back(a);
  c.Meshes.push_back(b);
  c.Scenes[scene] = { a.Name, b.Name };
}
}

void AddDenseScenes(Catalog& c, bool clinical)
{
  AddCubes(c, 16);
  AddCubes(c, 24);
  if (!clinical)
  {
    return;
  }
  // Twelve kidneys (7062 tets each) in a 3 x 2 x 2 stack, neighbours 0.6 of
  // the kidney's extent apart (so they overlap by about 40 %), each turned
  // by its own angle about its own axis.
  auto& pile = c.Scenes["pile"];
  for (int i = 0; i < 12; ++i)
  {
    const double t = i + 1.0;
    Json::Value s;
    s["axis"] = Triple(std::sin(1.3 * t), std::cos(2.1 * t), 0.5 + 0.5 * std::sin(0.7 * t));
    s["angle_deg"] = 25.0 * i;
    s["translation_of_extent"] = Triple(0.6 * (i % 3), 0.6 * ((i / 3) % 2), 0.6 * (i / 6));
    char name[32];
    std::snprintf(name, sizeof name, "pile_%02d", i);
    c.Meshes.push_back(MeshRecipe{ name, kind::RigidCopy, s, { "kidney" }, 0, 0, 0.0 });
    c.Meshes.back().Settings["source"] = "kidney";
    pile.push_back(name);
  }
  c.Scenes["liver_self"] = { "liver" };
}

vtkSmartPointer<vtkUnstructuredGrid> MakeDenseCube(const Json::Value& s)
{
  const int n = s["cells"].asInt();
  const double size = s["size_m"].asDouble();
  if (n < 1 || n > 1000 || !(size > 0))
  {
    return nullptr;
  }
  BlockSpec spec;
  for (int k = 0; k < 3; ++k)
  {
    spec.Vertices[k] = n + 1;
    spec.Size[k] = size;
  }
  spec.TetsPerCell = 6;
  auto grid = MakeTetBlock(spec);
  const double centre[3] = { 0.5 * size, 0.5 * size, 0.5 * size };
  const double move[3] = { s["translation_m"][0].asDouble(), s["translation_m"][1].asDouble(),
    s["translation_m"][2].asDouble() };
  if (!grid || !RotateAboutAxis(grid, centre, s["axis"], s["angle_deg"].asDouble(), move))
  {
    return nullptr;
  }
  return grid;
}

vtkSmartPointer<vtkUnstructuredGrid> MakeRigidCopy(
  vtkUnstructuredGrid* source, const Json::Value& s)
{
  if (!source || source->GetNumberOfPoints() == 0)
  {
    return nullptr;
  }
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  grid->DeepCopy(source);
  double b[6];
  grid->GetBounds(b);
  double centre[3] = { 0, 0, 0 };
  const vtkIdType np = grid->GetNumberOfPoints();
  for (vtkIdType i = 0; i < np; ++i)
  {
    double p[3];
    grid->GetPoint(i, p);
    for (int k = 0; k < 3; ++k)
    {
      centre[k] += p[k] / static_cast<double>(np);
    }
  }
  double move[3];
  for (int k = 0; k < 3; ++k)
  {
    move[k] = s["translation_m"][k].asDouble() +
      s["translation_of_extent"][k].asDouble() * (b[2 * k + 1] - b[2 * k]);
  }
  if (!RotateAboutAxis(grid, centre, s["axis"], s["angle_deg"].asDouble(), move))
  {
    return nullptr;
  }
  return grid;
}
}
