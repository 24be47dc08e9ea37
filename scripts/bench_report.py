#!/usr/bin/env python3
"""Rewrites the generated tables of docs/performance.md from Google Benchmark JSON files.

    scripts/bench_report.py OUT_DIR DOC.md

OUT_DIR holds machine.json and one NAME.json per suite (scripts/bench writes them). In DOC.md every
block between `<!-- bench:NAME -->` and `<!-- /bench:NAME -->` is replaced by the table of suite NAME
(medians over the repetitions), `bench:machine` by the machine the figures come from and
`bench:targets` by the targets with their measured values. A suite without a JSON file keeps its block.
"""
import json
import os
import re
import sys

# Counters shown per suite (name in the JSON, column title, decimals).
COUNTERS = {
    "io": [("vertices", "vertices", 0)],
    "contact": [("faces", "triangles", 0), ("us_per_query", "µs per query", 2), ("hit_ratio", "hits", 3)],
    "aabb": [("faces", "triangles", 0)],
    "analysis": [("faces", "triangles", 0)],
    "planning": [("triangles", "triangles", 0), ("points", "points", 0), ("ms_cm", "contact mesh ms", 1), ("ms_prefin", "pre-finishing ms", 1),
                 ("ms_axial", "axial ms", 1), ("ms_occl", "occlusal ms", 1), ("prep_min", "preparation min", 2)],
    "pose": [],
    "safety": [("poses", "poses", 0), ("triangles", "triangles", 0), ("exact", "exact queries", 0)],
    "simulation": [("points", "points", 0), ("removed_mm3", "removed mm³", 2), ("triangles", "triangles", 0)],
    "phantom": [("prepared_tris", "prepared triangles", 0), ("scan_tris", "scan triangles", 0)],
}

# Targets: (suite, run name prefix, value: "real_ms" | "cpu_ms" | counter, limit, what).
TARGETS = [
    ("contact", "BM_PushCutter/0/1/", "us_per_query", 3.0, "push-cutter query, 22.9k-triangle molar, one thread: at most 3 µs"),
    ("contact", "BM_DropCutter/0/1/", "us_per_query", 3.0, "drop-cutter query, 22.9k-triangle molar, one thread: at most 3 µs"),
    ("planning", "BM_PlanMolar/res_um:49/threads:2", "real_ms", 500.0, "whole molar plan, 212k triangles, 2 threads: under 0.5 s"),
    ("simulation", "BM_SimulateMolarPlan/20/2", "real_ms", 5000.0, "molar simulation at 0.02 mm, 2 threads: under 5 s"),
    ("safety", "BM_CheckPath50k/1", "cpu_ms", 2000.0, "clearance check of 50 400 poses, one thread: under 2 s of CPU"),
    ("analysis", "BM_ToolAxis/70", "cpu_ms", 50.0, "tool axis, 101.6k faces: under 50 ms"),
    ("io", "BM_ReadStl/1000000", "cpu_ms", 1000.0, "reading a 1M-triangle binary STL: under 1 s"),
]

UNIT_MS = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}


def medians(path):
    """run name -> the median aggregate (or the single run) of each benchmark, in file order."""
    doc = json.load(open(path, encoding="utf-8"))
    runs = {}
    for b in doc.get("benchmarks", []):
        name = b.get("run_name", b["name"])
        if b.get("run_type") == "aggregate":
            if b.get("aggregate_name") != "median":
                continue
        elif name in runs:
            continue
        runs[name] = b
    return runs


def ms(b, key):
    return b[key] * UNIT_MS[b.get("time_unit", "ns")]


def fmt_time(t_ms):
    if t_ms >= 1000:
        return f"{t_ms / 1000:.2f} s"
    if t_ms >= 1:
        return f"{t_ms:.1f} ms"
    if t_ms >= 1e-3:
        return f"{t_ms * 1e3:.2f} µs"
    return f"{t_ms * 1e6:.1f} ns"


def fmt_num(v, dec):
    return f"{v:,.{dec}f}".replace(",", " ") if dec == 0 else f"{v:.{dec}f}"


def table(suite, runs):
    cols = [c for c in COUNTERS.get(suite, []) if any(c[0] in b for b in runs.values())]
    head = "| benchmark | wall | CPU |" + "".join(f" {c[1]} |" for c in cols)
    lines = [head, "|---|---:|---:|" + "---:|" * len(cols)]
    for name, b in runs.items():
        row = f"| `{name}` | {fmt_time(ms(b, 'real_time'))} | {fmt_time(ms(b, 'cpu_time'))} |"
        for key, _, dec in cols:
            row += f" {fmt_num(b[key], dec)} |" if key in b else " |"
        lines.append(row)
    return "\n".join(lines)


def machine(out):
    p = os.path.join(out, "machine.json")
    if not os.path.exists(p):
        return None
    m = json.load(open(p, encoding="utf-8"))
    return (f"Measured {m.get('date_utc', '?')} at revision {m.get('revision', '?')} on {m.get('cores', '?')} cores "
            f"({m.get('cpu', '?')}), {m.get('compiler', '?')}, Release; medians of {m.get('repetitions', '?')} repetitions.")


def targets(suites):
    lines = ["| target | measured | met |", "|---|---:|:---:|"]
    for suite, prefix, key, limit, what in TARGETS:
        runs = suites.get(suite)
        b = next((b for n, b in (runs or {}).items() if n.startswith(prefix)), None)
        if b is None:
            lines.append(f"| {what} | not measured | |")
            continue
        if key == "real_ms":
            v, shown = ms(b, "real_time"), fmt_time(ms(b, "real_time"))
        elif key == "cpu_ms":
            v, shown = ms(b, "cpu_time"), fmt_time(ms(b, "cpu_time")) + " CPU"
        else:
            v, shown = b.get(key, float("nan")), f"{b.get(key, float('nan')):.2f} µs"
        lines.append(f"| {what} | {shown} | {'yes' if v <= limit else 'no'} |")
    return "\n".join(lines)


def main(out, doc_path):
    suites = {}
    for f in sorted(os.listdir(out)):
        if f.endswith(".json") and f != "machine.json":
            suites[f[:-5]] = medians(os.path.join(out, f))
    text = open(doc_path, encoding="utf-8").read()
    blocks = {name: table(name, runs) for name, runs in suites.items()}
    m = machine(out)
    if m:
        blocks["machine"] = m
    if suites:
        blocks["targets"] = targets(suites)

    def replace(match):
        name = match.group(1)
        if name not in blocks:
            return match.group(0)
        return f"<!-- bench:{name} -->\n{blocks[name]}\n<!-- /bench:{name} -->"

    new = re.sub(r"<!-- bench:([a-z_]+) -->\n.*?<!-- /bench:\1 -->", replace, text, flags=re.S)
    open(doc_path, "w", encoding="utf-8").write(new)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
