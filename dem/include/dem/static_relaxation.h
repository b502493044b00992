#pragma once
/// Static analysis of the DEM (THEORY 1.7, R1-R8): the equilibrium of the DEM's own bond law under the dead
/// loads of each load level, reached from the previous level's equilibrium.
///
/// Default solver ("preconditioned"): a relaxation whose "mass" is the DEM's linearised bond stiffness K_f,
/// assembled in the bond frames carried by the particles' rotations (R2) and factored (dem/block_ldlt.h), so
/// that the pseudo-frequencies of every mode are near 1 whatever the stiffness contrast or the refinement.
/// Each iteration evaluates the bond law, forms the out-of-balance load r (R1, the convergence measure of the
/// explicit relaxation), solves P z = r and steps by the Anderson-accelerated (R4) and length-limited (R5)
/// combination of z and the previous steps; K_f is refactored after a rotation bound (R7). The bond law is
/// evaluated along the path of the iterates, so the incremental law (D7) keeps its history: its steps are
/// cut into sub-steps of bounded rotation (R6).
///
/// The explicit relaxations (diagonal scaled masses, explicit leapfrog steps of System) are kept for
/// comparison (bench/dem_static.cpp) and as a factorisation-free alternative: "secant_damping" (the method of
/// 475f249: damping c = 2 omega from the secant Rayleigh quotient), "kinetic_damping" (undamped, velocities
/// zeroed at every kinetic-energy peak), "fire" (Bitzek et al. 2006) and "adaptive_damping" (Underwood 1983:
/// c from the Rayleigh quotient with the local diagonal stiffness of the last step).

#include <Eigen/Core>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "dem/discretize.h"
#include "model/model.h"

namespace memdem::dem {

class System;
class CorotatedStiffness;

/// What System's kick and drift fill in for the explicit relaxations while attached
/// (System::static_tracking): the spring loads gathered at each particle and the references of the
/// Rayleigh quotients. Owned by StaticRelaxation.
struct StaticTracking {
  Eigen::Matrix3Xd f_int, t_int;          ///< spring loads at the particles, last kick [N], [N m]
  Eigen::Matrix3Xd f_int_old, t_int_old;  ///< the same at the start of the load level
  Eigen::Matrix3Xd u_start;               ///< displacements at the start of the load level [m]
  Eigen::Matrix3Xd rot_acc;               ///< rotation accumulated since the start of the level [rad]
  /// StepSums::rq_num / rq_den: false, the secant quotient since the level start; true, Underwood's quotient
  /// of the displacement since the level start with the local diagonal stiffness of the last step.
  bool diagonal_quotient = false;
};

/// analysis.dem.static_solver.
enum class StaticSolver { preconditioned, secant_damping, kinetic_damping, fire, adaptive_damping };
const char* static_solver_name(StaticSolver s);

/// The geometric stiffness of the preconditioner (R2).
enum class GeometricStiffness { none, tension, axial };

/// The outcome of one load level.
struct StaticLevel {
  double load_factor = 0;
  double residual = 1;       ///< (R1) at the last evaluation
  bool converged = false;
  long steps = 0;            ///< iterations (preconditioned) or explicit time steps
  int factorizations = 0;    ///< preconditioned: factorisations of K_f during the level
  int load_increments = 0;   ///< preconditioned: load increments of the level (R5)
  double seconds = 0;        ///< wall time of the level [s]
  int bad_particle = -1;     ///< a particle with a non-finite state (the level diverged), else -1
};

class StaticRelaxation {
 public:
  /// Knobs of the solvers. The model's analysis.dem settings fill solver, tolerance, max_steps and
  /// mass_scaling (from_model); the rest are the measured defaults (bench/dem_static.cpp varies them).
  struct Options {
    StaticSolver solver = StaticSolver::preconditioned;
    double tolerance = 1e-6;       ///< on (R1)
    long max_steps = 1000;         ///< per level: iterations (preconditioned) or time steps (explicit)
    bool mass_scaling = true;      ///< explicit solvers: masses from the stiffness, dt = 1
    double dt_safety = 0.8;        ///< explicit solvers without mass scaling: dt = dt_safety x stable step
    /// Preconditioned: depth of the Anderson acceleration (R4); 0: the plain modified Newton iteration (R3).
    int anderson_depth = 8;
    /// Preconditioned: only the 6x6 particle blocks of K_f (a block-Jacobi "mass scaling"), not the whole
    /// factored K_f: for the comparison of bench/dem_static.cpp.
    bool block_diagonal = false;
    /// Preconditioned: largest rotation of a particle or bond axis by the linear step of a load increment
    /// [rad] (R5).
    double max_step_angle = 0.25;
    /// Preconditioned: residual (R1) to reach before the next load increment of a level [-] (R5).
    double increment_tolerance = 1e-3;
    /// Preconditioned: the geometric stiffness in P (R2): none, the string term of the tensions only (P stays
    /// positive definite), or of all axial forces.
    GeometricStiffness geometric_stiffness = GeometricStiffness::tension;
    /// Preconditioned: largest particle rotation since the factorisation [rad] (R7).
    double refactor_angle = 0.1;
    /// Preconditioned, incremental law: largest rotation of a bond-law sub-step [rad] (R6).
    double substep_angle = 0.02;

