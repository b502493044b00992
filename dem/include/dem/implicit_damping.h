#pragma once
/// Rayleigh stiffness damping (D12) at the undamped stable step (issue 8): damping.integration "implicit".
///
/// Scheme (a linearly implicit correction on top of the objective bond-frame dashpots):
/// the bond law evaluates the dashpots explicitly from each bond's own deformation rates over the last step
/// (objective: a rigid motion creates no dashpot force). With F(n) the total explicit generalised force
/// (springs + those dashpots + external + mass damping) the leapfrog kick would be M dV = h F. Instead the
/// velocity increment solves
///     (M + h/2 (1 + delta) beta K_f) dV = h F(n),                                          (I1)
/// i.e. the dashpot force is taken at the trapezoidal velocity (v(n-1/2) + v(n+1/2))/2 for the part that
/// changes during the step: f_d = -beta K v(n-1/2) (explicit, objective) - h/2 beta K dV (implicit, linear).
/// K_f is the linear bond stiffness (D10) assembled in the bond frames rotated by the geodesic mean rotation
/// of each bond's two particles at the last factorisation, M the translational masses and the global
/// rotational inertias R J_body R^T at that time; (I1) is factored once (block sparse Cholesky with 6x6
/// particle blocks, dem/block_ldlt.h; restrained DOFs get a unit diagonal and no coupling) and refactored only when some particle has rotated more than kRefactorAngle since then, so that
/// under large rotation the implicit part keeps acting on the bonds' own deformations (corotation by
/// refactorisation). Per step: one forward/backward substitution pair.
///
/// Amplification (damped oscillator m, c = beta k, lagged mass damping alpha, Omega = h omega,
/// xi_b = beta omega / 2, xi_a = alpha / (2 omega)): with a = 1 + Omega xi_b (1 + delta),
/// b = 1 - Omega xi_b (1 - delta) - 2 Omega xi_a, the step obeys a z^2 - (a + b - Omega^2) z + b = 0.
/// |z|^2 = b / a < 1 for complex roots; the real roots stay in [-1, 1] iff p(-1) = a + b + 2 - Omega^2 >= 0,
/// i.e. Omega^2 + 2 Omega xi_a <= 4 + 4 Omega xi_b delta: the stiffness damping no longer limits the step
/// (any xi_b, delta >= 0) and dt <= 2/omega_max (sqrt(1 + xi_a^2/4) - xi_a/2), which the D13 report bounds by
/// the conservative (2/omega_max)(sqrt(1 + xi_a^2) - xi_a). An underestimated K_f (delta < 0) cuts the limit
/// by 4 Omega xi_b |delta| (xi_b ~ 46 for the frame's highest mode): the step goes unstable. A bond rotated
/// by theta since the factorisation is such a case, and to FIRST order in its weak direction: along the old
/// transverse axis K_f has the shear stiffness K_s, the rotated true K has K_s + K_n theta^2, a ratio of
/// 1 + (K_n/K_s) theta^2 (K_n/K_s = L0^2 / (12 r^2), 11 for the frame's 1 m bonds of a 0.3 m section: 2.8 %
/// at theta = 0.05 rad). (I1) stays stable while (K_n/K_s) theta^2 <= delta: the inflation delta and the
/// refactorisation angle are chosen together, theta_ref = (1/2) sqrt(delta min_b K_s/K_n) (a factor 4 margin
/// in the ratio), capped at kMaxRefactorAngle. Low modes: ln|z|^2 = -2 Omega (xi_a + xi_b) + O(Omega^2 xi^2),
/// independent of delta. (The first version used delta = 0.02 with a fixed 0.05 rad: marginally unstable
/// between refactorisations, the frame's 12 s peak moved by 1 % with a 1e-10 change of the input.)

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "dem/block_ldlt.h"
#include "dem/discretize.h"

namespace memdem::dem {

class ImplicitDamping {
 public:
  /// Relative inflation delta of beta K in (I1): covers the stiffness a rotated bond gains over K_f up to the
  /// refactorisation angle (see above); costs nothing at low frequency.
  static constexpr double kInflation = 0.1;
  /// Largest particle rotation since the last factorisation [rad] before (I1) is refactored.
  static constexpr double kMaxRefactorAngle = 0.05;

  explicit ImplicitDamping(const Discretization& disc);

  /// Factors (I1) for step h [s], stiffness factor beta [s], masses [kg] and principal inertias [kg m^2]
  /// (`mass`) and the particles' rotations q since t = 0 (global).
  void factor(double h, double beta, const MassView& mass, const std::vector<Eigen::Quaterniond>& q);
  /// True if some particle rotated more than refactor_angle() since the last factorisation (or none yet).
  bool needs_refactor(const std::vector<Eigen::Quaterniond>& q) const;
  /// Overwrites `gf` (6 x n_particles: force [N] and torque [N m] per particle) with the total force to
  /// kick with: c + M_f w / h where (M_f + h/2 (1 + delta) beta K_f) w / h = gf - c. `c` (same layout) is the
  /// momentum change per h that merely carries the old velocities along with each particle's spin
  /// (c = M (R_p v - v) / h), so that w, the part the dashpots see, is the objective velocity increment: a
  /// rigid spin gives w = 0 and is not damped. Restrained DOFs are left as they are (the kick zeroes them).
  void apply(Eigen::Matrix<double, 6, Eigen::Dynamic>& gf, const Eigen::Matrix<double, 6, Eigen::Dynamic>& c);

  int factorizations() const { return factorizations_; }
  /// Particle rotation since the last factorisation [rad] above which (I1) is refactored:
  /// min(kMaxRefactorAngle, (1/2) sqrt(delta min_b K_s/K_n)).
  double refactor_angle() const { return refactor_angle_; }
  long factor_nonzeros() const { return ldlt_.nonzeros(); }
  int free_dofs() const { return n_free_; }
  double h() const { return h_; }

 private:
  const Discretization& disc_;
  int n_free_ = 0;
  double h_ = 0;
  double refactor_angle_ = kMaxRefactorAngle;
  Eigen::VectorXd mass_;                 ///< translational masses of the factorisation [kg]
  std::vector<Eigen::Matrix3d> J_;       ///< global rotational inertias of the factorisation [kg m^2]
  BlockLDLT ldlt_;
  int factorizations_ = 0;
  std::vector<Eigen::Quaterniond> q_factor_;
  Eigen::Matrix<double, 6, Eigen::Dynamic> x_;
};

}  // namespace memdem::dem
