#!/usr/bin/env python3
"""make bench: particle-steps per second, neighbour pairs per second, time per phase and
peak memory per particle of sph-run, measured on this machine.

Cases (generated here as YAML, run with --report; standard library only):
  box_N        periodic uniform box of fluid at rest, no gravity, no viscosity, N particles
               (the growth of cost with N: time per particle-step should stay flat)
  box_N_verlet the same with Verlet lists (solver.verlet_skin 0.1; seam lists at the faces)
  dam3d_N      the 3D Martin & Moyce dam break (configs/dam_break_3d.yaml geometry) with
               about N fluid particles, walls three spacings thick
  dam3d_N_verlet  the same with Verlet lists (solver.verlet_skin 0.1)
  modules      the 3D dam break with the minimal module set, then each module added on its
               own (issue 4: a module that is off costs nothing)
Each case runs a fixed number of steps with a fixed dt, at 1 and 2 threads, and prints one
JSON line per run; a Markdown table goes to stdout at the end (docs/performance.md).

    python3 tools/bench.py [--quick] [--large] [--out build/bench] [--bin bin/sph-run]
    python3 tools/bench.py --skin-sweep 0,0.05,0.1,0.15,0.2   (Verlet skins, the peer scene)
    python3 tools/bench.py --io 1000000,10000000   (snapshot writes against the disk's fsync)
"""
import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def box_config(n, steps, skin=0.0):
    """A periodic cube of n fluid particles at rest (3D, spacing 0.01 m; skin:
    solver.verlet_skin)."""
    side = round(n ** (1.0 / 3.0))
    dx = 0.01
    length = side * dx
    return side ** 3, f"""dimension: 3
domain: {{min: [0, 0, 0], max: [{length!r}, {length!r}, {length!r}], periodic: xyz}}
particles: {{spacing: {dx}, support_factor: 2.5}}
physics:
  eos: {{type: tait, sound_speed: 10}}
  viscosity: {{type: none}}
  gravity: [0, 0, 0]
time: {{end: {steps * 1e-4!r}, dt: 1e-4}}
solver: {{verlet_skin: {skin!r}}}
output: {{snapshot_interval: 0, diagnostics_interval: 1}}
checkpoint: {{at_end: false}}
blocks:
  - {{kind: fluid, shape: box, min: [0, 0, 0], max: [{length!r}, {length!r}, {length!r}]}}
"""


def dam_config(n_fluid, steps, physics=None, loop="two_pass", skin=0.0):
    """The 3D dam break of configs/dam_break_3d.yaml with about n_fluid fluid particles
    (skin: solver.verlet_skin); physics "filled": the water fills the tank's 4 m up to a lid
    at 2 m instead (no free surface: 4 times the fluid at the same spacing)."""
    dx = (1.0 * 0.6 * 2.0 / n_fluid) ** (1.0 / 3.0)
    t = 3 * dx
    phys = physics or {"kernel": "muller", "viscosity": "{type: muller, mu: 20.0}"}
    filled = phys.get("filled", False)
    # the lid between the tank's four walls (which go on up to 3 m)
    lid = (f"\n  - {{kind: solid, shape: box, min: [0, 0, 2.0], max: [4, 0.6, {2 + t!r}]}}"
           if filled else "")
    return f"""dimension: 3
domain: {{min: [{-t!r}, {-t!r}, {-t!r}], max: [{4 + t!r}, {0.6 + t!r}, 3.0]}}
particles: {{spacing: {dx!r}, support_factor: 2.5}}
physics:
  kernel: {phys['kernel']}
  eos: {{type: tait, sound_speed: 60}}
  viscosity: {phys['viscosity']}
  gravity: [0, 0, -9.81]
{phys.get('extra', '')}
solver: {{loop: {loop}, verlet_skin: {skin!r}}}
time: {{end: {steps * 2e-4!r}, dt: 2e-4}}
output: {{snapshot_interval: 0, diagnostics_interval: 1{phys.get('output', '')}}}
checkpoint: {{at_end: false}}
blocks:
  - {{kind: fluid, shape: box, min: [0, 0, 0], max: [{4 if filled else 1}, 0.6, 2]}}
  - {{kind: solid, shape: box, min: [{-t!r}, {-t!r}, {-t!r}], max: [{4 + t!r}, {0.6 + t!r}, 0]}}
  - {{kind: solid, shape: box, min: [{-t!r}, {-t!r}, 0], max: [0, {0.6 + t!r}, 3.0]}}
  - {{kind: solid, shape: box, min: [4, {-t!r}, 0], max: [{4 + t!r}, {0.6 + t!r}, 3.0]}}
  - {{kind: solid, shape: box, min: [0, {-t!r}, 0], max: [4, 0, 3.0]{phys.get('front_wall', '')}}}
  - {{kind: solid, shape: box, min: [0, 0.6, 0], max: [4, {0.6 + t!r}, 3.0]}}{lid}
"""


