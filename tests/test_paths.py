"""Loading paths and their histories (wetdem.paths, wetdem.history)."""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest

import wetdem as wd
from wetdem import paths

MAT = wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=np.radians(30))
PSD = wd.psd.uniform_by_mass(80e-6, 120e-6)
GAMMA = 0.0728
S20 = 20 * GAMMA / 50e-6  # s R / gamma = 20 for the mean radius (seed 003's range)


@pytest.fixture(scope="module")
def dense(tmp_path_factory):
    """A 300-sphere dense periodic packing at 10 kPa, saved once (Scene.load is exact)."""
    scene, _ = wd.packing.periodic(300, PSD, MAT, stress=10e3, seed=1)
    f = tmp_path_factory.mktemp("paths") / "dense.npz"
    scene.save(f)
    return f


@pytest.fixture(scope="module")
def wet_dense(dense, tmp_path_factory):
    scene = wd.Scene.load(dense)
    scene.wet(wd.Water("young_laplace_table", suction=S20, path="wetting"))
    paths.isotropic(scene, 10e3)
    f = tmp_path_factory.mktemp("paths") / "wet.npz"
    scene.save(f)
    return f


@pytest.mark.parametrize("stress", [5e3, 20e3])
def test_isotropic_reaches_target(dense, stress):
    # reference: the servo's target itself (issue 5: within tolerance), and the record
    # definitions p = tr(sigma)/3, sigma = sigma_contact + sigma_capillary
    scene = wd.Scene.load(dense)
    r = paths.isotropic(scene, stress, stress_tol=0.01, tolerance=1e-3)
    assert r.summary["converged"]
    assert np.allclose(np.diag(scene.stress()), stress, rtol=0.01)
    assert scene.unbalanced_force_ratio() < 1e-3
    h = r.history
    assert np.allclose(h["p"], np.trace(h["stress"], axis1=1, axis2=2) / 3, rtol=1e-12)
    assert np.allclose(h["stress"], h["stress_contact"] + h["stress_capillary"], atol=1e-9)
    # volumetric strain sign: compression positive (loading to 20 kPa compresses; unloading
    # this loose Z = 3.8 packing by half makes it rearrange, so no sign is asserted there)
    if stress > 10e3:
        assert h["volumetric_strain"][-1] > 0


def test_isotropic_not_converged_raises(dense):
    scene = wd.Scene.load(dense)
    with pytest.raises(paths.ConvergenceError, match="not converged") as err:
        paths.isotropic(scene, 40e3, tolerance=1e-12, max_steps=1000, chunk=500)
    assert len(err.value.result.history) == 3  # initial + 2 chunks, kept for the user


@pytest.mark.parametrize("wet", [False, True])
def test_triaxial_holds_lateral_stress(dense, wet_dense, wet):
    # reference: issue 5 (lateral stress held within 1 % during triaxial), after the first 2 %
    # of the path (the servo's start-up transient)
    scene = wd.Scene.load(wet_dense if wet else dense)
    r = paths.triaxial(scene, 10e3, axial_strain=0.03, inertial_number=1e-3, progress=False)
    s = r.summary
    assert s["lateral_error_max"] < 0.01
    h = r.history
    eps = h["axial_strain"]
    assert eps[-1] >= 0.03 and np.all(np.diff(eps) > 0)
    # the axial strain is the cell's: 1 - h_zz / h_zz0 (engineering, compression positive)
    h0 = h.reference[2, 2]
    assert math.isclose(eps[-1], 1 - scene.cell_matrix[2, 2] / h0, rel_tol=1e-12)
    # peak strength of a dense 30-degree sample: an apparent friction angle well above zero
    # and below the grains' 30 degrees + capillary cohesion (DEM range, seed 002 fig. 2)
    assert 10 < s["friction_angle_peak"] < 40
    assert s["peak_deviator"] == pytest.approx(h["deviator"].max())
    # inertial number recorded near the one asked for (p grows with q: I(p) <= 1e-3)
    assert 0.5e-3 < s["inertial_number"] <= 1.01e-3
    if wet:
        assert np.all(h["n_bridges"] > 0)
        # capillary stress is tensile (negative mean) and the contact part carries more
        assert np.all(h["p_capillary"] < 0)
        assert s["friction_angle_peak"] > s["friction_angle_contact_peak"]


@pytest.fixture(scope="module")
def box(tmp_path_factory):
    scene, _ = wd.packing.box(300, PSD, MAT, stress=10e3, seed=1)
    f = tmp_path_factory.mktemp("paths") / "box.npz"
    scene.save(f)
    return f


