#include "hssSceneController.h"

#include "hssAppData.h"
#include "hssCellPatch.h"
#include "hssPhysicsRunner.h"
#include "hssSimulation.h"

#include "vtkCellArray.h"
#include "vtkDoubleArray.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGrid.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace hss::app
{
SceneController::SceneController()
  : Sim(std::make_unique<hss::response::Simulation>())
{
}

SceneController::~SceneController() = default;

std::string SceneController::DefaultSceneFile()
{
  namespace fs = std::filesystem;
  const fs::path candidates[] = {
    fs::path(ExecutableDir()).parent_path() / "share" / "hss" / "scenes" / "training.json",
#ifdef HSS_APP_SCENES_DIR
    fs::path(HSS_APP_SCENES_DIR) / "training.json",
#endif
  };
  for (const fs::path& p : candidates)
  {
    if (fs::exists(p))
    {
      return p.string();
    }
  }
  return {};
}

bool SceneController::SetOptions(const ResponseOptions& o, std::string& error)
{
  hss::response::DeformationResponse d;
  hss::response::FeedbackResponse f;
  if (!hss::response::ParseDeformation(o.Deformation, d))
  {
    error = "unknown deformation response '" + o.Deformation + "' (penalty, contact, spring)";
    return false;
  }
  if (!hss::response::ParseFeedback(o.Feedback, f))
  {
    error = "unknown feedback force '" + o.Feedback + "' (penalty, deformable, spring)";
    return false;
  }
  if (!(o.ForceThreshold > 0) || !std::isfinite(o.ForceThreshold) || !(o.CommonForce > 0) ||
    !std::isfinite(o.CommonForce))
  {
    error = "force threshold and common force must be finite and > 0";
    return false;
  }
  this->Options = o;
  return true;
}

void SceneController::Apply(const ResponseOptions& o, hss::response::Simulation& sim)
{
  // Checked by SetOptions; the simulation reads these at every step.
  auto& s = sim.Settings();
  hss::response::ParseDeformation(o.Deformation, s.Deformation);
  hss::response::ParseFeedback(o.Feedback, s.Feedback);
  s.ForceMap.ForceThreshold = o.ForceThreshold;
  s.ForceMap.CommonForce = o.CommonForce;
}

bool SceneController::Load(const std::string& sceneFile, const std::string& dataDir,
  const std::vector<std::string>& sets, std::string& error)
{
  this->Sim = std::make_unique<hss::response::Simulation>();
  const std::string scene = sceneFile.empty() ? DefaultSceneFile() : sceneFile;
  if (!scene.empty() && !this->Sim->LoadScene(scene, &error))
  {
    return false;
  }
  if (!this->Sim->Set("data.dir", dataDir, &error))
  {
    return false;
  }
  for (const std::string& kv : sets)
  {
    const size_t eq = kv.find('=');
    std::string msg;
    if (eq == std::string::npos || !this->Sim->Set(kv.substr(0, eq), kv.substr(eq + 1), &msg))
    {
      error = "--set " + kv + ": " + (msg.empty() ? "needs KEY=VALUE" : msg);
      return false;
    }
  }
  const auto& st = this->Sim->Settings();
  if (st.Organs.size() < 2)
  {
    error = "the training scene needs two organs (kidney, tumour); the scene lists " +
      std::to_string(st.Organs.size());
    return false;
  }
  if (!this->Sim->Initialize(&error))
  {
    return false;
  }
  this->Options.Deformation = hss::response::DeformationName(st.Deformation);
  this->Options.Feedback = hss::response::FeedbackName(st.Feedback);
  this->Options.ForceThreshold = st.ForceMap.ForceThreshold;
  this->Options.CommonForce = st.ForceMap.CommonForce;

  // Display grids: the simulation's meshes, with their current points.
  for (int i = 0; i < 2; ++i)
  {
    this->Names[i] = this->Sim->GetOrganName(i);
    auto g = vtkSmartPointer<vtkUnstructuredGrid>::New();
    auto pts = vtkSmartPointer<vtkPoints>::New();
    pts->SetDataTypeToDouble();
    pts->SetNumberOfPoints(this->Sim->GetOrganNumberOfPoints(i));
    g->SetPoints(pts);
    // The shown topology starts as the simulation's; cuts then patch it
    // and the grid's cells (FollowTopology).
    this->Topo[i] = hss::response::OrganTopology();
    this->Topo[i].Apply(this->Sim->GetOrganTopology(i));
    const auto& tets = this->Topo[i].Tets();
    vtkNew<vtkCellArray> cells;
    PatchCells(cells, 4, tets.data(), static_cast<std::int64_t>(tets.size() / 4),
      this->Topo[i].TakeTetChanges());
    vtkNew<vtkUnsignedCharArray> types;
    PatchCellTypes(types, cells->GetNumberOfCells(), VTK_TETRA);
    g->SetCells(types, cells);
    auto flags = vtkSmartPointer<vtkUnsignedCharArray>::New();
    flags->SetName("Colliding");
    flags->SetNumberOfTuples(pts->GetNumberOfPoints());
    flags->Fill(0);
    g->GetPointData()->AddArray(flags);
    this->Grids[i] = g;
  }
  this->Names[Tool] = st.Tool;
  auto tg = vtkSmartPointer<vtkUnstructuredGrid>::New();
  auto tp = vtkSmartPointer<vtkPoints>::New();
  tp->SetDataTypeToDouble();
  tp->SetNumberOfPoints(static_cast<vtkIdType>(this->Sim->GetToolPoints().size()));
  tg->SetPoints(tp);
  const auto& tt = this->Sim->GetToolTets();
  for (size_t t = 0; t + 3 < tt.size(); t += 4)
  {
    const vtkIdType ids[4] = { tt[t], tt[t + 1], tt[t + 2], tt[t + 3] };
    tg->InsertNextCell(VTK_TETRA, 4, ids);
  }
  this->Grids[Tool] = tg;

  this->Sim->GetToolPosition(this->ToolStart);
  std::copy(this->ToolStart, this->ToolStart + 3, this->ToolCenter);
  this->Sim->GetBlade(this->Blade, this->Blade + 3);
  double r = 0;
  for (const auto& x : this->Sim->GetToolPoints())
  {
    const double d[3] = { x.x - this->ToolStart[0], x.y - this->ToolStart[1],
      x.z - this->ToolStart[2] };
    r = std::max(r, std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]));
  }
  this->ToolRadius = r;

  // The scripted push goes toward the nearest tissue vertex, as the
  // simulation's own scripted tool does.
  double best = 1e300;
  double nearest[3] = { 0, 0, -1 };
  for (int i = 0; i < this->Sim->GetNumberOfOrgans(); ++i)
  {
    const double* p = this->Sim->GetOrganPoints(i);
    for (std::int64_t v = 0; v < this->Sim->GetOrganNumberOfPoints(i); ++v)
    {
      double d2 = 0;
      for (int k = 0; k < 3; ++k)
      {
        d2 += (p[3 * v + k] - this->ToolStart[k]) * (p[3 * v + k] - this->ToolStart[k]);
      }
      if (d2 < best)
      {
        best = d2;
        std::copy(p + 3 * v, p + 3 * v + 3, nearest);
      }
    }
  }
  best = std::sqrt(best);
  for (int k = 0; k < 3; ++k)
  {
    this->PushDirection[k] =
      best > 0 ? (nearest[k] - this->ToolStart[k]) / best : (k == 2 ? -1 : 0);
  }
  this->ApproachDistance = std::max(0.0, best - this->ToolRadius);
  // The display starts from the rest state.
  hss::response::PhysicsSnapshot rest;
  for (int i = 0; i < this->Sim->GetNumberOfOrgans(); ++i)
  {
    const double* p = this->Sim->GetOrganPoints(i);
    rest.OrganPoints.emplace_back(p, p + 3 * this->Sim->GetOrganNumberOfPoints(i));
    rest.OrganColliding.emplace_back(
      static_cast<size_t>(this->Sim->GetOrganNumberOfPoints(i)), std::uint8_t(0));
    rest.OrganContacts.push_back(0);
  }
  for (const auto& x : this->Sim->GetToolPoints())
  {
    rest.ToolPoints.insert(rest.ToolPoints.end(), { x.x, x.y, x.z });
  }
  std::copy(this->ToolStart, this->ToolStart + 3, rest.ToolPosition);
  this->Update(rest);
  return true;
}

