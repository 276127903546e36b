#include "vtkHSSContactHighlight.h"

#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDataSet.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMapper.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkSmartPointer.h"
#include "vtkUnsignedCharArray.h"

#include <cmath>

vtkStandardNewMacro(vtkHSSContactHighlight);

vtkHSSContactHighlight::vtkHSSContactHighlight()
{
  this->SetPointFlagArrayName("Colliding");
  this->SetCellFlagArrayName("CollidingTet");
  this->SetOutputArrayName("ContactColors");
}

vtkHSSContactHighlight::~vtkHSSContactHighlight()
{
  this->SetPointFlagArrayName(nullptr);
  this->SetCellFlagArrayName(nullptr);
  this->SetOutputArrayName(nullptr);
}

namespace
{
unsigned char ToByte(double c)
{
  c = c < 0 ? 0 : (c > 1 ? 1 : c);
  return static_cast<unsigned char>(std::lround(255.0 * c));
}

// Fills `out` (n RGB tuples) from `flags` (nullptr: none flagged); returns
// the flagged count.
vtkIdType Colour(vtkDataArray* flags, vtkIdType n, const unsigned char base[3],
  const unsigned char contact[3], vtkUnsignedCharArray* out)
{
  out->SetNumberOfComponents(3);
  out->SetNumberOfTuples(n);
  unsigned char* rgb = out->GetPointer(0);
  vtkIdType count = 0;
  for (vtkIdType i = 0; i < n; ++i)
  {
    const bool on = flags && flags->GetComponent(i, 0) != 0.0;
    const unsigned char* c = on ? contact : base;
    rgb[3 * i] = c[0];
    rgb[3 * i + 1] = c[1];
    rgb[3 * i + 2] = c[2];
    count += on ? 1 : 0;
  }
  return count;
}
} // namespace

int vtkHSSContactHighlight::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkDataSet* input = vtkDataSet::GetData(inputVector[0], 0);
  vtkDataSet* output = vtkDataSet::GetData(outputVector, 0);
  if (!input || !output)
  {
    vtkErrorMacro("vtkHSSContactHighlight needs a vtkDataSet input");
    return 0;
  }
  if (!this->OutputArrayName || !*this->OutputArrayName)
  {
    vtkErrorMacro("OutputArrayName is empty");
    return 0;
  }
  output->ShallowCopy(input);
  this->NumberOfContactPoints = 0;
  this->NumberOfContactCells = 0;

  vtkDataArray* pflags =
    this->PointFlagArrayName ? input->GetPointData()->GetArray(this->PointFlagArrayName) : nullptr;
  vtkDataArray* cflags =
    this->CellFlagArrayName ? input->GetCellData()->GetArray(this->CellFlagArrayName) : nullptr;
  if (pflags &&
    (pflags->GetNumberOfComponents() != 1 ||
      pflags->GetNumberOfTuples() != input->GetNumberOfPoints()))
  {
    vtkErrorMacro("point array '" << this->PointFlagArrayName << "' must have 1 component and "
                                  << input->GetNumberOfPoints() << " tuples, it has "
                                  << pflags->GetNumberOfComponents() << " and "
                                  << pflags->GetNumberOfTuples());
    return 0;
  }
  if (cflags &&
    (cflags->GetNumberOfComponents() != 1 ||
      cflags->GetNumberOfTuples() != input->GetNumberOfCells()))
  {
    vtkErrorMacro("cell array '" << this->CellFlagArrayName << "' must have 1 component and "
                                 << input->GetNumberOfCells() << " tuples, it has "
                                 << cflags->GetNumberOfComponents() << " and "
                                 << cflags->GetNumberOfTuples());
    return 0;
  }

  const unsigned char base[3] = { ToByte(this->BaseColor[0]), ToByte(this->BaseColor[1]),
    ToByte(this->BaseColor[2]) };
  const unsigned char contact[3] = { ToByte(this->ContactColor[0]), ToByte(this->ContactColor[1]),
    ToByte(this->ContactColor[2]) };

  auto pc = vtkSmartPointer<vtkUnsignedCharArray>::New();
  pc->SetName(this->OutputArrayName);
  this->NumberOfContactPoints = Colour(pflags, input->GetNumberOfPoints(), base, contact, pc);
  output->GetPointData()->AddArray(pc);

  auto cc = vtkSmartPointer<vtkUnsignedCharArray>::New();
  cc->SetName(this->OutputArrayName);
  this->NumberOfContactCells = Colour(cflags, input->GetNumberOfCells(), base, contact, cc);
  output->GetCellData()->AddArray(cc);
  return 1;
}

void vtkHSSContactHighlight::ConfigureMapper(vtkMapper* mapper, int association, const char* name)
{
  if (!mapper)
  {
    return;
  }
  mapper->ScalarVisibilityOn();
  mapper->SetColorModeToDirectScalars();
  if (association == CELLS)
  {
    mapper->SetScalarModeToUseCellFieldData();
  }
  else
  {
    mapper->SetScalarModeToUsePointFieldData();
  }
  mapper->SelectColorArray(name ? name : "ContactColors");
}

void vtkHSSContactHighlight::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent
     << "PointFlagArrayName: " << (this->PointFlagArrayName ? this->PointFlagArrayName : "(none)")
     << "\n";
  os << indent
     << "CellFlagArrayName: " << (this->CellFlagArrayName ? this->CellFlagArrayName : "(none)")
     << "\n";
  os << indent << "OutputArrayName: " << (this->OutputArrayName ? this->OutputArrayName : "(none)")
     << "\n";
  os << indent << "BaseColor: (" << this->BaseColor[0] << ", " << this->BaseColor[1] << ", "
     << this->BaseColor[2] << ")\n";
  os << indent << "ContactColor: (" << this->ContactColor[0] << ", " << this->ContactColor[1]
     << ", " << this->ContactColor[2] << ")\n";
  os << indent << "NumberOfContactPoints: " << this->NumberOfContactPoints << "\n";
  os << indent << "NumberOfContactCells: " << this->NumberOfContactCells << "\n";
}
