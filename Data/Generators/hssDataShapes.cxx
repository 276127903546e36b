#include "hssDataShapes.h"

#include "vtkHSSTetGenMesher.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkGenericCell.h"
#include "vtkMath.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSphereSource.h"
#include "vtkStaticCellLocator.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGrid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <queue>

namespace hss::data
{
Vec3 Sub(const Vec3& a, const Vec3& b)
{
  return { a[0] - b[0], a[1] - b[1], a[2] - b[2] };
}
Vec3 Cross(const Vec3& a, const Vec3& b)
{
  return { a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0] };
}
double Dot(const Vec3& a, const Vec3& b)
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
Vec3 Normalized(const Vec3& a)
{
  const double n = std::sqrt(Dot(a, a));
  return n > 0 ? Vec3{ a[0] / n, a[1] / n, a[2] / n } : Vec3{ 0, 0, 0 };
}

namespace
{
Vec3 GetPoint(vtkPoints* pts, vtkIdType i)
{
  Vec3 p;
  pts->GetPoint(i, p.data());
  return p;
}
}

vtkSmartPointer<vtkPolyData> MakeEllipsoidSurface(const Vec3& semiAxes, int subdivisions)
{
  // Icosahedron on the unit sphere.
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3> v = { { -1, g, 0 }, { 1, g, 0 }, { -1, -g, 0 }, { 1, -g, 0 }, { 0, -1, g },
    { 0, 1, g }, { 0, -1, -g }, { 0, 1, -g }, { g, 0, -1 }, { g, 0, 1 }, { -g, 0, -1 },
    { -g, 0, 1 } };
  std::vector<std::array<vtkIdType, 3>> f = { { 0, 11, 5 }, { 0, 5, 1 }, { 0, 1, 7 }, { 0, 7, 10 },
    { 0, 10, 11 }, { 1, 5, 9 }, { 5, 11, 4 }, { 11, 10, 2 }, { 10, 7, 6 }, { 7, 1, 8 }, { 3, 9, 4 },
    { 3, 4, 2 }, { 3, 2, 6 }, { 3, 6, 8 }, { 3, 8, 9 }, { 4, 9, 5 }, { 2, 4, 11 }, { 6, 2, 10 },
    { 8, 6, 7 }, { 9, 8, 1 } };
  for (auto& p : v)
  {
    p = Normalized(p);
  }
  for (int s = 0; s < subdivisions; ++s)
  {
    std::map<std::pair<vtkIdType, vtkIdType>, vtkIdType> mid;
    auto midpoint = [&](vtkIdType a, vtkIdType b)
    {
      const auto key = std::make_pair(std::min(a, b), std::max(a, b));
      auto it = mid.find(key);
      if (it != mid.end())
      {
        return it->second;
      }
      const Vec3 m = Normalized({ v[a][0] + v[b][0], v[a][1] + v[b][1], v[a][2] + v[b][2] });
      v.push_back(m);
      const vtkIdType id = static_cast<vtkIdType>(v.size()) - 1;
      mid.emplace(key, id);
      return id;
    };
    std::vector<std::array<vtkIdType, 3>> next;
    next.reserve(f.size() * 4);
    for (const auto& t : f)
    {
      const vtkIdType a = midpoint(t[0], t[1]), b = midpoint(t[1], t[2]), c = midpoint(t[2], t[0]);
      next.push_back({ t[0], a, c });
      next.push_back({ t[1], b, a });
      next.push_back({ t[2], c, b });
      next.push_back({ a, b, c });
    }
    f.swap(next);
  }
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  for (const auto& p : v)
  {
    pts->InsertNextPoint(p[0] * semiAxes[0], p[1] * semiAxes[1], p[2] * semiAxes[2]);
  }
  vtkNew<vtkCellArray> polys;
  for (auto t : f)
  {
    // Outward orientation: the normal points away from the centre.
    const Vec3 a = GetPoint(pts, t[0]), b = GetPoint(pts, t[1]), c = GetPoint(pts, t[2]);
    if (Dot(Cross(Sub(b, a), Sub(c, a)), a) < 0)
    {
      std::swap(t[1], t[2]);
    }
    polys->InsertNextCell(3, t.data());
  }
  auto surface = vtkSmartPointer<vtkPolyData>::New();
  surface->SetPoints(pts);
  surface->SetPolys(polys);
  return surface;
}

