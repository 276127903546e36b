// The real CT label image of libcgal-demo (liver.inr.gz): the reader gives
// its size, spacing and label counts; the right kidney (label 127) goes
// through vtkHSSLabelSurface and vtkHSSTetGenMesher in metres.
#include "hssMeshingTestUtil.h"
#include "vtkHSSINRReader.h"
#include "vtkHSSLabelSurface.h"
#include "vtkHSSTetGenMesher.h"
#include "vtkHSSTetQuality.h"
#include <gtest/gtest.h>

#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGrid.h"

#include <cmath>
#include <iostream>
#include <map>

TEST(LiverMesh, CgalLiverImage)
{
  using hss::meshing::test::Errors;
  const std::string path = std::string(HSS_LIVER_INR);
  ASSERT_TRUE(!path.empty());
  ASSERT_TRUE(vtkHSSINRReader::CanReadFile(path.c_str()) == 1);

  vtkNew<vtkHSSINRReader> reader;
  Errors re(reader);
  reader->SetFileName(path.c_str());
  reader->Update();
  ASSERT_TRUE(!re.Any());
  vtkImageData* image = reader->GetOutput();
  int dims[3];
  image->GetDimensions(dims);
  ASSERT_TRUE(dims[0] == 438 && dims[1] == 353 && dims[2] == 165);
  const double* sp = image->GetSpacing();
  ASSERT_TRUE(std::fabs(sp[0] - 0.617) < 1e-3 && std::fabs(sp[1] - 0.617) < 1e-3);
  ASSERT_TRUE(std::fabs(sp[2] - 1.333) < 1e-3);
  ASSERT_TRUE(image->GetScalarType() == VTK_UNSIGNED_CHAR);
  auto* labels = vtkUnsignedCharArray::SafeDownCast(image->GetPointData()->GetScalars());
  ASSERT_TRUE(labels != nullptr);
  std::map<int, long> count;
  for (vtkIdType i = 0; i < labels->GetNumberOfValues(); ++i)
  {
    ++count[labels->GetValue(i)];
  }
  for (const auto& c : count)
  {
    std::cout << "label " << c.first << ": " << c.second << " voxels\n";
  }
  ASSERT_TRUE(count[255] > 1000000); // liver
  ASSERT_TRUE(count[127] > 100000);  // right kidney
  ASSERT_TRUE(count[85] > 10000);    // gallbladder

  vtkNew<vtkHSSLabelSurface> surface;
  Errors se(surface);
  surface->SetInputConnection(reader->GetOutputPort());
  surface->SetLabel(127);
  surface->SetTargetNumberOfPoints(400);
  surface->SetScale(0.001);
  vtkNew<vtkHSSTetGenMesher> mesher;
  Errors me(mesher);
  mesher->SetInputConnection(surface->GetOutputPort());
  mesher->SetRadiusEdgeRatio(2.0);
  mesher->Update();
  ASSERT_TRUE(!se.Any() && !me.Any());
  std::cout << "surface " << surface->GetOutput()->GetNumberOfPoints() << " points; mesh "
            << mesher->GetOutput()->GetNumberOfPoints() << " points, "
            << mesher->GetOutput()->GetNumberOfCells() << " tets\n";
  ASSERT_TRUE(std::abs(surface->GetOutput()->GetNumberOfPoints() - 400) <= 20);
  vtkNew<vtkHSSTetQuality> q;
  q->Compute(mesher->GetOutput());
  ASSERT_TRUE(q->GetNumberOfTets() > 400);
  ASSERT_TRUE(q->GetInverted() == 0 && q->GetDegenerate() == 0);
  // In metres: the mesh volume is about the kidney's voxel volume.
  const double voxels = static_cast<double>(count[127]) * sp[0] * sp[1] * sp[2] * 1e-9;
  std::cout << "mesh volume " << q->GetTotalVolume() << " m^3, voxels " << voxels << " m^3\n";
  ASSERT_TRUE(std::fabs(q->GetTotalVolume() - voxels) < 0.1 * voxels);
  double b[6];
  mesher->GetOutput()->GetBounds(b);
  for (int a = 0; a < 3; ++a)
  {
    ASSERT_TRUE(b[2 * a] >= 0.0 && b[2 * a + 1] <= 0.001 * sp[a] * (dims[a] - 1));
  }
}
