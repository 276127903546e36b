// Recording of device sessions to CSV and a device that replays them.
#ifndef hssSessionRecorder_h
#define hssSessionRecorder_h

#include "hssHapticDevice.h"
#include "hssHapticLoop.h"

#include <cstdio>
#include <string>
#include <vector>

namespace hss::haptic
{
/// One recorded sample.
struct SessionSample
{
  double T = 0;
  DevicePose Pose;
  double Force[3] = { 0, 0, 0 };
};

/// The CSV header of recorded sessions.
extern const char* const SessionCsvHeader;

/// Appends samples and writes them as CSV. Record() is cheap (no I/O, no
/// allocation beyond the reserved capacity); Save() writes the file.
class SessionRecorder
{
public:
  explicit SessionRecorder(size_t reserve = 60000) { this->Samples.reserve(reserve); }
  void Record(const SessionSample& s) { this->Samples.push_back(s); }
  void Record(const LoopState& s);
  bool Save(const std::string& path, std::string& error) const;
  std::string ToCsv() const;
  const std::vector<SessionSample>& Data() const { return this->Samples; }

private:
  std::vector<SessionSample> Samples;
};

/// Parses a session CSV written by SessionRecorder.
bool ParseSessionCsv(const std::string& text, std::vector<SessionSample>& out, std::string& error);

/// A device that replays a recorded session: positions interpolated
/// linearly, orientation and buttons from the latest sample at or before t.
class ReplayDevice : public Device
{
public:
  bool Load(const std::string& path, std::string& error);
  bool Parse(const std::string& text, std::string& error);
  DeviceInfo Info() const override;
  bool CanOutputForce() const override { return false; }
  DeviceStatus Read(double t, DevicePose& pose) override;
  bool WriteForce(const double*) override { return false; }
  /// The force recorded at time t (what the session's device was sent).
  void RecordedForce(double t, double force[3]) const;
  double Duration() const { return this->Samples.empty() ? 0.0 : this->Samples.back().T; }

private:
  size_t Find(double t) const;
  std::vector<SessionSample> Samples;
};
} // namespace hss::haptic

#endif
