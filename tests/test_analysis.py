"""Tests of wetdem.analysis on synthetic sets with known answers (fabric, fits, topology)."""

import math

import numpy as np
import pytest

from wetdem import analysis as A


# ---------------------------------------------------------------------- synthetic samplers
def axisym(x):
    """Deviatoric axisymmetric tensor diag(-x/3, -x/3, 2x/3): scalar sqrt(3/2 a:a) = x (axis z),
    density 1 + a:nn = 1 + x (3 cos^2 theta - 1)/3."""
    return np.diag([-x / 3, -x / 3, 2 * x / 3])


def random_deviator(rng, scale):
    m = rng.normal(size=(3, 3))
    m = 0.5 * (m + m.T)
    m -= np.trace(m) / 3 * np.eye(3)
    return scale * m / np.abs(np.linalg.eigvalsh(m)).max()


def sample_normals(a_c, m, seed):
    """m unit vectors from the density (1 + a_c:nn)/(4 pi) by rejection (fixed seed)."""
    rng = np.random.default_rng(seed)
    bound = 1.0 + np.linalg.eigvalsh(a_c).max()
    out = []
    while sum(len(o) for o in out) < m:
        v = rng.normal(size=(2 * m, 3))
        v /= np.linalg.norm(v, axis=1)[:, None]
        dens = 1.0 + np.einsum("ij,ci,cj->c", a_c, v, v)
        out.append(v[rng.uniform(0, bound, len(v)) < dens])
    return np.concatenate(out)[:m]


def synthetic_forces(n, f0, a_n, a_t):
    """Forces following the second-order densities of A.anisotropy's docstring."""
    fn = f0 * (1.0 + np.einsum("ij,ci,cj->c", a_n, n, n))
    atn = n @ a_t.T
    ft = (2.0 / 3.0) * f0 * (atn - np.einsum("ci,ci->c", atn, n)[:, None] * n)
    return fn[:, None] * n + ft


M = 40000
# standard deviation of one diagonal component of the estimate of a_c from M isotropic
# normals: 7.5 * sqrt(var(n_z^2)) / sqrt(M) = 7.5 * sqrt(4/45) / sqrt(M)  [derived]
SIGMA_COMPONENT = 7.5 * math.sqrt(4 / 45) / math.sqrt(M)


# ---------------------------------------------------------------------- fabric
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_isotropic_set_gives_zero_anisotropy(seed):
    # reference: isotropic normals -> a_c = 0; the scalar sqrt(3/2 a:a) of the estimate has
    # RMS sqrt(1.5 * 37.5 / M) = 7.5/sqrt(M) (derived: E[D:D] = 56.25 (2/3) / M); bound 2.5 RMS
    # (chi_5 tail ~1e-4). The brief's 3/sqrt(M) is on a 2.5x smaller scale than this
    # (15/2-normalised) measure.
    n = sample_normals(np.zeros((3, 3)), M, seed)
    f = synthetic_forces(n, 2.0, np.zeros((3, 3)), np.zeros((3, 3)))
    an = A.anisotropy(n, f, np.full(M, 1e-3))
    rms = 7.5 / math.sqrt(M)
    for key in ("a_c", "a_n", "a_t", "a_l"):
        assert abs(an.scalars[key]) < 2.5 * rms, key
    assert an.f0 == pytest.approx(2.0, rel=1e-3)  # f_n constant -> f0 = 2 up to weights
    assert an.l0 == pytest.approx(1e-3, rel=1e-2)


@pytest.mark.parametrize(
    "a_c, a_n, a_t",
    [
        (axisym(0.4), axisym(0.6), axisym(0.3)),
        (axisym(-0.3), axisym(0.2), axisym(-0.2)),
        ("random", "random", "random"),
    ],
)
def test_known_anisotropy_recovered(a_c, a_n, a_t):
    # reference: the generating densities E = (1 + a_c:nn)/4pi, f_n = f0(1 + a_n:nn),
    # f_t = (2/3) f0 (a_t n - (a_t:nn) n) (seed 002 / Guo & Zhao 2013 forms); sampling
    # tolerance 5 sigma of one component (SIGMA_COMPONENT, derived for a_c; the force
    # estimates inherit the a_c error through the 1/E weights, same order)
    rng = np.random.default_rng(7)
    if isinstance(a_c, str):
        a_c, a_n, a_t = (random_deviator(rng, s) for s in (0.4, 0.5, 0.3))
    n = sample_normals(a_c, M, seed=11)
    f = synthetic_forces(n, 3.0, a_n, a_t)
    an = A.anisotropy(n, f)
    tol = 5 * SIGMA_COMPONENT
    np.testing.assert_allclose(an.a_c, a_c, atol=tol)
    np.testing.assert_allclose(an.a_n, a_n, atol=tol)
    np.testing.assert_allclose(an.a_t, a_t, atol=tol)
    assert an.f0 == pytest.approx(3.0, rel=0.02)
    np.testing.assert_allclose(A.fabric_deviator(n), an.a_c, atol=1e-14)  # eq. 17 == a_c


