#include "hssSimulation.h"

#include "hssCollisionKernel.h"
#include "hssCollisionVTK.h"

#include "vtkCellArray.h"
#include "vtkCellType.h"
#include "vtkDataArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkUnstructuredGrid.h"
#include "vtkXMLUnstructuredGridReader.h"
#include <vtk_jsoncpp.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <time.h>
#include <tuple>

namespace hss::response
{
using glm::dvec3;

namespace
{
using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b)
{
  return std::chrono::duration<double, std::milli>(b - a).count();
}

/// CPU time of the calling thread (ms): what a step costs on one core,
/// whatever else the machine runs.
double ThreadCpuMs()
{
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

std::string Lower(std::string s)
{
  for (char& c : s)
  {
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return s;
}

/// The whole of v (a NUL inside is not its end) as a finite number.
bool ToDouble(const std::string& v, double& out)
{
  char* end = nullptr;
  out = std::strtod(v.c_str(), &end);
  return end == v.c_str() + v.size() && !v.empty() && std::isfinite(out);
}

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

// Scene keys of the instrument and its ports (hssSimulationInstrument.cxx);
// keys in lower case.
bool IsInstrumentKey(const std::string& key);
bool IsInstrumentList(const std::string& key);
bool SetInstrumentKey(
  SimulationSettings& s, const std::string& key, const std::string& value, std::string& why);

namespace
{
constexpr const char* kUnknownKey = "unknown key";

/// One setting by key into `s`; false with the reason in `why` (kUnknownKey
/// if the key is not a setting).
bool SetKey(
  SimulationSettings& s, const std::string& key, const std::string& value, std::string& why)
{
  auto fail = [&](const std::string& reason)
  {
    why = reason;
    return false;
  };
  double d = 0;
  bool b = false;
  auto num = [&](double& target, bool positive)
  {
    if (!ToDouble(value, d) || (positive && !(d > 0)) || d < 0)
    {
      return fail(positive ? "expected a finite number > 0" : "expected a finite number >= 0");
    }
    target = d;
    return true;
  };
  const std::string k = Lower(key);
  if (k == "data.dir")
    s.DataDir = value;
  else if (k == "meshes.organs")
  {
    s.Organs.clear();
    std::stringstream ss(value);
    std::string item;
    while (std::getline(ss, item, ','))
    {
      if (!item.empty())
        s.Organs.push_back(item);
    }
    if (s.Organs.empty())
      return fail("expected at least one organ");
  }
  else if (k == "meshes.tool")
    s.Tool = value;
  else if (k == "meshes.attach_to")
    s.AttachTo = value;
  else if (k == "meshes.fixed_array")
    s.FixedArray = value;
  else if (k == "scene.scale")
    return num(s.Scale, true);
  else if (k == "tissue.stiffness")
  {
    if (!num(d, true))
      return false;
    if (!std::isfinite(10 * d)) // the volume stiffness it sets
      return fail("expected a finite number > 0, <= 1.79e307 (10x is the volume stiffness)");
    s.Tissue.DistanceStiffness = d;
    s.Tissue.VolumeStiffness = 10 * d;
    s.Tissue.AreaStiffness = d / 3;
  }
  else if (k == "tissue.distance_stiffness")
    return num(s.Tissue.DistanceStiffness, false);
  else if (k == "tissue.volume_stiffness")
    return num(s.Tissue.VolumeStiffness, false);
  else if (k == "tissue.area_stiffness")
    return num(s.Tissue.AreaStiffness, false);
  else if (k == "tissue.density")
    return num(s.Tissue.Density, true);
  else if (k == "tissue.damping")
    return num(s.Tissue.Damping, false);
  else if (k == "tissue.model")
  {
    if (!hss::deform::ParseMaterialModel(value, s.Tissue.Model))
      return fail("unknown tissue model: use teschner, corotational or neohookean");
  }
  else if (k == "tissue.youngs_modulus" || k == "tissue.young_modulus")
    return num(s.Tissue.YoungsModulus, true);
  else if (k == "tissue.poisson_ratio")
  {
    if (!ToDouble(value, d) || !(d > -1.0) || !(d < 0.5))
      return fail("expected a Poisson's ratio in (-1, 0.5)");
    s.Tissue.PoissonRatio = d;
  }
  else if (k == "tumour.stiffness_factor")
    return num(s.TumourStiffnessFactor, true);
  else if (k == "tumour.attach_stiffness")
    return num(s.AttachStiffness, false);
  else if (k == "integrator" || k == "integrator.method")
  {
    if (!hss::deform::ParseIntegrator(value, s.Integrator.Method))
      return fail("unknown integrator: use xpbd, implicit or verlet");
  }
  else if (k == "integrator.iterations" || k == "integrator.substeps")
  {
    if (!ToDouble(value, d) || d < 1 || d > 10000 || d != std::floor(d))
      return fail("expected an integer in 1..10000");
    (k == "integrator.iterations" ? s.Integrator.Iterations : s.Integrator.Substeps) =
      static_cast<int>(d);
  }
  else if (k == "integrator.threads")
  {
    // XPBD's sweep: 1 serial, 0 as many as vtkSMPTools runs (same result).
    if (!ToDouble(value, d) || d < 0 || d > 256 || d != std::floor(d))
      return fail("expected an integer in 0..256");
    s.Integrator.Threads = static_cast<int>(d);
  }
  else if (k == "integrator.tolerance")
    return num(s.Integrator.Tolerance, true);
  else if (k == "integrator.newton_iterations")
  {
    if (!ToDouble(value, d) || d < 1 || d > 1000 || d != std::floor(d))
      return fail("expected an integer in 1..1000");
    s.Integrator.NewtonIterations = static_cast<int>(d);
  }
  else if (k == "integrator.newton_tolerance")
    return num(s.Integrator.NewtonTolerance, true);
  else if (k == "response.preset")
  {
    if (Lower(value) != "clinical")
      return fail("the only preset is 'clinical'");
    s.Deformation = DeformationResponse::Contact;
    s.Feedback = FeedbackResponse::Spring;
    s.ForceMap.ForceThreshold = 2.0;
    s.ForceMap.Mapping = ForceMapping::A3Norm;
  }
  else if (k == "response.preprocessing")
  {
    const std::string l = Lower(value);
    if (l != "backtracking" && l != "none")
      return fail("use backtracking or none");
    s.Preprocessing = l == "backtracking";
  }
  else if (k == "response.step_amount")
  {
    if (!ToDouble(value, d) || d < 0 || d > 60 || d != std::floor(d))
      return fail("expected an integer in 0..60");
    s.Backtrack.StepAmount = static_cast<int>(d);
  }
  else if (k == "response.epsilon")
    return num(s.Backtrack.Epsilon, false);
  else if (k == "response.deformation")
  {
    if (!ParseDeformation(value, s.Deformation))
      return fail("use penalty, contact or spring");
  }
  else if (k == "response.feedback")
  {
    if (!ParseFeedback(value, s.Feedback))
      return fail("use penalty, deformable or spring");
  }
  else if (k == "response.penalty_stiffness")
    return num(s.PenaltyStiffness, true);
  else if (k == "response.penalty_damping")
    return num(s.PenaltyDamping, false);
  else if (k == "response.spring_stiffness")
    return num(s.SpringStiffness, true);
  else if (k == "response.contact_iterations")
  {
    if (!ToDouble(value, d) || d < 1 || d > 100000)
      return fail("expected an integer >= 1");
    s.ContactIterations = static_cast<int>(d);
  }
  else if (k == "response.max_substep")
    return num(s.MaxSubstep, false);
  else if (k == "response.contact_tolerance")
    return num(s.ContactTolerance, false);
  else if (k == "force.threshold")
    return num(s.ForceMap.ForceThreshold, true);
  else if (k == "force.common_force")
    return num(s.ForceMap.CommonForce, true);
  else if (k == "force.mapping")
  {
    if (!ParseForceMapping(value, s.ForceMap.Mapping))
      return fail("use A1, A2, A3 or A3Norm");
  }
  else if (k == "tool.scripted")
  {
    if (!ToBool(value, b))
      return fail("expected true or false");
    s.ScriptedTool = b;
  }
  else if (k == "tool.speed")
    return num(s.ToolSpeed, false);
  else if (k == "tool.travel")
    return num(s.ToolTravel, false);
  else if (k == "device")
  {
    const std::string l = Lower(value);
    if (l != "virtual" && l != "none")
      return fail("use virtual or none");
    s.Device = l;
  }
  else if (k == "physics.rate_hz")
  {
    if (!ToDouble(value, d) || !(d >= 250 && d <= 2000))
      return fail("expected a rate in 250..2000 Hz");
    s.PhysicsRateHz = d;
  }
  else if (k == "physics.pin")
  {
    if (!ToBool(value, b))
      return fail("expected true or false");
    s.PinThreads = b;
  }
  else if (k == "haptic.damping")
    return num(s.HapticDamping, false);
  else if (k == "haptic.server")
  {
    s.HapticServer = Lower(value) == "none" ? std::string() : value;
  }
  else if (k == "cut.enabled")
  {
    if (!ToBool(value, b))
      return fail("expected true or false");
    s.Cut.Enabled = b;
  }
  else if (k == "cut.mode")
  {
    if (!hss::cut::ParseMode(Lower(value), s.Cut.Kernel.CutMode))
      return fail("expected split or remove");
  }
  else if (k == "cut.fragments")
  {
    const std::string v = Lower(value);
    if (v != "keep" && v != "remove")
      return fail("expected keep or remove");
    s.Cut.Kernel.RemoveFragments = v == "remove";
  }
  else if (k == "cut.snap")
  {
    if (!ToDouble(value, d) || d < 0 || d > 0.45)
      return fail("expected a number in [0, 0.45]");
    s.Cut.Kernel.SnapFraction = d;
  }
  else if (k == "cut.min_dihedral")
  {
    if (!ToDouble(value, d) || d < 0 || d > 30)
      return fail("expected a number of degrees in [0, 30]");
    s.Cut.Kernel.MinDihedralDeg = d;
  }
  else if (k == "cut.organs")
  {
    s.Cut.Organs.clear();
    std::stringstream ss(value);
    std::string item;
    while (std::getline(ss, item, ','))
      if (!item.empty())
        s.Cut.Organs.push_back(item);
  }
  else if (k == "cut.blade")
  {
    std::stringstream ss(value);
    std::string item;
    int n = 0;
    double v[6];
    while (std::getline(ss, item, ','))
    {
      item.erase(
        std::remove_if(item.begin(), item.end(), [](char c) { return c == ' '; }), item.end());
      if (n >= 6 || !ToDouble(item, v[n]))
        return fail("expected six finite numbers x0,y0,z0,x1,y1,z1 (m)");
      ++n;
    }
    if (n != 6)
      return fail("expected six finite numbers x0,y0,z0,x1,y1,z1 (m)");
    if (v[0] == v[3] && v[1] == v[4] && v[2] == v[5])
      return fail("expected a blade of non-zero length");
    std::copy(v, v + 6, s.Cut.Blade);
    s.Cut.HasBlade = true;
  }
  else if (k == "cut.local")
  {
    if (!ToBool(value, b))
      return fail("expected true or false");
    s.Cut.Local = b;
  }
  else if (k == "cut.reserve")
    return num(s.Cut.Reserve, true);
  else if (k == "cut.start_force")
    return num(s.Cut.StartForce, false);
  else if (k == "cut.toughness")
    return num(s.Cut.Toughness, false);
  else if (k == "collision.method")
  {
    hss::collision::Method m;
    if (!hss::collision::ParseMethod(value, m))
      return fail("use hierarchical, uniform or brute");
    s.CollisionMethod = value;
  }
  else if (IsInstrumentKey(k))
    return SetInstrumentKey(s, k, value, why);
  else if (k == "name" || k == "description")
  {
    // informative only
  }
  else
  {
    return fail(kUnknownKey);
  }
  return true;
}

/// Whether `key` is a setting; if it is, what its value must be in `expected`.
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

/// Keys that set several others: applied before every other key of a scene
/// file, so that the explicit keys win whatever their order in the file.
bool IsShorthand(const std::string& key)
{
  const std::string k = Lower(key);
  return k == "response.preset" || k == "tissue.stiffness";
}

/// Keys whose value is a list: a JSON array of scalars is a comma list.
bool IsList(const std::string& key)
{
  const std::string k = Lower(key);
  return k == "meshes.organs" || k == "cut.organs" || k == "cut.blade" || IsInstrumentList(k);
}

const char* TypeName(const Json::Value& v)
{
  switch (v.type())
  {
    case Json::nullValue:
      return "null";
    case Json::intValue:
    case Json::uintValue:
    case Json::realValue:
      return "a number";
    case Json::stringValue:
      return "a string";
    case Json::booleanValue:
      return "a boolean";
    case Json::arrayValue:
      return "an array";
    case Json::objectValue:
      return "an object";
  }
  return "an unknown JSON type";
}

/// A string, number or boolean as Set() text; false for other types.
bool ScalarText(const Json::Value& v, std::string& out)
{
  switch (v.type())
  {
    case Json::intValue:
    case Json::uintValue:
    case Json::stringValue:
      out = v.asString();
      return true;
    case Json::booleanValue:
      out = v.asBool() ? "true" : "false";
      return true;
    case Json::realValue:
    {
      std::ostringstream os;
      os.precision(17);
      os << v.asDouble();
      out = os.str();
      return true;
    }
    default:
      return false;
  }
}

struct SceneItem
{
  std::string Key, Value;
  const char* Found; ///< JSON type of the value, for messages
};

/// The leaves of a scene file as Set() keys: nested objects are dotted keys,
/// arrays of scalars are comma lists (list keys only). Any other JSON type
/// in any place is a named error (the key, what was found, what was
/// expected); nothing here throws.
bool Flatten(
  const Json::Value& v, const std::string& prefix, std::vector<SceneItem>& out, std::string& error)
{
  std::string expected;
  if (v.isObject())
  {
    // "integrator" is both a setting (the method) and the group integrator.*.
    if (!prefix.empty() && Lower(prefix) != "integrator" && IsSetting(prefix, expected))
    {
      error = prefix + ": found an object, expected " + expected;
      return false;
    }
    for (const auto& name : v.getMemberNames())
    {
      if (!Flatten(v[name], prefix.empty() ? name : prefix + "." + name, out, error))
        return false;
    }
    return true;
  }
  if (v.isNull())
  {
    error = prefix + ": found null, expected " +
      (IsSetting(prefix, expected) ? expected : std::string("a value or an object of settings"));
    return false;
  }
  std::string text;
  if (v.isArray())
  {
    if (!IsList(prefix) && IsSetting(prefix, expected))
    {
      error = prefix + ": found an array, expected a single value (only meshes.organs is a list)";
      return false;
    }
    for (Json::ArrayIndex i = 0; i < v.size(); ++i)
    {
      std::string item;
      if (!ScalarText(v[i], item))
      {
        error = prefix + "[" + std::to_string(i) + "]: found " + TypeName(v[i]) +
          ", expected a string, number or boolean";
        return false;
      }
      text += (i ? "," : "") + item;
    }
  }
  else if (!ScalarText(v, text))
  {
    error = prefix + ": found " + TypeName(v) + ", expected a value";
    return false;
  }
  out.push_back({ prefix, text, TypeName(v) });
  return true;
}
} // namespace

Simulation::Simulation() = default;
Simulation::~Simulation() = default;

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

bool Simulation::LoadScene(const std::string& path, std::string* error)
{
  std::ifstream in(path);
  if (!in)
  {
    if (error)
      *error = "cannot open scene file " + path;
    return false;
  }
  Json::Value root;
  Json::CharReaderBuilder builder;
  std::string errs;
  bool parsed = false;
  try
  {
    parsed = Json::parseFromStream(builder, in, &root, &errs);
  }
  catch (const std::exception& e) // e.g. nesting deeper than the parser's limit
  {
    errs = e.what();
  }
  if (!parsed || !root.isObject())
  {
    if (error)
      *error = "scene file " + path + " is not a JSON object: " + errs;
    return false;
  }
  std::vector<SceneItem> items;
  std::string msg;
  if (!Flatten(root, "", items, msg))
  {
    if (error)
      *error = path + ": " + msg;
    return false;
  }
  // Shorthands (response.preset, tissue.stiffness) first: the keys they set
  // are overridden by explicit keys of the same file, whatever the order.
  std::stable_partition(
    items.begin(), items.end(), [](const SceneItem& item) { return IsShorthand(item.Key); });
  for (const SceneItem& item : items)
  {
    if (!this->Set(item.Key, item.Value, &msg))
    {
      if (error)
        *error = path + ": " + msg + " (found " + item.Found + ")";
      return false;
    }
  }
  if (!this->S.DataDir.empty() && this->S.DataDir[0] != '/')
  {
    const auto slash = path.find_last_of('/');
    const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
    this->S.DataDir = dir + "/" + this->S.DataDir;
  }
  return true;
}

void Simulation::AddOrgan(const std::string& name, const std::vector<double>& points,
  const std::vector<std::int64_t>& tets, const std::vector<std::uint8_t>& fixed)
{
  Organ o;
  o.Name = name;
  o.Points = points;
  o.Tets = tets;
  o.Fixed = fixed;
  this->Organs.push_back(std::move(o));
}

void Simulation::SetTool(const std::vector<double>& points, const std::vector<std::int64_t>& tets)
{
  this->ToolPointsIn = points;
  this->ToolTets = tets;
}

bool Simulation::LoadMesh(const std::string& name, std::vector<double>& pts,
  std::vector<std::int64_t>& tets, std::vector<std::uint8_t>* fixed, std::string* error)
{
  const std::string file =
    (this->S.DataDir.empty() ? std::string(".") : this->S.DataDir) + "/" + name + ".vtu";
  std::ifstream probe(file);
  if (!probe)
  {
    if (error)
      *error =
        "mesh '" + name + "' not found: " + file + " (run `hss data --out DIR`, set data.dir)";
    return false;
  }
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName(file.c_str());
  reader->Update();
  vtkUnstructuredGrid* g = reader->GetOutput();
  std::string why;
  if (!hss::collision::CopyGridTets(g, pts, tets, why))
  {
    if (error)
      *error = "mesh file " + file + ": " + why;
    return false;
  }
  if (fixed)
  {
    fixed->assign(g->GetNumberOfPoints(), 0);
    if (vtkDataArray* a = g->GetPointData()->GetArray(this->S.FixedArray.c_str()))
    {
      for (vtkIdType i = 0; i < g->GetNumberOfPoints(); ++i)
        (*fixed)[i] = a->GetComponent(i, 0) != 0;
    }
  }
  return true;
}

namespace
{
double AverageEdge(const std::vector<double>& p, const std::vector<std::int64_t>& t)
{
  double sum = 0;
  std::int64_t n = 0;
  for (size_t i = 0; i + 3 < t.size(); i += 4)
  {
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b)
      {
        const double* x = &p[3 * t[i + a]];
        const double* y = &p[3 * t[i + b]];
        sum += std::sqrt((x[0] - y[0]) * (x[0] - y[0]) + (x[1] - y[1]) * (x[1] - y[1]) +
          (x[2] - y[2]) * (x[2] - y[2]));
        ++n;
      }
  }
  return n ? sum / n : 0.0;
}
} // namespace

bool Simulation::Initialize(std::string* error)
{
  auto fail = [&](const std::string& m)
  {
    this->Error = m;
    if (error)
      *error = m;
    return false;
  };
  if (this->Initialized)
    return fail("simulation already initialised");
  std::string msg;
  if (this->Organs.empty())
  {
    for (const std::string& name : this->S.Organs)
    {
      Organ o;
      o.Name = name;
      if (!this->LoadMesh(name, o.Points, o.Tets, &o.Fixed, &msg))
        return fail(msg);
      this->Organs.push_back(std::move(o));
    }
  }
  if (this->ToolTets.empty() &&
    !this->LoadMesh(this->S.Tool, this->ToolPointsIn, this->ToolTets, nullptr, &msg))
    return fail(msg);
  const double sc = this->S.Scale;
  for (Organ& o : this->Organs)
    for (double& v : o.Points)
      v *= sc;
  for (double& v : this->ToolPointsIn)
    v *= sc;
  // Organs: one model; the first organ has the tissue material, the others
  // are stiffer (tumour) and attached to AttachTo by springs.
  for (size_t i = 0; i < this->Organs.size(); ++i)
  {
    Organ& o = this->Organs[i];
    hss::deform::Material m = this->S.Tissue;
    if (i > 0)
    {
      m.DistanceStiffness *= this->S.TumourStiffnessFactor;
      m.VolumeStiffness *= this->S.TumourStiffnessFactor;
      m.AreaStiffness *= this->S.TumourStiffnessFactor;
    }
    const std::int64_t n = static_cast<std::int64_t>(o.Points.size() / 3);
    if (!o.Fixed.empty() && static_cast<std::int64_t>(o.Fixed.size()) != n)
      return fail("organ " + o.Name + ": fixed flags do not match its points");
    o.Body = this->Model.AddBody(o.Points.data(), n, o.Tets.data(),
      static_cast<std::int64_t>(o.Tets.size() / 4), m, o.Fixed.empty() ? nullptr : o.Fixed.data());
    const auto& cut = this->S.Cut;
    if (cut.Enabled &&
      (cut.Organs.empty() ||
        std::find(cut.Organs.begin(), cut.Organs.end(), o.Name) != cut.Organs.end()))
    {
      // Room for the points cuts make (hssSimulationCut.cxx).
      this->Model.ReserveBodyPoints(
        o.Body, std::max<std::int64_t>(64, static_cast<std::int64_t>(cut.Reserve * n)));
      o.Cutter.reset(new hss::cut::TetCutter);
    }
  }
  this->OrganEdge = AverageEdge(this->Organs[0].Points, this->Organs[0].Tets);
  {
    dvec3 lo(1e300), hi(-1e300);
    for (const dvec3& x : this->Model.Positions())
    {
      lo = glm::min(lo, x);
      hi = glm::max(hi, x);
    }
    this->SceneSize = this->Model.GetNumberOfPoints() ? glm::length(hi - lo) : 0.0;
  }
  int attachBody = -1;
  for (const Organ& o : this->Organs)
    if (o.Name == this->S.AttachTo)
      attachBody = o.Body;
  if (attachBody >= 0)
  {
    const Organ& host = this->Organs[attachBody];
    const double reach = this->OrganEdge;
    const double k = this->S.AttachStiffness > 0 ? this->S.AttachStiffness
                                                 : this->S.Tissue.DistanceStiffness * reach * 4;
    for (const Organ& o : this->Organs)
    {
      if (o.Body == attachBody)
        continue;
      for (size_t v = 0; v < o.Points.size() / 3; ++v)
      {
        double best = 1e300;
        std::int64_t bestId = -1;
        for (size_t h = 0; h < host.Points.size() / 3; ++h)
        {
          double d2 = 0;
          for (int c = 0; c < 3; ++c)
            d2 += (o.Points[3 * v + c] - host.Points[3 * h + c]) *
              (o.Points[3 * v + c] - host.Points[3 * h + c]);
          if (d2 < best)
            best = d2, bestId = static_cast<std::int64_t>(h);
        }
        if (bestId >= 0 && std::sqrt(best) <= reach)
        {
          this->Model.AddAttachment(this->Model.BodyOffset(o.Body) + static_cast<std::int64_t>(v),
            this->Model.BodyOffset(attachBody) + bestId, k);
        }
      }
    }
  }
  if (!this->Model.Finalize(&msg))
    return fail(msg);
  this->Model.SetSettings(this->S.Integrator);
  for (Organ& o : this->Organs)
  {
    o.GlobalTets = o.Tets;
    for (auto& id : o.GlobalTets)
      id += this->Model.BodyOffset(o.Body);
    o.Query.reset(new SurfaceQuery);
  }
  // Tool: rigid, local frame = its mesh; surface from a throw-away model.
  const std::int64_t nt = static_cast<std::int64_t>(this->ToolPointsIn.size() / 3);
  for (std::int64_t t : this->ToolTets)
    if (t < 0 || t >= nt)
      return fail(
        "tool tet references point " + std::to_string(t) + " outside 0.." + std::to_string(nt - 1));
  dvec3 centre(0.0);
  for (std::int64_t i = 0; i < nt; ++i)
    centre += dvec3(
      this->ToolPointsIn[3 * i], this->ToolPointsIn[3 * i + 1], this->ToolPointsIn[3 * i + 2]);
  centre /= std::max<std::int64_t>(1, nt);
  this->ToolLocal.resize(nt);
  for (std::int64_t i = 0; i < nt; ++i)
    this->ToolLocal[i] = dvec3(this->ToolPointsIn[3 * i], this->ToolPointsIn[3 * i + 1],
                           this->ToolPointsIn[3 * i + 2]) -
      centre;
  {
    hss::deform::TetModel toolModel;
    toolModel.AddBody(this->ToolPointsIn.data(), nt, this->ToolTets.data(),
      static_cast<std::int64_t>(this->ToolTets.size() / 4), hss::deform::Material());
    if (!toolModel.Finalize(&msg))
      return fail("tool: " + msg);
    this->ToolSurface = toolModel.BodySurface(0);
  }
  this->ToolEdge = AverageEdge(this->ToolPointsIn, this->ToolTets);
  double toolRadius = 0;
  for (const dvec3& p : this->ToolLocal)
    toolRadius = std::max(toolRadius, glm::length(p));
  this->NearMargin = std::max(4 * this->OrganEdge, toolRadius);
  this->NearValid = false;
  this->ToolQuery.reset(new SurfaceQuery);
  this->ToolQuery->Build(this->ToolLocal.data(), this->ToolTets.data(),
    static_cast<std::int64_t>(this->ToolTets.size() / 4), this->ToolSurface, this->ToolEdge);
  this->Tolerance = this->S.ContactTolerance > 0 ? this->S.ContactTolerance : 1e-3 * this->ToolEdge;
  // Scripted path: from the tool's mesh position toward the nearest organ point.
  this->ToolStart = this->ToolPos = this->ToolPrev = this->ToolTarget = centre;
  double best = 1e300;
  dvec3 nearest = centre;
  for (const dvec3& x : this->Model.Positions())
  {
    const double d = glm::length(x - centre);
    if (d < best)
      best = d, nearest = x;
  }
  this->ToolDir = best > 0 && best < 1e300 ? (nearest - centre) / best : dvec3(0, 0, -1);
  this->ToolWorld.resize(nt);
  for (std::int64_t i = 0; i < nt; ++i)
    this->ToolWorld[i] = this->ToolLocal[i] + this->ToolPos;
  this->ToolPrevWorld = this->ToolWorld;
  this->ToolFree = this->ToolWorld;
  this->OrganHit.assign(this->Model.GetNumberOfPoints(), 0);
  this->ContactForce.assign(this->Model.GetNumberOfPoints(), dvec3(0.0));
  this->ForceTouched.clear();
  this->ToolHit.assign(nt, 0);
  this->ToolSurfaceMask = hss::collision::SurfaceVertexMask(
    this->ToolTets.data(), static_cast<std::int64_t>(this->ToolTets.size() / 4), nt);
  for (Organ& o : this->Organs)
    o.SurfaceMask = hss::collision::SurfaceVertexMask(o.Tets.data(),
      static_cast<std::int64_t>(o.Tets.size() / 4), static_cast<std::int64_t>(o.Points.size() / 3));
  this->OrganFree.resize(this->Model.GetNumberOfPoints());
  for (size_t i = 0; i < this->OrganFree.size(); ++i)
    this->OrganFree[i] = this->Model.Positions()[i] - this->ToolPos;
  // Detector: tool vs organs only.
  this->Detector.reset(new hss::collision::Detector);
  hss::collision::Settings ds;
  hss::collision::ParseMethod(this->S.CollisionMethod, ds.Algorithm);
  ds.SelfCollision = false;
  ds.Threaded = false;
  this->Detector->SetSettings(ds);
  const int no = static_cast<int>(this->Organs.size());
  for (int a = 0; a < no; ++a)
    for (int b = 0; b < no; ++b)
      if (a != b)
        this->Detector->SetPairEnabled(a, b, false);
  if (!this->InitializeCutting(msg) || !this->InitializeInstrument(msg))
    return fail(msg);
  this->InitialEnergy = this->GetEnergy();
  this->TotalMass = 0;
  for (double m : this->Model.Masses())
    this->TotalMass += m;
  this->Initialized = true;
  return true;
}

void Simulation::SetExternalContacts(
  const std::vector<hss::collision::Contact>& contacts, const std::vector<double>& positions)
{
  this->External = contacts;
  this->ExternalPositions = positions;
  this->HasExternal = true;
}

bool Simulation::CheckExternalContacts(const glm::dvec3& toolPos, std::string& error) const
{
  const int no = static_cast<int>(this->Organs.size());
  const std::int64_t nu = static_cast<std::int64_t>(this->ToolLocal.size());
  const auto& X = this->Model.Positions();
  const size_t n = this->External.size();
  if (!this->ExternalPositions.empty() && this->ExternalPositions.size() != 3 * n)
  {
    error = "external contacts: " + std::to_string(this->ExternalPositions.size() / 3) +
      " positions for " + std::to_string(n) + " contacts";
    return false;
  }
  // Where object `o`'s vertex `v` is in the state the next step detects on.
  auto point = [&](int o, std::int64_t v)
  {
    return o < no ? X[this->Model.BodyOffset(this->Organs[o].Body) + v]
                  : this->ToolLocal[v] + toolPos;
  };
  auto points = [&](int o)
  { return o < no ? this->Model.BodyNumberOfPoints(this->Organs[o].Body) : nu; };
  auto tets = [&](int o)
  {
    return static_cast<std::int64_t>(
      (o < no ? this->Organs[o].Tets.size() : this->ToolTets.size()) / 4);
  };
  auto tet = [&](int o, std::int64_t t)
  { return o < no ? &this->Organs[o].Tets[4 * t] : &this->ToolTets[4 * t]; };
  const double tol = 1e-6 * std::max(this->SceneSize, 1e-300);
  auto str = [](const dvec3& p)
  {
    std::ostringstream os;
    os.precision(9);
    os << '(' << p.x << ", " << p.y << ", " << p.z << ')';
    return os.str();
  };
  for (size_t i = 0; i < n; ++i)
  {
    const auto& c = this->External[i];
    const std::string at = "external contact " + std::to_string(i) + ": ";
    for (const auto& [o, name] : { std::pair<int, const char*>{ c.VertexObject, "vertex object" },
           std::pair<int, const char*>{ c.TetObject, "tet object" } })
      if (o < 0 || o > no)
      {
        error = at + name + " " + std::to_string(o) + " out of range 0.." + std::to_string(no) +
          " (objects: the organs in order, then the tool)";
        return false;
      }
    if (c.VertexId < 0 || c.VertexId >= points(c.VertexObject))
    {
      error = at + "vertex id " + std::to_string(c.VertexId) + " out of range 0.." +
        std::to_string(points(c.VertexObject) - 1) + " of object " + std::to_string(c.VertexObject);
      return false;
    }
    if (c.TetId < 0 || c.TetId >= tets(c.TetObject))
    {
      error = at + "tet id " + std::to_string(c.TetId) + " out of range 0.." +
        std::to_string(tets(c.TetObject) - 1) + " of object " + std::to_string(c.TetObject);
      return false;
    }
    const dvec3 x = point(c.VertexObject, c.VertexId);
    if (!this->ExternalPositions.empty())
    {
      const dvec3 p(this->ExternalPositions[3 * i], this->ExternalPositions[3 * i + 1],
        this->ExternalPositions[3 * i + 2]);
      if (!(glm::length(p - x) <= tol))
      {
        error = at + "vertex " + std::to_string(c.VertexId) + " of object " +
          std::to_string(c.VertexObject) + " is at " + str(p) + " in the contacts but at " +
          str(x) + " in the simulation (contacts of another state or object order?)";
        return false;
      }
    }
    double sum = 0;
    bool ok = true;
    dvec3 q(0.0);
    const std::int64_t* t = tet(c.TetObject, c.TetId);
    for (int k = 0; k < 4; ++k)
    {
      ok = ok && std::isfinite(c.Barycentric[k]) && c.Barycentric[k] >= -1e-6;
      sum += c.Barycentric[k];
      q += c.Barycentric[k] * point(c.TetObject, t[k]);
    }
    if (!ok || !(std::fabs(sum - 1) <= 1e-6))
    {
      error = at + "barycentric coordinates are not finite, non-negative and summing to 1";
      return false;
    }
    if (!(glm::length(q - x) <= tol))
    {
      error = at + "vertex " + std::to_string(c.VertexId) + " of object " +
        std::to_string(c.VertexObject) + " at " + str(x) + " is not at its barycentric point " +
        str(q) + " of tet " + std::to_string(c.TetId) + " of object " +
        std::to_string(c.TetObject) + " (contacts of another state?)";
      return false;
    }
  }
  return true;
}

void Simulation::SetToolTarget(const double p[3])
{
  this->S.ScriptedTool = false;
  this->ToolTarget = dvec3(p[0], p[1], p[2]);
}

void Simulation::Preprocess()
{
  this->Contacts.clear();
  const int no = static_cast<int>(this->Organs.size());
  const auto& X = this->Model.Positions();
  const auto& invm = this->Model.InverseMasses();
  const std::int64_t nv = this->Model.GetNumberOfPoints();
  const std::int64_t nu = static_cast<std::int64_t>(this->ToolWorld.size());
  // Region of interest: the tool's swept box and the last collision-free
  // positions of its vertices (where their backtracking starts), grown by
  // two organ cells.
  dvec3 lo(1e300), hi(-1e300);
  for (std::int64_t i = 0; i < nu; ++i)
  {
    lo = glm::min(lo, glm::min(this->ToolWorld[i], this->ToolPrevWorld[i]));
    hi = glm::max(hi, glm::max(this->ToolWorld[i], this->ToolPrevWorld[i]));
    lo = glm::min(lo, this->ToolFree[i]);
    hi = glm::max(hi, this->ToolFree[i]);
  }
  const dvec3 grow(2 * this->OrganEdge);
  lo -= grow;
  hi += grow;
  this->UpdateNearRegion(lo, hi);

  // Detection: tool vs organs. Every object moved (the organs deform, the
  // tool is driven), so each gets this step's version; the detector then
  // hashes only the tets the other objects can reach.
  ++this->Version;
  this->Objects.resize(no + 1);
  for (int i = 0; i < no; ++i)
  {
    const Organ& o = this->Organs[i];
    hss::collision::Object& ob = this->Objects[i];
    ob.Points = &X[this->Model.BodyOffset(o.Body)].x;
    ob.NumberOfPoints = this->Model.BodyNumberOfPoints(o.Body);
    ob.Tets = o.NearTets.data();
    ob.NumberOfTets = static_cast<std::int64_t>(o.NearTets.size() / 4);
    ob.Version = this->Version;
    ob.QueryMask = o.NearMask.data();
  }
  hss::collision::Object& tool = this->Objects[no];
  tool.Points = &this->ToolWorld[0].x;
  tool.NumberOfPoints = nu;
  tool.Tets = this->ToolTets.data();
  tool.NumberOfTets = static_cast<std::int64_t>(this->ToolTets.size() / 4);
  tool.Version = this->ToolPos == this->ToolPrev ? this->ToolVersion : ++this->ToolVersion;
  tool.QueryMask = this->ToolSurfaceMask.data();
  auto t0 = Clock::now();
  this->Stats.ExternalContacts = this->HasExternal;
  if (this->HasExternal)
  {
    // Contacts from elsewhere (checked by Step): only tool-organ pairs and
    // surface vertices, as the own detection queries them, in its order.
    this->Found.clear();
    for (const auto& c : this->External)
    {
      const bool organVertex = c.VertexObject < no && c.TetObject == no &&
        this->Organs[c.VertexObject].SurfaceMask[c.VertexId];
      const bool toolVertex =
        c.VertexObject == no && c.TetObject < no && this->ToolSurfaceMask[c.VertexId];
      if (organVertex || toolVertex)
        this->Found.push_back(c);
    }
    std::sort(this->Found.begin(), this->Found.end(),
      [](const hss::collision::Contact& a, const hss::collision::Contact& b)
      {
        return std::tie(a.VertexObject, a.VertexId, a.TetObject, a.TetId) <
          std::tie(b.VertexObject, b.VertexId, b.TetObject, b.TetId);
      });
    this->ClearExternalContacts();
  }
  else
  {
    const auto status = this->Detector->Detect(this->Objects, this->Found);
    if (!status.Ok)
    {
      this->Error = "collision detection: " + status.Message;
      this->Found.clear();
    }
  }
  auto t1 = Clock::now();
  this->Stats.DetectMs = Ms(t0, t1);
  // Hit flags (reset below through the lists): contacts come sorted by
  // object and vertex, so the lists are sorted and unique.
  this->OrganHitList.clear();
  this->ToolHitList.clear();
  for (const auto& c : this->Found)
  {
    if (c.VertexObject < no && c.TetObject == no)
    {
      const std::int64_t v = this->Model.BodyOffset(this->Organs[c.VertexObject].Body) + c.VertexId;
      if (invm[v] > 0 && !this->OrganHit[v])
      {
        this->OrganHit[v] = 1;
        this->OrganHitList.push_back(v);
      }
    }
    else if (c.VertexObject == no && c.TetObject < no && !this->ToolHit[c.VertexId])
    {
      this->ToolHit[c.VertexId] = 1;
      this->ToolHitList.push_back(c.VertexId);
    }
  }
  auto organContact = [&](std::int64_t v, bool requireHit)
  {
    const dvec3 now = X[v] - this->ToolPos;
    BacktrackResult r;
    if (this->S.Preprocessing)
      r = Backtrack(*this->ToolQuery, this->OrganFree[v], now, this->S.Backtrack);
    else
    {
      r.Hit = this->ToolQuery->Nearest(now, r.Face, r.Bary);
      if (r.Hit)
      {
        r.Normal = this->ToolQuery->Normal(r.Face);
        r.Point = this->ToolQuery->SurfacePoint(r.Face, r.Bary);
        r.Depth = glm::length(now - r.Point);
      }
    }
    if (!r.Hit || (requireHit && !r.Tunnelled && !this->ToolQuery->Inside(now)))
      return false;
    ContactPoint c;
    c.Kind = 0;
    c.Vertex = v;
    c.Ids[0] = v;
    c.W[0] = 1;
    c.Reference = r.Point + this->ToolPos;
    c.Direction = c.Normal = r.Normal;
    c.Depth = r.Depth;
    c.ErrorBound = r.ErrorBound;
    c.Tunnelled = r.Tunnelled;
    this->Contacts.push_back(c);
    return true;
  };
  for (std::int64_t v : this->OrganHitList)
    organContact(v, false);
  // Tunnelling of organ vertices through the tool (relative motion, tool
  // frame): only a vertex that moved by more than half a tool edge relative
  // to the tool, along a segment that meets the tool's swept box.
  if (this->S.Preprocessing)
  {
    const double reach2 = 0.25 * this->ToolEdge * this->ToolEdge;
    for (std::int64_t v = 0; v < nv; ++v)
    {
      if (this->OrganHit[v] || invm[v] == 0)
        continue;
      const dvec3 rel = X[v] - this->ToolPos;
      const dvec3 m = this->OrganFree[v] - rel;
      if (glm::dot(m, m) <= reach2)
        continue;
      const dvec3 a = this->OrganFree[v] + this->ToolPos, b = X[v];
      const dvec3 sl = glm::min(a, b), sh = glm::max(a, b);
      if (sl.x > hi.x || sh.x < lo.x || sl.y > hi.y || sh.y < lo.y || sl.z > hi.z || sh.z < lo.z)
        continue;
      organContact(v, true);
    }
  }
  auto toolContact = [&](std::int64_t u, bool tunnelOnly)
  {
    for (int i = 0; i < no; ++i)
    {
      const SurfaceQuery& q = *this->Organs[i].Query;
      BacktrackResult r;
      if (this->S.Preprocessing)
        r = Backtrack(q, this->ToolFree[u], this->ToolWorld[u], this->S.Backtrack);
      else if (q.Inside(this->ToolWorld[u]) && q.Nearest(this->ToolWorld[u], r.Face, r.Bary))
      {
        r.Hit = true;
        r.Normal = q.Normal(r.Face);
        r.Point = q.SurfacePoint(r.Face, r.Bary);
        r.Depth = glm::length(this->ToolWorld[u] - r.Point);
      }
      if (!r.Hit || r.Face < 0 || (tunnelOnly && !r.Tunnelled))
        continue;
      ContactPoint c;
      c.Kind = 1;
      c.Vertex = u;
      const auto& tri = q.Triangle(r.Face);
      bool movable = false;
      for (int k = 0; k < 3; ++k)
      {
        c.Ids[k] = tri[k];
        c.W[k] = r.Bary[k];
        movable = movable || invm[tri[k]] > 0;
      }
      if (!movable)
        continue;
      c.Reference = this->ToolWorld[u];
      c.Normal = r.Normal;
      c.Direction = -r.Normal;
      c.Depth = r.Depth;
      c.ErrorBound = r.ErrorBound;
      c.Tunnelled = r.Tunnelled;
      this->Contacts.push_back(c);
      return true;
    }
    return false;
  };
  // Tool vertices inside an organ, then those that moved by more than half
  // an organ edge (they may have tunnelled through a thin part).
  this->ToolCandidates.clear();
  for (std::int64_t u : this->ToolHitList)
    this->ToolCandidates.emplace_back(u, false);
  if (this->S.Preprocessing)
  {
    const double reach2 = 0.25 * this->OrganEdge * this->OrganEdge;
    for (std::int64_t u = 0; u < nu; ++u)
    {
      const dvec3 m = this->ToolWorld[u] - this->ToolFree[u];
      if (!this->ToolHit[u] && glm::dot(m, m) > reach2)
        this->ToolCandidates.emplace_back(u, true);
    }
  }
  if (!this->ToolCandidates.empty())
  {
    // The organs' surface queries, only in a step that needs them, over the
    // near-tool elements that meet the candidates' motion segments.
    dvec3 qlo(1e300), qhi(-1e300);
    for (const auto& cu : this->ToolCandidates)
    {
      qlo = glm::min(qlo, glm::min(this->ToolWorld[cu.first], this->ToolFree[cu.first]));
      qhi = glm::max(qhi, glm::max(this->ToolWorld[cu.first], this->ToolFree[cu.first]));
    }
    qlo -= dvec3(this->OrganEdge);
    qhi += dvec3(this->OrganEdge);
    for (Organ& o : this->Organs)
      o.Query->Build(X.data(), o.NearGlobalTets.data(),
        static_cast<std::int64_t>(o.NearGlobalTets.size() / 4), o.NearSurface, this->OrganEdge,
        &qlo, &qhi);
    for (const auto& cu : this->ToolCandidates)
      toolContact(cu.first, cu.second);
  }
  // Last collision-free positions: every vertex the detector did not find
  // inside (a tunnelled vertex is outside again: its contact lasts one step).
  for (std::int64_t v = 0; v < nv; ++v)
    if (!this->OrganHit[v])
      this->OrganFree[v] = X[v] - this->ToolPos;
  for (std::int64_t u = 0; u < nu; ++u)
    if (!this->ToolHit[u])
      this->ToolFree[u] = this->ToolWorld[u];
  for (std::int64_t v : this->OrganHitList)
    this->OrganHit[v] = 0;
  for (std::int64_t u : this->ToolHitList)
    this->ToolHit[u] = 0;
  double depth = 0;
  int tunnelled = 0;
  for (const ContactPoint& c : this->Contacts)
  {
    depth = std::max(depth, c.Depth);
    tunnelled += c.Tunnelled;
  }
  this->Stats.PenetrationBefore = depth;
  this->Stats.Tunnelled = tunnelled;
  this->Stats.Contacts = static_cast<int>(this->Contacts.size());
  this->Stats.PreprocessMs = Ms(t1, Clock::now());
}

double Simulation::NearMotion()
{
  if (this->NearMoved < 0)
  {
    const auto& X = this->Model.Positions();
    double moved2 = 0;
    for (size_t v = 0; v < X.size(); ++v)
    {
      const dvec3 d = X[v] - this->NearX[v];
      moved2 = std::max(moved2, glm::dot(d, d));
    }
    this->NearMoved = std::sqrt(moved2);
  }
  return this->NearMoved;
}

void Simulation::UpdateNearRegion(const glm::dvec3& lo, const glm::dvec3& hi)
{
  const auto& X = this->Model.Positions();
  const std::int64_t nv = this->Model.GetNumberOfPoints();
  this->Stats.NearRegionRebuilt = false;
  if (this->NearValid)
  {
    // An element outside the region at the last rebuild has moved by at
    // most `moved`: it cannot reach [lo, hi] while this holds.
    const dvec3 m(this->NearMotion());
    const dvec3 a = lo - m, b = hi + m;
    if (a.x >= this->NearLo.x && a.y >= this->NearLo.y && a.z >= this->NearLo.z &&
      b.x <= this->NearHi.x && b.y <= this->NearHi.y && b.z <= this->NearHi.z)
      return;
  }
  this->Stats.NearRegionRebuilt = true;
  const dvec3 margin(this->NearMargin);
  this->NearLo = lo - margin;
  this->NearHi = hi + margin;
  this->NearX = X;
  this->NearMoved = 0;
  this->NearValid = true;
  const dvec3 L = this->NearLo, H = this->NearHi;
  auto inside = [&](const dvec3& p)
  { return p.x >= L.x && p.x <= H.x && p.y >= L.y && p.y <= H.y && p.z >= L.z && p.z <= H.z; };
  auto meets = [&](const dvec3& a, const dvec3& b)
  { return a.x <= H.x && b.x >= L.x && a.y <= H.y && b.y >= L.y && a.z <= H.z && b.z >= L.z; };
  for (Organ& o : this->Organs)
  {
    const std::int64_t off = this->Model.BodyOffset(o.Body);
    const std::int64_t n = this->Model.BodyNumberOfPoints(o.Body);
    o.NearTets.clear();
    o.NearGlobalTets.clear();
    o.NearTetIds.clear();
    for (size_t t = 0; t + 3 < o.Tets.size(); t += 4)
    {
      dvec3 a = X[off + o.Tets[t]], b = a;
      for (int k = 1; k < 4; ++k)
      {
        a = glm::min(a, X[off + o.Tets[t + k]]);
        b = glm::max(b, X[off + o.Tets[t + k]]);
      }
      if (meets(a, b))
      {
        o.NearTetIds.push_back(static_cast<std::int64_t>(t / 4));
        for (int k = 0; k < 4; ++k)
        {
          o.NearTets.push_back(o.Tets[t + k]);
          o.NearGlobalTets.push_back(off + o.Tets[t + k]);
        }
      }
    }
    o.NearSurface.clear();
    for (const auto& tri : this->Model.BodySurface(o.Body))
    {
      const dvec3 a = glm::min(X[tri[0]], glm::min(X[tri[1]], X[tri[2]]));
      const dvec3 b = glm::max(X[tri[0]], glm::max(X[tri[1]], X[tri[2]]));
      if (meets(a, b))
        o.NearSurface.push_back(tri);
    }
    o.NearMask.resize(n);
    for (std::int64_t v = 0; v < n; ++v)
      o.NearMask[v] = o.SurfaceMask[v] && inside(X[off + v]);
  }
}

glm::dvec3 Simulation::SpringToolEnd(const Spring& s) const
{
  return s.Kind == 0 ? s.ToolLocal + this->ToolPos : this->ToolWorld[s.ToolVertex];
}

glm::dvec3 Simulation::SpringOrganEnd(const Spring& s) const
{
  if (this->S.Deformation != DeformationResponse::Spring)
    return s.Entry; // feedback only: the undeformed surface point where contact began
  dvec3 p(0.0);
  for (int k = 0; k < 4; ++k)
    if (s.Ids[k] >= 0)
      p += s.W[k] * this->Model.Positions()[s.Ids[k]];
  return p;
}

void Simulation::UpdateSprings()
{
  for (const ContactPoint& c : this->Contacts)
  {
    const auto key = std::make_pair(c.Kind, c.Vertex);
    if (this->Springs.count(key))
      continue;
    Spring s;
    s.Kind = c.Kind;
    std::copy(c.Ids, c.Ids + 4, s.Ids);
    std::copy(c.W, c.W + 4, s.W);
    s.ToolLocal = c.Reference - this->ToolPos;
    s.ToolVertex = c.Kind == 1 ? c.Vertex : -1;
    if (c.Kind == 1)
    {
      // The entry point on the organ surface, where the tool vertex crossed it.
      s.Entry = dvec3(0.0);
      for (int k = 0; k < 3; ++k)
        s.Entry += c.W[k] * this->Model.Positions()[c.Ids[k]];
    }
    else
    {
      s.Entry = this->Model.Positions()[c.Vertex];
    }
    s.Direction = c.Direction;
    this->Springs[key] = s;
  }
  // Release: the tool-side end is back on the outside of the organ-side end.
  for (auto it = this->Springs.begin(); it != this->Springs.end();)
  {
    const dvec3 d = this->SpringToolEnd(it->second) - this->SpringOrganEnd(it->second);
    if (!(glm::dot(it->second.Direction, d) > 0))
      it = this->Springs.erase(it);
    else
      ++it;
  }
}

double Simulation::Violation(const ContactPoint& c) const
{
  dvec3 p(0.0);
  for (int k = 0; k < 4; ++k)
    if (c.Ids[k] >= 0)
      p += c.W[k] * this->Model.Positions()[c.Ids[k]];
  // The tool does not move between preprocessing and the solve.
  const dvec3 ref = c.Kind == 0 ? c.Reference : this->ToolWorld[c.Vertex];
  return glm::dot(c.Direction, p - ref);
}

void Simulation::SolveContacts(double dt)
{
  auto& X = this->Model.Positions();
  auto& V = this->Model.Velocities();
  const auto& invm = this->Model.InverseMasses();
  std::vector<double>& lambda = this->Lambda;
  lambda.assign(this->Contacts.size(), 0.0);
  std::vector<dvec3>& moved = this->Moved; // zero outside the contact vertices
  moved.resize(X.size(), dvec3(0.0));
  // Projected Gauss-Seidel on the contacts' normal impulses (lambda >= 0),
  // until no contact is violated by more than the tolerance after a sweep.
  int it = 0;
  double worst = 0;
  while (it < this->S.ContactIterations)
  {
    ++it;
    for (size_t i = 0; i < this->Contacts.size(); ++i)
    {
      const ContactPoint& c = this->Contacts[i];
      double denom = 0;
      for (int k = 0; k < 4; ++k)
        if (c.Ids[k] >= 0)
          denom += c.W[k] * c.W[k] * invm[c.Ids[k]];
      if (!(denom > 0))
        continue;
      const double g = this->Violation(c);
      // A tunnelled contact (the tool passed through in one step) pushes its
      // material point by at most one organ edge per step instead of after
      // the tool: its violation is then reported, not hidden.
      const double cap = c.Tunnelled ? this->OrganEdge / denom : 1e300;
      const double next = std::min(cap, std::max(0.0, lambda[i] - g / denom));
      const double d = next - lambda[i];
      lambda[i] = next;
      for (int k = 0; k < 4; ++k)
        if (c.Ids[k] >= 0)
        {
          const dvec3 dx = (invm[c.Ids[k]] * c.W[k] * d) * c.Direction;
          X[c.Ids[k]] += dx;
          moved[c.Ids[k]] += dx;
        }
    }
    worst = 0;
    for (const ContactPoint& c : this->Contacts)
      worst = std::max(worst, -this->Violation(c));
    if (worst <= this->Tolerance)
      break;
  }
  this->Stats.ContactIterations = it;
  this->Stats.ContactResidual = worst;
  this->Stats.ContactConverged = worst <= this->Tolerance;
  this->Stats.ContactUnconverged = this->Stats.ContactConverged ? 0 : 1;
  for (std::int64_t i : this->ContactIds)
  {
    V[i] += moved[i] / dt;
    moved[i] = dvec3(0.0);
  }
}

bool Simulation::Step(double dt)
{
  const double sub = this->S.MaxSubstep;
  const int n = sub > 0 && dt > sub && std::isfinite(dt)
    ? static_cast<int>(std::min(1e6, std::ceil(dt / sub * (1 - 1e-12))))
    : 1;
  if (n <= 1)
    return this->StepOnce(dt, this->ToolTarget);
  if (this->HasExternal)
  {
    this->ClearExternalContacts();
    this->Error = "external contacts describe one state, but response.max_substep splits this "
                  "step into " +
      std::to_string(n);
    return false;
  }
  // n sub-steps of dt / n, the driven tool moving linearly to its target.
  const dvec3 from = this->ToolPos, to = this->ToolTarget;
  StepStatistics sum;
  bool ok = true;
  for (int i = 0; i < n && ok; ++i)
  {
    ok = this->StepOnce(dt / n, from + (to - from) * (static_cast<double>(i + 1) / n));
    const StepStatistics& st = this->Stats;
    sum.DetectMs += st.DetectMs;
    sum.PreprocessMs += st.PreprocessMs;
    sum.DeformMs += st.DeformMs;
    sum.FeedbackMs += st.FeedbackMs;
    sum.TotalMs += st.TotalMs;
    sum.CpuMs += st.CpuMs;
    sum.Contacts = st.Contacts;
    sum.Tunnelled += st.Tunnelled;
    sum.Springs = st.Springs;
    sum.ContactIterations = std::max(sum.ContactIterations, st.ContactIterations);
    sum.ContactResidual = std::max(sum.ContactResidual, st.ContactResidual);
    sum.ContactConverged = sum.ContactConverged && st.ContactConverged;
    sum.ContactUnconverged += st.ContactUnconverged;
    sum.NearRegionRebuilt = sum.NearRegionRebuilt || st.NearRegionRebuilt;
    sum.PenetrationBefore = std::max(sum.PenetrationBefore, st.PenetrationBefore);
    sum.PenetrationAfter = std::max(sum.PenetrationAfter, st.PenetrationAfter);
  }
  sum.Substeps = n;
  this->Stats = sum;
  this->ToolTarget = to;
  return ok;
}

bool Simulation::StepOnce(double dt, const glm::dvec3& target)
{
  if (!this->Initialized || !(dt > 0) || !std::isfinite(dt))
  {
    this->Error = !this->Initialized ? "Step() before Initialize()" : "dt must be finite and > 0";
    return false;
  }
  if (!this->StateFinite)
  {
    // A model that blew up (the explicit integrator beyond its limit) is not
    // advanced further: every query on non-finite points would be wasted.
    this->Error = "the model diverged earlier (not advanced further): Reset() it";
    this->Stats = StepStatistics();
    return false;
  }
  const auto t0 = Clock::now();
  const double cpu0 = ThreadCpuMs();
  const dvec3 next = this->S.ScriptedTool ? this->ToolStart +
      this->ToolDir * std::min(this->S.ToolSpeed * (this->Time + dt), this->S.ToolTravel)
                                          : target;
  if (this->HasExternal)
  {
    std::string why;
    if (!this->CheckExternalContacts(next, why))
    {
      // Refused before anything changed: the step did not happen.
      this->ClearExternalContacts();
      this->Error = why;
      return false;
    }
  }
  this->NearMoved = -1; // the positions moved since the last step
  this->Stats.CutMs = 0;
  this->Stats.CutTetsChanged = 0;
  this->CutResistance = dvec3(0.0);
  if (this->S.Cut.Enabled && next != this->ToolPos)
    this->CutStep(this->ToolPos, next);  // the blade's sweep, before the step's state is saved
  this->SafeX = this->Model.Positions(); // restored if the step diverges
  this->SafeV = this->Model.Velocities();
  const double workBefore = this->Work;
  this->Time += dt;
  this->ToolPrev = this->ToolPos;
  this->ToolPrevWorld = this->ToolWorld;
  this->ToolPos = next;
  for (size_t i = 0; i < this->ToolWorld.size(); ++i)
    this->ToolWorld[i] = this->ToolLocal[i] + this->ToolPos;

  this->Preprocess();
  const auto t1 = Clock::now();
  const bool springs = this->S.Deformation == DeformationResponse::Spring ||
    this->S.Feedback == FeedbackResponse::Spring;
  if (springs)
    this->UpdateSprings();
  else
    this->Springs.clear();
  // The model vertices the contacts act on (sorted, unique).
  this->ContactIds.clear();
  for (const ContactPoint& c : this->Contacts)
    for (int k = 0; k < 4; ++k)
      if (c.Ids[k] >= 0 && c.W[k] != 0)
        this->ContactIds.push_back(c.Ids[k]);
  std::sort(this->ContactIds.begin(), this->ContactIds.end());
  this->ContactIds.erase(
    std::unique(this->ContactIds.begin(), this->ContactIds.end()), this->ContactIds.end());
  // Deformation response as anchors of the model (penalty, spring) or a solve (contact).
  std::vector<hss::deform::Anchor>& anchors = this->StepAnchors;
  anchors.clear();
  if (this->S.Deformation == DeformationResponse::Penalty)
  {
    for (const ContactPoint& c : this->Contacts)
    {
      hss::deform::Anchor a;
      std::copy(c.Ids, c.Ids + 4, a.Vertex);
      std::copy(c.W, c.W + 4, a.Weight);
      a.Type = hss::deform::Anchor::Normal;
      a.Direction = c.Direction;
      a.Target = c.Reference;
      a.Stiffness = this->S.PenaltyStiffness;
      a.Damping = this->S.PenaltyDamping;
      anchors.push_back(a);
    }
  }
  else if (this->S.Deformation == DeformationResponse::Spring)
  {
    for (const auto& kv : this->Springs)
    {
      hss::deform::Anchor a;
      std::copy(kv.second.Ids, kv.second.Ids + 4, a.Vertex);
      std::copy(kv.second.W, kv.second.W + 4, a.Weight);
      a.Type = hss::deform::Anchor::ZeroLength;
      a.Target = this->SpringToolEnd(kv.second);
      a.Stiffness = this->S.SpringStiffness;
      anchors.push_back(a);
    }
  }
  this->AddGraspAnchors(anchors); // the grasper's hold (hssSimulationInstrument.cxx)
  this->Model.SetAnchors(anchors);
  // Work done on the organs by the tool (for the energy bound): anchors'
  // force times the motion of their material points, and the energy the
  // contact projection adds.
  auto anchorPoint = [&](const hss::deform::Anchor& a)
  {
    dvec3 p(0.0);
    for (int k = 0; k < 4; ++k)
      if (a.Vertex[k] >= 0)
        p += a.Weight[k] * this->Model.Positions()[a.Vertex[k]];
    return p;
  };
  this->AnchorBefore.resize(anchors.size());
  this->AnchorForceBefore.resize(anchors.size());
  for (size_t i = 0; i < anchors.size(); ++i)
  {
    this->AnchorBefore[i] = anchorPoint(anchors[i]);
    this->AnchorForceBefore[i] = this->Model.AnchorForce(anchors[i]);
  }
  this->Model.Step(dt);
  // Contact forces on the organ vertices: the anchors' applied forces, or the
  // contact solve's impulses (below), spread by the material-point weights.
  for (std::int64_t v : this->ForceTouched)
    this->ContactForce[v] = dvec3(0.0);
  this->ForceTouched.clear();
  auto addForce = [&](std::int64_t v, const dvec3& f)
  {
    if (this->ContactForce[v] == dvec3(0.0))
      this->ForceTouched.push_back(v);
    this->ContactForce[v] += f;
  };
  for (size_t i = 0; i < anchors.size(); ++i)
  {
    const dvec3 motion = anchorPoint(anchors[i]) - this->AnchorBefore[i];
    const dvec3 fa = this->Model.AnchorForce(anchors[i]);
    const dvec3 applied = this->Model.AnchorAppliedForce(i, dt);
    this->Work += std::max(
      { std::fabs(glm::dot(fa, motion)), std::fabs(glm::dot(this->AnchorForceBefore[i], motion)),
        std::fabs(glm::dot(applied, motion)) });
    for (int k = 0; k < 4; ++k)
      if (anchors[i].Vertex[k] >= 0 && anchors[i].Weight[k] != 0)
        addForce(anchors[i].Vertex[k], anchors[i].Weight[k] * applied);
  }
  if (this->S.Deformation == DeformationResponse::Contact && !this->Contacts.empty())
  {
    // Only the contact vertices move: the energy change is that of their
    // neighbourhood.
    const double e0 = this->Model.LocalEnergy(this->ContactIds.data(), this->ContactIds.size());
    this->SolveContacts(dt);
    for (size_t i = 0; i < this->Contacts.size(); ++i)
    {
      const ContactPoint& c = this->Contacts[i];
      for (int k = 0; k < 4; ++k)
        if (c.Ids[k] >= 0 && c.W[k] != 0)
          addForce(c.Ids[k], (c.W[k] * this->Lambda[i] / (dt * dt)) * c.Direction);
    }
    this->Work +=
      std::max(0.0, this->Model.LocalEnergy(this->ContactIds.data(), this->ContactIds.size()) - e0);
  }
  else
  {
    this->Stats.ContactIterations = 0;
    this->Stats.ContactResidual = 0;
    this->Stats.ContactConverged = true;
    this->Stats.ContactUnconverged = 0;
  }
  // A vertex the response moved out (an organ vertex out of the tool, an
  // organ surface past a tool vertex) is collision-free again: its next
  // backtracking starts here, not at its old entry.
  if (this->S.Preprocessing)
    for (const ContactPoint& c : this->Contacts)
      if (c.Kind == 0)
      {
        const dvec3 rel = this->Model.Positions()[c.Vertex] - this->ToolPos;
        if (!this->ToolQuery->Inside(rel))
          this->OrganFree[c.Vertex] = rel;
      }
      else
      {
        bool inside = false;
        for (const Organ& o : this->Organs)
          inside = inside || o.Query->Inside(this->ToolWorld[c.Vertex]);
        if (!inside)
          this->ToolFree[c.Vertex] = this->ToolWorld[c.Vertex];
      }
  const auto t2 = Clock::now();
  // Feedback force on the tool.
  dvec3 f(0.0);
  double stiffness = 0;
  dvec3 normal(0.0);
  switch (this->S.Feedback)
  {
    case FeedbackResponse::Penalty:
      for (const ContactPoint& c : this->Contacts)
      {
        const double g = this->Violation(c);
        const double depth = std::max(c.Depth, std::max(0.0, -g));
        f -= this->S.PenaltyStiffness * depth * c.Direction;
        stiffness += this->S.PenaltyStiffness;
        normal -= c.Direction;
      }
      break;
    case FeedbackResponse::Deformable:
    {
      // The internal elastic forces of the mass points in the contact area.
      this->Model.ComputeElasticForcesAt(
        this->ContactIds.data(), this->ContactIds.size(), this->Elastic);
      for (const dvec3& e : this->Elastic)
        f += e;
      for (const ContactPoint& c : this->Contacts)
        normal -= c.Direction;
      stiffness = this->Contacts.empty() ? 0 : this->S.PenaltyStiffness;
      break;
    }
    case FeedbackResponse::Spring:
      for (const auto& kv : this->Springs)
      {
        f += this->S.SpringStiffness *
          (this->SpringOrganEnd(kv.second) - this->SpringToolEnd(kv.second));
        stiffness += this->S.SpringStiffness;
        normal -= kv.second.Direction;
      }
      break;
  }
  f += this->CutResistance;
  this->Stats.CutForce = glm::length(this->CutResistance);
  this->Stats.Springs = static_cast<int>(this->Springs.size());
  double worst = 0;
  for (const ContactPoint& c : this->Contacts)
    worst = std::max(worst, -this->Violation(c));
  this->Stats.PenetrationAfter = worst;
  for (int i = 0; i < 3; ++i)
    this->Feedback[i] = std::isfinite(f[i]) ? f[i] : 0.0;
  if (!std::isfinite(f.x) || !std::isfinite(f.y) || !std::isfinite(f.z))
    this->Error = "feedback force not finite: set to zero";
  if (this->S.Device == "none")
    this->Device[0] = this->Device[1] = this->Device[2] = 0;
  else if (MapForce(this->S.ForceMap, this->Feedback, this->Device) != MapStatus::Ok)
    this->Error = "force filter: bad settings or NaN";
  const auto t3 = Clock::now();
  this->Local.Time = this->Time;
  for (int i = 0; i < 3; ++i)
  {
    this->Local.ToolPosition[i] = this->ToolPos[i];
    this->Local.Force[i] = this->Feedback[i];
  }
  const double nl = glm::length(normal);
  for (int i = 0; i < 3; ++i)
    this->Local.Normal[i] = nl > 0 ? normal[i] / nl : 0.0;
  this->Local.Stiffness = stiffness;
  this->Local.Contacts = static_cast<int>(this->Contacts.size());
  this->Stats.DeformMs = Ms(t1, t2);
  this->Stats.FeedbackMs = Ms(t2, t3);
  this->Stats.TotalMs = Ms(t0, t3);
  // Divergence (only the explicit integrator beyond its stability limit gets
  // there): a position or velocity not finite, a vertex beyond 100 scene
  // sizes from rest, or kinetic energy above ten times the initial energy
  // plus the work done on the organs (energy nobody put in: stable
  // integrators stay below 1x, see the sweep in Testing/Response). It is
  // contained: the state goes back to that of the start of this step, the
  // forces to zero, and the model is not advanced further.
  {
    auto& X = this->Model.Positions();
    auto& V = this->Model.Velocities();
    const auto& X0 = this->Model.RestPositions();
    const double limit2 = 1e4 * this->SceneSize * this->SceneSize;
    bool ok = true;
    for (size_t i = 0; i < X.size() && ok; ++i)
    {
      const dvec3 d = X[i] - X0[i];
      const double d2 = glm::dot(d, d);
      ok = d2 <= limit2 && std::isfinite(V[i].x + V[i].y + V[i].z);
    }
    // (above a rounding floor: all mass moving at 1e-6 scene sizes per second)
    const double floor = 0.5 * this->TotalMass * 1e-12 * this->SceneSize * this->SceneSize;
    ok = ok && !(this->Model.KineticEnergy() > 10 * (this->InitialEnergy + this->Work) + floor);
    if (!ok)
    {
      this->Error =
        "the model diverged (not finite, beyond 100 scene sizes or kinetic energy above "
        "10x the energy put in): restored the state before the step, stopped";
      X = this->SafeX;
      V = this->SafeV;
      this->Work = workBefore;
      for (std::int64_t v : this->ForceTouched)
        this->ContactForce[v] = dvec3(0.0);
      this->ForceTouched.clear();
      for (int i = 0; i < 3; ++i)
        this->Feedback[i] = this->Device[i] = this->Local.Force[i] = 0;
      this->Local.Stiffness = 0;
    }
    this->StateFinite = ok;
  }
  this->Stats.CpuMs = ThreadCpuMs() - cpu0;
  return this->StateFinite;
}

void Simulation::Reset()
{
  if (this->CutHappened)
    this->UndoCuts();
  for (std::int64_t v : this->ForceTouched)
    this->ContactForce[v] = dvec3(0.0);
  this->ForceTouched.clear();
  this->StateFinite = true;
  this->NearValid = false;
  this->ClearExternalContacts();
  this->Model.ResetToRest();
  this->Model.SetAnchors({});
  this->Time = 0;
  this->Work = 0;
  this->Springs.clear();
  this->Contacts.clear();
  this->ToolPos = this->ToolPrev = this->ToolStart;
  this->InstrumentDof = this->InstrumentStartDof;
  this->Grasped.clear();
  this->GraspClosed = false;
  for (size_t i = 0; i < this->ToolWorld.size(); ++i)
    this->ToolWorld[i] = this->ToolLocal[i] + this->ToolPos;
  this->ToolPrevWorld = this->ToolFree = this->ToolWorld;
  for (size_t i = 0; i < this->OrganFree.size(); ++i)
    this->OrganFree[i] = this->Model.Positions()[i] - this->ToolPos;
  this->Feedback[0] = this->Feedback[1] = this->Feedback[2] = 0;
  this->Device[0] = this->Device[1] = this->Device[2] = 0;
}

int Simulation::GetNumberOfOrgans() const
{
  return static_cast<int>(this->Organs.size());
}
const std::string& Simulation::GetOrganName(int i) const
{
  return this->Organs[i].Name;
}
const double* Simulation::GetOrganPoints(int i) const
{
  return &this->Model.Positions()[this->Model.BodyOffset(this->Organs[i].Body)].x;
}
std::int64_t Simulation::GetOrganNumberOfPoints(int i) const
{
  return this->Model.BodyNumberOfPoints(this->Organs[i].Body);
}
const std::vector<std::int64_t>& Simulation::GetOrganTets(int i) const
{
  return this->Organs[i].Tets;
}
const std::vector<std::array<std::int64_t, 3>>& Simulation::GetOrganSurface(int i) const
{
  return this->Model.BodySurface(this->Organs[i].Body);
}
std::int64_t Simulation::GetOrganOffset(int i) const
{
  return this->Model.BodyOffset(this->Organs[i].Body);
}
void Simulation::GetToolPosition(double p[3]) const
{
  for (int i = 0; i < 3; ++i)
    p[i] = this->ToolPos[i];
}
void Simulation::GetFeedbackForce(double f[3]) const
{
  std::copy(this->Feedback, this->Feedback + 3, f);
}
void Simulation::GetDeviceForce(double f[3]) const
{
  std::copy(this->Device, this->Device + 3, f);
}
double Simulation::GetEnergy() const
{
  const double force =
    this->S.Integrator.Method == hss::deform::Integrator::XPBD ? this->Model.ForceEnergy() : -1.0;
  return force >= 0 ? force + this->Model.KineticEnergy() : this->GetNominalEnergy();
}
double Simulation::GetNominalEnergy() const
{
  return this->Model.PotentialEnergy() + this->Model.KineticEnergy();
}

double Simulation::GetMaxDisplacement() const
{
  return this->Model.MaxDisplacement();
}
bool Simulation::IsFinite() const
{
  if (!this->Model.IsFinite())
    return false;
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(this->Feedback[i]) || !std::isfinite(this->Device[i]))
      return false;
  return std::isfinite(this->GetEnergy());
}
} // namespace hss::response
