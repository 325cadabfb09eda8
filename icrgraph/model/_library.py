"""The bundled mechanisms, loadable by name from any install."""

from __future__ import annotations

from functools import cache
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING

from icrgraph.errors import UnknownMechanismError

if TYPE_CHECKING:
    from icrgraph.model._mechanism import Mechanism

__all__ = ["DEFAULT_MECHANISM", "bundled_names", "bundled_path", "load"]

DEFAULT_MECHANISM = "baron2018-rpr"


@cache
def _bundled_dir() -> Path:
    # A wheel carries the files inside the package; a source checkout keeps them at the top.
    packaged = Path(str(resources.files("icrgraph"))) / "mechanisms"
    if packaged.is_dir():
        return packaged
    return Path(__file__).resolve().parents[2] / "mechanisms"


def bundled_names() -> list[str]:
    """Return the names of the mechanisms that ship with icrgraph.

    Returns
    -------
    list of str
        The names, sorted: each one loads with :func:`load`.

    Examples
    --------
    >>> import icrgraph
    >>> "baron2018-rpr" in icrgraph.bundled_names()
    True
    """
    return sorted(path.stem for path in _bundled_dir().glob("*.yaml"))


def bundled_path(name: str) -> Path:
    """Return the file of a bundled mechanism.

    Parameters
    ----------
    name : str
        A bundled mechanism's name.

    Returns
    -------
    Path
        Its file.

    Raises
    ------
    UnknownMechanismError
        If no bundled mechanism has that name (the message suggests close ones).

    Examples
    --------
    >>> bundled_path("fourbar").name
    'fourbar.yaml'
    """
    path = _bundled_dir() / f"{name}.yaml"
    if not path.is_file():
        import difflib

        close = difflib.get_close_matches(name, bundled_names(), n=3)
        hint = f"; did you mean {', '.join(close)}?" if close else ""
        raise UnknownMechanismError(
            f"{name!r} is neither a file nor a bundled mechanism{hint} "
            "(`icrgraph list` shows the bundled ones)"
        )
    return path


def load(mechanism: str | Path | Mechanism | None = None) -> Mechanism:
    """Load a mechanism from a file path or a bundled name (``None``: the paper's robot).

    Parameters
    ----------
    mechanism : str, Path, Mechanism or None
        A YAML file, the name of a bundled mechanism (:func:`bundled_names`), or a
        mechanism (returned as it is).

    Returns
    -------
    Mechanism
        Checked: an invalid file raises with every problem located.

    Raises
    ------
    MechanismFileError
        If the file has problems (each with its line, column and fix).
    UnknownMechanismError
        If the name is neither a file nor a bundled mechanism.

    Examples
    --------
    >>> import icrgraph
    >>> icrgraph.load("fourbar").link_names
    ('1', '2', '3', '4')
    """
    from icrgraph.model._mechanism import Mechanism

    if isinstance(mechanism, Mechanism):
        return mechanism
    if mechanism is None:
        mechanism = DEFAULT_MECHANISM
    path = Path(mechanism)
    try:
        exists = path.exists()
    except OSError:   # a name the file system refuses (too long): read it to say so
        exists = True
    if path.suffix in (".yaml", ".yml") or exists:
        return Mechanism.from_yaml(path)
    # a bundled file: checked against the schema by the test suite, not on every load
    # imported here so that naming the bundled files (the command line's --help) needs no numpy
    from icrgraph.model._mechanism import read_mechanism

    return read_mechanism(bundled_path(str(mechanism)), trusted=True)
