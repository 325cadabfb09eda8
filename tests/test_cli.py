"""The command line, as a user runs it."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
from conftest import paper_s_q_r, six

import icrgraph
from icrgraph.cli import main


def run(capsys, *args):
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def test_info_on_the_paper_robot(capsys):
    code, out, _ = run(capsys, "info")
    assert code == 0
    assert "actuators free:    M = F - 3(J - L + 1) = 13 - 3(13 - 11 + 1) = 4" in out
    assert "actuators locked:  M = F - 3(J - L + 1) = 9 - 3(9 - 7 + 1) = 0" in out
    assert "degree of kinematic redundancy: 1" in out
    assert "degree of actuation redundancy: 0" in out
    assert "mobility-1 sub-mechanisms (5):" in out
    for removed in ("3", "4", "5", "6", "2, 5, 6"):
        assert f"  without {removed} " in out


def test_info_json(capsys):
    code, out, _ = run(capsys, "info", "3rrr", "--json")
    data = json.loads(out)
    assert code == 0
    assert data["mobility"]["actuators_free"]["M"] == 3
    assert data["mobility"]["actuators_locked"]["M"] == 0
    assert [s["removed"] for s in data["submechanisms"]] == [["2", "5"], ["3", "6"], ["4", "7"]]


def test_icr_default_is_the_papers_sm_b(capsys):
    code, out, _ = run(capsys, "icr")
    assert code == 0
    assert "baron2018-rpr without 4" in out
    rows = {line.split()[0]: line.split()[1:] for line in out.splitlines()[2:-1]}
    assert out.splitlines()[-1].startswith("accuracy: each centre given is within 1e-08")
    _, q, r = paper_s_q_r()
    assert rows["1,7"][:2] == [six(r[0]), six(r[1])]   # R
    assert rows["2,7"][:2] == [six(q[0]), six(q[1])]   # Q
    assert rows["1,2"][2:] == ["joint", "P3"]
    assert len(rows) == 15


def test_icr_json_without_link_5_gives_s(capsys):
    code, out, _ = run(capsys, "icr", "baron2018-rpr", "--without", "5", "--json")
    assert code == 0
    data = json.loads(out)
    centre = next(c for c in data["centres"] if c["pair"] == ["1", "7"])
    assert centre["x"] == pytest.approx(8) and centre["y"] == pytest.approx(22 / 3)


def test_icr_slider_at_infinity(capsys):
    _, out, _ = run(capsys, "icr", "slider-crank")
    line = next(row for row in out.splitlines() if row.strip().startswith("1,4"))
    # the slide is along x: its centre is at infinity along the normal, y
    assert line.split()[1:6] == ["at", "infinity", "direction", "(0,", "1)"]


def test_icr_of_a_robot_explains_mobility(capsys):
    code, _, err = run(capsys, "icr", "3rpr")
    assert code == 2
    assert "mobility 3" in err and "sub-mechanisms" in err and "Traceback" not in err
    code, _, err = run(capsys, "icr", "3rpr", "--lock", "2,3,4")
    assert code == 2 and "mobility 0" in err


def test_derive_prints_plain_and_latex(capsys):
    code, out, _ = run(capsys, "derive", "baron2018-rpr", "1,7", "--without", "5")
    assert code == 0 and "x = " in out and "x_P1" in out
    code, out, _ = run(capsys, "derive", "baron2018-rpr", "1,7", "--without", "5", "--latex")
    assert code == 0 and "\\frac" in out


def test_derive_bad_pair(capsys):
    code, _, err = run(capsys, "derive", "fourbar", "1")
    assert code == 2 and "two links" in err


def test_list_and_show(capsys):
    _, out, _ = run(capsys, "list")
    assert [line.split()[0] for line in out.splitlines()] == icrgraph.bundled_names()
    _, out, _ = run(capsys, "show", "3rpr")
    assert icrgraph.Mechanism.from_yaml(out) == icrgraph.load("3rpr")


def test_installed_command_outside_the_source_tree(tmp_path):
    # Runs the installed package from a directory that has no icrgraph sources in it.
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    script = ("import icrgraph; names = icrgraph.bundled_names(); "
              "print(len(names), all(icrgraph.load(n).name == n for n in names))")
    result = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, env=env,
                            capture_output=True, text=True, check=True)
    assert result.stdout.split() == [str(len(icrgraph.bundled_names())), "True"]
    assert len(icrgraph.bundled_names()) >= 11
    result = subprocess.run([sys.executable, "-m", "icrgraph", "info"], cwd=tmp_path, env=env,
                            capture_output=True, text=True)
    assert result.returncode == 0 and "redundancy: 1" in result.stdout


def test_an_arc_is_printed_from_its_value_not_as_its_ends_wrapped():
    """A whole turn printed as [-26.57 deg, -26.57 deg] (its ends wrapped into one); an arc
    through 180 deg printed its ends on either side of the wrap. The ends are the value shown
    (in (-180, 180]) less and plus the margins."""
    import math

    from icrgraph.cli._robots import arc_text
    from icrgraph.kinematics import Angle, Length
    from icrgraph.robot._results import Arc

    turn = Arc(Angle("Q"), math.radians(153.4), math.radians(-26.6), math.radians(333.4),
               "turn", "turn", ())
    assert arc_text(turn) == "a full turn: no singularity on it"
    across = Arc(Angle("Q"), math.radians(170.0), math.radians(150.0), math.radians(200.0),
                 "singularity", "singularity", ())
    assert arc_text(across) == "[150 deg, 200 deg]"
    wrapped = Arc(Angle("Q"), math.radians(-170.0), math.radians(-200.0), math.radians(-150.0),
                  "singularity", "range", ())
    assert arc_text(wrapped) == "[-200 deg, -150 deg]"
    slide = Arc(Length("S"), 5.0, -8.0, 19.0, "range", "range", ())
    assert arc_text(slide) == "[-8, 19]"
