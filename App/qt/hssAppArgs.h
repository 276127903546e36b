// Command line of hss-app.
#ifndef hssAppArgs_h
#define hssAppArgs_h

#include <string>
#include <vector>

namespace hss::app
{
struct AppArgs
{
  bool Headless = false;
  bool Help = false;
  std::string Scene; ///< --scene S.json
  /// --script SESSION.csv (hssSessionScript.h) or TRAJ.csv (t,x,y,z in the device frame)
  std::string Script;
  std::string ScoreJson;         ///< --score-json OUT.json: the task's score
  std::string ScoreCsv;          ///< --score-csv OUT.csv
  std::string Record;            ///< --record SESSION.csv (window mode): the session as a script
  bool FramesGiven = false;      ///< --frames was given (else a session script sets the length)
  std::string DataDir;           ///< --data DIR
  int Frames = 75;               ///< --frames N (visual steps of 1/30 s)
  std::string Screenshot;        ///< --screenshot OUT.png
  std::string ForceLog;          ///< --force-log OUT.csv
  std::string MetricsOut;        ///< --metrics OUT.csv
  std::string Compare;           ///< --compare BASELINE.png
  double Threshold = 0.05;       ///< --threshold T (vtkTesting image error)
  bool UseHardware = true;       ///< --no-hardware: always the virtual device
  int Width = 800, Height = 600; ///< --size WxH
  int QuitAfter = 0;             ///< --quit-after N: window mode closes after N frames (0: never)
  std::vector<std::string> Sets; ///< --set KEY=VALUE
  bool RealTime = false;         ///< --realtime: headless against the wall clock
  std::string StatsJson;         ///< --stats-json OUT.json
  double GuiStallAt = -1;        ///< --gui-stall T: the GUI stalls at session time T...
  double GuiStallSeconds = 0.5;  ///< --gui-stall-seconds S: ...for S seconds
  bool PhysicsPaused = false;    ///< --physics-paused: render with the physics paused
  double RenderHz = 30;          ///< --render-hz R (0: as fast as it renders)
  double Seconds = 0;            ///< --seconds S: session length (default Frames / 30)
  std::string HapticServer;      ///< --haptic-server NAME
  std::string DeviceConfig;      ///< --device-config FILE (WoodenHaptics JSON)
  /// --shadows on|off: the instrument's shadow on the tissue (hssViewShadows.h)
  bool Shadows = false;
  /// --camera-orbit AZIMUTH,ELEVATION (degrees): the main view turned about
  /// its focal point (vtkCamera::Azimuth, then Elevation) before the run
  bool CameraOrbit = false;
  double OrbitAzimuth = 0, OrbitElevation = 0;
  /// --tissue-opacity A (0 < A <= 1): the organs' outer surfaces drawn at
  /// this opacity, their cut faces opaque (an incision inside the tissue shows)
  double TissueOpacity = 1;
  /// --draw-frames: on the simulated clock draw every frame (default: only
  /// the last state, for the screenshot; the frames still sample and score)
  bool DrawFrames = false;
};

/// Parses argv; false with a message naming the bad argument.
bool ParseAppArgs(int argc, char** argv, AppArgs& a, std::string& error);
const char* AppUsage();
} // namespace hss::app

#endif
