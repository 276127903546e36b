// Shared fixtures of the HSS::Widgets tests.
#ifndef hssWidgetsTestScene_h
#define hssWidgetsTestScene_h

#include "vtkSmartPointer.h"

class vtkUnstructuredGrid;

namespace hss::widgets::test
{
/// A 6 x 4 x 3 cm block of tetrahedra (1 cm cells) with the collision flags
/// of a sphere of radius `radius` around `center` pressing into it: point
/// array `Colliding` (unsigned char, 1 = inside the sphere) and cell array
/// `CollidingTet` (int, 1 = tet centroid inside the sphere).
vtkSmartPointer<vtkUnstructuredGrid> FlaggedBlock(const double center[3], double radius);
}

#endif
