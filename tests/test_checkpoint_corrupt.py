"""Corrupt, truncated and tampered checkpoints are refused with a ValueError naming the file and
the field, before any scene exists; never a segfault, never a silently wrong scene.

(That a valid checkpoint continues bit-identically is tests/test_checkpoint.py.) Every array
field of real checkpoints (dry periodic with energy tracking, wall box, wet under volume and
under suction control) is truncated, emptied, given the wrong dtype and a NaN; indices, enums
and physical quantities are pushed out of range. A segfault would kill pytest, itself a
failure; the tests check that the load raises, so nothing ever runs on a bad state.
"""

import io
import json
import os
import re

import numpy as np
import pytest
from conftest import random_gas

import wetdem as wd
from wetdem import _core, paths

KINDS = ("dry", "walls", "volume", "suction")


def _scene(kind):
    periodic = kind != "walls"
    pos, r, edge = random_gas(60, 0.8e-3, 1.2e-3, solid_fraction=0.3, seed=3, periodic=periodic)
    dom = wd.PeriodicCell(edge) if periodic else wd.WallBox([0, 0, 0], [edge] * 3)
    mat = wd.Material.linear(young=5e6, restitution=0.5)
    rng = np.random.default_rng(3)
    s = wd.Scene(
        pos,
        r,
        mat,
        dom,
        velocities=rng.normal(0, 0.3, (60, 3)),
        local_damping=0.2,
        track_energy=True,
    )
    for k in range(3):
        s.set_stress_target(k, 1e3, gain=1.0, max_rate=5.0, integral_time=1e-3)
    if kind == "volume":
        s.wet(wd.Water("willett", water_content=0.001))
    elif kind == "suction":
        s.wet(wd.Water("toroidal", suction=500.0, path="drying"))
    s.run(500)
    return s


@pytest.fixture(scope="module")
def ckpts(tmp_path_factory):
    """kind -> (checkpoint file, its arrays)"""
    d = tmp_path_factory.mktemp("ckpt")
    out = {}
    for kind in KINDS:
        p = _scene(kind).save(d / f"{kind}.npz")
        with np.load(p) as z:
            out[kind] = (p, {k: z[k] for k in z.files})
    a = out["walls"][1]
    assert a["t_a"].size and a["w_particle"].size and a["damp_force"].size  # non-trivial
    assert out["volume"][1]["wet_reservoir"].size and out["volume"][1]["t_volume"].any()
    return out


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    """one directory for the tampered files (a tmp_path per case costs more than the case)"""
    return tmp_path_factory.mktemp("tampered")


def _write(arrays, path, **changes):
    z = dict(arrays)
    for k, val in changes.items():
        if val is None:
            del z[k]
        else:
            z[k] = val
    np.savez(path, **z)
    return path


def _refused(path, field):
    """Scene.load(path) raises a ValueError naming the file and ``field``."""
    with pytest.raises(ValueError) as e:
        wd.Scene.load(path)
    msg = str(e.value)
    assert str(path) in msg, msg
    assert re.search(field, msg), msg
    return msg


# the fields of a checkpoint, known without building one (save() writes exactly these)
FIELDS = (
    "p_pos p_vel p_omega p_force p_torque p_radius p_mass p_inertia p_inv_mass p_inv_inertia "
    "scalars gravity cell_h cell_L walls wall_force control t_a t_b t_shift t_shear t_flags "
    "t_fn t_force t_couple t_arm t_cap_force t_volume t_filling t_a_start t_b_start t_b_list "
    "w_particle w_wall w_fn w_start wet_scalars wet_reservoir pos_at_build h_at_build "
    "lo_at_build hi_at_build damp_force damp_torque stress_now"
).split()


def test_fields_list_is_complete(ckpts):
    for kind in KINDS:
        assert set(ckpts[kind][1]) == set(FIELDS) | {"meta", "t_wet"}


