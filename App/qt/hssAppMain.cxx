// hss-app: the HSS training application (Qt5 window, or --headless).
#include "hssAppArgs.h"
#include "hssAppData.h"
#include "hssFigure7.h"
#include "hssHeadless.h"
#include "qHSSMainWindow.h"

#include "QVTKOpenGLNativeWidget.h"

#include <QApplication>
#include <QSurfaceFormat>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

namespace
{
// Rendering here is X/GLX only: without a display, run again under xvfb-run.
int ReexecUnderXvfb(int argc, char** argv)
{
  if (std::getenv("HSS_APP_XVFB"))
  {
    std::fprintf(stderr, "hss-app: no X display even under xvfb-run; giving up\n");
    return 1;
  }
  setenv("HSS_APP_XVFB", "1", 1);
  const std::string self = hss::app::ExecutableDir() + "/hss-app";
  std::vector<char*> args;
  std::string xvfb = "xvfb-run", a = "-a", s = "-s", screen = "-screen 0 1280x1024x24 -noreset";
  args.push_back(xvfb.data());
  args.push_back(a.data());
  args.push_back(s.data());
  args.push_back(screen.data());
  std::string selfArg = self;
  args.push_back(selfArg.data());
  for (int i = 1; i < argc; ++i)
  {
    args.push_back(argv[i]);
  }
  args.push_back(nullptr);
  execvp("xvfb-run", args.data());
  std::fprintf(stderr,
    "hss-app: no X display (DISPLAY is unset) and xvfb-run could not be started; run\n"
    "  xvfb-run -a -s '-screen 0 1280x1024x24' %s --headless ...\n",
    self.c_str());
  return 1;
}
} // namespace

int main(int argc, char** argv)
{
  // Mesa's software renderer (llvmpipe, e.g. under Xvfb) rasterises on one
  // thread per CPU by default; the physics thread has a CPU of its own
  // (TrainingSession::Start), so the renderer gets the others. A value the
  // user set wins; GPU drivers ignore the variable.
  {
    const unsigned cpus = std::thread::hardware_concurrency();
    const std::string n = std::to_string(cpus > 1 ? cpus - 1 : 1);
    setenv("LP_NUM_THREADS", n.c_str(), 0);
  }
  hss::app::AppArgs args;
  std::string error;
  if (!hss::app::ParseAppArgs(argc, argv, args, error))
  {
    std::fprintf(stderr, "hss-app: %s\n%s", error.c_str(), hss::app::AppUsage());
    return 2;
  }
  if (args.Help)
  {
    std::printf("%s", hss::app::AppUsage());
    return 0;
  }
  const char* display = std::getenv("DISPLAY");
  const bool haveDisplay = display && *display;
  if (args.Headless)
  {
    return haveDisplay ? hss::app::RunHeadless(args) : ReexecUnderXvfb(argc, argv);
  }
  if (!haveDisplay)
  {
    std::fprintf(stderr,
      "hss-app: no X display (DISPLAY is unset): start it on a desktop, or run\n"
      "  hss-app --headless --screenshot out.png --force-log force.csv\n");
    return 1;
  }

  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication app(argc, argv);
  // A figure7 scene: three sessions, one per deformation response (hssFigure7.h).
  const bool figure7 = hss::app::IsFigure7Scene(args.Scene);
  std::unique_ptr<hss::app::TrainingSession> others[hss::app::Figure7Panels - 1];
  hss::app::TrainingSession session;
  hss::app::SessionOptions o;
  bool ok = figure7 ? hss::app::SetupFigure7Session(args, 0, true, session, error)
                    : hss::app::SessionOptionsFromArgs(args, o, error) && session.Setup(o, error);
  for (int i = 1; ok && figure7 && i < hss::app::Figure7Panels; ++i)
  {
    others[i - 1] = std::make_unique<hss::app::TrainingSession>();
    ok = hss::app::SetupFigure7Session(args, i, false, *others[i - 1], error);
  }
  if (!ok)
  {
    std::fprintf(stderr, "hss-app: %s\n", error.c_str());
    return 1;
  }
  qHSSMainWindow window(&session);
  if (figure7)
  {
    window.showFigure7({ others[0].get(), others[1].get() });
  }
  window.show();
  if (args.Shadows)
  {
    window.enableShadows();
  }
  if (args.QuitAfter > 0)
  {
    window.quitAfter(args.QuitAfter, args.Screenshot);
  }
  if (!args.Record.empty() && !window.record(args.Record, error))
  {
    std::fprintf(stderr, "hss-app: %s\n", error.c_str());
    return 1;
  }
  window.start();
  return app.exec();
}
