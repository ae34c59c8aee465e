"""Invalid scenes and simulations that blow up: a bad input gets a clear exception naming the
parameter, a run that blows up stops with SimulationError saying why (state kept for
restore_last_good) -- never silent garbage, a hang or a misleading message.

Each test names the defect of the audit it checks (/tmp/fuzz; numbers of the brief)."""

import re
import warnings

import numpy as np
import pytest

import wetdem as wd
from wetdem.errors import CellTooSmallError
from wetdem.scene import MAX_STEP_STRAIN

MAT = wd.Material.linear(young=1e7)
R = np.array([1e-3, 1e-3])
POS = np.array([[2e-3, 2e-3, 2e-3], [6e-3, 6e-3, 6e-3]])


def cell():
    return wd.PeriodicCell(1e-2)


def box():
    return wd.WallBox([0, 0, 0], [1e-2] * 3)


def pair(domain, **kw):
    return wd.Scene(POS, R, MAT, domain, **kw)


# ---------------------------------------------------------------- 7: wall box collapse
def test_box_collapse_stops_with_reason_and_keeps_state():
    # 7: walls driven together at 8e-4 strain per step (allowed) close in on the spheres within
    # ~2000 steps: the run must stop saying so, not squeeze the box to 1e-16 m
    s = pair(box())
    s.set_strain_rate([0.8 * MAX_STEP_STRAIN / s.timestep] * 3)
    with pytest.raises(wd.SimulationError, match="walls along axis") as err:
        s.run(20_000, chunk=500)
    assert "largest sphere diameter 0.002 m" in err.value.reason
    step = s.restore_last_good()
    assert step <= err.value.step
    lo, hi = s.walls
    assert np.all(hi - lo >= 2e-3) and np.all(np.isfinite(s.positions))


@pytest.mark.parametrize("domain", [box, cell], ids=["walls", "periodic"])
def test_strain_rate_past_the_step_limit_is_refused(domain):
    # 7, 14: 1e3 1/s at dt = 8e-6 s is 8e-3 strain per step (the box-collapse reproduction);
    # -1e8 1/s exploded the cell to 4e79 m. Refused, naming the entry; nothing changed.
    s = pair(domain())
    for rates, k in (([1e3, 0, 0], 0), ([0, 0, -1e8], 2)):
        with pytest.raises(ValueError, match=rf"rates\[{k}\] = .* strain per time step"):
            s.set_strain_rate(rates)
    s.run(10)
    np.testing.assert_array_equal(s.positions, pair(domain()).run(10).positions)


def test_velocity_gradient_past_the_step_limit_is_refused():
    # 14: a shear gradient of 1e6 1/s collapsed the cell; refused, naming the gradient
    s = pair(cell())
    g = np.zeros((3, 3))
    g[0, 2] = 1e6
    with pytest.raises(ValueError, match="gradient: the largest entry"):
        s.set_velocity_gradient(g)


def test_runaway_servo_stops_with_strain_per_step():
    # 14: a servo of gain and max rate 1e12 1/s drove the cell to zero width; the core stops
    # it before the first drift, saying the servo runs away
    s = pair(cell())
    for k in range(3):
        s.set_stress_target(k, 1e4, gain=1e12, max_rate=1e12)
    with pytest.raises(wd.SimulationError, match="strain per step .* stress servo runs away"):
        s.run(2000)
    assert s.restore_last_good() == 0


