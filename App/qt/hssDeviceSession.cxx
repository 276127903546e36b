#include "hssDeviceSession.h"

#include "hssHapticReconnect.h"

#ifdef HSS_HAVE_HIDAPI
#include "hssHidDevice.h"
#endif

#include <algorithm>
#include <cmath>

namespace hss::app
{
void LiveForceMap::Apply(const double in[3], double out[3])
{
  // Never NaN: a NaN input or bad settings give zero force.
  hss::response::MapForce(this->Settings.Read(), in, out);
}

DeviceSession::DeviceSession() = default;

DeviceSession::~DeviceSession()
{
  this->Stop();
}

bool DeviceSession::Open(bool useHardware, const hss::response::ForceMapSettings& filter,
  std::string& description, bool haptics, const std::string& serverName, std::string* error,
  int hapticCpu, const std::string& deviceConfig)
{
  this->Haptics = haptics;
  this->PoseTime = 0;
  this->Stop();
  this->Loop.reset();
  this->Client.reset();
  this->Owned.reset();
  this->Virtual = nullptr;
  this->Filter = nullptr;
  this->Limit = filter.ForceThreshold;
  description.clear();
  if (!haptics)
  {
    useHardware = false;
  }
  if (haptics && !serverName.empty())
  {
    // The server owns the device, the loop and the force filter's clamp;
    // the app publishes the contact model and the clamp it wants.
    std::string shm, why;
    if (!hss::haptic::NormalizeShmName(serverName, shm, why))
    {
      if (error)
      {
        *error = "haptic server: " + why;
      }
      return false;
    }
    this->Client = std::make_unique<hss::haptic::ReconnectingClient>(shm);
    this->Client->Poll(Now());
    description = "haptic server " + shm +
      (this->Client->Connected() ? " (connected)" : " (not reachable yet: retrying)");
    this->NextTick = 0;
    this->Ticks = 0;
    return true;
  }
#ifdef HSS_HAVE_HIDAPI
  hss::haptic::HidOpenOptions options;
  if (!deviceConfig.empty())
  {
    std::string why;
    if (!hss::haptic::woodenhaptics::LoadConfig(deviceConfig, options.WoodenHaptics, why))
    {
      if (error)
      {
        *error = why;
      }
      return false;
    }
  }
  if (useHardware)
  {
    std::string why;
    for (const auto& info : hss::haptic::EnumerateHidDevices(&why))
    {
      auto dev = hss::haptic::OpenHidDevice(info.Path, why, options);
      if (dev)
      {
        description = info.Name + " (" + info.Driver + ", " + info.Path + ")";
        this->Owned = std::move(dev);
        break;
      }
    }
  }
#else
  (void)useHardware;
  (void)deviceConfig;
#endif
  if (!this->Owned)
  {
    // The virtual device's hard limit: a desktop device's 3 N, or the
    // scene's threshold when that is higher.
    hss::haptic::DeviceLimits limits;
    limits.MaxForce = std::max(limits.MaxForce, filter.ForceThreshold);
    auto v = std::make_unique<hss::haptic::VirtualDevice>(limits, true);
    this->Virtual = v.get();
    this->Owned = std::move(v);
    description = haptics ? "virtual device (mouse / script)"
                          : "no haptic device (scene device: none): the tool follows the mouse / "
                            "script, no haptic thread";
  }
  if (haptics)
  {
    hss::haptic::LoopConfig cfg;
    cfg.MaxForce = filter.ForceThreshold;
    cfg.CommonForce = filter.CommonForce;
    // The physics thread publishes every step (>= 250 Hz): 20 ms of silence
    // is a fault, whatever the GUI does.
    cfg.WatchdogTimeout = 0.02;
    cfg.Cpu = hapticCpu;
    this->Loop = std::make_unique<hss::haptic::HapticLoop>(this->Owned.get(), cfg);
    auto f = std::make_unique<LiveForceMap>(filter);
    this->Filter = f.get();
    this->Loop->SetFilter(std::move(f));
  }
  this->NextTick = 0;
  this->Ticks = 0;
  return true;
}

hss::haptic::HapticLink* DeviceSession::Link() const
{
  if (this->Client)
  {
    return this->Client.get();
  }
  return this->Haptics ? this->Loop.get() : nullptr;
}

void DeviceSession::SetVirtualPosition(const double p[3])
{
  if (this->Virtual)
  {
    hss::haptic::DevicePose pose;
    for (int k = 0; k < 3; ++k)
    {
      pose.Position[k] = p[k];
    }
    this->Virtual->SetPose(pose);
  }
}

void DeviceSession::SetVirtualPose(const hss::haptic::DevicePose& pose)
{
  if (this->Virtual)
  {
    this->Virtual->SetPose(pose);
  }
}

bool DeviceSession::VirtualLastForce(double f[3]) const
{
  if (!this->Virtual)
  {
    return false;
  }
  this->Virtual->LastForce(f);
  return true;
}

void DeviceSession::SetTrajectory(const hss::haptic::Trajectory& t)
{
  if (this->Virtual)
  {
    this->Virtual->SetTrajectory(t);
  }
}

void DeviceSession::SetFilter(const hss::response::ForceMapSettings& s)
{
  if (this->Filter)
  {
    this->Filter->Set(s);
  }
  if (std::isfinite(s.ForceThreshold) && s.ForceThreshold > 0)
  {
    this->Limit = s.ForceThreshold;
    if (this->Loop)
    {
      this->Loop->SetMaxForce(s.ForceThreshold);
    }
  }
}

hss::response::ForceMapSettings DeviceSession::GetFilter() const
{
  return this->Filter ? this->Filter->Get() : hss::response::ForceMapSettings{};
}

bool DeviceSession::Start()
{
  return this->Haptics && this->Loop && this->Loop->Start();
}

void DeviceSession::Stop()
{
  if (this->Loop && this->Loop->Running())
  {
    this->Loop->Stop();
  }
}

void DeviceSession::Publish(hss::haptic::SimulationState s)
{
  s.ForceLimit = this->Limit.load(std::memory_order_relaxed);
  if (hss::haptic::HapticLink* l = this->Link())
  {
    l->PublishSimulation(s);
  }
}

hss::haptic::LoopState DeviceSession::Latest(double poseTime) const
{
  if (hss::haptic::HapticLink* l = this->Link())
  {
    return l->Latest();
  }
  // No loop: the virtual device's pose, and no force.
  hss::haptic::LoopState s{};
  hss::haptic::DevicePose pose;
  const double t = poseTime >= 0 ? poseTime : this->PoseTime.load(std::memory_order_relaxed);
  if (this->Virtual && this->Virtual->Read(t, pose) == hss::haptic::DeviceStatus::Ok)
  {
    s.Pose = pose;
    s.Status = hss::haptic::DeviceStatus::Ok;
  }
  return s;
}

hss::haptic::LoopStatistics DeviceSession::Statistics() const
{
  hss::haptic::HapticLink* l = this->Link();
  return l ? l->Statistics() : hss::haptic::LoopStatistics{};
}

double DeviceSession::MaxForce() const
{
  if (this->Client)
  {
    return std::min(this->Client->MaxForce(), this->Limit.load());
  }
  return this->Loop ? this->Loop->MaxForce() : this->Limit.load();
}

double DeviceSession::HardMaxForce() const
{
  if (this->Client)
  {
    return this->Client->MaxForce();
  }
  return this->Loop ? this->Loop->HardMaxForce() : 0.0;
}

double DeviceSession::RateHz() const
{
  return this->Loop ? this->Loop->Config().RateHz : 1000.0;
}

double DeviceSession::LastTickStamp() const
{
  if (!this->Loop || this->Client || !this->Loop->Running())
  {
    return -1;
  }
  const double origin = this->Loop->ClockOrigin();
  const hss::haptic::LoopState s = this->Loop->Latest();
  return origin > 0 && s.Tick > 0 ? origin + s.Time : -1.0;
}

std::string DeviceSession::LinkError() const
{
  if (this->Client && !this->Client->Connected())
  {
    return this->Client->LastError();
  }
  return {};
}

std::vector<std::string> DeviceSession::MissingParts()
{
#ifdef HSS_HAVE_HIDAPI
  return {};
#else
  return { "hidapi (hardware haptic devices and the SpaceMouse; the virtual device only)" };
#endif
}

double DeviceSession::Twist(const double q[4])
{
  if (!(std::isfinite(q[0]) && std::isfinite(q[2])) || (q[0] == 0 && q[2] == 0))
  {
    return 0;
  }
  // q and -q are one rotation: take w >= 0 so the angle lies in (-pi, pi].
  const double sign = q[0] < 0 ? -1.0 : 1.0;
  return 2.0 * std::atan2(sign * q[2], sign * q[0]);
}

void DeviceSession::Poll(double nowSeconds)
{
  if (this->Client)
  {
    this->Client->Poll(nowSeconds);
  }
}
} // namespace hss::app
