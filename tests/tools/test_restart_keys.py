"""Restarts that change a key marked "may change" (docs/config.md): for every such key, time only
moves forward, the outputs continue from the checkpoint's time on the new schedule, and nothing
written before the checkpoint is lost or rewritten (issue 19). Also: a fixed dt takes an integer
number of steps to the output times, with no degenerate step (issue 19, item 2).

The keys come from `sph-run --config-reference`, so a new restartable key without a case here
fails test_every_restartable_key_has_a_case."""

import csv
import hashlib
import math
import os
import shutil
import subprocess

import h5py
import pytest

from conftest import ROOT

EXE = os.environ.get("SPH_RUN", os.path.join(ROOT, "bin", "sph-run"))
TINY = os.path.join(ROOT, "tests", "data", "tiny_dam_2d.yaml")
DT = 5e-4            # fixed: every interval below is a multiple of it
T1, T2 = 0.1, 0.21   # the first run's end, the continued run's end (not on the 0.04 grid)
BASE = {"time.dt": DT, "time.end": T1, "output.snapshot_interval": 0.0225,
        "output.diagnostics_interval": 0.01, "checkpoint.interval": 0.04, "checkpoint.keep": 10,
        "output.gauges.0.type": "pressure", "output.gauges.0.point": "[0.2,0.05]",
        "output.gauges_interval": 0.015}

# key -> the value it is changed to on restart (several keys get two cases)
CASES = [
    ("time.end", 0.15),
    ("output.dir", "./"),                       # the same folder, spelt differently
    ("output.snapshot_interval", 0.01),         # finer: the bug ran time back to 0.06
    ("output.snapshot_interval", 0.05),         # coarser: the bug skipped every snapshot
    ("output.snapshot_interval", 0),            # only the last
    ("output.diagnostics_interval", 0.0025),
    ("output.diagnostics_interval", 0.03),
    ("output.progress_interval", 1),
    ("output.gauges_interval", 0.0025),
    ("output.gauges_interval", 0.03),
    ("checkpoint.every_steps", 40),
    ("checkpoint.interval", 0.03),
    ("checkpoint.interval", 0),
    ("checkpoint.every_wall_minutes", 60),
    ("checkpoint.keep", 1),
    ("checkpoint.at_end", "false"),
    ("run.max_wall_time", 3600),
]


def sph(*args):
    return subprocess.run([EXE, *map(str, args)], capture_output=True, text=True)


def sets(d):
    return [a for k, v in d.items() for a in ("--set", f"{k}={v}")]


def restartable_keys():
    ref = sph("--config-reference").stdout
    return sorted({line.split("`")[1] for line in ref.splitlines()
                   if line.startswith("| `") and "| may change |" in line})


def digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def snapshots(out):
    """[(file, Time, Step)] in file-number order."""
    found = []
    for name in sorted(n for n in os.listdir(out) if n.startswith("snapshot_") and n.endswith(".h5")):
        with h5py.File(os.path.join(out, name), "r") as f:
            found.append((name, float(f["Header"].attrs["Time"]), int(f["Header"].attrs["Step"])))
    return found


def checkpoint_times(out):
    times = []
    for name in sorted(n for n in os.listdir(out) if n.startswith("checkpoint_")):
        with h5py.File(os.path.join(out, name), "r") as f:
            times.append(float(f["Header"].attrs["Time"]))
    return times


def rows(out, name="diagnostics.csv"):
    with open(os.path.join(out, name)) as f:
        return list(csv.DictReader(f))


def on_grid(t, interval):
    k = round(t / interval)
    return abs(t - k * interval) <= 1e-9 * interval


def grid(t0, t1, interval):
    """Multiples of interval in (t0, t1]."""
    k0 = math.floor(t0 / interval + 1e-9) + 1
    return [k * interval for k in range(k0, int(math.floor(t1 / interval + 1e-9)) + 1)]


@pytest.fixture(scope="module")
def first_run(tmp_path_factory):
    """The run to T1 that every case continues (copied per case)."""
    if not os.path.exists(EXE):
        pytest.fail(f"{EXE} not built: run make first")
    out = str(tmp_path_factory.mktemp("restart_keys") / "first")
    r = sph("--quiet", "--output", out, *sets(BASE), TINY)
    assert r.returncode == 0, r.stderr
    return out


def test_every_restartable_key_has_a_case():
    keys = restartable_keys()
    assert "time.end" in keys and "output.snapshot_interval" in keys   # the parse works
    assert sorted({k for k, _ in CASES}) == keys


def test_fixed_dt_takes_whole_steps_to_the_output_times(first_run):
    d = rows(first_run)
    assert int(d[-1]["step"]) == round(T1 / DT)          # 200 steps, not 200 + degenerate ones
    for row in d[1:]:
        assert abs(float(row["dt"]) - DT) <= 1e-9 * DT, row   # no step of 1e-18 s
    times = [float(row["time"]) for row in d]
    assert all(on_grid(t, BASE["output.diagnostics_interval"]) for t in times), times
    assert d[0]["dt_limit"] == "none" and float(d[0]["dt"]) == 0.0    # no step before row 0
    assert [round(t / 0.0225, 9) for _, t, _ in snapshots(first_run)[:-1]] == [0, 1, 2, 3, 4]


