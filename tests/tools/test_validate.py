"""The checker functions of tools/validate.py and tools/tradeoff.py on synthetic data (no runs)."""

import math
import os

import numpy as np
import pytest

import validate as v


def test_front_error_exact_and_offset():
    t_ref = np.array([0.5, 1.0, 2.0, 3.0, 4.0])
    z_ref = 1.0 + t_ref            # Z = 1 + T; the last two (Z = 4, 5) reach z_max = 4
    t = np.linspace(0, 5, 51)
    e = v.front_error(t, 1.0 + t, t_ref, z_ref, z_max=4.0)
    assert e["n"] == 3 and e["rms_rel"] == pytest.approx(0.0, abs=1e-12)
    e = v.front_error(t, 1.1 * (1.0 + t), t_ref, z_ref, z_max=4.0)   # 10 % ahead everywhere
    assert e["rms_rel"] == pytest.approx(0.1, rel=1e-9)
    assert e["max_abs"] == pytest.approx(0.1 * 3.0, rel=1e-9)


def test_front_error_interpolates_between_snapshots():
    # simulated samples only at T = 0, 2, 4; linear in between, so Z(1) = 1.5 for Z = 1 + T/2
    e = v.front_error([0, 2, 4], [1, 2, 3], [1.0], [1.5], z_max=4.0)
    assert e["z_at"] == [pytest.approx(1.5)] and e["rms_rel"] == pytest.approx(0.0)


def test_front_error_no_points_is_an_error():
    with pytest.raises(v.ValidationError):
        v.front_error([0, 1], [1, 2], [5.0], [4.5], z_max=4.0)


def test_front_error_late_points_and_delay():
    t_ref = np.array([0.8, 1.2, 2.0, 2.5])
    t = np.linspace(0, 4, 401)
    z_sim = 1.0 + t * t / 4.0      # an accelerating front
    # the experiment started 0.12 later: Z_ref(T) = Z_sim(T - 0.12)
    z_ref = 1.0 + (t_ref - 0.12) ** 2 / 4.0
    late = v.front_error(t, z_sim, t_ref, z_ref, z_max=4.0, t_min=1.0)
    assert late["n"] == 3 and late["t_ref"] == [1.2, 2.0, 2.5]
    assert v.front_error(t, z_sim, t_ref, z_ref, z_max=4.0)["rms_rel"] > 0.02
    tau, rms = v.front_delay(t, z_sim, t_ref, z_ref)
    assert tau == pytest.approx(0.12, abs=1e-9) and rms < 1e-4


def test_martin_moyce_missing_file_message(tmp_path):
    with pytest.raises(v.ValidationError, match="reference data missing"):
        v.load_martin_moyce(str(tmp_path / "none.csv"))


def test_martin_moyce_reader(tmp_path):
    p = tmp_path / "mm.csv"
    p.write_text("# comment\nT,Z\n0.5,1.1\n1.0,1.4\n")
    t, z = v.load_martin_moyce(str(p))
    assert t.tolist() == [0.5, 1.0] and z.tolist() == [1.1, 1.4]


def test_reference_data_ship_with_the_repository():
    """make validate works from a plain clone: every reference it reads is inside the
    repository and names its source (issue 19)."""
    root = os.path.realpath(v.ROOT)
    path = os.path.realpath(v.MARTIN_MOYCE)
    assert os.path.commonpath([root, path]) == root, path
    head = open(path).read().split("\nT,Z\n")[0]
    assert "Martin & Moyce (1952)" in head and "Phil. Trans. R. Soc. A 244" in head
    t, z = v.load_martin_moyce()
    assert len(t) >= 10 and np.all(np.diff(t) > 0) and np.all(np.diff(z) > 0)


def test_energy_drift():
    t = np.linspace(0, 0.5, 6)
    k = np.array([2.0, 1.5, 1.0, 1.0, 1.5, 2.0])
    e = v.energy_drift(t, 3.0 + np.array([0, 0.1, -0.3, 0.2, 0.0, 0.4]), k)
    assert e["max"] == pytest.approx(0.2) and e["end"] == pytest.approx(0.2) and e["t_end"] == 0.5
    with pytest.raises(v.ValidationError):
        v.energy_drift(t, np.ones(6), np.zeros(6))


