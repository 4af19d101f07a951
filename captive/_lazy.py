"""Fields of frozen result objects that are made when first read.

A result often holds tables (pandas DataFrames) that most of its readers never look at: a batch
refit writes a campaign's coefficients and never reads its residual table. Such a field can be
given as a :class:`Deferred` (how to make the value, and optionally the plain data it is made
from); the value is made the first time the attribute is read, and kept. Any other value is
stored and read as it is, so a result made by hand takes its tables as before.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

__all__ = ["Deferred", "DeferredField", "data_of", "defer_fields", "deferred"]


class Deferred:
    """A field value made on first access by ``build()``; ``data``: what it is made from (plain
    values the library's own readers use without making the table), or None."""

    __slots__ = ("build", "data")

    def __init__(self, build: Callable[[], Any], data: Any = None) -> None:
        self.build = build
        self.data = data


class DeferredField:
    """A dataclass field that may hold a :class:`Deferred` (a data descriptor)."""

    def __init__(self, name: str) -> None:
        self.name = name

    def __get__(self, obj: Any, owner: Any = None) -> Any:
        if obj is None:
            return self
        value = obj.__dict__[self.name]
        if type(value) is Deferred:
            value = value.build()
            obj.__dict__[self.name] = value
        return value

    def __set__(self, obj: Any, value: Any) -> None:
        obj.__dict__[self.name] = value


def defer_fields(cls: type, names: Iterable[str]) -> None:
    """Let the fields ``names`` of the dataclass ``cls`` (and its subclasses) be deferred.

    Call after the ``@dataclass`` decorator: the generated ``__init__`` stores every field
    through the descriptor, and pickling makes every deferred value first (a
    :class:`Deferred` holds closures).
    """
    names = tuple(names)
    for name in names:
        setattr(cls, name, DeferredField(name))
    previous = getattr(cls, "__getstate__", None)

    def __getstate__(self: Any) -> Any:
        for name in names:
            getattr(self, name)
        if previous is not None and previous is not object.__getstate__:
            return previous(self)
        return dict(self.__dict__)

    setattr(cls, "__getstate__", __getstate__)  # noqa: B010 - a class made elsewhere


def deferred(build: Callable[[], Any], data: Any = None) -> Any:
    """A :class:`Deferred` (typed as the field it stands for)."""
    return Deferred(build, data)


def data_of(obj: Any, name: str) -> Any:
    """The plain data a deferred field is made from, or None (made already, or none kept)."""
    raw = obj.__dict__.get(name)
    return raw.data if type(raw) is Deferred else None


def replace(obj: Any, **changes: Any) -> Any:
    """:func:`dataclasses.replace` that keeps deferred fields deferred (not made to be copied)."""
    import dataclasses

    for f in dataclasses.fields(obj):
        if f.name not in changes and f.init:
            raw = obj.__dict__.get(f.name)
            if type(raw) is Deferred:
                changes[f.name] = raw
    return dataclasses.replace(obj, **changes)
