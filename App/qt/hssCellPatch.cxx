#include "hssCellPatch.h"

#include "vtkCellArray.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedCharArray.h"

namespace hss::app
{
namespace
{
/// Sets the array's tuple count, keeping its values: growth reallocates
/// (at least doubling) only past the memory it has.
template<class A>
void SetCount(A* a, vtkIdType tuples)
{
  if (tuples * a->GetNumberOfComponents() > a->GetSize())
  {
    a->Resize(tuples);
  }
  a->SetNumberOfTuples(tuples);
}
} // namespace

std::int64_t PatchCells(vtkCellArray* cells, int n, const std::int64_t* ids, std::int64_t count,
  const hss::response::OrganTopology::Changes& changes)
{
  const vtkIdType had = cells->GetNumberOfCells();
  const bool whole = changes.Whole || !cells->IsStorage64Bit() ||
    cells->GetNumberOfConnectivityIds() != static_cast<vtkIdType>(n) * had;
  if (!cells->IsStorage64Bit())
  {
    cells->Use64BitStorage();
  }
  vtkTypeInt64Array* offsets = cells->GetOffsetsArray64();
  vtkTypeInt64Array* conn = cells->GetConnectivityArray64();
  const vtkIdType before = whole ? 0 : std::min<vtkIdType>(had, count);
  SetCount(offsets, count + 1);
  SetCount(conn, n * count);
  vtkTypeInt64* o = offsets->GetPointer(0);
  vtkTypeInt64* c = conn->GetPointer(0);
  std::int64_t written = 0;
  auto write = [&](std::int64_t cell)
  {
    for (int k = 0; k < n; ++k)
    {
      c[n * cell + k] = ids[n * cell + k];
    }
    ++written;
  };
  o[0] = 0;
  for (vtkIdType cell = before; cell < count; ++cell)
  {
    o[cell + 1] = n * (cell + 1);
    write(cell);
  }
  if (!whole)
  {
    for (std::int64_t cell : changes.Indices)
    {
      if (cell >= 0 && cell < before)
      {
        write(cell);
      }
    }
  }
  offsets->Modified();
  conn->Modified();
  cells->Modified();
  return written;
}

void PatchCellTypes(vtkUnsignedCharArray* types, std::int64_t count, unsigned char type)
{
  const vtkIdType had = types->GetNumberOfTuples();
  SetCount(types, count);
  for (vtkIdType c = had; c < count; ++c)
  {
    types->SetValue(c, type);
  }
  types->Modified();
}
} // namespace hss::app
