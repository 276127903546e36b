// End-to-end tests of the hidapi drivers against emulated hidraw devices.
//
// The test (host) builds a umockdev testbed with the sysfs tree of a device
// and its report descriptor, serves /dev/hidraw0 through ioctl/read/write
// handlers on its GLib main loop, and runs this same program as a client
// under LD_PRELOAD=libumockdev-preload.so.0. The client uses the real drivers
// (hidapi-hidraw, unmodified): enumerate, open, read reports, run the haptic
// loop and write force reports; the host checks the bytes it receives.
#include "hssHapticLoop.h"
#include "hssHapticTestJson.h"
#include "hssHapticTestUtil.h"
#include "hssHidDevice.h"
#include "hssHidReports.h"

#include <glib/gstdio.h>
#include <gtest/gtest.h>
#include <umockdev.h>

#include <linux/hidraw.h>
#include <sys/ioctl.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <functional>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

using namespace hss::haptic;
namespace wh = hss::haptic::woodenhaptics;

namespace
{
std::string SelfPath;
std::string CliPath; // the hss tool, for the command-line scenario
std::string CliOutDir;

// ---------------------------------------------------------------- client side
#define CLIENT_CHECK(cond)                                                                         \
  do                                                                                               \
  {                                                                                                \
    if (!(cond))                                                                                   \
    {                                                                                              \
      std::fprintf(stderr, "client check failed at line %d: %s\n", __LINE__, #cond);               \
      return 1;                                                                                    \
    }                                                                                              \
  } while (0)

using hss::haptic::test::WaitFor;

int ClientSpaceMouse()
{
  std::string error;
  const auto list = EnumerateHidDevices(&error);
  CLIENT_CHECK(list.size() == 1);
  CLIENT_CHECK(list[0].Driver == "spacemouse");
  CLIENT_CHECK(list[0].VendorId == 0x046d && list[0].ProductId == 0xc626);
  CLIENT_CHECK(list[0].Name.find("SpaceNavigator") != std::string::npos);
  CLIENT_CHECK(!list[0].ForceOutput);
  auto dev = OpenHidDevice(list[0].Path, error);
  if (!dev)
  {
    std::fprintf(stderr, "open failed: %s\n", error.c_str());
  }
  CLIENT_CHECK(dev);
  CLIENT_CHECK(!dev->CanOutputForce());
  // The host sends x,y,z = 100,-50,200; rx,ry,rz = 10,20,-30; buttons 0x2,
  // plus a short report and one with an unknown id.
  const bool got = WaitFor(
    [&]
    {
      const auto c = dev->Counters();
      return c.Reports >= 3 && c.Rejected >= 1 && c.Ignored >= 1;
    },
    5.0);
  if (!got)
  {
    const auto c = dev->Counters();
    std::fprintf(stderr, "client: reports %llu rejected %llu ignored %llu read errors %llu\n",
      (unsigned long long)c.Reports, (unsigned long long)c.Rejected, (unsigned long long)c.Ignored,
      (unsigned long long)c.ReadErrors);
  }
  CLIENT_CHECK(got);
  const std::vector<double> raw = dev->RawAxes();
  CLIENT_CHECK(raw.size() == 6);
  const double expected[6] = { 100, -50, 200, 10, 20, -30 };
  for (int i = 0; i < 6; ++i)
  {
    CLIENT_CHECK(raw[i] == expected[i]);
  }
  DevicePose pose;
  CLIENT_CHECK(dev->Read(0, pose) == DeviceStatus::Ok);
  CLIENT_CHECK(std::fabs(pose.Position[0] - 100.0 / 350 * 0.05) < 1e-12);
  CLIENT_CHECK(std::fabs(pose.Position[1] + 200.0 / 350 * 0.05) < 1e-12); // y up = -z
  CLIENT_CHECK(std::fabs(pose.Position[2] + 50.0 / 350 * 0.05) < 1e-12);  // z = y
  CLIENT_CHECK(pose.Buttons == 0x2);
  const double f[3] = { 1, 0, 0 };
  CLIENT_CHECK(!dev->WriteForce(f));
  std::fprintf(stderr, "client: closing an idle device\n");
  dev->Close(); // the device is idle: Close must interrupt the blocking read
  std::fprintf(stderr, "client: closed\n");
  CLIENT_CHECK(dev->Counters().Writes == 0);
  std::printf("client spacemouse: ok\n");
  return 0;
}

SimulationState Wall()
{
  // Plane through z = 0 with normal +z, 500 N/m: the host's device sits at
  // z = -3 mm, so the model force is +1.5 N along z.
  SimulationState s;
  s.NumContacts = 1;
  s.Contacts[0] = ContactPlane{ { 0, 0, 0 }, { 0, 0, 1 }, 500, 0 };
  return s;
}

int ClientForce(bool unplug)
{
  std::string error;
  const auto list = EnumerateHidDevices(&error);
  CLIENT_CHECK(list.size() == 1);
  CLIENT_CHECK(list[0].Driver == "hss-ff");
  CLIENT_CHECK(list[0].VendorId == hssff::VendorId && list[0].ProductId == hssff::ProductId);
  CLIENT_CHECK(list[0].ForceOutput);
  auto dev = OpenHidDevice(list[0].Path, error);
  if (!dev)
  {
    std::fprintf(stderr, "open failed: %s\n", error.c_str());
  }
  CLIENT_CHECK(dev);
  LoopConfig cfg;
  cfg.RampInSeconds = 0.05;
  cfg.RealTimePriority = false;
  cfg.ReconnectInitialDelay = 0.005;
  cfg.ReconnectMaxDelay = 0.04;
  HapticLoop loop(dev.get(), cfg);
  loop.SetFilter(std::make_unique<ClampFilter>(100.0));
  std::atomic<bool> simStop{ false };
  std::thread sim(
    [&]
    {
      while (!simStop)
      {
        loop.PublishSimulation(Wall());
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    });
  CLIENT_CHECK(loop.Start());
  const bool full = WaitFor(
    [&]
    {
      const LoopState s = loop.Latest();
      return s.Status == DeviceStatus::Ok && s.Gain >= 1.0;
    },
    5.0);
  CLIENT_CHECK(full);
  LoopState s = loop.Latest();
  CLIENT_CHECK(std::fabs(s.Pose.Position[0] - 0.001) < 1e-9);
  CLIENT_CHECK(std::fabs(s.Pose.Position[1] - 0.002) < 1e-9);
  CLIENT_CHECK(std::fabs(s.Pose.Position[2] + 0.003) < 1e-9);
  CLIENT_CHECK(s.Pose.Buttons == 0x5);
  CLIENT_CHECK(std::fabs(s.DeviceForce[2] - 1.5) < 1e-9);
  const auto raw = dev->RawAxes();
  CLIENT_CHECK(raw.size() == 7 && raw[0] == 1000 && raw[1] == 2000 && raw[2] == -3000);
  const uint64_t writes0 = dev->Counters().Writes;
  CLIENT_CHECK(WaitFor([&] { return dev->Counters().Writes >= writes0 + 20; }, 5.0));
  CLIENT_CHECK(WaitFor([&] { return dev->Counters().Rejected >= 1; }, 5.0));
  if (unplug)
  {
    // The host removes the device after it has served a number of reports.
    const bool gone =
      WaitFor([&] { return loop.Latest().Status == DeviceStatus::Disconnected; }, 5.0);
    CLIENT_CHECK(gone);
    const uint64_t tick0 = loop.Latest().Tick;
    // Attempts made before the unplug (while the device came up) do not count.
    const uint64_t attempts0 = loop.Statistics().ReconnectAttempts;
    CLIENT_CHECK(
      WaitFor([&] { return loop.Statistics().ReconnectAttempts >= attempts0 + 3; }, 5.0));
    s = loop.Latest();
    CLIENT_CHECK(s.Tick > tick0 + 10); // the loop keeps running
    CLIENT_CHECK(s.Status == DeviceStatus::Disconnected);
    CLIENT_CHECK(s.DeviceForce[0] == 0 && s.DeviceForce[1] == 0 && s.DeviceForce[2] == 0);
    CLIENT_CHECK(!loop.LastError().empty());
    CLIENT_CHECK(dev->Counters().ReadErrors >= 1);
    std::printf("client unplug: error reported: %s\n", loop.LastError().c_str());
  }
  loop.Stop();
  simStop = true;
  sim.join();
  dev->Close();
  std::printf("client force%s: ok\n", unplug ? " + unplug" : "");
  return 0;
}

// ---- WoodenHaptics and the input watchdog ----------------------------------
// The emulated WoodenHaptics holds pose 3 of hssWoodenHapticsTest: counts
// (8192, 3000, 6000), q = (pi/4, pi/4, pi/2), which PROTOCOL.md's forward
// kinematics puts at W = (0.1025 + 0.1 sqrt 2, 0.205 / sqrt 2,
// 0.1025 + 0.1 sqrt 2 - 0.220) = (0.243921, 0.144957, 0.023921) m.
const int16_t WhCounts[3] = { 8192, 3000, 6000 };
const double WhForce[3] = { 1.0, -2.0, 1.5 }; // N, frame W

SimulationState ConstantForce(const double f[3])
{
  SimulationState s;
  s.Force[0] = f[0], s.Force[1] = f[1], s.Force[2] = f[2];
  return s;
}

/// A haptic loop commanding a constant force (interpolation mode) with a
/// publisher thread, as `hss device-monitor --force` runs it.
struct ForceRun
{
  ForceRun(Device* dev, const double f[3])
    : Loop(dev, Config())
  {
    std::memcpy(this->F, f, sizeof(this->F));
    this->Loop.SetFilter(std::make_unique<ClampFilter>(100.0));
    this->Loop.PublishSimulation(ConstantForce(this->F));
    this->Publisher = std::thread(
      [this]
      {
        while (!this->Stop)
        {
          this->Loop.PublishSimulation(ConstantForce(this->F));
          std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
      });
    this->Loop.Start();
  }
  ~ForceRun() { this->Finish(); }
  void Finish()
  {
    this->Loop.Stop();
    this->Stop = true;
    if (this->Publisher.joinable())
    {
      this->Publisher.join();
    }
  }
  static LoopConfig Config()
  {
    LoopConfig cfg;
    cfg.Mode = ForceMode::Interpolate;
    cfg.RampInSeconds = 0.05;
    cfg.RealTimePriority = false;
    return cfg;
  }
  double F[3];
  HapticLoop Loop;
  std::atomic<bool> Stop{ false };
  std::thread Publisher;
};

std::unique_ptr<HidDevice> OpenOnly(const char* driver, const std::string& configPath)
{
  std::string error;
  const auto list = EnumerateHidDevices(&error);
  if (list.size() != 1 || list[0].Driver != driver)
  {
    std::fprintf(stderr, "client: expected one %s device, found %zu\n", driver, list.size());
    return nullptr;
  }
  HidOpenOptions options;
  if (!configPath.empty() && !wh::LoadConfig(configPath, options.WoodenHaptics, error))
  {
    std::fprintf(stderr, "client: %s\n", error.c_str());
    return nullptr;
  }
  auto dev = OpenHidDevice(list[0].Path, error, options);
  if (!dev)
  {
    std::fprintf(stderr, "open failed: %s\n", error.c_str());
  }
  return dev;
}

bool Zero3(const double f[3])
{
  return f[0] == 0 && f[1] == 0 && f[2] == 0;
}

/// Waits (up to `seconds`) until the loop has been stalled for `lastMs`
/// without a break: the host's stall, not a moment in which this process
/// was not scheduled and read its reports late (the driver then stalls for
/// a few ms, rightly, and recovers on the late report).
bool WaitForLastingStall(HapticLoop& loop, double seconds, int lastMs = 60)
{
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end)
  {
    if (!WaitFor([&] { return loop.Latest().Status == DeviceStatus::Stalled; },
          std::chrono::duration<double>(end - std::chrono::steady_clock::now()).count()))
    {
      return false;
    }
    const auto since = std::chrono::steady_clock::now();
    bool held = true;
    while (held && std::chrono::steady_clock::now() - since < std::chrono::milliseconds(lastMs))
    {
      held = loop.Latest().Status == DeviceStatus::Stalled;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    if (held)
    {
      return true;
    }
  }
  return false;
}

int ClientWoodenForce(const std::string& configPath)
{
  std::string error;
  const auto list = EnumerateHidDevices(&error);
  CLIENT_CHECK(list.size() == 1);
  CLIENT_CHECK(list[0].Driver == "woodenhaptics");
  CLIENT_CHECK(list[0].VendorId == 0x1234 && list[0].ProductId == 0x0006);
  CLIENT_CHECK(list[0].ForceOutput);
  CLIENT_CHECK(list[0].Name == "WoodenHaptics (mbed.org HID DEVICE)");
  auto dev = OpenOnly("woodenhaptics", configPath);
  CLIENT_CHECK(dev);
  CLIENT_CHECK(dev->CanOutputForce());
  CLIENT_CHECK(dev->StallTimeout() == 0.020);
  CLIENT_CHECK(dev->Limits().MaxForce == 12.0);
  auto* wooden = dynamic_cast<WoodenHapticsDevice*>(dev.get());
  CLIENT_CHECK(wooden && wooden->Config().GConstant == 0.0); // from the config file
  ForceRun run(dev.get(), WhForce);
  HapticLoop& loop = run.Loop;
  auto full = [&]
  {
    const LoopState s = loop.Latest();
    return s.Status == DeviceStatus::Ok && s.Gain >= 1.0;
  };
  CLIENT_CHECK(WaitFor(full, 5.0));
  LoopState s = loop.Latest();
  CLIENT_CHECK(std::fabs(s.Pose.Position[0] - (0.1025 + 0.1 * std::sqrt(2.0))) < 1e-12);
  CLIENT_CHECK(std::fabs(s.Pose.Position[1] - 0.205 / std::sqrt(2.0)) < 1e-12);
  CLIENT_CHECK(std::fabs(s.Pose.Position[2] - (0.1025 + 0.1 * std::sqrt(2.0) - 0.220)) < 1e-12);
  for (int i = 0; i < 3; ++i)
  {
    CLIENT_CHECK(s.DeviceForce[i] == WhForce[i]);
  }
  const auto raw = dev->RawAxes();
  CLIENT_CHECK(raw.size() == 3 && raw[0] == 8192 && raw[1] == 3000 && raw[2] == 6000);
  // The host stops reporting once it has seen the full currents 100 times
  // (for 300 ms).
  CLIENT_CHECK(WaitForLastingStall(loop, 5.0));
  CLIENT_CHECK(dev->Stalled());
  std::printf("client: %s\n", loop.LastError().c_str());
  CLIENT_CHECK(loop.LastError().find("stalled") != std::string::npos);
  CLIENT_CHECK(Zero3(loop.Latest().DeviceForce));
  CLIENT_CHECK(WaitFor(
    [&]
    {
      int16_t mA[3];
      wooden->LastCurrents(mA);
      return mA[0] == 0 && mA[1] == 0 && mA[2] == 0;
    },
    1.0));
  // The host resumes: the force ramps in again, and full currents go out
  // (written, not only computed) for a while before the close, however
  // late this process is scheduled.
  CLIENT_CHECK(WaitFor(full, 5.0));
  CLIENT_CHECK(WaitFor(
    [&]
    {
      int16_t mA[3];
      wooden->LastCurrents(mA);
      return mA[0] != 0 || mA[1] != 0 || mA[2] != 0;
    },
    1.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  run.Finish();
  dev->Close();
  std::printf("client woodenhaptics force: ok\n");
  return 0;
}

/// The host sends only bad (or stale) reports: the device is stalled 20 ms
/// after its last valid report and stays so, with zero force.
int ClientStale(const char* driver, bool oneValid)
{
  auto dev = OpenOnly(driver, "");
  CLIENT_CHECK(dev);
  const double f[3] = { 0.5, 0.5, 0.5 };
  ForceRun run(dev.get(), f);
  HapticLoop& loop = run.Loop;
  CLIENT_CHECK(WaitFor([&] { return dev->Counters().Rejected >= 10; }, 5.0));
  CLIENT_CHECK(WaitFor([&] { return loop.Latest().Status == DeviceStatus::Stalled; }, 5.0));
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(100))
  {
    const LoopState s = loop.Latest();
    CLIENT_CHECK(s.Status == DeviceStatus::Stalled);
    CLIENT_CHECK(Zero3(s.DeviceForce));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  CLIENT_CHECK(dev->Counters().Reports == (oneValid ? 1u : 0u));
  CLIENT_CHECK(loop.LastError().find("stalled") != std::string::npos);
  std::printf("client %s stale: %s\n", driver, loop.LastError().c_str());
  run.Finish();
  dev->Close();
  return 0;
}

/// HSS-FF: the stream stops after the host has seen full force; the loop
/// reports the device stalled and commands zero force.
int ClientFfStall()
{
  auto dev = OpenOnly("hss-ff", "");
  CLIENT_CHECK(dev);
  LoopConfig cfg;
  cfg.RampInSeconds = 0.05;
  cfg.RealTimePriority = false;
  HapticLoop loop(dev.get(), cfg);
  loop.SetFilter(std::make_unique<ClampFilter>(100.0));
  std::atomic<bool> simStop{ false };
  std::thread sim(
    [&]
    {
      while (!simStop)
      {
        loop.PublishSimulation(Wall());
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    });
  CLIENT_CHECK(loop.Start());
  CLIENT_CHECK(WaitFor(
    [&]
    {
      const LoopState s = loop.Latest();
      return s.Status == DeviceStatus::Ok && s.Gain >= 1.0;
    },
    5.0));
  CLIENT_CHECK(WaitForLastingStall(loop, 5.0));
  CLIENT_CHECK(Zero3(loop.Latest().DeviceForce));
  CLIENT_CHECK(loop.LastError().find("stalled") != std::string::npos);
  std::printf("client hss-ff stall: %s\n", loop.LastError().c_str());
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  CLIENT_CHECK(loop.Latest().Status == DeviceStatus::Stalled);
  loop.Stop();
  simStop = true;
  sim.join();
  dev->Close();
  return 0;
}

/// Forces written as fast as the writer thread sends them while the reader
/// takes the streamed reports: the two threads use the device at once for a
/// second (hidapi's per-handle error string must not be shared by them).
int ClientFfHammer()
{
  auto dev = OpenOnly("hss-ff", "");
  CLIENT_CHECK(dev);
  // A second at least, and until both threads have done some work (a loaded
  // machine serves fewer reports a second), at most ten.
  const auto start = std::chrono::steady_clock::now();
  double f[3] = { 0, 0, 0 };
  HidCounters c;
  for (;;)
  {
    c = dev->Counters();
    const auto now = std::chrono::steady_clock::now();
    if ((now - start > std::chrono::seconds(1) && c.Writes >= 50 && c.Reports >= 50) ||
      now - start > std::chrono::seconds(10))
    {
      break;
    }
    f[2] = f[2] > 1 ? 0 : f[2] + 1e-3;
    CLIENT_CHECK(dev->WriteForce(f));
    std::this_thread::yield();
  }
  std::printf("client hss-ff hammer: %llu writes (%llu failed), %llu reports (%llu read errors)\n",
    (unsigned long long)c.Writes, (unsigned long long)c.WriteErrors, (unsigned long long)c.Reports,
    (unsigned long long)c.ReadErrors);
  CLIENT_CHECK(c.Writes >= 50 && c.Reports >= 50 && c.WriteErrors == 0 && c.ReadErrors == 0);
  dev->Close();
  return 0;
}

int RunClient(const std::string& scenario, const std::string& arg)
{
  if (scenario == "ff-hammer")
  {
    return ClientFfHammer();
  }
  if (scenario == "wh-force")
  {
    return ClientWoodenForce(arg);
  }
  if (scenario == "wh-malformed" || scenario == "wh-repeat")
  {
    return ClientStale("woodenhaptics", scenario == "wh-repeat");
  }
  if (scenario == "ff-malformed")
  {
    return ClientStale("hss-ff", false);
  }
  if (scenario == "ff-stall")
  {
    return ClientFfStall();
  }
  if (scenario == "spacemouse")
  {
    return ClientSpaceMouse();
  }
  if (scenario == "force")
  {
    return ClientForce(false);
  }
  if (scenario == "unplug")
  {
    return ClientForce(true);
  }
  std::fprintf(stderr, "unknown client scenario %s\n", scenario.c_str());
  return 2;
}

// ------------------------------------------------------------------ host side
struct Host
{
  UMockdevTestbed* Bed = nullptr;
  UMockdevIoctlBase* Handler = nullptr;
  GMainLoop* Loop = nullptr;
  std::vector<uint8_t> Descriptor;
  std::deque<std::vector<uint8_t>> Script; // reports served in order
  bool Stream = false;                     // then repeat the HSS-FF input report
  /// Instead of the HSS-FF stream: the next report (main loop).
  std::function<std::vector<uint8_t>(Host&)> Generator;
  // OnRead and OnWrite run on umockdev's thread, OnTimer and Unplug on the
  // main loop: M guards what both touch.
  std::mutex M;
  std::vector<UMockdevIoctlClient*> PendingReads;
  std::vector<std::vector<uint8_t>> Writes;
  std::vector<gint64> WriteTimes;                  // g_get_monotonic_time() of each write, us
  std::set<const void*> ReadClients, WriteClients; // the open handles that read, wrote
  int ServedReports = 0;
  gint64 LastServed = -1; // when the last report was served, us
  int UnplugAfter = -1;   // unplug once this many reports were served
  std::atomic<bool> Unplugged{ false };
  /// Stop reporting (a stalled device) once this is true, for StallMs
  /// (<= 0: for good); checked on the main loop, once.
  std::function<bool(Host&)> StallWhen;
  int StallMs = 0;
  gint64 StallStart = -1, StallEnd = -1, StallLastServed = -1;
  std::string SysPath;
  std::string Shell;     // run this shell command as the client, if set
  std::string ClientArg; // else: SELF --client SCENARIO [ClientArg]
  int ExitStatus = -1;
  bool TimedOut = false;
  uint8_t Seq = 0;
  uint16_t Counter = 0;
};

std::vector<uint8_t> WhInputReport(const int16_t counts[3], uint16_t counter)
{
  wh::InputReport r;
  for (int i = 0; i < 3; ++i)
  {
    r.Counts[i] = counts[i];
  }
  r.Counter = counter;
  std::vector<uint8_t> b(wh::InputReportSize);
  wh::EncodeInputReport(r, b.data());
  return b;
}

/// The currents of a write the WoodenHaptics driver made: 9 bytes, report id
/// 0 (dropped by the kernel) then the 8-byte output report.
bool WhCurrents(const std::vector<uint8_t>& w, int16_t mA[3])
{
  return w.size() == 1 + wh::OutputReportSize && w[0] == 0 &&
    wh::ParseOutputReport(w.data() + 1, wh::OutputReportSize, mA) == ReportResult::Ok;
}

/// The documented mapping (PROTOCOL.md), written out for the test: tau =
/// J^T F + dU/dq, I = tau (d_capstan / d_body) / Kt, in mA.
void DocumentedCurrents(
  const wh::Config& c, const int16_t counts[3], const double F[3], double mA[3], double q[3])
{
  wh::JointAngles(c, counts, q);
  double J[3][3], g[3];
  wh::Jacobian(c, q, J);
  wh::GravityTorques(c, q, g);
  for (int j = 0; j < 3; ++j)
  {
    const double tau = J[0][j] * F[0] + J[1][j] * F[1] + J[2][j] * F[2] + g[j];
    mA[j] = 1000.0 * tau * (c.DiameterCapstan[j] / c.DiameterBody[j]) / c.TorqueConstant[j];
  }
}

std::vector<uint8_t> FfInputReport(uint8_t seq)
{
  hssff::InputReport r;
  r.PositionUm[0] = 1000;
  r.PositionUm[1] = 2000;
  r.PositionUm[2] = -3000;
  r.Buttons = 0x5;
  r.Sequence = seq;
  r.Status = hssff::ForceEnabled | hssff::Calibrated;
  std::vector<uint8_t> b(hssff::InputReportSize);
  hssff::EncodeInputReport(r, b.data());
  return b;
}

void CompleteRead(Host* h, UMockdevIoctlClient* c, const std::vector<uint8_t>& report)
{
  UMockdevIoctlData* arg = umockdev_ioctl_client_get_arg(c);
  const size_t n = std::min(report.size(), size_t(arg->data_len));
  umockdev_ioctl_data_update(arg, 0, const_cast<guint8*>(report.data()), gint(n));
  umockdev_ioctl_client_complete(c, glong(n), 0);
  ++h->ServedReports;
}

void Unplug(Host* h)
{
  h->Unplugged = true;
  std::vector<UMockdevIoctlClient*> pending;
  {
    std::lock_guard<std::mutex> lock(h->M);
    pending.swap(h->PendingReads);
  }
  for (UMockdevIoctlClient* c : pending)
  {
    umockdev_ioctl_client_complete(c, -1, ENODEV);
    g_object_unref(c);
  }
  umockdev_testbed_remove_device(h->Bed, h->SysPath.c_str());
}

/// Once the device is unplugged every call on its node fails with ENODEV:
/// completes the call so and returns true.
bool FailedUnplugged(const Host* h, UMockdevIoctlClient* client)
{
  if (!h->Unplugged)
  {
    return false;
  }
  umockdev_ioctl_client_complete(client, -1, ENODEV);
  return true;
}

gboolean OnTimer(gpointer data)
{
  Host* h = static_cast<Host*>(data);
  if (h->Unplugged)
  {
    return G_SOURCE_CONTINUE;
  }
  if (h->UnplugAfter >= 0 && h->ServedReports >= h->UnplugAfter)
  {
    Unplug(h);
    return G_SOURCE_CONTINUE;
  }
  const gint64 now = g_get_monotonic_time();
  if (h->StallWhen && h->StallStart < 0 && h->StallWhen(*h))
  {
    h->StallStart = now;
    h->StallLastServed = h->LastServed;
    h->StallEnd = h->StallMs > 0 ? now + gint64(h->StallMs) * 1000 : G_MAXINT64;
  }
  // One report per 2 ms tick to the oldest pending read.
  UMockdevIoctlClient* c = nullptr;
  {
    std::lock_guard<std::mutex> lock(h->M);
    if (!h->PendingReads.empty())
    {
      c = h->PendingReads.front();
      h->PendingReads.erase(h->PendingReads.begin());
    }
  }
  if (!c)
  {
    return G_SOURCE_CONTINUE;
  }
  if (h->StallStart >= 0 && now < h->StallEnd)
  {
    // Stalled: no report. The emulation handles nothing else on the node
    // while a read is pending (writes would wait), so the read returns
    // empty-handed instead of staying pending, as time passes without data.
    umockdev_ioctl_client_complete(c, 0, 0);
    g_object_unref(c);
    return G_SOURCE_CONTINUE;
  }
  std::vector<uint8_t> report;
  if (!h->Script.empty())
  {
    report = h->Script.front();
    h->Script.pop_front();
  }
  else if (h->Generator)
  {
    report = h->Generator(*h);
  }
  else if (h->Stream)
  {
    report = FfInputReport(h->Seq++);
  }
  if (report.empty())
  {
    std::lock_guard<std::mutex> lock(h->M);
    h->PendingReads.insert(h->PendingReads.begin(), c);
    return G_SOURCE_CONTINUE;
  }
  CompleteRead(h, c, report);
  h->LastServed = g_get_monotonic_time();
  g_object_unref(c);
  return G_SOURCE_CONTINUE;
}

gboolean OnRead(UMockdevIoctlBase*, UMockdevIoctlClient* client, gpointer data)
{
  Host* h = static_cast<Host*>(data);
  if (FailedUnplugged(h, client))
  {
    return TRUE;
  }
  std::lock_guard<std::mutex> lock(h->M);
  h->ReadClients.insert(client);
  h->PendingReads.push_back(G_TYPE_CHECK_INSTANCE_CAST(
    g_object_ref(client), UMOCKDEV_TYPE_IOCTL_CLIENT, UMockdevIoctlClient));
  return TRUE;
}

gboolean OnWrite(UMockdevIoctlBase*, UMockdevIoctlClient* client, gpointer data)
{
  Host* h = static_cast<Host*>(data);
  if (FailedUnplugged(h, client))
  {
    return TRUE;
  }
  UMockdevIoctlData* arg = umockdev_ioctl_client_get_arg(client);
  const uint8_t* p = static_cast<const uint8_t*>(arg->data);
  {
    std::lock_guard<std::mutex> lock(h->M);
    h->WriteClients.insert(client);
    h->Writes.emplace_back(p, p + arg->data_len);
    h->WriteTimes.push_back(g_get_monotonic_time());
  }
  umockdev_ioctl_client_complete(client, arg->data_len, 0);
  return TRUE;
}

gboolean OnIoctl(UMockdevIoctlBase*, UMockdevIoctlClient* client, gpointer data)
{
  Host* h = static_cast<Host*>(data);
  if (FailedUnplugged(h, client))
  {
    return TRUE;
  }
  const gulong request = umockdev_ioctl_client_get_request(client);
  UMockdevIoctlData* arg = umockdev_ioctl_client_get_arg(client);
  GError* error = nullptr;
  if (request == HIDIOCGRDESCSIZE)
  {
    UMockdevIoctlData* d = umockdev_ioctl_data_resolve(arg, 0, sizeof(int), &error);
    if (!d)
    {
      g_clear_error(&error);
      umockdev_ioctl_client_complete(client, -1, EFAULT);
      return TRUE;
    }
    *reinterpret_cast<int*>(d->data) = int(h->Descriptor.size());
    umockdev_ioctl_client_complete(client, 0, 0);
    return TRUE;
  }
  if (request == HIDIOCGRDESC)
  {
    UMockdevIoctlData* d =
      umockdev_ioctl_data_resolve(arg, 0, sizeof(hidraw_report_descriptor), &error);
    if (!d)
    {
      g_clear_error(&error);
      umockdev_ioctl_client_complete(client, -1, EFAULT);
      return TRUE;
    }
    auto* rd = reinterpret_cast<hidraw_report_descriptor*>(d->data);
    rd->size = uint32_t(h->Descriptor.size());
    std::memcpy(rd->value, h->Descriptor.data(), h->Descriptor.size());
    umockdev_ioctl_client_complete(client, 0, 0);
    return TRUE;
  }
  umockdev_ioctl_client_complete(client, -1, ENOTTY);
  return TRUE;
}

void OnChildExit(GPid pid, gint status, gpointer data)
{
  Host* h = static_cast<Host*>(data);
  h->ExitStatus = status;
  g_spawn_close_pid(pid);
  g_main_loop_quit(h->Loop);
}

gboolean OnTimeout(gpointer data)
{
  Host* h = static_cast<Host*>(data);
  h->TimedOut = true;
  g_main_loop_quit(h->Loop);
  return G_SOURCE_REMOVE;
}

std::string ReadFile(const std::string& path)
{
  std::string text, error;
  EXPECT_TRUE(ReadTextFile(path, text, error)) << error;
  return text;
}

/// `hss devices --json` found exactly this device, with force output.
void ExpectOneDevice(const std::string& text, const std::string& driver, int vendor, int product,
  const std::string& name)
{
  const Json::Value j = hss::haptic::test::ParseJson(text);
  ASSERT_EQ(j["devices"].size(), 1u) << text;
  const Json::Value& d = j["devices"][0];
  EXPECT_EQ(d["driver"].asString(), driver) << text;
  EXPECT_EQ(d["vendor_id"].asInt(), vendor) << text;
  EXPECT_EQ(d["product_id"].asInt(), product) << text;
  EXPECT_EQ(d["path"].asString(), "/dev/hidraw0") << text;
  EXPECT_EQ(d["name"].asString(), name) << text;
  EXPECT_TRUE(d["force_output"].asBool()) << text;
}

/// Runs the client scenario against the emulated device described by
/// `description`. Returns the host state for checks.
void RunScenario(Host& h, const std::string& description, const std::string& scenario)
{
  h.Bed = umockdev_testbed_new();
  GError* error = nullptr;
  // The description files carry '#' comments, which umockdev does not take.
  std::string text;
  {
    std::istringstream in(ReadFile(description));
    std::string line;
    while (std::getline(in, line))
    {
      if (line.empty() || line[0] != '#')
      {
        text += line + "\n";
      }
    }
  }
  ASSERT_TRUE(umockdev_testbed_add_from_string(h.Bed, text.c_str(), &error))
    << (error ? error->message : "");
  // The HID device is the hidraw node's grandparent; the hss-ff
  // description leaves the descriptor to the protocol file.
  {
    const std::string node = "P: /devices/";
    const size_t at = text.find(node);
    const size_t end = text.find("/hidraw/hidraw0", at);
    ASSERT_TRUE(at != std::string::npos && end != std::string::npos) << description;
    h.SysPath = "/sys" + text.substr(at + 3, end - at - 3);
  }
  if (text.find("H: report_descriptor=") == std::string::npos)
  {
    umockdev_testbed_set_attribute_binary(h.Bed, h.SysPath.c_str(), "report_descriptor",
      h.Descriptor.data(), gint(h.Descriptor.size()));
  }
  h.Handler = umockdev_ioctl_base_new();
  g_signal_connect(h.Handler, "handle-ioctl", G_CALLBACK(OnIoctl), &h);
  g_signal_connect(h.Handler, "handle-read", G_CALLBACK(OnRead), &h);
  g_signal_connect(h.Handler, "handle-write", G_CALLBACK(OnWrite), &h);
  ASSERT_TRUE(umockdev_testbed_attach_ioctl(h.Bed, "/dev/hidraw0", h.Handler, &error))
    << (error ? error->message : "");

  // The client: this program under the umockdev preload. An ASan build needs
  // its runtime first in the preload list.
  std::string preload = "libumockdev-preload.so.0";
#ifdef HSS_ASAN_RUNTIME
  preload = std::string(HSS_ASAN_RUNTIME) + ":" + preload;
#endif
  gchar** env = g_get_environ();
  env = g_environ_setenv(env, "LD_PRELOAD", preload.c_str(), TRUE);
  std::vector<const gchar*> argv;
  // Debug aid: HSS_UMOCKDEV_CLIENT_GDB=1 runs the client under gdb -batch.
  const bool gdb = g_getenv("HSS_UMOCKDEV_CLIENT_GDB") != nullptr;
  if (gdb)
  {
    for (const char* a :
      { "/usr/bin/gdb", "-batch", "-ex", "run", "-ex", "thread apply all bt", "--args" })
    {
      argv.push_back(a);
    }
  }
  std::string shell = h.Shell;
  if (!shell.empty())
  {
    for (const char* a : { "/bin/sh", "-c", shell.c_str() })
    {
      argv.push_back(a);
    }
  }
  else if (scenario == "cli")
  {
    shell = CliPath + " devices --json > " + CliOutDir + "/devices.json && " + CliPath +
      " device-monitor --path /dev/hidraw0 --seconds 0.1 --rate 50 --json > " + CliOutDir +
      "/monitor.json";
    for (const char* a : { "/bin/sh", "-c", shell.c_str() })
    {
      argv.push_back(a);
    }
  }
  else
  {
    for (const char* a : { SelfPath.c_str(), "--client", scenario.c_str() })
    {
      argv.push_back(a);
    }
    if (!h.ClientArg.empty())
    {
      argv.push_back(h.ClientArg.c_str());
    }
  }
  argv.push_back(nullptr);
  if (gdb)
  {
    env = g_environ_setenv(env, "LD_PRELOAD", "", TRUE);
    const std::string exec = "set exec-wrapper env LD_PRELOAD=" + preload;
    argv.insert(argv.begin() + 2, { "-ex", g_strdup(exec.c_str()) });
  }
  GPid pid = 0;
  ASSERT_TRUE(g_spawn_async(nullptr, const_cast<gchar**>(argv.data()), env,
    G_SPAWN_DO_NOT_REAP_CHILD, nullptr, nullptr, &pid, &error))
    << (error ? error->message : "");
  g_strfreev(env);
  h.Loop = g_main_loop_new(nullptr, FALSE);
  g_child_watch_add(pid, OnChildExit, &h);
  const guint timer = g_timeout_add(2, OnTimer, &h);
  const guint timeout = g_timeout_add_seconds(15, OnTimeout, &h);
  g_main_loop_run(h.Loop);
  if (h.TimedOut)
  {
    kill(pid, SIGKILL);
    g_main_loop_run(h.Loop); // until the child watch reaps it
  }
  else
  {
    g_source_remove(timeout);
  }
  g_source_remove(timer);
  {
    std::lock_guard<std::mutex> lock(h.M);
    for (UMockdevIoctlClient* c : h.PendingReads)
    {
      g_object_unref(c);
    }
    h.PendingReads.clear();
  }
  g_main_loop_unref(h.Loop);
  umockdev_testbed_detach_ioctl(h.Bed, "/dev/hidraw0", nullptr);
  g_object_unref(h.Handler);
  g_object_unref(h.Bed);
  h.Bed = nullptr;
}

std::vector<uint8_t> Le16Report(uint8_t id, int16_t a, int16_t b, int16_t c)
{
  std::vector<uint8_t> r = { id };
  for (int16_t v : { a, b, c })
  {
    r.push_back(uint8_t(uint16_t(v) & 0xff));
    r.push_back(uint8_t(uint16_t(v) >> 8));
  }
  return r;
}

std::vector<uint8_t> ProtocolDescriptor()
{
  std::vector<uint8_t> bytes;
  std::string error;
  EXPECT_TRUE(ParseHexBytes(ReadFile(HSS_FF_REPORT_DESCRIPTOR), bytes, error)) << error;
  return bytes;
}
} // namespace

/// The HSS-FF device streaming its input report, `scenario` on the client
/// side, which must exit cleanly.
void RunStreamedFf(Host& h, const char* scenario)
{
  h.Descriptor = ProtocolDescriptor();
  h.Stream = true;
  RunScenario(h, HSS_UMOCKDEV_DIR "/hss-ff.umockdev", scenario);
  ASSERT_FALSE(h.TimedOut);
  EXPECT_TRUE(WIFEXITED(h.ExitStatus) && WEXITSTATUS(h.ExitStatus) == 0) << h.ExitStatus;
}

TEST(HidEmulated, SpaceNavigatorEnumerateOpenRead)
{
  Host h;
  h.Descriptor = { 0x05, 0x01, 0x09, 0x08, 0xA1, 0x01, 0xC0 }; // only the ioctl sees this
  h.Script.push_back({ 0x01, 0x05, 0x00 });                    // short: rejected
  h.Script.push_back({ 0x17, 0x64, 0x00 });                    // unknown id (e.g. battery): ignored
  h.Script.push_back(Le16Report(1, 100, -50, 200));
  h.Script.push_back(Le16Report(2, 10, 20, -30));
  h.Script.push_back({ 0x03, 0x02, 0x00 });
  RunScenario(h, HSS_UMOCKDEV_DIR "/spacenavigator.umockdev", "spacemouse");
  ASSERT_FALSE(h.TimedOut);
  EXPECT_TRUE(WIFEXITED(h.ExitStatus) && WEXITSTATUS(h.ExitStatus) == 0) << h.ExitStatus;
  EXPECT_TRUE(h.Writes.empty()) << "a SpaceMouse is never written to";
  EXPECT_EQ(h.ServedReports, 5);
}

TEST(HidEmulated, ForceDeviceLoopWritesForceReports)
{
  Host h;
  h.Descriptor = ProtocolDescriptor();
  std::vector<uint8_t> bad = FfInputReport(0);
  bad.pop_back(); // 24 bytes: rejected
  h.Script.push_back(bad);
  h.Stream = true;
  RunScenario(h, HSS_UMOCKDEV_DIR "/hss-ff.umockdev", "force");
  ASSERT_FALSE(h.TimedOut);
  EXPECT_TRUE(WIFEXITED(h.ExitStatus) && WEXITSTATUS(h.ExitStatus) == 0) << h.ExitStatus;
  ASSERT_GE(h.Writes.size(), 22u);
  // First the enable report, last a zero force and the disable report.
  EXPECT_EQ(h.Writes.front(), (std::vector<uint8_t>{ 3, 1, 50, 0 }));
  EXPECT_EQ(h.Writes.back(), (std::vector<uint8_t>{ 3, 0, 50, 0 }));
  const auto& zero = h.Writes[h.Writes.size() - 2];
  ASSERT_EQ(zero.size(), hssff::ForceReportSize);
  EXPECT_EQ(zero[0], hssff::ForceReportId);
  for (int i = 1; i < 7; ++i)
  {
    EXPECT_EQ(zero[i], 0) << "byte " << i;
  }
  // Force reports in between: 9 bytes, within 1.5 N along +z, increasing
  // sequence numbers, and at least one at the full 1500 mN.
  int full = 0;
  int prevSeq = -1;
  for (size_t i = 1; i + 2 < h.Writes.size(); ++i)
  {
    int16_t mn[3];
    uint8_t seq = 0, flags = 0;
    ASSERT_EQ(hssff::ParseForceReport(h.Writes[i].data(), h.Writes[i].size(), mn, seq, flags),
      ReportResult::Ok)
      << "write " << i;
    EXPECT_EQ(mn[0], 0);
    EXPECT_EQ(mn[1], 0);
    EXPECT_GE(mn[2], 0);
    EXPECT_LE(mn[2], 1500);
    EXPECT_EQ(flags, 1);
    if (prevSeq >= 0)
    {
      EXPECT_EQ(seq, uint8_t(prevSeq + 1));
    }
    prevSeq = seq;
    full += mn[2] == 1500;
  }
  EXPECT_GT(full, 0);
}

TEST(HidEmulated, ForceDeviceReadsAndWritesFromTwoThreadsAtOnce)
{
  // The writer thread and the reader thread on the device at full rate for a
  // second. hidapi replaces a handle's error string in every call, so a read
  // and a write on one handle from two threads can free it twice (seen under
  // ASan in this suite): the reports are read through one open of the node
  // and the forces written through another, as the emulated device sees.
  Host h;
  RunStreamedFf(h, "ff-hammer");
  EXPECT_GE(h.Writes.size(), 50u);
  EXPECT_FALSE(h.ReadClients.empty());
  EXPECT_FALSE(h.WriteClients.empty());
  for (const void* c : h.WriteClients)
  {
    EXPECT_EQ(h.ReadClients.count(c), 0u) << "an open handle both read reports and wrote forces";
  }
}

TEST(HidEmulated, UnplugMidRunKeepsTheLoopRunningWithZeroForce)
{
  Host h;
  h.Descriptor = ProtocolDescriptor();
  h.Script.push_back({ 0x01, 0x02 }); // short: rejected
  h.Stream = true;
  h.UnplugAfter = 150;
  RunScenario(h, HSS_UMOCKDEV_DIR "/hss-ff.umockdev", "unplug");
  ASSERT_FALSE(h.TimedOut);
  EXPECT_TRUE(h.Unplugged);
  EXPECT_TRUE(WIFEXITED(h.ExitStatus) && WEXITSTATUS(h.ExitStatus) == 0) << h.ExitStatus;
  EXPECT_EQ(h.Writes.front(), (std::vector<uint8_t>{ 3, 1, 50, 0 }));
}

TEST(HidEmulated, CommandLineListsAndMonitorsTheDevice)
{
  ASSERT_FALSE(CliPath.empty()) << "run with --hss PATH_OF_THE_HSS_TOOL";
  gchar* dir = g_dir_make_tmp("hss-cli-XXXXXX", nullptr);
  ASSERT_NE(dir, nullptr);
  CliOutDir = dir;
  Host h;
  RunStreamedFf(h, "cli");
  const std::string devices = ReadFile(CliOutDir + "/devices.json");
  ExpectOneDevice(devices, "hss-ff", 4617, 1, "HSS Research haptic device");
  const std::string monitor = ReadFile(CliOutDir + "/monitor.json");
  const Json::Value mj = hss::haptic::test::ParseJson(monitor);
  EXPECT_EQ(mj["device"]["driver"].asString(), "hss-ff") << monitor;
  const Json::Value& ss = mj["samples"];
  EXPECT_EQ(ss.size(), 6u) << "0.1 s at 50 Hz, both ends included";
  int seen = 0;
  for (const Json::Value& x : ss)
  {
    seen += hss::haptic::test::JsonNumbers(x["position"], { 0.001, 0.002, -0.003 }, 1e-15) &&
        hss::haptic::test::JsonNumbers(x["raw_axes"], { 1000, 2000, -3000, 32767, 0, 0, 0 }) &&
        x["buttons"].asInt() == 5
      ? 1
      : 0;
  }
  EXPECT_GT(seen, 0) << monitor;
  std::remove((CliOutDir + "/devices.json").c_str());
  std::remove((CliOutDir + "/monitor.json").c_str());
  g_rmdir(dir);
  g_free(dir);
}

namespace
{
std::vector<uint8_t> WoodenDescriptor()
{
  // As in umockdev/woodenhaptics.umockdev: 8 bytes in, 8 bytes out, no ids.
  return { 0x06, 0x00, 0xFF, 0x09, 0x01, 0xA1, 0x01, 0x15, 0x00, 0x26, 0xFF, 0x00, 0x75, 0x08, 0x95,
    0x08, 0x09, 0x01, 0x81, 0x02, 0x95, 0x08, 0x09, 0x02, 0x91, 0x02, 0xC0 };
}

/// A temporary directory with files, removed at the end.
struct TempDir
{
  TempDir()
  {
    gchar* d = g_dir_make_tmp("hss-wh-XXXXXX", nullptr);
    this->Path = d ? d : "";
    g_free(d);
  }
  ~TempDir()
  {
    for (const auto& f : this->Files)
    {
      std::remove(f.c_str());
    }
    g_rmdir(this->Path.c_str());
  }
  std::string File(const std::string& name, const std::string& text = "")
  {
    const std::string path = this->Path + "/" + name;
    if (!text.empty())
    {
      FILE* f = std::fopen(path.c_str(), "w");
      std::fputs(text.c_str(), f);
      std::fclose(f);
    }
    this->Files.push_back(path);
    return path;
  }
  std::string Path;
  std::vector<std::string> Files;
};

bool AllZero(const int16_t mA[3])
{
  return mA[0] == 0 && mA[1] == 0 && mA[2] == 0;
}

bool Near1(const int16_t mA[3], const double expected[3])
{
  for (int i = 0; i < 3; ++i)
  {
    if (std::fabs(mA[i] - expected[i]) > 1.0)
    {
      return false;
    }
  }
  return true;
}

/// Writes of the WoodenHaptics driver that equal `expected` to 1 mA.
int CountNear(Host& h, const double expected[3])
{
  std::lock_guard<std::mutex> lock(h.M);
  int n = 0;
  for (const auto& w : h.Writes)
  {
    int16_t mA[3];
    n += WhCurrents(w, mA) && Near1(mA, expected);
  }
  return n;
}
} // namespace

TEST(HidEmulated, WoodenHapticsCurrentsStallAndClose)
{
  TempDir tmp;
  // Gravity off, so that the currents are the force's alone.
  const std::string config = tmp.File("wh.json", "{\"g_constant\": 0}\n");
  wh::Config cfg = wh::DefaultConfig();
  cfg.GConstant = 0;
  double expected[3], q[3];
  DocumentedCurrents(cfg, WhCounts, WhForce, expected, q);

  Host h;
  h.Descriptor = WoodenDescriptor();
  h.Generator = [](Host& host) { return WhInputReport(WhCounts, host.Counter++); };
  // Stall once the full currents went out 100 times, for 300 ms.
  h.StallWhen = [&](Host& host) { return CountNear(host, expected) >= 100; };
  h.StallMs = 300;
  h.ClientArg = config;
  RunScenario(h, HSS_UMOCKDEV_DIR "/woodenhaptics.umockdev", "wh-force");
  ASSERT_FALSE(h.TimedOut);
  EXPECT_TRUE(WIFEXITED(h.ExitStatus) && WEXITSTATUS(h.ExitStatus) == 0) << h.ExitStatus;
  ASSERT_GE(h.StallStart, 0) << "the host never saw the full currents";
  ASSERT_GE(h.Writes.size(), 100u);

  // Every write is an output report; the first (on open) and the last (on
  // close) are zero.
  std::vector<std::array<int16_t, 3>> mA(h.Writes.size());
  for (size_t i = 0; i < h.Writes.size(); ++i)
  {
    ASSERT_TRUE(WhCurrents(h.Writes[i], mA[i].data())) << "write " << i;
    for (int k = 0; k < 3; ++k)
    {
      EXPECT_LE(std::abs(mA[i][k]), 3000);
    }
  }
  EXPECT_TRUE(AllZero(mA.front().data()));
  EXPECT_TRUE(AllZero(mA.back().data())) << "a closed device gets zero current last";

  // The currents for the force: the documented mapping to 1 mA, and their
  // virtual work tau . dq equals F . dx for a small joint motion.
  EXPECT_GE(CountNear(h, expected), 100);
  int16_t full[3] = { 0, 0, 0 };
  for (const auto& m : mA)
  {
    if (Near1(m.data(), expected))
    {
      std::memcpy(full, m.data(), sizeof(full));
    }
  }
  std::printf("currents for F = (%g, %g, %g) N: %d %d %d mA (documented %.2f %.2f %.2f)\n",
    WhForce[0], WhForce[1], WhForce[2], full[0], full[1], full[2], expected[0], expected[1],
    expected[2]);
  const double dq[3] = { 2e-4, -1e-4, 3e-4 };
  double qp[3], qm[3], pp[3], pm[3];
  for (int j = 0; j < 3; ++j)
  {
    qp[j] = q[j] + dq[j], qm[j] = q[j] - dq[j];
  }
  wh::WorkspacePosition(cfg, qp, pp);
  wh::WorkspacePosition(cfg, qm, pm);
  double work = 0, fdx = 0, bound = 0;
  for (int j = 0; j < 3; ++j)
  {
    const double k = cfg.DiameterCapstan[j] / cfg.DiameterBody[j];
    work += full[j] * 1e-3 * cfg.TorqueConstant[j] / k * 2 * dq[j];
    fdx += WhForce[j] * (pp[j] - pm[j]);
    bound += 1e-3 * cfg.TorqueConstant[j] / k * 2 * std::fabs(dq[j]); // 1 mA each
  }
  EXPECT_NEAR(work, fdx, bound);
  EXPECT_GT(std::fabs(fdx), 10 * bound);

  // Stalled: zero current within 20 ms of the last report (plus the
  // transport's latency), and nothing else until the reports come back. A
  // client scheduled late may read the last report after it zeroed the
  // current and drive the force again for the stall timeout: only writes
  // past that latency must all be zero.
  const gint64 stallZeroBy = h.StallLastServed + 20000 + 40000; // us
  size_t firstZero = h.Writes.size();
  for (size_t i = 0; i < h.Writes.size(); ++i)
  {
    if (h.WriteTimes[i] > h.StallLastServed && h.WriteTimes[i] < h.StallEnd &&
      AllZero(mA[i].data()))
    {
      firstZero = i;
      break;
    }
  }
  ASSERT_LT(firstZero, h.Writes.size()) << "no zero current while stalled";
  std::printf("stalled: zero current at the host %.1f ms after the last report\n",
    (h.WriteTimes[firstZero] - h.StallLastServed) / 1000.0);
  EXPECT_LE(h.WriteTimes[firstZero], stallZeroBy)
    << "zero current " << (h.WriteTimes[firstZero] - h.StallLastServed) / 1000.0
    << " ms after the last report";
  int resumed = 0, stalledWrites = 0;
  for (size_t i = firstZero; i < h.Writes.size(); ++i)
  {
    if (h.WriteTimes[i] > stallZeroBy && h.WriteTimes[i] < h.StallEnd)
    {
      EXPECT_TRUE(AllZero(mA[i].data())) << "write " << i << " while stalled";
      ++stalledWrites;
    }
    else if (h.WriteTimes[i] >= h.StallEnd)
    {
      resumed += Near1(mA[i].data(), expected);
    }
  }
  EXPECT_GT(stalledWrites, 0) << "no write in the stall to check";
  EXPECT_GT(resumed, 0) << "the force comes back with the reports";
}

TEST(HidEmulated, WoodenHapticsOnlyMalformedReportsGiveZeroCurrent)
{
  Host h;
  h.Descriptor = WoodenDescriptor();
  h.Generator = [](Host& host)
  {
    std::vector<uint8_t> r = WhInputReport(WhCounts, host.Counter++);
    r.resize(host.Counter % 2 ? 7 : 12); // short and long
    return r;
  };
  RunScenario(h, HSS_UMOCKDEV_DIR "/woodenhaptics.umockdev", "wh-malformed");
  ASSERT_FALSE(h.TimedOut);
  EXPECT_TRUE(WIFEXITED(h.ExitStatus) && WEXITSTATUS(h.ExitStatus) == 0) << h.ExitStatus;
  EXPECT_GE(h.ServedReports, 10);
  ASSERT_FALSE(h.Writes.empty());
  for (size_t i = 0; i < h.Writes.size(); ++i)
  {
    int16_t mA[3];
    ASSERT_TRUE(WhCurrents(h.Writes[i], mA));
    EXPECT_TRUE(AllZero(mA)) << "write " << i;
  }
}

TEST(HidEmulated, WoodenHapticsRepeatedReportsAreStale)
{
  Host h;
  h.Descriptor = WoodenDescriptor();
  // One valid report, then the same counter again and again.
  h.Generator = [](Host&) { return WhInputReport(WhCounts, 7); };
  RunScenario(h, HSS_UMOCKDEV_DIR "/woodenhaptics.umockdev", "wh-repeat");
  ASSERT_FALSE(h.TimedOut);
  EXPECT_TRUE(WIFEXITED(h.ExitStatus) && WEXITSTATUS(h.ExitStatus) == 0) << h.ExitStatus;
  ASSERT_FALSE(h.Writes.empty());
  int16_t mA[3];
  ASSERT_TRUE(WhCurrents(h.Writes.back(), mA));
  EXPECT_TRUE(AllZero(mA));
}

TEST(HidEmulated, ForceDeviceStalledStreamGivesZeroForce)
{
  Host h;
  h.Descriptor = ProtocolDescriptor();
  h.Stream = true;
  // Stop reporting for good once 30 force reports at the full 1.5 N went out.
  h.StallWhen = [](Host& host)
  {
    std::lock_guard<std::mutex> lock(host.M);
    int n = 0;
    for (const auto& w : host.Writes)
    {
      n += w.size() == hssff::ForceReportSize && w[0] == hssff::ForceReportId && w[5] == 0xdc &&
        w[6] == 0x05; // fz = 1500 mN
    }
    return n >= 30;
  };
  RunScenario(h, HSS_UMOCKDEV_DIR "/hss-ff.umockdev", "ff-stall");
  ASSERT_FALSE(h.TimedOut);
  EXPECT_TRUE(WIFEXITED(h.ExitStatus) && WEXITSTATUS(h.ExitStatus) == 0) << h.ExitStatus;
  ASSERT_GE(h.StallStart, 0);
  const gint64 zeroBy = h.StallLastServed + 20000 + 40000;
  bool sawZero = false;
  for (size_t i = 0; i < h.Writes.size(); ++i)
  {
    const auto& w = h.Writes[i];
    if (w[0] != hssff::ForceReportId || h.WriteTimes[i] <= h.StallLastServed)
    {
      continue;
    }
    int16_t mn[3];
    uint8_t seq = 0, flags = 0;
    ASSERT_EQ(hssff::ParseForceReport(w.data(), w.size(), mn, seq, flags), ReportResult::Ok);
    const bool zero = mn[0] == 0 && mn[1] == 0 && mn[2] == 0;
    if (zero && !sawZero)
    {
      EXPECT_LE(h.WriteTimes[i], zeroBy)
        << (h.WriteTimes[i] - h.StallLastServed) / 1000.0 << " ms after the last report";
    }
    if (h.WriteTimes[i] > zeroBy) // a late-scheduled client may drive on until then
    {
      EXPECT_TRUE(zero) << "write " << i << ": force after the stall";
    }
    sawZero = sawZero || zero;
  }
  EXPECT_TRUE(sawZero);
  EXPECT_EQ(h.Writes.back(), (std::vector<uint8_t>{ 3, 0, 50, 0 }));
}

TEST(HidEmulated, ForceDeviceOnlyMalformedReportsGiveZeroForce)
{
  Host h;
  h.Descriptor = ProtocolDescriptor();
  h.Generator = [](Host& host)
  {
    std::vector<uint8_t> r = FfInputReport(host.Seq++);
    r.pop_back(); // 24 bytes
    return r;
  };
  RunScenario(h, HSS_UMOCKDEV_DIR "/hss-ff.umockdev", "ff-malformed");
  ASSERT_FALSE(h.TimedOut);
  EXPECT_TRUE(WIFEXITED(h.ExitStatus) && WEXITSTATUS(h.ExitStatus) == 0) << h.ExitStatus;
  for (const auto& w : h.Writes)
  {
    if (w[0] == hssff::ForceReportId)
    {
      int16_t mn[3];
      uint8_t seq = 0, flags = 0;
      ASSERT_EQ(hssff::ParseForceReport(w.data(), w.size(), mn, seq, flags), ReportResult::Ok);
      EXPECT_TRUE(mn[0] == 0 && mn[1] == 0 && mn[2] == 0);
    }
  }
}

TEST(HidEmulated, WoodenHapticsCommandLine)
{
  ASSERT_FALSE(CliPath.empty()) << "run with --hss PATH_OF_THE_HSS_TOOL";
  TempDir tmp;
  // Gravity off and a 1.5 N limit: --force 0,0,2 arrives clamped.
  const std::string config =
    tmp.File("wh.json", "{\"g_constant\": 0, \"max_linear_force\": 1.5}\n");
  const std::string bad = tmp.File("bad.json", "{\"max_linear_forse\": 3}\n");
  const std::string devices = tmp.File("devices.json");
  const std::string monitor = tmp.File("monitor.json");
  const std::string badOut = tmp.File("bad.txt");
  const std::string server = tmp.File("server.json");
  const std::string shm = "/hss-wh-test-" + std::to_string(getpid());
  Host h;
  h.Descriptor = WoodenDescriptor();
  h.Generator = [](Host& host) { return WhInputReport(WhCounts, host.Counter++); };
  h.Shell = CliPath + " devices --json > " + devices + " && " + CliPath +
    " device-monitor --path /dev/hidraw0 --force 0,0,2 --seconds 0.8 --rate 20 --json "
    "--device-config " +
    config + " > " + monitor + " && " + CliPath + " haptic-server --name " + shm +
    " --path /dev/hidraw0 --device-config " + config + " --seconds 0.3 --no-realtime --json > " +
    server + " && { " + CliPath +
    " device-monitor --path /dev/hidraw0 --seconds 0.1 --device-config " + bad + " 2> " + badOut +
    "; test $? -eq 1; }";
  RunScenario(h, HSS_UMOCKDEV_DIR "/woodenhaptics.umockdev", "wh-cli");
  ASSERT_FALSE(h.TimedOut);
  EXPECT_TRUE(WIFEXITED(h.ExitStatus) && WEXITSTATUS(h.ExitStatus) == 0) << h.ExitStatus;
  ExpectOneDevice(
    ReadFile(devices), "woodenhaptics", 4660, 6, "WoodenHaptics (mbed.org HID DEVICE)");
  const std::string m = ReadFile(monitor);
  const Json::Value mj = hss::haptic::test::ParseJson(m);
  EXPECT_EQ(mj["device"]["driver"].asString(), "woodenhaptics") << m;
  EXPECT_EQ(mj["device"]["limits"]["max_force"].asDouble(), 1.5) << m;
  EXPECT_TRUE(hss::haptic::test::JsonNumbers(mj["commanded_force"], { 0, 0, 2 })) << m;
  const Json::Value& ss = mj["samples"];
  EXPECT_EQ(ss.size(), 17u) << "0.8 s at 20 Hz, both ends included";
  int raw = 0, held = 0, over = 0;
  for (const Json::Value& x : ss)
  {
    raw += hss::haptic::test::JsonNumbers(x["raw"], { 8192, 3000, 6000 }) &&
        std::abs(x["position"][0].asDouble() - 0.243921356) < 1e-9
      ? 1
      : 0;
    // Ramped in over 0.5 s, then held at the clamp.
    held += hss::haptic::test::JsonNumbers(x["device_force"], { 0, 0, 1.5 }) ? 1 : 0;
    over += x["device_force"][2].asDouble() > 1.5 ? 1 : 0;
  }
  EXPECT_GT(raw, 0) << m;
  EXPECT_GT(held, 0) << m;
  EXPECT_EQ(over, 0) << m;
  // What went to the device for 1.5 N, and zero last.
  wh::Config cfg = wh::DefaultConfig();
  cfg.GConstant = 0;
  const double f[3] = { 0, 0, 1.5 };
  double expected[3], q[3];
  DocumentedCurrents(cfg, WhCounts, f, expected, q);
  EXPECT_GT(CountNear(h, expected), 10);
  int16_t mA[3];
  ASSERT_TRUE(WhCurrents(h.Writes.back(), mA));
  EXPECT_TRUE(AllZero(mA));
  const std::string srv = ReadFile(server);
  const Json::Value sj = hss::haptic::test::ParseJson(srv);
  EXPECT_EQ(sj["driver"].asString(), "woodenhaptics") << srv;
  EXPECT_EQ(sj["stopped_by"].asString(), "time") << srv;
  const std::string err = ReadFile(badOut);
  EXPECT_NE(err.find("unknown key 'max_linear_forse'"), std::string::npos) << err;
  EXPECT_NE(err.find(bad), std::string::npos) << err;
}

TEST(HidEmulated, ForceOnASpaceMouseIsANamedError)
{
  ASSERT_FALSE(CliPath.empty()) << "run with --hss PATH_OF_THE_HSS_TOOL";
  TempDir tmp;
  const std::string err = tmp.File("err.txt");
  Host h;
  h.Descriptor = { 0x05, 0x01, 0x09, 0x08, 0xA1, 0x01, 0xC0 };
  h.Shell = CliPath + " device-monitor --path /dev/hidraw0 --force 1,0,0 --seconds 0.1 2> " + err +
    "; test $? -eq 1";
  RunScenario(h, HSS_UMOCKDEV_DIR "/spacenavigator.umockdev", "sm-cli");
  ASSERT_FALSE(h.TimedOut);
  EXPECT_TRUE(WIFEXITED(h.ExitStatus) && WEXITSTATUS(h.ExitStatus) == 0) << h.ExitStatus;
  const std::string text = ReadFile(err);
  EXPECT_NE(text.find("--force: the spacemouse device"), std::string::npos) << text;
  EXPECT_NE(text.find("has no actuators"), std::string::npos) << text;
  EXPECT_TRUE(h.Writes.empty());
}

int main(int argc, char** argv)
{
  SelfPath = argv[0];
  for (int i = 1; i + 1 < argc; ++i)
  {
    if (std::string(argv[i]) == "--hss")
    {
      CliPath = argv[i + 1];
    }
  }
  if (argc >= 3 && std::string(argv[1]) == "--client")
  {
    return RunClient(argv[2], argc >= 4 ? argv[3] : "");
  }
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
