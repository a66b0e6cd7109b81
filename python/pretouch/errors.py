"""The exceptions pretouch raises, all under one base, :class:`PretouchError`.

Bad input (a parameter out of range, a malformed file or description) raises a subclass
of both :class:`PretouchError` and :class:`ValueError`, so ``except ValueError`` keeps
working; the message names the parameter, field or line and what was expected. The
compiled core raises the same classes: its C++ exceptions of the same names
(``cpp/include/pretouch/common/errors.hpp``) are translated to these.

Example
-------
>>> from pretouch.errors import PretouchError, InputError
>>> issubclass(InputError, ValueError) and issubclass(InputError, PretouchError)
True
"""

from __future__ import annotations


class PretouchError(Exception):
    """Base of every error pretouch raises on purpose."""


class InputError(PretouchError, ValueError):
    """A parameter or input broke its rule (the message names it, the rule and the value)."""


class PCDError(InputError):
    """A PCD file is missing, malformed, or lacks the fields needed."""


class WavError(InputError):
    """A WAV file is missing or malformed."""


class SceneError(InputError):
    """A scene file or scene description is invalid; the message names the field."""


class ConcurrentUseError(PretouchError, RuntimeError):
    """An object that is not thread-safe was called from a second thread while busy."""


__all__ = ["PretouchError", "InputError", "PCDError", "WavError", "SceneError",
           "ConcurrentUseError"]
