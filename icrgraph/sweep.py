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

import itertools
import json
import math
import sys
from collections.abc import Mapping
from concurrent.futures import Executor
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from .errors import IcrGraphError
from .measures import REGISTRY

__all__ = ["SweepSpec", "run_sweep"]

Array = npt.NDArray[np.float64]


def _axis(values: Any, what: str) -> list[float]:
    """A list of values, or ``[start, stop, count]`` as an even range."""
    if isinstance(values, Mapping) and set(values) == {"from", "to", "count"}:
        return list(np.linspace(values["from"], values["to"], int(values["count"])))
    if isinstance(values, list | tuple) and all(isinstance(v, int | float) for v in values):
        return [float(v) for v in values]
    raise IcrGraphError(f"{what}: give a list of numbers or {{from: a, to: b, count: n}}")


@dataclass(frozen=True)
class SweepSpec:
    """What to sweep. Angles are degrees here, as in files.

    ``poses``: ``x``, ``y`` and ``angle`` axes of the platform pose (an omitted axis keeps the
    file's value). ``redundant``: an axis per redundant parameter (omitted: as in the file).
    ``design``: offsets added to joint coordinates, keyed ``JOINT.x`` or ``JOINT.y``; the
    product of all design axes gives the variants.
    """

    mechanism: str
    poses: dict[str, list[float]] = field(default_factory=dict)
    redundant: dict[str, list[float]] = field(default_factory=dict)
    design: dict[str, list[float]] = field(default_factory=dict)
    measure: str = "distance"
    chunk: int = 20000

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], *, where: str = "sweep spec") -> SweepSpec:
        known = {"mechanism", "poses", "redundant", "design", "measure", "chunk"}
        unknown = set(data) - known
        if unknown:
            raise IcrGraphError(f"{where}: unknown field(s) {sorted(unknown)}; "
                                f"known: {sorted(known)}")
        if "mechanism" not in data:
            raise IcrGraphError(f"{where}: name the mechanism (a bundled name or a file)")
        poses = {k: _axis(v, f"{where}: poses.{k}") for k, v in (data.get("poses") or {}).items()}
        bad = set(poses) - {"x", "y", "angle"}
        if bad:
            raise IcrGraphError(f"{where}: poses take x, y and angle, not {sorted(bad)}")
        measure = str(data.get("measure", "distance"))
        if measure not in REGISTRY:
            raise IcrGraphError(f"{where}: measure must be one of {', '.join(REGISTRY)}, "
                                f"not {measure!r}")
        return cls(
            mechanism=str(data["mechanism"]),
            poses=poses,
            redundant={str(k): _axis(v, f"{where}: redundant.{k}")
                       for k, v in (data.get("redundant") or {}).items()},
            design={str(k): _axis(v, f"{where}: design.{k}")
                    for k, v in (data.get("design") or {}).items()},
            measure=measure,
            chunk=int(data.get("chunk", 20000)),
        )

    @classmethod
    def from_yaml(cls, path: str | Path) -> SweepSpec:
        from .yamlio import compose_document, read_text

        text, problem = read_text(path, "sweep spec")
        if problem is not None:
            raise IcrGraphError(problem.format(str(path)))
        document = compose_document(text)
        if document.problems:
            raise IcrGraphError("\n".join(p.format(str(path)) for p in document.problems))
        if not isinstance(document.data, dict):
            raise IcrGraphError(f"{path}: a sweep spec is a mapping of fields")
        spec = cls.from_dict(document.data, where=str(path))
        if not Path(spec.mechanism).is_absolute() and Path(spec.mechanism).suffix in (
                ".yaml", ".yml"):
            spec = cls(**{**spec.__dict__,
                          "mechanism": str(Path(path).parent / spec.mechanism)})
        return spec

    def to_dict(self) -> dict[str, Any]:
        return {"mechanism": self.mechanism, "poses": self.poses, "redundant": self.redundant,
                "design": self.design, "measure": self.measure, "chunk": self.chunk}

    # -- the axes -------------------------------------------------------------------------------
    def shape(self) -> tuple[int, int, int]:
        """(designs, poses, redundant values)."""
        return (math.prod(len(v) for v in self.design.values()),
                math.prod(len(v) for v in self.poses.values()),
                math.prod(len(v) for v in self.redundant.values()))

    @property
    def size(self) -> int:
        return math.prod(self.shape())

    def chunks(self) -> list[tuple[int, int]]:
        return [(start, min(self.size, start + self.chunk))
                for start in range(0, self.size, self.chunk)]


