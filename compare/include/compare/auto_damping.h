#pragma once
/// Rayleigh damping with omega0 "auto": the fundamental circular frequency from the FEM modal analysis.

#include "model/model.h"

namespace memdem::compare {

/// If the model asks for omega0 "auto", runs a one-mode FEM modal analysis at the undeformed state and sets
/// omega0, alpha = xi omega0 and beta = xi / omega0 (eq. 25, THEORY D11-D12). Otherwise does nothing.
void resolve_auto_damping(model::Model& model);

/// The same from the DEM's own modal analysis (D18, the linearised DEM at the undeformed state): `memdem dem`
/// alone, without the FEM runtime. compare keeps the FEM's value for both solvers (one damping for the pair).
void resolve_auto_damping_dem(model::Model& model);

}  // namespace memdem::compare
