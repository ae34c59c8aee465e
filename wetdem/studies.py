r"""Ready-made studies built on :mod:`wetdem.paths`, :func:`wetdem.sweep` and
:mod:`wetdem.analysis`.

:func:`triaxial_task` is one seeded triaxial test (a pure function of its parameters: packing,
wetting, shearing), usable as a :func:`wetdem.sweep` task; :func:`mohr_coulomb_envelope`
sweeps it over suctions x confinements x seeds and fits the Mohr-Coulomb envelope (friction
angle and cohesion) at each suction, by the K_f line (seed 004) and in the p-q plane
(seed 002), with Bishop's chi back-calculated from the cohesion (seed 004).
"""

from __future__ import annotations

import math

import numpy as np

from . import _validate as _v

__all__ = ["triaxial_task", "mohr_coulomb_envelope"]

GAMMA_WATER = 0.0728  # [N/m] surface tension of water at 20 C


def triaxial_task(
    *,
    confining: float,
    suction: float = 0.0,
    n: int = 400,
    d_min: float = 80e-6,
    d_max: float = 120e-6,
    young: float = 50e6,
    stiffness_ratio: float = 0.5,
    friction_deg: float = 30.0,
    law: str = "young_laplace_table",
    axial_strain: float = 0.1,
    inertial_number: float = 1e-3,
    window: float = 0.25,
    seed: int = 0,
) -> dict:
    r"""One triaxial compression test, seeded; returns scalars and the curves.

    ``n`` spheres with diameters uniform by mass in [``d_min``, ``d_max``] [m], linear contacts
    (``young`` [Pa], ``stiffness_ratio``, ``friction_deg`` [deg]), compacted in a periodic cell
    to ``confining`` [Pa]; if ``suction`` [Pa] > 0 wetted on the wetting path with ``law`` and
    re-equilibrated; sheared at ``inertial_number`` to ``axial_strain``.

    Every parameter is checked before anything runs (ValueError / TypeError naming it):
    ``confining`` > 0 and ``suction`` >= 0 (0 = dry) finite [Pa]; ``n`` a whole number >= 1;
    ``0 < d_min <= d_max`` [m]; ``young``, ``stiffness_ratio`` as in
    :meth:`wetdem.Material.linear`; ``friction_deg`` in [0, 90); ``law`` a suction-controlled
    capillary law (used only when ``suction`` > 0); ``axial_strain`` in (0, 1);
    ``inertial_number`` > 0; ``window`` in (0, 1]; ``seed`` a whole number >= 0.

    Returns ``sigma1_peak``, ``sigma3_peak`` (principal stresses at the peak deviator [Pa]),
    ``p_peak``, ``q_peak``, ``p_residual``, ``q_residual`` (means over the last ``window``
    fraction of the strain), ``p_cap_peak`` [Pa], ``sr`` (degree of saturation after wetting),
    ``n_bridges``, ``porosity``, ``friction_angle_peak`` [deg], and the arrays
    ``axial_strain``, ``deviator``, ``p`` of the history.
    """
    from . import Material, Water, capillary, packing, paths, psd

    # everything is checked here, before the (long) packing
    confining = _v.positive("confining", _v.real("confining", confining))
    suction = _v.positive("suction", _v.real("suction", suction), allow_zero=True)
    n = _v.whole("n", n, minimum=1)
    seed = _v.whole("seed", seed, minimum=0)
    grading = psd.uniform_by_mass(d_min, d_max)
    friction_deg = _v.in_range(
        "friction_deg", _v.real("friction_deg", friction_deg), 0.0, 90.0, hi_open=True
    )
    grains = Material.linear(
        young=young, stiffness_ratio=stiffness_ratio, friction_angle=math.radians(friction_deg)
    )
    known = capillary.laws()
    if not isinstance(law, str) or law not in known:
        raise ValueError(f"law: unknown capillary law {law!r}; one of {sorted(known)}")
    if known[law]["control"] != "suction":
        raise ValueError(
            f"law: triaxial_task imposes a suction, {law!r} is not suction-controlled; one of "
            f"{sorted(k for k, x in known.items() if x['control'] == 'suction')}"
        )
    axial_strain = _v.real("axial_strain", axial_strain)
    if not 0.0 < axial_strain < 1.0:
        raise ValueError(f"axial_strain must be in (0, 1), got {axial_strain}")
    inertial_number = _v.positive("inertial_number", _v.real("inertial_number", inertial_number))
    window = _v.real("window", window)
    if not 0.0 < window <= 1.0:
        raise ValueError(f"window must be in (0, 1], got {window}")
    water = Water(law, suction=suction, path="wetting") if suction > 0 else None

    scene, rep = packing.periodic(n, grading, grains, stress=confining, seed=seed)
    sr = 0.0
    if water is not None:
        scene.wet(water)
        paths.isotropic(scene, confining)
        sr = scene.hydraulic_state()["degree_of_saturation"]
    res = paths.triaxial(
        scene,
        confining,
        axial_strain=axial_strain,
        inertial_number=inertial_number,
        progress=False,
    )
    h = res.history
    q = h["deviator"]
    k = int(np.argmax(q))
    sig = h["stress"][k]
    s1 = float(sig[2, 2])
    s3 = float(0.5 * (sig[0, 0] + sig[1, 1]))
    eps = h["axial_strain"]
    late = eps >= eps[-1] - window * (eps[-1] - eps[0])
    return {
        "sigma1_peak": s1,
        "sigma3_peak": s3,
        "p_peak": float(h["p"][k]),
        "q_peak": float(q[k]),
        "p_residual": float(np.mean(h["p"][late])),
        "q_residual": float(np.mean(q[late])),
        "p_cap_peak": float(h["p_capillary"][k]),
        "sr": float(sr),
        "n_bridges": int(h["n_bridges"][0]),
        "porosity": float(rep.porosity),
        "friction_angle_peak": float(res.summary["friction_angle_peak"]),
        "axial_strain": eps,
        "deviator": q,
        "p": h["p"],
    }


