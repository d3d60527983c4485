"""The exceptions of xjoint. :class:`XjointError` (a ``ValueError``) is raised by the core
and by every layer above it; its ``field`` names the field or quantity at fault and its
``reason`` says why, so that a program can react to the field and a person can fix the input.

>>> import xjoint
>>> try:
...     xjoint.Robot.preset("2j2c").end_effector([0.1])
... except xjoint.XjointError as e:
...     print(e.field, "|", e.reason)
alpha | expected 2 values, got 1

:class:`InternalError` (an :class:`XjointError`) is a bug of xjoint, not of the input: a panic
of the Rust core caught at the binding boundary, "internal error, please report: ...".
"""

from __future__ import annotations

import numpy as np

from ._native import InternalError, XjointError


class PythonLayerError(XjointError):
    """An :class:`XjointError` raised by the Python layers (scenario files, identification):
    ``field`` and ``reason`` as given, else the message ``"field: reason"`` split in two."""

    def __init__(self, message: str, *, field: str | None = None, reason: str | None = None) -> None:
        super().__init__(message)
        head, _, tail = message.partition(": ")
        self.field = head if field is None else field
        self.reason = tail if reason is None else reason


def count(name: str, value: object, low: int = 0) -> int:
    """``value`` as a whole number >= ``low`` (a count, an index, a number of threads), else a
    :class:`PythonLayerError` naming ``name`` (the core takes them unsigned: a negative or
    fractional one would otherwise fail with an unnamed OverflowError or TypeError)."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise PythonLayerError(f"{name}: expected a whole number, got {value!r}")
    if value < low:
        raise PythonLayerError(f"{name}: must be >= {low}, got {value}")
    if value > 2**64 - 1:  # what the core's unsigned integers hold
        raise PythonLayerError(f"{name}: must be at most 2**64 - 1, got {value}")
    return int(value)


__all__ = ["XjointError", "InternalError", "PythonLayerError", "count"]
