"""The leapfrog's stability limit on the current contact network, exactly.

:meth:`Scene.critical_timestep` is a bound: Gershgorin's circles of the mass-scaled stiffness,
formed in one pass over the pairs and checked at every neighbour rebuild (``check_stability``).
It is safe and cheap, and pessimistic by how much a sphere's contacts share its motion. This
module gives the limit itself: the highest angular frequency ``w`` of the linearised network
(the largest eigenvalue of ``M^-1/2 K M^-1/2``, by Lanczos iteration), and the leapfrog's limit
``2 / w``. It costs 0.5 s at 10 000 spheres where the bound costs a millisecond, so
``Scene(check_stability="spectral")`` checks it every ``Scene.spectral_check_every`` steps,
not at every rebuild as the bound is. It never forms ``K``: Lanczos needs only ``K x``, which
the contacts give directly (:func:`stiffness_matrix` forms it, for tests and for users).

What ``K`` holds: every contact's normal spring (stiffness at its current overlap) and
tangential spring, acting on the relative motion of the contact point, with the arms of the
force loop (``r - overlap / 2``) and the spheres' rotations where the scene integrates them;
and the sphere-wall contacts' normal springs (walls are frictionless and move as the boundary
control says, not as degrees of freedom). Left out, each far smaller than the springs
(stated, not measured per scene): the bridges' stiffness ``dF/dgap`` (a softening one:
``|dF/dgap| ~ 2 pi gamma R / (0.1 R) ~ 5 N/m`` against contact springs ``~ 1e5 N/m`` in the
benchmark scenes), the geometric stiffness of the forces' turning normals (``f / |d|``), and
sliding contacts (counted as sticking: the stiffer case). With dashpots the limit is the lower
of ``2 / w`` and the Gershgorin limit of the damped normal modes, which the kernel reports.

Cundall's local damping is not a linear term and is not in ``K`` either; the benchmark's
probe (``benchmarks/bench_kernel.py --probe-dt``) shows how runs degrade past the limit.
"""

from __future__ import annotations

import numpy as np

__all__ = ["stiffness_matrix", "spectral_timestep"]


def _cross_matrix(v):
    """(C, 3, 3) matrices S with S @ x = v x x for rows v of (C, 3)."""
    s = np.zeros(v.shape[:1] + (3, 3))
    s[:, 0, 1], s[:, 0, 2] = -v[:, 2], v[:, 1]
    s[:, 1, 0], s[:, 1, 2] = v[:, 2], -v[:, 0]
    s[:, 2, 0], s[:, 2, 1] = -v[:, 1], v[:, 0]
    return s


def stiffness_matrix(scene):
    """The linearised contact stiffness of a scene's current state and its mass matrix.

    Returns ``(K, mass)``: ``K`` a symmetric ``scipy.sparse`` CSR matrix (D, D) [N/m, N, N m
    per rad], ``mass`` its (D,) diagonal mass [kg, kg m^2]. The degrees of freedom of sphere
    ``i`` are its displacement (rows ``6 i`` to ``6 i + 2``) and rotation (``6 i + 3`` to
    ``6 i + 5``), or only the displacement (``3 i`` to ``3 i + 2``) in a scene without
    rotations. In a periodic cell the displacements are the spheres' fluctuations (the cell's
    own motion is the boundary control's). See the module docstring for what ``K`` holds.
    """
    return _assemble(scene, scene._core.contact_springs())