# truncation and emptying
@pytest.mark.parametrize("how", ["truncate", "empty"])
@pytest.mark.parametrize("field", FIELDS)
def test_wrong_size_is_refused(ckpts, scratch, field, how):
    # the first kind where the field is not empty (a box has every field but the liquid's)
    kind = next(k for k in ("walls", "volume") if ckpts[k][1][field].size)
    path, a = ckpts[kind]
    x = a[field]
    bad = x[:-1] if how == "truncate" else x[:0]
    _refused(_write(a, scratch / f"{kind}.npz", **{field: bad}), field)


@pytest.mark.parametrize("field", FIELDS)
def test_wrong_dtype_is_refused(ckpts, scratch, field):
    path, a = ckpts["walls"]
    x = a[field]
    bad = x.astype(np.float32) if x.dtype == np.float64 else x.astype(np.float64)
    msg = _refused(_write(a, scratch / "t.npz", **{field: bad}), field)
    assert "dtype" in msg


INT_FIELDS = "t_a t_b t_shift t_flags t_a_start t_b_start t_b_list w_particle w_wall w_start"


@pytest.mark.parametrize("field", [f for f in FIELDS if f not in INT_FIELDS.split()])
def test_nan_is_refused(ckpts, scratch, field):
    kind = next(k for k in ("walls", "volume") if ckpts[k][1][field].size)
    path, a = ckpts[kind]
    bad = a[field].copy()
    bad[-1] = np.nan
    _refused(_write(a, scratch / f"{kind}.npz", **{field: bad}), field)


@pytest.mark.parametrize("field", FIELDS)
def test_two_dimensional_is_refused(ckpts, scratch, field):
    path, a = ckpts["walls"]
    x = a[field]
    _refused(_write(a, scratch / "t.npz", **{field: x.reshape(1, -1)}), field)


@pytest.mark.parametrize("field", FIELDS + ["t_wet"])
def test_missing_field_is_refused(ckpts, scratch, field):
    path, a = ckpts["dry"]
    _refused(_write(a, scratch / "t.npz", **{field: None}), f"{field} is missing")


def _set(x, i, value):
    y = x.copy()
    y[i] = value
    return y


