import json
import os
import subprocess
import sys
import textwrap
import xml.etree.ElementTree as ET
from pathlib import Path

import h5py
import numpy as np
import pytest

from mps_petsc.output.atomic import write_json_atomic
from mps_petsc.output.probes import ProbeWriter, read_probes
from mps_petsc.output.snapshots import SnapshotWriter

ROOT = Path(__file__).resolve().parents[1]


def _samples(n, npr=3, ng=2, seed=0):
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(1e-4, 1e-3, n))
    return t, rng.normal(size=(n, npr)) * 1e4, rng.normal(size=(n, ng)), rng.uniform(0, 5, n)


def test_probe_round_trip(tmp_path):
    path = tmp_path / "probes.h5"
    t, p, e, fr = _samples(1000)
    attrs = {"case": "dambreak", "dx": 0.01, "n": 7, "cfg": {"a": [1, 2], "b": {"c": "d"}},
             "names": ["P1", "P2"], "none": None}
    w = ProbeWriter(path, ["P1", "P2", "P3"], ["G1", "G2"], front=True, attrs=attrs, buffer=64)
    for i in range(1000):
        w.append(t[i], p[i], e[i], None if i == 5 else fr[i])
    w.close(steps=1000, wall_time=np.float64(12.5))
    w.close()  # idempotent

    r = read_probes(path)
    np.testing.assert_array_equal(r["time"], t)
    assert list(r["pressure"]) == ["P1", "P2", "P3"]
    assert list(r["eta"]) == ["G1", "G2"]
    for j, name in enumerate(["P1", "P2", "P3"]):
        np.testing.assert_array_equal(r["pressure"][name], p[:, j])
    for j, name in enumerate(["G1", "G2"]):
        np.testing.assert_array_equal(r["eta"][name], e[:, j])
    exp_front = fr.copy()
    exp_front[5] = np.nan
    np.testing.assert_array_equal(r["front"], exp_front)  # NaN compares equal here
    a = r["attrs"]
    assert a["cfg"] == {"a": [1, 2], "b": {"c": "d"}}
    assert a["names"] == ["P1", "P2"] and a["none"] is None
    assert a["case"] == "dambreak" and a["dx"] == 0.01 and a["n"] == 7
    assert a["steps"] == 1000 and a["wall_time"] == 12.5
    with h5py.File(path) as f:  # resizable + chunked as promised
        assert f["time"].maxshape == (None,) and f["time"].chunks is not None


def test_probe_no_front_no_probes(tmp_path):
    path = tmp_path / "probes.h5"
    with ProbeWriter(path, [], ["G"], front=False, attrs={}, buffer=3) as w:
        for i in range(7):
            w.append(0.1 * i, np.empty(0), [float(i)], None)
    r = read_probes(path)
    assert r["front"] is None and r["pressure"] == {}
    np.testing.assert_array_equal(r["eta"]["G"], np.arange(7.0))
    with pytest.raises(ValueError):
        ProbeWriter(tmp_path / "x.h5", ["a/b"], [], front=False, attrs={})


def test_probe_killed_writer(tmp_path):
    path = tmp_path / "probes.h5"
    code = textwrap.dedent(f"""
        import os, signal, sys
        import numpy as np
        sys.path.insert(0, {str(ROOT)!r})
        from mps_petsc.output.probes import ProbeWriter
        w = ProbeWriter({str(path)!r}, ["P1", "P2", "P3"], ["G1", "G2"], True, {{"k": {{"v": 1}}}})
        for i in range(510):
            w.append(i * 0.01, np.arange(3.0) + i, np.arange(2.0) - i, float(i))
            if i == 499:
                w.flush()
        os.kill(os.getpid(), signal.SIGKILL)
    """)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, timeout=60)
    assert proc.returncode == -9, proc.stderr.decode()

    r = read_probes(path)
    n = len(r["time"])
    assert n >= 500
    i = np.arange(n)
    np.testing.assert_array_equal(r["time"], i * 0.01)
    for j in range(3):
        np.testing.assert_array_equal(r["pressure"][f"P{j + 1}"], j + i)
    for j in range(2):
        np.testing.assert_array_equal(r["eta"][f"G{j + 1}"], j - i)
    np.testing.assert_array_equal(r["front"], i.astype(float))
    assert r["attrs"] == {"k": {"v": 1}}


