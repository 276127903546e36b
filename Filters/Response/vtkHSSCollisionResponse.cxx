#include "vtkHSSCollisionResponse.h"

#include "hssCollisionVTK.h"

#include "hssSimulation.h"

#include "vtkCellArray.h"
#include "vtkCellType.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkIdList.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkUnstructuredGrid.h"

#include <cmath>
#include <sstream>
#include <vector>

vtkStandardNewMacro(vtkHSSCollisionResponse);

namespace
{
vtkSmartPointer<vtkDoubleArray> Vector(const char* name, const double v[3])
{
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName(name);
  a->SetNumberOfComponents(3);
  a->InsertNextTuple(v);
  return a;
}

vtkSmartPointer<vtkDoubleArray> Scalar(const char* name, double v)
{
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName(name);
  a->InsertNextValue(v);
  return a;
}
} // namespace

namespace
{
/// The contacts of vtkHSSCollisionDetection's output 0, or false with the problem named.
bool ReadContacts(vtkPolyData* pd, std::vector<hss::collision::Contact>& contacts,
  std::vector<double>& positions, std::string& error)
{
  const vtkIdType n = pd->GetNumberOfPoints();
  const std::pair<const char*, int> want[] = { { "VertexObject", 1 }, { "VertexId", 1 },
    { "TetObject", 1 }, { "TetId", 1 }, { "Barycentric", 4 } };
  vtkDataArray* a[5];
  for (int i = 0; i < 5; ++i)
  {
    a[i] = pd->GetPointData()->GetArray(want[i].first);
    if (!a[i])
    {
      error = std::string("the contacts lack the point array ") + want[i].first +
        " (expected the output 0 of vtkHSSCollisionDetection)";
      return false;
    }
    if (a[i]->GetNumberOfComponents() != want[i].second)
    {
      error = std::string("the contacts' array ") + want[i].first + " has " +
        std::to_string(a[i]->GetNumberOfComponents()) + " components, expected " +
        std::to_string(want[i].second);
      return false;
    }
    if (a[i]->GetNumberOfTuples() != n)
    {
      error = std::string("the contacts' array ") + want[i].first + " has " +
        std::to_string(a[i]->GetNumberOfTuples()) + " values for " + std::to_string(n) +
        " contact points";
      return false;
    }
  }
  contacts.resize(static_cast<size_t>(n));
  positions.resize(3 * static_cast<size_t>(n));
  auto id = [](double v, std::int64_t& out)
  {
    if (!std::isfinite(v) || v != std::floor(v) || std::fabs(v) > 9e15)
      return false;
    out = static_cast<std::int64_t>(v);
    return true;
  };
  for (vtkIdType i = 0; i < n; ++i)
  {
    auto& c = contacts[static_cast<size_t>(i)];
    std::int64_t ids[4];
    for (int k = 0; k < 4; ++k)
      if (!id(a[k]->GetComponent(i, 0), ids[k]) || (k % 2 == 0 && std::llabs(ids[k]) > 1 << 30))
      {
        error = "contact " + std::to_string(i) + ": " + want[k].first + " is not an index";
        return false;
      }
    c.VertexObject = static_cast<std::int32_t>(ids[0]);
    c.VertexId = ids[1];
    c.TetObject = static_cast<std::int32_t>(ids[2]);
    c.TetId = ids[3];
    for (int k = 0; k < 4; ++k)
      c.Barycentric[k] = a[4]->GetComponent(i, k);
    pd->GetPoint(i, &positions[3 * static_cast<size_t>(i)]);
  }
  return true;
}
} // namespace

vtkHSSCollisionResponse::vtkHSSCollisionResponse()
{
  this->SetNumberOfInputPorts(3);
  this->SetNumberOfOutputPorts(1);
}

vtkHSSCollisionResponse::~vtkHSSCollisionResponse() = default;

int vtkHSSCollisionResponse::FillInputPortInformation(int port, vtkInformation* info)
{
  if (port == 2)
  {
    info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
    info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
    return 1;
  }
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkUnstructuredGrid");
  if (port == 0)
  {
    info->Set(vtkAlgorithm::INPUT_IS_REPEATABLE(), 1);
  }
  return 1;
}

