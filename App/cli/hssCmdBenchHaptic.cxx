// hss bench haptic [--seconds S] [--rate HZ] [--json] [--out FILE]:
// the haptic loop's wall-clock rate and period percentiles with a loaded
// simulation thread, the cost of one tick, and the stiffness at which a
// 1-DOF virtual wall goes unstable (force every tick vs 30 Hz interpolated).
#include "hssCliUtil.h"
#include "hssCommands.h"

#include "hssHapticBench.h"
#include "hssHapticCli.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <thread>

namespace
{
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

  const std::string out = hss::cli::JsonText(
    hss::cli::JsonObject({
      { "seconds", hss::cli::JsonNumber(st.Seconds) },
      { "nominal_rate_hz", hss::cli::JsonNumber(rate) },
      { "rate_hz", hss::cli::JsonNumber(st.RateHz) },
      { "ticks", hss::cli::JsonNumber(double(st.Ticks)) },
      { "period_us",
        hss::cli::JsonObject({ { "p50", hss::cli::JsonNumber(st.PeriodP50Us) },
          { "p99", hss::cli::JsonNumber(st.PeriodP99Us) },
          { "p99.9", hss::cli::JsonNumber(st.PeriodP999Us) },
          { "max", hss::cli::JsonNumber(st.PeriodMaxUs) } }) },
      { "overruns", hss::cli::JsonNumber(double(st.Overruns)) },
      { "overrun_definition", Json::Value("period > 1.5 x nominal") },
      { "realtime_priority", Json::Value(st.RealTime) },
      { "simulation_frames", hss::cli::JsonNumber(double(frames.load())) },
      { "watchdog_trips", hss::cli::JsonNumber(double(st.WatchdogTrips)) },
      { "tick_ns", hss::cli::JsonNumber(std::round(tickNs)) },
      { "filter", Json::Value(DefaultFilterIsForceMap() ? "force-map" : "clamp") },
      { "wall",
        hss::cli::JsonObject({ { "mass_kg", hss::cli::JsonNumber(wp.Mass) },
          { "damping_ns_per_m", hss::cli::JsonNumber(wp.Damping) },
          { "user_force_n", hss::cli::JsonNumber(wp.UserForce) },
          { "haptic_rate_hz", hss::cli::JsonNumber(wp.LoopRateHz) },
          { "simulation_rate_hz", hss::cli::JsonNumber(wp.SimRateHz) },
          { "passivity_bound_n_per_m", hss::cli::JsonNumber(2 * wp.Damping * wp.LoopRateHz) },
          { "max_stable_stiffness_n_per_m",
            hss::cli::JsonObject({ { "local", hss::cli::JsonNumber(std::round(kLocal)) },
              { "interpolate", hss::cli::JsonNumber(std::round(kInterp)) } }) },
          { "interpolate_peak_to_peak_mm_at_100_n_per_m",
            hss::cli::JsonNumber(std::round(p2p100 * 1e4) / 10) } }) },
    }),
    true);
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
