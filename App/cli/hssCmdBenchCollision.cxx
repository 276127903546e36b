// hss bench collision: the paper's Table 1 scenes (and "mixed", a scene of
// very different tet sizes) with every method, error against run time,
// single- and all-thread, the VTK-native locator way, the tool-against-kidney
// step of the haptic loop, and the speed targets met or missed. `--scenes
// dense` runs the dense scenes of issue 20 (cubes16, cubes24, pile,
// liver_self; a scene named *_self is the self-collision of its objects).
#include "hssCliUtil.h"
#include "hssCollisionKernel.h"
#include "hssCollisionVTK.h"

#include <vtkGenericCell.h>
#include <vtkNew.h>
#include <vtkSMPThreadLocalObject.h>
#include <vtkSMPTools.h>
#include <vtkSmartPointer.h>
#include <vtkStaticCellLocator.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtk_jsoncpp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <set>
#include <tuple>
#include <unistd.h>

namespace
{
using namespace hss::collision;
using Clock = std::chrono::steady_clock;
using Key = std::tuple<int, std::int64_t, int, std::int64_t>;

struct Scene
{
  std::string Name;
  std::vector<std::string> Meshes;
  std::vector<vtkSmartPointer<vtkUnstructuredGrid>> Grids;
  std::vector<GridObject> Data;
  std::vector<Object> Objects;
  std::int64_t Points = 0;
  std::int64_t Tets = 0;
  double Side[3] = { 0, 0, 0 }; // 5th, 50th, 95th percentile of the tets' longest AABB side
  /// A scene named *_self: its objects' vertices against their own tets
  /// (and no other pairs); the locator way has no meaning there (a vertex
  /// is always on its own tets) and is not run.
  bool Self = false;
};

bool IsSelfScene(const std::string& name)
{
  return name.size() > 5 && name.compare(name.size() - 5, 5, "_self") == 0;
}

bool IsDenseScene(const std::string& name)
{
  return name.rfind("cubes", 0) == 0 || name == "pile" || IsSelfScene(name);
}

/// Settings and pair mask of a scene for one detector.
void Configure(const Scene& scene, Detector& d, Settings s)
{
  s.SelfCollision = scene.Self;
  d.SetSettings(s);
  if (scene.Self)
  {
    const int n = static_cast<int>(scene.Objects.size());
    for (int a = 0; a < n; ++a)
    {
      for (int b = a + 1; b < n; ++b)
      {
        d.SetPairEnabled(a, b, false);
      }
    }
  }
}

std::string DefaultDataDir()
{
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0)
  {
    return "Data";
  }
  std::string exe(buf, static_cast<size_t>(n));
  const auto slash = exe.rfind('/');
  return exe.substr(0, slash) + "/../Data";
}

