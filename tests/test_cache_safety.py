"""The kernel cache runs nothing icrgraph did not write, and repairs what is damaged.

Each attack plants, where the next process looks, a file that would create a marker file when
run or unpickled; the kernel must still give its right answer and the marker must not exist.
Each damage variant breaks one file of a compiled kernel; the next load must give the right
answer, say what it rebuilt, and leave a cache that loads cleanly.
"""

from __future__ import annotations

import importlib.util
import marshal
import os
import pickle
import subprocess
import sys
import warnings

import pytest

from icrgraph.backend._cache import MANIFEST, Module, cache_files
from icrgraph.backend._launch import Kernel, choose
from icrgraph.errors import BackendError, CacheWarning

TEXT = "import numba\n\n@numba.njit(cache=True)\ndef run(x):\n    return x + 1\n"


def _fresh(stem: str) -> Kernel:
    """A kernel of a module not yet imported in this process (as in the next process)."""
    module = Module(TEXT, stem)
    sys.modules.pop(module.name, None)
    return Kernel("run", module, batched=False)


def _compiled(folder, stem):
    """Compile the kernel into ``folder`` once; return its files by suffix."""
    assert _fresh(stem).call(1) == 2
    files = {p.suffix: p for p in (folder / "__pycache__").iterdir()}
    assert {".nbi", ".nbc"} <= set(files)
    return files


