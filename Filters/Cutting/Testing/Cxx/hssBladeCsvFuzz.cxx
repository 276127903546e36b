// Fuzz test of the blade path reader (hss::cut::ParseBladeCsv, `hss cut
// --blade`) on mutants of valid paths. Oracles (hssFuzz.h's CSV table
// checks): a rejected text leaves the path empty and says why; an accepted
// one has one sample per non-blank line after the header (counted there),
// every value finite, time strictly increasing, no zero-length blade, and
// printed back (%.17g) it reads into the same samples.
#include "hssBladePath.h"
#include "hssFuzz.h"

#include <glm/geometric.hpp>

#include <cmath>

namespace
{
hss::fuzz::CsvTable Table(const std::vector<hss::cut::BladeSample>& path)
{
  hss::fuzz::CsvTable t;
  for (const auto& b : path)
    t.push_back({ b.Time, b.Edge.A.x, b.Edge.A.y, b.Edge.A.z, b.Edge.B.x, b.Edge.B.y, b.Edge.B.z });
  return t;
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
        hss::fuzz::CheckRejected(why, path.empty(), "the path (samples left)");
        return false;
      }
      const hss::fuzz::CsvTable rows = Table(path);
      // Blank lines are skipped, '#' is not a comment here.
      hss::fuzz::CheckAcceptedTable(text, false, rows, 2, "sample");
      for (size_t i = 0; i < path.size(); ++i)
      {
        const double len = glm::length(path[i].Edge.B - path[i].Edge.A);
        if (!(len > 0) || !std::isfinite(len))
          hss::fuzz::Fail(
            "sample " + std::to_string(i) + " has a blade of zero or no finite length");
      }
      std::vector<hss::cut::BladeSample> again;
      const bool read =
        hss::cut::ParseBladeCsv(hss::fuzz::CsvText("t,x0,y0,z0,x1,y1,z1", rows), again, &why);
      hss::fuzz::CheckReadsBack(read, Table(again) == rows, why, "samples");
      return true;
    });
}
