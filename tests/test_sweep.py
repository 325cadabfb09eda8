"""Sweeps: chunks on disk, resume, and the same numbers serially, on a process pool and on a
local Dask cluster."""

from __future__ import annotations

import math
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest
from conftest import meet_of_lines

from icrgraph.analysis._sweep import SweepSpec, run_sweep
from icrgraph.cli import main
from icrgraph.errors import IcrGraphError

SPEC = {
    "mechanism": "baron2018-rpr",
    "poses": {"x": {"from": 6, "to": 10, "count": 6}, "y": {"from": 5, "to": 9, "count": 5}},
    "redundant": {"P3": {"from": 120, "to": 160, "count": 4}},
    "design": {"P1.x": [-0.5, 0.0, 0.5]},
    "measure": "distance",
    "chunk": 50,
}


@pytest.fixture
def spec():
    return SweepSpec.from_dict(SPEC)


def independent(offset, x, y, angle_deg, measure="distance"):
    """The paper's construction for one point of the sweep, written here: the smallest
    distance of S, R and T, or their smallest projective distance in the frame of the
    paper's configuration (the file's joints, whatever the design variant)."""
    p = {"P1": (offset, 2), "P2": (16, 2), "P3": (9, 1), "P4": (3.05, 5.36),
         "P5": (14.47, 1.70), "P6": (6, 6), "P7": (10, 6)}
    p = {k: np.array(v, dtype=float) for k, v in p.items()}
    shift = np.array([x, y]) - (p["P6"] + p["P7"]) / 2
    p["P6"], p["P7"] = p["P6"] + shift, p["P7"] + shift
    turn = math.radians(angle_deg) - math.atan2(*(p["P4"] - p["P3"])[::-1])
    c, s = math.cos(turn), math.sin(turn)
    for name in ("P4", "P5"):
        p[name] = p["P3"] + np.array([[c, -s], [s, c]]) @ (p[name] - p["P3"])
    big_s = meet_of_lines(p["P1"], p["P6"], p["P2"], p["P7"])
    q = meet_of_lines(p["P4"], p["P6"], p["P5"], p["P7"])
    r = meet_of_lines(p["P3"], q, p["P1"], p["P6"])
    t = meet_of_lines(p["P3"], q, p["P2"], p["P7"])
    if measure == "projective":
        file = np.array([(0, 2), (16, 2), (9, 1), (3.05, 5.36), (14.47, 1.70), (6, 6), (10, 6)])
        centre = file.mean(axis=0)
        scale = np.sqrt(((file - centre) ** 2).sum(-1).mean())
        units = [np.append((c - centre) / scale, 1.0) for c in (big_s, r, t)]
        units = [u / np.linalg.norm(u) for u in units]
        return min(np.linalg.norm(np.cross(a, b)) for a, b in
                   ((units[0], units[1]), (units[0], units[2]), (units[1], units[2])))
    return min(np.linalg.norm(big_s - r), np.linalg.norm(big_s - t), np.linalg.norm(r - t))


