"""tools/check_scenes.py: its geometry on synthetic data, its detection on a doctored real
output, and the short variant of make check-scenes: each shipped scene run briefly, checked."""

import glob
import os
import shutil

import h5py
import numpy as np
import pytest

import check_scenes as cs

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))

# Simulated seconds of the short variant, per shipped scene: long enough for the dam breaks'
# water to hit the floor and run along it, a few seconds of CPU each on 2 threads. A scene
# added to configs/ without an entry here fails test_every_shipped_scene_has_a_short_run.
SHORT = {"dam_break_2d": 0.15, "hydrostatic_2d": 0.3, "taylor_green_2d": 0.3,
         "dam_break_3d": 0.1, "ramp_2d": 0.4, "obstacle_2d": 0.4}


def test_depth_in_box_and_sphere():
    box = {"shape": "box", "min": [-0.06, 0.0], "max": [0.0, 5.0]}
    x = np.array([[-0.001, 1.0], [0.01, 1.0], [0.0, 1.0], [-0.03, 4.999], [-0.05, 0.002]])
    assert cs.depth_in_block(x, box, 2) == pytest.approx([0.001, -0.01, 0.0, 0.001, 0.002])
    ball = {"shape": "sphere", "center": [1.0, 1.0, 1.0], "radius": 0.5}
    y = np.array([[1.0, 1.0, 1.2], [1.0, 1.0, 2.0]])
    assert cs.depth_in_block(y, ball, 3) == pytest.approx([0.3, -0.5])
    # a cylinder along (1, 1, 0) through (1, 1, 1): radius 0.5, length 2
    can = {"shape": "cylinder", "center": [1.0, 1.0, 1.0], "axis": [2.0, 2.0, 0.0],
           "radius": 0.5, "length": 2.0}
    s = np.sqrt(0.5)
    z = np.array([[1.0, 1.0, 1.0],                  # on the axis, mid-length: the radius
                  [1.0, 1.0, 1.4],                  # 0.4 off the axis
                  [1.0 + 0.9 * s, 1.0 + 0.9 * s, 1.0],  # 0.1 from an end cap
                  [1.0 + 1.2 * s, 1.0 + 1.2 * s, 1.0],  # beyond the cap
                  [1.0 + 0.6 * s, 1.0 - 0.6 * s, 1.0]])  # 0.6 off the axis, sideways
    assert cs.depth_in_block(z, can, 3) == pytest.approx([0.5, 0.1, 0.1, -0.2, -0.1])
    # an L-shaped polygon: [0, 2] x [0, 1] and [0, 1] x [1, 2]
    ell = {"shape": "polygon", "vertices": [[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]]}
    w = np.array([[0.5, 0.5],    # 0.5 from the bottom, left and the top of the foot
                  [1.9, 0.5],    # 0.1 from the right end
                  [0.5, 1.8],    # 0.2 from the top of the leg
                  [1.5, 1.5],    # in the notch: 0.5 from both inner edges
                  [2.3, 0.5],    # 0.3 right of the foot
                  [0.9, 1.1]])   # 0.1 from the inner vertical edge
    assert cs.depth_in_block(w, ell, 2) == pytest.approx(
        [0.5, 0.1, 0.2, -0.5, -0.3, 0.1])
    # a shell of 2 layers at dx 0.01: only 0.02 m deep; what it cuts (an earlier void) is no wall
    shell = dict(box, shell=2, cut=[{"shape": "box", "min": [-0.06, 4.0], "max": [0.0, 5.0]}])
    assert cs.depth_in_wall(x, shell, 2, 0.01) == pytest.approx([0.001, -0.01, 0.0, -0.001, 0.002])
    # a file block is particles, not a region: nothing is inside it
    assert (cs.depth_in_block(x, {"shape": "file", "path": "/x.csv"}, 2) == -np.inf).all()
    # 2D positions read as N x 3 (z = 0) are cut to the simulated axes
    assert cs.depth_in_block(np.c_[x, np.zeros(len(x))], box, 2) == pytest.approx(
        cs.depth_in_block(x, box, 2))


def test_outside_domain():
    x = np.array([[0.5, 0.5], [-0.1, 0.5], [0.5, 1.25], [1.0, 0.0]])
    assert cs.outside_domain(x, [0, 0], [1, 1], 2) == pytest.approx([-0.5, 0.1, 0.25, 0.0])


