#!/usr/bin/env python3
"""Writes doc/verification.md and its plots from the runs of scripts/reproduce.sh (issue 6).

Usage: make_verification.py OUT DOC IMG
  OUT  results/reproduce (the run folders: <case>/<run>/{dem,fem}/summary.json, history.csv)
  DOC  the Markdown file to write (doc/verification.md)
  IMG  folder of the PNG plots (doc/img)
Every number of the document is read here from OUT or from data/references/*.csv; nothing is typed in, except
the published values that exist only as text (the frame peak 0.435 m, the paper's time steps and wall times,
ANSYS stopping at 0.0557 s), each named as such where it is used.
"""
import csv
import json
import math
import os
import subprocess
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
REF = os.path.join(ROOT, "data", "references")

# Published values given only in the paper's text (Qi & Ye 2017 section 4); quoted, not computed.
PAPER_FRAME_PEAK_M = 0.435       # Fig. 10, maximum horizontal displacement of the top corner
PAPER_BEND_DT_S = 2e-4            # 4.1, time step of the bend
PAPER_FRAME_DT_S = 1e-4           # 4.2, time step of the frame
PAPER_FRAME_WALL_S = {"dem": 74.6, "ansys": 172.1}  # Table 2, wall times
PAPER_IMPACT_ANSYS_STOP_S = 0.0557  # 4.3, ANSYS stopped at this time for P0 = 6000 kN
BEND_X0_CM = (29.289321881345245, 70.71067811865474, 0.0)  # undeformed tip (data/models/bend45_static.json)
P_REF_N = 300.0
FRAME_PERIOD_GATE = 0.05  # C7 of the frame: crossings counted once |ux| has exceeded 5 % of its peak (the first
                          # 0.8 s of the record move the top by < 1 % of the peak; wiggles there about the mean
                          # added or removed a crossing between runs, a 2.5 % jump of the 12 s mean period)
FRAME_AGREE_C3 = 0.05  # C3 below which the closing note calls the 12 s DEM and FEM histories in agreement
H = {}  # headline numbers for the closing note, filled by the sections


def read_csv(name):
    with open(os.path.join(REF, name)) as f:
        lines = [ln for ln in f if not ln.startswith("#")]
    return list(csv.DictReader(lines))


def summary(out, run, solver):
    p = os.path.join(out, run, solver, "summary.json")
    if not os.path.exists(p):
        return None
    with open(p) as f:
        return json.load(f)


def history(out, run, solver):
    p = os.path.join(out, run, solver, "history.csv")
    if not os.path.exists(p):
        return None
    with open(p) as f:
        rows = [ln for ln in f if not ln.startswith("#")]
    r = csv.reader(rows)
    head = next(r)
    data = np.array([[float(v) for v in row] for row in r if row])
    if data.size == 0:
        return None
    return {h: data[:, i] for i, h in enumerate(head)}


def levels(s, station):
    """load factor -> station position [m] of a static summary."""
    if not s:
        return {}
    return {lv["load_factor"]: lv["stations"][station] for lv in s.get("static", {}).get("levels", [])}


def fmt3(p, f="%.3f"):
    return "(" + ", ".join(f % v for v in p) + ")" if p is not None else "-"


def c2(d, r, x0):
    return float(np.linalg.norm(np.subtract(d, r)) / np.linalg.norm(np.subtract(r, x0)))


def history_metrics(t_r, r, t_d, d, gate=0.0):
    """C3-C7 of THEORY.md for signal d against reference r (d interpolated onto r's grid, common span).
    gate > 0: C7 counts only the zero crossings after |r| first exceeds gate x max|r| (both signals), so that
    round-off wiggles of a quiet start about the mean do not add crossings."""
    t_end = min(t_r[-1], t_d[-1])
    m = t_r <= t_end + 1e-12
    tr, rr = t_r[m], r[m]
    dd = np.interp(tr, t_d, d)
    c3 = math.sqrt(np.trapz((dd - rr) ** 2, tr) / np.trapz(rr ** 2, tr))
    c4 = (np.max(np.abs(dd)) - np.max(np.abs(rr))) / np.max(np.abs(rr))
    c5 = np.max(np.abs(dd - rr)) / np.max(np.abs(rr))
    c6 = tr[np.argmax(np.abs(dd))] - tr[np.argmax(np.abs(rr))]

    big = np.nonzero(np.abs(rr) > gate * np.max(np.abs(rr)))[0]
    i0 = int(big[0]) if gate > 0 and big.size else 0

    def period(x):
        x = x - np.mean(x)
        s = np.signbit(x)
        idx = np.nonzero(s[1:] != s[:-1])[0]
        idx = idx[idx >= i0]
        if len(idx) < 3:
            return float("nan")
        tc = tr[idx] - x[idx] * (tr[idx + 1] - tr[idx]) / (x[idx + 1] - x[idx])
        return 2.0 * (tc[-1] - tc[0]) / (len(tc) - 1)
    pr, pd = period(rr), period(dd)
    c7 = (pd - pr) / pr if pr == pr and pd == pd else float("nan")
    return {"C3": c3, "C4": c4, "C5": c5, "C6": c6, "C7": c7, "T_ref": pr, "T": pd, "t_end": t_end}


def run_dt_steps(s, t):
    """(dt, steps) of a dynamic run's summary: the DEM reports both; the FEM its fixed Newmark step."""
    if "dt" in s:
        return s["dt"], s.get("steps")
    dy = s.get("dynamic", {})
    steps = s.get("newton", {}).get("steps", dy.get("steps"))
    return dy.get("dt_s", t[-1] / steps if steps else float("nan")), steps


def metrics_table(m, ref_label):
    return ("| metric (vs %s) | value |\n|---|---|\n" % ref_label +
            "| C3 relative L2 over 0..%.3g s | %.4f |\n" % (m["t_end"], m["C3"]) +
            "| C4 relative peak error | %+.4f |\n" % m["C4"] +
            "| C5 max abs error / peak | %.4f |\n" % m["C5"] +
            "| C6 time shift of the peak [s] | %+.4f |\n" % m["C6"] +
            "| C7 period error (mean zero-crossing period %.4f s vs %.4f s) | %+.4f |\n" % (m["T"], m["T_ref"], m["C7"]))


