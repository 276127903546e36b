// vtkHSSTetQuality: VTK access to the tetrahedral quality kernel
// (hssMeshQuality.h) for a vtkUnstructuredGrid.
//
// Usage (C++):
//   hss::meshing::TetQuality q = vtkHSSTetQuality::Evaluate(grid);
// Usage (C++ or Python):
//   vtkNew<vtkHSSTetQuality> quality;
//   if (quality->Compute(grid)) {
//     quality->GetMinDihedralDeg(); quality->GetMaxDihedralDeg();
//     quality->GetInverted(); quality->GetDegenerate();
//   }
// Only VTK_TETRA cells are evaluated; NumberOfOtherCells counts the rest.
#ifndef vtkHSSTetQuality_h
#define vtkHSSTetQuality_h

#include "hssFiltersMeshingModule.h" // export macro
#include "vtkObject.h"

#ifndef __VTK_WRAP__
#include "hssMeshQuality.h" // for TetQuality
#endif

class vtkUnstructuredGrid;

class HSSFILTERSMESHING_EXPORT vtkHSSTetQuality : public vtkObject
{
public:
  static vtkHSSTetQuality* New();
  vtkTypeMacro(vtkHSSTetQuality, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

#ifndef __VTK_WRAP__
  /// Quality of the grid's VTK_TETRA cells (other cell types are skipped).
  static hss::meshing::TetQuality Evaluate(vtkUnstructuredGrid* grid);
#endif

  /// Evaluates the grid and stores the results below; false if grid is null.
  bool Compute(vtkUnstructuredGrid* grid);

  vtkGetMacro(NumberOfTets, vtkIdType);
  vtkGetMacro(NumberOfOtherCells, vtkIdType);
  vtkGetMacro(MinDihedralDeg, double);
  vtkGetMacro(MaxDihedralDeg, double);
  vtkGetMacro(Inverted, vtkIdType);
  vtkGetMacro(Degenerate, vtkIdType);
  vtkGetMacro(MinVolume, double);
  vtkGetMacro(TotalVolume, double);

protected:
  vtkHSSTetQuality() = default;
  ~vtkHSSTetQuality() override = default;

  vtkIdType NumberOfTets = 0;
  vtkIdType NumberOfOtherCells = 0;
  double MinDihedralDeg = 0.0;
  double MaxDihedralDeg = 0.0;
  vtkIdType Inverted = 0;
  vtkIdType Degenerate = 0;
  double MinVolume = 0.0;
  double TotalVolume = 0.0;

private:
  vtkHSSTetQuality(const vtkHSSTetQuality&) = delete;
  void operator=(const vtkHSSTetQuality&) = delete;
};

#endif
