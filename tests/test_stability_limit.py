"""The exact (spectral) stability limit against analytic cases, the kernel's own forces, the
Gershgorin bound it must never be below, and the leapfrog's actual behaviour either side of it."""

from __future__ import annotations

import math

import numpy as np
import pytest

import wetdem as wd
from wetdem.stability import spectral_timestep, stiffness_matrix

PSD = wd.psd.uniform_by_mass(1e-3, 3e-3)


def linear(friction_deg=30.0, young=50e6):
    return wd.Material.linear(
        young=young, stiffness_ratio=0.5, friction_angle=math.radians(friction_deg)
    )


def hertz():
    return wd.Material.hertz_mindlin(young=70e9, poisson=0.25)


@pytest.fixture(scope="module")
def packed():
    """A dense periodic packing at 10 kPa (the benchmark scenes' law and stress, 150 spheres),
    compacted without friction: in equilibrium by its normal forces alone, so a copy whose
    tangential springs start from zero is in equilibrium too."""
    s, _ = wd.packing.periodic(
        150, PSD, linear(), stress=10e3, seed=4, tolerance=1e-3, compaction_friction=0.0
    )
    return s


def copy_of(base, material=None, **kw):
    """A new scene on a packing's current positions and cell (or walls), springs from zero."""
    dom = wd.PeriodicCell(base.cell_matrix) if base.periodic else wd.WallBox(*base.walls)
    return wd.Scene(base.positions, base.radii, material or base.material, dom, **kw)


def two_spheres(material, r, overlap, rotations=True):
    d = 2 * r - overlap
    x = np.array([[0.0, 0.0, 0.0], [d, 0.0, 0.0]]) + 0.01
    return wd.Scene(
        x, [r, r], material, wd.PeriodicCell(0.05), local_damping=0.0, rotations=rotations
    )


@pytest.mark.parametrize("rotations", [True, False])
@pytest.mark.parametrize("overlap", [1e-9, 1e-5])
def test_two_equal_spheres_match_the_modes_by_hand(rotations, overlap):
    # reference: two equal spheres joined by a normal spring kn and a tangential spring kt at
    # the arm a = r - overlap / 2: w^2 = 2 kn / m (normal) and 2 kt / m (1 + a^2 m / I) (slip
    # with rotation; 2 kt / m without rotations), I = 2/5 m r^2
    r = 1e-3
    s = two_spheres(linear(), r, overlap, rotations)
    s.run(0)
    m = float(s.masses[0])
    kn = 2 * 50e6 * r * r / (2 * r)  # the linear law's kn = 2 Y R1 R2 / (R1 + R2)
    kt = 0.5 * kn
    arm = r - 0.5 * overlap
    slip = 2 * kt / m * (1 + arm**2 / (0.4 * r * r)) if rotations else 2 * kt / m
    w2 = max(2 * kn / m, slip)
    assert s.critical_timestep("spectral") == pytest.approx(2 / math.sqrt(w2), rel=1e-10)
    if overlap == 1e-9 and rotations:
        # at a vanishing overlap the arm is r and Gershgorin's row (max(kn, 3.5 kt)) is exact
        assert s.critical_timestep() == pytest.approx(2 / math.sqrt(w2), rel=1e-6)


def test_no_contact_is_infinite():
    # reference: no spring, no frequency: the leapfrog has no limit (as the Gershgorin bound)
    s = two_spheres(linear(), 1e-3, -1e-4)
    s.run(0)
    assert math.isinf(s.critical_timestep("spectral")) and math.isinf(s.critical_timestep())


def test_unknown_method_is_refused(packed):
    with pytest.raises(ValueError, match="method"):
        packed.critical_timestep("power")


def test_stiffness_matrix_is_symmetric_and_positive_semidefinite(packed):
    # reference: K = sum B^T Kc B with Kc positive definite: symmetric, no negative eigenvalue
    k, mass = stiffness_matrix(packed)
    kd = k.toarray()
    assert np.abs(kd - kd.T).max() <= 1e-12 * np.abs(kd).max()
    ev = np.linalg.eigvalsh(kd / np.sqrt(np.outer(mass, mass)))
    assert ev[0] >= -1e-9 * ev[-1]
    # rigid translations of the whole periodic packing load no spring
    u = np.zeros(kd.shape[0])
    u[0::6] = 1.0
    assert np.abs(kd @ u).max() <= 1e-9 * np.abs(kd).max()


def test_lanczos_matches_the_dense_eigenvalues(packed):
    # reference: numpy's dense symmetric eigensolver on the same matrix
    k, mass = stiffness_matrix(packed)
    w2 = np.linalg.eigvalsh(k.toarray() / np.sqrt(np.outer(mass, mass)))[-1]
    assert spectral_timestep(packed) == pytest.approx(2 / math.sqrt(w2), rel=1e-7)


def test_the_same_bits_on_every_call(packed):
    # reference: design.md's determinism: a run at a fraction of the limit must not depend on
    # which call computed it (ARPACK's default start vector is random)
    s = copy_of(packed)
    assert len({s.critical_timestep("spectral").hex() for _ in range(4)}) == 1


