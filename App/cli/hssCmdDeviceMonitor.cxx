// hss device-monitor [--path HIDPATH | --virtual TRAJ.csv] --seconds S
//   [--rate HZ] [--force FX,FY,FZ] [--device-config FILE] [--json]:
// samples of a device's pose. A virtual device is sampled on a logical clock
// (no waiting); a HID device in real time at --rate (default 100 Hz).
// With --force, the haptic loop runs on the device and commands that force
// (N, device frame) all along, through its safety chain (ramp-in, clamp to
// the device's maximum, watchdog); every sample then carries the force sent
// to the device in its tick ("device_force").
#include "hssCliUtil.h"
#include "hssCommands.h"

#include "hssHapticCli.h"
#include "hssHapticDevice.h"
#include "hssHapticLoop.h"
#include "hssWoodenHaptics.h"
#ifdef HSS_HAVE_HIDAPI
#include "hssHidDevice.h"
#endif

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <thread>

namespace
{
using namespace hss::haptic;

Json::Value Sample(double t, const DevicePose& p, DeviceStatus status,
  const std::vector<double>* raw, const double* deviceForce = nullptr,
  const std::vector<double>* currents = nullptr)
{
  Json::Value kv = hss::cli::JsonObject({ { "t", hss::cli::JsonNumber(t) },
    { "status", Json::Value(ToString(status)) }, { "position", hss::cli::JsonArray(p.Position, 3) },
    { "orientation", hss::cli::JsonArray(p.Orientation, 4) },
    { "buttons", hss::cli::JsonNumber(p.Buttons) } });
  if (raw)
  {
    kv["raw"] = hss::cli::JsonArray(*raw);
    kv["raw_axes"] = hss::cli::JsonArray(*raw); // the name before "raw"
  }
  if (deviceForce)
  {
    kv["device_force"] = hss::cli::JsonArray(deviceForce, 3);
  }
  if (currents)
  {
    kv["currents_ma"] = hss::cli::JsonArray(*currents);
  }
  return kv;
}

/// "FX,FY,FZ": three finite numbers.
bool ParseForce(const std::string& text, double f[3])
{
  size_t at = 0;
  for (int i = 0; i < 3; ++i)
  {
    const size_t comma = text.find(',', at);
    if ((i < 2) != (comma != std::string::npos))
    {
      return false;
    }
    const std::string part = text.substr(at, i < 2 ? comma - at : std::string::npos);
    if (!cli::ParseNumber(part, -1e6, 1e6, f[i]))
    {
      return false;
    }
    at = comma + 1;
  }
  return true;
}

/// The loop's configuration for a commanded force: the force itself is the
/// "simulation force" (interpolation mode), held constant by a publisher.
LoopConfig ForceLoopConfig()
{
  LoopConfig cfg;
  cfg.Mode = ForceMode::Interpolate;
  return cfg;
}

SimulationState ForceState(const double f[3])
{
  SimulationState s;
  s.Force[0] = f[0], s.Force[1] = f[1], s.Force[2] = f[2];
  return s;
}

Json::Value LimitsJson(const DeviceLimits& l)
{
  return hss::cli::JsonObject({ { "max_force", hss::cli::JsonNumber(l.MaxForce) },
    { "workspace_radius", hss::cli::JsonNumber(l.WorkspaceRadius) },
    { "max_stiffness", hss::cli::JsonNumber(l.MaxStiffness) } });
}

int Fail(const std::string& msg)
{
  return cli::Fail("device-monitor", msg);
}
} // namespace

