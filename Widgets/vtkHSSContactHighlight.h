/**
 * @class   vtkHSSContactHighlight
 * @brief   colours a mesh's colliding points and cells
 *
 * Reads the collision flags that vtkHSSCollisionDetection attaches to its
 * outputs, the point array `Colliding` and the cell array `CollidingTet`
 * (any numeric type, one component, non-zero = in contact; the names are
 * settable), and adds RGB unsigned char arrays named OutputArrayName
 * (default `ContactColors`) to point data and cell data: ContactColor where
 * flagged, BaseColor elsewhere. A missing flag array means "no contacts" (a
 * mesh that touches nothing). ConfigureMapper() makes a mapper show them.
 */
#ifndef vtkHSSContactHighlight_h
#define vtkHSSContactHighlight_h

#include "hssWidgetsModule.h" // export macro
#include "vtkPassInputTypeAlgorithm.h"

class vtkMapper;

class HSSWIDGETS_EXPORT vtkHSSContactHighlight : public vtkPassInputTypeAlgorithm
{
public:
  static vtkHSSContactHighlight* New();
  vtkTypeMacro(vtkHSSContactHighlight, vtkPassInputTypeAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// Names of the input flag arrays and of the output colour arrays.
  vtkSetStringMacro(PointFlagArrayName);
  vtkGetStringMacro(PointFlagArrayName);
  vtkSetStringMacro(CellFlagArrayName);
  vtkGetStringMacro(CellFlagArrayName);
  vtkSetStringMacro(OutputArrayName);
  vtkGetStringMacro(OutputArrayName);
  ///@}

  ///@{
  /// Colours (RGB in [0, 1]) of untouched and of contacting points/cells.
  vtkSetVector3Macro(BaseColor, double);
  vtkGetVector3Macro(BaseColor, double);
  vtkSetVector3Macro(ContactColor, double);
  vtkGetVector3Macro(ContactColor, double);
  ///@}

  ///@{
  /// Flagged points / cells found by the last update.
  vtkGetMacro(NumberOfContactPoints, vtkIdType);
  vtkGetMacro(NumberOfContactCells, vtkIdType);
  ///@}

  enum Association
  {
    POINTS = 0,
    CELLS = 1
  };

  /// Sets up `mapper` to draw the colour array of the given association
  /// (POINTS: smooth per-vertex colours, CELLS: flat per-cell colours).
  static void ConfigureMapper(vtkMapper* mapper, int association, const char* arrayName = nullptr);

protected:
  vtkHSSContactHighlight();
  ~vtkHSSContactHighlight() override;

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  char* PointFlagArrayName = nullptr;
  char* CellFlagArrayName = nullptr;
  char* OutputArrayName = nullptr;
  double BaseColor[3] = { 0.85, 0.55, 0.5 };
  double ContactColor[3] = { 1.0, 0.9, 0.1 };
  vtkIdType NumberOfContactPoints = 0;
  vtkIdType NumberOfContactCells = 0;

private:
  vtkHSSContactHighlight(const vtkHSSContactHighlight&) = delete;
  void operator=(const vtkHSSContactHighlight&) = delete;
};

#endif
