r"""Micromechanics and strength analysis of (wet) granular assemblies.

Pure NumPy functions on the arrays returned by :meth:`wetdem.Scene.interactions`, plus thin
wrappers that take a :class:`wetdem.Scene` or an ``interactions()`` dict.

Conventions (as in the rest of wetdem): SI units, **compression positive** stresses and
strains. ``normal`` is the unit vector from the centre of ``i`` to the centre of ``j``; forces
are the forces on ``j``; a repulsive contact force is ``+f_n n``, a capillary (attractive)
bridge force is ``-F_cap n``. Love-Weber stress

.. math:: \sigma_{ij} = \frac1V \sum_c f^c_i\, l^c_j .

Contents

* fabric: :func:`fabric_tensor`, :func:`fabric_deviator` (seed 004 eqs. 15-17),
  :func:`force_tensor` (G^sf, eqs. 18-19), :func:`anisotropy` (a_c, a_n, a_t, a_l, seed 002),
  :func:`sff_stress` (seed 004 eq. 14), :func:`orientation_distribution`,
  :func:`plot_orientation`;
* topology: :func:`coordination`, :func:`mechanical_coordination`, :func:`floaters_fraction`,
  :func:`bonds_per_particle`;
* kinematics: :func:`normalised_normal_displacement` (seed 001 fig. 7),
  :func:`interactions_normal_displacement` (two ``interactions()`` sets);
* Scene / dict wrappers: :func:`network`, :func:`network_anisotropy`,
  :func:`scene_sff_stress` (SFF beside the Love stress), :func:`scene_coordination`;
* strength: :func:`mohr_coulomb_pq` (seed 002), :func:`mohr_coulomb_kf` (seed 004 eqs. 6, 10),
  :func:`steady_state`, :func:`peak`, :func:`bishop_chi`, :func:`chi_wang_li_yu`,
  :func:`chi_dem`, :func:`effective_stress_cohesion` (seed 002 eq. 1),
  :func:`rumpf_tensile_strength`, :func:`tensile_strength_polydisperse`,
  :func:`love_weber_mean_stress` (physics-reference §6.2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import _validate as _v

__all__ = [
    "interaction_arrays",
    "network",
    "fabric_tensor",
    "fabric_deviator",
    "force_tensor",
    "anisotropy",
    "Anisotropy",
    "scalar_anisotropy",
    "sff_stress",
    "orientation_distribution",
    "projected_orientation_distribution",
    "plot_orientation",
    "coordination",
    "mechanical_coordination",
    "thornton_mechanical_coordination",
    "floaters_fraction",
    "bonds_per_particle",
    "normalised_normal_displacement",
    "match_interactions",
    "interactions_normal_displacement",
    "MohrCoulombFit",
    "mohr_coulomb_pq",
    "mohr_coulomb_kf",
    "invariants",
    "steady_state",
    "peak",
    "bishop_chi",
    "chi_wang_li_yu",
    "chi_dem",
    "effective_stress_cohesion",
    "rumpf_tensile_strength",
    "rumpf_tensile_strength_porosity",
    "tensile_strength_polydisperse",
    "love_weber_mean_stress",
    "love_stress",
    "network_anisotropy",
    "scene_sff_stress",
    "scene_coordination",
]

_I3 = np.eye(3)


# ====================================================================== validation helpers
def _array(name, x, shape=None, *, dtype=float, finite=True, allow_empty=False):
    """Convert ``x`` to an array, checking shape (``-1`` = any length) and finiteness."""
    try:
        a = np.asarray(x, dtype=dtype)
    except (TypeError, ValueError) as exc:
        raise ValueError(
            f"{name}: cannot convert to a {np.dtype(dtype).name} array ({exc})"
        ) from exc
    if shape is not None:
        if a.ndim != len(shape) or any(s not in (-1, t) for s, t in zip(shape, a.shape)):
            want = "(" + ", ".join("n" if s == -1 else str(s) for s in shape) + ")"
            raise ValueError(f"{name}: expected shape {want}, got {a.shape}")
    if not allow_empty and a.size == 0:
        raise ValueError(f"{name}: empty array (no entries to analyse)")
    if finite and a.dtype.kind == "f" and not np.all(np.isfinite(a)):
        k = int(np.argmax(~np.isfinite(a.reshape(-1))))
        raise ValueError(f"{name}: contains NaN or inf (flat index {k})")
    return a


def _same_length(**arrays):
    lengths = {k: len(v) for k, v in arrays.items() if v is not None}
    if len(set(lengths.values())) > 1:
        desc = ", ".join(f"{k}: {n}" for k, n in lengths.items())
        raise ValueError(f"mismatched lengths ({desc})")


def _unit_normals(name, normals):
    n = _array(name, normals, (-1, 3))
    norm = np.linalg.norm(n, axis=1)
    if np.any(norm == 0):
        raise ValueError(f"{name}: contains a zero vector (row {int(np.argmax(norm == 0))})")
    return n / norm[:, None]


def _axis(axis) -> int:
    return _v.axis("axis", axis)


def _indices(name, x) -> np.ndarray:
    """A 1-D int64 array of particle indices: integers, or floats with no fraction (0.5 is
    refused, not truncated); not bools or strings."""
    try:
        raw = np.asarray(x)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: cannot convert to an index array ({exc})") from exc
    if raw.ndim != 1:
        raise ValueError(f"{name}: expected shape (n), got {raw.shape}")
    if raw.size == 0:
        return np.zeros(0, np.int64)
    if raw.dtype.kind in "iu":
        return raw.astype(np.int64)
    if raw.dtype.kind == "f":
        if not np.all(np.isfinite(raw)) or np.any(raw != np.floor(raw)):
            k = int(np.argmax(~np.isfinite(raw) | (raw != np.floor(raw))))
            raise ValueError(f"{name}: indices must be whole numbers, got {raw[k]!r} at {k}")
        return raw.astype(np.int64)
    raise ValueError(f"{name}: indices must be integers, got dtype {raw.dtype}")


def _positive(name, x, allow_zero=False):
    x = _v.real(name, x)
    if not math.isfinite(x) or x < 0 or (x == 0 and not allow_zero):
        raise ValueError(f"{name} must be {'>= 0' if allow_zero else '> 0'}, got {x}")
    return x


def _dev(a):
    return a - np.trace(a) / 3.0 * _I3


def _sym(a):
    return 0.5 * (a + a.T)


# ====================================================================== interactions access
def interaction_arrays(source) -> dict:
    """Return the ``interactions()`` dict of a Scene, or the dict itself.

    Missing wet keys (``bridge``, ``capillary_force``) are filled with "no bridge" so that dry
    scenes work unchanged.
    """
    inter = source.interactions() if hasattr(source, "interactions") else source
    if not isinstance(inter, dict):
        raise ValueError("source: expected a wetdem.Scene or an interactions() dict")
    for key in ("i", "j", "normal", "branch", "in_contact"):
        if key not in inter:
            raise ValueError(f"source: interactions dict has no {key!r} entry")
    out = dict(inter)
    p = len(np.asarray(out["i"]))
    if "bridge" not in out:
        out["bridge"] = np.zeros(p, bool)
    if "capillary_force" not in out:
        out["capillary_force"] = np.zeros(p)
    return out


def network(source, kind: str = "contact") -> dict:
    """Select one force network from a Scene or an interactions dict.

    ``kind``:

    * ``"contact"``: solid contacts (``in_contact``); force = contact force
      ``normal_force * normal + tangential_force`` (seed 002's "cont" network);
    * ``"bridge"``: liquid bridges (``bridge``); force = ``-capillary_force * normal``;
    * ``"total"``: every pair carrying a force (contact or bridge); force = ``force``.

    Returns a dict with ``i, j`` (M,), ``normal`` (M, 3) unit, ``branch`` (M, 3) [m],
    ``length`` (M,) [m], ``force`` (M, 3) [N] on j, ``fn`` (M,) signed normal component
    ``force . normal`` [N] (> 0 repulsive), ``ft`` (M, 3) tangential part [N].
    """
    inter = interaction_arrays(source)
    if kind == "contact":
        sel = np.asarray(inter["in_contact"], bool)
        n = np.asarray(inter["normal"], float)[sel]
        f = (
            np.asarray(inter["normal_force"], float)[sel, None] * n
            + np.asarray(inter["tangential_force"], float)[sel]
        )
    elif kind == "bridge":
        sel = np.asarray(inter["bridge"], bool)
        n = np.asarray(inter["normal"], float)[sel]
        f = -np.asarray(inter["capillary_force"], float)[sel, None] * n
    elif kind == "total":
        sel = np.asarray(inter["in_contact"], bool) | np.asarray(inter["bridge"], bool)
        n = np.asarray(inter["normal"], float)[sel]
        f = np.asarray(inter["force"], float)[sel]
    else:
        raise ValueError(f"kind must be 'contact', 'bridge' or 'total', got {kind!r}")
    branch = np.asarray(inter["branch"], float)[sel]
    fn = np.einsum("ij,ij->i", f, n)
    return {
        "i": np.asarray(inter["i"])[sel],
        "j": np.asarray(inter["j"])[sel],
        "normal": n,
        "branch": branch,
        "length": np.linalg.norm(branch, axis=1),
        "force": f,
        "fn": fn,
        "ft": f - fn[:, None] * n,
    }


def love_stress(force, branch, volume) -> np.ndarray:
    r"""Love-Weber stress (3, 3) [Pa], compression positive.

    .. math:: \sigma_{ij} = \frac1V \sum_c f^c_i l^c_j

    ``force`` (M, 3) [N] on j, ``branch`` (M, 3) [m] from i to j, ``volume`` [m^3].
    """
    f = _array("force", force, (-1, 3), allow_empty=True)
    b = _array("branch", branch, (-1, 3), allow_empty=True)
    _same_length(force=f, branch=b)
    return np.einsum("ci,cj->ij", f, b) / _positive("volume", volume)


# ====================================================================== fabric
def fabric_tensor(normals, weights=None) -> np.ndarray:
    r"""Second-order fabric tensor (3, 3), dimensionless, trace 1 (seed 004 eqs. 15-16).

    .. math:: N_{ij} = \frac{\sum_c w_c n^c_i n^c_j}{\sum_c w_c}

    ``normals`` (M, 3) (normalised here), optional non-negative ``weights`` (M,).
    """
    n = _unit_normals("normals", normals)
    if weights is None:
        return np.einsum("ci,cj->ij", n, n) / len(n)
    w = _array("weights", weights, (-1,))
    _same_length(normals=n, weights=w)
    if np.any(w < 0) or w.sum() <= 0:
        raise ValueError("weights must be >= 0 with a positive sum")
    return np.einsum("c,ci,cj->ij", w, n, n) / w.sum()


def fabric_deviator(normals, weights=None) -> np.ndarray:
    r"""Deviatoric fabric tensor (3, 3) (seed 004 eq. 17), equal to the contact-orientation
    anisotropy tensor a_c of the density :math:`E(n) = (1 + a^c_{ij} n_i n_j)/4\pi`.

    .. math:: D_{ij} = \frac{15}{2}\left(N_{ij} - \frac{\delta_{ij}}{3}\right)
    """
    return 7.5 * (fabric_tensor(normals, weights) - _I3 / 3.0)


def _inv_density(n, a_c, floor=0.05):
    """1 / (1 + a_c : n n), with the density floored to ``floor`` (strong anisotropy)."""
    e = 1.0 + np.einsum("ij,ci,cj->c", a_c, n, n)
    return 1.0 / np.maximum(e, floor)


def force_tensor(normals, forces, *, a_c=None) -> dict:
    r"""Contact-force moment tensor K^sf and its normalised deviator G^sf (seed 004 eqs. 18-19).

    Discrete form of eq. 18 (the directional average :math:`\langle f\rangle|_n` is estimated
    by dividing each contact by the orientation density :math:`1 + a^c : nn`):

    .. math::
        K_{ij} = \frac1{M}\sum_c \frac{f^c_i n^c_j}{1 + a^c_{kl} n^c_k n^c_l}
        \approx \frac1{4\pi}\oint \bar f_i(n) n_j\, d\Omega, \qquad
        f_0 = K_{ii}, \qquad G_{ij} = \frac{3 K_{ij}}{K_{ii}} - \delta_{ij}

    (symmetrised). ``normals`` (M, 3), ``forces`` (M, 3) [N] force on j (positive along n =
    repulsive; for the capillary network pass the attractive force, f0 is then negative).
    ``a_c`` defaults to :func:`fabric_deviator` of the normals. Returns dict ``K`` (3, 3) [N],
    ``f0`` [N], ``G`` (3, 3).
    """
    n = _unit_normals("normals", normals)
    f = _array("forces", forces, (-1, 3))
    _same_length(normals=n, forces=f)
    a_c = fabric_deviator(n) if a_c is None else _array("a_c", a_c, (3, 3))
    w = _inv_density(n, a_c)
    k = _sym(np.einsum("c,ci,cj->ij", w, f, n) / len(n))
    f0 = float(np.trace(k))
    if f0 == 0:
        raise ValueError("forces: zero mean normal force, G^sf undefined")
    return {"K": k, "f0": f0, "G": 3.0 * k / f0 - _I3}


def scalar_anisotropy(a, axis: int = 2) -> float:
    r"""Scalar measure of a deviatoric anisotropy tensor (seed 004 §5.2):

    .. math:: a = \operatorname{sign}\,\sqrt{\tfrac32 a_{ij} a_{ij}} = \sqrt{3 J_2}

    with the sign of :math:`a_{kk}` for ``axis`` k minus the mean of the two others (positive
    when the principal direction is the loading axis). For an axisymmetric tensor
    ``diag(-a/3, -a/3, 2a/3)`` (density :math:`1 + a(3\cos^2\theta - 1)/3`) this is
    ``a = a_zz - a_xx``, and then :math:`q/p \approx \frac25 \sum a` (Guo & Zhao 2013).
    """
    a = _array("a", a, (3, 3))
    axis = _axis(axis)
    d = _dev(_sym(a))
    mag = math.sqrt(1.5 * float(np.sum(d * d)))
    others = [k for k in range(3) if k != axis]
    s = d[axis, axis] - 0.5 * (d[others[0], others[0]] + d[others[1], others[1]])
    return mag if s >= 0 else -mag


@dataclass
class Anisotropy:
    """Second-order anisotropy tensors (3, 3) and scalar measures (see :func:`anisotropy`)."""

    a_c: np.ndarray
    a_n: np.ndarray
    a_t: np.ndarray
    a_l: np.ndarray
    f0: float  # mean normal force [N]
    l0: float  # mean branch length [m]
    n_contacts: int
    axis: int = 2
    scalars: dict = field(default_factory=dict)

    @property
    def sum(self) -> float:
        """a_c + a_n + a_t + a_l (scalars); q/p ~ (2/5) * sum (seed 002)."""
        return sum(self.scalars[k] for k in ("a_c", "a_n", "a_t", "a_l"))

    @property
    def q_over_p(self) -> float:
        """Prediction (2/5)(a_c + a_n + a_t + a_l) of q/p (seed 002, §6.6)."""
        return 0.4 * self.sum

    def stress_estimate(self, contacts_per_volume: float) -> np.ndarray:
        r"""Stress (3, 3) from the anisotropies, first order:
        :math:`\sigma \approx \frac{M l_0 f_0}{3V}[\delta + \frac25 (a_c+a_n+a_t+a_l)]`;
        pass ``M / V`` (contacts per volume [1/m^3])."""
        a = self.a_c + self.a_n + self.a_t + self.a_l
        return contacts_per_volume * self.l0 * self.f0 / 3.0 * (_I3 + 0.4 * a)


def anisotropy(normals, forces, branch=None, *, axis: int = 2) -> Anisotropy:
    r"""Contact-orientation, normal-force, tangential-force and branch-length anisotropies
    (seed 002 fig. 4; Ouadfel & Rothenburg 2001, Guo & Zhao 2013 3D tensorial forms).

    Directional densities (second order):

    .. math::
        E(n) = \frac{1 + a^c_{ij} n_i n_j}{4\pi}, \quad
        \bar f_n(n) = f_0 (1 + a^n_{ij} n_i n_j), \quad
        \bar l(n) = l_0 (1 + a^l_{ij} n_i n_j), \\
        \bar f_t(n) = \tfrac23 f_0 \left(a^t_{ij} n_j - a^t_{kl} n_k n_l\, n_i\right)

    estimated by

    .. math::
        a^c = \tfrac{15}{2}\,\mathrm{dev}\, \langle n n\rangle, \quad
        F^n_{ij} = \Big\langle \frac{f_n n_i n_j}{1 + a^c:nn} \Big\rangle, \;
        f_0 = F^n_{kk}, \; a^n = \tfrac{15}{2} \frac{\mathrm{dev}F^n}{f_0}, \\
        F^t_{ij} = \Big\langle \frac{f_{t,i} n_j}{1 + a^c:nn} \Big\rangle, \;
        a^t = \tfrac{15}{2} \frac{\mathrm{sym}F^t}{f_0}, \quad
        L_{ij} = \Big\langle \frac{l n_i n_j}{1 + a^c:nn} \Big\rangle, \;
        a^l = \tfrac{15}{2} \frac{\mathrm{dev}L}{L_{kk}} .

    The tangential normalisation (the 2/3 in :math:`\bar f_t`) is chosen so that, to first
    order, :math:`\sigma = \frac{M l_0 f_0}{3V}[\delta + \frac25(a^c+a^n+a^t+a^l)]` and
    ``q/p ~ (2/5)(a_c + a_n + a_t + a_l)`` as written in seed 002; the Ouadfel-Rothenburg /
    Guo-Zhao parameter (``q/p ~ (2/5)(a_c + a_n + 3/2 a_t)``, physics-reference §6.6) is
    ``2/3`` of this ``a_t``.

    Parameters
    ----------
    normals : (M, 3) unit normals (normalised here); ``forces`` : (M, 3) [N] force on j
        (normal part ``f . n``, positive = compressive); ``branch`` : (M, 3) [m] or (M,)
        lengths, optional (a_l = 0 and l0 = nan if omitted); ``axis`` : loading axis for the
        signed scalars.

    Returns an :class:`Anisotropy` with tensors (3, 3) and ``scalars`` (signed
    :func:`scalar_anisotropy` of each).
    """
    axis = _axis(axis)
    n = _unit_normals("normals", normals)
    f = _array("forces", forces, (-1, 3))
    _same_length(normals=n, forces=f)
    m = len(n)
    a_c = fabric_deviator(n)
    w = _inv_density(n, a_c)
    fn = np.einsum("ci,ci->c", f, n)
    ft = f - fn[:, None] * n
    fnt = np.einsum("c,c,ci,cj->ij", w, fn, n, n) / m
    f0 = float(np.trace(fnt))
    if f0 == 0:
        raise ValueError("forces: zero mean normal force, force anisotropies undefined")
    a_n = 7.5 * _dev(fnt) / f0
    ftt = _sym(np.einsum("c,ci,cj->ij", w, ft, n) / m)
    a_t = 7.5 * _dev(ftt) / f0
    if branch is None:
        a_l, l0 = np.zeros((3, 3)), float("nan")
    else:
        b = np.asarray(branch, float)
        if b.ndim == 2:
            b = np.linalg.norm(_array("branch", b, (-1, 3)), axis=1)
        b = _array("branch", b, (-1,))
        _same_length(normals=n, branch=b)
        lt = np.einsum("c,c,ci,cj->ij", w, b, n, n) / m
        l0 = float(np.trace(lt))
        a_l = 7.5 * _dev(lt) / l0
    out = Anisotropy(a_c, a_n, a_t, a_l, f0, l0, m, axis)
    out.scalars = {k: scalar_anisotropy(getattr(out, k), axis) for k in ("a_c", "a_n", "a_t")}
    out.scalars["a_l"] = scalar_anisotropy(a_l, axis)
    return out


def network_anisotropy(source, kind: str = "contact", *, axis: int = 2) -> Anisotropy:
    """:func:`anisotropy` of one network (:func:`network`) of a Scene / interactions dict."""
    axis = _axis(axis)
    net = network(source, kind)
    if len(net["normal"]) == 0:
        raise ValueError(f"source: the {kind!r} network is empty")
    return anisotropy(net["normal"], net["force"], net["branch"], axis=axis)


def sff_stress(
    volume,
    n_particles,
    mean_radius,
    *,
    contact_normals=None,
    contact_forces=None,
    bridge_normals=None,
    bridge_forces=None,
    contact_length=None,
    bridge_length=None,
) -> dict:
    r"""Stress-force-fabric reconstruction of the stress (seed 004 eq. 14), compression +.

    .. math::
        \sigma_{ij} = \frac{N\bar R}{3V}\Big[\omega_s f_{c0}\big(\delta_{ij} + G^{sf}_{ij}
          + \tfrac25 D^s_{ij} + \tfrac25 D^s_{im}G^{sf}_{jm}\big)
          + \omega_w f_{w0}\big(\delta_{ij} + \tfrac25 D^w_{ij}\big)\Big]

    with :math:`\omega = 2M/N` the coordination numbers, D from :func:`fabric_deviator`, G and
    f0 from :func:`force_tensor` (``f_w0 < 0``: bridges are attractive, so the capillary term
    is tensile). Seed 004 takes every branch length as :math:`2\bar R`; passing
    ``contact_length`` / ``bridge_length`` [m] replaces :math:`2\bar R` by that mean branch
    length for the respective network (better for polydisperse or distant bridges).

    Parameters: ``volume`` [m^3]; ``n_particles`` N; ``mean_radius`` [m];
    ``contact_normals``/``contact_forces`` (Ms, 3) (contact force on j [N]);
    ``bridge_normals``/``bridge_forces`` (Mw, 3) (capillary force on j, i.e.
    ``-F_cap n`` [N]). Either network may be omitted.

    Returns dict ``total``, ``contact``, ``capillary`` (3, 3) [Pa].
    """
    vol = _positive("volume", volume)
    npart = _n_particles(n_particles)
    rbar = _positive("mean_radius", mean_radius)
    out = {"contact": np.zeros((3, 3)), "capillary": np.zeros((3, 3))}
    if contact_normals is not None:
        ns = _unit_normals("contact_normals", contact_normals)
        d = fabric_deviator(ns)
        ft = force_tensor(ns, contact_forces, a_c=d)
        g = ft["G"]
        half_l = (
            rbar if contact_length is None else 0.5 * _positive("contact_length", contact_length)
        )
        omega = 2.0 * len(ns) / npart
        bracket = _I3 + g + 0.4 * d + 0.4 * d @ g.T
        out["contact"] = npart * half_l / (3 * vol) * omega * ft["f0"] * _sym(bracket)
    if bridge_normals is not None:
        nw = _unit_normals("bridge_normals", bridge_normals)
        d = fabric_deviator(nw)
        fw = force_tensor(nw, bridge_forces, a_c=d)
        half_l = rbar if bridge_length is None else 0.5 * _positive("bridge_length", bridge_length)
        omega = 2.0 * len(nw) / npart
        out["capillary"] = npart * half_l / (3 * vol) * omega * fw["f0"] * (_I3 + 0.4 * d)
    out["total"] = out["contact"] + out["capillary"]
    return out


def scene_sff_stress(scene, *, use_branch_length: bool = True) -> dict:
    """:func:`sff_stress` of a Scene (contact and bridge networks), with the measured Love
    stress beside it (``love_total``, ``love_contact``, ``love_capillary``) and the relative
    error of the deviator ``q`` and of ``p`` (``err_p``, ``err_q``, on the total)."""
    inter = interaction_arrays(scene)
    c = network(inter, "contact")
    b = network(inter, "bridge")
    kw = {}
    if len(c["normal"]):
        kw.update(contact_normals=c["normal"], contact_forces=c["force"])
        if use_branch_length:
            kw["contact_length"] = float(np.mean(c["length"]))
    if len(b["normal"]) and np.any(b["fn"] != 0):
        kw.update(bridge_normals=b["normal"], bridge_forces=b["force"])
        if use_branch_length:
            kw["bridge_length"] = float(np.mean(b["length"]))
    radii = np.asarray(scene.radii)
    out = sff_stress(scene.volume, len(radii), float(np.mean(radii)), **kw)
    for part in ("total", "contact", "capillary"):
        out["love_" + part] = np.asarray(scene.stress(part))
    p_s, q_s = invariants(out["total"])
    p_l, q_l = invariants(out["love_total"])
    out["err_p"] = (p_s - p_l) / abs(p_l)
    out["err_q"] = (q_s - q_l) / abs(q_l) if q_l != 0 else float("nan")
    return out


# ====================================================================== orientation
def _polar_angle(normals, axis):
    n = _unit_normals("normals", normals)
    axis = _axis(axis)
    return np.arccos(np.clip(np.abs(n[:, axis]), 0.0, 1.0))


def orientation_distribution(normals, *, axis: int = 2, bins: int = 18):
    r"""Orientation density P(n) versus the angle theta from ``axis`` (seed 001 fig. 6).

    Normals are unoriented (n and -n identical), so theta is folded into [0, pi/2]. Each bin
    count is divided by its solid angle and normalised so that an isotropic set gives
    :math:`P = 1` (i.e. returns :math:`4\pi E(\theta)`):

    .. math:: P_k = \frac{N_k}{M} \frac{1}{\cos\theta_k - \cos\theta_{k+1}}

    Returns ``(centres, density, edges)`` [rad], (bins,), (bins + 1,).
    """
    theta = _polar_angle(normals, axis)
    bins = _v.whole("bins", bins, minimum=1)
    edges = np.linspace(0.0, 0.5 * np.pi, bins + 1)
    counts, _ = np.histogram(theta, edges)
    omega = np.cos(edges[:-1]) - np.cos(edges[1:])
    return 0.5 * (edges[1:] + edges[:-1]), counts / (len(theta) * omega), edges


def projected_orientation_distribution(normals, *, plane=(0, 2), bins: int = 36):
    """2D projection: histogram of the in-plane angle ``atan2(n[plane[1]], n[plane[0]])`` of
    the normals projected on ``plane`` (components; default x-z), over [0, 2 pi), both n and
    -n counted. Normalised to mean 1. Returns ``(centres, density, edges)``."""
    n = _unit_normals("normals", normals)
    try:
        a, b = plane
        a, b = _v.axis("plane", a), _v.axis("plane", b)
    except (TypeError, ValueError):
        raise ValueError(f"plane must be two distinct axes in 0..2, got {plane!r}") from None
    if a == b:
        raise ValueError(f"plane must be two distinct axes in 0..2, got {plane!r}")
    bins = _v.whole("bins", bins, minimum=1)
    ang = np.arctan2(n[:, b], n[:, a]) % (2 * np.pi)
    ang = np.concatenate([ang, (ang + np.pi) % (2 * np.pi)])
    edges = np.linspace(0.0, 2 * np.pi, bins + 1)
    counts, _ = np.histogram(ang, edges)
    return 0.5 * (edges[1:] + edges[:-1]), counts * bins / len(ang), edges


def plot_orientation(normals_sets, *, labels=None, axis: int = 2, bins: int = 18, ax=None):
    """Polar plot of :func:`orientation_distribution` (seed 001 fig. 6): theta measured from
    the ``axis`` direction (drawn vertical), mirrored to the four quadrants.

    ``normals_sets``: one (M, 3) array or a list of them (e.g. contacts and bridges).
    Returns the matplotlib polar Axes.
    """
    import matplotlib.pyplot as plt

    if isinstance(normals_sets, np.ndarray) and normals_sets.ndim == 2:
        normals_sets = [normals_sets]
    labels = labels or [None] * len(normals_sets)
    if len(labels) != len(normals_sets):
        raise ValueError("labels: one label per normals set")
    if ax is None:
        _, ax = plt.subplots(subplot_kw={"projection": "polar"})
    for normals, label in zip(normals_sets, labels):
        c, p, _ = orientation_distribution(normals, axis=axis, bins=bins)
        th = np.concatenate([c, np.pi - c[::-1], np.pi + c, 2 * np.pi - c[::-1]])
        pp = np.concatenate([p, p[::-1], p, p[::-1]])
        ax.plot(np.append(th, th[0]), np.append(pp, pp[0]), label=label)
    ax.set_theta_zero_location("N")
    ax.set_title(f"P(n), angle from axis {axis}")
    if any(lab is not None for lab in labels):
        ax.legend(loc="lower right")
    return ax


# ====================================================================== topology
def _pairs(i, j, n_particles):
    i = _indices("i", i)
    j = _indices("j", j)
    _same_length(i=i, j=j)
    n = _n_particles(n_particles)
    if len(i) and (min(i.min(), j.min()) < 0 or max(i.max(), j.max()) >= n):
        raise ValueError(f"i, j: indices outside 0..{n - 1}")
    return i, j, n


def _n_particles(n_particles) -> int:
    try:
        return _v.whole("n_particles", n_particles, minimum=1)
    except ValueError:
        raise ValueError(f"n_particles must be > 0 (a whole number), got {n_particles!r}") from None


def bonds_per_particle(i, j, n_particles) -> np.ndarray:
    """(N,) int number of pairs (contacts or bridges) each particle is part of."""
    i, j, n = _pairs(i, j, n_particles)
    return np.bincount(i, minlength=n) + np.bincount(j, minlength=n)


def coordination(i, j, n_particles, *, distribution: bool = False):
    r"""Mean coordination :math:`Z = 2M/N` of a pair set (solid contacts, or bridges for the
    bridge coordination omega_w of seed 004).

    With ``distribution=True`` also return ``(k, P(k))``: the probability that a particle has
    k pairs, k = 0..max (seed 004 figs. 8, 18).
    """
    distribution = _v.flag("distribution", distribution)
    counts = bonds_per_particle(i, j, n_particles)
    z = 2.0 * len(np.asarray(i)) / len(counts)
    if not distribution:
        return z
    pk = np.bincount(counts) / len(counts)
    return z, np.arange(len(pk)), pk


def mechanical_coordination(i, j, n_particles, *, min_contacts: int = 2) -> dict:
    r"""Mechanical coordination number with rattlers removed iteratively.

    Definition used: a rattler is a particle with fewer than ``min_contacts`` contacts
    (default 2: it cannot be in force balance under non-zero forces) *counting only contacts
    with non-rattlers*; rattlers are removed repeatedly until none is left (Thornton 2000;
    Kruyt & Rothenburg). Then

    .. math:: Z_m = \frac{2 M_r}{N - N_{rattlers}}

    with :math:`M_r` the contacts between remaining particles. Some 3D frictionless studies use
    ``min_contacts = 4``.

    Returns dict ``z``, ``rattlers`` (N,) bool, ``n_rattlers``, ``rattler_fraction``,
    ``n_contacts`` (remaining).
    """
    i, j, n = _pairs(i, j, n_particles)
    min_contacts = _v.whole("min_contacts", min_contacts, minimum=1)
    alive = np.ones(n, bool)
    keep = np.ones(len(i), bool)
    while True:
        deg = np.bincount(i[keep], minlength=n) + np.bincount(j[keep], minlength=n)
        rattle = alive & (deg < min_contacts)
        if not rattle.any():
            break
        alive &= ~rattle
        keep &= alive[i] & alive[j]
    n_alive = int(alive.sum())
    m = int(keep.sum())
    return {
        "z": 2.0 * m / n_alive if n_alive else 0.0,
        "rattlers": ~alive,
        "n_rattlers": n - n_alive,
        "rattler_fraction": (n - n_alive) / n,
        "n_contacts": m,
    }


def thornton_mechanical_coordination(i, j, n_particles) -> float:
    r"""Thornton's (2000) one-pass mechanical coordination number
    :math:`Z_m = (2M - N_1)/(N - N_0 - N_1)`, N_0 / N_1 the particles with 0 / 1 contact."""
    counts = bonds_per_particle(i, j, n_particles)
    n0, n1 = int(np.sum(counts == 0)), int(np.sum(counts == 1))
    return (2.0 * len(np.asarray(i)) - n1) / (len(counts) - n0 - n1)


def floaters_fraction(i, j, n_particles, *, min_contacts: int = 1) -> float:
    """Fraction P0 of floaters (seed 002 fig. 5; seed 004 fig. 18 "0 coordination"):
    particles with fewer than ``min_contacts`` solid contacts (default 1: no contact at all).
    Pass the solid-contact pairs."""
    min_contacts = _v.whole("min_contacts", min_contacts, minimum=1)
    counts = bonds_per_particle(i, j, n_particles)
    return float(np.mean(counts < min_contacts))


def scene_coordination(scene) -> dict:
    """Solid, bridge and mechanical coordination, floaters and bridge distribution of a Scene.

    Keys: ``z_contact``, ``z_bridge``, ``z_mechanical`` (iterative, < 2 contacts),
    ``rattler_fraction``, ``floaters`` (P0, no solid contact), ``bridges_k``,
    ``bridges_pk`` (distribution of bridges per particle), ``contacts_k``, ``contacts_pk``.
    """
    inter = interaction_arrays(scene)
    n = scene.n if hasattr(scene, "n") else len(scene.radii)
    c = np.asarray(inter["in_contact"], bool)
    b = np.asarray(inter["bridge"], bool)
    i, j = np.asarray(inter["i"]), np.asarray(inter["j"])
    zc, kc, pc = coordination(i[c], j[c], n, distribution=True)
    zb, kb, pb = coordination(i[b], j[b], n, distribution=True)
    mech = mechanical_coordination(i[c], j[c], n)
    return {
        "z_contact": zc,
        "z_bridge": zb,
        "z_mechanical": mech["z"],
        "rattler_fraction": mech["rattler_fraction"],
        "floaters": floaters_fraction(i[c], j[c], n),
        "contacts_k": kc,
        "contacts_pk": pc,
        "bridges_k": kb,
        "bridges_pk": pb,
    }


# ====================================================================== kinematics
def match_interactions(inter_a, inter_b, *, kind: str = "contact"):
    """Pairs present in both interaction sets (same ``i``, ``j``, ``image``), selected in
    state ``a`` by ``kind`` ("contact", "bridge" or "all"). Returns index arrays
    ``(rows_a, rows_b)``."""
    a, b = interaction_arrays(inter_a), interaction_arrays(inter_b)

    def keys(d):
        img = np.asarray(d.get("image", np.zeros((len(d["i"]), 3))), np.int64).reshape(-1, 3)
        return np.column_stack([np.asarray(d["i"], np.int64), np.asarray(d["j"], np.int64), img])

    if kind == "contact":
        sel = np.asarray(a["in_contact"], bool)
    elif kind == "bridge":
        sel = np.asarray(a["bridge"], bool)
    elif kind == "all":
        sel = np.ones(len(a["i"]), bool)
    else:
        raise ValueError(f"kind must be 'contact', 'bridge' or 'all', got {kind!r}")
    ka, kb = keys(a), keys(b)
    index_b = {tuple(r): k for k, r in enumerate(kb.tolist())}
    rows_a, rows_b = [], []
    for k in np.flatnonzero(sel):
        m = index_b.get(tuple(ka[k].tolist()))
        if m is not None:
            rows_a.append(k)
            rows_b.append(m)
    return np.asarray(rows_a, np.int64), np.asarray(rows_b, np.int64)


def normalised_normal_displacement(branch_a, branch_b, strain, *, min_affine=0.0):
    r"""Normalised normal contact displacement between two states (seed 001 fig. 7).

    .. math::
        dU_n = |l^a| - |l^b| \;(\text{approach} > 0), \qquad
        dU_n^* = \frac{dU_n}{\varepsilon_{ij} l^a_i n^a_j}

    with :math:`\varepsilon` the macroscopic strain increment (3, 3), compression positive, l
    the branch vector and n = l/|l| in the first state. An affine deformation gives
    :math:`dU_n^* = 1` (to first order) for every contact. Pairs whose affine value
    :math:`|\varepsilon : l n|` is <= ``min_affine`` [m] are returned as NaN.

    ``branch_a``, ``branch_b`` (M, 3) [m] matched rows (see :func:`match_interactions`).
    Returns (M,) dimensionless.
    """
    la = _array("branch_a", branch_a, (-1, 3))
    lb = _array("branch_b", branch_b, (-1, 3))
    _same_length(branch_a=la, branch_b=lb)
    eps = _array("strain", strain, (3, 3))
    len_a = np.linalg.norm(la, axis=1)
    na = la / len_a[:, None]
    du = len_a - np.linalg.norm(lb, axis=1)
    affine = np.einsum("ij,ci,cj->c", eps, la, na)
    min_affine = _positive("min_affine", min_affine, allow_zero=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = du / affine
    out[np.abs(affine) <= min_affine] = np.nan
    return out


def interactions_normal_displacement(inter_a, inter_b, strain, *, kind="contact", rel_min=1e-2):
    r"""dUn* (:func:`normalised_normal_displacement`) of the pairs present in both interaction
    sets (matched by :func:`match_interactions`, selected by ``kind`` in state ``a``), for the
    macroscopic strain increment ``strain`` (3, 3) between them, compression positive (e.g.
    :math:`-(\mathrm{sym}(H_b H_a^{-1}) - I)` from two periodic cell matrices). Pairs with
    :math:`|\varepsilon : l n| < ` ``rel_min`` :math:`\|\varepsilon\|_{max} |l|` are dropped
    (``rel_min`` >= 0; ``strain`` finite and not all zero).

    Returns ``(dun, rows_a)``: (K,) values and their rows in ``inter_a``.
    """
    rel_min = _positive("rel_min", rel_min, allow_zero=True)
    ra, rb = match_interactions(inter_a, inter_b, kind=kind)
    if len(ra) == 0:
        raise ValueError("inter_b: no pair of inter_a is present in inter_b")
    la = np.asarray(inter_a["branch"], float)[ra]
    lb = np.asarray(inter_b["branch"], float)[rb]
    eps = _array("strain", strain, (3, 3))
    if not np.any(eps):
        raise ValueError("strain: a zero strain increment has no affine displacement (dUn*)")
    d = normalised_normal_displacement(la, lb, eps)
    small = np.abs(np.einsum("ij,ci,cj->c", eps, la, la)) / np.linalg.norm(la, axis=1)
    keep = np.isfinite(d) & (small >= rel_min * np.abs(eps).max() * np.linalg.norm(la, axis=1))
    return d[keep], ra[keep]


# ====================================================================== strength
def invariants(stress) -> tuple[float, float]:
    r"""(p, q) of a stress (3, 3): :math:`p = \mathrm{tr}\,\sigma/3`,
    :math:`q = \sqrt{\tfrac32 s:s}` (= sigma1 - sigma3 in axisymmetric compression)."""
    s = _sym(_array("stress", stress, (3, 3)))
    d = _dev(s)
    return float(np.trace(s) / 3.0), float(math.sqrt(1.5 * np.sum(d * d)))


def capillary_anisotropy(stress_capillary, axis: int = 2) -> float:
    r"""Seed 000's anisotropy measure of the capillary stress,

    .. math:: \Psi = 2\,\frac{\sigma_1^{cap} - \sigma_2^{cap}}{\sigma_1^{cap} + \sigma_2^{cap}}

    with :math:`\sigma_1^{cap}` the component along ``axis`` (the axial direction of a triaxial
    test) and :math:`\sigma_2^{cap}` the mean of the two lateral ones. 0 for a spherical
    (Bishop-like, :math:`\chi s\,\mathbf I`) capillary stress. (3, 3) input [Pa], either sign
    convention (the ratio does not depend on it).
    """
    s = _sym(_array("stress_capillary", stress_capillary, (3, 3)))
    axis = _axis(axis)
    lat = [k for k in range(3) if k != axis]
    s1, s2 = s[axis, axis], 0.5 * (s[lat[0], lat[0]] + s[lat[1], lat[1]])
    if s1 + s2 == 0:
        raise ValueError("stress_capillary: sigma1 + sigma2 = 0, Psi is undefined")
    return float(2.0 * (s1 - s2) / (s1 + s2))


@dataclass
class MohrCoulombFit:
    """Result of a Mohr-Coulomb fit.

    ``phi`` friction angle [rad], ``c`` cohesion [Pa], ``slope`` / ``intercept`` of the fitted
    line (mu and C [Pa] for p-q; tan(alpha) and a [Pa] for the K_f line), ``r2`` coefficient
    of determination, ``residuals`` (n,) [Pa], ``rms`` [Pa], ``n_points``.
    """

    phi: float
    c: float
    slope: float
    intercept: float
    r2: float
    residuals: np.ndarray
    rms: float
    n_points: int
    method: str

    @property
    def phi_deg(self) -> float:
        return math.degrees(self.phi)


def _line_fit(x, y, xname, yname):
    x = _array(xname, x, (-1,))
    y = _array(yname, y, (-1,))
    _same_length(**{xname: x, yname: y})
    if len(x) < 2 or np.ptp(x) <= 1e-12 * max(np.max(np.abs(x)), 1e-300):
        raise ValueError(
            f"{xname}: a Mohr-Coulomb fit needs at least two distinct confinements, got "
            f"{len(np.unique(x))} distinct value(s)"
        )
    a = np.column_stack([x, np.ones_like(x)])
    (slope, icpt), *_ = np.linalg.lstsq(a, y, rcond=None)
    res = y - (slope * x + icpt)
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - float(np.sum(res**2)) / ss_tot if ss_tot > 0 else float("nan")
    return float(slope), float(icpt), res, r2


def mohr_coulomb_pq(p, q) -> MohrCoulombFit:
    r"""Mohr-Coulomb fit in the p-q plane for triaxial compression (seed 002).

    Least squares :math:`q = \mu p + C`, then

    .. math::
        \sin\phi = \frac{3\mu}{6 + \mu}, \qquad c = \frac{C (3 - \sin\phi)}{6\cos\phi}

    (inverse of :math:`\mu = 6\sin\phi/(3-\sin\phi)`, :math:`C = 6c\cos\phi/(3-\sin\phi)`).
    ``p``, ``q`` (n,) [Pa], n >= 2 with distinct p; compression positive.
    """
    mu, big_c, res, r2 = _line_fit(p, q, "p", "q")
    if not 0 < mu < 3:
        raise ValueError(f"q: fitted slope mu = {mu:.4g} outside (0, 3), no friction angle")
    s = 3 * mu / (6 + mu)
    phi = math.asin(s)
    c = big_c * (3 - s) / (6 * math.cos(phi))
    rms = float(np.sqrt(np.mean(res**2)))
    return MohrCoulombFit(phi, c, mu, big_c, r2, res, rms, len(res), "p-q")


def mohr_coulomb_kf(sigma1, sigma3) -> MohrCoulombFit:
    r"""Mohr-Coulomb fit by the K_f line (seed 004 eqs. 6, 10; physics-reference §6.7).

    With :math:`s = (\sigma_1+\sigma_3)/2`, :math:`t = (\sigma_1-\sigma_3)/2`, least squares
    :math:`t = a + s \tan\alpha`, then :math:`\sin\phi = \tan\alpha`, :math:`c = a/\cos\phi`.
    ``sigma1``, ``sigma3`` (n,) [Pa] major / minor principal stresses at failure.
    """
    s1 = _array("sigma1", sigma1, (-1,))
    s3 = _array("sigma3", sigma3, (-1,))
    _same_length(sigma1=s1, sigma3=s3)
    if len(s3) < 2 or np.ptp(s3) <= 1e-12 * max(np.max(np.abs(s3)), 1e-300):
        raise ValueError(
            f"sigma3: a Mohr-Coulomb fit needs at least two distinct confinements, got "
            f"{len(np.unique(s3))} distinct value(s)"
        )
    tan_a, a, res, r2 = _line_fit(0.5 * (s1 + s3), 0.5 * (s1 - s3), "s", "t")
    if not 0 < tan_a < 1:
        raise ValueError(f"sigma1: K_f slope tan(alpha) = {tan_a:.4g} outside (0, 1)")
    phi = math.asin(tan_a)
    rms = float(np.sqrt(np.mean(res**2)))
    return MohrCoulombFit(phi, a / math.cos(phi), tan_a, a, r2, res, rms, len(res), "K_f")


def _series(strain, values):
    e = _array("strain", strain, (-1,))
    vals = _array("values", values, None, allow_empty=True)
    if vals.ndim == 0 or vals.shape[0] != len(e):
        raise ValueError(
            f"values: first dimension {vals.shape[:1]} does not match strain ({len(e)})"
        )
    if not np.all(np.isfinite(vals)):
        raise ValueError("values: contains NaN or inf")
    return e, vals


def steady_state(strain, values, window=(0.35, 0.5)):
    """Mean and standard deviation of ``values`` over the strain ``window`` (inclusive),
    e.g. axial strain 0.35-0.5 as in seed 002. ``values`` (n,) or (n, ...) (stress tensors).
    ``window`` is a (low, high) pair of finite numbers. Returns ``(mean, std, count)``."""
    e, vals = _series(strain, values)
    try:
        if isinstance(window, (str, bytes)) or len(window) != 2:
            raise ValueError
        lo, hi = _v.number("window", window[0]), _v.number("window", window[1])
    except (TypeError, ValueError):
        raise ValueError(
            f"window must be a (low, high) pair of finite strains, got {window!r}"
        ) from None
    sel = (e >= lo) & (e <= hi)
    if not sel.any():
        raise ValueError(f"window: no sample with strain in [{lo}, {hi}]")
    return vals[sel].mean(axis=0), vals[sel].std(axis=0), int(sel.sum())


def peak(strain, values, key=None):
    """Peak state: ``(strain_at_peak, value_at_peak, index)`` of the maximum of ``key(values)``
    (default: the values themselves, which must then be 1-D), e.g. key = q/p."""
    e, vals = _series(strain, values)
    k = vals if key is None else np.asarray(key(vals), float)
    if k.ndim != 1:
        raise ValueError("values: pass 1-D values or a key returning one number per sample")
    idx = int(np.argmax(k))
    return float(e[idx]), vals[idx], idx


def bishop_chi(cohesion, suction, phi):
    r"""Bishop's effective-stress parameter back-calculated from the apparent cohesion
    (seed 004 eq. 9 with c' = 0): :math:`\chi = c / (s \tan\phi)`.

    ``cohesion`` [Pa], ``suction`` s = u_a - u_w [Pa] > 0, ``phi`` [rad]."""
    s = np.asarray(_array("suction", suction, None), float)
    if np.any(s <= 0):
        raise ValueError("suction must be > 0")
    c = _array("cohesion", cohesion, None)
    ph = _array("phi", phi, None)
    if np.any((ph <= 0) | (ph >= np.pi / 2)):
        raise ValueError("phi must be in (0, pi/2) [rad]")
    return c / (s * np.tan(ph))


def chi_wang_li_yu(saturation):
    r"""Seed 004 eq. 12 fit :math:`\chi = 100 S_r^3 - 22 S_r^2 + 5.6 S_r`.

    Only meaningful in the pendular range :math:`S_r \lesssim 0.15`: it increases without
    bound and reaches chi = 1 at Sr ~ 0.196 (physics-reference §6.5). Values are returned for
    any Sr in [0, 1]; do not use them beyond ~0.15."""
    sr = _array("saturation", saturation, None)
    if np.any((sr < 0) | (sr > 1)):
        raise ValueError("saturation must be in [0, 1]")
    return 100.0 * sr**3 - 22.0 * sr**2 + 5.6 * sr


def chi_dem(p_cap, suction):
    r"""DEM estimate of Bishop's chi (physics-reference §6.5):
    :math:`\chi_{DEM} = -p^{cap}/s`, p_cap the mean capillary Love stress, compression
    positive (so p_cap < 0 for attractive bridges and chi > 0); with tension-positive
    p_cap (YADE, §6.1) this is the ``p_cap / s`` of the reference."""
    s = _array("suction", suction, None)
    if np.any(s <= 0):
        raise ValueError("suction must be > 0")
    return -_array("p_cap", p_cap, None) / s


def effective_stress_cohesion(q_cap, p_cap, mu_dry):
    r"""Cohesion predicted by the effective-stress assumption, seed 002 eq. (1):

    .. math:: \frac{c}{\tan\phi_{dry}} = \frac{q^{cap}}{\mu^{dry}} - p^{cap}

    returns :math:`c` [Pa] with :math:`\tan\phi_{dry}` from :math:`\mu^{dry} = q/p` of the dry
    material at failure via :math:`\sin\phi = 3\mu/(6+\mu)` (p-q Mohr-Coulomb, seed 002).
    ``q_cap`` signed (sigma1 - sigma3 of the capillary stress, axial minus lateral) and
    ``p_cap`` [Pa], compression positive (p_cap < 0 for attractive bridges).
    """
    mu_a = _array("mu_dry", mu_dry, None)
    if mu_a.ndim != 0:
        raise ValueError(f"mu_dry must be a scalar, got shape {mu_a.shape}")
    mu = float(mu_a)
    if not 0 < mu < 3:
        raise ValueError(f"mu_dry must be in (0, 3), got {mu}")
    phi = math.asin(3 * mu / (6 + mu))
    q = _array("q_cap", q_cap, None)
    p = _array("p_cap", p_cap, None)
    return math.tan(phi) * (q / mu - p)


def _bond_force_and_diameter(force, diameter):
    """The Rumpf forms' bond force F >= 0 [N] and grain diameter d > 0 [m], validated."""
    f = _array("force", force, None)
    if np.any(f < 0):
        raise ValueError("force must be >= 0 (the bond's tensile force magnitude [N])")
    d = _array("diameter", diameter, None)
    if np.any(d <= 0):
        raise ValueError("diameter must be > 0")
    return f, d


def rumpf_tensile_strength(solid_fraction, coordination, force, diameter):
    r"""Rumpf (1962) tensile strength of a monodisperse bonded packing (physics-ref §6.2):

    .. math:: \sigma_t = \frac{\phi Z F}{\pi d^2}

    ``solid_fraction`` phi = 1 - porosity, ``coordination`` Z (bonds per particle),
    ``force`` F [N] per bond, ``diameter`` d [m]; phi in (0, 1), Z >= 0, F >= 0 (the bond's
    tensile force magnitude), d > 0, all finite. Returns [Pa] (tension positive). Equals the
    mean Love-Weber stress of the bonds (:func:`love_weber_mean_stress`) when all bonds are at
    contact with branch length d."""
    phi = _array("solid_fraction", solid_fraction, None)
    if np.any((phi <= 0) | (phi >= 1)):
        raise ValueError("solid_fraction must be in (0, 1)")
    z = _array("coordination", coordination, None)
    if np.any(z < 0):
        raise ValueError("coordination must be >= 0")
    f, d = _bond_force_and_diameter(force, diameter)
    return phi * z * f / (np.pi * d**2)


def rumpf_tensile_strength_porosity(porosity, force, diameter):
    r"""Rumpf's short form with :math:`Z\varepsilon \approx \pi`:
    :math:`\sigma_t \approx \frac{1-\varepsilon}{\varepsilon} \frac{F}{d^2}` [Pa];
    porosity in (0, 1), force F >= 0 [N], diameter d > 0 [m], all finite."""
    e = _array("porosity", porosity, None)
    if np.any((e <= 0) | (e >= 1)):
        raise ValueError("porosity must be in (0, 1)")
    f, d = _bond_force_and_diameter(force, diameter)
    return (1 - e) / e * f / d**2


def tensile_strength_polydisperse(
    radii, i, j, *, solid_fraction, kappa=None, force=None, length=None
):
    r"""Polydisperse (Love-Weber) generalisation of Rumpf's tensile strength
    (physics-reference §6.2), isotropic bond network, tension positive [Pa]:

    .. math::
        \sigma_t = \frac{\phi Z}{8\pi} \frac{\langle F_b L_b\rangle_{bonds}}{\langle R^3
        \rangle_{particles}}, \qquad Z = \frac{2 N_b}{N}

    With ``kappa`` [N/m] the bond force is :math:`F_b = \kappa\sqrt{R_i R_j}` and
    :math:`L_b = R_i + R_j` (bonds at contact), giving
    :math:`\frac{\phi Z\kappa}{8\pi}\langle\sqrt{R_iR_j}(R_i+R_j)\rangle/\langle R^3\rangle`
    (-> :math:`\phi Z\kappa/(4\pi R)` = Rumpf when monodisperse). Otherwise pass the bond
    ``force`` (Nb,) [N] and optionally ``length`` (Nb,) [m] (default R_i + R_j).

    ``radii`` (N,) [m] > 0; ``i``, ``j`` (Nb,) bonded pairs (whole-number indices);
    ``solid_fraction`` phi in (0, 1); ``kappa`` > 0, ``force`` >= 0, ``length`` > 0.
    """
    r = _array("radii", radii, (-1,))
    if np.any(r <= 0):
        raise ValueError("radii must be > 0")
    ii, jj, n = _pairs(i, j, len(r))
    if len(ii) == 0:
        raise ValueError("i: empty bond set, no tensile strength")
    phi = _v.real("solid_fraction", solid_fraction)
    if not 0 < phi < 1:
        raise ValueError(f"solid_fraction must be in (0, 1), got {solid_fraction}")
    if (kappa is None) == (force is None):
        raise ValueError("pass exactly one of kappa or force")
    lb = r[ii] + r[jj] if length is None else _array("length", length, (len(ii),))
    if np.any(lb <= 0):
        raise ValueError("length must be > 0")
    if kappa is not None:
        fb = _positive("kappa", kappa) * np.sqrt(r[ii] * r[jj])
    else:
        fb = _array("force", force, (len(ii),))
        if np.any(fb < 0):
            raise ValueError("force must be >= 0 (the bond's tensile force magnitude [N])")
    z = 2.0 * len(ii) / n
    return phi * z / (8 * np.pi) * float(np.mean(fb * lb)) / float(np.mean(r**3))


def love_weber_mean_stress(force, length, volume):
    r"""Mean stress of a set of central bond forces (physics-reference §6.1),
    :math:`p = \frac1{3V}\sum_b F_b L_b` [Pa], with F_b > 0 the bond force magnitude [N] and
    L_b [m] the branch length (sign: same as F_b; attractive bridges give the tensile
    strength estimate, i.e. minus the compression-positive p_cap)."""
    f = _array("force", force, (-1,))
    lb = _array("length", length, (-1,))
    _same_length(force=f, length=lb)
    return float(np.sum(f * lb)) / (3.0 * _positive("volume", volume))
