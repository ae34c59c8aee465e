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


@pytest.mark.parametrize("affine", [True, False])
def test_liggghts_script_strain_and_damping(affine):
    # reference: LAMMPS/LIGGGHTS fix deform erate R: the box's z length changes at rate R Lz,
    # so the affine velocity field is vz = R z (0 at z = 0, R Lz at the top face); remap v
    # offsets the ghosts' velocities by the box's, remap x moves positions only.
    # wetdem's Hertz-Mindlin dashpot is normal only: LIGGGHTS' tangential one must be off.
    rate, lz = 0.37, 0.031
    cfg = {
        "data": "d",
        "young": 5e7,
        "poisson": 0.25,
        "friction_deg": 30.0,
        "restitution": 0.5,
        "timestep": 1e-6,
        "strain_rate": rate,
        "skin": 1e-4,
        "warmup": 2,
        "steps": 3,
        "affine_velocity": affine,
        "box_z": lz,
    }
    lines = L.script(cfg).splitlines()
    pair = [ln for ln in lines if ln.startswith("pair_style")]
    assert len(pair) == 1 and pair[0].endswith("tangential_damping off")
    deform = [ln.split() for ln in lines if ln.startswith("fix strain")]
    assert len(deform) == 1
    assert deform[0][3:7] == ["deform", "1", "z", "erate"]
    assert float(deform[0][7]) == -rate
    assert deform[0][8:] == ["remap", "v" if affine else "x"]
    ramp = [ln.split() for ln in lines if ln.startswith("velocity")]
    if affine:
        assert len(ramp) == 1
        _, _, _, comp, v_lo, v_hi, coord, z_lo, z_hi, *rest = ramp[0]
        assert (comp, coord) == ("vz", "z")
        assert float(v_lo) == 0.0 and float(z_lo) == 0.0 and float(z_hi) == lz
        assert float(v_hi) == pytest.approx(-rate * lz, rel=1e-15)
        assert rest == ["sum", "yes", "units", "box"]
        # the velocity field is set before the first run
        assert lines.index(" ".join(ramp[0])) < lines.index("run 2")
    else:
        assert ramp == []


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


# ------------------------------------------- sheared periodic cell: the affine shear of contacts
# Four spheres, two pairs with the same branch d = (1.8, 0, 0.86) mm, one inside a 20 mm
# periodic cell and one across its z face, under L = diag(0, 0, -1/s) for 10 steps of 1 us
# (checks.SHEAR_*). A contact's relative velocity includes the affine part L d (wetdem adds it in
# the contact batch; its particle velocities are peculiar), which loads the tangential spring
# by -kt dt (L d)_t per step. Density 1e6 (wetdem's largest): the spheres' own motion lowers
# the force by 7e-4 of that, in every code alike (each integrates it). The forces compared are
# those on b from a for each pair (a, b) of checks.SHEAR_PAIRS, in wetdem from
# Scene.interactions() (force on j from i), in YADE its shearForce (on id2), in LIGGGHTS the
# per-atom force on b minus its normal part.
@pytest.fixture(scope="module")
def yade_sheared():
    import checks

    return checks.sheared_vs_yade()


@pytest.fixture(scope="module")
def liggghts_sheared():
    import checks

    return checks.sheared_vs_liggghts()


