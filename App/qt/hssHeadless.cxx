#include "hssHeadless.h"

#include "hssParse.h"

#include "hssFigure7.h"
#include "hssSessionScript.h"

#include "hssAppView.h"

#include "vtkCamera.h"
#include "vtkHSSForceGaugeRepresentation.h"
#include "vtkNew.h"
#include "vtkPNGWriter.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkTesting.h"
#include "vtkWindowToImageFilter.h"

#include <vtk_jsoncpp.h>

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

namespace hss::app
{
bool SessionOptionsFromArgs(const AppArgs& a, SessionOptions& o, std::string& error)
{
  o.SceneFile = a.Scene;
  o.DataDir = a.DataDir;
  o.UseHardware = a.UseHardware && !a.Headless;
  o.HapticServer = a.HapticServer;
  o.DeviceConfig = a.DeviceConfig;
  for (const std::string& kv : a.Sets)
  {
    const std::string key = kv.substr(0, kv.find('='));
    const std::string value = kv.substr(kv.find('=') + 1);
    if (key == "metrics.healthy_force_limit")
    {
      double number = 0;
      if (!hss::ParseFiniteNumber(value, number) || !(number > 0))
      {
        error = "metrics.healthy_force_limit needs a number > 0, got '" + value + "'";
        return false;
      }
      o.HealthyForceLimit = number;
    }
    else
    {
      o.SimulationSets.push_back(kv);
    }
  }
  return true;
}

namespace
{
double WallNow()
{
  return DeviceSession::Now();
}

void SleepFor(double seconds)
{
  if (seconds > 0)
  {
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  }
}

Json::Value Percentiles(std::initializer_list<std::pair<const char*, double>> items)
{
  Json::Value v(Json::objectValue);
  for (const auto& kv : items)
  {
    v[kv.first] = kv.second;
  }
  return v;
}
} // namespace

namespace
{
Json::Value ViewJson(AppView& view, const SceneController& scene)
{
  // Where the main view looks from and what lights it: enough to project
  // a world point into the screenshot (Testing/Laparoscopy/check_shadows.py).
  vtkCamera* cam = view.GetRenderer()->GetActiveCamera();
  auto vec = [](const double* x)
  {
    Json::Value v(Json::arrayValue);
    for (int k = 0; k < 3; ++k)
      v.append(x[k]);
    return v;
  };
  Json::Value v(Json::objectValue);
  v["camera_position"] = vec(cam->GetPosition());
  v["camera_focal_point"] = vec(cam->GetFocalPoint());
  v["camera_view_up"] = vec(cam->GetViewUp());
  v["camera_view_angle_deg"] = cam->GetViewAngle();
  v["tool_center"] = vec(scene.GetToolCenter());
  v["tool_radius"] = scene.GetToolRadius();
  v["shadows"] = view.GetShadows().Enabled();
  if (view.GetShadows().Enabled())
  {
    v["shadow_light_position"] = vec(view.GetShadows().GetLightPosition());
  }
  return v;
}
} // namespace

Json::Value SessionStats(
  TrainingSession& session, bool realTime, double seconds, long frames, double stallSeconds)
{
  const hss::response::PhysicsStatistics ps = session.Physics().Statistics();
  const hss::haptic::LoopStatistics hs = session.Device().Statistics();
  Json::Value r(Json::objectValue);
  r["clock"] = realTime ? "wall" : "simulated";
  r["seconds"] = seconds;
  r["physics_rate_hz"] = ps.RateHz;
  r["physics_rate_set_hz"] = ps.SetRateHz;
  r["physics_rate_now_hz"] = ps.RateNowHz;
  r["physics_rate_lowered"] = ps.Lowered;
  r["physics_rate_lowerings"] = static_cast<Json::UInt64>(ps.Lowerings);
  r["physics_overruns"] = static_cast<Json::UInt64>(ps.Overruns);
  r["physics_resyncs"] = static_cast<Json::UInt64>(ps.Resyncs);
  r["physics_steps"] = static_cast<Json::UInt64>(ps.Steps);
  r["physics_cut_steps"] = static_cast<Json::UInt64>(ps.CutSteps);
  r["physics_realtime_priority"] = ps.RealTime;
  r["physics_state"] = hss::response::ToString(ps.State);
  r["physics_step_ms"] = Percentiles({ { "p50", ps.StepP50Ms }, { "p99", ps.StepP99Ms },
    { "max", ps.StepMaxMs }, { "mean", ps.StepMeanMs } });
  r["render_frames"] = static_cast<Json::Int64>(frames);
  r["render_rate_hz"] = seconds - stallSeconds > 0 ? frames / (seconds - stallSeconds) : 0.0;
  r["gui_stall_s"] = stallSeconds;
  r["haptics"] = session.Device().HasHaptics();
  const double nominal = 1e6 / session.Device().RateHz();
  // On the logical clock every tick is one nominal period.
  const bool logical = !realTime;
  r["haptic_period_us"] = Percentiles({ { "p50", logical ? nominal : hs.PeriodP50Us },
    { "p99", logical ? nominal : hs.PeriodP99Us }, { "p99.9", logical ? nominal : hs.PeriodP999Us },
    { "max", logical ? nominal : hs.PeriodMaxUs } });
  r["haptic_ticks"] = static_cast<Json::UInt64>(hs.Ticks);
  r["haptic_realtime_priority"] = hs.RealTime;
  r["contact_model_age_ms"] = Percentiles({ { "p50", 1e-3 * hs.ModelAgeP50Us },
    { "p99", 1e-3 * hs.ModelAgeP99Us }, { "max", 1e-3 * hs.ModelAgeMaxUs } });
  r["contact_model_age_samples"] = static_cast<Json::UInt64>(hs.ModelAgeSamples);
  r["force_jump_max_N"] = hs.ForceJumpMax;
  r["watchdog_trips"] = static_cast<Json::UInt64>(hs.WatchdogTrips);
  r["non_finite_forces"] = static_cast<Json::UInt64>(hs.NonFiniteForces);
  r["device_max_force_N"] = session.Device().MaxForce();
  r["physics_failure"] = session.PhysicsFailure();
  return r;
}

int RunHeadless(const AppArgs& a)
{
  if (IsFigure7Scene(a.Scene))
  {
    return RunFigure7(a); // three sessions side by side
  }
  TrainingSession session;
  SessionOptions o;
  std::string error;
  // Headless: always the virtual device on a script (or a haptic server).
  if (!SessionOptionsFromArgs(a, o, error) || !session.Setup(o, error))
  {
    std::fprintf(stderr, "hss-app: %s\n", error.c_str());
    return 1;
  }
  if (a.RealTime == false && session.Device().UsesServer())
  {
    std::fprintf(stderr, "hss-app: --haptic-server runs against the wall clock: add --realtime\n");
    return 1;
  }
  // A session script (hssSessionScript.h: the instrument's DOF or the
  // device's pose, its kind and jaw) or a plain device trajectory (t,x,y,z).
  double scriptSeconds = 0;
  if (!a.Script.empty())
  {
    std::ifstream in(a.Script, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    if (!in)
    {
      std::fprintf(stderr, "hss-app: cannot read the script '%s'\n", a.Script.c_str());
      return 1;
    }
    if (SessionScript::LooksLikeSession(text.str()))
    {
      SessionScript session_;
      if (!session_.Parse(text.str(), error) || !session.SetSessionScript(session_, error))
      {
        std::fprintf(stderr, "hss-app: session script '%s': %s\n", a.Script.c_str(), error.c_str());
        return 1;
      }
      scriptSeconds = session_.Duration();
    }
    else
    {
      hss::haptic::Trajectory script;
      if (!script.Parse(text.str(), error))
      {
        std::fprintf(stderr, "hss-app: script '%s': %s\n", a.Script.c_str(), error.c_str());
        return 1;
      }
      session.Device().SetTrajectory(script);
    }
  }
  else
  {
    session.Device().SetTrajectory(session.DefaultScript());
  }

  std::ofstream forceLog;
  if (!a.ForceLog.empty())
  {
    forceLog.open(a.ForceLog);
    if (!forceLog)
    {
      std::fprintf(stderr, "hss-app: cannot write the force log '%s'\n", a.ForceLog.c_str());
      return 1;
    }
    forceLog.precision(9);
    forceLog << "t,fx,fy,fz\n";
  }

  vtkNew<vtkRenderWindow> window;
  window->SetOffScreenRendering(1);
  window->SetMultiSamples(0);
  window->SetSize(a.Width, a.Height);
  vtkNew<vtkRenderer> renderer;
  window->AddRenderer(renderer);
  AppView view;
  view.Build(renderer, &session.Scene(), session.Device().MaxForce());
  if (a.CameraOrbit)
  {
    vtkCamera* cam = renderer->GetActiveCamera();
    cam->Azimuth(a.OrbitAzimuth);
    cam->Elevation(a.OrbitElevation);
    cam->OrthogonalizeViewUp();
    renderer->ResetCameraClippingRange();
  }
  if (a.TissueOpacity < 1)
  {
    view.SetTissueOpacity(a.TissueOpacity);
  }
  if (a.Shadows)
  {
    view.EnableShadows();
  }
  if (a.PhysicsPaused)
  {
    session.Physics().Pause(true);
  }

  const double frameDt = 1.0 / 30.0;
  // A session script runs to its end unless --frames or --seconds says otherwise.
  const double seconds = a.Seconds > 0      ? a.Seconds
    : (scriptSeconds > 0 && !a.FramesGiven) ? scriptSeconds
                                            : a.Frames * frameDt;
  const double wallStart = WallNow();
  const double renderHz = a.RenderHz > 0 ? a.RenderHz : 0.0;
  double maxForce = 0;
  long rendered = 0;
  double stalled = 0;
  auto stalledAt = [&](double t)
  { return a.GuiStallAt >= 0 && t > a.GuiStallAt && t <= a.GuiStallAt + a.GuiStallSeconds; };
  // Where the wall time goes (s): the physics and haptic ticks of the
  // logical clock, the frames' snapshot and score, the view and the drawing.
  double wallAdvance = 0, wallFrame = 0, wallView = 0, wallDraw = 0;
  // On the simulated clock a frame need not be drawn (the screenshot is
  // taken of the last state, drawn after the run): the frames take their
  // snapshot, score and view update, and only --draw-frames draws them too.
  long drawn = 0;
  auto renderFrame = [&](double t, bool draw)
  {
    const double w0 = WallNow();
    session.Frame(t);
    const double w1 = WallNow();
    double force[3];
    session.LatestDeviceForce(force);
    view.Update(force);
    const double w2 = WallNow();
    if (draw)
    {
      window->Render();
      ++drawn;
    }
    wallFrame += w1 - w0;
    wallView += w2 - w1;
    wallDraw += WallNow() - w2;
    ++rendered;
  };
  // The device force after the filter: its peak, and the force log.
  auto record = [&](const hss::haptic::LoopState& s)
  {
    const double* f = s.FilteredForce;
    maxForce = std::max(maxForce, std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]));
    if (forceLog.is_open())
    {
      forceLog << s.Time << "," << f[0] << "," << f[1] << "," << f[2] << "\n";
    }
  };
  double elapsed = seconds;
  if (!a.RealTime)
  {
    // Simulated time: the haptic ticks and physics steps of each frame's
    // interval, then the frame (none while the GUI is stalled).
    const double hz = renderHz > 0 ? renderHz : 30.0;
    const long frames = std::max(1L, std::lround(seconds * hz));
    for (long frame = 1; frame <= frames; ++frame)
    {
      const double t = static_cast<double>(frame) / hz;
      const double w0 = WallNow();
      session.Advance(t, record);
      wallAdvance += WallNow() - w0;
      if (stalledAt(t))
      {
        stalled += 1.0 / hz;
        continue;
      }
      renderFrame(t, a.DrawFrames);
    }
    elapsed = static_cast<double>(frames) / hz;
  }
  else
  {
    // Wall clock: the haptic and physics threads run on their own; this
    // thread is the GUI, rendering the newest snapshot at renderHz (or as
    // fast as it can), and stalls once when asked.
    session.Start();
    std::printf("hss-app: device: %s; threads running\n", session.DeviceDescription().c_str());
    std::fflush(stdout);
    const double t0 = WallNow();
    double next = t0;
    bool didStall = false;
    std::string linkError;
    for (double now = t0; now - t0 < seconds; now = WallNow())
    {
      const double t = now - t0;
      if (!didStall && a.GuiStallAt >= 0 && t >= a.GuiStallAt)
      {
        didStall = true;
        const double s0 = WallNow();
        SleepFor(a.GuiStallSeconds); // a GUI that hangs: nothing is rendered or read
        stalled += WallNow() - s0;
        continue;
      }
      session.Device().Poll(now);
      const std::string lost = session.Device().LinkError();
      if (lost != linkError)
      {
        if (!lost.empty())
        {
          std::printf("hss-app: %.3f s: %s\n", t, lost.c_str());
        }
        else
        {
          std::printf("hss-app: %.3f s: haptic server reconnected\n", t);
        }
        std::fflush(stdout);
        linkError = lost;
      }
      renderFrame(t, true);
      record(session.Device().Latest()); // on the wall clock: one sample a frame
      if (renderHz > 0)
      {
        next += 1.0 / renderHz;
        const double wait = next - WallNow();
        if (wait > 0)
        {
          SleepFor(wait);
        }
        else
        {
          next = WallNow(); // behind: no burst of frames
        }
      }
    }
    elapsed = WallNow() - t0;
    session.Stop();
  }
  Json::Value stats = SessionStats(session, a.RealTime, elapsed, rendered, stalled);
  stats["view"] = ViewJson(view, session.Scene());
  stats["drawn_frames"] = static_cast<Json::Int64>(drawn);
  stats["wall_s"] = Percentiles({ { "advance", wallAdvance }, { "frame", wallFrame },
    { "view", wallView }, { "draw", wallDraw }, { "total", WallNow() - wallStart } });
  if (!a.StatsJson.empty())
  {
    std::ofstream out(a.StatsJson);
    Json::StreamWriterBuilder w;
    w["indentation"] = "  ";
    out << Json::writeString(w, stats) << "\n";
    if (!out)
    {
      std::fprintf(stderr, "hss-app: cannot write the statistics '%s'\n", a.StatsJson.c_str());
      return 1;
    }
  }
  std::printf("hss-app: physics %.0f Hz (set %.0f%s, step p50 %.3f ms, p99 %.3f ms), render "
              "%.1f Hz, contact model age p99 %.3f ms, watchdog trips %llu\n",
    stats["physics_rate_hz"].asDouble(), stats["physics_rate_set_hz"].asDouble(),
    stats["physics_rate_lowered"].asBool() ? ", lowered" : "",
    stats["physics_step_ms"]["p50"].asDouble(), stats["physics_step_ms"]["p99"].asDouble(),
    stats["render_rate_hz"].asDouble(), stats["contact_model_age_ms"]["p99"].asDouble(),
    static_cast<unsigned long long>(stats["watchdog_trips"].asUInt64()));
  {
    // The newest state on screen for the screenshot (not counted as a frame).
    session.Frame(elapsed);
    double force[3];
    session.LatestDeviceForce(force);
    view.Update(force);
    window->Render();
  }

