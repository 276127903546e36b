#include "hssWidgetsTestScene.h"

#include "vtkCellData.h"
#include "vtkDataSetTriangleFilter.h"
#include "vtkGenericCell.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkMath.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkRenderWindow.h"
#include "vtkSmartPointer.h"
#include "vtkTesting.h"
#include "vtkTestingObjectFactory.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGrid.h"

namespace hss::widgets::test
{
vtkSmartPointer<vtkUnstructuredGrid> FlaggedBlock(const double center[3], double radius)
{
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(7, 5, 4);
  image->SetSpacing(0.01, 0.01, 0.01);
  auto tets = vtkSmartPointer<vtkDataSetTriangleFilter>::New();
  tets->SetInputData(image);
  tets->Update();
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  grid->ShallowCopy(tets->GetOutput());

  const double r2 = radius * radius;
  auto colliding = vtkSmartPointer<vtkUnsignedCharArray>::New();
  colliding->SetName("Colliding");
  colliding->SetNumberOfTuples(grid->GetNumberOfPoints());
  for (vtkIdType i = 0; i < grid->GetNumberOfPoints(); ++i)
  {
    double p[3];
    grid->GetPoint(i, p);
    colliding->SetValue(i, vtkMath::Distance2BetweenPoints(p, center) < r2 ? 1 : 0);
  }
  grid->GetPointData()->AddArray(colliding);

  auto collidingTet = vtkSmartPointer<vtkIntArray>::New();
  collidingTet->SetName("CollidingTet");
  collidingTet->SetNumberOfTuples(grid->GetNumberOfCells());
  for (vtkIdType c = 0; c < grid->GetNumberOfCells(); ++c)
  {
    double centroid[3] = { 0, 0, 0 };
    vtkIdType n = 0;
    const vtkIdType* ids = nullptr;
    grid->GetCellPoints(c, n, ids);
    for (vtkIdType k = 0; k < n; ++k)
    {
      double p[3];
      grid->GetPoint(ids[k], p);
      for (int j = 0; j < 3; ++j)
      {
        centroid[j] += p[j] / static_cast<double>(n);
      }
    }
    collidingTet->SetValue(c, vtkMath::Distance2BetweenPoints(centroid, center) < r2 ? 1 : 0);
  }
  grid->GetCellData()->AddArray(collidingTet);
  return grid;
}

void UseTestingInteractor()
{
  static const bool registered = []
  {
    vtkObjectFactoryCollection* collection = vtkObjectFactory::GetRegisteredFactories();
    collection->InitTraversal();
    while (vtkObjectFactory* f = collection->GetNextItem())
    {
      f->Disable("vtkRenderWindowInteractor");
    }
    vtkObjectFactory::RegisterFactory(vtkSmartPointer<vtkTestingObjectFactory>::New());
    return true;
  }();
  (void)registered;
}

int CompareWithBaseline(vtkRenderWindow* win, const std::string& name)
{
  const std::string baseline = std::string(HSS_WIDGETS_BASELINE_DIR) + "/" + name + ".png";
  std::string args[] = { name, "-T", HSS_WIDGETS_TEMP_DIR, "-V", baseline };
  char* argv[] = { args[0].data(), args[1].data(), args[2].data(), args[3].data(), args[4].data() };
  return vtkTesting::Test(5, argv, win, 0.15);
}
}
