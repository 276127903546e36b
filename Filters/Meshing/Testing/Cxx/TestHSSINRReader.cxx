// vtkHSSINRReader on small synthetic INRIA files: values, spacing, byte
// order, multi-block headers, gzip; errors on truncated, malformed and huge
// files and on a failed allocation.
#include "hssMeshingTestUtil.h"
#include "vtkHSSINRReader.h"
#include <gtest/gtest.h>

#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkSmartPointer.h"
#include "vtk_zlib.h"

#include <sys/resource.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) ||                         \
  __has_feature(memory_sanitizer)
#define HSS_HAS_SANITIZER 1
#endif
#endif
#ifndef HSS_HAS_SANITIZER
#define HSS_HAS_SANITIZER 0
#endif

namespace
{
using hss::meshing::test::Errors;

/// A header of `blocks` * 256 bytes with the given KEY=VALUE lines.
std::string Header(const std::string& fields, int blocks = 1)
{
  std::string h = "#INRIMAGE-4#{\n" + fields;
  const std::string end = "##}\n";
  h.append(static_cast<size_t>(blocks) * 256 - h.size() - end.size(), '\n');
  return h + end;
}

void WriteFile(const std::string& path, const std::string& bytes)
{
  std::ofstream f(path, std::ios::binary);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

void WriteGz(const std::string& path, const std::string& bytes)
{
  gzFile f = gzopen(path.c_str(), "wb");
  gzwrite(f, bytes.data(), static_cast<unsigned>(bytes.size()));
  gzclose(f);
}

/// 5 x 4 x 3 voxels with value x + 10 y + 100 z, as 16-bit big-endian.
std::string BigEndianShorts()
{
  std::string v;
  for (int z = 0; z < 3; ++z)
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 5; ++x)
      {
        const std::uint16_t s = static_cast<std::uint16_t>(x + 10 * y + 100 * z);
        v.push_back(static_cast<char>(s >> 8));
        v.push_back(static_cast<char>(s & 0xff));
      }
  return v;
}

/// Reads `path` expecting success; null (and a message) on any error.
vtkSmartPointer<vtkHSSINRReader> ReadOk(const std::string& path)
{
  auto r = vtkSmartPointer<vtkHSSINRReader>::New();
  Errors e(r);
  r->SetFileName(path.c_str());
  r->Update();
  if (e.Any())
  {
    std::cerr << path << ": unexpected failure: " << e.Message() << "\n";
    return nullptr;
  }
  return r;
}

#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__) && !HSS_HAS_SANITIZER
/// The address space this process uses (VmSize), 0 if unknown.
std::uint64_t VirtualMemoryBytes()
{
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
  {
    if (line.compare(0, 7, "VmSize:") == 0)
    {
      return std::strtoull(line.c_str() + 7, nullptr, 10) * 1024;
    }
  }
  return 0;
}
#endif

/// Reads `path`; returns the error message ("" if none).
std::string ReadExpectingError(const std::string& path)
{
  vtkNew<vtkHSSINRReader> r;
  Errors e(r);
  r->SetFileName(path.c_str());
  r->Update();
  if (!e.Any())
  {
    return "";
  }
  if (r->GetOutput()->GetNumberOfPoints() != 0)
  {
    return "(output not empty after an error)";
  }
  return e.Message().empty() ? "(executive error only)" : e.Message();
}

bool Contains(const std::string& s, const std::string& part)
{
  if (s.find(part) == std::string::npos)
  {
    std::cerr << "message \"" << s << "\" does not name \"" << part << "\"\n";
    return false;
  }
  return true;
}
}

