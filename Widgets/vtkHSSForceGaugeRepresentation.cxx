#include "vtkHSSForceGaugeRepresentation.h"

#include "vtkActor.h"
#include "vtkActor2D.h"
#include "vtkArrowSource.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkCoordinate.h"
#include "vtkMath.h"
#include "vtkObjectFactory.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkPolyDataMapper.h"
#include "vtkPolyDataMapper2D.h"
#include "vtkPropCollection.h"
#include "vtkProperty.h"
#include "vtkProperty2D.h"
#include "vtkTextActor.h"
#include "vtkTextProperty.h"
#include "vtkTransform.h"
#include "vtkTransformPolyDataFilter.h"
#include "vtkUnsignedCharArray.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

vtkStandardNewMacro(vtkHSSForceGaugeRepresentation);

vtkHSSForceGaugeRepresentation::vtkHSSForceGaugeRepresentation()
{
  this->Arrow = vtkArrowSource::New();
  this->Arrow->SetTipResolution(24);
  this->Arrow->SetShaftResolution(24);
  this->Arrow->SetShaftRadius(0.04);
  this->Arrow->SetTipRadius(0.1);
  this->ArrowTransform = vtkTransform::New();
  this->ArrowFilter = vtkTransformPolyDataFilter::New();
  this->ArrowFilter->SetInputConnection(this->Arrow->GetOutputPort());
  this->ArrowFilter->SetTransform(this->ArrowTransform);
  this->ArrowMapper = vtkPolyDataMapper::New();
  this->ArrowMapper->SetInputConnection(this->ArrowFilter->GetOutputPort());
  this->ArrowActor = vtkActor::New();
  this->ArrowActor->SetMapper(this->ArrowMapper);
  this->ArrowActor->PickableOff();

  this->Bar = vtkPolyData::New();
  vtkCoordinate* coord = vtkCoordinate::New();
  coord->SetCoordinateSystemToNormalizedViewport();
  this->BarMapper = vtkPolyDataMapper2D::New();
  this->BarMapper->SetInputData(this->Bar);
  this->BarMapper->SetTransformCoordinate(coord);
  this->BarMapper->SetScalarModeToUseCellData();
  this->BarMapper->SetColorModeToDirectScalars();
  coord->Delete();
  this->BarActor = vtkActor2D::New();
  this->BarActor->SetMapper(this->BarMapper);

  this->Frame = vtkPolyData::New();
  vtkCoordinate* fcoord = vtkCoordinate::New();
  fcoord->SetCoordinateSystemToNormalizedViewport();
  this->FrameMapper = vtkPolyDataMapper2D::New();
  this->FrameMapper->SetInputData(this->Frame);
  this->FrameMapper->SetTransformCoordinate(fcoord);
  this->FrameMapper->ScalarVisibilityOff();
  fcoord->Delete();
  this->FrameActor = vtkActor2D::New();
  this->FrameActor->SetMapper(this->FrameMapper);
  this->FrameActor->GetProperty()->SetLineWidth(2);
  this->FrameActor->GetProperty()->SetColor(1, 1, 1);

  this->LabelActor = vtkTextActor::New();
  this->LabelActor->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  vtkTextProperty* tp = this->LabelActor->GetTextProperty();
  tp->SetFontSize(16);
  tp->SetColor(1, 1, 1);
  tp->SetFontFamilyToArial();
  tp->SetVerticalJustificationToBottom();
}

vtkHSSForceGaugeRepresentation::~vtkHSSForceGaugeRepresentation()
{
  this->Arrow->Delete();
  this->ArrowTransform->Delete();
  this->ArrowFilter->Delete();
  this->ArrowMapper->Delete();
  this->ArrowActor->Delete();
  this->Bar->Delete();
  this->BarMapper->Delete();
  this->BarActor->Delete();
  this->Frame->Delete();
  this->FrameMapper->Delete();
  this->FrameActor->Delete();
  this->LabelActor->Delete();
}

double vtkHSSForceGaugeRepresentation::GetMagnitude() const
{
  return std::sqrt(this->Force[0] * this->Force[0] + this->Force[1] * this->Force[1] +
    this->Force[2] * this->Force[2]);
}

