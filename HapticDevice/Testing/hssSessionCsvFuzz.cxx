// Fuzz test of the session CSV reader (ParseSessionCsv, the files
// SessionRecorder writes and ReplayDevice reads) on mutants of recorded
// sessions. Oracles: a rejected text says why; an accepted one has one
// sample per data line (counted here), every value of every line equal to
// the number the line's text reads as (strtod here; the buttons an exact
// integer of 32 bits, not a truncated double), t strictly increasing, and
// the samples written again by SessionRecorder read back the same.
#include "hssFuzz.h"
#include "hssSessionRecorder.h"

#include <cmath>

using namespace hss::haptic;

namespace
{
/// The data lines of a session text (not blank, not the header), CR stripped.
std::vector<std::string> DataLines(const std::string& text)
{
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  bool header = false;
  while (std::getline(in, line))
  {
    if (!line.empty() && line.back() == '\r')
      line.pop_back();
    if (line.empty())
      continue;
    if (header)
      lines.push_back(line);
    header = true;
  }
  return lines;
}

std::vector<double> Fields(const SessionSample& s)
{
  const DevicePose& p = s.Pose;
  return { s.T, p.Position[0], p.Position[1], p.Position[2], p.Orientation[0], p.Orientation[1],
    p.Orientation[2], p.Orientation[3], p.Velocity[0], p.Velocity[1], p.Velocity[2],
    static_cast<double>(p.Buttons), s.Force[0], s.Force[1], s.Force[2] };
}

void CheckLine(size_t i, const std::string& line, const SessionSample& s)
{
  const std::vector<double> got = Fields(s);
  std::istringstream cells(line);
  std::string cell;
  for (size_t k = 0; k < got.size(); ++k)
  {
    if (!std::getline(cells, cell, ','))
    {
      hss::fuzz::Fail(
        "sample " + std::to_string(i) + " from a line of " + std::to_string(k) + " values");
      return;
    }
    const double want = std::strtod(cell.c_str(), nullptr);
    if (!(got[k] == want) && !(std::isnan(want) && std::isnan(got[k])))
      hss::fuzz::Fail("sample " + std::to_string(i) + " value " + std::to_string(k + 1) + " is " +
        std::to_string(got[k]) + ", its text '" + cell + "'");
  }
}

bool Target(const std::string& text)
{
  std::vector<SessionSample> out;
  std::string error;
  if (!ParseSessionCsv(text, out, error))
  {
    if (error.empty())
      hss::fuzz::Fail("rejected without an error");
    return false;
  }
  const std::vector<std::string> lines = DataLines(text);
  if (out.size() != lines.size())
  {
    hss::fuzz::Fail(
      std::to_string(out.size()) + " samples from " + std::to_string(lines.size()) + " data lines");
    return true;
  }
  SessionRecorder rec(out.size());
  for (size_t i = 0; i < out.size(); ++i)
  {
    CheckLine(i, lines[i], out[i]);
    if (i && !(out[i].T > out[i - 1].T))
      hss::fuzz::Fail("sample " + std::to_string(i) + ": t does not increase");
    rec.Record(out[i]);
  }
  std::vector<SessionSample> again;
  if (!ParseSessionCsv(rec.ToCsv(), again, error) || again.size() != out.size())
    hss::fuzz::Fail("the samples written again do not read back: " + error);
  else
    for (size_t i = 0; i < out.size(); ++i)
      if (Fields(again[i]) != Fields(out[i]))
        hss::fuzz::Fail("sample " + std::to_string(i) + " written again reads back different");
  return true;
}
} // namespace

int main(int argc, char** argv)
{
  const auto opt = hss::fuzz::ParseArgs(argc, argv);
  SessionRecorder rec;
  for (int i = 0; i < 4; ++i)
  {
    SessionSample s;
    s.T = 0.001 * i;
    s.Pose.Position[0] = 0.01 * i;
    s.Pose.Position[1] = -0.002;
    s.Pose.Position[2] = 1e-5 * i * i;
    s.Pose.Orientation[0] = 1;
    s.Pose.Velocity[0] = 10.0;
    s.Pose.Buttons = i == 2 ? 3u : 0u;
    s.Force[1] = 0.5 * i;
    rec.Record(s);
  }
  const std::string h = SessionCsvHeader;
  return hss::fuzz::Run("session-csv", opt,
    { rec.ToCsv(), h + "\r\n0,1,2,3,1,0,0,0,0,0,0,4294967295,-1,-2,-3\r\n\r\n",
      h + "\n-5,0,0,0,0.7071,0.7071,0,0,1e-3,2e-3,3e-3,1,1e2,0,0\n" },
    { h, ",", "\n", "\r\n", "0,", "1,", "-1,", "4294967296", "0.5", ",,", "1e-320", "0x1p-1074",
      "0x1.8p3" },
    Target);
}