@pytest.mark.parametrize("inertial, tol_mean", [(1e-3, 0.008), (1e-4, 0.004)])
def test_triaxial_in_wall_box(box, inertial, tol_mean):
    # reference: the walls' lateral stress targets; walls answer to their servo through the
    # grains, so the gain ceiling is lower than in a cell. The mean error scales with the rate
    # (packing seeds 1-4: 0.40-0.51 % at I = 1e-3, 0.11-0.27 % at I = 1e-4); the largest one
    # comes with rearrangements at any rate (0.5-2.0 % at either), so it gets a looser bound
    scene = wd.Scene.load(box)
    r = paths.triaxial(scene, 10e3, axial_strain=0.01, inertial_number=inertial, progress=False)
    h = r.history
    late = h["axial_strain"] >= h["axial_strain"][0] + 0.02 * 0.01
    assert np.mean(h["lateral_error"][late]) < tol_mean
    assert r.summary["lateral_error_max"] < 0.03
    lo, hi = scene.walls
    h0 = r.history.reference[2, 2]
    assert r.history["axial_strain"][-1] == pytest.approx(1 - (hi[2] - lo[2]) / h0, rel=1e-12)
    assert r.summary["peak_deviator"] > 0


def test_triaxial_quasi_static_criterion(dense):
    # reference: the criterion itself - with max_unbalanced set, every record after a pause
    # is below it; pausing costs extra steps
    scene = wd.Scene.load(dense)
    r = paths.triaxial(scene, 10e3, axial_strain=0.01, max_unbalanced=0.02, progress=False)
    h = r.history
    paused = h["relaxed_steps"] > 0
    assert paused.any()
    assert np.all(h["unbalanced_force_ratio"][paused] <= 0.02)


def test_checkpoint_resume_same_bits(dense, tmp_path, monkeypatch):
    # reference: an uninterrupted run of the same path (issue 5: save, load and continue gives
    # the same bits)
    a = wd.Scene.load(dense)
    full = paths.triaxial(a, 10e3, axial_strain=0.01, record_every=0.001, progress=False)

    b = wd.Scene.load(dense)
    calls = {"n": 0}
    orig = paths._Triaxial.advance

    def dying(self):
        calls["n"] += 1
        if calls["n"] == 5:
            raise KeyboardInterrupt  # the run is killed after 4 records
        return orig(self)

    monkeypatch.setattr(paths._Triaxial, "advance", dying)
    ck = tmp_path / "ck"
    with pytest.raises(KeyboardInterrupt):
        paths.triaxial(
            b, 10e3, axial_strain=0.01, record_every=0.001, progress=False,
            checkpoint=ck, checkpoint_every=2,
        )  # fmt: skip
    monkeypatch.setattr(paths._Triaxial, "advance", orig)
    assert len(wd.paths._load_checkpoint(ck)[2]) == 5  # initial + 4 records on disk
    resumed = paths.resume(ck)
    assert np.array_equal(resumed.scene.positions, a.positions)
    assert np.array_equal(resumed.scene.velocities, a.velocities)
    for k in ("stress", "strain", "n_bridges", "step", "unbalanced_force_ratio"):
        assert np.array_equal(resumed.history[k], full.history[k]), k
    assert resumed.summary["peak_deviator"] == full.summary["peak_deviator"]
    assert resumed.summary["steps"] == full.summary["steps"]


def test_suction_path_wetting_drying(wet_dense):
    # references: seed 003 (Sr rises on wetting, falls on drying; drying-path states hold
    # more bridges than wetting-path states at equal Sr, distant pairs bridged), seed 001
    scene = wd.Scene.load(wet_dense)
    s_hi, s_lo = S20, S20 / 8
    wet_s = np.geomspace(s_hi, s_lo, 4)[1:]
    dry_s = np.geomspace(s_lo, s_hi, 4)[1:]
    r = paths.suction_path(
        scene, np.r_[wet_s, dry_s], stress=10e3, min_steps=1000, tolerance=1e-3, progress=False
    )
    h = r.history
    st = h["stage"]
    wet = (st >= 0) & (st < 3)
    dry = st >= 3
    sr = h["degree_of_saturation"]
    assert np.all(np.diff(sr[np.r_[0, np.flatnonzero(wet)]]) > 0)  # wetting: Sr rises
    assert np.all(np.diff(sr[np.flatnonzero(dry)]) < 0)  # drying: Sr falls
    assert r.summary["unconverged_stages"] == 0
    assert scene.water.path == "drying"
    assert h["suction"][0] == pytest.approx(S20)  # the initial record: before the path
    assert np.allclose(h["suction"][1:], np.r_[wet_s, dry_s])
    # at the same suction the drying state holds more bridges (hysteresis of the bridge
    # network), and at equal Sr too: compare on the drying branch's Sr range
    nb = h["n_bridges"]
    i_w = np.flatnonzero(wet)
    i_d = np.flatnonzero(dry)
    same_s = np.isclose(h["suction"][i_w][:-1][::-1], h["suction"][i_d][:-1], rtol=1e-9)
    assert same_s.all()
    assert np.all(nb[i_d][:-1] > nb[i_w][:-1][::-1])
    lo, hi = max(sr[i_w].min(), sr[i_d].min()), min(sr[i_w].max(), sr[i_d].max())
    assert hi > lo
    grid = np.linspace(lo, hi, 5)
    n_w = np.interp(grid, sr[i_w], nb[i_w])
    n_d = np.interp(grid, sr[i_d][::-1], nb[i_d][::-1])
    assert np.all(n_d > n_w)


