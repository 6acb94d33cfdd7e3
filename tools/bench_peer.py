#!/usr/bin/env python3
"""make bench-peer: sph-run against SPlisHSPlasH (PyPI `pysplishsplash`, WCSPH) on the 3D dam
break of configs/dam_break_3d.yaml, at 1 and 2 threads (issue 6, "The peer").

    python3 tools/bench_peer.py [--spacing 0.04] [--end 0.1] [--threads 1,2] [--sample 0.01]
                                [--loop two_pass,fused,two_pass+verlet,fused+verlet]
                                [--verlet-skin 0.1] [--peer-gap 1.5] [--repeat 3]
                                [--out build/bench-peer] [--bin bin/sph-run]

What it does:
  1. creates build/venv-peer once (python3 -m venv) and pip-installs pysplishsplash, numpy,
     h5py into it; the import segfaults in the wheel's bundled libGLdispatch on some machines,
     so the peer always runs with the system's libGLdispatch, libGLX, libOpenGL, libGL in
     LD_PRELOAD (found with ldconfig -p; apt packages libglvnd0 libglx0 libopengl0 libgl1).
  2. runs ours, once per --loop value (+verlet: with solver.verlet_skin = --verlet-skin, the
     fastest skin measured on this scene, docs/performance.md): bin/sph-run --quiet --threads N --report ... with
     time.end, particles.spacing, the peer's kernel (cubic spline, support 2 spacings: fixed
     at 4 particle radii there) and walls 2 spacings thick set with --set on
     configs/dam_break_3d.yaml; snapshots and diagnostics every --sample seconds (their cost,
     t_output_s, is subtracted from wall_s).
  3. writes the equivalent SPlisHSPlasH scene: WCSPH (simulationMethod 0), particle radius
     spacing/2, the same fluid particle lattice (1 x 0.6 x 2 m column, particles at
     (i + 1/2) spacing), an open-top tank as Akinci 2012 boundary particles, Tait EOS with
     the same stiffness (B = rho0 c^2 / 7, exponent 7; set on the time step object after
     initSimulation(), since 2.19.0 ignores them in the scene file and runs at 50 Pa),
     standard viscosity with the same kinematic viscosity (mu / rho0), gravity -z, and a
     fixed time step equal to our run's mean dt (so both take the same number of steps); no
     export, no GUI. The tank's faces lie --peer-gap particle radii (default 1.5) outside
     our wall planes: there the peer's first fluid layer starts at rest density, as ours
     does (peer_scene: on our planes it starts at 1.53 rho0 and the run blows up).
  4. peer wall time = its "SimStep" timer sum (the step loop only: no scene setup, boundary
     sampling or Python); ours = wall_s - t_output_s from --report (the step loop, setup not
     included in wall_s's compute part). particle-steps/s = fluid particles x steps / wall. Every run is done --repeat times
     (default 3), in rounds of all codes in turn, and each code's fastest is reported (all
     wall times are in the table): on a shared machine a slow spell then hits one round, not
     one code.
  5. density error |rho/rho0 - 1| over fluid particles, sampled every --sample seconds of
     simulated time: max (includes free-surface and splash particles, whose density deficit
     dominates in both codes), the largest 99th percentile, and the largest compression
     max(rho/rho0 - 1). Table to stdout, JSON and Markdown to OUT/peer.json, OUT/peer.md.
"""
import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
CONFIG = os.path.join(ROOT, "configs", "dam_break_3d.yaml")
VENV = os.path.join(ROOT, "build", "venv-peer")
PEER_PACKAGES = ["pysplishsplash==2.19.0", "numpy", "h5py"]
GL_LIBS = ["libGLdispatch.so.0", "libGLX.so.0", "libOpenGL.so.0", "libGL.so.1"]
GL_APT = "apt-get install -y libglvnd0 libglx0 libopengl0 libgl1"
PEER_SUPPORT = 2.0   # the peer's kernel support, 4 particle radii = 2 spacings
PEER_GAP = 1.5       # the peer's tank faces outside our wall planes, particle radii (peer_scene)
VERLET_SKIN = 0.1    # solver.verlet_skin of the +verlet runs: 0.1-0.2 within noise here


