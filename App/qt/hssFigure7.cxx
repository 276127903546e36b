#include "hssFigure7.h"

#include "hssAppView.h"
#include "hssHeadless.h"
#include "hssSimulation.h"
#include "hssTrainingSession.h"

#include "vtkCoordinate.h"
#include "vtkNew.h"
#include "vtkPNGWriter.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkTextActor.h"
#include "vtkTextProperty.h"
#include "vtkWindowToImageFilter.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

namespace hss::app
{
bool IsFigure7Scene(const std::string& sceneFile)
{
  if (sceneFile.empty())
  {
    return false;
  }
  hss::response::Simulation sim;
  std::string error;
  return sim.LoadScene(sceneFile, &error) && sim.Settings().Task.Type == "figure7";
}

namespace
{
const char* const Methods[Figure7Panels] = { "penalty", "contact", "spring" };
const char* const Titles[Figure7Panels] = { "(a) penalty", "(b) contact force", "(c) spring" };
} // namespace

const char* Figure7Method(int i)
{
  return Methods[i];
}

const char* Figure7Title(int i)
{
  return Titles[i];
}

bool SetupFigure7Session(
  const AppArgs& a, int i, bool hardware, TrainingSession& session, std::string& error)
{
  SessionOptions o;
  AppArgs one = a;
  one.Sets.push_back(std::string("response.deformation=") + Methods[i]);
  one.UseHardware = a.UseHardware && hardware && i == 0;
  if (!SessionOptionsFromArgs(one, o, error) || !session.Setup(o, error))
  {
    error = std::string("figure7 (") + Methods[i] + "): " + error;
    return false;
  }
  return true;
}

void PlaceFigure7Panel(vtkRenderer* renderer, int i)
{
  renderer->SetViewport(i / 3.0, 0, (i + 1) / 3.0, 1);
  vtkNew<vtkTextActor> label;
  label->SetInput(Titles[i]);
  label->GetTextProperty()->SetFontSize(18);
  label->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  label->SetPosition(0.03, 0.9);
  renderer->AddActor2D(label);
}

int RunFigure7(const AppArgs& a)
{
  std::unique_ptr<TrainingSession> sessions[Figure7Panels];
  AppView views[Figure7Panels];
  vtkNew<vtkRenderWindow> window;
  window->SetOffScreenRendering(1);
  window->SetMultiSamples(0);
  window->SetSize(a.Width, a.Height);
  for (int i = 0; i < Figure7Panels; ++i)
  {
    std::string error;
    sessions[i] = std::make_unique<TrainingSession>();
    if (!SetupFigure7Session(a, i, false, *sessions[i], error))
    {
      std::fprintf(stderr, "hss-app: %s\n", error.c_str());
      return 1;
    }
    sessions[i]->Device().SetTrajectory(sessions[i]->DefaultScript());
    vtkNew<vtkRenderer> renderer;
    window->AddRenderer(renderer);
    views[i].Build(renderer, &sessions[i]->Scene(), sessions[i]->Device().MaxForce());
    PlaceFigure7Panel(renderer, i);
  }
  const double hz = a.RenderHz > 0 ? a.RenderHz : 30.0;
  const double seconds = a.Seconds > 0 ? a.Seconds : a.Frames / 30.0;
  const long frames = std::max(1L, std::lround(seconds * hz));
  double maxForce[Figure7Panels] = { 0, 0, 0 };
  for (long frame = 1; frame <= frames; ++frame)
  {
    const double t = static_cast<double>(frame) / hz;
    for (int i = 0; i < Figure7Panels; ++i)
    {
      sessions[i]->Advance(t,
        [&](const hss::haptic::LoopState& s)
        {
          const double* f = s.FilteredForce;
          maxForce[i] = std::max(maxForce[i], std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]));
        });
      sessions[i]->Frame(t);
      double force[3];
      sessions[i]->LatestDeviceForce(force);
      views[i].Update(force);
    }
  }
  window->Render();
  for (int i = 0; i < Figure7Panels; ++i)
  {
    std::printf("hss-app: figure7 %s: contacts at the end %d, max device force %.4f N\n",
      Methods[i], sessions[i]->Scene().GetNumberOfContacts(), maxForce[i]);
  }
  if (!a.Screenshot.empty())
  {
    vtkNew<vtkWindowToImageFilter> grab;
    grab->SetInput(window);
    grab->SetInputBufferTypeToRGB();
    grab->ReadFrontBufferOff();
    vtkNew<vtkPNGWriter> png;
    png->SetFileName(a.Screenshot.c_str());
    png->SetInputConnection(grab->GetOutputPort());
    png->Write();
    if (!std::filesystem::exists(a.Screenshot))
    {
      std::fprintf(stderr, "hss-app: could not write the screenshot '%s'\n", a.Screenshot.c_str());
      return 1;
    }
    std::printf("hss-app: screenshot %s\n", a.Screenshot.c_str());
  }
  return 0;
}
} // namespace hss::app
