// vtkHSSINRReader: reads INRIA images (.inr, and gzip-compressed .inr.gz)
// into vtkImageData.
//
// Usage:
//   vtkNew<vtkHSSINRReader> reader;
//   reader->SetFileName("liver.inr.gz");
//   reader->Update();                      // errors: vtkErrorMacro, empty output
//   vtkImageData* labels = reader->GetOutput();
//
// The file starts with a text header of a multiple of 256 bytes,
// "#INRIMAGE-4#{\n" ... "##}\n", with lines KEY=VALUE: XDIM, YDIM, ZDIM
// (voxel counts), VDIM (components per voxel, default 1), TYPE ("unsigned
// fixed", "signed fixed" or "float"), PIXSIZE ("8 bits" ... "64 bits"), CPU
// (decm/pc/alpha little endian, sun/sgi big endian) and VX, VY, VZ (voxel
// size). The raw voxels follow, x fastest. The spacing is the file's VX, VY,
// VZ as written (for CT label images: millimetres); the origin is 0.
// Truncated files and malformed headers give an error naming the problem.
//
// From memory instead of a file (an uncompressed image, e.g. from a
// network or an archive):
//   reader->SetMemoryBuffer(bytes.data(), bytes.size());  // not copied
//   reader->Update();
// A buffer set wins over FileName; SetMemoryBuffer(nullptr, 0) goes back to
// the file. The header alone: hss::meshing::ParseINRHeader (hssINRHeader.h).
#ifndef vtkHSSINRReader_h
#define vtkHSSINRReader_h

#include "hssFiltersMeshingModule.h" // export macro
#include "vtkImageAlgorithm.h"

#include <string> // for the header fields

class HSSFILTERSMESHING_EXPORT vtkHSSINRReader : public vtkImageAlgorithm
{
public:
  static vtkHSSINRReader* New();
  vtkTypeMacro(vtkHSSINRReader, vtkImageAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);

  /// Reads the `length` bytes at `buffer` (an uncompressed INRIA image,
  /// not copied: it must outlive the updates) instead of FileName.
  void SetMemoryBuffer(const void* buffer, vtkIdType length);
  const void* GetMemoryBuffer() const { return this->MemoryBuffer; }
  vtkIdType GetMemoryBufferLength() const { return this->MemoryBufferLength; }

  /// 1 if the file exists and starts with an INRIA header (gzip or not).
  static int CanReadFile(const char* fileName);

  /// Size of the header found by the last update, in bytes (a multiple of 256).
  vtkGetMacro(HeaderSize, int);

protected:
  vtkHSSINRReader();
  ~vtkHSSINRReader() override;

  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  char* FileName = nullptr;
  int HeaderSize = 0;
  const void* MemoryBuffer = nullptr;
  vtkIdType MemoryBufferLength = 0;

private:
  vtkHSSINRReader(const vtkHSSINRReader&) = delete;
  void operator=(const vtkHSSINRReader&) = delete;
};

#endif
