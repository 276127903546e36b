#include "hssAppArgs.h"

#include "hssParse.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace hss::app
{
const char* AppUsage()
{
  return "usage: hss-app [--scene S.json] [--data DIR] [--no-hardware] [--set KEY=VALUE]...\n"
         "               [--quit-after N [--screenshot OUT.png]]\n"
         "               [--record SESSION.csv] (writes the session in --script's format)\n"
         "       hss-app --headless [--scene S.json] [--script SESSION.csv|TRAJ.csv] [--frames N]\n"
         "               [--screenshot OUT.png] [--force-log OUT.csv] [--metrics OUT.csv]\n"
         "               [--score-json OUT.json] [--score-csv OUT.csv] (the task's score)\n"
         "               [--compare BASELINE.png [--threshold T]] [--size WxH]\n"
         "               [--realtime] [--seconds S] [--render-hz R] [--stats-json OUT.json]\n"
         "               [--gui-stall T [--gui-stall-seconds S]] [--physics-paused]\n"
         "               [--draw-frames] (simulated clock: draw every frame, not just the last)\n"
         "       both modes: [--haptic-server NAME] (the device and loop of a running\n"
         "               `hss haptic-server`; also the scene key haptic.server)\n"
         "               [--device-config FILE] (a WoodenHaptics device's JSON file)\n"
         "               [--shadows on|off] (the instrument's shadow on the tissue; off)\n"
         "               [--camera-orbit AZIMUTH,ELEVATION] (degrees: the main view turned\n"
         "               about its focal point) [--tissue-opacity A] (0 < A <= 1: the\n"
         "               organs' outer surfaces see-through, their cut faces opaque)\n"
         "--realtime: threads against the wall clock (default headless: simulated time,\n"
         "  deterministic); --render-hz 0 renders as fast as it can\n"
         "--set keys: any key of the simulation's scene (e.g. response.deformation=penalty|"
         "contact|spring,\n"
         "  response.feedback=penalty|deformable|spring, force.threshold=N, "
         "force.common_force=N),\n"
         "  and metrics.healthy_force_limit=N (N on healthy tissue counted as an error)\n";
}

bool ParseAppArgs(int argc, char** argv, AppArgs& a, std::string& error)
{
  for (int i = 1; i < argc; ++i)
  {
    const std::string arg = argv[i];
    auto value = [&](std::string& out)
    {
      if (i + 1 >= argc)
      {
        error = "missing value after " + arg;
        return false;
      }
      out = argv[++i];
      return true;
    };
    std::string v;
    if (arg == "--headless")
    {
      a.Headless = true;
    }
    else if (arg == "--help" || arg == "-h")
    {
      a.Help = true;
    }
    else if (arg == "--no-hardware")
    {
      a.UseHardware = false;
    }
    else if (arg == "--realtime")
    {
      a.RealTime = true;
    }
    else if (arg == "--physics-paused")
    {
      a.PhysicsPaused = true;
    }
    else if (arg == "--draw-frames")
    {
      a.DrawFrames = true;
    }
    else if (arg == "--device-config")
    {
      if (!value(a.DeviceConfig))
      {
        return false;
      }
      if (a.DeviceConfig.empty())
      {
        error = arg + " needs a value";
        return false;
      }
    }
    else if (arg == "--stats-json" || arg == "--haptic-server")
    {
      if (!value(v))
      {
        return false;
      }
      if (v.empty())
      {
        error = arg + " needs a value";
        return false;
      }
      (arg == "--stats-json" ? a.StatsJson : a.HapticServer) = v;
    }
    else if (arg == "--gui-stall" || arg == "--gui-stall-seconds" || arg == "--render-hz" ||
      arg == "--seconds")
    {
      if (!value(v))
      {
        return false;
      }
      double x = 0;
      const double hi = arg == "--render-hz" ? 1000 : 1e6;
      if (!hss::ParseFiniteNumber(v, x) || !(x >= 0 && x <= hi))
      {
        error = arg + " needs a number from 0 to " + (arg == "--render-hz" ? "1000" : "1e6") +
          ", got '" + v + "'";
        return false;
      }
      (arg == "--gui-stall"              ? a.GuiStallAt
          : arg == "--gui-stall-seconds" ? a.GuiStallSeconds
          : arg == "--render-hz"         ? a.RenderHz
                                         : a.Seconds) = x;
    }
    else if (arg == "--scene" || arg == "--script" || arg == "--data" || arg == "--screenshot" ||
      arg == "--force-log" || arg == "--metrics" || arg == "--compare" || arg == "--score-json" ||
      arg == "--score-csv" || arg == "--record")
    {
      if (!value(v))
      {
        return false;
      }
      std::string* dst = arg == "--scene" ? &a.Scene
        : arg == "--script"               ? &a.Script
        : arg == "--data"                 ? &a.DataDir
        : arg == "--screenshot"           ? &a.Screenshot
        : arg == "--force-log"            ? &a.ForceLog
        : arg == "--metrics"              ? &a.MetricsOut
        : arg == "--score-json"           ? &a.ScoreJson
        : arg == "--score-csv"            ? &a.ScoreCsv
        : arg == "--record"               ? &a.Record
                                          : &a.Compare;
      *dst = v;
    }
    else if (arg == "--shadows")
    {
      if (!value(v))
      {
        return false;
      }
      if (v != "on" && v != "off")
      {
        error = "--shadows needs on or off, got '" + v + "'";
        return false;
      }
      a.Shadows = v == "on";
    }
    else if (arg == "--camera-orbit")
    {
      if (!value(v))
      {
        return false;
      }
      const auto comma = v.find(',');
      double az = 0, el = 0;
      if (comma == std::string::npos || !hss::ParseFiniteNumber(v.substr(0, comma), az) ||
        !hss::ParseFiniteNumber(v.substr(comma + 1), el) || std::fabs(az) > 360 ||
        std::fabs(el) > 89)
      {
        error = "--camera-orbit needs AZIMUTH,ELEVATION in degrees (|azimuth| <= 360, |elevation| "
                "<= 89), got '" +
          v + "'";
        return false;
      }
      a.CameraOrbit = true;
      a.OrbitAzimuth = az;
      a.OrbitElevation = el;
    }
    else if (arg == "--frames")
    {
      if (!value(v))
      {
        return false;
      }
      long long n = 0;
      if (!hss::ParseInteger(v, n) || n < 1 || n > 1000000)
      {
        error = "--frames needs a whole number from 1 to 1000000, got '" + v + "'";
        return false;
      }
      a.Frames = static_cast<int>(n);
      a.FramesGiven = true;
    }
    else if (arg == "--quit-after")
    {
      if (!value(v))
      {
        return false;
      }
      long long n = 0;
      if (!hss::ParseInteger(v, n) || n < 1 || n > 100000000)
      {
        error = "--quit-after needs a whole number of frames >= 1, got '" + v + "'";
        return false;
      }
      a.QuitAfter = static_cast<int>(n);
    }
    else if (arg == "--tissue-opacity")
    {
      if (!value(v))
      {
        return false;
      }
      if (!hss::ParseFiniteNumber(v, a.TissueOpacity) ||
        !(a.TissueOpacity > 0 && a.TissueOpacity <= 1))
      {
        error = "--tissue-opacity needs a number in (0, 1], got '" + v + "'";
        return false;
      }
    }
    else if (arg == "--threshold")
    {
      if (!value(v))
      {
        return false;
      }
      if (!hss::ParseFiniteNumber(v, a.Threshold) || !(a.Threshold >= 0))
      {
        error = "--threshold needs a number >= 0, got '" + v + "'";
        return false;
      }
    }
    else if (arg == "--size")
    {
      if (!value(v))
      {
        return false;
      }
      const auto x = v.find('x');
      long long w = 0, h = 0;
      if (x == std::string::npos || !hss::ParseInteger(v.substr(0, x), w) ||
        !hss::ParseInteger(v.substr(x + 1), h) || w < 16 || h < 16 || w > 8192 || h > 8192)
      {
        error = "--size needs WxH (16..8192), got '" + v + "'";
        return false;
      }
      a.Width = static_cast<int>(w);
      a.Height = static_cast<int>(h);
    }
    else if (arg == "--set")
    {
      if (!value(v))
      {
        return false;
      }
      if (v.find('=') == std::string::npos)
      {
        error = "--set needs KEY=VALUE, got '" + v + "'";
        return false;
      }
      a.Sets.push_back(v);
    }
    else
    {
      error = "unknown argument '" + arg + "'";
      return false;
    }
  }
  return true;
}
} // namespace hss::app
