"""make test-arch: a build for this machine's instruction set (make ARCH=native) computes the
same numbers, bit for bit, as the portable build: the vectorised candidate tests and any other
vector code round as scalar code does (no FMA contraction: -ffp-contract=off; no
reassociation). Runs two short scenes with each binary, at different thread counts, and
compares every particle field of every snapshot.

    build/venv/bin/python tests/test_arch.py PORTABLE_BIN NATIVE_BIN
"""
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
# (config, --set overrides): the 3D dam break with artificial viscosity, a 2D periodic vortex
# with shifting, and continuity density with delta-SPH diffusion over Verlet lists
CASES = [
    ("configs/dam_break_3d.yaml", ["time.end=0.006",
                                   "output.snapshot_interval=0.003"]),
    ("configs/taylor_green_2d.yaml", ["time.end=0.05", "output.snapshot_interval=0.025"]),
    ("configs/dam_break_2d.yaml", ["time.end=0.05", "output.snapshot_interval=0.025",
                                   "physics.density.method=continuity",
                                   "physics.density.diffusion=fourtakas",
                                   "solver.verlet_skin=0.1"]),
]


def run(binary, cfg, sets, out, threads):
    cmd = [binary, "--quiet", "--threads", str(threads), "--output", out, "--overwrite"]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd + [os.path.join(ROOT, cfg)], check=True)


def fields(path):
    with h5py.File(path, "r") as f:
        return {k: f["PartType0"][k][:] for k in f["PartType0"]}


def main(portable, native):
    bad = 0
    with tempfile.TemporaryDirectory() as tmp:
        for cfg, sets in CASES:
            a, b = os.path.join(tmp, "portable"), os.path.join(tmp, "native")
            run(portable, cfg, sets, a, 2)
            run(native, cfg, sets, b, 1)
            before = bad
            snaps = sorted(f for f in os.listdir(a) if f.startswith("snapshot_"))
            assert snaps and snaps == sorted(f for f in os.listdir(b)
                                             if f.startswith("snapshot_")), cfg
            for s in snaps:
                fa, fb = fields(os.path.join(a, s)), fields(os.path.join(b, s))
                assert fa.keys() == fb.keys(), (cfg, s)
                for k in fa:
                    if not np.array_equal(fa[k], fb[k], equal_nan=True):
                        d = np.nanmax(np.abs(fa[k].astype(float) - fb[k].astype(float)))
                        print(f"test_arch: {cfg} {s} {k} differs (max {d:.3g})")
                        bad += 1
            same = "==" if bad == before else "DIFFERS from"
            print(f"test_arch: {cfg}: {len(snaps)} snapshots, portable (2 threads) {same} "
                  "native (1 thread)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
