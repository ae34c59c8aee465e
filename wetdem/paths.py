r"""Loading paths: isotropic consolidation, triaxial compression, suction paths, stress and
suction probes, simple shear and oedometric compression.

Each path takes a :class:`~wetdem.Scene`, drives its boundary (strain rates and stress servos)
and returns a :class:`PathResult` whose :class:`~wetdem.history.History` holds one record per
measurement (stresses, strains, Sr, coordination... see :mod:`wetdem.history`). Stresses and
strains are compression positive; the Love stress is what periodic servos control, the wall
stress what wall servos control.

Servo gains are automatic. A stress-controlled axis uses the proportional servo of
:meth:`wetdem.Scene.set_stress_target` with the gains of :mod:`wetdem.packing` (scaled to the
time step and the contact stiffness number; measured stable), and during shearing a lateral
gain of 300 times the axial strain rate, capped at twice those (measured to hold the lateral
stress within 1 %, tests/test_paths.py).

Quasi-static control is explicit: every record holds the unbalanced force ratio and the
inertial number; ``inertial_number`` sets the shearing rate, and ``max_unbalanced`` makes a
path pause its straining (boundaries held) until the unbalanced force ratio is back below it.

Long paths show a tqdm progress bar (``progress=False`` silences it) and write a checkpoint
every ``checkpoint_every`` records when ``checkpoint`` names a directory; :func:`resume`
continues a checkpointed path, bit-identically with an uninterrupted run (same thread count).
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import shutil
import time
from pathlib import Path

import numpy as np

from . import _validate as v
from .history import History, boundary_matrix
from .scene import MAX_STEP_STRAIN, Scene, _check_stress_scale

__all__ = [
    "PathResult",
    "ConvergenceError",
    "isotropic",
    "triaxial",
    "suction_path",
    "probe",
    "simple_shear",
    "oedometric",
    "resume",
    "servo_rates",
    "contact_stiffness",
]


class ConvergenceError(RuntimeError):
    """A path did not reach its criterion within its step budget; ``result`` holds what was
    done (its history and scene)."""

    def __init__(self, message, result=None):
        super().__init__(message)
        self.result = result


@dataclasses.dataclass
class PathResult:
    """What a path returns.

    Attributes
    ----------
    kind : str
        "isotropic", "triaxial", "suction", "probe", "simple_shear" or "oedometric".
    history : History
        The records (arrays of shape (R, ...)).
    scene : Scene
        The scene, in its final state (the same object the path was given).
    summary : dict
        Scalars of the path (peak strength, convergence, steps, wall time...).
    params : dict
        The path's parameters.
    extra : dict
        Path-specific data (e.g. the interactions before and after a probe).
    """

    kind: str
    history: History
    scene: Scene
    summary: dict
    params: dict
    extra: dict = dataclasses.field(default_factory=dict)

    def to_dataframe(self):
        """The history as a pandas DataFrame."""
        return self.history.to_dataframe()

    def plot(self, ax=None, **kw):
        """The path's standard plot in one call; returns the axes."""
        x, y = _PLOTS[self.kind]
        if self.kind in ("triaxial",) and not np.any(self.history["n_bridges"]):
            y = ("deviator",)
        ax = self.history.plot(x, y, ax=ax, **kw)
        ax.set_title(f"{self.kind}, {self.scene.n} spheres")
        return ax

    def __repr__(self) -> str:
        keys = ", ".join(f"{k}={_fmt(self.summary[k])}" for k in list(self.summary)[:4])
        return f"<PathResult {self.kind}: {len(self.history)} records, {keys}>"


def _fmt(x):
    return f"{x:.4g}" if isinstance(x, float) else repr(x)


_PLOTS = {
    "isotropic": ("step", ("p",)),
    "triaxial": ("axial_strain", ("deviator", "deviator_contact", "deviator_capillary")),
    "suction": ("suction", ("degree_of_saturation",)),
    "probe": ("step", ("p",)),
    "simple_shear": ("shear_strain", ("shear_stress",)),
    "oedometric": ("axial_strain", ("p",)),
}


# ====================================================================== servo settings
def servo_rates(scene, stress: float, inertial_number: float = 1e-3) -> tuple[float, float]:
    r"""Automatic servo (gain, max_rate) [1/s] of a stress-controlled axis at target ``stress``
    [Pa] on an already packed sample.

    With :math:`\dot\varepsilon_I = I / (\bar d \sqrt{\rho / \sigma})` the strain rate of
    ``inertial_number`` I: gain :math:`300\,\dot\varepsilon_I` and max rate
    :math:`10\,\dot\varepsilon_I`, each capped by the compaction servo of
    :func:`wetdem.packing.periodic` (gain cap 2 x its gain in a cell, 5 x with walls, below
    the measured oscillation onsets) and by the sample's stiffness: the gain is at most
    :math:`\sigma / (M \Delta t)` with :math:`M = \frac1{3V}\sum_c k_n |l|^2` the affine
    isotropic stiffness of the current contacts [Pa], so that one step's servo correction
    changes the affine stress by at most its error (a discrete proportional loop oscillates
    past 2; measured: a loose dry sample, M = 18 MPa, stable at 1.6 and oscillating at 5.4 x
    that; a dense wet one, M = 31 MPa, flipping +-5 % around its target every step at 2.8 x,
    so that ``isotropic`` never converged).
    The stress error has a linear zone of 1/300 (0.33 %) or wider; outside it the boundary
    moves at 10 x the quasi-static rate. The compaction servo itself (up to 5e-4 strain per
    step) is made for gases: on a dense sample it overshoots (unloading 10 -> 5 kPa compacted
    the sample by 0.27 % through a dynamic collapse)."""
    from .packing import _rates

    stress = abs(float(stress))
    cap_gain, cap_rate = _rates(scene, stress)
    d = _mean_diameter(scene)
    r = float(inertial_number) / (d * math.sqrt(scene.material.density / stress))
    # gain ceilings measured on 300 spheres at I = 1e-3: cell stable at 6000 1/s (= 2 x
    # cap_gain), 20 000 oscillated; walls (cap_gain 136 1/s) stable at 700 and 1000 1/s
    # (lateral error 2.8 %, 1.6 %), 1500 oscillated: walls get 5 x cap_gain
    ceiling = (2.0 if scene.periodic else 5.0) * cap_gain
    m = contact_stiffness(scene)
    if m > 0:
        ceiling = min(ceiling, stress / (m * scene.timestep))
    return min(300.0 * r, ceiling), min(10.0 * r, cap_rate)