# ---------------------------------------------------------------- config (no PyYAML needed)

def read_config(path=CONFIG):
    """The few scalars of configs/dam_break_3d.yaml the comparison needs."""
    text = open(path).read()

    def num(key):
        m = re.search(r"^\s*" + key + r":\s*([-+0-9.eE]+)", text, re.M)
        if not m:
            raise SystemExit(f"bench_peer: {key} not found in {path}")
        return float(m.group(1))

    # The kernel is the peer's: its cubic spline with support 4 r = 2 spacings is fixed, so ours
    # runs the same (physics.kernel and particles.support_factor set on the command line).
    cfg = {"spacing": num("spacing"), "support_factor": PEER_SUPPORT, "kernel": "cubic_spline",
           "rest_density": num("rest_density"), "sound_speed": num("sound_speed")}
    if re.search(r"^\s*type:\s*artificial", text, re.M):
        # Monaghan's artificial viscosity acts like a kinematic viscosity
        # nu = alpha hs c0 / (2 (d + 2)) (Monaghan 2005, sec. 4.4), hs = h / 2, d = 3
        hs = 0.5 * cfg["support_factor"] * cfg["spacing"]
        nu = num("alpha") * hs * cfg["sound_speed"] / 10.0
        cfg["mu"] = nu * cfg["rest_density"]
    else:
        cfg["mu"] = num("mu")
    return cfg


def ours_overrides(spacing, end, sample, cfg, loop, skin=0.0):
    """--set arguments: time, spacing, the peer's kernel and support, the loop, and walls as many
    spacings thick as the support reaches (2: the first fluid layer, half a spacing from the
    wall, sees 1.5 spacings into it)."""
    t = math.ceil(cfg["support_factor"]) * spacing
    lo, hx, hy = -t, 4 + t, 0.6 + t
    v = lambda *a: "[" + ",".join(repr(round(x, 12)) for x in a) + "]"
    sets = {
        "time.end": repr(end),
        "particles.spacing": repr(spacing),
        "domain.min": v(lo, lo, lo), "domain.max": v(hx, hy, 3.0),
        "blocks.1.min": v(lo, lo, lo), "blocks.1.max": v(hx, hy, 0),      # floor
        "blocks.2.min": v(lo, lo, 0), "blocks.2.max": v(0, hy, 3.0),      # wall_x0
        "blocks.3.min": v(4, lo, 0), "blocks.3.max": v(hx, hy, 3.0),      # wall_x1
        "blocks.4.min": v(0, lo, 0), "blocks.4.max": v(4, 0, 3.0),        # wall_y0
        "blocks.5.min": v(0, 0.6, 0), "blocks.5.max": v(4, hy, 3.0),      # wall_y1
        "output.snapshot_interval": repr(sample),
        "output.diagnostics_interval": repr(sample),
        "particles.support_factor": repr(cfg["support_factor"]),
        "physics.kernel": cfg["kernel"],
        "solver.loop": loop,
        "solver.verlet_skin": repr(skin),
    }
    out = []
    for k, val in sets.items():
        out += ["--set", f"{k}={val}"]
    return out


# ---------------------------------------------------------------- the peer's scene

# Open-top unit box (the top face z = 1 left out: our tank is open at the top).
BOX_OBJ = """v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
v 1 0 1
v 1 1 1
v 0 1 1
f 1 3 2
f 1 4 3
f 1 2 6
f 1 6 5
f 4 8 7
f 4 7 3
f 1 5 8
f 1 8 4
f 2 3 7
f 2 7 6
"""


