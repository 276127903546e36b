// hss::data::Generate: recipes -> meshes -> .vtu files + manifest.json, cached.
#include "hssData.h"

#include "hssDataBlocks.h"
#include "hssDataCatalog.h"
#include "hssDataDense.h"
#include "hssDataShapes.h"

#include "vtkHSSINRReader.h"
#include "vtkHSSLabelSurface.h"
#include "vtkHSSTetQuality.h"

#include "vtkCellTypes.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkImageData.h"
#include "vtkImageShrink3D.h"
#include "vtkMath.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"
#include "vtkSmoothPolyDataFilter.h"
#include "vtkUnstructuredGrid.h"
#include "vtkXMLUnstructuredGridReader.h"
#include "vtkXMLUnstructuredGridWriter.h"

#include <vtk_jsoncpp.h>

#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <sstream>
#include <stdexcept>

extern char** environ;

namespace fs = std::filesystem;

namespace hss::data
{
namespace
{
/// A failure that names the mesh and the problem.
struct Failure : std::runtime_error
{
  using std::runtime_error::runtime_error;
};

std::string ReadBytes(const fs::path& file)
{
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string CompactJson(const Json::Value& v)
{
  Json::StreamWriterBuilder b;
  b["indentation"] = "";
  b["precision"] = 17;
  return Json::writeString(b, v);
}

Vec3 ToVec3(const Json::Value& v)
{
  return { v[0].asDouble(), v[1].asDouble(), v[2].asDouble() };
}

Json::Value FromVec3(const Vec3& v)
{
  Json::Value a(Json::arrayValue);
  for (double x : v)
  {
    a.append(x);
  }
  return a;
}

// Runs `tar -xzf tarball -C dir member`; throws on failure.
void ExtractFromTarball(const std::string& tarball, const fs::path& dir, const std::string& member)
{
  std::string dirString = dir.string();
  std::vector<std::string> args = { "tar", "-xzf", tarball, "-C", dirString, member };
  std::vector<char*> argv;
  for (auto& a : args)
  {
    argv.push_back(a.data());
  }
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, "tar", nullptr, nullptr, argv.data(), environ) != 0)
  {
    throw Failure("cannot run tar to unpack " + tarball);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
  {
    throw Failure("tar could not extract " + member + " from " + tarball);
  }
}

// TetGen with the recipe's settings radius_edge_ratio, max_volume_m3 and
// preserve_surface; throws with TetGen's message on failure.
vtkSmartPointer<vtkUnstructuredGrid> TetMesh(vtkPolyData* surface, const Json::Value& s)
{
  TetGenSettings tg;
  tg.RadiusEdgeRatio = s["radius_edge_ratio"].asDouble();
  tg.MaxTetVolume = s["max_volume_m3"].asDouble();
  tg.PreserveSurface = s["preserve_surface"].asBool();
  if (surface->GetPointData()->GetArray("TargetEdgeLength"))
  {
    tg.SizingArray = "TargetEdgeLength";
  }
  std::string error;
  auto grid = MeshSurface(surface, tg, error);
  if (!grid)
  {
    throw Failure("TetGen failed: " + error);
  }
  return grid;
}

class Generator
{
public:
  explicit Generator(const Options& options)
    : Opt(options)
    , Out(options.OutDir)
  {
  }

  Result Run();

private:
  void Log(const std::string& line)
  {
    if (this->Opt.Log)
    {
      *this->Opt.Log << line << std::endl;
    }
  }
  std::string RecipeHash(const MeshRecipe& r) const;
  vtkSmartPointer<vtkUnstructuredGrid> Build(const MeshRecipe& r, Json::Value& extra);
  vtkSmartPointer<vtkUnstructuredGrid> BuildBlock(const Json::Value& s);
  vtkSmartPointer<vtkUnstructuredGrid> BuildOrgan(const Json::Value& s, Json::Value& extra);
  vtkSmartPointer<vtkUnstructuredGrid> BuildEllipsoid(const Json::Value& s, Json::Value& extra);
  vtkImageData* LabelImage();
  vtkUnstructuredGrid* Mesh(const std::string& name);
  void Write(vtkUnstructuredGrid* grid, const fs::path& file);
  void WriteManifest(const fs::path& path);
  void MakeAll(const Catalog& catalog, Result& result);

