// The simulation's step (hssSimulation.h): the tool's move, detection,
// preprocessing, the deformation and feedback responses, the force filter,
// energy bookkeeping and the divergence check. Settings by key are in
// hssSimulationOptions.cxx, scene files, meshes and Initialize in
// hssSimulationScene.cxx.
#include "hssSimulation.h"

#include "hssCollisionKernel.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <time.h>
#include <tuple>

namespace hss::response
{
using glm::dvec3;

namespace
{
using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b)
{
  return std::chrono::duration<double, std::milli>(b - a).count();
}

/// CPU time of the calling thread (ms): what a step costs on one core,
/// whatever else the machine runs.
double ThreadCpuMs()
{
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}
} // namespace

Simulation::Simulation() = default;
Simulation::~Simulation() = default;

void Simulation::SetExternalContacts(
  const std::vector<hss::collision::Contact>& contacts, const std::vector<double>& positions)
{
  this->External = contacts;
  this->ExternalPositions = positions;
  this->HasExternal = true;
}

bool Simulation::CheckExternalContacts(const glm::dvec3& toolPos, std::string& error) const
{
  const int no = static_cast<int>(this->Organs.size());
  const std::int64_t nu = static_cast<std::int64_t>(this->ToolLocal.size());
  const auto& X = this->Model.Positions();
  const size_t n = this->External.size();
  if (!this->ExternalPositions.empty() && this->ExternalPositions.size() != 3 * n)
  {
    error = "external contacts: " + std::to_string(this->ExternalPositions.size() / 3) +
      " positions for " + std::to_string(n) + " contacts";
    return false;
  }
  // Where object `o`'s vertex `v` is in the state the next step detects on.
  auto point = [&](int o, std::int64_t v)
  {
    return o < no ? X[this->Model.BodyOffset(this->Organs[o].Body) + v]
                  : this->ToolLocal[v] + toolPos;
  };
  auto points = [&](int o)
  { return o < no ? this->Model.BodyNumberOfPoints(this->Organs[o].Body) : nu; };
  auto tets = [&](int o)
  {
    return static_cast<std::int64_t>(
      (o < no ? this->Organs[o].Tets.size() : this->ToolTets.size()) / 4);
  };
  auto tet = [&](int o, std::int64_t t)
  { return o < no ? &this->Organs[o].Tets[4 * t] : &this->ToolTets[4 * t]; };
  const double tol = 1e-6 * std::max(this->SceneSize, 1e-300);
  auto str = [](const dvec3& p)
  {
    std::ostringstream os;
    os.precision(9);
    os << '(' << p.x << ", " << p.y << ", " << p.z << ')';
    return os.str();
  };
  for (size_t i = 0; i < n; ++i)
  {
    const auto& c = this->External[i];
    const std::string at = "external contact " + std::to_string(i) + ": ";
    for (const auto& [o, name] : { std::pair<int, const char*>{ c.VertexObject, "vertex object" },
           std::pair<int, const char*>{ c.TetObject, "tet object" } })
      if (o < 0 || o > no)
      {
        error = at + name + " " + std::to_string(o) + " out of range 0.." + std::to_string(no) +
          " (objects: the organs in order, then the tool)";
        return false;
      }
    if (c.VertexId < 0 || c.VertexId >= points(c.VertexObject))
    {
      error = at + "vertex id " + std::to_string(c.VertexId) + " out of range 0.." +
        std::to_string(points(c.VertexObject) - 1) + " of object " + std::to_string(c.VertexObject);
      return false;
    }
    if (c.TetId < 0 || c.TetId >= tets(c.TetObject))
    {
      error = at + "tet id " + std::to_string(c.TetId) + " out of range 0.." +
        std::to_string(tets(c.TetObject) - 1) + " of object " + std::to_string(c.TetObject);
      return false;
    }
    const dvec3 x = point(c.VertexObject, c.VertexId);
    if (!this->ExternalPositions.empty())
    {
      const dvec3 p(this->ExternalPositions[3 * i], this->ExternalPositions[3 * i + 1],
        this->ExternalPositions[3 * i + 2]);
      if (!(glm::length(p - x) <= tol))
      {
        error = at + "vertex " + std::to_string(c.VertexId) + " of object " +
          std::to_string(c.VertexObject) + " is at " + str(p) + " in the contacts but at " +
          str(x) + " in the simulation (contacts of another state or object order?)";
        return false;
      }
    }
    double sum = 0;
    bool ok = true;
    dvec3 q(0.0);
    const std::int64_t* t = tet(c.TetObject, c.TetId);
    for (int k = 0; k < 4; ++k)
    {
      ok = ok && std::isfinite(c.Barycentric[k]) && c.Barycentric[k] >= -1e-6;
      sum += c.Barycentric[k];
      q += c.Barycentric[k] * point(c.TetObject, t[k]);
    }
    if (!ok || !(std::fabs(sum - 1) <= 1e-6))
    {
      error = at + "barycentric coordinates are not finite, non-negative and summing to 1";
      return false;
    }
    if (!(glm::length(q - x) <= tol))
    {
      error = at + "vertex " + std::to_string(c.VertexId) + " of object " +
        std::to_string(c.VertexObject) + " at " + str(x) + " is not at its barycentric point " +
        str(q) + " of tet " + std::to_string(c.TetId) + " of object " +
        std::to_string(c.TetObject) + " (contacts of another state?)";
      return false;
    }
  }
  return true;
}

void Simulation::SetToolTarget(const double p[3])
{
  this->S.ScriptedTool = false;
  this->ToolTarget = dvec3(p[0], p[1], p[2]);
}

