// The physics thread: runs Simulation::Step at a fixed rate against absolute
// deadlines (default 1 kHz, scene key physics.rate_hz in 250..2000), never
// waiting for rendering. After every step it hands the haptic side the
// step's local contact model (a callback on the physics thread, e.g. a
// HapticLink publish) and publishes a snapshot (positions, contact flags,
// forces) through a wait-free triple buffer that the GUI reads at its own
// rate. Commands from the GUI (option changes, restart, pause) are queued
// and run between steps; the physics thread only ever try-locks the queue.
//
// Overruns: a step that ends past its next deadline starts the next step at
// once while the mean step fits in 80 % of the period (a one-off late step),
// else after a breather (a tenth of a period, a quarter of the step if longer: a
// real-time thread that cannot keep up takes at most ~80 % of its CPU); when the thread falls more
// than one period behind it drops the lost time (no burst of catch-up steps, no spiral of death).
// When the mean step (wall time, exponential average) exceeds the period, the rate is lowered to
// keep the thread at 80 % load, down to MinRateHz, and it climbs back to the set rate once the mean
// step fits the set period with 15 % to spare. The step's dt is always the period in force, so
// simulated time keeps up with the wall clock.
//
// StepAt() runs one step on a logical clock (tests, deterministic headless
// runs); Start() runs the thread. Plain C++, no VTK pipeline, no Qt.
#ifndef hssPhysicsRunner_h
#define hssPhysicsRunner_h

#include "hssFiltersResponseModule.h" // export macro

