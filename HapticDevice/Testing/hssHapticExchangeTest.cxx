// The lock-free exchange: a writer and readers hammer one SeqLock; every
// value read must be one that was written whole (no torn reads).
#include "hssSeqLock.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

using namespace hss::haptic;

namespace
{
/// 200 bytes: every field derives from the counter, so a torn copy shows.
struct Payload
{
  uint64_t Counter;
  double Values[22];
  uint64_t Check;
};

Payload Make(uint64_t n)
{
  Payload p;
  p.Counter = n;
  for (int i = 0; i < 22; ++i)
  {
    p.Values[i] = double(n) * (i + 1);
  }
  p.Check = ~n;
  return p;
}

bool Consistent(const Payload& p)
{
  if (p.Check != ~p.Counter)
  {
    return false;
  }
  for (int i = 0; i < 22; ++i)
  {
    if (p.Values[i] != double(p.Counter) * (i + 1))
    {
      return false;
    }
  }
  return true;
}
} // namespace

TEST(SeqLock, SingleThreadRoundTrip)
{
  SeqLock<Payload> lock(Make(7));
  EXPECT_EQ(lock.Version(), 0u);
  EXPECT_EQ(lock.Read().Counter, 7u);
  lock.Write(Make(8));
  uint64_t v = 0;
  const Payload p = lock.Read(&v);
  EXPECT_EQ(p.Counter, 8u);
  EXPECT_EQ(v, 1u);
  EXPECT_TRUE(Consistent(p));
}

TEST(SeqLock, ThreadedStressHasNoTornReads)
{
  SeqLock<Payload> lock(Make(0));
  std::atomic<bool> stop{ false };
  constexpr uint64_t Writes = 200000;
  std::atomic<uint64_t> torn{ 0 }, reads{ 0 }, backwards{ 0 };
  std::vector<std::thread> readers;
  for (int r = 0; r < 2; ++r)
  {
    readers.emplace_back(
      [&]
      {
        uint64_t last = 0;
        while (!stop.load(std::memory_order_relaxed))
        {
          uint64_t version = 0;
          const Payload p = lock.Read(&version);
          reads.fetch_add(1, std::memory_order_relaxed);
          if (!Consistent(p) || p.Counter != version)
          {
            torn.fetch_add(1);
          }
          if (p.Counter < last)
          {
            backwards.fetch_add(1);
          }
          last = p.Counter;
        }
      });
  }
  std::thread writer(
    [&]
    {
      for (uint64_t n = 1; n <= Writes; ++n)
      {
        lock.Write(Make(n));
      }
    });
  writer.join();
  // Let the readers see the final value, bounded in time.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (reads.load() < 1000 && std::chrono::steady_clock::now() < deadline)
  {
    std::this_thread::yield();
  }
  stop = true;
  for (auto& t : readers)
  {
    t.join();
  }
  EXPECT_EQ(torn.load(), 0u);
  EXPECT_EQ(backwards.load(), 0u);
  EXPECT_GT(reads.load(), 0u);
  EXPECT_EQ(lock.Read().Counter, Writes);
  EXPECT_EQ(lock.Version(), Writes);
}

TEST(SeqLock, TryReadSucceedsWhenNoWriteIsInFlight)
{
  // TryRead succeeds whenever no write is in flight.
  SeqLock<Payload> lock(Make(3));
  Payload p;
  EXPECT_TRUE(lock.TryRead(p));
  EXPECT_EQ(p.Counter, 3u);
}
