#pragma once
/// The DEM state and its explicit time step (D4), (D5), (D11), with the bond law (D7)-(D9), (D12).
/// Translations: leapfrog (central difference), v(n+1/2) = v(n-1/2) + dt a(n), u(n+1) = u(n) + dt v(n+1/2).
/// Rotations: leapfrog on the global angular momentum L (kick with the torque at q(n)), then the free-rotor
/// drift: exact for symmetric tops (two equal principal moments: two commuting rotations, doc/theory.md 1.3),
/// else the exact-split NO_SQUISH drift (Miller et al. 2002: body-axis rotations 3, 2, 1, 2, 3 with half,
/// half, full, half, half steps). Second order, symplectic, norm preserving, with the gyroscopic term of
/// Euler's equations (D5) (the paper's eq. (1b) drops it). The body frame is each particle's principal frame
/// (D3), so J_body is diagonal.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "dem/bond_law.h"
#include "dem/implicit_damping.h"
#include "dem/discretize.h"
#include "model/model.h"

namespace memdem::dem {

struct StaticTracking;

/// A nodal load moved onto its particle.
struct ParticleLoad {
  int particle = -1;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   ///< [N], global, dead
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();  ///< [N m], global, dead
  int function = -1;                                 ///< model function index, -1: constant 1
  bool permanent = false;                            ///< gravity or a permanent load (THEORY R10)
};

/// Sums of one step over the particles (serial, fixed order: deterministic).
struct StepSums {
  double kinetic = 0;       ///< at the half step just computed [J]
  double external_work = 0; ///< work of the external loads during the step [J]
  double damping = 0;       ///< energy dissipated by all dashpots during the step [J] (>= 0)
  double residual2 = 0;     ///< static: squared out-of-balance norm over free DOFs (before the kick)
  double load2 = 0;         ///< static: squared applied-load norm
  double rq_num = 0, rq_den = 0;    ///< static: Rayleigh quotient since the level start (StaticTracking)
  double rq2_num = 0, rq2_den = 0;  ///< static: Rayleigh quotient of the last step's increment
};

class System {
 public:
  System(const model::Model& model, const Discretization& disc);

  // ---- settings (public on purpose: a plain parameter block) ----
  double dt = 0;             ///< [s]
  double mass_damping = 0;   ///< alpha of (D11) [1/s] (explicit statics: the relaxation damping c)
  double beta = 0;           ///< Rayleigh stiffness factor of (D12) [s]
  bool total_law = false;    ///< (D9) instead of (D7)
  int threads = 0;           ///< OpenMP threads, 0: default
  /// Below this many bonds / particles a loop runs on one thread: forking costs more than the work, and on
  /// a shared machine a barrier can wait milliseconds for a descheduled thread. Results do not depend on it.
  long parallel_minimum = 4096;
  /// Explicit static relaxation (dem/static_relaxation.h): while set, the kick computes the residual and
  /// Rayleigh-quotient sums of StepSums and fills the tracked spring loads, the drift accumulates the
  /// rotations. Not owned; null otherwise.
  StaticTracking* static_tracking = nullptr;
  /// damping.integration "implicit": the stiffness dashpots' change over the step taken implicitly (I1 of
  /// dem/implicit_damping.h); null: explicit. Set it up with enable_implicit_damping() after dt and beta.
  std::unique_ptr<ImplicitDamping> implicit;
  void enable_implicit_damping();

