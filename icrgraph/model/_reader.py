"""Reading the YAML file format, with located, collected problems.

The structure of a file is described once, by the JSON Schema shipped in
``icrgraph/schema/mechanism.schema.json`` (editors use the same file); what a schema cannot
say (names that must exist, connectivity, geometry) is checked here. Every problem in a file
is reported at once.
"""

from __future__ import annotations

import difflib
import json
import math
import re
import warnings
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any, TypeGuard

import numpy as np

from icrgraph._report import radian_like
from icrgraph.errors import MechanismFileError, Problem, UnitsWarning
from icrgraph.model._kinds import KINDS
from icrgraph.model._parts import Joint, Link
from icrgraph.model._yaml import Document, compose_document, read_text

__all__ = ["MAX_COORDINATE", "MAX_JOINTS", "MAX_LINKS", "MIN_SPAN", "read_fields", "schema"]

# Coordinates are refused beyond this, and a mechanism smaller than MIN_SPAN (absolutely, or
# relative to its distance from the origin): past them float64 arithmetic fails.
MAX_COORDINATE = 1e100
MIN_SPAN = 1e-100
# The largest mechanism read: past this the analyses would not end in reasonable time.
MAX_LINKS = 1000
MAX_JOINTS = 2000


@cache
def _schema_text() -> str:
    return resources.files("icrgraph").joinpath("schema/mechanism.schema.json").read_text()


def schema() -> dict[str, Any]:
    """Return the JSON Schema of the mechanism format, as a new dict on every call.

    Editing it changes nothing in icrgraph.

    Returns
    -------
    dict
        The JSON Schema of the mechanism file format.

    Examples
    --------
    >>> schema()["properties"]["ground"]["description"]
    'The fixed link.'
    """
    return json.loads(_schema_text())


@cache
def _validator() -> Any:
    from jsonschema import Draft202012Validator

    return Draft202012Validator(json.loads(_schema_text()))


def _looks_like_path(source: str | Path) -> bool:
    return isinstance(source, Path) or ("\n" not in source and source.endswith((".yaml", ".yml")))


def read_fields(source: str | Path, *, filename: str | None = None,
                trusted: bool = False) -> dict[str, Any]:
    """Read a mechanism file into the fields of a :class:`~icrgraph.model.Mechanism`.

    Every problem is collected first (see :func:`~icrgraph.model.read_mechanism`, which builds
    the mechanism from these fields).

    Parameters
    ----------
    source : str or Path
        A file, or the YAML text itself.
    filename : str, optional
        The name messages give text read from a string.
    trusted : bool
        Whether to skip the schema.

    Returns
    -------
    dict
        The keyword arguments of ``Mechanism``.

    Raises
    ------
    MechanismFileError
        Listing every problem, each with its line, column and fix.

    Examples
    --------
    >>> read_fields("{name: two, ground: 1, links: {1: {}, 2: {}}, "
    ...             "joints: {O: {type: R, links: [1, 2], at: [0, 0]}}}")["ground"]
    '1'
    """
    if _looks_like_path(source):
        filename = filename or str(source)
        text, problem = read_text(source, "mechanism file")
        if problem is not None:
            raise MechanismFileError([problem], filename)
    else:
        text = str(source)
    document = compose_document(text)
    fields = None
    # Go on after duplicate keys or refused tags, so that every problem is reported at once;
    # a syntax error or an explosion leaves nothing sound to check.
    if document.data is not None and not document.exploded:
        fields = _build(document, origin=filename, schema=not trusted)
    if document.problems or fields is None:
        raise MechanismFileError(document.problems or [Problem(
            "the document holds no mechanism", (), "start from a bundled file: icrgraph "
            "show fourbar", 1, 1)], filename)
    for note in document.notes:
        warnings.warn(note.format(filename).replace("\n    fix:", ";"), UnitsWarning,
                      stacklevel=3)
    return fields




# -- checking -----------------------------------------------------------------------------------

def _schema_problems(document: Document) -> list[Problem]:
    problems = []
    for error in _validator().iter_errors(document.data):
        path = tuple(str(p) for p in error.absolute_path)
        problems.append(_explain(document, error, path))
    return problems