# Four pressure probes and four height gauges in the water column of dam_config, read at
# every step (its dt is 2e-4 s): the most a scene asks of output.gauges.
GAUGES_EVERY_STEP = ", gauges_interval: 2e-4, gauges: [" + ", ".join(
    [f"{{type: pressure, point: [{x}, 0.3, {z}]}}" for x, z in
     ((0.2, 0.1), (0.5, 0.5), (0.8, 1.0), (0.5, 1.5))] +
    [f"{{type: height, point: [{x}, {y}, 0]}}" for x, y in
     ((0.2, 0.2), (0.5, 0.3), (0.8, 0.4), (0.5, 0.5))]) + "]"

MODULES = [
    ("minimal (muller kernel, no viscosity)", {"kernel": "muller", "viscosity": "{type: none}"}, "two_pass"),
    ("+ muller viscosity", {"kernel": "muller", "viscosity": "{type: muller, mu: 20.0}"}, "two_pass"),
    ("+ morris viscosity", {"kernel": "muller", "viscosity": "{type: morris, mu: 20.0}"}, "two_pass"),
    ("+ artificial viscosity", {"kernel": "muller", "viscosity": "{type: artificial, alpha: 0.1}"}, "two_pass"),
    ("viscosity type muller with mu 0 (off)", {"kernel": "muller", "viscosity": "{type: muller, mu: 0}"}, "two_pass"),
    ("cubic_spline kernel", {"kernel": "cubic_spline", "viscosity": "{type: none}"}, "two_pass"),
    ("wendland_c2 kernel", {"kernel": "wendland_c2", "viscosity": "{type: none}"}, "two_pass"),
    ("wendland_c4 kernel", {"kernel": "wendland_c4", "viscosity": "{type: none}"}, "two_pass"),
    ("fused loop", {"kernel": "muller", "viscosity": "{type: none}"}, "fused"),
    ("Verlet lists (skin 0.1)", {"kernel": "muller", "viscosity": "{type: none}"}, "two_pass",
     0.1),
    ("fused loop, Verlet lists (skin 0.1)", {"kernel": "muller", "viscosity": "{type: none}"},
     "fused", 0.1),
    ("+ continuity density", {"kernel": "muller", "viscosity": "{type: none}",
                              "extra": "  density: {method: continuity}"}, "two_pass"),
    ("+ continuity, molteni diffusion", {"kernel": "muller", "viscosity": "{type: none}",
     "extra": "  density: {method: continuity, diffusion: molteni}"}, "two_pass"),
    ("+ continuity, fourtakas diffusion", {"kernel": "muller", "viscosity": "{type: none}",
     "extra": "  density: {method: continuity, diffusion: fourtakas}"}, "two_pass"),
    ("+ XSPH (epsilon 0.5)", {"kernel": "muller", "viscosity": "{type: none}",
                              "extra": "  xsph: {epsilon: 0.5}"}, "two_pass"),
    ("+ shifting (A 2)", {"kernel": "muller", "viscosity": "{type: none}",
                          "extra": "  shifting: {coefficient: 2}"}, "two_pass"),
    ("shifting coefficient 0 (off)", {"kernel": "muller", "viscosity": "{type: none}",
                                      "extra": "  shifting: {coefficient: 0}"}, "two_pass"),
    ("+ Adami walls", {"kernel": "muller", "viscosity": "{type: none}",
                       "extra": "  wall: {model: adami}"}, "two_pass"),
    ("+ Akinci surface tension", {"kernel": "muller", "viscosity": "{type: none}",
     "extra": "  surface_tension: {model: akinci, coefficient: 0.05}"}, "two_pass"),
    ("+ gravity ramp", {"kernel": "muller", "viscosity": "{type: none}",
                        "extra": "  gravity_ramp: 1.0"}, "two_pass"),
    ("+ 8 gauges read every step", {"kernel": "muller", "viscosity": "{type: none}",
                                    "output": GAUGES_EVERY_STEP}, "two_pass"),
    ("+ a moving wall (the front wall oscillating along x)",
     {"kernel": "muller", "viscosity": "{type: none}",
      "front_wall": ", motion: {type: oscillate, amplitude: [0.02, 0, 0], period: 0.5}"},
     "two_pass"),
    # the convergent options (issue 20, docs/accuracy.md "Convergence")
    ("+ corrected pressure gradient", {"kernel": "muller", "viscosity": "{type: none}",
                                       "extra": "  pressure_form: corrected"}, "two_pass"),
    ("+ corrected gradient and Laplacian (muller viscosity)",
     {"kernel": "muller", "viscosity": "{type: muller, mu: 20.0}",
      "extra": "  pressure_form: corrected"}, "two_pass"),
    ("+ shifting (A 2) with the delta+ weight (R 0.2)",
     {"kernel": "muller", "viscosity": "{type: none}",
      "extra": "  shifting: {coefficient: 2, repulsion: 0.2}"}, "two_pass"),
    # the transport velocity refuses a free surface: its own baseline, the tank filled
    ("filled tank (no free surface), minimal", {"kernel": "muller", "viscosity": "{type: none}",
                                                "filled": True}, "two_pass"),
    ("filled tank + transport velocity (p_b = rho0 c0^2)",
     {"kernel": "muller", "viscosity": "{type: none}", "filled": True,
      "extra": "  transport_velocity: {background_pressure: 3.6e6}"}, "two_pass"),
    # the corrected gradient with the symmetric form at the free surface (row 27, against row 22)
    ("+ corrected gradient, symmetric at the surface (corrected_surface 0.75)",
     {"kernel": "muller", "viscosity": "{type: none}",
      "extra": "  pressure_form: corrected\n  corrected_surface: 0.75"}, "two_pass"),
]


