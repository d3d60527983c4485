"""Deprecated names: they keep working for one release and say which name replaces them."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .errors import PythonLayerError


def warn_renamed(old: str, new: str, *, stacklevel: int = 3) -> None:
    """A :class:`DeprecationWarning` at the caller's caller: ``old`` is deprecated, use ``new``."""
    warnings.warn(f"{old} is deprecated and will be removed in the next release: use {new}", DeprecationWarning,
                  stacklevel=stacklevel)


def grid_in_radians(function: str, positional: tuple, axes: Any, axes_deg: Any) -> list[NDArray[np.float64]]:
    """The grid of a map, one axis per angle [rad]: ``axes=``; the former form, in degrees (the
    third argument without keyword, or ``axes_deg=``), is converted with a DeprecationWarning."""
    if positional or axes_deg is not None:
        if axes is not None or len(positional) + (axes_deg is not None) != 1:
            raise PythonLayerError("axes: give the grid once, as axes=[...] in radians")
        warn_renamed(f"{function}(robot, ..., axes_deg)", f"{function}(robot, ..., axes=...) in radians", stacklevel=4)
        old = positional[0] if positional else axes_deg
        return [np.radians(np.asarray(a, dtype=float)) for a in old]
    if axes is None:
        raise PythonLayerError("axes: missing: the grid of each angle [rad]")
    return [np.asarray(a, dtype=float) for a in axes]
