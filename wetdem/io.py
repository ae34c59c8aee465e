"""Result output: ParaView files (VTU per frame, PVD series), HDF5 trajectories, histories.

VTK XML files (``.vtu``, format version 1.0, little-endian, UInt64 block headers) are written
by hand, without a VTK dependency, either as raw appended binary (compact, the default) or as
base64 inline data, optionally zlib-compressed (``compress=True``, VTK's
``vtkZLibDataCompressor`` block layout, lossless). Every float array is Float64, so values read
back are bit-identical to the scene's. SI units throughout: lengths [m], velocities [m/s],
angular velocities [rad/s], forces [N], torques [N m], stresses [Pa] (compression positive),
volumes [m^3], time [s].

* :func:`write_vtu` - particles as points with vertex cells;
* :func:`write_interactions_vtu` - interactions (contacts, bridges) as line cells;
* :func:`write_domain_vtu` - outline of the periodic cell or of the wall box;
* :class:`VTKSeries` - one set of files per frame plus ``.pvd`` collections for ParaView;
* :class:`H5Trajectory`, :func:`read_trajectory` - frames in an HDF5 file (needs ``h5py``);
* :func:`write_history_h5`, :func:`read_history_h5`, :func:`write_history_csv`,
  :func:`read_history_csv` - records of scalars, vectors and tensors.
"""

from __future__ import annotations

import base64
import os
import zlib
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from . import _validate as _v

__all__ = [
    "write_vtu",
    "write_interactions_vtu",
    "write_domain_vtu",
    "VTKSeries",
    "H5Trajectory",
    "read_trajectory",
    "write_history_h5",
    "read_history_h5",
    "write_history_csv",
    "read_history_csv",
    "bridge_counts",
    "contact_counts",
    "interaction_endpoints",
    "domain_corners",
    "unit_of",
]

_ENCODINGS = ("raw", "base64")
_WHICH = ("contacts", "bridges", "active", "all")

_ZLIB_BLOCK = 32768  # uncompressed bytes per compressed block (VTK's default)
_ZLIB_LEVEL = 6

_VTK_VERTEX = 1
_VTK_LINE = 3

_VTK_TYPES = {
    np.dtype("<f8"): "Float64",
    np.dtype("<f4"): "Float32",
    np.dtype("<i8"): "Int64",
    np.dtype("<i4"): "Int32",
    np.dtype("<u1"): "UInt8",
}


# ---------------------------------------------------------------------------- helpers
def _check_choice(name, value, choices):
    return _v.choice(name, value, choices)


_SCENE_ATTRS = ("n", "positions", "radii", "periodic", "time", "step", "interactions")


def _check_scene(scene, name="scene"):
    """A wetdem.Scene, or an object with its attributes (a wrapper around one)."""
    from .scene import Scene

    if not isinstance(scene, Scene) and not all(hasattr(scene, a) for a in _SCENE_ATTRS):
        raise TypeError(f"{name} must be a wetdem.Scene, got {type(scene).__name__}")
    return scene


def _not_valid(path, what, exc) -> ValueError:
    """The error for a file that cannot be parsed: names the path and what it should be."""
    detail = f": {type(exc).__name__}: {exc}" if exc is not None else ""
    return ValueError(f"path: {str(path)!r} is not a valid {what}{detail}")


def _check_path(name, path) -> Path:
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"{name} must be a str or os.PathLike, got {type(path).__name__}")
    return Path(path)