def run_case(binary, out, name, text, threads):
    """Run one config; return the --report dict plus the case name."""
    os.makedirs(out, exist_ok=True)
    cfg = os.path.join(out, name + ".yaml")
    with open(cfg, "w") as f:
        f.write(text)
    report = os.path.join(out, f"{name}.t{threads}.json")
    cmd = [binary, "--quiet", "--overwrite", "--threads", str(threads), "--report", report,
           "--output", os.path.join(out, name + f".t{threads}.out"), cfg]
    t0 = time.monotonic()
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        sys.exit(f"bench: {name}: sph-run exited {res.returncode}:\n{res.stderr}")
    with open(report) as f:
        d = json.load(f)
    d["case"] = name
    d["process_wall_s"] = time.monotonic() - t0
    steps = max(d["steps"], 1)
    d["ns_per_particle_step"] = 1e9 / d["particle_steps_per_s"] if d["particle_steps_per_s"] else 0
    # pairs counts both passes of two_pass; per traversal it is the neighbour count
    d["pairs_per_particle"] = d["pairs"] / (max(d["traversals"], 1) * max(d["particles"], 1))
    print(json.dumps(d), flush=True)
    return d


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", default=os.path.join(ROOT, "bin", "sph-run"))
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "bench"))
    ap.add_argument("--quick", action="store_true", help="small cases only (a smoke test)")
    ap.add_argument("--large", action="store_true", help="add the 10M-particle box")
    ap.add_argument("--doc", help="write the tables into this Markdown file, between markers")
    ap.add_argument("--repeat", type=int, default=3, help="runs of each module variant (min)")
    ap.add_argument("--from-json", metavar="RESULTS",
                    help="no runs: rewrite the tables from an earlier run's results.json")
    ap.add_argument("--skin-sweep", metavar="SKINS",
                    help="no other cases: the peer scene at these solver.verlet_skin values, "
                    "e.g. 0,0.05,0.1,0.15,0.2")
    ap.add_argument("--modules", metavar="ROWS",
                    help="no other cases: only these rows of the module table (0-based "
                    "indices of MODULES, e.g. 0,21), --repeat interleaved runs each, printed "
                    "as the table's rows")
    ap.add_argument("--io", metavar="SIZES",
                    help="no other cases: the box of each particle count (e.g. "
                    "1000000,10000000) writing its snapshots, against this disk's fsync "
                    "bandwidth measured before and after each run in the output folder")
    args = ap.parse_args()
    if args.io:
        return io_rate(args, [int(float(x)) for x in args.io.split(",")])
    if args.skin_sweep:
        return skin_sweep(args)
    if args.modules:
        return modules_only(args, [int(i) for i in args.modules.split(",")])
    if args.from_json:
        with open(args.from_json) as f:
            saved = json.load(f)
        return report(args, saved["runs"], saved["modules"], saved.get("command"),
                      saved.get("date"))

    command = " ".join(["python3", "tools/bench.py"] + sys.argv[1:])
    boxes = [10_000, 100_000] if args.quick else [10_000, 100_000, 1_000_000]
    if args.large:
        boxes.append(10_000_000)
    dams = [20_000] if args.quick else [100_000, 1_000_000]
    rows = []
    for n in boxes:
        steps = max(3, min(100, int(3e7 / n)))
        n_real, text = box_config(n, steps)
        for th in (1, 2):
            rows.append(run_case(args.bin, args.out, f"box_{n_real}", text, th))
        _, text = box_config(n, steps, skin=0.1)
        for th in (1, 2):
            rows.append(run_case(args.bin, args.out, f"box_{n_real}_verlet", text, th))
    for n in dams:
        steps = max(3, min(50, int(5e6 / n)))
        for th in (1, 2):
            rows.append(run_case(args.bin, args.out, f"dam3d_{n}", dam_config(n, steps), th))
        # the same with Verlet lists (solver.verlet_skin 0.1)
        for th in (1, 2):
            rows.append(run_case(args.bin, args.out, f"dam3d_{n}_verlet",
                                 dam_config(n, steps, skin=0.1), th))
    n_mod = 20_000 if args.quick else 100_000
    # The module costs differ by less than this machine's run-to-run noise (about 30 % here
    # between identical runs minutes apart), so each variant runs `repeat` times, interleaved
    # with the others, and the fastest run counts.
    mod_rows = module_rows(args, range(len(MODULES)), n_mod)
    with open(os.path.join(args.out, "results.json"), "w") as f:
        json.dump({"runs": rows, "modules": mod_rows, "command": command,
                   "date": time.strftime("%Y-%m-%d")}, f, indent=1)
    return report(args, rows, mod_rows, command, time.strftime("%Y-%m-%d"))


