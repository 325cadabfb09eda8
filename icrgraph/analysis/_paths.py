"""Platform paths: sampled poses, with times or without, read from YAML or CSV.

A path is a sequence of platform poses ``(x, y, φ)`` (the centroid of the platform's pins
and the direction from its first pin to its second, as in :meth:`Robot.place
<icrgraph.robot.Robot.place>`), optionally with a time for each. It is written either as
the samples themselves, or as waypoints with an interpolation and a resolution.

YAML, samples (``t`` optional, on every pose or none)::

    angles: deg                  # the unit of phi: deg (default) or rad
    poses:
      - {t: 0.0, x: 8.0, y: 6.0, phi: 0}
      - {t: 0.1, x: 8.1, y: 6.0, phi: 0.5}

YAML, waypoints::

    waypoints:                   # [x, y, phi] or {x:, y:, phi:, t:}
      - [8, 6, 0]
      - [10, 7, 20]
    interpolation: cubic         # linear (default) or cubic
    samples: 200                 # how many poses, ends included (default 100)
    duration: 10                 # optional: times spread evenly over it (seconds)

CSV: a header naming the columns ``x, y, phi`` (degrees) or ``x, y, phi_rad``, and ``t``
optionally; each row a pose. Angles are taken as written, never wrapped: 350 then 10 is a
turn of -340 degrees.

Examples
--------
>>> path = PlatformPath.from_waypoints([[0, 0, 0], [1, 0, 90]], samples=3)
>>> path.poses.round(6).tolist()
[[0.0, 0.0, 0.0], [0.5, 0.0, 0.785398], [1.0, 0.0, 1.570796]]
"""

from __future__ import annotations

import csv
import io
import math
import os
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from icrgraph._types import Array
from icrgraph.errors import ArgumentError, PathFileError, Problem, UnitsWarning
from icrgraph.geometry import wrap

__all__ = ["MAX_SAMPLES", "PlatformPath"]


#: The most poses a path may have (read or interpolated).
MAX_SAMPLES = 200_000
_MAX_VALUE = 1e100




