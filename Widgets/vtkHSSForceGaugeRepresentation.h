/**
 * @class   vtkHSSForceGaugeRepresentation
 * @brief   the device force as a 3D arrow at the tool and a 2D gauge bar
 *
 * The arrow starts at Origin (the tool), points along Force and is
 * ArrowScale * |Force| long (world units per newton); it is hidden for a zero
 * force. The bar, placed in normalized viewport coordinates (Position, Size),
 * fills in proportion to |Force| / (GaugeRange * ForceLimit), with a tick at
 * the limit, in NormalColor up to the limit and OverLimitColor above it. A
 * label shows |F| and the limit in newtons. Add it to a renderer like any prop.
 */
#ifndef vtkHSSForceGaugeRepresentation_h
#define vtkHSSForceGaugeRepresentation_h

#include "hssWidgetsModule.h" // export macro
#include "vtkWidgetRepresentation.h"

class vtkActor;
class vtkActor2D;
class vtkArrowSource;
class vtkPolyData;
class vtkPolyDataMapper;
class vtkPolyDataMapper2D;
class vtkTextActor;
class vtkTransform;
class vtkTransformPolyDataFilter;

class HSSWIDGETS_EXPORT vtkHSSForceGaugeRepresentation : public vtkWidgetRepresentation
{
public:
  static vtkHSSForceGaugeRepresentation* New();
  vtkTypeMacro(vtkHSSForceGaugeRepresentation, vtkWidgetRepresentation);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// The force (N) shown, and the arrow's start point (world).
  vtkSetVector3Macro(Force, double);
  vtkGetVector3Macro(Force, double);
  vtkSetVector3Macro(Origin, double);
  vtkGetVector3Macro(Origin, double);
  ///@}

  ///@{
  /// The device's force limit (N, > 0; default 2 N, the clinical setting).
  vtkSetClampMacro(ForceLimit, double, 1e-12, VTK_DOUBLE_MAX);
  vtkGetMacro(ForceLimit, double);
  ///@}

  ///@{
  /// The bar's full scale as a multiple of the limit (>= 1; default 1.25).
  vtkSetClampMacro(GaugeRange, double, 1.0, 1e6);
  vtkGetMacro(GaugeRange, double);
  ///@}

  ///@{
  /// Arrow length per newton (world units; default 0.01).
  vtkSetClampMacro(ArrowScale, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(ArrowScale, double);
  ///@}

  ///@{
  /// Lower-left corner and size of the bar (normalized viewport coordinates).
  vtkSetVector2Macro(Position, double);
  vtkGetVector2Macro(Position, double);
  vtkSetVector2Macro(Size, double);
  vtkGetVector2Macro(Size, double);
  ///@}

  ///@{
  /// Colours of the arrow and bar at or below the limit, and above it.
  vtkSetVector3Macro(NormalColor, double);
  vtkGetVector3Macro(NormalColor, double);
  vtkSetVector3Macro(OverLimitColor, double);
  vtkGetVector3Macro(OverLimitColor, double);
  ///@}

  /// |Force| (N).
  double GetMagnitude() const;
  /// True when |Force| > ForceLimit.
  bool GetOverLimit() const;
  /// Fraction of the bar filled, in [0, 1].
  double GetFillFraction() const;

  vtkGetObjectMacro(ArrowActor, vtkActor);
  vtkGetObjectMacro(LabelActor, vtkTextActor);

  // vtkWidgetRepresentation / vtkProp API
  void BuildRepresentation() override;
  void GetActors(vtkPropCollection* pc) override;
  void GetActors2D(vtkPropCollection* pc) override;
  void ReleaseGraphicsResources(vtkWindow* w) override;
  int RenderOpaqueGeometry(vtkViewport* v) override;
  int RenderTranslucentPolygonalGeometry(vtkViewport* v) override;
  vtkTypeBool HasTranslucentPolygonalGeometry() override;
  int RenderOverlay(vtkViewport* v) override;

protected:
  vtkHSSForceGaugeRepresentation();
  ~vtkHSSForceGaugeRepresentation() override;

  void BuildArrow();
  void BuildBar();

  double Force[3] = { 0, 0, 0 };
  double Origin[3] = { 0, 0, 0 };
  double ForceLimit = 2.0;
  double GaugeRange = 1.25;
  double ArrowScale = 0.01;
  double Position[2] = { 0.05, 0.05 };
  double Size[2] = { 0.35, 0.035 };
  double NormalColor[3] = { 0.2, 0.8, 0.3 };
  double OverLimitColor[3] = { 0.9, 0.1, 0.1 };

  vtkArrowSource* Arrow;
  vtkTransform* ArrowTransform;
  vtkTransformPolyDataFilter* ArrowFilter;
  vtkPolyDataMapper* ArrowMapper;
  vtkActor* ArrowActor;
  vtkPolyData* Bar;
  vtkPolyDataMapper2D* BarMapper;
  vtkActor2D* BarActor;
  vtkPolyData* Frame;
  vtkPolyDataMapper2D* FrameMapper;
  vtkActor2D* FrameActor;
  vtkTextActor* LabelActor;

private:
  vtkHSSForceGaugeRepresentation(const vtkHSSForceGaugeRepresentation&) = delete;
  void operator=(const vtkHSSForceGaugeRepresentation&) = delete;
};

#endif
