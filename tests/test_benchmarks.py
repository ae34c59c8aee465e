"""The benchmark drivers (benchmarks/bench_kernel.py, bench_ab.py) still run on this build.

The figures of RESULTS.md come from running them by hand on the fixed 10 000- and
100 000-sphere scenes; nothing here times anything. These tests run the same code on a
500-sphere scene and check that what it prints is consistent with the scene it ran: the
drivers are the suite's evidence for issue 7, and a driver broken by an API change would
otherwise be found only at the next benchmark session.
"""

import contextlib
import io
import math
import re
import sys
from pathlib import Path

import numpy as np
import pytest

import wetdem as wd

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))

import bench_ab  # noqa: E402
import bench_kernel as bk  # noqa: E402
import vcpu  # noqa: E402  (benchmarks/probe, on the path that bench_kernel sets)

STEPS = 30


@pytest.fixture(scope="module", autouse=True)
def small_cache(tmp_path_factory):
    # the packings of this module in their own cache, not benchmarks/.cache (and the
    # subprocesses of bench_ab inherit the variable)
    mp = pytest.MonkeyPatch()
    mp.setenv("WETDEM_BENCH_CACHE", str(tmp_path_factory.mktemp("bench_cache")))
    yield
    mp.undo()


@pytest.mark.parametrize(
    "name,n", [("dry10k", 10_000), ("wet100k", 100_000), ("poly10k", 10_000), ("dry500", 500)]
)
def test_scene_names(name, n):
    # reference: the scene list of bench_kernel's docstring
    assert bk.scene_size(name) == n


@pytest.mark.parametrize("name", ["dry", "10k", "moist10k", "dry10k2"])
def test_unknown_scene_is_refused(name):
    with pytest.raises(ValueError, match="unknown scene"):
        bk.scene_size(name)


@pytest.mark.parametrize("kind", ["dry", "wet"])
def test_kernel_benchmark_reports_its_own_run(kind):
    # reference: the definitions of the printed figures (particle-steps per second = n steps /
    # median time, ns per particle-step its inverse, the split of the kernel's timers)
    r = bk.time_scene(f"{kind}500", STEPS, 1, log=lambda *a: None, pair_runs=3, pair_steps=5)
    assert r["n"] == 500 and r["steps"] == STEPS
    assert r["psps1"] == pytest.approx(500 * STEPS / r["t1"], rel=1e-12)
    assert r["psps1"] * r["ns_particle"] == pytest.approx(1e9, rel=1e-12)
    assert r["speedup"] == pytest.approx(r["t1"] / r["t2"], rel=1e-12)
    assert sum(r["split"]) == pytest.approx(1.0, abs=1e-12)
    assert all(x >= 0 for x in r["split"])
    # a dense packing under 10 kPa: most spheres touch, and every contact is a candidate pair
    assert 0 < r["contacts"] <= r["pairs"]
    assert 2 * r["contacts"] / r["n"] > 2.0
    if kind == "wet":
        # drying path: bridges at every contact and at some pairs apart
        assert r["bridges"] > r["contacts"]
    else:
        assert r["bridges"] == 0
    # the timed runs' own rebuilds, not those of the compaction stored in the packing
    assert 0 <= r["rebuilds"] <= 2 * STEPS
    # the search's share of them: the 1-thread runs' rebuilds and the seconds of its timer
    search = r["search_1thread"]
    assert 0 <= search["rebuilds"] <= r["rebuilds"] and search["seconds"] >= 0
    assert set(r["steal_s"]) == {1, 2} and all(v >= 0 for v in r["steal_s"].values())
    # the interleaved pairs: each ratio is a pair's 1-thread time over its 2-thread time
    iv = r["interleaved"]
    assert iv["pairs"] == 3 and iv["steps"] == 5
    t1, t2 = iv["t1_per_step"], iv["t2_per_step"]
    assert len(t1) == len(t2) == 3 and all(x > 0 for x in t1 + t2)
    assert iv["ratios"] == sorted(a / b for a, b in zip(t1, t2))
    assert iv["median"] == iv["ratios"][1]
    assert iv["ratios"][0] <= iv["quartiles"][0] <= iv["median"] <= iv["quartiles"][1]
    assert iv["quartiles"][1] <= iv["ratios"][-1]
    assert iv["fastest"] == pytest.approx(min(t1) / min(t2), rel=1e-12)
    # the step's arrays: a 500-sphere scene stays far below any last-level cache (>= 64 KiB)
    # at the default threshold, and the report says which way the records went
    assert 500 * 200 < r["step_bytes"] < r["last_level_cache"]
    assert r["stream_threshold"] == r["last_level_cache"] // 4 * 3 and not r["streamed"]
    text = bk.report(r)
    assert "pair records cached" in text
    for line in ("1 thread:", "2 threads:", "fastest repeats:", "split (1 thread):", "steal"):
        assert line in text
    assert f"interleaved (3 pairs of 5 steps, alternating order): median {iv['median']:.2f}" in text
    assert f"{r['psps1'] / 1e6:.2f} M particle-steps/s" in text
    # the cost per rebuild, printed only where the 1-thread runs rebuilt
    line = bk.search_line(search)
    assert (line in text) and (bool(line) == (search["rebuilds"] > 0))


