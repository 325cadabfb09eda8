"""The compiled backend: one module of numba kernels, compiled once per machine.

Every kernel is in :mod:`icrgraph.backend._kernels`, ordinary source; none is generated per
robot. A robot's centres are its traced program (:class:`~icrgraph.icr.Program`: op codes
over registers) given to :data:`CENTRES` as data, which runs it over blocks of configurations
and computes the registry's measures in the same pass; the determinant, the velocity check and
the direct Jacobian read a chain's pairs from tables (:func:`pair_tables`), Newton's method a
position model's equations (:meth:`~icrgraph.kinematics.PositionModel.newton_tables`). So a new
robot, or an edit of a file, compiles nothing.

The kernels release the GIL: a large batch is cut into one range of configurations a thread
(Python threads, so nothing of numba's threading layers: sweeps fork process pools safely), a
small one runs in the calling thread.

The module is written to a cache folder (``ICRGRAPH_CACHE_DIR``, else
``$XDG_CACHE_HOME/icrgraph/kernels`` or ``~/.cache/icrgraph/kernels``), named by the hash of
its source, and its functions are compiled with ``cache=True``: the first use on a machine
compiles each (``icrgraph cache --warm`` compiles them all at once), every later process loads
the machine code. The numpy path is the reference, and the fallback where numba is absent, the
cache folder cannot be written, or the backend is ``numpy`` (:data:`config`, or
``ICRGRAPH_BACKEND=numpy``, read at each call).

With ``backend="auto"`` a batch of at least :data:`LOAD_AT` configurations takes the compiled
path, and so does any batch once its kernel is loaded in the process or prepared for a long
computation (:func:`prepare`); a small batch never imports numba, so one configuration never
waits for a compiler.
"""

from __future__ import annotations

import hashlib
import importlib.util
import inspect
import os
import sys
import tempfile
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from icrgraph.errors import BackendError

__all__ = ["ALL", "BACKENDS", "CENTRES", "CHECK", "DETERMINANT", "DIRECT", "KERNELS", "LAMBDA",
           "LOAD_AT", "NEWTON", "POINTS", "Config", "Kernel", "MeasureKernel", "Module",
           "available", "batch_axes", "cache_files", "cache_folder", "choose", "clear_cache",
           "config", "determinant_kernel", "locked_determinant", "one_blas_thread",
           "pair_tables",
           "prepare", "program_arguments", "run_program"]

Array = npt.NDArray[np.float64]

#: The backends a caller may ask for.
BACKENDS = ("auto", "numba", "numpy")
#: Batches smaller than this run in the calling thread (a parallel launch costs more).
SERIAL_BELOW = 4096
#: Below this many configurations a kernel not yet loaded in this process is not loaded
#: (importing numba costs more than the numpy path on a small batch).
LOAD_AT = 2_000


@cache
def _installed() -> bool:
    return importlib.util.find_spec("numba") is not None


def available() -> bool:
    """Return whether numba can be imported and the backend is not ``numpy``.

    Read at each call (:data:`config`, ``ICRGRAPH_BACKEND``).

    Returns
    -------
    bool
        Whether the compiled path can run.

    Examples
    --------
    >>> isinstance(available(), bool)
    True
    """
    return config.backend != "numpy" and _installed()


@cache
def _controller() -> Any:
    from threadpoolctl import ThreadpoolController

    return ThreadpoolController()


@contextmanager
def one_blas_thread() -> Iterator[None]:
    """Run the block with one BLAS thread (threadpoolctl), then as before.

    For the few large dense solves (a plan's null spaces, a position model's build): with the
    default threads each solve of a few hundred unknowns spends more on waking and joining
    threads than on the arithmetic. Not around Newton's steps: they are many small solves,
    which OpenBLAS runs in the calling thread anyway, and the limit's own cost (some
    microseconds) would be paid at every step.

    Yields
    ------
    None
        Inside the block, BLAS runs in the calling thread.

    Examples
    --------
    >>> import numpy as np
    >>> with one_blas_thread():
    ...     float(np.linalg.det(np.eye(3)))
    1.0
    """
    try:
        limit = _controller().limit(limits=1, user_api="blas")
    except ImportError:   # threadpoolctl is a dependency; without it, as it is
        yield
        return
    with limit:
        yield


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


# -- the one module of kernels --------------------------------------------------------------------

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
    helpers = list(dict.fromkeys([*SCALAR_HELPERS, *(m.scalar for m in measures)]))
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


