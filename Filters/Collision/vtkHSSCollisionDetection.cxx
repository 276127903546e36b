#include "vtkHSSCollisionDetection.h"

#include "hssParse.h"

#include "hssCollisionKernel.h"
#include "hssCollisionVTK.h"

#include <climits>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIdTypeArray.h>
#include <vtkInformation.h>
#include <vtkInformationVector.h>
#include <vtkIntArray.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkMultiProcessController.h>
#include <vtkObjectFactory.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkStreamingDemandDrivenPipeline.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>

#include <algorithm>
#include <iterator>
#include <sstream>
#include <utility>
#include <vector>

vtkStandardNewMacro(vtkHSSCollisionDetection);

struct vtkHSSCollisionDetection::Internals
{
  hss::collision::Detector Detector;
  std::vector<std::pair<int, int>> ExplicitPairs; // from SetPairEnabled
  std::vector<std::pair<std::pair<int, int>, bool>> PairSettings;
};

vtkHSSCollisionDetection::vtkHSSCollisionDetection()
  : Internal(new Internals)
{
  this->SetNumberOfInputPorts(1);
  this->SetNumberOfOutputPorts(2);
}

vtkHSSCollisionDetection::~vtkHSSCollisionDetection()
{
  this->SetObjectPairs(nullptr);
}

const char* vtkHSSCollisionDetection::GetMethodAsString()
{
  return hss::collision::MethodName(static_cast<hss::collision::Method>(this->Method));
}

void vtkHSSCollisionDetection::SetPairEnabled(int a, int b, bool on)
{
  for (auto& ps : this->Internal->PairSettings)
  {
    if (ps.first == std::make_pair(std::min(a, b), std::max(a, b)))
    {
      if (ps.second != on)
      {
        ps.second = on;
        this->Modified();
      }
      return;
    }
  }
  this->Internal->PairSettings.push_back({ { std::min(a, b), std::max(a, b) }, on });
  this->Modified();
}

bool vtkHSSCollisionDetection::GetPairEnabled(int a, int b)
{
  for (const auto& ps : this->Internal->PairSettings)
  {
    if (ps.first == std::make_pair(std::min(a, b), std::max(a, b)))
    {
      return ps.second;
    }
  }
  if (this->ObjectPairs && *this->ObjectPairs)
  {
    for (const auto& p : this->Internal->ExplicitPairs)
    {
      if (p == std::make_pair(std::min(a, b), std::max(a, b)))
      {
        return true;
      }
    }
    return false;
  }
  return a != b || this->SelfCollision;
}

void vtkHSSCollisionDetection::EnableAllPairs()
{
  this->Internal->PairSettings.clear();
  this->SetObjectPairs(nullptr);
  this->Modified();
}

void vtkHSSCollisionDetection::SetObjectPairs(const char* pairs)
{
  const std::string next = pairs ? pairs : "";
  const std::string prev = this->ObjectPairs ? this->ObjectPairs : "";
  if (next == prev && (pairs != nullptr) == (this->ObjectPairs != nullptr))
  {
    return;
  }
  delete[] this->ObjectPairs;
  this->ObjectPairs = nullptr;
  if (pairs)
  {
    this->ObjectPairs = new char[next.size() + 1];
    std::copy(next.begin(), next.end(), this->ObjectPairs);
    this->ObjectPairs[next.size()] = '\0';
  }
  // Parse "a-b a-b ..." (commas or spaces between pairs).
  this->Internal->ExplicitPairs.clear();
  std::string text = next;
  for (char& c : text)
  {
    if (c == ',' || c == ';')
    {
      c = ' ';
    }
  }
  std::istringstream in(text);
  std::string tok;
  while (in >> tok)
  {
    const auto dash = tok.find_first_of("-:");
    long long a = -1;
    long long b = -1;
    if (dash == std::string::npos || !hss::ParseInteger(tok.substr(0, dash), a) ||
      !hss::ParseInteger(tok.substr(dash + 1), b) || a > INT_MAX || b > INT_MAX)
    {
      a = b = -1;
    }
    if (a < 0 || b < 0)
    {
      vtkErrorMacro("ObjectPairs: cannot read '" << tok << "' (expected pairs like 0-1)");
      continue;
    }
    this->Internal->ExplicitPairs.emplace_back(
      static_cast<int>(std::min(a, b)), static_cast<int>(std::max(a, b)));
  }
  this->Modified();
}

vtkMultiBlockDataSet* vtkHSSCollisionDetection::GetCollidingObjects()
{
  return vtkMultiBlockDataSet::SafeDownCast(this->GetOutputDataObject(1));
}

int vtkHSSCollisionDetection::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkUnstructuredGrid");
  info->Set(vtkAlgorithm::INPUT_IS_REPEATABLE(), 1);
  return 1;
}