# ---------------------------------------------------------------- 8: triaxial
@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"strain_rate": 1e6}, r"^strain_rate: the strain rate 1e\+06 1/s is .* per time step"),
        ({"inertial_number": 1e3}, "^inertial_number: the strain rate"),
        ({"axial_strain": 0.01, "record_every": 10.0}, r"record_every \(10\) must be <= axial"),
        ({"lateral_max_rate": 1e8}, "^lateral_max_rate: the strain rate"),
        ({"checkpoint": "/nonexistent/x", "checkpoint_every": float("nan")}, "checkpoint_every"),
        ({"max_relax_steps": True}, "max_relax_steps must be a whole number"),
        ({"axis": True}, "axis must be a whole number"),
        ({"axis": 3}, "axis must be <= 2"),
    ],
)
def test_triaxial_refuses_rates_and_counts(kwargs, match):
    # 8, 14, 18: 1e6 1/s strained 4.66 in one step and returned an inverted cell; a record
    # interval of 10 strained far past axial_strain = 0.01; counts and axes named
    s = pair(cell())
    with pytest.raises((ValueError, TypeError), match=match):
        wd.paths.triaxial(s, 1e4, progress=False, **kwargs)
    assert s.step == 0


@pytest.mark.parametrize(
    "call,match",
    [
        (lambda s: wd.paths.isotropic(s, 1e4, chunk=float("nan")), "chunk must be a whole"),
        (lambda s: wd.paths.isotropic(s, 1e4, max_steps=None), "max_steps must be a whole"),
        (lambda s: wd.paths.isotropic(s, 1e12), r"^stress = 1e\+12 Pa exceeds .* young"),
        (lambda s: wd.paths.oedometric(s, 1e13, progress=False), "^stress = .* exceeds"),
        (lambda s: wd.paths.oedometric(s, 1e4, record_every=0.5), "record_every must be <="),
        (lambda s: wd.paths.oedometric(s, 1e4, strain_rate=1e3), "^strain_rate: the strain"),
        (
            lambda s: wd.paths.simple_shear(s, 1.0, normal_stress=1e4, strain_rate=1e3),
            "^strain_rate: the strain",
        ),
        (
            lambda s: wd.paths.simple_shear(s, 0.1, normal_stress=1e4, record_every=1.0),
            "record_every .* shear",
        ),
        (lambda s: s.set_stress_target(True, 1e4), "axis must be a whole number"),
        (lambda s: s.set_stress_target(0, -1e9), "^stress = .* exceeds"),
    ],
)
def test_paths_and_servo_refuse_bad_parameters(call, match):
    # 14, 18: targets of 1e12-1e13 Pa (far past the modulus: overlaps beyond the radii) ended in
    # a bare RuntimeError; NaN counts gave "cannot convert float NaN to integer"
    s = pair(cell())
    with pytest.raises((ValueError, TypeError), match=match):
        call(s)
    assert s.step == 0


# ---------------------------------------------------------------- 9: set_material
def test_refused_material_leaves_the_scene_unchanged():
    # 9: the refused stiffer material was applied anyway and the next run blew up
    s, ref = (pair(cell()) for _ in range(2))
    x = [[2e-3] * 3, [3.9e-3, 2e-3, 2e-3]]  # in contact
    s.set_positions(x)
    ref.set_positions(x)
    with pytest.raises(ValueError, match="material: the time step .* past the new stability"):
        s.set_material(wd.Material.linear(young=1e12))
    assert s.material is not None and s.material.young == 1e7
    s.run(200)
    ref.run(200)
    np.testing.assert_array_equal(s.positions, ref.positions)


# ---------------------------------------------------------------- 10: sphere bigger than box
@pytest.mark.parametrize(
    "radius,upper,axis",
    [(2e-2, [1e-2] * 3, 0), (3e-3, [1e-2, 1e-2, 5e-3], 2), (5.01e-3, [1e-2] * 3, 0)],
)
def test_sphere_larger_than_its_box_is_refused(radius, upper, axis):
    # 10: a 4 cm sphere in a 1 cm box ran, porosity -32.5
    with pytest.raises(
        ValueError, match=rf"radii\[0\] = .* exceeds the wall box along axis {axis}"
    ):
        wd.Scene([[2.5e-3] * 3], [radius], MAT, wd.WallBox([0] * 3, upper))


def test_sphere_as_wide_as_its_box_is_accepted():
    # 10 (reference): a diameter equal to the box is a valid (touching) state
    s = wd.Scene([[5e-3] * 3], [5e-3], MAT, box())
    s.run(10)
    assert np.all(np.isfinite(s.positions))


