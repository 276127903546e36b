#include "vtkHSSINRReader.h"

#include "hssINRHeader.h"

#include "vtkByteSwap.h"
#include "vtkCallbackCommand.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtk_zlib.h"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>

vtkStandardNewMacro(vtkHSSINRReader);

namespace
{
using hss::meshing::INRHeader;

/// RAII gzFile (reads plain files too).
struct GzFile
{
  gzFile F = nullptr;
  explicit GzFile(const char* name) { this->F = name ? gzopen(name, "rb") : nullptr; }
  ~GzFile()
  {
    if (this->F)
    {
      gzclose(this->F);
    }
  }
  GzFile(const GzFile&) = delete;
  GzFile& operator=(const GzFile&) = delete;
};

/// Reads the header's blocks, up to the one with the end marker, and parses
/// them; on failure returns false with a message.
bool ReadHeader(gzFile f, INRHeader& h, std::string& err)
{
  std::string text;
  for (int block = 0; block < hss::meshing::INRMaxHeaderBlocks; ++block)
  {
    char buf[hss::meshing::INRBlockSize];
    const int n = gzread(f, buf, hss::meshing::INRBlockSize);
    if (n < 0)
    {
      err = "read error (corrupt gzip stream?) in the header";
      return false;
    }
    text.append(buf, static_cast<size_t>(n));
    if (n < hss::meshing::INRBlockSize ||
      hss::meshing::INRHeaderEnd(text.data(), text.size()) != 0 ||
      !hss::meshing::HasINRMagic(text.data(), text.size()))
    {
      break;
    }
  }
  return hss::meshing::ParseINRHeader(text.data(), text.size(), h, err);
}

/// Where the reader's bytes come from: a file (gzip or plain) or a memory
/// buffer of an uncompressed image.
struct Input
{
  const char* FileName = nullptr;
  const char* Memory = nullptr;
  size_t MemorySize = 0;
  GzFile File;
  INRHeader Header;

  Input(const char* fileName, const void* memory, vtkIdType memorySize)
    : FileName(fileName)
    , Memory(static_cast<const char*>(memory))
    , MemorySize(memory && memorySize > 0 ? static_cast<size_t>(memorySize) : 0)
    , File(memory ? nullptr : fileName)
  {
  }

  /// "FILE" or "memory buffer", the start of error messages.
  std::string Name() const
  {
    return this->Memory ? std::string("memory buffer") : this->FileName ? this->FileName : "";
  }

  bool OpenAndReadHeader(std::string& err)
  {
    if (this->Memory)
    {
      return hss::meshing::ParseINRHeader(this->Memory, this->MemorySize, this->Header, err);
    }
    if (!this->FileName || !*this->FileName)
    {
      err = "no file name set";
      return false;
    }
    if (!this->File.F)
    {
      err = std::string("cannot open ") + this->FileName;
      return false;
    }
    return ReadHeader(this->File.F, this->Header, err);
  }

  /// Bytes of voxels there are after the header, as far as known before
  /// reading them (a file: all that are asked for).
  std::uint64_t Available() const
  {
    return this->Memory ? this->MemorySize - static_cast<size_t>(this->Header.HeaderSize)
                        : this->Header.VoxelBytes;
  }

  /// Up to `want` voxel bytes at offset `done` into dst; -1 on a read error.
  long long Read(unsigned char* dst, std::uint64_t done, unsigned want)
  {
    if (this->Memory)
    {
      const std::uint64_t n = std::min<std::uint64_t>(want, this->Available() - done);
      std::memcpy(dst, this->Memory + this->Header.HeaderSize + done, n);
      return static_cast<long long>(n);
    }
    return gzread(this->File.F, dst, want);
  }
};
} // namespace

vtkHSSINRReader::vtkHSSINRReader()
{
  this->SetNumberOfInputPorts(0);
}

vtkHSSINRReader::~vtkHSSINRReader()
{
  this->SetFileName(nullptr);
}

void vtkHSSINRReader::SetMemoryBuffer(const void* buffer, vtkIdType length)
{
  if (buffer != this->MemoryBuffer || length != this->MemoryBufferLength)
  {
    this->MemoryBuffer = buffer;
    this->MemoryBufferLength = buffer ? length : 0;
    this->Modified();
  }
}

int vtkHSSINRReader::CanReadFile(const char* fileName)
{
  GzFile f(fileName);
  if (!f.F)
  {
    return 0;
  }
  char buf[16] = { 0 };
  const int n = gzread(f.F, buf, 13);
  return n > 0 && hss::meshing::HasINRMagic(buf, static_cast<size_t>(n)) ? 1 : 0;
}

int vtkHSSINRReader::RequestInformation(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  Input in(this->FileName, this->MemoryBuffer, this->MemoryBufferLength);
  std::string err;
  if (!in.OpenAndReadHeader(err))
  {
    vtkErrorMacro(<< in.Name() << ": " << err);
    // RequestData does not run after a failure here: the image of an
    // earlier update must not stay the output.
    if (vtkImageData* output = vtkImageData::GetData(outInfo))
    {
      output->Initialize();
    }
    return 0;
  }
  const INRHeader& h = in.Header;
  this->HeaderSize = h.HeaderSize;
  int extent[6] = { 0, h.Dims[0] - 1, 0, h.Dims[1] - 1, 0, h.Dims[2] - 1 };
  double origin[3] = { 0.0, 0.0, 0.0 };
  outInfo->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent, 6);
  outInfo->Set(vtkDataObject::SPACING(), h.Spacing, 3);
  outInfo->Set(vtkDataObject::ORIGIN(), origin, 3);
  vtkDataObject::SetPointDataActiveScalarInfo(outInfo, h.ScalarType, h.Components);
  return 1;
}