def test_stiffness_matrix_is_the_kernels_force_response():
    # reference: the kernel's own forces. From a state with fresh springs, one step of a tiny
    # time step with velocities v and spins w changes the forces and torques by -K (v, w) dt
    # (to first order in dt; the half kick adds O(dt^2)). High friction: no contact slides.
    # K leaves out the geometric stiffness of the turning normals, f / |d| = kn overlap / |d|
    # for the linear law, about stress / Y of kn: 2e-4 at 10 kPa with Y = 50 MPa. At 100 Pa
    # (2e-6) the comparison tests the assembly, not that omission.
    mat = linear(80.0)
    base, _ = wd.packing.periodic(100, PSD, mat, stress=100.0, seed=5, tolerance=1e-2)
    s = copy_of(base, local_damping=0.0, timestep=1e-11)
    rng = np.random.default_rng(0)
    vel = rng.normal(0, 1e-3, (s.n, 3))
    spin = rng.normal(0, 1.0, (s.n, 3))
    s.set_velocities(vel, spin)
    s.run(0)
    f0, t0 = np.array(s.forces), np.array(s.torques)
    s.run(1)
    df = (np.array(s.forces) - f0) / s.timestep
    dt_ = (np.array(s.torques) - t0) / s.timestep
    k, _ = stiffness_matrix(s)
    x = np.zeros(6 * s.n)
    for q in range(3):
        x[q::6], x[3 + q :: 6] = vel[:, q], spin[:, q]
    kx = -(k @ x)
    # the omitted geometric terms, relative to the springs: overlap / |d| at most
    it = s.interactions()
    c = it["in_contact"]
    geo = float(np.max(-it["gap"][c] / np.linalg.norm(it["branch"][c], axis=1)))
    assert geo < 1e-4  # the premise: a loose enough packing
    kf = np.column_stack([kx[q::6] for q in range(3)])
    kt = np.column_stack([kx[3 + q :: 6] for q in range(3)])
    assert np.abs(df - kf).max() <= 3 * geo * np.abs(kf).max()
    assert np.abs(dt_ - kt).max() <= 3 * geo * np.abs(kt).max()


@pytest.fixture(scope="module", params=["periodic", "walls"])
def small_packing(request):
    make = wd.packing.box if request.param == "walls" else wd.packing.periodic
    s, _ = make(80, PSD, linear(), stress=10e3, seed=6, tolerance=5e-2)
    return s


@pytest.mark.parametrize("law", ["linear", "hertz"])
@pytest.mark.parametrize("rotations", [True, False])
def test_never_below_the_gershgorin_bound(small_packing, law, rotations):
    # reference: Gershgorin's theorem: the bound's w^2 is at least the largest eigenvalue (the
    # Hertz scenes on the linear law's packing: other overlaps' stiffnesses, the same theorem)
    mat = linear() if law == "linear" else hertz()
    s = copy_of(small_packing, mat, rotations=rotations, local_damping=0.2)
    s.run(0)
    g, e = s.critical_timestep(), s.critical_timestep("spectral")
    assert math.isfinite(g) and e >= g * (1 - 1e-12)
    if small_packing.periodic is False:
        assert np.any(s._core.contact_springs()["wall_kn"] > 0)  # walls touched: in K


@pytest.mark.parametrize("law", ["linear", "hertz"])
@pytest.mark.parametrize("rotations", [True, False])
def test_matrix_free_operator_is_the_assembled_matrix(small_packing, law, rotations):
    # reference: stiffness_matrix(), K assembled entry by entry. spectral_timestep applies
    # M^-1/2 K M^-1/2 without forming K (_Network.apply); on every unit vector and on random
    # ones the two agree to rounding (1e-12 of the largest entry), walls and rotations included
    from wetdem.stability import _Network

    mat = linear() if law == "linear" else hertz()
    s = copy_of(small_packing, mat, rotations=rotations)
    s.run(0)
    k, mass = stiffness_matrix(s)
    a = k.toarray() / np.sqrt(np.outer(mass, mass))
    net = _Network(s, s._core.contact_springs())
    assert net.size == a.shape[0] and not net.empty()
    op = np.column_stack([net.apply(e) for e in np.eye(net.size)])
    scale = np.abs(a).max()
    assert np.abs(op - a).max() <= 1e-12 * scale
    x = np.random.default_rng(2).standard_normal((3, net.size))
    for v in x:
        assert np.abs(net.apply(v) - a @ v).max() <= 1e-12 * scale * np.abs(v).sum()
    if not small_packing.periodic:
        assert net.wall_kn.size > 0  # the wall springs are in both


def _kinetic_after(base, dt_factor, steps):
    s = copy_of(base, linear(80.0), local_damping=0.0, check_stability=False)
    s.run(0)
    limit = s.critical_timestep("spectral")
    s.timestep = dt_factor * limit
    rng = np.random.default_rng(1)
    s.set_velocities(rng.normal(0, 1e-9, (s.n, 3)), rng.normal(0, 1e-6, (s.n, 3)))
    try:
        s.run(steps)
    except wd.SimulationError:
        return math.inf
    return 0.5 * float(np.asarray(s.masses) @ np.sum(np.asarray(s.velocities) ** 2, axis=1))


