#include "hssHidReports.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

namespace hss::haptic
{
const char* ToString(ReportResult r)
{
  switch (r)
  {
    case ReportResult::Ok:
      return "ok";
    case ReportResult::Empty:
      return "empty";
    case ReportResult::Short:
      return "short";
    case ReportResult::Long:
      return "long";
    case ReportResult::UnknownId:
      return "unknown-id";
    case ReportResult::Malformed:
      return "malformed";
  }
  return "unknown";
}

namespace
{
int16_t I16(const uint8_t* p)
{
  return int16_t(uint16_t(p[0]) | uint16_t(uint16_t(p[1]) << 8));
}
int32_t I32(const uint8_t* p)
{
  return int32_t(
    uint32_t(p[0]) | (uint32_t(p[1]) << 8) | (uint32_t(p[2]) << 16) | (uint32_t(p[3]) << 24));
}
void Put16(uint8_t* p, int16_t v)
{
  const uint16_t u = uint16_t(v);
  p[0] = uint8_t(u & 0xff);
  p[1] = uint8_t(u >> 8);
}
void Put32(uint8_t* p, int32_t v)
{
  const uint32_t u = uint32_t(v);
  for (int i = 0; i < 4; ++i)
  {
    p[i] = uint8_t((u >> (8 * i)) & 0xff);
  }
}

/// The framing checks shared by the fixed-size HSS-FF reports: present,
/// the expected id, exactly the expected length.
ReportResult CheckFixedReport(const uint8_t* d, size_t n, uint8_t id, size_t size)
{
  if (n == 0 || !d)
  {
    return ReportResult::Empty;
  }
  if (d[0] != id)
  {
    return ReportResult::UnknownId;
  }
  if (n < size)
  {
    return ReportResult::Short;
  }
  if (n > size)
  {
    return ReportResult::Long;
  }
  return ReportResult::Ok;
}
} // namespace

ReportResult ParseSpaceMouseReport(const uint8_t* d, size_t n, SpaceMouseState& s)
{
  if (n == 0 || !d)
  {
    return ReportResult::Empty;
  }
  switch (d[0])
  {
    case 1:
      if (n < 7)
      {
        return ReportResult::Short;
      }
      for (int i = 0; i < 3; ++i)
      {
        s.Axes[i] = I16(d + 1 + 2 * i);
      }
      if (n >= 13)
      {
        for (int i = 3; i < 6; ++i)
        {
          s.Axes[i] = I16(d + 1 + 2 * i);
        }
      }
      return ReportResult::Ok;
    case 2:
      if (n < 7)
      {
        return ReportResult::Short;
      }
      for (int i = 0; i < 3; ++i)
      {
        s.Axes[3 + i] = I16(d + 1 + 2 * i);
      }
      return ReportResult::Ok;
    case 3:
    {
      if (n < 2)
      {
        return ReportResult::Short;
      }
      uint32_t b = 0;
      for (size_t i = 1; i < n && i < 5; ++i)
      {
        b |= uint32_t(d[i]) << (8 * (i - 1));
      }
      s.Buttons = b;
      return ReportResult::Ok;
    }
    default:
      return ReportResult::UnknownId;
  }
}

bool IsSpaceMouse(uint16_t vid, uint16_t pid)
{
  if (vid == 0x256f)
  {
    return true; // 3Dconnexion's own vendor id: all of its devices are 6-DOF
  }
  if (vid != 0x046d)
  {
    return false; // Logitech: only the 3Dconnexion product ids
  }
  static const uint16_t ids[] = { 0xc603, 0xc605, 0xc606, 0xc621, 0xc623, 0xc625, 0xc626, 0xc627,
    0xc628, 0xc629, 0xc62b };
  for (uint16_t id : ids)
  {
    if (id == pid)
    {
      return true;
    }
  }
  return false;
}

namespace hssff
{
ReportResult ParseInputReport(const uint8_t* d, size_t n, InputReport& r)
{
  const ReportResult framing = CheckFixedReport(d, n, InputReportId, InputReportSize);
  if (framing != ReportResult::Ok)
  {
    return framing;
  }
  InputReport v;
  for (int i = 0; i < 3; ++i)
  {
    v.PositionUm[i] = I32(d + 1 + 4 * i);
    if (std::abs(double(v.PositionUm[i])) * 1e-6 > MaxPositionMetres)
    {
      return ReportResult::Malformed;
    }
  }
  bool nonZero = false;
  for (int i = 0; i < 4; ++i)
  {
    v.Quaternion[i] = I16(d + 13 + 2 * i);
    nonZero = nonZero || v.Quaternion[i] != 0;
  }
  if (!nonZero)
  {
    return ReportResult::Malformed;
  }
  v.Buttons = uint16_t(I16(d + 21));
  v.Sequence = d[23];
  v.Status = d[24];
  r = v;
  return ReportResult::Ok;
}

void EncodeInputReport(const InputReport& r, uint8_t out[InputReportSize])
{
  out[0] = InputReportId;
  for (int i = 0; i < 3; ++i)
  {
    Put32(out + 1 + 4 * i, r.PositionUm[i]);
  }
  for (int i = 0; i < 4; ++i)
  {
    Put16(out + 13 + 2 * i, r.Quaternion[i]);
  }
  Put16(out + 21, int16_t(r.Buttons));
  out[23] = r.Sequence;
  out[24] = r.Status;
}

void EncodeForceReport(const double f[3], uint8_t seq, bool valid, uint8_t out[ForceReportSize])
{
  out[0] = ForceReportId;
  bool finite = true;
  for (int i = 0; i < 3; ++i)
  {
    finite = finite && std::isfinite(f[i]);
  }
  for (int i = 0; i < 3; ++i)
  {
    double mn = finite ? std::round(f[i] * 1000.0) : 0.0;
    mn = mn > 32767.0 ? 32767.0 : (mn < -32767.0 ? -32767.0 : mn);
    Put16(out + 1 + 2 * i, int16_t(mn));
  }
  out[7] = seq;
  out[8] = (valid && finite) ? 0x01 : 0x00;
}

ReportResult ParseForceReport(
  const uint8_t* d, size_t n, int16_t mn[3], uint8_t& seq, uint8_t& flags)
{
  const ReportResult framing = CheckFixedReport(d, n, ForceReportId, ForceReportSize);
  if (framing != ReportResult::Ok)
  {
    return framing;
  }
  for (int i = 0; i < 3; ++i)
  {
    mn[i] = I16(d + 1 + 2 * i);
  }
  seq = d[7];
  flags = d[8];
  return ReportResult::Ok;
}

void EncodeEnableReport(bool enable, uint16_t watchdogMs, uint8_t out[EnableReportSize])
{
  out[0] = EnableReportId;
  out[1] = enable ? 1 : 0;
  out[2] = uint8_t(watchdogMs & 0xff);
  out[3] = uint8_t(watchdogMs >> 8);
}
} // namespace hssff

bool ParseHexBytes(const std::string& text, std::vector<uint8_t>& bytes, std::string& error)
{
  bytes.clear();
  std::istringstream in(text);
  std::string line;
  int lineNo = 0;
  while (std::getline(in, line))
  {
    ++lineNo;
    const size_t hash = line.find('#');
    if (hash != std::string::npos)
    {
      line.resize(hash);
    }
    std::istringstream words(line);
    std::string w;
    while (words >> w)
    {
      char* end = nullptr;
      const long v = std::strtol(w.c_str(), &end, 16);
      if (w.size() > 2 || !end || *end != '\0' || v < 0 || v > 255)
      {
        error = "line " + std::to_string(lineNo) + ": '" + w + "' is not a hexadecimal byte";
        return false;
      }
      bytes.push_back(uint8_t(v));
    }
  }
  return true;
}

bool ReportSizes(const std::vector<uint8_t>& desc, std::map<std::pair<char, int>, size_t>& sizes,
  std::string& error)
{
  std::map<std::pair<char, int>, size_t> bits;
  uint32_t reportSize = 0, reportCount = 0;
  int reportId = 0;
  bool usesIds = false;
  size_t i = 0;
  while (i < desc.size())
  {
    const uint8_t prefix = desc[i];
    if (prefix == 0xFE)
    {
      error = "long items are not supported (offset " + std::to_string(i) + ")";
      return false;
    }
    const size_t len = (prefix & 3) == 3 ? 4 : (prefix & 3);
    if (i + 1 + len > desc.size())
    {
      error = "item at offset " + std::to_string(i) + " is truncated";
      return false;
    }
    uint32_t value = 0;
    for (size_t k = 0; k < len; ++k)
    {
      value |= uint32_t(desc[i + 1 + k]) << (8 * k);
    }
    const int type = (prefix >> 2) & 3;
    const int tag = prefix >> 4;
    if (type == 1) // global
    {
      if (tag == 7)
      {
        reportSize = value;
      }
      else if (tag == 9)
      {
        reportCount = value;
      }
      else if (tag == 8)
      {
        reportId = int(value);
        usesIds = true;
      }
    }
    else if (type == 0) // main
    {
      char kind = 0;
      if (tag == 8)
      {
        kind = 'I';
      }
      else if (tag == 9)
      {
        kind = 'O';
      }
      else if (tag == 11)
      {
        kind = 'F';
      }
      if (kind)
      {
        bits[{ kind, reportId }] += size_t(reportSize) * reportCount;
      }
    }
    i += 1 + len;
  }
  sizes.clear();
  for (const auto& kv : bits)
  {
    sizes[kv.first] = (kv.second + 7) / 8 + (usesIds ? 1 : 0);
  }
  return true;
}
} // namespace hss::haptic