# (kind, field, tamper, what the message must say)
TAMPERED = [
    # indices: the audit's segfaults and reads past the arrays
    ("dry", "t_b", lambda a: a * 0 + 100000, "t_b.*particle index in"),
    ("dry", "t_a", lambda a: a * 0 - 7, "t_a.*particle index in"),
    ("dry", "t_b_list", lambda a: a * 0 + 10**6, "t_b_list"),
    ("dry", "t_a_start", lambda a: a * 0 + 10**6, "t_a_start"),
    ("dry", "t_b_start", lambda a: a[::-1].copy(), "t_b_start"),
    ("dry", "t_b_list", lambda a: a[::-1].copy(), "t_b_list"),
    ("dry", "t_a", lambda a: a[::-1].copy(), "t_a, t_b"),
    ("dry", "t_b", lambda a: np.sort(a), "t_"),
    ("dry", "t_shift", lambda a: a * 0 + 5, "t_shift"),
    ("walls", "t_shift", lambda a: _set(a, 0, 1), "t_shift"),
    ("dry", "t_flags", lambda a: a * 0 + 200, "t_flags"),
    ("walls", "w_particle", lambda a: a * 0 + 10**5, "w_particle"),
    ("walls", "w_wall", lambda a: a * 0 + 6, "w_wall"),
    ("walls", "w_wall", lambda a: a * 0 - 1, "w_wall"),
    ("walls", "w_start", lambda a: a * 0, "w_start"),
    # physical quantities
    ("dry", "p_radius", lambda a: -a, "p_radius"),
    ("dry", "p_radius", lambda a: a * 0, "p_radius"),
    ("dry", "p_radius", lambda a: a * 2, "p_inertia|p_mass"),
    ("dry", "p_mass", lambda a: -a, "p_mass"),
    ("dry", "p_mass", lambda a: a * 2, "p_inertia|p_mass"),
    ("dry", "p_inertia", lambda a: a * 0, "p_inertia"),
    ("dry", "p_inv_mass", lambda a: a * 0, "p_inv_mass"),
    ("dry", "p_inv_inertia", lambda a: a * 2, "p_inv_inertia"),
    ("volume", "t_volume", lambda a: a * 0 - 1, "t_volume"),
    ("volume", "wet_reservoir", lambda a: a * 0 - 1, "wet_reservoir"),
    ("walls", "walls", lambda a: np.r_[a[3:6], a[0:3], a[6:]], "walls"),
    ("dry", "cell_h", lambda a: -a, r"cell_h.*det"),
    ("dry", "h_at_build", lambda a: a * 0, r"h_at_build.*det"),
    # scalars: dt, enums, flags, counts
    ("dry", "scalars", lambda a: _set(a, 10, -8e-6), r"scalars\[10\] \(dt\)"),
    ("dry", "scalars", lambda a: _set(a, 10, 0.0), r"scalars\[10\] \(dt\)"),
    ("dry", "scalars", lambda a: _set(a, 10, np.inf), r"scalars\[10\] \(dt\)"),
    ("dry", "scalars", lambda a: _set(a, 1, 99), r"scalars\[1\] \(model\)"),
    ("dry", "scalars", lambda a: _set(a, 1, 0.5), r"scalars\[1\] \(model\)"),
    ("dry", "scalars", lambda a: _set(a, 0, 2), r"scalars\[0\] \(periodic\)"),
    ("dry", "scalars", lambda a: _set(a, 0, 0), r"periodic"),  # a box's walls, a cell's meta
    ("dry", "scalars", lambda a: _set(a, 19, 1e300), r"scalars\[19\] \(step\)"),
    ("dry", "scalars", lambda a: _set(a, 19, -1), r"scalars\[19\] \(step\)"),
    ("dry", "scalars", lambda a: _set(a, 19, 2.5), r"scalars\[19\] \(step\)"),
    ("dry", "scalars", lambda a: _set(a, 11, 1.0), r"scalars\[11\] \(local_damping\)"),
    ("dry", "scalars", lambda a: _set(a, 15, 0.0), r"scalars\[15\] \(skin\)"),
    ("dry", "scalars", lambda a: _set(a, 2, -1.0), r"scalars\[2\] \(linear young\)"),
    ("dry", "scalars", lambda a: _set(a, 13, 0), r"damp_force"),  # tracking off, arrays kept
    ("dry", "scalars", lambda a: a[:30], r"scalars has 30 values"),
    ("dry", "control", lambda a: _set(a, 0, 99), r"control\[0\] \(axis 0 mode\)"),
    ("dry", "control", lambda a: _set(a, 5, 0.0), r"control\[5\] \(axis 0 stress_scale\)"),
    ("dry", "control", lambda a: _set(a, 11, -1.0), r"control\[11\] \(axis 1 gain\)"),
    ("dry", "wet_scalars", lambda a: _set(a, 0, 99), r"wet_scalars\[0\] \(model\)"),
    ("dry", "wet_scalars", lambda a: _set(a, 0, 4), r"t_wet"),  # wet law, dry pair table
    ("volume", "wet_scalars", lambda a: _set(a, 0, 0), r"t_wet"),
    ("volume", "wet_scalars", lambda a: _set(a, 3, -1.0), r"wet_scalars\[3\]"),
    ("suction", "wet_scalars", lambda a: _set(a, 2, -5.0), r"wet_scalars\[2\] \(suction\)"),
    ("suction", "wet_scalars", lambda a: _set(a, 5, 3.0), r"wet_scalars\[5\] \(theta\)"),
    ("dry", "t_wet", lambda a: np.array(5), "t_wet"),
    ("dry", "t_wet", lambda a: np.arange(5), "t_wet"),
    ("dry", "t_wet", lambda a: np.array(1.0), "t_wet"),
    ("volume", "t_wet", lambda a: np.array(0), "t_"),
    ("dry", "p_radius", lambda a: np.array(["a"] * a.size), "p_radius.*dtype"),
    ("dry", "p_radius", lambda a: np.r_[a, a], "p_radius"),
]


