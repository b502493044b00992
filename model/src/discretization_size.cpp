/// Discretisation sizes and memory estimates (model/discretization_size.h).

#include "model/discretization_size.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

namespace memdem::model {

namespace {

/// Slack on L/s so that a length that is a multiple of the spacing up to rounding gets no extra bond/element.
constexpr double kSpacingSlack = 1e-9;
/// Largest count the solvers index with `int`.
constexpr double kMaxIndex = static_cast<double>(std::numeric_limits<int>::max());
/// Peak bytes per DEM particle with its bonds: stepping takes 333-386 B at 1e6 particles (doc/performance.md); at
/// set-up the discretisation's temporaries and the stable-step Lanczos basis (<= 256 MB) add to it: a
/// 500 000-particle cantilever peaked at 489 MB RSS, 820 B per particle above the program's 80 MB.
constexpr double kDemBytesPerParticle = 1000;
/// Peak bytes per FEM element (deal.II sparsity, matrices, UMFPACK factors, per-element 12 x 12 blocks): a
/// 20000-element cantilever peaked at 524 MB RSS, 22 KB per element above the program's 80 MB.
constexpr double kFemBytesPerElement = 25000;
/// Share of physical memory a run may use by default.
constexpr double kDefaultMemoryShare = 0.8;

std::int64_t member_count(int per_member, double max_length, double length) {
  if (per_member > 0) return per_member;
  if (!(max_length > 0)) return 0;
  const double n = std::ceil(length / max_length - kSpacingSlack);
  if (!(n < 9e18)) return std::numeric_limits<std::int64_t>::max();
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(n));
}

std::int64_t saturating_add(std::int64_t a, std::int64_t b) {
  return a > std::numeric_limits<std::int64_t>::max() - b ? std::numeric_limits<std::int64_t>::max() : a + b;
}

std::string g6(double x) {
  std::ostringstream os;
  os.precision(6);
  os << x;
  return os.str();
}

std::string bytes(double b) {
  const char* units[] = {"B", "KB", "MB", "GB", "TB", "PB"};
  int k = 0;
  while (b >= 1024 && k < 5) {
    b /= 1024;
    ++k;
  }
  std::ostringstream os;
  os.precision(3);
  os << b << " " << units[k];
  return os.str();
}

}  // namespace

std::int64_t dem_member_bonds(const Discretization& d, double length) {
  if (d.dem_particles_per_member > 0) return std::max(1, d.dem_particles_per_member - 1);
  return member_count(0, d.dem_max_spacing, length);
}

std::int64_t fem_member_elements(const Discretization& d, double length) {
  return member_count(d.fem_elements_per_member, d.fem_max_element_length, length);
}

DiscretizationSize discretization_size(const Model& m) {
  DiscretizationSize s;
  const auto& d = m.discretization;
  const bool dem = d.dem_particles_per_member > 0 || d.dem_max_spacing > 0;
  const bool fem = d.fem_elements_per_member > 0 || d.fem_max_element_length > 0;
  if (dem) s.dem_particles = static_cast<std::int64_t>(m.n_nodes());
  if (fem) s.fem_vertices = static_cast<std::int64_t>(m.n_nodes());
  for (const Member& mem : m.members) {
    const double L = member_length(m, mem);
    if (dem) {
      const std::int64_t nb = dem_member_bonds(d, L);
      s.dem_bonds = saturating_add(s.dem_bonds, nb);
      s.dem_particles = saturating_add(s.dem_particles, nb - 1);
    }
    if (fem) {
      const std::int64_t ne = fem_member_elements(d, L);
      s.fem_elements = saturating_add(s.fem_elements, ne);
      s.fem_vertices = saturating_add(s.fem_vertices, ne - 1);
    }
  }
  return s;
}

double dem_memory_estimate(const DiscretizationSize& s) { return kDemBytesPerParticle * static_cast<double>(s.dem_particles); }
double fem_memory_estimate(const DiscretizationSize& s) { return kFemBytesPerElement * static_cast<double>(s.fem_elements); }

double memory_limit(std::string* how) {
  if (const char* env = std::getenv("MEMDEM_MEMORY_LIMIT")) {
    char* end = nullptr;
    double v = std::strtod(env, &end);
    if (end && *end) {
      const char c = static_cast<char>(*end | 0x20);
      v *= c == 'k' ? 1024.0 : c == 'm' ? 1024.0 * 1024 : c == 'g' ? 1024.0 * 1024 * 1024 : c == 't' ? std::pow(1024.0, 4) : 1.0;
    }
    if (v > 0) {
      if (how) *how = "MEMDEM_MEMORY_LIMIT";
      return v;
    }
  }
  const double phys = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGESIZE));
  if (how) *how = "80 % of the physical memory, " + bytes(phys) + "; MEMDEM_MEMORY_LIMIT sets another";
  return phys > 0 ? kDefaultMemoryShare * phys : std::numeric_limits<double>::infinity();
}

std::vector<Problem> check_discretization_size(const Model& m, const std::string& file) {
  std::vector<Problem> out;
  const DiscretizationSize s = discretization_size(m);
  std::string how;
  const double limit = memory_limit(&how);
  auto check = [&](const char* path, const char* what, double count, double estimate, const char* per) {
    if (count <= 0) return;
    if (count > kMaxIndex)
      out.push_back({file, path, std::string("too large: the ") + what + " would number " + g6(count) +
                                     " (expected at most " + g6(kMaxIndex) + ", the solvers' index range)"});
    else if (estimate > limit)
      out.push_back({file, path, std::string("too large for this machine: ") + g6(count) + " " + what + " need about " +
                                     bytes(estimate) + " (" + per + ") (expected at most the memory limit " +
                                     bytes(limit) + ": " + how + ")"});
  };
  check("discretization.dem", "DEM particles", static_cast<double>(s.dem_particles), dem_memory_estimate(s),
        "estimate: 1000 B per particle with its bonds");
  check("discretization.fem", "FEM elements", static_cast<double>(s.fem_elements), fem_memory_estimate(s),
        "estimate: 25 KB per element");
  return out;
}

}  // namespace memdem::model
