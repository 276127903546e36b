#include "vtkHSSTissueCut.h"

#include "hssCollisionVTK.h"
#include "hssTetCut.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGrid.h"

#include <chrono>
#include <cmath>

vtkStandardNewMacro(vtkHSSTissueCut);

namespace
{
void AddField(vtkFieldData* fd, const char* name, double value)
{
  vtkNew<vtkDoubleArray> a;
  a->SetName(name);
  a->InsertNextValue(value);
  fd->AddArray(a);
}

// The blade at each instant: the lines' end points, or the points in pairs.
std::vector<hss::cut::Blade> BladePath(vtkPolyData* path)
{
  std::vector<hss::cut::Blade> blades;
  auto point = [path](vtkIdType i)
  {
    double p[3];
    path->GetPoint(i, p);
    return glm::dvec3(p[0], p[1], p[2]);
  };
  vtkCellArray* lines = path->GetLines();
  if (lines && lines->GetNumberOfCells() > 0)
  {
    vtkIdType n;
    const vtkIdType* ids;
    for (lines->InitTraversal(); lines->GetNextCell(n, ids);)
    {
      if (n >= 2)
      {
        blades.push_back({ point(ids[0]), point(ids[n - 1]) });
      }
    }
    return blades;
  }
  for (vtkIdType i = 0; i + 1 < path->GetNumberOfPoints(); i += 2)
  {
    blades.push_back({ point(i), point(i + 1) });
  }
  return blades;
}
} // namespace

vtkHSSTissueCut::vtkHSSTissueCut()
{
  this->SetNumberOfInputPorts(2);
}

int vtkHSSTissueCut::FillInputPortInformation(int port, vtkInformation* info)
{
  info->Set(
    vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), port == 0 ? "vtkUnstructuredGrid" : "vtkPolyData");
  return 1;
}

