"""The Mohr-Coulomb envelope study (wetdem.studies) run as a sweep."""

from __future__ import annotations

import math

import numpy as np
import pytest

import wetdem as wd
from wetdem import studies

SMALL = {"n": 150, "axial_strain": 0.04}  # tiny: the fit machinery, not the physics


@pytest.fixture(scope="module")
def envelope(tmp_path_factory):
    cache = tmp_path_factory.mktemp("mc")
    s = 20 * 0.0728 / 50e-6  # s R / gamma = 20
    env, runs = studies.mohr_coulomb_envelope(
        [0.0, s], [5e3, 15e3], cache_dir=cache, progress=False, **SMALL
    )
    return env, runs, cache, s


def test_envelope_from_runs(envelope):
    # reference: the K_f fit of the runs' own peak stresses (wetdem.analysis.mohr_coulomb_kf,
    # itself tested on synthetic exact data) - the study must report exactly that fit
    env, runs, _, s = envelope
    assert (runs["status"] == "ok").all() and len(runs) == 4
    for suc in (0.0, s):
        sel = runs[runs["suction"] == suc]
        kf = wd.analysis.mohr_coulomb_kf(sel["sigma1_peak"], sel["sigma3_peak"])
        row = env[env["suction"] == suc].iloc[0]
        assert row["phi_kf"] == pytest.approx(kf.phi_deg, rel=1e-12)
        assert row["c_kf"] == pytest.approx(kf.c, rel=1e-12, abs=1e-9)
    dry, wet = env.iloc[0], env.iloc[1]
    # physics (seeds 000, 004): bridges add cohesion; the wet samples hold liquid
    assert wet["c_kf"] > dry["c_kf"]
    assert wet["sr"] > 0 and dry["sr"] == 0
    assert math.isnan(dry["chi"]) and wet["chi"] > 0
    assert wet["chi"] == pytest.approx(wet["c_kf"] / (s * math.tan(math.radians(dry["phi_kf"]))))


def test_rerun_reads_cache(envelope):
    # reference: the first run's table - a rerun computes nothing and returns the same numbers
    env, runs, cache, s = envelope
    env2, runs2 = studies.mohr_coulomb_envelope(
        [0.0, s], [5e3, 15e3], cache_dir=cache, progress=False, **SMALL
    )
    assert runs2["cached"].all()
    assert np.array_equal(env2["c_kf"].to_numpy(), env["c_kf"].to_numpy(), equal_nan=True)


def test_envelope_bad_inputs(tmp_path):
    with pytest.raises(ValueError, match="two confinements"):
        studies.mohr_coulomb_envelope([0.0], [1e4], cache_dir=tmp_path, progress=False)
    with pytest.raises(ValueError, match="suctions must be >= 0"):
        studies.mohr_coulomb_envelope([-1.0], [1e4, 2e4], cache_dir=tmp_path, progress=False)
