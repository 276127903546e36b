// Surface and tet-mesh helpers of the data generators: triangulated
// ellipsoids, TetGen meshing with a clear error, boundary vertices and
// normals of a tet mesh, the renal hilum patch and overlap counts.
#ifndef hssDataShapes_h
#define hssDataShapes_h

#include "vtkSmartPointer.h"

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

class vtkPolyData;
class vtkUnstructuredGrid;

namespace hss::data
{
using Vec3 = std::array<double, 3>;

/// Closed triangulated ellipsoid centred at the origin with the given semi-axes:
/// an icosahedron whose triangles are split `subdivisions` times (each split
/// makes 4 of one), projected onto the ellipsoid.
vtkSmartPointer<vtkPolyData> MakeEllipsoidSurface(const Vec3& semiAxes, int subdivisions);

/// Closed triangulated ellipsoid from a latitude/longitude sphere
/// (vtkSphereSource with `theta` x `phi` resolution), scaled to the semi-axes.
vtkSmartPointer<vtkPolyData> MakeUVEllipsoidSurface(const Vec3& semiAxes, int theta, int phi);

/// Splits the surface's edges, longest (against `size`) first, at their
/// midpoints and with both triangles beside each, until no edge is longer
/// than `size` at its midpoint. The shape is kept: every new point lies on
/// an old triangle. Returns the number of points added.
vtkIdType RefineSurface(vtkPolyData* surface, const std::function<double(const Vec3&)>& size);

struct TetGenSettings
{
  double RadiusEdgeRatio = 2.0; ///< TetGen "q" bound (0 = off)
  double MaxTetVolume = 0.0;    ///< TetGen "a" bound in m^3 (0 = off)
  bool PreserveSurface = false; ///< TetGen "Y": keep the surface triangles
  /// A point array of the surface with the edge length wanted there
  /// (TetGen's sizing function, "m"); empty: none.
  std::string SizingArray;
};

/// Meshes a closed surface with vtkHSSTetGenMesher. On failure returns nullptr
/// and sets `error` (the mesher's message).
vtkSmartPointer<vtkUnstructuredGrid> MeshSurface(
  vtkPolyData* surface, const TetGenSettings& settings, std::string& error);

/// Boundary (surface) information of a tet mesh.
struct Boundary
{
  std::vector<std::uint8_t> OnSurface; ///< per point: 1 if on a boundary face
  std::vector<Vec3> Normal;            ///< per point: unit outward normal (0 inside)
  std::int64_t NumberOfFaces = 0;      ///< boundary triangles
};
Boundary ComputeBoundary(vtkUnstructuredGrid* grid);

/// Centroid of all points.
Vec3 Centroid(vtkUnstructuredGrid* grid);

/// Unit direction of the largest spread of the points (principal axis).
Vec3 LongAxis(vtkUnstructuredGrid* grid);

/// Depth of each surface point below the convex hull of the surface points,
/// approximated with `directions` support planes (Fibonacci sphere); 0 for
/// interior points.
std::vector<double> ConcavityDepth(
  vtkUnstructuredGrid* grid, const Boundary& boundary, int directions = 400);

/// Adds a uint8 point array `Fixed`: 1 on the surface points within `radius`
/// of `centre`. Returns how many points were marked.
std::int64_t MarkFixed(
  vtkUnstructuredGrid* grid, const Boundary& boundary, const Vec3& centre, double radius);

/// Number of points of `a` lying inside a tetrahedron of `b`.
std::int64_t CountPointsInside(vtkUnstructuredGrid* a, vtkUnstructuredGrid* b);

/// Moves every point by `t`.
void Translate(vtkUnstructuredGrid* grid, const Vec3& t);

/// Rotates the points so that local x and y map onto the orthonormal unit
/// vectors u and v (z onto u x v, so orientation is kept) and then translates
/// them by `origin`.
void PlaceInFrame(vtkUnstructuredGrid* grid, const Vec3& u, const Vec3& v, const Vec3& origin);

/// Vector helpers.
Vec3 Sub(const Vec3& a, const Vec3& b);
Vec3 Cross(const Vec3& a, const Vec3& b);
double Dot(const Vec3& a, const Vec3& b);
Vec3 Normalized(const Vec3& a);
}

#endif
