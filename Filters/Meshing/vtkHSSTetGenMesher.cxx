#include "vtkHSSTetGenMesher.h"

#include "hssMeshQuality.h"
#include "hssTetGenProcess.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkDataArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGrid.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkHSSTetGenMesher);

using hss::meshing::detail::Surface;
using hss::meshing::detail::TetGenRequest;
using hss::meshing::detail::TetGenResult;

vtkHSSTetGenMesher::vtkHSSTetGenMesher() = default;
vtkHSSTetGenMesher::~vtkHSSTetGenMesher()
{
  this->SetExtraSwitches(nullptr);
  this->SetSizingArrayName(nullptr);
}

int vtkHSSTetGenMesher::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
  return 1;
}

double vtkHSSTetGenMesher::GetEffectiveMaxTetVolume() const
{
  double v = this->MaxTetVolume > 0.0 ? this->MaxTetVolume : 0.0;
  if (this->TargetEdgeLength > 0.0)
  {
    const double l = this->TargetEdgeLength;
    const double regular = l * l * l / (6.0 * std::sqrt(2.0));
    v = v > 0.0 ? std::min(v, regular) : regular;
  }
  return v;
}

std::string vtkHSSTetGenMesher::BuildSwitches() const
{
  // p: the input is a surface (PLC); z: numbering from 0; Q: quiet.
  std::ostringstream sw;
  sw << "pz";
  if (this->RadiusEdgeRatio > 0.0)
  {
    sw << "q" << this->RadiusEdgeRatio;
    if (this->MinDihedralAngle > 0.0)
    {
      sw << "/" << this->MinDihedralAngle;
    }
  }
  const double v = this->GetEffectiveMaxTetVolume();
  if (v > 0.0)
  {
    sw << "a" << v;
  }
  if (this->PreserveSurface)
  {
    sw << "Y";
  }
  if (this->SizingArrayName && this->SizingArrayName[0])
  {
    sw << "m";
  }
  if (this->ExtraSwitches)
  {
    sw << this->ExtraSwitches;
  }
  sw << "Q";
  return sw.str();
}

int vtkHSSTetGenMesher::Fail(const std::string& message)
{
  this->ErrorMessage = message;
  vtkErrorMacro(<< message);
  return 0;
}

