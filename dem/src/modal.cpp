/// DEM modal analysis (D18): lumped mass and rotary inertia, the bond law's reference-state Jacobian, the
/// generalised symmetric eigenproblem by Eigen (dense) or ARPACK (shift-invert Lanczos).

#include "dem/modal.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <numeric>

#include "dem/bond_law.h"
#include "dem/reference_stiffness.h"
#include "model/errors.h"
#include "model/writers.h"

extern "C" {
// ARPACK reverse-communication Lanczos (symmetric, implicit restarts) and its eigenvector extraction.
void dsaupd_(int* ido, char* bmat, int* n, char* which, int* nev, double* tol, double* resid, int* ncv, double* v,
             int* ldv, int* iparam, int* ipntr, double* workd, double* workl, int* lworkl, int* info);
void dseupd_(int* rvec, char* howmny, int* select, double* d, double* z, int* ldz, double* sigma, char* bmat, int* n,
             char* which, int* nev, double* tol, double* resid, int* ncv, double* v, int* ldv, int* iparam,
             int* ipntr, double* workd, double* workl, int* lworkl, int* info);
}

namespace memdem::dem {

namespace {

using SpMat = Eigen::SparseMatrix<double>;

/// The n_eigen largest eigenvalues of the symmetric operator `op` (n x n) by ARPACK dsaupd / dseupd (mode 1,
/// "LA"), eigenvectors Euclidean-normalised. `tol`: ARPACK's relative accuracy of the Ritz values.
template <class Op>
void arpack_largest(int n, int n_eigen, double tol, const Op& op, Eigen::VectorXd& values, Eigen::MatrixXd& vectors) {
  int ido = 0, nev = n_eigen, ncv = std::min(n, std::max(2 * n_eigen + 2, 40)), ldv = n, info = 1;
  char bmat[2] = "I", which[3] = "LA";
  Eigen::VectorXd resid(n);
  std::uint64_t seed = 0x9E3779B97F4A7C15ull;  // deterministic pseudo-random start (reproducible)
  for (int i = 0; i < n; ++i) {
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    resid[i] = 0.5 + static_cast<double>(seed >> 11) * 0x1.0p-53;
  }
  std::vector<double> v(static_cast<std::size_t>(ldv) * ncv), workd(3 * static_cast<std::size_t>(n));
  int lworkl = ncv * (ncv + 8);
  std::vector<double> workl(static_cast<std::size_t>(lworkl));
  int iparam[11] = {1, 0, std::max(1000, 10 * n), 1, 0, 0, 1, 0, 0, 0, 0};
  int ipntr[11] = {0};
  while (true) {
    dsaupd_(&ido, bmat, &n, which, &nev, &tol, resid.data(), &ncv, v.data(), &ldv, iparam, ipntr, workd.data(),
            workl.data(), &lworkl, &info);
    if (ido != -1 && ido != 1) break;
    Eigen::Map<const Eigen::VectorXd> x(workd.data() + ipntr[0] - 1, n);
    Eigen::Map<Eigen::VectorXd> y(workd.data() + ipntr[1] - 1, n);
    y = op(Eigen::VectorXd(x));
  }
  if (info < 0 || (info == 1))
    throw NumericalError("dem modal (ARPACK dsaupd): info " + std::to_string(info) +
                         (info == 1 ? " (maximum number of iterations reached)" : ""));
  int rvec = 1;
  char howmny[2] = "A";
  std::vector<int> select(static_cast<std::size_t>(ncv));
  Eigen::VectorXd d(nev);
  Eigen::MatrixXd z(n, nev);
  int ldz = n;
  double sigma = 0;
  dseupd_(&rvec, howmny, select.data(), d.data(), z.data(), &ldz, &sigma, bmat, &n, which, &nev, &tol, resid.data(),
          &ncv, v.data(), &ldv, iparam, ipntr, workd.data(), workl.data(), &lworkl, &info);
  if (info != 0) throw NumericalError("dem modal (ARPACK dseupd): info " + std::to_string(info));
  values = d;
  vectors = z;
}

}  // namespace

DemModes modal_modes(const Discretization& disc, int n_modes, ModalSolver solver) {
  const auto& P = disc.particles;
  const auto np = static_cast<int>(P.n_particles());
  const int n = 6 * np;
  const ReducedDofs dofs = reduced_dofs(disc);  // restrained DOFs and free joint rotations (D20) removed
  const std::vector<int>& free_index = dofs.free_index;
  const std::vector<int>& free = dofs.free;
  const int nf = static_cast<int>(free.size());
  if (nf == 0) throw NumericalError("dem modal: every DOF is restrained (no free DOF)");
  // M: m I3 and the global inertia R J_body R^T (R = q0 at the reference state) per particle (D1-D3)
  std::vector<Eigen::Triplet<double>> tm;
  for (int p = 0; p < np; ++p) {
    const Eigen::Matrix3d R = P.q0(p).toRotationMatrix();
    const Eigen::Matrix3d J = R * P.inertia(p).asDiagonal() * R.transpose();
    for (int i = 0; i < 3; ++i) {
      const int fi = free_index[static_cast<std::size_t>(6 * p + i)];
      if (fi >= 0) tm.emplace_back(fi, fi, P.mass(p));
      for (int j = 0; j < 3; ++j) {
        const int ri = free_index[static_cast<std::size_t>(6 * p + 3 + i)],
                  rj = free_index[static_cast<std::size_t>(6 * p + 3 + j)];
        if (ri >= 0 && rj >= 0 && J(i, j) != 0) tm.emplace_back(ri, rj, J(i, j));
      }
    }
  }
  // K: the bond law's Jacobian at the reference state in global axes (D10) with the springs (D21), free block
  SpMat M(nf, nf);
  M.setFromTriplets(tm.begin(), tm.end());
  const SpMat K = free_block(reference_stiffness(disc), dofs);
  double min_diag = INFINITY;
  for (int i = 0; i < nf; ++i) min_diag = std::min(min_diag, M.coeff(i, i));
  // natural ordering: M is block diagonal (no fill), so M = L L^T with no permutation
  const Eigen::SimplicialLLT<SpMat, Eigen::Lower, Eigen::NaturalOrdering<int>> llt(M);
  if (llt.info() != Eigen::Success || !(min_diag > 0))
    throw NumericalError("dem modal: the mass matrix on the free DOFs is not positive definite (a free DOF without "
                         "mass or rotary inertia); refusing the eigen-solve");
  const bool use_arpack = solver == ModalSolver::arpack || (solver == ModalSolver::automatic && nf > kDenseModalLimit);
  const int nm = std::min(n_modes, use_arpack ? nf - 1 : nf);
  DemModes out;
  out.free_dofs = nf;
  Eigen::VectorXd w2;
  Eigen::MatrixXd phif;
  if (!use_arpack) {
    out.solver = "eigen GeneralizedSelfAdjointEigenSolver (dense)";
    const Eigen::MatrixXd Kd(K), Md(M);
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(Kd, Md);
    if (es.info() != Eigen::Success) throw NumericalError("dem modal: the dense generalised eigen-solve failed");
    w2 = es.eigenvalues().head(nm);
    phif = es.eigenvectors().leftCols(nm);
  } else {
    out.solver = "arpack dsaupd on L^T K^{-1} L (shift-invert about 0, M = L L^T), Eigen SimplicialLDLT";
    const Eigen::SimplicialLDLT<SpMat> kf(K);
    if (kf.info() != Eigen::Success)
      throw NumericalError("dem modal: the bond stiffness on the free DOFs does not factorise (a mechanism?)");
    const SpMat L = llt.matrixL();
    // standard form: C y = nu y with C = L^T K^{-1} L, nu = 1/omega^2, phi = L^{-T} y
    auto op = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
      return L.transpose() * kf.solve(Eigen::VectorXd(L * x));
    };
    Eigen::VectorXd nu;
    Eigen::MatrixXd y;
    arpack_largest(nf, nm, 1e-14, op, nu, y);
    std::vector<int> order(static_cast<std::size_t>(nm));
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return nu[a] > nu[b]; });
    w2.resize(nm);
    phif.resize(nf, nm);
    for (int k = 0; k < nm; ++k) {
      w2[k] = 1.0 / nu[order[static_cast<std::size_t>(k)]];
      phif.col(k) = llt.matrixU().solve(Eigen::VectorXd(y.col(order[static_cast<std::size_t>(k)])));  // L^{-T} y
    }
  }
  out.omega2 = w2;
  out.phi = Eigen::MatrixXd::Zero(n, nm);
  for (int k = 0; k < nm; ++k) {
    const double mk = std::sqrt(phif.col(k).dot(M * phif.col(k)));
    for (int i = 0; i < nf; ++i) out.phi(free[static_cast<std::size_t>(i)], k) = phif(i, k) / mk;
  }
  return out;
}