    /// Options of model.analysis.dem (solver, tolerance, max_steps with its per-solver default, mass scaling,
    /// dt_safety).
    static Options from_model(const model::Model& model);
  };

  /// Sets up `sys` for statics (beta = 0; scaled masses for the explicit solvers with mass scaling; the
  /// factorisation of K_f for the preconditioned one). `model` and `disc` must outlive this object.
  StaticRelaxation(const model::Model& model, const Discretization& disc, System& sys, Options options);
  ~StaticRelaxation();
  StaticRelaxation(const StaticRelaxation&) = delete;
  StaticRelaxation& operator=(const StaticRelaxation&) = delete;

  /// Relaxes load level `load_factor` (dead loads x factor) from the current state; velocities are zero
  /// before and after. Does not throw on non-convergence or divergence: the caller reads the result.
  StaticLevel relax(double load_factor);

  const Options& options() const { return options_; }
  /// Pseudo time step of the explicit solvers [s] (1 with mass scaling), 1 for the preconditioned one.
  double dt() const;
  /// Work of the external loads over all levels [J] and what the relaxation removed of it [J]
  /// (external work - strain energy for the preconditioned solver; the dashpots' work for the explicit ones).
  double external_work() const { return external_work_; }
  double dissipated() const { return dissipated_; }
  /// The solver's settings and counts for summary.json (static_solver, factorisations, shift, memory).
  nlohmann::json summary() const;
  /// Bytes held by the solver (factor, Anderson history, tracking arrays).
  std::size_t memory_bytes() const;

 private:
  const model::Model& model_;
  const Discretization& disc_;
  System& sys_;
  Options options_;
  double external_work_ = 0, dissipated_ = 0;
  long total_steps_ = 0;
  double last_residual_ = 1;

  // Explicit solvers.
  StaticTracking tracking_;
  double damping_ = 0;  ///< secant / adaptive: the damping c carried from level to level [1/s]
  StaticLevel relax_explicit(double load_factor);

  // Preconditioned solver.
  std::unique_ptr<CorotatedStiffness> stiffness_;
  Eigen::Matrix<double, 6, Eigen::Dynamic> r_, z_, step_;  ///< residual (R1), P^-1 r, last step
  Eigen::Matrix<double, 6, Eigen::Dynamic> r_prev_;        ///< residual before the last step
  Eigen::Matrix<double, 6, Eigen::Dynamic> ext_;           ///< external loads at the current load factor
  Eigen::Matrix<double, 6, Eigen::Dynamic> ref_, zref_;    ///< reference loads (factor 1), P^-1 ref
  double zref_angle_ = 0;                                  ///< step_angle(zref_)
  double factor_ = 0;                                      ///< load factor of the current equilibrium
  std::vector<Eigen::Matrix<double, 6, Eigen::Dynamic>> dx_, dz_, dr_;  ///< Anderson history (R4)
  Eigen::MatrixXd gram_;                                   ///< <dz_i, dz_j>_P
  int n_hist_ = 0, head_ = 0;
  StaticLevel relax_preconditioned(double load_factor);
  void factor_stiffness();  ///< (R2) at the current rotations and bond loads
  double residual_norms(double& load_norm);  ///< fills r_ from the evaluated bonds; returns |r|^2
  void anderson_clear() { n_hist_ = 0; head_ = 0; }
  double step_angle(const Eigen::Matrix<double, 6, Eigen::Dynamic>& s) const;
  void apply_step(const Eigen::Matrix<double, 6, Eigen::Dynamic>& s, double angle);
};

}  // namespace memdem::dem
