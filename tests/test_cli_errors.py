"""Mistakes a new user makes: each gets a message that says what is wrong and exit status 2,
never a traceback, and nothing is written or computed before the outputs are checked."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest
from conftest import FIVEBAR as CONFTEST_FIVEBAR

import icrgraph
from icrgraph.cli import main


def strict(text):
    """JSON as a strict parser reads it: NaN and Infinity are refused."""
    def refuse(constant):
        raise ValueError(f"{constant} is not JSON")
    return json.loads(text, parse_constant=refuse)


FIVEBAR_POINT = """name: fivebar-point
ground: 1
platform: 6
links: {1: {}, 2: {}, 3: {}, 4: {}, 5: {}, 6: {}}
joints:
  A1: {type: R, links: [1, 2], at: [0, 0], actuated: true}
  A2: {type: R, links: [1, 3], at: [4, 0], actuated: true}
  B1: {type: R, links: [2, 4], at: [0.5, 2]}
  B2: {type: R, links: [3, 5], at: [3.6, 2.1]}
  C: {type: R, links: [4, 5, 6], at: [2.1, 3.9]}
"""


@pytest.mark.parametrize(("args", "message"), [
    (["derive", "fourbar", "1,1"], "two different links"),
    (["derive", "3rrr", "1,2", "--without", "4,7"], "welded by a locked actuator"),
    (["plot", "-o", "NOFOLDER/x.png"], "does not exist"),
    (["plot", "-o", "FOLDER"], "is a folder"),
    (["avoid", "--lambda", "3", "-o", "FOLDER"], "is a folder"),
    (["map", "--grid", "1"], "at least 2 points"),
    (["map", "--grid", "0"], "at least 2 points"),
    (["map", "--grid", "-3"], "at least 2 points"),
    (["map", "--orientation", "0:360:1e12"], "COUNT a whole number"),
    (["sweep", "MISSING.yaml"], "no such sweep spec"),
    (["icr", "3rrr", "--lock", "Z9"], "'Z9' is not an actuator of 3rrr"),
    (["icr", "3rrr", "--lock", "A1", "--free", "A2"], "not both"),
    (["analyze", "--fixed", "7"], "no mobility-1 sub-mechanism"),
    (["avoid", "3rpr", "--lambda", "2"], "no kinematic redundancy"),
    (["avoid", "4rpr", "--lambda", "2"], "actuation-redundant instead"),
    (["analyze", "NOPLATFORM"], "names no platform"),
    (["analyze", "POINT"], "point end-effector"),
    (["analyse"], "unknown command 'analyse'; did you mean 'analyze'?"),
    (["avoid", "--maximise", "distance"], "unknown option '--maximise'; did you mean "
                                          "'--maximize'?"),
    (["avoid", "--fixed", "3", "--move", "3", "--lambda", "2"], "are the same centre"),
    (["plan", "baron2018-rpr", "PATH", "--lambda", "nan"], "a finite number greater than 1"),
    (["plan", "baron2018-rpr", "PATH", "--method", "lambda", "--lambda", "-1"],
     "a finite number greater than 1"),
    (["view", "fourbar", "--frames", "100000", "-o", "VIEW"], "from 2 to 5,000 frames"),
    (["sweep", "SPEC", "--workers", "-3"], "give 1 or more worker processes"),
    (["sweep", "SPEC", "--dask", "localhost"], "give the scheduler's address with its port"),
    # (Dask waits its connection timeout, 10 s, before it says so: the slow tier)
    pytest.param(["sweep", "SPEC", "--dask", "tcp://127.0.0.1:9"],
                 "no Dask scheduler answers there", marks=pytest.mark.slow),
])
def test_mistakes_get_a_message_and_status_2(args, message, tmp_path, capsys):
    (tmp_path / "folder").mkdir()
    fourbar = icrgraph.load("fourbar").to_yaml()
    (tmp_path / "noplatform.yaml").write_text(fourbar.replace("platform: 3\n", ""))
    # a five-bar whose end-effector is a link hanging from the tip pin alone
    (tmp_path / "point.yaml").write_text(FIVEBAR_POINT)
    args = [str(tmp_path / "noplatform.yaml") if a == "NOPLATFORM" else
            str(tmp_path / "point.yaml") if a == "POINT" else a for a in args]
    (tmp_path / "path.yaml").write_text("poses: [[8, 6, 0], [8.1, 6, 0]]\n")
    (tmp_path / "spec.yaml").write_text("mechanism: 3rpr\nposes: {x: [4, 5]}\n")
    places = {"PATH": "path.yaml", "SPEC": "spec.yaml", "VIEW": "view.html"}
    args = [str(tmp_path / places[a]) if a in places else a for a in args]
    args = [str(tmp_path / "folder") if a == "FOLDER" else
            str(tmp_path / "nofolder" / "x.png") if a == "NOFOLDER/x.png" else
            str(tmp_path / "missing.yaml") if a == "MISSING.yaml" else a for a in args]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_outputs_are_checked_before_the_computation(tmp_path, capsys, monkeypatch):
    import icrgraph.analysis._avoidance as avoidance
    import icrgraph.analysis._maps as maps

    def fail(*args, **kwargs):
        raise AssertionError("computed before the output was checked")

    monkeypatch.setattr(avoidance, "avoid", fail)
    monkeypatch.setattr(maps, "singularity_map", fail)
    missing = tmp_path / "missing" / "out.yaml"
    assert main(["avoid", "--lambda", "3", "-o", str(missing)]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert main(["avoid", "--lambda", "3", "--plot", str(tmp_path / "figure.txt")]) == 2
    assert ".png, .svg, .pdf" in capsys.readouterr().err
    same = tmp_path / "same.png"
    assert main(["avoid", "--lambda", "3", "-o", str(tmp_path / "a.yaml"), "--plot",
                 str(tmp_path / "a.yaml")]) == 2
    assert not same.exists()
    assert main(["map", "-o", str(tmp_path / "missing" / "map.png")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_an_input_file_is_never_an_output(tmp_path, capsys):
    path = tmp_path / "robot.yaml"
    path.write_text(icrgraph.load("baron2018-rpr").to_yaml())
    before = path.read_text()
    assert main(["avoid", str(path), "--lambda", "3", "-o", str(path), "--overwrite"]) == 2
    assert "also an input" in capsys.readouterr().err
    assert path.read_text() == before


def test_api_mistakes_raise_icrgraph_errors(robot):
    fourbar = icrgraph.load("fourbar")
    assert icrgraph.icr_plan(fourbar, without=None).chain.removed == ()
    with pytest.raises(icrgraph.IcrGraphError, match="two different links"):
        icrgraph.closed_form(fourbar, 1, 1)
    rrr = icrgraph.load("3rrr")
    centres = icrgraph.instant_centres(rrr, without=[4, 7])
    with pytest.raises(icrgraph.IcrGraphError, match="welded"):
        centres.xy(1, 2)
    with pytest.raises(icrgraph.UnknownNameError, match="no link '9'") as caught:
        robot.link(9)
    assert isinstance(caught.value, KeyError)        # still a KeyError, for dict-like use
    with pytest.raises(icrgraph.UnknownNameError, match="unknown measure"):
        icrgraph.Robot.of(robot).evaluate(measures=["closeness"])


def test_a_centre_at_infinity_has_a_marked_closed_form():
    form = icrgraph.closed_form(icrgraph.load("slider-crank"), 1, 4)
    assert isinstance(form, icrgraph.PointAtInfinity) and form.w == 0
    assert str(form.x) == "-v_S" and str(form.y) == "u_S"   # normal to the slide (u, v)


def test_schema_is_a_copy():
    schema = icrgraph.schema()
    schema["properties"].clear()
    assert icrgraph.schema()["properties"]


def test_jacobian_takes_the_redundancy_from_the_model(robot):
    indices = icrgraph.jacobian_indices(robot)
    assert indices.shape == (4, 4) and math.isfinite(float(indices.determinant))
    tall = icrgraph.jacobian_indices(icrgraph.load("4rpr"))
    assert tall.shape == (4, 3) and np.isnan(tall.determinant)
    assert "not square" in tall.undefined("determinant")
    assert float(tall.volume) > 0 and float(tall.reciprocal_condition) > 0


def test_no_nan_in_text_output(capsys):
    for args in (["analyze", "4rpr"], ["analyze", "3rpr"], ["analyze", "fourbar"],
                 ["analyze", "baron2018-rpr"], ["info", "4rpr"], ["icr", "double-butterfly"]):
        assert main(args) == 0, args
        out = capsys.readouterr().out
        assert "nan" not in out.lower().replace("nance", "") and "inf " not in out, args
        assert " -0 " not in out and "(-0," not in out, args


def test_strict_json_of_a_non_redundant_robot(capsys):
    assert main(["analyze", "3rpr", "--json"]) == 0
    data = strict(capsys.readouterr().out)
    assert data["d"] is None and "no kinematic redundancy" in data["undefined"]["d"]
    assert data["redundancy"] == {"kinematic": 0, "actuation": 0}


def test_a_planted_symlink_cannot_redirect_a_write(tmp_path, capsys):
    import os

    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    for name in (f".out.yaml.tmp{os.getpid()}", ".out.tmp.yaml", f".out.tmp{os.getpid()}.yaml"):
        (tmp_path / name).symlink_to(victim)
    out = tmp_path / "out.yaml"
    assert main(["avoid", "--lambda", "3", "-o", str(out)]) == 0
    assert victim.read_text() == "precious"
    assert icrgraph.Mechanism.from_yaml(out).name == "baron2018-rpr"
    leftovers = [p.name for p in tmp_path.iterdir() if p.name.startswith(".out.")
                 and not p.is_symlink()]
    assert not leftovers             # no temporary left behind


def test_nothing_is_written_when_a_later_part_fails(tmp_path, capsys):
    new = tmp_path / "new.yaml"
    assert main(["avoid", "--lambda", "3", "-o", str(new), "--plot",
                 str(tmp_path / "bad.txt")]) == 2
    assert not new.exists()


def test_special_files_are_refused_without_blocking(tmp_path, capsys):
    import os

    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)
    for path in (str(fifo), "/dev/zero", str(tmp_path)):
        assert main(["info", path]) == 2
        err = capsys.readouterr().err
        assert "not a regular file" in err or "is a folder" in err, err
    huge = tmp_path / "huge.yaml"
    with open(huge, "wb") as handle:
        handle.truncate(5 * 1024 * 1024)
    assert main(["info", str(huge)]) == 2
    assert "more than the limit" in capsys.readouterr().err


@pytest.mark.parametrize(("text", "message"), [
    ("[" * 500 + "]" * 500, "nests more than 64 levels"),
    ("a: &x [*x]\n", "recursive alias"),
    ("null\n", "is null"),
    ("---\n", "holds no mechanism"),
    ("...\n", "YAML syntax error"),
    ("", "the file is empty"),
    ("name: x\nground: 1\nlinks: {1: {}, 2: {}}\njoints: {A: {type: R, links: [1, 2], at: [1"
     + "0" * 5000 + ", 0]}}\n", "too long"),
    ("name: m\nground: 1\nlinks: {1: {}, 2: {}}\njoints: {A: {type: R, links: [1, 2], "
     "at: [1:30, 0]}}\n", "'1:30'"),
])
def test_attacks_on_the_reader_are_located_messages(tmp_path, capsys, text, message):
    path = tmp_path / "attack.yaml"
    path.write_text(text)
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and f"{path}:" in err


def test_a_non_utf8_file_is_located_to_its_byte(tmp_path, capsys):
    path = tmp_path / "latin.yaml"
    path.write_bytes("name: x\nground: 1\n# caf\xe9\n".encode("latin-1"))
    assert main(["validate", str(path)]) == 2
    # 'name: x\n' is 8 bytes, 'ground: 1\n' 10, '# caf' 5: the bad byte is byte 23
    assert ":3:6: byte 23 (0xe9) is not UTF-8" in capsys.readouterr().err


def test_a_date_like_name_stays_a_name():
    text = icrgraph.load("fourbar").to_yaml().replace("name: fourbar", "name: 2001-12-14")
    assert icrgraph.Mechanism.from_yaml(text).name == "2001-12-14"


def test_a_chunk_name_taken_by_a_fifo_or_a_folder_is_said_not_waited_on(tmp_path, capsys):
    import os

    spec = tmp_path / "spec.yaml"
    spec.write_text("mechanism: 3rpr\nposes: {x: [4, 5, 6]}\nchunk: 1\n")
    for make in (lambda p: os.mkfifo(p), lambda p: p.mkdir()):
        out = tmp_path / f"run-{len(list(tmp_path.iterdir()))}"
        out.mkdir()
        make(out / "chunk-000001.npz")
        assert main(["sweep", str(spec), "-o", str(out)]) == 2
        err = capsys.readouterr().err
        assert "chunk-000001.npz is not a chunk file" in err and "Traceback" not in err
        assert not (out / "chunk-000000.npz").exists()   # refused before any work


FIVEBAR = CONFTEST_FIVEBAR


def test_the_advice_of_a_wrong_mobility_names_options_its_command_has(tmp_path, capsys):
    path = tmp_path / "fivebar.yaml"
    path.write_text(FIVEBAR)
    for argv in (["centrode", str(path), "1,4"], ["toggles", str(path)], ["icr", str(path)],
                 ["view", str(path), "-o", str(tmp_path / "v.html")]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert "mobility 2" in err and "--lock NAMES: of A1, A2" in err, argv
        options = {o for a in __import__("icrgraph.cli._main", fromlist=["x"])._subparsers(
            __import__("icrgraph.cli._main", fromlist=["x"]).build_parser(argv[0]))[argv[0]]
            ._actions for o in a.option_strings}
        for named in re.findall(r"(--[a-z]+)", err):
            assert named in options, (argv, named)   # every option advised exists there
    # and the advice works: one input held, the linkage has mobility 1
    assert main(["centrode", str(path), "1,4", "--lock", "A2"]) == 0
    assert main(["toggles", str(path), "--free", "A1"]) == 0
    assert main(["view", str(path), "--lock", "A2", "-o", str(tmp_path / "v.html")]) == 0
    capsys.readouterr()
    # a structure (mobility 0) is told to free or remove, never to lock more
    assert main(["icr", "fourbar", "--lock", "O2"]) == 2
    err = capsys.readouterr().err
    assert "mobility 0" in err and "--free NAMES: of O2" in err and "--without" in err
    assert "--lock" not in err


@pytest.mark.slow   # a 500-link robot built and refused by five commands: 10 s
def test_the_limit_of_icr_is_said_by_every_robot_command_before_any_search(tmp_path, capsys,
                                                                          monkeypatch):
    """A 500-link ladder: icr refuses it by its bodies; analyze, map, plan and view say the
    same, before the sub-mechanisms are searched (which once ran 52 s into a RecursionError)."""
    import icrgraph.structure._topology as topology_module
    from icrgraph.bench import chain_of_dyads

    path = tmp_path / "ladder.yaml"
    chain_of_dyads(250).to_yaml(path)
    (tmp_path / "p.yaml").write_text("poses: [[0, 0, 0], [0.1, 0, 0]]\n")

    def searched(*args, **kwargs):
        raise AssertionError("the sub-mechanisms were searched before the limit was said")

    monkeypatch.setattr(topology_module, "submechanisms", searched)
    for argv in (["icr", str(path)], ["analyze", str(path)], ["map", str(path), "--grid", "3"],
                 ["plan", str(path), str(tmp_path / "p.yaml")],
                 ["view", str(path), "-o", str(tmp_path / "v.html")]):
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert "bodies" in err and "150" in err and "Traceback" not in err, (argv, err)


ONE_CENTRE = """name: arm-rail-4rpr
ground: 1
platform: 5
links:
  1: {}
  2: {actuated: length, range: [0.5, 14]}
  3: {actuated: length, range: [0.5, 14]}
  4: {actuated: length, range: [0.5, 14]}
  5: {}
  6: {label: arm}
  7: {label: carriage}
  8: {actuated: length, range: [0.5, 14]}
