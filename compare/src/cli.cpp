#include "compare/cli.h"

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "compare/auto_damping.h"
#include "compare/compare.h"
#include "compare/converge.h"
#include "compare/generate_command.h"
#include "compare/modal_compare.h"
#include "compare/summary_print.h"
#include "compare/three_way.h"
#include "compare/version.h"
#include "model/run_control.h"
#include "dem/dem.h"
#include "ccx_ref/ccx.h"
#include "fem_ref/fem.h"
#include "model/errors.h"
#include "model/reader.h"
#include "model/writers.h"

namespace memdem::compare {
namespace {

/// The options every model-running subcommand shares.
struct ModelOptions {
  std::string model_file;
  std::vector<std::string> sets;
  std::string out;
};

void add_model_options(CLI::App& cmd, ModelOptions& o, bool with_out = true) {
  cmd.add_option("MODEL", o.model_file, "model file (JSON, schema memdem-model/1, doc/model-schema.md)")
      ->required();
  // One PATH=VALUE per --set, so that `--set K=V MODEL` leaves MODEL to the positional.
  cmd.add_option("--set", o.sets,
                 "override a model value by its JSON path, e.g. --set discretization.dem.particles_per_member=21 "
                 "or --set 'sections[0].h=0.02' (one PATH=VALUE each; repeatable)")
      ->allow_extra_args(false)
      ->type_name("PATH=VALUE");
  if (with_out) cmd.add_option("-o,--out", o.out, "output folder (default results/<model name>)");
}

std::vector<model::Override> overrides(const ModelOptions& o) {
  std::vector<model::Override> result;
  for (const std::string& s : o.sets) result.push_back(model::parse_override(s));
  return result;
}

model::Model load(const ModelOptions& o) { return model::load_model(o.model_file, overrides(o)); }

std::filesystem::path out_dir(const ModelOptions& o, const model::Model& m) {
  return o.out.empty() ? std::filesystem::path("results") / m.name : std::filesystem::path(o.out);
}

/// validate: the model's own checks (schema, ranges, references, structure, size), then each solver's set-up
/// checks for the solvers the model has a discretisation block for, so that a model validate passes is one
/// every such solver accepts.
int cmd_validate(const ModelOptions& o) {
  const nlohmann::json doc = model::read_model_json(o.model_file, overrides(o));
  const std::filesystem::path base = std::filesystem::path(o.model_file).parent_path();
  std::vector<Problem> problems = model::validate_model(doc, o.model_file, base);
  std::vector<std::string> notes;
  if (problems.empty()) {
    model::Model m = model::model_from_json(doc, o.model_file, base);
    m.source_file = o.model_file;
    const auto& d = m.discretization;
    auto solver_check = [&](const char* solver, bool has_block, const std::function<void()>& check) {
      if (!has_block) {
        notes.push_back(std::string(solver) + ": not checked (no discretization." + solver + " block)");
        return;
      }
      try {
        check();
      } catch (const InputError& e) {
        for (Problem p : e.problems()) {
          p.message = std::string("the ") + (solver[0] == 'd' ? "DEM" : "FEM") + " refuses it: " + p.message;
          problems.push_back(p);
        }
      }
    };
    if (m.analysis.type == model::AnalysisType::modal)
      notes.push_back("dem: not checked (a modal analysis is the FEM's: memdem modal)");
    else
      solver_check("dem", d.dem_particles_per_member > 0 || d.dem_max_spacing > 0, [&] { dem::check_model(m); });
    solver_check("fem", d.fem_elements_per_member > 0 || d.fem_max_element_length > 0,
                 [&] { fem_ref::check_input(m); });
    if (problems.empty()) {
      for (const std::string& n : notes) std::cout << o.model_file << ": " << n << "\n";
      std::cout << o.model_file << ": valid model '" << m.name << "': " << m.n_nodes() << " nodes, " << m.n_members()
                << " members, " << m.supports.size() << " supports, " << m.loads.size() << " loads, "
                << m.stations.size() << " stations";
      if (d.bond_law_auto)
        std::cout << "; DEM bond law " << (d.bond_law == model::BondLaw::total ? "total (a section has Iy != Iz, or end releases)"
                                                                                : "incremental (every Iy = Iz)");
      std::cout << "\n";
      return 0;
    }
  }
  for (const Problem& p : problems) std::cerr << p.str() << "\n";
  std::cerr << o.model_file << ": " << problems.size() << " problem" << (problems.size() == 1 ? "" : "s") << " found\n";
  return 2;
}

int cmd_dem(const ModelOptions& o, int threads, const std::function<void()>& start_runtime) {
  model::Model m = load(o);
  // omega0 "auto" from the DEM's own modal analysis (D18): no FEM runtime (MPI, deal.II: ~0.7 s to start).
  (void)start_runtime;
  resolve_auto_damping_dem(m);
  print_model_settings(m, "dem");
  dem::RunOptions ro;
  ro.out_dir = out_dir(o, m);
  ro.threads = threads;
  const nlohmann::json summary = dem::run(m, ro);
  print_summary(summary, ro.out_dir / "dem");
  return 0;
}

int cmd_fem(const ModelOptions& o) {
  model::Model m = load(o);
  resolve_auto_damping(m);
  print_model_settings(m, "fem");
  fem_ref::RunOptions ro;
  ro.out_dir = out_dir(o, m);
  const nlohmann::json summary = fem_ref::run(m, ro);
  print_summary(summary, ro.out_dir / "fem");
  return 0;
}

int cmd_ccx(const ModelOptions& o) {
  const model::Model m = load(o);
  ccx_ref::RunOptions ro;
  ro.out_dir = out_dir(o, m);
  const nlohmann::json s = ccx_ref::run(m, ro);
  std::printf("ccx %s analysis of '%s': %s in %.3f s (%d B32R elements; deck %s)\n", s.value("analysis", "?").c_str(),
              m.name.c_str(), s.value("status", "?").c_str(), s.value("wall_time_s", 0.0),
              s.at("ccx").at("elements").get<int>(), s.at("ccx").at("deck").get<std::string>().c_str());
  if (s.contains("modal")) {
    const auto& f = s.at("modal").at("frequencies_hz");
    for (std::size_t k = 0; k < f.size(); ++k) std::printf("  mode %zu: %.6g Hz\n", k + 1, f[k].get<double>());
  } else if (s.contains("static") && !s.at("static").at("levels").empty()) {
    const auto& last = s.at("static").at("levels").back();
    std::printf("load factor %g:\n", last.at("load_factor").get<double>());
    for (const auto& [name, v] : last.at("stations").items()) {
      const auto& u = v.at("displacement");
      std::printf("  %-12s u = (%.6g, %.6g, %.6g) m\n", name.c_str(), u[0].get<double>(), u[1].get<double>(),
                  u[2].get<double>());
    }
  }
  std::printf("outputs: %s\n", (ro.out_dir / "ccx").string().c_str());
  return 0;
}

int cmd_modal(const ModelOptions& o, int n_modes, std::string solver, bool preload) {
  const model::Model m = load(o);
  print_model_settings(m, "modal");
  const int n = n_modes > 0 ? n_modes : (m.analysis.n_modes > 0 ? m.analysis.n_modes : 6);
  const bool has_dem = m.discretization.dem_particles_per_member > 0 || m.discretization.dem_max_spacing > 0;
  if (solver.empty()) solver = has_dem && !preload ? "both" : "fem";
  return run_modal_command(m, n, out_dir(o, m), solver, preload);
}

int cmd_buckling(const ModelOptions& o, int n_modes) {
  const model::Model m = load(o);
  print_model_settings(m, "buckling");
  return run_buckling_command(m, n_modes > 0 ? n_modes : 6, out_dir(o, m));
}

/// CLI11's range validators print their bounds with 6 decimals ("0.000000 to 1797693...(309 digits)"): these
/// name the bound and the value as given.
CLI::Validator integer_at_least(long lower) {
  const std::string expected = "expected an integer >= " + std::to_string(lower);
  return CLI::Validator(
      [lower, expected](std::string& value) -> std::string {
        std::size_t used = 0;
        long v = 0;
        try {
          v = std::stol(value, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != value.size() || v < lower) return expected + " (value " + value + ")";
        return std::string();
      },
      "INT>=" + std::to_string(lower));
}

CLI::Validator positive_number() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        std::size_t used = 0;
        double v = 0;
        try {
          v = std::stod(value, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != value.size() || !(v > 0) || !std::isfinite(v))
          return "expected a finite number > 0 (value " + value + ")";
        return std::string();
      },
      "NUMBER>0");
}

/// The first argument that is not an option, when the app (or a subcommand it leads to) requires a
/// subcommand and that argument names none of them: CLI11 would only say "A subcommand is required".
std::optional<std::string> unknown_subcommand(const CLI::App& app, int argc, char** argv) {
  const CLI::App* level = &app;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.empty() || a[0] == '-') continue;  // the global flags and `--help` take no values
    if (level->get_require_subcommand_min() == 0) return std::nullopt;
    const auto subs = level->get_subcommands([](const CLI::App*) { return true; });
    const auto it = std::find_if(subs.begin(), subs.end(), [&](const CLI::App* c) { return c->check_name(a); });
    if (it == subs.end()) {
      std::string names;
      for (const CLI::App* c : subs) names += (names.empty() ? "" : ", ") + c->get_name();
      return std::string(level == &app ? "" : level->get_name() + ": ") + "unknown subcommand '" + a +
             "' (expected one of: " + names + ")";
    }
    level = *it;
  }
  return std::nullopt;
}

