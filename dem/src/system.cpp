/// The explicit step: bond evaluation, deterministic gather, leapfrog kick and NO_SQUISH drift.

#include "dem/system.h"

#include "dem/static_relaxation.h"
#include "dem/distributed_loads.h"

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace memdem::dem {

namespace {

/// Half-angles below this use the Taylor series of sin and cos (truncation < a^8/8! ~ 2.5e-21).
constexpr double kSmallAngle = 1e-2;


/// Body axis k of a symmetric top (the other two principal moments equal to 1e-12), or -1.
inline int symmetry_axis(const Eigen::Vector3d& I) {
  const double tol = 1e-12 * I.maxCoeff();
  if (std::abs(I(0) - I(1)) <= tol) return 2;
  if (std::abs(I(1) - I(2)) <= tol) return 0;
  if (std::abs(I(0) - I(2)) <= tol) return 1;
  return -1;
}

/// sin(x)/x and cos(x) from x^2 (series below kSmallAngle: no square root).
inline void sinc_cos(double x2, double& sinc, double& c) {
  if (x2 < kSmallAngle * kSmallAngle) {
    sinc = 1 - x2 * (1.0 / 6) * (1 - x2 * (1.0 / 20) * (1 - x2 * (1.0 / 42)));
    c = 1 - 0.5 * x2 * (1 - x2 * (1.0 / 12) * (1 - x2 * (1.0 / 30)));
  } else {
    const double x = std::sqrt(x2);
    sinc = std::sin(x) / x;
    c = std::cos(x);
  }
}

/// Column k of R(Q) (the body axis e_k in global axes) for a unit quaternion Q: 10 flops, not a full rotation.
inline Eigen::Vector3d body_axis(const Eigen::Quaterniond& Q, int k) {
  const double w = Q.w(), x = Q.x(), y = Q.y(), z = Q.z();
  switch (k) {
    case 0: return {1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)};
    case 1: return {2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)};
    default: return {2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)};
  }
}

/// The global inertia tensor J = R diag(I) R^T of a particle at orientation Q (principal axes -> global),
/// applied to vectors. A symmetric top (axis a = Q e_k, moments I_k and I_p) needs no matrix:
/// J x = I_p x + (I_k - I_p)(a.x) a, J^-1 x = x/I_p + (1/I_k - 1/I_p)(a.x) a.
class GlobalInertia {
 public:
  GlobalInertia(const Eigen::Quaterniond& Q, const System::Rotor& r) : k_(r.k) {
    if (k_ >= 0) {
      a_ = body_axis(Q, k_);
      ip_ = r.ip;
      ik_ = r.I(k_);
      inv_ip_ = r.inv_ip;
      dinv_ = r.dinv;
    } else {
      R_ = Q.toRotationMatrix();
      I_ = r.I;
      inv_I_ = r.inv_I;
    }
  }
  Eigen::Vector3d inverse_times(const Eigen::Vector3d& x) const {
    if (k_ >= 0) return inv_ip_ * x + (dinv_ * a_.dot(x)) * a_;
    return R_ * (R_.transpose() * x).cwiseProduct(inv_I_);
  }
  Eigen::Vector3d times(const Eigen::Vector3d& x) const {
    if (k_ >= 0) return ip_ * x + ((ik_ - ip_) * a_.dot(x)) * a_;
    return R_ * (R_.transpose() * x).cwiseProduct(I_);
  }
  Eigen::Matrix3d inverse_matrix() const {
    if (k_ >= 0) return inv_ip_ * Eigen::Matrix3d::Identity() + dinv_ * a_ * a_.transpose();
    return R_ * inv_I_.asDiagonal() * R_.transpose();
  }

 private:
  int k_;
  Eigen::Vector3d a_, I_, inv_I_;
  Eigen::Matrix3d R_;
  double ip_ = 0, ik_ = 0, inv_ip_ = 0, dinv_ = 0;
};

}  // namespace

System::System(const model::Model& model, const Discretization& disc) : model_(model), disc_(disc) {
  const auto& P = disc.particles;
  const auto np = static_cast<Eigen::Index>(P.n_particles());
  u.setZero(3, np);
  v.setZero(3, np);
  q.assign(P.n_particles(), Eigen::Quaterniond::Identity());
  dq.assign(P.n_particles(), Eigen::Quaterniond::Identity());
  L.setZero(3, np);
  build_rotors();
  sums_.setZero(9, (np + kSumBlock - 1) / kSumBlock);
  for (const auto& l : model.loads) {
    ParticleLoad pl;
    pl.particle = l.node;  // particle i < n_nodes is node i
    pl.force = l.force;
    pl.moment = l.moment;
    pl.function = l.function;
    pl.permanent = l.permanent;
    loads_.push_back(pl);
    loaded_.push_back(l.node);
  }
  for (const ParticleLoad& pl : distributed_particle_loads(model, disc)) {  // (D15), (D16)
    loads_.push_back(pl);
    loaded_.push_back(pl.particle);
  }
  std::sort(loaded_.begin(), loaded_.end());
  loaded_.erase(std::unique(loaded_.begin(), loaded_.end()), loaded_.end());
  load_slot_.assign(P.n_particles(), -1);
  for (std::size_t k = 0; k < loaded_.size(); ++k) load_slot_[static_cast<std::size_t>(loaded_[k])] = static_cast<int>(k);
  f_ext.setZero(3, static_cast<Eigen::Index>(loaded_.size()));
  t_ext.setZero(3, static_cast<Eigen::Index>(loaded_.size()));
  init_supports();
  prepare_bond_arrays();
}