def _explain(document: Document, error: Any, path: tuple[str, ...]) -> Problem:
    kind = error.validator
    place = _describe(path)
    if kind == "additionalProperties":
        allowed = sorted(error.schema.get("properties", {}))
        known = set(error.instance) if isinstance(error.instance, dict) else set()
        unknown = sorted(known - set(allowed))
        problems = []
        for name in unknown:
            close = difflib.get_close_matches(name, allowed, n=1)
            hint = f"did you mean {close[0]!r}? " if close else ""
            hint += f"allowed fields are: {', '.join(allowed)}"
            problems.append(
                document.problem(f"unknown field {name!r} in {place}", (*path, name), hint))
        # One error from jsonschema may name several fields; report the first here and the
        # rest as separate problems so that each has its own line.
        document.problems.extend(problems[1:])
        return problems[0]
    if kind == "required":
        missing = error.message.split("'")[1] if "'" in error.message else error.message
        hints = {
            "at": "give the position as at: [x, y]",
            "axis": "a P joint needs the slide direction, e.g. axis: [1, 0]",
            "type": "type: R for a revolute pin, type: P for a prismatic slide",
            "links": "list the links the joint connects, e.g. links: [1, 2]",
            "ground": "name the fixed link, e.g. ground: 1",
            "name": "give the mechanism a short name, e.g. name: my-fourbar",
        }
        return document.problem(
            f"{place} is missing the field {missing!r}", path,
            hints.get(missing, f"add the field {missing!r} (docs/format.md describes it)")
        )
    if kind == "type":
        expected = error.validator_value
        expected = " or ".join(expected) if isinstance(expected, list) else expected
        words = {"number": "a number", "string": "a text", "object": "a mapping of fields",
                 "array": "a list", "boolean": "true or false", "string or integer": "a name"}
        naming = path in (("ground",), ("platform",))
        if naming or (len(path) == 4 and path[0] == "joints" and path[2] == "links"):
            expected = "string or integer"
        hints = {"string or integer": "quote a name that YAML reads as something else: 'on'",
                 "number": "write a number, such as 1.5", "array": "write a list: [x, y]",
                 "object": "write the fields as a mapping: {label: ...}",
                 "string": "write it as text, in quotes if need be",
                 "boolean": "write true or false"}
        return document.problem(
            f"{place} should be {words.get(expected, expected)}, not {error.instance!r}",
            path, hints.get(expected, "see docs/format.md for what the field holds"))
    if kind == "enum":
        choices = ", ".join(map(str, error.validator_value))
        return document.problem(
            f"{place} is {error.instance!r}; it must be one of: {choices}", path,
            f"write one of: {choices}")
    if kind in ("minItems", "maxItems"):
        if path and path[-1] == "links":
            if kind == "maxItems":   # a point
                return document.problem(
                    f"{place} names {len(error.instance)} links; a point is a point of one "
                    "link", path, "name its one link, e.g. links: [2], or make it a joint")
            return document.problem(
                f"{place} names {len(error.instance)} link(s); a joint connects at least two",
                path,
                "list both links the joint connects, e.g. links: [1, 2] (or make it type: "
                "point, a point of one link)",
            )
        return document.problem(
            f"{place} has {len(error.instance)} values; it takes exactly two", path,
            "write it as [x, y] (or [min, max] for a range)",
        )
    if kind == "minProperties":
        if path and path[-1] == "profile":
            return document.problem(f"{place} is empty", path,
                                    "write profile: {centre: POINT, radius: R} for a circle or "
                                    "profile: {point: POINT, axis: [ux, uy]} for a flat face")
        return document.problem(f"{place} is empty", path, "add at least two links and a joint")
    return document.problem(f"{place}: {error.message}", path,
                            "see docs/format.md for what the field holds")


# Names the command line can take as they are (it separates names with commas and spaces).
_NAME = re.compile(r"[^\s,\x00-\x1f\x7f]+")


def _suggest(name: str) -> str:
    return re.sub(r"[\s,\x00-\x1f\x7f]+", "_", name).strip("_") or "link1"


def _describe(path: tuple[str, ...]) -> str:
    if not path:
        return "the mechanism"
    if path[0] == "joints" and len(path) >= 2:
        rest = f" field {'.'.join(path[2:4])!r}" if len(path) >= 3 else ""
        return f"joint {path[1]!r}{rest}"
    if path[0] == "links" and len(path) >= 2:
        rest = f" field {path[2]!r}" if len(path) >= 3 else ""
        return f"link {path[1]!r}{rest}"
    return f"the field {'.'.join(path)!r}"