def _design(spec: SweepSpec, index: int) -> tuple[tuple[str, float], ...]:
    keys = list(spec.design)
    values = list(itertools.product(*spec.design.values()))[index] if keys else ()
    return tuple(zip(keys, values, strict=True))


@lru_cache(maxsize=16)
def _robot(mechanism_name: str, design: tuple[tuple[str, float], ...]) -> Any:
    """The robot of one design variant, cached per worker process so that every chunk after
    a worker's first reuses it. Variants are measured in the frame of the original robot,
    so that their values compare."""
    from .library import load
    from .robot import Robot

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
    """The measure at points ``start`` to ``stop`` of the sweep (NaN where unreachable or
    outside the actuator ranges). A plain function of plain arguments, for any executor."""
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
    from .outputs import write_with

    write_with(path, lambda temporary: np.savez(temporary, **arrays))


def run_sweep(spec: SweepSpec, output: str | Path, *, executor: Executor | Any = None,
              progress: bool | None = None, max_chunks: int | None = None) -> Array:
    """Run ``spec``, writing each chunk under ``output`` and the whole result to
    ``output/result.npz``; returns the values, shape ``spec.shape()``.

    Chunks already on disk are not redone (resume). ``executor`` is anything with
    ``submit(fn, *args)`` returning a future with ``result()``: a
    ``concurrent.futures.ProcessPoolExecutor``, Dask's ``client.get_executor()`` (or the
    Dask ``Client`` itself); None runs serially. ``max_chunks`` stops after that many new
    chunks (the rest is left for a later run).
    """
    folder = Path(output)
    folder.mkdir(parents=True, exist_ok=True)
    manifest = folder / "spec.json"
    # The axes keep the spec's order: it is the order of the result's dimensions, so it is
    # part of what the sweep is (sorting the keys would mislabel every value).
    text = json.dumps(spec.to_dict())
    if manifest.exists() and manifest.read_text() != text:
        raise IcrGraphError(f"{folder} holds a different sweep (see {manifest}); "
                            "choose another output folder")
    if not manifest.exists():
        from .outputs import write_atomic

        write_atomic(manifest, text)
    show = sys.stderr.isatty() if progress is None else progress
    chunks = spec.chunks()
    files = [folder / f"chunk-{i:06d}.npz" for i in range(len(chunks))]
    todo = [i for i, f in enumerate(files) if not f.exists()]
    if max_chunks is not None:
        todo = todo[:max_chunks]
    done = len(chunks) - len([i for i, f in enumerate(files) if not f.exists()])

    def finish(i: int, values: Array) -> None:
        nonlocal done
        _write_atomically(files[i], values=values, start=chunks[i][0], stop=chunks[i][1])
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
    if not all(f.exists() for f in files):
        missing = sum(not f.exists() for f in files)
        raise IcrGraphError(f"{missing} of {len(files)} chunks are still to do; run again to "
                            "resume")
    values = np.concatenate([np.load(f)["values"] for f in files]).reshape(spec.shape())
    _write_atomically(folder / "result.npz", values=values, **_axes_arrays(spec))
    return values


def _axes_arrays(spec: SweepSpec) -> dict[str, Array]:
    out: dict[str, Array] = {}
    for prefix, axes in (("pose", spec.poses), ("redundant", spec.redundant),
                         ("design", spec.design)):
        for name, values in axes.items():
            out[f"{prefix}.{name}"] = np.asarray(values)
    return out


def executor_for(workers: int | None = None, dask: str | None = None) -> tuple[Any, Any]:
    """An executor and what to close afterwards: a process pool of ``workers``, or a Dask
    client (``dask="local"`` starts a local cluster of ``workers`` processes)."""
    if dask:
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise IcrGraphError("Dask is not installed: pip install 'icrgraph[dask]'") from None
        if dask == "local":
            cluster = LocalCluster(n_workers=workers or 2, threads_per_worker=1,
                                   processes=True, dashboard_address=None)
            client = Client(cluster)
            return client.get_executor(), _Closer(client, cluster)
        client = Client(dask)
        return client.get_executor(), _Closer(client)
    if workers and workers > 1:
        from concurrent.futures import ProcessPoolExecutor

        pool = ProcessPoolExecutor(workers)
        return pool, _Closer(pool)
    return None, _Closer()


class _Closer:
    def __init__(self, *things: Any) -> None:
        self.things = things

    def close(self) -> None:
        for thing in self.things:
            (getattr(thing, "close", None) or thing.shutdown)()
