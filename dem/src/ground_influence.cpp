/// (D23) Quasi-static influence vectors of a multi-support excitation.

#include "dem/ground_influence.h"

#include <Eigen/SparseCholesky>

#include "dem/reference_stiffness.h"
#include "model/errors.h"

namespace memdem::dem {

std::vector<Eigen::Matrix<double, 6, Eigen::Dynamic>> ground_influence(const model::Model& model,
                                                                        const Discretization& disc) {
  const auto np = static_cast<Eigen::Index>(disc.particles.n_particles());
  const Eigen::SparseMatrix<double> K = reference_stiffness(disc);
  const ReducedDofs dofs = reduced_dofs(disc);
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> kf(free_block(K, dofs));
  if (kf.info() != Eigen::Success)
    throw InputError(model.source_file, "damping",
                     "mass-proportional damping under a multi-support excitation is relative to the quasi-static "
                     "response to the support motions (D23), but the stiffness on the free DOFs is singular (a part "
                     "no support holds; expected supports that fix every rigid-body motion, or alpha = 0)");
  std::vector<Eigen::Matrix<double, 6, Eigen::Dynamic>> out;
  for (std::size_t k = 0; k < model.ground_motions.size(); ++k) {
    // e: the unit ground displacement along direction_k on the DOFs component k moves
    Eigen::VectorXd e = Eigen::VectorXd::Zero(6 * np);
    for (const model::Support& s : model.supports) {
      if (!s.ground_driven() || !model.ground_moves(k, s.node)) continue;
      for (int c = 0; c < 3; ++c)
        if (s.prescribed_function[static_cast<std::size_t>(c)] == model::kGroundMotionFunction)
          e[6 * s.node + c] = model.ground_motions[k].direction[c];  // particle i < n_nodes is node i
    }
    const Eigen::VectorXd r = K * e;
    Eigen::VectorXd rf(static_cast<Eigen::Index>(dofs.free.size()));
    for (std::size_t i = 0; i < dofs.free.size(); ++i) rf[static_cast<Eigen::Index>(i)] = -r[dofs.free[i]];
    const Eigen::VectorXd xf = kf.solve(rf);  // K_ff x_f = -K_fd e_d
    for (std::size_t i = 0; i < dofs.free.size(); ++i) e[dofs.free[i]] = xf[static_cast<Eigen::Index>(i)];
    out.emplace_back(Eigen::Map<const Eigen::Matrix<double, 6, Eigen::Dynamic>>(e.data(), 6, np));
  }
  return out;
}

}  // namespace memdem::dem