def test_adaptive_dt_has_no_degenerate_step(tmp_path):
    out = str(tmp_path / "adaptive")
    r = sph("--quiet", "--output", out, "--set", "time.end=0.3",
            "--set", "output.snapshot_interval=0.0225", "--set", "output.diagnostics_interval=1e-9",
            TINY)      # a row every step
    assert r.returncode == 0, r.stderr
    dts = sorted(float(row["dt"]) for row in rows(out)[1:])
    assert dts[0] > 1e-3 * dts[len(dts) // 2], dts[:3]


@pytest.mark.parametrize("key,value", CASES, ids=[f"{k}={v}" for k, v in CASES])
def test_restart_with_a_changed_key(first_run, tmp_path, key, value):
    out = str(tmp_path / "run")
    shutil.copytree(first_run, out)
    before_snaps = {n: digest(os.path.join(out, n)) for n, _, _ in snapshots(out)}
    before_rows = rows(out)
    before_gauges = rows(out, "gauges.csv")
    t_ckpt = max(checkpoint_times(out))
    assert t_ckpt == pytest.approx(T1)

    change = {"time.end": T2, key: value}
    if key == "output.dir":
        change[key] = out + "/./"
    r = sph("--quiet", "--restart", "latest", "--output", out, *sets(change))
    assert r.returncode == 0, r.stderr
    t_end = float(change["time.end"])

    # nothing written up to the checkpoint's time is lost or rewritten
    after = snapshots(out)
    for n, h in before_snaps.items():
        assert os.path.exists(os.path.join(out, n)), f"{n} lost"
        assert digest(os.path.join(out, n)) == h, f"{n} rewritten"
    after_rows = rows(out)
    assert after_rows[:len(before_rows)] == before_rows
    after_gauges = rows(out, "gauges.csv")
    assert after_gauges[:len(before_gauges)] == before_gauges

    # time only moves forward: snapshots, rows and steps strictly increasing, to the end
    times = [t for _, t, _ in after]
    assert all(b > a for a, b in zip(times, times[1:])), times
    assert all(b[2] > a[2] for a, b in zip(after, after[1:]))
    assert times[-1] == pytest.approx(t_end, abs=1e-12)
    rt = [float(x["time"]) for x in after_rows]
    rs = [int(x["step"]) for x in after_rows]
    assert all(b > a for a, b in zip(rt, rt[1:])) and all(b > a for a, b in zip(rs, rs[1:]))
    assert rt[-1] == pytest.approx(t_end, abs=1e-12)
    assert rs[-1] == round(t_end / DT)

    # the outputs after the checkpoint follow the new schedule, from the checkpoint's time on
    snap_i = float(change.get("output.snapshot_interval", BASE["output.snapshot_interval"]))
    new_snaps = [t for t in times if t > t_ckpt + 1e-12]
    want = grid(t_ckpt, t_end, snap_i) if snap_i > 0 else []
    if not want or abs(want[-1] - t_end) > 1e-9:
        want.append(t_end)                            # the last snapshot, at the end
    assert new_snaps == pytest.approx(want, abs=1e-9)
    diag_i = float(change.get("output.diagnostics_interval", BASE["output.diagnostics_interval"]))
    new_rows = [t for t in rt if t > t_ckpt + 1e-12]
    want = grid(t_ckpt, t_end, diag_i)
    if not want or abs(want[-1] - t_end) > 1e-9:
        want.append(t_end)
    assert new_rows == pytest.approx(want, abs=1e-9)
    # gauges.csv the same way, on its own interval
    gauge_i = float(change.get("output.gauges_interval", BASE["output.gauges_interval"]))
    gt = [float(x["time"]) for x in after_gauges]
    assert all(b > a for a, b in zip(gt, gt[1:])) and gt[-1] == pytest.approx(t_end, abs=1e-12)
    want = grid(t_ckpt, t_end, gauge_i)
    if not want or abs(want[-1] - t_end) > 1e-9:
        want.append(t_end)
    assert [t for t in gt if t > t_ckpt + 1e-12] == pytest.approx(want, abs=1e-9)

    ck = checkpoint_times(out)
    new_ck = [t for t in ck if t > t_ckpt + 1e-12]
    keep = int(change.get("checkpoint.keep", BASE["checkpoint.keep"]))
    assert len(ck) <= keep
    if key == "checkpoint.interval" or key == "checkpoint.every_steps" or key == "checkpoint.keep":
        if key == "checkpoint.every_steps":
            want = [k * value * DT for k in range(1, 1000) if t_ckpt < k * value * DT <= t_end]
            want += grid(t_ckpt, t_end, BASE["checkpoint.interval"])
        elif key == "checkpoint.interval":
            want = grid(t_ckpt, t_end, value) if value > 0 else []
        else:
            want = grid(t_ckpt, t_end, BASE["checkpoint.interval"])
        want = sorted({round(t, 9) for t in want} | {t_end})[-keep:]
        assert new_ck == pytest.approx(want, abs=1e-9)
    if key == "checkpoint.at_end":
        assert not any(t == pytest.approx(t_end) for t in ck)


def test_restart_cannot_shorten_a_run(first_run, tmp_path):
    out = str(tmp_path / "run")
    shutil.copytree(first_run, out)
    before = {n: digest(os.path.join(out, n)) for n in os.listdir(out)}
    r = sph("--restart", "latest", "--output", out, "--set", "time.end=0.05")
    assert r.returncode == 2 and "before the checkpoint's time" in r.stderr
    assert {n: digest(os.path.join(out, n)) for n in os.listdir(out)} == before


def test_restart_into_another_folder_is_refused(first_run, tmp_path):
    out = str(tmp_path / "run")
    shutil.copytree(first_run, out)
    before = {n: digest(os.path.join(out, n)) for n in os.listdir(out)}
    r = sph("--restart", os.path.join(out, "checkpoint_0002.h5"), "--set",
            f"output.dir={tmp_path / 'elsewhere'}", "--set", f"time.end={T2}")
    assert r.returncode == 2 and "continues in the checkpoint's folder" in r.stderr
    assert {n: digest(os.path.join(out, n)) for n in os.listdir(out)} == before
    assert not os.path.exists(tmp_path / "elsewhere")
