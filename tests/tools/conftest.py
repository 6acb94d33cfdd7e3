"""Shared fixtures: one real sph-run output folder for the whole session."""

import importlib.machinery
import importlib.util
import os
import subprocess
import sys

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
TOOLS = os.path.join(ROOT, "tools")
SPH = os.path.join(TOOLS, "sph")
sys.path.insert(0, TOOLS)


def _load_cli():
    """Import tools/sph (a script without .py) as a module, to call main() in-process."""
    loader = importlib.machinery.SourceFileLoader("sph_cli", SPH)
    spec = importlib.util.spec_from_loader("sph_cli", loader)
    mod = importlib.util.module_from_spec(spec)
    loader.exec_module(mod)
    return mod


@pytest.fixture(scope="session")
def cli():
    """The tools/sph module; cli.main([...]) returns the exit code."""
    return _load_cli()


@pytest.fixture(scope="session")
def run_dir(tmp_path_factory):
    """Run the real simulator on the tiny 2D dam break: 6 snapshots, t = 0 .. 0.05 s."""
    out = tmp_path_factory.mktemp("tiny_dam") / "out"
    exe = os.environ.get("SPH_RUN", os.path.join(ROOT, "bin", "sph-run"))
    if not os.path.exists(exe):
        pytest.fail(f"{exe} not built: run make first")
    subprocess.run([exe, "--overwrite", "--output", str(out),
                    "--set", "time.end=0.05", "--set", "output.snapshot_interval=0.01",
                    os.path.join(ROOT, "tests", "data", "tiny_dam_2d.yaml")],
                   check=True, capture_output=True)
    return str(out)


def run_sph(*args):
    """Run tools/sph as a subprocess (as a user would); returns CompletedProcess."""
    return subprocess.run([sys.executable, SPH, *map(str, args)], capture_output=True, text=True)
