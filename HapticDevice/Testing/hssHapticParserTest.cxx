// The report parsers: known layouts, malformed and random input (fixed
// seed), encoders round-tripping, and the protocol's report descriptor file
// agreeing with the parsers.
#include "hssHidReports.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

using namespace hss::haptic;

TEST(SpaceMouseReports, OldThreeReportLayout)
{
  SpaceMouseState s;
  const uint8_t r1[7] = { 1, 0x10, 0x00, 0xF0, 0xFF, 0x5E, 0x01 }; // 16, -16, 350
  ASSERT_EQ(ParseSpaceMouseReport(r1, 7, s), ReportResult::Ok);
  EXPECT_EQ(s.Axes[0], 16);
  EXPECT_EQ(s.Axes[1], -16);
  EXPECT_EQ(s.Axes[2], 350);
  EXPECT_EQ(s.Axes[3], 0);
  const uint8_t r2[7] = { 2, 0xA2, 0xFE, 0x01, 0x00, 0x00, 0x80 }; // -350, 1, -32768
  ASSERT_EQ(ParseSpaceMouseReport(r2, 7, s), ReportResult::Ok);
  EXPECT_EQ(s.Axes[0], 16) << "report 2 leaves the translation alone";
  EXPECT_EQ(s.Axes[3], -350);
  EXPECT_EQ(s.Axes[4], 1);
  EXPECT_EQ(s.Axes[5], -32768);
  const uint8_t r3[3] = { 3, 0x03, 0x01 };
  ASSERT_EQ(ParseSpaceMouseReport(r3, 3, s), ReportResult::Ok);
  EXPECT_EQ(s.Buttons, 0x103u);
  EXPECT_EQ(s.Axes[3], -350);
}

TEST(SpaceMouseReports, NewSingleReportLayout)
{
  SpaceMouseState s;
  uint8_t r[13] = { 1 };
  const int16_t v[6] = { 1, -2, 3, -300, 200, -100 };
  for (int i = 0; i < 6; ++i)
  {
    r[1 + 2 * i] = uint8_t(uint16_t(v[i]) & 0xff);
    r[2 + 2 * i] = uint8_t(uint16_t(v[i]) >> 8);
  }
  ASSERT_EQ(ParseSpaceMouseReport(r, 13, s), ReportResult::Ok);
  for (int i = 0; i < 6; ++i)
  {
    EXPECT_EQ(s.Axes[i], v[i]);
  }
}

TEST(SpaceMouseReports, MalformedInputIsRejectedAndStateKept)
{
  SpaceMouseState s;
  s.Axes[0] = 42;
  const uint8_t shortR1[6] = { 1, 1, 2, 3, 4, 5 };
  EXPECT_EQ(ParseSpaceMouseReport(shortR1, 6, s), ReportResult::Short);
  EXPECT_EQ(ParseSpaceMouseReport(shortR1, 0, s), ReportResult::Empty);
  EXPECT_EQ(ParseSpaceMouseReport(nullptr, 5, s), ReportResult::Empty);
  const uint8_t r3[1] = { 3 };
  EXPECT_EQ(ParseSpaceMouseReport(r3, 1, s), ReportResult::Short);
  const uint8_t other[7] = { 0x17, 1, 2, 3, 4, 5, 6 };
  EXPECT_EQ(ParseSpaceMouseReport(other, 7, s), ReportResult::UnknownId);
  EXPECT_EQ(s.Axes[0], 42);
}

TEST(SpaceMouseReports, KnownIds)
{
  EXPECT_TRUE(IsSpaceMouse(0x046d, 0xc626));
  EXPECT_TRUE(IsSpaceMouse(0x256f, 0xc635));
  EXPECT_FALSE(IsSpaceMouse(0x046d, 0xc52b)) << "a Logitech receiver is not a SpaceMouse";
  EXPECT_FALSE(IsSpaceMouse(0x1209, 0x0001));
}