def _atomic_write_text(path: Path, text: str) -> None:
    """Write through a temporary file and rename, so a reader never sees half a file."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def bridge_counts(interactions: dict, n: int) -> np.ndarray:
    """(n,) int32 number of liquid bridges touching each particle.

    ``n`` is the number of particles, a whole number larger than every index in ``i`` and
    ``j``. Counts the rows of ``interactions`` (as from :meth:`wetdem.Scene.interactions`) with
    ``bridge`` true at both ends ``i`` and ``j``; a bridge between a particle and its own
    periodic image counts twice for that particle (two bridge ends).
    """
    return _end_counts(interactions, n, "bridge")


def contact_counts(interactions: dict, n: int) -> np.ndarray:
    """(n,) int32 number of solid contacts (``in_contact`` rows) touching each particle
    (``n`` as in :func:`bridge_counts`)."""
    return _end_counts(interactions, n, "in_contact")


def _end_counts(inter, n, flag):
    n = _v.whole("n", n, minimum=0)
    if not isinstance(inter, dict):
        raise TypeError(
            f"interactions must be a Scene.interactions() dict, got {type(inter).__name__}"
        )
    for key in ("i", "j", flag):
        if key not in inter:
            raise ValueError(f"interactions: no {key!r} entry (not a Scene.interactions() dict)")
    i_all, j_all = np.asarray(inter["i"]), np.asarray(inter["j"])
    mask = np.asarray(inter[flag])
    if (
        i_all.ndim != 1
        or i_all.shape != j_all.shape
        or mask.shape != i_all.shape
        or (i_all.size and (i_all.dtype.kind not in "iu" or j_all.dtype.kind not in "iu"))
    ):
        raise ValueError(
            "interactions: 'i', 'j' and the flags must be 1-D integer arrays of one length"
        )
    if i_all.size:
        lo, hi = int(min(i_all.min(), j_all.min())), int(max(i_all.max(), j_all.max()))
        if lo < 0 or hi >= n:
            raise ValueError(
                f"n = {n} does not cover the particle indices of interactions "
                f"(they span {lo}..{hi})"
            )
    mask = mask.astype(bool)
    i, j = i_all[mask], j_all[mask]
    counts = np.bincount(i, minlength=n) + np.bincount(j, minlength=n)
    return counts.astype(np.int32)


class _VTUWriter:
    """Collects the arrays of one VTK UnstructuredGrid piece and writes the XML file."""

    def __init__(self, encoding: str, compress: bool = False):
        self.encoding = _check_choice("encoding", encoding, _ENCODINGS)
        self.compress = _v.flag("compress", compress)
        self.blocks: list[bytes] = []  # appended blocks (raw encoding)
        self.offset = 0

    def array(self, name: str, data: np.ndarray, indent: str) -> str:
        a = np.asarray(data)
        a = np.ascontiguousarray(a, dtype=a.dtype.newbyteorder("<"))
        vtype = _VTK_TYPES.get(a.dtype)
        if vtype is None:
            raise TypeError(f"array {name!r}: dtype {a.dtype} has no VTK type here")
        ncomp = 1 if a.ndim == 1 else int(np.prod(a.shape[1:]))
        payload = a.tobytes()
        if self.compress:
            header, payload = _zlib_blocks(payload)
        else:
            header = np.uint64(len(payload)).astype("<u8").tobytes()
        attrs = f'type="{vtype}" Name={quoteattr(name)}'
        if a.ndim > 1:
            attrs += f' NumberOfComponents="{ncomp}"'
        if self.encoding == "raw":
            tag = f'{indent}<DataArray {attrs} format="appended" offset="{self.offset}"/>\n'
            self.blocks.append(header + payload)
            self.offset += len(header) + len(payload)
            return tag
        # Header and data are encoded as two separate base64 streams, as VTK writes them.
        text = (base64.b64encode(header) + base64.b64encode(payload)).decode("ascii")
        open_tag = f'{indent}<DataArray {attrs} format="binary">\n'
        return f"{open_tag}{indent}  {text}\n{indent}</DataArray>\n"

    def write(self, path, points, connectivity, offsets, types, point_data, cell_data, field):
        """points (M, 3); connectivity, offsets (C,), types (C,); data: dicts name -> array."""
        n_points = int(points.shape[0])
        n_cells = int(types.shape[0])
        parts = [
            '<?xml version="1.0"?>\n',
            '<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" '
            'header_type="UInt64"'
            + (' compressor="vtkZLibDataCompressor"' if self.compress else "")
            + ">\n",
            "  <UnstructuredGrid>\n",
        ]
        if field:
            parts.append("    <FieldData>\n")
            for name, a in field.items():
                a = np.atleast_1d(a)
                tag = self.array(name, a, "      ")
                tuples = f'<DataArray NumberOfTuples="{a.size}" '
                parts.append(tag.replace("<DataArray ", tuples, 1))
            parts.append("    </FieldData>\n")
        parts.append(f'    <Piece NumberOfPoints="{n_points}" NumberOfCells="{n_cells}">\n')
        for tag, data in (("PointData", point_data), ("CellData", cell_data)):
            parts.append(f"      <{tag}>\n")
            for name, a in data.items():
                parts.append(self.array(name, a, "        "))
            parts.append(f"      </{tag}>\n")
        parts.append("      <Points>\n")
        parts.append(self.array("Points", np.asarray(points, "<f8").reshape(-1, 3), "        "))
        parts.append("      </Points>\n      <Cells>\n")
        parts.append(self.array("connectivity", np.asarray(connectivity, "<i4"), "        "))
        parts.append(self.array("offsets", np.asarray(offsets, "<i4"), "        "))
        parts.append(self.array("types", np.asarray(types, "<u1"), "        "))
        parts.append("      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n")
        with open(path, "wb") as f:
            f.write("".join(parts).encode("utf-8"))
            if self.encoding == "raw":
                f.write(b'  <AppendedData encoding="raw">\n   _')
                for b in self.blocks:
                    f.write(b)
                f.write(b"\n  </AppendedData>\n")
            f.write(b"</VTKFile>\n")


def _zlib_blocks(payload: bytes) -> tuple[bytes, bytes]:
    """VTK compressed-data layout: the data cut into blocks of ``_ZLIB_BLOCK`` bytes, each
    zlib-compressed; header (UInt64) ``[n_blocks, block_size, last_block_size, c_1 ... c_n]``
    with ``last_block_size`` the uncompressed size of a partial last block (0 if it is full)
    and ``c_k`` the compressed sizes. Returns (header bytes, concatenated blocks)."""
    n = len(payload)
    blocks = [
        zlib.compress(payload[k : k + _ZLIB_BLOCK], _ZLIB_LEVEL) for k in range(0, n, _ZLIB_BLOCK)
    ]
    header = [len(blocks), _ZLIB_BLOCK, n % _ZLIB_BLOCK] + [len(b) for b in blocks]
    return np.asarray(header, dtype="<u8").tobytes(), b"".join(blocks)


def _frame_field(scene) -> dict:
    return {
        "TimeValue": np.array([scene.time], dtype="<f8"),
        "step": np.array([scene.step], dtype="<i8"),
    }


# ---------------------------------------------------------------------------- VTU writers
def write_vtu(scene, path, *, encoding: str = "raw", compress: bool = False) -> Path:
    """Write the particles of ``scene`` as a VTK UnstructuredGrid (``.vtu``).

    One point per particle at its centre (``scene.positions`` [m]) with one vertex cell each.
    Point data (Float64 unless noted): ``id`` (Int32, particle index), ``radius`` [m],
    ``mass`` [kg], ``velocity`` (3) [m/s] (periodic scenes: fluctuation about the mean field
    ``L x``, as :attr:`wetdem.Scene.velocities`), ``angular_velocity`` (3) [rad/s], ``force``
    (3) [N], ``torque`` (3) [N m], ``bridge_count`` (Int32, liquid bridges at the particle,
    see :func:`bridge_counts`) and ``contact_count`` (Int32, solid contacts). Field data:
    ``TimeValue`` [s] (read by ParaView as the time of the file) and ``step``.

    In ParaView: Glyph filter, glyph type Sphere, scale array ``radius``, scale factor 2.

    Parameters
    ----------
    scene : wetdem.Scene
    path : str or path-like
        Output file, conventionally ending in ``.vtu``.
    encoding : {"raw", "base64"}
        Raw appended binary (smaller, faster) or base64 inline data (pure text).
    compress : bool
        zlib-compress every data array (``compressor="vtkZLibDataCompressor"``, 32 KiB
        blocks, level 6); lossless, read by VTK/ParaView and meshio.

    Returns the path written.
    """
    _check_scene(scene)
    path = _check_path("path", path)
    w = _VTUWriter(encoding, compress)
    n = scene.n
    inter = scene.interactions()
    point_data = {
        "id": np.arange(n, dtype="<i4"),
        "radius": np.asarray(scene.radii, "<f8"),
        "mass": np.asarray(scene.masses, "<f8"),
        "velocity": np.asarray(scene.velocities, "<f8"),
        "angular_velocity": np.asarray(scene.angular_velocities, "<f8"),
        "force": np.asarray(scene.forces, "<f8"),
        "torque": np.asarray(scene.torques, "<f8"),
        "bridge_count": bridge_counts(inter, n),
        "contact_count": contact_counts(inter, n),
    }
    idx = np.arange(n, dtype="<i4")
    w.write(
        path,
        np.asarray(scene.positions, "<f8"),
        idx,
        idx + 1,
        np.full(n, _VTK_VERTEX, dtype="<u1"),
        point_data,
        {},
        _frame_field(scene),
    )
    return path


def interaction_endpoints(scene, inter: dict) -> tuple[np.ndarray, np.ndarray]:
    """Line ends (P, 3) [m] of interactions: centre of i, and centre of j's periodic image
    ``x_j + h @ image`` (``h`` = :attr:`wetdem.Scene.cell_matrix`; wall scenes: ``x_j``)."""
    _check_scene(scene)
    x = np.asarray(scene.positions, dtype=float)
    i = np.asarray(inter["i"], dtype=np.int64)
    j = np.asarray(inter["j"], dtype=np.int64)
    a = x[i]
    b = x[j]
    if scene.periodic:
        image = np.asarray(inter["image"], dtype=float)
        b = b + image @ np.asarray(scene.cell_matrix, dtype=float).T
    return a, b


def _select(inter: dict, which: str) -> np.ndarray:
    _check_choice("which", which, _WHICH)
    p = len(inter["i"])
    if which == "all":
        return np.ones(p, dtype=bool)
    contact = np.asarray(inter["in_contact"], dtype=bool)
    bridge = np.asarray(inter.get("bridge", np.zeros(p, bool)), dtype=bool)
    if which == "contacts":
        return contact
    if which == "bridges":
        return bridge
    return contact | bridge


def write_interactions_vtu(
    scene, path, which: str = "contacts", *, encoding: str = "raw", compress: bool = False
) -> Path:
    """Write the sphere-sphere interactions of ``scene`` as line cells (``.vtu``).

    Each selected interaction row is one line of two points of its own: the centre of ``i`` and
    the centre of the periodic image of ``j`` (see :func:`interaction_endpoints`), so lines
    never wrap across the periodic cell. Cell data, one tuple per line: ``i``, ``j`` (Int32),
    ``image`` (Int32, 3), ``normal_force`` [N], ``tangential_force`` (3) [N], ``force`` (3)
    total force on j [N], ``branch`` (3) [m], ``gap`` [m], ``capillary_force`` [N],
    ``bridge_volume`` [m^3], ``in_contact`` and ``bridge`` (Int32 0/1), plus ``normal`` (3) and
    ``filling_angle`` (2) [rad] when the kernel provides them. Field data: ``TimeValue`` [s],
    ``step``.

    In ParaView (5.11 checked): Extract Surface, then Tube (which needs poly data), coloured
    or scaled by ``normal_force`` for force chains.

    Parameters
    ----------
    which : {"contacts", "bridges", "active", "all"}
        Rows with ``in_contact``; rows with ``bridge``; rows with either; every candidate pair
        of the neighbour list (including pairs with no force).
    encoding : {"raw", "base64"}
    compress : bool
        zlib-compressed data arrays (see :func:`write_vtu`).
    """
    _check_scene(scene)
    which = _check_choice("which", which, _WHICH)
    path = _check_path("path", path)
    w = _VTUWriter(encoding, compress)
    inter = scene.interactions()
    sel = _select(inter, which)
    p = int(np.count_nonzero(sel))
    a, b = interaction_endpoints(scene, inter)
    points = np.empty((p, 2, 3))
    points[:, 0] = a[sel]
    points[:, 1] = b[sel]
    zeros = np.zeros(len(sel))
    cell_data = {
        "i": np.asarray(inter["i"])[sel].astype("<i4"),
        "j": np.asarray(inter["j"])[sel].astype("<i4"),
        "image": np.asarray(inter["image"])[sel].astype("<i4"),
        "normal_force": np.asarray(inter["normal_force"], "<f8")[sel],
        "tangential_force": np.asarray(inter["tangential_force"], "<f8")[sel],
        "force": np.asarray(inter["force"], "<f8")[sel],
        "branch": np.asarray(inter["branch"], "<f8")[sel],
        "gap": np.asarray(inter["gap"], "<f8")[sel],
        "capillary_force": np.asarray(inter.get("capillary_force", zeros), "<f8")[sel],
        "bridge_volume": np.asarray(inter.get("bridge_volume", zeros), "<f8")[sel],
        "in_contact": np.asarray(inter["in_contact"])[sel].astype("<i4"),
        "bridge": np.asarray(inter.get("bridge", zeros))[sel].astype("<i4"),
    }
    for extra in ("normal", "filling_angle"):
        if extra in inter:
            cell_data[extra] = np.asarray(inter[extra], "<f8")[sel]
    w.write(
        path,
        points.reshape(-1, 3),
        np.arange(2 * p, dtype="<i4"),
        2 * np.arange(1, p + 1, dtype="<i4"),
        np.full(p, _VTK_LINE, dtype="<u1"),
        {},
        cell_data,
        _frame_field(scene),
    )
    return path


_BOX_EDGES = np.array(
    [[0, 1], [1, 3], [3, 2], [2, 0], [4, 5], [5, 7], [7, 6], [6, 4], [0, 4], [1, 5], [2, 6], [3, 7]]
)


def domain_corners(scene) -> np.ndarray:
    """(8, 3) corners [m] of the periodic cell (origin 0, edges the columns of
    ``cell_matrix``) or of the wall box; corner k has fractional coordinates
    ``(k & 1, k >> 1 & 1, k >> 2 & 1)``."""
    _check_scene(scene)
    frac = np.array([[k & 1, (k >> 1) & 1, (k >> 2) & 1] for k in range(8)], dtype=float)
    if scene.periodic:
        return frac @ np.asarray(scene.cell_matrix, dtype=float).T
    lo, hi = (np.asarray(w, dtype=float) for w in scene.walls)
    return lo + frac * (hi - lo)


def write_domain_vtu(scene, path, *, encoding: str = "raw", compress: bool = False) -> Path:
    """Write the outline of the periodic cell or wall box: 8 corners, 12 line cells.

    Field data: ``TimeValue`` [s], ``step``, ``volume`` [m^3], ``periodic`` (0/1).
    ``encoding``, ``compress``: as in :func:`write_vtu`."""
    _check_scene(scene)
    path = _check_path("path", path)
    w = _VTUWriter(encoding, compress)
    field = _frame_field(scene)
    field["volume"] = np.array([scene.volume], dtype="<f8")
    field["periodic"] = np.array([int(scene.periodic)], dtype="<i4")
    w.write(
        path,
        domain_corners(scene),
        _BOX_EDGES.reshape(-1).astype("<i4"),
        2 * np.arange(1, 13, dtype="<i4"),
        np.full(12, _VTK_LINE, dtype="<u1"),
        {},
        {},
        field,
    )
    return path


# ---------------------------------------------------------------------------- series
class VTKSeries:
    """A time series of VTU files with ParaView ``.pvd`` collections.

    Each :meth:`write` writes, in ``directory``, ``{prefix}_particles_{k:06d}.vtu``,
    ``{prefix}_interactions_{k:06d}.vtu`` (unless ``which`` is None) and
    ``{prefix}_domain_{k:06d}.vtu`` (if ``domain``), k = 0, 1, ..., and rewrites the
    collections ``{prefix}_particles.pvd``, ``{prefix}_interactions.pvd`` and
    ``{prefix}_domain.pvd`` (one per kind, so each opens as its own ParaView source), with
    ``timestep`` = ``scene.time`` [s] and file names relative to the ``.pvd``. The ``.pvd``
    files are replaced atomically after every frame, so a series cut short by a crash still
    opens.

    Parameters
    ----------
    directory : str or path-like
        Created if missing.
    prefix : str
        File name prefix (no path separator).
    which : {"contacts", "bridges", "active", "all"} or None
        Interactions written per frame (see :func:`write_interactions_vtu`); None for none.
    domain : bool
        Also write the cell / wall box outline per frame.
    encoding : {"raw", "base64"}
    compress : bool
        zlib-compressed data arrays in every file (see :func:`write_vtu`).
    mode : {"w", "a"}
        "w" starts a new series (existing collections of that prefix are replaced); "a"
        appends to the collections found in ``directory``, after their last frame.

    Use as a context manager, or call :meth:`close` (which writes the collections once more).
    """

    def __init__(
        self,
        directory,
        prefix: str = "frame",
        *,
        which: str | None = "contacts",
        domain: bool = True,
        encoding: str = "raw",
        compress: bool = False,
        mode: str = "w",
    ):
        self.directory = _check_path("directory", directory)
        if not isinstance(prefix, str) or not prefix or "/" in prefix or os.sep in prefix:
            raise ValueError(f"prefix must be a non-empty file name without separators: {prefix!r}")
        if which is not None:
            _check_choice("which", which, _WHICH)
        self.prefix = prefix
        self.which = which
        self.domain = _v.flag("domain", domain)
        self.encoding = _check_choice("encoding", encoding, _ENCODINGS)
        _VTUWriter(encoding, compress)  # validates compress
        self.compress = bool(compress)
        _check_choice("mode", mode, ("w", "a"))
        self.directory.mkdir(parents=True, exist_ok=True)
        self.kinds = ["particles"]
        if which is not None:
            self.kinds.append("interactions")
        if self.domain:
            self.kinds.append("domain")
        # kind -> list of (time, file name)
        self.frames: dict[str, list[tuple[float, str]]] = {k: [] for k in self.kinds}
        if mode == "a":
            for kind in self.kinds:
                pvd = self.pvd_path(kind)
                if pvd.exists():
                    self.frames[kind] = _read_pvd(pvd)
        self.closed = False

    def pvd_path(self, kind: str = "particles") -> Path:
        """Path of the collection of ``kind`` ("particles", "interactions", "domain")."""
        return self.directory / f"{self.prefix}_{kind}.pvd"

    def __len__(self) -> int:
        return len(self.frames["particles"])

    @property
    def times(self) -> list[float]:
        """Times [s] of the frames written so far."""
        return [t for t, _ in self.frames["particles"]]

    def write(self, scene) -> int:
        """Write one frame of ``scene``; returns its index k. ``scene.time`` must be later than
        the previous frame's (ParaView orders and identifies frames by time)."""
        if self.closed:
            raise ValueError("VTKSeries.write: the series is closed")
        _check_scene(scene)
        t = float(scene.time)
        if len(self) and not t > self.times[-1]:
            raise ValueError(
                f"scene.time = {t!r} s is not after the previous frame's {self.times[-1]!r} s; "
                "run the scene between frames"
            )
        k = len(self)
        opts = {"encoding": self.encoding, "compress": self.compress}
        writers = {
            "particles": lambda p: write_vtu(scene, p, **opts),
            "interactions": lambda p: write_interactions_vtu(scene, p, self.which, **opts),
            "domain": lambda p: write_domain_vtu(scene, p, **opts),
        }
        for kind in self.kinds:
            name = f"{self.prefix}_{kind}_{k:06d}.vtu"
            writers[kind](self.directory / name)
            self.frames[kind].append((t, name))
        self._write_collections()
        return k

    def _write_collections(self):
        for kind in self.kinds:
            lines = [
                '<?xml version="1.0"?>\n',
                '<VTKFile type="Collection" version="1.0" byte_order="LittleEndian">\n',
                "  <Collection>\n",
            ]
            for t, name in self.frames[kind]:
                lines.append(
                    f'    <DataSet timestep="{t!r}" group="" part="0" file={quoteattr(name)}/>\n'
                )
            lines.append("  </Collection>\n</VTKFile>\n")
            _atomic_write_text(self.pvd_path(kind), "".join(lines))

    def close(self) -> None:
        if not self.closed:
            self._write_collections()
            self.closed = True

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


