"""Property-based fuzzing of the Python API (hypothesis, bounded): any input either builds a
valid object or raises a clear ValueError/TypeError/RuntimeError -- never a crash or NaN."""

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import wetdem as wd

floats = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.floats(min_value=-1e-2, max_value=1e-2),
    st.sampled_from([0.0, -0.0, 1e-3, 5e-4, 1e300, -1e-300]),
)
SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
CLEAN = (ValueError, TypeError, RuntimeError)


@SETTINGS
@given(
    n=st.integers(min_value=0, max_value=4),
    coords=st.lists(floats, min_size=12, max_size=12),
    radii=st.lists(floats, min_size=4, max_size=4),
    edge=floats,
    periodic=st.booleans(),
    young=floats,
    dt=st.one_of(st.none(), floats),
    damping=floats,
)
def test_scene_construction_never_crashes(n, coords, radii, edge, periodic, young, dt, damping):
    try:
        mat = wd.Material.linear(young=young)
        dom = wd.PeriodicCell(edge) if periodic else wd.WallBox([0, 0, 0], [edge] * 3)
        pos = np.array(coords[: 3 * n]).reshape(n, 3)
        s = wd.Scene(pos, radii[:n], mat, dom, timestep=dt, local_damping=damping)
    except CLEAN:
        return
    s.run(20)
    assert np.all(np.isfinite(s.positions))
    assert np.all(np.isfinite(s.stress()))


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
