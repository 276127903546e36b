// hss haptic-server [--name SHM] [--virtual TRAJ.csv | --path HIDPATH]
//   [--device-config FILE] [--rate HZ] [--seconds S] [--mode local|interpolate] [--max-force N]
//   [--watchdog-timeout S] [--watchdog-ramp S] [--no-realtime] [--json]
// Runs a device and the haptic loop in this process and serves them to a
// simulation through the shared memory segment SHM (hssHapticShm.h), until
// SIGINT/SIGTERM or S seconds. The segment is removed on the way out. The
// watchdog (default 5 ms + 5 ms ramp) takes the force to zero 10 ms after the
// client's last publication; a client that dies is replaced by the next one.
#include "hssCliUtil.h"
#include "hssCommands.h"

#include "hssHapticCli.h"
#include "hssHapticDevice.h"
#include "hssHapticLoop.h"
#include "hssHapticShm.h"
#include "hssWoodenHaptics.h"
#ifdef HSS_HAVE_HIDAPI
#include "hssHidDevice.h"
#endif

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <thread>

namespace
{
using namespace hss::haptic;

volatile std::sig_atomic_t StopRequested = 0;

extern "C" void OnStopSignal(int)
{
  StopRequested = 1;
}

int Fail(const std::string& msg)
{
  return cli::Fail("haptic-server", msg);
}

/// Seconds as the options take them ("0.005").
std::string Seconds(double s)
{
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", s);
  return buf;
}
} // namespace

