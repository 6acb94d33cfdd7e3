#!/usr/bin/env python3
"""make validate: run each validation case, compare it with its reference, plot, pass or fail.

Every case is one entry of CASES (a config in configs/validation/, the spacings to run, a check
function and a threshold). A check prints its error, writes a PNG and a summary.json into
out/validation/<case>/ and copies the PNG to docs/img/validation_<case>.png. Exit 0 when every
case passes, 1 when an error exceeds its threshold, 2 when a run or the reference is missing.

    build/venv/bin/python tools/validate.py                 # every case
    build/venv/bin/python tools/validate.py --case dam_break_2d --rerun
    build/venv/bin/python tools/validate.py --case dam_break_2d --set solver.verlet_skin=0.1
                                            (a variant: its own runs, no doc or image written)

Runs are cached in out/runs/<case>/<knobs>/: a run whose folder holds run.json with the same
arguments, the same `sph-run --version` and the same binary (its SHA-256) is not repeated
(tools/tradeoff.py shares them);
--rerun forces it. SPH_RUN=path picks another binary (e.g. a copy, so that a rebuild of
bin/sph-run during a long sweep does not mix builds).
docs/validation.md explains the cases, the error measures and the thresholds.
"""

import argparse
import json
import math
import os
import shutil
import subprocess
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "tools"))

import numpy as np  # noqa: E402

BIN = os.path.abspath(os.environ.get("SPH_RUN", os.path.join(ROOT, "bin", "sph-run")))
OUT = os.path.join(ROOT, "out", "validation")
RUNS = os.path.join(ROOT, "out", "runs")      # run folders, shared with tools/tradeoff.py
IMG = os.path.join(ROOT, "docs", "img")
# the published measurements, shipped with their source in the file's header
MARTIN_MOYCE = os.path.join(ROOT, "configs", "validation", "martin_moyce_1952_n2.csv")
G = 9.81


class ValidationError(Exception):
    """A run failed or a reference is missing (exit 2)."""


# --- checker functions: pure, tested on synthetic data in tests/tools/test_validate.py ------

def load_martin_moyce(path=MARTIN_MOYCE):
    """The Martin & Moyce (1952) n^2 = 2 surge-front table as arrays (T, Z)."""
    if not os.path.exists(path):
        raise ValidationError(
            f"{os.path.normpath(path)}: Martin & Moyce reference data missing (it is part of "
            "the repository: restore it with git checkout)")
    rows = [ln.split(",") for ln in open(path) if ln.strip() and not ln.startswith("#")]
    data = np.array([[float(a), float(b)] for a, b in rows[1:]])
    return data[:, 0], data[:, 1]


def front_error(t_sim, z_sim, t_ref, z_ref, z_max, t_min=-np.inf, delay=0.0):
    """Error of a simulated surge front Z(T) against reference points, up to Z = z_max.

    Uses the reference points with z_ref < z_max (before the front reaches the far wall) and
    T >= t_min that lie inside the simulated time range; the simulated Z is linearly
    interpolated at each T - delay (delay > 0: the experiment started that much later).
    Returns dict: rms_rel (root mean square of (Z_sim - Z_ref)/Z_ref), max_abs (largest
    |Z_sim - Z_ref|), n (points used), z_at (simulated Z at each used T).
    """
    t_sim, z_sim = np.asarray(t_sim, float), np.asarray(z_sim, float)
    t_ref, z_ref = np.asarray(t_ref, float), np.asarray(z_ref, float)
    use = ((z_ref < z_max) & (t_ref >= t_min) & (t_ref - delay >= t_sim.min())
           & (t_ref - delay <= t_sim.max()))
    if not use.any():
        raise ValidationError("no reference point inside the simulated range")
    z_at = np.interp(t_ref[use] - delay, t_sim, z_sim)
    d = z_at - z_ref[use]
    return {"rms_rel": float(np.sqrt(np.mean((d / z_ref[use]) ** 2))),
            "max_abs": float(np.max(np.abs(d))), "n": int(use.sum()),
            "t_ref": t_ref[use].tolist(), "z_ref": z_ref[use].tolist(), "z_at": z_at.tolist()}


def hydrostatic_error(y, p, level, rho0, g, lo=0.1, hi=0.9, ref=None):
    """Pressure error against p = rho0 g (level - y) on y in [lo, hi] x level (or against
    `ref`, the reference pressure at every y, when given).

    Returns dict: rms (root mean square error / (rho0 g level)), bottom (relative error of the
    lowest sample in the band), n, slope (-dp/dy of the least-squares line over rho0 g: 1 is
    hydrostatic) and shape (RMS deviation from that line / (rho0 g level): the noise, apart
    from a wrong slope). NaN samples (no fluid in reach) are an error.
    """
    y, p = np.asarray(y, float), np.asarray(p, float)
    band = (y >= lo * level) & (y <= hi * level)
    if not band.any() or np.isnan(p[band]).any():
        raise ValidationError("pressure profile has no samples or NaN inside the water")
    ref = rho0 * g * (level - y[band]) if ref is None else np.asarray(ref, float)[band]
    scale = rho0 * g * level
    i0 = int(np.argmin(y[band]))
    slope, icept = np.polyfit(y[band], p[band], 1)
    shape = p[band] - (slope * y[band] + icept)
    return {"rms": float(np.sqrt(np.mean((p[band] - ref) ** 2)) / scale),
            "bottom": float((p[band][i0] - ref[i0]) / ref[i0]), "n": int(band.sum()),
            "slope": float(-slope / (rho0 * g)), "shape": float(np.sqrt(np.mean(shape ** 2)) / scale)}


def hydrostatic_compressible(y, depth, rho0, g, eos):
    """The weakly compressible model's own hydrostatic state: dp/dy = -rho(p) g with the run's
    equation of state, p = 0 at the free surface y = L, and the column's mass that of the
    uncompressed fill, int_0^L rho dy = rho0 depth. The column is shorter than `depth`, by
    about g depth^2 / (2 c0^2): the offset every spacing shows against rho0 g (depth - y).

    Tait, p = B ((rho/rho0)^gamma - 1), B = rho0 c0^2 / gamma: rho/rho0 = (1 + a (L - y))^(1 /
    (gamma - 1)), a = (gamma - 1) g / c0^2, and the mass gives L in closed form. Linear, p = k
    (rho - rho0): rho/rho0 = exp(g (L - y) / k). A background pressure adds to p. Returns
    (p at y, L)."""
    y = np.asarray(y, float)
    bg = float(eos.get("background_pressure", 0.0))
    if eos["type"] == "tait":
        c0, gam = float(eos["sound_speed"]), float(eos["gamma"])
        if not c0 > 0:
            raise ValidationError("hydrostatic reference: the Tait EOS needs sound_speed > 0")
        if gam == 1.0:   # the limit of the power law: the linear case with k = c0^2
            return hydrostatic_compressible(y, depth, rho0, g, {"type": "linear",
                                                                "stiffness": c0 * c0,
                                                                "background_pressure": bg})
        a = (gam - 1.0) * g / (c0 * c0)
        level = ((1.0 + a * gam * depth / (gam - 1.0)) ** ((gam - 1.0) / gam) - 1.0) / a
        x = (1.0 + a * np.clip(level - y, 0.0, None)) ** (1.0 / (gam - 1.0))
        return rho0 * c0 * c0 / gam * (x ** gam - 1.0) + bg, level
    k = float(eos["stiffness"])
    level = k / g * math.log1p(g * depth / k)
    return k * rho0 * np.expm1(g * np.clip(level - y, 0.0, None) / k) + bg, level


def energy_drift(t, total, kinetic):
    """Energy conservation of one run: max |E(t) - E(0)| and E(end) - E(0), both over the
    initial kinetic energy K(0) (the energy the collision has to convert; E(0) also holds the
    lattice's own elastic energy, which some kernels' summed density gives)."""
    t, total = np.asarray(t, float), np.asarray(total, float)
    k0 = float(kinetic[0])
    if not k0 > 0:
        raise ValidationError("energy case: no kinetic energy at t = 0")
    de = total - total[0]
    return {"max": float(np.abs(de).max() / k0), "end": float(de[-1] / k0),
            "t_end": float(t[-1])}


def convergence_order(dx, err):
    """Observed order p of err ~ C dx^p: least-squares slope of log err on log dx."""
    dx, err = np.log(np.asarray(dx, float)), np.log(np.asarray(err, float))
    if len(dx) < 2:
        return float("nan")
    return float(np.polyfit(dx, err, 1)[0])


