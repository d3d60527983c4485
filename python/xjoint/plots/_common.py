"""The axes a figure of :mod:`xjoint.plots` draws into: the caller's, or a new figure's."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import TYPE_CHECKING, Any, cast

from ..errors import PythonLayerError

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


def figure_of(ax: Axes) -> Figure:
    """The figure ``ax`` draws on (what a figure function returns when given ``ax``)."""
    return cast("Figure", ax.figure)


def axes_or_new(ax: Axes | None, figsize: tuple[float, float]) -> tuple[Figure, Axes, bool]:
    """(figure, axes, new): the caller's ``ax`` and its figure, or a new figure of ``figsize``
    [in] with one axes (``new``: the function owns the figure, and lays it out)."""
    if ax is not None:
        return figure_of(ax), ax, False
    import matplotlib.pyplot as plt

    fig, new_ax = plt.subplots(figsize=figsize)
    return fig, new_ax, True


def _flat(ax: Any) -> Iterator[Axes]:
    """The axes of ``ax``: one Axes, or a sequence or array of them (as ``plt.subplots`` gives)."""
    from matplotlib.axes import Axes

    if isinstance(ax, Axes):
        yield ax
    else:
        for item in ax:
            yield from _flat(item)


def panels_or_new(ax: Axes | Sequence[Axes] | None, count: int, figsize: tuple[float, float],
                  what: str) -> tuple[Figure, list[Axes], bool]:
    """(figure, axes, new): the caller's ``count`` axes (``what`` says which, for the error), or a
    new figure of ``figsize`` [in] with ``count`` axes in a row."""
    if ax is None:
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, count, figsize=figsize, squeeze=False)
        return fig, list(axes[0]), True
    given = list(_flat(ax))
    if len(given) != count:
        raise PythonLayerError(f"ax: expected {count} axes ({what}), got {len(given)}")
    return figure_of(given[0]), given, False

