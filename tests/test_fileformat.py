"""Bad input gets located, readable problems, all at once; good input round-trips."""

from __future__ import annotations

import re
import time

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import icrgraph
from icrgraph import Mechanism, MechanismFileError
from icrgraph.cli import main

FOURBAR = """\
name: test
ground: 1
links:
  1: {label: ground}
  2: {label: crank}
  3: {label: coupler}
  4: {label: rocker}
joints:
  O2: {type: R, links: [1, 2], at: [0, 0]}
  A: {type: R, links: [2, 3], at: [1, 2]}
  B: {type: R, links: [3, 4], at: [4, 3]}
  O4: {type: R, links: [4, 1], at: [4, 0]}
"""


def problems(text):
    with pytest.raises(MechanismFileError) as info:
        Mechanism.from_yaml(text)
    return info.value.problems


def only(text, words, line, column=None):
    found = problems(text)
    matching = [p for p in found if all(w in p.message for w in words)]
    assert matching, [p.message for p in found]
    assert matching[0].line == line, matching[0]
    if column is not None:
        assert matching[0].column == column, matching[0]
    assert matching[0].hint, "every problem says how to fix it"
    return found


def test_valid_file_loads():
    m = Mechanism.from_yaml(FOURBAR)
    assert m.link_names == ("1", "2", "3", "4")


def test_yaml_syntax_error_is_located():
    only(FOURBAR.replace("at: [4, 0]}", "at: [4, 0]"), ["YAML syntax error"], 13)


def test_duplicate_keys_are_reported_not_overwritten():
    text = FOURBAR + "  A: {type: R, links: [1, 3], at: [9, 9]}\n"
    found = only(text, ["duplicate key 'A'", "line 10"], 13, 3)
    assert len(found) == 1


def test_duplicate_top_level_key():
    only(FOURBAR + "ground: 2\n", ["duplicate key 'ground'"], 13, 1)


def test_unknown_field_with_suggestion():
    found = only(FOURBAR.replace("{type: R, links: [2, 3]", "{typ: R, links: [2, 3]"),
                 ["unknown field 'typ'"], 10)
    assert "did you mean 'type'" in next(p.hint for p in found if "typ'" in p.message)


def test_unknown_top_level_field():
    only(FOURBAR + "platfrom: 3\n", ["unknown field 'platfrom'"], 13, 1)


def test_joint_names_unknown_link():
    only(FOURBAR.replace("links: [3, 4]", "links: [3, 5]"), ["unknown link '5'"], 11, 27)


def test_joint_names_the_same_link_twice():
    only(FOURBAR.replace("links: [3, 4]", "links: [3, 3]"), ["names link '3' twice"], 11)


def test_joint_with_fewer_than_two_links():
    only(FOURBAR.replace("links: [3, 4]", "links: [3]"), ["at least two"], 11)


def test_p_joint_with_three_links():
    text = FOURBAR + "  S: {type: P, links: [1, 2, 3], at: [0, 1], axis: [1, 0]}\n"
    only(text, ["prismatic joint joins exactly two"], 13)


def test_p_joint_with_zero_axis():
    text = FOURBAR + "  S: {type: P, links: [1, 3], at: [0, 1], axis: [0, 0]}\n"
    only(text, ["zero axis"], 13)


def test_p_joint_without_axis():
    text = FOURBAR + "  S: {type: P, links: [1, 3], at: [0, 1]}\n"
    only(text, ["missing the field 'axis'"], 13)


def test_missing_coordinates():
    only(FOURBAR.replace("A: {type: R, links: [2, 3], at: [1, 2]}",
                         "A: {type: R, links: [2, 3]}"), ["missing the field 'at'"], 10)


@pytest.mark.parametrize("bad", [".nan", ".inf", "-.inf"])
def test_non_finite_coordinates(bad):
    only(FOURBAR.replace("at: [1, 2]", f"at: [1, {bad}]"), ["non-finite position"], 10)


def test_coordinate_that_is_not_a_number():
    only(FOURBAR.replace("at: [1, 2]", "at: [1, two]"), ["should be a number"], 10)


@pytest.mark.parametrize("role", ["ground", "platform"])
def test_ground_or_platform_not_a_link(role):
    text = FOURBAR.replace("ground: 1", "ground: 9") if role == "ground" else (
        FOURBAR + "platform: 8\n")
    line = 2 if role == "ground" else 13
    only(text, [f"the {role} '", "is not a link"], line)


