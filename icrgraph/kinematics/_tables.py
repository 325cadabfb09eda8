"""A position model's equations as tables, for the compiled Newton kernel."""

from __future__ import annotations

from collections.abc import Sequence
from functools import cached_property
from typing import Any

import numpy as np
import numpy.typing as npt

from icrgraph._types import Array
from icrgraph.kinematics._parameters import Parameter
from icrgraph.kinematics._placement import Placement
from icrgraph.kinematics._variables import Variables
from icrgraph.model._kinds import KINDS

__all__ = ["NewtonTables"]



class NewtonTables:
    """The position equations as tables, for the compiled Newton kernel.

    Each joint kind writes its rows (:meth:`~icrgraph.model.JointKind.newton_rows`); a kind that
    writes none leaves the numpy path to solve.

    Attributes
    ----------
    placement : Placement
        The model's placement.
    variables : Variables
        The model's variables.

    Examples
    --------
    >>> import icrgraph
    >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
    >>> type(model.tables).__name__
    'NewtonTables'
    """

    def __init__(self, placement: Placement, variables: Variables) -> None:
        self.placement = placement
        self.variables = variables
        # the tables of each tuple of driven parameters, written once
        self._written: dict[tuple[Parameter, ...], tuple[npt.NDArray[Any], ...] | None] = {}

    @cached_property
    def axis_tables(self) -> tuple[Array, Array, Array]:
        """The joints whose axis turns (slides and slots), with their guides and directions.

        The code of each one's guide as in :meth:`newton_tables` (-1 the ground, -2 the held body,
        else its first unknown) and its direction in the file's configuration.
        """
        placement = self.placement
        m = placement.mechanism
        turned = placement.layout[3]
        guides = [placement.body_code(m.joints[j].links[0]) for j in turned]
        return (turned.astype(np.int64), np.array(guides, dtype=np.int64),
                np.ascontiguousarray(placement.reference_axes[turned], dtype=np.float64)
                .reshape(-1, 2))

    def newton_tables(self, parameters: Sequence[Parameter]) -> tuple[npt.NDArray[Any], ...] | None:
        """Write the equations as the tables of the compiled Newton iteration.

        The joint equations and the equations of ``parameters``, as the tables of
        :data:`~icrgraph.backend._launch.NEWTON`; None where the system is not square (the numpy
        path, with its pseudo-inverse, solves those).

        Parameters
        ----------
        parameters : sequence of Parameter
            The variables held with the joints' equations.

        Returns
        -------
        tuple of ndarray or None
            The tables, or None.

        Examples
        --------
        >>> import icrgraph, math
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> model.newton_tables(model.redundant) is None
        False
        """
        placement = self.placement
        key = tuple(parameters)
        cache = self._written
        if key in cache:
            return cache[key]
        m = placement.mechanism
        written = []
        for j, joint in enumerate(m.joints):
            found = KINDS[joint.type].newton_rows(placement, j)
            if found is None:
                cache[key] = None   # a kind the compiled iteration does not write
                return None
            written.append(found)
        kind, slot, reference = placement.point_tables
        rows: list[tuple[int, int, int, int]] = []
        data: list[list[float]] = []
        for found in written:
            for row, numbers in found:
                rows.append(row)
                data.append(numbers)
        count = 2 * len(rows)
        wraps = [False] * count
        for c, parameter in enumerate(parameters):
            row, numbers = parameter.newton_row(self.variables, c)
            rows.append(row)
            data.append(numbers)
            wraps.append(parameter.angular)
            count += 1
        tables = None
        if count == placement.unknowns and placement.unknowns:
            tables = (kind, slot, reference, np.array(rows, dtype=np.int64).reshape(-1, 4),
                      np.array(data, dtype=np.float64).reshape(-1, 6),
                      np.array(wraps, dtype=np.bool_))
        cache[key] = tables
        return tables
