#pragma once
/// How big each solver's discretisation of a model will be, counted from the model before anything is built,
/// and the memory that takes: a model too large for the machine is refused as bad input (exit 2) instead of
/// growing until the kernel kills it. The member rules here are the solvers' own (dem/src/discretize.cpp and
/// fem_ref/src/discretization.cpp call them).

#include <cstdint>
#include <string>
#include <vector>

#include "model/errors.h"
#include "model/model.h"

namespace memdem::model {

/// Bonds of a DEM member of length `length` [m]: particles_per_member - 1, or max(1, ceil(L/max_spacing - 1e-9));
/// 0 if neither is given. Exact in 64 bits for any input (no int overflow on absurd spacings).
std::int64_t dem_member_bonds(const Discretization& d, double length);
/// Elements of a FEM member: elements_per_member, or max(1, ceil(L/max_element_length - 1e-9)); 0 if neither.
std::int64_t fem_member_elements(const Discretization& d, double length);

struct DiscretizationSize {
  std::int64_t dem_particles = 0, dem_bonds = 0;  ///< 0 when the model has no DEM discretisation
  std::int64_t fem_vertices = 0, fem_elements = 0;
};
DiscretizationSize discretization_size(const Model& m);

/// Peak memory of a run [bytes], from measured costs per particle / element (doc/performance.md).
double dem_memory_estimate(const DiscretizationSize& s);
double fem_memory_estimate(const DiscretizationSize& s);

/// The memory a run may use [bytes]: MEMDEM_MEMORY_LIMIT (bytes, or a number with suffix K, M, G) when set,
/// else 80 % of the machine's physical memory. `how` says which ("MEMDEM_MEMORY_LIMIT" or "80 % of ...").
double memory_limit(std::string* how = nullptr);

/// Problems of a discretisation too large to build (index range of the solvers, memory limit), at the
/// discretization.dem / .fem paths, each naming the count, the estimate and the limit.
std::vector<Problem> check_discretization_size(const Model& m, const std::string& file);

}  // namespace memdem::model
