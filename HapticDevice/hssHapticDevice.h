// The device interface used by the haptic loop, and the virtual device.
#ifndef hssHapticDevice_h
#define hssHapticDevice_h

#include "hssHapticTypes.h"
#include "hssParse.h"
#include "hssSeqLock.h"

#include <memory>
#include <string>
#include <vector>

namespace hss::haptic
{
/// A haptic or 6-DOF input device. Read and WriteForce are called from the
/// haptic loop's thread at the haptic rate and must not block: drivers that
/// talk to hardware do their I/O on threads of their own.
class Device
{
public:
  virtual ~Device() = default;

  virtual DeviceInfo Info() const = 0;
  virtual DeviceLimits Limits() const { return this->DefaultLimits; }
  virtual bool CanOutputForce() const = 0;

  /// Latest pose at logical time t (seconds since the loop started). Returns
  /// Ok with `pose` filled, or Disconnected/Error (pose left as it was).
  virtual DeviceStatus Read(double t, DevicePose& pose) = 0;

  /// Command a force in N (device frame). Only finite values within
  /// Limits().MaxForce are passed by the loop. False when it was not sent.
  virtual bool WriteForce(const double force[3]) = 0;

  /// Ask the device to reconnect after a Disconnected status. Must not block;
  /// drivers may complete the reconnection later on their own thread.
  virtual void Reconnect() {}

  /// Human-readable description of the last error (empty if none).
  virtual std::string LastError() const { return {}; }

protected:
  DeviceLimits DefaultLimits;
};

/// The readers' text pieces (Common/hssParse.h): ReadTextFile (false with
/// "cannot open '<path>'") and ParseFiniteNumber, the number every reader of
/// HapticDevice and the haptic CLI parses: the whole of the text as a finite
/// decimal or hexadecimal number, nothing before or after it.
using hss::ParseFiniteNumber;
using hss::ReadTextFile;

/// A scripted trajectory: rows (t, x, y, z), linearly interpolated.
class Trajectory
{
public:
  struct Row
  {
    double T, X, Y, Z;
  };

  /// Parse CSV text with the header `t,x,y,z`. On failure returns false and
  /// sets `error` to a message naming the line and the problem.
  bool Parse(const std::string& text, std::string& error);
  bool Load(const std::string& path, std::string& error);

  /// Position and velocity at time t (held constant outside the rows).
  void Evaluate(double t, double position[3], double velocity[3]) const;

  const std::vector<Row>& Rows() const { return this->Data; }
  double Duration() const { return this->Data.empty() ? 0.0 : this->Data.back().T; }

private:
  std::vector<Row> Data;
};

/// A device with no hardware: its pose is either set by the application (the
/// mouse) or follows a Trajectory. It records the last force it was sent.
class VirtualDevice : public Device
{
public:
  VirtualDevice();
  explicit VirtualDevice(const DeviceLimits& limits, bool forceOutput = true);

  DeviceInfo Info() const override;
  bool CanOutputForce() const override { return this->ForceOutput; }
  DeviceStatus Read(double t, DevicePose& pose) override;
  bool WriteForce(const double force[3]) override;
  void Reconnect() override;
  std::string LastError() const override;

  /// Thread safe: set the pose the device reports (e.g. from the mouse).
  void SetPose(const DevicePose& pose);
  /// Follow a trajectory instead of the set pose (t = logical loop time).
  void SetTrajectory(const Trajectory& trajectory);
  void SetLimits(const DeviceLimits& limits) { this->DefaultLimits = limits; }

  /// Simulate unplugging (false) and plugging back (true) for tests.
  void SetConnected(bool connected);
  /// When true, Reconnect() restores a connection (the "device came back").
  void SetReconnectSucceeds(bool b) { this->ReconnectSucceeds.store(b); }
  int ReconnectAttempts() const { return this->Attempts.load(); }

  /// The last force written, readable from any thread.
  void LastForce(double force[3]) const;
  uint64_t ForceWrites() const { return this->Writes.load(); }

private:
  struct Force3
  {
    double F[3];
  };
  bool ForceOutput = true;
  bool HasTrajectory = false;
  Trajectory Path;
  SeqLock<DevicePose> Pose;
  SeqLock<Force3> Force;
  std::atomic<bool> Connected{ true };
  std::atomic<bool> ReconnectSucceeds{ true };
  std::atomic<int> Attempts{ 0 };
  std::atomic<uint64_t> Writes{ 0 };
};
} // namespace hss::haptic

#endif
