#!/usr/bin/env python3
"""Static-relaxation benchmark of issue 13, item 2.2.

Runs build/dem_static (one static solver on one model, R repeats, deterministic iteration counts, median wall
and CPU time) over the cases and solvers below, and times `memdem dem` against `memdem fem` end to end on the
same models, interleaved, in the same session. Writes bench/results/static_relaxation.json and .md.

    python3 bench/static_relaxation.py --build build [--repeats 5] [--quick]

Cases: the thin strip (data/models/strip_static.json), the shipped cantilever at 11, 41, 161, 641 and 2001
particles per member, the static K6 dome, the 45-degree bend and the roll-up with both bond laws.
Solvers: the preconditioned Newton-Krylov default and, for the comparison, its Krylov-free variant (modified
Newton: x += P^-1 r), the block-diagonal P (the 6x6 particle blocks of K_f: the best local "mass scaling"),
and the explicit relaxations: secant_damping (the method of 475f249), kinetic_damping, fire, adaptive_damping.
The explicit solvers run once (their step counts are deterministic; a 2e6-step run takes minutes) with a
step cap per level; a capped run is reported as not converged with its residual.
"""

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MODELS = os.path.join(ROOT, "data", "models")


def cases(quick):
    """(label, model file, overrides, preconditioned solver only)."""
    sizes = [11, 161] if quick else [11, 41, 161, 641, 2001]
    c = [("strip", "strip_static.json", [], False)]
    for n in sizes:
        c.append((f"cantilever {n}", "cantilever.json", [f"discretization.dem.particles_per_member={n}"], False))
    # The same cantilever 100 times the load (tip deflection 0.1 L): geometrically nonlinear, so that the
    # refinement study sees Newton iterations that do work (the linear check load converges in 5 at any N).
    for n in sizes:
        c.append((f"cantilever {n}, 0.1 L", "cantilever.json",
                  [f"discretization.dem.particles_per_member={n}", "loads[0].force=[0,0,-840]"], True))
    c.append(("K6 dome", "k6_dome_static.json", [], False))
    for law in ("incremental", "total"):
        c.append((f"bend45 {law}", "bend45_static.json", [f'discretization.dem.bond_law="{law}"'], False))
        c.append((f"rollup {law}", "rollup.json", [f'discretization.dem.bond_law="{law}"'], False))
    return c


# (label, solver, extra dem_static arguments)
SOLVERS = [
    ("preconditioned (Newton-Krylov)", "preconditioned", []),
    ("modified Newton (P^-1 r, no Krylov)", "preconditioned", ["--krylov", "0"]),
    ("block-diagonal P (6x6 mass scaling) + Krylov", "preconditioned", ["--block-diagonal"]),
    ("secant_damping (475f249)", "secant_damping", []),
    ("kinetic_damping", "kinetic_damping", []),
    ("fire", "fire", []),
    ("adaptive_damping (Underwood)", "adaptive_damping", []),
]


def explicit(solver):
    return solver != "preconditioned"


def step_cap(case, solver, extra, quick):
    """Per-level cap: explicit solvers 2e6 steps (475f249's default), 2e5 on the large cases (a 2e6-step run of
    641 particles takes ~10 min); preconditioned variants without Krylov or with the block-diagonal P:
    2e5 iterations."""
    large = any(s in case for s in ("641", "2001", "dome"))
    if explicit(solver):
        return 20000 if quick else (200000 if large else 2000000)
    if extra:
        return 20000 if quick else 200000
    return None


def run_dem_static(build, model, sets, solver, extra, repeats, cap):
    cmd = [os.path.join(build, "dem_static"), "--model", os.path.join(MODELS, model), "--solver", solver,
           "--repeats", str(repeats), "--threads", "1"] + extra
    for s in sets:
        cmd += ["--set", s]
    if cap:
        cmd += ["--max-steps", str(cap)]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        return {"error": p.stderr.strip()[-400:]}
    return json.loads(p.stdout.strip().splitlines()[-1])


def time_memdem(build, command, model, sets, out):
    cmd = [os.path.join(build, "memdem"), "-q", command, os.path.join(MODELS, model), "-o", out]
    if command == "dem":
        cmd += ["--threads", "1"]
    for s in sets:
        cmd += ["--set", s]
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    summary = {}
    try:
        with open(os.path.join(out, command, "summary.json")) as f:
            summary = json.load(f)
    except OSError:
        pass
    return wall, p.returncode, summary


def machine():
    info = {"platform": platform.platform(), "cpus": os.cpu_count()}
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        for line in out.splitlines():
            if line.startswith("Model name:"):
                info["cpu"] = line.split(":", 1)[1].strip()
    except OSError:
        pass
    info["load_average"] = os.getloadavg()
    return info