class _Contacts:
    """The live contacts of a scene as arrays, from the kernel's springs ``sp``
    (``Scene::contact_springs``): each contact's spheres, unit normal, normal and tangential
    stiffness and arms; the wall springs' degrees of freedom and stiffnesses; the diagonal
    mass (D,). The one source of both forms of K (assembled, and applied)."""

    def __init__(self, scene, sp):
        self.rot = bool(scene._core.rotations)
        self.per = per = 6 if self.rot else 3
        self.n = n = scene.n
        self.size = per * n
        inter = scene.interactions()
        live = sp["kn"] > 0
        self.i = np.asarray(inter["i"], np.int64)[live]
        self.j = np.asarray(inter["j"], np.int64)[live]
        d = np.asarray(inter["branch"])[live]
        self.nrm = d / np.linalg.norm(d, axis=1)[:, None]
        self.kn, self.kt = sp["kn"][live], sp["kt"][live]
        self.arm_i, self.arm_j = sp["arm_i"][live], sp["arm_j"][live]
        wk = sp["wall_kn"] > 0  # a wall's normal spring on the displacement along its axis
        self.wall_dof = per * np.asarray(sp["wall_particle"], np.int64)[wk] + (
            np.asarray(sp["wall"], np.int64)[wk] // 2
        )
        self.wall_kn = sp["wall_kn"][wk]
        m = np.asarray(scene.masses, float)
        mass = np.empty((n, per))
        mass[:, :3] = m[:, None]
        if self.rot:  # solid spheres, as the kernel's Particles (to the last bit or two:
            # kept as the limits in benchmarks/RESULTS.md, stop 25, were computed)
            mass[:, 3:] = (0.4 * m * np.asarray(scene.radii, float) ** 2)[:, None]
        self.mass = mass.ravel()


def _assemble(scene, sp):
    """stiffness_matrix() from the kernel's springs ``sp`` (``Scene::contact_springs``)."""
    from scipy import sparse

    c = _Contacts(scene, sp)
    per, i, j, nrm = c.per, c.i, c.j, c.nrm
    nn = nrm[:, :, None] * nrm[:, None, :]
    kc = c.kn[:, None, None] * nn + c.kt[:, None, None] * (np.eye(3) - nn)
    # relative displacement of the contact point (the force loop's v_c, as a displacement):
    # delta = (u_j - u_i) - theta_j x (arm_j n) - theta_i x (arm_i n) = B x
    eye = np.broadcast_to(np.eye(3), kc.shape)
    blocks = [-eye, eye]
    cols = [per * i[:, None] + np.arange(3), per * j[:, None] + np.arange(3)]
    if c.rot:
        blocks += [_cross_matrix(c.arm_i[:, None] * nrm), _cross_matrix(c.arm_j[:, None] * nrm)]
        cols += [per * i[:, None] + 3 + np.arange(3), per * j[:, None] + 3 + np.arange(3)]
    b = np.concatenate(blocks, axis=2)  # (C, 3, 3 per)
    dof = np.concatenate(cols, axis=1)  # (C, 3 per)
    kb = np.einsum("cji,cjk,ckl->cil", b, kc, b)  # B^T Kc B, (C, 3 per, 3 per)
    rows = np.broadcast_to(dof[:, :, None], kb.shape).ravel()
    colx = np.broadcast_to(dof[:, None, :], kb.shape).ravel()
    rows = np.concatenate([rows, c.wall_dof])
    colx = np.concatenate([colx, c.wall_dof])
    vals = np.concatenate([kb.ravel(), c.wall_kn])
    k = sparse.coo_matrix((vals, (rows, colx)), shape=(c.size, c.size)).tocsr()
    return k, c.mass


