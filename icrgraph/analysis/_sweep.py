"""Parameter studies that outgrow one machine: poses × redundant parameters × design.

A sweep is the product of three axes: design variants of the mechanism (offsets added to
joint coordinates, such as leg attachment points), platform poses, and values of the
redundant parameters. Its points are cut into chunks; each chunk is computed by a plain
function of picklable arguments, so any ``concurrent.futures``-style executor runs it: none
(serial), a process pool, or a Dask cluster (``client.get_executor()``). Every finished chunk
is written to its own ``.npz`` file (to a temporary name, then renamed), so an interrupted
sweep resumes where it stopped and never leaves a half-written file that looks complete.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import stat
import sys
from collections.abc import Mapping
from concurrent.futures import Executor
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from icrgraph._types import Array
from icrgraph.errors import IcrGraphError, Problem, SweepSpecError
from icrgraph.measures import DEFAULT_MEASURE, REGISTRY

__all__ = ["SweepSpec", "run_sweep"]



# What a spec may ask for: past these it is refused before anything runs.
MAX_AXIS = 1_000_000
MAX_POINTS = 1_000_000_000
MAX_CHUNK = 10_000_000
MAX_VALUE = 1e100


class _Checker:
    """Reads a spec's fields from a document, collecting every problem, located."""

    def __init__(self, document: Any) -> None:
        self.document = document
        self.problems: list[Problem] = []

    def add(self, message: str, path: tuple[str, ...], hint: str) -> None:
        self.problems.append(self.document.problem(message, path, hint))

    def number(self, value: Any, path: tuple[str, ...]) -> float | None:
        if isinstance(value, bool) or not isinstance(value, int | float):
            self.add(f"{'.'.join(path)} is {value!r}, not a number", path,
                     "write a plain number, such as 1.5 (no quotes)")
            return None
        if not math.isfinite(value) or abs(value) > MAX_VALUE:
            self.add(f"{'.'.join(path)} is {value!r}: numbers must be finite and within "
                     f"±{MAX_VALUE:g}", path, "write a finite number in the file's units")
            return None
        return float(value)

    def axis(self, values: Any, path: tuple[str, ...]) -> list[float] | None:
        """Read a list of numbers, or ``{from: a, to: b, count: n}`` as an even range."""
        if isinstance(values, Mapping):
            if set(values) != {"from", "to", "count"}:
                self.add(f"{'.'.join(path)} has the fields {sorted(map(str, values))}", path,
                         "write {from: a, to: b, count: n}, or a list of numbers")
                return None
            low = self.number(values["from"], (*path, "from"))
            high = self.number(values["to"], (*path, "to"))
            count = values["count"]
            if isinstance(count, bool) or not isinstance(count, int) or not (
                    1 <= count <= MAX_AXIS):
                self.add(f"{'.'.join(path)}.count is {count!r}", (*path, "count"),
                         f"write a whole number from 1 to {MAX_AXIS:,}")
                return None
            if low is None or high is None:
                return None
            return [float(v) for v in np.linspace(low, high, count)]
        if isinstance(values, list) and values:
            if len(values) > MAX_AXIS:
                self.add(f"{'.'.join(path)} has {len(values):,} values", path,
                         f"give at most {MAX_AXIS:,}")
                return None
            numbers = [self.number(v, (*path, str(i))) for i, v in enumerate(values)]
            kept = [v for v in numbers if v is not None]
            return kept if len(kept) == len(numbers) else None
        self.add(f"{'.'.join(path)} is {values!r}", path,
                 "give a list of numbers, such as [1, 2, 3], or {from: a, to: b, count: n}")
        return None

    def axes(self, data: Any, key: str, allowed: set[str] | None = None
             ) -> dict[str, list[float]]:
        raw = data.get(key)
        if raw is None:
            return {}
        if not isinstance(raw, Mapping):
            self.add(f"{key} is {raw!r}, not a mapping", (key,),
                     f"write {key} as a mapping of axes, such as {key}: {{x: [1, 2]}}")
            return {}
        out = {}
        for name, values in raw.items():
            if allowed is not None and name not in allowed:
                self.add(f"{key} takes {', '.join(sorted(allowed))}, not {name!r}",
                         (key, str(name)), f"use one of {', '.join(sorted(allowed))}")
                continue
            if key == "design" and str(name).rpartition(".")[2] not in ("x", "y"):
                self.add(f"design variable {name!r}: write JOINT.x or JOINT.y",
                         (key, str(name)), "name a joint and a coordinate, e.g. P1.x")
                continue
            axis = self.axis(values, (key, str(name)))
            if axis is not None:
                out[str(name)] = axis
        return out


