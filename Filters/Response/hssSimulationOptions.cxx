// The simulation's settings by key (Simulation::Set, hssSimulation.h): one
// table of key -> setter, each setter checking its value's type and range
// and saying what it expected. Scene files (hssSimulationScene.cxx) go
// through the same table.
#include "hssSimulation.h"
#include "hssSimulationKeys.h"

#include "hssParse.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>
#include <sstream>
#include <unordered_map>

namespace hss::response
{
std::string Lower(std::string s)
{
  for (char& c : s)
  {
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return s;
}

bool NumberList(const std::string& value, int n, double* out)
{
  std::stringstream ss(value);
  std::string item;
  int i = 0;
  while (std::getline(ss, item, ','))
  {
    item.erase(std::remove(item.begin(), item.end(), ' '), item.end());
    if (i >= n || !hss::ParseFiniteNumber(item, out[i]))
      return false;
    ++i;
  }
  return i == n;
}

namespace
{
bool ToBool(const std::string& v, bool& out)
{
  const std::string s = Lower(v);
  if (s == "1" || s == "true" || s == "on" || s == "yes")
  {
    out = true;
  }
  else if (s == "0" || s == "false" || s == "off" || s == "no")
  {
    out = false;
  }
  else
  {
    return false;
  }
  return true;
}
} // namespace

const char* DeformationName(DeformationResponse d)
{
  switch (d)
  {
    case DeformationResponse::Penalty:
      return "penalty";
    case DeformationResponse::Contact:
      return "contact";
    case DeformationResponse::Spring:
      return "spring";
  }
  return "unknown";
}

bool ParseDeformation(const std::string& s, DeformationResponse& d)
{
  const std::string l = Lower(s);
  if (l == "penalty")
    d = DeformationResponse::Penalty;
  else if (l == "contact" || l == "lcp")
    d = DeformationResponse::Contact;
  else if (l == "spring")
    d = DeformationResponse::Spring;
  else
    return false;
  return true;
}

const char* FeedbackName(FeedbackResponse f)
{
  switch (f)
  {
    case FeedbackResponse::Penalty:
      return "penalty";
    case FeedbackResponse::Deformable:
      return "deformable";
    case FeedbackResponse::Spring:
      return "spring";
  }
  return "unknown";
}

bool ParseFeedback(const std::string& s, FeedbackResponse& f)
{
  const std::string l = Lower(s);
  if (l == "penalty")
    f = FeedbackResponse::Penalty;
  else if (l == "deformable")
    f = FeedbackResponse::Deformable;
  else if (l == "spring")
    f = FeedbackResponse::Spring;
  else
    return false;
  return true;
}

namespace
{
constexpr const char* kUnknownKey = "unknown key";

using S = SimulationSettings;
/// Sets one key from its text; false with what it expected in `why`.
using Setter = std::function<bool(S&, const std::string&, std::string&)>;

bool Fail(std::string& why, const std::string& reason)
{
  why = reason;
  return false;
}

/// A finite number > 0 (positive) or >= 0.
template<typename Field>
Setter Number(Field field, bool positive)
{
  return [field, positive](S& s, const std::string& v, std::string& why)
  {
    double d = 0;
    if (!hss::ParseFiniteNumber(v, d) || (positive && !(d > 0)) || d < 0)
      return Fail(why, positive ? "expected a finite number > 0" : "expected a finite number >= 0");
    field(s) = d;
    return true;
  };
}
template<typename Field>
Setter Positive(Field field)
{
  return Number(field, true);
}
template<typename Field>
Setter NonNegative(Field field)
{
  return Number(field, false);
}

/// A finite number in [lo, hi]; `what` is the message.
template<typename Field>
Setter Range(Field field, double lo, double hi, const char* what)
{
  return [=](S& s, const std::string& v, std::string& why)
  {
    double d = 0;
    if (!hss::ParseFiniteNumber(v, d) || !(d >= lo && d <= hi))
      return Fail(why, what);
    field(s) = d;
    return true;
  };
}

/// A whole number in [lo, hi] ("expected an integer in lo..hi").
template<typename Field>
Setter Integer(Field field, int lo, int hi)
{
  return [=](S& s, const std::string& v, std::string& why)
  {
    double d = 0;
    if (!hss::ParseFiniteNumber(v, d) || d < lo || d > hi || d != std::floor(d))
      return Fail(why, "expected an integer in " + std::to_string(lo) + ".." + std::to_string(hi));
    field(s) = static_cast<int>(d);
    return true;
  };
}

template<typename Field>
Setter Flag(Field field)
{
  return [field](S& s, const std::string& v, std::string& why)
  {
    bool b = false;
    if (!ToBool(v, b))
      return Fail(why, "expected true or false");
    field(s) = b;
    return true;
  };
}

template<typename Field>
Setter Text(Field field)
{
  return [field](S& s, const std::string& v, std::string&)
  {
    field(s) = v;
    return true;
  };
}

/// A comma list; empty items are dropped.
std::vector<std::string> CommaList(const std::string& value)
{
  std::vector<std::string> out;
  std::stringstream ss(value);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty())
      out.push_back(item);
  return out;
}

#define HSS_FIELD(expr)                                                                            \
  [](S & s) -> auto&                                                                               \
  {                                                                                                \
    return s.expr;                                                                                 \
  }

bool SetStiffness(S& s, const std::string& v, std::string& why)
{
  double d = 0;
  if (!Positive([&d](S&) -> double& { return d; })(s, v, why))
    return false;
  if (!std::isfinite(10 * d)) // the volume stiffness it sets
    return Fail(why, "expected a finite number > 0, <= 1.79e307 (10x is the volume stiffness)");
  s.Tissue.DistanceStiffness = d;
  s.Tissue.VolumeStiffness = 10 * d;
  s.Tissue.AreaStiffness = d / 3;
  return true;
}

bool SetPreset(S& s, const std::string& v, std::string& why)
{
  if (Lower(v) != "clinical")
    return Fail(why, "the only preset is 'clinical'");
  s.Deformation = DeformationResponse::Contact;
  s.Feedback = FeedbackResponse::Spring;
  s.ForceMap.ForceThreshold = 2.0;
  s.ForceMap.Mapping = ForceMapping::A3Norm;
  return true;
}

bool SetBlade(S& s, const std::string& value, std::string& why)
{
  double v[6];
  if (!NumberList(value, 6, v))
    return Fail(why, "expected six finite numbers x0,y0,z0,x1,y1,z1 (m)");
  if (v[0] == v[3] && v[1] == v[4] && v[2] == v[5])
    return Fail(why, "expected a blade of non-zero length");
  std::copy(v, v + 6, s.Cut.Blade);
  s.Cut.HasBlade = true;
  return true;
}

/// Every key but the instrument's (hssSimulationInstrument.cxx), in lower case.
const std::unordered_map<std::string, Setter>& Keys()
{
  static const std::unordered_map<std::string, Setter> keys = []
  {
    std::unordered_map<std::string, Setter> k;
    k["data.dir"] = Text(HSS_FIELD(DataDir));
    k["meshes.organs"] = [](S& s, const std::string& v, std::string& why)
    {
      s.Organs = CommaList(v);
      return s.Organs.empty() ? Fail(why, "expected at least one organ") : true;
    };
    k["meshes.tool"] = Text(HSS_FIELD(Tool));
    k["meshes.attach_to"] = Text(HSS_FIELD(AttachTo));
    k["meshes.fixed_array"] = Text(HSS_FIELD(FixedArray));
    k["scene.scale"] = Positive(HSS_FIELD(Scale));

    k["tissue.stiffness"] = SetStiffness;
    k["tissue.distance_stiffness"] = NonNegative(HSS_FIELD(Tissue.DistanceStiffness));
    k["tissue.volume_stiffness"] = NonNegative(HSS_FIELD(Tissue.VolumeStiffness));
    k["tissue.area_stiffness"] = NonNegative(HSS_FIELD(Tissue.AreaStiffness));
    k["tissue.density"] = Positive(HSS_FIELD(Tissue.Density));
    k["tissue.damping"] = NonNegative(HSS_FIELD(Tissue.Damping));
    k["tissue.model"] = [](S& s, const std::string& v, std::string& why)
    {
      return hss::deform::ParseMaterialModel(v, s.Tissue.Model) ||
        Fail(why, "unknown tissue model: use teschner, corotational or neohookean");
    };
    k["tissue.youngs_modulus"] = k["tissue.young_modulus"] =
      Positive(HSS_FIELD(Tissue.YoungsModulus));
    k["tissue.poisson_ratio"] = [](S& s, const std::string& v, std::string& why)
    {
      double d = 0;
      if (!hss::ParseFiniteNumber(v, d) || !(d > -1.0) || !(d < 0.5))
        return Fail(why, "expected a Poisson's ratio in (-1, 0.5)");
      s.Tissue.PoissonRatio = d;
      return true;
    };
    k["tumour.stiffness_factor"] = Positive(HSS_FIELD(TumourStiffnessFactor));
    k["tumour.attach_stiffness"] = NonNegative(HSS_FIELD(AttachStiffness));

    k["integrator"] = k["integrator.method"] = [](S& s, const std::string& v, std::string& why)
    {
      return hss::deform::ParseIntegrator(v, s.Integrator.Method) ||
        Fail(why, "unknown integrator: use xpbd, implicit or verlet");
    };
    k["integrator.iterations"] = Integer(HSS_FIELD(Integrator.Iterations), 1, 10000);
    k["integrator.substeps"] = Integer(HSS_FIELD(Integrator.Substeps), 1, 10000);
    // XPBD's sweep: 1 serial, 0 as many as vtkSMPTools runs (same result).
    k["integrator.threads"] = Integer(HSS_FIELD(Integrator.Threads), 0, 256);
    k["integrator.tolerance"] = Positive(HSS_FIELD(Integrator.Tolerance));
    k["integrator.newton_iterations"] = Integer(HSS_FIELD(Integrator.NewtonIterations), 1, 1000);
    k["integrator.newton_tolerance"] = Positive(HSS_FIELD(Integrator.NewtonTolerance));

    k["response.preset"] = SetPreset;
    k["response.preprocessing"] = [](S& s, const std::string& v, std::string& why)
    {
      const std::string l = Lower(v);
      if (l != "backtracking" && l != "none")
        return Fail(why, "use backtracking or none");
      s.Preprocessing = l == "backtracking";
      return true;
    };
    k["response.step_amount"] = Integer(HSS_FIELD(Backtrack.StepAmount), 0, 60);
    k["response.epsilon"] = NonNegative(HSS_FIELD(Backtrack.Epsilon));
    k["response.deformation"] = [](S& s, const std::string& v, std::string& why)
    { return ParseDeformation(v, s.Deformation) || Fail(why, "use penalty, contact or spring"); };
    k["response.feedback"] = [](S& s, const std::string& v, std::string& why)
    { return ParseFeedback(v, s.Feedback) || Fail(why, "use penalty, deformable or spring"); };
    k["response.penalty_stiffness"] = Positive(HSS_FIELD(PenaltyStiffness));
    k["response.penalty_damping"] = NonNegative(HSS_FIELD(PenaltyDamping));
    k["response.spring_stiffness"] = Positive(HSS_FIELD(SpringStiffness));
    k["response.contact_iterations"] = [](S& s, const std::string& v, std::string& why)
    {
      double d = 0;
      if (!hss::ParseFiniteNumber(v, d) || d < 1 || d > 100000)
        return Fail(why, "expected an integer >= 1");
      s.ContactIterations = static_cast<int>(d);
      return true;
    };
    k["response.max_substep"] = NonNegative(HSS_FIELD(MaxSubstep));
    k["response.contact_tolerance"] = NonNegative(HSS_FIELD(ContactTolerance));

    k["force.threshold"] = Positive(HSS_FIELD(ForceMap.ForceThreshold));
    k["force.common_force"] = Positive(HSS_FIELD(ForceMap.CommonForce));
    k["force.mapping"] = [](S& s, const std::string& v, std::string& why)
    { return ParseForceMapping(v, s.ForceMap.Mapping) || Fail(why, "use A1, A2, A3 or A3Norm"); };

    k["tool.scripted"] = Flag(HSS_FIELD(ScriptedTool));
    k["tool.speed"] = NonNegative(HSS_FIELD(ToolSpeed));
    k["tool.travel"] = NonNegative(HSS_FIELD(ToolTravel));
    k["tool.trajectory"] = Text(HSS_FIELD(ToolTrajectory));
    k["device"] = [](S& s, const std::string& v, std::string& why)
    {
      const std::string l = Lower(v);
      if (l != "virtual" && l != "none")
        return Fail(why, "use virtual or none");
      s.Device = l;
      return true;
    };
    k["physics.rate_hz"] =
      Range(HSS_FIELD(PhysicsRateHz), 250, 2000, "expected a rate in 250..2000 Hz");
    k["physics.pin"] = Flag(HSS_FIELD(PinThreads));
    k["haptic.damping"] = NonNegative(HSS_FIELD(HapticDamping));
    k["haptic.server"] = [](S& s, const std::string& v, std::string&)
    {
      s.HapticServer = Lower(v) == "none" ? std::string() : v;
      return true;
    };

    k["cut.enabled"] = Flag(HSS_FIELD(Cut.Enabled));
    k["cut.mode"] = [](S& s, const std::string& v, std::string& why)
    {
      return hss::cut::ParseMode(Lower(v), s.Cut.Kernel.CutMode) ||
        Fail(why, "expected split or remove");
    };
    k["cut.fragments"] = [](S& s, const std::string& v, std::string& why)
    {
      const std::string l = Lower(v);
      if (l != "keep" && l != "remove")
        return Fail(why, "expected keep or remove");
      s.Cut.Kernel.RemoveFragments = l == "remove";
      return true;
    };
    k["cut.snap"] =
      Range(HSS_FIELD(Cut.Kernel.SnapFraction), 0, 0.45, "expected a number in [0, 0.45]");
    k["cut.min_dihedral"] =
      Range(HSS_FIELD(Cut.Kernel.MinDihedralDeg), 0, 30, "expected a number of degrees in [0, 30]");
    k["cut.organs"] = [](S& s, const std::string& v, std::string&)
    {
      s.Cut.Organs = CommaList(v);
      return true;
    };
    k["cut.blade"] = SetBlade;
    k["cut.local"] = Flag(HSS_FIELD(Cut.Local));
    k["cut.reserve"] = Positive(HSS_FIELD(Cut.Reserve));
    k["cut.start_force"] = NonNegative(HSS_FIELD(Cut.StartForce));
    k["cut.toughness"] = NonNegative(HSS_FIELD(Cut.Toughness));

    k["collision.method"] = [](S& s, const std::string& v, std::string& why)
    {
      hss::collision::Method m;
      if (!hss::collision::ParseMethod(v, m))
        return Fail(why, "use hierarchical, uniform or brute");
      s.CollisionMethod = v;
      return true;
    };
    // informative only
    k["name"] = k["description"] = [](S&, const std::string&, std::string&) { return true; };
    return k;
  }();
  return keys;
}
#undef HSS_FIELD

/// One setting by key into `s`; false with the reason in `why` (kUnknownKey
/// if the key is not a setting).
bool SetKey(S& s, const std::string& key, const std::string& value, std::string& why)
{
  const std::string k = Lower(key);
  const auto& keys = Keys();
  const auto it = keys.find(k);
  if (it != keys.end())
    return it->second(s, value, why);
  if (IsInstrumentKey(k))
    return SetInstrumentKey(s, k, value, why);
  return Fail(why, kUnknownKey);
}
} // namespace

bool IsSetting(const std::string& key, std::string& expected)
{
  SimulationSettings scratch;
  std::string why;
  if (SetKey(scratch, key, "", why))
  {
    expected = "a value";
    return true;
  }
  if (why == kUnknownKey)
  {
    return false;
  }
  const std::string prefix = "expected ";
  expected = why.compare(0, prefix.size(), prefix) == 0 ? why.substr(prefix.size())
                                                        : "a value (" + why + ")";
  return true;
}

bool IsShorthand(const std::string& key)
{
  const std::string k = Lower(key);
  return k == "response.preset" || k == "tissue.stiffness";
}

bool IsList(const std::string& key)
{
  const std::string k = Lower(key);
  return k == "meshes.organs" || k == "cut.organs" || k == "cut.blade" || IsInstrumentList(k);
}

namespace
{
bool EndsWithVtu(const std::string& name)
{
  const std::string ext = ".vtu";
  return name.size() >= ext.size() && Lower(name.substr(name.size() - ext.size())) == ext;
}
} // namespace

bool IsMeshPath(const std::string& name)
{
  return name.find('/') != std::string::npos || EndsWithVtu(name);
}

std::string MeshName(const std::string& name)
{
  if (!IsMeshPath(name))
    return name;
  const auto slash = name.find_last_of('/');
  std::string file = slash == std::string::npos ? name : name.substr(slash + 1);
  return EndsWithVtu(file) ? file.substr(0, file.size() - 4) : file;
}

bool Simulation::Set(const std::string& key, const std::string& value, std::string* error)
{
  std::string why;
  if (SetKey(this->S, key, value, why))
  {
    return true;
  }
  if (error)
  {
    *error = "setting " + key + "=" + value + ": " + why;
  }
  return false;
}
} // namespace hss::response
