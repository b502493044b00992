#!/usr/bin/env python3
"""Summary of the DEM benchmark suite (issue 7): reads bench/results/{kernels,machine,scaling_*}.json and
writes summary.md (tables against the issue's targets, fitted cost exponents) and the log-log plot
performance_scaling.png|svg (time per step vs particles, both laws, 1 and 2 threads, a slope-1 reference).

    bench/make_performance.py --results bench/results --figures doc/figures
"""
import argparse
import glob
import json
import math
import os
import sys

# Targets of issue 7 (this 2-core machine, both bond laws).
TARGET_BOND_UPDATES_PER_CORE = 10e6   # on a dome of 1e5 particles (stretch 20e6)
STRETCH_BOND_UPDATES_PER_CORE = 20e6
TARGET_SPEEDUP = 1.8                  # 2 vs 1 threads on >= 1e5 particles
TARGET_EXPONENT = 1.05                # cost per step vs particles, 1e3 .. 1e6
TARGET_BYTES_PER_PARTICLE = 400.0     # including its bonds
LARGE = 50000                         # "1e5 particles or more" (the generated sizes are ~1e5 +- 1 %)


def best(run):
    """Fastest per-step wall time over the repeats of one dem_scaling run [s]."""
    return min(run["samples"]["wall_s_per_step"])


def load_scaling(results):
    rows = []
    for f in sorted(glob.glob(os.path.join(results, "scaling_*.json"))):
        with open(f) as fh:
            d = json.load(fh)
        runs = {r["threads"]: r for r in d["runs"]}
        rows.append({"file": os.path.basename(f), "d": d, "runs": runs})
    order = {"chain": 0, "frame": 1, "dome": 2}
    rows.sort(key=lambda r: (order.get(r["d"]["structure"], 9), r["d"]["particles"], r["d"]["law"]))
    return rows


def fit_exponent(xs, ys):
    """Least-squares slope of log y against log x."""
    lx = [math.log(x) for x in xs]
    ly = [math.log(y) for y in ys]
    n = len(lx)
    mx, my = sum(lx) / n, sum(ly) / n
    sxx = sum((a - mx) ** 2 for a in lx)
    if n < 2 or sxx == 0:
        return float("nan")
    return sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / sxx


def g(x, digits=3):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return f"{x:.{digits}g}"


def read_json(results, name):
    """The JSON file `name` of the results folder, or None if it is missing."""
    path = os.path.join(results, name)
    if not os.path.exists(path):
        return None
    with open(path) as fh:
        return json.load(fh)


def machine_block(results):
    m = read_json(results, "machine.json")
    if m is None:
        return ["Machine: unknown (machine.json missing)."], {}
    lines = [
        f"- Machine: {m.get('cpu_model', '?')}, {m.get('cpus', '?')} CPUs "
        f"({m.get('sockets', '?')} socket x {m.get('cores_per_socket', '?')} cores x "
        f"{m.get('threads_per_core', '?')} threads), L2 {m.get('l2', '?')}, L3 {m.get('l3', '?')}, "
        f"AVX2 {'yes' if m.get('flags_avx2') else 'no'}, AVX-512 {'yes' if m.get('flags_avx512f') else 'no'}",
        f"- Compiler: {m.get('compiler', '?')}, {m.get('build_type', 'Release')} (-O3 for dem and bench)",
        f"- Source: commit {m.get('git_commit', '?')}"
        + (" with uncommitted changes in dem/ or model/" if m.get("git_dirty_dem") else ""),
        f"- Run: {m.get('date', '?')}; load average at the start {' '.join(m.get('load_average_start', []))}, "
        f"at the summary {' '.join(open('/proc/loadavg').read().split()[:3])} "
        "(the machine is shared: a load above 2 means the timings include waiting for a core)",
    ]
    return lines, m