@dataclass(frozen=True)
class SweepSpec:
    """What to sweep. Angles are degrees here, as in files.

    ``poses``: ``x``, ``y`` and ``angle`` axes of the platform pose (an omitted axis keeps the
    file's value). ``redundant``: an axis per redundant parameter (omitted: as in the file).
    ``design``: offsets added to joint coordinates, keyed ``JOINT.x`` or ``JOINT.y``; the
    product of all design axes gives the variants. The result's dimensions follow the axes
    in the order given.

    Attributes
    ----------
    mechanism : str
        A mechanism file or bundled name.
    poses, redundant, design : dict of str to list of float
        The axes.
    measure : str
        The measure computed.
    chunk : int
        Configurations per chunk.

    Examples
    --------
    >>> spec = SweepSpec.from_dict({"mechanism": "baron2018-rpr",
    ...                             "poses": {"x": [7.0, 8.0, 9.0]}, "redundant": {"P3": [120.0]}})
    >>> spec.shape()
    (1, 3, 1)
    """

    mechanism: str
    poses: dict[str, list[float]] = field(default_factory=dict)
    redundant: dict[str, list[float]] = field(default_factory=dict)
    design: dict[str, list[float]] = field(default_factory=dict)
    measure: str = DEFAULT_MEASURE
    chunk: int = 20000

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], *, where: str = "sweep spec") -> SweepSpec:
        """Build a spec from plain data (every problem reported at once).

        Parameters
        ----------
        data : mapping
            The fields, as a spec file holds them.
        where : str
            What messages call it.

        Returns
        -------
        SweepSpec
            The spec.

        Raises
        ------
        SweepSpecError
            Listing every problem.

        Examples
        --------
        >>> SweepSpec.from_dict({"mechanism": "baron2018-rpr", "poses": {"x": [7.0, 8.0]}}).shape()
        (1, 2, 1)
        """
        from icrgraph.model._yaml import Document

        return cls._read(Document(data=dict(data)), where)

    @classmethod
    def _read(cls, document: Any, where: str) -> SweepSpec:
        data = document.data
        check = _Checker(document)
        if not isinstance(data, Mapping):
            check.add("a sweep spec is a mapping of fields", (),
                      "write mechanism:, poses:, redundant:, design:, measure: and chunk:")
            raise SweepSpecError(check.problems, where)
        known = {"mechanism", "poses", "redundant", "design", "measure", "chunk"}
        for name in data:
            if name not in known:
                check.add(f"unknown field {name!r}", (str(name),),
                          f"the fields are: {', '.join(sorted(known))}")
        mechanism = data.get("mechanism")
        if not isinstance(mechanism, str) or not mechanism:
            check.add("the spec names no mechanism" if mechanism is None else
                      f"mechanism is {mechanism!r}, not a name", ("mechanism",),
                      "name a bundled mechanism or a YAML file: mechanism: baron2018-rpr")
        measure = data.get("measure", DEFAULT_MEASURE)
        if not isinstance(measure, str) or measure not in REGISTRY:
            check.add(f"measure is {measure!r}", ("measure",),
                      f"choose one of {', '.join(REGISTRY)}")
        chunk = data.get("chunk", 20000)
        if isinstance(chunk, bool) or not isinstance(chunk, int) or not 1 <= chunk <= MAX_CHUNK:
            check.add(f"chunk is {chunk!r}", ("chunk",),
                      f"write a whole number of points per chunk, from 1 to {MAX_CHUNK:,}")
        spec = cls(mechanism=str(mechanism), poses=check.axes(data, "poses", {"x", "y", "angle"}),
                   redundant=check.axes(data, "redundant"), design=check.axes(data, "design"),
                   measure=str(measure), chunk=chunk if isinstance(chunk, int) else 1)
        if not check.problems and spec.size > MAX_POINTS:
            check.add(f"the sweep has {spec.size:,} points, more than {MAX_POINTS:,}", (),
                      "use fewer values on some axes, or split it into several sweeps")
        if check.problems:
            raise SweepSpecError(check.problems, where)
        return spec

    @classmethod
    def from_yaml(cls, path: str | Path) -> SweepSpec:
        r"""Read a spec file; a mechanism file it names is found beside it.

        Parameters
        ----------
        path : str or Path
            The spec file.

        Raises
        ------
        SweepSpecError
            Listing every problem of the file, located.

        Examples
        --------
        >>> import pathlib, tempfile
        >>> file = pathlib.Path(tempfile.mkdtemp()) / "s.yaml"
        >>> _ = file.write_text("mechanism: baron2018-rpr\nposes: {x: [7, 8, 9]}\n")
        >>> SweepSpec.from_yaml(file).shape()
        (1, 3, 1)
        """
        from icrgraph.model._yaml import compose_document, read_text

        text, problem = read_text(path, "sweep spec")
        if problem is not None:
            raise SweepSpecError([problem], str(path))
        document = compose_document(text)
        if document.problems:
            raise SweepSpecError(document.problems, str(path))
        spec = cls._read(document, str(path))
        if not Path(spec.mechanism).is_absolute() and Path(spec.mechanism).suffix in (
                ".yaml", ".yml"):
            spec = replace(spec, mechanism=str(Path(path).parent / spec.mechanism))
        return spec

    def to_dict(self) -> dict[str, Any]:
        """Return the spec as plain data (what a worker receives).

        Returns
        -------
        dict
            The spec as a file holds it.

        Examples
        --------
        >>> sorted(SweepSpec.from_dict({"mechanism": "baron2018-rpr"}).to_dict())[:3]
        ['chunk', 'design', 'measure']
        """
        return {"mechanism": self.mechanism, "poses": self.poses, "redundant": self.redundant,
                "design": self.design, "measure": self.measure, "chunk": self.chunk}

    # -- the axes -------------------------------------------------------------------------------
    def shape(self) -> tuple[int, int, int]:
        """(designs, poses, redundant values).

        Returns
        -------
        (int, int, int)
            Designs × poses × redundant values.

        Examples
        --------
        >>> SweepSpec.from_dict({"mechanism": "baron2018-rpr", "poses": {"x": [7.0, 8.0]}}).shape()
        (1, 2, 1)
        """
        return (math.prod(len(v) for v in self.design.values()),
                math.prod(len(v) for v in self.poses.values()),
                math.prod(len(v) for v in self.redundant.values()))

    @property
    def size(self) -> int:
        """The number of points."""
        return math.prod(self.shape())

    def chunks(self) -> list[tuple[int, int]]:
        """Return the ``(start, stop)`` of every chunk.

        Returns
        -------
        list of (int, int)
            Each chunk's range of flat indices.

        Examples
        --------
        >>> SweepSpec.from_dict({"mechanism": "baron2018-rpr", "poses": {"x": [7.0, 8.0]}}).chunks()
        [(0, 2)]
        """
        return [(start, min(self.size, start + self.chunk))
                for start in range(0, self.size, self.chunk)]


