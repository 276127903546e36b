// Laparoscopic ports (trocars) and the fulcrum: a plain C++ kernel, no VTK
// pipeline, no Qt, callable from any thread (pure functions).
//
// A port is a point on the virtual abdominal wall and the axis of the trocar
// into the body. An instrument's shaft always passes through its port; its
// pose has 4 degrees of freedom (pitch, yaw, insertion, roll) plus the jaw:
//   shaft  d = cos(pitch) cos(yaw) A + cos(pitch) sin(yaw) U + sin(pitch) V
//          (A the port axis, U, V the port's frame, PortFrame)
//   tip    = P + insertion d      (insertion: the shaft length inside, m)
//   handle = P - (L - insertion) d (L: the instrument's length, handle to tip)
// The fulcrum lever: moving the handle sideways by delta turns the shaft
// about the port by delta / h (h = L - insertion, the handle's distance to
// the port), so the tip moves by -delta insertion / h: opposite to the hand,
// scaled by the insertion depth over the handle distance.
//
// A device drives it two ways. A position device gives the handle position:
// FromHandle puts the shaft through the port and the handle (the fulcrum is
// exact, the wall exerts nothing). A 6-DOF device also gives the shaft's
// direction: where that shaft misses the port, the wall pushes it back with
// a stiff spring on the shaft's distance to the port (WallForce), the force
// the device renders, clamped to the device's limit.
#ifndef hssPort_h
#define hssPort_h

#include "hssFiltersResponseModule.h" // export macro

#include <glm/vec3.hpp>

namespace hss::port
{
/// A trocar: where it crosses the abdominal wall, and its axis into the body.
struct Port
{
  glm::dvec3 Position{ 0.0 };
  glm::dvec3 Axis{ 0.0, 0.0, -1.0 }; ///< into the body (any length > 0; normalised on use)
};

/// The instrument's 4 DOF and its jaw.
struct Dof
{
  double Pitch = 0;     ///< rad, toward the port frame's V
  double Yaw = 0;       ///< rad, toward the port frame's U
  double Insertion = 0; ///< m, shaft inside the wall (port to tip)
  double Roll = 0;      ///< rad, about the shaft
  double Jaw = 0;       ///< 0 open .. 1 closed
};

/// What bounds the DOF (Clamp).
struct Limits
{
  double Length = 0.30;        ///< m, instrument length, handle to tip
  double MaxAngle = 1.3;       ///< rad, |pitch| and |yaw| (75 degrees)
  double MinHandle = 0.01;     ///< m, the handle stays at least this far outside the port
  double WallStiffness = 2000; ///< N/m, the wall's spring on the shaft (WallForce)
  double MaxForce = 3.0;       ///< N, the device's limit
};

/// Where the instrument is (world, m).
struct Pose
{
  glm::dvec3 Tip{ 0.0 };
  glm::dvec3 Handle{ 0.0 };
  glm::dvec3 Shaft{ 0.0, 0.0, -1.0 }; ///< unit, port to tip
  glm::dvec3 Side{ 1.0, 0.0, 0.0 };   ///< unit, perpendicular to Shaft, turned by Roll (jaw plane)
  double HandleDistance = 0;          ///< m, handle to port (L - insertion)
  double Insertion = 0;               ///< m, port to tip
};

/// The port's frame (U, V, A): A the unit axis, U and V unit and
/// perpendicular to it and each other, right-handed (U x V = A). A zero or
/// non-finite axis is taken as (0, 0, -1).
HSSFILTERSRESPONSE_EXPORT void PortFrame(
  const Port& p, glm::dvec3& u, glm::dvec3& v, glm::dvec3& a);

/// Non-finite DOF become 0; pitch and yaw are held to +-MaxAngle, the
/// insertion to [0, Length - MinHandle], the jaw to [0, 1]; roll is kept.
HSSFILTERSRESPONSE_EXPORT Dof Clamp(const Dof& d, const Limits& l);

/// Unit shaft direction for pitch and yaw (see the file comment).
HSSFILTERSRESPONSE_EXPORT glm::dvec3 ShaftDirection(const Port& p, double pitch, double yaw);

/// The instrument's pose for the DOF (clamped first).
HSSFILTERSRESPONSE_EXPORT Pose InstrumentPose(const Port& p, const Dof& d, const Limits& l);

/// The DOF that put the handle at `handle` with the shaft through the port
/// (roll and jaw given). A handle at the port or inside the wall (not on the
/// outer side) keeps the direction of `previous`, and the insertion of
/// L - MinHandle at most. Non-finite input returns `previous` clamped.
HSSFILTERSRESPONSE_EXPORT Dof FromHandle(const Port& p, const glm::dvec3& handle, double roll,
  double jaw, const Limits& l, const Dof& previous = Dof{});

/// The DOF of a shaft pointing along `shaft` (unit or not) with `insertion`.
HSSFILTERSRESPONSE_EXPORT Dof FromDirection(const Port& p, const glm::dvec3& shaft,
  double insertion, double roll, double jaw, const Limits& l);

struct WallReaction
{
  glm::dvec3 Force{ 0.0 }; ///< N, the wall's force on the shaft (and on the hand holding it)
  double Offset = 0;       ///< m, the shaft's distance from the port
  bool Clamped = false;    ///< the spring asked for more than MaxForce
};

/// The wall's constraint force on a shaft through `handle` along `shaft` (a
/// 6-DOF device's pose): F = -WallStiffness e, e the vector from the port to
/// the nearest point of the shaft's line (perpendicular to the shaft), its
/// magnitude at most MaxForce. Zero for a zero or non-finite shaft or input.
HSSFILTERSRESPONSE_EXPORT WallReaction WallForce(
  const Port& p, const glm::dvec3& handle, const glm::dvec3& shaft, const Limits& l);

/// A force on the tip seen at the handle through the lever: the part along
/// the shaft passes unchanged, the lateral part is scaled by
/// -insertion / handle distance (the fulcrum, the torque about the port
/// balanced at the hand). Zero for non-finite input or a result that
/// overflows.
HSSFILTERSRESPONSE_EXPORT glm::dvec3 TipForceAtHandle(const Pose& pose, const glm::dvec3& tipForce);

/// A contact plane: force Stiffness * depth along Normal where the point is
/// behind it (depth = -Normal . (x - Point) > 0).
struct Plane
{
  glm::dvec3 Point{ 0.0 };
  glm::dvec3 Normal{ 0.0, 0.0, 1.0 }; ///< unit
  double Stiffness = 0;               ///< N/m
  double Damping = 0;                 ///< N s/m
};

/// A contact plane the tip meets, as the handle feels it (the lever
/// linearised at `pose`, J = axial - insertion / h lateral): normal J n / |J n|,
/// stiffness and damping times |J n|^2, placed so that the handle at its
/// pose has the tip's depth / |J n|. The force on the handle at a small
/// displacement is then TipForceAtHandle of the tip plane's force. A plane
/// the handle cannot feel (|J n| = 0) gets zero stiffness.
HSSFILTERSRESPONSE_EXPORT Plane PlaneAtHandle(const Pose& pose, const Plane& tipPlane);
} // namespace hss::port

#endif
