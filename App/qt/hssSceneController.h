// The app's one integration point with the simulation: loads the training
// scene (kidney, tumour, sphere tool), moves the tool to the device position,
// steps the project's pipeline and hands the app what it shows and feels:
// the current meshes with their collision flags, contacts, the feedback force
// and the local contact model for the haptic loop.
//
// Everything physical is hss::response::Simulation (Filters/Response): the
// tissue model, collision detection, backtracking, the deformation and
// feedback responses. This class adapts it to the app: VTK grids for display
// with `Colliding` flags on the points in contact, the tool's contact state
// for the metrics, and the local contact model for the haptic loop.
#ifndef hssSceneController_h
#define hssSceneController_h

#include "hssTopologyEdit.h"

#include "vtkSmartPointer.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

class vtkUnstructuredGrid;

namespace hss::response
{
class Simulation;
struct PhysicsSnapshot;
struct OrganMesh;
}

namespace hss::app
{
struct ResponseOptions
{
  std::string Deformation = "contact"; ///< penalty | contact | spring
  std::string Feedback = "spring";     ///< penalty | deformable | spring
  double ForceThreshold = 2.0;         ///< N, force filter output range
  double CommonForce = 5.0;            ///< N, force filter common force
};

class SceneController
{
public:
  enum ObjectIndex
  {
    Kidney = 0,
    Tumour = 1,
    Tool = 2
  };

  SceneController();
  ~SceneController();

  /// Loads the scene. `sceneFile` empty = the default training scene
  /// (Data/scenes/training.json, the clinical preset); meshes come from
  /// `dataDir` (see hssAppData.h). `sets` are KEY=VALUE settings of the
  /// simulation applied after the scene file (hss::response::Simulation::Set).
  bool Load(const std::string& sceneFile, const std::string& dataDir,
    const std::vector<std::string>& sets, std::string& error);
  /// The scene file used when none is given ("" if none is found).
  static std::string DefaultSceneFile();

  /// Checks response options and remembers them; Apply() sets them on a
  /// simulation (on the physics thread, see TrainingSession::SetOptions).
  bool SetOptions(const ResponseOptions& o, std::string& error);
  const ResponseOptions& GetOptions() const { return this->Options; }
  static void Apply(const ResponseOptions& o, hss::response::Simulation& sim);

  /// The display grids, flags and figures from the physics' newest snapshot
  /// (GUI thread).
  void Update(const hss::response::PhysicsSnapshot& s);

  /// The objects as last computed; organs carry `Colliding` point flags.
  vtkUnstructuredGrid* GetObject(int i) const;
  const std::string& GetObjectName(int i) const { return this->Names[i]; }
  int GetNumberOfContacts() const { return this->NumberOfContacts; }
  bool GetToolInTumour() const { return this->ToolInTumour; }
  bool GetToolTouchesKidney() const { return this->ToolTouchesKidney; }
  /// Feedback force on the tool (N), before the force filter.
  const double* GetFeedbackForce() const { return this->FeedbackForce; }
  /// The part of it exerted by healthy tissue (N, magnitude).
  double GetHealthyForce() const { return this->HealthyForce; }
  /// The simulation: touch it only before the physics thread starts (and
  /// through PhysicsRunner::Post after).
  hss::response::Simulation& GetSimulation() { return *this->Sim; }

  const double* GetToolStart() const { return this->ToolStart; }
  const double* GetToolCenter() const { return this->ToolCenter; }
  double GetToolRadius() const { return this->ToolRadius; }
  /// Unit direction from the tool's start toward the tissue (the scripted push).
  const double* GetPushDirection() const { return this->PushDirection; }
  /// Distance along it from the tool's start to the nearest tissue vertex,
  /// less the tool's radius (m).
  double GetApproachDistance() const { return this->ApproachDistance; }

  double GetTime() const { return this->Time; }
  double GetLastStepMs() const { return this->LastStepMs; }
  /// Snapshot step number of the last Update().
  unsigned long long GetStep() const { return this->StepCount; }
  std::string BackendDescription() const;
  /// The simulation's last error ("" if none).
  const std::string& GetLastError() const { return this->LastError; }
  /// The scene cuts (cut.enabled, with a cut.blade). It reads the
  /// simulation's settings: call it before the physics thread starts.
  bool Cuts() const;
  /// The tool's cutting edge, its two ends relative to the tool's centre
  /// (m, 6 values), as the newest snapshot holds it: turned by the
  /// instrument's roll (Simulation::GetBlade).
  const double* GetBlade() const { return this->Blade; }
  /// Organ i's tets and boundary as shown (after the cuts the snapshots
  /// reported), and its version (0: as loaded). The grid's cells follow
  /// it; the view takes its surface changes (OrganTopology::Take...).
  const hss::response::OrganTopology& GetTopology(int i) const { return this->Topo[i]; }
  hss::response::OrganTopology& GetTopology(int i) { return this->Topo[i]; }
  std::uint64_t GetTopologyVersion(int i) const { return this->Topo[i].Version(); }

private:
  ResponseOptions Options;
  std::string Names[3];
  vtkSmartPointer<vtkUnstructuredGrid> Grids[3];
  std::unique_ptr<hss::response::Simulation> Sim;
  double ToolStart[3] = { 0, 0, 0 };
  double ToolCenter[3] = { 0, 0, 0 };
  double Blade[6] = { 0, 0, 0, 0, 0, 0 };
  double ToolRadius = 0.004;
  double PushDirection[3] = { 0, 0, -1 };
  double ApproachDistance = 0;
  double FeedbackForce[3] = { 0, 0, 0 };
  double HealthyForce = 0;
  int NumberOfContacts = 0;
  bool ToolInTumour = false;
  bool ToolTouchesKidney = false;
  unsigned long long StepCount = 0;
  double Time = 0;
  double LastStepMs = 0;
  std::string LastError;
  hss::response::OrganTopology Topo[2];
  void FollowTopology(int i, const hss::response::PhysicsSnapshot& snap);
};
} // namespace hss::app

#endif