int hssCmdDeviceMonitor(int argc, char** argv)
{
  hss::cli::Args args(argc, argv);
  const bool asJson = args.Flag("json");
  const std::string path = args.Value("path");
  const std::string virt = args.Value("virtual");
  const std::string secondsText = args.Value("seconds", "1");
  const std::string rateText = args.Value("rate", "100");
  const std::string forceText = args.Value("force");
  const std::string configPath = args.Value("device-config");
  if (!args.UnknownOption().empty() || !args.Rest().empty())
  {
    return cli::UsageError("device-monitor", args.UnknownOption(),
      "hss device-monitor [--path HIDPATH | --virtual TRAJ.csv] --seconds S [--rate HZ] "
      "[--force FX,FY,FZ] [--device-config FILE] [--json]");
  }
  double force[3] = { 0, 0, 0 };
  const bool withForce = !forceText.empty();
  if (withForce && !ParseForce(forceText, force))
  {
    return Fail("--force must be three numbers of newtons, FX,FY,FZ, got '" + forceText + "'");
  }
  double seconds = 0, rate = 0;
  if (!cli::ParseNumber(secondsText, 0, 3600, seconds) || !(seconds > 0))
  {
    return Fail("--seconds must be a number in (0, 3600], got '" + secondsText + "'");
  }
  if (!cli::ParseNumber(rateText, 0, 10000, rate) || !(rate > 0))
  {
    return Fail("--rate must be a number in (0, 10000], got '" + rateText + "'");
  }
  if (!path.empty() && !virt.empty())
  {
    return Fail("give either --path or --virtual, not both");
  }
  woodenhaptics::Config deviceConfig = woodenhaptics::DefaultConfig();
  if (!configPath.empty())
  {
    std::string error;
    if (!woodenhaptics::LoadConfig(configPath, deviceConfig, error))
    {
      return Fail(error);
    }
  }
  std::vector<Json::Value> samples;
  Json::Value deviceJson;
  Json::Value countersJson; // null without a HID device
  const int n = int(seconds * rate) + 1;
  if (!virt.empty())
  {
    Trajectory tr;
    std::string error;
    if (!tr.Load(virt, error))
    {
      return Fail(error);
    }
    VirtualDevice dev;
    dev.SetTrajectory(tr);
    if (withForce)
    {
      // The loop on a logical clock at its rate, sampled at --rate.
      HapticLoop loop(&dev, ForceLoopConfig());
      loop.SetFilter(std::make_unique<ClampFilter>(dev.Limits().MaxForce));
      const double period = 1.0 / loop.Config().RateHz;
      long long tick = 0;
      for (int i = 0; i < n; ++i)
      {
        const double t = i / rate;
        for (; tick * period <= t + 1e-12; ++tick)
        {
          loop.PublishSimulation(ForceState(force));
          loop.Tick(tick * period);
        }
        const LoopState st = loop.Latest();
        samples.push_back(Sample(t, st.Pose, st.Status, nullptr, st.DeviceForce));
      }
    }
    else
    {
      for (int i = 0; i < n; ++i)
      {
        const double t = i / rate;
        DevicePose p;
        const DeviceStatus st = dev.Read(t, p);
        samples.push_back(Sample(t, p, st, nullptr));
      }
    }
    deviceJson = hss::cli::JsonObject({ { "driver", Json::Value("virtual") },
      { "path", Json::Value(virt) }, { "limits", LimitsJson(dev.Limits()) } });
  }
  else
  {
#ifdef HSS_HAVE_HIDAPI
    std::string error;
    HidOpenOptions options;
    options.WoodenHaptics = deviceConfig;
    auto dev = OpenHidDeviceOrFirst(path, error, options);
    if (!dev)
    {
      return Fail(error);
    }
    const DeviceInfo info = dev->Info();
    if (withForce && !dev->CanOutputForce())
    {
      return Fail("--force: the " + info.Driver + " device '" + info.Name + "' at " + info.Path +
        " has no actuators (it cannot output force)");
    }
    deviceJson = hss::cli::JsonObject({ { "driver", Json::Value(info.Driver) },
      { "vendor_id", hss::cli::JsonNumber(info.VendorId) },
      { "product_id", hss::cli::JsonNumber(info.ProductId) }, { "path", Json::Value(info.Path) },
      { "name", Json::Value(info.Name) }, { "limits", LimitsJson(dev->Limits()) } });
    auto* wooden = dynamic_cast<WoodenHapticsDevice*>(dev.get());
    std::unique_ptr<HapticLoop> loop;
    std::atomic<bool> publishStop{ false };
    std::thread publisher;
    if (withForce)
    {
      loop = std::make_unique<HapticLoop>(dev.get(), ForceLoopConfig());
      loop->SetFilter(std::make_unique<ClampFilter>(dev->Limits().MaxForce));
      loop->PublishSimulation(ForceState(force));
      publisher = std::thread(
        [&]
        {
          while (!publishStop)
          {
            loop->PublishSimulation(ForceState(force));
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
          }
        });
      loop->Start();
    }
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i)
    {
      std::this_thread::sleep_until(t0 + std::chrono::duration<double>(i / rate));
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const std::vector<double> raw = dev->RawAxes();
      std::vector<double> currents;
      if (wooden)
      {
        int16_t mA[3];
        wooden->LastCurrents(mA);
        currents = { double(mA[0]), double(mA[1]), double(mA[2]) };
      }
      if (loop)
      {
        const LoopState st = loop->Latest();
        samples.push_back(
          Sample(t, st.Pose, st.Status, &raw, st.DeviceForce, wooden ? &currents : nullptr));
      }
      else
      {
        DevicePose pose;
        const DeviceStatus st = dev->Read(t, pose);
        samples.push_back(Sample(t, pose, st, &raw));
      }
    }
    if (loop)
    {
      loop->Stop(); // its last command is zero force
      publishStop = true;
      publisher.join();
    }
    const HidCounters c = dev->Counters();
    countersJson = hss::cli::JsonObject({ { "reports", hss::cli::JsonNumber(double(c.Reports)) },
      { "rejected", hss::cli::JsonNumber(double(c.Rejected)) },
      { "ignored", hss::cli::JsonNumber(double(c.Ignored)) },
      { "read_errors", hss::cli::JsonNumber(double(c.ReadErrors)) } });
    dev->Close();
#else
    return Fail("built without hidapi: only --virtual is available");
#endif
  }
  if (asJson)
  {
    Json::Value out = hss::cli::JsonObject({ { "device", deviceJson },
      { "rate_hz", hss::cli::JsonNumber(rate) }, { "counters", countersJson } });
    if (withForce)
    {
      out["commanded_force"] = hss::cli::JsonArray(force, 3);
    }
    out["samples"] = Json::Value(Json::arrayValue);
    for (const Json::Value& sample : samples)
    {
      out["samples"].append(sample);
    }
    std::printf("%s\n", hss::cli::JsonText(out, true).c_str());
  }
  else
  {
    for (const auto& s : samples)
    {
      std::printf("%s\n", hss::cli::JsonText(s).c_str()); // one sample per line
    }
  }
  return 0;
}
