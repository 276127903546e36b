#include "hssCliUtil.h"

#include <algorithm>
#include <cmath>

namespace hss::cli
{
Args::Args(int argc, char** argv)
{
  for (int i = 0; i < argc; ++i)
  {
    this->Items.emplace_back(argv[i]);
  }
}

bool Args::Flag(const std::string& name)
{
  auto it = std::find(this->Items.begin(), this->Items.end(), "--" + name);
  if (it == this->Items.end())
  {
    return false;
  }
  this->Items.erase(it);
  return true;
}

std::string Args::Value(const std::string& name, const std::string& fallback)
{
  std::string result = fallback;
  for (auto it = this->Items.begin(); it != this->Items.end();)
  {
    if (*it == "--" + name && it + 1 != this->Items.end())
    {
      result = *(it + 1);
      it = this->Items.erase(it, it + 2);
    }
    else if (it->rfind("--" + name + "=", 0) == 0)
    {
      result = it->substr(name.size() + 3);
      it = this->Items.erase(it);
    }
    else
    {
      ++it;
    }
  }
  return result;
}

std::vector<std::string> Args::Values(const std::string& name)
{
  std::vector<std::string> result;
  for (auto it = this->Items.begin(); it != this->Items.end();)
  {
    if (*it == "--" + name && it + 1 != this->Items.end())
    {
      result.push_back(*(it + 1));
      it = this->Items.erase(it, it + 2);
    }
    else
    {
      ++it;
    }
  }
  return result;
}

std::string Args::UnknownOption() const
{
  for (const auto& s : this->Items)
  {
    if (s.size() > 2 && s.rfind("--", 0) == 0)
    {
      return "unknown option " + s;
    }
  }
  return {};
}

std::string SourceRoot()
{
  return HSS_SOURCE_DIR "/";
}

double Median(std::vector<double> v)
{
  if (v.empty())
  {
    return 0.0;
  }
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double Percentile(std::vector<double> v, double q)
{
  if (v.empty())
  {
    return 0.0;
  }
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

Json::Value P50P99Max(const std::vector<double>& v)
{
  Json::Value j;
  j["p50"] = Percentile(v, 0.5);
  j["p99"] = Percentile(v, 0.99);
  j["max"] = v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
  return j;
}

Json::Value JsonNumber(double v)
{
  if (!std::isfinite(v))
  {
    return Json::Value(); // null
  }
  if (v == std::floor(v) && std::fabs(v) < 9.0e15)
  {
    return Json::Value(static_cast<Json::Int64>(v));
  }
  return Json::Value(v);
}

Json::Value JsonArray(const double* v, size_t n)
{
  Json::Value a(Json::arrayValue);
  for (size_t i = 0; i < n; ++i)
  {
    a.append(JsonNumber(v[i]));
  }
  return a;
}

Json::Value JsonArray(const std::vector<double>& v)
{
  return JsonArray(v.data(), v.size());
}

Json::Value JsonObject(std::initializer_list<std::pair<std::string, Json::Value>> kv)
{
  Json::Value o(Json::objectValue);
  for (const auto& [k, v] : kv)
  {
    o[k] = v;
  }
  return o;
}

std::string JsonText(const Json::Value& v, bool indented)
{
  Json::StreamWriterBuilder w;
  w["indentation"] = indented ? "  " : "";
  w["precision"] = 15; // 0.05, not 0.050000000000000003
  return Json::writeString(w, v);
}
} // namespace hss::cli
