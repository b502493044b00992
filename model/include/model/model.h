#pragma once
/// The structural model both solvers read: everything in SI (N, m, s, kg, rad), validated at load.
/// Schema and rules: doc/model-schema.md. Built only by model::load_model() (or by tests), never modified by
/// a solver.

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

namespace memdem::model {

struct Material {
  std::string id;
  double E = 0;        ///< Young's modulus [Pa]
  double G = 0;        ///< shear modulus [Pa]
  double density = 0;  ///< [kg/m^3]
};

/// Issue 14 appends the thin-walled steel shapes (doc/theory.md 1.5a, P1-P8).
enum class SectionShape { rectangle, circle, tube, general, i_shape, box, channel, angle };

struct Section {
  std::string id;
  SectionShape shape = SectionShape::general;
  std::array<double, 2> dims{{0, 0}};  ///< rectangle (b, h), circle (d, 0), tube (d, t) [m]
  double A = 0;             ///< area [m^2]
  double Iy = 0;            ///< second moment about the local y axis [m^4]
  double Iz = 0;            ///< second moment about the local z axis [m^4]
  double J = 0;             ///< torsion constant [m^4]
  double shear_factor = 1;  ///< form factor alpha_s: shear area = A / alpha_s (THEORY D10)
  // Issue 14 (doc/theory.md 1.5a): per-axis shear, principal axes, shear centre.
  /// alpha_s of shear along the local y axis (force Vy, bending about z with Iz); empty: shear_factor (P3)
  std::optional<double> shear_factor_y;
  /// alpha_s of shear along the local z axis (force Vz, bending about y with Iy); empty: shear_factor (P3)
  std::optional<double> shear_factor_z;
  /// Angle [rad] about the member axis from the user's y axis (`orientation`) to the principal y axis; Iy, Iz
  /// are about the principal axes and model::member_frame() returns them (P6). 0 for symmetric shapes.
  double principal_angle = 0;
  /// Shear centre relative to the centroid, (y, z) in the user's (orientation) axes [m]; the beams assume it
  /// at the centroid (no flexural-torsional coupling, P8).
  std::array<double, 2> shear_centre{{0, 0}};
  double alpha_y() const { return shear_factor_y.value_or(shear_factor); }
  double alpha_z() const { return shear_factor_z.value_or(shear_factor); }
};

enum class MemberType { straight, arc };

struct Member {
  std::string id;
  int node_a = -1, node_b = -1;  ///< indices into Model::nodes
  int section = -1, material = -1;
  MemberType type = MemberType::straight;
  Eigen::Vector3d orientation{0, 0, 1};  ///< section y reference (not normalised to the axis)
  // Arcs only (derived at load): centre, radius, subtended angle, unit normal of the arc plane, oriented so
  // that the arc runs from node_a to node_b counter-clockwise about it.
  Eigen::Vector3d arc_center = Eigen::Vector3d::Zero();
  double arc_radius = 0;
  double arc_angle = 0;  ///< [rad], in (0, 2 pi)
  Eigen::Vector3d arc_normal = Eigen::Vector3d::Zero();
  /// End releases (THEORY D19, F10; members[i].releases): released[end][k], end 0 = node_a, 1 = node_b;
  /// k = kReleaseTorsion, kReleaseMy, kReleaseMz (local axes). Straight members only.
  std::array<std::array<bool, 3>, 2> released{{{{false, false, false}}, {{false, false, false}}}};
  bool has_releases() const {
    for (const auto& e : released)
      for (bool r : e)
        if (r) return true;
    return false;
  }
};

struct Model;
/// Indices into Member::released[end].
constexpr int kReleaseTorsion = 0, kReleaseMy = 1, kReleaseMz = 2;

/// Prescribed-DOF function index of a support DOF moved by a multi-support ground motion (D23 / F15):
/// Support::prescribed_at gives the ground displacement there, Support::prescribed_static 0.
constexpr int kGroundMotionFunction = -2;

/// Degrees of freedom in the order ux uy uz rx ry rz (global axes).
struct Support {
  int node = -1;
  std::array<bool, 6> fixed{{false, false, false, false, false, false}};
  /// Elastic springs to the ground per DOF [N/m] (translations), [N m/rad] (rotations, on the components of
  /// the rotation vector of the nodal rotation, THEORY D21 / F13); 0: none. Never on a fixed DOF.
  std::array<double, 6> springs{{0, 0, 0, 0, 0, 0}};
  /// Prescribed DOFs (D22 / F14): also marked in `fixed` (restrained, with the value below instead of 0).
  std::array<bool, 6> prescribed{{false, false, false, false, false, false}};
  /// Prescribed value [m] or [rad] (rotations: components of the rotation vector); times the function at t
  /// (dynamics) or times the load factor (statics).
  std::array<double, 6> prescribed_value{{0, 0, 0, 0, 0, 0}};
  std::array<int, 6> prescribed_function{{-1, -1, -1, -1, -1, -1}};  ///< model function index, -1: constant 1
  bool has_springs() const;
  bool has_prescribed() const;
  /// Prescribed value of DOF c at time t (dynamics, functions applied) or for load factor `*factor` (statics).
  double prescribed_at(const Model& m, int c, double t) const;
  double prescribed_static(int c, double factor) const {
    const auto k = static_cast<std::size_t>(c);
    return prescribed_function[k] == kGroundMotionFunction ? 0.0 : prescribed_value[k] * factor;
  }
  /// Some DOF is moved by a multi-support ground motion (prescribed with kGroundMotionFunction).
  bool ground_driven() const;
};

struct NodalMass {
  int node = -1;
  double mass = 0;                                         ///< [kg]
  Eigen::Vector3d inertia = Eigen::Vector3d::Zero();       ///< diagonal, global axes [kg m^2]
};

enum class FunctionType { constant, ramp, step, table };

struct TimeFunction {
  std::string id;
  FunctionType type = FunctionType::constant;
  double value = 1;                    ///< constant, ramp, step
  double t_start = 0, t_ramp = 0;      ///< [s]
  std::optional<double> t_end;         ///< [s]
  std::vector<std::array<double, 2>> points;  ///< table (t [s], value)
  bool hold_after = true;              ///< table: hold the last value (else zero)
  /// Dimensionless multiplier at time t [s].
  double operator()(double t) const;
};

struct NodalLoad {
  int node = -1;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   ///< [N], global, dead
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();  ///< [N m], global, dead
  int function = -1;  ///< index into Model::functions, -1: constant 1
  bool permanent = false;  ///< permanent (applied first, held in dynamics; THEORY R10)
};

enum class LoadAxes { global, local };
enum class LoadLength { true_length, projected };

/// A uniform load along a member (THEORY D15, F8): dead, in the reference configuration.
struct MemberLoad {
  int member = -1;
  Eigen::Vector3d q = Eigen::Vector3d::Zero();  ///< [N/m], in `axes`
  LoadAxes axes = LoadAxes::global;  ///< local: the member's reference section frame (x, y, z), not following
  LoadLength length = LoadLength::true_length;  ///< projected (global only): per length normal to q
  int function = -1;  ///< index into Model::functions, -1: constant 1
  bool permanent = false;
};

/// One ground-motion component (doc/model-schema.md `ground_motion`): a record along a direction, delayed by
/// `time_shift`, moving every support (uniform excitation: relative formulation, THEORY 1.7) or a group of
/// supports (multi-support excitation: total formulation, doc/theory.md D23 / F15).
struct GroundMotion {
  std::string file;          ///< resolved path of the record
  double dt = 0;             ///< record sample interval [s]
  std::vector<double> acc;   ///< samples [m/s^2] after scaling; sample k at t = time_shift + k dt
  Eigen::Vector3d direction{1, 0, 0};  ///< unit vector
  double duration = 0;       ///< [s] of the record: zero acceleration after time_shift + duration
  double scale = 1;          ///< factor applied to the file's values (after unit conversion)
  double time_shift = 0;     ///< [s] >= 0: the record starts at t = time_shift (zero before)
  std::vector<int> supports; ///< node indices of the supports it moves (multi-support); empty: every support
  /// Ground acceleration magnitude a_g(t) [m/s^2], linear between samples, zero before time_shift and after
  /// time_shift + duration.
  double operator()(double t) const;
  /// Its exact integrals from rest at t = 0 (a_g piecewise linear: v piecewise quadratic, d cubic) [m/s], [m];
  /// after the record v stays at its end value (a record's baseline drift is kept, not corrected).
  /// Need integrate() after acc, dt, duration are set (the reader calls it).
  double velocity(double t) const;
  double displacement(double t) const;
  void integrate();
  /// Largest |displacement| over [0, t_end] [m] (at the samples and at t_end).
  double peak_displacement(double t_end) const;