def icosahedron():
    g = (1 + 5**0.5) / 2
    v = []
    for s1 in (-1, 1):
        for s2 in (-1, 1):
            v += [(0, s1, s2 * g), (s1, s2 * g, 0), (s2 * g, 0, s1)]
    v = np.array(v, float)
    return v / np.linalg.norm(v, axis=1)[:, None]


def test_force_anisotropy_exact_on_spherical_design():
    # reference: the 12 icosahedron vertices form a spherical 5-design, so <nn> = I/3 and the
    # 4th moments are isotropic: a_c = 0 and a_n, a_t are recovered exactly (1e-12)
    n = icosahedron()
    a_n, a_t = axisym(0.5), random_deviator(np.random.default_rng(3), 0.4)
    an = A.anisotropy(n, synthetic_forces(n, 1.5, a_n, a_t), np.full(12, 2e-3))
    np.testing.assert_allclose(an.a_c, 0, atol=1e-12)
    np.testing.assert_allclose(an.a_n, a_n, atol=1e-12)
    np.testing.assert_allclose(an.a_t, a_t, atol=1e-12)
    np.testing.assert_allclose(an.a_l, 0, atol=1e-12)
    assert an.f0 == pytest.approx(1.5, rel=1e-12)
    assert an.scalars["a_n"] == pytest.approx(0.5, rel=1e-12)
    # G^sf (seed 004 eq. 19) = (2/5)(a_n + a_t) for this set (derived from eq. 18)
    g = A.force_tensor(n, synthetic_forces(n, 1.5, a_n, a_t))["G"]
    np.testing.assert_allclose(g, 0.4 * (a_n + a_t), atol=1e-12)


@pytest.mark.parametrize("x", [0.2, 0.4])
def test_sff_matches_love_on_synthetic_set(x):
    # reference: Love stress sigma = (1/V) sum f (x) l of a set built on the SFF assumptions
    # (second-order densities, l = 2 Rbar); seed 004 eq. 14 keeps the D.G cross term and drops
    # 4th-order products, so agreement is to O(a^2) -- measured < 2 % of p here (tol 3 %)
    a_c, a_n, a_t = axisym(x), axisym(1.5 * x), axisym(0.5 * x)
    n = sample_normals(a_c, M, seed=5)
    rbar = 1e-3
    f = synthetic_forces(n, 2.0, a_n, a_t)
    nparticles = 2 * M // 6  # coordination 6
    volume = 1.0
    love = A.love_stress(f, 2 * rbar * n, volume)
    sff = A.sff_stress(volume, nparticles, rbar, contact_normals=n, contact_forces=f)
    p = np.trace(love) / 3
    assert np.abs(sff["total"] - love).max() < 0.03 * p
    # first-order q/p ~ (2/5)(a_c + a_n + a_t + a_l) (seed 002), O(a^2) error
    an = A.anisotropy(n, f, np.full(M, 2 * rbar))
    pl, ql = A.invariants(love)
    assert an.q_over_p == pytest.approx(ql / pl, abs=0.4 * x**2 + 0.02)


def test_sff_capillary_part_sign():
    # reference: seed 004 eq. 14, water term: attractive bridges (force -F n on j) give a
    # tensile (negative, compression positive) isotropic stress -(N Rbar/3V) omega_w F
    n = icosahedron()
    f = -0.01 * n
    out = A.sff_stress(1e-6, 4, 1e-3, bridge_normals=n, bridge_forces=f)
    expected = -(4 * 1e-3 / 3e-6) * (2 * 12 / 4) * 0.01 * np.eye(3)
    np.testing.assert_allclose(out["capillary"], expected, rtol=1e-12)
    np.testing.assert_allclose(out["capillary"], A.love_stress(f, 2e-3 * n, 1e-6), rtol=1e-12)


