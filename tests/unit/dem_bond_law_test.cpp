/// The DEM bond law (D6)-(D10): linearisation against the 12x12 beam element, objectivity under rigid motion
/// (D8), symmetry under swapping the ends; both the incremental (D7) and the total (D9) law.

#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>

#include "dem/bond_law.h"
#include "dem/discretize.h"
#include "model/errors.h"
#include "model/model.h"

namespace {

using memdem::dem::BondLoads;
using memdem::dem::BondState;
using memdem::dem::Discretization;
using memdem::model::Model;

constexpr double kPi = 3.14159265358979323846;
/// Entry-wise agreement of the finite-difference Jacobian with the element matrix, relative to the largest
/// entry of its 3x3 block (the brief's 1e-6). Central differences with relative steps 1e-6 have truncation
/// ~1e-12 and round-off ~1e-10 relative, well inside it.
constexpr double kStiffnessTolerance = 1e-6;
/// Bond loads after 1000 revolutions, relative to their magnitude: round-off of ~2e5 rotation updates.
constexpr double kObjectivityTolerance = 1e-9;
/// Round-off of one bond evaluation relative to the load magnitude (swap symmetry).
constexpr double kSwapTolerance = 1e-12;

/// One straight member A -> B in a general direction, 2 particles (one bond), a rectangular section with
/// Iy != Iz when `unsymmetric` (total law only).
Model one_bond_model(bool timoshenko, bool total, bool unsymmetric) {
  Model m;
  m.name = "one_bond";
  memdem::model::Material mat;
  mat.id = "steel";
  mat.E = 210e9;
  mat.G = 80e9;
  mat.density = 7850;
  m.materials.push_back(mat);
  memdem::model::Section s;
  s.id = "rect";
  const double b = 0.04, h = unsymmetric ? 0.07 : 0.04;
  s.A = b * h;
  s.Iy = b * h * h * h / 12;
  s.Iz = h * b * b * b / 12;
  s.J = 0.14 * std::pow(std::min(b, h), 3) * std::max(b, h);
  s.shear_factor = 1.2;
  m.sections.push_back(s);
  m.node_ids = {"A", "B"};
  m.nodes = {Eigen::Vector3d(0.1, -0.2, 0.3), Eigen::Vector3d(0.1, -0.2, 0.3) + Eigen::Vector3d(0.3, 0.5, -0.4)};
  memdem::model::Member mem;
  mem.id = "m";
  mem.node_a = 0;
  mem.node_b = 1;
  mem.section = 0;
  mem.material = 0;
  mem.orientation = Eigen::Vector3d(0.2, 0.1, 1.0);
  m.members.push_back(mem);
  m.discretization.dem_particles_per_member = 2;
  m.discretization.beam_theory = timoshenko ? memdem::model::BeamTheory::timoshenko
                                            : memdem::model::BeamTheory::euler_bernoulli;
  m.discretization.bond_law = total ? memdem::model::BondLaw::total : memdem::model::BondLaw::incremental;
  return m;
}

/// Textbook 12x12 stiffness of a two-node 3D beam in its local frame (Przemieniecki), DOFs
/// (u, v, w, tx, ty, tz) at A then B; Timoshenko with phi = 12 E I alpha_s / (G A L^2) (0: Euler-Bernoulli).
Eigen::Matrix<double, 12, 12> beam_element(double E, double G, double A, double Iy, double Iz, double J,
                                           double alpha_s, double L, bool timoshenko) {
  Eigen::Matrix<double, 12, 12> K = Eigen::Matrix<double, 12, 12>::Zero();
  const double py = timoshenko ? 12 * E * Iy * alpha_s / (G * A * L * L) : 0.0;
  const double pz = timoshenko ? 12 * E * Iz * alpha_s / (G * A * L * L) : 0.0;
  auto set = [&K](int i, int j, double v) { K(i, j) = K(j, i) = v; };
  set(0, 0, E * A / L);
  set(6, 6, E * A / L);
  set(0, 6, -E * A / L);
  set(3, 3, G * J / L);
  set(9, 9, G * J / L);
  set(3, 9, -G * J / L);
  // v, theta_z (bending about z, Iz)
  {
    const double c = E * Iz / ((1 + pz) * L * L * L);
    set(1, 1, 12 * c);
    set(7, 7, 12 * c);
    set(1, 7, -12 * c);
    set(1, 5, 6 * L * c);
    set(1, 11, 6 * L * c);
    set(5, 7, -6 * L * c);
    set(7, 11, -6 * L * c);
    set(5, 5, (4 + pz) * L * L * c);
    set(11, 11, (4 + pz) * L * L * c);
    set(5, 11, (2 - pz) * L * L * c);
  }
  // w, theta_y (bending about y, Iy)
  {
    const double c = E * Iy / ((1 + py) * L * L * L);
    set(2, 2, 12 * c);
    set(8, 8, 12 * c);
    set(2, 8, -12 * c);
    set(2, 4, -6 * L * c);
    set(2, 10, -6 * L * c);
    set(4, 8, 6 * L * c);
    set(8, 10, 6 * L * c);
    set(4, 4, (4 + py) * L * L * c);
    set(10, 10, (4 + py) * L * L * c);
    set(4, 10, (2 - py) * L * L * c);
  }
  return K;
}

/// Torques of bond 0 about the particle centres of A and B after an evaluation.
Eigen::Vector3d torque_a(const BondLoads& l, const BondState& s) {
  Eigen::Vector3d ta, tb;
  memdem::dem::bond_torques(l, s, 0, ta, tb);
  return ta;
}
Eigen::Vector3d torque_b(const BondLoads& l, const BondState& s) {
  Eigen::Vector3d ta, tb;
  memdem::dem::bond_torques(l, s, 0, ta, tb);
  return tb;
}

/// Internal loads (force A, torque A, force B, torque B; global) of the single bond after one evaluation
/// from the reference state with end displacements / small rotations `u` (global, 12).
Eigen::Matrix<double, 12, 1> bond_response(const Discretization& d, bool total, const Eigen::Matrix<double, 12, 1>& u) {
  Eigen::Matrix3Xd x = Eigen::Matrix3Xd::Zero(3, 2);  // displacements
  std::vector<Eigen::Quaterniond> q(2, Eigen::Quaterniond::Identity()), dq(2);  // rotations since t = 0
  for (int e = 0; e < 2; ++e) {
    x.col(e) += u.segment<3>(6 * e);
    dq[e] = memdem::dem::quaternion_exp(u.segment<3>(6 * e + 3));
    q[e] = dq[e] * q[e];
  }
  BondState st;
  st.reset(d.bonds, d.particles.x0);
  BondLoads out;
  out.resize(1);
  if (total)
    memdem::dem::total_bond_loads(d.bonds, d.particles.x0, x, q, 0.0, st, out, 0, 1);
  else
    memdem::dem::incremental_bond_loads(d.bonds, d.particles.x0, x, dq, 0.0, st, out, 0, 1);
  Eigen::Matrix<double, 12, 1> g;
  g << -out.f_b.col(0), torque_a(out, st), out.f_b.col(0), torque_b(out, st);
  return g;
}

void check_stiffness(bool timoshenko, bool total, bool unsymmetric) {
  const Model m = one_bond_model(timoshenko, total, unsymmetric);
  const Discretization d = memdem::dem::discretize(m);
  ASSERT_EQ(d.bonds.n_bonds(), 1u);
  const auto& s = m.sections[0];
  const auto& mat = m.materials[0];
  const double L = d.bonds.L0(0);
  const Eigen::Matrix<double, 12, 12> Kl =
      beam_element(mat.E, mat.G, s.A, s.Iy, s.Iz, s.J, s.shear_factor, L, timoshenko);
  Eigen::Matrix<double, 12, 12> T = Eigen::Matrix<double, 12, 12>::Zero();
  for (int k = 0; k < 4; ++k) T.block<3, 3>(3 * k, 3 * k) = d.bonds.frame0(0).transpose();
  const Eigen::Matrix<double, 12, 12> Kref = T.transpose() * Kl * T;

  Eigen::Matrix<double, 12, 12> Kfd;
  for (int j = 0; j < 12; ++j) {
    const double h = (j % 6 < 3) ? 1e-6 * L : 1e-6;
    Eigen::Matrix<double, 12, 1> up = Eigen::Matrix<double, 12, 1>::Zero(), um = up;
    up(j) = h;
    um(j) = -h;
    Kfd.col(j) = -(bond_response(d, total, up) - bond_response(d, total, um)) / (2 * h);
  }
  for (int r = 0; r < 12; ++r)
    for (int c = 0; c < 12; ++c) {
      double scale = Kref.block<3, 3>(3 * (r / 3), 3 * (c / 3)).cwiseAbs().maxCoeff();
      if (scale == 0) scale = std::max(Kref.row(r).cwiseAbs().maxCoeff(), Kref.col(c).cwiseAbs().maxCoeff());
      EXPECT_NEAR(Kfd(r, c), Kref(r, c), kStiffnessTolerance * scale) << "entry (" << r << ", " << c << ")";
    }
  // The analytic matrix the stable-step estimate uses is the same element.
  EXPECT_TRUE(memdem::dem::bond_local_stiffness(d.bonds, 0).isApprox(Kl, 1e-12));
}

TEST(BondLaw, IncrementalLawLinearisesToTheTimoshenkoElement) { check_stiffness(true, false, false); }
TEST(BondLaw, IncrementalLawLinearisesToTheEulerBernoulliElement) { check_stiffness(false, false, false); }
TEST(BondLaw, TotalLawLinearisesToTheTimoshenkoElement) { check_stiffness(true, true, false); }
TEST(BondLaw, TotalLawLinearisesToTheEulerBernoulliElement) { check_stiffness(false, true, false); }
TEST(BondLaw, TotalLawLinearisesToTheElementWithUnequalIyIz) { check_stiffness(true, true, true); }

TEST(BondLaw, IncrementalLawRefusesUnsymmetricSection) {
  const Model m = one_bond_model(true, false, true);
  EXPECT_THROW(memdem::dem::discretize(m), memdem::InputError);
}

/// A pre-loaded pair (axial, shear, bending and twist all non-zero), then rigidly spun `revolutions` times
/// about a general axis with a translation superposed; returns the max relative change of the bond loads
/// seen in the co-rotating frame.
double rigid_motion_drift(bool total, double revolutions, int steps_per_rev) {
  const Model m = one_bond_model(true, total, false);
  const Discretization d = memdem::dem::discretize(m);
  // Displacements from the reference positions (the kernels' input).
  Eigen::Matrix3Xd x = Eigen::Matrix3Xd::Zero(3, 2);
  std::vector<Eigen::Quaterniond> q(2, Eigen::Quaterniond::Identity()), dq(2, Eigen::Quaterniond::Identity());
  BondState st;
  st.reset(d.bonds, d.particles.x0);
  BondLoads out;
  out.resize(1);
  auto eval = [&] {
    if (total)
      memdem::dem::total_bond_loads(d.bonds, d.particles.x0, x, q, 0.0, st, out, 0, 1);
    else
      memdem::dem::incremental_bond_loads(d.bonds, d.particles.x0, x, dq, 0.0, st, out, 0, 1);
  };
  // Pre-load: a finite deformation step.
  const Eigen::Vector3d L0v = d.particles.x0.col(1) - d.particles.x0.col(0);
  x.col(1) += 1e-4 * L0v + Eigen::Vector3d(2e-4, -1e-4, 3e-4);
  dq[0] = memdem::dem::quaternion_exp(Eigen::Vector3d(1e-3, -2e-3, 0.5e-3));
  dq[1] = memdem::dem::quaternion_exp(Eigen::Vector3d(-2e-3, 1e-3, 3e-3));
  for (int e = 0; e < 2; ++e) q[e] = dq[e] * q[e];
  eval();
  const Eigen::Vector3d f0 = out.f_b.col(0), ta0 = torque_a(out, st), tb0 = torque_b(out, st);
  const Eigen::Matrix3Xd xl = x + d.particles.x0;  // loaded positions
  const std::vector<Eigen::Quaterniond> ql = q;

  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.8, 0.5).normalized();
  const double dphi = 2 * kPi / steps_per_rev;
  const Eigen::Quaterniond step = memdem::dem::quaternion_exp(dphi * axis);
  const Eigen::Vector3d velocity(0.7, 0.2, -0.4);  // rigid translation per step [m]
  Eigen::Quaterniond Rt = Eigen::Quaterniond::Identity();
  double worst = 0;
  const long n = static_cast<long>(revolutions * steps_per_rev);
  for (long k = 1; k <= n; ++k) {
    Rt = (step * Rt).normalized();
    const Eigen::Matrix3d R = Rt.toRotationMatrix();
    for (int e = 0; e < 2; ++e) {
      x.col(e) = R * xl.col(e) + static_cast<double>(k) * 1e-3 * velocity - d.particles.x0.col(e);
      dq[e] = step;
      q[e] = Rt * ql[e];
    }
    eval();
    if (k % steps_per_rev == 0 || k == n) {
      const Eigen::Matrix3d Rtr = R.transpose();
      worst = std::max({worst, (Rtr * out.f_b.col(0) - f0).norm() / f0.norm(),
                        (Rtr * torque_a(out, st) - ta0).norm() / ta0.norm(),
                        (Rtr * torque_b(out, st) - tb0).norm() / tb0.norm()});
    }
  }
  return worst;
}