def _name(document: Document, path: tuple[str, ...], value: Any) -> str:
    return document.texts.get(path, str(value))


def _mapping(value: Any) -> dict[str, Any]:
    """Return the mapping a field holds, or an empty one (the schema reports what it is)."""
    return value if isinstance(value, dict) else {}


def _finite_pair(value: Any) -> TypeGuard[list[float]]:
    return (
        isinstance(value, list)
        and len(value) == 2
        and all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
    )


def _build(document: Document, origin: str | None, schema: bool = True) -> dict[str, Any] | None:
    """Check ``document`` and build the mechanism; problems are collected.

    With ``schema``, against its schema too.
    """
    data = document.data
    if not isinstance(data, dict):
        document.problems.append(
            document.problem("a mechanism file must be a mapping of fields", (),
                             "start from a bundled file: icrgraph show baron2018-rpr")
        )
        return None
    problems = _schema_problems(document) if schema else []
    schema_checked = schema   # what the schema reports (a missing field) is not said twice
    broken = {p.path[:2] for p in problems if len(p.path) >= 2}
    add = problems.append

    document.radians = data.get("angles") == "radians"
    raw_links = _mapping(data.get("links"))
    raw_joints = _mapping(data.get("joints"))
    if _too_large(document, raw_links, raw_joints):
        return None
    _check_names(document, raw_links, raw_joints, add)
    links = _read_links(document, raw_links, broken, add)
    unplaced: set[str] = set()   # joints whose position means nothing
    read = [_read_joint(document, name, fields, raw_links, schema_checked, add, unplaced)
            for name, fields in raw_joints.items()]
    joints = [joint for joint in read if joint is not None]
    # where some joint's links could not be read, the graph-wide checks are left out
    complete = all(isinstance(fields, dict) and isinstance(fields.get("links"), list)
                   for fields in raw_joints.values())
    _check_contacts(document, joints, add)
    _check_cams(document, joints, links, add)
    ground, platform, redundant = _read_roles(document, data, raw_links, raw_joints, add)

    if complete and raw_links and raw_joints:
        _check_graph(document, links, joints, ground, platform, add, unplaced)

    document.problems.extend(problems)
    if document.problems or ground is None:
        return None
    return dict(
        name=str(data.get("name")), links=tuple(links), joints=tuple(joints), ground=ground,
        platform=platform, title=str(data.get("title", "")),
        description=str(data.get("description", "")), source=str(data.get("source", "")),
        units=str(data.get("units", "")), redundant=tuple(redundant), origin=origin,
    )


def _too_large(document: Document, raw_links: dict[str, Any], raw_joints: dict[str, Any]) -> bool:
    for kind, table, limit in (("links", raw_links, MAX_LINKS), ("joints", raw_joints,
                                                                  MAX_JOINTS)):
        if len(table) > limit:
            document.problems.append(document.problem(
                f"the mechanism has {len(table):,} {kind}, more than the {limit:,} icrgraph "
                "analyses in bounded time and memory", (kind,),
                "split it into sub-mechanisms, or check the file was generated as meant"))
            return True
    return False


def _check_names(document: Document, raw_links: dict[str, Any], raw_joints: dict[str, Any],
                 add: Any) -> None:
    for kind, table in (("link", raw_links), ("joint", raw_joints)):
        for name in table:
            if not _NAME.fullmatch(name):
                add(document.problem(
                    f"the {kind} name {name!r} holds a space, a comma or a control character "
                    "(or is empty): the command line could not name it",
                    (f"{kind}s", name),
                    "rename it with letters, digits and - _ . only, e.g. "
                    f"{_suggest(name)!r}"))


def _read_links(document: Document, raw_links: dict[str, Any], broken: set[tuple[str, ...]],
                add: Any) -> list[Link]:
    links: list[Link] = []
    for name, fields in raw_links.items():
        fields = fields if isinstance(fields, dict) else {}
        if ("links", name) in broken:
            fields = {k: v for k, v in fields.items() if k in ("label", "description")}
        bounds = _range(document, ("links", name), fields, add, angle=False)
        if bounds is not None and fields.get("actuated") is None:
            add(document.problem(
                f"link {name!r} has a range but is not actuated", ("links", name, "range"),
                "add actuated: length, or remove the range"))
        links.append(Link(name=name, label=str(fields.get("label", "")),
                          actuated=fields.get("actuated"), range=bounds,
                          description=str(fields.get("description", ""))))
    return links


