// hss data --out DIR: makes every mesh of the project and DIR/manifest.json.
#include "hssCliUtil.h"
#include "hssCommands.h"

#include "hssData.h"

#include <vtk_jsoncpp.h>

#include <iostream>
#include <map>

namespace
{
const char* const Help =
  "usage: hss data --out DIR [--image FILE.inr.gz] [--cgal-data TARBALL] [--synthetic-only]\n"
  "                [--force] [--quiet]\n"
  "  Makes every mesh of the project as DIR/<name>.vtu (metres) and writes\n"
  "  DIR/manifest.json; meshes whose settings and file are unchanged are reused.\n"
  "  --image FILE       label image to mesh the organs from (default: liver.inr.gz\n"
  "                     unpacked from libcgal-demo's data.tar.gz into DIR/cache)\n"
  "  --cgal-data FILE   that tarball (default /usr/share/doc/libcgal-dev/data.tar.gz)\n"
  "  --synthetic-only   skip the clinical meshes (kidney, liver, tumour, tool)\n"
  "  --force            ignore the cache and make everything again\n"
  "  --quiet            no progress lines on stderr\n";
}

int hssCmdData(int argc, char** argv)
{
  hss::cli::Args args(argc, argv);
  if (args.Flag("help"))
  {
    std::cout << Help;
    return 0;
  }
  hss::data::Options options;
  options.OutDir = args.Value("out");
  options.LabelImage = args.Value("image");
  options.CGALData = args.Value("cgal-data", options.CGALData);
  options.Clinical = !args.Flag("synthetic-only");
  options.Force = args.Flag("force");
  const bool quiet = args.Flag("quiet");
  options.Log = quiet ? nullptr : &std::cerr;
  if (const std::string bad = args.UnknownOption(); !bad.empty())
  {
    std::cerr << "hss data: " << bad << "\n" << Help;
    return 2;
  }
  if (!args.Rest().empty())
  {
    std::cerr << "hss data: unexpected argument " << args.Rest().front() << "\n" << Help;
    return 2;
  }
  if (options.OutDir.empty())
  {
    std::cerr << "hss data: --out DIR is required\n" << Help;
    return 2;
  }

  const hss::data::Result r = hss::data::Generate(options);
  if (!r.Ok)
  {
    std::cerr << "hss data: error: " << r.Error << "\n";
    return 1;
  }

  // One JSON object: what was made, per scene totals and the manifest's path.
  Json::Value out;
  out["manifest"] = r.ManifestPath;
  out["seconds"] = r.Seconds;
  int made = 0;
  int cached = 0;
  std::map<std::string, const hss::data::MeshResult*> byName;
  for (const auto& m : r.Meshes)
  {
    (m.Cached ? cached : made)++;
    byName[m.Name] = &m;
  }
  out["made"] = made;
  out["reused"] = cached;
  for (const char* name : { "kidney", "kidney_fine", "liver", "tumour", "tool" })
  {
    auto it = byName.find(name);
    if (it != byName.end())
    {
      Json::Value& e = out["meshes"][name];
      e["points"] = static_cast<Json::Int64>(it->second->Points);
      e["tets"] = static_cast<Json::Int64>(it->second->Tets);
      e["min_dihedral_deg"] = it->second->MinDihedralDeg;
      e["max_dihedral_deg"] = it->second->MaxDihedralDeg;
      e["cached"] = it->second->Cached;
    }
  }
  // Scene totals.
  for (const auto& kv : r.Scenes)
  {
    Json::Int64 points = 0;
    Json::Int64 tets = 0;
    int objects = 0;
    for (const auto& n : kv.second)
    {
      auto it = byName.find(n);
      if (it != byName.end())
      {
        points += it->second->Points;
        tets += it->second->Tets;
        ++objects;
      }
    }
    if (objects)
    {
      Json::Value& s = out["scenes"][kv.first];
      s["objects"] = objects;
      s["points"] = points;
      s["tets"] = tets;
    }
  }
  Json::StreamWriterBuilder b;
  b["indentation"] = "  ";
  b["precision"] = 6;
  std::cout << Json::writeString(b, out) << std::endl;
  return 0;
}