def test_orientation_distribution_and_plot():
    # reference: P(theta) of E = (1 + a:nn)/4pi is 1 + x (3 cos^2 - 1)/3 (bin average);
    # isotropic -> 1; sampling tolerance 5 sigma of a bin count (Poisson)
    import matplotlib

    matplotlib.use("Agg")
    x = 0.5
    n = sample_normals(axisym(x), M, seed=3)
    c, p, edges = A.orientation_distribution(n, bins=9)
    ce, ce1 = np.cos(edges[:-1]), np.cos(edges[1:])
    # bin average of 1 + x(3u^2-1)/3 over u = cos theta in [ce1, ce]
    exact = 1 + x / 3 * ((ce**3 - ce1**3) / (ce - ce1) - 1)
    counts = p * M * (ce - ce1)
    np.testing.assert_allclose(p, exact, atol=0, rtol=5 / np.sqrt(counts).min())
    c2, p2, _ = A.projected_orientation_distribution(n, bins=12)
    assert p2.mean() == pytest.approx(1.0, rel=1e-12)
    assert p2[[0, 5, 6, 11]].mean() < p2[[2, 3, 8, 9]].mean()  # more along z than along x
    ax = A.plot_orientation([n, sample_normals(np.zeros((3, 3)), 2000, 1)], labels=["c", "b"])
    assert ax.name == "polar" and len(ax.lines) == 2


# ---------------------------------------------------------------------- topology
def hand_built_pairs():
    # tetrahedron 0-1-2-3 (3 contacts each); chain 0-5-4 (4 has one contact, 5 has two but
    # becomes a rattler once 4 is removed); 6 isolated
    pairs = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3), (4, 5), (5, 0)]
    i, j = np.array(pairs).T
    return i, j, 7


def test_mechanical_coordination_iterative_rattlers():
    # reference: hand count -- rattlers {4, 5, 6} after two passes; 4 particles, 6 contacts
    i, j, n = hand_built_pairs()
    out = A.mechanical_coordination(i, j, n)
    assert out["n_rattlers"] == 3
    np.testing.assert_array_equal(np.flatnonzero(out["rattlers"]), [4, 5, 6])
    assert out["z"] == pytest.approx(3.0, abs=1e-15)
    assert A.coordination(i, j, n) == pytest.approx(16 / 7, abs=1e-15)
    # Thornton (2000) one pass: (2M - N1)/(N - N0 - N1) = (16 - 1)/(7 - 1 - 1)
    assert A.thornton_mechanical_coordination(i, j, n) == pytest.approx(3.0, abs=1e-15)
    assert A.floaters_fraction(i, j, n) == pytest.approx(1 / 7, abs=1e-15)
    z, k, pk = A.coordination(i, j, n, distribution=True)
    np.testing.assert_allclose(pk, np.array([1, 1, 1, 3, 1]) / 7)  # 6:0, 4:1, 5:2, 1..3:3, 0:4
    assert (pk * k).sum() == pytest.approx(z)


def test_scene_coordination_on_interactions_dict():
    # reference: same hand count through the dict wrapper; bridges: all pairs + (6, 0)
    i, j, n = hand_built_pairs()
    i, j = np.append(i, 6), np.append(j, 0)
    contact = np.array([True] * 8 + [False])

    class Fake:
        radii = np.ones(7)
        n = 7

        def interactions(self):
            p = len(i)
            return {
                "i": i,
                "j": j,
                "normal": np.tile([1.0, 0, 0], (p, 1)),
                "branch": np.tile([2.0, 0, 0], (p, 1)),
                "in_contact": contact,
                "bridge": np.ones(p, bool),
            }

    out = A.scene_coordination(Fake())
    assert out["z_mechanical"] == pytest.approx(3.0)
    assert out["z_bridge"] == pytest.approx(18 / 7)
    assert out["floaters"] == pytest.approx(1 / 7)
    assert out["bridges_pk"][0] == 0.0