void Simulation::Preprocess()
{
  this->Contacts.clear();
  const int no = static_cast<int>(this->Organs.size());
  const auto& X = this->Model.Positions();
  const auto& invm = this->Model.InverseMasses();
  const std::int64_t nu = static_cast<std::int64_t>(this->ToolWorld.size());
  // Region of interest: the tool's swept box and the last collision-free
  // positions of its vertices (where their backtracking starts), grown by
  // two organ cells.
  dvec3 lo(1e300), hi(-1e300);
  for (std::int64_t i = 0; i < nu; ++i)
  {
    lo = glm::min(lo, glm::min(this->ToolWorld[i], this->ToolPrevWorld[i]));
    hi = glm::max(hi, glm::max(this->ToolWorld[i], this->ToolPrevWorld[i]));
    lo = glm::min(lo, this->ToolFree[i]);
    hi = glm::max(hi, this->ToolFree[i]);
  }
  const dvec3 grow(2 * this->OrganEdge);
  lo -= grow;
  hi += grow;
  this->UpdateNearRegion(lo, hi);

  // Detection: tool vs organs. Every object moved (the organs deform, the
  // tool is driven), so each gets this step's version; the detector then
  // hashes only the tets the other objects can reach.
  ++this->Version;
  this->Objects.resize(no + 1);
  for (int i = 0; i < no; ++i)
  {
    const Organ& o = this->Organs[i];
    hss::collision::Object& ob = this->Objects[i];
    ob.Points = &X[this->Model.BodyOffset(o.Body)].x;
    ob.NumberOfPoints = this->Model.BodyNumberOfPoints(o.Body);
    ob.Tets = o.NearTets.data();
    ob.NumberOfTets = static_cast<std::int64_t>(o.NearTets.size() / 4);
    ob.Version = this->Version;
    ob.QueryMask = o.NearMask.data();
  }
  hss::collision::Object& tool = this->Objects[no];
  tool.Points = &this->ToolWorld[0].x;
  tool.NumberOfPoints = nu;
  tool.Tets = this->ToolTets.data();
  tool.NumberOfTets = static_cast<std::int64_t>(this->ToolTets.size() / 4);
  tool.Version = this->ToolPos == this->ToolPrev ? this->ToolVersion : ++this->ToolVersion;
  tool.QueryMask = this->ToolSurfaceMask.data();
  auto t0 = Clock::now();
  this->Stats.ExternalContacts = this->HasExternal;
  if (this->HasExternal)
  {
    // Contacts from elsewhere (checked by Step): only tool-organ pairs and
    // surface vertices, as the own detection queries them, in its order.
    this->Found.clear();
    for (const auto& c : this->External)
    {
      const bool organVertex = c.VertexObject < no && c.TetObject == no &&
        this->Organs[c.VertexObject].SurfaceMask[c.VertexId];
      const bool toolVertex =
        c.VertexObject == no && c.TetObject < no && this->ToolSurfaceMask[c.VertexId];
      if (organVertex || toolVertex)
        this->Found.push_back(c);
    }
    std::sort(this->Found.begin(), this->Found.end(),
      [](const hss::collision::Contact& a, const hss::collision::Contact& b)
      {
        return std::tie(a.VertexObject, a.VertexId, a.TetObject, a.TetId) <
          std::tie(b.VertexObject, b.VertexId, b.TetObject, b.TetId);
      });
    this->ClearExternalContacts();
  }
  else
  {
    const auto status = this->Detector->Detect(this->Objects, this->Found);
    if (!status.Ok)
    {
      this->Error = "collision detection: " + status.Message;
      this->Found.clear();
    }
  }
  auto t1 = Clock::now();
  this->Stats.DetectMs = Ms(t0, t1);
  // Hit flags (reset below through the lists): contacts come sorted by
  // object and vertex, so the lists are sorted and unique.
  this->OrganHitList.clear();
  this->ToolHitList.clear();
  for (const auto& c : this->Found)
  {
    if (c.VertexObject < no && c.TetObject == no)
    {
      const std::int64_t v = this->Model.BodyOffset(this->Organs[c.VertexObject].Body) + c.VertexId;
      if (invm[v] > 0 && !this->OrganHit[v])
      {
        this->OrganHit[v] = 1;
        this->OrganHitList.push_back(v);
      }
    }
    else if (c.VertexObject == no && c.TetObject < no && !this->ToolHit[c.VertexId])
    {
      this->ToolHit[c.VertexId] = 1;
      this->ToolHitList.push_back(c.VertexId);
    }
  }
  auto organContact = [&](std::int64_t v, bool requireHit)
  {
    const dvec3 now = X[v] - this->ToolPos;
    BacktrackResult r;
    if (this->S.Preprocessing)
      r = Backtrack(*this->ToolQuery, this->OrganFree[v], now, this->S.Backtrack);
    else
    {
      r.Hit = this->ToolQuery->Nearest(now, r.Face, r.Bary);
      if (r.Hit)
      {
        r.Normal = this->ToolQuery->Normal(r.Face);
        r.Point = this->ToolQuery->SurfacePoint(r.Face, r.Bary);
        r.Depth = glm::length(now - r.Point);
      }
    }
    if (!r.Hit || (requireHit && !r.Tunnelled && !this->ToolQuery->Inside(now)))
      return false;
    ContactPoint c;
    c.Kind = 0;
    c.Vertex = v;
    c.Ids[0] = v;
    c.W[0] = 1;
    c.Reference = r.Point + this->ToolPos;
    c.Direction = c.Normal = r.Normal;
    c.Depth = r.Depth;
    c.ErrorBound = r.ErrorBound;
    c.Tunnelled = r.Tunnelled;
    this->Contacts.push_back(c);
    return true;
  };
  for (std::int64_t v : this->OrganHitList)
    organContact(v, false);
  // Tunnelling of organ vertices through the tool (relative motion, tool
  // frame): only a vertex that moved by more than half a tool edge relative
  // to the tool, along a segment that meets the tool's swept box.
  if (this->S.Preprocessing)
  {
    // (The cut reserve is fixed: skipped; ApplyCut sets a new point's free
    // position.)
    const double reach2 = 0.25 * this->ToolEdge * this->ToolEdge;
    this->Model.ForLiveVertices(
      [&](size_t begin, size_t end)
      {
        for (auto v = static_cast<std::int64_t>(begin); v < static_cast<std::int64_t>(end); ++v)
        {
          if (this->OrganHit[v] || invm[v] == 0)
            continue;
          const dvec3 rel = X[v] - this->ToolPos;
          const dvec3 m = this->OrganFree[v] - rel;
          if (glm::dot(m, m) <= reach2)
            continue;
          const dvec3 a = this->OrganFree[v] + this->ToolPos, b = X[v];
          const dvec3 sl = glm::min(a, b), sh = glm::max(a, b);
          if (sl.x > hi.x || sh.x < lo.x || sl.y > hi.y || sh.y < lo.y || sl.z > hi.z ||
            sh.z < lo.z)
            continue;
          organContact(v, true);
        }
      });
  }
  auto toolContact = [&](std::int64_t u, bool tunnelOnly)
  {
    for (int i = 0; i < no; ++i)
    {
      const SurfaceQuery& q = *this->Organs[i].Query;
      BacktrackResult r;
      if (this->S.Preprocessing)
        r = Backtrack(q, this->ToolFree[u], this->ToolWorld[u], this->S.Backtrack);
      else if (q.Inside(this->ToolWorld[u]) && q.Nearest(this->ToolWorld[u], r.Face, r.Bary))
      {
        r.Hit = true;
        r.Normal = q.Normal(r.Face);
        r.Point = q.SurfacePoint(r.Face, r.Bary);
        r.Depth = glm::length(this->ToolWorld[u] - r.Point);
      }
      if (!r.Hit || r.Face < 0 || (tunnelOnly && !r.Tunnelled))
        continue;
      ContactPoint c;
      c.Kind = 1;
      c.Vertex = u;
      const auto& tri = q.Triangle(r.Face);
      bool movable = false;
      for (int k = 0; k < 3; ++k)
      {
        c.Ids[k] = tri[k];
        c.W[k] = r.Bary[k];
        movable = movable || invm[tri[k]] > 0;
      }
      if (!movable)
        continue;
      c.Reference = this->ToolWorld[u];
      c.Normal = r.Normal;
      c.Direction = -r.Normal;
      c.Depth = r.Depth;
      c.ErrorBound = r.ErrorBound;
      c.Tunnelled = r.Tunnelled;
      this->Contacts.push_back(c);
      return true;
    }
    return false;
  };
  // Tool vertices inside an organ, then those that moved by more than half
  // an organ edge (they may have tunnelled through a thin part).
  this->ToolCandidates.clear();
  for (std::int64_t u : this->ToolHitList)
    this->ToolCandidates.emplace_back(u, false);
  if (this->S.Preprocessing)
  {
    const double reach2 = 0.25 * this->OrganEdge * this->OrganEdge;
    for (std::int64_t u = 0; u < nu; ++u)
    {
      const dvec3 m = this->ToolWorld[u] - this->ToolFree[u];
      if (!this->ToolHit[u] && glm::dot(m, m) > reach2)
        this->ToolCandidates.emplace_back(u, true);
    }
  }
  if (!this->ToolCandidates.empty())
  {
    // The organs' surface queries, only in a step that needs them, over the
    // near-tool elements that meet the candidates' motion segments.
    dvec3 qlo(1e300), qhi(-1e300);
    for (const auto& cu : this->ToolCandidates)
    {
      qlo = glm::min(qlo, glm::min(this->ToolWorld[cu.first], this->ToolFree[cu.first]));
      qhi = glm::max(qhi, glm::max(this->ToolWorld[cu.first], this->ToolFree[cu.first]));
    }
    qlo -= dvec3(this->OrganEdge);
    qhi += dvec3(this->OrganEdge);
    for (Organ& o : this->Organs)
      o.Query->Build(X.data(), o.NearGlobalTets.data(),
        static_cast<std::int64_t>(o.NearGlobalTets.size() / 4), o.NearSurface, this->OrganEdge,
        &qlo, &qhi);
    for (const auto& cu : this->ToolCandidates)
      toolContact(cu.first, cu.second);
  }
  // Last collision-free positions: every vertex the detector did not find
  // inside (a tunnelled vertex is outside again: its contact lasts one step).
  this->Model.ForLiveVertices(
    [&](size_t begin, size_t end)
    {
      for (size_t v = begin; v < end; ++v)
        if (!this->OrganHit[v])
          this->OrganFree[v] = X[v] - this->ToolPos;
    });
  for (std::int64_t u = 0; u < nu; ++u)
    if (!this->ToolHit[u])
      this->ToolFree[u] = this->ToolWorld[u];
  for (std::int64_t v : this->OrganHitList)
    this->OrganHit[v] = 0;
  for (std::int64_t u : this->ToolHitList)
    this->ToolHit[u] = 0;
  double depth = 0;
  int tunnelled = 0;
  for (const ContactPoint& c : this->Contacts)
  {
    depth = std::max(depth, c.Depth);
    tunnelled += c.Tunnelled;
  }
  this->Stats.PenetrationBefore = depth;
  this->Stats.Tunnelled = tunnelled;
  this->Stats.Contacts = static_cast<int>(this->Contacts.size());
  this->Stats.PreprocessMs = Ms(t1, Clock::now());
}

