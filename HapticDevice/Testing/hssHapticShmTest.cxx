// The haptic server's shared memory exchange: the segment, the client API,
// stale and foreign segments, and the real `hss haptic-server` process
// (passed as --hss PATH) serving a scripted trajectory to this process.
#include "hssHapticShm.h"
#include "hssHapticTestUtil.h"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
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
  ASSERT_TRUE(server.Spawn({ "--virtual", traj, "--seconds", "60", "--json" }));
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
  EXPECT_NE(out.find("\"stopped_by\": \"signal\""), std::string::npos) << out;
  EXPECT_NE(out.find("\"driver\": \"virtual\""), std::string::npos) << out;
  EXPECT_NE(out.find("\"non_finite_forces\": 0,"), std::string::npos) << out;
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
  EXPECT_NE(c.Stdout().find("\"stopped_by\": \"time\""), std::string::npos) << c.Stdout();
  EXPECT_FALSE(SegmentExists(name));

  // Bad arguments name the problem.
  ServerProcess d(UniqueName());
  ASSERT_TRUE(d.Spawn({ "--virtual", TmpDir + "/missing.csv" }));
  ASSERT_TRUE(d.Wait(30.0, status));
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1);
  EXPECT_NE(d.Stderr().find("missing.csv"), std::string::npos) << d.Stderr();
  EXPECT_FALSE(SegmentExists(d.Name));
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
