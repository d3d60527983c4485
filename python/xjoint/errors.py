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

import os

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


__all__ = ["XjointError", "InternalError", "PythonLayerError", "count", "read_text_file"]


def read_text_file(path: object, what: str, error: type[XjointError] = XjointError) -> str:
    """The UTF-8 text of the file at ``path`` (a robot description, a scenario, a study), or an
    ``error`` naming ``what`` and why it cannot be read: a path that is not a string or a path
    object (an integer, which ``open`` would take for a file descriptor), a device or a FIFO
    (which would block), text that is not UTF-8."""
    if not isinstance(path, (str, os.PathLike)):
        raise error(f"{what}: expected a path (str or os.PathLike), got {type(path).__name__} {path!r}")
    if os.path.exists(path) and not os.path.isfile(path):
        raise error(f"could not read {what} '{path}': not a regular file")
    try:
        with open(path, encoding="utf-8") as f:
            return f.read()
    except UnicodeDecodeError as e:
        raise error(f"could not read {what} '{path}': not UTF-8 text ({e.reason} at byte {e.start})") from None
