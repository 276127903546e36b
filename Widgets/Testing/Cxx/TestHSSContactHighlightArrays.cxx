// vtkHSSContactHighlight: exact colours and counts from the flag arrays, a
// mesh without flags, and a clear error for a malformed flag array.
#include "hssWidgetsTestScene.h"
#include "vtkCellData.h"
#include "vtkDoubleArray.h"
#include "vtkExecutive.h"
#include "vtkHSSContactHighlight.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkTestErrorObserver.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGrid.h"
#include <gtest/gtest.h>

TEST(ContactHighlight, Arrays)
{
  const double center[3] = { 0.06, 0.04, 0.03 };
  auto grid = hss::widgets::test::FlaggedBlock(center, 0.025);
  vtkDataArray* pflags = grid->GetPointData()->GetArray("Colliding");
  vtkDataArray* cflags = grid->GetCellData()->GetArray("CollidingTet");
  vtkIdType flaggedPoints = 0;
  vtkIdType flaggedCells = 0;
  for (vtkIdType i = 0; i < pflags->GetNumberOfTuples(); ++i)
  {
    flaggedPoints += pflags->GetComponent(i, 0) != 0;
  }
  for (vtkIdType i = 0; i < cflags->GetNumberOfTuples(); ++i)
  {
    flaggedCells += cflags->GetComponent(i, 0) != 0;
  }
  ASSERT_FALSE(
    flaggedPoints == 0 || flaggedPoints == grid->GetNumberOfPoints() || flaggedCells == 0)
    << "fixture should flag some but not all points and cells";

  vtkNew<vtkHSSContactHighlight> hl;
  hl->SetInputData(grid);
  hl->SetBaseColor(0.0, 0.0, 1.0);
  hl->SetContactColor(1.0, 0.5, 0.0);
  hl->Update();
  auto* out = vtkUnstructuredGrid::SafeDownCast(hl->GetOutput());
  ASSERT_FALSE(!out || out->GetNumberOfPoints() != grid->GetNumberOfPoints())
    << "output is not the input mesh";
  ASSERT_TRUE(hl->GetNumberOfContactPoints() == flaggedPoints &&
    hl->GetNumberOfContactCells() == flaggedCells)
    << "contact counts: points " << hl->GetNumberOfContactPoints() << "/" << flaggedPoints
    << " cells " << hl->GetNumberOfContactCells() << "/" << flaggedCells;
  auto* pc = vtkUnsignedCharArray::SafeDownCast(out->GetPointData()->GetArray("ContactColors"));
  auto* cc = vtkUnsignedCharArray::SafeDownCast(out->GetCellData()->GetArray("ContactColors"));
  ASSERT_FALSE(!pc || !cc || pc->GetNumberOfComponents() != 3 || cc->GetNumberOfComponents() != 3)
    << "RGB colour arrays missing";
  for (vtkIdType i = 0; i < out->GetNumberOfPoints(); ++i)
  {
    const bool on = pflags->GetComponent(i, 0) != 0;
    const unsigned char* c = pc->GetPointer(3 * i);
    ASSERT_FALSE(
      on ? (c[0] != 255 || c[1] != 128 || c[2] != 0) : (c[0] != 0 || c[1] != 0 || c[2] != 255))
      << "point colour";
  }
  for (vtkIdType i = 0; i < out->GetNumberOfCells(); ++i)
  {
    const bool on = cflags->GetComponent(i, 0) != 0;
    ASSERT_FALSE((cc->GetValue(3 * i) == 255) != on) << "cell colour";
  }

  // A mesh that touches nothing carries no flags: all base colour, no error.
  vtkNew<vtkUnstructuredGrid> plain;
  plain->ShallowCopy(grid);
  plain->GetPointData()->RemoveArray("Colliding");
  plain->GetCellData()->RemoveArray("CollidingTet");
  hl->SetInputData(plain);
  hl->Update();
  ASSERT_FALSE(hl->GetNumberOfContactPoints() != 0 || hl->GetNumberOfContactCells() != 0)
    << "unflagged mesh reports contacts";

  // A 3-component "Colliding" array is rejected with a message naming it.
  vtkNew<vtkDoubleArray> bad;
  bad->SetName("Colliding");
  bad->SetNumberOfComponents(3);
  bad->SetNumberOfTuples(plain->GetNumberOfPoints());
  bad->Fill(1.0);
  plain->GetPointData()->AddArray(bad);
  vtkNew<vtkTest::ErrorObserver> errors;
  hl->AddObserver(vtkCommand::ErrorEvent, errors);
  hl->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, errors);
  hl->SetInputData(plain);
  hl->Update();
  ASSERT_FALSE(!errors->GetError() ||
    errors->GetErrorMessage().find("'Colliding' must have 1 component") == std::string::npos)
    << "malformed flag array not reported";
}
