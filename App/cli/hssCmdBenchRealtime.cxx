// hss bench realtime [--data DIR] [--seconds S] [--json OUT] [--quick] [--size WxH]
//                    [--scene SCENE.json [--script SESSION.csv]]
// The training scene with the tool in contact (or SCENE driven by SESSION,
// e.g. the excision scene with its scripted cut: the figures while cutting),
// run by the app itself
// (`hss-app --headless --realtime`, the window rendering offscreen as fast
// as it can) in three runs: the physics paused (the renderer's own floor,
// render_rate_idle_hz), the physics running, and the physics running with a
// 500 ms GUI stall. Before them, in the same run, the anchor: a bare 1 kHz
// SCHED_FIFO clock_nanosleep loop (bare_loop_period_us). The JSON has the
// running session's figures, the idle rate, the anchor, the stall run's and
// the targets of the physics-thread work, met or missed.
#include "hssCliUtil.h"
#include "hssCommands.h"

#include "hssCollisionKernel.h"
#include "hssHapticCli.h"
#include "hssHapticLoop.h"
#include "hssPhysicsRunner.h"
#include "hssSimulation.h"

#include <vtk_jsoncpp.h>

#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace
{
std::string SelfDir()
{
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0)
  {
    return ".";
  }
  const std::string exe(buf, static_cast<size_t>(n));
  return exe.substr(0, exe.rfind('/'));
}

std::string Quote(const std::string& s)
{
  std::string q = "'";
  for (char c : s)
  {
    q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  }
  return q + "'";
}

/// The anchor: a 1 kHz loop that does nothing but sleep to absolute
/// deadlines with SCHED_FIFO (when granted), the haptic loop's skeleton.
Json::Value BareLoop(double seconds, bool& realTime)
{
  sched_param sp{};
  sp.sched_priority = std::min(80, sched_get_priority_max(SCHED_FIFO));
  int oldPolicy = 0;
  sched_param oldParam{};
  pthread_getschedparam(pthread_self(), &oldPolicy, &oldParam);
  realTime = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
  const long periods = std::max(10L, std::lround(seconds * 1000));
  std::vector<double> us;
  us.reserve(static_cast<size_t>(periods));
  timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  double prev = hss::haptic::MonotonicSeconds();
  for (long i = 0; i < periods; ++i)
  {
    next.tv_nsec += 1000000;
    if (next.tv_nsec >= 1000000000L)
    {
      next.tv_nsec -= 1000000000L;
      ++next.tv_sec;
    }
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr) == EINTR)
    {
    }
    const double now = hss::haptic::MonotonicSeconds();
    us.push_back(1e6 * (now - prev));
    prev = now;
  }
  pthread_setschedparam(pthread_self(), oldPolicy, &oldParam);
  std::sort(us.begin(), us.end());
  auto q = [&](double p)
  { return us[std::min(us.size() - 1, static_cast<size_t>(std::ceil(p * us.size())) - 1)]; };
  Json::Value v(Json::objectValue);
  v["p50"] = q(0.5);
  v["p99"] = q(0.99);
  v["p99.9"] = q(0.999);
  v["max"] = us.back();
  v["periods"] = static_cast<Json::Int64>(us.size());
  return v;
}

