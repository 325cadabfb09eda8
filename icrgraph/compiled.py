"""The compiled backend: numba kernels generated from the traced plans.

A :class:`~icrgraph.kernel.CentreKernel` is a straight-line program (multiplications,
subtractions, square roots) that computes a robot's distinct platform centres with their
error estimates. Here that program is written out as a numba function of its own, run on
blocks of configurations laid out one coordinate to a row (so that the compiler runs it on
several configurations at once in vector registers); it gives the centres and the mask of
configurations the general path must redo. The measures come from one module shared by every
robot: the scalar form of every measure in the registry
(:attr:`~icrgraph.measures.Measure.scalar`), inlined into one loop. The determinant of a
chain's constraint matrices and Newton's method on a position model are compiled the same
way, from tables.

Every kernel is parallel over the batch (``prange``, on numba's fork-safe threading layer:
sweeps fork process pools) and has a serial twin for batches too small to pay for starting
the threads.

The generated modules are written once to a cache folder (``ICRGRAPH_CACHE_DIR``, else
``$XDG_CACHE_HOME/icrgraph/kernels`` or ``~/.cache/icrgraph/kernels``), named by the hash of
their source, and compiled with ``cache=True``: a second process loads the machine code
instead of compiling it. The numpy path is the reference, and the fallback where numba is
absent, the cache folder cannot be written, or ``ICRGRAPH_BACKEND=numpy`` is set.

With ``backend="auto"`` a batch takes the compiled path when its kernel is already loaded or
cached on disk, and compiles one (seconds, once per robot and machine) only for a batch of at
least :data:`COMPILE_AT` configurations, where it pays for itself; a small batch never
imports numba, so one configuration never waits for a compiler.
"""

from __future__ import annotations

import hashlib
import importlib.util
import inspect
import math
import os
import sys
import tempfile
import threading
from collections.abc import Sequence
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from .errors import BackendError

__all__ = ["BACKENDS", "CHECK", "COMPILE_AT", "DIRECT", "NEWTON", "POINTS", "Kernel",
           "MeasureKernel",
           "available", "batch_axes", "cache_files", "cache_folder", "choose", "clear_cache",
           "determinant_kernel",
           "locked_determinant", "pair_tables", "prepare"]

Array = npt.NDArray[np.float64]

#: The backends a caller may ask for.
BACKENDS = ("auto", "numba", "numpy")
#: A batch at least this large compiles a kernel that is not yet cached (about 2 s of work
#: the numpy path would spend on it anyway).
COMPILE_AT = 200_000
#: Batches smaller than this run in the calling thread (a parallel launch costs more).
SERIAL_BELOW = 4096
#: Configurations a task of the parallel loop takes at a time.
BLOCK = 256
#: Below this many configurations a kernel not yet loaded in this process is not loaded
#: (loading numba costs more than the numpy path on a small batch).
LOAD_AT = 2_000


@cache
def available() -> bool:
    """Whether numba can be imported (and ``ICRGRAPH_BACKEND`` does not say ``numpy``)."""
    if os.environ.get("ICRGRAPH_BACKEND", "").strip().lower() == "numpy":
        return False
    return importlib.util.find_spec("numba") is not None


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


def _literal(value: float) -> str:
    if math.isnan(value):
        return "math.nan"
    if math.isinf(value):
        return "math.inf" if value > 0 else "-math.inf"
    return repr(float(value))


def _program(kernel: Any, lanes: int, estimates: bool = False) -> list[str]:
    """Write the straight-line program of ``kernel`` as a numba function ``program(buf)``.

    Its lines run over ``lanes`` configurations: in ``buf``, row r (of ``lanes``) holds input r (x
    of every joint, then y, then the slide directions' x and y), then the centres (three rows a
    group), then the redo flag (1 where an error estimate passes the bound or a centre is not a
    number).
    """
    from .icr import BOUND
    from .kernel import Const

    def value(x: object) -> str:
        return _literal(x.value) if isinstance(x, Const) else f"r{x}"

    joints = kernel.joints
    inputs = 4 * joints if kernel.slides else 2 * joints
    pad = " " * 8
    program = ["@njit(cache=True, error_model='numpy')", "def program(buf):",
               f"    for lane in range({lanes}):"]
    for r in range(inputs):
        program.append(f"{pad}r{r} = buf[{r * lanes} + lane]")
    symbol = {"mul": "*", "sub": "-", "add": "+", "div": "/"}
    for op, dst, a, b in kernel.ops:
        if op == "neg":
            program.append(f"{pad}r{dst} = -{value(a)}")
        elif op == "sqrt":
            program.append(f"{pad}r{dst} = np.sqrt({value(a)})")
        else:
            program.append(f"{pad}r{dst} = {value(a)} {symbol[op]} {value(b)}")
    tests = []
    for estimate in kernel.errors:   # above the bound, or not a number: the general path
        if not isinstance(estimate, Const):
            tests.append(f"({value(estimate)} > {_literal(BOUND)})")
            tests.append(f"({value(estimate)} != {value(estimate)})")
    for g, result in enumerate(kernel.results):
        for k, c in enumerate(result):
            program.append(f"{pad}buf[{(inputs + 3 * g + k) * lanes} + lane] = {value(c)}")
            if not isinstance(c, Const):   # not finite: x - x is not 0
                tests.append(f"({value(c)} - {value(c)} != 0.0)")
    flag = (inputs + 3 * len(kernel.results)) * lanes
    program.append(f"{pad}buf[{flag} + lane] = 1.0 if (" + (" | ".join(tests) if tests else "False")
                   + ") else 0.0")
    if estimates:   # each centre's error estimate, after the flag
        for g, estimate in enumerate(kernel.errors):
            program.append(f"{pad}buf[{flag + (1 + g) * lanes} + lane] = {value(estimate)}")
    return program


