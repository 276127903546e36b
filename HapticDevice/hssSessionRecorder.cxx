#include "hssSessionRecorder.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace hss::haptic
{
const char* const SessionCsvHeader = "t,x,y,z,qw,qx,qy,qz,vx,vy,vz,buttons,fx,fy,fz";

void SessionRecorder::Record(const LoopState& s)
{
  SessionSample x;
  x.T = s.Time;
  x.Pose = s.Pose;
  for (int i = 0; i < 3; ++i)
  {
    x.Force[i] = s.DeviceForce[i];
  }
  this->Record(x);
}

std::string SessionRecorder::ToCsv() const
{
  std::ostringstream out;
  out.precision(17);
  out << SessionCsvHeader << "\n";
  for (const auto& s : this->Samples)
  {
    const DevicePose& p = s.Pose;
    out << s.T << ',' << p.Position[0] << ',' << p.Position[1] << ',' << p.Position[2] << ','
        << p.Orientation[0] << ',' << p.Orientation[1] << ',' << p.Orientation[2] << ','
        << p.Orientation[3] << ',' << p.Velocity[0] << ',' << p.Velocity[1] << ',' << p.Velocity[2]
        << ',' << p.Buttons << ',' << s.Force[0] << ',' << s.Force[1] << ',' << s.Force[2] << "\n";
  }
  return out.str();
}

bool SessionRecorder::Save(const std::string& path, std::string& error) const
{
  std::ofstream f(path, std::ios::binary);
  if (!f)
  {
    error = "session: cannot write '" + path + "'";
    return false;
  }
  f << this->ToCsv();
  if (!f)
  {
    error = "session: write to '" + path + "' failed";
    return false;
  }
  return true;
}

bool ParseSessionCsv(const std::string& text, std::vector<SessionSample>& out, std::string& error)
{
  out.clear();
  std::istringstream in(text);
  std::string line;
  int lineNo = 0;
  bool header = false;
  while (std::getline(in, line))
  {
    ++lineNo;
    if (!line.empty() && line.back() == '\r')
    {
      line.pop_back();
    }
    if (line.empty())
    {
      continue;
    }
    if (!header)
    {
      if (line != SessionCsvHeader)
      {
        error = "session line " + std::to_string(lineNo) + ": expected the header '" +
          SessionCsvHeader + "'";
        return false;
      }
      header = true;
      continue;
    }
    // 15 cells, each wholly a finite number; the buttons (12th) an integer
    // of 32 bits (a bit mask: 1.5 or 2^32 are no buttons).
    double v[15];
    const char* c = line.data();
    const char* const lineEnd = line.data() + line.size();
    for (int i = 0; i < 15; ++i)
    {
      const char* comma = std::find(c, lineEnd, ',');
      if (!ParseFiniteNumber(c, comma, v[i]) || (i < 14) != (comma != lineEnd))
      {
        error = "session line " + std::to_string(lineNo) + ": value " + std::to_string(i + 1) +
          " is missing or not a finite number (15 expected)";
        return false;
      }
      c = comma + (comma != lineEnd ? 1 : 0);
    }
    if (!(v[11] >= 0 && v[11] <= 4294967295.0 && v[11] == std::floor(v[11])))
    {
      error = "session line " + std::to_string(lineNo) +
        ": the buttons (value 12) are not an integer in 0..4294967295";
      return false;
    }
    if (!out.empty() && !(v[0] > out.back().T))
    {
      error = "session line " + std::to_string(lineNo) + ": t does not increase";
      return false;
    }
    SessionSample s;
    s.T = v[0];
    for (int i = 0; i < 3; ++i)
    {
      s.Pose.Position[i] = v[1 + i];
      s.Pose.Velocity[i] = v[8 + i];
      s.Force[i] = v[12 + i];
    }
    for (int i = 0; i < 4; ++i)
    {
      s.Pose.Orientation[i] = v[4 + i];
    }
    s.Pose.Buttons = uint32_t(v[11]);
    s.Pose.HasVelocity = 1;
    out.push_back(s);
  }
  if (out.empty())
  {
    error = header ? "session: no samples" : "session: empty input";
    return false;
  }
  return true;
}

bool ReplayDevice::Parse(const std::string& text, std::string& error)
{
  return ParseSessionCsv(text, this->Samples, error);
}

bool ReplayDevice::Load(const std::string& path, std::string& error)
{
  std::string text;
  if (!ReadTextFile(path, text, error))
  {
    error = "session: " + error;
    return false;
  }
  return this->Parse(text, error);
}

DeviceInfo ReplayDevice::Info() const
{
  DeviceInfo info;
  info.Driver = "replay";
  info.Path = "replay";
  info.Name = "recorded session";
  return info;
}

size_t ReplayDevice::Find(double t) const
{
  size_t lo = 0, hi = this->Samples.size();
  while (hi - lo > 1)
  {
    const size_t mid = (lo + hi) / 2;
    (this->Samples[mid].T <= t ? lo : hi) = mid;
  }
  return lo;
}

DeviceStatus ReplayDevice::Read(double t, DevicePose& pose)
{
  if (this->Samples.empty())
  {
    return DeviceStatus::Disconnected;
  }
  const size_t i = this->Find(t);
  const SessionSample& a = this->Samples[i];
  pose = a.Pose;
  if (t > a.T && i + 1 < this->Samples.size())
  {
    const SessionSample& b = this->Samples[i + 1];
    const double s = (t - a.T) / (b.T - a.T);
    for (int k = 0; k < 3; ++k)
    {
      pose.Position[k] = a.Pose.Position[k] + s * (b.Pose.Position[k] - a.Pose.Position[k]);
    }
  }
  return DeviceStatus::Ok;
}

void ReplayDevice::RecordedForce(double t, double f[3]) const
{
  f[0] = f[1] = f[2] = 0;
  if (!this->Samples.empty())
  {
    const SessionSample& a = this->Samples[this->Find(t)];
    f[0] = a.Force[0], f[1] = a.Force[1], f[2] = a.Force[2];
  }
}
} // namespace hss::haptic
