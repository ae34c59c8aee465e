"""Sphere gases and servo-compacted packings (seed 004's friction-controlled density)."""

import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

import wetdem as wd
from wetdem import packing, psd

MAT = wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=np.radians(30))
PSD = psd.from_size_span(0.2, d_mean=2e-3)
FRICTIONS = (0.0, 0.1, 0.5)  # compaction friction angles [rad]


def overlaps(x, r, edge=None):
    """Pairs closer than the sum of their radii (k-d tree, minimum image if periodic)."""
    t = cKDTree(x, boxsize=edge)
    m = t.sparse_distance_matrix(t, 2 * r.max(), output_type="ndarray")
    i, j = m["i"], m["j"]
    return int(np.count_nonzero((i < j) & (m["v"] < r[i] + r[j])))


# ---------------------------------------------------------------------- gas
@pytest.mark.parametrize("domain", ["periodic", "box"])
@pytest.mark.parametrize("span", [0.0, 0.9])
def test_gas_no_overlap_inside_requested_fraction(domain, span):
    # reference: brute-force geometry (k-d tree over all pairs within 2 r_max), the domain
    # bounds and the requested solid fraction sum(4/3 pi r^3) / L^3
    dist = psd.from_size_span(span, d_mean=1e-3)
    x, r, dom = packing.gas(3000, dist, domain=domain, solid_fraction=0.3, seed=2)
    assert x.shape == (3000, 3) and r.shape == (3000,)
    if domain == "periodic":
        edge = dom.matrix[0, 0]
        assert isinstance(dom, wd.PeriodicCell)
        assert np.all((x >= 0) & (x < edge))
        assert overlaps(x, r, edge) == 0
        # the periodic images matter: without the minimum image this check would be weaker
    else:
        edge = dom.upper[0]
        assert isinstance(dom, wd.WallBox)
        assert np.all(x - r[:, None] >= dom.lower) and np.all(x + r[:, None] <= dom.upper)
        assert overlaps(x, r) == 0
    assert np.sum(4 / 3 * np.pi * r**3) / edge**3 == pytest.approx(0.3, rel=1e-12)
    assert (r.max() - r.min()) / (r.max() + r.min()) == pytest.approx(span, abs=0.02)
    # a scene accepts it
    wd.Scene(x, r, MAT, dom)


def test_overlap_check_catches_overlaps():
    # reference: the checker above must see a planted overlap across the periodic boundary
    x = np.array([[0.1e-3, 5e-3, 5e-3], [9.95e-3, 5e-3, 5e-3]])
    r = np.array([0.5e-3, 0.5e-3])
    assert overlaps(x, r, 10e-3) == 1
    assert overlaps(x, r) == 0


def test_gas_seeded_and_large():
    # reference: same seed -> same bits; 20 000 spheres complete (timing: benchmarks)
    dist = psd.from_size_span(0.5, d_mean=1e-3)
    a = packing.gas(500, dist, seed=9)
    b = packing.gas(500, dist, seed=9)
    c = packing.gas(500, dist, seed=10)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    assert not np.array_equal(a[0], c[0])
    x, r, dom = packing.gas(20000, dist, seed=1)
    assert len(r) == 20000
    assert overlaps(x, r, dom.matrix[0, 0]) == 0


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"n": 0}, "n must be a whole number"),
        ({"domain": "sphere"}, "domain must be"),
        ({"solid_fraction": 0.5}, "solid_fraction must be in"),
        ({"solid_fraction": 0.0}, "solid_fraction must be in"),
        ({"n": 2.5}, "n must be a whole number"),
    ],
)
def test_gas_bad_inputs(kwargs, match):
    args = {"n": 100, "psd": PSD} | kwargs
    with pytest.raises(ValueError, match=match):
        packing.gas(args.pop("n"), args.pop("psd"), **args)


# ---------------------------------------------------------------------- packings
@pytest.fixture(scope="module")
def periodic_packings():
    with wd.num_threads(1):
        return {
            cf: packing.periodic(300, PSD, MAT, stress=10e3, compaction_friction=cf, seed=3)
            for cf in FRICTIONS
        }


