/// The FEM reference's analyses (THEORY F2-F5) on top of the deal.II system: statics by Newton-Raphson with
/// load control, step cutting and Crisfield's spherical arc-length; modal analysis; Newmark / HHT-alpha
/// dynamics on SO(3); the summary.json / history.csv / VTU outputs. No deal.II header here (fast to compile).

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <Eigen/Cholesky>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>

#include "fem_ref/buckling.h"
#include "fem_ref/dealii_system.h"
#include "fem_ref/discretization.h"
#include "fem_ref/element.h"
#include "fem_ref/fem.h"
#include "fem_ref/member_forces.h"
#include "fem_ref/member_loads.h"
#include "fem_ref/rotation.h"
#include "fem_ref/supports.h"
#include "fem_ref/time_step.h"
#include "model/errors.h"
#include "model/member_loads.h"
#include "model/run_control.h"
#include "model/writers.h"

namespace memdem::fem_ref {

namespace {

using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;
using Eigen::VectorXd;
using json = nlohmann::json;

/// Counters of the nonlinear solver for the summary.
struct NewtonStats {
  long iterations_total = 0, steps = 0, cuts = 0;
};

class FemAnalysis {
 public:
  explicit FemAnalysis(const model::Model& m) : m_(m), d_(discretize(m)), sys_(d_) {
    n_ = sys_.n_dofs();
    state_.reset(d_.n_vertices());
    Ke_.resize(d_.elements.size());
    fe_.resize(d_.elements.size());
    dof_owner_.assign(n_, {-1, -1});
    for (std::size_t v = 0; v < d_.n_vertices(); ++v)
      for (int c = 0; c < 6; ++c) dof_owner_[sys_.dof(static_cast<int>(v), c)] = {static_cast<int>(v), c};
    vertex_member_.assign(d_.n_vertices(), -1);
    for (const FemElement& el : d_.elements) vertex_member_[el.v1] = vertex_member_[el.v2] = el.member;
    build_mass();
  }

  void set_eigen_solver(EigenSolver e) { eigen_solver_ = e; }
  PhaseTimer& timer() { return sys_.timer(); }

  /// "node C uy" for a model node's DOF, "member b interior vertex 7 rz" otherwise.
  std::string dof_name(int dof) const {
    static const char* comp[6] = {"ux", "uy", "uz", "rx", "ry", "rz"};
    const auto [v, c] = dof_owner_.at(dof);
    for (std::size_t i = 0; i < d_.node_vertex.size(); ++i)
      if (d_.node_vertex[i] == v) return "node " + m_.node_ids.at(i) + " " + comp[c];
    const int mem = vertex_member_.at(v);
    return "member " + (mem >= 0 ? m_.members.at(mem).id : std::string("?")) + " interior vertex " +
           std::to_string(v) + " " + comp[c];
  }
  /// The free DOF with the largest |r| and its value, as text (for failure messages).
  std::string largest_residual(const VectorXd& r) const {
    if (r.size() == 0) return "no DOFs";
    Eigen::Index i = 0;
    if (!r.allFinite()) {
      for (i = 0; i < r.size() && std::isfinite(r[i]); ++i) {}
      return "non-finite residual at " + dof_name(static_cast<int>(i));
    }
    r.cwiseAbs().maxCoeff(&i);
    return fmt::format("largest residual {:.3e} (N or N m) at {}", r[i], dof_name(static_cast<int>(i)));
  }
  const std::string& last_failure() const { return last_failure_; }

  const FemDiscretization& disc() const { return d_; }
  const DealiiSystem& sys() const { return sys_; }
  std::size_t n_dofs() const { return n_; }
  FemState& state() { return state_; }
  NewtonStats& stats() { return stats_; }

  /// Internal force vector (global DOFs) and, if wanted, element tangents into Ke_ (F1). With `energy`, also
  /// the strain energy of the linear local elements, sum 1/2 p_l^T f_l [J] (the same sum as strain_energy()).
  void internal_force(const FemState& s, VectorXd& f, bool tangent, double* energy = nullptr) {
    PhaseTimer::Scope scope(sys_.timer(), tangent ? "element forces + tangents" : "element forces");
    f.setZero(n_);
    nodal_rotations(s);
    double w = 0;
    BeamLocal loc;
    for (std::size_t e = 0; e < d_.elements.size(); ++e) {
      const FemElement& el = d_.elements[e];
      const BeamState bs{el.ref.X1 + s.u[el.v1], el.ref.X2 + s.u[el.v2], Rv_[el.v1], Rv_[el.v2]};
      beam_internal_force(el.ref, el.stiffness, bs, fe_[e], tangent ? &Ke_[e] : nullptr, energy ? &loc : nullptr);
      if (energy) w += 0.5 * loc.p_l.dot(loc.f_l);
      scatter(el, fe_[e], f);
    }
    add_support_springs(m_, d_, sys_, s, f, tangent ? &Ke_ : nullptr);  // (F13)
    if (energy) *energy = w;
    if (!f.allFinite()) throw NumericalError("fem_ref: non-finite internal forces (degenerate element)");
  }

  /// Nodal rotation matrices of the state into Rv_ (once per vertex, not twice per element).
  void nodal_rotations(const FemState& s) {
    Rv_.resize(s.q.size());
    for (std::size_t v = 0; v < s.q.size(); ++v) Rv_[v] = s.q[v].toRotationMatrix();
  }

  /// Strain energy of the linear local element sum 1/2 p_l^T K_l p_l [J].
  double strain_energy(const FemState& s) const {
    double w = 0;
    for (const FemElement& el : d_.elements) {
      const BeamState bs{el.ref.X1 + s.u[el.v1], el.ref.X2 + s.u[el.v2], s.q[el.v1].toRotationMatrix(),
                         s.q[el.v2].toRotationMatrix()};
      Vector12d f;
      BeamLocal loc;
      beam_internal_force(el.ref, el.stiffness, bs, f, nullptr, &loc);
      w += 0.5 * loc.p_l.dot(loc.f_l);
    }
    return w;
  }

  void scatter(const FemElement& el, const Vector12d& fe, VectorXd& f) const {
    for (int c = 0; c < 6; ++c) {
      f[sys_.dof(el.v1, c)] += fe[c];
      f[sys_.dof(el.v2, c)] += fe[6 + c];
    }
  }

  /// Reference external load vector (dead forces and moments on translations and spins) for a static
  /// analysis (functions ignored) or at time t (functions applied).
  VectorXd load_vector(const double* t, LoadSelect which = LoadSelect::all) const {
    VectorXd f = VectorXd::Zero(n_);
    add_member_loads(m_, d_, [this](int v, int c) { return sys_.dof(v, c); }, which, t, f);  // (F8)
    for (const auto& ld : m_.loads) {
      if (!selected(ld.permanent, which)) continue;
      const double mult = (t && ld.function >= 0) ? m_.functions[ld.function](*t) : 1.0;
      const int v = d_.node_vertex[ld.node];
      for (int c = 0; c < 3; ++c) {
        f[sys_.dof(v, c)] += mult * ld.force[c];
        f[sys_.dof(v, 3 + c)] += mult * ld.moment[c];  // dead moment: work on the spin (no load stiffness)
      }
    }
    return f;
  }

  /// Applies a global increment: translations additive, spins multiplicative (F2).
  void apply_increment(FemState& s, const VectorXd& dx, double scale = 1.0) const {
    for (std::size_t v = 0; v < d_.n_vertices(); ++v) {
      Vector3d du, dw;
      for (int c = 0; c < 3; ++c) {
        du[c] = dx[sys_.dof(v, c)];
        dw[c] = dx[sys_.dof(v, 3 + c)];
      }
      s.u[v] += scale * du;
      s.q[v] = (quat_exp(scale * dw) * s.q[v]).normalized();
    }
  }

  VectorXd free_only(const VectorXd& r) const {
    VectorXd out = r;
    for (std::size_t i = 0; i < n_; ++i)
      if (sys_.constrained(static_cast<int>(i))) out[i] = 0;
    return out;
  }

  /// Factorises the current tangent (+ optional extra element / vertex matrices already in Ke_).
  void factorize_tangent(const std::vector<Matrix6d>* vertex_matrices = nullptr) {
    sys_.assemble_and_factorize(Ke_, vertex_matrices);
  }

  // ---- statics (F3) ----