def _design(spec: SweepSpec, index: int) -> tuple[tuple[str, float], ...]:
    keys = list(spec.design)
    values = list(itertools.product(*spec.design.values()))[index] if keys else ()
    return tuple(zip(keys, values, strict=True))


def _robot(mechanism_name: str, design: tuple[tuple[str, float], ...]) -> Any:
    """Return the robot of one design variant (the robot cache keeps it for the next chunk).

    Variants are measured in the frame of the original robot, so that their values compare.
    """
    from icrgraph.model._library import load
    from icrgraph.robot._robot import Robot

    base = Robot.of(load(mechanism_name))
    if not design:
        return base
    points = base.mechanism.points.copy()
    for key, offset in design:
        joint, _, coordinate = key.rpartition(".")
        if coordinate not in ("x", "y"):
            raise IcrGraphError(f"design variable {key!r}: write JOINT.x or JOINT.y")
        points[base.mechanism.joint_index(joint), "xy".index(coordinate)] += offset
    return base.variant(base.mechanism.with_configuration(points))


def compute_chunk(spec_json: str, start: int, stop: int) -> Array:
    """Compute the measure at points ``start`` to ``stop`` of the sweep.

    NaN where unreachable or outside the actuator ranges. A plain function of plain arguments, for
    any executor.
    """
    spec = SweepSpec.from_dict(json.loads(spec_json))
    _, poses, values = spec.shape()
    flat = np.arange(start, stop)
    design_index, rest = np.divmod(flat, poses * values)
    pose_index, value_index = np.divmod(rest, values)
    out = np.full(stop - start, np.nan)
    pose_grid = list(itertools.product(*spec.poses.values()))
    value_grid = list(itertools.product(*spec.redundant.values()))
    for design in np.unique(design_index):
        robot = _robot(spec.mechanism, _design(spec, int(design)))
        positions = robot.positions
        rows = np.flatnonzero(design_index == design)
        pose = np.repeat(positions.platform_pose(robot.initial)[None], len(rows), axis=0)
        for k, name in enumerate(spec.poses):
            column = {"x": 0, "y": 1, "angle": 2}[name]
            chosen = np.array([pose_grid[i][k] for i in pose_index[rows]])
            pose[:, column] = np.radians(chosen) if name == "angle" else chosen
        names = [p.name for p in robot.redundant]
        targets = None
        if spec.redundant:
            targets = np.repeat(positions.values(robot.initial, robot.redundant)[None],
                                len(rows), axis=0)
            for k, name in enumerate(spec.redundant):
                if name not in names:
                    raise IcrGraphError(f"{name!r} is not a redundant parameter of "
                                        f"{robot.mechanism.name} (they are: {names})")
                column = names.index(name)
                chosen = np.array([value_grid[i][k] for i in value_index[rows]])
                targets[:, column] = (np.radians(chosen) if robot.redundant[column].angular
                                      else chosen)
        result = robot.evaluate(pose, targets, measures=[spec.measure])
        out[rows] = result.values[spec.measure]
    return out