double Simulation::NearMotion()
{
  if (this->NearMoved < 0)
  {
    // The cut reserve does not move (placeholders in no element).
    const auto& X = this->Model.Positions();
    double moved2 = 0;
    this->Model.ForLiveVertices(
      [&](size_t begin, size_t end)
      {
        for (size_t v = begin; v < end; ++v)
        {
          const dvec3 d = X[v] - this->NearX[v];
          moved2 = std::max(moved2, glm::dot(d, d));
        }
      });
    this->NearMoved = std::sqrt(moved2);
  }
  return this->NearMoved;
}

void Simulation::UpdateNearRegion(const glm::dvec3& lo, const glm::dvec3& hi)
{
  const auto& X = this->Model.Positions();
  this->Stats.NearRegionRebuilt = false;
  if (this->NearValid)
  {
    // An element outside the region at the last rebuild has moved by at
    // most `moved`: it cannot reach [lo, hi] while this holds.
    const dvec3 m(this->NearMotion());
    const dvec3 a = lo - m, b = hi + m;
    if (a.x >= this->NearLo.x && a.y >= this->NearLo.y && a.z >= this->NearLo.z &&
      b.x <= this->NearHi.x && b.y <= this->NearHi.y && b.z <= this->NearHi.z)
      return;
  }
  this->Stats.NearRegionRebuilt = true;
  const dvec3 margin(this->NearMargin);
  this->NearLo = lo - margin;
  this->NearHi = hi + margin;
  this->NearX = X;
  this->NearMoved = 0;
  this->NearValid = true;
  const dvec3 L = this->NearLo, H = this->NearHi;
  auto inside = [&](const dvec3& p)
  { return p.x >= L.x && p.x <= H.x && p.y >= L.y && p.y <= H.y && p.z >= L.z && p.z <= H.z; };
  auto meets = [&](const dvec3& a, const dvec3& b)
  { return a.x <= H.x && b.x >= L.x && a.y <= H.y && b.y >= L.y && a.z <= H.z && b.z >= L.z; };
  for (Organ& o : this->Organs)
  {
    const std::int64_t off = this->Model.BodyOffset(o.Body);
    const std::int64_t n = this->Model.BodyNumberOfPoints(o.Body);
    o.NearTets.clear();
    o.NearGlobalTets.clear();
    o.NearTetIds.clear();
    o.NearClustersValid = false;
    for (size_t t = 0; t + 3 < o.Tets.size(); t += 4)
    {
      dvec3 a = X[off + o.Tets[t]], b = a;
      for (int k = 1; k < 4; ++k)
      {
        a = glm::min(a, X[off + o.Tets[t + k]]);
        b = glm::max(b, X[off + o.Tets[t + k]]);
      }
      if (meets(a, b))
      {
        o.NearTetIds.push_back(static_cast<std::int64_t>(t / 4));
        for (int k = 0; k < 4; ++k)
        {
          o.NearTets.push_back(o.Tets[t + k]);
          o.NearGlobalTets.push_back(off + o.Tets[t + k]);
        }
      }
    }
    o.NearSurface.clear();
    for (const auto& tri : this->Model.BodySurface(o.Body))
    {
      const dvec3 a = glm::min(X[tri[0]], glm::min(X[tri[1]], X[tri[2]]));
      const dvec3 b = glm::max(X[tri[0]], glm::max(X[tri[1]], X[tri[2]]));
      if (meets(a, b))
        o.NearSurface.push_back(tri);
    }
    o.NearMask.resize(n);
    for (std::int64_t v = 0; v < n; ++v)
      o.NearMask[v] = o.SurfaceMask[v] && inside(X[off + v]);
  }
}