def test_kernel_report_prints_the_cost_per_rebuild():
    # reference: seconds over rebuilds, in ms; no line without a rebuild
    assert bk.search_line({"seconds": 0.03, "rebuilds": 4}) == (
        "  neighbour search (1 thread): 4 rebuilds, 7.50 ms each (the steps' displacement "
        "checks included)\n"
    )
    assert bk.search_line({"seconds": 0.0, "rebuilds": 0}) == ""
    assert bk.search_line(None) == ""


def test_time_to_solution_reports_ten_segments():
    # reference: solution() runs steps_measured steps in ten segments at the scene's strain rate
    r = bk.solution(steps_measured=40, scene="wet500")
    assert r["steps_run"] == 40 and r["steps_total"] > 40
    assert r["check_stability"] == "gershgorin"
    tenth = r["us_per_step_by_tenth"]
    assert len(tenth) == 10 and all(t > 0 for t in tenth)
    assert r["seconds_extrapolated"] == pytest.approx(r["seconds"] * r["steps_total"] / 40)
    s = bk.prepare("wet500", log=lambda *a: None)
    rate = bk.strain_rate(2.0 * float(np.mean(s.radii)))
    assert r["axial_strain"] == pytest.approx(40 * s.timestep * rate, rel=1e-12)
    assert math.isfinite(r["q"])
    # the deviator at each tenth, the last being the final state's
    assert len(r["q_by_tenth"]) == 10 and r["q_by_tenth"][-1] == r["q"]
    assert r["axial_strain_by_tenth"][-1] == pytest.approx(r["axial_strain"], rel=1e-12)
    assert all(np.diff(r["axial_strain_by_tenth"]) > 0)
    # the kernel's split: three parts of the timed run (forces and integration positive, the
    # search possibly without a rebuild), together within it
    sp = r["split_seconds"]
    assert sorted(sp) == ["forces", "integration", "neighbours"]
    assert sp["forces"] > 0 and sp["integration"] > 0 and sp["neighbours"] >= 0
    assert sum(sp.values()) <= r["seconds"]
    assert 0 <= r["rebuilds"] <= 40


def test_time_to_solution_at_a_larger_time_step():
    # reference: the same strain rate at dt_factor x the default time step: the strain per step
    # grows by the factor and the run to 20 % needs 1 / factor as many steps
    base = bk.solution(steps_measured=20, scene="wet500")
    r = bk.solution(steps_measured=20, scene="wet500", dt_factor=1.5)
    assert r["dt"] == pytest.approx(1.5 * base["dt"], rel=1e-12)
    assert r["axial_strain"] == pytest.approx(1.5 * base["axial_strain"], rel=1e-12)
    assert r["steps_total"] == pytest.approx(base["steps_total"] / 1.5, abs=1)
    assert r["dt"] < r["dt_critical_end"]
    lines = bk.compare_solutions([base, r])
    assert len(lines) == 2 and "dt x 1.5" in lines[1] and "speed-up" in lines[1]


