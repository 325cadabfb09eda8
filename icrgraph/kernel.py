"""A fast path for many configurations: plans compiled to straight-line array code.

The plans of a robot's distinct platform centres (each cut to the steps it needs) are traced
once into one list of multiplications and subtractions on coordinate arrays: constants of
primary centres (``w = 1`` for a pin, ``w = 0`` for a slide) are folded away, and a line or
meet shared by several centres is computed once. Running the list on chunks of a few
thousand configurations keeps every array in cache. The centres come out homogeneous, so a
centre at infinity needs no special case; each Kennedy step also yields a degeneracy test,
and the configurations that fail one are flagged for the general path, which has the
alternatives.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .geometry import Frame
from .icr import DEGENERATE, ICRPlan, ordered_pair

__all__ = ["CentreKernel"]

Array = npt.NDArray[np.float64]


@dataclass(frozen=True)
class _Const:
    value: float


class _Tracer:
    """Records operations on registers, folding constants and sharing repeated work."""

    def __init__(self) -> None:
        self.ops: list[tuple[str, int, object, object]] = []
        self.count = 0
        self.seen: dict[tuple[str, object, object], int] = {}

    def new(self) -> int:
        self.count += 1
        return self.count - 1

    def _emit(self, op: str, a: object, b: object) -> int:
        if op in ("mul", "add") and repr(a) > repr(b):
            a, b = b, a   # commutative: one key for both orders
        key = (op, a, b)
        if key not in self.seen:
            out = self.new()
            self.ops.append((op, out, a, b))
            self.seen[key] = out
        return self.seen[key]

    def mul(self, a: object, b: object) -> object:
        if isinstance(a, _Const) and isinstance(b, _Const):
            return _Const(a.value * b.value)
        for x, y in ((a, b), (b, a)):
            if isinstance(x, _Const):
                if x.value == 0.0:
                    return _Const(0.0)
                if x.value == 1.0:
                    return y
        return self._emit("mul", a, b)

    def sub(self, a: object, b: object) -> object:
        if isinstance(a, _Const) and isinstance(b, _Const):
            return _Const(a.value - b.value)
        if isinstance(b, _Const) and b.value == 0.0:
            return a
        if isinstance(a, _Const) and a.value == 0.0:
            return self._emit("neg", b, None)
        return self._emit("sub", a, b)

    def add(self, a: object, b: object) -> object:
        if isinstance(a, _Const) and a.value == 0.0:
            return b
        if isinstance(b, _Const) and b.value == 0.0:
            return a
        return self._emit("add", a, b)

    def cross(self, p: tuple, q: tuple) -> tuple:
        return (self.sub(self.mul(p[1], q[2]), self.mul(p[2], q[1])),
                self.sub(self.mul(p[2], q[0]), self.mul(p[0], q[2])),
                self.sub(self.mul(p[0], q[1]), self.mul(p[1], q[0])))

    def norm2(self, p: tuple) -> object:
        return self.add(self.add(self.mul(p[0], p[0]), self.mul(p[1], p[1])),
                        self.mul(p[2], p[2]))


def _primary(point: tuple) -> bool:
    """A pin of the input: ``(x, y, 1)`` with x and y input registers."""
    return isinstance(point[2], _Const) and point[2].value == 1.0


class CentreKernel:
    """The platform centres of a robot's distinct sub-mechanism groups, compiled.

    Parameters
    ----------
    plans : sequence of ICRPlan
        One plan per distinct centre.
    a, b : str or int
        The two links whose centre is wanted (the ground and the platform).
    frame : Frame
        The robot's own frame (one configuration): coordinates are shifted and scaled into it
        before the arithmetic, so that the degeneracy tests are relative to the robot's size
        and the centres come out in the frame every measure is taken in.

    Raises
    ------
    ValueError
        If a plan needs velocity analysis for a step (it then has no compiled form).

    Notes
    -----
    ``kernel(points, axes)`` returns the centres ``(N, G, 3)`` as unit homogeneous vectors in
    the frame, and a mask of the configurations the general path must redo (a degenerate
    Kennedy step, a centre that vanished or overflowed). Its inputs are never written.
    """

    def __init__(self, plans: Sequence[ICRPlan], a: str | int, b: str | int,
                 frame: Frame) -> None:
        m = plans[0].chain.mechanism
        self.joints = len(m.joints)
        self.centre = np.array(frame.centre[0])
        self.scale = float(frame.scale[0])
        self.slides = any(j.type == "P" for j in m.joints)
        t = _Tracer()
        inputs = [t.new() for _ in range(4 * self.joints)]   # x, y, ux, uy of every joint
        x, y = inputs[: self.joints], inputs[self.joints: 2 * self.joints]
        ux, uy = inputs[2 * self.joints: 3 * self.joints], inputs[3 * self.joints:]
        one, zero = _Const(1.0), _Const(0.0)
        results, checks = [], []
        for plan in plans:
            chain = plan.chain
            key = chain.pair_of(a, b)
            value: dict[tuple[int, int], tuple] = {}
            for step in plan.needed_for([key]).steps:
                if step.method == "joint":
                    pair = chain.pairs[step.source]
                    if pair.kind == "R":
                        value[step.pair] = (x[pair.point], y[pair.point], one)
                    elif pair.axis_pins is not None:
                        s, e = pair.axis_pins
                        value[step.pair] = (t.sub(y[s], y[e]), t.sub(x[e], x[s]), zero)
                    else:
                        j = pair.axis_joint
                        value[step.pair] = (t.sub(zero, uy[j]), ux[j], zero)
                    continue
                if step.method == "same":
                    value[step.pair] = value[step.same]
                    continue
                if step.method != "kennedy":
                    raise ValueError(f"a plan with {step.method} steps has no compiled form")
                i, j = step.pair
                ends = [(value[ordered_pair(i, k)], value[ordered_pair(k, j)])
                        for k in step.via[:2]]
                lines = [t.cross(p, q) for p, q in ends]
                meet = t.cross(*lines)
                norms = [t.norm2(line) for line in lines]
                # Coordinates are of size about 1 here, so a line through two points that
                # nearly coincide has a small norm; two nearly coincident lines, a small meet.
                # Two pins of one link are apart (the file is checked), so a line through two
                # joints needs no test.
                for (p, q), norm in zip(ends, norms, strict=True):
                    if not (_primary(p) and _primary(q)):
                        checks.append((norm, one))
                checks.append((t.norm2(meet), t.mul(norms[0], norms[1])))
                value[step.pair] = meet
            results.append(value[key])
        self.ops = tuple(t.ops)
        self.registers = t.count
        self.results = tuple(results)
        self.checks = tuple(dict.fromkeys(checks))

    @property
    def groups(self) -> int:
        """The number of centres computed."""
        return len(self.results)

    def _run(self, registers: list[object], size: int) -> tuple[list[tuple[Array, ...]], Array]:
        for op, dst, a, b in self.ops:
            left = a.value if isinstance(a, _Const) else registers[a]
            if op == "neg":
                registers[dst] = -left
                continue
            right = b.value if isinstance(b, _Const) else registers[b]
            if op == "mul":
                registers[dst] = left * right
            elif op == "sub":
                registers[dst] = left - right
            else:
                registers[dst] = left + right

        def get(c: object) -> Array:
            value = c.value if isinstance(c, _Const) else registers[c]
            return np.broadcast_to(value, (size,))

        bad = np.zeros(size, dtype=bool)
        limit = DEGENERATE * DEGENERATE
        with np.errstate(invalid="ignore"):
            for num, den in self.checks:
                bad |= ~(get(num) > limit * get(den))
        return [tuple(get(c) for c in r) for r in self.results], bad

    def __call__(self, points: Array, axes: Array | None = None,
                 chunk: int = 4096) -> tuple[Array, npt.NDArray[np.bool_]]:
        """Centres ``(N, G, 3)`` (unit homogeneous, in the frame) and the redo mask ``(N,)``
        of the configurations ``points`` ``(N, joints, 2)`` with slide directions ``axes``."""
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
            registers: list[object] = [None] * self.registers
            registers[: self.joints] = rows[0::2]
            registers[self.joints: 2 * self.joints] = rows[1::2]
            if self.slides and axes is not None:
                turned = np.array(axes[start:stop], dtype=float).reshape(
                    size, 2 * self.joints).T
                registers[2 * self.joints: 3 * self.joints] = turned[0::2]
                registers[3 * self.joints: 4 * self.joints] = turned[1::2]
            outputs, bad = self._run(registers, size)
            block = centres[start:stop]
            for g, output in enumerate(outputs):
                block[:, g] = np.stack(output, axis=-1)
            with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
                norm = np.sqrt(np.einsum("ngi,ngi->ng", block, block))
                block /= norm[..., None]
            bad |= ~(np.isfinite(norm) & (norm > 0)).all(axis=-1)
            redo[start:stop] = bad
        return centres, redo