TEST(INRReader, SyntheticFiles)
{
  std::string dir = std::string(HSS_MESHING_TEST_DIR);
  ASSERT_TRUE(!dir.empty());
  dir += "/TestHSSINRReader_";

  const std::string fields16 =
    "XDIM=5\nYDIM=4\nZDIM=3\nVDIM=1\nTYPE=unsigned fixed\nPIXSIZE=16 bits\nSCALE=2**0\n"
    "CPU=sun\nVX=0.5\nVY=0.25\nVZ=2\n";

  // 1. Big-endian 16-bit voxels, plain file.
  {
    const std::string path = dir + "u16.inr";
    WriteFile(path, Header(fields16) + BigEndianShorts());
    ASSERT_TRUE(vtkHSSINRReader::CanReadFile(path.c_str()) == 1);
    vtkSmartPointer<vtkHSSINRReader> r = ReadOk(path);
    ASSERT_TRUE(r != nullptr);
    vtkImageData* im = r->GetOutput();
    int dims[3];
    im->GetDimensions(dims);
    ASSERT_TRUE(dims[0] == 5 && dims[1] == 4 && dims[2] == 3);
    double sp[3];
    im->GetSpacing(sp);
    ASSERT_TRUE(sp[0] == 0.5 && sp[1] == 0.25 && sp[2] == 2.0);
    ASSERT_TRUE(im->GetScalarType() == VTK_UNSIGNED_SHORT);
    ASSERT_TRUE(r->GetHeaderSize() == 256);
    for (int z = 0; z < 3; ++z)
      for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 5; ++x)
        {
          ASSERT_TRUE(im->GetScalarComponentAsDouble(x, y, z, 0) == x + 10 * y + 100 * z);
        }
  }

  // 2. The same, gzip-compressed.
  {
    const std::string path = dir + "u16.inr.gz";
    WriteGz(path, Header(fields16) + BigEndianShorts());
    ASSERT_TRUE(vtkHSSINRReader::CanReadFile(path.c_str()) == 1);
    vtkSmartPointer<vtkHSSINRReader> r = ReadOk(path);
    ASSERT_TRUE(r != nullptr);
    ASSERT_TRUE(r->GetOutput()->GetScalarComponentAsDouble(4, 3, 2, 0) == 234.0);
  }

  // 3. Little-endian float with two components and a 512-byte header.
  {
    const std::string path = dir + "f32.inr";
    std::string voxels;
    for (int i = 0; i < 2 * 3 * 1 * 2; ++i)
    {
      const float f = 0.5f * static_cast<float>(i) - 1.0f;
      char b[4];
      std::memcpy(b, &f, 4); // this machine is little-endian, like CPU=pc
      voxels.append(b, 4);
    }
    WriteFile(path,
      Header("XDIM=2\nYDIM=3\nZDIM=1\nVDIM=2\nTYPE=float\nPIXSIZE=32 bits\nCPU=pc\n"
             "VX=1.5\nVY=1.5\nVZ=3\n#a comment\n",
        2) +
        voxels);
    vtkSmartPointer<vtkHSSINRReader> r = ReadOk(path);
    ASSERT_TRUE(r != nullptr);
    vtkImageData* im = r->GetOutput();
    ASSERT_TRUE(r->GetHeaderSize() == 512);
    ASSERT_TRUE(im->GetScalarType() == VTK_FLOAT);
    ASSERT_TRUE(im->GetNumberOfScalarComponents() == 2);
    ASSERT_TRUE(im->GetSpacing()[2] == 3.0);
    // voxel (1, 2, 0) is voxel 5: components 10 and 11.
    ASSERT_TRUE(im->GetScalarComponentAsDouble(1, 2, 0, 0) == 4.0);
    ASSERT_TRUE(im->GetScalarComponentAsDouble(1, 2, 0, 1) == 4.5);
  }

  // 4. Signed 8-bit.
  {
    const std::string path = dir + "s8.inr";
    WriteFile(path,
      Header("XDIM=2\nYDIM=1\nZDIM=1\nTYPE=signed fixed\nPIXSIZE=8 bits\nCPU=decm\n") +
        std::string("\xfe\x07", 2));
    vtkSmartPointer<vtkHSSINRReader> r = ReadOk(path);
    ASSERT_TRUE(r != nullptr);
    ASSERT_TRUE(r->GetOutput()->GetScalarType() == VTK_SIGNED_CHAR);
    ASSERT_TRUE(r->GetOutput()->GetScalarComponentAsDouble(0, 0, 0, 0) == -2.0);
    ASSERT_TRUE(r->GetOutput()->GetScalarComponentAsDouble(1, 0, 0, 0) == 7.0);
    ASSERT_TRUE(r->GetOutput()->GetSpacing()[0] == 1.0); // VX absent: 1
  }

  // 5. Truncated voxels (plain and gzip): the error gives both sizes.
  {
    const std::string voxels = BigEndianShorts().substr(0, 50);
    WriteFile(dir + "trunc.inr", Header(fields16) + voxels);
    WriteGz(dir + "trunc.inr.gz", Header(fields16) + voxels);
    for (const char* name : { "trunc.inr", "trunc.inr.gz" })
    {
      const std::string msg = ReadExpectingError(dir + name);
      ASSERT_TRUE(Contains(msg, "truncated: expected 120 bytes of voxels, found 50"));
    }
  }

  // 6. Malformed headers.
  {
    struct Case
    {
      const char* Name;
      std::string Bytes;
      const char* Expect;
    };
    std::string noEnd = "#INRIMAGE-4#{\nXDIM=2\nYDIM=1\nZDIM=1\n";
    noEnd.append(512 - noEnd.size(), '\n');
    const Case cases[] = {
      { "magic.inr", std::string("P5\n2 2\n255\n") + std::string(300, 'x'), "not an INRIA image" },
      { "shorthdr.inr", "#INRIMAGE-4#{\nXDIM=2\n", "truncated header" },
      { "noend.inr", noEnd, "no \"##}\" end marker" },
      { "type.inr", Header("XDIM=2\nYDIM=1\nZDIM=1\nTYPE=complex\nPIXSIZE=8 bits\n") + "ab",
        "unknown TYPE=complex" },
      { "nox.inr", Header("YDIM=1\nZDIM=1\nTYPE=float\nPIXSIZE=32 bits\n") + "abcd",
        "XDIM is missing" },
      { "negdim.inr", Header("XDIM=-4\nYDIM=1\nZDIM=1\nTYPE=float\n") + "abcd", "XDIM=-4" },
      { "bits.inr", Header("XDIM=1\nYDIM=1\nZDIM=1\nTYPE=float\nPIXSIZE=16 bits\n") + "ab",
        "PIXSIZE=16 bits is not supported" },
      { "cpu.inr", Header("XDIM=1\nYDIM=1\nZDIM=1\nTYPE=float\nCPU=vax\n") + "abcd",
        "unknown CPU=vax" },
      { "vx.inr", Header("XDIM=1\nYDIM=1\nZDIM=1\nTYPE=float\nVX=abc\n") + "abcd",
        "VX=abc is not a positive voxel size" },
      { "line.inr", Header("XDIM=1\nYDIM 1\n") + "abcd", "expected KEY=VALUE" },
    };
    for (const Case& c : cases)
    {
      WriteFile(dir + c.Name, c.Bytes);
      const std::string msg = ReadExpectingError(dir + c.Name);
      std::cout << c.Name << ": " << msg << "\n";
      ASSERT_TRUE(Contains(msg, c.Expect));
    }
    ASSERT_TRUE(vtkHSSINRReader::CanReadFile((dir + "magic.inr").c_str()) == 0);
  }

  // 7. Huge headers: the voxel byte count of XDIM*YDIM*ZDIM*VDIM*bytes is
  // checked (2^20 cubed x 16 x 8 bytes is 2^67, 0 once wrapped to 64 bits),
  // and beyond the reader's cap it is an error that names the dimensions.
  {
    struct Case
    {
      const char* Name;
      const char* Fields;
      const char* Expect;
    };
    const Case cases[] = {
      { "wrap.inr",
        "XDIM=1048576\nYDIM=1048576\nZDIM=1048576\nVDIM=16\nTYPE=float\nPIXSIZE=64 bits\n",
        "XDIM=1048576 YDIM=1048576 ZDIM=1048576 VDIM=16" },
      { "wrap1024.inr",
        "XDIM=1048576\nYDIM=1048576\nZDIM=1048576\nVDIM=1024\nTYPE=signed fixed\n"
        "PIXSIZE=64 bits\n",
        "VDIM=1024" },
      { "huge.inr",
        "XDIM=1048576\nYDIM=1048576\nZDIM=1048576\nVDIM=1\nTYPE=unsigned fixed\n"
        "PIXSIZE=8 bits\n",
        "XDIM=1048576 YDIM=1048576 ZDIM=1048576 VDIM=1" },
      { "overcap.inr",
        "XDIM=4096\nYDIM=4096\nZDIM=4096\nVDIM=1\nTYPE=unsigned fixed\nPIXSIZE=16 bits\n",
        "XDIM=4096 YDIM=4096 ZDIM=4096 VDIM=1" },
    };
    for (const Case& c : cases)
    {
      WriteFile(dir + c.Name, Header(c.Fields) + "abcdefgh");
      const std::string msg = ReadExpectingError(dir + c.Name);
      std::cout << c.Name << ": " << msg << "\n";
      ASSERT_TRUE(Contains(msg, c.Expect));
      ASSERT_TRUE(Contains(msg, "more than the reader's limit"));
    }
  }

  // 8. An allocation that fails (address space limited to what the process
  // uses plus 512 MiB, a 4 GiB image within the cap) is an error, not an
  // exception or an empty image. Sanitizers reserve address space: skipped.
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__) && !HSS_HAS_SANITIZER
  {
    const std::string path = dir + "alloc.inr";
    WriteFile(path,
      Header("XDIM=1024\nYDIM=1024\nZDIM=512\nVDIM=1\nTYPE=float\nPIXSIZE=64 bits\n") + "abcdefgh");
    rlimit old{};
    ASSERT_TRUE(getrlimit(RLIMIT_AS, &old) == 0);
    rlimit lim = old;
    const std::uint64_t limit = VirtualMemoryBytes() + (std::uint64_t(512) << 20);
    if (old.rlim_cur == RLIM_INFINITY || old.rlim_cur > limit)
    {
      lim.rlim_cur = static_cast<rlim_t>(limit);
    }
    ASSERT_TRUE(VirtualMemoryBytes() > 0 && setrlimit(RLIMIT_AS, &lim) == 0);
    std::string msg;
    try
    {
      msg = ReadExpectingError(path);
    }
    catch (...)
    {
      msg = "(exception)";
    }
    ASSERT_TRUE(setrlimit(RLIMIT_AS, &old) == 0);
    std::cout << "alloc.inr: " << msg << "\n";
    ASSERT_TRUE(Contains(msg, "cannot allocate 4294967296 bytes"));
    ASSERT_TRUE(Contains(msg, "XDIM=1024 YDIM=1024 ZDIM=512 VDIM=1"));
  }
