"""scripts/bench_report.py: the tables of docs/performance.md come from benchmark JSON, medians only,
targets judged from the measured values, and blocks of suites that were not run are left alone."""
import json
import pathlib
import subprocess
import sys

SCRIPT = pathlib.Path(__file__).resolve().parents[2] / "scripts" / "bench_report.py"

DOC = """# Performance
<!-- bench:machine -->
old
<!-- /bench:machine -->
<!-- bench:targets -->
old
<!-- /bench:targets -->
<!-- bench:contact -->
old contact
<!-- /bench:contact -->
<!-- bench:io -->
old io, kept
<!-- /bench:io -->
"""


def run_report(tmp_path, benchmarks):
    out = tmp_path / "bench"
    out.mkdir()
    (out / "machine.json").write_text(json.dumps({"date_utc": "2030-01-01T00:00Z", "revision": "abc1234", "cores": 2, "cpu": "X",
                                                  "compiler": "g++ 12", "repetitions": 3}))
    (out / "contact.json").write_text(json.dumps({"benchmarks": benchmarks}))
    doc = tmp_path / "performance.md"
    doc.write_text(DOC)
    subprocess.run([sys.executable, str(SCRIPT), str(out), str(doc)], check=True)
    return doc.read_text()


def agg(name, kind, real, cpu, us):
    return {"name": f"{name}_{kind}", "run_name": name, "run_type": "aggregate", "aggregate_name": kind, "real_time": real,
            "cpu_time": cpu, "time_unit": "ms", "us_per_query": us, "faces": 22904}


def test_tables_targets_and_machine_come_from_the_json(tmp_path):
    text = run_report(tmp_path, [
        agg("BM_PushCutter/0/1/real_time", "mean", 99.0, 99.0, 9.9),
        agg("BM_PushCutter/0/1/real_time", "median", 10.6, 10.5, 2.6),
        agg("BM_DropCutter/0/1/real_time", "median", 13.0, 13.0, 3.2),
    ])
    assert "old contact" not in text and "old io, kept" in text
    assert "| `BM_PushCutter/0/1/real_time` | 10.6 ms | 10.5 ms | 22 904 | 2.60 |" in text
    assert "9.9" not in text  # the mean is not shown
    assert "Measured 2030-01-01T00:00Z at revision abc1234 on 2 cores" in text
    assert "| push-cutter query, 22.9k-triangle molar, one thread: at most 3 µs | 2.60 µs | yes |" in text
    assert "| drop-cutter query, 22.9k-triangle molar, one thread: at most 3 µs | 3.20 µs | no |" in text
    assert "| whole molar plan, 212k triangles, 2 threads: under 0.5 s | not measured | |" in text


def test_the_shipped_page_has_a_block_for_every_suite_of_scripts_bench():
    root = SCRIPT.parents[1]
    doc = (root / "docs" / "performance.md").read_text()
    bench = (root / "scripts" / "bench").read_text()
    import re

    suites = re.findall(r'^  "([a-z]+) bench_', bench, re.M)
    assert len(suites) >= 8
    for s in suites + ["machine", "targets"]:
        assert f"<!-- bench:{s} -->" in doc and f"<!-- /bench:{s} -->" in doc, s
