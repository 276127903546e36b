// hss device-monitor [--path HIDPATH | --virtual TRAJ.csv] --seconds S
//   [--rate HZ] [--json]: samples of a device's pose.
// A virtual device is sampled on a logical clock (no waiting); a HID device
// in real time at --rate (default 100 Hz).
#include "hssCliUtil.h"
#include "hssCommands.h"

#include "hssHapticCli.h"
#include "hssHapticDevice.h"
#include "hssHapticJson.h"
#ifdef HSS_HAVE_HIDAPI
#include "hssHidDevice.h"
#endif

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <thread>

namespace
{
namespace json = hss::haptic::json;
using namespace hss::haptic;

std::string Sample(
  double t, const DevicePose& p, DeviceStatus status, const std::vector<double>* raw)
{
  std::vector<std::pair<std::string, std::string>> kv = { { "t", json::Num(t) },
    { "status", json::Str(ToString(status)) }, { "position", json::Array(p.Position, 3) },
    { "orientation", json::Array(p.Orientation, 4) }, { "buttons", json::Num(p.Buttons) } };
  if (raw)
  {
    kv.emplace_back("raw_axes", json::Array(*raw));
  }
  return json::Object(kv);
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
  if (!args.UnknownOption().empty() || !args.Rest().empty())
  {
    return cli::UsageError("device-monitor", args.UnknownOption(),
      "hss device-monitor [--path HIDPATH | --virtual TRAJ.csv] --seconds S [--rate HZ] [--json]");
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
  std::vector<std::string> samples;
  std::string deviceJson;
  std::string countersJson = "null";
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
    for (int i = 0; i < n; ++i)
    {
      const double t = i / rate;
      DevicePose p;
      const DeviceStatus st = dev.Read(t, p);
      samples.push_back(Sample(t, p, st, nullptr));
    }
    deviceJson = json::Object({ { "driver", json::Str("virtual") }, { "path", json::Str(virt) } });
  }
  else
  {
#ifdef HSS_HAVE_HIDAPI
    std::string error;
    auto dev = OpenHidDeviceOrFirst(path, error);
    if (!dev)
    {
      return Fail(error);
    }
    const DeviceInfo info = dev->Info();
    deviceJson = json::Object({ { "driver", json::Str(info.Driver) },
      { "vendor_id", json::Num(info.VendorId) }, { "product_id", json::Num(info.ProductId) },
      { "path", json::Str(info.Path) }, { "name", json::Str(info.Name) } });
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i)
    {
      std::this_thread::sleep_until(t0 + std::chrono::duration<double>(i / rate));
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      DevicePose pose;
      const DeviceStatus st = dev->Read(t, pose);
      const std::vector<double> raw = dev->RawAxes();
      samples.push_back(Sample(t, pose, st, &raw));
    }
    const HidCounters c = dev->Counters();
    countersJson = json::Object({ { "reports", json::Num(double(c.Reports)) },
      { "rejected", json::Num(double(c.Rejected)) }, { "ignored", json::Num(double(c.Ignored)) },
      { "read_errors", json::Num(double(c.ReadErrors)) } });
    dev->Close();
#else
    return Fail("built without hidapi: only --virtual is available");
#endif
  }
  if (asJson)
  {
    std::string out = "{\"device\": " + deviceJson + ", \"rate_hz\": " + json::Num(rate) +
      ", \"counters\": " + countersJson + ", \"samples\": [";
    for (size_t i = 0; i < samples.size(); ++i)
    {
      out += (i ? ",\n  " : "\n  ") + samples[i];
    }
    out += "]}";
    std::printf("%s\n", out.c_str());
  }
  else
  {
    for (const auto& s : samples)
    {
      std::printf("%s\n", s.c_str());
    }
  }
  return 0;
}
