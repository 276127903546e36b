#include "hssDataCatalog.h"

#include <cstdio>

namespace hss::data
{
namespace
{
template<typename T>
Json::Value Triple(T x, T y, T z)
{
  Json::Value v(Json::arrayValue);
  v.append(x);
  v.append(y);
  v.append(z);
  return v;
}

// Adds `count` recipes NAME_000 ... for the blocks of one layout.
void AddLayout(Catalog& c, const std::string& scene, const std::string& prefix,
  const Json::Value& vertices, const Json::Value& size, int tetsPerCell, const Json::Value& count,
  long long pointsPerBlock, long long tetsPerBlock)
{
  Json::Value s;
  s["vertices"] = vertices;
  s["size_m"] = size;
  s["tets_per_cell"] = tetsPerCell;
  s["count"] = count;
  s["spacing"] = 0.8;          // neighbours overlap by 20 % of the block size
  s["jitter_angle_deg"] = 3.0; // small rotation per block ...
  s["jitter_offset"] = 0.02;   // ... and offset (fraction of the size)
  const int n = count[0].asInt() * count[1].asInt() * count[2].asInt();
  auto& list = c.Scenes[scene];
  for (int i = 0; i < n; ++i)
  {
    char name[64];
    std::snprintf(name, sizeof(name), "%s_%03d", prefix.c_str(), i);
    MeshRecipe r;
    r.Name = name;
    r.Kind = kind::LayoutBlock;
    r.Settings = s;
    r.Settings["index"] = i;
    r.TargetPoints = pointsPerBlock;
    r.TargetTets = tetsPerBlock;
    c.Meshes.push_back(r);
    list.push_back(name);
  }
}

// Label image -> windowed sinc smoothing -> decimation to `surfacePoints` ->
// Laplacian relaxation -> TetGen with the surface kept ("Y") and a
// radius-edge bound of 2 (adds interior points only).
Json::Value OrganSettings(int label, int surfacePoints, int shrinkXY, int smoothing,
  int relaxIterations, double relaxFactor)
{
  Json::Value s;
  s["label"] = label;
  s["shrink_xy"] = shrinkXY;
  s["smoothing_iterations"] = smoothing;
  s["pass_band"] = 0.05;
  s["surface_points"] = surfacePoints;
  s["relax_iterations"] = relaxIterations;
  s["relax_factor"] = relaxFactor;
  s["radius_edge_ratio"] = 2.0;
  s["max_volume_m3"] = 0.0;
  s["preserve_surface"] = true;
  s["scale"] = 0.001; // image millimetres -> metres
  return s;
}
}

Catalog DefaultCatalog(bool clinical)
{
  Catalog c;

  // Scenes B, C, D of the paper's Table 1: cubes of 1 cm, 6 tets a cell.
  AddLayout(c, "B", "B", Triple(4, 4, 4), Triple(0.01, 0.01, 0.01), 6, Triple(10, 10, 1), 64, 162);
  AddLayout(c, "C", "C", Triple(3, 3, 3), Triple(0.01, 0.01, 0.01), 6, Triple(6, 6, 1), 27, 48);
  AddLayout(c, "D", "D", Triple(3, 3, 3), Triple(0.01, 0.01, 0.01), 6, Triple(3, 3, 1), 27, 48);

  // Teschner et al. 2003's setups A, B, C, E (objects / tets / vertices:
  // 100/1000/1200, 8/4000/1936, 20/10000/4840, 100/50000/24200), as blocks
  // with 5 tets a cell: 3x2x2 vertices (10 tets) and 11x11x2 plates (500 tets).
  AddLayout(c, "teschner_A", "TA", Triple(3, 2, 2), Triple(0.01, 0.005, 0.005), 5,
    Triple(10, 10, 1), 12, 10);
  AddLayout(c, "teschner_B", "TB", Triple(11, 11, 2), Triple(0.01, 0.01, 0.001), 5, Triple(2, 2, 2),
    242, 500);
  AddLayout(c, "teschner_C", "TC", Triple(11, 11, 2), Triple(0.01, 0.01, 0.001), 5, Triple(5, 4, 1),
    242, 500);
  AddLayout(c, "teschner_E", "TE", Triple(11, 11, 2), Triple(0.01, 0.01, 0.001), 5,
    Triple(10, 10, 1), 242, 500);

  if (!clinical)
  {
    return c;
  }

  // The right kidney (label 127) at the paper's size, 1922 points / 6538 tets.
  // Fixed: the surface points within fixed_radius_m of the renal hilum.
  {
    MeshRecipe r;
    r.Name = "kidney";
    r.Kind = kind::Organ;
    r.Settings = OrganSettings(127, 1500, 1, 20, 20, 0.1);
    r.Settings["fixed_radius_m"] = 0.008;
    r.TargetPoints = 1922;
    r.TargetTets = 6538;
    r.Tolerance = 0.15;
    c.Meshes.push_back(r);
  }
  // Scene A: the liver (label 255) and a finer mesh of the same kidney, about
  // 7060 vertices / 24541 tets each (14120 / 49082 in total).
  {
    MeshRecipe r;
    r.Name = "liver";
    r.Kind = kind::Organ;
    r.Settings = OrganSettings(255, 5400, 2, 30, 100, 0.2);
    r.TargetPoints = 7060;
    r.TargetTets = 24541;
    r.Tolerance = 0.10;
    c.Meshes.push_back(r);
  }
  {
    MeshRecipe r;
    r.Name = "kidney_fine";
    r.Kind = kind::Organ;
    r.Settings = OrganSettings(127, 5300, 1, 20, 60, 0.1);
    r.Settings["fixed_radius_m"] = 0.008;
    // Scene A needs contacts: when the kidney does not reach into the liver,
    // it is moved toward the liver's centroid in steps until it does.
    r.Settings["touch"]["mesh"] = "liver";
    r.Settings["touch"]["min_points_inside"] = 20;
    r.Settings["touch"]["step_m"] = 0.001;
    r.Settings["touch"]["max_steps"] = 20;
    r.Inputs = { "liver" };
    r.TargetPoints = 7060;
    r.TargetTets = 24541;
    r.Tolerance = 0.10;
    c.Meshes.push_back(r);
  }
  // The tumour: an ellipsoid on the kidney's lateral surface, partly embedded
  // (its centre sits outside the surface by `embed` of its short semi-axis,
  // with the short axis along the surface normal).
  {
    MeshRecipe r;
    r.Name = "tumour";
    r.Kind = kind::Ellipsoid;
    r.Settings["semi_axes_m"] = Triple(0.011, 0.009, 0.007);
    r.Settings["subdivisions"] = 2; // icosphere of 162 points
    r.Settings["radius_edge_ratio"] = 1.3;
    r.Settings["max_volume_m3"] = 0.0;
    r.Settings["preserve_surface"] = false;
    r.Settings["place"] = "on_surface";
    r.Settings["surface_of"] = "kidney";
    r.Settings["offset"] = 0.4;
    r.Inputs = { "kidney" };
    r.TargetPoints = 206;
    r.TargetTets = 583;
    r.Tolerance = 0.10;
    c.Meshes.push_back(r);
  }
  // The sphere tool, radius 4 mm, above the tumour with a 5 mm gap.
  {
    MeshRecipe r;
    r.Name = "tool";
    r.Kind = kind::Ellipsoid;
    r.Settings["semi_axes_m"] = Triple(0.004, 0.004, 0.004);
    r.Settings["uv_resolution"].append(11); // theta x phi: 46 surface points
    r.Settings["uv_resolution"].append(6);
    r.Settings["radius_edge_ratio"] = 1.5;
    r.Settings["max_volume_m3"] = 0.0;
    r.Settings["preserve_surface"] = false;
    r.Settings["place"] = "above";
    r.Settings["above"] = "tumour";
    r.Settings["surface_of"] = "kidney";
    r.Settings["gap_m"] = 0.005;
    r.Inputs = { "kidney", "tumour" };
    r.TargetPoints = 54;
    r.TargetTets = 164;
    r.Tolerance = 0.10;
    c.Meshes.push_back(r);
  }
  c.Scenes["A"] = { "liver", "kidney_fine" };
  c.Scenes["training"] = { "kidney", "tumour", "tool" };
  return c;
}
}