def self_convergence_order(coarse, mid, fine, ratio=2.0):
    """Order from three solutions with spacing ratio r: log(|c - m| / |m - f|) / log r.

    Inputs are arrays of the same quantity at the same sample points (or scalars); the
    differences are measured in the root mean square.
    """
    c, m, f = (np.atleast_1d(np.asarray(a, float)) for a in (coarse, mid, fine))
    d1, d2 = np.sqrt(np.mean((c - m) ** 2)), np.sqrt(np.mean((m - f) ** 2))
    if d2 == 0 or d1 == 0:
        return float("nan")
    return float(math.log(d1 / d2) / math.log(ratio))


def poiseuille_series(y, t, force, nu, width, terms=200):
    """Start-up Poiseuille flow between plates at rest at y = 0 and y = width, driven from rest
    by the body force `force` along them (Morris, Fox & Zhu 1997, eq. 21):

        v_x(y, t) = F / (2 nu) y (L - y)
                    - sum_n 4 F L^2 / (nu pi^3 (2n+1)^3) sin((2n+1) pi y / L)
                      exp(-(2n+1)^2 pi^2 nu t / L^2)

    The sum is the sine series of the steady parabola (so v = 0 at t = 0); its terms fall as
    1 / (2n+1)^3 at t = 0 and faster after, so 200 terms leave less than 1e-6 of v_max.
    """
    y = np.asarray(y, float)
    v = force / (2.0 * nu) * y * (width - y)
    for n in range(terms):
        k = 2 * n + 1
        v = v - 4.0 * force * width ** 2 / (nu * math.pi ** 3 * k ** 3) * \
            np.sin(k * math.pi * y / width) * math.exp(-k * k * math.pi ** 2 * nu * t / width ** 2)
    return v


def biesel(period, depth, g=G):
    """Linear piston wave-maker theory (Biesel & Suquet 1951): the wave number k of the
    dispersion relation omega^2 = g k tanh(k d) (Newton's method from the shallow-water
    k = omega / sqrt(g d)), the height-to-stroke ratio H / S = 2 (cosh 2kd - 1) /
    (sinh 2kd + 2kd), the wavelength and the group velocity c_g = (omega / k) (1 + 2kd /
    sinh 2kd) / 2. Returns dict hs, k, kd, length, cg."""
    w = 2 * math.pi / period
    k = w / math.sqrt(g * depth)
    for _ in range(100):
        f = g * k * math.tanh(k * depth) - w * w
        df = g * math.tanh(k * depth) + g * k * depth / math.cosh(k * depth) ** 2
        step = f / df
        k -= step
        if abs(step) < 1e-15 * k:
            break
    kd = k * depth
    hs = 2 * (math.cosh(2 * kd) - 1) / (math.sinh(2 * kd) + 2 * kd)
    cg = 0.5 * (w / k) * (1 + 2 * kd / math.sinh(2 * kd))
    return {"hs": hs, "k": k, "kd": kd, "length": 2 * math.pi / k, "cg": cg}


def wave_heights(t, eta, period, t_from, t_to=None):
    """Crest-to-trough height of each whole period of the elevation eta(t) between t_from and
    t_to (default: the last sample): max - min over [t_from + i T, t_from + (i + 1) T).
    Returns a list (empty when not one whole period fits)."""
    t, eta = np.asarray(t, float), np.asarray(eta, float)
    t_to = t[-1] if t_to is None else t_to
    out = []
    i = 0
    while t_from + (i + 1) * period <= t_to + 1e-12:
        m = (t >= t_from + i * period) & (t < t_from + (i + 1) * period)
        if m.any():
            out.append(float(eta[m].max() - eta[m].min()))
        i += 1
    return out


def penetration(pos, lo, hi):
    """How far fluid positions lie outside the box [lo, hi] (the wall planes), per axis.

    pos: N x d; lo, hi: length d (None for an open side). Returns (depth, count): the largest
    distance any particle is beyond a plane (0 when none is) and how many particles are.
    """
    pos = np.asarray(pos, float)
    out = np.zeros(len(pos))
    for k in range(pos.shape[1]):
        if lo[k] is not None:
            out = np.maximum(out, lo[k] - pos[:, k])
        if hi[k] is not None:
            out = np.maximum(out, pos[:, k] - hi[k])
    return float(max(out.max(initial=0.0), 0.0)), int((out > 0).sum())


def pareto(cost, err):
    """Indices of the points no other point beats in both cost and error (both minimised)."""
    cost, err = np.asarray(cost, float), np.asarray(err, float)
    keep = []
    for i in range(len(cost)):
        dominated = np.any((cost <= cost[i]) & (err <= err[i]) & ((cost < cost[i]) | (err < err[i])))
        if not dominated and np.isfinite(err[i]):
            keep.append(i)
    return sorted(keep, key=lambda i: cost[i])


# --- geometry: walls 'layers' spacings thick for any spacing ------------------------------

def wall_layers(support_factor):
    """Wall thickness in spacings: at least 3 and more than the kernel support h."""
    return max(3, math.ceil(support_factor + 0.5))


def tank_sets(tank, top, dx, support_factor):
    """--set overrides for a tank of interior [0, tank] (2D: x; 3D: x, y) and walls up to top.

    Blocks must be in the order of configs/validation/*: fluid, floor, x0, x1 (, y0, y1).
    """
    w = wall_layers(support_factor) * dx
    dim = len(tank) + 1
    fmt = lambda v: "[" + ",".join(f"{a:.10g}" for a in v) + "]"  # noqa: E731
    if dim == 2:
        (lx,) = tank
        boxes = [([-w, -w], [lx + w, 0]), ([-w, 0], [0, top]), ([lx, 0], [lx + w, top])]
        dom = ([-w, -w], [lx + w, top])
    else:
        lx, ly = tank
        boxes = [([-w, -w, -w], [lx + w, ly + w, 0]), ([-w, -w, 0], [0, ly + w, top]),
                 ([lx, -w, 0], [lx + w, ly + w, top]), ([0, -w, 0], [lx, 0, top]),
                 ([0, ly, 0], [lx, ly + w, top])]
        dom = ([-w] * 3, [lx + w, ly + w, top])
    sets = [f"domain.min={fmt(dom[0])}", f"domain.max={fmt(dom[1])}"]
    for i, (a, b) in enumerate(boxes, start=1):
        sets += [f"blocks.{i}.min={fmt(a)}", f"blocks.{i}.max={fmt(b)}"]
    return sets


# --- running --------------------------------------------------------------------------------

def channel_sets(width, length, dx, support_factor):
    """--set overrides for a channel of fluid [0, length] x [0, width], periodic along x, with
    plates wall_layers() spacings thick below and above (blocks: fluid, bottom, top)."""
    w = wall_layers(support_factor) * dx
    fmt = lambda v: "[" + ",".join(f"{a:.10g}" for a in v) + "]"  # noqa: E731
    boxes = [([0, 0], [length, width]), ([0, -w], [length, 0]), ([0, width], [length, width + w])]
    sets = [f"domain.min={fmt([0, -w])}", f"domain.max={fmt([length, width + w])}"]
    for i, (a, b) in enumerate(boxes):
        sets += [f"blocks.{i}.min={fmt(a)}", f"blocks.{i}.max={fmt(b)}"]
    return sets


def sph_version():
    return subprocess.run([BIN, "--version"], capture_output=True, text=True).stdout.strip()


_BIN_DIGEST = {}


def bin_digest(path=BIN):
    """SHA-256 of the binary: the run cache's key, since `--version` names the commit its
    main.o was compiled at, which a rebuild of other objects does not change."""
    st = os.stat(path)
    key = (path, st.st_mtime_ns, st.st_size)
    if key not in _BIN_DIGEST:
        import hashlib
        with open(path, "rb") as fh:
            _BIN_DIGEST[key] = hashlib.sha256(fh.read()).hexdigest()
    return _BIN_DIGEST[key]


def run(config, out, knobs, extra_sets=(), rerun=False, threads=1):
    """Run sph-run (cached) into `out` with knobs (dict key -> value as --set); return its report."""
    sets = [f"{k}={v}" for k, v in sorted(knobs.items())] + list(extra_sets)
    cmd = [BIN, "--quiet", "--threads", str(threads), "--overwrite", "--output", out,
           "--report", os.path.join(out, "report.json")] + \
        [a for s in sets for a in ("--set", s)] + [config]
    stamp = os.path.join(out, "run.json")
    key = {"cmd": [os.path.relpath(c, ROOT) if os.path.isabs(c) else c for c in cmd[1:]
                   if not c.startswith(out)],      # the folder itself may move
           "version": sph_version(), "binary": bin_digest()}
    if not rerun and os.path.exists(stamp):
        with open(stamp) as fh:
            old = json.load(fh)
        if old.get("key") == key:
            return old["report"]
    os.makedirs(out, exist_ok=True)
    print("  $ " + " ".join(os.path.relpath(c, ROOT) if c.startswith(ROOT) else c for c in cmd),
          flush=True)
    res = subprocess.run(cmd, capture_output=True, text=True)
    with open(os.path.join(out, "stderr.txt"), "w") as fh:
        fh.write(res.stderr)
    if res.returncode != 0:
        raise ValidationError(f"{config}: sph-run exited {res.returncode} "
                              f"(see {out}/stderr.txt):\n{res.stderr[-2000:]}")
    with open(os.path.join(out, "report.json")) as fh:
        report = json.load(fh)
    with open(stamp, "w") as fh:
        json.dump({"key": key, "report": report}, fh, indent=1)
    return report


