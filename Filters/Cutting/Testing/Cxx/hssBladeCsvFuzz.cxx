// Fuzz test of the blade path reader (hss::cut::ParseBladeCsv, `hss cut
// --blade`) on mutants of valid paths. Oracles: a rejected text leaves the
// path empty and says why; an accepted one has one sample per non-blank line
// after the header (counted here), every value finite, time strictly
// increasing, no zero-length blade, and printed back (%.17g) it reads into
// the same samples.
#include "hssBladePath.h"
#include "hssFuzz.h"

#include <glm/geometric.hpp>

#include <cmath>

namespace
{
size_t DataLines(const std::string& text)
{
  size_t n = 0;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
  {
    if (line.find_first_not_of(" \t\r") != std::string::npos)
      ++n;
  }
  return n ? n - 1 : 0;
}

std::string Print(const std::vector<hss::cut::BladeSample>& p)
{
  std::string s = "t,x0,y0,z0,x1,y1,z1\n";
  for (const auto& b : p)
  {
    char line[256];
    std::snprintf(line, sizeof(line), "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", b.Time,
      b.Edge.A.x, b.Edge.A.y, b.Edge.A.z, b.Edge.B.x, b.Edge.B.y, b.Edge.B.z);
    s += line;
  }
  return s;
}

bool Same(const std::vector<hss::cut::BladeSample>& a, const std::vector<hss::cut::BladeSample>& b)
{
  if (a.size() != b.size())
    return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i].Time != b[i].Time || a[i].Edge.A != b[i].Edge.A || a[i].Edge.B != b[i].Edge.B)
      return false;
  return true;
}
} // namespace

int main(int argc, char** argv)
{
  const auto opt = hss::fuzz::ParseArgs(argc, argv);
  return hss::fuzz::Run("blade-csv", opt,
    { "t,x0,y0,z0,x1,y1,z1\n0,0,0,0,0.01,0,0\n0.001,0,0,-1e-5,0.01,0,-1e-5\n",
      " t , x0 , y0 , z0 , x1 , y1 , z1 \r\n0, 0.1,0.2,0.3, 0.1,0.2,0.31\r\n\r\n2.5e-1 "
      ",1E-2,\t0x1p-3,4,5,6,7\r\n",
      "t,x0,y0,z0,x1,y1,z1\n-1,0,0,0,1,1,1\n100,-0.1,-0.2,-0.3,0.1,0.2,0.3\n1e3,0,0,0,0,0,1\n" },
    { "t,x0,y0,z0,x1,y1,z1", ",", "\n", "\r\n", " ", "\t", "1e-300", "-0.0", "0x1p-1074", "nan",
      "inf" },
    [&](const std::string& text)
    {
      std::vector<hss::cut::BladeSample> path(1);
      std::string why;
      if (!hss::cut::ParseBladeCsv(text, path, &why))
      {
        if (why.empty())
          hss::fuzz::Fail("rejected without an error");
        if (!path.empty())
          hss::fuzz::Fail("a rejected text left samples");
        return false;
      }
      if (path.size() != DataLines(text) || path.size() < 2)
        hss::fuzz::Fail(std::to_string(path.size()) + " samples from " +
          std::to_string(DataLines(text)) + " data lines");
      for (size_t i = 0; i < path.size(); ++i)
      {
        const auto& b = path[i];
        const double v[7] = { b.Time, b.Edge.A.x, b.Edge.A.y, b.Edge.A.z, b.Edge.B.x, b.Edge.B.y,
          b.Edge.B.z };
        for (double x : v)
          if (!std::isfinite(x))
            hss::fuzz::Fail("sample " + std::to_string(i) + " is not finite");
        const double len = glm::length(b.Edge.B - b.Edge.A);
        if (!(len > 0) || !std::isfinite(len))
          hss::fuzz::Fail(
            "sample " + std::to_string(i) + " has a blade of zero or no finite length");
        if (i && !(b.Time > path[i - 1].Time))
          hss::fuzz::Fail("sample " + std::to_string(i) + ": time does not increase");
      }
      std::vector<hss::cut::BladeSample> again;
      if (!hss::cut::ParseBladeCsv(Print(path), again, &why) || !Same(again, path))
        hss::fuzz::Fail("the samples printed again do not read back: " + why);
      return true;
    });
}
