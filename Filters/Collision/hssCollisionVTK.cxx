#include "hssCollisionVTK.h"

#include <utility>

namespace hss::collision
{
bool ExtractGridObject(
  vtkUnstructuredGrid* grid, bool surfaceOnly, GridObject& out, std::string& error)
{
  out.View = Object();
  out.Surface.clear();
  hss::grid::TetGridView g;
  const bool ok = hss::grid::ViewTetGrid(grid, g, error);
  // The copies move with their buffers: the view's pointers stay valid.
  out.PointCopy = std::move(g.PointCopy);
  out.TetCopy = std::move(g.TetCopy);
  out.PointsMTime = g.PointsMTime;
  out.CellsMTime = g.CellsMTime;
  if (!ok)
  {
    return false;
  }
  out.View.Points = g.Points;
  out.View.NumberOfPoints = g.NumberOfPoints;
  out.View.Tets = g.Tets;
  out.View.NumberOfTets = g.NumberOfTets;
  out.View.TopologyVersion = out.CellsMTime;
  out.View.Version = (static_cast<std::uint64_t>(out.PointsMTime) << 20) ^ out.CellsMTime;
  if (out.View.Version == 0)
  {
    out.View.Version = 1;
  }
  if (surfaceOnly)
  {
    out.Surface = SurfaceVertexMask(out.View.Tets, out.View.NumberOfTets, out.View.NumberOfPoints);
    out.View.QueryMask = out.Surface.data();
  }
  return true;
}

} // namespace hss::collision