 private:
  std::vector<double> vel_, disp_;  ///< at the samples (integrate())
  void local(double t, double& v, double& d) const;
};

enum class DampingType { none, rayleigh };
enum class DampingIntegration { explicit_, implicit_ };

struct Damping {
  DampingType type = DampingType::none;
  double alpha = 0;  ///< mass-proportional [1/s]
  double beta = 0;   ///< stiffness-proportional [s]
  double xi = 0;     ///< given damping ratio (when specified by xi and omega0)
  double omega0 = 0; ///< [rad/s]; 0 with omega0_auto until a modal analysis supplies it
  bool omega0_auto = false;  ///< alpha, beta still to be set from the fundamental frequency (eq. 25)
  DampingIntegration integration = DampingIntegration::explicit_;
};

enum class AnalysisType { static_, dynamic, modal };

/// analysis.dem.static_solver (dem/static_relaxation.h).
enum class DemStaticSolver { preconditioned, secant_damping, kinetic_damping, fire, adaptive_damping };

struct DemSettings {
  double dt_safety = 0.8;
  bool allow_unstable_dt = false;
  double static_tolerance = 1e-6;
  DemStaticSolver static_solver = DemStaticSolver::preconditioned;
  std::optional<long> static_max_steps;  ///< empty: the solver's default (1000 iterations, 2e6 explicit steps)
  std::optional<bool> mass_scaling;      ///< explicit static solvers; empty: true
};

struct FemSettings {
  enum class Integrator { newmark, hht } integrator = Integrator::newmark;
  double hht_alpha = 0;
  std::optional<double> dt;  ///< [s]; empty: the analysis dt
  double time_tolerance = 1e-3;  ///< dynamics, automatic step: accumulated relative error (fem_ref F6)
  double newton_tolerance = 1e-9;
  int max_iterations = 30;
  int load_steps = 1;
  enum class NonlinearSolver { newton, kinsol } nonlinear_solver = NonlinearSolver::newton;
  enum class PathFollowing { load, arc_length } path_following = PathFollowing::load;
  std::optional<double> arc_length;
  enum class DampingMatrix { initial, tangent } damping_matrix = DampingMatrix::initial;
  /// analysis.fem.displacement_control (F14): node index, DOF 0..5, prescribed values [m] or [rad], steps.
  struct DisplacementControl {
    int node = -1, dof = 0, steps = 1;
    std::vector<double> values;
  };
  std::optional<DisplacementControl> displacement_control;
};

struct Analysis {
  AnalysisType type = AnalysisType::static_;
  std::vector<double> load_factors;  ///< static
  double duration = 0;               ///< dynamic [s]
  std::optional<double> dt;          ///< dynamic [s]; empty: "auto"
  double output_interval = 0;        ///< dynamic [s]
  int n_modes = 0;                   ///< modal
  DemSettings dem;
  FemSettings fem;
};

enum class BeamTheory { timoshenko, euler_bernoulli };
enum class BondLaw { incremental, total };
enum class MassMatrix { lumped, consistent };

struct Discretization {
  BeamTheory beam_theory = BeamTheory::timoshenko;
  int dem_particles_per_member = 0;  ///< > 0 if given (counts both end particles)
  double dem_max_spacing = 0;        ///< [m], > 0 if given
  BondLaw bond_law = BondLaw::incremental;
  /// bond_law was not given: chosen by the rule incremental if every member section has Iy = Iz (D7 has one
  /// bending and one shear stiffness), else total (D9).
  bool bond_law_auto = false;
  bool slice_inertia = false;
  int fem_elements_per_member = 0;   ///< > 0 if given
  double fem_max_element_length = 0; ///< [m], > 0 if given
  MassMatrix fem_mass = MassMatrix::lumped;
};

/// A named output point: a model node, or a point at fraction s of a member's length.
struct Station {
  std::string name;
  int node = -1;    ///< >= 0 for a node station
  int member = -1;  ///< >= 0 for a member station
  double s = 0;     ///< [0, 1] along the member from node_a
};

struct Output {
  double history_interval = 0;  ///< [s]; 0: the analysis output_interval
  double vtk_interval = 0;      ///< [s]; 0: no VTK
  /// output.member_forces: members whose end forces a dynamic run writes as histories
  /// (member_forces_history.csv, D17 / F9); empty: none (the default: no big files).
  std::vector<int> member_force_members;
};

struct Model {
  std::string name, description;
  std::string source_file;  ///< path the model was read from ("" if built in code)
  std::vector<Material> materials;
  std::vector<Section> sections;
  std::vector<std::string> node_ids;
  std::vector<Eigen::Vector3d> nodes;  ///< [m]
  std::vector<Member> members;
  std::vector<Support> supports;
  std::vector<NodalMass> masses;
  std::vector<TimeFunction> functions;
  std::vector<NodalLoad> loads;
  /// Ground-motion components (doc/model-schema.md `ground_motion`); empty: none.
  std::vector<GroundMotion> ground_motions;
  Damping damping;
  Analysis analysis;
  Discretization discretization;
  std::vector<Station> stations;
  Output output;
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();  ///< [m/s^2]: weight of rho A and nodal masses (D16)
  std::vector<MemberLoad> member_loads;