TEST(BondLaw, IncrementalLawRigidRotationLeavesForcesUnchanged) {
  EXPECT_LT(rigid_motion_drift(false, 1000, 200), kObjectivityTolerance);
}

TEST(BondLaw, TotalLawRigidRotationLeavesForcesUnchanged) {
  EXPECT_LT(rigid_motion_drift(true, 1000, 200), kObjectivityTolerance);
}

/// Same deformation history applied with ends A, B swapped: the force on each particle and the torque on
/// each particle must be the same (so f_b flips sign and t_a, t_b exchange).
void check_swap(bool total) {
  const Model m = one_bond_model(true, total, false);
  Model ms = m;
  std::swap(ms.nodes[0], ms.nodes[1]);
  const Discretization d = memdem::dem::discretize(m), ds = memdem::dem::discretize(ms);
  // Particle 0 of d is particle 1 of ds.
  Eigen::Matrix3Xd x = Eigen::Matrix3Xd::Zero(3, 2), xs = x;  // displacements
  std::vector<Eigen::Quaterniond> q(2, Eigen::Quaterniond::Identity()), qs = q;
  std::vector<Eigen::Quaterniond> dq(2), dqs(2);
  BondState st, sts;
  st.reset(d.bonds, d.particles.x0);
  sts.reset(ds.bonds, ds.particles.x0);
  BondLoads o, os;
  o.resize(1);
  os.resize(1);
  const Eigen::Vector3d du[2] = {Eigen::Vector3d(1e-4, -3e-4, 2e-4), Eigen::Vector3d(-2e-4, 1e-4, 4e-4)};
  const Eigen::Vector3d dth[2] = {Eigen::Vector3d(2e-3, 1e-3, -1e-3), Eigen::Vector3d(-1e-3, 3e-3, 2e-3)};
  for (int k = 0; k < 5; ++k) {  // a few steps of a growing, rotating deformation
    for (int e = 0; e < 2; ++e) {
      const Eigen::Quaterniond r = memdem::dem::quaternion_exp((1.0 + k) * dth[e]);
      x.col(e) += (1.0 + k) * du[e];
      xs.col(1 - e) += (1.0 + k) * du[e];
      dq[e] = r;
      dqs[1 - e] = r;
      q[e] = r * q[e];
      qs[1 - e] = r * qs[1 - e];
    }
    if (total) {
      memdem::dem::total_bond_loads(d.bonds, d.particles.x0, x, q, 0.0, st, o, 0, 1);
      memdem::dem::total_bond_loads(ds.bonds, ds.particles.x0, xs, qs, 0.0, sts, os, 0, 1);
    } else {
      memdem::dem::incremental_bond_loads(d.bonds, d.particles.x0, x, dq, 0.0, st, o, 0, 1);
      memdem::dem::incremental_bond_loads(ds.bonds, ds.particles.x0, xs, dqs, 0.0, sts, os, 0, 1);
    }
    const double fs = o.f_b.col(0).norm(), ts = std::max(torque_a(o, st).norm(), torque_b(o, st).norm());
    EXPECT_LT((os.f_b.col(0) + o.f_b.col(0)).norm(), kSwapTolerance * fs) << "step " << k;
    EXPECT_LT((torque_b(os, sts) - torque_a(o, st)).norm(), kSwapTolerance * ts) << "step " << k;
    EXPECT_LT((torque_a(os, sts) - torque_b(o, st)).norm(), kSwapTolerance * ts) << "step " << k;
  }
}

