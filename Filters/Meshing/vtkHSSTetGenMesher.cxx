#include "vtkHSSTetGenMesher.h"

#include "hssMeshQuality.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGrid.h"

#include <tetgen.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

vtkStandardNewMacro(vtkHSSTetGenMesher);

namespace
{
/// What a TetGen run sends back (in this process or through the pipe).
struct TetGenResult
{
  enum Status : std::int32_t
  {
    Ok = 0,
    Intersecting = 1,     ///< the "d" check found intersecting faces
    TetGenError = 2,      ///< TetGen threw an error code
    UnknownException = 3, ///< TetGen threw something else
    Empty = 4             ///< TetGen returned no tetrahedra
  };
  std::int32_t StatusCode = Ok;
  std::int32_t TetGenCode = 0;
  std::int64_t IntersectingFaces = 0;
  std::vector<double> Points;
  std::vector<std::int32_t> Tets;
};

const char* TetGenCodeText(int code)
{
  switch (code)
  {
    case 1:
      return "out of memory";
    case 2:
      return "internal error";
    case 3:
      return "self-intersection detected";
    case 4:
      return "a very small input feature size (tolerance -T)";
    case 5:
      return "two very close input facets";
    case 10:
      return "input error";
    default:
      return "unknown error";
  }
}

/// The input, compacted to the points triangles use.
struct Surface
{
  std::vector<double> Points; // xyz
  std::vector<std::array<int, 3>> Triangles;
};

void FillTetGenInput(const Surface& s, tetgenio& in)
{
  in.firstnumber = 0;
  in.numberofpoints = static_cast<int>(s.Points.size() / 3);
  in.pointlist = new REAL[s.Points.size()];
  std::copy(s.Points.begin(), s.Points.end(), in.pointlist);
  in.numberoffacets = static_cast<int>(s.Triangles.size());
  in.facetlist = new tetgenio::facet[s.Triangles.size()];
  for (size_t i = 0; i < s.Triangles.size(); ++i)
  {
    tetgenio::facet& f = in.facetlist[i];
    tetgenio::init(&f);
    f.numberofpolygons = 1;
    f.polygonlist = new tetgenio::polygon[1];
    tetgenio::init(&f.polygonlist[0]);
    f.polygonlist[0].numberofvertices = 3;
    f.polygonlist[0].vertexlist = new int[3];
    std::copy(s.Triangles[i].begin(), s.Triangles[i].end(), f.polygonlist[0].vertexlist);
  }
}

/// Runs the self-intersection check (if asked) and then the meshing. Never
/// throws; a crash inside TetGen is not caught here (see RunInChild).
TetGenResult RunTetGen(const Surface& s, const std::string& switches, double maxVolume,
  double ratio, double minDihedral, bool checkIntersections)
{
  TetGenResult r;
  try
  {
    if (checkIntersections)
    {
      tetgenio in, out;
      FillTetGenInput(s, in);
      tetgenbehavior b;
      char sw[] = "dQz";
      b.parse_commandline(sw);
      tetrahedralize(&b, &in, &out);
      if (out.numberoftrifaces > 0)
      {
        r.StatusCode = TetGenResult::Intersecting;
        r.IntersectingFaces = out.numberoftrifaces;
        return r;
      }
    }
    tetgenio in, out;
    FillTetGenInput(s, in);
    tetgenbehavior b;
    std::vector<char> sw(switches.begin(), switches.end());
    sw.push_back('\0');
    b.parse_commandline(sw.data());
    // The exact values, not their printed form.
    if (maxVolume > 0.0)
    {
      b.fixedvolume = 1;
      b.maxvolume = maxVolume;
    }
    if (ratio > 0.0)
    {
      b.minratio = ratio;
    }
    if (minDihedral > 0.0)
    {
      b.mindihedral = minDihedral;
    }
    tetrahedralize(&b, &in, &out);
    if (out.numberoftetrahedra <= 0 || out.numberofcorners < 4)
    {
      r.StatusCode = TetGenResult::Empty;
      return r;
    }
    r.Points.assign(out.pointlist, out.pointlist + 3 * static_cast<size_t>(out.numberofpoints));
    r.Tets.resize(4 * static_cast<size_t>(out.numberoftetrahedra));
    for (int t = 0; t < out.numberoftetrahedra; ++t)
    {
      for (int k = 0; k < 4; ++k)
      {
        r.Tets[4 * t + k] = out.tetrahedronlist[t * out.numberofcorners + k] - out.firstnumber;
      }
    }
  }
  catch (int code)
  {
    r = TetGenResult();
    r.StatusCode = TetGenResult::TetGenError;
    r.TetGenCode = code;
  }
  catch (...)
  {
    r = TetGenResult();
    r.StatusCode = TetGenResult::UnknownException;
  }
  return r;
}

bool WriteAll(int fd, const void* data, size_t n)
{
  const char* p = static_cast<const char*>(data);
  while (n > 0)
  {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR)
    {
      continue;
    }
    if (w <= 0)
    {
      return false;
    }
    p += w;
    n -= static_cast<size_t>(w);
  }
  return true;
}

