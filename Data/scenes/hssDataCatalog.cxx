#include "hssDataCatalog.h"

#include <cstdio>
#include <utility>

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

MeshRecipe Recipe(const std::string& name, const char* kind, const Json::Value& settings,
  std::vector<std::string> inputs, long long points, long long tets, double tolerance)
{
  MeshRecipe r;
  r.Name = name;
  r.Kind = kind;
  r.Settings = settings;
  r.Inputs = std::move(inputs);
  r.TargetPoints = points;
  r.TargetTets = tets;
  r.Tolerance = tolerance;
  return r;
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
    Json::Value settings = s;
    settings["index"] = i;
    c.Meshes.push_back(
      Recipe(name, kind::LayoutBlock, settings, {}, pointsPerBlock, tetsPerBlock, 0.0));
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

// TetGen on a triangulated ellipsoid with a radius-edge bound only.
Json::Value EllipsoidSettings(double a, double b, double c, double radiusEdge)
{
  Json::Value s;
  s["semi_axes_m"] = Triple(a, b, c);
  s["radius_edge_ratio"] = radiusEdge;
  s["max_volume_m3"] = 0.0;
  s["preserve_surface"] = false;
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

  // The right kidney (label 127) at the paper's size, 1922 points / 6538 tets
  // (made: 1920 / 7062). Fixed: the surface points within fixed_radius_m of
  // the renal hilum.
  Json::Value kidney = OrganSettings(127, 1500, 1, 20, 20, 0.1);
  kidney["fixed_radius_m"] = 0.008;
  c.Meshes.push_back(Recipe("kidney", kind::Organ, kidney, {}, 1922, 6538, 0.15));

  // Scene A: the liver (label 255) and a finer mesh of the same kidney, about
  // 7060 vertices / 24541 tets each, 14120 / 49082 in total (made: liver
  // 6793 / 23863, kidney_fine 7012 / 26071). The liver is surfaced from the
  // image subsampled 2x in-plane (1.23 x 1.23 x 1.33 mm voxels), for speed.
  c.Meshes.push_back(
    Recipe("liver", kind::Organ, OrganSettings(255, 5400, 2, 30, 100, 0.2), {}, 7060, 24541, 0.10));
  Json::Value fine = OrganSettings(127, 5300, 1, 20, 60, 0.1);
  fine["fixed_radius_m"] = 0.008;
  // Scene A needs contacts: when the kidney does not reach into the liver,
  // it is moved toward the liver's centroid in steps until it does (in this
  // patient they already overlap: no move).
  fine["touch"]["mesh"] = "liver";
  fine["touch"]["min_points_inside"] = 20;
  fine["touch"]["step_m"] = 0.001;
  fine["touch"]["max_steps"] = 20;
  c.Meshes.push_back(Recipe("kidney_fine", kind::Organ, fine, { "liver" }, 7060, 24541, 0.10));

  // The tumour: an ellipsoid (semi-axes 11 x 9 x 7 mm) on the kidney's lateral
  // border, partly embedded: its centre sits outside the surface by `offset`
  // times its short semi-axis, the short axis along the surface normal.
  // 206 points / 583 tets in the paper (made: 192 / 587).
  Json::Value tumour = EllipsoidSettings(0.011, 0.009, 0.007, 1.3);
  tumour["subdivisions"] = 2; // icosphere of 162 points
  tumour["place"] = "on_surface";
  tumour["surface_of"] = "kidney";
  tumour["offset"] = 0.4;
  c.Meshes.push_back(Recipe("tumour", kind::Ellipsoid, tumour, { "kidney" }, 206, 583, 0.10));

  // The sphere tool, radius 4 mm, over the tumour along the same normal with
  // a 5 mm gap. 54 points / 164 tets in the paper (made: 58 / 162).
  Json::Value tool = EllipsoidSettings(0.004, 0.004, 0.004, 1.5);
  tool["uv_resolution"].append(11); // theta x phi: 46 surface points
  tool["uv_resolution"].append(6);
  tool["place"] = "above";
  tool["above"] = "tumour";
  tool["surface_of"] = "kidney";
  tool["gap_m"] = 0.005;
  c.Meshes.push_back(Recipe("tool", kind::Ellipsoid, tool, { "kidney", "tumour" }, 54, 164, 0.10));

  // The kidney refined where the tool works, for the training scenes: the
  // same surface as `kidney` (its triangles split, its shape kept), with
  // surface edges of at most 1.8 mm (under half the tool's 4 mm radius)
  // within 15 mm of the tumour, growing to 6 mm beyond 30 mm; the tets
  // inside sized alike (TetGen's sizing function). The tumour and the tool,
  // placed on `kidney`, fit it as they are.
  Json::Value local = kidney;
  local["refine_near"]["mesh"] = "tumour";
  local["refine_near"]["radius_m"] = 0.008;
  local["refine_near"]["grade_m"] = 0.010;
  local["refine_near"]["size_m"] = 0.002;
  local["refine_near"]["far_size_m"] = 0.006;
  c.Meshes.push_back(Recipe("kidney_local", kind::Organ, local, { "tumour" }, 3771, 14691, 0.15));

  // Scene "mixed": very different tet sizes in one scene. The liver meshed
  // from a coarse surface (1200 points: its inner tets reach several cm)
  // against kidney_fine (tets of 0.3 to 14 mm): a uniform cell that suits
  // the many small tets makes each large one cover hundreds of cells.
  c.Meshes.push_back(
    Recipe("liver_coarse", kind::Organ, OrganSettings(255, 1200, 2, 30, 100, 0.2), {}, 0, 0, 0.0));
  c.Scenes["A"] = { "liver", "kidney_fine" };
  c.Scenes["mixed"] = { "liver_coarse", "kidney_fine" };
  c.Scenes["training"] = { "kidney", "tumour", "tool" };
  return c;
}
}