def _read_pvd(path: Path) -> list[tuple[float, str]]:
    import xml.etree.ElementTree as ET

    what = "ParaView collection (.pvd)"
    try:
        root = ET.parse(path).getroot()
        frames = [(float(d.get("timestep")), d.get("file")) for d in root.iter("DataSet")]
    except (ET.ParseError, UnicodeDecodeError, TypeError, ValueError) as exc:
        raise _not_valid(path, what, exc) from None
    if root.tag != "VTKFile" or any(not isinstance(f, str) or not f for _, f in frames):
        raise _not_valid(path, what, None)
    times = [t for t, _ in frames]
    if not all(np.isfinite(times)) or any(b <= a for a, b in zip(times, times[1:])):
        raise ValueError(
            f"path: {str(path)!r} is not a valid {what}: its timesteps must be finite and "
            "increasing"
        )
    return frames


# ---------------------------------------------------------------------------- units
_UNITS_EXACT = {
    "time": "s",
    "t": "s",
    "timestep": "s",
    "dt": "s",
    "step": "1",
    "steps": "1",
    "positions": "m",
    "velocities": "m/s",
    "angular_velocities": "rad/s",
    "forces": "N",
    "torques": "N m",
    "radii": "m",
    "masses": "kg",
    "cell_matrix": "m",
    "walls": "m",
    "volume": "m^3",
    "porosity": "1",
    "solid_fraction": "1",
    "void_ratio": "1",
    "coordination": "1",
    "coordination_number": "1",
    "unbalanced_force_ratio": "1",
    "suction": "Pa",
    "pressure": "Pa",
    "mean_stress": "Pa",
    "deviatoric_stress": "Pa",
    "wall_forces": "N",
    "wall_stress": "Pa",
    "liquid_volume": "m^3",
    "bridge_volume": "m^3",
    "n_bridges": "1",
    "n_contacts": "1",
    "kinetic_translational": "J",
    "kinetic_rotational": "J",
    "elastic_normal": "J",
    "elastic_tangential": "J",
    "friction": "J",
    "viscous": "J",
    "local_damping": "J",
    "boundary_work": "J",
    "total_stored": "J",
    "balance": "J",
}
_UNITS_PREFIX = (
    ("stress", "Pa"),
    ("strain_rate", "1/s"),
    ("strain", "1"),
    ("energy", "J"),
    ("force", "N"),
    ("position", "m"),
    ("velocit", "m/s"),
)


