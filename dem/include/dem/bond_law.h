#pragma once
/// The parallel-bond law of Qi & Ye (2017), eqs. (9)-(13), (27)-(29): THEORY 1.4-1.6, (D6)-(D10), (D12).
/// Pure kernels over structure-of-arrays data: each bond writes the loads on its two particles into per-bond
/// arrays (no scatter, no atomics); particles gather them in a fixed order (deterministic with any thread
/// count). No allocation inside the kernels.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "dem/discretize.h"

namespace memdem::dem {

/// History carried by each bond between steps beyond its loads (BondLoads). Arrays a formulation does not
/// use are left empty.
struct BondState {
  /// Bond vector x_B - x_A at the previous evaluation [m] (after one: the current one, the torque arm of the
  /// loads; the incremental law's history too).
  Eigen::Matrix3Xd d_old;
  /// Total law with dashpots: previous deformation measures (extension [m], shear y, z [m], rotation x, y, z
  /// [rad]) for the dashpot rates (D12).
  Eigen::Matrix<double, 6, Eigen::Dynamic> def_old;

  /// Unloaded reference state of the bonds, with the total law's dashpot history (`total_dashpots`).
  void reset(const BondSet& bonds, const Eigen::Matrix3Xd& x0, bool total_dashpots = true);
};

/// Loads written by the kernels, per bond, at the bond centre C = (x_A + x_B)/2: spring force and couple on
/// B, and their dashpot parts; those on A are their negatives. For the incremental law the spring loads are
/// also its history (D7): the stored shear is the part of f_b normal to the bond, the stored bending moment
/// the part of m_b normal to it, the twisting moment m_b . n (the axial force comes from the length).
/// Torques about the particle centres add the moment of the force, with arms x_C - x_B = -d/2 and
/// x_C - x_A = d/2 (d = x_B - x_A, BondState::d_old after the evaluation): torque on B = m + (-d/2) x f, on A = -m + (-d/2) x f.
struct BondLoads {
  Eigen::Matrix3Xd f_b;   ///< spring force on B [N]
  Eigen::Matrix3Xd m_b;   ///< spring couple on B at C [N m]
  Eigen::Matrix3Xd fd_b;  ///< dashpot force on B [N] (empty without dashpots)
  Eigen::Matrix3Xd md_b;  ///< dashpot couple on B at C [N m] (empty without dashpots)