# ---------------------------------------------------------------------- kinematics
def test_normalised_normal_displacement_affine_is_one():
    # reference: seed 001 fig. 7 -- dUn* = 1 for an affine deformation, to first order: the
    # error is ~ |eps|^2 l^2 / (eps:ln); excluding pairs with |eps:ln| < 1e-2 |eps| |l|
    # (min_affine = 1e-11 m) bounds it by ~1e-4 (tol 2e-4)
    rng = np.random.default_rng(0)
    la = rng.normal(size=(500, 3)) * 1e-3
    eps = random_deviator(rng, 1e-6) + 3e-7 * np.eye(3)
    lb = la - la @ eps.T
    dun = A.normalised_normal_displacement(la, lb, eps, min_affine=1e-11)
    ok = np.isfinite(dun)
    assert ok.mean() > 0.9
    np.testing.assert_allclose(dun[ok], 1.0, atol=2e-4)


def test_match_interactions_by_pair_and_image():
    # reference: hand-built sets; pair (0,1) image (1,0,0) differs from (0,1) image 0
    a = {
        "i": np.array([0, 0, 1]),
        "j": np.array([1, 1, 2]),
        "image": np.array([[0, 0, 0], [1, 0, 0], [0, 0, 0]]),
        "normal": np.eye(3),
        "branch": np.eye(3),
        "in_contact": np.array([True, True, False]),
    }
    b = dict(a, i=np.array([1, 0]), j=np.array([2, 1]), image=np.array([[0, 0, 0], [1, 0, 0]]))
    b["normal"], b["branch"], b["in_contact"] = np.eye(3)[:2], np.eye(3)[:2], np.ones(2, bool)
    ra, rb = A.match_interactions(a, b)
    np.testing.assert_array_equal(ra, [1])
    np.testing.assert_array_equal(rb, [1])
    ra, rb = A.match_interactions(a, b, kind="all")
    np.testing.assert_array_equal(ra, [1, 2])
    np.testing.assert_array_equal(rb, [1, 0])


# ---------------------------------------------------------------------- strength
PHI, COH = math.radians(28.0), 5e3
SIGMA3 = np.array([10e3, 20e3, 50e3, 100e3, 150e3, 200e3])  # six confinements (seed 002)


def mc_sigma1(s3, phi=PHI, c=COH):
    """Mohr-Coulomb failure in triaxial compression (physics-reference §6.7)."""
    s = math.sin(phi)
    return s3 * (1 + s) / (1 - s) + 2 * c * math.cos(phi) / (1 - s)


@pytest.mark.parametrize("phi_deg, c", [(20.0, 0.0), (28.0, 5e3), (40.0, 1.2e3)])
def test_fits_recover_exact_phi_c(phi_deg, c):
    # reference: exact Mohr-Coulomb points (physics-reference §6.7); both the p-q (seed 002)
    # and K_f (seed 004 eqs. 6, 10) fits must return phi and c to 1e-10
    phi = math.radians(phi_deg)
    s1 = mc_sigma1(SIGMA3, phi, c)
    kf = A.mohr_coulomb_kf(s1, SIGMA3)
    pq = A.mohr_coulomb_pq((s1 + 2 * SIGMA3) / 3, s1 - SIGMA3)
    for fit in (kf, pq):
        assert fit.phi == pytest.approx(phi, abs=1e-10)
        assert fit.c == pytest.approx(c, abs=1e-10 * 1e5)
        assert fit.r2 == pytest.approx(1.0, abs=1e-12)
        assert fit.rms < 1e-9 * 1e5
    mu = 6 * math.sin(phi) / (3 - math.sin(phi))
    assert pq.slope == pytest.approx(mu, rel=1e-12)
    assert pq.intercept == pytest.approx(6 * c * math.cos(phi) / (3 - math.sin(phi)), abs=1e-6)


def test_fits_noisy_points():
    # reference: exact points + 2 % Gaussian noise on sigma1 (fixed seed), 6 confinements x 4
    # repeats; tolerance from the least-squares standard error (~0.5 deg, ~1 kPa here): 2 deg
    # and 3 kPa
    rng = np.random.default_rng(42)
    s3 = np.repeat(SIGMA3, 4)
    s1 = mc_sigma1(s3) * (1 + 0.02 * rng.normal(size=s3.size))
    for fit in (A.mohr_coulomb_kf(s1, s3), A.mohr_coulomb_pq((s1 + 2 * s3) / 3, s1 - s3)):
        assert abs(fit.phi_deg - 28.0) < 2.0
        assert abs(fit.c - COH) < 3e3
        assert 0.95 < fit.r2 < 1.0
        assert fit.residuals.shape == (24,)