def _fields(n, seed):
    rng = np.random.default_rng(seed)
    return {"x": rng.uniform(0, 1, n), "y": rng.uniform(0, 1, n),
            "u": rng.normal(size=n), "v": rng.normal(size=n), "p": rng.normal(size=n),
            "n": rng.normal(size=n), "kind": rng.integers(0, 3, n).astype(np.int8),
            "gid": rng.permutation(n).astype(np.int64)}


def test_snapshot_round_trip(tmp_path):
    h5p, xp = tmp_path / "particles.h5", tmp_path / "particles.xdmf"
    counts, times, steps = [50, 37, 37], [0.0, 0.125, 0.3], [0, 100, 240]
    snaps = [_fields(n, s) for s, n in enumerate(counts)]
    with SnapshotWriter(h5p, xp, {"case": "c", "cfg": {"dx": 0.01}}) as w:
        for t, s, fl in zip(times, steps, snaps):
            w.write(t, s, fl)
        # XDMF already valid while the writer is still open
        assert len(ET.parse(xp).getroot().find("Domain/Grid").findall("Grid")) == 3

    with h5py.File(h5p) as f:
        assert json.loads(f.attrs["cfg"]) == {"dx": 0.01}
        assert list(f["snapshots"]) == ["000000", "000001", "000002"]
        for k, (t, s, fl) in enumerate(zip(times, steps, snaps)):
            g = f[f"snapshots/{k:06d}"]
            assert g.attrs["time"] == t and g.attrs["step"] == s
            for name, a in fl.items():
                assert g[name].dtype == a.dtype
                np.testing.assert_array_equal(g[name][()], a)
            xyz = g["xyz"][()]
            np.testing.assert_array_equal(xyz[:, :2], np.column_stack([fl["x"], fl["y"]]))
            assert not xyz[:, 2].any()
            np.testing.assert_array_equal(g["connectivity"][()], np.arange(len(fl["x"])))

        root = ET.parse(xp).getroot()
        coll = root.find("Domain/Grid")
        assert coll.get("GridType") == "Collection" and coll.get("CollectionType") == "Temporal"
        grids = coll.findall("Grid")
        assert [float(g.find("Time").get("Value")) for g in grids] == times
        for g, fl in zip(grids, snaps):
            assert g.find("Topology").get("TopologyType") == "Polyvertex"
            assert g.find("Geometry").get("GeometryType") == "XYZ"
            assert {a.get("Name") for a in g.findall("Attribute")} == set(fl) - {"x", "y"}
            assert all(a.get("Center") == "Node" for a in g.findall("Attribute"))
        items = root.findall(".//DataItem")
        assert len(items) == 3 * (2 + len(snaps[0]) - 2)
        for it in items:
            fname, dpath = it.text.strip().split(":", 1)
            assert fname == "particles.h5" and dpath.startswith("/snapshots/")
            dims = tuple(int(d) for d in it.get("Dimensions").split())
            assert f[dpath].shape == dims
            assert int(it.get("Precision")) == f[dpath].dtype.itemsize
    assert not list(tmp_path.glob("*.tmp*"))


def test_snapshot_rejects_bad_fields(tmp_path):
    with SnapshotWriter(tmp_path / "a.h5", tmp_path / "a.xdmf", {}) as w:
        with pytest.raises(ValueError):
            w.write(0.0, 0, {"x": np.zeros(3), "y": np.zeros(2)})
        with pytest.raises(ValueError):
            w.write(0.0, 0, {"x": np.zeros(3)})
    assert ET.parse(tmp_path / "a.xdmf").getroot().find("Domain/Grid").findall("Grid") == []


def test_write_json_atomic(tmp_path):
    path = tmp_path / "summary.json"
    path.write_text("old")
    data = {"a": np.float64(1.5), "b": np.int32(3), "c": np.arange(3), "d": np.bool_(True),
            "e": {"f": np.array([[1.0, 2.0]])}, "g": "s"}
    write_json_atomic(path, data)
    assert json.loads(path.read_text()) == {"a": 1.5, "b": 3, "c": [0, 1, 2], "d": True,
                                            "e": {"f": [[1.0, 2.0]]}, "g": "s"}
    assert '\n  "a": 1.5' in path.read_text()  # indent 2
    assert os.listdir(tmp_path) == ["summary.json"]