class _Network:
    """The contacts' springs, and ``M^-1/2 K M^-1/2 x`` from them without forming K: the
    relative displacements of the contact points ``B x`` (a sparse (3 contacts, D) matrix, 18
    entries per contact), the spring forces ``Kc B x`` from the contacts' normals and
    stiffnesses, and their scatter ``B^T f`` to the spheres (with the wall springs). The
    assembled K holds 144 entries per contact before its duplicates are summed: 2.2 GiB peak at
    100 000 wet spheres, against 0.37 GiB for the scene (``benchmarks/RESULTS.md``, stop 25).
    The same operator as :func:`stiffness_matrix` (tests/test_stability_limit.py compares them),
    and the same bits on every call (sparse products in a fixed order)."""

    def __init__(self, scene, sp):
        from scipy import sparse

        c = _Contacts(scene, sp)
        per, i, j = c.per, c.i, c.j
        self.size, self.nrm, self.kn, self.kt = c.size, c.nrm, c.kn, c.kt
        self.wall_dof, self.wall_kn = c.wall_dof, c.wall_kn
        self.scale = 1.0 / np.sqrt(c.mass)
        nc = i.size
        ax = np.arange(3)
        # B's blocks, as stiffness_matrix: -I on u_i, I on u_j, S(arm n) on each rotation
        # (S(v) theta = v x theta: row a has -v[a+2] at column a+1 and v[a+1] at column a+2)
        cols = [per * i[:, None] + ax, per * j[:, None] + ax]
        vals = [np.full((nc, 3), -1.0), np.ones((nc, 3))]
        if c.rot:
            a1, a2 = (ax + 1) % 3, (ax + 2) % 3
            for k, arm in ((i, c.arm_i), (j, c.arm_j)):
                v = arm[:, None] * self.nrm
                cols += [per * k[:, None] + 3 + a1, per * k[:, None] + 3 + a2]
                vals += [-v[:, a2], v[:, a1]]
        # every row holds one entry of each block: CSR directly, without a COO copy; B^T as its
        # CSC view (no copy either: scipy's products take both)
        per_row = len(vals)
        idx = np.concatenate(cols, 1).reshape(nc, per_row, 3).transpose(0, 2, 1).ravel()
        self.b = sparse.csr_matrix(
            (
                np.concatenate(vals, 1).reshape(nc, per_row, 3).transpose(0, 2, 1).ravel(),
                idx.astype(np.int32 if self.size < 2**31 else np.int64),
                np.arange(0, 3 * nc * per_row + 1, per_row),
            ),
            shape=(3 * nc, self.size),
        )
        self.bt = self.b.T

    def empty(self) -> bool:
        return not (np.any(self.kn) or np.any(self.kt) or np.any(self.wall_kn))

    def apply(self, x):
        """``M^-1/2 K M^-1/2 x`` for x of shape (D,)."""
        z = np.asarray(x, float).ravel() * self.scale
        delta = (self.b @ z).reshape(-1, 3)
        dn = np.einsum("cq,cq->c", delta, self.nrm)
        f = self.kt[:, None] * delta + ((self.kn - self.kt) * dn)[:, None] * self.nrm
        y = self.bt @ f.ravel()
        if self.wall_kn.size:
            y += np.bincount(
                self.wall_dof, weights=self.wall_kn * z[self.wall_dof], minlength=self.size
            )
        return y * self.scale


def spectral_timestep(scene, tol: float = 1e-8) -> float:
    """The leapfrog's stability limit [s] of the scene's current contact network: ``2 / w``,
    ``w`` the highest angular frequency of the linearised network (Lanczos iteration on
    ``M^-1/2 K M^-1/2`` to relative tolerance ``tol``), or the Gershgorin limit of the damped
    normal modes where dashpots make that lower; inf with no contact. Always at least
    :meth:`Scene.critical_timestep` (the bound). The same bits on every call for the same
    state (a seeded start vector)."""
    from scipy.sparse.linalg import LinearOperator, eigsh

    sp = scene._core.contact_springs()
    net = _Network(scene, sp)
    dt_damped = float(sp["dt_damped"])
    if net.empty():
        return dt_damped
    if net.size <= 12:  # too small for Lanczos: the dense eigenvalues
        a = np.column_stack([net.apply(e) for e in np.eye(net.size)])
        w2 = float(np.linalg.eigvalsh(0.5 * (a + a.T))[-1])
    else:
        op = LinearOperator((net.size, net.size), matvec=net.apply, dtype=float)
        # a seeded start vector: ARPACK's own is random, which moved the limit's last bits
        # from call to call, and with them every trajectory run at a fraction of it
        v0 = np.random.default_rng(0).standard_normal(net.size)
        w2 = float(eigsh(op, k=1, which="LA", tol=tol, v0=v0, return_eigenvectors=False)[0])
    return min(2.0 / np.sqrt(w2), dt_damped) if w2 > 0 else dt_damped