  /// Newton-Raphson at a fixed load vector from the trial state. Returns converged; iterations and the
  /// final relative residual through the out-parameters. Logs the iteration table.
  bool newton(const VectorXd& f_ext, FemState& s, int& iterations, double& residual) {
    const auto& fs = m_.analysis.fem;
    VectorXd f_int, dx;
    const double f_scale = std::max(f_ext.norm(), 1e-30);
    for (iterations = 0; iterations <= fs.max_iterations; ++iterations) {
      internal_force(s, f_int, true);
      const VectorXd r = free_only(f_ext - f_int);
      residual = r.norm() / std::max(f_scale, f_int.norm());
      auto fail = [&] {  // formatted only on failure
        last_failure_ = fmt::format("relative residual {:.3e} after {} iterations (tolerance {:.1e}), {}", residual,
                                    iterations, fs.newton_tolerance, largest_residual(r));
        return false;
      };
      if (!std::isfinite(residual)) return fail();
      spdlog::debug("fem newton  it {:3d}  |r|/|f| {:.3e}", iterations, residual);
      if (residual <= fs.newton_tolerance) return true;
      if (iterations == fs.max_iterations) return fail();
      try {
        factorize_tangent();
      } catch (const NumericalError& ex) {
        last_failure_ = std::string("singular tangent: ") + ex.what();
        return false;
      }
      sys_.solve(r, dx);
      ++stats_.iterations_total;
      apply_increment(s, dx);
      const double inc = dx.norm() / displacement_norm(s);
      if (!std::isfinite(inc)) return false;
      // Round-off floor of the corotational forces (EA eps / load): accept when the increment is at
      // round-off of the displacement and the residual is small.
      if (inc <= fs.newton_tolerance && residual <= std::sqrt(fs.newton_tolerance)) {
        internal_force(s, f_int, false);
        residual = free_only(f_ext - f_int).norm() / std::max(f_scale, f_int.norm());
        return std::isfinite(residual);
      }
    }
    return false;
  }

  /// The same equilibrium solved by SUNDIALS KINSOL (full Newton). KINSOL needs an additive unknown:
  /// x = (translations, rotation vectors) relative to the start state, R = exp(x_r) R_start, so the Jacobian
  /// is the spin tangent times T_s(x_r) on the rotation columns (exact, quadratic convergence).
  bool kinsol(const VectorXd& f_ext, FemState& s, int& iterations, double& residual) {
    const auto& fs = m_.analysis.fem;
    const FemState s0 = s;
    auto state_of = [&](const VectorXd& x) {
      FemState t = s0;
      for (std::size_t v = 0; v < d_.n_vertices(); ++v) {
        Vector3d du, th;
        for (int c = 0; c < 3; ++c) {
          du[c] = x[sys_.dof(v, c)];
          th[c] = x[sys_.dof(v, 3 + c)];
        }
        t.u[v] += du;
        t.q[v] = (quat_exp(th) * s0.q[v]).normalized();
      }
      return t;
    };
    VectorXd f_int;
    auto residual_fn = [&](const VectorXd& x, VectorXd& F) {
      internal_force(state_of(x), f_int, false);
      F = free_only(f_int - f_ext);
      for (std::size_t i = 0; i < n_; ++i)
        if (sys_.constrained(static_cast<int>(i))) F[i] = x[i];
      return F.allFinite() ? 0 : 1;
    };
    auto setup_fn = [&](const VectorXd& x) {
      internal_force(state_of(x), f_int, true);
      for (std::size_t e = 0; e < d_.elements.size(); ++e) {
        const FemElement& el = d_.elements[e];
        for (int k = 0; k < 2; ++k) {
          const int v = k == 0 ? el.v1 : el.v2;
          Vector3d th;
          for (int c = 0; c < 3; ++c) th[c] = x[sys_.dof(v, 3 + c)];
          Ke_[e].middleCols<3>(6 * k + 3) = Ke_[e].middleCols<3>(6 * k + 3) * tangent_ts(th);
        }
      }
      try {
        factorize_tangent();
      } catch (const NumericalError&) {
        return 1;
      }
      ++stats_.iterations_total;
      return 0;
    };
    auto solve_fn = [&](const VectorXd& rhs, VectorXd& dx) {
      sys_.solve(rhs, dx);
      return dx.allFinite() ? 0 : 1;
    };
    VectorXd x = VectorXd::Zero(n_);
    const double f_scale = std::max(f_ext.lpNorm<Eigen::Infinity>(), 1e-300);
    try {
      iterations = static_cast<int>(DealiiSystem::kinsol_solve(x, residual_fn, setup_fn, solve_fn,
                                                                fs.newton_tolerance * f_scale,
                                                                static_cast<unsigned>(fs.max_iterations),
                                                                1e6 * (displacement_norm(s) + 1.0)));
    } catch (const std::exception& ex) {
      spdlog::debug("fem kinsol: {}", ex.what());
      return false;
    }
    s = state_of(x);
    internal_force(s, f_int, false);
    residual = free_only(f_ext - f_int).norm() / std::max(f_ext.norm(), f_int.norm());
    spdlog::debug("fem kinsol  iterations {}  |r|/|f| {:.3e}", iterations, residual);
    return std::isfinite(residual) && residual <= std::sqrt(fs.newton_tolerance);
  }

  double displacement_norm(const FemState& s) const {
    double n2 = 0;
    for (const auto& u : s.u) n2 += u.squaredNorm();
    double scale = 1e-300;
    for (const auto& x : d_.X) scale = std::max(scale, (x - d_.X[0]).norm());
    // plus a floor at 1e-3 of the model size: increments below tol * 1e-3 L are round-off of positions
    return std::sqrt(n2) + 1e-3 * scale * std::sqrt(static_cast<double>(s.u.size()));
  }

  /// Load control from factor lam0 to lam1 in `steps` increments; a failed increment is halved and the smaller
  /// increment kept, growing back x2 after easy steps (F7); below the floor (increment / 2^12) it fails.
  bool load_control(double lam0, double lam1, int steps, const VectorXd& f_ref, int& iterations,
                    double& residual) {
    double lam = lam0;
    const double dir = lam1 >= lam0 ? 1.0 : -1.0;
    StepMemory mem(std::abs(lam1 - lam0) / steps);
    const int easy = easy_iterations(m_.analysis.fem.max_iterations);
    iterations = 0;
    while (std::abs(lam1 - lam) > 1e-14 * std::max(1.0, std::abs(lam1))) {
      const double dlam = dir * std::min(mem.step(), std::abs(lam1 - lam));
      FemState trial = state_;
      set_prescribed_static(m_, d_, trial, lam + dlam);  // (F14) the prescribed DOFs at this load factor
      int it = 0;
      const bool ok = m_.analysis.fem.nonlinear_solver == model::FemSettings::NonlinearSolver::kinsol
                          ? kinsol(with_load_base((lam + dlam) * f_ref), trial, it, residual)
                          : newton(with_load_base((lam + dlam) * f_ref), trial, it, residual);
      iterations += it;
      if (ok) {
        state_ = trial;
        lam += dlam;
        ++stats_.steps;
        mem.succeed(it <= easy);
        spdlog::info("fem static  lambda {:.6g}  iterations {:2d}  residual {:.3e}", lam, it, residual);
      } else {
        ++stats_.cuts;
        if (!mem.fail()) {
          failure_message_ = fmt::format(
              "Newton did not converge at load factor {:.6g} (last converged {:.6g}, step {:.6g}): the step fell "
              "below the floor {:.6g} (the increment {:.6g} / 2^{}) after {} cuts in a row ({} at this level): {}",
              lam + dlam, lam, dlam, mem.floor(), mem.nominal(), StepMemory::kFloorHalvings,
              mem.failures_in_a_row(), mem.failures(),
              last_failure_.empty() ? std::string("(no failure detail)") : last_failure_);
          return false;
        }
        spdlog::warn("fem static  no convergence at lambda {:.6g}: step cut to {:.3g} (kept)", lam + dlam,
                     mem.step());
      }
    }
    return true;
  }

