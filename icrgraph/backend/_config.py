"""Which backend runs a batch: what is installed, the configuration read at each call, BLAS."""

from __future__ import annotations

import importlib.util
import os
from collections.abc import Iterator
from contextlib import contextmanager
from functools import cache
from typing import Any

from icrgraph.errors import BackendError

__all__ = ["BACKENDS", "LOAD_AT", "Config", "available", "config", "one_blas_thread"]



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
    >>> from icrgraph.backend._launch import choose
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