bool LoadScene(const std::string& dir, const Json::Value& manifest, const std::string& name,
  Scene& scene, std::string& error)
{
  scene.Name = name;
  scene.Self = IsSelfScene(name);
  const Json::Value& list = manifest["scenes"][name];
  if (!list.isArray() || list.empty())
  {
    error = "manifest has no scene " + name;
    return false;
  }
  for (const auto& m : list)
  {
    const std::string mesh = m.asString();
    const std::string file = dir + "/" + manifest["meshes"][mesh]["file"].asString();
    vtkNew<vtkXMLUnstructuredGridReader> r;
    r->SetFileName(file.c_str());
    r->Update();
    if (r->GetErrorCode() != 0 || !r->GetOutput() || r->GetOutput()->GetNumberOfCells() == 0)
    {
      error = "cannot read " + file;
      return false;
    }
    scene.Meshes.push_back(mesh);
    scene.Grids.emplace_back(r->GetOutput());
  }
  scene.Data.resize(scene.Grids.size());
  for (size_t i = 0; i < scene.Grids.size(); ++i)
  {
    if (!ExtractGridObject(scene.Grids[i], false, scene.Data[i], error))
    {
      return false;
    }
    scene.Data[i].View.Version = 0; // always re-hash: full steps
    scene.Objects.push_back(scene.Data[i].View);
    scene.Points += scene.Data[i].View.NumberOfPoints;
    scene.Tets += scene.Data[i].View.NumberOfTets;
  }
  // How different the tet sizes are: percentiles of the longest AABB side.
  std::vector<double> sides;
  for (const auto& o : scene.Objects)
  {
    for (std::int64_t t = 0; t < o.NumberOfTets; ++t)
    {
      double lo[3] = { 1e300, 1e300, 1e300 };
      double hi[3] = { -1e300, -1e300, -1e300 };
      for (int v = 0; v < 4; ++v)
      {
        const double* p = o.Points + 3 * o.Tets[4 * t + v];
        for (int k = 0; k < 3; ++k)
        {
          lo[k] = std::min(lo[k], p[k]);
          hi[k] = std::max(hi[k], p[k]);
        }
      }
      sides.push_back(std::max({ hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2] }));
    }
  }
  std::sort(sides.begin(), sides.end());
  const double q[3] = { 0.05, 0.5, 0.95 };
  for (int i = 0; i < 3; ++i)
  {
    scene.Side[i] = sides.empty() ? 0 : sides[static_cast<size_t>(q[i] * double(sides.size() - 1))];
  }
  return true;
}

/// One speed target of the issue, met or missed, in the JSON and on the terminal.
struct Target
{
  std::string What;
  double Value;
  double Limit;
  bool AtMost; // met when Value <= Limit (else when Value >= Limit)
};

Json::Value TargetJson(const Target& t)
{
  Json::Value j;
  j["target"] = t.What;
  j["value"] = t.Value;
  j["limit"] = t.Limit;
  j["relation"] = t.AtMost ? "<=" : ">=";
  j["met"] = t.AtMost ? t.Value <= t.Limit : t.Value >= t.Limit;
  return j;
}

std::vector<Key> Keys(const std::vector<Contact>& c)
{
  std::vector<Key> k;
  k.reserve(c.size());
  for (const auto& x : c)
  {
    k.emplace_back(x.VertexObject, x.VertexId, x.TetObject, x.TetId);
  }
  return k;
}

void MissedExtra(
  const std::vector<Key>& ref, std::vector<Key> got, std::int64_t& missed, std::int64_t& extra)
{
  std::sort(got.begin(), got.end());
  got.erase(std::unique(got.begin(), got.end()), got.end());
  std::vector<Key> d;
  std::set_difference(ref.begin(), ref.end(), got.begin(), got.end(), std::back_inserter(d));
  missed = static_cast<std::int64_t>(d.size());
  d.clear();
  std::set_difference(got.begin(), got.end(), ref.begin(), ref.end(), std::back_inserter(d));
  extra = static_cast<std::int64_t>(d.size());
}

/// Median ms of `fn` over enough repeats to fill about `budgetMs`.
template<typename F>
double MedianMs(F&& fn, int minRepeats, double budgetMs)
{
  std::vector<double> t;
  const auto start = Clock::now();
  for (int i = 0; i < 10000; ++i)
  {
    const auto t0 = Clock::now();
    fn();
    t.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    const double spent = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    if (i + 1 >= minRepeats && spent > budgetMs)
    {
      break;
    }
  }
  return hss::cli::Median(t);
}

