"""Centrodes against closed forms written here, and their rolling without slip."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from conftest import four_bar

import icrgraph
from icrgraph.analysis._centrodes import centrode
from icrgraph.cli import main


def _side(u, v):
    return np.sign(u[0] * v[1] - u[1] * v[0])


def _fourbar_coupler_centre(m, crank):
    """ICR(1,3) of the bundled four-bar at crank angle ``crank``: the crank pin by the
    angle, the coupler-rocker pin as the meet of two circles (the file's branch), then the
    meet of the lines O2-A and O4-B."""
    p = {j.name: np.array(j.at) for j in m.joints}
    r2 = np.linalg.norm(p["A"] - p["O2"])
    r3 = np.linalg.norm(p["B"] - p["A"])
    r4 = np.linalg.norm(p["B"] - p["O4"])
    a = p["O2"] + r2 * np.array([math.cos(crank), math.sin(crank)])
    d = p["O4"] - a
    dist = np.linalg.norm(d)
    along = (r3 ** 2 - r4 ** 2 + dist ** 2) / (2 * dist)
    height = math.sqrt(r3 ** 2 - along ** 2)
    e = d / dist
    n = np.array([-e[1], e[0]])
    candidates = [a + along * e + s * height * n for s in (1, -1)]
    side = _side(p["O4"] - p["A"], p["B"] - p["A"])   # the file's branch
    b = next(c for c in candidates if _side(p["O4"] - a, c - a) == side)
    h1 = np.cross(np.append(p["O2"], 1), np.append(a, 1))
    h2 = np.cross(np.append(p["O4"], 1), np.append(b, 1))
    x = np.cross(h1, h2)
    return x[:2] / x[2]


def test_the_fixed_centrode_of_the_coupler_is_the_meet_of_crank_and_rocker():
    m = icrgraph.load("fourbar")
    c = centrode(m, "1", "3", values=np.linspace(40, 80, 9), degrees=True)
    assert len(c.values) == 9 and c.input.name == "O2"
    for value, found in zip(c.values, c.fixed, strict=True):
        np.testing.assert_allclose(found, _fourbar_coupler_centre(m, value),
                                   rtol=0, atol=1e-8 * m.size)
    # the ground is the fixed frame: fixed centrode = where the centre is
    np.testing.assert_allclose(c.fixed, c.world, rtol=0, atol=1e-9 * m.size)


@pytest.mark.parametrize("name", ["fourbar", "slider-crank"])
def test_the_centrodes_roll_without_slipping(name):
    m = icrgraph.load(name)
    c = centrode(m, "1", "3", values=np.linspace(30, 120, 181), degrees=True)
    fixed, moving = c.arc_steps()
    near = np.isfinite(fixed) & np.isfinite(moving) & (np.maximum(fixed, moving) < m.size)
    assert near.mean() > 0.8
    # equal arc lengths at every step (chords differ at the sampling's second order)
    gap = np.abs(fixed - moving)[near]
    assert gap.max() <= 2e-4 * np.maximum(fixed, moving)[near].max() + 1e-9 * m.size
    # and the speeds along them agree
    both = np.isfinite(c.speed_fixed) & (c.speed_fixed < 10 * m.size)
    both[[0, -1]] = False   # one-sided differences at the ends: first order only
    np.testing.assert_allclose(c.speed_fixed[both], c.speed_moving[both], rtol=1e-4)
    # the two touch at the centre: driven to the file's configuration, both are where it is
    from icrgraph.kinematics._positions import PositionModel

    model = PositionModel(m, driven=True)
    here = float(model.values(model.initial, [c.input])[0])
    at = centrode(m, "1", "3", values=[here - 0.5, here])
    np.testing.assert_allclose(at.fixed[-1], at.moving[-1], atol=1e-9 * m.size)
    np.testing.assert_allclose(at.world[-1], at.moving[-1], atol=1e-9 * m.size)


def test_centrode_command(capsys):
    assert main(["centrode", "fourbar", "1,3", "--range", "50:70:5"]) == 0
    out = capsys.readouterr().out
    assert "arc lengths" in out and "O2" in out
    assert main(["centrode", "fourbar", "1,3", "--range=-20:20:5", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert len(data["samples"]) == 5 and data["input"] == "O2"
    assert main(["centrode", "fourbar", "1,3", "--range", "5:6"]) == 2
    assert "FROM:TO:COUNT" in capsys.readouterr().err
    assert main(["centrode", "fourbar", "1,3", "--input", "Q"]) == 2
    assert "joint variables are" in capsys.readouterr().err


def test_centrode_animation(tmp_path, capsys):
    from PIL import Image

    out = tmp_path / "roll.gif"
    assert main(["centrode", "fourbar", "1,3", "--range", "0:90:12", "--animate",
                 str(out)]) == 0
    with Image.open(out) as image:
        assert image.n_frames == 12
    assert main(["centrode", "fourbar", "1,3", "--animate", str(tmp_path / "x.txt")]) == 2
    assert main(["centrode", "fourbar", "1,3", "--animate", str(out)]) == 2   # exists
    capsys.readouterr()


def test_the_centrode_speed_is_the_poles_speed_per_radian_of_the_input():
    """The pole's speed along the fixed centrode against the meet of O2-A and O4-B written
    here, differentiated by the crank angle: one configuration has one speed, at 60 deg and a
    turn later (a difference over the samples gave 40.4 and 32.0)."""
    m = icrgraph.load("fourbar")
    c = centrode(m, "1", "3")                       # a turn from the file's crank angle
    assert math.degrees(c.values[0]) == pytest.approx(60) and len(c.values) == 73
    assert math.degrees(c.values[-1] - c.values[0]) == pytest.approx(360)
    h = 1e-5
    for k in (0, 10, 40, 72):
        ahead = _fourbar_coupler_centre(m, c.values[k] + h)
        behind = _fourbar_coupler_centre(m, c.values[k] - h)
        expected = np.linalg.norm(ahead - behind) / (2 * h)
        assert c.speed_fixed[k] == pytest.approx(expected, rel=1e-6)
    assert c.speed_fixed[0] == pytest.approx(c.speed_fixed[-1], rel=1e-9)


def test_the_centrode_command_names_the_speeds_unit(capsys):
    assert main(["centrode", "fourbar", "1,3"]) == 0
    out = capsys.readouterr().out
    assert "speed (length/rad)" in out and "\n 60 " in out and "\n420 " in out


def test_a_drive_goes_both_ways_and_says_where_it_stops():
    """A double rocker (crank 3, coupler 3, rocker 3, ground 4) cannot turn its input round:
    the law of cosines puts its limits at ±117.28 deg. The drive goes up from the file's 60
    deg and, for the rest of the turn, down; each stop is said, within one step of a limit."""
    import warnings

    from icrgraph.errors import IcrGraphWarning

    a, b, c, d = 3.0, 3.0, 3.0, 4.0
    m = four_bar(a, b, c, d, 60)

    limit = math.degrees(math.acos((a * a + d * d - (b + c) ** 2) / (2 * a * d)))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", IcrGraphWarning)
        curve = centrode(m, "1", "3")
    said = [str(w.message) for w in caught if issubclass(w.category, IcrGraphWarning)]
    assert len(said) == 2 and "above" in said[0] and "below" in said[1]
    reached = np.degrees(curve.values)
    assert reached.min() < 0 < 60 < reached.max()          # both ways from the file's 60
    assert limit - 5 <= reached.max() <= limit and -limit <= reached.min() <= -limit + 5
    assert np.all(np.diff(reached) > 0)                     # in order, one branch


def test_a_range_that_looks_like_radians_is_noted(capsys):
    assert main(["centrode", "fourbar", "1,3", "--range", "0:6.283:5"]) == 0
    assert "note: --range 0:6.283:5: read in degrees, it looks like radians" in (
        capsys.readouterr().err)
    assert main(["centrode", "fourbar", "1,3", "--range", "0:90:5"]) == 0
    assert "looks like radians" not in capsys.readouterr().err
