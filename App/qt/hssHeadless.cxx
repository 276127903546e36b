#include "hssHeadless.h"

#include "hssAppView.h"

#include "vtkHSSForceGaugeRepresentation.h"
#include "vtkNew.h"
#include "vtkPNGWriter.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkTesting.h"
#include "vtkWindowToImageFilter.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace hss::app
{
bool SessionOptionsFromArgs(const AppArgs& a, SessionOptions& o, std::string& error)
{
  o.SceneFile = a.Scene;
  o.DataDir = a.DataDir;
  o.UseHardware = a.UseHardware && !a.Headless;
  for (const std::string& kv : a.Sets)
  {
    const std::string key = kv.substr(0, kv.find('='));
    const std::string value = kv.substr(kv.find('=') + 1);
    if (key == "metrics.healthy_force_limit")
    {
      char* end = nullptr;
      const double number = std::strtod(value.c_str(), &end);
      if (!end || *end || value.empty() || !(number > 0) || !std::isfinite(number))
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

int RunHeadless(const AppArgs& a)
{
  TrainingSession session;
  SessionOptions o;
  std::string error;
  // Headless: always the virtual device on a script.
  if (!SessionOptionsFromArgs(a, o, error) || !session.Setup(o, error))
  {
    std::fprintf(stderr, "hss-app: %s\n", error.c_str());
    return 1;
  }
  hss::haptic::Trajectory script;
  if (!a.Script.empty())
  {
    if (!script.Load(a.Script, error))
    {
      std::fprintf(stderr, "hss-app: script '%s': %s\n", a.Script.c_str(), error.c_str());
      return 1;
    }
  }
  else
  {
    script = session.DefaultScript();
  }
  session.Device().SetTrajectory(script);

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

  const double dt = 1.0 / 30.0;
  double maxForce = 0;
  for (int frame = 1; frame <= a.Frames; ++frame)
  {
    const double t = frame * dt;
    session.Device().RunUntil(t,
      [&](const hss::haptic::LoopState& s)
      {
        const double* f = s.FilteredForce;
        maxForce = std::max(maxForce, std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]));
        if (forceLog.is_open())
        {
          forceLog << s.Time << "," << f[0] << "," << f[1] << "," << f[2] << "\n";
        }
      });
    session.Frame(t, dt);
  }
  double force[3];
  session.LatestDeviceForce(force);
  view.Update(force);
  window->Render();

  const MetricsSummary& m = session.Metrics().Summary();
  std::printf("hss-app: %d frames (%.2f s), device: %s\n", a.Frames, a.Frames * dt,
    session.DeviceDescription().c_str());
  std::printf("hss-app: %s\n", session.Scene().BackendDescription().c_str());
  for (const std::string& missing : session.Scene().MissingParts())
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
  (void)m;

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
  if (!a.MetricsOut.empty() && !session.Metrics().Export(a.MetricsOut, error))
  {
    std::fprintf(stderr, "hss-app: %s\n", error.c_str());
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
