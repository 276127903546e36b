// The simulation the application, the CLI and the VTK filters share: a scene
// of deformable organs (one hss::deform::TetModel: kidney, tumour attached to
// it) and a rigid tool driven to a target position, the collision detector
// (tool vs organs only), and the three response steps, each chosen by name:
//   preprocessing  "backtracking" (Algorithm I, hssBacktrack.h) | "none"
//   deformation    "penalty" | "contact" (LCP, projected Gauss-Seidel) | "spring"
//   feedback       "penalty" | "deformable" | "spring"
// then the force filter (hssForceMap.h). Options a scene does not use are
// never built. Plain C++; meshes come from .vtu files of `hss data`
// (LoadScene) or from arrays (AddOrgan / SetTool). Not thread-safe: drive it
// from one thread (a Qt timer or the CLI loop); the haptic thread reads a
// copy of GetLocalContactModel().
#ifndef hssSimulation_h
#define hssSimulation_h

#include "hssFiltersResponseModule.h" // export macro

#include "hssBacktrack.h"
#include "hssCollisionKernel.h"
#include "hssForceMap.h"
#include "hssPort.h"
#include "hssTetCut.h"
#include "hssTetModel.h"
#include "hssTopologyEdit.h"

#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace hss::response
{
enum class DeformationResponse : int
{
  Penalty = 0,
  Contact = 1,
  Spring = 2
};
enum class FeedbackResponse : int
{
  Penalty = 0,
  Deformable = 1,
  Spring = 2
};
HSSFILTERSRESPONSE_EXPORT const char* DeformationName(DeformationResponse d);
HSSFILTERSRESPONSE_EXPORT bool ParseDeformation(const std::string& s, DeformationResponse& d);
HSSFILTERSRESPONSE_EXPORT const char* FeedbackName(FeedbackResponse f);
HSSFILTERSRESPONSE_EXPORT bool ParseFeedback(const std::string& s, FeedbackResponse& f);
/// `v` turned by `angle` (rad, right-handed) about the direction `axis`
/// (any length > 0; a zero or non-finite axis or angle leaves v as it is).
HSSFILTERSRESPONSE_EXPORT glm::dvec3 RollAboutAxis(
  const glm::dvec3& v, const glm::dvec3& axis, double angle);

/// Cutting (hssTetCut.h) with the tool's blade; off unless cut.enabled.
struct CutSettings
{
  bool Enabled = false;            ///< [cut.enabled]
  hss::cut::Settings Kernel;       ///< [cut.mode] split|remove, [cut.snap], [cut.min_dihedral],
                                   ///< [cut.fragments] keep|remove
  std::vector<std::string> Organs; ///< [cut.organs] the organs the blade cuts (empty: all)
  /// [cut.blade] x0,y0,z0,x1,y1,z1: the cutting edge in the tool's frame (m,
  /// from the tool mesh's centre, at the instrument's roll 0; through a port
  /// the roll turns it about the shaft, Simulation::GetBlade). Required when
  /// cutting is on.
  double Blade[6] = { 0, 0, 0, 0, 0, 0 };
  bool HasBlade = false;
  double Reserve = 1.0;     ///< [cut.reserve] room for new points, times the organ's points
  double StartForce = 0.3;  ///< [cut.start_force] N: resistance as soon as the blade cuts
  double Toughness = 100.0; ///< [cut.toughness] N/m: resistance per metre of blade in tissue
  /// [cut.local] look only at the near-tool region's tets when it holds the
  /// sweep (the same cut, at the region's cost); false: the whole organ.
  bool Local = true;
};

/// A trocar on the abdominal wall (hssPort.h).
struct PortSettings
{
  std::string Name;
  double Position[3] = { 0, 0, 0 }; ///< [ports.NAME.position] x,y,z (m, world)
  double Axis[3] = { 0, 0, -1 };    ///< [ports.NAME.axis] into the body (any length > 0)
  bool HasPosition = false;
};

/// The instrument through a port (hssSimulationInstrument.cxx); without
/// instrument.port the tool moves freely (SetToolTarget).
struct InstrumentSettings
{
  std::vector<PortSettings> Ports; ///< [ports.NAME.*]
  std::string Port;                ///< [instrument.port] the port the instrument uses ("": none)
  /// [instrument.kind] probe | scalpel | grasper at the start ("": the scalpel
  /// when the scene cuts, else the probe).
  std::string Kind;
  hss::port::Limits Limits; ///< [instrument.length], [instrument.max_angle],
                            ///< [instrument.wall_stiffness], [instrument.max_force]
  /// [instrument.grasp_radius] m: closing the grasper holds the organ points
  /// this far from the tool's surface (its mesh's largest radius) or nearer.
  double GraspRadius = 0.0015;
  double GraspStiffness = 200; ///< [instrument.grasp_stiffness] N/m per held point
  /// [instrument.grasp_force] N: the most the jaws hold; a held point whose
  /// share of it is exceeded slips out.
  double GraspForce = 4.0;
};

/// The laparoscope (read by the app's view; the physics ignores it): its
/// camera looks from its tip, `insertion` along its port's axis, along the
/// axis (0 degree optics) or tilted toward the tool's start (30 degrees).
struct ScopeSettings
{
  std::string Port;       ///< [scope.port] the port the scope goes through ("": no scope)
  double Insertion = 0.1; ///< [scope.insertion] m, port to the scope's tip
  double Angle = 0;       ///< [scope.angle] degrees, 0 or 30: the optics' tilt
  double ViewAngle = 40;  ///< [scope.view_angle] degrees, the camera's field of view
};

/// The trainee's task (read by the app's scoring; the physics ignores it).
struct TaskSettings
{
  /// [task.type] free | palpation | excision | figure7 (the app compares the
  /// three deformation responses side by side)
  std::string Type = "free";
  std::string Tumour = "tumour";  ///< [task.tumour] the organ to palpate or excise
  double HealthyForceLimit = 1.0; ///< [task.healthy_force_limit] N, an error above it
  double LiftDistance = 0.005;    ///< [task.lift] m the excised tumour must move to count as lifted
};

/// Every setting; each has a key for Set() / the scene file (in brackets).
struct SimulationSettings
{
  std::string DataDir;                                   ///< [data.dir]
  std::vector<std::string> Organs{ "kidney", "tumour" }; ///< [meshes.organs] comma list
  std::string Tool = "tool";                             ///< [meshes.tool]
  std::string AttachTo = "kidney";    ///< [meshes.attach_to] organs after the first attach to it
  std::string FixedArray = "Fixed";   ///< [meshes.fixed_array]
  double Scale = 1.0;                 ///< [scene.scale] applied on load
  hss::deform::Material Tissue;       ///< [tissue.*]
  double TumourStiffnessFactor = 3.0; ///< [tumour.stiffness_factor]
  double AttachStiffness = 0;         ///< [tumour.attach_stiffness] N/m; 0: from the tissue
  hss::deform::IntegratorSettings Integrator; ///< [integrator], [integrator.*]
  bool Preprocessing = true;                  ///< [response.preprocessing]
  BacktrackSettings Backtrack;                ///< [response.step_amount], [response.epsilon]
  DeformationResponse Deformation = DeformationResponse::Contact; ///< [response.deformation]
  FeedbackResponse Feedback = FeedbackResponse::Spring;           ///< [response.feedback]
  double PenaltyStiffness = 200; ///< [response.penalty_stiffness] N/m per contact
  double PenaltyDamping = 0.5;   ///< [response.penalty_damping] N s/m per contact
  double SpringStiffness = 50;   ///< [response.spring_stiffness] N/m per spring
  int ContactIterations = 100;   ///< [response.contact_iterations]
  double ContactTolerance = 0;   ///< [response.contact_tolerance] m; 0: 1e-3 tool edge
  /// [response.max_substep] s; > 0: a Step(dt) longer than this runs
  /// ceil(dt / max_substep) whole sub-steps (detection, response, model,
  /// feedback) with the tool moving linearly, so that a 33 ms visual frame
  /// has the contact dynamics of the 1 ms haptic step. 0: off.
  double MaxSubstep = 0;
  ForceMapSettings ForceMap;      ///< [force.threshold], [force.common_force], [force.mapping]
  bool ScriptedTool = true;       ///< [tool.scripted]
  double ToolSpeed = 0.01;        ///< [tool.speed] m/s along the scripted path
  double ToolTravel = 0.011;      ///< [tool.travel] m, then the tool holds
  std::string Device = "virtual"; ///< [device] virtual | none
  std::string CollisionMethod = "hierarchical"; ///< [collision.method]
  /// [physics.rate_hz] 250..2000: the physics thread's set rate (its step is
  /// 1 / rate; hssPhysicsRunner.h).
  double PhysicsRateHz = 1000;
  /// [physics.pin] with two or more CPUs the app gives the physics thread
  /// the last one and the haptic and GUI threads the others.
  bool PinThreads = true;
  /// [haptic.damping] N s/m, total damping of the haptic contact planes.
  double HapticDamping = 1.0;
  /// [haptic.server] POSIX shared-memory name of a running `hss haptic-server`
  /// whose device and loop the app uses ("" or "none": its own loop).
  std::string HapticServer;
  /// [tool.trajectory] CSV t,x,y,z (s, m; in a scene file relative to the
  /// file): the tool mesh's translation, linear between rows. Read by `hss
  /// simulate`, where it replaces the scripted push ("": none).
  std::string ToolTrajectory;
  CutSettings Cut;               ///< [cut.*]
  InstrumentSettings Instrument; ///< [ports.*], [instrument.*]
  TaskSettings Task;             ///< [task.*]
  ScopeSettings Scope;           ///< [scope.*]
};

/// One contact after preprocessing, as the responses use it.
struct ContactPoint
{
  int Kind = 0;             ///< 0: organ vertex inside the tool; 1: tool vertex inside an organ
  std::int64_t Vertex = -1; ///< organ vertex (model id) or tool vertex
  std::int64_t Ids[4] = { -1, -1, -1, -1 }; ///< organ material point: model ids
  double W[4] = { 0, 0, 0, 0 };
  glm::dvec3 Reference{ 0.0 }; ///< tool-side point (world, at the start of the step)
  glm::dvec3 Direction{ 0.0 }; ///< unit direction the organ point must move to separate
  glm::dvec3 Normal{ 0.0 };    ///< outward normal of the crossed face
  double Depth = 0;            ///< penetration along the motion (m)
  double ErrorBound = 0;       ///< backtracking error bound (m)
  bool Tunnelled = false;
};

/// What the haptic loop needs to render contact at 1 kHz around the tool's
/// position of the last simulation step: F(x) = Force - Stiffness (x - ToolPosition),
/// valid for small |x - ToolPosition|, mapped by the force filter afterwards.
struct LocalContactModel
{
  double Time = 0; ///< simulation time of the step (s)
  double ToolPosition[3] = { 0, 0, 0 };
  double Force[3] = { 0, 0, 0 }; ///< raw feedback force on the tool (N)
  double Stiffness = 0;          ///< N/m, sum of the active contact stiffnesses
  int Contacts = 0;
  double Normal[3] = { 0, 0, 0 }; ///< mean separating direction of the tool (unit, or 0)
};

struct StepStatistics
{
  double DetectMs = 0, PreprocessMs = 0, DeformMs = 0, FeedbackMs = 0, TotalMs = 0;
  double CpuMs = 0; ///< CPU time of the calling thread in the whole step (one core)
  int Contacts = 0, Tunnelled = 0, Springs = 0, ContactIterations = 0;
  /// The contact solve (response.deformation contact) of this step: the
  /// largest violation it left (m), and whether that met the tolerance
  /// (false: it stopped at response.contact_iterations without converging).
  double ContactResidual = 0;
  bool ContactConverged = true;
  int ContactUnconverged = 0;     ///< sub-steps whose solve did not converge
  bool NearRegionRebuilt = false; ///< the near-tool element lists were rebuilt this step
  bool ExternalContacts = false;  ///< the step used contacts given by SetExternalContacts
  int Substeps = 1; ///< sub-steps of the last Step() (response.max_substep); times are sums
  double PenetrationBefore = 0; ///< largest depth found by preprocessing (m)
  double PenetrationAfter = 0;  ///< largest violation of the contact set after the response (m)
  double CutMs = 0;             ///< the cut step with its model update (cut.enabled)
  int CutTetsChanged = 0;       ///< tets the cut wrote this step
  double CutForce = 0;          ///< |cutting resistance| on the tool (N)
  bool CutLocal = false;        ///< the cut looked only at the near-tool region
};

class HSSFILTERSRESPONSE_EXPORT Simulation
{
public:
  Simulation();
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  /// Scene file (JSON): every leaf is a Set() key ("response": {"deformation":
  /// "contact"} is response.deformation). A relative data.dir, mesh file
  /// (a mesh name with '/' or ending in .vtu) or tool.trajectory is
  /// relative to the file.
  bool LoadScene(const std::string& path, std::string* error);
  /// One setting by key (see SimulationSettings); false with a message if
  /// the key or value is unknown. Call before Initialize().
  bool Set(const std::string& key, const std::string& value, std::string* error);
  SimulationSettings& Settings() { return this->S; }
  const SimulationSettings& Settings() const { return this->S; }

  /// Meshes from arrays instead of files (tests, the app's own meshes).
  void AddOrgan(const std::string& name, const std::vector<double>& points,
    const std::vector<std::int64_t>& tets, const std::vector<std::uint8_t>& fixed = {});
  void SetTool(const std::vector<double>& points, const std::vector<std::int64_t>& tets);
  /// Loads missing meshes from DataDir/<name>.vtu (or the file a name with
  /// '/' or ending in .vtu is; the organ is named after the file without
  /// .vtu), builds the model. Call once.
  bool Initialize(std::string* error);

  /// Tool target (world translation of the tool's mesh, m). Disables the script.
  void SetToolTarget(const double position[3]);
  /// Advances by dt (s): tool move, detection, preprocessing, deformation, feedback, force filter.
  /// False with GetLastError() when the model diverged or pending external
  /// contacts are invalid (then nothing changed: no time passed, nothing moved).
  bool Step(double dt);

  /// Contacts for the next Step() only, instead of its own detection (a
  /// detection run elsewhere, e.g. vtkHSSCollisionDetection). Objects are
  /// numbered organs first (in AddOrgan / meshes.organs order), then the tool
  /// (GetNumberOfOrgans()); ids are each object's own point and tet ids. They
  /// must describe the state the next step detects on: the organs as they are
  /// now, the tool at the next step's position. `positions` (optional, 3 per
  /// contact) are the contact vertices' coordinates as the detection saw them.
  /// Step() checks every contact before it changes anything: object, vertex
  /// and tet ids in range, positions and barycentric coordinates that
  /// reproduce the vertex in that tet within 1e-6 of the scene size. Contacts
  /// between two organs or within one object are ignored (the response
  /// handles tool-organ contact), as are vertices off their object's surface
  /// (the own detection queries surface vertices only).
  void SetExternalContacts(
    const std::vector<hss::collision::Contact>& contacts, const std::vector<double>& positions);
  void ClearExternalContacts()
  {
    this->External.clear();
    this->ExternalPositions.clear();
    this->HasExternal = false;
  }
  void Reset();

  // ---- the instrument through its port (hssSimulationInstrument.cxx) ----
  /// The scene puts the instrument through a port (instrument.port).
  bool HasPort() const { return this->PortInUse; }
  const hss::port::Port& GetPort() const { return this->InstrumentPort; }
  const hss::port::Limits& GetInstrumentLimits() const { return this->S.Instrument.Limits; }
  /// The instrument's DOF: the tool (its mesh centre is the tip) goes to the
  /// tip of the shaft through the port (clamped to the limits). Disables the script.
  void SetInstrument(const hss::port::Dof& d);
  const hss::port::Dof& GetInstrument() const { return this->InstrumentDof; }
  /// The DOF that put the tip at the tool's start (shaft from the port).
  const hss::port::Dof& GetInstrumentStart() const { return this->InstrumentStartDof; }
  /// The instrument in use: "probe", "scalpel" (cuts when cut.enabled) or
  /// "grasper" (holds what it closes on); false for another name.
  bool SetInstrumentKind(const std::string& kind);
  const std::string& GetInstrumentKind() const { return this->InstrumentKind; }
  /// Grasper only: closing (true) holds the organ points within the grasp
  /// radius of the tool (springs to the tool, instrument.grasp_*), opening
  /// lets go. Returns how many points are held.
  int SetGrasp(bool closed);
  int GetNumberOfGraspedPoints() const { return static_cast<int>(this->Grasped.size()); }
  /// The blade (cut.blade) as the instrument holds it: its two ends in the
  /// tool's frame (m, from the tool mesh's centre), turned by the
  /// instrument's roll about its shaft, as the jaw plane turns (hssPort.h);
  /// cut.blade itself without a port. The cut sweeps it from where the last
  /// step left it to where the next step puts it, so a roll alone cuts too.
  void GetBlade(double a[3], double b[3]) const;

  // ---- state ----
  double GetTime() const { return this->Time; }
  int GetNumberOfOrgans() const;
  const std::string& GetOrganName(int i) const;
  /// Current positions of organ i (3 doubles per point), its tets (local ids).
  const double* GetOrganPoints(int i) const;
  std::int64_t GetOrganNumberOfPoints(int i) const;
  const std::vector<std::int64_t>& GetOrganTets(int i) const;
  const std::vector<std::array<std::int64_t, 3>>& GetOrganSurface(int i) const; ///< model ids
  std::int64_t GetOrganOffset(int i) const; ///< first model id of organ i
  /// Current tool vertex positions (world), its tets, its translation.
  const std::vector<glm::dvec3>& GetToolPoints() const { return this->ToolWorld; }
  const std::vector<std::int64_t>& GetToolTets() const { return this->ToolTets; }
  void GetToolPosition(double p[3]) const;
  const std::vector<ContactPoint>& GetContacts() const { return this->Contacts; }
  void GetFeedbackForce(double f[3]) const; ///< raw force on the tool (N)
  /// The cutter of organ i (nullptr when it is not cut): its mesh is the
  /// organ's (local ids), with the cut faces marked.
  const hss::cut::TetCutter* GetOrganCutter(int i) const { return this->Organs[i].Cutter.get(); }
  /// How many times cuts changed organ i's tets (0: as loaded).
  std::uint64_t GetOrganTopologyVersion(int i) const { return this->Organs[i].TopologyVersion; }
  /// For a consumer that keeps its own copy of an organ's topology (the
  /// renderer): with recording on, each cut step that changes organ i and
  /// each undo of its cuts leaves one TopologyEdit (hssTopologyEdit.h), in
  /// the edit's size; TakeTopologyEdits appends them to `out` and forgets
  /// them. Off by default: a scene pays only when someone keeps a copy.
  void SetRecordTopologyEdits(bool on);
  void TakeTopologyEdits(int i, std::vector<TopologyEdit>& out);
  /// Organ i's whole topology (tets, boundary and its cut faces) as a Reset
  /// edit: where a copy starts, or starts over.
  TopologyEdit GetOrganTopology(int i) const;
  /// Force (N) the last step's deformation response applied to each model
  /// vertex (organ i's vertices start at GetOrganOffset(i)); zero elsewhere.
  const std::vector<glm::dvec3>& GetContactForces() const { return this->ContactForce; }
  void GetDeviceForce(double f[3]) const; ///< after the force filter (N)
  LocalContactModel GetLocalContactModel() const { return this->Local; }
  const StepStatistics& GetStatistics() const { return this->Stats; }
  /// Makes the next step rebuild the near-tool element lists from the whole
  /// scene (a cut patches them; tests compare the two).
  void InvalidateNearRegion() { this->NearValid = false; }
  /// Kinetic + elastic energy of the organs (J), the energy the bound
  /// E <= GetInitialEnergy() + GetWorkDone() holds for. The elastic part is
  /// the integrator's own: for implicit and Verlet the nominal energy of the
  /// positions; for XPBD the energy of the elastic forces its last solve
  /// applied (TetModel::ForceEnergy: equal to the nominal one when the solve
  /// converged). An iteration-limited XPBD solve of a stiff material leaves
  /// strain with no force behind it: the next steps project it out at the
  /// solver's rate without ever releasing 1/2 k C^2 into motion (deformation
  /// and kinetic energy do not grow with k, the nominal energy grows as k),
  /// so it is a position error of the solver, not stored energy. With
  /// enough sub-steps the two agree (hss simulate reports both).
  double GetEnergy() const;
  /// Kinetic + nominal elastic energy (J): 1/2 k w C^2 of the positions at
  /// the material's stiffness, whatever the integrator.
  double GetNominalEnergy() const;

  double GetInitialEnergy() const { return this->InitialEnergy; }
  double GetWorkDone() const { return this->Work; } ///< |work| of the tool on the organs (J)
  double GetMaxDisplacement() const;
  /// Diagonal of the organs' rest bounding box (m).
  double GetSceneSize() const { return this->SceneSize; }
  /// Largest violation the contact solve leaves (m): response.contact_tolerance
  /// or 1e-3 of the tool's mean edge.
  double GetContactTolerance() const { return this->Tolerance; }
  bool IsFinite() const;
  /// The model diverged (only the explicit integrator beyond its stability
  /// limit does): its state is that of the start of the step that diverged,
  /// the forces are zero, and Step() refuses to go on until Reset().
  bool HasDiverged() const { return !this->StateFinite; }
  hss::deform::TetModel& GetModel() { return this->Model; }
  const std::string& GetLastError() const { return this->Error; }

private:
  struct Organ
  {
    std::string Name;
    std::vector<double> Points;
    std::vector<std::int64_t> Tets;
    std::vector<std::uint8_t> Fixed;
    std::vector<std::int64_t> GlobalTets;
    int Body = -1;
    std::unique_ptr<SurfaceQuery> Query;
    std::vector<std::uint8_t> SurfaceMask; ///< surface vertices (local ids)
    // The part near the tool (see Simulation::UpdateNearRegion): tets (local
    // and model ids), surface triangles, and the surface vertices to query.
    std::vector<std::int64_t> NearTets, NearGlobalTets;
    std::vector<std::int64_t> NearTetIds; ///< the near tets' indices (local)
    std::vector<std::array<std::int64_t, 3>> NearSurface;
    std::vector<std::uint8_t> NearMask;
    /// The near tets in runs of NearCluster (NearTetIds' order), each run's
    /// box from the positions NearX (made when first needed after a rebuild
    /// or a cut), and the near tets a cut step hands the cutter (NearSeeds).
    std::vector<std::array<glm::dvec3, 2>> NearClusterBox;
    bool NearClustersValid = false;
    std::vector<std::int64_t> NearSeeds;
    std::unique_ptr<hss::cut::TetCutter> Cutter; ///< cut.enabled and this organ is cut
    std::uint64_t TopologyVersion = 0;           ///< cut steps that changed its tets
    std::vector<std::int64_t> InputTets;         ///< the tets as loaded (Reset undoes cuts)
    std::int64_t InputPoints = 0;
    std::vector<TopologyEdit> Edits; ///< recorded, not yet taken
  };
  struct Spring
  {
    int Kind;
    std::int64_t Ids[4];
    double W[4];
    glm::dvec3 ToolLocal;    ///< tool-side end in the tool's frame (kind 0)
    std::int64_t ToolVertex; ///< tool-side end (kind 1)
    glm::dvec3 Entry;        ///< world contact point at insertion
    glm::dvec3 Direction;
  };
  bool LoadMesh(const std::string& name, std::vector<double>& pts, std::vector<std::int64_t>& tets,
    std::vector<std::uint8_t>* fixed, std::string* error);
  bool StepOnce(double dt, const glm::dvec3& target);
  // Cutting (hssSimulationCut.cxx).
  bool InitializeCutting(std::string& error);
  void CutStep(const glm::dvec3& from, const glm::dvec3& to, const glm::dvec3 (&blade)[2]);
  void CurrentBlade(glm::dvec3 (&blade)[2]) const;
  glm::dvec3 BladeEnds[2] = { glm::dvec3(0.0), glm::dvec3(0.0) }; ///< as the last step left it
  void ApplyCut(Organ& o, const hss::cut::StepResult& r);
  void PatchNearRegion(Organ& o, const hss::cut::StepResult& r);
  /// The near tets of organ o that can meet the box [lo, hi], which holds
  /// the blade's sweep grown by NearMotion(): whole runs of NearTetIds whose
  /// box at NearX meets it (each tet is within NearMotion() of its place
  /// there), in NearTetIds' order. A cut step's cutter tests these alone.
  const std::vector<std::int64_t>& NearSeeds(Organ& o, const glm::dvec3& lo, const glm::dvec3& hi);
  static constexpr std::size_t NearCluster = 16;
  void UndoCuts();
  void RecordEdit(Organ& o, const hss::cut::StepResult* r);
  // The instrument through its port (hssSimulationInstrument.cxx).
  bool InitializeInstrument(std::string& error);
  bool PortInUse = false;
  hss::port::Port InstrumentPort;
  hss::port::Dof InstrumentDof, InstrumentStartDof;
  /// Sets InstrumentDof (clamped) and InstrumentShaft from one pose, which
  /// it returns: the blade (CurrentBlade) takes the shaft from there.
  hss::port::Pose PlaceInstrument(const hss::port::Dof& d);
  glm::dvec3 InstrumentShaft{ 0.0 }; ///< the shaft's direction at InstrumentDof
  std::string InstrumentKind = "probe";
  bool CutWanted = false; ///< cut.enabled as the scene set it (the scalpel cuts)
  struct Grasp
  {
    std::int64_t Vertex;
    glm::dvec3 Offset; ///< from the tool's position when grasped
  };
  std::vector<Grasp> Grasped;
  bool GraspClosed = false;
  void AddGraspAnchors(std::vector<hss::deform::Anchor>& anchors);
  glm::dvec3 CutResistance = glm::dvec3(0.0); ///< this step's cutting force on the tool
  bool CutHappened = false;
  bool RecordEdits = false;
  void Preprocess();
  bool CheckExternalContacts(const glm::dvec3& toolPos, std::string& error) const;
  void UpdateNearRegion(const glm::dvec3& lo, const glm::dvec3& hi);
  void UpdateSprings();
  glm::dvec3 SpringToolEnd(const Spring& s) const;
  glm::dvec3 SpringOrganEnd(const Spring& s) const;
  void SolveContacts(double dt);
  double Violation(const ContactPoint& c) const;
  void AddHeldContacts();

  SimulationSettings S;
  std::vector<Organ> Organs;
  std::vector<double> ToolPointsIn;
  std::vector<glm::dvec3> ToolLocal, ToolWorld, ToolPrevWorld;
  std::vector<std::int64_t> ToolTets;
  std::vector<std::array<std::int64_t, 3>> ToolSurface;
  std::unique_ptr<SurfaceQuery> ToolQuery;
  glm::dvec3 ToolPos{ 0.0 }, ToolPrev{ 0.0 }, ToolStart{ 0.0 }, ToolDir{ 0.0 }, ToolTarget{ 0.0 };
  double ToolEdge = 0, OrganEdge = 0;
  hss::deform::TetModel Model;
  std::unique_ptr<hss::collision::Detector> Detector;
  std::vector<glm::dvec3> OrganFree; ///< last collision-free position, tool frame
  std::vector<glm::dvec3> ToolFree;  ///< last collision-free position, world
  std::vector<ContactPoint> Contacts;
  /// The contact response's contacts of the last step that pushed
  /// (AddHeldContacts carries them into the next step's Contacts).
  std::vector<ContactPoint> Held;
  std::vector<int> SolveAnchor; ///< per contact, its model anchor (-1: none)
  std::map<std::pair<int, std::int64_t>, Spring> Springs;
  std::vector<glm::dvec3> Elastic, ElasticBefore, ContactX;
  double Feedback[3] = { 0, 0, 0 }, Device[3] = { 0, 0, 0 };
  LocalContactModel Local;
  StepStatistics Stats;
  double Time = 0, InitialEnergy = 0, Work = 0, Tolerance = 0;
  std::uint64_t Version = 1, ToolVersion = 1;
  // per-step scratch, kept to avoid allocations
  std::vector<hss::collision::Object> Objects;
  std::vector<hss::collision::Contact> Found;
  std::vector<hss::collision::Contact> External; ///< for the next step (SetExternalContacts)
  std::vector<double> ExternalPositions;
  bool HasExternal = false;
  std::vector<std::uint8_t> OrganHit, ToolHit, ToolSurfaceMask;
  std::vector<std::int64_t> OrganHitList, ToolHitList, ContactIds;
  std::vector<hss::deform::Anchor> StepAnchors;
  std::vector<glm::dvec3> AnchorBefore, AnchorForceBefore, Moved;
  std::vector<double> Lambda;
  std::vector<glm::dvec3> ContactForce;
  std::vector<std::int64_t> ForceTouched;
  // Near region: elements whose box met [NearLo, NearHi] when the organs had
  // the positions NearX; valid while the region of interest, grown by how far
  // any vertex moved since, stays inside it.
  glm::dvec3 NearLo{ 0.0 }, NearHi{ -1.0 };
  std::vector<glm::dvec3> NearX;
  bool NearValid = false;
  // How far any point is from NearX, once per step (the cut and the
  // detection both need it; NearMotion() computes it, Step forgets it).
  double NearMoved = -1;
  double NearMotion();
  bool StateFinite = true;
  std::vector<glm::dvec3> SafeX, SafeV; ///< the state at the start of the step
  double NearMargin = 0;
  double SceneSize = 0; ///< diagonal of the organs' rest bounding box (m)
  double TotalMass = 0; ///< kg
  std::vector<std::pair<std::int64_t, bool>> ToolCandidates; ///< vertex, tunnelling only
  bool Initialized = false;
  std::string Error;
};
} // namespace hss::response

#endif
