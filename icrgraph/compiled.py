"""The compiled backend: numba kernels generated from the traced plans.

A :class:`~icrgraph.kernel.CentreKernel` is a straight-line program (multiplications,
subtractions, square roots) that computes a robot's distinct platform centres with their
error estimates. Here that program is written out as the body of one numba function, parallel
over the batch (``prange``), followed by the scalar form of every measure in the registry
(:attr:`~icrgraph.measures.Measure.scalar`): one pass over the joint positions gives the
centres, the measures and the mask of configurations the general path must redo, with every
intermediate in a register.

The generated module is written once to a cache folder (``ICRGRAPH_CACHE_DIR``, else
``$XDG_CACHE_HOME/icrgraph`` or ``~/.cache/icrgraph``), named by the hash of its source, and
compiled with ``cache=True``: a second process loads the machine code instead of compiling
it. The numpy path of :class:`~icrgraph.kernel.CentreKernel` is the reference, and the
fallback where numba is absent or ``ICRGRAPH_BACKEND=numpy`` is set.

With ``backend="auto"`` a batch takes the compiled path when its kernel is already loaded or
cached on disk, and compiles one (a few seconds, once per robot and machine) only for a batch
of at least :data:`COMPILE_AT` configurations, where it pays for itself; a small batch never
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

__all__ = ["BACKENDS", "COMPILE_AT", "DETERMINANT", "Kernel", "MeasureKernel", "available",
           "cache_folder", "choose", "locked_determinant"]

Array = npt.NDArray[np.float64]

#: The backends a caller may ask for.
BACKENDS = ("auto", "numba", "numpy")
#: A batch at least this large compiles a kernel that is not yet cached (about 2 s of work
#: the numpy path would spend on it anyway).
COMPILE_AT = 200_000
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


def cache_folder() -> Path:
    """The folder that holds the generated modules and their compiled code."""
    given = os.environ.get("ICRGRAPH_CACHE_DIR")
    if given:
        return Path(given)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "icrgraph" / "kernels"


def _literal(value: float) -> str:
    if math.isnan(value):
        return "math.nan"
    if math.isinf(value):
        return "math.inf" if value > 0 else "-math.inf"
    return repr(float(value))


def _centres_source(kernel: Any) -> str:
    """The module that computes ``kernel``'s centres and which configurations to redo."""
    from .icr import BOUND
    from .kernel import Const

    def value(x: object) -> str:
        return _literal(x.value) if isinstance(x, Const) else f"r{x}"

    joints = kernel.joints
    groups = len(kernel.results)
    inputs = 4 * joints if kernel.slides else 2 * joints
    # Blocks of configurations, one per task. In a block the straight-line program runs over
    # coordinate rows (inputs first copied to a row per coordinate), branch-free, so that the
    # compiler can run it on several configurations at once in vector registers.
    body = ["    n = points.shape[0]",
            f"    for block in prange((n + {BLOCK - 1}) // {BLOCK}):",
            f"        start = block * {BLOCK}",
            f"        size = min(n, start + {BLOCK}) - start",
            f"        buf = np.ones({(inputs + 3 * groups + 1) * BLOCK})",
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
    program = ["def program(buf):", f"    for lane in range({BLOCK}):"]
    for r in range(inputs):
        program.append(f"{pad}r{r} = buf[{r * BLOCK} + lane]")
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
            program.append(f"{pad}buf[{(inputs + 3 * g + k) * BLOCK} + lane] = {value(c)}")
            if not isinstance(c, Const):   # not finite: x - x is not 0
                tests.append(f"({value(c)} - {value(c)} != 0.0)")
    flag = (inputs + 3 * groups) * BLOCK
    program.append(f"{pad}buf[{flag} + lane] = 1.0 if (" + (" | ".join(tests) if tests else "False")
                + ") else 0.0")
    body += ["        for lane in range(size):",
             f"{pad}i = start + lane"]
    for g in range(groups):
        for k in range(3):
            body.append(f"{pad}centres[i, {g}, {k}] = buf[{(inputs + 3 * g + k) * BLOCK} + lane]")
    body.append(f"{pad}redo[i] = buf[{flag} + lane] != 0.0")
    parts = ['"""Generated by icrgraph.compiled: do not edit (it is rewritten from its hash)."""',
             "import math", "import numpy as np", "from numba import njit, prange", "", "",
             "@njit(cache=True, error_model='numpy')", *program, "", "",
             "@njit(parallel=True, cache=True, error_model='numpy')",
             "def run(points, axes, step, cx, cy, scale, centres, redo):", *body]
    return "\n".join(parts) + "\n"


def _measures_source(measures: Sequence[Any]) -> str:
    """The module that computes ``measures`` (registry entries, by their scalar forms) from
    centres ``(N, G, 3)``, for any G: one per registry, shared by every robot."""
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
            "        work = np.empty((groups, 9))",
            f"        for i in range(block * {BLOCK}, min(n, (block + 1) * {BLOCK})):",
            f"{pad}if redo[i]:",
            f"{pad}    for m in range({len(measures)}):",
            f"{pad}        values[m, i] = math.nan",
            f"{pad}    continue",
            f"{pad}c = centres[i]",
            f"{pad}scalar_gaps(c, euclidean, sine, work)"]
    for m, entry in enumerate(measures):
        body.append(f"{pad}values[{m}, i] = {entry.scalar.__name__}(c, euclidean, sine, unit)")
    parts += ["", "", "@njit(parallel=True, cache=True, error_model='numpy')",
              "def run(centres, unit, redo, values):", *body]
    return "\n".join(parts) + "\n"