void System::build_rotors() {
  const auto& P = disc_.particles;
  const std::size_t n = mass_.size() ? static_cast<std::size_t>(mass_.size()) : P.kinds.size();
  rotors_.assign(n, Rotor{});
  for (std::size_t i = 0; i < n; ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    const double m = mass_.size() ? mass_(ii) : P.kinds[i].mass;
    Rotor& r = rotors_[i];
    r.I = mass_.size() ? Eigen::Vector3d(inertia_.col(ii)) : P.kinds[i].inertia;
    r.inv_mass = 1.0 / m;
    r.inv_I = r.I.cwiseInverse();
    r.k = symmetry_axis(r.I);
    if (r.k >= 0) {
      r.ip = 0.5 * (r.I((r.k + 1) % 3) + r.I((r.k + 2) % 3));
      r.inv_ip = 1.0 / r.ip;
      r.dinv = 1.0 / r.I(r.k) - r.inv_ip;
    }
  }
}

void System::set_masses(Eigen::VectorXd m, Eigen::Matrix3Xd I) {
  mass_ = std::move(m);
  inertia_ = std::move(I);
  build_rotors();
  if (implicit) implicit->factor(dt, beta, mass_view(), q);
}

Eigen::Vector3d System::angular_velocity(Eigen::Index p) const {
  return GlobalInertia(q[static_cast<std::size_t>(p)] * disc_.particles.q0(p), rotor(p)).inverse_times(L.col(p));
}

void System::prepare_bond_arrays() {
  // The incremental law's history, or the total law's dashpot history, and the dashpot load parts only
  // where the settings need them (memory per bond, issue 7). The rotation increments only where used.
  const bool dashpots = beta > 0;
  if (total_law && !implicit && !dq.empty()) std::vector<Eigen::Quaterniond>().swap(dq);
  if (loads_ready_ && loads_total_ == total_law && loads_dashpots_ == dashpots) return;
  const auto& B = disc_.bonds;
  if (!loads_ready_ || loads_total_ != total_law) {
    bond_state.reset(B, disc_.particles.x0, total_law && dashpots);
    bond_loads.resize(B.n_bonds(), dashpots);  // the incremental law's history too
  } else {
    if (total_law && dashpots && bond_state.def_old.cols() == 0)
      bond_state.def_old.setZero(6, static_cast<Eigen::Index>(B.n_bonds()));
    if (dashpots != bond_loads.has_dashpots()) {
      bond_loads.fd_b.setZero(3, dashpots ? static_cast<Eigen::Index>(B.n_bonds()) : 0);
      bond_loads.md_b.setZero(3, dashpots ? static_cast<Eigen::Index>(B.n_bonds()) : 0);
    }
  }
  loads_ready_ = true;
  loads_total_ = total_law;
  loads_dashpots_ = dashpots;
}

void System::set_loads(double t) {
  f_ext.setZero();
  t_ext.setZero();
  for (const auto& l : loads_) {
    const double s = l.function >= 0 ? model_.functions[l.function](t) : 1.0;
    f_ext.col(load_slot(l.particle)) += s * l.force;
    t_ext.col(load_slot(l.particle)) += s * l.moment;
  }
}

void System::set_static_loads(double factor) {
  f_ext.setZero();
  t_ext.setZero();
  for (const auto& l : loads_) {
    const double s = static_stage == StaticStage::proportional ? factor
                     : static_stage == StaticStage::preload    ? (l.permanent ? factor : 0.0)
                                                               : (l.permanent ? 1.0 : factor);  // (R10)
    f_ext.col(load_slot(l.particle)) += s * l.force;
    t_ext.col(load_slot(l.particle)) += s * l.moment;
  }
}

