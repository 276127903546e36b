// Fuzz test of the binary HID report parsers (hssHidReports.h,
// hssWoodenHaptics.h): every parser sees every mutant of valid reports of
// each kind. Oracles, computed from the bytes by this test: the result code
// from the report's documented length, id and limits; on Ok the decoded
// fields equal the bytes read as little-endian integers and the encoders
// give the input back; on any other result the output is untouched.
#include "hssFuzz.h"
#include "hssHidReports.h"
#include "hssWoodenHaptics.h"

#include <cstring>

using namespace hss::haptic;

namespace
{
/// Bytes p[0], p[1] as a little-endian int16 (memcpy on a little-endian host).
int16_t Le16(const uint8_t* p)
{
  int16_t v;
  std::memcpy(&v, p, 2);
  return v;
}

int32_t Le32(const uint8_t* p)
{
  int32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

std::string Bytes(const uint8_t* p, size_t n)
{
  return std::string(reinterpret_cast<const char*>(p), n);
}

const char* Name(ReportResult r)
{
  return ToString(r);
}

void Expect(const char* parser, ReportResult got, ReportResult want)
{
  if (got != want)
    hss::fuzz::Fail(std::string(parser) + " returned " + Name(got) + ", expected " + Name(want));
}

/// The result a strict fixed-size report must give (HSS-FF: id first).
ReportResult FixedExpected(const uint8_t* d, size_t n, int id, size_t size)
{
  if (n == 0)
    return ReportResult::Empty;
  if (id >= 0 && d[0] != id)
    return ReportResult::UnknownId;
  return n < size ? ReportResult::Short : n > size ? ReportResult::Long : ReportResult::Ok;
}

bool SpaceMouse(const uint8_t* d, size_t n)
{
  SpaceMouseState s;
  for (int i = 0; i < 6; ++i)
    s.Axes[i] = int16_t(1000 + i);
  s.Buttons = 0xdeadbeef;
  const SpaceMouseState before = s;
  const ReportResult r = ParseSpaceMouseReport(n ? d : nullptr, n, s);
  ReportResult want = ReportResult::UnknownId;
  int16_t axes[6];
  std::memcpy(axes, before.Axes, sizeof(axes));
  uint32_t buttons = before.Buttons;
  if (n == 0)
    want = ReportResult::Empty;
  else if (d[0] == 1 || d[0] == 2)
  {
    want = n < 7 ? ReportResult::Short : ReportResult::Ok;
    if (want == ReportResult::Ok)
    {
      const int first = d[0] == 1 ? 0 : 3;
      const int count = d[0] == 1 && n >= 13 ? 6 : 3;
      for (int i = 0; i < count; ++i)
        axes[first + i] = Le16(d + 1 + 2 * i);
    }
  }
  else if (d[0] == 3)
  {
    want = n < 2 ? ReportResult::Short : ReportResult::Ok;
    if (want == ReportResult::Ok)
    {
      uint8_t b[4] = { 0, 0, 0, 0 };
      std::memcpy(b, d + 1, std::min<size_t>(n - 1, 4));
      std::memcpy(&buttons, b, 4);
    }
  }
  Expect("ParseSpaceMouseReport", r, want);
  if (std::memcmp(axes, s.Axes, sizeof(axes)) != 0 || buttons != s.Buttons)
    hss::fuzz::Fail("ParseSpaceMouseReport: the state is not the report's fields");
  return r == ReportResult::Ok;
}

bool HssffInput(const uint8_t* d, size_t n)
{
  hssff::InputReport out;
  out.Sequence = 77;
  const ReportResult r = hssff::ParseInputReport(n ? d : nullptr, n, out);
  ReportResult want = FixedExpected(d, n, hssff::InputReportId, hssff::InputReportSize);
  if (want == ReportResult::Ok)
  {
    bool zero = true;
    for (int i = 0; i < 4; ++i)
      zero = zero && Le16(d + 13 + 2 * i) == 0;
    for (int i = 0; i < 3; ++i)
    {
      // 2 m = 2,000,000 um (PROTOCOL.md); INT32_MIN has no positive twin.
      const int64_t um = Le32(d + 1 + 4 * i);
      zero = zero || um > 2000000 || um < -2000000;
    }
    want = zero ? ReportResult::Malformed : ReportResult::Ok;
  }
  Expect("hssff::ParseInputReport", r, want);
  if (r == ReportResult::Ok)
  {
    uint8_t again[hssff::InputReportSize];
    hssff::EncodeInputReport(out, again);
    if (Bytes(again, sizeof(again)) != Bytes(d, n))
      hss::fuzz::Fail("hssff input report: no round trip");
  }
  else if (out.Sequence != 77 || out.Quaternion[0] != 32767)
    hss::fuzz::Fail("hssff::ParseInputReport changed its output on " + std::string(Name(r)));
  return r == ReportResult::Ok;
}

bool HssffForce(const uint8_t* d, size_t n)
{
  int16_t mn[3] = { 5, 6, 7 };
  uint8_t seq = 9, flags = 9;
  const ReportResult r = hssff::ParseForceReport(n ? d : nullptr, n, mn, seq, flags);
  Expect("hssff::ParseForceReport", r,
    FixedExpected(d, n, hssff::ForceReportId, hssff::ForceReportSize));
  if (r != ReportResult::Ok)
  {
    if (mn[0] != 5 || mn[1] != 6 || mn[2] != 7 || seq != 9 || flags != 9)
      hss::fuzz::Fail("hssff::ParseForceReport changed its output on " + std::string(Name(r)));
    return false;
  }
  bool saturated = false;
  double f[3];
  for (int i = 0; i < 3; ++i)
  {
    if (mn[i] != Le16(d + 1 + 2 * i))
      hss::fuzz::Fail("hssff force report: force " + std::to_string(i) + " is not its bytes");
    saturated = saturated || mn[i] == -32768; // the encoder stops at -32.767 N
    f[i] = mn[i] / 1000.0;
  }
  uint8_t again[hssff::ForceReportSize];
  hssff::EncodeForceReport(f, seq, (flags & 1) != 0, again);
  if (seq != d[7] || flags != d[8] || (!saturated && Bytes(again, 8) != Bytes(d, 8)) ||
    again[8] != (flags & 1))
    hss::fuzz::Fail("hssff force report: no round trip");
  return true;
}

bool WoodenInput(const uint8_t* d, size_t n)
{
  woodenhaptics::InputReport out;
  out.Counter = 4242;
  const ReportResult r = woodenhaptics::ParseInputReport(n ? d : nullptr, n, out);
  Expect(
    "woodenhaptics::ParseInputReport", r, FixedExpected(d, n, -1, woodenhaptics::InputReportSize));
  if (r != ReportResult::Ok)
  {
    if (out.Counter != 4242)
      hss::fuzz::Fail("woodenhaptics::ParseInputReport changed its output");
    return false;
  }
  for (int i = 0; i < 3; ++i)
    if (out.Counts[i] != Le16(d + 2 * i))
      hss::fuzz::Fail("woodenhaptics input report: count " + std::to_string(i));
  uint8_t again[woodenhaptics::InputReportSize];
  woodenhaptics::EncodeInputReport(out, again);
  if (Bytes(again, sizeof(again)) != Bytes(d, n))
    hss::fuzz::Fail("woodenhaptics input report: no round trip");
  return true;
}

bool WoodenOutput(const uint8_t* d, size_t n)
{
  int16_t ma[3] = { 1, 2, 3 };
  const ReportResult r = woodenhaptics::ParseOutputReport(n ? d : nullptr, n, ma);
  Expect("woodenhaptics::ParseOutputReport", r,
    FixedExpected(d, n, -1, woodenhaptics::OutputReportSize));
  if (r != ReportResult::Ok)
  {
    if (ma[0] != 1 || ma[1] != 2 || ma[2] != 3)
      hss::fuzz::Fail("woodenhaptics::ParseOutputReport changed its output");
    return false;
  }
  uint8_t again[woodenhaptics::OutputReportSize];
  woodenhaptics::EncodeOutputReport(ma, again);
  if (Bytes(again, 6) != Bytes(d, 6)) // the last uint16 is ignored by the firmware
    hss::fuzz::Fail("woodenhaptics output report: no round trip");
  return true;
}

std::vector<std::string> Seeds()
{
  std::vector<std::string> s;
  hssff::InputReport in;
  in.PositionUm[0] = 12345;
  in.PositionUm[1] = -2000000;
  in.PositionUm[2] = 1999999;
  in.Quaternion[1] = -5;
  in.Buttons = 0x8001;
  in.Sequence = 200;
  in.Status = hssff::ForceEnabled | hssff::Calibrated;
  uint8_t b[32];
  hssff::EncodeInputReport(in, b);
  s.push_back(Bytes(b, hssff::InputReportSize));
  const double f[3] = { 1.5, -32.0, 0.001 };
  hssff::EncodeForceReport(f, 17, true, b);
  s.push_back(Bytes(b, hssff::ForceReportSize));
  hssff::EncodeEnableReport(true, 50, b);
  s.push_back(Bytes(b, hssff::EnableReportSize));
  const uint8_t sm1[7] = { 1, 0x10, 0x00, 0xF0, 0xFF, 0x5E, 0x01 };
  const uint8_t sm13[13] = { 1, 1, 0, 2, 0, 3, 0, 0xd4, 0xfe, 0xc8, 0, 0x9c, 0xff };
  const uint8_t sm2[7] = { 2, 0xA2, 0xFE, 0x01, 0x00, 0x00, 0x80 };
  const uint8_t sm3[3] = { 3, 0x03, 0x01 };
  s.push_back(Bytes(sm1, 7));
  s.push_back(Bytes(sm13, 13));
  s.push_back(Bytes(sm2, 7));
  s.push_back(Bytes(sm3, 3));
  woodenhaptics::InputReport w;
  w.Counts[0] = -1200;
  w.Counts[1] = 32767;
  w.Counts[2] = -32768;
  w.Counter = 65535;
  woodenhaptics::EncodeInputReport(w, b);
  s.push_back(Bytes(b, woodenhaptics::InputReportSize));
  const int16_t ma[3] = { 3000, -3000, 0 };
  woodenhaptics::EncodeOutputReport(ma, b);
  s.push_back(Bytes(b, woodenhaptics::OutputReportSize));
  return s;
}
} // namespace

int main(int argc, char** argv)
{
  const auto opt = hss::fuzz::ParseArgs(argc, argv);
  static_assert(sizeof(int16_t) == 2, "");
  const uint16_t probe = 1;
  if (*reinterpret_cast<const uint8_t*>(&probe) != 1)
  {
    std::fprintf(stderr, "the oracles read little-endian bytes with memcpy: big-endian host\n");
    return 2;
  }
  return hss::fuzz::Run("hid-reports", opt, Seeds(), { "\x01", "\x02", "\x03", "\x80", "\xff\xff" },
    [](const std::string& in)
    {
      // A copy of exactly the input's size, so ASan sees any read past it.
      std::vector<uint8_t> buf(in.begin(), in.end());
      const uint8_t* d = buf.data();
      const size_t n = buf.size();
      bool any = SpaceMouse(d, n);
      any = HssffInput(d, n) || any;
      any = HssffForce(d, n) || any;
      any = WoodenInput(d, n) || any;
      any = WoodenOutput(d, n) || any;
      return any;
    });
}
