import json
import zipfile

import numpy as np
import pytest

from seqbook import __version__, io


@pytest.fixture
def params():
    rng = np.random.default_rng(0)
    return {
        "W": rng.normal(size=(4, 3)),
        "b": np.arange(3, dtype=np.float32),
        "mask": np.array([True, False, True]),
    }


def test_round_trip(tmp_path, params):
    path = io.save(tmp_path / "model", params, {"model_class": "CTRNN", "seed": 3, "tau": [1, 5]})
    assert path.suffix == ".npz" and path.exists()
    loaded, meta = io.load(path)
    assert sorted(loaded) == sorted(params)
    for k in params:
        np.testing.assert_array_equal(loaded[k], params[k])
        assert loaded[k].dtype == params[k].dtype
    assert meta["model_class"] == "CTRNN" and meta["seed"] == 3 and meta["tau"] == [1, 5]
    assert meta["library_version"] == __version__ and meta["format_version"] == io.FORMAT_VERSION
    header = io.read_header(path)
    assert header["arrays"]["W"] == {"shape": [4, 3], "dtype": "float64"}


def test_truncated_file(tmp_path, params):
    path = io.save(tmp_path / "m.npz", params, {})
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match="truncated|not a readable|corrupt"):
        io.load(path)


def test_wrong_format_version(tmp_path, params):
    path = io.save(tmp_path / "m.npz", params, {})
    with np.load(path) as npz:
        arrays = {k: npz[k] for k in npz.files}
    header = json.loads(arrays["__header__"].tobytes())
    header["format_version"] = 99
    arrays["__header__"] = np.frombuffer(json.dumps(header).encode(), dtype=np.uint8)
    np.savez(path, **arrays)
    with pytest.raises(ValueError, match="format version 99"):
        io.load(path)


def test_plain_npz_without_header(tmp_path, params):
    path = tmp_path / "plain.npz"
    np.savez(path, **params)
    with pytest.raises(ValueError, match="without a seqbook header"):
        io.load(path)


def test_object_array_in_file_is_refused(tmp_path, params):
    path = io.save(tmp_path / "m.npz", params, {})
    with np.load(path) as npz:
        arrays = {k: npz[k] for k in npz.files}
    header = json.loads(arrays["__header__"].tobytes())
    header["arrays"]["evil"] = {"shape": [2], "dtype": "object"}
    arrays["__header__"] = np.frombuffer(json.dumps(header).encode(), dtype=np.uint8)
    arrays["evil"] = np.array([{"a": 1}, None], dtype=object)
    np.savez(path, **arrays)  # numpy pickles the object array on write
    with pytest.raises(ValueError, match="pickle"):
        io.load(path)


def test_save_refuses_object_arrays_and_writes_nothing(tmp_path):
    target = tmp_path / "bad.npz"
    with pytest.raises(ValueError, match="dtype object"):
        io.save(target, {"x": np.array([None, 1], dtype=object)}, {})
    assert list(tmp_path.iterdir()) == []


def test_failed_save_leaves_no_file(tmp_path, params):
    target = tmp_path / "m.npz"
    with pytest.raises(ValueError, match="JSON"):
        io.save(target, params, {"not_json": object()})
    assert list(tmp_path.iterdir()) == []
    # an existing checkpoint survives a failed overwrite unchanged
    io.save(target, params, {"v": 1})
    with pytest.raises(ValueError):
        io.save(target, params, {"nan": float("nan")})
    assert io.load(target)[1]["v"] == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.npz"]


def test_header_and_arrays_must_agree(tmp_path, params):
    path = io.save(tmp_path / "m.npz", params, {})
    with np.load(path) as npz:
        arrays = {k: npz[k] for k in npz.files}
    arrays["W"] = arrays["W"][:2]
    np.savez(path, **arrays)
    with pytest.raises(ValueError, match="header says shape"):
        io.load(path)


def test_missing_and_foreign_files(tmp_path):
    with pytest.raises(ValueError, match="no checkpoint"):
        io.load(tmp_path / "nothing.npz")
    foreign = tmp_path / "foreign.npz"
    with zipfile.ZipFile(foreign, "w") as z:
        z.writestr("hello.txt", "not numpy")
    with pytest.raises(ValueError):
        io.load(foreign)


def test_bad_names(tmp_path):
    with pytest.raises(ValueError, match="array names"):
        io.save(tmp_path / "m", {"__header__": np.zeros(1)}, {})
    with pytest.raises(TypeError, match="dict of arrays"):
        io.save(tmp_path / "m", [np.zeros(1)], {})


def test_checkpointable_mixin_saves_loads_and_refuses_foreign_classes(tmp_path):
    from seqbook.io import Checkpointable

    class Memory(Checkpointable):
        def __init__(self, w, name="m"):
            self.w, self.name = np.asarray(w, dtype=float), name

        def to_checkpoint(self):
            return {"w": self.w}, {"name": self.name}

        @classmethod
        def from_checkpoint(cls, arrays, meta):
            cls.check_checkpoint_class(meta)
            return cls(arrays["w"], meta["name"])

    class Other(Memory):
        pass

    path = Memory([[1.0, 2.0]], "seq").save(tmp_path / "mem")
    assert path.suffix == ".npz"
    back = Memory.load(path)
    assert back.name == "seq" and np.array_equal(back.w, [[1.0, 2.0]])
    assert io.read_header(path)["model_class"] == "Memory"
    with pytest.raises(
        ValueError, match=r"checkpoint holds model_class 'Memory', expected 'Other'"
    ):
        Other.load(path)


def test_json_table_round_trip_and_refusals(tmp_path):
    path = tmp_path / "rows.json"
    assert io.load_json_table(path) == {}
    rows = {"b": {"seconds": 1.5}, "a": {"seconds": 2, "note": "x"}}
    io.save_json_table(path, rows)
    assert io.load_json_table(path) == rows
    assert path.read_text().index('"a"') < path.read_text().index('"b"')  # sorted keys
    assert [p.name for p in tmp_path.iterdir()] == ["rows.json"]  # no temporary file left
    path.write_text("[1, 2]")
    with pytest.raises(ValueError, match="paper-times"):
        io.load_json_table(path, "paper-times file")
    path.write_text('{"a": 3}')
    with pytest.raises(ValueError, match="JSON object of rows"):
        io.load_json_table(path)
    path.write_text('{"a": ')
    with pytest.raises(ValueError, match="not valid JSON"):
        io.load_json_table(path)


def test_failed_json_save_keeps_the_old_file(tmp_path):
    path = tmp_path / "rows.json"
    io.save_json_table(path, {"a": {"x": 1}})
    with pytest.raises(ValueError):
        io.save_json_table(path, {"a": {"x": float("nan")}})  # not JSON: refused before writing
    assert io.load_json_table(path) == {"a": {"x": 1}}
    assert [p.name for p in tmp_path.iterdir()] == ["rows.json"]
    with pytest.raises(TypeError, match="dict of rows"):
        io.save_json_table(path, [1])
