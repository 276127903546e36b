#include "hssTrainingMetrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <ostream>
#include <sstream>

namespace hss::app
{
void TrainingMetrics::Reset()
{
  this->Sum = MetricsSummary{};
  this->Sum.TumourIsTarget = this->Target;
  this->Trace.clear();
}

void TrainingMetrics::Add(const MetricsSample& s)
{
  this->Sum.TumourIsTarget = this->Target;
  const double f = std::sqrt(s.DeviceForce[0] * s.DeviceForce[0] +
    s.DeviceForce[1] * s.DeviceForce[1] + s.DeviceForce[2] * s.DeviceForce[2]);
  if (std::isfinite(f))
  {
    this->Sum.MaxDeviceForce = std::max(this->Sum.MaxDeviceForce, f);
  }
  if (std::isfinite(s.HealthyForce))
  {
    this->Sum.MaxHealthyForce = std::max(this->Sum.MaxHealthyForce, s.HealthyForce);
  }
  const bool over = s.HealthyForce > this->Limit;
  if (!this->Trace.empty())
  {
    const MetricsSample& p = this->Trace.back();
    const double dt = s.Time - p.Time;
    if (dt > 0)
    {
      double d2 = 0;
      for (int i = 0; i < 3; ++i)
      {
        const double d = s.ToolPosition[i] - p.ToolPosition[i];
        d2 += d * d;
      }
      if (std::isfinite(d2))
      {
        this->Sum.PathLength += std::sqrt(d2);
      }
      this->Sum.Duration += dt;
      // A state holds from its sample to the next one.
      if (p.HealthyForce > this->Limit)
      {
        this->Sum.TimeOverLimit += dt;
      }
      if (p.ToolInTumour)
      {
        this->Sum.TimeInTumour += dt;
      }
    }
    this->Sum.HealthyForceErrors += (over && !(p.HealthyForce > this->Limit)) ? 1 : 0;
    this->Sum.TumourEntries += (s.ToolInTumour && !p.ToolInTumour) ? 1 : 0;
  }
  else
  {
    this->Sum.HealthyForceErrors += over ? 1 : 0;
    this->Sum.TumourEntries += s.ToolInTumour ? 1 : 0;
  }
  ++this->Sum.Samples;
  this->Trace.push_back(s);
}

std::string TrainingMetrics::SummaryText() const
{
  const MetricsSummary& m = this->Sum;
  char buf[768];
  std::snprintf(buf, sizeof(buf),
    "time taken: %.2f s\n"
    "tool path length: %.1f mm\n"
    "errors: %d\n"
    "  force on healthy tissue above %.2f N: %d times, %.2f s in all (max %.2f N)\n"
    "  %s: %d times, %.2f s in all\n"
    "largest device force: %.2f N\n",
    m.Duration, 1000.0 * m.PathLength, m.Errors(), this->Limit, m.HealthyForceErrors,
    m.TimeOverLimit, m.MaxHealthyForce,
    m.TumourIsTarget ? "tumour touched (the task, not an error)" : "tool entered the tumour",
    m.TumourEntries, m.TimeInTumour, m.MaxDeviceForce);
  return buf;
}

void TrainingMetrics::WriteSummaryCSV(std::ostream& os) const
{
  const MetricsSummary& m = this->Sum;
  os << "metric,value\n";
  os << "duration_s," << m.Duration << "\n";
  os << "path_length_m," << m.PathLength << "\n";
  os << "errors," << m.Errors() << "\n";
  os << "healthy_force_limit_N," << this->Limit << "\n";
  os << "healthy_force_errors," << m.HealthyForceErrors << "\n";
  os << "time_over_limit_s," << m.TimeOverLimit << "\n";
  os << "max_healthy_force_N," << m.MaxHealthyForce << "\n";
  os << "tumour_entries," << m.TumourEntries << "\n";
  os << "time_in_tumour_s," << m.TimeInTumour << "\n";
  os << "max_device_force_N," << m.MaxDeviceForce << "\n";
  os << "samples," << m.Samples << "\n";
}

void TrainingMetrics::WriteTraceCSV(std::ostream& os) const
{
  os << "t,x,y,z,fx,fy,fz,healthy_force,in_tumour,contacts\n";
  for (const MetricsSample& s : this->Trace)
  {
    os << s.Time << "," << s.ToolPosition[0] << "," << s.ToolPosition[1] << "," << s.ToolPosition[2]
       << "," << s.DeviceForce[0] << "," << s.DeviceForce[1] << "," << s.DeviceForce[2] << ","
       << s.HealthyForce << "," << (s.ToolInTumour ? 1 : 0) << "," << s.Contacts << "\n";
  }
}

bool TrainingMetrics::Export(const std::string& path, std::string& error) const
{
  std::string trace = path;
  const std::string ext = ".csv";
  if (trace.size() > ext.size() && trace.compare(trace.size() - ext.size(), ext.size(), ext) == 0)
  {
    trace.resize(trace.size() - ext.size());
  }
  trace += ".trace.csv";
  std::ofstream s(path);
  std::ofstream t(trace);
  if (!s || !t)
  {
    error = "cannot write the metrics to '" + (s ? trace : path) + "'";
    return false;
  }
  this->WriteSummaryCSV(s);
  this->WriteTraceCSV(t);
  if (!s.good() || !t.good())
  {
    error = "writing the metrics to '" + path + "' failed";
    return false;
  }
  return true;
}
} // namespace hss::app
