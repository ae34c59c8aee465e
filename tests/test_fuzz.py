"""Property-based fuzzing of the Python API (hypothesis, bounded): any input either builds a
valid object or raises a clear ValueError/TypeError/RuntimeError -- never a crash or NaN."""

import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import wetdem as wd

floats = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.floats(min_value=-1e-2, max_value=1e-2),
    st.sampled_from([0.0, -0.0, 1e-3, 5e-4, 1e300, -1e-300]),
)
# Derandomised (a fixed seed per test, no example database): the same examples in every run,
# so that CI cannot pass or fail by the draw. With random draws, test_fuzz_built_real_scenes
# failed once in a fresh clone: 9 of the 150 scenes built, against its floor of 10.
SETTINGS = settings(
    max_examples=150,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
    derandomize=True,
    database=None,
)
CLEAN = (ValueError, TypeError, RuntimeError)


def mostly(good, bad):
    """Valid values three times out of four, garbage otherwise."""
    return st.one_of(good, good, good, bad)


BUILT = {"scenes": 0}


@SETTINGS
@given(
    n=st.integers(min_value=0, max_value=6),
    coords=mostly(
        st.lists(st.floats(1e-3, 9e-3), min_size=18, max_size=18),
        st.lists(floats, min_size=18, max_size=18),
    ),
    radii=mostly(
        st.lists(st.floats(1e-4, 1e-3), min_size=6, max_size=6),
        st.lists(floats, min_size=6, max_size=6),
    ),
    edge=mostly(st.floats(1e-2, 5e-2), floats),
    periodic=st.booleans(),
    young=mostly(st.floats(1e6, 1e8), floats),
    dt=st.one_of(st.none(), st.none(), floats),
    damping=mostly(st.floats(0.0, 0.5), floats),
)
def test_scene_construction_never_crashes(n, coords, radii, edge, periodic, young, dt, damping):
    try:
        mat = wd.Material.linear(young=young)
        dom = wd.PeriodicCell(edge) if periodic else wd.WallBox([0, 0, 0], [edge] * 3)
        pos = np.array(coords[: 3 * n]).reshape(n, 3)
        s = wd.Scene(pos, radii[:n], mat, dom, timestep=dt, local_damping=damping)
    except CLEAN:
        return
    BUILT["scenes"] += 1
    try:
        s.run(50)
    except wd.SimulationError:  # overlapping random spheres may blow up: cleanly
        s.restore_last_good()
    assert np.all(np.isfinite(s.positions))
    assert np.all(np.isfinite(s.stress()))


def test_fuzz_built_real_scenes():
    # the scene fuzz above must exercise the kernel, not only the validation
    assert BUILT["scenes"] >= 10


@SETTINGS
@given(
    law=st.sampled_from(sorted(wd.capillary.laws()) + ["nonsense"]),
    r1=floats,
    r2=floats,
    gap=floats,
    control=floats,
    theta=floats,
    use_suction=st.booleans(),
)
def test_capillary_evaluate_never_crashes(law, r1, r2, gap, control, theta, use_suction):
    kw = {"suction": control} if use_suction else {"volume": control}
    if law == "constant":
        kw = {"force": control, "max_distance": abs(gap) if math.isfinite(gap) else gap}
    if law == "young_laplace" and use_suction:
        return  # the exact solver is slow; its failure modes are tested in test_capillary_*
    try:
        with warnings.catch_warnings():  # (garbage input is outside every law's validity range)
            warnings.simplefilter("ignore", UserWarning)
            out = wd.capillary.evaluate(law, r1, r2, gap, contact_angle=theta, **kw)
    except CLEAN:
        return
    for key in ("force", "volume", "rupture_distance"):
        assert np.all(np.isfinite(out[key])) or key == "rupture_distance"
    assert np.all(out["force"] >= 0)


@SETTINGS
@given(
    law=st.sampled_from(sorted(wd.capillary.laws()) + ["kelvin"]),
    suction=st.one_of(st.none(), floats),
    water=st.one_of(st.none(), floats),
    path=st.sampled_from(["wetting", "drying", "up"]),
    theta=floats,
)
def test_water_validation_never_crashes(law, suction, water, path, theta):
    try:
        w = wd.Water(law, suction=suction, water_content=water, path=path, contact_angle=theta)
    except CLEAN:
        return
    assert w.control in ("suction", "volume", "none")


def test_extreme_radius_found_by_fuzzing_is_refused():
    # regression (found by the fuzz): Soulie with r2 = 1e300 m underflowed V/R^3 to 0 -> NaN
    # (far outside Soulie's fit: its validity warning, emitted once per process, is not the
    # point here, and whether this test or an earlier one sees it depends on the order)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        with pytest.raises(ValueError, match="non-finite result"):
            wd.capillary.evaluate("soulie", 1.0, 1e300, 0.0, volume=1.0)
        # and far outside its fit (V/R2^3 ~ 1e-19) Soulie's constant c < 0 must not make it push
        out = wd.capillary.evaluate("soulie", 1.0, 372169.0, 0.125, volume=0.0078125)
    assert out["force"] >= 0