def _snaps(out):
    import sphio
    return sphio.series(out)


# --- cases ------------------------------------------------------------------------------------

def dam_front(out):
    """(T, Z) of the surge front (largest fluid x over a = 1 m) of a 2D dam-break run."""
    a = 1.0
    ts, zs = [], []
    for s in _snaps(out):
        ts.append(s.time * math.sqrt(2 * G / a))
        zs.append(s.positions()[:, 0].max() / a)
    return np.array(ts), np.array(zs)


def front_delay(t_sim, z_sim, t_ref, z_ref, z_max=4.0, delays=np.arange(0.0, 0.5001, 0.001)):
    """The start delay of the experiment (its gate's removal, in T) that fits the simulated
    front best: the delay of `delays` with the smallest RMS relative error, and that error."""
    errs = [front_error(t_sim, z_sim, t_ref, z_ref, z_max, delay=d)["rms_rel"] for d in delays]
    i = int(np.argmin(errs))
    return float(delays[i]), float(errs[i])


def measure_dam_2d(out):
    """Front error of one 2D dam-break run against Martin & Moyce (Z < 4: before the far wall);
    also over T > 1 only (rms_late: after the collapse's first instants) and after the best
    fitting start delay of the experiment (tau, rms_delay)."""
    t_ref, z_ref = load_martin_moyce()
    t, z = dam_front(out)
    e = front_error(t, z, t_ref, z_ref, z_max=4.0)
    late = front_error(t, z, t_ref, z_ref, z_max=4.0, t_min=1.0)
    e["rms_late"], e["n_late"] = late["rms_rel"], late["n"]
    e["tau"], e["rms_delay"] = front_delay(t, z, t_ref, z_ref)
    e["T"], e["Z"] = t.tolist(), z.tolist()
    return e


def measure_hydrostatic(out, t_from=2.0, level=1.0, width=1.0):
    """Centre-line pressure averaged over the snapshots at t >= t_from vs rho0 g (H - y).

    H is the initial fill height (the water's volume over the tank width), so a fluid that
    has lost height near its free surface shows as an error. Also: kinetic-energy decay and
    the particles' drift from their initial positions.
    """
    import sphio
    snaps = _snaps(out)
    s0 = snaps[0]
    dx = s0.spacing
    y = np.arange(0.5 * dx, level, 0.5 * dx)
    line = np.column_stack([np.full_like(y, 0.5 * width), y])
    late = [s for s in snaps if s.time >= t_from - 1e-9]
    p = np.mean([sphio.interpolate(s, line, ["pressure"])["pressure"] for s in late], axis=0)
    e = hydrostatic_error(y, p, level, s0.rest_density, G)
    # and against the weakly compressible model's own solution: what is left of the error
    # once the model's compression (an O(g H / c0^2) modelling choice) is taken out
    p_wc, level_wc = hydrostatic_compressible(y, level, s0.rest_density, G,
                                              s0.config["physics"]["eos"])
    e_wc = hydrostatic_error(y, p, level, s0.rest_density, G, ref=p_wc)
    e["rms_wc"], e["bottom_wc"], e["level_wc"] = e_wc["rms"], e_wc["bottom"], level_wc
    # the model's own distance from rho0 g (H - y): the floor of `rms` for a scheme that
    # converges to the compressible column
    e["rms_model"] = hydrostatic_error(y, p_wc, level, s0.rest_density, G)["rms"]
    d = sphio.read_diagnostics(out)
    ke, t = d["kinetic_energy"], d["time"]
    e["ke_peak"] = float(ke.max())
    e["ke_late"] = float(ke[t >= t_from].mean())
    # drift of the particles still in the domain at the end (lost ones are counted apart)
    ids0, x0 = s0.raw("ParticleIDs"), s0.positions()
    s1 = snaps[-1]
    ids1, x1 = s1.raw("ParticleIDs"), s1.positions()
    common, i0, i1 = np.intersect1d(ids0, ids1, return_indices=True)
    disp = np.linalg.norm(x1[i1] - x0[i0], axis=1) / dx
    e["lost"] = int(len(ids0) - len(common))
    e["drift_rms"], e["drift_max"] = float(np.sqrt(np.mean(disp ** 2))), float(disp.max())
    e["y"], e["p"] = y.tolist(), p.tolist()
    return e


def measure_dam_3d(out, tank=(4.0, 0.6)):
    """3D dam break: deepest wall-plane penetration over all snapshots, particles lost, front."""
    snaps = _snaps(out)
    dx = snaps[0].spacing
    planes = ["x=0", f"x={tank[0]:g}", "y=0", f"y={tank[1]:g}", "z=0"]
    depth, count, rows, worst = 0.0, 0, [], ("none", 0.0)
    for s in snaps:
        x = s.positions()
        dd, c = penetration(x, [0.0, 0.0, 0.0], [tank[0], tank[1], None])
        if dd > depth:
            per = [-x[:, 0].min(), x[:, 0].max() - tank[0], -x[:, 1].min(),
                   x[:, 1].max() - tank[1], -x[:, 2].min()]
            worst = (planes[int(np.argmax(per))], s.time)
        depth, count = max(depth, dd), max(count, c)
        rows.append((s.time, float(x[:, 0].max()), int(s.header.get("NumLost", 0))))
    return {"penetration_max": depth, "penetration_max_dx": depth / dx,
            "penetrating_max": count, "worst_plane": worst[0], "worst_time": worst[1],
            "lost": rows[-1][2], "front_final": rows[-1][1],
            "t": [r[0] for r in rows], "front": [r[1] for r in rows], "spacing": dx}


def measure_taylor_green(out):
    """Taylor-Green vortex: max |v| / U against exp(-2 nu k^2 t), and the velocity L1 error.

    U is the x component of the block's velocity, nu = mu / rho0, k = 2 pi / L (the domain's
    x extent). decay_err: |max|v|/U - exact| / exact at the last snapshot; l1: mean over the
    particles of |v - v_exact(x, t)| over U exp(-2 nu k^2 t), at the last snapshot.
    """
    snaps = _snaps(out)
    s0 = snaps[0]
    cfg = s0.config
    u0 = float(cfg["blocks"][0]["velocity"][0])
    nu = float(cfg["physics"]["viscosity"]["mu"]) / s0.rest_density
    lo, hi = cfg["domain"]["min"], cfg["domain"]["max"]
    k = 2 * math.pi / (float(hi[0]) - float(lo[0]))
    ts, vm = [], []
    for s in snaps:
        ts.append(s.time)
        vm.append(float(s.field("speed").max()) / u0)
    s1 = snaps[-1]
    decay = math.exp(-2 * nu * k * k * s1.time)
    x = s1.positions() - np.array([float(lo[0]), float(lo[1]), 0.0])[: s1.positions().shape[1]]
    ue = -u0 * np.cos(k * x[:, 0]) * np.sin(k * x[:, 1]) * decay
    ve = u0 * np.sin(k * x[:, 0]) * np.cos(k * x[:, 1]) * decay
    vel = s1.field("velocity")
    l1 = float(np.mean(np.hypot(vel[:, 0] - ue, vel[:, 1] - ve)) / (u0 * decay))
    return {"decay_err": abs(vm[-1] - decay) / decay, "vmax_end": vm[-1], "exact_end": decay,
            "l1": l1, "t": ts, "vmax": vm, "nu": nu, "k": k}


