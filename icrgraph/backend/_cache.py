"""The kernel cache: the module of kernels, written to a folder of this machine, compiled there.

What is loaded from the cache runs as the user, so the cache is trusted only as far as it is
the user's own: the folder (and its ``__pycache__``) must belong to the user and be writable by
no one else (:func:`folder_problem`), the module is run from the text icrgraph holds, not
from the file or its bytecode, and numba's files (index and machine code, which numba
unpickles) are loaded only where their content hash is the one recorded when they were
written (:data:`MANIFEST`). A file that is damaged, or that icrgraph did not write, is removed
and rebuilt, with a :class:`~icrgraph.errors.CacheWarning`.
"""

from __future__ import annotations

import atexit
import contextlib
import hashlib
import importlib.util
import inspect
import json
import os
import stat
import sys
import warnings
from collections.abc import Callable
from functools import cache
from pathlib import Path
from typing import Any

from icrgraph._files import write_atomic
from icrgraph.errors import BackendError, CacheWarning

__all__ = ["KERNELS", "MANIFEST", "Module", "cache_files", "cache_folder", "cache_problem",
           "clear_cache", "folder_problem", "recorded", "writable"]

#: The file in the cache folder that records, for each file icrgraph (or numba for it) wrote
#: there, its content hash: only files that match are loaded.
MANIFEST = "icrgraph-manifest.json"
#: The permissions of the files icrgraph writes there: the user's alone.
_PRIVATE = 0o600


def folder_problem(folder: Path) -> str:
    """Say why ``folder`` cannot hold kernels safely ('' if it can).

    It must be a folder of the user's (the owner of this process), writable by no one else:
    whoever can write it can plant code that icrgraph would run.

    Parameters
    ----------
    folder : Path
        The folder, existing.

    Returns
    -------
    str
        The problem, in words, or ''.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> folder_problem(pathlib.Path(tempfile.mkdtemp()))
    ''
    """
    try:
        info = folder.stat()
    except OSError as error:
        return f"cannot be read ({error.strerror or error})"
    if not stat.S_ISDIR(info.st_mode):
        return "is not a folder"
    if hasattr(os, "getuid") and info.st_uid != os.getuid():
        return f"belongs to another user (uid {info.st_uid})"
    loose = info.st_mode & 0o022
    if os.name == "posix" and loose:
        who = "group and others" if loose == 0o022 else "its group" if loose & 0o020 else "others"
        return f"can be written by {who} (mode {stat.S_IMODE(info.st_mode):o})"
    return ""


def _folder_ready() -> str:
    """Make the cache folder if need be and check it is the user's own; say why not ('')."""
    folder = cache_folder()
    for place in (folder, folder / "__pycache__"):
        try:
            place.mkdir(parents=True, exist_ok=True, mode=0o700)
        except OSError as error:
            return (f"cannot make the kernel cache {place} ({error.strerror or error}): set "
                    "ICRGRAPH_CACHE_DIR to a folder you can write, or ICRGRAPH_BACKEND=numpy "
                    "to use the numpy path")
        if place != folder and place.is_symlink():
            return (f"{place} is a symbolic link: refusing to load kernels through it (remove "
                    "it, or set ICRGRAPH_CACHE_DIR to another folder)")
        why = folder_problem(place)
        if why:
            return (f"refusing the kernel cache {place}: it {why}, so someone else could plant "
                    f"code there that icrgraph would run. Make it yours (chmod 700 {place}), or "
                    "set ICRGRAPH_CACHE_DIR to a folder of your own")
    if not os.access(folder, os.W_OK | os.X_OK):
        return (f"cannot write the kernel cache {folder}: set ICRGRAPH_CACHE_DIR to a folder "
                "you can write, or ICRGRAPH_BACKEND=numpy")
    return ""


def _safe_folder() -> Path:
    """Return the cache folder, made if need be, once it is checked to be the user's own.

    Raises
    ------
    BackendError
        If it cannot be made, or is not safe to load code from (:func:`folder_problem`).
    """
    why = _folder_ready()
    if why:
        raise BackendError(why)
    return cache_folder()


def cache_problem() -> str:
    """Say why the compiled backend cannot use the kernel cache ('' if it can).

    Where ``auto`` falls back to the numpy path for it, a
    :class:`~icrgraph.errors.CacheWarning` says so, once.

    Returns
    -------
    str
        The problem, or ''.

    Examples
    --------
    >>> cache_problem()
    ''
    """
    return _folder_ready()


