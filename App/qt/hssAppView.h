// What the app draws: kidney and tumour with their contacts highlighted, the
// sphere tool (its blade, its shaft toward the port), the force arrow and gauge. Shared by the
// window and headless runs.
#ifndef hssAppView_h
#define hssAppView_h

#include "hssPort.h"
#include "hssViewShadows.h"

#include "vtkSmartPointer.h"

#include <cstdint>

class vtkActor;
class vtkHSSContactHighlight;
class vtkPolyData;
class vtkHSSForceGaugeRepresentation;
class vtkRenderer;

namespace hss::app
{
class SceneController;

class AppView
{
public:
  AppView();
  /// Builds the props into `renderer` for the loaded scene and places the camera.
  void Build(vtkRenderer* renderer, SceneController* scene, double forceLimit);
  /// Refreshes meshes and flags after a scene step; `deviceForce` (N) feeds the gauge.
  void Update(const double deviceForce[3]);
  void SetForceLimit(double limit);
  vtkHSSForceGaugeRepresentation* GetGauge();
  vtkRenderer* GetRenderer() { return this->Renderer; }
  /// Scenes with a laparoscope: turns its shaft about its port (rad) and
  /// inserts it (m), and moves the main view with it; false without a scope.
  bool MoveScope(double dyaw, double dpitch, double dinsertion);
  bool HasLaparoscope() const { return this->HasScope; }
  /// The instrument's shadow on the tissue (hssViewShadows.h), after Build;
  /// the light follows the main camera (the scope).
  void EnableShadows();
  const ViewShadows& GetShadows() const { return this->Shadows; }
  /// The organs' outer surfaces at `opacity` (1: opaque), their cut faces opaque.
  void SetTissueOpacity(double opacity);

private:
  SceneController* Scene = nullptr;
  vtkRenderer* Renderer = nullptr;
  vtkSmartPointer<vtkPolyData> Surfaces[3];
  vtkSmartPointer<vtkHSSContactHighlight> Highlight[3];
  vtkSmartPointer<vtkActor> Actors[3];
  /// Cut faces of the organs (drawn as cut tissue) and the topology they show.
  vtkSmartPointer<vtkPolyData> CutSurfaces[2];
  vtkSmartPointer<vtkActor> CutActors[2];
  /// The organ's outer surface and cut faces follow its shown topology:
  /// only the triangles the cuts changed are rewritten.
  void FollowTopology(int organ);
  /// The blade (scenes that cut): a line from the tool's centre offsets.
  vtkSmartPointer<vtkPolyData> Blade;
  /// The instrument's shaft toward its port (scenes with instrument.port).
  vtkSmartPointer<vtkPolyData> Shaft;
  double Port[3] = { 0, 0, 0 };
  vtkSmartPointer<vtkHSSForceGaugeRepresentation> Gauge;
  /// A scene with a laparoscope (scope.port): the main view is the scope's
  /// camera with the light at its tip, the overview a corner of the window.
  void BuildScope(vtkRenderer* renderer, SceneController* scene);
  vtkSmartPointer<vtkRenderer> Overview;
  void PlaceScope();
  bool HasScope = false;
  hss::port::Port ScopePort;
  double ScopeYaw = 0, ScopePitch = 0, ScopeInsertion = 0.1, ScopeAngle = 0, ScopeViewAngle = 40;
  /// Point normals recomputed every frame (scenes with a scope).
  bool Smooth = false;
  void SmoothNormals(int i);
  ViewShadows Shadows;
};
} // namespace hss::app

#endif
