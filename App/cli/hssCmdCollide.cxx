// hss collide: contacts between tetrahedral meshes given as .vtu files.
#include "hssCliUtil.h"
#include "hssCollisionKernel.h"
#include "hssCollisionVTK.h"
#include "hssParse.h"

#include <vtkNew.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtk_jsoncpp.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>

namespace
{
int Fail(const std::string& msg)
{
  std::cerr << "hss collide: " << msg << "\n";
  return 1;
}
} // namespace

int hssCmdCollide(int argc, char** argv)
{
  using namespace hss::collision;
  hss::cli::Args args(argc, argv);
  if (args.Flag("help"))
  {
    std::cout << "usage: hss collide [--method hierarchical|uniform|brute] [--cell-size H]\n"
                 "         [--table-size N] [--self] [--surface-only] [--threads 1|all]\n"
                 "         [--repeat N] [--csv OUT.csv] OBJ0.vtu OBJ1.vtu ...\n";
    return 0;
  }
  Settings s;
  const std::string method = args.Value("method", "hierarchical");
  if (!ParseMethod(method, s.Algorithm))
  {
    return Fail("unknown method '" + method + "' (hierarchical, uniform or brute)");
  }
  long long table = 0;
  if (!hss::ParseFiniteNumber(args.Value("cell-size", "0"), s.CellSize) ||
    !hss::ParseInteger(args.Value("table-size", "0"), table) || table < 0)
  {
    return Fail("--cell-size and --table-size take numbers");
  }
  s.TableSize = static_cast<std::uint64_t>(table);
  s.SelfCollision = args.Flag("self");
  const bool surfaceOnly = args.Flag("surface-only");
  s.Threaded = args.Value("threads", "all") != "1";
  long long repeatValue = 0;
  if (!hss::ParseInteger(args.Value("repeat", "0"), repeatValue) || repeatValue < 0 ||
    repeatValue > 1000000)
  {
    return Fail("--repeat takes a whole number");
  }
  const int repeat = static_cast<int>(repeatValue);
  const std::string csv = args.Value("csv");
  if (!args.UnknownOption().empty())
  {
    return Fail(args.UnknownOption());
  }
  const auto& files = args.Rest();
  if (files.empty())
  {
    return Fail("no input files (give one .vtu per object)");
  }

  std::vector<vtkSmartPointer<vtkUnstructuredGrid>> grids;
  std::vector<GridObject> data(files.size());
  std::vector<Object> objects;
  Json::Int64 totalPoints = 0;
  Json::Int64 totalTets = 0;
  for (size_t i = 0; i < files.size(); ++i)
  {
    std::ifstream probe(files[i]);
    if (!probe)
    {
      return Fail("cannot open " + files[i]);
    }
    vtkNew<vtkXMLUnstructuredGridReader> reader;
    reader->SetFileName(files[i].c_str());
    reader->Update();
    vtkSmartPointer<vtkUnstructuredGrid> g = reader->GetOutput();
    if (!g || reader->GetErrorCode() != 0)
    {
      return Fail("cannot read " + files[i] + " as a VTK XML unstructured grid");
    }
    grids.push_back(g);
    std::string error;
    if (!ExtractGridObject(g, surfaceOnly, data[i], error))
    {
      return Fail(files[i] + " (object " + std::to_string(i) + "): " + error);
    }
    objects.push_back(data[i].View);
    totalPoints += data[i].View.NumberOfPoints;
    totalTets += data[i].View.NumberOfTets;
  }

  Detector det;
  det.SetSettings(s);
  std::vector<Contact> contacts;
  Status st = det.Detect(objects, contacts);
  if (!st.Ok)
  {
    return Fail(st.Message);
  }
  const Statistics first = det.GetStatistics();
  if (first.DegenerateTets > 0)
  {
    std::cerr << "hss collide: warning: skipped " << first.DegenerateTets
              << " zero-volume tetrahedra\n";
  }

  // Timing: full steps, every object re-hashed (version 0 = unknown).
  std::vector<double> times;
  std::vector<double> phases[3]; // build, query, narrow
  if (repeat > 0)
  {
    std::vector<Object> fresh = objects;
    for (auto& o : fresh)
    {
      o.Version = 0;
    }
    std::vector<Contact> again;
    for (int r = 0; r < repeat; ++r)
    {
      const auto t0 = std::chrono::steady_clock::now();
      st = det.Detect(fresh, again);
      times.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      const Statistics& ps = det.GetStatistics();
      phases[0].push_back(ps.BuildMs);
      phases[1].push_back(ps.QueryMs);
      phases[2].push_back(ps.NarrowMs);
      if (!st.Ok || again.size() != contacts.size())
      {
        return Fail("repeated detection disagreed with the first run");
      }
    }
  }

  if (!csv.empty())
  {
    std::ofstream out(csv);
    if (!out)
    {
      return Fail("cannot write " + csv);
    }
    out << "vertex_object,vertex_id,tet_object,tet_id,b0,b1,b2,b3\n";
    char line[256];
    for (const auto& c : contacts)
    {
      std::snprintf(line, sizeof line, "%d,%lld,%d,%lld,%.9g,%.9g,%.9g,%.9g\n", c.VertexObject,
        static_cast<long long>(c.VertexId), c.TetObject, static_cast<long long>(c.TetId),
        c.Barycentric[0], c.Barycentric[1], c.Barycentric[2], c.Barycentric[3]);
      out << line;
    }
  }

  Json::Value j;
  j["method"] = MethodName(s.Algorithm);
  j["objects"] = static_cast<Json::UInt64>(objects.size());
  j["points"] = totalPoints;
  j["tets"] = totalTets;
  j["contacts"] = static_cast<Json::UInt64>(contacts.size());
  j["candidates"] = static_cast<Json::Int64>(first.Candidates);
  j["degenerate_tets"] = static_cast<Json::Int64>(first.DegenerateTets);
  j["levels"] = first.Levels;
  j["hash_entries"] = static_cast<Json::Int64>(first.HashEntries);
  if (s.Algorithm == Method::Uniform)
  {
    j["cell_size"] = first.CellSize;
  }
  j["threads"] = s.Threaded ? "all" : "1";
  j["surface_only"] = surfaceOnly;
  {
    const Statistics& last = det.GetStatistics();
    Json::Value ph;
    ph["build"] = last.BuildMs;
    ph["query"] = last.QueryMs;
    ph["narrow"] = last.NarrowMs;
    j["last_step_phases_ms"] = ph;
  }
  if (repeat > 0)
  {
    j["repeat"] = repeat;
    j["median_ms"] = hss::cli::Median(times);
    Json::Value ph;
    ph["build"] = hss::cli::Median(phases[0]);
    ph["query"] = hss::cli::Median(phases[1]);
    ph["narrow"] = hss::cli::Median(phases[2]);
    j["median_phases_ms"] = ph;
  }
  Json::StreamWriterBuilder w;
  w["indentation"] = "";
  std::cout << Json::writeString(w, j) << "\n";
  return 0;
}