def test_hydrostatic_error():
    y = np.linspace(0, 1, 101)
    p = 1000 * 9.81 * (1 - y)
    e = v.hydrostatic_error(y, p, 1.0, 1000, 9.81)
    assert e["rms"] == pytest.approx(0.0, abs=1e-12) and e["bottom"] == pytest.approx(0.0, abs=1e-12)
    e = v.hydrostatic_error(y, p + 0.02 * 1000 * 9.81, 1.0, 1000, 9.81)   # +2 % of rho0 g H
    assert e["rms"] == pytest.approx(0.02, rel=1e-9)
    p[50] = np.nan
    with pytest.raises(v.ValidationError):
        v.hydrostatic_error(y, p, 1.0, 1000, 9.81)


def test_hydrostatic_compressible_column():
    """The weakly compressible column against a fine numerical integration of dp/dy = -rho g
    with the same EOS: p = 0 at its top, its mass that of the uncompressed fill, and the
    Tait form's gamma = 1 limit equal to the linear EOS with k = c0^2."""
    rho0, g, depth = 1000.0, 9.81, 1.0
    for eos in ({"type": "tait", "sound_speed": 30.0, "gamma": 7.0, "background_pressure": 0},
                {"type": "linear", "stiffness": 900.0}):
        _, level = v.hydrostatic_compressible([0.0], depth, rho0, g, eos)
        y = np.linspace(0.0, level, 200001)   # the column itself
        p, _ = v.hydrostatic_compressible(y, depth, rho0, g, eos)
        if eos["type"] == "tait":
            b = rho0 * 30.0 ** 2 / 7.0
            rho = rho0 * (p / b + 1.0) ** (1.0 / 7.0)
        else:
            rho = rho0 + p / 900.0
        assert np.trapezoid(rho, y) == pytest.approx(rho0 * depth, rel=1e-9)
        dpdy = np.gradient(p, y)
        assert np.max(np.abs(dpdy[1:-1] + rho[1:-1] * g)) < 1e-6 * rho0 * g
        above, _ = v.hydrostatic_compressible([level + 0.01], depth, rho0, g, eos)
        assert above[0] == 0.0
        # shorter than the fill by about g depth^2 / (2 c0^2); the bottom carries the weight
        assert 1.0 - level == pytest.approx(g / (2 * 900.0), rel=0.05)
        assert p[0] == pytest.approx(rho0 * g * depth, rel=1e-9)
        assert p[-1] == pytest.approx(0.0, abs=1e-9)
    y = np.linspace(0.0, 1.0, 201)
    lin, _ = v.hydrostatic_compressible(y, depth, rho0, g, {"type": "linear", "stiffness": 900.0})
    t1, _ = v.hydrostatic_compressible(y, depth, rho0, g,
                                       {"type": "tait", "sound_speed": 30.0, "gamma": 1.0})
    assert np.allclose(lin, t1, rtol=0, atol=1e-9)
    # a background pressure adds to the whole column
    pb, _ = v.hydrostatic_compressible([0.5], depth, rho0, g, {"type": "linear", "stiffness": 900.0,
                                                               "background_pressure": 100.0})
    p0, _ = v.hydrostatic_compressible([0.5], depth, rho0, g, {"type": "linear", "stiffness": 900.0})
    assert pb[0] - p0[0] == pytest.approx(100.0)
    # and hydrostatic_error measures against it when given
    e = v.hydrostatic_error(y, t1, 1.0, rho0, g, ref=t1)
    assert e["rms"] == 0.0


def test_convergence_order():
    dx = np.array([0.04, 0.02, 0.01])
    assert v.convergence_order(dx, 3.0 * dx ** 2) == pytest.approx(2.0)
    assert v.convergence_order(dx, 0.5 * dx ** 1.5) == pytest.approx(1.5)
    x = np.linspace(0, 1, 9)
    exact = np.sin(x)
    sols = [exact + c * d ** 2 * x for c, d in ((1.0, 0.04), (1.0, 0.02), (1.0, 0.01))]
    assert v.self_convergence_order(*sols, ratio=2.0) == pytest.approx(2.0)
    assert math.isnan(v.self_convergence_order(1.0, 1.0, 1.0))


def test_penetration():
    pos = np.array([[0.5, 0.5], [-0.01, 0.2], [0.3, -0.03], [1.02, 0.4]])
    depth, n = v.penetration(pos, [0.0, 0.0], [1.0, None])
    assert depth == pytest.approx(0.03) and n == 3
    assert v.penetration(pos[:1], [0.0, 0.0], [1.0, None]) == (0.0, 0)


