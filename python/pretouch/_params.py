"""Bound C++ parameter structs from Python: their fields, copies, pickling and keyword
overrides with named errors (one home for what pretouch.grasping and pretouch.haptics
both need)."""

from __future__ import annotations

import copyreg
from typing import Any

from .errors import InputError


def fields(params) -> dict[str, Any]:
    """The bound fields of a parameter struct, by name."""
    return {name: getattr(params, name) for name in dir(params)
            if not name.startswith("_") and not callable(getattr(params, name))}


def restore(cls, values: dict[str, Any]):
    """A default-built ``cls`` with ``values`` set (the inverse of :func:`fields`)."""
    params = cls()
    for name, value in values.items():
        setattr(params, name, value)
    return params


def picklable(*classes) -> None:
    """Lets the structs pickle (and deep-copy) by their fields, so that they can be sent to
    worker processes (a Dask cluster, multiprocessing)."""
    for cls in classes:
        copyreg.pickle(cls, lambda p, _c=cls: (restore, (_c, fields(p))))


def with_overrides(cls, base, overrides: dict[str, Any], what: str):
    """``cls()`` (or a copy of ``base``: the caller's struct is left as it was) with
    ``overrides`` set by name, then validated.

    Raises
    ------
    InputError
        For an unknown name (the known ones listed), a wrong type or a value out of range.
    """
    params = cls() if base is None else restore(cls, fields(base))
    known = fields(params)
    for name, value in overrides.items():
        if name not in known:
            raise InputError(f"{name} is not a {what} parameter (known: {', '.join(sorted(known))})")
        try:
            setattr(params, name, value)
        except TypeError as e:
            raise InputError(f"{name} has the wrong type: {e}") from None
    params.validate()
    return params
