"""The paper's section 4: S, Q and R of the robot's sub-mechanisms, numerically and in
closed form (equations 2-4), against computations written independently in the tests."""

from __future__ import annotations

import numpy as np
import pytest
import sympy
from conftest import PAPER_JOINTS, paper_s_q_r

from icrgraph.icr._plan import icr_plan
from icrgraph.icr._solve import closed_form, instant_centres

P = PAPER_JOINTS


def test_paper_s_q_r_to_printed_precision(robot):
    s = instant_centres(robot, without=[5]).xy(1, 7)
    sm_b = instant_centres(robot, without=[4])
    q, r = sm_b.xy(2, 7), sm_b.xy(1, 7)
    # The paper prints two decimals: S = (8, 7.33), Q = (9.26, 6.71), R = (9.33, 8.22).
    np.testing.assert_allclose(s, [8, 7.33], atol=0.005)
    np.testing.assert_allclose(q, [9.26, 6.71], atol=0.005)
    np.testing.assert_allclose(r, [9.33, 8.22], atol=0.005)
    np.testing.assert_allclose(r - s, [1.33, 0.89], atol=0.006)  # the paper's d


def test_paper_s_q_r_full_precision(robot):
    # S: lines along links 3 (P1-P6) and 4 (P2-P7); Q: links 5 (P4-P6) and 6 (P5-P7);
    # R: line P3-Q and link 3 (the paper's section 3).
    s, q, r = paper_s_q_r()
    np.testing.assert_allclose(instant_centres(robot, without=[5]).xy(1, 7), s, rtol=1e-12)
    sm_b = instant_centres(robot, without=[4])
    np.testing.assert_allclose(sm_b.xy(2, 7), q, rtol=1e-12)
    np.testing.assert_allclose(sm_b.xy(1, 7), r, rtol=1e-12)
    # S is exact: (8, 22/3).
    np.testing.assert_allclose(s, [8, 22 / 3], rtol=1e-14)


def test_every_submechanism_sees_s_or_its_own_centre(robot):
    # Removing 6 leaves legs 3 and 4 as in SM-A: ICR(1,7) is S again; so does the four-bar
    # 1-3-7-4 left without {2, 5, 6}.
    s, _, _ = paper_s_q_r()
    for without in ([6], [2, 5, 6]):
        np.testing.assert_allclose(instant_centres(robot, without=without).xy(1, 7), s,
                                   rtol=1e-12)


def _paper_equations():
    x = {n: sympy.Symbol(f"x_{n}", real=True) for n in P}
    y = {n: sympy.Symbol(f"y_{n}", real=True) for n in P}

    def m(a, b):
        return (y[b] - y[a]) / (x[b] - x[a])

    def eq(m_a, m_b, pa, pb):
        # The paper's form: x = (y_b - m_b x_b - y_a + m_a x_a)/(m_a - m_b), y = m_a x + ...
        xs = (pb[1] - m_b * pb[0] - pa[1] + m_a * pa[0]) / (m_a - m_b)
        return xs, m_a * xs + pa[1] - m_a * pa[0]

    s = eq(m("P1", "P6"), m("P2", "P7"), (x["P1"], y["P1"]), (x["P2"], y["P2"]))
    q = eq(m("P4", "P6"), m("P5", "P7"), (x["P4"], y["P4"]), (x["P5"], y["P5"]))
    m3q = (q[1] - y["P3"]) / (q[0] - x["P3"])
    r = eq(m("P1", "P6"), m3q, (x["P1"], y["P1"]), (x["P3"], y["P3"]))
    return s, q, r


@pytest.mark.parametrize(
    ("name", "pair", "without"),
    # R's sympy simplification takes about 20 s: with the long checks (pytest -m slow, CI)
    [("S", (1, 7), [5]), ("Q", (2, 7), [4]),
     pytest.param("R", (1, 7), [4], marks=pytest.mark.slow)],
)
def test_closed_forms_equal_paper_equations_2_to_4(robot, name, pair, without):
    s, q, r = _paper_equations()
    expected = {"S": s, "Q": q, "R": r}[name]
    derived = closed_form(robot, *pair, without=without)
    for got, want in zip(derived, expected, strict=True):
        assert sympy.cancel(sympy.together(got - want)) == 0


def test_closed_form_numbers_match_the_numeric_plan(robot):
    x, y = closed_form(robot, 1, 7, without=[4])
    plan = icr_plan(robot, without=[4])
    values = {plan.symbols[f"x_{k}"]: v[0] for k, v in P.items()}
    values.update({plan.symbols[f"y_{k}"]: v[1] for k, v in P.items()})
    _, _, r = paper_s_q_r()
    assert float(x.subs(values)) == pytest.approx(r[0], rel=1e-12)
    assert float(y.subs(values)) == pytest.approx(r[1], rel=1e-12)


def test_derive_steps_are_the_paper_s_equations(capsys):
    # The steps printed, evaluated here from their text alone (pins, then line meets), give
    # the paper's Q and R (its equations 3 and 4).
    import json
    import re

    from icrgraph.cli import main

    assert main(["derive", "baron2018-rpr", "1,7", "--without", "4", "--steps"]) == 0
    lines = [line for line in capsys.readouterr().out.splitlines() if not line.startswith("#")]
    value = {}
    for line in lines:
        centre, expression = line.split(" = ", 1)
        pin = re.match(r"\(x_(\w+), y_\1, 1\)", expression)
        if pin:
            value[centre] = np.array([*PAPER_JOINTS[pin.group(1)], 1.0])
            continue
        a, b, c, d = re.fullmatch(r"\((\S+) × (\S+)\) × \((\S+) × (\S+)\)", expression).groups()
        point = np.cross(np.cross(value[a], value[b]), np.cross(value[c], value[d]))
        value[centre] = point / point[2]
    _, q, r = paper_s_q_r()
    np.testing.assert_allclose(value["ICR(2,7)"][:2], q, rtol=1e-12)
    np.testing.assert_allclose(value["ICR(1,7)"][:2], r, rtol=1e-12)
    assert main(["derive", "baron2018-rpr", "1,7", "--without", "4", "--steps",
                 "--json"]) == 0
    steps = json.loads(capsys.readouterr().out)["steps"]
    assert steps[-1] == {"centre": "ICR(1,7)",
                         "expression": "(ICR(1,3) × ICR(3,7)) × (ICR(1,2) × ICR(2,7))"}