/// The VTK-native way: one vtkStaticCellLocator per object rebuilt each step,
/// FindCell for every vertex of the other objects that lies in the object's
/// bounds (pairs whose bounds do not overlap are skipped). FindCell returns
/// at most one cell per vertex.
std::vector<Key> LocatorStep(const Scene& s, bool threaded)
{
  const size_t n = s.Grids.size();
  std::vector<vtkSmartPointer<vtkStaticCellLocator>> locs(n);
  for (size_t i = 0; i < n; ++i)
  {
    locs[i] = vtkSmartPointer<vtkStaticCellLocator>::New();
    locs[i]->SetDataSet(s.Grids[i]);
    locs[i]->BuildLocator();
  }
  std::vector<Key> keys;
  for (size_t a = 0; a < n; ++a)
  {
    for (size_t b = 0; b < n; ++b)
    {
      double ba[6];
      double bb[6];
      s.Grids[a]->GetBounds(ba);
      s.Grids[b]->GetBounds(bb);
      if (a == b || ba[0] > bb[1] || bb[0] > ba[1] || ba[2] > bb[3] || bb[2] > ba[3] ||
        ba[4] > bb[5] || bb[4] > ba[5])
      {
        continue;
      }
      vtkUnstructuredGrid* ga = s.Grids[a];
      const vtkIdType np = ga->GetNumberOfPoints();
      vtkSMPThreadLocalObject<vtkGenericCell> cell;
      vtkSMPThreadLocal<std::vector<Key>> local;
      auto work = [&](vtkIdType begin, vtkIdType end)
      {
        vtkGenericCell* gc = cell.Local();
        auto& out = local.Local();
        double pc[3];
        double w[8];
        for (vtkIdType v = begin; v < end; ++v)
        {
          double x[3];
          ga->GetPoint(v, x);
          if (x[0] < bb[0] || x[0] > bb[1] || x[1] < bb[2] || x[1] > bb[3] || x[2] < bb[4] ||
            x[2] > bb[5])
          {
            continue;
          }
          const vtkIdType c = locs[b]->FindCell(x, 0.0, gc, pc, w);
          if (c >= 0)
          {
            out.emplace_back(static_cast<int>(a), v, static_cast<int>(b), c);
          }
        }
      };
      if (threaded)
      {
        vtkSMPTools::For(0, np, 256, work);
      }
      else
      {
        work(0, np);
      }
      for (auto& l : local)
      {
        keys.insert(keys.end(), l.begin(), l.end());
      }
    }
  }
  return keys;
}

struct Row
{
  std::string Scene;
  std::string Method;
  std::string Setting;
  bool Threaded;
  double Ms;
  std::int64_t Contacts;
  std::int64_t Missed;
  std::int64_t Extra;
};

Json::Value RowJson(const Row& r)
{
  Json::Value j;
  j["scene"] = r.Scene;
  j["method"] = r.Method;
  j["setting"] = r.Setting;
  j["threads"] = r.Threaded ? "all" : "1";
  j["median_ms"] = r.Ms;
  j["contacts"] = static_cast<Json::Int64>(r.Contacts);
  j["missed"] = static_cast<Json::Int64>(r.Missed);
  j["extra"] = static_cast<Json::Int64>(r.Extra);
  return j;
}
} // namespace

