/// The summary's `ground_motion` block (writers.h), shared by the solvers.

#include <algorithm>
#include <cmath>

#include "model/model.h"
#include "model/writers.h"

namespace memdem::model {

nlohmann::json ground_motion_summary(const Model& m, double t_end) {
  if (m.ground_motions.empty()) return nullptr;
  nlohmann::json comps = nlohmann::json::array();
  for (const GroundMotion& g : m.ground_motions) {
    double peak = 0;
    for (double a : g.acc) peak = std::max(peak, std::abs(a));
    nlohmann::json sup;
    if (g.supports.empty()) {
      sup = "all";
    } else {
      sup = nlohmann::json::array();
      for (int n : g.supports) sup.push_back(m.node_ids[static_cast<std::size_t>(n)]);
    }
    comps.push_back({{"file", g.file},
                     {"dt_s", g.dt},
                     {"scale", g.scale},
                     {"direction", {g.direction[0], g.direction[1], g.direction[2]}},
                     {"duration_s", g.duration},
                     {"time_shift_s", g.time_shift},
                     {"supports", sup},
                     {"peak_acceleration_m_s2", peak},
                     {"peak_displacement_m", g.peak_displacement(t_end)},
                     {"end_velocity_m_s", g.velocity(t_end)}});
  }
  const bool multi = m.multi_support_excitation();
  return {{"formulation", multi ? "total: the supports follow their ground displacement (multi-support, D23 / F15); "
                                  "displacements are absolute"
                                : "relative: F = -M r a_g(t) (uniform); displacements are relative to the ground"},
          {"components", comps}};
}

}  // namespace memdem::model
