#pragma once
/// Whole-structure checks that no single key can make: nodes on no member, rigid-body motions the supports
/// leave free (mechanisms, floating parts) in analyses that need a supported structure, and mass where a
/// dynamic analysis needs it. Kinematics only, no mechanics: every joint is rigid and every member carries all
/// six DOFs, so a connected part whose members have zero strain moves as one rigid body (u = t + w x X, rotation
/// w); its zero-energy modes are exactly the rigid-body motions its supports do not stop.

#include <string>
#include <vector>

#include "model/errors.h"
#include "model/model.h"

namespace memdem::model {

/// A connected part of the structure: members joined through shared nodes.
struct StructurePart {
  std::vector<int> members;  ///< indices into Model::members, increasing
  std::vector<int> nodes;    ///< indices into Model::nodes, increasing
};

/// Parts of the structure (connected components of the member graph), ordered by their first member.
std::vector<StructurePart> structure_parts(const Model& m);

/// Rigid-body motions of a part that its supports leave free: each a 6-vector (translation t [m], rotation
/// w [rad]) of u(X) = t + w x X, orthonormal in (t, L w) with L the part's size; empty if the part is fixed.
std::vector<Eigen::Matrix<double, 6, 1>> free_rigid_motions(const Model& m, const StructurePart& part);

/// A rigid-body motion in words: "translation along (1, 0, 0)" or "rotation about the axis through
/// (0, 0, 0) m along (0, 0, 1)" (plus the screw translation if any).
std::string describe_rigid_motion(const Eigen::Matrix<double, 6, 1>& motion);

/// The problems of the whole structure, with `file` in each: a node on no member; for static analyses a part
/// with a free rigid-body motion (named); for dynamic analyses a member without mass (density 0).
std::vector<Problem> check_structure(const Model& m, const std::string& file);

}  // namespace memdem::model