def kernels_table(results):
    k = read_json(results, "kernels.json")
    if k is None:
        return ["(kernels.json missing)"], {}
    bench = k.get("benchmarks", [])
    med = [b for b in bench if b.get("aggregate_name") == "median"]
    cv = {b["run_name"]: b for b in bench if b.get("aggregate_name") == "cv"}
    if not med:  # single repetition: the plain iteration rows
        med = [b for b in bench if b.get("run_type", "iteration") == "iteration"]
    reps = k.get("context", {}).get("library_build_type", "")
    lines = [
        "| benchmark | particles | bonds | real time per call [us] | CV | bond updates/s | per core | ns/bond | "
        "particle-steps/s |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    by_name = {}
    for b in med:
        name = b.get("run_name", b["name"])
        threads = int(name.split("threads:")[1].split("/")[0]) if "threads:" in name else 1
        unit = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}[b.get("time_unit", "ns")]
        t_us = b["real_time"] * unit
        c = cv.get(name)
        cv_text = f"{100 * c['real_time']:.1f} %" if c else "-"
        ps = b.get("particle_steps/s")
        lines.append(
            f"| {name.replace('/real_time', '')} | {int(b.get('particles', 0))} | {int(b.get('bonds', 0))} | "
            f"{g(t_us)} | {cv_text} | {g(b.get('bond_updates/s'))} | {g(b.get('bond_updates/s') / threads)} | "
            f"{g(b.get('ns_per_bond'))} | {g(ps) if ps else '-'} |")
        by_name[name.replace("/real_time", "")] = b
    ctx = k.get("context", {})
    lines.append("")
    lines.append(f"Google Benchmark context: {ctx.get('num_cpus', '?')} CPUs at {ctx.get('mhz_per_cpu', '?')} MHz, "
                 f"load average {ctx.get('load_avg', '?')}, benchmark library built as "
                 f"{reps or '?'}; medians over the repetitions, CV = coefficient of variation.")
    return lines, by_name


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", default=os.path.join(os.path.dirname(__file__), "results"))
    ap.add_argument("--figures", default=None, help="where performance_scaling.png|svg go (default: --results)")
    args = ap.parse_args()
    figures = args.figures or args.results
    rows = load_scaling(args.results)
    out = ["# DEM benchmark summary (issue 7)", "",
           "Generated by `scripts/bench.sh` (bench/make_performance.py) from the JSON files next to this one. "
           "Do not edit by hand.", ""]
    mlines, _ = machine_block(args.results)
    out += mlines + [""]

    # ---- scaling table ----
    out += ["## Whole-run scaling (dem_scaling)", "",
            "Each row: one structure, size and law; a full step is `evaluate_bonds(); advance();` "
            "(bond law, gather, kick, drift) with Rayleigh damping and an initial velocity/spin field on every "
            "particle. ns/step: median over the repeats; *best*: the fastest repeat (on a shared machine "
            "interference only slows a run down, so the fastest repeat is the least disturbed measure of the "
            "code; the speed-ups, the fitted exponents and the targets below use it); *spread* = (max - min) / "
            "median of the per-step samples. 2-thread rows: `parallel_minimum = 0` (every loop split), speed-up "
            "= best t(1) / best t(2), "
            "bit-identical = final u, v, L, q of the 1- and 2-thread runs hashed bit for bit. bytes/particle = "
            "`System::memory_bytes()` (state + discretisation arrays, bonds included) / particles; CPU use = "
            "process CPU time / (wall time x threads), low when threads wait for a core on the shared machine; RSS/particle "
            "= peak resident set (VmHWM, reset before each run) / particles, the whole process.", "",
            "| structure | particles | bonds | law | threads | steps x repeats | ns/step | best ns/step | spread | ns/bond update "
            "| bond updates/s per core | particle-steps/s | speed-up 2/1 | CPU use | bytes/particle | bytes/bond | "
            "RSS/particle | bit-identical |",
            "|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|"]
    series = {}  # (structure, law, threads) -> [(particles, s/step)]
    for r in rows:
        d = r["d"]
        t1 = r["runs"].get(1)
        for t, run in sorted(r["runs"].items()):
            m = run["median"]
            w = run["samples"]["wall_s_per_step"]
            spread = (max(w) - min(w)) / m["wall_s_per_step"] if m["wall_s_per_step"] > 0 else float("nan")
            speedup = best(t1) / best(run) if (t1 and t > 1) else None
            bit = ("yes" if d.get("bit_identical") else "**NO**") if t > 1 else ""
            cpu_text = f"{100 * m['cpu_utilisation']:.0f} %" if "cpu_utilisation" in m else "-"
            out.append(
                f"| {d['structure']} | {d['particles']} | {d['bonds']} | {d['law']} | {t} | "
                f"{run.get('steps', d.get('steps'))} x {len(w)} | {g(1e9 * m['wall_s_per_step'])} | "
                f"{g(1e9 * best(run))} | "
                f"{100 * spread:.0f} % | {g(m['ns_per_bond_update'])} | {g(m['bond_updates_per_s_per_core'])} | "
                f"{g(m['particle_steps_per_s'])} | {g(speedup) if speedup else ''} | {cpu_text} | "
                f"{run['memory_bytes_per_particle']:.0f} | {run['memory_bytes_per_bond']:.0f} | "
                f"{run['peak_rss_per_particle']:.0f} | {bit} |")
            series.setdefault((d["structure"], d["law"], t), []).append((d["particles"], best(run)))
    out.append("")

    # ---- fitted exponents ----
    out += ["## Cost per step against size", "",
            "Least-squares slope of log(time per step) against log(particles) over all measured sizes "
            f"(target <= {TARGET_EXPONENT} from 1e3 to 1e6 particles; the frame stops at 1e5).", "",
            "The second exponent leaves out the ~1e3 point, where fixed per-step costs (thread fork/barrier, "
            "loop set-up) still weigh.", "",
            "| structure | law | threads | sizes | particles | exponent | exponent >= 1e4 |",
            "|---|---|---:|---:|---|---:|---:|"]
    exponents = {}
    for (s, law, t), pts in sorted(series.items()):
        pts.sort()
        e = fit_exponent([p for p, _ in pts], [y for _, y in pts])
        exponents[(s, law, t)] = (e, pts)
        big = [(p, y) for p, y in pts if p >= 5000]
        e_big = fit_exponent([p for p, _ in big], [y for _, y in big]) if len(big) >= 2 else float("nan")
        out.append(f"| {s} | {law} | {t} | {len(pts)} | {pts[0][0]} .. {pts[-1][0]} | {g(e, 3)} | {g(e_big, 3)} |")
    out.append("")

    # ---- kernels ----
    out += ["## Microbenchmarks (dem_kernels_bench, Google Benchmark)", "",
            "`BM_BondLaw` = `System::evaluate_bonds()` alone (the bond law over all bonds); `BM_Step` = "
            "`evaluate_bonds()` + `advance()`. K6 domes of ~1e3 and ~1e5 particles; real time.", ""]
    klines, kern = kernels_table(args.results)
    out += klines + [""]

    # ---- targets ----
    out += ["## Against the targets of issue 7", "",
            "| target | law | measured | goal | met |", "|---|---|---:|---:|---|"]
    for law in ("incremental", "total"):
        b = kern.get(f"BM_BondLaw/{law}/particles:100000/threads:1")
        if b:
            v = b["bond_updates/s"]
            out.append(f"| bond law, dome 1e5, 1 thread (BM_BondLaw) [bond updates/s/core] | {law} | {g(v)} | "
                       f"{g(TARGET_BOND_UPDATES_PER_CORE)} (stretch {g(STRETCH_BOND_UPDATES_PER_CORE)}) | "
                       f"{'yes' if v >= TARGET_BOND_UPDATES_PER_CORE else 'no'} |")
        for r in rows:
            d = r["d"]
            if d["structure"] == "dome" and d["law"] == law and LARGE <= d["particles"] < 10 * LARGE and 1 in r["runs"]:
                v = d["bonds"] / best(r["runs"][1])
                out.append(f"| full step, dome {d['particles']}, 1 thread (dem_scaling, best repeat) [bond updates/s/core] | "
                           f"{law} | {g(v)} | {g(TARGET_BOND_UPDATES_PER_CORE)} | "
                           f"{'yes' if v >= TARGET_BOND_UPDATES_PER_CORE else 'no'} |")
        for r in rows:
            d = r["d"]
            if d["law"] == law and d["particles"] >= LARGE and 1 in r["runs"] and 2 in r["runs"]:
                sp = best(r["runs"][1]) / best(r["runs"][2])
                out.append(f"| speed-up 2/1 threads, {d['structure']} {d['particles']}, bit-identical "
                           f"{'yes' if d.get('bit_identical') else 'NO'} | {law} | {g(sp)} | {TARGET_SPEEDUP} | "
                           f"{'yes' if sp >= TARGET_SPEEDUP and d.get('bit_identical') else 'no'} |")
        for (s, l2, t), (e, pts) in sorted(exponents.items()):
            if l2 == law and t == 1:
                out.append(f"| cost exponent, {s}, {pts[0][0]} .. {pts[-1][0]}, 1 thread | {law} | {g(e)} | "
                           f"<= {TARGET_EXPONENT} | {'yes' if e <= TARGET_EXPONENT else 'no'} |")
        worst = max((r["runs"][1]["memory_bytes_per_particle"] for r in rows
                     if r["d"]["law"] == law and 1 in r["runs"] and r["d"]["particles"] >= LARGE), default=None)
        if worst is not None:
            out.append(f"| bytes per particle incl. bonds (largest over >= 1e5 runs) | {law} | {worst:.0f} | "
                       f"<= {TARGET_BYTES_PER_PARTICLE:.0f} | {'yes' if worst <= TARGET_BYTES_PER_PARTICLE else 'no'} |")
    out.append("")
    out += ["Anchors (issue 7): the paper's Fortran code, frame 549 particles x 120 000 steps in 74.6 s "
            "(about 0.9 M particle-steps/s, 2008 PC); LAMMPS bpm/rotational about 4 M bond updates/s per core.", ""]

    # ---- plot ----
    plotted = make_plot(series, figures)
    if plotted:
        rel = os.path.relpath(os.path.join(figures, "performance_scaling.svg"), args.results)
        out += [f"![time per step against particles]({rel})", ""]
    with open(os.path.join(args.results, "summary.md"), "w") as fh:
        fh.write("\n".join(out))
    print(f"make_performance: wrote {os.path.join(args.results, 'summary.md')}"
          + (f" and {figures}/performance_scaling.png|svg" if plotted else " (no plot: matplotlib missing)"))


