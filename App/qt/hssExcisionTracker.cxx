#include "hssExcisionTracker.h"

#include "hssPhysicsRunner.h"
#include "hssSceneController.h"
#include "hssSimulation.h"

#include "vtkPoints.h"
#include "vtkUnstructuredGrid.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace hss::app
{
namespace
{
/// Organ i of the simulation as loaded (before any step).
hss::score::OrganState Loaded(const hss::response::Simulation& sim, int i)
{
  hss::score::OrganState o;
  const double* p = sim.GetOrganPoints(i);
  o.Points.assign(p, p + 3 * sim.GetOrganNumberOfPoints(i));
  o.Tets = sim.GetOrganTets(i);
  return o;
}

/// Organ i as the GUI shows it: its points, and its tets and boundary
/// after the cuts shown (the cut faces flagged).
hss::score::OrganState Shown(const SceneController& scene, int i)
{
  hss::score::OrganState o;
  vtkPoints* pts = scene.GetObject(i)->GetPoints();
  o.Points.resize(static_cast<size_t>(3 * pts->GetNumberOfPoints()));
  for (vtkIdType v = 0; v < pts->GetNumberOfPoints(); ++v)
    pts->GetPoint(v, o.Points.data() + 3 * v);
  using Topology = hss::response::OrganTopology;
  const Topology& topo = scene.GetTopology(i);
  o.Tets = topo.Tets();
  for (const Topology::List l : { Topology::Outer, Topology::Cut })
  {
    const auto& tris = topo.Surface(l);
    o.Surface.insert(o.Surface.end(), tris.begin(), tris.end());
    o.SurfaceCut.insert(o.SurfaceCut.end(), tris.size(), l == Topology::Cut ? 1 : 0);
  }
  return o;
}
} // namespace

void ExcisionTracker::Setup(hss::response::Simulation& sim)
{
  const auto& s = sim.Settings();
  this->TaskName = s.Task.Type;
  this->Lift = s.Task.LiftDistance;
  this->Limit = s.Task.HealthyForceLimit;
  this->RemovesVolume =
    s.Cut.Kernel.RemoveFragments || s.Cut.Kernel.CutMode == hss::cut::Mode::Remove;
  this->Reset();
  this->HasBlade = s.Cut.HasBlade;
  this->HostHasTets = this->TumourHasTets = false; // (a scene set up before may have had them)
  if (sim.GetNumberOfOrgans() < 2)
    return;
  const hss::score::OrganState host = Loaded(sim, 0), tumour = Loaded(sim, 1);
  this->HostHasTets = !host.Tets.empty();
  this->TumourHasTets = !tumour.Tets.empty();
  this->HostVolume = hss::score::MeshVolume(host);
  const auto& inv = sim.GetModel().InverseMasses();
  const std::int64_t off = sim.GetOrganOffset(0);
  this->HostFixed.assign(static_cast<size_t>(host.Points.size() / 3), 0);
  for (size_t v = 0; v < this->HostFixed.size(); ++v)
    this->HostFixed[v] = inv[off + static_cast<std::int64_t>(v)] == 0 ? 1 : 0;
  // The points the attachment springs hold: within one mean edge (as the
  // simulation attaches them) or inside the tumour.
  this->Attached = hss::score::AttachedHostPoints(host, tumour, hss::score::MeanEdge(host));
  this->TumourPoints = static_cast<std::int64_t>(tumour.Points.size() / 3);
  glm::dvec3 c(0.0);
  for (std::int64_t v = 0; v < this->TumourPoints; ++v)
    c += glm::dvec3(tumour.Points[3 * v], tumour.Points[3 * v + 1], tumour.Points[3 * v + 2]);
  this->RestCentroid = this->TumourPoints ? c / static_cast<double>(this->TumourPoints) : c;
}

void ExcisionTracker::Reset()
{
  this->Tracks.clear();
  this->Forces.Reset();
  this->CutMargin = std::numeric_limits<double>::infinity();
  this->HaveTip = false;
  this->LastVersion[0] = this->LastVersion[1] = 0;
}

void ExcisionTracker::AddFrame(
  double t, const SceneController& scene, double healthyForce, const std::string& instrument)
{
  const double* c = scene.GetToolCenter();
  const glm::dvec3 tip(c[0], c[1], c[2]);
  // The edge as the instrument holds it (turned by its roll).
  const double* e = scene.GetBlade();
  const glm::dvec3 blade[2] = { glm::dvec3(e[0], e[1], e[2]), glm::dvec3(e[3], e[4], e[5]) };
  // A cut since the last frame: the edge swept the quad from its last
  // position to this one; its distance to the tumour as it is now.
  bool cut = false;
  for (int i = 0; i < 2; ++i)
  {
    const std::uint64_t v = scene.GetTopologyVersion(i);
    cut = cut || v != this->LastVersion[i];
    this->LastVersion[i] = v;
  }
  // The instrument works on tissue while it touches it or cuts it: the
  // events of its economy of motion.
  this->Tracks[instrument].Add(tip, scene.GetNumberOfContacts() > 0 || cut);
  this->Forces.Add(t, healthyForce, this->Limit);
  if (cut && this->HasBlade && this->HaveTip && this->TumourHasTets)
  {
    const hss::score::OrganState tumour = Shown(scene, 1);
    const glm::dvec3 a0 = this->LastTip + this->LastBlade[0],
                     b0 = this->LastTip + this->LastBlade[1];
    const glm::dvec3 a1 = tip + blade[0], b1 = tip + blade[1];
    const glm::dvec3 quad[2][3] = { { a0, b0, b1 }, { a0, b1, a1 } };
    for (const auto& s : tumour.Surface)
    {
      const glm::dvec3 tri[3] = { glm::dvec3(tumour.Points[3 * s[0]], tumour.Points[3 * s[0] + 1],
                                    tumour.Points[3 * s[0] + 2]),
        glm::dvec3(
          tumour.Points[3 * s[1]], tumour.Points[3 * s[1] + 1], tumour.Points[3 * s[1] + 2]),
        glm::dvec3(
          tumour.Points[3 * s[2]], tumour.Points[3 * s[2] + 1], tumour.Points[3 * s[2] + 2]) };
      for (const auto& q : quad)
        this->CutMargin = std::min(this->CutMargin, hss::score::TriangleDistance(q, tri));
    }
  }
  this->LastTip = tip;
  this->LastBlade[0] = blade[0];
  this->LastBlade[1] = blade[1];
  this->HaveTip = true;
}

hss::score::ExcisionScore ExcisionTracker::Motion(double time) const
{
  hss::score::ExcisionScore s;
  s.Task = this->TaskName;
  s.Time = time;
  s.HealthyForceLimit = this->Limit;
  s.ForcesOverLimit = this->Forces.Count();
  s.SecondsOverLimit = this->Forces.Seconds();
  for (const auto& [name, track] : this->Tracks)
    s.Instruments.push_back({ name, track.PathLength(), track.Economy() });
  return s;
}

hss::score::ExcisionScore ExcisionTracker::Score(hss::response::Simulation& sim, double time) const
{
  hss::score::ExcisionScore s = this->Motion(time);
  if (!this->HostHasTets || sim.GetNumberOfOrgans() < 2)
    return s;
  hss::score::ExcisionInput in;
  hss::score::OrganState* organ[2] = { &in.Host, &in.Tumour };
  const auto& rest = sim.GetModel().RestPositions();
  for (int i = 0; i < 2; ++i)
  {
    hss::score::OrganState& o = *organ[i];
    const std::int64_t off = sim.GetOrganOffset(i), n = sim.GetOrganNumberOfPoints(i);
    for (std::int64_t v = 0; v < n; ++v)
      o.Points.insert(o.Points.end(), { rest[off + v].x, rest[off + v].y, rest[off + v].z });
    o.Tets = sim.GetOrganTets(i);
    for (const auto& t : sim.GetOrganSurface(i))
      o.Surface.push_back({ t[0] - off, t[1] - off, t[2] - off });
    o.SurfaceCut = hss::score::CutSurfaceFlags(sim.GetOrganCutter(i), o.Surface);
  }
  in.HostFixed = this->HostFixed;
  in.Attached = this->Attached;
  in.LiftDistance = this->Lift;
  if (this->RemovesVolume)
    in.RemovedVolume = std::max(0.0, this->HostVolume - hss::score::MeshVolume(in.Host));
  // The lift in the current positions: the tumour's centroid now against
  // its rest centroid (TumourRestPoints of the current points).
  hss::score::ExcisionInput lift;
  const double* x = sim.GetOrganPoints(1);
  lift.Tumour.Points.assign(x, x + 3 * sim.GetOrganNumberOfPoints(1));
  lift.TumourRestCentroid = this->RestCentroid;
  lift.TumourRestPoints = this->TumourPoints;
  lift.LiftDistance = this->Lift;
  s.Geometry = hss::score::MeasureExcision(in);
  const hss::score::ExcisionGeometry moved = hss::score::MeasureExcision(lift);
  s.Geometry.LiftedDistance = moved.LiftedDistance;
  s.Geometry.Lifted = moved.Lifted;
  this->CutTimeMargin(s);
  return s;
}

hss::score::ExcisionScore ExcisionTracker::Score(const SceneController& scene, double time) const
{
  hss::score::ExcisionScore s = this->Motion(time);
  if (!this->HostHasTets)
    return s;
  hss::score::ExcisionInput in;
  in.Host = Shown(scene, 0);
  in.Tumour = Shown(scene, 1);
  in.HostFixed = this->HostFixed;
  in.Attached = this->Attached;
  in.TumourRestCentroid = this->RestCentroid;
  in.TumourRestPoints = this->TumourPoints;
  in.LiftDistance = this->Lift;
  if (this->RemovesVolume)
    in.RemovedVolume = std::max(0.0, this->HostVolume - hss::score::MeshVolume(in.Host));
  s.Geometry = hss::score::MeasureExcision(in);
  this->CutTimeMargin(s);
  return s;
}
void ExcisionTracker::CutTimeMargin(hss::score::ExcisionScore& s) const
{
  // The margin is the edge's closest approach to the tumour while it cut
  // (0 once the tumour is cut); the meshes' own distance stays as MarginMeshes.
  s.Geometry.MarginMeshes = s.Geometry.Margin;
  s.Geometry.Margin = s.Geometry.Breached ? 0.0 : this->CutMargin;
}

std::string ExcisionTracker::Text(const hss::score::ExcisionScore& s)
{
  const hss::score::ExcisionGeometry& g = s.Geometry;
  char buf[1024];
  std::snprintf(buf, sizeof(buf),
    "task: %s\n"
    "done: %s (tumour separated: %s, lifted %.1f mm)\n"
    "time: %.1f s\n"
    "tumour breached: %s (%.1f mm2 cut through tumour)\n"
    "margin: %s\n"
    "healthy tissue removed: %.0f mm3 (%d free pieces)\n"
    "forces on healthy tissue above %.2f N: %d times, %.2f s\n",
    s.Task.c_str(), g.Done() ? "yes" : "no", g.Separated ? "yes" : "no", 1e3 * g.LiftedDistance,
    s.Time, g.Breached ? "YES" : "no", 1e6 * g.BreachArea,
    std::isfinite(g.Margin) ? (std::to_string(1e3 * g.Margin).substr(0, 5) + " mm").c_str()
                            : "nothing cut",
    1e9 * g.HealthyRemoved, g.Fragments, s.HealthyForceLimit, s.ForcesOverLimit,
    s.SecondsOverLimit);
  std::string text = buf;
  for (const auto& i : s.Instruments)
  {
    std::snprintf(buf, sizeof(buf), "%s: path %.0f mm, economy of motion %.2f\n", i.Name.c_str(),
      1e3 * i.PathLength, i.Economy);
    text += buf;
  }
  return text;
}
} // namespace hss::app
