/**
 * @class   vtkHSSCollisionResponse
 * @brief   Soft-tissue collision response on tetrahedral grids: detection,
 *          backtracking, the deformation response and the feedback force,
 *          with its own detection or the contacts of vtkHSSCollisionDetection.
 *
 * Input port 0 (repeatable): the organs, vtkUnstructuredGrid of tetrahedra
 * in their rest shape (SI units), each optionally with a point array "Fixed"
 * (non-zero: the vertex never moves). Organs after the first are attached to
 * the first (a tumour on a kidney). Input port 1: the tool, a tetrahedral
 * grid moved rigidly: each update moves the simulated tool to the current
 * translation of this grid (its centroid), and advances NumberOfSteps steps
 * of TimeStep seconds (hss::response::Simulation, the same object the CLI
 * and the application use). The state is kept between updates; it is rebuilt
 * when an organ's topology or the settings change, or on Reset().
 *
 * Output: a vtkMultiBlockDataSet with one block per organ (the deformed
 * grid, named after the input's index: "organ0", ...) and a last block
 * "tool" (the tool where the simulation has it). Organ blocks carry point
 * arrays "Displacement" (m) and "ContactForce" (N, what the deformation
 * response applied in the last step). The output's field data carries
 * "FeedbackForce" (N, the raw force on the tool), "DeviceForce" (N, after the
 * force filter), "Contacts", "PenetrationAfter" (m), "Energy" (J), "Time" (s)
 * and the last step's cost next to that accuracy: "DetectMs", "PreprocessMs",
 * "DeformMs", "FeedbackMs" and "StepMs".
 *
 * Input port 2 (optional): contacts from a detection run elsewhere, the
 * vtkPolyData output 0 of vtkHSSCollisionDetection (one point per
 * (vertex, tet) contact at the vertex position, point arrays VertexObject,
 * VertexId, TetObject, TetId and Barycentric with 4 components). When it is
 * connected, the step uses these contacts instead of its own detection. The
 * detection's objects (its input connections) must be, in this order, the
 * organs as they are now (this filter's previous output blocks 0..n-1, or
 * the inputs before the first update), then the tool where this update puts
 * it (the tool input): block order of this filter's output. The contacts
 * describe one state, so NumberOfSteps must be 1. Everything is checked
 * before the step: missing arrays, wrong component counts, arrays whose
 * length differs from the number of points, object, vertex or tet ids out
 * of range, and contacts whose position or barycentric point is not where
 * the simulation has that vertex (contacts of another state or object
 * order) are errors naming the problem, and the step does not happen (no
 * time passes, nothing moves). Contacts between two organs or within one
 * object are ignored, as are vertices off the surface (the own detection
 * queries tool-organ pairs and surface vertices only), so a step with the
 * detection filter's contacts gives the same result as one with the own
 * detection.
 *
 * @code
 * detect->AddInputData(organ0_now); detect->AddInputData(tool_next);  // organs, then the tool
 * response->SetInputData(0, kidney); response->SetToolData(tool_next);
 * response->SetContactsConnection(detect->GetOutputPort(0));
 * response->Update();
 * @endcode
 *
 * The steps are chosen by name: Deformation "penalty" | "contact" | "spring",
 * Feedback "penalty" | "deformable" | "spring", Integrator "xpbd" | "implicit"
 * | "verlet"; any other scene key (see hssSimulation.h) with SetParameter().
 * A scene file (JSON) can give the defaults (SceneFile; its meshes are not
 * loaded: the inputs are the meshes). Options a scene does not use are never built.
 */
#ifndef vtkHSSCollisionResponse_h
#define vtkHSSCollisionResponse_h

#include "hssFiltersResponseModule.h" // export macro
#include "vtkMultiBlockDataSetAlgorithm.h"

#include <map>    // for std::map
#include <memory> // for std::unique_ptr
#include <string> // for std::string

