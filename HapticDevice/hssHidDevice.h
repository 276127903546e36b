// hidapi drivers: the 3Dconnexion SpaceMouse family (6-DOF input, no force),
// the project's own force-feedback protocol and the WoodenHaptics 3-DOF
// force-feedback device (PROTOCOL.md). Each driver
// reads with blocking hid_read on a reader thread of its own and hands the
// latest report to the haptic loop through a SeqLock; force commands go out
// on a writer thread, so the loop never blocks on USB.
#ifndef hssHidDevice_h
#define hssHidDevice_h

#include "hssHapticDevice.h"
#include "hssHidReports.h"
#include "hssWoodenHaptics.h"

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
/// Every supported HID device on the system (SpaceMouse family, HSS-FF,
/// WoodenHaptics).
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

  /// Input watchdog: a device that is open but has sent no valid report for
  /// this long (s) is stalled: Read() returns DeviceStatus::Stalled, so the
  /// loop outputs zero force, and LastError() says so. <= 0: never (devices
  /// that report only changes, like the SpaceMouse). Default 0.020.
  void SetStallTimeout(double seconds) { this->StallSeconds.store(seconds); }
  double StallTimeout() const { return this->StallSeconds.load(); }
  /// True while open and stalled (see SetStallTimeout).
  bool Stalled() const { return this->InputStatus() == DeviceStatus::Stalled; }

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
  /// Counts a report; an Ok one also feeds the input watchdog.
  void CountReport(ReportResult r);
  /// Disconnected (not open; or open, no valid report yet and still within
  /// the stall timeout), Stalled, or Ok. Any thread.
  DeviceStatus InputStatus() const;

  DeviceInfo Desc;

private:
  /// Shared with the reader thread, which may outlive the device when a
  /// blocking read cannot be interrupted (it then closes the handle itself).
  /// Reports are read from Handle (the reader thread only) and written
  /// through WriteHandle, a second open of the same node: hidapi keeps one
  /// error string per handle and every call replaces it, so a read and a
  /// write on one handle from two threads free it twice.
  struct Shared
  {
    std::mutex M; // guards Handle, WriteHandle and Orphaned
    hid_device_* Handle = nullptr;
    hid_device_* WriteHandle = nullptr;
    bool Orphaned = false;
    void CloseHandles(); ///< with M held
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
  std::atomic<double> StallSeconds{ 0.020 };
  std::atomic<int64_t> OpenedNs{ 0 };     ///< CLOCK_MONOTONIC of the last open
  std::atomic<int64_t> LastValidNs{ -1 }; ///< of the last valid report since then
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

/// The WoodenHaptics 3-DOF device (PROTOCOL.md, "WoodenHaptics"): encoder
/// counts in, motor currents out. Poses and forces are in the workspace
/// frame W of hssWoodenHaptics.h. Currents are zero whenever the input is not
/// Ok (stalled for 20 ms, malformed or no report yet), for a non-finite
/// force, and when the device is opened and closed.
class WoodenHapticsDevice : public HidDevice
{
public:
  explicit WoodenHapticsDevice(
    const woodenhaptics::Config& config = woodenhaptics::DefaultConfig());
  ~WoodenHapticsDevice() override;

  bool CanOutputForce() const override { return true; }
  DeviceLimits Limits() const override;
  DeviceStatus Read(double t, DevicePose& pose) override;
  /// Maps the force to currents at the latest angles and queues them for
  /// the writer thread (never blocks on USB).
  bool WriteForce(const double force[3]) override;
  /// The three encoder counts a, b, c.
  std::vector<double> RawAxes() const override;
  const woodenhaptics::Config& Config() const { return this->Cfg; }
  woodenhaptics::InputReport LatestReport() const { return this->Latest.Read(); }
  /// The currents last queued (mA). Any thread.
  void LastCurrents(int16_t milliAmps[3]) const;

protected:
  void OnReport(const uint8_t* data, size_t size) override;
  void OnConnected() override;
  void OnClosing() override;

private:
  struct Currents
  {
    int16_t MilliAmps[3];
  };
  void WriterMain();
  /// Writes the output report; caller holds SendMutex.
  void SendLocked(const int16_t milliAmps[3]);
  woodenhaptics::Config Cfg;
  SeqLock<woodenhaptics::InputReport> Latest;
  bool HavePrevious = false; // reader thread only
  uint16_t PreviousCounter = 0;
  SeqLock<Currents> Pending;
  std::thread Writer;
  std::atomic<bool> WriterStop{ false };
  std::mutex WriterMutex;
  std::condition_variable WriterWake;
  std::mutex SendMutex; // as in ForceFeedbackDevice
  bool Closing = false;
  bool SentNonZero = false; // under SendMutex
};

/// Driver settings for OpenHidDevice.
struct HidOpenOptions
{
  /// Used by the woodenhaptics driver (see --device-config).
  woodenhaptics::Config WoodenHaptics = woodenhaptics::DefaultConfig();
};

/// Opens `path` with the driver its vendor/product ids call for.
std::unique_ptr<HidDevice> OpenHidDevice(
  const std::string& path, std::string& error, const HidOpenOptions& options = HidOpenOptions());
/// OpenHidDevice(path), or the first supported device found when `path` is
/// empty ("no supported HID device found ..." when there is none).
std::unique_ptr<HidDevice> OpenHidDeviceOrFirst(
  const std::string& path, std::string& error, const HidOpenOptions& options = HidOpenOptions());
} // namespace hss::haptic

#endif