vtkSmartPointer<vtkPolyData> MakeUVEllipsoidSurface(const Vec3& semiAxes, int theta, int phi)
{
  vtkNew<vtkSphereSource> sphere;
  sphere->SetRadius(1.0);
  sphere->SetThetaResolution(theta);
  sphere->SetPhiResolution(phi);
  sphere->SetOutputPointsPrecision(vtkAlgorithm::DOUBLE_PRECISION);
  sphere->Update();
  auto surface = vtkSmartPointer<vtkPolyData>::New();
  surface->DeepCopy(sphere->GetOutput());
  surface->GetPointData()->Initialize();
  vtkPoints* pts = surface->GetPoints();
  for (vtkIdType i = 0; i < pts->GetNumberOfPoints(); ++i)
  {
    const Vec3 p = GetPoint(pts, i);
    pts->SetPoint(i, p[0] * semiAxes[0], p[1] * semiAxes[1], p[2] * semiAxes[2]);
  }
  return surface;
}

vtkIdType RefineSurface(vtkPolyData* surface, const std::function<double(const Vec3&)>& size)
{
  std::vector<Vec3> pts(static_cast<size_t>(surface->GetNumberOfPoints()));
  for (vtkIdType i = 0; i < surface->GetNumberOfPoints(); ++i)
  {
    surface->GetPoint(i, pts[i].data());
  }
  std::vector<std::array<vtkIdType, 3>> tris;
  {
    auto it = vtk::TakeSmartPointer(surface->GetPolys()->NewIterator());
    for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell())
    {
      vtkIdType n;
      const vtkIdType* ids;
      it->GetCurrentCell(n, ids);
      if (n == 3)
      {
        tris.push_back({ ids[0], ids[1], ids[2] });
      }
    }
  }
  using Edge = std::pair<vtkIdType, vtkIdType>;
  auto key = [](vtkIdType a, vtkIdType b) { return a < b ? Edge(a, b) : Edge(b, a); };
  std::map<Edge, std::vector<size_t>> edgeTris;
  for (size_t t = 0; t < tris.size(); ++t)
  {
    for (int k = 0; k < 3; ++k)
    {
      edgeTris[key(tris[t][k], tris[t][(k + 1) % 3])].push_back(t);
    }
  }
  auto excess = [&](const Edge& e)
  {
    const Vec3 &a = pts[e.first], &b = pts[e.second];
    const Vec3 m = { 0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2]) };
    const Vec3 d = Sub(b, a);
    return std::sqrt(Dot(d, d)) / size(m);
  };
  std::priority_queue<std::pair<double, Edge>> queue;
  for (const auto& [e, ts] : edgeTris)
  {
    const double x = excess(e);
    if (x > 1.0)
    {
      queue.push({ x, e });
    }
  }
  const size_t before = pts.size();
  while (!queue.empty())
  {
    const Edge e = queue.top().second;
    queue.pop();
    auto found = edgeTris.find(e);
    if (found == edgeTris.end() || excess(e) <= 1.0)
    {
      continue; // split already, or short enough
    }
    const std::vector<size_t> beside = found->second;
    edgeTris.erase(found);
    const vtkIdType m = static_cast<vtkIdType>(pts.size());
    const Vec3 &a = pts[e.first], &b = pts[e.second];
    pts.push_back({ 0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2]) });
    std::vector<Edge> fresh = { key(e.first, m), key(m, e.second) };
    for (size_t t : beside)
    {
      // (p, q, r) with p q the split edge in the triangle's own order:
      // (p, m, r) stays in slot t, (m, q, r) is new; orientation kept.
      auto tri = tris[t];
      int k = 0;
      while (!(key(tri[k], tri[(k + 1) % 3]) == e))
      {
        ++k;
      }
      const vtkIdType p = tri[k], q = tri[(k + 1) % 3], r = tri[(k + 2) % 3];
      const size_t u = tris.size();
      tris[t] = { p, m, r };
      tris.push_back({ m, q, r });
      auto& qr = edgeTris[key(q, r)];
      std::replace(qr.begin(), qr.end(), t, u);
      edgeTris[key(p, m)].push_back(t);
      edgeTris[key(m, q)].push_back(u);
      edgeTris[key(m, r)].insert(edgeTris[key(m, r)].end(), { t, u });
      fresh.push_back(key(m, r));
    }
    for (const Edge& f : fresh)
    {
      const double x = excess(f);
      if (x > 1.0)
      {
        queue.push({ x, f });
      }
    }
  }
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(pts.size()));
  for (size_t i = 0; i < pts.size(); ++i)
  {
    points->SetPoint(static_cast<vtkIdType>(i), pts[i].data());
  }
  vtkNew<vtkCellArray> polys;
  for (const auto& t : tris)
  {
    polys->InsertNextCell(3, t.data());
  }
  surface->SetPoints(points);
  surface->SetPolys(polys);
  surface->GetPointData()->Initialize();
  return static_cast<vtkIdType>(pts.size() - before);
}