int vtkHSSTetGenMesher::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkPolyData* input = vtkPolyData::GetData(inputVector[0], 0);
  vtkUnstructuredGrid* output = vtkUnstructuredGrid::GetData(outputVector, 0);
  output->Initialize();
  this->ErrorMessage.clear();
  this->NumberOfBoundaryEdges = 0;
  this->NumberOfNonManifoldEdges = 0;
  this->NumberOfIntersectingFaces = 0;
  this->Switches = this->BuildSwitches();

  if (!input || input->GetNumberOfPoints() == 0 || input->GetNumberOfPolys() == 0)
  {
    return this->Fail("empty input: the surface has no triangles");
  }
  if (input->GetNumberOfStrips() > 0)
  {
    return this->Fail(
      "the surface holds triangle strips: triangles only (apply vtkTriangleFilter)");
  }
  if (this->RadiusEdgeRatio > 0.0 && this->RadiusEdgeRatio < 1.0)
  {
    return this->Fail("RadiusEdgeRatio " + std::to_string(this->RadiusEdgeRatio) +
      " is below 1: TetGen's quality refinement would not terminate");
  }

  // The sizing array, when asked for: one finite positive value per point.
  vtkDataArray* sizing = nullptr;
  if (this->SizingArrayName && this->SizingArrayName[0])
  {
    sizing = input->GetPointData()->GetArray(this->SizingArrayName);
    if (!sizing || sizing->GetNumberOfComponents() != 1)
    {
      return this->Fail(std::string("the sizing array '") + this->SizingArrayName +
        "' is not a one-component point array of the surface");
    }
    for (vtkIdType i = 0; i < sizing->GetNumberOfTuples(); ++i)
    {
      const double h = sizing->GetTuple1(i);
      if (!std::isfinite(h) || !(h > 0))
      {
        return this->Fail(std::string("the sizing array '") + this->SizingArrayName + "' holds " +
          std::to_string(h) + " at point " + std::to_string(i) +
          ": edge lengths must be finite and positive");
      }
    }
  }

  // Triangles only; compact the points to those the triangles use.
  Surface s;
  std::vector<int> map(static_cast<size_t>(input->GetNumberOfPoints()), -1);
  vtkIdType nonTriangles = 0, degenerateTriangles = 0;
  {
    auto it = vtk::TakeSmartPointer(input->GetPolys()->NewIterator());
    for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell())
    {
      vtkIdType n;
      const vtkIdType* ids;
      it->GetCurrentCell(n, ids);
      if (n != 3)
      {
        ++nonTriangles;
        continue;
      }
      if (ids[0] == ids[1] || ids[1] == ids[2] || ids[0] == ids[2])
      {
        ++degenerateTriangles;
        continue;
      }
      std::array<int, 3> tri;
      for (int k = 0; k < 3; ++k)
      {
        int& m = map[static_cast<size_t>(ids[k])];
        if (m < 0)
        {
          m = static_cast<int>(s.Points.size() / 3);
          double x[3];
          input->GetPoint(ids[k], x);
          s.Points.insert(s.Points.end(), x, x + 3);
          if (sizing)
          {
            s.Sizes.push_back(sizing->GetTuple1(ids[k]));
          }
        }
        tri[k] = m;
      }
      s.Triangles.push_back(tri);
    }
  }
  if (nonTriangles > 0)
  {
    return this->Fail("the surface is not triangles only: " + std::to_string(nonTriangles) +
      " polygons have other than 3 points (apply vtkTriangleFilter)");
  }
  if (degenerateTriangles > 0)
  {
    return this->Fail("the surface has " + std::to_string(degenerateTriangles) +
      " degenerate triangles (a point used twice; apply vtkCleanPolyData)");
  }
  const size_t nonFinite = static_cast<size_t>(
    std::count_if(s.Points.begin(), s.Points.end(), [](double v) { return !std::isfinite(v); }));
  if (nonFinite > 0)
  {
    return this->Fail(
      "the surface has " + std::to_string(nonFinite) + " NaN or infinite point coordinates");
  }

  // Closed and manifold: every edge used by exactly two triangles.
  {
    std::vector<std::uint64_t> edges;
    edges.reserve(3 * s.Triangles.size());
    for (const auto& t : s.Triangles)
    {
      for (int k = 0; k < 3; ++k)
      {
        const std::uint64_t a = static_cast<std::uint32_t>(t[k]);
        const std::uint64_t b = static_cast<std::uint32_t>(t[(k + 1) % 3]);
        edges.push_back(a < b ? (a << 32 | b) : (b << 32 | a));
      }
    }
    std::sort(edges.begin(), edges.end());
    for (size_t i = 0; i < edges.size();)
    {
      size_t j = i;
      while (j < edges.size() && edges[j] == edges[i])
      {
        ++j;
      }
      const size_t uses = j - i;
      if (uses == 1)
      {
        ++this->NumberOfBoundaryEdges;
      }
      else if (uses > 2)
      {
        ++this->NumberOfNonManifoldEdges;
      }
      i = j;
    }
  }
  if (this->NumberOfBoundaryEdges > 0 || this->NumberOfNonManifoldEdges > 0)
  {
    std::string msg;
    if (this->NumberOfBoundaryEdges > 0)
    {
      msg = "open surface: " + std::to_string(this->NumberOfBoundaryEdges) +
        " boundary edges (used by one triangle only); TetGen needs a closed surface";
    }
    if (this->NumberOfNonManifoldEdges > 0)
    {
      msg += std::string(msg.empty() ? "" : "; ") +
        "non-manifold surface: " + std::to_string(this->NumberOfNonManifoldEdges) +
        " non-manifold edges (used by more than two triangles)";
    }
    return this->Fail(msg);
  }
  this->UpdateProgress(0.1);

  // TetGen itself.
  TetGenRequest request;
  request.Switches = this->Switches;
  request.MaxVolume = this->GetEffectiveMaxTetVolume();
  request.Ratio = this->RadiusEdgeRatio;
  request.MinDihedral = this->RadiusEdgeRatio > 0.0 ? this->MinDihedralAngle : 0.0;
  request.CheckIntersections = this->CheckSelfIntersections;
  TetGenResult r;
  if (this->UseSubprocess)
  {
    std::string err;
    // Progress creeps towards 0.9 while TetGen runs (its own progress is unknown).
    r = hss::meshing::detail::RunTetGenInChild(
      s, request, this->TimeLimit,
      [this](double t) { this->UpdateProgress(0.1 + 0.8 * (1.0 - 1.0 / (1.0 + t / 5.0))); }, err);
    if (!err.empty())
    {
      return this->Fail(err);
    }
  }
  else
  {
    r = hss::meshing::detail::RunTetGen(s, request);
  }
  switch (r.StatusCode)
  {
    case TetGenResult::Ok:
      break;
    case TetGenResult::Intersecting:
      this->NumberOfIntersectingFaces = r.IntersectingFaces;
      return this->Fail("self-intersecting surface: TetGen found " +
        std::to_string(r.IntersectingFaces) + " intersecting faces");
    case TetGenResult::TetGenError:
      return this->Fail("TetGen failed with error " + std::to_string(r.TetGenCode) + " (" +
        hss::meshing::detail::TetGenCodeText(r.TetGenCode) + ") on this surface");
    case TetGenResult::Empty:
      return this->Fail("TetGen produced no tetrahedra from this surface");
    default:
      return this->Fail("TetGen threw an unknown exception on this surface");
  }
  this->UpdateProgress(0.9);

  // Output: positive orientation in VTK's convention, no degenerate tets.
  const std::int64_t np = static_cast<std::int64_t>(r.Points.size() / 3);
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(np);
  for (std::int64_t i = 0; i < np; ++i)
  {
    points->SetPoint(i, &r.Points[3 * i]);
  }
  vtkNew<vtkCellArray> cells;
  const size_t nt = r.Tets.size() / 4;
  cells->AllocateExact(static_cast<vtkIdType>(nt), static_cast<vtkIdType>(4 * nt));
  vtkIdType dropped = 0;
  for (size_t t = 0; t < nt; ++t)
  {
    vtkIdType ids[4];
    bool ok = true;
    for (int k = 0; k < 4; ++k)
    {
      ids[k] = r.Tets[4 * t + k];
      ok = ok && ids[k] >= 0 && ids[k] < np;
    }
    if (!ok)
    {
      return this->Fail("TetGen returned a tetrahedron with an invalid point id");
    }
    const double* p[4] = { &r.Points[3 * ids[0]], &r.Points[3 * ids[1]], &r.Points[3 * ids[2]],
      &r.Points[3 * ids[3]] };
    if (hss::meshing::IsDegenerateTet(p[0], p[1], p[2], p[3]))
    {
      ++dropped;
      continue;
    }
    if (hss::meshing::SignedTetVolume(p[0], p[1], p[2], p[3]) < 0.0)
    {
      std::swap(ids[2], ids[3]);
    }
    cells->InsertNextCell(4, ids);
  }
  if (dropped > 0)
  {
    vtkWarningMacro(<< "dropped " << dropped << " zero-volume tetrahedra made by TetGen");
  }
  if (cells->GetNumberOfCells() == 0)
  {
    return this->Fail("TetGen produced only zero-volume tetrahedra from this surface");
  }
  output->SetPoints(points);
  output->SetCells(VTK_TETRA, cells);

  // Mark the points on the boundary (faces used by one tet only).
  {
    std::vector<std::array<vtkIdType, 4>> faces; // sorted 3 ids + tet
    faces.reserve(4 * static_cast<size_t>(cells->GetNumberOfCells()));
    auto it = vtk::TakeSmartPointer(cells->NewIterator());
    for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell())
    {
      vtkIdType n;
      const vtkIdType* ids;
      it->GetCurrentCell(n, ids);
      for (int k = 0; k < 4; ++k)
      {
        std::array<vtkIdType, 4> f = { ids[(k + 1) % 4], ids[(k + 2) % 4], ids[(k + 3) % 4], 0 };
        std::sort(f.begin(), f.begin() + 3);
        faces.push_back(f);
      }
    }
    std::sort(faces.begin(), faces.end());
    vtkNew<vtkUnsignedCharArray> boundary;
    boundary->SetName("Boundary");
    boundary->SetNumberOfValues(np);
    boundary->FillValue(0);
    for (size_t i = 0; i < faces.size();)
    {
      size_t j = i + 1;
      while (
        j < faces.size() && std::equal(faces[i].begin(), faces[i].begin() + 3, faces[j].begin()))
      {
        ++j;
      }
      if (j - i == 1)
      {
        for (int k = 0; k < 3; ++k)
        {
          boundary->SetValue(faces[i][k], 1);
        }
      }
      i = j;
    }
    output->GetPointData()->AddArray(boundary);
  }
  this->UpdateProgress(1.0);
  return 1;
}

void vtkHSSTetGenMesher::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "RadiusEdgeRatio: " << this->RadiusEdgeRatio << "\n";
  os << indent << "MinDihedralAngle: " << this->MinDihedralAngle << "\n";
  os << indent << "MaxTetVolume: " << this->MaxTetVolume << "\n";
  os << indent << "TargetEdgeLength: " << this->TargetEdgeLength << "\n";
  os << indent << "PreserveSurface: " << this->PreserveSurface << "\n";
  os << indent << "CheckSelfIntersections: " << this->CheckSelfIntersections << "\n";
  os << indent << "UseSubprocess: " << this->UseSubprocess << "\n";
  os << indent << "TimeLimit: " << this->TimeLimit << "\n";
  os << indent << "ExtraSwitches: " << (this->ExtraSwitches ? this->ExtraSwitches : "") << "\n";
  os << indent << "SizingArrayName: " << (this->SizingArrayName ? this->SizingArrayName : "")
     << "\n";
  os << indent << "Switches: " << this->Switches << "\n";
  os << indent << "ErrorMessage: " << this->ErrorMessage << "\n";
}
