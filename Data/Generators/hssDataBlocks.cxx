#include "hssDataBlocks.h"

#include "hssMeshQuality.h"

#include "vtkCellArray.h"
#include "vtkCellType.h"
#include "vtkIdTypeArray.h"
#include "vtkPoints.h"
#include "vtkUnstructuredGrid.h"

#include <array>
#include <cmath>
#include <utility>

namespace hss::data
{
namespace
{
using Tet = std::array<vtkIdType, 4>;

// Appends tet t, swapping two vertices when it is negatively oriented.
void AddPositive(vtkPoints* pts, Tet t, vtkCellArray* cells)
{
  double p[4][3];
  for (int i = 0; i < 4; ++i)
  {
    pts->GetPoint(t[i], p[i]);
  }
  if (hss::meshing::SignedTetVolume(p[0], p[1], p[2], p[3]) < 0)
  {
    std::swap(t[1], t[2]);
  }
  cells->InsertNextCell(4, t.data());
}
}

vtkSmartPointer<vtkUnstructuredGrid> MakeTetBlock(const BlockSpec& spec)
{
  const int nx = spec.Vertices[0], ny = spec.Vertices[1], nz = spec.Vertices[2];
  if (nx < 2 || ny < 2 || nz < 2 || (spec.TetsPerCell != 5 && spec.TetsPerCell != 6) ||
    !(spec.Size[0] > 0 && spec.Size[1] > 0 && spec.Size[2] > 0))
  {
    return nullptr;
  }
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(static_cast<vtkIdType>(nx) * ny * nz);
  auto id = [&](int i, int j, int k) -> vtkIdType
  { return i + static_cast<vtkIdType>(nx) * (j + static_cast<vtkIdType>(ny) * k); };
  for (int k = 0; k < nz; ++k)
  {
    for (int j = 0; j < ny; ++j)
    {
      for (int i = 0; i < nx; ++i)
      {
        pts->SetPoint(id(i, j, k), spec.Size[0] * i / (nx - 1), spec.Size[1] * j / (ny - 1),
          spec.Size[2] * k / (nz - 1));
      }
    }
  }

  vtkNew<vtkCellArray> cells;
  for (int k = 0; k + 1 < nz; ++k)
  {
    for (int j = 0; j + 1 < ny; ++j)
    {
      for (int i = 0; i + 1 < nx; ++i)
      {
        // corner(b) for b = bits (x, y, z) of the cell's 8 vertices
        auto corner = [&](int b)
        { return id(i + (b & 1), j + ((b >> 1) & 1), k + ((b >> 2) & 1)); };
        if (spec.TetsPerCell == 6)
        {
          // Freudenthal split: walk from corner 0 to corner 7 along the axes
          // in each of the 6 orders.
          static const int order[6][3] = { { 0, 1, 2 }, { 0, 2, 1 }, { 1, 0, 2 }, { 1, 2, 0 },
            { 2, 0, 1 }, { 2, 1, 0 } };
          for (const auto& o : order)
          {
            const int b1 = 1 << o[0];
            const int b2 = b1 | (1 << o[1]);
            AddPositive(pts, { corner(0), corner(b1), corner(b2), corner(7) }, cells);
          }
        }
        else
        {
          // Central tet on the corners of even global parity, one corner tet
          // at each corner of odd global parity.
          const int cellParity = (i + j + k) & 1;
          Tet central{};
          int n = 0;
          for (int b = 0; b < 8; ++b)
          {
            const int bitSum = (b & 1) + ((b >> 1) & 1) + ((b >> 2) & 1);
            const bool even = ((bitSum + cellParity) & 1) == 0;
            if (even)
            {
              central[n++] = corner(b);
            }
            else
            {
              AddPositive(pts, { corner(b), corner(b ^ 1), corner(b ^ 2), corner(b ^ 4) }, cells);
            }
          }
          AddPositive(pts, central, cells);
        }
      }
    }
  }
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  grid->SetPoints(pts);
  grid->SetCells(VTK_TETRA, cells);
  return grid;
}

void MoveRigidly(vtkUnstructuredGrid* grid, const double centre[3], const double anglesDeg[3],
  const double translation[3])
{
  const double k = std::acos(-1.0) / 180.0;
  const double cx = std::cos(anglesDeg[0] * k), sx = std::sin(anglesDeg[0] * k);
  const double cy = std::cos(anglesDeg[1] * k), sy = std::sin(anglesDeg[1] * k);
  const double cz = std::cos(anglesDeg[2] * k), sz = std::sin(anglesDeg[2] * k);
  // R = Rz * Ry * Rx (x first)
  const double r[3][3] = {
    { cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx },
    { sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx },
    { -sy, cy * sx, cy * cx },
  };
  TransformPoints(grid, centre, r, translation);
}

void TransformPoints(vtkUnstructuredGrid* grid, const double centre[3], const double r[3][3],
  const double translation[3])
{
  vtkPoints* pts = grid->GetPoints();
  for (vtkIdType i = 0; i < pts->GetNumberOfPoints(); ++i)
  {
    double p[3], q[3];
    pts->GetPoint(i, p);
    for (int a = 0; a < 3; ++a)
    {
      p[a] -= centre[a];
    }
    for (int a = 0; a < 3; ++a)
    {
      q[a] = r[a][0] * p[0] + r[a][1] * p[1] + r[a][2] * p[2] + centre[a] + translation[a];
    }
    pts->SetPoint(i, q);
  }
  pts->Modified();
}

int LayoutSize(const LayoutSpec& layout)
{
  return layout.Count[0] * layout.Count[1] * layout.Count[2];
}

vtkSmartPointer<vtkUnstructuredGrid> MakeLayoutBlock(
  const BlockSpec& block, const LayoutSpec& layout, int index)
{
  if (index < 0 || index >= LayoutSize(layout))
  {
    return nullptr;
  }
  auto grid = MakeTetBlock(block);
  if (!grid)
  {
    return nullptr;
  }
  const int cell[3] = { index % layout.Count[0], (index / layout.Count[0]) % layout.Count[1],
    index / (layout.Count[0] * layout.Count[1]) };
  // Deterministic pseudo-random jitter from the block index.
  const double t = index + 1.0;
  const double angles[3] = { layout.JitterAngleDeg * std::sin(1.7 * t + 0.3),
    layout.JitterAngleDeg * std::sin(2.9 * t + 1.1),
    layout.JitterAngleDeg * std::sin(4.3 * t + 2.3) };
  const double centre[3] = { 0.5 * block.Size[0], 0.5 * block.Size[1], 0.5 * block.Size[2] };
  double move[3];
  for (int a = 0; a < 3; ++a)
  {
    move[a] = block.Size[a] *
      (layout.Spacing * cell[a] + layout.JitterOffset * std::sin((3.1 + a) * t + 0.7 * a));
  }
  MoveRigidly(grid, centre, angles, move);
  return grid;
}
}