TEST(BondLaw, IncrementalLawSwappingEndsGivesOppositeForcesAndMirroredMoments) { check_swap(false); }
TEST(BondLaw, TotalLawSwappingEndsGivesOppositeForcesAndMirroredMoments) { check_swap(true); }

TEST(BondLaw, LoadsAreInEquilibrium) {
  // Net force is zero by construction; net moment about the origin must vanish too.
  for (bool total : {false, true}) {
    const Model m = one_bond_model(true, total, false);
    const Discretization d = memdem::dem::discretize(m);
    Eigen::Matrix<double, 12, 1> u;
    u << 1e-4, -2e-4, 3e-4, 1e-3, 2e-3, -1e-3, -3e-4, 1e-4, 2e-4, -2e-3, 1e-3, 3e-3;
    const Eigen::Matrix<double, 12, 1> g = bond_response(d, total, u);
    const Eigen::Vector3d xa = d.particles.x0.col(0) + u.segment<3>(0), xb = d.particles.x0.col(1) + u.segment<3>(6);
    const Eigen::Vector3d M = xa.cross(g.segment<3>(0)) + g.segment<3>(3) + xb.cross(g.segment<3>(6)) + g.segment<3>(9);
    EXPECT_LT(M.norm(), kSwapTolerance * 1e3 * g.norm()) << (total ? "total" : "incremental");
  }
}

}  // namespace