def measure_poiseuille(out, times=(0.1, 0.3, 1.0)):
    """Start-up Poiseuille flow: every fluid particle's v_x against Morris's series
    (poiseuille_series) at the snapshots nearest `times`, over v_max = F L^2 / (8 nu).

    l2_<t>, linf_<t>: RMS and largest |v_x - v_exact| / v_max at time t; l2, linf: the
    largest over the times. The plates' surfaces are the fluid block's y bounds. prof_y,
    prof_v: the profile at the last time, the mean v_x / v_max of each particle row.
    """
    snaps = _snaps(out)
    cfg = snaps[0].config
    force = float(cfg["physics"]["body_force"][0])
    nu = float(cfg["physics"]["viscosity"]["mu"]) / snaps[0].rest_density
    y0, y1 = float(cfg["blocks"][0]["min"][1]), float(cfg["blocks"][0]["max"][1])
    width = y1 - y0
    vmax = force * width ** 2 / (8.0 * nu)
    res = {"v_max": vmax, "times": list(times), "l2": 0.0, "linf": 0.0, "tau": nu / width ** 2}
    for t in times:
        s = min(snaps, key=lambda q: abs(q.time - t))
        if abs(s.time - t) > 1e-6 * max(t, 1.0):
            raise ValidationError(f"{out}: no snapshot at t = {t} s (nearest {s.time} s)")
        y = s.positions()[:, 1] - y0
        err = (s.field("velocity")[:, 0] - poiseuille_series(y, s.time, force, nu, width)) / vmax
        l2, linf = float(np.sqrt(np.mean(err ** 2))), float(np.abs(err).max())
        res[f"l2_{t:g}"], res[f"linf_{t:g}"] = l2, linf
        res["l2"], res["linf"] = max(res["l2"], l2), max(res["linf"], linf)
    rows = np.round(y / s.spacing - 0.5).astype(int)
    ids = np.unique(rows)
    res["prof_y"] = [float(np.mean(y[rows == i]) / width) for i in ids]
    res["prof_v"] = [float(np.mean(s.field("velocity")[rows == i, 0]) / vmax) for i in ids]
    res["t_last"] = float(s.time)
    return res


BASE = {"particles.support_factor": 2.5, "solver.loop": "two_pass", "time.safety": 0.25}

# One entry per case: the config, its geometry, the spacings run (the first is the one the
# threshold applies to), the measurement, the error to judge and its threshold.
def measure_still_water(out, t_mid=10.0, t_late=15.0):
    """Long still water (issue 5: >= 20 s): the kinetic energy stays bounded (mean over the
    last 5 s against the mean over 5..10 s and the start-up peak) and the particles do not
    creep: RMS displacement between the snapshots at t_mid and the end, in spacings."""
    import sphio
    d = sphio.read_diagnostics(out)
    ke, t = d["kinetic_energy"], d["time"]
    snaps = _snaps(out)
    dx = snaps[0].spacing
    mid = min(snaps, key=lambda s: abs(s.time - t_mid))
    end = snaps[-1]
    ids0, x0 = mid.raw("ParticleIDs"), mid.positions()
    ids1, x1 = end.raw("ParticleIDs"), end.positions()
    common, i0, i1 = np.intersect1d(ids0, ids1, return_indices=True)
    disp = np.linalg.norm(x1[i1] - x0[i0], axis=1) / dx
    early = ke[(t >= 5.0) & (t < t_mid)].mean()
    late = ke[t >= t_late].mean()
    return {"drift_late_rms": float(np.sqrt(np.mean(disp ** 2))),
            "drift_late_max": float(disp.max()), "ke_peak": float(ke.max()),
            "ke_5_10": float(early), "ke_late": float(late),
            "ke_bounded": bool(late <= max(early, 1e-3 * ke.max())),
            "lost": int(len(ids0) - len(common)), "t_end": float(end.time),
            "t": t.tolist(), "ke": ke.tolist()}


ENERGY_KERNELS = ("cubic_spline", "wendland_c2", "wendland_c4", "muller")
ENERGY_INTEGRATORS = ("symplectic_euler", "leapfrog")
# muller sums density with poly6 and takes the force from the spiky gradient: not a gradient
# system, so it is reported, not held to the threshold (and sph-run warns: docs/physics.md)
ENERGY_NOT_CONSERVING = ("muller",)


def knob_tag(knobs):
    """A variant's suffix for folder names: "_<last key part><value>" per --set knob, sorted
    ("" without knobs)."""
    return "".join(f"_{key.split('.')[-1]}{v}" for key, v in sorted((knobs or {}).items()))


def measure_wavemaker(out, period, stroke, depth, held_from, beach=None):
    """Piston wave-maker: the wave height at each height gauge of gauges.csv (crest to
    trough, the mean over the whole periods from the arrival of the ramped-up train, t_ramp +
    x / c_g + T, to the end, or with `beach` (the x of its toe, m) to the arrival of that
    train's reflection from the toe, t_ramp + T + (2 beach - x) / c_g: the theory is that of
    the progressive wave) against Biesel's H = (H / S) S. The error is the largest
    |H / H_Biesel - 1| of the gauges at x >= held_from (m), past the evanescent modes near the
    piston, that have a whole period to measure; `worst` names that gauge."""
    import sphio
    table, types = sphio.read_gauges(out)
    th = biesel(period, depth)
    h_theory = th["hs"] * stroke
    with open(os.path.join(out, "config.resolved.yaml")) as fh:
        cfg = sphio.parse_config(fh.read())
    points = {g["name"]: g["point"] for g in cfg["output"]["gauges"]}
    ramp = float(cfg["blocks"][0]["motion"].get("ramp", 0.0))
    gauges = []
    for name, kind in types.items():
        if kind != "height":
            continue
        x = float(points[name][0])
        t_from = ramp + x / th["cg"] + period
        t_to = None if beach is None else ramp + period + (2 * beach - x) / th["cg"]
        t_to = min(t_to, float(table["time"][-1])) if t_to is not None else None
        hs = wave_heights(table["time"], table[name], period, t_from, t_to)
        g = {"name": name, "x": x, "periods": len(hs), "t_from": t_from, "t_to": t_to,
             "height": None, "ratio": None, "spread": None}
        if hs:
            g.update(height=float(np.mean(hs)), ratio=float(np.mean(hs)) / h_theory,
                     spread=float((max(hs) - min(hs)) / h_theory))
        gauges.append(g)
    gauges.sort(key=lambda g: g["x"])
    held = [g for g in gauges if g["x"] >= held_from - 1e-9 and g["periods"]]
    if not held:
        raise ValidationError(f"{out}: no height gauge at x >= {held_from:g} m with a whole "
                              "period to measure (time.end too short, or the beach too near)")
    worst = max(held, key=lambda g: abs(g["ratio"] - 1.0))
    return {"period": period, "theory": th, "h_theory": h_theory, "gauges": gauges,
            "worst": worst["name"], "worst_x": worst["x"],
            "error": abs(worst["ratio"] - 1.0)}


def check_wavemaker(name, rerun=False, knobs=None):
    """Piston wave-maker: the wave height H at the gauges against Biesel's theory, for each
    period; passes when every gauge from x = held_from on that has a whole period before the
    beach's reflection (measure_wavemaker) is within the threshold for every period."""
    c = CASES[name]
    print(f"{name}: {c['label']}")
    ok, results, rows = True, {}, []
    jobs = {}
    for period in c["periods"]:
        k = dict(BASE, **c.get("base", {}), **(knobs or {}), **{"blocks.0.motion.period": period,
                                           "blocks.0.motion.ramp": period})
        tag = f"T{period:g}" + knob_tag(knobs)
        jobs[period] = (os.path.join(RUNS, name, tag), k)
    # one thread each, the periods side by side (the two runs are the case's whole cost)
    from concurrent.futures import ThreadPoolExecutor
    with ThreadPoolExecutor(max_workers=min(len(jobs), os.cpu_count() or 1)) as pool:
        futures = {p: pool.submit(run, os.path.join(ROOT, c["config"]), out, k, (), rerun)
                   for p, (out, k) in jobs.items()}
        reports = {p: f.result() for p, f in futures.items()}
    for period in c["periods"]:
        out, rep = jobs[period][0], reports[period]
        e = measure_wavemaker(out, period, c["stroke"], c["depth"], c["held_from"],
                              c.get("beach"))
        passed = e["error"] <= c["threshold"]
        ok = ok and passed
        results[period] = e
        th = e["theory"]
        print(f"  T = {period:g} s: kd = {th['kd']:.3f}, L = {th['length']:.2f} m, Biesel H / S "
              f"= {th['hs']:.3f}, H = {e['h_theory'] * 100:.2f} cm ({rep['particles']} "
              f"particles, {rep['steps']} steps, {rep['wall_s']:.1f} s)")
        for g in e["gauges"]:
            if not g["periods"]:
                print(f"    x = {g['x']:g} m ({g['x'] / th['length']:.2f} L): no whole period "
                      f"between t = {g['t_from']:.2f} s and the reflection at "
                      f"{g['t_to']:.2f} s: not held")
                continue
            held = g["x"] >= c["held_from"] - 1e-9
            verdict = ("pass" if abs(g["ratio"] - 1.0) <= c["threshold"] else "FAIL") \
                if held else "not held"
            print(f"    x = {g['x']:g} m ({g['x'] / th['length']:.2f} L): H / H_Biesel = "
                  f"{g['ratio']:.3f} over {g['periods']} periods from t = {g['t_from']:.2f} s"
                  + (f" to {g['t_to']:.2f} s" if g["t_to"] is not None else "")
                  + f" (spread {g['spread']:.3f})  {verdict}")
        rows.append(f"| {name} | T = {period:g} s | {rep['particles']} | {rep['steps']} | "
                    f"{rep['wall_s']:.1f} | H / H_Biesel at x = " + ", ".join(
                        f"{g['x']:g}: {g['ratio']:.3f}" for g in e["gauges"] if g["periods"])
                    + f" m | "
                    f"{c['threshold']} at x >= {c['held_from']:g} m ({'pass' if passed else 'FAIL'}) |")
    print(f"  {'PASS' if ok else 'FAIL'}: |H / H_Biesel - 1| <= {c['threshold']} at "
          f"every gauge from x = {c['held_from']:g} m for T = "
          + ", ".join(f"{p:g}" for p in c["periods"]) + " s")
    save_case(name, knobs, lambda png: plot_wavemaker(name, results, png),
              {"case": name, "threshold": c["threshold"], "passed": ok,
               "by_period": {str(p): e for p, e in results.items()}})
    if not knobs:
        TABLE.extend(rows)
    return ok