void vtkHSSCollisionResponse::SetParameter(const char* key, const char* value)
{
  if (!key || !value)
  {
    vtkErrorMacro("SetParameter needs a key and a value");
    return;
  }
  this->Parameters[key] = value;
  this->Modified();
}

void vtkHSSCollisionResponse::ClearParameters()
{
  this->Parameters.clear();
  this->Modified();
}

void vtkHSSCollisionResponse::Reset()
{
  this->Sim.reset();
  this->BuiltKey.clear();
  this->Modified();
}

int vtkHSSCollisionResponse::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkMultiBlockDataSet* output = vtkMultiBlockDataSet::GetData(outputVector);
  const int organs = inputVector[0]->GetNumberOfInformationObjects();
  vtkUnstructuredGrid* tool = vtkUnstructuredGrid::GetData(inputVector[1]);
  if (organs < 1)
  {
    vtkErrorMacro("no organ on input port 0");
    return 0;
  }
  if (!tool)
  {
    vtkErrorMacro("no tool grid on input port 1");
    return 0;
  }
  if (!(this->TimeStep > 0) || !std::isfinite(this->TimeStep))
  {
    vtkErrorMacro("TimeStep must be finite and > 0, got " << this->TimeStep);
    return 0;
  }
  // External contacts: read (and their structure checked) before anything is built.
  vtkPolyData* contactsIn = vtkPolyData::GetData(inputVector[2]);
  std::vector<hss::collision::Contact> external;
  std::vector<double> externalPositions;
  if (contactsIn)
  {
    if (this->NumberOfSteps != 1)
    {
      vtkErrorMacro("contacts on input port 2 describe one state: NumberOfSteps must be 1, got "
        << this->NumberOfSteps);
      return 0;
    }
    std::string why;
    if (!ReadContacts(contactsIn, external, externalPositions, why))
    {
      vtkErrorMacro(<< why);
      return 0;
    }
  }
  std::vector<vtkUnstructuredGrid*> grids(organs);
  for (int i = 0; i < organs; ++i)
  {
    grids[i] = vtkUnstructuredGrid::GetData(inputVector[0], i);
  }
  // The key of what the simulation was built for: settings and topology.
  // Each organ's topology is named by its cell array's modification time (a
  // global counter: another grid, or new cells in the same one, give another
  // value), so a different mesh of the same size builds a new simulation.
  auto topology = [](vtkUnstructuredGrid* g) -> vtkMTimeType
  { return g && g->GetCells() ? g->GetCells()->GetMTime() : 0; };
  // The tool is named by its tets themselves (a hash of their point ids): a
  // pipeline that moves it hands over a new grid of the same tets each
  // update, which must not start the simulation again.
  auto tets = [](vtkUnstructuredGrid* g)
  {
    std::uint64_t h = 1469598103934665603ULL; // FNV-1a
    vtkCellArray* cells = g ? g->GetCells() : nullptr;
    if (!cells)
    {
      return h;
    }
    vtkNew<vtkIdList> ids;
    for (vtkIdType c = 0; c < cells->GetNumberOfCells(); ++c)
    {
      cells->GetCellAtId(c, ids);
      for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k)
      {
        h = (h ^ static_cast<std::uint64_t>(ids->GetId(k))) * 1099511628211ULL;
      }
      h = (h ^ 0xffULL) * 1099511628211ULL;
    }
    return h;
  };
  std::ostringstream key;
  key.precision(17);
  key << this->Deformation << '|' << this->Feedback << '|' << this->Integrator << '|'
      << this->SceneFile << '|' << this->TissueStiffness << '|' << this->ForceThreshold << '|'
      << tool->GetNumberOfPoints() << '/' << tool->GetNumberOfCells() << '#' << tets(tool);
  for (const auto& kv : this->Parameters)
  {
    key << '|' << kv.first << '=' << kv.second;
  }
  for (vtkUnstructuredGrid* g : grids)
  {
    key << '|' << (g ? g->GetNumberOfPoints() : -1) << '/' << (g ? g->GetNumberOfCells() : -1)
        << '@' << topology(g);
  }
  if (!this->Sim || key.str() != this->BuiltKey)
  {
    auto sim = std::make_unique<hss::response::Simulation>();
    std::string error;
    if (!this->SceneFile.empty() && !sim->LoadScene(this->SceneFile, &error))
    {
      vtkErrorMacro(<< error);
      return 0;
    }
    const std::pair<const char*, std::string> named[] = { { "response.deformation",
                                                            this->Deformation },
      { "response.feedback", this->Feedback }, { "integrator", this->Integrator } };
    for (const auto& kv : named)
    {
      if (!sim->Set(kv.first, kv.second, &error))
      {
        vtkErrorMacro(<< error);
        return 0;
      }
    }
    std::vector<std::pair<std::string, std::string>> values(
      this->Parameters.begin(), this->Parameters.end());
    if (this->TissueStiffness > 0)
    {
      std::ostringstream v;
      v.precision(17);
      v << this->TissueStiffness;
      values.emplace_back("tissue.stiffness", v.str());
    }
    if (this->ForceThreshold > 0)
    {
      std::ostringstream v;
      v.precision(17);
      v << this->ForceThreshold;
      values.emplace_back("force.threshold", v.str());
    }
    for (const auto& kv : values)
    {
      if (!sim->Set(kv.first, kv.second, &error))
      {
        vtkErrorMacro(<< error);
        return 0;
      }
    }
    std::vector<double> pts;
    std::vector<std::int64_t> tets;
    std::string why;
    for (int i = 0; i < organs; ++i)
    {
      if (!hss::collision::CopyGridTets(grids[i], pts, tets, why))
      {
        vtkErrorMacro("organ " << i << " " << why);
        return 0;
      }
      std::vector<std::uint8_t> fixed;
      if (vtkDataArray* a = grids[i]->GetPointData()->GetArray("Fixed"))
      {
        fixed.resize(grids[i]->GetNumberOfPoints());
        for (vtkIdType p = 0; p < grids[i]->GetNumberOfPoints(); ++p)
        {
          fixed[p] = a->GetComponent(p, 0) != 0;
        }
      }
      sim->AddOrgan("organ" + std::to_string(i), pts, tets, fixed);
    }
    if (!hss::collision::CopyGridTets(tool, pts, tets, why))
    {
      vtkErrorMacro("the tool " << why);
      return 0;
    }
    sim->SetTool(pts, tets);
    sim->Settings().AttachTo = "organ0";
    if (!sim->Initialize(&error))
    {
      vtkErrorMacro(<< error);
      return 0;
    }
    this->Sim = std::move(sim);
    this->BuiltKey = key.str();
  }
  hss::response::Simulation& sim = *this->Sim;
  // The tool follows its input grid's centroid.
  double c[3] = { 0, 0, 0 };
  for (vtkIdType i = 0; i < tool->GetNumberOfPoints(); ++i)
  {
    double p[3];
    tool->GetPoint(i, p);
    for (int k = 0; k < 3; ++k)
    {
      c[k] += p[k] / static_cast<double>(tool->GetNumberOfPoints());
    }
  }
  sim.SetToolTarget(c);
  if (contactsIn)
  {
    sim.SetExternalContacts(external, externalPositions);
  }
  bool ok = true;
  for (int s = 0; s < this->NumberOfSteps && ok; ++s)
  {
    ok = sim.Step(this->TimeStep);
    this->UpdateProgress(static_cast<double>(s + 1) / this->NumberOfSteps);
  }
  if (!ok)
  {
    vtkErrorMacro("simulation step failed: " << sim.GetLastError());
    return 0;
  }

  // Output: deformed organs with displacement and contact force, the tool.
  output->SetNumberOfBlocks(organs + 1);
  const auto& forces = sim.GetContactForces();
  for (int i = 0; i < organs; ++i)
  {
    vtkNew<vtkUnstructuredGrid> g;
    g->ShallowCopy(grids[i]);
    const vtkIdType n = sim.GetOrganNumberOfPoints(i);
    const double* x = sim.GetOrganPoints(i);
    const std::int64_t off = sim.GetOrganOffset(i);
    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    points->SetNumberOfPoints(n);
    vtkNew<vtkDoubleArray> disp, force;
    disp->SetName("Displacement");
    disp->SetNumberOfComponents(3);
    disp->SetNumberOfTuples(n);
    force->SetName("ContactForce");
    force->SetNumberOfComponents(3);
    force->SetNumberOfTuples(n);
    for (vtkIdType p = 0; p < n; ++p)
    {
      double rest[3];
      grids[i]->GetPoint(p, rest);
      points->SetPoint(p, x + 3 * p);
      disp->SetTuple3(p, x[3 * p] - rest[0], x[3 * p + 1] - rest[1], x[3 * p + 2] - rest[2]);
      const auto& f = forces[off + p];
      force->SetTuple3(p, f.x, f.y, f.z);
    }
    g->SetPoints(points);
    g->GetPointData()->AddArray(disp);
    g->GetPointData()->AddArray(force);
    output->SetBlock(i, g);
    output->GetMetaData(static_cast<unsigned int>(i))
      ->Set(vtkCompositeDataSet::NAME(), ("organ" + std::to_string(i)).c_str());
  }
  {
    vtkNew<vtkUnstructuredGrid> g;
    g->ShallowCopy(tool);
    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    const auto& tp = sim.GetToolPoints();
    points->SetNumberOfPoints(static_cast<vtkIdType>(tp.size()));
    for (size_t p = 0; p < tp.size(); ++p)
    {
      points->SetPoint(static_cast<vtkIdType>(p), tp[p].x, tp[p].y, tp[p].z);
    }
    g->SetPoints(points);
    output->SetBlock(organs, g);
    output->GetMetaData(static_cast<unsigned int>(organs))
      ->Set(vtkCompositeDataSet::NAME(), "tool");
  }
  sim.GetFeedbackForce(this->FeedbackForce);
  sim.GetDeviceForce(this->DeviceForce);
  this->NumberOfContacts = sim.GetStatistics().Contacts;
  this->UsedExternalContacts = sim.GetStatistics().ExternalContacts;
  this->SimulationTime = sim.GetTime();
  vtkFieldData* fd = output->GetFieldData();
  fd->AddArray(Vector("FeedbackForce", this->FeedbackForce));
  fd->AddArray(Vector("DeviceForce", this->DeviceForce));
  vtkNew<vtkIntArray> contacts;
  contacts->SetName("Contacts");
  contacts->InsertNextValue(this->NumberOfContacts);
  fd->AddArray(contacts);
  // Accuracy next to cost: what the response left, and what the last step took.
  const auto& st = sim.GetStatistics();
  fd->AddArray(Scalar("PenetrationAfter", st.PenetrationAfter));
  fd->AddArray(Scalar("ContactIterations", st.ContactIterations));
  fd->AddArray(Scalar("ContactResidual", st.ContactResidual));
  fd->AddArray(Scalar("ContactConverged", st.ContactConverged ? 1.0 : 0.0));
  if (!st.ContactConverged)
  {
    vtkWarningMacro(<< "the contact solve stopped at " << st.ContactIterations
                    << " iterations with a violation of " << st.ContactResidual
                    << " m, above its tolerance " << sim.GetContactTolerance()
                    << " m (raise response.contact_iterations)");
  }
  fd->AddArray(Scalar("DetectMs", st.DetectMs));
  fd->AddArray(Scalar("PreprocessMs", st.PreprocessMs));
  fd->AddArray(Scalar("DeformMs", st.DeformMs));
  fd->AddArray(Scalar("FeedbackMs", st.FeedbackMs));
  fd->AddArray(Scalar("StepMs", st.TotalMs));
  fd->AddArray(Scalar("Energy", sim.GetEnergy()));
  fd->AddArray(Scalar("Time", this->SimulationTime));
  return 1;
}

void vtkHSSCollisionResponse::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Deformation: " << this->Deformation << "\n";
  os << indent << "Feedback: " << this->Feedback << "\n";
  os << indent << "Integrator: " << this->Integrator << "\n";
  os << indent << "SceneFile: " << this->SceneFile << "\n";
  os << indent << "TissueStiffness: " << this->TissueStiffness << "\n";
  os << indent << "ForceThreshold: " << this->ForceThreshold << "\n";
  os << indent << "TimeStep: " << this->TimeStep << "\n";
  os << indent << "NumberOfSteps: " << this->NumberOfSteps << "\n";
  os << indent << "NumberOfContacts: " << this->NumberOfContacts << "\n";
  os << indent << "UsedExternalContacts: " << this->UsedExternalContacts << "\n";
}
