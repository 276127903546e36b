// hss bench haptic [--seconds S] [--rate HZ] [--json] [--out FILE]:
// the haptic loop's wall-clock rate and period percentiles with a loaded
// simulation thread, the cost of one tick, and the stiffness at which a
// 1-DOF virtual wall goes unstable (force every tick vs 30 Hz interpolated).
#include "hssCliUtil.h"
#include "hssCommands.h"

#include "hssHapticBench.h"
#include "hssHapticCli.h"
#include "hssHapticJson.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <thread>

namespace
{
namespace json = hss::haptic::json;
using namespace hss::haptic;

int Fail(const std::string& msg)
{
  return cli::Fail("bench haptic", msg);
}
} // namespace

int hssCmdBenchHaptic(int argc, char** argv)
{
  hss::cli::Args args(argc, argv);
  const bool asJson = args.Flag("json");
  const std::string outPath = args.Value("out");
  const std::string secondsText = args.Value("seconds", "10");
  const std::string rateText = args.Value("rate", "1000");
  if (!args.UnknownOption().empty() || !args.Rest().empty())
  {
    return cli::UsageError("bench haptic", args.UnknownOption(),
      "hss bench haptic [--seconds S] [--rate HZ] [--json] [--out F]");
  }
  double seconds = 0, rate = 0;
  if (!cli::ParseNumber(secondsText, 0, 600, seconds) || !(seconds > 0))
  {
    return Fail("--seconds must be a number in (0, 600], got '" + secondsText + "'");
  }
  if (!cli::ParseNumber(rateText, 10, 20000, rate))
  {
    return Fail("--rate must be a number in [10, 20000], got '" + rateText + "'");
  }

  // 1. Wall clock: the loop thread with a virtual device on a trajectory and
  // a simulation thread that computes for ~20 ms of every 33 ms frame.
  VirtualDevice dev;
  Trajectory tr;
  std::string error;
  tr.Parse("t,x,y,z\n0,0,0,0.01\n2,0.02,0,-0.01\n4,0,0,0.01\n600,0,0,0.01\n", error);
  dev.SetTrajectory(tr);
  LoopConfig cfg;
  cfg.RateHz = rate;
  HapticLoop loop(&dev, cfg);
  std::atomic<bool> stop{ false };
  std::atomic<uint64_t> frames{ 0 };
  std::thread sim(
    [&]
    {
      volatile double sink = 0;
      auto next = std::chrono::steady_clock::now();
      while (!stop)
      {
        const auto busyUntil = next + std::chrono::milliseconds(20);
        double acc = 0;
        while (std::chrono::steady_clock::now() < busyUntil)
        {
          for (int i = 1; i < 2000; ++i)
          {
            acc += std::sqrt(double(i)) * 1e-9;
          }
        }
        sink = sink + acc;
        SimulationState s;
        s.NumContacts = 1;
        s.Contacts[0] = ContactPlane{ { 0, 0, 0 }, { 0, 0, 1 }, 300, 1 };
        loop.PublishSimulation(s);
        frames.fetch_add(1);
        next += std::chrono::microseconds(33333);
        std::this_thread::sleep_until(next);
      }
    });
  loop.Start();
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  loop.Stop();
  stop = true;
  sim.join();
  const LoopStatistics st = loop.Statistics();

  // 2. Cost of one tick and 3. the wall, both on a logical clock.
  const double tickNs = TickCostNs();
  WallParams wp;
  const double kLocal = WallStabilityLimit(ForceMode::Local, wp);
  const double kInterp = WallStabilityLimit(ForceMode::Interpolate, wp);
  const double p2p100 = WallPeakToPeak(ForceMode::Interpolate, 100.0, wp);

  const std::string out = json::Object({
    { "seconds", json::Num(st.Seconds) },
    { "nominal_rate_hz", json::Num(rate) },
    { "rate_hz", json::Num(st.RateHz) },
    { "ticks", json::Num(double(st.Ticks)) },
    { "period_us",
      json::Object({ { "p50", json::Num(st.PeriodP50Us) }, { "p99", json::Num(st.PeriodP99Us) },
        { "p99.9", json::Num(st.PeriodP999Us) }, { "max", json::Num(st.PeriodMaxUs) } }) },
    { "overruns", json::Num(double(st.Overruns)) },
    { "overrun_definition", json::Str("period > 1.5 x nominal") },
    { "realtime_priority", json::Bool(st.RealTime) },
    { "simulation_frames", json::Num(double(frames.load())) },
    { "watchdog_trips", json::Num(double(st.WatchdogTrips)) },
    { "tick_ns", json::Num(std::round(tickNs)) },
    { "filter", json::Str(DefaultFilterIsForceMap() ? "force-map" : "clamp") },
    { "wall",
      json::Object({ { "mass_kg", json::Num(wp.Mass) },
        { "damping_ns_per_m", json::Num(wp.Damping) }, { "user_force_n", json::Num(wp.UserForce) },
        { "haptic_rate_hz", json::Num(wp.LoopRateHz) },
        { "simulation_rate_hz", json::Num(wp.SimRateHz) },
        { "passivity_bound_n_per_m", json::Num(2 * wp.Damping * wp.LoopRateHz) },
        { "max_stable_stiffness_n_per_m",
          json::Object({ { "local", json::Num(std::round(kLocal)) },
            { "interpolate", json::Num(std::round(kInterp)) } }) },
        { "interpolate_peak_to_peak_mm_at_100_n_per_m",
          json::Num(std::round(p2p100 * 1e4) / 10) } }) },
  });
  if (!outPath.empty())
  {
    std::ofstream f(outPath);
    if (!(f << out << "\n"))
    {
      return Fail("cannot write '" + outPath + "'");
    }
  }
  if (asJson || outPath.empty())
  {
    std::printf("%s\n", out.c_str());
  }
  return 0;
}