glm::dvec3 Simulation::SpringToolEnd(const Spring& s) const
{
  return s.Kind == 0 ? s.ToolLocal + this->ToolPos : this->ToolWorld[s.ToolVertex];
}

glm::dvec3 Simulation::SpringOrganEnd(const Spring& s) const
{
  if (this->S.Deformation != DeformationResponse::Spring)
    return s.Entry; // feedback only: the undeformed surface point where contact began
  dvec3 p(0.0);
  for (int k = 0; k < 4; ++k)
    if (s.Ids[k] >= 0)
      p += s.W[k] * this->Model.Positions()[s.Ids[k]];
  return p;
}

void Simulation::UpdateSprings()
{
  for (const ContactPoint& c : this->Contacts)
  {
    const auto key = std::make_pair(c.Kind, c.Vertex);
    if (this->Springs.count(key))
      continue;
    Spring s;
    s.Kind = c.Kind;
    std::copy(c.Ids, c.Ids + 4, s.Ids);
    std::copy(c.W, c.W + 4, s.W);
    s.ToolLocal = c.Reference - this->ToolPos;
    s.ToolVertex = c.Kind == 1 ? c.Vertex : -1;
    if (c.Kind == 1)
    {
      // The entry point on the organ surface, where the tool vertex crossed it.
      s.Entry = dvec3(0.0);
      for (int k = 0; k < 3; ++k)
        s.Entry += c.W[k] * this->Model.Positions()[c.Ids[k]];
    }
    else
    {
      s.Entry = this->Model.Positions()[c.Vertex];
    }
    s.Direction = c.Direction;
    this->Springs[key] = s;
  }
  // Release: the tool-side end is back on the outside of the organ-side end.
  for (auto it = this->Springs.begin(); it != this->Springs.end();)
  {
    const dvec3 d = this->SpringToolEnd(it->second) - this->SpringOrganEnd(it->second);
    if (!(glm::dot(it->second.Direction, d) > 0))
      it = this->Springs.erase(it);
    else
      ++it;
  }
}

double Simulation::Violation(const ContactPoint& c) const
{
  dvec3 p(0.0);
  for (int k = 0; k < 4; ++k)
    if (c.Ids[k] >= 0)
      p += c.W[k] * this->Model.Positions()[c.Ids[k]];
  // The tool does not move between preprocessing and the solve.
  const dvec3 ref = c.Kind == 0 ? c.Reference : this->ToolWorld[c.Vertex];
  return glm::dot(c.Direction, p - ref);
}

void Simulation::AddHeldContacts()
{
  // A contact that pushed in the last step stays a one-sided constraint
  // while its point is at the tool's surface: the solve left it there
  // (within the tolerance), so this step's detection, which looks for
  // points strictly inside, may not find it again. Left out, such a point
  // is free within the step: the organ pressed under the tool carries it
  // into the tool, and the next step finds it there and pushes it out with
  // the velocity of the whole correction, energy the tool never put in
  // (the contact set flickered between 7 and 2 contacts and the organ
  // gained 1.9 mJ over the tool's work at 1e4 Pa, 1 ms, implicit).
  const size_t detected = this->Contacts.size();
  const auto& X = this->Model.Positions();
  const double margin = 0.25 * std::min(this->ToolEdge, this->OrganEdge);
  for (const ContactPoint& h : this->Held)
  {
    ContactPoint* again = nullptr;
    for (size_t i = 0; i < detected; ++i)
      if (this->Contacts[i].Kind == h.Kind && this->Contacts[i].Vertex == h.Vertex)
        again = &this->Contacts[i];
    if (again && h.Kind == 0)
      continue; // the same material point, the new detection's tool point
    ContactPoint c = h;
    c.Tunnelled = false;
    c.ErrorBound = 0;
    if (c.Kind == 0)
    {
      std::int64_t face = -1;
      double bary[3];
      const dvec3 rel = X[c.Vertex] - this->ToolPos;
      if (!this->ToolQuery->Nearest(rel, face, bary) || face < 0)
        continue;
      c.Reference = this->ToolQuery->SurfacePoint(face, bary) + this->ToolPos;
      c.Direction = c.Normal = this->ToolQuery->Normal(face);
    }
    else
    {
      // The organ's material point stays the one the tool vertex met while
      // the vertex stays over it (within half an organ edge along the
      // surface). Detected again, a tool vertex over an organ edge entered
      // through one face or the other, step by step: the contact alternated
      // between the two material points and put in 6.6e-5 J over the tool's
      // work at 1e4 Pa under XPBD. (Measured there: the organ slides under
      // the held points by up to 1.6 mm, a quarter edge, while the tool
      // stands; letting go at a quarter edge put in 1.1e-6 J.)
      const dvec3 a = X[c.Ids[0]];
      const dvec3 n = glm::cross(X[c.Ids[1]] - a, X[c.Ids[2]] - a);
      const double l2 = glm::dot(n, n);
      if (!(l2 > 0))
        continue;
      dvec3 p(0.0);
      for (int k = 0; k < 3; ++k)
        p += c.W[k] * X[c.Ids[k]];
      const dvec3 unit = n / std::sqrt(l2);
      const dvec3 off = this->ToolWorld[c.Vertex] - p;
      if (glm::length(off - glm::dot(off, unit) * unit) > 0.5 * this->OrganEdge)
        continue; // the organ slid on under it: the detection's point holds
      c.Normal = unit;
      c.Direction = -c.Normal;
      c.Reference = this->ToolWorld[c.Vertex];
    }
    const double g = this->Violation(c);
    if (again)
    {
      std::copy(c.Ids, c.Ids + 4, again->Ids);
      std::copy(c.W, c.W + 4, again->W);
      again->Direction = c.Direction;
      again->Normal = c.Normal;
      continue;
    }
    if (!(g <= margin))
      continue; // it moved off the tool
    c.Depth = std::max(0.0, -g);
    this->Contacts.push_back(c);
  }
}

