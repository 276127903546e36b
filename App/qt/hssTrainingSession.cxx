#include "hssTrainingSession.h"

#include "hssSimulation.h"

#include "hssAppData.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <pthread.h>
#include <sched.h>

#include <cmath>
#include <sstream>
#include <thread>

namespace hss::app
{
namespace
{
hss::response::ForceMapSettings FilterOf(const ResponseOptions& o)
{
  hss::response::ForceMapSettings s;
  s.ForceThreshold = o.ForceThreshold;
  s.CommonForce = o.CommonForce;
  return s;
}
} // namespace

TrainingSession::TrainingSession() = default;

TrainingSession::~TrainingSession()
{
  this->Stop();
}

bool TrainingSession::Setup(const SessionOptions& o, std::string& error)
{
  this->Stop();
  this->Runner.reset();
  std::string dataDir;
  if (!EnsureDataDir(o.DataDir, dataDir, error) ||
    !this->SceneCtl.Load(o.SceneFile, dataDir, o.SimulationSets, error))
  {
    return false;
  }
  const auto& settings = this->SceneCtl.GetSimulation().Settings();
  // A scene without a device gets no haptic thread and no shared memory.
  const bool haptics = settings.Device != "none";
  const std::string server = !o.HapticServer.empty() ? o.HapticServer : settings.HapticServer;
  // CPUs: with two or more, the physics thread gets the last one to itself;
  // the haptic loop (and the GUI, see PinGuiThread) the others, so rendering
  // and the physics never share a core (physics.pin=false: no pinning).
  const int cpus = static_cast<int>(std::thread::hardware_concurrency());
  const bool pin = settings.PinThreads && cpus >= 2;
  this->PhysicsCpu = pin ? cpus - 1 : -1;
  this->GuiCpus = pin ? cpus - 1 : 0;
  if (!this->Dev.Open(o.UseHardware, FilterOf(this->SceneCtl.GetOptions()), this->DeviceText,
        haptics, haptics ? server : std::string(), &error, pin ? 0 : -1, o.DeviceConfig))
  {
    return false;
  }
  const hss::response::Simulation& sim = this->SceneCtl.GetSimulation();
  this->PortInUse = sim.HasPort();
  if (this->PortInUse)
  {
    this->PortGeometry = sim.GetPort();
    this->Limits = sim.GetInstrumentLimits();
    this->StartDof = sim.GetInstrumentStart();
    const glm::dvec3 h =
      hss::port::InstrumentPose(this->PortGeometry, this->StartDof, this->Limits).Handle;
    this->HandleStart[0] = h.x;
    this->HandleStart[1] = h.y;
    this->HandleStart[2] = h.z;
  }
  hss::response::PhysicsRunnerConfig cfg;
  cfg.RateHz = settings.PhysicsRateHz;
  cfg.HapticDamping = settings.HapticDamping;
  cfg.MaxPlanes = hss::haptic::SimulationState::MaxContacts;
  cfg.RealTimePriority = o.RealTimePriority;
  cfg.HapticPeriod = 1.0 / this->Dev.RateHz();
  cfg.Cpu = this->PhysicsCpu;
  this->Runner =
    std::make_unique<hss::response::PhysicsRunner>(this->SceneCtl.GetSimulation(), cfg);
  this->Runner->SetToolSource(
    [this](double stamp, double target[3])
    {
      // Real time without a loop: the virtual device's pose at the time
      // since Start (its trajectory's clock); else the loop's latest pose.
      if (this->Script)
      {
        return this->ScriptedTool(this->RealTime ? stamp - this->StartStamp : stamp, target);
      }
      const double poseTime = this->RealTime ? stamp - this->StartStamp : -1.0;
      const hss::haptic::LoopState st = this->Dev.Latest(poseTime);
      if (st.Status != hss::haptic::DeviceStatus::Ok)
      {
        return false; // no pose: the tool stays where it is
      }
      if (this->PortInUse)
      {
        const double jaw = this->SceneCtl.GetSimulation().GetInstrument().Jaw;
        this->DeviceTool(st.Pose.Position, st.Pose.Orientation, jaw, target);
        return true;
      }
      this->DeviceToWorld(st.Pose.Position, target);
      return true;
    });
  // The device drives the tool from the first step on (never the scene's script).
  this->SceneCtl.GetSimulation().SetToolTarget(this->SceneCtl.GetToolStart());
  // Steps end just before a haptic tick, which then reads them fresh.
  this->Runner->SetPhaseSource([this] { return this->Dev.LastTickStamp(); });
  this->Runner->SetStepSink(
    [this](const hss::response::PhysicsSnapshot& s) { this->PublishToHaptics(s); });
  this->NextPhysics = 0;
  this->LastFrameStep = ~0ull;
  // The scene's task: touching the tumour is the palpation task, not an
  // error; a task's own healthy-force limit wins over the default.
  this->Metric.SetTumourIsTarget(settings.Task.Type == "palpation");
  this->Metric.SetHealthyForceLimit(
    settings.Task.Type != "free" ? settings.Task.HealthyForceLimit : o.HealthyForceLimit);
  this->Metric.Reset();
  this->Tracker.Setup(this->SceneCtl.GetSimulation());
  this->Script.reset();
  this->GuiKind = this->SceneCtl.GetSimulation().GetInstrumentKind();
  return true;
}

bool TrainingSession::ScriptedTool(double t, double target[3])
{
  // On the physics thread: the simulation is this thread's.
  hss::response::Simulation& sim = this->SceneCtl.GetSimulation();
  const SessionScript::Row r = this->Script->Sample(t);
  if (r.Instrument != sim.GetInstrumentKind())
  {
    sim.SetInstrumentKind(r.Instrument);
  }
  if (this->Script->GetKind() == SessionScript::Kind::Instrument)
  {
    hss::port::Dof d;
    d.Pitch = r.V[0];
    d.Yaw = r.V[1];
    d.Insertion = r.V[2];
    d.Roll = r.V[3];
    d.Jaw = r.Jaw;
    sim.SetInstrument(d);
    const glm::dvec3 tip =
      hss::port::InstrumentPose(this->PortGeometry, sim.GetInstrument(), this->Limits).Tip;
    target[0] = tip.x;
    target[1] = tip.y;
    target[2] = tip.z;
  }
  else if (this->PortInUse)
  {
    this->DeviceTool(r.V, r.V + 3, r.Jaw, target); // the twist of its quaternion is the roll
  }
  else
  {
    this->DeviceToWorld(r.V, target);
  }
  sim.SetGrasp(r.Jaw >= 0.5);
  return true;
}

bool TrainingSession::SetSessionScript(const SessionScript& script, std::string& error)
{
  if (script.GetKind() == SessionScript::Kind::Instrument && !this->PortInUse)
  {
    error = "the session script gives the instrument's DOF (pitch, yaw, insertion, roll), but the "
            "scene has no port for it (instrument.port)";
    return false;
  }
  this->Script = std::make_unique<SessionScript>(script);
  // The virtual device follows the handle (its rows, in the device frame).
  std::ostringstream csv;
  csv.precision(17);
  csv << "t,x,y,z\n";
  for (const SessionScript::Row& r : script.Rows())
  {
    double d[3] = { r.V[0], r.V[1], r.V[2] };
    if (script.GetKind() == SessionScript::Kind::Instrument)
    {
      hss::port::Dof dof;
      dof.Pitch = r.V[0];
      dof.Yaw = r.V[1];
      dof.Insertion = r.V[2];
      const glm::dvec3 h = hss::port::InstrumentPose(this->PortGeometry, dof, this->Limits).Handle;
      d[0] = h.x - this->HandleStart[0];
      d[1] = h.y - this->HandleStart[1];
      d[2] = h.z - this->HandleStart[2];
    }
    csv << r.T << "," << d[0] << "," << d[1] << "," << d[2] << "\n";
  }
  hss::haptic::Trajectory t;
  if (!t.Parse(csv.str(), error))
  {
    error = "the session script's handle path: " + error;
    return false;
  }
  this->Dev.SetTrajectory(t);
  return true;
}

hss::score::ExcisionScore TrainingSession::Score(double t)
{
  if (this->Runner && this->Runner->Running())
  {
    return this->Tracker.Score(this->SceneCtl, t);
  }
  return this->Tracker.Score(this->SceneCtl.GetSimulation(), t);
}

std::string TrainingSession::InstrumentAt(double t) const
{
  return this->Script ? this->Script->Sample(t).Instrument : this->GuiKind;
}

void TrainingSession::SetInstrument(const std::string& kind)
{
  this->GuiKind = kind;
  this->Runner->Post([kind](hss::response::Simulation& s) { s.SetInstrumentKind(kind); });
}

void TrainingSession::SetJaw(bool closed)
{
  this->Runner->Post([closed](hss::response::Simulation& s) { s.SetGrasp(closed); });
}

void TrainingSession::PublishToHaptics(const hss::response::PhysicsSnapshot& s)
{
  if (!this->Dev.HasHaptics())
  {
    return;
  }
  hss::haptic::SimulationState sim;
  sim.Time = s.Time;
  sim.Stamp = s.Stamp;
  const double* origin = this->PortInUse ? this->HandleStart : this->SceneCtl.GetToolStart();
  const int n =
    std::min<int>(static_cast<int>(s.Planes.size()), hss::haptic::SimulationState::MaxContacts);
  sim.NumContacts = n;
  // With a port the hand holds the handle: the tip's planes and force reach
  // it through the lever (hss::port::PlaneAtHandle, TipForceAtHandle).
  const hss::port::Pose pose =
    this->PortInUse ? this->PoseForTip(s.ToolPosition) : hss::port::Pose{};
  for (int c = 0; c < n; ++c)
  {
    hss::port::Plane p;
    const hss::response::HapticPlane& in = s.Planes[c];
    p.Point = glm::dvec3(in.Point[0], in.Point[1], in.Point[2]);
    p.Normal = glm::dvec3(in.Normal[0], in.Normal[1], in.Normal[2]);
    p.Stiffness = in.Stiffness;
    p.Damping = in.Damping;
    if (this->PortInUse)
    {
      p = hss::port::PlaneAtHandle(pose, p);
    }
    hss::haptic::ContactPlane& q = sim.Contacts[c];
    for (int k = 0; k < 3; ++k)
    {
      q.Point[k] = p.Point[k] - origin[k];
      q.Normal[k] = p.Normal[k];
    }
    q.Stiffness = p.Stiffness;
    q.Damping = p.Damping;
  }
  glm::dvec3 f(s.FeedbackForce[0], s.FeedbackForce[1], s.FeedbackForce[2]);
  if (this->PortInUse)
  {
    f = hss::port::TipForceAtHandle(pose, f);
  }
  sim.Force[0] = f.x;
  sim.Force[1] = f.y;
  sim.Force[2] = f.z;
  this->Dev.Publish(sim);
}

bool TrainingSession::SetOptions(const ResponseOptions& o, std::string& error)
{
  if (!this->SceneCtl.SetOptions(o, error))
  {
    return false;
  }
  this->Runner->Post([o](hss::response::Simulation& s) { SceneController::Apply(o, s); });
  this->Dev.SetFilter(FilterOf(o));
  return true;
}

hss::port::Dof TrainingSession::DeviceDof(
  const double d[3], const double orientation[4], double jaw) const
{
  const glm::dvec3 handle(
    this->HandleStart[0] + d[0], this->HandleStart[1] + d[1], this->HandleStart[2] + d[2]);
  return hss::port::FromHandle(this->PortGeometry, handle, DeviceSession::Twist(orientation), jaw,
    this->Limits, this->StartDof);
}

void TrainingSession::DeviceTool(
  const double d[3], const double orientation[4], double jaw, double target[3])
{
  hss::response::Simulation& sim = this->SceneCtl.GetSimulation();
  sim.SetInstrument(this->DeviceDof(d, orientation, jaw));
  const glm::dvec3 tip =
    hss::port::InstrumentPose(this->PortGeometry, sim.GetInstrument(), this->Limits).Tip;
  target[0] = tip.x;
  target[1] = tip.y;
  target[2] = tip.z;
}

hss::port::Pose TrainingSession::PoseForTip(const double tip[3]) const
{
  const glm::dvec3 w = glm::dvec3(tip[0], tip[1], tip[2]) - this->PortGeometry.Position;
  const hss::port::Dof d =
    hss::port::FromDirection(this->PortGeometry, w, std::sqrt(glm::dot(w, w)), 0, 0, this->Limits);
  return hss::port::InstrumentPose(this->PortGeometry, d, this->Limits);
}

void TrainingSession::DeviceToWorld(const double d[3], double w[3]) const
{
  if (this->PortInUse)
  {
    const double identity[4] = { 1, 0, 0, 0 };
    const hss::port::Dof dof = this->DeviceDof(d, identity, 0);
    const glm::dvec3 tip = hss::port::InstrumentPose(this->PortGeometry, dof, this->Limits).Tip;
    w[0] = tip.x;
    w[1] = tip.y;
    w[2] = tip.z;
    return;
  }
  const double* s = this->SceneCtl.GetToolStart();
  for (int k = 0; k < 3; ++k)
  {
    w[k] = s[k] + d[k];
  }
}

void TrainingSession::WorldToDevice(const double w[3], double d[3]) const
{
  if (this->PortInUse)
  {
    const glm::dvec3 h = this->PoseForTip(w).Handle;
    d[0] = h.x - this->HandleStart[0];
    d[1] = h.y - this->HandleStart[1];
    d[2] = h.z - this->HandleStart[2];
    return;
  }
  const double* s = this->SceneCtl.GetToolStart();
  for (int k = 0; k < 3; ++k)
  {
    d[k] = w[k] - s[k];
  }
}

hss::haptic::Trajectory TrainingSession::DefaultScript(double depth) const
{
  const double* n = this->SceneCtl.GetPushDirection();
  const double approach = this->SceneCtl.GetApproachDistance();
  const double times[5] = { 0.0, 1.0, 2.0, 2.5, 3.5 };
  const double along[5] = { 0.0, approach, approach + depth, approach + depth, 0.0 };
  std::ostringstream csv;
  csv.precision(17);
  csv << "t,x,y,z\n";
  for (int i = 0; i < 5; ++i)
  {
    // The tip's path; with a port the device holds the handle that puts it there.
    const double* start = this->SceneCtl.GetToolStart();
    const double tip[3] = { start[0] + along[i] * n[0], start[1] + along[i] * n[1],
      start[2] + along[i] * n[2] };
    double d[3];
    this->WorldToDevice(tip, d);
    csv << times[i] << "," << d[0] << "," << d[1] << "," << d[2] << "\n";
  }
  hss::haptic::Trajectory t;
  std::string error;
  t.Parse(csv.str(), error); // well-formed by construction
  return t;
}

void TrainingSession::PinGuiThread()
{
  if (this->GuiCpus <= 0)
  {
    return;
  }
  cpu_set_t set;
  CPU_ZERO(&set);
  for (int c = 0; c < this->GuiCpus && c < CPU_SETSIZE; ++c)
  {
    CPU_SET(c, &set);
  }
  pthread_setaffinity_np(pthread_self(), sizeof(set), &set); // quiet fallback
}

void TrainingSession::Start()
{
  if (this->RealTime)
  {
    return;
  }
  this->PinGuiThread();
  this->StartStamp = DeviceSession::Now();
  this->RealTime = true;
  this->Dev.Start();
  this->Runner->Start();
}

void TrainingSession::Stop()
{
  if (this->Runner)
  {
    this->Runner->Stop();
  }
  this->Dev.Stop();
  this->RealTime = false;
}

void TrainingSession::LatestDeviceForce(double f[3]) const
{
  const hss::haptic::LoopState s = this->Dev.Latest();
  for (int k = 0; k < 3; ++k)
  {
    f[k] = s.DeviceForce[k];
  }
}

bool TrainingSession::Frame(double t)
{
  const hss::response::PhysicsSnapshot* snap = this->Runner->AcquireSnapshot();
  if (!snap)
  {
    return false;
  }
  const bool fresh = snap->Step != this->LastFrameStep;
  this->LastFrameStep = snap->Step;
  this->SceneCtl.Update(*snap);

  const hss::haptic::LoopState state = this->Dev.Latest();
  MetricsSample m;
  m.Time = t;
  for (int k = 0; k < 3; ++k)
  {
    m.ToolPosition[k] = this->SceneCtl.GetToolCenter()[k];
    m.DeviceForce[k] = state.FilteredForce[k];
  }
  m.HealthyForce = this->SceneCtl.GetHealthyForce();
  m.ToolInTumour = this->SceneCtl.GetToolInTumour();
  m.Contacts = this->SceneCtl.GetNumberOfContacts();
  this->Metric.Add(m);
  this->Tracker.AddFrame(t, this->SceneCtl, m.HealthyForce, this->InstrumentAt(t));
  return fresh;
}

void TrainingSession::Restart()
{
  this->Runner->Restart();
  this->Metric.Reset();
  this->Tracker.Reset();
}

std::string TrainingSession::PhysicsFailure() const
{
  return this->Runner ? this->Runner->FailureMessage() : std::string();
}
} // namespace hss::app