bool vtkHSSForceGaugeRepresentation::GetOverLimit() const
{
  return this->GetMagnitude() > this->ForceLimit;
}

double vtkHSSForceGaugeRepresentation::GetFillFraction() const
{
  const double f = this->GetMagnitude() / (this->GaugeRange * this->ForceLimit);
  return std::isfinite(f) ? std::min(std::max(f, 0.0), 1.0) : 1.0;
}

void vtkHSSForceGaugeRepresentation::BuildArrow()
{
  const double mag = this->GetMagnitude();
  const double length = mag * this->ArrowScale;
  const bool visible = std::isfinite(length) && length > 0.0;
  this->ArrowActor->SetVisibility(visible);
  const double* color = this->GetOverLimit() ? this->OverLimitColor : this->NormalColor;
  this->ArrowActor->GetProperty()->SetColor(color[0], color[1], color[2]);
  if (!visible)
  {
    return;
  }
  // The arrow source points along +x with unit length: rotate +x onto the force.
  double dir[3] = { this->Force[0] / mag, this->Force[1] / mag, this->Force[2] / mag };
  const double x[3] = { 1, 0, 0 };
  double axis[3];
  vtkMath::Cross(x, dir, axis);
  const double s = vtkMath::Norm(axis);
  const double c = vtkMath::Dot(x, dir);
  const double angle = vtkMath::DegreesFromRadians(std::atan2(s, c));
  this->ArrowTransform->Identity();
  this->ArrowTransform->Translate(this->Origin);
  if (s > 1e-12)
  {
    this->ArrowTransform->RotateWXYZ(angle, axis);
  }
  else if (c < 0)
  {
    this->ArrowTransform->RotateWXYZ(180.0, 0, 0, 1);
  }
  this->ArrowTransform->Scale(length, length, length);
}

void vtkHSSForceGaugeRepresentation::BuildBar()
{
  const double x0 = this->Position[0];
  const double y0 = this->Position[1];
  const double w = this->Size[0];
  const double h = this->Size[1];
  const double fill = this->GetFillFraction();
  const double tick = x0 + w / this->GaugeRange;

  vtkPoints* pts = vtkPoints::New();
  auto quad = [&](double xa, double ya, double xb, double yb)
  {
    const vtkIdType id = pts->GetNumberOfPoints();
    pts->InsertNextPoint(xa, ya, 0);
    pts->InsertNextPoint(xb, ya, 0);
    pts->InsertNextPoint(xb, yb, 0);
    pts->InsertNextPoint(xa, yb, 0);
    return id;
  };
  vtkCellArray* polys = vtkCellArray::New();
  vtkUnsignedCharArray* colors = vtkUnsignedCharArray::New();
  colors->SetNumberOfComponents(3);
  auto rgb = [&](const double* c)
  { colors->InsertNextTuple3(255.0 * c[0], 255.0 * c[1], 255.0 * c[2]); };
  const double background[3] = { 0.15, 0.15, 0.15 };

  vtkIdType b = quad(x0, y0, x0 + w, y0 + h);
  vtkIdType ids[4] = { b, b + 1, b + 2, b + 3 };
  polys->InsertNextCell(4, ids);
  rgb(background);
  if (fill > 0)
  {
    b = quad(x0, y0, x0 + fill * w, y0 + h);
    vtkIdType f[4] = { b, b + 1, b + 2, b + 3 };
    polys->InsertNextCell(4, f);
    rgb(this->GetOverLimit() ? this->OverLimitColor : this->NormalColor);
  }
  this->Bar->Initialize();
  this->Bar->SetPoints(pts);
  this->Bar->SetPolys(polys);
  colors->SetName("Colors");
  this->Bar->GetCellData()->SetScalars(colors);
  pts->Delete();
  polys->Delete();
  colors->Delete();

  // The frame and the limit tick, drawn over the bar.
  vtkPoints* fpts = vtkPoints::New();
  fpts->InsertNextPoint(x0, y0, 0);
  fpts->InsertNextPoint(x0 + w, y0, 0);
  fpts->InsertNextPoint(x0 + w, y0 + h, 0);
  fpts->InsertNextPoint(x0, y0 + h, 0);
  fpts->InsertNextPoint(tick, y0 - 0.25 * h, 0);
  fpts->InsertNextPoint(tick, y0 + 1.25 * h, 0);
  vtkCellArray* lines = vtkCellArray::New();
  const vtkIdType frame[5] = { 0, 1, 2, 3, 0 };
  lines->InsertNextCell(5, frame);
  const vtkIdType t[2] = { 4, 5 };
  lines->InsertNextCell(2, t);
  this->Frame->Initialize();
  this->Frame->SetPoints(fpts);
  this->Frame->SetLines(lines);
  fpts->Delete();
  lines->Delete();

  char text[128];
  std::snprintf(text, sizeof(text), "force %.2f N  (limit %.2f N)%s", this->GetMagnitude(),
    this->ForceLimit, this->GetOverLimit() ? "  OVER LIMIT" : "");
  this->LabelActor->SetInput(text);
  this->LabelActor->SetPosition(x0, y0 + 1.5 * h);
}