  const Options& Opt;
  fs::path Out;
  Json::Value OldManifest;
  Json::Value Manifest;
  std::map<std::string, std::string> Hashes;
  std::map<std::string, vtkSmartPointer<vtkUnstructuredGrid>> Grids;
  vtkSmartPointer<vtkImageData> Image;
};

std::string Generator::RecipeHash(const MeshRecipe& r) const
{
  std::string text = std::string(GeneratorVersion) + "|" + r.Kind + "|" + CompactJson(r.Settings);
  for (const auto& in : r.Inputs)
  {
    auto it = this->Hashes.find(in);
    text += "|" + in + ":" + (it == this->Hashes.end() ? std::string("?") : it->second);
  }
  return HashBytes(text);
}

vtkImageData* Generator::LabelImage()
{
  if (this->Image)
  {
    return this->Image;
  }
  std::string file = this->Opt.LabelImage;
  if (file.empty())
  {
    const std::string member = "data/images/liver.inr.gz";
    const fs::path cache = this->Out / "cache";
    const fs::path target = cache / member;
    if (!fs::exists(target))
    {
      if (!fs::exists(this->Opt.CGALData))
      {
        throw Failure("the clinical label image needs " + this->Opt.CGALData +
          " (Debian package libcgal-demo); install it, or pass --image FILE.inr.gz, "
          "or --synthetic-only");
      }
      fs::create_directories(cache);
      this->Log("unpacking " + member + " from " + this->Opt.CGALData);
      ExtractFromTarball(this->Opt.CGALData, cache, member);
    }
    file = target.string();
  }
  if (!fs::exists(file))
  {
    throw Failure("the label image " + file + " does not exist");
  }
  vtkNew<vtkHSSINRReader> reader;
  reader->SetFileName(file.c_str());
  reader->Update();
  vtkImageData* image = reader->GetOutput();
  if (!image || image->GetNumberOfPoints() == 0 || !image->GetPointData()->GetScalars())
  {
    throw Failure("cannot read the label image " + file);
  }
  this->Image = vtkSmartPointer<vtkImageData>::New();
  this->Image->ShallowCopy(image);
  return this->Image;
}

vtkUnstructuredGrid* Generator::Mesh(const std::string& name)
{
  auto it = this->Grids.find(name);
  if (it != this->Grids.end())
  {
    return it->second;
  }
  const fs::path file = this->Out / (name + ".vtu");
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName(file.string().c_str());
  reader->Update();
  if (reader->GetOutput()->GetNumberOfCells() == 0)
  {
    throw Failure("cannot read " + file.string());
  }
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  grid->ShallowCopy(reader->GetOutput());
  this->Grids[name] = grid;
  return grid;
}

vtkSmartPointer<vtkUnstructuredGrid> Generator::BuildBlock(const Json::Value& s)
{
  BlockSpec block;
  LayoutSpec layout;
  for (int a = 0; a < 3; ++a)
  {
    block.Vertices[a] = s["vertices"][a].asInt();
    block.Size[a] = s["size_m"][a].asDouble();
    layout.Count[a] = s["count"][a].asInt();
  }
  block.TetsPerCell = s["tets_per_cell"].asInt();
  layout.Spacing = s["spacing"].asDouble();
  layout.JitterAngleDeg = s["jitter_angle_deg"].asDouble();
  layout.JitterOffset = s["jitter_offset"].asDouble();
  auto grid = MakeLayoutBlock(block, layout, s["index"].asInt());
  if (!grid)
  {
    throw Failure("invalid block layout settings " + CompactJson(s));
  }
  return grid;
}

vtkSmartPointer<vtkUnstructuredGrid> Generator::BuildOrgan(const Json::Value& s, Json::Value& extra)
{
  vtkImageData* image = this->LabelImage();
  // Optional in-plane subsampling of the label image (fewer voxels to surface).
  vtkSmartPointer<vtkImageData> source = image;
  const int shrink = s["shrink_xy"].asInt();
  if (shrink > 1)
  {
    vtkNew<vtkImageShrink3D> sub;
    sub->SetInputData(image);
    sub->SetShrinkFactors(shrink, shrink, 1);
    sub->AveragingOff();
    sub->Update();
    source = sub->GetOutput();
  }
  vtkNew<vtkHSSLabelSurface> surface;
  surface->SetInputData(source);
  surface->SetLabel(s["label"].asDouble());
  surface->SetSmoothingIterations(s["smoothing_iterations"].asInt());
  surface->SetPassBand(s["pass_band"].asDouble());
  surface->SetTargetNumberOfPoints(s["surface_points"].asInt64());
  surface->SetScale(s["scale"].asDouble());
  surface->Update();
  vtkSmartPointer<vtkPolyData> poly = surface->GetOutput();
  if (!poly || poly->GetNumberOfPolys() == 0)
  {
    throw Failure("no closed surface for label " + s["label"].asString());
  }
  // Decimation leaves thin triangles, and TetGen keeps the surface ("Y"):
  // a Laplacian relaxation evens the triangles out first (it moves the
  // points by a fraction of an edge, the topology is unchanged).
  if (s["relax_iterations"].asInt() > 0)
  {
    vtkNew<vtkSmoothPolyDataFilter> relax;
    relax->SetInputData(poly);
    relax->SetNumberOfIterations(s["relax_iterations"].asInt());
    relax->SetRelaxationFactor(s["relax_factor"].asDouble());
    relax->FeatureEdgeSmoothingOff();
    relax->BoundarySmoothingOff();
    relax->Update();
    poly = relax->GetOutput();
  }
  extra["surface_points"] = static_cast<Json::Int64>(poly->GetNumberOfPoints());
  if (s.isMember("refine_near"))
  {
    // Fine where the tool works: the edge length wanted grows from size_m
    // within radius_m of the named mesh to far_size_m beyond radius_m +
    // grade_m. The surface's edges are split to it (its shape kept), then
    // TetGen keeps that surface and sizes the tets inside by it ("m").
    const Json::Value& r = s["refine_near"];
    vtkUnstructuredGrid* near = this->Mesh(r["mesh"].asString());
    const double fine = r["size_m"].asDouble(), far = r["far_size_m"].asDouble();
    const double r0 = r["radius_m"].asDouble(), grade = r["grade_m"].asDouble();
    std::vector<Vec3> nearPoints(static_cast<size_t>(near->GetNumberOfPoints()));
    for (vtkIdType j = 0; j < near->GetNumberOfPoints(); ++j)
    {
      near->GetPoint(j, nearPoints[j].data());
    }
    auto size = [&](const Vec3& p)
    {
      double d2 = 1e300;
      for (const Vec3& q : nearPoints)
      {
        const Vec3 d = Sub(p, q);
        d2 = std::min(d2, Dot(d, d));
      }
      const double t = std::clamp((std::sqrt(d2) - r0) / grade, 0.0, 1.0);
      return fine + t * (far - fine);
    };
    auto refined = vtkSmartPointer<vtkPolyData>::New();
    refined->DeepCopy(poly);
    extra["surface_points_added"] = static_cast<Json::Int64>(RefineSurface(refined, size));
    vtkNew<vtkDoubleArray> sizes;
    sizes->SetName("TargetEdgeLength");
    sizes->SetNumberOfTuples(refined->GetNumberOfPoints());
    for (vtkIdType i = 0; i < refined->GetNumberOfPoints(); ++i)
    {
      Vec3 p;
      refined->GetPoint(i, p.data());
      sizes->SetValue(i, size(p));
    }
    refined->GetPointData()->AddArray(sizes);
    poly = refined;
  }
  auto grid = TetMesh(poly, s);

  if (s.isMember("fixed_radius_m"))
  {
    // The renal hilum: vessels and ureter enter the kidney on its medial,
    // concave side. Medial = toward the body's midline, taken as the middle
    // of the image in x. The hilum centre is the medial surface point lying
    // deepest below the convex hull; Fixed marks the surface points within
    // fixed_radius_m of it.
    double bounds[6];
    image->GetBounds(bounds);
    const double midline = 0.5 * (bounds[0] + bounds[1]) * s["scale"].asDouble();
    const Vec3 c = Centroid(grid);
    const double medial = midline > c[0] ? 1.0 : -1.0;
    const Boundary boundary = ComputeBoundary(grid);
    const std::vector<double> depth = ConcavityDepth(grid, boundary);
    vtkIdType best = -1;
    for (vtkIdType i = 0; i < grid->GetNumberOfPoints(); ++i)
    {
      double p[3];
      grid->GetPoint(i, p);
      if (boundary.OnSurface[i] && (p[0] - c[0]) * medial > 0 &&
        (best < 0 || depth[i] > depth[best]))
      {
        best = i;
      }
    }
    if (best < 0)
    {
      throw Failure("no medial surface point for the hilum");
    }
    Vec3 hilum;
    grid->GetPoint(best, hilum.data());
    extra["hilum_m"] = FromVec3(hilum);
    extra["hilum_depth_m"] = depth[best];
    extra["fixed_points"] =
      static_cast<Json::Int64>(MarkFixed(grid, boundary, hilum, s["fixed_radius_m"].asDouble()));
  }

  if (s.isMember("touch"))
  {
    const Json::Value& t = s["touch"];
    vtkUnstructuredGrid* other = this->Mesh(t["mesh"].asString());
    const Vec3 dir = Normalized(Sub(Centroid(other), Centroid(grid)));
    const double step = t["step_m"].asDouble();
    int steps = 0;
    std::int64_t inside = CountPointsInside(grid, other);
    while (inside < t["min_points_inside"].asInt64())
    {
      if (++steps > t["max_steps"].asInt())
      {
        throw Failure("does not reach into " + t["mesh"].asString() + " even after " +
          t["max_steps"].asString() + " steps");
      }
      Translate(grid, { dir[0] * step, dir[1] * step, dir[2] * step });
      inside = CountPointsInside(grid, other);
    }
    extra["translation_m"] =
      FromVec3({ dir[0] * step * steps, dir[1] * step * steps, dir[2] * step * steps });
    extra["points_inside_" + t["mesh"].asString()] = static_cast<Json::Int64>(inside);
    extra["points_of_" + t["mesh"].asString() + "_inside"] =
      static_cast<Json::Int64>(CountPointsInside(other, grid));
  }
  return grid;
}

vtkSmartPointer<vtkUnstructuredGrid> Generator::BuildEllipsoid(
  const Json::Value& s, Json::Value& extra)
{
  const Vec3 semiAxes = ToVec3(s["semi_axes_m"]);
  auto poly = s.isMember("uv_resolution")
    ? MakeUVEllipsoidSurface(semiAxes, s["uv_resolution"][0].asInt(), s["uv_resolution"][1].asInt())
    : MakeEllipsoidSurface(semiAxes, s["subdivisions"].asInt());
  auto grid = TetMesh(poly, s);
  if (!s.isMember("surface_of"))
  {
    return grid;
  }
  // Placement against the kidney: the anchor is the surface point farthest
  // out on the lateral side. Lateral = opposite to the mean outward normal of
  // the Fixed (hilum) patch, without its component along the organ's long
  // axis, so the anchor lies on the lateral border, not on a pole.
  vtkUnstructuredGrid* organ = this->Mesh(s["surface_of"].asString());
  const Boundary boundary = ComputeBoundary(organ);
  vtkDataArray* fixed = organ->GetPointData()->GetArray("Fixed");
  Vec3 hilumNormal{ 0, 0, 0 };
  for (vtkIdType i = 0; fixed && i < organ->GetNumberOfPoints(); ++i)
  {
    if (fixed->GetTuple1(i) != 0)
    {
      for (int a = 0; a < 3; ++a)
      {
        hilumNormal[a] += boundary.Normal[i][a];
      }
    }
  }
  if (Dot(hilumNormal, hilumNormal) == 0)
  {
    throw Failure(s["surface_of"].asString() + " has no Fixed points to orient the placement");
  }
  const Vec3 c = Centroid(organ);
  const Vec3 axis = LongAxis(organ);
  Vec3 lateral = Normalized(hilumNormal);
  const double along = Dot(lateral, axis);
  lateral = Normalized({ -(lateral[0] - along * axis[0]), -(lateral[1] - along * axis[1]),
    -(lateral[2] - along * axis[2]) });
  vtkIdType anchor = -1;
  double bestDot = 0;
  for (vtkIdType i = 0; i < organ->GetNumberOfPoints(); ++i)
  {
    double q[3];
    organ->GetPoint(i, q);
    const double d = Dot(Sub({ q[0], q[1], q[2] }, c), lateral);
    if (boundary.OnSurface[i] && (anchor < 0 || d > bestDot))
    {
      anchor = i;
      bestDot = d;
    }
  }
  Vec3 p;
  organ->GetPoint(anchor, p.data());
  const Vec3 n = boundary.Normal[anchor];
  // A frame with z along the normal: the ellipsoid's short (z) axis.
  Vec3 helper = std::fabs(n[2]) < 0.9 ? Vec3{ 0, 0, 1 } : Vec3{ 1, 0, 0 };
  const Vec3 u = Normalized(Cross(helper, n));
  const Vec3 v = Cross(n, u);
  const Vec3& semi = semiAxes;
  double height = 0;
  if (s["place"].asString() == "on_surface")
  {
    height = s["offset"].asDouble() * semi[2];
  }
  else if (s["place"].asString() == "above")
  {
    vtkUnstructuredGrid* below = this->Mesh(s["above"].asString());
    double top = 0;
    for (vtkIdType i = 0; i < below->GetNumberOfPoints(); ++i)
    {
      double q[3];
      below->GetPoint(i, q);
      top = std::max(top, Dot(Sub({ q[0], q[1], q[2] }, p), n));
    }
    height = top + s["gap_m"].asDouble() + semi[2];
  }
  else
  {
    throw Failure("unknown placement " + s["place"].asString());
  }
  const Vec3 centre = { p[0] + height * n[0], p[1] + height * n[1], p[2] + height * n[2] };
  PlaceInFrame(grid, u, v, centre);
  extra["centre_m"] = FromVec3(centre);
  extra["anchor_normal"] = FromVec3(n);
  if (s["place"].asString() == "on_surface")
  {
    extra["points_inside_" + s["surface_of"].asString()] =
      static_cast<Json::Int64>(CountPointsInside(grid, organ));
  }
  return grid;
}

vtkSmartPointer<vtkUnstructuredGrid> Generator::Build(const MeshRecipe& r, Json::Value& extra)
{
  if (r.Kind == kind::LayoutBlock)
  {
    return this->BuildBlock(r.Settings);
  }
  if (r.Kind == kind::Organ)
  {
    return this->BuildOrgan(r.Settings, extra);
  }
  if (r.Kind == kind::Ellipsoid)
  {
    return this->BuildEllipsoid(r.Settings, extra);
  }
  if (r.Kind == kind::DenseCube || r.Kind == kind::RigidCopy)
  {
    auto grid = r.Kind == kind::DenseCube
      ? MakeDenseCube(r.Settings)
      : MakeRigidCopy(this->Mesh(r.Settings["source"].asString()), r.Settings);
    if (!grid)
    {
      throw Failure("invalid " + r.Kind + " settings " + CompactJson(r.Settings));
    }
    return grid;
  }
  throw Failure("unknown generator kind '" + r.Kind + "'");
}

void Generator::Write(vtkUnstructuredGrid* grid, const fs::path& file)
{
  const fs::path tmp = file.string() + ".part";
  vtkNew<vtkXMLUnstructuredGridWriter> writer;
  writer->SetInputData(grid);
  writer->SetFileName(tmp.string().c_str());
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToNone();
  writer->SetHeaderTypeToUInt64();
  writer->SetByteOrderToLittleEndian();
  if (writer->Write() != 1)
  {
    throw Failure("cannot write " + tmp.string());
  }
  fs::rename(tmp, file);
}

void Generator::MakeAll(const Catalog& catalog, Result& result)
{
  for (const MeshRecipe& r : catalog.Meshes)
  {
    const auto m0 = std::chrono::steady_clock::now();
    const std::string hash = this->RecipeHash(r);
    const std::string fileName = r.Name + ".vtu";
    const fs::path file = this->Out / fileName;
    MeshResult mr;
    mr.Name = r.Name;
    mr.File = fileName;
    const Json::Value& old = this->OldManifest["meshes"][r.Name];
    if (old.isObject() && old["settings_hash"].asString() == hash && fs::exists(file) &&
      HashBytes(ReadBytes(file)) == old["file_hash"].asString())
    {
      this->Manifest["meshes"][r.Name] = old;
      this->Hashes[r.Name] = hash;
      mr.Points = old["points"].asInt64();
      mr.Tets = old["tets"].asInt64();
      mr.MinDihedralDeg = old["min_dihedral_deg"].asDouble();
      mr.MaxDihedralDeg = old["max_dihedral_deg"].asDouble();
      mr.Cached = true;
      result.Meshes.push_back(mr);
      continue;
    }

    Json::Value entry;
    vtkSmartPointer<vtkUnstructuredGrid> grid;
    try
    {
      grid = this->Build(r, entry);
    }
    catch (const Failure& f)
    {
      throw Failure(r.Name + ": " + f.what());
    }
    const hss::meshing::TetQuality q = vtkHSSTetQuality::Evaluate(grid);
    mr.Points = grid->GetNumberOfPoints();
    mr.Tets = q.NumberOfTets;
    mr.MinDihedralDeg = q.MinDihedralDeg;
    mr.MaxDihedralDeg = q.MaxDihedralDeg;
    mr.Inverted = q.Inverted;
    mr.Degenerate = q.Degenerate;
    if (q.NumberOfTets != grid->GetNumberOfCells() || q.Inverted || q.Degenerate || q.BadIds)
    {
      throw Failure(r.Name + ": bad mesh: " + std::to_string(q.Inverted) + " inverted, " +
        std::to_string(q.Degenerate) + " zero-volume tets, " +
        std::to_string(grid->GetNumberOfCells() - q.NumberOfTets) + " cells not tetrahedra, " +
        std::to_string(q.BadIds) + " bad point ids");
    }
    auto off = [&](long long got, long long want)
    {
      return r.Tolerance > 0 ? std::fabs(double(got - want)) > r.Tolerance * double(want)
                             : got != want;
    };
    if ((r.TargetPoints && off(mr.Points, r.TargetPoints)) ||
      (r.TargetTets && off(mr.Tets, r.TargetTets)))
    {
      char msg[256];
      std::snprintf(msg, sizeof(msg),
        ": %lld points / %lld tets, off the target %lld / %lld (tolerance %.0f %%)",
        static_cast<long long>(mr.Points), static_cast<long long>(mr.Tets), r.TargetPoints,
        r.TargetTets, 100 * r.Tolerance);
      throw Failure(r.Name + msg);
    }
    this->Write(grid, file);
    this->Grids[r.Name] = grid;
    this->Hashes[r.Name] = hash;

    entry["file"] = fileName;
    entry["kind"] = r.Kind;
    entry["points"] = static_cast<Json::Int64>(mr.Points);
    entry["tets"] = static_cast<Json::Int64>(mr.Tets);
    entry["min_dihedral_deg"] = q.MinDihedralDeg;
    entry["max_dihedral_deg"] = q.MaxDihedralDeg;
    entry["inverted"] = static_cast<Json::Int64>(q.Inverted);
    entry["degenerate"] = static_cast<Json::Int64>(q.Degenerate);
    entry["volume_m3"] = q.TotalVolume;
    entry["settings_hash"] = hash;
    entry["file_hash"] = HashBytes(ReadBytes(file));
    entry["settings"] = r.Settings;
    this->Manifest["meshes"][r.Name] = entry;
    mr.Seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - m0).count();
    if (r.Kind != kind::LayoutBlock)
    {
      char line[160];
      std::snprintf(line, sizeof(line), "made %s: %lld points, %lld tets (%.2f s)", r.Name.c_str(),
        static_cast<long long>(mr.Points), static_cast<long long>(mr.Tets), mr.Seconds);
      this->Log(line);
    }
    result.Meshes.push_back(mr);
  }
}

void Generator::WriteManifest(const fs::path& manifestPath)
{
  Json::StreamWriterBuilder b;
  b["indentation"] = "  ";
  b["precision"] = 17;
  const std::string text = Json::writeString(b, this->Manifest) + "\n";
  // Unchanged manifests are not rewritten (a cached run touches nothing).
  if (!fs::exists(manifestPath) || ReadBytes(manifestPath) != text)
  {
    const fs::path tmp = manifestPath.string() + ".part";
    {
      std::ofstream out(tmp, std::ios::binary);
      out << text;
      if (!out)
      {
        throw Failure("cannot write " + tmp.string());
      }
    }
    fs::rename(tmp, manifestPath);
  }
}

Result Generator::Run()
{
  Result result;
  const auto t0 = std::chrono::steady_clock::now();
  Catalog catalog = DefaultCatalog(this->Opt.Clinical);
  AddDenseScenes(catalog, this->Opt.Clinical); // after the organs they copy
  fs::create_directories(this->Out);
  const fs::path manifestPath = this->Out / "manifest.json";
  result.ManifestPath = manifestPath.string();
  if (!this->Opt.Force && fs::exists(manifestPath))
  {
    std::ifstream in(manifestPath);
    Json::CharReaderBuilder b;
    std::string errs;
    if (!Json::parseFromStream(b, in, &this->OldManifest, &errs))
    {
      this->OldManifest = Json::Value();
    }
  }
  this->Manifest["generator"] = GeneratorVersion;
  this->Manifest["units"] = "m";
  this->Manifest["source"]["clinical"] =
    "label image liver.inr.gz of Debian's libcgal-demo (label 255 liver, 127 right kidney); "
    "image frame, millimetres scaled to metres";
  this->Manifest["meshes"] = Json::Value(Json::objectValue);

  Json::Value scenes(Json::objectValue);
  for (const auto& kv : catalog.Scenes)
  {
    Json::Value list(Json::arrayValue);
    for (const auto& n : kv.second)
    {
      list.append(n);
    }
    scenes[kv.first] = list;
  }
  this->Manifest["scenes"] = scenes;
  result.Scenes = catalog.Scenes;
  try
  {
    this->MakeAll(catalog, result);
  }
  catch (const Failure&)
  {
    // Keep what was made so far: the next run reuses it.
    this->Manifest["complete"] = false;
    this->WriteManifest(manifestPath);
    throw;
  }
  this->Manifest["complete"] = true;
  this->WriteManifest(manifestPath);
  result.Ok = true;
  result.Seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}
}

std::string HashBytes(const std::string& bytes)
{
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : bytes)
  {
    h ^= c;
    h *= 1099511628211ull;
  }
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

Result Generate(const Options& options)
{
  Result result;
  if (options.OutDir.empty())
  {
    result.Error = "no output directory given";
    return result;
  }
  // Sequential SMP: results must not depend on the thread count.
  vtkSMPTools::LocalScope(vtkSMPTools::Config{ std::string("Sequential") },
    [&]()
    {
      try
      {
        Generator g(options);
        result = g.Run();
      }
      catch (const std::exception& e)
      {
        result = Result();
        result.Error = e.what();
      }
    });
  return result;
}
}
