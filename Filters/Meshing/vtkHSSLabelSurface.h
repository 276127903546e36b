// vtkHSSLabelSurface: one label of a label image (vtkImageData) in, a closed,
// consistently oriented, outward-facing triangle surface (vtkPolyData) out,
// ready for vtkHSSTetGenMesher.
//
// Usage:
//   vtkNew<vtkHSSLabelSurface> surface;
//   surface->SetInputConnection(reader->GetOutputPort()); // e.g. vtkHSSINRReader
//   surface->SetLabel(127);                 // voxels equal to this value
//   surface->SetTargetNumberOfPoints(1000); // decimate to about this; 0 = off
//   surface->SetSmoothingIterations(20);    // windowed sinc; 0 = off
//   surface->SetPassBand(0.05);
//   surface->SetScale(0.001);               // e.g. mm -> m; applied last
//   vtkNew<vtkHSSTetGenMesher> mesher;
//   mesher->SetInputConnection(surface->GetOutputPort());
//
// Measured on libcgal-demo's liver.inr.gz (defaults otherwise, Scale 0.001,
// then vtkHSSTetGenMesher with RadiusEdgeRatio 3, no volume bound):
//   kidney (label 127), TargetNumberOfPoints 360:  1946 points,  6400 tets
//   liver  (label 255), TargetNumberOfPoints 1300: 12614 points, 42455 tets
//
// Steps: discrete flying edges on the label, windowed sinc smoothing,
// quadric decimation to the target point count (in steps that keep the
// surface closed and manifold), largest connected component, clean, triangles only, consistent
// outward normals, then a self-intersection check (decimation redone in
// other steps if the surface folds through itself). Errors (label absent,
// surface not closed or self-intersecting) are reported
// with vtkErrorMacro and leave the output empty.
#ifndef vtkHSSLabelSurface_h
#define vtkHSSLabelSurface_h

#include "hssFiltersMeshingModule.h" // export macro
#include "vtkPolyDataAlgorithm.h"
#include "vtkSmartPointer.h" // for Finish

class HSSFILTERSMESHING_EXPORT vtkHSSLabelSurface : public vtkPolyDataAlgorithm
{
public:
  static vtkHSSLabelSurface* New();
  vtkTypeMacro(vtkHSSLabelSurface, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// The label value to extract. Default 1.
  vtkSetMacro(Label, double);
  vtkGetMacro(Label, double);

  /// Windowed sinc smoothing iterations (0 = no smoothing). Default 20.
  vtkSetClampMacro(SmoothingIterations, int, 0, 10000);
  vtkGetMacro(SmoothingIterations, int);

  /// Windowed sinc pass band (0..2, smaller smooths more). Default 0.1.
  vtkSetClampMacro(PassBand, double, 0.0, 2.0);
  vtkGetMacro(PassBand, double);

  /// Number of surface points to decimate to (0 = no decimation). The result
  /// is within a few percent of it. Default 0.
  vtkSetClampMacro(TargetNumberOfPoints, vtkIdType, 0, VTK_ID_MAX);
  vtkGetMacro(TargetNumberOfPoints, vtkIdType);

  /// Keep only the largest connected component. Default on.
  vtkSetMacro(LargestComponentOnly, bool);
  vtkGetMacro(LargestComponentOnly, bool);
  vtkBooleanMacro(LargestComponentOnly, bool);

  /// Factor applied to the output coordinates (e.g. 0.001 for mm -> m),
  /// about the origin of the image's frame. Default 1.
  vtkSetMacro(Scale, double);
  vtkGetMacro(Scale, double);

  /// Check the result for self-intersections (TetGen "d", in a child
  /// process) and redo the decimation in other steps when it folds through
  /// itself. Default on.
  vtkSetMacro(CheckSelfIntersections, bool);
  vtkGetMacro(CheckSelfIntersections, bool);
  vtkBooleanMacro(CheckSelfIntersections, bool);

  /// Number of intersecting faces of the last result (0 when none or unchecked).
  vtkGetMacro(NumberOfIntersectingFaces, vtkIdType);

  /// Number of boundary edges of the last output (0 when closed).
  vtkGetMacro(NumberOfBoundaryEdges, vtkIdType);
  /// Number of non-manifold edges of the last output (0 when manifold).
  vtkGetMacro(NumberOfNonManifoldEdges, vtkIdType);

protected:
  vtkHSSLabelSurface();
  ~vtkHSSLabelSurface() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  /// Decimation (steps of at most maxStep), largest component, triangles,
  /// outward normals and Scale, from the smoothed surface. `stalled` is set
  /// when the target could not be reached without tearing the surface.
  vtkSmartPointer<vtkPolyData> Finish(vtkPolyData* smoothed, double maxStep, bool& stalled);

  double Label = 1.0;
  int SmoothingIterations = 20;
  double PassBand = 0.1;
  vtkIdType TargetNumberOfPoints = 0;
  bool LargestComponentOnly = true;
  double Scale = 1.0;
  bool CheckSelfIntersections = true;
  vtkIdType NumberOfIntersectingFaces = 0;
  vtkIdType NumberOfBoundaryEdges = 0;
  vtkIdType NumberOfNonManifoldEdges = 0;

private:
  vtkHSSLabelSurface(const vtkHSSLabelSurface&) = delete;
  void operator=(const vtkHSSLabelSurface&) = delete;
};

#endif
