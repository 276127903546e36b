/**
 * @class   vtkHSSCollisionDetection
 * @brief   vertex-in-tetrahedron contacts between any number of tet meshes
 *
 * Every vtkUnstructuredGrid connected to the repeatable input port 0 is one
 * object (object index = connection index). The filter finds every vertex of
 * one object that lies inside a tetrahedron of another (or, with
 * SelfCollision, of the same object, never one of its own vertices), with
 * hierarchical spatial hashing, a uniform hash grid, or brute force; the
 * three give the same contacts.
 *
 * Output 0 (vtkPolyData): one vertex cell per contact at the vertex position,
 * point arrays `VertexObject`, `VertexId`, `TetObject`, `TetId` and
 * `Barycentric` (4 components); field data `BuildMs`, `QueryMs`, `NarrowMs`,
 * `TotalMs`, `Candidates`, `Contacts`, `DegenerateTets`, `RehashedObjects`,
 * `Levels`, `CellSize`.
 * Output 1 (vtkMultiBlockDataSet): block i is input i (shallow copy) with the
 * point array `Colliding` (1 where the vertex is inside another object's tet
 * or is a vertex of a tet that contains one) and the cell array
 * `CollidingTet` (1 for tets containing a contact vertex).
 *
 * Inputs whose points did not change between executions are not re-hashed.
 * Bad input (non-tetrahedral cells, NaN/inf points) is an error and produces
 * empty outputs; zero-volume tets are skipped with a warning.
 *
 * In a distributed run every rank requests the whole of each input and
 * queries only its share of the vertices (a slab along x of all objects'
 * vertices, each vertex in exactly one piece), so the union of all ranks'
 * contacts is exactly the single-process result, and each rank hashes only
 * the tets its slab can reach.
 *
 * @code
 * auto cd = vtkSmartPointer<vtkHSSCollisionDetection>::New();
 * cd->AddInputConnection(kidney->GetOutputPort());
 * cd->AddInputConnection(tool->GetOutputPort());
 * cd->SetMethodToHierarchical();
 * cd->Update();
 * vtkPolyData* contacts = cd->GetOutput();
 * @endcode
 */
#ifndef vtkHSSCollisionDetection_h
#define vtkHSSCollisionDetection_h

#include "hssFiltersCollisionModule.h"
#include "vtkPolyDataAlgorithm.h"

#include <memory>
#include <string>

class vtkMultiBlockDataSet;
class vtkUnstructuredGrid;

class HSSFILTERSCOLLISION_EXPORT vtkHSSCollisionDetection : public vtkPolyDataAlgorithm
{
public:
  static vtkHSSCollisionDetection* New();
  vtkTypeMacro(vtkHSSCollisionDetection, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum Methods
  {
    HIERARCHICAL = 0,
    UNIFORM = 1,
    BRUTE_FORCE = 2
  };

  ///@{
  /// Broad phase: HIERARCHICAL (default), UNIFORM or BRUTE_FORCE.
  vtkSetClampMacro(Method, int, HIERARCHICAL, BRUTE_FORCE);
  vtkGetMacro(Method, int);
  void SetMethodToHierarchical() { this->SetMethod(HIERARCHICAL); }
  void SetMethodToUniform() { this->SetMethod(UNIFORM); }
  void SetMethodToBruteForce() { this->SetMethod(BRUTE_FORCE); }
  const char* GetMethodAsString();
  ///@}

  ///@{
  /// Uniform grid cell size; 0 (default) uses the average edge length.
  vtkSetClampMacro(CellSize, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(CellSize, double);
  ///@}

  ///@{
  /// Hash table size per object (rounded up to a prime); 0 = automatic.
  vtkSetClampMacro(TableSize, vtkIdType, 0, VTK_ID_MAX);
  vtkGetMacro(TableSize, vtkIdType);
  ///@}

  ///@{
  /// Also test each object's vertices against its own tets. Off by default.
  vtkSetMacro(SelfCollision, bool);
  vtkGetMacro(SelfCollision, bool);
  vtkBooleanMacro(SelfCollision, bool);
  ///@}

  ///@{
  /// Query only boundary-surface vertices (approximate: a vertex deep inside
  /// an object is not reported). Off by default.
  vtkSetMacro(SurfaceOnly, bool);
  vtkGetMacro(SurfaceOnly, bool);
  vtkBooleanMacro(SurfaceOnly, bool);
  ///@}

  ///@{
  /// Use several threads (vtkSMPTools). Results do not depend on it.
  vtkSetMacro(Threaded, bool);
  vtkGetMacro(Threaded, bool);
  vtkBooleanMacro(Threaded, bool);
  ///@}

  ///@{
  /// Object-pair mask. By default every pair of distinct objects is tested.
  /// SetPairEnabled(a, b, false) turns a pair off (both directions).
  void SetPairEnabled(int a, int b, bool on);
  bool GetPairEnabled(int a, int b);
  void EnableAllPairs();
  ///@}

  ///@{
  /// The same mask as text, for ParaView and scripts: empty = all pairs;
  /// otherwise only the listed pairs, e.g. "0-1 0-2" (self pairs like "1-1"
  /// also need SelfCollision to be meaningful, and turn it on for that object).
  void SetObjectPairs(const char* pairs);
  vtkGetStringMacro(ObjectPairs);
  ///@}

  /// Output 1: the inputs with `Colliding` / `CollidingTet` arrays.
  vtkMultiBlockDataSet* GetCollidingObjects();

  /// Number of contacts found by the last execution.
  vtkGetMacro(NumberOfContacts, vtkIdType);

protected:
  vtkHSSCollisionDetection();
  ~vtkHSSCollisionDetection() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int FillOutputPortInformation(int port, vtkInformation* info) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  int Method = HIERARCHICAL;
  double CellSize = 0.0;
  vtkIdType TableSize = 0;
  bool SelfCollision = false;
  bool SurfaceOnly = false;
  bool Threaded = true;
  char* ObjectPairs = nullptr;
  vtkIdType NumberOfContacts = 0;

private:
  vtkHSSCollisionDetection(const vtkHSSCollisionDetection&) = delete;
  void operator=(const vtkHSSCollisionDetection&) = delete;

  struct Internals;
  std::unique_ptr<Internals> Internal;
};

#endif