  /// Sizes the arrays for n_bonds bonds (the dashpot parts only with `dashpots`), zeroed.
  void resize(std::size_t n_bonds, bool dashpots = true);
  bool has_dashpots() const { return fd_b.cols() > 0; }
  /// Total force and couple on B at C (spring + dashpot).
  Eigen::Vector3d force(Eigen::Index b) const { return has_dashpots() ? Eigen::Vector3d(f_b.col(b) + fd_b.col(b)) : Eigen::Vector3d(f_b.col(b)); }
  Eigen::Vector3d couple(Eigen::Index b) const { return has_dashpots() ? Eigen::Vector3d(m_b.col(b) + md_b.col(b)) : Eigen::Vector3d(m_b.col(b)); }
};

/// Current bond vector x_B - x_A of bond b as (x0_B - x0_A) + (u_B - u_A) [m]: the reference vector is not
/// stored (24 bytes per bond, issue 7), and the relative displacement is added to it, not to absolute
/// coordinates (a structure far from the origin would otherwise carry ulp(|x|) K force noise).
inline Eigen::Vector3d bond_vector(const BondSet& bonds, const Eigen::Matrix3Xd& x0, const Eigen::Matrix3Xd& u,
                                   Eigen::Index b, Eigen::Vector3d* d0_out = nullptr,
                                   Eigen::Vector3d* du_out = nullptr) {
  const int ia = bonds.ends(0, b), ib = bonds.ends(1, b);
  const Eigen::Vector3d d0 = x0.col(ib) - x0.col(ia);
  const Eigen::Vector3d du = u.col(ib) - u.col(ia);
  if (d0_out) *d0_out = d0;
  if (du_out) *du_out = du;
  return d0 + du;
}

/// Torques on A and on B about the particle centres of bond b after an evaluation (total: spring + dashpot)
/// [N m].
inline void bond_torques(const BondLoads& loads, const BondState& state, Eigen::Index b, Eigen::Vector3d& t_a,
                         Eigen::Vector3d& t_b) {
  const Eigen::Vector3d m = loads.couple(b);
  const Eigen::Vector3d arm = (-0.5 * state.d_old.col(b)).cross(loads.force(b));
  t_b = m + arm;
  t_a = -m + arm;
}

/// Incremental law (D7) with the objective update (D8), bonds [begin, end). `x0`: reference positions [m];
/// `u`: particle displacements from the reference positions [m]; `dq`: each particle's rotation increment since the previous evaluation (global:
/// R_new = R(dq) R_old). Shear and rotation increments are measured objectively: the relative displacement
/// at C minus the motion the geodesic-mean incremental rotation of A and B carries; the relative rotation
/// increment is the rotation vector of dq_B dq_A^*. Stored shear and moments are first carried into the new
/// bond frame by T = (rotation taking n_old to n_new) composed with the mean twist about n, then the
/// increments are added. The axial force comes from the current length, F_n = K_n (|x_B - x_A| - L0): the
/// exact integral of the incremental axial law dF_n = -K_n (V.n) dt, objective and drift-free.
/// `beta_over_dt`: Rayleigh stiffness dashpots (D12) with the bond's own deformation rates (increments/dt);
/// 0 disables them (then `out` needs no dashpot arrays). Rotations are applied with quaternions, not matrices,
/// and the normalisations of the intermediate quaternions are folded into one scale factor each.
void incremental_bond_loads(const BondSet& bonds, const Eigen::Matrix3Xd& x0, const Eigen::Matrix3Xd& u,
                            const std::vector<Eigen::Quaterniond>& dq, double beta_over_dt, BondState& state,
                            BondLoads& out, std::size_t begin, std::size_t end);

/// Total law (D9), bonds [begin, end), `x0` reference positions, `u` displacements [m]: from both particles' rotations `q` since t = 0
/// (global; equivalent to the body orientations with the bond frame stored in each body frame at t = 0): axial from the length, twist and bending from
/// the SO(3) logarithm of the relative rotation F_A^T F_B, shear from the bond vector in the geodesic mean
/// frame F_m = F_A exp(theta/2). Handles Iy != Iz. Dashpots (D12) from the change of these measures.
void total_bond_loads(const BondSet& bonds, const Eigen::Matrix3Xd& x0, const Eigen::Matrix3Xd& u,
                      const std::vector<Eigen::Quaterniond>& q,
                      double beta_over_dt, BondState& state, BondLoads& out, std::size_t begin,
                      std::size_t end);

/// Spring resultants of bond b at C after an evaluation: (axial tension N, shear y, shear z [N], twist,
/// bending y, bending z [N m]); incremental law: (N, |F_s|, 0, M_t, |M_b|, 0). For output and strain energy:
/// from the spring loads and the bond vector of the last evaluation (incremental) or recomputed from u, q
/// (total).
Eigen::Matrix<double, 6, 1> bond_resultants(const BondSet& bonds, const Eigen::Matrix3Xd& x0, const BondState& state,
                                            const BondLoads& loads, const Eigen::Matrix3Xd& u, const std::vector<Eigen::Quaterniond>& q,
                                            bool total, std::size_t b);

/// Strain energy of a bond from its spring resultants `r` (exact for the beam: the moment is linear along it)
/// [J]: 0.5 N^2/K_n + 0.5 |F_s|^2/K_s + 0.5 M_t^2/k_t + 0.5 |M_b|^2/k_b.
double bond_strain_energy(const BondSet& bonds, const Eigen::Matrix<double, 6, 1>& r, std::size_t b);

/// The linearised bond stiffness at the reference state in the bond frame (DOFs u_A, theta_A, u_B, theta_B,
/// local axes): exactly the 12x12 Timoshenko / Euler-Bernoulli element matrix expressed with the DEM
/// constants (D10), i.e. the Jacobian of the bond law (tested by finite differences).
Eigen::Matrix<double, 12, 12> bond_local_stiffness(const BondSet& bonds, std::size_t b);

/// The stiffness of bond_local_stiffness() in global axes, in the bond frame carried by the geodesic mean of
/// its particles' rotations `q` (since t = 0): T^T K_local T with T = blockdiag(E^T x 4), E = R(q_m) E0.
/// The static preconditioner's bond stiffness (R2); the same corotation as the implicit damping's K_f (I1).
Eigen::Matrix<double, 12, 12> corotated_bond_stiffness(const BondSet& bonds, const std::vector<Eigen::Quaterniond>& q,
                                                       std::size_t b);

/// Rotation vector of a unit quaternion [rad] (SO(3) logarithm; the shorter rotation).
Eigen::Vector3d rotation_vector(const Eigen::Quaterniond& q);
/// Unit quaternion of a rotation vector [rad] (exponential map).
Eigen::Quaterniond quaternion_exp(const Eigen::Vector3d& theta);

}  // namespace memdem::dem
