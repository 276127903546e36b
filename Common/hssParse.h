// The text every HSS reader parses, in one place (VTK-free, no Qt): numbers
// (finite doubles, integers) and comma-separated lines. Used by the scene
// settings (Filters/Response), the INR header (Filters/Meshing), the haptic
// layer's trajectory and session files and the command-line tools.
#ifndef hssParse_h
#define hssParse_h

#include <string>
#include <vector>

namespace hss
{
/// The whole of [begin, end) as a finite decimal or hexadecimal
/// floating-point number (strtod's syntax, C locale digits), nothing before
/// or after it (no blank, no NUL). A value too small for a normal double
/// reads as the subnormal or zero it rounds to (what the writers print reads
/// back); one too large is not finite. False, and v unspecified, otherwise.
bool ParseFiniteNumber(const char* begin, const char* end, double& v);
inline bool ParseFiniteNumber(const std::string& text, double& v)
{
  return ParseFiniteNumber(text.data(), text.data() + text.size(), v);
}

/// The whole of `text` as a decimal integer (an optional sign, then digits;
/// no blank, no NUL) that fits a long long. False, and v unspecified, otherwise.
bool ParseInteger(const std::string& text, long long& v);

/// `s` without the blanks (space, tab, CR) at either end.
std::string TrimBlanks(const std::string& s);

/// One CSV line's fields, split at commas and trimmed of blanks (no
/// quoting); a trailing comma gives an empty last field.
std::vector<std::string> SplitCsvLine(const std::string& line);

/// Reads a whole file; false with "cannot open '<path>'" otherwise.
bool ReadTextFile(const std::string& path, std::string& text, std::string& error);
} // namespace hss

#endif
