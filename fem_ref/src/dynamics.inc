// Dynamics (F4, F6, F7), included into analysis.cpp's anonymous namespace: Newmark / HHT-alpha on SO(3).
// Translations: classical Newmark. Rotations: body angular velocity W and acceleration A per vertex,
// R_{n+1} = R_n exp(Theta), Theta = dt W_n + dt^2 ((1/2 - beta) A_n + beta A_{n+1}), W_{n+1} = W_n +
// dt ((1 - gamma) A_n + gamma A_{n+1}) (material form, Simo & Vu-Quoc 1988). Inertia: lumped (D1-D2, exact
// rigid-body moments R (J A + W x J W)); the consistent matrix is refused for dynamics (check_input).
// Rayleigh C = alpha M + beta K0 (K0: initial stiffness; "tangent": the tangent at the step start).
// Base excitation: relative formulation, F = -M r a_g(t). Time step: the accuracy rule F6 (never the
// output interval); outputs are interpolated between step ends (F6), so they do not touch the stepping.

struct DynState {
  FemState s;
  std::vector<Vector3d> v, a, W, A;  ///< [m/s], [m/s^2], body [rad/s], body [rad/s^2]
  void reset(std::size_t n) {
    s.reset(n);
    v.assign(n, Vector3d::Zero());
    a = v;
    W = v;
    A = v;
  }
};

class Dynamics {
 public:
  double step_end = 0;  ///< [s] end time of the next step() (F14: the prescribed DOFs' targets)
  Dynamics(const model::Model& m, FemAnalysis& an) : m_(m), an_(an), n_(an.n_dofs()) {
    const auto& fs = m.analysis.fem;
    alpha_hht_ = fs.integrator == model::FemSettings::Integrator::hht ? fs.hht_alpha : 0.0;
    beta_ = 0.25 * (1 - alpha_hht_) * (1 - alpha_hht_);
    gamma_ = 0.5 - alpha_hht_;
    // check_input() refuses the consistent matrix for dynamics (a small-rotation form); a contract here.
    if (m.discretization.fem_mass != model::MassMatrix::lumped)
      throw std::logic_error("fem_ref dynamics: lumped mass only (check_input refuses \"consistent\")");
    const std::size_t nv = an.disc().n_vertices();
    // Per-vertex lumped blocks (translational m I, rotary J0 in reference axes), nodal masses included.
    Jv_.assign(nv, Matrix3d::Zero());
    mv_.assign(nv, 0.0);
    for (std::size_t e = 0; e < an.disc().elements.size(); ++e) {
      const FemElement& el = an.disc().elements[e];
      const Matrix12d& Me = an.element_masses()[e];
      for (int k = 0; k < 2; ++k) {
        const int v = k == 0 ? el.v1 : el.v2;
        mv_[v] += Me(6 * k, 6 * k);
        Jv_[v] += Me.block<3, 3>(6 * k + 3, 6 * k + 3);
      }
    }
    for (std::size_t v = 0; v < nv; ++v) {
      mv_[v] += an.vertex_masses()[v](0, 0);
      Jv_[v] += an.vertex_masses()[v].bottomRightCorner<3, 3>();
    }
    Lv_.assign(nv, 0.0);
    for (const FemElement& el : an.disc().elements)
      for (const int v : {el.v1, el.v2}) Lv_[v] = std::max(Lv_[v], el.ref.L0);
    // Initial stiffness K0 (element matrices and sparse) for damping.
    FemState s0;
    s0.reset(nv);
    VectorXd f;
    an.internal_force(s0, f, true);
    K0e_ = an.element_tangents();
    an.tangent_sparse_fixed(K0_);
    if (m.damping.type == model::DampingType::rayleigh) {
      ra_ = m.damping.alpha;
      rb_ = m.damping.beta;
      if (m.damping.omega0_auto) {
        an.modal(1);
        const double w0 = an.mode_omegas().at(0);
        ra_ = m.damping.xi * w0;
        rb_ = m.damping.xi / w0;
      }
    }
    // Uniform excitation: M r_c for the three global directions (relative formulation). Multi-support: the
    // supports follow the ground (prescribed DOFs, F14) and the mass dashpot acts relative to the quasi-static
    // velocity sum_k iota_k v_k(t) (F15).
    if (!m.ground_motions.empty() && !m.multi_support_excitation()) {
      for (int c = 0; c < 3; ++c) {
        VectorXd r = VectorXd::Zero(n_);
        for (std::size_t v = 0; v < nv; ++v) r[an.sys().dof(static_cast<int>(v), c)] = 1;
        Mr_[c] = an.mass() * r;
      }
      uniform_ground_ = true;
    }
    if (m.multi_support_excitation()) ground_influence();
  }

  /// (F15) iota_k = e_k + x, K0 x = -K0 e_k on the free DOFs, e_k the unit ground displacement along
  /// direction_k on the DOFs component k moves: the quasi-static response of the linear structure (for the
  /// mass dashpot and for the response scale of F6). Without mass-proportional damping a singular K0 (a part
  /// no support holds) leaves iota empty.
  void ground_influence() {
    std::vector<Matrix12d>& Ke = an_.element_tangents();
    Ke = K0e_;
    invalidate_factorization();
    try {
      an_.factorize_tangent();
    } catch (const NumericalError& ex) {
      if (ra_ == 0) return;
      throw InputError(m_.source_file, "damping",
                       std::string("mass-proportional damping under a multi-support excitation is relative to the "
                                   "quasi-static response to the support motions (F15), but the initial stiffness is "
                                   "singular (") + ex.what() + "; expected supports that fix every rigid-body motion, "
                                   "or alpha = 0)");
    }
    for (std::size_t k = 0; k < m_.ground_motions.size(); ++k) {
      VectorXd e = VectorXd::Zero(n_), x;
      for (const model::Support& s : m_.supports) {
        if (!s.ground_driven() || !m_.ground_moves(k, s.node)) continue;
        const int v = an_.disc().node_vertex[static_cast<std::size_t>(s.node)];
        for (int c = 0; c < 3; ++c)
          if (s.prescribed_function[static_cast<std::size_t>(c)] == model::kGroundMotionFunction)
            e[an_.sys().dof(v, c)] = m_.ground_motions[k].direction[c];
      }
      an_.sys().solve(an_.free_only(-(K0_ * e)), x);
      iota_.push_back(e + an_.free_only(x));
    }
  }

