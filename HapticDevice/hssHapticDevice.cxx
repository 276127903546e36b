#include "hssHapticDevice.h"

#include <cmath>
#include <sstream>

namespace hss::haptic
{
const char* ToString(DeviceStatus s)
{
  switch (s)
  {
    case DeviceStatus::Ok:
      return "ok";
    case DeviceStatus::Disconnected:
      return "disconnected";
    case DeviceStatus::Error:
      return "error";
    case DeviceStatus::Stalled:
      return "stalled";
  }
  return "unknown";
}

bool Trajectory::Parse(const std::string& text, std::string& error)
{
  std::vector<Row> rows;
  std::istringstream in(text);
  std::string line;
  int lineNo = 0;
  bool header = false;
  while (std::getline(in, line))
  {
    ++lineNo;
    const std::string t = hss::TrimBlanks(line);
    if (t.empty() || t[0] == '#')
    {
      continue;
    }
    const auto cells = hss::SplitCsvLine(t);
    if (!header)
    {
      if (cells.size() != 4 || cells[0] != "t" || cells[1] != "x" || cells[2] != "y" ||
        cells[3] != "z")
      {
        error = "trajectory line " + std::to_string(lineNo) +
          ": expected the header 't,x,y,z', got '" + t + "'";
        return false;
      }
      header = true;
      continue;
    }
    if (cells.size() != 4)
    {
      error = "trajectory line " + std::to_string(lineNo) + ": expected 4 values (t,x,y,z), got " +
        std::to_string(cells.size());
      return false;
    }
    double v[4];
    for (int i = 0; i < 4; ++i)
    {
      if (!ParseFiniteNumber(cells[i], v[i]))
      {
        error = "trajectory line " + std::to_string(lineNo) + ": '" + cells[i] +
          "' is not a finite number";
        return false;
      }
    }
    if (!rows.empty() && !(v[0] > rows.back().T))
    {
      std::ostringstream msg;
      msg << "trajectory line " << lineNo << ": t=" << v[0]
          << " does not increase (previous t=" << rows.back().T << ")";
      error = msg.str();
      return false;
    }
    rows.push_back({ v[0], v[1], v[2], v[3] });
  }
  if (!header)
  {
    error = "trajectory: empty input, expected the header 't,x,y,z'";
    return false;
  }
  if (rows.empty())
  {
    error = "trajectory: no rows after the header";
    return false;
  }
  this->Data = std::move(rows);
  return true;
}

bool Trajectory::Load(const std::string& path, std::string& error)
{
  std::string text;
  if (!ReadTextFile(path, text, error))
  {
    error = "trajectory: " + error;
    return false;
  }
  if (!this->Parse(text, error))
  {
    error = path + ": " + error;
    return false;
  }
  return true;
}

void Trajectory::Evaluate(double t, double p[3], double v[3]) const
{
  v[0] = v[1] = v[2] = 0.0;
  if (this->Data.empty())
  {
    p[0] = p[1] = p[2] = 0.0;
    return;
  }
  const auto& d = this->Data;
  if (t <= d.front().T || d.size() == 1)
  {
    p[0] = d.front().X, p[1] = d.front().Y, p[2] = d.front().Z;
    return;
  }
  if (t >= d.back().T)
  {
    p[0] = d.back().X, p[1] = d.back().Y, p[2] = d.back().Z;
    return;
  }
  // Binary search for the segment [i, i+1] holding t.
  size_t lo = 0, hi = d.size() - 1;
  while (hi - lo > 1)
  {
    const size_t mid = (lo + hi) / 2;
    (d[mid].T <= t ? lo : hi) = mid;
  }
  const Row& a = d[lo];
  const Row& b = d[hi];
  const double dt = b.T - a.T;
  const double s = (t - a.T) / dt;
  p[0] = a.X + s * (b.X - a.X);
  p[1] = a.Y + s * (b.Y - a.Y);
  p[2] = a.Z + s * (b.Z - a.Z);
  v[0] = (b.X - a.X) / dt;
  v[1] = (b.Y - a.Y) / dt;
  v[2] = (b.Z - a.Z) / dt;
}

VirtualDevice::VirtualDevice()
  : VirtualDevice(DeviceLimits{})
{
}

VirtualDevice::VirtualDevice(const DeviceLimits& limits, bool forceOutput)
  : ForceOutput(forceOutput)
{
  this->DefaultLimits = limits;
  this->Force.Write(Force3{ { 0, 0, 0 } });
}

DeviceInfo VirtualDevice::Info() const
{
  DeviceInfo info;
  info.Driver = "virtual";
  info.Path = "virtual";
  info.Name = this->HasTrajectory ? "virtual device (trajectory)" : "virtual device";
  info.ForceOutput = this->ForceOutput;
  return info;
}

DeviceStatus VirtualDevice::Read(double t, DevicePose& pose)
{
  if (!this->Connected.load(std::memory_order_relaxed))
  {
    return DeviceStatus::Disconnected;
  }
  pose = this->Pose.Read();
  if (this->HasTrajectory)
  {
    this->Path.Evaluate(t, pose.Position, pose.Velocity);
    pose.HasVelocity = 1;
  }
  return DeviceStatus::Ok;
}

bool VirtualDevice::WriteForce(const double f[3])
{
  if (!this->Connected.load(std::memory_order_relaxed))
  {
    return false;
  }
  this->Force.Write(Force3{ { f[0], f[1], f[2] } });
  this->Writes.fetch_add(1, std::memory_order_relaxed);
  return true;
}

void VirtualDevice::Reconnect()
{
  this->Attempts.fetch_add(1);
  if (this->ReconnectSucceeds.load())
  {
    this->Connected.store(true);
  }
}

std::string VirtualDevice::LastError() const
{
  return this->Connected.load() ? std::string() : std::string("virtual device unplugged");
}

void VirtualDevice::SetPose(const DevicePose& pose)
{
  this->Pose.Write(pose);
}

void VirtualDevice::SetTrajectory(const Trajectory& trajectory)
{
  this->Path = trajectory;
  this->HasTrajectory = true;
}

void VirtualDevice::SetConnected(bool connected)
{
  this->Connected.store(connected);
}

void VirtualDevice::LastForce(double f[3]) const
{
  const Force3 v = this->Force.Read();
  f[0] = v.F[0], f[1] = v.F[1], f[2] = v.F[2];
}
} // namespace hss::haptic