def contact_stiffness(scene) -> float:
    r"""Affine isotropic stiffness :math:`M = \frac1{3V}\sum_c k_n |l_c|^2` [Pa] of the current
    contacts: the rate of change of the mean Love stress under an isotropic affine strain
    (normal springs only; tangential springs and non-affine relaxation make the true response
    smaller). :math:`k_n` is the normal contact stiffness (linear: :math:`2YR_1R_2/(R_1+R_2)`;
    Hertz: the tangent :math:`2E^*\sqrt{R^*\delta}`)."""
    it = scene._core.interactions()
    c = np.asarray(it["in_contact"], bool)
    if not c.any():
        return 0.0
    r = scene.radii
    r1, r2 = r[it["i"][c]], r[it["j"][c]]
    mat = scene.material
    if mat.law == "linear":
        kn = 2.0 * mat.young * r1 * r2 / (r1 + r2)
    else:
        delta = np.maximum(-np.asarray(it["gap"])[c], 0.0)
        kn = 2.0 * mat.effective_modulus * np.sqrt(r1 * r2 / (r1 + r2) * delta)
    l2 = np.einsum("ij,ij->i", it["branch"][c], it["branch"][c])
    return float(np.sum(kn * l2)) / (3.0 * scene.volume)


def _measured(scene) -> np.ndarray:
    """(3,) the stresses the servos control."""
    return np.diag(scene.stress()) if scene.periodic else scene.wall_stress()


def _positive_int(name, x, lo=1):
    # (TypeError or ValueError naming the parameter: NaN, inf, None, a bool, a fraction)
    return v.count(name, x, minimum=lo)


def _step_strain(scene, rate, name):
    """Refuse a strain rate [1/s] whose strain per time step exceeds MAX_STEP_STRAIN (see
    :data:`wetdem.scene.MAX_STEP_STRAIN`: past it the boundary outruns the contacts and the
    sample collapses within a few hundred steps)."""
    per_step = abs(rate) * scene.timestep
    if per_step > MAX_STEP_STRAIN:
        raise ValueError(
            f"{name}: the strain rate {rate:.4g} 1/s is {per_step:.3g} strain per time step "
            f"({scene.timestep:.4g} s), above the limit {MAX_STEP_STRAIN:g} per step "
            "(wetdem.scene.MAX_STEP_STRAIN): lower it"
        )
    return rate


def _rate_name(strain_rate):
    return "strain_rate" if strain_rate is not None else "inertial_number"


def _mean_diameter(scene) -> float:
    return 2.0 * float(np.mean(scene.radii))


def _rate_of(scene, strain_rate, inertial_number, stress):
    """Strain rate [1/s] from an explicit rate or an inertial number at ``stress``."""
    if strain_rate is not None and inertial_number is not None:
        raise ValueError("give strain_rate or inertial_number, not both")
    if strain_rate is not None:
        return v.positive("strain_rate", strain_rate)
    i = v.positive("inertial_number", inertial_number)
    return i / (_mean_diameter(scene) * math.sqrt(scene.material.density / abs(stress)))


# ====================================================================== the driver
class _Path:
    kind = ""

    def __init__(self, scene: Scene, params: dict, state: dict | None = None, history=None):
        self.scene = scene
        self.params = params
        self.state = state if state is not None else {"done": False, "records": 0}
        self.history = history
        self.extra: dict = {}

    # interface ---------------------------------------------------------------
    def setup(self) -> None:  # (re)apply boundary conditions; called at start and on resume
        raise NotImplementedError

    def advance(self) -> int:  # one record interval; returns steps done
        raise NotImplementedError

    def summary(self) -> dict:
        return {}

    def budget(self) -> int | None:  # steps expected, for the progress bar
        return None

    # helpers -------------------------------------------------------------------
    def run(self, steps: int) -> int:
        self.scene.run(int(steps), chunk=max(int(steps), 1))
        return int(steps)

    def record(self, **extra) -> None:
        self.history.record(self.scene, **extra)
        self.state["records"] += 1

    def set_servo(self, axis: int, stress: float, gain=None, max_rate=None) -> None:
        # gains fixed when the path starts (params): a resumed path uses the same ones
        g = self.params["servo_gain"] if gain is None else gain
        m = self.params["servo_max_rate"] if max_rate is None else max_rate
        self.scene.set_stress_target(axis, stress, gain=g, max_rate=m)

    def settled(self, target, used: int) -> tuple[bool, float]:
        """(ok, stress error): every controlled stress within ``stress_tol`` of ``target``
        (scalar or (3,)), the unbalanced force ratio below ``tolerance``, after ``min_steps``
        (params)."""
        p = self.params
        err = float(np.max(np.abs(_measured(self.scene) / np.asarray(target) - 1.0)))
        ok = (
            used >= p.get("min_steps", 0)
            and err < p["stress_tol"]
            and self.scene.unbalanced_force_ratio() < p["tolerance"]
        )
        return ok, err

    def relax(self, limit: float, max_steps: int, chunk: int) -> int:
        """Hold the boundaries' strain rates at zero on strain-controlled axes and run until the
        unbalanced force ratio is below ``limit``; returns the steps."""
        done = 0
        while self.scene.unbalanced_force_ratio() > limit and done < max_steps:
            done += self.run(min(chunk, max_steps - done))
        return done


def _drive(path: _Path, *, progress, checkpoint, checkpoint_every, fresh: bool) -> PathResult:
    t0 = time.perf_counter()
    before = path.state.get("seconds_before", 0.0)  # wall time of the runs before a resume
    checkpoint_every = _positive_int("checkpoint_every", checkpoint_every)
    if checkpoint is not None:
        _check_checkpoint_target(checkpoint)  # before anything runs, moves or is renamed
    path.setup()
    if fresh:
        path.scene.run(0)
        path.record(**path.initial_extra())
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=path.budget(), unit="step", desc=path.kind)
    n_adv = 0
    try:
        while not path.state["done"]:
            k = path.advance()
            n_adv += 1
            if bar is not None:
                bar.update(k)
                h = path.history
                bar.set_postfix_str(path.postfix(h[len(h) - 1]) if len(h) else "")
            if checkpoint is not None and (n_adv % checkpoint_every == 0 or path.state["done"]):
                path.state["seconds_before"] = before + time.perf_counter() - t0
                write_checkpoint(path, checkpoint)
    finally:  # on a SimulationError the last checkpoint on disk stays the last good state
        if bar is not None:
            bar.close()
    summ = path.summary()
    summ["seconds"] = before + time.perf_counter() - t0
    summ["steps"] = int(path.scene.step - path.state["step0"])
    result = PathResult(path.kind, path.history, path.scene, summ, dict(path.params), path.extra)
    if not path.state.get("converged", True):
        raise ConvergenceError(path.state.get("failure", f"{path.kind} did not converge"), result)
    return result


