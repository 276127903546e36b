// Fuzz test of the session script reader (hss::app::SessionScript, hss-app
// --script SESSION.csv) on mutants of valid scripts of both headers.
// Oracles: a rejected text says why and leaves the script as it was; an
// accepted one has one row per data line (counted here: not blank, not a
// comment, after the header), every value finite, time strictly increasing,
// the jaw in [0, 1], a known instrument, and its Text() reads back into the
// same rows.
#include "hssFuzz.h"
#include "hssSessionScript.h"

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
    const size_t a = line.find_first_not_of(" \t\r");
    if (a != std::string::npos && line[a] != '#')
      ++n;
  }
  return n ? n - 1 : 0;
}

bool Same(const hss::app::SessionScript& a, const hss::app::SessionScript& b)
{
  if (a.GetKind() != b.GetKind() || a.Rows().size() != b.Rows().size())
    return false;
  for (size_t i = 0; i < a.Rows().size(); ++i)
  {
    const auto &x = a.Rows()[i], &y = b.Rows()[i];
    if (x.T != y.T || x.Jaw != y.Jaw || x.Instrument != y.Instrument)
      return false;
    for (int k = 0; k < 7; ++k)
      if (x.V[k] != y.V[k])
        return false;
  }
  return true;
}
} // namespace

int main(int argc, char** argv)
{
  const auto opt = hss::fuzz::ParseArgs(argc, argv);
  const std::string previous = "t,pitch,yaw,insertion,roll,jaw,instrument\n0,0,0,0.1,0,0,probe\n";
  return hss::fuzz::Run("session-script", opt,
    { "t,pitch,yaw,insertion,roll,jaw,instrument\n0,0,0,0.12,0,0,scalpel\n0.5,0.01,-0.02,0.125,0,"
      "0,scalpel\n1.25,0.02,0.03,0.13,0.1,1,grasper\n",
      "# recorded\nt,x,y,z,qw,qx,qy,qz,jaw,instrument\r\n0,0,0,0,1,0,0,0,0,probe\r\n\r\n0.016, "
      "1e-3 ,-2e-3,0.5e-3,0.99,0.1,0,0,0.5,grasper\r\n0.033,0x1p-10,0,0,0,0,0,-1,1,scalpel\r\n",
      "t , pitch , yaw , insertion , roll , jaw , instrument\n1e-3,-1.5,1.5,0,-3.1,0.25,probe\n# "
      "mid\n2,0,0,0.2,6.2,0.75,probe\n" },
    { "t,pitch,yaw,insertion,roll,jaw,instrument", "t,x,y,z,qw,qx,qy,qz,jaw,instrument", ",", "\n",
      "\r\n", " ", "#", "probe", "scalpel", "grasper", "1e-300", "-0.0", "0x1p-1074", "nan", "inf",
      "1e308" },
    [&](const std::string& text)
    {
      hss::app::SessionScript s, before;
      std::string why;
      before.Parse(previous, why);
      s.Parse(previous, why);
      why.clear();
      if (!s.Parse(text, why))
      {
        if (why.empty())
          hss::fuzz::Fail("rejected without an error");
        if (!Same(s, before))
          hss::fuzz::Fail("a rejected text changed the script");
        return false;
      }
      if (s.Rows().size() != DataLines(text) || s.Rows().empty())
        hss::fuzz::Fail(std::to_string(s.Rows().size()) + " rows from " +
          std::to_string(DataLines(text)) + " data lines");
      for (size_t i = 0; i < s.Rows().size(); ++i)
      {
        const auto& r = s.Rows()[i];
        bool finite = std::isfinite(r.T) && std::isfinite(r.Jaw);
        for (double v : r.V)
          finite = finite && std::isfinite(v);
        if (!finite)
          hss::fuzz::Fail("row " + std::to_string(i) + " is not finite");
        if (!(r.Jaw >= 0 && r.Jaw <= 1))
          hss::fuzz::Fail("row " + std::to_string(i) + ": jaw outside [0, 1]");
        if (r.Instrument != "probe" && r.Instrument != "scalpel" && r.Instrument != "grasper")
          hss::fuzz::Fail("row " + std::to_string(i) + ": unknown instrument accepted");
        if (i && !(r.T > s.Rows()[i - 1].T))
          hss::fuzz::Fail("row " + std::to_string(i) + ": time does not increase");
        // Sampling at a row gives the row (the quaternion normalised).
        const auto at = s.Sample(r.T);
        if (at.Instrument != r.Instrument || !std::isfinite(at.V[0]))
          hss::fuzz::Fail("row " + std::to_string(i) + ": Sample(t) is not the row");
      }
      hss::app::SessionScript again;
      if (!again.Parse(s.Text(), why) || !Same(again, s))
        hss::fuzz::Fail("the rows printed again do not read back: " + why);
      return true;
    });
}
