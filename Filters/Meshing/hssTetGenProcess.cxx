#include "hssTetGenProcess.h"

#include <tetgen.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include <dlfcn.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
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
  if (!s.Sizes.empty())
  {
    in.numberofpointmtrs = 1;
    in.pointmtrlist = new REAL[s.Sizes.size()];
    std::copy(s.Sizes.begin(), s.Sizes.end(), in.pointmtrlist);
  }
}

/// All n bytes through read() or write() (`io`), going on after partial
/// transfers and EINTR; false at end of file or on an error.
template<typename Byte, typename Io>
bool Transfer(int fd, Byte* p, size_t n, Io io)
{
  while (n > 0)
  {
    const ssize_t done = io(fd, p, n);
    if (done < 0 && errno == EINTR)
    {
      continue;
    }
    if (done <= 0)
    {
      return false;
    }
    p += done;
    n -= static_cast<size_t>(done);
  }
  return true;
}

bool WriteAll(int fd, const void* data, size_t n)
{
  return Transfer(fd, static_cast<const char*>(data), n, ::write);
}

bool ReadAll(int fd, void* data, size_t n)
{
  return Transfer(fd, static_cast<char*>(data), n, ::read);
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

namespace
{
constexpr char kRequestMagic[8] = { 'H', 'S', 'S', 'T', 'G', 'R', 'Q', '2' };

/// The request as the helper reads it: magic, sizes, bounds, switches,
/// points, triangles, point sizes (host byte order: parent and helper are
/// one build).
bool WriteRequest(int fd, const Surface& s, const TetGenRequest& q)
{
  const std::int64_t sizes[6] = { static_cast<std::int64_t>(s.Points.size()),
    static_cast<std::int64_t>(s.Triangles.size()), static_cast<std::int64_t>(q.Switches.size()),
    q.CheckIntersections ? 1 : 0, q.Mesh ? 1 : 0, static_cast<std::int64_t>(s.Sizes.size()) };
  const double bounds[3] = { q.MaxVolume, q.Ratio, q.MinDihedral };
  return WriteAll(fd, kRequestMagic, sizeof(kRequestMagic)) && WriteAll(fd, sizes, sizeof(sizes)) &&
    WriteAll(fd, bounds, sizeof(bounds)) && WriteAll(fd, q.Switches.data(), q.Switches.size()) &&
    WriteAll(fd, s.Points.data(), s.Points.size() * sizeof(double)) &&
    WriteAll(fd, s.Triangles.data(), s.Triangles.size() * sizeof(s.Triangles[0])) &&
    WriteAll(fd, s.Sizes.data(), s.Sizes.size() * sizeof(double));
}

bool ReadRequest(int fd, Surface& s, TetGenRequest& q, std::string& err)
{
  char magic[sizeof(kRequestMagic)];
  std::int64_t sizes[6];
  double bounds[3];
  if (!ReadAll(fd, magic, sizeof(magic)) || std::memcmp(magic, kRequestMagic, sizeof(magic)) != 0 ||
    !ReadAll(fd, sizes, sizeof(sizes)) || !ReadAll(fd, bounds, sizeof(bounds)))
  {
    err = "no TetGen request on standard input";
    return false;
  }
  // Far more than any surface TetGen can mesh in memory: a corrupt request.
  const std::int64_t limit = std::int64_t(1) << 32;
  if (sizes[0] < 0 || sizes[1] < 0 || sizes[2] < 0 || sizes[0] > limit || sizes[1] > limit ||
    sizes[2] > 4096 || sizes[0] % 3 != 0 || (sizes[5] != 0 && sizes[5] * 3 != sizes[0]))
  {
    err = "a corrupt TetGen request (sizes out of range)";
    return false;
  }
  q.Switches.resize(static_cast<size_t>(sizes[2]));
  s.Points.resize(static_cast<size_t>(sizes[0]));
  s.Triangles.resize(static_cast<size_t>(sizes[1]));
  s.Sizes.resize(static_cast<size_t>(sizes[5]));
  q.CheckIntersections = sizes[3] != 0;
  q.Mesh = sizes[4] != 0;
  q.MaxVolume = bounds[0];
  q.Ratio = bounds[1];
  q.MinDihedral = bounds[2];
  if (!ReadAll(fd, q.Switches.data(), q.Switches.size()) ||
    !ReadAll(fd, s.Points.data(), s.Points.size() * sizeof(double)) ||
    !ReadAll(fd, s.Triangles.data(), s.Triangles.size() * sizeof(s.Triangles[0])) ||
    !ReadAll(fd, s.Sizes.data(), s.Sizes.size() * sizeof(double)))
  {
    err = "a truncated TetGen request";
    return false;
  }
  return true;
}

bool Executable(const std::string& path)
{
  return !path.empty() && ::access(path.c_str(), X_OK) == 0;
}
} // namespace

std::string FindTetGenHelper(std::string& searched)
{
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("HSS_TETGEN_HELPER"))
  {
    candidates.emplace_back(env);
  }
  // Next to this library: installed (lib/../libexec, lib/../bin) or in the
  // build tree (lib/../bin).
  Dl_info info{};
  if (::dladdr(reinterpret_cast<void*>(&FindTetGenHelper), &info) && info.dli_fname)
  {
    std::string dir = info.dli_fname;
    const size_t slash = dir.find_last_of('/');
    dir = slash == std::string::npos ? std::string(".") : dir.substr(0, slash);
    for (const char* rel : { "/../libexec/hss-tetgen", "/../bin/hss-tetgen", "/hss-tetgen" })
    {
      candidates.push_back(dir + rel);
    }
  }
#ifdef HSS_TETGEN_HELPER_BUILD_PATH
  candidates.emplace_back(HSS_TETGEN_HELPER_BUILD_PATH);
#endif
  searched.clear();
  for (const std::string& c : candidates)
  {
    if (Executable(c))
    {
      return c;
    }
    searched += (searched.empty() ? "" : ", ") + c;
  }
  return std::string();
}

