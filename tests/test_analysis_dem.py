"""wetdem.analysis on a real small sheared sample (500 spheres, periodic, dry).

Reference for the tolerances: measured on this sample (seeded), see the comments; each bound
has a margin of about 2x over the worst value seen at axial strain 0.1-0.3.
"""

import numpy as np
import pytest
from conftest import compact, random_gas

import wetdem as wd
from wetdem import analysis as A


@pytest.fixture(scope="module")
def sheared():
    # one thread: on the 2 shared cores OpenMP oversubscription made this 8x slower
    with wd.num_threads(1):
        return _shear()


def _shear():
    # 500 spheres, radii 0.8-1.2 mm, linear contacts, mu = tan 30 deg, compacted to 10 kPa,
    # then axial compression along z at 1e-5 per step with sigma_xx = sigma_yy = 10 kPa servo
    mat = wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=np.radians(30))
    pos, r, edge = random_gas(500, 0.8e-3, 1.2e-3, solid_fraction=0.35, seed=1)
    s = wd.Scene(pos, r, mat, wd.PeriodicCell(edge), local_damping=0.2)
    compact(s, 10e3, tol=1e-3)
    iso = A.scene_coordination(s)
    rate = 1e-5 / s.timestep
    s.set_strain_rate([0, 0, rate])  # sets all three axes; the servo below takes x and y back
    for k in (0, 1):  # gain [1/s]: a 5 % stress error gives the axial rate
        s.set_stress_target(k, 10e3, gain=20 * rate, max_rate=5 * rate)
    records, eps, chunk = [], 0.0, 2000
    while eps < 0.3 - 1e-9:
        before, h0 = s.interactions(), s.cell_matrix.copy()
        s.run(chunk)
        eps += rate * chunk * s.timestep
        if eps < 0.1:
            continue
        f = s.cell_matrix @ np.linalg.inv(h0)
        sig = s.stress()
        p, q = A.invariants(sig)
        records.append(
            {
                "eps": eps,
                "q/p": q / p,
                "sigma3": 0.5 * (sig[0, 0] + sig[1, 1]),
                "sff": A.scene_sff_stress(s),
                "sff_2R": A.scene_sff_stress(s, use_branch_length=False),
                "aniso": A.network_anisotropy(s),
                "dun": A.interactions_normal_displacement(
                    before, s.interactions(), -(0.5 * (f + f.T) - np.eye(3))
                )[0],
            }
        )
    return s, iso, records


def test_sff_reproduces_love_stress(sheared):
    # reference: Love stress of the scene (scene.stress()); SFF = seed 004 eq. 14.
    # Measured (this sample, 11 states at eps 0.1-0.3): |err p| <= 4.7 %, |err q| <= 3.6 % with
    # mean branch lengths; <= 6.6 % / 5.6 % with seed 004's 2 Rbar. Bounds 8 % and 12 %.
    _, _, records = sheared
    errs = np.array([[r["sff"]["err_p"], r["sff"]["err_q"]] for r in records])
    errs_2r = np.array([[r["sff_2R"]["err_p"], r["sff_2R"]["err_q"]] for r in records])
    print("SFF max |err p|, |err q| (branch, 2Rbar):", np.abs(errs).max(0), np.abs(errs_2r).max(0))
    assert np.abs(errs).max() < 0.08
    assert np.abs(errs_2r).max() < 0.12
    # the contact-part SFF of a dry sample is the total; no capillary part
    r = records[-1]["sff"]
    np.testing.assert_array_equal(r["capillary"], 0)
    np.testing.assert_allclose(r["love_contact"], r["love_total"])


def test_anisotropy_sum_predicts_q_over_p(sheared):
    # reference: seed 002, q/p ~ (2/5)(a_c + a_n + a_t + a_l); measured on this sample:
    # prediction 0.73-1.01 vs q/p 0.71-0.94, relative deviation <= 12.2 % at eps 0.1-0.3 (first
    # order in the anisotropies; §6.6 expects ~10 %); bound 20 %.
    _, _, records = sheared
    qp = np.array([r["q/p"] for r in records])
    pred = np.array([r["aniso"].q_over_p for r in records])
    print("q/p", qp.round(3), "\n(2/5)sum a", pred.round(3))
    assert np.all(qp > 0.4)  # sheared, not isotropic
    s3 = np.array([r["sigma3"] for r in records])
    print("sigma3 range", s3.min(), s3.max())
    np.testing.assert_allclose(s3, 10e3, rtol=0.15)  # lateral servo holds the confinement
    assert np.abs(pred / qp - 1).max() < 0.20
    a = records[-1]["aniso"].scalars
    assert a["a_c"] > 0 and a["a_n"] > 0  # contacts and forces aligned with the loading axis


def test_coordination_and_displacements_on_sample(sheared):
    # reference: physics-reference §6.8 windows for dense mu = 0.5 packings (Z_m ~ 4-5.5) and
    # the definitions: Z_m >= Z when rattlers are removed; floaters are a subset of rattlers.
    # Measured: isotropic Z = 3.97, Z_m = 4.44, rattlers 10.6 % (all floaters, P0 = 10.6 %);
    # sheared (eps 0.3) Z = 3.81, Z_m = 4.22, rattlers 10.2 %.
    s, iso, records = sheared
    sh = A.scene_coordination(s)
    print("iso", {k: iso[k] for k in ("z_contact", "z_mechanical", "rattler_fraction")})
    print("sheared", {k: sh[k] for k in ("z_contact", "z_mechanical", "rattler_fraction")})
    for c in (iso, sh):
        assert 3.5 < c["z_mechanical"] < 6.0
        assert c["z_mechanical"] >= c["z_contact"]
        assert c["floaters"] <= c["rattler_fraction"] + 1e-12
    assert sh["z_contact"] == pytest.approx(s.coordination_number(), rel=1e-12)
    # dUn* (seed 001 fig. 7) of contacts persisting over a 2 % axial step: finite, spread
    # around values << 1 (measured median 0.007, quartiles -0.057 / 0.096)
    dun = np.concatenate([r["dun"] for r in records])
    med = float(np.median(dun))
    print("dUn* median", med, "quartiles", np.percentile(dun, [25, 75]))
    assert dun.size > 1000 and np.all(np.isfinite(dun))
    assert abs(med) < 0.5


