"""Neighbour search against brute force over all pairs (periodic images and walls included)."""

import numpy as np
import pytest
from conftest import random_gas

import wetdem as wd

MAT = wd.Material.linear(young=50e6, friction_angle=0.5)


def brute_pairs(pos, radii, cut_extra, h=None):
    """All pairs (i < j) with centre distance < Ri + Rj + cut_extra (minimum image)."""
    n = len(radii)
    d = pos[None, :, :] - pos[:, None, :]
    if h is not None:
        s = np.linalg.solve(h, d.reshape(-1, 3).T).T
        s -= np.round(s)
        d = (h @ s.T).T.reshape(n, n, 3)
    dist = np.linalg.norm(d, axis=2)
    lim = radii[:, None] + radii[None, :] + cut_extra
    i, j = np.nonzero(np.triu(dist < lim, 1))
    return {(int(a), int(b)) for a, b in zip(i, j)}, dist


def listed(scene):
    inter = scene.interactions()
    return {(min(a, b), max(a, b)) for a, b in zip(inter["i"].tolist(), inter["j"].tolist())}


def polydisperse(n, ratio, rng):
    # log-uniform radii over dmax/dmin = ratio (ratio 19 is size span S = 0.9)
    return 1e-4 * np.exp(rng.uniform(0, np.log(ratio), n))


CELLS = {
    "cube": lambda e: np.eye(3) * e,
    "box": lambda e: np.diag([e, 1.3 * e, 0.8 * e]),
    "sheared": lambda e: np.array([[e, 0.3 * e, 0.1 * e], [0, e, -0.2 * e], [0, 0, e]]),
}


@pytest.mark.parametrize("cell", sorted(CELLS))
@pytest.mark.parametrize("ratio", [1.0, 3.0, 19.0])
@pytest.mark.parametrize("extra", [0.0, 1e-4])
def test_periodic_pairs_match_brute_force(cell, ratio, extra):
    # reference: O(N^2) minimum-image distances
    rng = np.random.default_rng(int(ratio * 10) + int(extra * 1e5))
    n = 600
    radii = polydisperse(n, ratio, rng)
    edge = 12 * radii.max() + 4 * extra
    h = CELLS[cell](edge)
    pos = (h @ rng.uniform(0, 1, (n, 3)).T).T
    s = wd.Scene(
        pos, radii, MAT, wd.PeriodicCell(h), interaction_range=extra, check_stability=False
    )
    skin = s._core.skin
    must, dist = brute_pairs(pos, radii, extra, h)
    may, _ = brute_pairs(pos, radii, extra + skin, h)
    got = listed(s)
    assert must <= got, f"missing pairs: {sorted(must - got)[:5]}"
    assert got <= may, f"pairs beyond the cut-off: {sorted(got - may)[:5]}"
    # each pair appears once
    assert len(got) == s._core.n_pairs
    # each pair's image is the nearest one: its branch x_j + h image - x_i is as long as the
    # brute force's minimum-image distance (pairs across a face, some in several axes, included)
    inter = s.interactions()
    i, j, image = inter["i"], inter["j"], inter["image"]
    x = s.positions
    branch = x[j] + image @ h.T - x[i]
    np.testing.assert_allclose(np.linalg.norm(branch, axis=1), dist[i, j], rtol=1e-12)
    assert np.count_nonzero(np.any(image != 0, axis=1)) > 0.03 * len(i)


@pytest.mark.parametrize("ratio", [1.0, 19.0])
def test_wall_box_pairs_and_wall_forces(ratio):
    # reference: brute-force pairs, and wall forces summed by hand with the linear law
    rng = np.random.default_rng(7)
    n = 500
    radii = polydisperse(n, ratio, rng)
    lo, hi = np.zeros(3), np.array([1.0, 1.2, 0.9]) * 12 * radii.max()
    pos = rng.uniform(lo, hi, (n, 3))
    s = wd.Scene(pos, radii, MAT, wd.WallBox(lo, hi), check_stability=False)
    must, _ = brute_pairs(pos, radii, 0.0)
    may, _ = brute_pairs(pos, radii, s._core.skin)
    got = listed(s)
    assert must <= got <= may
    s.run(1)  # first force evaluation and a tiny step
    x = s.positions
    expected = np.zeros(6)
    for k in range(3):
        lo_k, hi_k = s.walls[0][k], s.walls[1][k]
        ov_lo = np.clip(radii - (x[:, k] - lo_k), 0, None)
        ov_hi = np.clip(radii - (hi_k - x[:, k]), 0, None)
        expected[2 * k] = np.sum(2 * MAT.young * radii * ov_lo)  # kn = 2 Y R for a wall
        expected[2 * k + 1] = np.sum(2 * MAT.young * radii * ov_hi)
    np.testing.assert_allclose(s.wall_forces, expected, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("periodic", [True, False])
def test_verlet_list_stays_complete_while_moving(periodic):
    # reference: brute-force pairs at the current positions after many steps of motion (and a
    # deforming cell): the skin criterion must rebuild before any pair is missed
    pos, radii, edge = random_gas(
        400, 0.5e-3, 1.5e-3, solid_fraction=0.25, seed=3, periodic=periodic
    )
    rng = np.random.default_rng(3)
    dom = wd.PeriodicCell(edge) if periodic else wd.WallBox([0, 0, 0], [edge] * 3)
    s = wd.Scene(pos, radii, MAT, dom, velocities=rng.normal(0, 0.3, (400, 3)))
    if periodic:
        s.set_velocity_gradient([[0, 5.0, 0], [0, -3.0, 0], [0, 0, 2.0]])
    for _ in range(8):
        s.run(700)
        x = s.positions
        must, _ = brute_pairs(x, radii, 0.0, s.cell_matrix if periodic else None)
        assert must <= listed(s)
    assert s._core.rebuilds > 3


def test_wide_size_span_search_stays_local():
    # S = 0.9 (dmax/dmin = 19, seed 002): candidate checks per particle stay within a small
    # multiple of the monodisperse case instead of growing towards all pairs (N/2 per particle)
    rng = np.random.default_rng(11)
    n = 6000
    checks = {}
    for ratio in (1.0, 19.0):
        radii = polydisperse(n, ratio, rng)
        vol = np.sum(4 / 3 * np.pi * radii**3) / 0.5
        edge = vol ** (1 / 3)
        pos = rng.uniform(0, edge, (n, 3))
        s = wd.Scene(pos, radii, MAT, wd.PeriodicCell(edge), check_stability=False)
        st = s._core.neighbour_stats
        checks[ratio] = st["candidates_checked"] / n
    assert checks[19.0] < 0.02 * n  # far from all pairs (0.5 n)
    assert checks[19.0] < 3 * checks[1.0]  # measured: 18.9 vs 18.9 checks per particle