def test_solid_blocks_keep_names_and_indices():
    cfg = {"blocks": [{"kind": "fluid", "name": "w"}, {"kind": "solid", "name": "floor"},
                      {"kind": "solid"}]}
    assert [(b["index"], b["name"]) for b in cs.solid_blocks(cfg)] == [(1, "floor"), (2, "block2")]


def _copy(run_dir, tmp_path):
    out = tmp_path / "copy"
    shutil.copytree(run_dir, out)
    return str(out), sorted(glob.glob(str(out / "snapshot_*.h5")))


def test_real_output_passes(run_dir):
    r = cs.check_output(run_dir)
    assert r["passed"], r["reasons"]
    assert r["n_first"] == r["n_last"] == 200 and r["lost"] == 0 and r["depth"] <= cs.TOL


def test_particle_moved_into_a_wall_is_found(run_dir, tmp_path):
    out, snaps = _copy(run_dir, tmp_path)
    with h5py.File(snaps[2], "r+") as f:
        x = f["PartType0/Coordinates"]
        ids = f["PartType0/ParticleIDs"][()]
        pos = x[()]
        pos[7, 0] = -0.02            # 2 cm into the left wall, the tank's x = 0 plane
        x[...] = pos
        t = float(f["Header"].attrs["Time"])
    r = cs.check_output(out)
    assert not r["passed"]
    assert r["depth"] == pytest.approx(0.02) and r["depth_dx"] == pytest.approx(0.4)
    assert r["worst_id"] == int(ids[7]) and r["worst_block"] == "left_wall"
    assert r["worst_time"] == pytest.approx(t) and r["inside_max"] == 1
    assert "FAIL" in cs.format_line("tiny", r) and "left_wall" in cs.format_line("tiny", r)


def test_particle_outside_domain_and_lost_are_found(run_dir, tmp_path):
    out, snaps = _copy(run_dir, tmp_path)
    with h5py.File(snaps[-1], "r+") as f:
        pos = f["PartType0/Coordinates"][()]
        pos[3, 1] = 2.5              # above domain.max y = 2
        f["PartType0/Coordinates"][...] = pos
    r = cs.check_output(out)
    assert not r["passed"] and r["outside"] == 1 and r["outside_max"] == pytest.approx(0.5)
    with h5py.File(snaps[-1], "r+") as f:   # drop the last fluid particle
        g = f["PartType0"]
        for name in list(g):
            d = g[name][()][:-1]
            del g[name]
            g[name] = d
    r = cs.check_output(out)
    assert not r["passed"] and r["n_last"] == r["n_first"] - 1 and r["missing_ids"] == 1


def test_every_shipped_scene_has_a_short_run():
    names = {os.path.splitext(os.path.basename(p))[0]
             for p in glob.glob(os.path.join(ROOT, "configs", "*.yaml"))}
    assert names == set(SHORT)


@pytest.mark.parametrize("name", sorted(SHORT))
def test_shipped_scene_short_run_keeps_fluid_out_of_walls(name, tmp_path):
    if not os.path.exists(cs.BIN):
        pytest.fail(f"{cs.BIN} not built: run make first")
    end = SHORT[name]
    _, r, _ = cs.check_scene(os.path.join(ROOT, "configs", name + ".yaml"), str(tmp_path),
                             end=end, interval=end / 5)
    assert r["t_end"] == pytest.approx(end) and r["snapshots"] == 6
    assert r["passed"], cs.format_line(name, r)


@pytest.mark.parametrize("diffusion", ["none", "fourtakas"])
def test_continuity_density_keeps_fluid_out_of_the_dam_break_walls(diffusion, tmp_path):
    """Issue 18 item 6: `--set physics.density.method=continuity` on the 2D dam break lost
    fluid through its walls from t = 0.046 s (density and velocity integrated by forward
    Euler, docs/physics.md); to 0.3 s, with and without delta-SPH, none may enter a wall or
    leave (the full-length run is in check_scenes.py's docstring)."""
    if not os.path.exists(cs.BIN):
        pytest.fail(f"{cs.BIN} not built: run make first")
    sets = ("physics.density.method=continuity", f"physics.density.diffusion={diffusion}")
    _, r, _ = cs.check_scene(os.path.join(ROOT, "configs", "dam_break_2d.yaml"),
                             str(tmp_path), end=0.3, interval=0.06, sets=sets)
    assert r["t_end"] == pytest.approx(0.3)
    assert r["passed"], cs.format_line("dam_break_2d " + " ".join(sets), r)
