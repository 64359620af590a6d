"""``START:STOP:N`` ranges of the command line (``--omega``, ``--temperature``, ``--vary``)."""

from __future__ import annotations

import math

from .errors import InputError

__all__ = ["parse_range"]


def parse_range(text: str, option: str):
    """Parse ``START:STOP:N`` into ``(start, stop, n)``; raises InputError naming ``option``."""
    parts = text.split(":")
    if len(parts) != 3:
        raise InputError(option, f"expected START:STOP:N, got {text!r}")
    try:
        start, stop = float(parts[0]), float(parts[1])
    except ValueError:
        raise InputError(option, f"START and STOP must be numbers, got {text!r}") from None
    try:
        count = int(parts[2])
    except ValueError:
        raise InputError(option, f"N must be a whole number, got {parts[2]!r}") from None
    if not (math.isfinite(start) and math.isfinite(stop)):
        raise InputError(option, "START and STOP must be finite")
    if count < 1:
        raise InputError(option, f"N must be at least 1, got {count}")
    if count == 1 and start != stop:
        raise InputError(option, "with N = 1, START and STOP must be equal")
    return start, stop, count