# ====================================================================== checkpoints
def _check_checkpoint_target(directory) -> Path:
    """Refuse a checkpoint directory that writing would destroy (write_checkpoint replaces it
    wholesale): an existing file, a non-empty directory that is not a path checkpoint (no
    path.json), or a file where the ``.tmp`` / ``.old`` siblings go. Nothing is changed."""
    d = Path(directory)
    if d.exists() and not d.is_dir():
        raise NotADirectoryError(
            f"checkpoint: {d} exists and is not a directory; give the name of a new directory "
            "or of a path checkpoint (nothing was changed)"
        )
    if d.is_dir() and not (d / "path.json").is_file() and any(d.iterdir()):
        raise FileExistsError(
            f"checkpoint: {d} is a non-empty directory without path.json, not a path "
            "checkpoint, and writing one would replace it; give the name of a new directory or "
            "of a path checkpoint (nothing was changed)"
        )
    for side in (d.with_name(d.name + ".tmp"), d.with_name(d.name + ".old")):
        if side.exists() and not side.is_dir():
            raise FileExistsError(
                f"checkpoint: {side} exists and is not a directory; the checkpoint {d} writes "
                "through that name (nothing was changed)"
            )
    return d


def write_checkpoint(path: _Path, directory) -> Path:
    """Write ``directory`` (scene.npz, path.json, history.npz) atomically: a temporary
    directory renamed over the old one. An existing file, or a non-empty directory that is
    not a path checkpoint, is refused before anything is written (see :func:`resume`)."""
    d = _check_checkpoint_target(directory)
    tmp = d.with_name(d.name + ".tmp")
    if tmp.exists():
        shutil.rmtree(tmp)
    tmp.mkdir(parents=True)
    path.scene.save(tmp / "scene.npz")
    hist = path.history.state()
    rows = hist["rows"]
    arrays = {k: np.array([r[k] for r in rows]) for k in (rows[0] if rows else {})}
    np.savez(tmp / "history.npz", reference=hist["reference"], **arrays)
    meta = {
        "kind": path.kind,
        "params": path.params,
        "state": path.state,
        "axis": hist["axis"],
        "fields": list(arrays),
    }
    (tmp / "path.json").write_text(json.dumps(meta, default=_json_default))
    old = d.with_name(d.name + ".old")
    if d.exists():
        if old.exists():
            shutil.rmtree(old)
        os.replace(d, old)
    os.replace(tmp, d)
    if old.exists():
        shutil.rmtree(old)
    return d


def _json_default(x):
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    raise TypeError(f"cannot store {type(x).__name__} in a checkpoint")


def _load_checkpoint(directory):
    d = Path(directory)
    f = d / "path.json"
    if not f.exists():
        raise FileNotFoundError(f"checkpoint: no path checkpoint in {d}")
    try:
        meta = json.loads(f.read_text())
    except ValueError as e:  # (JSONDecodeError, UnicodeDecodeError)
        raise ValueError(f"checkpoint: {f} is corrupt: not valid JSON ({e})") from e
    if not isinstance(meta, dict):
        raise ValueError(f"checkpoint: {f} is corrupt: expected a JSON object")
    kinds = {"kind": str, "params": dict, "state": dict, "axis": int, "fields": list}
    for key, typ in kinds.items():
        if not isinstance(meta.get(key), typ):
            raise ValueError(f"checkpoint: {f} is corrupt: {key!r} missing or not a {typ.__name__}")
    if meta["kind"] not in _KINDS:
        raise ValueError(
            f"checkpoint: {f} is corrupt: unknown path kind {meta['kind']!r} (one of "
            f"{sorted(_KINDS)})"
        )
    scene = Scene.load(d / "scene.npz")  # (ValueError naming that file when corrupt)
    h = d / "history.npz"
    try:
        with np.load(h, allow_pickle=False) as z:
            ref = z["reference"]
            cols = {k: z[k] for k in meta["fields"]}
    except (FileNotFoundError, IsADirectoryError, PermissionError):
        raise
    except Exception as e:
        raise ValueError(f"checkpoint: {h} is corrupt ({type(e).__name__}: {e})") from e
    if len({len(a) for a in cols.values()}) > 1 or any(a.ndim == 0 for a in cols.values()):
        raise ValueError(f"checkpoint: {h} is corrupt: its columns are not of one length")
    n = len(next(iter(cols.values()))) if cols else 0
    rows = []
    for r in range(n):
        row = {}
        for k, a in cols.items():
            x = a[r]
            row[k] = x if x.ndim else x.item()
        rows.append(row)
    history = History.from_state({"axis": meta["axis"], "reference": ref, "rows": rows})
    return meta, scene, history


def resume(checkpoint, *, progress: bool = False, checkpoint_every: int = 10) -> PathResult:
    """Continue a path from its checkpoint directory (written by a path given ``checkpoint=``);
    the result is bit-identical to an uninterrupted run (same thread count and version).

    FileNotFoundError when ``checkpoint`` holds no path checkpoint; ValueError naming the file
    (path.json, scene.npz or history.npz) and what is wrong when one of them is corrupt.
    A path given ``checkpoint=`` refuses, before it starts and without touching anything, an
    existing file of that name or a non-empty directory that is not a path checkpoint."""
    meta, scene, history = _load_checkpoint(checkpoint)
    cls = _KINDS[meta["kind"]]
    state = meta["state"]
    path = cls(scene, meta["params"], state, history)
    return _drive(
        path,
        progress=progress,
        checkpoint=checkpoint,
        checkpoint_every=checkpoint_every,
        fresh=False,
    )


