/**
 * @class   vtkHSSTissueCut
 * @brief   cuts a tetrahedral mesh along a blade's path (split or remove)
 *
 * Input 0 (vtkUnstructuredGrid): the tissue, VTK_TETRA cells only, positively
 * oriented. An optional point array `Fixed` (non-zero: held) decides which
 * pieces cut off are fragments.
 * Input 1 (vtkPolyData): the blade path: each line cell of two points is the
 * cutting edge at one instant, in time order (without lines, the points are
 * taken in pairs). Consecutive blades make one cut step each (the quad the
 * edge sweeps), as the physics thread's steps would (hssTetCut.h).
 *
 * Output (vtkUnstructuredGrid): the cut mesh, only VTK_TETRA cells, in the
 * rest shape of input 0's points, with the input's point and cell data
 * carried over, plus cell data `OriginalCellId` and `CutFaces` (bit k set:
 * the face opposite the cell's point k is a cut face), point data
 * `OriginalPointId`, and field data `TetsBefore`, `TetsAfter`, `TetsSplit`
 * (input tets now in pieces), `TetsRemoved`, `PointsBefore`, `PointsAfter`,
 * `VolumeBefore`, `VolumeAfter` (m^3), `MinDihedralDeg`, `Fragments`,
 * `CutStepMs` (one value per step) and `TotalMs`.
 *
 * Bad input (non-tetra cells, NaN, inverted or zero-volume tets, an empty
 * mesh, a blade with NaN or zero length) is an error naming the problem,
 * and the output is the input unchanged; a blade that misses is no change.
 *
 * @code
 * vtkNew<vtkHSSTissueCut> cut;
 * cut->SetInputConnection(0, kidney->GetOutputPort());
 * cut->SetInputConnection(1, bladePath->GetOutputPort());
 * cut->SetModeToSplit();
 * cut->Update();
 * @endcode
 */
#ifndef vtkHSSTissueCut_h
#define vtkHSSTissueCut_h

#include "hssFiltersCuttingModule.h" // export macro
#include "vtkUnstructuredGridAlgorithm.h"

#include <string> // for LastError

class HSSFILTERSCUTTING_EXPORT vtkHSSTissueCut : public vtkUnstructuredGridAlgorithm
{
public:
  static vtkHSSTissueCut* New();
  vtkTypeMacro(vtkHSSTissueCut, vtkUnstructuredGridAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum Modes
  {
    SPLIT = 0,
    REMOVE = 1
  };
  ///@{
  /// SPLIT (default): crossed tets are split and the sides separate;
  /// REMOVE: crossed tets are deleted.
  vtkSetClampMacro(Mode, int, SPLIT, REMOVE);
  vtkGetMacro(Mode, int);
  void SetModeToSplit() { this->SetMode(SPLIT); }
  void SetModeToRemove() { this->SetMode(REMOVE); }
  ///@}

  ///@{
  /// A crossing closer than this fraction of its edge to a node snaps to it.
  vtkSetClampMacro(SnapFraction, double, 0.0, 0.45);
  vtkGetMacro(SnapFraction, double);
  ///@}

  ///@{
  /// No tet made by a split has a dihedral angle below this (degrees).
  vtkSetClampMacro(MinDihedralDeg, double, 0.0, 30.0);
  vtkGetMacro(MinDihedralDeg, double);
  ///@}

  ///@{
  /// Remove pieces that a cut separates from every fixed node (or, with no
  /// `Fixed` array, from the largest piece). Off: they are kept.
  vtkSetMacro(RemoveFragments, bool);
  vtkGetMacro(RemoveFragments, bool);
  vtkBooleanMacro(RemoveFragments, bool);
  ///@}

  /// Why the last execution refused to cut ("" when it cut).
  const char* GetLastError() const { return this->LastError.c_str(); }

protected:
  vtkHSSTissueCut();
  ~vtkHSSTissueCut() override = default;
  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  int Mode = SPLIT;
  double SnapFraction = 0.25;
  double MinDihedralDeg = 3.0;
  bool RemoveFragments = false;
  std::string LastError;

private:
  vtkHSSTissueCut(const vtkHSSTissueCut&) = delete;
  void operator=(const vtkHSSTissueCut&) = delete;
};

#endif
