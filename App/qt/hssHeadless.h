// hss-app --headless: the scene on a scripted tool path, no window.
#ifndef hssHeadless_h
#define hssHeadless_h

#include "hssAppArgs.h"
#include "hssTrainingSession.h"

namespace hss::app
{
/// Session options from the command line: --set metrics.healthy_force_limit=N
/// is the app's, every other key goes to the simulation. False + message on a bad value.
bool SessionOptionsFromArgs(const AppArgs& a, SessionOptions& o, std::string& error);
/// Runs the headless session; returns the process exit code.
int RunHeadless(const AppArgs& a);
}

#endif
