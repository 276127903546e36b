// vtkHSSLabelSurface on a synthetic label image: a ball of label 3 (and a
// smaller ball of label 3 apart from it) in a box; label 5 touches the image
// border. The surface is closed, one component, outward, near the target
// point count, and feeds vtkHSSTetGenMesher.
#include "hssMeshingTestUtil.h"
#include "vtkHSSLabelSurface.h"
#include "vtkHSSTetGenMesher.h"
#include "vtkHSSTetQuality.h"
#include <gtest/gtest.h>

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkFeatureEdges.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkPolyDataConnectivityFilter.h"
#include "vtkUnstructuredGrid.h"

#include <cmath>
#include <cstdlib>
#include <iostream>

namespace
{
using hss::meshing::test::Errors;

vtkSmartPointer<vtkImageData> Labels()
{
  auto im = vtkSmartPointer<vtkImageData>::New();
  im->SetDimensions(48, 40, 36);
  im->SetSpacing(0.5, 0.5, 0.75);
  im->SetOrigin(10.0, 0.0, -5.0);
  im->AllocateScalars(VTK_UNSIGNED_CHAR, 1);
  for (int z = 0; z < 36; ++z)
    for (int y = 0; y < 40; ++y)
      for (int x = 0; x < 48; ++x)
      {
        unsigned char v = 0;
        const double wx = 0.5 * x, wy = 0.5 * y, wz = 0.75 * z; // minus origin
        if (std::hypot(wx - 12.0, wy - 10.0, wz - 13.0) < 6.0)
        {
          v = 3; // the big ball
        }
        else if (std::hypot(wx - 3.0, wy - 3.0, wz - 3.0) < 2.0)
        {
          v = 3; // a small ball, another component
        }
        else if (x < 6 && y > 30)
        {
          v = 5; // a slab on the image border
        }
        *static_cast<unsigned char*>(im->GetScalarPointer(x, y, z)) = v;
      }
  return im;
}

/// Signed volume enclosed by a triangle surface (positive when outward).
double SignedVolume(vtkPolyData* pd)
{
  double v = 0.0;
  auto it = vtk::TakeSmartPointer(pd->GetPolys()->NewIterator());
  for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell())
  {
    vtkIdType n;
    const vtkIdType* ids;
    it->GetCurrentCell(n, ids);
    double a[3], b[3], c[3];
    pd->GetPoint(ids[0], a);
    pd->GetPoint(ids[1], b);
    pd->GetPoint(ids[2], c);
    v += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
           a[2] * (b[0] * c[1] - b[1] * c[0])) /
      6.0;
  }
  return v;
}

int CountOpenEdges(vtkPolyData* pd)
{
  vtkNew<vtkFeatureEdges> fe;
  fe->SetInputData(pd);
  fe->BoundaryEdgesOn();
  fe->NonManifoldEdgesOn();
  fe->FeatureEdgesOff();
  fe->ManifoldEdgesOff();
  fe->Update();
  return static_cast<int>(fe->GetOutput()->GetNumberOfLines());
}

int CountRegions(vtkPolyData* pd)
{
  vtkNew<vtkPolyDataConnectivityFilter> c;
  c->SetInputData(pd);
  c->SetExtractionModeToAllRegions();
  c->Update();
  return c->GetNumberOfExtractedRegions();
}
}

TEST(LabelSurface, SphereLabels)
{
  vtkSmartPointer<vtkImageData> image = Labels();

  vtkNew<vtkHSSLabelSurface> surface;
  Errors e(surface);
  surface->SetInputData(image);
  surface->SetLabel(3);
  surface->SetTargetNumberOfPoints(300);
  surface->SetSmoothingIterations(15);
  surface->SetPassBand(0.1);
  surface->Update();
  ASSERT_TRUE(!e.Any());
  vtkPolyData* pd = surface->GetOutput();
  const vtkIdType np = pd->GetNumberOfPoints();
  std::cout << np << " points, " << pd->GetNumberOfPolys() << " triangles\n";
  ASSERT_TRUE(std::abs(np - 300) <= 15);
  ASSERT_TRUE(pd->GetNumberOfPolys() == 2 * (np - 2)); // closed genus-0 triangle surface
  ASSERT_TRUE(surface->GetNumberOfBoundaryEdges() == 0);
  ASSERT_TRUE(CountOpenEdges(pd) == 0);
  ASSERT_TRUE(CountRegions(pd) == 1);
  ASSERT_TRUE(surface->GetNumberOfIntersectingFaces() == 0);
  // The big ball (centre (22, 10, 8) in world coordinates, radius 6): outward
  // orientation, about its volume, and around its centre.
  const double ball = 4.0 / 3.0 * 3.14159265358979 * 216.0;
  const double vol = SignedVolume(pd);
  std::cout << "volume " << vol << " (ball " << ball << ")\n";
  ASSERT_TRUE(vol > 0.85 * ball && vol < 1.15 * ball);
  double b[6];
  pd->GetBounds(b);
  ASSERT_TRUE(std::fabs(0.5 * (b[0] + b[1]) - 22.0) < 0.5);
  ASSERT_TRUE(std::fabs(0.5 * (b[2] + b[3]) - 10.0) < 0.5);
  ASSERT_TRUE(std::fabs(0.5 * (b[4] + b[5]) - 8.0) < 0.5);
  ASSERT_TRUE(b[1] - b[0] > 10.0 && b[1] - b[0] < 13.0);

  // It meshes.
  vtkNew<vtkHSSTetGenMesher> mesher;
  Errors me(mesher);
  mesher->SetInputConnection(surface->GetOutputPort());
  mesher->SetRadiusEdgeRatio(2.0);
  mesher->Update();
  ASSERT_TRUE(!me.Any());
  vtkNew<vtkHSSTetQuality> quality;
  quality->Compute(mesher->GetOutput());
  std::cout << quality->GetNumberOfTets() << " tets\n";
  ASSERT_TRUE(quality->GetNumberOfTets() > 0);
  ASSERT_TRUE(quality->GetInverted() == 0 && quality->GetDegenerate() == 0);

  // Scale (mm -> m) applies to the coordinates.
  surface->SetScale(0.001);
  surface->Update();
  ASSERT_TRUE(!e.Any());
  double bs[6];
  surface->GetOutput()->GetBounds(bs);
  for (int i = 0; i < 6; ++i)
  {
    ASSERT_TRUE(std::fabs(bs[i] - 0.001 * b[i]) < 1e-9);
  }

  // A label on the image border still closes; with all components kept, the
  // two balls of label 3 are two regions.
  surface->SetScale(1.0);
  surface->SetLabel(5);
  surface->SetTargetNumberOfPoints(0);
  surface->Update();
  ASSERT_TRUE(!e.Any());
  ASSERT_TRUE(CountOpenEdges(surface->GetOutput()) == 0);
  ASSERT_TRUE(SignedVolume(surface->GetOutput()) > 0.0);
  surface->SetLabel(3);
  surface->LargestComponentOnlyOff();
  surface->Update();
  ASSERT_TRUE(!e.Any());
  ASSERT_TRUE(CountRegions(surface->GetOutput()) == 2);

  // A label that is not in the image.
  surface->SetLabel(7);
  surface->Update();
  ASSERT_TRUE(e.Any());
  ASSERT_TRUE(e.Message().find("label 7 does not occur") != std::string::npos);
  ASSERT_TRUE(surface->GetOutput()->GetNumberOfPoints() == 0);
}