def fmt_time(x):
    return f"{x:.3g}" if x is not None else "-"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--quick", action="store_true", help="fewer cases, lower caps (a two-minute check)")
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results"))
    ap.add_argument("--only", default="", help="comma-separated solver names to run (default: all)")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    result = {"machine_start": machine(), "repeats": a.repeats, "runs": [], "end_to_end": []}
    only = set(a.only.split(",")) if a.only else None
    for label, model, sets, precond_only in cases(a.quick):
        for slabel, solver, extra in SOLVERS:
            if (only and solver not in only) or (precond_only and (explicit(solver) or extra)):
                continue
            cap = step_cap(label, solver, extra, a.quick)
            reps = 1 if (explicit(solver) or extra) else a.repeats
            r = run_dem_static(a.build, model, sets, solver, extra, reps, cap)
            r.update({"case": label, "method": slabel, "cap": cap})
            result["runs"].append(r)
            print(f"{label:18s} {slabel:44s} steps {r.get('steps', '-')!s:>9} conv {r.get('converged', '-')!s:5} "
                  f"cpu {fmt_time(r.get('cpu_s_median'))} s", flush=True)
    # End to end, interleaved: memdem dem (preconditioned default) and memdem fem on the same model file.
    with tempfile.TemporaryDirectory() as tmp:
        for label, model, sets, precond_only in cases(a.quick):
            if precond_only:
                continue
            walls = {"dem": [], "fem": []}
            internal = {"dem": [], "fem": []}
            rcs = {}
            for _ in range(a.repeats):
                for command in ("dem", "fem"):
                    w, rc, s = time_memdem(a.build, command, model, sets, os.path.join(tmp, command))
                    walls[command].append(w)
                    internal[command].append(s.get("wall_time_s"))
                    rcs[command] = rc
            e = {"case": label, "dem_wall_s": walls["dem"], "fem_wall_s": walls["fem"],
                 "dem_internal_s": internal["dem"], "fem_internal_s": internal["fem"], "exit": rcs,
                 "dem_median_s": statistics.median(walls["dem"]), "fem_median_s": statistics.median(walls["fem"])}
            result["end_to_end"].append(e)
            print(f"{label:18s} memdem dem {e['dem_median_s']:.3f} s, memdem fem {e['fem_median_s']:.3f} s "
                  f"(exit {rcs})", flush=True)
    result["machine_end"] = machine()
    with open(os.path.join(a.out, "static_relaxation.json"), "w") as f:
        json.dump(result, f, indent=1)
    write_markdown(result, os.path.join(a.out, "static_relaxation.md"))


def write_markdown(result, path):
    m0, m1 = result["machine_start"], result["machine_end"]
    lines = ["# Static relaxation benchmark (issue 13, item 2.2)", "",
             f"Machine: {m0.get('cpu', '?')}, {m0.get('cpus')} CPUs; load average at the start "
             f"{m0['load_average'][0]:.1f}, at the end {m1['load_average'][0]:.1f} (the cores are shared: CPU "
             f"times are the less disturbed measure). dem_static runs on 1 thread; times are medians of "
             f"{result['repeats']} repeats for the preconditioned default, single runs otherwise. Steps: Newton "
             f"iterations (preconditioned), fixed-point iterations (modified Newton), explicit time steps (the "
             f"others), summed over the load levels; a capped run says 'no' and gives its residual.", "",
             "| case | method | steps | Krylov | converged | residual | CPU [s] | wall [s] |",
             "|---|---|---:|---:|---|---:|---:|---:|"]
    for r in result["runs"]:
        if "error" in r:
            lines.append(f"| {r['case']} | {r['method']} | error | | | | | |")
            continue
        kry = sum(l.get("krylov_iterations", 0) for l in r["levels"])
        res = max(l["residual"] for l in r["levels"])
        lines.append(f"| {r['case']} | {r['method']} | {r['steps']} | {kry if kry else ''} | "
                     f"{'yes' if r['converged'] else 'no (cap ' + str(r['cap']) + ')'} | {res:.2e} | "
                     f"{r['cpu_s_median']:.3g} | {r['wall_s_median']:.3g} |")
    lines += ["", "End to end (`memdem dem` with the default solver against `memdem fem`, same model file, "
              "interleaved, wall time of the process, median):", "",
              "| case | memdem dem [s] | memdem fem [s] | DEM / FEM |", "|---|---:|---:|---:|"]
    for e in result["end_to_end"]:
        lines.append(f"| {e['case']} | {e['dem_median_s']:.3f} | {e['fem_median_s']:.3f} | "
                     f"{e['dem_median_s'] / e['fem_median_s']:.2f} |")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    sys.exit(main())