def writable() -> bool:
    """Whether the cache folder exists or can be made, is the user's own and can be written.

    Auto falls back to numpy where it cannot (and says so with a
    :class:`~icrgraph.errors.CacheWarning`).
    """
    why = cache_problem()
    if why and why not in _WARNED:
        _WARNED.add(why)
        warnings.warn(f"the compiled backend is off: {why}; the numpy path runs instead",
                      CacheWarning, stacklevel=3)
    return not why


_WARNED: set[str] = set()


def cache_folder() -> Path:
    """Return the folder that holds the generated modules and their compiled code.

    Returns
    -------
    Path
        Where numba keeps the compiled modules.

    Examples
    --------
    >>> cache_folder().name != ""
    True
    """
    given = os.environ.get("ICRGRAPH_CACHE_DIR")
    if given:
        return Path(given)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "icrgraph" / "kernels"


def cache_files() -> list[Path]:
    """Return the files icrgraph wrote in :func:`cache_folder` that are there, in name order.

    Those its record (:data:`MANIFEST`) names: the generated modules (``icrgraph_*.py``) and
    numba's index and machine code for them (in ``__pycache__``). A file of the folder that
    icrgraph did not write is never counted, whatever its name, nor a symbolic link. The folder
    itself may be a link (a cache moved to another disk): the kernels are written through it.

    Returns
    -------
    list of Path
        The files, none of them a symbolic link.

    Raises
    ------
    BackendError
        If the folder's record cannot be read.

    Examples
    --------
    >>> all(f.name.startswith("icrgraph_") for f in cache_files())
    True
    """
    folder = cache_folder()
    found = []
    for name in sorted(_manifest(folder, strict=True)):
        path = folder / name
        if path.parent != folder and path.parent.is_symlink():
            continue
        if path.is_file() and not path.is_symlink():
            found.append(path)
    return sorted(found)


def clear_cache() -> tuple[int, int]:
    """Remove icrgraph's files from the kernel cache; return how many and their bytes.

    Only :func:`cache_files` are removed (never a symbolic link, nor another file of the
    folder), then the record of them. A process that has a kernel loaded keeps it; the next one
    to need it compiles it again (seconds), or takes the numpy path for a small batch.

    Returns
    -------
    removed : int
        The files removed.
    freed : int
        Their size in bytes.

    Raises
    ------
    BackendError
        If the folder cannot be read, or a file cannot be removed (those before it are).

    Examples
    --------
    >>> import os, tempfile
    >>> os.environ["ICRGRAPH_CACHE_DIR"] = tempfile.mkdtemp()
    >>> clear_cache()
    (0, 0)
    >>> del os.environ["ICRGRAPH_CACHE_DIR"]
    """
    folder = cache_folder()
    removed = freed = 0
    for path in cache_files():
        try:
            size = path.stat().st_size
            path.unlink()
        except FileNotFoundError:   # another process removed it first
            continue
        except OSError as error:
            _forget(folder, [path])
            raise BackendError(f"cannot remove {path} ({error.strerror or error}); removed "
                               f"{removed} files before it") from None
        _forget(folder, [path])
        removed += 1
        freed += size
    return removed, freed


# -- the record of what icrgraph wrote ------------------------------------------------------------
def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _manifest(folder: Path, strict: bool = False) -> dict[str, str]:
    """Read the record of the folder: file (relative to it) to content hash.

    A missing record is empty; a damaged one too (every file is then rebuilt), unless
    ``strict``, where a record that cannot be read is an error.
    """
    path = folder / MANIFEST
    try:
        if path.is_symlink():   # not icrgraph's: nothing recorded (so nothing is loaded)
            return {}
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return {}
    except OSError as error:
        if strict:
            raise BackendError(f"cannot read the kernel cache {folder} ({error.strerror or error})"
                               ": set ICRGRAPH_CACHE_DIR to a folder you can read") from None
        return {}
    except ValueError:
        return {}
    if not isinstance(data, dict):
        return {}
    return {str(k): str(v) for k, v in data.items()
            if isinstance(v, str) and ".." not in Path(str(k)).parts
            and not Path(str(k)).is_absolute()}


def _save_manifest(folder: Path, entries: dict[str, str]) -> None:
    write_atomic(folder / MANIFEST, json.dumps(dict(sorted(entries.items())), indent=0),
                 mode=_PRIVATE)


def _remember(folder: Path, paths: list[Path]) -> None:
    """Record the content hashes of ``paths`` (files of the user's that icrgraph wrote)."""
    entries = _manifest(folder)
    for path in paths:
        try:
            info = path.lstat()
            if stat.S_ISREG(info.st_mode) and (not hasattr(os, "getuid")
                                               or info.st_uid == os.getuid()):
                entries[str(path.relative_to(folder))] = _digest(path)
        except OSError:
            continue
    _save_manifest(folder, entries)


