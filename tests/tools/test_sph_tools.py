"""tools/sph and tools/sphio.py on a real (tiny) sph-run output.

Each extracted number is checked against a value computed here directly from
the HDF5 files with h5py and numpy, not through sphio.
"""

import csv
import glob
import math
import os
import shutil
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest

import sphio
from conftest import run_sph


def snapshots(run_dir):
    return sorted(glob.glob(os.path.join(run_dir, "snapshot_*.h5")))


def read_csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


# --- the reader ---------------------------------------------------------------

def test_sphio_reads_fields_units_and_series(run_dir):
    files = snapshots(run_dir)
    snaps = sphio.series(run_dir)
    assert len(snaps) == len(files) >= 4
    assert [s.time for s in snaps] == sorted(s.time for s in snaps)
    s = snaps[-1]
    with h5py.File(s.path, "r") as f:
        np.testing.assert_array_equal(s.field("pressure"), f["PartType0/Pressures"][:])
        np.testing.assert_array_equal(s.field("vy", "solid"), f["PartType1/Velocities"][:, 1])
        assert s.time == f["Header"].attrs["Time"]
    assert s.units("pressure") == "Pa" and s.units("x") == "m"
    assert "Densities" in s.fields() and s.dim == 2
    assert s.support == pytest.approx(2.5 * 0.05)
    d = sphio.read_diagnostics(run_dir)
    assert d["time"][0] == 0 and d["dt_limit"].dtype.kind == "U"


def test_sphio_accepts_extra_datasets_and_groups(run_dir, tmp_path):
    path = tmp_path / "checkpoint.h5"
    shutil.copy(snapshots(run_dir)[1], path)
    with h5py.File(path, "a") as f:
        f["PartType0/Accelerations"] = np.zeros((f["PartType0/Masses"].shape[0], 3))
        f.create_group("State").attrs["Seed"] = 7
    s = sphio.open_snapshot(path)
    assert "Accelerations" in s.fields()
    assert run_sph("info", path).returncode == 0


def test_missing_and_foreign_files_are_clear_errors(run_dir, tmp_path):
    with pytest.raises(sphio.SphError, match="no such file"):
        sphio.open_snapshot(tmp_path / "nope.h5")
    r = run_sph("info", tmp_path / "nope.h5")
    assert r.returncode == 2 and "nope.h5" in r.stderr
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["data"] = np.arange(3)
    r = run_sph("plot", foreign)
    assert r.returncode == 2 and "foreign.h5" in r.stderr and "not an sph-run" in r.stderr
    text = tmp_path / "text.h5"
    text.write_text("hello")
    r = run_sph("compare", text, snapshots(run_dir)[0])
    assert r.returncode == 2 and "text.h5" in r.stderr


def test_help_lists_every_subcommand():
    r = run_sph("--help")
    assert r.returncode == 0
    for cmd in ("info", "plot", "diag", "gauges", "probe", "animate", "front", "probes", "vtk",
                "compare", "report"):
        assert cmd in r.stdout
        assert run_sph(cmd, "--help").returncode == 0


# --- images and movies --------------------------------------------------------

PNG = b"\x89PNG\r\n\x1a\n"


def test_plot_png_pdf_svg(cli, run_dir, tmp_path):
    for name, magic in (("p.png", PNG), ("p.pdf", b"%PDF"), ("p.svg", b"<?xml")):
        out = tmp_path / name
        assert cli.main(["plot", run_dir, "--field", "speed", "-o", str(out)]) == 0
        assert out.read_bytes().startswith(magic)
    assert cli.main(["plot", snapshots(run_dir)[0], "--field", "density", "-o",
                     str(tmp_path / "d.png")]) == 0


def test_diag_png(cli, run_dir, tmp_path):
    out = tmp_path / "diag.png"
    assert cli.main(["diag", run_dir, "-o", str(out)]) == 0
    assert out.read_bytes().startswith(PNG)


def test_animate_gif_with_progress(run_dir, tmp_path):
    out = tmp_path / "movie.gif"
    r = run_sph("animate", run_dir, "--dpi", "40", "-o", out)
    assert r.returncode == 0, r.stderr
    assert out.read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    assert f"{len(snapshots(run_dir))}/{len(snapshots(run_dir))} frames" in r.stderr


