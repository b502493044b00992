/// Static analysis of the DEM (THEORY 1.7, R1-R8). See dem/static_relaxation.h.

#include "dem/static_relaxation.h"

#include <spdlog/spdlog.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "dem/block_ldlt.h"
#include "dem/bond_law.h"
#include "dem/stable_step.h"
#include "dem/system.h"
#include "model/errors.h"

namespace memdem::dem {

namespace {

using Clock = std::chrono::steady_clock;
using Mat6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Block = BlockLDLT::Block;

/// Explicit solvers, mass scaling: scaled mass = this factor x the particle's Gershgorin row sum of |K|
/// (dt = 1), so omega_max^2 <= 1/factor, omega_max <= 1.42 < 2, leaving room for the damping (D13, xi <= 0.35).
constexpr double kMassScale = 0.5;
/// Explicit solvers: the relaxation damping c is capped at this / dt (keeps the damped step stable, D13).
constexpr double kMaxRelaxationDamping = 0.5;
/// Default analysis.dem.static_max_steps: iterations of the preconditioned solver (a level of the paper's
/// examples takes 3-60), explicit steps of the others (the value of 475f249).
constexpr long kDefaultIterations = 1000;
constexpr long kDefaultExplicitSteps = 2000000;
/// Progress lines at most this often [s of wall time].
constexpr double kProgressInterval = 5.0;
/// K_f not positive definite (a mechanism, a part without support, round-off of a near-singular structure):
/// shifts sigma diag(K_f) tried in turn (R2), then failure.
constexpr double kFirstShift = 1e-12, kShiftGrowth = 100, kLastShift = 1e-2;
/// Anderson least squares (R4): eigenvalues of the Gram matrix below this fraction of the largest are
/// dropped (the differences of nearly converged iterates are nearly dependent).
constexpr double kGramCutoff = 1e-12;
/// (R5) the smallest load increment, as a fraction of what remains to the level's target.
constexpr double kMinIncrement = 1e-3;
/// (R5) corrector steps (at a fixed load) are shortened to this multiple of max_step_angle.
constexpr double kCorrectorAngleFactor = 2;
/// Anderson restart (R4): the history is cleared when a step raises the residual by more than this factor
/// (the secant information of the history no longer describes the current state).
constexpr double kRestartGrowth = 4;
/// FIRE (Bitzek et al. 2006, the parameters of their paper): N_min, f_inc, f_dec, alpha_start, f_alpha;
/// the largest step with mass scaling stays below the Gershgorin stability limit 2 sqrt(kMassScale) = 1.41.
constexpr int kFireNmin = 5;
constexpr double kFireFinc = 1.1, kFireFdec = 0.5, kFireAlpha0 = 0.1, kFireFalpha = 0.99, kFireDtMax = 1.4;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Residual rate for the progress line: decades per iteration since the previous line, and the iterations
/// still needed at that rate.
struct Progress {
  Clock::time_point t0 = Clock::now(), last = Clock::now();
  long last_step = 0;
  double last_residual = 1;
  void maybe_log(const char* solver, double factor, long step, double residual, double tolerance) {
    if (seconds_since(last) < kProgressInterval) return;
    const double el = seconds_since(t0);
    const double rate = step > last_step && residual > 0 && last_residual > 0
                            ? std::log10(last_residual / residual) / static_cast<double>(step - last_step)
                            : 0.0;
    const double left = rate > 0 ? std::log10(residual / tolerance) / rate : std::numeric_limits<double>::infinity();
    if (std::isfinite(left))
      spdlog::info("dem static ({}): factor {} step {} residual {:.3e} falling {:.3g} decades per 1000 steps: "
                   "ETA {:.0f} more steps, {:.0f} s",
                   solver, factor, step, residual, 1000 * rate, left, left * el / static_cast<double>(step));
    else
      spdlog::info("dem static ({}): factor {} step {} residual {:.3e} not falling since step {} (residual then "
                   "{:.3e})",
                   solver, factor, step, residual, last_step, last_residual);
    last = Clock::now();
    last_step = step;
    last_residual = residual;
  }
};

}  // namespace

const char* static_solver_name(StaticSolver s) {
  switch (s) {
    case StaticSolver::preconditioned: return "preconditioned";
    case StaticSolver::secant_damping: return "secant_damping";
    case StaticSolver::kinetic_damping: return "kinetic_damping";
    case StaticSolver::fire: return "fire";
    case StaticSolver::adaptive_damping: return "adaptive_damping";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------------------
/// (R2) The corotated linear bond stiffness K_f: every bond's D10 element matrix in the bond frame carried by
/// the geodesic mean rotation of its two particles at the factorisation, restrained DOFs decoupled with a unit
/// diagonal (their right-hand side is zero, so is their solution), factored by the block sparse Cholesky of
/// the implicit damping (AMD ordering of the particle graph: the interior particles of a member are
/// eliminated without fill, only the joints couple), or, block_diagonal, only its 6x6 particle blocks.
class CorotatedStiffness {
 public:
  CorotatedStiffness(const Discretization& disc, bool block_diagonal) : disc_(disc), block_diagonal_(block_diagonal) {
    const auto& B = disc.bonds;
    if (!block_diagonal) {
      std::vector<std::pair<int, int>> edges;
      edges.reserve(B.n_bonds());
      for (Eigen::Index b = 0; b < B.ends.cols(); ++b) edges.emplace_back(B.ends(0, b), B.ends(1, b));
      ldlt_.analyze(static_cast<int>(disc.particles.n_particles()), edges);
    }
  }

  /// Assembles and factors K_f at the rotations q (since t = 0), with the string term of the bond tensions
  /// `tension` [N] along the bond vectors `d` [m] (both null: none), shifted by sigma diag(K_f) if it is not
  /// positive definite. Throws NumericalError if no shift up to kLastShift helps.
  void factor(const std::vector<Eigen::Quaterniond>& q, const Eigen::Matrix3Xd* d = nullptr,
              const Eigen::VectorXd* tension = nullptr) {
    const auto& P = disc_.particles;
    const auto& B = disc_.bonds;
    const std::size_t np = P.n_particles();
    std::vector<Block> D(np, Block::Zero()), off(block_diagonal_ ? 0 : B.n_bonds());
    for (std::size_t b = 0; b < B.n_bonds(); ++b) {
      Eigen::Matrix<double, 12, 12> K = corotated_bond_stiffness(B, q, b);
      if (tension) {
        // (R2) geometric stiffness of the tension N: (N/l)(1 - n n^T) on the relative translation u_B - u_A.
        const auto bi = static_cast<Eigen::Index>(b);
        const Eigen::Vector3d dv = d->col(bi);
        const double len = dv.norm();
        const Eigen::Vector3d n = dv / len;
        const Eigen::Matrix3d g = ((*tension)(bi) / len) * (Eigen::Matrix3d::Identity() - n * n.transpose());
        K.block<3, 3>(0, 0) += g;
        K.block<3, 3>(6, 6) += g;
        K.block<3, 3>(0, 6) -= g;
        K.block<3, 3>(6, 0) -= g;
      }
      const auto pa = static_cast<std::size_t>(B.ends(0, static_cast<Eigen::Index>(b)));
      const auto pb = static_cast<std::size_t>(B.ends(1, static_cast<Eigen::Index>(b)));
      D[pa] += K.topLeftCorner<6, 6>();
      D[pb] += K.bottomRightCorner<6, 6>();
      if (!block_diagonal_) {
        off[b] = K.topRightCorner<6, 6>();
        for (int c = 0; c < 6; ++c) {
          if (P.fixed[pa][c]) off[b].row(c).setZero();
          if (P.fixed[pb][c]) off[b].col(c).setZero();
        }
      }
    }
    for (std::size_t p = 0; p < np; ++p)
      for (int c = 0; c < 6; ++c)
        if (P.fixed[p][c] || D[p](c, c) == 0) {  // restrained, or a DOF no bond holds (a particle on no bond)
          D[p].row(c).setZero();
          D[p].col(c).setZero();
          D[p](c, c) = 1;
        }
    bool ok = false;
    double shift = 0;
    std::vector<Block> Ds = D;
    for (;;) {
      if (shift > 0)
        for (std::size_t p = 0; p < np; ++p) Ds[p] = D[p] + shift * Block(D[p].diagonal().asDiagonal());
      ok = block_diagonal_ ? factor_blocks(Ds) : ldlt_.factor(Ds, off);
      if (ok || shift >= kLastShift) break;
      shift = shift == 0 ? kFirstShift : shift * kShiftGrowth;
    }
    if (!ok)
      throw NumericalError("static relaxation: the linearised bond stiffness is not positive definite even with a "
                           "shift of " + std::to_string(kLastShift) + " of its diagonal (a mechanism or an "
                           "unsupported part?)");
    if (shift > 0)
      spdlog::warn("dem static: the linearised bond stiffness needed a shift of {:.1e} x its diagonal to factor "
                   "(a mechanism, an unsupported part or a near-singular structure?)", shift);
    shift_ = std::max(shift_, shift);
    q_factor_ = q;
    ++factorizations_;
  }

  /// x <- P^-1 x in place (6 x n_particles; restrained components must be zero and stay zero).
  void solve(Mat6X& x) const {
    if (!block_diagonal_) {
      ldlt_.solve(x);
      return;
    }
    for (Eigen::Index p = 0; p < x.cols(); ++p) x.col(p) = inverse_[static_cast<std::size_t>(p)] * x.col(p);
  }

  /// Largest particle rotation since the last factorisation [rad].
  double rotation_since_factor(const std::vector<Eigen::Quaterniond>& q) const {
    double w_min = 1;
    for (std::size_t p = 0; p < q.size(); ++p) w_min = std::min(w_min, std::abs((q[p] * q_factor_[p].conjugate()).w()));
    return 2 * std::acos(std::min(1.0, w_min));
  }

  int factorizations() const { return factorizations_; }
  double shift() const { return shift_; }
  long nonzeros() const { return block_diagonal_ ? 36L * static_cast<long>(inverse_.size()) : ldlt_.nonzeros(); }
  std::size_t bytes() const {
    return 8 * static_cast<std::size_t>(nonzeros()) + q_factor_.size() * sizeof(Eigen::Quaterniond);
  }

 private:
  bool factor_blocks(const std::vector<Block>& D) {
    inverse_.resize(D.size());
    for (std::size_t p = 0; p < D.size(); ++p) {
      const Eigen::LLT<Block> llt(D[p]);
      if (llt.info() != Eigen::Success) return false;
      inverse_[p] = llt.solve(Block::Identity());
    }
    return true;
  }

  const Discretization& disc_;
  bool block_diagonal_;
  BlockLDLT ldlt_;
  std::vector<Block> inverse_;  ///< block_diagonal: the inverse of each particle block
  std::vector<Eigen::Quaterniond> q_factor_;
  int factorizations_ = 0;
  double shift_ = 0;
};

// ---------------------------------------------------------------------------------------------------------

StaticRelaxation::Options StaticRelaxation::Options::from_model(const model::Model& model) {
  const auto& S = model.analysis.dem;
  Options o;
  switch (S.static_solver) {
    case model::DemStaticSolver::preconditioned: o.solver = StaticSolver::preconditioned; break;
    case model::DemStaticSolver::secant_damping: o.solver = StaticSolver::secant_damping; break;
    case model::DemStaticSolver::kinetic_damping: o.solver = StaticSolver::kinetic_damping; break;
    case model::DemStaticSolver::fire: o.solver = StaticSolver::fire; break;
    case model::DemStaticSolver::adaptive_damping: o.solver = StaticSolver::adaptive_damping; break;
  }
  const bool precond = o.solver == StaticSolver::preconditioned;
  if (precond && S.mass_scaling && !*S.mass_scaling)
    throw InputError(model.source_file, "analysis.dem.mass_scaling",
                     "applies to the explicit static solvers only (value false with static_solver "
                     "\"preconditioned\", whose \"mass\" is the bond stiffness; expected no mass_scaling, or a "
                     "static_solver of \"secant_damping\", \"kinetic_damping\", \"fire\", \"adaptive_damping\")");
  o.tolerance = S.static_tolerance;
  o.max_steps = S.static_max_steps.value_or(precond ? kDefaultIterations : kDefaultExplicitSteps);
  o.mass_scaling = S.mass_scaling.value_or(true);
  o.dt_safety = S.dt_safety;
  return o;
}

StaticRelaxation::StaticRelaxation(const model::Model& model, const Discretization& disc, System& sys, Options options)
    : model_(model), disc_(disc), sys_(sys), options_(options) {
  const auto np = static_cast<Eigen::Index>(disc.particles.n_particles());
  sys_.beta = 0;
  sys_.mass_damping = 0;
  sys_.v.setZero();
  sys_.L.setZero();
  if (options_.solver == StaticSolver::preconditioned) {
    sys_.dt = 1.0;
    stiffness_ = std::make_unique<CorotatedStiffness>(disc, options_.block_diagonal);
    stiffness_->factor(sys_.q);
    r_.setZero(6, np);
    z_.setZero(6, np);
    step_.setZero(6, np);
    r_prev_.setZero(6, np);
    ext_.setZero(6, np);
    const int m = std::max(0, options_.anderson_depth);
    dx_.assign(static_cast<std::size_t>(m), Mat6X::Zero(6, np));
    dz_.assign(static_cast<std::size_t>(m), Mat6X::Zero(6, np));
    dr_.assign(static_cast<std::size_t>(m), Mat6X::Zero(6, np));
    gram_.setZero(m, m);
    return;
  }
  if (options_.mass_scaling) {
    // Equilibrium does not depend on mass: every particle gets the mass and isotropic inertia that give it
    // the same local stable step dt = 1 (Gershgorin, D13).
    const Eigen::Matrix2Xd rows = stiffness_row_sums(disc);
    Eigen::VectorXd mass(np);
    Eigen::Matrix3Xd inertia(3, np);
    for (Eigen::Index p = 0; p < np; ++p) {
      mass(p) = std::max(kMassScale * rows(0, p), 1e-300);
      inertia.col(p).setConstant(std::max(kMassScale * rows(1, p), 1e-300));
    }
    sys_.set_masses(std::move(mass), std::move(inertia));
    sys_.dt = 1.0;
  } else {
    const StableStep st = stable_step(disc, sys_.mass_view(), 0, 0);
    sys_.dt = options_.dt_safety * st.dt_undamped;
  }
  tracking_.f_int.setZero(3, np);
  tracking_.t_int.setZero(3, np);
  tracking_.f_int_old.setZero(3, np);
  tracking_.t_int_old.setZero(3, np);
  tracking_.u_start = sys_.u;
  tracking_.rot_acc.setZero(3, np);
  tracking_.diagonal_quotient = options_.solver == StaticSolver::adaptive_damping;
  sys_.static_tracking = &tracking_;
}

StaticRelaxation::~StaticRelaxation() {
  if (sys_.static_tracking == &tracking_) sys_.static_tracking = nullptr;
}

double StaticRelaxation::dt() const { return sys_.dt; }

StaticLevel StaticRelaxation::relax(double load_factor) {
  const auto t0 = Clock::now();
  StaticLevel lv = options_.solver == StaticSolver::preconditioned ? relax_preconditioned(load_factor)
                                                                    : relax_explicit(load_factor);
  sys_.v.setZero();
  sys_.L.setZero();
  lv.load_factor = load_factor;
  lv.seconds = seconds_since(t0);
  total_steps_ += lv.steps;
  // What the relaxation removed of the external work (the strain energy stays; velocities are zeroed).
  dissipated_ = external_work_ - sys_.strain_energy();
  return lv;
}

nlohmann::json StaticRelaxation::summary() const {
  nlohmann::json j{{"static_solver", static_solver_name(options_.solver)},
                   {"static_tolerance", options_.tolerance},
                   {"static_max_steps", options_.max_steps},
                   {"static_memory_bytes", memory_bytes()}};
  if (stiffness_) {
    j["preconditioner"] = options_.block_diagonal ? "block_diagonal" : "factored_bond_stiffness";
    j["factorizations"] = stiffness_->factorizations();
    j["stiffness_shift"] = stiffness_->shift();
    j["factor_nonzeros"] = stiffness_->nonzeros();
    j["anderson_depth"] = options_.anderson_depth;
    j["max_step_angle_rad"] = options_.max_step_angle;
    j["refactor_angle_rad"] = options_.refactor_angle;
    if (!sys_.total_law) j["substep_angle_rad"] = options_.substep_angle;
  } else {
    j["mass_scaling"] = options_.mass_scaling;
  }
  return j;
}

std::size_t StaticRelaxation::memory_bytes() const {
  auto b = [](const auto& a) { return static_cast<std::size_t>(a.size()) * sizeof(double); };
  std::size_t n = b(tracking_.f_int) + b(tracking_.t_int) + b(tracking_.f_int_old) + b(tracking_.t_int_old) +
                  b(tracking_.u_start) + b(tracking_.rot_acc) + b(r_) + b(z_) + b(step_) + b(r_prev_) + b(ext_) +
                  b(gram_);
  for (const auto& x : dx_) n += b(x);
  for (const auto& x : dz_) n += b(x);
  for (const auto& x : dr_) n += b(x);
  if (stiffness_) n += stiffness_->bytes();
  return n;
}

// ---------------------------------------------------------------------------------------------------------
// Preconditioned solver (R1-R7).

double StaticRelaxation::residual_norms(double& load_norm2) {
  // (R1) r = f_ext + f_int(x) over the free DOFs: the out-of-balance load of the kick (D4).
  sys_.gather_bond_loads(r_);
  r_ += ext_;
  const auto& fixed = disc_.particles.fixed;
  double res2 = 0, load2 = 0;
  for (Eigen::Index p = 0; p < r_.cols(); ++p)
    for (int c = 0; c < 6; ++c) {
      if (fixed[static_cast<std::size_t>(p)][c]) {
        r_(c, p) = 0;
        continue;
      }
      res2 += r_(c, p) * r_(c, p);
      load2 += ext_(c, p) * ext_(c, p);
    }
  load_norm2 = load2;
  return res2;
}

double StaticRelaxation::step_angle(const Mat6X& s) const {
  // (R5) the largest rotation of a particle, or of a bond axis by the transverse relative displacement.
  double a = 0;
  for (Eigen::Index p = 0; p < s.cols(); ++p) a = std::max(a, s.col(p).tail<3>().norm());
  const auto& B = disc_.bonds;
  for (Eigen::Index b = 0; b < B.ends.cols(); ++b) {
    const int ia = B.ends(0, b), ib = B.ends(1, b);
    const Eigen::Vector3d d = bond_vector(B, disc_.particles.x0, sys_.u, b);
    const Eigen::Vector3d dd = s.col(ib).head<3>() - s.col(ia).head<3>();
    const double len2 = d.squaredNorm();
    a = std::max(a, std::sqrt(std::max(0.0, dd.squaredNorm() - d.dot(dd) * d.dot(dd) / len2) / len2));
  }
  return a;
}

void StaticRelaxation::apply_step(const Mat6X& s, double angle) {
  // (R6) x <- x (+) s: u += s_u, q <- exp(s_theta) q (global rotation vector, as the drift's spin). The
  // incremental law integrates its history along the path: sub-steps of at most substep_angle, each evaluated.
  const bool incremental = !sys_.total_law && !sys_.dq.empty();
  const int n_sub = incremental ? std::max(1, static_cast<int>(std::ceil(angle / options_.substep_angle))) : 1;
  const double f = 1.0 / n_sub;
  std::vector<Eigen::Quaterniond> inc(sys_.q.size());
  for (std::size_t p = 0; p < inc.size(); ++p)
    inc[p] = quaternion_exp(f * s.col(static_cast<Eigen::Index>(p)).tail<3>());
  for (int k = 0; k < n_sub; ++k) {
    if (k > 0) sys_.evaluate_bonds();
    sys_.u += f * s.topRows<3>();
    for (std::size_t p = 0; p < inc.size(); ++p) {
      sys_.q[p] = (inc[p] * sys_.q[p]).normalized();
      if (incremental) sys_.dq[p] = inc[p];
    }
  }
}

void StaticRelaxation::factor_stiffness() {
  // (R2) with the tensions of the last evaluation: N = -f_B . n (the spring force on B is -N n + shear).
  const auto& B = disc_.bonds;
  const auto nb = static_cast<Eigen::Index>(B.n_bonds());
  Eigen::VectorXd tension(nb);
  const Eigen::Matrix3Xd& d = sys_.bond_state.d_old;
  for (Eigen::Index b = 0; b < nb; ++b) {
    const double t = -sys_.bond_loads.f_b.col(b).dot(d.col(b)) / d.col(b).norm();
    tension(b) = options_.geometric_stiffness == GeometricStiffness::tension ? std::max(0.0, t) : t;
  }
  if (options_.geometric_stiffness == GeometricStiffness::none)
    stiffness_->factor(sys_.q);
  else
    stiffness_->factor(sys_.q, &d, &tension);
}

StaticLevel StaticRelaxation::relax_preconditioned(double target) {
  StaticLevel lv;
  const auto np = static_cast<Eigen::Index>(disc_.particles.n_particles());
  if (ref_.cols() != np) {  // the reference loads (factor 1) per particle, restrained components zero
    sys_.set_static_loads(1.0);
    ref_.setZero(6, np);
    for (Eigen::Index p = 0; p < np; ++p) {
      const int slot = sys_.load_slot(p);
      if (slot >= 0) ref_.col(p) << sys_.f_ext.col(slot), sys_.t_ext.col(slot);
      for (int c = 0; c < 6; ++c)
        if (disc_.particles.fixed[static_cast<std::size_t>(p)][c]) ref_(c, p) = 0;
    }
  }
  // The level starts at the load of the current state (the previous level's) and raises it to the target in
  // increments whose linear step stays within max_step_angle (R5).
  double lambda = factor_;
  sys_.set_static_loads(lambda);
  ext_ = lambda * ref_;
  // The previous level's last evaluation consumed its rotation increments: none are pending.
  std::fill(sys_.dq.begin(), sys_.dq.end(), Eigen::Quaterniond::Identity());
  sys_.evaluate_bonds();
  double load2 = 0;
  double res2 = residual_norms(load2);
  auto relative = [&](double r2) { return load2 > 0 ? std::sqrt(r2 / load2) : std::sqrt(r2); };
  lv.residual = relative(res2);
  const int f0 = stiffness_->factorizations();
  bool zref_valid = false;
  auto refactor = [&] {
    factor_stiffness();
    zref_valid = false;
    // The secant pairs (dx, dr) do not depend on P: their preconditioned dz = P^-1 dr and the Gram matrix
    // are recomputed for the new P (R4).
    for (int i = 0; i < n_hist_; ++i) {
      dz_[static_cast<std::size_t>(i)] = dr_[static_cast<std::size_t>(i)];
      stiffness_->solve(dz_[static_cast<std::size_t>(i)]);
    }
    for (int i = 0; i < n_hist_; ++i)
      for (int j = 0; j <= i; ++j)
        gram_(i, j) = gram_(j, i) =
            (dz_[static_cast<std::size_t>(i)].array() * dr_[static_cast<std::size_t>(j)].array()).sum();
  };
  if (stiffness_->rotation_since_factor(sys_.q) > options_.refactor_angle) refactor();
  z_ = r_;
  stiffness_->solve(z_);
  anderson_clear();
  const int m = static_cast<int>(dx_.size());
  Progress progress;
  while (true) {
    if (!std::isfinite(lv.residual)) {
      lv.bad_particle = sys_.first_non_finite();
      break;
    }
    const bool at_target = lambda == target;
    if (lv.residual < (at_target ? options_.tolerance : std::max(options_.tolerance, options_.increment_tolerance))) {
      if (at_target) {
        lv.converged = true;
        break;
      }
      // (R5) load increment: the largest s <= 1 with angle(z + s (target - lambda) P^-1 f_ref) <= max_step_angle
      // (the angle is a maximum of norms of linear functions, so angle(z) + s angle(...) bounds it).
      if (!zref_valid) {
        zref_ = ref_;
        stiffness_->solve(zref_);
        zref_angle_ = step_angle(zref_);
        zref_valid = true;
      }
      const double d = target - lambda;
      const double room = options_.max_step_angle - step_angle(z_);
      const double need = std::abs(d) * zref_angle_;
      double inc = need <= room ? d : d * std::max(room, 0.0) / need;
      if (std::abs(inc) < kMinIncrement * std::abs(d)) inc = kMinIncrement * d;
      lambda = std::abs(inc) >= std::abs(d) ? target : lambda + inc;
      const double dl = lambda == target ? d : inc;
      ext_ += dl * ref_;
      r_ += dl * ref_;
      z_ += dl * zref_;
      ++lv.load_increments;
      res2 = 0;
      load2 = 0;
      for (Eigen::Index p = 0; p < np; ++p)
        for (int c = 0; c < 6; ++c)
          if (!disc_.particles.fixed[static_cast<std::size_t>(p)][c]) {
            res2 += r_(c, p) * r_(c, p);
            load2 += ext_(c, p) * ext_(c, p);
          }
      lv.residual = relative(res2);
      continue;
    }
    if (lv.steps >= options_.max_steps) break;
    // (R4) Anderson: the step z - (dX + dZ) gamma with gamma minimising |z - dZ gamma|_P over the history,
    // <a, b>_P = a^T P b: <dz_i, z>_P = dz_i . r (P z = r), the Gram matrix from dz_i . dr_j.
    step_ = z_;
    if (n_hist_ > 0) {
      Eigen::VectorXd rhs(n_hist_);
      for (int i = 0; i < n_hist_; ++i) rhs(i) = (dz_[static_cast<std::size_t>(i)].array() * r_.array()).sum();
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(gram_.topLeftCorner(n_hist_, n_hist_));
      const Eigen::VectorXd& ev = es.eigenvalues();
      const double cut = kGramCutoff * ev.maxCoeff();
      Eigen::VectorXd c = es.eigenvectors().transpose() * rhs;
      for (int i = 0; i < n_hist_; ++i) c(i) = ev(i) > cut ? c(i) / ev(i) : 0.0;
      const Eigen::VectorXd gamma = es.eigenvectors() * c;
      for (int i = 0; i < n_hist_; ++i)
        step_ -= gamma(i) * (dx_[static_cast<std::size_t>(i)] + dz_[static_cast<std::size_t>(i)]);
    }
    // (R5) a corrector step longer than kCorrectorAngleFactor x max_step_angle is shortened.
    double angle = step_angle(step_);
    const double bound = kCorrectorAngleFactor * options_.max_step_angle;
    if (angle > bound) {
      step_ *= bound / angle;
      angle = bound;
    }
    apply_step(step_, angle);
    // Work of the dead loads along the step (exact for the forces, the rotation-vector sum for the moments).
    external_work_ += (ext_.array() * step_.array()).sum();
    ++lv.steps;
    r_prev_ = r_;
    sys_.evaluate_bonds();
    const double previous = lv.residual;
    lv.residual = relative(residual_norms(load2));
    spdlog::debug("dem static: factor {} (target {}) iteration {} residual {:.6e} step angle {:.3e} history {}",
                  lambda, target, lv.steps, lv.residual, angle, n_hist_);
    progress.maybe_log("preconditioned", lambda, lv.steps, lv.residual, options_.tolerance);
    // (R7) refactorisation after a rotation bound: K_f in the current bond frames; the history's secant
    // pairs belong to the old P and are dropped.
    if (stiffness_->rotation_since_factor(sys_.q) > options_.refactor_angle) {
      refactor();
      z_ = r_prev_;  // the new pair's dz = P^-1 (r - r_prev) with the new P
      stiffness_->solve(z_);
    }
    Mat6X z_new = r_;
    stiffness_->solve(z_new);
    if (m > 0 && !(lv.residual > kRestartGrowth * previous)) {
      // Push (dx, dz) = (step, z_new - z) into slot head_; Gram row/column: <dz_new, dz_j>_P = dr_new . dz_j.
      const auto h = static_cast<std::size_t>(head_);
      dx_[h] = step_;
      dz_[h] = z_new - z_;
      dr_[h] = r_ - r_prev_;
      n_hist_ = std::min(m, n_hist_ + 1);
      for (int j = 0; j < n_hist_; ++j) {
        const double g = (dr_[h].array() * dz_[static_cast<std::size_t>(j)].array()).sum();
        gram_(head_, j) = g;
        gram_(j, head_) = g;
      }
      head_ = (head_ + 1) % m;
    } else {
      anderson_clear();
    }
    z_ = std::move(z_new);
  }
  if (lv.converged) factor_ = target;
  sys_.set_static_loads(lambda);
  lv.factorizations = stiffness_->factorizations() - f0;
  return lv;
}

// ---------------------------------------------------------------------------------------------------------
// Explicit solvers: leapfrog steps of System with diagonal (scaled) masses.

StaticLevel StaticRelaxation::relax_explicit(double load_factor) {
  StaticLevel lv;
  const auto np = static_cast<Eigen::Index>(disc_.particles.n_particles());
  const StaticSolver solver = options_.solver;
  sys_.set_static_loads(load_factor);
  sys_.v.setZero();
  sys_.L.setZero();
  tracking_.f_int_old = tracking_.f_int;
  tracking_.t_int_old = tracking_.t_int;
  tracking_.u_start = sys_.u;
  tracking_.rot_acc.setZero();
  // The converged step's evaluation consumed the last rotation increments: none are pending.
  std::fill(sys_.dq.begin(), sys_.dq.end(), Eigen::Quaterniond::Identity());
  const double dt0 = sys_.dt;
  const double c_max = kMaxRelaxationDamping / dt0;
  double ke_prev = 0;                                  // kinetic damping: the last step's kinetic energy
  double fire_alpha = kFireAlpha0;                     // FIRE mixing
  long fire_positive = 0;                              // FIRE: steps since the power was last negative
  Eigen::Matrix3Xd v_old, L_old;                       // FIRE: momenta before the kick (its force)
  Progress progress;
  while (lv.steps < options_.max_steps) {
    sys_.mass_damping =
        solver == StaticSolver::secant_damping || solver == StaticSolver::adaptive_damping ? damping_ : 0.0;
    sys_.evaluate_bonds();
    if (solver == StaticSolver::fire) {
      v_old = sys_.v;
      L_old = sys_.L;
    }
    const StepSums s = sys_.kick();
    lv.residual = s.load2 > 0 ? std::sqrt(s.residual2 / s.load2) : std::sqrt(s.residual2);
    ++lv.steps;
    external_work_ += s.external_work;
    if (!std::isfinite(lv.residual)) {
      lv.bad_particle = sys_.first_non_finite();
      break;
    }
    if (lv.residual < options_.tolerance) {
      lv.converged = true;
      break;
    }
    if (solver == StaticSolver::kinetic_damping) {
      // Kinetic damping (Cundall 1976, Barnes): undamped steps, all velocities zeroed at each peak of the
      // kinetic energy, where the motion of the dominant mode passes its equilibrium.
      if (s.kinetic < ke_prev) {
        sys_.v.setZero();
        sys_.L.setZero();
        ke_prev = 0;
      } else {
        ke_prev = s.kinetic;
      }
    } else if (solver == StaticSolver::fire) {
      // FIRE (Bitzek et al. 2006) in the mass metric: power P = F . V; P > 0: mix the momentum towards the
      // force, p <- (1 - alpha) p + alpha (|V|_M / |M^-1 F|_M) F, and after N_min such steps grow dt and
      // shrink alpha; P <= 0: stop (V = 0), halve dt, reset alpha.
      const double h = sys_.dt;
      double power = 0, v2 = 0, f2 = 0;
      Eigen::Matrix3Xd F = (sys_.v - v_old) / h, T = (sys_.L - L_old) / h;
      for (Eigen::Index p = 0; p < np; ++p) {
        const double mp = sys_.mass(p);
        F.col(p) *= mp;
        const Eigen::Vector3d w = sys_.angular_velocity(p);
        const Eigen::Matrix3d R = (sys_.q[static_cast<std::size_t>(p)] * disc_.particles.q0(p)).toRotationMatrix();
        const Eigen::Vector3d jt = R * (R.transpose() * T.col(p)).cwiseQuotient(sys_.inertia(p));
        power += F.col(p).dot(sys_.v.col(p)) + T.col(p).dot(w);
        v2 += mp * sys_.v.col(p).squaredNorm() + sys_.L.col(p).dot(w);
        f2 += F.col(p).squaredNorm() / mp + T.col(p).dot(jt);
      }
      if (power > 0) {
        if (f2 > 0) {
          const double k = fire_alpha * std::sqrt(v2 / f2);
          for (Eigen::Index p = 0; p < np; ++p) {
            sys_.v.col(p) = (1 - fire_alpha) * sys_.v.col(p) + (k / sys_.mass(p)) * F.col(p);
            sys_.L.col(p) = (1 - fire_alpha) * sys_.L.col(p) + k * T.col(p);
          }
        }
        if (++fire_positive > kFireNmin) {
          sys_.dt = std::min(sys_.dt * kFireFinc, options_.mass_scaling ? kFireDtMax : dt0);
          fire_alpha *= kFireFalpha;
        }
      } else {
        sys_.v.setZero();
        sys_.L.setZero();
        sys_.dt *= kFireFdec;
        fire_alpha = kFireAlpha0;
        fire_positive = 0;
      }
    }
    sys_.drift();
    if (solver == StaticSolver::secant_damping) {
      // Damping near critical for the lowest mode: c = 2 omega, omega^2 from the secant Rayleigh quotient of
      // the displacement since the level started. If the secant estimate is unusable (large rotations can
      // make it non-positive), fall back to the last increment's quotient (biased high: over- rather than
      // under-damped); never leave c at 0.
      if (s.rq_den > 0 && s.rq_num > 0)
        damping_ = std::min(c_max, 2 * std::sqrt(s.rq_num / s.rq_den));
      else if (s.rq2_den > 0 && s.rq2_num > 0)
        damping_ = std::min(c_max, 2 * std::sqrt(s.rq2_num / s.rq2_den));
    } else if (solver == StaticSolver::adaptive_damping) {
      // Underwood (1983): c = 2 sqrt(u^T K_loc u / u^T M u) every step, 0 when the quotient is not positive.
      damping_ = s.rq_den > 0 && s.rq_num > 0 ? std::min(c_max, 2 * std::sqrt(s.rq_num / s.rq_den)) : 0.0;
    }
    progress.maybe_log(static_solver_name(solver), load_factor, lv.steps, lv.residual, options_.tolerance);
  }
  sys_.dt = dt0;
  return lv;
}

}  // namespace memdem::dem
