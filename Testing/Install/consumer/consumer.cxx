// Uses the installed SDK: a tet with a vertex of another tet inside it,
// found by the plain kernel and by the VTK filter; the simulation's header
// compiles on its own. Prints the contacts and exits 0 when both agree with
// the hand count (one contact each).
#include "hssSimulation.h"
#include "vtkHSSCollisionDetection.h"

#include <vtkCellType.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>

#include <cstdio>
#include <vector>

int main()
{
  // Tet A: the unit corner tet. Tet B: its vertex 0 at (0.1, 0.1, 0.1),
  // inside A; its other vertices far outside.
  const std::vector<double> a = { 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1 };
  const std::vector<double> b = { 0.1, 0.1, 0.1, 3, 0.1, 0.1, 0.1, 3, 0.1, 0.1, 0.1, 3 };
  const std::vector<std::int64_t> tet = { 0, 1, 2, 3 };
  std::vector<hss::collision::Object> objects(2);
  objects[0].Points = a.data();
  objects[0].NumberOfPoints = 4;
  objects[0].Tets = tet.data();
  objects[0].NumberOfTets = 1;
  objects[1].Points = b.data();
  objects[1].NumberOfPoints = 4;
  objects[1].Tets = tet.data();
  objects[1].NumberOfTets = 1;
  hss::collision::Detector detector;
  std::vector<hss::collision::Contact> contacts;
  if (!detector.Detect(objects, contacts).Ok)
  {
    return 1;
  }
  std::printf("kernel: %zu contact(s)\n", contacts.size());

  auto grid = [](const std::vector<double>& p)
  {
    vtkNew<vtkPoints> points;
    for (int i = 0; i < 4; ++i)
      points->InsertNextPoint(&p[3 * i]);
    auto g = vtkSmartPointer<vtkUnstructuredGrid>::New();
    g->SetPoints(points);
    const vtkIdType ids[4] = { 0, 1, 2, 3 };
    g->InsertNextCell(VTK_TETRA, 4, ids);
    return g;
  };
  vtkNew<vtkHSSCollisionDetection> filter;
  filter->AddInputDataObject(0, grid(a));
  filter->AddInputDataObject(0, grid(b));
  filter->Update();
  const vtkIdType found = filter->GetNumberOfContacts();
  std::printf("filter: %lld contact(s)\n", static_cast<long long>(found));
  hss::response::Simulation simulation; // the header is usable on its own
  (void)simulation;
  return contacts.size() == 1 && found == 1 ? 0 : 2;
}