def _write_atomically(path: Path, **arrays: Any) -> None:
    from icrgraph._files import write_with

    write_with(path, lambda temporary: np.savez(temporary, **arrays))


def _digest(*parts: bytes | str) -> str:
    hasher = hashlib.sha256()
    for part in parts:
        hasher.update(part.encode() if isinstance(part, str) else part)
        hasher.update(b"\0")
    return hasher.hexdigest()


def _mechanism_bytes(name: str) -> bytes:
    """Return the bytes of the mechanism file a spec names (a path, or a bundled name)."""
    from icrgraph.model._library import bundled_names, bundled_path
    from icrgraph.model._yaml import read_text

    path = Path(name)
    if not path.is_file() and name in bundled_names():
        path = bundled_path(name)
    text, problem = read_text(path, "mechanism file")
    if problem is not None:
        raise SweepSpecError([problem], name)
    return text.encode()


def _stamp(values: Array, start: int, stop: int, spec_hash: str, mechanism_hash: str) -> str:
    return _digest(np.ascontiguousarray(values, dtype=np.float64).tobytes(),
                   f"{start}:{stop}", spec_hash, mechanism_hash)


def _verified(path: Path, start: int, stop: int, spec_hash: str,
              mechanism_hash: str) -> tuple[Array | None, str]:
    """Return a chunk's values if the file is whole and belongs here; else None and why not."""
    import zipfile

    try:
        with np.load(path, allow_pickle=False) as data:
            values = np.array(data["values"], dtype=np.float64)
            found = (int(data["start"]), int(data["stop"]), str(data["spec_hash"]),
                     str(data["mechanism_hash"]), str(data["checksum"]))
    except (OSError, ValueError, KeyError, EOFError, TypeError, zipfile.BadZipFile) as exc:
        return None, f"unreadable ({type(exc).__name__})"
    if found[:2] != (start, stop):
        return None, f"holds points {found[0]} to {found[1]}, not {start} to {stop}"
    if found[2] != spec_hash or found[3] != mechanism_hash:
        return None, "belongs to another spec or mechanism"
    if values.shape != (stop - start,):
        return None, f"holds {values.size} values, not {stop - start}"
    if _stamp(values, start, stop, spec_hash, mechanism_hash) != found[4]:
        return None, "its values do not match their checksum"
    return values, ""


