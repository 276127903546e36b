// Cutting in the simulation (cut.* keys, hssSimulation.h): the tool's blade
// sweeps a quad each step; each organ being cut runs hss::cut::TetCutter on
// it, and what the cut changed reaches the tissue model (TetModel::EditBody:
// masses, rest state, energies of the touched tets), the organ's tets and
// surface (detection, rendering) and the springs on the touched tets. The
// blade meets a resistance: cut.start_force while it cuts, plus
// cut.toughness times the length of blade inside the tissue, against its
// motion; it is added to the feedback force before the force filter.
#include "hssSimulation.h"

#include <glm/geometric.hpp>
#define GLM_ENABLE_EXPERIMENTAL
#include <glm/gtx/rotate_vector.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace hss::response
{
using glm::dvec3;

glm::dvec3 RollAboutAxis(const glm::dvec3& v, const glm::dvec3& axis, double angle)
{
  const double n = glm::length(axis);
  if (!(n > 0) || !std::isfinite(n) || !std::isfinite(angle) || angle == 0)
  {
    return v;
  }
  return glm::rotate(v, angle, axis / n);
}

void Simulation::CurrentBlade(glm::dvec3 (&blade)[2]) const
{
  const double* b = this->S.Cut.Blade;
  blade[0] = dvec3(b[0], b[1], b[2]);
  blade[1] = dvec3(b[3], b[4], b[5]);
  if (this->PortInUse && this->InstrumentDof.Roll != 0)
  {
    for (dvec3& p : blade)
    {
      p = RollAboutAxis(p, this->InstrumentShaft, this->InstrumentDof.Roll);
    }
  }
}

void Simulation::GetBlade(double a[3], double b[3]) const
{
  dvec3 blade[2];
  this->CurrentBlade(blade);
  for (int i = 0; i < 3; ++i)
  {
    a[i] = blade[0][i];
    b[i] = blade[1][i];
  }
}

bool Simulation::InitializeCutting(std::string& error)
{
  const CutSettings& cut = this->S.Cut;
  this->BladeEnds[0] = dvec3(cut.Blade[0], cut.Blade[1], cut.Blade[2]);
  this->BladeEnds[1] = dvec3(cut.Blade[3], cut.Blade[4], cut.Blade[5]);
  if (!cut.Enabled)
  {
    return true;
  }
  if (!cut.HasBlade)
  {
    error = "cut.enabled needs cut.blade: x0,y0,z0,x1,y1,z1, the cutting edge in the tool's "
            "frame (m, from the tool mesh's centre)";
    return false;
  }
  for (const std::string& name : cut.Organs)
  {
    bool found = false;
    for (const Organ& o : this->Organs)
    {
      found = found || o.Name == name;
    }
    if (!found)
    {
      error = "cut.organs names '" + name + "', which is not an organ of the scene";
      return false;
    }
  }
  for (Organ& o : this->Organs)
  {
    if (!o.Cutter)
    {
      continue;
    }
    std::string why;
    const std::int64_t n = this->Model.BodyNumberOfPoints(o.Body);
    if (!o.Cutter->SetMesh(o.Points.data(), nullptr, n, o.Tets.data(),
          static_cast<std::int64_t>(o.Tets.size() / 4), &why))
    {
      error = "organ " + o.Name + " cannot be cut: " + why;
      return false;
    }
    o.Cutter->SetSettings(cut.Kernel);
    o.InputTets = o.Tets;
    o.InputPoints = n;
    this->Model.PrepareEdits(o.Body);
    if (!o.Fixed.empty())
    {
      o.Cutter->SetFixed(o.Fixed);
    }
  }
  return true;
}

void Simulation::CutStep(const dvec3& from, const dvec3& to, const glm::dvec3 (&blade)[2])
{
  const auto t0 = std::chrono::steady_clock::now();
  // From where the last step left the blade to where the instrument holds it now.
  const hss::cut::Blade before{ from + this->BladeEnds[0], from + this->BladeEnds[1] },
    after{ to + blade[0], to + blade[1] };
  const auto& X = this->Model.Positions();
  // When the near-tool region (the last step's, its elements listed from
  // positions at most `moved` ago) holds the whole sweep, its tets are the
  // only ones the sweep can meet: the cutter looks at those alone and only
  // their points are handed over, so a cut step costs the region, not the
  // organ. Else every point goes over and the cutter walks or scans.
  bool local = this->NearValid && this->S.Cut.Local;
  dvec3 lo = glm::min(glm::min(before.A, before.B), glm::min(after.A, after.B));
  dvec3 hi = glm::max(glm::max(before.A, before.B), glm::max(after.A, after.B));
  if (local)
  {
    const dvec3 m(this->NearMotion());
    lo -= m;
    hi += m;
    local = lo.x >= this->NearLo.x && lo.y >= this->NearLo.y && lo.z >= this->NearLo.z &&
      hi.x <= this->NearHi.x && hi.y <= this->NearHi.y && hi.z <= this->NearHi.z;
  }
  double inside = 0; // blade length in tissue (m)
  bool cutting = false;
  for (Organ& o : this->Organs)
  {
    if (!o.Cutter)
    {
      continue;
    }
    const std::int64_t off = this->Model.BodyOffset(o.Body);
    const std::int64_t n = this->Model.BodyNumberOfPoints(o.Body);
    auto& cx = o.Cutter->CurrentPositions();
    if (local)
    {
      for (std::int64_t v : o.NearTets)
      {
        cx[v] = X[off + v];
      }
    }
    else
    {
      std::copy(X.begin() + off, X.begin() + off + n, cx.begin());
    }
    const hss::cut::StepResult r = local
      ? o.Cutter->Cut(before, after, &this->NearSeeds(o, lo, hi), true)
      : o.Cutter->Cut(before, after);
    this->Stats.CutLocal = local;
    if (!r.Ok)
    {
      this->Error = "cut (" + o.Name + "): " + r.Error;
      continue;
    }
    cutting = cutting || r.EdgesSplit + r.NodesSnapped + r.TetsRemoved > 0;
    // The blade's length inside this organ (9 samples, in the tets its sweep met).
    inside += glm::length(after.B - after.A) * o.Cutter->FractionInside(after);
    if (!r.ChangedTets.empty() || !r.NewPoints.empty())
    {
      this->ApplyCut(o, r);
    }
  }
  const dvec3 motion = to - from;
  const double len = glm::length(motion);
  if (len > 0 && (cutting || inside > 0))
  {
    this->CutResistance =
      -(this->S.Cut.StartForce + this->S.Cut.Toughness * inside) * (motion / len);
  }
  this->Stats.CutMs =
    std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void Simulation::ApplyCut(Organ& o, const hss::cut::StepResult& r)
{
  const hss::cut::TetCutter& c = *o.Cutter;
  const std::int64_t off = this->Model.BodyOffset(o.Body);
  const std::int64_t first = r.FirstNewPoint;
  const auto& V = this->Model.Velocities();
  hss::deform::TetModel::BodyEdit edit;
  auto velocity = [&](std::int64_t id)
  { return id < first ? V[off + id] : edit.NewVelocity[id - first]; };
  auto fixedOf = [&](std::int64_t id) -> std::uint8_t
  {
    if (id >= first)
    {
      return edit.NewFixed[id - first];
    }
    return o.Fixed.empty() ? 0 : o.Fixed[id];
  };
  for (std::int64_t p = first; p < c.GetNumberOfPoints(); ++p)
  {
    const hss::cut::PointOrigin& g = r.NewPoints[p - first];
    edit.NewRest.push_back(c.RestPositions()[p]);
    edit.NewPosition.push_back(c.CurrentPositions()[p]);
    edit.NewVelocity.push_back(
      g.T < 0 ? velocity(g.I) : velocity(g.I) + g.T * (velocity(g.J) - velocity(g.I)));
    edit.NewFixed.push_back(g.T < 0 ? fixedOf(g.I) : (fixedOf(g.I) && fixedOf(g.J) ? 1 : 0));
  }
  // The organ's tets follow the cutter's, slot for slot.
  const auto nt = c.GetNumberOfTets();
  o.Tets.resize(4 * static_cast<size_t>(nt));
  for (std::int64_t s : r.ChangedTets)
  {
    std::copy(c.Tets()[s].begin(), c.Tets()[s].end(), o.Tets.begin() + 4 * s);
  }
  edit.Tets = o.Tets.data();
  edit.NumberOfTets = nt;
  edit.Changed = r.ChangedTets;
  std::string why;
  if (!this->Model.EditBody(o.Body, edit, &why))
  {
    // The model is as it was: so are the organ's tets, and this organ is no
    // longer cut (its cutter is ahead of the model).
    o.Tets = this->Model.BodyTets(o.Body);
    o.Cutter.reset();
    this->Error = "cut (" + o.Name + "): " + why + "; cutting stopped";
    return;
  }
  o.GlobalTets.resize(o.Tets.size());
  for (std::int64_t s : r.ChangedTets)
  {
    for (int k = 0; k < 4; ++k)
    {
      o.GlobalTets[4 * s + k] = o.Tets[4 * s + k] + off;
    }
  }
  for (size_t k = 0; k < edit.NewRest.size(); ++k)
  {
    o.Points.insert(o.Points.end(), { edit.NewRest[k].x, edit.NewRest[k].y, edit.NewRest[k].z });
    if (!o.Fixed.empty())
    {
      o.Fixed.push_back(edit.NewFixed[k]);
    }
    this->OrganFree[off + first + static_cast<std::int64_t>(k)] =
      edit.NewPosition[k] - this->ToolPos;
  }
  o.SurfaceMask.resize(c.GetNumberOfPoints(), 0);
  for (const auto& tri : this->Model.LastSurfaceAdded())
  {
    for (std::int64_t v : tri)
    {
      o.SurfaceMask[v - off] = 1;
    }
  }
  // Springs on a rewritten tet hold material points that may no longer be
  // in it: they go, and the next contact makes new ones.
  std::vector<std::int64_t> touched;
  for (std::int64_t s : r.ChangedTets)
  {
    for (int k = 0; k < 4; ++k)
    {
      touched.push_back(o.Tets[4 * s + k] + off);
    }
  }
  std::sort(touched.begin(), touched.end());
  for (auto it = this->Springs.begin(); it != this->Springs.end();)
  {
    bool hit = false;
    for (std::int64_t id : it->second.Ids)
    {
      hit = hit || (id >= 0 && std::binary_search(touched.begin(), touched.end(), id));
    }
    it = hit ? this->Springs.erase(it) : std::next(it);
  }
  this->PatchNearRegion(o, r);
  ++o.TopologyVersion;
  this->RecordEdit(o, &r);
  this->CutHappened = true;
  this->Stats.CutTetsChanged += static_cast<int>(r.ChangedTets.size());
}

const std::vector<std::int64_t>& Simulation::NearSeeds(
  Organ& o, const glm::dvec3& lo, const glm::dvec3& hi)
{
  const auto& ids = o.NearTetIds;
  const std::int64_t off = this->Model.BodyOffset(o.Body);
  if (!o.NearClustersValid)
  {
    o.NearClusterBox.resize((ids.size() + NearCluster - 1) / NearCluster);
    for (size_t c = 0; c < o.NearClusterBox.size(); ++c)
    {
      dvec3 a(1e300), b(-1e300);
      for (size_t i = c * NearCluster; i < std::min(ids.size(), (c + 1) * NearCluster); ++i)
      {
        for (int k = 0; k < 4; ++k)
        {
          const dvec3& p = this->NearX[off + o.NearTets[4 * i + k]];
          a = glm::min(a, p);
          b = glm::max(b, p);
        }
      }
      o.NearClusterBox[c] = { a, b };
    }
    o.NearClustersValid = true;
  }
  // Rounding of NearMotion() and the cutter's own pad: a margin far above both.
  const dvec3 pad(1e-6 * this->OrganEdge);
  const dvec3 L = lo - pad, H = hi + pad;
  o.NearSeeds.clear();
  for (size_t c = 0; c < o.NearClusterBox.size(); ++c)
  {
    const dvec3& a = o.NearClusterBox[c][0];
    const dvec3& b = o.NearClusterBox[c][1];
    if (a.x <= H.x && b.x >= L.x && a.y <= H.y && b.y >= L.y && a.z <= H.z && b.z >= L.z)
    {
      o.NearSeeds.insert(o.NearSeeds.end(),
        ids.begin() + static_cast<std::ptrdiff_t>(c * NearCluster),
        ids.begin() + static_cast<std::ptrdiff_t>(std::min(ids.size(), (c + 1) * NearCluster)));
    }
  }
  return o.NearSeeds;
}

void Simulation::PatchNearRegion(Organ& o, const hss::cut::StepResult& r)
{
  o.NearClustersValid = false;
  // The near-tool lists (UpdateNearRegion) after a cut, from what the cut
  // changed alone: every element outside the region at its last rebuild
  // still is (a changed tet is tested again now, a new point's reference
  // position is its position now), so the region stays valid and the next
  // steps need no rebuild of the organ's lists.
  if (!this->NearValid)
  {
    return;
  }
  const auto& X = this->Model.Positions();
  const std::int64_t off = this->Model.BodyOffset(o.Body);
  const std::int64_t n = this->Model.BodyNumberOfPoints(o.Body);
  const auto nt = static_cast<std::int64_t>(o.Tets.size() / 4);
  const dvec3 L = this->NearLo, H = this->NearHi;
  auto meets = [&](const dvec3& a, const dvec3& b)
  { return a.x <= H.x && b.x >= L.x && a.y <= H.y && b.y >= L.y && a.z <= H.z && b.z >= L.z; };
  auto inside = [&](const dvec3& p)
  { return p.x >= L.x && p.x <= H.x && p.y >= L.y && p.y <= H.y && p.z >= L.z && p.z <= H.z; };
  // Tets: the changed slots and those past the new count leave the list,
  // the changed ones that meet the region come back with their new nodes.
  // The kept entries are compacted in place with their node lists (an
  // unchanged slot holds the nodes it had), not gathered again from the
  // organ's tets: random reads over the whole organ, most of a cut's
  // near-region patch on kidney_fine.
  const auto& changed = r.ChangedTets; // sorted
  auto& ids = o.NearTetIds;
  size_t kept = 0;
  for (size_t i = 0; i < ids.size(); ++i)
  {
    const std::int64_t t = ids[i];
    if (t >= nt || std::binary_search(changed.begin(), changed.end(), t))
    {
      continue;
    }
    ids[kept] = t;
    std::copy_n(o.NearTets.begin() + 4 * i, 4, o.NearTets.begin() + 4 * kept);
    std::copy_n(o.NearGlobalTets.begin() + 4 * i, 4, o.NearGlobalTets.begin() + 4 * kept);
    ++kept;
  }
  ids.resize(kept);
  o.NearTets.resize(4 * kept);
  o.NearGlobalTets.resize(4 * kept);
  for (std::int64_t t : changed)
  {
    dvec3 a = X[off + o.Tets[4 * t]], b = a;
    for (int k = 1; k < 4; ++k)
    {
      a = glm::min(a, X[off + o.Tets[4 * t + k]]);
      b = glm::max(b, X[off + o.Tets[4 * t + k]]);
    }
    if (meets(a, b))
    {
      ids.push_back(t);
      for (int k = 0; k < 4; ++k)
      {
        o.NearTets.push_back(o.Tets[4 * t + k]);
        o.NearGlobalTets.push_back(off + o.Tets[4 * t + k]);
      }
    }
  }
  // Surface: a near triangle whose nodes are all on changed tets may have
  // gone inside or been split; it stays when one tet still has it. The
  // triangles the edit added join when they meet the region.
  const hss::cut::TetCutter& c = *o.Cutter;
  const std::int64_t first = r.FirstNewPoint;
  std::vector<std::int64_t> touched; // local ids on changed tets, sorted
  for (std::int64_t t : changed)
  {
    touched.insert(touched.end(), o.Tets.begin() + 4 * t, o.Tets.begin() + 4 * t + 4);
  }
  std::sort(touched.begin(), touched.end());
  touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
  auto onChanged = [&](std::int64_t local)
  { return local >= first || std::binary_search(touched.begin(), touched.end(), local); };
  auto& tris = o.NearSurface;
  tris.erase(std::remove_if(tris.begin(), tris.end(),
               [&](const std::array<std::int64_t, 3>& f)
               {
                 const std::int64_t a = f[0] - off, b = f[1] - off, d = f[2] - off;
                 return onChanged(a) && onChanged(b) && onChanged(d) && c.FaceUses(a, b, d) != 1;
               }),
    tris.end());
  for (const auto& f : this->Model.LastSurfaceAdded())
  {
    const dvec3 a = glm::min(X[f[0]], glm::min(X[f[1]], X[f[2]]));
    const dvec3 b = glm::max(X[f[0]], glm::max(X[f[1]], X[f[2]]));
    if (f[0] >= off && f[0] < off + n && meets(a, b))
    {
      tris.push_back(f);
    }
  }
  // Queried vertices: the new points, and the nodes of new surface.
  o.NearMask.resize(static_cast<size_t>(n), 0);
  auto mark = [&](std::int64_t local)
  { o.NearMask[local] = o.SurfaceMask[local] && inside(X[off + local]) ? 1 : 0; };
  for (std::int64_t v = first; v < n; ++v)
  {
    this->NearX[off + v] = X[off + v];
    mark(v);
  }
  for (const auto& f : this->Model.LastSurfaceAdded())
  {
    for (std::int64_t v : f)
    {
      if (v >= off && v < off + n)
      {
        mark(v - off);
      }
    }
  }
}

void Simulation::UndoCuts()
{
  // The organs as loaded: their tets back, the points cuts made returned to
  // the reserve, the cutters started again.
  for (Organ& o : this->Organs)
  {
    if (!o.Cutter || o.TopologyVersion == 0)
    {
      continue;
    }
    hss::deform::TetModel::BodyEdit edit;
    edit.Tets = o.InputTets.data();
    edit.NumberOfTets = static_cast<std::int64_t>(o.InputTets.size() / 4);
    edit.Changed.resize(static_cast<size_t>(edit.NumberOfTets));
    for (std::int64_t s = 0; s < edit.NumberOfTets; ++s)
    {
      edit.Changed[s] = s;
    }
    edit.KeepPoints = o.InputPoints;
    std::string why;
    if (!this->Model.EditBody(o.Body, edit, &why))
    {
      this->Error = "reset (" + o.Name + "): " + why;
      continue;
    }
    o.Tets = o.InputTets;
    const std::int64_t off = this->Model.BodyOffset(o.Body);
    o.GlobalTets = o.Tets;
    for (auto& id : o.GlobalTets)
    {
      id += off;
    }
    o.Points.resize(3 * static_cast<size_t>(o.InputPoints));
    if (!o.Fixed.empty())
    {
      o.Fixed.resize(static_cast<size_t>(o.InputPoints));
    }
    o.SurfaceMask = hss::collision::SurfaceVertexMask(
      o.Tets.data(), static_cast<std::int64_t>(o.Tets.size() / 4), o.InputPoints);
    o.Cutter->SetMesh(o.Points.data(), nullptr, o.InputPoints, o.Tets.data(),
      static_cast<std::int64_t>(o.Tets.size() / 4), &why);
    o.Cutter->SetSettings(this->S.Cut.Kernel);
    if (!o.Fixed.empty())
    {
      o.Cutter->SetFixed(o.Fixed);
    }
    ++o.TopologyVersion;
    this->RecordEdit(o, nullptr);
  }
  this->CutHappened = false;
}

void Simulation::SetRecordTopologyEdits(bool on)
{
  this->RecordEdits = on;
  for (Organ& o : this->Organs)
  {
    o.Edits.clear();
  }
}

void Simulation::TakeTopologyEdits(int i, std::vector<TopologyEdit>& out)
{
  auto& e = this->Organs[i].Edits;
  out.insert(out.end(), std::make_move_iterator(e.begin()), std::make_move_iterator(e.end()));
  e.clear();
}

TopologyEdit Simulation::GetOrganTopology(int i) const
{
  const Organ& o = this->Organs[i];
  const std::int64_t off = this->Model.BodyOffset(o.Body);
  TopologyEdit e;
  e.Version = o.TopologyVersion;
  e.Reset = true;
  e.NumberOfTets = static_cast<std::int64_t>(o.Tets.size() / 4);
  e.NumberOfPoints = this->Model.BodyNumberOfPoints(o.Body);
  e.Tets = o.Tets;
  for (const auto& t : this->Model.BodySurface(o.Body))
  {
    const Triangle local = { t[0] - off, t[1] - off, t[2] - off };
    e.SurfaceAdded.push_back(local);
    e.FlagFaces.push_back(local);
    e.Flags.push_back(o.Cutter && o.Cutter->IsCutFace(local[0], local[1], local[2]) ? 1 : 0);
  }
  return e;
}

void Simulation::RecordEdit(Organ& o, const hss::cut::StepResult* r)
{
  // What the cut (r) or the undo (nullptr: all of it) did to the organ, in
  // local ids. A consumer that never takes its edits costs a whole
  // topology now and then, never more than one edit per change.
  if (!this->RecordEdits)
  {
    return;
  }
  const int i = static_cast<int>(&o - this->Organs.data());
  if (!r || o.Edits.size() >= 1024)
  {
    o.Edits.clear();
    o.Edits.push_back(this->GetOrganTopology(i));
    return;
  }
  const std::int64_t off = this->Model.BodyOffset(o.Body);
  const hss::cut::TetCutter& c = *o.Cutter;
  TopologyEdit e;
  e.Version = o.TopologyVersion;
  e.NumberOfTets = static_cast<std::int64_t>(o.Tets.size() / 4);
  e.NumberOfPoints = this->Model.BodyNumberOfPoints(o.Body);
  e.Slots = r->ChangedTets;
  e.Tets.reserve(4 * e.Slots.size());
  for (std::int64_t s : e.Slots)
  {
    e.Tets.insert(e.Tets.end(), o.Tets.begin() + 4 * s, o.Tets.begin() + 4 * s + 4);
  }
  auto local = [off](const std::array<std::int64_t, 3>& t) {
    return Triangle{ t[0] - off, t[1] - off, t[2] - off };
  };
  for (const auto& t : this->Model.LastSurfaceRemoved())
  {
    e.SurfaceRemoved.push_back(local(t));
  }
  auto flag = [&](const Triangle& f)
  {
    e.FlagFaces.push_back(f);
    e.Flags.push_back(c.IsCutFace(f[0], f[1], f[2]) ? 1 : 0);
  };
  auto sorted = [](Triangle t)
  {
    std::sort(t.begin(), t.end());
    return t;
  };
  std::vector<Triangle> added; // the added triangles' ids, sorted (each flagged once)
  added.reserve(this->Model.LastSurfaceAdded().size());
  for (const auto& t : this->Model.LastSurfaceAdded())
  {
    e.SurfaceAdded.push_back(local(t));
    flag(e.SurfaceAdded.back());
    added.push_back(sorted(e.SurfaceAdded.back()));
  }
  std::sort(added.begin(), added.end());
  // A written tet's boundary faces may have become cut faces in place (an
  // added triangle that is one of them has its flag already).
  static const int F[4][3] = { { 1, 2, 3 }, { 0, 3, 2 }, { 0, 1, 3 }, { 0, 2, 1 } };
  for (size_t k = 0; k < e.Slots.size(); ++k)
  {
    const std::int64_t* v = e.Tets.data() + 4 * k;
    for (const auto& f : F)
    {
      const Triangle t{ v[f[0]], v[f[1]], v[f[2]] };
      if (c.FaceUses(t[0], t[1], t[2]) == 1 &&
        !std::binary_search(added.begin(), added.end(), sorted(t)))
      {
        flag(t);
      }
    }
  }
  o.Edits.push_back(std::move(e));
}
} // namespace hss::response
