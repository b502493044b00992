// `memdem converge`: refinement studies over MPI ranks, observed order, Richardson and GCI (C9).
#include "compare/converge.h"

#include <mpi.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <thread>

#include "compare/auto_damping.h"
#include "compare/compare.h"
#include "compare/format.h"
#include "compare/history.h"
#include "compare/metrics.h"
#include "compare/reference.h"
#include "dem/dem.h"
#include "dem/discretize.h"
#include "fem_ref/fem.h"
#include "model/errors.h"
#include "model/reader.h"
#include "model/writers.h"

namespace memdem::compare {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double nan_value = std::numeric_limits<double>::quiet_NaN();
const std::array<const char*, 3> kDisp{{"ux_m", "uy_m", "uz_m"}};

json num(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }
double get(const json& j) { return j.is_number() ? j.get<double>() : nan_value; }
Eigen::Vector3d vec3(const json& a) { return {a.at(0).get<double>(), a.at(1).get<double>(), a.at(2).get<double>()}; }

enum class Parameter { dem_particles, fem_elements, dt };

struct Study {
  std::string name;
  fs::path file, model_file;
  std::vector<model::Override> sets;
  Parameter parameter = Parameter::dem_particles;
  std::string parameter_name;
  std::vector<double> levels;  ///< coarse to fine
  std::vector<std::string> solvers;
  std::string station;
  bool reference_finest = true;
  std::optional<ReferenceTable> table;
};

Study read_study(const fs::path& file) {
  const std::string f = file.string();
  json doc;
  try {
    doc = read_json_file(file);
  } catch (const std::runtime_error& e) {
    throw InputError(f, "", e.what());
  }
  if (!doc.is_object()) throw InputError(f, "", "a study is a JSON object");
  static const std::vector<std::string> known{"schema", "name", "description", "model", "set", "parameter",
                                              "levels", "solvers", "station", "reference"};
  for (const auto& [k, v] : doc.items())
    if (std::find(known.begin(), known.end(), k) == known.end())
      throw InputError(f, k, "unknown key (expected schema, name, description, model, set, parameter, levels, "
                             "solvers, station, reference)");
  if (doc.value("schema", "") != "memdem-study/1")
    throw InputError(f, "schema", "value " + doc.value("schema", json("missing")).dump() +
                                      "; expected \"memdem-study/1\"");
  const auto str = [&](const char* key) {
    if (!doc.contains(key) || !doc[key].is_string()) throw InputError(f, key, "missing or not a string");
    return doc[key].get<std::string>();
  };
  Study s;
  s.file = file;
  s.name = str("name");
  s.model_file = file.parent_path() / str("model");
  if (doc.contains("set")) {
    if (!doc["set"].is_array()) throw InputError(f, "set", "not an array of \"PATH=VALUE\" strings");
    for (const auto& v : doc["set"]) {
      if (!v.is_string()) throw InputError(f, "set", "not a string (value " + v.dump() + ")");
      s.sets.push_back(model::parse_override(v.get<std::string>()));
    }
  }
  s.parameter_name = str("parameter");
  if (s.parameter_name == "dem_particles_per_member")
    s.parameter = Parameter::dem_particles;
  else if (s.parameter_name == "fem_elements_per_member")
    s.parameter = Parameter::fem_elements;
  else if (s.parameter_name == "dt")
    s.parameter = Parameter::dt;
  else
    throw InputError(f, "parameter", "value \"" + s.parameter_name +
                                         "\"; expected dem_particles_per_member, fem_elements_per_member or dt");
  if (!doc.contains("levels") || !doc["levels"].is_array() || doc["levels"].size() < 2)
    throw InputError(f, "levels", "expected an array of >= 2 numbers");
  for (std::size_t i = 0; i < doc["levels"].size(); ++i) {
    const json& v = doc["levels"][i];
    const bool integer = s.parameter != Parameter::dt;
    if (!v.is_number() || !(v.get<double>() > 0) || (integer && !v.is_number_integer()) ||
        (s.parameter == Parameter::dem_particles && v.get<double>() < 2))
      throw InputError(f, "levels[" + std::to_string(i) + "]",
                       "value " + v.dump() + "; expected " +
                           (s.parameter == Parameter::dt ? std::string("a time step > 0 [s]")
                            : s.parameter == Parameter::dem_particles ? std::string("an integer >= 2")
                                                                      : std::string("an integer >= 1")));
    s.levels.push_back(v.get<double>());
  }
  // Coarse to fine: fewer particles/elements first, larger dt first.
  if (s.parameter == Parameter::dt)
    std::sort(s.levels.rbegin(), s.levels.rend());
  else
    std::sort(s.levels.begin(), s.levels.end());
  if (std::adjacent_find(s.levels.begin(), s.levels.end()) != s.levels.end())
    throw InputError(f, "levels", "duplicate level");
  if (doc.contains("solvers")) {
    if (!doc["solvers"].is_array() || doc["solvers"].empty()) throw InputError(f, "solvers", "expected [\"dem\"], [\"fem\"] or both");
    for (const auto& v : doc["solvers"]) {
      if (!v.is_string() || (v != "dem" && v != "fem"))
        throw InputError(f, "solvers", "value " + v.dump() + "; expected \"dem\" or \"fem\"");
      s.solvers.push_back(v.get<std::string>());
    }
  } else {
    s.solvers = {s.parameter == Parameter::fem_elements ? "fem" : "dem"};
  }
  if (s.parameter == Parameter::fem_elements &&
      std::find(s.solvers.begin(), s.solvers.end(), "dem") != s.solvers.end())
    throw InputError(f, "solvers", "parameter fem_elements_per_member refines the FEM only (expected [\"fem\"])");
  s.station = str("station");
  if (doc.contains("reference")) {
    const json& r = doc["reference"];
    if (r.is_string()) {
      if (r != "finest") throw InputError(f, "reference", "value " + r.dump() + "; expected \"finest\" or a table spec");
    } else {
      s.table = load_reference(r, file, "reference");
      s.reference_finest = false;
      if (s.table->station != s.station)
        throw InputError(f, "reference.station", "must be the study's station \"" + s.station + "\"");
    }
  }
  return s;
}

double level_h(const Study& s, double value) {
  switch (s.parameter) {
    case Parameter::dem_particles: return 1.0 / (value - 1);
    case Parameter::fem_elements: return 1.0 / value;
    case Parameter::dt: return value;
  }
  return nan_value;
}

model::Model level_model(const Study& s, const std::string& solver, double value) {
  model::Model m = model::load_model(s.model_file, s.sets);
  auto& d = m.discretization;
  const int n = static_cast<int>(std::lround(value));
  switch (s.parameter) {
    case Parameter::dem_particles:
      d.dem_particles_per_member = n;
      d.dem_max_spacing = 0;
      if (solver == "fem") {  // the matched mesh: one element per bond
        d.fem_elements_per_member = n - 1;
        d.fem_max_element_length = 0;
      }
      break;
    case Parameter::fem_elements:
      d.fem_elements_per_member = n;
      d.fem_max_element_length = 0;
      break;
    case Parameter::dt:
      m.analysis.dt = value;
      if (solver == "fem") m.analysis.fem.dt = value;
      break;
  }
  return m;
}

// ---- estimated cost of a case, for dealing the cases to the ranks (only the ratios matter) ----
/// DEM wall time per step: a fixed part (thread fork/join, output checks; ~1.2e-5 s measured on the 5- to
/// 33-particle cantilevers, 2 threads) and a part per particle (3e-7 s: 1.4e-7 s at the full-step rate of
/// doc/performance.md for large models, more for small ones).
constexpr double kDemSecondsPerStep = 1.2e-5;
constexpr double kDemSecondsPerParticleStep = 3e-7;
/// FEM wall time per DOF and time step (a few Newton iterations with assembly and a sparse direct solve):
/// 6-9e-6 s measured on the dynamic cantilever (30-198 DOFs, 240 steps) and the frame (3.3e3 DOFs, 1200 steps).
constexpr double kFemSecondsPerDofStep = 8e-6;
/// DEM static relaxation: ~1500 steps per bond of the longest member chain and load level (the 10-bond bend
/// took 44739 steps for 3 levels).
constexpr double kDemRelaxationStepsPerBond = 1500;
/// FEM static: Newton iterations per load step.
constexpr double kFemIterationsPerLoadStep = 5;

/// Estimated wall time [s] of one case from its model alone (deterministic: every rank deals alike).
/// DEM: particles x steps, the step bounded by the axial wave over the shortest bond, dt_safety (L / c)
/// (D13's omega_max ~ 2 c / L); FEM: DOFs x steps at the FEM's step (analysis.fem.dt, else analysis.dt, else
/// the output interval).
double estimate_case_cost(const model::Model& m, const std::string& solver) {
  const bool dynamic = m.analysis.type == model::AnalysisType::dynamic;
  const double n_levels = std::max<double>(1.0, static_cast<double>(m.analysis.load_factors.size()));
  if (solver == "dem") {
    double n_particles = static_cast<double>(m.n_nodes()), shortest = std::numeric_limits<double>::infinity();
    int longest_chain = 1;
    for (const auto& mem : m.members) {
      const double L = model::member_length(m, mem);
      const int nb = dem::n_member_bonds(m, L);
      n_particles += nb - 1;
      shortest = std::min(shortest, L / nb);
      longest_chain = std::max(longest_chain, nb);
    }
    double steps = kDemRelaxationStepsPerBond * longest_chain * n_levels;
    if (dynamic) {
      double c = 0;
      for (const auto& mat : m.materials)
        if (mat.density > 0) c = std::max(c, std::sqrt(mat.E / mat.density));
      const double dt = m.analysis.dt ? *m.analysis.dt
                                      : (c > 0 ? m.analysis.dem.dt_safety * shortest / c : m.analysis.output_interval);
      steps = dt > 0 ? m.analysis.duration / dt : 1.0;
    }
    return steps * (kDemSecondsPerStep + kDemSecondsPerParticleStep * n_particles);
  }
  const auto& d = m.discretization;
  double n_vertices = static_cast<double>(m.n_nodes());
  for (const auto& mem : m.members) {
    const double L = model::member_length(m, mem);
    const int ne = d.fem_elements_per_member > 0 ? d.fem_elements_per_member
                   : d.fem_max_element_length > 0
                       ? std::max(1, static_cast<int>(std::ceil(L / d.fem_max_element_length - 1e-9)))
                       : 1;
    n_vertices += ne - 1;
  }
  double steps = n_levels * m.analysis.fem.load_steps * kFemIterationsPerLoadStep;
  if (dynamic) {
    const double dt = m.analysis.fem.dt ? *m.analysis.fem.dt
                      : m.analysis.dt   ? *m.analysis.dt
                                        : m.analysis.output_interval;
    steps = dt > 0 ? m.analysis.duration / dt : 1.0;
  }
  return kFemSecondsPerDofStep * 6 * n_vertices * steps;
}

/// One case (solver, level) run by whichever rank owns it; returns what rank 0 needs, never throws.
json run_case(const Study& s, const std::string& solver, std::size_t level, const fs::path& out, int threads) {
  const double value = s.levels[level];
  json r{{"solver", solver}, {"level", level}, {"value", value}, {"h", level_h(s, value)}};
  const auto t0 = std::chrono::steady_clock::now();
  try {
    model::Model m = level_model(s, solver, value);
    resolve_auto_damping(m);
    const fs::path dir = out / (solver + "_level" + std::to_string(level));
    json summary;
    if (solver == "dem") {
      dem::RunOptions ro;
      ro.out_dir = dir;
      ro.threads = threads;
      summary = dem::run(m, ro);
      r["n_particles"] = summary.value("n_particles", 0);
    } else {
      fem_ref::RunOptions ro;
      ro.out_dir = dir;
      summary = fem_ref::run(m, ro);
      r["n_elements"] = summary.value("n_elements", 0);
    }
    r["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r["status"] = summary.value("status", "ok");
    if (m.analysis.type == model::AnalysisType::static_) {
      json lv = json::array();
      for (const auto& l : summary.at("static").at("levels")) {
        const json& st = l.at("stations").at(s.station);
        lv.push_back({{"load_factor", l.at("load_factor")}, {"position", st.at("position")},
                      {"displacement", st.at("displacement")}, {"converged", l.value("converged", false)}});
      }
      r["static"] = lv;
    } else {
      const History h = read_history(dir / solver / "history.csv");
      json u = json::array();
      for (const char* c : kDisp) u.push_back(h.column(s.station + "." + c));
      r["dynamic"] = {{"t", h.time()}, {"u", u}};
    }
  } catch (const std::exception& e) {
    r["status"] = "failed";
    r["message"] = e.what();
    r["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return r;
}

/// Error of one case against the reference case (same solver's finest level) or the table.
double case_error(const Study& s, const json& c, const json* ref) {
  if (c.value("status", "") == "failed") return nan_value;
  if (c.contains("static")) {
    double e = 0;
    bool any = false;
    for (std::size_t i = 0; i < c["static"].size(); ++i) {
      const json& l = c["static"][i];
      const Eigen::Vector3d x = vec3(l["position"]), x0 = x - vec3(l["displacement"]);
      if (s.table) {
        const auto p = s.table->at(l["load_factor"].get<double>());
        if (!p) continue;
        const Eigen::Vector3d mask(s.table->given[0], s.table->given[1], s.table->given[2]);
        const Eigen::Vector3d v = Eigen::Vector3d(s.table->position ? x : vec3(l["displacement"])).cwiseProduct(mask);
        const Eigen::Vector3d base = s.table->position ? Eigen::Vector3d(x0.cwiseProduct(mask)) : Eigen::Vector3d::Zero();
        e = std::max(e, static_vector_error(p->value, v, base));  // (C2)
        any = true;
      } else if (ref && ref->contains("static") && i < (*ref)["static"].size()) {
        const Eigen::Vector3d xr = vec3((*ref)["static"][i]["position"]);
        e = std::max(e, static_vector_error(xr, x, x0));  // (C2)
        any = true;
      }
    }
    return any ? e : nan_value;
  }
  if (!ref || !ref->contains("dynamic")) return nan_value;
  const std::vector<double> tr = (*ref)["dynamic"]["t"].get<std::vector<double>>();
  const std::vector<double> tc = c["dynamic"]["t"].get<std::vector<double>>();
  int best = 0;
  double peak = -1;
  for (int k = 0; k < 3; ++k)
    for (double x : (*ref)["dynamic"]["u"][k]) {
      if (std::abs(x) > peak) {
        peak = std::abs(x);
        best = k;
      }
    }
  const std::vector<double> grid = common_grid(tr, tc);
  const std::vector<double> ur = resample(tr, (*ref)["dynamic"]["u"][best].get<std::vector<double>>(), grid);
  const std::vector<double> uc = resample(tc, c["dynamic"]["u"][best].get<std::vector<double>>(), grid);
  return relative_l2(grid, uc, ur);  // (C3)
}

/// The scalar of a case for Richardson / GCI: static, the station's largest displacement component at the
/// last load level; dynamic, the peak of its largest displacement component. Component fixed by `component`.
double case_scalar(const json& c, int component) {
  if (c.contains("static")) return get(c["static"].back()["displacement"][component]);
  double peak = 0;
  for (double x : c["dynamic"]["u"][component]) peak = std::max(peak, std::abs(x));
  return peak;
}

int dominant_component(const json& c) {
  int best = 0;
  double peak = -1;
  for (int k = 0; k < 3; ++k) {
    const double v = c.contains("static") ? std::abs(get(c["static"].back()["displacement"][k]))
                                          : case_scalar(c, k);
    if (v > peak) {
      peak = v;
      best = k;
    }
  }
  return best;
}

}  // namespace

std::vector<int> deal_by_cost(const std::vector<double>& costs, int n_ranks) {
  if (n_ranks < 1) throw std::invalid_argument("deal_by_cost: n_ranks must be >= 1");
  std::vector<std::size_t> order(costs.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return costs[a] > costs[b]; });
  std::vector<double> load(static_cast<std::size_t>(n_ranks), 0.0);
  std::vector<int> rank(costs.size(), 0);
  for (std::size_t i : order) {
    const auto least = std::min_element(load.begin(), load.end());  // the first of equal loads: lowest rank
    rank[i] = static_cast<int>(least - load.begin());
    *least += costs[i];
  }
  return rank;
}

json run_converge(const fs::path& study_file, const ConvergeOptions& o) {
  gsl_init();
  const Study s = read_study(study_file);
  int rank = 0, size = 1, initialized = 0;
  MPI_Initialized(&initialized);
  if (initialized) {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
  }
  const fs::path out = (o.out_dir.empty() ? fs::path("results") / s.name : o.out_dir) / "converge";
  if (rank == 0) fs::create_directories(out);
  // Validate the model once on every rank before anything runs (bad input stops all ranks alike).
  (void)level_model(s, s.solvers.front(), s.levels.front());
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const int threads = o.threads > 0 ? o.threads : std::max(1, static_cast<int>(hw) / size);

  struct Case {
    std::string solver;
    std::size_t level;
    double cost = 0;  ///< estimated wall time [s]
  };
  std::vector<Case> cases;
  for (const auto& solver : s.solvers)
    for (std::size_t l = 0; l < s.levels.size(); ++l)
      cases.push_back({solver, l, estimate_case_cost(level_model(s, solver, s.levels[l]), solver)});
  // Each rank runs its own cases, most expensive first (the order of deal_by_cost).
  std::vector<double> costs;
  for (const Case& c : cases) costs.push_back(c.cost);
  const std::vector<int> owner = deal_by_cost(costs, size);
  std::vector<std::size_t> order(cases.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return costs[a] > costs[b]; });
  if (rank == 0 && size > 1) {
    std::vector<double> load(static_cast<std::size_t>(size), 0.0);
    std::vector<std::string> names(static_cast<std::size_t>(size));
    for (std::size_t i : order) {
      const auto r = static_cast<std::size_t>(owner[i]);
      load[r] += cases[i].cost;
      names[r] += (names[r].empty() ? "" : ", ") + cases[i].solver + " " + fmt(s.levels[cases[i].level], 6);
    }
    for (std::size_t r = 0; r < load.size(); ++r)
      spdlog::info("converge: rank {} runs {} (estimated {:.3g} s)", r, names[r], load[r]);
  }

  json mine = json::array();
  std::size_t n_mine = 0;
  for (std::size_t i = 0; i < cases.size(); ++i)
    if (owner[i] == rank) ++n_mine;
  const auto t_start = std::chrono::steady_clock::now();
  std::size_t done = 0;
  for (std::size_t i : order) {
    if (owner[i] != rank) continue;
    const Case& c = cases[i];
    json r = run_case(s, c.solver, c.level, out, threads);
    ++done;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    const double eta = elapsed / static_cast<double>(done) * static_cast<double>(n_mine - done);
    spdlog::info("converge [rank {}/{}] case {}/{}: {} {} = {} {} in {:.2f} s, ETA {:.0f} s", rank, size, done,
                 n_mine, c.solver, s.parameter_name, s.levels[c.level], r.value("status", ""),
                 r.value("wall_time_s", 0.0), eta);
    if (r.value("status", "") == "failed") spdlog::error("converge: {}", r.value("message", ""));
    mine.push_back(std::move(r));
  }

  // Rank 0 gathers every rank's results (as JSON text).
  json all = mine;
  if (size > 1) {
    if (rank == 0) {
      for (int src = 1; src < size; ++src) {
        long long n = 0;
        MPI_Recv(&n, 1, MPI_LONG_LONG, src, 1, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        std::string text(static_cast<std::size_t>(n), '\0');
        MPI_Recv(text.data(), static_cast<int>(n), MPI_CHAR, src, 2, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        for (auto& r : json::parse(text)) all.push_back(std::move(r));
      }
    } else {
      const std::string text = mine.dump();
      long long n = static_cast<long long>(text.size());
      MPI_Send(&n, 1, MPI_LONG_LONG, 0, 1, MPI_COMM_WORLD);
      MPI_Send(text.data(), static_cast<int>(n), MPI_CHAR, 0, 2, MPI_COMM_WORLD);
    }
  }
  if (rank != 0) return json::object();

  json result{{"schema", "memdem-convergence/1"},
              {"study", s.name},
              {"study_file", s.file.string()},
              {"model_file", s.model_file.string()},
              {"parameter", s.parameter_name},
              {"station", s.station},
              {"ranks", size},
              {"h_definition", s.parameter == Parameter::dt ? "dt [s]"
                               : s.parameter == Parameter::dem_particles
                                   ? "bond length / member length = 1/(particles - 1)"
                                   : "element length / member length = 1/elements"},
              {"reference", s.table ? "table " + s.table->label + " (" + s.table->file.filename().string() + ")"
                                    : std::string("finest level of each solver")}};
  bool dynamic = false;
  json solvers = json::object();
  std::ofstream csv(out / "convergence.csv");
  csv << "solver,level,parameter_value,h,error,wall_time_s,status\n";
  for (const auto& solver : s.solvers) {
    std::vector<json> lv(s.levels.size());
    for (const auto& r : all)
      if (r["solver"] == solver) lv[r["level"].get<std::size_t>()] = r;
    const std::size_t finest = s.levels.size() - 1;
    const json* ref = s.reference_finest ? &lv[finest] : nullptr;
    dynamic = dynamic || lv[finest].contains("dynamic");
    std::vector<double> h, e;
    json levels = json::array();
    for (std::size_t l = 0; l < lv.size(); ++l) {
      const bool is_ref = s.reference_finest && l == finest;
      const double err = is_ref ? nan_value : case_error(s, lv[l], ref);
      json entry{{"level", l},
                 {"value", s.levels[l]},
                 {"h", lv[l]["h"]},
                 {"error", num(err)},
                 {"wall_time_s", lv[l].value("wall_time_s", nan_value)},
                 {"status", lv[l].value("status", "")},
                 {"is_reference", is_ref}};
      if (lv[l].contains("n_particles")) entry["n_particles"] = lv[l]["n_particles"];
      if (lv[l].contains("n_elements")) entry["n_elements"] = lv[l]["n_elements"];
      if (lv[l].contains("message")) entry["message"] = lv[l]["message"];
      levels.push_back(entry);
      if (!is_ref && std::isfinite(err)) {
        h.push_back(lv[l]["h"].get<double>());
        e.push_back(err);
      }
      csv << solver << ',' << l << ',' << model::format_double(s.levels[l]) << ','
          << model::format_double(lv[l]["h"].get<double>()) << ',' << model::format_double(err) << ','
          << model::format_double(lv[l].value("wall_time_s", nan_value)) << ',' << lv[l].value("status", "") << '\n';
    }
    const OrderFit fit = fit_order(h, e);
    json sj{{"levels", levels}, {"fit", {{"p", num(fit.p)}, {"C", num(fit.C)}, {"r2", num(fit.r2)}, {"n", fit.n}}}};
    // Richardson / GCI on the three finest levels (Celik et al. 2008).
    if (lv.size() >= 3 && lv[finest].value("status", "") != "failed" && lv[finest - 1].value("status", "") != "failed" &&
        lv[finest - 2].value("status", "") != "failed") {
      const int comp = dominant_component(lv[finest]);
      const double phi1 = case_scalar(lv[finest], comp), phi2 = case_scalar(lv[finest - 1], comp),
                   phi3 = case_scalar(lv[finest - 2], comp);
      const Gci g = grid_convergence_index(lv[finest]["h"].get<double>(), lv[finest - 1]["h"].get<double>(),
                                           lv[finest - 2]["h"].get<double>(), phi1, phi2, phi3);
      sj["gci"] = {{"quantity", std::string(dynamic ? "peak |" : "") + s.station + "." + kDisp[comp] +
                                    (dynamic ? "|" : " at the last load level")},
                   {"phi", {phi1, phi2, phi3}},
                   {"r21", g.r21},
                   {"r32", g.r32},
                   {"p", num(g.p)},
                   {"oscillatory", g.oscillatory},
                   {"phi_extrapolated", num(g.phi_ext)},
                   {"e_a21", num(g.e_a21)},
                   {"e_ext21", num(g.e_ext21)},
                   {"gci_fine21", num(g.gci_fine21)}};
    }
    solvers[solver] = sj;
  }
  result["error_definition"] = dynamic ? "C3 of the station's largest displacement component"
                                       : "max over load levels of C2 of the station position";
  result["solvers"] = solvers;
  model::write_json_atomic(out / "convergence.json", result);
  csv.close();
  std::vector<std::string> plots;
  if (o.plots) plots = run_plot_script("converge", out);
  result["plots"] = plots;
  result["dir"] = out.string();
  model::write_json_atomic(out / "convergence.json", result);
  return result;
}

void print_converge_summary(const json& r, std::ostream& os) {
  os << "converge '" << r.value("study", "") << "': " << r.value("parameter", "") << ", station "
     << r.value("station", "") << ", error = " << r.value("error_definition", "") << " against the "
     << r.value("reference", "") << " (" << r.value("ranks", 1) << " rank" << (r.value("ranks", 1) > 1 ? "s" : "")
     << ")\n";
  for (const auto& [solver, sj] : r["solvers"].items()) {
    os << solver << ":\n  level  value        h            error        wall [s]\n";
    for (const auto& l : sj["levels"]) {
      char line[200];
      std::snprintf(line, sizeof line, "  %-6d %-12s %-12s %-12s %-10s %s\n", l["level"].get<int>(),
                    fmt(l["value"].get<double>(), 6).c_str(), fmt(l["h"].get<double>()).c_str(),
                    l["is_reference"].get<bool>() ? "reference" : fmt(get(l["error"])).c_str(),
                    fmt(get(l["wall_time_s"]), 3).c_str(), l.value("status", "").c_str());
      os << line;
    }
    os << "  observed order p = " << fmt(get(sj["fit"]["p"])) << " (least squares over " << sj["fit"]["n"]
       << " levels, r^2 = " << fmt(get(sj["fit"]["r2"])) << ")\n";
    if (sj.contains("gci"))
      os << "  three finest (" << sj["gci"]["quantity"].get<std::string>() << "): p = " << fmt(get(sj["gci"]["p"]))
         << ", Richardson " << fmt(get(sj["gci"]["phi_extrapolated"]), 8) << ", GCI_fine = "
         << fmt(100 * get(sj["gci"]["gci_fine21"])) << " %\n";
  }
  const std::string dir = r.value("dir", "");
  os << "tables: " << dir << "/convergence.csv, " << dir << "/convergence.json\n";
  for (const auto& p : r.value("plots", json::array())) os << "plot: " << dir << "/" << p.get<std::string>() << "\n";
}

}  // namespace memdem::compare
