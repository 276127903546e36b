// The haptic server's shared memory exchange: the segment and its documented
// layout, the client API, stale, foreign and other users' segments, the
// server's watchdog, crashed clients, the reconnecting client, and the real
// `hss haptic-server` process (passed as --hss PATH) serving a scripted
// trajectory to this process.
#include "hssHapticShm.h"
#include "hssHapticReconnect.h"
#include "hssHapticTestJson.h"
#include "hssHapticTestUtil.h"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <grp.h>
#include <pwd.h>
#include <signal.h>
#include <spawn.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <new>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

using namespace hss::haptic;

namespace
{
std::string HssPath; // the hss tool
std::string TmpDir;

std::string UniqueName()
{
  static int counter = 0;
  return "/hss-test-" + std::to_string(getpid()) + "-" + std::to_string(++counter);
}

bool SegmentExists(const std::string& name)
{
  const int fd = shm_open(name.c_str(), O_RDONLY, 0);
  if (fd >= 0)
  {
    close(fd);
    return true;
  }
  return false;
}

std::string ReadAll(const std::string& path)
{
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

using test::WaitFor;

SimulationState Floor(double k, double c)
{
  return test::FloorContact(k, c);
}

/// The floor's force at a pose, as the loop's local model must compute it.
double FloorForce(const DevicePose& pose, double k, double c)
{
  const double d = pose.Position[2];
  return d < 0 ? std::max(0.0, -k * d - c * pose.Velocity[2]) : 0.0;
}

double Norm(const double v[3])
{
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

/// Checks one published loop state against the floor model and the limit.
void ExpectConsistent(const LoopState& s, double k, double c, double maxForce)
{
  const double fz = FloorForce(s.Pose, k, c);
  EXPECT_NEAR(s.ModelForce[2], fz, 1e-9 * std::max(1.0, fz)) << "t=" << s.Time;
  EXPECT_EQ(s.ModelForce[0], 0.0);
  EXPECT_EQ(s.ModelForce[1], 0.0);
  // The filter keeps the direction and stays within the device's limit.
  EXPECT_LE(Norm(s.FilteredForce), maxForce + 1e-9) << "t=" << s.Time;
  EXPECT_EQ(s.FilteredForce[0], 0.0);
  EXPECT_EQ(s.FilteredForce[1], 0.0);
  EXPECT_GE(s.FilteredForce[2], 0.0);
  EXPECT_EQ(s.FilteredForce[2] > 0, fz > 0) << "t=" << s.Time;
  // The safety envelope: gain times the filtered force, within the limit.
  EXPECT_GE(s.Gain, 0.0);
  EXPECT_LE(s.Gain, 1.0);
  EXPECT_NEAR(s.DeviceForce[2], s.Gain * s.FilteredForce[2], 1e-9) << "t=" << s.Time;
  EXPECT_LE(Norm(s.DeviceForce), maxForce + 1e-9) << "t=" << s.Time;
}

/// A spawned `hss haptic-server`, killed and cleaned up if a test fails.
class ServerProcess
{
public:
  explicit ServerProcess(const std::string& name)
    : Name(name)
  {
    static int counter = 0;
    const std::string base = TmpDir + "/server" + std::to_string(++counter);
    this->OutPath = base + ".out";
    this->ErrPath = base + ".err";
  }
  ~ServerProcess()
  {
    if (this->Pid > 0 && !this->Reaped)
    {
      kill(this->Pid, SIGKILL);
      waitpid(this->Pid, nullptr, 0);
    }
    shm_unlink(this->Name.c_str());
  }

  bool Spawn(const std::vector<std::string>& extra)
  {
    std::vector<std::string> args = { HssPath, "haptic-server", "--name", this->Name };
    args.insert(args.end(), extra.begin(), extra.end());
    std::vector<char*> argv;
    for (auto& a : args)
    {
      argv.push_back(const_cast<char*>(a.c_str()));
    }
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(
      &fa, STDOUT_FILENO, this->OutPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(
      &fa, STDERR_FILENO, this->ErrPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int rc = posix_spawn(&this->Pid, HssPath.c_str(), &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    return rc == 0;
  }

  /// Waits for the process to exit; false on timeout.
  bool Wait(double seconds, int& status)
  {
    const bool done = WaitFor(
      [&]
      {
        const pid_t r = waitpid(this->Pid, &status, WNOHANG);
        return r == this->Pid;
      },
      seconds);
    if (done)
    {
      this->Reaped = true;
    }
    return done;
  }

  std::string Stdout() const { return ReadAll(this->OutPath); }
  std::string Stderr() const { return ReadAll(this->ErrPath); }

  std::string Name;
  pid_t Pid = 0;
  bool Reaped = false;
  std::string OutPath, ErrPath;
};

std::string WriteFile(const std::string& name, const std::string& text)
{
  const std::string path = TmpDir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

/// Seconds on CLOCK_MONOTONIC (std::steady_clock), for ReconnectingClient::Poll.
double Now()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// Makes by hand a segment that looks like a live server's (magic, version,
/// sizes, state running): server pid `serverPid`, publisher claim
/// `clientPid`, the given mode and, unless -1, owner. False with `error`.
bool CraftSegment(const std::string& name, mode_t mode, pid_t serverPid, int32_t clientPid,
  std::string& error, uid_t owner = uid_t(-1))
{
  const int fd = shm_open(name.c_str(), O_RDWR | O_CREAT | O_EXCL, 0600);
  if (fd < 0)
  {
    error = "shm_open: " + std::string(std::strerror(errno));
    return false;
  }
  bool ok = fchmod(fd, mode) == 0 && ftruncate(fd, off_t(sizeof(ShmSegment))) == 0;
  if (ok && owner != uid_t(-1))
  {
    ok = fchown(fd, owner, gid_t(-1)) == 0;
  }
  void* p =
    ok ? mmap(nullptr, sizeof(ShmSegment), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0) : MAP_FAILED;
  if (p == MAP_FAILED)
  {
    error = "setting up the segment: " + std::string(std::strerror(errno));
    close(fd);
    shm_unlink(name.c_str());
    return false;
  }
  close(fd);
  auto* seg = new (p) ShmSegment();
  ShmHeader& h = seg->Header;
  h.Version = ShmVersion;
  h.ServerPid = int32_t(serverPid);
  h.SegmentSize = sizeof(ShmSegment);
  h.SimulationStateSize = sizeof(SimulationState);
  h.LoopStateSize = sizeof(LoopState);
  h.RateHz = 1000;
  h.MaxForce = DeviceLimits{}.MaxForce;
  h.Limits = DeviceLimits{};
  std::strcpy(h.Driver, "virtual");
  h.State.store(uint32_t(ServerState::Running));
  h.ClientPid.store(clientPid);
  h.Magic.store(ShmMagic, std::memory_order_release);
  munmap(p, sizeof(ShmSegment));
  return true;
}

std::string DevShm(const std::string& name)
{
  return "/dev/shm" + name;
}

/// " (name)" of a uid, as the errors print it; empty without a user name.
std::string UserOf(uid_t uid)
{
  const struct passwd* pw = getpwuid(uid);
  return pw && pw->pw_name ? std::string(" (") + pw->pw_name + ")" : std::string();
}

/// A trajectory that holds the tool 1 cm into the floor for 100 s.
Trajectory InContact()
{
  Trajectory tr;
  std::string e;
  EXPECT_TRUE(tr.Parse("t,x,y,z\n0,0,0,-0.01\n100,0,0,-0.01\n", e)) << e;
  return tr;
}

/// The loop configuration of `hss haptic-server` by default.
LoopConfig ServerConfig()
{
  LoopConfig cfg;
  cfg.WatchdogTimeout = ServerWatchdogTimeout;
  cfg.WatchdogRampDown = ServerWatchdogRampDown;
  cfg.RampInSeconds = 0.01;
  return cfg;
}

// Above the floor, down 1 cm into it, held, out, and down again to stay.
const char* TrajectoryCsv = "t,x,y,z\n"
                            "0,0.001,0.002,0.02\n"
                            "0.6,0.001,0.002,-0.01\n"
                            "1.5,0.001,0.002,-0.01\n"
                            "2.0,0.001,0.002,0.02\n"
                            "2.5,0.001,0.002,-0.01\n";
} // namespace

TEST(HapticShm, Names)
{
  std::string n, e;
  EXPECT_TRUE(NormalizeShmName("abc", n, e));
  EXPECT_EQ(n, "/abc");
  EXPECT_TRUE(NormalizeShmName("/abc", n, e));
  EXPECT_EQ(n, "/abc");
  EXPECT_FALSE(NormalizeShmName("", n, e));
  EXPECT_NE(e.find("empty"), std::string::npos);
  EXPECT_FALSE(NormalizeShmName("/a/b", n, e));
  EXPECT_NE(e.find("'/'"), std::string::npos) << e;
  EXPECT_FALSE(NormalizeShmName(std::string(300, 'x'), n, e));
  EXPECT_NE(e.find("longer"), std::string::npos) << e;

  LinkSetting s;
  EXPECT_TRUE(ParseLinkSetting("in-process", s, e));
  EXPECT_FALSE(s.Server);
  EXPECT_TRUE(ParseLinkSetting("server", s, e));
  EXPECT_TRUE(s.Server);
  EXPECT_EQ(s.ShmName, DefaultShmName);
  EXPECT_TRUE(ParseLinkSetting("server:lab", s, e));
  EXPECT_EQ(s.ShmName, "/lab");
  EXPECT_FALSE(ParseLinkSetting("remote", s, e));
  EXPECT_NE(e.find("remote"), std::string::npos) << e;
}

TEST(HapticShm, ServerNotRunning)
{
  const std::string name = UniqueName();
  HapticClient client;
  std::string e;
  EXPECT_FALSE(client.Connect(name, e));
  EXPECT_NE(e.find("server not running"), std::string::npos) << e;
  EXPECT_NE(e.find(name), std::string::npos) << e;
  EXPECT_FALSE(client.Connected());
  EXPECT_FALSE(client.Running());
  EXPECT_NE(client.LastError().find("not connected"), std::string::npos);
  EXPECT_EQ(client.Latest().Status, DeviceStatus::Disconnected);
}

// Server and client in one process, the loop on a logical clock: the client
// API sees exactly what the loop computes, and the watchdog works through it.
TEST(HapticShm, LogicalClockExchange)
{
  Trajectory tr;
  std::string e;
  ASSERT_TRUE(tr.Parse(TrajectoryCsv, e)) << e;
  VirtualDevice dev;
  dev.SetTrajectory(tr);
  LoopConfig cfg;
  cfg.RampInSeconds = 0.1;
  HapticLoop loop(&dev, cfg);
  HapticServer server;
  const std::string name = UniqueName();
  ASSERT_TRUE(server.Open(name, loop, e)) << e;
  EXPECT_TRUE(SegmentExists(name));

  HapticClient client;
  ASSERT_TRUE(client.Connect(name, e)) << e;
  EXPECT_FALSE(client.Running()); // still starting
  server.SetRunning();
  EXPECT_TRUE(client.Running());
  EXPECT_EQ(client.ServerPid(), getpid());
  EXPECT_EQ(client.DeviceDriver(), "virtual");
  EXPECT_EQ(client.MaxForce(), loop.MaxForce());
  EXPECT_EQ(client.LastError(), "");
  // One publisher per segment.
  HapticClient second;
  EXPECT_FALSE(second.Connect(name, e));
  EXPECT_NE(e.find("already connected"), std::string::npos) << e;

  const double k = 400, c = 2;
  const double dt = 0.001;
  int contactTicks = 0;
  uint64_t tick = 0;
  double t = 0;
  for (; t < 1.0; t += dt)
  {
    client.PublishSimulation(Floor(k, c));
    loop.Tick(t);
    ++tick;
    const LoopState s = client.Latest();
    ASSERT_EQ(s.Tick, tick);
    EXPECT_EQ(s.Time, t);
    EXPECT_EQ(s.Status, DeviceStatus::Ok);
    double p[3], v[3];
    tr.Evaluate(t, p, v);
    EXPECT_EQ(s.Pose.Position[2], p[2]);
    EXPECT_EQ(s.Pose.Velocity[2], v[2]);
    ExpectConsistent(s, k, c, loop.MaxForce());
    contactTicks += s.DeviceForce[2] > 1.0 ? 1 : 0;
    if (t > 0.2)
    {
      EXPECT_EQ(s.Gain, 1.0);
    }
  }
  EXPECT_GT(contactTicks, 300);
  // Silence: past 50 ms the watchdog trips and the force is gone 10 ms later.
  const double lastPublish = t - dt;
  for (; t < lastPublish + 0.1; t += dt)
  {
    loop.Tick(t);
    const LoopState s = client.Latest();
    if (t <= lastPublish + 0.05 - 1e-9)
    {
      EXPECT_EQ(s.WatchdogActive, 0u) << t;
      EXPECT_GT(s.DeviceForce[2], 1.0);
    }
    if (t >= lastPublish + 0.062)
    {
      EXPECT_EQ(s.WatchdogActive, 1u) << t;
      EXPECT_EQ(s.Gain, 0.0);
      EXPECT_EQ(s.DeviceForce[2], 0.0);
      EXPECT_GT(s.ModelForce[2], 1.0); // still in contact: it is the watchdog
    }
  }
  server.PublishStatistics();
  EXPECT_EQ(client.Statistics().WatchdogTrips, 1u);
  EXPECT_EQ(client.Statistics().StalledSimulationReads, 0u);
  const uint64_t beat = client.Heartbeat();
  server.Update();
  EXPECT_EQ(client.Heartbeat(), beat + 1);

  server.Close();
  EXPECT_FALSE(SegmentExists(name));
  // The client keeps its mapping and learns that the server stopped.
  EXPECT_FALSE(client.Running());
  EXPECT_NE(client.LastError().find("stopped"), std::string::npos) << client.LastError();
  const LoopState last = client.Latest();
  EXPECT_EQ(last.Status, DeviceStatus::Disconnected);
  EXPECT_EQ(last.DeviceForce[2], 0.0);
  // The loop exchanges in-process again.
  loop.PublishSimulation(Floor(k, c));
  loop.Tick(t);
  EXPECT_EQ(loop.Latest().Tick, last.Tick + 1);
  EXPECT_EQ(loop.Latest().Time, t);
}

TEST(HapticShm, ForeignAndMismatchedSegments)
{
  const std::string name = UniqueName();
  {
    // Somebody else's segment of the same name.
    const int fd = shm_open(name.c_str(), O_RDWR | O_CREAT | O_EXCL, 0600);
    ASSERT_GE(fd, 0);
    const std::string junk(4096, 'j');
    ASSERT_EQ(write(fd, junk.data(), junk.size()), ssize_t(junk.size()));
    close(fd);
  }
  std::string e;
  HapticClient client;
  EXPECT_FALSE(client.Connect(name, e));
  EXPECT_NE(e.find("not an HSS haptic segment"), std::string::npos) << e;
  VirtualDevice dev;
  HapticLoop loop(&dev);
  HapticServer server;
  EXPECT_FALSE(server.Open(name, loop, e));
  EXPECT_NE(e.find("not an HSS haptic segment"), std::string::npos) << e;
  EXPECT_TRUE(SegmentExists(name)); // never removed
  ASSERT_EQ(shm_unlink(name.c_str()), 0);

  // A segment of another version.
  ASSERT_TRUE(server.Open(name, loop, e)) << e;
  server.SetRunning();
  server.Segment()->Header.Version = ShmVersion + 7;
  EXPECT_FALSE(client.Connect(name, e));
  EXPECT_NE(e.find("version " + std::to_string(ShmVersion + 7)), std::string::npos) << e;
  server.Segment()->Header.Version = ShmVersion;
  server.Segment()->Header.LoopStateSize += 8;
  EXPECT_FALSE(client.Connect(name, e));
  EXPECT_NE(e.find("layout"), std::string::npos) << e;
  server.Segment()->Header.LoopStateSize -= 8;
  EXPECT_TRUE(client.Connect(name, e)) << e;

  // A second server on a live one's name.
  VirtualDevice dev2;
  HapticLoop loop2(&dev2);
  HapticServer server2;
  EXPECT_FALSE(server2.Open(name, loop2, e));
  EXPECT_NE(e.find("already serving"), std::string::npos) << e;
  EXPECT_NE(e.find(std::to_string(getpid())), std::string::npos) << e;
}

// A server that died without cleaning up leaves a stale segment: clients say
// so, and the next server replaces it.
TEST(HapticShm, StaleSegment)
{
  const std::string name = UniqueName();
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0)
  {
    VirtualDevice dev;
    HapticLoop loop(&dev);
    auto* server = new HapticServer; // never closed: the process "crashes"
    std::string e;
    const bool ok = server->Open(name, loop, e);
    if (ok)
    {
      server->SetRunning();
    }
    _exit(ok ? 0 : 3);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  ASSERT_TRUE(SegmentExists(name));

  HapticClient client;
  std::string e;
  EXPECT_FALSE(client.Connect(name, e, 0.05));
  EXPECT_NE(e.find("stale"), std::string::npos) << e;
  EXPECT_NE(e.find("pid " + std::to_string(child)), std::string::npos) << e;

  VirtualDevice dev;
  HapticLoop loop(&dev);
  HapticServer server;
  std::string note;
  ASSERT_TRUE(server.Open(name, loop, e, &note)) << e;
  EXPECT_NE(note.find("replaced the stale segment"), std::string::npos) << note;
  EXPECT_NE(note.find(std::to_string(child)), std::string::npos) << note;
  server.SetRunning();
  EXPECT_TRUE(client.Connect(name, e)) << e;
  EXPECT_EQ(client.ServerPid(), getpid());
  server.Close();
  EXPECT_FALSE(SegmentExists(name));
}

// A client in another process holds the publisher role; once it dies, the
// role is free again.
TEST(HapticShm, OneClientAtATime)
{
  VirtualDevice dev;
  HapticLoop loop(&dev);
  HapticServer server;
  const std::string name = UniqueName();
  std::string e;
  ASSERT_TRUE(server.Open(name, loop, e)) << e;
  server.SetRunning();
  int toChild[2], fromChild[2];
  ASSERT_EQ(pipe(toChild), 0);
  ASSERT_EQ(pipe(fromChild), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0)
  {
    close(toChild[1]); // so that the parent closing its end reads as EOF here
    HapticClient c;
    std::string err;
    const char ok = c.Connect(name, err) ? 'y' : 'n';
    (void)!write(fromChild[1], &ok, 1);
    char x;
    (void)!read(toChild[0], &x, 1);
    _exit(0); // dies holding the claim
  }
  close(toChild[0]);
  close(fromChild[1]);
  char ok = 0;
  ASSERT_EQ(read(fromChild[0], &ok, 1), 1);
  ASSERT_EQ(ok, 'y');
  HapticClient client;
  EXPECT_FALSE(client.Connect(name, e));
  EXPECT_NE(e.find("another client (pid " + std::to_string(child) + ")"), std::string::npos) << e;
  close(toChild[1]);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(client.Connect(name, e)) << e;
  close(fromChild[0]);
}

// The segment layout PROTOCOL.md documents is the one compiled (x86-64).
TEST(HapticShm, LayoutMatchesProtocol)
{
#if !defined(__x86_64__)
  GTEST_SKIP() << "PROTOCOL.md documents the x86-64 layout";
#else
  EXPECT_EQ(ShmVersion, 2u);
  // The source tree as the build configured it (__FILE__ may be relative).
  const std::string file = HSS_HAPTIC_SOURCE_DIR "/PROTOCOL.md";
  std::ifstream in(file);
  ASSERT_TRUE(in) << "cannot read " << file;
  // The rows "| offset | size | field | note |" of the table under
  // "## Segment layout".
  struct Row
  {
    size_t Offset, Size;
    std::string Note;
  };
  std::map<std::string, Row> rows;
  std::string line;
  bool inTable = false;
  while (std::getline(in, line))
  {
    if (line.rfind("## ", 0) == 0)
    {
      inTable = line == "## Segment layout";
      continue;
    }
    if (!inTable || line.rfind("| ", 0) != 0 || line.find("offset") != std::string::npos ||
      line.rfind("|---", 0) == 0)
    {
      continue;
    }
    std::vector<std::string> cells;
    std::stringstream ss(line.substr(1));
    std::string cell;
    while (std::getline(ss, cell, '|'))
    {
      cell.erase(0, cell.find_first_not_of(' '));
      cell.erase(cell.find_last_not_of(' ') + 1);
      cells.push_back(cell);
    }
    ASSERT_GE(cells.size(), 3u) << line;
    rows[cells[2]] = Row{ std::stoul(cells[0]), std::stoul(cells[1]),
      cells.size() > 3 ? cells[3] : std::string() };
  }
  struct Field
  {
    const char* Name;
    size_t Offset, Size;
  };
  const ShmHeader* h = nullptr;
  const Field fields[] = {
    { "magic", offsetof(ShmHeader, Magic), sizeof(h->Magic) },
    { "version", offsetof(ShmHeader, Version), sizeof(h->Version) },
    { "server pid", offsetof(ShmHeader, ServerPid), sizeof(h->ServerPid) },
    { "segment size", offsetof(ShmHeader, SegmentSize), sizeof(h->SegmentSize) },
    { "sizeof(SimulationState)", offsetof(ShmHeader, SimulationStateSize),
      sizeof(h->SimulationStateSize) },
    { "sizeof(LoopState)", offsetof(ShmHeader, LoopStateSize), sizeof(h->LoopStateSize) },
    { "rate", offsetof(ShmHeader, RateHz), sizeof(h->RateHz) },
    { "max force", offsetof(ShmHeader, MaxForce), sizeof(h->MaxForce) },
    { "device limits", offsetof(ShmHeader, Limits), sizeof(h->Limits) },
    { "force output", offsetof(ShmHeader, ForceOutput), sizeof(h->ForceOutput) },
    { "driver", offsetof(ShmHeader, Driver), sizeof(h->Driver) },
    { "device name", offsetof(ShmHeader, DeviceName), sizeof(h->DeviceName) },
    { "state", offsetof(ShmHeader, State), sizeof(h->State) },
    { "client pid", offsetof(ShmHeader, ClientPid), sizeof(h->ClientPid) },
    { "heartbeat", offsetof(ShmHeader, Heartbeat), sizeof(h->Heartbeat) },
    { "statistics", offsetof(ShmHeader, Statistics), sizeof(h->Statistics) },
    { "last error", offsetof(ShmHeader, LastError), sizeof(h->LastError) },
    { "simulation", offsetof(ShmSegment, Simulation), sizeof(SeqLock<SimulationState>) },
    { "loop", offsetof(ShmSegment, Loop), sizeof(SeqLock<LoopState>) },
  };
  for (const Field& f : fields)
  {
    const auto it = rows.find(f.Name);
    ASSERT_NE(it, rows.end()) << "PROTOCOL.md's segment layout has no row '" << f.Name << "'";
    EXPECT_EQ(it->second.Offset, f.Offset) << f.Name;
    EXPECT_EQ(it->second.Size, f.Size) << f.Name;
  }
  EXPECT_EQ(rows.size(), sizeof(fields) / sizeof(fields[0]));
  // The values the table states.
  EXPECT_EQ(rows["version"].Note, std::to_string(ShmVersion));
  EXPECT_EQ(rows["segment size"].Note, std::to_string(sizeof(ShmSegment)));
  EXPECT_EQ(
    rows["sizeof(SimulationState)"].Note.rfind(std::to_string(sizeof(SimulationState)), 0), 0u)
    << rows["sizeof(SimulationState)"].Note;
  EXPECT_EQ(rows["sizeof(LoopState)"].Note.rfind(std::to_string(sizeof(LoopState)), 0), 0u)
    << rows["sizeof(LoopState)"].Note;
  // The last field ends the segment.
  EXPECT_EQ(rows["loop"].Offset + rows["loop"].Size, sizeof(ShmSegment));
#endif
}

TEST(HapticShm, CheckProcess)
{
  EXPECT_EQ(CheckProcess(getpid()), ProcessCheck::Alive);
  EXPECT_TRUE(ProcessAlive(getpid()));
  EXPECT_EQ(CheckProcess(0), ProcessCheck::Dead);
  EXPECT_EQ(CheckProcess(-5), ProcessCheck::Dead);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0)
  {
    _exit(0);
  }
  ASSERT_EQ(waitpid(child, nullptr, 0), child);
  EXPECT_EQ(CheckProcess(child), ProcessCheck::Dead);
  EXPECT_FALSE(ProcessAlive(child));
}

// A segment of our own that others may read or write (mode 0644) is refused
// by clients and servers, naming the owner and the mode; the same segment
// with mode 0600 is fine.
TEST(HapticShmSecurity, RefusesSegmentWithMode0644)
{
  const std::string name = UniqueName();
  std::string e;
  ASSERT_TRUE(CraftSegment(name, 0644, getpid(), 0, e)) << e;
  struct stat st;
  ASSERT_EQ(stat(DevShm(name).c_str(), &st), 0);
  ASSERT_EQ(st.st_mode & 0777, 0644u);

  HapticClient client;
  EXPECT_FALSE(client.Connect(name, e, 0.05));
  EXPECT_FALSE(client.Connected());
  const std::string owner =
    "segment " + DevShm(name) + " is owned by uid " + std::to_string(geteuid()) + UserOf(geteuid());
  EXPECT_NE(e.find(owner + ", mode 0644; HSS needs a segment of its own user"), std::string::npos)
    << e;
  EXPECT_NE(e.find("mode 0600"), std::string::npos) << e;

  VirtualDevice dev;
  HapticLoop loop(&dev);
  HapticServer server;
  EXPECT_FALSE(server.Open(name, loop, e));
  EXPECT_NE(e.find(owner + ", mode 0644"), std::string::npos) << e;
  EXPECT_TRUE(SegmentExists(name)); // never removed

  // The very same segment, mode 0600: a live server of ours.
  ASSERT_EQ(chmod(DevShm(name).c_str(), 0600), 0);
  EXPECT_TRUE(client.Connect(name, e)) << e;
  EXPECT_TRUE(client.Running());
  client.Disconnect();
  ASSERT_EQ(shm_unlink(name.c_str()), 0);
}

// A segment of another user is refused, whatever its mode.
TEST(HapticShmSecurity, RefusesSegmentOfAnotherUser)
{
  if (geteuid() != 0)
  {
    GTEST_SKIP() << "giving a segment to uid 65534 (fchown) needs root; RefusesSegmentWithMode0644 "
                    "and ServerPidOfAnotherUserIsNotTrusted cover the rest";
  }
  const std::string name = UniqueName();
  std::string e;
  ASSERT_TRUE(CraftSegment(name, 0600, getpid(), 0, e, 65534)) << e;
  HapticClient client;
  EXPECT_FALSE(client.Connect(name, e, 0.05));
  const std::string expected = "segment " + DevShm(name) + " is owned by uid 65534" +
    UserOf(65534) + ", mode 0600; HSS needs a segment of its own user";
  EXPECT_NE(e.find(expected), std::string::npos) << e;
  VirtualDevice dev;
  HapticLoop loop(&dev);
  HapticServer server;
  EXPECT_FALSE(server.Open(name, loop, e));
  EXPECT_NE(e.find(expected), std::string::npos) << e;
  EXPECT_TRUE(SegmentExists(name));
  ASSERT_EQ(shm_unlink(name.c_str()), 0);
}

// The server's segment is 0600 even under a umask that would take the
// owner's write permission away.
TEST(HapticShmSecurity, ServerCreatesMode0600WhateverTheUmask)
{
  const std::string name = UniqueName();
  VirtualDevice dev;
  HapticLoop loop(&dev);
  HapticServer server;
  std::string e;
  const mode_t old = umask(0277);
  const bool opened = server.Open(name, loop, e);
  umask(old);
  ASSERT_TRUE(opened) << e;
  struct stat st;
  ASSERT_EQ(stat(DevShm(name).c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_EQ(st.st_uid, geteuid());
  server.SetRunning();
  HapticClient client;
  EXPECT_TRUE(client.Connect(name, e)) << e;
  server.Close();
}

// kill() answers EPERM for a process of another user: such a server pid (or
// publisher claim) in a segment of ours is a reused pid or somebody else's,
// never a live server or client to trust. Run as a user that cannot signal
// pid 1 (this process as non-root, a child dropped to uid 65534 as root).
TEST(HapticShmSecurity, ServerPidOfAnotherUserIsNotTrusted)
{
  int out[2];
  ASSERT_EQ(pipe(out), 0);
  const std::string name = UniqueName();
  const std::string claimed = UniqueName();
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0)
  {
    close(out[0]);
    std::string report;
    auto field = [&](const std::string& s) { report += s + '\n' + '\x1e'; };
    if (geteuid() == 0 && (setgroups(0, nullptr) != 0 || setgid(65534) != 0 || setuid(65534) != 0))
    {
      field("setup: cannot drop to uid 65534: " + std::string(std::strerror(errno)));
    }
    else if (kill(1, 0) == 0 || errno != EPERM)
    {
      field("skip: pid 1 belongs to this test's user, no process of another user to name");
    }
    else
    {
      std::string e;
      field(std::string(ProcessAlive(1) ? "ProcessAlive(1) is true" : "ProcessAlive(1) is false") +
        (CheckProcess(1) == ProcessCheck::OtherUser ? ", other user" : ", not other user"));
      if (!CraftSegment(name, 0600, 1, 0, e))
      {
        field("setup: " + e);
      }
      else
      {
        HapticClient client;
        field(client.Connect(name, e, 0.05) ? "connected" : e);
        VirtualDevice dev;
        HapticLoop loop(&dev);
        HapticServer server;
        field(server.Open(name, loop, e) ? "opened" : e);
        field(SegmentExists(name) ? "kept" : "removed");
        shm_unlink(name.c_str());
      }
      // A live server of ours, but the publisher claim names pid 1.
      if (!CraftSegment(claimed, 0600, getpid(), 1, e))
      {
        field("setup: " + e);
      }
      else
      {
        HapticClient client;
        field(client.Connect(claimed, e, 0.05) ? "connected" : e);
        shm_unlink(claimed.c_str());
      }
    }
    (void)!write(out[1], report.data(), report.size());
    _exit(0);
  }
  close(out[1]);
  std::string report;
  char buf[4096];
  ssize_t n;
  while ((n = read(out[0], buf, sizeof(buf))) > 0)
  {
    report.append(buf, size_t(n));
  }
  close(out[0]);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  std::vector<std::string> fields;
  for (size_t pos = 0; pos < report.size();)
  {
    const size_t end = report.find('\x1e', pos);
    fields.push_back(report.substr(pos, end - pos - 1));
    pos = end + 1;
  }
  ASSERT_FALSE(fields.empty());
  if (fields[0].rfind("skip: ", 0) == 0)
  {
    GTEST_SKIP() << fields[0].substr(6);
  }
  ASSERT_EQ(fields[0].rfind("setup: ", 0), std::string::npos) << fields[0];
  ASSERT_EQ(fields.size(), 5u) << report;
  EXPECT_EQ(fields[0], "ProcessAlive(1) is false, other user");
  EXPECT_NE(fields[1].find("names server pid 1, a process of another user"), std::string::npos)
    << fields[1];
  EXPECT_NE(fields[2].find("refusing to serve"), std::string::npos) << fields[2];
  EXPECT_NE(fields[2].find("names server pid 1, a process of another user"), std::string::npos)
    << fields[2];
  EXPECT_EQ(fields[3], "kept");
  EXPECT_NE(fields[4].find("held by pid 1, a process of another user"), std::string::npos)
    << fields[4];
}

// `hss haptic-server`'s watchdog: a client that stops publishing has its
// force ramped to exactly zero 10 ms after its last publication. Many silent
// phases, starting at different loop times, on a logical clock.
TEST(HapticShm, ServerWatchdogZeroWithin10ms)
{
  EXPECT_LE(ServerWatchdogTimeout + ServerWatchdogRampDown, 0.010);
  VirtualDevice dev;
  dev.SetTrajectory(InContact());
  HapticLoop loop(&dev, ServerConfig());
  HapticServer server;
  const std::string name = UniqueName();
  std::string e;
  ASSERT_TRUE(server.Open(name, loop, e)) << e;
  server.SetRunning();
  HapticClient client;
  ASSERT_TRUE(client.Connect(name, e)) << e;
  const double k = 400, c = 2;
  long i = 0;
  int late = 0;
  std::string lateExamples;
  for (int round = 0; round < 300; ++round)
  {
    const long last = i + 30 + round % 11; // the client's last publication
    for (; i <= last + 25; ++i)
    {
      const double t = double(i) * 0.001;
      if (i <= last)
      {
        client.PublishSimulation(Floor(k, c));
      }
      loop.Tick(t);
      const LoopState s = client.Latest();
      ASSERT_EQ(s.Status, DeviceStatus::Ok);
      const long since = i - last; // ms since the last publication
      if (since == 0)
      {
        // Ramped in again (10 ms) by the end of the publishing phase.
        ASSERT_EQ(s.Gain, 1.0) << "t=" << t;
        ASSERT_GT(s.DeviceForce[2], 1.0) << "t=" << t;
      }
      if (since > 0 && since <= 4)
      {
        // Within the timeout the force is still all there.
        ASSERT_EQ(s.WatchdogActive, 0u) << "t=" << t;
        ASSERT_EQ(s.Gain, 1.0) << "t=" << t;
      }
      if (since >= 6)
      {
        ASSERT_EQ(s.WatchdogActive, 1u) << "t=" << t;
        ASSERT_GT(s.ModelForce[2], 1.0) << "t=" << t; // still in contact
      }
      if (since >= 10 && (s.DeviceForce[0] != 0 || s.DeviceForce[1] != 0 || s.DeviceForce[2] != 0))
      {
        if (late++ < 5)
        {
          char text[160];
          std::snprintf(text, sizeof(text), "\n  t0=%.3f s: %.3g N at t0 + %ld ms (gain %.3g)",
            double(last) * 0.001, s.DeviceForce[2], since, s.Gain);
          lateExamples += text;
        }
      }
    }
  }
  EXPECT_EQ(late, 0) << late
                     << " ticks at or after t0 + 10 ms had a force that is not exactly zero; "
                        "first ones:"
                     << lateExamples;
  server.PublishStatistics();
  EXPECT_EQ(client.Statistics().WatchdogTrips, 300u);
  server.Close();
}

// A client that crashes without Disconnect leaves its publisher claim: the
// server keeps serving (the loop ticks, the device is read), its watchdog
// holds the force at zero, it frees the dead client's claim, and the next
// client connects and is served.
TEST(HapticShm, ServerSurvivesClientCrash)
{
  VirtualDevice dev;
  dev.SetTrajectory(InContact());
  HapticLoop loop(&dev, ServerConfig());
  HapticServer server;
  const std::string name = UniqueName();
  std::string e;
  ASSERT_TRUE(server.Open(name, loop, e)) << e;
  server.SetRunning();
  const double k = 400, c = 2;
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0)
  {
    HapticClient crashing;
    std::string err;
    if (!crashing.Connect(name, err))
    {
      _exit(3);
    }
    crashing.PublishSimulation(Floor(k, c));
    _exit(1); // a crash: no Disconnect, no destructors
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << "the child could not connect";
  EXPECT_EQ(server.Segment()->Header.ClientPid.load(), child); // the dead client's claim

  // The loop serves on: the dead client's last state arrives at the first
  // tick, then nothing more.
  double t = 0;
  bool pushed = false;
  for (int i = 0; i < 200; ++i, t = i * 0.001)
  {
    loop.Tick(t);
    const LoopState s = loop.Latest();
    ASSERT_EQ(s.Status, DeviceStatus::Ok);
    ASSERT_EQ(s.Tick, uint64_t(i + 1));
    ASSERT_EQ(s.HaveSimulation, 1u);
    pushed = pushed || s.DeviceForce[2] > 0;
    if (t >= 0.011)
    {
      ASSERT_EQ(s.WatchdogActive, 1u) << "t=" << t;
      ASSERT_EQ(s.DeviceForce[0], 0.0) << "t=" << t;
      ASSERT_EQ(s.DeviceForce[1], 0.0) << "t=" << t;
      ASSERT_EQ(s.DeviceForce[2], 0.0) << "t=" << t;
      ASSERT_GT(s.ModelForce[2], 1.0) << "t=" << t;
    }
    if (i % 5 == 0)
    {
      server.Update(); // the server's main loop; frees the claim (every 20th call)
    }
  }
  EXPECT_TRUE(pushed) << "the crashed client's state never reached the loop";
  EXPECT_EQ(server.Segment()->Header.ClientPid.load(), 0) << "the dead client's claim is held";
  EXPECT_EQ(loop.Statistics().WatchdogTrips, 1u);
  EXPECT_EQ(loop.Statistics().StalledSimulationReads, 0u);

  // The next client.
  HapticClient next;
  ASSERT_TRUE(next.Connect(name, e)) << e;
  EXPECT_TRUE(next.Running());
  EXPECT_EQ(server.Segment()->Header.ClientPid.load(), getpid());
  bool back = false;
  for (int i = 0; i < 50 && !back; ++i, t += 0.001)
  {
    next.PublishSimulation(Floor(k, c));
    loop.Tick(t);
    const LoopState s = next.Latest();
    EXPECT_EQ(s.Status, DeviceStatus::Ok);
    back = s.WatchdogActive == 0 && s.Gain == 1.0 && s.DeviceForce[2] > 1.0;
  }
  EXPECT_TRUE(back) << "the next client's force did not come back";
  server.Close();
}

// A client that dies in the middle of a write leaves the simulation state
// locked: the loop never waits for it (it counts the stalled reads), the
// watchdog takes the force to zero, the server frees the claim without
// letting the half-written state through (the force stays zero), and the
// next client's states arrive again.
TEST(HapticShm, ServerSurvivesClientCrashInTheMiddleOfAWrite)
{
  VirtualDevice dev;
  dev.SetTrajectory(InContact());
  HapticLoop loop(&dev, ServerConfig());
  HapticServer server;
  const std::string name = UniqueName();
  std::string e;
  ASSERT_TRUE(server.Open(name, loop, e)) << e;
  server.SetRunning();
  const double k = 400, c = 2;
  double t = 0;
  HapticClient first;
  ASSERT_TRUE(first.Connect(name, e)) << e;
  for (int i = 0; i < 30; ++i, t += 0.001)
  {
    first.PublishSimulation(Floor(k, c));
    loop.Tick(t);
  }
  ASSERT_GT(loop.Latest().DeviceForce[2], 1.0);
  first.Disconnect();
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0)
  {
    HapticClient crashing;
    std::string err;
    if (!crashing.Connect(name, err))
    {
      _exit(3);
    }
    crashing.PublishSimulation(Floor(k, c));
    // Killed between the two sequence stores of the next write: the
    // sequence number stays odd (the segment's mapping is shared with the
    // parent's since the fork).
    reinterpret_cast<std::atomic<uint64_t>*>(&server.Segment()->Simulation)->fetch_add(1);
    _exit(1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << "the child could not connect";
  ASSERT_TRUE(server.Segment()->Simulation.WriteInFlight());
  const double crash = t;
  for (int i = 0; i < 50; ++i, t += 0.001)
  {
    loop.Tick(t); // never blocks on the dead writer
    const LoopState s = loop.Latest();
    ASSERT_EQ(s.Status, DeviceStatus::Ok);
    if (t >= crash + 0.011)
    {
      ASSERT_EQ(s.DeviceForce[2], 0.0) << "t=" << t;
    }
  }
  EXPECT_GE(loop.Statistics().StalledSimulationReads, 49u);
  server.PublishStatistics();
  EXPECT_FALSE(server.Segment()->Simulation.WriteInFlight());
  EXPECT_EQ(server.Segment()->Header.ClientPid.load(), 0);
  for (int i = 0; i < 50; ++i, t += 0.001)
  {
    loop.Tick(t); // no client: no force
    const LoopState s = loop.Latest();
    ASSERT_EQ(s.DeviceForce[0], 0.0) << "t=" << t;
    ASSERT_EQ(s.DeviceForce[1], 0.0) << "t=" << t;
    ASSERT_EQ(s.DeviceForce[2], 0.0) << "t=" << t;
  }
  HapticClient next;
  ASSERT_TRUE(next.Connect(name, e)) << e;
  const uint64_t stalled = loop.Statistics().StalledSimulationReads;
  bool back = false;
  for (int i = 0; i < 50 && !back; ++i, t += 0.001)
  {
    next.PublishSimulation(Floor(k, c));
    loop.Tick(t);
    const LoopState s = next.Latest();
    back = s.WatchdogActive == 0 && s.Gain == 1.0 && s.DeviceForce[2] > 1.0;
  }
  EXPECT_TRUE(back) << "the next client's force did not come back";
  EXPECT_EQ(loop.Statistics().StalledSimulationReads, stalled);
  server.Close();
}

// The reconnecting client: no server yet (back-off 10 ms doubling to 1 s),
// a server, the server gone (disconnected, zero force, "device lost"), and
// a new server on the same name, connected again by Poll alone.
TEST(HapticReconnect, LosesAndRegainsServer)
{
  const std::string name = UniqueName();
  ReconnectingClient link(name);
  EXPECT_EQ(link.Name(), name);
  EXPECT_FALSE(link.Connected());
  EXPECT_FALSE(link.Running());
  EXPECT_NE(link.LastError().find("device lost"), std::string::npos) << link.LastError();

  // No server: attempts 10, 20, 40, ... ms apart, then every second.
  double now = 100.0;
  EXPECT_FALSE(link.Poll(now));
  EXPECT_NE(link.LastError().find("device lost: haptic server not running"), std::string::npos)
    << link.LastError();
  std::vector<double> waits;
  for (int i = 0; i < 10; ++i)
  {
    waits.push_back(link.RetryDelay());
    const double next = link.NextAttempt();
    EXPECT_NEAR(next - now, link.RetryDelay(), 1e-9);
    EXPECT_FALSE(link.Poll(next - 1e-4)); // not yet: no attempt
    EXPECT_EQ(link.NextAttempt(), next);
    now = next;
    EXPECT_FALSE(link.Poll(now)); // an attempt, which fails
  }
  const std::vector<double> expected = { 0.01, 0.02, 0.04, 0.08, 0.16, 0.32, 0.64, 1.0, 1.0, 1.0 };
  ASSERT_EQ(waits.size(), expected.size());
  for (size_t i = 0; i < waits.size(); ++i)
  {
    EXPECT_NEAR(waits[i], expected[i], 1e-12) << i;
  }
  LoopState s = link.Latest();
  EXPECT_EQ(s.Status, DeviceStatus::Disconnected);
  EXPECT_EQ(s.DeviceForce[2], 0.0);
  EXPECT_EQ(link.MaxForce(), 0.0);
  link.PublishSimulation(Floor(400, 2)); // a no-op

  // A server: connected at the next attempt (within a second).
  const double k = 400, c = 2;
  double t = 0;
  {
    VirtualDevice dev;
    dev.SetTrajectory(InContact());
    HapticLoop loop(&dev, ServerConfig());
    HapticServer server;
    std::string e;
    ASSERT_TRUE(server.Open(name, loop, e)) << e;
    server.SetRunning();
    const double started = now;
    while (!link.Poll(now) && now < started + 1.5)
    {
      now += 0.001;
    }
    ASSERT_TRUE(link.Connected()) << link.LastError();
    EXPECT_LE(now - started, 1.0 + 1e-9);
    EXPECT_EQ(link.Reconnects(), 0); // the first connection
    EXPECT_EQ(link.LastError(), "");
    EXPECT_EQ(link.MaxForce(), loop.MaxForce());
    for (int i = 0; i < 30; ++i, t += 0.001)
    {
      link.PublishSimulation(Floor(k, c));
      loop.Tick(t);
    }
    s = link.Latest();
    EXPECT_EQ(s.Status, DeviceStatus::Ok);
    EXPECT_EQ(s.HaveSimulation, 1u);
    EXPECT_GT(s.DeviceForce[2], 1.0);

    // The server goes: without even a Poll the link reports it.
    server.Close();
    EXPECT_FALSE(link.Connected());
    s = link.Latest();
    EXPECT_EQ(s.Status, DeviceStatus::Disconnected);
    EXPECT_EQ(s.DeviceForce[0], 0.0);
    EXPECT_EQ(s.DeviceForce[1], 0.0);
    EXPECT_EQ(s.DeviceForce[2], 0.0);
    EXPECT_EQ(s.Gain, 0.0);
    EXPECT_NE(link.LastError().find("device lost"), std::string::npos) << link.LastError();
    EXPECT_NE(link.LastError().find("stopped"), std::string::npos) << link.LastError();
    now += 0.001;
    EXPECT_FALSE(link.Poll(now)); // drops the server, next attempt in 10 ms
    EXPECT_NEAR(link.NextAttempt() - now, 0.01, 1e-12);
    EXPECT_NE(link.LastError().find("device lost: haptic server on '" + name + "' stopped"),
      std::string::npos)
      << link.LastError();
    s = link.Latest();
    EXPECT_EQ(s.Status, DeviceStatus::Disconnected);
    EXPECT_EQ(s.DeviceForce[2], 0.0);
    EXPECT_EQ(s.ModelForce[2], 0.0);
    link.PublishSimulation(Floor(k, c)); // a no-op
    now += 0.02;
    EXPECT_FALSE(link.Poll(now)); // tries, fails: nobody serves the name
    EXPECT_NE(link.LastError().find("device lost: haptic server not running"), std::string::npos)
      << link.LastError();
  }

  // A new server on the same name.
  VirtualDevice dev;
  dev.SetTrajectory(InContact());
  HapticLoop loop(&dev, ServerConfig());
  HapticServer server;
  std::string e;
  ASSERT_TRUE(server.Open(name, loop, e)) << e;
  server.SetRunning();
  const double started = now;
  while (!link.Poll(now) && now < started + 1.5)
  {
    now += 0.001;
  }
  ASSERT_TRUE(link.Connected()) << link.LastError();
  EXPECT_LE(now - started, 0.02 + 1e-9); // the back-off restarted at the loss
  EXPECT_EQ(link.Reconnects(), 1);
  EXPECT_EQ(link.LastError(), "");
  t = 0;
  for (int i = 0; i < 30; ++i, t += 0.001)
  {
    link.PublishSimulation(Floor(k, c));
    loop.Tick(t);
  }
  s = link.Latest();
  EXPECT_EQ(s.Status, DeviceStatus::Ok);
  EXPECT_EQ(s.HaveSimulation, 1u);
  EXPECT_EQ(s.Tick, 30u);
  EXPECT_NEAR(s.ModelForce[2], FloorForce(s.Pose, k, c), 1e-9);
  EXPECT_GT(s.DeviceForce[2], 1.0);
  server.Close();
}

// The real server process: poses follow the trajectory, forces follow the
// published model within the device limit, the watchdog ramps the force to
// zero when the client goes silent, and SIGTERM removes the segment.
TEST(HapticServerProcess, ServesTrajectoryWatchdogAndSigterm)
{
  ASSERT_FALSE(HssPath.empty()) << "pass the hss tool as --hss PATH";
  const std::string traj = WriteFile("traj.csv", TrajectoryCsv);
  Trajectory tr;
  std::string e;
  ASSERT_TRUE(tr.Load(traj, e)) << e;
  ServerProcess server(UniqueName());
  // This client publishes from a polling loop that a loaded machine (or a
  // sanitizer build) may stall for more than the default 5 ms: the in-process
  // watchdog's 50 ms + 10 ms keep its full-force phases reachable. The
  // default's timing: HapticShm.ServerWatchdogZeroWithin10ms.
  ASSERT_TRUE(server.Spawn({ "--virtual", traj, "--seconds", "60", "--json", "--watchdog-timeout",
    "0.05", "--watchdog-ramp", "0.01" }));
  HapticClient client;
  ASSERT_TRUE(client.Connect(server.Name, e, 30.0)) << e << "\n" << server.Stderr();
  ASSERT_TRUE(WaitFor([&] { return client.Running(); }, 30.0));
  EXPECT_EQ(client.ServerPid(), server.Pid);
  EXPECT_EQ(client.DeviceDriver(), "virtual");
  const double maxForce = client.MaxForce();
  EXPECT_EQ(maxForce, DeviceLimits{}.MaxForce);

  // Phase 1: publish the floor about every millisecond through the scripted
  // dive, hold and exit (loop time 0 .. 2.2 s).
  const double k = 400, c = 2;
  std::vector<LoopState> samples;
  uint64_t lastTick = 0;
  const bool phase1 = WaitFor(
    [&]
    {
      client.PublishSimulation(Floor(k, c));
      const LoopState s = client.Latest();
      if (s.Tick != lastTick && s.HaveSimulation)
      {
        lastTick = s.Tick;
        samples.push_back(s);
      }
      return s.Time > 2.2;
    },
    60.0);
  ASSERT_TRUE(phase1) << "the server's loop time did not reach 2.2 s";
  ASSERT_GT(samples.size(), 50u);
  int pushing = 0, free = 0;
  for (const LoopState& s : samples)
  {
    ASSERT_EQ(s.Status, DeviceStatus::Ok);
    double p[3], v[3];
    tr.Evaluate(s.Time, p, v);
    for (int i = 0; i < 3; ++i)
    {
      EXPECT_EQ(s.Pose.Position[i], p[i]) << "t=" << s.Time;
      EXPECT_EQ(s.Pose.Velocity[i], v[i]) << "t=" << s.Time;
    }
    ExpectConsistent(s, k, c, maxForce);
    pushing += s.DeviceForce[2] > 1.0 ? 1 : 0;
    free += s.Pose.Position[2] > 0 ? 1 : 0;
  }
  EXPECT_GT(pushing, 10) << "no sample felt the floor";
  EXPECT_GT(free, 10);
  for (size_t i = 1; i < samples.size(); ++i)
  {
    EXPECT_GT(samples[i].Tick, samples[i - 1].Tick);
    EXPECT_GT(samples[i].Time, samples[i - 1].Time);
  }

  // Phase 2: in contact for good (t > 2.5). Once the full force is felt, the
  // client goes silent: the watchdog takes the force down to zero while the
  // model still pushes, and the gain never rises meanwhile.
  ASSERT_TRUE(WaitFor(
    [&]
    {
      client.PublishSimulation(Floor(k, c));
      const LoopState s = client.Latest();
      return s.Time > 2.6 && s.Gain == 1.0 && s.DeviceForce[2] > 1.0;
    },
    60.0));
  const uint64_t tripsBefore = client.Statistics().WatchdogTrips;
  std::vector<LoopState> silent;
  ASSERT_TRUE(WaitFor(
    [&]
    {
      const LoopState s = client.Latest();
      if (silent.empty() || s.Tick != silent.back().Tick)
      {
        silent.push_back(s);
      }
      return s.WatchdogActive && s.Gain == 0.0;
    },
    30.0));
  for (size_t i = 1; i < silent.size(); ++i)
  {
    EXPECT_LE(silent[i].Gain, silent[i - 1].Gain);
  }
  const LoopState off = silent.back();
  EXPECT_EQ(off.DeviceForce[0], 0.0);
  EXPECT_EQ(off.DeviceForce[1], 0.0);
  EXPECT_EQ(off.DeviceForce[2], 0.0);
  EXPECT_GT(off.ModelForce[2], 1.0);
  ExpectConsistent(off, k, c, maxForce);
  EXPECT_TRUE(WaitFor([&] { return client.Statistics().WatchdogTrips > tripsBefore; }, 30.0));
  // Publishing again brings the force back (ramp-in).
  ASSERT_TRUE(WaitFor(
    [&]
    {
      client.PublishSimulation(Floor(k, c));
      const LoopState s = client.Latest();
      return !s.WatchdogActive && s.Gain > 0.0 && s.DeviceForce[2] > 0.0;
    },
    30.0));
  EXPECT_EQ(client.LastError(), "");

  // SIGTERM: clean exit, segment removed, the client learns it.
  ASSERT_EQ(kill(server.Pid, SIGTERM), 0);
  int status = 0;
  ASSERT_TRUE(server.Wait(30.0, status));
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << server.Stderr();
  EXPECT_FALSE(SegmentExists(server.Name));
  EXPECT_FALSE(client.Running());
  EXPECT_NE(client.LastError().find("stopped"), std::string::npos) << client.LastError();
  EXPECT_EQ(client.Latest().DeviceForce[2], 0.0);
  const std::string out = server.Stdout();
  const Json::Value j = hss::haptic::test::ParseJson(out);
  EXPECT_EQ(j["stopped_by"].asString(), "signal") << out;
  EXPECT_EQ(j["driver"].asString(), "virtual") << out;
  EXPECT_TRUE(j["non_finite_forces"].isNumeric() && j["non_finite_forces"].asDouble() == 0) << out;
}

// --seconds ends the server by itself; a second server refuses the live
// name; a killed server leaves a stale segment that clients report and the
// next server replaces.
TEST(HapticServerProcess, TimeoutLiveNameAndKilledServer)
{
  ASSERT_FALSE(HssPath.empty()) << "pass the hss tool as --hss PATH";
  const std::string traj = WriteFile("traj2.csv", TrajectoryCsv);
  const std::string name = UniqueName();
  std::string e;
  {
    ServerProcess a(name);
    ASSERT_TRUE(a.Spawn({ "--virtual", traj, "--seconds", "60" }));
    HapticClient client;
    ASSERT_TRUE(client.Connect(name, e, 30.0)) << e << "\n" << a.Stderr();
    ASSERT_TRUE(WaitFor([&] { return client.Running(); }, 30.0));

    ServerProcess b(name);
    ASSERT_TRUE(b.Spawn({ "--virtual", traj, "--seconds", "60" }));
    int status = 0;
    ASSERT_TRUE(b.Wait(30.0, status));
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1);
    EXPECT_NE(b.Stderr().find("already serving"), std::string::npos) << b.Stderr();
    b.Name = UniqueName(); // its destructor must not remove a's segment
    EXPECT_TRUE(client.Running());

    // SIGKILL: no cleanup. The client notices the dead server.
    ASSERT_EQ(kill(a.Pid, SIGKILL), 0);
    ASSERT_TRUE(a.Wait(30.0, status));
    ASSERT_TRUE(WaitFor([&] { return !client.Running(); }, 30.0));
    EXPECT_NE(client.LastError().find("died"), std::string::npos) << client.LastError();
    EXPECT_EQ(client.Latest().Status, DeviceStatus::Disconnected);
    EXPECT_TRUE(SegmentExists(name));
    HapticClient other;
    EXPECT_FALSE(other.Connect(name, e));
    EXPECT_NE(e.find("stale"), std::string::npos) << e;
    a.Name = UniqueName(); // keep the stale segment for the next server
  }
  ServerProcess c(name);
  ASSERT_TRUE(c.Spawn({ "--virtual", traj, "--seconds", "0.5", "--json" }));
  int status = 0;
  ASSERT_TRUE(c.Wait(60.0, status));
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << c.Stderr();
  EXPECT_NE(c.Stderr().find("replaced the stale segment"), std::string::npos) << c.Stderr();
  EXPECT_EQ(hss::haptic::test::ParseJson(c.Stdout())["stopped_by"].asString(), "time")
    << c.Stdout();
  EXPECT_FALSE(SegmentExists(name));

  // Bad arguments name the problem.
  ServerProcess d(UniqueName());
  ASSERT_TRUE(d.Spawn({ "--virtual", TmpDir + "/missing.csv" }));
  ASSERT_TRUE(d.Wait(30.0, status));
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1);
  EXPECT_NE(d.Stderr().find("missing.csv"), std::string::npos) << d.Stderr();
  EXPECT_FALSE(SegmentExists(d.Name));
}

// The reconnecting client against the real server process, with the
// simulation publishing from a thread of its own meanwhile: SIGKILL of the
// server (device lost, zero force), a new server replaces the stale segment,
// the link connects again by itself, and a clean stop is reported too.
TEST(HapticServerProcess, ReconnectingClientSurvivesServerRestart)
{
  ASSERT_FALSE(HssPath.empty()) << "pass the hss tool as --hss PATH";
  const std::string traj = WriteFile("traj3.csv", TrajectoryCsv);
  const std::string name = UniqueName();
  ReconnectingClient link(name);
  std::atomic<bool> stop{ false };
  std::atomic<uint64_t> published{ 0 };
  std::thread simulation(
    [&]
    {
      while (!stop.load())
      {
        link.PublishSimulation(Floor(400, 2));
        (void)link.Latest();
        (void)link.LastError();
        published.fetch_add(1);
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    });
  auto served = [&]
  {
    link.Poll(Now());
    const LoopState s = link.Latest();
    return link.Connected() && s.Status == DeviceStatus::Ok && s.HaveSimulation == 1;
  };
  {
    ServerProcess a(name);
    ASSERT_TRUE(a.Spawn({ "--virtual", traj, "--seconds", "60" }));
    ASSERT_TRUE(WaitFor(served, 30.0)) << link.LastError() << "\n" << a.Stderr();
    EXPECT_EQ(link.Reconnects(), 0);
    ASSERT_EQ(kill(a.Pid, SIGKILL), 0);
    int status = 0;
    ASSERT_TRUE(a.Wait(30.0, status));
    ASSERT_TRUE(WaitFor([&] { return !link.Poll(Now()) && !link.Connected(); }, 30.0));
    EXPECT_NE(link.LastError().find("device lost"), std::string::npos) << link.LastError();
    const LoopState s = link.Latest();
    EXPECT_EQ(s.Status, DeviceStatus::Disconnected);
    EXPECT_EQ(s.DeviceForce[0], 0.0);
    EXPECT_EQ(s.DeviceForce[1], 0.0);
    EXPECT_EQ(s.DeviceForce[2], 0.0);
    a.Name = UniqueName(); // keep the stale segment for the next server
  }
  ServerProcess b(name);
  ASSERT_TRUE(b.Spawn({ "--virtual", traj, "--seconds", "60" }));
  ASSERT_TRUE(WaitFor(served, 30.0)) << link.LastError() << "\n" << b.Stderr();
  EXPECT_EQ(link.Reconnects(), 1);
  EXPECT_NE(b.Stderr().find("replaced the stale segment"), std::string::npos) << b.Stderr();
  ASSERT_EQ(kill(b.Pid, SIGTERM), 0);
  int status = 0;
  ASSERT_TRUE(b.Wait(30.0, status));
  ASSERT_TRUE(WaitFor([&] { return !link.Poll(Now()) && !link.Connected(); }, 30.0));
  EXPECT_NE(link.LastError().find("device lost: haptic server on '" + name + "' stopped"),
    std::string::npos)
    << link.LastError();
  EXPECT_EQ(link.Latest().DeviceForce[2], 0.0);
  stop = true;
  simulation.join();
  EXPECT_GT(published.load(), 0u);
}

// The watchdog options: the defaults reach the loop, bad values are refused.
TEST(HapticServerProcess, WatchdogOptions)
{
  ASSERT_FALSE(HssPath.empty()) << "pass the hss tool as --hss PATH";
  const std::string traj = WriteFile("traj4.csv", TrajectoryCsv);
  int status = 0;
  {
    ServerProcess a(UniqueName());
    ASSERT_TRUE(a.Spawn({ "--virtual", traj, "--seconds", "0.2", "--json" }));
    ASSERT_TRUE(a.Wait(60.0, status));
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << a.Stderr();
    const Json::Value ja = hss::haptic::test::ParseJson(a.Stdout());
    EXPECT_EQ(ja["watchdog_timeout_s"].asDouble(), 0.005) << a.Stdout();
    EXPECT_EQ(ja["watchdog_ramp_s"].asDouble(), 0.005) << a.Stdout();
    EXPECT_NE(
      a.Stderr().find("watchdog 5 ms + 5 ms ramp: publish at 250 Hz or more"), std::string::npos)
      << a.Stderr();
    EXPECT_EQ(a.Stderr().find("warning"), std::string::npos) << a.Stderr();
  }
  {
    ServerProcess b(UniqueName());
    ASSERT_TRUE(b.Spawn({ "--virtual", traj, "--seconds", "0.2", "--json", "--watchdog-timeout",
      "0.02", "--watchdog-ramp", "0.01" }));
    ASSERT_TRUE(b.Wait(60.0, status));
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << b.Stderr();
    const Json::Value jb = hss::haptic::test::ParseJson(b.Stdout());
    EXPECT_EQ(jb["watchdog_timeout_s"].asDouble(), 0.02) << b.Stdout();
    EXPECT_EQ(jb["watchdog_ramp_s"].asDouble(), 0.01) << b.Stdout();
    EXPECT_NE(
      b.Stderr().find("warning: --watchdog-timeout + --watchdog-ramp = 30 ms"), std::string::npos)
      << b.Stderr();
  }
  for (const auto& bad : std::vector<std::vector<std::string>>{ { "--watchdog-timeout", "0" },
         { "--watchdog-timeout", "soon" }, { "--watchdog-ramp", "-0.001" },
         { "--watchdog-ramp", "nan" } })
  {
    ServerProcess c(UniqueName());
    std::vector<std::string> args = { "--virtual", traj };
    args.insert(args.end(), bad.begin(), bad.end());
    ASSERT_TRUE(c.Spawn(args));
    ASSERT_TRUE(c.Wait(30.0, status));
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << bad[0] << " " << bad[1];
    EXPECT_NE(c.Stderr().find(bad[0] + " must be a number of seconds"), std::string::npos)
      << c.Stderr();
    EXPECT_NE(c.Stderr().find("'" + bad[1] + "'"), std::string::npos) << c.Stderr();
    EXPECT_FALSE(SegmentExists(c.Name));
  }
}

int main(int argc, char** argv)
{
  ::testing::InitGoogleTest(&argc, argv);
  for (int i = 1; i + 1 < argc; ++i)
  {
    if (std::string(argv[i]) == "--hss")
    {
      HssPath = argv[i + 1];
    }
  }
  const char* base = std::getenv("TMPDIR");
  std::string tmpl = std::string(base && *base ? base : "/tmp") + "/hss-shm-test-XXXXXX";
  if (!mkdtemp(tmpl.data()))
  {
    std::perror("mkdtemp");
    return 1;
  }
  TmpDir = tmpl;
  const int rc = RUN_ALL_TESTS();
  std::string cmd = "rm -rf '" + TmpDir + "'";
  if (std::system(cmd.c_str()) != 0)
  {
    std::fprintf(stderr, "could not remove %s\n", TmpDir.c_str());
  }
  return rc;
}