def test_effective_stress_cohesion_seed002_eq1():
    # reference: seed 002 eq. (1) -- if the contact stress obeys q_cont = mu_dry p_cont, the
    # Mohr-Coulomb fit of the total stress gives c / tan(phi_dry) = q_cap/mu_dry - p_cap (exact)
    mu = 0.9
    p_cap, q_cap = -3e3, 0.8e3  # attractive bridges: tensile mean capillary stress
    p_cont = np.array([5e3, 10e3, 20e3, 40e3, 60e3, 80e3])
    p, q = p_cont + p_cap, mu * p_cont + q_cap
    fit = A.mohr_coulomb_pq(p, q)
    assert fit.slope == pytest.approx(mu, rel=1e-12)
    assert A.effective_stress_cohesion(q_cap, p_cap, mu) == pytest.approx(fit.c, rel=1e-10)


@pytest.mark.parametrize(
    "call",
    [
        lambda: A.mohr_coulomb_kf([300e3], [100e3]),  # one confinement
        lambda: A.mohr_coulomb_kf([300e3, 310e3], [100e3, 100e3]),  # one distinct confinement
        lambda: A.mohr_coulomb_pq([10e3, np.nan, 30e3], [9e3, 18e3, 27e3]),  # NaN
        lambda: A.mohr_coulomb_pq([10e3, 20e3], [9e3, 18e3, 27e3]),  # mismatched
        lambda: A.anisotropy(np.zeros((0, 3)), np.zeros((0, 3))),  # empty contact set
        lambda: A.anisotropy(np.ones((4, 3)), np.ones((5, 3))),  # mismatched
        lambda: A.fabric_tensor(np.ones((4, 2))),  # wrong shape
        lambda: A.steady_state([0.1, 0.2], [1.0, 2.0]),  # empty window
    ],
)
def test_degenerate_input_raises(call):
    # reference: the brief -- degenerate input gets a ValueError naming the parameter
    with pytest.raises(ValueError, match=r"sigma3|sigma1|p:|q|normals|forces|window|mismatch"):
        call()


def test_network_of_empty_contact_set_raises():
    # reference: the brief (empty contact set -> ValueError naming the parameter)
    inter = {
        "i": np.array([0]),
        "j": np.array([1]),
        "normal": np.array([[1.0, 0, 0]]),
        "branch": np.array([[2e-3, 0, 0]]),
        "in_contact": np.array([False]),
        "normal_force": np.zeros(1),
        "tangential_force": np.zeros((1, 3)),
    }
    with pytest.raises(ValueError, match="source: the 'contact' network is empty"):
        A.network_anisotropy(inter)


def test_steady_state_and_peak():
    # reference: hand values; seed 002 averages over axial strain 0.35-0.5
    e = np.linspace(0, 0.6, 61)
    q = np.where(e < 0.1, e * 10, 1.0) + np.where(np.abs(e - 0.1) < 1e-9, 0.5, 0)
    mean, std, count = A.steady_state(e, q)
    assert mean == pytest.approx(1.0) and std == pytest.approx(0.0) and count == 16
    e_pk, q_pk, _ = A.peak(e, q)
    assert e_pk == pytest.approx(0.1) and q_pk == pytest.approx(1.5)


# ---------------------------------------------------------------------- Bishop, chi
def test_bishop_chi_functions():
    # reference: seed 004 eq. 12 evaluated by hand: chi(0.05) = 0.2375, chi(0.10) = 0.44,
    # chi(0.15) = 0.3375 - 0.495 + 0.84 = 0.6825 (physics-reference §6.5 lists 0.678 for
    # 0.15: an arithmetic slip there; 0.238 and 0.440 agree)
    np.testing.assert_allclose(
        A.chi_wang_li_yu(np.array([0.05, 0.10, 0.15])), [0.2375, 0.44, 0.6825], atol=1e-12
    )
    # seed 004 eq. 9 (c' = 0): c = chi s tan(phi) round trip
    phi, s, chi = math.radians(30), 2e3, 0.3
    assert A.bishop_chi(chi * s * math.tan(phi), s, phi) == pytest.approx(chi, rel=1e-12)
    assert A.chi_dem(-600.0, 2e3) == pytest.approx(0.3)  # compression-positive p_cap < 0
    with pytest.raises(ValueError, match="suction"):
        A.bishop_chi(1.0, 0.0, phi)


