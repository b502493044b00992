#pragma once
/// `memdem converge STUDY.json`: a refinement study (C9 of THEORY.md section 3, issue 5). The levels and
/// solvers of a study are independent runs, dealt to the MPI ranks by estimated cost (deal_by_cost; rank 0
/// gathers, writes and reports); serial with one rank.
///
/// Study file (schema "memdem-study/1", documented key by key in doc/study-schema.md):
/// `{"schema": "memdem-study/1", "name": "bend45_particles", "model": "../models/bend45_static.json",
///   "set": ["analysis.load_factors=[1]"], "parameter": "dem_particles_per_member", "levels": [6, 11, 21],
///   "solvers": ["dem", "fem"], "station": "tip", "reference": "finest"}`
/// - `model` relative to the study file; `set` optional --set overrides.
/// - `parameter`: "dem_particles_per_member" (the FEM, if listed, gets particles - 1 elements: the matched
///   mesh), "fem_elements_per_member" (FEM only) or "dt" (analysis.dt, and analysis.fem.dt for the FEM).
///   h = 1/(particles - 1), 1/elements (fraction of a member) or dt [s].
/// - `levels`: >= 2 values, coarse to fine (any order is sorted).
/// - `station`: the station whose error is measured: static, max over load levels of C2 of its position;
///   dynamic, C3 of its displacement component with the largest reference peak.
/// - `reference`: "finest" (each solver's finest level; that level is left out of the fit) or a reference
///   table spec (compare/reference.h; static only), e.g. the continuum bend solution.

#include <filesystem>
#include <ostream>
#include <vector>

#include <nlohmann/json.hpp>

namespace memdem::compare {

struct ConvergeOptions {
  std::filesystem::path out_dir;  ///< tables and plots go to <out_dir>/converge/ (default results/<study>)
  int threads = 0;                ///< DEM threads per rank (0: cores / ranks)
  bool plots = true;
};

/// Runs the study; returns convergence.json's content on rank 0 (an empty object on the other ranks).
/// Bad study file: InputError (file, JSON path, value). Requires MPI to be initialised (fem_ref::Runtime).
nlohmann::json run_converge(const std::filesystem::path& study_file, const ConvergeOptions& options);

/// Longest processing time first (Graham 1969): the cases in decreasing cost (ties: lower index first), each
/// onto the rank with the least estimated load so far (ties: lower rank). Returns the rank of every case;
/// deterministic, so every rank computes the same assignment. `costs` in any unit >= 0; n_ranks >= 1.
std::vector<int> deal_by_cost(const std::vector<double>& costs, int n_ranks);

/// The terminal summary: per solver the levels, errors and wall times, the observed order and the GCI.
void print_converge_summary(const nlohmann::json& result, std::ostream& os);

}  // namespace memdem::compare
