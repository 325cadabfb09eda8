"""Input–output singularities against the law of cosines and line meets written here."""

from __future__ import annotations

import json
import math

import numpy as np

import icrgraph
from icrgraph.analysis._transmission import io_singularities
from icrgraph.cli import main


def _lengths(m):
    p = {j.name: np.array(j.at) for j in m.joints}
    dist = lambda a, b: float(np.linalg.norm(p[a] - p[b]))   # noqa: E731
    return dist("O2", "O4"), dist("O2", "A"), dist("A", "B"), dist("O4", "B"), p


def _meet(p1, p2, q1, q2):
    h = np.cross(np.cross([*p1, 1.0], [*p2, 1.0]), np.cross([*q1, 1.0], [*q2, 1.0]))
    return h[:2] / h[2]


def test_four_bar_toggles_are_where_the_law_of_cosines_puts_them():
    m = icrgraph.load("fourbar")
    ground, crank, coupler, rocker, _ = _lengths(m)
    # crank and coupler in line: |O2 B| = coupler + crank (extended) or coupler - crank
    # (folded); the angle of B seen from O2 (O4 on the x axis) by the law of cosines
    extended = math.acos((ground ** 2 + (coupler + crank) ** 2 - rocker ** 2)
                         / (2 * ground * (coupler + crank)))
    folded = math.acos((ground ** 2 + (coupler - crank) ** 2 - rocker ** 2)
                       / (2 * ground * (coupler - crank)))
    expected = sorted([math.degrees(extended) % 360, (180 + math.degrees(folded)) % 360])
    found = [s for s in io_singularities(m) if s.kind == "output locked"]
    assert len(found) == 2
    got = sorted(math.degrees(s.input_value) % 360 for s in found)
    np.testing.assert_allclose(got, expected, atol=1e-7)
    for s in found:
        j = {joint.name: s.points[m.joint_index(joint.name)] for joint in m.joints}
        # ICR(2,4): the meet of the ground line O2-O4 and the coupler line A-B, here
        centre = _meet(j["O2"], j["O4"], j["A"], j["B"])
        assert np.linalg.norm(centre - j["O2"]) < 1e-7 * m.size
        assert s.centres == "ICR(2,4) at ICR(1,2)" and s.gap < 1e-7 * m.size


def test_which_driver_makes_which_configuration_singular():
    # The same two configurations: for the crank as input the rocker locks there; for the
    # rocker as input they are where it stalls (it is at the end of its swing).
    m = icrgraph.load("fourbar")
    locks = io_singularities(m, input="O2", output="O4")
    stalls = io_singularities(m, input="O4", output="O2")
    assert {s.kind for s in locks} == {"output locked"}
    assert {s.kind for s in stalls} == {"input stalls"}
    a = sorted(round(s.output_value, 9) for s in locks)
    b = sorted(round(s.input_value, 9) for s in stalls)
    np.testing.assert_allclose(a, b, atol=1e-8)


def test_slider_crank_dead_centres():
    # An in-line slider-crank locks its slider at the two dead centres, crank 0 and 180 deg.
    m = icrgraph.load("slider-crank")
    got = sorted(round(math.degrees(s.input_value) % 360, 6) % 360
                 for s in io_singularities(m))
    assert got == [0.0, 180.0]


def test_toggles_command(capsys):
    assert main(["toggles", "fourbar"]) == 0
    out = capsys.readouterr().out
    assert "output locked" in out and "ICR(2,4) at ICR(1,2)" in out
    assert main(["toggles", "fourbar", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert len(data["singularities"]) == 2
    assert main(["toggles", "fourbar", "--input", "Q"]) == 2
    assert main(["toggles", "baron2018-rpr"]) == 2


def test_toggles_are_drawn(tmp_path, capsys):
    path = tmp_path / "toggles.png"
    assert main(["toggles", "fourbar", "--plot", str(path)]) == 0
    assert path.stat().st_size > 1000
    assert main(["toggles", "fourbar", "--plot", str(path)]) == 2   # exists: kept
    assert "exists" in capsys.readouterr().err
