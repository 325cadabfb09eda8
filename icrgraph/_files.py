r"""Output files: checked before any long computation starts, written atomically.

:func:`check_outputs` refuses, with a message naming the path and the fix, an output whose
folder does not exist or cannot be written, a path that is a folder, an existing file
(unless overwriting is asked for), one of the inputs, two outputs at one path, and a suffix
the writer cannot produce. :func:`write_atomic` writes through a temporary file created
with ``O_EXCL`` in the target's folder (:func:`tempfile.mkstemp`), then renamed over the
target: a reader never sees half a file, and a symlink planted at a predictable temporary
name cannot redirect the write.

Examples
--------
>>> import tempfile, pathlib
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> write_atomic(folder / "out.txt", "hello\n")
>>> (folder / "out.txt").read_text()
'hello\n'
>>> try:
...     check_outputs([folder / "missing" / "x.png"])
... except OutputPathError as error:
...     print(str(error).split(":")[-1].strip())
create it first, or choose another place
"""

from __future__ import annotations

import os
import tempfile
import threading
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path

from icrgraph.errors import OutputPathError

__all__ = ["check_outputs", "write_atomic", "write_together", "write_with"]


def check_outputs(paths: Iterable[str | os.PathLike[str] | None], *, overwrite: bool = False,
                  suffixes: Sequence[Sequence[str] | None] | None = None,
                  inputs: Iterable[str | os.PathLike[str]] = ()) -> list[Path]:
    """Check that every given output path (None entries are skipped) can be written.

    Parameters
    ----------
    paths : iterable of path or None
        The outputs.
    overwrite : bool
        Whether an existing file may be replaced.
    suffixes : sequence of (sequence of str or None), optional
        For each path, the suffixes allowed (such as ``(".png", ".svg", ".pdf")``).
    inputs : iterable of path
        Files read by the command: none of them may be an output.

    Returns
    -------
    list of Path
        The outputs checked.

    Raises
    ------
    OutputPathError
        If any cannot be written; the message names the path and the fix.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> check_outputs([folder / "plot.png"], suffixes=[(".png",)])[0].name
    'plot.png'
    """
    given = list(paths)
    allowed = list(suffixes) if suffixes is not None else [None] * len(given)
    read = {_key(Path(p)) for p in inputs}
    checked: list[Path] = []
    seen: dict[str, Path] = {}
    for raw, kinds in zip(given, allowed, strict=True):
        if raw is None:
            continue
        path = Path(raw)
        try:
            _check_one(path, kinds, overwrite)
        except OutputPathError:
            raise
        except OSError as exc:   # a name the file system refuses outright
            raise OutputPathError(f"{path}: cannot be written there ({exc.strerror or exc})"
                                  ": choose another name or place") from None
        key = _key(path)
        if key in read:
            raise OutputPathError(f"{path} is also an input of this command: write the "
                                  "result elsewhere")
        if key in seen:
            raise OutputPathError(f"{path} is given as two outputs: choose two names")
        seen[key] = path
        checked.append(path)
    return checked


def _check_one(path: Path, kinds: Sequence[str] | None, overwrite: bool) -> None:
    text = str(path)
    if len(path.name.encode()) > 255:
        raise OutputPathError(f"{text[:60]}...: the file name is longer than 255 bytes; "
                              "choose a shorter one")
    if not text or text.endswith(os.sep) or path.is_dir():
        raise OutputPathError(f"{text or repr(text)} is a folder: name a file inside it")
    if kinds and path.suffix.lower() not in kinds:
        raise OutputPathError(f"{path}: the file must end in {', '.join(kinds)}")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise OutputPathError(f"{path}: the folder {folder} does not exist: create it "
                              "first, or choose another place")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputPathError(f"{path}: the folder {folder} is not writable: choose "
                              "another place")
    if path.exists() and not overwrite:
        raise OutputPathError(f"{path} exists: choose another name, or pass --overwrite "
                              "to replace it")


def _key(path: Path) -> str:
    try:
        return str(path.resolve())
    except OSError:
        return str(path.absolute())


def _umask() -> int:
    """Return the process's umask.

    Reading it means setting it: for that instant it is the strict ``077``, so that a file another
    thread creates then is private, never too open.
    """
    with _UMASK_LOCK:
        mask = os.umask(0o077)
        os.umask(mask)
    return mask


