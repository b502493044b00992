#pragma once
/// Benchmark structures of a requested size (issue 7): a straight chain, a frame grid and a K6 dome, each
/// discretised with about N particles, and the set-up of a DEM System that does real work in every step
/// (a deterministic initial velocity and spin field, the model's loads, Rayleigh damping).
/// Set-up code only: nothing here runs inside a timed loop.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "dem/discretize.h"
#include "dem/stable_step.h"
#include "dem/system.h"
#include "model/generators.h"
#include "model/reader.h"

namespace memdem::bench {

/// A model and its discretisation kept together (System holds references to both).
struct BenchModel {
  std::string structure;      ///< "chain" | "frame" | "dome"
  long target_particles = 0;  ///< the size asked for
  nlohmann::json parameters;  ///< generator parameters actually used (rings, bays, particles per member)
  model::Model model;
  dem::Discretization disc;
};

namespace detail {

inline model::Model to_model(const nlohmann::json& doc) {
  return model::model_from_json(doc, "generated (bench)", std::filesystem::current_path());
}

/// Particles per member (>= 2) that brings n_nodes + n_members (ppm - 2) closest to `target`.
inline int particles_per_member(long target, std::size_t n_nodes, std::size_t n_members) {
  const double interior = static_cast<double>(target - static_cast<long>(n_nodes)) / static_cast<double>(n_members);
  return std::max(2, static_cast<int>(std::lround(interior)) + 2);
}

inline void dynamic_analysis(model::CommonOptions& c) {
  c.analysis.type = "dynamic";
  c.analysis.duration = 1.0;
  c.discretization.fem_elements_per_member = 1;
}

}  // namespace detail

/// Builds `structure` with about `target` particles:
/// chain: one cantilever member with `target` particles (target - 1 bonds);
/// frame: bays x bays x 2 bays storeys grid, bays = max(1, round(0.4 target^(1/4))), particles per member
///        chosen to reach the target;
/// dome:  K6 with rings = max(2, round(0.6 target^(1/4))), span growing with the rings (30 m at 7 rings),
///        particles per member chosen to reach the target.
/// Both the number of members and the particles per member grow with the size (more rings / bays and finer
/// spacing), so the particle ordering and the member length both change along the sweep.
inline std::unique_ptr<BenchModel> make_structure(const std::string& structure, long target) {
  if (target < 10) throw std::invalid_argument("bench: --particles must be >= 10");
  auto bm = std::make_unique<BenchModel>();
  bm->structure = structure;
  bm->target_particles = target;
  const double quarter = std::pow(static_cast<double>(target), 0.25);
  if (structure == "chain") {
    model::CantileverOptions o;
    detail::dynamic_analysis(o.common);
    o.length = 10.0;
    o.direction = Eigen::Vector3d(1.0, 0.3, 0.1);
    o.section = model::SectionOptions::rectangle(0.05, 0.05);
    o.tip_force = Eigen::Vector3d(0.0, 10.0, -10.0);
    o.common.discretization.dem_particles_per_member = static_cast<int>(target);
    bm->parameters = {{"segments", 1}, {"particles_per_member", target}};
    bm->model = detail::to_model(model::generate_cantilever(o));
  } else if (structure == "frame") {
    model::FrameOptions o;
    detail::dynamic_analysis(o.common);
    const int bays = std::max(1, static_cast<int>(std::lround(0.4 * quarter)));
    o.bays_x = o.bays_y = bays;
    o.storeys = 2 * bays;
    o.top_force = Eigen::Vector3d(1.0e3, 0.0, 0.0);
    o.common.discretization.dem_particles_per_member = 2;
    const model::Model coarse = detail::to_model(model::generate_frame(o));
    const int ppm = detail::particles_per_member(target, coarse.n_nodes(), coarse.n_members());
    o.common.discretization.dem_particles_per_member = ppm;
    bm->parameters = {{"bays_x", bays}, {"bays_y", bays}, {"storeys", o.storeys}, {"particles_per_member", ppm}};
    bm->model = detail::to_model(model::generate_frame(o));
  } else if (structure == "dome") {
    model::K6DomeOptions o;
    detail::dynamic_analysis(o.common);
    o.rings = std::max(2, static_cast<int>(std::lround(0.6 * quarter)));
    o.span = 30.0 * o.rings / 7.0;
    o.rise = o.span / 4.0;
    o.common.discretization.dem_particles_per_member = 2;
    const model::Model coarse = detail::to_model(model::generate_k6_dome(o));
    const int ppm = detail::particles_per_member(target, coarse.n_nodes(), coarse.n_members());
    o.common.discretization.dem_particles_per_member = ppm;
    bm->parameters = {{"rings", o.rings}, {"span_m", o.span}, {"rise_m", o.rise}, {"particles_per_member", ppm}};
    bm->model = detail::to_model(model::generate_k6_dome(o));
  } else {
    throw std::invalid_argument("bench: unknown structure '" + structure + "' (expected chain, frame, dome)");
  }
  bm->disc = dem::discretize(bm->model);
  return bm;
}

/// Upper bound of the largest circular frequency [rad/s] from per-particle Gershgorin row sums of the
/// reference stiffness over the smallest mass / principal inertia (cheap at 10^6 particles, where the
/// Lanczos estimate of stable_step() would need gigabytes for its basis).
inline double omega_bound(const dem::Discretization& disc) {
  const Eigen::Matrix2Xd rows = dem::stiffness_row_sums(disc);
  double w2 = 0.0;
  for (Eigen::Index p = 0; p < rows.cols(); ++p) {
    w2 = std::max(w2, rows(0, p) / disc.particles.mass(p));
    w2 = std::max(w2, rows(1, p) / disc.particles.inertia(p).minCoeff());
  }
  return std::sqrt(w2);
}

/// Settings of a benchmark System: dt = 0.5 x the Gershgorin-bound stable step with stiffness damping of
/// 2 % at that bound (D12, D13), 0.5 /s mass damping (D11).
struct StepSettings {
  double dt = 0;            ///< [s]
  double beta = 0;          ///< [s]
  double mass_damping = 0;  ///< [1/s]
};

inline StepSettings step_settings(const dem::Discretization& disc) {
  const double w = omega_bound(disc);
  constexpr double kXi = 0.02;        // stiffness damping ratio at the highest frequency: exercises (D12)
  constexpr double kSafety = 0.5;     // fraction of the (bounded) stable step (D13)
  StepSettings s;
  s.beta = 2.0 * kXi / w;
  s.dt = kSafety * (2.0 / w) * (std::sqrt(1.0 + kXi * kXi) - kXi);
  s.mass_damping = 0.5;
  return s;
}

/// Applies the settings, the law and the thread count, the model's loads at t = 0, and a deterministic
/// velocity (1 cm/s) and spin field on every free degree of freedom, so that every bond deforms in every
/// step from the first one on.
inline void prepare(dem::System& sys, const StepSettings& s, bool total_law, int threads, long parallel_minimum) {
  sys.dt = s.dt;
  sys.beta = s.beta;
  sys.mass_damping = s.mass_damping;
  sys.total_law = total_law;
  sys.threads = threads;
  sys.parallel_minimum = parallel_minimum;
  sys.set_loads(0.0);
  const auto& fixed = sys.disc().particles.fixed;
  constexpr double kVelocity = 1e-2;  // [m/s] amplitude of the initial velocity field
  constexpr double kSpin = 1e-2;      // [rad/s] amplitude of the initial angular velocity field
  for (Eigen::Index p = 0; p < sys.v.cols(); ++p) {
    const double x = static_cast<double>(p);
    const Eigen::Vector3d v(std::sin(0.37 * x), std::cos(0.71 * x), std::sin(1.13 * x + 0.5));
    const Eigen::Vector3d w(std::cos(0.53 * x), std::sin(0.29 * x + 1.0), std::cos(0.97 * x));
    bool rot_free = true;
    for (int d = 0; d < 3; ++d) {
      if (!fixed[static_cast<std::size_t>(p)][d]) sys.v(d, p) = kVelocity * v(d);
      rot_free = rot_free && !fixed[static_cast<std::size_t>(p)][3 + d];
    }
    // L = J omega with J in global axes (principal body inertia rotated by the orientation).
    if (rot_free) {
      const Eigen::Matrix3d R = sys.disc().particles.q0(static_cast<std::size_t>(p)).toRotationMatrix();
      const Eigen::Matrix3d J = R * sys.inertia(p).asDiagonal() * R.transpose();
      sys.L.col(p) = J * (kSpin * w);
    }
  }
}

/// Order-fixed sum of all components of u and q (serial): equal for bit-identical states.
inline double state_checksum(const dem::System& sys) {
  double s = 0.0;
  for (Eigen::Index i = 0; i < sys.u.size(); ++i) s += sys.u.data()[i];
  for (const auto& q : sys.q) s += q.w() + q.x() + q.y() + q.z();
  return s;
}

/// FNV-1a hash of the raw bytes of u, v, L and q: equal hashes of two runs mean (up to a 2^-64 chance)
/// bit-identical states, without keeping a copy of the first state alive (which would distort peak RSS).
inline std::uint64_t state_hash(const dem::System& sys) {
  std::uint64_t h = 14695981039346656037ull;
  auto mix = [&h](const void* data, std::size_t bytes) {
    const auto* c = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < bytes; ++i) {
      h ^= c[i];
      h *= 1099511628211ull;
    }
  };
  for (const Eigen::Matrix3Xd* m : {&sys.u, &sys.v, &sys.L})
    mix(m->data(), sizeof(double) * static_cast<std::size_t>(m->size()));
  for (const auto& q : sys.q) mix(q.coeffs().data(), 4 * sizeof(double));
  return h;
}

/// Hexadecimal floating-point text ("%a"): exact, so equal strings mean equal bits.
inline std::string hex_double(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", x);
  return buf;
}

}  // namespace memdem::bench