def _centres_source(kernel: Any, estimates: bool = False) -> str:
    """Write the module that computes ``kernel``'s centres and which configurations to redo.

    With ``estimates``, also each centre's error estimate.
    """
    joints = kernel.joints
    groups = len(kernel.results)
    inputs = 4 * joints if kernel.slides else 2 * joints
    extra = groups if estimates else 0
    # Blocks of configurations, one per task. In a block the straight-line program runs over
    # coordinate rows (inputs first copied to a row per coordinate), branch-free, so that the
    # compiler can run it on several configurations at once in vector registers.
    body = ["    n = points.shape[0]",
            f"    for block in prange((n + {BLOCK - 1}) // {BLOCK}):",
            f"        start = block * {BLOCK}",
            f"        size = min(n, start + {BLOCK}) - start",
            f"        buf = np.ones({(inputs + 3 * groups + 1 + extra) * BLOCK})",
            "        for lane in range(size):",
            "            i = start + lane"]
    pad = " " * 12
    for j in range(joints):
        body.append(f"{pad}buf[{j * BLOCK} + lane] = (points[i, {j}, 0] - cx) / scale")
        body.append(f"{pad}buf[{(joints + j) * BLOCK} + lane] = (points[i, {j}, 1] - cy) / scale")
        if kernel.slides:
            body.append(f"{pad}buf[{(2 * joints + j) * BLOCK} + lane] = axes[i * step, {j}, 0]")
            body.append(f"{pad}buf[{(3 * joints + j) * BLOCK} + lane] = axes[i * step, {j}, 1]")
    # The program is a function of its own: in the parallel loop's body its registers would
    # be live after the loop, which keeps the compiler from vectorising it.
    body.append("        program(buf)")
    flag = (inputs + 3 * groups) * BLOCK
    body += ["        for lane in range(size):",
             f"{pad}i = start + lane"]
    for g in range(groups):
        for k in range(3):
            body.append(f"{pad}centres[i, {g}, {k}] = buf[{(inputs + 3 * g + k) * BLOCK} + lane]")
    body.append(f"{pad}redo[i] = buf[{flag} + lane] != 0.0")
    if estimates:
        for g in range(groups):
            body.append(f"{pad}errors[i, {g}] = buf[{flag + (1 + g) * BLOCK} + lane]")
    outputs = "centres, redo, errors" if estimates else "centres, redo"
    parts = ['"""Generated by icrgraph.compiled: do not edit (it is rewritten from its hash)."""',
             "import math", "import numpy as np", "from numba import njit, prange", "", "",
             *_program(kernel, BLOCK, estimates), "", "",
             "@njit(parallel=True, cache=True, error_model='numpy')",
             f"def run(points, axes, step, cx, cy, scale, {outputs}):", *body]
    return _with_serial_twin("\n".join(parts) + "\n")


def _with_serial_twin(text: str) -> str:
    """Append to module source ``text`` the serial twin of its last function, ``run``.

    ``run`` is parallel; ``run_serial`` is for batches too small to pay for starting the threads.
    """
    run = text[text.index("@njit(parallel=True, "):]
    serial = run.replace("@njit(parallel=True, ", "@njit(").replace(
        "def run(", "def run_serial(").replace("prange(", "range(")
    return f"{text.rstrip()}\n\n\n{serial}"


def _measures_source(measures: Sequence[Any]) -> str:
    """Write the module that computes ``measures`` from centres ``(N, G, 3)``, for any G.

    The registry entries by their scalar forms: one module per registry, shared by every robot.
    """
    from .geometry import AT_INFINITY
    from .measures import SAME_DIRECTION, SCALAR_HELPERS

    helpers = list(dict.fromkeys([*SCALAR_HELPERS, *(m.scalar for m in measures)]))
    header = [
        '"""Generated by icrgraph.compiled: do not edit (it is rewritten from its hash)."""',
        "from __future__ import annotations",
        "import math",
        "import numpy as np",
        "from numba import njit, prange",
        f"AT_INFINITY = {_literal(AT_INFINITY)}",
        f"SAME_DIRECTION = {_literal(SAME_DIRECTION)}",
        "Array = None",
        "",
    ]
    parts = header + [inspect.getsource(f) for f in helpers]
    # inlined where called (numba's own inlining): as calls, the measures cost four times
    # what the centres do
    parts += [f"{f.__name__} = njit(cache=True, error_model='numpy', inline='always')"
              f"({f.__name__})" for f in helpers]
    pad = " " * 12
    body = ["    n, groups = centres.shape[0], centres.shape[1]",
            "    pairs = groups * (groups - 1) // 2",
            f"    for block in prange((n + {BLOCK - 1}) // {BLOCK}):",
            "        euclidean = np.empty(pairs)",
            "        sine = np.empty(pairs)",
            "        work = np.empty((groups, 11))",
            f"        for i in range(block * {BLOCK}, min(n, (block + 1) * {BLOCK})):",
            f"{pad}if redo[i]:",
            f"{pad}    for m in range({len(measures)}):",
            f"{pad}        values[m, i] = math.nan",
            f"{pad}    continue",
            f"{pad}c = centres[i]",
            f"{pad}scalar_gaps(c, euclidean, sine, work)"]
    for m, entry in enumerate(measures):
        body.append(f"{pad}values[{m}, i] = {entry.scalar.__name__}(c, work, euclidean, sine, "
                    "unit)")
    parts += ["", "", "@njit(parallel=True, cache=True, error_model='numpy')",
              "def run(centres, unit, redo, values):", *body]
    return _with_serial_twin("\n".join(parts) + "\n")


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


# The parallel loops' threads: one kernel call at a time from Python threads (the fork-safe
# layer, numba's work queue, refuses concurrent launches), and a layer that survives fork(),
# because sweeps run in process pools (GNU OpenMP aborts a forked child).
_LAUNCH = threading.Lock()


@cache
def _configure() -> None:
    import numba

    if not os.environ.get("NUMBA_THREADING_LAYER"):
        numba.config.THREADING_LAYER = "forksafe"