void vtkHSSForceGaugeRepresentation::BuildRepresentation()
{
  if (this->BuildTime < this->GetMTime())
  {
    this->BuildArrow();
    this->BuildBar();
    this->BuildTime.Modified();
  }
}

void vtkHSSForceGaugeRepresentation::GetActors(vtkPropCollection* pc)
{
  this->ArrowActor->GetActors(pc);
}

void vtkHSSForceGaugeRepresentation::GetActors2D(vtkPropCollection* pc)
{
  pc->AddItem(this->BarActor);
  pc->AddItem(this->FrameActor);
  pc->AddItem(this->LabelActor);
}

void vtkHSSForceGaugeRepresentation::ReleaseGraphicsResources(vtkWindow* w)
{
  this->ArrowActor->ReleaseGraphicsResources(w);
  this->BarActor->ReleaseGraphicsResources(w);
  this->FrameActor->ReleaseGraphicsResources(w);
  this->LabelActor->ReleaseGraphicsResources(w);
}

int vtkHSSForceGaugeRepresentation::RenderOpaqueGeometry(vtkViewport* v)
{
  this->BuildRepresentation();
  int n = 0;
  if (this->ArrowActor->GetVisibility())
  {
    n += this->ArrowActor->RenderOpaqueGeometry(v);
  }
  n += this->BarActor->RenderOpaqueGeometry(v);
  n += this->FrameActor->RenderOpaqueGeometry(v);
  n += this->LabelActor->RenderOpaqueGeometry(v);
  return n;
}

int vtkHSSForceGaugeRepresentation::RenderTranslucentPolygonalGeometry(vtkViewport* v)
{
  this->BuildRepresentation();
  return this->ArrowActor->GetVisibility() ? this->ArrowActor->RenderTranslucentPolygonalGeometry(v)
                                           : 0;
}

vtkTypeBool vtkHSSForceGaugeRepresentation::HasTranslucentPolygonalGeometry()
{
  this->BuildRepresentation();
  return this->ArrowActor->GetVisibility() && this->ArrowActor->HasTranslucentPolygonalGeometry();
}

int vtkHSSForceGaugeRepresentation::RenderOverlay(vtkViewport* v)
{
  this->BuildRepresentation();
  return this->BarActor->RenderOverlay(v) + this->FrameActor->RenderOverlay(v) +
    this->LabelActor->RenderOverlay(v);
}

void vtkHSSForceGaugeRepresentation::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Force: (" << this->Force[0] << ", " << this->Force[1] << ", " << this->Force[2]
     << ")\n";
  os << indent << "Origin: (" << this->Origin[0] << ", " << this->Origin[1] << ", "
     << this->Origin[2] << ")\n";
  os << indent << "ForceLimit: " << this->ForceLimit << "\n";
  os << indent << "GaugeRange: " << this->GaugeRange << "\n";
  os << indent << "ArrowScale: " << this->ArrowScale << "\n";
  os << indent << "Position: (" << this->Position[0] << ", " << this->Position[1] << ")\n";
  os << indent << "Size: (" << this->Size[0] << ", " << this->Size[1] << ")\n";
}
