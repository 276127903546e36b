// Fuzz test of the INRIA image reader: hss::meshing::ParseINRHeader on
// mutants of valid images (headers of one and two blocks, 8- to 64-bit
// values, both byte orders, with their voxels), and vtkHSSINRReader reading
// every fourth mutant from memory. Oracles computed here: an accepted header
// ends on a block boundary after its "##}" marker, holds the last XDIM..VDIM
// line's values, and its voxel byte count is the product of dims,
// components and the VTK type's size (in 128-bit arithmetic) within the
// cap; the reader succeeds exactly when the header is accepted and the
// voxels are all there, then gives an image of those dims whose values are
// the bytes after the header (byte-swapped for sun/sgi), else fails with an
// error and an empty image; every sixteenth input read from a file gives the
// same message and image as from memory.
#include "hssFuzz.h"
#include "hssINRHeader.h"
#include "hssMeshingTestUtil.h"
#include "vtkHSSINRReader.h"

#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"

#include <sys/mman.h>
#include <unistd.h>

#include <cctype>
#include <cstring>

namespace
{
using hss::meshing::INRHeader;

std::string Image(const std::string& fields, const std::string& voxels, int blocks = 1)
{
  std::string h = "#INRIMAGE-4#{\n" + fields;
  const std::string end = "##}\n";
  h += std::string(static_cast<size_t>(blocks) * 256 - h.size() - end.size(), '\n') + end;
  return h + voxels;
}

std::string Ramp(size_t n)
{
  std::string v(n, '\0');
  for (size_t i = 0; i < n; ++i)
    v[i] = static_cast<char>(i * 37 + 11);
  return v;
}

/// The value of the last line KEY=... of the header body, -1 if none.
long long LastValue(const std::string& body, const char* key)
{
  long long v = -1;
  std::istringstream in(body);
  std::string line;
  while (std::getline(in, line))
  {
    const size_t eq = line.find('=');
    if (eq == std::string::npos)
      continue;
    std::string k = line.substr(0, eq);
    k.erase(0, k.find_first_not_of(" \t\r\v\f"));
    k.erase(k.find_last_not_of(" \t\r\v\f") + 1);
    if (k == key)
      v = std::strtoll(line.c_str() + eq + 1, nullptr, 10);
  }
  return v;
}

void CheckHeader(const std::string& in, const INRHeader& h)
{
  const size_t marker = in.find("##}");
  if (h.HeaderSize % 256 != 0 || marker == std::string::npos || marker + 3 > size_t(h.HeaderSize) ||
    size_t(h.HeaderSize) > marker + 3 + 255 || size_t(h.HeaderSize) > in.size() ||
    h.HeaderSize > 64 * 256)
    hss::fuzz::Fail(
      "header size " + std::to_string(h.HeaderSize) + " for a marker at " + std::to_string(marker));
  const std::string body = in.substr(13, marker == std::string::npos ? 0 : marker - 13);
  const char* keys[4] = { "XDIM", "YDIM", "ZDIM", "VDIM" };
  const int got[4] = { h.Dims[0], h.Dims[1], h.Dims[2], h.Components };
  for (int a = 0; a < 4; ++a)
  {
    const long long want = LastValue(body, keys[a]);
    if (got[a] != (a == 3 && want < 0 ? 1 : want))
      hss::fuzz::Fail(std::string(keys[a]) + " is " + std::to_string(got[a]) + ", the text says " +
        std::to_string(want));
  }
  const int typeSize = vtkDataArray::GetDataTypeSize(h.ScalarType);
  unsigned __int128 bytes = typeSize;
  for (int a = 0; a < 4; ++a)
    bytes *= static_cast<unsigned>(got[a]);
  if (typeSize != h.BytesPerValue || bytes != h.VoxelBytes || bytes > (std::uint64_t(1) << 36))
    hss::fuzz::Fail("voxel bytes " + std::to_string(h.VoxelBytes) + " for " +
      std::to_string(typeSize) + "-byte values");
  for (double s : h.Spacing)
    if (!(s > 0) || !std::isfinite(s))
      hss::fuzz::Fail("spacing " + std::to_string(s));
}

/// The error message after `name` (its text without VTK's prefix), "" if none.
std::string After(const std::string& message, const std::string& name)
{
  const size_t at = message.find(name);
  std::string m = at == std::string::npos ? message : message.substr(at + name.size());
  m.erase(m.find_last_not_of(" \n") + 1);
  return m;
}

void CheckImage(const std::string& in, const INRHeader& h, vtkImageData* im)
{
  int dims[3];
  im->GetDimensions(dims);
  vtkDataArray* s = im->GetPointData()->GetScalars();
  if (dims[0] != h.Dims[0] || dims[1] != h.Dims[1] || dims[2] != h.Dims[2] || !s ||
    s->GetNumberOfComponents() != h.Components || s->GetDataType() != h.ScalarType)
  {
    hss::fuzz::Fail("the image is not of the header's dims, components and type");
    return;
  }
  const auto* got = static_cast<const unsigned char*>(s->GetVoidPointer(0));
  const unsigned char* raw = reinterpret_cast<const unsigned char*>(in.data()) + h.HeaderSize;
  const int b = h.BytesPerValue;
  for (std::uint64_t i = 0; i < h.VoxelBytes; ++i)
  {
    const std::uint64_t value = i / b, byte = i % b;
    const std::uint64_t from = h.BigEndian ? value * b + (b - 1 - byte) : i;
    if (got[i] != raw[from])
    {
      hss::fuzz::Fail("voxel byte " + std::to_string(i) + " is not the file's");
      return;
    }
  }
}
} // namespace

