"""Bad input gets a clear Python exception naming the parameter (never a crash)."""

import math

import numpy as np
import pytest

import wetdem as wd

MAT = wd.Material.linear(young=50e6)
BOX = wd.WallBox([0, 0, 0], [0.01, 0.01, 0.01])
POS = np.array([[0.002, 0.002, 0.002], [0.006, 0.006, 0.006]])
R = np.array([1e-3, 1e-3])


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"radii": [-1e-3, 1e-3]}, "radii must be > 0"),
        ({"radii": [0.0, 1e-3]}, "radii must be > 0"),
        ({"radii": [np.nan, 1e-3]}, "radii contains a non-finite"),
        ({"radii": [1e-3]}, "positions must have shape"),
        ({"radii": []}, "empty"),
        ({"positions": [[0.002, 0.002, np.inf], [0.006] * 3]}, "positions contains a non-finite"),
        ({"positions": [[0.002, 0.002], [0.006, 0.006]]}, "positions must have shape"),
        ({"positions": [[0.02, 0.002, 0.002], [0.006] * 3]}, "outside the wall box"),
        ({"timestep": 1.0}, "past the stability limit"),
        ({"timestep": -1e-6}, "timestep must be > 0"),
        ({"local_damping": 1.5}, "local_damping must be in"),
        ({"velocities": np.zeros((3, 3))}, "velocities must have shape"),
        ({"skin": 0.0}, "skin must be > 0"),
        ({"interaction_range": -1.0}, "interaction_range must be >= 0"),
        ({"domain": "box"}, "domain must be"),
        ({"material": "linear"}, "material must be"),
    ],
)
def test_scene_rejects(kwargs, match):
    args = {"positions": POS, "radii": R, "material": MAT, "domain": BOX}
    args.update(kwargs)
    with pytest.raises((ValueError, TypeError), match=match):
        wd.Scene(
            args.pop("positions"),
            args.pop("radii"),
            args.pop("material"),
            args.pop("domain"),
            **args,
        )


@pytest.mark.parametrize(
    "build,match",
    [
        (lambda: wd.Material.linear(young=-1), "young must be > 0"),
        (lambda: wd.Material.linear(young=1e6, friction_angle=math.pi / 2), "friction_angle"),
        (lambda: wd.Material.linear(young=1e6, density=float("nan")), "density must be finite"),
        (lambda: wd.Material.linear(young=1e6, restitution=0.0), "restitution must be in"),
        (lambda: wd.Material.hertz_mindlin(young=1e9, poisson=0.5), "poisson must be in"),
        (lambda: wd.WallBox([0, 0, 0], [1, 0, 1]), "walls overlap along axis 1"),
        (lambda: wd.PeriodicCell(0.0), "size must be > 0"),
        (lambda: wd.PeriodicCell(np.zeros((3, 3))), "degenerate"),
        (lambda: wd.PeriodicCell([1, 1]), "size must be"),
    ],
)
def test_parts_reject(build, match):
    with pytest.raises((ValueError, TypeError), match=match):
        build()


def test_periodic_outside_and_too_small():
    cell = wd.PeriodicCell(0.01)
    with pytest.raises(ValueError, match="outside the periodic cell"):
        wd.Scene([[0.011, 0.001, 0.001]], [1e-3], MAT, cell)
    # a cell narrower than twice the interaction distance is refused by the core
    with pytest.raises(RuntimeError, match="periodic cell too small"):
        wd.Scene([[0.001, 0.001, 0.001]], [1e-3], MAT, wd.PeriodicCell(0.004))


def test_blow_up_stops_with_reason():
    # two spheres deeply overlapped with a time step at the two-body limit: the run must stop
    # with SimulationError naming the step, not return garbage
    pos = np.array([[0.005, 0.005, 0.005], [0.0062, 0.005, 0.005]])
    limit = wd.estimate_timestep(R, MAT, coordination=1)
    s = wd.Scene(pos, R, MAT, BOX, timestep=0.99 * limit, check_stability=False)
    with pytest.raises(wd.SimulationError, match="step") as err:
        s.run(100000, chunk=10)
    assert err.value.step >= 0 and err.value.reason
    # the state at the start of the failing chunk is kept, finite, and can be saved
    step = s.restore_last_good()
    assert step <= err.value.step and np.all(np.isfinite(s.positions))
    assert np.all(np.isfinite(s.velocities))


def test_stability_checks():
    # reference: Gershgorin bound of the contact network. Three spheres in a row: the middle one
    # has two contacts, so its limit is 1/sqrt(2) of the two-body limit.
    r3 = np.full(3, 1e-3)
    limit = wd.estimate_timestep(r3, MAT, coordination=1)
    row = np.array([[0.003, 0.005, 0.005], [0.00499, 0.005, 0.005], [0.00698, 0.005, 0.005]])
    with pytest.raises(ValueError, match="initial contact network"):
        wd.Scene(row, r3, MAT, BOX, timestep=0.9 * limit)
    # the same row, apart and closing in: the check at a neighbour rebuild stops the run
    apart = row + np.array([[-3e-4, 0, 0], [0, 0, 0], [3e-4, 0, 0]])
    vel = np.array([[0.5, 0, 0], [0, 0, 0], [-0.5, 0, 0]])
    s = wd.Scene(apart, r3, MAT, BOX, velocities=vel, timestep=0.9 * limit, skin=1e-5)
    with pytest.raises(wd.SimulationError, match="stability limit|unstable"):
        s.run(20000)


def test_views_are_read_only():
    s = wd.Scene(POS, R, MAT, BOX)
    with pytest.raises(ValueError):
        s.positions[0, 0] = 1.0
    assert s.positions.base is not None  # a view on the core's memory, not a copy