def standing_wave_theory(length, depth, g=G):
    """The first sloshing mode of a closed tank: k = pi / L, omega^2 = g k tanh(k d); its
    period (s)."""
    k = math.pi / length
    return 2 * math.pi / math.sqrt(g * k * math.tanh(k * depth))


def measure_standing(out, length, depth, t_from=0.5):
    """A standing wave: the period from the mean interval between up-crossings of the gauge
    h0's mean level after t_from (linear between samples), the crest-to-trough height of each
    whole period after t_from (wave_heights), and the damping: the height's ratio over one
    period, exp(slope * T) of a least-squares line through log H."""
    import sphio
    table, _ = sphio.read_gauges(out)
    t, h = np.asarray(table["time"], float), np.asarray(table["h0"], float)
    m = t >= t_from
    t, e = t[m], h[m] - h[m].mean()
    up = np.where((e[:-1] < 0) & (e[1:] >= 0))[0]
    if len(up) < 3:
        raise ValidationError(f"{out}: fewer than 3 up-crossings of the mean level after "
                              f"t = {t_from:g} s: no wave to measure")
    tc = t[up] - e[up] * (t[up + 1] - t[up]) / (e[up + 1] - e[up])
    period = float(np.mean(np.diff(tc)))
    hs = wave_heights(t, e, period, tc[0])
    slope = np.polyfit(np.arange(len(hs)) * period, np.log(hs), 1)[0] if len(hs) > 1 else 0.0
    theory = standing_wave_theory(length, depth)
    return {"period": period, "period_theory": theory, "period_err": abs(period / theory - 1),
            "heights": hs, "per_period": float(math.exp(slope * period)),
            "damping": float(1 - math.exp(slope * period))}


def check_standing(name, rerun=False, knobs=None):
    """Standing wave: period against linear theory and the loss of height per period, at
    each kernel support of the case; passes when the held support keeps both within their
    thresholds (the others are printed: the trade)."""
    c = CASES[name]
    print(f"{name}: {c['label']}")
    ok, by_sf, rows, outs = True, {}, [], {}
    for sf in c["support_factors"]:
        k = dict(BASE, **(knobs or {}), **{"particles.support_factor": sf})
        tag = f"sf{sf:g}" + knob_tag(knobs)
        out = outs[sf] = os.path.join(RUNS, name, tag)
        rep = run(os.path.join(ROOT, c["config"]), out, k, rerun=rerun)
        e = measure_standing(out, c["length"], c["depth"])
        held = sf == c["held"]
        passed = e["period_err"] <= c["period_threshold"] and e["damping"] <= c["threshold"]
        ok = ok and (passed or not held)
        by_sf[str(sf)] = dict(e, wall_s=rep["wall_s"], steps=rep["steps"], held=held)
        verdict = ("pass" if passed else "FAIL") if held else "not held"
        print(f"  support {sf:g} dx: period {e['period']:.3f} s (theory "
              f"{e['period_theory']:.3f}, {100 * e['period_err']:.1f} %), height lost per "
              f"period {100 * e['damping']:.1f} % over {len(e['heights'])} periods "
              f"({rep['particles']} particles, {rep['steps']} steps, {rep['wall_s']:.1f} s) "
              f"{verdict}")
        rows.append(f"| {name} | support {sf:g} dx | {rep['particles']} | {rep['steps']} | "
                    f"{rep['wall_s']:.1f} | period {100 * e['period_err']:.1f} % off, height "
                    f"-{100 * e['damping']:.1f} % per period | " + (
                        f"{c['period_threshold']}, {c['threshold']} ({verdict})" if held
                        else verdict) + " |")
    print(f"  {'PASS' if ok else 'FAIL'}: at support {c['held']:g} dx, period within "
          f"{100 * c['period_threshold']:g} % of linear theory and at most "
          f"{100 * c['threshold']:g} % of the height lost per period")
    save_case(name, knobs, lambda png: plot_standing(name, outs, png),
              {"case": name, "passed": ok, "by_support": by_sf})
    if not knobs:
        TABLE.extend(rows)
    return ok


def plot_standing(name, outs, path):
    """The elevation at the gauge against time, one line per kernel support."""
    import sphio
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for sf, out in outs.items():
        table, _ = sphio.read_gauges(out)
        h = np.asarray(table["h0"], float)
        ax.plot(table["time"], (h - CASES[name]["depth"]) * 100, lw=0.8,
                label=f"support {sf:g} dx")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("elevation at x = 5 cm [cm]")
    _save_plot(plt, fig, [ax], CASES[name]["label"], path)


def measure_obstacle(out, tol=1e-9):
    """3D dam break against the mesh obstacle: tools/check_scenes.py's checks (no fluid
    deeper than its tolerance in any solid block, the obstacle's mesh included; nothing lost
    or outside the domain; the fluid count kept), and from gauges.csv each pressure probe's
    peak (kPa) and its time and each height gauge's highest reading."""
    import check_scenes
    import sphio
    r = check_scenes.check_output(out, tol=tol)
    table, types = sphio.read_gauges(out)
    t = np.asarray(table["time"], float)
    gauges = []
    for g, kind in types.items():
        v = np.asarray(table[g], float)
        ok = np.isfinite(v)
        k = int(np.argmax(np.where(ok, v, -np.inf))) if ok.any() else None
        gauges.append({"name": g, "type": kind, "peak": float(v[k]) if k is not None else None,
                       "t_peak": float(t[k]) if k is not None else None,
                       "t_first": float(t[ok][0]) if ok.any() else None})
    return dict(r, gauges=gauges, time=t.tolist(),
                series={g: np.asarray(table[g], float).tolist() for g in types})


def plot_obstacle(name, e, path):
    """The obstacle's pressure probes P1-P4 (upstream face) and the height gauges against
    time."""
    plt = _plt()
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(6, 6), sharex=True)
    t = np.asarray(e["time"])
    for g in e["gauges"]:
        v = np.asarray(e["series"][g["name"]])
        if g["type"] == "pressure" and g["name"] in ("P1", "P2", "P3", "P4"):
            a1.plot(t, v / 1e3, lw=0.8, label=g["name"])
        elif g["type"] == "height":
            a2.plot(t, v, lw=0.8, label=g["name"])
    a1.set_ylabel("p [kPa]")
    a2.set_ylabel("water height [m]")
    a2.set_xlabel("t [s]")
    _save_plot(plt, fig, [a1, a2], CASES[name]["label"], path)


def check_obstacle(name, rerun=False, knobs=None):
    """The SPHERIC test 2 geometry with the obstacle from a mesh file: passes when no fluid
    enters a wall or the obstacle and nothing is lost (check_scenes); the probes' peaks are
    printed (no experimental series is shipped to compare them with)."""
    c = CASES[name]
    print(f"{name}: {c['label']}")
    k = dict(BASE, **(knobs or {}))
    tag = "run" + knob_tag(knobs)
    out = os.path.join(RUNS, name, tag)
    rep = run(os.path.join(ROOT, c["config"]), out, k, rerun=rerun)
    e = measure_obstacle(out, c["threshold"])
    print(f"  {rep['particles']} particles, {rep['steps']} steps to t = {e['t_end']:g} s, "
          f"{rep['wall_s']:.1f} s: deepest fluid in a wall {e['depth_dx']:.3f} dx "
          f"({e['worst_block'] or 'none'}), lost {e['lost']}, fluid {e['n_first']} -> "
          f"{e['n_last']}")
    for g in e["gauges"]:
        if g["peak"] is None:
            print(f"    {g['name']} ({g['type']}): no fluid reached it")
        elif g["type"] == "pressure":
            print(f"    {g['name']}: first wet at t = {g['t_first']:.3f} s, peak "
                  f"{g['peak'] / 1e3:.2f} kPa at t = {g['t_peak']:.3f} s")
        else:
            print(f"    {g['name']}: highest {g['peak']:.3f} m at t = {g['t_peak']:.3f} s")
    ok = e["passed"]
    print(f"  {'PASS' if ok else 'FAIL'}: no fluid in any wall, nothing lost"
          + ("" if ok else ": " + "; ".join(e["reasons"])))
    summary = {k2: v for k2, v in e.items() if k2 not in ("time", "series")}
    save_case(name, knobs, lambda png: plot_obstacle(name, e, png),
              {"case": name, "passed": ok, **summary})
    p1 = next((g for g in e["gauges"] if g["name"] == "P1"), None)
    if not knobs:
        TABLE.append(f"| {name} | {e['spacing']:g} | {rep['particles']} | {rep['steps']} | "
                     f"{rep['wall_s']:.1f} | deepest in a wall {e['depth_dx']:.3f} dx, lost "
                     f"{e['lost']}" + (f"; P1 peak {p1['peak'] / 1e3:.2f} kPa at "
                                       f"{p1['t_peak']:.3f} s" if p1 and p1['peak'] else "")
                     + f" | no fluid in walls, 0 lost ({'pass' if ok else 'FAIL'}) |")
    return ok


