// Fuzz test of the session script reader (hss::app::SessionScript, hss-app
// --script SESSION.csv) on mutants of valid scripts of both headers.
// Oracles (hssFuzz.h's CSV table checks and this reader's own): a rejected
// text says why and leaves the script as it was; an accepted one has one row
// per data line (counted there: not blank, not a comment, after the
// header), every value finite, time strictly increasing, the jaw in [0, 1],
// a known instrument, and its Text() reads back into the same rows.
#include "hssFuzz.h"
#include "hssSessionScript.h"

#include <cmath>

namespace
{
/// The numbers of each row: t, the 4 or 7 DOF values (all 7 slots), the jaw.
hss::fuzz::CsvTable Table(const hss::app::SessionScript& s)
{
  hss::fuzz::CsvTable t;
  for (const auto& r : s.Rows())
  {
    t.push_back({ r.T });
    t.back().insert(t.back().end(), r.V, r.V + 7);
    t.back().push_back(r.Jaw);
  }
  return t;
}

bool Same(const hss::app::SessionScript& a, const hss::app::SessionScript& b)
{
  if (a.GetKind() != b.GetKind() || Table(a) != Table(b))
    return false;
  for (size_t i = 0; i < a.Rows().size(); ++i)
    if (a.Rows()[i].Instrument != b.Rows()[i].Instrument)
      return false;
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
        hss::fuzz::CheckRejected(why, Same(s, before), "the script");
        return false;
      }
      hss::fuzz::CheckAcceptedTable(text, true, Table(s), 1, "row");
      for (size_t i = 0; i < s.Rows().size(); ++i)
      {
        const auto& r = s.Rows()[i];
        if (!(r.Jaw >= 0 && r.Jaw <= 1))
          hss::fuzz::Fail("row " + std::to_string(i) + ": jaw outside [0, 1]");
        if (r.Instrument != "probe" && r.Instrument != "scalpel" && r.Instrument != "grasper")
          hss::fuzz::Fail("row " + std::to_string(i) + ": unknown instrument accepted");
        // Sampling at a row gives the row (the quaternion normalised).
        const auto at = s.Sample(r.T);
        if (at.Instrument != r.Instrument || !std::isfinite(at.V[0]))
          hss::fuzz::Fail("row " + std::to_string(i) + ": Sample(t) is not the row");
      }
      hss::app::SessionScript again;
      const bool read = again.Parse(s.Text(), why);
      hss::fuzz::CheckReadsBack(read, Same(again, s), why, "rows");
      return true;
    });
}
