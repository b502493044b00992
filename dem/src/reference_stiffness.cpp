/// The DEM's reference-state stiffness (D10, D21) and its free DOFs (D20), for D18 and D23.

#include "dem/reference_stiffness.h"

#include <array>
#include <string>

#include "dem/bond_law.h"
#include "model/errors.h"

namespace memdem::dem {

ReducedDofs reduced_dofs(const Discretization& disc) {
  const auto& P = disc.particles;
  const auto np = static_cast<int>(P.n_particles());
  ReducedDofs out;
  out.free_index.assign(static_cast<std::size_t>(6 * np), -1);
  for (int p = 0; p < np; ++p) {
    std::array<bool, 6> removed = P.fixed[static_cast<std::size_t>(p)];
    if (static_cast<std::size_t>(p) < disc.free_rotations.size()) {
      for (const Eigen::Vector3d& w : disc.free_rotations[static_cast<std::size_t>(p)]) {
        Eigen::Index c = 0;
        if (w.cwiseAbs().maxCoeff(&c) < 1 - 1e-9)
          throw InputError("<model>", "members[].releases",
                           "dem: particle " + std::to_string(p) +
                               " has a free joint rotation oblique to the global axes (expected releases that "
                               "leave free rotations about global axes only)");
        removed[static_cast<std::size_t>(3 + c)] = true;
      }
    }
    for (int c = 0; c < 6; ++c)
      if (!removed[static_cast<std::size_t>(c)]) {
        out.free_index[static_cast<std::size_t>(6 * p + c)] = static_cast<int>(out.free.size());
        out.free.push_back(6 * p + c);
      }
  }
  return out;
}

Eigen::SparseMatrix<double> reference_stiffness(const Discretization& disc) {
  const auto& B = disc.bonds;
  const auto np = static_cast<Eigen::Index>(disc.particles.n_particles());
  std::vector<Eigen::Triplet<double>> tk;
  const std::vector<Eigen::Quaterniond> q_id(static_cast<std::size_t>(np), Eigen::Quaterniond::Identity());
  for (std::size_t b = 0; b < B.n_bonds(); ++b) {
    const Eigen::Matrix<double, 12, 12> K = corotated_bond_stiffness(B, q_id, b);
    int idx[12];
    for (int s = 0; s < 2; ++s)
      for (int c = 0; c < 6; ++c) idx[6 * s + c] = static_cast<int>(6 * B.ends(s, static_cast<Eigen::Index>(b)) + c);
    for (int i = 0; i < 12; ++i)
      for (int j = 0; j < 12; ++j)
        if (K(i, j) != 0) tk.emplace_back(idx[i], idx[j], K(i, j));
  }
  for (const auto& [sp, k] : disc.support_springs)
    for (int c = 0; c < 6; ++c)
      if (k[static_cast<std::size_t>(c)] != 0)
        tk.emplace_back(static_cast<int>(6 * sp + c), static_cast<int>(6 * sp + c), k[static_cast<std::size_t>(c)]);
  Eigen::SparseMatrix<double> K(6 * np, 6 * np);
  K.setFromTriplets(tk.begin(), tk.end());
  const Eigen::SparseMatrix<double> Kt = K.transpose();
  return 0.5 * (K + Kt);  // symmetric to round-off already (D10)
}

Eigen::SparseMatrix<double> free_block(const Eigen::SparseMatrix<double>& K, const ReducedDofs& dofs) {
  const auto nf = static_cast<Eigen::Index>(dofs.free.size());
  std::vector<Eigen::Triplet<double>> t;
  for (Eigen::Index j = 0; j < K.outerSize(); ++j) {
    const int fj = dofs.free_index[static_cast<std::size_t>(j)];
    if (fj < 0) continue;
    for (Eigen::SparseMatrix<double>::InnerIterator it(K, j); it; ++it) {
      const int fi = dofs.free_index[static_cast<std::size_t>(it.row())];
      if (fi >= 0) t.emplace_back(fi, fj, it.value());
    }
  }
  Eigen::SparseMatrix<double> out(nf, nf);
  out.setFromTriplets(t.begin(), t.end());
  return out;
}

}  // namespace memdem::dem
