#pragma once
/// The explicit stable time step (D13) from the exact reference-state bond stiffness.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "dem/discretize.h"

namespace memdem::dem {

struct StableStep {
  double omega_max = 0;         ///< largest circular frequency of M^-1 K (Lanczos) [rad/s]
  double omega_gershgorin = 0;  ///< per-particle Gershgorin upper bound [rad/s]
  double xi = 0;                ///< beta omega_max / 2 + alpha / (2 omega_max)
  double dt_undamped = 0;       ///< 2 / omega_max [s]
  double dt = 0;                ///< (2 / omega_max)(sqrt(1 + xi^2) - xi) [s]
  int iterations = 0;           ///< Lanczos steps used
};

/// Applies y = K x for the reference-state bond stiffness (global axes, 6 DOFs per particle: ux uy uz rx
/// ry rz), restrained DOFs removed (x and y zero there). `x`, `y`: 6 n_particles.
void apply_reference_stiffness(const Discretization& disc, const Eigen::VectorXd& x, Eigen::VectorXd& y);

/// (D13) omega_max of M^-1 K by Lanczos (largest Ritz value converged to `tolerance` relative), the Gershgorin
/// bound, and the stable step with Rayleigh alpha [1/s], beta [s]. With full reorthogonalisation while the
/// Lanczos basis fits in `basis_budget_bytes`; above it (large structures: 240 vectors of 6 x 1e6 DOFs would
/// be 11.6 GB) the plain three-term recurrence, whose largest Ritz value still converges from below to the
/// largest eigenvalue (the spurious copies that loss of orthogonality creates do not exceed it).
StableStep stable_step(const Discretization& disc, const MassView& mass, double alpha, double beta,
                       double tolerance = 1e-6, double basis_budget_bytes = 256.0 * 1024 * 1024);

/// Per particle, the largest Gershgorin row sum of |K| (reference stiffness, global axes) over its
/// translational rows (row 0, [N/m]-like) and over its rotational rows (row 1): for mass scaling.
Eigen::Matrix2Xd stiffness_row_sums(const Discretization& disc);

}  // namespace memdem::dem