int hssCmdBenchCollision(int argc, char** argv)
{
  hss::cli::Args args(argc, argv);
  const std::string dir = args.Value("data", DefaultDataDir());
  const std::string jsonOut = args.Value("json");
  const bool quick = args.Flag("quick");
  const std::string only = args.Value("scenes", "A,B,C,D,mixed");
  if (!args.UnknownOption().empty())
  {
    std::cerr << "hss bench collision: " << args.UnknownOption() << "\n";
    return 2;
  }
  const double budget = quick ? 150.0 : 1500.0;
  const int minRepeats = quick ? 3 : 15;

  Json::Value manifest;
  {
    std::ifstream in(dir + "/manifest.json");
    Json::CharReaderBuilder rb;
    std::string errs;
    if (!in || !Json::parseFromStream(rb, in, &manifest, &errs))
    {
      std::cerr << "hss bench collision: cannot read " << dir
                << "/manifest.json (run `hss data --out " << dir << "` first)\n";
      return 1;
    }
  }

  std::vector<Row> rows;
  Json::Value result;
  result["threads_available"] = vtkSMPTools::GetEstimatedNumberOfThreads();
  result["smp_backend"] = vtkSMPTools::GetBackend();
  Json::Value table1(Json::arrayValue);

  std::vector<std::string> names;
  {
    std::string cur;
    for (char c : only + ",")
    {
      if (c == ',')
      {
        if (cur == "dense") // the group of the dense scenes
        {
          for (const char* d : { "cubes16", "cubes24", "pile", "liver_self" })
          {
            names.emplace_back(d);
          }
        }
        else if (!cur.empty())
        {
          names.push_back(cur);
        }
        cur.clear();
      }
      else
      {
        cur += c;
      }
    }
  }
  // Tool against kidney only, kidney unchanged: the haptic-rate query. One
  // sweep of the tool through the kidney after each scene (and one when no
  // scene ran), so that the sweeps sample the shared machine's load across
  // the whole run; the figure is the median of the sweeps' medians.
  Scene tr;
  int tool = -1;
  int kidney = -1;
  if (manifest["scenes"].isMember("training"))
  {
    std::string error;
    if (LoadScene(dir, manifest, "training", tr, error))
    {
      for (size_t i = 0; i < tr.Meshes.size(); ++i)
      {
        tool = tr.Meshes[i] == "tool" ? static_cast<int>(i) : tool;
        kidney = tr.Meshes[i] == "kidney" ? static_cast<int>(i) : kidney;
      }
    }
  }
  const int toolSteps = quick ? 400 : 4000; // per sweep
  std::vector<double> sweepUs;
  std::int64_t maxContacts = 0;
  std::int64_t rehashKidney = 0; // in the first sweep
  const auto toolSweep = [&]()
  {
    if (tool < 0 || kidney < 0)
    {
      return;
    }
    Detector d;
    Settings cfg;
    cfg.Threaded = false;
    d.SetSettings(cfg);
    const int n = static_cast<int>(tr.Objects.size());
    for (int a = 0; a < n; ++a)
    {
      for (int b = a; b < n; ++b)
      {
        d.SetPairEnabled(a, b, (a == tool && b == kidney) || (a == kidney && b == tool));
      }
    }
    std::vector<Object> objs = tr.Objects;
    for (size_t i = 0; i < objs.size(); ++i)
    {
      objs[i].Version = 1; // unchanged
    }
    // Move the tool through the kidney's bounds along a line.
    std::vector<double> base(tr.Data[static_cast<size_t>(tool)].View.Points,
      tr.Data[static_cast<size_t>(tool)].View.Points +
        3 * objs[static_cast<size_t>(tool)].NumberOfPoints);
    std::vector<double> moved = base;
    objs[static_cast<size_t>(tool)].Points = moved.data();
    double kb[6];
    tr.Grids[static_cast<size_t>(kidney)]->GetBounds(kb);
    double tb[6];
    tr.Grids[static_cast<size_t>(tool)]->GetBounds(tb);
    const double from[3] = { (tb[0] + tb[1]) / 2, (tb[2] + tb[3]) / 2, (tb[4] + tb[5]) / 2 };
    const double to[3] = { (kb[0] + kb[1]) / 2, (kb[2] + kb[3]) / 2, (kb[4] + kb[5]) / 2 };
    std::vector<double> us;
    std::vector<Contact> c;
    std::int64_t rehash = 0;
    for (int step = 0; step < toolSteps; ++step)
    {
      const double f = 1.2 * step / toolSteps; // the tool ends inside the kidney
      for (size_t k = 0; k < moved.size(); ++k)
      {
        moved[k] = base[k] + f * (to[k % 3] - from[k % 3]);
      }
      objs[static_cast<size_t>(tool)].Version = 10 + static_cast<std::uint64_t>(step);
      const auto t1 = Clock::now();
      d.Detect(objs, c);
      us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t1).count());
      maxContacts = std::max<std::int64_t>(maxContacts, static_cast<std::int64_t>(c.size()));
      // The kidney is hashed at step 0 (only where the tool's vertices are, maybe
      // nowhere) and once in full when the tool first reaches beyond that;
      // never again while it does not change.
      rehash += d.GetStatistics().RehashedObjects > 1 ? 1 : 0;
    }
    sweepUs.push_back(hss::cli::Median(us));
    rehashKidney = sweepUs.size() == 1 ? rehash : rehashKidney;
  };

  for (const auto& name : names)
  {
    Scene scene;
    std::string error;
    if (!LoadScene(dir, manifest, name, scene, error))
    {
      std::cerr << "hss bench collision: " << error << "\n";
      return 1;
    }
    Detector det;
    std::vector<Contact> contacts;
    Settings s;
    // The reference.
    s.Algorithm = Method::BruteForce;
    s.Threaded = true;
    Configure(scene, det, s);
    det.Detect(scene.Objects, contacts);
    std::vector<Key> ref = Keys(contacts);
    const auto t0 = Clock::now();
    det.Detect(scene.Objects, contacts);
    const double bruteMs = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    rows.push_back(
      { name, "brute", "reference", true, bruteMs, static_cast<std::int64_t>(ref.size()), 0, 0 });

    // Average edge length: the uniform grid's default cell size.
    s.Algorithm = Method::Uniform;
    Configure(scene, det, s);
    det.Detect(scene.Objects, contacts);
    const double avgEdge = det.GetStatistics().CellSize;

    double hierMs[2] = { 0, 0 };
    double uniformMs[2] = { 0, 0 };
    double bestUniformMs[2] = { 1e300, 1e300 };
    double locatorMs[2] = { 0, 0 };
    double pairMs[2][2] = { { 0, 0 }, { 0, 0 } }; // [threads][hierarchical, best uniform]
    double pairFactor[2] = { 0, 0 };
    int levels = 0; // of the hierarchy, from its timed steps
    for (int th = 0; th < 2; ++th)
    {
      const bool threaded = th == 1;
      // Every hashing configuration of this scene and thread count, timed
      // in rounds, so that they all see the same load of the shared machine
      // and their ratios hold: each round runs each configuration for a
      // batch of steps and times all but the first (which finds its tables
      // out of the cache after the other configurations ran).
      struct Config
      {
        std::string Method, Setting;
        double Factor = 0; // uniform: cell size over the average edge
        std::unique_ptr<Detector> Det;
        std::vector<Object> Objects;
        std::vector<std::vector<std::uint8_t>> Masks;
        std::vector<Contact> Contacts;
        std::vector<double> Ms;
      };
      std::vector<Config> configs;
      const auto add = [&](const Settings& cfg, const std::string& method,
                         const std::string& setting, bool surfaceOnly, double factor)
      {
        Config c;
        c.Method = method;
        c.Setting = setting;
        c.Factor = factor;
        c.Det = std::make_unique<Detector>();
        Configure(scene, *c.Det, cfg);
        c.Objects = scene.Objects;
        if (surfaceOnly)
        {
          for (auto& o : c.Objects)
          {
            c.Masks.push_back(SurfaceVertexMask(o.Tets, o.NumberOfTets, o.NumberOfPoints));
          }
          for (size_t i = 0; i < c.Objects.size(); ++i)
          {
            c.Objects[i].QueryMask = c.Masks[i].data();
          }
        }
        configs.push_back(std::move(c));
      };
      Settings cfg;
      cfg.Threaded = threaded;
      cfg.Algorithm = Method::Hierarchical;
      add(cfg, "hierarchical", "", false, 0);
      add(cfg, "hierarchical", "surface-only", true, 0);
      cfg.Algorithm = Method::Uniform;
      for (double f : { 0.25, 0.5, 1.0, 2.0, 4.0 })
      {
        cfg.CellSize = f * avgEdge;
        char setting[64];
        std::snprintf(setting, sizeof setting, "cell %.2gx avg edge", f);
        add(cfg, "uniform", setting, false, f);
      }
      // Rounds over a set of configurations until they have taken about
      // `budget` ms each (and at least minRepeats rounds).
      const auto timeRounds = [&](const std::vector<Config*>& set)
      {
        const auto start = Clock::now();
        for (int round = 0; round < 10000; ++round)
        {
          constexpr int batch = 5;
          for (Config* c : set)
          {
            for (int k = 0; k < batch; ++k)
            {
              const auto t0 = Clock::now();
              c->Det->Detect(c->Objects, c->Contacts);
              const double ms =
                std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
              if (k > 0)
              {
                c->Ms.push_back(ms);
              }
            }
          }
          const double spent =
            std::chrono::duration<double, std::milli>(Clock::now() - start).count();
          if (round + 1 >= minRepeats && spent > budget * static_cast<double>(set.size()))
          {
            break;
          }
        }
      };
      std::vector<Config*> all(configs.size());
      std::transform(configs.begin(), configs.end(), all.begin(), [](Config& c) { return &c; });
      timeRounds(all);
      Config* hier = nullptr; // the exact hierarchy, and the fastest uniform size
      Config* best = nullptr;
      for (auto& c : configs)
      {
        const double ms = hss::cli::Median(c.Ms);
        Row r{ name, c.Method, c.Setting, threaded, ms,
          static_cast<std::int64_t>(c.Contacts.size()), 0, 0 };
        MissedExtra(ref, Keys(c.Contacts), r.Missed, r.Extra);
        rows.push_back(r);
        if (c.Method == "hierarchical" && c.Setting.empty())
        {
          hierMs[th] = ms;
          levels = c.Det->GetStatistics().Levels;
          hier = &c;
        }
        if (c.Method == "uniform")
        {
          best = ms < bestUniformMs[th] ? &c : best;
          bestUniformMs[th] = std::min(bestUniformMs[th], ms);
          uniformMs[th] = c.Factor == 1.0 ? ms : uniformMs[th];
        }
      }
      // The hierarchy against the best uniform size of the sweep, the two
      // alone in their rounds: in the sweep's rounds six other
      // configurations' tables pass through the caches between their
      // batches, as they never do in a simulation that runs one method.
      hier->Ms.clear();
      best->Ms.clear();
      timeRounds({ hier, best });
      pairMs[th][0] = hss::cli::Median(hier->Ms);
      pairMs[th][1] = hss::cli::Median(best->Ms);
      pairFactor[th] = best->Factor;
      if (scene.Self)
      {
        continue;
      }
      std::vector<Key> lk;
      locatorMs[th] = MedianMs([&] { lk = LocatorStep(scene, threaded); }, quick ? 2 : 5, budget);
      Row r{ name, "vtkStaticCellLocator", "FindCell per vertex", threaded, locatorMs[th],
        static_cast<std::int64_t>(lk.size()), 0, 0 };
      MissedExtra(ref, lk, r.Missed, r.Extra);
      rows.push_back(r);
    }
    Json::Value t;
    t["scene"] = name;
    t["objects"] = static_cast<Json::UInt64>(scene.Objects.size());
    t["tets"] = static_cast<Json::Int64>(scene.Tets);
    t["vertices"] = static_cast<Json::Int64>(scene.Points);
    t["contacts"] = static_cast<Json::UInt64>(ref.size());
    t["average_edge_m"] = avgEdge;
    Json::Value side(Json::arrayValue);
    for (double x : scene.Side)
    {
      side.append(x);
    }
    t["tet_side_p5_p50_p95_m"] = side;
    t["hierarchy_levels"] = levels;
    t["self_collision"] = scene.Self;
    for (int th = 0; th < 2; ++th)
    {
      Json::Value x;
      x["hierarchical_ms"] = hierMs[th];
      x["uniform_ms"] = uniformMs[th];
      x["best_uniform_ms"] = bestUniformMs[th];
      x["locator_ms"] = locatorMs[th];
      x["gain_P"] = uniformMs[th] > 0 ? (uniformMs[th] - hierMs[th]) / uniformMs[th] : 0.0;
      x["hierarchical_over_best_uniform_in_sweep"] = hierMs[th] / bestUniformMs[th];
      x["head_to_head_hierarchical_ms"] = pairMs[th][0];
      x["head_to_head_best_uniform_ms"] = pairMs[th][1];
      x["head_to_head_best_uniform_factor"] = pairFactor[th];
      x["hierarchical_over_best_uniform"] = pairMs[th][0] / pairMs[th][1];
      if (!scene.Self)
      {
        x["locator_over_hierarchical"] = locatorMs[th] / hierMs[th];
      }
      t[th ? "all_threads" : "single_thread"] = x;
    }
    table1.append(t);
    toolSweep();
  }
  result["table1"] = table1;
  if (names.empty())
  {
    toolSweep();
  }
  if (!sweepUs.empty())
  {
    Json::Value h;
    h["steps"] = toolSteps;
    h["sweeps"] = static_cast<Json::UInt64>(sweepUs.size());
    Json::Value each(Json::arrayValue);
    for (double us : sweepUs)
    {
      each.append(us);
    }
    h["sweep_median_us"] = each;
    h["median_us"] = hss::cli::Median(sweepUs);
    h["max_contacts"] = static_cast<Json::Int64>(maxContacts);
    h["kidney_hash_builds"] = static_cast<Json::Int64>(rehashKidney);
    h["threads"] = "1";
    result["tool_vs_kidney"] = h;
  }

  Json::Value jr(Json::arrayValue);
  for (const auto& r : rows)
  {
    jr.append(RowJson(r));
  }
  result["runs"] = jr;

  // The speed targets, from this run's medians (a shared machine:
  // read a miss by a few per cent as noise, a ratio as within one run).
  std::vector<Target> targets;
  for (const auto& t : table1)
  {
    const std::string sc = t["scene"].asString();
    for (const char* th : { "single_thread", "all_threads" })
    {
      const Json::Value& x = t[th];
      const std::string thr = th[0] == 's' ? " (1 thread)" : " (all threads)";
      if (sc == "A")
      {
        targets.push_back({ "scene A hierarchical ms" + thr, x["hierarchical_ms"].asDouble(),
          th[0] == 's' ? 3.0 : 1.5, true });
      }
      const auto name = [&](const char* what)
      {
        std::string n = "scene ";
        n.append(sc).append(" ").append(what).append(thr);
        return n;
      };
      if (x.isMember("locator_over_hierarchical"))
      {
        targets.push_back({ name("vtkStaticCellLocator / hierarchical"),
          x["locator_over_hierarchical"].asDouble(), 4.0, false });
      }
      targets.push_back({ name("hierarchical / best uniform, head to head"),
        x["hierarchical_over_best_uniform"].asDouble(), 1.10, true });
      // The dense scenes (issue 20): one-thread times, and two threads
      // against one on each.
      const double dense = sc == "cubes16" ? 3.0 : (sc == "cubes24" ? 10.0 : 0.0);
      if (dense > 0 && th[0] == 's')
      {
        targets.push_back(
          { name("hierarchical ms"), x["hierarchical_ms"].asDouble(), dense, true });
      }
      if (t["self_collision"].asBool() && th[0] == 's')
      {
        targets.push_back({ name("hierarchical ms"), x["hierarchical_ms"].asDouble(), 3.0, true });
      }
      if (IsDenseScene(sc) && th[0] == 'a')
      {
        targets.push_back({ "scene " + sc + " hierarchical, 1 thread / all threads",
          t["single_thread"]["hierarchical_ms"].asDouble() / x["hierarchical_ms"].asDouble(), 1.7,
          false });
      }
      if (sc == "mixed")
      {
        // The scene of very different tet sizes: faster than the default grid.
        targets.push_back({ "scene mixed hierarchical / uniform at its default size" + thr,
          x["hierarchical_ms"].asDouble() / x["uniform_ms"].asDouble(), 1.0, true });
      }
    }
  }
  if (result.isMember("tool_vs_kidney"))
  {
    targets.push_back({ "tool vs unchanged kidney us (1 thread)",
      result["tool_vs_kidney"]["median_us"].asDouble(), 20.0, true });
  }
  std::int64_t inexact = 0;
  for (const auto& r : rows)
  {
    const bool exact =
      r.Method == "hierarchical" ? r.Setting.empty() : r.Method != "vtkStaticCellLocator";
    inexact += exact ? r.Missed + r.Extra : 0;
  }
  targets.push_back({ "exact methods: contacts missed + extra", double(inexact), 0.0, true });
  Json::Value jt(Json::arrayValue);
  for (const auto& t : targets)
  {
    jt.append(TargetJson(t));
  }
  result["targets"] = jt;

  // The terminal table, like the paper's Table 1, then error against time.
  std::printf("\nscene objects   tets  verts contacts | threads  hier ms  unif ms  best-unif  "
              "locator   gain P | head to head: hier  best-unif  ratio (in sweep)\n");
  for (const auto& t : table1)
  {
    for (const char* th : { "single_thread", "all_threads" })
    {
      const Json::Value& x = t[th];
      std::printf("%-5s %7d %6lld %6lld %8lld | %-7s %8.3f %8.3f %10.3f %8.2f %7.1f%% | %18.3f "
                  "%10.3f %6.3f (%.3f)\n",
        t["scene"].asCString(), t["objects"].asInt(), static_cast<long long>(t["tets"].asInt64()),
        static_cast<long long>(t["vertices"].asInt64()),
        static_cast<long long>(t["contacts"].asInt64()), th[0] == 's' ? "1" : "all",
        x["hierarchical_ms"].asDouble(), x["uniform_ms"].asDouble(),
        x["best_uniform_ms"].asDouble(), x["locator_ms"].asDouble(), 100.0 * x["gain_P"].asDouble(),
        x["head_to_head_hierarchical_ms"].asDouble(), x["head_to_head_best_uniform_ms"].asDouble(),
        x["hierarchical_over_best_uniform"].asDouble(),
        x["hierarchical_over_best_uniform_in_sweep"].asDouble());
    }
  }
  std::printf("\nerror against run time (missed / extra against brute force)\n");
  std::printf("%-5s %-22s %-22s %-4s %10s %9s %7s %7s\n", "scene", "method", "setting", "thr",
    "median ms", "contacts", "missed", "extra");
  for (const auto& r : rows)
  {
    std::printf("%-5s %-22s %-22s %-4s %10.3f %9lld %7lld %7lld\n", r.Scene.c_str(),
      r.Method.c_str(), r.Setting.c_str(), r.Threaded ? "all" : "1", r.Ms,
      static_cast<long long>(r.Contacts), static_cast<long long>(r.Missed),
      static_cast<long long>(r.Extra));
  }
  if (result.isMember("tool_vs_kidney"))
  {
    const Json::Value& h = result["tool_vs_kidney"];
    std::printf("\ntool vs kidney (kidney unchanged, 1 thread): median %.2f us per step (median "
                "of %u sweeps, one after each scene:",
      h["median_us"].asDouble(), h["sweeps"].asUInt());
    for (const auto& us : h["sweep_median_us"])
    {
      std::printf(" %.1f", us.asDouble());
    }
    std::printf("), up to %lld contacts\n", static_cast<long long>(h["max_contacts"].asInt64()));
  }
  std::printf("\ntargets\n");
  for (const auto& t : jt)
  {
    std::printf("  %-6s %-62s %9.3f  (target %s %g)\n", t["met"].asBool() ? "met" : "MISSED",
      t["target"].asCString(), t["value"].asDouble(), t["relation"].asCString(),
      t["limit"].asDouble());
  }
  Json::StreamWriterBuilder w;
  w["indentation"] = "  ";
  const std::string text = Json::writeString(w, result);
  if (!jsonOut.empty())
  {
    std::ofstream out(jsonOut);
    out << text << "\n";
    std::printf("\nwrote %s\n", jsonOut.c_str());
  }
  else
  {
    std::cout << text << "\n";
  }
  return 0;
}