@pytest.mark.parametrize(
    "kind, field, tamper, match",
    TAMPERED,
    ids=[f"{k}-{f}-{i}" for i, (k, f, _, _) in enumerate(TAMPERED)],
)
def test_tampered_is_refused(ckpts, scratch, kind, field, tamper, match):
    path, a = ckpts[kind]
    _refused(_write(a, scratch / "t.npz", **{field: tamper(a[field])}), match)


def test_refused_load_leaves_the_target_unchanged(ckpts):
    # restore_last_good loads into a live scene: a refused state must not half-overwrite it
    s = wd.Scene.load(ckpts["walls"][0])
    before = _core.checkpoint_save(s._core)
    for field, bad in [("t_b_list", None), ("p_omega", 0), ("scalars", 1)]:
        state = dict(before)
        if bad is None:
            state[field] = state[field][:0]
        else:
            state[field] = state[field].copy()
            state[field][bad] = np.nan
        with pytest.raises(ValueError, match=field):
            _core.checkpoint_load(s._core, state, None)
        after = _core.checkpoint_save(s._core)
        for k in before:
            np.testing.assert_array_equal(np.asarray(after[k]), np.asarray(before[k]), err_msg=k)
    s.run(10)  # and it still runs


def test_valid_checkpoints_of_every_kind_load_and_continue(ckpts):
    # the checks accept every real state: continuation of each fixture kind is bit-identical
    for kind in KINDS:
        a = wd.Scene.load(ckpts[kind][0])
        b = wd.Scene.load(ckpts[kind][0])
        a.run(30)
        b.run(30)
        np.testing.assert_array_equal(a.positions, b.positions)
        assert a.step == b.step


def test_hertz_mindlin_checkpoint_loads_and_continues(tmp_path):
    # (tests/test_checkpoint.py covers the linear law; the checks must accept this one too)
    pos, r, edge = random_gas(30, 0.8e-3, 1.2e-3, solid_fraction=0.3, seed=5, periodic=False)
    m = wd.Material.hertz_mindlin(young=7e7, restitution=0.4)
    rng = np.random.default_rng(5)
    a = wd.Scene(
        pos, r, m, wd.WallBox([0, 0, 0], [edge] * 3), velocities=rng.normal(0, 0.3, (30, 3))
    )
    a.run(300)
    b = wd.Scene.load(a.save(tmp_path / "hm"))
    a.run(200)
    b.run(200)
    np.testing.assert_array_equal(a.positions, b.positions)
    assert b.material == m


def test_older_format_without_servo_fields_loads(ckpts, scratch):
    # checkpoints from before the servo's viscous cap (29 scalars) and PI action (6 per axis)
    path, a = ckpts["dry"]
    ctl = a["control"].reshape(3, 8)[:, :6].ravel()
    s = wd.Scene.load(_write(a, scratch / "old.npz", scalars=a["scalars"][:29], control=ctl))
    assert s.step == int(a["scalars"][19])


# ------------------------------------------------------------------ corrupt files (item 3)
def _meta(arrays):
    return json.loads(str(arrays["meta"]))


def _with_meta(arrays, path, edit):
    m = _meta(arrays)
    edit(m)
    return _write(arrays, path, meta=np.array(json.dumps(m)))