_UMASK_LOCK = threading.Lock()


def write_with(path: str | os.PathLike[str], writer: Callable[[str], None], *,
               mode: int | None = None) -> None:
    """Call ``writer(temporary)`` to write a file beside ``path``, then rename it into place.

    The temporary is created exclusively (``O_EXCL``, by :func:`tempfile.mkstemp`) in the
    target's folder; on any failure it is removed and the target is left as it was. The file
    gets the permissions a new file would (``0666`` less the umask), not the temporary's
    ``0600``, unless ``mode`` says otherwise.

    Parameters
    ----------
    path : str or path-like
        The file.
    writer : callable
        Writes the content to the temporary path it is given.
    mode : int, optional
        The file's permissions (default: those of a new file).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "note.txt"
    >>> write_with(target, lambda temporary: pathlib.Path(temporary).write_text("ok"))
    >>> target.read_text()
    'ok'
    """
    target = Path(path)
    temporary = _beside(target)
    try:
        writer(temporary)
        os.chmod(temporary, 0o666 & ~_umask() if mode is None else mode)
        os.replace(temporary, target)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def write_atomic(path: str | os.PathLike[str], data: str | bytes, *,
                 mode: int | None = None) -> None:
    """Write ``data`` (text as UTF-8) to ``path`` atomically (see :func:`write_with`).

    Parameters
    ----------
    path : str or path-like
        The file.
    data : str or bytes
        What to write (text as UTF-8).
    mode : int, optional
        The file's permissions (default: those of a new file).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "note.txt"
    >>> write_atomic(target, "ok")
    >>> target.read_text()
    'ok'
    """
    write_with(path, lambda temporary: _fill(temporary, data), mode=mode)


def write_together(files: Sequence[tuple[str | os.PathLike[str],
                                         str | bytes | Iterable[str]]]) -> None:
    r"""Write several files that belong together: all of them, or none.

    Each is written in full to a temporary beside it first; only then are they renamed into
    place, one after the other. Where a rename fails (or the process is interrupted between
    them), those already renamed are put back as they were, so no file is left without the
    others. (A crash of the machine in the microseconds between two renames is the one case
    left.)

    Parameters
    ----------
    files : sequence of (path, data)
        The files and what to write: text or bytes, or an iterable of text pieces (written as
        they come, in constant memory; text as UTF-8).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> write_together([(folder / "a.yaml", "a: 1\n"), (folder / "a.csv", "a\n1\n")])
    >>> sorted(p.name for p in folder.iterdir())
    ['a.csv', 'a.yaml']
    """
    staged: list[tuple[Path, str]] = []
    try:
        for path, data in files:
            target = Path(path)
            staged.append((target, _beside(target)))
            _fill(staged[-1][1], data)
            os.chmod(staged[-1][1], 0o666 & ~_umask())
        placed: list[tuple[Path, str | None]] = []
        try:
            for target, temporary in staged:
                backup = None
                if target.exists() and not target.is_symlink():
                    backup = temporary + ".old"
                    os.link(target, backup)   # the old file kept until all are in place
                placed.append((target, backup))
                os.replace(temporary, target)
        except BaseException:
            for target, backup in reversed(placed):
                if backup is not None:
                    os.replace(backup, target)
                else:
                    target.unlink(missing_ok=True)
            raise
        for _, backup in placed:
            if backup is not None:
                Path(backup).unlink(missing_ok=True)
    finally:
        for _, temporary in staged:
            Path(temporary).unlink(missing_ok=True)


def _beside(target: Path) -> str:
    """Create a new, empty temporary file beside ``target`` (exclusively), to rename onto it."""
    folder = target.parent if str(target.parent) else Path(".")
    descriptor, temporary = tempfile.mkstemp(prefix=f".{target.stem}.", suffix=target.suffix,
                                             dir=folder)
    os.close(descriptor)
    return temporary


def _fill(temporary: str, data: str | bytes | Iterable[str]) -> None:
    """Write ``data`` (text as UTF-8, or text pieces as they come) to the file ``temporary``."""
    with open(temporary, "wb") as handle:
        if isinstance(data, str | bytes):
            handle.write(data.encode("utf-8") if isinstance(data, str) else data)
        else:
            for piece in data:
                handle.write(piece.encode("utf-8"))
