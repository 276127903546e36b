#include "hssTrainingSession.h"

#include "hssSimulation.h"

#include "hssAppData.h"

#include <cmath>
#include <sstream>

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

bool TrainingSession::Setup(const SessionOptions& o, std::string& error)
{
  std::string dataDir;
  if (!EnsureDataDir(o.DataDir, dataDir, error) ||
    !this->SceneCtl.Load(o.SceneFile, dataDir, o.SimulationSets, error))
  {
    return false;
  }
  // A scene without a device gets no haptic thread.
  const bool haptics = this->SceneCtl.GetSimulation().Settings().Device != "none";
  this->Dev.Open(o.UseHardware, FilterOf(this->SceneCtl.GetOptions()), this->DeviceText, haptics);
  this->Metric.Reset();
  this->Metric.SetHealthyForceLimit(o.HealthyForceLimit);
  return true;
}

bool TrainingSession::SetOptions(const ResponseOptions& o, std::string& error)
{
  if (!this->SceneCtl.SetOptions(o, error))
  {
    return false;
  }
  this->Dev.SetFilter(FilterOf(o));
  return true;
}

void TrainingSession::DeviceToWorld(const double d[3], double w[3]) const
{
  const double* s = this->SceneCtl.GetToolStart();
  for (int k = 0; k < 3; ++k)
  {
    w[k] = s[k] + d[k];
  }
}

void TrainingSession::WorldToDevice(const double w[3], double d[3]) const
{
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
    csv << times[i] << "," << along[i] * n[0] << "," << along[i] * n[1] << "," << along[i] * n[2]
        << "\n";
  }
  hss::haptic::Trajectory t;
  std::string error;
  t.Parse(csv.str(), error); // well-formed by construction
  return t;
}

void TrainingSession::LatestDeviceForce(double f[3]) const
{
  const hss::haptic::LoopState s = this->Dev.Latest();
  for (int k = 0; k < 3; ++k)
  {
    f[k] = s.FilteredForce[k];
  }
}

void TrainingSession::Frame(double t, double dt)
{
  const hss::haptic::LoopState state = this->Dev.Latest();
  double target[3];
  this->DeviceToWorld(state.Pose.Position, target);
  this->SceneCtl.SetToolTarget(target);
  this->SceneCtl.Step(dt);

  // The haptic loop's local model: the tool's contacts as planes.
  hss::haptic::SimulationState sim;
  sim.Time = t;
  const auto& contacts = this->SceneCtl.GetToolContacts();
  sim.NumContacts = 0;
  for (const ToolContact& c : contacts)
  {
    if (sim.NumContacts >= hss::haptic::SimulationState::MaxContacts)
    {
      break;
    }
    hss::haptic::ContactPlane& p = sim.Contacts[sim.NumContacts++];
    for (int k = 0; k < 3; ++k)
    {
      p.Point[k] = c.Point[k] - this->SceneCtl.GetToolStart()[k];
      p.Normal[k] = c.Normal[k];
    }
    p.Stiffness = this->SceneCtl.GetContactStiffness();
    p.Damping = 1.0;
  }
  for (int k = 0; k < 3; ++k)
  {
    sim.Force[k] = this->SceneCtl.GetFeedbackForce()[k];
  }
  this->Dev.Publish(sim);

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
}
} // namespace hss::app