nlohmann::json modal(const model::Model& model, int n_modes, const std::filesystem::path& out_dir,
                     ModalSolver solver) {
  using json = nlohmann::json;
  const auto t0 = std::chrono::steady_clock::now();
  const Discretization disc = discretize(model);
  const DemModes dm = modal_modes(disc, n_modes, solver);
  const auto& P = disc.particles;
  const auto np = static_cast<Eigen::Index>(P.n_particles());
  json m;
  std::vector<double> fr, per, om;
  json part = json::array(), eff = json::array(), shapes = json::array(), nodes = json::array();
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  for (Eigen::Index p = 0; p < np; ++p)
    for (int c = 0; c < 3; ++c)
      if (!P.fixed[static_cast<std::size_t>(p)][static_cast<std::size_t>(c)]) total[c] += P.mass(p);
  for (Eigen::Index k = 0; k < dm.omega2.size(); ++k) {
    const double w = std::sqrt(std::max(0.0, dm.omega2[k]));
    om.push_back(w);
    fr.push_back(w / (2 * M_PI));
    per.push_back(w > 0 ? 2 * M_PI / w : INFINITY);
    // L_c = phi^T M r_c: the mass-weighted sum of the mode's translations (M is diagonal on translations)
    Eigen::Vector3d Lc = Eigen::Vector3d::Zero();
    for (Eigen::Index p = 0; p < np; ++p)
      for (int c = 0; c < 3; ++c) Lc[c] += P.mass(p) * dm.phi(6 * p + c, k);
    part.push_back({Lc[0], Lc[1], Lc[2]});  // modal mass 1 (M-normalised)
    eff.push_back({Lc[0] * Lc[0], Lc[1] * Lc[1], Lc[2] * Lc[2]});
    auto u = [&](int p) { return Eigen::Vector3d(dm.phi.block<3, 1>(6 * p, k)); };
    json st = json::object();
    for (const auto& s : disc.stations) {
      const Eigen::Vector3d v = s.p1 >= 0 ? Eigen::Vector3d((1 - s.w) * u(s.p0) + s.w * u(s.p1)) : u(s.p0);
      st[s.name] = {v.x(), v.y(), v.z()};
    }
    shapes.push_back(st);
    json nd = json::array();
    for (std::size_t i = 0; i < model.n_nodes(); ++i) {
      const Eigen::Vector3d v = u(static_cast<int>(i));  // particle i is model node i
      nd.push_back({v.x(), v.y(), v.z()});
    }
    nodes.push_back(nd);
  }
  m["frequencies_hz"] = fr;
  m["periods_s"] = per;
  m["omega_rad_s"] = om;
  m["participation"] = part;
  m["effective_mass"] = eff;
  m["station_shapes"] = shapes;
  m["node_shapes"] = nodes;
  m["eigen_solver"] = dm.solver;
  m["free_dofs"] = dm.free_dofs;
  m["mass_matrix"] = "lumped (D1-D3)";
  m["total_mass_kg"] = {total[0], total[1], total[2]};
  json s;
  s["solver"] = "dem";
  s["model"] = model.name;
  s["model_file"] = model.source_file;
  s["analysis"] = "modal";
  s["n_particles"] = P.n_particles();
  s["n_bonds"] = disc.bonds.n_bonds();
  s["modal"] = m;
  s["status"] = "ok";
  s["message"] = "";
  s["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!out_dir.empty()) {
    std::filesystem::create_directories(out_dir);
    model::write_json_atomic(out_dir / "summary.json", s);
  }
  return s;
}

}  // namespace memdem::dem