def threads() -> int:
    """Return how many threads a large batch is split over.

    ``ICRGRAPH_THREADS`` if set, else the processors this process may run on.

    Returns
    -------
    int
        At least 1.

    Examples
    --------
    >>> threads() >= 1
    True
    """
    given = os.environ.get("ICRGRAPH_THREADS", "").strip()
    if given.isdigit() and int(given) > 0:
        return int(given)
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:   # not on Linux
        return max(1, os.cpu_count() or 1)


_POOLS: dict[int, Any] = {}   # thread pools by size, made on first use


def _pool(size: int) -> Any:
    from concurrent.futures import ThreadPoolExecutor

    if size not in _POOLS:
        _POOLS[size] = ThreadPoolExecutor(max_workers=size, thread_name_prefix="icrgraph")
    return _POOLS[size]


if hasattr(os, "register_at_fork"):   # a forked child (a sweep's worker) has none of the threads
    os.register_at_fork(after_in_child=_POOLS.clear)


class Kernel:
    """One compiled function of a :class:`Module`, run over a batch in threads.

    The kernels release the GIL: a large batch is cut into one range of configurations a thread
    (:func:`threads`), a small one runs in the calling thread. The function compiles (or loads
    its machine code from the cache) on its first call.

    Parameters
    ----------
    function : str
        The function's name in the module. Its last two arguments are the range of
        configurations it does, ``start`` and ``stop``, unless it is not ``batched``.
    module : Module, optional
        The module (default :data:`KERNELS`).
    batched : bool
        Whether it runs over a batch (else it is called as it is, once).

    Attributes
    ----------
    function : str
        The function's name.
    module : Module
        Its module.
    prepared : bool
        Whether a long computation asked for it (:func:`prepare`): every batch takes it.

    Examples
    --------
    >>> NEWTON.function
    'newton'
    """

    def __init__(self, function: str, module: Module | None = None, *,
                 batched: bool = True) -> None:
        self.function = function
        self.module = KERNELS if module is None else module
        self.batched = batched
        self.prepared = False
        #: How many times it has run in this process (so a check can tell which path ran).
        self.calls = 0
        self._function: Any = None   # the dispatcher, once its machine code is here

    @property
    def loaded(self) -> bool:
        """Whether its machine code is in this process (compiled or loaded from the cache)."""
        if self._function is None and self.module.imported:
            function = getattr(self.module.load(), self.function)
            if function.signatures:   # (numba's list, dear to build: asked once)
                self._function = function
        return self._function is not None

    def cached(self) -> bool:
        """Whether compiled code of this kernel is on disk (no compiler needed to load it).

        Returns
        -------
        bool
            Whether its compiled code is on disk.

        Examples
        --------
        >>> isinstance(NEWTON.cached(), bool)
        True
        """
        folder = cache_folder() / "__pycache__"
        return any(folder.glob(f"{self.module.name}.{self.function}-*.nbi"))

    def launch(self, size: int, args: tuple) -> None:
        """Run the compiled function on configurations ``0 .. size - 1`` with ``args``.

        Below :data:`SERIAL_BELOW` configurations, or with one thread, in the calling thread;
        else in ranges of whole blocks (1024 configurations), one a thread. An input array that
        is read-only or not C-contiguous is copied first, so that each kernel has one compiled
        form; the outputs, written in place, are the caller's own contiguous arrays.

        Parameters
        ----------
        size : int
            The batch size.
        args : tuple
            The arguments, less the range.

        Examples
        --------
        >>> callable(NEWTON.launch)
        True
        """
        function = self.load()
        self.calls += 1
        # one compiled form a kernel: a read-only or strided input (a broadcast, a view) copied
        args = tuple(np.array(a, order="C") if isinstance(a, np.ndarray) and not (
            a.flags.writeable and a.flags.c_contiguous) else a for a in args)
        count = 1 if size < SERIAL_BELOW else threads()
        if count == 1:
            function(*args, 0, size)
            return
        if not self.loaded:   # compiled once, in this thread, before the threads start
            function(*args, 0, 0)
        step = -(-size // count)
        step = -(-step // 1024) * 1024
        ranges = [(start, min(size, start + step)) for start in range(0, size, step)]
        for done in [_pool(count).submit(function, *args, *r) for r in ranges]:
            done.result()

    def call(self, *args: Any) -> Any:
        """Call a kernel that is not batched (:data:`LAMBDA`) once, with ``args``.

        Parameters
        ----------
        *args
            Its arguments.

        Returns
        -------
        object
            What it returns.

        Examples
        --------
        >>> callable(LAMBDA.call)
        True
        """
        self.calls += 1
        return self.load()(*args)

    def load(self) -> Any:
        """Return the compiled function (it compiles on its first call).

        Returns
        -------
        callable
            The function.

        Examples
        --------
        >>> callable(NEWTON.load)
        True
        """
        if self._function is not None:
            return self._function
        return getattr(self.module.load(), self.function)


#: Newton's iterations on position models (see
#: :meth:`~icrgraph.kinematics.PositionModel.newton_tables`).
NEWTON = Kernel("newton")
#: The joints of a batch of position-model states (see
#: :meth:`~icrgraph.kinematics.PositionModel.points`).
POINTS = Kernel("points")
#: The sub-mechanisms' velocity check of a configuration (see :func:`pair_tables`).
CHECK = Kernel("check")
#: The direct Jacobian (see :func:`~icrgraph.kinematics.velocity_jacobian`).
DIRECT = Kernel("direct")
#: The determinant of a chain's square velocity-constraint matrices.
DETERMINANT = Kernel("determinant")
#: A traced program's centres, error estimates and measures (see :class:`MeasureKernel`).
CENTRES = Kernel("centres")
#: The λ step of one configuration, whole: Newton's method on the position model, the joints
#: placed and the centres' program (:func:`program_arguments`) run on each iterate of a secant
#: method, in one call.
LAMBDA = Kernel("lambda_step", batched=False)
#: Every kernel, in the order ``icrgraph cache --warm`` compiles them.
ALL = (CENTRES, NEWTON, POINTS, CHECK, DIRECT, DETERMINANT, LAMBDA)


def batch_axes(axes: npt.ArrayLike) -> tuple[Array, int]:
    """Slide directions for a kernel, and the step of their batch index.

    One set broadcast to the batch is passed once (step 0), not copied for every configuration.

    Parameters
    ----------
    axes : array_like
        Slide directions, one configuration (joints, 2) or a batch (N, joints, 2).

    Returns
    -------
    tuple of (ndarray, int)
        The directions, contiguous, and the batch stride (0 for one set shared by every
        configuration).

    Examples
    --------
    >>> import icrgraph, numpy as np
    >>> axes = np.broadcast_to(icrgraph.load("slider-crank").axes, (5, 4, 2))
    >>> batch_axes(axes)[1]                   # one set, shared: not copied
    0
    """
    axes = np.asarray(axes, dtype=np.float64)
    if axes.ndim == 3 and axes.strides[0] == 0:
        return np.ascontiguousarray(axes[:1]), 0
    return np.ascontiguousarray(axes), 1


def run_program(kernel: Any, points: Array, axes: Array | None, *, estimates: bool = False,
                measures: bool = False) -> tuple[Array, ...]:
    """Run the traced program of ``kernel`` (a CentreKernel) on ``points``, compiled.

    Parameters
    ----------
    kernel : CentreKernel
        The traced program, with its frame.
    points : ndarray, shape (N, joints, 2)
        Joint positions.
    axes : ndarray, optional
        Slide directions, one set (broadcast) or one per configuration.
    estimates : bool
        Whether to return each centre's error estimate ``(N, G)`` too.
    measures : bool
        Whether to return the registry's measures ``(M, N)`` too (NaN where redone).

    Returns
    -------
    tuple of ndarray
        The centres ``(N, G, 3)`` (unit homogeneous, in the frame), the redo mask ``(N,)``,
        then the estimates and the measures where asked.

    Examples
    --------
    >>> import icrgraph
    >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    >>> found, redo = run_program(robot.kernel, robot.mechanism.points[None], None)
    >>> found.shape, redo.tolist()
    ((1, 3, 3), [False])
    """
    from icrgraph.measures import REGISTRY

    points = np.ascontiguousarray(points, dtype=np.float64)
    n, p = len(points), kernel.program
    slides = bool(kernel.slides and axes is not None)
    if slides:
        turned, step = batch_axes(axes)
    else:
        turned, step = np.zeros((1, kernel.joints, 2)), 0
    groups = len(p.results)
    out = np.empty((n, groups, 3))
    redo = np.empty(n, dtype=np.bool_)
    errors = np.empty((n, groups) if estimates else (0, groups))
    values = np.empty((n, len(REGISTRY)) if measures else (0, len(REGISTRY)))
    cx, cy = (float(c) for c in kernel.centre)
    head = (step, slides, cx, cy, kernel.scale, *program_arguments(kernel), p.block)
    tail = (estimates, values, measures, kernel.scale)
    CENTRES.launch(n, (points, turned, *head, out, redo, errors, *tail))
    found: tuple[Array, ...] = (out, redo)
    if estimates:
        found += (errors,)
    if measures:
        found += (values.T,)
    return found


class MeasureKernel:
    """A robot's centres and measures, compiled in one pass.

    The robot's traced program runs as data in :data:`CENTRES`, shared by every robot and
    compiled once per machine; the measures are computed in the same pass.

    Parameters
    ----------
    kernel : CentreKernel
        The traced program of the centres.
    measures : sequence of Measure
        The registry entries computed with them (the whole registry, in its order).

    Attributes
    ----------
    kernel : CentreKernel
        The traced program.
    measures : tuple of Measure
        The measures, in the order of the rows of the values.

    Notes
    -----
    ``kernel(points, axes)`` returns the centres ``(N, G, 3)`` (unit homogeneous, in the
    robot's frame), the measures ``(M, N)`` (NaN where redone) and the redo mask ``(N,)``,
    exactly as the numpy path of :class:`~icrgraph.icr.CentreKernel` followed by the
    registry's vectorised functions on the rows it keeps.

    Examples
    --------
    >>> import icrgraph
    >>> type(icrgraph.Robot.of(icrgraph.load("baron2018-rpr")).compiled).__name__
    'MeasureKernel'
    """

    def __init__(self, kernel: Any, measures: Sequence[Any]) -> None:
        from icrgraph.measures import REGISTRY

        if [m.name for m in measures] != list(REGISTRY):
            raise ValueError("the compiled measures are the registry's, in its order")
        self.kernel = kernel
        self.measures = tuple(measures)

    @property
    def loaded(self) -> bool:
        """Whether the compiled code is loaded in this process."""
        return CENTRES.loaded

    @property
    def prepared(self) -> bool:
        """Whether a long computation asked for it (:func:`prepare`): :data:`CENTRES`'s."""
        return CENTRES.prepared

    @prepared.setter
    def prepared(self, value: bool) -> None:
        CENTRES.prepared = value

    def cached(self) -> bool:
        """Whether compiled code of this kernel is on disk (no compiler needed to load it).

        Returns
        -------
        bool
            Whether its compiled code is on disk.

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> isinstance(robot.compiled.cached(), bool)
        True
        """
        return CENTRES.loaded or CENTRES.cached()

    def load(self) -> None:
        """Load (or compile) the kernel now.

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> callable(robot.compiled.load)
        True
        """
        run_program(self.kernel, np.zeros((0, self.kernel.joints, 2)), None, measures=True)

    def __call__(self, points: Array, axes: Array | None = None
                 ) -> tuple[Array, Array, npt.NDArray[np.bool_]]:
        """Compute centres, measures and the redo mask of joint positions ``(N, joints, 2)``.

        Centres ``(N, G, 3)``, measures ``(M, N)`` (one row per measure, in the order of
        :attr:`measures`; NaN where redone) and the redo mask ``(N,)``, with slide directions
        ``axes`` (one set for all, broadcast, or one per configuration). The inputs are never
        written.
        """
        centres, redo, values = run_program(self.kernel, points, axes, measures=True)
        return centres, values, redo

    def centres(self, points: Array, axes: Array | None = None
                ) -> tuple[Array, npt.NDArray[np.bool_]]:
        """Compute the centres and the redo mask alone (see :meth:`__call__`).

        Parameters
        ----------
        points : ndarray, shape (N, joints, 2)
            Joint positions.
        axes : ndarray, optional
            Slide directions.

        Returns
        -------
        tuple of ndarray
            The centres ``(N, G, 3)`` and which rows it could not vouch for.

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> robot.compiled.centres(robot.mechanism.points[None])[0].shape
        (1, 3, 3)
        """
        centres, redo = run_program(self.kernel, points, axes)
        return centres, redo


def prepare(kernels: Sequence[Any], work: int) -> None:
    """Load the kernels a long computation of about ``work`` configurations will use.

    The ``kernels`` (:class:`Kernel` or :class:`MeasureKernel`), where the work is at least
    :data:`LOAD_AT` configurations or they are cached, so that its small batches (one sample of a
    plan, one row of a map) take the compiled path too. Nothing where numba is absent or
    ``ICRGRAPH_BACKEND=numpy``.

    Parameters
    ----------
    kernels : sequence of Kernel or None
        The kernels a long computation will call.
    work : int
        How many configurations it will evaluate.

    Examples
    --------
    >>> prepare([], 10)                    # nothing to load
    """
    if not available() or not _writable():
        return
    for kernel in kernels:
        if kernel is not None and (work >= LOAD_AT or kernel.loaded or kernel.cached()):
            kernel.prepared = True


def choose(backend: str, size: int, kernel: Kernel | None = None) -> str:
    """Choose the backend that runs a batch of ``size``: ``"numba"`` or ``"numpy"``.

    Read at each call: ``"auto"`` takes :attr:`Config.backend` (``ICRGRAPH_BACKEND``, if set).

    Parameters
    ----------
    backend : {"auto", "numba", "numpy"}
        What was asked.
    size : int
        The batch size.
    kernel : Kernel, optional
        The kernel (auto takes numba where it is loaded, or the batch is at least
        :data:`LOAD_AT` configurations: the shared kernels compile once per machine).

    Returns
    -------
    str
        "numba" or "numpy".

    Raises
    ------
    BackendError
        If ``backend`` is not one of :data:`BACKENDS`, or is ``"numba"`` where numba
        cannot be imported.

    Examples
    --------
    >>> choose("numpy", 10_000)
    'numpy'
    """
    if backend not in BACKENDS:
        raise BackendError(f"unknown backend {backend!r}; the backends are "
                           f"{', '.join(BACKENDS)}")
    if backend == "auto":
        backend = config.backend
    if backend == "numpy":
        return "numpy"
    if backend == "numba":
        if not available():
            raise BackendError("the numba backend was asked for, but numba cannot be "
                               "imported (pip install numba), or ICRGRAPH_BACKEND=numpy "
                               "is set")
        return "numba"
    if not available() or kernel is None:
        return "numpy"
    if kernel.loaded or kernel.prepared:
        return "numba"
    # (in this order: a small batch of a kernel not loaded touches no file)
    if size < LOAD_AT or not _writable():
        return "numpy"
    return "numba"


def pair_tables(chains: Sequence[Any]) -> tuple[Array, ...]:
    """Write the pairs of ``chains`` as the tables of :data:`CHECK` and :data:`DIRECT`.

    Kind (0 R, 1 P, 2 slot), bodies, pin, slide ends, axis joint, and each chain's first pair, its
    constraint rows and its bodies; None where a pair is of another kind.

    Parameters
    ----------
    chains : sequence of Chain
        The chains.

    Returns
    -------
    tuple of ndarray or None
        The tables, None where a pair has no compiled form.

    Examples
    --------
    >>> import icrgraph
    >>> from icrgraph.structure import kinematic_chain
    >>> tables = pair_tables([kinematic_chain(icrgraph.load("fourbar"), actuators="free")])
    >>> tables[0].tolist()               # four pins: kind 0
    [0, 0, 0, 0]
    """
    kinds, bodies, point, ends, joint, first, rows, count = [], [], [], [], [], [0], [], []
    for chain in chains:
        for p in chain.pairs:
            if p.joint_kind.compiled is None:
                return None   # type: ignore[return-value]
            kinds.append(p.joint_kind.compiled)
            bodies.append(p.bodies)
            point.append(-1 if p.point is None else p.point)
            ends.append((-1, -1) if p.axis_pins is None else p.axis_pins)
            joint.append(-1 if p.axis_joint is None else p.axis_joint)
        first.append(len(kinds))
        rows.append(chain.row_starts[-1])
        count.append(len(chain.bodies))
    as_int = lambda values, shape=(-1,): np.array(values, dtype=np.int64).reshape(shape)  # noqa: E731
    return (as_int(kinds), as_int(bodies, (-1, 2)), as_int(point), as_int(ends, (-1, 2)),
            as_int(joint), as_int(first), as_int(rows), as_int(count))


def determinant_kernel(chain: Any) -> Kernel | None:
    """Return the compiled determinant of ``chain``'s constraint matrices, where it has one.

    See :func:`locked_determinant`: :data:`DETERMINANT` where the matrix is square and of R and P
    rows, else None.

    Parameters
    ----------
    chain : Chain
        A chain of R and P pairs.

    Returns
    -------
    Kernel or None
        The compiled determinant, None where the matrix is not square or has other kinds.

    Examples
    --------
    >>> import icrgraph
    >>> from icrgraph.structure import kinematic_chain
    >>> determinant_kernel(kinematic_chain(icrgraph.load("3rpr"), actuators="locked")) is None
    False
    """
    size = 3 * (len(chain.bodies) - 1)
    if any(p.joint_kind.compiled not in (0, 1) for p in chain.pairs):
        return None   # the kernel writes R and P rows only
    if chain.row_starts[-1] != size or not size:
        return None
    return DETERMINANT


def locked_determinant(chain: Any, points: Array, axes: Array, centre: Array,
                       scale: float) -> Array:
    """Compute det of ``chain``'s square velocity-constraint matrix, compiled.

    At configurations ``(N, joints, 2)`` in the frame of ``centre`` and ``scale``: the values of
    ``np.linalg.det(chain.constraint_matrix(local, axes))`` to rounding.

    Parameters
    ----------
    chain : Chain
        The locked chain.
    points, axes : ndarray, shape (N, joints, 2)
        Joint positions and slide directions.
    centre : ndarray, shape (2,)
        The frame's centre.
    scale : float
        The frame's scale.

    Returns
    -------
    ndarray, shape (N,)
        The determinants.

    Raises
    ------
    ValueError
        If the matrix is not square.

    Examples
    --------
    >>> import icrgraph, numpy as np
    >>> from icrgraph.structure import kinematic_chain
    >>> m = icrgraph.load("3rpr")
    >>> chain = kinematic_chain(m, actuators="locked")
    >>> value = locked_determinant(chain, m.points[None], m.axes[None], m.points.mean(0), m.size)
    >>> value.shape, bool(value[0] != 0)
    ((1,), True)
    """
    kernel = determinant_kernel(chain)
    if kernel is None:
        raise ValueError("the constraint matrix is not square: it has no determinant")
    points = np.ascontiguousarray(points, dtype=np.float64)
    axes, step = batch_axes(axes)
    out = np.empty(len(points))
    if len(points):
        rest = (*pair_tables([chain])[:5], 3 * (len(chain.bodies) - 1))
        cx, cy, scale = float(centre[0]), float(centre[1]), float(scale)
        kernel.launch(len(points), (points, axes, step, cx, cy, scale, *rest, out))
    return out


def program_arguments(kernel: Any) -> tuple[Any, ...]:
    """Return the arguments by which the kernels read the traced program of ``kernel``.

    Parameters
    ----------
    kernel : CentreKernel
        The traced program.

    Returns
    -------
    tuple
        Op codes, registers, constants, results, their checks, the error estimates and the
        bound, as :data:`CENTRES` and :data:`LAMBDA` both take them.

    Examples
    --------
    >>> import icrgraph
    >>> len(program_arguments(icrgraph.Robot.of(icrgraph.load("3rpr")).kernel))
    11
    """
    p = kernel.program
    return (p.code, p.dst, p.lhs, p.rhs, p.const_reg, p.const_val, p.registers, p.results,
            p.checked, p.errors, float(kernel.bound))


class Config:
    """Where batches run: read at each call, never frozen at import.

    ``backend`` is ``"auto"`` (numba where it is installed and the cache folder can be written,
    for batches of at least :data:`LOAD_AT` configurations or where a kernel is loaded),
    ``"numba"`` or ``"numpy"``. Unless set here, it is ``ICRGRAPH_BACKEND`` as it is at the call,
    else ``"auto"``. A ``backend=`` keyword of an entry point other than ``"auto"`` overrides it.

    Attributes
    ----------
    backend : str
        The backend ``"auto"`` stands for.

    Examples
    --------
    >>> config.backend in BACKENDS
    True
    >>> config.backend = "numpy"; choose("auto", 10**7)
    'numpy'
    >>> config.backend = None            # back to ICRGRAPH_BACKEND, else auto
    """

    def __init__(self) -> None:
        self._backend: str | None = None

    @property
    def backend(self) -> str:
        """The backend ``"auto"`` stands for."""
        if self._backend is not None:
            return self._backend
        given = os.environ.get("ICRGRAPH_BACKEND", "").strip().lower()
        return given if given in BACKENDS else "auto"

    @backend.setter
    def backend(self, value: str | None) -> None:
        if value is not None and value not in BACKENDS:
            raise BackendError(f"unknown backend {value!r}; the backends are "
                               f"{', '.join(BACKENDS)}")
        self._backend = value


#: The backend configuration, read at each call.
config = Config()
