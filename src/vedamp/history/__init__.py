"""Earthquake response: ground-motion records, time histories and random vibration.

Modules
-------
raw
    :class:`RawHistory`, the arrays every time-history method returns.
"""