def unit_of(name: str) -> str | None:
    """SI unit of a history or trajectory column, from its name; None when not known.

    "1" means dimensionless. Names: the keys of :meth:`wetdem.Scene.energy` [J], ``time``
    [s], ``stress*`` [Pa], ``strain*`` [1], ``strain_rate*`` [1/s], ``porosity``,
    ``coordination``..., and flattened components (``stress_xx``) take the unit of their
    base name. ``name`` must be a str.
    """
    if not isinstance(name, str):
        raise TypeError(f"name must be a str, got {type(name).__name__}")
    if name in _UNITS_EXACT:
        return _UNITS_EXACT[name]
    for prefix, unit in _UNITS_PREFIX:
        if name.startswith(prefix):
            return unit
    return None


# ---------------------------------------------------------------------------- HDF5
def _h5py():
    try:
        import h5py
    except ImportError as e:  # pragma: no cover - h5py is a test dependency
        raise ImportError("wetdem.io HDF5 output needs h5py: pip install h5py") from e
    return h5py


_TRAJ_FORMAT = "wetdem-trajectory"
_TRAJ_FIELDS = ("positions", "velocities", "angular_velocities", "forces", "torques")
_STRESS_KEYS = {"stress": "total", "stress_contact": "contact", "stress_capillary": "capillary"}
# Interaction rows stored per frame: name -> (dtype, row shape, unit). Missing keys of
# Scene.interactions() (dry scenes have no bridge columns) are stored as zeros.
_INTER_FIELDS = {
    "i": ("<i4", (), "1"),
    "j": ("<i4", (), "1"),
    "image": ("<i1", (3,), "1"),
    "in_contact": ("u1", (), "1"),
    "bridge": ("u1", (), "1"),
    "normal_force": ("<f8", (), "N"),
    "tangential_force": ("<f8", (3,), "N"),
    "force": ("<f8", (3,), "N"),
    "capillary_force": ("<f8", (), "N"),
    "bridge_volume": ("<f8", (), "m^3"),
    "gap": ("<f8", (), "m"),
    "branch": ("<f8", (3,), "m"),
}
_INTER_BOOL = ("in_contact", "bridge")