def _read_joint(document: Document, name: str, fields: Any, raw_links: dict[str, Any],
                schema_checked: bool, add: Any, unplaced: set[str]) -> Joint | None:
    """Read one joint; None where it is not a mapping."""
    link_names = list(raw_links)
    path = ("joints", name)
    if not isinstance(fields, dict):
        return None
    members_raw = fields.get("links")
    members: list[str] = []
    if isinstance(members_raw, list):
        members = [_name(document, (*path, "links", str(i)), v)
                   for i, v in enumerate(members_raw)]
    for i, member in enumerate(members):
        if member not in raw_links:
            close = difflib.get_close_matches(member, link_names, n=1)
            add(document.problem(
                f"joint {name!r} names the unknown link {member!r}",
                (*path, "links", str(i)),
                (f"did you mean {close[0]!r}? " if close else "")
                + f"links are: {', '.join(link_names)}"))
        elif members.index(member) != i:
            add(document.problem(
                f"joint {name!r} names link {member!r} twice", (*path, "links", str(i)),
                "list each link once"))
    kind = fields.get("type")
    joint_kind = KINDS.get(kind) if isinstance(kind, str) else None
    if joint_kind is not None and joint_kind.max_links is not None and (
            len(members) > joint_kind.max_links):
        add(document.problem(
            f"{kind} joint {name!r} connects {len(members)} links; a "
            f"{joint_kind.title} joint joins exactly "
            f"{'two' if joint_kind.max_links == 2 else joint_kind.max_links}", (*path, "links"),
            f"split it into one {kind} joint per pair of links"))
    if fields.get("actuated") and joint_kind is not None and joint_kind.variable is None:
        add(document.problem(
            f"{kind} joint {name!r} is actuated, but a {joint_kind.title} has no single "
            f"joint variable to drive ({joint_kind.freedoms} freedoms)", (*path, "actuated"),
            "drive a revolute or prismatic joint of the mechanism instead"))
    if fields.get("actuated") and len(members) > 2:
        add(document.problem(
            f"actuated joint {name!r} connects {len(members)} links: which pair is driven "
            "is ambiguous", (*path, "actuated"),
            "split the multiple joint so that the driven pair has a joint of its own"))
    at = fields.get("at")
    point = (0.0, 0.0)
    if joint_kind is None or not (_finite_pair(at) and all(map(math.isfinite, at))):
        unplaced.add(name)  # its position means nothing: keep it out of geometric checks
    if _finite_pair(at):
        if not all(math.isfinite(v) for v in at):
            add(document.problem(f"joint {name!r} has a non-finite position {at!r}",
                                 (*path, "at"), "give finite numbers: at: [x, y]"))
        elif max(abs(float(v)) for v in at) > MAX_COORDINATE:
            unplaced.add(name)
            add(document.problem(
                f"joint {name!r} is at {at!r}, beyond ±{MAX_COORDINATE:g}: icrgraph's "
                "arithmetic squares lengths, which would overflow", (*path, "at"),
                "give the coordinates in a larger unit (metres instead of micrometres)"))
        else:
            point = (float(at[0]), float(at[1]))
    own = joint_kind.fields if joint_kind is not None else ()
    axis = None
    cam: tuple[float | None, str | None, float | None] = (None, None, None)
    if "profile" in own:   # a cam: its axis is its face's, in its profile
        cam, axis = _cam(document, path, fields, add)
    elif "axis" in own:
        axis = _axis(document, path, fields, add, schema_checked)
    for key in KIND_FIELDS:   # a field of other kinds
        if key in fields and joint_kind is not None and key not in own:
            having = [k.code for k in KINDS.values() if key in k.fields]
            add(document.problem(
                f"{kind} joint {name!r} has the field {key!r}; only {' and '.join(having)} "
                "joints have it" + (" (a cam's flat face gives its axis in its profile)"
                        if key == "axis" else ""), (*path, key),
                f"remove it, or make it type: {' or type: '.join(having)}"
                + (", or write profile: {point: POINT, axis: [ux, uy]} for a cam's face"
                   if key == "axis" else "")))
    actuated = fields.get("actuated") is True
    bounds = _range(document, path, fields, add,
                    angle=joint_kind is not None and joint_kind.variable == "angle")
    if bounds is not None and not actuated:
        add(document.problem(f"joint {name!r} has a range but is not actuated",
                             (*path, "range"), "add actuated: true, or remove the range"))
    centres, radii = None, None
    if "centres" in own:
        centres, radii = _profiles(document, path, fields, add)
    return Joint(name=name, type=joint_kind.code if joint_kind is not None else "R",
                        links=tuple(members), at=point, axis=axis, actuated=actuated,
                        range=bounds, label=str(fields.get("label", "")),
                        description=str(fields.get("description", "")),
                        centres=centres, radii=radii, radius=cam[0], profile=cam[1],
                        profile_radius=cam[2])