  /// Crisfield's spherical arc-length (psi = 0, cylindrical in displacements) from the committed state, up
  /// to load factor lam_target (or n_max steps). Records every converged step in `path` (lambda, state).
  /// The arc length dl is the Euclidean norm of the step's increment over all DOFs, translations in m and
  /// spins in rad (SI). Converged: relative residual <= newton_tolerance, or the corotational round-off floor
  /// of newton() (increment at round-off of the displacement and residual <= sqrt(tolerance)). A failed step
  /// is retried with half the arc length, kept and grown back x2 after easy steps (F7), down to dl / 2^12.
  bool arc_length(double lam_target, double dl, int n_max, std::vector<std::pair<double, FemState>>& path,
                  double& lam_out) {
    const auto& fs = m_.analysis.fem;
    const VectorXd f_ref = load_vector(nullptr);
    const int easy = easy_iterations(fs.max_iterations);
    double lam = lam_out;
    VectorXd f_int, dx_t, dx_r, prev_step = VectorXd::Zero(n_);
    StepMemory mem(dl);
    for (int step = 0; step < n_max; ++step) {
      bool converged = false;
      while (!converged) {
        const double ds = mem.step();
        FemState s = state_;
        double lam_s = lam, res = INFINITY;
        int it = 0;
        VectorXd Du;
        try {
          internal_force(s, f_int, true);
          factorize_tangent();
          sys_.solve(f_ref, dx_t);
          const double sign = prev_step.dot(dx_t) >= 0 ? 1.0 : -1.0;  // follow the path (Feng's criterion)
          const double dlam = sign * ds / dx_t.norm();
          Du = dlam * dx_t;  // accumulated increment of the step (spins summed as vectors)
          apply_increment(s, Du);
          lam_s = lam + dlam;
          for (it = 0; it <= fs.max_iterations; ++it) {
            internal_force(s, f_int, true);
            const VectorXd r = free_only(lam_s * f_ref - f_int);
            res = r.norm() / std::max({f_int.norm(), std::abs(lam_s) * f_ref.norm(), 1e-300});
            if (!std::isfinite(res)) {
              last_failure_ = "non-finite residual (" + largest_residual(r) + ")";
              break;
            }
            if (res <= fs.newton_tolerance) {
              converged = true;
              break;
            }
            if (it == fs.max_iterations) {
              last_failure_ = fmt::format("relative residual {:.3e} after {} iterations (tolerance {:.1e}), {}", res,
                                          it, fs.newton_tolerance, largest_residual(r));
              break;
            }
            factorize_tangent();
            sys_.solve(f_ref, dx_t);
            sys_.solve(r, dx_r);
            ++stats_.iterations_total;
            // |Du + dx_r + c dx_t|^2 = ds^2
            const VectorXd w = Du + dx_r;
            const double a1 = dx_t.squaredNorm(), a2 = 2 * dx_t.dot(w), a3 = w.squaredNorm() - ds * ds;
            const double disc = a2 * a2 - 4 * a1 * a3;
            if (!(disc >= 0)) {
              last_failure_ = fmt::format("no real root of the arc-length constraint (relative residual {:.3e} after "
                                          "{} iterations)", res, it);
              break;
            }
            const double c1 = (-a2 + std::sqrt(disc)) / (2 * a1), c2 = (-a2 - std::sqrt(disc)) / (2 * a1);
            // root with the smaller angle to the previous increment of the step
            const double d1 = Du.dot(w + c1 * dx_t), d2 = Du.dot(w + c2 * dx_t);
            const double c = d1 >= d2 ? c1 : c2;
            const VectorXd dx = dx_r + c * dx_t;
            apply_increment(s, dx);
            Du += dx;
            lam_s += c;
            // round-off floor of the corotational forces (EA eps / load), as in newton(): the increment is at
            // round-off of the displacement and the residual small
            if (dx.norm() <= fs.newton_tolerance * displacement_norm(s) && res <= std::sqrt(fs.newton_tolerance)) {
              converged = true;
              break;
            }
          }
        } catch (const NumericalError& ex) {
          last_failure_ = std::string("singular tangent: ") + ex.what();
        }
        if (converged) {
          state_ = s;
          lam = lam_s;
          prev_step = Du;
          ++stats_.steps;
          mem.succeed(it <= easy);
          path.emplace_back(lam, state_);
          spdlog::info("fem arc-length  step {:3d}  lambda {:.6g}  iterations {:2d}  arc length {:.3g}", step, lam, it,
                       ds);
        } else {
          ++stats_.cuts;
          if (!mem.fail()) {
            failure_message_ = fmt::format(
                "arc-length did not converge at step {} (last converged load factor {:.6g}, target {:.6g}; last "
                "attempt: load factor {:.6g}, arc length {:.6g} m and rad): the arc length fell below the floor "
                "{:.6g} (the arc length {:.6g} / 2^{}) after {} cuts in a row: {}",
                step, lam, lam_target, lam_s, ds, mem.floor(), mem.nominal(), StepMemory::kFloorHalvings,
                mem.failures_in_a_row(), last_failure_.empty() ? std::string("(no failure detail)") : last_failure_);
            lam_out = lam;
            return false;
          }
          spdlog::warn("fem arc-length  step {}: no convergence, arc length cut to {:.3g} (kept)", step, mem.step());
        }
      }
      if ((lam_target > 0 && lam >= lam_target) || (lam_target < 0 && lam <= lam_target)) break;
    }
    lam_out = lam;
    return true;
  }

  /// Current value of DOF `dof` (0..2 displacement [m], 3..5 rotation-vector component [rad]) at vertex v.
  double dof_value(const FemState& s, int v, int c) const {
    return c < 3 ? s.u[v][c] : quat_log(s.q[v])[c - 3];
  }

  /// Displacement control (F3): the component c of vertex v goes from its committed value to `target` in
  /// `steps` increments; the load factor is the extra unknown (bordered Newton: two solves with the tangent
  /// per iteration, K dx_r = r and K dx_t = f_ref, combined so that the controlled component hits the
  /// increment exactly). Step halving on failure. Rotations: the rotation-vector component (exact for a
  /// rotation about a fixed axis). Returns false with failure_message() set.
  bool displacement_control(int v, int c, double target, int steps, double& lam, int& iterations,
                            double& residual) {
    const auto& fs = m_.analysis.fem;
    const VectorXd f_ref = load_vector(nullptr);
    const int cd = sys_.dof(v, c);
    iterations = 0;
    double u0 = dof_value(state_, v, c);
    const double dir = target >= u0 ? 1.0 : -1.0;
    StepMemory mem(std::abs(target - u0) / std::max(1, steps));
    const int easy = easy_iterations(fs.max_iterations);
    VectorXd f_int, dx_t, dx_r;
    while (std::abs(target - u0) > 1e-14 * std::max(1.0, std::abs(target))) {
      const double du = dir * std::min(mem.step(), std::abs(target - u0));
      const double u1 = u0 + du;
      FemState s = state_;
      double lam_s = lam;
      bool converged = false;
      std::string why;
      int it_step = 0;
      for (int it = 0; it <= fs.max_iterations; it_step = ++it) {
        internal_force(s, f_int, true);
        const VectorXd r = free_only(lam_s * f_ref - f_int);
        const double gap = u1 - dof_value(s, v, c);
        residual = r.norm() / std::max({f_int.norm(), std::abs(lam_s) * f_ref.norm(), 1e-300});
        auto explain = [&] {
          why = fmt::format("relative residual {:.3e}, controlled-DOF gap {:.3e} after {} iterations, {}", residual,
                            gap, it, largest_residual(r));
        };
        if (!std::isfinite(residual)) {
          explain();
          break;
        }
        if (it > 0 && residual <= fs.newton_tolerance &&
            std::abs(gap) <= fs.newton_tolerance * std::max(std::abs(u1), displacement_norm(s))) {
          converged = true;
          break;
        }
        if (it == fs.max_iterations) {
          explain();
          break;
        }
        try {
          factorize_tangent();
        } catch (const NumericalError& ex) {
          why = ex.what();
          break;
        }
        sys_.solve(f_ref, dx_t);
        sys_.solve(r, dx_r);
        ++stats_.iterations_total;
        ++iterations;
        if (!(std::abs(dx_t[cd]) > 0)) {
          why = "the load does not move the controlled DOF (tangent response zero there)";
          break;
        }
        const double dlam = (gap - dx_r[cd]) / dx_t[cd];
        const VectorXd dx = dx_r + dlam * dx_t;
        apply_increment(s, dx);
        lam_s += dlam;
        // Round-off floor of the corotational forces (as newton()): the increment at round-off of the
        // displacement with a small residual is converged (the model file's control at 1e-9 stalled at 1e-8).
        if (it > 0 && dx.norm() <= fs.newton_tolerance * displacement_norm(s) &&
            residual <= std::sqrt(fs.newton_tolerance)) {
          internal_force(s, f_int, false);
          residual = free_only(lam_s * f_ref - f_int).norm() /
                     std::max({f_int.norm(), std::abs(lam_s) * f_ref.norm(), 1e-300});
          converged = std::isfinite(residual);
          break;
        }
      }
      if (converged) {
        state_ = s;
        lam = lam_s;
        u0 = u1;
        ++stats_.steps;
        mem.succeed(it_step <= easy);
        spdlog::info("fem displacement control  {} = {:.6g}  lambda {:.6g}", dof_name(cd), u1, lam);
      } else {
        ++stats_.cuts;
        if (!mem.fail()) {
          failure_message_ = fmt::format(
              "displacement control did not converge at {} = {:.6g} (last converged {:.6g}, load factor {:.6g}): "
              "the step fell below the floor {:.6g} after {} cuts in a row: {}",
              dof_name(cd), u1, u0, lam, mem.floor(), mem.failures_in_a_row(), why);
          return false;
        }
        spdlog::warn("fem displacement control: no convergence at {} = {:.6g}: step cut to {:.3g} (kept)",
                     dof_name(cd), u1, mem.step());
      }
    }
    return true;
  }