int vtkHSSINRReader::RequestData(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  vtkImageData* output = vtkImageData::GetData(outInfo);
  output->Initialize();

  Input in(this->FileName, this->MemoryBuffer, this->MemoryBufferLength);
  std::string err;
  if (!in.OpenAndReadHeader(err))
  {
    vtkErrorMacro(<< in.Name() << ": " << err);
    return 0;
  }
  const INRHeader& h = in.Header;
  // A buffer too short for its voxels is an error before anything is allocated.
  if (in.Available() < h.VoxelBytes)
  {
    vtkErrorMacro(<< in.Name() << ": truncated: expected " << h.VoxelBytes
                  << " bytes of voxels, found " << in.Available());
    return 0;
  }
  // Always read the whole image (the reader does not stream pieces).
  output->SetExtent(0, h.Dims[0] - 1, 0, h.Dims[1] - 1, 0, h.Dims[2] - 1);
  output->SetSpacing(h.Spacing);
  output->SetOrigin(0.0, 0.0, 0.0);
  // Allocated here rather than by AllocateScalars, to see a failure: VTK
  // throws std::bad_alloc (or leaves the array short) and reports it on the
  // array, whose message goes into ours.
  const vtkIdType points = static_cast<vtkIdType>(h.Dims[0]) * h.Dims[1] * h.Dims[2];
  vtkSmartPointer<vtkDataArray> scalars =
    vtk::TakeSmartPointer(vtkDataArray::CreateDataArray(h.ScalarType));
  std::string allocError;
  vtkNew<vtkCallbackCommand> onError;
  onError->SetClientData(&allocError);
  onError->SetCallback(
    [](vtkObject*, unsigned long, void* clientData, void* callData)
    {
      if (callData)
      {
        *static_cast<std::string*>(clientData) = static_cast<const char*>(callData);
      }
    });
  scalars->AddObserver(vtkCommand::ErrorEvent, onError);
  scalars->SetNumberOfComponents(h.Components);
  scalars->SetName("ImageScalars");
  try
  {
    scalars->SetNumberOfTuples(points);
  }
  catch (const std::bad_alloc&)
  {
  }
  scalars->RemoveObserver(onError);
  // "ERROR: In file, line N\nvtkDoubleArray (...): text\n\n": its last line.
  allocError.erase(allocError.find_last_not_of(" \t\r\n") + 1);
  allocError = allocError.substr(allocError.find_last_of('\n') + 1);
  if (scalars->GetNumberOfTuples() != points || !scalars->GetVoidPointer(0))
  {
    vtkErrorMacro(<< in.Name() << ": cannot allocate " << h.VoxelBytes
                  << " bytes for the voxels of XDIM=" << h.Dims[0] << " YDIM=" << h.Dims[1]
                  << " ZDIM=" << h.Dims[2] << " VDIM=" << h.Components
                  << (allocError.empty() ? "" : ": ") << allocError);
    output->Initialize();
    return 0;
  }
  output->GetPointData()->SetScalars(scalars);
  auto* dst = static_cast<unsigned char*>(scalars->GetVoidPointer(0));

  const std::uint64_t chunk = std::uint64_t(1) << 24;
  std::uint64_t done = 0;
  while (done < h.VoxelBytes)
  {
    const unsigned want = static_cast<unsigned>(std::min(chunk, h.VoxelBytes - done));
    const long long n = in.Read(dst + done, done, want);
    if (n < 0)
    {
      vtkErrorMacro(<< in.Name() << ": read error (corrupt gzip stream?) after " << done
                    << " bytes of voxels");
      output->Initialize();
      return 0;
    }
    done += static_cast<std::uint64_t>(n);
    if (static_cast<unsigned long long>(n) < want)
    {
      break;
    }
    this->UpdateProgress(static_cast<double>(done) / static_cast<double>(h.VoxelBytes));
  }
  if (done < h.VoxelBytes)
  {
    vtkErrorMacro(<< in.Name() << ": truncated: expected " << h.VoxelBytes
                  << " bytes of voxels, found " << done);
    output->Initialize();
    return 0;
  }
  const bool hostBig =
#ifdef VTK_WORDS_BIGENDIAN
    true;
#else
    false;
#endif
  if (h.BytesPerValue > 1 && h.BigEndian != hostBig)
  {
    const vtkIdType count = static_cast<vtkIdType>(h.VoxelBytes / h.BytesPerValue);
    vtkByteSwap::SwapVoidRange(dst, count, h.BytesPerValue);
  }
  this->UpdateProgress(1.0);
  return 1;
}

void vtkHSSINRReader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "MemoryBuffer: " << this->MemoryBuffer << " (" << this->MemoryBufferLength
     << " bytes)\n";
  os << indent << "HeaderSize: " << this->HeaderSize << "\n";
}