double Median(std::vector<double> v)
{
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

/// The two ways of feeding the haptic tick, measured in this run on the
/// training scene with the tool in contact: (a) the tick renders the planes
/// the physics published (what HSS does); (b) the tick runs tool-against-organ
/// detection itself on the newest organ snapshot. Per-tick cost of each,
/// median of 7 batches.
bool CompareHapticModels(const std::string& data, Json::Value& out, std::string& error)
{
  hss::response::Simulation sim;
  const char* env = std::getenv("HSS_SCENE");
  const std::string scene = env ? env : hss::cli::SourceRoot() + "Data/scenes/training.json";
  if (!sim.LoadScene(scene, &error) ||
    !sim.Set("data.dir", data.empty() ? SelfDir() + "/../Data" : data, &error) ||
    !sim.Initialize(&error))
  {
    return false;
  }
  // The scene's scripted tool pushes into the tumour and holds: 1.5 s of
  // 1 ms steps on the logical clock.
  hss::response::PhysicsRunnerConfig cfg;
  cfg.RealTimePriority = false;
  hss::response::PhysicsRunner runner(sim, cfg);
  for (int i = 0; i < 1500; ++i)
  {
    runner.StepAt(i * 1e-3);
  }
  const hss::response::PhysicsSnapshot* snap = runner.AcquireSnapshot();
  if (!snap || snap->Contacts == 0)
  {
    error = "the scripted tool made no contact";
    return false;
  }
  // (a) HapticLoop::Tick on the published planes (world frame), the device
  // moving 10 um about the step's tool position.
  hss::haptic::SimulationState st;
  st.NumContacts =
    std::min<int>(static_cast<int>(snap->Planes.size()), hss::haptic::SimulationState::MaxContacts);
  for (int c = 0; c < st.NumContacts; ++c)
  {
    const auto& p = snap->Planes[c];
    std::copy(p.Point, p.Point + 3, st.Contacts[c].Point);
    std::copy(p.Normal, p.Normal + 3, st.Contacts[c].Normal);
    st.Contacts[c].Stiffness = p.Stiffness;
    st.Contacts[c].Damping = p.Damping;
  }
  hss::haptic::VirtualDevice dev;
  hss::haptic::LoopConfig lc;
  lc.RealTimePriority = false;
  lc.RampInSeconds = 0;
  hss::haptic::HapticLoop loop(&dev, lc);
  constexpr int Ticks = 2000;
  std::vector<double> planeNs, detectNs;
  double tick = 0;
  for (int batch = 0; batch < 7; ++batch)
  {
    const double t0 = hss::haptic::MonotonicSeconds();
    for (int i = 0; i < Ticks; ++i, tick += 1e-3)
    {
      hss::haptic::DevicePose pose;
      for (int k = 0; k < 3; ++k)
      {
        pose.Position[k] = snap->ToolPosition[k] + (k == 2 ? 1e-5 * ((i & 1) ? 1 : -1) : 0.0);
      }
      dev.SetPose(pose);
      loop.PublishSimulation(st);
      loop.Tick(tick);
    }
    planeNs.push_back(1e9 * (hss::haptic::MonotonicSeconds() - t0) / Ticks);
  }
  // (b) The kernel's tool step per tick: organs fixed at the snapshot (never
  // re-hashed), the tool moved every tick (re-hashed), tool-organ pairs only.
  hss::collision::Detector det;
  hss::collision::Settings ds;
  ds.Threaded = false;
  det.SetSettings(ds);
  const int organs = static_cast<int>(snap->OrganPoints.size());
  std::vector<hss::collision::Object> objects(organs + 1);
  std::vector<std::vector<std::uint8_t>> masks(organs);
  for (int i = 0; i < organs; ++i)
  {
    const auto& tets = sim.GetOrganTets(i);
    masks[i] =
      hss::collision::SurfaceVertexMask(tets.data(), static_cast<std::int64_t>(tets.size() / 4),
        static_cast<std::int64_t>(snap->OrganPoints[i].size() / 3));
    objects[i].Points = snap->OrganPoints[i].data();
    objects[i].NumberOfPoints = static_cast<std::int64_t>(snap->OrganPoints[i].size() / 3);
    objects[i].Tets = tets.data();
    objects[i].NumberOfTets = static_cast<std::int64_t>(tets.size() / 4);
    objects[i].Version = 1;
    objects[i].TopologyVersion = 1;
    objects[i].QueryMask = masks[i].data();
  }
  for (int a = 0; a <= organs; ++a)
  {
    for (int b = 0; b <= organs; ++b)
    {
      det.SetPairEnabled(a, b, (a == organs) != (b == organs));
    }
  }
  std::vector<double> tool = snap->ToolPoints, moved = tool;
  const auto& toolTets = sim.GetToolTets();
  hss::collision::Object& to = objects[organs];
  to.Points = moved.data();
  to.NumberOfPoints = static_cast<std::int64_t>(moved.size() / 3);
  to.Tets = toolTets.data();
  to.NumberOfTets = static_cast<std::int64_t>(toolTets.size() / 4);
  to.TopologyVersion = 1;
  std::vector<hss::collision::Contact> found;
  std::uint64_t version = 1;
  std::int64_t contacts = 0;
  for (int batch = 0; batch < 7; ++batch)
  {
    const double t0 = hss::haptic::MonotonicSeconds();
    for (int i = 0; i < Ticks; ++i)
    {
      const double dz = 1e-5 * ((i & 1) ? 1 : -1);
      for (size_t v = 2; v < moved.size(); v += 3)
      {
        moved[v] = tool[v] + dz;
      }
      to.Version = ++version;
      const hss::collision::Status s = det.Detect(objects, found);
      if (!s.Ok)
      {
        error = "detection: " + s.Message;
        return false;
      }
      contacts = static_cast<std::int64_t>(found.size());
    }
    detectNs.push_back(1e9 * (hss::haptic::MonotonicSeconds() - t0) / Ticks);
  }
  out["planes_tick_ns"] = Median(planeNs);
  out["planes"] = st.NumContacts;
  out["detection_per_tick_ns"] = Median(detectNs);
  out["detection_contacts"] = static_cast<Json::Int64>(contacts);
  out["detection_over_planes"] = Median(detectNs) / std::max(1.0, Median(planeNs));
  out["physics_contacts"] = snap->Contacts;
  return true;
}

bool RunApp(const std::string& app, const std::string& data, const std::string& extra,
  double seconds, const std::string& size, const std::string& out, Json::Value& stats,
  std::string& error)
{
  std::ostringstream cmd;
  cmd << Quote(app) << " --headless --realtime --render-hz 0 --seconds " << seconds << " --size "
      << size << " --stats-json " << Quote(out);
  if (!data.empty())
  {
    cmd << " --data " << Quote(data);
  }
  cmd << " " << extra << " > /dev/null";
  const int rc = std::system(cmd.str().c_str());
  if (rc != 0)
  {
    error = "hss-app failed (" + std::to_string(rc) + "): " + cmd.str();
    return false;
  }
  std::ifstream in(out);
  Json::CharReaderBuilder b;
  std::string errs;
  if (!Json::parseFromStream(b, in, &stats, &errs) || !stats.isObject())
  {
    error = "unreadable statistics " + out + ": " + errs;
    return false;
  }
  return true;
}
} // namespace

