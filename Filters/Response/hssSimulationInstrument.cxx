// The instrument through its port (ports.*, instrument.* keys, hssSimulation.h)
// and the task keys (task.*, read by the app's scoring):
// the scene names the ports on the abdominal wall and the one the instrument
// uses; the instrument's DOF (hssPort.h) put the tool, whose mesh centre is
// the instrument's tip, at the tip of the shaft through that port. The tool
// starts where its mesh is: the start DOF are those of a shaft from the port
// to the tool's centre.
#include "hssSimulation.h"
#include "hssSimulationKeys.h"

#include "hssParse.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

namespace hss::response
{
using glm::dvec3;

namespace
{
/// ports.NAME.FIELD: NAME (letters, digits, _ and -) and FIELD; false otherwise.
bool PortKey(const std::string& key, std::string& name, std::string& field)
{
  const std::string prefix = "ports.";
  if (key.compare(0, prefix.size(), prefix) != 0)
    return false;
  const size_t dot = key.find('.', prefix.size());
  if (dot == std::string::npos || dot == prefix.size())
    return false;
  name = key.substr(prefix.size(), dot - prefix.size());
  field = key.substr(dot + 1);
  for (char c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-')
      return false;
  return field == "position" || field == "axis";
}

PortSettings& PortNamed(InstrumentSettings& s, const std::string& name)
{
  for (PortSettings& p : s.Ports)
    if (p.Name == name)
      return p;
  s.Ports.emplace_back();
  s.Ports.back().Name = name;
  return s.Ports.back();
}
} // namespace

bool IsInstrumentKey(const std::string& key)
{
  std::string name, field;
  return PortKey(key, name, field) || key == "instrument.port" || key == "instrument.length" ||
    key == "instrument.max_angle" || key == "instrument.wall_stiffness" ||
    key == "instrument.max_force" || key == "task.type" || key == "task.tumour" ||
    key == "task.healthy_force_limit" || key == "task.lift" || key == "instrument.grasp_radius" ||
    key == "instrument.grasp_stiffness" || key == "instrument.grasp_force" ||
    key == "instrument.kind" || key == "scope.port" || key == "scope.insertion" ||
    key == "scope.angle" || key == "scope.view_angle";
}

bool IsInstrumentList(const std::string& key)
{
  std::string name, field;
  return PortKey(key, name, field);
}

bool SetInstrumentKey(
  SimulationSettings& s, const std::string& key, const std::string& value, std::string& why)
{
  InstrumentSettings& in = s.Instrument;
  std::string name, field;
  double d = 0;
  if (PortKey(key, name, field))
  {
    double v[3];
    if (!NumberList(value, 3, v))
    {
      why = "expected three finite numbers x,y,z (m)";
      return false;
    }
    PortSettings& p = PortNamed(in, name);
    if (field == "position")
    {
      std::copy(v, v + 3, p.Position);
      p.HasPosition = true;
    }
    else
    {
      if (v[0] == 0 && v[1] == 0 && v[2] == 0)
      {
        why = "expected a non-zero axis x,y,z (into the body)";
        return false;
      }
      std::copy(v, v + 3, p.Axis);
    }
    return true;
  }
  if (key == "task.type")
  {
    std::string l;
    for (char c : value)
      l += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (l != "free" && l != "palpation" && l != "excision" && l != "figure7")
    {
      why = "expected free, palpation, excision or figure7";
      return false;
    }
    s.Task.Type = l;
    return true;
  }
  if (key == "instrument.kind")
  {
    if (value != "probe" && value != "scalpel" && value != "grasper")
    {
      why = "expected probe, scalpel or grasper";
      return false;
    }
    s.Instrument.Kind = value;
    return true;
  }
  if (key == "scope.port")
  {
    std::string l;
    for (char c : value)
      l += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    s.Scope.Port = l == "none" ? std::string() : l;
    return true;
  }
  if (key == "task.tumour")
  {
    s.Task.Tumour = value;
    return true;
  }
  if (key == "instrument.port")
  {
    std::string l;
    for (char c : value)
      l += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    in.Port = l == "none" ? std::string() : l;
    return true;
  }
  if (!hss::ParseFiniteNumber(value, d))
  {
    why = "expected a finite number";
    return false;
  }
  if (key == "task.healthy_force_limit" || key == "task.lift")
  {
    if (!(d > 0))
    {
      why = "expected a finite number > 0";
      return false;
    }
    (key == "task.lift" ? s.Task.LiftDistance : s.Task.HealthyForceLimit) = d;
  }
  else if (key == "instrument.grasp_radius" || key == "instrument.grasp_stiffness" ||
    key == "instrument.grasp_force")
  {
    if (!(d > 0))
    {
      why = "expected a finite number > 0";
      return false;
    }
    (key == "instrument.grasp_radius"         ? in.GraspRadius
        : key == "instrument.grasp_stiffness" ? in.GraspStiffness
                                              : in.GraspForce) = d;
  }
  else if (key == "scope.insertion")
  {
    if (!(d > 0))
    {
      why = "expected a finite number > 0 (m)";
      return false;
    }
    s.Scope.Insertion = d;
  }
  else if (key == "scope.angle")
  {
    if (d != 0 && d != 30)
    {
      why = "expected 0 or 30 (degrees)";
      return false;
    }
    s.Scope.Angle = d;
  }
  else if (key == "scope.view_angle")
  {
    if (!(d >= 5 && d <= 120))
    {
      why = "expected a field of view in [5, 120] degrees";
      return false;
    }
    s.Scope.ViewAngle = d;
  }
  else if (key == "instrument.length")
  {
    if (!(d > 0))
    {
      why = "expected a finite number > 0 (m)";
      return false;
    }
    in.Limits.Length = d;
  }
  else if (key == "instrument.max_angle")
  {
    if (!(d > 0 && d <= 1.5))
    {
      why = "expected an angle in (0, 1.5] rad";
      return false;
    }
    in.Limits.MaxAngle = d;
  }
  else if (key == "instrument.wall_stiffness" || key == "instrument.max_force")
  {
    if (!(d >= 0))
    {
      why = "expected a finite number >= 0";
      return false;
    }
    (key == "instrument.max_force" ? in.Limits.MaxForce : in.Limits.WallStiffness) = d;
  }
  return true;
}

bool Simulation::InitializeInstrument(std::string& error)
{
  const InstrumentSettings& in = this->S.Instrument;
  if (!this->S.Scope.Port.empty())
  {
    bool found = false;
    for (const PortSettings& p : in.Ports)
      found = found || (p.Name == this->S.Scope.Port && p.HasPosition);
    if (!found)
    {
      error = "scope.port names '" + this->S.Scope.Port +
        "', which is not a port of the scene (give ports." + this->S.Scope.Port + ".position)";
      return false;
    }
  }
  this->CutWanted = this->S.Cut.Enabled;
  this->SetInstrumentKind(in.Kind.empty() ? (this->CutWanted ? "scalpel" : "probe") : in.Kind);
  this->PortInUse = false;
  this->InstrumentDof = this->InstrumentStartDof = hss::port::Dof{};
  if (in.Port.empty())
  {
    return true;
  }
  const PortSettings* port = nullptr;
  for (const PortSettings& p : in.Ports)
    if (p.Name == in.Port)
      port = &p;
  if (!port)
  {
    error = "instrument.port names '" + in.Port +
      "', which is not a port of the scene (give ports." + in.Port + ".position)";
    return false;
  }
  if (!port->HasPosition)
  {
    error = "port '" + in.Port + "' has no position (ports." + in.Port + ".position: x,y,z in m)";
    return false;
  }
  this->InstrumentPort.Position = dvec3(port->Position[0], port->Position[1], port->Position[2]);
  this->InstrumentPort.Axis = dvec3(port->Axis[0], port->Axis[1], port->Axis[2]);
  const hss::port::Limits& l = in.Limits;
  const dvec3 w = this->ToolStart - this->InstrumentPort.Position;
  const double insertion = glm::length(w);
  std::ostringstream where;
  where << "the tool's start (" << this->ToolStart.x << ", " << this->ToolStart.y << ", "
        << this->ToolStart.z << ") m";
  if (!(glm::dot(w, this->InstrumentPort.Axis) > 0))
  {
    error = where.str() + " is not inside the wall of port '" + in.Port +
      "' (on the side its axis points to)";
    return false;
  }
  if (insertion > l.Length - l.MinHandle)
  {
    error = where.str() + " is " + std::to_string(insertion) + " m from port '" + in.Port +
      "': more than instrument.length less the handle's " + std::to_string(l.MinHandle) + " m";
    return false;
  }
  this->InstrumentStartDof = hss::port::FromDirection(this->InstrumentPort, w, insertion, 0, 0, l);
  const dvec3 tip = this->PlaceInstrument(this->InstrumentStartDof).Tip;
  if (glm::length(tip - this->ToolStart) > 1e-9 * std::max(1.0, insertion))
  {
    error =
      where.str() + " is more than instrument.max_angle off the axis of port '" + in.Port + "'";
    return false;
  }
  this->PortInUse = true;
  return true;
}

hss::port::Pose Simulation::PlaceInstrument(const hss::port::Dof& d)
{
  this->InstrumentDof = hss::port::Clamp(d, this->S.Instrument.Limits);
  const hss::port::Pose pose =
    hss::port::InstrumentPose(this->InstrumentPort, this->InstrumentDof, this->S.Instrument.Limits);
  this->InstrumentShaft = pose.Shaft;
  return pose;
}

void Simulation::SetInstrument(const hss::port::Dof& d)
{
  if (!this->PortInUse)
  {
    return;
  }
  const dvec3 tip = this->PlaceInstrument(d).Tip;
  const double p[3] = { tip.x, tip.y, tip.z };
  this->SetToolTarget(p);
}
bool Simulation::SetInstrumentKind(const std::string& kind)
{
  if (kind != "probe" && kind != "scalpel" && kind != "grasper")
  {
    return false;
  }
  this->InstrumentKind = kind;
  // Only the scalpel cuts (in a scene that cuts); only the grasper holds.
  this->S.Cut.Enabled = this->CutWanted && kind == "scalpel";
  if (kind != "grasper")
  {
    this->SetGrasp(false);
  }
  return true;
}

int Simulation::SetGrasp(bool closed)
{
  if (!closed || this->InstrumentKind != "grasper")
  {
    this->Grasped.clear();
    this->GraspClosed = false;
    return 0;
  }
  if (this->GraspClosed)
  {
    return static_cast<int>(this->Grasped.size());
  }
  this->GraspClosed = true;
  this->Grasped.clear();
  double radius = 0;
  for (const dvec3& p : this->ToolLocal)
    radius = std::max(radius, glm::length(p));
  const double reach = radius + this->S.Instrument.GraspRadius;
  const auto& X = this->Model.Positions();
  for (const Organ& o : this->Organs)
  {
    const std::int64_t off = this->Model.BodyOffset(o.Body);
    const std::int64_t n = this->Model.BodyNumberOfPoints(o.Body);
    for (std::int64_t v = 0; v < n; ++v)
    {
      const dvec3 d = X[off + v] - this->ToolPos;
      if (glm::dot(d, d) <= reach * reach)
        this->Grasped.push_back({ off + v, d });
    }
  }
  return static_cast<int>(this->Grasped.size());
}

void Simulation::AddGraspAnchors(std::vector<hss::deform::Anchor>& anchors)
{
  if (this->Grasped.empty())
  {
    return;
  }
  // Each held point gets its share of the grasp force; one pulled further
  // slips out of the jaws.
  const InstrumentSettings& in = this->S.Instrument;
  const double share = in.GraspForce / static_cast<double>(this->Grasped.size());
  const auto& X = this->Model.Positions();
  size_t kept = 0;
  for (const Grasp& g : this->Grasped)
  {
    const dvec3 target = this->ToolPos + g.Offset;
    if (in.GraspStiffness * glm::length(X[g.Vertex] - target) > share)
    {
      continue;
    }
    this->Grasped[kept++] = g;
    hss::deform::Anchor a;
    a.Vertex[0] = g.Vertex;
    a.Weight[0] = 1;
    a.Type = hss::deform::Anchor::ZeroLength;
    a.Target = target;
    a.Stiffness = in.GraspStiffness;
    anchors.push_back(a);
  }
  this->Grasped.resize(kept);
}
} // namespace hss::response
