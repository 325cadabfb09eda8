"""The immutable mechanism model: links, joints and the joint positions of one configuration.

A :class:`Mechanism` is topology plus geometry. It never changes; a new configuration is a new
``Mechanism`` (:meth:`Mechanism.with_configuration`), and everything computed on it (centres,
mobility, measures) lives in separate result objects.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from icrgraph._files import check_outputs, write_atomic
from icrgraph._memo import memo
from icrgraph._report import drawing
from icrgraph.errors import ArgumentError, NoPlatformError, UnknownNameError
from icrgraph.model._kinds import KINDS
from icrgraph.model._parts import Joint, Link
from icrgraph.model._reader import read_fields
from icrgraph.model._writer import dump_mechanism

__all__ = ["Mechanism", "read_mechanism", "write_mechanism"]


@dataclass(frozen=True)
class Mechanism:
    """A planar mechanism: named links, joints, which link is fixed and which is the platform.

    Build one with :meth:`from_yaml` (or :func:`icrgraph.load`, which also takes bundled
    names); it is checked when built and immutable afterwards. ``redundant`` optionally
    names the joints (or actuated links) whose variables parametrise the self-motion.

    Examples
    --------
    >>> import icrgraph
    >>> robot = icrgraph.load("baron2018-rpr")
    >>> robot.ground, robot.platform, len(robot.links), len(robot.joints)
    ('1', '7', 7, 7)
    >>> robot.joint("P6").links
    ('3', '5', '7')
    """

    name: str
    links: tuple[Link, ...]
    joints: tuple[Joint, ...]
    ground: str
    platform: str | None = None
    title: str = ""
    description: str = ""
    source: str = ""
    units: str = ""
    redundant: tuple[str, ...] = ()
    origin: str | None = field(default=None, compare=False)
    #: the values of its memos (icrgraph._memo), outside equality, hashing and the repr
    _memo: dict[str, Any] = field(default_factory=dict, init=False, repr=False, compare=False)

    # -- construction and export ------------------------------------------------------------
    @classmethod
    def from_yaml(cls, source: str | Path, *, filename: str | None = None) -> Mechanism:
        """Read a mechanism from a YAML file path, or from YAML text if ``source`` is text.

        Raises :class:`~icrgraph.errors.MechanismFileError` listing every problem, each with
        its line and column.

        Parameters
        ----------
        source : str or Path
            A file, or the YAML text itself.
        filename : str, optional
            The name messages give text read from a string.

        Returns
        -------
        Mechanism
            The mechanism, checked.

        Examples
        --------
        >>> m = Mechanism.from_yaml("{name: bar, ground: 1, links: {1: {}, 2: {}}, "
        ...                          "joints: {O: {type: R, links: [1, 2], at: [0, 0]}}}")
        >>> m.link_names
        ('1', '2')
        """
        return read_mechanism(source, filename=filename)

    def to_yaml(self, path: str | Path | None = None, *, overwrite: bool = False) -> str:
        """Return the mechanism in the file format, as text; also write it to ``path`` if given.

        An existing file is never replaced unless ``overwrite=True``.

        Parameters
        ----------
        path : str or Path, optional
            A file to write it to as well.
        overwrite : bool
            Whether to replace an existing file.

        Returns
        -------
        str
            The text, which :meth:`from_yaml` reads back to the same mechanism.

        Examples
        --------
        >>> import icrgraph
        >>> m = icrgraph.load("fourbar")
        >>> Mechanism.from_yaml(m.to_yaml()) == m
        True
        """
        return write_mechanism(self, path, overwrite=overwrite)

    # -- lookups ----------------------------------------------------------------------------
    @memo
    def _link_index(self) -> dict[str, int]:
        return {link.name: i for i, link in enumerate(self.links)}

    @memo
    def _joint_index(self) -> dict[str, int]:
        return {joint.name: i for i, joint in enumerate(self.joints)}

    @property
    def link_names(self) -> tuple[str, ...]:
        """The links' names, in file order."""
        return tuple(link.name for link in self.links)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The joints' names, in file order."""
        return tuple(joint.name for joint in self.joints)

    def link(self, name: str | int) -> Link:
        """Return the link named ``name`` (see :meth:`link_index` for the error).

        Parameters
        ----------
        name : str or int
            The link's name.

        Returns
        -------
        Link
            The link.

        Examples
        --------
        >>> import icrgraph
        >>> icrgraph.load("3rpr").link("2").actuated
        'length'
        """
        return self.links[self.link_index(name)]

    def joint(self, name: str | int) -> Joint:
        """Return the joint named ``name`` (see :meth:`joint_index` for the error).

        Parameters
        ----------
        name : str or int
            The joint's name.

        Returns
        -------
        Joint
            The joint.

        Examples
        --------
        >>> import icrgraph
        >>> icrgraph.load("fourbar").joint("O2").actuated
        True
        """
        return self.joints[self.joint_index(name)]

    def locked(self, names: Iterable[str]) -> Mechanism:
        """Return the mechanism with the actuators ``names`` held where they are.

        A held joint makes its links one (named after the ground, or the first), a held length
        makes its link rigid: a linkage of mobility 2 with one of its two inputs held is one
        of mobility 1, which a drive, its centrodes and its toggles can follow. The held
        joint stays as a point of the merged link.

        Parameters
        ----------
        names : collection of str
            Actuated joints or actuated links.

        Returns
        -------
        Mechanism
            The mechanism with those actuators held (its name says which).

        Raises
        ------
        UnknownNameError
            If a name is not an actuator.

        Examples
        --------
        >>> import icrgraph
        >>> m = icrgraph.load("3rrr").locked(["A1"])
        >>> m.name, len(m.links), [a.name for a in m.actuators]
        ('3rrr (A1 held)', 7, ['A2', 'A3'])
        """
        import yaml

        names = list(dict.fromkeys(str(n) for n in names))
        actuators = [a.name for a in self.actuators]
        unknown = [n for n in names if n not in actuators]
        if unknown:
            raise UnknownNameError(f"{', '.join(unknown)}: not an actuator of {self.name}; its "
                                   f"actuators: {', '.join(actuators) or 'none'}")
        if not names:
            return self
        data = yaml.safe_load(self.to_yaml())
        data["links"] = {str(name): fields for name, fields in data["links"].items()}
        parent = {name: name for name in data["links"]}

        def root(link: str) -> str:
            while parent[link] != link:
                link = parent[link]
            return link

        for name in names:
            if name in data["joints"]:
                first, *rest = (root(str(link)) for link in data["joints"][name]["links"])
                for other in rest:
                    keep, gone = (other, first) if other == self.ground else (first, other)
                    parent[gone] = keep
                    first = keep
            else:
                data["links"][name].pop("actuated", None)
        merged = {str(link): root(str(link)) for link in data["links"]}
        data["links"] = {link: fields for link, fields in data["links"].items()
                         if merged[str(link)] == str(link)}
        for name, fields in data["joints"].items():
            links = list(dict.fromkeys(merged[str(link)] for link in fields["links"]))
            if name in names or (len(links) == 1 and fields["type"] in ("R", "P")):
                data["joints"][name] = {"type": "point", "links": links[:1], "at": fields["at"]}
            else:
                fields["links"] = links
        for role in ("ground", "platform"):
            if data.get(role) is not None:
                data[role] = merged[str(data[role])]
        if data.get("redundant"):
            data["redundant"] = [r for r in data["redundant"] if r not in names]
        data["name"] = f"{self.name} ({', '.join(names)} held)"
        return Mechanism.from_yaml(yaml.safe_dump(data, sort_keys=False))

    def require_platform(self, why: str) -> str:
        """Return the platform's name, or raise :class:`~icrgraph.errors.NoPlatformError`.

        Parameters
        ----------
        why : str
            What needs the platform, for the message ("a robot's analysis compares ...").

        Returns
        -------
        str
            The platform link's name.

        Raises
        ------
        NoPlatformError
            If the file names no platform.

        Examples
        --------
        >>> import icrgraph
        >>> icrgraph.load("baron2018-rpr").require_platform("the example")
        '7'
        """
        if self.platform is None:
            raise NoPlatformError(f"{self.name} names no platform: {why} (add platform: LINK "
                                  "to the file)")
        return self.platform

    def link_index(self, name: str | int) -> int:
        """Position of link ``name`` in :attr:`links`.

        Parameters
        ----------
        name : str or int
            The link's name.

        Returns
        -------
        int
            Its position in :attr:`links`.

        Raises
        ------
        UnknownNameError
            If there is no such link; the message lists the links.

        Examples
        --------
        >>> import icrgraph
        >>> icrgraph.load("fourbar").link_index("3")
        2
        """
        try:
            return self._link_index[str(name)]
        except KeyError:
            raise UnknownNameError(f"{self.name} has no link {str(name)!r}; links: "
                                   f"{', '.join(self.link_names)}") from None

    def joint_index(self, name: str | int) -> int:
        """Position of joint ``name`` in :attr:`joints`.

        Parameters
        ----------
        name : str or int
            The joint's name.

        Returns
        -------
        int
            Its position in :attr:`joints`.

        Raises
        ------
        UnknownNameError
            If there is no such joint; the message lists the joints.

        Examples
        --------
        >>> import icrgraph
        >>> icrgraph.load("fourbar").joint_index("A")
        1
        """
        try:
            return self._joint_index[str(name)]
        except KeyError:
            raise UnknownNameError(f"{self.name} has no joint {str(name)!r}; joints: "
                                   f"{', '.join(self.joint_names)}") from None

    def joints_of(self, link: str | int) -> tuple[Joint, ...]:
        """Return the joints that touch ``link``, in file order.

        Parameters
        ----------
        link : str or int
            The link.

        Returns
        -------
        tuple of Joint
            The joints touching it.

        Examples
        --------
        >>> import icrgraph
        >>> [j.name for j in icrgraph.load("fourbar").joints_of("3")]
        ['A', 'B']
        """
        name = str(link)
        return tuple(joint for joint in self.joints if name in joint.links)

    def pins_of(self, link: str | int) -> tuple[Joint, ...]:
        """Return the pins of ``link``: the points that define its shape.

        Its R joints, and the pins it carries in slots.

        Parameters
        ----------
        link : str or int
            The link.

        Returns
        -------
        tuple of Joint
            The joints whose point is fixed in it.

        Examples
        --------
        >>> import icrgraph
        >>> [j.name for j in icrgraph.load("cam-follower").pins_of("2")]
        ['O', 'C']
        """
        name = str(link)
        return tuple(joint for joint in self.joints_of(name)
                     if KINDS[joint.type].fixes_point(joint.links, name))

    # -- configuration ----------------------------------------------------------------------
    @memo
    def points(self) -> npt.NDArray[np.float64]:
        """Joint positions, shape ``(joints, 2)``, in file order (read-only)."""
        array = np.array([joint.at for joint in self.joints], dtype=np.float64).reshape(-1, 2)
        array.flags.writeable = False
        return array

    @memo
    def axes(self) -> npt.NDArray[np.float64]:
        """Unit slide directions, shape ``(joints, 2)``; rows of R joints are zero (read-only)."""
        array = np.array(
            [joint.axis if joint.axis is not None else (0.0, 0.0) for joint in self.joints],
            dtype=np.float64,
        ).reshape(-1, 2)
        norm = np.hypot(array[:, 0], array[:, 1])
        array /= np.where(norm > 0, norm, 1.0)[:, None]
        array.flags.writeable = False
        return array

    @memo
    def size(self) -> float:
        """A characteristic length: the diagonal of the bounding box of the joint positions."""
        span = np.ptp(self.points, axis=0) if len(self.points) else np.zeros(2)
        diagonal = float(np.hypot(*span))
        return diagonal if diagonal > 0 else 1.0

    def batch(self, points: npt.ArrayLike | None = None, axes: npt.ArrayLike | None = None
              ) -> tuple[bool, npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Return joint positions and slide directions as a batch ``(N, joints, 2)`` each.

        Default: this configuration; also whether one configuration ``(joints, 2)`` was given.

        Parameters
        ----------
        points, axes : array_like, optional
            Joint positions and slide directions, one configuration or a batch (default: this
            one).

        Returns
        -------
        tuple
            Whether one configuration was given, and the positions and directions as batches
            ``(N, joints, 2)``.

        Raises
        ------
        ValueError
            If ``points`` is neither ``(joints, 2)`` nor ``(N, joints, 2)``.

        Examples
        --------
        >>> import icrgraph
        >>> single, points, axes = icrgraph.load("fourbar").batch()
        >>> single, points.shape
        (True, (1, 4, 2))
        """
        raw = self.points if points is None else np.asarray(points, dtype=np.float64)
        single = raw.ndim == 2
        batch = raw[None] if single else raw
        if batch.shape[1:] != self.points.shape:
            raise ArgumentError(
                f"points must have shape (N, {len(self.joints)}, 2) or "
                f"({len(self.joints)}, 2) for {self.name}, got {raw.shape}")
        axes_raw = self.axes if axes is None else np.asarray(axes, dtype=np.float64)
        axes_batch = np.broadcast_to(axes_raw, batch.shape) if axes_raw.ndim == 2 else axes_raw
        return single, batch, axes_batch

    def with_configuration(
        self, points: npt.ArrayLike, axes: npt.ArrayLike | None = None
    ) -> Mechanism:
        """Return the same mechanism with new joint positions (and slide directions).

        Parameters
        ----------
        points : array_like, shape (joints, 2)
            The new joint positions.
        axes : array_like, shape (joints, 2), optional
            The new slide directions (default: these).

        Returns
        -------
        Mechanism
            The same topology in the new configuration.

        Raises
        ------
        ValueError
            If ``points`` is not ``(joints, 2)``.

        Examples
        --------
        >>> import icrgraph
        >>> m = icrgraph.load("fourbar")
        >>> m.with_configuration(m.points + 1.0).joint("O2").at
        (1.0, 1.0)
        """
        new_points = np.asarray(points, dtype=np.float64)
        if new_points.shape != self.points.shape:
            raise ArgumentError(f"points must have shape {self.points.shape}, "
                                f"got {new_points.shape}")
        new_axes = self.axes if axes is None else np.asarray(axes, dtype=np.float64)
        joints = tuple(KINDS[joint.type].configured(self, j, new_points, new_axes)
                       for j, joint in enumerate(self.joints))
        return replace(self, joints=joints)

    # -- actuators ----------------------------------------------------------------------------
    @property
    def actuators(self) -> tuple[Link | Joint, ...]:
        """Actuated links (lengths) and actuated joints, links first, in file order."""
        links = [link for link in self.links if link.actuated]
        joints = [joint for joint in self.joints if joint.actuated]
        return (*links, *joints)

    def _repr_svg_(self) -> str:
        """Draw the mechanism, so that it shows itself in a notebook."""
        return drawing("mechanism", self)

    def __iter__(self) -> Iterator[Link]:
        return iter(self.links)

    def __repr__(self) -> str:
        return (
            f"<Mechanism {self.name!r}: {len(self.links)} links, {len(self.joints)} joints, "
            f"ground {self.ground!r}, platform {self.platform!r}>"
        )


def read_mechanism(source: str | Path, *, filename: str | None = None,
                   trusted: bool = False) -> Mechanism:
    """Read a mechanism from a path or from YAML text; see :meth:`Mechanism.from_yaml`.

    ``trusted`` skips the JSON Schema (for the bundled files, which the test suite checks against
    it): every other check still runs.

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
    Mechanism
        The mechanism.

    Raises
    ------
    MechanismFileError
        Listing every problem, each with its line, column and fix.

    Examples
    --------
    >>> m = read_mechanism("{name: two, ground: 1, links: {1: {}, 2: {}}, "
    ...                    "joints: {O: {type: R, links: [1, 2], at: [0, 0]}}}")
    >>> m.joint("O").links
    ('1', '2')
    """
    return Mechanism(**read_fields(source, filename=filename, trusted=trusted))


def write_mechanism(mechanism: Mechanism, path: str | Path | None = None, *,
                    overwrite: bool = False) -> str:
    """Write the mechanism as YAML; an existing file is kept unless ``overwrite=True``.

    The text is written to a temporary file beside the target and moved into place, so a
    reader never sees a half-written file (see :mod:`icrgraph._files`).

    Parameters
    ----------
    mechanism : Mechanism
        What to write.
    path : str or Path, optional
        The file (default: none, only the text is returned).
    overwrite : bool
        Whether to replace an existing file.

    Returns
    -------
    str
        The text, which :func:`read_mechanism` reads back to the same mechanism.

    Raises
    ------
    OutputPathError
        If the file cannot be written there.

    Examples
    --------
    >>> import icrgraph
    >>> text = write_mechanism(icrgraph.load("fourbar"))
    >>> read_mechanism(text).joints == icrgraph.load("fourbar").joints
    True
    """
    text = dump_mechanism(mechanism)
    if path is None:
        return text
    check_outputs([path], overwrite=overwrite)
    write_atomic(path, text)
    return text