  // ---- state (SI, global axes unless stated) ----
  /// Displacements from the reference positions [m] (positions = x0 + u: keeps round-off at the scale of
  /// the deformation, not of the coordinates), velocities (half step) [m/s].
  Eigen::Matrix3Xd u, v;
  /// Rotation of each particle since t = 0 (global; orientation = q q0: near the identity it keeps full
  /// relative precision), and the rotation increment of the last step (R_new = R(dq) R_old; kept only for the
  /// incremental law and the implicit damping, empty otherwise).
  std::vector<Eigen::Quaterniond> q, dq;
  Eigen::Matrix3Xd L;                      ///< angular momentum (half step) [kg m^2/s]
  /// Angular velocity J(q)^-1 L [rad/s] of particle p (not stored: 24 bytes per particle, issue 7).
  Eigen::Vector3d angular_velocity(Eigen::Index p) const;
  /// Mass [kg] and principal body inertia [kg m^2] of particle p as the integrator uses them: the
  /// discretisation's, or the scaled ones of set_masses() (static relaxation).
  double mass(Eigen::Index p) const { return mass_.size() ? mass_(p) : disc_.particles.mass(p); }
  Eigen::Vector3d inertia(Eigen::Index p) const {
    return inertia_.size() ? Eigen::Vector3d(inertia_.col(p)) : disc_.particles.inertia(p);
  }
  /// Mass data of particle p in the form the integrator uses, reciprocals precomputed: one entry per particle
  /// kind (per particle after set_masses()).
  struct Rotor {
    double inv_mass = 0;              ///< 1/m [1/kg]
    Eigen::Vector3d I, inv_I;         ///< principal moments and their reciprocals
    int k = -1;                       ///< symmetric top: body axis of the distinct moment, else -1
    double ip = 0, inv_ip = 0;        ///< symmetric top: the equal moment I_p and 1/I_p
    double dinv = 0;                  ///< symmetric top: 1/I_k - 1/I_p
  };
  const Rotor& rotor(Eigen::Index p) const {
    return rotors_[static_cast<std::size_t>(mass_.size() ? p : disc_.particles.kind[static_cast<std::size_t>(p)])];
  }
  MassView mass_view() const {
    return MassView(disc_.particles, mass_.size() ? &mass_ : nullptr, inertia_.size() ? &inertia_ : nullptr);
  }
  void set_masses(Eigen::VectorXd mass, Eigen::Matrix3Xd inertia);
  BondState bond_state;
  BondLoads bond_loads;
  /// External loads of the current step [N], [N m], one column per loaded particle (load_slot(p)); the
  /// other particles carry none (memory per particle, issue 7).
  Eigen::Matrix3Xd f_ext, t_ext;
  /// Column of particle p in f_ext / t_ext, or -1.
  int load_slot(long p) const { return load_slot_[static_cast<std::size_t>(p)]; }

  /// Sets f_ext, t_ext at time t [s] (dead loads x functions) or, with `factor`, reference loads x factor.
  void set_loads(double t);
  void set_static_loads(double factor);
  /// Uniform ground acceleration of this step [m/s^2] (relative formulation, THEORY 1.7); zero under a
  /// multi-support excitation, whose supports move instead (D23).
  Eigen::Vector3d ground_acc = Eigen::Vector3d::Zero();
  /// (D23) Multi-support excitation with mass-proportional damping: the quasi-static velocity of every particle
  /// at the lagged time (rows 0-2 [m/s], 3-5 [rad/s], global) that the mass dashpot acts relative to; empty:
  /// zero (the dashpot acts on the velocity itself).
  Eigen::Matrix<double, 6, Eigen::Dynamic> quasi_static_velocity;

  /// Evaluates all bonds at the current u, q (dq consumed), in parallel over bonds.
  void evaluate_bonds();
  /// The bond loads of the last evaluation gathered at each particle (D4; spring + dashpot), in parallel over
  /// particles, in the kick's fixed order: rows 0-2 force [N], rows 3-5 torque about the centre [N m].
  void gather_bond_loads(Eigen::Matrix<double, 6, Eigen::Dynamic>& out) const;
  /// Gather and kick of every particle (parallel over particles): v, L to the next half step;
  /// returns the step's sums (energies at the new half step, static residual at the current u).
  StepSums kick();
  /// Drift (parallel over particles): u += dt v, q by the free rotor with L; sets dq.
  void drift();
  /// kick() then drift(), fused into one pass over the particles (same result).
  StepSums advance();
  /// Strain energy of all bonds from the last evaluation [J] (serial sum).
  double strain_energy() const;
  /// Kinetic energy at the half step [J].
  double kinetic_energy() const;

  /// Bytes held by the state, the per-particle and per-bond arrays of this System and of its Discretization
  /// (heap storage of the arrays; the model itself is not counted).
  std::size_t memory_bytes() const;

  /// Index of the first particle with a non-finite position or velocity, or -1.
  int first_non_finite() const;

  const Discretization& disc() const { return disc_; }
  /// Current positions x0 + u [m].
  Eigen::Matrix3Xd positions() const { return disc_.particles.x0 + u; }
  const std::vector<ParticleLoad>& loads() const { return loads_; }