# --- extraction: checked against direct numpy -------------------------------

def sph_sum(path, point, name):
    """Shepard-normalised poly6 interpolation of a fluid field at one 2D point."""
    with h5py.File(path, "r") as f:
        x = f["PartType0/Coordinates"][:, :2]
        vol = f["PartType0/Masses"][:] / f["PartType0/Densities"][:]
        a = f["PartType0/" + name][:]
    h = 2.5 * 0.05
    r2 = ((x - np.asarray(point)) ** 2).sum(axis=1)
    w = np.where(r2 < h * h, 4 / (math.pi * h ** 8) * (h * h - r2) ** 3, 0.0) * vol
    return (w[:, None] * a.reshape(len(a), -1)).sum(axis=0) / w.sum()


def test_front_matches_max_fluid_x(cli, run_dir, tmp_path):
    out = tmp_path / "front.csv"
    assert cli.main(["front", run_dir, "--column-width", "0.5", "-o", str(out),
                     "--plot", str(tmp_path / "front.png")]) == 0
    got = read_csv(out)
    t, xmax, ymax = [], [], []
    for p in snapshots(run_dir):
        with h5py.File(p, "r") as f:
            t.append(f["Header"].attrs["Time"])
            x = f["PartType0/Coordinates"][:]
            xmax.append(x[:, 0].max())
            vol = f["PartType0/Masses"][:] / 1000.0
        # Height: on x = 0.1 (wall at 0 + two spacings), on a grid of quarter spacings
        # from the floor (y = 0), going up from y = 0.05, the last y before
        # sum (m/rho0) W first drops below 0.5.
        ys = np.arange(0.0, 2.0 + 0.0125, 0.0125)
        h = 0.125
        r2 = (x[None, :, 0] - 0.1) ** 2 + (x[None, :, 1] - ys[:, None]) ** 2
        shep = (np.where(r2 < h * h, 4 / (math.pi * h ** 8) * (h * h - r2) ** 3, 0) * vol).sum(1)
        top = 0.05
        for y, fill in zip(ys, shep):
            if y >= 0.05 - 1e-12:
                if fill < 0.5:
                    break
                top = y
        ymax.append(top)
    np.testing.assert_array_equal(got["time"], t)
    np.testing.assert_array_equal(got["x_front"], xmax)
    np.testing.assert_allclose(got["height"], ymax, rtol=1e-9)
    np.testing.assert_allclose(got["Z"], np.array(xmax) / 0.5, rtol=1e-12)
    np.testing.assert_allclose(got["T"], np.array(t) * np.sqrt(2 * 9.81 / 0.5), rtol=1e-12)
    assert got["height"][0] == pytest.approx(1.0, abs=0.05)   # the initial column is 1 m tall
    assert (tmp_path / "front.png").read_bytes().startswith(PNG)


def test_probe_matches_direct_sph_sum(cli, run_dir, tmp_path):
    path = snapshots(run_dir)[-1]
    png = tmp_path / "probe.png"
    assert cli.main(["probe", path, "--from", "0.1,0.05", "--to", "0.1,0.85", "-n", "9",
                     "--hydrostatic", "--level", "1.0", "-o", str(png)]) == 0
    assert png.read_bytes().startswith(PNG)
    got = read_csv(tmp_path / "probe.csv")
    for y, p in zip(got["y"], got["pressure"]):
        assert p == pytest.approx(sph_sum(path, (0.1, y), "Pressures")[0], rel=1e-10)
    np.testing.assert_allclose(got["hydrostatic"], 1000 * 9.81 * (1.0 - got["y"]), rtol=1e-12)
    assert np.all(got["pressure"][got["y"] < 0.5] > 0)   # wet points carry pressure


def test_probes_over_time_match_direct_sph_sum(cli, run_dir, tmp_path):
    out = tmp_path / "probes.csv"
    assert cli.main(["probes", run_dir, "--point", "0.2,0.3", "--point", "0.3,0.1",
                     "-o", str(out)]) == 0
    got = read_csv(out)
    files = snapshots(run_dir)
    assert len(got["time"]) == len(files)
    for k, path in enumerate(files):
        for i, pt in enumerate(((0.2, 0.3), (0.3, 0.1))):
            assert got[f"p{i}"][k] == pytest.approx(sph_sum(path, pt, "Pressures")[0], rel=1e-10)
            v = sph_sum(path, pt, "Velocities")
            assert got[f"vx{i}"][k] == pytest.approx(v[0], rel=1e-10, abs=1e-14)
            assert got[f"vy{i}"][k] == pytest.approx(v[1], rel=1e-10, abs=1e-14)