def run_sweep(spec: SweepSpec, output: str | Path, *, executor: Executor | Any = None,
              progress: bool | None = None, max_chunks: int | None = None,
              log: Any = None) -> Array:
    """Run ``spec``, writing each chunk under ``output``; return the values.

    The whole result goes to ``output/result.npz``; the values have shape ``spec.shape()``.

    Chunks already on disk are not redone (resume), if they verify: each carries its range,
    the hashes of the spec and of the mechanism file, and a checksum of its values. One that
    does not verify (truncated, edited, from another sweep) is recomputed, and ``log`` (a
    function of one message; default: standard error) is told its name. A folder of another
    spec, or of this spec with its mechanism file since edited, is refused.

    ``executor`` is anything with ``submit(fn, *args)`` returning a future with
    ``result()``: a ``concurrent.futures.ProcessPoolExecutor``, Dask's
    ``client.get_executor()`` (or the Dask ``Client`` itself); None runs serially.
    ``max_chunks`` stops after that many new chunks (the rest is left for a later run).

    Parameters
    ----------
    spec : SweepSpec
        What to sweep.
    output : str or Path
        The folder of the chunks (created if its parent exists).
    executor : executor, optional
        Where chunks run (see above; default: here, serially).
    progress : bool, optional
        Whether to show progress (default: on a terminal).
    max_chunks : int, optional
        Stop after this many new chunks.
    log : callable, optional
        Told of every chunk recomputed because it did not verify.

    Returns
    -------
    ndarray
        The values, shape ``spec.shape()`` (designs × poses × redundant values).

    Raises
    ------
    IcrGraphError
        If the folder holds another sweep, the mechanism changed, or chunks are left to do.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> spec = SweepSpec.from_dict({"mechanism": "baron2018-rpr",
    ...                             "poses": {"x": [7.0, 8.0]}, "redundant": {"P3": [130.0]}})
    >>> run_sweep(spec, pathlib.Path(tempfile.mkdtemp()) / "s", progress=False).shape
    (1, 2, 1)
    """
    from icrgraph._files import write_atomic

    folder = Path(output)
    if folder.exists() and not folder.is_dir():
        raise IcrGraphError(f"{folder} is a file: the sweep needs a folder for its chunks")
    if not folder.parent.is_dir():
        raise IcrGraphError(f"{folder}: the folder {folder.parent} does not exist: create it "
                            "first, or choose another place")
    folder.mkdir(exist_ok=True)
    tell = log if log is not None else (lambda message: sys.stderr.write(message + "\n"))
    # The axes keep the spec's order: it is the order of the result's dimensions, so it is
    # part of what the sweep is (sorting the keys would mislabel every value).
    text = json.dumps(spec.to_dict())
    spec_hash = _digest(text)
    mechanism_hash = _digest(_mechanism_bytes(spec.mechanism))
    manifest = folder / "spec.json"
    record = {"format": 2, "spec": spec.to_dict(), "spec_hash": spec_hash,
              "mechanism_hash": mechanism_hash}
    if manifest.exists():
        try:
            found = json.loads(manifest.read_text(encoding="utf-8"))
            found_spec, found_mechanism = found["spec_hash"], found["mechanism_hash"]
        except (OSError, ValueError, KeyError, TypeError):
            raise IcrGraphError(f"{manifest} is not a sweep's manifest (unreadable, or from "
                                "an older icrgraph): choose another output folder") from None
        if found_spec != spec_hash:
            raise IcrGraphError(f"{folder} holds a different sweep (see {manifest}); "
                                "choose another output folder")
        if found_mechanism != mechanism_hash:
            raise IcrGraphError(
                f"{folder}: the mechanism file {spec.mechanism} has changed since this sweep "
                "started, so its chunks would mix two mechanisms: restore the file, or run "
                "the sweep into a new folder")
    else:
        write_atomic(manifest, json.dumps(record))
    show = sys.stderr.isatty() if progress is None else progress
    chunks = spec.chunks()
    files = [folder / f"chunk-{i:06d}.npz" for i in range(len(chunks))]
    values: dict[int, Array] = {}
    # Before any work: a chunk's name taken by something that is not a file (a FIFO would
    # block the read, a folder the write) is the user's, and stays.
    taken = [path for path in files if (path.exists() or path.is_symlink())
             and (path.is_symlink() or not stat.S_ISREG(path.lstat().st_mode))]
    if taken:
        raise IcrGraphError(f"{taken[0]} is not a chunk file (a folder, link, FIFO or device): "
                            "remove it, or run the sweep into another output folder")
    for i, path in enumerate(files):
        if path.exists():
            found_values, why = _verified(path, *chunks[i], spec_hash, mechanism_hash)
            if found_values is None:
                tell(f"sweep: {path.name} {why}: recomputed")
            else:
                values[i] = found_values
    todo = [i for i in range(len(chunks)) if i not in values]
    if max_chunks is not None:
        todo = todo[:max_chunks]
    done = len(values)

    def finish(i: int, found: Array) -> None:
        nonlocal done
        start, stop = chunks[i]
        _write_atomically(files[i], values=found, start=start, stop=stop,
                          spec_hash=spec_hash, mechanism_hash=mechanism_hash,
                          checksum=_stamp(found, start, stop, spec_hash, mechanism_hash))
        values[i] = found
        done += 1
        if show:
            sys.stderr.write(f"\rsweep: {done}/{len(chunks)} chunks")
            sys.stderr.flush()

    if executor is None:
        for i in todo:
            finish(i, compute_chunk(text, *chunks[i]))
    else:
        futures = {i: executor.submit(compute_chunk, text, *chunks[i]) for i in todo}
        for i, future in futures.items():
            finish(i, future.result())
    if show:
        sys.stderr.write("\n")
    if len(values) < len(chunks):
        missing = len(chunks) - len(values)
        raise IcrGraphError(f"{missing} of {len(files)} chunks are still to do; run again to "
                            "resume")
    result = np.concatenate([values[i] for i in range(len(chunks))]).reshape(spec.shape())
    _write_atomically(folder / "result.npz", values=result, **_axes_arrays(spec))
    return result


