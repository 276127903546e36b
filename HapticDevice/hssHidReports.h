// Pure parsers and encoders of the HID reports the drivers understand. They
// work on byte spans and touch nothing else, so they can be fuzzed.
#ifndef hssHidReports_h
#define hssHidReports_h

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace hss::haptic
{
enum class ReportResult
{
  Ok,
  Empty,     ///< zero bytes
  Short,     ///< fewer bytes than the report needs
  Long,      ///< more bytes than the report has (strict reports only)
  UnknownId, ///< a report id this parser does not know (not an error for 3Dconnexion)
  Malformed, ///< right size, impossible content
};
const char* ToString(ReportResult r);

// ---- 3Dconnexion SpaceMouse family ----------------------------------------
/// Decoded axes exactly as in the reports: x, y, z, rx, ry, rz (int16, about
/// +-350 full scale), and the button bit mask.
struct SpaceMouseState
{
  int16_t Axes[6] = { 0, 0, 0, 0, 0, 0 };
  uint32_t Buttons = 0;
};

/// Report 1: x,y,z (7 bytes) or, on newer models, all six axes (13 bytes);
/// report 2: rx,ry,rz (7 bytes); report 3: buttons (2..5 bytes). Updates only
/// the fields the report carries.
ReportResult ParseSpaceMouseReport(const uint8_t* data, size_t size, SpaceMouseState& state);

/// True for the vendor/product ids of the 3Dconnexion 6-DOF devices.
bool IsSpaceMouse(uint16_t vendorId, uint16_t productId);

// ---- The project's force-feedback protocol (PROTOCOL.md) -------------------
namespace hssff
{
constexpr uint16_t VendorId = 0x1209;  ///< pid.codes
constexpr uint16_t ProductId = 0x0001; ///< pid.codes test PID: research devices only
constexpr uint8_t InputReportId = 1;
constexpr uint8_t ForceReportId = 2;
constexpr uint8_t EnableReportId = 3;
constexpr size_t InputReportSize = 25;
constexpr size_t ForceReportSize = 9;
constexpr size_t EnableReportSize = 4;
constexpr double MaxPositionMetres = 2.0; ///< larger positions are malformed

enum StatusFlags : uint8_t
{
  ForceEnabled = 0x01,
  Fault = 0x02,
  EmergencyStop = 0x04,
  Calibrated = 0x08,
};

struct InputReport
{
  int32_t PositionUm[3] = { 0, 0, 0 };
  int16_t Quaternion[4] = { 32767, 0, 0, 0 }; ///< w, x, y, z in 1/32767
  uint16_t Buttons = 0;
  uint8_t Sequence = 0;
  uint8_t Status = 0;
};

/// Input report 1, exactly 25 bytes. Malformed: a zero quaternion or a
/// position beyond MaxPositionMetres.
ReportResult ParseInputReport(const uint8_t* data, size_t size, InputReport& out);
/// The inverse (for device firmware and tests); writes 25 bytes.
void EncodeInputReport(const InputReport& in, uint8_t out[InputReportSize]);

/// Output report 2: force in N (saturated to +-32.767 N, non-finite -> 0),
/// sequence number, flags (bit 0: the force is valid). Writes 9 bytes.
void EncodeForceReport(
  const double forceN[3], uint8_t sequence, bool valid, uint8_t out[ForceReportSize]);
/// Decodes an output report 2 (used by emulated devices).
ReportResult ParseForceReport(
  const uint8_t* data, size_t size, int16_t forceMilliNewton[3], uint8_t& sequence, uint8_t& flags);

/// Output report 3: enable (1) or disable (0) the force output, with the
/// device's own watchdog in ms (0: the device default, 50 ms). 4 bytes.
void EncodeEnableReport(bool enable, uint16_t watchdogMs, uint8_t out[EnableReportSize]);
} // namespace hssff

// ---- report descriptors -----------------------------------------------------
/// Parses text of hexadecimal bytes ("05 01 09 08 ..."), '#' comments to the
/// end of the line. False and an error naming the token on bad input.
bool ParseHexBytes(const std::string& text, std::vector<uint8_t>& bytes, std::string& error);

/// Size in bytes, report id included when ids are used, of every report a
/// descriptor declares: key (kind, id) with kind 'I' input, 'O' output, 'F'
/// feature. False on a truncated item or long items.
bool ReportSizes(const std::vector<uint8_t>& descriptor,
  std::map<std::pair<char, int>, size_t>& sizes, std::string& error);
} // namespace hss::haptic

#endif