# --- conversion -------------------------------------------------------------

@pytest.mark.parametrize("fmt,ascii_", [("vtu", False), ("vtu", True), ("vtp", False)])
def test_vtk_is_valid_xml_with_every_particle(cli, run_dir, tmp_path, fmt, ascii_):
    path = snapshots(run_dir)[2]
    out = tmp_path / f"s.{fmt}"
    assert cli.main(["vtk", path, "--format", fmt, "-o", str(out)] + ["--ascii"] * ascii_) == 0
    root = ET.parse(out).getroot()
    assert root.tag == "VTKFile"
    with h5py.File(path, "r") as f:
        n = int(sum(f["Header"].attrs["NumPart_ThisFile"]))
        coords = np.concatenate([f["PartType0/Coordinates"][:], f["PartType1/Coordinates"][:]])
        press = np.concatenate([f["PartType0/Pressures"][:], f["PartType1/Pressures"][:]])
    piece = root.find(".//Piece")
    assert int(piece.get("NumberOfPoints")) == n
    pts = piece.find("Points/DataArray")
    p = piece.find("PointData/DataArray[@Name='Pressures']")
    if ascii_:
        np.testing.assert_array_equal(np.array(pts.text.split(), float).reshape(-1, 3), coords)
        np.testing.assert_array_equal(np.array(p.text.split(), float), press)
    else:
        import base64
        raw = base64.b64decode(p.text)
        assert np.frombuffer(raw[:8], "<u8")[0] == 8 * n
        np.testing.assert_array_equal(np.frombuffer(raw[8:], "<f8"), press)


def test_vtk_folder_writes_one_file_per_snapshot(cli, run_dir, tmp_path):
    assert cli.main(["vtk", run_dir, "-o", str(tmp_path / "vtk")]) == 0
    assert len(glob.glob(str(tmp_path / "vtk" / "*.vtu"))) == len(snapshots(run_dir))


# --- comparison -------------------------------------------------------------

def test_compare_equal_with_itself(run_dir):
    path = snapshots(run_dir)[-1]
    r = run_sph("compare", path, path)
    assert r.returncode == 0 and "equal" in r.stdout


def test_compare_finds_one_changed_value(run_dir, tmp_path):
    path = snapshots(run_dir)[-1]
    copy = tmp_path / "changed.h5"
    shutil.copy(path, copy)
    with h5py.File(copy, "a") as f:
        d = f["PartType0/Densities"]
        pid = int(f["PartType0/ParticleIDs"][3])
        d[3] = d[3] * (1 + 1e-9)
    r = run_sph("compare", path, copy)
    assert r.returncode == 1
    assert "/PartType0/Densities: 1 of" in r.stdout and f"id {pid}:" in r.stdout
    assert run_sph("compare", path, copy, "--rtol", "1e-6").returncode == 0
    assert run_sph("compare", path, copy, "--atol", "1e-12").returncode == 1


def test_compare_matches_particles_by_id(run_dir, tmp_path):
    path = snapshots(run_dir)[-1]
    copy = tmp_path / "shuffled.h5"
    shutil.copy(path, copy)
    with h5py.File(copy, "a") as f:
        g = f["PartType0"]
        perm = np.random.default_rng(1).permutation(g["ParticleIDs"].shape[0])
        for name in list(g):
            g[name][...] = g[name][()][perm]
    assert run_sph("compare", path, copy).returncode == 0


