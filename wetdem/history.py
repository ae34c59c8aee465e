"""Histories of loading paths: one record per measurement, as NumPy arrays.

A :class:`History` is filled by the paths of :mod:`wetdem.paths` (or by hand with
:meth:`History.record`) and read as arrays (``h["q"]``, ``h.stress``), as a pandas DataFrame
(:meth:`History.to_dataframe`) or as a plot (:meth:`History.plot`). Stresses and strains are
compression positive.

Fields of a record (arrays of shape (R,) unless said):

=========================  ==========  ==================================================
field                      unit        meaning
=========================  ==========  ==================================================
step, time                 -, s        scene step count and time
strain                     -           (R, 3, 3) :math:`I - \\mathrm{sym}(F)`, F the
                                       boundary's deformation gradient since the
                                       history's reference state (engineering strain)
volumetric_strain          -           :math:`1 - \\det F` (exact)
deviatoric_strain          -           :math:`\\sqrt{2/3\\, e:e}`, e the strain deviator
axial_strain               -           ``strain[axis, axis]`` (axis of the path, default z)
stress, stress_contact,    Pa          (R, 3, 3) Love stress, total and its contact and
stress_capillary                       capillary (bridge) parts
p, q (and _contact,        Pa          :math:`\\mathrm{tr}\\,\\sigma/3`,
_capillary)                            :math:`\\sqrt{3 J_2}` of each tensor
deviator (and _contact,    Pa          signed :math:`\\sigma_{aa} - (\\sigma_{bb} +
_capillary)                            \\sigma_{cc})/2` along the path's axis
porosity, void_ratio       -           overlaps neglected
degree_of_saturation       -           :math:`S_r = \\sum V_b / V_{voids}` (0 when dry)
water_content              -           :math:`w = m_w / m_s`
suction                    Pa          NaN unless suction-controlled
n_bridges                  -           liquid bridges
coordination               -           solid contacts :math:`2 C / N`
bridge_coordination        -           :math:`2 n_b / N`
unbalanced_force_ratio     -           :meth:`wetdem.Scene.unbalanced_force_ratio`
kinetic_energy             J           translational + rotational
inertial_number            -           :math:`\\dot\\varepsilon_{max} \\bar d
                                       \\sqrt{\\rho / p}`: the cell's current rate, or
                                       the walls' mean rate since the last record
=========================  ==========  ==================================================

Paths add their own fields (e.g. ``stage`` of a suction path).
"""

from __future__ import annotations

import math

import numpy as np

from . import _validate as _v

UNITS = {
    "step": "1",
    "time": "s",
    "strain": "1",
    "volumetric_strain": "1",
    "deviatoric_strain": "1",
    "axial_strain": "1",
    "shear_strain": "1",
    "porosity": "1",
    "void_ratio": "1",
    "degree_of_saturation": "1",
    "water_content": "1",
    "suction": "Pa",
    "n_bridges": "1",
    "coordination": "1",
    "bridge_coordination": "1",
    "unbalanced_force_ratio": "1",
    "kinetic_energy": "J",
    "inertial_number": "1",
    "stage": "1",
}
for _part in ("", "_contact", "_capillary"):
    UNITS["stress" + _part] = "Pa"
    UNITS["p" + _part] = "Pa"
    UNITS["q" + _part] = "Pa"
    UNITS["deviator" + _part] = "Pa"

_PARTS = (("", "total"), ("_contact", "contact"), ("_capillary", "capillary"))


def boundary_matrix(scene) -> np.ndarray:
    """(3, 3) matrix of the boundary: the periodic cell's columns, or diag of the wall box's
    edge lengths [m]."""
    if scene.periodic:
        return np.array(scene.cell_matrix, dtype=float)
    lo, hi = scene.walls
    return np.diag(hi - lo)


def invariants(stress) -> tuple[float, float]:
    """(p, q) = (tr/3, sqrt(3 J2)) of a (3, 3) tensor [Pa] (finite)."""
    s = _v.array("stress", stress, (3, 3))
    p = float(np.trace(s)) / 3.0
    d = s - p * np.eye(3)
    return p, float(math.sqrt(1.5 * float(np.sum(d * d))))


def axial_deviator(stress, axis: int = 2) -> float:
    """Signed deviator :math:`\\sigma_{aa} - (\\sigma_{bb} + \\sigma_{cc}) / 2` [Pa] of a
    finite (3, 3) ``stress`` along ``axis`` (0, 1 or 2)."""
    s = _v.array("stress", stress, (3, 3))
    axis = _v.axis("axis", axis)
    others = [k for k in range(3) if k != axis]
    return float(s[axis, axis] - 0.5 * (s[others[0], others[0]] + s[others[1], others[1]]))


