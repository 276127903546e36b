// The pipeline vtkHSSCollisionDetection -> vtkHSSCollisionResponse on the
// meshes of `hss data` (kidney, tumour, sphere tool; HSS_TEST_DATA_DIR is
// the directory the HSSData fixture wrote): a response fed the detection
// filter's contacts moves the organs exactly as one that detects itself,
// and bad contact input is refused with the problem named, leaving the
// simulation as it was.
#include "vtkHSSCollisionDetection.h"
#include "vtkHSSCollisionResponse.h"

#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkExecutive.h"
#include "vtkIdTypeArray.h"
#include "vtkIntArray.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkTestErrorObserver.h"
#include "vtkUnstructuredGrid.h"
#include "vtkXMLUnstructuredGridReader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

namespace
{
std::string DataDir()
{
  const char* d = std::getenv("HSS_TEST_DATA_DIR");
  return d ? d : "";
}

vtkSmartPointer<vtkUnstructuredGrid> Read(const std::string& name)
{
  vtkNew<vtkXMLUnstructuredGridReader> r;
  r->SetFileName((DataDir() + "/" + name + ".vtu").c_str());
  r->Update();
  auto g = vtkSmartPointer<vtkUnstructuredGrid>::New();
  g->DeepCopy(r->GetOutput());
  return g;
}

/// The training scene's meshes and the tool's push direction: from the
/// tool's centroid toward the nearest organ point (the scripted path of
/// hss simulate).
struct Scene
{
  vtkSmartPointer<vtkUnstructuredGrid> Kidney, Tumour, Tool;
  double Dir[3] = { 0, 0, 0 };

  bool Load()
  {
    this->Kidney = Read("kidney");
    this->Tumour = Read("tumour");
    this->Tool = Read("tool");
    if (this->Kidney->GetNumberOfPoints() == 0 || this->Tool->GetNumberOfPoints() == 0)
      return false;
    double c[3] = { 0, 0, 0 }, p[3];
    const vtkIdType nt = this->Tool->GetNumberOfPoints();
    for (vtkIdType i = 0; i < nt; ++i)
    {
      this->Tool->GetPoint(i, p);
      for (int k = 0; k < 3; ++k)
        c[k] += p[k] / nt;
    }
    double best = 1e300;
    for (vtkUnstructuredGrid* g : { this->Kidney.Get(), this->Tumour.Get() })
      for (vtkIdType i = 0; i < g->GetNumberOfPoints(); ++i)
      {
        g->GetPoint(i, p);
        const double d = std::sqrt((p[0] - c[0]) * (p[0] - c[0]) + (p[1] - c[1]) * (p[1] - c[1]) +
          (p[2] - c[2]) * (p[2] - c[2]));
        if (d < best)
        {
          best = d;
          for (int k = 0; k < 3; ++k)
            this->Dir[k] = (p[k] - c[k]) / d;
        }
      }
    return best < 1e300;
  }

