// One training session: the scene, the device and its haptic loop, the
// physics thread between them, the training metrics.
//
// Three rates, decoupled. The haptic loop (1 kHz, its own thread, or a haptic
// server's) renders the local contact model the physics thread publishes
// after every step. The physics thread (physics.rate_hz, default 1 kHz) reads
// the device pose, steps the simulation and publishes. The GUI (the window's
// timer, or the headless frame loop) renders the newest physics snapshot at
// the display rate; nothing the hand feels waits for it.
//
// Start() runs the threads against the wall clock. Advance() runs the same
// steps on a logical clock instead (headless runs, tests): every haptic tick
// first runs the physics steps that are due, so runs are deterministic.
#ifndef hssTrainingSession_h
#define hssTrainingSession_h

#include "hssDeviceSession.h"
#include "hssExcisionTracker.h"
#include "hssPhysicsRunner.h"
#include "hssPort.h"
#include "hssSceneController.h"
#include "hssSessionScript.h"
#include "hssTrainingMetrics.h"

#include <memory>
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
  std::string HapticServer;     ///< shared-memory name (--haptic-server; overrides haptic.server)
  std::string DeviceConfig;     ///< --device-config FILE (WoodenHaptics JSON)
  bool RealTimePriority = true; ///< SCHED_FIFO for the physics thread when granted
};

class TrainingSession
{
public:
  TrainingSession();
  ~TrainingSession();

  bool Setup(const SessionOptions& o, std::string& error);

  SceneController& Scene() { return this->SceneCtl; }
  DeviceSession& Device() { return this->Dev; }
  TrainingMetrics& Metrics() { return this->Metric; }
  ExcisionTracker& Excision() { return this->Tracker; }
  /// The task's score now (GUI thread). With the physics thread running,
  /// from the meshes as last shown (current positions); else from the
  /// simulation in the tissue's rest positions (ExcisionTracker::Score).
  hss::score::ExcisionScore Score(double t);
  hss::response::PhysicsRunner& Physics() { return *this->Runner; }
  const std::string& DeviceDescription() const { return this->DeviceText; }

  /// Changes the response options (on the physics thread, before its next
  /// step) and the loop's force filter and clamp (at its next tick).
  bool SetOptions(const ResponseOptions& o, std::string& error);

  /// Device frame <-> world: the device origin is the tool's start position.
  /// With a port (instrument.port) the device holds the instrument's handle:
  /// its origin is the handle's start, and the tool (the tip) is where the
  /// shaft through the port puts it (the fulcrum: hssPort.h); WorldToDevice
  /// gives the handle position that puts the tip at w (the mouse drags the tip).
  void DeviceToWorld(const double d[3], double w[3]) const;
  void WorldToDevice(const double w[3], double d[3]) const;
  /// The scene's instrument goes through a port; its geometry.
  bool HasPort() const { return this->PortInUse; }
  const hss::port::Port& Port() const { return this->PortGeometry; }
  const hss::port::Limits& PortLimits() const { return this->Limits; }
  /// Through a port: the instrument's DOF for a device pose, the handle at
  /// `d` (device frame; FromHandle) and the roll the orientation's twist
  /// (DeviceSession::Twist), with `jaw`.
  hss::port::Dof DeviceDof(const double d[3], const double orientation[4], double jaw) const;
  /// The instrument's pose for a tip position (world), the shaft through the port.
  hss::port::Pose PoseForTip(const double tip[3]) const;

  /// The default scripted push (device frame): approach the tissue along the
  /// push direction, press `depth` m in, hold, retract.
  hss::haptic::Trajectory DefaultScript(double depth = 0.006) const;

  /// Replays a session script (before Start or Advance): each physics step
  /// takes the instrument (its DOF through the port, or the device pose),
  /// its kind and its jaw from the script at that step's time; the virtual
  /// device follows the matching handle positions. False with a message
  /// when the script needs a port the scene lacks.
  bool SetSessionScript(const SessionScript& script, std::string& error);
  /// The instrument in use at session time t (the script's, else the GUI's).
  std::string InstrumentAt(double t) const;
  /// The GUI's choice of instrument (probe, scalpel, grasper) and jaw
  /// (interactive sessions): reaches the physics before its next step.
  void SetInstrument(const std::string& kind);
  void SetJaw(bool closed);
  const std::string& GuiInstrument() const { return this->GuiKind; }

  /// Real time: the haptic loop's thread (in-process loop) and the physics
  /// thread. Stop() joins both (the loop's last act is a zero force).
  /// (Start pins the calling thread, the GUI's, to the CPUs the physics
  /// does not use.)
  void Start();
  void Stop();

  /// Logical clock: haptic ticks up to time t, each after the physics steps
  /// due by then; perTick(LoopState) after each tick.
  template<typename F>
  void Advance(double t, F&& perTick)
  {
    this->Dev.RunUntil(
      t,
      [this](double tick)
      {
        while (this->NextPhysics <= tick + 1e-12)
        {
          this->Runner->StepAt(tick);
          this->NextPhysics += this->Runner->Period();
        }
      },
      perTick);
  }

  /// The visual frame at session time t (GUI thread): the newest physics
  /// snapshot into the scene's display grids, one metrics sample. False
  /// when the physics has published nothing new since the last frame.
  bool Frame(double t);
  /// The force (N) the latest loop tick sent to the device: after the force
  /// filter and the safety envelope (the clamp, the ramp-in and watchdog
  /// gains). What the force gauge and plot show.
  void LatestDeviceForce(double f[3]) const;

  /// Back to the rest state (tissue and tool) and a fresh metrics record;
  /// resumes a physics that failed.
  void Restart();
  /// Why the physics stopped ("" while it runs).
  std::string PhysicsFailure() const;

private:
  void PinGuiThread();
  void PublishToHaptics(const hss::response::PhysicsSnapshot& s);
  bool ScriptedTool(double t, double target[3]); ///< physics thread
  /// Through a port: puts the instrument at the device pose (physics thread).
  void DeviceTool(const double d[3], const double orientation[4], double jaw, double target[3]);

  SceneController SceneCtl;
  DeviceSession Dev;
  TrainingMetrics Metric;
  std::unique_ptr<hss::response::PhysicsRunner> Runner;
  std::string DeviceText;
  double NextPhysics = 0;
  double StartStamp = 0; ///< CLOCK_MONOTONIC at Start()
  bool RealTime = false;
  int PhysicsCpu = -1; ///< the physics thread's CPU (-1: not pinned)
  int GuiCpus = 0;     ///< the GUI thread's CPUs are 0 .. GuiCpus-1 (0: not pinned)
  unsigned long long LastFrameStep = ~0ull;
  ExcisionTracker Tracker;
  std::unique_ptr<SessionScript> Script; ///< set before the threads run, read-only after
  std::string GuiKind;                   ///< GUI thread
  // The port (set in Setup, read-only after: any thread).
  bool PortInUse = false;
  hss::port::Port PortGeometry;
  hss::port::Limits Limits;
  hss::port::Dof StartDof;
  double HandleStart[3] = { 0, 0, 0 };
};
} // namespace hss::app

#endif