#endif

  // 9. Missing file and no file name.
  {
    ASSERT_TRUE(vtkHSSINRReader::CanReadFile((dir + "absent.inr").c_str()) == 0);
    ASSERT_TRUE(Contains(ReadExpectingError(dir + "absent.inr"), "cannot open"));
    vtkNew<vtkHSSINRReader> r;
    Errors e(r);
    r->Update();
    ASSERT_TRUE(e.Any() && Contains(e.Message(), "no file name set"));
  }

  // 10. Found by hss.meshing.fuzz.INRReader: a reader whose header fails
  // after a good update kept the earlier image as its output (RequestData,
  // which empties it, does not run after RequestInformation fails).
  {
    WriteFile(dir + "good.inr",
      Header("XDIM=5\nYDIM=4\nZDIM=3\nTYPE=unsigned fixed\n"
             "PIXSIZE=16 bits\nCPU=sun\n") +
        BigEndianShorts());
    vtkNew<vtkHSSINRReader> r;
    Errors e(r);
    r->SetFileName((dir + "good.inr").c_str());
    r->Update();
    ASSERT_TRUE(!e.Any() && r->GetOutput()->GetNumberOfPoints() == 60);
    r->SetFileName((dir + "cpu.inr").c_str());
    r->Update();
    ASSERT_TRUE(e.Any() && Contains(e.Message(), "unknown CPU=vax"));
    ASSERT_TRUE(r->GetOutput()->GetNumberOfPoints() == 0);
    ASSERT_TRUE(r->GetOutput()->GetPointData()->GetScalars() == nullptr);
  }

  // 11. From memory: the same image as the file, a truncated buffer an
  // error before any allocation, a NUL inside a value malformed.
  {
    const std::string bytes = Header("XDIM=5\nYDIM=4\nZDIM=3\nTYPE=unsigned fixed\n"
                                     "PIXSIZE=16 bits\nCPU=sun\nVX=0.5\n") +
      BigEndianShorts();
    vtkNew<vtkHSSINRReader> r;
    Errors e(r);
    r->SetFileName((dir + "absent.inr").c_str()); // the buffer wins
    r->SetMemoryBuffer(bytes.data(), static_cast<vtkIdType>(bytes.size()));
    r->Update();
    ASSERT_TRUE(!e.Any());
    vtkImageData* im = r->GetOutput();
    ASSERT_TRUE(im->GetNumberOfPoints() == 60 && im->GetSpacing()[0] == 0.5);
    ASSERT_TRUE(im->GetScalarComponentAsDouble(4, 3, 2, 0) == 234.0); // x + 10 y + 100 z
    r->SetMemoryBuffer(bytes.data(), static_cast<vtkIdType>(bytes.size() - 1));
    r->Update();
    ASSERT_TRUE(e.Any() && Contains(e.Message(), "memory buffer: truncated: expected 120 bytes"));
    ASSERT_TRUE(Contains(e.Message(), "found 119"));
    e.Clear();
    std::string nul = Header(std::string("XDIM=5\0\nYDIM=1\nZDIM=1\nTYPE=float\n", 33)) + "abcd";
    r->SetMemoryBuffer(nul.data(), static_cast<vtkIdType>(nul.size()));
    r->Update();
    ASSERT_TRUE(e.Any() && Contains(e.Message(), "XDIM=5\\x00 is not a positive voxel count"));
    e.Clear();
    r->SetMemoryBuffer(nullptr, 0); // back to the file
    r->Update();
    ASSERT_TRUE(e.Any() && Contains(e.Message(), "cannot open"));
  }
}