  /// The tool moved by `s` metres along the push direction.
  vtkSmartPointer<vtkUnstructuredGrid> ToolAt(double s) const
  {
    auto g = vtkSmartPointer<vtkUnstructuredGrid>::New();
    g->DeepCopy(this->Tool);
    vtkNew<vtkPoints> pts;
    pts->SetDataTypeToDouble();
    pts->SetNumberOfPoints(this->Tool->GetNumberOfPoints());
    for (vtkIdType i = 0; i < this->Tool->GetNumberOfPoints(); ++i)
    {
      double p[3];
      this->Tool->GetPoint(i, p);
      pts->SetPoint(i, p[0] + s * this->Dir[0], p[1] + s * this->Dir[1], p[2] + s * this->Dir[2]);
    }
    g->SetPoints(pts);
    return g;
  }
};

vtkSmartPointer<vtkHSSCollisionResponse> Response(const Scene& s, const char* deformation)
{
  auto f = vtkSmartPointer<vtkHSSCollisionResponse>::New();
  f->AddInputDataObject(0, s.Kidney);
  f->AddInputDataObject(0, s.Tumour);
  f->SetDeformation(deformation);
  f->SetFeedback("spring");
  f->SetTimeStep(0.001);
  f->SetNumberOfSteps(1);
  f->SetForceThreshold(2.0);
  f->SetParameter("integrator.iterations", "1");
  return f;
}

/// The detection filter on the state `response` will step from: its last
/// output's organ blocks (the inputs before its first update), then the tool.
void Detect(vtkHSSCollisionDetection* d, vtkHSSCollisionResponse* response, const Scene& s,
  vtkUnstructuredGrid* tool, bool first)
{
  d->RemoveAllInputConnections(0);
  if (first)
  {
    d->AddInputData(0, s.Kidney);
    d->AddInputData(0, s.Tumour);
  }
  else
  {
    vtkMultiBlockDataSet* out = response->GetOutput();
    for (unsigned int b = 0; b + 1 < out->GetNumberOfBlocks(); ++b)
      d->AddInputData(0, out->GetBlock(b));
  }
  d->AddInputData(0, tool);
}

double MaxPointDifference(vtkMultiBlockDataSet* a, vtkMultiBlockDataSet* b)
{
  double worst = 0;
  if (a->GetNumberOfBlocks() != b->GetNumberOfBlocks())
    return 1e300;
  for (unsigned int i = 0; i < a->GetNumberOfBlocks(); ++i)
  {
    auto* ga = vtkUnstructuredGrid::SafeDownCast(a->GetBlock(i));
    auto* gb = vtkUnstructuredGrid::SafeDownCast(b->GetBlock(i));
    if (!ga || !gb || ga->GetNumberOfPoints() != gb->GetNumberOfPoints())
      return 1e300;
    for (vtkIdType p = 0; p < ga->GetNumberOfPoints(); ++p)
    {
      double x[3], y[3];
      ga->GetPoint(p, x);
      gb->GetPoint(p, y);
      for (int k = 0; k < 3; ++k)
        worst = std::max(worst, std::fabs(x[k] - y[k]));
    }
  }
  return worst;
}

double MaxDisplacement(vtkMultiBlockDataSet* out)
{
  double worst = 0;
  for (unsigned int i = 0; i + 1 < out->GetNumberOfBlocks(); ++i)
  {
    vtkDataArray* d =
      vtkUnstructuredGrid::SafeDownCast(out->GetBlock(i))->GetPointData()->GetArray("Displacement");
    for (vtkIdType p = 0; p < d->GetNumberOfTuples(); ++p)
    {
      double v[3];
      d->GetTuple(p, v);
      worst = std::max(worst, std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
    }
  }
  return worst;
}

constexpr double Speed = 5e-5; // m per 1 ms step: 0.05 m/s
constexpr int Start = 80;      // the first update puts the tool 4 mm along, short of the organ
constexpr int Push = 140;      // then 7 mm more: 11 mm, the training scene's travel
} // namespace

TEST(ResponsePipeline, DetectionContactsGiveTheOwnDetectionsResult)
{
  ASSERT_FALSE(DataDir().empty()) << "HSS_TEST_DATA_DIR not set";
  Scene scene;
  ASSERT_TRUE(scene.Load()) << "cannot read the meshes in " << DataDir();
  for (const char* deformation : { "contact", "spring", "penalty" })
  {
    auto own = Response(scene, deformation);
    auto piped = Response(scene, deformation);
    vtkNew<vtkHSSCollisionDetection> detect;
    detect->SetThreaded(false);
    piped->SetContactsConnection(detect->GetOutputPort(0));
    int touching = 0;
    double worstPoints = 0, worstForce = 0;
    for (int u = 0; u < Push + 30; ++u)
    {
      auto tool = scene.ToolAt(Speed * (Start + std::min(u + 1, Push)));
      own->SetToolData(tool);
      own->Update();
      Detect(detect, piped, scene, tool, u == 0);
      piped->SetToolData(tool);
      piped->Update();
      ASSERT_TRUE(piped->GetUsedExternalContacts()) << deformation << " update " << u;
      ASSERT_FALSE(own->GetUsedExternalContacts());
      worstPoints = std::max(worstPoints, MaxPointDifference(own->GetOutput(), piped->GetOutput()));
      for (int k = 0; k < 3; ++k)
        worstForce = std::max(
          worstForce, std::fabs(own->GetFeedbackForce()[k] - piped->GetFeedbackForce()[k]));
      EXPECT_EQ(own->GetNumberOfContacts(), piped->GetNumberOfContacts())
        << deformation << " update " << u;
      touching += own->GetNumberOfContacts() > 0;
    }
    EXPECT_LE(worstPoints, 1e-12) << deformation << ": the organs differ by " << worstPoints
                                  << " m";
    EXPECT_LE(worstForce, 1e-12) << deformation << ": the feedback differs by " << worstForce
                                 << " N";
    // A real push: contact most of the way, the organ deformed by millimetres.
    EXPECT_GT(touching, 100) << deformation;
    const double disp = MaxDisplacement(piped->GetOutput());
    EXPECT_GT(disp, 1e-3) << deformation;
    EXPECT_LT(disp, 0.05) << deformation;
  }
}

TEST(ResponsePipeline, BadContactsAreRefusedAndNothingMoves)
{
  ASSERT_FALSE(DataDir().empty()) << "HSS_TEST_DATA_DIR not set";
  Scene scene;
  ASSERT_TRUE(scene.Load()) << "cannot read the meshes in " << DataDir();
  auto own = Response(scene, "contact");
  auto piped = Response(scene, "contact");
  vtkNew<vtkHSSCollisionDetection> detect;
  detect->SetThreaded(false);
  vtkNew<vtkTest::ErrorObserver> errors, execErrors;
  piped->AddObserver(vtkCommand::ErrorEvent, errors);
  piped->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, execErrors);
  // Push until the tool is well into the organ.
  int u = 0;
  auto step = [&](int k)
  {
    auto tool = scene.ToolAt(Speed * (Start + std::min(k + 1, Push)));
    own->SetToolData(tool);
    own->Update();
    Detect(detect, piped, scene, tool, k == 0);
    piped->SetContactsConnection(detect->GetOutputPort(0));
    piped->SetToolData(tool);
    piped->Update();
    return tool;
  };
  for (; u < 70; ++u)
    step(u);
  ASSERT_FALSE(errors->GetError()) << errors->GetErrorMessage();
  ASSERT_GT(own->GetNumberOfContacts(), 0);
  ASSERT_LE(MaxPointDifference(own->GetOutput(), piped->GetOutput()), 1e-12);

