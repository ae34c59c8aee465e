"""Bad input to the Python API (materials, liquids, gradings, packings, capillary tables,
studies, sweeps, output, histories, analysis, threads) gets a ValueError / TypeError that
names the parameter: never a hang, a bare numpy / ZeroDivision / Attribute / Index error, or a
silently accepted or coerced value. Reference: the project's input rule (docs) and the audit
cases in /tmp/fuzz (one case per defect found). Tiny inputs: the file runs in seconds."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

import wetdem as wd
from wetdem import analysis as A
from wetdem import capillary, history, io, packing, psd, studies
from wetdem.sweep import load_result, sweep

NAN = float("nan")
MAT = wd.Material.linear(young=5e6)
PSD = psd.uniform_by_mass(0.8e-3, 1.2e-3)


@pytest.fixture(scope="module")
def scene():
    """Two touching spheres in a periodic cell, run a few steps (one contact)."""
    pos = np.array([[2e-3, 2e-3, 2e-3], [3.9e-3, 2e-3, 2e-3]])
    s = wd.Scene(pos, [1e-3, 1e-3], wd.Material.linear(young=1e7), wd.PeriodicCell(1e-2))
    s.run(5)
    return s


def _raises(exc, match, fn, *args, **kwargs):
    with pytest.raises(exc, match=match):
        fn(*args, **kwargs)


# ============================================================================ threads
@pytest.mark.parametrize(
    "n,exc",
    [
        (2**31, ValueError),  # past OpenMP's C int (was a pybind "incompatible arguments")
        (2**64, ValueError),  # far past it
        (NAN, ValueError),  # NaN (was "cannot convert float NaN to integer")
        ("2", TypeError),  # a string is not a count
        (True, TypeError),  # a bool is not a count
        (1.5, ValueError),  # a fraction
    ],
)
def test_set_num_threads_refuses(n, exc):
    _raises(exc, "n must be a whole number", wd.set_num_threads, n)


# ============================================================================ materials
def _mat(*args, **kw):
    return lambda: wd.Material(*args, **kw)


@pytest.mark.parametrize(
    "build,exc,match",
    [
        # the raw constructor checks friction (a scene used to run with negative friction)
        (_mat("linear", 1e7, -0.5, 2650.0, stiffness_ratio=0.5), ValueError, "friction_angle"),
        # negative modulus (was "math domain error" in the scene)
        (_mat("linear", -5e6, 0.5, 2650.0, stiffness_ratio=0.5), ValueError, "young"),
        # negative density (was "math domain error")
        (_mat("linear", 1e7, 0.5, -2650.0, stiffness_ratio=0.5), ValueError, "density"),
        # NaN modulus (was blamed on the radii)
        (_mat("linear", NAN, 0.5, 2650.0, stiffness_ratio=0.5), ValueError, "young"),
        # NaN friction
        (_mat("linear", 1e7, NAN, 2650.0, stiffness_ratio=0.5), ValueError, "friction_angle"),
        # unknown law, and an unhashable one
        (_mat("plastic", 1e7, 0.5, 2650.0, stiffness_ratio=0.5), ValueError, "law"),
        (_mat(["linear"], 1e7, 0.5, 2650.0, stiffness_ratio=0.5), ValueError, "law"),
        # the linear law needs its stiffness ratio, Hertz-Mindlin its Poisson ratio
        (_mat("linear", 1e7, 0.5, 2650.0), ValueError, "stiffness_ratio"),
        (_mat("hertz_mindlin", 7e10, 0.5, 2650.0), ValueError, "poisson"),
        # a parameter of the other law
        (_mat("linear", 1e7, 0.5, 2650.0, stiffness_ratio=0.5, poisson=0.2), ValueError, "poisson"),
        # a string modulus is refused, not converted
        (_mat("linear", "1e7", 0.5, 2650.0, stiffness_ratio=0.5), TypeError, "young"),
        # restitution out of (0, 1]
        (
            _mat("linear", 1e7, 0.5, 2650.0, stiffness_ratio=0.5, restitution=2.0),
            ValueError,
            "restitution",
        ),
        # negative stiffness ratio
        (_mat("linear", 1e7, 0.5, 2650.0, stiffness_ratio=-1.0), ValueError, "stiffness_ratio"),
        # Poisson ratio out of range in the raw constructor
        (_mat("hertz_mindlin", 7e10, 0.5, 2650.0, poisson=0.7), ValueError, "poisson"),
    ],
)
def test_material_constructor_checks_every_field(build, exc, match):
    _raises(exc, match, build)


def test_material_constructor_stores_floats():
    # valid input still works, and the raw constructor equals the factory
    m = wd.Material("linear", 10**7, 0, 2650, stiffness_ratio=1)
    assert isinstance(m.young, float) and isinstance(m.friction_angle, float)
    assert m == wd.Material.linear(young=1e7, stiffness_ratio=1.0, friction_angle=0.0)


# ============================================================================ water
@pytest.mark.parametrize(
    "args,kwargs,exc,match",
    [
        ((["young_laplace"],), {"suction": 1e3}, ValueError, "law"),  # was "unhashable"
        (("young_laplace",), {"suction": "1e3"}, TypeError, "suction"),  # was stored as a str
        (("willett",), {"water_content": True}, TypeError, "water_content"),  # a bool
        (("toroidal",), {"suction": 1e3, "resolution": "ultra"}, ValueError, "resolution"),
        (("young_laplace",), {"suction": 1e3, "path": ["wetting"]}, ValueError, "path"),
        (("young_laplace",), {"suction": 1e3, "contact_angle": "0"}, TypeError, "contact_angle"),
    ],
)
def test_water_refuses(args, kwargs, exc, match):
    _raises(exc, match, wd.Water, *args, **kwargs)


def test_water_stores_checked_floats():
    w = wd.Water("young_laplace", suction=1000)
    assert w.suction == 1000.0 and isinstance(w.suction, float)


# ============================================================================ psd
@pytest.mark.parametrize(
    "build,exc,match",
    [
        (lambda: psd.Monodisperse(-1e-3), ValueError, "d must be > 0"),  # raw constructor
        (lambda: psd.GradingCurve((2e-3, 1e-3), (0.0, 1.0), "linear"), ValueError, "sizes"),
        (lambda: psd.GradingCurve((1e-3, 2e-3), (0.0, 1.0), "cubic"), ValueError, "interpolation"),
        (lambda: psd.size_span(0, 0), ValueError, "d_min"),  # was ZeroDivisionError
        (lambda: psd.size_span(-1, 1), ValueError, "d_min"),  # was ZeroDivisionError
        (lambda: psd.size_span(2e-3, 1e-3), ValueError, "d_max"),  # inverted bounds
        (lambda: psd.monodisperse(1e-3).sample(3, -1), ValueError, "rng"),  # negative seed
        (lambda: psd.monodisperse(1e-3).sample("3"), TypeError, "n must be"),  # a string
        (lambda: psd.monodisperse("1e-3"), TypeError, "d must be"),  # a string diameter
        (lambda: psd.from_size_span("0.5", d_mean=1e-3), TypeError, "span"),  # a string span
    ],
)
def test_psd_refuses(build, exc, match):
    _raises(exc, match, build)


def test_psd_valid_inputs_still_work():
    assert psd.size_span(1.0, 3.0) == 0.5
    assert psd.GradingCurve((1e-3, 2e-3), (0, 1), "linear") == psd.uniform_by_mass(1e-3, 2e-3)


# ============================================================================ packing
@pytest.mark.parametrize("build", [packing.periodic, packing.box])
@pytest.mark.parametrize(
    "chunk,exc",
    [
        (0, ValueError),  # was an endless loop of run(0)
        (-5, ValueError),  # was reported as "steps must be ..."
        (0.5, ValueError),  # a fraction
        (NAN, ValueError),  # NaN
        (True, TypeError),  # a bool
    ],
)
def test_compaction_chunk_refused(build, chunk, exc):
    _raises(exc, "chunk must be", build, 20, PSD, MAT, stress=1e4, chunk=chunk, max_steps=200)


@pytest.mark.parametrize(
    "kwargs,exc,match",
    [
        ({"max_steps": NAN}, ValueError, "max_steps"),  # NaN step budget
        ({"progress": "yes"}, TypeError, "progress"),  # not a bool
        ({"seed": -1}, ValueError, "seed"),  # was numpy's "expected non-negative integer"
        ({"stress": "1e4"}, TypeError, "stress"),  # a string stress
    ],
)
def test_compaction_refuses(kwargs, exc, match):
    args = {"stress": 1e4, "max_steps": 200} | kwargs
    _raises(exc, match, packing.periodic, 20, PSD, MAT, **args)


@pytest.mark.parametrize(
    "kwargs,exc,match",
    [
        ({"n": NAN}, ValueError, "n must be"),  # was "cannot convert float NaN"
        ({"n": "10"}, TypeError, "n must be"),  # a string count
        ({"max_attempts": 0}, ValueError, "max_attempts"),  # was a RuntimeError after 0 tries
        ({"max_attempts": NAN}, ValueError, "max_attempts"),  # was a bare TypeError
        ({"seed": -1}, ValueError, "seed"),  # was numpy's "expected non-negative integer"
        ({"seed": "abc"}, TypeError, "seed"),  # was numpy's SeedSequence message
        ({"seed": True}, TypeError, "seed"),  # a bool is not a seed
        ({"solid_fraction": "0.2"}, TypeError, "solid_fraction"),  # a string
    ],
)
def test_gas_refuses(kwargs, exc, match):
    args = {"n": 10} | kwargs
    _raises(exc, match, packing.gas, args.pop("n"), PSD, **args)


@pytest.mark.parametrize("build", [packing.periodic, packing.box])
def test_max_steps_bounds_the_compaction_whatever_the_chunk(build):
    # reference: the step budget; a chunk far larger than it must not run past it
    with pytest.raises(packing.ConvergenceError) as err:
        build(20, PSD, MAT, stress=1e4, chunk=10**9, max_steps=7, seed=0)
    assert err.value.report.steps == 7


def test_equilibrate_terminates_even_with_a_zero_chunk(scene):
    # reference: the loop counter; the internal loop advances >= 1 step per pass
    s = wd.Scene(scene.positions, scene.radii, scene.material, wd.PeriodicCell(1e-2))
    ok, steps = packing._equilibrate(s, 1e4, 1e-3, 0.01, 3, 0, None)
    assert steps == 3 and s.step == 3


# ============================================================================ capillary
@pytest.mark.parametrize(
    "theta,exc",
    [
        (2.0, ValueError),  # past pi/2 (was an all-NaN table with a warning)
        (-1.0, ValueError),  # negative
        (NAN, ValueError),  # NaN
        ("0.1", TypeError),  # a string
    ],
)
def test_get_table_contact_angle_checked(theta, exc):
    _raises(exc, "contact_angle", capillary.get_table, theta, "coarse")


def test_get_table_resolution_checked():
    # an unhashable resolution (was a TypeError of the dict lookup)
    _raises(ValueError, "resolution", capillary.get_table, 0.0, ["coarse"])


def test_get_table_refuses_failed_nodes(monkeypatch):
    # reference: a table whose exact solution failed somewhere is not returned with NaN nodes
    class Failed:
        failures = 3

    class FakeCore:
        @staticmethod
        def YLTable(*args):
            return Failed()

    monkeypatch.setattr(capillary, "_cc", FakeCore)
    _raises(ValueError, "contact_angle.*failed nodes", capillary.get_table, 0.4321, "coarse")


def test_cached_table_with_nan_nodes_is_rebuilt(tmp_path):
    # reference: a fresh build (0 failures); a cache file of NaN values is not trusted
    theta = 0.2345
    capillary.set_cache_dir(tmp_path)
    try:
        path = tmp_path / f"yl_table_{capillary._table_key(theta, 'coarse')}.npz"
        nu, nr, ne = capillary.RESOLUTIONS["coarse"]
        np.savez(path, values=np.full(nu * nr * ne * 8, np.nan), log_rupture=np.zeros(nu * nr))
        tab = capillary.get_table(theta, "coarse")
        assert tab.failures == 0 and np.all(np.isfinite(tab.values))
    finally:
        capillary.set_cache_dir(None)
        capillary._TABLES.pop(("coarse", theta), None)


@pytest.mark.parametrize(
    "law,kwargs,match",
    [
        ("constant", {"force": "x", "max_distance": 1e-4}, "force"),  # was float()'s message
        ("richefeu", {"volume": 1e-12, "decay_constant": "x"}, "decay_constant"),  # idem
        ("toroidal", {"suction": 1e3, "r1": "1e-3"}, "r1"),  # a string radius was converted
        ("toroidal", {"suction": 1e3, "r1": True}, "r1"),  # a bool radius
        ("young_laplace_table", {"suction": 1e3, "resolution": ["x"]}, "resolution"),
    ],
)
def test_evaluate_refuses(law, kwargs, match):
    r1 = kwargs.pop("r1", 1e-3)
    _raises(ValueError, match, capillary.evaluate, law, r1, 1e-3, 1e-5, **kwargs)


@pytest.mark.parametrize(
    "kwargs,exc,match",
    [
        ({"seed": 1.7}, ValueError, "seed"),  # was truncated to 1
        ({"seed": -1}, ValueError, "seed"),  # was numpy's "expected non-negative integer"
        ({"n_samples": 5.9}, ValueError, "n_samples"),  # was truncated to 5
        ({"n_samples": NAN}, ValueError, "n_samples"),  # was "cannot convert float NaN"
        ({"suction": (1e2, 1e3, 1e4)}, ValueError, "suction"),  # not a pair
        ({"tolerance": "0.01"}, ValueError, "tolerance"),  # a string
    ],
)
def test_choose_law_refuses(kwargs, exc, match):
    args = {"tolerance": 0.01, "suction": (1e2, 1e3), "n_samples": 5} | kwargs
    _raises(exc, match, capillary.choose_law, args.pop("tolerance"), **args)


def test_set_cache_dir_type():
    # an int path (was os.fspath's message)
    _raises(TypeError, "path", capillary.set_cache_dir, 5)


# ============================================================================ studies
@pytest.mark.parametrize(
    "kwargs,exc,match",
    [
        ({"suction": -1e3}, ValueError, "suction"),  # ran dry, silently
        ({"n": 60.7}, ValueError, "n must be"),  # was truncated
        ({"seed": 1.5}, ValueError, "seed"),  # was truncated
        ({"law": "willett", "suction": 1e3}, ValueError, "law"),  # not suction-controlled
        ({"law": "foo"}, ValueError, "law"),  # unknown
        ({"axial_strain": 1.5}, ValueError, "axial_strain"),
        ({"window": 0.0}, ValueError, "window"),
        ({"friction_deg": 100.0}, ValueError, "friction_deg"),
        ({"confining": "1e4"}, TypeError, "confining"),
        ({"inertial_number": NAN}, ValueError, "inertial_number"),
        ({"d_min": 2e-3, "d_max": 1e-3}, ValueError, "d_max"),
    ],
)
def test_triaxial_task_checks_before_running(kwargs, exc, match):
    args = {"confining": 1e4, "n": 60} | kwargs
    _raises(exc, match, studies.triaxial_task, **args)


@pytest.mark.parametrize(
    "suctions,confinings,kwargs,match",
    [
        ([NAN], [1e4, 2e4], {}, "suctions"),  # NaN suction passed the ">= 0" test
        ([0.0], [-1e4, 1e4], {}, "confinings"),  # negative confinement
        ([0.0], [1e4, 2e4], {"at": ["peak"]}, "at"),  # unhashable choice
        ("0", [1e4, 2e4], {}, "suctions"),  # a string
    ],
)
def test_mohr_coulomb_envelope_refuses(tmp_path, suctions, confinings, kwargs, match):
    _raises(
        (ValueError, TypeError),
        match,
        studies.mohr_coulomb_envelope,
        suctions,
        confinings,
        cache_dir=tmp_path / "c",
        progress=False,
        **kwargs,
    )
    assert not (tmp_path / "c").exists()


# ============================================================================ sweep
def sweep_task(a, seed):
    return {"a": a}


@pytest.mark.parametrize(
    "kwargs,exc,match",
    [
        ({"threads_per_task": True}, TypeError, "threads_per_task"),  # a bool
        ({"threads_per_task": 2**31}, ValueError, "threads_per_task"),  # past the C int
        ({"max_workers": True}, TypeError, "max_workers"),  # a bool
        ({"progress": "no"}, TypeError, "progress"),  # not a bool
        ({"retry_failed": "x"}, TypeError, "retry_failed"),
        ({"version": 1.5}, TypeError, "version"),
        ({"cache_dir": 5}, TypeError, "cache_dir"),
    ],
)
def test_sweep_refuses(tmp_path, kwargs, exc, match):
    args = {"cache_dir": tmp_path / "c", "progress": False} | kwargs
    _raises(exc, match, sweep, sweep_task, {"a": [1]}, **args)
    assert not (tmp_path / "c").exists()


@pytest.mark.parametrize("content", [os.urandom(300), b"", b"not an npz"])
def test_load_result_corrupt_names_the_file(tmp_path, content):
    # was numpy's pickle / zip message without the path
    p = tmp_path / "r.npz"
    p.write_bytes(content)
    _raises(ValueError, "r.npz.*not a valid wetdem sweep result", load_result, p)


def test_load_result_foreign_npz(tmp_path):
    # an npz that is not a sweep result (was a KeyError)
    p = tmp_path / "f.npz"
    np.savez(p, x=np.zeros(3))
    _raises(ValueError, "f.npz.*not a valid wetdem sweep result", load_result, p)


# ============================================================================ io
@pytest.mark.parametrize(
    "writer",
    [io.write_vtu, io.write_domain_vtu, io.write_interactions_vtu],
)
def test_vtu_writers_need_a_scene(tmp_path, writer):
    # was AttributeError: 'NoneType' object has no attribute 'n'
    _raises(TypeError, "scene must be a wetdem.Scene", writer, None, tmp_path / "x.vtu")


def test_series_write_needs_a_scene(tmp_path):
    with io.VTKSeries(tmp_path) as series:
        _raises(TypeError, "scene", series.write, None)


def test_unit_of_needs_a_string():
    # was AttributeError: 'int' object has no attribute 'startswith'
    _raises(TypeError, "name must be a str", io.unit_of, 5)


@pytest.mark.parametrize(
    "fn,n,exc,match",
    [
        (io.bridge_counts, -1, ValueError, "n must be"),  # was numpy's "'minlength'"
        (io.contact_counts, 1, ValueError, "n = 1"),  # shorter than the indices: wrong length
        (io.contact_counts, 2.5, ValueError, "n must be"),  # a fraction
    ],
)
def test_end_counts_refuse(fn, n, exc, match):
    inter = {
        "i": np.array([0]),
        "j": np.array([1]),
        "in_contact": np.array([True]),
        "bridge": np.array([True]),
    }
    _raises(exc, match, fn, inter, n)


def test_end_counts_check_every_index():
    # no contact row, yet n = 1 cannot be the particle count of pair (0, 1): the counts
    # would have the wrong length (was accepted)
    inter = {"i": np.array([0]), "j": np.array([1]), "in_contact": np.array([False])}
    _raises(ValueError, "n = 1", io.contact_counts, inter, 1)
    assert io.contact_counts(inter, 2).tolist() == [0, 0]  # valid input still works


def test_end_counts_need_interactions():
    # a dict without the columns (was a KeyError)
    _raises(ValueError, "interactions", io.bridge_counts, {}, 2)


def test_h5_trajectory_inputs(tmp_path, scene):
    pytest.importorskip("h5py")
    # a string is a sequence of letters (was "got 'p'")
    _raises(TypeError, "fields", io.H5Trajectory, tmp_path / "a.h5", fields="positions")
    _raises(TypeError, "stress", io.H5Trajectory, tmp_path / "b.h5", stress="yes")
    path = tmp_path / "t.h5"
    with io.H5Trajectory(path) as t:
        t.write(scene)
        _raises(TypeError, "scene", t.write, None)
    # frames: a string (was an h5py message), a bool, an index past the end
    _raises(TypeError, "frames", io.read_trajectory, path, frames="x")
    _raises(TypeError, "frames", io.read_trajectory, path, frames=True)
    _raises(ValueError, "frames = 100", io.read_trajectory, path, frames=100)
    _raises(TypeError, "with_units", io.read_trajectory, path, with_units="yes")
    assert io.read_trajectory(path, frames=0)["positions"].shape == (2, 3)  # valid still works


def test_corrupt_hdf5_names_the_file(tmp_path):
    pytest.importorskip("h5py")
    bad = tmp_path / "bad.h5"
    bad.write_bytes(os.urandom(2048))
    # was OSError "file signature not found", without the path
    _raises(ValueError, "bad.h5.*not a valid", io.read_trajectory, bad)
    _raises(ValueError, "bad.h5.*not a valid", io.read_history_h5, bad)
    _raises(ValueError, "bad.h5.*not a valid", io.H5Trajectory, bad, mode="a")


@pytest.mark.parametrize(
    "content",
    [
        b"a,b\n1,2\n3\n",  # a short row (was numpy's "inhomogeneous shape")
        b"a,b\n1,hello\n",  # text (was float()'s message)
        bytes(range(128, 256)) * 4,  # binary (was UnicodeDecodeError)
    ],
)
def test_corrupt_history_csv_names_the_file(tmp_path, content):
    p = tmp_path / "h.csv"
    p.write_bytes(content)
    _raises(ValueError, "h.csv.*not a valid wetdem history CSV", io.read_history_csv, p)


@pytest.mark.parametrize(
    "pvd",
    [
        "<VTKFile",  # not XML (was xml ParseError)
        '<VTKFile><Collection><DataSet timestep="abc" file="a.vtu"/></Collection></VTKFile>',
        '<VTKFile><Collection><DataSet file="a.vtu"/></Collection></VTKFile>',  # no timestep
    ],
)
def test_corrupt_pvd_names_the_file(tmp_path, pvd):
    (tmp_path / "frame_particles.pvd").write_text(pvd)
    _raises(ValueError, "frame_particles.pvd.*not a valid", io.VTKSeries, tmp_path, mode="a")


def test_history_csv_writer_flags(tmp_path):
    _raises(
        TypeError, "comment", io.write_history_csv, tmp_path / "h.csv", {"a": [1.0]}, comment="no"
    )
    _raises(
        TypeError, "units", io.write_history_csv, tmp_path / "h.csv", {"a": [1.0]}, units={"a": 5}
    )
    _raises(TypeError, "domain", io.VTKSeries, tmp_path / "v", domain="yes")


# ============================================================================ history
@pytest.mark.parametrize(
    "reference,exc",
    [
        (np.zeros((3, 3)), ValueError),  # singular (was LinAlgError at the first record)
        (np.zeros((2, 2)), ValueError),  # wrong shape (was LinAlgError)
        ((2, 2), ValueError),  # not a matrix
        (np.full((3, 3), NAN), ValueError),  # NaN strains, silently
        (np.diag([1.0, 1.0, -1.0]), ValueError),  # left-handed
        ("eye", TypeError),  # a string
    ],
)
def test_history_reference_checked(reference, exc):
    _raises(exc, "reference", wd.History, reference=reference)


@pytest.mark.parametrize("axis,exc", [(True, TypeError), (5, ValueError), (2.0, TypeError)])
def test_history_axis_checked(axis, exc):
    _raises(exc, "axis", wd.History, axis=axis)
    _raises(exc, "axis", history.axial_deviator, np.eye(3), axis=axis)  # was IndexError


def test_history_helpers_refuse(scene):
    _raises(ValueError, "stress", history.invariants, np.zeros((2, 2)))  # was a broadcast error
    _raises(ValueError, "state", wd.History.from_state, {"rows": 5})  # was KeyError
    _raises(TypeError, "state", wd.History.from_state, 5)
    _raises(ValueError, "rate", history.inertial_number, scene, p=1e3, rate=NAN)  # gave NaN
    _raises(ValueError, "rate", history.inertial_number, scene, p=1e3, rate=-1.0)
    _raises(ValueError, "p must be", history.inertial_number, scene, p=NAN, rate=1.0)
    _raises(TypeError, "path", wd.History().save, 5)


def test_history_valid_reference_records(scene):
    h = wd.History(reference=history.boundary_matrix(scene), axis=0)
    rec = h.record(scene)
    assert rec["volumetric_strain"] == pytest.approx(0.0, abs=1e-15)


# ============================================================================ analysis
@pytest.mark.parametrize(
    "build,exc,match",
    [
        (lambda: A.anisotropy(np.eye(3), np.eye(3), axis=5), ValueError, "axis"),  # IndexError
        (lambda: A.anisotropy(np.eye(3), np.eye(3), axis=True), TypeError, "axis"),
        (lambda: A.scalar_anisotropy(np.eye(3), axis=3), ValueError, "axis"),
        (lambda: A.capillary_anisotropy(np.eye(3), axis=3.0), TypeError, "axis"),
        (lambda: A.orientation_distribution(np.eye(3), bins=2.5), ValueError, "bins"),
        (lambda: A.orientation_distribution(np.eye(3), bins=True), TypeError, "bins"),
        (lambda: A.projected_orientation_distribution(np.eye(3), bins=2.5), ValueError, "bins"),
        (
            lambda: A.projected_orientation_distribution(np.eye(3), plane=(0, True)),
            ValueError,
            "plane",
        ),
        (lambda: A.coordination([0.5], [1.7], 3), ValueError, "i: indices must be whole"),
        (lambda: A.coordination([True], [1], 3), ValueError, "i: indices"),  # bool indices
        (lambda: A.coordination([0], [1], 3.5), ValueError, "n_particles"),  # was truncated
        (lambda: A.coordination([0], [1], "3"), TypeError, "n_particles"),
        (
            lambda: A.mechanical_coordination([0, 1], [1, 2], 3, min_contacts=-1),
            ValueError,
            "min_contacts",
        ),  # was accepted
        (lambda: A.floaters_fraction([0], [1], 3, min_contacts=0.5), ValueError, "min_contacts"),
        (lambda: A.rumpf_tensile_strength(0.6, 6, -1e-3, 1e-3), ValueError, "force"),
        (lambda: A.rumpf_tensile_strength(0.6, -6, 1e-3, 1e-3), ValueError, "coordination"),
        (lambda: A.rumpf_tensile_strength_porosity(0.4, -1.0, 1e-3), ValueError, "force"),
        (lambda: A.rumpf_tensile_strength_porosity(0.4, 1.0, 0.0), ValueError, "diameter"),
        (lambda: A.steady_state([0, 0.1], [1, 2], window="ab"), ValueError, "window"),
        (lambda: A.steady_state([0, 0.1], ["a", "b"]), ValueError, "values"),
        (lambda: A.sff_stress(1.0, 2.5, 1e-3), ValueError, "n_particles"),  # was truncated
        (lambda: A.love_stress(np.zeros((1, 3)), np.zeros((1, 3)), "1"), TypeError, "volume"),
        (
            lambda: A.tensile_strength_polydisperse(
                [1e-3, 1e-3], [0], [1], solid_fraction="0.6", kappa=1.0
            ),
            TypeError,
            "solid_fraction",
        ),
        (
            lambda: A.tensile_strength_polydisperse(
                [1e-3, 1e-3], [0], [1], solid_fraction=0.6, force=[-1.0]
            ),
            ValueError,
            "force",
        ),
        (lambda: A.coordination([0], [1], 3, distribution="yes"), TypeError, "distribution"),
    ],
)
def test_analysis_refuses(build, exc, match):
    _raises(exc, match, build)


def test_analysis_valid_inputs_still_work():
    assert A.coordination([0.0, 1.0], [1, 2], 3) == pytest.approx(4 / 3)  # whole floats
    assert A.rumpf_tensile_strength(0.6, 6, 1e-3, 1e-3) == pytest.approx(
        0.6 * 6 * 1e-3 / (math.pi * 1e-6)
    )
    assert A.mechanical_coordination([0, 1], [1, 2], 3, min_contacts=1)["z"] > 0


@pytest.mark.parametrize("size", [1e200, [1e200, 1.0, 1e200], np.eye(3) * 1e120])
def test_periodic_cell_volume_overflow_refused(size):
    # a cell whose volume is not a finite double (det h = inf) is refused, naming size
    # (numpy's det overflowed with only a RuntimeWarning, and the cell was accepted)
    with pytest.raises(ValueError, match="size: the cell volume overflows"):
        wd.PeriodicCell(size)