  /// (F15) The quasi-static velocity sum_k iota_k v_k(t); zero without a multi-support excitation.
  VectorXd quasi_static_velocity(double t) const {
    VectorXd x = VectorXd::Zero(n_);
    for (std::size_t k = 0; k < iota_.size(); ++k) x += m_.ground_motions[k].velocity(t) * iota_[k];
    return x;
  }
  VectorXd ground_load(double t) const {
    const Vector3d a = m_.ground_acceleration(t);
    return a[0] * Mr_[0] + a[1] * Mr_[1] + a[2] * Mr_[2];
  }

  double rayleigh_alpha() const { return ra_; }
  double rayleigh_beta() const { return rb_; }
  double beta() const { return beta_; }
  double gamma() const { return gamma_; }

  /// External load at time t (nodal loads times functions, ground-motion inertia).
  VectorXd external(double t) const {
    VectorXd f = an_.load_vector(&t);
    if (uniform_ground_) f -= ground_load(t);
    return f;
  }
  /// Its right limit at a breakpoint t (functions just after t; no ground acceleration from the record's end
  /// on, which the record's own rounding slack would hide for a few ulps).
  VectorXd external_right(double t, double merge) const {
    const double tr = std::max(t + merge, std::nextafter(t, INFINITY));
    VectorXd f = an_.load_vector(&tr);
    if (uniform_ground_)
      for (const model::GroundMotion& g : m_.ground_motions)
        if (t < g.time_shift + std::min(g.duration, static_cast<double>(g.acc.size() - 1) * g.dt)) {
          const double a = g(tr);
          for (int c = 0; c < 3; ++c) f -= a * g.direction[c] * Mr_[c];
        }
    return f;
  }

  /// Velocity vector (translations, spatial angular velocity R W).
  VectorXd velocity(const DynState& d) const {
    VectorXd x = VectorXd::Zero(n_);
    for (std::size_t v = 0; v < d.s.u.size(); ++v) {
      const Vector3d w = d.s.q[v] * d.W[v];
      for (int c = 0; c < 3; ++c) {
        x[an_.sys().dof(v, c)] = d.v[v][c];
        x[an_.sys().dof(v, 3 + c)] = w[c];
      }
    }
    return x;
  }

  VectorXd inertia(const DynState& d) const {
    VectorXd f = VectorXd::Zero(n_);
    for (std::size_t v = 0; v < d.s.u.size(); ++v) {
      const Vector3d fi = mv_[v] * d.a[v];
      const Vector3d mi = d.s.q[v] * (Jv_[v] * d.A[v] + d.W[v].cross(Jv_[v] * d.W[v]));
      for (int c = 0; c < 3; ++c) {
        f[an_.sys().dof(v, c)] = fi[c];
        f[an_.sys().dof(v, 3 + c)] = mi[c];
      }
    }
    return f;
  }

  double kinetic_energy(const DynState& d) const {
    double k = 0;
    for (std::size_t v = 0; v < d.s.u.size(); ++v)
      k += 0.5 * mv_[v] * d.v[v].squaredNorm() + 0.5 * d.W[v].dot(Jv_[v] * d.W[v]);
    return k;
  }

  /// The displacement measure of F6 of a nodal field: max over the vertices of max(|u_v|, L_v |theta_v|) [m],
  /// L_v the longest element at v (a rotation counts by the displacement it makes across an element).
  double largest(const std::vector<Vector3d>& u, const std::vector<Vector3d>& theta) const {
    double x = 0;
    for (std::size_t v = 0; v < u.size(); ++v) x = std::max({x, u[v].norm(), Lv_[v] * theta[v].norm()});
    return x;
  }
  /// The measure of a state's displacements and rotation vectors (the response scale D of F6).
  double largest(const FemState& s) const {
    std::vector<Vector3d> th(s.q.size());
    for (std::size_t v = 0; v < s.q.size(); ++v) th[v] = quat_log(s.q[v]);
    return largest(s.u, th);
  }
  /// The measure of the Zienkiewicz-Xie local error estimate of the step n -> t (F6),
  /// e = h^2 (beta - 1/6) (a_{n+1} - a_n) for translations and with the body A for rotations.
  /// (F15) With a multi-support excitation both the measure and the estimate are taken about the quasi-static
  /// motion sum_k iota_k u_k(t) (translations of the estimate): the dynamic part, as the relative formulation
  /// measures it; otherwise the support motion (30x the drift on the frame test) loosened the step control.
  double local_error(const DynState& n, const DynState& t, double h, double t0, double t1) const {
    const double c = h * h * (beta_ - 1.0 / 6.0);
    std::vector<Vector3d> eu(n.a.size()), et(n.a.size());
    VectorXd da;
    if (!iota_.empty()) {
      da = VectorXd::Zero(n_);
      for (std::size_t k = 0; k < iota_.size(); ++k) da += (m_.ground_motions[k](t1) - m_.ground_motions[k](t0)) * iota_[k];
    }
    for (std::size_t v = 0; v < n.a.size(); ++v) {
      eu[v] = c * (t.a[v] - n.a[v]);
      if (da.size() > 0)
        for (int i = 0; i < 3; ++i) eu[v][i] -= c * da[an_.sys().dof(static_cast<int>(v), i)];
      et[v] = c * (t.A[v] - n.A[v]);
    }
    return std::abs(largest(eu, et));
  }
  /// The measure of a state at time t: about the quasi-static motion with a multi-support excitation (F15).
  double largest(const FemState& s, double t) const {
    if (iota_.empty()) return largest(s);
    VectorXd qs = VectorXd::Zero(n_);
    for (std::size_t k = 0; k < iota_.size(); ++k) qs += m_.ground_motions[k].displacement(t) * iota_[k];
    std::vector<Vector3d> u(s.u.size()), th(s.q.size());
    for (std::size_t v = 0; v < s.u.size(); ++v) {
      th[v] = quat_log(s.q[v]);
      for (int i = 0; i < 3; ++i) {
        u[v][i] = s.u[v][i] - qs[an_.sys().dof(static_cast<int>(v), i)];
        th[v][i] -= qs[an_.sys().dof(static_cast<int>(v), 3 + i)];
      }
    }
    return largest(u, th);
  }

