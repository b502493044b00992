#include "compare/summary_print.h"

#include <spdlog/spdlog.h>

#include <cstdio>

namespace memdem::compare {
namespace {

double number(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : 0.0;
}

}  // namespace

void print_model_settings(const model::Model& m, const std::string& command) {
  const model::Analysis& a = m.analysis;
  const model::Discretization& d = m.discretization;
  spdlog::info("memdem {}: model '{}' ({}): {} nodes, {} members, {} supports, {} loads, {} stations", command,
               m.name, m.source_file, m.n_nodes(), m.n_members(), m.supports.size(), m.loads.size(),
               m.stations.size());
  switch (a.type) {
    case model::AnalysisType::static_: {
      std::string factors;
      for (double f : a.load_factors) factors += (factors.empty() ? "" : ", ") + fmt::format("{:g}", f);
      spdlog::info("analysis: static, load factors [{}]", factors);
      break;
    }
    case model::AnalysisType::dynamic:
      spdlog::info("analysis: dynamic, duration {:g} s, dt {}, output every {:g} s", a.duration,
                   a.dt ? fmt::format("{:g} s", *a.dt) : std::string("auto"), a.output_interval);
      break;
    case model::AnalysisType::modal: spdlog::info("analysis: modal, {} modes", a.n_modes); break;
  }
  spdlog::info("beam theory: {}; DEM: {} ({} bond law); FEM: {} ({} mass)",
               d.beam_theory == model::BeamTheory::timoshenko ? "Timoshenko" : "Euler-Bernoulli",
               d.dem_particles_per_member > 0 ? fmt::format("{} particles per member", d.dem_particles_per_member)
                                              : fmt::format("max spacing {:g} m", d.dem_max_spacing),
               d.bond_law == model::BondLaw::incremental ? "incremental" : "total",
               d.fem_elements_per_member > 0 ? fmt::format("{} elements per member", d.fem_elements_per_member)
                                             : fmt::format("max element length {:g} m", d.fem_max_element_length),
               d.fem_mass == model::MassMatrix::lumped ? "lumped" : "consistent");
  if (m.damping.type == model::DampingType::rayleigh)
    spdlog::info("damping: Rayleigh alpha = {:.6g} 1/s, beta = {:.6g} s{}", m.damping.alpha, m.damping.beta,
                 m.damping.omega0_auto ? " (omega0 auto, not yet resolved)" : "");
  for (const model::GroundMotion& g : m.ground_motions)
    spdlog::info("ground motion{}: {} ({} samples at {:g} s, scale {:.6g}, direction [{:g}, {:g}, {:g}], {:g} s used, "
                 "shifted {:g} s, {})",
                 m.multi_support_excitation() ? " (multi-support, total formulation)" : "", g.file, g.acc.size(), g.dt,
                 g.scale, g.direction.x(), g.direction.y(), g.direction.z(), g.duration, g.time_shift,
                 g.supports.empty() ? std::string("every support")
                                    : std::to_string(g.supports.size()) + " support(s)");
}

void print_summary(const nlohmann::json& s, const std::filesystem::path& dir) {
  std::printf("%s %s analysis of '%s': %s in %.3f s\n", s.value("solver", "?").c_str(),
              s.value("analysis", "?").c_str(), s.value("model", "?").c_str(), s.value("status", "ok").c_str(),
              number(s, "wall_time_s"));
  if (s.contains("static")) {
    std::printf("%12s %-16s %14s %14s %14s %12s %s\n", "load factor", "station", "x [m]", "y [m]", "z [m]",
                "residual", "converged");
    const nlohmann::json levels = s["static"].value("levels", nlohmann::json::array());
    for (const auto& level : levels) {
      const nlohmann::json stations = level.value("stations", nlohmann::json::object());
      for (const auto& [name, st] : stations.items()) {
        const auto& p = st.at("position");
        std::printf("%12.6g %-16s %14.7g %14.7g %14.7g %12.3e %s\n", number(level, "load_factor"), name.c_str(),
                    p.at(0).get<double>(), p.at(1).get<double>(), p.at(2).get<double>(), number(level, "residual"),
                    level.value("converged", false) ? "yes" : "NO");
      }
    }
  }
  if (s.contains("steps") && s.contains("dt_stable") && s["dt_stable"].is_number())
    std::printf("steps %.0f, dt %.6g s, stable dt %.6g s\n", number(s, "steps"), number(s, "dt"),
                number(s, "dt_stable"));
  else if (s.contains("steps"))
    std::printf("steps %.0f\n", number(s, "steps"));
  if (s.contains("energy"))
    std::printf("energy balance error %.3e\n", number(s["energy"], "balance_error"));
  if (s.contains("modal")) print_modal(s);
  std::printf("outputs: %s\n", dir.string().c_str());
}

void print_modal(const nlohmann::json& s) {
  const auto& m = s.at("modal");
  const auto& f = m.at("frequencies_hz");
  std::printf("%5s %14s %14s %14s\n", "mode", "f [Hz]", "T [s]", "omega [rad/s]");
  for (std::size_t i = 0; i < f.size(); ++i)
    std::printf("%5zu %14.6f %14.6f %14.6f\n", i + 1, f[i].get<double>(), 1.0 / f[i].get<double>(),
                2 * 3.14159265358979323846 * f[i].get<double>());
}

}  // namespace memdem::compare
