// hss bench response [--data DIR] [--json OUT] [--png DIR] [--quick] [--only SECTION]
// Error against run time of the collision response on the training scene:
// backtracking steps, integrators, deformation and feedback options, the
// force map and smoothing (the paper's Figures 8 and 9), the clinical step,
// the FEM tissue laws' refinement studies against analytic solutions, and
// the step cost against mesh size on one and two threads.
#include "hssCliPlot.h"
#include "hssCliUtil.h"
#include "hssCmdValidate.h"
#include "hssCommands.h"

#include "hssBacktrack.h"
#include "hssCollisionVTK.h"
#include "hssFemValidation.h"
#include "hssForceMap.h"
#include "hssSimulation.h"
#include "hssTetModel.h"

#include "vtkCellType.h"
#include "vtkDataArray.h"
#include "vtkIdList.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkSmartPointer.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGrid.h"
#include "vtkXMLUnstructuredGridReader.h"
#include "vtkXMLUnstructuredGridWriter.h"
#include <vtk_jsoncpp.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <sys/stat.h>
#include <unistd.h>

namespace
{
using glm::dvec3;
using hss::response::Simulation;
using Sets = std::vector<std::pair<std::string, std::string>>;

struct Options
{
  std::string Data, Scene, Png;
  std::string Only; ///< one section (the JSON key), or all
  bool Quick = false;
};

std::string Fmt(double v)
{
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

using hss::cli::Median;

/// JSON number, or null when not finite (JSON has no inf/NaN).
Json::Value Num(double v)
{
  return std::isfinite(v) ? Json::Value(v) : Json::Value();
}

bool MakeSim(Simulation& sim, const Options& o, const Sets& sets, std::string& error)
{
  if (!sim.LoadScene(o.Scene, &error))
    return false;
  sim.Settings().DataDir = o.Data;
  for (const auto& kv : sets)
    if (!sim.Set(kv.first, kv.second, &error))
      return false;
  return sim.Initialize(&error);
}

struct Run
{
  std::vector<double> Time, Cpu, Deform, Feedback, PenAfter, PenBefore, Contacts;
  std::vector<dvec3> Raw, Device;
  bool Finite = true;
};

Run Simulate(Simulation& sim, int steps, double dt)
{
  Run r;
  for (int s = 0; s < steps; ++s)
  {
    r.Finite = sim.Step(dt) && r.Finite;
    const auto& st = sim.GetStatistics();
    double f[3], d[3];
    sim.GetFeedbackForce(f);
    sim.GetDeviceForce(d);
    r.Time.push_back(sim.GetTime());
    r.Cpu.push_back(st.CpuMs);
    r.Deform.push_back(st.DeformMs);
    r.Feedback.push_back(st.FeedbackMs);
    r.PenAfter.push_back(st.PenetrationAfter);
    r.PenBefore.push_back(st.PenetrationBefore);
    r.Contacts.push_back(st.Contacts);
    r.Raw.emplace_back(f[0], f[1], f[2]);
    r.Device.emplace_back(d[0], d[1], d[2]);
  }
  return r;
}

/// Largest change of a force signal per ms, and its energy above fc (N^2 s)
/// with the fraction of its (mean-removed) energy there (plain DFT).
void Continuity(const std::vector<dvec3>& f, double dt, double fc, double& maxRate,
  double& energyAbove, double& fraction)
{
  maxRate = 0;
  for (size_t i = 1; i < f.size(); ++i)
    maxRate = std::max(maxRate, glm::length(f[i] - f[i - 1]) / (dt * 1e3));
  const size_t n = f.size();
  energyAbove = fraction = 0;
  if (n < 4)
    return;
  dvec3 mean(0.0);
  for (const dvec3& v : f)
    mean += v / static_cast<double>(n);
  double total = 0, above = 0;
  for (size_t k = 1; k <= n / 2; ++k)
  {
    const double freq = static_cast<double>(k) / (n * dt);
    double power = 0;
    for (int c = 0; c < 3; ++c)
    {
      double re = 0, im = 0;
      for (size_t i = 0; i < n; ++i)
      {
        const double a = -2 * M_PI * static_cast<double>(k * i % n) / n;
        re += (f[i][c] - mean[c]) * std::cos(a);
        im += (f[i][c] - mean[c]) * std::sin(a);
      }
      power += re * re + im * im;
    }
    // one-sided spectrum: the energy of both the k and n - k bins
    const double e = (k == n - k ? 1.0 : 2.0) * power * dt / n;
    total += e;
    if (freq > fc)
      above += e;
  }
  energyAbove = above;
  fraction = total > 0 ? above / total : 0.0;
}

/// The tool mesh (tets only, finite points: hss::collision::CopyGridTets's
/// checks) as flat coordinates and as points.
bool LoadTool(const std::string& file, std::vector<double>& flat, std::vector<dvec3>& pts,
  std::vector<std::int64_t>& tets, std::string& why)
{
  std::ifstream probe(file);
  if (!probe)
  {
    why = "not found";
    return false;
  }
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName(file.c_str());
  reader->Update();
  if (!hss::collision::CopyGridTets(reader->GetOutput(), flat, tets, why))
    return false;
  pts.clear();
  for (size_t i = 0; i + 2 < flat.size(); i += 3)
    pts.emplace_back(flat[i], flat[i + 1], flat[i + 2]);
  return true;
}

void Png(const Options& o, const hss::cli::Plot& p, const std::string& name, Json::Value& out)
{
  if (o.Png.empty())
    return;
  std::string error;
  const std::string file = o.Png + "/" + name + ".png";
  if (hss::cli::WritePlotPNG(p, file, &error))
    out.append(file);
  else
    std::fprintf(stderr, "hss bench response: %s\n", error.c_str());
}

// ---- 1. backtracking ------------------------------------------------------
Json::Value BenchBacktracking(const Options& o, Json::Value& pngs)
{
  Json::Value rows(Json::arrayValue);
  std::vector<double> flat;
  std::vector<dvec3> pts;
  std::vector<std::int64_t> tets;
  std::string why;
  if (!LoadTool(o.Data + "/tool.vtu", flat, pts, tets, why))
  {
    std::fprintf(
      stderr, "hss bench response: no tool mesh in %s (%s)\n", o.Data.c_str(), why.c_str());
    return rows;
  }
  hss::deform::TetModel m;
  m.AddBody(flat.data(), static_cast<std::int64_t>(pts.size()), tets.data(),
    static_cast<std::int64_t>(tets.size() / 4), hss::deform::Material());
  m.Finalize();
  dvec3 c(0.0);
  for (const dvec3& p : pts)
    c += p / static_cast<double>(pts.size());
  double radius = 0, edge = 0;
  for (const dvec3& p : pts)
    radius = std::max(radius, glm::length(p - c));
  for (size_t t = 0; t < tets.size(); t += 4)
    edge += glm::length(pts[tets[t]] - pts[tets[t + 1]]) / (tets.size() / 4.0);
  hss::response::SurfaceQuery q;
  q.Build(
    pts.data(), tets.data(), static_cast<std::int64_t>(tets.size() / 4), m.BodySurface(0), edge);
  // Segments from outside to inside, their exact surface crossings.
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 0.8);
  std::vector<std::pair<dvec3, dvec3>> segs;
  std::vector<dvec3> exact;
  const int want = o.Quick ? 200 : 1000;
  while (static_cast<int>(segs.size()) < want)
  {
    dvec3 d(g(rng), g(rng), g(rng));
    d /= glm::length(d);
    const dvec3 a = c + 1.5 * radius * d,
                b = c + u(rng) * radius * dvec3(g(rng), g(rng), g(rng)) / 2.0;
    double t;
    std::int64_t tri;
    double bary[3];
    if (!q.Inside(b) || q.Inside(a) || !q.FirstCrossing(a, b, t, tri, bary))
      continue;
    segs.emplace_back(a, b);
    exact.push_back(a + t * (b - a));
  }
  hss::cli::Plot p;
  p.Title = "Backtracking: contact-point error against time";
  p.XLabel = "time per vertex (us)";
  p.YLabel = "error (m)";
  p.LogY = true;
  auto& err = p.Add("mean error", true, true);
  auto& bnd = p.Add("mean bound |motion| 2^-steps", true, true);
  std::printf("\nBacktracking (%d segments on the tool)\n%6s %12s %12s %12s %10s\n", want, "steps",
    "mean err m", "max err m", "mean bound", "us/vertex");
  for (int steps = 1; steps <= 20; ++steps)
  {
    hss::response::BacktrackSettings bs;
    bs.StepAmount = steps;
    double sumE = 0, maxE = 0, sumB = 0;
    bool within = true;
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<hss::response::BacktrackResult> res(segs.size());
    for (size_t i = 0; i < segs.size(); ++i)
      res[i] = hss::response::Backtrack(q, segs[i].first, segs[i].second, bs);
    const double us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() /
      segs.size();
    for (size_t i = 0; i < segs.size(); ++i)
    {
      const double e = glm::length(res[i].Point - exact[i]);
      sumE += e;
      maxE = std::max(maxE, e);
      sumB += res[i].ErrorBound;
      within = within && e <= res[i].ErrorBound * (1 + 1e-9) + 1e-15;
    }
    Json::Value r;
    r["steps"] = steps;
    r["error_mean_m"] = sumE / segs.size();
    r["error_max_m"] = maxE;
    r["bound_mean_m"] = sumB / segs.size();
    r["within_bound"] = within;
    r["us_per_vertex"] = us;
    rows.append(r);
    err.X.push_back(us), err.Y.push_back(sumE / segs.size());
    bnd.X.push_back(us), bnd.Y.push_back(sumB / segs.size());
    std::printf(
      "%6d %12.3e %12.3e %12.3e %10.3f\n", steps, sumE / segs.size(), maxE, sumB / segs.size(), us);
  }
  Png(o, p, "backtracking", pngs);
  return rows;
}

// ---- 2. integrators ---------------------------------------------------------
/// The organs' points of a simulation, one vector.
std::vector<dvec3> OrganPositions(Simulation& s)
{
  std::vector<dvec3> x;
  for (int i = 0; i < s.GetNumberOfOrgans(); ++i)
    for (std::int64_t p = 0; p < s.GetOrganNumberOfPoints(i); ++p)
      x.emplace_back(
        s.GetOrganPoints(i)[3 * p], s.GetOrganPoints(i)[3 * p + 1], s.GetOrganPoints(i)[3 * p + 2]);
  return x;
}

/// `frames` frames of dt, each `sub` simulation steps of dt / sub (detection,
/// response and integration each time); Cpu holds each frame's total.
Run SimulateFrames(Simulation& sim, int frames, double dt, int sub)
{
  Run r;
  for (int f = 0; f < frames; ++f)
  {
    const Run one = Simulate(sim, sub, dt / sub);
    r.Finite = r.Finite && one.Finite;
    double cpu = 0;
    for (double c : one.Cpu)
      cpu += c;
    r.Cpu.push_back(cpu);
    if (!one.Finite)
      break;
  }
  return r;
}

/// RMS and largest distance between two point sets of one simulation.
void Deviation(const std::vector<dvec3>& x, const std::vector<dvec3>& y, double& rms, double& mx)
{
  rms = mx = 0;
  for (size_t i = 0; i < x.size() && i < y.size(); ++i)
  {
    const double d = glm::length(x[i] - y[i]);
    rms += d * d / x.size();
    mx = std::max(mx, d);
  }
  rms = std::sqrt(rms);
}

/// Error against cost of the integrators on the FEM tissue (corotational,
/// the scene's E and nu; the tool at 5 cm/s, quick: 10 cm/s, in contact from
/// ~0.1 s, quick: ~0.05 s): the organs' positions at the end against a
/// converged reference, backward Euler at dtRef with Newton to 1e-8 of its
/// first residual (CG to 1e-8), checked by a second reference at dtRef / 2.
/// The runs: frames of 1 ms and 33 ms, each computed as 1..33 whole
/// simulation steps (detection, response, integration) with backward Euler
/// (Newton to 1e-6) or XPBD (10 iterations), XPBD at 1 ms with growing
/// iterations, Verlet at 1 ms (explicit, for comparison).
Json::Value BenchIntegrators(const Options& o, Json::Value& pngs)
{
  Json::Value out;
  const double end = o.Quick ? 0.099 : 0.198; // multiples of 33 ms
  const double dtRef = o.Quick ? 1.0 / 4000 : 1.0 / 16000;
  const std::string speed = o.Quick ? "0.1" : "0.05";
  const Sets base = { { "tool.speed", speed }, { "tissue.model", "corotational" },
    { "integrator.threads", "1" } };
  const Sets converged = { { "integrator", "implicit" }, { "integrator.newton_iterations", "20" },
    { "integrator.newton_tolerance", "1e-8" }, { "integrator.tolerance", "1e-8" },
    { "integrator.iterations", "200" } };
  std::string error;
  auto runAt = [&](const Sets& extra, double dt, int sub, Run* run, std::vector<dvec3>& x)
  {
    Simulation sim;
    Sets sets = base;
    sets.insert(sets.end(), extra.begin(), extra.end());
    if (!MakeSim(sim, o, sets, error))
    {
      std::fprintf(stderr, "hss bench response: %s\n", error.c_str());
      return false;
    }
    Run r = SimulateFrames(sim, static_cast<int>(std::lround(end / dt)), dt, sub);
    x = OrganPositions(sim);
    if (run)
      *run = std::move(r);
    return true;
  };
  std::vector<dvec3> xr, xh;
  Run refRun;
  const auto t0 = std::chrono::steady_clock::now();
  if (!runAt(converged, dtRef, 1, &refRun, xr) || !runAt(converged, dtRef / 2, 1, nullptr, xh))
    return out;
  const double refSeconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double halvingRms = 0, halvingMax = 0;
  Deviation(xr, xh, halvingRms, halvingMax);
  out["model"] = "corotational";
  out["tool_speed_m_per_s"] = std::stod(speed);
  out["end_time_s"] = end;
  out["reference"]["integrator"] = "implicit";
  out["reference"]["dt_s"] = dtRef;
  out["reference"]["newton_iterations_limit"] = 20;
  out["reference"]["newton_tolerance"] = 1e-8;
  out["reference"]["cg_tolerance"] = 1e-8;
  out["reference"]["cpu_ms_per_step"] = Median(refRun.Cpu);
  out["reference"]["halving_dt_deviation_rms_m"] = halvingRms;
  out["reference"]["halving_dt_deviation_max_m"] = halvingMax;
  out["reference"]["wall_s"] = refSeconds;
  std::printf("\nIntegrators on the corotational FEM tissue: deviation at t = %.3f s from backward "
              "Euler at dt %.3g ms (Newton to 1e-8); halving its dt moves it by %.3e m rms\n"
              "%9s %8s %5s %5s %12s %12s %12s\n",
    end, dtRef * 1e3, halvingRms, "method", "frame ms", "steps", "iter", "rms dev m", "max dev m",
    "cpu ms/frame");
  Json::Value rows(Json::arrayValue);
  hss::cli::Plot p;
  p.Title = "Integrators (corotational FEM): deviation from the converged reference against cost";
  p.XLabel = "CPU ms per frame (median)";
  p.YLabel = "RMS deviation at the end (m)";
  p.LogX = p.LogY = true;
  struct Series
  {
    const char* Method;
    double Dt;                   ///< the frame
    std::vector<int> Substeps;   ///< simulation steps per frame
    std::vector<int> Iterations; ///< XPBD iterations (one per run), else {10} or {1}
  };
  const std::vector<Series> series = o.Quick
    ? std::vector<Series>{ { "implicit", 0.033, { 1, 3 }, { 10 } },
        { "implicit", 0.001, { 1, 2 }, { 10 } }, { "xpbd", 0.033, { 1, 3, 33 }, { 10 } },
        { "xpbd", 0.001, { 1 }, { 1, 10 } }, { "verlet", 0.001, { 1 }, { 1 } } }
    : std::vector<Series>{ { "implicit", 0.033, { 1, 3, 11, 33 }, { 10 } },
        { "implicit", 0.001, { 1, 2, 4 }, { 10 } }, { "xpbd", 0.033, { 1, 3, 11, 33 }, { 10 } },
        { "xpbd", 0.001, { 1, 2, 4 }, { 10 } }, { "xpbd", 0.001, { 1 }, { 1, 2, 5, 20 } },
        { "verlet", 0.001, { 1, 4 }, { 1 } } };
  double smallest = INFINITY;
  for (const Series& se : series)
  {
    const std::string method = se.Method;
    const bool byIterations = se.Iterations.size() > 1;
    auto& line = p.Add(method + ", " + Fmt(se.Dt * 1e3) + " ms frames" +
        (byIterations ? ", 1 step, growing iterations" : ""),
      true, true);
    for (int sub : se.Substeps)
    {
      for (int it : se.Iterations)
      {
        Sets sets = { { "integrator", se.Method } };
        if (method == "implicit")
          sets.insert(sets.end(),
            { { "integrator.newton_iterations", std::to_string(it) },
              { "integrator.newton_tolerance", "1e-6" }, { "integrator.tolerance", "1e-6" },
              { "integrator.iterations", "200" } });
        else if (method == "xpbd")
          sets.push_back({ "integrator.iterations", std::to_string(it) });
        Run r;
        std::vector<dvec3> x;
        if (!runAt(sets, se.Dt, sub, &r, x))
          continue;
        double rms = 0, mx = 0;
        Deviation(x, xr, rms, mx);
        if (!r.Finite)
          rms = mx = INFINITY;
        const double cpu = Median(r.Cpu);
        Json::Value row;
        row["integrator"] = se.Method;
        row["frame_s"] = se.Dt;
        row["dt_s"] = se.Dt / sub;
        row["steps_per_frame"] = sub;
        row["iterations"] = it;
        row["finite"] = r.Finite;
        row["deviation_rms_m"] = Num(rms);
        row["deviation_max_m"] = Num(mx);
        row["cpu_ms_per_step"] = cpu;
        rows.append(row);
        if (r.Finite)
        {
          line.X.push_back(std::max(cpu, 1e-3));
          line.Y.push_back(std::max(rms, 1e-12));
          smallest = std::min(smallest, rms);
        }
        std::printf("%9s %8.1f %5d %5d %12.3e %12.3e %12.3f%s\n", se.Method, se.Dt * 1e3, sub, it,
          rms, mx, cpu, r.Finite ? "" : "  diverged");
      }
    }
  }
  out["runs"] = rows;
  out["smallest_deviation_rms_m"] = Num(smallest);
  out["reference"]["halving_below_smallest"] = halvingRms < smallest;
  std::printf("reference: halving dt moves it %.3e m rms, the smallest deviation reported %.3e m "
              "(%s)\n",
    halvingRms, smallest, halvingRms < smallest ? "below" : "NOT below");
  Png(o, p, "integrators", pngs);
  return out;
}

// ---- 3./4. deformation and feedback options --------------------------------
Json::Value BenchOptions(const Options& o, Json::Value& pngs, Json::Value& feedbackOut)
{
  Json::Value rows(Json::arrayValue);
  const int steps = o.Quick ? 450 : 800;
  const double dt = 0.001;
  std::string error;
  hss::cli::Plot pd;
  pd.Title = "Deformation options: penetration left against cost";
  pd.XLabel = "deformation ms per step (median)";
  pd.YLabel = "largest penetration left (m)";
  pd.LogY = true;
  std::printf("\nDeformation options (%d steps of 1 ms)\n%9s %14s %14s %14s %10s %10s\n", steps,
    "option", "pen. before m", "pen. after max", "pen. after mean", "deform ms", "step ms");
  for (const char* d : { "penalty", "contact", "spring" })
  {
    Simulation sim;
    if (!MakeSim(sim, o, { { "tool.speed", "0.02" }, { "response.deformation", d } }, error))
      continue;
    const Run r = Simulate(sim, steps, dt);
    double before = 0, after = 0, mean = 0;
    int n = 0;
    for (size_t i = 0; i < r.Time.size(); ++i)
      if (r.Contacts[i] > 0)
      {
        before = std::max(before, r.PenBefore[i]);
        after = std::max(after, r.PenAfter[i]);
        mean += r.PenAfter[i];
        ++n;
      }
    mean = n ? mean / n : 0.0;
    Json::Value row;
    row["deformation"] = d;
    row["finite"] = r.Finite;
    row["contact_steps"] = n;
    row["penetration_before_max_m"] = before;
    row["penetration_after_max_m"] = after;
    row["penetration_after_mean_m"] = mean;
    row["deform_ms_median"] = Median(r.Deform);
    row["step_cpu_ms_median"] = Median(r.Cpu);
    rows.append(row);
    auto& s = pd.Add(d, false, true);
    s.X.push_back(Median(r.Deform));
    s.Y.push_back(std::max(after, 1e-12));
    std::printf("%9s %14.3e %14.3e %14.3e %10.3f %10.3f\n", d, before, after, mean,
      Median(r.Deform), Median(r.Cpu));
  }
  Png(o, pd, "deformation", pngs);

  Json::Value frows(Json::arrayValue);
  hss::cli::Plot pf, pc;
  pf.Title = "Feedback options: force on the tool (contact deformation, 1 ms)";
  pf.XLabel = "time (s)";
  pf.YLabel = "|F| raw (N)";
  pf.LegendLeft = true;
  pc.Title = "Feedback options: continuity against cost";
  pc.XLabel = "feedback ms per step (median)";
  pc.YLabel = "largest change (N per ms)";
  pc.LogY = true;
  std::printf("\nFeedback options (raw force, %d steps of 1 ms)\n%11s %10s %14s %14s %9s %11s\n",
    steps, "option", "max |F| N", "max dF N/ms", "E>30Hz N^2 s", "fraction", "feedback ms");
  for (const char* f : { "penalty", "deformable", "spring" })
  {
    Simulation sim;
    if (!MakeSim(sim, o, { { "tool.speed", "0.02" }, { "response.feedback", f } }, error))
      continue;
    const Run r = Simulate(sim, steps, dt);
    double rate, above, frac, fmax = 0, rateDev, aboveDev, fracDev;
    Continuity(r.Raw, dt, 30.0, rate, above, frac);
    Continuity(r.Device, dt, 30.0, rateDev, aboveDev, fracDev);
    auto& s = pf.Add(f);
    for (size_t i = 0; i < r.Time.size(); ++i)
    {
      fmax = std::max(fmax, glm::length(r.Raw[i]));
      s.X.push_back(r.Time[i]);
      s.Y.push_back(glm::length(r.Raw[i]));
    }
    Json::Value row;
    row["feedback"] = f;
    row["finite"] = r.Finite;
    row["force_max_N"] = fmax;
    row["max_change_N_per_ms"] = rate;
    row["energy_above_30Hz_N2s"] = above;
    row["energy_above_30Hz_fraction"] = frac;
    row["device_max_change_N_per_ms"] = rateDev;
    row["device_energy_above_30Hz_fraction"] = fracDev;
    row["feedback_ms_median"] = Median(r.Feedback);
    frows.append(row);
    auto& sc = pc.Add(f, false, true);
    sc.X.push_back(Median(r.Feedback));
    sc.Y.push_back(std::max(rate, 1e-12));
    std::printf(
      "%11s %10.3f %14.4f %14.3e %9.4f %11.4f\n", f, fmax, rate, above, frac, Median(r.Feedback));
  }
  Png(o, pf, "feedback_forces", pngs);
  Png(o, pc, "feedback_continuity", pngs);
  feedbackOut = frows;
  return rows;
}

// ---- 5. Figures 8 and 9 -----------------------------------------------------
Json::Value BenchFigures(const Options& o, Json::Value& pngs)
{
  Json::Value out;
  std::string error;
  // Figure 8: the raw force of the clinical run and the force after the map.
  Simulation sim;
  const int steps = o.Quick ? 450 : 800;
  if (!MakeSim(sim, o, { { "tool.speed", "0.02" } }, error))
    return out;
  const Run r = Simulate(sim, steps, 0.001);
  const hss::response::ForceMapSettings base = sim.Settings().ForceMap;
  hss::cli::Plot p8;
  p8.Title = "Fig. 8: force before and after the arctan map";
  p8.XLabel = "time (s)";
  p8.YLabel = "|F| (N)";
  p8.LegendLeft = true;
  auto& raw = p8.Add("raw");
  Json::Value fig8;
  for (auto mapping : { hss::response::ForceMapping::A3, hss::response::ForceMapping::A3Norm })
  {
    hss::response::ForceMapSettings s = base;
    s.Mapping = mapping;
    auto& series = p8.Add(std::string("mapped ") + hss::response::ForceMappingName(mapping));
    double mx = 0;
    for (size_t i = 0; i < r.Raw.size(); ++i)
    {
      double m[3];
      hss::response::MapForce(s, &r.Raw[i].x, m);
      series.X.push_back(r.Time[i]);
      series.Y.push_back(std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]));
      mx = std::max(mx, series.Y.back());
    }
    fig8[hss::response::ForceMappingName(mapping)]["mapped_max_N"] = mx;
  }
  double rawMax = 0;
  for (size_t i = 0; i < r.Raw.size(); ++i)
  {
    raw.X.push_back(r.Time[i]);
    raw.Y.push_back(glm::length(r.Raw[i]));
    rawMax = std::max(rawMax, raw.Y.back());
  }
  fig8["raw_max_N"] = rawMax;
  fig8["threshold_N"] = base.ForceThreshold;
  out["figure8"] = fig8;
  Png(o, p8, "figure8_force_map", pngs);

  // Figure 9: the simulation at 30 Hz, the device at 1 kHz: held outputs
  // against outputs linearly interpolated by the force smoother.
  Simulation vis;
  if (!MakeSim(vis, o, { { "tool.speed", "0.02" } }, error))
    return out;
  const double dtSim = 0.033;
  const Run rv = Simulate(vis, o.Quick ? 20 : 30, dtSim);
  hss::cli::Plot p9;
  p9.Title = "Fig. 9: device force before and after smoothing (30 Hz to 1 kHz)";
  p9.XLabel = "time (s)";
  p9.YLabel = "|F device| (N)";
  p9.LegendLeft = true;
  Json::Value fig9;
  for (auto mapping : { hss::response::ForceMapping::A3, hss::response::ForceMapping::A3Norm })
  {
    hss::response::ForceMapSettings s = base;
    s.Mapping = mapping;
    const std::string name = hss::response::ForceMappingName(mapping);
    auto& held = p9.Add("held " + name);
    auto& smooth = p9.Add("smoothed " + name);
    hss::response::ForceSmoother sm;
    std::vector<dvec3> h, sv;
    size_t k = 0;
    dvec3 last(0.0);
    const double tEnd = rv.Time.empty() ? 0.0 : rv.Time.back();
    for (int ms = 0; ms <= static_cast<int>(tEnd * 1000); ++ms)
    {
      const double t = ms * 1e-3;
      while (k < rv.Time.size() && rv.Time[k] <= t + 1e-12)
      {
        double m[3];
        hss::response::MapForce(s, &rv.Raw[k].x, m);
        last = dvec3(m[0], m[1], m[2]);
        sm.Push(rv.Time[k], m);
        ++k;
      }
      double o3[3];
      sm.Sample(t, o3);
      h.push_back(last);
      sv.emplace_back(o3[0], o3[1], o3[2]);
      held.X.push_back(t), held.Y.push_back(glm::length(last));
      smooth.X.push_back(t), smooth.Y.push_back(glm::length(sv.back()));
    }
    double rh, ah, fh, rs, as, fs;
    Continuity(h, 0.001, 30.0, rh, ah, fh);
    Continuity(sv, 0.001, 30.0, rs, as, fs);
    fig9[name]["held_max_change_N_per_ms"] = rh;
    fig9[name]["smoothed_max_change_N_per_ms"] = rs;
    fig9[name]["held_energy_above_30Hz_fraction"] = fh;
    fig9[name]["smoothed_energy_above_30Hz_fraction"] = fs;
  }
  out["figure9"] = fig9;
  Png(o, p9, "figure9_smoothing", pngs);
  std::printf("\nFigure 8: raw max %.3f N -> A3 %.3f N, A3Norm %.3f N (threshold %.1f N)\n", rawMax,
    fig8["A3"]["mapped_max_N"].asDouble(), fig8["A3Norm"]["mapped_max_N"].asDouble(),
    base.ForceThreshold);
  std::printf("Figure 9: largest change per ms held %.4f N, smoothed %.4f N (A3Norm)\n",
    fig9["A3Norm"]["held_max_change_N_per_ms"].asDouble(),
    fig9["A3Norm"]["smoothed_max_change_N_per_ms"].asDouble());
  return out;
}

