// Force filter of the haptic output: maps the simulation's feedback force
// into the device's range, and smooths successive simulation outputs at the
// haptic rate. Plain C++, no VTK: the haptic layer links the static library
// hssForceMap directly and calls it from its 1 kHz loop (no allocation, no
// locks, no exceptions).
//
// Mappings (T = ForceThreshold, c = CommonForce, f the raw force):
//  - A3: the arctan map, s = 2 f atan(fMax pi / (4 c)) T / (pi fMax) with
//    fMax = max_i |f_i|. It bounds every component by T, but not the
//    magnitude: a diagonal force may leave the device's range by up to sqrt(3).
//  - A3Norm (default): the same map with fMax = |f| (Euclidean norm), so
//    |s| < T, the direction is kept and |s| grows monotonically with |f|.
//  - A1 and A2 are the simpler variants the arctan map replaces. Their exact
//    form in the original appendix was not available to us; they are defined
//    here as A1 = hard clamp of each component to [-T, T], and A2 = linear
//    scaling by T / c followed by the same per-component clamp.
//
// Small-signal gain: for |f| -> 0 the arctan maps are linear with the slope
// d s / d f = T / (2 c) (atan(x) ~ x with x = fMax pi / (4 c)). This exact
// derivative of the formula above is what SmallSignalGain() reports; note
// that the figure 2 T / (pi c) sometimes quoted for this map corresponds to
// atan(fMax / c) instead, and would overstate the gain by 4 / pi. The gain
// multiplies the rendered stiffness K, so a haptic loop of period T_s on a
// device with damping b must keep K * gain < 2 b / T_s.
#ifndef hssForceMap_h
#define hssForceMap_h

#include <string>

namespace hss::response
{
enum class ForceMapping : int
{
  A1 = 0,    ///< per-component clamp to the threshold
  A2 = 1,    ///< linear scaling by threshold / commonForce, then clamp
  A3 = 2,    ///< arctan map on the largest absolute component
  A3Norm = 3 ///< arctan map on the Euclidean norm (default)
};

const char* ForceMappingName(ForceMapping m);
/// Parses "A1", "A2", "A3", "A3Norm" (case-insensitive); false if unknown.
bool ParseForceMapping(const std::string& name, ForceMapping& m);

struct ForceMapSettings
{
  double ForceThreshold = 2.0; ///< N, the device's force limit (clinical: 2 N)
  double CommonForce = 5.0;    ///< N, a typical magnitude of the raw force
  ForceMapping Mapping = ForceMapping::A3Norm;
};

enum class MapStatus : int
{
  Ok = 0,
  NotANumber = 1, ///< a NaN component: the output is zero
  BadSettings = 2 ///< threshold or common force not finite and > 0: output zero
};
const char* MapStatusMessage(MapStatus s);

/// Checks ForceThreshold and CommonForce (finite, > 0).
bool ValidForceMapSettings(const ForceMapSettings& s);

/// Maps one force. Never produces NaN/inf: an infinite component maps to the
/// threshold along its direction; NaN input or bad settings give zero.
MapStatus MapForce(const ForceMapSettings& s, const double force[3], double mapped[3]);

/// d mapped / d force at zero force (see the header comment).
double SmallSignalGain(const ForceMapSettings& s);

/// Linear interpolation between successive simulation outputs, sampled at the
/// haptic rate. With outputs F_{k-1} at t_{k-1} and F_k at t_k, a sample at
/// time t returns F_{k-1} + (F_k - F_{k-1}) * clamp((t - t_k) / (t_k - t_{k-1}), 0, 1):
/// the force glides from the previous output to the newest one over one
/// simulation period (one period of delay, no extrapolation overshoot).
class ForceSmoother
{
public:
  void Reset();
  /// A new simulation output at time t (s). Non-increasing times restart the
  /// interpolation at that sample. Non-finite forces are stored as zero.
  void Push(double t, const double force[3]);
  /// The interpolated force at haptic time t. Zero before the first Push.
  void Sample(double t, double out[3]) const;
  int GetNumberOfSamples() const { return this->Count; }

private:
  double T0 = 0, T1 = 0;
  double F0[3] = { 0, 0, 0 };
  double F1[3] = { 0, 0, 0 };
  int Count = 0;
};
} // namespace hss::response

#endif
