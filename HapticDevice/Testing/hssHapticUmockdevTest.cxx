// End-to-end tests of the hidapi drivers against emulated hidraw devices.
//
// The test (host) builds a umockdev testbed with the sysfs tree of a device
// and its report descriptor, serves /dev/hidraw0 through ioctl/read/write
// handlers on its GLib main loop, and runs this same program as a client
// under LD_PRELOAD=libumockdev-preload.so.0. The client uses the real drivers
// (hidapi-hidraw, unmodified): enumerate, open, read reports, run the haptic
// loop and write force reports; the host checks the bytes it receives.
#include "hssHapticLoop.h"
#include "hssHapticTestUtil.h"
#include "hssHidDevice.h"
#include "hssHidReports.h"

#include <glib/gstdio.h>
#include <gtest/gtest.h>
#include <umockdev.h>

#include <linux/hidraw.h>
#include <sys/ioctl.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

using namespace hss::haptic;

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
    CLIENT_CHECK(WaitFor([&] { return loop.Statistics().ReconnectAttempts >= 3; }, 5.0));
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

int RunClient(const std::string& scenario)
{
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
  std::vector<UMockdevIoctlClient*> PendingReads;
  std::vector<std::vector<uint8_t>> Writes;
  int ServedReports = 0;
  int UnplugAfter = -1; // unplug once this many reports were served
  bool Unplugged = false;
  std::string SysPath;
  int ExitStatus = -1;
  bool TimedOut = false;
  uint8_t Seq = 0;
};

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
  for (UMockdevIoctlClient* c : h->PendingReads)
  {
    umockdev_ioctl_client_complete(c, -1, ENODEV);
    g_object_unref(c);
  }
  h->PendingReads.clear();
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
  // One report per 2 ms tick to the oldest pending read.
  if (!h->PendingReads.empty())
  {
    std::vector<uint8_t> report;
    if (!h->Script.empty())
    {
      report = h->Script.front();
      h->Script.pop_front();
    }
    else if (h->Stream)
    {
      report = FfInputReport(h->Seq++);
    }
    if (!report.empty())
    {
      UMockdevIoctlClient* c = h->PendingReads.front();
      h->PendingReads.erase(h->PendingReads.begin());
      CompleteRead(h, c, report);
      g_object_unref(c);
    }
  }
  return G_SOURCE_CONTINUE;
}

gboolean OnRead(UMockdevIoctlBase*, UMockdevIoctlClient* client, gpointer data)
{
  Host* h = static_cast<Host*>(data);
  if (FailedUnplugged(h, client))
  {
    return TRUE;
  }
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
  h->Writes.emplace_back(p, p + arg->data_len);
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
  // The hss-ff description leaves the descriptor to the protocol file.
  h.SysPath = "/sys/devices/pci0000:00/0000:00:14.0/usb1/" +
    std::string(scenario == "spacemouse" ? "1-2/1-2:1.0/0003:046D:C626.0001"
                                         : "1-3/1-3:1.0/0003:1209:0001.0002");
  if (scenario != "spacemouse")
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
  std::string shell;
  if (scenario == "cli")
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
  for (UMockdevIoctlClient* c : h.PendingReads)
  {
    g_object_unref(c);
  }
  h.PendingReads.clear();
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
  h.Descriptor = ProtocolDescriptor();
  h.Stream = true;
  RunScenario(h, HSS_UMOCKDEV_DIR "/hss-ff.umockdev", "cli");
  ASSERT_FALSE(h.TimedOut);
  EXPECT_TRUE(WIFEXITED(h.ExitStatus) && WEXITSTATUS(h.ExitStatus) == 0) << h.ExitStatus;
  const std::string devices = ReadFile(CliOutDir + "/devices.json");
  EXPECT_EQ(devices,
    "{\"devices\": [{\"driver\": \"hss-ff\", \"vendor_id\": 4617, \"product_id\": 1, "
    "\"path\": \"/dev/hidraw0\", \"name\": \"HSS Research haptic device\", "
    "\"force_output\": true}]}\n");
  const std::string monitor = ReadFile(CliOutDir + "/monitor.json");
  EXPECT_NE(monitor.find("\"driver\": \"hss-ff\""), std::string::npos) << monitor;
  EXPECT_NE(monitor.find("\"position\": [0.001, 0.002, -0.003]"), std::string::npos) << monitor;
  EXPECT_NE(monitor.find("\"raw_axes\": [1000, 2000, -3000, 32767, 0, 0, 0]"), std::string::npos)
    << monitor;
  EXPECT_NE(monitor.find("\"buttons\": 5"), std::string::npos) << monitor;
  size_t samples = 0;
  for (size_t at = monitor.find("\"t\": "); at != std::string::npos;
       at = monitor.find("\"t\": ", at + 1))
  {
    ++samples;
  }
  EXPECT_EQ(samples, 6u) << "0.1 s at 50 Hz, both ends included";
  std::remove((CliOutDir + "/devices.json").c_str());
  std::remove((CliOutDir + "/monitor.json").c_str());
  g_rmdir(dir);
  g_free(dir);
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
    return RunClient(argv[2]);
  }
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
