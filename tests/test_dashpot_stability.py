"""Where a dashpot (``restitution``) makes the explicit scheme or the stress servo fail.

Two failure regions, each located here by running either side of its predicted boundary:

- The time step. The dashpot reads the half-step velocity, and leapfrog on a mode of angular
  frequency w and damping ratio z is stable only for w dt < 2 (sqrt(1 + z^2) - z) (the
  characteristic polynomial of the scheme: det = 1 - 2 z w dt, and 1 + trace + det > 0 gives
  the bound). The undamped bound 2 / w let heavily damped contacts ring and grow.
- The stress servo. The dashpots answer a strain rate at once, sigma = sigma_el + H rate, so a
  proportional servo of gain g maps one step's rates to -(g / s) H times them in the next: it
  oscillates and grows where (g / s) rho(H) > 1. Before the cap (Scene::apply_control), a
  periodic packing with restitution 0.5 stayed agitated at twice its target stress, and Hertz
  packings with any dashpot did not compact.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import wetdem as wd

R, YOUNG = 1e-3, 50e6


def damped_limit(w, z):
    """Exact leapfrog limit of a damped oscillator (reference: the derivation above)."""
    return 2.0 / w * (math.sqrt(1.0 + z * z) - z)


@pytest.mark.parametrize("restitution", [0.9, 0.5, 0.2, 0.05])
def test_time_step_limit_of_a_damped_contact(restitution):
    """A sphere resting on the floor under gravity: one linear contact with a dashpot, kn =
    2 Y R against a wall, z = beta. Reference: the exact limit above, which the kernel's bound
    (critical_timestep, Gershgorin: exact for one contact) and the two-body a-priori estimate
    must both equal; 5 % below it a small oscillation dies out, 5 % above it grows."""
    mat = wd.Material.linear(YOUNG, 0.0, np.radians(30), restitution=restitution)
    m = mat.density * 4.0 / 3.0 * math.pi * R**3
    kn = 2.0 * YOUNG * R
    limit = damped_limit(math.sqrt(kn / m), mat.damping_ratio)
    # (two equal spheres have the same w and z as a sphere on a wall)
    assert wd.estimate_timestep([R], mat, coordination=1) == pytest.approx(limit, rel=1e-12)
    g, v0 = 9.81, 1e-6  # amplitude v0 / w ~ 2e-11 m, well inside the static overlap 1.1e-9 m
    for frac, grows in [(0.95, False), (1.05, True)]:
        box = wd.WallBox([0, 0, 0], [4 * R] * 3)
        s = wd.Scene(
            [[2 * R, 2 * R, R - m * g / kn]], [R], mat, box, timestep=0.5 * limit,
            gravity=[0, 0, -g], rotations=False, velocities=[[0, 0, -v0]],
            check_stability=False,
        )  # fmt: skip
        assert s.critical_timestep() == pytest.approx(limit, rel=1e-12)
        s._core.dt = frac * limit  # past the checks on purpose: the region where it fails
        s.run(2000)
        v = abs(float(np.array(s.velocities)[0, 2]))
        if grows:
            assert v > v0, f"{frac} x the limit should be unstable"
        else:
            assert v < 1e-3 * v0, f"{frac} x the limit should be stable"


def test_dashpot_lowers_the_checked_limit():
    """Reference: the same exact limit. The Scene refuses a time step past it (the undamped
    bound, 2 / w, would have let it through)."""
    mat = wd.Material.linear(YOUNG, 0.0, np.radians(30), restitution=0.05)
    m = mat.density * 4.0 / 3.0 * math.pi * R**3
    w = math.sqrt(2.0 * YOUNG * R / m)
    limit = damped_limit(w, mat.damping_ratio)
    assert limit < 0.3 * (2.0 / w)
    pos = [[0.003, 0.005, 0.005], [0.00499, 0.005, 0.005]]
    with pytest.raises(ValueError, match="stability limit"):
        wd.Scene(pos, [R, R], mat, wd.WallBox([0] * 3, [0.01] * 3), timestep=1.5 * limit)
    # the default time step stays inside it
    s = wd.Scene(pos, [R, R], mat, wd.WallBox([0] * 3, [0.01] * 3))
    assert s.timestep < s.critical_timestep()


@pytest.fixture(scope="module")
def dense():
    """A compacted periodic packing (no dashpot while compacting), at rest."""
    mat = wd.Material.linear(YOUNG, 0.5, np.radians(30))
    s, _ = wd.packing.periodic(300, wd.psd.uniform_by_mass(80e-6, 120e-6), mat, stress=10e3, seed=2)
    return s


def with_dashpot(s, restitution=0.5):
    out = wd.Scene(
        s.positions, s.radii,
        wd.Material.linear(YOUNG, 0.5, np.radians(30), restitution=restitution),
        s.domain, local_damping=0.2,
    )  # fmt: skip
    return out


def test_viscous_modulus_matches_finite_difference(dense):
    """H_kj = d sigma_k / d rate_j of the dashpots, summed by the interaction loop, against the
    finite difference of the kernel's Love stress (reference) between two re-evaluations of the
    same state at rest, under compression along each axis in turn (no dashpot force is clamped
    then, so the difference is exactly linear; springs do not advance in a re-evaluation)."""
    s = with_dashpot(dense)
    s.set_stress_target(0, 10e3)  # H is measured for the servo: only under stress control

    def evaluate(rates):
        s.set_velocity_gradient(np.diag(-np.asarray(rates, float)))
        s.set_stress_target(0, 10e3)  # (the gradient stays until the servo's next step)
        zero = np.zeros((s.n, 3))
        s.set_velocities(zero, zero)  # invalidates the forces: run(0) re-evaluates
        s.run(0)
        return np.array(s.stress()), np.array(s._core.viscous_modulus)

    sig0, h = evaluate([0, 0, 0])
    assert np.all(np.diag(h) > 0) and np.allclose(h, h.T, rtol=0, atol=0)
    for j in range(3):
        rate = np.zeros(3)
        rate[j] = 1e-2 * 10e3 / h[j, j]  # a 1 % stress change
        sig, _ = evaluate(rate)
        col = (np.diag(sig) - np.diag(sig0)) / rate[j]
        np.testing.assert_allclose(col, h[:, j], rtol=1e-7)


def servo_run(s, factor, cap, steps=10_000):
    """An isotropic servo to 12 kPa from the 10 kPa packing, of gain factor * s / rho(H0)
    (H0: the viscous modulus at the start; max_rate out of the way), with or without the cap.
    Returns the largest relative stress error left, the steps where the cap bound, and the
    final stress."""
    s2 = with_dashpot(s)
    s2._core.servo_viscous_cap = cap
    for k in range(3):
        s2.set_stress_target(k, 12e3)
    s2.run(0)
    rho = float(np.max(np.abs(np.linalg.eigvalsh(np.array(s2._core.viscous_modulus)))))
    gain = factor * 12e3 / rho
    for k in range(3):
        s2.set_stress_target(k, 12e3, gain=gain, max_rate=1e3 * gain)
    s2.run(steps)
    sig = np.diag(s2.stress())
    return float(np.max(np.abs(sig / 12e3 - 1))), s2._core.servo_capped_steps, sig


def test_servo_fails_past_the_viscous_limit_and_the_cap_keeps_it_stable(dense):
    """Reference: the target stress. At twice the one-step limit (g / s) rho(H) = 1 the servo
    without the cap is still far from its target after 10 000 steps (measured: it stays off
    by 80-100 % from a quarter of the limit up, as the network stiffens and H grows: the cap is
    re-evaluated each step from the current H for that reason); with the cap it settles to
    1e-3. Well below the limit the cap does not bind and changes nothing, to the bit."""
    err, _, _ = servo_run(dense, 2.0, cap=False)
    assert err > 0.1
    err, capped, _ = servo_run(dense, 2.0, cap=True)
    assert err < 1e-3 and capped > 0
    err_off, capped_off, sig_off = servo_run(dense, 0.1, cap=False)
    err_on, capped_on, sig_on = servo_run(dense, 0.1, cap=True)
    assert capped_on == 0 and capped_off == 0
    np.testing.assert_array_equal(sig_on, sig_off)
    assert err_on < 2e-2


def test_no_dashpot_no_cap(dense):
    """Without a dashpot H is zero and the servo is left as set (the same bits as before)."""
    s = with_dashpot(dense, restitution=None)
    for k in range(3):
        s.set_stress_target(k, 10e3, gain=1e4, max_rate=1e2)
    s.run(50)
    assert np.all(np.array(s._core.viscous_modulus) == 0)
    assert s._core.servo_capped_steps == 0


@pytest.mark.parametrize(
    "material",
    [
        wd.Material.linear(YOUNG, 0.5, np.radians(30), restitution=0.5),
        wd.Material.linear(YOUNG, 0.5, np.radians(30), restitution=0.2),
        wd.Material.hertz_mindlin(70e9, restitution=0.5),
    ],
    ids=["linear-e0.5", "linear-e0.2", "hertz-e0.5"],
)
def test_packing_with_a_dashpot_converges(material):
    """The case that found the servo's failure: packing.periodic with a dashpot material did
    not converge in 500 000 steps (linear e = 0.5 agitated at 20 kPa for a 10 kPa target;
    Hertz with any restitution). Reference: the target stress and the unbalanced-force
    tolerance of the packing's own convergence test."""
    n = 300 if material.law == "linear" else 150
    s, rep = wd.packing.periodic(
        n, wd.psd.uniform_by_mass(80e-6, 120e-6), material, stress=10e3, seed=3
    )
    np.testing.assert_allclose(rep.stress, 10e3, rtol=1e-2)
    assert rep.unbalanced_force_ratio < 1e-2