def _write(folder: Path, name: str, text: str) -> Path:
    """``text`` to ``folder/name``, atomically; an existing file of that name (the same
    hash, so the same text) is kept. A symlink in its place is refused."""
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
    """Compiled code from generated source ``text``: written to :func:`cache_folder` under
    the hash of the text, imported once per process, its ``cache=True`` functions keeping
    their machine code beside it (so a second process loads instead of compiling)."""

    def __init__(self, text: str, stem: str = "icrgraph_kernel") -> None:
        self.text = text
        self.name = f"{stem}_{hashlib.sha256(text.encode()).hexdigest()[:20]}"
        self._module: Any = None

    @property
    def loaded(self) -> bool:
        """Whether the compiled code is loaded in this process."""
        return self._module is not None or self.name in sys.modules

    def cached(self) -> bool:
        """Whether compiled code of this kernel is on disk (no compiler needed to load it)."""
        return any((cache_folder() / "__pycache__").glob(f"{self.name}.run-*.nbi"))

    def load(self) -> Any:
        """The compiled function ``run`` (compiling it now if it is not cached)."""
        if self._module is None:
            _configure()
            module = sys.modules.get(self.name)
            if module is None:
                path = _write(cache_folder(), f"{self.name}.py", self.text)
                spec = importlib.util.spec_from_file_location(self.name, path)
                assert spec is not None and spec.loader is not None
                module = importlib.util.module_from_spec(spec)
                sys.modules[self.name] = module
                spec.loader.exec_module(module)
            self._module = module
        return self._module.run


class MeasureKernel:
    """A robot's centres and measures, compiled: the centres from its own generated program,
    the measures from one module shared by every robot (compiled once per machine).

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
        """Whether compiled code of this kernel is on disk (no compiler needed to load it)."""
        return all(part.loaded or part.cached() for part in self.parts)

    def load(self) -> tuple[Any, Any]:
        """The two compiled functions (compiling them now if they are not cached)."""
        return self.parts[0].load(), self.parts[1].load()

    def __call__(self, points: Array, axes: Array | None = None
                 ) -> tuple[Array, Array, npt.NDArray[np.bool_]]:
        """Centres ``(N, G, 3)``, measures ``(M, N)`` (one row per measure, in the order of
        :attr:`measures`; NaN where redone) and the redo mask ``(N,)`` of joint positions
        ``(N, joints, 2)`` with slide directions ``axes`` (one set for all, broadcast, or one
        per configuration). The inputs are never written."""
        centres_run, measures_run = self.load()
        points = np.ascontiguousarray(points, dtype=np.float64)
        n = len(points)
        step = 1
        if axes is None or not self.kernel.slides:
            axes, step = np.zeros((1, self.kernel.joints, 2)), 0
        else:
            axes = np.asarray(axes, dtype=np.float64)
            if axes.ndim == 3 and axes.strides[0] == 0:   # one set broadcast to the batch
                axes, step = axes[:1], 0
            axes = np.ascontiguousarray(axes)
        centres = np.empty((n, self.kernel.groups, 3))
        values = np.empty((len(self.measures), n))
        redo = np.empty(n, dtype=np.bool_)
        if n:
            centre = self.kernel.centre
            with _LAUNCH:
                centres_run(points, axes, step, float(centre[0]), float(centre[1]),
                            self.kernel.scale, centres, redo)
                measures_run(centres, self.kernel.scale, redo, values)
        return centres, values, redo


def choose(backend: str, size: int, kernel: Kernel | None = None) -> str:
    """The backend that runs a batch of ``size``: ``"numba"`` or ``"numpy"``.

    Raises
    ------
    BackendError
        If ``backend`` is not one of :data:`BACKENDS`, or is ``"numba"`` where numba
        cannot be imported.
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
    if size >= COMPILE_AT or (size >= LOAD_AT and kernel.cached()):
        return "numba"
    return "numpy"