#include "hssHapticPlanes.h"
#include "hssSimulation.h"
#include "hssTripleBuffer.h"

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace hss::response
{
struct PhysicsRunnerConfig
{
  double RateHz = 1000;   ///< the set rate [physics.rate_hz]
  double MinRateHz = 250; ///< the lowest rate an overrun lowers it to
  /// Total damping of the haptic contact planes, N s/m [haptic.damping].
  double HapticDamping = 1.0;
  int MaxPlanes = 32; ///< planes per step handed to the haptic side
  /// Phase lock to the haptic loop (with SetPhaseSource): each step is
  /// started so that it ends this long before a haptic tick, which then
  /// reads fresh contact data. The start moves by at most a tenth of the
  /// haptic period per step. <= 0: off.
  double PhaseMargin = 0.25e-3;
  double HapticPeriod = 1e-3;     ///< s, of the loop the phase locks to
  bool RealTimePriority = true;   ///< try SCHED_FIFO (quiet fallback)
  int RealTimePriorityLevel = 60; ///< below the haptic loop's 80
  int Cpu = -1;                   ///< pin the thread to this CPU (< 0: anywhere)
  /// Unacknowledged topology edits kept per organ before they are replaced
  /// by one Reset (a consumer that stalls costs one organ-sized copy per
  /// this many cut steps).
  int TopologyLogLimit = 256;
};

enum class PhysicsState : int
{
  Running = 0,
  Paused = 1, ///< by request: no steps; the last contact model is re-sent
  Failed = 2, ///< a step diverged or threw: no steps, zero force, until Restart
};
HSSFILTERSRESPONSE_EXPORT const char* ToString(PhysicsState s);

/// What one step leaves for the GUI and the haptic side.
struct PhysicsSnapshot
{
  uint64_t Step = 0;                            ///< steps taken so far
  double Time = 0;                              ///< simulated time (s)
  double Stamp = 0;                             ///< when the step ended, on the runner's clock (s)
  double Dt = 0;                                ///< the step's dt (s)
  std::vector<std::vector<double>> OrganPoints; ///< 3 per point
  std::vector<std::vector<std::uint8_t>> OrganColliding; ///< 1 per point in contact
  std::vector<int> OrganContacts;                        ///< contacts per organ
  std::vector<double> ToolPoints;                        ///< 3 per tool vertex
  double ToolPosition[3] = { 0, 0, 0 };
  /// The blade's two ends from the tool's centre (m), as the instrument
  /// holds it (turned by its roll: Simulation::GetBlade).
  double Blade[6] = { 0, 0, 0, 0, 0, 0 };
  double FeedbackForce[3] = { 0, 0, 0 }; ///< N, raw
  double DeviceForce[3] = { 0, 0, 0 };   ///< N, the simulation's force filter
  int Contacts = 0;
  std::vector<HapticPlane> Planes; ///< the local contact model (world)
  /// Per organ: the topology edits (cuts, undo) a consumer's copy may not
  /// have yet, oldest first: every edit after the version it acknowledged
  /// through TopologyAcks (or a Reset, when it fell too far behind). The
  /// edits are shared and immutable; publishing them costs their number.
  std::vector<std::vector<std::shared_ptr<const TopologyEdit>>> OrganEdits;
  std::shared_ptr<TopologyAcks> Acks; ///< where the consumer acknowledges (TopologyAcks)
  StepStatistics Stats;
  PhysicsState State = PhysicsState::Running;
  std::string Error; ///< why the physics failed ("" when running)
};

struct PhysicsStatistics
{
  uint64_t Steps = 0;
  double Seconds = 0;      ///< time since Start (wall) or of the logical clock
  double RateHz = 0;       ///< steps / Seconds
  double SetRateHz = 0;    ///< the configured rate
  double RateNowHz = 0;    ///< the rate in force (lower after overruns)
  bool Lowered = false;    ///< RateNowHz < SetRateHz
  uint64_t Lowerings = 0;  ///< times the rate was lowered
  uint64_t Overruns = 0;   ///< steps that ended past the next deadline
  uint64_t Resyncs = 0;    ///< times lost time was dropped
  uint64_t BadTargets = 0; ///< non-finite tool targets ignored
  uint64_t CutSteps = 0;   ///< steps in which the blade cut tissue (met its resistance)
  double StepP50Ms = 0, StepP99Ms = 0, StepMaxMs = 0, StepMeanMs = 0;
  bool RealTime = false;
  PhysicsState State = PhysicsState::Running;
};

class HSSFILTERSRESPONSE_EXPORT PhysicsRunner
{
public:
  /// Where the tool goes this step: fills target (world, m); false keeps
  /// the previous target. Called on the physics thread; `stamp` on the
  /// runner's clock.
  using ToolSource = std::function<bool(double stamp, double target[3])>;
  /// Called on the physics thread after every step (and with zero force on a
  /// failure, and while paused with the last model): publish to haptics.
  using StepSink = std::function<void(const PhysicsSnapshot&)>;
  /// The clock of stamps and deadlines (s). Default: CLOCK_MONOTONIC. Step
  /// durations are always timed on CLOCK_MONOTONIC.
  using Clock = std::function<double()>;

  /// The simulation must be initialised and outlive the runner; once the
  /// runner has started, only the physics thread touches it (use Post()).
  PhysicsRunner(Simulation& sim, const PhysicsRunnerConfig& config = PhysicsRunnerConfig{});
  ~PhysicsRunner();
  PhysicsRunner(const PhysicsRunner&) = delete;
  PhysicsRunner& operator=(const PhysicsRunner&) = delete;

  void SetToolSource(ToolSource f) { this->Source = std::move(f); }
  void SetStepSink(StepSink f) { this->Sink = std::move(f); }
  void SetClock(Clock c) { this->Now = std::move(c); }
  /// The time (runner's clock) of a recent haptic tick, <= 0 when unknown:
  /// the thread phase-locks its steps to it (PhysicsRunnerConfig::PhaseMargin).
  void SetPhaseSource(Clock c) { this->Phase = std::move(c); }
  const PhysicsRunnerConfig& Config() const { return this->Cfg; }

  /// Runs the thread; false if it runs already.
  bool Start();
  void Stop();
  bool Running() const { return this->Thread.joinable(); }

  /// One step on a logical clock at `stamp` (no thread may be running).
  void StepAt(double stamp);
  /// The period in force (s): the logical caller's step.
  double Period() const { return 1.0 / this->RateNow.load(std::memory_order_relaxed); }

  /// The newest snapshot, nullptr before the first step (one consumer
  /// thread). Valid until the next call.
  const PhysicsSnapshot* AcquireSnapshot() { return this->Snapshots.Acquire(); }
  uint64_t SnapshotsPublished() const { return this->Snapshots.Count(); }

  /// Runs `command` on the physics thread before its next step (or at once
  /// when no thread runs). Blocks the caller only for the queue's lock.
  void Post(std::function<void(Simulation&)> command);
  void Pause(bool paused) { this->PauseFlag.store(paused, std::memory_order_relaxed); }
  bool Paused() const { return this->PauseFlag.load(std::memory_order_relaxed); }
  /// Resets the simulation (rest state, tool at its start) and resumes a
  /// failed or paused physics.
  void Restart();
  PhysicsState State() const
  {
    return static_cast<PhysicsState>(this->StateValue.load(std::memory_order_relaxed));
  }
  /// Why the physics failed (empty while it runs). Any thread.
  std::string FailureMessage() const;

  PhysicsStatistics Statistics() const;
  void ResetStatistics();

  /// The phase lock: the start time near `next` (s) that ends a step of
  /// `lead` s at a haptic tick (ticks at ref + k * hapticPeriod), moved from
  /// `next` by at most a tenth of the period.
  static double PhaseLocked(double next, double lead, double ref, double hapticPeriod);

  /// The rate rule: the rate (Hz) after one adaptation at `rate` with mean
  /// step `meanStep` (s). Steps that do not fit the period lower it to 80 %
  /// load (not below minRate); a mean step that fits the set period with 15 %
  /// to spare restores the set rate; in between the rate climbs by 25 %
  /// while the load stays under 80 %.
  static double NextRate(double rate, double meanStep, double setRate, double minRate);

private:
  void Run();
  /// One iteration: commands, then a step (or the paused/failed handling).
  /// Returns the wall time of the step in seconds (0 when none ran).
  double Iterate(double stamp, bool logical);
  void RunCommands(bool block);
  void Fill(PhysicsSnapshot& s, double stamp, double dt);
  void FillTopology(PhysicsSnapshot& s);
  void StartTopologyLog();
  /// Per organ, the edits not yet acknowledged (physics thread only).
  std::vector<std::vector<std::shared_ptr<const TopologyEdit>>> Edits;
  std::vector<TopologyEdit> Taken; ///< scratch of FillTopology
  std::shared_ptr<TopologyAcks> Acks;
  void Fail(const std::string& why, double stamp);
  void RecordStep(double seconds);
  void Adapt(double stepSeconds);

  Simulation& Sim;
  PhysicsRunnerConfig Cfg;
  ToolSource Source;
  StepSink Sink;
  Clock Now;
  Clock Phase;
  TripleBuffer<PhysicsSnapshot> Snapshots;
  PhysicsSnapshot Last; ///< physics thread's copy of the last published model

  std::mutex CommandMutex;
  std::vector<std::function<void(Simulation&)>> Commands; ///< guarded by CommandMutex
  std::vector<std::function<void(Simulation&)>> Running_; ///< physics thread only

  std::atomic<bool> PauseFlag{ false };
  std::atomic<int> StateValue{ 0 };
  mutable std::mutex ErrorMutex;
  std::string Error; ///< guarded by ErrorMutex

  // Rate adaptation (physics thread; RateNow read by anyone).
  std::atomic<double> RateNow{ 1000 };
  double MeanStep = 0;
  double LastAdapt = 0;
  double ThreadStart = 0;

  // Statistics.
  static constexpr int Bins = 5000; ///< 10 us bins up to 50 ms
  std::unique_ptr<std::atomic<uint32_t>[]> Histogram;
  std::atomic<uint64_t> StatSteps{ 0 }, StatOverruns{ 0 }, StatResyncs{ 0 }, StatBadTargets{ 0 },
    StatLowerings{ 0 }, StatMaxNs{ 0 }, StatSumNs{ 0 }, StatCutSteps{ 0 };
  std::atomic<double> StatSeconds{ 0 };
  std::atomic<bool> StatRealTime{ false };
  double FirstStamp = -1;

  std::atomic<bool> StopFlag{ false };
  std::thread Thread;
};
} // namespace hss::response

#endif