void Simulation::SolveContacts(double dt)
{
  auto& X = this->Model.Positions();
  auto& V = this->Model.Velocities();
  const auto& invm = this->Model.InverseMasses();
  std::vector<double>& lambda = this->Lambda;
  lambda.assign(this->Contacts.size(), 0.0);
  std::vector<dvec3>& moved = this->Moved; // zero outside the contact vertices
  moved.resize(X.size(), dvec3(0.0));
  // Projected Gauss-Seidel on the contacts' normal impulses (lambda >= 0),
  // until no contact is violated by more than the tolerance after a sweep.
  int it = 0;
  double worst = 0;
  while (it < this->S.ContactIterations)
  {
    ++it;
    for (size_t i = 0; i < this->Contacts.size(); ++i)
    {
      const ContactPoint& c = this->Contacts[i];
      double denom = 0;
      for (int k = 0; k < 4; ++k)
        if (c.Ids[k] >= 0)
          denom += c.W[k] * c.W[k] * invm[c.Ids[k]];
      if (!(denom > 0))
        continue;
      const double g = this->Violation(c);
      // A tunnelled contact (the tool passed through in one step) pushes its
      // material point by at most one organ edge per step instead of after
      // the tool: its violation is then reported, not hidden.
      const double cap = c.Tunnelled ? this->OrganEdge / denom : 1e300;
      const double next = std::min(cap, std::max(0.0, lambda[i] - g / denom));
      const double d = next - lambda[i];
      lambda[i] = next;
      for (int k = 0; k < 4; ++k)
        if (c.Ids[k] >= 0)
        {
          const dvec3 dx = (invm[c.Ids[k]] * c.W[k] * d) * c.Direction;
          X[c.Ids[k]] += dx;
          moved[c.Ids[k]] += dx;
        }
    }
    worst = 0;
    for (const ContactPoint& c : this->Contacts)
      worst = std::max(worst, -this->Violation(c));
    if (worst <= this->Tolerance)
      break;
  }
  this->Stats.ContactIterations = it;
  this->Stats.ContactResidual = worst;
  this->Stats.ContactConverged = worst <= this->Tolerance;
  this->Stats.ContactUnconverged = this->Stats.ContactConverged ? 0 : 1;
  for (std::int64_t i : this->ContactIds)
  {
    V[i] += moved[i] / dt;
    moved[i] = dvec3(0.0);
  }
}

bool Simulation::Step(double dt)
{
  const double sub = this->S.MaxSubstep;
  const int n = sub > 0 && dt > sub && std::isfinite(dt)
    ? static_cast<int>(std::min(1e6, std::ceil(dt / sub * (1 - 1e-12))))
    : 1;
  if (n <= 1)
    return this->StepOnce(dt, this->ToolTarget);
  if (this->HasExternal)
  {
    this->ClearExternalContacts();
    this->Error = "external contacts describe one state, but response.max_substep splits this "
                  "step into " +
      std::to_string(n);
    return false;
  }
  // n sub-steps of dt / n, the driven tool moving linearly to its target.
  const dvec3 from = this->ToolPos, to = this->ToolTarget;
  StepStatistics sum;
  bool ok = true;
  for (int i = 0; i < n && ok; ++i)
  {
    ok = this->StepOnce(dt / n, from + (to - from) * (static_cast<double>(i + 1) / n));
    const StepStatistics& st = this->Stats;
    sum.DetectMs += st.DetectMs;
    sum.PreprocessMs += st.PreprocessMs;
    sum.DeformMs += st.DeformMs;
    sum.FeedbackMs += st.FeedbackMs;
    sum.TotalMs += st.TotalMs;
    sum.CpuMs += st.CpuMs;
    sum.Contacts = st.Contacts;
    sum.Tunnelled += st.Tunnelled;
    sum.Springs = st.Springs;
    sum.ContactIterations = std::max(sum.ContactIterations, st.ContactIterations);
    sum.ContactResidual = std::max(sum.ContactResidual, st.ContactResidual);
    sum.ContactConverged = sum.ContactConverged && st.ContactConverged;
    sum.ContactUnconverged += st.ContactUnconverged;
    sum.NearRegionRebuilt = sum.NearRegionRebuilt || st.NearRegionRebuilt;
    sum.PenetrationBefore = std::max(sum.PenetrationBefore, st.PenetrationBefore);
    sum.PenetrationAfter = std::max(sum.PenetrationAfter, st.PenetrationAfter);
  }
  sum.Substeps = n;
  this->Stats = sum;
  this->ToolTarget = to;
  return ok;
}