def module_rows(args, indices, n_mod):
    """The module table's rows `indices`: each variant's fastest of --repeat runs, interleaved
    (the module costs differ by less than this machine's run-to-run noise)."""
    best = {}
    for rep in range(args.repeat):
        for i in indices:
            label, phys, loop, *skin = MODULES[i]
            d = run_case(args.bin, args.out, f"modules_{i}",
                         dam_config(n_mod, 20, phys, loop, *skin), 1)
            d["label"] = label
            if i not in best or d["ns_per_particle_step"] < best[i]["ns_per_particle_step"]:
                best[i] = d
    return [best[i] for i in indices]


def modules_only(args, indices):
    """--modules: a few rows of the module table, relative to the first one given."""
    rows = module_rows(args, indices, 20_000 if args.quick else 100_000)
    base = rows[0]["ns_per_particle_step"]
    print(f"Module costs ({rows[0]['particles']} particles, 1 thread, 20 steps, fastest of "
          f"{args.repeat} interleaved runs each; relative to the first row):")
    print("| modules | ns/particle-step | relative | output s |")
    print("|---|---|---|---|")
    for r in rows:
        print(f"| {r['label']} | {r['ns_per_particle_step']:.0f} | "
              f"{r['ns_per_particle_step'] / base:.2f} | {r['t_output_s']:.2f} |")
    return 0


def disk_fsync_mbps(directory, nbytes):
    """MB/s of writing nbytes of random bytes (1 MiB writes) to a new file in `directory` and
    fsyncing it: what `dd bs=1M conv=fsync` measures, the disk's bandwidth to durable data."""
    path = os.path.join(directory, "fsync_probe.bin")
    block = os.urandom(1 << 20)
    t0 = time.monotonic()
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
    try:
        done = 0
        while done < nbytes:
            done += os.write(fd, block[:min(len(block), nbytes - done)])
        os.fsync(fd)
    finally:
        os.close(fd)
    dt = time.monotonic() - t0
    os.unlink(path)
    return nbytes / 1e6 / dt