@pytest.fixture(scope="module")
def box_packings():
    with wd.num_threads(1):
        return {
            cf: packing.box(300, PSD, MAT, stress=10e3, compaction_friction=cf, seed=3)
            for cf in FRICTIONS
        }


@pytest.mark.parametrize("kind", ["periodic", "box"])
def test_servo_reaches_isotropic_target(kind, periodic_packings, box_packings):
    # reference: the imposed 10 kPa on each axis (Love stress in the cell, wall stress in the
    # box), within 1 %, at the unbalanced force ratio asked for, with the material's friction
    for scene, rep in (periodic_packings if kind == "periodic" else box_packings).values():
        measured = np.diag(scene.stress()) if kind == "periodic" else scene.wall_stress()
        np.testing.assert_allclose(measured, 10e3, rtol=0.01)
        np.testing.assert_array_equal(rep.stress, measured)
        assert scene.unbalanced_force_ratio() < 1e-3
        assert scene.material.friction_angle == MAT.friction_angle
        assert scene.periodic == (kind == "periodic")


@pytest.mark.parametrize("kind", ["periodic", "box"])
def test_lower_compaction_friction_denser(kind, periodic_packings, box_packings):
    # reference: seed 004 (friction 0 during radius expansion -> dense; 0.1, 0.9 -> looser)
    reps = [r for _, r in (periodic_packings if kind == "periodic" else box_packings).values()]
    por = [r.porosity for r in reps]
    assert por[0] < por[1] < por[2], por
    z = [r.coordination for r in reps]
    assert z[0] > z[2]  # denser, more contacts


def test_report_consistent(periodic_packings):
    # reference: definitions e = n / (1 - n), Z = 2C/N, Z_m from wetdem.analysis
    for scene, rep in periodic_packings.values():
        assert rep.porosity == scene.porosity()
        assert rep.void_ratio == pytest.approx(rep.porosity / (1 - rep.porosity))
        assert rep.coordination == scene.coordination_number()
        zm = wd.analysis.scene_coordination(scene)["z_mechanical"]
        assert rep.mechanical_coordination == zm
        assert rep.steps == scene.step and rep.steps >= rep.steps_compaction > 0
        assert rep.seconds > 0


@pytest.mark.parametrize("kind", ["periodic", "box"])
def test_same_seed_same_bits(kind, periodic_packings, box_packings):
    # reference: the fixture's packing with the same seed and settings
    scene0, rep0 = (periodic_packings if kind == "periodic" else box_packings)[0.1]
    build = packing.periodic if kind == "periodic" else packing.box
    with wd.num_threads(1):
        scene, rep = build(300, PSD, MAT, stress=10e3, compaction_friction=0.1, seed=3)
    np.testing.assert_array_equal(scene.positions, scene0.positions)
    assert rep.steps == rep0.steps and rep.porosity == rep0.porosity


def test_compaction_bad_inputs():
    with pytest.raises(ValueError, match="stress must be > 0"):
        packing.periodic(50, PSD, MAT, stress=-1.0)
    with pytest.raises(ValueError, match="compaction_friction must be in"):
        packing.periodic(50, PSD, MAT, stress=1e3, compaction_friction=math.pi)
    with pytest.raises(TypeError, match="material must be"):
        packing.box(50, PSD, "glass", stress=1e3)
    with pytest.raises(TypeError, match="water must be"):
        packing.box(50, PSD, MAT, stress=1e3, water="wet")
    with pytest.raises(ValueError, match="max_steps"):
        packing.periodic(50, PSD, MAT, stress=1e3, max_steps=0)


def test_not_converged_raises_with_state():
    # reference: a budget far too small for compaction from a gas must be reported
    with wd.num_threads(1), pytest.raises(packing.ConvergenceError) as err:
        packing.periodic(100, PSD, MAT, stress=10e3, seed=1, max_steps=200, chunk=100)
    assert err.value.report.steps == 200
    assert err.value.scene.step == 200


