"""Writing the YAML file format: a mechanism as text that reads back to the same mechanism.

Numbers are written with the fewest digits that read back exactly, and angles in degrees
where the file gives degrees (:func:`dump_mechanism`).
"""

from __future__ import annotations

import math
from typing import Any

import yaml

from icrgraph.model._kinds import KINDS

__all__ = ["dump_mechanism"]


def _scalar(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        number = float(value)
        if number.is_integer() and abs(number) < 1e15:
            return str(int(number))
        return repr(number)
    text = str(value)
    dumped = yaml.safe_dump(text, default_flow_style=True, width=10**6).strip()
    return dumped.removesuffix("\n...").strip()


def _name_text(name: str) -> str:
    # A name that YAML reads back as the same integer may stay bare, as authors write it.
    if name.isdigit() and str(int(name)) == name:
        return name
    return _scalar(name)


def _flow(fields: dict[str, Any]) -> str:
    parts = []
    for key, value in fields.items():
        if isinstance(value, list | tuple):
            text = "[" + ", ".join(
                _name_text(v) if key == "links" else _scalar(v) for v in value) + "]"
        elif isinstance(value, dict):   # a cam's profile
            text = _flow(value)
        else:
            text = _scalar(value)
        parts.append(f"{key}: {text}")
    return "{" + ", ".join(parts) + "}"


def _degrees_read_back(radians: float) -> float:
    """Return the angle in degrees that the reader turns back into exactly ``radians``.

    The shortest of the few floats around ``degrees(radians)`` that does (a file's own value, such
    as 37.3, is among them).
    """
    guess = math.degrees(radians)
    short = float(f"{guess:.12g}")
    candidates = [short, guess]
    for _ in range(4):
        candidates += [math.nextafter(candidates[-2], math.inf),
                       math.nextafter(candidates[-1], -math.inf)]
    for value in candidates:
        if math.radians(value) == radians:
            return value
    return guess


def dump_mechanism(mechanism: Any) -> str:
    """Return a mechanism as text in the file format.

    Parameters
    ----------
    mechanism : Mechanism
        What to write (anything with a mechanism's fields: this module sits below the class).

    Returns
    -------
    str
        The YAML text, which :func:`~icrgraph.model.read_mechanism` reads back to the same
        mechanism.

    Examples
    --------
    >>> import icrgraph
    >>> print(dump_mechanism(icrgraph.load("fourbar")).splitlines()[0])
    name: fourbar
    """
    lines = [f"name: {_scalar(mechanism.name)}"]
    for key in ("title", "description", "source", "units"):
        value = getattr(mechanism, key)
        if value:
            lines.append(f"{key}: {_scalar(value)}")
    lines.append(f"ground: {_name_text(mechanism.ground)}")
    if mechanism.platform is not None:
        lines.append(f"platform: {_name_text(mechanism.platform)}")
    if mechanism.redundant:
        lines.append("redundant: [" + ", ".join(map(_name_text, mechanism.redundant)) + "]")
    lines.append("links:")
    for link in mechanism.links:
        fields: dict[str, Any] = {}
        if link.label:
            fields["label"] = link.label
        if link.actuated:
            fields["actuated"] = link.actuated
        if link.range is not None:
            fields["range"] = list(link.range)
        if link.description:
            fields["description"] = link.description
        lines.append(f"  {_name_text(link.name)}: {_flow(fields)}")
    lines.append("joints:")
    for joint in mechanism.joints:
        fields = {"type": joint.type, "links": list(joint.links), "at": list(joint.at)}
        if joint.profile is not None:   # a cam
            if joint.radius:
                fields["radius"] = joint.radius
            fields["profile"] = ({"centre": joint.profile, "radius": joint.profile_radius}
                                 if joint.profile_radius is not None else
                                 {"point": joint.profile, "axis": list(joint.axis)})
        elif joint.axis is not None:
            fields["axis"] = list(joint.axis)
        if joint.centres is not None:
            fields["centres"] = list(joint.centres)
        if joint.radii is not None:
            fields["radii"] = list(joint.radii)
        if joint.actuated:
            fields["actuated"] = True
        if joint.range is not None:
            bounds = joint.range
            if KINDS[joint.type].variable == "angle":
                bounds = tuple(_degrees_read_back(v) for v in bounds)
            fields["range"] = list(bounds)
        if joint.label:
            fields["label"] = joint.label
        if joint.description:
            fields["description"] = joint.description
        lines.append(f"  {_name_text(joint.name)}: {_flow(fields)}")
    return "\n".join(lines) + "\n"
