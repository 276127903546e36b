// A scene whose task is figure7 (Data/scenes/figure7.json): the paper's
// Figure 7, the same push with the three deformation responses (penalty,
// contact force, spring) side by side, one session and one viewport each:
// hss-app --headless renders the scripted push in one image, the window
// shows the three live (qHSSMainWindow::compareWith).
#ifndef hssFigure7_h
#define hssFigure7_h

#include "hssAppArgs.h"

#include <memory>
#include <string>

class vtkRenderer;

namespace hss::app
{
/// Whether the scene file's task is figure7 (false for no scene or another task).
bool IsFigure7Scene(const std::string& sceneFile);
class TrainingSession;

/// The figure's panels: 3.
constexpr int Figure7Panels = 3;
/// Panel i's deformation response (penalty, contact, spring) and its label
/// ("(a) penalty", "(b) contact force", "(c) spring").
const char* Figure7Method(int i);
const char* Figure7Title(int i);
/// Sets up panel i's session: the scene of `a` with response.deformation
/// the panel's method (the virtual device, unless `hardware` and i is 0).
bool SetupFigure7Session(
  const AppArgs& a, int i, bool hardware, TrainingSession& session, std::string& error);
/// Puts `renderer` in the i-th third of its window and labels it with the
/// panel's title (top left).
void PlaceFigure7Panel(vtkRenderer* renderer, int i);

/// Three sessions, one per deformation response, each in a third of the
/// window, advanced on the logical clock frame by frame; returns the exit code.
int RunFigure7(const AppArgs& a);
}

#endif
