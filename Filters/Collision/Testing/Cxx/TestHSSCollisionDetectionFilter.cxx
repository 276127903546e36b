// vtkHSSCollisionDetection in a pipeline: outputs, arrays, field data, the
// pair mask, pieces, and bad input (errors observed, outputs empty).
#include "hssCollisionTestMeshes.h"
#include "vtkHSSCollisionDetection.h"

#include <gtest/gtest.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkExecutive.h>
#include <vtkFieldData.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkTestErrorObserver.h>
#include <vtkTrivialProducer.h>
#include <vtkUnstructuredGrid.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace
{

vtkSmartPointer<vtkUnstructuredGrid> ToGrid(const hss::test::Mesh& m)
{
  auto g = vtkSmartPointer<vtkUnstructuredGrid>::New();
  auto pts = vtkSmartPointer<vtkPoints>::New();
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(m.NumberOfPoints());
  for (vtkIdType i = 0; i < m.NumberOfPoints(); ++i)
  {
    pts->SetPoint(i, &m.Points[3 * i]);
  }
  g->SetPoints(pts);
  g->Allocate(m.NumberOfTets());
  for (vtkIdType t = 0; t < m.NumberOfTets(); ++t)
  {
    vtkIdType ids[4] = { m.Tets[4 * t], m.Tets[4 * t + 1], m.Tets[4 * t + 2], m.Tets[4 * t + 3] };
    g->InsertNextCell(VTK_TETRA, 4, ids);
  }
  return g;
}

vtkIdType RunCount(vtkHSSCollisionDetection* f)
{
  f->Modified();
  f->Update();
  return f->GetOutput()->GetNumberOfPoints();
}

/// Every block's Colliding then CollidingTet values, one after another.
std::vector<unsigned char> Flags(vtkMultiBlockDataSet* objs)
{
  std::vector<unsigned char> out;
  for (unsigned int i = 0; i < objs->GetNumberOfBlocks(); ++i)
  {
    auto* ug = vtkUnstructuredGrid::SafeDownCast(objs->GetBlock(i));
    for (vtkDataArray* a :
      { ug->GetPointData()->GetArray("Colliding"), ug->GetCellData()->GetArray("CollidingTet") })
    {
      for (vtkIdType k = 0; k < a->GetNumberOfTuples(); ++k)
      {
        out.push_back(static_cast<unsigned char>(a->GetTuple1(k)));
      }
    }
  }
  return out;
}
} // namespace