def check_energy(name, rerun=False, knobs=None):
    """Inviscid collision: total energy drift for every kernel and both integrators."""
    import sphio
    c = CASES[name]
    print(f"{name}: {c['label']}")
    ok, by_run, rows = True, {}, []
    for kernel in ENERGY_KERNELS:
        for integ in ENERGY_INTEGRATORS:
            k = dict(BASE, **(knobs or {}), **{"physics.kernel": kernel, "time.integrator": integ})
            tag = f"{kernel}_{integ}" + knob_tag(knobs)
            out = os.path.join(RUNS, name, tag)
            rep = run(os.path.join(ROOT, c["config"]), out, k, rerun=rerun)
            d = sphio.read_diagnostics(os.path.join(out, "diagnostics.csv"))
            e = energy_drift(d["time"], d["total_energy"], d["kinetic_energy"])
            held = kernel not in ENERGY_NOT_CONSERVING
            passed = e["max"] <= c["threshold"] if held else None
            ok = ok and passed is not False
            by_run[tag] = dict(e, wall_s=rep["wall_s"], steps=rep["steps"], held=held)
            verdict = ("pass" if passed else "FAIL") if held else "not held (warned)"
            print(f"  {kernel:<13} {integ:<17} max |dE|/K0 = {e['max']:.4f}, at t = "
                  f"{e['t_end']:g} s {e['end']:+.4f}  ({rep['particles']} particles, "
                  f"{rep['steps']} steps, {rep['wall_s']:.1f} s) {verdict}")
            rows.append(f"| {name} | {kernel}, {integ} | {rep['particles']} | {rep['steps']} | "
                        f"{rep['wall_s']:.1f} | max \\|dE\\|/K0 = {e['max']:.4f}, end "
                        f"{e['end']:+.4f} | " + (f"{c['threshold']} ({verdict})" if held
                                                 else verdict) + " |")
    print(f"  {'PASS' if ok else 'FAIL'}: max |dE|/K0 <= {c['threshold']} for "
          + ", ".join(k for k in ENERGY_KERNELS if k not in ENERGY_NOT_CONSERVING))
    d = os.path.join(OUT, name)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, "summary.json"), "w") as fh:
        json.dump({"case": name, "threshold": c["threshold"], "passed": ok, "runs": by_run},
                  fh, indent=1)
    if not knobs:
        TABLE.extend(rows)
    return ok


CASES = {
    "hydrostatic_2d": {
        "config": "configs/validation/hydrostatic_2d.yaml", "tank": (1.0,), "top": 1.5,
        "spacings": [0.02, 0.04, 0.01, 0.005], "measure": measure_hydrostatic,
        "error": "rms", "threshold": 0.05,
        "label": "centre-line pressure RMS error / (rho0 g H), t = 2..3 s"},
    "dam_break_2d": {
        "config": "configs/validation/dam_break_2d.yaml", "tank": (4.0,), "top": 3.0,
        "spacings": [0.02, 0.04, 0.01, 0.005], "measure": measure_dam_2d,
        "error": "rms_rel", "threshold": 0.20,
        "label": "surge front Z RMS relative error vs Martin & Moyce (Z < 4)"},
    "taylor_green_2d": {
        "config": "configs/validation/taylor_green_2d.yaml", "tank": None, "top": None,
        "base": {"particles.support_factor": 4.0}, "spacings": [0.02, 0.04, 0.01, 0.005],
        "measure": measure_taylor_green, "error": "decay_err", "threshold": 0.10,
        "label": "Taylor-Green Re = 100: max |v| / U at t = 0.5 s vs exp(-8 pi^2 t / Re)"},
    "still_water_20s": {
        "config": "configs/validation/hydrostatic_2d.yaml", "tank": (1.0,), "top": 1.5,
        "base": {"time.end": 20.0, "output.snapshot_interval": 1.0,
                 "output.diagnostics_interval": 0.05},
        "spacings": [0.04], "measure": measure_still_water,
        "error": "drift_late_rms", "threshold": 0.5,
        "label": "still water 20 s: RMS particle drift t = 10..20 s / spacing (energy bounded)"},
    "energy_2d": {
        "config": "configs/validation/energy_collision_2d.yaml", "check": check_energy,
        "threshold": 0.10,
        "label": "inviscid collision, no walls, fixed dt: max |E(t) - E(0)| / K(0) over 0.5 s"},
    "dam_break_3d": {
        "config": "configs/validation/dam_break_3d.yaml", "tank": (4.0, 0.6), "top": 3.0,
        "spacings": [0.06, 0.04], "measure": measure_dam_3d,
        "error": "penetration_max_dx", "threshold": 0.5,
        "label": "deepest fluid penetration beyond a wall plane / spacing (and lost = 0)"},
    "wavemaker_2d": {
        "config": "configs/validation/wavemaker_2d.yaml", "check": check_wavemaker,
        "periods": [1.3, 1.5, 2.0], "stroke": 0.08, "depth": 0.3, "held_from": 1.0, "threshold": 0.10,
        "beach": 6.0,   # its toe: each gauge measured until the train's reflection comes back
        # h = 3 dx: at 2.5 dx the wave lost 10-20 % of its height per metre (docs/validation.md)
        "base": {"particles.support_factor": 3.0},
        "label": "piston wave-maker, d = 0.3 m, S = 8 cm: H / H_Biesel at x = 1..5 m "
                 "(up to 2.55 L), until the beach's reflection"},
    "standing_wave_2d": {
        "config": "configs/validation/standing_wave_2d.yaml", "check": check_standing,
        "length": 1.225, "depth": 0.3, "support_factors": [2.5, 3.0], "held": 3.0,
        "threshold": 0.10, "period_threshold": 0.02,
        "label": "standing wave, L = 1.225 m, d = 0.3 m: period vs linear theory, height lost "
                 "per period"},
    "dam_break_obstacle_3d": {
        "config": "configs/dam_break_obstacle_3d.yaml", "check": check_obstacle,
        "threshold": 1e-9,   # m: check_scenes' depth above which a particle is in a wall
        "label": "3D dam break on a box obstacle from a mesh (SPHERIC test 2 geometry, "
                 "dx = 0.04 m): no fluid in walls, nothing lost; probes printed"},
    "poiseuille_2d": {
        "config": "configs/validation/poiseuille_2d.yaml", "tank": None, "top": None,
        # a channel 1 mm wide and 10 spacings long (periodic: at least 3 cells of h)
        "geometry": lambda dx, sf: channel_sets(1e-3, 10 * dx, dx, sf),
        "spacings": [2.5e-5, 1e-4, 5e-5, 1.25e-5], "measure": measure_poiseuille,
        "error": "l2", "threshold": 0.015,
        "label": "start-up Poiseuille: RMS |v_x - Morris eq. 21| / v_max, worst of t = 0.1, 0.3, 1 s"},
}


def _like(parent, label, base):
    """A case `like` parent: its scene, measure, spacings and threshold, with more knobs."""
    c = dict(CASES[parent], like=parent, label=label)
    c["base"] = {**CASES[parent].get("base", {}), **base}
    return c


# The convergent options (docs/accuracy.md, "Convergence"): the same scenes with the corrected
# pressure gradient and Laplacian (physics.pressure_form: corrected) ...
CASES["hydrostatic_2d_corrected"] = _like(
    "hydrostatic_2d", "corrected gradient: centre-line pressure RMS error / (rho0 g H), t = 2..3 s",
    {"physics.pressure_form": "corrected"})