def _axes_arrays(spec: SweepSpec) -> dict[str, Array]:
    out: dict[str, Array] = {}
    for prefix, axes in (("pose", spec.poses), ("redundant", spec.redundant),
                         ("design", spec.design)):
        for name, values in axes.items():
            out[f"{prefix}.{name}"] = np.asarray(values)
    return out


def executor_for(workers: int | None = None, dask: str | None = None) -> tuple[Any, Any]:
    """Return an executor and what to close afterwards.

    A process pool of ``workers``, or a Dask client (``dask="local"`` starts a local cluster of
    ``workers`` processes).
    """
    if workers is not None and workers < 1:
        raise IcrGraphError(f"--workers {workers}: give 1 or more worker processes")
    if dask:
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise IcrGraphError("Dask is not installed: pip install 'icrgraph[dask]'") from None
        if dask != "local":
            return _remote(Client, dask)
        cluster = LocalCluster(n_workers=workers or 2, threads_per_worker=1,
                               processes=True, dashboard_address=None)
        client = Client(cluster)
        return client.get_executor(), _Closer(client, cluster)
    if workers and workers > 1:
        from concurrent.futures import ProcessPoolExecutor

        pool = ProcessPoolExecutor(workers)
        return pool, _Closer(pool)
    return None, _Closer()


def _remote(client_class: Any, address: str) -> tuple[Any, Any]:
    """Connect to the Dask scheduler at ``address``, or say why not and what to do."""
    scheme, _, rest = address.rpartition("://")
    host, _, port = rest.rpartition(":")
    if scheme not in ("", "tcp", "tls", "inproc", "ucx") or not host or not port.isdigit():
        raise IcrGraphError(f"--dask {address!r}: give the scheduler's address with its port, "
                            "such as tcp://10.0.0.5:8786 (or --dask local)")
    try:
        client = client_class(address, timeout="10s")
    except (OSError, TimeoutError, ValueError) as error:
        raise IcrGraphError(f"--dask {address}: no Dask scheduler answers there ({error}); start "
                            "one (dask scheduler), check the address and port, or use --dask "
                            "local") from None
    return client.get_executor(), _Closer(client)


class _Closer:
    def __init__(self, *things: Any) -> None:
        self.things = things

    def close(self) -> None:
        for thing in self.things:
            (getattr(thing, "close", None) or thing.shutdown)()
