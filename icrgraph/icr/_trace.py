"""A fast path for many configurations: plans compiled to straight-line array code.

The plans of a robot's distinct platform centres (each cut to the steps it needs) are traced
once into one list of multiplications and subtractions on coordinate arrays: constants of
primary centres (``w = 1`` for a pin, ``w = 0`` for a slide) are folded away, and a line or
meet shared by several centres is computed once. Running the list on chunks of a few
thousand configurations keeps every array in cache. The centres come out homogeneous, so a
centre at infinity needs no special case. Each centre also carries an estimate of its error,
propagated through every line and meet as the general path does; the configurations where
one passes the stated bound go to the general path, which has the alternatives and the
velocity analysis.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from icrgraph._types import Array, Bools
from icrgraph.errors import ArgumentError
from icrgraph.geometry import Frame
from icrgraph.icr._steps import BOUND, EPS, SAFETY, How, Steps, ordered_pair
from icrgraph.model._kinds import KINDS

__all__ = ["OPCODES", "CentreTrace", "Program"]



@dataclass(frozen=True)
class Const:
    """A constant operand of a traced program (folded where it can be)."""

    value: float


#: An operand of a traced op: a register, or a constant.
Operand = int | Const
#: A traced homogeneous 3-vector.
Vector = tuple[Operand, Operand, Operand]
#: A traced op: its name, its output register and its operands (``None`` for a one-operand op).
Op = tuple[str, int, Operand, Operand | None]


class _Tracer:
    """Records operations on registers, folding constants and sharing repeated work."""

    def __init__(self) -> None:
        self.ops: list[Op] = []
        self.count = 0
        self.seen: dict[tuple[str, Operand, Operand | None], int] = {}

    def new(self) -> int:
        self.count += 1
        return self.count - 1

    def _emit(self, op: str, a: Operand, b: Operand | None) -> int:
        if op in ("mul", "add") and b is not None and repr(a) > repr(b):
            a, b = b, a   # commutative: one key for both orders
        key = (op, a, b)
        if key not in self.seen:
            out = self.new()
            self.ops.append((op, out, a, b))
            self.seen[key] = out
        return self.seen[key]

    def mul(self, a: Operand, b: Operand) -> Operand:
        if isinstance(a, Const) and isinstance(b, Const):
            return Const(a.value * b.value)
        for x, y in ((a, b), (b, a)):
            if isinstance(x, Const):
                if x.value == 0.0:
                    return Const(0.0)
                if x.value == 1.0:
                    return y
        return self._emit("mul", a, b)

    def sub(self, a: Operand, b: Operand) -> Operand:
        if isinstance(a, Const) and isinstance(b, Const):
            return Const(a.value - b.value)
        if isinstance(b, Const) and b.value == 0.0:
            return a
        if isinstance(a, Const) and a.value == 0.0:
            return self._emit("neg", b, None)
        return self._emit("sub", a, b)

    def add(self, a: Operand, b: Operand) -> Operand:
        if isinstance(a, Const) and isinstance(b, Const):
            return Const(a.value + b.value)
        if isinstance(a, Const) and a.value == 0.0:
            return b
        if isinstance(b, Const) and b.value == 0.0:
            return a
        return self._emit("add", a, b)

    def div(self, a: Operand, b: Operand) -> Operand:
        if isinstance(a, Const) and isinstance(b, Const):
            return Const(a.value / b.value)
        if isinstance(b, Const) and b.value == 1.0:
            return a
        return self._emit("div", a, b)

    def sqrt(self, a: Operand) -> Operand:
        if isinstance(a, Const):
            return Const(float(np.sqrt(a.value)))
        return self._emit("sqrt", a, None)

    def cross(self, p: Vector, q: Vector) -> Vector:
        return (self.sub(self.mul(p[1], q[2]), self.mul(p[2], q[1])),
                self.sub(self.mul(p[2], q[0]), self.mul(p[0], q[2])),
                self.sub(self.mul(p[0], q[1]), self.mul(p[1], q[0])))

    def norm2(self, p: Vector) -> Operand:
        return self.add(self.add(self.mul(p[0], p[0]), self.mul(p[1], p[1])),
                        self.mul(p[2], p[2]))


def _primary(point: Vector) -> bool:
    """Return a pin of the input: ``(x, y, 1)`` with x and y input registers."""
    return isinstance(point[2], Const) and point[2].value == 1.0



#: The op codes of a :class:`Program` (as :mod:`icrgraph.backend._kernels` reads them).
OPCODES = {"mul": 0, "add": 1, "sub": 2, "div": 3, "neg": 4, "sqrt": 5}


@dataclass(frozen=True)
class Program:
    """A traced program as data: op codes over a compact register file.

    The form the compiled kernels run (:func:`icrgraph.backend._kernels.centres`): one module
    for every robot, the program its argument. Registers ``0 .. inputs - 1`` are the inputs,
    each constant has a register of its own set before the first op, and the registers of
    intermediate values are reused once nothing reads them any more (so that the register
    file of a block of configurations stays in cache); ops whose values nothing reads are
    dropped. The surviving ops run in their traced order, so the results are the same to the
    last bit as the traced program's.

    Attributes
    ----------
    code, dst, lhs, rhs : ndarray of int64, shape (ops,)
        Each op's code (:data:`OPCODES`), its output register and its operands' (``rhs`` is
        0 for one-operand ops).
    const_reg : ndarray of int64
        The registers of the constants.
    const_val : ndarray of float64
        Their values.
    registers : int
        The size of the register file.
    results : ndarray of int64, shape (G, 3)
        The registers of each centre's homogeneous coordinates.
    checked : ndarray of bool, shape (G, 3)
        Which of those are computed (a constant is not checked for being finite).
    errors : ndarray of int64, shape (G,)
        The registers of each centre's error estimate.

    Examples
    --------
    >>> import icrgraph
    >>> program = icrgraph.Robot.of(icrgraph.load("baron2018-rpr")).trace.program
    >>> program.results.shape, bool(program.registers < 4 * 15 + len(program.code))
    ((3, 3), True)
    """

    code: npt.NDArray[np.int64]
    dst: npt.NDArray[np.int64]
    lhs: npt.NDArray[np.int64]
    rhs: npt.NDArray[np.int64]
    const_reg: npt.NDArray[np.int64]
    const_val: Array
    registers: int
    results: npt.NDArray[np.int64]
    checked: npt.NDArray[np.bool_]
    errors: npt.NDArray[np.int64]

    @classmethod
    def assemble(cls, ops: Sequence[Op], inputs: int, results: Sequence[Vector],
                 errors: Sequence[Operand]) -> Program:
        """Lay out traced ``ops`` over ``inputs`` input registers as a :class:`Program`.

        Parameters
        ----------
        ops : sequence of (str, int, operand, operand)
            The traced ops (name, output register, operands: a register or a :class:`Const`).
        inputs : int
            How many registers are inputs (``0 .. inputs - 1``).
        results : sequence of 3-tuples
            Each centre's coordinates (registers or constants).
        errors : sequence
            Each centre's error estimate (a register or a constant).

        Returns
        -------
        Program
            The program as arrays.

        Examples
        --------
        >>> p = Program.assemble([("mul", 2, 0, 1), ("sqrt", 3, 2, None)], 2,
        ...                      [(3, Const(1.0), 0)], [Const(0.0)])
        >>> p.code.tolist(), p.dst.tolist(), p.lhs.tolist()   # no op writes what it reads
        ([0, 5], [4, 5], [0, 4])
        """
        outputs = [*[c for r in results for c in r], *errors]
        needed = {x for x in outputs if not isinstance(x, Const)}
        kept = []
        for op in reversed(ops):   # dead code: values nothing reads
            name, out, a, b = op
            if out in needed:
                kept.append(op)
                needed.update(x for x in (a, b) if x is not None and not isinstance(x, Const))
        kept.reverse()
        constants: dict[str, tuple[int, float]] = {}   # by the value's spelling: -0.0 is not 0.0
        places: dict[int, int] = {r: r for r in range(inputs)}

        def constant(c: Const) -> int:
            key = repr(float(c.value))
            if key not in constants:
                constants[key] = (inputs + len(constants), float(c.value))
            return constants[key][0]

        for op in kept:
            for x in op[2:]:
                if isinstance(x, Const):
                    constant(x)
        for x in outputs:
            if isinstance(x, Const):
                constant(x)
        last: dict[int, int] = {}
        for k, (_, _, a, b) in enumerate(kept):
            for x in (a, b):
                if x is not None and not isinstance(x, Const):
                    last[x] = k
        for x in outputs:
            if not isinstance(x, Const):
                last[x] = len(kept)   # live to the end
        free: list[int] = []
        top = inputs + len(constants)
        rows = []
        for k, (name, out, a, b) in enumerate(kept):
            operands = [constant(x) if isinstance(x, Const) else (0 if x is None else places[x])
                        for x in (a, b)]
            if free:
                places[out] = free.pop()
            else:
                places[out], top = top, top + 1
            # A value read for the last time frees its register, after the output has one:
            # an op never writes a register it reads, which the compiled loops need to run
            # on vector registers (the compiler's overlap test sends in-place loops to scalar
            # code).
            for x in {a, b}:
                if isinstance(x, int) and x >= inputs and last.get(x) == k:
                    free.append(places[x])
            rows.append((OPCODES[name], places[out], *operands))

        def where(x: object) -> int:
            return constant(x) if isinstance(x, Const) else places[x]   # type: ignore[index]

        table = np.array(rows, dtype=np.int64).reshape(-1, 4)
        return cls(code=table[:, 0].copy(), dst=table[:, 1].copy(), lhs=table[:, 2].copy(),
                   rhs=table[:, 3].copy(),
                   const_reg=np.array([r for r, _ in constants.values()], dtype=np.int64),
                   const_val=np.array([v for _, v in constants.values()], dtype=np.float64),
                   registers=max(top, 1),
                   results=np.array([[where(c) for c in r] for r in results],
                                    dtype=np.int64).reshape(-1, 3),
                   checked=np.array([[not isinstance(c, Const) for c in r] for r in results],
                                    dtype=np.bool_).reshape(-1, 3),
                   errors=np.array([where(e) for e in errors], dtype=np.int64))

    @property
    def block(self) -> int:
        """Configurations a block of the compiled kernel takes (its registers in L2 cache)."""
        fit = 32768 // max(self.registers, 1)
        return int(min(1024, max(16, 1 << max(fit.bit_length() - 1, 0))))


class CentreTrace:
    """The platform centres of a robot's distinct sub-mechanism groups, compiled.

    Parameters
    ----------
    plans : sequence of ICRPlan
        One plan per distinct centre.
    a, b : str or int
        The two links whose centre is wanted (the ground and the platform).
    frame : Frame
        The robot's own frame (one configuration): coordinates are shifted and scaled into it
        before the arithmetic, so that the error estimates are relative to the robot's size
        and the centres come out in the frame every measure is taken in.

    Raises
    ------
    ValueError
        If a plan needs velocity analysis for a step (it then has no compiled form).

    Notes
    -----
    ``kernel(points, axes)`` returns the centres ``(N, G, 3)`` as unit homogeneous vectors in
    the frame, and a mask of the configurations the general path must redo: those where a
    centre's error estimate (rounding propagated through every line and meet, as the general
    path does) passes :data:`~icrgraph.icr.BOUND`, or is not a number. Its inputs are never
    written.

    Examples
    --------
    >>> import icrgraph
    >>> icrgraph.Robot.of(icrgraph.load("baron2018-rpr")).trace.groups
    3
    """

    def __init__(self, plans: Sequence[Steps], a: str | int, b: str | int,
                 frame: Frame, *, every: bool = False) -> None:
        m = plans[0].chain.mechanism
        self.joints = len(m.joints)
        self.centre = np.array(frame.centre[0])
        self.scale = float(frame.scale[0])
        self.slides = any(KINDS[j.type].axis for j in m.joints)
        t = _Tracer()
        inputs = [t.new() for _ in range(4 * self.joints)]   # x, y, ux, uy of every joint
        x, y = inputs[: self.joints], inputs[self.joints: 2 * self.joints]
        ux, uy = inputs[2 * self.joints: 3 * self.joints], inputs[3 * self.joints:]
        one, zero = Const(1.0), Const(0.0)
        rounding = Const(SAFETY * EPS)
        results: list[Vector] = []
        errors: list[Operand] = []
        nan = Const(math.nan)
        for plan in plans:
            chain = plan.chain
            # with ``every``, each body pair's centre of the (one) plan, in the chain's order
            keys = list(chain.body_pairs) if every else [chain.pair_of(a, b)]
            wanted = [k for k in keys if k not in plan.rest]
            value: dict[tuple[int, int], tuple] = {}   # pair -> (vector, its norm, error)
            for step in (plan.needed_for(wanted).steps if wanted else ()):
                if step.method is How.JOINT:
                    pair = chain.pairs[step.joint]
                    if pair.ratio is not None:   # a contact, where its centres put it
                        c1, c2 = pair.pins
                        r = Const(pair.ratio)
                        vector = (t.add(x[c1], t.mul(r, t.sub(x[c2], x[c1]))),
                                  t.add(y[c1], t.mul(r, t.sub(y[c2], y[c1]))), one)
                    elif pair.joint_kind.centre == "point":
                        vector = (x[pair.pin], y[pair.pin], one)
                    elif pair.axis_pins is not None:
                        s, e = pair.axis_pins
                        vector = (t.sub(y[s], y[e]), t.sub(x[e], x[s]), zero)
                    else:
                        j = pair.slide_axis
                        vector = (t.sub(zero, uy[j]), ux[j], zero)
                    value[step.pair] = (vector, t.sqrt(t.norm2(vector)), rounding)
                    continue
                if step.method is How.SAME:
                    value[step.pair] = value[step.twin]
                    continue
                if step.method is not How.KENNEDY:
                    raise ArgumentError(f"a plan with {step.method} steps has no compiled form")
                i, j = step.pair
                lines = []
                for k in step.lines[:2]:
                    pair = chain.pairs[k]
                    how, p, u = pair.joint_kind.line(pair)
                    if how == "join":   # through two input points: as a line of two pins
                        ends = [(x[e], y[e], one) for e in (p, u)]
                        line = t.cross(*ends)
                        norm = t.sqrt(t.norm2(line))
                        pn, qn = (t.sqrt(t.norm2(e)) for e in ends)
                        lines.append((line, norm, t.add(t.mul(t.add(rounding, rounding),
                                                              t.mul(pn, qn)),
                                                        t.mul(rounding, norm))))
                        continue
                    # the normal through the pin: u x + v y = u px + v py
                    line = (ux[u], uy[u],
                            t.sub(zero, t.add(t.mul(x[p], ux[u]), t.mul(y[p], uy[u]))))
                    norm = t.sqrt(t.norm2(line))
                    lines.append((line, norm, t.mul(rounding, norm)))
                for k in step.via[:max(0, 2 - len(lines))]:
                    (p, pn, pe), (q, qn, qe) = value[ordered_pair(i, k)], value[ordered_pair(k, j)]
                    line = t.cross(p, q)
                    norm = t.sqrt(t.norm2(line))
                    # The line's error is the ends' errors over the sine of their angle,
                    # (pe + qe) pn qn / norm, plus its own rounding: kept multiplied by the
                    # line's norm, so that the one division is the meet's below.
                    lines.append((line, norm, t.add(t.mul(t.add(pe, qe), t.mul(pn, qn)),
                                                    t.mul(rounding, norm))))
                (l1, n1, e1), (l2, n2, e2) = lines
                meet = t.cross(l1, l2)
                inverse = t.div(one, t.sqrt(t.norm2(meet)))
                # (e1 / n1 + e2 / n2) over the meet's sine |meet| / (n1 n2), and its rounding
                estimate = t.add(t.mul(t.add(t.mul(e1, n2), t.mul(e2, n1)), inverse), rounding)
                unit_meet = tuple(t.mul(c, inverse) for c in meet)
                value[step.pair] = (unit_meet, one, estimate)
            for key in keys:
                if key not in value:   # two bodies at relative rest: no centre
                    results.append((nan, nan, nan))
                    errors.append(Const(0.0))
                    continue
                vector, norm, estimate = value[key]
                results.append((t.div(vector[0], norm), t.div(vector[1], norm),
                                t.div(vector[2], norm)))
                errors.append(estimate)
        self.ops = tuple(t.ops)
        self.registers = t.count
        self.results = tuple(results)
        self.errors = tuple(errors)
        self.program = Program.assemble(self.ops, 4 * self.joints, self.results, self.errors)
        #: The error estimate above which a configuration is redone by the general path.
        self.bound = BOUND

    @property
    def groups(self) -> int:
        """The number of centres computed."""
        return len(self.results)

    def _run(self, registers: list[Any], size: int, bound: float
             ) -> tuple[list[tuple[Array, ...]], Bools]:
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            for op, dst, a, b in self.ops:
                left = a.value if isinstance(a, Const) else registers[a]
                if op == "neg":
                    registers[dst] = -left
                    continue
                if op == "sqrt":
                    registers[dst] = np.sqrt(left)
                    continue
                right = b.value if isinstance(b, Const) else registers[b]  # type: ignore[index]  # b is set: neg, sqrt went above
                if op == "mul":
                    registers[dst] = left * right
                elif op == "sub":
                    registers[dst] = left - right
                elif op == "div":
                    registers[dst] = left / right
                else:
                    registers[dst] = left + right

        def get(c: Operand) -> Array:
            value = c.value if isinstance(c, Const) else registers[c]
            return np.broadcast_to(value, (size,))

        bad: Bools = np.zeros(size, dtype=bool)
        for estimate in self.errors:   # above the bound, or not a number: the general path
            bad |= ~(get(estimate) <= bound)
        return [tuple(get(c) for c in r) for r in self.results], bad

    def __call__(self, points: Array, axes: Array | None = None,
                 chunk: int = 4096, *, bound: float | None = None
                 ) -> tuple[Array, npt.NDArray[np.bool_]]:
        """Compute centres and the redo mask of configurations ``points`` ``(N, joints, 2)``.

        Centres ``(N, G, 3)`` (unit homogeneous, in the frame) and the redo mask ``(N,)``, with
        slide directions ``axes``; a row is redone where an estimate passes ``bound`` (default
        :attr:`bound`).
        """
        points = np.asarray(points, dtype=np.float64)
        n, groups = len(points), len(self.results)
        centres = np.empty((n, groups, 3))
        redo = np.zeros(n, dtype=bool)
        shift = np.tile(self.centre, self.joints)[:, None]
        for start in range(0, n, chunk):
            stop = min(n, start + chunk)
            size = stop - start
            # The chunk to coordinates-first layout (small enough to stay in cache), shifted
            # and scaled, in a new array: each coordinate is then one contiguous row.
            rows = (points[start:stop].reshape(size, 2 * self.joints).T - shift) / self.scale
            registers: list[Any] = [None] * self.registers   # arrays, once written
            registers[: self.joints] = rows[0::2]
            registers[self.joints: 2 * self.joints] = rows[1::2]
            if self.slides and axes is not None:
                turned = np.array(axes[start:stop], dtype=float).reshape(
                    size, 2 * self.joints).T
                registers[2 * self.joints: 3 * self.joints] = turned[0::2]
                registers[3 * self.joints: 4 * self.joints] = turned[1::2]
            outputs, bad = self._run(registers, size, self.bound if bound is None else bound)
            block = centres[start:stop]
            for g, output in enumerate(outputs):
                block[:, g] = np.stack(output, axis=-1)
            bad |= ~np.isfinite(block).all(axis=(1, 2))
            redo[start:stop] = bad
        return centres, redo
