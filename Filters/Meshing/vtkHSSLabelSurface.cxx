#include "vtkHSSLabelSurface.h"

#include "hssTetGenProcess.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkCleanPolyData.h"
#include "vtkDataArray.h"
#include "vtkDiscreteFlyingEdges3D.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkPolyDataConnectivityFilter.h"
#include "vtkPolyDataNormals.h"
#include "vtkQuadricDecimation.h"
#include "vtkTriangleFilter.h"
#include "vtkUnsignedCharArray.h"
#include "vtkWindowedSincPolyDataFilter.h"

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkHSSLabelSurface);

namespace
{
/// Marks voxels equal to `label` with 1 into a byte mask; returns false if none.
template<typename T>
bool Mask(
  const T* v, int nc, vtkIdType n, double label, unsigned char* mask, const int dims[3], int box[6])
{
  box[0] = box[2] = box[4] = VTK_INT_MAX;
  box[1] = box[3] = box[5] = -1;
  vtkIdType i = 0;
  for (int z = 0; z < dims[2]; ++z)
  {
    for (int y = 0; y < dims[1]; ++y)
    {
      for (int x = 0; x < dims[0]; ++x, ++i)
      {
        const bool in = static_cast<double>(v[i * nc]) == label;
        mask[i] = in ? 1 : 0;
        if (in)
        {
          box[0] = std::min(box[0], x);
          box[1] = std::max(box[1], x);
          box[2] = std::min(box[2], y);
          box[3] = std::max(box[3], y);
          box[4] = std::min(box[4], z);
          box[5] = std::max(box[5], z);
        }
      }
    }
  }
  (void)n;
  return box[1] >= 0;
}

/// Edges used by one polygon only (boundary) and by more than two (non-manifold).
struct EdgeDefects
{
  vtkIdType Boundary = 0;
  vtkIdType NonManifold = 0;
  bool Ok() const { return this->Boundary == 0 && this->NonManifold == 0; }
};

EdgeDefects CountEdgeDefects(vtkPolyData* pd)
{
  std::vector<std::uint64_t> edges;
  auto it = vtk::TakeSmartPointer(pd->GetPolys()->NewIterator());
  for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell())
  {
    vtkIdType n;
    const vtkIdType* ids;
    it->GetCurrentCell(n, ids);
    for (vtkIdType k = 0; k < n; ++k)
    {
      const std::uint64_t a = static_cast<std::uint64_t>(ids[k]);
      const std::uint64_t b = static_cast<std::uint64_t>(ids[(k + 1) % n]);
      edges.push_back(a < b ? (a << 32 | b) : (b << 32 | a));
    }
  }
  std::sort(edges.begin(), edges.end());
  EdgeDefects d;
  for (size_t i = 0; i < edges.size();)
  {
    size_t j = i;
    while (j < edges.size() && edges[j] == edges[i])
    {
      ++j;
    }
    d.Boundary += (j - i == 1) ? 1 : 0;
    d.NonManifold += (j - i > 2) ? 1 : 0;
    i = j;
  }
  return d;
}

void ToSurface(vtkPolyData* pd, hss::meshing::detail::Surface& s)
{
  s.Points.resize(3 * static_cast<size_t>(pd->GetNumberOfPoints()));
  for (vtkIdType i = 0; i < pd->GetNumberOfPoints(); ++i)
  {
    pd->GetPoint(i, &s.Points[3 * i]);
  }
  auto it = vtk::TakeSmartPointer(pd->GetPolys()->NewIterator());
  for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell())
  {
    vtkIdType n;
    const vtkIdType* ids;
    it->GetCurrentCell(n, ids);
    if (n == 3)
    {
      s.Triangles.push_back(
        { static_cast<int>(ids[0]), static_cast<int>(ids[1]), static_cast<int>(ids[2]) });
    }
  }
}

