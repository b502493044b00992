#pragma once
/// ccx_ref: CalculiX (ccx 2.20, Debian calculix-ccx) as a third, independent reference (issue 15). It links
/// model/ only: the geometry and loads come from the model, but CalculiX computes its own section properties
/// from the section's shape (*BEAM SECTION), its own beam kinematics (B32R: quadratic beams expanded to 20-node
/// bricks with reduced integration) and its own geometrically nonlinear statics (NLGEOM) and eigenvalues
/// (*FREQUENCY). doc/theory.md X1-X4 state the mapping; a model feature the mapping cannot express is refused
/// with InputError naming its JSON path (exit 2). The deck is kept in the output folder for the user.

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "model/model.h"

namespace memdem::ccx_ref {

/// The mesh the deck is written on (X1): per member n quadratic elements, 2 n + 1 nodes along its centreline
/// (an arc's nodes on the arc), model nodes shared.
struct CcxMesh {
  std::vector<Eigen::Vector3d> nodes;            ///< [m], ccx node k + 1 is nodes[k]
  std::vector<std::array<int, 3>> elements;      ///< ccx node numbers (1-based): end, middle, end
  std::vector<int> element_member;               ///< model member of each element
  std::vector<Eigen::Vector3d> element_normal;   ///< the section's 1-direction (the member's local y) at its middle
  std::vector<int> model_node;                   ///< ccx node number (1-based) of each model node
  /// ccx node numbers (1-based) along each member, from node_a to node_b
  std::vector<std::vector<int>> member_nodes;
};

/// Elements per member of the deck: the model's `discretization.fem` (elements_per_member or
/// max_element_length, as the FEM reference reads it).
int elements_per_member(const model::Model& m, const model::Member& mem);

/// Refuses (InputError, the JSON path of the first unsupported feature) what X1-X4 do not map.
void check_supported(const model::Model& m);

/// The mesh of X1.
CcxMesh mesh(const model::Model& m);

/// The CalculiX input deck (X1-X3) of the model on `mesh`: static (one NLGEOM step per load level, the nodal
/// loads times the level's factor) or modal (*FREQUENCY). Node set NSTATIONS holds the nodes the stations need.
std::string write_deck(const model::Model& m, const CcxMesh& mesh);

struct RunOptions {
  std::filesystem::path out_dir;  ///< results go to out_dir / "ccx"
  std::string ccx = "ccx";        ///< the CalculiX executable (PATH lookup)
};

/// Runs the model through CalculiX: writes <out>/ccx/model.inp, runs ccx there (ccx.log), reads model.dat and
/// writes <out>/ccx/summary.json ("static": levels with the stations' displacements, or "modal": the
/// frequencies). InputError for an unsupported model, NumericalError when ccx reports an error or does not
/// converge (its first *ERROR line), std::runtime_error when ccx cannot be started.
nlohmann::json run(const model::Model& m, const RunOptions& options);

/// Parsed model.dat (X4): per printed block (time, node -> displacement), and the eigenvalue table.
struct DatResults {
  struct Block {
    double time = 0;
    std::vector<std::pair<int, Eigen::Vector3d>> values;
  };
  std::vector<Block> displacements;
  std::vector<double> omega;  ///< [rad/s] of *FREQUENCY, ascending
};
DatResults read_dat(const std::filesystem::path& file);

}  // namespace memdem::ccx_ref
