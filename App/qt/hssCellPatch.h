// Render cells that follow an organ's topology edits: a vtkCellArray of
// cells of one size kept equal to a list of ids by rewriting only the
// cells an edit touched (hssTopologyEdit.h), so that showing a cut costs
// the cut, not the organ.
#ifndef hssCellPatch_h
#define hssCellPatch_h

#include "hssTopologyEdit.h"

#include <cstdint>

class vtkCellArray;
class vtkUnsignedCharArray;

namespace hss::app
{
/// Makes `cells` hold `count` cells of `n` ids each, cell c being
/// ids[n c .. n c + n). Only the cells `changes` lists and those past the
/// old count are written, unless changes.Whole or `cells` does not hold
/// cells of n ids (then all are). Returns the number of cells written.
std::int64_t PatchCells(vtkCellArray* cells, int n, const std::int64_t* ids, std::int64_t count,
  const hss::response::OrganTopology::Changes& changes);

/// Makes `types` hold `count` entries, the new ones `type`.
void PatchCellTypes(vtkUnsignedCharArray* types, std::int64_t count, unsigned char type);
} // namespace hss::app

#endif