class Kernel:
    """Compiled code from generated source ``text``.

    Written to :func:`cache_folder` under the hash of the text, imported once per process, its
    ``cache=True`` functions keeping their machine code beside it (so a second process loads instead
    of compiling).

    Examples
    --------
    >>> NEWTON.name.startswith("icrgraph_newton_")
    True
    """

    def __init__(self, text: str, stem: str = "icrgraph_kernel") -> None:
        self.text = text
        self.name = f"{stem}_{hashlib.sha256(text.encode()).hexdigest()[:20]}"
        self._module: Any = None
        self._both = False

    @property
    def loaded(self) -> bool:
        """Whether the compiled code is loaded in this process."""
        return self._module is not None or self.name in sys.modules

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
        return all(any(folder.glob(f"{self.name}.{f}-*.nbi")) for f in ("run", "run_serial"))

    def launch(self, size: int, args: tuple, empty: tuple) -> None:
        """Run the compiled function on a batch of ``size`` with ``args``.

        ``run``, parallel over the batch, or below :data:`SERIAL_BELOW` its serial twin
        ``run_serial``, which starts no threads. The first launch in a process also runs the other
        one on ``empty`` (the same arguments with zero-length batches), so that both are compiled
        (or loaded) at once and a later batch of the other size never waits.

        Parameters
        ----------
        size : int
            The batch size.
        args : tuple
            The arguments of a large batch (compiled, in parallel).
        empty : tuple
            The same with empty arrays, to load the module without work.

        Examples
        --------
        >>> callable(NEWTON.launch)
        True
        """
        chosen = self.load(size)
        if not self._both:
            self.load(0 if size >= SERIAL_BELOW else SERIAL_BELOW)(*empty)
            self._both = True
        if size < SERIAL_BELOW:   # the serial twin starts no threads: nothing to guard
            chosen(*args)
            return
        with _LAUNCH:
            chosen(*args)

    def load(self, size: int = SERIAL_BELOW) -> Any:
        """Return the compiled function for a batch of ``size``, compiling it if not cached.

        See :meth:`launch`.

        Parameters
        ----------
        size : int
            The batch size it will run.

        Returns
        -------
        module
            The compiled module (compiling it on first use).

        Raises
        ------
        BackendError
            If the kernel cannot be written to the cache folder (or a symlink is in its
            place).

        Examples
        --------
        >>> callable(NEWTON.load)
        True
        """
        if self._module is None:
            _configure()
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
        return self._module.run if size >= SERIAL_BELOW else self._module.run_serial


class MeasureKernel:
    """A robot's centres and measures, compiled.

    The centres from its own generated program, the measures from one module shared by every robot
    (compiled once per machine).

    Parameters
    ----------
    kernel : CentreKernel
        The traced program of the centres.
    measures : sequence of Measure
        The registry entries computed with them.

    Notes
    -----
    ``kernel(points, axes)`` returns the centres ``(N, G, 3)`` (unit homogeneous, in the
    robot's frame), the measures ``(M, N)`` (NaN where redone) and the redo mask ``(N,)``,
    exactly as the numpy path of :class:`~icrgraph.kernel.CentreKernel` followed by the
    registry's vectorised functions on the rows it keeps.

    Examples
    --------
    >>> import icrgraph
    >>> type(icrgraph.Robot.of(icrgraph.load("baron2018-rpr")).compiled).__name__
    'MeasureKernel'
    """

    def __init__(self, kernel: Any, measures: Sequence[Any]) -> None:
        self.kernel = kernel
        self.measures = tuple(measures)
        self.parts = (Kernel(_centres_source(kernel)),
                      Kernel(_measures_source(self.measures), "icrgraph_measures"))

    @property
    def loaded(self) -> bool:
        """Whether the compiled code is loaded in this process."""
        return all(part.loaded for part in self.parts)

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
        return all(part.loaded or part.cached() for part in self.parts)

    def load(self) -> None:
        """Load (or compile) both parts now.

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> callable(robot.compiled.load)
        True
        """
        for part in self.parts:
            part.load(0)
            part.load(SERIAL_BELOW)

    def __call__(self, points: Array, axes: Array | None = None
                 ) -> tuple[Array, Array, npt.NDArray[np.bool_]]:
        """Compute centres, measures and the redo mask of joint positions ``(N, joints, 2)``.

        Centres ``(N, G, 3)``, measures ``(M, N)`` (one row per measure, in the order of
        :attr:`measures`; NaN where redone) and the redo mask ``(N,)``, with slide directions
        ``axes`` (one set for all, broadcast, or one per configuration). The inputs are never
        written.
        """
        centres, redo = self.centres(points, axes)
        values = np.empty((len(self.measures), len(centres)))
        if len(centres):
            scale = self.kernel.scale
            self.parts[1].launch(len(centres), (centres, scale, redo, values),
                                 (centres[:0], scale, redo[:0], values[:, :0]))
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
        points = np.ascontiguousarray(points, dtype=np.float64)
        n = len(points)
        if axes is None or not self.kernel.slides:
            axes, step = np.zeros((1, self.kernel.joints, 2)), 0
        else:
            axes, step = batch_axes(axes)
        centres = np.empty((n, self.kernel.groups, 3))
        redo = np.empty(n, dtype=np.bool_)
        if n:
            cx, cy = (float(c) for c in self.kernel.centre)
            scale = self.kernel.scale
            self.parts[0].launch(n, (points, axes, step, cx, cy, scale, centres, redo),
                                 (points[:0], axes, step, cx, cy, scale, centres[:0], redo[:0]))
        return centres, redo


def prepare(kernels: Sequence[Any], work: int) -> None:
    """Load the kernels a long computation of about ``work`` configurations will use.

    The ``kernels`` (:class:`Kernel` or :class:`MeasureKernel`) that are cached, or all of them if
    the work pays for compiling them (``work >= COMPILE_AT``), so that its small batches (one sample
    of a plan, one row of a map) take the compiled path too. Nothing where numba is absent or
    ``ICRGRAPH_BACKEND=numpy``.

    Parameters
    ----------
    kernels : sequence of Kernel or None
        The kernels a long computation will call.
    work : int
        How many configurations it will evaluate.

    Examples
    --------
    >>> prepare([], 10)                    # nothing to compile
    """
    if not available():
        return
    for kernel in kernels:
        if kernel is not None and not kernel.loaded and (work >= COMPILE_AT
                                                         or kernel.cached()):
            kernel.load()


def choose(backend: str, size: int, kernel: Kernel | None = None) -> str:
    """Choose the backend that runs a batch of ``size``: ``"numba"`` or ``"numpy"``.

    Parameters
    ----------
    backend : {"auto", "numba", "numpy"}
        What was asked.
    size : int
        The batch size.
    kernel : Kernel, optional
        The kernel (auto chooses numba only if it is compiled or the batch is large).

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
    if kernel.loaded:
        return "numba"
    # (in this order: a small batch of a kernel not loaded touches no file)
    if size < LOAD_AT or not _writable():
        return "numpy"
    return "numba" if size >= COMPILE_AT or kernel.cached() else "numpy"


# m x = right (a matrix of right-hand sides) by LU with partial pivoting, in place: the
# small square solves of the kernels below (their own copy in each generated module).
_LU = """

