// The device side of the app: the connected HID device the haptic layer
// supports, else the virtual device (driven by the mouse through the tool
// widget, or by a scripted trajectory), with the HapticLoop on it; or, with a
// haptic server name, the device and loop of a running `hss haptic-server`
// over shared memory (reconnecting with back-off when it goes away). The loop
// renders the local contact model the physics thread publishes every step,
// filters it with the response step's force map and clamps it to the force
// threshold, both of which the GUI may change at any time.
#ifndef hssDeviceSession_h
#define hssDeviceSession_h

#include "hssForceMap.h"
#include "hssHapticDevice.h"
#include "hssHapticLoop.h"

#include <atomic>
#include <memory>
#include <string>
#include <vector>

namespace hss::haptic
{
class ReconnectingClient;
}

namespace hss::app
{
/// hss::response::MapForce as the loop's output filter; settings are read
/// each tick through a seqlock, so the GUI may change them at any time.
class LiveForceMap : public hss::haptic::ForceOutputFilter
{
public:
  explicit LiveForceMap(const hss::response::ForceMapSettings& s) { this->Settings.Write(s); }
  void Apply(const double in[3], double out[3]) override;
  void Set(const hss::response::ForceMapSettings& s) { this->Settings.Write(s); }
  hss::response::ForceMapSettings Get() const { return this->Settings.Read(); }

private:
  hss::haptic::SeqLock<hss::response::ForceMapSettings> Settings;
};

class DeviceSession
{
public:
  DeviceSession();
  ~DeviceSession();

  /// Opens the haptic server `serverName` when given (nothing else is
  /// opened; the link reconnects by itself), else the first supported
  /// connected device when `useHardware`, else the virtual device.
  /// `description` says which. With `haptics` false (a scene whose device is
  /// "none") there is no haptic loop thread, no shared memory and no force:
  /// the virtual device only carries the tool's pose (mouse or script).
  /// `hapticCpu` >= 0 pins the loop's thread to that CPU. `deviceConfig`:
  /// a WoodenHaptics JSON file for that driver (a bad file is an error).
  bool Open(bool useHardware, const hss::response::ForceMapSettings& filter,
    std::string& description, bool haptics = true, const std::string& serverName = "",
    std::string* error = nullptr, int hapticCpu = -1, const std::string& deviceConfig = "");
  bool HasHaptics() const { return this->Haptics; }
  bool IsVirtual() const { return this->Virtual != nullptr; }
  bool UsesServer() const { return this->Client != nullptr; }

  /// Virtual device only: the pose it reports (device frame, m). Any thread.
  void SetVirtualPosition(const double p[3]);
  /// Virtual device only: the whole pose it reports (position and orientation).
  void SetVirtualPose(const hss::haptic::DevicePose& pose);
  /// Virtual device only: the last force written to it (N); false for other devices.
  bool VirtualLastForce(double f[3]) const;
  /// Virtual device only: follow a trajectory (t = loop time). Before Start.
  void SetTrajectory(const hss::haptic::Trajectory& t);

  /// Filter settings; the loop's clamp follows the threshold both ways,
  /// never above the device's hard limit. Any thread.
  void SetFilter(const hss::response::ForceMapSettings& s);
  hss::response::ForceMapSettings GetFilter() const;

  /// Real time: run the loop on its thread (in-process loop only).
  bool Start();
  void Stop();
  /// Logical clock (headless, tests): tick the loop at its rate up to time t;
  /// `beforeTick(t)` runs before every tick (the physics steps that are due),
  /// `perTick(state)` after it.
  template<typename B, typename F>
  void RunUntil(double t, B&& beforeTick, F&& perTick)
  {
    const double period = 1.0 / this->RateHz();
    while (this->NextTick <= t + 1e-12)
    {
      beforeTick(this->NextTick);
      if (this->Haptics && this->Loop)
      {
        this->Loop->Tick(this->NextTick);
      }
      this->PoseTime.store(this->NextTick, std::memory_order_relaxed);
      perTick(this->Latest());
      ++this->Ticks;
      this->NextTick = static_cast<double>(this->Ticks) * period;
    }
  }

  /// Publish the physics' local model (physics thread). Adds the clamp the
  /// GUI asked for (SimulationState::ForceLimit).
  void Publish(hss::haptic::SimulationState s);
  /// The loop's latest state; without haptics, the virtual device's pose at
  /// `poseTime` (< 0: the time of the last logical tick). Any thread.
  hss::haptic::LoopState Latest(double poseTime = -1) const;
  hss::haptic::LoopStatistics Statistics() const;
  /// The clamp in force (N).
  double MaxForce() const;
  /// The device's own limit (N): the threshold never raises the clamp past it.
  double HardMaxForce() const;
  double RateHz() const;
  /// CLOCK_MONOTONIC time of the in-process loop's latest tick, -1 when
  /// unknown (not running, or a haptic server's loop). Any thread.
  double LastTickStamp() const;
  /// "" while all is well; "device lost: ..." when the haptic server is gone.
  std::string LinkError() const;
  /// Server mode: retries a lost connection (with back-off). GUI thread.
  void Poll(double nowSeconds);
  /// Parts of the project the device side would use but that this build
  /// lacks: "hidapi" when the haptic layer was built without it (no
  /// hardware devices, no SpaceMouse: the virtual device only); empty otherwise.
  static std::vector<std::string> MissingParts();
  /// The loop's stamps' clock: CLOCK_MONOTONIC (real time).
  static double Now() { return hss::haptic::MonotonicSeconds(); }
  /// The twist of a device orientation (w, x, y, z; any length > 0): the
  /// angle (rad, in (-pi, pi]) of its rotation about the device frame's y
  /// axis, the swing about the other axes taken out (swing-twist split:
  /// 2 atan2(y, w)). The SpaceMouse's twist of its cap turns the pose about
  /// the device's y (hssHidDevice.cxx maps its Rz there); through a port it
  /// is the instrument's roll. 0 for a zero or non-finite quaternion.
  static double Twist(const double q[4]);

private:
  hss::haptic::HapticLink* Link() const;

  std::unique_ptr<hss::haptic::Device> Owned;
  hss::haptic::VirtualDevice* Virtual = nullptr;
  std::unique_ptr<hss::haptic::HapticLoop> Loop;
  std::unique_ptr<hss::haptic::ReconnectingClient> Client;
  LiveForceMap* Filter = nullptr; ///< owned by the loop
  bool Haptics = true;
  std::atomic<double> Limit{ 0 };    ///< the threshold the GUI set (N)
  std::atomic<double> PoseTime{ 0 }; ///< without haptics: the time the pose is read at
  double NextTick = 0;
  long long Ticks = 0;
};
} // namespace hss::app

#endif
