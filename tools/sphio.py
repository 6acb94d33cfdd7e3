"""Read sph-run output: snapshots, checkpoints, output series and diagnostics.

The layout is described in docs/output.md. A file is accepted as an sph-run
snapshot when it is HDF5 with a /Header group holding Time and Dimension and a
/PartType0 group; extra groups and datasets (for example a checkpoint's) are
allowed and listed like the others.

    import sphio
    snap = sphio.open_snapshot("out/dam_break_2d/snapshot_0010.h5")
    p = snap.field("pressure")              # numpy array, Pa
    print(snap.time, snap.units("pressure"))
    for snap in sphio.series("out/dam_break_2d"):
        ...
    diag = sphio.read_diagnostics("out/dam_break_2d")   # column -> array
    g, types = sphio.read_gauges("out/dam_break_2d")    # gauges.csv, and each one's type

Every error about the input is raised as SphError with the file named in the
message, so a command-line tool can print it and exit with code 2.
"""

import csv
import glob
import math
import os

import h5py
import numpy as np

# Group names of the particle kinds.
KINDS = {"fluid": "PartType0", "solid": "PartType1"}

# Short field names accepted everywhere, mapped to datasets. Derived fields
# (components, speed) are computed on the fly by Snapshot.field().
ALIASES = {
    "pressure": "Pressures",
    "density": "Densities",
    "mass": "Masses",
    "velocity": "Velocities",
    "position": "Coordinates",
    "coordinates": "Coordinates",
    "id": "ParticleIDs",
    "ids": "ParticleIDs",
}
COMPONENTS = {"x": ("Coordinates", 0), "y": ("Coordinates", 1), "z": ("Coordinates", 2),
              "vx": ("Velocities", 0), "vy": ("Velocities", 1), "vz": ("Velocities", 2)}
DERIVED_UNITS = {"speed": "m/s", "density_error": ""}


class SphError(Exception):
    """A problem with an input file (missing, foreign, damaged); the message names it."""


def parse_config(text):
    """Parse the resolved config text (a simple block YAML) into nested dicts.

    Only what sph-run writes is handled: `key: value` mappings nested by
    indentation, inline lists `[a, b]` (nested too: a polygon's `[[x, y], ...]`), numbers,
    booleans and quoted strings.
    Block lists (`- name: ...`, the blocks) are kept as lists of dicts.
    """
    root = {}
    stack = [(-1, root)]          # (indent, container)
    for raw in text.splitlines():
        line = raw.split(" #")[0].rstrip() if not raw.lstrip().startswith("#") else ""
        if not line.strip():
            continue
        indent = len(line) - len(line.lstrip())
        body = line.strip()
        while stack and indent <= stack[-1][0]:
            stack.pop()
        parent = stack[-1][1]
        if body.startswith("- "):
            # A list item: the parent key was given an empty dict; turn it into a list.
            item = {}
            if isinstance(parent, dict) and not parent:
                owner, key = stack[-1][2], stack[-1][3]
                owner[key] = parent = []
                stack[-1] = (stack[-1][0], parent, owner, key)
            parent.append(item)
            stack.append((indent, item))
            body = body[2:]
            indent += 2
            parent = item
        key, _, value = body.partition(":")
        key, value = key.strip(), value.strip()
        if value == "":
            child = {}
            parent[key] = child
            stack.append((indent, child, parent, key))
        else:
            parent[key] = _parse_scalar(value)
    return root


def _parse_scalar(value):
    """A YAML scalar or inline list as Python."""
    if value.startswith("[") and value.endswith("]"):
        items, depth, start, inner = [], 0, 0, value[1:-1]
        for i, ch in enumerate(inner):  # split at the commas outside inner brackets
            depth += (ch == "[") - (ch == "]")
            if ch == "," and depth == 0:
                items.append(inner[start:i])
                start = i + 1
        items.append(inner[start:])
        return [_parse_scalar(v.strip()) for v in items] if inner.strip() else []
    if value.startswith('"') and value.endswith('"'):
        return value[1:-1]
    if value in ("true", "false"):
        return value == "true"
    try:
        return int(value)
    except ValueError:
        pass
    try:
        return float(value)
    except ValueError:
        return value


