// Training metrics of a session: time taken, tool path length, errors (force
// on healthy tissue above a limit, the tool entering the tumour), the largest
// device force; a summary and CSV export. Plain C++, fed once per frame.
#ifndef hssTrainingMetrics_h
#define hssTrainingMetrics_h

#include <iosfwd>
#include <string>
#include <vector>

namespace hss::app
{
struct MetricsSample
{
  double Time = 0;                      ///< s since the session started
  double ToolPosition[3] = { 0, 0, 0 }; ///< m
  double DeviceForce[3] = { 0, 0, 0 };  ///< N, after the force filter
  double HealthyForce = 0;              ///< N, contact force on healthy tissue
  bool ToolInTumour = false;
  int Contacts = 0;
};

struct MetricsSummary
{
  double Duration = 0;        ///< s
  double PathLength = 0;      ///< m, summed tool displacement
  double MaxDeviceForce = 0;  ///< N
  double MaxHealthyForce = 0; ///< N
  int HealthyForceErrors = 0; ///< times the healthy-tissue force rose above the limit
  double TimeOverLimit = 0;   ///< s spent above it
  int TumourEntries = 0;      ///< times the tool entered the tumour
  double TimeInTumour = 0;    ///< s
  int Samples = 0;
  /// Touching the tumour is the task (palpation), not an error.
  bool TumourIsTarget = false;
  int Errors() const
  {
    return this->HealthyForceErrors + (this->TumourIsTarget ? 0 : this->TumourEntries);
  }
};

class TrainingMetrics
{
public:
  /// Force on healthy tissue (N) above which an error is counted (> 0).
  void SetHealthyForceLimit(double limit) { this->Limit = limit; }
  double GetHealthyForceLimit() const { return this->Limit; }
  /// The tumour is what the trainee must touch (palpation): entering it is
  /// counted, but not as an error.
  void SetTumourIsTarget(bool target) { this->Target = target; }

  void Reset();
  /// Adds one frame. Samples must come in increasing time; a sample whose
  /// time does not increase restarts nothing and only updates the maxima.
  void Add(const MetricsSample& s);
  const MetricsSummary& Summary() const { return this->Sum; }
  const std::vector<MetricsSample>& Samples() const { return this->Trace; }

  /// Human-readable summary, one item a line.
  std::string SummaryText() const;
  /// CSV `metric,value` of the summary.
  void WriteSummaryCSV(std::ostream& os) const;
  /// CSV of every frame: t,x,y,z,fx,fy,fz,healthy_force,in_tumour,contacts.
  void WriteTraceCSV(std::ostream& os) const;
  /// Both into `path` (summary) and `path` with `.trace.csv`; false + error on I/O failure.
  bool Export(const std::string& path, std::string& error) const;

private:
  double Limit = 1.0;
  bool Target = false;
  MetricsSummary Sum;
  std::vector<MetricsSample> Trace;
};
} // namespace hss::app

#endif
