#!/usr/bin/env python3
"""Re-run of the independent red team's bad-input table and faults against a `memdem` binary.

Source of the cases: ../shared/reports/redteam-2026-12-17.md (Part 2: 254 bad inputs, Part 3: faults), as
asked by issue 13 ("the red-team table re-run by a script in tests/ shows no crash, no hang, no wrong exit
status"). Every case is data in CASES below: how its input is made from a base model, the commands to run,
the exit status each must have once issue 13 is fixed, an optional message pattern and a time limit.
The report's own observations at 475f249 are kept beside each case (`report=`) so that a run on the starting
commit can be checked against the report.

Classes of a run (worst first):
  CRASH        killed by a signal that was not our time limit (SIGSEGV, SIGABRT, the OOM killer, ...)
  HANG         still running at the time limit, and the case does not expect that
  WRONG EXIT   exit status != the expected one
  WRONG OUTPUT (faults only) the files left behind are not what the issue asks for
  MESSAGE      right status, but the output does not match the message pattern (or matches a forbidden one)
  SLOW         right status, but later than the case's `prompt` bound (cases the issue wants answered promptly)
  SKIPPED      could not be run here (e.g. no tmpfs mount without root)
  ERROR        the harness could not build the case
  OK
Exit status of this script: 1 if any CRASH, HANG, WRONG EXIT, WRONG OUTPUT or SLOW (and MESSAGE with
--strict-messages), else 0; 2 for bad use of the script itself.

Standard library only. See tests/redteam/README.md.
"""

import argparse
import concurrent.futures
import copy
import csv
import io
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
SOURCE_DIR = HERE.parent.parent
ADDRESS_SPACE_LIMIT = 8589934592  # 8 GiB, as the red team used (prlimit --as) for the memory-heavy cases

CLASS_ORDER = ["CRASH", "HANG", "WRONG EXIT", "WRONG OUTPUT", "ERROR", "MESSAGE", "SLOW", "SKIPPED", "OK"]
FAILING = {"CRASH", "HANG", "WRONG EXIT", "WRONG OUTPUT", "ERROR", "SLOW"}

# Patterns shared by many cases.
PROGRESS = r"(?i)\bETA\b|\bstep \d+|progress|\d+(\.\d+)?\s*%"  # a line telling the run is alive
MEMORY = r"(?i)memory|bytes|\d\s*[KMGT]i?B\b"                   # a size estimate and/or a limit
LONG_NUMBER = r"\d{20,}"                                         # issue 13: numbers with 6 significant digits
LOCKED = r"(?i)lock|in use|another|already|busy|running"         # a second writer refused


# --------------------------------------------------------------------------------------------------------------
# JSON path helpers for the mutations: "materials[0].E", "analysis.dem.static_max_steps", "nodes[1].xyz[0]"

def split_path(path):
    keys = []
    for part in path.split("."):
        m = re.fullmatch(r"([^\[\]]*)((?:\[\d+\])*)", part)
        if not m:
            raise ValueError("bad path " + path)
        if m.group(1):
            keys.append(m.group(1))
        keys.extend(int(i) for i in re.findall(r"\[(\d+)\]", m.group(2)))
    return keys


def _parent(doc, path, create):
    keys = split_path(path)
    node = doc
    for k in keys[:-1]:
        if isinstance(k, str) and k not in node:
            if not create:
                raise KeyError(path)
            node[k] = {}
        node = node[k]
    return node, keys[-1]


def S(path, value):
    """Set a value (creating missing objects on the way)."""
    def op(doc):
        node, k = _parent(doc, path, True)
        node[k] = copy.deepcopy(value)
    return op


def D(path):
    """Delete a key or an array element."""
    def op(doc):
        node, k = _parent(doc, path, False)
        del node[k]
    return op


def A(path, item):
    """Append to an array (created if missing)."""
    def op(doc):
        node, k = _parent(doc, path, True)
        node.setdefault(k, []).append(copy.deepcopy(item))
    return op


# --------------------------------------------------------------------------------------------------------------
# Case definitions

class Run:
    """One command of a case. `cmd` is validate, dem, fem, modal, compare, generate, converge or `argv` (then
    `argv` is the argument list after the program; {out} is this run's output folder, {case} the case file).
    `expect` is the exit status after issue 13; `msg` must be found, `msg_not` must not be found in the output
    (only checked when the status is right); `progress`: the run may still be going at the time limit if a
    progress line was printed (a long run by nature); `prompt`: seconds after which a right answer is SLOW."""

    def __init__(self, cmd, expect, file=None, argv=None, msg=None, msg_not=None, timeout=None, prlimit=False,
                 progress=None, prompt=None, why=None, sets=None, label=None):
        self.cmd, self.expect, self.file, self.argv = cmd, expect, file, argv
        self.msg, self.msg_not, self.timeout, self.prlimit = msg, msg_not, timeout, prlimit
        self.progress, self.prompt, self.why, self.sets = progress, prompt, why, sets or []
        self.label = label or cmd


class Case:
    def __init__(self, cid, what, make, runs, report, quick=False, why=None, long=False, extra=False):
        self.id, self.what, self.make, self.runs = cid, what, make, runs
        self.report = report          # the report's exit statuses at 475f249: {label: "2" | "TIMEOUT" | "139"}
        self.quick, self.why, self.long, self.extra = quick, why, long, extra


def parse_report(text):
    """'validate=0 / dem=TIMEOUT' -> {'validate': '0', 'dem': 'TIMEOUT'}"""
    out = {}
    for part in text.split("/"):
        if "=" in part:
            k, v = part.strip().split("=", 1)
            out[k.strip()] = v.strip()
    return out


# Makers: functions (ctx, case) -> None that write the case's files into ctx.cases.

def model(base, *ops, name=None):
    def make(ctx, case):
        doc = copy.deepcopy(ctx.base[base])
        for op in ops:
            op(doc)
        ctx.write_json(name or case.id + ".json", doc)
    return make


def raw(fn, name=None):
    def make(ctx, case):
        ctx.write_bytes(name or case.id + ".json", fn(ctx))
    return make


def files(*makers):
    def make(ctx, case):
        for m in makers:
            m(ctx, case)
    return make


def text_file(name, content):
    def make(ctx, case):
        ctx.write_bytes(name, content if isinstance(content, bytes) else content.encode())
    return make


def nothing(ctx, case):
    pass


def runs(spec, **per_cmd):
    """'validate=2 dem=2' plus per-command keyword options, e.g. dem=dict(timeout=120)."""
    out = []
    for item in spec.split():
        cmd, status = item.split("=")
        out.append(Run(cmd, int(status), **per_cmd.get(cmd, {})))
    return out


def all_runs(spec, **options):
    """The same options for every command of the spec."""
    return [Run(r.cmd, r.expect, **options) for r in runs(spec)]


def cli(expect, *argv, **kw):
    return Run("argv", expect, argv=list(argv), **kw)


def gen(expect, *argv, **kw):
    """A `memdem generate` run; -o CASE.json is added unless the argv has its own -o."""
    argv = list(argv)
    kw.setdefault("label", "generate")
    add_o = kw.pop("add_o", True)
    if "-o" not in argv and add_o:
        argv += ["-o", "{case}"]
    return Run("argv", expect, argv=["generate"] + argv, **kw)


def cant_text_replace(old, new):
    def fn(ctx):
        t = ctx.cant_text
        assert old in t, old
        return t.replace(old, new, 1).encode()
    return fn


def add_lonely(doc):
    doc["nodes"].append({"id": "lonely", "xyz": [2.0, 0.0, 0.0]})


def add_floating_member(doc):
    doc["nodes"] += [{"id": "n2", "xyz": [0.0, 0.5, 0.0]}, {"id": "n3", "xyz": [1.0, 0.5, 0.0]}]
    doc["members"].append({"id": "m2", "material": "mat", "nodes": ["n2", "n3"], "section": "sec"})


def rename_node(old, new):
    def op(doc):
        def walk(x):
            if isinstance(x, dict):
                for k, v in list(x.items()):
                    if v == old and k in ("id", "node"):
                        x[k] = new
                    elif k == "nodes" and isinstance(v, list) and all(isinstance(n, str) for n in v):
                        x[k] = [new if n == old else n for n in v]
                    else:
                        walk(v)
            elif isinstance(x, list):
                for v in x:
                    walk(v)
        walk(doc)
    return op


def bend_through(sine):
    """The bend's arc given by a point off the chord midpoint, in the arc plane, such that the sine of the angle
    at the first end node between the chord and the through point is `sine` (the quantity memdem's collinearity
    test compares with 1e-9: the report's "1e-8 off" is accepted, "1e-9 off" rejected)."""
    def op(doc):
        m = doc["members"][0]
        del m["center"]
        a = doc["nodes"][0]["xyz"]
        b = doc["nodes"][1]["xyz"]
        mid = [(p + q) / 2 for p, q in zip(a, b)]
        dx, dy = b[0] - a[0], b[1] - a[1]
        n = (dx * dx + dy * dy) ** 0.5
        offset = sine * n / 2
        m["through"] = [mid[0] - dy / n * offset, mid[1] + dx / n * offset, mid[2]]
    return op


def study(*ops, name=None):
    def make(ctx, case):
        doc = copy.deepcopy(ctx.base["study"])
        for op in ops:
            op(doc)
        ctx.write_json(name or case.id + ".json", doc)
    return make


AT2_HEADER = "PEER NGA STRONG MOTION DATABASE RECORD\nREDTEAM TEST RECORD\nACCELERATION TIME SERIES IN UNITS OF G\n"
GM_VALUES = "0.0 0.05 -0.1 0.15 -0.1 0.05 -0.02 0.0\n"  # the 8-value record of the frame cases (in g)


def gm_case(*ops, files_=()):
    """An I case: the generated 1 x 1 x 1 frame with its record changed."""
    def make(ctx, case):
        for name, content in files_:
            ctx.write_bytes(name, content if isinstance(content, bytes) else content.encode())
        doc = copy.deepcopy(ctx.base["frame"])
        for op in ops:
            op(doc)
        ctx.write_json(case.id + ".json", doc)
    return make


def gm_file(name, content, fmt=None, drop_dt=False):
    ops = [S("ground_motion.file", name)]
    if fmt:
        ops.append(S("ground_motion.format", fmt))
    if drop_dt:
        ops.append(lambda d: d["ground_motion"].pop("dt", None))
    return gm_case(*ops, files_=[(name, content)])


def drop_scale(doc):
    doc["ground_motion"].pop("scale", None)
    doc["ground_motion"].pop("target_peak", None)


P_JSON = r"(?i)line \d+, column \d+"  # a JSON syntax message with its position

