"""The ``progress`` option of the long calls (maps, simulations, rest poses, equilibria,
linearisations, stability paths): None or False for nothing, True for a bar on stderr, or a
callable ``progress(done, total)``. The core counts its units of work (grid points, control
periods, differenced columns, solver iterations against their cap) and the bindings call the
callable from the calling thread, at most every 20 ms, while the core runs without the GIL."""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterator
from typing import TypeAlias

from .errors import PythonLayerError

Progress: TypeAlias = bool | Callable[[int, int], object] | None
"""What ``progress=`` takes."""


class _Bar:
    """``label [#####.....] done/total`` on stderr, redrawn in place."""

    def __init__(self, label: str) -> None:
        self.label, self.open = label, False

    def __call__(self, done: int, total: int) -> None:
        filled = 40 * done // max(total, 1)
        sys.stderr.write(f"\r{self.label} [{'#' * filled}{'.' * (40 - filled)}] {done}/{total}")
        self.open = done < total
        if not self.open:
            sys.stderr.write("\n")
        sys.stderr.flush()

    def close(self) -> None:
        if self.open:  # stopped short (Ctrl-C, an error): end the line
            sys.stderr.write("\n")
            self.open = False


@contextlib.contextmanager
def reporter(progress: Progress, label: str) -> Iterator[Callable[[int, int], object] | None]:
    """The callable to hand to the core for ``progress`` (None for no report)."""
    if progress is None or progress is False:
        yield None
    elif progress is True:
        bar = _Bar(label)
        try:
            yield bar
        finally:
            bar.close()
    elif callable(progress):
        yield progress
    else:
        raise PythonLayerError(f"progress: expected True, False, None or a callable(done, total), got {progress!r}")