// ---- 6. the clinical step ---------------------------------------------------
Json::Value BenchClinical(const Options& o)
{
  Json::Value out;
  Simulation sim;
  std::string error;
  if (!MakeSim(sim, o, {}, error))
  {
    std::fprintf(stderr, "hss bench response: %s\n", error.c_str());
    return out;
  }
  const int steps = o.Quick ? 800 : 1500;
  std::vector<double> wall, cpu, det, pre, def, fb;
  std::vector<double> contactCpu;
  for (int s = 0; s < steps; ++s)
  {
    sim.Step(0.001);
    const auto& st = sim.GetStatistics();
    wall.push_back(st.TotalMs);
    cpu.push_back(st.CpuMs);
    det.push_back(st.DetectMs);
    pre.push_back(st.PreprocessMs);
    def.push_back(st.DeformMs);
    fb.push_back(st.FeedbackMs);
    if (st.Contacts > 0)
      contactCpu.push_back(st.CpuMs);
  }
  std::vector<double> sorted = cpu;
  std::sort(sorted.begin(), sorted.end());
  out["steps"] = steps;
  out["dt_s"] = 0.001;
  out["step_cpu_ms_median"] = Median(cpu);
  out["step_cpu_ms_p99"] = sorted[(sorted.size() - 1) * 99 / 100];
  out["step_wall_ms_median"] = Median(wall);
  out["step_cpu_ms_median_in_contact"] = Median(contactCpu);
  out["contact_steps"] = static_cast<int>(contactCpu.size());
  out["phase_ms_median"]["detect"] = Median(det);
  out["phase_ms_median"]["preprocess"] = Median(pre);
  out["phase_ms_median"]["deform"] = Median(def);
  out["phase_ms_median"]["feedback"] = Median(fb);
  out["target_ms"] = 1.0;
  std::printf("\nClinical preset, full step on one core (%d steps of 1 ms, %d in contact):\n"
              "  CPU median %.3f ms (in contact %.3f ms), p99 %.3f ms, wall median %.3f ms\n"
              "  phases: detect %.3f, preprocess %.3f, deform %.3f, feedback %.4f ms\n",
    steps, static_cast<int>(contactCpu.size()), Median(cpu), Median(contactCpu),
    sorted[(sorted.size() - 1) * 99 / 100], Median(wall), Median(det), Median(pre), Median(def),
    Median(fb));
  return out;
}
// ---- 8. Step cost against mesh size ----------------------------------------
/// The kidney refined 1:8 (each edge halved, each tet into 8; "Fixed" where
/// both ends are), written as DIR/NAME.vtu. Returns the point count (0: failed).
std::int64_t RefineKidney(
  vtkUnstructuredGrid* in, const std::string& file, vtkSmartPointer<vtkUnstructuredGrid>& out)
{
  const vtkIdType np = in->GetNumberOfPoints();
  vtkDataArray* fixedIn = in->GetPointData()->GetArray("Fixed");
  std::vector<dvec3> x(np);
  for (vtkIdType i = 0; i < np; ++i)
    in->GetPoint(i, &x[i].x);
  std::vector<double> fixed(np, 0.0);
  for (vtkIdType i = 0; fixedIn && i < np; ++i)
    fixed[i] = fixedIn->GetTuple1(i);
  std::map<std::pair<vtkIdType, vtkIdType>, vtkIdType> mid;
  auto middle = [&](vtkIdType a, vtkIdType b)
  {
    const auto key = std::minmax(a, b);
    auto it = mid.find(key);
    if (it != mid.end())
      return it->second;
    const vtkIdType id = static_cast<vtkIdType>(x.size());
    x.push_back(0.5 * (x[a] + x[b]));
    fixed.push_back(fixed[a] != 0 && fixed[b] != 0 ? 1.0 : 0.0);
    mid.emplace(key, id);
    return id;
  };
  std::vector<std::array<vtkIdType, 4>> tets;
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < in->GetNumberOfCells(); ++c)
  {
    if (in->GetCellType(c) != VTK_TETRA)
      continue;
    in->GetCellPoints(c, ids);
    const vtkIdType v0 = ids->GetId(0), v1 = ids->GetId(1), v2 = ids->GetId(2), v3 = ids->GetId(3);
    const vtkIdType m01 = middle(v0, v1), m02 = middle(v0, v2), m03 = middle(v0, v3),
                    m12 = middle(v1, v2), m13 = middle(v1, v3), m23 = middle(v2, v3);
    const std::array<vtkIdType, 4> kids[8] = { { v0, m01, m02, m03 }, { m01, v1, m12, m13 },
      { m02, m12, v2, m23 }, { m03, m13, m23, v3 }, { m01, m02, m03, m13 }, { m01, m02, m12, m13 },
      { m02, m03, m13, m23 }, { m02, m12, m13, m23 } };
    for (std::array<vtkIdType, 4> t : kids)
    {
      const dvec3 a = x[t[1]] - x[t[0]], b = x[t[2]] - x[t[0]], d = x[t[3]] - x[t[0]];
      if (glm::dot(a, glm::cross(b, d)) < 0)
        std::swap(t[1], t[2]);
      tets.push_back(t);
    }
  }
  out = vtkSmartPointer<vtkUnstructuredGrid>::New();
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  for (const dvec3& p : x)
    pts->InsertNextPoint(p.x, p.y, p.z);
  out->SetPoints(pts);
  vtkNew<vtkUnsignedCharArray> f;
  f->SetName("Fixed");
  for (double v : fixed)
    f->InsertNextValue(v != 0 ? 1 : 0);
  out->GetPointData()->AddArray(f);
  out->Allocate(static_cast<vtkIdType>(tets.size()));
  for (const auto& t : tets)
    out->InsertNextCell(VTK_TETRA, 4, t.data());
  vtkNew<vtkXMLUnstructuredGridWriter> w;
  w->SetInputData(out);
  w->SetFileName(file.c_str());
  return w->Write() ? static_cast<std::int64_t>(x.size()) : 0;
}

