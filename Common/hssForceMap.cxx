#include "hssForceMap.h"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace hss::response
{
namespace
{
constexpr double Pi = 3.14159265358979323846;

/// atan(x) / x for x >= 0, accurate for tiny and huge x.
double AtanRatio(double x)
{
  if (x < 1e-8)
  {
    return 1.0 - x * x / 3.0;
  }
  return std::atan(x) / x;
}

void Zero(double out[3])
{
  out[0] = out[1] = out[2] = 0.0;
}

double Clamp(double v, double lo, double hi)
{
  return std::min(hi, std::max(lo, v));
}
} // namespace

const char* ForceMappingName(ForceMapping m)
{
  switch (m)
  {
    case ForceMapping::A1:
      return "A1";
    case ForceMapping::A2:
      return "A2";
    case ForceMapping::A3:
      return "A3";
    case ForceMapping::A3Norm:
      return "A3Norm";
  }
  return "unknown";
}

bool ParseForceMapping(const std::string& name, ForceMapping& m)
{
  std::string s;
  for (char c : name)
  {
    s += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  if (s == "a1")
  {
    m = ForceMapping::A1;
  }
  else if (s == "a2")
  {
    m = ForceMapping::A2;
  }
  else if (s == "a3")
  {
    m = ForceMapping::A3;
  }
  else if (s == "a3norm")
  {
    m = ForceMapping::A3Norm;
  }
  else
  {
    return false;
  }
  return true;
}

const char* MapStatusMessage(MapStatus s)
{
  switch (s)
  {
    case MapStatus::Ok:
      return "ok";
    case MapStatus::NotANumber:
      return "force has a NaN component: output set to zero";
    case MapStatus::BadSettings:
      return "ForceThreshold and CommonForce must be finite and > 0: output set to zero";
  }
  return "unknown status";
}

bool ValidForceMapSettings(const ForceMapSettings& s)
{
  return std::isfinite(s.ForceThreshold) && s.ForceThreshold > 0 && std::isfinite(s.CommonForce) &&
    s.CommonForce > 0;
}

MapStatus MapForce(const ForceMapSettings& s, const double force[3], double mapped[3])
{
  if (!ValidForceMapSettings(s))
  {
    Zero(mapped);
    return MapStatus::BadSettings;
  }
  if (std::isnan(force[0]) || std::isnan(force[1]) || std::isnan(force[2]))
  {
    Zero(mapped);
    return MapStatus::NotANumber;
  }
  const double T = s.ForceThreshold;
  const double c = s.CommonForce;
  double f[3] = { force[0], force[1], force[2] };
  const bool anyInf = std::isinf(f[0]) || std::isinf(f[1]) || std::isinf(f[2]);
  if (anyInf)
  {
    // The direction of an infinite force is that of its infinite components.
    for (double& v : f)
    {
      v = std::isinf(v) ? (v > 0 ? 1.0 : -1.0) : 0.0;
    }
  }
  switch (s.Mapping)
  {
    case ForceMapping::A1:
      for (int i = 0; i < 3; ++i)
      {
        mapped[i] = Clamp(f[i], -T, T);
      }
      return MapStatus::Ok;
    case ForceMapping::A2:
      for (int i = 0; i < 3; ++i)
      {
        mapped[i] = anyInf ? f[i] * T : Clamp(f[i] * (T / c), -T, T);
      }
      return MapStatus::Ok;
    case ForceMapping::A3:
    case ForceMapping::A3Norm:
      break;
  }
  double fMax = std::max({ std::fabs(f[0]), std::fabs(f[1]), std::fabs(f[2]) });
  if (fMax == 0.0)
  {
    Zero(mapped);
    return MapStatus::Ok;
  }
  if (s.Mapping == ForceMapping::A3Norm)
  {
    // Scaled norm: no overflow for 1e300, no underflow for 1e-300.
    const double a = f[0] / fMax, b = f[1] / fMax, d = f[2] / fMax;
    const double unit = std::sqrt(a * a + b * b + d * d);
    if (anyInf)
    {
      for (int i = 0; i < 3; ++i)
      {
        mapped[i] = T * f[i] / (fMax * unit);
      }
      return MapStatus::Ok;
    }
    fMax *= unit; // may become inf for |f| near DBL_MAX: handled below
  }
  else if (anyInf)
  {
    for (int i = 0; i < 3; ++i)
    {
      mapped[i] = T * f[i];
    }
    return MapStatus::Ok;
  }
  // s = f * (2 T / pi) * atan(x) / fMax with x = fMax pi / (4 c)
  //   = f * (T / (2 c)) * atan(x) / x.
  const double x = fMax * (Pi / (4.0 * c));
  if (std::isinf(x) || std::isinf(fMax))
  {
    // atan -> pi / 2: s = f * T / fMax; compute f / fMax without overflow.
    const double m = std::max({ std::fabs(f[0]), std::fabs(f[1]), std::fabs(f[2]) });
    const double a = f[0] / m, b = f[1] / m, d = f[2] / m;
    const double unit = s.Mapping == ForceMapping::A3Norm ? std::sqrt(a * a + b * b + d * d) : 1.0;
    mapped[0] = T * a / unit;
    mapped[1] = T * b / unit;
    mapped[2] = T * d / unit;
    return MapStatus::Ok;
  }
  const double gain = (T / (2.0 * c)) * AtanRatio(x);
  for (int i = 0; i < 3; ++i)
  {
    mapped[i] = f[i] * gain;
  }
  if (s.Mapping == ForceMapping::A3Norm)
  {
    // Guard the last ulp: atan(x) rounds up to pi / 2 for large x.
    const double n =
      std::sqrt(mapped[0] * mapped[0] + mapped[1] * mapped[1] + mapped[2] * mapped[2]);
    if (n > T)
    {
      for (int i = 0; i < 3; ++i)
      {
        mapped[i] *= T / n;
      }
    }
  }
  return MapStatus::Ok;
}

double SmallSignalGain(const ForceMapSettings& s)
{
  if (!ValidForceMapSettings(s))
  {
    return 0.0;
  }
  switch (s.Mapping)
  {
    case ForceMapping::A1:
      return 1.0;
    case ForceMapping::A2:
      return s.ForceThreshold / s.CommonForce;
    case ForceMapping::A3:
    case ForceMapping::A3Norm:
      break;
  }
  return s.ForceThreshold / (2.0 * s.CommonForce);
}

void ForceSmoother::Reset()
{
  this->Count = 0;
  this->T0 = this->T1 = 0;
  Zero(this->F0);
  Zero(this->F1);
}

void ForceSmoother::Push(double t, const double force[3])
{
  double f[3];
  for (int i = 0; i < 3; ++i)
  {
    f[i] = std::isfinite(force[i]) ? force[i] : 0.0;
  }
  if (this->Count == 0 || !(t > this->T1))
  {
    // First sample, or time went backwards: hold this sample.
    this->T0 = this->T1 = t;
    for (int i = 0; i < 3; ++i)
    {
      this->F0[i] = this->F1[i] = f[i];
    }
    this->Count = 1;
    return;
  }
  this->T0 = this->T1;
  for (int i = 0; i < 3; ++i)
  {
    this->F0[i] = this->F1[i];
    this->F1[i] = f[i];
  }
  this->T1 = t;
  this->Count = std::min(this->Count + 1, 2);
}

void ForceSmoother::Sample(double t, double out[3]) const
{
  if (this->Count == 0)
  {
    Zero(out);
    return;
  }
  const double period = this->T1 - this->T0;
  double a = 1.0;
  if (period > 0)
  {
    a = Clamp((t - this->T1) / period, 0.0, 1.0);
    if (std::isnan(a))
    {
      a = 1.0;
    }
  }
  for (int i = 0; i < 3; ++i)
  {
    out[i] = this->F0[i] + (this->F1[i] - this->F0[i]) * a;
  }
}
} // namespace hss::response