def test_time_to_solution_at_a_fraction_of_the_exact_limit():
    # reference: Scene.critical_timestep("spectral") at the start (the step is set from it,
    # the Gershgorin check off) and again at each tenth
    r = bk.solution(steps_measured=20, scene="wet500", of_spectral=0.9)
    s = bk.prepare("wet500", log=lambda *a: None)
    s.run(0)
    assert r["dt"] == pytest.approx(0.9 * s.critical_timestep("spectral"), rel=1e-9)
    assert r["dt_factor"] == pytest.approx(r["dt"] / s.timestep, rel=1e-12)
    assert len(r["spectral_by_tenth"]) == 10 and r["check_stability"] == "spectral"
    assert all(r["dt"] < x for x in r["spectral_by_tenth"])  # 20 steps barely move the limit


def test_timestep_probe_reaches_the_same_strain_and_finds_the_failure():
    # reference: the probe runs each factor to the same strain; far past the exact limit
    # (about 2.7 x the default step on the benchmark packings) the leapfrog fails
    rows = bk.probe_timestep([1.0, 1.5, 6.0], strain=2e-4, scene="wet500")
    for r in rows[:2]:  # below the exact limit: to the strain asked
        assert r["stopped"] is None and r["steps_run"] == r["steps"]
        assert r["axial_strain"] == pytest.approx(2e-4, rel=0.05)
    bad = rows[2]  # stopped by the kernel's motion checks, or heated
    assert bad["stopped"] is not None or bad["kinetic"] > 10 * rows[0]["kinetic"]


def test_time_to_solution_refuses_a_time_step_past_the_network_bound():
    # reference: Scene.timestep refuses a step past the Gershgorin bound of the contact network
    # (check_stability); the default step is 0.8 of the 12-neighbour estimate, so 10x is past it
    with pytest.raises(ValueError, match="stability limit"):
        bk.solution(steps_measured=10, scene="wet500", dt_factor=10.0)


def test_vcpu_probe_reads_both_vcpus(tmp_path):
    # reference: the probe's definition (probe/vcpu_clock.cpp): billions of dependent integer
    # additions per second, one a cycle at most, so below 6 on any core; a reading near zero
    # would be a broken probe
    r = vcpu.probe(tmp_path, adds=2_000_000)
    assert r is not None, "the probe needs the C++ compiler that built wetdem"
    assert len(r["alone"]) == 2 and len(r["together"]) == 2
    assert all(0.01 < x < 6.0 for x in r["alone"] + r["together"])
    line = vcpu.describe(r)
    assert f"alone {r['alone'][0]:.2f}" in line and f"{r['together'][1]:.2f}" in line
    # built once: a second reading reuses the binary
    exe = tmp_path / "vcpu_clock"
    t = exe.stat().st_mtime_ns
    assert vcpu.probe(tmp_path, adds=1_000_000) is not None
    assert exe.stat().st_mtime_ns == t
    assert vcpu.describe(None).startswith("vCPU probe: unavailable")


def test_fingerprint_is_the_same_at_one_and_two_threads():
    # reference: the kernel's determinism (design.md: the same bits for any thread count)
    fp = bk.fingerprint(steps=50, names=("dry500", "wet500"))
    assert set(fp) == {"dry500/1", "dry500/2", "wet500/1", "wet500/2"}
    assert fp["dry500/1"] == fp["dry500/2"]
    assert fp["wet500/1"] == fp["wet500/2"]
    assert fp["dry500/1"] != fp["wet500/1"]


def _this_build():
    """The directory that holds the imported wetdem package and its extension, as bench_ab
    takes a build (skips where the package is imported from elsewhere)."""
    pkg = Path(wd.__file__).parent  # (not resolved: a build may link the sources in)
    if not any(pkg.glob("_core*")):
        pytest.skip("wetdem is not imported from a directory that holds its extension")
    return pkg.parent


def test_ab_compares_a_build_with_itself():
    # reference: bench_ab prints the first build's ratio to itself as exactly x1.000
    build = _this_build()
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        bench_ab.main(
            ["--scene", "dry500", "--steps", "10", "--segments", "2", "--rounds", "2"]
            + [str(build), str(build)]
        )
    lines = [ln for ln in out.getvalue().splitlines() if "speed vs first" in ln]
    assert len(lines) == 2
    # the machine's state, read once a round
    probes = re.findall(r"round \d: vCPU probe \[G dependent adds/s\]: alone", out.getvalue())
    assert len(probes) == 2
    assert "x1.000 (min), x1.000 (median)" in lines[0]
    ratios = [float(x) for x in re.findall(r"x(\d+\.\d+)", lines[1])]
    assert len(ratios) == 2 and all(0 < x < 10 for x in ratios)