void System::evaluate_bonds() {
  prepare_bond_arrays();
  const auto nb = static_cast<long>(disc_.bonds.n_bonds());
  const double bdt = dt > 0 ? beta / dt : 0.0;
  const int nt = nb < parallel_minimum ? 1 : (threads > 0 ? threads : omp_get_max_threads());
  // Static chunks of bonds per thread: every bond is computed the same way whatever the thread count.
#pragma omp parallel num_threads(nt)
  {
    const int tid = omp_get_thread_num(), nth = omp_get_num_threads();
    const long chunk = (nb + nth - 1) / nth;
    const long b0 = std::min(nb, tid * chunk), b1 = std::min(nb, b0 + chunk);
    if (total_law)
      total_bond_loads(disc_.bonds, disc_.particles.x0, u, q, bdt, bond_state, bond_loads, static_cast<std::size_t>(b0),
                       static_cast<std::size_t>(b1));
    else
      incremental_bond_loads(disc_.bonds, disc_.particles.x0, u, dq, bdt, bond_state, bond_loads, static_cast<std::size_t>(b0),
                             static_cast<std::size_t>(b1));
  }
}

void System::enable_implicit_damping() {
  implicit = std::make_unique<ImplicitDamping>(disc_);
  implicit->factor(dt, beta, mass_view(), q);
  if (dq.size() != q.size()) dq.assign(q.size(), Eigen::Quaterniond::Identity());
  gf_.setZero(6, u.cols());
  spin_.setZero(6, u.cols());
  gathered_.setZero(12, u.cols());
}

void System::gather_bond_loads(Eigen::Matrix<double, 6, Eigen::Dynamic>& out) const {
  const long np = static_cast<long>(disc_.particles.n_particles());
  out.resize(6, np);
  const int nt = np < parallel_minimum ? 1 : (threads > 0 ? threads : omp_get_max_threads());
#pragma omp parallel for schedule(static) num_threads(nt)
  for (long pl = 0; pl < np; ++pl) {
    Eigen::Vector3d fi, ti, fd, td;
    gather(pl, fi, ti, fd, td);
    out.col(pl) << fi, ti;
  }
}

void System::gather(long pl, Eigen::Vector3d& fi, Eigen::Vector3d& ti, Eigen::Vector3d& fd,
                    Eigen::Vector3d& td) const {
  // (D4) the particle's bonds in their fixed order; torques about the centre from the couple at C and the
  // force's moment, arm x_C - x_B = -d/2 (= x_C - x_A for the force -f on A).
  const auto& P = disc_.particles;
  const BondLoads& bl = bond_loads;
  const bool dash = bl.has_dashpots();
  fi.setZero();
  ti.setZero();
  fd.setZero();
  td.setZero();
  // One bond end: force f and couple m at C on B (A gets -f, -m), torque arm x_C - x_p = -d/2 for either end.
  const auto add_end = [](bool on_b, const Eigen::Vector3d& rb, const Eigen::Vector3d& f, const Eigen::Vector3d& m,
                          Eigen::Vector3d& force, Eigen::Vector3d& torque) {
    const Eigen::Vector3d arm = rb.cross(f);
    if (on_b) {
      force += f;
      torque += arm + m;
    } else {
      force -= f;
      torque += arm - m;
    }
  };
  for (int k = P.adj_start[pl]; k < P.adj_start[pl + 1]; ++k) {
    const int b = P.adj_bond[k];
    const bool on_b = P.adj_side[k] != 0;
    // The bond vector of the evaluation (not x0 + u: the fused pass has already drifted earlier blocks).
    const Eigen::Vector3d rb = -0.5 * bond_state.d_old.col(b);
    add_end(on_b, rb, bl.f_b.col(b), bl.m_b.col(b), fi, ti);
    if (dash) add_end(on_b, rb, bl.fd_b.col(b), bl.md_b.col(b), fd, td);
  }
  if (pl < static_cast<long>(spring_slot_.size()) && spring_slot_[static_cast<std::size_t>(pl)] >= 0)
    add_support_springs(pl, fi, ti, fd, td);  // (D21)
  if (dash) {  // totals: spring + dashpot
    fi += fd;
    ti += td;
  }
}

