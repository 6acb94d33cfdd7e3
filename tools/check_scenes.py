#!/usr/bin/env python3
"""make check-scenes: no fluid particle inside a wall or outside the domain in any shipped scene.

Runs each scene (configs/*.yaml, or the configs named on the command line) and reads every
snapshot it wrote. A scene passes when

  (a) no fluid particle lies inside a `kind: solid` block by more than --tol (default 1e-9 m:
      the lattice puts the first fluid layer half a spacing off every wall face, so any depth
      above rounding is a particle that went through the wall's surface). The depth of a
      particle in a box is its distance to the box's nearest face, in a sphere the radius less
      its distance to the centre, in a cylinder the smaller of the radius less its distance to
      the axis and half the length less its distance along the axis, in a polygon (2D) or a
      mesh (3D: a closed triangle mesh from an STL or OBJ file) its distance to the nearest
      edge or triangle, inside by the even-odd rule; a `shell` of N layers
      only N spacings deep; never inside a block it cuts (one listed before it, or one it
      `subtract`s); a block with a `motion` where its pose puts it at the snapshot's time
      (the positions are taken back through the inverse pose: to_block_frame); the block's
      shape, size and motion are read from the resolved config stored in the snapshot, never
      from the YAML file;
  (b) no fluid particle is lost: the last row of diagnostics.csv has lost = 0, and the last
      snapshot holds as many fluid particles (the same ids) as the first;
  (c) every fluid particle of every snapshot lies inside the domain [domain.min, domain.max]
      (within --tol).

One line per scene: particles, snapshots, simulated and wall time, the deepest penetration (m,
spacings, particle id, time, wall block), the most particles inside walls at one snapshot, lost
and outside-domain counts, the front (largest fluid x) at the end, PASS or FAIL. Exit 0 when every
scene passes, 1 when one fails a check, 2 when a run fails or an output is unreadable.

    build/venv/bin/python tools/check_scenes.py                          # every scene, full length
    build/venv/bin/python tools/check_scenes.py --end 0.2 configs/dam_break_2d.yaml
    build/venv/bin/python tools/check_scenes.py --set physics.wall.model=adami configs/dam_break_3d.yaml

--end T shortens the runs (time.end = T; snapshots every --snapshot-interval, default T/4), for
the short variant in make test (tests/tools/test_check_scenes.py). --set KEY=VALUE is passed to
every run, to try a variant. Output: out/check_scenes/<scene>/ (--out). SPH_RUN picks the binary.

Measured with `make check-scenes` (full length, 2 threads on 2 cores shared with other runs, so
the wall times are inflated), tol 1e-9 m:

  dam_break_2d     PASS  no fluid particle inside a wall, lost 0, front x = 3.996 m at 1.5 s (264 s)
  dam_break_3d     PASS  (Wendland C2 since 2026-12-12) none inside a wall, lost 0, front
                   x = 3.986 m at 1.0 s (116 s wall, 2 threads, `--set physics.kernel=
                   wendland_c2` on the previous config). With the Müller kernels it FAILED:
                   3.84 mm = 0.096 dx into wall_x1 (id 2849, t = 0.90 s), up to 10 particles
                   inside at once; first 0.63 mm into wall_y1 at t = 0.35 s
  hydrostatic_2d   PASS  none inside, lost 0 (124 s)
  taylor_green_2d  PASS  no walls; none outside the periodic domain, lost 0 (12 s)
  obstacle_2d      PASS  (a shell tank, a void top, subtract, gauges; 2026-12-18) none inside
                   a wall, lost 0 (2.7 s wall). With sound_speed 40 (below 10 x sqrt(2 g H))
                   one particle went 0.029 dx into the obstacle's corner at t = 0.65 s; a
                   disc obstacle (sphere, r = 0.15) instead of the box: 0.136 dx into its
                   staircase surface, 17 particles (the check measures from the true circle)
  ramp_2d          PASS  (polygons, 2026-12-18) none inside a wall, lost 0 (3.0 s wall). With
                   the Muller kernel 0.143 dx into the ramp (9 particles); with the cubic
                   spline 0.014 dx (3); Wendland C2 shipped
  wavemaker_2d     PASS  (a moving piston, 2026-12-20) none inside a wall, the piston checked
                   where its motion puts it, lost 0, front x = 7.482 m at 12 s (107 s wall).
                   With `physics.wall.model=adami` FAIL: a particle of the run-up settled
                   0.318 dx into a beach step at x = 7.44 m (t = 8.9 s); with a straight 1:5
                   beach edge instead of the staircase, 0.155 dx into it by t = 0.15 s.
                   The physics that keeps the waves higher (docs/validation.md, wave-maker)
                   FAILS here, on the run-up: continuity density + Molteni, alpha 0.01:
                   0.024 dx into a beach step (t = 7.5 s, 2 particles); the same with Morris
                   mu = 0.001 instead: 0.057 dx (t = 9.2 s, 5 particles)
  Variants of the Müller-kernel dam_break_3d tried (a --set on that config, 1 thread):
    physics.wall.model=adami          FAIL  3.27 mm = 0.082 dx into the floor by t = 0.70 s
                                      (stopped there); front at 0.5 s 2.393 m (Muller: 2.389)
    physics.kernel=wendland_c2        PASS  to t = 1.0 s; front at 0.5 s 2.576 m, at 0.6 s
                                      3.063 m; Martin & Moyce give 2.571 and 3.15 there
                                      (T = t sqrt(2 g / a)): now the shipped config
    wendland_c2 + adami               PASS  to t = 0.19 s (stopped: no time left)
  Continuity density on dam_break_2d (`--set physics.density.method=continuity`, 2026-12-18,
  after the density was advanced with the step's new velocities; docs/physics.md):
    (no diffusion)                    FAIL  no fluid inside a wall to 1.5 s; lost 27, a
                                      run-up jet over the domain's top (y = 5 m) from 1.25 s
    diffusion=fourtakas               FAIL  the same: none inside a wall, lost 27 at the top
    kernel=wendland_c2                FAIL  the same: none inside a wall, lost 21 at the top
    Before the fix: lost through the walls from t = 0.046 s, failed at 0.60 s. To 0.3 s,
    with and without fourtakas, it is in make test (test_check_scenes.py).
  hydrostatic_2d with continuity, with and without fourtakas: PASS (before: failed at 0.068 s)
  dam_break_3d with continuity, --end 0.5: PASS
"""

