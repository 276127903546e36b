#include "hssAppView.h"
#include "hssCellPatch.h"

#include "hssPhysicsRunner.h"
#include "hssPort.h"
#include "hssSceneController.h"
#include "hssSimulation.h"

#include "vtkActor.h"
#include "vtkActorCollection.h"
#include "vtkCamera.h"
#include "vtkCellArray.h"
#include "vtkDataArray.h"
#include "vtkDataSetSurfaceFilter.h"
#include "vtkFloatArray.h"
#include "vtkHSSContactHighlight.h"
#include "vtkHSSForceGaugeRepresentation.h"
#include "vtkIdList.h"
#include "vtkLight.h"
#include "vtkMath.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkPolyDataMapper.h"
#include "vtkProperty.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkUnstructuredGrid.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace hss::app
{
namespace
{
/// A two-point line drawn as a tube of `width` pixels; its points set later.
vtkSmartPointer<vtkPolyData> AddLine(
  vtkRenderer* renderer, double r, double g, double b, double width)
{
  auto line = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPoints> points;
  points->SetNumberOfPoints(2);
  points->SetPoint(0, 0, 0, 0);
  points->SetPoint(1, 0, 0, 0);
  line->SetPoints(points);
  vtkNew<vtkCellArray> cells;
  const vtkIdType ids[2] = { 0, 1 };
  cells->InsertNextCell(2, ids);
  line->SetLines(cells);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(line);
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(r, g, b);
  actor->GetProperty()->SetLineWidth(width);
  actor->GetProperty()->SetRenderLinesAsTubes(true);
  renderer->AddActor(actor);
  return line;
}
} // namespace

namespace
{
/// The boundary triangles of a tet grid as a polydata on the grid's own
/// points and point data (shared, not copied).
vtkSmartPointer<vtkPolyData> BoundaryOf(vtkUnstructuredGrid* grid)
{
  vtkNew<vtkDataSetSurfaceFilter> surface;
  surface->SetInputData(grid);
  surface->PassThroughPointIdsOn();
  surface->Update();
  vtkPolyData* s = surface->GetOutput();
  vtkDataArray* ids = s->GetPointData()->GetArray(surface->GetOriginalPointIdsName());
  vtkNew<vtkCellArray> polys;
  vtkNew<vtkIdList> cell;
  for (vtkIdType c = 0; c < s->GetNumberOfCells(); ++c)
  {
    s->GetCellPoints(c, cell);
    for (vtkIdType k = 0; k < cell->GetNumberOfIds(); ++k)
    {
      cell->SetId(k, static_cast<vtkIdType>(ids->GetTuple1(cell->GetId(k))));
    }
    polys->InsertNextCell(cell);
  }
  auto out = vtkSmartPointer<vtkPolyData>::New();
  out->SetPoints(grid->GetPoints());
  out->SetPolys(polys);
  out->GetPointData()->ShallowCopy(grid->GetPointData());
  return out;
}
} // namespace

AppView::AppView()
{
  this->Gauge = vtkSmartPointer<vtkHSSForceGaugeRepresentation>::New();
}

void AppView::Build(vtkRenderer* renderer, SceneController* scene, double forceLimit)
{
  this->Renderer = renderer;
  this->Scene = scene;
  renderer->SetBackground(0.1, 0.12, 0.16);
  const double base[3][3] = { { 0.72, 0.36, 0.33 }, { 0.55, 0.45, 0.75 }, { 0.78, 0.78, 0.82 } };
  for (int i = 0; i < 3; ++i)
  {
    // The boundary shares the grid's points: every frame only moves them.
    // An organ's boundary is its shown topology's, which cuts patch; the
    // tool's is found once.
    if (i < 2)
    {
      vtkUnstructuredGrid* grid = scene->GetObject(i);
      this->Surfaces[i] = vtkSmartPointer<vtkPolyData>::New();
      this->Surfaces[i]->SetPoints(grid->GetPoints());
      this->Surfaces[i]->SetPolys(vtkSmartPointer<vtkCellArray>::New());
      this->Surfaces[i]->GetPointData()->ShallowCopy(grid->GetPointData());
    }
    else
    {
      this->Surfaces[i] = BoundaryOf(scene->GetObject(i));
    }
    this->Highlight[i] = vtkSmartPointer<vtkHSSContactHighlight>::New();
    this->Highlight[i]->SetInputData(this->Surfaces[i]);
    this->Highlight[i]->SetBaseColor(base[i][0], base[i][1], base[i][2]);
    this->Highlight[i]->SetContactColor(1.0, 0.85, 0.1);
    auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
    mapper->SetInputConnection(this->Highlight[i]->GetOutputPort());
    vtkHSSContactHighlight::ConfigureMapper(mapper, vtkHSSContactHighlight::POINTS);
    this->Actors[i] = vtkSmartPointer<vtkActor>::New();
    this->Actors[i]->SetMapper(mapper);
    this->Actors[i]->GetProperty()->SetSpecular(i == SceneController::Tool ? 0.5 : 0.15);
    this->Actors[i]->GetProperty()->SetSpecularPower(20);
    renderer->AddActor(this->Actors[i]);
    if (i < 2)
    {
      // Cut faces: the organ's points, drawn flat red-brown as cut tissue.
      this->CutSurfaces[i] = vtkSmartPointer<vtkPolyData>::New();
      this->CutSurfaces[i]->SetPoints(scene->GetObject(i)->GetPoints());
      this->CutSurfaces[i]->SetPolys(vtkSmartPointer<vtkCellArray>::New());
      auto cutMapper = vtkSmartPointer<vtkPolyDataMapper>::New();
      cutMapper->SetInputData(this->CutSurfaces[i]);
      cutMapper->ScalarVisibilityOff();
      this->CutActors[i] = vtkSmartPointer<vtkActor>::New();
      this->CutActors[i]->SetMapper(cutMapper);
      this->CutActors[i]->GetProperty()->SetColor(0.62, 0.16, 0.14);
      this->CutActors[i]->GetProperty()->SetSpecular(0.05);
      renderer->AddActor(this->CutActors[i]);
      this->FollowTopology(i);
    }
  }
  if (scene->Cuts())
  {
    this->Blade = AddLine(renderer, 0.85, 0.9, 1.0, 4);
  }
  // The instrument's shaft from the tip toward its port (a scene with a port).
  hss::response::Simulation& sim = scene->GetSimulation();
  if (sim.HasPort())
  {
    const auto& port = sim.GetPort().Position;
    this->Port[0] = port.x;
    this->Port[1] = port.y;
    this->Port[2] = port.z;
    this->Shaft = AddLine(renderer, 0.55, 0.57, 0.6, 7);
  }
  this->Gauge->SetForceLimit(forceLimit);
  this->Gauge->SetArrowScale(0.01); // 1 cm per newton
  this->Gauge->SetPosition(0.03, 0.04);
  this->Gauge->SetSize(0.4, 0.03);
  renderer->AddViewProp(this->Gauge);

  // Look at the spot the tool is pushed into, across the push direction,
  // with the tool above (view up = against the push).
  const double* push = scene->GetPushDirection();
  const double* start = scene->GetToolStart();
  double focal[3];
  for (int k = 0; k < 3; ++k)
  {
    focal[k] = start[k] + (scene->GetApproachDistance() + 0.5 * scene->GetToolRadius()) * push[k];
  }
  double side[3];
  const double ref[3] = { std::fabs(push[0]) < 0.9 ? 1.0 : 0.0,
    std::fabs(push[0]) < 0.9 ? 0.0 : 1.0, 0.0 };
  vtkMath::Cross(push, ref, side);
  vtkMath::Normalize(side);
  const double distance = 0.085;
  const double lift = std::tan(vtkMath::RadiansFromDegrees(25.0));
  double eye[3];
  for (int k = 0; k < 3; ++k)
  {
    eye[k] = side[k] - lift * push[k];
  }
  vtkMath::Normalize(eye);
  vtkCamera* cam = renderer->GetActiveCamera();
  cam->SetFocalPoint(focal);
  cam->SetPosition(
    focal[0] + distance * eye[0], focal[1] + distance * eye[1], focal[2] + distance * eye[2]);
  cam->SetViewUp(-push[0], -push[1], -push[2]);
  cam->SetViewAngle(30);
  renderer->ResetCameraClippingRange();
  this->BuildScope(renderer, scene);
  const double zero[3] = { 0, 0, 0 };
  this->Update(zero);
}

void AppView::BuildScope(vtkRenderer* renderer, SceneController* scene)
{
  const hss::response::SimulationSettings& s = scene->GetSimulation().Settings();
  const hss::response::PortSettings* port = nullptr;
  for (const auto& p : s.Instrument.Ports)
    if (!s.Scope.Port.empty() && p.Name == s.Scope.Port && p.HasPosition)
      port = &p;
  vtkRenderWindow* window = renderer->GetRenderWindow();
  if (!port || !window)
  {
    return;
  }
  // The overview for the instructor: the view built so far, in a corner,
  // the same props (not the gauge).
  this->Overview = vtkSmartPointer<vtkRenderer>::New();
  this->Overview->SetViewport(0.68, 0.68, 1.0, 1.0);
  this->Overview->SetBackground(0.16, 0.17, 0.2);
  vtkActorCollection* actors = renderer->GetActors();
  actors->InitTraversal();
  while (vtkActor* a = actors->GetNextActor())
    this->Overview->AddActor(a);
  this->Overview->GetActiveCamera()->DeepCopy(renderer->GetActiveCamera());
  this->Overview->ResetCameraClippingRange();
  window->AddRenderer(this->Overview);
  this->ScopePort.Position = glm::dvec3(port->Position[0], port->Position[1], port->Position[2]);
  this->ScopePort.Axis = glm::dvec3(port->Axis[0], port->Axis[1], port->Axis[2]);
  this->ScopeInsertion = s.Scope.Insertion;
  this->ScopeAngle = s.Scope.Angle;
  this->ScopeViewAngle = s.Scope.ViewAngle;
  this->HasScope = true;
  this->PlaceScope();
  // The light at the scope's tip: a positional headlight with a cone.
  vtkNew<vtkLight> light;
  light->SetLightTypeToHeadlight();
  light->SetPositional(true);
  light->SetConeAngle(0.75 * s.Scope.ViewAngle + 10);
  light->SetAttenuationValues(1, 0, 0);
  renderer->RemoveAllLights();
  renderer->AddLight(light);
  renderer->SetAutomaticLightCreation(false);
  // A second light fixed to the scope, above its lens (hssViewShadows.h):
  // it casts the instrument's shadow when shadows are on.
  this->Shadows.AddLight(renderer);
  this->Shadows.Place(renderer->GetActiveCamera(), scene->GetToolStart());
  // Smooth shading of the deforming surfaces in the scope's view.
  this->Smooth = true;
}

void AppView::PlaceScope()
{
  // The scope's shaft through its port (hssPort.h: pitch, yaw, insertion);
  // 0 degree optics look along it, 30 degree optics 30 degrees toward the
  // tool's start.
  hss::port::Dof d;
  d.Pitch = this->ScopePitch;
  d.Yaw = this->ScopeYaw;
  d.Insertion = this->ScopeInsertion;
  hss::port::Limits l;
  l.Length = 0.4;
  const hss::port::Pose pose = hss::port::InstrumentPose(this->ScopePort, d, l);
  const double axis[3] = { pose.Shaft.x, pose.Shaft.y, pose.Shaft.z };
  const double tip[3] = { pose.Tip.x, pose.Tip.y, pose.Tip.z };
  double dir[3] = { axis[0], axis[1], axis[2] };
  const double* target = this->Scene->GetToolStart();
  double toTarget[3] = { target[0] - tip[0], target[1] - tip[1], target[2] - tip[2] };
  double across[3];
  vtkMath::Cross(axis, toTarget, across);
  if (this->ScopeAngle != 0 && vtkMath::Normalize(across) > 1e-9)
  {
    // Turn the axis about `across` by the optics' angle (toward the target).
    double perp[3];
    vtkMath::Cross(across, axis, perp);
    const double a = vtkMath::RadiansFromDegrees(this->ScopeAngle);
    for (int k = 0; k < 3; ++k)
      dir[k] = std::cos(a) * axis[k] + std::sin(a) * perp[k];
  }
  // View up: the push's opposite made perpendicular to the view.
  const double* push = this->Scene->GetPushDirection();
  double up[3];
  for (int k = 0; k < 3; ++k)
    up[k] = -push[k] + vtkMath::Dot(push, dir) * dir[k];
  vtkCamera* cam = this->Renderer->GetActiveCamera();
  cam->SetPosition(tip);
  cam->SetFocalPoint(tip[0] + 0.05 * dir[0], tip[1] + 0.05 * dir[1], tip[2] + 0.05 * dir[2]);
  cam->SetViewUp(up);
  cam->OrthogonalizeViewUp();
  cam->SetViewAngle(this->ScopeViewAngle);
  this->Renderer->ResetCameraClippingRange();
  this->Shadows.Place(cam, this->Scene->GetToolStart());
}

void AppView::EnableShadows()
{
  if (!this->Renderer)
  {
    return;
  }
  this->Shadows.Enable(this->Renderer);
  this->Shadows.Place(this->Renderer->GetActiveCamera(), this->Scene->GetToolStart());
}

bool AppView::MoveScope(double dyaw, double dpitch, double dinsertion)
{
  if (!this->HasScope)
  {
    return false;
  }
  this->ScopeYaw = std::clamp(this->ScopeYaw + dyaw, -1.2, 1.2);
  this->ScopePitch = std::clamp(this->ScopePitch + dpitch, -1.2, 1.2);
  this->ScopeInsertion = std::clamp(this->ScopeInsertion + dinsertion, 0.01, 0.3);
  this->PlaceScope();
  return true;
}

void AppView::SmoothNormals(int i)
{
  // Area-weighted point normals of the surface as it is now (deforming
  // tissue: recomputed every frame).
  vtkPolyData* pd = this->Surfaces[i];
  vtkPoints* pts = pd->GetPoints();
  const vtkIdType n = pts->GetNumberOfPoints();
  vtkFloatArray* normals = vtkFloatArray::SafeDownCast(pd->GetPointData()->GetNormals());
  if (!normals || normals->GetNumberOfTuples() != n)
  {
    vtkNew<vtkFloatArray> fresh;
    fresh->SetName("Normals");
    fresh->SetNumberOfComponents(3);
    fresh->SetNumberOfTuples(n);
    pd->GetPointData()->SetNormals(fresh);
    normals = fresh;
  }
  std::vector<double> sum(static_cast<size_t>(3 * n), 0.0);
  vtkCellArray* polys = pd->GetPolys();
  vtkIdType count = 0;
  const vtkIdType* ids = nullptr;
  for (polys->InitTraversal(); polys->GetNextCell(count, ids);)
  {
    if (count != 3)
      continue;
    double a[3], b[3], c[3], u[3], v[3], w[3];
    pts->GetPoint(ids[0], a);
    pts->GetPoint(ids[1], b);
    pts->GetPoint(ids[2], c);
    for (int k = 0; k < 3; ++k)
    {
      u[k] = b[k] - a[k];
      v[k] = c[k] - a[k];
    }
    vtkMath::Cross(u, v, w); // twice the area, along the face's normal
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        sum[3 * ids[j] + k] += w[k];
  }
  for (vtkIdType p = 0; p < n; ++p)
  {
    double* x = &sum[3 * p];
    const double len = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    const double f = len > 0 ? 1.0 / len : 0.0;
    normals->SetTuple3(p, x[0] * f, x[1] * f, x[2] * f);
  }
  normals->Modified();
}

void AppView::SetTissueOpacity(double opacity)
{
  for (int i = 0; i < 2; ++i)
  {
    this->Actors[i]->GetProperty()->SetOpacity(opacity);
  }
}

void AppView::SetForceLimit(double limit)
{
  this->Gauge->SetForceLimit(limit);
}

void AppView::FollowTopology(int i)
{
  // The triangles the cuts since the last frame moved between, into or out
  // of the outer surface and the cut faces; on the grid's (shared) points,
  // which cuts extend.
  using Topology = hss::response::OrganTopology;
  Topology& topo = this->Scene->GetTopology(i);
  vtkPolyData* shown[2] = { this->Surfaces[i], this->CutSurfaces[i] };
  for (int l = 0; l < 2; ++l)
  {
    const auto list = static_cast<Topology::List>(l);
    const Topology::Changes changes = topo.TakeSurfaceChanges(list);
    const auto& tris = topo.Surface(list);
    const auto count = static_cast<std::int64_t>(tris.size());
    vtkCellArray* polys = shown[l]->GetPolys();
    if (changes.Whole || !changes.Indices.empty() || count != polys->GetNumberOfCells())
    {
      PatchCells(polys, 3, count ? tris[0].data() : nullptr, count, changes);
      shown[l]->Modified();
    }
  }
  vtkUnstructuredGrid* grid = this->Scene->GetObject(i);
  if (this->Surfaces[i]->GetPoints() != grid->GetPoints())
  {
    this->Surfaces[i]->SetPoints(grid->GetPoints());
    this->CutSurfaces[i]->SetPoints(grid->GetPoints());
  }
}

void AppView::Update(const double deviceForce[3])
{
  for (int i = 0; i < 2; ++i)
  {
    this->FollowTopology(i);
    this->CutSurfaces[i]->Modified();
  }
  for (int i = 0; i < 3; ++i)
  {
    if (this->Smooth)
    {
      this->SmoothNormals(i);
    }
    this->Surfaces[i]->Modified(); // its points and flags are the grid's
  }
  if (this->Blade)
  {
    const double* c = this->Scene->GetToolCenter();
    const double* e = this->Scene->GetBlade(); // turned by the instrument's roll
    vtkPoints* bp = this->Blade->GetPoints();
    bp->SetPoint(0, c[0] + e[0], c[1] + e[1], c[2] + e[2]);
    bp->SetPoint(1, c[0] + e[3], c[1] + e[4], c[2] + e[5]);
    bp->Modified();
  }
  if (this->Shaft)
  {
    // Drawn 8 cm from the tip toward the port (the port itself is out of view).
    const double* c = this->Scene->GetToolCenter();
    double d[3] = { this->Port[0] - c[0], this->Port[1] - c[1], this->Port[2] - c[2] };
    const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    const double shown = len > 0 ? std::min(0.08, len) / len : 0.0;
    vtkPoints* sp = this->Shaft->GetPoints();
    sp->SetPoint(0, c);
    sp->SetPoint(1, c[0] + shown * d[0], c[1] + shown * d[1], c[2] + shown * d[2]);
    sp->Modified();
  }
  this->Gauge->SetOrigin(this->Scene->GetToolCenter());
  this->Gauge->SetForce(deviceForce);
  if (this->Renderer)
  {
    this->Renderer->ResetCameraClippingRange();
  }
}
} // namespace hss::app

namespace hss::app
{
vtkHSSForceGaugeRepresentation* AppView::GetGauge()
{
  return this->Gauge;
}
} // namespace hss::app