# ... and with continuity density (which keeps the free surface's density at rho0, where the
# summed one falls short and sets the corrected tank's pressure off by about rho0 g dx / 2),
# the delta-SPH diffusion of Fourtakas et al. and Adami walls, the free surface taking the
# symmetric form (physics.corrected_surface, Marrone et al. 2010's lambda_min < 0.75), without
# which the corrected form with continuity blew up there: order 1.1 against the compressible
# column
CASES["hydrostatic_2d_surface"] = _like(
    "hydrostatic_2d", "corrected, symmetric at the surface, continuity + Fourtakas, Adami walls: "
    "centre-line pressure RMS error / (rho0 g H), t = 2..3 s",
    {"physics.pressure_form": "corrected", "physics.corrected_surface": 0.75,
     "physics.density.method": "continuity", "physics.density.diffusion": "fourtakas",
     "physics.wall.model": "adami"})
# ... with continuity density and the delta+ shift, and c0 = 80 (Mach 0.0125, so that the
# model's compressibility stays below the scheme's error down to dx = 0.005): velocity L1
# order 1.62
CASES["taylor_green_2d_corrected"] = _like(
    "taylor_green_2d",
    "Taylor-Green, corrected + continuity + delta+, c0 = 80: max |v| / U at t = 0.5 s",
    {"physics.pressure_form": "corrected", "physics.density.method": "continuity",
     "physics.shifting.repulsion": 0.2, "physics.eos.sound_speed": 80})
# ... and on the channel flow
CASES["poiseuille_2d_corrected"] = _like(
    "poiseuille_2d", "corrected Laplacian: start-up Poiseuille RMS |v_x - Morris eq. 21| / v_max",
    {"physics.pressure_form": "corrected"})
# the transport-velocity formulation (Adami, Hu & Adams 2013) in place of the shift, with
# p_b = 2 rho0 c0^2: leapfrog's drift takes half the background push of a step (eq. 13), and
# at p_b = rho0 c0^2 the coarse runs decayed 11-13 % too fast (docs/accuracy.md)
CASES["taylor_green_2d_transport"] = _like(
    "taylor_green_2d", "Taylor-Green, transport velocity p_b = 2 rho0 c0^2: max |v| / U at t = 0.5 s",
    {"physics.shifting.coefficient": 0, "physics.transport_velocity.background_pressure": 2.0e5})


def case_run(name, dx, knobs=None, rerun=False, root=RUNS):
    """Run case `name` at spacing dx with knobs over BASE; return (out folder, report)."""
    c = CASES[name]
    k = dict(BASE, **c.get("base", {}), **(knobs or {}))
    k["particles.spacing"] = dx
    tag = "dx%g" % dx + "".join(
        "_%s%s" % (key.split(".")[-1], v) for key, v in sorted(k.items())
        if key != "particles.spacing" and BASE.get(key) != v)
    # a case `like` another (the same scene with other scheme options) shares its run folders
    out = os.path.join(root, c.get("like", name), tag)
    sf = float(k["particles.support_factor"])
    geom = c["geometry"](dx, sf) if "geometry" in c else \
        [] if c["tank"] is None else tank_sets(c["tank"], c["top"], dx, sf)
    rep = run(os.path.join(ROOT, c["config"]), out, k, geom, rerun=rerun)
    return out, rep


def update_doc(path, name, text):
    """Replace the text between <!-- begin NAME --> and <!-- end NAME --> in a Markdown file."""
    if not os.path.exists(path):
        return False
    doc = open(path).read()
    a, b = f"<!-- begin {name} -->", f"<!-- end {name} -->"
    if a not in doc or b not in doc:
        return False
    head, rest = doc.split(a, 1)
    tail = rest.split(b, 1)[1]
    with open(path, "w") as fh:
        fh.write(head + a + "\n" + text.rstrip("\n") + "\n" + b + tail)
    return True


# --- plots ------------------------------------------------------------------------------------

def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save_plot(plt, fig, axes, title, path):
    """Every case's plot: `title` (the case's label) over the first axes, a legend on each,
    the figure saved to `path` at 80 dpi and closed."""
    axes[0].set_title(title, fontsize=8)
    for ax in axes:
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def plot_case(name, results, path, kind=None):
    """The case's comparison plot; kind: the case whose plot it is (CASES' `like`), name's own
    by default."""
    kind = kind or name
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4))
    if kind == "dam_break_2d":
        t_ref, z_ref = load_martin_moyce()
        for dx, e in sorted(results.items()):
            ax.plot(e["T"], e["Z"], label=f"sph-run dx = {dx:g} m")
        ax.plot(t_ref, z_ref, "ko", label="Martin & Moyce (1952)")
        ax.axhline(4.0, color="grey", lw=0.8, ls="--")
        ax.set_xlabel("T = t sqrt(2g/a)")
        ax.set_ylabel("Z = x_front / a")
        ax.set_xlim(0, 3.5)
        ax.set_ylim(0.8, 4.5)
    elif kind == "hydrostatic_2d":
        for dx, e in sorted(results.items()):
            ax.plot(np.array(e["p"]) / 1e3, e["y"], label=f"sph-run dx = {dx:g} m")
        y = np.linspace(0, 1, 11)
        ax.plot(1000 * G * (1 - y) / 1e3, y, "k--", label="rho0 g (H - y)")
        ax.plot(2000 * G * (1 - y) / 1e3, y, ":", color="grey",
                label="2 rho0 g (H - y): equilibrium of pressure_form muller")
        ax.set_xlabel("pressure on x = 0.5 m, mean over t = 2..3 s [kPa]")
        ax.set_ylabel("y [m]")
    elif kind == "still_water_20s":
        for dx, e in sorted(results.items()):
            ax.semilogy(e["t"], np.maximum(e["ke"], 1e-12), label=f"kinetic energy, dx = {dx:g} m")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("kinetic energy [J/m]")
    elif kind == "poiseuille_2d":
        for dx, e in sorted(results.items()):
            ax.plot(e["prof_v"], e["prof_y"], ".-", label=f"sph-run dx = {dx:g} m")
        yy = np.linspace(0, 1, 101)
        for t in e["times"]:
            # in units of L and v_max: F = 8 nu, nu = 1, time nu t / L^2
            ax.plot(poiseuille_series(yy, t * e["tau"], 8.0, 1.0, 1.0), yy, "k--", lw=0.8)
        ax.set_xlabel(f"v_x / v_max at t = {e['t_last']:g} s (dashed: Morris eq. 21 at "
                      + ", ".join(f"{t:g}" for t in e["times"]) + " s)")
        ax.set_ylabel("y / L")
    elif kind == "taylor_green_2d":
        for dx, e in sorted(results.items()):
            ax.plot(e["t"], e["vmax"], label=f"sph-run dx = {dx:g} m")
        e = next(iter(results.values()))
        t = np.linspace(0, max(e["t"]), 50)
        ax.plot(t, np.exp(-2 * e["nu"] * e["k"] ** 2 * t), "k--", label="exp(-8 pi^2 t / Re)")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("max |v| / U")
    else:
        for dx, e in sorted(results.items()):
            ax.plot(e["t"], e["front"], label=f"front, dx = {dx:g} m")
        ax.axhline(4.0, color="grey", lw=0.8, ls="--", label="far wall")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("largest fluid x [m]")
    _save_plot(plt, fig, [ax], CASES[name]["label"], path)


def plot_wavemaker(name, results, path):
    """H / H_Biesel against the gauge's distance from the piston, one line per period."""
    c = CASES[name]
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4))
    for period, e in sorted(results.items()):
        gs = [g for g in e["gauges"] if g["periods"]]
        ax.plot([g["x"] for g in gs], [g["ratio"] for g in gs], "o-",
                label=f"T = {period:g} s (kd = {e['theory']['kd']:.2f})")
    ax.axhline(1.0, color="k", ls="--", lw=0.8, label="Biesel (1951)")
    ax.axhspan(1 - c["threshold"], 1 + c["threshold"], color="grey", alpha=0.2)
    ax.axvline(c["held_from"], color="grey", lw=0.8, ls=":")
    ax.set_xlabel("gauge x [m] (piston at 0, beach from 6 m)")
    ax.set_ylabel("H / H_Biesel")
    _save_plot(plt, fig, [ax], c["label"], path)


def save_case(name, knobs, plot, summary):
    """A case's outputs: plot(png) into out/validation/<case>/ (a variant's, --set, into a
    folder of its own) with summary.json beside it; the PNG copied to docs/img/ unless a
    variant."""
    variant = knob_tag(knobs)[1:]
    d = os.path.join(OUT, name, variant) if variant else os.path.join(OUT, name)
    os.makedirs(d, exist_ok=True)
    png = os.path.join(d, "comparison.png")
    plot(png)
    if not variant:
        os.makedirs(IMG, exist_ok=True)
        shutil.copy(png, os.path.join(IMG, f"validation_{name}.png"))
    with open(os.path.join(d, "summary.json"), "w") as fh:
        json.dump(summary, fh, indent=1)


