#pragma once
/// SO(3) algebra of the FEM reference (THEORY F1-F2): exponential and logarithm, the spatial tangent operator
/// T_s and its inverse, and the derivative of T_s^{-T} m that the Battini-Pacoste tangent needs. No deal.II
/// header: this file is shared by the element kernel and its unit tests. Own code, not shared with dem/.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace memdem::fem_ref {

/// Skew matrix S(v) with S(v) w = v x w.
Eigen::Matrix3d skew(const Eigen::Vector3d& v);

/// Rotation matrix exp(S(theta)) of a rotation vector theta [rad] (Rodrigues; series below 1e-8 rad).
Eigen::Matrix3d exp_so3(const Eigen::Vector3d& theta);

/// Unit quaternion of exp(S(theta)).
Eigen::Quaterniond quat_exp(const Eigen::Vector3d& theta);

/// Rotation vector of R (the exact logarithm, |theta| in [0, pi]) [rad]; robust near 0 and near pi
/// (computed through the unit quaternion).
Eigen::Vector3d log_so3(const Eigen::Matrix3d& R);

/// Rotation vector of a unit quaternion, |theta| in [0, pi] [rad].
Eigen::Vector3d quat_log(const Eigen::Quaterniond& q);

/// Spatial tangent operator: exp(S(theta + d)) = exp(S(T_s(theta) d)) exp(S(theta)) to first order in d.
Eigen::Matrix3d tangent_ts(const Eigen::Vector3d& theta);

/// Inverse of tangent_ts (well defined for |theta| < 2 pi; used for |theta| <= pi).
Eigen::Matrix3d tangent_ts_inv(const Eigen::Vector3d& theta);

/// The rotation at t_a + s h (s in [0, 1]) between (q_a, W_a) at t_a and (q_b, W_b) at t_a + h, W the body
/// angular velocities [rad/s] (F6): q_a exp(theta(s)) with theta the cubic Hermite of the body rotation vector,
/// theta(0) = 0, theta'(0) = h W_a, theta(1) = log(q_a^-1 q_b), theta'(1) = h T_s(theta(1))^{-T} W_b
/// (W = T_s(theta)^T dtheta/dt); W_out its body angular velocity. Fourth order in h for smooth motions; exact
/// for a rotation at a constant body angular velocity.
void hermite_rotation(const Eigen::Quaterniond& q_a, const Eigen::Vector3d& W_a, const Eigen::Quaterniond& q_b,
                      const Eigen::Vector3d& W_b, double h, double s, Eigen::Quaterniond& q_out,
                      Eigen::Vector3d& W_out);

/// d/dtheta [ T_s^{-T}(theta) m ] for a fixed vector m (Battini & Pacoste 2002, the K_h block).
Eigen::Matrix3d tangent_ts_inv_t_derivative(const Eigen::Vector3d& theta, const Eigen::Vector3d& m);

}  // namespace memdem::fem_ref
