#include "hssSweepPartner.h"

#include <algorithm>
#include <chrono>

#if defined(__linux__)
#include <pthread.h>
#include <sched.h>
#endif

namespace hss::deform
{
namespace
{
using Clock = std::chrono::steady_clock;

inline void Pause()
{
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#else
  std::this_thread::yield();
#endif
}
} // namespace

SweepPartner::SweepPartner(double wakeSpinSeconds, double jobSpinSeconds)
  : WakeSpin(wakeSpinSeconds)
  , JobSpin(jobSpinSeconds)
{
  this->Thread = std::thread([this] { this->Loop(); });
}

SweepPartner::~SweepPartner()
{
  this->Stop.store(true);
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    this->Bell.notify_one();
  }
  this->Thread.join();
}

void SweepPartner::FollowCaller()
{
  // Once per calling thread (a syscall or two).
  if (std::this_thread::get_id() == this->Caller)
  {
    return;
  }
  this->Caller = std::this_thread::get_id();
#if defined(__linux__)
  int policy = SCHED_OTHER;
  sched_param param{};
  if (pthread_getschedparam(pthread_self(), &policy, &param) == 0)
  {
    pthread_setschedparam(this->Thread.native_handle(), policy, &param);
  }
  // Never on the CPUs a pinned caller keeps to (the app pins the physics
  // thread): there the partner could only wait for the caller, or, at the
  // caller's real-time priority, hold it off.
  cpu_set_t mine, other;
  CPU_ZERO(&other);
  if (pthread_getaffinity_np(pthread_self(), sizeof(mine), &mine) == 0)
  {
    const unsigned cpus = std::max(1u, std::thread::hardware_concurrency());
    for (unsigned c = 0; c < cpus && c < CPU_SETSIZE; ++c)
    {
      if (!CPU_ISSET(c, &mine))
      {
        CPU_SET(c, &other);
      }
    }
    if (CPU_COUNT(&other) == 0)
    {
      for (unsigned c = 0; c < cpus && c < CPU_SETSIZE; ++c)
      {
        CPU_SET(c, &other);
      }
    }
    pthread_setaffinity_np(this->Thread.native_handle(), sizeof(other), &other);
  }
#endif
}

void SweepPartner::Ring()
{
  // After the store that ends the partner's wait (sequentially consistent):
  // either it sees that store, or this sees it asleep and notifies.
  if (this->Sleeping.load())
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    this->Bell.notify_one();
  }
}

void SweepPartner::Wake()
{
  this->FollowCaller();
  this->Wakes.fetch_add(1);
  this->Ring();
}

void SweepPartner::RunJob(Job job, void* context)
{
  this->FollowCaller();
  const std::uint64_t seq = this->Posted.load(std::memory_order_relaxed) + 1;
  this->Function.store(job, std::memory_order_relaxed);
  this->Context.store(context, std::memory_order_relaxed);
  this->Posted.store(seq); // publishes the job
  this->Ring();
  job(context, 0);
  std::uint64_t expected = seq - 1;
  if (this->Claimed.compare_exchange_strong(expected, seq, std::memory_order_acq_rel))
  {
    // The partner did not get to it: part 1 here, no wait.
    job(context, 1);
    this->Alone.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  while (this->Done.load(std::memory_order_acquire) != seq)
  {
    Pause();
  }
  this->Shared.fetch_add(1, std::memory_order_relaxed);
}

void SweepPartner::Loop()
{
  auto span = [](double s)
  { return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s)); };
  const Clock::duration wakeSpin = span(this->WakeSpin), jobSpin = span(this->JobSpin);
  std::uint64_t seen = this->Posted.load();
  std::uint64_t wakes = this->Wakes.load();
  while (!this->Stop.load(std::memory_order_relaxed))
  {
    // Spin: take each job's part 1 if the caller has not; a wake keeps the
    // partner spinning for another wakeSpin, a job for another jobSpin.
    auto until = Clock::now() + wakeSpin;
    for (int n = 0; !this->Stop.load(std::memory_order_relaxed); ++n)
    {
      const std::uint64_t p = this->Posted.load(std::memory_order_acquire);
      if (p != seen)
      {
        seen = p;
        std::uint64_t expected = p - 1;
        if (this->Claimed.compare_exchange_strong(expected, p, std::memory_order_acq_rel))
        {
          const Job job = this->Function.load(std::memory_order_relaxed);
          void* const context = this->Context.load(std::memory_order_relaxed);
          job(context, 1);
          this->Done.store(p, std::memory_order_release);
        }
        until = Clock::now() + jobSpin;
        continue;
      }
      const std::uint64_t w = this->Wakes.load(std::memory_order_relaxed);
      if (w != wakes)
      {
        wakes = w;
        until = Clock::now() + wakeSpin;
      }
      if ((n & 63) == 63 && Clock::now() > until)
      {
        break;
      }
      Pause();
    }
    std::unique_lock<std::mutex> lock(this->Mutex);
    this->Sleeping.store(true);
    while (!this->Stop.load() && this->Posted.load() == seen && this->Wakes.load() == wakes)
    {
      this->Bell.wait(lock);
    }
    this->Sleeping.store(false);
    wakes = this->Wakes.load();
  }
}
} // namespace hss::deform