def test_serial_sweep_values(spec, tmp_path):
    values = run_sweep(spec, tmp_path / "serial", progress=False)
    assert values.shape == (3, 30, 4)
    xs = SPEC["poses"]["x"]
    grid_x = np.linspace(xs["from"], xs["to"], xs["count"])
    grid_y = np.linspace(5, 9, 5)
    angles = np.linspace(120, 160, 4)
    for design, pose, value in ((0, 0, 0), (2, 17, 3), (1, 29, 1)):
        x, y = grid_x[pose // 5], grid_y[pose % 5]
        expected = independent(SPEC["design"]["P1.x"][design], x, y, angles[value])
        assert values[design, pose, value] == pytest.approx(expected, rel=1e-8)
    saved = np.load(tmp_path / "serial" / "result.npz")
    np.testing.assert_array_equal(saved["values"], values)
    np.testing.assert_array_equal(saved["design.P1.x"], [-0.5, 0.0, 0.5])


def test_design_variants_are_measured_in_the_original_frame(tmp_path):
    spec = SweepSpec.from_dict({**SPEC, "measure": "projective"})
    values = run_sweep(spec, tmp_path / "projective", progress=False)
    grid_x = np.linspace(6, 10, 6)
    grid_y = np.linspace(5, 9, 5)
    angles = np.linspace(120, 160, 4)
    for design, pose, value in ((0, 3, 0), (2, 17, 3), (1, 29, 1), (2, 8, 2)):
        x, y = grid_x[pose // 5], grid_y[pose % 5]
        expected = independent(SPEC["design"]["P1.x"][design], x, y, angles[value],
                               "projective")
        assert values[design, pose, value] == pytest.approx(expected, rel=1e-8)


def test_process_pool_and_dask_give_identical_results(spec, tmp_path):
    serial = run_sweep(spec, tmp_path / "serial", progress=False)
    with ProcessPoolExecutor(2) as pool:
        pooled = run_sweep(spec, tmp_path / "pool", executor=pool, progress=False)
    np.testing.assert_array_equal(pooled, serial)
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        clustered = run_sweep(spec, tmp_path / "dask", executor=client.get_executor(),
                              progress=False)
    np.testing.assert_array_equal(clustered, serial)


def test_an_interrupted_sweep_resumes_without_redoing_chunks(spec, tmp_path):
    folder = tmp_path / "run"
    with pytest.raises(IcrGraphError, match="still to do"):
        run_sweep(spec, folder, max_chunks=2, progress=False)
    first = sorted(folder.glob("chunk-*.npz"))
    assert len(first) == 2
    stamps = {f: f.stat().st_mtime_ns for f in first}
    # A half-written chunk from a killed worker has a temporary name: it does not count.
    (folder / ".chunk-000002.tmp999.npz").write_bytes(b"half")
    assert not (folder / "result.npz").exists()
    values = run_sweep(spec, folder, progress=False)
    assert all(f.stat().st_mtime_ns == stamps[f] for f in first)
    np.testing.assert_array_equal(values, run_sweep(spec, tmp_path / "fresh", progress=False))


def test_a_folder_of_another_sweep_is_refused(spec, tmp_path):
    run_sweep(spec, tmp_path / "run", progress=False)
    other = SweepSpec.from_dict({**SPEC, "measure": "content"})
    with pytest.raises(IcrGraphError, match="different sweep"):
        run_sweep(other, tmp_path / "run", progress=False)


def test_bad_specs_are_explained():
    with pytest.raises(IcrGraphError, match="unknown field"):
        SweepSpec.from_dict({**SPEC, "colour": "red"})
    with pytest.raises(IcrGraphError, match="poses takes angle, x, y, not 'z'"):
        SweepSpec.from_dict({**SPEC, "poses": {"z": [1, 2]}})


def test_cli_sweep(tmp_path, capsys):
    spec = tmp_path / "study.yaml"
    spec.write_text("mechanism: 3rpr\nposes:\n  x: [4, 5, 6]\n  y: [3, 4]\nchunk: 2\n")
    assert main(["sweep", str(spec), "--workers", "2"]) == 0
    out = capsys.readouterr().out
    assert "1 design(s) x 6 pose(s) x 1 redundant value(s)" in out
    assert (tmp_path / "study-sweep" / "result.npz").exists()


# -- integrity -----------------------------------------------------------------------------------

def _corrupt(path, how):
    data = dict(np.load(path))
    if how == "garbage":
        path.write_bytes(b"not a chunk at all")
    elif how == "truncated":
        path.write_bytes(path.read_bytes()[:100])
    elif how == "empty":
        path.write_bytes(b"")
    elif how == "wrong length":
        data["values"] = data["values"][:-1]
        np.savez(path, **data)
    elif how == "edited":
        data["values"] = data["values"] + 1.0
        np.savez(path, **data)
    elif how == "nan":
        data["values"] = np.full_like(data["values"], np.nan)
        np.savez(path, **data)
    elif how == "missing key":
        del data["checksum"]
        np.savez(path, **data)
    elif how == "pickled":
        np.save(path.with_suffix(".npy"), np.array([object()], dtype=object), allow_pickle=True)
        path.write_bytes(path.with_suffix(".npy").read_bytes())


@pytest.mark.parametrize("how", ["garbage", "truncated", "empty", "wrong length", "edited",
                                 "nan", "missing key", "pickled"])
def test_a_corrupt_chunk_is_recomputed_and_named(spec, tmp_path, how):
    folder = tmp_path / "run"
    clean = run_sweep(spec, folder, progress=False)
    victim = folder / "chunk-000001.npz"
    _corrupt(victim, how)
    said = []
    again = run_sweep(spec, folder, progress=False, log=said.append)
    np.testing.assert_array_equal(again, clean)
    assert said and "chunk-000001.npz" in said[0] and "recomputed" in said[0]


def test_a_chunk_holding_another_chunks_range_is_recomputed(spec, tmp_path):
    folder = tmp_path / "run"
    clean = run_sweep(spec, folder, progress=False)
    (folder / "chunk-000002.npz").write_bytes((folder / "chunk-000000.npz").read_bytes())
    said = []
    np.testing.assert_array_equal(run_sweep(spec, folder, progress=False, log=said.append),
                                  clean)
    assert "holds points 0 to 50, not 100 to 150" in said[0]


def test_an_edited_mechanism_file_is_refused(tmp_path):
    import icrgraph

    mechanism = tmp_path / "robot.yaml"
    mechanism.write_text(icrgraph.load("3rpr").to_yaml())
    spec = SweepSpec.from_dict({"mechanism": str(mechanism), "poses": {"x": [4, 5, 6]},
                                "chunk": 1})
    with pytest.raises(IcrGraphError, match="still to do"):
        run_sweep(spec, tmp_path / "run", progress=False, max_chunks=1)
    mechanism.write_text(mechanism.read_text().replace("at: [0, 0]", "at: [0.5, 0]"))
    with pytest.raises(IcrGraphError, match="has changed since this sweep started"):
        run_sweep(spec, tmp_path / "run", progress=False)


@pytest.mark.parametrize(("text", "message"), [
    ("chunk: .inf", "chunk is inf"),
    ("chunk: 0", "chunk is 0"),
    ("chunk: '5'", "chunk is '5'"),
    ("poses: [1, 2]", "poses is [1, 2], not a mapping"),
    ("poses: {x: ['1', '2']}", "poses.x.0 is '1', not a number"),
    ("poses: {x: [1e308]}", "must be finite and within"),
    ("poses: {x: {from: 0, to: 1, count: 1e12}}", "count is 1000000000000.0"),
    ("poses: {x: {from: 0, to: 1, count: 100000}, y: {from: 0, to: 1, count: 100000}}",
     "more than 1,000,000,000"),
    ("redundant: {P3: " + "[" * 100 + "]" * 100 + "}", "nests more than"),
    ("measure: closeness", "measure is 'closeness'"),
])
def test_spec_values_are_validated_with_located_messages(tmp_path, capsys, text, message):
    path = tmp_path / "spec.yaml"
    path.write_text("mechanism: baron2018-rpr\n" + text + "\n")
    assert main(["sweep", str(path)]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert f"{path}:" in err and "fix:" in err
