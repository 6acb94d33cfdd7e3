"""Snapshot write rates (issue 17, item 5): one log line per snapshot (stdout, as every info
line) and the totals of the snapshots a process wrote in its --report, checked against the
files themselves."""

import json
import os
import re
import subprocess

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
EXE = os.environ.get("SPH_RUN", os.path.join(ROOT, "bin", "sph-run"))
TINY = os.path.join(ROOT, "tests", "data", "tiny_dam_2d.yaml")
LINE = re.compile(r"^sph-run: snapshot (\S+) at t = \S+ s \(([\d.]+) MB in ([\d.]+) s, "
                  r"(\d+) MB/s\)$", re.M)


def run(*args):
    if not os.path.exists(EXE):
        pytest.fail(f"{EXE} not built: run make first")
    return subprocess.run([EXE, *map(str, args)], capture_output=True, text=True)


def snapshot_files(out):
    return sorted(n for n in os.listdir(out) if n.startswith("snapshot_") and n.endswith(".h5"))


def check_report(rep, log, out, names):
    sizes = [os.path.getsize(os.path.join(out, n)) for n in names]
    assert rep["snapshots_written"] == len(names)
    assert rep["snapshot_bytes"] == sum(sizes)
    assert rep["snapshot_write_s"] > 0
    mean = rep["snapshot_bytes"] / 1e6 / rep["snapshot_write_s"]
    assert rep["snapshot_mb_per_s"] == pytest.approx(mean, rel=1e-5)
    assert 0 < rep["snapshot_mb_per_s_min"] <= rep["snapshot_mb_per_s"] * (1 + 1e-9)
    lines = LINE.findall(log)
    assert [os.path.basename(p) for p, *_ in lines] == names
    for (path, mb, _, _), size in zip(lines, sizes):
        assert float(mb) == pytest.approx(size / 1e6, abs=0.051)
    assert f"sph-run: {len(names)} snapshots, " in log


def test_snapshot_rates_in_log_and_report(tmp_path):
    out, rep = tmp_path / "out", tmp_path / "first.json"
    r = run("--overwrite", "--output", out, "--report", rep, "--set", "time.end=0.03",
            "--set", "output.snapshot_interval=0.01", "--set", "checkpoint.interval=0.02", TINY)
    assert r.returncode == 0, r.stderr
    first = snapshot_files(out)
    assert len(first) == 4                     # t = 0, 0.01, 0.02, 0.03
    check_report(json.loads(rep.read_text()), r.stdout, str(out), first)
    # a continued run counts only the snapshots it wrote itself
    rep2 = tmp_path / "second.json"
    r = run("--restart", out / "checkpoint_0001.h5", "--output", out, "--report", rep2,
            "--set", "time.end=0.05", "--set", "output.snapshot_interval=0.01",
            "--set", "checkpoint.interval=0.02", TINY)
    assert r.returncode == 0, r.stderr
    new = [n for n in snapshot_files(out) if n not in first]
    assert len(new) == 2
    check_report(json.loads(rep2.read_text()), r.stdout, str(out), new)


def test_quiet_logs_no_rate_line(tmp_path):
    """--quiet prints no snapshot line, and the report still counts the snapshots."""
    out, rep = tmp_path / "out", tmp_path / "r.json"
    r = run("--quiet", "--overwrite", "--output", out, "--report", rep, "--set", "time.end=0.01",
            TINY)
    assert r.returncode == 0, r.stderr
    assert "snapshot" not in r.stdout + r.stderr
    assert json.loads(rep.read_text())["snapshots_written"] == len(snapshot_files(out))


def test_bench_io_probes_and_fraction(tmp_path):
    """make bench-io's measurement (tools/bench.py --io) on a small box: the probe writes and
    removes its file, each run's fraction is its mean snapshot rate over the probes' mean,
    and the table has a row per run."""
    import sys
    sys.path.insert(0, os.path.join(ROOT, "tools"))
    import bench
    assert bench.disk_fsync_mbps(str(tmp_path), 1 << 20) > 0
    assert os.listdir(tmp_path) == []
    res = subprocess.run([sys.executable, os.path.join(ROOT, "tools", "bench.py"), "--io",
                          "3000", "--repeat", "2", "--bin", EXE, "--out", str(tmp_path)],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    rows = [json.loads(l) for l in res.stdout.splitlines()
            if l.startswith("{") and "fraction_of_disk" in l]
    assert len(rows) == 2
    for r in rows:
        disk = 0.5 * (r["disk_before_mb_per_s"] + r["disk_after_mb_per_s"])
        assert r["fraction_of_disk"] == pytest.approx(r["snapshot_mb_per_s"] / disk)
        assert r["case"] == "io_box_2744"
    table = [l for l in res.stdout.splitlines() if l.startswith("| io_box_2744 |")]
    assert len(table) == 2
