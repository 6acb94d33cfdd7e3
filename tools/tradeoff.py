#!/usr/bin/env python3
"""make tradeoff: the speed-accuracy sweep (docs/accuracy.md).

Each point of POINTS is a set of knobs (over tools/validate.py's BASE); each is run on the
2D dam break (front error vs Martin & Moyce) and the 2D hydrostatic tank (pressure error),
one thread each. Writes out/tradeoff/tradeoff.csv, tradeoff.md and docs/img/tradeoff.png
(log-log error vs wall time, Pareto front marked). Runs are cached like validate.py's (the
points equal to validation runs are shared); --rerun forces them.

    build/venv/bin/python tools/tradeoff.py [--rerun] [--only dx]

A new knob or level is one more entry in AXES (or one more dict in POINTS).
"""

import argparse
import csv
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402

import validate as v  # noqa: E402

OUT = os.path.join(v.ROOT, "out", "tradeoff")
CASES = ("dam_break_2d", "hydrostatic_2d")

# Levels of each knob, every one set explicitly on every run (a case's config may choose
# another kernel: the hydrostatic tank's is the cubic spline). The sweep is: every spacing x
# loop x safety with the Muller kernels at
# support 2.5 (less the most expensive corner, dx = 0.01 at safety 0.1), plus, at dx = 0.02 and
# safety 0.25 for both loops, every other support factor and every other kernel. Add a
# precision axis here when the build offers one.
AXES = {
    "particles.spacing": [0.04, 0.02, 0.01],
    "solver.loop": ["two_pass", "fused"],
    "time.safety": [0.1, 0.25, 0.5],
    "particles.support_factor": [2.0, 2.5, 3.0],
    "physics.kernel": ["muller", "cubic_spline", "wendland_c2", "wendland_c4"],
}
SKIP = [{"particles.spacing": 0.01, "time.safety": 0.1}]   # ~10 min alone: left out
# The convergent options (issue 20, docs/accuracy.md "Convergence") that these free-surface
# scenes accept, each at every spacing with two_pass, safety 0.25, support 2.5 (the transport
# velocity refuses a free surface; the corrected form with continuity density, which needs
# physics.corrected_surface there, is not among them: measured by make validate's
# hydrostatic_2d_surface with the cubic spline, the sweep's Muller kernels wreck the corrected
# tank).
OPTIONS = {
    "corrected": {"physics.pressure_form": "corrected"},
    "delta+ shift": {"physics.shifting.coefficient": 2, "physics.shifting.repulsion": 0.2},
}


def _points():
    pts = []
    for dx in AXES["particles.spacing"]:
        for loop in AXES["solver.loop"]:
            for s in AXES["time.safety"]:
                pts.append({"particles.spacing": dx, "solver.loop": loop, "time.safety": s,
                            "particles.support_factor": 2.5, "physics.kernel": "muller"})
    for sf in AXES["particles.support_factor"]:
        if sf == 2.5:
            continue
        for loop in AXES["solver.loop"]:
            pts.append({"particles.spacing": 0.02, "solver.loop": loop, "time.safety": 0.25,
                        "particles.support_factor": sf, "physics.kernel": "muller"})
    for kern in AXES["physics.kernel"][1:]:
        for loop in AXES["solver.loop"]:
            pts.append({"particles.spacing": 0.02, "solver.loop": loop, "time.safety": 0.25,
                        "particles.support_factor": 2.5, "physics.kernel": kern})
    pts = [p for p in pts if not any(all(p[k] == val for k, val in s.items()) for s in SKIP)]
    for name, knobs in OPTIONS.items():
        for dx in AXES["particles.spacing"]:
            pts.append({"particles.spacing": dx, "solver.loop": "two_pass", "time.safety": 0.25,
                        "particles.support_factor": 2.5, "physics.kernel": "muller",
                        "options": name, **knobs})
    return pts


POINTS = _points()
ERR = {"dam_break_2d": "rms_rel", "hydrostatic_2d": "rms"}
COLS = ["spacing", "loop", "safety", "support", "kernel", "options", "dam_wall_s", "dam_psteps_per_s", "dam_steps",
        "dam_front_err", "hydro_wall_s", "hydro_psteps_per_s", "hydro_p_err", "hydro_slope",
        "hydro_shape", "total_wall_s", "note"]