class H5Trajectory:
    """Frames of a scene in an HDF5 file (extendable datasets, first axis = frame).

    Layout (every dataset has ``attrs["units"]``, "1" for dimensionless):

    * written once: ``radii`` (N,) [m], ``masses`` (N,) [kg];
    * per frame: ``time`` (F,) [s], ``step`` (F,) int64, the ``fields`` (F, N, 3) (default
      ``positions`` [m], ``velocities`` [m/s], ``angular_velocities`` [rad/s]; optional
      ``forces`` [N], ``torques`` [N m]), ``cell_matrix`` (F, 3, 3) [m] (columns are cell
      vectors) for periodic scenes or ``walls`` (F, 2, 3) [m] (lower, upper) for wall boxes,
      and if ``stress`` the Love-Weber stresses ``stress``, ``stress_contact`` and
      ``stress_capillary`` (F, 3, 3) [Pa], compression positive;
    * if ``interactions``: the group ``interactions`` holds the selected rows of
      :meth:`wetdem.Scene.interactions` of every frame, ragged, concatenated frame after frame
      (compressed-row layout): ``offsets`` (F + 1,) int64, frame k's rows being
      ``offsets[k]:offsets[k+1]``, and one dataset of shape (P_total, ...) per column: ``i``,
      ``j`` (int32), ``image`` (int8, 3), ``in_contact``, ``bridge`` (uint8 0/1),
      ``normal_force`` [N], ``tangential_force`` (3) [N], ``force`` (3) [N] (total force on
      j from i, contact + capillary), ``capillary_force`` [N] (attractive >= 0),
      ``bridge_volume`` [m^3], ``gap`` [m] (overlap = -gap), ``branch`` (3) [m] (centre i to
      the image of centre j). The group's attribute ``which`` records the selection.
      :func:`read_trajectory` returns them as one dict of arrays per frame.

    File attributes: ``format`` = "wetdem-trajectory", ``version``, ``n``, ``periodic``.
    The file is flushed after each frame.

    Parameters
    ----------
    path : str or path-like
    mode : {"w", "x", "a"}
        Create (truncate), create (fail if it exists), or append to an existing trajectory
        (same particles; ``fields`` and ``stress`` are then taken from the file).
    fields : sequence of str
        Per-particle arrays stored each frame, from ``positions``, ``velocities``,
        ``angular_velocities``, ``forces``, ``torques``.
    stress : bool
        Store the three stress tensors each frame.
    interactions : {"contacts", "bridges", "active", "all"} or None
        Interaction rows stored each frame (selection as in :func:`write_interactions_vtu`:
        solid contacts, liquid bridges, either, or every candidate pair); None (default)
        for none. In mode "a" the file's choice is kept.
    compression : None or "gzip"
        HDF5 filter for the per-frame datasets (lossless).
    """

    def __init__(
        self,
        path,
        mode: str = "w",
        *,
        fields=("positions", "velocities", "angular_velocities"),
        stress: bool = True,
        interactions: str | None = None,
        compression: str | None = None,
    ):
        h5py = _h5py()
        self.path = _check_path("path", path)
        _check_choice("mode", mode, ("w", "x", "a"))
        _check_choice("compression", compression, (None, "gzip"))
        if isinstance(fields, (str, bytes)) or not hasattr(fields, "__iter__"):
            raise TypeError(
                f"fields must be a sequence of field names, e.g. ('positions',), got {fields!r}"
            )
        fields = tuple(fields)
        for f in fields:
            _check_choice("fields", f, _TRAJ_FIELDS)
        if len(set(fields)) != len(fields):
            raise ValueError(f"fields has duplicates: {fields}")
        if interactions is not None:
            _check_choice("interactions", interactions, _WHICH)
        stress = _v.flag("stress", stress)
        self.compression = compression
        if mode == "a":
            if not self.path.exists():
                raise ValueError(f"path: mode 'a' needs an existing trajectory, {self.path}")
            self.file = _h5_open(h5py, self.path, "a", "wetdem trajectory (HDF5)")
            if self.file.attrs.get("format") != _TRAJ_FORMAT:
                self.file.close()
                raise ValueError(f"path: {self.path} is not a wetdem trajectory")
            self.fields = tuple(f for f in _TRAJ_FIELDS if f in self.file)
            self.stress = "stress" in self.file
            group = self.file.get("interactions")
            self.interactions = None if group is None else str(group.attrs["which"])
        else:
            self.file = h5py.File(self.path, mode)
            self.file.attrs["format"] = _TRAJ_FORMAT
            self.file.attrs["version"] = 1
            self.fields = fields
            self.stress = stress
            self.interactions = interactions

    def __len__(self) -> int:
        return int(self.file["time"].shape[0]) if "time" in self.file else 0

    def _append(self, name, value, dtype=np.float64):
        value = np.asarray(value, dtype=dtype)
        f = self.file
        if name not in f:
            d = f.create_dataset(
                name,
                shape=(0, *value.shape),
                maxshape=(None, *value.shape),
                dtype=dtype,
                chunks=(max(1, min(1024, 65536 // max(1, value.nbytes))), *value.shape),
                compression=self.compression,
            )
            unit = unit_of(name)
            d.attrs["units"] = unit if unit is not None else ""
        d = f[name]
        if d.shape[1:] != value.shape:
            raise ValueError(
                f"{name}: frame shape {value.shape} differs from the trajectory's {d.shape[1:]}"
            )
        k = d.shape[0]
        d.resize(k + 1, axis=0)
        d[k] = value

    def write(self, scene) -> int:
        """Append one frame of ``scene``; returns its index."""
        if self.file is None or not self.file.id.valid:
            raise ValueError("H5Trajectory.write: the file is closed")
        _check_scene(scene)
        f = self.file
        n = scene.n
        if "radii" not in f:
            f.attrs["n"] = n
            f.attrs["periodic"] = bool(scene.periodic)
            for name, a in (("radii", scene.radii), ("masses", scene.masses)):
                d = f.create_dataset(name, data=np.asarray(a, dtype=np.float64))
                d.attrs["units"] = unit_of(name)
        else:
            if int(f.attrs["n"]) != n:
                raise ValueError(f"scene.n = {n} differs from the trajectory's {f.attrs['n']}")
            if bool(f.attrs["periodic"]) != bool(scene.periodic):
                raise ValueError("scene.periodic differs from the trajectory's domain kind")
            if not np.array_equal(f["radii"][()], np.asarray(scene.radii)):
                raise ValueError("scene.radii differ from the trajectory's radii")
        self._append("time", scene.time)
        self._append("step", scene.step, np.int64)
        for name in self.fields:
            self._append(name, getattr(scene, name))
        if scene.periodic:
            self._append("cell_matrix", scene.cell_matrix)
        else:
            self._append("walls", np.stack(scene.walls))
        if self.stress:
            for name, part in _STRESS_KEYS.items():
                self._append(name, scene.stress(part))
        if self.interactions is not None:
            self._append_interactions(scene.interactions())
        f.flush()
        return len(self) - 1

    def _append_interactions(self, inter: dict) -> None:
        g = self.file.get("interactions")
        if g is None:
            g = self.file.create_group("interactions")
            g.attrs["which"] = self.interactions
            d = g.create_dataset("offsets", data=np.zeros(1, np.int64), maxshape=(None,))
            d.attrs["units"] = "1"
            for name, (dtype, shape, unit) in _INTER_FIELDS.items():
                row_bytes = np.dtype(dtype).itemsize * int(np.prod(shape, dtype=int))
                d = g.create_dataset(
                    name,
                    shape=(0, *shape),
                    maxshape=(None, *shape),
                    dtype=dtype,
                    chunks=(max(1, 65536 // row_bytes), *shape),
                    compression=self.compression,
                )
                d.attrs["units"] = unit
        sel = _select(inter, self.interactions)
        p = int(np.count_nonzero(sel))
        offsets = g["offsets"]
        start = int(offsets[-1])
        for name, (dtype, shape, _) in _INTER_FIELDS.items():
            if name in inter:
                rows = np.asarray(inter[name])[sel]
            else:
                rows = np.zeros((p, *shape))
            d = g[name]
            d.resize(start + p, axis=0)
            d[start:] = rows.astype(dtype).reshape(p, *shape)
        # the offsets go last: a frame is listed only once all its rows are in
        offsets.resize(offsets.shape[0] + 1, axis=0)
        offsets[-1] = start + p

    def close(self) -> None:
        if self.file is not None and self.file.id.valid:
            self.file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


def _h5_open(h5py, path, mode, what):
    """h5py.File(path, mode), with a file that is not HDF5 reported as such (naming it)."""
    try:
        return h5py.File(path, mode)
    except (FileNotFoundError, IsADirectoryError, PermissionError, FileExistsError):
        raise
    except OSError as exc:
        if mode == "r" or Path(path).exists():
            raise _not_valid(path, what, exc) from None
        raise


def _check_frames(frames):
    """None, an int (not a bool) or a slice of ints."""
    if frames is None or isinstance(frames, slice):
        if isinstance(frames, slice):
            for part in (frames.start, frames.stop, frames.step):
                if part is not None and (
                    isinstance(part, (bool, np.bool_)) or not isinstance(part, (int, np.integer))
                ):
                    raise TypeError(f"frames: slice bounds must be ints, got {frames!r}")
            if frames.step is not None and frames.step < 1:
                raise ValueError(f"frames: the slice step must be >= 1, got {frames.step}")
        return frames
    if isinstance(frames, (bool, np.bool_)) or not isinstance(frames, (int, np.integer)):
        raise TypeError(f"frames must be None, an int or a slice, got {frames!r}")
    return int(frames)


def _read_h5_datasets(path, frames=None, what="wetdem HDF5 file"):
    h5py = _h5py()
    path = _check_path("path", path)
    frames = _check_frames(frames)
    data, units = {}, {}
    with _h5_open(h5py, path, "r", what) as f:
        if isinstance(frames, int) and "time" in f:
            count = int(f["time"].shape[0])
            if not -count <= frames < count:
                raise ValueError(f"frames = {frames} is out of range for {count} frames")

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and not name.startswith("interactions/"):
                per_frame = frames is not None and obj.shape and name not in ("radii", "masses")
                data[name] = obj[frames] if per_frame else obj[()]
                if "units" in obj.attrs:
                    units[name] = _unit_attr(obj)

        f.visititems(visit)
        attrs = {k: f.attrs[k] for k in f.attrs}
        if "interactions" in f and attrs.get("format") == _TRAJ_FORMAT:
            data["interactions"], units["interactions"] = _read_interactions(
                f["interactions"], frames
            )
    return data, units, attrs


def _unit_attr(obj) -> str:
    u = obj.attrs["units"]
    return u.decode() if isinstance(u, bytes) else str(u)


def _read_interactions(g, frames):
    """Per-frame dicts of the ragged interaction rows of frames ``frames`` (None: all)."""
    offsets = g["offsets"][()]
    n_frames = len(offsets) - 1
    picked = np.arange(n_frames)[frames if frames is not None else slice(None)]
    names = [n for n in _INTER_FIELDS if n in g]
    units = {n: _unit_attr(g[n]) for n in names}
    out = []
    for k in np.atleast_1d(picked):
        a, b = int(offsets[k]), int(offsets[k + 1])
        rows = {n: g[n][a:b] for n in names}
        for n in _INTER_BOOL:
            if n in rows:
                rows[n] = rows[n].astype(bool)
        out.append(rows)
    return (out[0] if np.ndim(picked) == 0 else out), units


def read_trajectory(path, frames=None, *, with_units: bool = False):
    """Read an :class:`H5Trajectory` file into a dict name -> numpy array.

    ``frames``: optional index (an int within the frame count; negative from the end) or
    slice (int bounds, step >= 1) along the frame axis (``radii`` and ``masses`` are always
    whole). A file that is not HDF5 raises a ValueError naming it. With ``with_units``,
    returns ``(data, units)`` with ``units`` a dict name -> unit string.

    A trajectory written with ``interactions`` has ``data["interactions"]``: a list with one
    dict per frame (a single dict when ``frames`` is an int) of the rows of that frame,
    name -> array (``i``, ``j``, ``image``, ``in_contact`` and ``bridge`` as bool,
    ``normal_force`` ..., see :class:`H5Trajectory`), and ``units["interactions"]`` a dict
    name -> unit.
    """
    with_units = _v.flag("with_units", with_units)
    data, units, attrs = _read_h5_datasets(path, frames, "wetdem trajectory (HDF5)")
    if attrs.get("format") != _TRAJ_FORMAT:
        raise ValueError(f"path: {path} is not a wetdem trajectory (no format attribute)")
    return (data, units) if with_units else data


def _history_columns(history, name="history") -> dict[str, np.ndarray]:
    if not isinstance(history, dict) or not history:
        raise ValueError(f"{name} must be a non-empty dict of name -> array")
    cols = {}
    length = None
    first = None
    for key, value in history.items():
        if not isinstance(key, str) or not key or "/" in key:
            raise ValueError(f"{name}: column names must be non-empty strings without '/': {key!r}")
        a = np.asarray(value)
        if a.dtype.kind not in "biuf":
            raise ValueError(f"{name}[{key!r}]: numeric values needed, got dtype {a.dtype}")
        if a.ndim == 0:
            raise ValueError(f"{name}[{key!r}]: one value per record needed, got a scalar")
        if length is None:
            length, first = a.shape[0], key
        elif a.shape[0] != length:
            raise ValueError(
                f"{name}[{key!r}] has {a.shape[0]} records but {name}[{first!r}] has {length}"
            )
        cols[key] = a
    return cols


def _check_units(units, cols) -> dict:
    if units is None:
        return {}
    if not isinstance(units, dict):
        raise TypeError(f"units must be a dict column -> unit string, got {type(units).__name__}")
    for key, unit in units.items():
        if key not in cols:
            raise ValueError(f"units[{key!r}]: no such column in history")
        if not isinstance(unit, str):
            raise TypeError(f"units[{key!r}] must be a str, got {unit!r}")
    return dict(units)


def write_history_h5(path, history: dict, *, units: dict | None = None, mode: str = "w") -> Path:
    """Write a history (dict name -> array of shape (R, ...), R records) to HDF5.

    One dataset per name (e.g. ``time`` (R,), ``stress`` (R, 3, 3)), with ``attrs["units"]``
    from ``units`` (dict name -> unit string) or else :func:`unit_of` where known. All arrays
    must have the same number of records R. ``mode``: "w" or "x" (h5py modes).
    """
    h5py = _h5py()
    path = _check_path("path", path)
    _check_choice("mode", mode, ("w", "x"))
    cols = _history_columns(history)
    units = _check_units(units, cols)
    with h5py.File(path, mode) as f:
        f.attrs["format"] = "wetdem-history"
        for key, a in cols.items():
            d = f.create_dataset(key, data=a)
            unit = units.get(key, unit_of(key))
            if unit is not None:
                d.attrs["units"] = unit
    return path


def read_history_h5(path, *, with_units: bool = False):
    """Read a :func:`write_history_h5` file: dict name -> array (and units with
    ``with_units``). A file that is not HDF5 raises a ValueError naming it."""
    with_units = _v.flag("with_units", with_units)
    data, units, _ = _read_h5_datasets(path, None, "wetdem history (HDF5)")
    return (data, units) if with_units else data


# ---------------------------------------------------------------------------- CSV
_XYZ = "xyz"


def _flatten_columns(cols: dict[str, np.ndarray]) -> dict[str, tuple[np.ndarray, str]]:
    """name -> (1-D array, base name); (R, 3) -> name_x..., (R, 3, 3) -> name_xx ...."""
    out = {}

    def add(name, a, base):
        if name in out:
            raise ValueError(
                f"history: column {name!r} (from {base!r}) clashes with the flattened column "
                f"of {out[name][1]!r}"
            )
        out[name] = (a, base)

    for key, a in cols.items():
        if a.ndim == 1:
            add(key, a, key)
        elif a.shape[1:] == (3,):
            for c in range(3):
                add(f"{key}_{_XYZ[c]}", a[:, c], key)
        elif a.shape[1:] == (3, 3):
            for r in range(3):
                for c in range(3):
                    add(f"{key}_{_XYZ[r]}{_XYZ[c]}", a[:, r, c], key)
        else:
            raise ValueError(
                f"history[{key!r}] has shape {a.shape}: CSV columns must be 1-D (R,), or (R, 3) "
                "vectors / (R, 3, 3) tensors (flattened to _x.. / _xx.. columns); use "
                "write_history_h5 for other shapes"
            )
    return out


def _fmt(a: np.ndarray) -> list[str]:
    if a.dtype.kind == "f":
        return [repr(float(x)) for x in a]  # shortest repr: exact float64 round trip
    return [str(int(x)) for x in a]


def write_history_csv(path, history: dict, *, units: dict | None = None, comment: bool = True):
    """Write a scalar history (dict name -> (R,) array) as comma-separated values.

    Columns must be 1-D with the same length R; (R, 3) vectors become ``name_x``, ``name_y``,
    ``name_z`` and (R, 3, 3) tensors ``name_xx``, ``name_xy``, ... ``name_zz`` (row-major);
    any other shape is refused (use :func:`write_history_h5`). Floats are written with their
    shortest exact representation (bit-exact round trip), integers and bools as integers.

    Layout: with ``comment``, a first line ``# units: name=unit, ...`` (units from ``units``
    or :func:`unit_of`, "?" when unknown), then a header line of column names, then one line
    per record. Read it with ``numpy.loadtxt(path, delimiter=",", skiprows=2)``,
    ``pandas.read_csv(path, comment="#")`` or :func:`read_history_csv`.
    """
    path = _check_path("path", path)
    comment = _v.flag("comment", comment)
    cols = _history_columns(history)
    units = _check_units(units, cols)
    flat = _flatten_columns(cols)
    for key in flat:
        if "," in key or '"' in key or "\n" in key:
            raise ValueError(f"history: column name {key!r} cannot hold ',', '\"' or newlines")
    lines = []
    if comment:
        parts = []
        for key, (_, base) in flat.items():
            unit = units.get(base, unit_of(base))
            parts.append(f"{key}={unit if unit is not None else '?'}")
        lines.append("# units: " + ", ".join(parts))
    lines.append(",".join(flat))
    texts = [_fmt(a) for a, _ in flat.values()]
    lines.extend(",".join(row) for row in zip(*texts))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def read_history_csv(path, *, with_units: bool = False):
    """Read a :func:`write_history_csv` file: dict column -> float64 (R,) array (flattened
    columns stay flat), and with ``with_units`` the units of the comment line."""
    path = _check_path("path", path)
    with_units = _v.flag("with_units", with_units)
    what = "wetdem history CSV"
    units = {}
    header = None
    rows = []
    try:
        with open(path, encoding="utf-8") as f:
            for lineno, line in enumerate(f, 1):
                line = line.rstrip("\n")
                if line.startswith("#"):
                    if line.startswith("# units:"):
                        for item in line[len("# units:") :].split(","):
                            k, _, u = item.strip().partition("=")
                            if k:
                                units[k] = u
                    continue
                if header is None:
                    header = line.split(",")
                elif line:
                    row = line.split(",")
                    if len(row) != len(header):
                        raise ValueError(
                            f"line {lineno} has {len(row)} values for {len(header)} columns"
                        )
                    try:
                        rows.append([float(x) for x in row])
                    except ValueError:
                        raise ValueError(
                            f"line {lineno} holds a value that is not a number"
                        ) from None
    except UnicodeDecodeError as exc:
        raise _not_valid(path, what, exc) from None
    except ValueError as exc:
        raise _not_valid(path, what, exc) from None
    if header is None:
        raise ValueError(f"path: {path} has no header line")
    a = np.array(rows, dtype=float).reshape(-1, len(header))
    data = {k: a[:, c].copy() for c, k in enumerate(header)}
    return (data, units) if with_units else data