def _read_roles(document: Document, data: dict[str, Any], raw_links: dict[str, Any],
                raw_joints: dict[str, Any], add: Any) -> tuple[Any, Any, list[str]]:
    """Read the ground, the platform and the redundant parameters."""
    link_names = list(raw_links)
    ground = _name(document, ("ground",), data.get("ground")) if "ground" in data else None
    platform = _name(document, ("platform",), data["platform"]) if "platform" in data else None
    for role, value in (("ground", ground), ("platform", platform)):
        if value is not None and raw_links and value not in raw_links:
            add(document.problem(f"the {role} {value!r} is not a link", (role,),
                                 f"name one of the links: {', '.join(link_names)}"))
    redundant: list[str] = []
    if isinstance(data.get("redundant"), list):
        known = set(raw_joints) | {n for n, f in raw_links.items()
                                   if isinstance(f, dict) and f.get("actuated")}
        for i, value in enumerate(data["redundant"]):
            name = _name(document, ("redundant", str(i)), value)
            redundant.append(name)
            if raw_joints and name not in known:
                add(document.problem(
                    f"the redundant parameter {name!r} is neither a joint nor an actuated link",
                    ("redundant", str(i)),
                    "name a joint (its angle or slide) or an actuated link (its length)"))
    if ground is not None and ground == platform:
        add(document.problem("the ground and the platform are the same link", ("platform",),
                             "the platform is the moving end-effector link"))
    return ground, platform, redundant


def _profiles(document: Document, path: tuple[str, ...], fields: dict[str, Any], add: Any
              ) -> tuple[tuple[str, str] | None, tuple[float, float] | None]:
    """Return a rolling joint's profile centres (joint names) and radii, as written."""
    centres = fields.get("centres")
    radii = fields.get("radii")
    names = None
    if isinstance(centres, list) and len(centres) == 2:
        names = (_name(document, (*path, "centres", "0"), centres[0]),
                 _name(document, (*path, "centres", "1"), centres[1]))
    values = None
    if _finite_pair(radii):
        if not all(math.isfinite(v) for v in radii) or 0 in radii:
            add(document.problem(f"joint {path[-1]!r} has radii {radii!r}: each must be a "
                                 "non-zero finite number", (*path, "radii"),
                                 "give the two profiles' radii, negative for an internal one"))
        else:
            values = (float(radii[0]), float(radii[1]))
    return names, values


#: the fields of a joint that only some kinds have
KIND_FIELDS = tuple(dict.fromkeys(f for k in KINDS.values() for f in k.fields))


def _axis(document: Document, path: tuple[str, ...], fields: dict[str, Any], add: Any,
          schema_checked: bool) -> tuple[float, float] | None:
    """Return a slide's or slot's axis, as written."""
    name, kind = path[-1], fields.get("type")
    raw_axis = fields.get("axis")
    what = KINDS[str(kind)].title   # read for a slide or slot kind only
    if _finite_pair(raw_axis):
        if not all(math.isfinite(v) for v in raw_axis):
            add(document.problem(f"joint {name!r} has a non-finite axis {raw_axis!r}",
                                 (*path, "axis"), "give a direction such as [1, 0]"))
        elif math.hypot(*raw_axis) == 0:
            add(document.problem(f"{kind} joint {name!r} has a zero axis", (*path, "axis"),
                                 f"give the {what} joint's direction, e.g. axis: [1, 0]"))
        else:
            return (float(raw_axis[0]), float(raw_axis[1]))
    elif "axis" not in fields and not schema_checked:
        add(document.problem(f"{kind} joint {name!r} has no axis", path,
                             f"give the {what} joint's direction, e.g. axis: [1, 0]"))
    return None


