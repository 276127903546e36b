#include "vtkHSSLabelSurface.h"

#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"

vtkStandardNewMacro(vtkHSSLabelSurface);

vtkHSSLabelSurface::vtkHSSLabelSurface() = default;
vtkHSSLabelSurface::~vtkHSSLabelSurface() = default;

int vtkHSSLabelSurface::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
  return 1;
}

int vtkHSSLabelSurface::RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*)
{
  vtkErrorMacro("label surface extraction is not built yet");
  return 0;
}

void vtkHSSLabelSurface::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Label: " << this->Label << "\n";
}
