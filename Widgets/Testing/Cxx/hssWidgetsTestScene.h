// Shared fixtures of the HSS::Widgets tests.
#ifndef hssWidgetsTestScene_h
#define hssWidgetsTestScene_h

#include "vtkSmartPointer.h"

#include <string>

class vtkRenderWindow;
class vtkUnstructuredGrid;

namespace hss::widgets::test
{
/// A 6 x 4 x 3 cm block of tetrahedra (1 cm cells) with the collision flags
/// of a sphere of radius `radius` around `center` pressing into it: point
/// array `Colliding` (unsigned char, 1 = inside the sphere) and cell array
/// `CollidingTet` (int, 1 = tet centroid inside the sphere).
vtkSmartPointer<vtkUnstructuredGrid> FlaggedBlock(const double center[3], double radius);

/// Registers VTK's testing object factory once, as VTK's test driver does:
/// render window interactors are vtkTestingInteractor (no event loop).
void UseTestingInteractor();

/// Compares the window's image with Widgets/Testing/Data/Baseline/<name>.png
/// (vtkTesting, with vtkRegressionTestImage's threshold 0.15); the image and
/// any difference image go to Testing/Temporary. Returns vtkTesting's
/// result (PASSED, FAILED).
int CompareWithBaseline(vtkRenderWindow* win, const std::string& name);
}

#endif
