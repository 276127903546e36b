// A second thread for a two-part job that must not wait for a wake-up: the
// XPBD sweep's two parts at the haptic rate (TetModel::StepXPBD).
//
// vtkSMPTools (TBB) hands the second part to a worker that sleeps between
// steps. On the scripted excision on two cores the worker came too late for
// 1.1 % of the steps (274 of 24000), and the calling thread then swept both
// parts itself: those steps took the one-thread time and made the p99. The
// partner is told at the start of a physics step that a sweep is coming
// (Wake), so that its wake-up overlaps the cut and the contact
// preprocessing; it then spins until the job arrives and for a short while
// after each one (the next iteration's). The caller runs part 0, then
// takes part 1 itself if the partner has not claimed it yet: a late or
// descheduled partner costs the one-thread time, never a wait. The partner
// takes the scheduling policy and priority of the thread that hands it work
// (in the app the physics thread's SCHED_FIFO 60: above the GUI, below the
// haptic loop's 80, so its spinning never holds off the haptic loop) and
// keeps off the CPUs that thread is pinned to.
//
// Plain C++ (std::thread, atomics); one caller at a time.
#ifndef hssSweepPartner_h
#define hssSweepPartner_h

#include "hssFiltersDeformationModule.h"

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>

namespace hss::deform
{
class HSSFILTERSDEFORMATION_EXPORT SweepPartner
{
public:
  /// How long the partner spins for a job after a Wake() (s), and after a
  /// job for the next one (the next iteration's sweep) before it sleeps; a
  /// job that comes later wakes it. The defaults cover a step's cut and
  /// contacts and the serial tail between two iterations: spinning longer
  /// took frames from the renderer on the same CPU (excision while cutting,
  /// two threads: 27-32 Hz with 1 ms and 0.1 ms, 40 Hz with these) for 0.01
  /// ms off the step.
  explicit SweepPartner(double wakeSpinSeconds = 2e-4, double jobSpinSeconds = 3e-5);
  ~SweepPartner();
  SweepPartner(const SweepPartner&) = delete;
  SweepPartner& operator=(const SweepPartner&) = delete;

  /// A job is coming soon: the partner starts spinning (no call if it
  /// already does).
  void Wake();
  /// part(0) on the calling thread and part(1) on the partner, or both here
  /// if the partner has not taken part 1 when part 0 is done; returns when
  /// both have run. `part` must not throw.
  template<class F>
  void Run(F& part)
  {
    this->RunJob([](void* f, int p) { (*static_cast<F*>(f))(p); }, static_cast<void*>(&part));
  }

  /// Jobs whose part 1 ran on the partner, and those the caller ran whole.
  std::uint64_t GetShared() const { return this->Shared.load(std::memory_order_relaxed); }
  std::uint64_t GetAlone() const { return this->Alone.load(std::memory_order_relaxed); }

private:
  using Job = void (*)(void*, int);
  void RunJob(Job job, void* context);
  void Loop();
  void FollowCaller();
  void Ring(); ///< wakes a sleeping partner

  const double WakeSpin, JobSpin;          ///< s
  std::atomic<std::uint64_t> Posted{ 0 };  ///< sequence number of the newest job
  std::atomic<std::uint64_t> Claimed{ 0 }; ///< the newest job whose part 1 is taken
  std::atomic<std::uint64_t> Done{ 0 };    ///< the newest job whose part 1 the partner ran
  std::atomic<std::uint64_t> Wakes{ 0 };
  std::atomic<bool> Sleeping{ false };
  std::atomic<bool> Stop{ false };
  std::atomic<Job> Function{ nullptr };
  std::atomic<void*> Context{ nullptr };
  std::atomic<std::uint64_t> Shared{ 0 }, Alone{ 0 };
  std::mutex Mutex;
  std::condition_variable Bell;
  std::thread Thread;
  std::thread::id Caller; ///< whose scheduling the partner has taken
};
} // namespace hss::deform

#endif
