"""Fast checks of tools/bench_peer.py's pure functions (no peer install, no simulation)."""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "tools"))
import bench_peer  # noqa: E402


def test_read_config():
    cfg = bench_peer.read_config()
    # the peer's kernel (cubic spline, support 2 spacings) replaces the config's
    assert cfg["spacing"] == 0.04 and cfg["support_factor"] == 2.0
    assert cfg["kernel"] == "cubic_spline"
    assert cfg["rest_density"] == 1000 and cfg["sound_speed"] == 60


def test_scene_matches_our_lattice():
    cfg = bench_peer.read_config()
    sc = bench_peer.peer_scene(cfg, 0.1, 0.01, 1e-3, "tank.obj")
    c = sc["Configuration"]
    assert c["simulationMethod"] == 0 and c["boundaryHandlingMethod"] == 0
    assert c["particleRadius"] == 0.05 and c["stopAt"] == 0.01 and c["timeStepSize"] == 1e-3
    fb = sc["FluidBlocks"][0]
    # peer lattice: start + 2r (i + 1), i < round((end - start) / 2r) - 1
    n = [round((e - s) / 0.1) - 1 for s, e in zip(fb["start"], fb["end"])]
    assert n == [10, 6, 20]
    # WCSPH reads stiffness and exponent from Configuration only: in Materials they were
    # ignored and the peer ran at its default 50 Pa (density up to 2.3 rho0)
    assert abs(c["stiffness"] - 1000 * 60 ** 2 / 7) < 1e-6 and c["exponent"] == 7
    assert "stiffness" not in sc["Materials"][0]


def test_ours_overrides():
    cfg = bench_peer.read_config()
    a = bench_peer.ours_overrides(0.1, 0.01, 0.005, cfg, "fused")
    d = dict(x.split("=", 1) for x in a[1::2])
    assert d["time.end"] == "0.01" and d["particles.spacing"] == "0.1"
    assert d["domain.min"].startswith("[-0.2")   # walls 2 spacings thick for support 2
    assert d["particles.support_factor"] == "2.0" and d["physics.kernel"] == "cubic_spline"
    assert d["solver.loop"] == "fused" and d["solver.verlet_skin"] == "0.0"
    d = dict(x.split("=", 1) for x in bench_peer.ours_overrides(0.1, 0.01, 0.005, cfg,
                                                                "two_pass", 0.1)[1::2])
    assert d["solver.loop"] == "two_pass" and d["solver.verlet_skin"] == "0.1"


def test_parse_variant():
    assert bench_peer.parse_variant("fused", 0.1) == ("fused", 0.0)
    assert bench_peer.parse_variant("two_pass+verlet", 0.1) == ("two_pass", 0.1)
    for bad in ("fast", "fused+lists"):
        try:
            bench_peer.parse_variant(bad, 0.1)
        except SystemExit as e:
            assert bad in str(e)
        else:
            raise AssertionError(bad)


def test_parse_peer_log():
    text = ("Average time: SimStep: 4.82785 ms\nTime sum: SimStep: 48.2785 ms\n"
            "Time sum: neighborhood_search: 28.2605 ms\n")
    tot, avg = bench_peer.parse_peer_log(text)
    assert abs(tot - 0.0482785) < 1e-12 and abs(avg - 0.00482785) < 1e-12
    assert bench_peer.parse_peer_log("nothing") == (None, None)


def test_density_stats_and_diagnostics(tmp_path):
    s = bench_peer.density_stats([1000.0] * 99 + [1100.0], 1000.0)
    assert abs(s["max"] - 0.1) < 1e-12 and s["p99"] == 0 and abs(s["max_compression"] - 0.1) < 1e-12
    p = tmp_path / "diagnostics.csv"
    p.write_text("time,step,max_density_error,lost\n0,0,0.4,0\n0.01,10,0.45,0\n")
    assert bench_peer.read_diagnostics_max(str(p)) == 0.45


def test_fastest_keeps_the_quickest_run_and_every_wall_time():
    best = None
    for wall, tag in [(3.0, "a"), (2.5, "b"), (2.7, "c")]:
        best = bench_peer.fastest(best, {"wall_s": wall, "tag": tag})
    assert best["tag"] == "b" and best["wall_s"] == 2.5
    assert best["wall_s_runs"] == [3.0, 2.5, 2.7]