def _start(cls, scene, params, *, axis=2, progress, checkpoint, checkpoint_every):
    if not isinstance(scene, Scene):
        raise TypeError(f"scene must be a wetdem.Scene, got {type(scene).__name__}")
    if "servo_inertial_number" in params:  # stress-controlled stages: gains fixed here
        ref = params.get("stress", None)
        if ref is None:
            ref = float(np.mean(params["targets"][0]))
        g, m = servo_rates(scene, ref, params["servo_inertial_number"])
        params["servo_gain"], params["servo_max_rate"] = g, m
    path = cls(scene, params)
    path.state["step0"] = int(scene.step)
    path.history = History(boundary_matrix(scene), axis=axis)
    return _drive(
        path,
        progress=progress,
        checkpoint=checkpoint,
        checkpoint_every=checkpoint_every,
        fresh=True,
    )


# ====================================================================== isotropic
class _Isotropic(_Path):
    kind = "isotropic"

    def initial_extra(self):
        return {}

    def postfix(self, rec):
        return f"p={rec['p']:.4g} Pa ufr={rec['unbalanced_force_ratio']:.2e}"

    def budget(self):
        return self.params["max_steps"]

    def setup(self):
        for k in range(3):
            self.set_servo(k, self.params["stress"])

    def advance(self):
        p = self.params
        k = self.run(min(p["chunk"], p["max_steps"] - self.state.setdefault("used", 0)))
        self.state["used"] += k
        self.record()
        ok, err = self.settled(p["stress"], self.state["used"])
        if ok:
            self.state.update(done=True, converged=True)
        elif self.state["used"] >= p["max_steps"]:
            self.state.update(
                done=True,
                converged=False,
                failure=f"isotropic: not converged in {p['max_steps']} steps (stress error "
                f"{err:.3g}, unbalanced force ratio {self.scene.unbalanced_force_ratio():.3g})",
            )
        return k

    def summary(self):
        h = self.history
        return {
            "converged": bool(self.state.get("converged")),
            "p": float(h["p"][-1]),
            "porosity": float(h["porosity"][-1]),
            "volumetric_strain": float(h["volumetric_strain"][-1]),
            "unbalanced_force_ratio": float(h["unbalanced_force_ratio"][-1]),
        }


def isotropic(
    scene: Scene,
    stress: float,
    *,
    tolerance: float = 1e-3,
    stress_tol: float = 0.01,
    max_steps: int = 500_000,
    chunk: int = 1000,
    inertial_number: float = 1e-3,
    progress: bool = False,
    checkpoint=None,
    checkpoint_every: int = 10,
) -> PathResult:
    """Isotropic compression or consolidation to a mean ``stress`` [Pa] by the three axes'
    servos, until every controlled stress is within ``stress_tol`` of it and the unbalanced force
    ratio is below ``tolerance``; one record every ``chunk`` steps. Raises
    :class:`ConvergenceError` (holding the result) past ``max_steps``. The servo's rates are
    those of :func:`servo_rates` at ``inertial_number``: a packed sample is loaded
    quasi-statically (use :func:`wetdem.packing.periodic` to compact a gas)."""
    _check_stress_scale("stress", v.positive("stress", stress), scene.material)
    params = {
        "stress": v.positive("stress", stress),
        "tolerance": v.positive("tolerance", tolerance),
        "stress_tol": v.positive("stress_tol", stress_tol),
        "max_steps": _positive_int("max_steps", max_steps),
        "chunk": _positive_int("chunk", chunk),
        "servo_inertial_number": v.positive("inertial_number", inertial_number),
    }
    return _start(
        _Isotropic,
        scene,
        params,
        progress=progress,
        checkpoint=checkpoint,
        checkpoint_every=checkpoint_every,
    )


# ====================================================================== triaxial
class _Triaxial(_Path):
    kind = "triaxial"

    def initial_extra(self):
        return {"lateral_error": 0.0, "relaxed_steps": 0}

    def postfix(self, rec):
        return f"eps={rec['axial_strain']:.4f} q={rec['deviator']:.4g} Pa"

    def budget(self):
        # each step scales the axial cell edge by (1 - x), x = rate dt, and the recorded strain
        # is engineering: 1 - (1 - x)^n (at 15 %, 8 % more steps than 0.15 / x; the bar ran
        # past its total by that much)
        p = self.params
        x = p["rate"] * self.scene.timestep
        return int(math.ceil(math.log1p(-p["axial_strain"]) / math.log1p(-x)))

    def setup(self):
        p, s = self.params, self.scene
        rates = [None, None, None]
        rates[p["axis"]] = p["rate"]
        s.set_strain_rate(rates)
        for k in self.lateral_axes():
            s.set_stress_target(
                k,
                p["confining"],
                gain=p["gain"],
                max_rate=p["max_rate"],
                integral_time=p["integral_time"],
            )

    def lateral_axes(self):
        return [k for k in range(3) if k != self.params["axis"]]

    def advance(self):
        p, s = self.params, self.scene
        k = self.run(p["steps_per_record"])
        relaxed = 0
        if p["max_unbalanced"] is not None and s.unbalanced_force_ratio() > p["max_unbalanced"]:
            hold = [None, None, None]
            hold[p["axis"]] = 0.0
            s.set_strain_rate(hold)
            relaxed = self.relax(p["max_unbalanced"], p["max_relax_steps"], p["steps_per_record"])
            self.setup()
        m = _measured(s)
        lat = max(abs(m[a] / p["confining"] - 1.0) for a in self.lateral_axes())
        self.record(lateral_error=lat, relaxed_steps=relaxed)
        if self.history["axial_strain"][-1] >= p["axial_strain"]:
            self.state["done"] = True
        return k + relaxed

    def summary(self):
        h, p = self.history, self.params
        q = h["deviator"]
        k = int(np.argmax(q))
        eps = h["axial_strain"]
        ax = p["axis"]
        lat = [a for a in range(3) if a != ax]

        def phi(stress):
            s1 = stress[ax, ax]
            s3 = 0.5 * (stress[lat[0], lat[0]] + stress[lat[1], lat[1]])
            return math.degrees(math.asin((s1 - s3) / (s1 + s3))) if s1 + s3 > 0 else math.nan

        late = eps >= 0.02 * p["axial_strain"] + eps[0]
        window = eps >= eps[0] + 0.75 * (eps[-1] - eps[0])
        return {
            "peak_deviator": float(q[k]),
            "axial_strain_at_peak": float(eps[k]),
            "friction_angle_peak": phi(h["stress"][k]),
            "friction_angle_contact_peak": phi(h["stress_contact"][k]),
            "residual_deviator": float(np.mean(q[window])),
            "lateral_error_max": float(np.max(h["lateral_error"][late])) if late.any() else 0.0,
            "inertial_number": float(np.nanmean(h["inertial_number"][1:])),
            "strain_rate": p["rate"],
        }