class Snapshot:
    """One sph-run snapshot or checkpoint, read lazily from its HDF5 file.

    Attributes: path, time (s), step, dim (2 or 3), header (dict of /Header
    attributes), config_text and config (the resolved config, parsed).
    """

    def __init__(self, path):
        self.path = str(path)
        if not os.path.exists(self.path):
            raise SphError(f"{self.path}: no such file")
        try:
            with h5py.File(self.path, "r") as f:
                if "Header" not in f or "PartType0" not in f:
                    raise SphError(f"{self.path}: not an sph-run snapshot "
                                   "(no /Header or /PartType0 group)")
                self.header = {k: _plain(v) for k, v in f["Header"].attrs.items()}
                self.config_text = _plain(f["Config"][()]) if "Config" in f else ""
        except OSError as e:
            raise SphError(f"{self.path}: not an HDF5 file or unreadable ({e})") from None
        for key in ("Time", "Dimension"):
            if key not in self.header:
                raise SphError(f"{self.path}: not an sph-run snapshot (no Header attribute {key})")
        self.time = float(self.header["Time"])
        self.step = int(self.header.get("Step", 0))
        self.dim = int(self.header["Dimension"])
        self.config = parse_config(self.config_text) if self.config_text else {}

    def __repr__(self):
        return f"Snapshot({self.path!r}, t={self.time:g} s)"

    # --- the scene ---------------------------------------------------------
    def _cfg(self, section, key, default):
        return self.config.get(section, {}).get(key, default)

    @property
    def spacing(self):
        """Initial particle spacing, m (particles.spacing)."""
        return float(self._cfg("particles", "spacing", float("nan")))

    @property
    def support(self):
        """Kernel support radius h = support_factor * spacing, m."""
        return float(self._cfg("particles", "support_factor", 2.0)) * self.spacing

    @property
    def kernel(self):
        """The kernel family, physics.kernel (muller, cubic_spline, wendland_c2, wendland_c4)."""
        return str(self._cfg("physics", "kernel", "muller"))

    @property
    def rest_density(self):
        """Rest density rho0, kg/m^3 (physics.rest_density)."""
        return float(self._cfg("physics", "rest_density", 1000.0))

    @property
    def gravity(self):
        """Gravity vector, m/s^2, padded to 3 components."""
        g = list(self._cfg("physics", "gravity", [0.0, 0.0, 0.0]))
        return np.array((g + [0.0, 0.0, 0.0])[:3], dtype=float)

    # --- fields ------------------------------------------------------------
    def groups(self):
        """Names of the particle groups present (PartType0, PartType1, ...)."""
        with self._open() as f:
            return sorted(k for k in f if k.startswith("PartType"))

    def fields(self, kind="fluid"):
        """Dataset names of one particle kind (fluid/solid or a group name)."""
        with self._open() as f:
            g = f.get(_group(kind))
            return sorted(g.keys()) if g is not None else []

    def count(self, kind="fluid"):
        """Number of particles of one kind."""
        with self._open() as f:
            g = f.get(_group(kind))
            return 0 if g is None or "ParticleIDs" not in g else g["ParticleIDs"].shape[0]

    def raw(self, dataset, kind="fluid"):
        """A dataset of one kind exactly as stored (numpy array)."""
        with self._open() as f:
            name = f"{_group(kind)}/{dataset}"
            if name not in f:
                raise SphError(f"{self.path}: no dataset /{name}")
            return f[name][()]

    def field(self, name, kind="fluid"):
        """A field by dataset name or short name (pressure, density, x, vy, speed, ...).

        Vectors come back N x 3 (z = 0 in 2D); components and `speed` as N arrays;
        `density_error` is rho/rho0 - 1.
        """
        if name in COMPONENTS:
            ds, c = COMPONENTS[name]
            return self.raw(ds, kind)[:, c]
        if name == "speed":
            return np.linalg.norm(self.raw("Velocities", kind), axis=1)
        if name == "density_error":
            return self.raw("Densities", kind) / self.rest_density - 1.0
        return self.raw(ALIASES.get(name.lower(), name), kind)

    def units(self, name, kind="fluid"):
        """The units string of a field (from the dataset's Units attribute)."""
        if name in DERIVED_UNITS:
            return DERIVED_UNITS[name]
        ds = COMPONENTS[name][0] if name in COMPONENTS else ALIASES.get(name.lower(), name)
        with self._open() as f:
            d = f.get(f"{_group(kind)}/{ds}")
            if d is None:
                raise SphError(f"{self.path}: no dataset /{_group(kind)}/{ds}")
            return _plain(d.attrs.get("Units", ""))

    def positions(self, kind="fluid"):
        """Coordinates restricted to the simulated dimensions (N x dim)."""
        return self.raw("Coordinates", kind)[:, : self.dim]

    def _open(self):
        try:
            return h5py.File(self.path, "r")
        except OSError as e:
            raise SphError(f"{self.path}: unreadable ({e})") from None


