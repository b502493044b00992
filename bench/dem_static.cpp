/// dem_static: the static-relaxation benchmark of issue 13 (item 2.2). Loads a model file (with `--set`
/// overrides, as `memdem`), relaxes every load level with one static solver and its knobs, R times, and writes
/// the iterations, residuals and factorisations of every level (deterministic: the same each repeat) with the
/// median and all samples of the wall time and of the process CPU time (less disturbed on a shared machine)
/// as one JSON object. bench/static_relaxation.py runs the matrix
/// of cases and solvers, times `memdem fem` on the same models and writes bench/results/static_relaxation.*.
///
///   dem_static --model data/models/k6_dome_static.json --solver preconditioned --repeats 5 --threads 1
///   dem_static --model data/models/cantilever.json --set discretization.dem.particles_per_member=641 \
///              --solver fire --max-steps 200000

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "dem/discretize.h"
#include "dem/static_relaxation.h"
#include "dem/system.h"
#include "model/errors.h"
#include "model/reader.h"

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;
namespace dem = memdem::dem;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

dem::StaticSolver solver_of(const std::string& s) {
  for (auto k : {dem::StaticSolver::preconditioned, dem::StaticSolver::secant_damping,
                 dem::StaticSolver::kinetic_damping, dem::StaticSolver::fire, dem::StaticSolver::adaptive_damping})
    if (s == dem::static_solver_name(k)) return k;
  throw std::runtime_error("unknown solver '" + s + "'");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"DEM static relaxation benchmark (issue 13, item 2.2)"};
  std::string file, solver = "preconditioned", out;
  std::vector<std::string> sets;
  int repeats = 3, threads = 1, krylov = -1;
  long max_steps = 0;
  bool block_diagonal = false;
  double max_step_angle = 0, refactor_angle = 0, substep_angle = 0, increment_tolerance = 0;
  app.add_option("--model", file, "model file")->required();
  app.add_option("--set", sets, "override PATH=VALUE (as memdem)");
  app.add_option("--solver", solver, "preconditioned | secant_damping | kinetic_damping | fire | adaptive_damping");
  app.add_option("--repeats", repeats, "timed repeats (results must be identical)")->check(CLI::PositiveNumber);
  app.add_option("--threads", threads, "OpenMP threads")->check(CLI::PositiveNumber);
  app.add_option("--krylov", krylov, "preconditioned: most Krylov iterations per Newton iteration (0: modified Newton)");
  app.add_flag("--block-diagonal", block_diagonal, "preconditioned: 6x6 particle blocks of K_f only");
  app.add_option("--max-steps", max_steps, "per level (default: the model's, or the solver's default)");
  app.add_option("--max-step-angle", max_step_angle, "preconditioned: R5 bound, total law [rad]");
  double path_angle = 0;
  app.add_option("--path-angle", path_angle, "preconditioned: R5 bound, incremental law [rad]");
  app.add_option("--refactor-angle", refactor_angle, "preconditioned: R7 bound [rad]");
  app.add_option("--substep-angle", substep_angle, "preconditioned, incremental law: R6 bound [rad]");
  app.add_option("--increment-tolerance", increment_tolerance, "preconditioned: R5 residual before a load increment");
  std::string geometric;
  app.add_option("--geometric", geometric, "preconditioned: geometric stiffness none | tension | axial");
  app.add_option("--json", out, "also write the result to this file");
  CLI11_PARSE(app, argc, argv);
  try {
    std::vector<memdem::model::Override> ov;
    for (const auto& s : sets) ov.push_back(memdem::model::parse_override(s));
    ov.push_back(memdem::model::parse_override("analysis.dem.static_solver=\"" + solver + "\""));
    const memdem::model::Model model = memdem::model::load_model(file, ov);
    dem::StaticRelaxation::Options opt = dem::StaticRelaxation::Options::from_model(model);
    opt.solver = solver_of(solver);
    if (krylov >= 0) opt.krylov_max = krylov;
    opt.block_diagonal = block_diagonal;
    if (max_steps > 0) opt.max_steps = max_steps;
    if (max_step_angle > 0) opt.max_step_angle = max_step_angle;
    if (path_angle > 0) opt.path_angle = path_angle;
    if (refactor_angle > 0) opt.refactor_angle = refactor_angle;
    if (substep_angle > 0) opt.substep_angle = substep_angle;
    if (geometric == "none") opt.geometric_stiffness = dem::GeometricStiffness::none;
    if (geometric == "tension") opt.geometric_stiffness = dem::GeometricStiffness::tension;
    if (geometric == "axial") opt.geometric_stiffness = dem::GeometricStiffness::axial;
    if (increment_tolerance > 0) opt.increment_tolerance = increment_tolerance;
    const bool total = model.discretization.bond_law == memdem::model::BondLaw::total;

    json levels, first_levels;
    std::vector<double> wall, cpu;
    json settings;
    long particles = 0;
    for (int r = 0; r < repeats; ++r) {
      const auto t0 = Clock::now();
      const std::clock_t c0 = std::clock();
      const dem::Discretization disc = dem::discretize(model);
      dem::System sys(model, disc);
      sys.threads = threads;
      sys.total_law = total;
      dem::StaticRelaxation relax(model, disc, sys, opt);
      levels = json::array();
      for (double f : model.analysis.load_factors) {
        const dem::StaticLevel lv = relax.relax(f);
        json st = json::object();
        for (const auto& sm : disc.stations) {
          const Eigen::Vector3d x = (1 - sm.w) * (disc.particles.x0.col(sm.p0) + sys.u.col(sm.p0)) +
                                    sm.w * (disc.particles.x0.col(sm.p1) + sys.u.col(sm.p1));
          st[sm.name] = {x.x(), x.y(), x.z()};
        }
        levels.push_back({{"load_factor", f}, {"steps", lv.steps}, {"residual", lv.residual},
                          {"converged", lv.converged}, {"factorizations", lv.factorizations},
                          {"load_increments", lv.load_increments}, {"load_cuts", lv.load_cuts},
                          {"krylov_iterations", lv.krylov_iterations}, {"evaluations", lv.evaluations},
                          {"seconds", lv.seconds}, {"positions", st}});
        if (!lv.converged) break;
      }
      wall.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
      cpu.push_back(static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
      settings = relax.summary();
      particles = static_cast<long>(disc.particles.n_particles());
      if (r == 0) first_levels = levels;
      for (std::size_t l = 0; l < levels.size(); ++l)
        if (levels[l]["steps"] != first_levels[l]["steps"] || levels[l]["positions"] != first_levels[l]["positions"])
          throw std::runtime_error("repeat " + std::to_string(r) + " differs from the first");
    }
    long steps = 0;
    bool converged = true;
    for (const auto& l : levels) {
      steps += l["steps"].get<long>();
      converged = converged && l["converged"].get<bool>();
    }
    converged = converged && levels.size() == model.analysis.load_factors.size();
    const json res{{"model", file},       {"sets", sets},           {"solver", solver},
                   {"particles", particles}, {"threads", threads},    {"settings", settings},
                   {"levels", levels},    {"steps", steps},         {"converged", converged},
                   {"wall_s_median", median(wall)}, {"wall_s", wall},
                   {"cpu_s_median", median(cpu)},   {"cpu_s", cpu}};
    std::cout << res.dump() << std::endl;
    if (!out.empty()) {
      std::FILE* f = std::fopen(out.c_str(), "w");
      if (!f) throw std::runtime_error("cannot write " + out);
      std::fputs(res.dump(2).c_str(), f);
      std::fclose(f);
    }
  } catch (const std::exception& e) {
    std::cerr << "dem_static: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
