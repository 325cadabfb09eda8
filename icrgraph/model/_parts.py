"""A mechanism's parts as the file gives them: its links and its joints.

The joint kinds (:mod:`icrgraph.model._joints`) and the mechanism (:class:`Mechanism`) read
them; neither is needed to build one.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

__all__ = ["Joint", "Link"]


@dataclass(frozen=True)
class Link:
    """A rigid link. ``actuated="length"`` marks a binary link whose pin distance is driven.

    ``range`` is the actuator range (a length) when the link is actuated.

    Attributes
    ----------
    name : str
        Its name in the file.
    label : str
        A short description (``base``, ``crank``).
    actuated : {"length"} or None
        Whether its length is driven.
    range : (float, float) or None
        The actuated length's range.
    description : str
        Free text.

    Examples
    --------
    >>> import icrgraph
    >>> icrgraph.load("3rpr").link("2")
    Link(name='2', label='leg', actuated='length', range=(1.0, 12.0), description='')
    """

    name: str
    label: str = ""
    actuated: Literal["length"] | None = None
    range: tuple[float, float] | None = None
    description: str = ""


@dataclass(frozen=True)
class Joint:
    """A joint between two or more links, of a kind in :data:`~icrgraph.model.KINDS`.

    Revolute (``"R"``), prismatic (``"P"``), pin in a slot (``"slot"``), rolling contact
    (``"rolling"``, with ``centres`` and ``radii``), gear mesh (``"gear"``), cam contact (``"cam"``,
    with ``radius`` and a ``profile``), or a point of one link (``"point"``, which joins nothing: a
    cam profile's centre, or any point to follow).

    ``at`` is the pin centre of an R joint, a point on the slide of a P joint (fixed in its
    second link, the slider), the pin of a slot joint (a point of its second link, on the
    slot of its first), the contact point of a rolling or gear joint, or the follower's
    point of a cam. ``axis`` is the direction of a P joint's slide, of a slot or of a cam's
    flat face, as written (any non-zero length; :attr:`Mechanism.axes` gives unit vectors).
    An R joint with k links is a multiple joint, k - 1 joints in the mobility count.
    ``range`` is the actuator range: radians for an R joint; for a P joint the slide's value,
    the coordinate of ``at`` along the axis from the origin.

    Examples
    --------
    >>> import icrgraph
    >>> cam = icrgraph.load("cam-follower").joint("K")
    >>> cam.type, cam.links, cam.radius, cam.profile, cam.profile_radius
    ('cam', ('2', '3'), 0.5, 'C', 2.5)
    """

    name: str
    type: str
    links: tuple[str, ...]
    at: tuple[float, float]
    axis: tuple[float, float] | None = None
    actuated: bool = False
    range: tuple[float, float] | None = None
    label: str = ""
    description: str = ""
    #: a rolling contact's profile centres (a pin of each link) and radii
    centres: tuple[str, str] | None = None
    radii: tuple[float, float] | None = None
    #: a cam's follower circle about ``at`` (0 for a point), and its profile on the first
    #: link: the point (or pin) at the circle's centre and its radius, or the point of the
    #: face (``profile_radius`` None; the face runs along ``axis``)
    radius: float | None = None
    profile: str | None = None
    profile_radius: float | None = None
