"""The fuzz battery: structured and byte-level mutations of every bundled file, and YAML
built to attack the reader, through every command. Each input must end in a result or a
located message with exit status 2: never a traceback, a hang, or NaN in JSON.

The README's test command runs a few hundred cases; CI runs thousands
(``ICRGRAPH_FUZZ_EXAMPLES``, see ``.ci/run``).
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import signal
import tempfile
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import icrgraph
from icrgraph.cli import main

EXAMPLES = int(os.environ.get("ICRGRAPH_FUZZ_EXAMPLES", "150"))
SECONDS = 20          # a case that runs longer than this is a hang
NAMES = icrgraph.bundled_names()
TEXTS = {name: icrgraph.bundled_path(name).read_text() for name in NAMES}
VALUES = [None, "", "x", "1:30", "2001-12-14", "yes", "0x10", "1e-05", -1, 0, 1, 2.5, 1e308,
          -1e308, 1e-300, "nan", ".inf", [], [1], [1, 2], [1, 2, 3], ["a", "b"], {}, {"a": 1},
          True, "\x1b[2J", "crank,1", "a b", 10**40, "é", "P1", "1", "7"]


def strict(text):
    def refuse(constant):
        raise AssertionError(f"{constant} in JSON output")
    return json.loads(text, parse_constant=refuse)


class Hang(Exception):
    pass


def _alarm(signum, frame):
    raise Hang


def run(args):
    """Run the command line in process: its status, standard output and error."""
    out, err = io.StringIO(), io.StringIO()
    signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(SECONDS)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(args)
    except SystemExit as exit:   # argparse's own usage errors
        code = exit.code
    finally:
        signal.alarm(0)
    return code, out.getvalue(), err.getvalue()


def mutate_data(data, draw):
    """One structured mutation of a parsed mechanism."""
    kind = draw(st.sampled_from(["drop", "value", "rename", "link", "joint", "type",
                                 "coincide", "scale", "actuate", "range", "add-joint"]))
    joints = data.get("joints") or {}
    links = data.get("links") or {}
    if kind == "drop":
        section = draw(st.sampled_from(["top", "joint", "link"]))
        if section == "top" and data:
            data.pop(draw(st.sampled_from(sorted(data, key=str))))
        elif section == "joint" and joints:
            joint = joints[draw(st.sampled_from(sorted(joints, key=str)))]
            if isinstance(joint, dict) and joint:
                joint.pop(draw(st.sampled_from(sorted(joint, key=str))))
        elif links:
            links.pop(draw(st.sampled_from(sorted(links, key=str))))
    elif kind == "value":
        where = draw(st.sampled_from(["top", "joint"]))
        value = draw(st.sampled_from(VALUES))
        if where == "top":
            data[draw(st.sampled_from(["name", "ground", "platform", "units", "redundant",
                                       "links", "joints"]))] = value
        elif joints:
            joint = joints[draw(st.sampled_from(sorted(joints, key=str)))]
            if isinstance(joint, dict):
                joint[draw(st.sampled_from(["type", "links", "at", "axis", "actuated",
                                            "range"]))] = value
    elif kind == "rename" and links:
        old = draw(st.sampled_from(sorted(links, key=str)))
        links[draw(st.sampled_from(["", "a b", "x,y", "\x07", "new", "1"]))] = links.pop(old)
    elif kind == "link" and joints:
        joint = joints[draw(st.sampled_from(sorted(joints, key=str)))]
        if isinstance(joint, dict) and isinstance(joint.get("links"), list) and joint["links"]:
            joint["links"][0] = draw(st.sampled_from([*sorted(links, key=str), "nowhere"]))
    elif kind == "joint" and joints:
        name = draw(st.sampled_from(sorted(joints, key=str)))
        joints[name + "x"] = dict(joints[name]) if isinstance(joints[name], dict) else None
    elif kind == "type" and joints:
        joint = joints[draw(st.sampled_from(sorted(joints, key=str)))]
        if isinstance(joint, dict):
            joint["type"] = "P" if joint.get("type") == "R" else "R"
            if joint["type"] == "P":
                joint["axis"] = draw(st.sampled_from([[1, 0], [0, 0], [0.3, -2]]))
    elif kind == "coincide" and len(joints) >= 2:
        a, b = draw(st.lists(st.sampled_from(sorted(joints, key=str)), min_size=2, max_size=2,
                             unique=True))
        if isinstance(joints[a], dict) and isinstance(joints[b], dict):
            at = joints[a].get("at")
            gap = draw(st.sampled_from([0.0, 1e-12, 1e-9, 1e-6]))
            if isinstance(at, list) and len(at) == 2 and all(
                    isinstance(v, int | float) for v in at):
                joints[b]["at"] = [at[0] + gap, at[1]]
    elif kind == "scale":
        factor = draw(st.sampled_from([1e-12, 1e-6, 1e6, 1e12, -1.0]))
        for joint in joints.values():
            at = joint.get("at") if isinstance(joint, dict) else None
            if isinstance(at, list) and all(isinstance(v, int | float) for v in at):
                joint["at"] = [v * factor for v in at]
    elif kind == "actuate" and joints:
        joint = joints[draw(st.sampled_from(sorted(joints, key=str)))]
        if isinstance(joint, dict):
            joint["actuated"] = not joint.get("actuated", False)
    elif kind == "range":
        target = draw(st.sampled_from(["joint", "link"]))
        value = draw(st.sampled_from([[0, 0], [5, 1], [-1e300, 1e300], [0, 1], "wide"]))
        pool = joints if target == "joint" else links
        if pool:
            entry = pool[draw(st.sampled_from(sorted(pool, key=str)))]
            if isinstance(entry, dict):
                entry["range"] = value
    elif kind == "add-joint" and links:
        names = sorted(links, key=str)
        joints["extra"] = {"type": "R", "links": draw(st.lists(st.sampled_from(names),
                                                                min_size=1, max_size=3)),
                           "at": draw(st.sampled_from([[0, 0], [1e3, 1e3], [0.5, 0.5]]))}
    return data


def mutate_bytes(text, draw):
    """One byte-level mutation."""
    data = bytearray(text.encode())
    kind = draw(st.sampled_from(["flip", "insert", "delete", "truncate", "control"]))
    place = draw(st.integers(0, max(len(data) - 1, 0)))
    if kind == "flip" and data:
        data[place] ^= draw(st.integers(1, 255))
    elif kind == "insert":
        data[place:place] = draw(st.sampled_from([b"\xff\xfe", b"\x00", b"{", b"]", b": ",
                                                  b"- ", b"\t", b"&a ", b"*a", b"!!"]))
    elif kind == "delete":
        del data[place: place + draw(st.integers(1, 40))]
    elif kind == "truncate":
        del data[place:]
    else:
        data[place:place] = b"\x1b[2J\x07"
    return bytes(data)


ATTACKS = [
    "[" * 500 + "]" * 500,
    "a: &x [*x]\n",
    "a: &a [1]\nb: &b [*a, *a, *a, *a, *a, *a, *a, *a]\nc: &c [*b, *b, *b, *b, *b, *b, *b]\n"
    "d: &d [*c, *c, *c, *c, *c, *c, *c, *c]\ne: [*d, *d, *d, *d, *d, *d, *d, *d, *d]\n"
    "f: [*d, *d, *d, *d, *d, *d, *d, *d, *d, *d, *d, *d]\n",
    "null\n", "---\n", "...\n", "--- 1\n--- 2\n", "!!python/object:os.system ['ls']\n",
    "name: x\nground: 1\nlinks: {1: {}, 2: {}}\njoints: {A: {type: R, links: [1, 2], "
    "at: [1" + "0" * 5000 + ", 0]}}\n",
    "<<: {a: 1}\n", "{? [1]: 2}\n", "name: 2001-12-14\n", "\ufeffname: x\n",
]


PATHS = ["waypoints: [[8, 6, 0], [8.2, 6.1, 3]]\nsamples: 3\n",
         "waypoints: [[0, 0, 0], [1, 1, 10]]\nsamples: 3\ninterpolation: cubic\n",
         "poses: [{x: 1, y: 2, phi: 3}]\n", "x,y,phi\n8,6,0\n8.1,6,1\n", "t,x,y\n0,1,2\n",
         "waypoints: [[8, 6, 0], [8, 6, 0]]\n", "\x00\xff", "waypoints: [[nan, 1, 2], 3]\n"]


def _links(data):
    links = data.get("links") if isinstance(data, dict) else None
    return [str(k) for k in links] if isinstance(links, dict) else []


def commands(path, data):
    """The commands tried on a file, with the arguments they need."""
    name = path
    out = []
    out.append(["validate", name, "--json"])
    out.append(["info", name, "--json"])
    out.append(["icr", name, "--json"])
    out.append(["analyze", name, "--json"])
    links = _links(data)
    if len(links) >= 2:
        out.append(["derive", name, f"{links[0]},{links[-1]}", "--json"])
    return out


def heavy(path, data, draw, folder):
    """One of the longer commands, with arguments drawn, some of them wrong."""
    links = _links(data)
    output = draw(st.sampled_from([str(folder / "out.png"), str(folder / "missing" / "a.png"),
                                   str(folder), str(folder / ("x" * 300 + ".png")),
                                   str(folder / "out.txt")]))
    choice = draw(st.sampled_from(["map", "avoid", "maximize", "self-motion", "plot",
                                   "without", "lock", "plan"]))
    if choice == "plan":
        route = folder / draw(st.sampled_from(["route.yaml", "route.csv"]))
        route.write_text(draw(st.sampled_from(PATHS)))
        return ["plan", path, str(route), "--grid", draw(st.sampled_from(["6", "1", "x"])),
                "--method", draw(st.sampled_from(["dp", "fixed", "gradient", "all"])),
                "--json", "-o", str(folder / "plan.yaml")]
    if choice == "map":
        grid = draw(st.sampled_from(["3", "1", "0", "-3", "x", "1e9"]))
        orientation = draw(st.sampled_from(["0", "-10:10:3", "0:360:1e12", "a:b", "nan"]))
        return ["map", path, "--grid", grid, "--orientation", orientation, "--json", "-o",
                output]
    if choice == "avoid":
        lam = draw(st.sampled_from(["2", "1", "-1", "nan", "inf", "1e300"]))
        return ["avoid", path, "--lambda", lam, "--json"]
    if choice == "maximize":
        return ["avoid", path, "--maximize", draw(st.sampled_from(["projective", "distance"])),
                "--json", "-o", str(folder / "new.yaml")]
    if choice == "self-motion":
        return ["self-motion", path, "--json", "-o", output]
    if choice == "plot":
        return ["plot", path, draw(st.sampled_from(["--icr", "--centres", "--circle-diagram"])),
                "-o", output]
    if choice == "without" and links:
        removed = draw(st.lists(st.sampled_from([*links, "zz", ","]), min_size=1, max_size=3))
        return ["icr", path, "--without", ",".join(removed), "--json"]
    return ["icr", path, "--lock", draw(st.sampled_from(["A1", "O2", "5", ""])), "--json"]


def check(args):
    code, out, err = run(args)
    assert code in (0, 2), (args, code, err[-2000:])
    assert "Traceback" not in err, (args, err[-3000:])
    if code == 2:
        said = err.strip() or (args[0] == "validate" and '"problems"' in out)
        assert said, (args, "exit 2 without a message")
    if code == 0 and "--json" in args:
        strict(out)
    if args[0] == "validate" and code == 2:
        # every problem is located, line and column, and says how to fix it
        for report in strict(out):
            for problem in report.get("problems", []):
                assert re.match(r"^.+:\d+:\d+: ", problem), problem
                assert "\n    fix: " in problem, problem
    return code


@pytest.mark.slow
@settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
          suppress_health_check=list(HealthCheck))
@given(data=st.data())
def test_fuzz(data):
    name = data.draw(st.sampled_from(NAMES))
    how = data.draw(st.sampled_from(["structured", "structured", "bytes", "attack"]))
    folder = Path(tempfile.mkdtemp())
    path = folder / "case.yaml"
    parsed = None
    if how == "structured":
        parsed = yaml.safe_load(TEXTS[name])
        for _ in range(data.draw(st.integers(1, 3))):
            # a mutation that meets a value of the wrong shape (from an earlier one) is skipped
            with contextlib.suppress(TypeError, AttributeError, KeyError, IndexError):
                parsed = mutate_data(parsed, data.draw)
        try:
            path.write_text(yaml.safe_dump(parsed, allow_unicode=True))
        except yaml.YAMLError:
            return
    elif how == "bytes":
        path.write_bytes(mutate_bytes(TEXTS[name], data.draw))
    else:
        path.write_text(data.draw(st.sampled_from(ATTACKS)))
    for args in commands(str(path), parsed):
        check(args)
    check(heavy(str(path), parsed, data.draw, folder))


@pytest.mark.parametrize("name", NAMES)
def test_every_command_on_every_bundled_file(name, tmp_path):
    for args in commands(name, yaml.safe_load(TEXTS[name])):
        assert check(args) in (0, 2)


SPEC_VALUES = [None, 0, 1, -1, 2.5, 1e308, ".inf", "x", "3rpr", [], [1, 2], ["1"],
               {"from": 0, "to": 1, "count": 3}, {"from": 0, "to": 1, "count": 0},
               {"from": 0, "to": 1, "count": 10**12}, {"a": 1}, [[1]], "baron2018-rpr"]


@settings(max_examples=max(EXAMPLES // 3, 30), deadline=None, derandomize=True, database=None,
          suppress_health_check=list(HealthCheck))
@given(fields=st.dictionaries(
    st.sampled_from(["mechanism", "poses", "redundant", "design", "measure", "chunk",
                     "colour"]),
    st.one_of(st.sampled_from(SPEC_VALUES), st.dictionaries(
        st.sampled_from(["x", "y", "angle", "z", "P3", "P1.x", "P1.q"]),
        st.sampled_from(SPEC_VALUES), max_size=2)), max_size=5))
def test_fuzz_sweep_specs(fields):
    folder = Path(tempfile.mkdtemp())
    spec = folder / "spec.yaml"
    spec.write_text(yaml.safe_dump({"mechanism": "3rpr", **fields}))
    check(["sweep", str(spec), "--json", "-o", str(folder / "out")])
