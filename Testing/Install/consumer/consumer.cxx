// Uses the installed SDK: a tet with a vertex of another tet inside it,
// found by the plain kernel and by the VTK filter; the simulation's header
// compiles on its own; the common pieces (HSS::FiltersCore's grid copy,
// HSS::hssForceMap, HSS::hssCommon's number parser) link from the prefix.
// Prints the contacts and exits 0 when everything agrees with the hand
// count (one contact each, the grid's 4 points and 1 tet, the force map's
// small-signal gain threshold / (2 common force), 0x1p-2 = 0.25).
#include "hssForceMap.h"
#include "hssGridVTK.h"
#include "hssParse.h"
#include "hssSimulation.h"
#include "vtkHSSCollisionDetection.h"

#include <vtkCellType.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>

#include <cmath>
#include <cstdio>
#include <string>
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
  std::vector<double> points;
  std::vector<std::int64_t> tets;
  std::string error;
  const bool copied = hss::grid::CopyGridTets(grid(a), points, tets, error);
  hss::response::ForceMapSettings map;
  map.Mapping = hss::response::ForceMapping::A3Norm;
  const double gain = hss::response::SmallSignalGain(map);
  double quarter = 0;
  const bool parsed = hss::ParseFiniteNumber("0x1p-2", quarter);
  std::printf("sdk: grid %zu points %zu tet(s) %s, gain %g, parse %g\n", points.size() / 3,
    tets.size() / 4, error.c_str(), gain, quarter);
  const bool common = copied && points == a && tets == std::vector<std::int64_t>{ 0, 1, 2, 3 } &&
    std::abs(gain - map.ForceThreshold / (2 * map.CommonForce)) < 1e-12 && parsed &&
    quarter == 0.25;
  return contacts.size() == 1 && found == 1 && common ? 0 : 2;
}