# ---------------------------------------------------------------------- tensile strength
def lattice_bonds(kind, n_cells, radius):
    """Periodic simple-cubic or fcc lattice of touching spheres; returns (N, pairs, V, L)."""
    if kind == "sc":
        basis, a = np.zeros((1, 3)), 2 * radius
    else:
        basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
        a = 2 * math.sqrt(2) * radius
    grid = np.stack(np.meshgrid(*[np.arange(n_cells)] * 3, indexing="ij"), -1).reshape(-1, 3)
    pos = ((grid[:, None, :] + basis[None]) * a).reshape(-1, 3)
    edge = n_cells * a
    d = pos[None] - pos[:, None]
    d -= edge * np.round(d / edge)
    dist = np.linalg.norm(d, axis=2)
    i, j = np.nonzero(np.triu(np.abs(dist - 2 * radius) < 1e-9 * radius, 1))
    return len(pos), i, j, edge**3, d[i, j]


@pytest.mark.parametrize("kind, z", [("sc", 6), ("fcc", 12)])
def test_rumpf_equals_love_weber_on_lattice(kind, z):
    # reference: physics-reference §6.2 -- for a monodisperse isotropic bonded set at contact,
    # Love-Weber p = phi Z F/(pi d^2) = Rumpf (identity, 1e-12)
    radius, force = 0.1e-3, 2 * math.pi * 0.072 * 0.1e-3
    n, i, j, volume, branch = lattice_bonds(kind, 3, radius)
    assert 2 * len(i) / n == z
    phi = n * 4 / 3 * math.pi * radius**3 / volume
    rumpf = A.rumpf_tensile_strength(phi, z, force, 2 * radius)
    lw = A.love_weber_mean_stress(np.full(len(i), force), np.linalg.norm(branch, axis=1), volume)
    assert lw == pytest.approx(rumpf, rel=1e-12)
    # the tensor route: minus the trace/3 of the compression-positive Love stress of -F n
    nrm = branch / np.linalg.norm(branch, axis=1)[:, None]
    sigma = A.love_stress(-force * nrm, branch, volume)
    assert -np.trace(sigma) / 3 == pytest.approx(rumpf, rel=1e-12)
    np.testing.assert_allclose(sigma, -rumpf * np.eye(3), atol=1e-12 * rumpf)  # isotropic
    kappa = force / radius  # F = kappa sqrt(Ri Rj)
    poly = A.tensile_strength_polydisperse(
        np.full(n, radius), i, j, solid_fraction=phi, kappa=kappa
    )
    assert poly == pytest.approx(rumpf, rel=1e-12)


def test_polydisperse_tensile_strength_is_love_weber():
    # reference: physics-reference §6.2 derivation -- with V = sum(4/3 pi R^3)/phi,
    # phi Z kappa <sqrt(RiRj)(Ri+Rj)>/(8 pi <R^3>) = (1/3V) sum F_b L_b exactly
    rng = np.random.default_rng(1)
    r = rng.uniform(0.5e-3, 1.5e-3, 200)
    i, j = rng.integers(0, 200, (2, 700))
    keep = i != j
    i, j = i[keep], j[keep]
    phi, kappa = 0.6, 0.9
    volume = np.sum(4 / 3 * np.pi * r**3) / phi
    f, lb = kappa * np.sqrt(r[i] * r[j]), r[i] + r[j]
    lw = A.love_weber_mean_stress(f, lb, volume)
    poly = A.tensile_strength_polydisperse(r, i, j, solid_fraction=phi, kappa=kappa)
    assert poly == pytest.approx(lw, rel=1e-12)
    assert A.tensile_strength_polydisperse(r, i, j, solid_fraction=phi, force=f) == pytest.approx(
        lw, rel=1e-12
    )
    # order of magnitude (physics-reference §6.2): d = 0.2 mm water, phi 0.6, Z 6 -> 1.3 kPa
    oracle = A.rumpf_tensile_strength(0.6, 6, 2 * math.pi * 0.072 * 0.1e-3, 0.2e-3)
    assert oracle == pytest.approx(1.3e3, rel=0.05)
