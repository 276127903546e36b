#include "hssDeviceSession.h"

#ifdef HSS_HAVE_HIDAPI
#include "hssHidDevice.h"
#endif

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

void DeviceSession::Open(bool useHardware, const hss::response::ForceMapSettings& filter,
  std::string& description, bool haptics)
{
  this->Haptics = haptics;
  this->PoseTime = 0;
  if (!haptics)
  {
    useHardware = false;
  }
  this->Stop();
  this->Loop.reset();
  this->Owned.reset();
  this->Virtual = nullptr;
  description.clear();
#ifdef HSS_HAVE_HIDAPI
  if (useHardware)
  {
    std::string error;
    for (const auto& info : hss::haptic::EnumerateHidDevices(&error))
    {
      auto dev = hss::haptic::OpenHidDevice(info.Path, error);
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
#endif
  if (!this->Owned)
  {
    hss::haptic::DeviceLimits limits;
    limits.MaxForce = filter.ForceThreshold;
    auto v = std::make_unique<hss::haptic::VirtualDevice>(limits, true);
    this->Virtual = v.get();
    this->Owned = std::move(v);
    description = haptics ? "virtual device (mouse / script)"
                          : "no haptic device (scene device: none): the tool follows the mouse / "
                            "script, no haptic thread";
  }
  hss::haptic::LoopConfig cfg;
  cfg.MaxForce = filter.ForceThreshold;
  cfg.CommonForce = filter.CommonForce;
  this->Loop = std::make_unique<hss::haptic::HapticLoop>(this->Owned.get(), cfg);
  auto f = std::make_unique<LiveForceMap>(filter);
  this->Filter = f.get();
  this->Loop->SetFilter(std::move(f));
  this->NextTick = 0;
  this->Ticks = 0;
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
}

hss::response::ForceMapSettings DeviceSession::GetFilter() const
{
  return this->Filter ? this->Filter->Get() : hss::response::ForceMapSettings{};
}

bool DeviceSession::Start()
{
  return this->Haptics && this->Loop && this->Loop->Start();
}

hss::haptic::LoopState DeviceSession::Latest() const
{
  if (this->Haptics)
  {
    return this->Loop->Latest();
  }
  // No loop: the virtual device's pose, and no force.
  hss::haptic::LoopState s{};
  hss::haptic::DevicePose pose;
  if (this->Virtual && this->Virtual->Read(this->PoseTime, pose) == hss::haptic::DeviceStatus::Ok)
  {
    s.Pose = pose;
  }
  return s;
}

void DeviceSession::Stop()
{
  if (this->Loop && this->Loop->Running())
  {
    this->Loop->Stop();
  }
}
} // namespace hss::app