def test_plot_3d_projection_and_slice(cli, run_dir, tmp_path):
    """A 3D file made from a 2D one (z spread over 0..0.5 m) plots as projection and slice."""
    path = tmp_path / "three_d.h5"
    shutil.copy(snapshots(run_dir)[-1], path)
    with h5py.File(path, "a") as f:
        f["Header"].attrs["Dimension"] = np.int32(3)
        f["Header"].attrs["BoxMax"] = np.array([2.15, 2.0, 0.5])
        for g in ("PartType0", "PartType1"):
            x = f[g + "/Coordinates"][()]
            x[:, 2] = np.random.default_rng(0).uniform(0, 0.5, len(x))
            f[g + "/Coordinates"][...] = x
    for extra in ([], ["--slice", "0.25", "--thickness", "0.1"], ["--axis", "y"]):
        out = tmp_path / f"p{len(extra)}.png"
        assert cli.main(["plot", str(path), "-o", str(out)] + extra) == 0
        assert out.read_bytes().startswith(PNG)


def test_report_makes_plot_diagnostics_and_movie(cli, run_dir, tmp_path):
    out = tmp_path / "report"
    assert cli.main(["report", run_dir, "-q", "-o", str(out)]) == 0
    assert (out / "last.png").read_bytes().startswith(PNG)
    assert (out / "diagnostics.png").read_bytes().startswith(PNG)
    movies = list(out.glob("speed.*"))
    assert len(movies) == 1 and movies[0].stat().st_size > 0