/// Step cost (wall median and p99, CPU, phases) of the training scene in
/// contact against the kidney's size: kidney, kidney_fine and 1:8
/// refinements of both (about 2k, 7k, 12k, 45k, 88k points), on one and two
/// threads of the XPBD sweep. The tool moves at 5 cm/s and touches at ~0.1 s;
/// only steps in contact count.
Json::Value BenchScaling(const Options& o)
{
  Json::Value out(Json::arrayValue);
  char dirTemplate[] = "/tmp/hss-bench-scaling-XXXXXX";
  if (!::mkdtemp(dirTemplate))
  {
    std::fprintf(stderr, "hss bench response: cannot make a temporary directory\n");
    return out;
  }
  const std::string dir = dirTemplate;
  // (links to the absolute paths: a relative --data would dangle from /tmp)
  std::error_code ec;
  const std::string data = std::filesystem::absolute(o.Data, ec).string();
  for (const char* name : { "tumour", "tool", "kidney", "kidney_fine" })
    ::symlink((data + "/" + name + ".vtu").c_str(), (dir + "/" + name + ".vtu").c_str());
  // Refinements: kidney x8, kidney_fine x8, kidney x64.
  struct Mesh
  {
    std::string Name;
    std::int64_t Points = 0;
  };
  std::vector<Mesh> meshes = { { "kidney" }, { "kidney_fine" } };
  {
    auto read = [&](const std::string& name)
    {
      vtkNew<vtkXMLUnstructuredGridReader> r;
      r->SetFileName((o.Data + "/" + name + ".vtu").c_str());
      r->Update();
      return vtkSmartPointer<vtkUnstructuredGrid>(r->GetOutput());
    };
    vtkSmartPointer<vtkUnstructuredGrid> k8, f8, k64;
    if (RefineKidney(read("kidney"), dir + "/kidney_x8.vtu", k8) > 0)
      meshes.push_back({ "kidney_x8" });
    if (!o.Quick && RefineKidney(read("kidney_fine"), dir + "/kidney_fine_x8.vtu", f8) > 0)
      meshes.push_back({ "kidney_fine_x8" });
    if (!o.Quick && k8 && RefineKidney(k8, dir + "/kidney_x64.vtu", k64) > 0)
      meshes.push_back({ "kidney_x64" });
  }
  const int steps = o.Quick ? 250 : 500;
  std::printf("\nStep cost against mesh size (training scene, tool in contact, 1 ms steps)\n"
              "%15s %7s %7s %8s %8s %8s %8s %8s %8s %9s\n",
    "kidney", "points", "threads", "p50 ms", "p99 ms", "detect", "preproc", "deform", "cpu",
    "us/kpoint");
  for (Mesh& m : meshes)
  {
    for (int threads : { 1, 2 })
    {
      Simulation sim;
      std::string error;
      const Sets sets = { { "data.dir", dir }, { "meshes.organs", m.Name + ",tumour" },
        { "meshes.attach_to", m.Name }, { "tool.speed", "0.05" },
        { "integrator.threads", std::to_string(threads) } };
      Options local = o;
      local.Data = dir;
      if (!MakeSim(sim, local, sets, error))
      {
        std::fprintf(stderr, "hss bench response: %s: %s\n", m.Name.c_str(), error.c_str());
        continue;
      }
      m.Points = sim.GetOrganNumberOfPoints(0);
      std::vector<double> wall, cpu, det, pre, def;
      for (int s = 0; s < steps; ++s)
      {
        const auto t0 = std::chrono::steady_clock::now();
        sim.Step(0.001);
        const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        const auto& st = sim.GetStatistics();
        if (st.Contacts == 0)
          continue;
        wall.push_back(ms);
        cpu.push_back(st.CpuMs);
        det.push_back(st.DetectMs);
        pre.push_back(st.PreprocessMs);
        def.push_back(st.DeformMs);
      }
      std::size_t parallel = 0, serial = 0;
      sim.GetModel().GetXpbdSchedule(parallel, serial);
      Json::Value j;
      j["kidney"] = m.Name;
      j["points"] = static_cast<Json::Int64>(m.Points);
      j["model_points"] = static_cast<Json::Int64>(sim.GetModel().GetNumberOfPoints());
      j["threads"] = threads;
      j["contact_steps"] = static_cast<int>(wall.size());
      j["step_ms_median"] = Median(wall);
      j["step_ms_p99"] = hss::cli::Percentile(wall, 0.99);
      j["step_cpu_ms_median"] = Median(cpu);
      j["phase_ms_median"]["detect"] = Median(det);
      j["phase_ms_median"]["preprocess"] = Median(pre);
      j["phase_ms_median"]["deform"] = Median(def);
      j["xpbd_constraints_parallel"] = static_cast<Json::UInt64>(parallel);
      j["xpbd_constraints_serial"] = static_cast<Json::UInt64>(serial);
      const double perK = m.Points > 0 ? 1000.0 * Median(wall) / (m.Points / 1000.0) : 0.0;
      j["us_per_kpoint"] = perK;
      out.append(j);
      std::printf("%15s %7lld %7d %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f %9.1f\n", m.Name.c_str(),
        static_cast<long long>(m.Points), threads, Median(wall), hss::cli::Percentile(wall, 0.99),
        Median(det), Median(pre), Median(def), Median(cpu), perK);
    }
  }
  for (const char* name :
    { "tumour", "tool", "kidney", "kidney_fine", "kidney_x8", "kidney_fine_x8", "kidney_x64" })
    ::unlink((dir + "/" + name + ".vtu").c_str());
  ::rmdir(dir.c_str());
  return out;
}