class History:
    """Records of a path (see the module docstring for the fields).

    Parameters
    ----------
    reference : (3, 3) array, optional
        Boundary matrix (:func:`boundary_matrix`) of the zero-strain state [m]: finite, with
        a positive determinant (a right-handed, non-degenerate boundary); default the scene's
        at the first record.
    axis : int
        Axis of ``axial_strain`` and ``deviator`` (0, 1, 2).
    """

    def __init__(self, reference=None, axis: int = 2):
        self.axis = _v.axis("axis", axis)
        self.reference = None if reference is None else _reference(reference)
        self._rows: list[dict] = []

    # ------------------------------------------------------------------ filling
    def measure(self, scene, **extra) -> dict:
        """One record of ``scene`` (not stored); ``extra`` adds fields (scalars or arrays)."""
        if self.reference is None:
            self.reference = boundary_matrix(scene)
        f = boundary_matrix(scene) @ np.linalg.inv(self.reference)
        eps = np.eye(3) - 0.5 * (f + f.T)
        e_dev = eps - np.trace(eps) / 3.0 * np.eye(3)
        rec = {
            "step": int(scene.step),
            "time": float(scene.time),
            "strain": eps,
            "volumetric_strain": 1.0 - float(np.linalg.det(f)),
            "deviatoric_strain": float(math.sqrt(2.0 / 3.0 * float(np.sum(e_dev * e_dev)))),
            "axial_strain": float(eps[self.axis, self.axis]),
        }
        p_total = None
        for suffix, part in _PARTS:
            s = scene.stress(part)
            p, q = invariants(s)
            if suffix == "":
                p_total = p
            rec["stress" + suffix] = s
            rec["p" + suffix] = p
            rec["q" + suffix] = q
            rec["deviator" + suffix] = axial_deviator(s, self.axis)
        por = scene.porosity()
        rec["porosity"] = por
        rec["void_ratio"] = por / (1.0 - por)
        inter = scene._core.interactions()
        n = scene.n
        rec["coordination"] = 2.0 * float(np.count_nonzero(inter["in_contact"])) / n
        if getattr(scene, "water", None) is not None:
            st = scene._hydraulic_state(inter)  # the same interaction arrays, copied once
            rec["degree_of_saturation"] = st["degree_of_saturation"]
            rec["water_content"] = st["water_content"]
            rec["suction"] = math.nan if st["suction"] is None else float(st["suction"])
            rec["n_bridges"] = st["n_bridges"]
        else:
            rec["degree_of_saturation"] = 0.0
            rec["water_content"] = 0.0
            rec["suction"] = math.nan
            rec["n_bridges"] = 0
        rec["bridge_coordination"] = 2.0 * rec["n_bridges"] / n
        rec["unbalanced_force_ratio"] = scene.unbalanced_force_ratio()
        e = scene._core.energies()
        rec["kinetic_energy"] = float(e["kinetic_translational"] + e["kinetic_rotational"])
        rate = None
        if not scene.periodic and self._rows:  # walls: rate from the last record
            last = self._rows[-1]
            if rec["time"] > last["time"]:
                d_eps = np.max(np.abs(eps - last["strain"]))
                rate = float(d_eps) / (rec["time"] - last["time"])
        rec["inertial_number"] = inertial_number(scene, p_total, rate)
        rec.update(extra)
        return rec

    def record(self, scene, **extra) -> dict:
        """Measure ``scene`` and append the record; returns it."""
        rec = self.measure(scene, **extra)
        if self._rows and set(rec) != set(self._rows[0]):
            raise ValueError(
                "record: fields differ from the earlier records "
                f"({sorted(set(rec) ^ set(self._rows[0]))})"
            )
        self._rows.append(rec)
        return rec

    def append(self, rec: dict) -> None:
        """Append a record made by :meth:`measure`."""
        if self._rows and set(rec) != set(self._rows[0]):
            raise ValueError("append: fields differ from the earlier records")
        self._rows.append(dict(rec))

    # ------------------------------------------------------------------ reading
    def __len__(self) -> int:
        return len(self._rows)

    def keys(self) -> list[str]:
        return list(self._rows[0]) if self._rows else []

    def __contains__(self, name) -> bool:
        return bool(self._rows) and name in self._rows[0]

    def __getitem__(self, name) -> np.ndarray:
        if isinstance(name, (int, np.integer)):
            return dict(self._rows[name])
        if not self._rows:
            raise KeyError(f"{name!r}: the history is empty")
        if name not in self._rows[0]:
            raise KeyError(f"{name!r}: no such field (fields: {', '.join(self.keys())})")
        return np.array([r[name] for r in self._rows])

    def __getattr__(self, name):
        if name.startswith("_") or name in ("axis", "reference"):
            raise AttributeError(name)
        try:
            return self[name]
        except KeyError as err:
            raise AttributeError(str(err)) from None

    def as_dict(self) -> dict[str, np.ndarray]:
        """All fields as arrays (R, ...)."""
        return {k: self[k] for k in self.keys()}

    def to_dataframe(self):
        """pandas DataFrame, one row per record; (3, 3) tensors become columns ``stress_xx``,
        ``stress_xy`` ... (row-major)."""
        import pandas as pd

        cols = {}
        for k, a in self.as_dict().items():
            if a.ndim == 1:
                cols[k] = a
            elif a.shape[1:] == (3, 3):
                for i, ci in enumerate("xyz"):
                    for j, cj in enumerate("xyz"):
                        cols[f"{k}_{ci}{cj}"] = a[:, i, j]
            elif a.shape[1:] == (3,):
                for i, ci in enumerate("xyz"):
                    cols[f"{k}_{ci}"] = a[:, i]
        return pd.DataFrame(cols)

    def save(self, path) -> None:
        """Write to HDF5 (``.h5``/``.hdf5``, units as attributes) or CSV (``.csv``)."""
        from . import io

        p = str(_v.path("path", path))
        units = {k: UNITS[k] for k in self.keys() if k in UNITS}
        if p.endswith((".h5", ".hdf5")):
            io.write_history_h5(path, self.as_dict(), units=units)
        elif p.endswith(".csv"):
            io.write_history_csv(path, self.as_dict(), units=units)
        else:
            raise ValueError(f"path: use a .h5, .hdf5 or .csv file name, got {p!r}")

    def state(self) -> dict:
        """Picklable copy (records and settings), for checkpoints."""
        return {"axis": self.axis, "reference": self.reference, "rows": list(self._rows)}

    @classmethod
    def from_state(cls, state: dict) -> History:
        """The History of :meth:`state` (a dict with ``axis``, ``reference`` and ``rows``)."""
        if not isinstance(state, dict):
            raise TypeError(
                f"state must be a dict from History.state(), got {type(state).__name__}"
            )
        missing = [k for k in ("axis", "reference", "rows") if k not in state]
        if missing:
            raise ValueError(f"state: missing {missing} (not a History.state() dict)")
        rows = state["rows"]
        if not isinstance(rows, (list, tuple)) or not all(isinstance(r, dict) for r in rows):
            raise ValueError("state['rows'] must be a list of record dicts")
        if rows and any(set(r) != set(rows[0]) for r in rows):
            raise ValueError("state['rows']: the records have different fields")
        h = cls(state["reference"], state["axis"])
        h._rows = list(rows)
        return h

    def plot(self, x: str = "axial_strain", y=("deviator",), *, ax=None, scale=None, **kw):
        """Plot fields ``y`` (name or names) against ``x`` on one axes; returns the axes.

        Strains are shown in %, stresses in kPa unless ``scale`` = (x factor, y factor).
        """
        import matplotlib.pyplot as plt

        ys = [y] if isinstance(y, str) else list(y)
        if ax is None:
            _, ax = plt.subplots(figsize=(5, 3.5))
        xs = self[x]
        fx, xl = (100.0, f"{x.replace('_', ' ')} [%]") if "strain" in x else (1.0, x)
        if x in UNITS and UNITS[x] == "Pa":
            fx, xl = 1e-3, f"{x} [kPa]"
        fy, yl = 1.0, ys[0] if len(ys) == 1 else ""
        if all(UNITS.get(k) == "Pa" for k in ys):
            fy, yl = 1e-3, f"{ys[0] if len(ys) == 1 else 'stress'} [kPa]"
        if scale is not None:
            fx, fy = scale
        for k in ys:
            ax.plot(fx * xs, fy * self[k], label=k, **kw)
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        if len(ys) > 1:
            ax.legend()
        return ax

    def __repr__(self) -> str:
        return f"<wetdem.History {len(self)} records, {len(self.keys())} fields>"