int RunTetGenHelper(int requestFd, int resultFd)
{
  Surface s;
  TetGenRequest q;
  std::string err;
  if (!ReadRequest(requestFd, s, q, err))
  {
    std::fprintf(stderr, "hss-tetgen: %s\n", err.c_str());
    return 2;
  }
  const TetGenResult r = RunTetGen(s, q);
  Serialize(r, resultFd);
  return ::close(resultFd) == 0 ? 0 : 3;
}

/// Runs the helper executable hss-tetgen (posix_spawn: nothing of this
/// process but the request crosses into it, safe in threaded and MPI hosts);
/// a crash, exit() or time-out becomes a message in `err` (empty on success).
TetGenResult RunTetGenInChild(const Surface& s, const TetGenRequest& request, double timeLimit,
  const std::function<void(double)>& progress, std::string& err)
{
  TetGenResult r;
  std::string searched;
  const std::string helper = FindTetGenHelper(searched);
  if (helper.empty())
  {
    err = "the TetGen helper executable hss-tetgen was not found (looked for " + searched +
      "); set HSS_TETGEN_HELPER to its path, or run TetGen in this process "
      "(UseSubprocessOff)";
    return r;
  }
  // The request goes through an anonymous file (no pipe to break if the
  // helper dies early), TetGen's console output into another, the result
  // back through a pipe on the helper's fd 3.
  FILE* in = std::tmpfile();
  FILE* log = std::tmpfile();
  int fds[2] = { -1, -1 };
  auto cleanup = [&]
  {
    for (FILE* f : { in, log })
    {
      if (f)
      {
        std::fclose(f);
      }
    }
    for (int fd : fds)
    {
      if (fd >= 0)
      {
        ::close(fd);
      }
    }
  };
  if (!in || !log || ::pipe2(fds, O_CLOEXEC) != 0 || !WriteRequest(fileno(in), s, request) ||
    ::lseek(fileno(in), 0, SEEK_SET) != 0)
  {
    err = std::string("cannot prepare the TetGen process: ") + std::strerror(errno);
    cleanup();
    return r;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fileno(in), STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&actions, fileno(log), STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, fileno(log), STDERR_FILENO);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 3);
  // A crash must end the helper plainly, whatever this process ignores or blocks.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none, deflt;
  sigemptyset(&none);
  sigemptyset(&deflt);
  for (int sig : { SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGPIPE, SIGTERM })
  {
    sigaddset(&deflt, sig);
  }
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &deflt);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  std::vector<char> arg0(helper.begin(), helper.end());
  arg0.push_back('\0');
  char* argv[] = { arg0.data(), nullptr };
  pid_t pid = -1;
  const int spawned = ::posix_spawn(&pid, helper.c_str(), &actions, &attr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  ::close(fds[1]);
  fds[1] = -1;
  if (spawned != 0)
  {
    err = "cannot start the TetGen helper " + helper + ": " + std::strerror(spawned);
    cleanup();
    return r;
  }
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
        break; // EOF: the helper finished or died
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
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR)
  {
  }
  const std::string last = LastLine(fileno(log));
  cleanup();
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