vtkSmartPointer<vtkUnstructuredGrid> MeshSurface(
  vtkPolyData* surface, const TetGenSettings& settings, std::string& error)
{
  vtkNew<vtkHSSTetGenMesher> mesher;
  mesher->SetInputData(surface);
  mesher->SetRadiusEdgeRatio(settings.RadiusEdgeRatio);
  mesher->SetMaxTetVolume(settings.MaxTetVolume);
  mesher->SetPreserveSurface(settings.PreserveSurface);
  if (!settings.SizingArray.empty())
  {
    mesher->SetSizingArrayName(settings.SizingArray.c_str());
  }
  mesher->Update();
  if (mesher->GetErrorMessage()[0])
  {
    error = mesher->GetErrorMessage();
    return nullptr;
  }
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  grid->ShallowCopy(mesher->GetOutput());
  if (grid->GetNumberOfCells() == 0)
  {
    error = "TetGen produced no tetrahedra";
    return nullptr;
  }
  return grid;
}

Boundary ComputeBoundary(vtkUnstructuredGrid* grid)
{
  Boundary b;
  const vtkIdType np = grid->GetNumberOfPoints();
  b.OnSurface.assign(np, 0);
  b.Normal.assign(np, Vec3{ 0, 0, 0 });
  // Each face keyed by its sorted ids; value: count and (face, opposite vertex).
  struct Face
  {
    int Count = 0;
    std::array<vtkIdType, 4> Ids{}; // a, b, c, opposite
  };
  std::map<std::array<vtkIdType, 3>, Face> faces;
  static const int faceOf[4][4] = { { 0, 1, 2, 3 }, { 0, 1, 3, 2 }, { 0, 2, 3, 1 },
    { 1, 2, 3, 0 } };
  auto it = vtk::TakeSmartPointer(grid->GetCells()->NewIterator());
  for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell())
  {
    vtkIdType n;
    const vtkIdType* ids;
    it->GetCurrentCell(n, ids);
    if (n != 4)
    {
      continue;
    }
    for (const auto& fo : faceOf)
    {
      std::array<vtkIdType, 3> key = { ids[fo[0]], ids[fo[1]], ids[fo[2]] };
      std::sort(key.begin(), key.end());
      Face& face = faces[key];
      ++face.Count;
      face.Ids = { ids[fo[0]], ids[fo[1]], ids[fo[2]], ids[fo[3]] };
    }
  }
  vtkPoints* pts = grid->GetPoints();
  for (const auto& kv : faces)
  {
    if (kv.second.Count != 1)
    {
      continue;
    }
    ++b.NumberOfFaces;
    const auto& ids = kv.second.Ids;
    const Vec3 p0 = GetPoint(pts, ids[0]), p1 = GetPoint(pts, ids[1]), p2 = GetPoint(pts, ids[2]),
               p3 = GetPoint(pts, ids[3]);
    Vec3 n = Cross(Sub(p1, p0), Sub(p2, p0)); // length = 2 * area: area weighted
    if (Dot(n, Sub(p3, p0)) > 0)
    {
      n = { -n[0], -n[1], -n[2] };
    }
    for (int i = 0; i < 3; ++i)
    {
      b.OnSurface[ids[i]] = 1;
      for (int a = 0; a < 3; ++a)
      {
        b.Normal[ids[i]][a] += n[a];
      }
    }
  }
  for (auto& n : b.Normal)
  {
    n = Normalized(n);
  }
  return b;
}

Vec3 Centroid(vtkUnstructuredGrid* grid)
{
  Vec3 c{ 0, 0, 0 };
  const vtkIdType np = grid->GetNumberOfPoints();
  for (vtkIdType i = 0; i < np; ++i)
  {
    const Vec3 p = GetPoint(grid->GetPoints(), i);
    for (int a = 0; a < 3; ++a)
    {
      c[a] += p[a];
    }
  }
  for (auto& x : c)
  {
    x /= std::max<vtkIdType>(np, 1);
  }
  return c;
}