  std::size_t n_nodes() const { return nodes.size(); }
  /// Some ground-motion component moves a group of supports: multi-support excitation, total formulation (the
  /// supports' fixed translations follow their ground displacement, D23 / F15). False: uniform excitation
  /// (relative formulation, every support alike) or none.
  bool multi_support_excitation() const;
  /// Uniform excitation: the ground acceleration vector sum_k direction_k a_k(t) [m/s^2] (zero without one).
  Eigen::Vector3d ground_acceleration(double t) const;
  /// Multi-support excitation: the ground displacement / velocity vector under support node `node` (the sum of
  /// the components that move it) [m], [m/s].
  Eigen::Vector3d ground_displacement_at(int node, double t) const;
  Eigen::Vector3d ground_velocity_at(int node, double t) const;
  Eigen::Vector3d ground_acceleration_at(int node, double t) const;
  /// Whether component k moves support node `node`.
  bool ground_moves(std::size_t k, int node) const;
  std::size_t n_members() const { return members.size(); }
  /// Index of the node with this id, or -1.
  int find_node(const std::string& id) const;
};

// ---- member geometry (shared by both solvers: geometry, not mechanics) ----

/// Length of the member's centreline [m] (arc length for arcs).
double member_length(const Model& m, const Member& mem);
/// Point on the centreline at fraction s in [0, 1] of the length from node_a [m].
Eigen::Vector3d member_point(const Model& m, const Member& mem, double s);
/// Unit tangent of the centreline at fraction s (from node_a towards node_b).
Eigen::Vector3d member_tangent(const Model& m, const Member& mem, double s);
/// Orthonormal section frame at fraction s: columns (tangent x, section y, section z = x cross y), with
/// y the part of the member's orientation vector normal to the tangent, then y, z turned about x by the
/// section's principal_angle (doc/theory.md P6; 0 for symmetric sections).
Eigen::Matrix3d member_frame(const Model& m, const Member& mem, double s);

/// Sets mem.type = arc and derives arc_center, arc_radius, arc_angle, arc_normal from the end nodes
/// (mem.node_a, mem.node_b in m.nodes) and a third point [m]: with is_center == false, a point on the arc
/// strictly between the ends (the circle through the three points, any angle in (0, 2 pi)); with
/// is_center == true, the centre (the minor arc; ends equidistant to 1e-6 relative, not diametrically
/// opposite). Throws std::invalid_argument (collinear points, coincident points, bad centre) describing why.
void set_arc_geometry(const Model& m, Member& mem, const Eigen::Vector3d& through_or_center, bool is_center);

}  // namespace memdem::model