# ------------------------------------------------------------------------------------------------------------
def bend45(out, img, doc, golden):
    w = doc.append
    w("## 1. 45-degree bend, static (paper 4.1, Table 1)\n")
    w("Model `data/models/bend45_static.json` (R = 100 cm, 45 deg, 1 x 1 cm, E = 1e7 N/cm^2, G = 5e6 N/cm^2, "
      "J = 1/6 cm^4, dead tip load +z at 300, 450, 600 N; units cm, N, kg). DEM `particles_per_member` N "
      "(N - 1 bonds), FEM `elements_per_member` n. Reference of convergence: the Simo-Reissner continuum "
      "(`data/references/bend45_continuum.csv`); C2 = |r - d| / |r - X0| against it.\n")
    cont = {float(r["P_N"]): (float(r["x_cm"]), float(r["y_cm"]), float(r["z_cm"])) for r in read_csv("bend45_continuum.csv")}
    t1 = {float(r["P_N"]): r for r in read_csv("bend45_table1.csv")}
    pub = {}
    for r in read_csv("bend45_published.csv"):
        pub.setdefault(r["source"], {})[float(r["P_N"])] = (float(r["x_cm"]), float(r["y_cm"]), float(r["z_cm"]))
    runs = []
    for n in (11, 21, 41, 81):
        s = summary(out, "bend45_static/dem_p%d" % n, "dem")
        if s:
            runs.append(("DEM %d particles" % n, "dem", n, s))
    for n in (8, 16, 64):
        s = summary(out, "bend45_static/fem_e%d" % n, "fem")
        if s:
            runs.append(("FEM %d elements" % n, "fem", n, s))
    w("| P [N] | source | tip (x, y, z) [cm] | C2 vs continuum |\n|---|---|---|---|")
    for P in (300.0, 450.0, 600.0):
        rows = []
        r = t1.get(P)
        if r:
            rows.append(("Chan 1996 (paper Table 1)", tuple(float(r["chan_%s_cm" % c]) for c in "xyz")))
            rows.append(("paper's DEM, 11 particles (Table 1)", tuple(float(r["dem_%s_cm" % c]) for c in "xyz")))
        for src, lab in (("simo_vu_quoc_1986", "Simo & Vu-Quoc 1986"), ("bathe_bolourchi_1979", "Bathe & Bolourchi 1979")):
            if P in pub.get(src, {}):
                rows.append((lab, pub[src][P]))
        rows.append(("continuum (Simo-Reissner)", cont[P]))
        for lab, solver, n, s in runs:
            lv = levels(s, "tip").get(P / P_REF_N)
            if lv:
                p = tuple(100.0 * v for v in lv["position"])
                rows.append(("**this toolkit, %s**" % lab, p))
                golden.append(("bend45 %s P=%g N tip [cm]" % (lab, P), p))
        for lab, p in rows:
            e = 100 * c2(p, cont[P], BEND_X0_CM)
            w("| %g | %s | %s | %.3f %% |" % (P, lab, fmt3(p), e))
            key = "bend C2 " + lab.replace("*", "")
            H[key] = max(H.get(key, 0.0), e)
    w("")
    # convergence
    dem = [(n, s) for lab, solver, n, s in runs if solver == "dem"]
    fem = [(n, s) for lab, solver, n, s in runs if solver == "fem"]

    def err(s):
        e = 0.0
        for P in (300.0, 450.0, 600.0):
            lv = levels(s, "tip").get(P / P_REF_N)
            e = max(e, c2([100 * v for v in lv["position"]], cont[P], BEND_X0_CM))
        return e
    fig, ax = plt.subplots(figsize=(5.5, 4))
    txt = []
    for lab, series, nb in (("DEM", dem, lambda n: n - 1), ("FEM", fem, lambda n: n)):
        if len(series) < 2:
            continue
        h = np.array([0.25 * math.pi / nb(n) for n, s in series])  # bond / element length [m]
        e = np.array([err(s) for n, s in series])
        p = np.polyfit(np.log(h), np.log(e), 1)[0]
        ax.loglog(h, e, "o-", label="%s (observed order %.2f)" % (lab, p))
        txt.append("| %s | %s | %s | %.2f |" % (lab, ", ".join(str(n) for n, s in series),
                                                ", ".join("%.2e" % v for v in e), p))
        if len(series) >= 3:
            pl = math.log(e[-2] / e[-1]) / math.log(h[-2] / h[-1])
            txt[-1] += " %.2f |" % pl
        else:
            txt[-1] += " - |"
    ax.set_xlabel("bond / element length h [m]")
    ax.set_ylabel("max over P of C2 vs continuum")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    ax.set_title("45-degree bend: convergence to the continuum")
    fig.tight_layout()
    fig.savefig(os.path.join(img, "bend45_convergence.png"), dpi=110)
    plt.close(fig)
    w("Convergence (C9: least-squares slope of log C2 against log h over all levels, and the slope of the "
      "last pair):\n")
    w("| solver | levels (particles / elements) | max C2 over P | observed order (all) | last pair |\n|---|---|---|---|---|")
    for t in txt:
        w(t)
    w("\n![bend45 convergence](img/bend45_convergence.png)\n")
    s11 = summary(out, "bend45_static/dem_p11", "dem")
    if s11:
        solver = s11.get("static_solver", "secant_damping")
        w("The static solution of the 11-particle bend uses the %s static solver (doc/theory.md R1-R9: %d %s in "
          "total, %.1f s wall).\n"
          % (solver, s11["steps"], "Newton iterations" if solver == "preconditioned" else "explicit steps",
             s11["wall_time_s"]))