def peer_scene(cfg, spacing, end, dt, obj_path, gap=PEER_GAP):
    """SPlisHSPlasH scene dict for the dam break. Its fluid block puts particles at
    start + 2r (i + 1), i < round((end - start) / 2r) - 1, so start = -spacing/2 and
    end = L + spacing/2 give our lattice (i + 1/2) spacing, i < L / spacing.

    The tank's faces (one sheet of Akinci boundary particles) lie `gap` particle radii outside
    our wall planes. On the planes themselves (gap 0) the first fluid layer, half a spacing
    from the sheet, starts at 1.53 rho0 (1.79 in the corners): one sheet with Akinci's volumes
    ψ = ρ0 / Σ W counts for more than the half space behind it at that distance. With gap 1
    (the sheet where the next lattice layer would be) it starts at 1.06 rho0, with gap 1.5 at
    rho0 (measured at t = 0, spacing 0.04)."""
    r = spacing / 2
    g = gap * r
    rho0 = cfg["rest_density"]
    return {
        "Configuration": {
            "particleRadius": r,
            "simulationMethod": 0,            # WCSPH
            "boundaryHandlingMethod": 0,      # Akinci et al. 2012 boundary particles
            "kernel": 0, "gradKernel": 0,     # cubic spline, support 4 r (fixed)
            "gravitation": [0, 0, -9.81],
            "cflMethod": 0,                   # fixed dt (ours' mean dt)
            "timeStepSize": dt,
            "stopAt": end,
            "numberOfStepsPerRenderUpdate": 1,
            "enableVTKExport": False, "enablePartioExport": False,
            "enableRigidBodyExport": False, "enableRigidBodyVTKExport": False,
            "enableStateExport": False, "enableAsyncExport": False,
            "enableZSort": True,
            # WCSPH's own parameters (TimeStepWCSPH) are read from Configuration; in
            # Materials they are ignored and the default stiffness (50 Pa) applies
            "stiffness": rho0 * cfg["sound_speed"] ** 2 / 7.0,   # Tait B
            "exponent": 7,
        },
        "Materials": [{
            "id": "Fluid",
            "density0": rho0,
            "viscosityMethod": 1,             # standard (XSPH-free artificial viscosity)
            "viscosity": cfg["mu"] / rho0,    # kinematic
        }],
        "RigidBodies": [{
            "geometryFile": obj_path,
            "translation": [-g, -g, -g], "scale": [4 + 2 * g, 0.6 + 2 * g, 3 + g],
            "isDynamic": False, "isWall": True, "mapInvert": True, "samplingMode": 0,
        }],
        "FluidBlocks": [{
            "id": "Fluid", "denseMode": 0,
            "start": [-r, -r, -r], "end": [1 + r, 0.6 + r, 2 + r],
            "translation": [0, 0, 0], "scale": [1, 1, 1],
        }],
    }


def parse_peer_log(text):
    """SimStep timer sum (s) and average (s) from SPlisHSPlasH's end-of-run timing dump."""
    tot = re.search(r"Time sum: SimStep: ([0-9.eE+-]+) ms", text)
    avg = re.search(r"Average time: SimStep: ([0-9.eE+-]+) ms", text)
    return (float(tot.group(1)) / 1e3 if tot else None,
            float(avg.group(1)) / 1e3 if avg else None)


def density_stats(rho, rho0):
    """max |e|, 99th percentile |e|, max compression of e = rho/rho0 - 1 (plain lists ok)."""
    e = sorted(abs(x / rho0 - 1.0) for x in rho)
    comp = max(x / rho0 - 1.0 for x in rho)
    k = min(len(e) - 1, max(0, int(math.ceil(0.99 * len(e))) - 1))
    return {"max": e[-1], "p99": e[k], "max_compression": max(comp, 0.0)}


def merge_stats(acc, s):
    if acc is None:
        return dict(s)
    return {k: max(acc[k], s[k]) for k in acc}