int vtkHSSTissueCut::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  const auto start = std::chrono::steady_clock::now();
  vtkUnstructuredGrid* input = vtkUnstructuredGrid::GetData(inputVector[0], 0);
  vtkPolyData* path = vtkPolyData::GetData(inputVector[1], 0);
  vtkUnstructuredGrid* output = vtkUnstructuredGrid::GetData(outputVector, 0);
  if (!input || !path)
  {
    vtkErrorMacro("Both inputs are required: the tissue (port 0) and the blade path (port 1).");
    return 0;
  }
  this->LastError.clear();
  auto refuse = [&](const std::string& why)
  {
    this->LastError = why;
    vtkErrorMacro(<< why << " No cut made.");
    output->ShallowCopy(input);
    return 1;
  };
  std::vector<double> points;
  std::vector<std::int64_t> tets;
  std::string error;
  if (!hss::collision::CopyGridTets(input, points, tets, error))
  {
    return refuse("Input 0: " + error + ".");
  }
  const std::vector<hss::cut::Blade> blades = BladePath(path);
  for (size_t i = 0; i < blades.size(); ++i)
  {
    for (const glm::dvec3& p : { blades[i].A, blades[i].B })
    {
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      {
        return refuse("Input 1: blade " + std::to_string(i) + " has a NaN or infinite coordinate.");
      }
    }
  }
  hss::cut::TetCutter cutter;
  const auto np = static_cast<std::int64_t>(points.size() / 3);
  const auto nt = static_cast<std::int64_t>(tets.size() / 4);
  if (!cutter.SetMesh(points.data(), nullptr, np, tets.data(), nt, &error))
  {
    return refuse("Input 0: " + error + ".");
  }
  hss::cut::Settings s;
  s.CutMode = this->Mode == REMOVE ? hss::cut::Mode::Remove : hss::cut::Mode::Split;
  s.SnapFraction = this->SnapFraction;
  s.MinDihedralDeg = this->MinDihedralDeg;
  s.RemoveFragments = this->RemoveFragments;
  cutter.SetSettings(s);
  if (vtkDataArray* fixed = input->GetPointData()->GetArray("Fixed"))
  {
    std::vector<std::uint8_t> f(np);
    for (std::int64_t i = 0; i < np; ++i)
    {
      f[i] = fixed->GetTuple1(i) != 0 ? 1 : 0;
    }
    cutter.SetFixed(f);
  }
  const double volumeBefore = cutter.RestVolume();
  vtkNew<vtkDoubleArray> stepMs;
  stepMs->SetName("CutStepMs");
  int fragments = 0, edgesLeft = 0, splitsRefused = 0, snapped = 0;
  for (size_t i = 0; i + 1 < blades.size(); ++i)
  {
    const hss::cut::StepResult r = cutter.Cut(blades[i], blades[i + 1]);
    if (!r.Ok)
    {
      return refuse("Input 1: step " + std::to_string(i) + ": " + r.Error + ".");
    }
    fragments += r.Fragments;
    edgesLeft += r.EdgesLeft;
    splitsRefused += r.SplitsRefused;
    snapped += r.NodesSnapped;
    stepMs->InsertNextValue(r.Ms);
    this->UpdateProgress(static_cast<double>(i + 1) / static_cast<double>(blades.size() - 1));
  }

  // Output: the points tets use, in the rest shape, input data carried over.
  const auto& x0 = cutter.RestPositions();
  const auto& cutTets = cutter.Tets();
  std::vector<vtkIdType> newId(x0.size(), -1);
  vtkIdType used = 0;
  for (const auto& t : cutTets)
  {
    for (std::int64_t v : t)
    {
      newId[v] = newId[v] < 0 ? used++ : newId[v];
    }
  }
  vtkNew<vtkPoints> outPoints;
  outPoints->SetDataTypeToDouble();
  outPoints->SetNumberOfPoints(used);
  vtkPointData* outPD = output->GetPointData();
  outPD->CopyAllocate(input->GetPointData(), used);
  vtkNew<vtkIdTypeArray> originalPoint;
  originalPoint->SetName("OriginalPointId");
  originalPoint->SetNumberOfValues(used);
  for (size_t p = 0; p < x0.size(); ++p)
  {
    if (newId[p] >= 0)
    {
      outPoints->SetPoint(newId[p], x0[p].x, x0[p].y, x0[p].z);
      const vtkIdType orig = cutter.OriginalPoint()[p];
      originalPoint->SetValue(newId[p], orig);
      outPD->CopyData(input->GetPointData(), orig, newId[p]);
    }
  }
  outPD->AddArray(originalPoint);
  output->SetPoints(outPoints);

  const auto outTets = static_cast<vtkIdType>(cutTets.size());
  vtkNew<vtkCellArray> cells;
  cells->AllocateExact(outTets, 4 * outTets);
  vtkCellData* outCD = output->GetCellData();
  outCD->CopyAllocate(input->GetCellData(), outTets);
  vtkNew<vtkIdTypeArray> originalCell;
  originalCell->SetName("OriginalCellId");
  originalCell->SetNumberOfValues(outTets);
  vtkNew<vtkUnsignedCharArray> cutFaces;
  cutFaces->SetName("CutFaces");
  cutFaces->SetNumberOfValues(outTets);
  std::vector<int> pieces(static_cast<size_t>(nt), 0);
  for (vtkIdType c = 0; c < outTets; ++c)
  {
    const vtkIdType ids[4] = { newId[cutTets[c][0]], newId[cutTets[c][1]], newId[cutTets[c][2]],
      newId[cutTets[c][3]] };
    cells->InsertNextCell(4, ids);
    const vtkIdType orig = cutter.OriginalTet()[c];
    originalCell->SetValue(c, orig);
    cutFaces->SetValue(c, cutter.CutFaceMask()[c]);
    outCD->CopyData(input->GetCellData(), orig, c);
    ++pieces[orig];
  }
  outCD->AddArray(originalCell);
  outCD->AddArray(cutFaces);
  output->SetCells(VTK_TETRA, cells);

  vtkIdType split = 0, removed = 0;
  for (int n : pieces)
  {
    split += n > 1 ? 1 : 0;
    removed += n == 0 ? 1 : 0;
  }
  vtkFieldData* fd = output->GetFieldData();
  AddField(fd, "TetsBefore", static_cast<double>(nt));
  AddField(fd, "TetsAfter", static_cast<double>(outTets));
  AddField(fd, "TetsSplit", static_cast<double>(split));
  AddField(fd, "TetsRemoved", static_cast<double>(removed));
  AddField(fd, "PointsBefore", static_cast<double>(np));
  AddField(fd, "PointsAfter", static_cast<double>(used));
  AddField(fd, "VolumeBefore", volumeBefore);
  AddField(fd, "VolumeAfter", cutter.RestVolume());
  AddField(fd, "MinDihedralDeg", cutter.MinDihedralDeg());
  AddField(fd, "Fragments", fragments);
  // What the quality rules kept from being cut: crossed edges neither split
  // nor snapped (a bridge a later step may cut) and splits refused.
  AddField(fd, "EdgesLeft", edgesLeft);
  AddField(fd, "SplitsRefused", splitsRefused);
  AddField(fd, "NodesSnapped", snapped);
  fd->AddArray(stepMs);
  AddField(fd, "TotalMs",
    std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  return 1;
}

void vtkHSSTissueCut::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Mode: " << (this->Mode == REMOVE ? "remove" : "split") << "\n";
  os << indent << "SnapFraction: " << this->SnapFraction << "\n";
  os << indent << "MinDihedralDeg: " << this->MinDihedralDeg << "\n";
  os << indent << "RemoveFragments: " << (this->RemoveFragments ? "on" : "off") << "\n";
}
