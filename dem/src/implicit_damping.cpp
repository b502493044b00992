/// Implicit Rayleigh stiffness damping (I1): assembly, factorisation and the per-step solve.

#include "dem/implicit_damping.h"

#include <algorithm>
#include <cmath>

#include "dem/bond_law.h"
#include "model/errors.h"

namespace memdem::dem {

ImplicitDamping::ImplicitDamping(const Discretization& disc) : disc_(disc) {
  const auto& P = disc.particles;
  const auto& B = disc.bonds;
  for (std::size_t p = 0; p < P.n_particles(); ++p)
    for (int c = 0; c < 6; ++c)
      if (!P.fixed[p][c]) ++n_free_;
  std::vector<std::pair<int, int>> edges;
  edges.reserve(B.n_bonds());
  for (Eigen::Index b = 0; b < B.ends.cols(); ++b) edges.emplace_back(B.ends(0, b), B.ends(1, b));
  ldlt_.analyze(static_cast<int>(P.n_particles()), edges);
  // Refactorisation angle from the stiffest axial-to-shear ratio (see the header): (K_n/K_s) theta^2 <= delta/4.
  double ratio = 0;  // max over bonds of K_s/K_n inverted below
  for (Eigen::Index b = 0; b < B.ends.cols(); ++b)
    ratio = std::max(ratio, B.k_axial(b) / std::min(B.k_shear_y(b), B.k_shear_z(b)));
  if (ratio > 0) refactor_angle_ = std::min(kMaxRefactorAngle, 0.5 * std::sqrt(kInflation / ratio));
  x_.setZero(6, static_cast<Eigen::Index>(P.n_particles()));
}

void ImplicitDamping::factor(double h, double beta, const MassView& mv, const std::vector<Eigen::Quaterniond>& q) {
  const auto& P = disc_.particles;
  const auto& B = disc_.bonds;
  const std::size_t np = P.n_particles();
  h_ = h;
  mass_.resize(static_cast<Eigen::Index>(np));
  J_.resize(np);
  std::vector<BlockLDLT::Block> D(np, BlockLDLT::Block::Zero()), off(B.n_bonds());
  for (std::size_t p = 0; p < np; ++p) {
    const auto pi = static_cast<Eigen::Index>(p);
    const Eigen::Matrix3d R = (q[p] * P.q0(pi)).toRotationMatrix();
    J_[p] = R * mv.inertia(pi).asDiagonal() * R.transpose();
    mass_(pi) = mv.mass(pi);
    D[p].topLeftCorner<3, 3>() = mass_(pi) * Eigen::Matrix3d::Identity();
    D[p].bottomRightCorner<3, 3>() = J_[p];
  }
  const double s = 0.5 * h * beta * (1 + kInflation);
  for (std::size_t b = 0; b < B.n_bonds(); ++b) {
    const int pa = B.ends(0, static_cast<Eigen::Index>(b)), pb = B.ends(1, static_cast<Eigen::Index>(b));
    // Bond frame carried by the geodesic mean rotation of its two particles (corotation).
    const Eigen::Quaterniond qm = q[static_cast<std::size_t>(pa)].slerp(0.5, q[static_cast<std::size_t>(pb)]);
    const Eigen::Matrix3d Et = (qm.toRotationMatrix() * B.frame0(static_cast<Eigen::Index>(b))).transpose();
    Eigen::Matrix<double, 12, 12> T = Eigen::Matrix<double, 12, 12>::Zero();
    for (int k = 0; k < 4; ++k) T.block<3, 3>(3 * k, 3 * k) = Et;
    const Eigen::Matrix<double, 12, 12> K = s * (T.transpose() * bond_local_stiffness(B, b) * T);
    D[static_cast<std::size_t>(pa)] += K.topLeftCorner<6, 6>();
    D[static_cast<std::size_t>(pb)] += K.bottomRightCorner<6, 6>();
    off[b] = K.topRightCorner<6, 6>();
  }
  // Restrained DOFs: unit diagonal, no coupling (their right-hand side is zero, so is their solution).
  for (std::size_t p = 0; p < np; ++p)
    for (int c = 0; c < 6; ++c)
      if (P.fixed[p][c]) {
        D[p].row(c).setZero();
        D[p].col(c).setZero();
        D[p](c, c) = 1;
      }
  for (std::size_t b = 0; b < B.n_bonds(); ++b) {
    const auto pa = static_cast<std::size_t>(B.ends(0, static_cast<Eigen::Index>(b)));
    const auto pb = static_cast<std::size_t>(B.ends(1, static_cast<Eigen::Index>(b)));
    for (int c = 0; c < 6; ++c) {
      if (P.fixed[pa][c]) off[b].row(c).setZero();
      if (P.fixed[pb][c]) off[b].col(c).setZero();
    }
  }
  if (!ldlt_.factor(D, off))
    throw NumericalError("implicit stiffness damping: factorisation of M + dt/2 beta K failed (dt = " +
                         std::to_string(h) + " s, beta = " + std::to_string(beta) + " s)");
  q_factor_ = q;
  ++factorizations_;
}

bool ImplicitDamping::needs_refactor(const std::vector<Eigen::Quaterniond>& q) const {
  if (q_factor_.size() != q.size()) return true;
  // Angle of q q_f^*: 2 acos|w|; compare |w| with cos(angle/2) (no trigonometry per particle).
  const double w_min = std::cos(0.5 * refactor_angle_);
  for (std::size_t p = 0; p < q.size(); ++p)
    if (std::abs((q[p] * q_factor_[p].conjugate()).w()) < w_min) return true;
  return false;
}

void ImplicitDamping::apply(Eigen::Matrix<double, 6, Eigen::Dynamic>& gf,
                            const Eigen::Matrix<double, 6, Eigen::Dynamic>& c) {
  const auto& P = disc_.particles;
  const std::size_t np = P.n_particles();
  x_ = gf - c;
  for (std::size_t p = 0; p < np; ++p)
    for (int k = 0; k < 6; ++k)
      if (P.fixed[p][k]) x_(k, static_cast<Eigen::Index>(p)) = 0;
  // (I1) divided by h: (M + h/2 (1 + delta) beta K) (dV/h) = F; the kick force is M (dV/h).
  ldlt_.solve(x_);
  for (std::size_t p = 0; p < np; ++p) {
    const auto pi = static_cast<Eigen::Index>(p);
    Eigen::Matrix<double, 6, 1> mdv;
    mdv.head<3>() = mass_(pi) * x_.col(pi).head<3>();
    mdv.tail<3>() = J_[p] * x_.col(pi).tail<3>();
    for (int k = 0; k < 6; ++k)
      if (!P.fixed[p][k]) gf(k, pi) = mdv(k) + c(k, pi);
  }
}

}  // namespace memdem::dem