def sweep(rerun=False, only=None, options_only=False):
    rows = []
    for i, p in enumerate(POINTS):
        if only is not None and p["particles.spacing"] != only:
            continue
        if options_only and "options" not in p:
            continue
        knobs = {k: val for k, val in p.items() if k not in ("particles.spacing", "options")}
        row = {"spacing": p["particles.spacing"], "loop": p["solver.loop"],
               "safety": p["time.safety"], "support": p["particles.support_factor"],
               "kernel": p.get("physics.kernel", "muller"), "options": p.get("options", ""),
               "note": ""}
        print(f"[{i + 1}/{len(POINTS)}] {row}", flush=True)
        for name in CASES:
            pre = "dam" if name == "dam_break_2d" else "hydro"
            nan = float("nan")
            rep = {"wall_s": nan, "particle_steps_per_s": nan, "steps": 0}
            m = {ERR[name]: nan, "slope": nan, "shape": nan}
            try:                                # a run that fails is a result, not the end
                out, rep = v.case_run(name, p["particles.spacing"], knobs, rerun=rerun)
                m = v.CASES[name]["measure"](out)
            except v.ValidationError as e:
                print(f"  {name}: {e}".splitlines()[0], flush=True)
                row["note"] += f"{pre}: {str(e).splitlines()[0][-60:]}; "
            row[f"{pre}_wall_s"] = rep["wall_s"]
            row[f"{pre}_psteps_per_s"] = rep["particle_steps_per_s"]
            row[f"{pre}_steps"] = rep["steps"]
            if pre == "dam":
                row["dam_front_err"] = m[ERR[name]]
            else:
                row["hydro_p_err"], row["hydro_slope"], row["hydro_shape"] = \
                    m[ERR[name]], m["slope"], m["shape"]
        row["total_wall_s"] = row["dam_wall_s"] + row["hydro_wall_s"]
        rows.append(row)
    return rows


