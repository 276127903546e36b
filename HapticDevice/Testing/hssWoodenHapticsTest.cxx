// The WoodenHaptics configuration, reports and kinematics (hssWoodenHaptics.h)
// against PROTOCOL.md: hand-computed poses, the Jacobian against finite
// differences, gravity against the potential energy, currents and their
// virtual work.
#include "hssWoodenHaptics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

using namespace hss::haptic;
namespace wh = hss::haptic::woodenhaptics;

namespace
{
void Position(const wh::Config& c, const int16_t counts[3], double p[3])
{
  double q[3];
  wh::JointAngles(c, counts, q);
  wh::WorkspacePosition(c, q, p);
}

/// The potential energy of bodies b and c as PROTOCOL.md states it.
double Potential(const wh::Config& c, const double q[3])
{
  const double La = c.LengthBody[0], Lb = c.LengthBody[1];
  return c.GConstant *
    (c.MassBodyB * (La + c.LengthCmBodyB * std::cos(q[1])) +
      c.MassBodyC * (La + Lb * std::cos(q[1]) - c.LengthCmBodyC * std::cos(q[2])));
}

const double Poses[][3] = {
  { 0.3, 0.6, 1.1 },
  { -0.7, 0.2, 0.9 },
  { 1.2, -0.4, 0.3 },
  { 0.0, 0.785, 1.571 },
};
} // namespace

TEST(WoodenHaptics, DefaultsAreThePublishedOnes)
{
  const wh::Config c = wh::DefaultConfig();
  for (int i = 0; i < 3; ++i)
  {
    EXPECT_EQ(c.DiameterCapstan[i], 0.010);
    EXPECT_EQ(c.TorqueConstant[i], 0.0603);
  }
  EXPECT_EQ(c.LengthBody[0], 0.080);
  EXPECT_EQ(c.LengthBody[1], 0.205);
  EXPECT_EQ(c.LengthBody[2], 0.200);
  EXPECT_EQ(c.DiameterBody[0], 0.160);
  EXPECT_EQ(c.DiameterBody[1], 0.120);
  EXPECT_EQ(c.DiameterBody[2], 0.120);
  EXPECT_EQ(c.WorkspaceOrigin[0], 0.220);
  EXPECT_EQ(c.WorkspaceOrigin[1], 0.0);
  EXPECT_EQ(c.WorkspaceOrigin[2], 0.080);
  EXPECT_EQ(c.WorkspaceRadius, 0.100);
  EXPECT_EQ(c.CountsPerRev[0], 4096);
  EXPECT_EQ(c.CountsPerRev[1], 2000);
  EXPECT_EQ(c.CountsPerRev[2], 2000);
  EXPECT_EQ(c.MaxLinearForce, 12);
  EXPECT_EQ(c.MaxLinearStiffness, 5000);
  EXPECT_EQ(c.MaxLinearDamping, 8);
  EXPECT_EQ(c.MassBodyB, 0.170);
  EXPECT_EQ(c.MassBodyC, 0.110);
  EXPECT_EQ(c.LengthCmBodyB, 0.051);
  EXPECT_EQ(c.LengthCmBodyC, 0.091);
  EXPECT_EQ(c.GConstant, 9.81);
  EXPECT_EQ(wh::ConfigKeys().size(), 27u);
}

