// A training session as a script (hss-app --script SESSION.csv, --record
// FILE): one row per sample, time increasing. Two headers, either exactly
//   t,pitch,yaw,insertion,roll,jaw,instrument     the instrument's 4 DOF
//   t,x,y,z,qw,qx,qy,qz,jaw,instrument            the device's 6 DOF
// t in s; pitch, yaw, roll in rad and insertion in m (hssPort.h: the shaft
// through the scene's port); x, y, z in m in the device frame (through a
// port: the handle's offset from its start) and the orientation as a
// quaternion (any length > 0); jaw 0 (open) .. 1 (closed); instrument one of
// probe, scalpel, grasper. Blank lines and lines starting with '#' are
// skipped; fields may have spaces around them; CRLF is accepted. A bad
// header, a wrong field count, a field that is not a finite number, a jaw
// outside [0, 1], a zero quaternion, an unknown instrument or a time that
// does not increase is refused with a message naming the line and column.
// Plain C++ (no Qt, no VTK).
#ifndef hssSessionScript_h
#define hssSessionScript_h

#include <cstdio>
#include <string>
#include <vector>

namespace hss::app
{
class SessionScript
{
public:
  enum class Kind
  {
    Instrument, ///< t,pitch,yaw,insertion,roll,jaw,instrument
    Device      ///< t,x,y,z,qw,qx,qy,qz,jaw,instrument
  };
  struct Row
  {
    double T = 0;
    /// Instrument: pitch, yaw, insertion, roll. Device: x, y, z, qw, qx, qy, qz.
    double V[7] = { 0, 0, 0, 0, 0, 0, 0 };
    double Jaw = 0;
    std::string Instrument;
  };

  static const char* InstrumentHeader() { return "t,pitch,yaw,insertion,roll,jaw,instrument"; }
  static const char* DeviceHeader() { return "t,x,y,z,qw,qx,qy,qz,jaw,instrument"; }
  /// Whether `text` starts (after comments) with one of the two headers.
  static bool LooksLikeSession(const std::string& text);

  bool Parse(const std::string& text, std::string& error);
  bool Load(const std::string& path, std::string& error);

  Kind GetKind() const { return this->K; }
  const std::vector<Row>& Rows() const { return this->Data; }
  double Duration() const { return this->Data.empty() ? 0.0 : this->Data.back().T; }
  /// The row at time t: numbers interpolated linearly between rows (held
  /// outside them; the device's quaternion normalised), the instrument of
  /// the last row at or before t.
  Row Sample(double t) const;
  /// The script as text (the header and every row, round-trip precision).
  std::string Text() const;

private:
  Kind K = Kind::Instrument;
  std::vector<Row> Data;
};

/// Appends rows to a session file (--record); the header when it opens.
class SessionWriter
{
public:
  bool Open(const std::string& path, SessionScript::Kind kind, std::string& error);
  void Write(const SessionScript::Row& r);
  bool IsOpen() const { return this->File != nullptr; }
  void Close();
  ~SessionWriter() { this->Close(); }

private:
  SessionScript::Kind K = SessionScript::Kind::Device;
  std::FILE* File = nullptr;
};
} // namespace hss::app

#endif
