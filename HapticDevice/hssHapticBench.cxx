#include "hssHapticBench.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace hss::haptic
{
namespace
{
/// The handle as a device: a mass on a damper, pushed by the hand and by the
/// force the loop commands (held over a tick).
class PlantDevice : public Device
{
public:
  explicit PlantDevice(const WallParams& p)
    : P(p)
  {
    this->DefaultLimits.MaxForce = 1e6;
  }
  DeviceInfo Info() const override
  {
    DeviceInfo i;
    i.Driver = "plant";
    return i;
  }
  bool CanOutputForce() const override { return true; }
  DeviceStatus Read(double, DevicePose& pose) override
  {
    pose = DevicePose{};
    pose.Position[0] = this->X;
    pose.Velocity[0] = this->V;
    pose.HasVelocity = 1;
    return DeviceStatus::Ok;
  }
  bool WriteForce(const double f[3]) override
  {
    this->F = f[0];
    return true;
  }
  void Advance(double dt)
  {
    const double h = dt / this->P.Substeps;
    for (int i = 0; i < this->P.Substeps; ++i)
    {
      const double a = (this->P.UserForce + this->F - this->P.Damping * this->V) / this->P.Mass;
      this->V += a * h;
      this->X += this->V * h;
    }
  }
  WallParams P;
  double X = -0.002, V = 0, F = 0;
};

class PassFilter : public ForceOutputFilter
{
public:
  void Apply(const double in[3], double out[3]) override
  {
    out[0] = in[0], out[1] = in[1], out[2] = in[2];
  }
};
} // namespace

double WallPeakToPeak(ForceMode mode, double k, const WallParams& p)
{
  PlantDevice plant(p);
  LoopConfig cfg;
  cfg.RateHz = p.LoopRateHz;
  cfg.Mode = mode;
  cfg.RampInSeconds = 0; // the wall is there from the start
  cfg.WatchdogTimeout = 2.0 / p.SimRateHz;
  cfg.RealTimePriority = false;
  HapticLoop loop(&plant, cfg);
  loop.SetFilter(std::make_unique<PassFilter>()); // the rendering itself, no force map
  const double dt = 1.0 / p.LoopRateHz;
  const int ticks = int(std::lround(p.Seconds / dt));
  const int windowStart = ticks - int(std::lround(p.WindowSeconds / dt));
  double nextSim = 0;
  double lo = 1e300, hi = -1e300;
  for (int i = 0; i < ticks; ++i)
  {
    const double t = i * dt;
    if (t >= nextSim - 1e-12)
    {
      nextSim += 1.0 / p.SimRateHz;
      SimulationState s;
      s.Time = t;
      if (mode == ForceMode::Local)
      {
        // The wall x >= 0 as a contact plane with the normal -x.
        s.NumContacts = 1;
        s.Contacts[0] = ContactPlane{ { 0, 0, 0 }, { -1, 0, 0 }, k, 0 };
      }
      else
      {
        s.Force[0] = plant.X > 0 ? -k * plant.X : 0.0;
      }
      loop.PublishSimulation(s);
    }
    loop.Tick(t);
    plant.Advance(dt);
    if (!std::isfinite(plant.X))
    {
      return INFINITY;
    }
    if (i >= windowStart)
    {
      lo = std::min(lo, plant.X);
      hi = std::max(hi, plant.X);
    }
  }
  return hi - lo;
}

bool WallUnstable(ForceMode mode, double k, const WallParams& p)
{
  return WallPeakToPeak(mode, k, p) > 0.1 * p.UserForce / k;
}

double WallStabilityLimit(ForceMode mode, const WallParams& p, double kMin, double kMax)
{
  if (WallUnstable(mode, kMin, p))
  {
    return kMin;
  }
  double stable = kMin, unstable = -1;
  for (double k = kMin * 1.5; k <= kMax; k *= 1.5)
  {
    if (WallUnstable(mode, k, p))
    {
      unstable = k;
      break;
    }
    stable = k;
  }
  if (unstable < 0)
  {
    return kMax;
  }
  for (int i = 0; i < 10; ++i)
  {
    const double mid = std::sqrt(stable * unstable);
    (WallUnstable(mode, mid, p) ? unstable : stable) = mid;
  }
  return stable;
}

double TickCostNs(int ticks)
{
  VirtualDevice dev;
  Trajectory tr;
  std::string error;
  tr.Parse("t,x,y,z\n0,0,0,0.01\n1,0.02,0.01,-0.01\n", error);
  dev.SetTrajectory(tr);
  LoopConfig cfg;
  cfg.RealTimePriority = false;
  HapticLoop loop(&dev, cfg);
  SimulationState s;
  s.CouplingEnabled = 1;
  s.CouplingStiffness = 200;
  s.CouplingDamping = 1;
  s.NumContacts = SimulationState::MaxContacts;
  for (int c = 0; c < s.NumContacts; ++c)
  {
    const double a = 0.7 * c;
    s.Contacts[c] =
      ContactPlane{ { 0, 0, 0 }, { std::sin(a) * 0.6, std::cos(a) * 0.6, 0.8 }, 300, 1 };
  }
  const double dt = 0.001;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < ticks; ++i)
  {
    if (i % 33 == 0)
    {
      loop.PublishSimulation(s);
    }
    loop.Tick(i * dt);
  }
  const auto t1 = std::chrono::steady_clock::now();
  return std::chrono::duration<double, std::nano>(t1 - t0).count() / ticks;
}
} // namespace hss::haptic