  // ---- mass ----

  void build_mass() {
    const bool lumped = m_.discretization.fem_mass == model::MassMatrix::lumped;
    Me_.resize(d_.elements.size());
    for (std::size_t e = 0; e < d_.elements.size(); ++e) {
      const FemElement& el = d_.elements[e];
      Me_[e] = lumped ? lumped_mass(el.ref.R0, el.rhoA, el.Iy, el.Iz, el.A, el.ref.L0)
                      : consistent_mass(el.ref.R0, el.rhoA, el.Iy, el.Iz, el.A, el.ref.L0);
    }
    Mv_.assign(d_.n_vertices(), Matrix6d::Zero());
    for (std::size_t v = 0; v < d_.n_vertices(); ++v) {
      Mv_[v].topLeftCorner<3, 3>() = d_.vertex_mass[v] * Matrix3d::Identity();
      Mv_[v].bottomRightCorner<3, 3>() = d_.vertex_inertia[v].asDiagonal();
    }
    std::vector<Eigen::Triplet<double>> t;
    for (std::size_t e = 0; e < d_.elements.size(); ++e) add_triplets(d_.elements[e], Me_[e], t);
    for (std::size_t v = 0; v < d_.n_vertices(); ++v)
      for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j)
          if (Mv_[v](i, j) != 0) t.emplace_back(sys_.dof(v, i), sys_.dof(v, j), Mv_[v](i, j));
    M_.resize(n_, n_);
    M_.setFromTriplets(t.begin(), t.end());
  }

  void add_triplets(const FemElement& el, const Matrix12d& K, std::vector<Eigen::Triplet<double>>& t) const {
    int idx[12];
    for (int c = 0; c < 6; ++c) {
      idx[c] = sys_.dof(el.v1, c);
      idx[6 + c] = sys_.dof(el.v2, c);
    }
    for (int i = 0; i < 12; ++i)
      for (int j = 0; j < 12; ++j)
        if (K(i, j) != 0) t.emplace_back(idx[i], idx[j], K(i, j));
  }

  /// The current element tangents Ke_ into K on the fixed pattern of all element blocks (pattern and the
  /// destination of every element entry computed on first use; no triplet sort per call). Entries are summed
  /// in the same order as tangent_sparse()'s triplets, so the values are bit-identical; the pattern may hold
  /// explicit zeros where tangent_sparse() has none (a matrix-vector product gives the same result).
  void tangent_sparse_fixed(Eigen::SparseMatrix<double>& K) {
    const std::size_t ne = d_.elements.size();
    if (block_dest_.size() != 144 * ne) {
      std::vector<Eigen::Triplet<double>> t;
      t.reserve(144 * ne);
      for (const FemElement& el : d_.elements) add_triplets(el, Matrix12d::Ones(), t);
      pattern_.resize(n_, n_);
      pattern_.setFromTriplets(t.begin(), t.end());
      pattern_.makeCompressed();
      block_dest_.resize(144 * ne);
      for (std::size_t k = 0; k < t.size(); ++k) {
        const int r = t[k].row(), c = t[k].col();
        const int* begin = pattern_.innerIndexPtr() + pattern_.outerIndexPtr()[c];
        const int* end = pattern_.innerIndexPtr() + pattern_.outerIndexPtr()[c + 1];
        block_dest_[k] = static_cast<int>(std::lower_bound(begin, end, r) - pattern_.innerIndexPtr());
      }
    }
    if (K.nonZeros() != pattern_.nonZeros() || K.rows() != pattern_.rows()) K = pattern_;
    double* val = K.valuePtr();
    std::fill(val, val + K.nonZeros(), 0.0);
    for (std::size_t e = 0; e < ne; ++e) {
      const int* dest = block_dest_.data() + 144 * e;
      const Matrix12d& Ke = Ke_[e];
      for (int i = 0; i < 12; ++i)
        for (int j = 0; j < 12; ++j)
          if (Ke(i, j) != 0) val[dest[12 * i + j]] += Ke(i, j);
    }
  }

  /// Sparse global matrix of the current element tangents Ke_.
  Eigen::SparseMatrix<double> tangent_sparse() const {
    std::vector<Eigen::Triplet<double>> t;
    for (std::size_t e = 0; e < d_.elements.size(); ++e) add_triplets(d_.elements[e], Ke_[e], t);
    Eigen::SparseMatrix<double> K(n_, n_);
    K.setFromTriplets(t.begin(), t.end());
    return K;
  }

  // ---- modal (F5) ----

  /// Modes about the undeformed state, or about `at` (a static equilibrium: the preloaded modal analysis, F12).
  json modal(int n_modes, const FemState* at = nullptr) {
    FemState s0;
    s0.reset(d_.n_vertices());
    if (at) s0 = *at;
    VectorXd f;
    internal_force(s0, f, true);
    PhaseTimer::Scope scope(sys_.timer(), "modal eigen-solve");
    const Eigen::SparseMatrix<double> K = tangent_sparse();
    std::vector<int> free, free_index(n_, -1);
    for (std::size_t i = 0; i < n_; ++i)
      if (!sys_.constrained(static_cast<int>(i))) {
        free_index[i] = static_cast<int>(free.size());
        free.push_back(static_cast<int>(i));
      }
    const int nf = static_cast<int>(free.size());
    // constraint-free matrices: P A P^T with the selection P (nf x n) of the free DOFs
    Eigen::SparseMatrix<double> P(nf, static_cast<Eigen::Index>(n_));
    {
      std::vector<Eigen::Triplet<double>> t;
      for (int i = 0; i < nf; ++i) t.emplace_back(i, free[i], 1.0);
      P.setFromTriplets(t.begin(), t.end());
    }
    Eigen::SparseMatrix<double> Kf = P * K * P.transpose();
    const Eigen::SparseMatrix<double> KfT = Kf.transpose();
    Kf = 0.5 * (Kf + KfT);
    const Eigen::SparseMatrix<double> Mf = P * M_ * P.transpose();
    // dsygv fails silently with a singular M, and shift-invert Lanczos needs M-norms: check M > 0 first.
    double min_diag = nf ? INFINITY : 0;
    for (int i = 0; i < nf; ++i) min_diag = std::min(min_diag, Mf.coeff(i, i));
    const Eigen::SimplicialLLT<Eigen::SparseMatrix<double>> llt(Mf);
    if (llt.info() != Eigen::Success || !(min_diag > 0))
      throw NumericalError(
          "fem_ref modal: the mass matrix on the free DOFs is not positive definite (a free DOF without "
          "mass or rotary inertia, e.g. density 0 or a massless node); refusing the eigen-solve");
    const bool arpack = eigen_solver_ == EigenSolver::arpack ||
                        (eigen_solver_ == EigenSolver::automatic && nf > kDenseEigenLimit);
    const int nm = std::min(n_modes, arpack ? nf - 2 : nf);
    Eigen::VectorXd lambda;
    Eigen::MatrixXd phi;
    if (arpack) {
      // ARPACK's tolerance is the relative accuracy of the Ritz values: 1e-14 leaves them within ~1e-12
      // of the dense LAPACK values.
      constexpr double kArpackTolerance = 1e-14;
      DealiiSystem::sparse_generalized_eigen(Kf, Mf, nm, kArpackTolerance, lambda, phi);
    } else {
      DealiiSystem::generalized_eigen(Eigen::MatrixXd(Kf), Eigen::MatrixXd(Mf), lambda, phi);
    }
    if (at && nm > 0 && lambda[0] < 0)  // F12: a negative omega^2 is an unstable preloaded state
      throw NumericalError(fmt::format(
          "fem_ref modal: the preloaded state is unstable (lowest eigenvalue omega^2 = {:.6g} rad^2/s^2 < 0): the "
          "static loads exceed a critical buckling load (memdem buckling gives the critical load factors)",
          lambda[0]));
    json out;
    std::vector<double> fr, per, om;
    json part = json::array(), eff = json::array(), shapes = json::array(), node_shapes = json::array();
    Eigen::MatrixXd r = Eigen::MatrixXd::Zero(nf, 3);
    for (int i = 0; i < nf; ++i) {
      const auto [v, c] = dof_owner_[free[i]];
      if (c < 3) r(i, c) = 1.0;
    }
    const Eigen::MatrixXd Mr = Mf * r;
    modes_.resize(nm);
    auto shape_at = [&](int k, int v) {
      Vector3d u = Vector3d::Zero();
      for (int c = 0; c < 3; ++c) {
        const int fi = free_index[sys_.dof(v, c)];
        if (fi >= 0) u[c] = phi(fi, k);
      }
      return u;
    };
    for (int k = 0; k < nm; ++k) {
      const double w = std::sqrt(std::max(0.0, lambda[k]));
      om.push_back(w);
      fr.push_back(w / (2 * M_PI));
      per.push_back(w > 0 ? 2 * M_PI / w : INFINITY);
      const VectorXd phik = phi.col(k);
      const double mk = phik.dot(Mf * phik);
      json g = json::array(), me = json::array();
      for (int c = 0; c < 3; ++c) {
        const double L = phik.dot(Mr.col(c));
        g.push_back(L / mk);
        me.push_back(L * L / mk);
      }
      part.push_back(g);
      eff.push_back(me);
      // translations of the M-normalised mode at the stations (Gamma_k phi_k at a station is the station's
      // modal static response to a unit ground acceleration times omega_k^2)
      json st = json::object();
      for (const auto& fs : d_.stations) {
        Vector3d u;
        if (fs.vertex >= 0) {
          u = shape_at(k, fs.vertex);
        } else {
          const FemElement& el = d_.elements[fs.element];
          u = (1 - fs.xi) * shape_at(k, el.v1) + fs.xi * shape_at(k, el.v2);
        }
        st[fs.name] = {u.x(), u.y(), u.z()};
      }
      shapes.push_back(st);
      json nd = json::array();  // translations at the model nodes (the points the DEM shares, C12)
      for (const int v : d_.node_vertex) {
        const Vector3d u = shape_at(k, v);
        nd.push_back({u.x(), u.y(), u.z()});
      }
      node_shapes.push_back(nd);
      modes_[k] = w;
    }
    out["node_shapes"] = node_shapes;
    out["frequencies_hz"] = fr;
    out["periods_s"] = per;
    out["omega_rad_s"] = om;
    out["participation"] = part;
    out["effective_mass"] = eff;
    out["station_shapes"] = shapes;
    out["eigen_solver"] = arpack ? "arpack shift-invert (sigma = 0), UMFPACK" : "lapack dsygv (dense)";
    out["free_dofs"] = nf;
    out["mass_matrix"] = m_.discretization.fem_mass == model::MassMatrix::lumped ? "lumped" : "consistent";
    out["total_mass_kg"] = json::array({r.col(0).dot(Mr.col(0)), r.col(1).dot(Mr.col(1)), r.col(2).dot(Mr.col(2))});
    return out;
  }