CASES = [
    # ---- A: the file itself -------------------------------------------------------------------------------
    Case("A01_truncated", "cantilever.json cut at half its length",
         raw(lambda c: c.cant_text[: len(c.cant_text) // 2].encode()),
         all_runs("validate=2 dem=2", msg=P_JSON), parse_report("validate=2 / dem=2"), quick=True),
    Case("A02_empty", "empty file", raw(lambda c: b""),
         all_runs("validate=2 dem=2", msg=P_JSON), parse_report("validate=2 / dem=2"), quick=True),
    Case("A03_binary", "1 KB of binary bytes (starts with NUL)", raw(lambda c: bytes(range(256)) * 4),
         runs("validate=2", validate=dict(msg_not=r"unexpected end of input",
                                          why="report UNCLEAR: NUL read as end of input; not in issue 13")),
         parse_report("validate=2")),
    Case("A04_toplevel_array", "top level [1,2,3]", raw(lambda c: b"[1,2,3]\n"),
         runs("validate=2", validate=dict(msg=r"must be an object")), parse_report("validate=2")),
    Case("A05_trailing_comma", "trailing comma in an object",
         raw(cant_text_replace('"name": "cantilever",', '"name": "cantilever",}')),
         runs("validate=2", validate=dict(msg=P_JSON)), parse_report("validate=2")),
    Case("A06_comment", "// comment line", raw(lambda c: ("// a comment\n" + c.cant_text).encode()),
         runs("validate=2", validate=dict(msg=P_JSON)), parse_report("validate=2")),
    Case("A07_bom", "UTF-8 BOM before the JSON", raw(lambda c: b"\xef\xbb\xbf" + c.cant_text.encode()),
         runs("validate=0"), parse_report("validate=0")),
    Case("A08_dup_key", 'duplicate key "E" (second value -5)',
         raw(cant_text_replace('"E":210000000000.0,', '"E":210000000000.0,"E":-5,')),
         all_runs("validate=2 dem=2", msg=r"materials\[0\]\.E"), parse_report("validate=2 / dem=2"), quick=True),
    Case("A09_nan_literal", '"E": NaN', raw(cant_text_replace('"E":210000000000.0', '"E":NaN')),
         runs("validate=2", validate=dict(msg=P_JSON)), parse_report("validate=2")),
    Case("A10_inf_literal", '"E": Infinity', raw(cant_text_replace('"E":210000000000.0', '"E":Infinity')),
         runs("validate=2", validate=dict(msg=P_JSON)), parse_report("validate=2")),
    Case("A11_1e400_E", '"E": 1e400', raw(cant_text_replace('"E":210000000000.0', '"E":1e400')),
         all_runs("validate=2 dem=2", msg=r"1e400"), parse_report("validate=2 / dem=2")),
    Case("A12_m1e400_xyz", "node coordinate -1e400", raw(cant_text_replace('[1.0,0.0,0.0]', '[-1e400,0.0,0.0]')),
         all_runs("validate=2 dem=2", msg=r"1e400"), parse_report("validate=2 / dem=2")),
    Case("A13_1em400_E", '"E": 1e-400 (underflows to 0)',
         raw(cant_text_replace('"E":210000000000.0', '"E":1e-400')),
         all_runs("validate=2 dem=2", msg=r"materials\[0\]\.E"), parse_report("validate=2 / dem=2")),
    Case("A14_E_string", '"E": "210e9"', model("cant", S("materials[0].E", "210e9")),
         runs("validate=2", validate=dict(msg=r"materials\[0\]\.E")), parse_report("validate=2")),
    Case("A15_huge_int", "particles_per_member = 99999999999999999999999",
         raw(cant_text_replace('"particles_per_member":21', '"particles_per_member":99999999999999999999999')),
         all_runs("validate=2 dem=2", msg=r"particles_per_member"), parse_report("validate=2 / dem=2")),
    Case("A16_ppm_float", "particles_per_member = 2.5",
         model("cant", S("discretization.dem.particles_per_member", 2.5)),
         all_runs("validate=2 dem=2", msg=r"particles_per_member"), parse_report("validate=2 / dem=2")),
    Case("A17_ppm_1", "particles_per_member = 1", model("cant", S("discretization.dem.particles_per_member", 1)),
         runs("validate=2", validate=dict(msg=r"particles_per_member")), parse_report("validate=2")),
    Case("A18_deep_nesting", "description = 200000 nested [ (also a bare 100000-deep array)",
         files(raw(lambda c: cant_text_replace('"description": ', '"description": ' + "[" * 200000 + "]" * 200000
                                               + ', "x_description": ')(c)),
               raw(lambda c: ("[" * 100000 + "]" * 100000).encode(), name="A18_deep_bare.json")),
         [Run("validate", 2, timeout=60), Run("validate", 2, file="A18_deep_bare.json", timeout=60,
                                              label="validate_bare")],
         {"validate": "139", "validate_bare": "139"}, quick=True),
    Case("A19_not_utf8", "invalid UTF-8 bytes in description",
         raw(lambda c: cant_text_replace('"description": "Str', '"description": "Str\xff\xfe')(c)
             .replace("\xff\xfe".encode(), b"\xff\xfe")),
         runs("validate=2", validate=dict(msg=P_JSON)), parse_report("validate=2")),

    # ---- B: materials ------------------------------------------------------------------------------------
    Case("B01_E_neg", "E < 0", model("cant", S("materials[0].E", -2.1e11)),
         all_runs("validate=2 dem=2", msg=r"materials\[0\]\.E"), parse_report("validate=2 / dem=2"), quick=True),
    Case("B02_E_zero", "E = 0", model("cant", S("materials[0].E", 0)),
         all_runs("validate=2 dem=2", msg=r"materials\[0\]\.E"), parse_report("validate=2 / dem=2")),
    Case("B03_E_tiny", "E = 1e-300", model("cant", S("materials[0].E", 1e-300)),
         runs("validate=0 dem=3", dem=dict(msg=r"(?i)non-finite|diverged")), parse_report("validate=0 / dem=3"),
         why="kept the report's 0 / 3 (OK-minor): a plausibility refusal (2) would also be right; issue 13 does "
             "not ask for one"),
    Case("B04_E_huge", "E = 1e300", model("cant", S("materials[0].E", 1e300)),
         runs("validate=0 dem=0", dem=dict(timeout=90)), parse_report("validate=0 / dem=0"),
         why="kept the report's 0 / 0 (SILENT there): issue 13 names no refusal for it; a plausibility "
             "refusal (2) is arguably better"),
    Case("B05_density_neg", "density < 0", model("cant", S("materials[0].density", -7850.0)),
         runs("validate=2", validate=dict(msg=r"materials\[0\]\.density")), parse_report("validate=2")),
    Case("B06_density_zero_dyn", "bend45_dynamic with density 0", model("bend", S("materials[0].density", 0)),
         all_runs("validate=2 dem=2 fem=2", msg=r"(?i)mass|density"),
         parse_report("validate=0 / dem=2 / fem=3"), quick=True,
         why="issue 13: a massless dynamic model is exit 2 with a named cause, and validate applies every "
             "solver check (2.5)"),
    Case("B07_nu_half", "nu = 0.5", model("cant", S("materials[0].nu", 0.5)),
         runs("validate=2", validate=dict(msg=r"materials\[0\]\.nu")), parse_report("validate=2")),
    Case("B08_nu_m1", "nu = -1", model("cant", S("materials[0].nu", -1)),
         runs("validate=2", validate=dict(msg=r"materials\[0\]\.nu")), parse_report("validate=2")),
    Case("B09_G_and_nu", "both G and nu", model("cant", S("materials[0].G", 8.0e10)),
         runs("validate=2", validate=dict(msg=r"materials\[0\]")), parse_report("validate=2")),
    Case("B10_no_G_no_nu", "neither G nor nu", model("cant", D("materials[0].nu")),
         runs("validate=2", validate=dict(msg=r"materials\[0\]")), parse_report("validate=2")),
    Case("B11_material_missing_E", "no E", model("cant", D("materials[0].E")),
         runs("validate=2", validate=dict(msg=r"materials\[0\]\.E")), parse_report("validate=2")),
    Case("B12_materials_empty", "materials = []", model("cant", S("materials", [])),
         runs("validate=2", validate=dict(msg=r"materials")), parse_report("validate=2"), quick=True),

    # ---- C: sections -------------------------------------------------------------------------------------
    Case("C01_b_zero", "rectangle b = 0", model("cant", S("sections[0].b", 0)),
         all_runs("validate=2 dem=2", msg=r"sections\[0\]\.b"), parse_report("validate=2 / dem=2")),
    Case("C02_b_neg", "b < 0", model("cant", S("sections[0].b", -0.02)),
         runs("validate=2", validate=dict(msg=r"sections\[0\]\.b")), parse_report("validate=2")),
    Case("C03_tube_t_big", "tube t > d/2",
         model("cant", S("sections[0]", {"id": "sec", "shape": "tube", "d": 0.1, "t": 0.06})),
         runs("validate=2", validate=dict(msg=r"sections\[0\]\.t")), parse_report("validate=2")),
    Case("C04_general_no_shear", "general section without shear_factor",
         model("cant", S("sections[0]", {"id": "sec", "shape": "general", "A": 4e-4, "Iy": 1.3333e-8,
                                         "Iz": 1.3333e-8, "J": 2.25e-8})),
         runs("validate=2", validate=dict(msg=r"sections\[0\]\.shear_factor")), parse_report("validate=2")),
    Case("C05_shape_unknown", 'shape "hexagon"', model("cant", S("sections[0].shape", "hexagon")),
         runs("validate=2", validate=dict(msg=r"sections\[0\]\.shape")), parse_report("validate=2")),
    Case("C06_J_zero", "J = 0", model("cant", S("sections[0].J", 0)),
         runs("validate=2", validate=dict(msg=r"sections\[0\]\.J")), parse_report("validate=2")),
    Case("C07_b_extreme_ratio", "b = 1e-8, h = 0.02 (any non-square rectangle; also generate cantilever "
         "--b 0.3 --h 0.6 --tip-force 0,0,-1000)",
         model("cant", S("sections[0].b", 1e-8)),
         [Run("validate", 0),
          Run("dem", 0, msg=r"(?is)total.*secant_damping", timeout=120,
              why="issue 13 (2.5): the total law is chosen automatically for Iy != Iz and said so in the log; "
                  "the load across the 1e-8 m width defeats Newton, the explicit fallback (R9) hangs the strip "
                  "like a cable, tip z = -1.2 m as the FEM"),
          gen(0, "cantilever", "--b", "0.3", "--h", "0.6", "--tip-force", "0,0,-1000", "-o", "C07_rect.json"),
          Run("validate", 0, file="C07_rect.json", label="validate_rect"),
          Run("dem", 0, file="C07_rect.json", msg=r"(?i)total", label="dem_rect",
              why="issue 13 (2.5): the total law chosen automatically for the 0.3 x 0.6 beam")],
         {"validate": "0", "dem": "2"}, quick=True,
         why="issue 13: non-square rectangle with the default bond law exits 0 (total law chosen); the "
             "generated 0.3 x 0.6 beam of the report's note is run too. At 475f249 with bond_law total set by "
             "hand both exit 0"),

    # ---- D: topology, supports, stations, loads, functions -----------------------------------------------
    Case("D01_xyz_2comp", "node xyz with 2 numbers", model("cant", S("nodes[1].xyz", [1.0, 0.0])),
         runs("validate=2", validate=dict(msg=r"nodes\[1\]\.xyz", msg_not=r"unknown node",
                                          why="report UNCLEAR: cascade 'unknown node n1'; not in issue 13")),
         parse_report("validate=2")),
    Case("D02_xyz_string", 'xyz component "1"', model("cant", S("nodes[1].xyz[0]", "1")),
         runs("validate=2", validate=dict(msg=r"nodes\[1\]\.xyz\[0\]", msg_not=r"unknown node",
                                          why="report UNCLEAR: the same cascade; not in issue 13")),
         parse_report("validate=2")),
    Case("D03_zero_length", "both nodes at the origin", model("cant", S("nodes[1].xyz", [0.0, 0.0, 0.0])),
         all_runs("validate=2 dem=2 fem=2", msg=r"members\[0\]"), parse_report("validate=2 / dem=2 / fem=2")),
    Case("D04_near_zero_length", "the only member 1e-13 m long", model("cant", S("nodes[1].xyz", [1e-13, 0, 0])),
         runs("validate=0 dem=0"), parse_report("validate=0 / dem=0"),
         why="kept the report's 0 / 0 (SILENT there: the length test is relative to the model size, which is "
             "the member itself); issue 13 does not cover it"),
    Case("D05_tiny_member_1e-9", "1 nm member added to the 1 m cantilever",
         model("cant", A("nodes", {"id": "n2", "xyz": [1.000000001, 0.0, 0.0]}),
               A("members", {"id": "m2", "material": "mat", "nodes": ["n1", "n2"], "section": "sec"})),
         runs("validate=0 dem=3 fem=3", dem=dict(timeout=30, progress=PROGRESS), fem=dict(timeout=120)),
         parse_report("validate=0 / dem=3 / fem=3"), long=True,
         why="kept 0 / 3 / 3: connected and supported, only ill-conditioned (length ratio 1e-9), so not a "
             "mechanism of issue 13 (2.4); exit 3 is a numerical failure, a refusal (2) would also be defensible. "
             "The DEM relaxes 2e6 steps (40-110 s) before its 3: long by nature, stopped at 30 s with a progress "
             "line"),
    Case("D06_same_node_twice", 'member ["n0","n0"]', model("cant", S("members[0].nodes", ["n0", "n0"])),
         runs("validate=2", validate=dict(msg=r"members\[0\]\.nodes")), parse_report("validate=2")),
    Case("D07_dup_node_id", "duplicate node id", model("cant", A("nodes", {"id": "n1", "xyz": [2.0, 0, 0]})),
         runs("validate=2", validate=dict(msg=r"nodes\[2\]\.id")), parse_report("validate=2")),
    Case("D08_dup_int_str_id", 'node ids 3 and "3"', model("cant", S("nodes[0].id", 3), S("nodes[1].id", "3")),
         runs("validate=2", validate=dict(msg=r"(?i)duplicate")), parse_report("validate=2")),
    Case("D09_dangling_member_node", 'member to "nX"', model("cant", S("members[0].nodes[1]", "nX")),
         runs("validate=2", validate=dict(msg=r"members\[0\]\.nodes\[1\]")), parse_report("validate=2")),
    Case("D10_dangling_section", "unknown section", model("cant", S("members[0].section", "nosuch")),
         runs("validate=2", validate=dict(msg=r"members\[0\]\.section")), parse_report("validate=2")),
    Case("D11_dangling_support", "support on unknown node", model("cant", S("supports[0].node", "nZ")),
         runs("validate=2", validate=dict(msg=r"supports\[0\]\.node")), parse_report("validate=2")),
    Case("D12_dangling_load", "load on unknown node", model("cant", S("loads[0].node", "nZ")),
         runs("validate=2", validate=dict(msg=r"loads\[0\]\.node")), parse_report("validate=2")),
    Case("D13_dangling_station", "station on unknown node", model("cant", S("stations[0].node", "nZ")),
         runs("validate=2", validate=dict(msg=r"stations\[0\]\.node")), parse_report("validate=2")),
    Case("D14_orient_collinear", "orientation along the member axis",
         model("cant", S("members[0].orientation", [1, 0, 0])),
         all_runs("validate=2 dem=2", msg=r"members\[0\]\.orientation"), parse_report("validate=2 / dem=2")),
    Case("D15_orient_zero", "orientation [0,0,0]", model("cant", S("members[0].orientation", [0, 0, 0])),
         runs("validate=2", validate=dict(msg=r"members\[0\]\.orientation")), parse_report("validate=2")),
    Case("D16_orient_near_collinear", "orientation 1e-8 rad off the axis",
         model("cant", S("members[0].orientation", [1, 1e-8, 0])),
         runs("validate=2", validate=dict(msg=r"members\[0\]\.orientation")), parse_report("validate=2")),
    Case("D17_orient_1e-5", "orientation 1e-5 rad off the axis",
         model("cant", S("members[0].orientation", [1, 1e-5, 0])),
         runs("validate=0 dem=0"), parse_report("validate=0 / dem=0")),
    Case("D18_vertical_default_orient", "vertical member, default orientation",
         model("cant", S("nodes[1].xyz", [0.0, 0.0, 1.0]), S("loads[0].force", [8.4, 0.0, 0.0])),
         runs("validate=0 dem=0"), parse_report("validate=0 / dem=0")),
    Case("D19_disconnected_static", "second, unsupported, unloaded member floating beside the cantilever",
         model("cant", add_floating_member),
         all_runs("validate=2 dem=2 fem=2", msg=r"\b(m2|n2|n3)\b"),
         parse_report("validate=0 / dem=0 / fem=3"), quick=True,
         why="issue 13 (2.4): a floating member is found by validate and every solver, named, exit 2 (the DEM "
             "exits 0 today)"),
    Case("D20_disconnected_loaded_static", "same, floating member loaded",
         model("cant", add_floating_member, A("loads", {"node": "n3", "force": [0.0, 0.0, -8.4]})),
         all_runs("validate=2 dem=2 fem=2", msg=r"\b(m2|n2|n3)\b", timeout=120),
         parse_report("validate=0 / dem=3 / fem=3")),
    Case("D21_no_supports_static", "static, supports []", model("cant", S("supports", [])),
         all_runs("validate=2 dem=2 fem=2", msg=r"supports"), parse_report("validate=2 / dem=2 / fem=2"),
         quick=True),
    Case("D22_no_supports_dynamic", "dynamic free-free", model("dyn", S("supports", [])),
         runs("validate=0 dem=0 fem=0"), parse_report("validate=0 / dem=0 / fem=0"), quick=True,
         why="kept 0: rigid-body motion is a legitimate dynamic response; issue 13 (2.4) targets static "
             "mechanisms (a solver could also refuse it, 2)"),
    Case("D23_pinned_mechanism_static", "cantilever pinned (not fixed) at the root",
         model("cant", S("supports[0].dofs", "pinned")),
         all_runs("validate=2 dem=2 fem=2", msg=r"\bn0\b|\br[xyz]\b", timeout=120),
         parse_report("validate=0 / dem=3 / fem=3")),
    Case("D24_only_rx_free", "root rx free (torsion mechanism, not loaded)",
         model("cant", S("supports[0].dofs", ["ux", "uy", "uz", "ry", "rz"])),
         all_runs("validate=2 dem=2 fem=2", msg=r"\bn0\b|\brx\b", timeout=120),
         parse_report("validate=0 / dem=0 / fem=3"), quick=True,
         why="issue 13 (2.4): a free torsion DOF is a mechanism: exit 2 from validate and both solvers (the "
             "DEM exits 0 today because the mode is not loaded)"),
    Case("D25_torsion_mech_loaded", "root rx free and a torque about x",
         model("cant", S("supports[0].dofs", ["ux", "uy", "uz", "ry", "rz"]), S("loads[0].moment", [1.0, 0, 0])),
         all_runs("validate=2 dem=2 fem=2", msg=r"\bn0\b|\brx\b", timeout=120),
         parse_report("validate=0 / dem=3 / fem=3")),
    Case("D26_support_bad_dof", 'dofs ["ux","ux","wz"]', model("cant", S("supports[0].dofs", ["ux", "ux", "wz"])),
         runs("validate=2", validate=dict(msg=r"supports\[0\]\.dofs")), parse_report("validate=2")),
    Case("D27_node_two_supports", "node in two supports", model("cant", A("supports", {"node": "n0", "dofs": "pinned"})),
         runs("validate=2", validate=dict(msg=r"supports\[1\]\.node")), parse_report("validate=2")),
    Case("D28_arc_center_not_equidistant", "arc centre not equidistant",
         model("bend", S("members[0].center", [90.0, 0.0, 0.0])),
         runs("validate=2", validate=dict(msg=r"members\[0\]\.center")), parse_report("validate=2"), quick=True),
    Case("D29_arc_center_opposite", "arc ends diametrically opposite",
         model("bend", S("nodes[1].xyz", [200.0, 0.0, 0.0])),
         runs("validate=2", validate=dict(msg=r"members\[0\]\.center")), parse_report("validate=2")),
    Case("D30_arc_through_collinear", "arc `through` 1e-8 off the chord midpoint (exact midpoint and 1e-9 off "
         "are rejected)", model("bend", bend_through(1e-8)),
         runs("validate=0"), parse_report("validate=0")),
    Case("D31_arc_both_center_through", "arc with both centre and through",
         model("bend", S("members[0].through", [50.0, 50.0, 0.0])),
         runs("validate=2", validate=dict(msg=r"members\[0\]")), parse_report("validate=2")),
    Case("D32_nodes_one", "one node", model("cant", lambda d: d.__setitem__("nodes", d["nodes"][:1])),
         runs("validate=2", validate=dict(msg=r"nodes", msg_not=r"one of the 0 nodes",
                                          why="report UNCLEAR: 'unknown node n0 ... one of the 0 nodes'; not in "
                                              "issue 13")),
         parse_report("validate=2")),
    Case("D33_station_s_out", "station s = 1.5", model("cant", A("stations", {"name": "mid", "member": "m1", "s": 1.5})),
         runs("validate=2", validate=dict(msg=r"stations\[2\]\.s")), parse_report("validate=2")),
    Case("D34_station_dup_name", "duplicate station name", model("cant", A("stations", {"name": "tip", "node": "n0"})),
         runs("validate=2", validate=dict(msg=r"stations\[2\]\.name")), parse_report("validate=2")),
    Case("D35_station_unicode", "station name with ü",
         model("cant", A("stations", {"name": "spitze_\u00fc", "node": "n1"})),
         runs("validate=2", validate=dict(msg=r"stations\[2\]\.name")), parse_report("validate=2")),
    Case("D36_mass_negative", "nodal mass -5", model("cant", S("masses", [{"node": "n1", "mass": -5}])),
         runs("validate=2", validate=dict(msg=r"masses\[0\]\.mass")), parse_report("validate=2")),
    Case("D37_load_nothing", "load without force/moment", model("cant", S("loads[0]", {"node": "n1"})),
         runs("validate=2", validate=dict(msg=r"loads\[0\]")), parse_report("validate=2")),
    Case("D38_load_dangling_function", "load with unknown function", model("bend", S("loads[0].function", "nosuch")),
         runs("validate=2", validate=dict(msg=r"loads\[0\]\.function")), parse_report("validate=2"), quick=True),
    Case("D39_table_decreasing", "table function with decreasing time",
         model("bend", S("functions[0]", {"id": "load_function", "type": "table",
                                          "points": [[0, 0], [0.2, 1], [0.1, 1]]})),
         runs("validate=2", validate=dict(msg=r"functions\[0\]\.points")), parse_report("validate=2")),
    Case("D40_ramp_bad", "ramp t_ramp < t_start",
         model("bend", S("functions[0]", {"id": "load_function", "type": "ramp", "t_start": 0.1, "t_ramp": 0.05})),
         runs("validate=2", validate=dict(msg=r"functions\[0\]\.t_ramp")), parse_report("validate=2")),
    Case("D41_duplicate_member", "the same member twice (same two nodes)",
         model("cant", A("members", {"id": "m2", "material": "mat", "nodes": ["n0", "n1"], "section": "sec"})),
         all_runs("validate=2 dem=2", msg=r"joins the same nodes"), parse_report("validate=0 / dem=0"), quick=True,
         why="SILENT in the report (doubled stiffness without a warning): refused, naming both members"),
    Case("D42_reversed_duplicate_member", "same member reversed",
         model("cant", A("members", {"id": "m2", "material": "mat", "nodes": ["n1", "n0"], "section": "sec"})),
         runs("validate=2", validate=dict(msg=r"joins the same nodes")), parse_report("validate=0"), why="as D41"),
    Case("D43_overlapping_collinear_member", "second member n0-mid lying on m1 (not connected to it)",
         model("cant", A("nodes", {"id": "mid", "xyz": [0.5, 0.0, 0.0]}),
               A("members", {"id": "m2", "material": "mat", "nodes": ["n0", "mid"], "section": "sec"})),
         runs("validate=0 dem=0"), parse_report("validate=0 / dem=0"),
         why="kept the report's 0: a member lying along another without a shared node is geometry the structure "
             "checks do not look at (two overlapping but separate members are a valid, if odd, model)"),
    Case("D44_node_unused", "node on no member", model("cant", add_lonely),
         all_runs("validate=2 dem=2 fem=2", msg=r"lonely"), parse_report("validate=0 / dem=0 / fem=1"), quick=True,
         why="issue 13: a node on no member is exit 2 with a named cause (validate, DEM and FEM)"),
    Case("D45_load_on_unused_node", "load on a node on no member",
         model("cant", add_lonely, A("loads", {"node": "lonely", "force": [0.0, 0.0, -1.0]})),
         all_runs("validate=2 dem=2 fem=2", msg=r"lonely", timeout=120), parse_report("validate=0 / dem=3 / fem=1"),
         why="issue 13: a load on an unused node is exit 2, named"),
    Case("D46_mass_on_unused_node_dyn", "1 kg mass on a node on no member (dynamic)",
         model("dyn", add_lonely, S("masses", [{"node": "lonely", "mass": 1.0}])),
         all_runs("validate=2 dem=2 fem=2", msg=r"lonely", msg_not=r"density 0 and no nodal mass"),
         parse_report("validate=0 / dem=2 / fem=1"), quick=True,
         why="issue 13: a node on no member is exit 2 with a named cause (today the DEM blames a zero density)"),

    # ---- E: keys, schema, names, units -------------------------------------------------------------------
    Case("E01_unknown_top_key", "unknown top-level key", model("cant", S("colour", "red")),
         runs("validate=2", validate=dict(msg=r"colour")), parse_report("validate=2"), quick=True),
    Case("E02_unknown_material_key", "unknown material key", model("cant", S("materials[0].yield", 355e6)),
         runs("validate=2", validate=dict(msg=r"materials\[0\]\.yield")), parse_report("validate=2")),
    Case("E03_typo_key", "particle_per_member (typo)",
         model("cant", S("discretization.dem", {"particle_per_member": 21})),
         runs("validate=2", validate=dict(msg=r"particle_per_member")), parse_report("validate=2")),
    Case("E04_no_schema", "no schema", model("cant", D("schema")),
         runs("validate=2", validate=dict(msg=r"schema")), parse_report("validate=2")),
    Case("E05_schema_v2", "schema memdem-model/2", model("cant", S("schema", "memdem-model/2")),
         runs("validate=2", validate=dict(msg=r"schema")), parse_report("validate=2"), quick=True),
    Case("E06_name_unicode", "name with ü and CJK", model("cant", S("name", "Kuppel_\u00fc\u6d4b")),
         runs("validate=2", validate=dict(msg=r"name")), parse_report("validate=2")),
    Case("E07_name_traversal", 'name "../../etc"', model("cant", S("name", "../../etc")),
         runs("validate=2", validate=dict(msg=r"name")), parse_report("validate=2")),
    Case("E08_name_dotdot", 'name ".."', model("cant", S("name", "..")),
         all_runs("validate=2 dem=2", msg=r"name: invalid name"), parse_report("validate=0 / dem=0"), quick=True,
         why="SILENT in the report: the default folder results/.. is outside results/; names must be plain "
             "folder names now"),
    Case("E09_name_dot", 'name "."', model("cant", S("name", ".")),
         all_runs("validate=2 dem=2", msg=r"name: invalid name"), parse_report("validate=0 / dem=0"), why="as E08"),
    Case("E10_description_unicode", "description with umlaut, CJK, emoji",
         model("cant", S("description", "Kragarm \u00fcber \u60ac\u81c2\u6881 \U0001f3d7")),
         runs("validate=0 dem=0"), parse_report("validate=0 / dem=0")),
    Case("E11_node_id_unicode", 'node id "knöten"', model("cant", rename_node("n1", "kn\u00f6ten")),
         runs("validate=0 dem=0"), parse_report("validate=0 / dem=0")),
    Case("E12_units_unknown", 'length unit "furlong"', model("cant", S("units", {"length": "furlong"})),
         runs("validate=2", validate=dict(msg=r"units\.length")), parse_report("validate=2")),
    Case("E13_units_time_ms", 'time unit "ms"', model("cant", S("units", {"time": "ms"})),
         runs("validate=2", validate=dict(msg=r"units\.time")), parse_report("validate=2")),
    Case("E14_name_missing", "no name", model("cant", D("name")),
         runs("validate=2", validate=dict(msg=r"name")), parse_report("validate=2")),
    Case("E15_name_empty", 'name ""', model("cant", S("name", "")),
         runs("validate=2", validate=dict(msg=r"name")), parse_report("validate=2")),
    Case("E16_long_name", "300-character name", model("cant", S("name", "n" * 300)),
         all_runs("validate=2 dem=2", msg=r"at most 100 characters"), parse_report("validate=0 / dem=0"),
         why="GAP in the report (the default folder failed with 'File name too long', exit 1): names are at "
             "most 100 characters"),

    # ---- F: analysis settings, output intervals, sizes ---------------------------------------------------
    Case("F01_duration_zero", "duration 0", model("bend", S("analysis.duration", 0)),
         runs("validate=2", validate=dict(msg=r"analysis\.duration")), parse_report("validate=2")),
    Case("F02_duration_neg", "duration -1", model("bend", S("analysis.duration", -1)),
         runs("validate=2", validate=dict(msg=r"analysis\.duration")), parse_report("validate=2")),
    Case("F03_dt_zero", "dt 0", model("bend", S("analysis.dt", 0)),
         runs("validate=2", validate=dict(msg=r"analysis\.dt")), parse_report("validate=2"), quick=True),
    Case("F04_dt_huge", "dt 1e-2 s, 430 x the stable step", model("bend", S("analysis.dt", 1e-2)),
         runs("validate=0 dem=3 fem=0", dem=dict(msg=r"(?i)stable")), parse_report("validate=0 / dem=3 / fem=0"),
         quick=True),
    Case("F05_dt_huge_allowed", "dt 1e-3 with allow_unstable_dt",
         model("bend", S("analysis.dt", 1e-3), S("analysis.dem", {"allow_unstable_dt": True})),
         runs("validate=0 dem=3", dem=dict(msg=r"(?i)diverged")), parse_report("validate=0 / dem=3")),
    Case("F06_dt_slightly_above", "dt 3 % above stable", model("bend", S("analysis.dt", 2.4e-5)),
         runs("validate=0 dem=3", dem=dict(msg=r"(?i)stable")), parse_report("validate=0 / dem=3"), quick=True),
    Case("F07_dt_AUTO_case", 'dt "AUTO"', model("bend", S("analysis.dt", "AUTO")),
         runs("validate=2", validate=dict(msg=r"analysis\.dt")), parse_report("validate=2")),
    Case("F08_output_interval_gt_duration", "output_interval 10 s > duration",
         model("bend", S("analysis.output_interval", 10.0)),
         runs("validate=0 dem=0"), parse_report("validate=0 / dem=0"), quick=True),
    Case("F09_output_interval_tiny", "output_interval 1e-12 s, duration 0.02 s",
         model("bend", S("analysis.output_interval", 1e-12)),
         runs("validate=2 dem=0", validate=dict(msg=r"the FEM refuses it.*history rows"),
              dem=dict(timeout=30, prompt=10)), parse_report("validate=0 / dem=0"),
         why="issue 13: tiny output intervals exit 0 promptly (here: within 10 s; 43 s in the report; stopped "
             "at 30 s and counted SLOW); validate runs the FEM's checks too, which refuse 2e10 interpolated "
             "rows (exit 2, naming the smallest interval)"),
    Case("F10_vtk_interval_tiny", "vtk_interval 1e-12 s", model("bend", S("output", {"vtk_interval": 1e-12})),
         runs("validate=2 dem=0", validate=dict(msg=r"the FEM refuses it.*VTK snapshots"),
              dem=dict(timeout=30, prompt=10)), parse_report("validate=0 / dem=0"),
         why="issue 13: tiny VTK intervals exit 0 promptly (here: within 10 s; 51 s in the report; stopped at "
             "30 s and counted SLOW)"),
    Case("F11_duration_huge", "duration 1e9 s", model("bend", S("analysis.duration", 1e9)),
         [Run("validate", 2, msg=r"the FEM refuses it.*history rows"),
          Run("dem", 0, timeout=6, progress=PROGRESS,
              why="stopped at 6 s with a progress line. Found here: this undamped step load diverged at "
                  "t = 1.4-1.8 s with the total law (fixed: D9's exact torques) and diverges at t = 57 s with "
                  "the incremental law (open)"),
          Run("fem", 2, msg=r"history rows", why="1e12 interpolated rows (the default interval duration/1000 is "
              "capped by the model's 0.001 s): refused, naming the smallest interval"),
          Run("fem", 3, timeout=15, msg=r"below the floor.*time_tolerance", sets=["--set", "analysis.output_interval=1e3"],
              label="fem_sparse", why="with 1e6 rows: the error control (F6) shares time_tolerance over the "
              "whole 1e9 s, so the step after the load jump would be ~1e-6 s, 1e15 steps: it stops at once naming "
              "the floor and the remedies (raise time_tolerance, give analysis.fem.dt)")],
         parse_report("validate=0 / dem=TIMEOUT / fem=TIMEOUT"), long=True,
         why="long by nature: the runs are stopped at 15 s and must have printed a progress line by then "
             "(the FEM prints none at 475f249: MESSAGE)"),
    Case("F12_type_unknown", 'analysis type "buckling"', model("cant", S("analysis.type", "buckling")),
         runs("validate=2", validate=dict(msg=r"analysis\.type")), parse_report("validate=2")),
    Case("F13_load_factors_empty", "load_factors []", model("cant", S("analysis.load_factors", [])),
         runs("validate=2", validate=dict(msg=r"analysis\.load_factors")), parse_report("validate=2")),
    Case("F14_load_factors_decreasing", "load_factors [2,1]", model("cant", S("analysis.load_factors", [2, 1])),
         runs("validate=2", validate=dict(msg=r"analysis\.load_factors\[1\]")), parse_report("validate=2")),
    Case("F15_load_factors_zero", "load_factors [0,1]", model("cant", S("analysis.load_factors", [0, 1])),
         runs("validate=2", validate=dict(msg=r"analysis\.load_factors\[0\]")), parse_report("validate=2")),
    Case("F16_load_factors_sign_change", "load_factors [1,-2]", model("cant", S("analysis.load_factors", [1, -2])),
         runs("validate=0 dem=0"), parse_report("validate=0 / dem=0"), quick=True),
    Case("F17_static_with_duration", "static with duration", model("cant", S("analysis.duration", 1.0)),
         runs("validate=2", validate=dict(msg=r"analysis\.duration")), parse_report("validate=2")),
    Case("F18_modal_zero_modes", "n_modes 0", model("modal", S("analysis.n_modes", 0)),
         runs("validate=2", validate=dict(msg=r"analysis\.n_modes")), parse_report("validate=2")),
    Case("F19_modal_many", "n_modes 100000 on 126 DOFs", model("modal", S("analysis.n_modes", 100000)),
         runs("validate=0 fem=0"), parse_report("validate=0 / fem=0"), quick=True),
    Case("F20_dt_safety_2", "dt_safety 2", model("bend", S("analysis.dem", {"dt_safety": 2})),
         runs("validate=2", validate=dict(msg=r"analysis\.dem\.dt_safety")), parse_report("validate=2")),
    Case("F21_static_max_steps_small", "static_max_steps 10",
         model("cant", S("analysis.dem", {"static_max_steps": 10})),
         [Run("validate", 0),
          Run("dem", 0, why="the preconditioned (Newton) default converges the cantilever in 2 iterations"),
          Run("dem", 3, msg=r"static_max_steps", sets=["--set", 'analysis.dem.static_solver="secant_damping"'],
              label="dem_secant",
              why="10 explicit steps cannot relax it: exit 3 naming static_max_steps (the report's case)")],
         parse_report("validate=0 / dem=3"), quick=True),
    Case("F22_static_tolerance_tiny", "static_tolerance 1e-300",
         model("cant", S("analysis.dem", {"static_tolerance": 1e-300})),
         runs("validate=0 dem=3", dem=dict(timeout=30, progress=PROGRESS)), parse_report("validate=0 / dem=3"),
         long=True,
         why="kept 0 / 3 (SLOW there: 2e6 steps, 29 s): an unreachable tolerance is a numerical failure; a "
             "refusal of tolerances below round-off (2) would also be right. Long by nature: stopped at 30 s "
             "with a progress line"),
    Case("F23_ppm_huge", "particles_per_member 2e9 (run under an 8 GiB address-space limit)",
         model("cant", S("discretization.dem.particles_per_member", 2000000000)),
         all_runs("validate=2 dem=2", msg=MEMORY, prlimit=True, timeout=120),
         parse_report("validate=0 / dem=1"),
         why="issue 13: absurd sizes exit 2 naming a memory estimate; validate too, since validate applies "
             "every check a solver applies (2.5)"),
    Case("F24_max_spacing_tiny", "max_spacing 1e-9 m (1e9 particles), 8 GiB limit",
         model("cant", S("discretization.dem", {"max_spacing": 1e-9})),
         all_runs("validate=2 dem=2", msg=MEMORY, prlimit=True, timeout=120),
         parse_report("validate=-11 / dem=1"), why="as F23"),
    Case("F25_elements_huge", "elements_per_member 1e8, 8 GiB limit",
         model("cant", S("discretization.fem.elements_per_member", 100000000)),
         all_runs("validate=2 fem=2", msg=MEMORY, prlimit=True, timeout=120),
         parse_report("validate=0 / fem=1"), why="as F23 (FEM)"),
    Case("F26_elements_zero", "elements_per_member 0", model("cant", S("discretization.fem.elements_per_member", 0)),
         runs("validate=2", validate=dict(msg=r"elements_per_member")), parse_report("validate=2")),
    Case("F27_no_dem_block", "no discretization.dem", model("cant", D("discretization.dem")),
         runs("validate=0 dem=2", dem=dict(msg=r"discretization\.dem")), parse_report("validate=0 / dem=2"),
         quick=True,
         why="kept validate 0 / dem 2 as documented (a solver run on a model without its block reports it)"),
    Case("F28_both_ppm_spacing", "both particles_per_member and max_spacing",
         model("cant", S("discretization.dem.max_spacing", 0.05)),
         runs("validate=2", validate=dict(msg=r"discretization\.dem")), parse_report("validate=2")),
    Case("F29_bond_law_bad", 'bond_law "elastic"', model("cant", S("discretization.dem.bond_law", "elastic")),
         runs("validate=2", validate=dict(msg=r"bond_law")), parse_report("validate=2")),
    Case("F30_ppm_large_ok", "static cantilever, 2001 particles",
         model("cant", S("discretization.dem.particles_per_member", 2001)),
         runs("validate=0 dem=0", dem=dict(timeout=20, progress=PROGRESS)),
         parse_report("validate=0 / dem=TIMEOUT"), long=True,
         why="long by nature at 475f249 (not converged after 300 s): stopped at 20 s, a progress line must have "
             "been printed; after issue 13 (2.2) it may finish with 0 within the limit"),
    Case("F31_output_interval_1e-30", "output_interval 1e-30 s", model("bend", S("analysis.output_interval", 1e-30)),
         runs("validate=2 dem=0 fem=2", validate=dict(timeout=20, msg=r"output_interval"),
              dem=dict(timeout=20), fem=dict(timeout=20, msg=r"history rows")),
         parse_report("validate=0 / dem=TIMEOUT / fem=TIMEOUT"), quick=True,
         why="issue 13: no hang. The DEM writes one row per step (exit 0); the FEM, whose rows are interpolated "
             "at k * interval (F6), refuses 2e28 rows naming the smallest interval (exit 2), and so does "
             "validate, which runs every solver's checks"),
    Case("F32_vtk_interval_1e-30", "vtk_interval 1e-30 s", model("bend", S("output", {"vtk_interval": 1e-30})),
         runs("validate=2 dem=0 fem=2", validate=dict(timeout=20, msg=r"vtk_interval"),
              dem=dict(timeout=20), fem=dict(timeout=20, msg=r"VTK snapshots")),
         parse_report("validate=0 / dem=TIMEOUT / fem=0"),
         why="issue 13: no hang. The DEM writes a snapshot per step (exit 0); the FEM refuses 2e28 "
             "interpolated snapshots naming the smallest interval (exit 2), and so does validate"),
    Case("F33_history_interval_1e-30_static", "output intervals 1e-30 on a static model",
         model("cant", S("output", {"history_interval": 1e-30, "vtk_interval": 1e-30})),
         runs("validate=0 dem=0 fem=0"), parse_report("validate=0 / dem=0 / fem=0")),
    Case("F23b_ppm_huge_nolimit", "particles_per_member 3e8 (the report ran it without a limit; here under the "
         "8 GiB limit: never unlimited on a shared machine)",
         model("cant", S("discretization.dem.particles_per_member", 300000000)),
         runs("dem=2", dem=dict(msg=MEMORY, prlimit=True, timeout=120)), parse_report("dem=TIMEOUT"),
         why="issue 13: exit 2 naming a memory estimate before allocating"),

    # ---- G: damping --------------------------------------------------------------------------------------
    Case("G01_xi_1", "xi = 1", model("bend", S("damping", {"type": "rayleigh", "xi": 1, "omega0": 10.0})),
         runs("validate=2", validate=dict(msg=r"damping\.xi")), parse_report("validate=2")),
    Case("G02_alpha_neg", "alpha < 0", model("bend", S("damping", {"type": "rayleigh", "alpha": -1, "beta": 0})),
         runs("validate=2", validate=dict(msg=r"damping\.alpha")), parse_report("validate=2"), quick=True),
    Case("G03_none_extra", "damping none + xi", model("bend", S("damping", {"type": "none", "xi": 0.05})),
         runs("validate=2", validate=dict(msg=r"damping\.xi")), parse_report("validate=2")),
    Case("G04_xi_no_omega", "xi without omega0", model("bend", S("damping", {"type": "rayleigh", "xi": 0.05})),
         runs("validate=2", validate=dict(msg=r"damping\.omega0")), parse_report("validate=2")),
    Case("G05_beta_huge", "beta = 10 s explicit, 0.01 s",
         model("bend", S("damping", {"type": "rayleigh", "alpha": 0, "beta": 10}), S("analysis.duration", 0.01)),
         runs("validate=0 dem=0", dem=dict(timeout=15, progress=PROGRESS)),
         parse_report("validate=0 / dem=TIMEOUT"), long=True,
         why="long by nature (4.6e8 explicit steps, ETA ~1 h): stopped at 15 s, a progress line must have been "
             "printed"),
    Case("G06_omega0_auto_static", 'omega0 "auto" on a static model',
         model("cant", S("damping", {"type": "rayleigh", "xi": 0.05, "omega0": "auto"})),
         runs("validate=0 dem=0"), parse_report("validate=0 / dem=0"), quick=True),

    # ---- H: generate -------------------------------------------------------------------------------------
    Case("H01_dome_rings_100000", "generate k6-dome --rings 100000 (8 GiB limit)", nothing,
         [gen(2, "k6-dome", "--rings", "100000", msg=MEMORY, prlimit=True, timeout=120)],
         {"generate": "1"}, why="issue 13: generate with absurd sizes exits 2 naming a memory estimate"),
    Case("H02_dome_rings_2000", "generate k6-dome --rings 2000 (12 M nodes, 8 GiB limit)", nothing,
         [gen(2, "k6-dome", "--rings", "2000", msg=MEMORY, prlimit=True, timeout=120)],
         {"generate": "134"}, quick=True, why="as H01 (SIGABRT today)"),
    Case("H03_dome_rings_0", "--rings 0", nothing, [gen(2, "k6-dome", "--rings", "0", msg=r"\brings\b")],
         {"generate": "2"}, quick=True),
    Case("H04_dome_rings_neg", "--rings -3", nothing, [gen(2, "k6-dome", "--rings", "-3", msg=r"\brings\b")],
         {"generate": "2"}),
    Case("H05_dome_rise_gt", "--rise 20 > span/2", nothing, [gen(2, "k6-dome", "--rise", "20", msg=r"\brise\b")],
         {"generate": "2"}),
    Case("H06_dome_bring_bad", "--b-ring 99", nothing, [gen(2, "k6-dome", "--b-ring", "99", msg=r"\bb-ring\b")],
         {"generate": "2"}),
    Case("H07_frame_storeys_0", "--storeys 0", nothing, [gen(2, "frame", "--storeys", "0", msg=r"\bstoreys\b")],
         {"generate": "2"}),
    Case("H08_frame_bays_neg", "--bays-x -1", nothing, [gen(2, "frame", "--bays-x", "-1", msg=r"\bbays-x\b")],
         {"generate": "2"}),
    Case("H09_frame_huge", "generate frame --bays-x 1000 --bays-y 1000 --storeys 100 (8 GiB limit)", nothing,
         [gen(2, "frame", "--bays-x", "1000", "--bays-y", "1000", "--storeys", "100", msg=MEMORY, prlimit=True,
              timeout=120)],
         {"generate": "134"}, why="as H01 (SIGABRT today)"),
    Case("H10_cant_length_0", "--length 0", nothing, [gen(2, "cantilever", "--length", "0", msg=r"\blength\b")],
         {"generate": "2"}),
    Case("H11_cant_length_neg", "--length -1", nothing, [gen(2, "cantilever", "--length", "-1", msg=r"\blength\b")],
         {"generate": "2"}),
    Case("H12_cant_direction_zero", "--direction 0,0,0", nothing,
         [gen(2, "cantilever", "--direction", "0,0,0", msg=r"\bdirection\b")], {"generate": "2"}),
    Case("H13_cant_E_nan", "--E nan", nothing, [gen(2, "cantilever", "--E", "nan", msg=r"\bE\b")], {"generate": "2"}),
    Case("H14_cant_E_inf", "--E inf", nothing, [gen(2, "cantilever", "--E", "inf", msg=r"\bE\b")], {"generate": "2"}),
    Case("H15_cant_E_1e400", "--E 1e400", nothing, [gen(2, "cantilever", "--E", "1e400", msg=r"\bE\b")],
         {"generate": "2"}),
    Case("H16_name_slash", "--name a/b", nothing, [gen(2, "cantilever", "--name", "a/b", msg=r"name")],
         {"generate": "2"}),
    Case("H17_out_missing_dir", "-o no/such/dir/x.json", nothing,
         [gen(2, "cantilever", "-o", "no/such/dir/x.json", msg=r"no/such/dir")], {"generate": "2"}),
    Case("H18_out_is_dir", "-o .", nothing, [gen(1, "cantilever", "-o", ".")], {"generate": "1"}, quick=True),
    Case("H19_arc_angle_360", "--angle 360", nothing, [gen(2, "arc", "--angle", "360", msg=r"\bangle\b")],
         {"generate": "2"}),
    Case("H20_arc_angle_200", "--angle 200", nothing, [gen(0, "arc", "--angle", "200")], {"generate": "0"},
         quick=True),
    Case("H21_load_function_bad_json", '--load-function "{type: step"', nothing,
         [gen(2, "cantilever", "--load-function", "{type: step", msg=r"--load-function")], {"generate": "2"}),
    Case("H22_gm_missing_file", "--ground-motion nope.dat", nothing,
         [gen(2, "frame", "--analysis", "dynamic", "--ground-motion", "nope.dat", "--gm-dt", "0.02",
              msg=r"nope\.dat")], {"generate": "2"}),
    Case("H23_segments_0", "--segments 0", nothing, [gen(2, "cantilever", "--segments", "0", msg=r"\bsegments\b")],
         {"generate": "2"}),
    Case("H24_nu_out", "--nu 0.7", nothing, [gen(2, "cantilever", "--nu", "0.7", msg=r"\bnu\b")], {"generate": "2"}),
    Case("H25_both_particles_spacing", "--dem-particles and --dem-max-spacing", nothing,
         [gen(2, "cantilever", "--dem-particles", "5", "--dem-max-spacing", "0.1", msg=r"--dem-max-spacing")],
         {"generate": "2"}),
    Case("H26_no_output", "no -o", nothing, [gen(2, "cantilever", add_o=False, msg=r"--output")],
         {"generate": "2"}, quick=True),
    Case("H27_overwrite_existing_model", "-o an existing model file",
         model("cant", name="H27_existing.json"),
         [gen(0, "cantilever", "-o", "H27_existing.json")], {"generate": "0"}),
    Case("H28_dome_span_neg", "--span -30", nothing, [gen(2, "k6-dome", "--span", "-30", msg=r"\bspan\b")],
         {"generate": "2"}),
    Case("H29_cant_t_without_tube", "--section tube without --d/--t", nothing,
         [gen(2, "cantilever", "--section", "tube", msg=r"\b(d|t)\b")], {"generate": "2"}),
    Case("H30_gm_peak_and_scale", "--gm-peak and --gm-scale", nothing,
         [gen(2, "frame", "--analysis", "dynamic", "--ground-motion", "gm_ok.dat", "--gm-dt", "0.02", "--gm-peak",
              "1", "--gm-scale", "2", msg=r"gm-(peak|scale)")], {"generate": "2"}),

    # ---- I: ground motion (the generated 1 x 1 x 1 frame, an 8-value record) -----------------------------
    Case("I01_gm_empty", "empty record", gm_file("gm_empty.dat", ""),
         all_runs("validate=2 dem=2", msg=r"ground_motion\.file"), parse_report("validate=2 / dem=2"), quick=True),
    Case("I02_gm_comments_only", "only comments", gm_file("gm_comments.dat", "# a\n# b\n"),
         runs("validate=2", validate=dict(msg=r"ground_motion\.file")), parse_report("validate=2")),
    Case("I03_gm_garbage", '"abc" in the record', gm_file("gm_garbage.dat", "abc 0.1\n"),
         all_runs("validate=2 dem=2", msg=r"ground_motion\.file"), parse_report("validate=2 / dem=2")),
    Case("I04_gm_nan", '"nan" in the record', gm_file("gm_nan.dat", "nan 0.1 0.2\n"),
         all_runs("validate=2 dem=2 fem=2", msg=r"ground_motion\.file"), parse_report("validate=2 / dem=2 / fem=2"),
         quick=True),
    Case("I05_gm_inf", '"inf" in the record', gm_file("gm_inf.dat", "inf 0.1 0.2\n"),
         all_runs("validate=2 dem=2", msg=r"ground_motion\.file"), parse_report("validate=2 / dem=2")),
    Case("I06_gm_1e400", "1e400 in the record", gm_file("gm_big.dat", "1e400 0.1 0.2\n"),
         all_runs("validate=2 dem=2", msg=r"ground_motion\.file"), parse_report("validate=2 / dem=2")),
    Case("I07_gm_dt_zero", "record dt 0", gm_case(S("ground_motion.dt", 0)),
         runs("validate=2", validate=dict(msg=r"ground_motion\.dt")), parse_report("validate=2")),
    Case("I08_gm_dt_neg", "record dt < 0", gm_case(S("ground_motion.dt", -0.02)),
         runs("validate=2", validate=dict(msg=r"ground_motion\.dt")), parse_report("validate=2")),
    Case("I09_gm_dt_huge", "record dt 100 s", gm_case(S("ground_motion.dt", 100.0)),
         runs("validate=0 dem=0"), parse_report("validate=0 / dem=0")),
    Case("I10_gm_dt_tiny", "record dt 1e-9 s (record 7 ns long)", gm_case(S("ground_motion.dt", 1e-9)),
         runs("validate=0 dem=0"), parse_report("validate=0 / dem=0"),
         why="kept the report's 0 (SILENT there: a record shorter than one step); issue 13 does not cover it"),
    Case("I11_gm_missing_file", "record file missing", gm_case(S("ground_motion.file", "nope.dat")),
         all_runs("validate=2 dem=2", msg=r"nope\.dat"), parse_report("validate=2 / dem=2"), quick=True),
    Case("I12_gm_is_dir", "record path is a directory", gm_case(S("ground_motion.file", "subdir_gm")),
         all_runs("validate=2 dem=2", msg=r"subdir_gm"), parse_report("validate=2 / dem=2")),
    Case("I13_gm_all_zero_target_peak", "all-zero record with target_peak",
         gm_case(S("ground_motion.file", "gm_zero.dat"), drop_scale, S("ground_motion.target_peak", 1.5),
                 files_=[("gm_zero.dat", "0 0 0 0 0 0 0 0\n")]),
         all_runs("validate=2 dem=2", msg=r"ground_motion\.target_peak"), parse_report("validate=2 / dem=2"),
         quick=True),
    Case("I14_gm_direction_zero", "direction [0,0,0]", gm_case(S("ground_motion.direction", [0, 0, 0])),
         runs("validate=2", validate=dict(msg=r"ground_motion\.direction")), parse_report("validate=2")),
    Case("I15_gm_no_units", "no units", gm_case(D("ground_motion.units")),
         runs("validate=2", validate=dict(msg=r"ground_motion\.units")), parse_report("validate=2")),
    Case("I16_gm_units_bad", 'units "cm/s2"', gm_case(S("ground_motion.units", "cm/s2")),
         runs("validate=2", validate=dict(msg=r"ground_motion\.units")), parse_report("validate=2")),
    Case("I17_gm_at2_with_dt", "peer_at2 with dt",
         gm_file("gm_ok.at2", AT2_HEADER + "NPTS= 8, DT= .02 SEC\n" + GM_VALUES, fmt="peer_at2"),
         runs("validate=2", validate=dict(msg=r"ground_motion\.dt")), parse_report("validate=2")),
    Case("I18_gm_at2_bad_header", 'AT2 header "NPTS= abc"',
         gm_file("gm_bad.at2", AT2_HEADER + "NPTS= abc, DT= .005 SEC\n" + GM_VALUES, fmt="peer_at2", drop_dt=True),
         all_runs("validate=2 dem=2", msg=r"ground_motion\.file"), parse_report("validate=2 / dem=2")),
    Case("I19_gm_at2_npts_mismatch", "AT2 NPTS 1000, 3 values",
         gm_file("gm_short.at2", AT2_HEADER + "NPTS= 1000, DT= .005 SEC\n0.1 0.2 0.3\n", fmt="peer_at2",
                 drop_dt=True),
         all_runs("validate=2 dem=2", msg=r"NPTS"), parse_report("validate=2 / dem=2")),
    Case("I20_gm_tv_nonmonotone", "time_value, time goes back",
         gm_file("gm_tv.txt", "0 0\n0.05 0.1\n0.1 0.2\n0.05 0.1\n", fmt="time_value", drop_dt=True),
         all_runs("validate=2 dem=2", msg=r"ground_motion\.file"), parse_report("validate=2 / dem=2"), quick=True),
    Case("I21_gm_tv_one_col", "time_value with one column",
         gm_file("gm_tv1.txt", "0\n0.1\n0.2\n", fmt="time_value", drop_dt=True),
         runs("validate=2", validate=dict(msg=r"ground_motion\.file")), parse_report("validate=2")),
    Case("I22_gm_tv_uneven", "time_value with uneven steps",
         gm_file("gm_tv2.txt", "0 0\n0.013 0.1\n0.05 0.2\n0.1 0.0\n", fmt="time_value", drop_dt=True),
         all_runs("validate=2 dem=2", msg=r"ground_motion\.file"), parse_report("validate=2 / dem=2")),
    Case("I23_gm_tv_start_late", "time_value starting at 5 s",
         gm_file("gm_tv3.txt", "5 0\n5.02 0.1\n5.04 0.0\n", fmt="time_value", drop_dt=True),
         all_runs("validate=2 dem=2", msg=r"ground_motion\.file"), parse_report("validate=2 / dem=2")),
    Case("I24_gm_duration_neg", "duration -1", gm_case(S("ground_motion.duration", -1)),
         runs("validate=2", validate=dict(msg=r"ground_motion\.duration")), parse_report("validate=2")),
    Case("I25_gm_time_shift", "time_shift key", gm_case(S("ground_motion.time_shift", 1.0)),
         runs("validate=2", validate=dict(msg=r"ground_motion\.time_shift")), parse_report("validate=2")),
    Case("I26_gm_crlf", "CRLF line ends", gm_file("gm_crlf.dat", GM_VALUES.replace(" ", "\r\n")),
         runs("validate=0 dem=0"), parse_report("validate=0 / dem=0")),
    Case("I27_gm_comma_sep", "comma-separated values", gm_file("gm_comma.dat", GM_VALUES.replace(" ", ", ")),
         all_runs("validate=2 dem=2", msg=r"ground_motion\.file"), parse_report("validate=2 / dem=2")),
    Case("I28_gm_fortran_D", "Fortran D exponents",
         gm_file("gm_fortran.dat", "0.0D+00 0.5D-01 -0.1D+00 0.15D+00 -0.1D+00 0.5D-01 -0.2D-01 0.0D+00\n"),
         runs("validate=0 dem=0"), parse_report("validate=0 / dem=0")),
    Case("I29_gm_huge_peak", "target_peak 1e6 g", gm_case(drop_scale, S("ground_motion.target_peak", 1e6)),
         runs("validate=0 dem=3", dem=dict(msg=r"(?i)diverged|energy balance violated")), parse_report("validate=0 / dem=3"), quick=True),
    Case("I30_gm_binary", "binary record", gm_file("gm_bin.dat", bytes(range(10)) + b"\n"),
         runs("validate=2", validate=dict(msg=r"ground_motion\.file")), parse_report("validate=2")),

    # ---- J: --set ----------------------------------------------------------------------------------------
    Case("J01_set_unknown_path", "--set analysis.nonsense=3", nothing,
         [cli(2, "validate", "base_cant.json", "--set", "analysis.nonsense=3", msg=r"analysis\.nonsense")],
         {"argv": "2"}, quick=True),
    Case("J02_set_no_equals", "--set analysis.duration", nothing,
         [cli(2, "validate", "base_cant.json", "--set", "analysis.duration", msg=r"--set")], {"argv": "2"}),
    Case("J03_set_bad_index", "--set nodes[99].xyz=...", nothing,
         [cli(2, "validate", "base_cant.json", "--set", "nodes[99].xyz=[0,0,0]", msg=r"nodes\[99\]")],
         {"argv": "2"}, quick=True),
    Case("J04_set_bad_value_type", "--set materials[0].E=abc", nothing,
         [cli(2, "validate", "base_cant.json", "--set", "materials[0].E=abc", msg=r"materials\[0\]\.E")],
         {"argv": "2"}),
    Case("J05_set_nan", "--set materials[0].E=nan", nothing,
         [cli(2, "validate", "base_cant.json", "--set", "materials[0].E=nan", msg=r"materials\[0\]\.E")],
         {"argv": "2"}),
    Case("J06_set_1e400", "--set materials[0].E=1e400", nothing,
         [cli(2, "validate", "base_cant.json", "--set", "materials[0].E=1e400", msg=r"materials\[0\]\.E")],
         {"argv": "1"}, quick=True,
         why="issue 13: exit 2 like the same value in the file, naming the path"),
    Case("J07_set_negative_duration", "--set analysis.duration=-1", nothing,
         [cli(2, "validate", "base_dyn.json", "--set", "analysis.duration=-1", msg=r"analysis\.duration")],
         {"argv": "2"}),
    Case("J08_set_replace_whole_array", "--set nodes=[]", nothing,
         [cli(2, "validate", "base_cant.json", "--set", "nodes=[]", msg=r"nodes")], {"argv": "2"}),
    Case("J09_set_empty_path", "--set =3", nothing,
         [cli(2, "validate", "base_cant.json", "--set", "=3", msg=r"--set")], {"argv": "2"}),
    Case("J10_set_path_through_scalar", "--set name.x=3", nothing,
         [cli(2, "validate", "base_cant.json", "--set", "name.x=3", msg=r"name")], {"argv": "2"}),
    Case("J11_set_bad_json", '--set analysis={"type": "dynamic"', nothing,
         [cli(2, "validate", "base_cant.json", "--set", 'analysis={"type": "dynamic"', msg=r"analysis")],
         {"argv": "2"}),
    Case("J12_set_neg_index", "--set nodes[-1]...", nothing,
         [cli(2, "validate", "base_cant.json", "--set", "nodes[-1].xyz=[0,0,0]", msg=r"nodes\[-1\]")],
         {"argv": "2"}),
    Case("J13_set_dup_same_key", "--set E=1 then E=2.1e11", nothing,
         [cli(0, "validate", "base_cant.json", "--set", "materials[0].E=1", "--set", "materials[0].E=2.1e11")],
         {"argv": "0"}),
    Case("J14_set_before_model", "validate --set K=V MODEL", nothing,
         [cli(0, "validate", "--set", "materials[0].E=2e11", "base_cant.json")], {"argv": "0"}, quick=True),
    Case("J15_set_string_for_number", '--set E="210e9"', nothing,
         [cli(2, "validate", "base_cant.json", "--set", 'materials[0].E="210e9"', msg=r"materials\[0\]\.E")],
         {"argv": "2"}),
    Case("J16_set_index_on_object", "--set analysis[0]=1", nothing,
         [cli(2, "validate", "base_cant.json", "--set", "analysis[0]=1", msg=r"analysis")], {"argv": "2"}),
    Case("J17_set_dt_far_above", "--set analysis.dt=0.01 (1500 x stable)", nothing,
         [cli(3, "dem", "base_dyn.json", "--set", "analysis.dt=0.01", "-o", "{out}", msg=r"(?i)stable")],
         {"argv": "3"}, quick=True),
    Case("J18_set_duration_zero", "--set analysis.duration=0", nothing,
         [cli(2, "dem", "base_dyn.json", "--set", "analysis.duration=0", "-o", "{out}", msg=r"analysis\.duration")],
         {"argv": "2"}),
    Case("J19_set_units_after", '--set units={"length":"mm"}', nothing,
         [cli(0, "validate", "base_cant.json", "--set", 'units={"length":"mm"}')], {"argv": "0"}),

    # ---- K: files, folders, CLI --------------------------------------------------------------------------
    Case("K01_missing_model", "model file missing", nothing,
         [cli(2, "dem", "does_not_exist.json", "-o", "{out}", msg=r"does_not_exist")], {"argv": "2"}, quick=True),
    Case("K02_model_is_dir", "model path is a directory", nothing,
         [cli(2, "dem", "subdir_gm", "-o", "{out}", msg=r"(?i)directory")], {"argv": "2"}),
    Case("K03_model_devnull", "/dev/null as model", nothing, [cli(2, "validate", "/dev/null", msg=r"/dev/null")],
         {"argv": "2"}),
    Case("K04_model_stdin_dash", 'model "-"', nothing, [cli(2, "validate", "-")], {"argv": "2"}),
    Case("K05_out_is_file", "-o names a file", text_file("K05_out_is_file", "not a folder\n"),
         [cli(1, "dem", "base_cant.json", "-o", "K05_out_is_file", msg=r"(?i)not a directory")], {"argv": "1"},
         quick=True),
    Case("K06_out_under_file", "-o FILE/sub", text_file("K06_file", "not a folder\n"),
         [cli(1, "dem", "base_cant.json", "-o", "K06_file/sub", msg=r"(?i)not a directory")], {"argv": "1"}),
    Case("K07_out_proc", "-o under /proc", nothing,
         [cli(1, "dem", "base_cant.json", "-o", "/proc/memdem_out", msg=r"/proc/memdem_out")], {"argv": "1"}),
    Case("K08_out_sys", "-o under /sys", nothing,
         [cli(1, "dem", "base_cant.json", "-o", "/sys/memdem_out", msg=r"/sys/memdem_out")], {"argv": "1"}),
    Case("K09_out_dem_is_file", "OUT/dem exists as a file",
         lambda ctx, case: ctx.write_bytes(os.path.join(ctx.case_out(case), "dem"), b"a file\n"),
         [cli(1, "dem", "base_cant.json", "-o", "{caseout}", msg=r"(?i)not a directory")], {"argv": "1"}),
    Case("K10_compare_ref_missing", "compare --reference missing file", nothing,
         [cli(2, "compare", "base_cant.json", "--reference", "nope.references.json", "--no-plots", "-o", "{out}",
              msg=r"nope\.references\.json")], {"argv": "2"}),
    Case("K11_compare_ref_bad", "reference spec with unknown key", text_file("K11_bad_ref.json", '{"tables": []}\n'),
         [cli(2, "compare", "base_cant.json", "--reference", "K11_bad_ref.json", "--no-plots", "-o", "{out}",
              msg=r"tables")], {"argv": "2"}),
    Case("K12_modal_n0", "modal -n 0", nothing,
         [cli(2, "modal", "base_cant.json", "-n", "0", "-o", "{out}", msg=r"--modes", msg_not=LONG_NUMBER,
              why="issue 13: numbers in messages with 6 significant digits (a 309-digit bound today)")],
         {"argv": "2"}, quick=True),
    Case("K13_threads_huge", "--threads 1000", nothing,
         [cli(0, "dem", "base_cant.json", "--threads", "1000", "-o", "{out}")], {"argv": "0"}),
    Case("K14_threads_neg", "--threads -1", nothing,
         [cli(2, "dem", "base_cant.json", "--threads", "-1", "-o", "{out}", msg=r"--threads", msg_not=LONG_NUMBER,
              why="as K12")], {"argv": "2"}),
    Case("K15_dem_on_modal", "dem on a modal model", nothing,
         [cli(2, "dem", "base_modal.json", "-o", "{out}", msg=r"analysis\.type")], {"argv": "2"}),
    Case("K16_unknown_subcommand", "memdem run MODEL", nothing,
         [cli(2, "run", "base_cant.json", msg=r"\brun\b",
              why="issue 13: an unknown subcommand is named as such ('A subcommand is required' today)")],
         {"argv": "2"}, quick=True),
    Case("K17_unknown_option", "--frobnicate", nothing,
         [cli(2, "dem", "base_cant.json", "--frobnicate", "-o", "{out}", msg=r"--frobnicate")], {"argv": "2"}, quick=True),
    Case("K18_two_models", "two MODEL arguments", nothing,
         [cli(2, "dem", "base_cant.json", "base_cant.json", "-o", "{out}", msg=r"base_cant\.json")], {"argv": "2"}),
    Case("K19_compare_modal_model", "compare on a modal model", nothing,
         [cli(2, "compare", "base_modal.json", "--no-plots", "-o", "{out}", msg=r"analysis\.type")], {"argv": "2"}),
    Case("K20_model_symlink_loop", "self-referencing symlink", lambda ctx, case: ctx.symlink("loop.json", "loop.json"),
         [cli(2, "validate", "loop.json", msg=r"loop\.json")], {"argv": "2"}),

    # ---- L: converge study files -------------------------------------------------------------------------
    Case("L01_study_missing_model", "study names a missing model", study(S("model", "nope_model.json")),
         [Run("converge", 2, msg=r"(?i)model file")], {"converge": "2"}),
    Case("L02_study_bad_parameter", 'parameter "mesh_size"', study(S("parameter", "mesh_size")),
         [Run("converge", 2, msg=r"parameter")], {"converge": "2"}, quick=True),
    Case("L03_study_levels_empty", "levels []", study(S("levels", [])),
         [Run("converge", 2, msg=r"levels")], {"converge": "2"}),
    Case("L04_study_levels_bad", "levels [1, 0]", study(S("levels", [1, 0])),
         [Run("converge", 2, msg=r"levels\[0\]")], {"converge": "2"}),
    Case("L05_study_unknown_key", "unknown key", study(S("colour", "red")),
         [Run("converge", 2, msg=r"colour")], {"converge": "2"}),
    Case("L06_study_bad_station", 'station "nosuch"', study(S("station", "nosuch")),
         [Run("converge", 2, msg=r"station")], {"converge": "2"}),
    Case("L07_study_schema", "schema memdem-study/9", study(S("schema", "memdem-study/9")),
         [Run("converge", 2, msg=r"schema")], {"converge": "2"}, quick=True),
    Case("L08_study_solver_bad", 'solver "abaqus"', study(S("solvers", ["abaqus"])),
         [Run("converge", 2, msg=r"solvers")], {"converge": "2"}),
    Case("L09_study_ref_col_missing", "reference column x_mm missing", study(S("reference.x", "x_mm")),
         [Run("converge", 2, msg=r"x_mm")], {"converge": "2"}),
    Case("L10_study_levels_single", "one level", study(S("levels", [6])),
         [Run("converge", 2, msg=r"levels")], {"converge": "2"}),
    Case("L11_study_levels_dup", "duplicate levels", study(S("levels", [6, 11, 11])),
         [Run("converge", 2, msg=r"levels")], {"converge": "2"}),
    Case("L12_study_truncated", "truncated study JSON",
         lambda ctx, case: ctx.write_bytes("trunc_study.json",
                                           json.dumps(ctx.base["study"]).encode()[:36]),
         [cli(2, "converge", "trunc_study.json", "-o", "{out}", msg=r"trunc_study\.json")], {"argv": "2"}),

    # ---- M: huge values in messages, free-free modal -----------------------------------------------------
    Case("M01_huge_value_in_message", "materials = a 200000-key object",
         model("cant", S("materials", {"x%d" % i: [i, i, i] for i in range(200000)})),
         runs("validate=2", validate=dict(msg=r"materials")), parse_report("validate=2"), quick=True),
    Case("M02_huge_array_in_message", "xyz = 300000 numbers", model("cant", S("nodes[0].xyz", list(range(300000)))),
         runs("validate=2", validate=dict(msg=r"nodes\[0\]\.xyz")), parse_report("validate=2")),
    Case("M03_modal_free_free", "modal without supports", model("modal", S("supports", [])),
         runs("validate=0 fem=0"), parse_report("validate=0 / fem=0"), quick=True),

    # ---- X: not rows of Part 2, but issue 13 items the report found elsewhere (Part 1 and the friction list)
    Case("X01_quiet_after_subcommand", "-q after the subcommand (report: 'memdem dem M -q' is 'not expected')",
         nothing, [cli(0, "dem", "base_cant.json", "-q", "-o", "{out}")], {"argv": "2"}, extra=True, quick=True,
         why="issue 13: global options (-q, -v) accepted after the subcommand"),
    Case("X02_set_not_greedy", "dem --set K=V MODEL -o OUT (report: 'MODEL is required')", nothing,
         [cli(0, "dem", "--set", "materials[0].E=2e11", "base_cant.json", "-o", "{out}")], {"argv": "2"},
         extra=True, quick=True, why="issue 13: --set not greedy over the positional model"),
    Case("X03_version", "memdem --version", nothing, [cli(0, "--version", msg=r"\d+\.\d+")], {},
         extra=True, quick=True, why="issue 13: --version"),
    Case("X04_compare_outside_expectation", "compare on a cantilever whose DEM stops at a residual of 0.5 "
         "(static_tolerance 0.5): far outside the matched-mode expectation C2 <= 1e-3",
         model("cant", S("analysis.dem", {"static_tolerance": 0.5})),
         [Run("compare", 4, msg=r"(?i)exceeds|outside|FLAG")], {}, extra=True, quick=True,
         why="issue 13 (1.5): compare exits non-zero, documented as 4, when the agreement is outside its "
             "stated expectation"),
]


# --------------------------------------------------------------------------------------------------------------
# Running

class Context:
    def __init__(self, args):
        self.args = args
        self.memdem = str(Path(args.memdem).resolve())
        self.scratch = Path(args.scratch).resolve()
        self.cases = self.scratch / "cases"
        self.out = self.scratch / "out"
        self.env = dict(os.environ)
        self.env["OMP_NUM_THREADS"] = str(args.threads_per_run)
        self.env.setdefault("MEMDEM_DATA_PATH", str(SOURCE_DIR.parent / "shared" / "data" / "ground_motions"))
        self.heavy = threading.Semaphore(1)  # memory-heavy runs one at a time
        self.base = {}
        self.cant_text = ""

    def write_bytes(self, name, data):
        p = self.cases / name if not os.path.isabs(name) else Path(name)
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(data)

    def write_json(self, name, doc):
        self.write_bytes(name, (json.dumps(doc, indent=1, ensure_ascii=False) + "\n").encode())

    def symlink(self, name, target):
        p = self.cases / name
        if p.is_symlink() or p.exists():
            p.unlink()
        os.symlink(target, p)

    def case_out(self, case):
        p = self.out / case.id
        p.mkdir(parents=True, exist_ok=True)
        return str(p)

    def prepare(self):
        """The base models of the report's harness, written into the scratch folder."""
        marker = self.scratch / ".redteam-scratch"
        if self.scratch.exists():
            if any(self.scratch.iterdir()) and not marker.exists():
                print("redteam: %s exists and is not a scratch folder of this script (no %s): not deleting "
                      "it; give another --scratch" % (self.scratch, marker.name), file=sys.stderr)
                raise SystemExit(2)
            shutil.rmtree(self.scratch)
        self.cases.mkdir(parents=True)
        marker.write_text("made by tests/redteam/redteam.py; deleted at its next run\n")
        self.out.mkdir(parents=True)
        models = SOURCE_DIR / "data" / "models"
        self.cant_text = (models / "cantilever.json").read_text()
        cant = json.loads(self.cant_text)
        dyn = copy.deepcopy(cant)
        dyn["analysis"] = {"type": "dynamic", "duration": 0.01, "dt": "auto", "output_interval": 0.0005}
        modal = copy.deepcopy(cant)
        modal["analysis"] = {"type": "modal", "n_modes": 4}
        bend = json.loads((models / "bend45_dynamic.json").read_text())
        bend["analysis"]["duration"] = 0.02  # the report's F cases: a 0.02 s run (1073 steps)
        st = json.loads((SOURCE_DIR / "data" / "studies" / "bend45_particles.json").read_text())
        st["model"] = str(models / "bend45_static.json")
        st["reference"]["file"] = str(SOURCE_DIR / "data" / "references" / "bend45_continuum.csv")
        self.base.update(cant=cant, dyn=dyn, modal=modal, bend=bend, study=st)
        self.write_json("base_cant.json", cant)
        self.write_json("base_dyn.json", dyn)
        self.write_json("base_modal.json", modal)
        (self.cases / "subdir_gm").mkdir()
        self.write_bytes("gm_ok.dat", GM_VALUES.encode())
        # The frame of the ground-motion cases, made as the red team made it: by memdem generate.
        argv = [self.memdem, "generate", "frame", "--bays-x", "1", "--bays-y", "1", "--storeys", "1",
                "--analysis", "dynamic", "--duration", "0.2", "--ground-motion", "gm_ok.dat", "--gm-dt", "0.02",
                "--gm-units", "g", "-o", "base_frame.json"]
        p = subprocess.run(argv, cwd=self.cases, env=self.env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           stdin=subprocess.DEVNULL, timeout=120)
        if p.returncode != 0:
            print("warning: cannot generate the frame of the I cases (%s): %s" %
                  (p.returncode, p.stdout.decode(errors="replace")[-500:]), file=sys.stderr)
            self.base["frame"] = None
        else:
            self.base["frame"] = json.loads((self.cases / "base_frame.json").read_text())


def run_process(ctx, argv, cwd, timeout, logbase, prlimit=False, env=None):
    """Runs argv in its own process group; kills the group at the time limit. Returns a dict."""
    if prlimit:
        argv = ["prlimit", "--as=%d" % ADDRESS_SPACE_LIMIT, "--"] + argv
    out_path, err_path = logbase + ".out", logbase + ".err"
    t0 = time.monotonic()
    with open(out_path, "wb") as fo, open(err_path, "wb") as fe:
        p = subprocess.Popen(argv, cwd=cwd, env=env or ctx.env, stdout=fo, stderr=fe, stdin=subprocess.DEVNULL,
                             start_new_session=True)
        timed_out = False
        try:
            rc = p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            timed_out = True
            kill_group(p)
            rc = p.wait()
    elapsed = time.monotonic() - t0
    return {"rc": rc, "timed_out": timed_out, "elapsed": elapsed, "out": read_log(out_path),
            "err": read_log(err_path)}


def kill_group(p, sig=signal.SIGKILL):
    try:
        os.killpg(p.pid, sig)
    except ProcessLookupError:
        pass


def read_log(path, head=1 << 20, tail=1 << 16):
    size = os.path.getsize(path)
    with open(path, "rb") as f:
        if size <= head + tail:
            data = f.read()
        else:
            data = f.read(head) + b"\n[...]\n"
            f.seek(size - tail)
            data += f.read()
    return data.decode("utf-8", errors="replace")


LOG_LINE = re.compile(r"^\[\d\d:\d\d:\d\d\.\d+\] (info|debug)\b")


def excerpt(res, scratch):
    """The first informative line: the first stderr line that is not an info log line, else stdout's last."""
    lines = [l for l in res["err"].splitlines() if l.strip() and not LOG_LINE.match(l)]
    if not lines:
        lines = [l for l in res["out"].splitlines() if l.strip()][-1:]
    text = lines[0] if lines else ""
    text = text.replace(str(scratch) + "/", "")
    return text[:160] + ("..." if len(text) > 160 else "")


def status_text(res):
    if res["timed_out"]:
        return "TIMEOUT"
    return str(res["rc"])


def classify(run, res):
    """(class, note) of one run of a case."""
    text = res["out"] + "\n" + res["err"]
    rc = res["rc"]
    limit = default_timeout(run)
    if res["timed_out"]:
        if run.prompt:  # a case the issue wants answered promptly, far past its bound
            return "SLOW", "not done at the %g s limit (> %g s)" % (limit, run.prompt)
        if run.progress:
            if re.search(run.progress, text):
                return "OK", "still running at the %g s limit, progress shown (long by nature)" % limit
            return "MESSAGE", "still running at the %g s limit without a progress line" % limit
        return "HANG", "killed at the %g s limit" % limit
    if rc < 0:
        return "CRASH", "killed by %s" % signal_name(-rc)
    if rc in (128 + signal.SIGSEGV, 128 + signal.SIGABRT, 128 + signal.SIGBUS, 128 + signal.SIGFPE,
              128 + signal.SIGILL):
        return "CRASH", "status %d (%s)" % (rc, signal_name(rc - 128))
    if rc != run.expect:
        return "WRONG EXIT", "exit %d, expected %d" % (rc, run.expect)
    if run.msg and not re.search(run.msg, text):
        return "MESSAGE", "output does not match /%s/" % run.msg
    if run.msg_not and re.search(run.msg_not, text):
        return "MESSAGE", "output matches the unwanted /%s/" % run.msg_not
    if run.prompt and res["elapsed"] > run.prompt:
        return "SLOW", "right status after %.1f s (> %g s)" % (res["elapsed"], run.prompt)
    return "OK", ""


def signal_name(n):
    try:
        return signal.Signals(n).name
    except ValueError:
        return "signal %d" % n


def default_timeout(run):
    if run.timeout:
        return run.timeout
    return 30 if run.cmd == "validate" else 60


def build_argv(ctx, case, run, out):
    f = run.file or case.id + ".json"
    if run.cmd == "argv":
        subst = {"{out}": out, "{case}": case.id + ".json", "{caseout}": str(ctx.out / case.id)}
        return [ctx.memdem] + [subst.get(a, a) for a in run.argv]
    if run.cmd == "validate":
        return [ctx.memdem, "validate", f] + run.sets
    if run.cmd in ("dem", "fem", "modal"):
        return [ctx.memdem, run.cmd, f, "-o", out] + run.sets
    if run.cmd == "compare":
        return [ctx.memdem, "compare", f, "-o", out, "--no-plots"] + run.sets
    if run.cmd == "converge":
        return [ctx.memdem, "converge", f, "--no-plots", "-o", out]
    raise ValueError(run.cmd)


def run_case(ctx, case):
    """Writes the case's files and runs its commands in order. Returns a list of result dicts."""
    results = []
    try:
        if case.id.startswith("I") and ctx.base.get("frame") is None:
            raise RuntimeError("the base frame could not be generated")
        case.make(ctx, case)
    except Exception as e:  # a harness problem, reported as such for every run of the case
        for run in case.runs:
            results.append(result_row(ctx, case, run, None, "ERROR", "cannot build the case: %s" % e, ""))
        return results
    caseout = Path(ctx.case_out(case))
    for run in case.runs:
        out = str(caseout / run.label)
        argv = build_argv(ctx, case, run, out)
        timeout = default_timeout(run)
        logbase = str(caseout / (run.label + ".log"))
        if run.prlimit:
            with ctx.heavy:
                res = run_process(ctx, argv, str(ctx.cases), timeout, logbase, prlimit=True)
        else:
            res = run_process(ctx, argv, str(ctx.cases), timeout, logbase)
        cls, note = classify(run, res)
        results.append(result_row(ctx, case, run, res, cls, note, " ".join(shorten(ctx, a) for a in argv)))
    return results


def shorten(ctx, a):
    a = a.replace(str(ctx.out) + "/", "out/").replace(ctx.memdem, "memdem").replace(str(ctx.cases) + "/", "")
    return a.replace(str(ctx.scratch) + "/", "scratch/").replace(str(SOURCE_DIR) + "/", "")


def result_row(ctx, case, run, res, cls, note, cmdline):
    reported = case.report.get(run.label)
    got = status_text(res) if res else "-"
    if res and not res["timed_out"] and res["rc"] < 0:
        got = str(res["rc"])  # a signal, as Python reports it (-11 = SIGSEGV); the report wrote 139 / 134
    return {"case": case.id, "run": run.label, "command": cmdline, "expected": run.expect,
            "expected_note": (("long by nature: progress line by %g s" % default_timeout(run)) if run.progress
                              else ("within %g s" % run.prompt) if run.prompt else ""),
            "status": got, "seconds": round(res["elapsed"], 2) if res else None, "class": cls, "note": note,
            "message": excerpt(res, ctx.scratch) if res else "", "report_status": reported,
            "seconds_limit": default_timeout(run),
            "agrees_with_report": same_status(got, reported), "why": run.why or case.why or "",
            "stopped_by_design": bool(res and res["timed_out"] and (run.progress or run.prompt)),
            "extra": case.extra}


def same_status(got, reported):
    """Does our observation match the report's? Signals: the report wrote 139 / 134 (shell) or -11 (Python)."""
    if reported is None:
        return None
    norm = {"139": "-11", "134": "-6"}
    return norm.get(got, got) == norm.get(reported, reported)


# --------------------------------------------------------------------------------------------------------------
# Faults (Part 3)

def wait_for(pred, timeout, step=0.1):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if pred():
            return True
        time.sleep(step)
    return False


def csv_whole(path):
    """(ok, note, rows, times) of a CSV history: every row has the header's field count, numbers only, ends
    with a newline."""
    try:
        data = Path(path).read_bytes()
    except OSError as e:
        return False, "cannot read %s: %s" % (Path(path).name, e), 0, []
    if not data:
        return False, "%s is empty" % Path(path).name, 0, []
    if not data.endswith(b"\n"):
        return False, "%s ends in a truncated row" % Path(path).name, 0, []
    rows = list(csv.reader(io.StringIO(data.decode("utf-8", errors="replace"))))
    header, body = rows[0], rows[1:]
    times = []
    for i, r in enumerate(body):
        if len(r) != len(header):
            return False, "%s row %d has %d fields, header %d" % (Path(path).name, i + 2, len(r), len(header)), \
                len(body), times
        try:
            vals = [float(x) for x in r]
        except ValueError:
            return False, "%s row %d is not numeric" % (Path(path).name, i + 2), len(body), times
        times.append(vals[0])
    return True, "", len(body), times


def load_json(path):
    try:
        return json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None


TIME_KEY = re.compile(r"(?i)(time|^t_|_t$|^t$)")
NOT_TIME_KEY = re.compile(r"(?i)wall|cpu|elapsed|duration|interval|^dt|_dt|dt_|seconds_per|eta")


def time_reached(summary, t_min, t_max):
    """A number in the summary that can be the time reached: key like *time*, value in [t_min, t_max]."""
    found = []

    def walk(x, key=""):
        if isinstance(x, dict):
            for k, v in x.items():
                walk(v, k)
        elif isinstance(x, (int, float)) and not isinstance(x, bool):
            if TIME_KEY.search(key) and not NOT_TIME_KEY.search(key) and t_min <= x <= t_max:
                found.append((key, x))
    walk(summary)
    return found


def interrupted_checks(run_dir, csvs, duration, out_dt):
    """What issue 13 asks of an interrupted run's folder: whole CSV rows, summary 'interrupted' + time."""
    problems, notes = [], []
    t_last = 0.0
    for name in csvs:
        ok, note, n, times = csv_whole(run_dir / name)
        if not ok:
            problems.append(note)
        else:
            notes.append("%s: %d whole rows to t = %.4g s" % (name, n, times[-1] if times else 0))
            if name == "history.csv" and times:
                t_last = times[-1]
    s = load_json(run_dir / "summary.json")
    if s is None:
        problems.append("no summary.json")
    else:
        if s.get("status") != "interrupted":
            problems.append('summary status "%s", expected "interrupted"' % s.get("status"))
        t = time_reached(s, max(0.0, t_last - 2 * out_dt), duration)
        if not t:
            problems.append("summary.json holds no time reached (>= %.4g s)" % max(0.0, t_last - 2 * out_dt))
        else:
            notes.append("summary %s = %s" % t[0])
    return problems, notes


class Faults:
    def __init__(self, ctx):
        self.ctx = ctx
        self.models = SOURCE_DIR / "data" / "models"
        self.dir = ctx.scratch / "faults"
        self.dir.mkdir(parents=True, exist_ok=True)
        self.results = []

    def add(self, fid, what, command, expected, observed, cls, note):
        self.results.append({"fault": fid, "what": what, "command": command, "expected": expected,
                             "observed": observed, "class": cls, "note": note})
        print("  %-26s %-12s %s" % (fid, cls, note[:150]), flush=True)

    def popen(self, argv, logname, env=None):
        f = open(self.dir / (logname + ".log"), "wb")
        p = subprocess.Popen([self.ctx.memdem] + argv, cwd=str(self.dir), env=env or self.ctx.env, stdout=f,
                             stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, start_new_session=True)
        p.logfile = f
        return p

    def finish(self, p, timeout):
        try:
            rc = p.wait(timeout=timeout)
            hung = False
        except subprocess.TimeoutExpired:
            kill_group(p)
            rc = p.wait()
            hung = True
        p.logfile.close()
        return rc, hung

    def log(self, logname):
        return (self.dir / (logname + ".log")).read_text(errors="replace")

    # -- SIGINT / SIGTERM during a dynamic run ---------------------------------------------------------
    def signal_run(self, fid, solver, sig, model, sets, duration, out_dt, csvs, rows_before=3):
        out = self.dir / fid
        argv = [solver, str(model)] + sum((["--set", s] for s in sets), []) + ["-o", str(out)]
        p = self.popen(argv, fid)
        hist = out / solver / "history.csv"
        # (stop waiting as soon as the run ended: a model it refused writes no rows)
        started = wait_for(lambda: p.poll() is not None or
                           (hist.exists() and hist.read_bytes().count(b"\n") >= rows_before + 1), 180)
        time.sleep(1.0)
        if p.poll() is not None:
            self.finish(p, 1)
            self.add(fid, "%s during a %s run" % (sig.name, solver), " ".join(argv), "",
                     "exit %s before the signal" % p.returncode, "SKIPPED",
                     "the run ended before it could be interrupted (started=%s)" % started)
            return
        kill_group(p, sig)
        rc, hung = self.finish(p, 60)
        expected = 128 + sig
        cmd = "memdem " + " ".join(shorten(self.ctx, a) for a in argv) + \
            " (%s once history.csv has %d rows, + 1 s)" % (sig.name, rows_before)
        if hung:
            self.add(fid, "%s during a %s run" % (sig.name, solver), cmd, "exit %d" % expected,
                     "still running 60 s after %s" % sig.name, "HANG", "")
            return
        observed = "exit %d" % rc if rc >= 0 else "killed by %s" % signal_name(-rc)
        problems, notes = interrupted_checks(out / solver, csvs, duration, out_dt)
        if rc not in (expected, -sig):
            cls = "CRASH" if rc < 0 else "WRONG EXIT"
            problems.insert(0, observed)
        else:
            cls = "WRONG OUTPUT" if problems else "OK"
            if rc == -sig:
                notes.append("no handler: the process died of the signal")
        self.add(fid, "%s during a %s run" % (sig.name, solver), cmd,
                 'exit %d, summary.json "interrupted" with the time reached, whole CSV rows' % expected, observed,
                 cls, "; ".join(problems + notes))

    def signals(self):
        frame = self.models / "frame6_elcentro.json"
        dome = self.models / "k6_dome_impact.json"
        self.signal_run("sigint_dem", "dem", signal.SIGINT, frame, [], 12.0, 0.01, ["history.csv"])
        self.signal_run("sigterm_dem", "dem", signal.SIGTERM, frame, [], 12.0, 0.01, ["history.csv"])
        self.signal_run("sigint_fem", "fem", signal.SIGINT, dome, ["analysis.duration=0.02"], 0.02, 1e-4,
                        ["history.csv", "energy.csv"])
        self.signal_run("sigterm_fem", "fem", signal.SIGTERM, dome, ["analysis.duration=0.02"], 0.02, 1e-4,
                        ["history.csv", "energy.csv"])

    # -- an interrupted re-run into a folder holding a finished run ------------------------------------
    def rerun(self):
        fid = "rerun_interrupted"
        frame = self.models / "frame6_elcentro.json"
        out = self.dir / fid
        p = self.popen(["dem", str(frame), "--set", "analysis.duration=0.5", "-o", str(out)], fid + "_first")
        rc, hung = self.finish(p, 180)
        s = load_json(out / "dem" / "summary.json")
        if rc != 0 or not s or s.get("status") != "ok":
            self.add(fid, "interrupted re-run into a finished run's folder", "", "", "first run exit %s" % rc,
                     "SKIPPED", "the first run did not finish with status ok")
            return
        hist = out / "dem" / "history.csv"
        t_start = time.time_ns()
        p = self.popen(["dem", str(frame), "-o", str(out)], fid)

        def rewritten():
            try:
                return hist.stat().st_mtime_ns > t_start and hist.stat().st_size > 0
            except OSError:
                return False
        wait_for(rewritten, 180)
        time.sleep(2.0)
        kill_group(p, signal.SIGINT)
        rc, hung = self.finish(p, 60)
        s = load_json(out / "dem" / "summary.json")
        ok, note, n, times = csv_whole(hist)
        problems = []
        if hung:
            problems.append("still running 60 s after SIGINT")
        if s is not None and s.get("status") == "ok":
            problems.append('a stale summary "status": "ok" (%s steps) beside the new partial history (%d rows '
                            'to t = %.3g s)' % (s.get("steps", "?"), n, times[-1] if times else 0))
        if not ok:
            problems.append(note)
        observed = ("exit %d" % rc if rc >= 0 else "killed by %s" % signal_name(-rc)) + \
            ("; summary status %s" % (s.get("status") if s else "absent"))
        self.add(fid, "interrupted re-run into a finished run's folder",
                 "memdem dem frame6_elcentro.json -o OUT (OUT holds a finished 0.5 s run), SIGINT after 2 s",
                 "no stale \"ok\" summary beside the new partial history", observed,
                 "HANG" if hung else ("WRONG OUTPUT" if problems else "OK"), "; ".join(problems))

    # -- two writers into one folder -------------------------------------------------------------------
    def concurrent(self):
        fid = "two_writers"
        frame = self.models / "frame6_elcentro.json"
        out = self.dir / fid
        a = self.popen(["dem", str(frame), "--set", "analysis.duration=3", "-o", str(out)], fid + "_A")
        hist = out / "dem" / "history.csv"
        wait_for(lambda: a.poll() is not None or (hist.exists() and hist.stat().st_size > 0), 180)
        b = self.popen(["dem", str(frame), "--set", "analysis.duration=3", "--set", "damping.alpha=0", "-o",
                        str(out)], fid + "_B")
        rb, hb = self.finish(b, 240)
        ra, ha = self.finish(a, 240)
        cmd = "two `memdem dem frame6_elcentro.json --set analysis.duration=3 -o OUT` at once (B: damping.alpha=0)"
        expected = "B refuses (non-zero, clear message) or each run owns its folder; no mixed files"
        observed = "A exit %s, B exit %s" % (ra, rb)
        if ha or hb:
            self.add(fid, "two writers, one folder", cmd, expected, observed, "HANG", "")
            return
        if ra < 0 or rb < 0:
            self.add(fid, "two writers, one folder", cmd, expected, observed, "CRASH", "")
            return
        histories = sorted(out.rglob("history.csv"))
        problems = []
        for h in histories:
            ok, note, n, times = csv_whole(h)
            if not ok:
                problems.append("%s: %s" % (h.relative_to(out), note))
            elif any(t2 <= t1 for t1, t2 in zip(times, times[1:])):
                problems.append("%s: time not increasing (rows of two runs)" % h.relative_to(out))
        refused = [(n, r, self.log(fid + "_" + n)) for n, r in (("A", ra), ("B", rb)) if r != 0]
        if len(refused) == 1 and re.search(LOCKED, refused[0][2]):
            cls = "WRONG OUTPUT" if problems else "OK"
            note = "%s refused: %s" % (refused[0][0], last_line(refused[0][2]))
        elif not refused and len(histories) >= 2:
            cls = "WRONG OUTPUT" if problems else "OK"
            note = "each run wrote its own history (%d)" % len(histories)
        elif not refused:
            cls = "WRONG OUTPUT"
            problems.insert(0, "both exit 0 into one folder (no lock)")
            note = ""
        else:
            cls = "WRONG EXIT"
            note = "refusals: " + "; ".join("%s exit %d: %s" % (n, r, last_line(t)) for n, r, t in refused)
        self.add(fid, "two writers, one folder", cmd, expected, observed, cls, "; ".join(problems + [note]).strip("; "))

    # -- 1 vs 2 threads --------------------------------------------------------------------------------
    def threads(self):
        fid = "threads_1_vs_2"
        dome = self.models / "k6_dome_impact.json"
        outs = []
        for n in (1, 2):
            env = dict(self.ctx.env)
            env["OMP_NUM_THREADS"] = str(n)
            out = self.dir / ("%s_%d" % (fid, n))
            p = self.popen(["dem", str(dome), "--set", "analysis.duration=0.005", "-o", str(out)],
                           "%s_%d" % (fid, n), env=env)
            rc, hung = self.finish(p, 600)
            if hung or rc != 0:
                self.add(fid, "1 vs 2 threads, k6_dome_impact 0.005 s", "", "bit-identical history.csv",
                         "%d threads: %s" % (n, "hung" if hung else "exit %d" % rc),
                         "HANG" if hung else ("CRASH" if rc < 0 else "WRONG EXIT"), "")
                return
            outs.append(out / "dem" / "history.csv")
        a, b = outs[0].read_bytes(), outs[1].read_bytes()
        same = a == b
        note = "identical (%d bytes)" % len(a) if same else "histories differ (%s)" % first_difference(a, b)
        self.add(fid, "1 vs 2 threads, k6_dome_impact 0.005 s",
                 "OMP_NUM_THREADS=1 / 2 memdem dem k6_dome_impact.json --set analysis.duration=0.005",
                 "bit-identical history.csv", "identical" if same else "different",
                 "OK" if same else "WRONG OUTPUT", note)
        # Issue 13 (1.4): the resolved Rayleigh coefficients and the thread count are in the summary, so that
        # the run can be repeated exactly from its outputs.
        missing = []
        for n, out in zip((1, 2), outs):
            keys = summary_keys(load_json(out.parent / "summary.json") or {})
            for what, pattern in (("alpha", r"(?i)alpha"), ("beta", r"(?i)beta"), ("thread count", r"(?i)thread")):
                if not any(re.search(pattern, k) for k in keys):
                    missing.append("OMP_NUM_THREADS=%d: no %s" % (n, what))
        self.add("threads_summary", "resolved damping and thread count recorded (omega0 \"auto\")",
                 "the same two runs: dem/summary.json", "alpha, beta and the thread count in summary.json",
                 "missing: %d" % len(missing), "WRONG OUTPUT" if missing else "OK", "; ".join(missing))

    # -- modal into a folder holding a dynamic FEM run; a run without VTK after one with VTK -----------
    def stale_outputs(self):
        fid = "modal_after_fem"
        out = self.dir / fid
        p = self.popen(["fem", str(self.ctx.cases / "base_dyn.json"), "-o", str(out)], fid + "_fem")
        rc1, _ = self.finish(p, 120)
        p = self.popen(["modal", str(self.ctx.cases / "base_dyn.json"), "-o", str(out)], fid + "_modal")
        rc2, _ = self.finish(p, 120)
        s = load_json(out / "fem" / "summary.json")
        problems = []
        if (out / "fem" / "history.csv").exists() and s is not None and (s.get("analysis") == "modal" or "modal" in s):
            problems.append("fem/summary.json is now the modal summary, beside the dynamic history.csv")
        if rc1 != 0 or rc2 != 0:
            cls = "WRONG EXIT"
            problems.insert(0, "fem exit %d, modal exit %d" % (rc1, rc2))
        else:
            cls = "WRONG OUTPUT" if problems else "OK"
        self.add(fid, "modal -o OUT after fem -o OUT (dynamic)", "memdem fem base_dyn.json -o OUT; memdem modal "
                 "base_dyn.json -o OUT", "modal writes its own summary; no modal summary beside a dynamic history",
                 "exit %d / %d" % (rc1, rc2), cls, "; ".join(problems))

        fid = "stale_vtk"
        out = self.dir / fid
        p = self.popen(["dem", str(self.ctx.cases / "base_cant.json"), "--set", "output.vtk_interval=1", "-o",
                        str(out)], fid + "_1")
        rc1, _ = self.finish(p, 120)
        p = self.popen(["dem", str(self.ctx.cases / "base_cant.json"), "-o", str(out)], fid + "_2")
        rc2, _ = self.finish(p, 120)
        had = (out / "dem" / "series.pvd").exists()
        problems = []
        if rc1 != 0:
            cls, problems = "SKIPPED", ["the VTK run failed (exit %d)" % rc1]
        elif rc2 == 0 and had:
            cls, problems = "WRONG OUTPUT", ["an earlier run's series.pvd stays beside the new run's outputs"]
        elif rc2 != 0 and not re.search(r"(?i)stale|earlier|previous|exist", self.log(fid + "_2")):
            cls, problems = "WRONG EXIT", ["second run exit %d without naming the stale files" % rc2]
        else:
            cls = "OK"
        self.add(fid, "a run without VTK into a folder with an earlier VTK series",
                 "memdem dem base_cant.json --set output.vtk_interval=1 -o OUT; memdem dem base_cant.json -o OUT",
                 "stale series.pvd / vtk/ cleared, or the run refused", "exit %d / %d" % (rc1, rc2), cls,
                 "; ".join(problems))

    # -- read-only folder and full disk (tmpfs mounts need root) --------------------------------------
    def mount(self, where, options):
        where.mkdir(parents=True, exist_ok=True)
        p = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(where)], stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        return p.returncode == 0, p.stdout.decode(errors="replace").strip()

    def umount(self, where):
        if subprocess.run(["umount", str(where)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode:
            subprocess.run(["umount", "-l", str(where)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    def readonly(self):
        ro = self.dir / "ro"
        mounted = False
        if os.geteuid() == 0:
            mounted, why = self.mount(ro, "ro,size=64k")
            if not mounted:
                for fid in ("readonly_dem", "readonly_fem", "readonly_generate"):
                    self.add(fid, "read-only output folder", "", "exit 1, clear message", "", "SKIPPED",
                             "cannot mount a read-only tmpfs: " + why)
                return
        else:
            ro.mkdir(parents=True, exist_ok=True)
            os.chmod(ro, 0o555)
        try:
            cant = str(self.ctx.cases / "base_cant.json")
            for fid, argv in (("readonly_dem", ["dem", cant, "-o", str(ro / "out")]),
                              ("readonly_fem", ["fem", cant, "-o", str(ro / "out")]),
                              ("readonly_generate", ["generate", "cantilever", "-o", str(ro / "x.json")])):
                p = self.popen(argv, fid)
                rc, hung = self.finish(p, 120)
                text = self.log(fid)
                if hung:
                    cls, note = "HANG", ""
                elif rc < 0:
                    cls, note = "CRASH", signal_name(-rc)
                elif rc != 1:
                    cls, note = "WRONG EXIT", last_line(text)
                elif not re.search(r"(?i)read-only|permission denied", text):
                    cls, note = "MESSAGE", "no reason given: " + last_line(text)
                else:
                    cls, note = "OK", last_line(text)
                self.add(fid, "read-only output folder", "memdem " + " ".join(shorten(self.ctx, a) for a in argv),
                         "exit 1, message with the reason", "exit %s" % rc, cls, note)
        finally:
            if mounted:
                self.umount(ro)
            else:
                os.chmod(ro, 0o755)

    def full_disk(self):
        frame = self.models / "frame6_elcentro.json"
        small = self.dir / "small"
        if os.geteuid() != 0:
            for fid in ("full_disk_dem", "full_disk_fem"):
                self.add(fid, "full disk (tmpfs 200 KiB)", "", "", "", "SKIPPED", "mount needs root")
            return
        for fid, solver, csvs in (("full_disk_dem", "dem", ["history.csv"]),
                                  ("full_disk_fem", "fem", ["history.csv", "energy.csv"])):
            mounted, why = self.mount(small, "size=200k")
            if not mounted:
                self.add(fid, "full disk (tmpfs 200 KiB)", "", "", "", "SKIPPED", "cannot mount a tmpfs: " + why)
                continue
            try:
                argv = [solver, str(frame), "--set", "analysis.duration=2", "-o", str(small / "frame")]
                p = self.popen(argv, fid)
                rc, hung = self.finish(p, 300)
                text = self.log(fid)
                problems = []
                run_dir = small / "frame" / solver
                for name in csvs:
                    if (run_dir / name).exists():
                        ok, note, n, times = csv_whole(run_dir / name)
                        if not ok:
                            problems.append(note)
                s = load_json(run_dir / "summary.json")
                if s is None:
                    problems.append("no summary.json")
                elif s.get("status") != "failed":
                    problems.append('summary status "%s", expected "failed"' % s.get("status"))
                if hung:
                    cls = "HANG"
                elif rc < 0:
                    cls = "CRASH"
                elif rc == 0:
                    cls, problems = "SKIPPED", ["the run fitted into 200 KiB: the disk did not fill"]
                elif rc != 1:
                    cls = "WRONG EXIT"
                elif problems:
                    cls = "WRONG OUTPUT"
                elif not re.search(r"(?i)no space", text):
                    cls = "MESSAGE"
                else:
                    cls = "OK"
                self.add(fid, "full disk (tmpfs 200 KiB)", "memdem %s frame6_elcentro.json --set "
                         "analysis.duration=2 -o small/frame" % solver,
                         'exit 1, "No space left", whole CSV rows, summary "failed"', "exit %s" % rc, cls,
                         "; ".join(problems + [last_line(text)]))
            finally:
                self.umount(small)


def summary_keys(doc, prefix=""):
    """Every key of a JSON document, dotted."""
    keys = []
    if isinstance(doc, dict):
        for k, v in doc.items():
            keys.append(prefix + k)
            keys += summary_keys(v, prefix + k + ".")
    return keys


def last_line(text):
    lines = [l for l in text.splitlines() if l.strip() and not LOG_LINE.match(l)]
    return (lines[-1] if lines else "")[:200]


def first_difference(a, b):
    la, lb = a.splitlines(), b.splitlines()
    for i, (x, y) in enumerate(zip(la, lb)):
        if x != y:
            return "first at line %d" % (i + 1)
    return "lengths %d / %d lines" % (len(la), len(lb))


# --------------------------------------------------------------------------------------------------------------
# Reporting

def worst(classes):
    return min(classes, key=CLASS_ORDER.index) if classes else "OK"


def md_escape(s):
    return str(s).replace("|", "\\|").replace("\n", " ")


def counts(rows, key="class"):
    c = {k: 0 for k in CLASS_ORDER}
    for r in rows:
        c[r[key]] += 1
    return c


def write_reports(ctx, rows, faults, args, wall):
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    by_case = {}
    for r in rows:
        by_case.setdefault(r["case"], []).append(r)
    case_rows = [{"case": c, "class": worst([r["class"] for r in rs]), "extra": rs[0]["extra"]}
                 for c, rs in by_case.items()]
    part2 = [c for c in case_rows if not c["extra"]]
    extra = [c for c in case_rows if c["extra"]]
    cc, ce, cr = counts(part2), counts(extra), counts(rows)
    cf = counts(faults)
    disagree = [r for r in rows if r["agrees_with_report"] is False]
    summary = {"memdem": ctx.memdem, "mode": "quick" if args.quick else "full", "wall_seconds": round(wall, 1),
               "cases_part2": len(part2), "cases_extra": len(extra), "runs": len(rows),
               "counts_cases_part2": cc, "counts_cases_extra": ce, "counts_runs": cr, "counts_faults": cf}
    (out / "results.json").write_text(json.dumps({"summary": summary, "runs": rows, "faults": faults},
                                                 indent=1) + "\n")
    md = ["# memdem red-team re-run", "",
          "Binary `%s`, %s mode, %d Part 2 cases + %d extra cases, %d runs, %d faults, %.0f s." %
          (ctx.memdem, summary["mode"], len(part2), len(extra), len(rows), len(faults), wall), "",
          "Expected statuses are those after issue 13 (tests/redteam/redteam.py, CASES).", "",
          "## Counts", "", "| class | Part 2 cases (worst run) | extra cases | runs | faults |", "|---|---|---|---|---|"]
    for k in CLASS_ORDER:
        md.append("| %s | %d | %d | %d | %d |" % (k, cc[k], ce[k], cr[k], cf[k]))
    md += ["", "## Runs not OK", "", "| case | run | expected | got | s | class | note | message |",
           "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["class"] != "OK":
            md.append("| %s | %s | %s | %s | %s | %s | %s | %s |" % tuple(md_escape(x) for x in (
                r["case"], r["run"], r["expected"], r["status"], r["seconds"], r["class"], r["note"], r["message"])))
    md += ["", "## Faults (Part 3)", "", "| fault | command | expected | observed | class | note |",
           "|---|---|---|---|---|---|"]
    for f in faults:
        md.append("| %s | %s | %s | %s | %s | %s |" % tuple(md_escape(f[k]) for k in (
            "fault", "command", "expected", "observed", "class", "note")))
    md += ["", "## Observed status differs from the report's (475f249)", "",
           "| case | run | report | got | class |", "|---|---|---|---|---|"]
    for r in disagree:
        md.append("| %s | %s | %s | %s | %s%s |" % (r["case"], r["run"], r["report_status"], r["status"], r["class"],
                                                    " (stopped at our limit by design)" if r["stopped_by_design"]
                                                    else ""))
    md += ["", "## Every run", "", "| case | run | command | expected | got | s | class | note | why this "
           "expectation |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        md.append("| %s | %s | `%s` | %s | %s | %s | %s | %s | %s |" % tuple(md_escape(x) for x in (
            r["case"], r["run"], r["command"][:200], str(r["expected"]) + (" (" + r["expected_note"] + ")"
                                                                          if r["expected_note"] else ""),
            r["status"], r["seconds"], r["class"], r["note"], r["why"])))
    (out / "results.md").write_text("\n".join(md) + "\n")
    return summary, disagree


def print_table(rows, faults, summary, disagree, verbose):
    print()
    print("%-34s %-14s %5s %8s %7s  %-12s %s" % ("case", "run", "exp", "got", "s", "class", "note"))
    for r in rows:
        if verbose or r["class"] != "OK":
            print("%-34s %-14s %5s %8s %7s  %-12s %s" % (r["case"][:34], r["run"][:14], r["expected"], r["status"],
                                                         r["seconds"], r["class"], r["note"][:90]))
    print()
    print("Counts (%s mode, %.0f s)" % (summary["mode"], summary["wall_seconds"]))
    print("%-14s %10s %8s %6s %7s" % ("class", "Part 2", "extra", "runs", "faults"))
    for k in CLASS_ORDER:
        print("%-14s %10d %8d %6d %7d" % (k, summary["counts_cases_part2"][k], summary["counts_cases_extra"][k],
                                          summary["counts_runs"][k], summary["counts_faults"][k]))
    print("(Part 2 and extra: cases by their worst run; %d Part 2 cases, %d extra, %d runs)" %
          (summary["cases_part2"], summary["cases_extra"], summary["runs"]))
    if disagree:
        print("\n%d runs whose status differs from the report's observation at 475f249:" % len(disagree))
        for r in disagree:
            print("  %-34s %-14s report %-8s got %-8s%s" % (r["case"], r["run"], r["report_status"], r["status"],
                                                          " (stopped at our limit by design)"
                                                          if r["stopped_by_design"] else ""))


# --------------------------------------------------------------------------------------------------------------

def main():
    ap = argparse.ArgumentParser(description="memdem red-team re-run (issue 13); see tests/redteam/README.md")
    ap.add_argument("--memdem", default=str(SOURCE_DIR / "build" / "memdem"), help="the program (default build/memdem)")
    ap.add_argument("--out", default="redteam-results", help="folder for results.md and results.json")
    ap.add_argument("--scratch", default=None, help="scratch folder for case files and outputs (default OUT/scratch; "
                    "deleted and recreated)")
    ap.add_argument("--quick", action="store_true", help="the representative subset and the signal faults")
    ap.add_argument("--strict-messages", action="store_true", help="MESSAGE mismatches make the exit status 1")
    ap.add_argument("--only", default=None, help="regex: run only the cases whose id matches")
    ap.add_argument("--no-faults", action="store_true", help="skip Part 3")
    ap.add_argument("--faults-only", action="store_true", help="only Part 3")
    ap.add_argument("--no-long", action="store_true", help="skip the cases that are long by nature")
    ap.add_argument("--jobs", type=int, default=2, help="cases run in parallel (default 2; memory-heavy runs are "
                    "never run two at a time)")
    ap.add_argument("--threads-per-run", type=int, default=1, help="OMP_NUM_THREADS of each case run (default 1)")
    ap.add_argument("--list", action="store_true", help="list the cases and exit")
    ap.add_argument("-v", "--verbose", action="store_true", help="print every run, not only those not OK")
    args = ap.parse_args()
    if args.scratch is None:
        args.scratch = str(Path(args.out) / "scratch")

    # Children must get the default SIGINT / SIGTERM dispositions even if we were started with them ignored
    # (a background job of a non-interactive shell ignores SIGINT, and exec keeps an ignored signal ignored).
    if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    if signal.getsignal(signal.SIGTERM) == signal.SIG_IGN:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)

    ids = [c.id for c in CASES]
    assert len(ids) == len(set(ids)), "duplicate case ids"
    selected = [c for c in CASES if (c.quick or not args.quick) and not (args.no_long and c.long)
                and (not args.only or re.search(args.only, c.id))]
    if args.quick:
        selected = [c for c in selected if not c.long]
    if args.list:
        for c in selected:
            print("%-34s %-5s %-4s %s" % (c.id, "quick" if c.quick else "", "long" if c.long else "", c.what))
        print("%d cases (%d Part 2, %d extra)" % (len(selected), sum(not c.extra for c in selected),
                                                   sum(c.extra for c in selected)))
        return 0
    if not os.access(args.memdem, os.X_OK):
        print("redteam: no program at %s (build it: cmake --build build --target memdem)" % args.memdem,
              file=sys.stderr)
        return 2

    ctx = Context(args)
    t0 = time.monotonic()
    ctx.prepare()
    rows = []
    if not args.faults_only:
        print("redteam: %d cases, %d runs, %d at a time, memdem %s" %
              (len(selected), sum(len(c.runs) for c in selected), args.jobs, ctx.memdem), flush=True)
        order = sorted(selected, key=lambda c: -max(default_timeout(r) for r in c.runs))  # long ones first
        results = {}
        with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
            futures = {pool.submit(run_case, ctx, c): c for c in order}
            for fut in concurrent.futures.as_completed(futures):
                c = futures[fut]
                try:
                    results[c.id] = fut.result()
                except Exception as e:  # a harness bug must not hide the other cases
                    results[c.id] = [result_row(ctx, c, r, None, "ERROR", "harness: %r" % e, "") for r in c.runs]
                bad = [r for r in results[c.id] if r["class"] != "OK"]
                print("  %-34s %s" % (c.id, ", ".join("%s %s" % (r["run"], r["class"]) for r in bad) or "OK"),
                      flush=True)
        for c in selected:
            rows += results[c.id]
    faults = []
    if not args.no_faults and not (args.only and not args.faults_only):
        print("redteam: faults (Part 3)", flush=True)
        f = Faults(ctx)
        f.signals()
        if not args.quick:
            f.rerun()
            f.concurrent()
            f.threads()
            f.stale_outputs()
            f.readonly()
            f.full_disk()
        faults = f.results
    wall = time.monotonic() - t0
    summary, disagree = write_reports(ctx, rows, faults, args, wall)
    print_table(rows, faults, summary, disagree, args.verbose)
    print("\nresults: %s/results.md, %s/results.json" % (args.out, args.out))
    failing = FAILING | ({"MESSAGE"} if args.strict_messages else set())
    bad = [r for r in rows + faults if r["class"] in failing]
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
