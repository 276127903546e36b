// hidapi drivers: the 3Dconnexion SpaceMouse family (6-DOF input, no force)
// and the project's own force-feedback protocol (PROTOCOL.md). Each driver
// reads with blocking hid_read on a reader thread of its own and hands the
// latest report to the haptic loop through a SeqLock; force commands go out
// on a writer thread, so the loop never blocks on USB.
#ifndef hssHidDevice_h
#define hssHidDevice_h

#include "hssHapticDevice.h"
#include "hssHidReports.h"

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

struct hid_device_;

namespace hss::haptic
{
/// Every supported HID device on the system (SpaceMouse family, HSS-FF).
/// Empty when there is none; `error` is set when enumeration itself failed.
std::vector<DeviceInfo> EnumerateHidDevices(std::string* error = nullptr);

/// Counters of one HID driver (all readable from any thread).
struct HidCounters
{
  uint64_t Reports = 0;    ///< reports accepted
  uint64_t Rejected = 0;   ///< short, long or malformed reports
  uint64_t Ignored = 0;    ///< reports with ids the driver does not use
  uint64_t ReadErrors = 0; ///< hid_read failures (unplug)
  uint64_t Writes = 0;     ///< output reports sent
  uint64_t WriteErrors = 0;
  uint64_t Opens = 0; ///< successful opens, the first one included
};

class HidDevice : public Device
{
public:
  ~HidDevice() override;

  /// Opens the device at `path` (as listed by EnumerateHidDevices) and starts
  /// the reader thread. False with an error message if it cannot be opened.
  bool Open(const std::string& path, std::string& error);
  void Close();

  DeviceInfo Info() const override;
  void Reconnect() override;
  std::string LastError() const override;
  HidCounters Counters() const;
  bool Connected() const { return this->IsConnected.load(); }

  /// The latest axis values exactly as decoded from the reports, before any
  /// scaling or sign change (SpaceMouse: x y z rx ry rz; HSS-FF: x y z in um,
  /// qw qx qy qz in 1/32767).
  virtual std::vector<double> RawAxes() const = 0;

protected:
  HidDevice();
  /// Called on the reader thread for every report read.
  virtual void OnReport(const uint8_t* data, size_t size) = 0;
  /// Called on the reader thread after every successful open.
  virtual void OnConnected() {}
  /// Called by Close() while the device is still open (e.g. to disable it).
  virtual void OnClosing() {}
  /// Sends an output report; false on error. Thread safe.
  bool Write(const uint8_t* data, size_t size);
  void CountReport(ReportResult r);

  DeviceInfo Desc;

private:
  /// Shared with the reader thread, which may outlive the device when a
  /// blocking read cannot be interrupted (it then closes the handle itself).
  struct Shared
  {
    std::mutex M; // guards Handle and Orphaned
    hid_device_* Handle = nullptr;
    bool Orphaned = false;
  };
  bool OpenHandle(std::string& error);
  void CloseHandle();
  void ReaderMain(std::shared_ptr<Shared> shared);

  std::shared_ptr<Shared> S = std::make_shared<Shared>();
  std::thread Reader;
  std::atomic<bool> StopFlag{ false };
  std::atomic<bool> ReaderDone{ false };
  std::atomic<bool> IsConnected{ false };
  std::atomic<bool> ReconnectRequested{ false };
  std::mutex WakeMutex;
  std::condition_variable Wake;
  mutable std::mutex ErrorMutex;
  std::string Error;
  std::atomic<uint64_t> NReports{ 0 }, NRejected{ 0 }, NIgnored{ 0 }, NReadErrors{ 0 },
    NWrites{ 0 }, NWriteErrors{ 0 }, NOpens{ 0 };
};

/// 3Dconnexion SpaceMouse: axes mapped to a tool pose by position or rate
/// control. Tool frame: x right, y up, z towards the user (the device's
/// y and z are towards the user and down).
class SpaceMouseDevice : public HidDevice
{
public:
  enum class Control
  {
    Position,
    Rate,
  };
  struct Mapping
  {
    Control Mode = Control::Position;
    double FullScale = 350.0;     ///< axis value at full deflection
    double Translation = 0.05;    ///< m at full deflection (position control)
    double Rotation = 0.5;        ///< rad at full deflection (position control)
    double Speed = 0.1;           ///< m/s at full deflection (rate control)
    double AngularSpeed = 1.0;    ///< rad/s at full deflection (rate control)
    double WorkspaceRadius = 0.1; ///< m, rate control stays inside
  };
  SpaceMouseDevice();
  explicit SpaceMouseDevice(const Mapping& m);
  ~SpaceMouseDevice() override { this->Close(); }

  bool CanOutputForce() const override { return false; }
  DeviceLimits Limits() const override;
  DeviceStatus Read(double t, DevicePose& pose) override;
  bool WriteForce(const double force[3]) override;
  std::vector<double> RawAxes() const override;
  SpaceMouseState State() const { return this->Latest.Read(); }

  /// The pure mapping of one state (position control), for tests.
  static void MapPosition(const SpaceMouseState& s, const Mapping& m, DevicePose& pose);

protected:
  void OnReport(const uint8_t* data, size_t size) override;

private:
  Mapping Map;
  SpaceMouseState Accum; // reader thread only
  SeqLock<SpaceMouseState> Latest;
  DevicePose RatePose;
  double LastT = -1;
};

/// A device speaking the HSS force-feedback protocol (PROTOCOL.md).
class ForceFeedbackDevice : public HidDevice
{
public:
  explicit ForceFeedbackDevice(const DeviceLimits& limits = DeviceLimits{});
  ~ForceFeedbackDevice() override;

  bool CanOutputForce() const override { return true; }
  DeviceStatus Read(double t, DevicePose& pose) override;
  /// Queues the force for the writer thread (never blocks on USB).
  bool WriteForce(const double force[3]) override;
  std::vector<double> RawAxes() const override;
  hssff::InputReport LatestReport() const { return this->Latest.Read(); }

protected:
  void OnReport(const uint8_t* data, size_t size) override;
  void OnConnected() override;
  void OnClosing() override;

private:
  struct Command
  {
    double F[3];
  };
  void WriterMain();
  SeqLock<hssff::InputReport> Latest;
  std::atomic<bool> HaveReport{ false };
  SeqLock<Command> Pending;
  std::thread Writer;
  std::atomic<bool> WriterStop{ false };
  std::mutex WriterMutex;
  std::condition_variable WriterWake;
  // Force, enable and disable reports go out under SendMutex, so that the
  // writer thread cannot send a force report after the disable report of
  // OnClosing(); Closing is set there and cleared by OnConnected().
  std::mutex SendMutex;
  bool Closing = false;
  uint8_t Sequence = 0;
};

/// Opens `path` with the driver its vendor/product ids call for.
std::unique_ptr<HidDevice> OpenHidDevice(const std::string& path, std::string& error);
/// OpenHidDevice(path), or the first supported device found when `path` is
/// empty ("no supported HID device found ..." when there is none).
std::unique_ptr<HidDevice> OpenHidDeviceOrFirst(const std::string& path, std::string& error);
} // namespace hss::haptic

#endif
