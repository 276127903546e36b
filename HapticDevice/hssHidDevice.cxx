#include "hssHidDevice.h"

#include <hidapi.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <pthread.h>
#include <time.h>

namespace hss::haptic
{
namespace
{
std::once_flag HidInitOnce;
bool HidInitOk = false;

bool EnsureHidInit()
{
  std::call_once(HidInitOnce, [] { HidInitOk = hid_init() == 0; });
  return HidInitOk;
}

// A no-op handler without SA_RESTART: pthread_kill with it makes a blocking
// read() in the reader thread return EINTR so that Close() can join it.
int WakeSignal()
{
  static const int sig = []
  {
    const int s = SIGRTMIN + 5;
    struct sigaction sa;
    std::memset(&sa, 0, sizeof(sa));
    sa.sa_handler = [](int) {};
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0;
    sigaction(s, &sa, nullptr);
    return s;
  }();
  return sig;
}

int64_t NowNs()
{
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return int64_t(ts.tv_sec) * 1000000000ll + int64_t(ts.tv_nsec);
}

std::string Narrow(const wchar_t* w)
{
  std::string out;
  if (!w)
  {
    return out;
  }
  for (; *w; ++w)
  {
    const uint32_t c = uint32_t(*w);
    if (c < 0x80)
    {
      out += char(c);
    }
    else if (c < 0x800)
    {
      out += char(0xC0 | (c >> 6));
      out += char(0x80 | (c & 0x3F));
    }
    else if (c < 0x10000)
    {
      out += char(0xE0 | (c >> 12));
      out += char(0x80 | ((c >> 6) & 0x3F));
      out += char(0x80 | (c & 0x3F));
    }
    else
    {
      out += char(0xF0 | (c >> 18));
      out += char(0x80 | ((c >> 12) & 0x3F));
      out += char(0x80 | ((c >> 6) & 0x3F));
      out += char(0x80 | (c & 0x3F));
    }
  }
  return out;
}

const char* DriverFor(uint16_t vid, uint16_t pid)
{
  if (vid == hssff::VendorId && pid == hssff::ProductId)
  {
    return "hss-ff";
  }
  if (IsSpaceMouse(vid, pid))
  {
    return "spacemouse";
  }
  if (vid == woodenhaptics::VendorId && pid == woodenhaptics::ProductId)
  {
    return "woodenhaptics";
  }
  return nullptr;
}

void QuatFromRotationVector(const double r[3], double q[4])
{
  const double a = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  if (a < 1e-12)
  {
    q[0] = 1, q[1] = 0.5 * r[0], q[2] = 0.5 * r[1], q[3] = 0.5 * r[2];
  }
  else
  {
    const double s = std::sin(0.5 * a) / a;
    q[0] = std::cos(0.5 * a), q[1] = r[0] * s, q[2] = r[1] * s, q[3] = r[2] * s;
  }
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (int i = 0; i < 4; ++i)
  {
    q[i] /= n;
  }
}

void QuatMultiply(const double a[4], const double b[4], double out[4])
{
  const double w = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
  const double x = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  const double y = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
  const double z = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
  out[0] = w, out[1] = x, out[2] = y, out[3] = z;
}

std::vector<DeviceInfo> EnumerateMatching(uint16_t vid, uint16_t pid)
{
  std::vector<DeviceInfo> out;
  if (!EnsureHidInit())
  {
    return out;
  }
  // Enumerate everything and filter here (hidapi's own id filter did not
  // match the emulated devices).
  hid_device_info* list = hid_enumerate(0, 0);
  for (hid_device_info* d = list; d; d = d->next)
  {
    if ((vid && d->vendor_id != vid) || (pid && d->product_id != pid))
    {
      continue;
    }
    const char* driver = DriverFor(d->vendor_id, d->product_id);
    if (!driver || !d->path)
    {
      continue;
    }
    DeviceInfo info;
    info.Driver = driver;
    info.VendorId = d->vendor_id;
    info.ProductId = d->product_id;
    info.Path = d->path;
    const std::string maker = Narrow(d->manufacturer_string);
    const std::string product = Narrow(d->product_string);
    info.Name = maker.empty() ? product : (product.empty() ? maker : maker + " " + product);
    if (info.Driver == "woodenhaptics")
    {
      // 1234:0006 are the mbed USBHID defaults: name the device by its driver.
      info.Name = info.Name.empty() ? "WoodenHaptics" : "WoodenHaptics (" + info.Name + ")";
    }
    info.ForceOutput = info.Driver == "hss-ff" || info.Driver == "woodenhaptics";
    bool dup = false;
    for (const auto& o : out)
    {
      dup = dup || o.Path == info.Path;
    }
    if (!dup)
    {
      out.push_back(info);
    }
  }
  hid_free_enumeration(list);
  return out;
}
} // namespace

std::vector<DeviceInfo> EnumerateHidDevices(std::string* error)
{
  if (!EnsureHidInit())
  {
    if (error)
    {
      *error = "hid_init failed";
    }
    return {};
  }
  return EnumerateMatching(0, 0);
}

// ---- HidDevice ----------------------------------------------------------------
HidDevice::HidDevice()
{
  WakeSignal();
}

HidDevice::~HidDevice()
{
  this->Close();
}

bool HidDevice::OpenHandle(std::string& error)
{
  // Open only nodes that are enumerated now: the device may have come back
  // under another node, and hidapi 0.13 must not be asked to open a node
  // whose device is gone (its error path frees an unset pointer).
  hid_device* h = nullptr;
  const auto found = EnumerateMatching(this->Desc.VendorId, this->Desc.ProductId);
  for (int pass = 0; pass < 2 && !h; ++pass)
  {
    for (const auto& info : found)
    {
      if ((pass == 0) == (info.Path == this->Desc.Path))
      {
        h = hid_open_path(info.Path.c_str());
        if (h)
        {
          this->Desc.Path = info.Path;
          break;
        }
      }
    }
  }
  if (!h)
  {
    const wchar_t* e = hid_error(nullptr);
    error = "cannot open HID device '" + this->Desc.Path + "'" +
      (found.empty() ? std::string(" (not present)") : std::string()) +
      (e ? ": " + Narrow(e) : std::string());
    return false;
  }
  hid_set_nonblocking(h, 0);
  hid_device* w = hid_open_path(this->Desc.Path.c_str());
  if (!w)
  {
    const wchar_t* e = hid_error(nullptr);
    error = "cannot open HID device '" + this->Desc.Path + "' a second time for its output" +
      (e ? ": " + Narrow(e) : std::string());
    hid_close(h);
    return false;
  }
  {
    std::lock_guard<std::mutex> lock(this->S->M);
    this->S->Handle = h;
    this->S->WriteHandle = w;
  }
  this->NOpens.fetch_add(1);
  this->LastValidNs = -1;
  this->OpenedNs = NowNs();
  this->IsConnected = true;
  return true;
}

void HidDevice::Shared::CloseHandles()
{
  for (hid_device** h : { &this->Handle, &this->WriteHandle })
  {
    if (*h)
    {
      hid_close(*h);
      *h = nullptr;
    }
  }
}

void HidDevice::CloseHandle()
{
  std::lock_guard<std::mutex> lock(this->S->M);
  this->S->CloseHandles();
  this->IsConnected = false;
}

bool HidDevice::Open(const std::string& path, std::string& error)
{
  this->Close();
  if (!EnsureHidInit())
  {
    error = "hid_init failed";
    return false;
  }
  // Identify the device to fill in ids and name.
  bool found = false;
  for (const auto& info : EnumerateMatching(0, 0))
  {
    if (info.Path == path)
    {
      this->Desc = info;
      found = true;
    }
  }
  if (!found)
  {
    error = "no supported HID device at '" + path + "' (see: hss devices --json)";
    return false;
  }
  this->S = std::make_shared<Shared>();
  if (!this->OpenHandle(error))
  {
    return false;
  }
  this->StopFlag = false;
  this->ReaderDone = false;
  this->OnConnected();
  this->Reader = std::thread([this, s = this->S] { this->ReaderMain(s); });
  return true;
}

void HidDevice::Close()
{
  if (this->Reader.joinable())
  {
    if (this->IsConnected)
    {
      this->OnClosing();
    }
    this->StopFlag = true;
    this->Wake.notify_all();
    // The reader may sit in a blocking read: let a report arrive, then
    // interrupt the read with a signal until the thread has left.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(50);
    while (!this->ReaderDone && std::chrono::steady_clock::now() < deadline)
    {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    const auto giveUp = std::chrono::steady_clock::now() + std::chrono::milliseconds(200);
    while (!this->ReaderDone && std::chrono::steady_clock::now() < giveUp)
    {
      pthread_kill(this->Reader.native_handle(), WakeSignal());
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    bool orphaned = false;
    {
      std::lock_guard<std::mutex> lock(this->S->M);
      if (!this->ReaderDone)
      {
        // The read could not be interrupted (e.g. an emulated device that
        // ignores signals): the thread closes the handle when its read
        // returns and never touches this object again.
        this->S->Orphaned = orphaned = true;
      }
    }
    if (orphaned)
    {
      this->Reader.detach();
      this->S = std::make_shared<Shared>();
      this->IsConnected = false;
      return;
    }
    this->Reader.join();
  }
  this->CloseHandle();
}

void HidDevice::ReaderMain(std::shared_ptr<Shared> shared)
{
  uint8_t buf[256];
  while (!this->StopFlag)
  {
    if (!this->IsConnected)
    {
      std::unique_lock<std::mutex> lock(this->WakeMutex);
      this->Wake.wait_for(lock, std::chrono::milliseconds(100),
        [this] { return this->StopFlag.load() || this->ReconnectRequested.load(); });
      if (this->StopFlag)
      {
        break;
      }
      if (!this->ReconnectRequested.exchange(false))
      {
        continue;
      }
      lock.unlock();
      std::string err;
      if (this->OpenHandle(err))
      {
        this->OnConnected();
      }
      else
      {
        std::lock_guard<std::mutex> elock(this->ErrorMutex);
        const size_t cut = this->Error.find("; reconnect: ");
        this->Error = this->Error.substr(0, cut) + "; reconnect: " + err;
      }
      continue;
    }
    hid_device* handle = nullptr;
    {
      std::lock_guard<std::mutex> lock(shared->M);
      handle = shared->Handle;
    }
    const int n = hid_read(handle, buf, sizeof(buf));
    {
      std::lock_guard<std::mutex> lock(shared->M);
      if (shared->Orphaned)
      {
        shared->CloseHandles();
        return; // the device object may be gone
      }
    }
    if (this->StopFlag)
    {
      break;
    }
    if (n < 0)
    {
      {
        std::lock_guard<std::mutex> elock(this->ErrorMutex);
        const wchar_t* e = hid_error(handle);
        this->Error = "HID read failed on '" + this->Desc.Path + "' (device unplugged?)" +
          (e ? ": " + Narrow(e) : std::string());
      }
      this->NReadErrors.fetch_add(1);
      this->CloseHandle();
      continue;
    }
    if (n > 0)
    {
      this->OnReport(buf, size_t(n));
    }
  }
  std::lock_guard<std::mutex> lock(shared->M);
  if (shared->Orphaned)
  {
    shared->CloseHandles();
    return;
  }
  this->ReaderDone = true;
}

void HidDevice::Reconnect()
{
  if (!this->IsConnected && this->Reader.joinable())
  {
    this->ReconnectRequested = true;
    this->Wake.notify_all();
  }
}

std::string HidDevice::LastError() const
{
  if (this->IsConnected)
  {
    if (this->InputStatus() != DeviceStatus::Stalled)
    {
      return {};
    }
    const int64_t last = this->LastValidNs.load();
    const double ms = double(NowNs() - (last < 0 ? this->OpenedNs.load() : last)) * 1e-6;
    char buf[96];
    std::snprintf(buf, sizeof(buf), "%.0f ms (stall timeout %.0f ms, %llu rejected reports)", ms,
      this->StallTimeout() * 1e3, (unsigned long long)this->NRejected.load());
    return "HID device '" + this->Desc.Path + "' stalled: no valid input report " +
      (last < 0 ? "since it was opened, " : "for ") + buf + "; zero force";
  }
  std::lock_guard<std::mutex> lock(this->ErrorMutex);
  return this->Error.empty() ? "HID device not open" : this->Error;
}

DeviceInfo HidDevice::Info() const
{
  return this->Desc;
}

HidCounters HidDevice::Counters() const
{
  HidCounters c;
  c.Reports = this->NReports.load();
  c.Rejected = this->NRejected.load();
  c.Ignored = this->NIgnored.load();
  c.ReadErrors = this->NReadErrors.load();
  c.Writes = this->NWrites.load();
  c.WriteErrors = this->NWriteErrors.load();
  c.Opens = this->NOpens.load();
  return c;
}

bool HidDevice::Write(const uint8_t* data, size_t size)
{
  std::lock_guard<std::mutex> lock(this->S->M);
  if (!this->S->WriteHandle)
  {
    return false;
  }
  const int n = hid_write(this->S->WriteHandle, data, size);
  if (n < 0 || size_t(n) != size)
  {
    this->NWriteErrors.fetch_add(1);
    return false;
  }
  this->NWrites.fetch_add(1);
  return true;
}

DeviceStatus HidDevice::InputStatus() const
{
  if (!this->IsConnected)
  {
    return DeviceStatus::Disconnected;
  }
  const double timeout = this->StallSeconds.load();
  const int64_t last = this->LastValidNs.load();
  if (timeout <= 0)
  {
    return last < 0 ? DeviceStatus::Disconnected : DeviceStatus::Ok;
  }
  const int64_t limit = int64_t(timeout * 1e9);
  const int64_t now = NowNs();
  if (last < 0)
  {
    return now - this->OpenedNs.load() > limit ? DeviceStatus::Stalled : DeviceStatus::Disconnected;
  }
  return now - last > limit ? DeviceStatus::Stalled : DeviceStatus::Ok;
}

void HidDevice::CountReport(ReportResult r)
{
  if (r == ReportResult::Ok)
  {
    this->NReports.fetch_add(1);
    this->LastValidNs = NowNs();
  }
  else if (r == ReportResult::UnknownId)
  {
    this->NIgnored.fetch_add(1);
  }
  else
  {
    this->NRejected.fetch_add(1);
  }
}

// ---- SpaceMouseDevice -----------------------------------------------------------
SpaceMouseDevice::SpaceMouseDevice()
  : SpaceMouseDevice(Mapping{})
{
}

SpaceMouseDevice::SpaceMouseDevice(const Mapping& m)
  : Map(m)
{
  // A SpaceMouse reports changes only: at rest it is silent, not stalled.
  // It outputs no force, so its stale pose is harmless.
  this->SetStallTimeout(0);
}

DeviceLimits SpaceMouseDevice::Limits() const
{
  DeviceLimits l;
  l.MaxForce = 0;
  l.MaxStiffness = 0;
  l.WorkspaceRadius =
    this->Map.Mode == Control::Rate ? this->Map.WorkspaceRadius : this->Map.Translation;
  return l;
}

void SpaceMouseDevice::OnReport(const uint8_t* data, size_t size)
{
  const ReportResult r = ParseSpaceMouseReport(data, size, this->Accum);
  if (r == ReportResult::Ok)
  {
    this->Latest.Write(this->Accum);
  }
  this->CountReport(r); // after the write: Ok input always has its report
}

void SpaceMouseDevice::MapPosition(const SpaceMouseState& s, const Mapping& m, DevicePose& pose)
{
  const double k = m.Translation / m.FullScale;
  pose.Position[0] = k * s.Axes[0];
  pose.Position[1] = -k * s.Axes[2];
  pose.Position[2] = k * s.Axes[1];
  const double kr = m.Rotation / m.FullScale;
  const double r[3] = { kr * s.Axes[3], -kr * s.Axes[5], kr * s.Axes[4] };
  QuatFromRotationVector(r, pose.Orientation);
  pose.Buttons = s.Buttons;
  pose.HasVelocity = 0;
}

DeviceStatus SpaceMouseDevice::Read(double t, DevicePose& pose)
{
  if (!this->Connected())
  {
    this->LastT = -1;
    return DeviceStatus::Disconnected;
  }
  const SpaceMouseState s = this->Latest.Read();
  if (this->Map.Mode == Control::Position)
  {
    MapPosition(s, this->Map, pose);
    return DeviceStatus::Ok;
  }
  // Rate control: deflection is a velocity, integrated inside the workspace.
  const double dt = this->LastT < 0 ? 0.0 : std::max(0.0, t - this->LastT);
  this->LastT = t;
  const double k = this->Map.Speed / this->Map.FullScale;
  const double v[3] = { k * s.Axes[0], -k * s.Axes[2], k * s.Axes[1] };
  double* p = this->RatePose.Position;
  for (int i = 0; i < 3; ++i)
  {
    p[i] += v[i] * dt;
    this->RatePose.Velocity[i] = v[i];
  }
  const double n = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
  if (n > this->Map.WorkspaceRadius)
  {
    for (int i = 0; i < 3; ++i)
    {
      p[i] *= this->Map.WorkspaceRadius / n;
    }
  }
  const double kw = this->Map.AngularSpeed / this->Map.FullScale * dt;
  const double r[3] = { kw * s.Axes[3], -kw * s.Axes[5], kw * s.Axes[4] };
  double dq[4], q[4];
  QuatFromRotationVector(r, dq);
  QuatMultiply(dq, this->RatePose.Orientation, q);
  const double qn = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (int i = 0; i < 4; ++i)
  {
    this->RatePose.Orientation[i] = q[i] / qn;
  }
  this->RatePose.Buttons = s.Buttons;
  this->RatePose.HasVelocity = 1;
  pose = this->RatePose;
  return DeviceStatus::Ok;
}

bool SpaceMouseDevice::WriteForce(const double*)
{
  return false;
}

std::vector<double> SpaceMouseDevice::RawAxes() const
{
  const SpaceMouseState s = this->Latest.Read();
  return std::vector<double>(s.Axes, s.Axes + 6);
}

// ---- ForceFeedbackDevice --------------------------------------------------------
ForceFeedbackDevice::ForceFeedbackDevice(const DeviceLimits& limits)
{
  this->DefaultLimits = limits;
  this->Pending.Write(Command{ { 0, 0, 0 } });
  this->Writer = std::thread([this] { this->WriterMain(); });
}

ForceFeedbackDevice::~ForceFeedbackDevice()
{
  this->Close();
  this->WriterStop = true;
  this->WriterWake.notify_all();
  this->Writer.join();
}

void ForceFeedbackDevice::OnConnected()
{
  std::lock_guard<std::mutex> lock(this->SendMutex);
  this->Closing = false;
  uint8_t en[hssff::EnableReportSize];
  hssff::EncodeEnableReport(true, 50, en);
  this->Write(en, sizeof(en));
}

void ForceFeedbackDevice::OnClosing()
{
  std::lock_guard<std::mutex> lock(this->SendMutex);
  this->Closing = true; // the writer sends nothing after the disable report
  uint8_t f[hssff::ForceReportSize];
  const double zero[3] = { 0, 0, 0 };
  hssff::EncodeForceReport(zero, this->Sequence, false, f);
  this->Write(f, sizeof(f));
  uint8_t en[hssff::EnableReportSize];
  hssff::EncodeEnableReport(false, 50, en);
  this->Write(en, sizeof(en));
}

void ForceFeedbackDevice::OnReport(const uint8_t* data, size_t size)
{
  hssff::InputReport r;
  const ReportResult res = hssff::ParseInputReport(data, size, r);
  if (res == ReportResult::Ok)
  {
    this->Latest.Write(r);
  }
  this->CountReport(res); // after the write: Ok input always has its report
}

DeviceStatus ForceFeedbackDevice::Read(double, DevicePose& pose)
{
  // Not open, no valid report yet, or none for the stall timeout.
  const DeviceStatus input = this->InputStatus();
  if (input != DeviceStatus::Ok)
  {
    return input;
  }
  const hssff::InputReport r = this->Latest.Read();
  for (int i = 0; i < 3; ++i)
  {
    pose.Position[i] = r.PositionUm[i] * 1e-6;
  }
  double q[4], n = 0;
  for (int i = 0; i < 4; ++i)
  {
    q[i] = r.Quaternion[i] / 32767.0;
    n += q[i] * q[i];
  }
  n = std::sqrt(n);
  for (int i = 0; i < 4; ++i)
  {
    pose.Orientation[i] = q[i] / n;
  }
  pose.Buttons = r.Buttons;
  pose.HasVelocity = 0;
  if (r.Status & (hssff::Fault | hssff::EmergencyStop))
  {
    return DeviceStatus::Error;
  }
  return DeviceStatus::Ok;
}

bool ForceFeedbackDevice::WriteForce(const double f[3])
{
  if (!this->Connected())
  {
    return false;
  }
  this->Pending.Write(Command{ { f[0], f[1], f[2] } });
  this->WriterWake.notify_one();
  return true;
}

void ForceFeedbackDevice::WriterMain()
{
  uint64_t sent = this->Pending.Version();
  while (!this->WriterStop)
  {
    {
      std::unique_lock<std::mutex> lock(this->WriterMutex);
      this->WriterWake.wait_for(lock, std::chrono::milliseconds(2),
        [&] { return this->WriterStop.load() || this->Pending.Version() != sent; });
    }
    uint64_t version = 0;
    const Command c = this->Pending.Read(&version);
    if (version == sent || this->WriterStop)
    {
      continue;
    }
    sent = version;
    std::lock_guard<std::mutex> lock(this->SendMutex);
    if (this->Closing)
    {
      continue;
    }
    uint8_t rep[hssff::ForceReportSize];
    hssff::EncodeForceReport(c.F, this->Sequence++, true, rep);
    this->Write(rep, sizeof(rep));
  }
}

std::vector<double> ForceFeedbackDevice::RawAxes() const
{
  const hssff::InputReport r = this->Latest.Read();
  return { double(r.PositionUm[0]), double(r.PositionUm[1]), double(r.PositionUm[2]),
    double(r.Quaternion[0]), double(r.Quaternion[1]), double(r.Quaternion[2]),
    double(r.Quaternion[3]) };
}

// ---- WoodenHapticsDevice --------------------------------------------------------
WoodenHapticsDevice::WoodenHapticsDevice(const woodenhaptics::Config& config)
  : Cfg(config)
{
  this->SetStallTimeout(woodenhaptics::StallTimeoutSeconds);
  this->Pending.Write(Currents{ { 0, 0, 0 } });
  this->Writer = std::thread([this] { this->WriterMain(); });
}

WoodenHapticsDevice::~WoodenHapticsDevice()
{
  this->Close();
  this->WriterStop = true;
  this->WriterWake.notify_all();
  this->Writer.join();
}

DeviceLimits WoodenHapticsDevice::Limits() const
{
  DeviceLimits l;
  l.MaxForce = this->Cfg.MaxLinearForce;
  l.WorkspaceRadius = this->Cfg.WorkspaceRadius;
  l.MaxStiffness = this->Cfg.MaxLinearStiffness;
  return l;
}

void WoodenHapticsDevice::SendLocked(const int16_t milliAmps[3])
{
  // No report ids: hidapi takes a leading 0 byte, which the kernel drops.
  uint8_t rep[1 + woodenhaptics::OutputReportSize];
  rep[0] = 0;
  woodenhaptics::EncodeOutputReport(milliAmps, rep + 1);
  this->Write(rep, sizeof(rep));
  this->SentNonZero = milliAmps[0] != 0 || milliAmps[1] != 0 || milliAmps[2] != 0;
}

void WoodenHapticsDevice::OnConnected()
{
  this->HavePrevious = false;
  std::lock_guard<std::mutex> lock(this->SendMutex);
  this->Closing = false;
  const int16_t zero[3] = { 0, 0, 0 };
  this->SendLocked(zero);
}

void WoodenHapticsDevice::OnClosing()
{
  std::lock_guard<std::mutex> lock(this->SendMutex);
  this->Closing = true; // the writer sends nothing after this zero
  const int16_t zero[3] = { 0, 0, 0 };
  this->SendLocked(zero);
}

void WoodenHapticsDevice::OnReport(const uint8_t* data, size_t size)
{
  woodenhaptics::InputReport r;
  ReportResult res = woodenhaptics::ParseInputReport(data, size, r);
  if (res == ReportResult::Ok)
  {
    // The counter advances with every report: the same counter again is a
    // repeated (stale) report, never new input.
    if (this->HavePrevious && r.Counter == this->PreviousCounter)
    {
      res = ReportResult::Malformed;
    }
    else
    {
      this->HavePrevious = true;
      this->PreviousCounter = r.Counter;
      this->Latest.Write(r);
    }
  }
  this->CountReport(res); // after the write: Ok input always has its report
}

DeviceStatus WoodenHapticsDevice::Read(double, DevicePose& pose)
{
  const DeviceStatus input = this->InputStatus();
  if (input != DeviceStatus::Ok)
  {
    return input;
  }
  const woodenhaptics::InputReport r = this->Latest.Read();
  double q[3], p[3];
  woodenhaptics::JointAngles(this->Cfg, r.Counts, q);
  woodenhaptics::WorkspacePosition(this->Cfg, q, p);
  if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
  {
    return DeviceStatus::Error;
  }
  for (int i = 0; i < 3; ++i)
  {
    pose.Position[i] = p[i];
  }
  pose.Orientation[0] = 1, pose.Orientation[1] = pose.Orientation[2] = pose.Orientation[3] = 0;
  pose.Buttons = 0;
  pose.HasVelocity = 0;
  return DeviceStatus::Ok;
}

bool WoodenHapticsDevice::WriteForce(const double f[3])
{
  if (!this->Connected())
  {
    return false;
  }
  Currents c{ { 0, 0, 0 } };
  if (this->InputStatus() == DeviceStatus::Ok)
  {
    const woodenhaptics::InputReport r = this->Latest.Read();
    double q[3];
    woodenhaptics::JointAngles(this->Cfg, r.Counts, q);
    woodenhaptics::CurrentsFor(this->Cfg, q, f, c.MilliAmps); // zero for NaN
  }
  this->Pending.Write(c);
  this->WriterWake.notify_one();
  return true;
}

void WoodenHapticsDevice::LastCurrents(int16_t milliAmps[3]) const
{
  const Currents c = this->Pending.Read();
  for (int i = 0; i < 3; ++i)
  {
    milliAmps[i] = c.MilliAmps[i];
  }
}

void WoodenHapticsDevice::WriterMain()
{
  uint64_t sent = this->Pending.Version();
  while (!this->WriterStop)
  {
    {
      std::unique_lock<std::mutex> lock(this->WriterMutex);
      this->WriterWake.wait_for(lock, std::chrono::milliseconds(2),
        [&] { return this->WriterStop.load() || this->Pending.Version() != sent; });
    }
    if (this->WriterStop)
    {
      break;
    }
    uint64_t version = 0;
    Currents c = this->Pending.Read(&version);
    const bool fresh = version != sent;
    sent = version;
    // Input stalled or malformed: zero current, whether or not the loop
    // still commands (it may be stuck itself).
    const bool inputOk = this->InputStatus() == DeviceStatus::Ok;
    if (!inputOk)
    {
      c = Currents{ { 0, 0, 0 } };
    }
    std::lock_guard<std::mutex> lock(this->SendMutex);
    if (this->Closing || !this->Connected())
    {
      continue;
    }
    if (fresh || (!inputOk && this->SentNonZero))
    {
      this->SendLocked(c.MilliAmps);
    }
  }
}

std::vector<double> WoodenHapticsDevice::RawAxes() const
{
  const woodenhaptics::InputReport r = this->Latest.Read();
  return { double(r.Counts[0]), double(r.Counts[1]), double(r.Counts[2]) };
}

std::unique_ptr<HidDevice> OpenHidDevice(
  const std::string& path, std::string& error, const HidOpenOptions& options)
{
  for (const auto& info : EnumerateHidDevices(&error))
  {
    if (info.Path != path)
    {
      continue;
    }
    std::unique_ptr<HidDevice> dev;
    if (info.Driver == "hss-ff")
    {
      dev = std::make_unique<ForceFeedbackDevice>();
    }
    else if (info.Driver == "woodenhaptics")
    {
      dev = std::make_unique<WoodenHapticsDevice>(options.WoodenHaptics);
    }
    else
    {
      dev = std::make_unique<SpaceMouseDevice>();
    }
    if (!dev->Open(path, error))
    {
      return nullptr;
    }
    return dev;
  }
  if (error.empty())
  {
    error = "no supported HID device at '" + path + "' (see: hss devices --json)";
  }
  return nullptr;
}
std::unique_ptr<HidDevice> OpenHidDeviceOrFirst(
  const std::string& path, std::string& error, const HidOpenOptions& options)
{
  if (!path.empty())
  {
    return OpenHidDevice(path, error, options);
  }
  const auto list = EnumerateHidDevices(&error);
  if (list.empty())
  {
    error = "no supported HID device found (use --virtual TRAJ.csv for a scripted one)";
    return nullptr;
  }
  return OpenHidDevice(list.front().Path, error, options);
}
} // namespace hss::haptic