  // ---- linearised buckling (F11) ----

  /// Critical load factors and buckling modes of (K_0 + lambda K_G) phi = 0 (F11), K_G = dK_T/dlambda at
  /// lambda = 0 along the linear prebuckling path u = lambda K_0^{-1} f (central difference of the
  /// corotational tangent at +-lambda0, exact to O(lambda0^2)); f the model's static loads at factor 1.
  json buckling(int n_modes) {
    const std::string file = m_.source_file.empty() ? "<model>" : m_.source_file;
    const VectorXd f = free_only(load_vector(nullptr));
    if (!(f.norm() > 0))
      throw InputError(file, "loads", "buckling needs a reference load on a free DOF (the static loads are zero "
                                      "or act on supports only)");
    FemState s0;
    s0.reset(d_.n_vertices());
    VectorXd fi, u;
    internal_force(s0, fi, true);
    PhaseTimer::Scope scope(sys_.timer(), "buckling (tangents and eigen-solve)");
    const Eigen::SparseMatrix<double> K0 = tangent_sparse();
    factorize_tangent();
    sys_.solve(f, u);
    double umax = 0, rmax = 0, lmin = INFINITY;
    for (std::size_t v = 0; v < d_.n_vertices(); ++v)
      for (int c = 0; c < 3; ++c) {
        umax = std::max(umax, std::abs(u[sys_.dof(static_cast<int>(v), c)]));
        rmax = std::max(rmax, std::abs(u[sys_.dof(static_cast<int>(v), 3 + c)]));
      }
    for (const FemElement& el : d_.elements) lmin = std::min(lmin, el.ref.L0);
    // lambda0 moves the prebuckling state by kStep of the shortest element (rotations by kStep rad): the
    // central difference's truncation (kStep^2 ~ 1e-10) and round-off (eps EA / (lambda0 N) ~ 1e-11) are small
    constexpr double kStep = 1e-5;
    const double lam0 = kStep / std::max(umax / lmin, rmax);
    FemState sp = s0, sm = s0;
    apply_increment(sp, u, lam0);
    apply_increment(sm, u, -lam0);
    internal_force(sp, fi, true);
    const Eigen::SparseMatrix<double> Kp = tangent_sparse();
    internal_force(sm, fi, true);
    const Eigen::SparseMatrix<double> Km = tangent_sparse();
    const Eigen::SparseMatrix<double> KG = (Kp - Km) * (0.5 / lam0);
    std::vector<int> free, free_index(n_, -1);
    for (std::size_t i = 0; i < n_; ++i)
      if (!sys_.constrained(static_cast<int>(i))) {
        free_index[i] = static_cast<int>(free.size());
        free.push_back(static_cast<int>(i));
      }
    const int nf = static_cast<int>(free.size());
    Eigen::SparseMatrix<double> P(nf, static_cast<Eigen::Index>(n_));
    {
      std::vector<Eigen::Triplet<double>> t;
      for (int i = 0; i < nf; ++i) t.emplace_back(i, free[i], 1.0);
      P.setFromTriplets(t.begin(), t.end());
    }
    auto on_free = [&](const Eigen::SparseMatrix<double>& A, double* asym) {
      const Eigen::SparseMatrix<double> Af = P * A * P.transpose();
      const Eigen::SparseMatrix<double> AfT = Af.transpose();
      if (asym) *asym = (Af - AfT).norm() / std::max(Af.norm(), 1e-300);
      return Eigen::SparseMatrix<double>(0.5 * (Af + AfT));
    };
    double asym0 = 0, asymG = 0;
    const Eigen::SparseMatrix<double> K0f = on_free(K0, &asym0), KGf = on_free(KG, &asymG);
    const bool arpack = eigen_solver_ == EigenSolver::arpack ||
                        (eigen_solver_ == EigenSolver::automatic && nf > kDenseEigenLimit);
    const BucklingModes bm = solve_buckling(K0f, KGf, std::min(n_modes, arpack ? nf - 2 : nf), arpack);
    json out;
    std::vector<double> lf(bm.load_factors.data(), bm.load_factors.data() + bm.load_factors.size());
    out["load_factors"] = lf;
    out["critical_load_factor"] = lf.empty() ? json(nullptr) : json(lf.front());
    json shapes = json::array();
    for (Eigen::Index k = 0; k < bm.shapes.cols(); ++k) {
      auto shape_at = [&](int v) {
        Vector3d w = Vector3d::Zero();
        for (int c = 0; c < 3; ++c) {
          const int fi_ = free_index[sys_.dof(v, c)];
          if (fi_ >= 0) w[c] = bm.shapes(fi_, k);
        }
        return w;
      };
      double scale = 0;  // translations scaled to the largest vertex translation = 1
      for (std::size_t v = 0; v < d_.n_vertices(); ++v) scale = std::max(scale, shape_at(static_cast<int>(v)).norm());
      if (!(scale > 0)) scale = 1;
      json st = json::object();
      for (const auto& fs : d_.stations) {
        Vector3d w;
        if (fs.vertex >= 0) {
          w = shape_at(fs.vertex);
        } else {
          const FemElement& el = d_.elements[fs.element];
          w = (1 - fs.xi) * shape_at(el.v1) + fs.xi * shape_at(el.v2);
        }
        w /= scale;
        st[fs.name] = {w.x(), w.y(), w.z()};
      }
      shapes.push_back(st);
    }
    out["station_shapes"] = shapes;
    out["eigen_solver"] = bm.solver;
    out["free_dofs"] = nf;
    out["geometric_stiffness"] =
        "dK_T/dlambda at lambda = 0 along the linear prebuckling path (central difference of the corotational "
        "tangent, F11)";
    out["difference_load_factor"] = lam0;
    out["tangent_asymmetry"] = {{"K0", asym0}, {"KG", asymG}};
    return out;
  }

  // ---- stations and outputs ----