def _group(kind):
    return KINDS.get(kind, kind)


def _plain(v):
    """h5py attribute values as plain Python (bytes -> str, 0-d arrays -> scalars)."""
    if isinstance(v, bytes):
        return v.decode("utf-8", "replace").rstrip("\0")
    if isinstance(v, np.ndarray) and v.shape == ():
        return v.item()
    if isinstance(v, np.generic):
        return v.item()
    return v


def open_snapshot(path):
    """Open one snapshot or checkpoint file (raises SphError)."""
    return Snapshot(path)


def snapshot_paths(path):
    """The snapshot files of an output folder, in file order; a file is returned alone."""
    path = str(path)
    if os.path.isdir(path):
        files = sorted(glob.glob(os.path.join(path, "snapshot_*.h5")))
        if not files:
            raise SphError(f"{path}: no snapshot_*.h5 files in this folder")
        return files
    if not os.path.exists(path):
        raise SphError(f"{path}: no such file or folder")
    return [path]


def series(paths):
    """Snapshots of an output folder (or a list of files/folders) in time order."""
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    files = [f for p in paths for f in snapshot_paths(p)]
    snaps = [Snapshot(f) for f in files]
    return sorted(snaps, key=lambda s: (s.time, s.step))


def pick(path, index=None, time=None):
    """One snapshot from a file, or from a folder by index (default: the last) or nearest time."""
    snaps = series(path)
    if time is not None:
        return min(snaps, key=lambda s: abs(s.time - time))
    if index is None:
        return snaps[-1]
    try:
        return snaps[index]
    except IndexError:
        raise SphError(f"{path}: no snapshot {index} (there are {len(snaps)})") from None


def read_table(path, name="diagnostics.csv"):
    """An sph-run CSV table, diagnostics.csv or gauges.csv (or the folder holding it), as a
    dict column -> numpy array.

    Numeric columns are float64 arrays (a dry pressure gauge's `nan` included); text columns
    (dt_limit) are string arrays.
    """
    path = str(path)
    if os.path.isdir(path):
        path = os.path.join(path, name)
    if not os.path.exists(path):
        raise SphError(f"{path}: no such file")
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    if not rows or "time" not in rows[0]:
        raise SphError(f"{path}: not an sph-run table (no 'time' column)")
    head, body = rows[0], rows[1:]
    out = {}
    for i, name in enumerate(head):
        col = [r[i] for r in body if len(r) == len(head)]
        try:
            out[name] = np.array([float(v) for v in col])
        except ValueError:
            out[name] = np.array(col)
    return out


def read_diagnostics(path):
    """diagnostics.csv (or the folder holding it): read_table."""
    return read_table(path, "diagnostics.csv")


def read_gauges(path):
    """gauges.csv of an output folder (docs/output.md) and what each column measures:
    (table, {name: "pressure" | "height"}), the types from the folder's config.resolved.yaml
    (empty when it is missing: a bare gauges.csv)."""
    path = str(path)
    folder = path if os.path.isdir(path) else os.path.dirname(path)
    table = read_table(path, "gauges.csv")
    types = {}
    cfg = os.path.join(folder, "config.resolved.yaml")
    if os.path.exists(cfg):
        with open(cfg) as fh:
            gauges = parse_config(fh.read()).get("output", {}).get("gauges", [])
        types = {g["name"]: g["type"] for g in gauges if isinstance(g, dict)}
    return table, types


# --- SPH interpolation ------------------------------------------------------

def poly6(r, h, dim):
    """Mueller's poly6 kernel W(r, h), the density kernel of `muller` (zero for r >= h)."""
    norm = 4.0 / (math.pi * h ** 8) if dim == 2 else 315.0 / (64.0 * math.pi * h ** 9)
    q = np.clip(h * h - r * r, 0.0, None)
    return norm * q ** 3


