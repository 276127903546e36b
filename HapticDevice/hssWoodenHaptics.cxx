#include "hssWoodenHaptics.h"

#include "hssHapticDevice.h"

#include <json/json.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <memory>
#include <sstream>

namespace hss::haptic::woodenhaptics
{
namespace
{
/// Where each key lives in Config, and what it may be.
struct Key
{
  const char* Name;
  double Config::*Scalar; // or
  double (Config::*Array)[3];
  int Index;
  bool Positive; // > 0 (else >= 0)
};

const std::vector<Key>& Keys()
{
  static const std::vector<Key> keys = {
    { "diameter_capstan_a", nullptr, &Config::DiameterCapstan, 0, true },
    { "diameter_capstan_b", nullptr, &Config::DiameterCapstan, 1, true },
    { "diameter_capstan_c", nullptr, &Config::DiameterCapstan, 2, true },
    { "length_body_a", nullptr, &Config::LengthBody, 0, false },
    { "length_body_b", nullptr, &Config::LengthBody, 1, true },
    { "length_body_c", nullptr, &Config::LengthBody, 2, true },
    { "diameter_body_a", nullptr, &Config::DiameterBody, 0, true },
    { "diameter_body_b", nullptr, &Config::DiameterBody, 1, true },
    { "diameter_body_c", nullptr, &Config::DiameterBody, 2, true },
    { "workspace_origin_x", nullptr, &Config::WorkspaceOrigin, 0, false },
    { "workspace_origin_y", nullptr, &Config::WorkspaceOrigin, 1, false },
    { "workspace_origin_z", nullptr, &Config::WorkspaceOrigin, 2, false },
    { "workspace_radius", &Config::WorkspaceRadius, nullptr, 0, true },
    { "torque_constant_motor_a", nullptr, &Config::TorqueConstant, 0, true },
    { "torque_constant_motor_b", nullptr, &Config::TorqueConstant, 1, true },
    { "torque_constant_motor_c", nullptr, &Config::TorqueConstant, 2, true },
    { "cpr_encoder_a", nullptr, &Config::CountsPerRev, 0, true },
    { "cpr_encoder_b", nullptr, &Config::CountsPerRev, 1, true },
    { "cpr_encoder_c", nullptr, &Config::CountsPerRev, 2, true },
    { "max_linear_force", &Config::MaxLinearForce, nullptr, 0, true },
    { "max_linear_stiffness", &Config::MaxLinearStiffness, nullptr, 0, false },
    { "max_linear_damping", &Config::MaxLinearDamping, nullptr, 0, false },
    { "mass_body_b", &Config::MassBodyB, nullptr, 0, false },
    { "mass_body_c", &Config::MassBodyC, nullptr, 0, false },
    { "length_cm_body_b", &Config::LengthCmBodyB, nullptr, 0, false },
    { "length_cm_body_c", &Config::LengthCmBodyC, nullptr, 0, false },
    { "g_constant", &Config::GConstant, nullptr, 0, false },
  };
  return keys;
}

double& Field(Config& c, const Key& k)
{
  return k.Scalar ? c.*k.Scalar : (c.*k.Array)[k.Index];
}

const char* TypeName(const Json::Value& v)
{
  switch (v.type())
  {
    case Json::nullValue:
      return "null";
    case Json::booleanValue:
      return "a boolean";
    case Json::stringValue:
      return "a string";
    case Json::arrayValue:
      return "an array";
    case Json::objectValue:
      return "an object";
    default:
      return "a number";
  }
}
} // namespace

Config DefaultConfig()
{
  Config c;
  for (int i = 0; i < 3; ++i)
  {
    c.DiameterCapstan[i] = 0.010;
    c.TorqueConstant[i] = 0.0603;
  }
  c.LengthBody[0] = 0.080, c.LengthBody[1] = 0.205, c.LengthBody[2] = 0.200;
  c.DiameterBody[0] = 0.160, c.DiameterBody[1] = 0.120, c.DiameterBody[2] = 0.120;
  c.WorkspaceOrigin[0] = 0.220, c.WorkspaceOrigin[1] = 0.0, c.WorkspaceOrigin[2] = 0.080;
  c.WorkspaceRadius = 0.100;
  c.CountsPerRev[0] = 4096, c.CountsPerRev[1] = 2000, c.CountsPerRev[2] = 2000;
  c.MaxLinearForce = 12.0;
  c.MaxLinearStiffness = 5000.0;
  c.MaxLinearDamping = 8.0;
  c.MassBodyB = 0.170;
  c.MassBodyC = 0.110;
  c.LengthCmBodyB = 0.051;
  c.LengthCmBodyC = 0.091;
  c.GConstant = 9.81;
  return c;
}

const std::vector<std::string>& ConfigKeys()
{
  static const std::vector<std::string> names = []
  {
    std::vector<std::string> n;
    for (const Key& k : Keys())
    {
      n.emplace_back(k.Name);
    }
    return n;
  }();
  return names;
}

bool ParseConfig(const std::string& json, Config& config, std::string& error)
{
  Json::CharReaderBuilder builder;
  Json::CharReaderBuilder::strictMode(&builder.settings_);
  builder.settings_["allowComments"] = false;
  std::unique_ptr<Json::CharReader> reader(builder.newCharReader());
  Json::Value root;
  std::string why;
  bool parsed = false;
  try
  {
    parsed = reader->parse(json.data(), json.data() + json.size(), &root, &why);
  }
  catch (const std::exception& e) // nesting deeper than the reader's stack limit (1000)
  {
    why = std::string("nested too deeply (") + e.what() + ")";
  }
  if (!parsed)
  {
    while (!why.empty() && (why.back() == '\n' || why.back() == ' '))
    {
      why.pop_back();
    }
    error = "not valid JSON: " + why;
    return false;
  }
  if (!root.isObject())
  {
    error =
      std::string("the configuration must be a JSON object of numbers, not ") + TypeName(root);
    return false;
  }
  Config c = DefaultConfig();
  for (const std::string& name : root.getMemberNames())
  {
    const Key* key = nullptr;
    for (const Key& k : Keys())
    {
      key = name == k.Name ? &k : key;
    }
    if (!key)
    {
      error = "unknown key '" + name +
        "' (the keys are those of the WoodenHaptics JSON file: " + "see HapticDevice/PROTOCOL.md)";
      return false;
    }
    const Json::Value& v = root[name];
    if (!v.isNumeric())
    {
      error = "'" + name + "' must be a number, not " + TypeName(v);
      return false;
    }
    const double d = v.asDouble();
    if (!std::isfinite(d))
    {
      error = "'" + name + "' must be a finite number";
      return false;
    }
    if ((key->Positive ? !(d > 0) : false) ||
      (!key->Positive && name.rfind("workspace_origin_", 0) != 0 && d < 0))
    {
      std::ostringstream s;
      s << "'" << name << "' must be " << (key->Positive ? "> 0" : ">= 0") << ", got " << d;
      error = s.str();
      return false;
    }
    Field(c, *key) = d;
  }
  config = c;
  return true;
}

bool LoadConfig(const std::string& path, Config& config, std::string& error)
{
  std::string text;
  if (!ReadTextFile(path, text, error))
  {
    error = "device config: " + error;
    return false;
  }
  if (!ParseConfig(text, config, error))
  {
    error = "device config '" + path + "': " + error;
    return false;
  }
  return true;
}

// ---- reports ----------------------------------------------------------------
namespace
{
int16_t GetI16(const uint8_t* p)
{
  return int16_t(uint16_t(p[0]) | uint16_t(p[1]) << 8);
}
void PutU16(uint8_t* p, uint16_t v)
{
  p[0] = uint8_t(v & 0xff);
  p[1] = uint8_t(v >> 8);
}
} // namespace

ReportResult ParseInputReport(const uint8_t* data, size_t size, InputReport& out)
{
  if (size == 0 || !data)
  {
    return ReportResult::Empty;
  }
  if (size < InputReportSize)
  {
    return ReportResult::Short;
  }
  if (size > InputReportSize)
  {
    return ReportResult::Long;
  }
  for (int i = 0; i < 3; ++i)
  {
    out.Counts[i] = GetI16(data + 2 * i);
  }
  out.Counter = uint16_t(GetI16(data + 6));
  return ReportResult::Ok;
}

void EncodeInputReport(const InputReport& in, uint8_t out[InputReportSize])
{
  for (int i = 0; i < 3; ++i)
  {
    PutU16(out + 2 * i, uint16_t(in.Counts[i]));
  }
  PutU16(out + 6, in.Counter);
}

void EncodeOutputReport(const int16_t milliAmps[3], uint8_t out[OutputReportSize])
{
  for (int i = 0; i < 3; ++i)
  {
    PutU16(out + 2 * i, uint16_t(milliAmps[i]));
  }
  PutU16(out + 6, 0);
}

ReportResult ParseOutputReport(const uint8_t* data, size_t size, int16_t milliAmps[3])
{
  if (size == 0 || !data)
  {
    return ReportResult::Empty;
  }
  if (size < OutputReportSize)
  {
    return ReportResult::Short;
  }
  if (size > OutputReportSize)
  {
    return ReportResult::Long;
  }
  for (int i = 0; i < 3; ++i)
  {
    milliAmps[i] = GetI16(data + 2 * i);
  }
  return ReportResult::Ok;
}

// ---- kinematics -------------------------------------------------------------
double Ratio(const Config& c, int axis)
{
  return c.DiameterCapstan[axis] / c.DiameterBody[axis];
}

void JointAngles(const Config& c, const int16_t counts[3], double q[3])
{
  for (int i = 0; i < 3; ++i)
  {
    q[i] = 2.0 * M_PI * double(counts[i]) / c.CountsPerRev[i] * Ratio(c, i);
  }
}

void BasePosition(const Config& c, const double q[3], double p[3])
{
  // Shoulder S = (0, 0, La); elbow E = S + Lb (sin qb u + cos qb z);
  // tool P = E + Lc (sin qc u - cos qc z), u = (cos qa, sin qa, 0).
  const double La = c.LengthBody[0], Lb = c.LengthBody[1], Lc = c.LengthBody[2];
  const double r = Lb * std::sin(q[1]) + Lc * std::sin(q[2]);
  p[0] = r * std::cos(q[0]);
  p[1] = r * std::sin(q[0]);
  p[2] = La + Lb * std::cos(q[1]) - Lc * std::cos(q[2]);
}

void WorkspacePosition(const Config& c, const double q[3], double p[3])
{
  double b[3];
  BasePosition(c, q, b);
  const double* o = c.WorkspaceOrigin;
  p[0] = b[1] - o[1];
  p[1] = b[2] - o[2];
  p[2] = b[0] - o[0];
}

void Jacobian(const Config& c, const double q[3], double J[3][3])
{
  const double Lb = c.LengthBody[1], Lc = c.LengthBody[2];
  const double ca = std::cos(q[0]), sa = std::sin(q[0]);
  const double r = Lb * std::sin(q[1]) + Lc * std::sin(q[2]);
  // Columns in the base frame B...
  const double dB[3][3] = {
    { -r * sa, r * ca, 0.0 },                                                     // d/dqa
    { Lb * std::cos(q[1]) * ca, Lb * std::cos(q[1]) * sa, -Lb * std::sin(q[1]) }, // d/dqb
    { Lc * std::cos(q[2]) * ca, Lc * std::cos(q[2]) * sa, Lc * std::sin(q[2]) },  // d/dqc
  };
  // ...rows permuted into W: x_W = y_B, y_W = z_B, z_W = x_B.
  for (int j = 0; j < 3; ++j)
  {
    J[0][j] = dB[j][1];
    J[1][j] = dB[j][2];
    J[2][j] = dB[j][0];
  }
}

void GravityTorques(const Config& c, const double q[3], double tau[3])
{
  // U = g (mb (La + lb cos qb) + mc (La + Lb cos qb - lc cos qc)); tau = dU/dq.
  const double g = c.GConstant;
  tau[0] = 0.0;
  tau[1] = -g * (c.MassBodyB * c.LengthCmBodyB + c.MassBodyC * c.LengthBody[1]) * std::sin(q[1]);
  tau[2] = g * c.MassBodyC * c.LengthCmBodyC * std::sin(q[2]);
}

void JointTorques(const Config& c, const double q[3], const double force[3], double tau[3])
{
  double J[3][3];
  Jacobian(c, q, J);
  GravityTorques(c, q, tau);
  for (int j = 0; j < 3; ++j)
  {
    tau[j] += J[0][j] * force[0] + J[1][j] * force[1] + J[2][j] * force[2];
  }
}

void MotorCurrents(const Config& c, const double jointTorque[3], double amps[3])
{
  for (int i = 0; i < 3; ++i)
  {
    amps[i] = jointTorque[i] * Ratio(c, i) / c.TorqueConstant[i];
  }
}

bool CurrentsFor(const Config& c, const double q[3], const double force[3], int16_t milliAmps[3])
{
  milliAmps[0] = milliAmps[1] = milliAmps[2] = 0;
  for (int i = 0; i < 3; ++i)
  {
    if (!std::isfinite(q[i]) || !std::isfinite(force[i]))
    {
      return false;
    }
  }
  double tau[3], amps[3], mA[3];
  JointTorques(c, q, force, tau);
  MotorCurrents(c, tau, amps);
  double largest = 0;
  for (int i = 0; i < 3; ++i)
  {
    mA[i] = amps[i] * 1000.0;
    if (!std::isfinite(mA[i]))
    {
      return false;
    }
    largest = std::max(largest, std::fabs(mA[i]));
  }
  const bool scaled = largest > MaxCurrentMilliAmps;
  const double s = scaled ? MaxCurrentMilliAmps / largest : 1.0;
  for (int i = 0; i < 3; ++i)
  {
    const double v =
      std::clamp(std::round(mA[i] * s), -double(MaxCurrentMilliAmps), double(MaxCurrentMilliAmps));
    milliAmps[i] = int16_t(v);
  }
  return scaled;
}
} // namespace hss::haptic::woodenhaptics