TEST(ForceFeedbackReports, InputRoundTrip)
{
  hssff::InputReport in;
  in.PositionUm[0] = -123456;
  in.PositionUm[1] = 7;
  in.PositionUm[2] = 1999999;
  in.Quaternion[0] = 23170;
  in.Quaternion[1] = 0;
  in.Quaternion[2] = -23170;
  in.Quaternion[3] = 1;
  in.Buttons = 0x8001;
  in.Sequence = 250;
  in.Status = hssff::ForceEnabled | hssff::Calibrated;
  uint8_t bytes[hssff::InputReportSize];
  hssff::EncodeInputReport(in, bytes);
  hssff::InputReport out;
  ASSERT_EQ(hssff::ParseInputReport(bytes, sizeof(bytes), out), ReportResult::Ok);
  for (int i = 0; i < 3; ++i)
  {
    EXPECT_EQ(out.PositionUm[i], in.PositionUm[i]);
  }
  for (int i = 0; i < 4; ++i)
  {
    EXPECT_EQ(out.Quaternion[i], in.Quaternion[i]);
  }
  EXPECT_EQ(out.Buttons, in.Buttons);
  EXPECT_EQ(out.Sequence, in.Sequence);
  EXPECT_EQ(out.Status, in.Status);
  // Explicit little-endian layout of x.
  EXPECT_EQ(bytes[0], 1);
  EXPECT_EQ(bytes[1], 0xC0);
  EXPECT_EQ(bytes[2], 0x1D);
  EXPECT_EQ(bytes[3], 0xFE);
  EXPECT_EQ(bytes[4], 0xFF);
}

TEST(ForceFeedbackReports, InputRejections)
{
  hssff::InputReport in, out;
  uint8_t b[hssff::InputReportSize + 1];
  hssff::EncodeInputReport(in, b);
  EXPECT_EQ(hssff::ParseInputReport(b, hssff::InputReportSize - 1, out), ReportResult::Short);
  EXPECT_EQ(hssff::ParseInputReport(b, hssff::InputReportSize + 1, out), ReportResult::Long);
  EXPECT_EQ(hssff::ParseInputReport(b, 0, out), ReportResult::Empty);
  in.Quaternion[0] = 0;
  hssff::EncodeInputReport(in, b);
  EXPECT_EQ(hssff::ParseInputReport(b, hssff::InputReportSize, out), ReportResult::Malformed);
  in.Quaternion[0] = 32767;
  in.PositionUm[1] = 2000001; // beyond 2 m
  hssff::EncodeInputReport(in, b);
  EXPECT_EQ(hssff::ParseInputReport(b, hssff::InputReportSize, out), ReportResult::Malformed);
  b[0] = 2;
  EXPECT_EQ(hssff::ParseInputReport(b, hssff::InputReportSize, out), ReportResult::UnknownId);
}

TEST(ForceFeedbackReports, ForceEncoding)
{
  uint8_t b[hssff::ForceReportSize];
  const double f[3] = { 1.2345, -0.0005, 40.0 };
  hssff::EncodeForceReport(f, 9, true, b);
  int16_t mn[3];
  uint8_t seq = 0, flags = 0;
  ASSERT_EQ(hssff::ParseForceReport(b, sizeof(b), mn, seq, flags), ReportResult::Ok);
  EXPECT_EQ(mn[0], 1235);  // rounded
  EXPECT_EQ(mn[1], -1);    // -0.5 mN rounds away from zero
  EXPECT_EQ(mn[2], 32767); // saturated
  EXPECT_EQ(seq, 9);
  EXPECT_EQ(flags, 1);
  const double bad[3] = { 1.0, NAN, 0.0 };
  hssff::EncodeForceReport(bad, 10, true, b);
  ASSERT_EQ(hssff::ParseForceReport(b, sizeof(b), mn, seq, flags), ReportResult::Ok);
  EXPECT_EQ(mn[0], 0);
  EXPECT_EQ(mn[1], 0);
  EXPECT_EQ(flags, 0) << "a non-finite command is sent as zero and marked invalid";
  uint8_t e[hssff::EnableReportSize];
  hssff::EncodeEnableReport(true, 300, e);
  EXPECT_EQ(e[0], 3);
  EXPECT_EQ(e[1], 1);
  EXPECT_EQ(e[2] | (e[3] << 8), 300);
}