void Serialize(const TetGenResult& r, int fd)
{
  const std::int64_t head[5] = { r.StatusCode, r.TetGenCode, r.IntersectingFaces,
    static_cast<std::int64_t>(r.Points.size()), static_cast<std::int64_t>(r.Tets.size()) };
  if (WriteAll(fd, head, sizeof(head)) &&
    WriteAll(fd, r.Points.data(), r.Points.size() * sizeof(double)))
  {
    WriteAll(fd, r.Tets.data(), r.Tets.size() * sizeof(std::int32_t));
  }
}

bool Deserialize(const std::vector<char>& buf, TetGenResult& r)
{
  std::int64_t head[5];
  if (buf.size() < sizeof(head))
  {
    return false;
  }
  std::memcpy(head, buf.data(), sizeof(head));
  if (head[3] < 0 || head[4] < 0 ||
    buf.size() !=
      sizeof(head) + static_cast<size_t>(head[3]) * sizeof(double) +
        static_cast<size_t>(head[4]) * sizeof(std::int32_t))
  {
    return false;
  }
  r.StatusCode = static_cast<std::int32_t>(head[0]);
  r.TetGenCode = static_cast<std::int32_t>(head[1]);
  r.IntersectingFaces = head[2];
  r.Points.resize(static_cast<size_t>(head[3]));
  r.Tets.resize(static_cast<size_t>(head[4]));
  const char* p = buf.data() + sizeof(head);
  std::memcpy(r.Points.data(), p, r.Points.size() * sizeof(double));
  std::memcpy(
    r.Tets.data(), p + r.Points.size() * sizeof(double), r.Tets.size() * sizeof(std::int32_t));
  return true;
}

/// The last non-empty line TetGen printed (for the error message).
std::string LastLine(int fd)
{
  std::string text;
  char buf[4096];
  off_t off = 0;
  for (;;)
  {
    const ssize_t n = ::pread(fd, buf, sizeof(buf), off);
    if (n <= 0)
    {
      break;
    }
    text.append(buf, static_cast<size_t>(n));
    off += n;
    if (text.size() > (1u << 20))
    {
      text.erase(0, text.size() - 4096);
    }
  }
  for (char& c : text)
  {
    if ((c < 32 || c == 127) && c != '\n')
    {
      c = ' ';
    }
  }
  std::istringstream lines(text);
  std::string line, last;
  while (std::getline(lines, line))
  {
    if (line.find_first_not_of(" \t\r") != std::string::npos)
    {
      last = line;
    }
  }
  return last;
}