def read_diagnostics_max(path):
    col, best = None, 0.0
    for line in open(path):
        f = line.strip().split(",")
        if col is None:
            col = f.index("max_density_error")
            continue
        if len(f) > col:
            best = max(best, float(f[col]))
    return best


# ---------------------------------------------------------------- peer child (in venv-peer)

def peer_child(scene, result, sample):
    """Runs inside build/venv-peer with LD_PRELOAD set: the simulation, density sampling."""
    import numpy as np
    import pysplishsplash as sph

    base = sph.Exec.SimulatorBase()
    outdir = os.path.join(os.path.dirname(scene), "peer_out")
    base.init(["peer", "--no-gui", "--no-initial-pause", "--output-dir", outdir, scene],
              "bench_peer")
    end = json.load(open(scene))["Configuration"]["stopAt"]
    st = {"steps": 0, "next": 0.0, "stats": None, "nfluid": 0, "nbound": 0, "rho0": 0.0}

    def sample_now(fm):
        n = fm.numActiveParticles()
        rho = np.array(fm.getFieldBuffer("density"), copy=False)[:n]
        e = rho / st["rho0"] - 1.0
        s = {"max": float(np.abs(e).max()), "p99": float(np.percentile(np.abs(e), 99)),
             "max_compression": max(float(e.max()), 0.0)}
        st["stats"] = merge_stats(st["stats"], s)

    def cb():
        st["steps"] += 1
        sim = sph.Simulation.getCurrent()
        fm = sim.getFluidModel(0)
        if st["steps"] == 1:
            st["nfluid"] = fm.numActiveParticles()
            st["rho0"] = fm.getDensity0()
            st["nbound"] = sum(sim.getBoundaryModel(i).numberOfParticles()
                               for i in range(sim.numberOfBoundaryModels()))
            st["radius"] = sim.getParticleRadius()
            st["support"] = sim.getSupportRadius()
        t = sph.TimeManager.getCurrent().getTime()
        tm = sph.TimeManager.getCurrent()
        if t >= st["next"] - 1e-12 or t + 0.5 * tm.getTimeStepSize() >= end:
            sample_now(fm)
            st["next"] += sample
        st["t"] = t

    base.setTimeStepCB(cb)
    t0 = time.perf_counter()
    base.initSimulation()
    if sph.Simulation.getCurrent().getTimeStep() is None:
        raise SystemExit(f"bench_peer: the peer set up no simulation from {scene} (see above)")
    # The scene file's WCSPH stiffness and exponent reach no parameter in 2.19.0 (read back,
    # the time step still had its default stiffness of 50 Pa): set them on the time step
    # object and check that they hold.
    conf = json.load(open(scene))["Configuration"]
    ts = sph.Simulation.getCurrent().getTimeStep()
    for key, val in ((sph.TimeStepWCSPH.STIFFNESS, conf["stiffness"]),
                     (sph.TimeStepWCSPH.EXPONENT, conf["exponent"])):
        ts.setValueFloat(key, val)
        got = ts.getValueFloat(key)
        if abs(got - val) > 1e-6 * abs(val):
            raise SystemExit(f"bench_peer: the peer's WCSPH parameter {key} is {got}, not {val}")
    st["stiffness"] = ts.getValueFloat(sph.TimeStepWCSPH.STIFFNESS)
    st["exponent"] = ts.getValueFloat(sph.TimeStepWCSPH.EXPONENT)
    base.runSimulation()
    base.cleanup()
    st["process_run_s"] = time.perf_counter() - t0
    # (the simulation is gone after run(): the final state was sampled in the last callback)
    with open(result, "w") as f:
        json.dump(st, f)
    sys.stdout.flush()


# ---------------------------------------------------------------- driver

def gl_preload():
    try:
        out = subprocess.run(["ldconfig", "-p"], capture_output=True, text=True).stdout
    except OSError:
        out = ""
    found = {}
    for line in out.splitlines():
        m = re.match(r"\s*(\S+) \((.*)\) => (\S+)", line)
        if m and m.group(1) in GL_LIBS and ("x86-64" in m.group(2) or "64" not in m.group(2)):
            found.setdefault(m.group(1), m.group(3))
    missing = [l for l in GL_LIBS if l not in found]
    return [found[l] for l in GL_LIBS if l in found], missing