def inertial_number(scene, p=None, rate=None) -> float:
    r"""Inertial number :math:`I = \dot\varepsilon\, \bar d \sqrt{\rho / p}` at mean stress
    ``p`` (default: the current Love mean stress) for the strain rate ``rate`` [1/s] (default:
    the largest entry of a periodic cell's velocity gradient; NaN for walls); NaN when p <= 0.
    A given ``p`` [Pa] must be a finite number, a given ``rate`` a finite number >= 0."""
    if p is None:
        p = float(np.trace(scene.stress())) / 3.0
    else:
        p = _v.number("p", p)
    if rate is not None:
        rate = _v.positive("rate", _v.real("rate", rate), allow_zero=True)
    if rate is None:
        if not scene.periodic:
            return math.nan
        rate = float(np.max(np.abs(np.array(scene._core.velocity_gradient))))
    if not p > 0:
        return math.nan
    d = 2.0 * float(np.mean(scene.radii))
    return float(rate) * d * math.sqrt(scene.material.density / p)


def _reference(reference) -> np.ndarray:
    """A finite (3, 3) boundary matrix with det > 0 (relative to its scale)."""
    h = _v.array("reference", reference, (3, 3))
    det = float(np.linalg.det(h))
    scale = float(np.prod(np.linalg.norm(h, axis=0)))
    if not det > 1e-12 * scale:
        raise ValueError(
            "reference must be a non-degenerate, right-handed (3, 3) boundary matrix "
            f"(det > 0), got det = {det:.3g}"
        )
    return h.copy()