# ---------------------------------------------------------------- 11: set_positions
@pytest.mark.parametrize(
    "domain,x,match",
    [
        (cell, [[-1e30, 0.5, 0.5], [6e-3] * 3], "particle 0 .* outside the periodic cell"),
        (cell, [[2e-3] * 3, [6e-3, 6e-3, 5.0]], "particle 1 .* outside the periodic cell"),
        (box, [[-5.0, 5e-3, 5e-3], [6e-3] * 3], "particle 0 .* outside the wall box"),
        (cell, [[1e-3 + 1j, 0, 0], [6e-3] * 3], "positions must be real"),
    ],
)
def test_set_positions_checks_the_domain(domain, x, match):
    # 11: set_positions silently wrapped -1e30 into the cell, and in a box led to a misleading
    # "time step too large"; refused like the constructor, the scene unchanged
    s = pair(domain())
    with pytest.raises((ValueError, TypeError), match=match):
        s.set_positions(x)
    np.testing.assert_array_equal(s.positions, POS)


def test_set_positions_accepts_drift_out_of_the_cell():
    # 11 (reference): positions read back drift out of the cell between rebuilds; a small
    # excursion (less than the skin plus a diameter) is wrapped as before
    s = pair(cell())
    s.set_positions([[-1e-4, 2e-3, 2e-3], [1.01e-2, 6e-3, 6e-3]])
    s.run(1)
    assert np.all((s.positions >= 0) & (s.positions < 1e-2))


# ---------------------------------------------------------------- 14: cell too small
@pytest.mark.parametrize(
    "kwargs,cause",
    [({"skin": 1.0}, "skin"), ({"interaction_range": 1.0}, "interaction_range")],
)
def test_cell_too_small_at_construction_names_the_cause(kwargs, cause):
    # 14: a bare RuntimeError "periodic cell too small ... use more particles"
    with pytest.raises(CellTooSmallError, match=rf"^{cause}: periodic cell too small") as err:
        pair(cell(), **kwargs)
    assert isinstance(err.value, ValueError) and isinstance(err.value, RuntimeError)
    assert "width 0.01 m" in str(err.value)


def test_cell_too_small_for_the_spheres_names_radii():
    # 14: one sphere of 1 mm in a 4 mm cell (below twice 2 R + skin)
    with pytest.raises(CellTooSmallError, match="^radii: periodic cell too small: width 0.004 m"):
        wd.Scene([[1e-3] * 3], [1e-3], MAT, wd.PeriodicCell(4e-3))


def test_huge_water_content_names_water_content_and_leaves_scene_dry():
    # 14: water_content = 1e200 gave "interaction distance 3.4e130 m; use more particles" at
    # the next run
    s = pair(cell())
    with pytest.raises(CellTooSmallError, match="^water_content: periodic cell too small"):
        s.wet(wd.Water("willett", water_content=1e200))
    assert not hasattr(s, "water") and s._core.range == 0.0
    s.run(10)  # still the dry scene


def test_bridges_past_the_pendular_regime_are_refused_in_a_box():
    # 14: no cell to overflow, but bridges reaching several diameters are not pendular
    s = pair(box())
    with pytest.raises(ValueError, match="^water_content: the liquid bridges would reach"):
        s.wet(wd.Water("willett", water_content=10.0))
    assert not hasattr(s, "water")


