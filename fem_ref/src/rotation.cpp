#include "fem_ref/rotation.h"

#include <cmath>

namespace memdem::fem_ref {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& theta) {
  const double t = theta.norm();
  const Eigen::Matrix3d s = skew(theta);
  double a, b;  // R = I + a S + b S^2
  if (t < 1e-8) {
    a = 1.0 - t * t / 6.0;
    b = 0.5 - t * t / 24.0;
  } else {
    a = std::sin(t) / t;
    b = (1.0 - std::cos(t)) / (t * t);
  }
  return Eigen::Matrix3d::Identity() + a * s + b * s * s;
}

Eigen::Quaterniond quat_exp(const Eigen::Vector3d& theta) {
  const double t = theta.norm();
  const double half_sinc = t < 1e-8 ? 0.5 - t * t / 48.0 : std::sin(0.5 * t) / t;
  Eigen::Quaterniond q(std::cos(0.5 * t), half_sinc * theta.x(), half_sinc * theta.y(),
                       half_sinc * theta.z());
  return q.normalized();
}

Eigen::Vector3d quat_log(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // the shorter of the two rotations: |theta| <= pi
  const Eigen::Vector3d v = q.vec();
  const double s = v.norm();
  if (s < 1e-12) return 2.0 * v / q.w();  // theta ~ 2 v near the identity
  const double angle = 2.0 * std::atan2(s, q.w());
  return (angle / s) * v;
}

Eigen::Vector3d log_so3(const Eigen::Matrix3d& R) { return quat_log(Eigen::Quaterniond(R)); }

Eigen::Matrix3d tangent_ts(const Eigen::Vector3d& theta) {
  const double t = theta.norm();
  const Eigen::Matrix3d s = skew(theta);
  double a, b;  // T_s = I + a S + b S^2
  if (t < 1e-5) {
    a = 0.5 - t * t / 24.0;
    b = 1.0 / 6.0 - t * t / 120.0;
  } else {
    a = (1.0 - std::cos(t)) / (t * t);
    b = (t - std::sin(t)) / (t * t * t);
  }
  return Eigen::Matrix3d::Identity() + a * s + b * s * s;
}

Eigen::Matrix3d tangent_ts_inv(const Eigen::Vector3d& theta) {
  const double t = theta.norm();
  const Eigen::Matrix3d s = skew(theta);
  // T_s^{-1} = I - S/2 + c S^2, c = (1 - (t/2) cot(t/2)) / t^2
  const double c = t < 1e-4 ? 1.0 / 12.0 + t * t / 720.0
                            : (1.0 - 0.5 * t / std::tan(0.5 * t)) / (t * t);
  return Eigen::Matrix3d::Identity() - 0.5 * s + c * s * s;
}

void hermite_rotation(const Eigen::Quaterniond& q_a, const Eigen::Vector3d& W_a, const Eigen::Quaterniond& q_b,
                      const Eigen::Vector3d& W_b, double h, double s, Eigen::Quaterniond& q_out,
                      Eigen::Vector3d& W_out) {
  const double s2 = s * s, s3 = s2 * s;
  const double h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  const double d10 = 3 * s2 - 4 * s + 1, d01 = 6 * s - 6 * s2, d11 = 3 * s2 - 2 * s;
  const Eigen::Vector3d Theta = quat_log(q_a.conjugate() * q_b);
  const Eigen::Vector3d th1 = h * (tangent_ts_inv(Theta).transpose() * W_b);
  const Eigen::Vector3d th = h10 * h * W_a + h01 * Theta + h11 * th1;
  const Eigen::Vector3d dth = (d10 * h * W_a + d01 * Theta + d11 * th1) / h;
  q_out = (q_a * quat_exp(th)).normalized();
  W_out = tangent_ts(th).transpose() * dth;
}

Eigen::Matrix3d tangent_ts_inv_t_derivative(const Eigen::Vector3d& theta, const Eigen::Vector3d& m) {
  // T_s^{-T} m = m + S(theta) m / 2 + c(t) S(theta)^2 m  (S^T = -S, (S^2)^T = S^2).
  // d/dtheta: S(theta) m = -S(m) theta -> -S(m)/2;
  // S^2 m = theta (theta.m) - t^2 m -> d = theta m^T + (theta.m) I - 2 m theta^T;
  // c(t) -> (dc/dt / t) (S^2 m) theta^T.
  const double t = theta.norm();
  const Eigen::Matrix3d s = skew(theta);
  double c, dc_over_t;
  if (t < 1e-3) {
    c = 1.0 / 12.0 + t * t / 720.0;
    dc_over_t = 1.0 / 360.0 + t * t / 7560.0;
  } else {
    const double h = 0.5 * t;
    const double cot = 1.0 / std::tan(h);
    c = (1.0 - h * cot) / (t * t);
    // d/dt [1 - h cot h] = -cot/2 + h/(2 sin^2 h)
    const double dnum = -0.5 * cot + h / (2.0 * std::sin(h) * std::sin(h));
    const double dc = dnum / (t * t) - 2.0 * (1.0 - h * cot) / (t * t * t);
    dc_over_t = dc / t;
  }
  const Eigen::Matrix3d d_s2m =
      theta * m.transpose() + theta.dot(m) * Eigen::Matrix3d::Identity() - 2.0 * m * theta.transpose();
  return -0.5 * skew(m) + c * d_s2m + dc_over_t * (s * s * m) * theta.transpose();
}

}  // namespace memdem::fem_ref