def test_runs_without_the_venv_on_path(run_dir):
    """tools/sph started by a bare python3 re-executes itself under build/venv."""
    import subprocess
    root = os.path.dirname(os.path.dirname(sphio.__file__))
    if not os.path.exists(os.path.join(root, "build", "venv", "bin", "python")):
        pytest.skip("no build/venv (make venv)")
    r = subprocess.run(["/usr/bin/env", "python3", "-S", os.path.join(os.path.dirname(
        sphio.__file__), "sph"), "info", run_dir], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_compare_sees_extra_datasets_and_ignores_config(run_dir, tmp_path):
    path = snapshots(run_dir)[-1]
    copy = tmp_path / "checkpoint.h5"
    shutil.copy(path, copy)
    with h5py.File(copy, "a") as f:
        del f["Config"]
        f["Config"] = np.bytes_("other: text")
    assert run_sph("compare", path, copy).returncode == 0
    assert run_sph("compare", path, copy, "--config").returncode == 1
    with h5py.File(copy, "a") as f:
        f["State/Seed"] = np.arange(3)
    r = run_sph("compare", path, copy)
    assert r.returncode == 1 and "/State/Seed: only in" in r.stdout
    shutil.copy(copy, tmp_path / "b.h5")
    with h5py.File(tmp_path / "b.h5", "a") as f:
        f["State/Seed"][1] = 5
    r = run_sph("compare", copy, tmp_path / "b.h5")
    assert r.returncode == 1 and "row 1: 1 vs 5" in r.stdout
    assert run_sph("compare", copy, tmp_path / "b.h5", "--ignore", "/State").returncode == 0


def test_compare_checks_group_attributes(run_dir, tmp_path):
    """A checkpoint's run state lives in attributes: a changed one is a difference."""
    path = snapshots(run_dir)[-1]
    a, b = tmp_path / "a.h5", tmp_path / "b.h5"
    for p, nxt in ((a, 0.5), (b, 0.6)):
        shutil.copy(path, p)
        with h5py.File(p, "a") as f:
            f.create_group("Checkpoint").attrs["SnapshotSlot"] = nxt
            f["Checkpoint"].attrs["CodeVersion"] = str(p)
    r = run_sph("compare", a, b)
    assert r.returncode == 1 and "/Checkpoint@SnapshotSlot: 0.5 != 0.6" in r.stdout
    assert "CodeVersion" not in r.stdout
    assert run_sph("compare", a, b, "--ignore", "@SnapshotSlot").returncode == 0
    assert run_sph("compare", a, b, "--ignore", "/Checkpoint@SnapshotSlot").returncode == 0


def test_compare_two_runs_of_one_scene_in_two_folders(run_dir, tmp_path):
    """Issue 19: two runs that differ only in --output are equal (the /Config text names the
    folder, and a checkpoint's ConfigHash is its fingerprint); a changed value, a missing file
    or a changed diagnostics row is a difference."""
    import subprocess
    exe = os.environ.get("SPH_RUN", os.path.join(os.path.dirname(__file__), "..", "..", "bin",
                                                 "sph-run"))
    tiny = os.path.join(os.path.dirname(__file__), "..", "data", "tiny_dam_2d.yaml")
    b = tmp_path / "b"
    subprocess.run([exe, "--quiet", "--output", str(b), "--set", "time.end=0.05",
                    "--set", "output.snapshot_interval=0.01", tiny], check=True)
    r = run_sph("compare", run_dir, b)
    assert r.returncode == 0 and r.stdout.strip().endswith("files: equal"), r.stdout
    ckpt = sorted(glob.glob(os.path.join(run_dir, "checkpoint_*.h5")))[-1]
    assert run_sph("compare", ckpt, b / os.path.basename(ckpt)).returncode == 0
    r = run_sph("compare", ckpt, b / os.path.basename(ckpt), "--config")
    assert r.returncode == 1 and "ConfigHash" in r.stdout

    c = tmp_path / "c"
    shutil.copytree(b, c)
    with h5py.File(c / "snapshot_0003.h5", "a") as f:
        f["PartType0/Densities"][0] += 1.0
    os.remove(c / "snapshot_0004.h5")
    lines = open(c / "diagnostics.csv").read().splitlines(True)
    lines[2] = lines[2].replace(",0,", ",1,", 1) if ",0," in lines[2] else lines[2] + "x"
    open(c / "diagnostics.csv", "w").write("".join(lines))
    r = run_sph("compare", b, c)
    assert r.returncode == 1
    assert "snapshot_0003.h5:" in r.stdout and "/PartType0/Densities" in r.stdout
    assert "snapshot_0004.h5: only in" in r.stdout and "diagnostics.csv" in r.stdout
    assert run_sph("compare", b, c / "snapshot_0003.h5").returncode == 2


def test_gauges_read_plot_and_compare(cli, tmp_path):
    """gauges.csv: read_gauges returns the file's numbers (checked against csv here) and each
    gauge's type from the folder's resolved config; `gauges` plots it; `compare` of two runs
    compares it, NaN (a dry probe) equal to NaN, and finds a changed value."""
    import subprocess
    exe = os.environ.get("SPH_RUN", os.path.join(os.path.dirname(__file__), "..", "..", "bin",
                                                 "sph-run"))
    tiny = os.path.join(os.path.dirname(__file__), "..", "data", "tiny_dam_2d.yaml")
    sets = ["--set", "time.end=0.05", "--set", "output.gauges.0.type=pressure",
            "--set", "output.gauges.0.point=[0.2,0.05]", "--set", "output.gauges.1.name=dry",
            "--set", "output.gauges.1.type=pressure", "--set", "output.gauges.1.point=[1.5,1.5]",
            "--set", "output.gauges.2.name=h", "--set", "output.gauges.2.type=height",
            "--set", "output.gauges.2.point=[0.25,0]"]
    a, b = tmp_path / "a", tmp_path / "b"
    for out in (a, b):
        subprocess.run([exe, "--quiet", "--output", str(out), *sets, tiny], check=True)
    d, types = sphio.read_gauges(a)
    assert types == {"gauge0": "pressure", "dry": "pressure", "h": "height"}
    with open(a / "gauges.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == ["time", "step", "gauge0", "dry", "h"]
    for k in rows[0]:
        np.testing.assert_array_equal(d[k], [float(r[k]) for r in rows])
    assert d["time"][0] == 0 and d["time"][-1] == 0.05 and np.isnan(d["dry"]).all()
    assert (d["gauge0"] >= 0).all() and d["gauge0"][-1] > 0 and (abs(d["h"] - 1.0) < 0.05).all()
    out = tmp_path / "g.png"
    assert cli.main(["gauges", str(a), "-o", str(out)]) == 0
    assert out.read_bytes().startswith(PNG)
    r = run_sph("compare", a, b)
    assert r.returncode == 0 and r.stdout.strip().endswith("files: equal"), r.stdout
    text = (b / "gauges.csv").read_text().splitlines(True)
    cells = text[3].split(",")
    cells[2] = repr(float(cells[2]) * (1 + 1e-9))
    text[3] = ",".join(cells)
    (b / "gauges.csv").write_text("".join(text))
    r = run_sph("compare", a, b)
    assert r.returncode == 1 and "gauges.csv gauge0: 1 of" in r.stdout, r.stdout
    assert run_sph("compare", a, b, "--rtol", "1e-6").returncode == 0


def test_real_checkpoint_reads_and_compares(run_dir, tmp_path):
    """A checkpoint written by the simulator: info, plot, compare with itself and a sibling."""
    import subprocess
    from conftest import ROOT
    exe = os.environ.get("SPH_RUN", os.path.join(ROOT, "bin", "sph-run"))
    out = tmp_path / "ck"
    r = subprocess.run([exe, "--overwrite", "--output", str(out), "--set",
                        "checkpoint.every_steps=10", "--set", "time.end=0.01",
                        os.path.join(ROOT, "tests", "data", "tiny_dam_2d.yaml")],
                       capture_output=True, text=True)
    cks = sorted(glob.glob(str(out / "checkpoint_*.h5")))
    if r.returncode != 0 or len(cks) < 2:
        pytest.skip("this sph-run writes no checkpoints")
    assert run_sph("info", cks[-1]).returncode == 0
    assert run_sph("plot", cks[-1], "-o", tmp_path / "ck.png").returncode == 0
    assert run_sph("compare", cks[-1], cks[-1]).returncode == 0
    assert run_sph("compare", cks[0], cks[-1]).returncode == 1


def test_parse_config_nested_lists():
    """The resolved config's inline lists, a polygon's list of points among them."""
    import sphio
    cfg = sphio.parse_config(
        "dimension: 2\n"
        "domain:\n"
        "  min: [-0.06, 0]\n"
        "  periodic: none\n"
        "blocks:\n"
        "  - name: \"ramp\"\n"
        "    shape: polygon\n"
        "    vertices: [[1.8, 0], [2.6, 0], [2.6, 0.5]]\n"
        "  - name: \"ball\"\n"
        "    center: [1, 1]\n"
        "    empty: []\n")
    assert cfg["domain"]["min"] == [-0.06, 0]
    assert cfg["blocks"][0]["vertices"] == [[1.8, 0], [2.6, 0], [2.6, 0.5]]
    assert cfg["blocks"][1]["center"] == [1, 1]
    assert cfg["blocks"][1]["empty"] == []


@pytest.mark.parametrize("family", ["muller", "cubic_spline", "wendland_c2", "wendland_c4"])
def test_kernel_w_is_normalised(family):
    """Each family's W integrates to 1 over its support, in 2D and 3D (radial quadrature)."""
    h = 0.3
    r = np.linspace(0.0, h, 200001)
    for dim, shell in ((2, 2 * math.pi * r), (3, 4 * math.pi * r * r)):
        f = sphio.kernel_w(r, h, dim, family) * shell
        assert ((f[1:] + f[:-1]) * 0.5 * np.diff(r)).sum() == pytest.approx(1, abs=1e-6)
    assert sphio.kernel_w(np.array([h, 2 * h]), h, 2, family).tolist() == [0.0, 0.0]


@pytest.mark.parametrize("family", ["cubic_spline", "wendland_c2"])
def test_interpolate_matches_the_runs_gauges(family, tmp_path):
    """sphio.interpolate with the run's kernel on the last snapshot gives what the run's own
    pressure gauge (src/gauges.c, the same Shepard-normalised sum) wrote at that time: two
    implementations of one formula."""
    import subprocess
    exe = os.environ.get("SPH_RUN", os.path.join(os.path.dirname(__file__), "..", "..", "bin",
                                                 "sph-run"))
    tiny = os.path.join(os.path.dirname(__file__), "..", "data", "tiny_dam_2d.yaml")
    out = tmp_path / "run"
    subprocess.run([exe, "--quiet", "--output", str(out), "--set", f"physics.kernel={family}",
                    "--set", "time.end=0.1", "--set", "output.gauges.0.type=pressure",
                    "--set", "output.gauges.0.point=[0.31,0.17]", tiny], check=True)
    g, _ = sphio.read_gauges(out)
    snap = sphio.series(out)[-1]
    assert snap.kernel == family and snap.time == g["time"][-1]
    p = sphio.interpolate(snap, [[0.31, 0.17]], ["pressure"])["pressure"][0]
    assert g["gauge0"][-1] > 0 and p == pytest.approx(g["gauge0"][-1], rel=1e-12)