  /// A jump df of the external load at a committed step end (F6): u and v are continuous, the acceleration
  /// jumps by M^{-1} df (lumped: per vertex; rotations in the body frame).
  void apply_load_jump(DynState& d, const VectorXd& df) const {
    for (std::size_t v = 0; v < d.s.u.size(); ++v) {
      Vector3d f, mo;
      for (int c = 0; c < 3; ++c) {
        f[c] = an_.sys().constrained(an_.sys().dof(v, c)) ? 0.0 : df[an_.sys().dof(v, c)];
        mo[c] = an_.sys().constrained(an_.sys().dof(v, 3 + c)) ? 0.0 : df[an_.sys().dof(v, 3 + c)];
      }
      if (mv_[v] > 0) d.a[v] += f / mv_[v];
      if (mo.squaredNorm() > 0) d.A[v] += Jv_[v].ldlt().solve(d.s.q[v].conjugate() * mo);
    }
  }

  /// The state at t_n + s h (s in [0, 1]) between the committed step ends a (t_n) and b (t_n + h) (F6): cubic
  /// Hermite in u from (u, v) at both ends, rotations by hermite_rotation(); velocities are the derivatives.
  /// Accelerations are linear (not output).
  void interpolate(const DynState& a, const DynState& b, double h, double s, DynState& out) const {
    const double s2 = s * s, s3 = s2 * s;
    const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
    const double d00 = 6 * s2 - 6 * s, d10 = 3 * s2 - 4 * s + 1, d01 = -d00, d11 = 3 * s2 - 2 * s;
    out = a;
    for (std::size_t v = 0; v < a.s.u.size(); ++v) {
      out.s.u[v] = h00 * a.s.u[v] + h10 * h * a.v[v] + h01 * b.s.u[v] + h11 * h * b.v[v];
      out.v[v] = (d00 * a.s.u[v] + d01 * b.s.u[v]) / h + d10 * a.v[v] + d11 * b.v[v];
      hermite_rotation(a.s.q[v], a.W[v], b.s.q[v], b.W[v], h, s, out.s.q[v], out.W[v]);
      out.a[v] = (1 - s) * a.a[v] + s * b.a[v];
      out.A[v] = (1 - s) * a.A[v] + s * b.A[v];
    }
  }

