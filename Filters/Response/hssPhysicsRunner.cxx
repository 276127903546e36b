#include "hssPhysicsRunner.h"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <ctime>
#include <exception>

namespace hss::response
{
namespace
{
double MonotonicNow()
{
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

void SleepUntil(double when)
{
  timespec ts;
  ts.tv_sec = static_cast<time_t>(std::floor(when));
  ts.tv_nsec = static_cast<long>((when - std::floor(when)) * 1e9);
  if (ts.tv_nsec >= 1000000000L)
  {
    ts.tv_sec += 1;
    ts.tv_nsec -= 1000000000L;
  }
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR)
  {
  }
}
} // namespace

const char* ToString(PhysicsState s)
{
  switch (s)
  {
    case PhysicsState::Running:
      return "running";
    case PhysicsState::Paused:
      return "paused";
    case PhysicsState::Failed:
      return "failed";
  }
  return "unknown";
}

PhysicsRunner::PhysicsRunner(Simulation& sim, const PhysicsRunnerConfig& config)
  : Sim(sim)
  , Cfg(config)
  , Now(MonotonicNow)
  , Histogram(new std::atomic<uint32_t>[Bins])
{
  this->Cfg.RateHz =
    std::clamp(std::isfinite(this->Cfg.RateHz) ? this->Cfg.RateHz : 1000.0, 1.0, 100000.0);
  this->Cfg.MinRateHz = std::clamp(
    std::isfinite(this->Cfg.MinRateHz) ? this->Cfg.MinRateHz : 250.0, 1.0, this->Cfg.RateHz);
  this->RateNow = this->Cfg.RateHz;
  this->ResetStatistics();
  // The renderer follows cuts by edits (FillTopology), from the versions
  // the simulation has now (where a consumer's copy starts).
  this->Sim.SetRecordTopologyEdits(true);
  this->StartTopologyLog();
}

void PhysicsRunner::StartTopologyLog()
{
  const int organs = this->Sim.GetNumberOfOrgans();
  this->Acks = std::make_shared<TopologyAcks>(organs);
  for (int i = 0; i < organs; ++i)
  {
    this->Acks->Store(i, this->Sim.GetOrganTopologyVersion(i));
  }
  this->Edits.assign(static_cast<size_t>(organs), {});
}

PhysicsRunner::~PhysicsRunner()
{
  this->Stop();
}

void PhysicsRunner::Post(std::function<void(Simulation&)> command)
{
  {
    std::lock_guard<std::mutex> lock(this->CommandMutex);
    this->Commands.push_back(std::move(command));
  }
  if (!this->Running())
  {
    this->RunCommands(true);
  }
}

void PhysicsRunner::Restart()
{
  this->Post(
    [this](Simulation& s)
    {
      s.Reset();
      {
        std::lock_guard<std::mutex> lock(this->ErrorMutex);
        this->Error.clear();
      }
      this->StateValue.store(static_cast<int>(PhysicsState::Running), std::memory_order_relaxed);
    });
  this->Pause(false);
}

std::string PhysicsRunner::FailureMessage() const
{
  std::lock_guard<std::mutex> lock(this->ErrorMutex);
  return this->Error;
}

void PhysicsRunner::RunCommands(bool block)
{
  {
    std::unique_lock<std::mutex> lock(this->CommandMutex, std::defer_lock);
    if (block)
    {
      lock.lock();
    }
    else if (!lock.try_lock())
    {
      return; // the GUI holds the queue: its command runs before the next step
    }
    this->Running_.swap(this->Commands);
  }
  for (auto& c : this->Running_)
  {
    try
    {
      c(this->Sim);
    }
    catch (const std::exception& e)
    {
      this->Fail(std::string("a command threw: ") + e.what(), MonotonicNow());
    }
  }
  this->Running_.clear();
}

void PhysicsRunner::FillTopology(PhysicsSnapshot& s)
{
  // The cuts' edits since the consumer's last acknowledgement: new ones
  // join the log, acknowledged ones leave it; a log past its limit becomes
  // one Reset. The work is the edits', never the organ's (but for that Reset).
  const Simulation& sim = this->Sim;
  const int organs = sim.GetNumberOfOrgans();
  if (this->Acks->Size() != organs)
  {
    this->StartTopologyLog(); // another scene
  }
  for (int i = 0; i < organs; ++i)
  {
    auto& log = this->Edits[i];
    this->Taken.clear();
    this->Sim.TakeTopologyEdits(i, this->Taken);
    for (TopologyEdit& e : this->Taken)
    {
      if (e.Reset)
      {
        log.clear();
      }
      log.push_back(std::make_shared<const TopologyEdit>(std::move(e)));
    }
    const std::uint64_t acked = this->Acks->Load(i);
    size_t drop = 0;
    while (drop < log.size() && log[drop]->Version <= acked)
    {
      ++drop;
    }
    log.erase(log.begin(), log.begin() + static_cast<std::ptrdiff_t>(drop));
    if (log.size() > static_cast<size_t>(std::max(1, this->Cfg.TopologyLogLimit)))
    {
      log.clear();
      log.push_back(std::make_shared<const TopologyEdit>(sim.GetOrganTopology(i)));
    }
  }
  s.OrganEdits = this->Edits;
  s.Acks = this->Acks;
}

void PhysicsRunner::Fill(PhysicsSnapshot& s, double stamp, double dt)
{
  const Simulation& sim = this->Sim;
  const int organs = sim.GetNumberOfOrgans();
  s.Step = this->StatSteps.load(std::memory_order_relaxed);
  s.Time = sim.GetTime();
  s.Stamp = stamp;
  s.Dt = dt;
  this->FillTopology(s);
  s.OrganPoints.resize(static_cast<size_t>(organs));
  s.OrganColliding.resize(static_cast<size_t>(organs));
  s.OrganContacts.assign(static_cast<size_t>(organs), 0);
  for (int i = 0; i < organs; ++i)
  {
    const std::int64_t n = sim.GetOrganNumberOfPoints(i);
    const double* p = sim.GetOrganPoints(i);
    s.OrganPoints[i].assign(p, p + 3 * n);
    s.OrganColliding[i].assign(static_cast<size_t>(n), 0);
  }
  auto organOf = [&](std::int64_t id)
  {
    for (int i = organs - 1; i >= 0; --i)
    {
      if (id >= sim.GetOrganOffset(i))
      {
        return i;
      }
    }
    return 0;
  };
  for (const ContactPoint& c : sim.GetContacts())
  {
    std::int64_t ids[4] = { -1, -1, -1, -1 };
    if (c.Kind == 0)
    {
      ids[0] = c.Vertex;
    }
    else
    {
      for (int k = 0; k < 4; ++k)
      {
        ids[k] = c.W[k] > 0 ? c.Ids[k] : -1;
      }
    }
    int organ = -1;
    for (std::int64_t id : ids)
    {
      if (id < 0 || organs == 0)
      {
        continue;
      }
      organ = organOf(id);
      const std::int64_t local = id - sim.GetOrganOffset(organ);
      auto& flags = s.OrganColliding[organ];
      if (local >= 0 && local < static_cast<std::int64_t>(flags.size()))
      {
        flags[static_cast<size_t>(local)] = 1;
      }
    }
    if (organ >= 0)
    {
      ++s.OrganContacts[organ];
    }
  }
  const auto& tool = sim.GetToolPoints();
  s.ToolPoints.resize(3 * tool.size());
  for (size_t v = 0; v < tool.size(); ++v)
  {
    s.ToolPoints[3 * v] = tool[v].x;
    s.ToolPoints[3 * v + 1] = tool[v].y;
    s.ToolPoints[3 * v + 2] = tool[v].z;
  }
  sim.GetToolPosition(s.ToolPosition);
  sim.GetBlade(s.Blade, s.Blade + 3);
  sim.GetFeedbackForce(s.FeedbackForce);
  sim.GetDeviceForce(s.DeviceForce);
  s.Contacts = static_cast<int>(sim.GetContacts().size());
  BuildHapticPlanes(sim, this->Cfg.HapticDamping, this->Cfg.MaxPlanes, s.Planes);
  s.Stats = sim.GetStatistics();
  s.State = this->State();
  s.Error.clear(); // Fill runs for successful steps only
}

void PhysicsRunner::Fail(const std::string& why, double stamp)
{
  {
    std::lock_guard<std::mutex> lock(this->ErrorMutex);
    this->Error = why;
  }
  this->StateValue.store(static_cast<int>(PhysicsState::Failed), std::memory_order_relaxed);
  // Zero force at once: an empty contact model and no force.
  this->Last.Planes.clear();
  for (int k = 0; k < 3; ++k)
  {
    this->Last.FeedbackForce[k] = this->Last.DeviceForce[k] = 0;
  }
  this->Last.Contacts = 0;
  this->Last.Stamp = stamp;
  this->Last.State = PhysicsState::Failed;
  this->Last.Error = why;
  if (this->Sink)
  {
    this->Sink(this->Last);
  }
  PhysicsSnapshot& back = this->Snapshots.Back();
  back = this->Last;
  this->Snapshots.Publish();
}

double PhysicsRunner::Iterate(double stamp, bool logical)
{
  this->RunCommands(false);
  if (this->FirstStamp < 0)
  {
    this->FirstStamp = stamp;
  }
  const PhysicsState state = this->State();
  if (state == PhysicsState::Failed)
  {
    return 0;
  }
  if (this->PauseFlag.load(std::memory_order_relaxed))
  {
    // The tool and the tissue are frozen, so is their contact model: resent
    // (it is a static, passive wall) so that the haptic watchdog sees a live
    // physics.
    this->StateValue.store(static_cast<int>(PhysicsState::Paused), std::memory_order_relaxed);
    if (this->Sink && this->StatSteps.load(std::memory_order_relaxed) > 0)
    {
      this->Last.State = PhysicsState::Paused;
      this->Sink(this->Last);
    }
    return 0;
  }
  this->StateValue.store(static_cast<int>(PhysicsState::Running), std::memory_order_relaxed);
  const double dt = this->Period();
  const double t0 = MonotonicNow();
  bool ok = false;
  std::string why;
  try
  {
    double target[3];
    if (this->Source && this->Source(stamp, target))
    {
      if (std::isfinite(target[0]) && std::isfinite(target[1]) && std::isfinite(target[2]))
      {
        this->Sim.SetToolTarget(target);
      }
      else
      {
        // A broken pose never moves the tool: it stays at its last target.
        this->StatBadTargets.fetch_add(1, std::memory_order_relaxed);
      }
    }
    ok = this->Sim.Step(dt);
    if (!ok)
    {
      why = this->Sim.GetLastError();
    }
  }
  catch (const std::exception& e)
  {
    why = std::string("the physics step threw: ") + e.what();
  }
  catch (...)
  {
    why = "the physics step threw an unknown exception";
  }
  const double t1 = MonotonicNow();
  // On a logical clock the step's data carries the step's own time.
  const double done = logical ? stamp : this->Now();
  if (!ok)
  {
    this->Fail(why.empty() ? "the physics step failed" : why, done);
    return t1 - t0;
  }
  this->StatSteps.fetch_add(1, std::memory_order_relaxed);
  if (this->Sim.GetStatistics().CutForce > 0)
  {
    this->StatCutSteps.fetch_add(1, std::memory_order_relaxed);
  }
  this->RecordStep(t1 - t0);
  // The haptic side first: it is what the hand feels.
  PhysicsSnapshot& back = this->Snapshots.Back();
  this->Fill(back, done, dt);
  if (this->Sink)
  {
    this->Sink(back);
  }
  // Keep what a pause or a failure re-sends (planes and forces only).
  this->Last.Planes = back.Planes;
  std::copy(back.FeedbackForce, back.FeedbackForce + 3, this->Last.FeedbackForce);
  std::copy(back.DeviceForce, back.DeviceForce + 3, this->Last.DeviceForce);
  std::copy(back.ToolPosition, back.ToolPosition + 3, this->Last.ToolPosition);
  this->Last.Contacts = back.Contacts;
  this->Last.Stamp = back.Stamp;
  this->Last.Time = back.Time;
  this->Last.Step = back.Step;
  this->Snapshots.Publish();
  return t1 - t0;
}

void PhysicsRunner::StepAt(double stamp)
{
  if (this->Running())
  {
    return;
  }
  this->Iterate(stamp, true);
  this->StatSeconds.store(stamp - this->FirstStamp + this->Period(), std::memory_order_relaxed);
}

void PhysicsRunner::RecordStep(double seconds)
{
  const int bin = std::clamp(static_cast<int>(seconds * 1e5), 0, Bins - 1);
  this->Histogram[bin].fetch_add(1, std::memory_order_relaxed);
  const auto ns = static_cast<uint64_t>(std::max(0.0, seconds) * 1e9);
  this->StatSumNs.fetch_add(ns, std::memory_order_relaxed);
  if (ns > this->StatMaxNs.load(std::memory_order_relaxed))
  {
    this->StatMaxNs.store(ns, std::memory_order_relaxed);
  }
}

double PhysicsRunner::NextRate(double rate, double meanStep, double setRate, double minRate)
{
  if (!(meanStep > 0) || !std::isfinite(meanStep))
  {
    return rate;
  }
  if (meanStep > 1.0 / rate && rate > minRate)
  {
    return std::max(minRate, 0.8 / meanStep); // 80 % load at the lowered rate
  }
  if (rate < setRate && meanStep < 0.85 / setRate)
  {
    return setRate; // the set period fits with 15 % to spare
  }
  if (rate < setRate && meanStep < 0.8 / (1.25 * rate))
  {
    return std::min(setRate, 1.25 * rate); // climb while 80 % load holds
  }
  return rate;
}

void PhysicsRunner::Adapt(double stepSeconds)
{
  // Exponential mean over about 50 steps.
  this->MeanStep =
    this->MeanStep > 0 ? this->MeanStep + 0.02 * (stepSeconds - this->MeanStep) : stepSeconds;
  const double now = this->Now();
  if (now - this->LastAdapt < 0.05)
  {
    return; // at most 20 changes a second
  }
  const double rate = this->RateNow.load(std::memory_order_relaxed);
  const double next = NextRate(rate, this->MeanStep, this->Cfg.RateHz, this->Cfg.MinRateHz);
  if (next < rate)
  {
    this->StatLowerings.fetch_add(1, std::memory_order_relaxed);
  }
  if (next != rate)
  {
    this->RateNow.store(next, std::memory_order_relaxed);
    this->LastAdapt = now;
  }
}

double PhysicsRunner::PhaseLocked(double next, double lead, double ref, double hapticPeriod)
{
  if (!(hapticPeriod > 0) || !std::isfinite(ref) || !std::isfinite(lead) || !(ref > 0))
  {
    return next;
  }
  const double k = std::round((next + lead - ref) / hapticPeriod);
  const double want = ref + k * hapticPeriod - lead;
  return next + std::clamp(want - next, -0.1 * hapticPeriod, 0.1 * hapticPeriod);
}

void PhysicsRunner::Run()
{
  if (this->Cfg.RealTimePriority)
  {
    sched_param sp{};
    sp.sched_priority = std::clamp(this->Cfg.RealTimePriorityLevel,
      sched_get_priority_min(SCHED_FIFO), sched_get_priority_max(SCHED_FIFO));
    this->StatRealTime = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
  }
  if (this->Cfg.Cpu >= 0 && this->Cfg.Cpu < CPU_SETSIZE)
  {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(this->Cfg.Cpu, &set);
    pthread_setaffinity_np(pthread_self(), sizeof(set), &set); // quiet fallback
  }
  this->ThreadStart = this->Now();
  this->LastAdapt = this->ThreadStart;
  double next = this->ThreadStart;
  while (!this->StopFlag.load(std::memory_order_relaxed))
  {
    const double stamp = this->Now();
    const double spent = this->Iterate(stamp, false);
    if (spent > 0)
    {
      this->Adapt(spent);
    }
    const double after = this->Now();
    this->StatSeconds.store(after - this->ThreadStart, std::memory_order_relaxed);
    const double period = this->Period();
    next += period;
    if (this->Phase && this->Cfg.PhaseMargin > 0)
    {
      const double lead =
        std::min(0.9 * this->Cfg.HapticPeriod, this->MeanStep + this->Cfg.PhaseMargin);
      next = PhaseLocked(next, lead, this->Phase(), this->Cfg.HapticPeriod);
    }
    if (after > next)
    {
      this->StatOverruns.fetch_add(1, std::memory_order_relaxed);
      if (after > next + period)
      {
        // More than a period behind: drop the lost time instead of a burst.
        next = after;
        this->StatResyncs.fetch_add(1, std::memory_order_relaxed);
      }
      // Late. While the mean step fits in 80 % of the period, a late step is
      // a one-off (a preemption, a cache-cold step): the next one starts at
      // once and the thread is back on its deadlines within a step or two.
      // A thread that cannot keep up (mean step past 80 %) starts the next
      // step after a breather (a tenth of a period, or a quarter of the step
      // when steps are longer), so that a real-time thread takes at most
      // about 80 % of its CPU from the threads beside it until the rate is
      // lowered.
      if (this->MeanStep > 0.8 * period)
      {
        SleepUntil(after + std::max(0.1 * period, 0.25 * spent));
      }
      continue;
    }
    SleepUntil(next);
  }
}

bool PhysicsRunner::Start()
{
  if (this->Thread.joinable())
  {
    return false;
  }
  this->StopFlag = false;
  this->Thread = std::thread([this] { this->Run(); });
  return true;
}

void PhysicsRunner::Stop()
{
  if (!this->Thread.joinable())
  {
    return;
  }
  this->StopFlag = true;
  this->Thread.join();
}

void PhysicsRunner::ResetStatistics()
{
  for (int i = 0; i < Bins; ++i)
  {
    this->Histogram[i].store(0, std::memory_order_relaxed);
  }
  this->StatSteps = 0;
  this->StatOverruns = 0;
  this->StatResyncs = 0;
  this->StatBadTargets = 0;
  this->StatCutSteps = 0;
  this->StatLowerings = 0;
  this->StatMaxNs = 0;
  this->StatSumNs = 0;
  this->StatSeconds = 0;
}

PhysicsStatistics PhysicsRunner::Statistics() const
{
  PhysicsStatistics st;
  st.Steps = this->StatSteps.load();
  st.Seconds = this->StatSeconds.load();
  st.RateHz = st.Seconds > 0 ? double(st.Steps) / st.Seconds : 0.0;
  st.SetRateHz = this->Cfg.RateHz;
  st.RateNowHz = this->RateNow.load();
  st.Lowered = st.RateNowHz < st.SetRateHz;
  st.Lowerings = this->StatLowerings.load();
  st.Overruns = this->StatOverruns.load();
  st.Resyncs = this->StatResyncs.load();
  st.BadTargets = this->StatBadTargets.load();
  st.CutSteps = this->StatCutSteps.load();
  st.StepMaxMs = double(this->StatMaxNs.load()) * 1e-6;
  st.StepMeanMs = st.Steps > 0 ? double(this->StatSumNs.load()) * 1e-6 / double(st.Steps) : 0.0;
  st.RealTime = this->StatRealTime.load();
  st.State = this->State();
  uint64_t total = 0;
  for (int i = 0; i < Bins; ++i)
  {
    total += this->Histogram[i].load(std::memory_order_relaxed);
  }
  uint64_t cum = 0;
  bool have50 = false;
  for (int i = 0; i < Bins && total > 0; ++i)
  {
    cum += this->Histogram[i].load(std::memory_order_relaxed);
    // A bin's upper edge (never reads low), capped by the exact maximum.
    const double upper = std::min(0.01 * (i + 1), st.StepMaxMs);
    if (!have50 && double(cum) >= 0.5 * double(total))
    {
      st.StepP50Ms = upper;
      have50 = true;
    }
    if (double(cum) >= 0.99 * double(total))
    {
      st.StepP99Ms = upper;
      break;
    }
  }
  return st;
}
} // namespace hss::response