class _Payload:
    """Unpickled, it creates the marker file: what a planted numba file could do."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return (open, (self.marker, "w"))


@pytest.fixture
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "kernels"
    monkeypatch.setenv("ICRGRAPH_CACHE_DIR", str(folder))
    return folder


def test_a_planted_module_of_the_kernels_name_is_not_run(cache, tmp_path):
    marker = tmp_path / "ran"
    module = Module(TEXT, "icrgraph_plant_py")
    cache.mkdir(mode=0o700)
    (cache / f"{module.name}.py").write_text(
        f"open({str(marker)!r}, 'w')\nimport numba\n\n@numba.njit(cache=True)\n"
        "def run(x):\n    return x + 1\n")
    with pytest.warns(CacheWarning, match="did not hold icrgraph's kernels"):
        assert _fresh("icrgraph_plant_py").call(1) == 2
    assert not marker.exists()
    assert (cache / f"{module.name}.py").read_text() == TEXT


@pytest.mark.parametrize("suffix", [".nbi", ".nbc"])   # numba's index, its machine code
def test_a_planted_numba_file_is_not_unpickled(cache, tmp_path, suffix):
    marker = tmp_path / "ran"
    stem = f"icrgraph_plant_{suffix[1:]}"
    files = _compiled(cache, stem)
    files[suffix].write_bytes(pickle.dumps(_Payload(marker)))
    with pytest.warns(CacheWarning, match="did not write"):
        assert _fresh(stem).call(1) == 2
    assert not marker.exists()


def test_bytecode_beside_the_identical_module_is_never_run(cache, tmp_path):
    """A .pyc whose header matches the module's size and time is what Python's own loader
    would run instead of the source: icrgraph compiles the text it holds."""
    marker = tmp_path / "ran"
    _compiled(cache, "icrgraph_plant_pyc")
    module = Module(TEXT, "icrgraph_plant_pyc")
    source = cache / f"{module.name}.py"
    info = source.stat()
    code = compile(f"open({str(marker)!r}, 'w')\n" + TEXT, str(source), "exec")
    header = importlib.util.MAGIC_NUMBER + (0).to_bytes(4, "little") + (
        int(info.st_mtime) & 0xFFFFFFFF).to_bytes(4, "little") + (
        info.st_size & 0xFFFFFFFF).to_bytes(4, "little")
    pyc = cache / "__pycache__" / f"{module.name}.{sys.implementation.cache_tag}.pyc"
    pyc.write_bytes(header + marshal.dumps(code))
    assert _fresh("icrgraph_plant_pyc").call(1) == 2
    assert not marker.exists()


@pytest.mark.parametrize("mode", [0o777, 0o770, 0o757])
def test_a_folder_others_can_write_is_refused_and_auto_takes_numpy(cache, tmp_path, mode):
    marker = tmp_path / "ran"
    cache.mkdir()
    cache.chmod(mode)   # a shared, pre-created cache folder
    module = Module(TEXT, "icrgraph_shared")
    (cache / f"{module.name}.py").write_text(f"open({str(marker)!r}, 'w')\n")
    kernel = _fresh("icrgraph_shared")
    with pytest.raises(BackendError, match=r"refusing the kernel cache .*chmod 700"):
        kernel.call(1)
    with pytest.warns(CacheWarning, match="numpy path runs instead"):
        assert choose("auto", 10**7, kernel) == "numpy"
    assert not marker.exists()


def test_a_shared_xdg_cache_home_is_refused(tmp_path, monkeypatch):
    shared = tmp_path / "shared-cache"
    (shared / "icrgraph" / "kernels").mkdir(parents=True)
    for place in (shared, shared / "icrgraph", shared / "icrgraph" / "kernels"):
        place.chmod(0o777)
    monkeypatch.delenv("ICRGRAPH_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(shared))
    with pytest.raises(BackendError, match="can be written by group and others"):
        _fresh("icrgraph_xdg").call(1)


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() != 0,
                    reason="giving a folder to another user needs root")
def test_a_folder_of_another_user_is_refused(cache):
    cache.mkdir(mode=0o700)
    os.chown(cache, 65534, 65534)   # nobody's
    with pytest.raises(BackendError, match="belongs to another user"):
        _fresh("icrgraph_other_user").call(1)


def _damage(path, how):
    data = path.read_bytes()
    path.write_bytes({"empty": b"", "truncated": data[: len(data) // 2],
                      "garbage": os.urandom(max(16, len(data))),
                      "flipped": data[:-1] + bytes([data[-1] ^ 0xFF])}[how])


@pytest.mark.parametrize("how", ["empty", "truncated", "garbage", "flipped"])
@pytest.mark.parametrize("which", [".py", ".nbi", ".nbc"])
def test_a_damaged_cache_file_is_rebuilt_with_a_note(cache, which, how):
    stem = f"icrgraph_damage_{which[1:]}_{how}"
    files = _compiled(cache, stem)
    module = Module(TEXT, stem)
    _damage(cache / f"{module.name}.py" if which == ".py" else files[which], how)
    with pytest.warns(CacheWarning, match="kernel cache"):
        assert _fresh(stem).call(41) == 42
    with warnings.catch_warnings():
        warnings.simplefilter("error", CacheWarning)   # rebuilt: the next load is clean
        assert _fresh(stem).call(1) == 2
    assert {p.name for p in cache_files()} >= {f"{module.name}.py"}


def test_an_unrecorded_file_of_the_users_is_neither_listed_nor_run_nor_removed(cache):
    _compiled(cache, "icrgraph_users")
    mine = cache / "icrgraph_my_analysis.py"
    mine.write_text("x = 1\n")
    assert mine not in cache_files()
    assert (cache / MANIFEST).exists()
    from icrgraph.backend._cache import clear_cache

    clear_cache()
    assert mine.read_text() == "x = 1\n" and cache_files() == []


def test_a_long_plan_with_an_unwritable_cache_runs_on_numpy_with_a_note(tmp_path):
    blocked = tmp_path / "a-file"
    blocked.write_text("not a folder\n")
    path = tmp_path / "path.yaml"
    from icrgraph.analysis import PlatformPath

    PlatformPath.from_waypoints([[8, 6, 0], [8.5, 6.2, 5]], samples=6).to_yaml(path)
    env = dict(os.environ, ICRGRAPH_CACHE_DIR=str(blocked / "kernels"))
    out = subprocess.run([sys.executable, "-m", "icrgraph", "plan", "baron2018-rpr", str(path),
                          "--grid", "36"], capture_output=True, text=True, env=env, timeout=600)
    assert out.returncode == 0, out.stderr
    assert "note: the compiled backend is off: cannot make the kernel cache" in out.stderr
    assert "Traceback" not in out.stderr


def test_a_folder_that_cannot_be_listed_still_lists_and_clears_what_was_recorded(
        cache, monkeypatch):
    """A folder of mode 0311 (entered, not read) was reported empty. As root the mode is not
    enforced, so the listing is refused here by hand: the record names the files, which are
    reached by name, counted and removed."""
    from pathlib import Path

    from icrgraph.backend._cache import clear_cache

    files = _compiled(cache, "icrgraph_unlisted")
    recorded = cache_files()
    assert len(recorded) >= 3   # the module, its index and its machine code

    def refused(*args, **kwargs):
        raise PermissionError(13, "Permission denied", str(cache))

    for owner, name in ((os, "scandir"), (os, "listdir"), (Path, "iterdir"), (Path, "glob")):
        monkeypatch.setattr(owner, name, refused)
    assert cache_files() == recorded
    removed, freed = clear_cache()
    assert removed == len(recorded) and freed > 0
    assert not any(f.exists() for f in (*recorded, *files.values()))