# The determinant of a chain's velocity constraints (chain.Chain.constraint_matrix, in a
# frame), one matrix per configuration built and factorised in a scratch of its own: the
# numpy path builds the whole batch of matrices first, and that copy is most of its time.
_DETERMINANT = """\"\"\"Generated by icrgraph.compiled: do not edit.\"\"\"
import numpy as np
from numba import njit, prange


@njit(parallel=True, cache=True, error_model='numpy')
def run(points, axes, step, cx, cy, scale, kinds, bodies, point, ends, joint, size, out):
    n = points.shape[0]
    pairs = kinds.shape[0]
    for block in prange((n + 63) // 64):
        m = np.empty((size, size))
        for i in range(block * 64, min(n, block * 64 + 64)):
            m[:, :] = 0.0
            for k in range(pairs):
                if kinds[k] == 0:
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
                        x = (points[i, joint[k], 0] - cx) / scale
                        y = (points[i, joint[k], 1] - cy) / scale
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
                    if kinds[k] == 0:
                        m[2 * k, c] = -sign * y
                        m[2 * k, c + 1] = sign
                        m[2 * k + 1, c] = sign * x
                        m[2 * k + 1, c + 2] = sign
                    else:
                        m[2 * k, c] = sign
                        m[2 * k + 1, c] = sign * (nx * -y + ny * x)
                        m[2 * k + 1, c + 1] = sign * nx
                        m[2 * k + 1, c + 2] = sign * ny
            det = 1.0   # LU with partial pivoting, as LAPACK's getrf
            for c in range(size):
                p = c
                for r in range(c + 1, size):
                    if abs(m[r, c]) > abs(m[p, c]):
                        p = r
                if p != c:
                    det = -det
                    for q in range(size):
                        m[c, q], m[p, q] = m[p, q], m[c, q]
                pivot = m[c, c]
                det *= pivot
                if pivot == 0.0 or pivot != pivot:
                    break
                for r in range(c + 1, size):
                    f = m[r, c] / pivot
                    if f != 0.0:
                        for q in range(c + 1, size):
                            m[r, q] -= f * m[c, q]
            out[i] = det
"""


#: The compiled determinant of constraint matrices (see :func:`locked_determinant`).
DETERMINANT = Kernel(_DETERMINANT, "icrgraph_determinant")


def locked_determinant(chain: Any, points: Array, axes: Array, centre: Array,
                       scale: float) -> Array:
    """det of ``chain``'s square velocity-constraint matrix at configurations ``(N, joints,
    2)`` in the frame of ``centre`` and ``scale``, compiled: the values of
    ``np.linalg.det(chain.constraint_matrix(local, axes))`` to rounding.

    Raises
    ------
    ValueError
        If the matrix is not square.
    """
    pairs = chain.pairs
    size = 3 * (len(chain.bodies) - 1)
    if 2 * len(pairs) != size:
        raise ValueError("the constraint matrix is not square: it has no determinant")
    run = DETERMINANT.load()
    kinds = np.array([0 if p.kind == "R" else 1 for p in pairs], dtype=np.int64)
    bodies = np.array([p.bodies for p in pairs], dtype=np.int64).reshape(-1, 2)
    point = np.array([-1 if p.point is None else p.point for p in pairs], dtype=np.int64)
    ends = np.array([(-1, -1) if p.axis_pins is None else p.axis_pins for p in pairs],
                    dtype=np.int64).reshape(-1, 2)
    joint = np.array([-1 if p.axis_joint is None else p.axis_joint for p in pairs],
                     dtype=np.int64)
    points = np.ascontiguousarray(points, dtype=np.float64)
    axes = np.asarray(axes, dtype=np.float64)
    step = 1
    if axes.ndim == 3 and axes.strides[0] == 0:
        axes, step = axes[:1], 0
    axes = np.ascontiguousarray(axes)
    out = np.empty(len(points))
    if len(points):
        with _LAUNCH:
            run(points, axes, step, float(centre[0]), float(centre[1]), float(scale), kinds,
                bodies, point, ends, joint, size, out)
    return out