def triaxial(
    scene: Scene,
    confining: float,
    *,
    axial_strain: float = 0.2,
    strain_rate: float | None = None,
    inertial_number: float | None = None,
    axis: int = 2,
    record_every: float | None = None,
    max_unbalanced: float | None = None,
    max_relax_steps: int = 100_000,
    lateral_gain: float | None = None,
    lateral_max_rate: float | None = None,
    integral_time: float | None = None,
    progress: bool = True,
    checkpoint=None,
    checkpoint_every: int = 10,
) -> PathResult:
    r"""Triaxial compression at constant lateral stress ``confining`` [Pa].

    The ``axis`` (default z) is compressed at a constant strain rate [1/s] given directly or as
    an ``inertial_number`` :math:`I = \dot\varepsilon \bar d \sqrt{\rho / \sigma_3}` (default
    1e-3, seed 002) until ``axial_strain``; the two lateral axes are servo-controlled to
    ``confining`` by :func:`servo_rates` at the axial rate (gain 300 x, max rate 10 x the axial
    rate: on 300 spheres at I = 1e-3 the largest lateral error was 2.5 %, 1.8 %, 0.34 % for
    gains of 30, 100, 300 x, and 1000 x oscillated). One record every ``record_every`` of
    axial strain (default ``axial_strain / 100``), each with ``lateral_error`` (largest
    relative error of the lateral stresses) and ``relaxed_steps``. A rate whose strain per
    time step exceeds :data:`wetdem.scene.MAX_STEP_STRAIN` (1e-3: the boundary would outrun the
    contacts) and a ``record_every`` above ``axial_strain`` are refused (ValueError); a cell or
    box that collapses during the run stops it with :class:`wetdem.SimulationError`.
    The lateral servos are PI (:meth:`wetdem.Scene.set_stress_target`) with an integral time
    ``integral_time`` (default the time of 0.2 % axial strain; 0: proportional only): a
    dense wet sample kept a steady 1-1.4 % lateral error with the proportional servo alone
    (it dilates: the lateral rate to follow is larger than the gain can hold). With
    ``max_unbalanced``,
    the straining pauses after a record interval whose unbalanced force ratio exceeds it,
    until it is back below (``max_relax_steps`` at most per pause). Walls respond to their
    servo through the grains and allow a lower gain: on 300 spheres in a box at I = 1e-3 the
    lateral error reached 2.8 % (1 % in a periodic cell). Its mean scales with the strain
    rate (300 spheres, 4 packings: 0.4-0.5 % at I = 1e-3, 0.1-0.3 % at I = 1e-4), so a lower
    inertial number holds the walls closer; its largest excursions, 0.5-2 %, come with
    rearrangements at either rate.

    Summary: ``peak_deviator`` [Pa] (signed :math:`\sigma_a - \sigma_r`, total stress) and its
    ``axial_strain_at_peak``, ``friction_angle_peak`` (:math:`\arcsin((\sigma_1 - \sigma_3) /
    (\sigma_1 + \sigma_3))` of the total stresses, c = 0, degrees),
    ``friction_angle_contact_peak`` (same from the contact stresses), ``residual_deviator``
    (mean over the last quarter of the strain), ``lateral_error_max`` (after the first 2 % of
    the path), the mean ``inertial_number``.
    """
    axis = v.count("axis", axis, maximum=2)
    confining = v.positive("confining", confining)
    _check_stress_scale("confining", confining, scene.material)
    if strain_rate is None and inertial_number is None:
        inertial_number = 1e-3
    rate = _rate_of(scene, strain_rate, inertial_number, confining)
    _step_strain(scene, rate, _rate_name(strain_rate))
    eps = v.positive("axial_strain", axial_strain)
    if eps >= 1:
        raise ValueError(f"axial_strain must be < 1, got {eps}")
    every = eps / 100 if record_every is None else v.positive("record_every", record_every)
    if every > eps:  # one record interval would strain past the target
        raise ValueError(f"record_every ({every:g}) must be <= axial_strain ({eps:g})")
    if lateral_max_rate is not None:
        _step_strain(scene, v.positive("lateral_max_rate", lateral_max_rate), "lateral_max_rate")
    dt = scene.timestep
    i_rate = rate * _mean_diameter(scene) * math.sqrt(scene.material.density / confining)
    auto_gain, auto_max = servo_rates(scene, confining, i_rate)
    gain = auto_gain if lateral_gain is None else lateral_gain
    max_rate = auto_max if lateral_max_rate is None else lateral_max_rate
    params = {
        "confining": confining,
        "axial_strain": eps,
        "rate": rate,
        "axis": int(axis),
        "steps_per_record": max(1, int(math.ceil(every / (rate * dt)))),
        "max_unbalanced": None
        if max_unbalanced is None
        else v.positive("max_unbalanced", max_unbalanced),
        "max_relax_steps": _positive_int("max_relax_steps", max_relax_steps),
        "gain": v.positive("lateral_gain", gain),
        "max_rate": v.positive("lateral_max_rate", max_rate),
        "integral_time": 0.002 / rate
        if integral_time is None
        else v.positive("integral_time", integral_time, allow_zero=True),
    }
    return _start(
        _Triaxial,
        scene,
        params,
        axis=axis,
        progress=progress,
        checkpoint=checkpoint,
        checkpoint_every=checkpoint_every,
    )


