// Helpers shared by the haptic tests.
#ifndef hssHapticTestUtil_h
#define hssHapticTestUtil_h

#include "hssHapticLoop.h"

#include <chrono>
#include <thread>

namespace hss::haptic::test
{
/// Polls f() every `pollMs` until it is true (true) or `seconds` passed
/// (false). Only for generous timeouts, never for timing assertions.
template<typename F>
bool WaitFor(F f, double seconds, int pollMs = 2)
{
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!f())
  {
    if (std::chrono::steady_clock::now() > end)
    {
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(pollMs));
  }
  return true;
}

/// One contact plane z = 0 with the normal +z.
inline SimulationState FloorContact(double stiffness, double damping)
{
  SimulationState s;
  s.NumContacts = 1;
  ContactPlane& c = s.Contacts[0];
  c.Point[0] = c.Point[1] = c.Point[2] = 0;
  c.Normal[0] = c.Normal[1] = 0;
  c.Normal[2] = 1;
  c.Stiffness = stiffness;
  c.Damping = damping;
  return s;
}
} // namespace hss::haptic::test

#endif
