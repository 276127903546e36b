// hss::app::TrainingMetrics: path length, time, error counting on rising
// edges, time above the limit, CSV export.
#include "hssTrainingMetrics.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

using hss::app::MetricsSample;
using hss::app::TrainingMetrics;

namespace
{
MetricsSample At(double t, double x, double healthy, bool tumour)
{
  MetricsSample s;
  s.Time = t;
  s.ToolPosition[0] = x;
  s.DeviceForce[2] = healthy;
  s.HealthyForce = healthy;
  s.ToolInTumour = tumour;
  return s;
}
}

TEST(TrainingMetrics, PathTimeAndErrors)
{
  TrainingMetrics m;
  m.SetHealthyForceLimit(1.0);
  m.Add(At(0.0, 0.000, 0.0, false));
  m.Add(At(0.1, 0.003, 1.5, false)); // above the limit: error 1
  m.Add(At(0.2, 0.007, 2.0, false)); // still above: same error
  m.Add(At(0.3, 0.007, 0.5, true));  // below; tool enters the tumour: error 2
  m.Add(At(0.4, 0.004, 1.2, true));  // above again: error 3
  m.Add(At(0.5, 0.004, 0.0, false));
  const auto& s = m.Summary();
  EXPECT_NEAR(s.Duration, 0.5, 1e-12);
  EXPECT_NEAR(s.PathLength, 0.010, 1e-12);
  EXPECT_EQ(s.HealthyForceErrors, 2);
  EXPECT_EQ(s.TumourEntries, 1);
  EXPECT_EQ(s.Errors(), 3);
  EXPECT_NEAR(s.TimeOverLimit, 0.3, 1e-12); // from 0.1 to 0.3 and 0.4 to 0.5
  EXPECT_NEAR(s.TimeInTumour, 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(s.MaxHealthyForce, 2.0);
  EXPECT_DOUBLE_EQ(s.MaxDeviceForce, 2.0);
  EXPECT_EQ(s.Samples, 6);
}

TEST(TrainingMetrics, PalpationCountsTheTumourButNotAsAnError)
{
  TrainingMetrics m;
  m.SetHealthyForceLimit(1.0);
  m.SetTumourIsTarget(true);
  m.Reset();
  m.Add(At(0.0, 0.000, 0.0, false));
  m.Add(At(0.1, 0.003, 1.5, false)); // above the limit: error 1
  m.Add(At(0.3, 0.007, 0.5, true));  // the tumour touched: the task
  m.Add(At(0.5, 0.004, 0.0, false));
  const auto& s = m.Summary();
  EXPECT_EQ(s.TumourEntries, 1);
  EXPECT_EQ(s.HealthyForceErrors, 1);
  EXPECT_EQ(s.Errors(), 1);
  EXPECT_NE(m.SummaryText().find("the task, not an error"), std::string::npos);
}

TEST(TrainingMetrics, NonFiniteValuesDoNotPoisonTheSummary)
{
  TrainingMetrics m;
  m.Add(At(0.0, 0.0, 0.0, false));
  m.Add(At(
    0.1, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(), false));
  EXPECT_EQ(m.Summary().PathLength, 0.0);
  EXPECT_EQ(m.Summary().MaxHealthyForce, 0.0);
  EXPECT_EQ(m.Summary().HealthyForceErrors, 1); // inf is above any limit
}

TEST(TrainingMetrics, ExportWritesSummaryAndTrace)
{
  TrainingMetrics m;
  m.Add(At(0.0, 0.0, 0.0, false));
  m.Add(At(0.5, 0.002, 0.0, true));
  const auto dir = std::filesystem::temp_directory_path() / "hss-metrics-test";
  std::filesystem::create_directories(dir);
  std::string error;
  ASSERT_TRUE(m.Export((dir / "m.csv").string(), error)) << error;
  std::ifstream s(dir / "m.csv");
  std::stringstream summary;
  summary << s.rdbuf();
  EXPECT_NE(summary.str().find("tumour_entries,1\n"), std::string::npos) << summary.str();
  EXPECT_NE(summary.str().find("path_length_m,0.002\n"), std::string::npos) << summary.str();
  std::ifstream t(dir / "m.trace.csv");
  std::string header, row1, row2, extra;
  std::getline(t, header);
  std::getline(t, row1);
  std::getline(t, row2);
  EXPECT_EQ(header, "t,x,y,z,fx,fy,fz,healthy_force,in_tumour,contacts");
  EXPECT_EQ(row2.substr(0, 10), "0.5,0.002,");
  EXPECT_FALSE(std::getline(t, extra));
  EXPECT_FALSE(m.Export((dir / "no-such-dir" / "m.csv").string(), error));
  EXPECT_NE(error.find("cannot write"), std::string::npos);
  std::filesystem::remove_all(dir);
}