double Now()
{
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// Runs RunTetGen in a forked child; a crash, exit() or time-out becomes a
/// message in `err` (empty on success).
TetGenResult RunInChild(const Surface& s, const std::string& switches, double maxVolume,
  double ratio, double minDihedral, bool checkIntersections, double timeLimit,
  vtkHSSTetGenMesher* self, std::string& err)
{
  TetGenResult r;
  int fds[2];
  if (::pipe(fds) != 0)
  {
    err = std::string("cannot create a pipe for the TetGen process: ") + std::strerror(errno);
    return r;
  }
  // TetGen's console output goes to an anonymous file, read after the run.
  FILE* log = std::tmpfile();
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0)
  {
    err = std::string("cannot fork the TetGen process: ") + std::strerror(errno);
    ::close(fds[0]);
    ::close(fds[1]);
    if (log)
    {
      std::fclose(log);
    }
    return r;
  }
  if (pid == 0)
  {
    // A crash must end the child plainly (no handler of the parent's, such
    // as vtkLogger's stack trace printer, runs).
    for (int sig : { SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT })
    {
      ::signal(sig, SIG_DFL);
    }
    ::close(fds[0]);
    const int logfd = log ? fileno(log) : ::open("/dev/null", O_WRONLY);
    std::setvbuf(stdout, nullptr, _IONBF, 0);
    ::dup2(logfd, STDOUT_FILENO);
    ::dup2(logfd, STDERR_FILENO);
    const TetGenResult cr =
      RunTetGen(s, switches, maxVolume, ratio, minDihedral, checkIntersections);
    Serialize(cr, fds[1]);
    ::close(fds[1]);
    ::_exit(0);
  }
  ::close(fds[1]);
  std::vector<char> buf;
  char chunk[1 << 16];
  const double start = Now();
  bool timedOut = false;
  for (;;)
  {
    pollfd p = { fds[0], POLLIN, 0 };
    const int pr = ::poll(&p, 1, 200);
    if (pr < 0 && errno == EINTR)
    {
      continue;
    }
    if (pr > 0)
    {
      const ssize_t n = ::read(fds[0], chunk, sizeof(chunk));
      if (n < 0 && errno == EINTR)
      {
        continue;
      }
      if (n <= 0)
      {
        break; // EOF: the child finished or died
      }
      buf.insert(buf.end(), chunk, chunk + n);
    }
    const double elapsed = Now() - start;
    if (timeLimit > 0.0 && elapsed > timeLimit)
    {
      ::kill(pid, SIGKILL);
      timedOut = true;
      break;
    }
    // Progress creeps towards 0.9 while TetGen runs (its own progress is unknown).
    self->UpdateProgress(0.2 + 0.7 * (1.0 - 1.0 / (1.0 + elapsed / 5.0)));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR)
  {
  }
  const std::string last = log ? LastLine(fileno(log)) : std::string();
  if (log)
  {
    std::fclose(log);
  }
  const std::string said = last.empty() ? "" : " (TetGen's last message: \"" + last + "\")";
  if (timedOut)
  {
    err = "TetGen did not finish within " + std::to_string(timeLimit) +
      " s on this surface and was stopped" + said;
  }
  else if (WIFSIGNALED(status))
  {
    const int sig = WTERMSIG(status);
    err = "TetGen crashed with signal " + std::to_string(sig) + " (" + strsignal(sig) +
      ") on this surface" + said;
  }
  else if (WIFEXITED(status) && WEXITSTATUS(status) != 0)
  {
    err = "TetGen exited with status " + std::to_string(WEXITSTATUS(status)) + " on this surface" +
      said;
  }
  else if (!Deserialize(buf, r))
  {
    err = "the TetGen process returned an incomplete result (" + std::to_string(buf.size()) +
      " bytes)" + said;
  }
  return r;
}
}

vtkHSSTetGenMesher::vtkHSSTetGenMesher() = default;
vtkHSSTetGenMesher::~vtkHSSTetGenMesher() = default;

int vtkHSSTetGenMesher::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
  return 1;
}

