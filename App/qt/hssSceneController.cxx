#include "hssSceneController.h"

#include "hssAppData.h"
#include "hssSimulation.h"

#include "vtkDoubleArray.h"
#include "vtkIntArray.h"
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
  // The simulation reads these at every step: a switch takes effect at once.
  auto& s = this->Sim->Settings();
  s.Deformation = d;
  s.Feedback = f;
  s.ForceMap.ForceThreshold = o.ForceThreshold;
  s.ForceMap.CommonForce = o.CommonForce;
  this->Options = o;
  return true;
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
    const auto& tets = this->Sim->GetOrganTets(i);
    g->Allocate(static_cast<vtkIdType>(tets.size() / 4));
    for (size_t t = 0; t + 3 < tets.size(); t += 4)
    {
      const vtkIdType ids[4] = { tets[t], tets[t + 1], tets[t + 2], tets[t + 3] };
      g->InsertNextCell(VTK_TETRA, 4, ids);
    }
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
  std::copy(this->ToolStart, this->ToolStart + 3, this->ToolTarget);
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
  this->UpdateGrids();
  return true;
}

void SceneController::SetToolTarget(const double p[3])
{
  for (int k = 0; k < 3; ++k)
  {
    this->ToolTarget[k] = std::isfinite(p[k]) ? p[k] : this->ToolTarget[k];
  }
}

void SceneController::UpdateGrids()
{
  const int organs = std::min(2, this->Sim->GetNumberOfOrgans());
  for (int i = 0; i < organs; ++i)
  {
    vtkPoints* pts = this->Grids[i]->GetPoints();
    const double* p = this->Sim->GetOrganPoints(i);
    for (vtkIdType v = 0; v < pts->GetNumberOfPoints(); ++v)
    {
      pts->SetPoint(v, p + 3 * v);
    }
    pts->Modified();
    auto* flags =
      vtkUnsignedCharArray::SafeDownCast(this->Grids[i]->GetPointData()->GetArray("Colliding"));
    flags->Fill(0);
    flags->Modified();
    this->Grids[i]->Modified();
  }
  vtkPoints* tp = this->Grids[Tool]->GetPoints();
  const auto& tw = this->Sim->GetToolPoints();
  for (vtkIdType v = 0; v < tp->GetNumberOfPoints(); ++v)
  {
    tp->SetPoint(v, tw[v].x, tw[v].y, tw[v].z);
  }
  tp->Modified();
  this->Grids[Tool]->Modified();
  this->Sim->GetToolPosition(this->ToolCenter);

  // Flag the organ points of this step's contacts and sort them by organ.
  this->ToolInTumour = false;
  this->ToolTouchesKidney = false;
  int healthy = 0;
  const auto& contacts = this->Sim->GetContacts();
  auto organOf = [&](std::int64_t id)
  {
    for (int i = organs - 1; i >= 0; --i)
    {
      if (id >= this->Sim->GetOrganOffset(i))
      {
        return i;
      }
    }
    return 0;
  };
  for (const auto& c : contacts)
  {
    std::int64_t ids[4] = { -1, -1, -1, -1 };
    if (c.Kind == 0)
    {
      ids[0] = c.Vertex;
    }
    else
    {
      for (int k = 0; k < 4; ++k)
      {
        ids[k] = c.W[k] > 0 ? c.Ids[k] : -1;
      }
    }
    int organ = -1;
    for (std::int64_t id : ids)
    {
      if (id < 0)
      {
        continue;
      }
      organ = organOf(id);
      const std::int64_t local = id - this->Sim->GetOrganOffset(organ);
      auto* flags = vtkUnsignedCharArray::SafeDownCast(
        this->Grids[organ]->GetPointData()->GetArray("Colliding"));
      if (local >= 0 && local < flags->GetNumberOfTuples())
      {
        flags->SetValue(local, 1);
      }
    }
    this->ToolInTumour |= organ == Tumour;
    this->ToolTouchesKidney |= organ == Kidney;
    healthy += organ == Kidney ? 1 : 0;
  }
  this->NumberOfContacts = static_cast<int>(contacts.size());

  double f[3];
  this->Sim->GetFeedbackForce(f);
  const double mag = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
  std::copy(f, f + 3, this->FeedbackForce);
  // The healthy kidney's share of the feedback force, by its share of the contacts.
  this->HealthyForce = contacts.empty()
    ? 0.0
    : mag * static_cast<double>(healthy) / static_cast<double>(contacts.size());

  // Local contact model F(x) = Force - K (x - ToolPosition) as one plane
  // through the point where it vanishes, normal along the force.
  this->Contacts.clear();
  const hss::response::LocalContactModel m = this->Sim->GetLocalContactModel();
  const double fm =
    std::sqrt(m.Force[0] * m.Force[0] + m.Force[1] * m.Force[1] + m.Force[2] * m.Force[2]);
  this->ContactStiffness = m.Stiffness > 0 ? m.Stiffness : 0.0;
  if (m.Contacts > 0 && fm > 0 && this->ContactStiffness > 0)
  {
    ToolContact c;
    for (int k = 0; k < 3; ++k)
    {
      c.Normal[k] = m.Force[k] / fm;
      c.Point[k] = m.ToolPosition[k] + c.Normal[k] * fm / this->ContactStiffness;
    }
    c.Tumour = this->ToolInTumour;
    this->Contacts.push_back(c);
  }
}

void SceneController::Step(double dt)
{
  this->Sim->SetToolTarget(this->ToolTarget);
  this->Time += dt;
  if (!this->Sim->Step(dt))
  {
    this->LastError = this->Sim->GetLastError();
  }
  this->LastStepMs = this->Sim->GetStatistics().TotalMs;
  this->UpdateGrids();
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

std::vector<std::string> SceneController::MissingParts() const
{
  return {};
}
} // namespace hss::app
