// Helpers shared by the haptic CLI commands (hss bench haptic, device-monitor,
// haptic-server): number options and error lines (their JSON goes through jsoncpp).
#ifndef hssHapticCli_h
#define hssHapticCli_h

#include "hssHapticDevice.h"

#include <cstdio>
#include <string>

namespace hss::haptic::cli
{
/// The whole of `text` as a finite number (hss::haptic::ParseFiniteNumber)
/// in [lo, hi]. False, and v unspecified, otherwise.
inline bool ParseNumber(const std::string& text, double lo, double hi, double& v)
{
  return ParseFiniteNumber(text, v) && v >= lo && v <= hi;
}

/// Prints "hss COMMAND: MSG" to stderr; returns the exit code 1.
inline int Fail(const char* command, const std::string& msg)
{
  std::fprintf(stderr, "hss %s: %s\n", command, msg.c_str());
  return 1;
}

/// For a leftover option (unknownOption, or an unexpected positional argument
/// when it is empty): prints the problem and "usage: USAGE"; returns the exit
/// code 2.
inline int UsageError(const char* command, const std::string& unknownOption, const char* usage)
{
  std::fprintf(stderr, "hss %s: %s\nusage: %s\n", command,
    unknownOption.empty() ? "unexpected argument" : unknownOption.c_str(), usage);
  return 2;
}
} // namespace hss::haptic::cli

#endif