def _forget(folder: Path, paths: list[Path]) -> None:
    entries = _manifest(folder)
    for path in paths:
        entries.pop(str(path.relative_to(folder)), None)
    with contextlib.suppress(OSError):   # (a folder that cannot be written: nothing went)
        _save_manifest(folder, entries)


def recorded(folder: Path) -> list[str]:
    """Return the files (relative to ``folder``) its record names, whether or not they are there.

    Parameters
    ----------
    folder : Path
        A kernel cache folder.

    Returns
    -------
    list of str
        The recorded files.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> recorded(pathlib.Path(tempfile.mkdtemp()))
    []
    """
    return sorted(_manifest(folder))


def _compiled_files(folder: Path, name: str) -> list[Path]:
    """Numba's files for module ``name``: its index (``.nbi``) and machine code (``.nbc``)."""
    return sorted((folder / "__pycache__").glob(f"{name}.*"))


def _check_compiled(folder: Path, name: str) -> None:
    """Remove numba's files for ``name`` that were not recorded or are damaged; say so."""
    recorded = _manifest(folder)
    dropped = []
    for path in _compiled_files(folder, name):
        key = str(path.relative_to(folder))
        try:
            good = (not path.is_symlink() and path.is_file()
                    and recorded.get(key) == _digest(path))
        except OSError:
            good = False
        if not good:
            path.unlink(missing_ok=True)
            dropped.append(path.name)
    if dropped:
        _forget(folder, [folder / "__pycache__" / n for n in dropped])
        warnings.warn(f"kernel cache: removed {len(dropped)} file(s) that were damaged or that "
                      f"icrgraph did not write ({', '.join(dropped[:3])}"
                      f"{', ...' if len(dropped) > 3 else ''}); they are compiled again",
                      CacheWarning, stacklevel=4)


@cache
def _kernels_text() -> str:
    """Return the text of the shared kernel module: the kernels and the registry's measures.

    :mod:`icrgraph.backend._kernels` and :mod:`icrgraph.backend._plan_kernels` as they are,
    the registry's scalar measures
    (:attr:`~icrgraph.measures.Measure.scalar`, inlined where called: as calls they cost four
    times what the centres do) and ``measure_all``, which calls them in the registry's order.
    """
    from importlib.resources import files

    from icrgraph.geometry import AT_INFINITY
    from icrgraph.measures import REGISTRY, SAME_DIRECTION, SCALAR_HELPERS

    measures = list(REGISTRY.values())
    helpers: list[Callable[..., Any]] = list(
        dict.fromkeys([*SCALAR_HELPERS, *(m.scalar for m in measures)]))
    # read, not imported: importing it would import numba, which a small batch never does;
    # the planners' kernels are a file of their own, compiled in the same module
    source = "\n\n".join(files("icrgraph.backend").joinpath(name).read_text(encoding="utf-8")
                         .rstrip() for name in ("_kernels.py", "_plan_kernels.py"))
    parts = [source.rstrip(), "",
             "# -- appended by icrgraph.backend: the registry's scalar measures --",
             f"AT_INFINITY = {AT_INFINITY!r}", f"SAME_DIRECTION = {SAME_DIRECTION!r}",
             "Array = None", ""]
    parts += [inspect.getsource(f) for f in helpers]
    parts += [f"{f.__name__} = njit(cache=True, error_model='numpy', inline='always')"
              f"({f.__name__})" for f in helpers]
    parts += ["", "", "@njit(cache=True, error_model='numpy', inline='always')",
              "def measure_all(c, work, euclidean, sine, unit, values, i):"]
    parts += [f"    values[i, {k}] = {m.scalar.__name__}(c, work, euclidean, sine, unit)"
              for k, m in enumerate(measures)] or ["    pass"]
    return "\n".join(parts) + "\n"


def _write(folder: Path, name: str, text: str) -> Path:
    """Write ``text`` to ``folder/name``, atomically, and record it.

    An existing file of that name holding that text is kept; one holding anything else (damaged,
    or not icrgraph's) is replaced, with a :class:`~icrgraph.errors.CacheWarning`. A symlink in
    its place is refused.
    """
    path = folder / name
    if path.is_symlink():
        raise BackendError(f"{path} is a symbolic link: refusing to use it as a kernel "
                           "(remove it, or set ICRGRAPH_CACHE_DIR to another folder)")
    data = text.encode("utf-8")
    if path.exists():
        if path.read_bytes() == data:
            if str(path.relative_to(folder)) not in _manifest(folder):
                _remember(folder, [path])
            return path
        warnings.warn(f"kernel cache: {path.name} did not hold icrgraph's kernels (damaged, or "
                      "written by something else): written again", CacheWarning, stacklevel=4)
    write_atomic(path, data, mode=_PRIVATE)
    _remember(folder, [path])
    return path


