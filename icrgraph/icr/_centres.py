"""The centres of one configuration or a batch, as an ICR plan's evaluation gives them."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from icrgraph._types import Array
from icrgraph.errors import ArgumentError
from icrgraph.geometry import cartesian
from icrgraph.icr._steps import FLAGS, INACCURATE, METHODS, ordered_pair
from icrgraph.structure._chain import Chain

__all__ = ["Centres"]


@dataclass(frozen=True)
class Centres:
    """Instantaneous centres of every body pair of a chain, for one configuration or a batch.

    Attributes
    ----------
    chain : Chain
        The chain.
    homogeneous : ndarray, shape (..., pairs, 3)
        ``(x, y, 1)`` for a finite centre, a unit direction ``(dx, dy, 0)`` for a centre at
        infinity, NaN where there is none.
    methods : ndarray of int8, shape (..., pairs)
        Indices into :data:`METHODS`: how each was found.
    rest : frozenset of (int, int)
        The body pairs that never move relative to each other.
    error : ndarray, shape (..., pairs)
        Each centre's estimated error, as the sine of the angle to the exact centre (unit
        homogeneous vectors in the mechanism's frame; about the distance as a fraction of its
        size, near it). A centre is within :data:`BOUND` of the exact one or flagged.
    flags : ndarray of int8, shape (..., pairs)
        Indices into :data:`FLAGS`: 0 for a plain result, else why it is not.
    singular : ndarray of bool, shape (...)
        Configurations with more than one instantaneous motion (found only with
        ``check=True``).

    Examples
    --------
    >>> import icrgraph
    >>> found = icrgraph.instant_centres(icrgraph.load("slider-crank"), actuators="free")
    >>> found["1", "4"]                                   # the slide: at infinity, up
    array([0., 1., 0.])
    >>> found.method("2", "4"), found.flags.tolist()
    ('kennedy', [0, 0, 0, 0, 0, 0])
    """

    chain: Chain
    homogeneous: Array
    methods: npt.NDArray[np.int8]
    rest: frozenset[tuple[int, int]] = frozenset()
    error: Array | None = None
    flags: npt.NDArray[np.int8] | None = None
    singular: Any = False

    @property
    def pairs(self) -> tuple[tuple[str, str], ...]:
        """The body pairs, by name, in the order of :attr:`homogeneous`."""
        names = self.chain.bodies
        return tuple((names[i], names[j]) for i, j in self.chain.body_pairs)

    def _position(self, a: str | int, b: str | int) -> int:
        return self.chain.position(*self.chain.pair_of(a, b))

    def __getitem__(self, pair: tuple[str | int, str | int]) -> Array:
        """Homogeneous centre of two bodies (or links) by name: ``centres["1", "7"]``."""
        return self.homogeneous[..., self._position(*pair), :]

    def xy(self, a: str | int, b: str | int) -> Array:
        """Cartesian centre ``(..., 2)``; NaN where it is at infinity.

        Parameters
        ----------
        a, b : str or int
            The two links.

        Returns
        -------
        ndarray, shape (..., 2)
            The centre's coordinates (NaN at infinity or where there is none).

        Examples
        --------
        >>> import icrgraph
        >>> icrgraph.instant_centres(icrgraph.load("fourbar"), actuators="free").xy(1, 2)
        array([0., 0.])
        """
        return cartesian(self.homogeneous[..., self._position(a, b), :])

    def at_infinity(self, a: str | int, b: str | int) -> npt.NDArray[np.bool_] | bool:
        """Whether ICR(a, b) is at infinity.

        Parameters
        ----------
        a, b : str or int
            The two links.

        Returns
        -------
        bool or ndarray of bool
            Whether the centre is at infinity.

        Examples
        --------
        >>> import icrgraph
        >>> found = icrgraph.instant_centres(icrgraph.load("slider-crank"), actuators="free")
        >>> found.at_infinity(1, 4)
        True
        """
        w = self.homogeneous[..., self._position(a, b), 2]
        return w == 0 if np.ndim(w) else bool(w == 0)

    def method(self, a: str | int, b: str | int) -> str | npt.NDArray[np.str_]:
        """How ICR(a, b) was found: ``joint``, ``kennedy``, ``velocity`` or ``undefined``.

        Parameters
        ----------
        a, b : str or int
            The two links.

        Returns
        -------
        str or ndarray of str
            How it was found, a name of :data:`METHODS`.

        Examples
        --------
        >>> import icrgraph
        >>> icrgraph.instant_centres(icrgraph.load("fourbar"), actuators="free").method(1, 3)
        'kennedy'
        """
        codes = self.methods[..., self._position(a, b)]
        names = np.array(METHODS)[codes]
        return str(names) if names.ndim == 0 else names

    def flag(self, a: str | int, b: str | int) -> str | npt.NDArray[np.str_]:
        """Why ICR(a, b) is not a plain result ('' where it is): see :data:`FLAGS`.

        Parameters
        ----------
        a, b : str or int
            The two links.

        Returns
        -------
        str or ndarray of str
            Why it is not a plain result, a name of :data:`FLAGS`.

        Examples
        --------
        >>> import icrgraph
        >>> icrgraph.instant_centres(icrgraph.load("fourbar"), actuators="free").flag(1, 3)
        ''
        """
        if self.flags is None:
            return ""
        names = np.array(FLAGS)[self.flags[..., self._position(a, b)]]
        return str(names) if names.ndim == 0 else names

    def rows(self) -> list[dict[str, Any]]:
        """One dict per centre of a single configuration, for tables and JSON.

        Where it is, how it was found, its estimated error, and why it is undefined or flagged.

        Returns
        -------
        list of dict
            One per centre: its pair, how it was found, x and y or its direction, and its error.

        Raises
        ------
        ValueError
            If the centres are a batch, not a single configuration.

        Examples
        --------
        >>> import icrgraph
        >>> icrgraph.instant_centres(icrgraph.load("fourbar"), actuators="free").rows()[0]["method"]
        'joint'
        """
        if self.homogeneous.ndim != 2:
            raise ArgumentError("rows() needs the centres of a single configuration")
        out = []
        count = len(self.pairs)
        flags = self.flags if self.flags is not None else np.zeros(count, dtype=np.int8)
        error = self.error if self.error is not None else np.zeros(count)
        for (a, b), h, code, flag, estimate in zip(self.pairs, self.homogeneous,
                                                   self.methods, flags, error, strict=True):
            row: dict[str, Any] = {"pair": [a, b], "method": METHODS[code]}
            if np.isnan(h).any():
                key = ordered_pair(self.chain.body_index[a], self.chain.body_index[b])
                why = FLAGS[flag] or ("no relative motion: the two bodies never move relative "
                                      "to each other" if key in self.rest else
                                      "undefined at this configuration")
                row.update(x=None, y=None, at_infinity=False, undefined={"x": why, "y": why})
            elif h[2] == 0:
                row.update(direction=[float(h[0]), float(h[1])], at_infinity=True)
            else:
                row.update(x=float(h[0]), y=float(h[1]), at_infinity=False)
            if not np.isnan(h).any():
                row["error"] = float(estimate) if np.isfinite(estimate) else None
                if row["error"] is None:
                    row.setdefault("undefined", {})["error"] = "no estimate"
            if flag == INACCURATE:
                row["flagged"] = FLAGS[flag]
            out.append(row)
        return out

    def _repr_html_(self) -> str:
        from icrgraph._report import html_table, point_text

        title = f"centres of {self.chain.describe()}"
        if self.homogeneous.ndim != 2:
            return html_table(title, [("configurations", str(len(self.homogeneous))),
                                      ("centres each", str(len(self.pairs)))])
        flags = self.flags if self.flags is not None else np.zeros(len(self.pairs), np.int8)
        rows = [(f"{a},{b}", point_text(h), METHODS[code], FLAGS[flag])
                for (a, b), h, code, flag in zip(self.pairs, self.homogeneous, self.methods,
                                                 flags, strict=True)]
        return html_table(title, rows, ("pair", "centre", "how", "flag"))