/// Logs go to stderr (results to stdout), with time stamps.
void setup_logging() {
  spdlog::set_default_logger(spdlog::stderr_color_mt("memdem"));
  spdlog::set_pattern("[%H:%M:%S.%e] %^%l%$ %v");
}

}  // namespace

int run_cli(int argc, char** argv) {
  setup_logging();
  // MPI and deal.II start only for the commands that run the FEM (MPI_Init costs about a second).
  std::optional<fem_ref::Runtime> runtime;
  const auto start_runtime = [&] {
    if (runtime) return;
    runtime.emplace(argc, argv);
    // Open MPI's initialisation installs its own SIGTERM handler (the process then died of SIGTERM with no
    // summary, red team sigterm_fem): ours again, after it.
    model::install_stop_handlers();
  };
  CLI::App app{
      "memdem: elastic DEM of member structures (Qi & Ye 2017), cross-verified against a corotational beam FEM"};
  app.require_subcommand(1);
  app.footer(
      "Exit status: 0 success, 1 other error, 2 bad input, 3 numerical failure, 4 (compare) agreement outside the "
      "stated expectation or a reference too coarse to judge it (every output written).");
  app.set_version_flag("--version", std::string("memdem ") + MEMDEM_VERSION + " (git " + MEMDEM_GIT_HASH + ")",
                       "print the version and exit");
  // Global options are accepted after the subcommand too (`memdem dem M.json -q`): subcommands created from
  // here on inherit the fall-through.
  app.fallthrough();
  int verbosity = 0;
  app.add_flag("-v,--verbose", [&](std::int64_t) { verbosity = 1; }, "debug logging");
  app.add_flag("-q,--quiet", [&](std::int64_t) { verbosity = -1; }, "warnings and errors only");

  int exit_code = 0;
  const auto guarded = [&](const std::function<int()>& command) {
    return [&exit_code, &verbosity, command] {
      spdlog::set_level(verbosity <= -1 ? spdlog::level::warn
                                        : (verbosity >= 1 ? spdlog::level::debug : spdlog::level::info));
      exit_code = command();
    };
  };

  ModelOptions dem_o, fem_o, ccx_o, cmp_o, modal_o, validate_o;
  int threads = 0, n_modes = 0;
  std::string study_file, study_out;

  CLI::App* dem_cmd = app.add_subcommand("dem", "DEM analysis as the model asks (static or dynamic)");
  add_model_options(*dem_cmd, dem_o);
  dem_cmd->add_option("--threads", threads, "OpenMP threads (default: all cores)")->check(integer_at_least(0));
  dem_cmd->callback(guarded([&] { return cmd_dem(dem_o, threads, start_runtime); }));

  CLI::App* fem_cmd = app.add_subcommand("fem", "FEM reference analysis (static, dynamic or modal)");
  add_model_options(*fem_cmd, fem_o);
  fem_cmd->callback(guarded([&] {
    start_runtime();
    return cmd_fem(fem_o);
  }));

  CLI::App* ccx_cmd =
      app.add_subcommand("ccx", "CalculiX reference analysis (static NLGEOM or modal; B32R beams; issue 15)");
  add_model_options(*ccx_cmd, ccx_o);
  ccx_cmd->callback(guarded([&] { return cmd_ccx(ccx_o); }));

  CLI::App* modal_cmd = app.add_subcommand("modal", "natural frequencies and modes (FEM)");
  add_model_options(*modal_cmd, modal_o);
  modal_cmd->add_option("-n,--modes", n_modes, "number of modes (default: the model's, else 6)")
      ->check(integer_at_least(1));
  std::string modal_solver;
  bool modal_preload = false;
  modal_cmd->add_option("--solver", modal_solver,
                        "fem, dem (D18) or both (default: both when the model has a DEM discretisation and no "
                        "preload, else fem)")
      ->check(CLI::IsMember({"fem", "dem", "both"}));
  modal_cmd->add_flag("--preload", modal_preload,
                      "FEM modes about the static equilibrium under the model's loads at factor 1 (F12)");
  modal_cmd->callback(guarded([&] {
    start_runtime();
    return cmd_modal(modal_o, n_modes, modal_solver, modal_preload);
  }));

  ModelOptions buckling_o;
  CLI::App* buckling_cmd =
      app.add_subcommand("buckling", "linearised buckling (FEM): critical load factors of the model's loads");
  add_model_options(*buckling_cmd, buckling_o);
  buckling_cmd->add_option("-n,--modes", n_modes, "number of buckling modes (default 6)")->check(integer_at_least(1));
  buckling_cmd->callback(guarded([&] {
    start_runtime();
    return cmd_buckling(buckling_o, n_modes);
  }));

  CLI::App* cmp_cmd = app.add_subcommand("compare", "both solvers on one model, error norms, report and plots");
  cmp_cmd->footer(
      "Exit status 4 when the agreement is outside the stated expectation (report.json \"verdict\": \"outside\", "
      "\"failing\" lists the metrics) or the FEM reference is too coarse to judge it (\"reference_too_coarse\": "
      "its own predicted error exceeds a quarter of the tolerance, or converged mode did not converge); every "
      "output is written all the same. 0: \"within\" (matched mode) or \"not_assessed\" (converged mode states "
      "no bound for the DEM). The rest as for every subcommand: 1 other error, 2 bad input, 3 numerical failure.");
  add_model_options(*cmp_cmd, cmp_o);
  std::string cmp_mode = "matched", cmp_reference;
  CompareOptions cmp_opts;
  bool cmp_no_plots = false;
  cmp_cmd->add_option("--mode", cmp_mode,
                      "matched (FEM nodes at the DEM particles, lumped mass; default) or converged (FEM elements "
                      "doubled and, dynamic, its time step halved until its change < --tolerance)")
      ->check(CLI::IsMember({"matched", "converged"}));
  cmp_cmd->add_option("--tolerance", cmp_opts.converged_tolerance,
                      "converged mode: relative change of the FEM station results between doublings (default 1e-4)")
      ->check(positive_number());
  cmp_cmd->add_option("--max-refinements", cmp_opts.max_refinements,
                      "converged mode: at most this many doublings of the FEM elements, each with half the FEM time "
                      "step in a dynamic analysis (default 5)")
      ->check(integer_at_least(0));
  cmp_cmd->add_option("--reference", cmp_reference,
                      "reference-table spec (JSON, doc/reference-spec.md); default: "
                      "<model folder>/../references/<model name>.references.json if present");
  cmp_cmd->add_option("--threads", threads, "DEM OpenMP threads (default: all cores)")->check(integer_at_least(0));
  std::string cmp_solvers = "dem,fem";
  cmp_cmd->add_option("--solvers", cmp_solvers,
                      "dem,fem (default) or dem,fem,ccx: CalculiX as a third reference on the FEM's mesh (static "
                      "and modal models; C13 between every pair in report.md)")
      ->check(CLI::IsMember({"dem,fem", "fem,dem", "dem,fem,ccx", "dem,ccx,fem", "fem,dem,ccx", "fem,ccx,dem",
                             "ccx,dem,fem", "ccx,fem,dem"}));
  cmp_cmd->add_flag("--no-plots", cmp_no_plots, "skip the matplotlib plots");
  cmp_cmd->add_flag("--field-histories", cmp_opts.keep_field_histories,
                    "keep every particle's history columns in dem/ and fem/history.csv (9 per particle and "
                    "output row: large; by default only the model's stations stay, the field at the C8 instants "
                    "is in compare/deformed.csv)");
  cmp_cmd->callback(guarded([&] {
    start_runtime();
    model::Model m = load(cmp_o);
    resolve_auto_damping(m);
    print_model_settings(m, "compare");
    cmp_opts.out_dir = out_dir(cmp_o, m);
    cmp_opts.mode = cmp_mode == "converged" ? CompareMode::converged : CompareMode::matched;
    cmp_opts.threads = threads;
    cmp_opts.plots = !cmp_no_plots;
    cmp_opts.references = cmp_reference.empty() ? references_for_model(cmp_o.model_file, m.name)
                                                 : load_reference_file(cmp_reference);
    const bool with_ccx = cmp_solvers.find("ccx") != std::string::npos;
    std::optional<model::Model> ccx_model;
    if (with_ccx) {  // refused before anything runs
      if (m.analysis.type == model::AnalysisType::dynamic)
        throw InputError(m.source_file, "analysis.type",
                         "--solvers with ccx compares static and modal analyses only so far (value \"dynamic\"; "
                         "expected \"static\" or \"modal\")");
      ccx_model = cmp_opts.mode == CompareMode::matched ? matched_fem_model(m) : m;
      ccx_ref::check_supported(*ccx_model);
    }
    nlohmann::json report = run_compare(m, cmp_opts);
    if (with_ccx) {
      report["three_way"] = three_way(m, *ccx_model, cmp_opts.out_dir);
      const std::filesystem::path cdir = cmp_opts.out_dir / "compare";
      model::write_json_atomic(cdir / "report.json", report);
      // appended to the report.md the comparison wrote (static or modal)
      std::ifstream in(cdir / "report.md");
      const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      model::write_file_atomic(cdir / "report.md", md + three_way_markdown(report["three_way"]));
    }
    print_compare_summary(report, std::cout);
    if (with_ccx) print_three_way(report["three_way"], std::cout);
    const std::string verdict = report.value("verdict", "");
    return verdict == "outside" || verdict == "reference_too_coarse" ? 4 : 0;
  }));

  CLI::App* conv_cmd = app.add_subcommand("converge", "refinement study (particles, elements, dt)");
  conv_cmd->footer("Several ranks share the cases out by estimated cost: mpirun -np N memdem converge STUDY.json "
                   "(as root, OpenMPI also needs --allow-run-as-root).");
  conv_cmd->add_option("STUDY", study_file, "study file (JSON, schema memdem-study/1, doc/study-schema.md)")
      ->required();
  conv_cmd->add_option("-o,--out", study_out, "output folder (default results/<study name>); tables in OUT/converge");
  bool conv_no_plots = false;
  int conv_threads = 0;
  conv_cmd->add_option("--threads", conv_threads, "DEM OpenMP threads per rank (default: cores / ranks)")
      ->check(integer_at_least(0));
  conv_cmd->add_flag("--no-plots", conv_no_plots, "skip the matplotlib plots");
  conv_cmd->callback(guarded([&] {
    start_runtime();  // MPI first: the cases are spread over the ranks (mpirun -np N memdem converge ...)
    ConvergeOptions co;
    co.out_dir = study_out;
    co.threads = conv_threads;
    co.plots = !conv_no_plots;
    const nlohmann::json result = run_converge(study_file, co);
    if (!result.empty()) print_converge_summary(result, std::cout);
    return 0;
  }));

  CLI::App* val_cmd =
      app.add_subcommand("validate", "check a model; print every problem found (exit 0 valid, 2 problems found)");
  add_model_options(*val_cmd, validate_o, false);
  val_cmd->callback(guarded([&] { return cmd_validate(validate_o); }));

  add_generate_command(app, exit_code);

  if (const std::optional<std::string> unknown = unknown_subcommand(app, argc, argv)) {
    std::cerr << "memdem: " << *unknown << "\nRun with --help for more information.\n";
    return 2;
  }
  const auto t0 = std::chrono::steady_clock::now();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const InputError& e) {
    for (const Problem& p : e.problems()) std::cerr << p.str() << "\n";
    return 2;
  } catch (const NumericalError& e) {
    std::cerr << "numerical failure: " << e.what() << "\n";
    return 3;
  } catch (const Interrupted& e) {
    std::cerr << "memdem: " << e.what() << " (outputs so far are valid; summary status \"interrupted\")\n";
    return 128 + e.signal();
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const bool ran = dem_cmd->parsed() || fem_cmd->parsed() || modal_cmd->parsed() || cmp_cmd->parsed() ||
                   buckling_cmd->parsed();
  if ((exit_code == 0 || exit_code == 4) && ran && verbosity >= 0)
    std::cerr << "memdem: done in " << seconds << " s\n";
  return exit_code;
}

}  // namespace memdem::compare