# ====================================================================== suction path
class _Suction(_Path):
    kind = "suction"

    def initial_extra(self):
        return {"stage": -1, "converged": True}

    def postfix(self, rec):
        return f"s={rec['suction']:.4g} Pa Sr={rec['degree_of_saturation']:.4f}"

    def setup(self):
        # the suction of a stage is applied by advance(): the initial record is the state
        # before the path, and a resumed path finds its suction in the checkpoint
        for k in range(3):
            self.set_servo(k, self.params["stress"])
        self.state.setdefault("stage", 0)
        self.state.setdefault("applied", -1)

    def apply_stage(self, st):
        p, s = self.params, self.scene
        new = p["suctions"][st]
        prev = p["suctions"][st - 1] if st > 0 else p["initial_suction"]
        if p["creation"] == "auto" and new != prev:
            drying = new > prev  # suction rising: drying; falling: wetting
            if s._core.drying != drying:
                s._core.drying = drying
                s.water = dataclasses.replace(s.water, path="drying" if drying else "wetting")
        s.set_suction(new)

    def advance(self):
        p = self.params
        st = self.state["stage"]
        if self.state["applied"] != st:
            self.apply_stage(st)
            self.state["applied"] = st
        used = self.state.setdefault("stage_steps", 0)
        k = self.run(p["chunk"])
        used += k
        self.state["stage_steps"] = used
        ok, _ = self.settled(p["stress"], used)
        if ok or used >= p["max_steps_per_stage"]:
            self.record(stage=st, converged=bool(ok))
            if not ok:
                self.state["unconverged"] = self.state.get("unconverged", 0) + 1
            self.state["stage"] = st + 1
            self.state["stage_steps"] = 0
            if st + 1 >= len(p["suctions"]):
                self.state["done"] = True
        return k

    def summary(self):
        h = self.history
        stage = h["stage"] >= 0
        return {
            "n_stages": int(np.count_nonzero(stage)),
            "unconverged_stages": int(self.state.get("unconverged", 0)),
            "degree_of_saturation": h["degree_of_saturation"][stage].tolist(),
            "suction": h["suction"][stage].tolist(),
            "volumetric_strain": h["volumetric_strain"][stage].tolist(),
        }


def suction_path(
    scene: Scene,
    suctions,
    *,
    stress: float,
    creation: str = "auto",
    tolerance: float = 1e-3,
    stress_tol: float = 0.01,
    min_steps: int = 2000,
    max_steps_per_stage: int = 200_000,
    chunk: int = 1000,
    inertial_number: float = 1e-3,
    progress: bool = True,
    checkpoint=None,
    checkpoint_every: int = 10,
) -> PathResult:
    r"""A sequence of ``suctions`` [Pa] at constant isotropic external ``stress`` [Pa].

    Each stage sets the suction and runs (servos holding the stress) until at least
    ``min_steps`` are done, every controlled stress is within ``stress_tol`` of ``stress`` and
    the unbalanced force ratio is below ``tolerance`` (or ``max_steps_per_stage``: the stage is
    recorded with ``converged`` False and counted in the summary). One record per stage
    (``stage`` = its index; the initial state has stage -1): the soil-water characteristic
    curve (``degree_of_saturation`` against ``suction``) and the strains (wetting collapse).

    ``creation``: "auto" switches the bridge-creation rule with the direction (seed 003): on a
    rising suction (drying) bridges exist wherever one can, distant pairs included; on a
    falling suction (wetting) new bridges form only at contacts. "keep" leaves the scene's
    :class:`~wetdem.Water` ``path`` unchanged. Needs a suction-controlled liquid. Servo rates:
    :func:`servo_rates` at ``inertial_number``.
    """
    water = getattr(scene, "water", None)
    if water is None or water.control != "suction":
        raise ValueError("suction_path: the scene needs a suction-controlled Water (scene.wet)")
    s = np.atleast_1d(np.asarray(suctions, dtype=float))
    if s.ndim != 1 or len(s) == 0:
        raise ValueError("suctions must be a non-empty 1-D sequence [Pa]")
    if not np.all(np.isfinite(s)) or np.any(s < 0):
        raise ValueError(f"suctions must be finite and >= 0, got {s.tolist()}")
    if creation not in ("auto", "keep"):
        raise ValueError(f"creation must be 'auto' or 'keep', got {creation!r}")
    params = {
        "suctions": s.tolist(),
        "initial_suction": float(scene.suction),
        "stress": v.positive("stress", stress),
        "creation": creation,
        "tolerance": v.positive("tolerance", tolerance),
        "stress_tol": v.positive("stress_tol", stress_tol),
        "min_steps": _positive_int("min_steps", min_steps, lo=0),
        "max_steps_per_stage": _positive_int("max_steps_per_stage", max_steps_per_stage),
        "chunk": _positive_int("chunk", chunk),
        "servo_inertial_number": v.positive("inertial_number", inertial_number),
    }
    return _start(
        _Suction,
        scene,
        params,
        progress=progress,
        checkpoint=checkpoint,
        checkpoint_every=checkpoint_every,
    )


# ====================================================================== probes
class _Probe(_Path):
    kind = "probe"

    def initial_extra(self):
        return {"stage": 0}

    def postfix(self, rec):
        return f"ufr={rec['unbalanced_force_ratio']:.2e}"

    def setup(self):
        p, s = self.params, self.scene
        target = p["targets"][1] if self.state.get("probing") else p["targets"][0]
        for k in range(3):
            self.set_servo(k, target[k])
        if self.state.get("probing") and p["suction_increment"] != 0.0:
            s.set_suction(p["suction"] + p["suction_increment"])

    def advance(self):
        p, s = self.params, self.scene
        used = self.state.setdefault("stage_steps", 0)
        k = self.run(p["chunk"])
        used += k
        self.state["stage_steps"] = used
        ok, err = self.settled(p["targets"][1 if self.state.get("probing") else 0], used)
        if ok or used >= p["max_steps"]:
            if not ok:
                self.state.update(
                    converged=False,
                    failure=f"probe: stage not converged in {p['max_steps']} steps (stress "
                    f"error {err:.3g}, unbalanced force ratio {s.unbalanced_force_ratio():.3g})",
                    done=True,
                )
            stage = 2 if self.state.get("probing") else 1
            self.record(stage=stage)
            if stage == 1:
                self.extra["interactions_before"] = s.interactions()
                self.extra["boundary_before"] = boundary_matrix(s)
                self.state["probing"] = True
                self.state["stage_steps"] = 0
                self.setup()
            else:
                self.extra["interactions_after"] = s.interactions()
                self.extra["boundary_after"] = boundary_matrix(s)
                self.state["done"] = True
        return k

    def summary(self):
        h = self.history
        stage = h["stage"]
        i1, i2 = int(np.flatnonzero(stage == 1)[0]), int(np.flatnonzero(stage == 2)[-1])
        f = self.extra["boundary_after"] @ np.linalg.inv(self.extra["boundary_before"])
        d_eps = np.eye(3) - 0.5 * (f + f.T)  # strain increment between the two states
        self.extra["strain_increment"] = d_eps
        self.extra["stress_increment"] = h["stress"][i2] - h["stress"][i1]
        return {
            "type": self.params["type"],
            "volumetric_strain_increment": float(np.trace(d_eps)),
            "axial_strain_increment": float(d_eps[2, 2]),
            "delta_p": float(h["p"][i2] - h["p"][i1]),
            "delta_deviator": float(h["deviator"][i2] - h["deviator"][i1]),
            "delta_suction": self.params["suction_increment"],
        }


