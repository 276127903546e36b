// A vtkUnstructuredGrid as the kernels' arrays (points: 3 doubles each, tets:
// 4 int64 ids each), with the checks every entry point shares (the collision
// and response filters, the tissue model, the cut filter, the CLI): cells all
// tetrahedra, points finite, ids inside the grid.
#ifndef hssGridVTK_h
#define hssGridVTK_h

#include "hssFiltersCoreModule.h" // export macro

#include <vtkType.h>

#include <cstdint>
#include <string>
#include <vector>

class vtkUnstructuredGrid;

namespace hss::grid
{
/// A grid's points and tets, pointing into the grid when its own arrays can
/// be used directly (double points, 64-bit connectivity), else into the
/// copies here.
struct TetGridView
{
  const double* Points = nullptr;
  std::int64_t NumberOfPoints = 0;
  const std::int64_t* Tets = nullptr;
  std::int64_t NumberOfTets = 0;
  std::vector<double> PointCopy;
  std::vector<std::int64_t> TetCopy;
  vtkMTimeType PointsMTime = 0;
  vtkMTimeType CellsMTime = 0;
};

/// Fills `out` from `grid`. False with a message naming the problem for a
/// missing grid, non-tetrahedral cells (their types and counts), a NaN or
/// infinite coordinate, or a tet id outside the grid. The view points into
/// `grid` when it can: keep the grid alive and unchanged.
HSSFILTERSCORE_EXPORT bool ViewTetGrid(
  vtkUnstructuredGrid* grid, TetGridView& out, std::string& error);

/// Copies a grid's points and tets after the checks of ViewTetGrid. False
/// with "has no points", "has no tetrahedra" or the check's message.
HSSFILTERSCORE_EXPORT bool CopyGridTets(vtkUnstructuredGrid* grid, std::vector<double>& points,
  std::vector<std::int64_t>& tets, std::string& error);
} // namespace hss::grid

#endif