int hssCmdBenchRealtime(int argc, char** argv)
{
  hss::cli::Args args(argc, argv);
  const bool quick = args.Flag("quick");
  const std::string data = args.Value("data");
  const std::string jsonOut = args.Value("json");
  const std::string size = args.Value("size", "800x600");
  const std::string secondsText = args.Value("seconds", quick ? "2" : "5");
  const std::string scene = args.Value("scene");
  const std::string script = args.Value("script");
  const char* usage = "hss bench realtime [--data DIR] [--seconds S] [--json OUT] [--quick] "
                      "[--size WxH] [--scene SCENE.json [--script SESSION.csv]]";
  if (!args.UnknownOption().empty() || !args.Rest().empty())
  {
    return hss::haptic::cli::UsageError("bench realtime", args.UnknownOption(), usage);
  }
  if (!script.empty() && scene.empty())
  {
    return hss::haptic::cli::Fail("bench realtime", "--script needs the --scene it drives");
  }
  for (const std::string* f : { &scene, &script })
  {
    if (!f->empty() && access(f->c_str(), R_OK) != 0)
    {
      return hss::haptic::cli::Fail("bench realtime", "cannot read " + *f);
    }
  }
  // The session the three app runs share: the scene and its script.
  std::string session;
  if (!scene.empty())
  {
    session += " --scene " + Quote(scene);
  }
  if (!script.empty())
  {
    session += " --script " + Quote(script);
  }
  double seconds = 0;
  if (!hss::haptic::cli::ParseNumber(secondsText, 0.5, 3600, seconds))
  {
    return hss::haptic::cli::Fail(
      "bench realtime", "--seconds must be a number in [0.5, 3600], got '" + secondsText + "'");
  }
  const std::string app = SelfDir() + "/hss-app";
  if (access(app.c_str(), X_OK) != 0)
  {
    return hss::haptic::cli::Fail("bench realtime", "the app is not built: " + app + " is missing");
  }
  const std::string tmp = "/tmp/hss-bench-realtime-" + std::to_string(getpid());

  Json::Value models(Json::objectValue);
  std::string error;
  std::fprintf(stderr, "bench realtime: haptic tick, published planes against its own detection\n");
  if (!CompareHapticModels(data, models, error))
  {
    return hss::haptic::cli::Fail("bench realtime", error);
  }
  std::fprintf(stderr, "bench realtime: bare 1 kHz SCHED_FIFO loop, %.1f s\n", seconds);
  bool bareRealTime = false;
  const Json::Value bare = BareLoop(seconds, bareRealTime);

  Json::Value idle, busy, stall;
  // The push of the default script holds the tool in the tumour from 2 s to
  // 2.5 s; the runs are long enough to cover contact.
  const double run = std::max(seconds, 3.0);
  std::fprintf(stderr, "bench realtime: app, physics paused, %.1f s\n", run);
  if (!RunApp(app, data, "--physics-paused" + session, run, size, tmp + "-idle.json", idle, error))
  {
    return hss::haptic::cli::Fail("bench realtime", error);
  }
  std::fprintf(stderr, "bench realtime: app, physics running, %.1f s\n", run);
  if (!RunApp(app, data, session, run, size, tmp + "-busy.json", busy, error))
  {
    return hss::haptic::cli::Fail("bench realtime", error);
  }
  std::fprintf(stderr, "bench realtime: app, physics running, 500 ms GUI stall at 2 s\n");
  if (!RunApp(app, data, "--gui-stall 2 --gui-stall-seconds 0.5" + session, run, size,
        tmp + "-stall.json", stall, error))
  {
    return hss::haptic::cli::Fail("bench realtime", error);
  }
  for (const char* s : { "-idle.json", "-busy.json", "-stall.json" })
  {
    std::remove((tmp + s).c_str());
  }

  Json::Value r = busy;
  r["render_rate_idle_hz"] = idle["render_rate_hz"];
  r["bare_loop_period_us"] = bare;
  r["bare_loop_realtime_priority"] = bareRealTime;
  r["window"] = size;
  r["scene"] = scene.empty() ? "training" : scene;
  r["script"] = script;
  const double renderRatio = idle["render_rate_hz"].asDouble() > 0
    ? busy["render_rate_hz"].asDouble() / idle["render_rate_hz"].asDouble()
    : 0.0;
  const double hapticRatio = bare["p99.9"].asDouble() > 0
    ? busy["haptic_period_us"]["p99.9"].asDouble() / bare["p99.9"].asDouble()
    : 0.0;
  r["render_over_idle"] = renderRatio;
  r["haptic_p999_over_bare"] = hapticRatio;
  Json::Value st(Json::objectValue);
  st["watchdog_trips"] = stall["watchdog_trips"];
  st["physics_rate_hz"] = stall["physics_rate_hz"];
  st["force_jump_max_N"] = stall["force_jump_max_N"];
  st["contact_model_age_ms"] = stall["contact_model_age_ms"];
  st["gui_stall_s"] = stall["gui_stall_s"];
  r["gui_stall_run"] = st;
  r["haptic_models"] = models;
  Json::Value t(Json::objectValue);
  t["physics_at_least_950_hz"] = busy["physics_rate_hz"].asDouble() >= 950;
  t["render_at_least_90_percent_of_idle"] = renderRatio >= 0.9;
  t["haptic_p999_within_1.1x_bare"] = hapticRatio > 0 && hapticRatio <= 1.1;
  t["contact_model_age_p99_at_most_2_ms"] = busy["contact_model_age_ms"]["p99"].asDouble() <= 2.0 &&
    busy["contact_model_age_samples"].asUInt64() > 0;
  t["gui_stall_no_watchdog_trip"] = stall["watchdog_trips"].asUInt64() == 0 &&
    stall["physics_rate_hz"].asDouble() >= 950 && stall["gui_stall_s"].asDouble() >= 0.45;
  r["targets"] = t;

  Json::StreamWriterBuilder w;
  w["indentation"] = "  ";
  const std::string text = Json::writeString(w, r);
  if (!jsonOut.empty())
  {
    std::ofstream out(jsonOut);
    out << text << "\n";
    if (!out)
    {
      return hss::haptic::cli::Fail("bench realtime", "cannot write " + jsonOut);
    }
  }
  std::printf("physics %.0f Hz (step p50 %.3f ms, p99 %.3f ms) | render %.1f Hz, idle %.1f Hz "
              "(%.0f %%) | haptic p99.9 %.0f us, bare loop %.0f us (%.2fx) | contact model age "
              "p99 %.2f ms | force jump max %.3f N | GUI stall: %llu watchdog trips\n",
    busy["physics_rate_hz"].asDouble(), busy["physics_step_ms"]["p50"].asDouble(),
    busy["physics_step_ms"]["p99"].asDouble(), busy["render_rate_hz"].asDouble(),
    idle["render_rate_hz"].asDouble(), 100 * renderRatio,
    busy["haptic_period_us"]["p99.9"].asDouble(), bare["p99.9"].asDouble(), hapticRatio,
    busy["contact_model_age_ms"]["p99"].asDouble(), busy["force_jump_max_N"].asDouble(),
    static_cast<unsigned long long>(stall["watchdog_trips"].asUInt64()));
  if (!scene.empty())
  {
    std::printf("scene %s: %llu of %llu physics steps cut the tissue\n", scene.c_str(),
      static_cast<unsigned long long>(busy["physics_cut_steps"].asUInt64()),
      static_cast<unsigned long long>(busy["physics_steps"].asUInt64()));
  }
  std::printf("haptic tick: published planes %.0f ns, own detection %.0f ns a tick (%.0fx)\n",
    models["planes_tick_ns"].asDouble(), models["detection_per_tick_ns"].asDouble(),
    models["detection_over_planes"].asDouble());
  for (const auto& name : t.getMemberNames())
  {
    std::printf("  target %-40s %s\n", name.c_str(), t[name].asBool() ? "met" : "MISSED");
  }
  return 0;
}