def io_rate(args, sizes):
    """--io N,...: the periodic box of N particles (one step, a snapshot at the start and at
    the end, 2 threads) --repeat times; each run between two fsync probes of the same size as
    one snapshot, in the same folder. The ratio is the snapshots' mean rate (sph-run's
    --report: temporary file to rename, fsync included) over the probes' mean."""
    rows = []
    for n in sizes:
        n_real, text = box_config(n, 1)
        name = f"io_box_{n_real}"
        for _ in range(args.repeat):
            os.makedirs(args.out, exist_ok=True)
            est = max(n_real * 81, 1 << 20)  # about one snapshot (81 bytes a particle)
            before = disk_fsync_mbps(args.out, est)
            d = run_case(args.bin, args.out, name, text, 2)
            after = disk_fsync_mbps(args.out, d["snapshot_bytes"] // max(d["snapshots_written"], 1))
            disk = 0.5 * (before + after)
            d.update(disk_before_mb_per_s=before, disk_after_mb_per_s=after,
                     fraction_of_disk=d["snapshot_mb_per_s"] / disk)
            print(json.dumps({k: d[k] for k in ("case", "snapshot_mb_per_s",
                                                "snapshot_mb_per_s_min", "disk_before_mb_per_s",
                                                "disk_after_mb_per_s", "fraction_of_disk",
                                                "peak_rss_bytes", "rss_bytes_per_particle")}),
                  flush=True)
            rows.append(d)
    print("\n| case | MB per snapshot | snapshots MB/s (slowest) | disk fsync MB/s (before, "
          "after) | fraction | peak RSS bytes/particle |")
    print("|---|---|---|---|---|---|")
    for d in rows:
        print(f"| {d['case']} | {d['snapshot_bytes'] / d['snapshots_written'] / 1e6:.1f} | "
              f"{d['snapshot_mb_per_s']:.0f} ({d['snapshot_mb_per_s_min']:.0f}) | "
              f"{d['disk_before_mb_per_s']:.0f}, {d['disk_after_mb_per_s']:.0f} | "
              f"{d['fraction_of_disk']:.2f} | {d['rss_bytes_per_particle']:.0f} |")
    return 0


def skin_sweep(args):
    """--skin-sweep S,S,...: the make bench-peer scene (ours only: 3D dam break, cubic spline
    at support 2 spacings, fused, to 0.1 s) at each solver.verlet_skin, 1 thread, fastest of
    --repeat interleaved runs; prints a Markdown table (docs/physics.md)."""
    sys.path.insert(0, HERE)
    import bench_peer
    cfg = bench_peer.read_config()
    skins = [float(x) for x in args.skin_sweep.split(",")]
    best = {}
    for _ in range(args.repeat):
        for s in skins:
            out = os.path.join(args.out, f"skin_{s:g}")
            rep = out + ".json"
            cmd = [args.bin, "--quiet", "--overwrite", "--threads", "1", "--report", rep,
                   "--output", out] + bench_peer.ours_overrides(
                       cfg["spacing"], 0.1, 0.1, cfg, "fused", s) + [bench_peer.CONFIG]
            res = subprocess.run(cmd, capture_output=True, text=True)
            if res.returncode != 0:
                sys.exit(f"bench: skin {s}: sph-run exited {res.returncode}:\n{res.stderr}")
            with open(rep) as f:
                d = json.load(f)
            d["loop_s"] = d["wall_s"] - d["t_output_s"]
            print(json.dumps(d), flush=True)
            if s not in best or d["loop_s"] < best[s]["loop_s"]:
                best[s] = d
    r0 = best[skins[0]]
    print(f"\n{r0['particles']} particles, {r0['steps']} steps, 1 thread, fastest of "
          f"{args.repeat} interleaved runs\n")
    print("| skin | step loop (s) | cells and builds (s) | traversals (s) | builds | list entries |")
    print("|---|---|---|---|---|---|")
    for s in skins:
        d = best[s]
        trav = d["t_density_s"] + d["t_force_s"] + d["t_fused_s"]
        print(f"| {s:g} | {d['loop_s']:.2f} | {d['t_cells_s']:.2f} | {trav:.2f} | "
              f"{d['list_builds']} | {d['list_entries']} |")
    return 0


def compute_ns(r):
    """ns per particle-step of the step's compute phases (cells, loops, integration): the
    whole step less output, whose share grows when a large case runs only a few steps."""
    t = sum(r[k] for k in ("t_cells_s", "t_density_s", "t_force_s", "t_fused_s",
                           "t_integrate_s"))
    return 1e9 * t / max(r["particles"] * r["steps"], 1)


def report(args, rows, mod_rows, command, date):
    """The Markdown tables to stdout (and into --doc)."""
    def mib(b):
        return b / 1048576.0

    lines = []

    def out(text=""):
        print(text)
        lines.append(text)

    out("\n| case | particles | threads | steps | particle-steps/s | ns/particle-step | "
          "pairs/s | neighbours/particle | cells | density | force | fused | integrate | output "
          "| peak RSS | bytes/particle | 2-thread efficiency |")
    out("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    by = {(r["case"], r["threads"]): r for r in rows}
    for r in rows:
        one = by.get((r["case"], 1))
        eff = ""
        if r["threads"] == 2 and one:
            eff = f"{r['particle_steps_per_s'] / (2 * one['particle_steps_per_s']):.2f}"
        out(f"| {r['case']} | {r['particles']} | {r['threads']} | {r['steps']} | "
              f"{r['particle_steps_per_s']:.3g} | {r['ns_per_particle_step']:.0f} | "
              f"{r['pairs_per_s']:.3g} | {r['pairs_per_particle']:.1f} | "
              f"{r['t_cells_s']:.2f} | {r['t_density_s']:.2f} | {r['t_force_s']:.2f} | "
              f"{r['t_fused_s']:.2f} | {r['t_integrate_s']:.2f} | {r['t_output_s']:.2f} | "
              f"{mib(r['peak_rss_bytes']):.0f} MiB | {r['rss_bytes_per_particle']:.0f} | {eff} |")
    for lists, th in [(False, 1), (False, 2), (True, 1), (True, 2)]:
        box = [r for r in rows if r["case"].startswith("box_") and r["threads"] == th
               and r["case"].endswith("_verlet") == lists]
        if len(box) >= 2:
            whole = [r["ns_per_particle_step"] for r in box]
            comp = [compute_ns(r) for r in box]
            out(f"\nbox{' with lists' if lists else ''}, {th} thread(s), "
                f"{box[0]['particles']} -> {box[-1]['particles']} "
                f"particles: time per particle-step largest/smallest N = "
                f"{whole[-1] / whole[0]:.2f} for the whole step, {comp[-1] / comp[0]:.2f} "
                f"for its compute phases (ns: "
                + ", ".join(f"{c:.0f}" for c in comp) + "), max/min over N "
                f"{max(comp) / min(comp):.2f}")
    out(f"\nModule costs (3D dam break, {mod_rows[0]['particles']} particles, 1 thread, "
        f"20 steps, fastest of {args.repeat} interleaved runs each):\n")
    out("| modules | ns/particle-step | relative to minimal | density | force | fused |")
    out("|---|---|---|---|---|---|")
    base = mod_rows[0]["ns_per_particle_step"]
    for r in mod_rows:
        out(f"| {r['label']} | {r['ns_per_particle_step']:.0f} | "
              f"{r['ns_per_particle_step'] / base:.2f} | {r['t_density_s']:.2f} | "
              f"{r['t_force_s']:.2f} | {r['t_fused_s']:.2f} |")
    if args.doc:
        # Replace the measured tables in the doc (between the markers), keep the prose.
        text = open(args.doc).read()
        a, b = "<!-- begin bench tables -->", "<!-- end bench tables -->"
        if a not in text or b not in text:
            sys.exit(f"bench: {args.doc} has no {a} ... {b} markers")
        head, rest = text.split(a, 1)
        tail = rest.split(b, 1)[1]
        arch = rows[0].get("arch", "portable") if rows else "?"
        stamp = (f"Measured {date} on this machine ({os.cpu_count()} cores, build arch "
                 f"{arch}) with `{command}`.\n")
        with open(args.doc, "w") as f:
            f.write(head + a + "\n" + stamp + "\n".join(lines) + "\n" + b + tail)
        print(f"bench: wrote the tables into {args.doc}")


if __name__ == "__main__":
    sys.exit(main())