void System::kick_particle(long pl, double* sums) {
  const auto& P = disc_.particles;
  const auto p = static_cast<Eigen::Index>(pl);
  const double h = dt, c_damp = mass_damping;
  const auto& fx = P.fixed[static_cast<std::size_t>(pl)];
  Eigen::Vector3d fi, ti, fd, td;
  if (implicit) {  // gathered by the implicit pre-pass of this step
    fi = gathered_.col(p).segment<3>(0);
    ti = gathered_.col(p).segment<3>(3);
    fd = gathered_.col(p).segment<3>(6);
    td = gathered_.col(p).segment<3>(9);
  } else {
    gather(pl, fi, ti, fd, td);
  }
  const double m = mass(p);
  const Rotor& rot = rotor(p);
  const GlobalInertia J(q[pl] * P.q0(p), rot);  // at q(n)
  const Eigen::Vector3d v_old = v.col(p), L_old = L.col(p);
  const Eigen::Vector3d w_old = J.inverse_times(L_old);

  // External loads with the relative-formulation base excitation F = -m a_g r (real mass, THEORY 1.7).
  const int slot = load_slot_[static_cast<std::size_t>(pl)];
  Eigen::Vector3d fe = slot >= 0 ? Eigen::Vector3d(f_ext.col(slot)) : Eigen::Vector3d::Zero();
  fe -= P.mass(p) * ground_acc;
  const Eigen::Vector3d te = slot >= 0 ? Eigen::Vector3d(t_ext.col(slot)) : Eigen::Vector3d::Zero();
  // (D11) mass-proportional damping with the lagged (half-step) velocities; (D23) relative to the
  // quasi-static velocity of a multi-support excitation.
  Eigen::Vector3d fm = -c_damp * m * v_old, tm = -c_damp * L_old;
  if (quasi_static_velocity.cols() > 0) {
    fm += c_damp * m * quasi_static_velocity.col(p).head<3>();
    tm += c_damp * J.times(quasi_static_velocity.col(p).tail<3>());
  }
  if (implicit) {
    // (I1) correction of the stiffness dashpots: kick with M_f dV / h instead of the explicit total; the
    // difference is a damping force (energy bookkeeping).
    const Eigen::Vector3d cf = gf_.col(p).head<3>() - (fi + fe + fm);
    const Eigen::Vector3d ct = gf_.col(p).tail<3>() - (ti + te + tm);
    fi += cf;
    fd += cf;
    ti += ct;
    td += ct;
  }

  double res2 = 0, load2 = 0, rq_num = 0, rq_den = 0, rq2_num = 0, rq2_den = 0;
  if (StaticTracking* st = static_tracking) {
    // Out-of-balance spring + external loads over the free DOFs (fi, ti hold no dashpots: beta = 0).
    const Eigen::Vector3d spring_f = fi - fd, spring_t = ti - td;
    for (int c = 0; c < 3; ++c) {
      if (!fx[c]) {
        res2 += (fe(c) + spring_f(c)) * (fe(c) + spring_f(c));
        load2 += fe(c) * fe(c);
      }
      if (!fx[3 + c]) {
        res2 += (te(c) + spring_t(c)) * (te(c) + spring_t(c));
        load2 += te(c) * te(c);
      }
    }
    // Rayleigh quotient (u . K u) / (u . M u) of the displacement u since the level started (Underwood 1983;
    // u is dominated by the slow modes): secant, K u ~ -(f(u) - f(u_start)), or (diagonal_quotient) with
    // Underwood's local diagonal stiffness of the last step, K_ii ~ -(f_i(n) - f_i(n-1)) / du_i(n-1/2).
    const Eigen::Vector3d du = u.col(p) - st->u_start.col(p), dth = st->rot_acc.col(p);
    const Eigen::Vector3d ddu = h * v_old, ddth = h * w_old;
    if (st->diagonal_quotient) {
      for (int c = 0; c < 3; ++c) {
        if (ddu(c) != 0) rq_num -= du(c) * du(c) * (spring_f(c) - st->f_int(c, p)) / ddu(c);
        if (ddth(c) != 0) rq_num -= dth(c) * dth(c) * (spring_t(c) - st->t_int(c, p)) / ddth(c);
      }
    } else {
      rq_num = -(du.dot(spring_f - st->f_int_old.col(p)) + dth.dot(spring_t - st->t_int_old.col(p)));
    }
    rq_den = m * du.squaredNorm() + dth.dot(J.times(dth));
    // Fallback: Rayleigh quotient of the last step's increment, K du ~ -(f(n) - f(n-1)).
    rq2_num = -(ddu.dot(spring_f - st->f_int.col(p)) + ddth.dot(spring_t - st->t_int.col(p)));
    rq2_den = m * ddu.squaredNorm() + ddth.dot(J.times(ddth));
    st->f_int.col(p) = spring_f;
    st->t_int.col(p) = spring_t;
  }

  // (D4) kick of translations; supports zero the restrained velocity components (global axes).
  Eigen::Vector3d v_new = v_old + (h * rot.inv_mass) * (fi + fe + fm);
  for (int c = 0; c < 3; ++c)
    if (fx[c]) v_new(c) = 0;
  double support_work = 0;
  if (pl < static_cast<long>(prescribed_slot_.size()) && prescribed_slot_[static_cast<std::size_t>(pl)] >= 0)
    kick_prescribed(pl, fi + fe + fm, ti + te + tm, v_old, v_new, support_work);  // (D22)
  // (D5) kick of the angular momentum with the torque at q(n).
  Eigen::Vector3d L_new = L_old + h * (ti + te + tm);
  const bool all_rot = fx[3] && fx[4] && fx[5];
  const bool any_rot = fx[3] || fx[4] || fx[5];
  if (all_rot) {
    L_new.setZero();
  } else if (any_rot) {
    // Constraint impulse along the restrained global axes such that those omega components vanish:
    // L += P lambda, lambda = -(P^T Jinv P)^-1 P^T Jinv L.
    const Eigen::Matrix3d Jinv = J.inverse_matrix();
    int idx[3], nr = 0;
    for (int c = 0; c < 3; ++c)
      if (fx[3 + c]) idx[nr++] = c;
    const Eigen::Vector3d w = Jinv * L_new;
    if (nr == 1) {
      L_new(idx[0]) -= w(idx[0]) / Jinv(idx[0], idx[0]);
    } else {
      Eigen::Matrix2d S;
      S << Jinv(idx[0], idx[0]), Jinv(idx[0], idx[1]), Jinv(idx[1], idx[0]), Jinv(idx[1], idx[1]);
      const Eigen::Vector2d lam = -S.inverse() * Eigen::Vector2d(w(idx[0]), w(idx[1]));
      L_new(idx[0]) += lam(0);
      L_new(idx[1]) += lam(1);
    }
  }
  const Eigen::Vector3d w_new = J.inverse_times(L_new);

  // Energy bookkeeping with the leapfrog velocities: work = F(n) . (v(n-1/2) + v(n+1/2))/2 dt.
  const Eigen::Vector3d va = 0.5 * (v_old + v_new), wa = 0.5 * (w_old + w_new);
  sums[0] += 0.5 * (m * v_new.squaredNorm() + L_new.dot(w_new));
  sums[1] += h * (fe.dot(va) + te.dot(wa)) + support_work;
  sums[2] += -h * ((fd + fm).dot(va) + (td + tm).dot(wa));
  sums[3] += res2;
  sums[4] += load2;
  sums[5] += rq_num;
  sums[6] += rq_den;
  sums[7] += rq2_num;
  sums[8] += rq2_den;

  v.col(p) = v_new;
  L.col(p) = L_new;
}

