// Properties of the force filter: bounds, direction, monotonicity, extremes,
// NaN handling, the small-signal gain and the smoothing step.
#include "hssForceMap.h"
#include "vtkHSSForceFilter.h"

#include "vtkNew.h"
#include "vtkTestErrorObserver.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace hss::response;

namespace
{
double Norm(const double v[3])
{
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}
ForceMapSettings Settings(ForceMapping m, double T = 2.0, double c = 5.0)
{
  ForceMapSettings s;
  s.Mapping = m;
  s.ForceThreshold = T;
  s.CommonForce = c;
  return s;
}
} // namespace

TEST(ForceMap, NamesRoundTrip)
{
  for (auto m : { ForceMapping::A1, ForceMapping::A2, ForceMapping::A3, ForceMapping::A3Norm })
  {
    ForceMapping back;
    ASSERT_TRUE(ParseForceMapping(ForceMappingName(m), back));
    EXPECT_EQ(back, m);
  }
  ForceMapping m;
  EXPECT_TRUE(ParseForceMapping("a3norm", m));
  EXPECT_FALSE(ParseForceMapping("A4", m));
  EXPECT_EQ(ForceMapSettings().Mapping, ForceMapping::A3Norm);
}

TEST(ForceMap, A3MatchesFormula)
{
  const auto s = Settings(ForceMapping::A3, 2.0, 5.0);
  const double f[3] = { 3.0, -7.0, 1.0 };
  double out[3];
  ASSERT_EQ(MapForce(s, f, out), MapStatus::Ok);
  const double pi = std::acos(-1.0);
  const double fMax = 7.0;
  for (int i = 0; i < 3; ++i)
  {
    const double expect = 2 * f[i] * std::atan(fMax * pi / (4 * 5.0)) * 2.0 / (pi * fMax);
    EXPECT_NEAR(out[i], expect, 1e-14);
  }
}

TEST(ForceMap, A3BoundsComponentsButNotMagnitude)
{
  const auto s = Settings(ForceMapping::A3);
  const double f[3] = { 1e6, 1e6, 1e6 };
  double out[3];
  ASSERT_EQ(MapForce(s, f, out), MapStatus::Ok);
  for (double v : out)
  {
    EXPECT_LE(std::fabs(v), 2.0);
  }
  // A diagonal force leaves the range by ~sqrt(3): the reason A3Norm is default.
  EXPECT_GT(Norm(out), 2.0 * 1.7);
}

TEST(ForceMap, A3NormBoundedDirectionMonotone)
{
  const auto s = Settings(ForceMapping::A3Norm);
  const double dir[3] = { 0.48, -0.6, 0.64 };
  double prev = 0;
  for (double mag = 1e-6; mag < 1e9; mag *= 1.7)
  {
    const double f[3] = { dir[0] * mag, dir[1] * mag, dir[2] * mag };
    double out[3];
    ASSERT_EQ(MapForce(s, f, out), MapStatus::Ok);
    const double n = Norm(out);
    EXPECT_LE(n, 2.0);
    EXPECT_GT(n, prev) << "not monotone at " << mag;
    prev = n;
    for (int i = 0; i < 3; ++i)
    {
      EXPECT_NEAR(out[i] / n, dir[i], 1e-12);
    }
  }
  const double zero[3] = { 0, 0, 0 };
  double out[3] = { 9, 9, 9 };
  ASSERT_EQ(MapForce(s, zero, out), MapStatus::Ok);
  EXPECT_EQ(out[0], 0.0);
  EXPECT_EQ(out[1], 0.0);
  EXPECT_EQ(out[2], 0.0);
}

TEST(ForceMap, ExtremesStayFinite)
{
  const double inf = std::numeric_limits<double>::infinity();
  for (auto m : { ForceMapping::A1, ForceMapping::A2, ForceMapping::A3, ForceMapping::A3Norm })
  {
    const auto s = Settings(m);
    const double cases[][3] = { { 1e-300, -1e-300, 1e-300 }, { 1e300, 1e300, -1e300 },
      { 1.7e308, 1.7e308, 1.7e308 }, { inf, 0, 0 }, { -inf, inf, 3 }, { 4.9e-324, 0, 0 } };
    for (const auto& f : cases)
    {
      double out[3];
      ASSERT_EQ(MapForce(s, f, out), MapStatus::Ok);
      for (double v : out)
      {
        EXPECT_TRUE(std::isfinite(v)) << ForceMappingName(m);
        EXPECT_LE(std::fabs(v), 2.0);
      }
    }
  }
  const auto s = Settings(ForceMapping::A3Norm);
  const double fInf[3] = { 0, -inf, 0 };
  double out[3];
  ASSERT_EQ(MapForce(s, fInf, out), MapStatus::Ok);
  EXPECT_DOUBLE_EQ(out[1], -2.0);
  EXPECT_EQ(out[0], 0.0);
  const double fInf2[3] = { inf, inf, 0 };
  ASSERT_EQ(MapForce(s, fInf2, out), MapStatus::Ok);
  EXPECT_NEAR(Norm(out), 2.0, 1e-12);
  EXPECT_NEAR(out[0], std::sqrt(2.0), 1e-12);
  const double huge[3] = { 1e300, 1e300, 1e300 };
  ASSERT_EQ(MapForce(s, huge, out), MapStatus::Ok);
  EXPECT_NEAR(Norm(out), 2.0, 1e-12);
  EXPECT_NEAR(out[0], 2.0 / std::sqrt(3.0), 1e-12);
  const double tiny[3] = { 1e-300, 0, 0 };
  ASSERT_EQ(MapForce(s, tiny, out), MapStatus::Ok);
  EXPECT_GT(out[0], 0.0);
  EXPECT_NEAR(out[0] / 1e-300, SmallSignalGain(s), 1e-12);
}

