"""Derived values of an immutable object, computed once and kept where the object declares.

A frozen dataclass whose derived values are dear (a plan's traced program, a chain's table of
body pairs) computes each on first use and keeps it. ``functools.cached_property`` would write
it into the instance's ``__dict__``, behind the back of an object that says it is immutable;
:class:`memo` keeps it in the field the class declares for it, ``_memo``, which takes no part
in equality, hashing or the repr, and which :func:`dataclasses.replace` starts afresh.

Examples
--------
>>> from dataclasses import dataclass, field
>>> @dataclass(frozen=True)
... class Square:
...     side: float
...     _memo: dict = field(default_factory=dict, init=False, repr=False, compare=False)
...     @memo
...     def area(self) -> float:
...         "The area, computed once."
...         return self.side ** 2
>>> s = Square(3.0)
>>> s.area, s == Square(3.0), Square.area.known(s), "area" in vars(s)
(9.0, True, True, False)
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cached_property
from typing import Any, Generic, Self, TypeVar, overload

from icrgraph.errors import InternalError

__all__ = ["memo"]

T = TypeVar("T")


class memo(cached_property[T], Generic[T]):
    """A ``cached_property`` that keeps its value in the instance's declared ``_memo`` dict.

    Sphinx, ``inspect`` and numpydoc read it as the ``cached_property`` it is.
    """

    def __init__(self, func: Callable[[Any], T]) -> None:
        super().__init__(func)

    @overload
    def __get__(self, instance: None, owner: type[Any] | None = None) -> Self: ...

    @overload
    def __get__(self, instance: object, owner: type[Any] | None = None) -> T: ...

    def __get__(self, instance: object | None, owner: type[Any] | None = None) -> Self | T:
        if instance is None:
            return self
        store = self._store(instance)
        name = self.attrname or self.func.__name__
        if name not in store:
            store[name] = self.func(instance)
        value: T = store[name]
        return value

    def known(self, instance: object) -> bool:
        """Whether the value has been computed for ``instance`` (it costs nothing to read)."""
        return (self.attrname or self.func.__name__) in self._store(instance)

    @staticmethod
    def _store(instance: object) -> dict[str, Any]:
        store = getattr(instance, "_memo", None)
        if not isinstance(store, dict):
            raise InternalError(f"{type(instance).__name__} uses memo but declares no _memo "
                                "field (field(default_factory=dict, init=False, ...))")
        return store
