"""The flat modules of icrgraph 0.2, kept importable under their old names.

``import icrgraph.avoidance`` (and every other module that moved into a subpackage) gives the
module at its new home, the same object, with a :class:`DeprecationWarning` that names it.
"""

from __future__ import annotations

import importlib
import importlib.machinery
import sys
import warnings
from collections.abc import Callable, Mapping
from types import ModuleType
from typing import TYPE_CHECKING, cast

if TYPE_CHECKING:
    from importlib.abc import Loader

__all__ = ["MOVED", "as_attributes", "install", "renamed"]

#: Old module name (under ``icrgraph.``) -> the module that holds its code now.
MOVED = {
    "avoidance": "icrgraph.analysis",
    "centrodes": "icrgraph.analysis",
    "chain": "icrgraph.structure",
    "compiled": "icrgraph.backend",
    "display": "icrgraph._report",
    "fileformat": "icrgraph.model",
    "graphs": "icrgraph._graphs",
    "jacobian": "icrgraph.kinematics",
    "joints": "icrgraph.model",
    "kernel": "icrgraph.icr",
    "legs": "icrgraph.kinematics",
    "library": "icrgraph.model",
    "maps": "icrgraph.analysis",
    "outputs": "icrgraph._files",
    "paths": "icrgraph.analysis",
    "planning": "icrgraph.analysis",
    "plotting": "icrgraph.plots",
    "report": "icrgraph._report",
    "singularity": "icrgraph.robot",
    "sweep": "icrgraph.analysis",
    "transmission": "icrgraph.analysis",
    "velocity": "icrgraph.structure",
    "viewer": "icrgraph.plots",
    "warm": "icrgraph._warm",
    "yamlio": "icrgraph.model",
}


_HOMES_SPEC: dict[str, importlib.machinery.ModuleSpec | None] = {}


class _Alias:
    """Find ``icrgraph.<old>`` and load it as the module at its new home.

    A meta path finder and loader by their protocols (``find_spec``, ``create_module``,
    ``exec_module``): ``importlib.abc`` would import ``importlib.resources`` into every
    ``import icrgraph``, a third of the command line's start-up.
    """

    def find_spec(self, fullname: str, path: object = None,
                  target: object = None) -> importlib.machinery.ModuleSpec | None:
        prefix, _, old = fullname.partition(".")
        if prefix != "icrgraph" or old not in MOVED:
            return None
        return importlib.machinery.ModuleSpec(fullname, cast("Loader", self))

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        home = MOVED[spec.name.partition(".")[2]]
        warnings.warn(f"{spec.name} moved to {home} (icrgraph 0.3); import it from there, "
                      "or the names it documents from their subpackage", DeprecationWarning,
                      stacklevel=2)
        module = importlib.import_module(home)
        # the import system sets __spec__ to this alias's next: kept, to be put back
        _HOMES_SPEC[spec.name] = module.__spec__
        return module

    def exec_module(self, module: ModuleType) -> None:
        # the module at its new home is already executed; the old name only points at it, and
        # the module keeps its own spec (a package stays a package for importlib.resources)
        alias = module.__spec__.name if module.__spec__ is not None else ""
        if alias in _HOMES_SPEC:
            module.__spec__ = _HOMES_SPEC.pop(alias)


def install() -> None:
    """Put the finder of the old module names on :data:`sys.meta_path`, once."""
    if not any(isinstance(finder, _Alias) for finder in sys.meta_path):
        sys.meta_path.append(_Alias())


def as_attributes(package: str, lookup: Callable[[str], object]) -> Callable[[str], object]:
    """Return the package's ``__getattr__``: the old module names as attributes too.

    ``icrgraph.viewer.view(m)`` after ``import icrgraph``, as 0.2 allowed, gives the module at
    its new home (with the DeprecationWarning of the import); every other name goes to
    ``lookup`` (the lazy face's).

    Parameters
    ----------
    package : str
        The package (``"icrgraph"``).
    lookup : callable
        Its lazy ``__getattr__``.

    Returns
    -------
    callable
        The ``__getattr__``.

    Examples
    --------
    >>> import warnings, icrgraph
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("ignore")
    ...     icrgraph.viewer.view is icrgraph.plots.view
    True
    """

    def attribute(name: str) -> object:
        if name in MOVED:
            return importlib.import_module(f"{package}.{name}")
        return lookup(name)

    return attribute


def renamed(module: str, names: Mapping[str, str],
            lookup: Callable[[str], object] | None = None,
            why: str = "") -> Callable[[str], object]:
    """Return a module ``__getattr__`` that keeps the renamed public names of icrgraph 0.2.

    Each old name of ``names`` gives the value of its new name, with a DeprecationWarning
    saying which; every other name goes to ``lookup`` (a lazy face's own ``__getattr__``), or
    is refused as Python refuses a missing attribute.

    Parameters
    ----------
    module : str
        The module's name (``__name__``).
    names : mapping of str to str
        Old name to new name.
    lookup : callable, optional
        Where a name that was not renamed is looked up (default: none, refused).
    why : str
        Added to the warning.

    Returns
    -------
    callable
        The module's ``__getattr__``.

    Examples
    --------
    >>> import icrgraph.measures as measures, warnings
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     value = measures.DEFAULT_MAXIMISE
    >>> value, str(caught[0].message)
    ('projective', 'icrgraph.measures.DEFAULT_MAXIMISE is now DEFAULT_MEASURE')
    """
    def __getattr__(name: str) -> object:
        new = names.get(name)
        if new is not None:
            warnings.warn(f"{module}.{name} is now {new}{why}", DeprecationWarning, stacklevel=2)
            return lookup(new) if lookup is not None else getattr(sys.modules[module], new)
        if lookup is not None:
            return lookup(name)
        raise AttributeError(f"module {module!r} has no attribute {name!r}")

    return __getattr__