TEST(ReportFuzz, RandomAndMutatedInputNeverCrashesAndIsClassified)
{
  std::mt19937 rng(20240531u);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> len(0, 40);
  hssff::InputReport valid;
  uint8_t good[hssff::InputReportSize];
  hssff::EncodeInputReport(valid, good);
  size_t ok = 0, rejected = 0;
  for (int iter = 0; iter < 200000; ++iter)
  {
    std::vector<uint8_t> buf(size_t(len(rng)));
    if (iter % 2 == 0 && !buf.empty())
    {
      // Mutations of a valid report: truncation, padding, flipped bytes.
      buf.assign(good, good + std::min(buf.size(), sizeof(good)));
      buf.resize(size_t(len(rng)));
      if (!buf.empty())
      {
        buf[size_t(byte(rng)) % buf.size()] = uint8_t(byte(rng));
      }
    }
    else
    {
      for (auto& b : buf)
      {
        b = uint8_t(byte(rng));
      }
      if (!buf.empty() && iter % 3 == 0)
      {
        buf[0] = uint8_t(1 + iter % 3);
      }
    }
    SpaceMouseState s;
    const ReportResult a = ParseSpaceMouseReport(buf.data(), buf.size(), s);
    if (a == ReportResult::Ok)
    {
      ASSERT_TRUE(buf[0] >= 1 && buf[0] <= 3);
      ASSERT_GE(buf.size(), buf[0] == 3 ? 2u : 7u);
    }
    hssff::InputReport r;
    const ReportResult b = hssff::ParseInputReport(buf.data(), buf.size(), r);
    if (b == ReportResult::Ok)
    {
      ++ok;
      ASSERT_EQ(buf.size(), hssff::InputReportSize);
      ASSERT_EQ(buf[0], hssff::InputReportId);
      for (int i = 0; i < 3; ++i)
      {
        ASSERT_LE(std::abs(double(r.PositionUm[i])), 2e6);
      }
      ASSERT_TRUE(r.Quaternion[0] || r.Quaternion[1] || r.Quaternion[2] || r.Quaternion[3]);
      // A parse is exact: encoding again gives the same bytes.
      uint8_t again[hssff::InputReportSize];
      hssff::EncodeInputReport(r, again);
      ASSERT_TRUE(std::equal(again, again + sizeof(again), buf.begin()));
    }
    else
    {
      ++rejected;
      ASSERT_TRUE(buf.size() != hssff::InputReportSize || buf[0] != hssff::InputReportId ||
        b == ReportResult::Malformed)
        << ToString(b);
    }
    int16_t mn[3];
    uint8_t seq, flags;
    const ReportResult c = hssff::ParseForceReport(buf.data(), buf.size(), mn, seq, flags);
    ASSERT_TRUE(c != ReportResult::Ok || buf.size() == hssff::ForceReportSize);
  }
  EXPECT_GT(ok, 100u);
  EXPECT_GT(rejected, 100000u);
}

TEST(ReportDescriptor, ProtocolFileMatchesTheParsers)
{
  std::ifstream f(HSS_FF_REPORT_DESCRIPTOR);
  ASSERT_TRUE(f.good()) << HSS_FF_REPORT_DESCRIPTOR;
  std::stringstream ss;
  ss << f.rdbuf();
  std::vector<uint8_t> bytes;
  std::string error;
  ASSERT_TRUE(ParseHexBytes(ss.str(), bytes, error)) << error;
  EXPECT_EQ(bytes.front(), 0x06);
  EXPECT_EQ(bytes.back(), 0xC0);
  std::map<std::pair<char, int>, size_t> sizes;
  ASSERT_TRUE(ReportSizes(bytes, sizes, error)) << error;
  EXPECT_EQ(sizes.size(), 3u);
  EXPECT_EQ((sizes[{ 'I', hssff::InputReportId }]), hssff::InputReportSize);
  EXPECT_EQ((sizes[{ 'O', hssff::ForceReportId }]), hssff::ForceReportSize);
  EXPECT_EQ((sizes[{ 'O', hssff::EnableReportId }]), hssff::EnableReportSize);
}

TEST(ReportDescriptor, BadHexAndTruncatedItemsAreErrors)
{
  std::vector<uint8_t> bytes;
  std::string error;
  EXPECT_FALSE(ParseHexBytes("05 01 xz", bytes, error));
  EXPECT_NE(error.find("'xz'"), std::string::npos) << error;
  EXPECT_FALSE(ParseHexBytes("105", bytes, error));
  std::map<std::pair<char, int>, size_t> sizes;
  EXPECT_FALSE(ReportSizes({ 0x05, 0x01, 0x27, 0xFF }, sizes, error));
  EXPECT_NE(error.find("truncated"), std::string::npos) << error;
}