  struct StationValue {
    Vector3d X, u, rot;
  };
  StationValue station(const FemStation& st, const FemState& s) const {
    StationValue out;
    if (st.vertex >= 0) {
      out.X = d_.X[st.vertex];
      out.u = s.u[st.vertex];
      out.rot = quat_log(s.q[st.vertex]);
    } else {
      const FemElement& el = d_.elements[st.element];
      const double xi = st.xi;
      out.X = (1 - xi) * d_.X[el.v1] + xi * d_.X[el.v2];
      out.u = (1 - xi) * s.u[el.v1] + xi * s.u[el.v2];
      out.rot = quat_log(s.q[el.v1].slerp(xi, s.q[el.v2]));
    }
    return out;
  }

  json stations_json(const FemState& s) const {
    json j = json::object();
    for (const auto& st : d_.stations) {
      const StationValue v = station(st, s);
      const Vector3d x = v.X + v.u;
      j[st.name] = {{"position", {x.x(), x.y(), x.z()}},
                    {"displacement", {v.u.x(), v.u.y(), v.u.z()}},
                    {"rotation", {v.rot.x(), v.rot.y(), v.rot.z()}}};
    }
    return j;
  }

  std::vector<std::string> history_columns() const {
    std::vector<std::string> c{"time_s"};
    for (const auto& st : d_.stations)
      for (const char* q : {"ux_m", "uy_m", "uz_m", "rx_rad", "ry_rad", "rz_rad", "x_m", "y_m", "z_m"})
        c.push_back(st.name + "." + q);
    return c;
  }
  std::vector<double> history_row(double t, const FemState& s) const {
    std::vector<double> row{t};
    for (const auto& st : d_.stations) {
      const StationValue v = station(st, s);
      const Vector3d x = v.X + v.u;
      for (int c = 0; c < 3; ++c) row.push_back(v.u[c]);
      for (int c = 0; c < 3; ++c) row.push_back(v.rot[c]);
      for (int c = 0; c < 3; ++c) row.push_back(x[c]);
    }
    return row;
  }

  void write_vtk(model::VtkSeriesWriter& w, double t, const FemState& s) const {
    const std::size_t nv = d_.n_vertices();
    Eigen::Matrix3Xd pts(3, nv), disp(3, nv), rot(3, nv);
    for (std::size_t v = 0; v < nv; ++v) {
      pts.col(v) = d_.X[v] + s.u[v];
      disp.col(v) = s.u[v];
      rot.col(v) = quat_log(s.q[v]);
    }
    Eigen::Matrix2Xi lines(2, d_.elements.size());
    VectorXd axial(d_.elements.size());
    for (std::size_t e = 0; e < d_.elements.size(); ++e) {
      const FemElement& el = d_.elements[e];
      lines(0, e) = el.v1;
      lines(1, e) = el.v2;
      const BeamState bs{el.ref.X1 + s.u[el.v1], el.ref.X2 + s.u[el.v2], s.q[el.v1].toRotationMatrix(),
                         s.q[el.v2].toRotationMatrix()};
      Vector12d f;
      BeamLocal loc;
      beam_internal_force(el.ref, el.stiffness, bs, f, nullptr, &loc);
      axial[e] = loc.f_l[0];
    }
    const Eigen::Matrix<double, 6, Eigen::Dynamic> sf = element_centre_forces(d_, s);  // signed (F9)
    std::vector<VectorXd> comp(6);
    for (int c = 0; c < 6; ++c) comp[c] = sf.row(c).transpose();
    w.write(t, pts, lines, {model::VtkField("displacement_m", disp), model::VtkField("rotation_rad", rot)},
            {model::VtkField("axial_force_N", axial), model::VtkField(model::kSectionForceNames[0], comp[0]),
             model::VtkField(model::kSectionForceNames[1], comp[1]), model::VtkField(model::kSectionForceNames[2], comp[2]),
             model::VtkField(model::kSectionForceNames[3], comp[3]), model::VtkField(model::kSectionForceNames[4], comp[4]),
             model::VtkField(model::kSectionForceNames[5], comp[5])});
  }

  const std::vector<double>& mode_omegas() const { return modes_; }
  const Eigen::SparseMatrix<double>& mass() const { return M_; }
  std::vector<Matrix12d>& element_tangents() { return Ke_; }
  const std::vector<Matrix12d>& element_masses() const { return Me_; }
  const std::vector<Matrix6d>& vertex_masses() const { return Mv_; }
  const model::Model& model() const { return m_; }

 private:
  const model::Model& m_;
  FemDiscretization d_;
  DealiiSystem sys_;
  std::size_t n_ = 0;
  FemState state_;
  std::vector<Matrix12d> Ke_, Me_;
  std::vector<Vector12d> fe_;
  Eigen::SparseMatrix<double> pattern_;  ///< all element blocks (tangent_sparse_fixed)
  std::vector<int> block_dest_;          ///< element e, entry (i, j) -> index in pattern_'s values
  std::vector<Matrix3d> Rv_;  ///< nodal rotation matrices of the state of the last internal_force call
  std::vector<Matrix6d> Mv_;
  Eigen::SparseMatrix<double> M_;
  std::vector<double> modes_;
  NewtonStats stats_;
  std::vector<std::pair<int, int>> dof_owner_;  ///< global DOF -> (vertex, component)
  std::vector<int> vertex_member_;
  EigenSolver eigen_solver_ = EigenSolver::automatic;
  std::string last_failure_;     ///< why the last Newton solve failed
  std::string failure_message_;  ///< why the analysis failed for good (load level, DOF)