int vtkHSSCollisionDetection::FillOutputPortInformation(int port, vtkInformation* info)
{
  info->Set(vtkDataObject::DATA_TYPE_NAME(), port == 0 ? "vtkPolyData" : "vtkMultiBlockDataSet");
  return 1;
}

int vtkHSSCollisionDetection::RequestUpdateExtent(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector*)
{
  // Every rank needs every tet it could touch: ask for the whole of each input.
  // RequestData then queries only this piece's share of the vertices.
  const int n = inputVector[0]->GetNumberOfInformationObjects();
  for (int i = 0; i < n; ++i)
  {
    vtkInformation* in = inputVector[0]->GetInformationObject(i);
    in->Set(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER(), 0);
    in->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES(), 1);
    in->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_GHOST_LEVELS(), 0);
    in->Set(vtkStreamingDemandDrivenPipeline::EXACT_EXTENT(), 1);
  }
  return 1;
}

namespace
{
template<typename A>
vtkSmartPointer<A> NamedArray(const char* name, int comps, vtkIdType n)
{
  auto a = vtkSmartPointer<A>::New();
  a->SetName(name);
  a->SetNumberOfComponents(comps);
  a->SetNumberOfTuples(n);
  return a;
}

void AddField(vtkFieldData* fd, const char* name, double value)
{
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName(name);
  a->InsertNextValue(value);
  fd->AddArray(a);
}
} // namespace

