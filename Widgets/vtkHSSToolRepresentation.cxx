#include "vtkHSSToolRepresentation.h"

#include "vtkActor.h"
#include "vtkCamera.h"
#include "vtkCellPicker.h"
#include "vtkInteractorObserver.h"
#include "vtkMath.h"
#include "vtkObjectFactory.h"
#include "vtkPickingManager.h"
#include "vtkPolyDataMapper.h"
#include "vtkPropCollection.h"
#include "vtkProperty.h"
#include "vtkRenderWindowInteractor.h"
#include "vtkRenderer.h"
#include "vtkSphereSource.h"

#include <algorithm>

vtkStandardNewMacro(vtkHSSToolRepresentation);

vtkHSSToolRepresentation::vtkHSSToolRepresentation()
{
  this->Sphere = vtkSphereSource::New();
  this->Sphere->SetThetaResolution(32);
  this->Sphere->SetPhiResolution(16);
  this->Mapper = vtkPolyDataMapper::New();
  this->Mapper->SetInputConnection(this->Sphere->GetOutputPort());
  this->Property = vtkProperty::New();
  this->Property->SetColor(0.75, 0.75, 0.8);
  this->Property->SetSpecular(0.4);
  this->Property->SetSpecularPower(30);
  this->SelectedProperty = vtkProperty::New();
  this->SelectedProperty->DeepCopy(this->Property);
  this->SelectedProperty->SetColor(1.0, 0.85, 0.3);
  this->Actor = vtkActor::New();
  this->Actor->SetMapper(this->Mapper);
  this->Actor->SetProperty(this->Property);
  this->Picker = vtkCellPicker::New();
  this->Picker->SetTolerance(0.002);
  this->Picker->PickFromListOn();
  this->Picker->AddPickList(this->Actor);
  this->InteractionState = Outside;
}

vtkHSSToolRepresentation::~vtkHSSToolRepresentation()
{
  this->Sphere->Delete();
  this->Mapper->Delete();
  this->Actor->Delete();
  this->Property->Delete();
  this->SelectedProperty->Delete();
  this->Picker->Delete();
}

void vtkHSSToolRepresentation::RegisterPickers()
{
  vtkPickingManager* pm = this->GetPickingManager();
  if (pm)
  {
    pm->AddPicker(this->Picker, this);
  }
}

void vtkHSSToolRepresentation::SetCenter(double x, double y, double z)
{
  double c[3] = { x, y, z };
  for (int i = 0; i < 3; ++i)
  {
    const double lo = this->WorkspaceBounds[2 * i];
    const double hi = this->WorkspaceBounds[2 * i + 1];
    if (lo <= hi)
    {
      c[i] = std::min(std::max(c[i], lo), hi);
    }
  }
  if (c[0] != this->Center[0] || c[1] != this->Center[1] || c[2] != this->Center[2])
  {
    std::copy(c, c + 3, this->Center);
    this->Modified();
  }
}

void vtkHSSToolRepresentation::PlaceWidget(double bounds[6])
{
  double b[6];
  double c[3];
  this->AdjustBounds(bounds, b, c);
  std::copy(b, b + 6, this->InitialBounds);
  this->InitialLength = std::sqrt(vtkMath::Distance2BetweenPoints(b, b + 3));
  this->SetCenter(c);
  this->BuildRepresentation();
}

void vtkHSSToolRepresentation::BuildRepresentation()
{
  if (this->BuildTime < this->GetMTime())
  {
    this->Sphere->SetCenter(this->Center);
    this->Sphere->SetRadius(this->Radius);
    this->BuildTime.Modified();
  }
}

int vtkHSSToolRepresentation::ComputeInteractionState(int X, int Y, int vtkNotUsed(modify))
{
  this->BuildRepresentation();
  this->Sphere->Update();
  vtkAssemblyPath* path = this->GetAssemblyPath(X, Y, 0.0, this->Picker);
  this->InteractionState = path ? OnTool : Outside;
  return this->InteractionState;
}