@njit(cache=True, error_model='numpy')
def lu_solve(m, right):
    # m x = right by LU with partial pivoting, in place; False where a pivot vanishes.
    size = m.shape[0]
    for c in range(size):
        p = c
        for r in range(c + 1, size):
            if abs(m[r, c]) > abs(m[p, c]):
                p = r
        if p != c:
            for q in range(size):
                m[c, q], m[p, q] = m[p, q], m[c, q]
            for q in range(right.shape[1]):
                right[c, q], right[p, q] = right[p, q], right[c, q]
        pivot = m[c, c]
        if pivot == 0.0 or pivot != pivot:
            return False
        for r in range(c + 1, size):
            f = m[r, c] / pivot
            if f != 0.0:
                for q in range(c + 1, size):
                    m[r, q] -= f * m[c, q]
                for q in range(right.shape[1]):
                    right[r, q] -= f * right[c, q]
    for c in range(size - 1, -1, -1):
        for q in range(right.shape[1]):
            total = right[c, q]
            for r in range(c + 1, size):
                total -= m[c, r] * right[r, q]
            right[c, q] = total / m[c, c]
    return True
"""

# A chain's velocity-constraint rows (chain.Chain.constraint_matrix, in a frame), written
# one configuration at a time into a scratch of the kernel's own, and a small LU solve: the
# pieces the determinant, the velocity check and the direct Jacobian below are made of.
_FILL = """\"\"\"Generated by icrgraph.compiled: do not edit.\"\"\"
import numpy as np
from numba import njit, prange


@njit(cache=True, error_model='numpy')
def fill(m, row, i, points, axes, step, cx, cy, scale, kinds, bodies, point, ends, joint,
         first, last):
    # The velocity-constraint rows of pairs first..last-1 from row ``row``, in the frame of
    # (cx, cy, scale): R (kind 0) two rows, P (1) two, a pin in a slot (2) one. Columns are
    # the twists (omega, vx, vy) of bodies 1.. (the ground, body 0, has none).
    for k in range(first, last):
        kind = kinds[k]
        x = 0.0
        y = 0.0
        nx = 0.0
        ny = 0.0
        if kind == 0:
            x = (points[i, point[k], 0] - cx) / scale
            y = (points[i, point[k], 1] - cy) / scale
        else:
            if ends[k, 0] >= 0:
                s, e = ends[k, 0], ends[k, 1]
                dx = (points[i, e, 0] - cx) / scale - (points[i, s, 0] - cx) / scale
                dy = (points[i, e, 1] - cy) / scale - (points[i, s, 1] - cy) / scale
                x = (points[i, s, 0] - cx) / scale
                y = (points[i, s, 1] - cy) / scale
            else:
                dx, dy = axes[i * step, joint[k], 0], axes[i * step, joint[k], 1]
                at = point[k] if kind == 2 else joint[k]
                x = (points[i, at, 0] - cx) / scale
                y = (points[i, at, 1] - cy) / scale
            norm = np.sqrt(dx * dx + dy * dy)
            if norm > 0:
                dx, dy = dx / norm, dy / norm
            nx, ny = -dy, dx
        for side in range(2):
            body = bodies[k, 1 - side]
            sign = 1.0 if side == 0 else -1.0
            if body == 0:
                continue
            c = 3 * (body - 1)
            if kind == 0:
                m[row, c] = -sign * y
                m[row, c + 1] = sign
                m[row + 1, c] = sign * x
                m[row + 1, c + 2] = sign
            elif kind == 1:
                m[row, c] = sign
                m[row + 1, c] = sign * (nx * -y + ny * x)
                m[row + 1, c + 1] = sign * nx
                m[row + 1, c + 2] = sign * ny
            else:
                m[row, c] = sign * (nx * -y + ny * x)
                m[row, c + 1] = sign * nx
                m[row, c + 2] = sign * ny
        row += 1 if kind == 2 else 2
    return row
""" + _LU


# The determinant of a chain's velocity constraints, one matrix per configuration built and
# factorised in a scratch of its own: the numpy path builds the whole batch of matrices
# first, and that copy is most of its time.
_DETERMINANT = _FILL + """

SIZE = @SIZE@

