// Fuzz test of the trajectory CSV reader (Trajectory::Parse, the
// `--virtual TRAJ.csv` files) on mutants of valid trajectories. Oracles
// (hssFuzz.h's CSV table checks): a rejected text keeps the rows of the last
// accepted one and says why; an accepted one has one row per data line
// (counted there: lines that are not blank, not '#' comments, not the
// header), every value finite, t strictly increasing, and prints back
// (%.17g) into the same rows.
#include "hssFuzz.h"
#include "hssHapticDevice.h"

#include <cmath>

using namespace hss::haptic;

namespace
{
hss::fuzz::CsvTable Table(const std::vector<Trajectory::Row>& rows)
{
  hss::fuzz::CsvTable t;
  for (const auto& r : rows)
    t.push_back({ r.T, r.X, r.Y, r.Z });
  return t;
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
        hss::fuzz::CheckRejected(why, Table(t.Rows()) == Table(baseRows), "the rows");
        return false;
      }
      const hss::fuzz::CsvTable rows = Table(t.Rows());
      hss::fuzz::CheckAcceptedTable(text, true, rows, 0, "row");
      Trajectory again;
      const bool read = again.Parse(hss::fuzz::CsvText("t,x,y,z", rows), why);
      hss::fuzz::CheckReadsBack(read, Table(again.Rows()) == rows, why, "rows");
      return true;
    });
}
