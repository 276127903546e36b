// hss bench cutting: an incision (the blade plunges 6 mm into the tissue's
// low-x side,
// then drags 30 mm at 20 mm/s, 1 ms physics steps) on the training kidney,
// kidney_fine and a fine block, in split and remove mode: cut length
// against cost, with the volume and quality the cut keeps next to its time.
// Anchor, timed in the same run: building the cutter from scratch on the
// same mesh (what a step would cost if it rebuilt the object). With the
// tissue model, collision detection of a small holder around the blade
// against the cut organ follows each step, told which tets the step changed
// (the kernel patches its clusters), beside a detector that takes every
// changed topology as new (what detection would cost without the edit).
// Each case runs three times (once with --quick); a step's time is its
// smallest of the three, so that the p99 is the steps' and not the machine's.
#include "hssCliUtil.h"
#include "hssCollisionKernel.h"
#include "hssCollisionVTK.h"
#include "hssDataBlocks.h"
#include "hssTetCut.h"
#include "hssTetModel.h"

#include <glm/geometric.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <vtkNew.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtk_jsoncpp.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>

namespace
{
using Clock = std::chrono::steady_clock;

struct Mesh
{
  std::string Name;
  std::vector<double> Points;
  std::vector<std::int64_t> Tets;
  glm::dvec3 Lo{ 1e300 }, Hi{ -1e300 };
};

void Bounds(Mesh& m)
{
  for (size_t i = 0; i < m.Points.size(); i += 3)
  {
    const glm::dvec3 p(m.Points[i], m.Points[i + 1], m.Points[i + 2]);
    m.Lo = glm::min(m.Lo, p);
    m.Hi = glm::max(m.Hi, p);
  }
}

// A cube of side L with n^3 cells of 6 tets (hss data's block generator).
Mesh Block(int n, double L)
{
  Mesh m;
  m.Name = "block" + std::to_string(n);
  hss::data::BlockSpec spec;
  for (int k = 0; k < 3; ++k)
  {
    spec.Vertices[k] = n + 1;
    spec.Size[k] = L;
  }
  std::string error;
  hss::collision::CopyGridTets(hss::data::MakeTetBlock(spec), m.Points, m.Tets, error);
  Bounds(m);
  return m;
}

// A holder around the blade (a box 2 mm thick around its edge, 5 tets):
// the collision partner that keeps the detection near the cut.
void Holder(const hss::cut::Blade& b, std::vector<double>& points, std::vector<std::int64_t>& tets)
{
  const glm::dvec3 lo = glm::min(b.A, b.B) - glm::dvec3(0.001);
  const glm::dvec3 hi = glm::max(b.A, b.B) + glm::dvec3(0.001);
  points.clear();
  for (int c = 0; c < 8; ++c)
  {
    points.insert(points.end(), { c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z });
  }
  // Five tets of a cube (corners by bit: x 1, y 2, z 4), each positive.
  tets = { 0, 1, 2, 4, 1, 3, 2, 7, 1, 4, 7, 5, 2, 7, 4, 6, 1, 2, 4, 7 };
  for (size_t t = 0; t < tets.size(); t += 4)
  {
    auto p = [&](int i) { return glm::make_vec3(&points[3 * tets[t + i]]); };
    if (glm::dot(glm::cross(p(1) - p(0), p(2) - p(0)), p(3) - p(0)) < 0)
    {
      std::swap(tets[t + 2], tets[t + 3]);
    }
  }
}

bool Load(const std::string& dir, const std::string& name, Mesh& m, std::string& error)
{
  vtkNew<vtkXMLUnstructuredGridReader> r;
  const std::string file = dir + "/" + name + ".vtu";
  if (!std::ifstream(file))
  {
    error = "cannot read " + file + " (run hss data --out " + dir + ")";
    return false;
  }
  r->SetFileName(file.c_str());
  r->Update();
  m.Name = name;
  if (!hss::collision::CopyGridTets(r->GetOutput(), m.Points, m.Tets, error))
  {
    error = file + ": " + error;
    return false;
  }
  Bounds(m);
  return true;
}

// The incision on mesh m: a 15 mm blade along z (a quarter of the mesh's
// height at most), centred on the mesh's middle in y and z, plunging from
// 1 mm outside the tissue's low-x side to 6 mm inside, then dragged along y
// (30 mm, or 60 % of the mesh's width).
// Per-step times of one incision (each step's work is the same in every
// round, so a step's smallest time over rounds is its time without the
// machine's interruptions).
struct Series
{
  std::vector<double> Step, Tissue, Model, Detect, DetectNew;
  void KeepSmallest(const Series& o)
  {
    for (auto [a, b] : { std::pair{ &this->Step, &o.Step }, std::pair{ &this->Tissue, &o.Tissue },
           std::pair{ &this->Model, &o.Model }, std::pair{ &this->Detect, &o.Detect },
           std::pair{ &this->DetectNew, &o.DetectNew } })
    {
      for (size_t i = 0; i < a->size() && i < b->size(); ++i)
      {
        (*a)[i] = std::min((*a)[i], (*b)[i]);
      }
    }
  }
};

Json::Value Incision(
  const Mesh& m, hss::cut::Mode mode, bool withModel, double& anchorMs, Series& series)
{
  const auto np = static_cast<std::int64_t>(m.Points.size() / 3);
  const auto nt = static_cast<std::int64_t>(m.Tets.size() / 4);
  hss::cut::TetCutter cutter;
  std::string error;
  const auto b0 = Clock::now();
  cutter.SetMesh(m.Points.data(), nullptr, np, m.Tets.data(), nt, &error);
  anchorMs = std::chrono::duration<double, std::milli>(Clock::now() - b0).count();
  hss::cut::Settings s;
  s.CutMode = mode;
  cutter.SetSettings(s);
  const double v0 = cutter.RestVolume();
  // The tissue model the simulation would update with each step (default
  // Teschner material, room for as many new points as the mesh has).
  hss::deform::TetModel model;
  if (withModel)
  {
    model.AddBody(m.Points.data(), np, m.Tets.data(), nt, hss::deform::Material());
    model.ReserveBodyPoints(0, np);
    model.Finalize(&error);
    model.PrepareEdits(0); // as the simulation does before its physics thread starts
  }
  series = Series();
  std::vector<double>& modelMs = series.Model;
  std::vector<double>& detectMs = series.Detect;
  std::vector<double>& detectNewMs = series.DetectNew;
  std::int64_t derivedMax = 0;
  std::vector<std::int64_t> flat(m.Tets);
  const hss::cut::TetCutter& cc = cutter; // read access keeps the cutter's tet grid
  hss::collision::Detector patched, fresh;
  std::uint64_t topology = 1;
  std::vector<double> organPoints, holderPoints;
  std::vector<std::int64_t> holderTets;
  const glm::dvec3 c = 0.5 * (m.Lo + m.Hi);
  const double half = 0.5 * std::min(0.015, 0.25 * (m.Hi.z - m.Lo.z));
  const double speed = 0.02, dt = 1e-3, plunge = 0.007,
               drag = std::min(0.03, 0.6 * (m.Hi.y - m.Lo.y));
  std::vector<double>& stepMs = series.Step;
  std::vector<double>& tissueMs = series.Tissue;
  Json::Value progress(Json::arrayValue);
  double total = 0, cutLength = 0;
  int scans = 0, inTissue = 0;
  const int plungeSteps = static_cast<int>(plunge / (speed * dt));
  const int dragSteps = static_cast<int>(drag / (speed * dt));
  // Where the blade meets the tissue: the lowest x of the points under it.
  double entry = m.Hi.x;
  for (size_t i = 0; i < m.Points.size(); i += 3)
  {
    if (std::abs(m.Points[i + 1] - (c.y - 0.5 * drag)) < 0.003 &&
      std::abs(m.Points[i + 2] - c.z) < half)
    {
      entry = std::min(entry, m.Points[i]);
    }
  }
  auto blade = [&](int k)
  {
    const double x = entry - 0.001 + speed * dt * std::min(k, plungeSteps);
    const double y = c.y - 0.5 * drag + speed * dt * std::max(0, k - plungeSteps);
    return hss::cut::Blade{ { x, y, c.z - half }, { x, y, c.z + half } };
  };
  for (int k = 0; k < plungeSteps + dragSteps; ++k)
  {
    const hss::cut::StepResult r = cutter.Cut(blade(k), blade(k + 1));
    double editMs = 0;
    if (withModel && (!r.ChangedTets.empty() || !r.NewPoints.empty()))
    {
      const auto e0 = Clock::now();
      hss::deform::TetModel::BodyEdit edit;
      for (std::int64_t p = r.FirstNewPoint; p < cutter.GetNumberOfPoints(); ++p)
      {
        edit.NewRest.push_back(cutter.RestPositions()[p]);
        edit.NewPosition.push_back(cc.CurrentPositions()[p]);
        edit.NewVelocity.emplace_back(0.0);
        edit.NewFixed.push_back(0);
      }
      flat.resize(4 * static_cast<size_t>(cutter.GetNumberOfTets()));
      for (std::int64_t t : r.ChangedTets)
      {
        std::copy(cutter.Tets()[t].begin(), cutter.Tets()[t].end(), flat.begin() + 4 * t);
      }
      edit.Tets = flat.data();
      edit.NumberOfTets = cutter.GetNumberOfTets();
      edit.Changed = r.ChangedTets;
      if (!model.EditBody(0, edit, &error))
      {
        std::cerr << "hss bench cutting: " << error << "\n";
      }
      editMs = std::chrono::duration<double, std::milli>(Clock::now() - e0).count();
      modelMs.push_back(editMs);
    }
    if (withModel)
    {
      const bool changed =
        !r.ChangedTets.empty() || cutter.GetNumberOfTets() != r.NumberOfTetsBefore;
      const std::uint64_t before = topology;
      topology += changed ? 1 : 0;
      organPoints.resize(3 * cc.CurrentPositions().size());
      for (size_t p = 0; p < cc.CurrentPositions().size(); ++p)
      {
        const glm::dvec3& x = cc.CurrentPositions()[p];
        std::copy(&x.x, &x.x + 3, organPoints.begin() + 3 * p);
      }
      Holder(blade(k + 1), holderPoints, holderTets);
      std::vector<hss::collision::Object> objs(2);
      objs[0].Points = organPoints.data();
      objs[0].NumberOfPoints = cutter.GetNumberOfPoints();
      objs[0].Tets = flat.data();
      objs[0].NumberOfTets = cutter.GetNumberOfTets();
      objs[0].Version = static_cast<std::uint64_t>(k + 1);
      objs[0].TopologyVersion = topology;
      objs[1].Points = holderPoints.data();
      objs[1].NumberOfPoints = static_cast<std::int64_t>(holderPoints.size() / 3);
      objs[1].Tets = holderTets.data();
      objs[1].NumberOfTets = static_cast<std::int64_t>(holderTets.size() / 4);
      objs[1].Version = static_cast<std::uint64_t>(k + 1);
      objs[1].TopologyVersion = 1;
      std::vector<hss::collision::Contact> found;
      const auto d0 = Clock::now();
      fresh.Detect(objs, found); // the changed topology taken as new
      const auto d1 = Clock::now();
      if (changed)
      {
        objs[0].ChangedSince = before;
        objs[0].ChangedTets = r.ChangedTets.data();
        objs[0].NumberOfChangedTets = static_cast<std::int64_t>(r.ChangedTets.size());
      }
      const auto d2 = Clock::now();
      patched.Detect(objs, found);
      const auto d3 = Clock::now();
      if (changed && k > 0)
      {
        detectNewMs.push_back(std::chrono::duration<double, std::milli>(d1 - d0).count());
        detectMs.push_back(std::chrono::duration<double, std::milli>(d3 - d2).count());
        derivedMax = std::max(derivedMax, patched.GetStatistics().TopologyTets);
        const auto& ds = patched.GetStatistics();
        if (std::getenv("HSS_BENCH_CUT_DEBUG") && detectMs.back() > 0.3)
        {
          std::cerr << "  step " << k << " detection " << detectMs.back() << " ms: derived "
                    << ds.TopologyTets << " build " << ds.BuildMs << " query " << ds.QueryMs
                    << " narrow " << ds.NarrowMs << " entries " << ds.HashEntries << "\n";
        }
      }
    }
    stepMs.push_back(r.Ms + editMs);
    if (std::getenv("HSS_BENCH_CUT_DEBUG") && r.Ms + editMs > 0.5)
    {
      std::cerr << "  step " << k << " " << r.Ms << " ms, model " << editMs << " ms, changed "
                << r.ChangedTets.size() << " visited " << r.Visited << " scan "
                << r.Scanned << " split " << r.EdgesSplit << " dup " << r.NodesDuplicated
                << " faces " << r.CutFaces << " frag " << r.Fragments << "\n";
    }
    total += r.Ms;
    scans += r.Scanned ? 1 : 0;
    const bool touched = r.EdgesSplit + r.NodesSnapped + r.TetsRemoved > 0 || !r.Scanned;
    if (touched)
    {
      tissueMs.push_back(r.Ms + editMs);
      ++inTissue;
    }
    if (k >= plungeSteps)
    {
      cutLength += speed * dt;
    }
    if (k + 1 == plungeSteps || (k >= plungeSteps && (k - plungeSteps + 1) % 250 == 0))
    {
      Json::Value p;
      p["cut_length_m"] = cutLength;
      p["time_ms"] = total;
      p["tets"] = static_cast<Json::Int64>(cutter.GetNumberOfTets());
      p["volume_rel_error"] = std::abs(cutter.RestVolume() - v0) / v0;
      progress.append(p);
    }
  }
  Json::Value j;
  j["mesh"] = m.Name;
  j["mode"] = hss::cut::ModeName(mode);
  j["tets_before"] = static_cast<Json::Int64>(nt);
  j["tets_after"] = static_cast<Json::Int64>(cutter.GetNumberOfTets());
  j["points_before"] = static_cast<Json::Int64>(np);
  j["points_after"] = static_cast<Json::Int64>(cutter.GetNumberOfPoints());
  j["steps"] = static_cast<Json::Int64>(stepMs.size());
  j["steps_in_tissue"] = inTissue;
  j["scan_steps"] = scans;
  j["cut_length_m"] = cutLength;
  j["cut_step_ms"] = hss::cli::P50P99Max(stepMs);
  j["cut_step_in_tissue_ms"] = hss::cli::P50P99Max(tissueMs);
  j["total_ms"] = total;
  j["volume_before_m3"] = v0;
  j["volume_after_m3"] = cutter.RestVolume();
  j["volume_rel_error"] = std::abs(cutter.RestVolume() - v0) / v0;
  j["min_dihedral_deg"] = cutter.MinDihedralDeg();
  j["pieces"] = cutter.Pieces(nullptr);
  j["progress"] = progress;
  j["rebuild_anchor_ms"] = anchorMs;
  j["with_tissue_model"] = withModel;
  j["model_update_ms"] = hss::cli::P50P99Max(modelMs);
  if (withModel)
  {
    // Over the steps that changed the topology.
    j["detect_after_edit_ms"] = hss::cli::P50P99Max(detectMs);
    j["detect_after_edit_new_topology_ms"] = hss::cli::P50P99Max(detectNewMs);
    j["detect_topology_tets_max"] = static_cast<Json::Int64>(derivedMax);
  }
  return j;
}
} // namespace