void System::drift_block(long p0, long p1) {
  const auto& P = disc_.particles;
  const double h = dt;
  // Symmetric tops rotate exactly (below). The other free rotors (joints, unequal Iy, Iz)
  // take the NO_SQUISH splitting, in local structure-of-arrays form: each sub-flow is a short chain
  // of dependent operations, so the sub-flows run particle-inner (independent iterations the compiler can
  // vectorise and pipeline) instead of one particle after the other (latency-bound).
  constexpr int kMax = static_cast<int>(kSumBlock);
  alignas(64) double Qw[kMax], Qv[3][kMax], pib[3][kMax], invI[3][kMax], A[kMax], SH[kMax], CH[kMax];
  int idx[kMax];
  int nr = 0;
  // Symmetric tops, also particle-inner: old rotation q, axis a = Q e_k, angular momentum, half angles.
  alignas(64) double Sq[4][kMax], Sa[3][kMax], SL[3][kMax], HB[kMax], HE[kMax], X2[kMax], Y2[kMax];
  int sidx[kMax];
  int ns = 0;
  const bool keep_dq = !dq.empty();
  for (long pl = p0; pl < p1; ++pl) {
    const auto p = static_cast<Eigen::Index>(pl);
    const auto& fx = P.fixed[static_cast<std::size_t>(pl)];
    // Translation, then the free rotor with L(n+1/2) (exact sub-flows, norm preserving).
    u.col(p) += h * v.col(p);
    const bool any_rot = fx[3] || fx[4] || fx[5];
    // omega(n+1/2) = J(q(n))^-1 L(n+1/2), as the kick formed it (its restrained components are zero).
    if (static_tracking || (any_rot && !(fx[3] && fx[4] && fx[5]))) {
      const Eigen::Vector3d w = angular_velocity(p);
      if (static_tracking) static_tracking->rot_acc.col(p) += h * w;
      if (any_rot && !(fx[3] && fx[4] && fx[5]) && L.col(p).squaredNorm() != 0) {
        // Partially restrained rotation: spin with the projected omega (restrained components exactly zero);
        // the gyroscopic precession of the free rotor would re-introduce them. Few particles, first order in
        // the gyroscopic term only.
        const Eigen::Quaterniond q_old = q[pl];
        const Eigen::Quaterniond qn = (quaternion_exp(h * w) * q_old).normalized();
        q[pl] = qn;
        if (keep_dq) dq[pl] = (qn * q_old.conjugate()).normalized();
        continue;
      }
    }
    const Eigen::Vector3d Lp = L.col(p);
    if (any_rot || Lp.squaredNorm() == 0) {
      if (keep_dq) dq[pl] = Eigen::Quaterniond::Identity();
      if (any_rot && pl < static_cast<long>(prescribed_slot_.size()) &&
          prescribed_slot_[static_cast<std::size_t>(pl)] >= 0)
        drift_prescribed(pl);  // (D22)
      continue;
    }
    const Eigen::Quaterniond Q = q[pl] * P.q0(p);  // body orientation: principal axes -> global
    const Rotor& rot = rotor(p);
    const int k = rot.k;
    if (k >= 0) {  // most particles (interior particles of members with Iy = Iz): exact, no splitting
      const Eigen::Vector3d a = body_axis(Q, k);
      const Eigen::Quaterniond& qo = q[pl];
      Sq[0][ns] = qo.w();
      for (int c = 0; c < 3; ++c) {
        Sq[1 + c][ns] = qo.vec()(c);
        Sa[c][ns] = a(c);
        SL[c][ns] = Lp(c);
      }
      HB[ns] = 0.5 * h * Lp.dot(a) * rot.dinv;  // half the spin angle about a
      HE[ns] = 0.5 * h * rot.inv_ip;             // half the precession angle per |L|
      sidx[ns++] = static_cast<int>(pl);
      continue;
    }
    const Eigen::Vector3d pb = Q.conjugate() * Lp;  // body-frame angular momentum
    Qw[nr] = Q.w();
    for (int c = 0; c < 3; ++c) {
      Qv[c][nr] = Q.vec()(c);
      pib[c][nr] = pb(c);
      invI[c][nr] = rot.inv_I(c);
    }
    idx[nr++] = static_cast<int>(pl);
  }
  // One exact sub-flow about principal body axis k for time hk: the body turns by phi = hk pi_k / I_k about
  // e_k (Q <- Q (cos(phi/2), sin(phi/2) e_k)), the body angular momentum by -phi about e_k.
  auto sub_flow = [&](int k, double hk) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    for (int r = 0; r < nr; ++r) A[r] = 0.5 * hk * pib[k][r] * invI[k][r];
    // Taylor series (next terms below 1e-18 relative for |a| < kSmallAngle), reciprocal constants.
    constexpr double c6 = 1.0 / 6, c20 = 1.0 / 20, c42 = 1.0 / 42, c12 = 1.0 / 12, c30 = 1.0 / 30;
    for (int r = 0; r < nr; ++r) {
      const double a = A[r], a2 = a * a;
      SH[r] = a * (1 - a2 * c6 * (1 - a2 * c20 * (1 - a2 * c42)));
      CH[r] = 1 - 0.5 * a2 * (1 - a2 * c12 * (1 - a2 * c30));
    }
    for (int r = 0; r < nr; ++r)
      if (std::abs(A[r]) >= kSmallAngle) {
        SH[r] = std::sin(A[r]);
        CH[r] = std::cos(A[r]);
      }
    double* vk = Qv[k];
    double* vi = Qv[i];
    double* vj = Qv[j];
    double* pi_i = pib[i];
    double* pi_j = pib[j];
    for (int r = 0; r < nr; ++r) {
      const double ch = CH[r], sh = SH[r];
      // Q (ch, sh e_k): w' = w ch - sh v_k, v' = ch v + sh w e_k + sh v x e_k, v x e_k = (v_j along i, -v_i along j).
      const double w = Qw[r], xk = vk[r], xi = vi[r], xj = vj[r];
      Qw[r] = w * ch - sh * xk;
      vk[r] = ch * xk + sh * w;
      vi[r] = ch * xi + sh * xj;
      vj[r] = ch * xj - sh * xi;
      const double c = 1 - 2 * sh * sh, s = 2 * sh * ch;  // cos(phi), sin(phi)
      const double pa = pi_i[r], pb = pi_j[r];
      pi_i[r] = c * pa + s * pb;
      pi_j[r] = -s * pa + c * pb;
    }
  };
  // (D5) Exact free rotor of a symmetric top (moment I_k about the body axis a = Q e_k, I_p about the others):
  // H = |L|^2/(2 I_p) + (L.a)^2 (1/I_k - 1/I_p)/2, whose two terms commute, so Q(h) = E B Q(0): B the turn by
  // h (L.a)(1/I_k - 1/I_p) about a (the spin relative to the precession), E the turn by h |L|/I_p about L.
  // Half-angle sines and cosines from the squared angles by series (no square root), sin/cos above
  // kSmallAngle; then q <- normalise(E B q), dq = q_new q_old^*.
  constexpr double c6 = 1.0 / 6, c20 = 1.0 / 20, c42 = 1.0 / 42, c12 = 1.0 / 12, c30 = 1.0 / 30;
  for (int r = 0; r < ns; ++r) {
    X2[r] = HB[r] * HB[r];
    Y2[r] = HE[r] * HE[r] * (SL[0][r] * SL[0][r] + SL[1][r] * SL[1][r] + SL[2][r] * SL[2][r]);
  }
  alignas(64) double SB[kMax], CB[kMax], SE[kMax], CE[kMax];  // sin(x)/x, cos(x) of both half angles
  for (int r = 0; r < ns; ++r) {
    const double x2 = X2[r], y2 = Y2[r];
    SB[r] = 1 - x2 * c6 * (1 - x2 * c20 * (1 - x2 * c42));
    CB[r] = 1 - 0.5 * x2 * (1 - x2 * c12 * (1 - x2 * c30));
    SE[r] = 1 - y2 * c6 * (1 - y2 * c20 * (1 - y2 * c42));
    CE[r] = 1 - 0.5 * y2 * (1 - y2 * c12 * (1 - y2 * c30));
  }
  for (int r = 0; r < ns; ++r) {
    if (X2[r] >= kSmallAngle * kSmallAngle) {
      const double x = std::sqrt(X2[r]);
      SB[r] = std::sin(x) / x;
      CB[r] = std::cos(x);
    }
    if (Y2[r] >= kSmallAngle * kSmallAngle) {
      const double y = std::sqrt(Y2[r]);
      SE[r] = std::sin(y) / y;
      CE[r] = std::cos(y);
    }
  }
  for (int r = 0; r < ns; ++r) {
    // B = (cb, sb a), E = (ce, se L) with sb = sinc * half angle, se = sinc * h / (2 I_p).
    const double bw = CB[r], sb = SB[r] * HB[r];
    const double bx = sb * Sa[0][r], by = sb * Sa[1][r], bz = sb * Sa[2][r];
    const double ew = CE[r], se = SE[r] * HE[r];
    const double ex = se * SL[0][r], ey = se * SL[1][r], ez = se * SL[2][r];
    // M = E B
    const double mw = ew * bw - ex * bx - ey * by - ez * bz;
    const double mx = ew * bx + ex * bw + ey * bz - ez * by;
    const double my = ew * by + ey * bw + ez * bx - ex * bz;
    const double mz = ew * bz + ez * bw + ex * by - ey * bx;
    // q_new = M q_old, normalised
    const double qw = Sq[0][r], qx = Sq[1][r], qy = Sq[2][r], qz = Sq[3][r];
    double nw = mw * qw - mx * qx - my * qy - mz * qz;
    double nx = mw * qx + mx * qw + my * qz - mz * qy;
    double ny = mw * qy + my * qw + mz * qx - mx * qz;
    double nz = mw * qz + mz * qw + mx * qy - my * qx;
    const double inv = 1.0 / std::sqrt(nw * nw + nx * nx + ny * ny + nz * nz);
    nw *= inv;
    nx *= inv;
    ny *= inv;
    nz *= inv;
    // dq = q_new q_old^*, then the new rotation (stored in place of the old)
    HB[r] = nw * qw + nx * qx + ny * qy + nz * qz;
    X2[r] = -nw * qx + nx * qw - ny * qz + nz * qy;
    Y2[r] = -nw * qy + ny * qw - nz * qx + nx * qz;
    HE[r] = -nw * qz + nz * qw - nx * qy + ny * qx;
    Sq[0][r] = nw;
    Sq[1][r] = nx;
    Sq[2][r] = ny;
    Sq[3][r] = nz;
  }
  for (int r = 0; r < ns; ++r) {
    const auto pl = static_cast<std::size_t>(sidx[r]);
    q[pl] = Eigen::Quaterniond(Sq[0][r], Sq[1][r], Sq[2][r], Sq[3][r]);
    if (keep_dq) dq[pl] = Eigen::Quaterniond(HB[r], X2[r], Y2[r], HE[r]);
  }

  sub_flow(2, 0.5 * h);
  sub_flow(1, 0.5 * h);
  sub_flow(0, h);
  sub_flow(1, 0.5 * h);
  sub_flow(2, 0.5 * h);
  for (int r = 0; r < nr; ++r) {
    const long pl = idx[r];
    Eigen::Quaterniond Q(Qw[r], Qv[0][r], Qv[1][r], Qv[2][r]);
    Q.normalize();
    // Q is normalised every step and q, dq are rebuilt from it: their own normalisation would only move
    // round-off (|q| - 1 stays ~1e-16 without it).
    const Eigen::Quaterniond qn = Q * P.q0(pl).conjugate();
    if (keep_dq) dq[pl] = qn * q[pl].conjugate();
    q[pl] = qn;
  }
}

