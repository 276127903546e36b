// hss simulate [SCENE.json] --steps N [--dt S] [--set KEY=VALUE ...] [--data DIR] [--out DIR]
// [--script TRAJ.csv]
// --json
// The scene's meshes may be files (a name with '/' or ending in .vtu) and
// its tool.trajectory a CSV the tool follows; --out DIR writes forces.csv,
// tool.csv (t,x,y,z,fx,fy,fz: the tool's translation and the force on it)
// and a .pvd series.
#include "hssCliUtil.h"
#include "hssCommands.h"

#include "hssHapticDevice.h"
#include "hssParse.h"
#include "hssSimulation.h"

#include <vtk_jsoncpp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <sys/stat.h>

namespace
{
void WriteVtu(
  const std::string& file, const double* pts, std::int64_t n, const std::vector<std::int64_t>& tets)
{
  std::ofstream out(file);
  out.precision(9);
  const std::int64_t nt = static_cast<std::int64_t>(tets.size() / 4);
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\">\n"
      << "<UnstructuredGrid><Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << nt << "\">\n"
      << "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::int64_t i = 0; i < 3 * n; ++i)
    out << pts[i] << (i % 3 == 2 ? '\n' : ' ');
  out << "</DataArray></Points>\n<Cells><DataArray type=\"Int64\" Name=\"connectivity\" "
         "format=\"ascii\">\n";
  for (size_t i = 0; i < tets.size(); ++i)
    out << tets[i] << (i % 4 == 3 ? '\n' : ' ');
  out << "</DataArray><DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::int64_t i = 1; i <= nt; ++i)
    out << 4 * i << '\n';
  out << "</DataArray><DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (std::int64_t i = 0; i < nt; ++i)
    out << "10\n";
  out << "</DataArray></Cells></Piece></UnstructuredGrid></VTKFile>\n";
}
} // namespace

