"""Result output (wetdem.io): VTU / PVD files for ParaView, HDF5 trajectories, histories.

References: the scene's own arrays (``scene.positions``, ``scene.interactions()``, ...), read
back from the files by an independent stdlib parser of the VTK XML format written here
(xml.etree + base64 + struct layout of the VTK file-format documentation), and, where
installed, by the VTK library's own reader and by meshio. Float64 must come back bit-exact.
"""

from __future__ import annotations

import base64
import csv
import xml.etree.ElementTree as ET
import zlib

import numpy as np
import pytest
from conftest import random_gas

import wetdem as wd
from wetdem import io

# ---------------------------------------------------------------------------- scenes

VTK_DTYPES = {"Float64": "<f8", "Float32": "<f4", "Int64": "<i8", "Int32": "<i4", "UInt8": "<u1"}


def lattice_scene(seed=3, steps=50, shear=0.1, m=3):
    """m^3 (default 27) spheres on a slightly compressed lattice in a periodic cell, the second
    cell vector tilted by ``shear`` (a non-symmetric cell matrix catches h vs h.T mix-ups):
    every sphere touches its 6 neighbours; with m = 3, 27 of the 81 bonds cross the cell
    faces (nonzero images)."""
    rng = np.random.default_rng(seed)
    r, a = 1e-3, 1.98e-3
    h = m * a * np.array([[1.0, shear, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    frac = (np.indices((m, m, m)).reshape(3, -1).T + 0.5) / m
    frac += rng.uniform(-0.003, 0.003, frac.shape)
    x = frac @ h.T
    radii = r * rng.uniform(0.99, 1.01, len(x))
    scene = wd.Scene(
        x,
        radii,
        wd.Material.linear(young=50e6),
        wd.PeriodicCell(h),
        velocities=rng.normal(0, 0.01, x.shape),
        angular_velocities=rng.normal(0, 1.0, x.shape),
        interaction_range=0.2e-3,
    )
    scene.run(steps)
    return scene


def wall_scene():
    pos, radii, edge = random_gas(30, 0.4e-3, 0.6e-3, solid_fraction=0.2, periodic=False, seed=2)
    scene = wd.Scene(
        pos,
        radii,
        wd.Material.linear(young=50e6),
        wd.WallBox([0, 0, 0], [edge] * 3),
        gravity=[0, 0, -9.81],
        velocities=np.random.default_rng(1).normal(0, 0.05, pos.shape),
    )
    scene.run(200)
    return scene


class BridgedScene:
    """A real scene whose interactions() marks some rows as liquid bridges with made-up
    capillary forces and volumes (the Python API to create bridges is not there yet)."""

    def __init__(self, scene, rows):
        self._scene = scene
        self._rows = np.asarray(rows)

    def __getattr__(self, name):
        return getattr(self._scene, name)

    def interactions(self):
        d = self._scene.interactions()
        d["bridge"] = np.zeros(len(d["i"]), bool)
        d["bridge"][self._rows] = True
        d["capillary_force"] = np.where(d["bridge"], 1e-4 * (1 + np.arange(len(d["i"]))), 0.0)
        d["bridge_volume"] = np.where(d["bridge"], 1e-12 * np.sqrt(2.0 + np.arange(len(d["i"]))), 0)
        return d


@pytest.fixture(scope="module", autouse=True)
def one_thread():
    # Scenes here are tiny (<= 30 spheres): one thread avoids OpenMP barrier costs, which
    # were measured at ~30 ms per step with 2 threads on a loaded 2-core machine.
    with wd.num_threads(1):
        yield


@pytest.fixture(scope="module")
def periodic(one_thread):
    return lattice_scene()


# ---------------------------------------------------------------------------- stdlib reader


def _b64_chars(nbytes):
    return 4 * ((nbytes + 2) // 3)


def _decode_zlib(elem, appended, header_dtype):
    """Raw bytes of one zlib-compressed DataArray, following the VTK file-format document:
    header [n_blocks, block_size, last_partial_size, compressed sizes...], then the blocks."""
    hsize = header_dtype.itemsize
    if elem.get("format") == "appended":
        off = int(elem.get("offset"))
        nb = int(np.frombuffer(appended[off : off + hsize], header_dtype)[0])
        head = np.frombuffer(appended[off : off + (3 + nb) * hsize], header_dtype)
        body = appended[off + (3 + nb) * hsize :]
    else:
        assert elem.get("format") == "binary"
        text = "".join(elem.text.split())
        first = base64.b64decode(text[: _b64_chars(3 * hsize)])
        nb = int(np.frombuffer(first[:hsize], header_dtype)[0])
        nhead = _b64_chars((3 + nb) * hsize)  # the header is its own base64 stream
        head = np.frombuffer(base64.b64decode(text[:nhead])[: (3 + nb) * hsize], header_dtype)
        body = base64.b64decode(text[nhead:])
    block, last = int(head[1]), int(head[2])
    sizes = [int(c) for c in head[3:]]
    raw, pos = b"", 0
    for k, c in enumerate(sizes):
        chunk = zlib.decompress(body[pos : pos + c])
        pos += c
        full = k < nb - 1 or last == 0
        assert len(chunk) == (block if full else last)
        raw += chunk
    if elem.get("format") == "binary":
        assert pos == len(body)
    return raw


def _decode(elem, appended, header_dtype, compressed=False):
    """Values of one DataArray element (appended raw or base64 inline, zlib or not)."""
    dtype = np.dtype(VTK_DTYPES[elem.get("type")])
    hsize = header_dtype.itemsize
    if compressed:
        raw = _decode_zlib(elem, appended, header_dtype)
    elif elem.get("format") == "appended":
        off = int(elem.get("offset"))
        nbytes = int(np.frombuffer(appended[off : off + hsize], header_dtype)[0])
        raw = appended[off + hsize : off + hsize + nbytes]
        assert len(raw) == nbytes
    else:
        assert elem.get("format") == "binary"
        text = "".join(elem.text.split())
        nhead = 4 * ((hsize + 2) // 3)  # header: its own base64 stream
        nbytes = int(np.frombuffer(base64.b64decode(text[:nhead]), header_dtype)[0])
        raw = base64.b64decode(text[nhead:])
        assert len(raw) == nbytes
    a = np.frombuffer(raw, dtype).copy()
    ncomp = int(elem.get("NumberOfComponents", "1"))
    return a.reshape(-1, ncomp) if ncomp > 1 else a


def read_vtu_stdlib(path):
    """Parse a VTU written by wetdem.io with the standard library only."""
    data = path.read_bytes()
    appended = b""
    marker = b'<AppendedData encoding="raw">'
    if marker in data:
        head, rest = data.split(marker)
        start = rest.index(b"_") + 1
        end = rest.rindex(b"</AppendedData>")
        appended = rest[start:end]
        xml = head + b"</VTKFile>"
    else:
        xml = data
    root = ET.fromstring(xml)
    assert root.get("type") == "UnstructuredGrid"
    assert root.get("version") in ("0.1", "1.0")
    assert root.get("byte_order") == "LittleEndian"
    header_dtype = np.dtype("<u8" if root.get("header_type") == "UInt64" else "<u4")
    compressor = root.get("compressor")
    assert compressor in (None, "vtkZLibDataCompressor")
    zipped = compressor is not None

    grid = root.find("UnstructuredGrid")
    piece = grid.find("Piece")
    out = {
        "n_points": int(piece.get("NumberOfPoints")),
        "n_cells": int(piece.get("NumberOfCells")),
        "vtk_types": {},
        "compressed": zipped,
    }
    for section in ("PointData", "CellData"):
        out[section] = {}
        for e in piece.find(section).findall("DataArray"):
            out[section][e.get("Name")] = _decode(e, appended, header_dtype, zipped)
            out["vtk_types"][e.get("Name")] = e.get("type")
    out["FieldData"] = {}
    fd = grid.find("FieldData")
    if fd is not None:
        for e in fd.findall("DataArray"):
            a = _decode(e, appended, header_dtype, zipped)
            assert a.size == int(e.get("NumberOfTuples"))
            out["FieldData"][e.get("Name")] = a
    out["points"] = _decode(piece.find("Points/DataArray"), appended, header_dtype, zipped)
    cells = {e.get("Name"): e for e in piece.find("Cells").findall("DataArray")}
    for name in ("connectivity", "offsets", "types"):
        out[name] = _decode(cells[name], appended, header_dtype, zipped)
    out["points"] = out["points"].reshape(-1, 3)
    assert out["points"].shape[0] == out["n_points"]
    assert out["offsets"].shape[0] == out["types"].shape[0] == out["n_cells"]
    return out


def expected_bridge_counts(inter, n):
    """Loop reference for io.bridge_counts."""
    c = np.zeros(n, int)
    for i, j, b in zip(inter["i"], inter["j"], inter["bridge"]):
        if b:
            c[i] += 1
            c[j] += 1
    return c


# ---------------------------------------------------------------------------- particles


def check_particles(g, scene):
    inter = scene.interactions()
    n = scene.n
    assert g["n_points"] == n and g["n_cells"] == n
    assert np.array_equal(g["points"], scene.positions)
    pd = g["PointData"]
    for name, ref in [
        ("radius", scene.radii),
        ("mass", scene.masses),
        ("velocity", scene.velocities),
        ("angular_velocity", scene.angular_velocities),
        ("force", scene.forces),
        ("torque", scene.torques),
    ]:
        assert pd[name].dtype == np.float64 and g["vtk_types"][name] == "Float64"
        assert np.array_equal(pd[name], ref), name
    assert np.array_equal(pd["id"], np.arange(n))
    assert np.array_equal(pd["bridge_count"], expected_bridge_counts(inter, n))
    contacts = np.zeros(n, int)
    for i, j in zip(inter["i"][inter["in_contact"]], inter["j"][inter["in_contact"]]):
        contacts[i] += 1
        contacts[j] += 1
    assert np.array_equal(pd["contact_count"], contacts)
    # vertex cells, one per point
    assert np.array_equal(g["connectivity"], np.arange(n))
    assert np.array_equal(g["offsets"], np.arange(1, n + 1))
    assert np.all(g["types"] == 1)
    assert g["FieldData"]["TimeValue"][0] == scene.time
    assert g["FieldData"]["step"][0] == scene.step


@pytest.mark.parametrize("encoding", ["raw", "base64"])
def test_particles_vtu_stdlib_exact(periodic, tmp_path, encoding):
    # Reference: the scene's arrays, bit for bit; bridge counts from a loop over the rows.
    scene = BridgedScene(periodic, rows=[0, 3, 5])
    path = io.write_vtu(scene, tmp_path / "p.vtu", encoding=encoding)
    g = read_vtu_stdlib(path)
    check_particles(g, scene)
    assert g["PointData"]["bridge_count"].sum() == 6  # 3 bridges, two ends each


def test_particles_vtu_wall_scene(tmp_path):
    scene = wall_scene()
    check_particles(read_vtu_stdlib(io.write_vtu(scene, tmp_path / "w.vtu")), scene)


def test_particles_vtu_vtk_reader(periodic, tmp_path):
    # Reference: VTK's own XML reader (what ParaView uses) must agree with the scene.
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    for encoding in ("raw", "base64"):
        path = io.write_vtu(periodic, tmp_path / f"p_{encoding}.vtu", encoding=encoding)
        reader = vtk.vtkXMLUnstructuredGridReader()
        reader.SetFileName(str(path))
        reader.Update()
        assert reader.GetErrorCode() == 0
        grid = reader.GetOutput()
        assert grid.GetNumberOfPoints() == periodic.n
        assert grid.GetNumberOfCells() == periodic.n
        assert np.array_equal(vtk_to_numpy(grid.GetPoints().GetData()), periodic.positions)
        pd = grid.GetPointData()
        assert np.array_equal(vtk_to_numpy(pd.GetArray("velocity")), periodic.velocities)
        assert np.array_equal(vtk_to_numpy(pd.GetArray("radius")), periodic.radii)
        assert np.array_equal(vtk_to_numpy(pd.GetArray("torque")), periodic.torques)
        assert grid.GetCellType(0) == vtk.VTK_VERTEX
        time = vtk_to_numpy(grid.GetFieldData().GetArray("TimeValue"))
        assert time[0] == periodic.time


def test_particles_vtu_meshio(periodic, tmp_path):
    # Reference: meshio's independent VTU reader.
    meshio = pytest.importorskip("meshio")
    for encoding in ("raw", "base64"):
        m = meshio.read(io.write_vtu(periodic, tmp_path / f"p_{encoding}.vtu", encoding=encoding))
        assert np.array_equal(m.points, periodic.positions)
        assert [c.type for c in m.cells] == ["vertex"]
        assert np.array_equal(m.point_data["force"], periodic.forces)
        assert np.array_equal(m.point_data["angular_velocity"], periodic.angular_velocities)
        assert np.array_equal(m.point_data["mass"], periodic.masses)
        assert m.field_data["step"][0] == periodic.step


# ---------------------------------------------------------------------------- interactions


@pytest.mark.parametrize("which", ["contacts", "bridges", "active", "all"])
@pytest.mark.parametrize("encoding", ["raw", "base64"])
def test_interactions_vtu_stdlib_exact(periodic, tmp_path, which, encoding):
    # Reference: scene.interactions() rows selected by their flags; line ends x_i and the
    # image of j, x_j + h @ image, computed here.
    dry = periodic.interactions()
    loose = np.flatnonzero(~dry["in_contact"])
    assert len(loose) >= 1  # a candidate pair out of contact
    # bridges on two contacts and on one pair out of contact; other loose pairs: neither
    scene = BridgedScene(periodic, rows=[1, 2, loose[0]])
    inter = scene.interactions()
    inter_rows = np.arange(len(inter["i"]))
    sel = {
        "contacts": inter["in_contact"],
        "bridges": inter["bridge"],
        "active": inter["in_contact"] | inter["bridge"],
        "all": np.ones(len(inter_rows), bool),
    }[which]
    assert sel.sum() > 0
    path = io.write_interactions_vtu(scene, tmp_path / "i.vtu", which, encoding=encoding)
    g = read_vtu_stdlib(path)
    p = int(sel.sum())
    assert g["n_cells"] == p and g["n_points"] == 2 * p
    assert np.all(g["types"] == 3)
    assert np.array_equal(g["connectivity"], np.arange(2 * p))
    assert np.array_equal(g["offsets"], 2 * np.arange(1, p + 1))
    cd = g["CellData"]
    x = scene.positions
    h = scene.cell_matrix
    for k, row in enumerate(inter_rows[sel]):
        i, j = inter["i"][row], inter["j"][row]
        assert cd["i"][k] == i and cd["j"][k] == j
        assert np.array_equal(g["points"][2 * k], x[i])
        assert np.array_equal(g["points"][2 * k + 1], x[j] + h @ inter["image"][row])
    for name in ("normal_force", "tangential_force", "force", "branch", "gap", "normal"):
        assert g["vtk_types"][name] == "Float64"
        assert np.array_equal(cd[name], inter[name][sel]), name
    for name in ("capillary_force", "bridge_volume"):
        assert np.array_equal(cd[name], inter[name][sel]), name
    assert np.array_equal(cd["image"], inter["image"][sel])
    assert np.array_equal(cd["in_contact"], inter["in_contact"][sel].astype(int))
    assert np.array_equal(cd["bridge"], inter["bridge"][sel].astype(int))
    # lines do not wrap: each is the branch vector (to rounding), shorter than the cell
    seg = g["points"][1::2] - g["points"][0::2]
    assert np.allclose(seg, inter["branch"][sel], rtol=0, atol=1e-15)
    assert np.all(np.linalg.norm(seg, axis=1) < 2.2e-3)


def test_interactions_cross_the_cell(periodic):
    # The lattice must have contacts through the cell faces, or the image test above is idle.
    inter = periodic.interactions()
    crossing = np.any(inter["image"] != 0, axis=1) & inter["in_contact"]
    assert crossing.sum() >= 20


def test_interactions_empty_selection(periodic, tmp_path):
    # No bridges in a dry scene: a valid file with no cells.
    g = read_vtu_stdlib(io.write_interactions_vtu(periodic, tmp_path / "b.vtu", "bridges"))
    assert g["n_cells"] == 0 and g["n_points"] == 0
    assert g["CellData"]["normal_force"].shape == (0,)


def test_interactions_empty_selection_vtk_reader(periodic, tmp_path):
    vtk = pytest.importorskip("vtk")
    io.write_interactions_vtu(periodic, tmp_path / "b.vtu", "bridges")
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(tmp_path / "b.vtu"))
    reader.Update()
    assert reader.GetErrorCode() == 0 and reader.GetOutput().GetNumberOfCells() == 0


def test_interactions_vtk_reader(periodic, tmp_path):
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    inter = periodic.interactions()
    sel = inter["in_contact"]
    path = io.write_interactions_vtu(periodic, tmp_path / "c.vtu", "contacts")
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(path))
    reader.Update()
    grid = reader.GetOutput()
    assert grid.GetNumberOfCells() == sel.sum()
    assert grid.GetCellType(0) == vtk.VTK_LINE
    cd = grid.GetCellData()
    assert np.array_equal(vtk_to_numpy(cd.GetArray("normal_force")), inter["normal_force"][sel])
    assert np.array_equal(vtk_to_numpy(cd.GetArray("force")), inter["force"][sel])


def test_interactions_meshio(periodic, tmp_path):
    meshio = pytest.importorskip("meshio")
    inter = periodic.interactions()
    m = meshio.read(io.write_interactions_vtu(periodic, tmp_path / "a.vtu", "all"))
    assert [c.type for c in m.cells] == ["line"]
    assert np.array_equal(m.cell_data["tangential_force"][0], inter["tangential_force"])
    assert np.array_equal(m.points[0::2], periodic.positions[inter["i"]])


# ---------------------------------------------------------------------------- domain


def test_domain_outline_periodic_and_walls(tmp_path):
    # Reference: corners sum of cell-vector subsets / box lower-upper; 12 edges whose vectors
    # are the three cell vectors (4 each).
    scene = lattice_scene(steps=5)
    g = read_vtu_stdlib(io.write_domain_vtu(scene, tmp_path / "d.vtu"))
    h = scene.cell_matrix
    assert g["n_points"] == 8 and g["n_cells"] == 12
    corners = {tuple(c) for c in g["points"]}
    expect = {tuple(h @ np.array([a, b, c])) for a in (0, 1) for b in (0, 1) for c in (0, 1)}
    assert corners == expect
    conn = g["connectivity"].reshape(12, 2)
    edges = g["points"][conn[:, 1]] - g["points"][conn[:, 0]]
    for k in range(3):
        assert np.sum(np.all(np.isclose(np.abs(edges), np.abs(h[:, k]), atol=0), axis=1)) == 4
    assert g["FieldData"]["volume"][0] == scene.volume
    walls = wall_scene()
    g = read_vtu_stdlib(io.write_domain_vtu(walls, tmp_path / "w.vtu", encoding="base64"))
    lo, hi = walls.walls
    assert np.array_equal(g["points"].min(axis=0), lo)
    assert np.array_equal(g["points"].max(axis=0), hi)
    assert g["FieldData"]["periodic"][0] == 0


# ---------------------------------------------------------------------------- series


def read_pvd(path):
    root = ET.parse(path).getroot()
    assert root.get("type") == "Collection"
    return [(float(d.get("timestep")), d.get("file")) for d in root.iter("DataSet")]


def test_series_pvd_lists_frames_with_times(tmp_path):
    # Reference: scene.time at each write; every listed file holds that frame's positions.
    scene = lattice_scene(steps=0)
    times, positions = [], []
    with io.VTKSeries(tmp_path / "out", prefix="run") as series:
        for _ in range(3):
            scene.run(7)
            series.write(scene)
            times.append(scene.time)
            positions.append(np.array(scene.positions))
            # the collection is valid after every frame
            assert len(read_pvd(series.pvd_path("particles"))) == len(times)
    for kind in ("particles", "interactions", "domain"):
        frames = read_pvd(tmp_path / "out" / f"run_{kind}.pvd")
        assert [t for t, _ in frames] == times
        assert [f for _, f in frames] == [f"run_{kind}_{k:06d}.vtu" for k in range(3)]
        for _, f in frames:
            assert (tmp_path / "out" / f).is_file()
    frames = read_pvd(tmp_path / "out" / "run_particles.pvd")
    for (t, f), x in zip(frames, positions):
        g = read_vtu_stdlib(tmp_path / "out" / f)
        assert np.array_equal(g["points"], x)
        assert g["FieldData"]["TimeValue"][0] == t
    assert series.times == times


def test_series_append_and_time_order(tmp_path):
    scene = lattice_scene(steps=1)
    with io.VTKSeries(tmp_path, which=None, domain=False) as s:
        s.write(scene)
        with pytest.raises(ValueError, match=r"scene\.time"):
            s.write(scene)  # same time twice
    assert not (tmp_path / "frame_interactions.pvd").exists()
    scene.run(3)
    with io.VTKSeries(tmp_path, which=None, domain=False, mode="a") as s:
        assert s.write(scene) == 1
    frames = read_pvd(tmp_path / "frame_particles.pvd")
    assert [f for _, f in frames] == ["frame_particles_000000.vtu", "frame_particles_000001.vtu"]
    assert frames[1][0] == scene.time


# ---------------------------------------------------------------------------- HDF5


def test_h5_trajectory_round_trip_exact(tmp_path):
    # Reference: the arrays of the scene at each write, bit for bit; units on every dataset.
    pytest.importorskip("h5py")
    scene = lattice_scene(steps=0)
    ref = {k: [] for k in ("time", "step", "positions", "velocities", "forces", "cell_matrix")}
    stresses = []
    path = tmp_path / "t.h5"
    with io.H5Trajectory(path, fields=("positions", "velocities", "forces")) as traj:
        for _ in range(4):
            scene.run(5)
            traj.write(scene)
            for k in ref:
                ref[k].append(np.array(getattr(scene, k)))
            stresses.append([scene.stress(p) for p in ("total", "contact", "capillary")])
        assert len(traj) == 4
    data, units = io.read_trajectory(path, with_units=True)
    for k, v in ref.items():
        assert data[k].shape == np.shape(v)
        assert np.array_equal(data[k], np.array(v)), k
    stresses = np.array(stresses)
    assert np.array_equal(data["stress"], stresses[:, 0])
    assert np.array_equal(data["stress_contact"], stresses[:, 1])
    assert np.array_equal(data["stress_capillary"], stresses[:, 2])
    assert np.array_equal(data["radii"], scene.radii)
    assert np.array_equal(data["masses"], scene.masses)
    assert "angular_velocities" not in data and "walls" not in data
    assert units["positions"] == "m" and units["velocities"] == "m/s"
    assert units["forces"] == "N" and units["stress"] == "Pa" and units["time"] == "s"
    assert units["radii"] == "m" and units["masses"] == "kg" and units["cell_matrix"] == "m"
    assert set(units) == set(data)
    # frames selection
    part = io.read_trajectory(path, frames=slice(1, 3))
    assert np.array_equal(part["positions"], np.array(ref["positions"][1:3]))
    assert part["radii"].shape == (scene.n,)


def test_h5_trajectory_walls_append_and_checks(tmp_path):
    h5py = pytest.importorskip("h5py")
    scene = wall_scene()
    path = tmp_path / "w.h5"
    with io.H5Trajectory(path, stress=False) as traj:
        traj.write(scene)
    scene.run(10)
    with io.H5Trajectory(path, mode="a") as traj:
        traj.write(scene)
        with pytest.raises(ValueError, match=r"scene\.n"):
            traj.write(lattice_scene(steps=0))
    data = io.read_trajectory(path)
    assert data["walls"].shape == (2, 2, 3)
    assert np.array_equal(data["walls"][1], np.stack(scene.walls))
    assert np.array_equal(data["angular_velocities"][1], scene.angular_velocities)
    assert data["time"][1] == scene.time and "stress" not in data
    with h5py.File(path, "r") as f:
        assert f["positions"].maxshape == (None, scene.n, 3)
        assert f["walls"].attrs["units"] == "m"
    with pytest.raises(ValueError, match="mode"):
        io.H5Trajectory(tmp_path / "x.h5", mode="r+")
    with pytest.raises(ValueError, match="fields"):
        io.H5Trajectory(tmp_path / "x.h5", fields=("positions", "spin"))
    with pytest.raises(ValueError, match="path"):
        io.H5Trajectory(tmp_path / "missing.h5", mode="a")


def history_example(r=5):
    rng = np.random.default_rng(7)
    return {
        "time": np.linspace(0, 1e-3, r) + rng.uniform(0, 1e-9, r),
        "step": np.arange(r) * 100,
        "porosity": rng.uniform(0.3, 0.5, r),
        "stress": rng.normal(0, 1e4, (r, 3, 3)),
        "wall_forces": rng.normal(0, 1, (r, 6)),
        "kinetic_translational": rng.uniform(0, 1e-9, r),
    }


def test_history_h5_round_trip(tmp_path):
    pytest.importorskip("h5py")
    hist = history_example()
    path = io.write_history_h5(tmp_path / "h.h5", hist, units={"porosity": "-"})
    data, units = io.read_history_h5(path, with_units=True)
    assert set(data) == set(hist)
    for k, v in hist.items():
        assert data[k].dtype == v.dtype and np.array_equal(data[k], v), k
    assert units == {
        "time": "s",
        "step": "1",
        "porosity": "-",
        "stress": "Pa",
        "wall_forces": "N",
        "kinetic_translational": "J",
    }


# ---------------------------------------------------------------------------- CSV


def test_history_csv_round_trip_numpy_and_csv(tmp_path):
    # Reference: the history dict; read back by numpy.loadtxt and by the csv module.
    hist = history_example()
    del hist["wall_forces"]  # (R, 6) has no named flattening
    path = io.write_history_csv(tmp_path / "h.csv", hist)
    names = ["time", "step", "porosity"]
    names += [f"stress_{a}{b}" for a in "xyz" for b in "xyz"]
    names += ["kinetic_translational"]
    lines = path.read_text().splitlines()
    assert lines[0].startswith("# units: time=s, step=1, porosity=1, stress_xx=Pa")
    assert lines[1].split(",") == names
    a = np.loadtxt(path, delimiter=",", skiprows=2)
    assert a.shape == (5, len(names))
    assert np.array_equal(a[:, 0], hist["time"])
    assert np.array_equal(a[:, 1], hist["step"])
    assert np.array_equal(a[:, 3:12], hist["stress"].reshape(5, 9))
    assert np.array_equal(a[:, 12], hist["kinetic_translational"])
    with open(path, newline="") as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    assert [float(r["stress_yz"]) for r in rows] == list(hist["stress"][:, 1, 2])
    assert [r["step"] for r in rows] == [str(s) for s in hist["step"]]
    data, units = io.read_history_csv(path, with_units=True)
    assert list(data) == names and units["stress_zz"] == "Pa"
    assert np.array_equal(data["porosity"], hist["porosity"])


def test_history_csv_vectors_and_no_comment(tmp_path):
    v = np.arange(12.0).reshape(4, 3) / 7
    path = io.write_history_csv(tmp_path / "v.csv", {"x": v, "n": [1, 2, 3, 4]}, comment=False)
    lines = path.read_text().splitlines()
    assert lines[0] == "x_x,x_y,x_z,n"
    a = np.loadtxt(path, delimiter=",", skiprows=1)
    assert np.array_equal(a[:, :3], v) and np.array_equal(a[:, 3], [1, 2, 3, 4])


# ---------------------------------------------------------------------------- validation


def test_validation_names_the_parameter(periodic, tmp_path):
    with pytest.raises(ValueError, match="which"):
        io.write_interactions_vtu(periodic, tmp_path / "x.vtu", which="chains")
    with pytest.raises(ValueError, match="encoding"):
        io.write_vtu(periodic, tmp_path / "x.vtu", encoding="ascii")
    with pytest.raises(ValueError, match="which"):
        io.VTKSeries(tmp_path, which="forces")
    with pytest.raises(ValueError, match="prefix"):
        io.VTKSeries(tmp_path, prefix="a/b")
    with pytest.raises(TypeError, match="path"):
        io.write_vtu(periodic, 3)
    hist = {"time": np.zeros(3), "stress": np.zeros((3, 2, 2))}
    with pytest.raises(ValueError, match=r"history\['stress'\].*\(3, 2, 2\)"):
        io.write_history_csv(tmp_path / "x.csv", hist)
    with pytest.raises(ValueError, match=r"history\['b'\] has 2 records but history\['a'\] has 3"):
        io.write_history_csv(tmp_path / "x.csv", {"a": [1, 2, 3], "b": [1, 2]})
    with pytest.raises(ValueError, match=r"history\['a'\].*scalar"):
        io.write_history_csv(tmp_path / "x.csv", {"a": 1.0})
    with pytest.raises(ValueError, match="units"):
        io.write_history_csv(tmp_path / "x.csv", {"a": [1.0]}, units={"b": "m"})
    with pytest.raises(ValueError, match="clash"):
        io.write_history_csv(tmp_path / "x.csv", {"s": np.zeros((2, 3)), "s_x": [0, 1]})
    with pytest.raises(ValueError, match="history"):
        io.write_history_csv(tmp_path / "x.csv", {})
    with pytest.raises(ValueError, match="numeric"):
        io.write_history_csv(tmp_path / "x.csv", {"a": ["u", "v"]})
    pytest.importorskip("h5py")
    with pytest.raises(ValueError, match=r"history\['b'\] has 1 records"):
        io.write_history_h5(tmp_path / "x.h5", {"a": [1, 2], "b": [3]})


def test_unit_of():
    assert io.unit_of("stress_xx") == "Pa" and io.unit_of("strain_rate") == "1/s"
    assert io.unit_of("strain") == "1" and io.unit_of("boundary_work") == "J"
    assert io.unit_of("colour") is None


# ---------------------------------------------------------------------------- compressed VTU


def same_vtu(a, b):
    """Every array of two read_vtu_stdlib results is identical (values, dtype, shape)."""
    assert a["n_points"] == b["n_points"] and a["n_cells"] == b["n_cells"]
    assert a["vtk_types"] == b["vtk_types"]
    for section in ("PointData", "CellData", "FieldData"):
        assert a[section].keys() == b[section].keys()
        for name, x in a[section].items():
            y = b[section][name]
            assert x.dtype == y.dtype and np.array_equal(x, y), (section, name)
    for name in ("points", "connectivity", "offsets", "types"):
        assert a[name].dtype == b[name].dtype and np.array_equal(a[name], b[name]), name


WRITERS = {
    "particles": lambda s, p, **kw: io.write_vtu(s, p, **kw),
    "interactions": lambda s, p, **kw: io.write_interactions_vtu(s, p, "all", **kw),
    "domain": lambda s, p, **kw: io.write_domain_vtu(s, p, **kw),
}


@pytest.fixture(scope="module")
def big_periodic(one_thread):
    # 1728 spheres: positions are 41 KB and interaction forces 124 KB, more than one 32 KiB
    # zlib block, so the multi-block layout (full blocks + a partial last one) is exercised.
    return BridgedScene(lattice_scene(m=12, steps=2), rows=np.arange(0, 5000, 7))


@pytest.mark.parametrize("kind", list(WRITERS))
@pytest.mark.parametrize("encoding", ["raw", "base64"])
@pytest.mark.parametrize("size", ["small", "big"])
def test_compressed_vtu_identical_to_uncompressed(
    periodic, big_periodic, tmp_path, kind, encoding, size
):
    # Reference: the uncompressed file of the same frame, read by the stdlib parser (which
    # decodes VTK's zlib block layout itself): every array identical, bit for bit.
    scene = BridgedScene(periodic, rows=[0, 3, 5]) if size == "small" else big_periodic
    plain = WRITERS[kind](scene, tmp_path / "plain.vtu", encoding=encoding)
    packed = WRITERS[kind](scene, tmp_path / "packed.vtu", encoding=encoding, compress=True)
    a, b = read_vtu_stdlib(plain), read_vtu_stdlib(packed)
    assert not a["compressed"] and b["compressed"]
    same_vtu(a, b)
    if size == "big" and kind != "domain":
        assert packed.stat().st_size < 0.9 * plain.stat().st_size


def test_compressed_vtu_multiblock_layout(big_periodic, tmp_path):
    # The header of the positions array: ceil(nbytes / 32768) blocks, last partial size.
    path = io.write_vtu(big_periodic, tmp_path / "p.vtu", compress=True)
    data = path.read_bytes()
    root = ET.fromstring(data.split(b"<AppendedData")[0] + b"</VTKFile>")
    elem = root.find("UnstructuredGrid/Piece/Points/DataArray")
    appended = data[data.rindex(b'encoding="raw">') :]
    appended = appended[appended.index(b"_") + 1 :]
    off = int(elem.get("offset"))
    nbytes = big_periodic.n * 3 * 8
    head = np.frombuffer(appended[off : off + 24], "<u8")
    assert list(head) == [-(-nbytes // 32768), 32768, nbytes % 32768]


@pytest.mark.parametrize("encoding", ["raw", "base64"])
def test_compressed_vtu_meshio(periodic, big_periodic, tmp_path, encoding):
    # Reference: meshio's reader on the uncompressed file of the same frame.
    # (meshio 5.3 cannot read the uncompressed raw domain file, whose field data it
    # misparses, nor files with no cells; VTK reads both. So particles and interactions.)
    meshio = pytest.importorskip("meshio")
    for scene in (BridgedScene(periodic, rows=[1, 2]), big_periodic):
        for kind in ("particles", "interactions"):
            write = WRITERS[kind]
            m0 = meshio.read(write(scene, tmp_path / f"{kind}0.vtu", encoding=encoding))
            m1 = meshio.read(
                write(scene, tmp_path / f"{kind}1.vtu", encoding=encoding, compress=True)
            )
            assert np.array_equal(m0.points, m1.points), kind
            assert [c.type for c in m0.cells] == [c.type for c in m1.cells]
            for c0, c1 in zip(m0.cells, m1.cells):
                assert np.array_equal(c0.data, c1.data)
            for d0, d1 in ((m0.point_data, m1.point_data), (m0.field_data, m1.field_data)):
                assert d0.keys() == d1.keys()
                for name in d0:
                    assert np.array_equal(d0[name], d1[name]), (kind, name)
            assert m0.cell_data.keys() == m1.cell_data.keys()
            for name in m0.cell_data:
                assert np.array_equal(m0.cell_data[name][0], m1.cell_data[name][0]), name
    m = meshio.read(tmp_path / "particles1.vtu")
    assert np.array_equal(m.points, big_periodic.positions)
    assert np.array_equal(m.point_data["velocity"], big_periodic.velocities)


@pytest.mark.parametrize("encoding", ["raw", "base64"])
def test_compressed_vtu_vtk_reader(big_periodic, periodic, tmp_path, encoding):
    # Reference: VTK's own XML reader (ParaView's) on compressed files vs the scene.
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    def read(path):
        reader = vtk.vtkXMLUnstructuredGridReader()
        reader.SetFileName(str(path))
        reader.Update()
        assert reader.GetErrorCode() == 0
        return reader.GetOutput()

    scene = big_periodic
    grid = read(io.write_vtu(scene, tmp_path / "p.vtu", encoding=encoding, compress=True))
    assert grid.GetNumberOfPoints() == scene.n
    assert np.array_equal(vtk_to_numpy(grid.GetPoints().GetData()), scene.positions)
    pd = grid.GetPointData()
    assert np.array_equal(vtk_to_numpy(pd.GetArray("force")), scene.forces)
    assert np.array_equal(vtk_to_numpy(pd.GetArray("id")), np.arange(scene.n))
    inter = scene.interactions()
    path = io.write_interactions_vtu(
        scene, tmp_path / "i.vtu", "all", encoding=encoding, compress=True
    )
    grid = read(path)
    assert grid.GetNumberOfCells() == len(inter["i"])
    cd = grid.GetCellData()
    for name in ("normal_force", "force", "capillary_force", "bridge_volume"):
        assert np.array_equal(vtk_to_numpy(cd.GetArray(name)), inter[name]), name
    # an empty selection compressed: zero blocks
    empty = read(
        io.write_interactions_vtu(
            periodic, tmp_path / "b.vtu", "bridges", encoding=encoding, compress=True
        )
    )
    assert empty.GetNumberOfCells() == 0


def test_compressed_empty_selection_stdlib(periodic, tmp_path):
    g = read_vtu_stdlib(
        io.write_interactions_vtu(periodic, tmp_path / "b.vtu", "bridges", compress=True)
    )
    assert g["compressed"] and g["n_cells"] == 0 and g["CellData"]["normal_force"].shape == (0,)


def test_series_compressed(tmp_path):
    # Reference: an uncompressed series of the same frames.
    scene = lattice_scene(steps=0)
    with io.VTKSeries(tmp_path / "a") as plain, io.VTKSeries(tmp_path / "b", compress=True) as z:
        for _ in range(2):
            scene.run(3)
            plain.write(scene)
            z.write(scene)
    for kind in ("particles", "interactions", "domain"):
        for k in range(2):
            name = f"frame_{kind}_{k:06d}.vtu"
            a = read_vtu_stdlib(tmp_path / "a" / name)
            b = read_vtu_stdlib(tmp_path / "b" / name)
            assert b["compressed"] and not a["compressed"]
            same_vtu(a, b)
    with pytest.raises(TypeError, match="compress"):
        io.VTKSeries(tmp_path / "c", compress="zlib")
    with pytest.raises(TypeError, match="compress"):
        io.write_vtu(scene, tmp_path / "x.vtu", compress=1)


# ---------------------------------------------------------------------------- HDF5 interactions


@pytest.mark.parametrize("which", ["contacts", "bridges", "active", "all"])
def test_h5_trajectory_interactions_ragged_round_trip(tmp_path, which):
    # Reference: scene.interactions() of each frame, rows selected by their flags, bit for
    # bit; dry frames have no bridge columns, stored as zeros / False.
    pytest.importorskip("h5py")
    # Four frames: dry, wetted (toroidal law, fast) on the drying path (bridges on every
    # pair within the rupture distance), then two suction changes: the row counts change.
    path = tmp_path / "t.h5"
    ref = []
    scene = lattice_scene(steps=0)
    steps = [
        lambda: None,
        lambda: scene.wet(wd.Water("toroidal", suction=3000.0, path="drying")),
        lambda: scene.set_suction(20000.0),
        lambda: scene.set_suction(1000.0),
    ]
    with io.H5Trajectory(path, interactions=which, compression="gzip") as traj:
        for change in steps:
            change()
            scene.run(3)
            traj.write(scene)
            ref.append(scene.interactions())
    data, units = io.read_trajectory(path, with_units=True)
    frames = data["interactions"]
    assert len(frames) == 4 == len(data["time"])
    counts = []
    for got, inter in zip(frames, ref):
        p = len(inter["i"])
        contact = inter["in_contact"]
        bridge = inter.get("bridge", np.zeros(p, bool))
        sel = {
            "contacts": contact,
            "bridges": bridge,
            "active": contact | bridge,
            "all": np.ones(p, bool),
        }[which]
        counts.append(int(sel.sum()))
        assert got["i"].dtype == np.int32 and got["bridge"].dtype == bool
        for name in (
            "i",
            "j",
            "image",
            "in_contact",
            "normal_force",
            "tangential_force",
            "force",
            "gap",
            "branch",
        ):
            assert np.array_equal(got[name], inter[name][sel]), name
        for name in ("bridge", "capillary_force", "bridge_volume"):
            expect = inter[name][sel] if name in inter else np.zeros(counts[-1])
            assert np.array_equal(got[name], expect), name
    if which in ("bridges", "active"):
        assert counts[0] < counts[1]  # the dry frame has fewer (no) bridges: ragged
    if which == "bridges":
        assert counts[0] == 0 and counts[1] > 0
        assert frames[1]["capillary_force"].min() > 0 and frames[1]["bridge_volume"].min() > 0
    assert units["interactions"] == {
        "i": "1",
        "j": "1",
        "image": "1",
        "in_contact": "1",
        "bridge": "1",
        "normal_force": "N",
        "tangential_force": "N",
        "force": "N",
        "capillary_force": "N",
        "bridge_volume": "m^3",
        "gap": "m",
        "branch": "m",
    }
    # frame selections
    part = io.read_trajectory(path, frames=slice(1, 3))
    assert len(part["interactions"]) == 2 and part["positions"].shape[0] == 2
    assert np.array_equal(part["interactions"][1]["force"], frames[2]["force"])
    one = io.read_trajectory(path, frames=-1)
    assert isinstance(one["interactions"], dict)
    assert np.array_equal(one["interactions"]["bridge_volume"], frames[3]["bridge_volume"])


def test_h5_trajectory_interactions_append_walls(tmp_path):
    # Reference: scene.interactions() of a dry wall scene at each write, across two sessions
    # (mode "a" keeps the file's selection); dry columns read back as zeros / False.
    h5py = pytest.importorskip("h5py")
    scene = wall_scene()
    path = tmp_path / "w.h5"
    ref = []
    with io.H5Trajectory(path, interactions="all") as traj:
        traj.write(scene)
        ref.append(scene.interactions())
    scene.run(20)
    with io.H5Trajectory(path, mode="a") as traj:
        assert traj.interactions == "all"
        traj.write(scene)
        ref.append(scene.interactions())
    frames = io.read_trajectory(path)["interactions"]
    assert len(frames) == 2 and len(ref[0]["i"]) > 0 and len(ref[1]["i"]) > 0
    for got, inter in zip(frames, ref):
        for name in ("i", "j", "normal_force", "force", "in_contact", "gap"):
            assert np.array_equal(got[name], inter[name]), name
        assert not got["bridge"].any() and not got["capillary_force"].any()
    with h5py.File(path, "r") as f:
        offsets = f["interactions/offsets"][()]
        assert list(offsets) == [0, len(ref[0]["i"]), len(ref[0]["i"]) + len(ref[1]["i"])]
        assert f["interactions"].attrs["which"] == "all"
    with pytest.raises(ValueError, match="interactions"):
        io.H5Trajectory(tmp_path / "x.h5", interactions="chains")