def ensure_gl():
    libs, missing = gl_preload()
    if missing:
        if os.geteuid() == 0 and shutil.which("apt-get"):
            print(f"bench_peer: installing {missing} ({GL_APT})", file=sys.stderr)
            subprocess.run("apt-get update -q && " + GL_APT, shell=True, check=False)
            libs, missing = gl_preload()
        if missing:
            print(f"bench_peer: warning: {missing} not found; the peer may segfault on import. "
                  f"Fix: sudo {GL_APT}", file=sys.stderr)
    return libs


def ensure_venv():
    py = os.path.join(VENV, "bin", "python")
    stamp = os.path.join(VENV, "stamp-peer")
    if not os.path.exists(stamp):
        if not os.path.exists(py):
            subprocess.run([sys.executable, "-m", "venv", VENV], check=True)
        subprocess.run([py, "-m", "pip", "install", "-q"] + PEER_PACKAGES, check=True)
        open(stamp, "w").write(" ".join(PEER_PACKAGES) + "\n")
    return py


def parse_variant(v, skin):
    """A --loop entry: `two_pass`, `fused`, or either with `+verlet` (solver.verlet_skin =
    skin). Returns (solver.loop, verlet_skin)."""
    loop, _, extra = v.partition("+")
    if loop not in ("two_pass", "fused") or extra not in ("", "verlet"):
        raise SystemExit(f"bench_peer: --loop entry {v!r}: expected two_pass or fused, "
                         "optionally with +verlet")
    return loop, skin if extra else 0.0


def run_ours(args, cfg, threads, workdir, variant):
    loop, skin = parse_variant(variant, args.verlet_skin)
    out = os.path.join(workdir, f"ours_{variant.replace('+', '_')}_t{threads}")
    rep = out + ".json"
    cmd = [args.bin, "--quiet", "--threads", str(threads), "--report", rep, "--output", out,
           "--overwrite"] + ours_overrides(args.spacing, args.end, args.sample, cfg, loop,
                                           skin) + [CONFIG]
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, env=env)
    proc = time.perf_counter() - t0
    r = json.load(open(rep))
    wall = r["wall_s"] - r.get("t_output_s", 0.0)
    res = {"code": f"sph-run {loop}" + (f" verlet {skin:g}" if skin else ""),
           "threads": threads, "fluid": r["fluid"], "boundary": r["solid"],
           "steps": r["steps"], "wall_s": wall, "wall_s_incl_output": r["wall_s"],
           "process_s": proc, "dt_mean": r["time"] / r["steps"],
           "particle_steps_per_s": r["fluid"] * r["steps"] / wall,
           "support": cfg["support_factor"] * args.spacing,
           "density_max": read_diagnostics_max(os.path.join(out, "diagnostics.csv"))}
    res.update(snapshot_density(args, out, cfg["rest_density"]))
    return res


def snapshot_density(args, outdir, rho0):
    """p99 and compression over fluid particles of every snapshot, read with venv-peer's h5py."""
    code = ("import h5py,glob,json,numpy as np,sys\n"
            "p99=0.0;c=0.0;m=0.0\n"
            "for f in sorted(glob.glob(sys.argv[1]+'/snapshot_*.h5')):\n"
            "  e=h5py.File(f,'r')['PartType0/Densities'][:]/float(sys.argv[2])-1\n"
            "  p99=max(p99,float(np.percentile(np.abs(e),99)));c=max(c,float(e.max()))\n"
            "  m=max(m,float(np.abs(e).max()))\n"
            "print(json.dumps({'density_p99':p99,'density_max_compression':max(c,0.0),"
            "'density_max_snapshots':m}))\n")
    r = subprocess.run([args.peer_python, "-c", code, outdir, repr(rho0)],
                       capture_output=True, text=True)
    if r.returncode != 0:
        print("bench_peer: snapshot density not read: " + r.stderr.strip()[-300:], file=sys.stderr)
        return {"density_p99": None, "density_max_compression": None}
    return json.loads(r.stdout)