  /// The a-priori response scale of F6: the largest measure of x = (K0 + (2 pi / T)^2 M)^{-1} f_peak over the
  /// loads grouped by time function and the ground motion (the static response of a structure stiffer than the
  /// run's duration, the displacement over the run of a floating one). 0 if singular.
  double static_response_scale() {
    const double T = m_.analysis.duration, w2 = std::pow(2 * M_PI / T, 2);
    std::vector<VectorXd> loads;
    std::vector<int> fn;
    for (const auto& ld : m_.loads)
      if (std::find(fn.begin(), fn.end(), ld.function) == fn.end()) fn.push_back(ld.function);
    for (int f : fn) {
      VectorXd x = VectorXd::Zero(n_);
      for (const auto& ld : m_.loads) {
        if (ld.function != f) continue;
        const int v = an_.disc().node_vertex[ld.node];
        for (int c = 0; c < 3; ++c) {
          x[an_.sys().dof(v, c)] += ld.force[c];
          x[an_.sys().dof(v, 3 + c)] += ld.moment[c];
        }
      }
      loads.push_back((f >= 0 ? function_peak(m_.functions[f]) : 1.0) * x);
    }
    for (const model::GroundMotion& g : m_.ground_motions) {
      if (!uniform_ground_) break;
      double peak = 0;
      for (double a : g.acc) peak = std::max(peak, std::abs(a));
      loads.push_back(peak * (g.direction[0] * Mr_[0] + g.direction[1] * Mr_[1] + g.direction[2] * Mr_[2]));
    }
    // (F15) a multi-support excitation: the dynamic part of the response is driven by -M iota_k a_k (as the
    // relative formulation's -M r a_g), so the same scale; without iota (a part no support holds) the peak
    // ground displacement.
    double ground = 0;
    for (std::size_t k = 0; k < iota_.size(); ++k) {
      double peak = 0;
      for (double a : m_.ground_motions[k].acc) peak = std::max(peak, std::abs(a));
      loads.push_back(peak * (an_.mass() * iota_[k]));
    }
    if (m_.multi_support_excitation() && iota_.empty())
      for (const model::GroundMotion& g : m_.ground_motions) ground = std::max(ground, g.peak_displacement(T));
    if (loads.empty()) return ground;
    std::vector<Matrix12d>& Ke = an_.element_tangents();
    Ke = K0e_;
    std::vector<Matrix6d> vm(mv_.size(), Matrix6d::Zero());
    for (std::size_t v = 0; v < mv_.size(); ++v) {
      vm[v].topLeftCorner<3, 3>() = w2 * mv_[v] * Matrix3d::Identity();
      vm[v].bottomRightCorner<3, 3>() = w2 * Jv_[v];
    }
    invalidate_factorization();
    try {
      an_.factorize_tangent(&vm);
    } catch (const NumericalError& ex) {
      spdlog::warn("fem dynamic: response scale D_static not available ({}); the error control uses the "
                   "response so far only",
                   ex.what());
      return ground;
    }
    double d = 0;
    VectorXd x;
    for (const VectorXd& f : loads) {
      an_.sys().solve(an_.free_only(f), x);
      std::vector<Vector3d> u(mv_.size()), th(mv_.size());
      for (std::size_t v = 0; v < mv_.size(); ++v)
        for (int c = 0; c < 3; ++c) {
          u[v][c] = x[an_.sys().dof(v, c)];
          th[v][c] = x[an_.sys().dof(v, 3 + c)];
        }
      const double a = largest(u, th);
      if (std::isfinite(a)) d = std::max(d, a);
    }
    return std::max(d, ground);
  }

  /// Newmark kinematics of the trial state from the committed one (n) and the trial positions.
  void update_kinematics(const DynState& n, DynState& t, double dt) const {
    const double b = beta_, g = gamma_;
    for (std::size_t v = 0; v < n.s.u.size(); ++v) {
      t.a[v] = (t.s.u[v] - n.s.u[v] - dt * n.v[v] - dt * dt * (0.5 - b) * n.a[v]) / (b * dt * dt);
      t.v[v] = n.v[v] + dt * ((1 - g) * n.a[v] + g * t.a[v]);
      const Vector3d theta = quat_log(n.s.q[v].conjugate() * t.s.q[v]);
      t.A[v] = (theta - dt * n.W[v] - dt * dt * (0.5 - b) * n.A[v]) / (b * dt * dt);
      t.W[v] = n.W[v] + dt * ((1 - g) * n.A[v] + g * t.A[v]);
    }
    // (F15) the DOFs a multi-support ground motion moves take the ground's exact velocity and acceleration at
    // the step end: the Newmark recursion on a prescribed displacement history is only neutrally stable (its
    // accelerations ring at the Nyquist rate and would drive the F6 error estimate), and the stiffness
    // dashpots of the free DOFs next to a support see its velocity.
    for (const model::Support& s : m_.supports) {
      if (!s.ground_driven()) continue;
      const auto v = static_cast<std::size_t>(an_.disc().node_vertex[static_cast<std::size_t>(s.node)]);
      const Vector3d vg = m_.ground_velocity_at(s.node, step_end), ag = m_.ground_acceleration_at(s.node, step_end);
      for (int c = 0; c < 3; ++c)
        if (s.prescribed_function[static_cast<std::size_t>(c)] == model::kGroundMotionFunction) {
          t.v[v][c] = vg[c];
          t.a[v][c] = ag[c];
        }
    }
  }