  // ---- supports: springs (D21) and prescribed DOFs (D22), dem/src/supports.cpp ----
  /// Dynamics: the prescribed DOFs' targets at the step end t1 [s]; the next kick moves them there (their
  /// velocity (target - u) / dt, the reaction's work counted as external work).
  void set_prescribed(double t1);
  /// Statics: the prescribed DOFs at `factor` times their values; u and q of those DOFs moved there now.
  void set_prescribed_static(double factor);
  bool has_prescribed() const { return !prescribed_.empty(); }
  /// Energy of the support springs 1/2 k u^2 + 1/2 k_r theta^2 [J] (D21; part of strain_energy()).
  double support_spring_energy() const;
  /// Force [N] and moment [N m] the support springs exert on particle p (zero without springs).
  void support_spring_loads(long p, Eigen::Vector3d& force, Eigen::Vector3d& moment) const;
  /// What set_static_loads(factor) applies (THEORY R10): every load x factor (a model without permanent
  /// loads), the permanent ones x factor (the pre-load), or the permanent ones in full plus the variable
  /// ones x factor (the levels after the pre-load).
  enum class StaticStage { proportional, preload, on_permanent };
  StaticStage static_stage = StaticStage::proportional;

 private:
  struct Prescribed {
    int particle = -1;
    std::array<bool, 6> dofs{};
    Eigen::Vector3d u = Eigen::Vector3d::Zero();      ///< target displacement [m] (prescribed components)
    Eigen::Vector3d theta = Eigen::Vector3d::Zero();  ///< target rotation vector [rad] (all rotations restrained)
    bool rotation = false;                            ///< some rotation prescribed
  };
  std::vector<Prescribed> prescribed_;
  std::vector<int> spring_slot_, prescribed_slot_;  ///< per model node: index into the lists, or -1
  void init_supports();
  /// (D21) spring (and beta-dashpot) loads of particle p's support, added to fi, ti (and fd, td).
  void add_support_springs(long p, Eigen::Vector3d& fi, Eigen::Vector3d& ti, Eigen::Vector3d& fd,
                           Eigen::Vector3d& td) const;
  /// (D22) the kick of a prescribed particle: velocities onto the targets, the reaction's work into *work.
  void kick_prescribed(long p, const Eigen::Vector3d& force, const Eigen::Vector3d& torque, const Eigen::Vector3d& v_old,
                       Eigen::Vector3d& v_new, double& work) const;
  /// (D22) the drift of a prescribed rotation: q onto the target rotation vector.
  void drift_prescribed(long p);
  const model::Model& model_;
  const Discretization& disc_;
  Eigen::VectorXd mass_;                   ///< scaled masses (set_masses), else empty
  Eigen::Matrix3Xd inertia_;               ///< scaled inertias (set_masses), else empty
  std::vector<Rotor> rotors_;              ///< per particle kind, or per particle after set_masses()
  void build_rotors();
  std::vector<ParticleLoad> loads_;
  std::vector<int> loaded_;                ///< particles with a load (column k of f_ext is particle loaded_[k])
  std::vector<int> load_slot_;             ///< column of each particle in f_ext, or -1
  /// Partial sums of StepSums per block of kSumBlock particles, each summed in particle order, then the
  /// blocks in block order: the same result for any thread count.
  static constexpr long kSumBlock = 256;
  Eigen::Matrix<double, 9, Eigen::Dynamic> sums_;
  bool loads_ready_ = false;               ///< bond_loads / bond_state sized for total_law and beta
  bool loads_total_ = false, loads_dashpots_ = false;
  void prepare_bond_arrays();
  void gather(long p, Eigen::Vector3d& fi, Eigen::Vector3d& ti, Eigen::Vector3d& fd, Eigen::Vector3d& td) const;
  void kick_particle(long p, double* sums);
  void drift_block(long p0, long p1);
  StepSums pass(bool do_kick, bool do_drift);
  Eigen::Matrix<double, 6, Eigen::Dynamic> gf_;    ///< implicit damping: generalised kick force per particle
  Eigen::Matrix<double, 6, Eigen::Dynamic> spin_;  ///< implicit damping: M (R_p v - v) / h per particle
  Eigen::Matrix<double, 12, Eigen::Dynamic> gathered_;  ///< implicit damping: fi, ti, fd, td of the pre-pass
};

}  // namespace memdem::dem