def _cam(document: Document, path: tuple[str, ...], fields: dict[str, Any], add: Any
         ) -> tuple[tuple[float, str | None, float | None], tuple[float, float] | None]:
    """Return a cam's follower radius, profile point, profile radius and face axis.

    As written: the profile point is a joint name, the profile radius None for a flat face.
    """
    radius = fields.get("radius", 0.0)
    if not isinstance(radius, (int, float)) or isinstance(radius, bool):
        radius = math.nan   # the schema says what is wrong
    elif not (math.isfinite(radius) and radius >= 0):
        add(document.problem(f"cam joint {path[-1]!r} has radius {radius!r}: the follower's "
                             "circle needs a finite radius of 0 or more", (*path, "radius"),
                             "give the roller's radius, or 0 for a knife edge or a point"))
        radius = math.nan
    (radius, name, size), axis = _cam_profile(document, path, fields, add, float(radius))
    if math.isnan(radius):   # no touching to check without the roller's radius
        return (0.0, None, None), None
    return (radius, name, size), axis


def _cam_profile(document: Document, path: tuple[str, ...], fields: dict[str, Any], add: Any,
                 radius: float) -> tuple[tuple[float, str | None, float | None],
                                         tuple[float, float] | None]:
    """Return a cam's profile, as :func:`_cam` returns it with the follower's ``radius``."""
    profile = fields.get("profile")
    if not isinstance(profile, dict):
        return (float(radius), None, None), None   # the schema says it is missing
    where = (*path, "profile")
    circle = set(profile) == {"centre", "radius"}
    if not circle and set(profile) != {"point", "axis"}:
        add(document.problem(f"cam joint {path[-1]!r}: its profile is neither a circle nor a "
                             "flat face", where, "write profile: {centre: POINT, radius: R} "
                             "for a circle or profile: {point: POINT, axis: [ux, uy]} for a "
                             "flat face, POINT a point (type: point) or pin of the first link"))
        return (float(radius), None, None), None
    key = "centre" if circle else "point"
    name = _name(document, (*where, key), profile[key])
    if circle:
        size = profile["radius"]
        if not isinstance(size, (int, float)) or isinstance(size, bool):
            return (float(radius), None, None), None   # the schema says what is wrong
        if not (math.isfinite(size) and size > 0):
            add(document.problem(f"cam joint {path[-1]!r}: its profile's radius {size!r} "
                                 "must be a finite number above 0", (*where, "radius"),
                                 "give the circle's radius, e.g. radius: 2"))
            return (float(radius), None, None), None
        return (float(radius), name, float(size)), None
    axis = profile["axis"]
    if not _finite_pair(axis):
        return (float(radius), None, None), None   # the schema says what is wrong
    if not all(math.isfinite(v) for v in axis) or math.hypot(*axis) == 0:
        add(document.problem(f"cam joint {path[-1]!r} has the face axis {axis!r}",
                             (*where, "axis"), "give the face's direction, e.g. axis: [1, 0]"))
        return (float(radius), None, None), None
    return (float(radius), name, None), (float(axis[0]), float(axis[1]))


