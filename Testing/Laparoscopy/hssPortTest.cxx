// The port kernel (hssPort.h) against hand computations.
#include "hssPort.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using glm::dvec3;
using namespace hss::port;

namespace
{
constexpr double kPi = 3.14159265358979323846;

bool Finite(const dvec3& v)
{
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

void ExpectNear(const dvec3& a, const dvec3& b, double tol)
{
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

/// A port at (0.1, 0.2, 0.3) with its axis straight down (-z).
Port DownPort()
{
  Port p;
  p.Position = dvec3(0.1, 0.2, 0.3);
  p.Axis = dvec3(0, 0, -2); // not unit on purpose
  return p;
}
} // namespace

TEST(Port, FrameIsOrthonormalAndRightHanded)
{
  const double r2 = std::sqrt(0.5), r50 = std::sqrt(0.5); // |(0.3,-0.4,0.5)| = sqrt(0.5)
  const dvec3 axes[][2] = { { { 0, 0, -1 }, { 0, 0, -1 } }, { { 1, 0, 0 }, { 1, 0, 0 } },
    { { 0.3, -0.4, 0.5 }, { 0.3 / r50, -0.4 / r50, 0.5 / r50 } }, { { 1e-300, 0, 0 }, { 1, 0, 0 } },
    { { 1e300, 1e300, 0 }, { r2, r2, 0 } } };
  for (const auto& ax : axes)
  {
    Port p;
    p.Axis = ax[0];
    dvec3 u, v, a;
    PortFrame(p, u, v, a);
    ExpectNear(a, ax[1], 1e-12);
    EXPECT_NEAR(glm::length(u), 1, 1e-12);
    EXPECT_NEAR(glm::length(v), 1, 1e-12);
    EXPECT_NEAR(glm::dot(u, v), 0, 1e-12);
    EXPECT_NEAR(glm::dot(u, a), 0, 1e-12);
    ExpectNear(glm::cross(u, v), a, 1e-12);
  }
  Port bad;
  bad.Axis = dvec3(0.0);
  dvec3 u, v, a;
  PortFrame(bad, u, v, a);
  ExpectNear(a, dvec3(0, 0, -1), 0);
}

TEST(Port, TipForGivenAnglesAndDepth)
{
  const Port p = DownPort();
  dvec3 u, v, a;
  PortFrame(p, u, v, a);
  Limits l;
  l.Length = 0.3;
  // Straight along the axis, 0.12 m in: the tip 0.12 m below the port, the
  // handle 0.18 m above it.
  Dof d;
  d.Insertion = 0.12;
  Pose pose = InstrumentPose(p, d, l);
  ExpectNear(pose.Tip, dvec3(0.1, 0.2, 0.3 - 0.12), 1e-15);
  ExpectNear(pose.Handle, dvec3(0.1, 0.2, 0.3 + 0.18), 1e-15);
  EXPECT_NEAR(pose.HandleDistance, 0.18, 1e-15);
  // Yaw 30 degrees: the tip 0.12 sin 30 = 0.06 toward U, 0.12 cos 30 down.
  d.Yaw = kPi / 6;
  pose = InstrumentPose(p, d, l);
  ExpectNear(pose.Tip, p.Position + 0.06 * u + 0.12 * std::cos(kPi / 6) * a, 1e-15);
  // Pitch 45, yaw 0: toward V.
  d.Yaw = 0;
  d.Pitch = kPi / 4;
  pose = InstrumentPose(p, d, l);
  ExpectNear(pose.Tip, p.Position + 0.12 * std::sqrt(0.5) * (v + a), 1e-15);
  // Both: d = cos p cos y A + cos p sin y U + sin p V, unit.
  d.Pitch = 0.2;
  d.Yaw = -0.4;
  pose = InstrumentPose(p, d, l);
  const dvec3 dir =
    std::cos(0.2) * std::cos(0.4) * a - std::cos(0.2) * std::sin(0.4) * u + std::sin(0.2) * v;
  ExpectNear(pose.Tip, p.Position + 0.12 * dir, 1e-15);
  ExpectNear(pose.Handle, p.Position - 0.18 * dir, 1e-15);
  EXPECT_NEAR(glm::length(pose.Shaft), 1, 1e-15);
  // The tip, the port and the handle on one line.
  EXPECT_NEAR(glm::length(glm::cross(pose.Tip - p.Position, pose.Handle - p.Position)), 0, 1e-15);
  // Roll turns the side vector about the shaft, perpendicular to it.
  Pose rolled = pose;
  d.Roll = kPi / 2;
  rolled = InstrumentPose(p, d, l);
  EXPECT_NEAR(glm::dot(rolled.Side, pose.Shaft), 0, 1e-15);
  EXPECT_NEAR(glm::dot(rolled.Side, pose.Side), 0, 1e-15);
  ExpectNear(rolled.Side, glm::cross(pose.Shaft, pose.Side), 1e-15);
  ExpectNear(rolled.Tip, pose.Tip, 0);
}

TEST(Port, FromHandleInvertsThePose)
{
  const Port p = DownPort();
  Limits l;
  l.Length = 0.3;
  Dof d;
  d.Pitch = 0.3;
  d.Yaw = -0.5;
  d.Insertion = 0.1;
  d.Roll = 0.7;
  d.Jaw = 0.25;
  const Pose pose = InstrumentPose(p, d, l);
  const Dof back = FromHandle(p, pose.Handle, d.Roll, d.Jaw, l);
  EXPECT_NEAR(back.Pitch, d.Pitch, 1e-12);
  EXPECT_NEAR(back.Yaw, d.Yaw, 1e-12);
  EXPECT_NEAR(back.Insertion, d.Insertion, 1e-12);
  EXPECT_EQ(back.Roll, d.Roll);
  EXPECT_EQ(back.Jaw, d.Jaw);
}

TEST(Port, LateralMotionIsMirroredAndScaledByDepthOverHandleDistance)
{
  const Port p = DownPort();
  dvec3 u, v, a;
  PortFrame(p, u, v, a);
  Limits l;
  l.Length = 0.3;
  for (double insertion : { 0.05, 0.1, 0.15, 0.2 })
  {
    Dof d;
    d.Insertion = insertion;
    const Pose start = InstrumentPose(p, d, l);
    const double h = l.Length - insertion;
    // The hand moves 1 mm toward U (perpendicular to the shaft).
    const double delta = 1e-3;
    const Dof moved = FromHandle(p, start.Handle + delta * u, 0, 0, l, d);
    const Pose after = InstrumentPose(p, moved, l);
    const dvec3 tipMove = after.Tip - start.Tip;
    // Exactly: the shaft turns by atan(delta / h); the tip moves
    // -insertion' sin(angle) sideways, insertion' = L - sqrt(h^2 + delta^2).
    const double angle = std::atan(delta / h);
    const double s2 = l.Length - std::sqrt(h * h + delta * delta);
    EXPECT_NEAR(glm::dot(tipMove, u), -s2 * std::sin(angle), 1e-15) << insertion;
    // To first order: opposite to the hand, scaled by insertion / h.
    EXPECT_NEAR(glm::dot(tipMove, u) / delta, -insertion / h, 1e-3 * insertion / h);
    EXPECT_LT(glm::dot(tipMove, u), 0);
    EXPECT_NEAR(glm::dot(tipMove, v), 0, 1e-15);
    // Pushing the hand toward the port inserts by the same amount.
    const Dof pushed = FromHandle(p, start.Handle + 2e-3 * a, 0, 0, l, d);
    EXPECT_NEAR(pushed.Insertion, insertion + 2e-3, 1e-15);
    ExpectNear(InstrumentPose(p, pushed, l).Tip - start.Tip, 2e-3 * a, 1e-15);
  }
}

TEST(Port, WallForceIsASpringOnTheShaftsDistanceToThePort)
{
  const Port p = DownPort();
  dvec3 u, v, a;
  PortFrame(p, u, v, a);
  Limits l;
  l.WallStiffness = 2000;
  l.MaxForce = 3;
  // A shaft along the axis through a handle 0.2 m above the port, displaced
  // 1 mm toward U: it misses the port by 1 mm; the wall pushes it back
  // toward -U with 2000 N/m x 1 mm = 2 N.
  const dvec3 handle = p.Position - 0.2 * a + 1e-3 * u;
  WallReaction r = WallForce(p, handle, a, l);
  EXPECT_NEAR(r.Offset, 1e-3, 1e-15);
  ExpectNear(r.Force, -2.0 * u, 1e-12);
  EXPECT_FALSE(r.Clamped);
  // A tilted shaft through the port: no force, whatever the handle.
  const dvec3 dir = glm::normalize(a + 0.3 * v);
  r = WallForce(p, p.Position - 0.15 * dir, dir, l);
  EXPECT_NEAR(r.Offset, 0, 1e-15);
  EXPECT_NEAR(glm::length(r.Force), 0, 1e-9);
  // The force is perpendicular to the shaft: a shaft tilted in V missing the
  // port along U by 1 mm.
  r = WallForce(p, p.Position - 0.15 * dir + 1e-3 * u, dir, l);
  EXPECT_NEAR(glm::dot(r.Force, dir), 0, 1e-12);
  ExpectNear(r.Force, -2.0 * u, 1e-12);
  // 5 mm off: 10 N asked, the device's 3 N given, same direction.
  r = WallForce(p, p.Position - 0.2 * a + 5e-3 * v, a, l);
  EXPECT_TRUE(r.Clamped);
  ExpectNear(r.Force, -3.0 * v, 1e-12);
}

TEST(Port, TipForceThroughTheLever)
{
  const Port p = DownPort();
  dvec3 u, v, a;
  PortFrame(p, u, v, a);
  Limits l;
  l.Length = 0.3;
  Dof d;
  d.Insertion = 0.1; // handle 0.2 m out: lever 0.5
  const Pose pose = InstrumentPose(p, d, l);
  const dvec3 f = TipForceAtHandle(pose, 1.0 * u + 0.5 * a);
  // Axial 0.5 N along A unchanged; lateral 1 N toward U felt as 0.5 N toward -U.
  ExpectNear(f, -0.5 * u + 0.5 * a, 1e-15);
}

TEST(Port, ContactPlaneAtTheHandleGivesTheLeverForce)
{
  const Port p = DownPort();
  Limits l;
  l.Length = 0.3;
  Dof d;
  d.Pitch = 0.2;
  d.Yaw = -0.1;
  d.Insertion = 0.12;
  const Pose pose = InstrumentPose(p, d, l);
  // Tissue below the tip, tilted, the tip 1 mm in.
  Plane tip;
  tip.Normal = glm::normalize(dvec3(0.3, -0.2, 1));
  tip.Point = pose.Tip + 1e-3 * tip.Normal;
  tip.Stiffness = 500;
  tip.Damping = 2;
  const Plane h = PlaneAtHandle(pose, tip);
  EXPECT_NEAR(glm::length(h.Normal), 1, 1e-12);
  // At the pose: the handle's force from its plane equals the tip force through the lever.
  const auto force = [](const Plane& q, const dvec3& x)
  {
    const double depth = -glm::dot(q.Normal, x - q.Point);
    return depth > 0 ? q.Stiffness * depth * q.Normal : dvec3(0.0);
  };
  ExpectNear(force(h, pose.Handle), TipForceAtHandle(pose, force(tip, pose.Tip)), 1e-12);
  // Near it (the hand moves 0.1 mm): the same to first order, the tip found
  // through the port (FromHandle).
  for (const dvec3& delta : { dvec3(1e-4, 0, 0), dvec3(0, -1e-4, 0), dvec3(0, 0, 1e-4) })
  {
    const Pose moved = InstrumentPose(p, FromHandle(p, pose.Handle + delta, 0, 0, l, d), l);
    const dvec3 exact = TipForceAtHandle(pose, force(tip, moved.Tip));
    ExpectNear(force(h, pose.Handle + delta), exact, 1e-4 * glm::length(exact));
  }
  // The stiffness the hand feels: k |J n|^2 (hand computation of J n).
  const dvec3 n = tip.Normal;
  const dvec3 axial = glm::dot(n, pose.Shaft) * pose.Shaft;
  const dvec3 jn = axial - (0.12 / 0.18) * (n - axial);
  EXPECT_NEAR(h.Stiffness, 500 * glm::dot(jn, jn), 1e-9);
  EXPECT_NEAR(h.Damping, 2 * glm::dot(jn, jn), 1e-12);
  // A lateral plane at zero insertion: the hand cannot feel it.
  Dof at;
  const Pose atPort = InstrumentPose(p, at, l);
  Plane side;
  side.Normal = dvec3(1, 0, 0);
  side.Point = atPort.Tip;
  side.Stiffness = 500;
  EXPECT_EQ(PlaneAtHandle(atPort, side).Stiffness, 0);
}

TEST(Port, DegenerateAndHugeInputsStayFinite)
{
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Port p = DownPort();
  dvec3 u, v, a;
  PortFrame(p, u, v, a);
  Limits l;
  // Zero insertion: the tip at the port.
  Dof zero;
  Pose pose = InstrumentPose(p, zero, l);
  ExpectNear(pose.Tip, p.Position, 0);
  EXPECT_TRUE(Finite(pose.Side) && Finite(pose.Handle));
  EXPECT_NEAR(glm::dot(pose.Side, pose.Shaft), 0, 1e-15);
  EXPECT_EQ(TipForceAtHandle(pose, dvec3(1, 2, 3)),
    dvec3(1, 2, 3) * 0.0 + glm::dot(dvec3(1, 2, 3), pose.Shaft) * pose.Shaft);
  // The handle exactly at the port: the previous direction, the deepest insertion.
  Dof prev;
  prev.Yaw = 0.2;
  Dof at = FromHandle(p, p.Position, 0, 0, l, prev);
  EXPECT_EQ(at.Yaw, 0.2);
  EXPECT_NEAR(at.Insertion, l.Length - l.MinHandle, 1e-15);
  // The handle inside the body: the same.
  at = FromHandle(p, p.Position + 0.05 * a, 0, 0, l, prev);
  EXPECT_EQ(at.Yaw, 0.2);
  EXPECT_TRUE(std::isfinite(at.Insertion));
  // Non-finite and huge DOF.
  for (double x : { nan, inf, -inf, 1e300, -1e300, 1e-300 })
  {
    Dof d;
    d.Pitch = d.Yaw = d.Insertion = d.Roll = d.Jaw = x;
    const Dof c = Clamp(d, l);
    EXPECT_TRUE(std::abs(c.Pitch) <= l.MaxAngle && std::abs(c.Yaw) <= l.MaxAngle);
    EXPECT_TRUE(c.Insertion >= 0 && c.Insertion <= l.Length - l.MinHandle);
    EXPECT_TRUE(c.Jaw >= 0 && c.Jaw <= 1);
    pose = InstrumentPose(p, d, l);
    EXPECT_TRUE(Finite(pose.Tip) && Finite(pose.Handle) && Finite(pose.Shaft) && Finite(pose.Side))
      << x;
    const Dof h = FromHandle(p, dvec3(x, x, x), x, x, l, d);
    EXPECT_TRUE(std::isfinite(h.Pitch) && std::isfinite(h.Yaw) && std::isfinite(h.Insertion) &&
      std::isfinite(h.Roll))
      << x;
    const WallReaction r = WallForce(p, dvec3(x, 0, 0), dvec3(x, x, 1), l);
    EXPECT_TRUE(Finite(r.Force) && glm::length(r.Force) <= l.MaxForce * (1 + 1e-12)) << x;
    EXPECT_TRUE(Finite(TipForceAtHandle(pose, dvec3(x, 1, x)))) << x;
  }
  // A huge handle offset: the force clamped, finite, pointing back.
  const WallReaction r = WallForce(p, p.Position + 1e300 * u, a, l);
  EXPECT_TRUE(r.Clamped);
  ExpectNear(r.Force, -l.MaxForce * u, 1e-12);
  // A zero shaft: no force.
  EXPECT_EQ(WallForce(p, p.Position + u, dvec3(0.0), l).Force, dvec3(0.0));
}