def write_table(rows, csv_path, md_path):
    with open(csv_path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=COLS, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    front_dam = set(v.pareto([r["dam_wall_s"] for r in rows], [r["dam_front_err"] for r in rows]))
    front_hs = set(v.pareto([r["hydro_wall_s"] for r in rows], [r["hydro_shape"] for r in rows]))
    lines = ["| dx [m] | loop | safety | support | kernel | options | dam wall [s] | "
             "dam Mpart-steps/s | dam front err | hydro wall [s] | hydro Mpart-steps/s | "
             "hydro p err | hydro slope | hydro shape | note |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for i, r in enumerate(rows):
        lines.append(
            f"| {r['spacing']:g} | {r['loop']} | {r['safety']:g} | {r['support']:g} | {r['kernel']} | "
            f"{r['options']} | {r['dam_wall_s']:.1f} | {r['dam_psteps_per_s'] / 1e6:.2f} | "
            f"{r['dam_front_err']:.4f}{' *' if i in front_dam else ''} | {r['hydro_wall_s']:.1f} | "
            f"{r['hydro_psteps_per_s'] / 1e6:.2f} | "
            f"{r['hydro_p_err']:.4f} | {r['hydro_slope']:.3f} | "
            f"{r['hydro_shape']:.4f}{' *' if i in front_hs else ''} | {r['note']} |")
    lines.append("")
    lines.append("`*`: on the Pareto front of that case (no other point is both faster and more "
                 "accurate): dam front error against dam wall time, hydrostatic shape error against "
                 "hydrostatic wall time. Wall times on one thread; errors are fractions (0.05 = 5 %); "
                 "hydro p err and shape are over rho0 g H, slope over rho0 g.")
    with open(md_path, "w") as fh:
        fh.write("\n".join(lines) + "\n")


def plot(rows, path):
    plt = v._plt()
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.8))
    marks = {"two_pass": "o", "fused": "s"}
    colours = {0.04: "tab:blue", 0.02: "tab:orange", 0.01: "tab:green"}
    for ax, (cost, err, title) in zip(axes, [
            ("dam_wall_s", "dam_front_err", "dam break 2D: front RMS rel. error"),
            ("hydro_wall_s", "hydro_shape", "hydrostatic 2D: pressure noise (RMS off the fitted line)")]):
        for r in rows:
            size = {0.1: 20, 0.25: 45, 0.5: 80}.get(r["safety"], 45)
            edge = ("k" if r["support"] != 2.5 else "r" if r["kernel"] != "muller"
                    else "tab:purple" if r["options"] else "none")
            ax.scatter(r[cost], r[err], s=size, marker=marks[r["loop"]],
                       color=colours.get(r["spacing"], "grey"), edgecolors=edge, alpha=0.8)
        idx = v.pareto([r[cost] for r in rows], [r[err] for r in rows])
        ax.plot([rows[i][cost] for i in idx], [rows[i][err] for i in idx], "k--", lw=1,
                label="Pareto front")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall time, 1 thread [s]")
        ax.set_title(title, fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
    for dx, c in colours.items():
        axes[0].scatter([], [], color=c, label=f"dx = {dx:g}")
    for loop, m in marks.items():
        axes[0].scatter([], [], color="grey", marker=m, label=loop)
    axes[0].scatter([], [], color="white", edgecolors="k", label="support 2.0 / 3.0")
    axes[0].scatter([], [], color="white", edgecolors="r", label="other kernels")
    axes[0].scatter([], [], color="white", edgecolors="tab:purple", label="convergent options")
    axes[0].legend(fontsize=7, loc="best")
    axes[1].legend(fontsize=7)
    fig.text(0.5, 0.005, "marker size: time.safety 0.1 < 0.25 < 0.5", ha="center", fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=72)
    plt.close(fig)


def fused_cost(rows):
    """Per (spacing, safety, support): fused minus two_pass error and the wall-time ratio."""
    by = {}
    for r in rows:
        if r.get("options"):
            continue
        by.setdefault((r["spacing"], r["safety"], r["support"], r["kernel"]), {})[r["loop"]] = r
    out = []
    for k, d in sorted(by.items()):
        if "fused" in d and "two_pass" in d:
            f, t = d["fused"], d["two_pass"]
            out.append((k, f["dam_front_err"] - t["dam_front_err"], f["hydro_p_err"] - t["hydro_p_err"],
                        f["hydro_shape"] - t["hydro_shape"], f["total_wall_s"] / t["total_wall_s"]))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rerun", action="store_true", help="ignore cached runs")
    ap.add_argument("--only", type=float, help="only the points at this spacing")
    ap.add_argument("--options-only", action="store_true",
                    help="only the points of the convergent options (OPTIONS)")
    args = ap.parse_args(argv)
    partial = args.only is not None or args.options_only
    try:
        v.load_martin_moyce()
        rows = sweep(args.rerun, args.only, args.options_only)
    except v.ValidationError as e:
        print(f"tradeoff: error: {e}", file=sys.stderr)
        return 2
    os.makedirs(OUT, exist_ok=True)
    write_table(rows, os.path.join(OUT, "tradeoff.csv"), os.path.join(OUT, "tradeoff.md"))
    png = os.path.join(OUT, "tradeoff.png")
    plot(rows, png)
    if not partial:
        os.makedirs(v.IMG, exist_ok=True)
        import shutil
        shutil.copy(png, os.path.join(v.IMG, "tradeoff.png"))
    table = open(os.path.join(OUT, "tradeoff.md")).read()
    print(table)
    fc = ["| dx [m] | safety | support | kernel | fused - two_pass: dam front err | "
          "hydro p err | hydro shape | wall time fused / two_pass |", "|---|---|---|---|---|---|---|---|"]
    for k, dd, dh, ds, ratio in fused_cost(rows):
        fc.append(f"| {k[0]:g} | {k[1]:g} | {k[2]:g} | {k[3]} | {dd:+.4f} | {dh:+.4f} | {ds:+.4f} | "
                  f"{ratio:.2f} |")
    print("\n".join(fc))
    if not partial:
        doc = os.path.join(v.ROOT, "docs", "accuracy.md")
        v.update_doc(doc, "tradeoff table", table + f"\n`{v.sph_version()}`, measured by `make tradeoff`.")
        v.update_doc(doc, "fused table", "\n".join(fc))
    total = float(np.nansum([[r["dam_wall_s"], r["hydro_wall_s"]] for r in rows]))
    print(f"tradeoff: {len(rows)} points, {total:.0f} s of simulation (1 thread); "
          f"out/tradeoff/tradeoff.{{csv,md,png}}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