def _check_cams(document: Document, joints: list[Joint], links: list[Link], add: Any
                ) -> None:
    """Check that a cam's profile is carried by its first link and touches the follower."""
    lengths = {link.name for link in links if link.actuated == "length"}
    by_name = {j.name: j for j in joints}
    placed = [j for j in joints if not KINDS[j.type].contact]
    span = _span(placed) if len(placed) > 1 else 1.0
    for joint in joints:
        if joint.profile is None or len(joint.links) != 2:
            continue
        path = ("joints", joint.name)
        cam = joint.links[0]
        if set(joint.links) & lengths:
            add(document.problem(f"cam joint {joint.name!r} is on an actuated length",
                                 (*path, "links"), "put the profile and the follower on rigid "
                                 "links (an actuated length is two bodies)"))
            continue
        at, r = np.array(joint.at), joint.radius or 0.0
        key = "centre" if joint.profile_radius is not None else "point"
        holder = by_name.get(joint.profile)
        if holder is None or not KINDS[holder.type].carries(holder.links, cam):
            add(document.problem(
                f"cam joint {joint.name!r}: its profile's {key} {joint.profile!r} is not a "
                f"point of link {cam!r}", (*path, "profile", key),
                f"add a joint {{type: point, links: [{cam}], at: [x, y]}} and name it here, "
                f"or name a pin of link {cam!r}"))
            continue
        p = np.array(holder.at)
        if joint.profile_radius is None:
            if joint.axis is not None:   # (a face without an axis is reported already)
                u = np.array(joint.axis) / math.hypot(*joint.axis)
                gap = abs(float(-u[1] * (at - p)[0] + u[0] * (at - p)[1]))
                if abs(gap - r) > 1e-6 * span:
                    add(document.problem(
                        f"cam joint {joint.name!r} does not touch: the follower's circle "
                        f"(radius {r:g} about at) is {gap:.6g} from the face, not {r:g}",
                        (*path, "at"), "put the face's point where the roller touches it, or "
                        "move at to the roller's radius from the face"))
            continue
        size = joint.profile_radius
        gap = float(np.hypot(*(at - p)))
        if min(abs(gap - (size + r)), abs(gap - abs(size - r))) > 1e-6 * span or (
                gap <= 1e-9 * span):
            add(document.problem(
                f"cam joint {joint.name!r} does not touch: the follower's circle (radius {r:g}"
                f" about at) is {gap:.6g} from the profile's centre, not {size + r:g} "
                f"(outside) or {abs(size - r):g} (inside)", (*path, "at"),
                "put at the profile's radius plus the roller's from the profile's centre"))


def _check_contacts(document: Document, joints: list[Joint], add: Any) -> None:
    """Check that a rolling joint's centres are pins of its links and its profiles touch."""
    by_name = {j.name: j for j in joints}
    placed = [j for j in joints if not KINDS[j.type].contact]
    span = _span(placed) if len(placed) > 1 else 1.0
    for joint in joints:
        if not KINDS[joint.type].contact or joint.centres is None or (
                joint.radii is None):
            continue
        path = ("joints", joint.name)
        centres = []
        for side, (pin, link) in enumerate(zip(joint.centres, joint.links, strict=False)):
            other = by_name.get(pin)
            if other is None or not KINDS[other.type].pin or link not in other.links:
                add(document.problem(
                    f"{joint.type} joint {joint.name!r}: centre {pin!r} is not a pin (R joint) of "
                    f"link {link!r}", (*path, "centres", str(side)),
                    f"name the R joint at the centre of link {link!r}'s profile"))
            else:
                centres.append(np.array(other.at))
        if len(centres) != 2:
            continue
        at = np.array(joint.at)
        gaps = [abs(float(np.hypot(*(at - c))) - abs(r))
                for c, r in zip(centres, joint.radii, strict=True)]
        inside = float(np.dot(at - centres[0], at - centres[1]))
        u, w = centres[1] - centres[0], at - centres[0]
        cross = float(u[0] * w[1] - u[1] * w[0])
        external = joint.radii[0] > 0 and joint.radii[1] > 0
        if max(gaps) > 1e-6 * span or abs(cross) > 1e-6 * span * span or (
                (inside > 0) == external):
            add(document.problem(
                f"{joint.type} joint {joint.name!r} does not touch: its contact point is "
                f"{np.hypot(*(at - centres[0])):.6g} and {np.hypot(*(at - centres[1])):.6g} "
                f"from the profiles' centres, whose radii are {joint.radii[0]:g} and "
                f"{joint.radii[1]:g}", (*path, "at"),
                "put the contact point on the line of the centres, at each radius from its "
                "centre (between them for two external profiles)"))