StepSums System::pass(bool do_kick, bool do_drift) {
  const auto& P = disc_.particles;
  const long np = static_cast<long>(P.n_particles());
  const int nt = np < parallel_minimum ? 1 : (threads > 0 ? threads : omp_get_max_threads());
  if (do_kick && implicit) {
    // (I1): the total explicit force of every particle, then the implicit velocity increment.
    const double h = dt, c_damp = mass_damping;
    if (implicit->needs_refactor(q)) implicit->factor(dt, beta, mass_view(), q);
#pragma omp parallel for schedule(static) num_threads(nt)
    for (long pl = 0; pl < np; ++pl) {
      const auto p = static_cast<Eigen::Index>(pl);
      Eigen::Vector3d fi, ti, fd, td;
      gather(pl, fi, ti, fd, td);
      gathered_.col(p) << fi, ti, fd, td;
      const int slot = load_slot_[static_cast<std::size_t>(pl)];
      Eigen::Vector3d fe = slot >= 0 ? Eigen::Vector3d(f_ext.col(slot)) : Eigen::Vector3d::Zero();
      fe -= P.mass(p) * ground_acc;
      const Eigen::Vector3d te = slot >= 0 ? Eigen::Vector3d(t_ext.col(slot)) : Eigen::Vector3d::Zero();
      gf_.col(p).head<3>() = fi + fe - c_damp * mass(p) * v.col(p);
      gf_.col(p).tail<3>() = ti + te - c_damp * L.col(p);
      // The old velocities carried by the particle's last rotation increment (predictor of this step's):
      // the velocity change a rigid spin needs, which the dashpots must not see.
      const Eigen::Quaterniond Q = q[pl] * P.q0(p);  // principal body axes -> global
      const Eigen::Vector3d vp = v.col(p), w = angular_velocity(p);
      spin_.col(p).head<3>() = (mass(p) / h) * (dq[pl] * vp - vp);
      spin_.col(p).tail<3>() = Q * (Q.conjugate() * ((dq[pl] * w - w) * (1.0 / h))).cwiseProduct(inertia(p));
    }
    implicit->apply(gf_, spin_);
  }
  const long nblk = (np + kSumBlock - 1) / kSumBlock;
  // Blocks dealt round-robin: the joints (numbered first, and more often general rotors than the members'
  // symmetric tops) are spread over the threads instead of all landing on the first.
#pragma omp parallel for schedule(static, 1) num_threads(nt)
  for (long k = 0; k < nblk; ++k) {
    double sums[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    const long p1 = std::min(np, (k + 1) * kSumBlock);
    if (do_kick)
      for (long pl = k * kSumBlock; pl < p1; ++pl) kick_particle(pl, sums);
    if (do_drift) drift_block(k * kSumBlock, p1);
    for (int c = 0; c < 9; ++c) sums_(c, k) = sums[c];
  }
  StepSums s;
  if (!do_kick) return s;
  for (long k = 0; k < nblk; ++k) {  // serial, fixed order: bit-identical for any thread count
    s.kinetic += sums_(0, k);
    s.external_work += sums_(1, k);
    s.damping += sums_(2, k);
    s.residual2 += sums_(3, k);
    s.load2 += sums_(4, k);
    s.rq_num += sums_(5, k);
    s.rq_den += sums_(6, k);
    s.rq2_num += sums_(7, k);
    s.rq2_den += sums_(8, k);
  }
  return s;
}

StepSums System::kick() { return pass(true, false); }
void System::drift() { pass(false, true); }
StepSums System::advance() { return pass(true, true); }

double System::strain_energy() const {
  double e = 0;
  for (std::size_t b = 0; b < disc_.bonds.n_bonds(); ++b)
    e += bond_strain_energy(disc_.bonds, bond_resultants(disc_.bonds, disc_.particles.x0, bond_state, bond_loads, u, q, total_law, b), b);
  return e + support_spring_energy();
}

double System::kinetic_energy() const {
  double e = 0;
  for (Eigen::Index p = 0; p < u.cols(); ++p) e += 0.5 * (mass(p) * v.col(p).squaredNorm() + L.col(p).dot(angular_velocity(p)));
  return e;
}

namespace {
template <class T>
std::size_t bytes_of(const T& a) {
  return static_cast<std::size_t>(a.size()) * sizeof(typename T::Scalar);
}
template <class T>
std::size_t bytes_of(const std::vector<T>& a) {
  return a.capacity() * sizeof(T);
}
}  // namespace

std::size_t System::memory_bytes() const {
  const auto& P = disc_.particles;
  const auto& B = disc_.bonds;
  std::size_t n = bytes_of(P.x0) + bytes_of(P.kind) + bytes_of(P.kinds) + bytes_of(P.fixed) +
                  bytes_of(P.node) + bytes_of(P.member) + bytes_of(P.adj_start) + bytes_of(P.adj_bond) +
                  bytes_of(P.adj_side);
  n += bytes_of(B.ends) + bytes_of(B.type) + bytes_of(B.types) + bytes_of(B.member);
  n += bytes_of(u) + bytes_of(v) + bytes_of(q) + bytes_of(dq) + bytes_of(L) + bytes_of(mass_) +
       bytes_of(inertia_) + bytes_of(f_ext) + bytes_of(t_ext) + bytes_of(load_slot_) + bytes_of(sums_) +
       bytes_of(gf_) + bytes_of(spin_) + bytes_of(gathered_);
  const auto& S = bond_state;
  n += bytes_of(S.d_old) + bytes_of(S.def_old);
  const auto& O = bond_loads;
  n += bytes_of(O.f_b) + bytes_of(O.m_b) + bytes_of(O.fd_b) + bytes_of(O.md_b);
  return n;
}

int System::first_non_finite() const {
  for (Eigen::Index p = 0; p < u.cols(); ++p)
    if (!u.col(p).allFinite() || !v.col(p).allFinite() || !L.col(p).allFinite()) return static_cast<int>(p);
  return -1;
}

}  // namespace memdem::dem
