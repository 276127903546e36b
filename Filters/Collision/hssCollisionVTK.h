// Turning vtkUnstructuredGrid objects into collision kernel objects, with the
// checks every entry point shares (hssGridVTK.h, HSS::FiltersCore).
#ifndef hssCollisionVTK_h
#define hssCollisionVTK_h

#include "hssCollisionKernel.h"
#include "hssFiltersCollisionModule.h"
#include "hssGridVTK.h"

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

/// Fills `out` from `grid`. Returns false with the message of
/// hss::grid::ViewTetGrid (non-tetrahedral cells, non-finite points, ids
/// outside the grid). When `surfaceOnly`, the view's QueryMask marks the
/// boundary vertices. The view points into `grid` when it can: keep the
/// grid alive and unchanged.
HSSFILTERSCOLLISION_EXPORT bool ExtractGridObject(
  vtkUnstructuredGrid* grid, bool surfaceOnly, GridObject& out, std::string& error);

/// CopyGridTets (hssGridVTK.h) by its former name.
using hss::grid::CopyGridTets;
} // namespace hss::collision

#endif
