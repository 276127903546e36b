/**
 * @class   vtkHSSToolWidget
 * @brief   drag the sphere tool (the virtual haptic device) with the mouse
 *
 * Left button on the tool starts a drag: the tool follows the cursor in the
 * view plane. The mouse wheel over the tool (or during a drag) pushes it away
 * from / pulls it toward the viewer by the representation's push step. Every
 * move invokes vtkCommand::InteractionEvent with the new center (double[3])
 * as call data; Start/EndInteractionEvent bracket a drag.
 */
#ifndef vtkHSSToolWidget_h
#define vtkHSSToolWidget_h

#include "hssWidgetsModule.h" // export macro
#include "vtkAbstractWidget.h"

class vtkHSSToolRepresentation;

class HSSWIDGETS_EXPORT vtkHSSToolWidget : public vtkAbstractWidget
{
public:
  static vtkHSSToolWidget* New();
  vtkTypeMacro(vtkHSSToolWidget, vtkAbstractWidget);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  void SetRepresentation(vtkHSSToolRepresentation* r);
  vtkHSSToolRepresentation* GetToolRepresentation();
  void CreateDefaultRepresentation() override;

  enum WidgetStateType
  {
    Start = 0,
    Active
  };
  vtkGetMacro(WidgetState, int);

protected:
  vtkHSSToolWidget();
  ~vtkHSSToolWidget() override = default;

  static void SelectAction(vtkAbstractWidget* w);
  static void EndSelectAction(vtkAbstractWidget* w);
  static void MoveAction(vtkAbstractWidget* w);
  static void PushAction(vtkAbstractWidget* w);
  static void PullAction(vtkAbstractWidget* w);
  void PushBy(double steps);

  int WidgetState = Start;

private:
  vtkHSSToolWidget(const vtkHSSToolWidget&) = delete;
  void operator=(const vtkHSSToolWidget&) = delete;
};

#endif