TEST(WoodenHaptics, ConfigMissingKeysTakeDefaultsOthersAreNamedErrors)
{
  wh::Config c;
  std::string error;
  ASSERT_TRUE(wh::ParseConfig("{}", c, error)) << error;
  EXPECT_EQ(c.LengthBody[1], 0.205);
  ASSERT_TRUE(wh::ParseConfig(
    "{\"length_body_b\": 0.25, \"cpr_encoder_a\": 8192, \"workspace_origin_y\": -0.01}", c, error))
    << error;
  EXPECT_EQ(c.LengthBody[1], 0.25);
  EXPECT_EQ(c.CountsPerRev[0], 8192);
  EXPECT_EQ(c.WorkspaceOrigin[1], -0.01);
  EXPECT_EQ(c.LengthBody[2], 0.200); // untouched keys keep the defaults
  // Every published key is accepted.
  std::string all = "{";
  for (const std::string& k : wh::ConfigKeys())
  {
    all += (all.size() > 1 ? ", \"" : "\"") + k + "\": 1";
  }
  all += "}";
  EXPECT_TRUE(wh::ParseConfig(all, c, error)) << error;

  const wh::Config before = wh::DefaultConfig();
  c = before;
  struct Bad
  {
    const char* Json;
    const char* Names;
  };
  const Bad bad[] = {
    { "{\"lenght_body_b\": 0.2}", "unknown key 'lenght_body_b'" },
    { "{\"variant\": 0}", "unknown key 'variant'" },
    { "{\"length_body_b\": \"0.2\"}", "'length_body_b' must be a number, not a string" },
    { "{\"g_constant\": true}", "'g_constant' must be a number, not a boolean" },
    { "{\"mass_body_b\": null}", "'mass_body_b' must be a number, not null" },
    { "{\"cpr_encoder_b\": [2000]}", "'cpr_encoder_b' must be a number, not an array" },
    { "{\"cpr_encoder_c\": 0}", "'cpr_encoder_c' must be > 0" },
    { "{\"diameter_body_a\": -0.1}", "'diameter_body_a' must be > 0" },
    { "{\"mass_body_c\": -1}", "'mass_body_c' must be >= 0" },
    { "[1, 2]", "must be a JSON object of numbers, not an array" },
    { "{\"length_body_b\": 0.2,}", "not valid JSON" },
    { "{\"length_body_b\": 0.2, \"length_body_b\": 0.3}", "not valid JSON" },
    { "", "not valid JSON" },
  };
  for (const Bad& b : bad)
  {
    error.clear();
    EXPECT_FALSE(wh::ParseConfig(b.Json, c, error)) << b.Json;
    EXPECT_NE(error.find(b.Names), std::string::npos) << b.Json << " -> " << error;
    EXPECT_EQ(c.LengthBody[1], before.LengthBody[1]) << "a failed parse changes nothing";
  }
  EXPECT_FALSE(wh::LoadConfig("/nonexistent/wh.json", c, error));
  EXPECT_NE(error.find("/nonexistent/wh.json"), std::string::npos) << error;
}

// Found by hss.haptic.fuzz.WoodenHapticsConfig: JSON nested deeper than
// jsoncpp's stack limit (1000) threw Json::RuntimeError out of ParseConfig.
TEST(WoodenHaptics, DeeplyNestedConfigIsAnErrorNotAnException)
{
  wh::Config c = wh::DefaultConfig();
  std::string error;
  for (const std::string& deep : { std::string(1500, '[') + std::string(1500, ']'),
         "{\"length_body_b\": " + std::string(1200, '[') })
  {
    bool ok = true;
    EXPECT_NO_THROW(ok = wh::ParseConfig(deep, c, error));
    EXPECT_FALSE(ok);
    EXPECT_NE(error.find("not valid JSON: nested too deeply"), std::string::npos) << error;
  }
  EXPECT_EQ(c.LengthBody[1], wh::DefaultConfig().LengthBody[1]);
}

TEST(WoodenHaptics, ReportsAreLittleEndianWithoutIds)
{
  const uint8_t in[8] = { 0x00, 0x20, 0xb8, 0x0b, 0x90, 0xe8, 0xff, 0xff };
  wh::InputReport r;
  ASSERT_EQ(wh::ParseInputReport(in, 8, r), ReportResult::Ok);
  EXPECT_EQ(r.Counts[0], 8192);
  EXPECT_EQ(r.Counts[1], 3000);
  EXPECT_EQ(r.Counts[2], -6000);
  EXPECT_EQ(r.Counter, 65535);
  uint8_t back[8];
  wh::EncodeInputReport(r, back);
  EXPECT_EQ(0, std::memcmp(in, back, 8));
  EXPECT_EQ(wh::ParseInputReport(in, 7, r), ReportResult::Short);
  EXPECT_EQ(wh::ParseInputReport(in, 9, r), ReportResult::Long);
  EXPECT_EQ(wh::ParseInputReport(in, 0, r), ReportResult::Empty);

  const int16_t mA[3] = { -3000, 1, 2999 };
  uint8_t out[8];
  wh::EncodeOutputReport(mA, out);
  const uint8_t expected[8] = { 0x48, 0xf4, 0x01, 0x00, 0xb7, 0x0b, 0, 0 };
  EXPECT_EQ(0, std::memcmp(out, expected, 8));
  int16_t dec[3];
  ASSERT_EQ(wh::ParseOutputReport(out, 8, dec), ReportResult::Ok);
  EXPECT_EQ(dec[0], -3000);
  EXPECT_EQ(dec[1], 1);
  EXPECT_EQ(dec[2], 2999);
}

