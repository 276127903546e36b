/**
 * @class   vtkHSSToolRepresentation
 * @brief   a sphere tool that the mouse drags in 3D
 *
 * The representation of vtkHSSToolWidget: a sphere of radius Radius at
 * Center. A drag moves the sphere in the plane through its center parallel to
 * the view plane, so the tool follows the cursor exactly; Push() moves it
 * along the view direction (the mouse wheel in the widget), which is how the
 * user presses the tool into the tissue. When WorkspaceBounds are valid
 * (xmin <= xmax, ...), the center is clamped to them, as a device workspace
 * would.
 */
#ifndef vtkHSSToolRepresentation_h
#define vtkHSSToolRepresentation_h

#include "hssWidgetsModule.h" // export macro
#include "vtkWidgetRepresentation.h"

class vtkActor;
class vtkCellPicker;
class vtkPolyDataMapper;
class vtkProperty;
class vtkSphereSource;

class HSSWIDGETS_EXPORT vtkHSSToolRepresentation : public vtkWidgetRepresentation
{
public:
  static vtkHSSToolRepresentation* New();
  vtkTypeMacro(vtkHSSToolRepresentation, vtkWidgetRepresentation);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum InteractionStateType
  {
    Outside = 0,
    OnTool,
    Moving
  };

  ///@{
  /// The tool's center (world coordinates). Setting it applies the workspace clamp.
  void SetCenter(double x, double y, double z);
  void SetCenter(const double c[3]) { this->SetCenter(c[0], c[1], c[2]); }
  vtkGetVector3Macro(Center, double);
  ///@}

  ///@{
  /// The sphere's radius (> 0; default 0.01 m).
  vtkSetClampMacro(Radius, double, 1e-12, VTK_DOUBLE_MAX);
  vtkGetMacro(Radius, double);
  ///@}

  ///@{
  /// Box the center is kept in; invalid (min > max, the default) means unbounded.
  vtkSetVector6Macro(WorkspaceBounds, double);
  vtkGetVector6Macro(WorkspaceBounds, double);
  ///@}

  ///@{
  /// Distance one Push(1) moves the tool; <= 0 (default) means half the radius.
  vtkSetMacro(PushStep, double);
  vtkGetMacro(PushStep, double);
  ///@}

  /// Moves the tool by `steps` push steps along the camera's direction of
  /// projection (positive: away from the viewer). Needs a renderer.
  void Push(double steps);

  ///@{
  /// Surface properties, normal and while selected.
  vtkGetObjectMacro(Property, vtkProperty);
  vtkGetObjectMacro(SelectedProperty, vtkProperty);
  ///@}

  // vtkWidgetRepresentation API
  void PlaceWidget(double bounds[6]) override;
  void BuildRepresentation() override;
  int ComputeInteractionState(int X, int Y, int modify = 0) override;
  void StartWidgetInteraction(double eventPos[2]) override;
  void WidgetInteraction(double eventPos[2]) override;
  void Highlight(int highlight) override;
  double* GetBounds() VTK_SIZEHINT(6) override;

  // vtkProp API
  void GetActors(vtkPropCollection* pc) override;
  void ReleaseGraphicsResources(vtkWindow* w) override;
  int RenderOpaqueGeometry(vtkViewport* v) override;
  int RenderTranslucentPolygonalGeometry(vtkViewport* v) override;
  vtkTypeBool HasTranslucentPolygonalGeometry() override;

protected:
  vtkHSSToolRepresentation();
  ~vtkHSSToolRepresentation() override;

  void RegisterPickers() override;

  double Center[3] = { 0, 0, 0 };
  double Radius = 0.01;
  double WorkspaceBounds[6] = { 1, -1, 1, -1, 1, -1 };
  double PushStep = 0.0;
  double LastEventPosition[2] = { 0, 0 };

  vtkSphereSource* Sphere;
  vtkPolyDataMapper* Mapper;
  vtkActor* Actor;
  vtkProperty* Property;
  vtkProperty* SelectedProperty;
  vtkCellPicker* Picker;

private:
  vtkHSSToolRepresentation(const vtkHSSToolRepresentation&) = delete;
  void operator=(const vtkHSSToolRepresentation&) = delete;
};

#endif