int vtkHSSCollisionDetection::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkPolyData* contactsOut = vtkPolyData::GetData(outputVector, 0);
  vtkMultiBlockDataSet* objectsOut = vtkMultiBlockDataSet::GetData(outputVector, 1);
  this->NumberOfContacts = 0;
  const int n = inputVector[0]->GetNumberOfInformationObjects();
  objectsOut->SetNumberOfBlocks(0);

  // This rank's share of every object's vertices.
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  int piece = 0;
  int pieces = 1;
  if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER()))
  {
    piece = outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER());
    pieces = std::max(1, outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES()));
  }

  std::vector<hss::collision::GridObject> grids(static_cast<size_t>(n));
  std::vector<vtkUnstructuredGrid*> inputs(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i)
  {
    inputs[i] = vtkUnstructuredGrid::GetData(inputVector[0], i);
    std::string error;
    if (!hss::collision::ExtractGridObject(inputs[i], this->SurfaceOnly, grids[i], error))
    {
      vtkErrorMacro("Input " << i << ": " << error << ". No contacts computed.");
      return 0;
    }
  }
  // A distributed run splits the vertices of all objects spatially: ordered
  // by (x, object, id), piece p queries positions [N p / P, N (p + 1) / P).
  // Every vertex belongs to exactly one piece, and a piece's vertices fill
  // one slab, so each rank hashes only the tets its slab can reach.
  // Output 1 (below) carries the flags of every piece's contacts: reduced
  // over the ranks when the pieces are the ranks; otherwise piece 0 queries
  // all vertices and keeps its own share for output 0.
  vtkMultiProcessController* controller = vtkMultiProcessController::GetGlobalController();
  const bool reduce = pieces > 1 && controller && controller->GetNumberOfProcesses() == pieces &&
    controller->GetLocalProcessId() == piece;
  const bool queryAll = pieces > 1 && !reduce && piece == 0;
  std::vector<std::vector<std::uint8_t>> pieceMasks(static_cast<size_t>(n));
  if (pieces > 1)
  {
    struct Vertex
    {
      double X;
      int Object;
      vtkIdType Id;
    };
    std::vector<Vertex> all;
    for (int i = 0; i < n; ++i)
    {
      const auto& view = grids[i].View;
      for (vtkIdType v = 0; v < view.NumberOfPoints; ++v)
      {
        if (!view.QueryMask || view.QueryMask[v])
        {
          all.push_back(Vertex{ view.Points[3 * v], i, v });
        }
      }
    }
    std::sort(all.begin(), all.end(),
      [](const Vertex& a, const Vertex& b) {
        return a.X != b.X ? a.X < b.X : (a.Object != b.Object ? a.Object < b.Object : a.Id < b.Id);
      });
    for (int i = 0; i < n; ++i)
    {
      pieceMasks[i].assign(static_cast<size_t>(grids[i].View.NumberOfPoints), 0);
    }
    const auto total = static_cast<vtkIdType>(all.size());
    for (vtkIdType k = total * piece / pieces; k < total * (piece + 1) / pieces; ++k)
    {
      pieceMasks[all[k].Object][all[k].Id] = 1;
    }
    for (int i = 0; i < n && !queryAll; ++i)
    {
      grids[i].View.QueryMask = pieceMasks[i].data();
    }
  }
  this->UpdateProgress(0.1);

  hss::collision::Settings s;
  s.Algorithm = static_cast<hss::collision::Method>(this->Method);
  s.CellSize = this->CellSize;
  s.TableSize = static_cast<std::uint64_t>(this->TableSize);
  s.SelfCollision = this->SelfCollision;
  s.Threaded = this->Threaded;
  auto& det = this->Internal->Detector;
  det.SetSettings(s);
  det.ResetPairMask();
  if (this->ObjectPairs && *this->ObjectPairs)
  {
    for (int a = 0; a < n; ++a)
    {
      for (int b = a; b < n; ++b)
      {
        det.SetPairEnabled(a, b, false);
      }
    }
    for (const auto& p : this->Internal->ExplicitPairs)
    {
      det.SetPairEnabled(p.first, p.second, true);
    }
  }
  for (const auto& ps : this->Internal->PairSettings)
  {
    det.SetPairEnabled(ps.first.first, ps.first.second, ps.second);
  }

  std::vector<hss::collision::Object> objects;
  objects.reserve(grids.size());
  for (const auto& g : grids)
  {
    objects.push_back(g.View);
  }
  std::vector<hss::collision::Contact> contacts;
  const hss::collision::Status st = det.Detect(objects, contacts);
  // The ranks reduce output 1's flags below, so they first agree on whether
  // every rank got that far (each rank hashes what its own slab reaches, so
  // one may fail where another does not).
  int allOk = st.Ok ? 1 : 0;
  if (reduce)
  {
    const int mine = allOk;
    controller->AllReduce(&mine, &allOk, 1, vtkCommunicator::MIN_OP);
  }
  if (!st.Ok)
  {
    vtkErrorMacro("Collision detection failed: " << st.Message);
    return 0;
  }
  if (!allOk)
  {
    vtkErrorMacro("Collision detection failed on another rank: no contacts computed.");
    return 0;
  }
  const hss::collision::Statistics& stats = det.GetStatistics();
  // The kernel checks only the tets other objects can reach; the warning
  // counts every zero-volume tet of the inputs.
  vtkIdType degenerate = 0;
  for (const auto& g : grids)
  {
    const auto& v = g.View;
    for (vtkIdType t = 0; t < v.NumberOfTets; ++t)
    {
      const std::int64_t* tet = v.Tets + 4 * t;
      degenerate += hss::collision::IsDegenerateTet(v.Points + 3 * tet[0], v.Points + 3 * tet[1],
                      v.Points + 3 * tet[2], v.Points + 3 * tet[3])
        ? 1
        : 0;
    }
  }
  if (degenerate > 0)
  {
    vtkWarningMacro("Skipped " << degenerate << " zero-volume tetrahedra.");
  }
  this->UpdateProgress(0.8);

  // Output 0: the contacts.
  // This piece's contacts: all of them, or, when this piece queried every
  // vertex for output 1, those of its own vertices.
  std::vector<hss::collision::Contact> share;
  if (queryAll)
  {
    std::copy_if(contacts.begin(), contacts.end(), std::back_inserter(share),
      [&pieceMasks](const hss::collision::Contact& c)
      { return pieceMasks[static_cast<size_t>(c.VertexObject)][c.VertexId] != 0; });
  }
  const std::vector<hss::collision::Contact>& own = queryAll ? share : contacts;
  const auto nContacts = static_cast<vtkIdType>(own.size());
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(nContacts);
  auto vo = NamedArray<vtkIntArray>("VertexObject", 1, nContacts);
  auto vid = NamedArray<vtkIdTypeArray>("VertexId", 1, nContacts);
  auto to = NamedArray<vtkIntArray>("TetObject", 1, nContacts);
  auto tid = NamedArray<vtkIdTypeArray>("TetId", 1, nContacts);
  auto bary = NamedArray<vtkDoubleArray>("Barycentric", 4, nContacts);
  auto verts = vtkSmartPointer<vtkCellArray>::New();
  verts->AllocateExact(nContacts, nContacts);
  for (vtkIdType i = 0; i < nContacts; ++i)
  {
    const auto& c = own[static_cast<size_t>(i)];
    const double* p = objects[static_cast<size_t>(c.VertexObject)].Points + 3 * c.VertexId;
    points->SetPoint(i, p);
    vo->SetValue(i, c.VertexObject);
    vid->SetValue(i, c.VertexId);
    to->SetValue(i, c.TetObject);
    tid->SetValue(i, c.TetId);
    bary->SetTypedTuple(i, c.Barycentric);
    verts->InsertNextCell(1, &i);
  }
  contactsOut->SetPoints(points);
  contactsOut->SetVerts(verts);
  contactsOut->GetPointData()->AddArray(vo);
  contactsOut->GetPointData()->AddArray(vid);
  contactsOut->GetPointData()->AddArray(to);
  contactsOut->GetPointData()->AddArray(tid);
  contactsOut->GetPointData()->AddArray(bary);
  vtkFieldData* fd = contactsOut->GetFieldData();
  AddField(fd, "BuildMs", stats.BuildMs);
  AddField(fd, "QueryMs", stats.QueryMs);
  AddField(fd, "NarrowMs", stats.NarrowMs);
  AddField(fd, "TotalMs", stats.TotalMs);
  AddField(fd, "Candidates", static_cast<double>(stats.Candidates));
  AddField(fd, "Contacts", static_cast<double>(nContacts));
  AddField(fd, "DegenerateTets", static_cast<double>(degenerate));
  AddField(fd, "RehashedObjects", static_cast<double>(stats.RehashedObjects));
  AddField(fd, "Levels", stats.Levels);
  AddField(fd, "CellSize", stats.CellSize);
  this->NumberOfContacts = nContacts;

  // Output 1: the inputs with colliding flags. Every rank holds all of each
  // input, so in a distributed run piece 0 alone outputs them (the other
  // pieces give empty meshes, with the same blocks and arrays), flagged by
  // every piece's contacts (`reduce`, `queryAll` above).
  const bool full = piece == 0;
  std::vector<vtkIdType> pointStart(static_cast<size_t>(n) + 1, 0);
  std::vector<vtkIdType> cellStart(static_cast<size_t>(n) + 1, 0);
  for (int i = 0; i < n; ++i)
  {
    pointStart[i + 1] = pointStart[i] + inputs[i]->GetNumberOfPoints();
    cellStart[i + 1] = cellStart[i] + inputs[i]->GetNumberOfCells();
  }
  // All flags in one buffer, points of every object then cells of every
  // object, so that a distributed run reduces them in one call. A piece
  // that outputs empty meshes and takes no part in a reduction needs none.
  const bool needFlags = full || reduce;
  std::vector<unsigned char> flags(
    needFlags ? static_cast<size_t>(pointStart[n] + cellStart[n]) : 0, 0);
  for (size_t i = 0; needFlags && i < contacts.size(); ++i)
  {
    const auto& c = contacts[i];
    flags[static_cast<size_t>(pointStart[c.VertexObject] + c.VertexId)] = 1;
    flags[static_cast<size_t>(pointStart[n] + cellStart[c.TetObject] + c.TetId)] = 1;
    const std::int64_t* tet = objects[static_cast<size_t>(c.TetObject)].Tets + 4 * c.TetId;
    for (int k = 0; k < 4; ++k)
    {
      flags[static_cast<size_t>(pointStart[c.TetObject] + tet[k])] = 1;
    }
  }
  if (reduce && !flags.empty())
  {
    std::vector<unsigned char> mine(flags);
    controller->Reduce(
      mine.data(), flags.data(), static_cast<vtkIdType>(flags.size()), vtkCommunicator::MAX_OP, 0);
  }
  objectsOut->SetNumberOfBlocks(static_cast<unsigned int>(n));
  for (int i = 0; i < n; ++i)
  {
    const vtkIdType np = full ? inputs[i]->GetNumberOfPoints() : 0;
    const vtkIdType nc = full ? inputs[i]->GetNumberOfCells() : 0;
    auto pflag = NamedArray<vtkUnsignedCharArray>("Colliding", 1, np);
    auto cflag = NamedArray<vtkUnsignedCharArray>("CollidingTet", 1, nc);
    if (full)
    {
      std::copy_n(flags.data() + pointStart[i], np, pflag->GetPointer(0));
      std::copy_n(flags.data() + pointStart[n] + cellStart[i], nc, cflag->GetPointer(0));
    }
    auto copy = vtkSmartPointer<vtkUnstructuredGrid>::New();
    if (full)
    {
      copy->ShallowCopy(inputs[i]);
    }
    copy->GetPointData()->AddArray(pflag);
    copy->GetCellData()->AddArray(cflag);
    objectsOut->SetBlock(static_cast<unsigned int>(i), copy);
  }
  this->UpdateProgress(1.0);
  return 1;
}

void vtkHSSCollisionDetection::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Method: " << this->GetMethodAsString() << "\n";
  os << indent << "CellSize: " << this->CellSize << "\n";
  os << indent << "TableSize: " << this->TableSize << "\n";
  os << indent << "SelfCollision: " << this->SelfCollision << "\n";
  os << indent << "SurfaceOnly: " << this->SurfaceOnly << "\n";
  os << indent << "Threaded: " << this->Threaded << "\n";
  os << indent << "ObjectPairs: " << (this->ObjectPairs ? this->ObjectPairs : "(all)") << "\n";
  os << indent << "NumberOfContacts: " << this->NumberOfContacts << "\n";
}
