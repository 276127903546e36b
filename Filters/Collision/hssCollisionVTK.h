// Turning vtkUnstructuredGrid objects into collision kernel objects, with the
// checks every entry point (filter, CLI, benchmarks) shares.
#ifndef hssCollisionVTK_h
#define hssCollisionVTK_h

#include "hssCollisionKernel.h"
#include "hssFiltersCollisionModule.h"

#include <vtkType.h>

#include <cstdint>
#include <string>
#include <vector>

class vtkUnstructuredGrid;

namespace hss::collision
{
/// A kernel object plus the storage it views when the grid's own arrays
/// cannot be used directly (float points, 32-bit connectivity).
struct GridObject
{
  Object View;
  std::vector<double> PointCopy;
  std::vector<std::int64_t> TetCopy;
  std::vector<std::uint8_t> Surface;
  vtkMTimeType PointsMTime = 0;
  vtkMTimeType CellsMTime = 0;
};

/// Fills `out` from `grid`. Returns false with a message naming the problem
/// for non-tetrahedral cells (types and counts) or non-finite points. When
/// `surfaceOnly`, the view's QueryMask marks the boundary vertices. The view
/// points into `grid` when it can: keep the grid alive and unchanged.
HSSFILTERSCOLLISION_EXPORT bool ExtractGridObject(
  vtkUnstructuredGrid* grid, bool surfaceOnly, GridObject& out, std::string& error);

/// Copies a grid's points (3 doubles each) and tets (4 ids each) after the
/// checks of ExtractGridObject. False with "has no points", "has no
/// tetrahedra" or the check's message (non-tetra cell types and counts, NaN).
HSSFILTERSCOLLISION_EXPORT bool CopyGridTets(vtkUnstructuredGrid* grid, std::vector<double>& points,
  std::vector<std::int64_t>& tets, std::string& error);
} // namespace hss::collision

#endif