namespace
{
/// Writes the first n points (3 doubles each) into the points' own array in
/// one copy, not one SetPoint call a point (the display grids' points are
/// doubles; another type takes the per-point path).
void CopyPoints(vtkPoints* pts, const double* xyz, vtkIdType n)
{
  if (auto* d = vtkDoubleArray::FastDownCast(pts->GetData()))
  {
    std::copy(xyz, xyz + 3 * n, d->GetPointer(0));
    d->Modified();
  }
  else
  {
    for (vtkIdType v = 0; v < n; ++v)
    {
      pts->SetPoint(v, xyz + 3 * v);
    }
  }
  pts->Modified();
}
} // namespace

void SceneController::Update(const hss::response::PhysicsSnapshot& snap)
{
  const int organs = std::min<int>(2, static_cast<int>(snap.OrganPoints.size()));
  for (int i = 0; i < organs; ++i)
  {
    vtkPoints* pts = this->Grids[i]->GetPoints();
    const std::vector<double>& p = snap.OrganPoints[i];
    // Cuts add points (only at the end) and change the tets.
    const auto np = static_cast<vtkIdType>(p.size() / 3);
    auto* colliding =
      vtkUnsignedCharArray::SafeDownCast(this->Grids[i]->GetPointData()->GetArray("Colliding"));
    if (np > pts->GetNumberOfPoints())
    {
      const vtkIdType old = pts->GetNumberOfPoints();
      pts->Resize(np);
      pts->SetNumberOfPoints(np);
      colliding->Resize(np);
      colliding->SetNumberOfTuples(np);
      for (vtkIdType v = old; v < np; ++v)
      {
        colliding->SetValue(v, 0);
      }
    }
    this->FollowTopology(i, snap);
    CopyPoints(pts, p.data(), std::min<vtkIdType>(pts->GetNumberOfPoints(), p.size() / 3));
    auto* flags =
      vtkUnsignedCharArray::SafeDownCast(this->Grids[i]->GetPointData()->GetArray("Colliding"));
    const std::vector<std::uint8_t>& c = snap.OrganColliding[i];
    const vtkIdType nf = std::min<vtkIdType>(flags->GetNumberOfTuples(), c.size());
    for (vtkIdType v = 0; v < nf; ++v)
    {
      flags->SetValue(v, c[v]);
    }
    flags->Modified();
    this->Grids[i]->Modified();
  }
  vtkPoints* tp = this->Grids[Tool]->GetPoints();
  CopyPoints(tp, snap.ToolPoints.data(),
    std::min<vtkIdType>(tp->GetNumberOfPoints(), snap.ToolPoints.size() / 3));
  this->Grids[Tool]->Modified();
  std::copy(snap.ToolPosition, snap.ToolPosition + 3, this->ToolCenter);
  std::copy(snap.Blade, snap.Blade + 6, this->Blade);

  const int onKidney = snap.OrganContacts.size() > Kidney ? snap.OrganContacts[Kidney] : 0;
  const int onTumour = snap.OrganContacts.size() > Tumour ? snap.OrganContacts[Tumour] : 0;
  this->ToolInTumour = onTumour > 0;
  this->ToolTouchesKidney = onKidney > 0;
  this->NumberOfContacts = snap.Contacts;
  std::copy(snap.FeedbackForce, snap.FeedbackForce + 3, this->FeedbackForce);
  const double* f = snap.FeedbackForce;
  const double mag = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
  // The healthy kidney's share of the feedback force, by its share of the contacts.
  const int counted = onKidney + onTumour;
  this->HealthyForce =
    counted > 0 ? mag * static_cast<double>(onKidney) / static_cast<double>(counted) : 0.0;
  this->Time = snap.Time;
  this->LastStepMs = snap.Stats.TotalMs;
  this->StepCount = snap.Step;
  if (!snap.Error.empty())
  {
    this->LastError = snap.Error;
  }
}

