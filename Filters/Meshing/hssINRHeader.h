// The header of an INRIA image (.inr) as plain C++, without a pipeline:
// vtkHSSINRReader parses with it, and the fuzz test calls it on memory.
//
// The header is text of a multiple of 256 bytes, "#INRIMAGE-4#{\n" ...
// "##}\n", with lines KEY=VALUE (vtkHSSINRReader.h lists the keys). The
// parser checks every value and the voxel byte count against the cap.
#ifndef hssINRHeader_h
#define hssINRHeader_h

#include "hssFiltersMeshingModule.h" // export macro

#include <cstddef>
#include <cstdint>
#include <string>

// Not for the wrappers (their parser predates C++17 nested namespaces).
#ifndef __VTK_WRAP__
namespace hss::meshing
{
struct INRHeader
{
  int Dims[3] = { 0, 0, 0 };             ///< XDIM, YDIM, ZDIM: 1 .. 2^20 each
  int Components = 1;                    ///< VDIM: 1 .. 1024
  int ScalarType = 0;                    ///< a VTK scalar type (VTK_UNSIGNED_CHAR ...)
  int BytesPerValue = 0;                 ///< 1, 2, 4 or 8
  bool BigEndian = false;                ///< CPU sun or sgi
  double Spacing[3] = { 1.0, 1.0, 1.0 }; ///< VX, VY, VZ: finite, > 0
  int HeaderSize = 0;                    ///< bytes: a multiple of 256, where the voxels start
  std::uint64_t VoxelBytes = 0;          ///< XDIM * YDIM * ZDIM * VDIM * BytesPerValue
};

/// The size of a header block and the most blocks a header may have.
constexpr int INRBlockSize = 256;
constexpr int INRMaxHeaderBlocks = 64;
/// The cap on INRHeader::VoxelBytes: 64 GiB.
constexpr std::uint64_t INRMaxVoxelBytes = std::uint64_t(1) << 36;

/// Parses the header at the start of `data` (`size` bytes: the header, and
/// possibly the voxels after it). False, `header` unspecified and `error`
/// naming the problem (not an INRIA image, truncated, no end marker, a
/// malformed or missing key, too many voxels) otherwise. Reads no byte past
/// data + size.
HSSFILTERSMESHING_EXPORT bool ParseINRHeader(
  const char* data, std::size_t size, INRHeader& header, std::string& error);

/// True if `data` starts with the INRIA magic "#INRIMAGE-4#{".
HSSFILTERSMESHING_EXPORT bool HasINRMagic(const char* data, std::size_t size);

/// Where the header of `data` ends: the byte after the 256-byte block that
/// holds its "##}" marker; 0 if there is no marker in the first
/// INRMaxHeaderBlocks blocks of what is there.
HSSFILTERSMESHING_EXPORT std::size_t INRHeaderEnd(const char* data, std::size_t size);
} // namespace hss::meshing
#endif // __VTK_WRAP__

#endif