TEST(CollisionDetectionFilter, OutputsPairsPiecesAndBadInput)
{
  std::mt19937_64 rng(11);
  hss::test::Mesh a = hss::test::CubeMesh(4, 1.0);
  hss::test::Mesh b = hss::test::CubeMesh(4, 1.0);
  hss::test::Mesh c = hss::test::CubeMesh(3, 1.0);
  hss::test::RandomRigid(b, rng, 1.0, 0.4);
  hss::test::RandomRigid(c, rng, 1.0, 0.4);
  auto ga = ToGrid(a);
  auto gb = ToGrid(b);
  auto gc = ToGrid(c);

  vtkNew<vtkHSSCollisionDetection> f;
  f->AddInputData(ga);
  f->AddInputData(gb);
  f->AddInputData(gc);
  f->Update();
  vtkPolyData* out = f->GetOutput();
  const vtkIdType n = out->GetNumberOfPoints();
  EXPECT_TRUE(n > 0) << "overlapping cubes collide";
  EXPECT_TRUE(f->GetNumberOfContacts() == n) << "NumberOfContacts";
  EXPECT_TRUE(out->GetNumberOfVerts() == n) << "one vertex cell per contact";
  for (const char* name : { "VertexObject", "VertexId", "TetObject", "TetId", "Barycentric" })
  {
    EXPECT_TRUE(out->GetPointData()->GetArray(name) != nullptr) << "array " << name;
  }
  EXPECT_TRUE(out->GetPointData()->GetArray("Barycentric")->GetNumberOfComponents() == 4)
    << "4 weights";
  for (const char* name : { "BuildMs", "QueryMs", "NarrowMs", "TotalMs", "Contacts", "Candidates" })
  {
    EXPECT_TRUE(out->GetFieldData()->GetArray(name) != nullptr) << "field " << name;
  }
  EXPECT_TRUE(out->GetFieldData()->GetArray("Contacts")->GetTuple1(0) == n) << "Contacts field";
  // Contact points sit at the vertex positions and weights reproduce them.
  vtkDataArray* vo = out->GetPointData()->GetArray("VertexObject");
  vtkDataArray* vid = out->GetPointData()->GetArray("VertexId");
  vtkDataArray* to = out->GetPointData()->GetArray("TetObject");
  vtkDataArray* tid = out->GetPointData()->GetArray("TetId");
  vtkDataArray* bw = out->GetPointData()->GetArray("Barycentric");
  vtkUnstructuredGrid* grids[3] = { ga, gb, gc };
  double worst = 0;
  for (vtkIdType i = 0; i < n; ++i)
  {
    double p[3];
    grids[static_cast<int>(vo->GetTuple1(i))]->GetPoint(
      static_cast<vtkIdType>(vid->GetTuple1(i)), p);
    double q[3];
    out->GetPoint(i, q);
    EXPECT_TRUE(p[0] == q[0] && p[1] == q[1] && p[2] == q[2]) << "contact point is the vertex";
    vtkUnstructuredGrid* tg = grids[static_cast<int>(to->GetTuple1(i))];
    vtkIdType npts = 0;
    const vtkIdType* ids = nullptr;
    tg->GetCellPoints(static_cast<vtkIdType>(tid->GetTuple1(i)), npts, ids);
    double r[3] = { 0, 0, 0 };
    for (int k = 0; k < 4; ++k)
    {
      double v[3];
      tg->GetPoint(ids[k], v);
      for (int j = 0; j < 3; ++j)
      {
        r[j] += bw->GetComponent(i, k) * v[j];
      }
    }
    worst =
      std::max({ worst, std::abs(r[0] - p[0]), std::abs(r[1] - p[1]), std::abs(r[2] - p[2]) });
  }
  EXPECT_TRUE(worst < 1e-12) << "barycentric weights reproduce the vertex (error " << worst << ")";

  vtkMultiBlockDataSet* objs = f->GetCollidingObjects();
  EXPECT_TRUE(objs && objs->GetNumberOfBlocks() == 3) << "three colliding-object blocks";
  auto* b0 = vtkUnstructuredGrid::SafeDownCast(objs->GetBlock(0));
  EXPECT_TRUE(
    b0 && b0->GetPointData()->GetArray("Colliding") && b0->GetCellData()->GetArray("CollidingTet"))
    << "Colliding arrays on block 0";

  // Methods agree.
  const vtkIdType hier = RunCount(f);
  f->SetMethodToUniform();
  EXPECT_TRUE(RunCount(f) == hier) << "uniform = hierarchical";
  f->SetMethodToBruteForce();
  EXPECT_TRUE(RunCount(f) == hier) << "brute force = hierarchical";
  f->SetMethodToHierarchical();

  // Pair mask: only 0-1.
  f->SetObjectPairs("0-1");
  const vtkIdType only01 = RunCount(f);
  f->EnableAllPairs();
  f->SetPairEnabled(0, 2, false);
  f->SetPairEnabled(1, 2, false);
  EXPECT_TRUE(RunCount(f) == only01) << "SetPairEnabled equals ObjectPairs 0-1";
  EXPECT_TRUE(only01 < hier) << "masking pairs removes contacts";
  f->EnableAllPairs();

  // Pieces: the union over 3 pieces is the whole. Output 1 comes from piece
  // 0 alone (every piece holds all of each input), with the flags of all
  // pieces' contacts; the other pieces give empty meshes with the arrays.
  f->Update();
  const std::vector<unsigned char> wholeFlags = Flags(f->GetCollidingObjects());
  {
    // The flags from the contacts: each contact's vertex, tet and the tet's
    // four points.
    std::vector<std::vector<unsigned char>> pts(3);
    std::vector<std::vector<unsigned char>> tets(3);
    for (int i = 0; i < 3; ++i)
    {
      pts[i].assign(static_cast<size_t>(grids[i]->GetNumberOfPoints()), 0);
      tets[i].assign(static_cast<size_t>(grids[i]->GetNumberOfCells()), 0);
    }
    vtkPointData* cpd = f->GetOutput()->GetPointData();
    for (vtkIdType k = 0; k < f->GetOutput()->GetNumberOfPoints(); ++k)
    {
      const auto o = static_cast<int>(cpd->GetArray("VertexObject")->GetTuple1(k));
      const auto t = static_cast<int>(cpd->GetArray("TetObject")->GetTuple1(k));
      const auto tet = static_cast<vtkIdType>(cpd->GetArray("TetId")->GetTuple1(k));
      pts[o][static_cast<size_t>(cpd->GetArray("VertexId")->GetTuple1(k))] = 1;
      tets[t][static_cast<size_t>(tet)] = 1;
      vtkIdType npts = 0;
      const vtkIdType* ids = nullptr;
      grids[t]->GetCellPoints(tet, npts, ids);
      for (vtkIdType j = 0; j < npts; ++j)
      {
        pts[t][static_cast<size_t>(ids[j])] = 1;
      }
    }
    std::vector<unsigned char> expected;
    for (int i = 0; i < 3; ++i)
    {
      expected.insert(expected.end(), pts[i].begin(), pts[i].end());
      expected.insert(expected.end(), tets[i].begin(), tets[i].end());
    }
    EXPECT_TRUE(wholeFlags == expected) << "Colliding and CollidingTet are those of the contacts";
  }
  const size_t flagged = static_cast<size_t>(std::count(wholeFlags.begin(), wholeFlags.end(), 1));
  EXPECT_TRUE(flagged > 0 && flagged < wholeFlags.size()) << "some flags set: " << flagged;
  vtkIdType sum = 0;
  for (int piece = 0; piece < 3; ++piece)
  {
    f->UpdatePiece(piece, 3, 0);
    const vtkIdType part = f->GetOutput()->GetNumberOfPoints();
    EXPECT_TRUE(part < hier) << "piece " << piece << " finds part of the contacts: " << part;
    sum += part;
    vtkMultiBlockDataSet* po = f->GetCollidingObjects();
    EXPECT_TRUE(po->GetNumberOfBlocks() == 3) << "piece " << piece << ": three blocks";
    if (piece == 0)
    {
      EXPECT_TRUE(Flags(po) == wholeFlags) << "piece 0's flags are those of the whole";
      continue;
    }
    for (unsigned int i = 0; i < 3; ++i)
    {
      auto* ug = vtkUnstructuredGrid::SafeDownCast(po->GetBlock(i));
      EXPECT_TRUE(ug && ug->GetNumberOfPoints() == 0 && ug->GetNumberOfCells() == 0 &&
        ug->GetPointData()->GetArray("Colliding") && ug->GetCellData()->GetArray("CollidingTet"))
        << "piece " << piece << ", block " << i << ": an empty mesh with the arrays";
    }
  }
  EXPECT_TRUE(sum == hier) << "three pieces sum to the whole: " << sum << " vs " << hier;
  f->UpdatePiece(0, 1, 0);

  // Bad input: a hexahedron among tets.
  auto mixed = ToGrid(a);
  vtkIdType hex[8] = { 0, 1, 5, 4, 16, 17, 21, 20 };
  mixed->InsertNextCell(VTK_HEXAHEDRON, 8, hex);
  vtkNew<vtkHSSCollisionDetection> g;
  vtkNew<vtkTest::ErrorObserver> obs;
  vtkNew<vtkTest::ErrorObserver> execObs;
  g->AddObserver(vtkCommand::ErrorEvent, obs);
  g->AddObserver(vtkCommand::WarningEvent, obs);
  g->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, execObs);
  g->AddInputData(mixed);
  g->AddInputData(gb);
  g->Update();
  EXPECT_TRUE(obs->GetError()) << "non-tetra input raises an error";
  EXPECT_TRUE(obs->GetErrorMessage().find("vtkHexahedron") != std::string::npos &&
    obs->GetErrorMessage().find("1 of") != std::string::npos)
    << "error names the cell type and count: " << obs->GetErrorMessage();
  EXPECT_TRUE(g->GetOutput()->GetNumberOfPoints() == 0) << "no partial output on bad input";
  obs->Clear();
  execObs->Clear();

  // NaN point.
  auto nan = ToGrid(b);
  nan->GetPoints()->SetPoint(3, std::nan(""), 0, 0);
  g->RemoveAllInputs();
  g->AddInputData(ga);
  g->AddInputData(nan);
  g->Update();
  EXPECT_TRUE(obs->GetError() && obs->GetErrorMessage().find("NaN") != std::string::npos)
    << "NaN point raises an error naming it";
  obs->Clear();
  execObs->Clear();

  // Zero-volume tet: a warning, the rest still detected.
  auto flat = ToGrid(a); // the degenerate tet lies where ga's vertices can reach it
  vtkIdType p0 = flat->GetPoints()->InsertNextPoint(0.5, 0.5, 0.5);
  vtkIdType p1 = flat->GetPoints()->InsertNextPoint(0.6, 0.5, 0.5);
  vtkIdType p2 = flat->GetPoints()->InsertNextPoint(0.7, 0.5, 0.5);
  vtkIdType p3 = flat->GetPoints()->InsertNextPoint(0.8, 0.5, 0.5);
  vtkIdType ft[4] = { p0, p1, p2, p3 };
  flat->InsertNextCell(VTK_TETRA, 4, ft);
  g->RemoveAllInputs();
  g->AddInputData(ga);
  g->AddInputData(flat);
  g->Update();
  EXPECT_TRUE(!obs->GetError()) << "zero-volume tet is not an error";
  EXPECT_TRUE(
    obs->GetWarning() && obs->GetWarningMessage().find("1 zero-volume") != std::string::npos)
    << "zero-volume tet warning: " << obs->GetWarningMessage();
  EXPECT_TRUE(g->GetOutput()->GetNumberOfPoints() > 0) << "the rest is still detected";
  obs->Clear();

  // Empty inputs: empty outputs, no error.
  g->RemoveAllInputs();
  g->AddInputData(vtkSmartPointer<vtkUnstructuredGrid>::New());
  g->AddInputData(ga);
  g->Update();
  EXPECT_TRUE(!obs->GetError() && g->GetOutput()->GetNumberOfPoints() == 0) << "empty input";
}
