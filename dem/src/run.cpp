/// dem::run(): discretise, choose the step (D13), run the static relaxation or the dynamic analysis, write
/// summary.json, history.csv and the VTK series (output contract in dem/dem.h).

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <optional>
#include <sstream>

#include "dem/bond_law.h"
#include "dem/dem.h"
#include "dem/discretize.h"
#include "dem/ground_influence.h"
#include "dem/member_forces.h"
#include "dem/distributed_loads.h"
#include "dem/stable_step.h"
#include "dem/static_relaxation.h"
#include "dem/system.h"
#include "model/errors.h"
#include "model/member_loads.h"
#include "model/run_control.h"
#include "model/writers.h"

namespace memdem::dem {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// Runaway guard: kinetic energy above this multiple of the energy put in stops the run.
constexpr double kRunawayFactor = 1e6;
/// Energy floor of the runaway guard [J] (a run with no input at all).
constexpr double kRunawayFloor = 1e-9;
/// Energy guard (D14 of the run): at every history row of a dynamic run, |W_ext - W_damp - (K + U)| over
/// max(|W_ext|, K + U) above this stops the run (exit 3). The shipped dynamic models stay below 5e-4 over their
/// runs (bend 4.7e-4, dome impact 4.4e-5, frame 2.3e-4); the total bond law's torques, exact only to first
/// order before issue 13, made the undamped bend's step load gain 0.81 of its input by t = 0.9 s with status
/// "ok" (a silently wrong result, now fixed in D9; the guard stays for whatever else might).
constexpr double kEnergyBalanceLimit = 0.02;
/// Steps before the energy guard looks (the first leapfrog half steps carry an O(dt) offset of K).
constexpr long kEnergyGuardAfter = 20;
/// Progress lines at most this often [s of wall time].
constexpr double kProgressInterval = 5.0;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string sci(double x) {
  std::ostringstream os;
  os.precision(4);
  os << x;
  return os.str();
}

/// Output of a model station from the current state.
struct StationValue {
  Eigen::Vector3d position, displacement, rotation;
};

StationValue station_value(const System& s, const StationMap& m) {
  const auto& P = s.disc().particles;
  auto rot = [&](int p) { return rotation_vector(s.q[p]); };
  StationValue out;
  out.displacement = (1 - m.w) * s.u.col(m.p0) + m.w * s.u.col(m.p1);
  out.position = (1 - m.w) * P.x0.col(m.p0) + m.w * P.x0.col(m.p1) + out.displacement;
  out.rotation = (1 - m.w) * rot(m.p0) + m.w * rot(m.p1);
  return out;
}

nlohmann::json vec_json(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

/// The damping the run uses, resolved (omega0 "auto" already replaced by the modal value), full precision:
/// enough to repeat the run from its summary.
nlohmann::json damping_json(const model::Model& model) {
  const auto& d = model.damping;
  if (d.type != model::DampingType::rayleigh) return {{"type", "none"}};
  nlohmann::json j{{"type", "rayleigh"},
                   {"alpha_1_per_s", d.alpha},
                   {"beta_s", d.beta},
                   {"integration", d.integration == model::DampingIntegration::implicit_ ? "implicit" : "explicit"}};
  if (d.xi > 0) {
    j["xi"] = d.xi;
    j["omega0_rad_s"] = d.omega0;
  }
  return j;
}

/// Nearest model node of a particle (its own node, or the closer end node of its member).
std::string nearest_node(const model::Model& model, const Discretization& d, int p) {
  if (p < 0) return "?";
  const auto& P = d.particles;
  int node = P.node[p];
  if (node < 0 && P.member[p] >= 0) {
    const auto& mem = model.members[P.member[p]];
    const double da = (P.x0.col(p) - model.nodes[mem.node_a]).norm();
    const double db = (P.x0.col(p) - model.nodes[mem.node_b]).norm();
    node = da <= db ? mem.node_a : mem.node_b;
  }
  return node >= 0 ? model.node_ids[node] : "?";
}

class Outputs {
 public:
  Outputs(const model::Model& model, const Discretization& disc, const fs::path& dir, bool vtk)
      : disc_(disc), dir_(dir) {
    fs::create_directories(dir);
    forces = std::make_unique<MemberForceOutputs>(model, disc, dir, model.analysis.type == model::AnalysisType::dynamic);
    std::vector<std::string> cols{"time_s"};
    for (const auto& st : disc.stations)
      for (const char* c : {"ux_m", "uy_m", "uz_m", "rx_rad", "ry_rad", "rz_rad", "x_m", "y_m", "z_m"})
        cols.push_back(st.name + "." + c);
    history_ = std::make_unique<model::HistoryWriter>(dir / "history.csv", cols);
    row_.resize(cols.size());
    if (vtk) vtk_ = std::make_unique<model::VtkSeriesWriter>(dir, "dem");
    (void)model;
  }

  std::unique_ptr<MemberForceOutputs> forces;  ///< member forces and reactions (D17)

  void history(double time, const System& s) {
    row_[0] = time;
    std::size_t k = 1;
    for (const auto& st : disc_.stations) {
      const StationValue v = station_value(s, st);
      for (int c = 0; c < 3; ++c) row_[k + c] = v.displacement(c);
      for (int c = 0; c < 3; ++c) row_[k + 3 + c] = v.rotation(c);
      for (int c = 0; c < 3; ++c) row_[k + 6 + c] = v.position(c);
      k += 9;
    }
    history_->write_row(row_);
  }

  void snapshot(double time, const System& s) {
    if (!vtk_) return;
    const auto& P = disc_.particles;
    const auto np = static_cast<Eigen::Index>(P.n_particles());
    const auto nb = static_cast<Eigen::Index>(disc_.bonds.n_bonds());
    const Eigen::Matrix3Xd& disp = s.u;
    Eigen::Matrix3Xd rot(3, np);
    for (Eigen::Index p = 0; p < np; ++p) rot.col(p) = rotation_vector(s.q[p]);
    Eigen::VectorXd axial(nb), shear(nb), bend(nb), twist(nb);
    for (Eigen::Index b = 0; b < nb; ++b) {
      const Eigen::Matrix<double, 6, 1> r =
          bond_resultants(disc_.bonds, P.x0, s.bond_state, s.bond_loads, s.u, s.q, s.total_law, static_cast<std::size_t>(b));
      axial(b) = r(0);
      shear(b) = std::hypot(r(1), r(2));
      twist(b) = r(3);
      bend(b) = std::hypot(r(4), r(5));
    }
    const Eigen::Matrix<double, 6, Eigen::Dynamic> sf = bond_centre_forces(s);  // signed (D17)
    std::vector<Eigen::VectorXd> comp(6);
    for (int c = 0; c < 6; ++c) comp[c] = sf.row(c).transpose();
    vtk_->write(time, s.positions(), disc_.bonds.ends,
                {model::VtkField("displacement_m", disp), model::VtkField("rotation_rad", rot),
                 model::VtkField("velocity_m_per_s", s.v)},
                {model::VtkField("axial_force_N", axial), model::VtkField("shear_force_N", shear),
                 model::VtkField("bending_moment_Nm", bend), model::VtkField("twisting_moment_Nm", twist),
                 model::VtkField(model::kSectionForceNames[0], comp[0]), model::VtkField(model::kSectionForceNames[1], comp[1]),
                 model::VtkField(model::kSectionForceNames[2], comp[2]), model::VtkField(model::kSectionForceNames[3], comp[3]),
                 model::VtkField(model::kSectionForceNames[4], comp[4]), model::VtkField(model::kSectionForceNames[5], comp[5])});
  }

 private:
  const Discretization& disc_;
  fs::path dir_;
  std::unique_ptr<model::HistoryWriter> history_;
  std::unique_ptr<model::VtkSeriesWriter> vtk_;
  std::vector<double> row_;
};

struct Energy {
  double kinetic = 0, strain = 0, external_work = 0, damping = 0;
  nlohmann::json json() const {
    const double stored = kinetic + strain;
    const double scale = std::max(std::abs(external_work), stored);
    const double err = scale > 0 ? std::abs(external_work - damping - stored) / scale : 0.0;
    return {{"kinetic", kinetic},
            {"strain", strain},
            {"external_work", external_work},
            {"damping", damping},
            {"balance_error", err}};
  }
};

void check_masses(const model::Model& model, const Discretization& d) {
  const auto& P = d.particles;
  for (std::size_t p = 0; p < P.n_particles(); ++p)
    if (!(P.mass(static_cast<Eigen::Index>(p)) > 0) ||
        !(P.inertia(static_cast<Eigen::Index>(p)).minCoeff() > 0))
      throw InputError(model.source_file, "materials",
                       "particle " + std::to_string(p) + " (near node '" +
                           nearest_node(model, d, static_cast<int>(p)) +
                           "') has zero mass or rotational inertia (density 0 and no nodal mass?): a dynamic "
                           "DEM analysis needs mass at every particle (expected density > 0 kg/m^3)");
}

nlohmann::json stations_json(const System& sys, const Discretization& disc) {
  nlohmann::json st = nlohmann::json::object();
  for (const auto& sm : disc.stations) {
    const StationValue v = station_value(sys, sm);
    st[sm.name] = {{"position", vec_json(v.position)},
                   {"displacement", vec_json(v.displacement)},
                   {"rotation", vec_json(v.rotation)}};
  }
  return st;
}

// ---------------------------------------------------------------------------------------------------------
// Static analysis: the equilibrium of every load level (THEORY 1.7, dem/static_relaxation.h).
void run_static(const model::Model& model, const Discretization& disc, System& sys, Outputs& out,
                nlohmann::json& summary, Energy& energy, long& total_steps) {
  const StaticRelaxation::Options opt = StaticRelaxation::Options::from_model(model);
  if (opt.solver != StaticSolver::preconditioned && !opt.mass_scaling) check_masses(model, disc);
  // (R10) the permanent loads first, reported as the level of load factor 0; load_factors scale the rest.
  std::optional<Preload> pre;
  if (model::has_permanent_loads(model)) pre = preload_permanent(model, disc, sys, [&] { return stations_json(sys, disc); });
  StaticRelaxation relax(model, disc, sys, opt);
  summary["dt"] = relax.dt();
  summary["history_time"] = "load_factor";
  const auto record_settings = [&] {
    const nlohmann::json j = relax.summary();
    for (const auto& [k, v] : j.items()) summary[k] = v;
  };
  record_settings();
  spdlog::info("dem static: solver {}, tolerance {:.3g}, at most {} {} per level", static_solver_name(opt.solver),
               opt.tolerance, opt.max_steps, opt.solver == StaticSolver::preconditioned ? "iterations" : "steps");
  nlohmann::json levels = nlohmann::json::array();
  const auto t0 = Clock::now();
  if (pre) {
    levels.push_back(pre->level);
    const nlohmann::json forces = out.forces->static_level(0.0, sys);  // D17 of the permanent level
    for (const auto& [k, v] : forces.items()) levels.back()[k] = v;
    summary["static"] = {{"levels", levels}};
    total_steps += pre->steps;
    energy.external_work = pre->external_work;
    energy.damping = pre->dissipated;
    out.history(0.0, sys);
    out.snapshot(0.0, sys);
  }
  const std::vector<double> no_levels;
  for (double factor : pre && !model::has_variable_loads(model) ? no_levels : model.analysis.load_factors) {
    const StaticLevel lv = relax.relax(factor);
    total_steps += lv.steps;
    energy.external_work = relax.external_work() + (pre ? pre->external_work : 0.0);
    energy.damping = relax.dissipated() + (pre ? pre->external_work : 0.0);  // dissipated(): its work - total U
    if (lv.bad_particle >= 0 || !std::isfinite(lv.residual)) {
      const int p = lv.bad_particle;
      throw NumericalError("static relaxation diverged at load factor " + sci(factor) + ", step " +
                           std::to_string(lv.steps) + ": non-finite residual (particle " + std::to_string(p) +
                           ", near node '" + nearest_node(model, disc, p) + "')");
    }
    nlohmann::json js{{"load_factor", factor}, {"residual", lv.residual}, {"converged", lv.converged},
                      {"steps", lv.steps}, {"wall_time_s", lv.seconds}};
    if (opt.solver == StaticSolver::preconditioned) {
      js["krylov_iterations"] = lv.krylov_iterations;
      js["evaluations"] = lv.evaluations;
      js["factorizations"] = lv.factorizations;
      js["load_increments"] = lv.load_increments;
      js["load_cuts"] = lv.load_cuts;
      if (lv.fallback) {
        js["fallback"] = "secant_damping";
        js["newton_iterations"] = lv.newton_iterations;
        js["newton_failed_at"] = lv.failed_at;
      }
    }
    js["stations"] = stations_json(sys, disc);
    const nlohmann::json forces = out.forces->static_level(factor, sys);  // D17
    for (const auto& [k, v] : forces.items()) js[k] = v;
    levels.push_back(js);
    summary["static"] = {{"levels", levels}};
    summary["steps"] = total_steps;
    record_settings();
    out.history(factor, sys);
    out.snapshot(factor, sys);
    spdlog::info("dem static: load factor {} {} after {} {}, residual {:.3e} ({:.2f} s)", factor,
                 lv.converged ? "converged" : "NOT converged", lv.steps,
                 lv.fallback ? "steps of the secant_damping fallback"
                 : opt.solver == StaticSolver::preconditioned ? "iterations" : "steps", lv.residual, seconds_since(t0));
    if (!lv.converged && lv.fallback)
      throw NumericalError("static relaxation did not converge at load factor " + sci(factor) +
                           ": Newton (preconditioned) failed at load factor " + sci(lv.failed_at) +
                           " even with load increments cut to 1e-6 of the level, and the explicit secant_damping "
                           "relaxation that took over (R9) did not converge within " + std::to_string(lv.steps) +
                           " steps: residual " + sci(lv.residual) + " > tolerance " + sci(opt.tolerance) +
                           " (a mechanism, a limit point of the load path or an ill-conditioned model?)");
    if (!lv.converged && std::isfinite(lv.failed_at))
      throw NumericalError("static relaxation (preconditioned) did not converge at load factor " + sci(factor) +
                           ": Newton failed at load factor " + sci(lv.failed_at) + " even with load increments cut "
                           "to 1e-6 of the level, after " + std::to_string(lv.steps) + " iterations: residual " +
                           sci(lv.residual) + " > tolerance " + sci(opt.tolerance) +
                           (relax.summary().value("stiffness_shift", 0.0) > 0 ||
                                    relax.summary().value("unheld_dofs", 0L) > 0
                                ? " (the linearised stiffness is singular: a mechanism, an unsupported part or a "
                                  "particle on no bond?)"
                                : " (a limit point or bifurcation of the load path, or an ill-conditioned model?)"));
    if (!lv.converged)
      throw NumericalError("static relaxation (" + std::string(static_solver_name(opt.solver)) +
                           ") did not converge at load factor " + sci(factor) + " within " +
                           std::to_string(opt.max_steps) + " " +
                           (opt.solver == StaticSolver::preconditioned ? "iterations" : "steps") +
                           " (analysis.dem.static_max_steps): residual " + sci(lv.residual) + " > tolerance " +
                           sci(opt.tolerance));
  }
  energy.strain = sys.strain_energy();
  energy.kinetic = 0;  // velocities are zeroed after each level
}

// ---------------------------------------------------------------------------------------------------------
// Dynamic analysis: explicit leapfrog for analysis.duration (THEORY 1.3).
void run_dynamic(const model::Model& model, const Discretization& disc, System& sys, Outputs& out,
                 nlohmann::json& summary, Energy& energy, long& steps, bool vtk_on) {
  const auto& A = model.analysis;
  // (R10) the static equilibrium under the permanent loads first; the dynamics start from it at rest.
  std::optional<Preload> pre;
  if (model::has_permanent_loads(model)) {
    pre = preload_permanent(model, disc, sys, [&] { return stations_json(sys, disc); });
    summary["preload"] = pre->level;
    summary["preload"]["external_work_J"] = pre->external_work;
    summary["preload"]["dissipated_J"] = pre->dissipated;
    summary["preload"]["strain_energy_J"] = pre->strain_energy;
    steps = 0;
  }
  double alpha = 0, beta = 0;
  if (model.damping.type == model::DampingType::rayleigh) {
    alpha = model.damping.alpha;
    beta = model.damping.beta;
  }
  sys.mass_damping = alpha;
  sys.beta = beta;
  StableStep st = stable_step(disc, sys.mass_view(), alpha, beta);
  // (D13) which limit applies: explicit dashpots, dt <= (2/omega_max)(sqrt(1 + xi^2) - xi) with
  // xi = beta omega_max/2 + alpha/(2 omega_max); implicit stiffness dashpots (I1), only the lagged mass
  // damping remains: dt <= (2/omega_max)(sqrt(1 + xi_a^2) - xi_a), xi_a = alpha/(2 omega_max).
  const bool implicit =
      beta > 0 && model.damping.integration == model::DampingIntegration::implicit_;
  const double dt_explicit_beta = st.dt;
  if (implicit) {
    const double xa = alpha / (2 * st.omega_max);
    st.xi = xa;
    st.dt = st.dt_undamped * (std::sqrt(1 + xa * xa) - xa);
  }
  summary["damping_integration"] = implicit ? "implicit" : "explicit";
  summary["dt_stable_explicit_damping"] = dt_explicit_beta;
  summary["dt_limit"] = implicit ? "implicit stiffness damping: the undamped bound 2/omega_max (sqrt(1 + xi_a^2) - xi_a), "
                                   "xi_a = alpha/(2 omega_max)"
                                 : "explicit damping: (2/omega_max)(sqrt(1 + xi^2) - xi), xi = beta omega_max/2 + "
                                   "alpha/(2 omega_max)";
  summary["dt_stable"] = st.dt;
  summary["dt_stable_undamped"] = st.dt_undamped;
  summary["omega_max"] = st.omega_max;
  summary["omega_gershgorin"] = st.omega_gershgorin;
  spdlog::info("dem: omega_max = {:.6g} rad/s (Lanczos, {} steps), Gershgorin bound {:.6g} rad/s", st.omega_max,
               st.iterations, st.omega_gershgorin);
  spdlog::info("dem: stable dt = {:.6g} s (undamped {:.6g} s; xi = {:.4g} from alpha = {:.6g} 1/s, beta = {:.6g} s; "
               "{} stiffness damping, explicit would need {:.6g} s)",
               st.dt, st.dt_undamped, st.xi, alpha, beta, implicit ? "implicit" : "explicit", dt_explicit_beta);
  double dt = A.dem.dt_safety * st.dt;
  if (A.dt) {
    dt = *A.dt;
    if (dt > st.dt && !A.dem.allow_unstable_dt) {
      std::string why = implicit ? " (implicit stiffness damping: the undamped limit 2/omega_max (sqrt(1 + xi_a^2) - "
                                   "xi_a), omega_max = " + sci(st.omega_max) + " rad/s)"
                        : beta > 0 ? ": stiffness damping beta = " + sci(beta) + " s limits it (undamped limit " +
                                       sci(st.dt_undamped) + " s)"
                                 : " (2/omega_max, omega_max = " + sci(st.omega_max) + " rad/s)";
      summary["dt"] = dt;
      throw NumericalError("dt = " + sci(dt) + " s exceeds the stable step " + sci(st.dt) + " s" + why +
                           "; use dt \"auto\", a smaller dt, or analysis.dem.allow_unstable_dt");
    }
  }
  sys.dt = dt;
  summary["dt"] = dt;
  if (implicit) {
    sys.enable_implicit_damping();
    spdlog::info("dem: implicit damping: {} free DOFs, {} nonzeros in L, refactorisation after {:.4g} rad of rotation",
                 sys.implicit->free_dofs(), sys.implicit->factor_nonzeros(), sys.implicit->refactor_angle());
    summary["implicit_refactor_angle_rad"] = sys.implicit->refactor_angle();
  }
  const long n_steps = std::max(1L, static_cast<long>(std::ceil(A.duration / dt - 1e-9)));
  const double out_dt = model.output.history_interval > 0
                            ? model.output.history_interval
                            : (A.output_interval > 0 ? A.output_interval : A.duration / 1000);
  const double vtk_dt = model.output.vtk_interval;
  // Uniform excitation: the relative formulation's -m a_g (THEORY 1.7). Multi-support: the supports follow
  // their ground displacement as prescribed DOFs (D22) and the mass dashpot acts relative to the quasi-static
  // velocity sum_k iota_k v_k at the lagged time (D23).
  const bool multi_support = model.multi_support_excitation();
  const bool uniform_ground = !model.ground_motions.empty() && !multi_support;
  std::vector<Eigen::Matrix<double, 6, Eigen::Dynamic>> influence;
  if (multi_support && alpha > 0) influence = ground_influence(model, disc);
  spdlog::info("dem: dynamic, duration {} s, dt {:.6g} s, {} steps, history every {} s", A.duration, dt, n_steps,
               out_dt);

  if (pre) {
    // The stiffness dashpots' rates start from the pre-loaded deformation (the total law keeps the last one),
    // and the energy balance from its stored strain energy: W_ext starts at U_0 (R10).
    sys.evaluate_bonds();
    energy.external_work = sys.strain_energy();
  }
  sys.evaluate_bonds();
  out.history(0.0, sys);
  if (vtk_on) out.snapshot(0.0, sys);
  model::OutputSchedule hist_times(out_dt), vtk_times(vtk_on ? vtk_dt : 0.0);
  const auto t0 = Clock::now();
  auto last_progress = t0;
  for (long n = 0; n < n_steps; ++n) {
    const double t = n * dt;
    sys.set_loads(t);
    if (uniform_ground) sys.ground_acc = model.ground_acceleration(t);
    if (!influence.empty()) {
      sys.quasi_static_velocity.setZero(6, static_cast<Eigen::Index>(disc.particles.n_particles()));
      for (std::size_t k = 0; k < influence.size(); ++k)
        sys.quasi_static_velocity += model.ground_motions[k].velocity(t - 0.5 * dt) * influence[k];
    }
    if (sys.has_prescribed()) sys.set_prescribed((n + 1) * dt);  // (D22) targets at the step end
    if (n > 0) sys.evaluate_bonds();
    if (hist_times.due((n + 1) * dt, 1e-9 * dt) || n + 1 == n_steps) out.forces->dynamic_row(t, sys);  // D17
    const StepSums s = sys.advance();
    steps = n + 1;
    energy.external_work += s.external_work;
    energy.damping += s.damping;
    energy.kinetic = s.kinetic;
    const double t1 = (n + 1) * dt;
    if (!std::isfinite(s.kinetic) || s.kinetic > kRunawayFactor * (std::abs(energy.external_work) + kRunawayFloor)) {
      int p = sys.first_non_finite();
      if (p < 0) {  // runaway: the particle with the largest velocity
        Eigen::Index imax = 0;
        sys.v.colwise().norm().maxCoeff(&imax);
        p = static_cast<int>(imax);
      }
      throw NumericalError("DEM diverged at t = " + sci(t1) + " s, step " + std::to_string(n + 1) + ": " +
                           (std::isfinite(s.kinetic) ? "runaway kinetic energy " + sci(s.kinetic) +
                                                           " J (external work " + sci(energy.external_work) + " J)"
                                                     : std::string("non-finite state")) +
                           " at particle " + std::to_string(p) + " (nearest node '" +
                           nearest_node(model, disc, p) + "'); dt = " + sci(dt) + " s, stable " + sci(st.dt) + " s");
    }
    const bool row_due = hist_times.due(t1, 1e-9 * dt) || n + 1 == n_steps;
    if (row_due) {
      out.history(t1, sys);
      hist_times.advance(t1, 1e-9 * dt);
      if (n + 1 >= kEnergyGuardAfter) {
        energy.strain = sys.strain_energy();
        const double stored = energy.kinetic + energy.strain;
        const double scale = std::max(std::abs(energy.external_work), stored);
        const double err = scale > kRunawayFloor
                               ? std::abs(energy.external_work - energy.damping - stored) / scale
                               : 0.0;
        if (err > kEnergyBalanceLimit) {
          summary["time_reached_s"] = t1;
          throw NumericalError(
              "DEM energy balance violated at t = " + sci(t1) + " s, step " + std::to_string(n + 1) +
              ": |W_ext - W_damping - (K + U)| / max(|W_ext|, K + U) = " + sci(err) + " > " +
              sci(kEnergyBalanceLimit) + " (external work " + sci(energy.external_work) + " J, damping " +
              sci(energy.damping) + " J, kinetic " + sci(energy.kinetic) + " J, strain " + sci(energy.strain) +
              " J): the particles gained or lost energy the loads did not put in, so the results from here on "
              "cannot be trusted (the rows so far are written; a step above the stable limit, or an instability "
              "of the " + std::string(sys.total_law ? "total" : "incremental") + " bond law?)");
        }
      }
    }
    if (vtk_times.due(t1, 1e-9 * dt)) {
      out.snapshot(t1, sys);
      vtk_times.advance(t1, 1e-9 * dt);
    }
    if (model::stop_signal() != 0) {  // SIGINT / SIGTERM: stop at this step boundary, outputs stay valid
      if (!row_due) out.history(t1, sys);
      summary["time_reached_s"] = t1;
      model::check_stop("at t = " + sci(t1) + " s, step " + std::to_string(n + 1) + " of " + std::to_string(n_steps));
    }
    if (seconds_since(last_progress) > kProgressInterval) {
      last_progress = Clock::now();
      const double el = seconds_since(t0);
      spdlog::info("dem: step {}/{} t = {:.4f} s dt/dt_stable = {:.3f} E_kin = {:.4e} J ETA {:.0f} s", n + 1, n_steps,
                   t1, dt / st.dt, s.kinetic, el * (n_steps - n - 1) / (n + 1));
    }
  }
  if (sys.implicit) summary["implicit_factorizations"] = sys.implicit->factorizations();
  sys.evaluate_bonds();  // loads at the final state for the strain energy
  energy.strain = sys.strain_energy();
}

/// The input checks of a run that need the discretisation but no analysis (InputError).
void check_input(const model::Model& model, const Discretization& disc) {
  if (model.analysis.type == model::AnalysisType::modal)
    throw InputError(model.source_file, "analysis.type",
                     "the DEM runs static and dynamic analyses only (value \"modal\"; use the FEM: memdem modal)");
  if (model.analysis.type == model::AnalysisType::dynamic) {
    check_masses(model, disc);
    // (D23) refused before anything is written: a singular free stiffness under mass-proportional damping
    if (model.multi_support_excitation() && model.damping.type == model::DampingType::rayleigh &&
        model.damping.alpha > 0)
      (void)ground_influence(model, disc);
  }
  if (model.analysis.fem.displacement_control)
    throw InputError(model.source_file, "analysis.fem.displacement_control",
                     "the DEM has no displacement control (the FEM's bordered Newton, F14); prescribe the "
                     "displacement with supports[i].prescribed instead (D22)");
}

}  // namespace

void check_model(const model::Model& model) { check_input(model, discretize(model)); }

nlohmann::json run(const model::Model& model, const RunOptions& options) {
  const auto t0 = Clock::now();
  const fs::path dir = options.out_dir / "dem";
  Discretization disc = discretize(model);
  const bool total = model.discretization.bond_law == model::BondLaw::total;
  nlohmann::json summary{{"solver", "dem"},
                         {"model", model.name},
                         {"status", "ok"},
                         {"message", ""},
                         {"n_particles", disc.particles.n_particles()},
                         {"n_bonds", disc.bonds.n_bonds()},
                         {"bond_law", total ? "total" : "incremental"},
                         {"steps", 0},
                         {"dt", nullptr},
                         {"dt_stable", nullptr},
                         {"dt_stable_undamped", nullptr},
                         {"omega_max", nullptr}};
  const bool releases = std::any_of(model.members.begin(), model.members.end(),
                                    [](const model::Member& m) { return m.has_releases(); });
  const char* law_source = !model.discretization.bond_law_auto ? "given"
                           : total ? (releases ? "chosen: a member has end releases (D19)"
                                               : "chosen: a member section has Iy != Iz (D9)")
                                   : "chosen: every member section has Iy = Iz (D7)";
  summary["bond_law_source"] = law_source;
  spdlog::info("dem: model '{}': {} particles, {} bonds, {} bond law ({}), beam theory {}", model.name,
               disc.particles.n_particles(), disc.bonds.n_bonds(), total ? "total" : "incremental", law_source,
               model.discretization.beam_theory == model::BeamTheory::timoshenko ? "timoshenko" : "euler_bernoulli");
  if (releases) {  // (D20)
    std::size_t n_free = 0;
    for (const auto& f : disc.free_rotations) n_free += f.size();
    spdlog::info("dem: {} joint rotation directions restrained by no member end or support (released joints, D20): "
                 "no torque turns them; the static preconditioner holds them", n_free);
  }
  System sys(model, disc);
  sys.threads = options.threads;
  if (const char* pm = std::getenv("MEMDEM_PARALLEL_MINIMUM")) sys.parallel_minimum = std::atol(pm);  // expert knob: bonds / particles below which a loop runs on one thread (System::parallel_minimum)
  sys.total_law = total;
  Energy energy;
  long steps = 0;
  const bool is_static = model.analysis.type == model::AnalysisType::static_;
  check_input(model, disc);  // refused before anything is written
  if (model.damping.type == model::DampingType::rayleigh && model.damping.omega0_auto && !(model.damping.omega0 > 0))
    throw InputError(model.source_file, "damping.omega0",
                     "\"auto\" needs the fundamental frequency from a modal analysis, which dem::run does not "
                     "run itself (value \"auto\"; expected omega0 in rad/s, or alpha and beta; memdem dem resolves "
                     "it with the DEM's modal analysis D18, compare with the FEM's)");
  summary["analysis"] = is_static ? "static" : "dynamic";
  summary["model_file"] = model.source_file;
  summary["threads"] = options.threads;
  summary["damping"] = damping_json(model);
  if (!model.ground_motions.empty())
    summary["ground_motion"] = model::ground_motion_summary(model, is_static ? 0.0 : model.analysis.duration);
  const bool vtk_on = model.output.vtk_interval > 0;
  model::RunFolder folder(dir, summary);
  Outputs out(model, disc, dir, vtk_on);
  auto finish = [&](const std::string& status, const std::string& message) {
    summary["status"] = status;
    summary["message"] = message;
    summary["steps"] = steps;
    summary["wall_time_s"] = seconds_since(t0);
    summary["energy"] = energy.json();
    folder.write_summary(summary);
  };
  try {
    if (is_static) {
      // No stable step here: a static solve does not step in time (the Lanczos estimate that used to be written
      // "for the record" took 0.9 s of the K6 dome's 0.95 s), so no dt_stable / omega_max keys.
      for (const char* k : {"dt_stable", "dt_stable_undamped", "omega_max"}) summary.erase(k);
      run_static(model, disc, sys, out, summary, energy, steps);
    } else {
      run_dynamic(model, disc, sys, out, summary, energy, steps, vtk_on);
    }
  } catch (const NumericalError& e) {
    finish("failed", e.what());
    throw;
  } catch (const Interrupted& e) {
    finish("interrupted", e.what());
    throw;
  } catch (const std::exception& e) {  // I/O (full disk): record it where possible, then report it
    try {
      finish("failed", e.what());
    } catch (const std::exception&) {
    }
    throw;
  }
  finish("ok", "");
  spdlog::info("dem: done in {:.3f} s, {} steps", seconds_since(t0), steps);
  return summary;
}

}  // namespace memdem::dem