// ---- 7. FEM validation against analytic solutions ---------------------------
Json::Value BenchValidation(const Options& o, Json::Value& pngs)
{
  namespace v = hss::deform::validation;
  using hss::deform::MaterialModel;
  Json::Value out(Json::arrayValue);
  const std::vector<int> cubes = o.Quick ? std::vector<int>{ 2, 4 } : std::vector<int>{ 2, 4, 8 };
  const std::vector<int> beams =
    o.Quick ? std::vector<int>{ 1, 2 } : std::vector<int>{ 1, 2, 4, 6, 8, 10, 12 };
  hss::cli::Plot p;
  p.Title = "FEM validation: error against cost";
  p.XLabel = "static solve (ms)";
  p.YLabel = "relative error";
  p.LogX = p.LogY = true;
  std::printf("\nFEM validation (static Newton-CG solves)\n%13s %12s %8s %10s %12s %7s %6s\n",
    "law", "case", "tets", "cost ms", "error rel", "newton", "cg");
  for (MaterialModel law : { MaterialModel::Corotational, MaterialModel::NeoHookean })
  {
    std::vector<v::CaseResult> cases = { v::Uniaxial(law, 3000, 0.45, 0.01, cubes),
      v::Uniaxial(law, 3000, 0.45, -0.01, cubes), v::Cantilever(law, 1e8, 0.3, beams) };
    for (const v::CaseResult& c : cases)
    {
      out.append(hss::cli::ValidationCaseJson(c));
      auto& series =
        p.Add(std::string(hss::deform::MaterialModelName(c.Model)) + " " + c.Case, true, true);
      for (const v::MeshResult& r : c.Meshes)
      {
        series.X.push_back(std::max(r.CostMs, 1e-3));
        series.Y.push_back(std::max(r.ErrorRel, 1e-12));
        std::printf("%13s %12s %8lld %10.1f %12.3e %7d %6d\n",
          hss::deform::MaterialModelName(c.Model), c.Case.c_str(), static_cast<long long>(r.Tets),
          r.CostMs, r.ErrorRel, r.NewtonIterations, r.LinearIterations);
      }
    }
  }
  Png(o, p, "validation", pngs);
  return out;
}
} // namespace

