// The device side of the app: the connected HID device the haptic layer
// supports, else the virtual device (driven by the mouse through the tool
// widget, or by a scripted trajectory); the HapticLoop on it with the
// response step's force map as its output filter, whose threshold and common
// force can change while the loop runs.
#ifndef hssDeviceSession_h
#define hssDeviceSession_h

#include "hssForceMap.h"
#include "hssHapticDevice.h"
#include "hssHapticLoop.h"

#include <memory>
#include <string>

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

  /// Opens the first supported connected device when `useHardware`, else (or
  /// when there is none) the virtual device. `description` says which.
  /// With `haptics` false (a scene whose device is "none") there is no
  /// haptic loop thread and no force: the virtual device only carries the
  /// tool's pose (mouse or script).
  void Open(bool useHardware, const hss::response::ForceMapSettings& filter,
    std::string& description, bool haptics = true);
  bool HasHaptics() const { return this->Haptics; }
  bool IsVirtual() const { return this->Virtual != nullptr; }

  /// Virtual device only: the pose it reports (device frame, m).
  void SetVirtualPosition(const double p[3]);
  /// Virtual device only: follow a trajectory (t = loop time).
  void SetTrajectory(const hss::haptic::Trajectory& t);

  void SetFilter(const hss::response::ForceMapSettings& s);
  hss::response::ForceMapSettings GetFilter() const;

  /// Real time: run the loop on its thread.
  bool Start();
  void Stop();
  /// Logical clock (headless, tests): tick the loop at its rate up to time t.
  /// Calls `perTick(state)` after every tick when given.
  template<typename F>
  void RunUntil(double t, F&& perTick)
  {
    const double period = 1.0 / this->Loop->Config().RateHz;
    while (this->NextTick <= t + 1e-12)
    {
      if (this->Haptics)
      {
        this->Loop->Tick(this->NextTick);
      }
      else
      {
        this->PoseTime = this->NextTick;
      }
      perTick(this->Latest());
      ++this->Ticks;
      this->NextTick = static_cast<double>(this->Ticks) * period;
    }
  }

  void Publish(const hss::haptic::SimulationState& s) { this->Loop->PublishSimulation(s); }
  hss::haptic::LoopState Latest() const;
  hss::haptic::LoopStatistics Statistics() const
  {
    return this->Haptics ? this->Loop->Statistics() : hss::haptic::LoopStatistics{};
  }
  double MaxForce() const { return this->Loop->MaxForce(); }
  double RateHz() const { return this->Loop->Config().RateHz; }

private:
  std::unique_ptr<hss::haptic::Device> Owned;
  hss::haptic::VirtualDevice* Virtual = nullptr;
  std::unique_ptr<hss::haptic::HapticLoop> Loop;
  LiveForceMap* Filter = nullptr; ///< owned by the loop
  bool Haptics = true;
  double PoseTime = 0; ///< without haptics: the time the pose is read at
  double NextTick = 0;
  long long Ticks = 0;
};
} // namespace hss::app

#endif
