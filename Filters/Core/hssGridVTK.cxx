#include "hssGridVTK.h"

#include <vtkCellArray.h>
#include <vtkCellType.h>
#include <vtkCellTypes.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkIdTypeArray.h>
#include <vtkPoints.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>

#include <cmath>
#include <map>
#include <sstream>

namespace hss::grid
{
bool ViewTetGrid(vtkUnstructuredGrid* grid, TetGridView& out, std::string& error)
{
  out = TetGridView();
  if (!grid)
  {
    error = "no input grid";
    return false;
  }
  const vtkIdType nc = grid->GetNumberOfCells();
  const vtkIdType np = grid->GetNumberOfPoints();
  // Cell types: all must be tetrahedra.
  if (nc > 0)
  {
    std::map<int, vtkIdType> others;
    vtkUnsignedCharArray* types = grid->GetCellTypesArray();
    for (vtkIdType i = 0; i < nc; ++i)
    {
      const int t = types ? types->GetValue(i) : grid->GetCellType(i);
      if (t != VTK_TETRA)
      {
        ++others[t];
      }
    }
    if (!others.empty())
    {
      std::ostringstream msg;
      vtkIdType total = 0;
      for (const auto& kv : others)
      {
        total += kv.second;
      }
      msg << total << " of " << nc << " cells are not tetrahedra (";
      bool first = true;
      for (const auto& kv : others)
      {
        const char* name = vtkCellTypes::GetClassNameFromTypeId(kv.first);
        msg << (first ? "" : ", ") << kv.second << " " << (name ? name : "unknown") << " (type "
            << kv.first << ")";
        first = false;
      }
      msg << "); only VTK_TETRA is supported";
      error = msg.str();
      return false;
    }
  }
  // Points as doubles.
  vtkPoints* pts = grid->GetPoints();
  if (np > 0 && pts)
  {
    vtkDataArray* data = pts->GetData();
    auto* d = vtkDoubleArray::SafeDownCast(data);
    const double* p = nullptr;
    if (d && d->GetNumberOfComponents() == 3)
    {
      p = d->GetPointer(0);
    }
    else
    {
      out.PointCopy.resize(static_cast<size_t>(3 * np));
      for (vtkIdType i = 0; i < np; ++i)
      {
        data->GetTuple(i, out.PointCopy.data() + 3 * i);
      }
      p = out.PointCopy.data();
    }
    for (vtkIdType i = 0; i < 3 * np; ++i)
    {
      if (!std::isfinite(p[i]))
      {
        error = "point " + std::to_string(i / 3) + " has a NaN or infinite coordinate";
        return false;
      }
    }
    out.Points = p;
    out.PointsMTime = pts->GetMTime();
  }
  out.NumberOfPoints = pts ? np : 0;
  // Connectivity as int64 ids, 4 per tet.
  vtkCellArray* cells = grid->GetCells();
  if (nc > 0 && cells)
  {
    bool direct = false;
    if (sizeof(vtkIdType) == sizeof(std::int64_t) && cells->IsStorage64Bit())
    {
      auto* conn = cells->GetConnectivityArray64();
      if (conn && conn->GetNumberOfValues() == 4 * nc)
      {
        out.Tets = reinterpret_cast<const std::int64_t*>(conn->GetPointer(0));
        direct = true;
      }
    }
    if (!direct)
    {
      out.TetCopy.resize(static_cast<size_t>(4 * nc));
      vtkIdType n = 0;
      const vtkIdType* ids = nullptr;
      for (vtkIdType c = 0; c < nc; ++c)
      {
        grid->GetCellPoints(c, n, ids);
        for (int k = 0; k < 4; ++k)
        {
          out.TetCopy[static_cast<size_t>(4 * c + k)] = ids[k];
        }
      }
      out.Tets = out.TetCopy.data();
    }
    out.CellsMTime = cells->GetMTime();
  }
  out.NumberOfTets = cells ? nc : 0;
  for (vtkIdType i = 0; i < 4 * out.NumberOfTets; ++i)
  {
    if (out.Tets[i] < 0 || out.Tets[i] >= np)
    {
      error = "tet " + std::to_string(i / 4) + " refers to a point id outside the grid";
      return false;
    }
  }
  return true;
}

bool CopyGridTets(vtkUnstructuredGrid* grid, std::vector<double>& points,
  std::vector<std::int64_t>& tets, std::string& error)
{
  if (!grid || !grid->GetPoints() || grid->GetNumberOfPoints() == 0)
  {
    error = "has no points";
    return false;
  }
  TetGridView g;
  if (!ViewTetGrid(grid, g, error))
  {
    return false;
  }
  if (g.NumberOfTets == 0)
  {
    error = "has no tetrahedra";
    return false;
  }
  points.assign(g.Points, g.Points + 3 * g.NumberOfPoints);
  tets.assign(g.Tets, g.Tets + 4 * g.NumberOfTets);
  return true;
}
} // namespace hss::grid
