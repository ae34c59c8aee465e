"""Peer-code cross-checks (benchmarks/peers): wetdem's laws against YADE and LIGGGHTS.

The default suite checks the pieces that need no peer code (the LIGGGHTS bridge-volume mapping,
the restitution mapping, the data-file export); the comparisons with YADE and LIGGGHTS
themselves are marked slow and skip when the programs are absent (CI machines have neither).
"""

import math
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

import wetdem as wd

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks" / "peers"))

import liggghts_run as L  # noqa: E402

needs_yade = pytest.mark.skipif(shutil.which("yade") is None, reason="YADE is not installed")
needs_liggghts = pytest.mark.skipif(
    shutil.which("liggghts") is None, reason="LIGGGHTS is not installed"
)


@pytest.mark.parametrize("ri,rj", [(1e-3, 1e-3), (0.5e-3, 1.5e-3), (2e-3, 0.7e-3)])
def test_liggghts_bridge_volume_is_the_cap_sum(ri, rj):
    # reference: cohesion_model_easo_capillary_viscous.h (LIGGGHTS 3.8.0): each particle gives
    # half its film from the spherical cap that the other particle subtends,
    # 1/2 V_i (1 - cos a_i), sin a_i = R_j / (R_i + R_j); computed here from the cap angle
    c = 0.02
    ai = math.asin(rj / (ri + rj))
    aj = math.asin(ri / (ri + rj))
    vi, vj = 4 / 3 * math.pi * ri**3 * c, 4 / 3 * math.pi * rj**3 * c
    expected = 0.5 * vi * (1 - math.cos(ai)) + 0.5 * vj * (1 - math.cos(aj))
    assert float(L.bridge_volume(ri, rj, c)) == pytest.approx(expected, rel=1e-13)


@pytest.mark.parametrize("seed", [0, 1])
def test_liggghts_liquid_content_gives_the_mean_volume(seed):
    # reference: the definition of liquid_content_for (mean LIGGGHTS bridge volume = target),
    # bridge volume linear in the content
    rng = np.random.default_rng(seed)
    r = rng.uniform(0.5e-3, 1.5e-3, 50)
    i, j = rng.integers(0, 50, 200), rng.integers(0, 50, 200)
    target = 3.7e-12
    c = L.liquid_content_for(r, i, j, target)
    assert np.mean(L.bridge_volume(r[i], r[j], c)) == pytest.approx(target, rel=1e-12)


@pytest.mark.parametrize("e", [0.2, 0.5, 0.9])
def test_textbook_restitution_inverts_liggghts_beta(e):
    # reference: LIGGGHTS' hertz dashpot ratio beta = ln e / sqrt(ln^2 e + pi^2) (sign aside)
    beta = -math.log(e) / math.sqrt(math.log(e) ** 2 + math.pi**2)
    assert L.textbook_restitution(beta) == pytest.approx(e, rel=1e-12)


def test_liggghts_data_file_round_trip(tmp_path):
    # reference: LAMMPS/LIGGGHTS read_data format of atom_style granular
    # (id type diameter density x y z); every digit is kept
    rng = np.random.default_rng(3)
    x = rng.uniform(0, 0.01, (7, 3))
    r = rng.uniform(1e-4, 3e-4, 7)
    L.write_data(tmp_path / "d", x, r, np.diag([0.01, 0.011, 0.012]), 2650.0)
    lines = (tmp_path / "d").read_text().splitlines()
    rows = np.array([[float(v) for v in ln.split()] for ln in lines[lines.index("Atoms") + 2 :]])
    assert rows.shape == (7, 7)
    np.testing.assert_array_equal(rows[:, 0], np.arange(1, 8))
    np.testing.assert_array_equal(rows[:, 2], 2 * r)
    np.testing.assert_array_equal(rows[:, 4:], x)
    box = [ln.split() for ln in lines if ln.endswith("hi")]
    assert [float(b[1]) for b in box] == [0.01, 0.011, 0.012]


# ------------------------------------------------------------------ against the peer codes
@pytest.mark.slow
@needs_yade
@pytest.mark.parametrize("r1,r2,vstar", [(1e-3, 1e-3, 1e-3), (0.5e-3, 1.5e-3, 1e-2)])
def test_willett_matches_yade(r1, r2, vstar):
    # reference: YADE 2023.02 ViscElCapMat, CapillarType Willett_numeric (Willett et al. 2000)
    import checks

    rm = 0.5 * (r1 + r2)
    c = checks.willett_vs_yade(r1, r2, vstar * rm**3, young=50e6, stiffness_ratio=0.5)
    assert c["max_rel_diff"] < 1e-9
    assert c["kn_yade"] == pytest.approx(c["kn_wetdem"], rel=1e-12)
    assert c["ks_over_kn_yade"] == pytest.approx(0.5, rel=1e-12)
    # YADE applies no capillary force while the spheres overlap; wetdem evaluates it at D = 0
    assert abs(c["capillary_in_contact_yade"]) < 1e-6 * c["capillary_in_contact_wetdem"]


@pytest.mark.slow
@needs_liggghts
@pytest.mark.parametrize("r1,r2,content", [(1e-3, 1e-3, 0.01), (0.5e-3, 1.5e-3, 0.005)])
def test_soulie_matches_liggghts(r1, r2, content):
    # reference: LIGGGHTS 3.8.0 cohesion easo/capillary/viscous (Soulie et al. 2006), fluid
    # viscosity 0; in contact the Hertz force minus the measured force
    import checks

    c = checks.soulie_vs_liggghts(r1, r2, content, young=50e6, poisson=0.25)
    assert len(c["gaps"]) >= 10
    assert c["max_rel_diff"] < 1e-8
    assert c["capillary_in_contact_liggghts"] == pytest.approx(
        c["capillary_in_contact_wetdem"], rel=1e-6
    )
    assert c["rupture_distance"] == pytest.approx(c["wetdem_rupture_distance"], rel=1e-12)
    w = wd.capillary.evaluate("soulie", r1, r2, 1.01 * c["rupture_distance"], volume=c["volume"])
    assert not bool(w["exists"])


@pytest.mark.parametrize("k", [2, 3])
def test_tiled_packing_is_an_exact_periodic_copy(k):
    # reference: periodicity: k^3 images of a periodic cell are the same material state, so
    # the Love stress is unchanged and every contact appears k^3 times
    import common as C

    x, r, dom = wd.packing.gas(60, wd.psd.uniform_by_mass(1e-3, 3e-3), solid_fraction=0.3, seed=4)
    r = 1.15 * r  # overlaps, so that there are contacts
    p = C.Packing("linear", x, r, dom.matrix, 1e-7, {})
    q = C.tiled(p, k)
    assert q.n == k**3 * p.n
    out = []
    for pk in (p, q):
        s = wd.Scene(pk.positions, pk.radii, C.linear_material(), wd.PeriodicCell(pk.cell))
        s.run(0)
        out.append((s.stress(), int(np.count_nonzero(s.interactions()["in_contact"]))))
    assert out[0][1] > 0
    assert out[1][1] == k**3 * out[0][1]
    np.testing.assert_allclose(out[1][0], out[0][0], rtol=1e-10, atol=1e-10 * abs(out[0][0]).max())