void vtkHSSToolRepresentation::StartWidgetInteraction(double eventPos[2])
{
  this->StartEventPosition[0] = eventPos[0];
  this->StartEventPosition[1] = eventPos[1];
  this->StartEventPosition[2] = 0.0;
  this->LastEventPosition[0] = eventPos[0];
  this->LastEventPosition[1] = eventPos[1];
  this->InteractionState = Moving;
}

void vtkHSSToolRepresentation::WidgetInteraction(double eventPos[2])
{
  if (!this->Renderer)
  {
    vtkErrorMacro("WidgetInteraction: no renderer set");
    return;
  }
  // Display -> world at the depth of the tool's center: the tool stays under the cursor.
  double focal[4];
  vtkInteractorObserver::ComputeWorldToDisplay(
    this->Renderer, this->Center[0], this->Center[1], this->Center[2], focal);
  double p0[4];
  double p1[4];
  vtkInteractorObserver::ComputeDisplayToWorld(
    this->Renderer, this->LastEventPosition[0], this->LastEventPosition[1], focal[2], p0);
  vtkInteractorObserver::ComputeDisplayToWorld(
    this->Renderer, eventPos[0], eventPos[1], focal[2], p1);
  this->SetCenter(this->Center[0] + p1[0] - p0[0], this->Center[1] + p1[1] - p0[1],
    this->Center[2] + p1[2] - p0[2]);
  this->LastEventPosition[0] = eventPos[0];
  this->LastEventPosition[1] = eventPos[1];
  this->BuildRepresentation();
}

void vtkHSSToolRepresentation::Push(double steps)
{
  if (!this->Renderer || !this->Renderer->GetActiveCamera())
  {
    vtkErrorMacro("Push: no renderer or camera set");
    return;
  }
  double d[3];
  this->Renderer->GetActiveCamera()->GetDirectionOfProjection(d);
  const double step = (this->PushStep > 0 ? this->PushStep : 0.5 * this->Radius) * steps;
  this->SetCenter(
    this->Center[0] + step * d[0], this->Center[1] + step * d[1], this->Center[2] + step * d[2]);
  this->BuildRepresentation();
}

void vtkHSSToolRepresentation::Highlight(int highlight)
{
  this->Actor->SetProperty(highlight ? this->SelectedProperty : this->Property);
}

double* vtkHSSToolRepresentation::GetBounds()
{
  this->BuildRepresentation();
  return this->Actor->GetBounds();
}

void vtkHSSToolRepresentation::GetActors(vtkPropCollection* pc)
{
  this->Actor->GetActors(pc);
}

void vtkHSSToolRepresentation::ReleaseGraphicsResources(vtkWindow* w)
{
  this->Actor->ReleaseGraphicsResources(w);
}

int vtkHSSToolRepresentation::RenderOpaqueGeometry(vtkViewport* v)
{
  this->BuildRepresentation();
  return this->Actor->RenderOpaqueGeometry(v);
}

int vtkHSSToolRepresentation::RenderTranslucentPolygonalGeometry(vtkViewport* v)
{
  this->BuildRepresentation();
  return this->Actor->RenderTranslucentPolygonalGeometry(v);
}

vtkTypeBool vtkHSSToolRepresentation::HasTranslucentPolygonalGeometry()
{
  this->BuildRepresentation();
  return this->Actor->HasTranslucentPolygonalGeometry();
}

void vtkHSSToolRepresentation::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Center: (" << this->Center[0] << ", " << this->Center[1] << ", "
     << this->Center[2] << ")\n";
  os << indent << "Radius: " << this->Radius << "\n";
  os << indent << "PushStep: " << this->PushStep << "\n";
  os << indent << "WorkspaceBounds: (" << this->WorkspaceBounds[0] << ", "
     << this->WorkspaceBounds[1] << ", " << this->WorkspaceBounds[2] << ", "
     << this->WorkspaceBounds[3] << ", " << this->WorkspaceBounds[4] << ", "
     << this->WorkspaceBounds[5] << ")\n";
}