int hssCmdBenchResponse(int argc, char** argv)
{
  hss::cli::Args args(argc, argv);
  Options o;
  o.Quick = args.Flag("quick");
  const std::string jsonOut = args.Value("json");
  o.Png = args.Value("png");
  o.Only = args.Value("only");
  o.Data = args.Value("data");
  const std::string unknown = args.UnknownOption();
  if (!unknown.empty())
  {
    std::fprintf(stderr, "hss bench response: %s\n", unknown.c_str());
    return 2;
  }
  if (o.Data.empty())
  {
    const char* env = std::getenv("HSS_DATA_DIR");
    o.Data = env ? env : "data";
  }
  const char* scene = std::getenv("HSS_SCENE");
  o.Scene = scene ? scene : hss::cli::SourceRoot() + "Data/scenes/training.json";
  if (!o.Png.empty())
    ::mkdir(o.Png.c_str(), 0755);
  {
    Simulation probe;
    std::string error;
    if (!MakeSim(probe, o, {}, error))
    {
      std::fprintf(stderr, "hss bench response: %s\n", error.c_str());
      return 1;
    }
  }
  Json::Value r;
  Json::Value pngs(Json::arrayValue);
  r["quick"] = o.Quick;
  r["scene"] = o.Scene;
  auto want = [&](const char* section) { return o.Only.empty() || o.Only == section; };
  if (!o.Only.empty() && o.Only != "clinical" && o.Only != "backtracking" &&
    o.Only != "integrators" && o.Only != "deformation" && o.Only != "figures" &&
    o.Only != "validation" && o.Only != "scaling")
  {
    std::fprintf(stderr,
      "hss bench response: --only takes clinical, backtracking, integrators, deformation, "
      "figures, validation or scaling, got '%s'\n",
      o.Only.c_str());
    return 2;
  }
  if (want("clinical"))
    r["clinical"] = BenchClinical(o);
  if (want("backtracking"))
    r["backtracking"] = BenchBacktracking(o, pngs);
  if (want("integrators"))
    r["integrators"] = BenchIntegrators(o, pngs);
  if (want("deformation"))
  {
    Json::Value feedback;
    r["deformation"] = BenchOptions(o, pngs, feedback);
    r["feedback"] = feedback;
  }
  if (want("figures"))
    r["figures"] = BenchFigures(o, pngs);
  if (want("validation"))
    r["validation"] = BenchValidation(o, pngs);
  if (want("scaling"))
    r["scaling"] = BenchScaling(o);
  r["png"] = pngs;
  Json::StreamWriterBuilder w;
  w["indentation"] = "  ";
  const std::string text = Json::writeString(w, r);
  if (!jsonOut.empty())
  {
    std::ofstream f(jsonOut);
    if (!f)
    {
      std::fprintf(stderr, "hss bench response: cannot write %s\n", jsonOut.c_str());
      return 1;
    }
    f << text << '\n';
  }
  return 0;
}
