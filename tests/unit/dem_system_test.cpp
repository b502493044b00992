/// The DEM time step: determinism across thread counts, stable step (D13), and a small static check.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include <Eigen/Eigenvalues>
#include <filesystem>

#include "dem/dem.h"
#include "dem/discretize.h"
#include "dem/stable_step.h"
#include "dem/system.h"
#include "model/generators.h"
#include "model/reader.h"

namespace {

using memdem::dem::Discretization;
using memdem::dem::System;
using memdem::model::Model;

Model cantilever(int particles, const Eigen::Vector3d& tip_force, const std::string& analysis) {
  memdem::model::CantileverOptions o;
  o.length = 2.0;
  o.direction = Eigen::Vector3d(1.0, 0.5, 0.2);
  o.section = memdem::model::SectionOptions::rectangle(0.05, 0.05);
  o.tip_force = tip_force;
  o.common.analysis.type = analysis;
  o.common.analysis.duration = 0.05;
  o.common.discretization.dem_particles_per_member = particles;
  o.common.discretization.fem_elements_per_member = 4;
  o.common.discretization.beam_theory = "euler_bernoulli";
  if (analysis == "dynamic") o.common.load_function = {{"type", "step"}};
  return memdem::model::model_from_json(memdem::model::generate_cantilever(o), "generated",
                                        std::filesystem::current_path());
}

void run_steps(System& s, int n) {
  for (int k = 0; k < n; ++k) {
    s.set_loads(k * s.dt);
    s.evaluate_bonds();
    s.advance();
  }
}

/// Step dt [s], Rayleigh alpha [1/s], beta [s] and the bond law of a test system.
void set_up(System& s, double dt, double alpha, double beta, bool total) {
  s.dt = dt;
  s.mass_damping = alpha;
  s.beta = beta;
  s.total_law = total;
}

/// Displacements and angular momenta of a and b equal bit for bit.
void expect_bit_identical(const System& a, const System& b, bool total) {
  EXPECT_EQ(std::memcmp(a.u.data(), b.u.data(), sizeof(double) * a.u.size()), 0) << (total ? "total" : "incr");
  EXPECT_EQ(std::memcmp(a.L.data(), b.L.data(), sizeof(double) * a.L.size()), 0) << (total ? "total" : "incr");
}

TEST(DemSystem, OneAndTwoThreadsAreBitIdentical) {
  const Eigen::Vector3d P(100.0, -300.0, 500.0);
  for (bool total : {false, true}) {
    Model m = cantilever(21, P, "dynamic");
    const Discretization d = memdem::dem::discretize(m);
    const auto st = memdem::dem::stable_step(d, d.particles, 0.5, 1e-5);
    System a(m, d), b(m, d);
    for (System* s : {&a, &b}) set_up(*s, 0.8 * st.dt, 0.5, 1e-5, total);
    a.threads = 1;
    b.threads = 2;
    b.parallel_minimum = 0;  // really split the 20 bonds over two threads
    run_steps(a, 2000);
    run_steps(b, 2000);
    EXPECT_GT(a.v.norm(), 0.0);
    expect_bit_identical(a, b, total);
  }
}

TEST(DemStableStep, SingleFreeBondAxialFrequency) {
  // Two equal free particles joined by one bond: the largest frequency of this 12-DOF system is known in
  // closed form from the element matrix; check the Lanczos value against a dense eigen-solve.
  Model m = cantilever(2, Eigen::Vector3d::Zero(), "dynamic");
  m.supports.clear();
  const Discretization d = memdem::dem::discretize(m);
  const auto st = memdem::dem::stable_step(d, d.particles, 0, 0);
  Eigen::MatrixXd K(12, 12), M = Eigen::MatrixXd::Zero(12, 12);
  for (int j = 0; j < 12; ++j) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(12), y;
    e(j) = 1;
    memdem::dem::apply_reference_stiffness(d, e, y);
    K.col(j) = y;
  }
  for (int p = 0; p < 2; ++p) {
    M.block<3, 3>(6 * p, 6 * p) = d.particles.mass(p) * Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d R = d.particles.q0(p).toRotationMatrix();
    M.block<3, 3>(6 * p + 3, 6 * p + 3) = R * d.particles.inertia(p).asDiagonal() * R.transpose();
  }
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K, M);
  const double wmax = std::sqrt(es.eigenvalues().maxCoeff());
  EXPECT_NEAR(st.omega_max, wmax, 1e-6 * wmax);
  EXPECT_GE(st.omega_gershgorin, wmax * (1 - 1e-12));
  EXPECT_NEAR(st.dt_undamped, 2 / wmax, 1e-6 * 2 / wmax);
}

