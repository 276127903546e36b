#include "hssTetGenProcess.h"

#include <tetgen.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sstream>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

namespace hss::meshing::detail
{
namespace
{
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
  // (An intersection check alone sends no points: no copies of nothing.)
  if (!r.Points.empty())
  {
    std::memcpy(r.Points.data(), p, r.Points.size() * sizeof(double));
  }
  if (!r.Tets.empty())
  {
    std::memcpy(
      r.Tets.data(), p + r.Points.size() * sizeof(double), r.Tets.size() * sizeof(std::int32_t));
  }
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

}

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

/// Runs the self-intersection check (if asked) and then the meshing. Never
/// throws; a crash inside TetGen is not caught here (see RunTetGenInChild).
TetGenResult RunTetGen(const Surface& s, const TetGenRequest& request)
{
  TetGenResult r;
  try
  {
    if (request.CheckIntersections)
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
    if (!request.Mesh)
    {
      return r;
    }
    tetgenio in, out;
    FillTetGenInput(s, in);
    tetgenbehavior b;
    std::vector<char> sw(request.Switches.begin(), request.Switches.end());
    sw.push_back('\0');
    b.parse_commandline(sw.data());
    // The exact values, not their printed form.
    if (request.MaxVolume > 0.0)
    {
      b.fixedvolume = 1;
      b.maxvolume = request.MaxVolume;
    }
    if (request.Ratio > 0.0)
    {
      b.minratio = request.Ratio;
    }
    if (request.MinDihedral > 0.0)
    {
      b.mindihedral = request.MinDihedral;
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

/// Runs RunTetGen in a forked child; a crash, exit() or time-out becomes a
/// message in `err` (empty on success).
TetGenResult RunTetGenInChild(const Surface& s, const TetGenRequest& request, double timeLimit,
  const std::function<void(double)>& progress, std::string& err)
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
    const TetGenResult cr = RunTetGen(s, request);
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
    if (progress)
    {
      progress(elapsed);
    }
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
