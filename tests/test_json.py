"""Every ``--json`` output of every command on every bundled mechanism is strict JSON: no
NaN, no Infinity; an undefined value is null with its reason beside it."""

from __future__ import annotations

import json
import re

import pytest

import icrgraph
from icrgraph.cli import main


def strict(text):
    def refuse(constant):
        raise ValueError(f"{constant} is not JSON")
    return json.loads(text, parse_constant=refuse)


def nulls_have_reasons(data, undefined=None, path=""):
    """Every null in ``data`` is explained in an ``undefined`` mapping at its level or above
    (by its path from there)."""
    if isinstance(data, dict):
        undefined = {**(undefined or {}), **{f"{path}{k}": v for k, v in
                                              (data.get("undefined") or {}).items()}}
        for key, value in data.items():
            if key != "undefined":
                nulls_have_reasons(value, undefined, f"{path}{key}.")
    elif isinstance(data, list):
        for i, value in enumerate(data):
            nulls_have_reasons(value, undefined, f"{path[:-1]}[{i}].")
    elif data is None and not path.startswith("platform."):   # no platform: a name, absent
        here = path[:-1]
        known = undefined or {}
        assert any(here == k or here.endswith("." + k) or k.endswith(here.split(".", 1)[-1])
                   for k in known), f"{here} is null without a reason"


def run(capsys, args):
    code = main(args)
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    if code == 0:
        data = strict(out)
        nulls_have_reasons(data)
        return data
    assert code == 2 and err, args
    return None


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow)
                                  if n == "slotted-3rpr" else n      # 5 s: the slow tier
                                  for n in icrgraph.bundled_names()])
def test_every_json_output_is_strict(name, tmp_path, capsys):
    m = icrgraph.load(name)
    run(capsys, ["info", name, "--json"])
    icr = run(capsys, ["icr", name, "--json"])
    if icr is not None:
        pair = f"{m.ground},{m.platform or m.links[1].name}"
        run(capsys, ["derive", name, pair, "--json"])
    if m.platform is None:
        return
    analysis = run(capsys, ["analyze", name, "--json"])
    if analysis is None:
        return
    for sub in analysis["topology"]["submechanisms"]:
        run(capsys, ["icr", name, "--without", ",".join(sub["removed"]), "--json"])
    run(capsys, ["map", name, "--grid", "3", "--json", "-o", str(tmp_path / "map.png")])
    if analysis["redundancy"]["kinematic"]:
        run(capsys, ["avoid", name, "--lambda", "2", "--json"])
        run(capsys, ["self-motion", name, "--json", "-o", str(tmp_path / "self.png")])


def test_the_other_commands(tmp_path, capsys):
    listed = run(capsys, ["list", "--json"])
    assert [row["name"] for row in listed] == icrgraph.bundled_names()
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nground: 1\nlinks: {1: {}}\njoints: {}\n")
    assert main(["validate", str(bad), "--json"]) == 2
    report = strict(capsys.readouterr().out)
    assert report[0]["ok"] is False and report[0]["problems"]
    spec = tmp_path / "study.yaml"
    spec.write_text("mechanism: 3rpr\nposes:\n  x: [4, 5, 30]\n  y: [3]\nchunk: 2\n")
    summary = run(capsys, ["sweep", str(spec), "--json"])
    assert summary["points"] == 3 and 0 < summary["reachable"] < 1


def test_undefined_values_are_null_with_a_reason(capsys):
    data = run(capsys, ["analyze", "fourbar", "--json"])
    assert data["measures"]["distance"] is None
    assert "distinct platform centre" in data["undefined"]["measures.distance"]
    data = run(capsys, ["analyze", "4rpr", "--json"])
    assert data["jacobian"]["determinant"] is None
    assert "not square" in data["undefined"]["jacobian.determinant"]
    assert data["jacobian"]["volume"] > 0


def test_a_linkage_gets_no_jacobian_and_no_legs(capsys):
    """A four-bar with its coupler named the platform is a linkage of mobility 1: its platform
    moves as its crank drives it, so robot outputs (J, legs) do not apply."""
    data = run(capsys, ["analyze", "fourbar", "--json"])
    assert data["jacobian"] is None and "linkage" in data["undefined"]["jacobian"]
    assert data["inverse"]["legs"] == [] and data["inverse"]["nearest"] is None
    assert main(["analyze", "fourbar"]) == 0
    out = capsys.readouterr().out
    assert "1/cond(J)" not in out and "Jacobian:" not in out and "leg " not in out
    assert "a linkage" in out


def test_one_length_per_output_each_named(capsys):
    assert main(["analyze"]) == 0
    out = capsys.readouterr().out
    sizes = set(re.findall(r"size s = ([0-9.]+)", out))
    assert len(sizes) == 1 and "of L," not in out   # the measures' unit: the size s
    assert out.count("L = 1 (docs/singularity.md)") == 1   # the Jacobian's own L