int hssCmdBenchCutting(int argc, char** argv)
{
  hss::cli::Args args(argc, argv);
  const std::string data = args.Value("data", "Data");
  const std::string out = args.Value("json");
  const bool quick = args.Flag("quick");
  // Rounds of each case: a step's time is its smallest over the rounds.
  const int rounds = quick ? 1 : 3;
  if (!args.UnknownOption().empty())
  {
    std::cerr << "hss bench cutting: " << args.UnknownOption() << "\n";
    return 2;
  }
  std::vector<Mesh> meshes(2);
  std::string error;
  if (!Load(data, "kidney", meshes[0], error) || !Load(data, "kidney_fine", meshes[1], error))
  {
    std::cerr << "hss bench cutting: " << error << "\n";
    return 1;
  }
  meshes.push_back(Block(quick ? 16 : 28, 0.05));
  Json::Value cases(Json::arrayValue);
  bool met = true;
  Json::Value targets;
  for (const Mesh& m : meshes)
  {
    for (auto mode : { hss::cut::Mode::Split, hss::cut::Mode::Remove })
    {
      double anchor = 0;
      // The kernel alone, then with the tissue model's update (the kidneys).
      const bool kidney = m.Name.rfind("kidney", 0) == 0;
      for (bool withModel : { false, true })
      {
        if (withModel && !kidney)
        {
          continue;
        }
        Series series, more;
        Json::Value c = Incision(m, mode, withModel, anchor, series);
        for (int round = 1; round < rounds; ++round)
        {
          double a = 0;
          Incision(m, mode, withModel, a, more);
          series.KeepSmallest(more);
          anchor = std::min(anchor, a);
        }
        c["rounds"] = rounds;
        c["rebuild_anchor_ms"] = anchor;
        c["cut_step_ms"] = hss::cli::P50P99Max(series.Step);
        c["cut_step_in_tissue_ms"] = hss::cli::P50P99Max(series.Tissue);
        c["model_update_ms"] = hss::cli::P50P99Max(series.Model);
        if (withModel)
        {
          c["detect_after_edit_ms"] = hss::cli::P50P99Max(series.Detect);
          c["detect_after_edit_new_topology_ms"] = hss::cli::P50P99Max(series.DetectNew);
        }
        const double p50 = c["cut_step_in_tissue_ms"]["p50"].asDouble();
        const double p99 = c["cut_step_in_tissue_ms"]["p99"].asDouble();
        c["step_p50_over_rebuild"] = anchor > 0 ? p50 / anchor : 0.0;
        if (kidney && mode == hss::cut::Mode::Split && withModel)
        {
          const bool ok = p50 <= 0.5 && p99 <= 1.0;
          targets[m.Name + "_split_with_model"] = ok ? "met" : "missed";
          met = met && ok;
        }
        std::cerr << m.Name << " " << hss::cut::ModeName(mode) << (withModel ? " +model" : "")
                  << ": step p50 " << p50 << " ms, p99 " << p99 << " ms, rebuild " << anchor
                  << " ms, volume error " << c["volume_rel_error"].asDouble() << ", min dihedral "
                  << c["min_dihedral_deg"].asDouble() << "\n";
        if (withModel)
        {
          std::cerr << "  detection after an edit: p50 "
                    << c["detect_after_edit_ms"]["p50"].asDouble() << " ms, p99 "
                    << c["detect_after_edit_ms"]["p99"].asDouble()
                    << " ms; with the topology taken as new: p50 "
                    << c["detect_after_edit_new_topology_ms"]["p50"].asDouble() << " ms, p99 "
                    << c["detect_after_edit_new_topology_ms"]["p99"].asDouble() << " ms\n";
        }
        cases.append(c);
      }
    }
  }
  Json::Value j;
  j["benchmark"] = "cutting";
  j["targets"] = targets;
  j["targets_met"] = met;
  j["cases"] = cases;
  Json::StreamWriterBuilder w;
  w["indentation"] = "  ";
  const std::string text = Json::writeString(w, j);
  if (out.empty())
  {
    std::cout << text << "\n";
  }
  else
  {
    std::ofstream(out) << text << "\n";
  }
  return 0;
}