@pytest.fixture(scope="module")
def corrupt_files(ckpts, tmp_path_factory):
    tmp_path = tmp_path_factory.mktemp("corrupt")
    arrays = ckpts["dry"][1]
    good = tmp_path / "good.npz"
    _write(arrays, good)
    raw = good.read_bytes()
    f = {}
    f["empty"] = tmp_path / "empty.npz"
    f["empty"].write_bytes(b"")
    f["random bytes"] = tmp_path / "rnd.npz"
    f["random bytes"].write_bytes(np.random.default_rng(0).bytes(4096))
    f["text"] = tmp_path / "txt.npz"
    f["text"].write_text("hello")
    f["truncated"] = tmp_path / "tr.npz"
    f["truncated"].write_bytes(raw[: len(raw) // 2])
    f["zip header only"] = tmp_path / "zh.npz"
    f["zip header only"].write_bytes(raw[:64])
    f["npy"] = tmp_path / "x.npy"
    np.save(f["npy"], np.arange(3))
    f["no meta"] = tmp_path / "nm.npz"
    np.savez(f["no meta"], a=np.arange(3))
    f["missing key"] = _write(arrays, tmp_path / "mk.npz", p_omega=None)
    f["bad json"] = _write(arrays, tmp_path / "bj.npz", meta=np.array("{not json"))
    f["meta not a string"] = _write(arrays, tmp_path / "mn.npz", meta=np.arange(3))
    f["meta a list"] = _write(arrays, tmp_path / "ml.npz", meta=np.array("[1, 2]"))
    f["object array"] = tmp_path / "obj.npz"
    np.savez(f["object array"], **{**arrays, "p_pos": np.array([{}, 1], dtype=object)})
    return f


REASONS = {
    "empty": "empty",
    "random bytes": "not an .npz archive",
    "text": "not an .npz archive",
    "truncated": "damaged or truncated",
    "zip header only": "damaged or truncated",
    "npy": r"\.npy array",
    "no meta": "no 'meta' entry",
    "missing key": "p_omega is missing",
    "bad json": "not valid JSON",
    "meta not a string": "expected a JSON string",
    "meta a list": "expected an object",
    "object array": "p_pos",
}


@pytest.mark.parametrize("case", list(REASONS))
def test_corrupt_file_is_refused(corrupt_files, case):
    f = corrupt_files[case]
    msg = _refused(f, REASONS[case])
    assert "not a valid wetdem checkpoint" in msg


META = {
    "density -1": (lambda m: m["material"].update(density=-1.0), "material.*density"),
    "law plastic": (lambda m: m["material"].update(law="plastic"), "material.*plastic"),
    "extra field": (lambda m: m["material"].update(colour="red"), "material.*colour"),
    "missing field": (lambda m: m["material"].pop("young"), "material.*young"),
    "young string": (lambda m: m["material"].update(young="abc"), "material.*young"),
    "poisson on linear": (lambda m: m["material"].update(poisson=0.3), "material.*poisson"),
    "other law": (
        lambda m: m["material"].update(law="hertz_mindlin", stiffness_ratio=None, poisson=0.2),
        r"scalars\[1\]",
    ),
    "other density": (lambda m: m["material"].update(density=1000.0), "p_mass.*density"),
    "material list": (lambda m: m.update(material=[1]), "material"),
    "domain kind": (lambda m: m["domain"].update(kind="sphere"), "domain.*sphere"),
    "domain no matrix": (lambda m: m["domain"].pop("matrix"), "domain.*matrix"),
    "domain walls": (
        lambda m: m.update(domain={"kind": "walls", "lower": [0] * 3, "upper": [1] * 3}),
        r"scalars\[0\] \(periodic\)",
    ),
    "domain singular": (lambda m: m["domain"].update(matrix=[[0] * 3] * 3), "domain"),
    "water bogus": (lambda m: m.update(water={"law": "young_laplace", "suction": -5.0}), "water"),
    "water unknown field": (lambda m: m.update(water={"law": "toroidal", "x": 1}), "water"),
    "water on dry": (lambda m: m.update(water={"law": "toroidal", "suction": 10.0}), "water"),
    "no domain": (lambda m: m.pop("domain"), "domain"),
    "format 2": (lambda m: m.update(format=2), "unsupported checkpoint format"),
}


@pytest.mark.parametrize("case", list(META))
def test_bad_metadata_is_refused(ckpts, scratch, case):
    edit, match = META[case]
    _refused(_with_meta(ckpts["dry"][1], scratch / "t.npz", edit), match)


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(FileNotFoundError, match=re.escape(str(tmp_path / "none"))):
        wd.Scene.load(tmp_path / "none")
    with pytest.raises(IsADirectoryError, match="directory"):
        wd.Scene.load(tmp_path)


# ------------------------------------------------------------------ save / load names (item 4)
def test_save_and_load_agree_on_the_name(ckpts, tmp_path):
    s = wd.Scene.load(ckpts["dry"][0])
    written = s.save(tmp_path / "noext")
    assert written == tmp_path / "noext.npz" and written.is_file()
    assert wd.Scene.load(tmp_path / "noext").step == s.step  # the name given to save
    assert wd.Scene.load(written).step == s.step  # and the one it returned
    assert s.save(str(tmp_path / "b.npz")) == tmp_path / "b.npz"
    assert sorted(os.listdir(tmp_path)) == ["b.npz", "noext.npz"]  # no temporary left
    (tmp_path / "noext").write_text("another file")  # load(name) reads what save(name) wrote
    assert wd.Scene.load(tmp_path / "noext").step == s.step
    buf = io.BytesIO()  # an open file is written and read as is
    assert s.save(buf) is buf
    buf.seek(0)
    np.testing.assert_array_equal(wd.Scene.load(buf).positions, s.positions)


def test_save_refuses_a_directory(ckpts, tmp_path):
    s = wd.Scene.load(ckpts["dry"][0])
    (tmp_path / "d").mkdir()
    with pytest.raises(IsADirectoryError, match="directory"):
        s.save(tmp_path / "d")
    (tmp_path / "e.npz").mkdir()
    with pytest.raises(IsADirectoryError, match="directory"):
        s.save(tmp_path / "e")
    with pytest.raises(FileNotFoundError, match="does not exist"):
        s.save(tmp_path / "no" / "such" / "a.npz")
    assert sorted(os.listdir(tmp_path)) == ["d", "e.npz"]


# ------------------------------------------------------------------ path checkpoints (item 5)
def test_path_checkpoint_refuses_a_file_before_touching_it(ckpts, tmp_path):
    s = wd.Scene.load(ckpts["dry"][0])
    user = tmp_path / "userfile"
    user.write_text("precious")
    with pytest.raises(NotADirectoryError, match=re.escape(str(user))):
        paths.isotropic(s, 2e4, checkpoint=user, max_steps=3000)
    assert user.read_text() == "precious"
    assert sorted(os.listdir(tmp_path)) == ["userfile"]
    assert s.step == wd.Scene.load(ckpts["dry"][0]).step  # and nothing ran


def test_path_checkpoint_refuses_a_foreign_directory(ckpts, tmp_path):
    s = wd.Scene.load(ckpts["dry"][0])
    data = tmp_path / "data"
    data.mkdir()
    (data / "results.csv").write_text("1,2,3")
    with pytest.raises(FileExistsError, match="path.json"):
        paths.isotropic(s, 2e4, checkpoint=data, max_steps=3000)
    assert os.listdir(data) == ["results.csv"]


@pytest.mark.parametrize(
    "content, match",
    [
        ("{bad", "not valid JSON"),
        ("", "not valid JSON"),
        ("[1, 2]", "JSON object"),
        (json.dumps({"kind": "triaxial"}), "params"),
        (
            json.dumps({"kind": "spiral", "params": {}, "state": {}, "axis": 2, "fields": []}),
            "spiral",
        ),
    ],
)
def test_resume_with_a_corrupt_path_json(tmp_path, content, match):
    d = tmp_path / "ck"
    d.mkdir()
    (d / "path.json").write_text(content)
    with pytest.raises(ValueError, match=match) as e:
        paths.resume(d)
    assert str(d / "path.json") in str(e.value)


def test_resume_with_a_corrupt_scene(ckpts, tmp_path):
    d = tmp_path / "ck"
    d.mkdir()
    meta = {"kind": "isotropic", "params": {}, "state": {}, "axis": 2, "fields": []}
    (d / "path.json").write_text(json.dumps(meta))
    (d / "scene.npz").write_bytes(b"")
    with pytest.raises(ValueError, match=re.escape(str(d / "scene.npz"))):
        paths.resume(d)
