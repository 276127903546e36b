#include "hssINRHeader.h"

#include "hssParse.h"

#include "vtkType.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <sstream>

namespace hss::meshing
{
namespace
{
constexpr const char kMagic[] = "#INRIMAGE-4#{";
constexpr std::size_t kMagicSize = sizeof(kMagic) - 1;
constexpr std::size_t kMaxHeaderBytes = std::size_t(INRMaxHeaderBlocks) * INRBlockSize;

std::string Trim(const std::string& s)
{
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b])))
  {
    ++b;
  }
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1])))
  {
    --e;
  }
  return s.substr(b, e - b);
}

/// The KEY=VALUE lines between the magic and the end marker into `h`.
bool ParseFields(const std::string& body, INRHeader& h, std::string& err)
{
  std::string type, pixsize, cpu;
  bool have[3] = { false, false, false };
  std::istringstream lines(body);
  std::string line;
  while (std::getline(lines, line))
  {
    line = Trim(line);
    if (line.empty() || line[0] == '#')
    {
      continue;
    }
    const size_t eq = line.find('=');
    if (eq == std::string::npos)
    {
      err = "malformed header line \"" + line + "\" (expected KEY=VALUE)";
      return false;
    }
    const std::string key = Trim(line.substr(0, eq));
    const std::string value = Trim(line.substr(eq + 1));
    long long iv = 0;
    double dv = 0.0;
    const char* dimKeys[3] = { "XDIM", "YDIM", "ZDIM" };
    const char* voxKeys[3] = { "VX", "VY", "VZ" };
    bool handled = false;
    for (int a = 0; a < 3; ++a)
    {
      if (key == dimKeys[a])
      {
        if (!hss::ParseInteger(value, iv) || iv <= 0 || iv > (1 << 20))
        {
          err = "malformed header: " + key + "=" + value + " is not a positive voxel count";
          return false;
        }
        h.Dims[a] = static_cast<int>(iv);
        have[a] = true;
        handled = true;
      }
      else if (key == voxKeys[a])
      {
        if (!hss::ParseFiniteNumber(value, dv) || dv <= 0.0)
        {
          err = "malformed header: " + key + "=" + value + " is not a positive voxel size";
          return false;
        }
        h.Spacing[a] = dv;
        handled = true;
      }
    }
    if (handled)
    {
      continue;
    }
    if (key == "VDIM")
    {
      if (!hss::ParseInteger(value, iv) || iv <= 0 || iv > 1024)
      {
        err = "malformed header: VDIM=" + value + " is not a positive component count";
        return false;
      }
      h.Components = static_cast<int>(iv);
    }
    else if (key == "TYPE")
    {
      type = value;
    }
    else if (key == "PIXSIZE")
    {
      pixsize = value;
    }
    else if (key == "CPU")
    {
      cpu = value;
    }
    // Other keys (SCALE, origin offsets, comments) do not change the voxels.
  }
  for (int a = 0; a < 3; ++a)
  {
    if (!have[a])
    {
      err = std::string("malformed header: ") + "XYZ"[a] + "DIM is missing";
      return false;
    }
  }
  if (type.empty())
  {
    err = "malformed header: TYPE is missing";
    return false;
  }
  // PIXSIZE is "N bits"; float images may omit it (then 32 bits).
  long long bits = 0;
  if (pixsize.empty())
  {
    if (type != "float")
    {
      err = "malformed header: PIXSIZE is missing";
      return false;
    }
    bits = 32;
  }
  else
  {
    const size_t sp = pixsize.find(' ');
    if (!hss::ParseInteger(Trim(pixsize.substr(0, sp)), bits) ||
      (sp != std::string::npos && Trim(pixsize.substr(sp)) != "bits"))
    {
      err = "malformed header: PIXSIZE=" + pixsize + " (expected e.g. \"8 bits\")";
      return false;
    }
  }
  struct TypeEntry
  {
    const char* Type;
    long long Bits;
    int VtkType;
  };
  static const TypeEntry types[] = { { "unsigned fixed", 8, VTK_UNSIGNED_CHAR },
    { "unsigned fixed", 16, VTK_UNSIGNED_SHORT }, { "unsigned fixed", 32, VTK_UNSIGNED_INT },
    { "unsigned fixed", 64, VTK_UNSIGNED_LONG_LONG }, { "signed fixed", 8, VTK_SIGNED_CHAR },
    { "signed fixed", 16, VTK_SHORT }, { "signed fixed", 32, VTK_INT },
    { "signed fixed", 64, VTK_LONG_LONG }, { "float", 32, VTK_FLOAT },
    { "float", 64, VTK_DOUBLE } };
  bool knownType = false;
  h.ScalarType = VTK_VOID;
  for (const TypeEntry& t : types)
  {
    knownType = knownType || type == t.Type;
    h.ScalarType = type == t.Type && bits == t.Bits ? t.VtkType : h.ScalarType;
  }
  if (!knownType)
  {
    err = "malformed header: unknown TYPE=" + type +
      " (expected \"unsigned fixed\", \"signed fixed\" or \"float\")";
    return false;
  }
  if (h.ScalarType == VTK_VOID)
  {
    err = "malformed header: PIXSIZE=" + pixsize + " is not supported for TYPE=" + type;
    return false;
  }
  h.BytesPerValue = static_cast<int>(bits / 8);
  if (cpu.empty() || cpu == "decm" || cpu == "pc" || cpu == "alpha")
  {
    h.BigEndian = false;
  }
  else if (cpu == "sun" || cpu == "sgi")
  {
    h.BigEndian = true;
  }
  else
  {
    err = "malformed header: unknown CPU=" + cpu + " (expected decm, pc, alpha, sun or sgi)";
    return false;
  }
  // XDIM * YDIM * ZDIM * VDIM * bytes, each product checked: the factors are
  // up to 2^20, 2^20, 2^20, 2^10 and 8, whose product does not fit in 64 bits.
  const std::uint64_t factors[5] = { static_cast<std::uint64_t>(h.Dims[0]),
    static_cast<std::uint64_t>(h.Dims[1]), static_cast<std::uint64_t>(h.Dims[2]),
    static_cast<std::uint64_t>(h.Components), static_cast<std::uint64_t>(h.BytesPerValue) };
  std::uint64_t bytes = 1;
  bool tooLarge = false;
  for (const std::uint64_t f : factors)
  {
    if (f != 0 && bytes > INRMaxVoxelBytes / f)
    {
      tooLarge = true;
      break;
    }
    bytes *= f;
  }
  if (tooLarge || bytes > INRMaxVoxelBytes)
  {
    err = "malformed header: XDIM=" + std::to_string(h.Dims[0]) +
      " YDIM=" + std::to_string(h.Dims[1]) + " ZDIM=" + std::to_string(h.Dims[2]) +
      " VDIM=" + std::to_string(h.Components) + " of " + std::to_string(h.BytesPerValue) +
      "-byte values is more than the reader's limit of " + std::to_string(INRMaxVoxelBytes) +
      " bytes (64 GiB) of voxels";
    return false;
  }
  h.VoxelBytes = bytes;
  return true;
}
} // namespace

