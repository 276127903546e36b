// hss-app --headless on a scene whose task is figure7 (Data/scenes/figure7.json):
// the paper's Figure 7, the same scripted push with the three deformation
// responses (penalty, contact force, spring) side by side in one image.
#ifndef hssFigure7_h
#define hssFigure7_h

#include "hssAppArgs.h"

namespace hss::app
{
/// Whether the scene file's task is figure7 (false for no scene or another task).
bool IsFigure7Scene(const std::string& sceneFile);
/// Three sessions, one per deformation response, each in a third of the
/// window, advanced on the logical clock frame by frame; returns the exit code.
int RunFigure7(const AppArgs& a);
}

#endif
