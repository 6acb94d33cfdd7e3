"""tools/check_scenes.py: its geometry on synthetic data, its detection on a doctored real
output, and the short variant of make check-scenes: each shipped scene run briefly, checked."""

import glob
import os
import shutil

import h5py
import numpy as np
import pytest

import check_scenes as cs
import sphio

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))

# Simulated seconds of the short variant, per shipped scene: long enough for the dam breaks'
# water to hit the floor and run along it, a few seconds of CPU each on 2 threads. A scene
# added to configs/ without an entry here fails test_every_shipped_scene_has_a_short_run.
SHORT = {"dam_break_2d": 0.15, "hydrostatic_2d": 0.3, "taylor_green_2d": 0.3,
         "dam_break_3d": 0.1, "ramp_2d": 0.4, "obstacle_2d": 0.4, "wavemaker_2d": 1.0}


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


def test_to_block_frame_inverts_each_motion(tmp_path):
    """The inverse pose against poses worked by hand (motion.h's formulas)."""
    x = np.array([[1.0, 2.0], [0.5, 0.25]])
    still = {"shape": "box"}
    assert (cs.to_block_frame(x, still, 3.0, 2) == x).all()
    # oscillate, no ramp: d = A (sin(2 pi t / T + phase) - sin(phase)); at t = T / 4 with
    # phase 0 that is A; with phase pi / 2, A (cos(pi / 2) - 1) = -A
    osc = {"motion": {"type": "oscillate", "amplitude": [0.1, -0.2], "period": 2.0}}
    assert cs.to_block_frame(x, osc, 0.5, 2) == pytest.approx(x - [0.1, -0.2])
    osc["motion"]["phase"] = np.pi / 2
    assert cs.to_block_frame(x, osc, 0.5, 2) == pytest.approx(x + [0.1, -0.2])
    # with a ramp of 1 s: at t = 0.5 the ramp is (1 - cos(pi / 2)) / 2 = 1 / 2, no f(0)
    osc["motion"].update(phase=0.0, ramp=1.0)
    assert cs.to_block_frame(x, osc, 0.5, 2) == pytest.approx(x - [0.05, -0.1])
    assert cs.to_block_frame(x, osc, 0.0, 2) == pytest.approx(x)
    # rotate by pi / 2 about (1, 1) (2D: counter-clockwise): (2, 1) goes to (1, 2), so the
    # point (1, 2) at that time is the block's (2, 1)
    rot = {"motion": {"type": "rotate", "angle": np.pi / 2, "center": [1.0, 1.0], "period": 4.0}}
    assert cs.to_block_frame(np.array([[1.0, 2.0]]), rot, 1.0, 2) == pytest.approx(
        np.array([[2.0, 1.0]]))
    # 3D, about the x axis through (0, 1, 1): (0, 2, 1) goes to (0, 1, 2)
    rot3 = {"motion": {"type": "rotate", "angle": np.pi / 2, "center": [0.0, 1.0, 1.0],
                       "axis": [2.0, 0.0, 0.0], "period": 4.0}}
    assert cs.to_block_frame(np.array([[0.3, 1.0, 2.0]]), rot3, 1.0, 3) == pytest.approx(
        np.array([[0.3, 2.0, 1.0]]))
    # a table: linear between rows, at rest at the ends
    tab = tmp_path / "path.csv"
    tab.write_text("# a test table\nt, x, y\n0, 0, 0\n1, 0.2, -0.1\n\n2, 0.2, 0.3\n")
    mov = {"motion": {"type": "table", "path": str(tab)}}
    assert cs.to_block_frame(x, mov, 0.5, 2) == pytest.approx(x - [0.1, -0.05])
    assert cs.to_block_frame(x, mov, 1.5, 2) == pytest.approx(x - [0.2, 0.1])
    assert cs.to_block_frame(x, mov, 7.0, 2) == pytest.approx(x - [0.2, 0.3])
    assert cs.to_block_frame(x, mov, -1.0, 2) == pytest.approx(x)
    tab.write_text("t, x\n0, 1\n")
    with pytest.raises(cs.RunError, match="not a motion table"):
        cs.to_block_frame(x, mov, 0.5, 2)


@pytest.fixture(scope="module")
def piston_dir(tmp_path_factory):
    """The wave-maker flume for 0.3 s with its piston at full speed from the start (no ramp):
    by then it has moved 3.8 cm."""
    out = str(tmp_path_factory.mktemp("piston") / "out")
    cs.run_scene(os.path.join(ROOT, "configs", "wavemaker_2d.yaml"), out, end=0.3,
                 interval=0.1, sets=["blocks.0.motion.ramp=0"])
    return out


def test_moving_piston_is_where_its_pose_says(piston_dir):
    """The piston's particles in each snapshot, taken back by to_block_frame, are where the
    first snapshot has them: the tool's pose and the simulator's agree."""
    snaps = sphio.series(piston_dir)
    piston = cs.solid_blocks(snaps[0].config)[0]
    assert piston["name"] == "piston" and piston["motion"]["type"] == "oscillate"

    def piston_positions(s):
        ids, blk = s.raw("ParticleIDs", "solid"), s.raw("BlockIndices", "solid")
        keep = blk == piston["index"]
        order = np.argsort(ids[keep])
        return s.positions("solid")[keep][order]

    x0 = piston_positions(snaps[0])
    assert len(x0) == 4 * 35
    moved = 0.0
    for s in snaps[1:]:
        x = piston_positions(s)
        moved = max(moved, float(np.abs(x - x0).max()))
        assert cs.to_block_frame(x, piston, s.time, 2) == pytest.approx(x0, abs=1e-12)
    assert moved == pytest.approx(0.04 * np.sin(2 * np.pi * 0.3 / 1.5), rel=1e-9)


def test_fluid_inside_the_moving_piston_is_found(piston_dir, tmp_path):
    out, snaps = _copy(piston_dir, tmp_path)
    r = cs.check_output(out)
    assert r["passed"], r["reasons"]
    with h5py.File(snaps[-1], "r+") as f:
        t = float(f["Header"].attrs["Time"])
        d = 0.04 * np.sin(2 * np.pi * t / 1.5)     # the piston's displacement now: 3.8 cm
        pos = f["PartType0/Coordinates"][()]
        ids = f["PartType0/ParticleIDs"][()]
        pos[5, :2] = [d - 0.01, 0.2]     # 1 cm behind its face: inside the moved piston
        pos[6, :2] = [-0.06, 0.2]        # where the piston was: it has left, no wall there
        f["PartType0/Coordinates"][...] = pos
    r = cs.check_output(out)
    assert not r["passed"] and r["worst_block"] == "piston" and r["worst_id"] == int(ids[5])
    assert r["depth"] == pytest.approx(0.01) and r["inside_max"] == 1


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
