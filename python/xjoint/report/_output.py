"""How the report writes its figures: a PNG and, beside it, an SVG (the report's style)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def save_figure(fig: Figure, path: str, *, dpi: int, svg: bool = True, **options: Any) -> str:
    """Writes ``fig`` to ``path`` and, for a PNG with ``svg``, an SVG beside it (``options``:
    those of ``Figure.savefig``), then closes it; returns ``path``."""
    import matplotlib.pyplot as plt

    fig.savefig(path, dpi=dpi, **options)
    if svg and path.endswith(".png"):
        fig.savefig(path[:-4] + ".svg", **options)
    plt.close(fig)
    return path
