/// dem_scaling: whole-run DEM benchmark of issue 7 (not Google Benchmark). Generates a chain, frame or K6
/// dome with about N particles, runs S full steps (evaluate_bonds + advance) R times and writes medians and
/// all samples of wall time per step, particle-steps/s, bond-updates/s, memory per particle and per bond and
/// peak RSS as JSON. With --threads T > 1 it runs the same problem on 1 thread too, the repeats interleaved
/// (1, T, 1, T, ...), and reports whether the final states are bit-identical.
///
///   dem_scaling --structure dome --particles 100000 --law total --threads 2 --steps 50 --repeats 5
///               [continued] --json out.json

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "bench_models.h"
#include "model/errors.h"

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

/// A field of /proc/self/status in bytes (VmHWM, VmRSS), 0 if unavailable.
std::size_t proc_status_bytes(const std::string& key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.compare(0, key.size() + 1, key + ":") == 0) {
      std::istringstream ss(line.substr(key.size() + 1));
      std::size_t kb = 0;
      ss >> kb;
      return kb * 1024;
    }
  }
  return 0;
}

/// Resets VmHWM to the current RSS (Linux >= 4.0, "5" > /proc/self/clear_refs); false if refused.
bool reset_peak_rss() {
  std::ofstream out("/proc/self/clear_refs");
  if (!out) return false;
  out << "5";
  out.close();
  return static_cast<bool>(out);
}

/// CPU time of the whole process (all threads) [s].
double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

double median(std::vector<double> x) {
  std::sort(x.begin(), x.end());
  const std::size_t n = x.size();
  return n == 0 ? 0.0 : (n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]));
}

struct Options {
  std::string structure = "dome";
  long particles = 1000;
  std::string law = "incremental";
  int threads = 1;
  int steps = 100;
  int repeats = 5;
  int warmup = -1;
  double repeat_seconds = 0;
  long parallel_minimum = 0;
  std::string json_file;
};

/// One repeat on `threads` threads: a fresh System, the untimed warm-up, then `steps` timed steps (the final
/// state after warm-up + steps is the same for every repeat and thread count: compared bit for bit). `steps`
/// (in/out): with o.repeat_seconds > 0 and `calibrate`, raised from the timed warm-up so that a repeat lasts
/// about that long.
struct Sample {
  double wall = 0, cpu = 0;  ///< per step [s]
  std::size_t mem = 0, hwm = 0, rss_before = 0;
  bool peak_reset = false, finite = false;
  std::string checksum;
  std::uint64_t hash = 0;
  int warm = 0;
  double warm_s = 0, kinetic = 0;
};

Sample run_repeat(const memdem::bench::BenchModel& bm, const memdem::bench::StepSettings& st, const Options& o,
                  int threads, bool calibrate, int& steps) {
  Sample r;
  r.peak_reset = reset_peak_rss();
  r.rss_before = proc_status_bytes("VmRSS");
  {
    memdem::dem::System sys(bm.model, bm.disc);
    memdem::bench::prepare(sys, st, o.law == "total", threads, o.parallel_minimum);
    r.warm = o.warmup >= 0 ? o.warmup : std::max(1, std::min(o.steps, 20));
    const auto tw = Clock::now();
    for (int k = 0; k < r.warm; ++k) {
      sys.evaluate_bonds();
      sys.advance();
    }
    r.warm_s = std::chrono::duration<double>(Clock::now() - tw).count();
    if (calibrate && o.repeat_seconds > 0 && r.warm_s > 0) {
      const double wanted = std::ceil(o.repeat_seconds * r.warm / r.warm_s);
      steps = std::max(steps, static_cast<int>(std::min(wanted, 1e8)));
    }
    const double c0 = process_cpu_seconds();
    const auto t0 = Clock::now();
    for (int k = 0; k < steps; ++k) {
      sys.evaluate_bonds();
      sys.advance();
    }
    r.wall = std::chrono::duration<double>(Clock::now() - t0).count() / steps;
    r.cpu = (process_cpu_seconds() - c0) / steps;
    r.finite = sys.first_non_finite() < 0 && sys.v.allFinite();
    r.mem = sys.memory_bytes();
    r.checksum = memdem::bench::hex_double(memdem::bench::state_checksum(sys));
    r.hash = memdem::bench::state_hash(sys);
    r.kinetic = sys.kinetic_energy();
  }
  r.hwm = proc_status_bytes("VmHWM");
  return r;
}