def run_peer(args, cfg, threads, dt, workdir, gl_libs):
    d = os.path.join(workdir, f"peer_t{threads}")
    os.makedirs(d, exist_ok=True)
    obj = os.path.join(d, "tank.obj")
    open(obj, "w").write(BOX_OBJ)
    scene = os.path.join(d, "scene.json")
    json.dump(peer_scene(cfg, args.spacing, args.end, dt, obj, args.peer_gap), open(scene, "w"),
              indent=1)
    result = os.path.join(d, "result.json")
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), OMP_PROC_BIND="false")
    if gl_libs:
        env["LD_PRELOAD"] = ":".join(gl_libs + ([env["LD_PRELOAD"]] if env.get("LD_PRELOAD")
                                                else []))
    cmd = [args.peer_python, os.path.abspath(__file__), "--peer-child", scene, result,
           "--sample", repr(args.sample)]
    t0 = time.perf_counter()
    p = subprocess.run(cmd, env=env, capture_output=True, text=True)
    proc = time.perf_counter() - t0
    open(os.path.join(d, "log.txt"), "w").write(p.stdout + p.stderr)
    if p.returncode != 0:
        raise SystemExit(f"bench_peer: the peer failed (rc {p.returncode}), log in {d}/log.txt:\n"
                         + (p.stdout + p.stderr)[-1500:])
    st = json.load(open(result))
    simstep, _ = parse_peer_log(p.stdout + p.stderr)
    wall = simstep if simstep else st["process_run_s"]
    return {"code": "SPlisHSPlasH 2.19.0 WCSPH", "threads": threads, "fluid": st["nfluid"],
            "boundary": st["nbound"], "steps": st["steps"], "wall_s": wall,
            "wall_source": "SimStep timer" if simstep else "run() incl. setup",
            "process_s": proc, "run_incl_setup_s": st["process_run_s"], "dt_mean": dt,
            "particle_steps_per_s": st["nfluid"] * st["steps"] / wall,
            "support": st.get("support"),
            "density_max": st["stats"]["max"], "density_p99": st["stats"]["p99"],
            "density_max_compression": st["stats"]["max_compression"]}


def fastest(best, new):
    """The run with the smaller wall time, with every run's wall time in wall_s_runs."""
    runs = (best["wall_s_runs"] if best else []) + [new["wall_s"]]
    keep = new if best is None or new["wall_s"] < best["wall_s"] else best
    return dict(keep, wall_s_runs=runs)


def fmt(x, f="{:.3g}"):
    return "n/a" if x is None else f.format(x)