def test_the_leapfrog_fails_just_past_the_limit_and_not_before(packed):
    # reference: the leapfrog on a linear mode of frequency w is stable for w dt < 2 and grows
    # as |lambda|^n past it (|lambda| = 1.3 a step at w dt = 2.02). The packing is in
    # equilibrium and motions of 1e-9 m/s keep every contact closed and sticking (80 degrees),
    # so it is the linear system whose w the limit is of.
    # Measured (150 spheres, 300 steps): 3.3e-14 J at 0.5, 2.8e-14 at 0.99, 2.6e-7 at 1.01 of
    # the limit (the growth stops where contacts open).
    far_below = _kinetic_after(packed, 0.5, 300)
    below = _kinetic_after(packed, 0.99, 300)
    above = _kinetic_after(packed, 1.01, 300)
    assert math.isfinite(below) and below < 10 * far_below
    assert above > 1e4 * below


# ------------------------------------------------------ check_stability="spectral"
def _between_bound_and_limit(base):
    """A copy of the packing and a step between its Gershgorin bound and its exact limit."""
    s = copy_of(base, linear(80.0), local_damping=0.2)
    g, e = s.critical_timestep(), s.critical_timestep("spectral")
    assert e > 1.2 * g  # the premise: room between the two
    return s, 0.5 * (g + e), e


def test_spectral_mode_accepts_a_step_the_bound_refuses(packed, tmp_path):
    # reference: the two limits themselves (the tests above): a step between them is refused
    # by the Gershgorin check and accepted by the exact one, at construction, by the timestep
    # setter and by the check_stability setter
    s, dt, _ = _between_bound_and_limit(packed)
    with pytest.raises(ValueError, match="Gershgorin"):
        s.timestep = dt
    with pytest.raises(ValueError, match="Gershgorin"):
        copy_of(packed, linear(80.0), timestep=dt)
    a = copy_of(packed, linear(80.0), timestep=dt, check_stability="spectral")
    assert a.check_stability == "spectral" and a.timestep == dt
    s.check_stability = "spectral"
    s.timestep = dt
    a.spectral_check_every = 100
    a.run(250, chunk=1000)  # checks at steps 100 and 200, both passed
    assert a.step == 250 and a.spectral_check_every == 100
    with pytest.raises(ValueError, match="Gershgorin"):
        a.check_stability = True  # refused: the step is past the bound; unchanged
    assert a.check_stability == "spectral"
    # a checkpoint keeps the mode
    b = wd.Scene.load(a.save(tmp_path / "a.npz"))
    assert b.check_stability == "spectral" and b.timestep == dt


def test_spectral_mode_refuses_a_step_past_the_exact_limit(packed):
    # reference: spectral_timestep: past it, at construction and in the setter (ValueError,
    # the scene unchanged)
    s, dt, e = _between_bound_and_limit(packed)
    with pytest.raises(ValueError, match="exact"):
        copy_of(packed, linear(80.0), timestep=1.05 * e, check_stability="spectral")
    s.check_stability = "spectral"
    with pytest.raises(ValueError, match="exact"):
        s.timestep = 1.05 * e
    assert s.timestep < dt


def test_spectral_mode_stops_a_run_whose_contacts_stiffened(packed, monkeypatch):
    # reference: spectral_timestep at the start of each chunk. The step is set past the limit
    # behind the setter's back (as a stiffening network would put it): the run stops before
    # the chunk, with the reason, and restore_last_good gives the state it stopped at.
    s, _, e = _between_bound_and_limit(packed)
    s.check_stability = "spectral"
    s.spectral_check_every = 50
    calls = []
    exact = wd.stability.spectral_timestep
    monkeypatch.setattr(wd.stability, "spectral_timestep", lambda sc: calls.append(1) or exact(sc))
    s.run(30)
    s.run(20)  # the steps are counted across run calls: no check due yet
    assert calls == []
    s._core.dt = 1.05 * e
    x = np.array(s.positions)
    with pytest.raises(wd.SimulationError, match="exact stability limit"):
        s.run(100)
    assert calls == [1]
    assert s.step == 50 and np.array_equal(np.array(s.positions), x)
    assert s.restore_last_good() == 50 and np.array_equal(np.array(s.positions), x)


@pytest.mark.parametrize("value", [0, -1, 1.5, "10", None])
def test_spectral_check_every_is_validated(packed, value):
    s = copy_of(packed)
    with pytest.raises((TypeError, ValueError), match="spectral_check_every"):
        s.spectral_check_every = value
    assert s.spectral_check_every == 10_000


@pytest.mark.parametrize(
    "value, exc, match",
    [
        ("power", ValueError, "check_stability must be one of"),
        (None, TypeError, "check_stability must be True or False"),
        (1, TypeError, "check_stability must be True or False"),
    ],
)
def test_check_stability_values_are_validated(packed, value, exc, match):
    with pytest.raises(exc, match=match):
        copy_of(packed, check_stability=value)
    s = copy_of(packed)
    with pytest.raises(exc, match=match):
        s.check_stability = value
    assert s.check_stability == "gershgorin"