def test_pareto():
    cost = [1, 2, 3, 4, 2.5]
    err = [0.5, 0.3, 0.35, 0.1, 0.2]
    assert v.pareto(cost, err) == [0, 1, 4, 3]


def test_tank_sets_walls_thicker_than_support():
    sets = v.tank_sets((4.0,), 3.0, 0.02, 3.0)
    assert "blocks.1.min=[-0.08,-0.08]" in sets          # 4 layers: 0.08 > h = 0.06
    assert v.wall_layers(2.5) == 3 and v.wall_layers(2.0) == 3
    assert len(v.tank_sets((4.0, 0.6), 3.0, 0.05, 2.5)) == 2 + 2 * 5


def test_poiseuille_series():
    # Morris et al. 1997, eq. 21: zero at t = 0, the steady parabola F / (2 nu) y (L - y) at
    # large t, zero at both plates at every t, and rising monotonically at the centre
    force, nu, width = 1e-4, 1e-6, 1e-3
    y = np.linspace(0.0, width, 41)
    steady = force / (2 * nu) * y * (width - y)
    vmax = force * width ** 2 / (8 * nu)
    assert np.abs(v.poiseuille_series(y, 0.0, force, nu, width)).max() < 1e-6 * vmax
    assert np.abs(v.poiseuille_series(y, 5.0, force, nu, width) - steady).max() < 1e-12 * vmax
    for t in (0.0, 0.02, 0.1, 1.0):
        ends = v.poiseuille_series(np.array([0.0, width]), t, force, nu, width)
        assert np.abs(ends).max() < 1e-12 * vmax
    centre = [float(v.poiseuille_series(0.5 * width, t, force, nu, width)) for t in
              (0.01, 0.05, 0.1, 0.3)]
    assert all(a < b for a, b in zip(centre, centre[1:])) and centre[-1] < vmax
    # the first mode alone is left late: v_max - v_c = 4 F L^2 / (nu pi^3) exp(-pi^2 nu t / L^2)
    t = 0.3
    gap = vmax - float(v.poiseuille_series(0.5 * width, t, force, nu, width))
    first = 4 * force * width ** 2 / (nu * math.pi ** 3) * math.exp(-math.pi ** 2 * nu * t / width ** 2)
    assert gap == pytest.approx(first, rel=1e-3)


def test_channel_sets():
    sets = v.channel_sets(1e-3, 2.5e-4, 2.5e-5, 2.5)
    assert "domain.min=[0,-7.5e-05]" in sets and "domain.max=[0.00025,0.001075]" in sets
    assert "blocks.0.max=[0.00025,0.001]" in sets and "blocks.2.min=[0,0.001]" in sets


def test_update_doc(tmp_path):
    p = tmp_path / "d.md"
    p.write_text("intro\n<!-- begin t -->\nold\n<!-- end t -->\nrest\n")
    assert v.update_doc(str(p), "t", "| a |\n")
    assert p.read_text() == "intro\n<!-- begin t -->\n| a |\n<!-- end t -->\nrest\n"
    assert not v.update_doc(str(p), "other", "x")


def test_tradeoff_points_and_fused_pairs():
    import tradeoff as t
    keys = {tuple(sorted(p.items())) for p in t.POINTS}
    assert len(keys) == len(t.POINTS)                       # no point twice
    assert not any(p["particles.spacing"] == 0.01 and p["time.safety"] == 0.1 for p in t.POINTS)
    # every point names its kernel: the cases' configs differ (hydrostatic: cubic spline), so
    # an unset kernel would run something else than the table's label
    assert all(p.get("physics.kernel") in t.AXES["physics.kernel"] for p in t.POINTS)
    row = {"spacing": 0.02, "safety": 0.25, "support": 2.5, "kernel": "muller",
           "dam_front_err": 0.05, "hydro_p_err": 0.6, "hydro_shape": 0.01, "total_wall_s": 10.0}
    rows = [dict(row, loop="two_pass"), dict(row, loop="fused", dam_front_err=0.07, total_wall_s=8.0)]
    (k, dd, dh, ds, ratio), = t.fused_cost(rows)
    assert dd == pytest.approx(0.02) and dh == 0 and ratio == pytest.approx(0.8)
    # each convergent option at every spacing, its knobs set; its rows pair with no fused one
    for name, knobs in t.OPTIONS.items():
        pts = [p for p in t.POINTS if p.get("options") == name]
        assert sorted(p["particles.spacing"] for p in pts) == sorted(t.AXES["particles.spacing"])
        assert all(p[k] == val for p in pts for k, val in knobs.items())
    assert t.fused_cost(rows + [dict(row, loop="fused", options="corrected")]) == t.fused_cost(rows)


