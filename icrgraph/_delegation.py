"""An object made of parts, offering the parts' methods and attributes as its own.

A model too large for one class is split into parts, each a class of its own module with one
concern (a position model's placement, joint variables, equations, tables and solver); the
model keeps the parts and offers what users call on them through :class:`delegate` and
:class:`shared`, so that its API stays one object while each concern is written, documented
and tested once, in its part. ``Model.method`` is the part's function itself (its docstring and
signature, for ``help``, Sphinx and numpydoc); ``model.method`` is the bound method of the
model's part.

Examples
--------
>>> class Counter:
...     def __init__(self):
...         self.count = 0
...     def add(self, k: int) -> int:
...         "Add ``k`` to the count and return it."
...         self.count += k
...         return self.count
>>> class Model:
...     add = delegate("counter", Counter.add)
...     count = shared("counter", "count")
...     def __init__(self):
...         self.counter = Counter()
>>> m = Model()
>>> m.add(2), m.add(3), m.count
(2, 5, 5)
>>> Model.add.__doc__
'Add ``k`` to the count and return it.'
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Concatenate, Generic, ParamSpec, TypeVar, overload

from icrgraph.errors import ImmutableError

__all__ = ["delegate", "shared"]

P = ParamSpec("P")
R = TypeVar("R")
T = TypeVar("T")


class delegate(Generic[P, R]):
    """A method of the part named ``part``, offered on the object that holds the part.

    Parameters
    ----------
    part : str
        The attribute of the object that holds the part.
    method : callable
        The part's method (its class's function).

    Examples
    --------
    >>> class Part:
    ...     def twice(self, x: float) -> float:
    ...         "Return twice ``x``."
    ...         return 2 * x
    >>> class Whole:
    ...     twice = delegate("part", Part.twice)
    ...     part = Part()
    >>> Whole().twice(4)
    8
    """

    def __init__(self, part: str, method: Callable[Concatenate[Any, P], R]) -> None:
        self.part = part
        self.method = method
        self.__doc__ = method.__doc__
        self.__wrapped__ = method

    @overload
    def __get__(self, obj: None, owner: type | None = None) -> Callable[Concatenate[Any, P], R]:
        ...

    @overload
    def __get__(self, obj: object, owner: type | None = None) -> Callable[P, R]:
        ...

    def __get__(self, obj: object | None, owner: type | None = None) -> Callable[..., R]:
        if obj is None:
            return self.method
        bound: Callable[P, R] = getattr(getattr(obj, self.part), self.method.__name__)
        return bound


class shared(Generic[T]):
    """An attribute of the part named ``part``, offered on the object that holds the part.

    Parameters
    ----------
    part : str
        The attribute of the object that holds the part.
    name : str, optional
        The part's attribute (default: the name it is given in the class).
    writable : bool
        Whether setting it on the object sets it on the part.

    Examples
    --------
    >>> class Part:
    ...     size = 3.0
    >>> class Whole:
    ...     size = shared("part")
    ...     part = Part()
    >>> Whole().size
    3.0
    """

    def __init__(self, part: str, name: str | None = None, *, writable: bool = False) -> None:
        self.part = part
        self.name = name or ""
        self.writable = writable

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = self.name or name
        self.__doc__ = f"The ``{self.name}`` of the {self.part} (see ``{owner.__name__}``)."

    @overload
    def __get__(self, obj: None, owner: type | None = None) -> shared[T]:
        ...

    @overload
    def __get__(self, obj: object, owner: type | None = None) -> T:
        ...

    def __get__(self, obj: object | None, owner: type | None = None) -> T | shared[T]:
        if obj is None:
            return self
        value: T = getattr(getattr(obj, self.part), self.name)
        return value

    def __set__(self, obj: object, value: T) -> None:
        if not self.writable:
            raise ImmutableError(f"{self.name} is read-only (it belongs to the {self.part})")
        setattr(getattr(obj, self.part), self.name, value)
