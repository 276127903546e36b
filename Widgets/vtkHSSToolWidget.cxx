#include "vtkHSSToolWidget.h"

#include "vtkCallbackCommand.h"
#include "vtkCommand.h"
#include "vtkHSSToolRepresentation.h"
#include "vtkObjectFactory.h"
#include "vtkRenderWindowInteractor.h"
#include "vtkWidgetCallbackMapper.h"
#include "vtkWidgetEvent.h"

vtkStandardNewMacro(vtkHSSToolWidget);

vtkHSSToolWidget::vtkHSSToolWidget()
{
  this->ManagesCursor = 0;
  this->CallbackMapper->SetCallbackMethod(
    vtkCommand::LeftButtonPressEvent, vtkWidgetEvent::Select, this, vtkHSSToolWidget::SelectAction);
  this->CallbackMapper->SetCallbackMethod(vtkCommand::LeftButtonReleaseEvent,
    vtkWidgetEvent::EndSelect, this, vtkHSSToolWidget::EndSelectAction);
  this->CallbackMapper->SetCallbackMethod(
    vtkCommand::MouseMoveEvent, vtkWidgetEvent::Move, this, vtkHSSToolWidget::MoveAction);
  this->CallbackMapper->SetCallbackMethod(
    vtkCommand::MouseWheelBackwardEvent, vtkWidgetEvent::Down, this, vtkHSSToolWidget::PushAction);
  this->CallbackMapper->SetCallbackMethod(
    vtkCommand::MouseWheelForwardEvent, vtkWidgetEvent::Up, this, vtkHSSToolWidget::PullAction);
}

void vtkHSSToolWidget::SetRepresentation(vtkHSSToolRepresentation* r)
{
  this->Superclass::SetWidgetRepresentation(r);
}

vtkHSSToolRepresentation* vtkHSSToolWidget::GetToolRepresentation()
{
  return vtkHSSToolRepresentation::SafeDownCast(this->WidgetRep);
}

void vtkHSSToolWidget::CreateDefaultRepresentation()
{
  if (!this->WidgetRep)
  {
    this->WidgetRep = vtkHSSToolRepresentation::New();
  }
}

void vtkHSSToolWidget::SelectAction(vtkAbstractWidget* w)
{
  auto* self = static_cast<vtkHSSToolWidget*>(w);
  auto* rep = self->GetToolRepresentation();
  if (!rep || !self->Interactor)
  {
    return;
  }
  const int X = self->Interactor->GetEventPosition()[0];
  const int Y = self->Interactor->GetEventPosition()[1];
  if (rep->ComputeInteractionState(X, Y) != vtkHSSToolRepresentation::OnTool)
  {
    return; // not on the tool: leave the event to the camera
  }
  self->WidgetState = Active;
  self->GrabFocus(self->EventCallbackCommand);
  double e[2] = { static_cast<double>(X), static_cast<double>(Y) };
  rep->StartWidgetInteraction(e);
  rep->Highlight(1);
  self->EventCallbackCommand->SetAbortFlag(1);
  self->StartInteraction();
  self->InvokeEvent(vtkCommand::StartInteractionEvent, rep->GetCenter());
  self->Render();
}

void vtkHSSToolWidget::MoveAction(vtkAbstractWidget* w)
{
  auto* self = static_cast<vtkHSSToolWidget*>(w);
  auto* rep = self->GetToolRepresentation();
  if (self->WidgetState != Active || !rep)
  {
    return;
  }
  double e[2] = { static_cast<double>(self->Interactor->GetEventPosition()[0]),
    static_cast<double>(self->Interactor->GetEventPosition()[1]) };
  rep->WidgetInteraction(e);
  self->EventCallbackCommand->SetAbortFlag(1);
  self->InvokeEvent(vtkCommand::InteractionEvent, rep->GetCenter());
  self->Render();
}

void vtkHSSToolWidget::EndSelectAction(vtkAbstractWidget* w)
{
  auto* self = static_cast<vtkHSSToolWidget*>(w);
  auto* rep = self->GetToolRepresentation();
  if (self->WidgetState != Active || !rep)
  {
    return;
  }
  self->WidgetState = Start;
  self->ReleaseFocus();
  rep->Highlight(0);
  self->EventCallbackCommand->SetAbortFlag(1);
  self->EndInteraction();
  self->InvokeEvent(vtkCommand::EndInteractionEvent, rep->GetCenter());
  self->Render();
}

void vtkHSSToolWidget::PushBy(double steps)
{
  auto* rep = this->GetToolRepresentation();
  if (!rep || !this->Interactor)
  {
    return;
  }
  if (this->WidgetState != Active)
  {
    const int* p = this->Interactor->GetEventPosition();
    if (rep->ComputeInteractionState(p[0], p[1]) != vtkHSSToolRepresentation::OnTool)
    {
      return; // wheel elsewhere zooms the camera
    }
  }
  rep->Push(steps);
  this->EventCallbackCommand->SetAbortFlag(1);
  this->InvokeEvent(vtkCommand::InteractionEvent, rep->GetCenter());
  this->Render();
}

void vtkHSSToolWidget::PushAction(vtkAbstractWidget* w)
{
  static_cast<vtkHSSToolWidget*>(w)->PushBy(1.0);
}

void vtkHSSToolWidget::PullAction(vtkAbstractWidget* w)
{
  static_cast<vtkHSSToolWidget*>(w)->PushBy(-1.0);
}

void vtkHSSToolWidget::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "WidgetState: " << (this->WidgetState == Active ? "Active" : "Start") << "\n";
}