TEST(WoodenHaptics, ForwardKinematicsAtHandComputedPoses)
{
  const wh::Config c = wh::DefaultConfig();
  // Ratios: a 0.010/0.160 = 1/16, b and c 0.010/0.120 = 1/12. So
  // q_a = 2 pi n / 4096 / 16 = 2 pi n / 65536, q_b,c = 2 pi n / 24000.
  double p[3];

  // 1. counts (0, 0, 0): q = 0, b points up, c down from the elbow.
  //    B: (0, 0, La + Lb - Lc) = (0, 0, 0.080 + 0.205 - 0.200) = (0, 0, 0.085).
  //    W = (y_B - 0, z_B - 0.080, x_B - 0.220) = (0, 0.005, -0.220).
  const int16_t p1[3] = { 0, 0, 0 };
  Position(c, p1, p);
  EXPECT_NEAR(p[0], 0.0, 1e-12);
  EXPECT_NEAR(p[1], 0.005, 1e-12);
  EXPECT_NEAR(p[2], -0.220, 1e-12);

  // 2. counts (0, 6000, 6000): q = (0, pi/2, pi/2), both links horizontal
  //    towards the user: r = Lb + Lc = 0.405, B = (0.405, 0, La) = (0.405, 0, 0.080).
  //    W = (0, 0, 0.405 - 0.220) = (0, 0, 0.185).
  const int16_t p2[3] = { 0, 6000, 6000 };
  Position(c, p2, p);
  EXPECT_NEAR(p[0], 0.0, 1e-12);
  EXPECT_NEAR(p[1], 0.0, 1e-12);
  EXPECT_NEAR(p[2], 0.185, 1e-12);

  // 3. counts (8192, 3000, 6000): q = (pi/4, pi/4, pi/2).
  //    r = 0.205 sin 45 + 0.200 = 0.144957 + 0.2 = 0.344957;
  //    x_B = y_B = r / sqrt 2 = 0.1025 + 0.141421 = 0.243921;
  //    z_B = 0.080 + 0.205 cos 45 - 0.200 cos 90 = 0.080 + 0.144957 = 0.224957.
  //    W = (0.243921, 0.224957 - 0.080, 0.243921 - 0.220) = (0.243921, 0.144957, 0.023921).
  const int16_t p3[3] = { 8192, 3000, 6000 };
  Position(c, p3, p);
  EXPECT_NEAR(p[0], 0.1025 + 0.1 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(p[1], 0.205 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(p[2], 0.1025 + 0.1 * std::sqrt(2.0) - 0.220, 1e-12);
  EXPECT_NEAR(p[0], 0.243921, 1e-6);
  EXPECT_NEAR(p[1], 0.144957, 1e-6);
  EXPECT_NEAR(p[2], 0.023921, 1e-6);

  // 4. counts (-16384, -6000, 0): q = (-pi/2, -pi/2, 0): b horizontal, away
  //    from the user in the arm's plane, which is turned to -y_B:
  //    r = -0.205, u = (0, -1, 0): B = (0, 0.205, 0.080 - 0.200) = (0, 0.205, -0.120).
  //    W = (0.205, -0.200, -0.220).
  const int16_t p4[3] = { -16384, -6000, 0 };
  Position(c, p4, p);
  EXPECT_NEAR(p[0], 0.205, 1e-12);
  EXPECT_NEAR(p[1], -0.200, 1e-12);
  EXPECT_NEAR(p[2], -0.220, 1e-12);
}

TEST(WoodenHaptics, JacobianMatchesFiniteDifferences)
{
  const wh::Config c = wh::DefaultConfig();
  for (const auto& q : Poses)
  {
    double J[3][3];
    wh::Jacobian(c, q, J);
    const double h = 1e-6;
    for (int j = 0; j < 3; ++j)
    {
      double qp[3] = { q[0], q[1], q[2] }, qm[3] = { q[0], q[1], q[2] };
      qp[j] += h;
      qm[j] -= h;
      double pp[3], pm[3];
      wh::WorkspacePosition(c, qp, pp);
      wh::WorkspacePosition(c, qm, pm);
      for (int i = 0; i < 3; ++i)
      {
        EXPECT_NEAR(J[i][j], (pp[i] - pm[i]) / (2 * h), 1e-8) << "J[" << i << "][" << j << "]";
      }
    }
  }
}

TEST(WoodenHaptics, GravityTorquesAreTheGradientOfThePotential)
{
  const wh::Config c = wh::DefaultConfig();
  for (const auto& q : Poses)
  {
    double tau[3];
    wh::GravityTorques(c, q, tau);
    const double h = 1e-6;
    for (int j = 0; j < 3; ++j)
    {
      double qp[3] = { q[0], q[1], q[2] }, qm[3] = { q[0], q[1], q[2] };
      qp[j] += h;
      qm[j] -= h;
      EXPECT_NEAR(tau[j], (Potential(c, qp) - Potential(c, qm)) / (2 * h), 1e-8) << j;
    }
  }
  // Hand check, q_b = 90 deg (b horizontal), q_c = 0 (c hanging): b must
  // hold mb g lb + mc g Lb = 9.81 (0.170 0.051 + 0.110 0.205) = 0.30627 N m
  // against tipping further (negative), c nothing.
  const double q[3] = { 0, M_PI / 2, 0 };
  double tau[3];
  wh::GravityTorques(c, q, tau);
  EXPECT_NEAR(tau[1], -0.30627, 1e-5);
  EXPECT_NEAR(tau[2], 0.0, 1e-12);
}

TEST(WoodenHaptics, CurrentsFollowTheDocumentedMappingAndDoTheForcesWork)
{
  wh::Config c = wh::DefaultConfig();
  c.GConstant = 0; // the force alone
  for (const auto& q : Poses)
  {
    const double F[3] = { 1.0, -2.0, 1.5 };
    int16_t mA[3];
    EXPECT_FALSE(wh::CurrentsFor(c, q, F, mA));
    // The documented mapping, written out: tau = J^T F, I = tau k / Kt.
    double J[3][3];
    wh::Jacobian(c, q, J);
    const double k[3] = { 0.010 / 0.160, 0.010 / 0.120, 0.010 / 0.120 };
    double tau[3];
    for (int j = 0; j < 3; ++j)
    {
      tau[j] = J[0][j] * F[0] + J[1][j] * F[1] + J[2][j] * F[2];
      EXPECT_NEAR(mA[j], 1000.0 * tau[j] * k[j] / 0.0603, 0.5 + 1e-9) << j;
    }
    // Virtual work: the joint torques the currents make, times a small joint
    // motion, equal F times the tool's displacement.
    const double dq[3] = { 1e-4, -2e-4, 1.5e-4 };
    double qp[3], qm[3];
    for (int j = 0; j < 3; ++j)
    {
      qp[j] = q[j] + dq[j];
      qm[j] = q[j] - dq[j];
    }
    double pp[3], pm[3];
    wh::WorkspacePosition(c, qp, pp);
    wh::WorkspacePosition(c, qm, pm);
    double work = 0, fdx = 0, bound = 0;
    for (int j = 0; j < 3; ++j)
    {
      const double t = mA[j] * 1e-3 * 0.0603 / k[j];
      work += t * 2 * dq[j];
      fdx += F[j] * (pp[j] - pm[j]);
      bound += 0.5e-3 * 0.0603 / k[j] * 2 * std::fabs(dq[j]); // 0.5 mA rounding
    }
    EXPECT_NEAR(work, fdx, bound + 1e-12);
    EXPECT_GT(std::fabs(fdx), 10 * bound);
  }
}

TEST(WoodenHaptics, CurrentsAreClampedAndZeroForNonFiniteInput)
{
  const wh::Config c = wh::DefaultConfig();
  const double q[3] = { 0.3, 0.6, 1.1 };
  const double big[3] = { 200, -300, 100 };
  int16_t mA[3];
  EXPECT_TRUE(wh::CurrentsFor(c, q, big, mA));
  int largest = 0;
  for (int i = 0; i < 3; ++i)
  {
    EXPECT_LE(std::abs(mA[i]), 3000);
    largest = std::max(largest, std::abs(int(mA[i])));
  }
  EXPECT_EQ(largest, 3000); // scaled, not cut: the direction is kept
  double tau[3], amps[3];
  wh::JointTorques(c, q, big, tau);
  wh::MotorCurrents(c, tau, amps);
  const double s = 3.0 / std::max({ std::fabs(amps[0]), std::fabs(amps[1]), std::fabs(amps[2]) });
  for (int i = 0; i < 3; ++i)
  {
    EXPECT_NEAR(mA[i], std::round(1000 * amps[i] * s), 0.5);
  }
  const double nan[3] = { 1, std::nan(""), 0 };
  mA[0] = mA[1] = mA[2] = 7;
  wh::CurrentsFor(c, q, nan, mA);
  EXPECT_EQ(mA[0], 0);
  EXPECT_EQ(mA[1], 0);
  EXPECT_EQ(mA[2], 0);
  const double qNan[3] = { 0, INFINITY, 0 };
  const double f[3] = { 1, 0, 0 };
  mA[0] = mA[1] = mA[2] = 7;
  wh::CurrentsFor(c, qNan, f, mA);
  EXPECT_EQ(mA[0] | mA[1] | mA[2], 0);
}
