// A minimal JSON writer for the haptic CLI commands (no dependencies).
#ifndef hssHapticJson_h
#define hssHapticJson_h

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace hss::haptic::json
{
inline std::string Str(const std::string& s)
{
  std::string out = "\"";
  for (unsigned char c : s)
  {
    switch (c)
    {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (c < 0x20)
        {
          char buf[8];
          std::snprintf(buf, sizeof(buf), "\\u%04x", c);
          out += buf;
        }
        else
        {
          out += char(c);
        }
    }
  }
  return out + "\"";
}

/// A finite number in shortest round-trip form; null for NaN/inf.
inline std::string Num(double v)
{
  if (!std::isfinite(v))
  {
    return "null";
  }
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  // Prefer the short form when it reads back exactly.
  char shortBuf[32];
  for (int prec = 6; prec < 17; ++prec)
  {
    std::snprintf(shortBuf, sizeof(shortBuf), "%.*g", prec, v);
    if (std::strtod(shortBuf, nullptr) == v)
    {
      return shortBuf;
    }
  }
  return buf;
}

inline std::string Bool(bool b)
{
  return b ? "true" : "false";
}

inline std::string Array(const double* v, size_t n)
{
  std::string out = "[";
  for (size_t i = 0; i < n; ++i)
  {
    out += (i ? ", " : "") + Num(v[i]);
  }
  return out + "]";
}

inline std::string Array(const std::vector<double>& v)
{
  return Array(v.data(), v.size());
}

/// {"k": v, ...} from already encoded values, in order.
inline std::string Object(const std::vector<std::pair<std::string, std::string>>& kv)
{
  std::string out = "{";
  for (size_t i = 0; i < kv.size(); ++i)
  {
    out += (i ? ", " : "") + Str(kv[i].first) + ": " + kv[i].second;
  }
  return out + "}";
}
} // namespace hss::haptic::json

#endif