@pytest.mark.slow
def test_mohr_coulomb_fit_on_dem_triaxial():
    # reference: physics-reference §6.7 (p-q and K_f fits of the same triaxial-compression
    # steady states must agree) and §6.8 windows. Measured (3 confinements 10/20/40 kPa,
    # average over eps 0.2-0.4, 500 spheres): phi = 19.33 deg both ways, c = 0.51 kPa
    # (dry: a rate/size artefact), R^2 = 0.9998. ~40 s on one thread.
    p, q, s1, s3 = [], [], [], []
    with wd.num_threads(1):
        for sig3 in (10e3, 20e3, 40e3):
            mat = wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=np.radians(30))
            pos, r, edge = random_gas(500, 0.8e-3, 1.2e-3, solid_fraction=0.35, seed=1)
            s = wd.Scene(pos, r, mat, wd.PeriodicCell(edge), local_damping=0.2)
            compact(s, sig3, tol=1e-3)
            rate = 1e-5 / s.timestep
            s.set_strain_rate([0, 0, rate])
            for k in (0, 1):
                s.set_stress_target(k, sig3, gain=20 * rate, max_rate=5 * rate)
            eps, strain, stresses = 0.0, [], []
            while eps < 0.4 - 1e-9:
                s.run(1000)
                eps += rate * 1000 * s.timestep
                strain.append(eps)
                stresses.append(s.stress())
            sig, _, _ = A.steady_state(strain, np.array(stresses), window=(0.2, 0.4))
            p.append(np.trace(sig) / 3)
            q.append(sig[2, 2] - 0.5 * (sig[0, 0] + sig[1, 1]))
            s1.append(sig[2, 2])
            s3.append(0.5 * (sig[0, 0] + sig[1, 1]))
    pq, kf = A.mohr_coulomb_pq(p, q), A.mohr_coulomb_kf(s1, s3)
    print("p-q", pq.phi_deg, pq.c, pq.r2, "K_f", kf.phi_deg, kf.c, kf.r2)
    np.testing.assert_allclose(s3, [10e3, 20e3, 40e3], rtol=0.05)
    assert pq.phi_deg == pytest.approx(kf.phi_deg, abs=0.1)
    assert pq.c == pytest.approx(kf.c, abs=50.0)
    assert 15 < pq.phi_deg < 30 and pq.r2 > 0.99
    assert abs(pq.c) < 0.1 * min(p)  # dry: cohesion small against the stresses


@pytest.fixture(scope="module")
def sheared_wet():
    # 500 silt-sized spheres (40-60 um) with exact (tabulated) bridges at s R / gamma = 20,
    # compacted to 10 kPa, then axial compression at 1e-5 per step, sigma3 held by the servo
    with wd.num_threads(1):
        mat = wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=np.radians(30))
        pos, r, edge = random_gas(500, 40e-6, 60e-6, solid_fraction=0.35, seed=1)
        s = wd.Scene(pos, r, mat, wd.PeriodicCell(edge), local_damping=0.2)
        compact(s, 10e3, tol=1e-3)
        s.wet(wd.Water("young_laplace_table", suction=20 * 0.0728 / 50e-6))
        compact(s, 10e3, tol=1e-3)
        rate = 1e-5 / s.timestep
        s.set_strain_rate([0, 0, rate])
        for k in (0, 1):
            s.set_stress_target(k, 10e3, gain=100 * rate, max_rate=10 * rate)
        records, eps = [], 0.0
        while eps < 0.3 - 1e-9:
            s.run(2000)
            eps += rate * 2000 * s.timestep
            if eps >= 0.1:
                records.append(
                    {
                        "eps": eps,
                        "sff": A.scene_sff_stress(s),
                        "psi": A.capillary_anisotropy(s.stress("capillary")),
                    }
                )
    return s, records


def test_sff_on_wet_sheared_sample(sheared_wet):
    # reference: the Love stress split of the scene; SFF = seed 004 eq. 14 with its capillary
    # term. Measured (11 states at eps 0.1-0.3): |err p| <= 5.0 %, |err q| <= 4.3 %; bound 8 %.
    s, records = sheared_wet
    errs = np.array([[r["sff"]["err_p"], r["sff"]["err_q"]] for r in records])
    assert np.abs(errs).max() < 0.08
    last = records[-1]["sff"]
    p_cap_love = np.trace(last["love_capillary"]) / 3
    p_cap_sff = np.trace(last["capillary"]) / 3
    assert p_cap_love < -0.1 * 10e3  # the bridges matter here: |p_cap| > 1 kPa
    assert p_cap_sff == pytest.approx(p_cap_love, rel=0.10)


def test_capillary_stress_turns_anisotropic_under_shear(sheared_wet):
    # reference: seeds 000/001 (the capillary stress is a tensor, anisotropic under deviatoric
    # loading). Measured Psi: 0.17 at eps 0.1 rising to 0.27 at eps 0.3.
    _, records = sheared_wet
    psi = np.array([r["psi"] for r in records])
    assert psi[-1] > 0.1
    assert psi[-1] > psi[0]