bool Simulation::StepOnce(double dt, const glm::dvec3& target)
{
  if (!this->Initialized || !(dt > 0) || !std::isfinite(dt))
  {
    this->Error = !this->Initialized ? "Step() before Initialize()" : "dt must be finite and > 0";
    return false;
  }
  if (!this->StateFinite)
  {
    // A model that blew up (the explicit integrator beyond its limit) is not
    // advanced further: every query on non-finite points would be wasted.
    this->Error = "the model diverged earlier (not advanced further): Reset() it";
    this->Stats = StepStatistics();
    return false;
  }
  const auto t0 = Clock::now();
  const double cpu0 = ThreadCpuMs();
  this->Model.PrepareStep(); // the sweep's second thread wakes during the cut and the contacts
  const dvec3 next = this->S.ScriptedTool ? this->ToolStart +
      this->ToolDir * std::min(this->S.ToolSpeed * (this->Time + dt), this->S.ToolTravel)
                                          : target;
  if (this->HasExternal)
  {
    std::string why;
    if (!this->CheckExternalContacts(next, why))
    {
      // Refused before anything changed: the step did not happen.
      this->ClearExternalContacts();
      this->Error = why;
      return false;
    }
  }
  this->NearMoved = -1; // the positions moved since the last step
  this->Stats.CutMs = 0;
  this->Stats.CutTetsChanged = 0;
  this->CutResistance = dvec3(0.0);
  dvec3 blade[2]; // the blade as the instrument holds it (its roll), in the tool's frame
  this->CurrentBlade(blade);
  if (this->S.Cut.Enabled &&
    (next != this->ToolPos || blade[0] != this->BladeEnds[0] || blade[1] != this->BladeEnds[1]))
  {
    // The blade's sweep, before the step's state is saved.
    this->CutStep(this->ToolPos, next, blade);
  }
  this->BladeEnds[0] = blade[0];
  this->BladeEnds[1] = blade[1];
  // Restored if the step diverges (the cut reserve, which the step leaves
  // alone, is not copied).
  {
    const auto& X = this->Model.Positions();
    const auto& V = this->Model.Velocities();
    this->SafeX.resize(X.size());
    this->SafeV.resize(V.size());
    this->Model.ForLiveVertices(
      [&](size_t begin, size_t end)
      {
        std::copy(X.begin() + begin, X.begin() + end, this->SafeX.begin() + begin);
        std::copy(V.begin() + begin, V.begin() + end, this->SafeV.begin() + begin);
      });
  }
  const double workBefore = this->Work;
  this->Time += dt;
  this->ToolPrev = this->ToolPos;
  this->ToolPrevWorld = this->ToolWorld;
  this->ToolPos = next;
  for (size_t i = 0; i < this->ToolWorld.size(); ++i)
    this->ToolWorld[i] = this->ToolLocal[i] + this->ToolPos;

  this->Preprocess();
  const bool contactSolve = this->S.Deformation == DeformationResponse::Contact;
  if (contactSolve)
  {
    // The contacts that pushed in the last step and are still at the tool's
    // surface are contacts of this one too: for the solve, the feedback, the
    // springs and what the step reports.
    if (this->Stats.CutTetsChanged > 0)
      this->Held.clear(); // a cut renumbers surfaces: no contact is carried over it
    this->AddHeldContacts();
    double depth = 0;
    for (const ContactPoint& c : this->Contacts)
      depth = std::max(depth, c.Depth);
    this->Stats.PenetrationBefore = depth;
    this->Stats.Contacts = static_cast<int>(this->Contacts.size());
  }
  else
    this->Held.clear();
  const auto t1 = Clock::now();
  const bool springs = this->S.Deformation == DeformationResponse::Spring ||
    this->S.Feedback == FeedbackResponse::Spring;
  if (springs)
    this->UpdateSprings();
  else
    this->Springs.clear();
  // The model vertices the contacts act on (sorted, unique).
  this->ContactIds.clear();
  for (const ContactPoint& c : this->Contacts)
    for (int k = 0; k < 4; ++k)
      if (c.Ids[k] >= 0 && c.W[k] != 0)
        this->ContactIds.push_back(c.Ids[k]);
  std::sort(this->ContactIds.begin(), this->ContactIds.end());
  this->ContactIds.erase(
    std::unique(this->ContactIds.begin(), this->ContactIds.end()), this->ContactIds.end());
  // Deformation response as anchors of the model: springs (penalty, spring)
  // or constraints (contact).
  std::vector<hss::deform::Anchor>& anchors = this->StepAnchors;
  anchors.clear();
  // The contacts as rigid one-sided constraints of the model's solve, so
  // that the organ around each contact follows it within the step (XPBD and
  // backward Euler; Verlet has none: the projection below does it all).
  // Projected after the solve instead, against neighbours that did not
  // follow, a contact vertex strained its elements by up to a whole cell
  // per step on stiff tissue (5.5 mm at 1e7 Pa, 1 ms: the free solve lets
  // the organ spring back under the tool), 25 J put in and taken out each
  // step. The projection below takes what is left (the solve's tolerance).
  const bool contactAnchors =
    contactSolve && this->S.Integrator.Method != hss::deform::Integrator::Verlet;
  this->SolveAnchor.assign(this->Contacts.size(), -1);
  if (contactAnchors)
    for (size_t i = 0; i < this->Contacts.size(); ++i)
    {
      const ContactPoint& c = this->Contacts[i];
      if (c.Tunnelled)
        continue; // the projection moves it by at most an organ edge a step
      this->SolveAnchor[i] = static_cast<int>(anchors.size());
      hss::deform::Anchor a;
      std::copy(c.Ids, c.Ids + 4, a.Vertex);
      std::copy(c.W, c.W + 4, a.Weight);
      a.Type = hss::deform::Anchor::Contact;
      a.Direction = c.Direction;
      a.Target = c.Kind == 0 ? c.Reference : this->ToolWorld[c.Vertex];
      anchors.push_back(a);
    }
  if (this->S.Deformation == DeformationResponse::Penalty)
  {
    for (const ContactPoint& c : this->Contacts)
    {
      hss::deform::Anchor a;
      std::copy(c.Ids, c.Ids + 4, a.Vertex);
      std::copy(c.W, c.W + 4, a.Weight);
      a.Type = hss::deform::Anchor::Normal;
      a.Direction = c.Direction;
      a.Target = c.Reference;
      a.Stiffness = this->S.PenaltyStiffness;
      a.Damping = this->S.PenaltyDamping;
      anchors.push_back(a);
    }
  }
  else if (this->S.Deformation == DeformationResponse::Spring)
  {
    for (const auto& kv : this->Springs)
    {
      hss::deform::Anchor a;
      std::copy(kv.second.Ids, kv.second.Ids + 4, a.Vertex);
      std::copy(kv.second.W, kv.second.W + 4, a.Weight);
      a.Type = hss::deform::Anchor::ZeroLength;
      a.Target = this->SpringToolEnd(kv.second);
      a.Stiffness = this->S.SpringStiffness;
      anchors.push_back(a);
    }
  }
  this->AddGraspAnchors(anchors); // the grasper's hold (hssSimulationInstrument.cxx)
  this->Model.SetAnchors(anchors);
  // Work done on the organs by the tool (for the energy bound): anchors'
  // force times the motion of their material points, and the energy the
  // contact projection adds.
  auto anchorPoint = [&](const hss::deform::Anchor& a)
  {
    dvec3 p(0.0);
    for (int k = 0; k < 4; ++k)
      if (a.Vertex[k] >= 0)
        p += a.Weight[k] * this->Model.Positions()[a.Vertex[k]];
    return p;
  };
  this->AnchorBefore.resize(anchors.size());
  this->AnchorForceBefore.resize(anchors.size());
  for (size_t i = 0; i < anchors.size(); ++i)
  {
    this->AnchorBefore[i] = anchorPoint(anchors[i]);
    this->AnchorForceBefore[i] = this->Model.AnchorForce(anchors[i]);
  }
  this->Model.Step(dt);
  // Contact forces on the organ vertices: the anchors' applied forces, or the
  // contact solve's impulses (below), spread by the material-point weights.
  for (std::int64_t v : this->ForceTouched)
    this->ContactForce[v] = dvec3(0.0);
  this->ForceTouched.clear();
  auto addForce = [&](std::int64_t v, const dvec3& f)
  {
    if (this->ContactForce[v] == dvec3(0.0))
      this->ForceTouched.push_back(v);
    this->ContactForce[v] += f;
  };
  for (size_t i = 0; i < anchors.size(); ++i)
  {
    const dvec3 motion = anchorPoint(anchors[i]) - this->AnchorBefore[i];
    const dvec3 fa = this->Model.AnchorForce(anchors[i]);
    dvec3 applied = this->Model.AnchorAppliedForce(i, dt);
    if (anchors[i].Type == hss::deform::Anchor::Normal && anchors[i].Damping > 0 &&
      this->S.Integrator.Method != hss::deform::Integrator::XPBD)
    {
      // A penalty anchor's damping acts on the organ point's own velocity, a
      // dashpot to the world, not to the tool (TetModel::Anchor): the tool
      // pushes with the spring alone (XPBD's impulse is already the
      // spring's; its damping is a velocity update after the solve).
      hss::deform::Anchor spring = anchors[i];
      spring.Damping = 0;
      applied = this->Model.AnchorForce(spring);
    }
    this->Work += std::max(
      { std::fabs(glm::dot(fa, motion)), std::fabs(glm::dot(this->AnchorForceBefore[i], motion)),
        std::fabs(glm::dot(applied, motion)) });
    for (int k = 0; k < 4; ++k)
      if (anchors[i].Vertex[k] >= 0 && anchors[i].Weight[k] != 0)
        addForce(anchors[i].Vertex[k], anchors[i].Weight[k] * applied);
  }
  if (contactSolve && !this->Contacts.empty())
  {
    // The projection: what the model's solve left of the contacts (its
    // tolerance; all of them under Verlet, and tunnelled ones). Only the
    // contact vertices move: the energy change is that of their
    // neighbourhood. The force the tool exerts on a vertex it moves by dx is
    // the force that holds the vertex where it ends: the impulse m dx / dt
    // over the step, m dx / dt^2, plus the change of the vertex's elastic
    // force, which the move strains against its neighbours (on stiff tissue
    // by far the larger part: the impulse alone reported 1.7 mJ of the
    // tool's work at 1e7 Pa where the organ gained 24 J).
    const double e0 = this->Model.LocalEnergy(this->ContactIds.data(), this->ContactIds.size());
    const size_t nc = this->ContactIds.size();
    this->Model.ComputeElasticForcesAt(this->ContactIds.data(), nc, this->ElasticBefore);
    this->ContactX.resize(nc);
    for (size_t j = 0; j < nc; ++j)
      this->ContactX[j] = this->Model.Positions()[this->ContactIds[j]];
    this->SolveContacts(dt);
    this->Model.ComputeElasticForcesAt(this->ContactIds.data(), nc, this->Elastic);
    const auto& masses = this->Model.Masses();
    for (size_t j = 0; j < nc; ++j)
    {
      const std::int64_t v = this->ContactIds[j];
      const dvec3 d = this->Model.Positions()[v] - this->ContactX[j];
      if (d != dvec3(0.0))
        addForce(v, masses[v] * d / (dt * dt) + this->ElasticBefore[j] - this->Elastic[j]);
    }
    this->Work +=
      std::max(0.0, this->Model.LocalEnergy(this->ContactIds.data(), this->ContactIds.size()) - e0);
    // The contacts that pushed (in the solve or the projection) hold on.
    this->Held.clear();
    for (size_t i = 0; i < this->Contacts.size(); ++i)
      if (this->Lambda[i] > 0 ||
        (this->SolveAnchor[i] >= 0 &&
          this->Model.AnchorAppliedForce(this->SolveAnchor[i], dt) != dvec3(0.0)))
        this->Held.push_back(this->Contacts[i]);
  }
  else
  {
    this->Held.clear();
    this->Stats.ContactIterations = 0;
    this->Stats.ContactResidual = 0;
    this->Stats.ContactConverged = true;
    this->Stats.ContactUnconverged = 0;
  }
  // A vertex the response moved out (an organ vertex out of the tool, an
  // organ surface past a tool vertex) is collision-free again: its next
  // backtracking starts here, not at its old entry.
  if (this->S.Preprocessing)
    for (const ContactPoint& c : this->Contacts)
      if (c.Kind == 0)
      {
        const dvec3 rel = this->Model.Positions()[c.Vertex] - this->ToolPos;
        if (!this->ToolQuery->Inside(rel))
          this->OrganFree[c.Vertex] = rel;
      }
      else
      {
        bool inside = false;
        for (const Organ& o : this->Organs)
          inside = inside || o.Query->Inside(this->ToolWorld[c.Vertex]);
        if (!inside)
          this->ToolFree[c.Vertex] = this->ToolWorld[c.Vertex];
      }
  const auto t2 = Clock::now();
  // Feedback force on the tool.
  dvec3 f(0.0);
  double stiffness = 0;
  dvec3 normal(0.0);
  switch (this->S.Feedback)
  {
    case FeedbackResponse::Penalty:
      for (const ContactPoint& c : this->Contacts)
      {
        const double g = this->Violation(c);
        const double depth = std::max(c.Depth, std::max(0.0, -g));
        f -= this->S.PenaltyStiffness * depth * c.Direction;
        stiffness += this->S.PenaltyStiffness;
        normal -= c.Direction;
      }
      break;
    case FeedbackResponse::Deformable:
    {
      // The internal elastic forces of the mass points in the contact area.
      this->Model.ComputeElasticForcesAt(
        this->ContactIds.data(), this->ContactIds.size(), this->Elastic);
      for (const dvec3& e : this->Elastic)
        f += e;
      for (const ContactPoint& c : this->Contacts)
        normal -= c.Direction;
      stiffness = this->Contacts.empty() ? 0 : this->S.PenaltyStiffness;
      break;
    }
    case FeedbackResponse::Spring:
      for (const auto& kv : this->Springs)
      {
        f += this->S.SpringStiffness *
          (this->SpringOrganEnd(kv.second) - this->SpringToolEnd(kv.second));
        stiffness += this->S.SpringStiffness;
        normal -= kv.second.Direction;
      }
      break;
  }
  f += this->CutResistance;
  this->Stats.CutForce = glm::length(this->CutResistance);
  this->Stats.Springs = static_cast<int>(this->Springs.size());
  double worst = 0;
  for (const ContactPoint& c : this->Contacts)
    worst = std::max(worst, -this->Violation(c));
  this->Stats.PenetrationAfter = worst;
  for (int i = 0; i < 3; ++i)
    this->Feedback[i] = std::isfinite(f[i]) ? f[i] : 0.0;
  if (!std::isfinite(f.x) || !std::isfinite(f.y) || !std::isfinite(f.z))
    this->Error = "feedback force not finite: set to zero";
  if (this->S.Device == "none")
    this->Device[0] = this->Device[1] = this->Device[2] = 0;
  else if (MapForce(this->S.ForceMap, this->Feedback, this->Device) != MapStatus::Ok)
    this->Error = "force filter: bad settings or NaN";
  const auto t3 = Clock::now();
  this->Local.Time = this->Time;
  for (int i = 0; i < 3; ++i)
  {
    this->Local.ToolPosition[i] = this->ToolPos[i];
    this->Local.Force[i] = this->Feedback[i];
  }
  const double nl = glm::length(normal);
  for (int i = 0; i < 3; ++i)
    this->Local.Normal[i] = nl > 0 ? normal[i] / nl : 0.0;
  this->Local.Stiffness = stiffness;
  this->Local.Contacts = static_cast<int>(this->Contacts.size());
  this->Stats.DeformMs = Ms(t1, t2);
  this->Stats.FeedbackMs = Ms(t2, t3);
  this->Stats.TotalMs = Ms(t0, t3);
  // Divergence (only the explicit integrator beyond its stability limit gets
  // there): a position or velocity not finite, a vertex beyond 100 scene
  // sizes from rest, or kinetic energy above ten times the initial energy
  // plus the work done on the organs (energy nobody put in: stable
  // integrators stay below 1x, see the sweep in Testing/Response). It is
  // contained: the state goes back to that of the start of this step, the
  // forces to zero, and the model is not advanced further.
  {
    auto& X = this->Model.Positions();
    auto& V = this->Model.Velocities();
    const auto& X0 = this->Model.RestPositions();
    const double limit2 = 1e4 * this->SceneSize * this->SceneSize;
    // One pass without an exit (it vectorises): a NaN fails both tests.
    bool ok = true;
    this->Model.ForLiveVertices(
      [&](size_t begin, size_t end)
      {
        bool all = true;
        for (size_t i = begin; i < end; ++i)
        {
          const dvec3 d = X[i] - X0[i];
          const double s = V[i].x + V[i].y + V[i].z;
          all &= (glm::dot(d, d) <= limit2) & (s - s == 0.0);
        }
        ok = ok && all;
      });
    // (above a rounding floor: all mass moving at 1e-6 scene sizes per second)
    const double floor = 0.5 * this->TotalMass * 1e-12 * this->SceneSize * this->SceneSize;
    ok = ok && !(this->Model.KineticEnergy() > 10 * (this->InitialEnergy + this->Work) + floor);
    if (!ok)
    {
      this->Error =
        "the model diverged (not finite, beyond 100 scene sizes or kinetic energy above "
        "10x the energy put in): restored the state before the step, stopped";
      this->Model.ForLiveVertices(
        [&](size_t begin, size_t end)
        {
          std::copy(this->SafeX.begin() + begin, this->SafeX.begin() + end, X.begin() + begin);
          std::copy(this->SafeV.begin() + begin, this->SafeV.begin() + end, V.begin() + begin);
        });
      this->Work = workBefore;
      for (std::int64_t v : this->ForceTouched)
        this->ContactForce[v] = dvec3(0.0);
      this->ForceTouched.clear();
      for (int i = 0; i < 3; ++i)
        this->Feedback[i] = this->Device[i] = this->Local.Force[i] = 0;
      this->Local.Stiffness = 0;
    }
    this->StateFinite = ok;
  }
  this->Stats.CpuMs = ThreadCpuMs() - cpu0;
  return this->StateFinite;
}