int hssCmdSimulate(int argc, char** argv)
{
  hss::cli::Args args(argc, argv);
  const bool json = args.Flag("json");
  const std::string stepsText = args.Value("steps", "100");
  const std::string dtText = args.Value("dt", "0.001");
  const std::string outDir = args.Value("out");
  const std::string dataDir = args.Value("data");
  const auto sets = args.Values("set");
  const std::string scriptFile = args.Value("script");
  const std::string unknown = args.UnknownOption();
  if (!unknown.empty())
  {
    std::fprintf(stderr, "hss simulate: %s\n", unknown.c_str());
    return 2;
  }
  long long stepsParsed = 0;
  const bool stepsOk = hss::ParseInteger(stepsText, stepsParsed) && stepsParsed >= 0;
  const long steps = static_cast<long>(stepsParsed);
  if (!stepsOk)
  {
    std::fprintf(
      stderr, "hss simulate: --steps must be an integer >= 0, got '%s'\n", stepsText.c_str());
    return 2;
  }
  double dt = 0;
  if (!hss::ParseFiniteNumber(dtText, dt) || !(dt > 0))
  {
    std::fprintf(stderr, "hss simulate: --dt must be a number > 0, got '%s'\n", dtText.c_str());
    return 2;
  }
  std::string scene = args.Rest().empty() ? "" : args.Rest()[0];
  if (scene.empty())
  {
    const char* env = std::getenv("HSS_SCENE");
    scene = env ? env : hss::cli::SourceRoot() + "Data/scenes/training.json";
  }
  hss::response::Simulation sim;
  std::string error;
  if (!sim.LoadScene(scene, &error))
  {
    std::fprintf(stderr, "hss simulate: %s\n", error.c_str());
    return 1;
  }
  if (!dataDir.empty())
    sim.Settings().DataDir = dataDir;
  else if (sim.Settings().DataDir.empty())
  {
    const char* env = std::getenv("HSS_DATA_DIR");
    sim.Settings().DataDir = env ? env : "data";
  }
  for (const std::string& kv : sets)
  {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || !sim.Set(kv.substr(0, eq), kv.substr(eq + 1), &error))
    {
      std::fprintf(stderr, "hss simulate: %s\n",
        eq == std::string::npos ? ("--set expects KEY=VALUE, got '" + kv + "'").c_str()
                                : error.c_str());
      return 2;
    }
  }
  // --script, or the scene's tool.trajectory: the tool follows offsets (t,
  // x, y, z in s and m) from its start, the translation of its mesh as given
  // (hss-app --script drives it the same way, e.g. Data/scenes/incision-demo.csv).
  hss::haptic::Trajectory script;
  const std::string& trajectory = sim.Settings().ToolTrajectory;
  if (!scriptFile.empty() || !trajectory.empty())
  {
    const bool option = !scriptFile.empty();
    const std::string& file = option ? scriptFile : trajectory;
    if (!script.Load(file, error))
    {
      std::fprintf(stderr, "hss simulate: %s '%s': %s\n", option ? "script" : "tool.trajectory",
        file.c_str(), error.c_str());
      return 2;
    }
    sim.Set("tool.scripted", "false", &error);
  }
  if (!sim.Initialize(&error))
  {
    std::fprintf(stderr, "hss simulate: %s\n", error.c_str());
    return 1;
  }
  double toolStart[3] = { 0, 0, 0 };
  sim.GetToolPosition(toolStart);
  std::ofstream csv, toolCsv;
  std::ostringstream pvd;
  if (!outDir.empty())
  {
    ::mkdir(outDir.c_str(), 0755);
    csv.open(outDir + "/forces.csv");
    toolCsv.open(outDir + "/tool.csv");
    if (!csv || !toolCsv)
    {
      std::fprintf(stderr, "hss simulate: cannot write %s/%s\n", outDir.c_str(),
        csv ? "tool.csv" : "forces.csv");
      return 1;
    }
    // The tool's translation from its mesh as given and the force the
    // tissue puts on it (the raw feedback force), one row per step.
    toolCsv.precision(17);
    toolCsv << "t,x,y,z,fx,fy,fz\n";
    csv
      << "time_s,tool_x,tool_y,tool_z,feedback_x,feedback_y,feedback_z,device_x,device_y,device_z,"
         "contacts,penetration_m,energy_J,work_J,energy_nominal_J,newton_iterations,cg_iterations,"
         "residual_rel\n";
    pvd << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  }
  const int frames = 20; // frames written to the .pvd
  const long every = std::max(1L, steps / frames);
  std::vector<double> ms, cpu, detect, preprocess, deform, feedback;
  // Backward Euler's solve per step (TetModel::GetLastSolve: the last sub-step).
  std::vector<double> cgIterations;
  int newtonMax = 0, converged = 0, evaluated = 0;
  double newtonSum = 0, residualMax = 0;
  bool finite = sim.IsFinite();
  int iterMax = 0, contactsMax = 0;
  double contactResidualMax = 0;
  int contactUnconverged = 0;
  double maxPen = 0, emax = sim.GetEnergy(), fmax = 0, dmax = 0, maxDisp = 0;
  double nominalMax = sim.GetNominalEnergy();
  long divergedAt = -1; // the first step that diverged
  std::string divergence;
  const double e0 = sim.GetEnergy();
  // Cutting (cut.enabled): the steps that changed a mesh, their cost, the
  // largest resistance, and each cut organ's size before and after.
  std::vector<double> cutMs;
  double cutForceMax = 0;
  std::vector<std::pair<std::int64_t, std::int64_t>> cutBefore;
  for (int o = 0; o < sim.GetNumberOfOrgans(); ++o)
  {
    cutBefore.emplace_back(
      sim.GetOrganNumberOfPoints(o), static_cast<std::int64_t>(sim.GetOrganTets(o).size() / 4));
  }
  for (long s = 0; s < steps; ++s)
  {
    if (!script.Rows().empty())
    {
      double p[3], v[3];
      script.Evaluate((s + 1) * dt, p, v);
      const double target[3] = { toolStart[0] + p[0], toolStart[1] + p[1], toolStart[2] + p[2] };
      sim.SetToolTarget(target);
    }
    const auto t0 = std::chrono::steady_clock::now();
    // A diverged model is contained (state of the step before, zero force)
    // and stops; `finite` is about what the simulation hands out.
    sim.Step(dt);
    if (divergedAt < 0 && sim.HasDiverged())
    {
      divergedAt = s;
      divergence = sim.GetLastError(); // later steps only say "diverged earlier"
      std::fprintf(stderr, "hss simulate: step %ld: %s\n", s, divergence.c_str());
    }
    ms.push_back(
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    finite = finite && sim.IsFinite();
    const auto& stats = sim.GetStatistics();
    cpu.push_back(stats.CpuMs);
    detect.push_back(stats.DetectMs);
    preprocess.push_back(stats.PreprocessMs);
    deform.push_back(stats.DeformMs);
    feedback.push_back(stats.FeedbackMs);
    if (stats.CutTetsChanged > 0)
    {
      cutMs.push_back(stats.CutMs);
    }
    cutForceMax = std::max(cutForceMax, stats.CutForce);
    double f[3], d[3], p[3];
    sim.GetFeedbackForce(f);
    sim.GetDeviceForce(d);
    sim.GetToolPosition(p);
    maxPen = std::max(maxPen, stats.PenetrationAfter);
    iterMax = std::max(iterMax, stats.ContactIterations);
    contactResidualMax = std::max(contactResidualMax, stats.ContactResidual);
    contactUnconverged += stats.ContactUnconverged;
    contactsMax = std::max(contactsMax, stats.Contacts);
    const double energy = sim.GetEnergy(), nominal = sim.GetNominalEnergy();
    emax = std::max(emax, energy);
    nominalMax = std::max(nominalMax, nominal);
    fmax = std::max(fmax, std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]));
    dmax = std::max(dmax, std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]));
    maxDisp = std::max(maxDisp, sim.GetMaxDisplacement());
    const hss::deform::SolveReport& solve = sim.GetModel().GetLastSolve();
    const double residualRel = solve.Residual >= 0 && solve.InitialResidual > 0
      ? solve.Residual / solve.InitialResidual
      : -1.0;
    newtonMax = std::max(newtonMax, solve.NewtonIterations);
    newtonSum += solve.NewtonIterations;
    cgIterations.push_back(solve.LinearIterations);
    if (residualRel >= 0)
    {
      ++evaluated;
      converged += solve.Converged ? 1 : 0;
      residualMax = std::max(residualMax, residualRel);
    }
    if (toolCsv)
    {
      toolCsv << sim.GetTime() << ',' << p[0] - toolStart[0] << ',' << p[1] - toolStart[1] << ','
              << p[2] - toolStart[2] << ',' << f[0] << ',' << f[1] << ',' << f[2] << '\n';
    }
    if (csv)
    {
      csv << sim.GetTime() << ',' << p[0] << ',' << p[1] << ',' << p[2] << ',' << f[0] << ','
          << f[1] << ',' << f[2] << ',' << d[0] << ',' << d[1] << ',' << d[2] << ','
          << stats.Contacts << ',' << stats.PenetrationAfter << ',' << energy << ','
          << sim.GetWorkDone() << ',' << nominal << ',' << solve.NewtonIterations << ','
          << solve.LinearIterations << ',' << residualRel << '\n';
      if (s % every == 0 || s + 1 == steps)
      {
        for (int o = 0; o <= sim.GetNumberOfOrgans(); ++o)
        {
          const bool tool = o == sim.GetNumberOfOrgans();
          const std::string name = tool ? "tool" : sim.GetOrganName(o);
          const std::string file = name + "_" + std::to_string(s) + ".vtu";
          if (tool)
            WriteVtu(outDir + "/" + file, &sim.GetToolPoints()[0].x,
              static_cast<std::int64_t>(sim.GetToolPoints().size()), sim.GetToolTets());
          else
            WriteVtu(outDir + "/" + file, sim.GetOrganPoints(o), sim.GetOrganNumberOfPoints(o),
              sim.GetOrganTets(o));
          pvd << "<DataSet timestep=\"" << sim.GetTime() << "\" part=\"" << o << "\" name=\""
              << name << "\" file=\"" << file << "\"/>\n";
        }
      }
    }
  }
  if (csv)
  {
    pvd << "</Collection>\n</VTKFile>\n";
    std::ofstream(outDir + "/simulation.pvd") << pvd.str();
  }
  const auto& st = sim.Settings();
  Json::Value r;
  r["scene"] = scene;
  r["steps"] = static_cast<Json::Int64>(steps);
  r["dt_s"] = dt;
  r["finite"] = finite;
  r["max_displacement_m"] = maxDisp;
  r["max_penetration_m"] = maxPen;
  r["energy_initial_J"] = e0;
  r["energy_max_J"] = emax;
  r["energy_final_J"] = sim.GetEnergy();
  // What the energy is (see Simulation::GetEnergy): XPBD's elastic part is
  // the energy of the forces its solve applied; the nominal one and the
  // strain no force stands behind are reported next to it.
  r["energy_definition"] = sim.Settings().Integrator.Method == hss::deform::Integrator::XPBD
    ? "kinetic + XPBD force energy"
    : "kinetic + nominal elastic";
  r["energy_nominal_max_J"] = nominalMax;
  const bool diverged = divergedAt >= 0;
  r["diverged"] = diverged;
  if (diverged)
  {
    r["diverged_at_step"] = static_cast<Json::Int64>(divergedAt);
    r["divergence"] = divergence;
  }
  r["work_done_J"] = sim.GetWorkDone();
  r["feedback_force_max_N"] = fmax;
  r["device_force_max_N"] = dmax;
  // Wall clock of the whole step (with the XPBD sweep on two threads the
  // CPU time of the calling thread is not the step's duration), and the
  // calling thread's CPU time.
  r["step_ms_median"] = hss::cli::Median(ms);
  r["step_ms_p99"] = hss::cli::Percentile(ms, 0.99);
  r["threads"] = st.Integrator.Threads;
  r["step_cpu_ms_median"] = hss::cli::Median(cpu);
  {
    std::vector<double> sorted = cpu;
    std::sort(sorted.begin(), sorted.end());
    r["step_cpu_ms_p99"] = sorted.empty() ? 0.0 : sorted[(sorted.size() - 1) * 99 / 100];
  }
  Json::Value& phases = r["phase_ms_median"];
  phases["detect"] = hss::cli::Median(detect);
  phases["preprocess"] = hss::cli::Median(preprocess);
  phases["deform"] = hss::cli::Median(deform);
  phases["feedback"] = hss::cli::Median(feedback);
  r["deformation"] = hss::response::DeformationName(st.Deformation);
  r["feedback"] = hss::response::FeedbackName(st.Feedback);
  r["integrator"] = hss::deform::IntegratorName(st.Integrator.Method);
  r["tissue_model"] = hss::deform::MaterialModelName(st.Tissue.Model);
  if (st.Tissue.Model != hss::deform::MaterialModel::Teschner)
  {
    r["youngs_modulus_pa"] = st.Tissue.YoungsModulus;
    r["poisson_ratio"] = st.Tissue.PoissonRatio;
  }
  if (st.Integrator.Method == hss::deform::Integrator::ImplicitEuler)
  {
    // Newton steps and CG iterations per step; the residual relative to the
    // first Newton step's (evaluated only with integrator.newton_iterations > 1).
    Json::Value& solver = r["solver"];
    solver["newton_iterations_limit"] = st.Integrator.NewtonIterations;
    solver["newton_tolerance"] = st.Integrator.NewtonTolerance;
    solver["newton_iterations_max"] = newtonMax;
    solver["newton_iterations_mean"] = steps > 0 ? newtonSum / steps : 0.0;
    solver["cg_iterations_median"] = hss::cli::Median(cgIterations);
    solver["residual_evaluated_steps"] = evaluated;
    solver["residual_rel_max"] = residualMax;
    solver["converged_steps"] = converged;
  }
  r["force_mapping"] = hss::response::ForceMappingName(st.ForceMap.Mapping);
  r["force_threshold_N"] = st.ForceMap.ForceThreshold;
  r["small_signal_gain"] = hss::response::SmallSignalGain(st.ForceMap);
  r["scene_size_m"] = sim.GetSceneSize();
  r["contact_tolerance_m"] = sim.GetContactTolerance();
  r["contact_iterations_max"] = iterMax;
  r["contact_iterations_limit"] = st.ContactIterations;
  // The contact solve's residual (its largest violation left, m) and the
  // sub-steps that stopped at the iteration limit above the tolerance.
  r["contact_residual_max_m"] = contactResidualMax;
  r["contact_unconverged_steps"] = contactUnconverged;
  if (contactUnconverged > 0)
  {
    std::cerr << "hss simulate: warning: the contact solve stopped at " << st.ContactIterations
              << " iterations above its tolerance " << sim.GetContactTolerance() << " m in "
              << contactUnconverged << " step(s), largest violation " << contactResidualMax
              << " m (raise response.contact_iterations)\n";
  }
  r["substeps_per_step"] = sim.GetStatistics().Substeps; // response.max_substep
  r["contacts_max"] = contactsMax;
  r["contacts_final"] = sim.GetStatistics().Contacts;
  r["springs_final"] = sim.GetStatistics().Springs;
  if (st.Cut.Enabled)
  {
    Json::Value& cut = r["cut"];
    cut["mode"] = hss::cut::ModeName(st.Cut.Kernel.CutMode);
    cut["steps_cutting"] = static_cast<Json::UInt64>(cutMs.size());
    cut["cut_step_ms"] = hss::cli::P50P99Max(cutMs);
    cut["resistance_max_N"] = cutForceMax;
    for (int o = 0; o < sim.GetNumberOfOrgans(); ++o)
    {
      if (!sim.GetOrganCutter(o))
        continue;
      Json::Value& organ = cut["organs"][sim.GetOrganName(o)];
      organ["points_before"] = static_cast<Json::Int64>(cutBefore[o].first);
      organ["tets_before"] = static_cast<Json::Int64>(cutBefore[o].second);
      organ["points_after"] = static_cast<Json::Int64>(sim.GetOrganNumberOfPoints(o));
      organ["tets_after"] = static_cast<Json::Int64>(sim.GetOrganTets(o).size() / 4);
      organ["surface_triangles"] = static_cast<Json::UInt64>(sim.GetOrganSurface(o).size());
    }
  }
  if (!sim.GetLastError().empty())
    r["warning"] = sim.GetLastError();
  if (!outDir.empty())
    r["out"] = outDir;
  Json::StreamWriterBuilder w;
  w["indentation"] = "  ";
  if (json)
    std::cout << Json::writeString(w, r) << std::endl;
  else
    std::printf("%ld steps, finite %s, max displacement %.4g m, device force max %.3g N, median "
                "step %.3f ms\n",
      steps, finite ? "yes" : "no", maxDisp, dmax, hss::cli::Median(ms));
  return finite && !diverged ? 0 : 3;
}
