// Measurements behind `hss bench haptic`: a 1-DOF virtual wall rendered
// through the real HapticLoop on a logical clock (stability limit with the
// force computed every tick versus 30 Hz simulation forces interpolated), and
// the cost of one tick.
#ifndef hssHapticBench_h
#define hssHapticBench_h

#include "hssHapticLoop.h"

namespace hss::haptic
{
struct WallParams
{
  double Mass = 0.05;         ///< kg, the handle
  double Damping = 2.0;       ///< N s/m, the device's physical damping
  double UserForce = 1.0;     ///< N, the hand pushing into the wall
  double LoopRateHz = 1000;   ///< haptic rate
  double SimRateHz = 30;      ///< simulation rate
  double Seconds = 4.0;       ///< simulated time
  double WindowSeconds = 1.0; ///< the oscillation is measured over the end
  int Substeps = 50;          ///< plant integration steps per haptic tick
};

/// Peak-to-peak handle position (m) over the final window when the wall has
/// stiffness k. Mode Local: the simulation publishes the wall plane at
/// SimRateHz and the loop computes the force every tick. Mode Interpolate:
/// the simulation computes the wall force at SimRateHz from the handle
/// position it sees, and the loop interpolates between successive forces.
double WallPeakToPeak(ForceMode mode, double k, const WallParams& p = WallParams{});

/// True when the oscillation has not died out: peak-to-peak above 10 % of the
/// static penetration UserForce / k.
bool WallUnstable(ForceMode mode, double k, const WallParams& p = WallParams{});

/// The largest stiffness (N/m) that is still stable, searched from kMin up
/// to kMax (log sweep, then bisection). Returns kMin if kMin is unstable
/// already, kMax if nothing up to kMax is.
double WallStabilityLimit(
  ForceMode mode, const WallParams& p = WallParams{}, double kMin = 10, double kMax = 1e5);

/// Mean cost of one HapticLoop::Tick in ns (virtual device, 8 contact
/// planes and a virtual coupling, default filter).
double TickCostNs(int ticks = 200000);
} // namespace hss::haptic

#endif