@dataclass(frozen=True)
class PlatformPath:
    """Platform poses in order, radians inside.

    Attributes
    ----------
    poses : ndarray, shape (N, 3)
        ``(x, y, φ)`` per sample, φ in radians.
    times : ndarray, shape (N,), or None
        Strictly increasing times (seconds), or None for a path given without times.
    source : str
        Where the path came from (a file name, or a description).

    Examples
    --------
    >>> path = PlatformPath([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    >>> len(path), path.poses.shape
    (2, (2, 3))
    """

    poses: Array
    times: Array | None = None
    source: str = "<path>"

    def __post_init__(self) -> None:
        poses = np.array(self.poses, dtype=np.float64).reshape(-1, 3)
        poses.setflags(write=False)
        object.__setattr__(self, "poses", poses)
        if self.times is not None:
            times = np.array(self.times, dtype=np.float64).reshape(-1)
            times.setflags(write=False)
            object.__setattr__(self, "times", times)

    def __len__(self) -> int:
        return len(self.poses)

    # -- constructors --------------------------------------------------------------------
    @classmethod
    def from_waypoints(cls, waypoints: npt.ArrayLike, *, interpolation: str = "linear",
                       samples: int = 100, times: npt.ArrayLike | None = None,
                       duration: float | None = None, degrees: bool = True,
                       source: str = "<waypoints>") -> PlatformPath:
        """Interpolate waypoints ``(M, 3)`` into ``samples`` poses.

        The waypoints are parametrised by their times if given, else by chord length (the
        distance in x, y plus the turn in radians times the waypoints' extent, so that a
        pure rotation still moves); the samples are spread evenly in that parameter.

        Parameters
        ----------
        waypoints : array_like, shape (M, 3)
            ``(x, y, φ)`` per waypoint, ``M >= 2``.
        interpolation : {"linear", "cubic"}
            Piecewise linear, or a natural cubic spline through the waypoints (linear for two).
        samples : int
            The number of poses, the two ends included (at least 2).
        times : array_like, shape (M,), optional
            A strictly increasing time per waypoint; the samples' times are interpolated.
        duration : float, optional
            Without ``times``: the path's duration, its samples evenly spread over it.
        degrees : bool
            Whether φ is in degrees.
        source : str
            A description kept with the path.

        Returns
        -------
        PlatformPath

        Raises
        ------
        ValueError
            If the waypoints, times or options are not as described.

        Examples
        --------
        >>> path = PlatformPath.from_waypoints([[0, 0, 0], [1, 0, 0]], samples=5)
        >>> len(path), path.poses[2].tolist()
        (5, [0.5, 0.0, 0.0])
        """
        points = np.array(waypoints, dtype=np.float64)
        if points.ndim != 2 or points.shape[1] != 3 or len(points) < 2:
            raise ArgumentError("waypoints are rows (x, y, phi), at least two of them")
        if not np.isfinite(points).all():
            raise ArgumentError("waypoints must be finite numbers")
        if interpolation not in ("linear", "cubic"):
            raise ArgumentError(f"interpolation is 'linear' or 'cubic', not {interpolation!r}")
        if isinstance(samples, bool) or not isinstance(samples, int | np.integer) or not (
                2 <= samples <= MAX_SAMPLES):
            raise ArgumentError(f"samples must be a whole number from 2 to {MAX_SAMPLES}")
        if degrees:
            points[:, 2] = np.radians(points[:, 2])
        if times is not None:
            knots = np.array(times, dtype=np.float64).reshape(-1)
            if len(knots) != len(points) or not np.isfinite(knots).all() or (
                    np.diff(knots) <= 0).any():
                raise ArgumentError("times must be finite and strictly increasing, one per "
                                 "waypoint")
        else:
            extent = float(np.ptp(points[:, :2], axis=0).max()) or 1.0
            steps = np.hypot(*np.diff(points[:, :2], axis=0).T) + extent * np.abs(
                np.diff(points[:, 2]))
            if (steps == 0).any():
                raise ArgumentError("two consecutive waypoints are the same pose: drop one, "
                                 "or give times")
            knots = np.concatenate([[0.0], np.cumsum(steps)])
        at = np.linspace(knots[0], knots[-1], int(samples))
        if interpolation == "cubic" and len(points) > 2:
            from scipy.interpolate import CubicSpline

            poses = CubicSpline(knots, points, axis=0, bc_type="natural")(at)
        else:
            poses = np.column_stack([np.interp(at, knots, points[:, k]) for k in range(3)])
        out_times = at if times is not None else (
            None if duration is None else np.linspace(0.0, float(duration), int(samples)))
        if duration is not None and not (math.isfinite(duration) and duration > 0):
            raise ArgumentError("duration must be a positive number of seconds")
        return cls(poses, out_times, source)

    @classmethod
    def read(cls, path: str | os.PathLike[str]) -> PlatformPath:
        """Read a path file, YAML (``.yaml``, ``.yml``) or CSV (``.csv``).

        Parameters
        ----------
        path : str or path-like
            A YAML or CSV file.

        Raises
        ------
        PathFileError
            Listing every problem of the file, located.

        Examples
        --------
        >>> import pathlib, tempfile
        >>> file = pathlib.Path(tempfile.mkdtemp()) / "p.yaml"
        >>> PlatformPath([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]).to_yaml(file)
        >>> len(PlatformPath.read(file))
        2
        """
        suffix = Path(path).suffix.lower()
        if suffix == ".csv":
            return cls.from_csv(path)
        if suffix in (".yaml", ".yml"):
            return cls.from_yaml(path)
        raise PathFileError([Problem(
            f"the path file's suffix is {suffix or 'missing'}", (),
            "write the path as .yaml (poses or waypoints) or .csv (a header x,y,phi and one "
            "row per pose); docs/planning.md shows both")], str(path))

    @classmethod
    def from_yaml(cls, path: str | os.PathLike[str]) -> PlatformPath:
        r"""Read a YAML path file (see the module's description).

        Parameters
        ----------
        path : str or path-like
            A YAML file (poses or waypoints).

        Raises
        ------
        PathFileError
            Listing every problem of the file, located.

        Examples
        --------
        >>> import pathlib, tempfile
        >>> file = pathlib.Path(tempfile.mkdtemp()) / "p.yaml"
        >>> _ = file.write_text("poses: [[0, 0, 0], [1, 0, 10]]\n")
        >>> PlatformPath.from_yaml(file).poses[1].round(4).tolist()
        [1.0, 0.0, 0.1745]
        """
        from icrgraph.model._yaml import compose_document, read_text

        text, problem = read_text(path, "path file")
        if problem is not None:
            raise PathFileError([problem], str(path))
        document = compose_document(text)
        if document.problems:
            raise PathFileError(document.problems, str(path))
        return _Reader(document, str(path)).path()

    @classmethod
    def from_csv(cls, path: str | os.PathLike[str]) -> PlatformPath:
        r"""Read a CSV path file: a header, then one pose per row.

        The header names ``x, y, phi`` (or ``phi_rad``) and optionally ``t``.

        Parameters
        ----------
        path : str or path-like
            A CSV file with x, y, phi_deg (and t) columns.

        Raises
        ------
        PathFileError
            Listing every problem of the file, located by line.

        Examples
        --------
        >>> import pathlib, tempfile
        >>> file = pathlib.Path(tempfile.mkdtemp()) / "p.csv"
        >>> _ = file.write_text("x,y,phi\n0,0,0\n1,0,90\n")
        >>> PlatformPath.from_csv(file).poses[1].round(4).tolist()
        [1.0, 0.0, 1.5708]
        """
        from icrgraph.model._yaml import read_text

        name = str(path)
        text, problem = read_text(path, "path file")
        if problem is not None:
            raise PathFileError([problem], name)
        text = text.removeprefix("\ufeff")   # a byte-order mark, as spreadsheets save
        lines = text.splitlines(keepends=True)
        reader = csv.reader(io.StringIO(text))
        rows, places = [], []   # each row, and where each of its cells starts (line, column)
        begin = 1
        for row in reader:
            rows.append(row)
            places.append(_cell_places("".join(lines[begin - 1: reader.line_num]), begin))
            begin = reader.line_num + 1
        problems: list[Problem] = []
        if not rows:
            raise PathFileError([Problem("the file is empty", (), "write a header x,y,phi "
                                         "and one row per pose", 1, 1)], name)
        header = [h.strip().lower() for h in rows[0]]
        angle = "phi" if "phi" in header else ("phi_rad" if "phi_rad" in header else None)
        missing = [c for c in ("x", "y") if c not in header] + ([] if angle else ["phi"])
        if missing or angle is None or len(set(header)) != len(header):
            raise PathFileError([Problem(
                f"the header is {','.join(header)!r}: it lacks {', '.join(missing)}"
                if missing else f"the header {','.join(header)!r} names a column twice",
                (), "the first row names the columns: x,y,phi (degrees) or x,y,phi_rad, "
                "and t for times", 1, 1)], name)
        columns = [header.index(c) for c in ("x", "y", angle)]
        timed = "t" in header
        poses, times = [], []
        for row, place in zip(rows[1:], places[1:], strict=True):
            line = place[0][0]
            if not any(cell.strip() for cell in row):
                continue
            if len(row) != len(header):
                problems.append(Problem(f"row has {len(row)} values, the header "
                                        f"{len(header)}", (), "give one value per column",
                                        line, 1))
                continue
            values = []
            for k, cell in enumerate(row):
                try:
                    value = float(cell)
                except ValueError:
                    value = math.nan
                if not math.isfinite(value) or abs(value) > _MAX_VALUE:
                    at = place[k] if k < len(place) else (line, 1)
                    problems.append(Problem(f"{header[k]} is {cell.strip()!r}, not a finite "
                                            "number", (), "write a plain number, such as "
                                            "1.5", *at))
                values.append(value)
            poses.append([values[c] for c in columns])
            if timed:
                times.append(values[header.index("t")])
            if len(poses) > MAX_SAMPLES:
                problems.append(Problem(f"more than {MAX_SAMPLES:,} poses", (),
                                        "split the path", line, 1))
                break
        if len(poses) < 2 and not problems:
            problems.append(Problem(f"the path has {len(poses)} pose(s)", (),
                                    "give at least two rows", places[-1][0][0], 1))
        if timed and not problems and (np.diff(times) <= 0).any():
            filled = [p for r, p in zip(rows[1:], places[1:], strict=True)
                      if any(c.strip() for c in r)]
            bad = int(np.flatnonzero(np.diff(times) <= 0)[0]) + 1
            t = header.index("t")
            problems.append(Problem("times must increase strictly from row to row", (),
                                    "check the t column", *filled[bad][t]))
        if problems:
            raise PathFileError(problems, name)
        out = np.array(poses, dtype=np.float64)
        if angle == "phi":
            _radians_note(out[:, 2], name, "write phi in degrees, or name the column phi_rad")
            out[:, 2] = np.radians(out[:, 2])
        return cls(out, np.array(times) if timed else None, name)

    # -- exporters -----------------------------------------------------------------------
    def along(self, k: npt.ArrayLike, t: npt.ArrayLike) -> Array:
        """Return the poses at fraction ``t`` of the moves from samples ``k`` to ``k + 1``.

        The straight move of the position, and of the orientation by the shorter turn.

        Parameters
        ----------
        k : array_like of int, shape (K,)
            The samples the moves start from.
        t : array_like, shape (K,)
            How far along each, from 0 to 1.

        Returns
        -------
        ndarray, shape (K, 3)
            The poses (x, y, φ in radians).

        Examples
        --------
        >>> path = PlatformPath([[8, 6, 0], [8.1, 6, 0.2]])
        >>> path.along([0], [0.5]).round(3).tolist()
        [[8.05, 6.0, 0.1]]
        """
        k, t = np.asarray(k, dtype=int), np.asarray(t, dtype=np.float64)
        poses = self.poses
        moved = poses[k].copy()
        moved[:, :2] += t[:, None] * (poses[k + 1, :2] - poses[k, :2])
        moved[:, 2] += t * wrap(poses[k + 1, 2] - poses[k, 2])
        return np.asarray(moved, dtype=np.float64)

    def to_dict(self) -> dict[str, Any]:
        """Plain data, angles in degrees (what :meth:`from_yaml` reads back).

        Returns
        -------
        dict
            The poses (degrees) and times, as a path file holds them.

        Examples
        --------
        >>> sorted(PlatformPath([[0.0, 0.0, 0.0]]).to_dict())
        ['angles', 'poses']
        """
        poses = []
        for k, (x, y, phi) in enumerate(self.poses):
            pose = {"x": float(x), "y": float(y), "phi": math.degrees(float(phi))}
            if self.times is not None:
                pose = {"t": float(self.times[k]), **pose}
            poses.append(pose)
        return {"angles": "deg", "poses": poses}

    def to_yaml(self, path: str | os.PathLike[str], *, overwrite: bool = False) -> None:
        """Write the samples as a YAML path file, atomically.

        Parameters
        ----------
        path : str or path-like
            The file.
        overwrite : bool
            Whether to replace an existing file.

        Raises
        ------
        OutputPathError
            If ``path`` cannot be written (or exists, without ``overwrite``).

        Examples
        --------
        >>> import pathlib, tempfile
        >>> file = pathlib.Path(tempfile.mkdtemp()) / "p.yaml"
        >>> PlatformPath([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]).to_yaml(file)
        >>> len(PlatformPath.read(file))
        2
        """
        import yaml

        from icrgraph._files import check_outputs, write_atomic

        check_outputs([path], overwrite=overwrite, suffixes=[(".yaml", ".yml")])
        write_atomic(path, yaml.safe_dump(self.to_dict(), sort_keys=False))


