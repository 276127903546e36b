#include "vtkHSSTetQuality.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkCellTypes.h"
#include "vtkDoubleArray.h"
#include "vtkObjectFactory.h"
#include "vtkPoints.h"
#include "vtkUnstructuredGrid.h"

#include <vector>

vtkStandardNewMacro(vtkHSSTetQuality);

hss::meshing::TetQuality vtkHSSTetQuality::Evaluate(vtkUnstructuredGrid* grid)
{
  hss::meshing::TetQuality none;
  if (!grid || !grid->GetPoints())
  {
    return none;
  }
  const vtkIdType np = grid->GetNumberOfPoints();
  std::vector<double> xyz(3 * static_cast<size_t>(np));
  for (vtkIdType i = 0; i < np; ++i)
  {
    grid->GetPoint(i, &xyz[3 * i]);
  }
  std::vector<std::int64_t> tets;
  tets.reserve(4 * static_cast<size_t>(grid->GetNumberOfCells()));
  auto it = vtk::TakeSmartPointer(grid->GetCells()->NewIterator());
  for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell())
  {
    const vtkIdType cellId = it->GetCurrentCellId();
    vtkIdType n;
    const vtkIdType* ids;
    it->GetCurrentCell(n, ids);
    if (grid->GetCellType(cellId) == VTK_TETRA && n == 4)
    {
      tets.insert(tets.end(), ids, ids + 4);
    }
  }
  return hss::meshing::ComputeTetQuality(
    xyz.data(), np, tets.data(), static_cast<std::int64_t>(tets.size() / 4));
}

bool vtkHSSTetQuality::Compute(vtkUnstructuredGrid* grid)
{
  if (!grid)
  {
    vtkErrorMacro("Compute: no grid given");
    return false;
  }
  const hss::meshing::TetQuality q = Evaluate(grid);
  this->NumberOfTets = q.NumberOfTets;
  this->NumberOfOtherCells = grid->GetNumberOfCells() - q.NumberOfTets;
  this->MinDihedralDeg = q.MinDihedralDeg;
  this->MaxDihedralDeg = q.MaxDihedralDeg;
  this->Inverted = q.Inverted;
  this->Degenerate = q.Degenerate;
  this->MinVolume = q.MinVolume;
  this->TotalVolume = q.TotalVolume;
  this->Modified();
  return true;
}

void vtkHSSTetQuality::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "NumberOfTets: " << this->NumberOfTets << "\n";
  os << indent << "NumberOfOtherCells: " << this->NumberOfOtherCells << "\n";
  os << indent << "MinDihedralDeg: " << this->MinDihedralDeg << "\n";
  os << indent << "MaxDihedralDeg: " << this->MaxDihedralDeg << "\n";
  os << indent << "Inverted: " << this->Inverted << "\n";
  os << indent << "Degenerate: " << this->Degenerate << "\n";
  os << indent << "MinVolume: " << this->MinVolume << "\n";
  os << indent << "TotalVolume: " << this->TotalVolume << "\n";
}
