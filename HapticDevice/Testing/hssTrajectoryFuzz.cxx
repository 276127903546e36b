// Fuzz test of the trajectory CSV reader (Trajectory::Parse, the
// `--virtual TRAJ.csv` files) on mutants of valid trajectories. Oracles: a
// rejected text keeps the rows of the last accepted one and says why; an
// accepted one has one row per data line (counted here: lines that are not
// blank, not '#' comments, not the header), every value finite, t strictly
// increasing, and prints back (%.17g) into the same rows.
#include "hssFuzz.h"
#include "hssHapticDevice.h"

#include <cmath>

using namespace hss::haptic;

namespace
{
size_t DataLines(const std::string& text)
{
  size_t n = 0;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
  {
    const size_t b = line.find_first_not_of(" \t\r");
    if (b != std::string::npos && line[b] != '#')
      ++n;
  }
  return n ? n - 1 : 0; // the first is the header
}

std::string Print(const std::vector<Trajectory::Row>& rows)
{
  std::string s = "t,x,y,z\n";
  for (const auto& r : rows)
  {
    char b[128];
    std::snprintf(b, sizeof(b), "%.17g,%.17g,%.17g,%.17g\n", r.T, r.X, r.Y, r.Z);
    s += b;
  }
  return s;
}

bool Same(const std::vector<Trajectory::Row>& a, const std::vector<Trajectory::Row>& b)
{
  if (a.size() != b.size())
    return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i].T != b[i].T || a[i].X != b[i].X || a[i].Y != b[i].Y || a[i].Z != b[i].Z)
      return false;
  return true;
}
} // namespace

int main(int argc, char** argv)
{
  const auto opt = hss::fuzz::ParseArgs(argc, argv);
  Trajectory base;
  std::string error;
  if (!base.Parse("t,x,y,z\n0,0,0,0\n", error))
  {
    std::fprintf(stderr, "the baseline trajectory does not parse: %s\n", error.c_str());
    return 1;
  }
  const std::vector<Trajectory::Row> baseRows = base.Rows();
  return hss::fuzz::Run("trajectory", opt,
    { "t,x,y,z\n0,0,0,0\n0.5,0.01,-0.02,0.003\n1,0.02,0,1e-3\n",
      "# a comment\n t , x , y , z \r\n0,1,2,3\r\n\r\n2.5e-1 ,-1E2,\t0x1p-3,4\r\n",
      "t,x,y,z\n-1,0.1,0.2,0.3\n# pause\n100,-0.1,-0.2,-0.3\n" },
    { "t,x,y,z", ",", "\n", "\r\n", "#", " ", "\t", "1e-300", "-0.0", "0x1p-1074" },
    [&](const std::string& text)
    {
      Trajectory t = base;
      std::string why;
      if (!t.Parse(text, why))
      {
        if (why.empty())
          hss::fuzz::Fail("rejected without an error");
        if (!Same(t.Rows(), baseRows))
          hss::fuzz::Fail("a rejected text changed the rows");
        return false;
      }
      const auto& rows = t.Rows();
      if (rows.size() != DataLines(text))
        hss::fuzz::Fail(std::to_string(rows.size()) + " rows from " +
          std::to_string(DataLines(text)) + " data lines");
      for (size_t i = 0; i < rows.size(); ++i)
      {
        const auto& r = rows[i];
        if (!std::isfinite(r.T) || !std::isfinite(r.X) || !std::isfinite(r.Y) ||
          !std::isfinite(r.Z))
          hss::fuzz::Fail("row " + std::to_string(i) + " is not finite");
        if (i && !(r.T > rows[i - 1].T))
          hss::fuzz::Fail("row " + std::to_string(i) + ": t does not increase");
      }
      Trajectory again;
      if (!again.Parse(Print(rows), why) || !Same(again.Rows(), rows))
        hss::fuzz::Fail("the rows printed again do not read back: " + why);
      return true;
    });
}