void Simulation::Reset()
{
  if (this->CutHappened)
    this->UndoCuts();
  for (std::int64_t v : this->ForceTouched)
    this->ContactForce[v] = dvec3(0.0);
  this->ForceTouched.clear();
  this->StateFinite = true;
  this->NearValid = false;
  this->ClearExternalContacts();
  this->Held.clear();
  this->Model.ResetToRest();
  this->Model.SetAnchors({});
  this->Time = 0;
  this->Work = 0;
  this->Springs.clear();
  this->Contacts.clear();
  this->ToolPos = this->ToolPrev = this->ToolStart;
  this->InstrumentDof = this->InstrumentStartDof;
  if (this->PortInUse)
    this->PlaceInstrument(this->InstrumentStartDof);
  this->CurrentBlade(this->BladeEnds);
  this->Grasped.clear();
  this->GraspClosed = false;
  for (size_t i = 0; i < this->ToolWorld.size(); ++i)
    this->ToolWorld[i] = this->ToolLocal[i] + this->ToolPos;
  this->ToolPrevWorld = this->ToolFree = this->ToolWorld;
  for (size_t i = 0; i < this->OrganFree.size(); ++i)
    this->OrganFree[i] = this->Model.Positions()[i] - this->ToolPos;
  this->Feedback[0] = this->Feedback[1] = this->Feedback[2] = 0;
  this->Device[0] = this->Device[1] = this->Device[2] = 0;
}