double vtkHSSTetGenMesher::GetEffectiveMaxTetVolume() const
{
  double v = this->MaxTetVolume > 0.0 ? this->MaxTetVolume : 0.0;
  if (this->TargetEdgeLength > 0.0)
  {
    const double l = this->TargetEdgeLength;
    const double regular = l * l * l / (6.0 * std::sqrt(2.0));
    v = v > 0.0 ? std::min(v, regular) : regular;
  }
  return v;
}

std::string vtkHSSTetGenMesher::BuildSwitches() const
{
  // p: the input is a surface (PLC); z: numbering from 0; Q: quiet.
  std::ostringstream sw;
  sw << "pz";
  if (this->RadiusEdgeRatio > 0.0)
  {
    sw << "q" << this->RadiusEdgeRatio;
    if (this->MinDihedralAngle > 0.0)
    {
      sw << "/" << this->MinDihedralAngle;
    }
  }
  const double v = this->GetEffectiveMaxTetVolume();
  if (v > 0.0)
  {
    sw << "a" << v;
  }
  if (this->PreserveSurface)
  {
    sw << "Y";
  }
  sw << "Q";
  return sw.str();
}

int vtkHSSTetGenMesher::Fail(const std::string& message)
{
  this->ErrorMessage = message;
  vtkErrorMacro(<< message);
  return 0;
}