def test_link_with_no_joint():
    only(FOURBAR.replace("  4: {label: rocker}\n", "  4: {label: rocker}\n  5: {}\n"),
         ["link '5' has no joint"], 8)


def test_graph_not_connected():
    text = FOURBAR.replace("  4: {label: rocker}\n",
                           "  4: {label: rocker}\n  5: {}\n  6: {}\n")
    text += "  X: {type: R, links: [5, 6], at: [9, 9]}\n"
    only(text, ["not connected", "5, 6"], 8)


def test_actuated_length_must_be_binary_between_two_r_joints():
    text = FOURBAR.replace("2: {label: crank}", "2: {label: crank, actuated: length}")
    text += "  E: {type: R, links: [2, 4], at: [2, 1]}\n"
    only(text, ["actuated length", "not a binary link"], 5)


def test_two_pins_of_one_link_at_the_same_point():
    only(FOURBAR.replace("at: [4, 3]", "at: [1, 2]"), ["two pins", "same point"], 11)


def test_python_object_tag_is_refused():
    text = FOURBAR.replace("name: test", "name: !!python/object/apply:os.system ['echo hi']")
    only(text, ["tag", "not allowed"], 1)


def test_alias_bomb_is_refused_quickly():
    lines = ['a: &a ["x","x","x","x","x","x","x","x","x","x"]']
    for i in range(1, 9):
        name, previous = chr(ord("a") + i), chr(ord("a") + i - 1)
        lines.append(f"{name}: &{name} [" + ",".join([f"*{previous}"] * 10) + "]")
    start = time.perf_counter()
    found = problems("\n".join(lines) + "\n" + FOURBAR)
    assert time.perf_counter() - start < 2.0
    assert any("expands to more than" in p.message for p in found)


def test_every_problem_is_reported_at_once():
    text = (FOURBAR.replace("ground: 1", "ground: 9")
            .replace("links: [3, 4]", "links: [3, 7]")
            .replace("{label: crank}", "{labl: crank}")
            .replace("at: [1, 2]", "at: [1, .nan]"))
    found = problems(text)
    kinds = ["is not a link", "unknown link '7'", "unknown field 'labl'", "non-finite"]
    for kind in kinds:
        assert any(kind in p.message for p in found), kind
    assert len(found) == len(kinds), [p.message for p in found]
    assert all(p.line is not None for p in found)


def test_cli_validate_names_file_line_and_column(tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text(FOURBAR.replace("links: [3, 4]", "links: [3, 5]"))
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}:11:27: joint 'B' names the unknown link '5'" in err
    assert "fix:" in err and "Traceback" not in err


def test_cli_missing_file(capsys):
    assert main(["info", "no-such-file.yaml"]) == 2
    assert "no such mechanism file" in capsys.readouterr().err


def test_cli_unknown_bundled_name(capsys):
    assert main(["info", "fourbr"]) == 2
    assert "did you mean fourbar" in capsys.readouterr().err


@pytest.mark.parametrize("name", icrgraph.bundled_names())
def test_bundled_mechanisms_round_trip(name, tmp_path):
    m = icrgraph.load(name)
    again = Mechanism.from_yaml(m.to_yaml())
    assert again == m
    path = tmp_path / "copy.yaml"
    m.to_yaml(path)
    with pytest.raises(icrgraph.OutputPathError, match="exists"):
        m.to_yaml(path)
    assert Mechanism.from_yaml(path) == m


# -- random graphs ------------------------------------------------------------------------------

@st.composite
def random_linkages(draw):
    """A connected graph of links and R joints (some of them multiple), as YAML text written
    here by hand, with the Grübler count worked out from the construction."""
    count = draw(st.integers(3, 9))
    joints = []
    for link in range(1, count):   # a spanning tree keeps it connected
        joints.append([draw(st.integers(0, link - 1)), link])
    for _ in range(draw(st.integers(0, 5))):
        a, b = draw(st.lists(st.integers(0, count - 1), min_size=2, max_size=2, unique=True))
        joints.append([a, b])
    for joint in joints:   # some joints become multiple joints
        extra = draw(st.integers(0, count - 1))
        if draw(st.booleans()) and extra not in joint:
            joint.append(extra)
    # Every link needs its pins apart: put every joint at its own random point.
    coordinates = draw(st.lists(st.tuples(st.integers(-50, 50), st.integers(-50, 50)),
                                min_size=len(joints), max_size=len(joints), unique=True))
    lines = ["name: random", "ground: L0", "links:"]
    lines += [f"  L{i}: {{label: link {i}}}" for i in range(count)]
    lines.append("joints:")
    for n, (joint, (x, y)) in enumerate(zip(joints, coordinates, strict=True)):
        names = ", ".join(f"L{i}" for i in joint)
        lines.append(f"  J{n}: {{type: R, links: [{names}], at: [{x / 4}, {y / 4}]}}")
    pairs = sum(len(j) - 1 for j in joints)
    mobility = pairs - 3 * (pairs - count + 1)
    return "\n".join(lines) + "\n", mobility