vtkSmartPointer<vtkPolyData> LargestComponent(vtkPolyData* in)
{
  vtkNew<vtkPolyDataConnectivityFilter> conn;
  conn->SetInputData(in);
  conn->SetExtractionModeToLargestRegion();
  vtkNew<vtkCleanPolyData> clean; // drops the points of the other regions
  clean->SetInputConnection(conn->GetOutputPort());
  clean->PointMergingOff();
  clean->Update();
  return clean->GetOutput();
}
}

vtkSmartPointer<vtkPolyData> vtkHSSLabelSurface::Finish(
  vtkPolyData* smoothed, double maxStep, bool& stalled)
{
  stalled = false;
  vtkSmartPointer<vtkPolyData> pd = smoothed;
  // 4. Decimation to the target point count. Quadric decimation counts
  //    triangles; on a closed surface T = 2 (V - 2), so the reduction of
  //    triangles that takes V to the target is 1 - (target - 2) / (V - 2).
  //    One large reduction can tear the surface (holes, non-manifold edges),
  //    so it goes in steps of at most maxStep (a half at first), and a step that breaks the
  //    topology is redone with a smaller reduction.
  if (this->TargetNumberOfPoints > 0)
  {
    const double target = static_cast<double>(std::max<vtkIdType>(this->TargetNumberOfPoints, 4));
    for (int pass = 0; pass < 64; ++pass)
    {
      const vtkIdType current = pd->GetNumberOfPoints();
      if (current <= target * 1.01)
      {
        break;
      }
      double reduction = std::min(maxStep, 1.0 - (target - 2.0) / static_cast<double>(current - 2));
      vtkSmartPointer<vtkPolyData> next;
      for (int attempt = 0; attempt < 4 && !next; ++attempt, reduction *= 0.5)
      {
        vtkNew<vtkQuadricDecimation> decimate;
        decimate->SetInputData(pd);
        decimate->SetTargetReduction(reduction);
        decimate->VolumePreservationOn();
        decimate->AttributeErrorMetricOff();
        decimate->Update();
        vtkPolyData* d = decimate->GetOutput();
        if (d->GetNumberOfPoints() < current && CountEdgeDefects(d).Ok())
        {
          next = d;
        }
      }
      if (!next)
      {
        stalled = true;
        break;
      }
      pd = next;
    }
  }

  // 5. Largest component again, triangles, consistent outward orientation.
  if (this->LargestComponentOnly)
  {
    pd = LargestComponent(pd);
  }
  vtkNew<vtkTriangleFilter> triangles;
  triangles->SetInputData(pd);
  triangles->PassVertsOff();
  triangles->PassLinesOff();
  vtkNew<vtkPolyDataNormals> normals;
  normals->SetInputConnection(triangles->GetOutputPort());
  normals->ConsistencyOn();
  normals->AutoOrientNormalsOn();
  normals->SplittingOff();
  normals->ComputeCellNormalsOff();
  normals->ComputePointNormalsOn();
  normals->NonManifoldTraversalOff();
  normals->Update();

  vtkSmartPointer<vtkPolyData> result = normals->GetOutput();
  if (this->Scale != 1.0)
  {
    vtkNew<vtkPoints> scaled;
    scaled->SetDataTypeToDouble();
    scaled->SetNumberOfPoints(result->GetNumberOfPoints());
    for (vtkIdType i = 0; i < result->GetNumberOfPoints(); ++i)
    {
      double x[3];
      result->GetPoint(i, x);
      scaled->SetPoint(i, this->Scale * x[0], this->Scale * x[1], this->Scale * x[2]);
    }
    result->SetPoints(scaled);
  }
  return result;
}

vtkHSSLabelSurface::vtkHSSLabelSurface() = default;
vtkHSSLabelSurface::~vtkHSSLabelSurface() = default;

int vtkHSSLabelSurface::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
  return 1;
}

