/// Ground-motion components (model.h GroundMotion): the record's value and its exact integrals, and the
/// model's uniform / multi-support ground motion (doc/theory.md D23 / F15).

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "model/model.h"

namespace memdem::model {

namespace {
/// Relative rounding of t / dt (in samples) still counted as the last sample of a record.
constexpr double kSampleRounding = 1e-12;
}  // namespace

double GroundMotion::operator()(double t) const {
  t -= time_shift;
  if (t < 0 || t > duration || acc.empty() || dt <= 0) return 0;
  const double x = t / dt;
  const auto k = static_cast<std::size_t>(std::floor(x));
  if (k + 1 >= acc.size()) {
    // At (or a rounding error past) the last sample: its value; beyond the record: zero. t / dt carries a
    // relative rounding error of a few ulps when t is written in decimal (0.07 / 0.01 = 7.000000000000001).
    const double last = static_cast<double>(acc.size() - 1);
    return x - last <= kSampleRounding * std::max(1.0, last) ? acc.back() : 0.0;
  }
  const double w = x - static_cast<double>(k);
  return (1 - w) * acc[k] + w * acc[k + 1];
}

void GroundMotion::integrate() {
  // a linear on [t_k, t_k+1]: v_k+1 = v_k + dt (a_k + a_k+1) / 2, d_k+1 = d_k + dt v_k + dt^2 (a_k / 3 + a_k+1 / 6).
  vel_.assign(acc.size(), 0.0);
  disp_.assign(acc.size(), 0.0);
  for (std::size_t k = 0; k + 1 < acc.size(); ++k) {
    vel_[k + 1] = vel_[k] + dt * 0.5 * (acc[k] + acc[k + 1]);
    disp_[k + 1] = disp_[k] + dt * vel_[k] + dt * dt * (acc[k] / 3 + acc[k + 1] / 6);
  }
}

void GroundMotion::local(double t, double& v, double& d) const {
  if (vel_.size() != acc.size()) throw std::logic_error("GroundMotion: velocity/displacement before integrate()");
  v = d = 0;
  if (acc.empty() || dt <= 0 || t <= 0) return;
  // Within the record: the exact integral of the linear interpolant from sample k; after `duration` the
  // acceleration is zero, so v holds its value at `duration` and d grows linearly.
  const double tc = std::min(t, duration);
  const auto k = std::min<std::size_t>(static_cast<std::size_t>(std::floor(tc / dt)), acc.size() - 1);
  const double tau = tc - static_cast<double>(k) * dt;
  const double a0 = acc[k], slope = k + 1 < acc.size() ? (acc[k + 1] - acc[k]) / dt : 0.0;
  v = vel_[k] + tau * a0 + 0.5 * tau * tau * slope;
  d = disp_[k] + tau * vel_[k] + 0.5 * tau * tau * a0 + tau * tau * tau * slope / 6;
  if (t > tc) d += v * (t - tc);
}

double GroundMotion::velocity(double t) const {
  double v, d;
  local(t - time_shift, v, d);
  return v;
}

double GroundMotion::displacement(double t) const {
  double v, d;
  local(t - time_shift, v, d);
  return d;
}

double GroundMotion::peak_displacement(double t_end) const {
  double peak = std::abs(displacement(t_end));
  for (std::size_t k = 0; k < acc.size(); ++k) {
    const double t = time_shift + static_cast<double>(k) * dt;
    if (t > t_end) break;
    peak = std::max(peak, std::abs(displacement(t)));
  }
  return peak;
}

bool Support::ground_driven() const {
  for (int f : prescribed_function)
    if (f == kGroundMotionFunction) return true;
  return false;
}

bool Model::multi_support_excitation() const {
  for (const GroundMotion& g : ground_motions)
    if (!g.supports.empty()) return true;
  return false;
}

Eigen::Vector3d Model::ground_acceleration(double t) const {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  for (const GroundMotion& g : ground_motions) a += g(t) * g.direction;
  return a;
}

bool Model::ground_moves(std::size_t k, int node) const {
  const std::vector<int>& s = ground_motions[k].supports;
  return s.empty() || std::find(s.begin(), s.end(), node) != s.end();
}

Eigen::Vector3d Model::ground_displacement_at(int node, double t) const {
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < ground_motions.size(); ++k)
    if (ground_moves(k, node)) d += ground_motions[k].displacement(t) * ground_motions[k].direction;
  return d;
}

Eigen::Vector3d Model::ground_acceleration_at(int node, double t) const {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < ground_motions.size(); ++k)
    if (ground_moves(k, node)) a += ground_motions[k](t) * ground_motions[k].direction;
  return a;
}

Eigen::Vector3d Model::ground_velocity_at(int node, double t) const {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < ground_motions.size(); ++k)
    if (ground_moves(k, node)) v += ground_motions[k].velocity(t) * ground_motions[k].direction;
  return v;
}

}  // namespace memdem::model