def test_cell_collapse_during_run_is_a_simulation_error_with_real_sizes():
    # 14: the cell compressed below twice the interaction distance raised a bare RuntimeError
    # (so restore_last_good said "no failed run with a kept state")
    s = pair(cell())
    s.set_strain_rate([0.8 * MAX_STEP_STRAIN / s.timestep, 0, 0])
    with pytest.raises(wd.SimulationError, match="periodic cell too small") as err:
        s.run(20_000, chunk=1000)
    width = float(re.search(r"width (\S+) m", err.value.reason).group(1))
    assert 0.004 < width < 0.0045  # the real width (not "0.000000")
    assert "2 x 0.00225 m = 0.0045 m" in err.value.reason
    assert s.restore_last_good() == 1000 * (err.value.step // 1000)  # the failing chunk's start
    assert width < s.cell_matrix[0, 0] < 1e-2


def test_core_neighbour_search_reports_sizes_in_g_format():
    # 14: "width 0.000000 m" for a cell of 4e79 m: the kernel's own message uses %g
    s = pair(cell())
    s._core.set_periodic(np.eye(3) * 1e-3)
    with pytest.raises(RuntimeError, match=r"width 0\.001 m .* 2 x 0\.00225 m"):
        s._core.rebuild()


# ---------------------------------------------------------------- 15: coincident centres
SHEARED = np.array([[1e-2, 4e-3, 0], [0, 1e-2, 0], [0, 0, 1e-2]])  # columns: cell vectors


@pytest.mark.parametrize(
    "domain,x,pair_ij",
    [
        (cell, [[5e-3] * 3, [2e-3] * 3, [5e-3] * 3], "0 and 2"),
        (box, [[2e-3] * 3, [5e-3] * 3, [5e-3, 5e-3, 5e-3 + 1e-7]], "1 and 2"),  # 1e-4 R apart
        (cell, [[1e-9, 5e-3, 5e-3], [1e-2 - 1e-9, 5e-3, 5e-3], [2e-3] * 3], "0 and 1"),  # wrap
        (
            lambda: wd.PeriodicCell(SHEARED),  # a sheared cell, across its boundary
            np.array([[1e-7, 0.5, 0.5], [1 - 1e-7, 0.5, 0.5], [0.5, 0.2, 0.2]]) @ SHEARED.T,
            "0 and 1",
        ),
    ],
)
def test_coincident_centres_are_refused(domain, x, pair_ij):
    # 15: two spheres at one centre were accepted, then blamed the time step at step 0
    r = [1e-3] * 3
    with pytest.raises(ValueError, match=rf"^positions: particles {pair_ij} have coincident"):
        wd.Scene(x, r, MAT, domain())
    ok = wd.Scene([[2e-3] * 3, [5e-3] * 3, [8e-3] * 3], r, MAT, domain())
    with pytest.raises(ValueError, match=rf"^positions: particles {pair_ij} have coincident"):
        ok.set_positions(x)
    assert ok.positions[0, 0] == 2e-3  # unchanged


@pytest.mark.parametrize("periodic", [True, False])
@pytest.mark.parametrize("seed", range(6))
def test_core_coincident_scan_matches_kd_tree(periodic, seed):
    # reference: the KD-tree search (scene._coincident, which set_positions uses) on the same
    # spheres; the constructor reads the pair with coincident centres off the neighbour list.
    # Random gas of 400 polydisperse spheres, with 0-3 centres copied onto others (1e-5 R off),
    # some across the periodic boundary of a sheared cell
    from wetdem.scene import COINCIDENT_FRACTION, _coincident

    rng = np.random.default_rng(seed)
    n = 400
    r = rng.uniform(0.2e-3, 0.6e-3, n)
    hm = np.array([[1.5e-2, 3e-3, 0], [0, 1.5e-2, 0], [0, 0, 1.5e-2]])
    frac = rng.uniform(0, 1, (n, 3))
    for _ in range(seed % 4):  # planted coincident pairs
        i, j = rng.choice(n, 2, replace=False)
        frac[j] = frac[i] + rng.normal(0, 1e-5 * r.min() / 1.5e-2, 3)
        if periodic and seed % 2:
            frac[i, 0], frac[j, 0] = 1e-9, 1 - 1e-9  # across the boundary
    if periodic:
        frac -= np.floor(frac)
        x, domain, h = frac @ hm.T, wd.PeriodicCell(hm), hm
    else:
        x, domain, h = 1e-3 + frac * 1.3e-2, wd.WallBox([0] * 3, [1.5e-2] * 3), None
    kd = _coincident(x, r, h)
    core = wd._core.Scene()
    core.set_particles(x, r, 2650.0)
    if periodic:
        core.set_periodic(hm)
    else:
        core.set_walls([0.0] * 3, [1.5e-2] * 3)
    core.skin = 0.25 * float(np.median(r))
    core.rebuild()
    i, j, d = core.first_coincident(COINCIDENT_FRACTION)
    assert (kd is None) == (i < 0)
    assert (seed % 4 == 0) == (kd is None)  # the planted pairs are found
    if kd is not None:
        assert (i, j) == kd[:2]
        assert d == pytest.approx(kd[2], rel=1e-6, abs=1e-15)
        with pytest.raises(ValueError, match=rf"^positions: particles {i} and {j} have coinc"):
            wd.Scene(x, r, MAT, domain)


def test_deep_but_distinct_overlap_is_not_coincident():
    # 15 (reference): centres 0.5 R apart are a (bad) overlap, not coincident
    s = wd.Scene([[5e-3] * 3, [5.5e-3, 5e-3, 5e-3]], R, MAT, cell(), check_stability=False)
    assert s.n == 2


# ---------------------------------------------------------------- 6: table domain
def test_table_law_outside_its_domain_is_refused():
    # 6: suction 1e8 Pa (u ~ 1e6) fell back to the exact solver per bridge per step: 20 steps
    # of 60 spheres took 10 s, without a word
    s = pair(cell())
    for suction in (1e8, 1e-3):
        with pytest.raises(ValueError, match=r"suction .* outside the young_laplace_table domain"):
            s.wet(wd.Water("young_laplace_table", suction=suction, path="drying"))
    assert not hasattr(s, "water")


def test_table_law_partly_outside_its_domain_warns():
    # 6: radii 0.1-1 mm at 2 Pa: the small pairs (u = 2.7e-3) are outside, the large inside
    x = [[2e-3] * 3, [6e-3] * 3, [4e-3, 8e-3, 2e-3]]
    s = wd.Scene(x, [1e-4, 1e-3, 1e-3], MAT, cell())
    water = wd.Water("young_laplace_table", suction=200.0, resolution="coarse")
    s.wet(water)  # inside for every pair
    with pytest.warns(UserWarning, match=r"some pairs .*|suction in \[.*\] Pa"):
        s.set_suction(2.0)
    assert s.suction == 2.0
    with pytest.raises(ValueError, match="every pair of this scene would"):
        s.set_suction(1e-6)
    assert s.suction == 2.0  # refused: unchanged


# ---------------------------------------------------------------- 18/20: counts and flags
@pytest.mark.parametrize(
    "steps,exc",
    [
        (float("nan"), ValueError),
        (float("inf"), ValueError),
        (None, TypeError),
        (2**63, ValueError),
        (True, TypeError),
        (2.5, ValueError),
        (-1, ValueError),
    ],
)
def test_run_steps_must_be_a_count(steps, exc):
    # 18: run(True) did one step, run(nan) "cannot convert float NaN to integer"
    s = pair(cell())
    with pytest.raises(exc, match="^steps must be"):
        s.run(steps)
    assert s.step == 0


@pytest.mark.parametrize(
    "kwargs,exc,match",
    [
        ({"chunk": float("nan")}, ValueError, "^chunk must be a whole number"),
        ({"chunk": 0}, ValueError, "^chunk must be >= 1"),
        ({"progress": "no"}, TypeError, "^progress must be True or False"),
        ({"keep_last_good": 1}, TypeError, "^keep_last_good must be True or False"),
    ],
)
def test_run_options_are_validated(kwargs, exc, match):
    # 18: run's chunk and flags
    with pytest.raises(exc, match=match):
        pair(cell()).run(10, **kwargs)


@pytest.mark.parametrize(
    "kwargs,exc,match",
    [
        ({"rotations": "no"}, TypeError, "^rotations must be True or False"),
        ({"track_energy": 1}, TypeError, "^track_energy must be True or False"),
        ({"check_stability": None}, TypeError, "^check_stability must be True or False"),
        ({"radii": [True, True]}, TypeError, "^radii must be numbers, got booleans"),
        ({"radii": np.array([1e-3 + 1j, 1e-3])}, TypeError, "^radii must be real numbers"),
        ({"velocities": np.full((2, 3), 1j)}, TypeError, "^velocities must be real"),
        ({"gravity": [True] * 3}, TypeError, "^gravity must be numbers"),
        (
            {"angular_velocities": [[1e300, 0, 0], [0, 0, 0]]},
            ValueError,
            r"^angular_velocities\[0\]: spin 1e\+300 rad/s",
        ),
        ({"velocities": [[0, 0, 0], [0, 0, 1e3]]}, ValueError, r"^velocities\[1\]: speed 1000"),
    ],
)
def test_scene_flags_types_and_initial_motion(kwargs, exc, match):
    # 18/20: rotations='no' turned rotations on, [True, True] became 1 m radii, complex radii
    # lost their imaginary part, a spin of 1e300 rad/s ran with infinite rotational energy
    args = {"positions": POS, "radii": R}
    args.update(kwargs)
    with pytest.raises(exc, match=match):
        wd.Scene(args.pop("positions"), args.pop("radii"), MAT, cell(), **args)


def test_set_velocities_refused_leaves_the_scene_unchanged():
    # 18/20: a refused spin (or speed) is not half applied
    s = pair(cell())
    with pytest.raises(ValueError, match=r"^angular_velocities\[1\]"):
        s.set_velocities([[1.0, 0, 0], [0, 0, 0]], [[0, 0, 0], [0, 0, 1e9]])
    assert np.all(s.velocities == 0) and np.all(s.angular_velocities == 0)


# ---------------------------------------------------------------- the time step setter
def test_timestep_setter_is_validated():
    # the advice "use a smaller time step" needs a public setter: positive, finite, within the
    # two-body limit, the contact network's limit and the boundary's strain per step
    s = pair(cell())
    dt = s.timestep
    s.timestep = 0.5 * dt
    assert s.timestep == 0.5 * dt
    for bad, exc, match in [
        (float("nan"), ValueError, "timestep must be finite"),
        (-1e-6, ValueError, "timestep must be > 0"),
        ("x", TypeError, "timestep must be a number"),
        (1.0, ValueError, r"past the stability limit .* \(two-body"),
    ]:
        with pytest.raises(exc, match=match):
            s.timestep = bad
    s.set_strain_rate([0.9 * MAX_STEP_STRAIN / s.timestep, 0, 0])
    with pytest.raises(ValueError, match="timestep .* strain .* per step, above the limit"):
        s.timestep = 2 * s.timestep
    assert s.timestep == 0.5 * dt


def test_contact_network_error_advises_the_timestep_setter_and_it_works():
    # the SimulationError of a time step past the contacts' limit points to Scene.timestep; a
    # smaller one set after restore_last_good then runs
    r3 = np.full(3, 1e-3)
    limit = wd.estimate_timestep(r3, MAT, coordination=1)
    x = np.array([[0.0027, 0.005, 0.005], [0.00499, 0.005, 0.005], [0.00728, 0.005, 0.005]])
    vel = np.array([[0.5, 0, 0], [0, 0, 0], [-0.5, 0, 0]])
    s = wd.Scene(x, r3, MAT, box(), velocities=vel, timestep=0.9 * limit, skin=1e-5)
    with pytest.raises(wd.SimulationError, match="stability limit") as err:
        s.run(20_000, chunk=100)
    assert "set a smaller Scene.timestep" in err.value.reason
    s.restore_last_good()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s.timestep = 0.5 * limit
    s.run(2000)
    assert np.all(np.isfinite(s.positions))