def probe(
    scene: Scene,
    stress,
    *,
    stress_increment=None,
    suction_increment: float | None = None,
    tolerance: float = 1e-4,
    stress_tol: float = 0.002,
    min_steps: int = 2000,
    max_steps: int = 200_000,
    chunk: int = 1000,
    inertial_number: float = 1e-3,
    progress: bool = False,
) -> PathResult:
    r"""A small stress probe (seed 001): by boundary stress (type A, ``stress_increment``) or
    by suction (type B, ``suction_increment`` [Pa]) from the state equilibrated at the
    boundary stresses ``stress`` (scalar or (3,) normal stresses [Pa]).

    Two stages, each run until ``min_steps``, stresses within ``stress_tol`` and unbalanced
    force ratio below ``tolerance``: equilibrate at ``stress`` (record with stage 1), then
    apply the increment (stress targets ``stress + stress_increment``, or the suction changed,
    the boundary stress held) and equilibrate again (stage 2). ``extra`` holds
    ``interactions_before``/``interactions_after`` (for
    :func:`wetdem.analysis.interactions_normal_displacement`, dUn* of seed 001 fig. 7),
    ``strain_increment`` (3, 3) and ``stress_increment`` (3, 3) between the two states.
    Servo rates: :func:`servo_rates` at ``inertial_number``.
    """
    target0 = np.broadcast_to(np.asarray(stress, dtype=float), (3,)).copy()
    if not np.all(np.isfinite(target0)) or np.any(target0 <= 0):
        raise ValueError(f"stress must be finite and > 0 [Pa], got {target0.tolist()}")
    if (stress_increment is None) == (suction_increment is None):
        raise ValueError("give stress_increment (type A) or suction_increment (type B)")
    if stress_increment is not None:
        ds = np.broadcast_to(np.asarray(stress_increment, dtype=float), (3,)).copy()
        if not np.all(np.isfinite(ds)):
            raise ValueError("stress_increment must be finite")
        if np.any(target0 + ds <= 0):
            raise ValueError("stress_increment: the probed stresses must stay > 0")
        kind, dsuc = "A", 0.0
    else:
        ds = np.zeros(3)
        dsuc = v.finite("suction_increment", suction_increment)
        if scene.suction is None:
            raise ValueError("suction_increment: the scene has no suction-controlled liquid")
        if scene.suction + dsuc < 0:
            raise ValueError("suction_increment: the suction must stay >= 0")
        kind = "B"
    params = {
        "type": kind,
        "targets": [target0.tolist(), (target0 + ds).tolist()],
        "suction": float(scene.suction) if scene.suction is not None else 0.0,
        "suction_increment": dsuc,
        "tolerance": v.positive("tolerance", tolerance),
        "stress_tol": v.positive("stress_tol", stress_tol),
        "min_steps": _positive_int("min_steps", min_steps, lo=0),
        "max_steps": _positive_int("max_steps", max_steps),
        "chunk": _positive_int("chunk", chunk),
        "servo_inertial_number": v.positive("inertial_number", inertial_number),
    }
    return _start(_Probe, scene, params, progress=progress, checkpoint=None, checkpoint_every=1)


# ====================================================================== simple shear
class _SimpleShear(_Path):
    kind = "simple_shear"

    def initial_extra(self):
        return self.shear_fields()

    def shear_fields(self):
        h = boundary_matrix(self.scene) @ np.linalg.inv(self.history.reference)
        sig = self.scene.stress()
        sig_c = self.scene.stress("contact")
        sig_w = self.scene.stress("capillary")
        return {  # compression positive: the stress resisting v_x = rate z is -sigma_xz
            "shear_strain": float(h[0, 2]),
            "shear_stress": -float(sig[0, 2]),
            "shear_stress_contact": -float(sig_c[0, 2]),
            "shear_stress_capillary": -float(sig_w[0, 2]),
            "normal_stress": float(sig[2, 2]),
            "stress_ratio": -float(sig[0, 2] / sig[2, 2]) if sig[2, 2] != 0 else math.nan,
        }

    def postfix(self, rec):
        return f"gamma={rec['shear_strain']:.4f} tau/sigma={rec['stress_ratio']:.3f}"

    def budget(self):
        p = self.params
        return int(math.ceil(p["shear_strain"] / (p["rate"] * self.scene.timestep)))

    def setup(self):
        p, s = self.params, self.scene
        g = np.zeros((3, 3))
        g[0, 2] = p["rate"]  # v_x = rate * z
        s.set_velocity_gradient(g)
        if p["normal_stress"] is not None:
            s.set_stress_target(2, p["normal_stress"], gain=p["gain"], max_rate=p["max_rate"])

    def advance(self):
        k = self.run(self.params["steps_per_record"])
        self.record(**self.shear_fields())
        if self.history["shear_strain"][-1] >= self.params["shear_strain"]:
            self.state["done"] = True
        return k

    def summary(self):
        h = self.history
        ratio = h["stress_ratio"]
        k = int(np.nanargmax(ratio))
        g = h["shear_strain"]
        window = g >= g[0] + 0.75 * (g[-1] - g[0])
        return {
            "peak_stress_ratio": float(ratio[k]),
            "shear_strain_at_peak": float(g[k]),
            "residual_stress_ratio": float(np.mean(ratio[window])),
            "volumetric_strain": float(h["volumetric_strain"][-1]),
        }