TEST(ForceMap, NaNGivesZeroAndError)
{
  const double f[3] = { 1.0, std::nan(""), 2.0 };
  double out[3] = { 1, 1, 1 };
  EXPECT_EQ(MapForce(Settings(ForceMapping::A3Norm), f, out), MapStatus::NotANumber);
  EXPECT_EQ(out[0], 0.0);
  EXPECT_EQ(out[1], 0.0);
  EXPECT_EQ(out[2], 0.0);
  EXPECT_EQ(MapForce(Settings(ForceMapping::A3Norm, -1.0), f, out), MapStatus::BadSettings);
}

TEST(ForceMap, SmallSignalGainIsTheSlopeAtZero)
{
  for (auto m : { ForceMapping::A3, ForceMapping::A3Norm })
  {
    const auto s = Settings(m, 2.0, 5.0);
    const double f[3] = { 1e-7, 0, 0 };
    double out[3];
    MapForce(s, f, out);
    EXPECT_NEAR(out[0] / 1e-7, SmallSignalGain(s), 1e-9);
    EXPECT_NEAR(SmallSignalGain(s), 2.0 / (2 * 5.0), 1e-15);
  }
}

TEST(ForceMap, SmootherInterpolatesBetweenOutputs)
{
  ForceSmoother sm;
  double out[3];
  sm.Sample(0.0, out);
  EXPECT_EQ(out[0], 0.0);
  const double a[3] = { 0, 0, 0 }, b[3] = { 3, 0, -3 };
  sm.Push(0.0, a);
  sm.Push(0.033, b);
  sm.Sample(0.033, out);
  EXPECT_NEAR(out[0], 0.0, 1e-12);
  sm.Sample(0.033 + 0.0165, out);
  EXPECT_NEAR(out[0], 1.5, 1e-12);
  EXPECT_NEAR(out[2], -1.5, 1e-12);
  sm.Sample(1.0, out); // holds the newest sample, never extrapolates
  EXPECT_NEAR(out[0], 3.0, 1e-12);
  // Largest change per haptic tick is bounded by |b - a| * tick / period.
  double prev[3];
  sm.Sample(0.033, prev);
  for (double t = 0.034; t < 0.07; t += 0.001)
  {
    sm.Sample(t, out);
    EXPECT_LE(std::fabs(out[0] - prev[0]), 3.0 * 0.001 / 0.033 + 1e-12);
    prev[0] = out[0];
  }
  const double nan3[3] = { std::nan(""), 0, 0 };
  sm.Push(0.066, nan3);
  sm.Sample(0.2, out);
  EXPECT_EQ(out[0], 0.0);
}

TEST(ForceMap, VtkFilterMapsAndReportsErrors)
{
  vtkNew<vtkHSSForceFilter> filter;
  EXPECT_EQ(filter->GetMapping(), vtkHSSForceFilter::A3Norm);
  EXPECT_STREQ(filter->GetMappingAsString(), "A3Norm");
  filter->SetForceThreshold(2.0);
  filter->SetCommonForce(4.0);
  EXPECT_NEAR(filter->GetSmallSignalGain(), 0.25, 1e-15);
  const double f[3] = { 100, 0, 0 };
  double out[3];
  EXPECT_TRUE(filter->Map(f, out));
  EXPECT_GT(out[0], 1.9);
  EXPECT_LE(out[0], 2.0);

  vtkNew<vtkTest::ErrorObserver> observer;
  filter->AddObserver(vtkCommand::ErrorEvent, observer);
  const double bad[3] = { std::nan(""), 0, 0 };
  EXPECT_FALSE(filter->Map(bad, out));
  EXPECT_EQ(out[0], 0.0);
  EXPECT_TRUE(observer->GetError());
  EXPECT_NE(observer->GetErrorMessage().find("NaN"), std::string::npos);
  observer->Clear();
  EXPECT_FALSE(filter->SetMapping("A9"));
  EXPECT_NE(observer->GetErrorMessage().find("A9"), std::string::npos);
  EXPECT_TRUE(filter->SetMapping("A1"));
  EXPECT_EQ(filter->GetMapping(), vtkHSSForceFilter::A1);
}
