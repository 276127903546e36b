// vtkHSSTetGenMesher: closed triangle surface (vtkPolyData) in, tetrahedral
// vtkUnstructuredGrid out, through the TetGen library.
//
// Usage:
//   vtkNew<vtkHSSTetGenMesher> mesher;
//   mesher->SetInputConnection(surface->GetOutputPort()); // closed, triangles
//   mesher->SetRadiusEdgeRatio(2.0);  // quality bound (TetGen "q"), 0 = off
//   mesher->SetMaxTetVolume(1e-7);    // volume bound (TetGen "a"), 0 = off
//   // or: mesher->SetTargetEdgeLength(0.004); // volume bound of a regular
//   //     tet of that edge length (the smaller of the two bounds wins)
//   mesher->Update();
//   if (mesher->GetErrorMessage()[0]) { /* failed, output is empty */ }
//
// Before TetGen runs, the input is checked in plain C++: triangles only, no
// NaN/inf coordinates, closed (no boundary edges) and manifold (no edge used
// by more than two triangles). Self-intersections are then detected with
// TetGen's "d" switch. The meshing itself runs in a child process (the helper
// executable hss-tetgen, started with posix_spawn), so
// a crash or exit() inside TetGen becomes an error message ("TetGen crashed
// with signal 11 ...") instead of taking the caller down. Every failure is
// reported with vtkErrorMacro and kept in GetErrorMessage(); the output is
// then empty. The output holds only VTK_TETRA cells, all with positive
// volume in VTK's orientation convention; TetGen is deterministic, so equal
// inputs and settings give identical meshes.
#ifndef vtkHSSTetGenMesher_h
#define vtkHSSTetGenMesher_h

#include "hssFiltersMeshingModule.h" // export macro
#include "vtkUnstructuredGridAlgorithm.h"

#include <string> // for ErrorMessage

class HSSFILTERSMESHING_EXPORT vtkHSSTetGenMesher : public vtkUnstructuredGridAlgorithm
{
public:
  static vtkHSSTetGenMesher* New();
  vtkTypeMacro(vtkHSSTetGenMesher, vtkUnstructuredGridAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// Radius-edge ratio bound (TetGen "q"); values <= 0 disable quality
  /// refinement. TetGen needs > 1 to terminate reliably; default 2.0.
  vtkSetMacro(RadiusEdgeRatio, double);
  vtkGetMacro(RadiusEdgeRatio, double);

  /// Minimum dihedral angle in degrees asked of the quality refinement
  /// (TetGen "q<ratio>/<angle>"); 0 = TetGen's default. Default 0.
  vtkSetMacro(MinDihedralAngle, double);
  vtkGetMacro(MinDihedralAngle, double);

  /// Maximum tetrahedron volume (TetGen "a"), in the input's units cubed;
  /// <= 0 means no bound. Default 0.
  vtkSetMacro(MaxTetVolume, double);
  vtkGetMacro(MaxTetVolume, double);

  /// Target edge length; when > 0 it sets a volume bound equal to the volume
  /// of a regular tetrahedron of that edge (L^3 / (6 sqrt 2)). Default 0.
  vtkSetMacro(TargetEdgeLength, double);
  vtkGetMacro(TargetEdgeLength, double);

  /// Keep the input surface triangles unsplit (TetGen "Y"). Default off.
  vtkSetMacro(PreserveSurface, bool);
  vtkGetMacro(PreserveSurface, bool);
  vtkBooleanMacro(PreserveSurface, bool);

  /// Further TetGen switches appended as given, e.g. "O7/7" (more mesh
  /// optimisation) or "T1e-10" (tolerance). Default none. Must not contain
  /// switches that change the output kind (r, o2, ...).
  vtkSetStringMacro(ExtraSwitches);
  vtkGetStringMacro(ExtraSwitches);

  /// A point array of the input surface (one component, finite, > 0) that
  /// gives the edge length wanted near each point: TetGen's sizing function
  /// ("m"), interpolated inside, so that a mesh can be fine where the tool
  /// works and coarse elsewhere. The surface triangles are split where they
  /// are longer (so PreserveSurface should be off). Default none.
  vtkSetStringMacro(SizingArrayName);
  vtkGetStringMacro(SizingArrayName);

  /// Run TetGen's self-intersection check ("d") before meshing. Default on.
  vtkSetMacro(CheckSelfIntersections, bool);
  vtkGetMacro(CheckSelfIntersections, bool);
  vtkBooleanMacro(CheckSelfIntersections, bool);

  /// Run the meshing in a child process, the helper executable hss-tetgen
  /// started with posix_spawn (crash containment, safe in threaded and MPI
  /// hosts; HSS_TETGEN_HELPER overrides where it is looked for). Default on;
  /// off runs TetGen in this process (faster, but a TetGen crash is fatal).
  vtkSetMacro(UseSubprocess, bool);
  vtkGetMacro(UseSubprocess, bool);
  vtkBooleanMacro(UseSubprocess, bool);

  /// Seconds the TetGen process may run before it is stopped (an error);
  /// <= 0 means no limit. Only with UseSubprocess. Default 600.
  vtkSetMacro(TimeLimit, double);
  vtkGetMacro(TimeLimit, double);

  /// The volume bound the switches use: the smaller of MaxTetVolume and the
  /// TargetEdgeLength bound (0 = none).
  double GetEffectiveMaxTetVolume() const;

  /// The TetGen switches the last update used, e.g. "pq2.000000a0.1Q".
  const char* GetSwitches() const { return this->Switches.c_str(); }

  /// Empty after a successful update, else the message that was reported.
  const char* GetErrorMessage() const { return this->ErrorMessage.c_str(); }

  /// Diagnostics of the last input check.
  vtkGetMacro(NumberOfBoundaryEdges, vtkIdType);
  vtkGetMacro(NumberOfNonManifoldEdges, vtkIdType);
  vtkGetMacro(NumberOfIntersectingFaces, vtkIdType);

protected:
  vtkHSSTetGenMesher();
  ~vtkHSSTetGenMesher() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  double RadiusEdgeRatio = 2.0;
  double MinDihedralAngle = 0.0;
  double MaxTetVolume = 0.0;
  double TargetEdgeLength = 0.0;
  bool PreserveSurface = false;
  bool CheckSelfIntersections = true;
  bool UseSubprocess = true;
  double TimeLimit = 600.0;
  char* ExtraSwitches = nullptr;
  char* SizingArrayName = nullptr;

  std::string BuildSwitches() const;
  int Fail(const std::string& message); ///< reports, keeps the message, returns 0

  std::string Switches;
  std::string ErrorMessage;
  vtkIdType NumberOfBoundaryEdges = 0;
  vtkIdType NumberOfNonManifoldEdges = 0;
  vtkIdType NumberOfIntersectingFaces = 0;

private:
  vtkHSSTetGenMesher(const vtkHSSTetGenMesher&) = delete;
  void operator=(const vtkHSSTetGenMesher&) = delete;
};

#endif
