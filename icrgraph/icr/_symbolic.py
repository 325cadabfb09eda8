"""The closed forms of a plan: its steps as sympy expressions, and written out as equations.

The symbolic walk over an ICR plan's steps (:class:`~icrgraph.icr.ICRPlan`): the same
constructions as the numeric one (``_numeric``), in the joint coordinates' symbols
(:attr:`ICRPlan.symbols`), each line and meet also evaluated at a generic point of the
coordinates so that two lines that are one line whatever the configuration are never met.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from icrgraph._types import Array
from icrgraph.icr._steps import How, Step, Steps, depended_on, ordered_pair

__all__ = ["Line", "choices", "derivation", "given_line", "joint_form", "symbolic"]


def derivation(plan: Any, a: str | int, b: str | int, latex: bool = False
               ) -> list[tuple[str, str]]:
    """Return the steps to ICR(a, b), each centre named (see :meth:`ICRPlan.derivation`)."""
    from icrgraph._report import latex_text

    key = plan.chain.pair_of(a, b)
    times = r" \times " if latex else " × "
    # every name from the file, in LaTeX, as text (a name may hold any character)
    label = latex_text if latex else str
    joints = [label(joint.name) for joint in plan.chain.mechanism.joints]
    sources = [label(pair.source) for pair in plan.chain.pairs]

    def name(pair: tuple[int, int]) -> str:
        i, j = (label(plan.chain.bodies[k]) for k in pair)
        return rf"\mathrm{{ICR}}(\text{{{i}}},\text{{{j}}})" if latex else f"ICR({i},{j})"

    def symbol(letter: str, joint: str) -> str:
        return rf"{letter}_{{\text{{{joint}}}}}" if latex else f"{letter}_{joint}"

    chosen = choices(plan)
    # the centres the two lines chosen for each meet depend on
    used = depended_on(plan.steps, [key], lambda step: [
        k for kind, k in chosen.get(step.pair, ()) if kind == "via"])
    out = []
    for step in plan.steps:
        if step.pair not in used:
            continue
        if step.method is How.JOINT:
            pair = plan.chain.pairs[step.joint]
            source = sources[step.joint]
            if pair.ratio is not None:
                c1, c2 = (joints[k] for k in pair.pins)
                r = f"{pair.fraction:.6g}"
                text = (f"{c1} + {r} ({c2} - {c1}): the contact of {source}, on the "
                        "line of its profiles' centres")
            elif pair.joint_kind.centre == "point":
                pin = joints[pair.pin]
                text = f"({symbol('x', pin)}, {symbol('y', pin)}, 1): the pin {pin}"
            elif pair.axis_pins is not None:
                s1, s2 = (joints[k] for k in pair.pins)
                text = (f"the direction normal to {s1}{s2} (at infinity): "
                        f"({symbol('y', s1)} - {symbol('y', s2)}, "
                        f"{symbol('x', s2)} - {symbol('x', s1)}, 0)")
            else:
                slide = joints[pair.slide_axis]
                text = (f"(-{symbol('v', slide)}, {symbol('u', slide)}, 0): the direction "
                        f"normal to the slide {slide} (at infinity)")
        elif step.method is How.KENNEDY and step.pair not in chosen:
            text = ("no closed form: every construction passes through a centre closure does "
                    "not reach, or meets two lines that are one line")
        elif step.method is How.KENNEDY:
            i, j = step.pair
            pairs = chosen[step.pair]
            text = times.join(f"n_{sources[k]}" if kind == "given" else
                              f"({name(ordered_pair(i, k))}{times}{name(ordered_pair(k, j))})"
                              for kind, k in pairs)
            for k in (k for kind, k in pairs if kind == "given"):   # the given line, first
                pair = plan.chain.pairs[k]
                how, p, q = pair.joint_kind.line(pair)
                pin, other = joints[p], joints[q]
                if how == "normal":
                    given = (f"({symbol('u', other)}, {symbol('v', other)}, "
                            f"-{symbol('u', other)} {symbol('x', pin)} - "
                            f"{symbol('v', other)} {symbol('y', pin)}): the normal to "
                            f"{sources[k]}'s slot or face through {pin}")
                else:
                    given = (f"({symbol('x', pin)}, {symbol('y', pin)}, 1){times}"
                            f"({symbol('x', other)}, {symbol('y', other)}, 1): the common "
                            f"normal of {sources[k]}, through {pin} and {other}")
                out.append((f"n_{sources[k]}", given))
        elif step.method is How.SAME:
            text = f"{name(step.twin)} (the two bodies at relative rest share it)"
        else:
            text = "from velocity analysis (closure stalls here)"
        out.append((name(step.pair), text))
    return out


#: A line a Kennedy step meets: ("given", k), the line chain pair k's joint gives (a slot's
#: normal through its pin), or ("via", k), the line through the centres with third body k.
Line = tuple[str, int]


def choices(plan: Any) -> dict[tuple[int, int], tuple[Line, Line]]:
    """Choose the two lines each Kennedy step meets, best first, that are never one line.

    Each line and meet is evaluated at a generic point of the coordinates (a random value for
    each symbol: no coincidence there is a property of the geometry); two lines that always
    coincide meet there in the zero vector. A step no such pair reaches is left out, and so
    are the steps that need it.
    """
    s = plan.symbols
    rng = np.random.default_rng(20180627)
    point = {symbol: float(v) for symbol, v in zip(
        s.values(), rng.uniform(-1.0, 1.0, len(s)), strict=True)}

    def numeric(vector: Any) -> Array:
        found = np.array([float(c.xreplace(point)) for c in vector], dtype=np.float64)
        return found / max(float(np.linalg.norm(found)), 1e-300)

    at: dict[tuple[int, int], Array] = {}   # each centre at the generic point, unit
    out: dict[tuple[int, int], tuple[Line, Line]] = {}
    for step in plan.steps:
        if step.method is How.JOINT:
            at[step.pair] = numeric(joint_form(plan, step, s))
        elif step.method is How.KENNEDY:
            i, j = step.pair
            lines: list[tuple[Line, Array]] = [(("given", k), numeric(given_line(plan, k, s)))
                                               for k in step.lines]
            for k in step.via:
                a, b = ordered_pair(i, k), ordered_pair(k, j)
                if a in at and b in at:
                    joined = np.cross(at[a], at[b])
                    if np.linalg.norm(joined) > _GENERIC:   # two centres apart: a line
                        lines.append((("via", k), joined / np.linalg.norm(joined)))
            meet = _first_meet(lines)
            if meet is not None:
                first, second, at[step.pair] = meet
                out[step.pair] = (first, second)
        elif step.method is How.SAME and step.same in at:
            at[step.pair] = at[step.twin]
    return out


def symbolic(plan: Any) -> dict[tuple[int, int], Any]:
    """Return sympy 3-vectors of every centre closure reaches (see :meth:`ICRPlan.symbolic`)."""
    s = plan.symbols
    chosen = choices(plan)
    h: dict[tuple[int, int], Any] = {}
    for step in plan.steps:
        if step.method is How.JOINT:
            h[step.pair] = joint_form(plan, step, s)
        elif step.method is How.KENNEDY and step.pair in chosen:
            i, j = step.pair
            l1, l2 = (given_line(plan, k, s) if kind == "given"
                      else h[ordered_pair(i, k)].cross(h[ordered_pair(k, j)])
                      for kind, k in chosen[step.pair])
            h[step.pair] = l1.cross(l2)
        elif step.method is How.SAME and step.same in h:
            h[step.pair] = h[step.twin]
    return h


def given_line(plan: Any, k: int, s: dict[str, Any]) -> Any:
    """Return the sympy line chain pair ``k``'s joint gives (its kind's ``line``)."""
    import sympy

    joints = plan.chain.mechanism.joints
    pair = plan.chain.pairs[k]
    how, p, q = pair.joint_kind.line(pair)
    name, other = joints[p].name, joints[q].name
    if how == "normal":   # u (x - x_pin) + v (y - y_pin) = 0
        u, v = s[f"u_{other}"], s[f"v_{other}"]
        return sympy.Matrix([u, v, -u * s[f"x_{name}"] - v * s[f"y_{name}"]])
    return sympy.Matrix([s[f"x_{name}"], s[f"y_{name}"], 1]).cross(
        sympy.Matrix([s[f"x_{other}"], s[f"y_{other}"], 1]))


def joint_form(plan: Steps, step: Step, s: dict[str, Any]) -> Any:
    """Return the sympy 3-vector of the centre a joint gives (a pin, a contact, a slide)."""
    import sympy

    joints = plan.chain.mechanism.joints
    pair = plan.chain.pairs[step.joint]
    if pair.ratio is not None:   # a contact: on its centres' line, at the ratio
        a, b = (joints[p].name for p in pair.pins)
        r = sympy.nsimplify(pair.fraction)
        return sympy.Matrix([s[f"x_{a}"] + r * (s[f"x_{b}"] - s[f"x_{a}"]),
                             s[f"y_{a}"] + r * (s[f"y_{b}"] - s[f"y_{a}"]), 1])
    if pair.joint_kind.centre == "point":
        name = joints[pair.pin].name
        return sympy.Matrix([s[f"x_{name}"], s[f"y_{name}"], 1])
    if pair.axis_pins is not None:
        a, b = (joints[p].name for p in pair.pins)
        return sympy.Matrix([-(s[f"y_{b}"] - s[f"y_{a}"]), s[f"x_{b}"] - s[f"x_{a}"], 0])
    name = joints[pair.slide_axis].name
    return sympy.Matrix([-s[f"v_{name}"], s[f"u_{name}"], 0])


#: Below this, two unit vectors at the generic point are the same (their cross product's norm):
#: an identity of the construction, not of a configuration.
_GENERIC = 1e-8


def _first_meet(lines: list[tuple[Line, Array]]) -> tuple[Line, Line, Array] | None:
    """Return the first two of ``lines`` (best first) not one line at the generic point."""
    for first in range(len(lines)):
        for second in range(first + 1, len(lines)):
            where = np.cross(lines[first][1], lines[second][1])
            norm = float(np.linalg.norm(where))
            if norm > _GENERIC:
                return lines[first][0], lines[second][0], where / norm
    return None
