#include "hssPort.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hss::port
{
using glm::dvec3;

namespace
{
bool Finite(const dvec3& v)
{
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

/// Unit vector along v, or `fallback` for a zero or non-finite v.
dvec3 Unit(const dvec3& v, const dvec3& fallback)
{
  if (!Finite(v))
  {
    return fallback;
  }
  // Scale first so that huge or tiny components neither overflow nor vanish.
  const double m = std::max({ std::abs(v.x), std::abs(v.y), std::abs(v.z) });
  if (!(m > 0))
  {
    return fallback;
  }
  const dvec3 s = v / m;
  return s / std::sqrt(glm::dot(s, s));
}

double Finite0(double x)
{
  return std::isfinite(x) ? x : 0.0;
}

/// |v| without overflow or underflow in the squares (inf for non-finite v).
double Length(const dvec3& v)
{
  const double m = std::max({ std::abs(v.x), std::abs(v.y), std::abs(v.z) });
  if (!(m > 0) || !std::isfinite(m))
  {
    return m > 0 ? std::numeric_limits<double>::infinity() : 0.0;
  }
  const dvec3 s = v / m;
  return m * std::sqrt(glm::dot(s, s));
}
} // namespace

void PortFrame(const Port& p, dvec3& u, dvec3& v, dvec3& a)
{
  a = Unit(p.Axis, dvec3(0, 0, -1));
  // The world axis least aligned with A, made perpendicular to it.
  const dvec3 abs(std::abs(a.x), std::abs(a.y), std::abs(a.z));
  const dvec3 helper = abs.x <= abs.y && abs.x <= abs.z ? dvec3(1, 0, 0)
    : abs.y <= abs.z                                    ? dvec3(0, 1, 0)
                                                        : dvec3(0, 0, 1);
  u = glm::normalize(helper - glm::dot(helper, a) * a);
  v = glm::cross(a, u);
}

Dof Clamp(const Dof& d, const Limits& l)
{
  Dof c;
  const double maxAngle = std::clamp(Finite0(l.MaxAngle), 0.0, 1.5);
  const double length = std::max(0.0, Finite0(l.Length));
  const double minHandle = std::clamp(Finite0(l.MinHandle), 0.0, length);
  c.Pitch = std::clamp(Finite0(d.Pitch), -maxAngle, maxAngle);
  c.Yaw = std::clamp(Finite0(d.Yaw), -maxAngle, maxAngle);
  c.Insertion = std::clamp(Finite0(d.Insertion), 0.0, length - minHandle);
  c.Roll = Finite0(d.Roll);
  c.Jaw = std::clamp(Finite0(d.Jaw), 0.0, 1.0);
  return c;
}

dvec3 ShaftDirection(const Port& p, double pitch, double yaw)
{
  dvec3 u, v, a;
  PortFrame(p, u, v, a);
  pitch = Finite0(pitch);
  yaw = Finite0(yaw);
  return std::cos(pitch) * std::cos(yaw) * a + std::cos(pitch) * std::sin(yaw) * u +
    std::sin(pitch) * v;
}

Pose InstrumentPose(const Port& p, const Dof& dof, const Limits& l)
{
  const Dof d = Clamp(dof, l);
  Pose pose;
  pose.Shaft = ShaftDirection(p, d.Pitch, d.Yaw);
  const dvec3 origin = Finite(p.Position) ? p.Position : dvec3(0.0);
  pose.HandleDistance = std::max(0.0, Finite0(l.Length)) - d.Insertion;
  pose.Insertion = d.Insertion;
  pose.Tip = origin + d.Insertion * pose.Shaft;
  pose.Handle = origin - pose.HandleDistance * pose.Shaft;
  // Side: the shaft's own U turned by the roll. The shaft's frame is the
  // port frame turned by pitch and yaw, so roll 0 keeps the jaw plane level.
  dvec3 u, v, a;
  PortFrame(p, u, v, a);
  const dvec3 side0 = Unit(u - glm::dot(u, pose.Shaft) * pose.Shaft, glm::cross(v, pose.Shaft));
  const dvec3 up0 = glm::cross(pose.Shaft, side0);
  pose.Side = std::cos(d.Roll) * side0 + std::sin(d.Roll) * up0;
  return pose;
}

Dof FromDirection(
  const Port& p, const dvec3& shaft, double insertion, double roll, double jaw, const Limits& l)
{
  dvec3 u, v, a;
  PortFrame(p, u, v, a);
  const dvec3 d = Unit(shaft, a);
  Dof r;
  r.Pitch = std::asin(std::clamp(glm::dot(d, v), -1.0, 1.0));
  r.Yaw = std::atan2(glm::dot(d, u), glm::dot(d, a));
  r.Insertion = insertion;
  r.Roll = roll;
  r.Jaw = jaw;
  return Clamp(r, l);
}

Dof FromHandle(
  const Port& p, const dvec3& handle, double roll, double jaw, const Limits& l, const Dof& previous)
{
  const Dof prev = Clamp(previous, l);
  if (!Finite(handle) || !Finite(p.Position))
  {
    return prev;
  }
  dvec3 u, v, a;
  PortFrame(p, u, v, a);
  const dvec3 w = p.Position - handle; // from the handle through the port
  const double h = Length(w);
  const double length = std::max(0.0, Finite0(l.Length));
  if (!std::isfinite(h))
  {
    return prev;
  }
  if (!(h > 1e-12 * std::max(1.0, length)) || glm::dot(w, a) <= 0)
  {
    // At the port or not outside the wall: no direction of its own.
    Dof r = prev;
    r.Insertion = length - std::max(h, Finite0(l.MinHandle));
    r.Roll = roll;
    r.Jaw = jaw;
    return Clamp(r, l);
  }
  return FromDirection(p, w / h, length - h, roll, jaw, l);
}

WallReaction WallForce(const Port& p, const dvec3& handle, const dvec3& shaft, const Limits& l)
{
  WallReaction r;
  const dvec3 q = Unit(shaft, dvec3(0.0));
  if (glm::dot(q, q) == 0 || !Finite(handle) || !Finite(p.Position))
  {
    return r;
  }
  const dvec3 w = p.Position - handle;
  const dvec3 e = -(w - glm::dot(w, q) * q); // port -> nearest point of the shaft's line
  const double offset = Length(e);
  if (!std::isfinite(offset))
  {
    return r;
  }
  r.Offset = offset;
  if (!(offset > 0))
  {
    return r;
  }
  const double k = std::max(0.0, Finite0(l.WallStiffness));
  const double limit = std::max(0.0, Finite0(l.MaxForce));
  double magnitude = k * offset;
  if (!(magnitude <= limit))
  {
    magnitude = limit;
    r.Clamped = true;
  }
  r.Force = -magnitude * Unit(e, dvec3(0.0));
  return r;
}

dvec3 TipForceAtHandle(const Pose& pose, const dvec3& tipForce)
{
  if (!Finite(tipForce))
  {
    return dvec3(0.0);
  }
  // In units of the largest component, so that the dot product cannot overflow.
  const double m = std::max({ std::abs(tipForce.x), std::abs(tipForce.y), std::abs(tipForce.z) });
  if (!(m > 0))
  {
    return dvec3(0.0);
  }
  const dvec3 f = tipForce / m;
  const dvec3 d = Unit(pose.Shaft, dvec3(0, 0, -1));
  const dvec3 axial = glm::dot(f, d) * d;
  const dvec3 lateral = f - axial;
  const double h = pose.HandleDistance;
  const double s = std::max(0.0, Finite0(pose.Insertion));
  const double lever = h > 0 && std::isfinite(h) ? s / h : 0.0;
  const dvec3 r = (axial - lever * lateral) * m;
  return Finite(r) ? r : dvec3(0.0);
}

Plane PlaneAtHandle(const Pose& pose, const Plane& tip)
{
  Plane r;
  r.Normal = tip.Normal;
  r.Point = pose.Handle;
  const dvec3 n = Unit(tip.Normal, dvec3(0.0));
  if (!Finite(tip.Point) || glm::dot(n, n) == 0 || !Finite(pose.Tip) || !Finite(pose.Handle))
  {
    return r;
  }
  const dvec3 jn = TipForceAtHandle(pose, n); // J n (J is symmetric)
  const double mu = Length(jn);
  if (!(mu > 1e-12) || !std::isfinite(mu))
  {
    return r;
  }
  r.Normal = jn / mu;
  r.Stiffness = std::max(0.0, Finite0(tip.Stiffness)) * mu * mu;
  r.Damping = std::max(0.0, Finite0(tip.Damping)) * mu * mu;
  // The handle's signed distance is the tip's over mu.
  const double g = glm::dot(n, pose.Tip - tip.Point);
  r.Point = pose.Handle - (g / mu) * r.Normal;
  if (!Finite(r.Point))
  {
    r.Point = pose.Handle;
    r.Stiffness = r.Damping = 0;
  }
  return r;
}
} // namespace hss::port