import argparse
import functools
import glob
import os
import subprocess
import sys
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "tools"))

import numpy as np  # noqa: E402

import sphio  # noqa: E402

BIN = os.path.abspath(os.environ.get("SPH_RUN", os.path.join(ROOT, "bin", "sph-run")))
OUT = os.path.join(ROOT, "out", "check_scenes")
TOL = 1e-9   # m: a depth above this is a particle inside a wall
MESH_CHUNK = 1 << 16   # point-triangle pairs per step of mesh_depth: its memory, ~20 MB
# The ray of mesh_depth's parity: no component zero and irrational ratios, so that from a point
# of a lattice it meets no mesh edge that lies in an axis plane or on a face's diagonal
MESH_RAY = np.array([1.0, np.sqrt(2.0), np.sqrt(3.0)]) / np.sqrt(6.0)


class RunError(Exception):
    """A run failed or its output is missing or unreadable (exit 2)."""


# --- geometry: pure functions, tested on synthetic data ---------------------------------------

def depth_in_block(pos, block, dim):
    """Depth of each position inside a solid block (N array, m; <= 0 outside or on the surface).

    A box: the distance to its nearest face, min over axes of min(x - lo, hi - x). A sphere
    (a circle in 2D): radius - |x - center|. A cylinder (3D): the smaller of radius - the
    distance to the axis line and length / 2 - |the distance along the axis from center|. A
    polygon (2D): the distance to its nearest edge, negative outside (the even-odd rule). A
    mesh (3D): the distance to its nearest triangle, negative outside (the even-odd rule on a
    ray's crossings); the triangles of the STL or OBJ file `path`, each vertex placed at
    R (scale * x) + translate (mesh_triangles). A file block (particles from a file) has no
    region: -inf. Raises RunError when a mesh file cannot be read.
    """
    pos = np.asarray(pos, float)[:, :dim]
    if block.get("shape") == "file":
        return np.full(len(pos), -np.inf)   # particles from a file: no region to be inside
    if block.get("shape") == "mesh":
        if dim != 3:
            raise RunError(f"{block.get('path')}: a mesh block is 3D only (dim {dim})")
        return mesh_depth(pos, mesh_triangles(block))
    if block.get("shape") == "sphere":
        c = np.asarray(block["center"], float)[:dim]
        return float(block["radius"]) - np.linalg.norm(pos - c, axis=1)
    if block.get("shape") == "cylinder":
        e = pos - np.asarray(block["center"], float)[:dim]
        a = np.asarray(block["axis"], float)[:dim]
        a = a / np.linalg.norm(a)
        t = e @ a
        radial = np.linalg.norm(e - np.outer(t, a), axis=1)
        return np.minimum(float(block["radius"]) - radial,
                          0.5 * float(block["length"]) - np.abs(t))
    if block.get("shape") == "polygon":
        v = np.asarray(block["vertices"], float)
        w = np.roll(v, -1, axis=0)
        x, y = pos[:, :1], pos[:, 1:2]
        # nearest point of each edge: the projection clamped to the edge
        d = w - v
        s = np.clip(((x - v[:, 0]) * d[:, 0] + (y - v[:, 1]) * d[:, 1]) / (d ** 2).sum(axis=1),
                    0.0, 1.0)
        dist = np.hypot(x - (v[:, 0] + s * d[:, 0]), y - (v[:, 1] + s * d[:, 1])).min(axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            cross = ((v[:, 1] > y) != (w[:, 1] > y)) & (
                x < v[:, 0] + (y - v[:, 1]) * d[:, 0] / d[:, 1])
        inside = cross.sum(axis=1) % 2 == 1
        return np.where(inside, dist, -dist)
    lo = np.asarray(block["min"], float)[:dim]
    hi = np.asarray(block["max"], float)[:dim]
    return np.minimum(pos - lo, hi - pos).min(axis=1)


# --- meshes: read, placed, their signed distance; written apart from the C code, to check it --

def _read_stl_binary(data):
    """The triangles (T x 3 x 3) of a binary STL: 80 bytes of header, a uint32 count, and per
    triangle a normal, three vertices (float32) and a uint16."""
    rec = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    return np.frombuffer(data, rec, offset=84)["v"].astype(float)


def _read_stl_ascii(path, text):
    """The triangles of an ASCII STL: the three `vertex x y z` lines of each `outer loop` ..
    `endloop`."""
    tris, loop = [], None
    for k, line in enumerate(text.splitlines(), 1):
        w = line.split()
        if not w:
            continue
        key = w[0].lower()
        if key == "outer":
            loop = []
        elif key == "vertex":
            if loop is None or len(w) != 4:
                raise RunError(f"{path}:{k}: expected `vertex x y z` inside `outer loop`")
            try:
                loop.append([float(v) for v in w[1:]])
            except ValueError:
                raise RunError(f"{path}:{k}: not a number in {line.strip()!r}") from None
        elif key == "endloop":
            if loop is None or len(loop) != 3:
                raise RunError(f"{path}:{k}: a loop of {len(loop or [])} vertices, not 3")
            tris.append(loop)
            loop = None
    return np.array(tris, float).reshape(-1, 3, 3)


def _read_obj(path, text):
    """The triangles of an OBJ: `v x y z [w]` (w ignored) and `f a b c ...` (each corner `i`,
    `i/t`, `i/t/n` or `i//n`; i from 1, or negative: back from the last `v` so far; more than
    three corners a fan from the first). Every other statement is ignored."""
    verts, tris = [], []
    for k, line in enumerate(text.splitlines(), 1):
        w = line.split("#", 1)[0].split()
        if not w or w[0] not in ("v", "f"):
            continue
        try:
            if w[0] == "v":
                if len(w) not in (4, 5):
                    raise ValueError
                verts.append([float(v) for v in w[1:4]])
                continue
            idx = [int(c.split("/")[0]) for c in w[1:]]
        except ValueError:
            raise RunError(f"{path}:{k}: cannot read {line.strip()!r}") from None
        if len(idx) < 3:
            raise RunError(f"{path}:{k}: a face of fewer than 3 corners")
        n = len(verts)
        idx = [i - 1 if i > 0 else n + i for i in idx]
        bad = [c for c, i in zip(w[1:], idx) if not 0 <= i < n]
        if bad:
            raise RunError(f"{path}:{k}: vertex {bad[0]} not defined ({n} so far)")
        tris += [[verts[idx[0]], verts[idx[j]], verts[idx[j + 1]]] for j in range(1, len(idx) - 1)]
    return np.array(tris, float).reshape(-1, 3, 3)


@functools.lru_cache(maxsize=8)
def _read_mesh_cached(path, mtime_ns, size):
    """read_mesh's work, once per path, modification time and size (the key only)."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise RunError(f"{path}: cannot read the mesh: {e.strerror}") from None
    if path.lower().endswith(".obj"):
        tri = _read_obj(path, data.decode("utf-8", "replace"))
    elif len(data) >= 84 and len(data) == 84 + 50 * int.from_bytes(data[80:84], "little"):
        tri = _read_stl_binary(data)
    elif data.lstrip()[:5].lower() == b"solid":
        tri = _read_stl_ascii(path, data.decode("utf-8", "replace"))
    else:
        raise RunError(f"{path}: not a mesh (an .obj, or an STL: binary of 84 + 50 n bytes, "
                       "or ASCII from `solid`)")
    if not len(tri):
        raise RunError(f"{path}: no triangles in the mesh")
    if not np.isfinite(tri).all():
        raise RunError(f"{path}: a vertex that is not finite")
    tri.flags.writeable = False
    return tri


def read_mesh(path):
    """The triangles of the mesh file `path` (T x 3 x 3, the file's coordinates): an STL,
    binary when the file is 84 + 50 n bytes for the n at byte 80, else ASCII (from `solid`);
    an OBJ by its extension. Read once per path, size and modification time. Raises RunError
    when the file is missing, unreadable or neither."""
    try:
        st = os.stat(path)
    except OSError as e:
        raise RunError(f"{path}: cannot read the mesh: {e.strerror}") from None
    return _read_mesh_cached(os.path.abspath(path), st.st_mtime_ns, st.st_size)


def _cos_sin_deg(deg):
    """cos and sin of an angle in degrees, exact at multiples of 90."""
    deg = float(deg)
    if deg % 90 == 0:
        return [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)][int(round(deg / 90)) % 4]
    return np.cos(np.radians(deg)), np.sin(np.radians(deg))


def mesh_rotation(rotate):
    """R = Rz(rotate[2]) Ry(rotate[1]) Rx(rotate[0]): counter-clockwise about x, then y, then
    z, in degrees."""
    (cx, sx), (cy, sy), (cz, sz) = (_cos_sin_deg(a) for a in rotate)
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return rz @ ry @ rx


def mesh_triangles(block):
    """A mesh block's triangles where the scene puts them: x' = R (scale * x) + translate,
    R = mesh_rotation(rotate)."""
    tri = read_mesh(block["path"])
    scale = np.broadcast_to(np.asarray(block.get("scale", 1.0), float), (3,))
    rot = mesh_rotation(block.get("rotate") or [0.0, 0.0, 0.0])
    shift = np.asarray(block.get("translate") or [0.0, 0.0, 0.0], float)
    return (tri * scale) @ rot.T + shift


def _dot(u, v):
    """Row-wise dot products of two arrays of 3-vectors."""
    return np.einsum("...k,...k->...", u, v)


def _segment_d2(w, d):
    """Squared distance from points to segments u + s d, s in [0, 1] (w = point - u)."""
    dd = _dot(d, d)
    s = np.divide(_dot(w, d), dd, out=np.zeros(np.broadcast(w[..., 0], dd).shape), where=dd > 0)
    r = w - np.clip(s, 0.0, 1.0)[..., None] * d
    return _dot(r, r)


def triangle_d2(p, a, b, c):
    """Squared distance from points p to triangles (a, b, c) (arrays of 3-vectors, row by row):
    the distance to the triangle's plane where the point's projection falls inside it, else
    to the nearest of its three edges; a triangle of no area is its edges."""
    ab, bc, ca = b - a, c - b, a - c
    n = np.cross(ab, c - a)
    nn = _dot(n, n)
    wa, wb, wc = p - a, p - b, p - c
    # n x edge points into the triangle from that edge, for either winding
    over = (nn > 0) & (_dot(wa, np.cross(n, ab)) >= 0) & (_dot(wb, np.cross(n, bc)) >= 0) & (
        _dot(wc, np.cross(n, ca)) >= 0)
    h2 = np.divide(_dot(wa, n) ** 2, nn, out=np.zeros(over.shape), where=over)
    edge = np.minimum(np.minimum(_segment_d2(wa, ab), _segment_d2(wb, bc)), _segment_d2(wc, ca))
    return np.where(over, h2, edge)


def mesh_depth(pos, tri):
    """Signed distance of each position (N x 3) to the triangles (T x 3 x 3): the distance to
    the nearest point of the nearest triangle, positive where a ray from the position (MESH_RAY)
    crosses an odd number of triangles (Möller and Trumbore), negative elsewhere. The triangles
    need no consistent orientation.

    In steps of at most MESH_CHUNK point-triangle pairs. Each step has every pair's distance
    from dot products taken as matrix products (fast, but |p - a|^2 = p.p - 2 p.a + a.a loses
    the digits of a small distance), keeps the triangles within a rounding margin of each
    point's nearest, and takes their distance again by triangle_d2 (from differences: exact)."""
    pos = np.asarray(pos, float).reshape(-1, 3)
    tri = np.asarray(tri, float).reshape(-1, 3, 3)
    centre = 0.5 * (tri.reshape(-1, 3).min(axis=0) + tri.reshape(-1, 3).max(axis=0))
    tri = tri - centre     # the products below lose digits to |p| and |a|: keep them small
    pos = pos - centre
    size = np.linalg.norm(tri, axis=2).max()
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    ab, bc, ca = b - a, c - b, a - c
    n = np.cross(ab, c - a)
    nn = _dot(n, n)
    unit = np.divide(n, np.sqrt(nn)[:, None], out=np.zeros_like(n), where=nn[:, None] > 0)
    dd = np.stack([_dot(e, e) for e in (ab, bc, ca)])
    # Möller-Trumbore: p + t D = a + u ab + v (c - a) with det = ab . (D x (c - a)), and
    # u = (p - a) . (D x (c - a)) / det, v = (p - a) . (ab x D) / det, t = (p - a) . n / det
    pv = np.cross(MESH_RAY, c - a)
    det = _dot(ab, pv)
    inv = np.divide(1.0, det, out=np.zeros_like(det), where=det != 0)
    # the 13 products (p - a) . X per pair as one matrix product, [X, -a . X] [p, 1]; but for
    # X = a, b, c: p . a - a . a (x[0..2] below)
    cols = np.stack([a, b, c, ab, bc, ca, unit, np.cross(n, ab), np.cross(n, bc),
                     np.cross(n, ca), pv, np.cross(ab, MESH_RAY), n])
    base = np.stack([_dot(a, a), _dot(b, b), _dot(c, c), _dot(a, ab), _dot(b, bc), _dot(c, ca),
                     _dot(a, unit), _dot(a, cols[7]), _dot(b, cols[8]), _dot(c, cols[9]),
                     _dot(a, pv), _dot(a, cols[11]), _dot(a, n)])
    cols = np.concatenate([cols, -base[:, :, None]], axis=2)    # 13 x T x 4
    nt, npos = len(tri), len(pos)
    pstep = max(1, min(npos, max(256, MESH_CHUNK // nt)))   # long rows: numpy's loops are fast
    tstep = max(1, MESH_CHUNK // pstep)
    out = np.empty(npos)
    for i in range(0, npos, pstep):
        p = pos[i:i + pstep]
        p1 = np.c_[p, np.ones(len(p))].T
        pp = _dot(p, p)
        margin = 1e-13 * (np.sqrt(pp) + size) ** 2   # > 100 x the products' rounding
        best = np.full(len(p), np.inf)
        odd = np.zeros(len(p), bool)
        for j in range(0, nt, tstep):
            t = slice(j, j + tstep)
            k = len(a[t])
            x = (cols[:, t].reshape(-1, 4) @ p1).reshape(13, k, len(p))    # T x P each
            edge = np.inf
            for e in range(3):      # the edge from a (b, c): |p - a|^2 = p . p - 2 x[0] - a . a
                w2 = pp - 2 * x[e] - base[e, t, None]
                we, ddt = x[3 + e], dd[e, t, None]
                s = np.clip(np.divide(we, ddt, out=np.zeros_like(we), where=ddt > 0), 0.0, 1.0)
                edge = np.minimum(edge, w2 - (2 * we - s * ddt) * s)
            over = (nn[t, None] > 0) & (x[7] >= 0) & (x[8] >= 0) & (x[9] >= 0)
            d2 = np.where(over, x[6] * x[6], edge)
            # the exact distance of the triangles that may be the nearest
            near = d2 <= np.minimum(d2.min(axis=0), best) + margin
            ti, pi = np.nonzero(near)
            ti += j
            np.minimum.at(best, pi, triangle_d2(p[pi], a[ti], b[ti], c[ti]))
            u, v, along = x[10] * inv[t, None], x[11] * inv[t, None], x[12] * inv[t, None]
            hit = (det[t, None] != 0) & (u >= 0) & (v >= 0) & (u + v <= 1) & (along > 0)
            odd ^= hit.sum(axis=0) % 2 == 1
        out[i:i + pstep] = np.where(odd, np.sqrt(best), -np.sqrt(best))
    return out


def _motion_signal(m, t):
    """The signal F(t) - F(0) of an `oscillate` or `rotate` motion (motion.h): F = f(t)
    sin(2 pi t / T + phase), f the ramp (1 - cos(pi t / ramp)) / 2 up to t = ramp, 1 after."""
    period, phase, ramp = float(m["period"]), float(m.get("phase", 0)), float(m.get("ramp", 0))
    f = 1.0 if ramp <= 0 or t >= ramp else (0.0 if t <= 0 else np.sin(0.5 * np.pi * t / ramp) ** 2)
    return f * np.sin(2 * np.pi * t / period + phase) - (0.0 if ramp > 0 else np.sin(phase))


def read_motion_table(path, dim):
    """A motion table (blocks.<i>.motion.path): the times and the dim displacement columns
    (the header `t, x, y[, z]`; blank and '#' lines skipped)."""
    rows = []
    with open(path) as f:
        for line in f:
            if line.strip() and not line.lstrip().startswith("#"):
                rows.append([v.strip() for v in line.split(",")])
    if not rows or rows[0] != ["t", "x", "y", "z"][: dim + 1]:
        raise RunError(f"{path}: not a motion table (header t, x, y{', z' if dim == 3 else ''})")
    return np.array(rows[1:], float).reshape(-1, dim + 1)


def to_block_frame(pos, block, t, dim, tables=None):
    """Positions at time t taken back to where the scene put the block: the inverse of the
    block's rigid pose x = c + R(theta) (x0 - c) + d (motion.h), so that depth_in_wall of the
    result is the depth inside the moving wall. A block without motion: pos unchanged.
    `tables` caches the motion tables read, by path."""
    pos = np.asarray(pos, float)[:, :dim]
    m = block.get("motion") or {}
    kind = m.get("type", "none")
    if kind == "none":
        return pos
    if kind == "oscillate":
        return pos - np.asarray(m["amplitude"], float)[:dim] * _motion_signal(m, t)
    if kind == "table":
        tables = {} if tables is None else tables
        if m["path"] not in tables:
            tables[m["path"]] = read_motion_table(m["path"], dim)
        tab = tables[m["path"]]
        # linear between rows, at rest at the first and the last row outside the table
        return pos - np.array([np.interp(t, tab[:, 0], tab[:, 1 + c]) for c in range(dim)])
    # rotate: x0 = c + R(-theta) (x - c), Rodrigues' formula about the unit axis (2D: z)
    theta = float(m["angle"]) * _motion_signal(m, t)
    c = np.zeros(3)
    c[:dim] = np.asarray(m["center"], float)[:dim]
    u = np.array([0.0, 0.0, 1.0]) if dim == 2 else np.asarray(m["axis"], float)
    u = u / np.linalg.norm(u)
    r = np.zeros((len(pos), 3))
    r[:, :dim] = pos - c[:dim]
    cs, sn = np.cos(-theta), np.sin(-theta)
    back = r * cs + np.cross(u, r) * sn + np.outer(r @ u, u) * (1 - cs)
    return (c + back)[:, :dim]


def outside_domain(pos, lo, hi, dim):
    """How far each position lies outside the box [lo, hi] (N array, m; <= 0 inside)."""
    pos = np.asarray(pos, float)[:, :dim]
    lo = np.asarray(lo, float)[:dim]
    hi = np.asarray(hi, float)[:dim]
    return np.maximum(lo - pos, pos - hi).max(axis=1)


def solid_blocks(config):
    """The `kind: solid` blocks of a resolved config, each with its index and name, and
    `cut`: the blocks whose volume it does not have (those before it, which claim their
    lattice points first, and those it `subtract`s)."""
    blocks = config.get("blocks", [])
    out = []
    for i, b in enumerate(blocks):
        if b.get("kind") == "solid":
            sub = set(b.get("subtract") or [])
            cut = [o for j, o in enumerate(blocks) if j != i and (j < i or o.get("name") in sub)]
            out.append(dict(b, index=i, name=b.get("name", f"block{i}"), cut=cut))
    return out


def depth_in_wall(pos, block, dim, dx):
    """Depth of each position inside the wall that a solid block makes (N array, m; <= 0
    outside it): depth_in_block, with a `shell` of N layers only N dx deep from the surface
    (the hull it encloses is no wall), and never inside a block that it cuts (`cut`: what
    solid_blocks lists). A mesh's depth is counted from half a spacing inside its surface:
    its faces lie anywhere between lattice points, so the volume of the particles that fill
    it ends up to dx / 2 short of the surface, and fluid resting against the particles may
    be inside the mesh by as much (configs/dam_break_obstacle_3d.yaml: the obstacle's
    downstream face at x = 0.6635 m, its first particle layer at 0.70 m at dx = 0.04 m)."""
    d = depth_in_block(pos, block, dim)
    n = int(block.get("shell") or 0)
    if n > 0:
        d = np.minimum(d, n * dx - d)
    if block.get("shape") == "mesh":
        d = d - 0.5 * dx
    for o in block.get("cut", []):
        d = np.minimum(d, -depth_in_wall(pos, dict(o, cut=[]), dim, dx))
    return d


# --- the checks on one output folder ------------------------------------------------------------

def check_output(out, tol=TOL):
    """Checks (a), (b), (c) on the snapshots and diagnostics of one output folder.

    Returns a dict: passed, reasons (list of strings), and the figures: depth (m, deepest
    penetration into a solid block over every snapshot), depth_dx (in spacings), worst_id,
    worst_time, worst_block, inside_max (most fluid particles inside walls at one snapshot),
    inside_ids (distinct particles ever inside), lost (diagnostics, last row), n_first,
    n_last, missing_ids, outside (most particles outside the domain at one snapshot),
    outside_max (m), front_end (largest fluid x at the end), snapshots, t_end, spacing.
    Raises RunError when the output cannot be read.
    """
    try:
        snaps = sphio.series(out)
        diag = sphio.read_diagnostics(out)
    except sphio.SphError as e:
        raise RunError(str(e)) from None
    s0 = snaps[0]
    cfg, dim, dx = s0.config, s0.dim, s0.spacing
    if not cfg:
        raise RunError(f"{s0.path}: no resolved config stored in the snapshot")
    walls = solid_blocks(cfg)
    lo, hi = cfg["domain"]["min"], cfg["domain"]["max"]
    r = {"depth": 0.0, "worst_id": None, "worst_time": None, "worst_block": None,
         "inside_max": 0, "inside_max_time": None, "outside": 0, "outside_max": 0.0,
         "snapshots": len(snaps), "t_end": snaps[-1].time, "spacing": dx, "dim": dim}
    ever_inside, tables = set(), {}
    for s in snaps:
        x = s.positions()
        ids = s.raw("ParticleIDs")
        inside = np.zeros(len(x), bool)
        for b in walls:
            d = depth_in_wall(to_block_frame(x, b, s.time, dim, tables), b, dim, dx)
            inside |= d > tol
            k = int(np.argmax(d)) if len(d) else 0
            if len(d) and d[k] > r["depth"]:
                r.update(depth=float(d[k]), worst_id=int(ids[k]), worst_time=s.time,
                         worst_block=b["name"])
        ever_inside.update(ids[inside].tolist())
        if inside.sum() > r["inside_max"]:
            r["inside_max"], r["inside_max_time"] = int(inside.sum()), s.time
        od = outside_domain(x, lo, hi, dim)
        r["outside"] = max(r["outside"], int((od > tol).sum()))
        r["outside_max"] = max(r["outside_max"], float(od.max(initial=0.0)))
    r["depth_dx"] = r["depth"] / dx
    r["inside_ids"] = len(ever_inside)
    ids0, ids1 = set(s0.raw("ParticleIDs").tolist()), set(snaps[-1].raw("ParticleIDs").tolist())
    r["n_first"], r["n_last"] = len(ids0), len(ids1)
    r["missing_ids"] = len(ids0 - ids1)
    r["lost"] = int(diag["lost"][-1]) if len(diag.get("lost", [])) else 0
    r["front_end"] = float(snaps[-1].positions()[:, 0].max())
    reasons = []
    if r["depth"] > tol:
        reasons.append(f"{r['inside_ids']} fluid particles inside walls (deepest {r['depth']:.3g} m)")
    if r["lost"] != 0:
        reasons.append(f"diagnostics: lost = {r['lost']} at the end")
    if r["n_last"] != r["n_first"] or r["missing_ids"]:
        reasons.append(f"fluid count {r['n_first']} -> {r['n_last']} ({r['missing_ids']} ids missing)")
    if r["outside"]:
        reasons.append(f"{r['outside']} fluid particles outside the domain (by {r['outside_max']:.3g} m)")
    r["reasons"], r["passed"] = reasons, not reasons
    return r


def format_line(name, r, wall_s=None):
    """One line of figures for a scene."""
    if r["worst_id"] is None or r["depth"] <= 0:
        pen = "no fluid particle inside a wall"
    else:
        pen = (f"deepest {r['depth']:.3g} m = {r['depth_dx']:.3f} dx (id {r['worst_id']}, "
               f"t = {r['worst_time']:.2f} s, {r['worst_block']}), up to {r['inside_max']} inside "
               f"at once, {r['inside_ids']} ever")
    wall = "" if wall_s is None else f", {wall_s:.1f} s wall"
    return (f"{name}: {'PASS' if r['passed'] else 'FAIL'}  {pen}; lost {r['lost']}, fluid "
            f"{r['n_first']} -> {r['n_last']}, outside domain {r['outside']}; front x = "
            f"{r['front_end']:.3f} m at t = {r['t_end']:.2f} s ({r['snapshots']} snapshots{wall})"
            + ("" if r["passed"] else "  [" + "; ".join(r["reasons"]) + "]"))


# --- running ------------------------------------------------------------------------------------

def run_scene(config, out, end=None, interval=None, sets=(), threads=2):
    """Run sph-run on one config into `out` (overwritten); return the wall time in s."""
    args = [BIN, "--quiet", "--overwrite", "--threads", str(threads), "--output", out]
    all_sets = list(sets)
    if end is not None:
        all_sets.append(f"time.end={end:g}")
        all_sets.append(f"output.snapshot_interval={interval if interval else end / 4:g}")
    for s in all_sets:
        args += ["--set", s]
    args.append(config)
    t0 = time.monotonic()
    res = subprocess.run(args, capture_output=True, text=True)
    wall = time.monotonic() - t0
    if res.returncode != 0:
        raise RunError(f"{config}: sph-run exited {res.returncode}: {res.stderr.strip()[-2000:]}")
    return wall


def check_scene(config, out_root=OUT, end=None, interval=None, sets=(), threads=2, tol=TOL):
    """Run one scene and check it; returns (name, result dict, wall time)."""
    name = os.path.splitext(os.path.basename(config))[0]
    out = os.path.join(out_root, name)
    wall = run_scene(config, out, end, interval, sets, threads)
    r = check_output(out, tol)
    return name, r, wall


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("configs", nargs="*", help="scene configs (default: configs/*.yaml)")
    ap.add_argument("--end", type=float, help="simulated end time, s (default: the config's)")
    ap.add_argument("--snapshot-interval", type=float, help="with --end: default end / 4")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="passed to every run (repeatable)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--tol", type=float, default=TOL, help="depth tolerance, m (default 1e-9)")
    ap.add_argument("--out", default=OUT, help="output root (default out/check_scenes)")
    args = ap.parse_args(argv)
    if not os.path.exists(BIN):
        print(f"check_scenes: {BIN}: not built (make)", file=sys.stderr)
        return 2
    configs = args.configs or sorted(glob.glob(os.path.join(ROOT, "configs", "*.yaml")))
    failed, broken = [], []
    for c in configs:
        try:
            name, r, wall = check_scene(c, args.out, args.end, args.snapshot_interval,
                                        args.set, args.threads, args.tol)
        except RunError as e:
            print(f"check_scenes: error: {e}", file=sys.stderr)
            broken.append(c)
            continue
        print(format_line(name, r, wall), flush=True)
        if not r["passed"]:
            failed.append(name)
    if broken:
        print(f"check_scenes: {len(broken)} run(s) failed", file=sys.stderr)
        return 2
    print("check_scenes: " + ("every scene passes" if not failed else "FAILED: " + ", ".join(failed)))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
