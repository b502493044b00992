#pragma once
/// Multi-support excitation (doc/theory.md D23): the quasi-static influence vectors iota_k, the static
/// displacement of the linear DEM (reference-state stiffness D10 with the springs D21) when the supports that
/// ground-motion component k moves are displaced by its unit direction and every other DOF stays restrained.
/// The quasi-static velocity sum_k iota_k v_k(t) is what the mass-proportional dashpot acts relative to, so
/// that the total formulation damps the dynamic part of the motion only (as the relative formulation does).

#include <vector>

#include <Eigen/Core>

#include "dem/discretize.h"
#include "model/model.h"

namespace memdem::dem {

/// iota_k for every component k of model.ground_motions (6 x n_particles each: translations [m/m], rotations
/// [rad/m]). InputError when the free DOFs' stiffness is singular (a part no support holds).
std::vector<Eigen::Matrix<double, 6, Eigen::Dynamic>> ground_influence(const model::Model& model,
                                                                        const Discretization& disc);

}  // namespace memdem::dem