# --- main -------------------------------------------------------------------------------------

def parse_sets(items):
    """--set KEY=VALUE entries as a dict of knobs (ValidationError on a malformed one)."""
    knobs = {}
    for it in items:
        key, eq, val = it.partition("=")
        if not eq or not key:
            raise ValidationError(f"--set {it!r}: expected KEY=VALUE")
        knobs[key] = val
    return knobs


def check_case(name, rerun=False, spacings=None, knobs=None):
    """Run and check case `name`; knobs (a variant, --set) go to every run, and the variant's
    plot and summary stay in out/validation/<case>/<variant>/ (docs/img is not touched)."""
    c = CASES[name]
    kind = c.get("like", name)      # the measures and plots of the case it is like
    if "check" in c:                # a case of its own shape (not a sweep over spacings)
        return c["check"](name, rerun=rerun, knobs=knobs)
    spacings = spacings or c["spacings"]
    results, reports = {}, {}
    for dx in spacings:
        out, rep = case_run(name, dx, knobs, rerun=rerun)
        results[dx], reports[dx] = c["measure"](out), rep
    main_dx = spacings[0]
    err = results[main_dx][c["error"]]
    ok = err <= c["threshold"] and (kind != "dam_break_3d" or results[main_dx]["lost"] == 0) \
        and (kind != "still_water_20s" or (results[main_dx]["ke_bounded"] and
                                            results[main_dx]["lost"] == 0))
    print(f"{name}: {c['label']}")
    for dx in sorted(results):
        e, r = results[dx], reports[dx]
        extra = {"hydrostatic_2d": lambda e: "vs the compressible column %.4f (which is %.4f from "
                 "rho0 g (H - y)), bottom %+.3f, slope %.3f rho0 g, shape %.4f, KE late/peak %.3f, "
                 "drift rms %.2f max %.2f dx"
                 % (e["rms_wc"], e["rms_model"], e["bottom"], e["slope"], e["shape"],
                    e["ke_late"] / e["ke_peak"], e["drift_rms"], e["drift_max"]),
                 "dam_break_2d": lambda e: "max |dZ| %.3f over %d points; T > 1: %.4f over %d; "
                 "best start delay T %.3f: %.4f" % (e["max_abs"], e["n"], e["rms_late"],
                                                     e["n_late"], e["tau"], e["rms_delay"]),
                 "still_water_20s": lambda e: "drift max %.2f dx, KE 15..20 s %.3g J vs 5..10 s %.3g J "
                 "(peak %.3g), bounded %s, lost %d, to t = %.1f s"
                 % (e["drift_late_max"], e["ke_late"], e["ke_5_10"], e["ke_peak"], e["ke_bounded"],
                    e["lost"], e["t_end"]),
                 "taylor_green_2d": lambda e: "max|v|/U %.3f vs exact %.3f, velocity L1 %.3f"
                 % (e["vmax_end"], e["exact_end"], e["l1"]),
                 "poiseuille_2d": lambda e: "L2 / Linf at t = " + ", ".join(
                     "%g s: %.4f / %.4f" % (t, e["l2_%g" % t], e["linf_%g" % t]) for t in e["times"]),
                 "dam_break_3d": lambda e: "penetration %.4f m through %s at t = %.2f s, up to %d "
                 "particles beyond a plane, lost %d, front at t = 1 s: x = %.3f m"
                 % (e["penetration_max"], e["worst_plane"], e["worst_time"], e["penetrating_max"],
                    e["lost"], e["front_final"])}[kind](e)
        print(f"  dx = {dx:<5g} {c['error']} = {e[c['error']]:.4f}   ({extra}; "
              f"{r['particles']} particles, {r['steps']} steps, {r['wall_s']:.1f} s)")
    summary = {"case": name, "error": c["error"], "threshold": c["threshold"], "passed": ok,
               "spacing": main_dx, "value": err,
               "by_spacing": {str(dx): {k: v for k, v in e.items() if not isinstance(v, list)}
                              | {"wall_s": reports[dx]["wall_s"], "steps": reports[dx]["steps"],
                                 "particles": reports[dx]["particles"]}
                              for dx, e in results.items()}}
    if len(results) >= 3:
        dxs = sorted(results)
        summary["order_vs_reference"] = convergence_order(dxs, [results[d][c["error"]] for d in dxs])
        if kind == "hydrostatic_2d":
            summary["order_wc"] = convergence_order(dxs, [results[d]["rms_wc"] for d in dxs])
            print(f"  error vs the compressible column's own solution: order {summary['order_wc']:.2f}")
        if kind == "taylor_green_2d":   # the same snapshot times at every spacing
            cur = [results[d]["vmax"] for d in reversed(dxs)]
            summary["order_l1"] = convergence_order(dxs, [results[d]["l1"] for d in dxs])
            print(f"  velocity L1 error order: {summary['order_l1']:.2f}")
        elif kind == "poiseuille_2d":   # the last profile on a common y grid
            yy = np.linspace(0.1, 0.9, 17)
            cur = [np.interp(yy, results[d]["prof_y"], results[d]["prof_v"]) for d in reversed(dxs)]
            summary["order_linf"] = convergence_order(dxs, [results[d]["linf"] for d in dxs])
            print(f"  Linf error order: {summary['order_linf']:.2f}")
        elif kind == "dam_break_2d":   # on a common T grid
            tt = np.linspace(0.5, 3.0, 26)
            cur = [np.interp(tt, results[d]["T"], results[d]["Z"]) for d in reversed(dxs)]
            summary["order_late"] = convergence_order(dxs, [results[d]["rms_late"] for d in dxs])
            summary["order_delay"] = convergence_order(dxs, [results[d]["rms_delay"] for d in dxs])
            print(f"  error over T > 1: order {summary['order_late']:.2f}; after the fitted start "
                  f"delay: order {summary['order_delay']:.2f}")
        else:                        # the pressure profile on a common y grid
            yy = np.linspace(0.1, 0.9, 17)
            cur = [np.interp(yy, results[d]["y"], results[d]["p"]) for d in reversed(dxs)]
        summary["order_self"] = self_convergence_order(*cur[-3:], ratio=dxs[1] / dxs[0])
        print(f"  observed order: vs reference {summary['order_vs_reference']:.2f}, "
              f"self-convergence {summary['order_self']:.2f}")
    print(f"  {'PASS' if ok else 'FAIL'}: {c['error']} = {err:.4f} at dx = {main_dx:g}, "
          f"threshold {c['threshold']}")
    save_case(name, knobs, lambda png: plot_case(name, results, png, kind), summary)
    rows = []
    for dx in sorted(results):
        e, r = results[dx], reports[dx]
        rows.append(f"| {name} | {dx:g} | {r['particles']} | {r['steps']} | {r['wall_s']:.1f} | "
                    f"{c['error']} = {e[c['error']]:.4f} | "
                    + (f"{c['threshold']} ({'pass' if ok else 'FAIL'})" if dx == main_dx else "")
                    + " |")
    if "order_vs_reference" in summary:
        more = "".join(f", {label} {summary[k]:.2f}" for k, label in
                       (("order_l1", "velocity L1"), ("order_linf", "Linf"),
                        ("order_wc", "vs the compressible column"), ("order_late", "T > 1"),
                        ("order_delay", "after the start delay")) if k in summary)
        rows.append(f"| {name} | order | | | | vs reference {summary['order_vs_reference']:.2f}, "
                    f"self-convergence {summary['order_self']:.2f}{more} | |")
    TABLE.extend(rows)
    return ok


TABLE = []


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", action="append", choices=sorted(CASES), help="only this case (repeatable)")
    ap.add_argument("--rerun", action="store_true", help="ignore cached runs")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a variant: pass this to every run (repeatable); docs are not rewritten")
    args = ap.parse_args(argv)
    if not os.path.exists(BIN):
        print(f"validate: {BIN}: not built (make)", file=sys.stderr)
        return 2
    failed = []
    try:
        knobs = parse_sets(args.set)
        load_martin_moyce()
        for name in args.case or list(CASES):
            if not check_case(name, rerun=args.rerun, knobs=knobs):
                failed.append(name)
    except ValidationError as e:
        print(f"validate: error: {e}", file=sys.stderr)
        return 2
    if not args.case and not knobs:   # the full set: refresh the table in docs/validation.md
        head = ["| case | dx [m] | particles | steps | wall [s], 1 thread | error | threshold |",
                "|---|---|---|---|---|---|---|"]
        update_doc(os.path.join(ROOT, "docs", "validation.md"), "validation table",
                   "\n".join(head + TABLE) + f"\n\n`{sph_version()}`, measured by `make validate`.")
    print("validate: " + ("all cases pass" if not failed else "FAILED: " + ", ".join(failed)))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