def _rel(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


@pytest.mark.slow
@needs_yade
def test_sheared_linear_matches_yade_cundall_strack(yade_sheared):
    # reference: YADE 2023.02 FrictMat + Law2_ScGeom_FrictPhys_CundallStrack, whose shear
    # increment (ScGeom::getIncidentVel) is (v2 - v1) + shiftVel, shiftVel = velGrad h cellDist:
    # L d on both pairs. YADE's kn = 2 Y R1 R2/(R1+R2), ks = poisson kn = wetdem's linear law.
    # Tolerance 1e-5: YADE's bodies carry the affine velocity of the previous step (leapfrog:
    # vel(k-1/2) = L x(k-1), where wetdem's contacts take L d(k)), 8e-7 here (= rate dt nx^2);
    # measured 6.6e-7 on both pairs. The first-step kick (YADE's v = 0 is v(-1/2), wetdem's
    # v(0)) only moves the spheres along the normal, which loads no tangential spring.
    c = yade_sheared
    for law in ("frict", "viscel"):
        for pair in ("face", "inside"):
            assert c[law][pair]["ks"] == pytest.approx(c["ks_wetdem"], rel=1e-12)
            assert c[law][pair]["kn"] == pytest.approx(c["kn_wetdem"], rel=1e-12)
    w = {p: c["wetdem"][p]["tangential_force"] for p in ("face", "inside")}
    assert _rel(w["face"], w["inside"]) < 1e-12  # wetdem: the same contact on both sides
    for pair in ("face", "inside"):
        # still spheres would carry -ks N dt (L d)_t; their motion lowers it by 7e-4
        assert _rel(w[pair], c["affine_estimate"]) < 2e-3
        assert _rel(c["frict"][pair]["shear_force"], w[pair]) < 1e-5
        # YADE's default Ig2_Sphere_Sphere_ScGeom(avoidGranularRatcheting=True) scales the
        # translational relative velocity by (R1+R2)/(R1+R2-overlap) (McNamara): 2.6e-3 here
        # (the benchmark's yade_run.py keeps it). Measured within 6e-7 of that factor (the
        # spin part is not scaled, and the factor moves with the overlap).
        d = c["frict_default"][pair]
        assert d["ratcheting_factor"] - 1 > 2e-3
        assert _rel(d["shear_force"], d["ratcheting_factor"] * np.asarray(w[pair])) < 1e-5


@pytest.mark.slow
@needs_yade
def test_sheared_yade_viscel_has_the_shift_velocity_sign_bug(yade_sheared):
    # reference: YADE 2023.02 pkg/dem/ViscoelasticPM.cpp computeForceTorqueViscEl:
    # relativeVelocity = (v1 + w1 x c1) - (v2 + w2 x c2) + shiftVel, a v1 - v2 that needs
    # -shiftVel. Across the face (cellDist s = (0, 0, 1)) its shear velocity is L (d - 2 h s)
    # instead of L d: the spring loads (d_z - 2 Lz)/d_z = -45.51 times the inside one
    # (checks: viscel_face_factor, constant under the affine field). Inside the cell
    # ViscEl = Cundall-Strack (no ratcheting factor): tolerance 1e-5 as in the test above.
    # The face ratio: measured within 1e-6 (the pairs' own motion is the same linear response
    # to their own force). If a fixed YADE fails this test, the wet-willett comparison of
    # benchmarks/PEERS.md (ViscElCap, the same function) changes: its contacts across the cell
    # faces carry this 45x shear (capped by friction) there.
    c = yade_sheared
    w = c["wetdem"]
    assert c["viscel_face_factor"] == pytest.approx(-(2 * 20e-3 / 0.86e-3 - 1), rel=1e-9)
    for law in ("viscel", "viscelcap"):
        face, inside = c[law]["face"]["shear_force"], c[law]["inside"]["shear_force"]
        assert c[law]["face"]["cell_dist"] == [0.0, 0.0, 1.0]
        assert _rel(inside, w["inside"]["tangential_force"]) < 1e-5
        assert _rel(face, c["viscel_face_factor"] * np.asarray(inside)) < 1e-5
        assert _rel(face, w["face"]["tangential_force"]) > 40


@pytest.mark.slow
@needs_liggghts
def test_sheared_liggghts_remap_x_misses_the_affine_shear(liggghts_sheared):
    # reference: LIGGGHTS-PUBLIC 3.8.0 fix deform ... remap x (fix_deform.cpp remaps positions
    # only; velocities stay peculiar) + pair gran (pair_gran_base.h: v_i - v_j, no L d, no
    # h_rate offset of the ghosts): no contact sees the affine shear. Its tangential force is
    # 4e-8 of wetdem's (what the spheres' own motion gives: normal accelerations along normals
    # the remap has turned); bound 1e-6. Hertz with restitution 1 (no dashpots) in LIGGGHTS,
    # no dashpot in wetdem. The normal split uses the geometry the forces saw (the box of the
    # step before, the remap undone): LIGGGHTS' normal force is then Hertz's at that overlap
    # to round-off (bound 1e-9), which checks the split.
    c = liggghts_sheared
    for pair in ("face", "inside"):
        q, w = c["remap_x"][pair], c["wetdem"][pair]
        assert np.linalg.norm(w["tangential_force"]) > 1e-5  # wetdem's: 1.8e-5 N
        assert np.linalg.norm(q["tangential_force"]) < 1e-6 * np.linalg.norm(w["tangential_force"])
        assert q["normal_force"] == pytest.approx(q["hertz_force"], rel=1e-9)


@pytest.mark.slow
@needs_liggghts
def test_sheared_liggghts_remap_v_matches_wetdem(liggghts_sheared):
    # reference: LIGGGHTS-PUBLIC 3.8.0 with velocity ramp vz = -rate z + fix deform ... remap v
    # (atoms carry the affine field; ghosts across the z faces get the h_rate offset): the
    # contacts see L d on both pairs, as wetdem's. What differs, and is accounted for:
    # - LIGGGHTS' spring is a total displacement, Ft = -kt(now) sum(v_t dt); wetdem's is
    #   incremental, sum(-kt(step) v_t dt); the overlap grows by 7e-4 over the run, so LIGGGHTS'
    #   inside force is 1.6e-4 above wetdem's (raw bound 3e-4).
    # - fix deform moves the box at the end of a step: the forces see the box of the step
    #   before, while remap-v atoms have moved on. Across the face the image shift is stale by
    #   rate Lz dt (20 nm): the overlap is short by n_z rate Lz dt (8.6 nm, 0.17 %), its kt by
    #   0.08 %, so LIGGGHTS' face force is 7e-4 below wetdem's (raw bound 1.5e-3).
    # ``predicted`` = LIGGGHTS' spring on wetdem's trajectory (kt at LIGGGHTS' overlap times
    # the sum of wetdem's increments over their kt): measured 5e-6 inside, 9e-6 at the face
    # (vector); bound 3e-5: LIGGGHTS' ramp velocities and h_rate are those of t = 0 (its
    # relative affine velocity stays rate d_z(0), wetdem's follows d_z(t): up to rate N dt =
    # 1e-5), and at the face the stale normal turns the tangent plane by 9e-6 rad.
    # Restitution 1 (beta = 0): with e = 0.5 LIGGGHTS' hertz adds a tangential dashpot
    # gammat v_t (tangential_damping on by default; wetdem has none), which at the start of a
    # shear is as large as the spring: the "about twice the estimate" of a 2650 kg/m^3 run.
    # (liggghts_run.script now switches it off unless cfg["tangential_damping"] is set.)
    c = liggghts_sheared
    w = c["wetdem"]
    lig = c["remap_v"]
    for pair in ("face", "inside"):
        q = lig[pair]
        assert q["normal_force"] == pytest.approx(q["hertz_force"], rel=1e-9)
        assert _rel(q["tangential_force"], q["predicted"]) < 3e-5
    assert lig["inside"]["normal_force"] == pytest.approx(w["inside"]["normal_force"], rel=1e-6)
    stale = lig["inside"]["overlap"] - lig["face"]["overlap"]
    # (measured 7e-5 from it: the geometry's second order)
    assert stale == pytest.approx(lig["face"]["normal_z"] * 1.0 * 20e-3 * 1e-6, rel=1e-3)
    assert _rel(lig["inside"]["tangential_force"], w["inside"]["tangential_force"]) < 3e-4
    assert _rel(lig["face"]["tangential_force"], w["face"]["tangential_force"]) < 1.5e-3