namespace {

/// Strain energy (D9) of the single bond at displacements x and rotations q, and its loads there.
double total_energy(const Discretization& d, const Eigen::Matrix3Xd& x, const std::vector<Eigen::Quaterniond>& q) {
  BondState st;
  st.reset(d.bonds, d.particles.x0);
  BondLoads out;
  out.resize(1);
  const auto r = memdem::dem::bond_resultants(d.bonds, d.particles.x0, st, out, x, q, true, 0);
  return memdem::dem::bond_strain_energy(d.bonds, r, 0);
}

void check_total_law_is_conservative(bool unsymmetric, double rotation) {
  const Model m = one_bond_model(true, true, unsymmetric);
  const Discretization d = memdem::dem::discretize(m);
  const double L = d.bonds.L0(0);
  // A deformed state: both ends displaced and turned by `rotation` rad about skew axes (relative rotation
  // ~rotation, with bending, twist, shear and stretch).
  Eigen::Matrix3Xd x = Eigen::Matrix3Xd::Zero(3, 2);
  x.col(1) = Eigen::Vector3d(0.01, -0.02, 0.015) * L;
  std::vector<Eigen::Quaterniond> q{memdem::dem::quaternion_exp(rotation * Eigen::Vector3d(0.3, -0.5, 0.8)),
                                    memdem::dem::quaternion_exp(rotation * Eigen::Vector3d(-0.7, 0.4, 0.2))};
  BondState st;
  st.reset(d.bonds, d.particles.x0);
  BondLoads out;
  out.resize(1);
  memdem::dem::total_bond_loads(d.bonds, d.particles.x0, x, q, 0.0, st, out, 0, 1);
  Eigen::Matrix<double, 12, 1> g;  // loads on A then B (force, torque), global
  g << -out.f_b.col(0), torque_a(out, st), out.f_b.col(0), torque_b(out, st);
  // -dU: translations x_p += h e_i; rotations q_p <- exp(h e_i) q_p (a spatial spin, the work conjugate of a
  // global torque).
  Eigen::Matrix<double, 12, 1> grad;
  for (int j = 0; j < 12; ++j) {
    const int p = j / 6, c = j % 6;
    const double h = c < 3 ? 1e-7 * L : 1e-7;
    auto energy_at = [&](double s) {
      Eigen::Matrix3Xd xs = x;
      std::vector<Eigen::Quaterniond> qs = q;
      if (c < 3)
        xs(c, p) += s;
      else
        qs[static_cast<std::size_t>(p)] = memdem::dem::quaternion_exp(s * Eigen::Vector3d::Unit(c - 3)) * q[p];
      return total_energy(d, xs, qs);
    };
    grad(j) = -(energy_at(h) - energy_at(-h)) / (2 * h);
  }
  const double fscale = std::max(g.segment<3>(0).norm(), 1e-30), tscale = std::max(
      {g.segment<3>(3).norm(), g.segment<3>(9).norm(), fscale * L});
  for (int j = 0; j < 12; ++j)
    EXPECT_NEAR(g(j), grad(j), 1e-6 * ((j % 6) < 3 ? fscale : tscale))
        << "component " << j << " (unsymmetric " << unsymmetric << ", rotation " << rotation << ")";
}

}  // namespace

TEST(BondLaw, TotalLawLoadsAreTheGradientOfItsStrainEnergy) {
  // A conservative law (no energy made by a closed path): the loads D9 applies are -dU of the strain energy
  // it reports, at small and at large rotation, for equal and unequal Iy, Iz.
  for (bool unsym : {false, true})
    for (double rot : {0.01, 0.3}) check_total_law_is_conservative(unsym, rot);
}