def test_low_stress_converges():
    # reference: the imposed 1 kPa within 1 %; with the 10 kPa servo rates unscaled by the
    # stiffness number this run stayed at 2.5-3 kPa after 200 000 steps (measured)
    with wd.num_threads(1):
        scene, rep = packing.periodic(300, PSD, MAT, stress=1e3, seed=3, max_steps=100_000)
    np.testing.assert_allclose(np.diag(scene.stress()), 1e3, rtol=0.01)
    assert rep.unbalanced_force_ratio < 1e-3


@pytest.mark.parametrize("domain", ["periodic", "box"])
def test_gas_is_in_spatial_order(domain):
    # Reference: a random order, in which a contact's two indices are |i - j| ~ n / 3 apart on
    # average; in Z-order neighbours in space are mostly near in memory.
    from scipy.spatial import cKDTree

    x, r, dom = wd.packing.gas(2000, wd.psd.monodisperse(1e-3), domain=domain, seed=4)
    perm = wd.packing.spatial_order(x, dom)
    np.testing.assert_array_equal(perm, np.arange(len(x)))  # already in order
    box = float(dom.volume ** (1 / 3)) if domain == "periodic" else None
    pairs = cKDTree(x, boxsize=box).query_pairs(2.5e-3, output_type="ndarray")
    assert len(pairs) > 2000
    gap = np.abs(pairs[:, 0] - pairs[:, 1])
    assert np.median(gap) < 0.05 * len(x)  # random order: ~ n / 3
    shuffled = np.random.default_rng(0).permutation(len(x))
    back = wd.packing.spatial_order(x[shuffled], dom)
    np.testing.assert_array_equal(np.sort(back), np.arange(len(x)))  # a permutation
    np.testing.assert_array_equal(x[shuffled][back], x)  # same order whatever the input order


def test_spatial_order_rejects_bad_input():
    with pytest.raises(TypeError, match="domain"):
        wd.packing.spatial_order(np.zeros((3, 3)), "cube")
    with pytest.raises(ValueError, match="positions"):
        wd.packing.spatial_order(np.full((3, 3), np.nan), wd.PeriodicCell(1.0))


def test_size_factor_is_one_up_to_the_measured_spans():
    # reference: the servo rates were measured on dmax/dmin <= 3 (uniform by mass: d_m / d_min
    # = 1.99); there the factor must leave them unchanged, and lower them beyond
    rng = np.random.default_rng(0)

    class Fake:
        def __init__(self, d):
            self.radii = 0.5 * d

    for dist in (psd.monodisperse(1e-3), psd.uniform_by_mass(1e-3, 3e-3), PSD):
        assert packing._size_factor(Fake(dist.sample(5000, rng))) == 1.0
    f = packing._size_factor(Fake(psd.from_size_span(0.9, d_mean=1e-3).sample(5000, rng)))
    assert 0.15 < f < 0.3  # 2 / 9.7


@pytest.mark.parametrize(("n", "span"), [(1000, 0.7)])
def test_wide_size_span_compacts(n, span):
    # reference: the target stress and tolerances themselves. Before the size factor, this
    # packing ended 12 % above the target with unbalanced force ratio 0.09 after 300 000 steps
    # (the step follows the smallest spheres, the response the heaviest); now ~50 000 steps.
    scene, rep = packing.periodic(
        n, psd.from_size_span(span, d_mean=1e-3), MAT, stress=10e3, compaction_friction=0.0,
        seed=1, tolerance=1e-2, max_steps=150_000,
    )  # fmt: skip
    np.testing.assert_allclose(rep.stress, 10e3, rtol=0.01)
    assert rep.unbalanced_force_ratio < 1e-2
    assert rep.steps < 150_000


@pytest.mark.slow
def test_size_span_09_compacts_at_10k():
    # reference: as above, the issue-7 scene (S = 0.9, dmax/dmin = 19, 10 000 spheres): 121 000
    # steps, 144 s on one core; the uncorrected servo stalled at 13 kPa on 2000 spheres
    scene, rep = packing.periodic(
        10_000, psd.from_size_span(0.9, d_mean=1e-3), MAT, stress=10e3,
        compaction_friction=0.0, seed=1, tolerance=1e-2, max_steps=400_000,
    )  # fmt: skip
    np.testing.assert_allclose(rep.stress, 10e3, rtol=0.01)
    assert rep.unbalanced_force_ratio < 1e-2