 public:
  /// (R10) loads held under load_control's levels: f = load_base + lambda f_ref (the permanent loads after the
  /// pre-load; zero otherwise).
  VectorXd load_base_ = VectorXd::Zero(0);
  void set_load_base(const VectorXd& f) { load_base_ = f; }
  VectorXd with_load_base(const VectorXd& f) const { return load_base_.size() ? VectorXd(load_base_ + f) : f; }
  const std::string& failure_message() const { return failure_message_; }
  void set_failure_message(std::string m) { failure_message_ = std::move(m); }
  void set_last_failure(std::string m) { last_failure_ = std::move(m); }
};

/// The global DOF index function of the analysis (for the member-force outputs, F9).
DofIndex dof_index(const FemAnalysis& a) {
  return [&a](int v, int c) { return a.sys().dof(v, c); };
}

#include "dynamics.inc"

json base_summary(const model::Model& m, FemAnalysis& a, const char* analysis) {
  json s;
  s["solver"] = "fem";
  s["model"] = m.name;
  s["analysis"] = analysis;
  s["n_nodes"] = a.disc().n_vertices();
  s["n_elements"] = a.disc().elements.size();
  s["n_dofs"] = a.n_dofs();
  s["settings"] = {
      {"beam_theory", m.discretization.beam_theory == model::BeamTheory::timoshenko ? "timoshenko"
                                                                                      : "euler_bernoulli"},
      {"mass", m.discretization.fem_mass == model::MassMatrix::lumped ? "lumped" : "consistent"},
      {"newton_tolerance", m.analysis.fem.newton_tolerance},
      {"max_iterations", m.analysis.fem.max_iterations},
      {"load_steps", m.analysis.fem.load_steps},
      {"element", "corotational Battini-Pacoste 2002, linear local element"},
      {"rotations", "unit quaternion per node, multiplicative spin updates"}};
  return s;
}

void finish(json& s, FemAnalysis& a, std::chrono::steady_clock::time_point t0, const model::RunFolder* folder) {
  s["newton"] = {{"iterations_total", a.stats().iterations_total},
                 {"steps", a.stats().steps},
                 {"cuts", a.stats().cuts}};
  s["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  json prof = json::object();
  double timed = 0;
  for (const auto& [phase, calls, wall, cpu] : a.timer().summary()) {
    prof[phase] = {{"calls", calls}, {"wall_s", wall}, {"cpu_s", cpu}};
    timed += wall;
    spdlog::info("fem profile  {:<28s} {:8d} calls {:10.4f} s wall {:10.4f} s CPU", phase, calls, wall, cpu);
  }
  prof["other_s"] = s["wall_time_s"].get<double>() - timed;
  s["profile"] = prof;
  if (folder) folder->write_summary(s);
}

/// What a FEM summary records of the run's inputs beyond base_summary: the model file, the resolved ground
/// motion, the thread count (deal.II assembly and UMFPACK on one thread, BLAS pinned: runtime.cpp).
void record_inputs(const model::Model& m, json& s) {
  s["model_file"] = m.source_file;
  s["threads"] = 1;
  if (!m.ground_motions.empty())
    s["ground_motion"] =
        model::ground_motion_summary(m, m.analysis.type == model::AnalysisType::dynamic ? m.analysis.duration : 0.0);
}

/// Runs `body` with the summary kept in the run folder: "interrupted" (SIGINT / SIGTERM) and "failed" (an I/O
/// error such as a full disk) are recorded before the exception goes on to the CLI (exit 130 / 143, 1).
template <class Body>
void run_guarded(json& s, FemAnalysis& a, std::chrono::steady_clock::time_point t0, const model::RunFolder* folder,
                 Body&& body) {
  try {
    body();
  } catch (const Interrupted& e) {
    s["status"] = "interrupted";
    s["message"] = e.what();
    finish(s, a, t0, folder);
    throw;
  } catch (const InputError&) {
    throw;  // found before any result (displacement control's DOF): the "running" summary says nothing ran
  } catch (const std::exception& e) {
    s["status"] = "failed";
    s["message"] = e.what();
    try {
      finish(s, a, t0, folder);
    } catch (const std::exception&) {
    }
    throw;
  }
}

json run_static(const model::Model& m, FemAnalysis& a, const std::filesystem::path& dir, json& s,
                const std::optional<DisplacementControl>& dc) {
  // (R10) permanent loads first (the level of load factor 0), then load_factors x the variable loads.
  const bool permanent = model::has_permanent_loads(m);
  if (permanent && dc)
    throw InputError(m.source_file.empty() ? "<model>" : m.source_file, "gravity",
                     "displacement control with permanent loads (gravity, permanent loads) is not supported "
                     "(expected a model without them, or load control)");
  const VectorXd f_ref = a.load_vector(nullptr, permanent ? LoadSelect::variable : LoadSelect::all);
  MemberForceOutputs forces(m, a.disc(), dof_index(a), dir, false);
  // (F9) member forces, reactions and the equilibrium check of the level just reached, into its summary block
  auto level_forces = [&](json& level, double lam) {
    VectorXd f_int;
    a.internal_force(a.state(), f_int, false);
    VectorXd f_springs = VectorXd::Zero(f_int.size());
    add_support_springs(m, a.disc(), a.sys(), a.state(), f_springs, nullptr);
    const json block = forces.static_level(lam, a.state(), f_int, a.with_load_base(lam * f_ref), f_springs);
    for (const auto& [k, v] : block.items()) level[k] = v;
  };
  std::unique_ptr<model::HistoryWriter> hist;
  std::unique_ptr<model::VtkSeriesWriter> vtk;
  if (!dir.empty()) {
    hist = std::make_unique<model::HistoryWriter>(dir / "history.csv", a.history_columns());
    if (!permanent) hist->write_row(a.history_row(0.0, a.state()));
    if (m.output.vtk_interval > 0)
      vtk = std::make_unique<model::VtkSeriesWriter>(dir, "fem", model::VtkSeriesWriter::Format::unstructured);
  }
  json levels = json::array();
  double lam0 = 0;
  bool all_ok = true;
  const auto& fs = m.analysis.fem;
  if (permanent) {
    int it = 0;
    double res = 0;
    all_ok = a.load_control(0.0, 1.0, fs.load_steps, a.load_vector(nullptr, LoadSelect::permanent), it, res);
    levels.push_back({{"load_factor", 0.0}, {"permanent", true}, {"converged", all_ok}, {"iterations", it},
                      {"residual", res}, {"stations", a.stations_json(a.state())}});
    if (hist) hist->write_row(a.history_row(0.0, a.state()));
    if (vtk) a.write_vtk(*vtk, 0.0, a.state());
    a.set_load_base(a.load_vector(nullptr, LoadSelect::permanent));
    level_forces(levels.back(), 0.0);  // (F9) the permanent level: load_base + 0 x f_ref
    if (!all_ok || !model::has_variable_loads(m)) {
      s["static"] = {{"levels", levels}};
      s["status"] = all_ok ? "ok" : "failed";
      s["message"] = all_ok ? "" : "static pre-load under the permanent loads (R10): " + a.failure_message();
      return s;
    }
  }
  if (dc) {
    const std::string file = m.source_file.empty() ? "<model>" : m.source_file;
    if (dc->node < 0 || dc->node >= static_cast<int>(m.n_nodes()))
      throw InputError(file, "displacement_control.node", "node index " + std::to_string(dc->node) +
                                                              " out of range [0, " + std::to_string(m.n_nodes()) + ")");
    if (dc->dof < 0 || dc->dof > 5)
      throw InputError(file, "displacement_control.dof", std::to_string(dc->dof) + " is not in 0..5 (ux..rz)");
    const int v = a.disc().node_vertex[dc->node];
    if (a.sys().constrained(a.sys().dof(v, dc->dof)))
      throw InputError(file, "displacement_control", "the controlled DOF " + a.dof_name(a.sys().dof(v, dc->dof)) +
                                                         " is a support (fixed)");
    if (a.load_vector(nullptr).norm() == 0)
      throw InputError(file, "loads", "displacement control needs a reference load (all loads are zero)");
    double lam = 0;
    for (double target : dc->values) {
      model::check_stop_lazy([&] { return "at load factor " + std::to_string(lam) + " (displacement control)"; });
      int it = 0;
      double res = 0;
      const bool ok = a.displacement_control(v, dc->dof, target, dc->steps, lam, it, res);
      levels.push_back({{"load_factor", lam}, {"prescribed", target}, {"controlled_dof", a.dof_name(a.sys().dof(v, dc->dof))},
                        {"converged", ok}, {"iterations", it}, {"residual", res},
                        {"stations", a.stations_json(a.state())}});
      level_forces(levels.back(), lam);
      if (hist) hist->write_row(a.history_row(lam, a.state()));
      if (vtk) a.write_vtk(*vtk, lam, a.state());
      all_ok = all_ok && ok;
      if (!ok) break;
    }
    s["static"] = {{"levels", levels}, {"control", "displacement"}};
    s["status"] = all_ok ? "ok" : "failed";
    s["message"] = all_ok ? "" : a.failure_message();
    return s;
  }
  if (fs.path_following == model::FemSettings::PathFollowing::arc_length) {
    // Crisfield arc-length to each level in turn; the level's state is interpolated between the bracketing
    // converged steps (linear in lambda) and then corrected by load-controlled Newton.
    double lam = 0;
    std::vector<std::pair<double, FemState>> path;
    const double dl = fs.arc_length ? *fs.arc_length : 0.0;
    for (double target : m.analysis.load_factors) {
      if (model::stop_signal() != 0) {
        s["static"] = {{"levels", levels}};
        s["load_factor_reached"] = lam;
        model::check_stop("after load factor " + std::to_string(lam) + " (arc length)");
      }
      double step = dl;
      if (!(step > 0)) {  // default: the linear displacement of the level over load_steps
        VectorXd f_int, dx;
        a.internal_force(a.state(), f_int, true);
        a.factorize_tangent();
        a.sys().solve(f_ref, dx);
        step = std::abs(target - lam) * dx.norm() / std::max(1, fs.load_steps);
      }
      const bool ok = a.arc_length(target, step, 100000, path, lam);
      int it = 0;
      double res = 0;
      const bool ok2 = ok && a.load_control(lam, target, 1, f_ref, it, res);
      lam = target;
      levels.push_back({{"load_factor", target}, {"converged", ok2}, {"iterations", it}, {"residual", res},
                        {"stations", a.stations_json(a.state())}});
      level_forces(levels.back(), target);
      all_ok = all_ok && ok2;
      if (hist) hist->write_row(a.history_row(target, a.state()));
      if (vtk) a.write_vtk(*vtk, target, a.state());
      if (!ok2) break;
    }
    json p = json::array();
    for (const auto& [l, st] : path) p.push_back({{"load_factor", l}, {"stations", a.stations_json(st)}});
    s["static_path"] = p;
  } else {
    for (double lam1 : m.analysis.load_factors) {
      // SIGINT / SIGTERM: stop between load levels (the converged ones are written already).
      if (model::stop_signal() != 0) {
        s["static"] = {{"levels", levels}};
        s["load_factor_reached"] = lam0;
        model::check_stop("after load factor " + std::to_string(lam0) + ", before the level to " +
                          std::to_string(lam1));
      }
      int it = 0;
      double res = 0;
      const bool ok = a.load_control(lam0, lam1, fs.load_steps, f_ref, it, res);
      levels.push_back({{"load_factor", lam1}, {"converged", ok}, {"iterations", it}, {"residual", res},
                        {"stations", a.stations_json(a.state())}});
      level_forces(levels.back(), lam1);
      if (hist) hist->write_row(a.history_row(lam1, a.state()));
      if (vtk) a.write_vtk(*vtk, lam1, a.state());
      all_ok = all_ok && ok;
      if (!ok) break;
      lam0 = lam1;
    }
  }
  s["static"] = {{"levels", levels}};
  s["status"] = all_ok ? "ok" : "failed";
  s["message"] = all_ok ? ""
                 : a.failure_message().empty() ? "Newton did not converge after repeated step cuts: " + a.last_failure()
                                               : a.failure_message();
  return s;
}

/// analysis.fem.displacement_control of the model file (F14) as RunOptions' displacement control.
std::optional<DisplacementControl> from_model(const std::optional<model::FemSettings::DisplacementControl>& d) {
  if (!d) return std::nullopt;
  return DisplacementControl{d->node, d->dof, d->values, d->steps};
}

}  // namespace

void check_input(const model::Model& m) {
  const std::string file = m.source_file.empty() ? "<model>" : m.source_file;
  std::vector<Problem> problems;
  const auto& fs = m.analysis.fem;
  if (m.analysis.type == model::AnalysisType::dynamic) {
    if (m.discretization.fem_mass == model::MassMatrix::consistent)
      problems.push_back({file, "discretization.fem.mass",
                          "\"consistent\" is not supported in a dynamic analysis (value \"consistent\"; expected "
                          "\"lumped\"): the FEM applies the consistent matrix as a constant matrix on the "
                          "accelerations, a small-rotation form that gives wrong inertia forces once the elements "
                          "rotate (on the 45-degree bend's step load the tip history leaves the lumped one by 5 to 9 % of "
                          "the peak in translation, 33 % in rotation); \"lumped\" has exact rigid-body "
                          "inertia (D1-D2). \"consistent\" stays available for modal analyses"});
    const bool from_output = m.output.history_interval > 0;
    const double h = history_interval(m);
    const double rows = OutputSchedule::count(h, m.analysis.duration);
    if (!(rows <= kMaxHistoryRows))
      problems.push_back({file, from_output ? "output.history_interval" : "analysis.output_interval",
                          fmt::format("gives {:.6g} history rows over the duration {:.6g} s (value {:.6g} s; expected "
                                      ">= {:.6g} s, at most {:.0e} rows)",
                                      rows, m.analysis.duration, h, m.analysis.duration / (kMaxHistoryRows - 1),
                                      kMaxHistoryRows)});
    if (m.output.vtk_interval > 0) {
      const double snaps = OutputSchedule::count(m.output.vtk_interval, m.analysis.duration);
      if (!(snaps <= kMaxVtkSnapshots))
        problems.push_back({file, "output.vtk_interval",
                            fmt::format("gives {:.6g} VTK snapshots over the duration {:.6g} s (value {:.6g} s; "
                                        "expected >= {:.6g} s, at most {:.0e} snapshots)",
                                        snaps, m.analysis.duration, m.output.vtk_interval,
                                        m.analysis.duration / (kMaxVtkSnapshots - 1), kMaxVtkSnapshots)});
    }
  }
  if (m.analysis.type == model::AnalysisType::static_ &&
      fs.path_following == model::FemSettings::PathFollowing::arc_length && model::has_permanent_loads(m))
    problems.push_back({file, "analysis.fem.path_following",
                        "\"arc_length\" with permanent loads (gravity, permanent loads) is not supported (value "
                        "\"arc_length\"; expected \"load\": the pre-load R10 is load-controlled)"});
  if (m.analysis.type == model::AnalysisType::static_ &&
      fs.path_following == model::FemSettings::PathFollowing::arc_length &&
      fs.nonlinear_solver == model::FemSettings::NonlinearSolver::kinsol)
    problems.push_back({file, "analysis.fem.nonlinear_solver",
                        "\"kinsol\" with path_following \"arc_length\" is not supported (value \"kinsol\"; expected "
                        "\"newton\"): KINSOL solves F(x) = 0 at a fixed load, the arc-length step needs the "
                        "bordered constraint the built-in Newton solves"});
  if (!problems.empty()) throw InputError(std::move(problems));
}

nlohmann::json run(const model::Model& m, const RunOptions& options) {
  check_input(m);
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = PhaseTimer::cpu_now();
  FemAnalysis a(m);
  a.timer().add("set-up (discretisation, deal.II mesh and DoFs, sparsity, mass)",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                PhaseTimer::cpu_now() - cpu0);
  a.set_eigen_solver(options.eigen_solver);
  const std::filesystem::path dir = options.out_dir.empty() ? std::filesystem::path() : options.out_dir / "fem";
  const char* kind = m.analysis.type == model::AnalysisType::static_ ? "static"
                     : m.analysis.type == model::AnalysisType::modal ? "modal"
                                                                      : "dynamic";
  json s = base_summary(m, a, kind);
  record_inputs(m, s);
  s["status"] = "running";
  s["message"] = "";
  std::optional<model::RunFolder> folder;  // lock, stale outputs removed, "running" summary
  if (!dir.empty()) folder.emplace(dir, s);
  const model::RunFolder* f = folder ? &*folder : nullptr;
  run_guarded(s, a, t0, f, [&] {
    switch (m.analysis.type) {
      case model::AnalysisType::static_:
        run_static(m, a, dir, s, options.displacement_control ? options.displacement_control
                                                              : from_model(m.analysis.fem.displacement_control));
        break;
      case model::AnalysisType::modal:
        s["modal"] = a.modal(m.analysis.n_modes);
        s["status"] = "ok";
        s["message"] = "";
        break;
      case model::AnalysisType::dynamic:
        run_dynamic(m, a, dir, s);
        break;
    }
  });
  finish(s, a, t0, f);
  if (s["status"] != "ok") {
    throw NumericalError("fem_ref: " + s["message"].get<std::string>() +
                         (dir.empty() ? std::string() : " (outputs so far in " + dir.string() + ")"));
  }
  return s;
}

namespace {
json modal_at(const model::Model& m, int n_modes, const RunOptions& options, bool preload);
}  // namespace

nlohmann::json modal(const model::Model& m, int n_modes, const RunOptions& options) {
  return modal_at(m, n_modes, options, false);
}

nlohmann::json modal_preloaded(const model::Model& m, int n_modes, const RunOptions& options) {
  return modal_at(m, n_modes, options, true);
}

namespace {
json modal_at(const model::Model& m, int n_modes, const RunOptions& options, bool preload) {
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = PhaseTimer::cpu_now();
  FemAnalysis a(m);
  a.timer().add("set-up (discretisation, deal.II mesh and DoFs, sparsity, mass)",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                PhaseTimer::cpu_now() - cpu0);
  a.set_eigen_solver(options.eigen_solver);
  json s = base_summary(m, a, "modal");
  record_inputs(m, s);
  s["status"] = "running";
  s["message"] = "";
  const std::filesystem::path dir = options.out_dir.empty() ? std::filesystem::path() : options.out_dir / "modal";
  std::optional<model::RunFolder> folder;
  if (!dir.empty()) folder.emplace(dir, s);
  const model::RunFolder* f = folder ? &*folder : nullptr;
  run_guarded(s, a, t0, f, [&] {
    if (preload) {  // F12: about the static equilibrium under the loads at factor 1
      int it = 0;
      double res = 0;
      const VectorXd f_ref = a.load_vector(nullptr);
      if (!a.load_control(0.0, 1.0, std::max(1, m.analysis.fem.load_steps), f_ref, it, res))
        throw NumericalError("fem_ref modal: the preload (the static loads at factor 1) did not converge: " +
                             (a.failure_message().empty() ? a.last_failure() : a.failure_message()));
      s["preload"] = {{"load_factor", 1.0}, {"iterations", it}, {"residual", res},
                      {"stations", a.stations_json(a.state())}};
      s["modal"] = a.modal(n_modes, &a.state());
    } else {
      s["modal"] = a.modal(n_modes);
    }
    s["status"] = "ok";
  });
  finish(s, a, t0, f);
  return s;
}
}  // namespace

nlohmann::json buckling(const model::Model& m, int n_modes, const RunOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  FemAnalysis a(m);
  a.set_eigen_solver(options.eigen_solver);
  json s = base_summary(m, a, "buckling");
  record_inputs(m, s);
  s["status"] = "running";
  s["message"] = "";
  const std::filesystem::path dir = options.out_dir.empty() ? std::filesystem::path() : options.out_dir / "buckling";
  std::optional<model::RunFolder> folder;
  if (!dir.empty()) folder.emplace(dir, s);
  const model::RunFolder* f = folder ? &*folder : nullptr;
  run_guarded(s, a, t0, f, [&] {
    s["buckling"] = a.buckling(n_modes);
    s["status"] = "ok";
  });
  finish(s, a, t0, f);
  return s;
}

}  // namespace memdem::fem_ref
