"""The joint variables, one class per kind, against the joints' positions and finite differences.

The oracle is the placed joints (``PositionModel.points``): a length is the distance between its
pins, an angle turns with the links' directions between their pins, a slide moves with its pin
along the guide's axis. Each kind's Jacobian is checked against central differences.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import icrgraph
from icrgraph.kinematics import Angle, Length, Parameter, PositionModel, Slide, State

# The bundled files that hold the three kinds between them.
NAMES = ["baron2018-rpr", "slider-crank", "3prrr", "inverted-slider-crank", "3rpr"]


def _model(name: str) -> PositionModel:
    """The file's position model with its inputs among the unknowns (every variable moves)."""
    return PositionModel(icrgraph.load(name), driven=True)


def _moved(model: PositionModel, seed: int) -> State:
    """The file's configuration with every unknown moved a little (not assembled: no need)."""
    rng = np.random.default_rng(seed)
    state = model.initial
    return State(state.z + 0.02 * rng.standard_normal(state.z.shape), state.platform)


def _assembled(model: PositionModel) -> State:
    """An assembled configuration near the file's: its first input driven a little."""
    crank = model.actuators[0]
    _, states = model.drive(crank, model.values(model.initial, [crank]) + 0.05)
    return states[-1]


def _direction(points: np.ndarray, m: icrgraph.Mechanism, link: str, joint: str) -> float | None:
    """The direction from ``joint`` to another pin of ``link`` (None for a link with one pin)."""
    here = m.joint_index(joint)
    others = [m.joint_index(p.name) for p in m.pins_of(link) if p.name != joint]
    if not others:
        return None
    d = points[others[0]] - points[here]
    return math.atan2(d[1], d[0])


def _turn(a: float, b: float) -> float:
    return (b - a + math.pi) % (2 * math.pi) - math.pi


@pytest.mark.parametrize("name", NAMES)
def test_each_kind_is_its_class(name):
    m = icrgraph.load(name)
    model = PositionModel(m)
    for p in model.parameters:
        expected = (Length if p.name in {link.name for link in m.links} else
                    {"R": Angle, "P": Slide}[m.joint(p.name).type])
        assert type(p) is expected and Parameter.of(p.holder(m)) == p
        assert p.kind == {Angle: "angle", Slide: "slide", Length: "length"}[expected]


@pytest.mark.parametrize("name", NAMES)
def test_each_value_is_what_the_joints_positions_say(name):
    model = _model(name)
    m = model.mechanism
    first, second = model.initial, _assembled(model)
    pa, pb = model.points(first), model.points(second)
    checked = set()
    for p in model.parameters:
        change = model.value(second, p)[0] - model.value(first, p)[0]
        if isinstance(p, Length):
            a, b = (m.joint_index(q.name) for q in m.pins_of(p.name))
            assert model.value(second, p)[0] == pytest.approx(
                float(np.linalg.norm(pb[b] - pb[a])), rel=1e-12)
        elif isinstance(p, Angle):
            turns = []
            for link in m.joint(p.name).links:
                d1, d2 = _direction(pa, m, link, p.name), _direction(pb, m, link, p.name)
                turns.append(0.0 if link == m.ground else None if d1 is None else _turn(d1, d2))
            if None in turns:
                continue
            assert _turn(0.0, change) == pytest.approx(turns[1] - turns[0], abs=1e-12)
        else:
            guide, _ = m.joint(p.name).links
            if guide != m.ground:
                continue
            j = m.joint_index(p.name)
            axis = np.asarray(m.axes[j]) / np.linalg.norm(m.axes[j])
            assert change == pytest.approx(float((pb[j] - pa[j]) @ axis), abs=1e-12 * m.size)
        checked.add(type(p))
    assert checked   # the file gave the test something to check


@pytest.mark.parametrize("name", NAMES)
def test_each_kinds_jacobian_is_its_values_central_difference(name):
    model = _model(name)
    state = _moved(model, 2)
    h = 1e-6
    for p in model.parameters:
        _, jac = model.value(state, p)
        numeric = np.empty_like(jac)
        for k in range(len(state.z)):
            step = np.zeros_like(state.z)
            step[k] = h
            up = model.value(State(state.z + step, state.platform), p)[0]
            down = model.value(State(state.z - step, state.platform), p)[0]
            numeric[k] = _turn(0.0, up - down) / (2 * h) if p.angular else (up - down) / (2 * h)
        assert np.allclose(jac, numeric, atol=1e-6 * max(1.0, float(np.abs(numeric).max()))), p


def test_no_layer_branches_on_a_variables_kind():
    import ast
    from pathlib import Path

    words = {"angle", "slide", "length"}
    found = []
    for path in Path(icrgraph.__file__).resolve().parent.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Compare) and isinstance(node.left, ast.Attribute) \
                    and node.left.attr == "kind" and any(
                        isinstance(c, ast.Constant) and c.value in words
                        for c in node.comparators):
                found.append(f"{path.name}:{node.lineno}")
    assert not found   # each kind's formula is a method of its class (kinematics._parameters)


@pytest.mark.parametrize("name", ["baron2018-rpr", "3prrr", "4rpr"])
@pytest.mark.parametrize("method", ["direct", "nullspace"])
def test_each_kinds_rate_in_the_velocity_jacobian_is_the_motions_difference(name, method):
    # q̇ = J ẋ against the actuators' change over a small motion of platform and redundancy,
    # solved by the position model; the rows are lengths, slides and angles (times L)
    from icrgraph.kinematics import velocity_jacobian

    m = icrgraph.load(name)
    model = PositionModel(m)
    state = model.initial
    pose = model.platform_pose(state)
    redundant = model.values(state, model.redundant)
    pins = [m.joint_index(p.name) for p in m.pins_of(m.platform)]
    length = 2.0   # any L: it scales the angular entries on both sides
    rng = np.random.default_rng(5)
    direction = rng.standard_normal(3 + len(redundant))
    h = 1e-6

    def moved(sign: float) -> State:
        d = sign * h * direction
        moved = pose + np.r_[d[:2] * m.size, d[2]]
        return model.solve(redundant + d[3:] * m.size, pose=list(moved))

    up, down = moved(1.0), moved(-1.0)
    dq = model.actuator_values(up) - model.actuator_values(down)
    dq = np.array([_turn(0.0, v) if p.angular else v
                   for p, v in zip(model.actuators, dq, strict=True)])
    scale = np.array([length if p.angular else 1.0 for p in model.actuators])
    centre = [model.points(s)[pins].mean(axis=0) for s in (up, down)]
    turn = model.platform_pose(up)[2] - model.platform_pose(down)[2]
    dr = model.values(up, model.redundant) - model.values(down, model.redundant)
    dx = np.r_[centre[0] - centre[1], length * turn,
               [length * v if p.angular else v for p, v in zip(model.redundant, dr, strict=True)]]
    jac = velocity_jacobian(m, model.points(state), model.axes(state),
                            redundant=model.redundant, length=length, method=method,
                            backend="numpy")
    assert np.allclose(jac @ dx, scale * dq, atol=1e-6 * np.abs(dq).max())
