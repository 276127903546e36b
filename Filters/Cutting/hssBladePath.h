// The blade path file of `hss cut`: CSV with the header t,x0,y0,z0,x1,y1,z1
// (the cutting edge's two end points over time, metres and seconds, time
// strictly increasing). Plain C++; parses from memory so that it can be
// fuzzed without files.
#ifndef hssBladePath_h
#define hssBladePath_h

#include "hssFiltersCuttingModule.h" // export macro
#include "hssTetCut.h"

#include <string>
#include <vector>

namespace hss::cut
{
struct BladeSample
{
  double Time = 0;
  Blade Edge;
};

/// Parses the CSV text. False with a message naming the line and the
/// problem: a wrong header, a row without 7 numbers, NaN or infinite values,
/// time not increasing, fewer than two rows, a zero-length blade.
HSSFILTERSCUTTING_EXPORT bool ParseBladeCsv(
  const std::string& text, std::vector<BladeSample>& path, std::string* error);
} // namespace hss::cut

#endif