def test_case_table_is_complete():
    for name, c in v.CASES.items():
        assert os.path.exists(os.path.join(v.ROOT, c["config"])), name
        assert c["threshold"] > 0, name
        if "check" in c:          # a case of its own shape (energy_2d: kernels x integrators)
            assert callable(c["check"]), name
            continue
        assert c["spacings"] and callable(c["measure"]), name
        assert c["tank"] is None or len(c["tank"]) in (1, 2), name


def test_parse_sets():
    assert v.parse_sets(["solver.verlet_skin=0.1", "a.b=x=y"]) == {"solver.verlet_skin": "0.1",
                                                                  "a.b": "x=y"}
    for bad in ("novalue", "=1"):
        try:
            v.parse_sets([bad])
        except v.ValidationError as e:
            assert bad in str(e)
        else:
            raise AssertionError(bad)


def test_biesel_dispersion_and_limits():
    g, d = 9.81, 0.3
    for period in (0.5, 1.2, 1.5, 2.0, 8.0):
        b = v.biesel(period, d, g)
        w = 2 * math.pi / period
        assert g * b["k"] * math.tanh(b["k"] * d) == pytest.approx(w * w, rel=1e-12)
        assert b["length"] == pytest.approx(2 * math.pi / b["k"])
    b = v.biesel(1.5, d, g)        # the flume's first period (docs/validation.md)
    assert b["kd"] == pytest.approx(0.805, abs=5e-4) and b["hs"] == pytest.approx(0.798, abs=5e-4)
    # deep water: H / S -> 2, c_g -> c / 2; shallow water: H / S -> kd, c_g -> sqrt(g d)
    deep = v.biesel(0.3, 5.0, g)
    assert deep["kd"] > 10 and deep["hs"] == pytest.approx(2.0, rel=1e-6)
    assert deep["cg"] == pytest.approx(0.5 * g * 0.3 / (2 * math.pi), rel=1e-6)
    shallow = v.biesel(120.0, 0.1, g)
    assert shallow["kd"] < 0.01 and shallow["hs"] == pytest.approx(shallow["kd"], rel=1e-4)
    assert shallow["cg"] == pytest.approx(math.sqrt(g * 0.1), rel=1e-4)


def test_wave_heights_of_a_sine():
    period, a = 1.5, 0.03
    t = np.arange(0, 6 * period, period / 200)
    eta = 0.3 + a * np.sin(2 * np.pi * t / period + 0.4)
    hs = v.wave_heights(t, eta, period, t_from=period)
    assert len(hs) == 4            # [T, 5T]: the fifth period would end after the last sample
    assert hs == pytest.approx([2 * a] * 4, rel=2e-3)
    assert v.wave_heights(t, eta, period, t_from=5.5 * period) == []


def _gauge_folder(path, t, columns, gauges=None):
    """An output folder of synthetic gauges: gauges.csv with `columns` (name -> samples at
    `t`) and, with `gauges` ([(name, type, point)]), a config.resolved.yaml listing them
    beside a piston ramped over 1.5 s."""
    names = list(columns)
    rows = ["time,step," + ",".join(names)] + [
        f"{float(ti)!r},{i}," + ",".join(f"{float(columns[n][i])!r}" for n in names)
        for i, ti in enumerate(t)]
    (path / "gauges.csv").write_text("\n".join(rows) + "\n")
    if gauges:
        (path / "config.resolved.yaml").write_text(
            "output:\n  gauges:\n" + "".join(
                f"    - name: {n}\n      type: {kind}\n      point: [{x}, {y}]\n"
                for n, kind, (x, y) in gauges)
            + "blocks:\n  - name: piston\n    motion:\n      type: oscillate\n      ramp: 1.5\n")