int vtkHSSLabelSurface::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkImageData* image = vtkImageData::GetData(inputVector[0], 0);
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  output->Initialize();
  this->NumberOfBoundaryEdges = 0;
  this->NumberOfNonManifoldEdges = 0;
  this->NumberOfIntersectingFaces = 0;
  vtkDataArray* scalars = image ? image->GetPointData()->GetScalars() : nullptr;
  if (!scalars || image->GetNumberOfPoints() == 0)
  {
    vtkErrorMacro("the input image has no scalars (labels)");
    return 0;
  }

  // 1. Threshold the label into a byte mask, cropped to the label's bounding
  //    box plus one voxel of background all round (so the surface closes).
  int dims[3];
  image->GetDimensions(dims);
  const vtkIdType n = image->GetNumberOfPoints();
  std::vector<unsigned char> mask(static_cast<size_t>(n));
  int box[6];
  bool found = false;
  switch (scalars->GetDataType())
  {
    vtkTemplateMacro(found = Mask(static_cast<const VTK_TT*>(scalars->GetVoidPointer(0)),
                       scalars->GetNumberOfComponents(), n, this->Label, mask.data(), dims, box));
    default:
      vtkErrorMacro("unsupported label scalar type " << scalars->GetDataTypeAsString());
      return 0;
  }
  if (!found)
  {
    vtkErrorMacro("label " << this->Label << " does not occur in the image");
    return 0;
  }
  this->UpdateProgress(0.1);
  vtkNew<vtkImageData> cropped;
  {
    double spacing[3], origin[3];
    image->GetSpacing(spacing);
    image->GetOrigin(origin);
    const int* ext = image->GetExtent();
    int cd[3];
    for (int a = 0; a < 3; ++a)
    {
      cd[a] = box[2 * a + 1] - box[2 * a] + 3;
    }
    cropped->SetSpacing(spacing);
    cropped->SetOrigin(origin);
    // Voxel (box[0]-1, ...) of the input keeps its world position.
    cropped->SetExtent(ext[0] + box[0] - 1, ext[0] + box[0] - 1 + cd[0] - 1, ext[2] + box[2] - 1,
      ext[2] + box[2] - 1 + cd[1] - 1, ext[4] + box[4] - 1, ext[4] + box[4] - 1 + cd[2] - 1);
    cropped->AllocateScalars(VTK_UNSIGNED_CHAR, 1);
    auto* dst = static_cast<unsigned char*>(cropped->GetScalarPointer());
    std::fill(dst, dst + static_cast<size_t>(cd[0]) * cd[1] * cd[2], 0);
    for (int z = box[4]; z <= box[5]; ++z)
    {
      for (int y = box[2]; y <= box[3]; ++y)
      {
        const unsigned char* src =
          mask.data() + (static_cast<size_t>(z) * dims[1] + y) * dims[0] + box[0];
        unsigned char* row =
          dst + (static_cast<size_t>(z - box[4] + 1) * cd[1] + (y - box[2] + 1)) * cd[0] + 1;
        std::copy(src, src + (box[1] - box[0] + 1), row);
      }
    }
    // Direction matrices (VTK 9.1 images may carry one) carry over.
    cropped->SetDirectionMatrix(image->GetDirectionMatrix());
  }
  mask.clear();
  mask.shrink_to_fit();

  // 2. Surface of the mask.
  vtkNew<vtkDiscreteFlyingEdges3D> surface;
  surface->SetInputData(cropped);
  surface->SetValue(0, 1.0);
  surface->ComputeNormalsOff();
  surface->ComputeGradientsOff();
  surface->ComputeScalarsOff();
  surface->Update();
  vtkSmartPointer<vtkPolyData> pd = surface->GetOutput();
  if (pd->GetNumberOfPolys() == 0)
  {
    vtkErrorMacro("label " << this->Label << " gives an empty surface");
    return 0;
  }
  this->UpdateProgress(0.3);
  if (this->LargestComponentOnly)
  {
    pd = LargestComponent(pd);
  }

  // 3. Smoothing.
  if (this->SmoothingIterations > 0)
  {
    vtkNew<vtkWindowedSincPolyDataFilter> smooth;
    smooth->SetInputData(pd);
    smooth->SetNumberOfIterations(this->SmoothingIterations);
    smooth->SetPassBand(this->PassBand);
    smooth->BoundarySmoothingOff();
    smooth->FeatureEdgeSmoothingOff();
    smooth->NonManifoldSmoothingOn();
    smooth->NormalizeCoordinatesOn();
    smooth->Update();
    pd = smooth->GetOutput();
  }
  this->UpdateProgress(0.5);

  // 4.-5. Decimation, orientation, scale; then the self-intersection check.
  //    Decimation can fold the surface through itself or get stuck where
  //    every further step would tear it; another sequence of steps usually
  //    avoids both, so such a result is redone with other step sizes.
  vtkSmartPointer<vtkPolyData> result;
  std::string problem;
  const double steps[] = { 0.5, 0.4, 0.45, 0.35, 0.3, 0.25 };
  for (double maxStep : steps)
  {
    problem.clear();
    bool stalled = false;
    result = this->Finish(pd, maxStep, stalled);
    this->NumberOfIntersectingFaces = 0;
    const EdgeDefects defects = CountEdgeDefects(result);
    if (!defects.Ok())
    {
      problem = "is not a closed manifold: " + std::to_string(defects.Boundary) +
        " boundary edges, " + std::to_string(defects.NonManifold) + " non-manifold edges";
    }
    else if (stalled)
    {
      problem = "could not be decimated below " + std::to_string(result->GetNumberOfPoints()) +
        " points (target " + std::to_string(this->TargetNumberOfPoints) +
        ") without tearing the surface";
    }
    else if (this->CheckSelfIntersections)
    {
      hss::meshing::detail::Surface s;
      ToSurface(result, s);
      hss::meshing::detail::TetGenRequest check;
      check.Mesh = false;
      std::string err;
      const hss::meshing::detail::TetGenResult r =
        hss::meshing::detail::RunTetGenInChild(s, check, 600.0, {}, err);
      if (!err.empty())
      {
        vtkErrorMacro("self-intersection check of label " << this->Label << " failed: " << err);
        return 0;
      }
      this->NumberOfIntersectingFaces = r.IntersectingFaces;
      if (r.StatusCode != hss::meshing::detail::TetGenResult::Ok)
      {
        problem = "is self-intersecting: " + std::to_string(r.IntersectingFaces) +
          " intersecting faces after decimation to " + std::to_string(result->GetNumberOfPoints()) +
          " points";
      }
    }
    if (problem.empty() || this->TargetNumberOfPoints == 0)
    {
      break; // done, or no decimation to redo
    }
  }
  if (!problem.empty())
  {
    vtkErrorMacro("the surface of label "
      << this->Label << " " << problem << " (try another TargetNumberOfPoints or more smoothing)");
    return 0;
  }
  this->UpdateProgress(0.9);
  output->SetPoints(result->GetPoints());
  output->SetPolys(result->GetPolys());
  output->GetPointData()->SetNormals(result->GetPointData()->GetNormals());

  const EdgeDefects defects = CountEdgeDefects(output);
  this->NumberOfBoundaryEdges = defects.Boundary;
  this->NumberOfNonManifoldEdges = defects.NonManifold;
  this->UpdateProgress(1.0);
  return 1;
}

void vtkHSSLabelSurface::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Label: " << this->Label << "\n";
  os << indent << "SmoothingIterations: " << this->SmoothingIterations << "\n";
  os << indent << "PassBand: " << this->PassBand << "\n";
  os << indent << "TargetNumberOfPoints: " << this->TargetNumberOfPoints << "\n";
  os << indent << "LargestComponentOnly: " << this->LargestComponentOnly << "\n";
  os << indent << "Scale: " << this->Scale << "\n";
  os << indent << "CheckSelfIntersections: " << this->CheckSelfIntersections << "\n";
  os << indent << "NumberOfBoundaryEdges: " << this->NumberOfBoundaryEdges << "\n";
}