  std::printf("hss-app: %ld frames (%.2f s), device: %s\n", rendered, elapsed,
    session.DeviceDescription().c_str());
  std::printf("hss-app: %s\n", session.Scene().BackendDescription().c_str());
  for (const std::string& missing : DeviceSession::MissingParts())
  {
    std::printf("hss-app: not built: %s\n", missing.c_str());
  }
  std::printf("hss-app: contacts at the end %d, max device force %.4f N (limit %.2f N)\n",
    session.Scene().GetNumberOfContacts(), maxForce, session.Device().MaxForce());
  std::printf("%s", session.Metrics().SummaryText().c_str());
  if (!session.Scene().GetLastError().empty())
  {
    std::printf("hss-app: simulation reported: %s\n", session.Scene().GetLastError().c_str());
  }
  if (!session.PhysicsFailure().empty())
  {
    std::printf("hss-app: physics stopped: %s\n", session.PhysicsFailure().c_str());
  }

  if (forceLog.is_open())
  {
    forceLog.close();
    // Read the log back: every force in it must be inside the device limit.
    std::ifstream in(a.ForceLog);
    std::string line;
    std::getline(in, line);
    double worst = 0;
    long rows = 0;
    while (std::getline(in, line))
    {
      double t, f[3];
      if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &t, &f[0], &f[1], &f[2]) != 4)
      {
        std::fprintf(stderr, "hss-app: malformed force log row '%s'\n", line.c_str());
        return 3;
      }
      worst = std::max(worst, std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]));
      ++rows;
    }
    std::printf("hss-app: force log %s: %ld rows, largest |f| %.6f N, device limit %.3f N\n",
      a.ForceLog.c_str(), rows, worst, session.Device().MaxForce());
    if (!(worst <= session.Device().MaxForce() * (1 + 1e-9)) || rows == 0)
    {
      std::fprintf(stderr, "hss-app: force log exceeds the device limit\n");
      return 3;
    }
  }
  if (!a.ScoreJson.empty() || !a.ScoreCsv.empty())
  {
    const hss::score::ExcisionScore score = session.Score(elapsed);
    std::printf("hss-app: score (%s): done %s, margin %.3f mm, breach %.3f mm2, healthy removed "
                "%.1f mm3; %.2f s simulated in %.2f s wall\n",
      score.Task.c_str(), score.Geometry.Done() ? "yes" : "no", 1e3 * score.Geometry.Margin,
      1e6 * score.Geometry.BreachArea, 1e9 * score.Geometry.HealthyRemoved, elapsed,
      WallNow() - wallStart);
    for (const auto& [path, json] :
      { std::make_pair(a.ScoreJson, true), std::make_pair(a.ScoreCsv, false) })
    {
      if (path.empty())
        continue;
      std::ofstream out(path);
      if (json)
        hss::score::WriteScoreJson(out, score);
      else
        hss::score::WriteScoreCsv(out, score);
      if (!out)
      {
        std::fprintf(stderr, "hss-app: cannot write the score '%s'\n", path.c_str());
        return 1;
      }
    }
  }
  if (!a.MetricsOut.empty() && !session.Metrics().Export(a.MetricsOut, error))
  {
    std::fprintf(stderr, "hss-app: %s\n", error.c_str());
    return 1;
  }
  if (!a.RealTime && !session.Physics().Paused() &&
    session.Physics().State() == hss::response::PhysicsState::Running &&
    !(session.Scene().GetStep() > 0))
  {
    std::fprintf(stderr, "hss-app: the physics published no step\n");
    return 1;
  }
  std::string shot = a.Screenshot;
  if (shot.empty() && !a.Compare.empty())
  {
    shot = (std::filesystem::temp_directory_path() / "hss-app-compare.png").string();
  }
  if (!shot.empty())
  {
    vtkNew<vtkWindowToImageFilter> grab;
    grab->SetInput(window);
    grab->SetInputBufferTypeToRGB();
    grab->ReadFrontBufferOff();
    vtkNew<vtkPNGWriter> png;
    png->SetFileName(shot.c_str());
    png->SetInputConnection(grab->GetOutputPort());
    png->Write();
    if (!std::filesystem::exists(shot))
    {
      std::fprintf(stderr, "hss-app: could not write the screenshot '%s'\n", shot.c_str());
      return 1;
    }
    std::printf("hss-app: screenshot %s\n", shot.c_str());
  }
  if (!a.Compare.empty())
  {
    if (!std::filesystem::exists(a.Compare))
    {
      std::fprintf(stderr, "hss-app: baseline '%s' does not exist\n", a.Compare.c_str());
      return 1;
    }
    vtkNew<vtkTesting> testing;
    testing->AddArgument("-V");
    testing->AddArgument(a.Compare.c_str());
    testing->AddArgument("-T");
    const std::string dir = std::filesystem::path(shot).parent_path().string();
    testing->AddArgument(dir.empty() ? "." : dir.c_str());
    const int result = testing->RegressionTest(shot, a.Threshold);
    if (result != vtkTesting::PASSED)
    {
      std::fprintf(stderr, "hss-app: screenshot differs from the baseline %s\n", a.Compare.c_str());
      return 2;
    }
    std::printf("hss-app: screenshot matches %s\n", a.Compare.c_str());
  }
  return 0;
}
} // namespace hss::app