  // Good contacts for the next state, to be spoilt one way at a time.
  auto tool = scene.ToolAt(Speed * (Start + u + 1));
  Detect(detect, piped, scene, tool, false);
  detect->Update();
  vtkPolyData* good = detect->GetOutput();
  ASSERT_GT(good->GetNumberOfPoints(), 0);
  vtkSmartPointer<vtkMultiBlockDataSet> before = vtkSmartPointer<vtkMultiBlockDataSet>::New();
  before->DeepCopy(piped->GetOutput());
  const double timeBefore = piped->GetSimulationTime();
  piped->SetToolData(tool);
  auto expectRefused = [&](vtkPolyData* bad, int steps, const std::string& message)
  {
    errors->Clear();
    execErrors->Clear();
    piped->SetNumberOfSteps(steps);
    piped->SetContactsData(bad);
    piped->Update();
    ASSERT_TRUE(errors->GetError()) << "no error for: " << message;
    EXPECT_NE(errors->GetErrorMessage().find(message), std::string::npos)
      << "expected '" << message << "' in: " << errors->GetErrorMessage();
    EXPECT_TRUE(execErrors->GetError());
    piped->SetNumberOfSteps(1);
  };
  auto copy = [&]()
  {
    auto pd = vtkSmartPointer<vtkPolyData>::New();
    pd->DeepCopy(good);
    return pd;
  };
  {
    auto pd = copy();
    pd->GetPointData()->RemoveArray("TetId");
    expectRefused(pd, 1, "lack the point array TetId");
  }
  {
    auto pd = copy();
    vtkNew<vtkDoubleArray> b3;
    b3->SetName("Barycentric");
    b3->SetNumberOfComponents(3);
    b3->SetNumberOfTuples(pd->GetNumberOfPoints());
    b3->Fill(1.0 / 3);
    pd->GetPointData()->AddArray(b3);
    expectRefused(pd, 1, "Barycentric has 3 components, expected 4");
  }
  {
    auto pd = copy();
    vtkDataArray* a = pd->GetPointData()->GetArray("VertexId");
    a->SetNumberOfTuples(a->GetNumberOfTuples() - 1);
    expectRefused(pd, 1,
      "VertexId has " + std::to_string(good->GetNumberOfPoints() - 1) + " values for " +
        std::to_string(good->GetNumberOfPoints()) + " contact points");
  }
  {
    auto pd = copy();
    pd->GetPointData()->GetArray("VertexId")->SetComponent(0, 0, 99999);
    expectRefused(pd, 1, "vertex id 99999 out of range");
  }
  {
    auto pd = copy();
    pd->GetPointData()->GetArray("TetObject")->SetComponent(0, 0, 5);
    expectRefused(pd, 1, "tet object 5 out of range 0..2");
  }
  {
    auto pd = copy();
    pd->GetPointData()->GetArray("TetId")->SetComponent(0, 0, -1);
    expectRefused(pd, 1, "tet id -1 out of range");
  }
  {
    // The contacts of the undeformed organs: another state.
    vtkNew<vtkHSSCollisionDetection> rest;
    rest->SetThreaded(false);
    rest->AddInputData(0, scene.Kidney);
    rest->AddInputData(0, scene.Tumour);
    rest->AddInputData(0, tool);
    rest->Update();
    ASSERT_GT(rest->GetOutput()->GetNumberOfPoints(), 0);
    auto pd = vtkSmartPointer<vtkPolyData>::New();
    pd->DeepCopy(rest->GetOutput());
    expectRefused(pd, 1, "(contacts of another state");
  }
  {
    // The objects in another order: the tool first.
    vtkNew<vtkHSSCollisionDetection> swapped;
    swapped->SetThreaded(false);
    swapped->AddInputData(0, tool);
    swapped->AddInputData(0, before->GetBlock(0));
    swapped->AddInputData(0, before->GetBlock(1));
    swapped->Update();
    auto pd = vtkSmartPointer<vtkPolyData>::New();
    pd->DeepCopy(swapped->GetOutput());
    expectRefused(pd, 1, "contacts of another state");
  }
  expectRefused(copy(), 3, "NumberOfSteps must be 1, got 3");

  // Nothing moved and no time passed: the good contacts now give exactly
  // the own detection's next step.
  errors->Clear();
  piped->SetContactsData(copy());
  piped->Update();
  ASSERT_FALSE(errors->GetError()) << errors->GetErrorMessage();
  EXPECT_NEAR(piped->GetSimulationTime(), timeBefore + 0.001, 1e-12);
  own->SetToolData(tool);
  own->Update();
  EXPECT_LE(MaxPointDifference(own->GetOutput(), piped->GetOutput()), 1e-12);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(own->GetFeedbackForce()[k], piped->GetFeedbackForce()[k], 1e-12);
}