@njit(parallel=True, cache=True, error_model='numpy')
def run(points, axes, step, cx, cy, scale, kinds, bodies, point, ends, joint, out):
    n = points.shape[0]
    pairs = kinds.shape[0]
    for block in prange((n + 63) // 64):
        m = np.empty((SIZE, SIZE))
        for i in range(block * 64, min(n, block * 64 + 64)):
            m[:, :] = 0.0
            fill(m, 0, i, points, axes, step, cx, cy, scale, kinds, bodies, point, ends,
                 joint, 0, pairs)
            det = 1.0   # LU with partial pivoting, as LAPACK's getrf
            for c in range(SIZE):
                p = c
                for r in range(c + 1, SIZE):
                    if abs(m[r, c]) > abs(m[p, c]):
                        p = r
                if p != c:
                    det = -det
                    for q in range(SIZE):
                        m[c, q], m[p, q] = m[p, q], m[c, q]
                pivot = m[c, c]
                det *= pivot
                if pivot == 0.0 or pivot != pivot:
                    break
                for r in range(c + 1, SIZE):
                    f = m[r, c] / pivot
                    if f != 0.0:
                        for q in range(c + 1, SIZE):
                            m[r, q] -= f * m[c, q]
            out[i] = det
"""
_DETERMINANT = _with_serial_twin(_DETERMINANT)


_DETERMINANTS: dict[int, Kernel] = {}


def determinant_kernel(chain: Any) -> Kernel | None:
    """Return the compiled determinant of ``chain``'s constraint matrices.

    See :func:`locked_determinant`; one kernel per matrix size (a constant to the compiler, which
    unrolls the factorisation's loops); None where the matrix is not square.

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
    >>> from icrgraph.chain import kinematic_chain
    >>> determinant_kernel(kinematic_chain(icrgraph.load("3rpr"), actuators="locked")) is None
    False
    """
    size = 3 * (len(chain.bodies) - 1)
    if any(p.joint_kind.compiled not in (0, 1) for p in chain.pairs):
        return None   # the generated matrix writes R and P rows only
    if chain.row_starts[-1] != size or not size:
        return None
    if size not in _DETERMINANTS:
        _DETERMINANTS[size] = Kernel(_DETERMINANT.replace("@SIZE@", str(size)),
                                     "icrgraph_determinant")
    return _DETERMINANTS[size]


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
    >>> from icrgraph.chain import kinematic_chain
    >>> m = icrgraph.load("3rpr")
    >>> chain = kinematic_chain(m, actuators="locked")
    >>> value = locked_determinant(chain, m.points[None], m.axes[None], m.points.mean(0), m.size)
    >>> value.shape, bool(value[0] != 0)
    ((1,), True)
    """
    kernel = determinant_kernel(chain)
    if kernel is None:
        raise ValueError("the constraint matrix is not square: it has no determinant")
    pairs = chain.pairs
    kinds = np.array([p.joint_kind.compiled for p in pairs], dtype=np.int64)
    bodies = np.array([p.bodies for p in pairs], dtype=np.int64).reshape(-1, 2)
    point = np.array([-1 if p.point is None else p.point for p in pairs], dtype=np.int64)
    ends = np.array([(-1, -1) if p.axis_pins is None else p.axis_pins for p in pairs],
                    dtype=np.int64).reshape(-1, 2)
    joint = np.array([-1 if p.axis_joint is None else p.axis_joint for p in pairs],
                     dtype=np.int64)
    points = np.ascontiguousarray(points, dtype=np.float64)
    axes, step = batch_axes(axes)
    out = np.empty(len(points))
    if len(points):
        rest = (kinds, bodies, point, ends, joint)
        cx, cy, scale = float(centre[0]), float(centre[1]), float(scale)
        kernel.launch(len(points), (points, axes, step, cx, cy, scale, *rest, out),
                      (points[:0], axes, step, cx, cy, scale, *rest, out[:0]))
    return out


# Newton's method on a position model (kinematics.PositionModel), one configuration at a
# time, from tables that encode its constraints and target parameters. A body is -1 (the
# ground), -2 (the platform, whose pose each configuration gives) or the slot of its pose
# (tx, ty, θ) in the unknowns; a joint point is its owner body's point at the joint's
# reference position, or (kind 3) a free point whose two unknowns start at ``slot``.
_NEWTON = """# Generated by icrgraph.compiled: do not edit.
import math
import numpy as np
from numba import njit, prange


@njit(cache=True, error_model='numpy', inline='always')
def pose(z, platform, body):
    if body == -1:
        return 0.0, 0.0, 0.0
    if body == -2:
        return platform[0], platform[1], platform[2]
    return z[body], z[body + 1], z[body + 2]


@njit(cache=True, error_model='numpy', inline='always')
def body_point(z, platform, body, px, py, jac, row):
    # the point (px, py) of body, and its derivatives into jac[row:row + 2]
    tx, ty, th = pose(z, platform, body)
    c, s = math.cos(th), math.sin(th)
    rx, ry = c * px - s * py, s * px + c * py
    if body >= 0:
        jac[row, body] += 1.0
        jac[row + 1, body + 1] += 1.0
        jac[row, body + 2] += -ry
        jac[row + 1, body + 2] += rx
    return rx + tx, ry + ty


@njit(cache=True, error_model='numpy', inline='always')
def joint_point(z, platform, kind, slot, ref, j, jac, row):
    if kind[j] == 3:
        s = slot[j]
        jac[row, s] += 1.0
        jac[row + 1, s + 1] += 1.0
        return ref[j, 0] + z[s], ref[j, 1] + z[s + 1]
    return body_point(z, platform, slot[j], ref[j, 0], ref[j, 1], jac, row)


@njit(cache=True, error_model='numpy')
def residual(z, platform, kind, slot, ref, rows, data, targets, r, jac, scratch):
    # rows (type, a, b, c) and data (6 numbers) per equation; see the encoder in Python
    jac[:, :] = 0.0
    n = z.shape[0]
    m = 0
    for q in range(rows.shape[0]):
        t, a, b, c = rows[q, 0], rows[q, 1], rows[q, 2], rows[q, 3]
        scratch[:, :] = 0.0
        if t == 0:   # pin: point of body b minus point of body a, at joint c
            xa, ya = body_point(z, platform, a, ref[c, 0], ref[c, 1], scratch, 0)
            xb, yb = body_point(z, platform, b, ref[c, 0], ref[c, 1], scratch, 2)
            r[m], r[m + 1] = xb - xa, yb - ya
            for k in range(n):
                jac[m, k] = scratch[2, k] - scratch[0, k]
                jac[m + 1, k] = scratch[3, k] - scratch[1, k]
            m += 2
        elif t == 1:   # slide of joint c: guide a, slider b, normal data[0:2]
            _, _, thg = pose(z, platform, a)
            _, _, ths = pose(z, platform, b)
            if b >= 0:
                jac[m, b + 2] += 1.0
            if a >= 0:
                jac[m, a + 2] -= 1.0
            xs, ys = body_point(z, platform, b, ref[c, 0], ref[c, 1], scratch, 0)
            xg, yg = body_point(z, platform, a, ref[c, 0], ref[c, 1], scratch, 2)
            cg, sg = math.cos(thg), math.sin(thg)
            nx = cg * data[q, 0] - sg * data[q, 1]
            ny = sg * data[q, 0] + cg * data[q, 1]
            wx, wy = xs - xg, ys - yg
            for k in range(n):
                jac[m + 1, k] = nx * (scratch[0, k] - scratch[2, k]) + ny * (
                    scratch[1, k] - scratch[3, k])
            if a >= 0:
                jac[m + 1, a + 2] += wx * -ny + wy * nx
            r[m], r[m + 1] = ths - thg, wx * nx + wy * ny
            m += 2
        elif t == 2:   # length between joints a and b, less target c
            xa, ya = joint_point(z, platform, kind, slot, ref, a, scratch, 0)
            xb, yb = joint_point(z, platform, kind, slot, ref, b, scratch, 2)
            dx, dy = xb - xa, yb - ya
            length = math.sqrt(dx * dx + dy * dy)
            ux, uy = dx / length, dy / length
            for k in range(n):
                jac[m, k] = ux * (scratch[2, k] - scratch[0, k]) + uy * (
                    scratch[3, k] - scratch[1, k])
            r[m] = length - targets[c]
            m += 1
        elif t == 3:   # joint angle: second side's direction minus the first's, less target c
            value = 0.0
            for side in range(2):
                sign = -1.0 if side == 0 else 1.0
                body = a if side == 0 else b
                if body != -3:   # a rigid body: its angle plus a constant, data[4 + side]
                    _, _, th = pose(z, platform, body)
                    value += sign * (th + data[q, 4 + side])
                    if body >= 0:
                        jac[m, body + 2] += sign
                else:            # a leg: the direction between joints data[2 side : 2 side + 2]
                    j0, j1 = int(data[q, 2 * side]), int(data[q, 2 * side + 1])
                    scratch[:, :] = 0.0
                    x0, y0 = joint_point(z, platform, kind, slot, ref, j0, scratch, 0)
                    x1, y1 = joint_point(z, platform, kind, slot, ref, j1, scratch, 2)
                    dx, dy = x1 - x0, y1 - y0
                    norm2 = dx * dx + dy * dy
                    value += sign * math.atan2(dy, dx)
                    for k in range(n):
                        jac[m, k] += sign * (dx * (scratch[3, k] - scratch[1, k]) - dy * (
                            scratch[2, k] - scratch[0, k])) / norm2
            r[m] = value - targets[c]
            m += 1
        else:   # slide value: guide a, slider b, axis data[0:2], joint data[2], origin data[3:5]
            j = int(data[q, 2])
            xs, ys = body_point(z, platform, b, ref[j, 0], ref[j, 1], scratch, 0)
            xo, yo = body_point(z, platform, a, data[q, 3], data[q, 4], scratch, 2)
            _, _, thg = pose(z, platform, a)
            cg, sg = math.cos(thg), math.sin(thg)
            ux = cg * data[q, 0] - sg * data[q, 1]
            uy = sg * data[q, 0] + cg * data[q, 1]
            wx, wy = xs - xo, ys - yo
            for k in range(n):
                jac[m, k] = ux * (scratch[0, k] - scratch[2, k]) + uy * (
                    scratch[1, k] - scratch[3, k])
            if a >= 0:
                jac[m, a + 2] += wx * -uy + wy * ux
            r[m] = wx * ux + wy * uy - targets[c]
            m += 1
    return m
""" + _LU + """

@njit(cache=True, error_model='numpy')
def newton_one(z, platform, kind, slot, ref, rows, data, targets, wraps, tolerance,
               iterations, r, jac, scratch):
    # 1 converged, 0 failed, -1 singular step (the caller redoes it by the numpy path)
    n = z.shape[0]
    for it in range(iterations + 1):
        m = residual(z, platform, kind, slot, ref, rows, data, targets, r, jac, scratch)
        worst = 0.0
        for k in range(m):
            if wraps[k]:
                r[k] = (r[k] + math.pi) % (2 * math.pi) - math.pi
            a = abs(r[k])
            if not a <= worst:
                worst = a if a == a else math.inf
        if worst < tolerance:
            return 1
        if it == iterations:
            return 1 if worst < 1e3 * tolerance else 0
        for k in range(n):
            r[k] = -r[k]
        if not lu_solve(jac, r.reshape((n, 1))):
            return -1
        finite = True
        for k in range(n):
            z[k] += r[k]
            if not (z[k] - z[k] == 0.0):
                finite = False
        if not finite:
            return 0
    return 0


@njit(parallel=True, cache=True, error_model='numpy')
def run(z, platform, kind, slot, ref, rows, data, targets, wraps, tolerance, iterations,
        status):
    n, count = z.shape[1], z.shape[0]
    for block in prange((count + 63) // 64):
        r = np.empty(n)
        jac = np.empty((n, n))
        scratch = np.empty((4, n))
        for i in range(block * 64, min(count, block * 64 + 64)):
            status[i] = newton_one(z[i], platform[i], kind, slot, ref, rows, data,
                                   targets[i], wraps, tolerance, iterations, r, jac, scratch)
"""
_NEWTON = _with_serial_twin(_NEWTON)

#: Compiled Newton iterations on position models (see
#: :meth:`~icrgraph.kinematics.PositionModel.newton_tables`).
NEWTON = Kernel(_NEWTON, "icrgraph_newton")


# -- velocity analysis of one configuration: the sub-mechanisms' check, the direct Jacobian ----
# (their constraint rows are written by ``fill`` above)

_CHECK = _FILL + """

@njit(parallel=True, cache=True, error_model='numpy')
def run(points, axes, step, cx, cy, scale, kinds, bodies, point, ends, joint, first, rows,
        count, platform, margin, still_below, doubtful):
    # For each configuration: whether some sub-mechanism g (its pairs first[g]..first[g+1]-1,
    # rows[g] constraint rows, count[g] bodies) is not plainly regular: Gaussian elimination
    # with complete pivoting finds its rank one short of its unknowns with every pivot
    # above ``margin`` of the first and nothing left after them, and its null vector (back
    # substitution) moves the platform (body platform[g]) relative to the ground by more
    # than ``still_below`` of the largest relative twist. The bounds are wide of the general
    # path's (a singular value below 1e-9 of the largest, a twist at rounding level): a
    # configuration that is not plainly regular is for the general path to decide.
    n = points.shape[0]
    groups = count.shape[0]
    widest = 3 * (count.max() - 1) if groups else 0
    tallest = max(rows.max(), 1) if groups else 1
    for block in prange((n + 63) // 64):   # one scratch a block: no allocation a configuration
      work = np.empty((tallest, max(widest, 1)))
      order = np.empty(max(widest, 1), dtype=np.int64)
      x = np.empty(max(widest, 1))
      null = np.empty(max(widest, 1))
      for i in range(block * 64, min(n, block * 64 + 64)):
        doubtful[i] = False
        for g in range(groups):
            cols = 3 * (count[g] - 1)
            if cols == 0:
                continue
            r = rows[g]
            m = work[:max(r, 1), :cols]
            m[:, :] = 0.0
            fill(m, 0, i, points, axes, step, cx, cy, scale, kinds, bodies, point, ends,
                 joint, first[g], first[g + 1])
            for c in range(cols):
                order[c] = c
            rank = 0
            first_pivot = 0.0
            bad = False
            for c in range(min(r, cols - 1)):
                best, pr, pc = 0.0, c, c
                for a in range(c, r):
                    for b in range(c, cols):
                        if abs(m[a, b]) > best:
                            best, pr, pc = abs(m[a, b]), a, b
                if c == 0:
                    first_pivot = best
                if not best > margin * first_pivot or best != best:
                    bad = True
                    break
                for b in range(cols):
                    m[c, b], m[pr, b] = m[pr, b], m[c, b]
                for a in range(r):
                    m[a, c], m[a, pc] = m[a, pc], m[a, c]
                order[c], order[pc] = order[pc], order[c]
                for a in range(c + 1, r):
                    f = m[a, c] / m[c, c]
                    if f != 0.0:
                        for b in range(c, cols):
                            m[a, b] -= f * m[c, b]
                rank += 1
            if bad or rank != cols - 1:
                doubtful[i] = True
                break
            rest = 0.0   # rows past the rank must have been eliminated to nothing
            for a in range(rank, r):
                for b in range(rank, cols):
                    rest = max(rest, abs(m[a, b]))
            if not rest <= margin * first_pivot:
                doubtful[i] = True
                break
            x[:cols] = 0.0   # the null vector: the last (free) unknown set to 1
            x[cols - 1] = 1.0
            for c in range(cols - 2, -1, -1):
                total = 0.0
                for b in range(c + 1, cols):
                    total -= m[c, b] * x[b]
                x[c] = total / m[c, c]
            for c in range(cols):
                null[order[c]] = x[c]
            most = 0.0
            for a in range(count[g]):
                for b in range(a + 1, count[g]):
                    size = 0.0
                    for q in range(3):
                        ta = null[3 * (a - 1) + q] if a > 0 else 0.0
                        tb = null[3 * (b - 1) + q]
                        size += (tb - ta) * (tb - ta)
                    most = max(most, np.sqrt(size))
            p = platform[g]
            if p >= 0:
                own = 0.0
                for q in range(3):
                    own += null[3 * (p - 1) + q] * null[3 * (p - 1) + q]
                if not np.sqrt(own) > still_below * most:
                    doubtful[i] = True
                    break
                continue
            for a in range(count[g]):   # platform -1: no pair of bodies may be at rest
                for b in range(a + 1, count[g]):
                    size = 0.0
                    for q in range(3):
                        ta = null[3 * (a - 1) + q] if a > 0 else 0.0
                        tb = null[3 * (b - 1) + q]
                        size += (tb - ta) * (tb - ta)
                    if not np.sqrt(size) > still_below * most:
                        doubtful[i] = True
            if doubtful[i]:
                break
"""
_CHECK = _with_serial_twin(_CHECK)

_DIRECT = _FILL + """

@njit(parallel=True, cache=True, error_model='numpy')
def run(points, axes, step, cx, cy, scale, kinds, bodies, point, ends, joint, unknowns,
        rate_type, rate_bodies, rate_joints, rate_factor, outputs, pins, jac, twists, ok):
    # The direct Jacobian of each configuration: the chain's constraints stacked with the
    # output rates (rate rows 0..outputs-1), rows equilibrated, solved for the body twists of
    # unit outputs; the actuator rates (the other rate rows) of those twists are J.
    n = points.shape[0]
    pairs = kinds.shape[0]
    rates = rate_type.shape[0]
    for i in prange(n):
        m = np.zeros((unknowns, unknowns))
        coefficients = np.zeros((rates, unknowns))
        row = fill(m, 0, i, points, axes, step, cx, cy, scale, kinds, bodies, point, ends,
                   joint, 0, pairs)
        rx = 0.0
        ry = 0.0
        for k in range(pins.shape[0]):
            rx += points[i, pins[k], 0] / pins.shape[0]
            ry += points[i, pins[k], 1] / pins.shape[0]
        for r in range(rates):
            kind = rate_type[r]
            f = rate_factor[r]
            ux = 0.0
            uy = 0.0
            if kind == 1:
                ux, uy = axes[i * step, rate_joints[r, 0], 0], axes[i * step, rate_joints[r, 0], 1]
            elif kind == 2:
                ux = points[i, rate_joints[r, 1], 0] - points[i, rate_joints[r, 0], 0]
                uy = points[i, rate_joints[r, 1], 1] - points[i, rate_joints[r, 0], 1]
            norm = np.sqrt(ux * ux + uy * uy)
            if norm > 0:
                ux, uy = ux / norm, uy / norm
            for side in range(2):
                body = rate_bodies[r, side]
                sign = 1.0 if side == 1 else -1.0
                if body <= 0:
                    continue
                c = 3 * (body - 1)
                if kind == 0:     # an angle: the relative turn
                    coefficients[r, c] += sign * f
                elif kind <= 2:   # a slide or a length: the velocity along u
                    coefficients[r, c] += sign * f * (ux * cy - uy * cx)
                    coefficients[r, c + 1] += sign * f * scale * ux
                    coefficients[r, c + 2] += sign * f * scale * uy
                elif kind == 3:   # the platform point's vx
                    coefficients[r, c] += sign * f * (cy - ry)
                    coefficients[r, c + 1] += sign * f * scale
                elif kind == 4:   # and its vy
                    coefficients[r, c] += sign * f * (rx - cx)
                    coefficients[r, c + 2] += sign * f * scale
                else:             # the platform's turn
                    coefficients[r, c] += sign * f
        for r in range(outputs):
            for q in range(unknowns):
                m[row + r, q] = coefficients[r, q]
        right = np.zeros((unknowns, outputs))
        norms = np.ones(unknowns)
        finite = True
        for r in range(unknowns):
            total = 0.0
            for q in range(unknowns):
                total += m[r, q] * m[r, q]
            total = np.sqrt(total)
            if total != total or total == np.inf:
                finite = False
            if total > 0 and total == total and total != np.inf:
                norms[r] = total
                for q in range(unknowns):
                    m[r, q] /= total
        for k in range(outputs):
            right[row + k, k] = 1.0 / norms[row + k]
        good = finite and lu_solve(m, right)
        largest = 0.0
        for r in range(unknowns):
            for k in range(outputs):
                largest = max(largest, abs(right[r, k] * norms[row + k]))
        ok[i] = good and largest <= 1e12
        for r in range(unknowns):
            for k in range(outputs):
                twists[i, r, k] = right[r, k]
        for a in range(rates - outputs):
            for k in range(outputs):
                total = 0.0
                for q in range(unknowns):
                    total += coefficients[outputs + a, q] * right[q, k]
                jac[i, a, k] = total
"""
_DIRECT = _with_serial_twin(_DIRECT)

#: The sub-mechanisms' velocity check of a configuration (see :func:`pair_tables`).
CHECK = Kernel(_CHECK, "icrgraph_check")
#: The direct Jacobian (see :func:`~icrgraph.jacobian.velocity_jacobian`).
DIRECT = Kernel(_DIRECT, "icrgraph_direct")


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
    >>> from icrgraph.chain import kinematic_chain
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


# -- the λ step of one configuration, whole ---------------------------------------------------

_LAMBDA_RUN = """

@njit(cache=True, error_model='numpy')
def gap(z, platform, kind, slot, ref, world0, mscale, turned, guide, u0, cx, cy, cs, moving,
        fixed, dx, dy, dd, lam, buf, scratch):
    # f at the configuration z: 0 and f, or 1 where a centre is ill-conditioned or at
    # infinity (the general path decides)
    joints = world0.shape[0]
    for j in range(joints):   # the joints, in the frame of the centres
        x, y = joint_point(z, platform, kind, slot, ref, j, scratch, 0)
        buf[j] = (world0[j, 0] + mscale * (x - ref[j, 0]) - cx) / cs
        buf[joints + j] = (world0[j, 1] + mscale * (y - ref[j, 1]) - cy) / cs
    if SLIDES:
        for j in range(joints):
            buf[2 * joints + j] = 0.0
            buf[3 * joints + j] = 0.0
        for q in range(turned.shape[0]):
            _, _, th = pose(z, platform, guide[q])
            c, s = math.cos(th), math.sin(th)
            buf[2 * joints + turned[q]] = c * u0[q, 0] - s * u0[q, 1]
            buf[3 * joints + turned[q]] = s * u0[q, 0] + c * u0[q, 1]
    program(buf)
    a, b = CENTRE + 3 * moving, CENTRE + 3 * fixed
    if buf[FLAG] != 0.0 or buf[a + 2] == 0.0 or buf[b + 2] == 0.0:
        return 1, 0.0
    gx = cs * (buf[a] / buf[a + 2] - buf[b] / buf[b + 2])
    gy = cs * (buf[a + 1] / buf[a + 2] - buf[b + 1] / buf[b + 2])
    return 0, (gx * dx + gy * dy) / dd - lam


@njit(parallel=True, cache=True, error_model='numpy')
def run(z, platform, kind, slot, ref, rows, data, wraps, tolerance, iterations, world0,
        mscale, turned, guide, u0, cx, cy, cs, moving, fixed, dx, dy, lam, value0, delta,
        ftol, largest, steps, out):
    # The root of f(v) = (R - S) . d / |d|^2 - lam along the self-motion, by the secant
    # method from v = value0 (z there) and value0 + delta, each iterate placed by Newton's
    # method from the one before; z is left at the root. out = (v, f, status): status 1
    # settled, 0 not (the caller goes the general way).
    n = z.shape[0]
    r = np.empty(n)
    jac = np.empty((n, n))
    scratch = np.empty((4, n))
    buf = np.ones(BUF)
    targets = np.empty(1)
    dd = dx * dx + dy * dy
    out[2] = 0.0
    bad, f0 = gap(z, platform, kind, slot, ref, world0, mscale, turned, guide, u0, cx, cy,
                  cs, moving, fixed, dx, dy, dd, lam, buf, scratch)
    if bad:
        return
    v0 = value0
    if abs(f0) < ftol:
        out[0], out[1], out[2] = v0, f0, 1.0
        return
    current = z.copy()
    v1 = value0 + delta
    for k in range(steps):
        trial = current.copy()
        targets[0] = v1
        if newton_one(trial, platform, kind, slot, ref, rows, data, targets, wraps,
                      tolerance, iterations, r, jac, scratch) != 1:
            return
        bad, f1 = gap(trial, platform, kind, slot, ref, world0, mscale, turned, guide, u0,
                      cx, cy, cs, moving, fixed, dx, dy, dd, lam, buf, scratch)
        if bad:
            return
        if abs(f1) < ftol:
            z[:] = trial
            out[0], out[1], out[2] = v1, f1, 1.0
            return
        slope = (f1 - f0) / (v1 - v0)
        if not (slope != 0.0 and slope - slope == 0.0):
            return
        v2 = v1 - f1 / slope
        if abs(v2 - v1) > largest:
            return   # a step too long to take without continuation
        current = trial
        v0, f0, v1 = v1, f1, v2
"""


def lambda_kernel(kernel: Any) -> Kernel:
    """Compile the λ step of a robot whose distinct centres ``kernel`` traces, whole.

    ``kernel`` is a :class:`~icrgraph.kernel.CentreKernel`. Newton's method on the position model
    (:data:`NEWTON`'s functions), the joints placed and the centres' program run on each iterate of
    a secant method, in one call.
    """
    joints, groups = kernel.joints, len(kernel.results)
    inputs = 4 * joints if kernel.slides else 2 * joints
    head = _NEWTON[:_NEWTON.index("@njit(parallel=True, ")].replace(
        "# Generated by icrgraph.compiled: do not edit.",
        "# Generated by icrgraph.compiled: do not edit (the λ step of one robot).")
    constants = (f"BUF = {inputs + 3 * groups + 1}\nCENTRE = {inputs}\n"
                 f"FLAG = {inputs + 3 * groups}\nSLIDES = {bool(kernel.slides)}\n\n\n")
    text = head + constants + "\n".join(_program(kernel, 1)) + "\n" + _LAMBDA_RUN
    return Kernel(_with_serial_twin(text), "icrgraph_lambda")


# -- the joints of a batch of states, placed ------------------------------------------------------

_POINTS = _NEWTON[:_NEWTON.index("@njit(cache=True, error_model='numpy')\ndef residual(")] + """

@njit(parallel=True, cache=True, error_model='numpy')
def run(z, platform, kind, slot, ref, out):
    # the joints of each state in the model's frame (as PositionModel's placement)
    n, count = z.shape[1], z.shape[0]
    joints = ref.shape[0]
    for block in prange((count + 255) // 256):
        scratch = np.zeros((4, max(n, 1)))
        for i in range(block * 256, min(count, block * 256 + 256)):
            for j in range(joints):
                x, y = joint_point(z[i], platform[i], kind, slot, ref, j, scratch, 0)
                out[i, j, 0] = x
                out[i, j, 1] = y
"""
_POINTS = _with_serial_twin(_POINTS)

#: The joints of a batch of position-model states, compiled (see
#: :meth:`~icrgraph.kinematics.PositionModel.points`).
POINTS = Kernel(_POINTS, "icrgraph_points")


def plan_kernel(plan: Any) -> tuple[Any, Kernel] | None:
    """Compile every centre of ``plan``, or return None where it has no compiled form.

    Its traced program (:class:`~icrgraph.kernel.CentreKernel` with ``every=True``, in the frame of
    the mechanism's own joints) and the module that runs it with each centre's error estimate; None
    where the plan has no compiled form (a step by velocity analysis).
    """
    from .geometry import Frame
    from .kernel import CentreKernel

    m = plan.chain.mechanism
    try:
        traced = CentreKernel([plan], m.ground, m.ground, Frame.of(m.points), every=True)
    except ValueError:
        return None
    return traced, Kernel(_centres_source(traced, estimates=True), "icrgraph_plan")