namespace hss
{
namespace response // (the VTK 9.1 wrapper parser reads no nested namespace names)
{
class Simulation;
}
}

class HSSFILTERSRESPONSE_EXPORT vtkHSSCollisionResponse : public vtkMultiBlockDataSetAlgorithm
{
public:
  static vtkHSSCollisionResponse* New();
  vtkTypeMacro(vtkHSSCollisionResponse, vtkMultiBlockDataSetAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// The tool grid (input port 1).
  void SetToolConnection(vtkAlgorithmOutput* output) { this->SetInputConnection(1, output); }
  void SetToolData(vtkDataObject* tool) { this->SetInputData(1, tool); }

  ///@{
  /// Optional contacts (input port 2, see the class description); without
  /// them the filter detects contacts itself.
  void SetContactsConnection(vtkAlgorithmOutput* output) { this->SetInputConnection(2, output); }
  void SetContactsData(vtkDataObject* contacts) { this->SetInputData(2, contacts); }
  ///@}

  ///@{
  /// Step choices by name (see the class description).
  vtkSetStdStringFromCharMacro(Deformation);
  vtkGetCharFromStdStringMacro(Deformation);
  vtkSetStdStringFromCharMacro(Feedback);
  vtkGetCharFromStdStringMacro(Feedback);
  vtkSetStdStringFromCharMacro(Integrator);
  vtkGetCharFromStdStringMacro(Integrator);
  ///@}

  ///@{
  /// Tissue stiffness (Pa: distance; volume 10x, area 1/3 of it), force
  /// threshold of the device (N). Values <= 0 keep the scene's.
  vtkSetMacro(TissueStiffness, double);
  vtkGetMacro(TissueStiffness, double);
  vtkSetMacro(ForceThreshold, double);
  vtkGetMacro(ForceThreshold, double);
  ///@}

  ///@{
  /// Time step (s) and steps per update.
  vtkSetMacro(TimeStep, double);
  vtkGetMacro(TimeStep, double);
  vtkSetClampMacro(NumberOfSteps, int, 0, 1000000);
  vtkGetMacro(NumberOfSteps, int);
  ///@}

  /// Optional JSON scene whose settings are the defaults.
  vtkSetStdStringFromCharMacro(SceneFile);
  vtkGetCharFromStdStringMacro(SceneFile);

  /// Any simulation key (e.g. "response.contact_iterations", "10").
  void SetParameter(const char* key, const char* value);
  void ClearParameters();

  /// Starts again from the rest shapes at the next update.
  void Reset();

  ///@{
  /// Results of the last update.
  vtkGetVector3Macro(FeedbackForce, double);
  vtkGetVector3Macro(DeviceForce, double);
  vtkGetMacro(NumberOfContacts, int);
  vtkGetMacro(SimulationTime, double);
  /// True when the last update used the contacts of input port 2.
  vtkGetMacro(UsedExternalContacts, bool);
  ///@}

protected:
  vtkHSSCollisionResponse();
  ~vtkHSSCollisionResponse() override;
  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  std::string Deformation = "contact";
  std::string Feedback = "spring";
  std::string Integrator = "xpbd";
  std::string SceneFile;
  double TissueStiffness = 0;
  double ForceThreshold = 0;
  double TimeStep = 0.001;
  int NumberOfSteps = 1;
  std::map<std::string, std::string> Parameters;
  double FeedbackForce[3] = { 0, 0, 0 };
  double DeviceForce[3] = { 0, 0, 0 };
  int NumberOfContacts = 0;
  double SimulationTime = 0;
  bool UsedExternalContacts = false;

private:
  vtkHSSCollisionResponse(const vtkHSSCollisionResponse&) = delete;
  void operator=(const vtkHSSCollisionResponse&) = delete;
  std::unique_ptr<hss::response::Simulation> Sim;
  std::string BuiltKey; ///< settings and topology the simulation was built for
  double ToolStart[3] = { 0, 0, 0 };
};

#endif