def _range(document: Document, path: tuple[str, ...], fields: dict[str, Any], add: Any,
           angle: bool) -> tuple[float, float] | None:
    value = fields.get("range")
    if not _finite_pair(value):
        return None
    low, high = float(value[0]), float(value[1])
    if angle and not document.radians and radian_like(low, high):
        document.notes.append(document.problem(
            f"the range [{value[0]}, {value[1]}] is read in degrees ({low:g} deg to "
            f"{high:g} deg), a span of {high - low:g} deg: it looks like radians",
            (*path, "range"), "write the range in degrees, or add angles: radians to the file"))
    if not (math.isfinite(low) and math.isfinite(high)):
        add(document.problem(f"the range {value!r} is not finite", (*path, "range"),
                             "give finite bounds [min, max]"))
        return None
    if low >= high:
        add(document.problem(f"the range {value!r} is empty: min must be below max",
                             (*path, "range"), "write it as [min, max]"))
        return None
    return (math.radians(low), math.radians(high)) if angle and not document.radians else (
        low, high)


def _check_graph(document: Document, links: list[Link], joints: list[Joint],
                 ground: str | None, platform: str | None, add: Any,
                 unplaced: set[str]) -> None:
    from icrgraph._graphs import connected_parts

    known = {link.name for link in links}
    edges = []
    joints_of: dict[str, list[Joint]] = {name: [] for name in known}
    for joint in joints:
        members = [m for m in joint.links if m in known]
        for m in dict.fromkeys(members):
            joints_of[m].append(joint)
        if members:
            edges += [(members[0], m) for m in members[1:]]
    for link in links:
        if not joints_of[link.name]:
            add(document.problem(f"link {link.name!r} has no joint", ("links", link.name),
                                 "connect it with a joint, or remove it"))
    parts = [part for part in connected_parts(known, edges) if any(joints_of[n] for n in part)]
    if len(parts) > 1:
        anchor = ground if ground in known else None
        main = next((p for p in parts if anchor in p), max(parts, key=len))
        apart = sorted(set().union(*(p for p in parts if p is not main)))
        add(document.problem(
            f"the mechanism is not connected: links {', '.join(apart)} are cut off from "
            f"{'the ground' if anchor else 'the rest'}", ("links", apart[0]),
            "add the joint that connects them, or remove them"))
    placed = [j for j in joints if j.name not in unplaced]
    span = _span(placed) if len(placed) > 1 else 1.0
    largest = max((max(abs(j.at[0]), abs(j.at[1])) for j in placed), default=0.0)
    if 0 < span < MIN_SPAN * max(largest, 1.0) or (0 < span < MIN_SPAN):
        add(document.problem(
            f"the joints span {span:.3g}, too small to compute with (below {MIN_SPAN:g}, or "
            f"{MIN_SPAN:g} of their distance from the origin): differences of coordinates "
            "would underflow or lose every digit", ("joints",),
            "give the coordinates in a smaller unit (micrometres instead of metres), or "
            "nearer the origin"))
    scale = max(span, 1e-300)
    for link in links:
        pins = [j for j in joints_of[link.name] if KINDS[j.type].pin]
        if link.actuated == "length":
            others = [j for j in joints_of[link.name] if not KINDS[j.type].pin]
            if len(pins) != 2 or others:
                add(document.problem(
                    f"link {link.name!r} has an actuated length but is not a binary link "
                    f"between two R joints (it has {len(pins)} R and {len(others)} other "
                    "joints)",
                    ("links", link.name, "actuated"),
                    "an actuated length is an RPR leg: exactly two pins; model other drives "
                    "with actuated: true on a joint"))
            for role in (ground, platform):
                if link.name == role:
                    add(document.problem(
                        f"link {link.name!r} is the ground or platform and cannot be an "
                        "actuated length", ("links", link.name, "actuated"),
                        "make the leg a link of its own"))
        placed = [j for j in pins if j.name not in unplaced]
        for a in range(len(placed)):
            for b in range(a + 1, len(placed)):
                gap = math.dist(placed[a].at, placed[b].at)
                if gap <= 1e-9 * scale:
                    add(document.problem(
                        f"link {link.name!r} has two pins, {placed[a].name!r} and "
                        f"{placed[b].name!r}, at the same point {list(placed[a].at)}",
                        ("joints", placed[b].name, "at"),
                        "two pins of one rigid link must be apart; if several links share "
                        "one pin, write one multiple joint: links: [a, b, c]"))


def _span(joints: list[Joint]) -> float:
    if not joints:
        return 1.0
    xs = [j.at[0] for j in joints]
    ys = [j.at[1] for j in joints]
    return math.hypot(max(xs) - min(xs), max(ys) - min(ys)) or 1.0