def test_measure_wavemaker_on_synthetic_gauges(tmp_path):
    """A wave of the theory's height at x = 1 m and 80 % of it at 2 m, arriving at t_ramp + x /
    c_g: the ratios 1.0 and 0.8; the error the worst of the gauges held (from 1 m: the one at
    2 m; from 1.5 m: the same; from 3 m: none)."""
    period, d, stroke = 1.5, 0.3, 0.08
    b = v.biesel(period, d)
    h = b["hs"] * stroke
    t = np.arange(0, 10, 0.01)
    wave = np.sin(2 * np.pi * t / period)
    _gauge_folder(tmp_path, t, {"h1": d + 0.5 * h * wave * (t > 1.5 + 1 / b["cg"]),
                                "h2": d + 0.4 * h * wave * (t > 1.5 + 2 / b["cg"]),
                                "p1": np.full(len(t), 1000.0)},
                  [("h1", "height", (1, 0)), ("h2", "height", (2, 0)),
                   ("p1", "pressure", (1, 0.1))])
    e = v.measure_wavemaker(str(tmp_path), period, stroke, d, held_from=1.0)
    assert [g["name"] for g in e["gauges"]] == ["h1", "h2"]        # height gauges only
    assert [g["ratio"] for g in e["gauges"]] == pytest.approx([1.0, 0.8], rel=2e-3)
    assert e["error"] == pytest.approx(0.2, abs=2e-3) and e["h_theory"] == pytest.approx(h)
    assert e["worst"] == "h2" and e["worst_x"] == 2.0
    e = v.measure_wavemaker(str(tmp_path), period, stroke, d, held_from=1.5)
    assert e["worst"] == "h2" and e["error"] == pytest.approx(0.2, abs=2e-3)
    with pytest.raises(v.ValidationError, match="no height gauge at x >= 3"):
        v.measure_wavemaker(str(tmp_path), period, stroke, d, held_from=3.0)


def test_measure_standing_on_a_synthetic_decaying_wave(tmp_path):
    """A gauge reading d + a e^(-g t) cos(2 pi t / T): the period T back, the height's ratio
    over a period e^(-g T); the theory's period that of omega^2 = g k tanh(k d), k = pi / L."""
    period, rate, d = 1.5, 0.05, 0.3
    t = np.arange(0, 12, 0.005)
    h = d + 0.03 * np.exp(-rate * t) * np.cos(2 * np.pi * t / period)
    _gauge_folder(tmp_path, t, {"h0": h})
    e = v.measure_standing(str(tmp_path), 1.225, d)
    assert e["period"] == pytest.approx(period, rel=1e-3)
    assert e["per_period"] == pytest.approx(math.exp(-rate * period), rel=3e-3)
    assert e["damping"] == pytest.approx(1 - math.exp(-rate * period), rel=0.05)
    k = math.pi / 1.225
    assert e["period_theory"] == pytest.approx(2 * math.pi / math.sqrt(9.81 * k * math.tanh(k * d)))
    (tmp_path / "gauges.csv").write_text("time,step,h0\n0,0,0.3\n1,1,0.3\n")
    with pytest.raises(v.ValidationError, match="fewer than 3 up-crossings"):
        v.measure_standing(str(tmp_path), 1.225, d)


def test_measure_wavemaker_stops_at_the_beach_reflection(tmp_path):
    """With `beach`, each gauge is measured until the ramped train's reflection from the toe
    can be back (t_ramp + T + (2 beach - x) / c_g): a wave of the theory's height that doubles
    afterwards (the reflection) still reads 1.0; a gauge whose window holds no whole period is
    kept with no ratio and not held."""
    period, d, stroke, beach = 1.5, 0.3, 0.08, 4.0
    b = v.biesel(period, d)
    h = b["hs"] * stroke
    t = np.arange(0, 12, 0.01)
    t_back = 1.5 + period + (2 * beach - 1) / b["cg"]
    amp = 0.5 * h * (1 + (t > t_back)) * (t > 1.5 + 1 / b["cg"])
    _gauge_folder(tmp_path, t, {"h1": d + amp * np.sin(2 * np.pi * t / period),
                                "h3": np.full(len(t), d)},
                  [("h1", "height", (1, 0)), ("h3", "height", (3.5, 0))])
    e = v.measure_wavemaker(str(tmp_path), period, stroke, d, held_from=1.0, beach=beach)
    g1, g3 = e["gauges"]
    assert g1["ratio"] == pytest.approx(1.0, rel=3e-3) and g1["t_to"] == pytest.approx(t_back)
    assert g3["periods"] == 0 and g3["ratio"] is None
    assert e["worst"] == "h1" and e["error"] == pytest.approx(0.0, abs=3e-3)
    # without the beach the doubled wave is averaged in
    e = v.measure_wavemaker(str(tmp_path), period, stroke, d, held_from=1.0)
    assert e["gauges"][0]["ratio"] > 1.2