def table(rows, ratios, args):
    lines = [f"3D dam break, spacing {args.spacing} m, end {args.end} s "
             f"(density error sampled every {args.sample} s)", "",
             "| code | threads | fluid | boundary | steps | wall (s) | all runs (s) | fluid particle-steps/s "
             "| max \\|ρ/ρ₀−1\\| | p99 \\|ρ/ρ₀−1\\| | max compression |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        lines.append(f"| {r['code']} | {r['threads']} | {r['fluid']} | {r['boundary']} | "
                     f"{r['steps']} | {r['wall_s']:.3f} | "
                     f"{' '.join(f'{w:.2f}' for w in r['wall_s_runs'])} | "
                     f"{r['particle_steps_per_s']:.3g} | "
                     f"{fmt(r['density_max'])} | {fmt(r['density_p99'])} | "
                     f"{fmt(r['density_max_compression'])} |")
    lines.append("")
    for t, q in ratios.items():
        lines.append(f"ratio ours/peer of particle-steps/s at {t}: {q:.2f}x")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--spacing", type=float, default=None,
                    help="particle spacing (default: the config's particles.spacing)")
    ap.add_argument("--end", type=float, default=0.1, help="simulated time (s)")
    ap.add_argument("--threads", default="1,2", help="thread counts, comma separated")
    ap.add_argument("--peer-gap", type=float, default=PEER_GAP,
                    help="the peer's tank faces this many particle radii outside our wall planes")
    ap.add_argument("--loop", default="two_pass,fused,two_pass+verlet,fused+verlet",
                    help="our solver.loop values to run, comma separated; +verlet: with "
                    "Verlet lists of --verlet-skin")
    ap.add_argument("--verlet-skin", type=float, default=VERLET_SKIN,
                    help="solver.verlet_skin of the +verlet runs")
    ap.add_argument("--sample", type=float, default=0.01, help="density sampling interval (s)")
    ap.add_argument("--repeat", type=int, default=3,
                    help="rounds of every run; each code's fastest is reported (default 3)")
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "bench-peer"))
    ap.add_argument("--bin", default=os.path.join(ROOT, "bin", "sph-run"))
    ap.add_argument("--peer-child", nargs=2, metavar=("SCENE", "RESULT"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    # the peer resolves a relative scene path against its own executable's folder
    args.out, args.bin = os.path.abspath(args.out), os.path.abspath(args.bin)
    if args.peer_child:
        return peer_child(args.peer_child[0], args.peer_child[1], args.sample)

    cfg = read_config()
    if args.spacing is None:
        args.spacing = cfg["spacing"]
    gl_libs = ensure_gl()
    args.peer_python = ensure_venv()
    os.makedirs(args.out, exist_ok=True)
    rows, ratios = [], {}
    loops = args.loop.split(",")
    for t in [int(x) for x in args.threads.split(",")]:
        # --repeat rounds, each running every code once in turn; each code's fastest run is
        # kept (the same work every time), so that a slow
        # spell of a shared machine lands on all of them alike and is then discarded
        ours, peer = [None] * len(loops), None
        for _ in range(args.repeat):
            for i, loop in enumerate(loops):
                ours[i] = fastest(ours[i], run_ours(args, cfg, t, args.out, loop))
                print(json.dumps(ours[i]), flush=True)
            # the peer takes the first loop's mean dt (two_pass and fused differ in dt only
            # by the density they see, a few per cent)
            peer = fastest(peer, run_peer(args, cfg, t, ours[0]["dt_mean"], args.out, gl_libs))
            print(json.dumps(peer), flush=True)
        rows += ours + [peer]
        for o in ours:
            ratios[f"{t} thread(s), {o['code']}"] = (o["particle_steps_per_s"]
                                                     / peer["particle_steps_per_s"])
    md = table(rows, ratios, args)
    md += ("\n\nWall: ours = wall_s − t_output_s of --report; the peer = its SimStep timer "
           "(step loop only, no setup); the fastest of --repeat interleaved runs, every run's in "
           "the column all runs. Both take the same fixed number of steps (the peer's dt "
           "is ours' mean dt). Kernel: the cubic spline with support 2 × spacing in both (the "
           f"peer's is fixed at 4r); the peer's tank faces lie {args.peer_gap} r outside our "
           "wall planes, where its first fluid layer starts at rest density. Density errors "
           "include free-surface particles (their deficit dominates ours' max and p99). The peer's "
           "WCSPH stores density clamped below at ρ₀ (max(ρ, ρ₀)), so its |ρ/ρ₀−1| is compression "
           "only: compare the max compression column at equal accuracy.\n")
    print("\n" + md)
    open(os.path.join(args.out, "peer.md"), "w").write(md)
    json.dump({"spacing": args.spacing, "end": args.end, "sample": args.sample, "rows": rows,
               "ratio_ours_over_peer": ratios, "gl_preload": gl_libs},
              open(os.path.join(args.out, "peer.json"), "w"), indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
