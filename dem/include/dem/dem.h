#pragma once
/// The DEM solver's entry point (Qi & Ye 2017; THEORY.md section 1, doc/theory.md D1-D13).

#include <filesystem>

#include <nlohmann/json.hpp>

#include "model/model.h"

namespace memdem::dem {

struct RunOptions {
  std::filesystem::path out_dir;  ///< outputs go to <out_dir>/dem/
  int threads = 0;                ///< OpenMP threads; 0: the OpenMP default
};

/// Every refusal of dem::run that needs no analysis (the discretisation rules, masses of a dynamic run, the
/// analysis type): throws InputError as run() would, before anything is written. `memdem validate` calls it.
void check_model(const model::Model& model);

/// Runs the analysis the model asks for (static or dynamic) and writes <out_dir>/dem/summary.json,
/// history.csv, vtk/ and series.pvd. Returns the summary. Throws NumericalError (exit 3) on an unstable dt,
/// divergence or a static level that does not converge, after making the outputs written so far valid.
nlohmann::json run(const model::Model& model, const RunOptions& options);

}  // namespace memdem::dem
