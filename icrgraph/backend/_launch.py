"""A kernel of the shared module, launched over a batch: loaded once, split over threads."""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from icrgraph.backend._cache import (
    KERNELS,
    Module,
    cache_folder,
    recorded,
    writable,
)
from icrgraph.backend._config import (
    BACKENDS,
    LOAD_AT,
    SERIAL_BELOW,
    available,
    config,
)
from icrgraph.errors import BackendError

__all__ = [
    "ALL",
    "CENTRES",
    "CHECK",
    "DETERMINANT",
    "DIRECT",
    "GRID_BEST",
    "GRID_BOTTLENECK",
    "LAMBDA",
    "NEWTON",
    "POINTS",
    "Kernel",
    "choose",
    "prepare",
    "threads",
]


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
if hasattr(os, "register_at_fork"):   # a forked child (a sweep's worker) has none of the threads
    os.register_at_fork(after_in_child=_POOLS.clear)


def _pool(size: int) -> Any:
    from concurrent.futures import ThreadPoolExecutor

    if size not in _POOLS:
        _POOLS[size] = ThreadPoolExecutor(max_workers=size, thread_name_prefix="icrgraph")
    return _POOLS[size]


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
        self._recorded = False   # whether its files on disk are recorded as this process has them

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
        prefix = f"__pycache__/{self.module.name}.{self.function}-"
        folder = cache_folder()
        return any(name.startswith(prefix) and name.endswith(".nbi") and (folder / name).is_file()
                   for name in recorded(folder))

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
            self._record()
            return
        if not self.loaded:   # compiled once, in this thread, before the threads start
            function(*args, 0, 0)
        self._record()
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
        out = self.load()(*args)
        self._record()
        return out

    def _record(self) -> None:
        # its machine code is on disk now (numba saves it as it compiles): recorded, so that
        # the next process loads it
        if not self._recorded:
            self._recorded = True
            self.module.record()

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
#: A traced program's centres, error estimates and measures (see :class:`CompiledMeasures`).
CENTRES = Kernel("centres")
#: The λ step of one configuration, whole: Newton's method on the position model, the joints
#: placed and the centres' program (:func:`program_arguments`) run on each iterate of a secant
#: method, in one call.
LAMBDA = Kernel("lambda_step", batched=False)
#: The global planners' programme on a grid of one redundant parameter: the bottleneck of a
#: grid of values, and the plan of the largest total gain less the travel's price (see
#: :class:`~icrgraph.analysis._bottleneck.GridMoves`).
GRID_BOTTLENECK = Kernel("grid_bottleneck", batched=False)
GRID_BEST = Kernel("grid_best", batched=False)
#: Every kernel, in the order ``icrgraph cache --warm`` compiles them.
ALL = (CENTRES, NEWTON, POINTS, CHECK, DIRECT, DETERMINANT, LAMBDA, GRID_BOTTLENECK, GRID_BEST)


def prepare(kernels: Sequence[Any], work: int) -> None:
    """Load the kernels a long computation of about ``work`` configurations will use.

    The ``kernels`` (:class:`Kernel` or :class:`CompiledMeasures`), where the work is at least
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
    if not available() or not writable():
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
    if size < LOAD_AT or not writable():
        return "numpy"
    return "numba"