def kernel_w(r, h, dim, family="muller"):
    """W(r, h) of each of the simulator's kernel families (include/kernel.h; support h, zero
    for r >= h): `muller` poly6; `cubic_spline` (Monaghan 1992, smoothing length h/2);
    `wendland_c2`, `wendland_c4` (Wendland 1995)."""
    if family == "muller":
        return poly6(r, h, dim)
    r = np.asarray(r, dtype=float)
    if family == "cubic_spline":
        hs = 0.5 * h
        q = r / hs
        s = (10.0 / (7.0 * math.pi) if dim == 2 else 1.0 / math.pi) / hs ** dim
        t = np.clip(2.0 - q, 0.0, None)
        return s * np.where(q < 1.0, 1.0 - 1.5 * q * q + 0.75 * q ** 3, 0.25 * t ** 3)
    q = np.clip(r / h, 0.0, 1.0)
    t = 1.0 - q
    if family == "wendland_c2":
        s = (7.0 / math.pi if dim == 2 else 21.0 / (2.0 * math.pi)) / h ** dim
        return s * t ** 4 * (1.0 + 4.0 * q)
    if family == "wendland_c4":
        s = (9.0 / math.pi if dim == 2 else 495.0 / (32.0 * math.pi)) / h ** dim
        return s * t ** 6 * (1.0 + 6.0 * q + 35.0 / 3.0 * q * q)
    raise SphError(f"unknown kernel family '{family}'")


def interpolate(snap, points, names, kinds=("fluid",), chunk=256):
    """SPH-interpolate fields at points, Shepard-normalised.

    A(x) = sum_j (m_j/rho_j) A_j W(|x - x_j|, h) / sum_j (m_j/rho_j) W(|x - x_j|, h)
    over the particles of `kinds`, with the run's kernel (Snapshot.kernel, kernel_w) and
    support h, as `output.gauges` interpolates during the run. `points` is P x dim (or P x 3); `names` a list of field names (vectors give
    3 columns). Returns a dict name -> array (P or P x 3) and the key "shepard"
    (the denominator: about 1 inside the fluid, 0 where no particle is near;
    there the fields are NaN).
    """
    dim, h = snap.dim, snap.support
    pts = np.atleast_2d(np.asarray(points, dtype=float))[:, :dim]
    xs = np.concatenate([snap.positions(k) for k in kinds])
    vol = np.concatenate([snap.field("mass", k) / snap.field("density", k) for k in kinds])
    vals = {n: np.concatenate([snap.field(n, k) for k in kinds]) for n in names}
    out = {n: np.empty((len(pts),) + v.shape[1:]) for n, v in vals.items()}
    shep = np.empty(len(pts))
    for a in range(0, len(pts), chunk):
        p = pts[a:a + chunk]
        r = np.linalg.norm(p[:, None, :] - xs[None, :, :], axis=2)
        w = kernel_w(r, h, dim, snap.kernel) * vol[None, :]
        s = w.sum(axis=1)
        shep[a:a + chunk] = s
        with np.errstate(invalid="ignore", divide="ignore"):
            for n, v in vals.items():
                out[n][a:a + chunk] = (w @ v) / (s if v.ndim == 1 else s[:, None])
    out["shepard"] = shep
    return out


def fill_fraction(snap, points, kinds=("fluid",)):
    """sum_j (m_j / rho0) W(|x - x_j|, h) at points: about 1 inside the fluid, 0 outside.

    Unlike the Shepard sum it weighs particles by their rest volume, so a few
    scattered, low-density particles (spray, a film on a wall) stay well below 1
    instead of counting as fluid. Only particles inside the points' bounding box
    grown by h are summed.
    """
    dim, h = snap.dim, snap.support
    pts = np.atleast_2d(np.asarray(points, dtype=float))[:, :dim]
    xs = np.concatenate([snap.positions(k) for k in kinds])
    vol = np.concatenate([snap.field("mass", k) for k in kinds]) / snap.rest_density
    near = np.all((xs >= pts.min(axis=0) - h) & (xs <= pts.max(axis=0) + h), axis=1)
    xs, vol = xs[near], vol[near]
    out = np.empty(len(pts))
    for a in range(0, len(pts), 256):
        r = np.linalg.norm(pts[a:a + 256, None, :] - xs[None, :, :], axis=2)
        out[a:a + 256] = kernel_w(r, h, dim, snap.kernel) @ vol
    return out