TEST(DemStableStep, StiffnessDampingShrinksTheStep) {
  const Model m = cantilever(11, Eigen::Vector3d::Zero(), "dynamic");
  const Discretization d = memdem::dem::discretize(m);
  const memdem::dem::MassView mv(d.particles);
  const auto s0 = memdem::dem::stable_step(d, mv, 0, 0);
  const double beta = 2.0 / s0.omega_max;  // xi = 1 at omega_max
  const auto s1 = memdem::dem::stable_step(d, mv, 0, beta);
  EXPECT_NEAR(s1.dt, s0.dt_undamped * (std::sqrt(2.0) - 1.0), 1e-9 * s0.dt_undamped);
}

TEST(DemStatic, SmallTipLoadGivesCantileverDeflection) {
  // Euler-Bernoulli bonds reproduce the cubic beam exactly at the nodes: PL^3/(3EI) up to the geometric
  // nonlinearity of a 1e-5 L deflection, and the relaxation tolerance.
  Model m = cantilever(9, Eigen::Vector3d(0, 0, 1), "static");
  const Eigen::Vector3d axis = (m.nodes[1] - m.nodes[0]).normalized();
  const Eigen::Vector3d dir = axis.cross(Eigen::Vector3d::UnitZ()).normalized();
  const double L = (m.nodes[1] - m.nodes[0]).norm();
  const auto& s = m.sections[0];
  const double E = m.materials[0].E;
  const double delta = 1e-5 * L;
  const double P = 3 * E * s.Iz * delta / (L * L * L);
  m.loads[0].force = P * dir;
  const auto out = std::filesystem::temp_directory_path() / "memdem_dem_unit_static";
  const auto summary = memdem::dem::run(m, {out, 1});
  const auto& lv = summary["static"]["levels"][0];
  ASSERT_TRUE(lv["converged"].get<bool>());
  const auto& u = lv["stations"]["tip"]["displacement"];
  const Eigen::Vector3d disp(u[0].get<double>(), u[1].get<double>(), u[2].get<double>());
  // Tolerance: relaxation residual 1e-6 plus geometric nonlinearity O(delta/L) = 1e-5.
  EXPECT_NEAR(disp.dot(dir), delta, 1e-4 * delta);
}

}  // namespace

namespace {

TEST(DemSystem, PartialRotationSupportZeroesOnlyTheRestrainedSpin) {
  Model m = cantilever(5, Eigen::Vector3d(0, 0, 1), "dynamic");
  m.supports[0].fixed = {true, true, true, false, false, true};  // ux uy uz rz
  m.loads[0].node = m.supports[0].node;
  m.loads[0].force.setZero();
  m.loads[0].moment = Eigen::Vector3d(3.0, -2.0, 5.0);
  m.loads[0].function = -1;
  const Discretization d = memdem::dem::discretize(m);
  System s(m, d);
  const auto st = memdem::dem::stable_step(d, d.particles, 0, 0);
  s.dt = 0.5 * st.dt;
  run_steps(s, 50);
  const int p = m.supports[0].node;
  // Restrained global component of the last step's rotation: zero up to the round-off of the constraint solve.
  const Eigen::Vector3d w = memdem::dem::rotation_vector(s.dq[static_cast<std::size_t>(p)]);
  EXPECT_LT(std::abs(w(2)), 1e-12 * w.norm());
  EXPECT_GT(std::abs(w(0)), 0.0);
  EXPECT_GT(std::abs(w(1)), 0.0);
  EXPECT_EQ(s.u.col(p).norm(), 0.0);
}

}  // namespace