  /// One step of length dt from n to t; fext_1: the external load at the step end (its left limit at a
  /// breakpoint). False if Newton did not converge.
  bool step(const DynState& n, DynState& t, double dt, const VectorXd& fint_n, const VectorXd& fext_n,
            const VectorXd& fext_1, int& iterations) {
    const auto& fs = m_.analysis.fem;
    const double al = alpha_hht_;
    an_.timer().enter("step start (loads, damping, predictor)");
    const VectorXd fext = (1 + al) * fext_1 - al * fext_n;
    const VectorXd cv_n = damping_force(velocity(n), step_end - dt);
    t = n;
    // predictor: constant velocity for translations and rotations (Theta = dt W_n)
    for (std::size_t v = 0; v < n.s.u.size(); ++v) {
      t.s.u[v] = n.s.u[v] + dt * n.v[v] + dt * dt * (0.5 - beta_) * n.a[v];
      t.s.q[v] = (n.s.q[v] * quat_exp(dt * n.W[v] + dt * dt * (0.5 - beta_) * n.A[v])).normalized();
    }
    for (int v = 0; v < static_cast<int>(n.s.u.size()); ++v)
      for (int c = 0; c < 3; ++c)
        if (an_.disc().fixed[v][c]) t.s.u[v][c] = 0;
    for (std::size_t v = 0; v < n.s.u.size(); ++v)
      if (an_.disc().fixed[v][3] && an_.disc().fixed[v][4] && an_.disc().fixed[v][5]) t.s.q[v] = n.s.q[v];
    set_prescribed_dynamic(m_, an_.disc(), t.s, step_end);  // (F14) the prescribed DOFs at the step end
    an_.timer().leave("step start (loads, damping, predictor)");
    VectorXd fint, dx;
    const double c_m = 1.0 / (beta_ * dt * dt), c_c = (1 + al) * gamma_ / (beta_ * dt);
    // Newton with the factorisation kept while it contracts: a factorisation of the effective tangent (from
    // this or an earlier step at the same dt) is reused as long as each iteration reduces the residual by
    // kContraction; otherwise the current tangent is factorised (full Newton). Converges to the same
    // tolerance; saves most factorisations of a mildly nonlinear run (profile: the factorisation dominates).
    constexpr double kContraction = 0.2;
    // "The same dt": steps that land on a breakpoint may differ from the ladder step by round-off of t; a
    // real change of dt (a cut, a landing step) is far larger than this relative tolerance.
    constexpr double kSameStepTolerance = 1e-9;
    bool fresh = !(have_factor_ && std::abs(factor_dt_ - c_m) <= kSameStepTolerance * c_m);
    double res_prev = INFINITY;
    for (iterations = 0; iterations <= fs.max_iterations; ++iterations) {
      an_.timer().enter("kinematics");
      update_kinematics(n, t, dt);
      an_.timer().leave("kinematics");
      an_.internal_force(t.s, fint, fresh);
      an_.timer().enter("inertia, damping, residual");
      const VectorXd fin = inertia(t);
      const VectorXd cv = damping_force(velocity(t), step_end);
      const VectorXd r = an_.free_only(fext - fin - (1 + al) * (fint + cv) + al * (fint_n + cv_n));
      const double scale = std::max({fext.norm(), fin.norm(), fint.norm(), 1e-300});
      const double res = r.norm() / scale;
      an_.timer().leave("inertia, damping, residual");
      // why it failed, formatted only on failure (no string work in the iteration loop)
      auto fail = [&] {
        an_.set_last_failure(fmt::format("relative residual {:.3e} after {} iterations (tolerance {:.1e}), {}", res,
                                         iterations, fs.newton_tolerance, an_.largest_residual(r)));
        return false;
      };
      if (!std::isfinite(res)) return fail();
      if (res <= fs.newton_tolerance || r.norm() == 0.0) return true;
      if (iterations == fs.max_iterations) return fail();
      if (!fresh && !(res <= kContraction * res_prev)) {  // the kept factorisation contracts poorly
        fresh = true;
        an_.internal_force(t.s, fint, true);
      }
      if (fresh && !factorize_effective(n, t, c_m, c_c)) return false;
      an_.sys().solve(r, dx);
      ++an_.stats().iterations_total;
      an_.timer().enter("increment (state update)");
      an_.apply_increment(t.s, dx);
      res_prev = res;
      fresh = false;
      const bool at_floor = dx.norm() <= fs.newton_tolerance * an_.displacement_norm(t.s);
      an_.timer().leave("increment (state update)");
      // increment at round-off of the displacement with a small residual: converged (corotational floor)
      if (at_floor && res <= std::sqrt(fs.newton_tolerance)) {
        update_kinematics(n, t, dt);
        return true;
      }
    }
    return false;
  }

  /// Factorises the effective tangent (1 + alpha) K_t + c_m M + c_c C at the trial state (element tangents
  /// in the analysis' Ke from the last internal_force call with tangents).
  bool factorize_effective(const DynState& n, const DynState& t, double c_m, double c_c) {
    const double al = alpha_hht_;
    {
      std::vector<Matrix12d>& Ke = an_.element_tangents();
      for (std::size_t e = 0; e < Ke.size(); ++e) {
        Ke[e] *= (1 + al);
        Ke[e] += c_c * rb_ * (tangent_damping_ ? Ke[e] / (1 + al) : K0e_[e]);
      }
      std::vector<Matrix6d>& vm = vm_;
      vm.assign(n.s.u.size(), Matrix6d::Zero());
      for (std::size_t v = 0; v < n.s.u.size(); ++v) {
        const Matrix3d R = t.s.q[v].toRotationMatrix();
        vm[v].topLeftCorner<3, 3>() = mv_[v] * Matrix3d::Identity();
        vm[v].bottomRightCorner<3, 3>() = R * Jv_[v] * R.transpose();
        vm[v] *= (c_m + c_c * ra_);
      }
      try {
        an_.factorize_tangent(&vm);
      } catch (const NumericalError& ex) {
        an_.set_last_failure(ex.what());
        have_factor_ = false;
        return false;
      }
    }
    have_factor_ = true;
    factor_dt_ = c_m;  // identifies dt (c_m = 1/(beta dt^2))
    return true;
  }

  /// C v at time t (F15: the mass part relative to the quasi-static velocity of a multi-support excitation).
  VectorXd damping_force(const VectorXd& vel, double t) const {
    if (ra_ == 0 && rb_ == 0) return VectorXd::Zero(n_);
    if (ra_ > 0 && !iota_.empty())
      return ra_ * (an_.mass() * (vel - quasi_static_velocity(t))) + rb_ * (K_damp_ * vel);
    return ra_ * (an_.mass() * vel) + rb_ * (K_damp_ * vel);
  }

  void set_tangent_damping(bool on) {
    tangent_damping_ = on;
    K_damp_ = K0_;
  }
  bool tangent_damping() const { return tangent_damping_; }
  /// "tangent" damping: K_damp from the element tangents of the last internal_force call with tangents
  /// (the committed state: the step-end force sweep computes them, no second sweep).
  void refresh_tangent_damping() {
    if (!tangent_damping_) return;
    PhaseTimer::Scope scope(an_.timer(), "damping matrix (tangent, fixed pattern)");
    an_.tangent_sparse_fixed(K_damp_);
  }