def _run(name: str, path: Path, text: str) -> Any:
    """Import module ``name`` from ``text``, as the file ``path`` (where numba keeps its code).

    The text icrgraph holds is compiled, not the file's bytes or a bytecode file beside it: a
    ``.pyc`` planted in ``__pycache__`` is never run.
    """
    spec = importlib.util.spec_from_loader(name, loader=None, origin=str(path))
    if spec is None:   # (spec_from_loader always gives one here)
        raise BackendError(f"cannot import the kernels {name}")
    module = importlib.util.module_from_spec(spec)
    module.__file__ = str(path)
    sys.modules[name] = module
    try:
        exec(compile(text, str(path), "exec"), vars(module))
    except BaseException:
        del sys.modules[name]
        raise
    return module


class Module:
    """A module of compiled code from source ``text``, kept in the kernel cache.

    Written to :func:`cache_folder` under the hash of the text, imported once per process, its
    ``cache=True`` functions keeping their machine code beside it (so a second process loads
    instead of compiling). icrgraph has one, :data:`KERNELS`, shared by every robot.

    Parameters
    ----------
    text : str
        The module's source.
    stem : str
        The start of its file name (the hash follows).

    Attributes
    ----------
    text : str
        The source.
    name : str
        The module's name, and its file's stem, in the cache.

    Examples
    --------
    >>> KERNELS.name.startswith("icrgraph_kernels_")
    True
    """

    def __init__(self, text: str, stem: str = "icrgraph_kernels") -> None:
        self.text = text
        self.name = f"{stem}_{hashlib.sha256(text.encode()).hexdigest()[:20]}"
        self._module: Any = None

    @property
    def imported(self) -> bool:
        """Whether the module is imported in this process."""
        return self._module is not None or self.name in sys.modules

    def load(self) -> Any:
        """Import the module from the cache folder (writing it there first if it is not).

        Returns
        -------
        module
            The imported module; its functions compile (or load their machine code) on
            their first call.

        Raises
        ------
        BackendError
            If the module cannot be written to the cache folder (or a symlink is in its
            place).

        Examples
        --------
        >>> callable(KERNELS.load)
        True
        """
        if self._module is None:
            module = sys.modules.get(self.name)
            if module is None:
                try:
                    folder = _safe_folder()
                    path = _write(folder, f"{self.name}.py", self.text)
                    _check_compiled(folder, self.name)
                except OSError as error:
                    raise BackendError(
                        f"cannot write compiled kernels to {cache_folder()} "
                        f"({error.strerror or error}): set ICRGRAPH_CACHE_DIR to a folder you "
                        "can write, or ICRGRAPH_BACKEND=numpy to use the numpy path") from None
                module = _run(self.name, path, self.text)
                atexit.register(self.record)   # what compiles later in this process too
            self._module = module
        return self._module

    def record(self) -> None:
        """Record the content of numba's files for this module, as they are now.

        Called once a kernel has run (compiled, or loaded): a later process loads exactly these
        files, and rebuilds any other.

        Examples
        --------
        >>> KERNELS.record() if KERNELS.imported else None
        """
        folder = cache_folder()
        with contextlib.suppress(OSError):   # unwritable: nothing of it is loaded next time
            _remember(folder, _compiled_files(folder, self.name))


class _Shared(Module):
    """:data:`KERNELS`, whose text is assembled on first use (not at import)."""

    def __init__(self) -> None:
        self._module = None

    @property
    def text(self) -> str:  # type: ignore[override]
        return _kernels_text()

    @property
    def name(self) -> str:  # type: ignore[override]
        return _kernels_name()

    @property
    def imported(self) -> bool:
        # only load() imports it (and then keeps it): no hashing of the text to answer
        return self._module is not None


@cache
def _kernels_name() -> str:
    # asked at every choice of a path: hashed once
    return f"icrgraph_kernels_{hashlib.sha256(_kernels_text().encode()).hexdigest()[:20]}"


#: The module of every compiled kernel (:mod:`icrgraph.backend._kernels`), shared by every robot.
KERNELS: Module = _Shared()
