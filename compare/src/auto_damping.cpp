#include "compare/auto_damping.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "dem/discretize.h"
#include "dem/modal.h"
#include "fem_ref/fem.h"
#include "model/errors.h"

namespace memdem::compare {

namespace {

void set_omega0(model::Model& model, double omega0, const char* source) {
  if (!(omega0 > 0))
    throw NumericalError("damping.omega0 \"auto\": the fundamental circular frequency is not positive (" +
                         std::to_string(omega0) + " rad/s): is the structure supported?");
  model.damping.omega0 = omega0;
  model.damping.alpha = model.damping.xi * omega0;  // (25)
  model.damping.beta = model.damping.xi / omega0;   // (25)
  model.damping.omega0_auto = false;
  spdlog::info("damping: omega0 \"auto\" = {:.6g} rad/s ({:.6g} Hz) from the {} modal analysis: alpha = {:.6g} 1/s, "
               "beta = {:.6g} s (xi = {:.4g})",
               omega0, omega0 / (2 * 3.14159265358979323846), source, model.damping.alpha, model.damping.beta,
               model.damping.xi);
}

}  // namespace

void resolve_auto_damping(model::Model& model) {
  if (model.damping.type != model::DampingType::rayleigh || !model.damping.omega0_auto) return;
  const nlohmann::json modal = fem_ref::modal(model, 1, fem_ref::RunOptions{});
  set_omega0(model, modal.at("modal").at("omega_rad_s").at(0).get<double>(), "FEM");
}

void resolve_auto_damping_dem(model::Model& model) {
  if (model.damping.type != model::DampingType::rayleigh || !model.damping.omega0_auto) return;
  const dem::DemModes modes = dem::modal_modes(dem::discretize(model), 1);
  set_omega0(model, modes.omega2.size() > 0 ? std::sqrt(std::max(0.0, modes.omega2[0])) : 0.0, "DEM (D18)");
}

}  // namespace memdem::compare