 private:
  const model::Model& m_;
  FemAnalysis& an_;
  std::size_t n_;
  double alpha_hht_ = 0, beta_ = 0.25, gamma_ = 0.5;
  bool tangent_damping_ = false;
  std::vector<Matrix3d> Jv_;
  std::vector<double> mv_;
  std::vector<double> Lv_;  ///< longest element at each vertex [m] (F6's weight of rotations)
  std::vector<Matrix12d> K0e_;
  Eigen::SparseMatrix<double> K0_, K_damp_;
  VectorXd Mr_[3];            ///< M r_c, c = x, y, z (uniform excitation)
  bool uniform_ground_ = false;
  std::vector<VectorXd> iota_;  ///< (F15) quasi-static influence vectors of the ground-motion components
  double ra_ = 0, rb_ = 0;
  bool have_factor_ = false;  ///< the system holds a factorisation of an effective tangent
  double factor_dt_ = 0;      ///< its c_m = 1/(beta dt^2)
  std::vector<Matrix6d> vm_;  ///< per-vertex effective mass blocks (kept: no allocation per iteration)

 public:
  /// The system's factorisation was replaced by something else (e.g. the initial mass solve).
  void invalidate_factorization() { have_factor_ = false; }
};

/// Largest step of the automatic rule as a fraction of the duration when no record caps it (F6): a smooth
/// load's history is still sampled at 200 points or more.
constexpr int kMinStepsPerRun = 200;
/// A load difference across a breakpoint above this fraction of the load is a jump (acceleration reset);
/// below it, the rounding of two one-sided evaluations at a kink.
constexpr double kJumpThreshold = 1e-9;

/// The output interval of the history (F6: outputs never set the step) [s].
double history_interval(const model::Model& m) {
  return m.output.history_interval > 0 ? m.output.history_interval
         : m.analysis.output_interval > 0 ? m.analysis.output_interval
                                          : m.analysis.duration / 1000;
}

/// The dynamic step rule of the model (F6).
StepRule step_rule(const model::Model& m, const LoadBreakpoints& bp) {
  StepRule r;
  const auto& fs = m.analysis.fem;
  r.duration = m.analysis.duration;
  r.tolerance = fs.time_tolerance;
  r.easy_iterations = easy_iterations(fs.max_iterations);
  const std::optional<double> given = fs.dt ? fs.dt : m.analysis.dt;
  r.adaptive = !given;
  r.h_cap = given ? *given : r.duration / kMinStepsPerRun;
  if (r.adaptive && bp.min_sample_dt() > 0) r.h_cap = std::min(r.h_cap, bp.min_sample_dt());
  return r;
}