def test_suction_path_needs_suction_control(dense):
    scene = wd.Scene.load(dense)
    with pytest.raises(ValueError, match="suction-controlled"):
        paths.suction_path(scene, [100.0], stress=1e4)
    scene.wet(wd.Water("young_laplace_table", suction=S20))
    with pytest.raises(ValueError, match="suctions must be finite and >= 0"):
        paths.suction_path(scene, [100.0, -1.0], stress=1e4)


@pytest.mark.parametrize("kind", ["A", "B"])
def test_probes(wet_dense, kind):
    # references: seed 001 (type A: boundary stress increment; type B: suction increment at
    # constant boundary stress); signs from mechanics: compression under +dp, swelling when
    # the suction (the capillary pre-stress) drops
    scene = wd.Scene.load(wet_dense)
    if kind == "A":
        r = paths.probe(scene, 10e3, stress_increment=[0, 0, 500.0], min_steps=1000)
        assert r.summary["axial_strain_increment"] > 0
        assert r.extra["stress_increment"][2, 2] == pytest.approx(500.0, rel=0.05)
    else:
        r = paths.probe(scene, 10e3, suction_increment=-0.5 * S20, min_steps=1000)
        assert r.summary["volumetric_strain_increment"] < 0
        assert scene.suction == pytest.approx(0.5 * S20)
        # boundary stress held: total stress increment small against the capillary one
        d_pcap = np.trace(r.extra["stress_increment"]) / 3
        assert abs(d_pcap) < 0.01 * 10e3
    d = r.extra["strain_increment"]
    dun, rows = wd.analysis.interactions_normal_displacement(
        r.extra["interactions_before"], r.extra["interactions_after"], d
    )
    assert len(dun) > 100 and np.all(np.isfinite(dun))


def test_simple_shear(dense):
    # references: mechanics of simple shear - x and y strains stay zero, the normal stress is
    # held by the servo; the stress ratio mobilised at 5 % by this loosely packed 30-degree
    # assembly (triaxial peak ~22 degrees, sin = 0.37) lies between 0.15 and tan(30) + margin
    scene = wd.Scene.load(dense)
    r = paths.simple_shear(scene, 0.05, normal_stress=10e3, progress=False)
    h = r.history
    assert h["shear_strain"][-1] >= 0.05
    assert np.allclose(h["strain"][:, 0, 0], 0, atol=1e-12)
    assert np.allclose(h["strain"][:, 1, 1], 0, atol=1e-12)
    assert np.all(np.abs(h["normal_stress"][10:] / 10e3 - 1) < 0.02)
    assert 0.15 < r.summary["peak_stress_ratio"] < 0.7
    # Love stress of a static assembly is symmetric: sigma_xz ~ sigma_zx
    sig = scene.stress()
    assert abs(sig[0, 2] - sig[2, 0]) < 0.05 * abs(sig[0, 2])


def test_oedometric_k0(dense):
    # reference: K0 of a frictional granular assembly on first loading lies between 0 and 1
    # (Jaky 1 - sin 30 = 0.5 for phi = 30; DEM values 0.3-0.7), lateral strains exactly zero
    scene = wd.Scene.load(dense)
    r = paths.oedometric(scene, 30e3, progress=False)
    h = r.history
    assert h["axial_stress"][-1] >= 30e3
    assert np.allclose(h["strain"][:, 0, 0], 0, atol=1e-12)
    assert 0.25 < r.summary["k0"] < 0.9
    assert r.summary["volumetric_strain"] == pytest.approx(h["axial_strain"][-1], rel=1e-9)