void SceneController::FollowTopology(int i, const hss::response::PhysicsSnapshot& snap)
{
  // The cuts since the shown version, edit by edit, then only the grid
  // cells they wrote; the physics side is told which version is shown so
  // that it can forget the edits before it.
  if (i >= static_cast<int>(snap.OrganEdits.size()))
  {
    return;
  }
  hss::response::OrganTopology& topo = this->Topo[i];
  for (const auto& e : snap.OrganEdits[i])
  {
    std::string why;
    if (e->Version > topo.Version() && !topo.Apply(*e, &why))
    {
      this->LastError = "the cut mesh of " + this->Names[i] + " cannot be shown: " + why;
      break;
    }
  }
  if (snap.Acks && i < snap.Acks->Size())
  {
    snap.Acks->Store(i, topo.Version());
  }
  const hss::response::OrganTopology::Changes changes = topo.TakeTetChanges();
  vtkUnstructuredGrid* g = this->Grids[i];
  const auto count = static_cast<std::int64_t>(topo.Tets().size() / 4);
  if (changes.Whole || !changes.Indices.empty() || count != g->GetNumberOfCells())
  {
    PatchCells(g->GetCells(), 4, topo.Tets().data(), count, changes);
    PatchCellTypes(g->GetCellTypesArray(), count, VTK_TETRA);
  }
}

bool SceneController::Cuts() const
{
  const auto& cut = this->Sim->Settings().Cut;
  return cut.Enabled && cut.HasBlade;
}

vtkUnstructuredGrid* SceneController::GetObject(int i) const
{
  return this->Grids[i];
}

std::string SceneController::BackendDescription() const
{
  const auto& s = this->Sim->Settings();
  return std::string("hss::response::Simulation: deformation ") +
    hss::response::DeformationName(s.Deformation) + ", feedback " +
    hss::response::FeedbackName(s.Feedback) + ", integrator " +
    hss::deform::IntegratorName(s.Integrator.Method) + ", collision " + s.CollisionMethod;
}
} // namespace hss::app