class _Reader:
    """A YAML path document read into a :class:`PlatformPath`, every problem collected."""

    def __init__(self, document: Any, name: str) -> None:
        self.document = document
        self.name = name
        self.problems: list[Problem] = []

    def add(self, message: str, path: tuple[str, ...], hint: str) -> None:
        self.problems.append(self.document.problem(message, path, hint))

    def number(self, value: Any, path: tuple[str, ...]) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(
                value) or abs(value) > _MAX_VALUE:
            self.add(f"{'.'.join(path)} is {value!r}, not a finite number", path,
                     "write a plain number, such as 1.5 (no quotes)")
            return math.nan
        return float(value)

    def pose(self, item: Any, path: tuple[str, ...]) -> tuple[list[float], float | None]:
        if isinstance(item, Mapping):
            unknown = set(map(str, item)) - {"x", "y", "phi", "t"}
            if unknown or not {"x", "y", "phi"} <= set(map(str, item)):
                self.add(f"a pose has the fields {sorted(map(str, item))}", path,
                         "write each pose as {x: .., y: .., phi: ..} (and t: .. for times)")
                return [math.nan] * 3, None
            values = [self.number(item[k], (*path, k)) for k in ("x", "y", "phi")]
            return values, self.number(item["t"], (*path, "t")) if "t" in item else None
        if isinstance(item, Sequence) and not isinstance(item, str) and len(item) == 3:
            return [self.number(v, (*path, str(i))) for i, v in enumerate(item)], None
        self.add(f"a pose is {item!r}", path, "write [x, y, phi] or {x: .., y: .., phi: ..}")
        return [math.nan] * 3, None

    def path(self) -> PlatformPath:
        data = self.document.data
        if not isinstance(data, Mapping):
            raise PathFileError([self.document.problem(
                "a path file is a mapping", (), "write poses: (a list of poses) or "
                "waypoints: (with interpolation: and samples:)")], self.name)
        known = {"angles", "poses", "waypoints", "interpolation", "samples", "duration"}
        for key in data:
            if key not in known:
                self.add(f"unknown field {key!r}", (str(key),),
                         f"the fields are: {', '.join(sorted(known))}")
        angles = data.get("angles", "deg")
        if angles not in ("deg", "rad"):
            self.add(f"angles is {angles!r}", ("angles",), "write angles: deg or angles: rad")
        has = [k for k in ("poses", "waypoints") if k in data]
        if len(has) != 1:
            self.add("the file gives both poses and waypoints" if has else
                     "the file gives neither poses nor waypoints", (),
                     "give poses: (every sample) or waypoints: (interpolated), not both")
            raise PathFileError(self.problems, self.name)
        key = has[0]
        items = data[key]
        if not isinstance(items, list) or len(items) < 2 or len(items) > MAX_SAMPLES:
            self.add(f"{key} must be a list of 2 to {MAX_SAMPLES:,} poses", (key,),
                     f"write {key}: followed by one '- [x, y, phi]' per line")
            raise PathFileError(self.problems, self.name)
        read = [self.pose(item, (key, str(i))) for i, item in enumerate(items)]
        poses = np.array([p for p, _ in read], dtype=np.float64)
        stamps = [t for _, t in read]
        timed = [t is not None for t in stamps]
        if any(timed) and not all(timed):
            self.add("some poses have a time t and others not", (key,),
                     "give t on every pose or on none")
        times = np.array(stamps, dtype=np.float64) if all(timed) else None
        if times is not None and np.isfinite(times).all() and (np.diff(times) <= 0).any():
            bad = int(np.flatnonzero(np.diff(times) <= 0)[0]) + 1
            self.add("times must increase strictly from pose to pose", (key, str(bad), "t"),
                     "check the t values")
        if key == "poses":
            for extra in ("interpolation", "samples", "duration"):
                if extra in data:
                    self.add(f"{extra} applies to waypoints, not to poses", (extra,),
                             "remove it, or write the poses as waypoints:")
        interpolation = data.get("interpolation", "linear")
        if key == "waypoints" and interpolation not in ("linear", "cubic"):
            self.add(f"interpolation is {interpolation!r}", ("interpolation",),
                     "write interpolation: linear or interpolation: cubic")
        samples = data.get("samples", 100)
        if key == "waypoints" and (isinstance(samples, bool) or not isinstance(samples, int)
                                   or not 2 <= samples <= MAX_SAMPLES):
            self.add(f"samples is {samples!r}", ("samples",),
                     f"write a whole number from 2 to {MAX_SAMPLES:,}")
        duration = data.get("duration")
        if duration is not None:
            duration = self.number(duration, ("duration",))
            if times is not None:
                self.add("duration is given and the waypoints have times", ("duration",),
                         "drop one of them")
            elif math.isfinite(duration) and duration <= 0:
                self.add(f"duration is {duration}", ("duration",),
                         "write a positive number of seconds")
        if self.problems:
            raise PathFileError(self.problems, self.name)
        if angles == "deg":
            _radians_note(poses[:, 2], self.name, "write the angles in degrees, or write "
                          "angles: rad")
            poses[:, 2] = np.radians(poses[:, 2])
        if key == "poses":
            return PlatformPath(poses, times, self.name)
        try:
            return PlatformPath.from_waypoints(poses, interpolation=interpolation,
                                               samples=samples, times=times, duration=duration,
                                               degrees=False, source=self.name)
        except ValueError as error:
            raise PathFileError([self.document.problem(str(error), ("waypoints",),
                                                       "fix the waypoints")], self.name
                                ) from None


def _cell_places(raw: str, line: int) -> list[tuple[int, int]]:
    """Where each cell of one CSV row starts, as (line, column), the row's text ``raw``.

    ``raw`` starts at line ``line``; a quoted cell may hold commas and newlines.
    """
    starts = [0]
    quoted = False
    for i, c in enumerate(raw):
        if c == '"':
            quoted = not quoted
        elif c == "," and not quoted:
            starts.append(i + 1)
    out = []
    for start in starts:
        before = raw[:start]
        out.append((line + before.count("\n"), start - (before.rfind("\n") + 1) + 1))
    return out


def _radians_note(phi: Array, name: str, fix: str) -> None:
    """Warn where a path's φ, read in degrees, stays so small that it looks like radians."""
    finite = phi[np.isfinite(phi)]
    if finite.size and np.any(finite != 0) and float(np.max(np.abs(finite))) < 0.2:
        warnings.warn(f"{name}: every φ of the path is under 0.2 deg (read in degrees, the "
                      f"platform hardly turns): it looks like radians; {fix}", UnitsWarning,
                      stacklevel=3)
