#include "vtkHSSTissueModel.h"

#include "hssGridVTK.h"

#include "hssTetModel.h"

#include "vtkCellArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkUnstructuredGrid.h"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <chrono>
#include <cmath>
#include <vector>

vtkStandardNewMacro(vtkHSSTissueModel);

int vtkHSSTissueModel::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkUnstructuredGrid* input = vtkUnstructuredGrid::GetData(inputVector[0]);
  vtkUnstructuredGrid* output = vtkUnstructuredGrid::GetData(outputVector);
  if (!input || !input->GetPoints())
  {
    vtkErrorMacro("input is not an unstructured grid with points");
    return 0;
  }
  hss::deform::Integrator method;
  if (!hss::deform::ParseIntegrator(this->Integrator, method))
  {
    vtkErrorMacro("unknown integrator '" << this->Integrator << "': use xpbd, implicit or verlet");
    return 0;
  }
  if (!(this->TimeStep > 0) || !std::isfinite(this->TimeStep))
  {
    vtkErrorMacro("TimeStep must be finite and > 0, got " << this->TimeStep);
    return 0;
  }
  // The same checks as every HSS filter: only tetrahedra, finite points.
  std::vector<double> pts;
  std::vector<std::int64_t> tets;
  std::string why;
  if (!hss::grid::CopyGridTets(input, pts, tets, why))
  {
    vtkErrorMacro("input " << why);
    return 0;
  }
  const vtkIdType np = input->GetNumberOfPoints();
  std::vector<std::uint8_t> fixed(np, 0);
  if (vtkDataArray* fa = input->GetPointData()->GetArray("Fixed"))
  {
    for (vtkIdType i = 0; i < np; ++i)
    {
      fixed[i] = fa->GetComponent(i, 0) != 0 ? 1 : 0;
    }
  }
  hss::deform::Material mat;
  mat.Density = this->Density;
  mat.DistanceStiffness = this->DistanceStiffness;
  mat.VolumeStiffness = this->VolumeStiffness;
  mat.AreaStiffness = this->AreaStiffness;
  mat.Damping = this->Damping;
  hss::deform::TetModel model;
  model.AddBody(
    pts.data(), np, tets.data(), static_cast<std::int64_t>(tets.size() / 4), mat, fixed.data());
  std::string error;
  if (!model.Finalize(&error))
  {
    vtkErrorMacro(<< error);
    return 0;
  }
  if (model.GetNumberOfDegenerateElements() > 0)
  {
    vtkWarningMacro("skipped " << model.GetNumberOfDegenerateElements()
                               << " zero-volume tetrahedra (they carry mass, no elastic energy)");
  }
  vtkIdType inverted = 0;
  for (size_t t = 0; t < tets.size(); t += 4)
  {
    glm::dvec3 x[4];
    for (int k = 0; k < 4; ++k)
    {
      x[k] = glm::dvec3(pts[3 * tets[t + k]], pts[3 * tets[t + k] + 1], pts[3 * tets[t + k] + 2]);
    }
    inverted += glm::dot(glm::cross(x[1] - x[0], x[2] - x[0]), x[3] - x[0]) < 0 ? 1 : 0;
  }
  if (inverted > 0)
  {
    vtkWarningMacro(<< inverted
                    << " tetrahedra are inverted (negative volume) in the rest shape; they keep "
                       "that orientation");
  }
  hss::deform::IntegratorSettings s;
  s.Method = method;
  s.Iterations = this->Iterations;
  model.SetSettings(s);
  std::vector<glm::dvec3> external;
  if (vtkDataArray* ea = input->GetPointData()->GetArray("ExternalForce"))
  {
    if (ea->GetNumberOfComponents() != 3)
    {
      vtkErrorMacro("ExternalForce must have 3 components, has " << ea->GetNumberOfComponents());
      return 0;
    }
    external.resize(np);
    for (vtkIdType i = 0; i < np; ++i)
    {
      external[i] =
        glm::dvec3(ea->GetComponent(i, 0), ea->GetComponent(i, 1), ea->GetComponent(i, 2));
    }
  }
  const auto start = std::chrono::steady_clock::now();
  for (int step = 0; step < this->NumberOfSteps; ++step)
  {
    model.Step(this->TimeStep, external.empty() ? nullptr : external.data());
    if (step % 16 == 0)
    {
      this->UpdateProgress(static_cast<double>(step) / this->NumberOfSteps);
    }
  }
  const double totalMs =
    std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (!model.IsFinite())
  {
    vtkWarningMacro("the state is not finite after "
      << this->NumberOfSteps << " steps of " << this->TimeStep << " s with " << this->Integrator);
  }
  output->ShallowCopy(input);
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(np);
  vtkNew<vtkDoubleArray> disp, vel, force;
  disp->SetName("Displacement");
  vel->SetName("Velocity");
  force->SetName("ElasticForce");
  for (auto* a : { disp.Get(), vel.Get(), force.Get() })
  {
    a->SetNumberOfComponents(3);
    a->SetNumberOfTuples(np);
  }
  std::vector<glm::dvec3> f;
  model.ComputeElasticForces(f);
  for (vtkIdType i = 0; i < np; ++i)
  {
    const glm::dvec3& x = model.Positions()[i];
    const glm::dvec3& x0 = model.RestPositions()[i];
    const glm::dvec3& v = model.Velocities()[i];
    points->SetPoint(i, x.x, x.y, x.z);
    disp->SetTuple3(i, x.x - x0.x, x.y - x0.y, x.z - x0.z);
    vel->SetTuple3(i, v.x, v.y, v.z);
    force->SetTuple3(i, f[i].x, f[i].y, f[i].z);
  }
  output->SetPoints(points);
  output->GetPointData()->AddArray(disp);
  output->GetPointData()->AddArray(vel);
  output->GetPointData()->AddArray(force);
  vtkNew<vtkFieldData> fd;
  for (auto [name, value] :
    { std::pair<const char*, double>{ "PotentialEnergy", model.PotentialEnergy() },
      std::pair<const char*, double>{ "KineticEnergy", model.KineticEnergy() },
      std::pair<const char*, double>{
        "StepMs", this->NumberOfSteps > 0 ? totalMs / this->NumberOfSteps : 0.0 } })
  {
    vtkNew<vtkDoubleArray> a;
    a->SetName(name);
    a->InsertNextValue(value);
    fd->AddArray(a);
  }
  output->SetFieldData(fd);
  return 1;
}

void vtkHSSTissueModel::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Density: " << this->Density << "\n";
  os << indent << "DistanceStiffness: " << this->DistanceStiffness << "\n";
  os << indent << "VolumeStiffness: " << this->VolumeStiffness << "\n";
  os << indent << "AreaStiffness: " << this->AreaStiffness << "\n";
  os << indent << "Damping: " << this->Damping << "\n";
  os << indent << "Integrator: " << this->Integrator << "\n";
  os << indent << "Iterations: " << this->Iterations << "\n";
  os << indent << "TimeStep: " << this->TimeStep << "\n";
  os << indent << "NumberOfSteps: " << this->NumberOfSteps << "\n";
}
