#include "vtkHSSTetGenMesher.h"

#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkPolyData.h"
#include "vtkUnstructuredGrid.h"

vtkStandardNewMacro(vtkHSSTetGenMesher);

vtkHSSTetGenMesher::vtkHSSTetGenMesher() = default;
vtkHSSTetGenMesher::~vtkHSSTetGenMesher() = default;

int vtkHSSTetGenMesher::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
  return 1;
}

int vtkHSSTetGenMesher::RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*)
{
  this->ErrorMessage = "TetGen meshing is not built yet";
  vtkErrorMacro(<< this->ErrorMessage);
  return 0;
}

void vtkHSSTetGenMesher::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "RadiusEdgeRatio: " << this->RadiusEdgeRatio << "\n";
}
