// The tet quality kernel: dihedral angles of known tets, inverted and
// degenerate counts, and its VTK access on a vtkUnstructuredGrid.
#include "hssMeshQuality.h"
#include "hssMeshingTestUtil.h"
#include "vtkHSSTetQuality.h"
#include <gtest/gtest.h>

#include "vtkNew.h"
#include "vtkPoints.h"
#include "vtkUnstructuredGrid.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

TEST(MeshQuality, AnglesCountsAndFilter)
{
  using namespace hss::meshing;
  const double deg = 180.0 / 3.14159265358979323846;

  // Corner tet: right angles along the axes, acos(1/sqrt 3) elsewhere.
  const double corner[12] = { 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1 };
  double angles[6];
  ASSERT_TRUE(TetDihedralAngles(corner, corner + 3, corner + 6, corner + 9, angles));
  // Edges ab, ac, ad are the axes.
  for (int e = 0; e < 3; ++e)
  {
    ASSERT_TRUE(std::fabs(angles[e] - 90.0) < 1e-9);
    ASSERT_TRUE(std::fabs(angles[e + 3] - std::acos(1.0 / std::sqrt(3.0)) * deg) < 1e-9);
  }
  ASSERT_TRUE(
    std::fabs(SignedTetVolume(corner, corner + 3, corner + 6, corner + 9) - 1.0 / 6.0) < 1e-15);

  // Regular tet: every dihedral angle is acos(1/3).
  const double s = 1.0 / std::sqrt(2.0);
  const double regular[12] = { 1, 0, -s, -1, 0, -s, 0, 1, s, 0, -1, s };
  ASSERT_TRUE(TetDihedralAngles(regular, regular + 3, regular + 6, regular + 9, angles));
  for (double a : angles)
  {
    ASSERT_TRUE(std::fabs(a - std::acos(1.0 / 3.0) * deg) < 1e-9);
  }

  // A mesh: one positive, one inverted, one flat, one with a bad id.
  const double pts[] = { 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 0 };
  const std::int64_t tets[] = { 0, 1, 2, 3, /**/ 0, 2, 1, 3, /**/ 0, 1, 2, 4, /**/ 0, 1, 2, 9 };
  TetQuality q = ComputeTetQuality(pts, 5, tets, 4);
  ASSERT_TRUE(q.NumberOfTets == 4);
  ASSERT_TRUE(q.Inverted == 1);
  ASSERT_TRUE(q.Degenerate == 1);
  ASSERT_TRUE(q.BadIds == 1);
  ASSERT_TRUE(std::fabs(q.MinDihedralDeg - std::acos(1.0 / std::sqrt(3.0)) * deg) < 1e-9);
  ASSERT_TRUE(std::fabs(q.MaxDihedralDeg - 90.0) < 1e-9);
  ASSERT_TRUE(std::fabs(q.MinVolume + 1.0 / 6.0) < 1e-15);
  ASSERT_TRUE(std::fabs(q.TotalVolume) < 1e-15);
  ASSERT_TRUE(IsDegenerateTet(pts, pts + 3, pts + 6, pts + 12));
  ASSERT_TRUE(!IsDegenerateTet(pts, pts + 3, pts + 6, pts + 9));
  // A sliver just above the threshold is not degenerate; one below is.
  const double low[12] = { 0, 0, 0, 1, 0, 0, 0, 1, 0, 0.5, 0.5, 1e-13 };
  ASSERT_TRUE(IsDegenerateTet(low, low + 3, low + 6, low + 9));
  const double high[12] = { 0, 0, 0, 1, 0, 0, 0, 1, 0, 0.5, 0.5, 1e-10 };
  ASSERT_TRUE(!IsDegenerateTet(high, high + 3, high + 6, high + 9));
  // Empty mesh.
  q = ComputeTetQuality(pts, 5, tets, 0);
  ASSERT_TRUE(q.NumberOfTets == 0 && q.MinDihedralDeg == 0.0 && q.MaxDihedralDeg == 0.0);

  // VTK access: tets are evaluated, other cells counted apart.
  vtkNew<vtkUnstructuredGrid> grid;
  vtkNew<vtkPoints> points;
  for (int i = 0; i < 5; ++i)
  {
    points->InsertNextPoint(pts + 3 * i);
  }
  grid->SetPoints(points);
  const vtkIdType t0[4] = { 0, 1, 2, 3 }, t1[4] = { 0, 2, 1, 3 }, tri[3] = { 0, 1, 4 };
  grid->InsertNextCell(VTK_TETRA, 4, t0);
  grid->InsertNextCell(VTK_TRIANGLE, 3, tri);
  grid->InsertNextCell(VTK_TETRA, 4, t1);
  vtkNew<vtkHSSTetQuality> quality;
  ASSERT_TRUE(quality->Compute(grid));
  ASSERT_TRUE(quality->GetNumberOfTets() == 2);
  ASSERT_TRUE(quality->GetNumberOfOtherCells() == 1);
  ASSERT_TRUE(quality->GetInverted() == 1);
  ASSERT_TRUE(quality->GetDegenerate() == 0);
  const TetQuality direct = vtkHSSTetQuality::Evaluate(grid);
  ASSERT_TRUE(direct.Inverted == 1 && direct.NumberOfTets == 2);
}
