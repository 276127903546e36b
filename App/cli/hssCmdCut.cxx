// hss cut: cuts a tetrahedral mesh along a blade path (hssTetCut.h through
// vtkHSSTissueCut) and reports the mesh before and after.
#include "hssBladePath.h"
#include "hssCliUtil.h"
#include "hssParse.h"
#include "vtkHSSTetQuality.h"
#include "vtkHSSTissueCut.h"

#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridWriter.h>
#include <vtk_jsoncpp.h>

#include <algorithm>
#include <fstream>
#include <iostream>
#include <sstream>
#include <vtksys/SystemTools.hxx>

namespace
{
int Fail(const std::string& msg)
{
  std::cerr << "hss cut: " << msg << "\n";
  return 1;
}

double Field(vtkUnstructuredGrid* g, const char* name)
{
  vtkDataArray* a = g->GetFieldData()->GetArray(name);
  return a && a->GetNumberOfTuples() > 0 ? a->GetTuple1(0) : 0.0;
}

} // namespace

int hssCmdCut(int argc, char** argv)
{
  hss::cli::Args args(argc, argv);
  if (args.Flag("help"))
  {
    std::cout
      << "usage: hss cut MESH.vtu --blade BLADE.csv [--mode split|remove]\n"
         "         [--snap F] [--min-dihedral DEG] [--remove-fragments] [--out OUT.vtu] [--json]\n"
         "  BLADE.csv: header t,x0,y0,z0,x1,y1,z1, the cutting edge's end points (m)\n"
         "  over time (s, increasing); each pair of rows is one cut step.\n";
    return 0;
  }
  const std::string bladeFile = args.Value("blade");
  const std::string mode = args.Value("mode", "split");
  const std::string out = args.Value("out");
  const std::string snap = args.Value("snap", "0.25");
  const std::string minDihedral = args.Value("min-dihedral", "3");
  const bool removeFragments = args.Flag("remove-fragments");
  args.Flag("json"); // the report is always JSON
  if (!args.UnknownOption().empty())
  {
    return Fail(args.UnknownOption());
  }
  if (args.Rest().size() != 1)
  {
    return Fail("give one mesh (.vtu)");
  }
  if (bladeFile.empty())
  {
    return Fail("--blade BLADE.csv is required");
  }
  hss::cut::Mode m;
  if (!hss::cut::ParseMode(mode, m))
  {
    return Fail("unknown --mode '" + mode + "' (split or remove)");
  }
  double snapFraction = 0, minDeg = 0;
  if (!hss::ParseFiniteNumber(snap, snapFraction) || !hss::ParseFiniteNumber(minDihedral, minDeg))
  {
    return Fail("--snap and --min-dihedral take numbers");
  }
  if (!(snapFraction >= 0 && snapFraction <= 0.45) || !(minDeg >= 0 && minDeg <= 30))
  {
    return Fail("--snap must be in [0, 0.45] and --min-dihedral in [0, 30]");
  }
  const std::string& meshFile = args.Rest()[0];
  if (!vtksys::SystemTools::FileExists(meshFile, true))
  {
    return Fail("cannot read '" + meshFile + "'");
  }
  std::ifstream bin(bladeFile);
  if (!bin)
  {
    return Fail("cannot read '" + bladeFile + "'");
  }
  std::stringstream text;
  text << bin.rdbuf();
  std::vector<hss::cut::BladeSample> path;
  std::string error;
  if (!hss::cut::ParseBladeCsv(text.str(), path, &error))
  {
    return Fail(bladeFile + ": " + error);
  }

  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName(meshFile.c_str());
  reader->Update();
  vtkUnstructuredGrid* mesh = reader->GetOutput();
  if (!mesh || mesh->GetNumberOfCells() == 0)
  {
    return Fail("'" + meshFile + "' has no cells");
  }
  vtkNew<vtkPolyData> blade;
  vtkNew<vtkPoints> pts;
  vtkNew<vtkCellArray> lines;
  for (const auto& s : path)
  {
    const vtkIdType a = pts->InsertNextPoint(s.Edge.A.x, s.Edge.A.y, s.Edge.A.z);
    const vtkIdType b = pts->InsertNextPoint(s.Edge.B.x, s.Edge.B.y, s.Edge.B.z);
    const vtkIdType ids[2] = { a, b };
    lines->InsertNextCell(2, ids);
  }
  blade->SetPoints(pts);
  blade->SetLines(lines);

  vtkNew<vtkHSSTissueCut> cut;
  cut->SetInputData(0, mesh);
  cut->SetInputData(1, blade);
  cut->SetMode(m == hss::cut::Mode::Remove ? vtkHSSTissueCut::REMOVE : vtkHSSTissueCut::SPLIT);
  cut->SetSnapFraction(snapFraction);
  cut->SetMinDihedralDeg(minDeg);
  cut->SetRemoveFragments(removeFragments);
  cut->GlobalWarningDisplayOff(); // the refusal is reported below, once
  cut->Update();
  vtkUnstructuredGrid* result = cut->GetOutput();
  if (*cut->GetLastError())
  {
    return Fail(std::string(cut->GetLastError()) + " Nothing written.");
  }
  const hss::meshing::TetQuality q = vtkHSSTetQuality::Evaluate(result);
  if (!out.empty())
  {
    vtkNew<vtkXMLUnstructuredGridWriter> w;
    w->SetFileName(out.c_str());
    w->SetInputData(result);
    if (!w->Write())
    {
      return Fail("cannot write '" + out + "'");
    }
  }
  std::vector<double> steps;
  if (vtkDataArray* a = result->GetFieldData()->GetArray("CutStepMs"))
  {
    for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i)
    {
      steps.push_back(a->GetTuple1(i));
    }
  }
  Json::Value j;
  j["mode"] = hss::cut::ModeName(m);
  j["steps"] = static_cast<Json::UInt64>(steps.size());
  j["tets_before"] = static_cast<Json::Int64>(Field(result, "TetsBefore"));
  j["tets_after"] = static_cast<Json::Int64>(Field(result, "TetsAfter"));
  j["tets_split"] = static_cast<Json::Int64>(Field(result, "TetsSplit"));
  j["tets_removed"] = static_cast<Json::Int64>(Field(result, "TetsRemoved"));
  j["points_before"] = static_cast<Json::Int64>(Field(result, "PointsBefore"));
  j["points_after"] = static_cast<Json::Int64>(Field(result, "PointsAfter"));
  j["volume_before_m3"] = Field(result, "VolumeBefore");
  j["volume_after_m3"] = Field(result, "VolumeAfter");
  j["min_dihedral_deg"] = q.MinDihedralDeg;
  j["degenerate_tets"] = static_cast<Json::Int64>(q.Degenerate);
  j["inverted_tets"] = static_cast<Json::Int64>(q.Inverted);
  j["fragments"] = static_cast<Json::Int64>(Field(result, "Fragments"));
  j["edges_left"] = static_cast<Json::Int64>(Field(result, "EdgesLeft"));
  j["splits_refused"] = static_cast<Json::Int64>(Field(result, "SplitsRefused"));
  j["nodes_snapped"] = static_cast<Json::Int64>(Field(result, "NodesSnapped"));
  j["cut_step_ms"] = hss::cli::P50P99Max(steps);
  j["total_ms"] = Field(result, "TotalMs");
  Json::StreamWriterBuilder w;
  w["indentation"] = "";
  std::cout << Json::writeString(w, j) << "\n";
  return 0;
}