json run_dynamic(const model::Model& m, FemAnalysis& a, const std::filesystem::path& dir, json& s) {
  a.timer().enter("dynamics set-up (K0, initial acceleration, writers)");
  Dynamics dyn(m, a);
  dyn.set_tangent_damping(m.analysis.fem.damping_matrix == model::FemSettings::DampingMatrix::tangent);
  const double T = m.analysis.duration;
  const LoadBreakpoints bp = load_breakpoints(m);
  const StepRule rule = step_rule(m, bp);
  StepController ctl(rule);
  // breakpoints closer than this are one (a step of a few ulps would wreck a = du / (beta h^2))
  const double merge = 1e-9 * ctl.floor();
  const OutputSchedule hist_out(history_interval(m), T);
  const OutputSchedule vtk_out = m.output.vtk_interval > 0 ? OutputSchedule(m.output.vtk_interval, T) : OutputSchedule();
  const std::size_t nv = a.disc().n_vertices();
  DynState cur, trial, prev, at;
  cur.reset(nv);
  trial.reset(nv);
  // (R10) the static equilibrium under the permanent loads (Newton load control, F3); the dynamics start
  // from it at rest with those loads held (dyn.external includes them).
  const bool preloaded = model::has_permanent_loads(m);
  if (preloaded) {
    int it = 0;
    double res = 0;
    const bool ok = a.load_control(0.0, 1.0, m.analysis.fem.load_steps, a.load_vector(nullptr, LoadSelect::permanent),
                                   it, res);
    s["preload"] = {{"load_factor", 0.0}, {"permanent", true}, {"converged", ok}, {"iterations", it},
                    {"residual", res}, {"stations", a.stations_json(a.state())},
                    {"strain_energy_J", a.strain_energy(a.state())}};
    if (!ok)
      throw NumericalError("fem_ref: static pre-load under the permanent loads (gravity, permanent loads; R10) "
                           "did not converge: " + a.failure_message());
    cur.s = a.state();
    spdlog::info("fem dynamic  static pre-load under the permanent loads (R10): {} iterations, residual {:.3e}", it,
                 res);
  }
  std::unique_ptr<model::HistoryWriter> hist, energy;
  std::unique_ptr<model::VtkSeriesWriter> vtk;
  if (!dir.empty()) {
    hist = std::make_unique<model::HistoryWriter>(dir / "history.csv", a.history_columns());
    energy = std::make_unique<model::HistoryWriter>(
        dir / "energy.csv", std::vector<std::string>{"time_s", "kinetic_J", "strain_J"});
    if (vtk_out.n > 0)
      vtk = std::make_unique<model::VtkSeriesWriter>(dir, "fem", model::VtkSeriesWriter::Format::unstructured);
  }
  const double D_static = rule.adaptive ? dyn.static_response_scale() : 0.0;
  // initial acceleration from equilibrium at t = 0 (M a0 = f_ext(0) - f_int(0) - C v0 with v0 = 0):
  // starting from rest and zero deformation, a0 = M^{-1} f_ext(0).
  VectorXd fint_n = VectorXd::Zero(a.n_dofs()), fext_n = dyn.external(0.0);
  if (preloaded) a.internal_force(cur.s, fint_n, false);  // M a0 = f_ext(0) - f_int(u0) (R10)
  {
    std::vector<Matrix12d>& Ke = a.element_tangents();
    for (std::size_t e = 0; e < Ke.size(); ++e) Ke[e] = a.element_masses()[e];
    std::vector<Matrix6d> vm = a.vertex_masses();
    a.factorize_tangent(&vm);
    VectorXd acc;
    a.sys().solve(preloaded ? VectorXd(fext_n - fint_n) : fext_n, acc);
    dyn.invalidate_factorization();
    for (std::size_t v = 0; v < nv; ++v)
      for (int c = 0; c < 3; ++c) {
        cur.a[v][c] = acc[a.sys().dof(v, c)];
        cur.A[v][c] = acc[a.sys().dof(v, 3 + c)];
      }
  }
  long k_hist = 0, k_vtk = 0;
  MemberForceOutputs forces(m, a.disc(), dof_index(a), dir, true);  // (F9) histories
  VectorXd f_int_out;
  // Outputs at the scheduled times in (t_prev, t]: the step-end state where a time is the step end (to
  // round-off of t), else the interpolation F6 between the two committed step ends.
  auto write_outputs = [&](double t_prev, double t_now, double h) {
    PhaseTimer::Scope scope(a.timer(), "output (history, energy, VTK)");
    const double slack = 1e-9 * h;
    auto state_at = [&](double tau) -> const DynState& {
      if (h == 0 || tau >= t_now - slack) return cur;
      dyn.interpolate(prev, cur, h, std::clamp((tau - t_prev) / h, 0.0, 1.0), at);
      return at;
    };
    for (; k_hist < hist_out.n && hist_out.time(k_hist) <= t_now + slack; ++k_hist) {
      const double tau = hist_out.time(k_hist);
      const DynState& st = state_at(tau);
      if (hist) hist->write_row(a.history_row(tau, st.s));
      if (energy) energy->write_row(std::vector<double>{tau, dyn.kinetic_energy(st), a.strain_energy(st.s)});
      if (hist) {  // (F9) reactions g = f_int + M a + C v - f_ext at the row's state
        a.internal_force(st.s, f_int_out, false);
        VectorXd f_springs = VectorXd::Zero(f_int_out.size());
        add_support_springs(m, a.disc(), a.sys(), st.s, f_springs, nullptr);
        forces.dynamic_row(tau, st.s, f_int_out + dyn.inertia(st) + dyn.damping_force(dyn.velocity(st), tau) - dyn.external(tau),
                           f_springs);
      }
    }
    for (; k_vtk < vtk_out.n && vtk_out.time(k_vtk) <= t_now + slack; ++k_vtk) {
      const double tau = vtk_out.time(k_vtk);
      if (vtk) a.write_vtk(*vtk, tau, state_at(tau).s);
    }
  };
  write_outputs(0.0, 0.0, 0.0);
  a.timer().leave("dynamics set-up (K0, initial acceleration, writers)");
  long n_steps = 0;
  double max_disp = 0, t = 0, anchor = 0, anchor_h = 0;
  long anchor_k = 0;
  double D_run = 0;
  bool ok = true;
  std::string message;
  spdlog::info("fem dynamic  time step: {}", ctl.describe());
  const auto wall0 = std::chrono::steady_clock::now();
  auto last_progress = wall0;
  bool stopped = false;
  while (t < T) {
    if (model::stop_signal() != 0) {  // SIGINT / SIGTERM: stop at this step end; the rows so far stay whole
      stopped = true;
      break;
    }
    if (std::chrono::steady_clock::now() - last_progress > std::chrono::seconds(5)) {
      last_progress = std::chrono::steady_clock::now();
      const double el = std::chrono::duration<double>(last_progress - wall0).count();
      spdlog::info("fem dynamic  t = {:.6g} s of {:.6g} s ({:.1f} %), step {}, dt {:.3g} s, {} rejected, {} Newton "
                   "cuts, ETA {:.0f} s",
                   t, T, 100 * t / T, n_steps, ctl.step(), ctl.rejected(), ctl.newton_cuts(),
                   t > 0 ? el * (T - t) / t : 0.0);
    }
    const double t_break = bp.next_after(t, merge);
    const double h = ctl.attempt(t, t_break);
    const bool landing = h == t_break - t;
    // t = anchor + k h while the step stays the same: no drift from summing h (which would leave a sliver
    // before the next breakpoint after 1e5 steps)
    const double t1 = landing ? t_break : h == anchor_h ? anchor + static_cast<double>(anchor_k + 1) * h : t + h;
    // at a function breakpoint or the record's end the step ends on the load's left limit (F6)
    const bool one_sided = landing && std::binary_search(bp.times.begin(), bp.times.end(), t_break);
    const VectorXd fext_1 = dyn.external(one_sided ? std::nextafter(t1, -INFINITY) : t1);
    int it = 0;
    dyn.step_end = t1;
    if (!dyn.step(cur, trial, h, fint_n, fext_n, fext_1, it)) {
      ++a.stats().cuts;
      if (!ctl.newton_failed(h)) {
        ok = false;
        message = fmt::format(
            "Newton did not converge at t = {:.6g} s, step {} (dt {:.6g} s): the step fell below the floor "
            "{:.6g} s (cap {:.6g} s / 2^{}) after {} cuts in a row ({} in the run): {}",
            t, n_steps + 1, h, ctl.floor(), ctl.cap(), ctl.floor_halvings(), ctl.cuts_in_a_row(),
            ctl.newton_cuts(), a.last_failure());
        break;
      }
      spdlog::warn("fem dynamic  t {:.6g} s: Newton failed with dt {:.6g} s ({}), step cut to {:.6g} s (kept)", t, h,
                   a.last_failure(), ctl.step());
      continue;
    }
    double rho = 0;
    if (rule.adaptive) {  // (F6)
      const double D = std::max({D_run, dyn.largest(trial.s, t1), D_static}),
                   e = dyn.local_error(cur, trial, h, t, t1);
      rho = e == 0 ? 0.0 : e / (std::max(D, 1e-300) * rule.tolerance * (h / T));
    }
    const StepController::Verdict verdict = ctl.converged(h, rho, it);
    if (verdict == StepController::Verdict::floor) {
      ok = false;
      message = fmt::format(
          "the local error estimate (F6) needs a step below the floor {:.6g} s at t = {:.6g} s, step {} (dt {:.6g} "
          "s, error ratio {:.3g}); raise analysis.fem.time_tolerance (now {:.3g}) or give analysis.fem.dt",
          ctl.floor(), t, n_steps + 1, h, rho, rule.tolerance);
      break;
    }
    if (verdict == StepController::Verdict::rejected) continue;
    a.timer().enter("commit (state copy, loads)");
    std::swap(prev, cur);
    cur = trial;
    const double t_prev = t;
    if (landing) {
      anchor = t1;
      anchor_h = 0;
    } else if (h == anchor_h) {
      ++anchor_k;
    } else {
      anchor = t_prev;
      anchor_h = h;
      anchor_k = 1;
    }
    t = t1;
    ++n_steps;
    ++a.stats().steps;
    if (rule.adaptive) {
      D_run = std::max(D_run, dyn.largest(cur.s, t));
    }
    if (one_sided) {
      fext_n = dyn.external_right(t1, merge);
      const VectorXd df = fext_n - fext_1;
      if (df.norm() > kJumpThreshold * std::max(fext_n.norm(), fext_1.norm())) dyn.apply_load_jump(cur, df);
    } else {
      fext_n = fext_1;
    }
    for (const auto& u : cur.s.u) max_disp = std::max(max_disp, u.norm());
    a.timer().leave("commit (state copy, loads)");
    a.internal_force(cur.s, fint_n, dyn.tangent_damping());
    dyn.refresh_tangent_damping();
    write_outputs(t_prev, t, h);
  }
  const bool hht = m.analysis.fem.integrator == model::FemSettings::Integrator::hht;
  s["dynamic"] = {{"integrator", hht ? "hht" : "newmark"},
                  {"hht_alpha", hht ? m.analysis.fem.hht_alpha : 0.0},
                  {"newmark_beta", dyn.beta()},
                  {"newmark_gamma", dyn.gamma()},
                  {"dt_s", ctl.largest_step()},
                  {"dt_min_s", ctl.smallest_step()},
                  {"dt_max_s", ctl.largest_step()},
                  {"dt_rule", rule.adaptive ? "adaptive" : "fixed"},
                  {"dt_rule_text", ctl.describe()},
                  {"dt_cap_s", ctl.cap()},
                  {"dt_floor_s", ctl.floor()},
                  {"time_tolerance", rule.adaptive ? json(rule.tolerance) : json(nullptr)},
                  {"response_scale_static_m", D_static},
                  {"steps", n_steps},
                  {"rejected_steps", ctl.rejected()},
                  {"newton_cuts", ctl.newton_cuts()},
                  {"t_end_s", t},
                  {"max_displacement_m", max_disp},
                  {"output_interval_s", hist_out.interval},
                  {"history_rows", k_hist},
                  {"output_sampling", "at k * output_interval, cubic Hermite between step ends (F6; rotations: "
                                      "R_n exp(theta(s)), theta the Hermite of the body rotation vector)"},
                  {"rayleigh_alpha", dyn.rayleigh_alpha()},
                  {"rayleigh_beta", dyn.rayleigh_beta()},
                  {"damping_matrix", m.analysis.fem.damping_matrix == model::FemSettings::DampingMatrix::tangent
                                         ? "alpha M + beta K_tangent (step start)"
                                         : "alpha M + beta K_initial"},
                  {"base_excitation", m.ground_motions.empty()          ? "none"
                                      : m.multi_support_excitation() ? "multi-support, total formulation (F15)"
                                                                     : "relative formulation, F = -M r a_g"},
                  {"newton", "factorisation of the effective tangent kept (across steps at equal dt) while each "
                             "iteration reduces the residual by 0.2, else refactorised"}};
  spdlog::info("fem dynamic  {} steps, dt {:.6g} .. {:.6g} s, {} rejected, {} Newton cuts", n_steps,
               ctl.smallest_step(), ctl.largest_step(), ctl.rejected(), ctl.newton_cuts());
  s["status"] = ok ? "ok" : "failed";
  s["message"] = message;
  if (stopped) {
    // The last step end as a history row too, unless it is one already (the rows stay at step ends or k h).
    if (hist && (k_hist == 0 || hist_out.time(k_hist - 1) < t - 1e-9 * ctl.step())) {
      hist->write_row(a.history_row(t, cur.s));
      if (energy) energy->write_row(std::vector<double>{t, dyn.kinetic_energy(cur), a.strain_energy(cur.s)});
    }
    s["time_reached_s"] = t;
    model::check_stop(fmt::format("at t = {:.6g} s, step {}", t, n_steps));
  }
  return s;
}
