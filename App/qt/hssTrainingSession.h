// One training session: the scene, the device and its haptic loop, the
// training metrics. Frame() is the visual step: read the device pose, move the
// tool, step the scene, hand the new local contact model to the haptic loop,
// record the metrics. The window calls it from a QTimer (loop on its thread);
// headless runs tick the loop on a logical clock between frames.
#ifndef hssTrainingSession_h
#define hssTrainingSession_h

#include "hssDeviceSession.h"
#include "hssSceneController.h"
#include "hssTrainingMetrics.h"

#include <string>
#include <vector>

namespace hss::app
{
struct SessionOptions
{
  std::string SceneFile;
  std::string DataDir;
  bool UseHardware = true;
  double HealthyForceLimit = 1.0;          ///< N, metrics error threshold
  std::vector<std::string> SimulationSets; ///< KEY=VALUE for the simulation
};

class TrainingSession
{
public:
  bool Setup(const SessionOptions& o, std::string& error);

  SceneController& Scene() { return this->SceneCtl; }
  DeviceSession& Device() { return this->Dev; }
  TrainingMetrics& Metrics() { return this->Metric; }
  const std::string& DeviceDescription() const { return this->DeviceText; }

  /// Changes the response options and the loop's force filter.
  bool SetOptions(const ResponseOptions& o, std::string& error);

  /// Device frame <-> world: the device origin is the tool's start position.
  void DeviceToWorld(const double d[3], double w[3]) const;
  void WorldToDevice(const double w[3], double d[3]) const;

  /// The default scripted push (device frame): approach the tissue along the
  /// push direction, press `depth` m in, hold, retract.
  hss::haptic::Trajectory DefaultScript(double depth = 0.006) const;

  /// The visual step at session time t (s) with step dt.
  void Frame(double t, double dt);
  /// The device force (N) of the latest loop tick, after the force filter.
  void LatestDeviceForce(double f[3]) const;

private:
  SceneController SceneCtl;
  DeviceSession Dev;
  TrainingMetrics Metric;
  std::string DeviceText;
};
} // namespace hss::app

#endif