int hssCmdHapticServer(int argc, char** argv)
{
  hss::cli::Args args(argc, argv);
  const bool asJson = args.Flag("json");
  const bool noRealTime = args.Flag("no-realtime");
  const std::string name = args.Value("name", DefaultShmName);
  const std::string path = args.Value("path");
  const std::string virt = args.Value("virtual");
  const std::string configPath = args.Value("device-config");
  const std::string rateText = args.Value("rate", "1000");
  const std::string secondsText = args.Value("seconds", "0");
  const std::string modeText = args.Value("mode", "local");
  const std::string maxForceText = args.Value("max-force", "-1");
  const std::string watchdogText = args.Value("watchdog-timeout", Seconds(ServerWatchdogTimeout));
  const std::string rampText = args.Value("watchdog-ramp", Seconds(ServerWatchdogRampDown));
  if (!args.UnknownOption().empty() || !args.Rest().empty())
  {
    return cli::UsageError("haptic-server", args.UnknownOption(),
      "hss haptic-server [--name SHM] [--virtual TRAJ.csv | --path HIDPATH] "
      "[--device-config FILE] [--rate HZ] "
      "[--seconds S] [--mode local|interpolate] [--max-force N] [--watchdog-timeout S] "
      "[--watchdog-ramp S] [--no-realtime] [--json]");
  }
  LoopConfig cfg;
  double seconds = 0;
  if (!cli::ParseNumber(rateText, 1, 10000, cfg.RateHz))
  {
    return Fail("--rate must be a number in [1, 10000] Hz, got '" + rateText + "'");
  }
  if (!cli::ParseNumber(secondsText, 0, 1e7, seconds))
  {
    return Fail(
      "--seconds must be a number >= 0 (0: until SIGINT/SIGTERM), got '" + secondsText + "'");
  }
  if (!ParseForceMode(modeText, cfg.Mode))
  {
    return Fail("--mode must be 'local' or 'interpolate', got '" + modeText + "'");
  }
  if (!cli::ParseNumber(maxForceText, -1, 1e6, cfg.MaxForce))
  {
    return Fail("--max-force must be a number of newtons (< 0: the device's limit), got '" +
      maxForceText + "'");
  }
  // The server's watchdog is tighter than the in-process default: a client is
  // a separate process that may crash, so the force must go soon after.
  if (!cli::ParseNumber(watchdogText, 1e-4, 10, cfg.WatchdogTimeout))
  {
    return Fail("--watchdog-timeout must be a number of seconds in [0.0001, 10] (default " +
      Seconds(ServerWatchdogTimeout) + "), got '" + watchdogText + "'");
  }
  if (!cli::ParseNumber(rampText, 0, 10, cfg.WatchdogRampDown))
  {
    return Fail("--watchdog-ramp must be a number of seconds in [0, 10] (0: cut at once; "
                "default " +
      Seconds(ServerWatchdogRampDown) + "), got '" + rampText + "'");
  }
  cfg.RealTimePriority = !noRealTime;
  if (!path.empty() && !virt.empty())
  {
    return Fail("give either --path or --virtual, not both");
  }
  std::string shmName, error;
  if (!NormalizeShmName(name, shmName, error))
  {
    return Fail(error);
  }
  woodenhaptics::Config deviceConfig = woodenhaptics::DefaultConfig();
  if (!configPath.empty() && !woodenhaptics::LoadConfig(configPath, deviceConfig, error))
  {
    return Fail(error);
  }

  // The device.
  std::unique_ptr<Device> device;
  if (!virt.empty())
  {
    Trajectory tr;
    if (!tr.Load(virt, error))
    {
      return Fail(error);
    }
    auto v = std::make_unique<VirtualDevice>();
    v->SetTrajectory(tr);
    device = std::move(v);
  }
  else
  {
#ifdef HSS_HAVE_HIDAPI
    HidOpenOptions options;
    options.WoodenHaptics = deviceConfig;
    auto hid = OpenHidDeviceOrFirst(path, error, options);
    if (!hid)
    {
      return Fail(error);
    }
    device = std::move(hid);
#else
    return Fail("built without hidapi: only --virtual is available");
#endif
  }

  // From here on a signal ends the server cleanly, never half way.
  struct sigaction sa = {};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  HapticLoop loop(device.get(), cfg);
  HapticServer server;
  std::string note;
  if (!server.Open(shmName, loop, error, &note))
  {
    return Fail(error);
  }
  if (!note.empty())
  {
    std::fprintf(stderr, "hss haptic-server: %s\n", note.c_str());
  }
  const double offAfter = cfg.WatchdogTimeout + cfg.WatchdogRampDown;
  if (offAfter > 0.010 + 1e-12)
  {
    std::fprintf(stderr,
      "hss haptic-server: warning: --watchdog-timeout + --watchdog-ramp = %g ms: a silent or "
      "crashed client keeps its force for more than 10 ms\n",
      offAfter * 1e3);
  }

  loop.Start();
  server.SetRunning();
  const DeviceInfo info = device->Info();
  std::fprintf(stderr,
    "hss haptic-server: serving '%s' (pid %d, device %s '%s', %g Hz, max force %g N, "
    "watchdog %g ms + %g ms ramp: publish at %g Hz or more)\n",
    shmName.c_str(), int(getpid()), info.Driver.c_str(), info.Name.c_str(), cfg.RateHz,
    loop.MaxForce(), cfg.WatchdogTimeout * 1e3, cfg.WatchdogRampDown * 1e3,
    std::ceil(1.0 / (0.8 * cfg.WatchdogTimeout)));
  std::fflush(stderr);

  const auto t0 = std::chrono::steady_clock::now();
  const char* why = "time";
  for (;;)
  {
    if (StopRequested)
    {
      why = "signal";
      break;
    }
    if (seconds > 0 &&
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >= seconds)
    {
      break;
    }
    server.Update();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const double ran = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  server.Close(); // stops the loop (zero force last), removes the segment
  const LoopStatistics st = loop.Statistics();
  const std::string lastError = loop.LastError();
  if (asJson)
  {
    const std::string out =
      hss::cli::JsonText(hss::cli::JsonObject({ { "name", Json::Value(shmName) },
        { "driver", Json::Value(info.Driver) }, { "stopped_by", Json::Value(why) },
        { "seconds", hss::cli::JsonNumber(ran) }, { "rate_hz", hss::cli::JsonNumber(cfg.RateHz) },
        { "achieved_rate_hz", hss::cli::JsonNumber(st.RateHz) },
        { "watchdog_timeout_s", hss::cli::JsonNumber(cfg.WatchdogTimeout) },
        { "watchdog_ramp_s", hss::cli::JsonNumber(cfg.WatchdogRampDown) },
        { "ticks", hss::cli::JsonNumber(double(st.Ticks)) },
        { "period_p50_us", hss::cli::JsonNumber(st.PeriodP50Us) },
        { "period_p99_us", hss::cli::JsonNumber(st.PeriodP99Us) },
        { "period_p999_us", hss::cli::JsonNumber(st.PeriodP999Us) },
        { "period_max_us", hss::cli::JsonNumber(st.PeriodMaxUs) },
        { "overruns", hss::cli::JsonNumber(double(st.Overruns)) },
        { "realtime", Json::Value(st.RealTime) },
        { "watchdog_trips", hss::cli::JsonNumber(double(st.WatchdogTrips)) },
        { "device_errors", hss::cli::JsonNumber(double(st.DeviceErrors)) },
        { "non_finite_forces", hss::cli::JsonNumber(double(st.NonFiniteForces)) },
        { "stalled_simulation_reads", hss::cli::JsonNumber(double(st.StalledSimulationReads)) },
        { "last_error", Json::Value(lastError) } }));
    std::printf("%s\n", out.c_str());
  }
  std::fprintf(stderr, "hss haptic-server: stopped by %s after %.3f s, %llu ticks (%.1f Hz)\n", why,
    ran, (unsigned long long)st.Ticks, st.RateHz);
  return 0;
}