joints:
  A1: {type: R, links: [1, 2], at: [0, 0]}
  Q: {type: R, links: [1, 6], at: [12, 0]}
  A2: {type: R, links: [6, 3], at: [10, 1]}
  S: {type: P, links: [1, 7], at: [5, 10], axis: [1, 0]}
  A3: {type: R, links: [7, 4], at: [5, 10]}
  B1: {type: R, links: [2, 5], at: [4, 4]}
  B2: {type: R, links: [3, 5], at: [7, 4]}
  B3: {type: R, links: [4, 5], at: [5.5, 6.5]}
  A4: {type: R, links: [1, 8], at: [14, 9]}
  B4: {type: R, links: [8, 5], at: [7, 6]}
"""


def test_a_robot_with_one_distinct_centre_is_refused_by_what_needs_two(tmp_path, capsys):
    """Legs 3 and 4 ride a turning arm and a rail (kinematic redundancy 2); every mobility-1
    sub-mechanism keeps legs 2 and 8, so all share one platform centre: the meet of those two
    leg lines, y = x and the line through (14, 9) and (7, 6), at (5.25, 5.25). The ICR measures
    are undefined: plan (but by the Jacobian), map (but of the legs), avoid --maximize and
    point to point say so and exit 2, where they said the path left the workspace, mapped
    nothing with exit 0, or returned the configuration unchanged; view wrote a traceback."""
    path = tmp_path / "one.yaml"
    path.write_text(ONE_CENTRE)
    robot = icrgraph.Robot.of(icrgraph.load(str(path)))
    assert robot.groups == 1 and len(robot.redundant) == 2
    np.testing.assert_allclose(robot.singularity.distinct()[0], [5.25, 5.25, 1.0], atol=1e-12)
    poses = tmp_path / "p.yaml"
    poses.write_text("poses: [[5.5, 5.0, 0], [5.8, 5.2, 5], [6.0, 5.5, 10]]\n")
    for argv in (["plan", str(path), str(poses)], ["map", str(path), "--grid", "5"],
                 ["avoid", str(path), "--maximize"],
                 ["plan", str(path), "--from", "5.8,5.1,0", "--to", "6,5.3,0"]):
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert "one distinct platform centre" in err and "Traceback" not in err, (argv, err)
    assert main(["plan", str(path), str(poses), "--method", "jacobian", "-o",
                 str(tmp_path / "j.yaml")]) == 0
    assert main(["map", str(path), "--grid", "5", "--type", "inverse", "-o",
                 str(tmp_path / "m.png")]) == 0
    assert main(["view", str(path), "--frames", "5", "-o", str(tmp_path / "v.html")]) == 0
    page = (tmp_path / "v.html").read_text()
    assert "NaN" not in page and "Infinity" not in page
