// Small helpers shared by the hss subcommands: argument parsing and JSON out.
#ifndef hssCliUtil_h
#define hssCliUtil_h

#include <vtk_jsoncpp.h>

#include <initializer_list>
#include <string>
#include <utility>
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

/// The source tree's root with a trailing '/' (where Data/scenes is), as
/// the build configured it: right whatever the build directory and the
/// working directory.
std::string SourceRoot();

/// Median of a list of numbers (0 for an empty list).
double Median(std::vector<double> v);
/// The value at fraction q (0..1) of the sorted list (0 for an empty list).
double Percentile(std::vector<double> v, double q);
/// {"p50", "p99", "max"} of a list of times, the JSON the benches report.
Json::Value P50P99Max(const std::vector<double>& v);

// JSON values for the commands' output (all of it goes through jsoncpp).
/// A number: an integer when it is one, null when not finite.
Json::Value JsonNumber(double v);
Json::Value JsonArray(const double* v, size_t n);
Json::Value JsonArray(const std::vector<double>& v);
/// An object from (key, value) pairs.
Json::Value JsonObject(std::initializer_list<std::pair<std::string, Json::Value>> kv);
/// The text of a value: on one line, or indented.
std::string JsonText(const Json::Value& v, bool indented = false);
} // namespace hss::cli

#endif
