// Small helpers shared by the hss subcommands: argument parsing and JSON out.
#ifndef hssCliUtil_h
#define hssCliUtil_h

#include <vtk_jsoncpp.h>

#include <string>
#include <vector>

namespace hss::cli
{
/// Arguments after the subcommand name, with simple `--key value` lookup.
class Args
{
public:
  Args(int argc, char** argv);
  /// True and removes the flag when `--name` is present.
  bool Flag(const std::string& name);
  /// Value of `--name VALUE` (removed), or `fallback` when absent.
  std::string Value(const std::string& name, const std::string& fallback = "");
  /// All values of a repeatable option such as `--set K=V`.
  std::vector<std::string> Values(const std::string& name);
  /// What is left once options were taken (positional arguments).
  const std::vector<std::string>& Rest() const { return this->Items; }
  /// Error text for a leftover `--option` nobody asked for, or empty.
  std::string UnknownOption() const;

private:
  std::vector<std::string> Items;
};

/// Median of a list of numbers (0 for an empty list).
double Median(std::vector<double> v);
/// The value at fraction q (0..1) of the sorted list (0 for an empty list).
double Percentile(std::vector<double> v, double q);
/// {"p50", "p99", "max"} of a list of times, the JSON the benches report.
Json::Value P50P99Max(const std::vector<double>& v);
} // namespace hss::cli

#endif