@settings(max_examples=60, deadline=None)
@given(random_linkages())
def test_random_valid_graphs_load_and_count(case):
    text, expected = case
    m = Mechanism.from_yaml(text)
    assert icrgraph.mobility(m) == expected
    assert Mechanism.from_yaml(m.to_yaml()) == m


CORRUPTIONS = [
    (lambda t: t.replace("links: [L", "links: [Lx", 1), "unknown link"),
    (lambda t: t.replace("{label: link 1}", "{label: link 1, colour: red}"), "unknown field"),
    (lambda t: t.replace("at: [", "at: [7, ", 1), "takes exactly two"),
    (lambda t: re.sub(r"at: \[[^,]+,", "at: [.nan,", t, count=1), "non-finite"),
    (lambda t: t + "  J0: {type: R, links: [L0, L1], at: [99, 99]}\n", "duplicate key"),
    (lambda t: t.replace("ground: L0", "ground: L99"), "is not a link"),
    (lambda t: t.replace("links:\n", "links:\n  Lz: {}\n", 1), "has no joint"),
]


@settings(max_examples=60, deadline=None)
@given(random_linkages(), st.sampled_from(CORRUPTIONS))
def test_random_broken_graphs_are_located(case, corruption):
    text, _ = case
    corrupt, words = corruption
    with pytest.raises(MechanismFileError) as info:
        Mechanism.from_yaml(corrupt(text))
    matching = [p for p in info.value.problems if words in p.message]
    assert matching, [p.message for p in info.value.problems]
    assert all(p.line is not None and p.column is not None for p in matching)


def test_redundant_parameter_must_name_a_joint_or_actuated_link():
    only(FOURBAR + "redundant: [Q9]\n", ["redundant parameter 'Q9'"], 13, 13)


def test_an_angle_that_looks_like_radians_is_noted_and_radians_can_be_declared(tmp_path):
    import math
    import warnings

    from icrgraph.errors import UnitsWarning

    text = """name: rad
ground: 1
links: {1: {}, 2: {}, 3: {}, 4: {}}
joints:
  O2: {type: R, links: [1, 2], at: [0, 0], actuated: true, range: [0, 3.14]}
  A: {type: R, links: [2, 3], at: [0, 2]}
  B: {type: R, links: [3, 4], at: [4, 3]}
  O4: {type: R, links: [1, 4], at: [5, 0]}
"""
    path = tmp_path / "rad.yaml"
    path.write_text(text)
    with pytest.warns(UnitsWarning, match=r"rad.yaml:5:\d+: the range \[0, 3.14\] is read in "
                      "degrees.*looks like radians.*angles: radians"):
        m = icrgraph.load(str(path))
    assert m.joint("O2").range == pytest.approx((0, math.radians(3.14)))
    path.write_text(text.replace("ground: 1\n", "ground: 1\nangles: radians\n"))
    with warnings.catch_warnings():
        warnings.simplefilter("error", UnitsWarning)
        m = icrgraph.load(str(path))
    assert m.joint("O2").range == pytest.approx((0, 3.14))
    # whole degrees, or a range beyond a turn in radians, read as they are, with no note
    for written in ("[0, 3]", "[-10, 170]", "[0, 90.5]"):
        path.write_text(text.replace("[0, 3.14]", written))
        with warnings.catch_warnings():
            warnings.simplefilter("error", UnitsWarning)
            icrgraph.load(str(path))


def test_a_path_whose_turn_stays_under_a_fifth_of_a_degree_is_noted(tmp_path):
    from icrgraph.analysis import PlatformPath
    from icrgraph.errors import UnitsWarning

    path = tmp_path / "p.csv"
    path.write_text("x,y,phi\n8,6,0\n8.2,6.1,0.0873\n")
    with pytest.warns(UnitsWarning, match="looks like radians; .*phi_rad"):
        PlatformPath.read(path)
    path.write_text("x,y,phi_rad\n8,6,0\n8.2,6.1,0.0873\n")
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error", UnitsWarning)
        assert PlatformPath.read(path).poses[1, 2] == pytest.approx(0.0873)