Vec3 LongAxis(vtkUnstructuredGrid* grid)
{
  const Vec3 c = Centroid(grid);
  double cov[3][3] = {};
  for (vtkIdType i = 0; i < grid->GetNumberOfPoints(); ++i)
  {
    const Vec3 d = Sub(GetPoint(grid->GetPoints(), i), c);
    for (int a = 0; a < 3; ++a)
    {
      for (int b = 0; b < 3; ++b)
      {
        cov[a][b] += d[a] * d[b];
      }
    }
  }
  double* rows[3] = { cov[0], cov[1], cov[2] };
  double values[3];
  double vec[3][3];
  double* vecRows[3] = { vec[0], vec[1], vec[2] };
  vtkMath::Jacobi(rows, values, vecRows); // sorted decreasing, eigenvectors in columns
  Vec3 axis = { vec[0][0], vec[1][0], vec[2][0] };
  // Fixed sign: the largest component positive.
  int big = 0;
  for (int a = 1; a < 3; ++a)
  {
    big = std::fabs(axis[a]) > std::fabs(axis[big]) ? a : big;
  }
  if (axis[big] < 0)
  {
    axis = { -axis[0], -axis[1], -axis[2] };
  }
  return Normalized(axis);
}

std::vector<double> ConcavityDepth(
  vtkUnstructuredGrid* grid, const Boundary& boundary, int directions)
{
  const vtkIdType np = grid->GetNumberOfPoints();
  std::vector<double> depth(np, 0.0);
  std::vector<Vec3> dirs;
  const double golden = std::acos(-1.0) * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < directions; ++i)
  {
    const double z = 1.0 - 2.0 * (i + 0.5) / directions;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    dirs.push_back({ r * std::cos(golden * i), r * std::sin(golden * i), z });
  }
  std::vector<double> support(dirs.size(), -std::numeric_limits<double>::max());
  for (vtkIdType i = 0; i < np; ++i)
  {
    if (!boundary.OnSurface[i])
    {
      continue;
    }
    const Vec3 p = GetPoint(grid->GetPoints(), i);
    for (size_t d = 0; d < dirs.size(); ++d)
    {
      support[d] = std::max(support[d], Dot(p, dirs[d]));
    }
  }
  for (vtkIdType i = 0; i < np; ++i)
  {
    if (!boundary.OnSurface[i])
    {
      continue;
    }
    const Vec3 p = GetPoint(grid->GetPoints(), i);
    double best = std::numeric_limits<double>::max();
    for (size_t d = 0; d < dirs.size(); ++d)
    {
      best = std::min(best, support[d] - Dot(p, dirs[d]));
    }
    depth[i] = best;
  }
  return depth;
}

std::int64_t MarkFixed(
  vtkUnstructuredGrid* grid, const Boundary& boundary, const Vec3& centre, double radius)
{
  const vtkIdType np = grid->GetNumberOfPoints();
  vtkNew<vtkUnsignedCharArray> fixed;
  fixed->SetName("Fixed");
  fixed->SetNumberOfValues(np);
  std::int64_t count = 0;
  for (vtkIdType i = 0; i < np; ++i)
  {
    const Vec3 d = Sub(GetPoint(grid->GetPoints(), i), centre);
    const bool on = boundary.OnSurface[i] && Dot(d, d) <= radius * radius;
    fixed->SetValue(i, on ? 1 : 0);
    count += on;
  }
  grid->GetPointData()->AddArray(fixed);
  return count;
}

std::int64_t CountPointsInside(vtkUnstructuredGrid* a, vtkUnstructuredGrid* b)
{
  vtkNew<vtkStaticCellLocator> locator;
  locator->SetDataSet(b);
  locator->BuildLocator();
  vtkNew<vtkGenericCell> cell;
  std::int64_t count = 0;
  for (vtkIdType i = 0; i < a->GetNumberOfPoints(); ++i)
  {
    double x[3], pcoords[3], weights[8];
    a->GetPoint(i, x);
    count += locator->FindCell(x, 0.0, cell, pcoords, weights) >= 0;
  }
  return count;
}

void Translate(vtkUnstructuredGrid* grid, const Vec3& t)
{
  vtkPoints* pts = grid->GetPoints();
  for (vtkIdType i = 0; i < pts->GetNumberOfPoints(); ++i)
  {
    const Vec3 p = GetPoint(pts, i);
    pts->SetPoint(i, p[0] + t[0], p[1] + t[1], p[2] + t[2]);
  }
  pts->Modified();
}

void PlaceInFrame(vtkUnstructuredGrid* grid, const Vec3& u, const Vec3& v, const Vec3& origin)
{
  const Vec3 w = Cross(u, v);
  vtkPoints* pts = grid->GetPoints();
  for (vtkIdType i = 0; i < pts->GetNumberOfPoints(); ++i)
  {
    const Vec3 p = GetPoint(pts, i);
    Vec3 q;
    for (int a = 0; a < 3; ++a)
    {
      q[a] = origin[a] + p[0] * u[a] + p[1] * v[a] + p[2] * w[a];
    }
    pts->SetPoint(i, q.data());
  }
  pts->Modified();
}
}