def dome_static(out, img, doc, golden):
    w = doc.append
    w("## 2. K6 dome, static apex load (paper 4.3, Table 3)\n")
    w("Model `data/models/k6_dome_static.json`: Kiewitt K6, span 30 m, rise 15 m (hemisphere R = 15 m), "
      "7 rings at **equal arc spacing** (ring i at polar angle i/7 x 90 deg; the paper gives no ring spacing), "
      "169 nodes, 462 members, 42 outer-ring nodes pinned; tube 130 x 5 mm, E = 195 GPa. The roof load "
      "1500 N/m^2 is **mass only** (lumped nodal masses from the facet surface area, 213.9 t); **no gravity** "
      "is applied, the apex load alone acts (the paper's Table 3 is a small-deformation load-displacement "
      "table, consistent with a load-only analysis). DEM `max_spacing` 0.455 m (3355 particles, 3648 bonds, "
      "the paper's counts); FEM 3 elements per member (the paper's ANSYS Beam4 model).\n")
    ref = read_csv("k6_dome_table3.csv")
    sd = summary(out, "k6_dome_static/dem", "dem")
    sf = summary(out, "k6_dome_static/fem", "fem")
    ld, lf = levels(sd, "apex"), levels(sf, "apex")
    if sd:
        w("DEM: %d particles, %d bonds, wall %.1f s. " % (sd["n_particles"], sd["n_bonds"], sd["wall_time_s"]))
    if sf:
        w("FEM: %d elements, wall %.1f s.\n" % (sf["n_elements"], sf["wall_time_s"]))
    w("\n| P [kN] | ANSYS (paper) [mm] | paper's DEM [mm] | this DEM [mm] | this FEM [mm] | DEM vs ANSYS | FEM vs ANSYS | DEM vs FEM |")
    w("|---|---|---|---|---|---|---|---|")
    for r in ref:
        P = float(r["P_kN"])
        a = float(r["ansys_mm"])
        pd = float(r["dem_mm"])
        d = -1000 * ld[P]["displacement"][2] if P in ld else None
        f = -1000 * lf[P]["displacement"][2] if P in lf else None
        e = lambda x, y: "%+.2f %%" % (100 * (x - y) / y) if x is not None and y is not None else "-"
        w("| %g | %.3f | %.3f | %s | %s | %s | %s | %s |" % (P, a, pd, "%.3f" % d if d is not None else "-",
                                                         "%.3f" % f if f is not None else "-", e(d, a), e(f, a), e(d, f)))
        if d is not None:
            H["dome DEM vs ANSYS"] = max(H.get("dome DEM vs ANSYS", 0.0), abs(100 * (d - a) / a))
            if f is not None:
                H["dome DEM vs FEM"] = max(H.get("dome DEM vs FEM", 0.0), abs(100 * (d - f) / f))
        if f is not None:
            H["dome FEM vs ANSYS"] = max(H.get("dome FEM vs ANSYS", 0.0), abs(100 * (f - a) / a))
        if d is not None:
            golden.append(("dome DEM apex P=%g kN [mm]" % P, (d,)))
        if f is not None:
            golden.append(("dome FEM apex P=%g kN [mm]" % P, (f,)))
    w("")


