#pragma once
/// `memdem compare`: the DEM and the FEM on one model, the metrics C1-C8 and C10 of THEORY.md section 3 at
/// every station and component, report.json / report.md, plot data (CSV) and plots (THEORY.md section 3, issue 5).
///
/// Matched mode: the FEM runs on a copy of the model with one element per DEM bond (elements_per_member =
/// particles_per_member - 1, or max_element_length = max_spacing: both solvers place their points on the true
/// centreline at equal fractions of each member) and lumped mass, so its nodes are the particle centres.
/// Converged mode: FEM elements per member doubled from the matched count (and, dynamic, the FEM time step
/// halved from the matched mesh's) until the FEM's own station results change by less than a tolerance; the
/// finest level is the reference.
/// Both modes add "field stations" at every particle centre (C8 over all matched nodes); their columns are
/// dropped from the solvers' history.csv after use unless keep_field_histories.

#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "compare/reference.h"
#include "model/model.h"

namespace memdem::compare {

enum class CompareMode { matched, converged };

struct CompareOptions {
  std::filesystem::path out_dir;          ///< <out_dir>/dem, <out_dir>/fem, <out_dir>/compare
  CompareMode mode = CompareMode::matched;
  int threads = 0;                        ///< DEM OpenMP threads (0: default)
  double converged_tolerance = 1e-4;      ///< converged mode: relative change between FEM levels
  int max_refinements = 5;                ///< converged mode: at most this many doublings
  bool plots = true;                      ///< run the matplotlib script
  int max_field_stations = 4000;          ///< more particles than this: C8 on the model's stations only
  bool keep_field_histories = false;      ///< keep every particle's columns in dem/ and fem/history.csv
  std::vector<ReferenceTable> references; ///< published points to report errors against
};

/// Runs both solvers and writes the report; returns report.json's content, whose "verdict" is "within" (matched
/// mode, every held metric within the stated expectation), "outside" (some are: "failing" lists them),
/// "reference_too_coarse" (the FEM reference's own predicted error, C10, exceeds a quarter of the tolerance,
/// or converged mode's FEM did not converge: "reference_check" lists why) or "not_assessed" (converged mode
/// with a converged reference: no bound is stated for the DEM's discretisation error). The memdem program
/// exits 4 for "outside" and "reference_too_coarse", after writing every output. InputError for a modal
/// analysis or a model the solvers refuse; NumericalError from a solver.
nlohmann::json run_compare(const model::Model& model, const CompareOptions& options);

/// The FEM model of matched mode: FEM discretisation from the DEM's, lumped mass (a copy; `model` unchanged).
model::Model matched_fem_model(const model::Model& model);

/// Adds a station at every DEM particle centre that is not yet a station (named `fs_n<node>` for model nodes
/// and `fs_m<member>_<k>` for interior particles); returns their names in particle order, or an empty list
/// (and no change) when that would exceed `max_stations`.
std::vector<std::string> add_field_stations(model::Model& model, int max_stations);

/// The terminal summary of a comparison: static station table (DEM, FEM and published coordinates) or the
/// history metrics per station, the flags, and where the report and plots are.
void print_compare_summary(const nlohmann::json& report, std::ostream& os);

/// Writes report.md from report.json's content.
std::string report_markdown(const nlohmann::json& report);

/// Runs `python3 SCRIPT KIND DIR` (compare/python/memdem_plots.py, or $MEMDEM_PLOT_SCRIPT); returns the
/// files it listed (DIR/plots.json), or an empty list with a warning that names each interpreter's own failure
/// (not found; its exit status and the last line of its output, e.g. the Python exception; a log that could not
/// be written) when python3, matplotlib or the script is missing or fails.
std::vector<std::string> run_plot_script(const std::string& kind, const std::filesystem::path& dir);

}  // namespace memdem::compare