def test_history_outputs(dense, tmp_path):
    scene = wd.Scene.load(dense)
    r = paths.isotropic(scene, 12e3)
    df = r.to_dataframe()
    assert len(df) == len(r.history)
    assert np.array_equal(df["stress_zz"].to_numpy(), r.history["stress"][:, 2, 2])
    ax = r.plot()
    assert ax.get_xlabel() == "step"
    r.history.save(tmp_path / "h.h5")
    back, units = wd.io.read_history_h5(tmp_path / "h.h5", with_units=True)
    assert np.array_equal(back["stress"], r.history["stress"])
    assert units["stress"] == "Pa"
    r.history.save(tmp_path / "h.csv")
    csv = wd.io.read_history_csv(tmp_path / "h.csv")
    assert np.array_equal(csv["p"], r.history["p"])  # shortest-repr floats: exact round trip
    with pytest.raises(ValueError, match="path"):
        r.history.save(tmp_path / "h.txt")
    with pytest.raises(KeyError, match="no such field"):
        r.history["nope"]


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda s: paths.isotropic(s, -1.0), "stress must be > 0"),
        (lambda s: paths.triaxial(s, 1e4, axial_strain=1.5), "axial_strain must be < 1"),
        (lambda s: paths.triaxial(s, 1e4, strain_rate=1.0, inertial_number=1e-3), "not both"),
        (lambda s: paths.triaxial(s, float("nan")), "confining"),
        (lambda s: paths.triaxial(s, 1e4, axis=3), "axis"),
        (lambda s: paths.probe(s, 1e4), "stress_increment"),
        (lambda s: paths.probe(s, 1e4, stress_increment=-2e4), "stay > 0"),
        (lambda s: paths.probe(s, 1e4, suction_increment=1.0), "no suction"),
        (lambda s: paths.oedometric(s, 0.0), "stress must be > 0"),
        (lambda s: paths.isotropic(s, 1e4, max_steps=0), "max_steps"),
    ],
)
def test_bad_inputs(dense, call, match):
    scene = wd.Scene.load(dense)
    with pytest.raises(ValueError, match=match):
        call(scene)


def test_resume_missing_checkpoint(tmp_path):
    with pytest.raises(FileNotFoundError, match="checkpoint"):
        paths.resume(tmp_path / "none")
    shutil.rmtree(tmp_path)


def test_suction_during_compaction_gives_looser_sample():
    # reference: seed 001 (loose samples are made by compacting under suction: the bridges'
    # cohesion holds open structures), against the same gas compacted dry
    dry, rep_dry = wd.packing.periodic(300, PSD, MAT, stress=2e3, seed=4)
    water = wd.Water("young_laplace_table", suction=S20, path="drying")
    wet, rep_wet = wd.packing.periodic(300, PSD, MAT, stress=2e3, seed=4, water=water)
    assert rep_wet.porosity > rep_dry.porosity + 0.02
    assert wet.hydraulic_state()["n_bridges"] > 0


def test_dense_wet_sample_servo_converges():
    # reference: the servo targets. A dense (frictionless-compacted, Z = 6.1) wet sample is
    # stiff (affine M = 31 MPa): with a gain past sigma / (M dt) the stress flipped +-5 %
    # around the target every step and isotropic() never converged (servo_rates' stiffness cap)
    scene, _ = wd.packing.periodic(300, PSD, MAT, stress=10e3, seed=1, compaction_friction=0.0)
    scene.wet(wd.Water("young_laplace_table", suction=S20, path="wetting"))
    r = paths.isotropic(scene, 10e3, max_steps=20_000)
    assert r.summary["converged"]
    t = paths.triaxial(scene, 10e3, axial_strain=0.01, progress=False)
    assert t.summary["lateral_error_max"] < 0.01


def test_triaxial_progress_total_is_the_step_count(dense, monkeypatch):
    # reference: the cell's axial edge after n steps, h (1 - x)^n with x = rate dt (the drift
    # h <- h + dt L h), so engineering strain e needs n = ln(1 - e) / ln(1 - x) steps, 8 % more
    # than e / x at e = 0.15; the progress bar's total (budget) must be that count, to within
    # the last record's steps
    scene = wd.Scene.load(dense)
    x = 5e-4  # strain per step (under MAX_STEP_STRAIN)
    totals = []
    budget = paths._Triaxial.budget
    monkeypatch.setattr(
        paths._Triaxial, "budget", lambda self: totals.append(budget(self)) or totals[-1]
    )
    r = paths.triaxial(
        scene, 10e3, axial_strain=0.15, strain_rate=x / scene.timestep, progress=True
    )
    n, steps = totals[0], r.summary["steps"]
    assert n == math.ceil(math.log(0.85) / math.log1p(-x))
    assert n <= steps <= n + r.params["steps_per_record"]
    assert steps > 1.05 * 0.15 / x  # the old total, e / x, fell 8 % short