int vtkHSSTetGenMesher::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkPolyData* input = vtkPolyData::GetData(inputVector[0], 0);
  vtkUnstructuredGrid* output = vtkUnstructuredGrid::GetData(outputVector, 0);
  output->Initialize();
  this->ErrorMessage.clear();
  this->NumberOfBoundaryEdges = 0;
  this->NumberOfNonManifoldEdges = 0;
  this->NumberOfIntersectingFaces = 0;
  this->Switches = this->BuildSwitches();

  if (!input || input->GetNumberOfPoints() == 0 || input->GetNumberOfPolys() == 0)
  {
    return this->Fail("empty input: the surface has no triangles");
  }
  if (input->GetNumberOfStrips() > 0)
  {
    return this->Fail(
      "the surface holds triangle strips: triangles only (apply vtkTriangleFilter)");
  }
  if (this->RadiusEdgeRatio > 0.0 && this->RadiusEdgeRatio < 1.0)
  {
    return this->Fail("RadiusEdgeRatio " + std::to_string(this->RadiusEdgeRatio) +
      " is below 1: TetGen's quality refinement would not terminate");
  }

  // Triangles only; compact the points to those the triangles use.
  Surface s;
  std::vector<int> map(static_cast<size_t>(input->GetNumberOfPoints()), -1);
  vtkIdType nonTriangles = 0, degenerateTriangles = 0;
  {
    auto it = vtk::TakeSmartPointer(input->GetPolys()->NewIterator());
    for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell())
    {
      vtkIdType n;
      const vtkIdType* ids;
      it->GetCurrentCell(n, ids);
      if (n != 3)
      {
        ++nonTriangles;
        continue;
      }
      if (ids[0] == ids[1] || ids[1] == ids[2] || ids[0] == ids[2])
      {
        ++degenerateTriangles;
        continue;
      }
      std::array<int, 3> tri;
      for (int k = 0; k < 3; ++k)
      {
        int& m = map[static_cast<size_t>(ids[k])];
        if (m < 0)
        {
          m = static_cast<int>(s.Points.size() / 3);
          double x[3];
          input->GetPoint(ids[k], x);
          s.Points.insert(s.Points.end(), x, x + 3);
        }
        tri[k] = m;
      }
      s.Triangles.push_back(tri);
    }
  }
  if (nonTriangles > 0)
  {
    return this->Fail("the surface is not triangles only: " + std::to_string(nonTriangles) +
      " polygons have other than 3 points (apply vtkTriangleFilter)");
  }
  if (degenerateTriangles > 0)
  {
    return this->Fail("the surface has " + std::to_string(degenerateTriangles) +
      " degenerate triangles (a point used twice; apply vtkCleanPolyData)");
  }
  const size_t nonFinite = static_cast<size_t>(
    std::count_if(s.Points.begin(), s.Points.end(), [](double v) { return !std::isfinite(v); }));
  if (nonFinite > 0)
  {
    return this->Fail(
      "the surface has " + std::to_string(nonFinite) + " NaN or infinite point coordinates");
  }

  // Closed and manifold: every edge used by exactly two triangles.
  {
    std::vector<std::uint64_t> edges;
    edges.reserve(3 * s.Triangles.size());
    for (const auto& t : s.Triangles)
    {
      for (int k = 0; k < 3; ++k)
      {
        const std::uint64_t a = static_cast<std::uint32_t>(t[k]);
        const std::uint64_t b = static_cast<std::uint32_t>(t[(k + 1) % 3]);
        edges.push_back(a < b ? (a << 32 | b) : (b << 32 | a));
      }
    }
    std::sort(edges.begin(), edges.end());
    for (size_t i = 0; i < edges.size();)
    {
      size_t j = i;
      while (j < edges.size() && edges[j] == edges[i])
      {
        ++j;
      }
      const size_t uses = j - i;
      if (uses == 1)
      {
        ++this->NumberOfBoundaryEdges;
      }
      else if (uses > 2)
      {
        ++this->NumberOfNonManifoldEdges;
      }
      i = j;
    }
  }
  if (this->NumberOfBoundaryEdges > 0 || this->NumberOfNonManifoldEdges > 0)
  {
    std::string msg;
    if (this->NumberOfBoundaryEdges > 0)
    {
      msg = "open surface: " + std::to_string(this->NumberOfBoundaryEdges) +
        " boundary edges (used by one triangle only); TetGen needs a closed surface";
    }
    if (this->NumberOfNonManifoldEdges > 0)
    {
      msg += std::string(msg.empty() ? "" : "; ") +
        "non-manifold surface: " + std::to_string(this->NumberOfNonManifoldEdges) +
        " non-manifold edges (used by more than two triangles)";
    }
    return this->Fail(msg);
  }
  this->UpdateProgress(0.1);

  // TetGen itself.
  const double maxVolume = this->GetEffectiveMaxTetVolume();
  TetGenResult r;
  if (this->UseSubprocess)
  {
    std::string err;
    r = RunInChild(s, this->Switches, maxVolume, this->RadiusEdgeRatio, this->MinDihedralAngle,
      this->CheckSelfIntersections, this->TimeLimit, this, err);
    if (!err.empty())
    {
      return this->Fail(err);
    }
  }
  else
  {
    r = RunTetGen(s, this->Switches, maxVolume, this->RadiusEdgeRatio, this->MinDihedralAngle,
      this->CheckSelfIntersections);
  }
  switch (r.StatusCode)
  {
    case TetGenResult::Ok:
      break;
    case TetGenResult::Intersecting:
      this->NumberOfIntersectingFaces = r.IntersectingFaces;
      return this->Fail("self-intersecting surface: TetGen found " +
        std::to_string(r.IntersectingFaces) + " intersecting faces");
    case TetGenResult::TetGenError:
      return this->Fail("TetGen failed with error " + std::to_string(r.TetGenCode) + " (" +
        TetGenCodeText(r.TetGenCode) + ") on this surface");
    case TetGenResult::Empty:
      return this->Fail("TetGen produced no tetrahedra from this surface");
    default:
      return this->Fail("TetGen threw an unknown exception on this surface");
  }
  this->UpdateProgress(0.9);

  // Output: positive orientation in VTK's convention, no degenerate tets.
  const std::int64_t np = static_cast<std::int64_t>(r.Points.size() / 3);
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(np);
  for (std::int64_t i = 0; i < np; ++i)
  {
    points->SetPoint(i, &r.Points[3 * i]);
  }
  vtkNew<vtkCellArray> cells;
  const size_t nt = r.Tets.size() / 4;
  cells->AllocateExact(static_cast<vtkIdType>(nt), static_cast<vtkIdType>(4 * nt));
  vtkIdType dropped = 0;
  for (size_t t = 0; t < nt; ++t)
  {
    vtkIdType ids[4];
    bool ok = true;
    for (int k = 0; k < 4; ++k)
    {
      ids[k] = r.Tets[4 * t + k];
      ok = ok && ids[k] >= 0 && ids[k] < np;
    }
    if (!ok)
    {
      return this->Fail("TetGen returned a tetrahedron with an invalid point id");
    }
    const double* p[4] = { &r.Points[3 * ids[0]], &r.Points[3 * ids[1]], &r.Points[3 * ids[2]],
      &r.Points[3 * ids[3]] };
    if (hss::meshing::IsDegenerateTet(p[0], p[1], p[2], p[3]))
    {
      ++dropped;
      continue;
    }
    if (hss::meshing::SignedTetVolume(p[0], p[1], p[2], p[3]) < 0.0)
    {
      std::swap(ids[2], ids[3]);
    }
    cells->InsertNextCell(4, ids);
  }
  if (dropped > 0)
  {
    vtkWarningMacro(<< "dropped " << dropped << " zero-volume tetrahedra made by TetGen");
  }
  if (cells->GetNumberOfCells() == 0)
  {
    return this->Fail("TetGen produced only zero-volume tetrahedra from this surface");
  }
  output->SetPoints(points);
  output->SetCells(VTK_TETRA, cells);

  // Mark the points on the boundary (faces used by one tet only).
  {
    std::vector<std::array<vtkIdType, 4>> faces; // sorted 3 ids + tet
    faces.reserve(4 * static_cast<size_t>(cells->GetNumberOfCells()));
    auto it = vtk::TakeSmartPointer(cells->NewIterator());
    for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell())
    {
      vtkIdType n;
      const vtkIdType* ids;
      it->GetCurrentCell(n, ids);
      for (int k = 0; k < 4; ++k)
      {
        std::array<vtkIdType, 4> f = { ids[(k + 1) % 4], ids[(k + 2) % 4], ids[(k + 3) % 4], 0 };
        std::sort(f.begin(), f.begin() + 3);
        faces.push_back(f);
      }
    }
    std::sort(faces.begin(), faces.end());
    vtkNew<vtkUnsignedCharArray> boundary;
    boundary->SetName("Boundary");
    boundary->SetNumberOfValues(np);
    boundary->FillValue(0);
    for (size_t i = 0; i < faces.size();)
    {
      size_t j = i + 1;
      while (
        j < faces.size() && std::equal(faces[i].begin(), faces[i].begin() + 3, faces[j].begin()))
      {
        ++j;
      }
      if (j - i == 1)
      {
        for (int k = 0; k < 3; ++k)
        {
          boundary->SetValue(faces[i][k], 1);
        }
      }
      i = j;
    }
    output->GetPointData()->AddArray(boundary);
  }
  this->UpdateProgress(1.0);
  return 1;
}

void vtkHSSTetGenMesher::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "RadiusEdgeRatio: " << this->RadiusEdgeRatio << "\n";
  os << indent << "MinDihedralAngle: " << this->MinDihedralAngle << "\n";
  os << indent << "MaxTetVolume: " << this->MaxTetVolume << "\n";
  os << indent << "TargetEdgeLength: " << this->TargetEdgeLength << "\n";
  os << indent << "PreserveSurface: " << this->PreserveSurface << "\n";
  os << indent << "CheckSelfIntersections: " << this->CheckSelfIntersections << "\n";
  os << indent << "UseSubprocess: " << this->UseSubprocess << "\n";
  os << indent << "TimeLimit: " << this->TimeLimit << "\n";
  os << indent << "Switches: " << this->Switches << "\n";
  os << indent << "ErrorMessage: " << this->ErrorMessage << "\n";
}
