"""The kernel cache: the module of kernels, written to a folder of this machine, compiled there."""

from __future__ import annotations

import hashlib
import importlib.util
import inspect
import os
import sys
import tempfile
from collections.abc import Callable
from functools import cache
from pathlib import Path
from typing import Any

from icrgraph.errors import BackendError

__all__ = ["KERNELS", "Module", "cache_files", "cache_folder", "clear_cache"]


def _writable() -> bool:
    """Whether the cache folder exists or can be made, and can be written.

    Auto falls back to numpy where it cannot.
    """
    folder = cache_folder()
    try:
        folder.mkdir(parents=True, exist_ok=True, mode=0o700)
    except OSError:
        return False
    return os.access(folder, os.W_OK | os.X_OK)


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
    """Return icrgraph's files in :func:`cache_folder`, in name order.

    Its generated modules (``icrgraph_*.py``), their bytecode and numba's machine code for them
    (``__pycache__/icrgraph_*``); nothing else in the folder, and no symbolic link in it, is
    counted. The folder itself may be a link (a cache moved to another disk): the kernels are
    written through it.

    Returns
    -------
    list of Path
        The files, none of them a symbolic link.

    Raises
    ------
    BackendError
        If the folder cannot be read.

    Examples
    --------
    >>> all(f.name.startswith("icrgraph_") for f in cache_files())
    True
    """
    folder = cache_folder()
    found = []
    try:
        for place in (folder, folder / "__pycache__"):
            if (place != folder and place.is_symlink()) or not place.is_dir():
                continue
            found += [f for f in place.glob("icrgraph_*") if f.is_file() and not f.is_symlink()]
    except OSError as error:
        raise BackendError(f"cannot read the kernel cache {folder} ({error.strerror or error}): "
                           "set ICRGRAPH_CACHE_DIR to a folder you can read") from None
    return sorted(found)


def clear_cache() -> tuple[int, int]:
    """Remove icrgraph's files from the kernel cache; return how many and their bytes.

    Only :func:`cache_files` are removed (never a symbolic link, nor another file of the
    folder). A process that has a kernel loaded keeps it; the next one to need it compiles it
    again (seconds), or takes the numpy path for a small batch.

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
    removed = freed = 0
    for path in cache_files():
        try:
            size = path.stat().st_size
            path.unlink()
        except FileNotFoundError:   # another process removed it first
            continue
        except OSError as error:
            raise BackendError(f"cannot remove {path} ({error.strerror or error}); removed "
                               f"{removed} files before it") from None
        removed += 1
        freed += size
    return removed, freed


@cache
def _kernels_text() -> str:
    """Return the text of the shared kernel module: the kernels and the registry's measures.

    :mod:`icrgraph.backend._kernels` as it is, the registry's scalar measures
    (:attr:`~icrgraph.measures.Measure.scalar`, inlined where called: as calls they cost four
    times what the centres do) and ``measure_all``, which calls them in the registry's order.
    """
    from importlib.resources import files

    from icrgraph.geometry import AT_INFINITY
    from icrgraph.measures import REGISTRY, SAME_DIRECTION, SCALAR_HELPERS

    measures = list(REGISTRY.values())
    helpers: list[Callable[..., Any]] = list(
        dict.fromkeys([*SCALAR_HELPERS, *(m.scalar for m in measures)]))
    # read, not imported: importing it would import numba, which a small batch never does
    source = files("icrgraph.backend").joinpath("_kernels.py").read_text(encoding="utf-8")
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
    """Write ``text`` to ``folder/name``, atomically.

    An existing file of that name (the same hash, so the same text) is kept. A symlink in its place
    is refused.
    """
    folder.mkdir(parents=True, exist_ok=True, mode=0o700)
    path = folder / name
    if path.is_symlink():
        raise BackendError(f"{path} is a symbolic link: refusing to use it as a kernel "
                           "(remove it, or set ICRGRAPH_CACHE_DIR to another folder)")
    if path.exists():
        return path
    fd, temporary = tempfile.mkstemp(dir=folder, prefix=".", suffix=".py")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as out:
            out.write(text)
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return path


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
                    path = _write(cache_folder(), f"{self.name}.py", self.text)
                except OSError as error:
                    raise BackendError(
                        f"cannot write compiled kernels to {cache_folder()} "
                        f"({error.strerror or error}): set ICRGRAPH_CACHE_DIR to a folder you "
                        "can write, or ICRGRAPH_BACKEND=numpy to use the numpy path") from None
                spec = importlib.util.spec_from_file_location(self.name, path)
                assert spec is not None and spec.loader is not None
                module = importlib.util.module_from_spec(spec)
                sys.modules[self.name] = module
                spec.loader.exec_module(module)
            self._module = module
        return self._module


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
