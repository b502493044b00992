#pragma once
/// The DEM's linear stiffness at the reference state (D10: bond_local_stiffness() assembled in the reference
/// bond frames, with the support springs D21) and the DOFs that carry it, shared by the modal analysis (D18)
/// and the quasi-static influence of a multi-support excitation (D23).

#include <vector>

#include <Eigen/SparseCore>

#include "dem/discretize.h"

namespace memdem::dem {

/// The DOFs of the linearised DEM: index 6 p + c of particle p, component c (ux uy uz rx ry rz, global).
struct ReducedDofs {
  std::vector<int> free_index;  ///< per DOF: its index among the free DOFs, or -1 (restrained or removed)
  std::vector<int> free;        ///< the free DOFs in order
};

/// The free DOFs: not restrained by a support, and not a joint rotation that no bond end restrains (D20:
/// pin-jointed members; such a rotation carries neither stiffness nor load and is removed like a restrained
/// DOF). Throws InputError for a free joint rotation oblique to the global axes (it would need a rotated basis).
ReducedDofs reduced_dofs(const Discretization& disc);

/// The reference-state stiffness on every DOF (6 n_particles square, symmetric): the bonds' Jacobian D10 and
/// the support springs D21 on the diagonal.
Eigen::SparseMatrix<double> reference_stiffness(const Discretization& disc);

/// The rows and columns `dofs.free` of K.
Eigen::SparseMatrix<double> free_block(const Eigen::SparseMatrix<double>& K, const ReducedDofs& dofs);

}  // namespace memdem::dem
