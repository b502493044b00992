#pragma once
// Runs the DEM (one thread: bit-reproducible) and the FEM reference on a model into one output folder and
// returns their summaries (the DEM in DIR/dem, the FEM in DIR/fem): the set-up every DEM-vs-FEM test repeats.

#include <filesystem>
#include <utility>

#include <nlohmann/json.hpp>

#include "dem/dem.h"
#include "fem_ref/fem.h"

namespace memdem::testing {

inline nlohmann::json run_dem(const model::Model& m, const std::filesystem::path& dir) {
  dem::RunOptions o;
  o.out_dir = dir;
  o.threads = 1;
  return dem::run(m, o);
}

inline nlohmann::json run_fem(const model::Model& m, const std::filesystem::path& dir) {
  fem_ref::RunOptions o;
  o.out_dir = dir;
  return fem_ref::run(m, o);
}

/// Both, DEM first: {dem summary, fem summary}.
inline std::pair<nlohmann::json, nlohmann::json> run_dem_and_fem(const model::Model& m,
                                                                 const std::filesystem::path& dir) {
  nlohmann::json d = run_dem(m, dir);
  return {std::move(d), run_fem(m, dir)};
}

}  // namespace memdem::testing