bool HasINRMagic(const char* data, std::size_t size)
{
  return data && size >= kMagicSize && std::memcmp(data, kMagic, kMagicSize) == 0;
}

std::size_t INRHeaderEnd(const char* data, std::size_t size)
{
  if (!data)
  {
    return 0;
  }
  const std::size_t n = std::min(size, kMaxHeaderBytes);
  static const char marker[] = "##}";
  const char* at = std::search(data, data + n, marker, marker + 3);
  if (at == data + n)
  {
    return 0;
  }
  const std::size_t last = static_cast<std::size_t>(at - data) + 2; // the marker's last byte
  return (last / INRBlockSize + 1) * INRBlockSize;
}

bool ParseINRHeader(const char* data, std::size_t size, INRHeader& h, std::string& err)
{
  if (!HasINRMagic(data, size))
  {
    err = "not an INRIA image: the file does not start with \"#INRIMAGE-4#{\"";
    return false;
  }
  const std::size_t end = INRHeaderEnd(data, size);
  if (end == 0 || end > size)
  {
    const std::size_t whole = size - size % INRBlockSize;
    if (end == 0 && whole >= kMaxHeaderBytes)
    {
      err = "malformed header: no \"##}\" end marker in the first " +
        std::to_string(kMaxHeaderBytes) + " bytes";
    }
    else
    {
      err = "truncated header: " + std::to_string(std::min(size, kMaxHeaderBytes)) +
        " bytes, no \"##}\" end marker within a whole 256-byte block";
    }
    return false;
  }
  h = INRHeader();
  h.HeaderSize = static_cast<int>(end);
  const std::size_t marker =
    static_cast<std::size_t>(std::search(data, data + end, "##}", "##}" + 3) - data);
  if (ParseFields(std::string(data + kMagicSize, marker - kMagicSize), h, err))
  {
    return true;
  }
  // The message quotes the header: its control and non-ASCII bytes as \xNN
  // (a NUL would end the message).
  std::string printable;
  for (const char c : err)
  {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f)
    {
      printable += c;
    }
    else
    {
      static const char hex[] = "0123456789abcdef";
      printable += std::string("\\x") + hex[u >> 4] + hex[u & 15];
    }
  }
  err = printable;
  return false;
}
} // namespace hss::meshing