def mohr_coulomb_envelope(
    suctions,
    confinings,
    *,
    seeds=(0,),
    executor=None,
    cache_dir="wetdem-mc-envelope",
    threads_per_task: int = 1,
    progress: bool = True,
    at: str = "peak",
    **task_params,
):
    r"""Mohr-Coulomb envelope of one material at each suction, run as a :func:`wetdem.sweep`.

    Runs :func:`triaxial_task` for every suction [Pa] (0 = dry) x confinement [Pa] x seed
    (``task_params`` go to the task), then fits at each suction, ``at`` the peak or the
    residual state, the K_f line :math:`(\sigma_1 - \sigma_3)/2 = a + \tan\alpha\,(\sigma_1 +
    \sigma_3)/2` (:func:`wetdem.analysis.mohr_coulomb_kf`, seed 004) and the p-q line
    :math:`q = \mu p + C` (:func:`wetdem.analysis.mohr_coulomb_pq`, seed 002); for wet states
    Bishop's :math:`\chi = c / (s \tan\phi_{dry})` against the dry friction angle (seed 004).

    ``suctions`` (finite, >= 0) and ``confinings`` (finite, > 0, at least two distinct) are
    numbers or 1-D sequences of numbers [Pa].

    Returns ``(envelope, runs)``: two pandas DataFrames, one row per suction (``phi_kf``,
    ``c_kf`` [Pa], ``r2_kf``, ``phi_pq``, ``c_pq`` [Pa], ``chi``, ``sr`` mean) and one per
    run (the sweep's table). Needs at least two confinements; failed runs are left out of the
    fits and reported in ``runs``.
    """
    import pandas as pd

    from . import analysis
    from .sweep import sweep

    suctions = _values("suctions", suctions)
    confinings = _values("confinings", confinings)
    if len(set(confinings)) < 2:
        raise ValueError("confinings: a Mohr-Coulomb fit needs at least two confinements")
    if any(s < 0 for s in suctions):
        raise ValueError("suctions must be >= 0 (0 = dry)")
    if any(c <= 0 for c in confinings):
        raise ValueError(f"confinings must be > 0 [Pa], got {confinings}")
    if not isinstance(at, str) or at not in ("peak", "residual"):
        raise ValueError(f"at must be 'peak' or 'residual', got {at!r}")
    grid = [{"suction": s, "confining": c, **task_params} for s in suctions for c in confinings]
    runs = sweep(
        triaxial_task,
        grid,
        executor=executor,
        cache_dir=cache_dir,
        seeds=seeds,
        threads_per_task=threads_per_task,
        progress=progress,
    )
    ok = runs[runs["status"] == "ok"]
    rows = []
    phi_dry = None
    for s in suctions:
        sel = ok[ok["suction"] == s]
        row = {"suction": s, "n_runs": len(sel)}
        if sel["confining"].nunique() >= 2:
            if at == "peak":
                s1, s3 = sel["sigma1_peak"].to_numpy(), sel["sigma3_peak"].to_numpy()
                p, q = sel["p_peak"].to_numpy(), sel["q_peak"].to_numpy()
            else:
                p, q = sel["p_residual"].to_numpy(), sel["q_residual"].to_numpy()
                s3 = p - q / 3.0  # triaxial compression: sigma1 = p + 2q/3, sigma3 = p - q/3
                s1 = p + 2.0 * q / 3.0
            kf = analysis.mohr_coulomb_kf(s1, s3)
            pq = analysis.mohr_coulomb_pq(p, q)
            row.update(
                phi_kf=kf.phi_deg,
                c_kf=kf.c,
                r2_kf=kf.r2,
                phi_pq=pq.phi_deg,
                c_pq=pq.c,
                sr=float(sel["sr"].mean()),
            )
            if s == 0.0:
                phi_dry = kf.phi
        rows.append(row)
    env = pd.DataFrame(rows)
    if phi_dry is not None and "c_kf" in env:
        env["chi"] = [
            r.c_kf / (r.suction * math.tan(phi_dry)) if r.suction > 0 else math.nan
            for r in env.itertuples()
        ]
    return env, runs


def _values(name, x) -> list[float]:
    """A scalar or 1-D sequence of finite numbers, as a list of floats."""
    if isinstance(x, (str, bytes)):
        raise TypeError(f"{name} must be numbers [Pa], got {x!r}")
    a = np.atleast_1d(np.asarray(x))
    if a.ndim != 1 or a.size == 0 or a.dtype.kind not in "iuf":
        raise ValueError(f"{name} must be a number or a non-empty 1-D sequence of numbers [Pa]")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite, got {a.tolist()}")
    return [float(s) for s in a]