def simple_shear(
    scene: Scene,
    shear_strain: float,
    *,
    normal_stress: float | None = None,
    strain_rate: float | None = None,
    inertial_number: float | None = None,
    record_every: float | None = None,
    progress: bool = True,
    checkpoint=None,
    checkpoint_every: int = 10,
) -> PathResult:
    r"""Simple shear of a periodic cell: :math:`v_x = \dot\gamma z` (velocity gradient
    :math:`L_{xz} = \dot\gamma`) up to the engineering ``shear_strain`` :math:`\gamma`, the x and
    y strains held at zero and z either servo-controlled to ``normal_stress`` [Pa] (constant
    normal stress, dilatancy free) or fixed (None: constant volume). The rate is given directly
    or by an ``inertial_number`` (default 1e-3) at the normal stress (or the current mean
    stress). Records add ``shear_strain``, ``shear_stress`` :math:`\tau = -\sigma_{xz}` (the
    stress resisting the shear in the compression-positive convention; and its contact and
    capillary parts) [Pa], ``normal_stress`` :math:`\sigma_{zz}` and ``stress_ratio``
    :math:`\tau/\sigma_{zz}`.
    """
    if not scene.periodic:
        raise ValueError("simple_shear: needs a periodic cell")
    gam = v.positive("shear_strain", shear_strain)
    ref = normal_stress
    if normal_stress is not None:
        ref = v.positive("normal_stress", normal_stress)
    else:
        ref = float(np.trace(scene.stress())) / 3.0
        if not ref > 0:
            raise ValueError("simple_shear: the sample carries no stress; give normal_stress")
    if strain_rate is None and inertial_number is None:
        inertial_number = 1e-3
    rate = _rate_of(scene, strain_rate, inertial_number, ref)
    _step_strain(scene, rate, _rate_name(strain_rate))
    every = gam / 100 if record_every is None else v.positive("record_every", record_every)
    if every > gam:  # one record interval would shear past the target
        raise ValueError(f"record_every ({every:g}) must be <= shear_strain ({gam:g})")
    i_rate = rate * _mean_diameter(scene) * math.sqrt(scene.material.density / ref)
    gain, max_rate = servo_rates(scene, ref, i_rate)
    params = {
        "shear_strain": gam,
        "normal_stress": normal_stress,
        "rate": rate,
        "steps_per_record": max(1, int(math.ceil(every / (rate * scene.timestep)))),
        "gain": gain,
        "max_rate": max_rate,
    }
    return _start(
        _SimpleShear,
        scene,
        params,
        progress=progress,
        checkpoint=checkpoint,
        checkpoint_every=checkpoint_every,
    )


# ====================================================================== oedometric
class _Oedometric(_Path):
    kind = "oedometric"

    def initial_extra(self):
        return self.k0()

    def k0(self):
        m = _measured(self.scene)
        ax = self.params["axis"]
        lat = [a for a in range(3) if a != ax]
        return {
            "axial_stress": float(m[ax]),
            "k0": float(0.5 * (m[lat[0]] + m[lat[1]]) / m[ax]) if m[ax] != 0 else math.nan,
        }

    def postfix(self, rec):
        return f"sigma_a={rec['axial_stress']:.4g} Pa K0={rec['k0']:.3f}"

    def setup(self):
        p = self.params
        rates = [0.0, 0.0, 0.0]
        rates[p["axis"]] = p["rate"] * p["direction"]
        self.scene.set_strain_rate(rates)

    def advance(self):
        p = self.params
        k = self.run(p["steps_per_record"])
        self.record(**self.k0())
        sa = self.history["axial_stress"][-1]
        if (sa - p["stress"]) * p["direction"] >= 0:
            self.state["done"] = True
        elif self.scene.step - self.state["step0"] >= p["max_steps"]:
            self.state.update(
                done=True,
                converged=False,
                failure=f"oedometric: axial stress {sa:.4g} Pa after {p['max_steps']} steps, "
                f"target {p['stress']:.4g} Pa",
            )
        return k

    def summary(self):
        h = self.history
        return {
            "axial_stress": float(h["axial_stress"][-1]),
            "k0": float(h["k0"][-1]),
            "axial_strain": float(h["axial_strain"][-1]),
            "volumetric_strain": float(h["volumetric_strain"][-1]),
        }


def oedometric(
    scene: Scene,
    stress: float,
    *,
    axis: int = 2,
    strain_rate: float | None = None,
    inertial_number: float | None = None,
    record_every: float = 1e-4,
    max_steps: int = 2_000_000,
    progress: bool = True,
    checkpoint=None,
    checkpoint_every: int = 10,
) -> PathResult:
    r"""Oedometric (K0) compression or unloading: ``axis`` strained at a constant rate, the
    lateral strains held at zero, until the axial stress reaches ``stress`` [Pa] (loading if
    above the current one, unloading if below). Rate from ``strain_rate`` or an
    ``inertial_number`` (default 1e-3) at the target stress; one record every ``record_every``
    of axial strain (at most 0.1: the target is detected once per record); records add
    ``axial_stress`` [Pa] and ``k0`` :math:`= \sigma_r / \sigma_a`. Refused: a rate past
    :data:`wetdem.scene.MAX_STEP_STRAIN` per step, a target past the material's Young modulus."""
    axis = v.count("axis", axis, maximum=2)
    target = v.positive("stress", stress)
    _check_stress_scale("stress", target, scene.material)
    now = float(_measured(scene)[axis])
    if strain_rate is None and inertial_number is None:
        inertial_number = 1e-3
    rate = _rate_of(scene, strain_rate, inertial_number, target)
    _step_strain(scene, rate, _rate_name(strain_rate))
    every = v.positive("record_every", record_every)
    if every > 0.1:  # the target is detected once per record: 10 % strain would overshoot it
        raise ValueError(f"record_every must be <= 0.1 (axial strain per record), got {every:g}")
    params = {
        "stress": target,
        "axis": int(axis),
        "rate": rate,
        "direction": 1.0 if target >= now else -1.0,
        "steps_per_record": max(1, int(math.ceil(every / (rate * scene.timestep)))),
        "max_steps": _positive_int("max_steps", max_steps),
    }
    return _start(
        _Oedometric,
        scene,
        params,
        axis=axis,
        progress=progress,
        checkpoint=checkpoint,
        checkpoint_every=checkpoint_every,
    )


_KINDS = {c.kind: c for c in (_Isotropic, _Triaxial, _Suction, _Probe, _SimpleShear, _Oedometric)}
