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
         "dam_break_3d": 0.1, "ramp_2d": 0.4, "obstacle_2d": 0.4, "wavemaker_2d": 1.0,
         "dam_break_obstacle_3d": 0.1}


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


# --- mesh blocks: files written here, against boxes and a sphere worked analytically ---------

# The unit cube's 8 corners (bit k of the index: axis k at 1) and its 6 faces as quads; some
# wound one way, some the other (the depth may not rely on a consistent orientation)
CUBE_V = np.array([[i & 1, i >> 1 & 1, i >> 2 & 1] for i in range(8)], float)
CUBE_Q = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 5, 7, 3]]
CUBE_T = np.array([CUBE_V[[q[0], q[k], q[k + 1]]] for q in CUBE_Q for k in (1, 2)])


def _write_stl_binary(path, tri):
    rec = np.zeros(len(tri), [("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    rec["v"] = tri
    path.write_bytes(b"solid but binary".ljust(80) + np.uint32(len(tri)).tobytes()
                     + rec.tobytes())


def _write_stl_ascii(path, tri):
    vertex = "      vertex {!r} {!r} {!r}\n"
    facets = "".join("  facet normal 0 0 0\n    outer loop\n"
                     + "".join(vertex.format(*map(float, v)) for v in t)
                     + "    endloop\n  endfacet\n" for t in tri)
    path.write_text(f"\n  solid cube\n{facets}endsolid cube\n")


def _write_cube_obj(path):
    """The cube as an OBJ: quads, the first three by positive indices (with /t, /t/n, //n),
    the last three by negative ones, after a second copy of the vertices."""
    lines = ["# unit cube", "o cube"] + [f"v {x:g} {y:g} {z:g}" for x, y, z in CUBE_V]
    lines += ["vt 0 0", "vn 0 0 1", "s off"]
    forms = ["{}", "{}/1", "{}/1/1", "{}//1"]
    lines += ["f " + " ".join(forms[k % 4].format(i + 1) for k, i in enumerate(q))
              for q in CUBE_Q[:3]]
    lines += [f"v {x:g} {y:g} {z:g} 1.0" for x, y, z in CUBE_V]
    lines += ["f " + " ".join(str(i - 8) for i in q) for q in CUBE_Q[3:]]
    path.write_text("\n".join(lines) + "\n")


def _mesh_block(path, **kw):
    return dict({"name": "obstacle", "kind": "solid", "shape": "mesh", "path": str(path),
                 "scale": [1, 1, 1], "rotate": [0, 0, 0], "translate": [0, 0, 0], "shell": 0,
                 "subtract": []}, **kw)


def _box_distance(q, lo, hi):
    """The signed Euclidean distance to the box [lo, hi] (depth_in_block's box, inside; out of
    it, the distance to the nearest point of the box, which that box's depth is not at an edge
    or a corner)."""
    inside = np.minimum(q - lo, hi - q).min(axis=1)
    out = np.linalg.norm(np.maximum(np.maximum(lo - q, q - hi), 0.0), axis=1)
    return np.where(inside > 0, inside, -out)


def _cube_points(n=400, seed=1):
    q = np.random.default_rng(seed).uniform(-0.3, 1.3, (n, 3))
    box = {"shape": "box", "min": [0, 0, 0], "max": [1, 1, 1]}
    d = cs.depth_in_block(q, box, 3)
    q = q[np.abs(d) > 1e-9]
    assert (d > 0).sum() > n // 10 and (d < 0).sum() > n // 10
    return q


@pytest.mark.parametrize("fmt", ["stl_binary", "stl_ascii", "obj"])
def test_depth_in_mesh_cube_is_the_box(fmt, tmp_path):
    path = tmp_path / ("cube.OBJ" if fmt == "obj" else "cube.stl")
    {"stl_binary": lambda: _write_stl_binary(path, CUBE_T),
     "stl_ascii": lambda: _write_stl_ascii(path, CUBE_T),
     "obj": lambda: _write_cube_obj(path)}[fmt]()
    assert cs.read_mesh(str(path)).shape == (12, 3, 3)
    q = _cube_points()
    box = {"shape": "box", "min": [0, 0, 0], "max": [1, 1, 1]}
    d = cs.depth_in_block(q, _mesh_block(path), 3)
    want = _box_distance(q, 0.0, 1.0)
    assert d == pytest.approx(want, abs=1e-12)
    inside = want > 0
    assert d[inside] == pytest.approx(cs.depth_in_block(q, box, 3)[inside], abs=1e-12)
    # beyond a face only (not an edge or a corner), the box's depth is the distance too
    face = (np.maximum(-q, q - 1) > 0).sum(axis=1) == 1
    assert face.sum() > 20
    assert d[face] == pytest.approx(cs.depth_in_block(q, box, 3)[face], abs=1e-12)
    # on a lattice that holds the cube's faces and diagonals (the ray meets no edge): exact
    g = np.stack(np.meshgrid(*[np.arange(-0.25, 1.3, 0.25)] * 3), -1).reshape(-1, 3)
    assert cs.depth_in_block(g, _mesh_block(path), 3) == pytest.approx(
        _box_distance(g, 0.0, 1.0), abs=1e-15)


def test_depth_in_mesh_is_the_same_in_small_steps(tmp_path, monkeypatch):
    path = tmp_path / "cube.stl"
    _write_stl_binary(path, CUBE_T)
    q = _cube_points(n=60)
    whole = cs.depth_in_block(q, _mesh_block(path), 3)
    monkeypatch.setattr(cs, "MESH_CHUNK", 5)     # 5 triangles by 1 point at a time
    assert (cs.depth_in_block(q, _mesh_block(path), 3) == whole).all()


def test_depth_in_mesh_placed_by_scale_rotate_translate(tmp_path):
    path = tmp_path / "cube.stl"
    _write_stl_binary(path, CUBE_T)
    scale, shift = np.array([2.0, 0.5, 1.0]), np.array([0.5, 0.2, 0.0])
    q = np.random.default_rng(2).uniform(-2.5, 3.0, (500, 3))
    # a quarter turn about z: (x, y, z) -> (-y, x, z), exact: [0, 2] x [0, 0.5] x [0, 1]
    # goes to [-0.5, 0] x [0, 2] x [0, 1], then + shift
    quarter = _mesh_block(path, scale=scale.tolist(), rotate=[0, 0, 90],
                          translate=shift.tolist())
    lo, hi = np.array([-0.5, 0.0, 0.0]) + shift, np.array([0.0, 2.0, 1.0]) + shift
    assert np.array_equal(np.sort(cs.mesh_triangles(quarter).reshape(-1, 3), axis=0)[[0, -1]],
                          [lo, hi])
    assert cs.depth_in_block(q, quarter, 3) == pytest.approx(_box_distance(q, lo, hi), abs=1e-12)

    # any other turn: the point taken back into the scaled cube's frame, R^T (x - shift)
    def rot(axis, deg):
        c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
        i, j = [(1, 2), (2, 0), (0, 1)][axis]     # counter-clockwise: e_i -> c e_i + s e_j
        r = np.eye(3)
        r[i, i], r[j, i], r[i, j], r[j, j] = c, s, -s, c
        return r

    for angles, r in [([30, 0, 0], rot(0, 30)),
                      ([30, 45, 60], rot(2, 60) @ rot(1, 45) @ rot(0, 30))]:
        blk = _mesh_block(path, scale=scale.tolist(), rotate=angles, translate=shift.tolist())
        want = _box_distance((q - shift) @ r, 0.0, scale)
        assert cs.depth_in_block(q, blk, 3) == pytest.approx(want, abs=1e-12)
    # far from the origin, 1e-10 m inside and outside a face: exact, not lost to rounding
    far = _mesh_block(path, translate=[1000.0, -50.0, 20.0])
    y = np.array([[0.3, 0.6, 1 - 1e-10], [0.3, 0.6, 1 + 1e-10], [1e-10, 0.2, 0.9],
                  [-1e-10, 0.2, 0.9], [1 + 1e-10, 0.3, 1 + 1e-10], [-1e-10, -1e-10, -1e-10]])
    y = y + [1000.0, -50.0, 20.0]
    want = _box_distance(y - [1000.0, -50.0, 20.0], 0.0, 1.0)   # the offsets y holds: exact
    assert np.abs(want) == pytest.approx(1e-10 * np.sqrt([1, 1, 1, 1, 2, 3]), rel=1e-3)
    assert cs.depth_in_block(y, far, 3) == pytest.approx(want, rel=1e-6, abs=0)
    # the sense of Rx(30): the cube's (0, 0.5, 0) corner edge goes to (0, 0.5 cos 30, 0.5 sin 30)
    v = cs.mesh_triangles(_mesh_block(path, scale=scale.tolist(), rotate=[30, 0, 0]))
    assert np.isclose(v.reshape(-1, 3), [0, 0.5 * np.cos(np.pi / 6), 0.25]).all(axis=1).any()


def test_depth_in_mesh_is_exact_where_two_triangles_are_nearly_as_near():
    """Points 1e-10 from an edge of one triangle and 1.001e-10 from one of another: the
    distance is the nearer, not what rounding in a fast first estimate makes the nearer."""
    rng = np.random.default_rng(5)
    pts, tri = rng.uniform(-1, 1, (50, 3)), []
    for o in pts:
        for dist in (1e-10, 1.001e-10):
            u = rng.normal(size=3)
            u /= np.linalg.norm(u)                  # from the point to the edge
            e = np.cross(u, rng.normal(size=3))
            e /= np.linalg.norm(e)                  # along the edge
            q = o + dist * u                        # the triangle runs on away from the point
            tri.append([q - 0.3 * e, q + 0.3 * e, q + 0.5 * u + 0.1 * np.cross(e, u)])
    d = cs.mesh_depth(pts, np.array(tri))
    assert np.abs(d) == pytest.approx(np.full(len(pts), 1e-10), rel=1e-5, abs=0)


def _icosphere(level):
    """The unit icosahedron, each triangle split in four `level` times, vertices on |x| = 1."""
    g = (1 + np.sqrt(5)) / 2
    v = np.array([[-1, g, 0], [1, g, 0], [-1, -g, 0], [1, -g, 0], [0, -1, g], [0, 1, g],
                  [0, -1, -g], [0, 1, -g], [g, 0, -1], [g, 0, 1], [-g, 0, -1], [-g, 0, 1]])
    f = [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4],
         [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8],
         [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]]
    tri = v[np.array(f)]
    tri = tri / np.linalg.norm(tri, axis=2, keepdims=True)
    for _ in range(level):
        a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
        ab, bc, ca = [(x + y) / np.linalg.norm(x + y, axis=1, keepdims=True)
                      for x, y in ((a, b), (b, c), (c, a))]
        tri = np.concatenate([np.stack(t, 1) for t in
                              ((a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca))])
    return tri


def test_depth_in_mesh_sphere_within_its_chord(tmp_path):
    tri = _icosphere(3)
    path = tmp_path / "ball.stl"
    _write_stl_ascii(path, tri)
    # the mesh lies between the sphere and the ball of its faces' nearest plane
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    inner = np.abs(np.einsum("tk,tk->t", n, tri[:, 0]) / np.linalg.norm(n, axis=1)).min()
    chord = 1 - inner
    assert 0 < chord < 0.01
    rng = np.random.default_rng(3)
    u = rng.normal(size=(300, 3))
    r = np.r_[rng.uniform(0.0, 0.95, 150), rng.uniform(1.05, 1.6, 150)]
    q = u / np.linalg.norm(u, axis=1, keepdims=True) * r[:, None]
    d = cs.depth_in_block(q, _mesh_block(path), 3)
    assert (d[r < 1] > 0).all() and (d[r > 1] < 0).all()
    assert (d <= 1 - r + 1e-9).all() and (d >= 1 - r - chord - 1e-9).all()
    # off-centre and scaled to radius 0.5: the same, halved
    blk = _mesh_block(path, scale=[0.5] * 3, translate=[1.0, -2.0, 0.5])
    d2 = cs.depth_in_block(0.5 * q + [1.0, -2.0, 0.5], blk, 3)
    assert d2 == pytest.approx(0.5 * d, abs=1e-12)


def test_mesh_shell_cut_and_motion_as_for_a_box(tmp_path):
    """depth_in_wall and to_block_frame are generic: a mesh cube is its box there too."""
    path = tmp_path / "cube.obj"
    _write_cube_obj(path)
    q = _cube_points(n=3000, seed=4)
    box = {"shape": "box", "min": [0, 0, 0], "max": [1, 1, 1]}
    cut = [{"shape": "box", "min": [0.5, -1, -1], "max": [2, 2, 2]}]
    mesh = _mesh_block(path, shell=2, cut=cut)
    # a mesh's depth counts from half a spacing (0.05) inside its surface
    # (before the cut's)
    want = np.minimum(cs.depth_in_wall(q, dict(box, shell=2), 3, 0.1) - 0.05,
                      -cs.depth_in_block(q, cut[0], 3))
    inside = want > 0
    d = cs.depth_in_wall(q, mesh, 3, 0.1)
    assert inside.sum() > 10 and (d[inside] == pytest.approx(want[inside], abs=1e-12))
    assert (d[~inside] <= 1e-12).all() and (q[d > 0, 0] < 0.5).all()
    # oscillating by (0.3, 0, 0) at t = T / 4: the mesh found where it has moved
    motion = {"type": "oscillate", "amplitude": [0.3, 0.0, 0.0], "period": 2.0}
    moved = _mesh_block(path, motion=motion)
    back = cs.to_block_frame(q, moved, 0.5, 3)
    assert cs.depth_in_block(back, moved, 3) == pytest.approx(
        _box_distance(q, [0.3, 0, 0], [1.3, 1, 1]), abs=1e-12)


def test_unreadable_mesh_is_a_run_error(tmp_path):
    for name, content in [("missing.stl", None), ("junk.stl", b"not a mesh\n"),
                          ("empty.stl", b"solid x\nendsolid x\n"),
                          ("quad.stl", b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
                           b"vertex 1 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\n"),
                          ("bad.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n"),
                          ("nan.obj", b"v 0 0 zero\n")]:
        path = tmp_path / name
        if content is not None:
            path.write_bytes(content)
        with pytest.raises(cs.RunError, match=str(path)):
            cs.depth_in_block(np.zeros((1, 3)), _mesh_block(path), 3)
    with pytest.raises(cs.RunError, match="3D only"):
        cs.depth_in_block(np.zeros((1, 2)), _mesh_block(tmp_path / "cube.stl"), 2)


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