int Simulation::GetNumberOfOrgans() const
{
  return static_cast<int>(this->Organs.size());
}
const std::string& Simulation::GetOrganName(int i) const
{
  return this->Organs[i].Name;
}
const double* Simulation::GetOrganPoints(int i) const
{
  return &this->Model.Positions()[this->Model.BodyOffset(this->Organs[i].Body)].x;
}
std::int64_t Simulation::GetOrganNumberOfPoints(int i) const
{
  return this->Model.BodyNumberOfPoints(this->Organs[i].Body);
}
const std::vector<std::int64_t>& Simulation::GetOrganTets(int i) const
{
  return this->Organs[i].Tets;
}
const std::vector<std::array<std::int64_t, 3>>& Simulation::GetOrganSurface(int i) const
{
  return this->Model.BodySurface(this->Organs[i].Body);
}
std::int64_t Simulation::GetOrganOffset(int i) const
{
  return this->Model.BodyOffset(this->Organs[i].Body);
}
void Simulation::GetToolPosition(double p[3]) const
{
  for (int i = 0; i < 3; ++i)
    p[i] = this->ToolPos[i];
}
void Simulation::GetFeedbackForce(double f[3]) const
{
  std::copy(this->Feedback, this->Feedback + 3, f);
}
void Simulation::GetDeviceForce(double f[3]) const
{
  std::copy(this->Device, this->Device + 3, f);
}
double Simulation::GetEnergy() const
{
  const double force =
    this->S.Integrator.Method == hss::deform::Integrator::XPBD ? this->Model.ForceEnergy() : -1.0;
  return force >= 0 ? force + this->Model.KineticEnergy() : this->GetNominalEnergy();
}
double Simulation::GetNominalEnergy() const
{
  return this->Model.PotentialEnergy() + this->Model.KineticEnergy();
}

double Simulation::GetMaxDisplacement() const
{
  return this->Model.MaxDisplacement();
}
bool Simulation::IsFinite() const
{
  if (!this->Model.IsFinite())
    return false;
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(this->Feedback[i]) || !std::isfinite(this->Device[i]))
      return false;
  return std::isfinite(this->GetEnergy());
}
} // namespace hss::response