int main(int argc, char* argv[])
{
  const auto opt = hss::fuzz::ParseArgs(argc, argv);
  vtkNew<vtkHSSINRReader> reader;
  hss::meshing::test::Errors errors(reader);
  std::uint64_t count = 0, readerRuns = 0, images = 0, fileRuns = 0;
  const int fd = memfd_create("hss-inr-fuzz", 0);
  if (fd < 0)
  {
    std::perror("memfd_create");
    return 2;
  }
  const std::string path = "/proc/self/fd/" + std::to_string(fd);
  const int rc = hss::fuzz::Run("inr", opt,
    { Image("XDIM=3\nYDIM=2\nZDIM=2\nTYPE=unsigned fixed\nPIXSIZE=8 bits\nCPU=decm\nVX=0.5\n"
            "VY=0.25\nVZ=2\n",
        Ramp(12)),
      Image("XDIM=2\nYDIM=2\nZDIM=1\nVDIM=2\nTYPE=float\nCPU=pc\n", Ramp(32), 2),
      Image("XDIM=2\nYDIM=1\nZDIM=3\nTYPE=signed fixed\nPIXSIZE=16 bits\nCPU=sgi\n"
            "#comment\nSCALE=2**0\n",
        Ramp(12)),
      Image("XDIM=1\nYDIM=2\nZDIM=1\nVDIM=3\nTYPE=float\nPIXSIZE=64 bits\nCPU=sun\nVX=1e-3\n",
        Ramp(48)),
      Image("XDIM=2\nYDIM=2\nZDIM=2\nTYPE=unsigned fixed\nPIXSIZE=32 bits\nCPU=alpha\n", Ramp(32)),
      Image("XDIM=1\nYDIM=1\nZDIM=1\nTYPE=signed fixed\nPIXSIZE=64 bits\n", Ramp(8)) },
    { "#INRIMAGE-4#{\n", "##}\n", "XDIM=", "YDIM=", "ZDIM=", "VDIM=", "TYPE=", "PIXSIZE=", "CPU=",
      "VX=", "unsigned fixed", "signed fixed", "float", " bits", "decm", "sun", "sgi", "=",
      std::string(256, '\n'), std::string(255, ' ') },
    [&](const std::string& in)
    {
      INRHeader h;
      std::string error;
      const bool ok = hss::meshing::ParseINRHeader(in.data(), in.size(), h, error);
      if (ok)
        CheckHeader(in, h);
      else if (error.empty())
        hss::fuzz::Fail("rejected without an error");
      if (count++ % 4 != 0)
        return ok;
      // The reader, on a buffer of exactly the input's size (ASan sees reads past it).
      ++readerRuns;
      std::vector<char> buf(in.begin(), in.end());
      errors.Clear();
      reader->SetMemoryBuffer(buf.empty() ? "" : buf.data(), static_cast<vtkIdType>(buf.size()));
      reader->Update();
      vtkImageData* im = reader->GetOutput();
      const bool complete = ok && in.size() - h.HeaderSize >= h.VoxelBytes;
      if (complete != !errors.Any())
        hss::fuzz::Fail(std::string("the reader ") + (errors.Any() ? "failed: " : "succeeded") +
          errors.Message() + " on a " + (complete ? "complete" : "bad or truncated") + " image");
      else if (complete)
      {
        ++images;
        CheckImage(in, h, im);
      }
      else if (im->GetNumberOfPoints() != 0 || errors.Message().empty())
        hss::fuzz::Fail("a failed read left an image or no message");
      reader->SetMemoryBuffer(nullptr, 0);
      if (count % 16 != 1)
        return ok;
      // Every sixteenth: the same bytes as a file (a memfd; the block-wise
      // gzread of the header, the chunked read of the voxels) must give the
      // same outcome, message and image as memory.
      ++fileRuns;
      const std::string memoryMessage = After(errors.Message(), "memory buffer: ");
      vtkNew<vtkImageData> fromMemory;
      fromMemory->DeepCopy(im);
      if (::ftruncate(fd, 0) != 0 ||
        ::pwrite(fd, in.data(), in.size(), 0) != static_cast<ssize_t>(in.size()))
      {
        hss::fuzz::Fail("cannot write the memfd");
        return ok;
      }
      errors.Clear();
      reader->SetFileName(path.c_str());
      reader->Update();
      const std::string fileMessage = After(errors.Message(), path + ": ");
      if (fileMessage != memoryMessage)
        hss::fuzz::Fail("the file gives '" + fileMessage + "', memory '" + memoryMessage + "'");
      else if (complete)
      {
        vtkDataArray* a = fromMemory->GetPointData()->GetScalars();
        vtkDataArray* b = reader->GetOutput()->GetPointData()->GetScalars();
        if (!b || reader->GetOutput()->GetNumberOfPoints() != fromMemory->GetNumberOfPoints() ||
          std::memcmp(a->GetVoidPointer(0), b->GetVoidPointer(0), h.VoxelBytes) != 0)
          hss::fuzz::Fail("the file's image is not memory's");
      }
      reader->SetFileName(nullptr);
      return ok;
    });
  ::close(fd);
  std::printf("inr: the reader read %llu inputs from memory, %llu of them complete images, "
              "%llu also from a file\n",
    static_cast<unsigned long long>(readerRuns), static_cast<unsigned long long>(images),
    static_cast<unsigned long long>(fileRuns));
  if (opt.Iterations >= 1000 && images < readerRuns / 100)
  {
    std::printf("  FAIL fewer than 1 %% of the reader's inputs were complete images\n");
    return 1;
  }
  return rc;
}
