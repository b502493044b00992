#pragma once
/// The three-way comparison (issue 15, doc/theory.md C13): CalculiX beside the DEM and the FEM on a static
/// model, `memdem compare MODEL --solvers dem,fem,ccx`. CalculiX runs on the FEM's mesh of the comparison
/// (matched mode: one B32R element per DEM bond) with its own section properties and kinematics.

#include <filesystem>
#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "model/model.h"

namespace memdem::compare {

/// Runs ccx on `ccx_model` into <out_dir>/ccx and compares the stations of `model` (the user's, not the
/// comparison's field stations) in <out_dir>/dem and <out_dir>/fem summary.json with it: per static level and
/// solver pair, C13 = max_s |u_a(s) - u_b(s)| / max_s |u_fem(s)|, and the stations' displacements. InputError
/// when ccx cannot express the model (check first with ccx_ref::check_supported).
nlohmann::json three_way(const model::Model& model, const model::Model& ccx_model,
                         const std::filesystem::path& out_dir);

/// The block's Markdown section for report.md and its terminal table.
std::string three_way_markdown(const nlohmann::json& block);
void print_three_way(const nlohmann::json& block, std::ostream& os);

}  // namespace memdem::compare