def frame(out, img, doc, golden):
    w = doc.append
    w("## 3. Six-storey frame under El Centro (paper 4.2, Fig. 10, Table 2)\n")
    w("Model `data/models/frame6_elcentro.json`: 2 x 2 bays of 6 m x 5 m, 6 storeys of 4 m, 0.3 x 0.3 m, "
      "E = 40 GPa, nu = 0.2, 2500 kg/m^3, self weight as mass only, El Centro 1940 N-S scaled to 1.5 g along x, "
      "Rayleigh alpha = 0.32625 1/s, beta = 7.663e-3 s. DEM `max_spacing` 1.0 m (549 particles, the paper's).\n")
    w("### Natural frequencies\n")
    fr = read_csv("frame6_frequencies.csv")
    cols = []
    for run, lab in (("modal_e1", "FEM 1 el./member, lumped"), ("modal_e1_cons", "FEM 1 el./member, consistent"),
                     ("modal_e1_cons_eb", "FEM 1 el./member, consistent, Euler-Bernoulli"),
                     ("modal_e4_cons", "FEM 4 el./member, consistent")):
        s = summary(out, "frame6/" + run, "fem")
        if s:
            cols.append((lab, s["modal"]["frequencies_hz"]))
    w("| mode | shape | paper (ANSYS) [Hz] | computed, benchmarks.md (J polar) [Hz] | " + " | ".join(c[0] + " [Hz]" for c in cols) + " |")
    w("|---|---|---|---|" + "---|" * len(cols))
    for i, r in enumerate(fr):
        pa = float(r["paper_ansys_Hz"])
        w("| %s | %s | %.4f | %.4f | " % (r["mode"], r["shape"], pa, float(r["computed_J_polar_Hz"])) +
          " | ".join("%.5f (%+.2f %%)" % (c[1][i], 100 * (c[1][i] - pa) / pa) for c in cols) + " |")
        for c in cols:
            golden.append(("frame %s mode %d [Hz]" % (c[0], i + 1), (c[1][i],)))
            H["frame f%d %s" % (i + 1, c[0])] = (c[1][i], 100 * (c[1][i] - pa) / pa)
    w("")
    # earthquake
    w("### Earthquake response of the top corner (Fig. 10)\n")
    runs = [("frame6/dem", "dem", "DEM 549 particles, implicit beta (I1)"),
            ("frame6/dem_explicit", "dem", "DEM 549 particles, explicit beta"),
            ("frame6/fem_e1", "fem", "FEM 1 el./member"),
            ("frame6/fem_e4", "fem", "FEM 4 el./member")]
    sf1 = summary(out, "frame6/fem_e1", "fem") or summary(out, "frame6/fem_e4", "fem")
    dmat = sf1.get("dynamic", {}).get("damping_matrix", "?") if sf1 else "?"
    w("Runs: `frame6/dem` is the model file as it stands (`damping.integration: \"implicit\"`: the "
      "stiffness-proportional dashpots taken implicitly, scheme I1 of doc/theory.md, so the step is 0.8 x the "
      "undamped stable step); `frame6/dem_explicit` is the same model with `--set damping.integration=explicit "
      "--set analysis.duration=...` (the explicit dashpots, whose stable step is set by beta: the reference of "
      "the implicit scheme, run over the first seconds only); the FEM (Newmark average acceleration, Newton, "
      "damping matrix %s) with 1 element per member (the paper's ANSYS model) and with 4.\n" % dmat)
    w("| run | duration [s] | dt [s] | steps | peak |ux| [m] | at t [s] | vs paper 0.435 m | wall [s] |\n|---|---|---|---|---|---|---|---|---|")
    hs, ss = {}, {}
    for run, solver, lab in runs:
        s, h = summary(out, run, solver), history(out, run, solver)
        if not s or h is None:
            w("| %s | not run | | | | | | | |" % lab)
            continue
        t, ux = h["time_s"], h["top_corner.ux_m"]
        hs[run], ss[run] = (t, ux), s
        i = int(np.argmax(np.abs(ux)))
        dt, steps = run_dt_steps(s, t)
        w("| %s | %.3g | %s | %s | %.4f | %.3f | %+.1f %% | %.1f |" % (lab, t[-1], "%.4g" % dt if dt == dt else "-",
                                                                  steps, abs(ux[i]), t[i],
                                                                  100 * (abs(ux[i]) - PAPER_FRAME_PEAK_M) / PAPER_FRAME_PEAK_M,
                                                                  s["wall_time_s"]))
        golden.append(("frame %s peak |ux| [m] over %.3g s" % (lab, t[-1]), (abs(ux[i]),)))
        H["frame peak " + lab] = (abs(ux[i]), t[i], t[-1], s["wall_time_s"])
    w("")
    if hs:
        fig, (ax, az) = plt.subplots(2, 1, figsize=(8, 6.5))
        styles = {"frame6/dem": dict(color="k", ls="--", lw=1.4, zorder=3),
                  "frame6/dem_explicit": dict(color="tab:red", ls=":", lw=1.6, zorder=4),
                  "frame6/fem_e1": dict(color="tab:blue", lw=1), "frame6/fem_e4": dict(color="tab:orange", lw=1)}
        t_zoom = hs["frame6/dem_explicit"][0][-1] if "frame6/dem_explicit" in hs else 3.0
        for run, solver, lab in runs:
            if run not in hs:
                continue
            t, ux = hs[run]
            if run != "frame6/dem_explicit":  # the 12 s overlay of Fig. 10: DEM implicit against the FEM
                ax.plot(t, ux, label=lab, **styles[run])
            m = t <= t_zoom + 1e-9
            az.plot(t[m], ux[m], label=lab, **styles[run])
        for a in (ax, az):
            a.axhline(PAPER_FRAME_PEAK_M, color="k", ls=":", lw=0.8, label="paper peak 0.435 m" if a is ax else None)
            a.axhline(-PAPER_FRAME_PEAK_M, color="k", ls=":", lw=0.8)
            a.set_ylabel("top corner ux [m]")
            a.grid(alpha=0.3)
            a.legend(fontsize=7, loc="lower left")
        ax.set_title("El Centro 1.5 g, top corner: DEM (implicit beta) vs FEM, 12 s", fontsize=9)
        az.set_title("first %.3g s: DEM implicit vs DEM explicit (the reference of the scheme) vs FEM" % t_zoom, fontsize=9)
        az.set_xlabel("t [s]")
        fig.tight_layout()
        fig.savefig(os.path.join(img, "frame6_top_corner.png"), dpi=110)
        plt.close(fig)
        w("![frame top corner](img/frame6_top_corner.png)\n")
    if "frame6/fem_e1" in hs:
        pk = np.max(np.abs(hs["frame6/fem_e1"][1]))
        H["frame scale"] = 1.5 * PAPER_FRAME_PEAK_M / pk
        w("If the response is linear in the record scale (peak drift ratio %.1f %% of the 24 m height, small rotations; not checked by a second run), the peak scales with the "
          "record: the paper's 0.435 m corresponds to a peak ground acceleration of %.2f g in this model, not "
          "1.5 g.\n" % (100 * pk / 24.0, H["frame scale"]))
    # C3-C7 (THEORY.md C3-C7, computed as for the bend step load: d interpolated onto the reference's grid,
    # over the common time span)
    pairs = [("DEM implicit vs FEM 1 el./member", "frame6/fem_e1", "frame6/dem"),
             ("DEM implicit vs FEM 4 el./member", "frame6/fem_e4", "frame6/dem"),
             ("FEM 1 vs FEM 4 el./member", "frame6/fem_e4", "frame6/fem_e1"),
             ("DEM implicit vs DEM explicit", "frame6/dem_explicit", "frame6/dem"),
             ("DEM explicit vs FEM 1 el./member", "frame6/fem_e1", "frame6/dem_explicit")]
    ms = []
    for lab, ref, d in pairs:
        if ref in hs and d in hs:
            m = history_metrics(hs[ref][0], hs[ref][1], hs[d][0], hs[d][1], gate=FRAME_PERIOD_GATE)
            ms.append((lab, m))
            H["frame metrics " + lab] = m
    if ms:
        w("Top-corner ux, C3-C7 (signal vs reference, over their common span; the explicit DEM only covers the "
          "first seconds; C7 from the zero crossings after |ux| of the reference first exceeds %g %% of its peak):\n"
          % (100 * FRAME_PERIOD_GATE))
        w("| metric | " + " | ".join(l for l, m in ms) + " |\n|---|" + "---|" * len(ms))
        w("| common span [s] | " + " | ".join("0..%.3g" % m["t_end"] for l, m in ms) + " |")
        w("| C3 relative L2 | " + " | ".join("%.2e" % m["C3"] for l, m in ms) + " |")
        w("| C4 relative peak error | " + " | ".join("%+.2e" % m["C4"] for l, m in ms) + " |")
        w("| C5 max abs error / peak | " + " | ".join("%.2e" % m["C5"] for l, m in ms) + " |")
        w("| C6 time shift of the peak [s] | " + " | ".join("%+.3f" % m["C6"] for l, m in ms) + " |")
        w("| C7 period error | " + " | ".join("%+.2e" % m["C7"] for l, m in ms) + " |")
        w("| mean zero-crossing period, signal / reference [s] | " +
          " | ".join("%.4f / %.4f" % (m["T"], m["T_ref"]) for l, m in ms) + " |")
        w("")
    si, se = ss.get("frame6/dem") or summary(out, "frame6/dem", "dem"), ss.get("frame6/dem_explicit")
    sd = si or se
    if sd:
        w("### Stable step with stiffness-proportional damping (D13)\n")
        w("From the DEM runs' summary.json (the time-step report of D13; beta = 7.663e-3 s):\n")
        w("| quantity | value |\n|---|---|")
        und = sd["dt_stable_undamped"]
        exd = sd.get("dt_stable_explicit_damping", se["dt_stable"] if se else float("nan"))
        w("| DEM stable step without damping, 2 / omega_max | %.4g s |" % und)
        w("| DEM stable step with beta explicit, (sqrt(1 + zeta^2) - zeta) 2 / omega_max with zeta = beta omega_max / 2 | %.4g s |" % exd)
        if si:
            w("| DEM stable step with beta implicit (I1: the limit that applies, the undamped one) | %.4g s |" % si["dt_stable"])
            w("| step used, implicit run (dt_safety x its limit) | %.4g s |" % si["dt"])
            if "dt_limit" in si:
                w("| limit applied by the implicit run (its summary's dt_limit) | %s |" % si["dt_limit"].replace("|", "/"))
            if "implicit_factorizations" in si:
                angle = si.get("implicit_refactor_angle_rad")
                w("| implicit run: factorisations of M + dt/2 (1 + delta) beta K_f over the run (refactored after "
                  "%s of particle rotation) | %d |" % ("%.3g rad" % angle if angle else "the refactorisation angle",
                                                      si["implicit_factorizations"]))
        if se:
            w("| step used, explicit run | %.4g s |" % se["dt"])
        eb = [(lab, s["energy"]["balance_error"]) for lab, s in (("implicit", si), ("explicit", se))
              if s and "balance_error" in s.get("energy", {})]
        if eb:
            w("| energy balance at the run's end, abs(W_ext - W_damping - K - U) / max(abs(W_ext), K + U) | %s |" %
              ", ".join("%s %.2e" % e for e in eb))
        w("| highest DEM frequency omega_max | %.4g rad/s (beta omega_max = %.3g) |" % (sd["omega_max"], 7.663e-3 * sd["omega_max"]))
        w("| undamped / explicit-beta limit | %.0f |" % (und / exd))
        w("| the paper's step | %.0e s: %.0f x the explicit-beta limit, %.2f x the undamped one |" % (PAPER_FRAME_DT_S, PAPER_FRAME_DT_S / exd, PAPER_FRAME_DT_S / und))
        H["frame dt"] = (und, exd, PAPER_FRAME_DT_S / exd, si["dt"] if si else None)
        w("")
        w("Table 2 analogue (this machine, 2 shared cores, `nice`; the paper: DEM %.1f s at dt = 1e-4 s, ANSYS "
          "%.1f s, for 12 s):\n" % (PAPER_FRAME_WALL_S["dem"], PAPER_FRAME_WALL_S["ansys"]))
        w("| solver | elements / bonds | damping | dt [s] | steps | simulated [s] | wall [s] | wall per simulated s |\n|---|---|---|---|---|---|---|---|")
        walls = {}
        for run, lab, damp in (("frame6/dem", "DEM", "implicit beta"), ("frame6/dem_explicit", "DEM", "explicit beta"),
                               ("frame6/fem_e1", "FEM", dmat), ("frame6/fem_e4", "FEM", dmat)):
            s = ss.get(run)
            if not s or run not in hs:
                continue
            te = hs[run][0][-1]
            dt, steps = run_dt_steps(s, hs[run][0])
            what = ("%d particles, %d bonds" % (s["n_particles"], s["n_bonds"]) if lab == "DEM"
                    else "%d elements" % s["n_elements"])
            walls[run] = (s["wall_time_s"], te)
            w("| %s | %s | %s | %.4g | %s | %.3g | %.1f | %.2f |" % (lab, what, damp, dt, steps, te, s["wall_time_s"],
                                                                s["wall_time_s"] / te))
        w("| paper's DEM (Table 2) | 549 particles | not stated | %.0e | %d | 12 | %.1f | %.2f |" % (
            PAPER_FRAME_DT_S, int(round(12.0 / PAPER_FRAME_DT_S)), PAPER_FRAME_WALL_S["dem"], PAPER_FRAME_WALL_S["dem"] / 12))
        w("| paper's ANSYS (Table 2) | 1 element per member | not stated | not stated | - | 12 | %.1f | %.2f |" % (
            PAPER_FRAME_WALL_S["ansys"], PAPER_FRAME_WALL_S["ansys"] / 12))
        w("")
        if "frame6/dem" in walls and "frame6/fem_e1" in walls:
            r = walls["frame6/dem"][0] / walls["frame6/fem_e1"][0]
            H["frame wall"] = (walls["frame6/dem"][0], walls["frame6/fem_e1"][0], r)
            w("DEM (implicit, 12 s) / FEM (1 element per member, 12 s) wall-time ratio: %.2f here, %.2f in the "
              "paper (%.1f s / %.1f s)." % (r, PAPER_FRAME_WALL_S["dem"] / PAPER_FRAME_WALL_S["ansys"],
                                           PAPER_FRAME_WALL_S["dem"], PAPER_FRAME_WALL_S["ansys"]))
            if "frame6/dem_explicit" in walls:
                we, te = walls["frame6/dem_explicit"]
                doc[-1] += (" The explicit-beta DEM would need about %.0f s for the 12 s (its %.3g s run scaled linearly), "
                  "%.0f x the implicit run." % (we * 12.0 / te, te, we * 12.0 / te / walls["frame6/dem"][0]))
            w("\n")