/// The JSON record of all repeats on one thread count.
json summarise(const memdem::bench::BenchModel& bm, const std::vector<Sample>& reps, int threads, int steps) {
  json r;
  std::vector<double> wall, cpu, psteps, bupdates;
  const double np = static_cast<double>(bm.disc.particles.n_particles());
  const double nb = static_cast<double>(bm.disc.bonds.n_bonds());
  std::size_t hwm = 0;
  for (const Sample& s : reps) {
    wall.push_back(s.wall);
    cpu.push_back(s.cpu);
    psteps.push_back(np / s.wall);
    bupdates.push_back(nb / s.wall);
    hwm = std::max(hwm, s.hwm);
  }
  const Sample& last = reps.back();
  r["warmup_steps"] = last.warm;
  r["warmup_s"] = last.warm_s;
  r["steps"] = steps;
  r["kinetic_energy_J"] = last.kinetic;
  r["threads"] = threads;
  r["samples"] = {{"wall_s_per_step", wall},
                  {"cpu_s_per_step", cpu},
                  {"particle_steps_per_s", psteps},
                  {"bond_updates_per_s", bupdates}};
  // cpu_utilisation: process CPU time / (wall time x threads); well below 1 on a loaded machine (waiting for
  // a core) or when threads spin-wait less than they are descheduled.
  r["median"] = {{"wall_s_per_step", median(wall)},
                 {"cpu_s_per_step", median(cpu)},
                 {"cpu_utilisation", median(cpu) / (median(wall) * threads)},
                 {"particle_steps_per_s", median(psteps)},
                 {"bond_updates_per_s", median(bupdates)},
                 {"bond_updates_per_s_per_core", median(bupdates) / threads},
                 {"ns_per_bond_update", 1e9 * median(wall) / nb}};
  r["memory_bytes"] = last.mem;
  r["memory_bytes_per_particle"] = static_cast<double>(last.mem) / np;
  r["memory_bytes_per_bond"] = static_cast<double>(last.mem) / nb;
  r["peak_rss_bytes"] = hwm;
  r["peak_rss_reset"] = last.peak_reset;
  r["rss_before_system_bytes"] = last.rss_before;
  r["peak_rss_per_particle"] = static_cast<double>(hwm) / np;
  r["peak_rss_above_baseline_per_particle"] =
      (static_cast<double>(hwm) - static_cast<double>(last.rss_before)) / np;
  bool finite = true, same = true;
  for (const Sample& s : reps) {
    finite = finite && s.finite;
    same = same && s.hash == reps.front().hash && s.checksum == reps.front().checksum;
  }
  r["finite"] = finite;
  r["repeats_identical"] = same;
  r["checksum"] = last.checksum;
  char hbuf[32];
  std::snprintf(hbuf, sizeof hbuf, "%016llx", static_cast<unsigned long long>(last.hash));
  r["state_hash"] = hbuf;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"DEM whole-run scaling benchmark (issue 7)"};
  Options o;
  app.add_option("--structure", o.structure, "chain | frame | dome")->check(CLI::IsMember({"chain", "frame", "dome"}));
  app.add_option("--particles", o.particles, "approximate number of particles")->check(CLI::Range(10L, 100000000L));
  app.add_option("--law", o.law, "incremental | total")->check(CLI::IsMember({"incremental", "total"}));
  app.add_option("--threads", o.threads, "threads (> 1: also runs 1 thread and checks bit identity)")->check(CLI::Range(1, 64));
  app.add_option("--steps", o.steps, "steps per repeat")->check(CLI::Range(1, 100000000));
  app.add_option("--repeats", o.repeats, "timed repeats")->check(CLI::Range(1, 1000));
  app.add_option("--warmup", o.warmup, "untimed steps before the repeats (default min(steps, 20))");
  app.add_option("--repeat-seconds", o.repeat_seconds,
                 "raise --steps so that one repeat lasts about this long (from the timed 1-thread warm-up)");
  app.add_option("--parallel-minimum", o.parallel_minimum,
                 "System::parallel_minimum for the runs (default 0: always split over the threads)");
  app.add_option("--json", o.json_file, "output file (default: stdout)");
  CLI11_PARSE(app, argc, argv);

  try {
    const std::string load_start = load_average();
    const std::size_t rss_process = proc_status_bytes("VmRSS");
    const auto t_setup = Clock::now();
    const auto bm = memdem::bench::make_structure(o.structure, o.particles);
    const auto st = memdem::bench::step_settings(bm->disc);
    const double setup_s = std::chrono::duration<double>(Clock::now() - t_setup).count();

    json out;
    out["program"] = "dem_scaling";
    out["structure"] = o.structure;
    out["target_particles"] = o.particles;
    out["particles"] = bm->disc.particles.n_particles();
    out["bonds"] = bm->disc.bonds.n_bonds();
    out["nodes"] = bm->model.n_nodes();
    out["members"] = bm->model.n_members();
    out["generator"] = bm->parameters;
    out["law"] = o.law;
    out["steps_requested"] = o.steps;
    out["repeat_seconds"] = o.repeat_seconds;
    out["repeats"] = o.repeats;
    out["parallel_minimum"] = o.parallel_minimum;
    out["dt_s"] = st.dt;
    out["beta_s"] = st.beta;
    out["mass_damping_per_s"] = st.mass_damping;
    out["setup_s"] = setup_s;
    out["rss_process_start_bytes"] = rss_process;
    out["load_average_start"] = load_start;

    std::vector<int> thread_counts{1};
    if (o.threads > 1) thread_counts.push_back(o.threads);
    // Repeats interleaved over the thread counts (1, T, 1, T, ...): on a shared machine a slow spell then
    // hits both alike instead of one whole series.
    std::vector<std::vector<Sample>> reps(thread_counts.size());
    int steps = o.steps;
    for (int rep = 0; rep < o.repeats; ++rep)
      for (std::size_t i = 0; i < thread_counts.size(); ++i)
        reps[i].push_back(run_repeat(*bm, st, o, thread_counts[i], rep == 0 && i == 0, steps));
    bool all_finite = true;
    for (std::size_t i = 0; i < thread_counts.size(); ++i) {
      out["runs"].push_back(summarise(*bm, reps[i], thread_counts[i], steps));
      const json& r = out["runs"].back();
      all_finite = all_finite && r["finite"].get<bool>() && r["repeats_identical"].get<bool>();
      std::fprintf(stderr, "dem_scaling %s N=%zu bonds=%zu %s T=%d: %.3g s/step, %.3g bond-updates/s, %.0f B/particle, checksum %s\n",
                   o.structure.c_str(), bm->disc.particles.n_particles(), bm->disc.bonds.n_bonds(), o.law.c_str(),
                   thread_counts[i], r["median"]["wall_s_per_step"].get<double>(),
                   r["median"]["bond_updates_per_s"].get<double>(), r["memory_bytes_per_particle"].get<double>(),
                   r["checksum"].get<std::string>().c_str());
    }
    out["steps"] = steps;
    if (thread_counts.size() > 1) {
      const json& a = out["runs"][0];
      const json& b = out["runs"][1];
      out["bit_identical"] = a["state_hash"] == b["state_hash"] && a["checksum"] == b["checksum"];
    }
    out["load_average_end"] = load_average();
    out["finite"] = all_finite;
    if (o.json_file.empty()) {
      std::cout << out.dump(1) << "\n";
    } else {
      std::ofstream f(o.json_file);
      f << out.dump(1) << "\n";
      if (!f) {
        std::fprintf(stderr, "dem_scaling: cannot write %s\n", o.json_file.c_str());
        return 2;
      }
    }
    if (!all_finite) {
      std::fprintf(stderr, "dem_scaling: non-finite state at the end of the run\n");
      return 3;
    }
    return 0;
  } catch (const memdem::InputError& e) {
    std::fprintf(stderr, "dem_scaling: %s\n", e.what());
    return 2;
  } catch (const memdem::NumericalError& e) {
    std::fprintf(stderr, "dem_scaling: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dem_scaling: %s\n", e.what());
    return 2;
  }
}
