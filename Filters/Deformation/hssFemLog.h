// The logarithm of the neo-Hookean energy (hssFemElement.h), written once
// for a double and for a GCC vector of doubles, so that the batched XPBD
// kernel (hssXpbdFemBatch.h) computes every lane's log with the same
// operations as the scalar code, eight at a time instead of eight calls of
// std::log.
//
// x = 2^e m with m in [sqrt(1/2), sqrt(2)); log x = e ln 2 + 2 atanh(s),
// s = (m - 1) / (m + 1), |s| <= 0.1716, and 2 atanh(s) = 2 s (1 + s^2/3 +
// s^4/5 + ... + s^18/19) (the first left-out term, s^20/21, is below
// 3e-17 of the sum), evaluated as f - s (f - R) with f = m - 1 (below) so
// that the rounding of s does not reach the leading f. ln 2 is split into a high part with trailing zero bits
// (e ln2_hi is exact) and the rest. Within 1 ulp of std::log on normal
// positive x (hss.deformation.XpbdFemBatch checks it against std::log);
// zero, negative, subnormal, infinite and NaN x take std::log's value.
#ifndef hssFemLog_h
#define hssFemLog_h

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace hss::deform::fem
{
/// The kernel of Log for normal positive x: T a double or a GCC vector of
/// doubles, I the signed 64-bit integer type of the same shape. Always
/// inlined: in a vector kernel's instruction-set clone, out of line it would
/// pass vectors through another ABI.
template<class T, class I>
__attribute__((always_inline)) inline T LogOfNormal(T x)
{
  constexpr double Sqrt2 = 1.41421356237309504880;
  constexpr double Ln2Hi = 6.93147180369123816490e-01; // ln 2 to 32 bits
  constexpr double Ln2Lo = 1.90821492927058770002e-10; // ln 2 - Ln2Hi
  I bits;
  std::memcpy(&bits, &x, sizeof(T));
  I e = ((bits >> 52) & 0x7ff) - 1023;
  const I mantissa = (bits & 0x000fffffffffffffLL) | 0x3ff0000000000000LL;
  T m;
  std::memcpy(&m, &mantissa, sizeof(T)); // in [1, 2)
  const auto high = m > Sqrt2;
  m = high ? m * 0.5 : m;
  e = high ? e + 1 : e;
  const T f = m - 1; // exact (m in [1/2, 2])
  const T s = f / (2 + f);
  const T z = s * s;
  T p = T{} + 1.0 / 19; // (T{} + c: a vector T of c)
  p = p * z + 1.0 / 17;
  p = p * z + 1.0 / 15;
  p = p * z + 1.0 / 13;
  p = p * z + 1.0 / 11;
  p = p * z + 1.0 / 9;
  p = p * z + 1.0 / 7;
  p = p * z + 1.0 / 5;
  p = p * z + 1.0 / 3;
  T k;
  if constexpr (std::is_same_v<T, double>)
  {
    k = static_cast<double>(e);
  }
  else
  {
    k = __builtin_convertvector(e, T);
  }
  // 2 atanh(s) = 2 s + s R, R = 2 z p; and 2 s = f - s f: so log m is
  // f - s (f - R), where the rounding of s only reaches the small s (f - R).
  const T r = 2 * (z * p);
  return k * Ln2Hi + ((k * Ln2Lo - s * (f - r)) + f);
}

/// True when LogOfNormal applies to x (normal and positive).
inline bool LogIsNormal(double x)
{
  return x >= DBL_MIN && x <= DBL_MAX;
}

/// log x (natural): LogOfNormal, std::log where it does not apply.
inline double Log(double x)
{
  return LogIsNormal(x) ? LogOfNormal<double, std::int64_t>(x) : std::log(x);
}
} // namespace hss::deform::fem

#endif
