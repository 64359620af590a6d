"""The exception hierarchy of vedamp.

Every error vedamp raises on purpose derives from :class:`VedampError`.  The
command-line interface turns :class:`InputError` into one line on stderr naming
the offending field and exit status 2; :class:`ConvergenceError` says which
mode failed and why, and carries the last approximation.
"""

from __future__ import annotations

from typing import Any


class VedampError(Exception):
    """Base class of all errors raised by vedamp."""


class InputError(VedampError, ValueError):
    """A user's mistake: a bad value, a missing or unknown field, a bad file.

    Parameters
    ----------
    field : str
        Dotted name of the offending field (``"dampers[1].alpha"``), or a
        short description of what was being read (a file name).
    message : str
        What is wrong with it, in a few words.
    """

    def __init__(self, field: str, message: str):
        self.field = field
        self.message = message
        super().__init__(f"{field}: {message}" if field else message)

    def __reduce__(self):  # so that it crosses process boundaries (a sweep's workers) whole
        return type(self), (self.field, self.message)


class ConvergenceError(VedampError, RuntimeError):
    """A solver did not converge.

    Parameters
    ----------
    message : str
        What failed, naming the mode and the reason.
    mode : int or None
        1-based number of the mode whose branch failed, if any.
    last : Any
        The last approximation reached (for instance ``(t, s, q)`` of a
        continuation branch), so the caller can inspect it.
    """

    def __init__(self, message: str, mode: int | None = None, last: Any = None):
        self.mode = mode
        self.last = last
        super().__init__(message)

    def __reduce__(self):
        return type(self), (str(self), self.mode, self.last)