TEST(DemStableStep, LanczosWithoutStoredBasisAgreesWithFullReorthogonalisation) {
  // Large structures run the plain three-term recurrence (the basis would not fit in memory): on the frame
  // (549 particles, 3 240 free DOFs) it must find the same omega_max as the reorthogonalised Lanczos.
  const Model m = memdem::model::load_model(std::string(MEMDEM_SOURCE_DIR) + "/data/models/frame6_elcentro.json");
  const Discretization d = memdem::dem::discretize(m);
  const memdem::dem::MassView mv(d.particles);
  const auto full = memdem::dem::stable_step(d, mv, 0, 0);
  const auto plain = memdem::dem::stable_step(d, mv, 0, 0, 1e-6, /*basis_budget_bytes=*/0);
  std::printf("omega_max full reorthogonalisation %.9g (%d steps), three-term %.9g (%d steps)\n", full.omega_max,
              full.iterations, plain.omega_max, plain.iterations);
  // Both stop when the largest Ritz value changes by less than 1e-6 over 8 steps; they converge from below.
  constexpr double kLanczosAgreement = 1e-4;
  EXPECT_NEAR(plain.omega_max, full.omega_max, kLanczosAgreement * full.omega_max);
  EXPECT_LE(plain.omega_max, full.omega_gershgorin);
}

TEST(DemSystem, FusedKickDriftPassEqualsKickThenDrift) {
  // advance() kicks and drifts one block of 256 particles after the other: nothing a later block's kick
  // reads may have been moved by an earlier block's drift. The frame's joint particles (numbered first) are
  // bonded to interior particles of later blocks, so a kick that read drifted positions would differ.
  const Model m = memdem::model::load_model(std::string(MEMDEM_SOURCE_DIR) + "/data/models/frame6_elcentro.json");
  const Discretization d = memdem::dem::discretize(m);
  const auto st = memdem::dem::stable_step(d, d.particles, 0.3, 1e-6);
  for (bool total : {false, true}) {
    System a(m, d), b(m, d);
    for (System* s : {&a, &b}) set_up(*s, 0.8 * st.dt, 0.3, 1e-6, total);
    for (int k = 0; k < 300; ++k) {
      for (System* s : {&a, &b}) {
        s->ground_acc = Eigen::Vector3d(5.0 * std::sin(2e3 * k * s->dt), 0, 0);
        s->evaluate_bonds();
      }
      a.advance();
      b.kick();
      b.drift();
    }
    EXPECT_GT(a.L.norm(), 0.0);
    expect_bit_identical(a, b, total);
  }
}

TEST(DemSystem, SymmetricTopRotatesExactlyWithoutTorque) {
  // (D5) A particle with two equal principal moments (square section: the tip particle of a cantilever,
  // I_k about the bond axis, I_p about the others) is a symmetric top: free of torque its axis a precesses
  // about L at the rate |L|/I_p with L.a constant, and its energy L.J^-1 L / 2 is constant, for any step.
  // The drift alone (no bond evaluation, no kick) is the free rotor; 200 steps of 0.3 rad of precession.
  const Model m = cantilever(2, Eigen::Vector3d(0, 0, 1), "dynamic");
  const Discretization d = memdem::dem::discretize(m);
  System s(m, d);
  const int p = d.member_particles[0].back();
  const Eigen::Vector3d I = d.particles.inertia(p);
  int k = -1;
  for (int c = 0; c < 3; ++c)
    if (std::abs(I((c + 1) % 3) - I((c + 2) % 3)) < 1e-12 * I.maxCoeff()) k = c;
  ASSERT_GE(k, 0) << "the tip particle of a square section is a symmetric top";
  const double Ip = 0.5 * (I((k + 1) % 3) + I((k + 2) % 3));
  ASSERT_GT(std::abs(I(k) - Ip), 0.1 * Ip);  // a real top, not a sphere
  const Eigen::Vector3d L(0.3, -0.7, 0.4);
  s.L.col(p) = L * (0.3 * Ip / L.norm());  // |L| h / I_p = 0.3 rad per step with h = 1
  s.dt = 1.0;
  auto axis = [&] { return (s.q[static_cast<std::size_t>(p)] * d.particles.q0(p)) * Eigen::Vector3d::Unit(k); };
  auto energy = [&] { return 0.5 * s.L.col(p).dot(s.angular_velocity(p)); };
  const Eigen::Vector3d a0 = axis(), Lh = s.L.col(p).normalized();
  const double e0 = energy();
  const int n = 200;
  for (int step = 0; step < n; ++step) s.drift();
  const Eigen::Vector3d expected = Eigen::AngleAxisd(0.3 * n, Lh) * a0;
  EXPECT_LT((axis() - expected).norm(), 1e-11);
  EXPECT_NEAR(axis().dot(Lh), a0.dot(Lh), 1e-13);
  EXPECT_NEAR(energy(), e0, 1e-12 * e0);
}
