"""Two-sphere normal impact: contact duration and restitution against analytic/ODE references."""

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

import wetdem as wd

RHO = 2650.0
V0 = 0.05  # approach speed of each sphere [m/s]


def collide(material, r1, r2, dt_fraction=2e-3, steps_max=200000):
    """Head-on impact in a large wall box; returns (contact duration, restitution, dt)."""
    gap0 = 1e-6
    x1 = np.array([0.0, 0.0, 0.0])
    x2 = np.array([r1 + r2 + gap0, 0.0, 0.0])
    pos = np.array([x1, x2]) + 0.05
    box = wd.WallBox([0, 0, 0], [0.1 + r1 + r2, 0.1, 0.1])
    m1, m2 = (RHO * 4 / 3 * np.pi * r**3 for r in (r1, r2))
    meff = m1 * m2 / (m1 + m2)
    # a time step small against the contact duration (estimated from the linear stiffness)
    kn = 2 * material.young * r1 * r2 / (r1 + r2)
    tc_est = math.pi * math.sqrt(meff / kn)
    if material.law == "hertz_mindlin":
        tc_est = hertz_duration(material, r1, r2, meff, 2 * V0)
    dt = dt_fraction * tc_est
    vel = np.array([[V0, 0, 0], [-V0, 0, 0]])
    s = wd.Scene(pos, [r1, r2], material, box, velocities=vel, timestep=dt, skin=0.1 * r1)
    in_contact, t_start, t_end = False, None, None
    for _ in range(steps_max):
        s.run(1)
        p = s.positions
        gap = np.linalg.norm(p[1] - p[0]) - r1 - r2
        if gap < 0 and not in_contact:
            in_contact, t_start = True, s.time
        if gap >= 0 and in_contact:
            t_end = s.time
            break
    assert t_end is not None, "spheres never separated"
    vrel = s.velocities[1, 0] - s.velocities[0, 0]
    return t_end - t_start, vrel / (2 * V0), dt


def hertz_duration(material, r1, r2, meff, v):
    """Hertz impact time: 2 (dmax / v) int_0^1 dx / sqrt(1 - x^(5/2)) (Johnson 1985, 11.2)."""
    estar = material.effective_modulus
    k = 4 / 3 * estar * math.sqrt(r1 * r2 / (r1 + r2))
    dmax = (5 * meff * v**2 / (4 * k)) ** 0.4
    integral = quad(lambda x: 1 / math.sqrt(1 - x**2.5), 0, 1, limit=200)[0]
    return 2 * dmax / v * integral


@pytest.mark.parametrize("r1,r2", [(1e-3, 1e-3), (1e-3, 2e-3), (0.5e-3, 2e-3)])
def test_linear_contact_duration(r1, r2):
    # reference: undamped linear oscillator, t_c = pi sqrt(m*/kn)
    mat = wd.Material.linear(young=50e6, stiffness_ratio=0.5, density=RHO)
    tc, e, dt = collide(mat, r1, r2)
    m1, m2 = (RHO * 4 / 3 * np.pi * r**3 for r in (r1, r2))
    meff = m1 * m2 / (m1 + m2)
    exact = math.pi * math.sqrt(meff / (2 * 50e6 * r1 * r2 / (r1 + r2)))
    assert abs(tc - exact) <= 2 * dt  # contact is detected to within a step at each end
    assert e == pytest.approx(1.0, abs=1e-3)  # elastic: restitution 1


@pytest.mark.parametrize("r1,r2", [(1e-3, 1e-3), (1e-3, 3e-3)])
def test_hertz_contact_duration(r1, r2):
    # reference: Hertz impact time by quadrature (Johnson, Contact Mechanics, 1985)
    mat = wd.Material.hertz_mindlin(young=70e9, poisson=0.25, density=RHO)
    tc, e, dt = collide(mat, r1, r2)
    m1, m2 = (RHO * 4 / 3 * np.pi * r**3 for r in (r1, r2))
    exact = hertz_duration(mat, r1, r2, m1 * m2 / (m1 + m2), 2 * V0)
    assert abs(tc - exact) <= 2 * dt
    assert e == pytest.approx(1.0, abs=1e-3)


def ode_restitution(force, meff, v):
    """Restitution of m* x'' = -F(x, x') from x = 0, x' = v until x returns to 0 (or the
    force vanishes and stays zero): the damping model integrated to rtol 1e-10."""

    def rhs(t, y):
        return [y[1], -force(y[0], y[1]) / meff]

    def out(t, y):
        return y[0]

    out.terminal, out.direction = True, -1
    sol = solve_ivp(rhs, (0, 1.0), [1e-15, v], events=out, rtol=1e-10, atol=1e-16, max_step=1e-6)
    return -sol.y_events[0][0][1] / v


@pytest.mark.parametrize("e_target", [0.3, 0.6, 0.9])
def test_linear_restitution(e_target):
    # reference: the same spring-dashpot with the no-tension clamp, integrated by scipy; and the
    # analytic e for the unclamped dashpot (close for weak damping).
    r = 1e-3
    mat = wd.Material.linear(young=50e6, stiffness_ratio=0.5, density=RHO, restitution=e_target)
    _, e, _ = collide(mat, r, r)
    m = RHO * 4 / 3 * np.pi * r**3
    meff, kn = m / 2, 50e6 * r
    c = 2 * mat.damping_ratio * math.sqrt(meff * kn)
    e_ode = ode_restitution(lambda x, u: max(0.0, kn * x + c * u), meff, 2 * V0)
    assert e == pytest.approx(e_ode, rel=3e-3)
    # beta is calibrated for the clamped dashpot, so the requested restitution comes out
    assert e == pytest.approx(e_target, rel=3e-3)
    # the textbook beta (unclamped oscillator) would have given a larger restitution
    le = math.log(e_target)
    beta_textbook = -le / math.sqrt(le * le + math.pi**2)
    assert mat.damping_ratio > beta_textbook


@pytest.mark.parametrize("e_target", [0.2, 0.7])
def test_hertz_restitution(e_target):
    # reference: Hertz spring with the Tsuji-type dashpot integrated by scipy
    r = 1e-3
    mat = wd.Material.hertz_mindlin(young=70e9, poisson=0.25, density=RHO, restitution=e_target)
    _, e, _ = collide(mat, r, r)
    m = RHO * 4 / 3 * np.pi * r**3
    meff, rs, es = m / 2, r / 2, mat.effective_modulus
    beta = mat.damping_ratio

    def force(x, u):
        x = max(x, 0.0)
        a = math.sqrt(rs * x)
        damp = 2 * math.sqrt(5 / 6) * beta * math.sqrt(2 * es * a * meff)
        return max(0.0, 4 / 3 * es * a * x + damp * u)

    e_ode = ode_restitution(force, meff, 2 * V0)
    assert e == pytest.approx(e_ode, rel=5e-3)
    # beta is calibrated on the dimensionless clamped Hertz model: the target comes out
    assert e == pytest.approx(e_target, rel=5e-3)