def make_plot(series, figures):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return False
    structures = [s for s in ("chain", "frame", "dome") if any(k[0] == s for k in series)]
    if not structures:
        return False
    fig, axes = plt.subplots(1, len(structures), figsize=(4.2 * len(structures), 4.0), sharey=True, squeeze=False)
    style = {("incremental", 1): ("C0", "o", "-"), ("incremental", 2): ("C0", "s", "--"),
             ("total", 1): ("C3", "o", "-"), ("total", 2): ("C3", "s", "--")}
    for ax, s in zip(axes[0], structures):
        xs_all = []
        for (s2, law, t), pts in sorted(series.items()):
            if s2 != s:
                continue
            pts = sorted(pts)
            xs = [p for p, _ in pts]
            ys = [y for _, y in pts]
            xs_all += xs
            c, mk, ls = style.get((law, t), ("k", "x", ":"))
            ax.loglog(xs, ys, color=c, marker=mk, linestyle=ls, label=f"{law}, {t} thread{'s' if t > 1 else ''}")
        ref = series.get((s, "incremental", 1)) or next(v for k, v in series.items() if k[0] == s)
        x0, y0 = sorted(ref)[0]
        xr = [min(xs_all), max(xs_all)]
        ax.loglog(xr, [y0 * x / x0 for x in xr], color="0.5", linestyle=":", label="slope 1")
        ax.set_title(s)
        ax.set_xlabel("particles")
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].set_ylabel("wall time per step [s]")
    axes[0][-1].legend(fontsize=8)
    fig.suptitle("DEM full step (bond law + gather + kick + drift), fastest repeat", fontsize=10)
    fig.tight_layout()
    os.makedirs(figures, exist_ok=True)
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(figures, f"performance_scaling.{ext}"), dpi=120)
    plt.close(fig)
    return True


if __name__ == "__main__":
    sys.exit(main())