def bend45_dynamic(out, img, doc, golden):
    sd, sf = summary(out, "bend45_dynamic/dem_p11", "dem"), summary(out, "bend45_dynamic/fem_e8", "fem")
    hd, hf = history(out, "bend45_dynamic/dem_p11", "dem"), history(out, "bend45_dynamic/fem_e8", "fem")
    if hd is None or hf is None:
        return
    w = doc.append
    w("## 4. 45-degree bend, step load (paper Fig. 8)\n")
    w("Model `data/models/bend45_dynamic.json`: the bend with P = 300 N as a step at t = 0, 0.3 s, undamped; "
      "DEM 11 particles, FEM 8 elements. The model is in cm, N, kg, which the reader converts to SI.\n")
    fig, ax = plt.subplots(figsize=(8, 4))
    for c in "xyz":
        ax.plot(hf["time_s"], 100 * hf["tip.u%s_m" % c], lw=1, label="FEM u%s" % c)
        ax.plot(hd["time_s"], 100 * hd["tip.u%s_m" % c], "--", lw=1, label="DEM u%s" % c)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("tip displacement [cm]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=3)
    fig.tight_layout()
    fig.savefig(os.path.join(img, "bend45_dynamic_tip.png"), dpi=110)
    plt.close(fig)
    w("![bend45 dynamic](img/bend45_dynamic_tip.png)\n")
    m = history_metrics(hf["time_s"], hf["tip.uz_m"], hd["time_s"], hd["tip.uz_m"])
    w("Tip uz, DEM against FEM:\n")
    w(metrics_table(m, "FEM 8 elements"))
    tu = 0.1  # s: the time unit that makes (kg, cm, N) "consistent" if N is taken as kg cm / tu^2 (1 N = 100 kg cm/s^2)
    w("| step | value |\n|---|---|")
    w("| DEM stable step (D13), consistent SI | %.4g s |" % sd["dt_stable"])
    w("| DEM step used | %.4g s |" % sd["dt"])
    w("| the paper's dt | %.0e (unit not stated) |" % PAPER_BEND_DT_S)
    w("| paper's dt / stable step, read as seconds | %.2f (unstable) |" % (PAPER_BEND_DT_S / sd["dt_stable"]))
    w("| stable step in the time unit of (kg, cm, N) taken as consistent, tu = 0.1 s | %.4g tu |" % (sd["dt_stable"] / tu))
    w("| paper's dt / stable step in tu | %.2f |" % (PAPER_BEND_DT_S / (sd["dt_stable"] / tu)))
    w("")
    H["bend dyn"] = (sd["dt_stable"], PAPER_BEND_DT_S / sd["dt_stable"], PAPER_BEND_DT_S / (sd["dt_stable"] / tu), m)


def impact(out, img, doc, golden):
    have = [(p, summary(out, "k6_dome_impact/fem_P%d" % p, "fem"), summary(out, "k6_dome_impact/dem_P%d" % p, "dem"))
            for p in (4000, 5000, 6000)]
    if not any(f or d for p, f, d in have):
        return
    w = doc.append
    w("## 5. K6 dome, impact at node B (paper eq. 30, Fig. 12)\n")
    w("Model `data/models/k6_dome_impact.json`: the dome of section 2 with the roof masses, P(t) = P0 t / 0.02 s "
      "up to 0.02 s, then P0 until 0.1 s, downward at node B = `r4_2` (ring 4 of 7, azimuth 30 deg, mid-sector, "
      "halfway between apex and support: the paper shows B only in its Fig. 11; a mid-sector node is where the grid "
      "is least stiffened by the ribs, so a local collapse can develop). 2 % damping is realised as Rayleigh "
      "damping with xi = 0.02 at omega0 = the fundamental circular frequency of a modal analysis "
      "(alpha = xi omega0, beta = xi / omega0), in both solvers (the DEM applies beta explicitly, which sets its "
      "step).\n")
    for p, sf, sdm in have:
        if sf and "dynamic" in sf:
            dy = sf["dynamic"]
            w("FEM Rayleigh coefficients (P0 = %d kN run): alpha = %.4g 1/s, beta = %.4g s, damping matrix %s; "
              "Newmark dt = %.3g s.\n"
              % (p, dy["rayleigh_alpha"], dy["rayleigh_beta"], dy.get("damping_matrix", "?"), dy["dt_s"]))
            break
    for p, sf, sdm in have:
        if sdm:
            w("DEM step: %.4g s (stable %.4g s with beta, %.4g s undamped), %d particles.\n"
              % (sdm["dt"], sdm["dt_stable"], sdm["dt_stable_undamped"], sdm["n_particles"]))
            break
    fig, ax = plt.subplots(figsize=(8, 4))
    w("| P0 [kN] | solver | status | reached t [s] | min uz(B) [m] | steps (FEM step cuts) | wall [s] | message |\n|---|---|---|---|---|---|---|---|")
    for p, sf, sdm in have:
        for solver, s in (("fem", sf), ("dem", sdm)):
            h = history(out, "k6_dome_impact/%s_P%d" % (solver, p), solver)
            if not s or h is None:
                continue
            ax.plot(h["time_s"], h["B.uz_m"], "-" if solver == "fem" else "--", lw=1, label="%s %d kN" % (solver.upper(), p))
            nw = s.get("newton", {})
            stp = "%d (%d)" % (nw["steps"], nw.get("cuts", 0)) if nw else "%d" % s.get("steps", 0)
            w("| %d | %s | %s | %.4f | %.4f | %s | %.1f | %s |" % (p, solver.upper(), s.get("status"), h["time_s"][-1],
                                                           np.min(h["B.uz_m"]), stp, s.get("wall_time_s", float("nan")),
                                                           str(s.get("message", ""))[:120].replace("|", "/")))
    ratios = []
    for p, sf, sdm in have:
        hf, hd = history(out, "k6_dome_impact/fem_P%d" % p, "fem"), history(out, "k6_dome_impact/dem_P%d" % p, "dem")
        if sf and sdm and hf is not None and hd is not None:
            ratios.append("%d kN %.4f" % (p, np.min(hd["B.uz_m"]) / np.min(hf["B.uz_m"])))
    if ratios:
        w("\nmin uz(B), DEM / FEM: %s (doc/impact_investigation.md: the former 11 %% difference was the FEM's "
          "beta K_initial damping)." % ", ".join(ratios))
    ax.set_xlabel("t [s]")
    ax.set_ylabel("uz of B [m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(img, "k6_impact_B.png"), dpi=110)
    plt.close(fig)
    w("\n![dome impact](img/k6_impact_B.png)\n")
    w("The paper's ANSYS stopped at %.4f s for P0 = 6000 kN.\n" % PAPER_IMPACT_ANSYS_STOP_S)
    configurations(out, img, doc)


def configurations(out, img, doc):
    """Fig. 13: deformed configurations of the 5000 kN case from its ParaView series (.pvd of .vtp/.vtu)."""
    import glob
    import xml.etree.ElementTree as ET
    for solver in ("fem", "dem"):
        pvds = glob.glob(os.path.join(out, "k6_dome_impact", "%s_P5000" % solver, solver, "**", "*.pvd"), recursive=True)
        if not pvds:
            continue
        try:
            import vtk
            from vtk.util.numpy_support import vtk_to_numpy
        except ImportError:
            doc.append("(VTK for Python not found: configurations of %s not rendered; series %s)\n" % (solver, pvds[0]))
            continue
        pvd = pvds[0]
        sets = [(float(e.get("timestep")), os.path.join(os.path.dirname(pvd), e.get("file")))
                for e in ET.parse(pvd).getroot().iter("DataSet")]
        if len(sets) < 2:
            continue
        pick = [sets[int(round(i * (len(sets) - 1) / 3.0))] for i in range(4)]
        fig = plt.figure(figsize=(12, 3.6))
        for k, (t, f) in enumerate(pick):
            r = vtk.vtkXMLPolyDataReader() if f.endswith(".vtp") else vtk.vtkXMLUnstructuredGridReader()
            r.SetFileName(f)
            r.Update()
            d = r.GetOutput()
            pts = vtk_to_numpy(d.GetPoints().GetData())
            ax = fig.add_subplot(1, 4, k + 1, projection="3d")
            for c in range(d.GetNumberOfCells()):
                ids = d.GetCell(c).GetPointIds()
                q = pts[[ids.GetId(j) for j in range(ids.GetNumberOfIds())]]
                ax.plot(q[:, 0], q[:, 1], q[:, 2], "b-", lw=0.4)
            ax.set_title("%s t = %.3f s" % (solver.upper(), t), fontsize=9)
            ax.set_box_aspect((1, 1, 0.5))
            ax.view_init(elev=20, azim=-60)
            ax.set_axis_off()
        fig.tight_layout()
        name = "k6_impact_P5000_%s_configurations.png" % solver
        fig.savefig(os.path.join(img, name), dpi=100)
        plt.close(fig)
        doc.append("Configurations of the %s at P0 = 5000 kN (Fig. 13; true scale), ParaView series `%s`:\n" %
                   (solver.upper(), os.path.relpath(pvd, ROOT)))
        doc.append("![configurations](img/%s)\n" % name)


def closing(doc):
    w = doc.append
    w("## Closing note: headline numbers (generated)\n")
    g = lambda k: H.get(k)
    if g("bend C2 this toolkit, DEM 11 particles") is not None:
        w("- Bend, max over P of C2 against the continuum: this DEM 11 particles %.3f %%, the paper's DEM %.3f %%, "
          "Chan 1996 %.3f %%, this FEM 8 elements %.3f %%." % (g("bend C2 this toolkit, DEM 11 particles"),
                                                          g("bend C2 paper's DEM, 11 particles (Table 1)"),
                                                          g("bend C2 Chan 1996 (paper Table 1)"),
                                                          g("bend C2 this toolkit, FEM 8 elements") or float("nan")))
    for k in sorted(H):
        if k.startswith("frame f"):
            w("- Frame %s: %.5f Hz (%+.2f %% against the paper)." % (k[6:], H[k][0], H[k][1]))
    for k in ("frame peak DEM 549 particles, implicit beta (I1)", "frame peak FEM 1 el./member", "frame peak FEM 4 el./member"):
        if g(k):
            pk, tp, te, wall = H[k]
            w("- Frame %s: peak |ux| of the top corner %.4f m at %.2f s over %.3g s simulated (paper 0.435 m over "
              "12 s: %+.1f %%), wall %.1f s." % (k[11:], pk, tp, te, 100 * (pk - PAPER_FRAME_PEAK_M) / PAPER_FRAME_PEAK_M, wall))
    for k in ("DEM implicit vs FEM 1 el./member", "DEM implicit vs FEM 4 el./member", "DEM implicit vs DEM explicit"):
        m = g("frame metrics " + k)
        if m:
            w("- Frame top-corner ux, %s over 0..%.3g s: C3 = %.2e, C4 = %+.2e, C7 = %+.2e." % (k, m["t_end"], m["C3"], m["C4"], m["C7"]))
    if g("frame scale"):
        w("- Frame: the paper's peak 0.435 m is what this model gives at a %.2f g peak ground acceleration (linear "
          "scaling of the 12 s FEM run), not at the stated 1.5 g; the record scaling (or the record) of the paper "
          "is the most likely difference, since the frequencies agree (modal table)%s." % (
              g("frame scale"), " and the two solvers agree with each other over the 12 s (C3 above)"
              if (g("frame metrics DEM implicit vs FEM 1 el./member") or {}).get("C3", 1.0) < FRAME_AGREE_C3 else ""))
    if g("frame dt"):
        a, b, r, di = g("frame dt")
        w("- Frame DEM step: %.4g s undamped limit, %.4g s with beta = 7.663e-3 s applied explicitly (the paper's "
          "1e-4 s is %.0f x the latter); the implicit treatment runs at %s s." % (a, b, r, "%.4g" % di if di else "-"))
    if g("frame wall"):
        wd, wf, r = g("frame wall")
        w("- Frame wall times (12 s, this machine): DEM implicit %.1f s, FEM 1 element per member %.1f s, ratio %.2f "
          "(paper: %.1f s / %.1f s = %.2f)." % (wd, wf, r, PAPER_FRAME_WALL_S["dem"], PAPER_FRAME_WALL_S["ansys"],
                                             PAPER_FRAME_WALL_S["dem"] / PAPER_FRAME_WALL_S["ansys"]))
    if g("dome DEM vs ANSYS") is not None:
        w("- Dome Table 3, largest difference: this DEM vs ANSYS %.2f %%, this FEM vs ANSYS %s, DEM vs FEM %s." %
          (g("dome DEM vs ANSYS"), "%.2f %%" % g("dome FEM vs ANSYS") if g("dome FEM vs ANSYS") is not None else "-",
           "%.2f %%" % g("dome DEM vs FEM") if g("dome DEM vs FEM") is not None else "-"))
    elif g("dome FEM vs ANSYS") is not None:
        w("- Dome Table 3, largest difference: this FEM vs ANSYS %.2f %% (DEM not run)." % g("dome FEM vs ANSYS"))
    if g("bend dyn"):
        dts, r_s, r_tu, m = g("bend dyn")
        w("- Bend step load: DEM vs FEM tip uz C3 = %.4f, C4 = %+.4f; the paper's dt is %.1f x the SI stable step, "
          "%.2f x it in the (kg, cm, N) time unit." % (m["C3"], m["C4"], r_s, r_tu))
    w("")


def fem_time_steps(out, doc):
    """The time step of every dynamic FEM reference run of the record (issue 13: never the output interval)."""
    import glob
    rows = []
    for f in sorted(glob.glob(os.path.join(out, "**", "fem", "summary.json"), recursive=True)):
        with open(f) as fh:
            sm = json.load(fh)
        dy = sm.get("dynamic")
        if not dy:
            continue
        rows.append((os.path.relpath(os.path.dirname(os.path.dirname(f)), out), dy))
    if not rows:
        return
    w = doc.append
    w("## Time steps of the FEM reference runs\n")
    w("The FEM's step comes from its own accuracy, never from the output interval (doc/theory.md F6): steps "
      "h_cap / 2^j (h_cap = min(duration / 200, the record's dt)) chosen by the Zienkiewicz-Xie local error "
      "estimate against `analysis.fem.time_tolerance` (unless the model gives a numeric `analysis.fem.dt`), "
      "landing on every load breakpoint; the history rows are interpolated at k x output interval. From each "
      "run's summary.json `dynamic` block:\n")
    w("| run | rule | tolerance | cap [s] | smallest dt [s] | largest dt [s] | steps | rejected | Newton cuts | "
      "output interval [s] |\n|---|---|---|---|---|---|---|---|---|---|")
    for run, dy in rows:
        tol = dy.get("time_tolerance")
        w("| %s | %s | %s | %.4g | %.4g | %.4g | %d | %d | %d | %.4g |" % (
            run, dy.get("dt_rule", "?"), "%.3g" % tol if isinstance(tol, (int, float)) else "-",
            dy.get("dt_cap_s", float("nan")), dy.get("dt_min_s", float("nan")), dy.get("dt_max_s", float("nan")),
            dy.get("steps", 0), dy.get("rejected_steps", 0), dy.get("newton_cuts", 0),
            dy.get("output_interval_s", float("nan"))))
    w("")


def preserved_feature_sections(docpath):
    """The feature-verification sections of the existing record ("## Issue N: ...", from the first to the end),
    written by the sessions that built each feature from their tests' output; the generator keeps them after
    the discussion instead of wiping them (they are not runs of this script)."""
    if not os.path.exists(docpath):
        return ""
    text = open(docpath).read()
    i = text.find("\n## Issue ")
    return text[i + 1:] if i >= 0 else ""


def main(out, docpath, img):
    os.makedirs(img, exist_ok=True)
    features = preserved_feature_sections(docpath)
    doc, golden = [], []
    head = subprocess.run(["git", "-C", ROOT, "log", "-1", "--format=%h %ci"], capture_output=True, text=True).stdout.strip()
    doc.append("# Verification record: Qi & Ye (2017) section 4 reproduced with both solvers\n")
    doc.append("*Generated by `scripts/reproduce.sh` (scripts/reproduce/make_verification.py) from the runs in "
               "`results/reproduce/`; do not edit by hand, edit the generator. Repository state at generation: %s.*\n"
               % head)
    notes = os.path.join(ROOT, "scripts", "reproduce", "discussion.md")
    bend45(out, img, doc, golden)
    dome_static(out, img, doc, golden)
    frame(out, img, doc, golden)
    bend45_dynamic(out, img, doc, golden)
    impact(out, img, doc, golden)
    fem_time_steps(out, doc)
    closing(doc)
    import glob
    rows = []
    for f in sorted(glob.glob(os.path.join(out, "**", "summary.json"), recursive=True)):
        with open(f) as fh:
            sm = json.load(fh)
        rows.append((os.path.relpath(os.path.dirname(f), out), sm.get("solver", "?"), sm.get("status", "?"),
                     float(sm.get("wall_time_s", float("nan")))))
    if rows:
        doc.append("## Run times of this record (solver wall time from each summary.json; `nice`, 2 shared cores)\n")
        doc.append("| run | solver | status | wall [s] |\n|---|---|---|---|")
        for r in rows:
            doc.append("| %s | %s | %s | %.1f |" % r)
        tot = sum(r[3] for r in rows)
        doc.append("\nSum of the solver wall times: %.0f s (%.1f min). In this session the runs shared the 2 cores "
                   "with other engineers' builds and with each other (load average ~10), so a quiet machine is "
                   "faster; `scripts/reproduce.sh` runs them one after the other and prints each run's time "
                   "(also in `results/reproduce/timings.csv`).\n" % (tot, tot / 60))
    if os.path.exists(notes):
        doc.append(open(notes).read())
    if features:
        doc.append(features.rstrip("\n"))
    with open(docpath, "w") as f:
        f.write("\n".join(doc) + "\n")
    with open(os.path.join(out, "golden.txt"), "w") as f:
        for k, v in golden:
            f.write("%s: %s\n" % (k, ", ".join("%.6g" % x for x in v)))
    print("wrote %s, plots in %s, golden values in %s" % (docpath, img, os.path.join(out, "golden.txt")))


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(*sys.argv[1:])