def test_ab_rebuild_times_the_neighbour_search():
    # reference: the same build twice finds the same pair table (hashed by each child), and its
    # speed against itself prints as exactly x1.000 for the first
    build = _this_build()
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        bench_ab.main(
            ["--scene", "dry500", "--rebuild", "--steps", "3", "--segments", "2"]
            + ["--rounds", "2", str(build), str(build)]
        )
    text = out.getvalue()
    assert "pair tables: the same in every build" in text
    assert len(re.findall(r"us/rebuild", text)) == 4
    lines = [ln for ln in text.splitlines() if "speed vs first" in ln]
    assert len(lines) == 2 and "x1.000 (min), x1.000 (median)" in lines[0]
    pairs = re.findall(r"pair table [0-9a-f]{16} \((\d+) pairs\)", text)
    assert len(pairs) == 2 and int(pairs[0]) > 500  # dry500: a dense packing


def test_ab_rebuild_refuses_in_process_modes():
    with pytest.raises(SystemExit):
        bench_ab.main(["--scene", "dry500", "--rebuild", "--lanes"])


def _one_build_both_ways(mode, threads):
    """bench_ab.py's in-process comparison `mode` on dry500: (the child's JSON, the output)."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        res = bench_ab.main(
            ["--scene", "dry500", "--steps", "5", "--rounds", "3", mode]
            + ["--threads", str(threads)]
        )
    return res, out.getvalue()


@pytest.mark.parametrize("threads", [1, 2])
def test_ab_stream_times_one_build_both_ways(threads):
    # reference: the kernel's own flag (Scene.streamed_records), read after every timed segment,
    # and its byte count (tests/test_determinism.py checks that count exactly)
    res, text = _one_build_both_ways("--stream", threads)
    assert len(res["cached"]) == len(res["streamed"]) == 3
    assert res["flag"] == {"cached": [False] * 3, "streamed": [True] * 3}
    # 500 spheres' arrays are far below any last-level cache: cached by default
    assert res["streamed_by_default"] is False
    assert 100 * 500 < res["step_bytes"] < 2000 * 500
    assert "so by default the records are cached" in text
    ratios = [float(x) for x in re.findall(r"x(\d+\.\d+) \((?:min|median)\)", text)]
    assert len(ratios) == 2 and all(0 < x < 10 for x in ratios)
    assert re.search(r"faster in \d of 3 rounds", text)
    # the threshold the child changed is its own: this process's is untouched
    assert wd._core.get_stream_threshold() == wd._core.default_stream_threshold()


@pytest.mark.parametrize("threads", [1, 2])
def test_ab_lanes_times_one_build_both_ways(threads):
    # reference: the kernel's own count of lane passes (Scene.lane_steps), read after every
    # timed segment: every middle step on lanes when asked, none otherwise
    # (tests/test_lane_kicks.py checks that both paths give the same bits)
    res, text = _one_build_both_ways("--lanes", threads)
    assert len(res["lanes"]) == len(res["per_particle"]) == 3
    assert res["lane_steps"] == {"lanes": [4] * 3, "per_particle": [0] * 3}
    ratios = [float(x) for x in re.findall(r"x(\d+\.\d+) \((?:min|median)\)", text)]
    assert len(ratios) == 2 and all(0 < x < 10 for x in ratios)
    assert re.search(r"faster in \d of 3 rounds", text)


def test_ab_lanes_refuses_two_builds():
    with pytest.raises(SystemExit):
        bench_ab.main(["--scene", "dry500", "--lanes", "/a", "/b"])


def test_ab_stream_refuses_two_builds():
    with pytest.raises(SystemExit):
        bench_ab.main(["--scene", "dry500", "--stream", "/a", "/b"])


def test_ab_refuses_a_single_build():
    with pytest.raises(SystemExit):
        bench_ab.main(["--scene", "dry500", "/nonexistent"])
