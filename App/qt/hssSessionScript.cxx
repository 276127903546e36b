#include "hssSessionScript.h"

#include "hssParse.h"

#include <cmath>
#include <sstream>

namespace hss::app
{
namespace
{
const char* const kInstrumentColumns[] = { "t", "pitch", "yaw", "insertion", "roll", "jaw",
  "instrument" };
const char* const kDeviceColumns[] = { "t", "x", "y", "z", "qw", "qx", "qy", "qz", "jaw",
  "instrument" };

/// Printable, short form of a field for messages.
std::string Shown(const std::string& v)
{
  std::string s;
  for (char c : v.substr(0, 40))
    s += (c >= 32 && c < 127) ? c : '?';
  return "'" + s + (v.size() > 40 ? "...'" : "'");
}

bool KnownInstrument(const std::string& s)
{
  return s == "probe" || s == "scalpel" || s == "grasper";
}

/// The first line that is not blank or a comment, from `pos`; false at the end.
bool NextLine(const std::string& text, size_t& pos, std::string& line, int& number)
{
  while (pos <= text.size())
  {
    if (pos == text.size())
      return false;
    const size_t end = text.find('\n', pos);
    line = text.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
    pos = end == std::string::npos ? text.size() : end + 1;
    ++number;
    const std::string t = hss::TrimBlanks(line);
    if (!t.empty() && t[0] != '#')
    {
      line = t;
      return true;
    }
  }
  return false;
}
} // namespace

bool SessionScript::LooksLikeSession(const std::string& text)
{
  size_t pos = 0;
  int n = 0;
  std::string line;
  if (!NextLine(text, pos, line, n))
    return false;
  std::string h;
  for (const std::string& f : hss::SplitCsvLine(line))
    h += (h.empty() ? "" : ",") + f;
  return h == InstrumentHeader() || h == DeviceHeader();
}

bool SessionScript::Parse(const std::string& text, std::string& error)
{
  std::vector<Row> rows;
  size_t pos = 0;
  int number = 0;
  std::string line;
  if (!NextLine(text, pos, line, number))
  {
    error = std::string("empty session script: expected the header '") + InstrumentHeader() +
      "' or '" + DeviceHeader() + "'";
    return false;
  }
  std::string header;
  for (const std::string& f : hss::SplitCsvLine(line))
    header += (header.empty() ? "" : ",") + f;
  Kind kind;
  if (header == InstrumentHeader())
    kind = Kind::Instrument;
  else if (header == DeviceHeader())
    kind = Kind::Device;
  else
  {
    error = "line " + std::to_string(number) + ": bad header " + Shown(header) + ": expected '" +
      InstrumentHeader() + "' (the instrument's 4 DOF) or '" + DeviceHeader() +
      "' (the device's 6 DOF)";
    return false;
  }
  const char* const* columns = kind == Kind::Instrument ? kInstrumentColumns : kDeviceColumns;
  const size_t count = kind == Kind::Instrument ? 7 : 10;
  while (NextLine(text, pos, line, number))
  {
    const std::string at = "line " + std::to_string(number);
    const std::vector<std::string> f = hss::SplitCsvLine(line);
    if (f.size() != count)
    {
      error = at + ": expected " + std::to_string(count) + " fields (" + header + "), found " +
        std::to_string(f.size());
      return false;
    }
    Row r;
    for (size_t c = 0; c + 1 < count; ++c)
    {
      double v = 0;
      if (!hss::ParseFiniteNumber(f[c], v))
      {
        error = at + ", column '" + columns[c] + "': " + Shown(f[c]) + " is not a finite number";
        return false;
      }
      if (c == 0)
        r.T = v;
      else if (c == count - 2)
        r.Jaw = v;
      else
        r.V[c - 1] = v;
    }
    if (!(r.Jaw >= 0 && r.Jaw <= 1))
    {
      error = at + ", column 'jaw': " + f[count - 2] + " is outside [0, 1]";
      return false;
    }
    if (kind == Kind::Device)
    {
      const double q2 = r.V[3] * r.V[3] + r.V[4] * r.V[4] + r.V[5] * r.V[5] + r.V[6] * r.V[6];
      if (!(q2 > 1e-24) || !std::isfinite(q2))
      {
        error = at + ": the orientation qw,qx,qy,qz has zero (or no finite) length";
        return false;
      }
    }
    r.Instrument = f[count - 1];
    if (!KnownInstrument(r.Instrument))
    {
      error = at + ", column 'instrument': unknown instrument " + Shown(r.Instrument) +
        " (probe, scalpel or grasper)";
      return false;
    }
    if (r.T < 0)
    {
      error = at + ": time " + f[0] + " s is negative";
      return false;
    }
    if (!rows.empty() && !(r.T > rows.back().T))
    {
      std::ostringstream os;
      os.precision(17);
      os << at << ": time " << r.T << " s does not increase (the row before has " << rows.back().T
         << " s)";
      error = os.str();
      return false;
    }
    rows.push_back(r);
  }
  if (rows.empty())
  {
    error = "no rows after the header '" + header + "'";
    return false;
  }
  this->K = kind;
  this->Data = std::move(rows);
  return true;
}

bool SessionScript::Load(const std::string& path, std::string& error)
{
  std::string text;
  if (!hss::ReadTextFile(path, text, error))
  {
    error = "cannot open the session script " + path;
    return false;
  }
  return this->Parse(text, error);
}

SessionScript::Row SessionScript::Sample(double t) const
{
  if (this->Data.empty())
    return Row{};
  if (!(t > this->Data.front().T))
    return this->Data.front();
  if (!(t < this->Data.back().T))
    return this->Data.back();
  size_t lo = 0, hi = this->Data.size() - 1;
  while (hi - lo > 1)
  {
    const size_t mid = (lo + hi) / 2;
    (this->Data[mid].T <= t ? lo : hi) = mid;
  }
  const Row& a = this->Data[lo];
  const Row& b = this->Data[hi];
  const double s = (t - a.T) / (b.T - a.T);
  Row r = a;
  r.T = t;
  for (int k = 0; k < 7; ++k)
    r.V[k] = a.V[k] + s * (b.V[k] - a.V[k]);
  r.Jaw = a.Jaw + s * (b.Jaw - a.Jaw);
  if (this->K == Kind::Device)
  {
    // Each row's quaternion normalised, the shorter way round, normalised again.
    double qa[4], qb[4], na = 0, nb = 0;
    for (int k = 0; k < 4; ++k)
    {
      na += a.V[3 + k] * a.V[3 + k];
      nb += b.V[3 + k] * b.V[3 + k];
    }
    na = std::sqrt(na);
    nb = std::sqrt(nb);
    double dot = 0;
    for (int k = 0; k < 4; ++k)
    {
      qa[k] = a.V[3 + k] / na;
      qb[k] = b.V[3 + k] / nb;
      dot += qa[k] * qb[k];
    }
    double n2 = 0;
    for (int k = 0; k < 4; ++k)
    {
      r.V[3 + k] = qa[k] + s * ((dot < 0 ? -qb[k] : qb[k]) - qa[k]);
      n2 += r.V[3 + k] * r.V[3 + k];
    }
    const double n = std::sqrt(n2);
    for (int k = 0; k < 4; ++k)
      r.V[3 + k] = n > 0 ? r.V[3 + k] / n : (k == 0 ? 1.0 : 0.0);
  }
  return r;
}

namespace
{
void WriteRow(std::ostream& os, SessionScript::Kind k, const SessionScript::Row& r)
{
  const int n = k == SessionScript::Kind::Instrument ? 4 : 7;
  os << r.T;
  for (int i = 0; i < n; ++i)
    os << "," << r.V[i];
  os << "," << r.Jaw << "," << r.Instrument << "\n";
}
} // namespace

std::string SessionScript::Text() const
{
  std::ostringstream os;
  os.precision(17);
  os << (this->K == Kind::Instrument ? InstrumentHeader() : DeviceHeader()) << "\n";
  for (const Row& r : this->Data)
    WriteRow(os, this->K, r);
  return os.str();
}

bool SessionWriter::Open(const std::string& path, SessionScript::Kind kind, std::string& error)
{
  this->Close();
  this->File = std::fopen(path.c_str(), "w");
  if (!this->File)
  {
    error = "cannot write the session record " + path;
    return false;
  }
  this->K = kind;
  std::fprintf(this->File, "%s\n",
    kind == SessionScript::Kind::Instrument ? SessionScript::InstrumentHeader()
                                            : SessionScript::DeviceHeader());
  return true;
}

void SessionWriter::Write(const SessionScript::Row& r)
{
  if (!this->File)
    return;
  std::ostringstream os;
  os.precision(17);
  WriteRow(os, this->K, r);
  std::fputs(os.str().c_str(), this->File);
}

void SessionWriter::Close()
{
  if (this->File)
  {
    std::fclose(this->File);
    this->File = nullptr;
  }
}
} // namespace hss::app
