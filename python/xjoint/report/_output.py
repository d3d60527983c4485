"""How the report writes its files: figures as PNG (an SVG beside it where the section asks for
one, or everywhere with ``write_report(svg=True)``), and the runs' logs as Parquet (compressed
CSV without pyarrow), at a reduced rate, so that the report travels."""

from __future__ import annotations

import gzip
import os
from contextlib import contextmanager
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from collections.abc import Iterator

    from matplotlib.figure import Figure

    from ..sim import SimResult

#: whether :func:`save_figure` writes an SVG beside a PNG whose section does not say
_SVG_EVERYWHERE = [False]

#: the report's logs keep every ``LOG_STRIDE``-th control period (5 ms at 1 kHz); the full log of
#: any run: ``xjoint simulate examples/NAME.toml -o out/``
LOG_STRIDE = 5

#: the columns of a log that are flags or indices (the others are float32 in the Parquet file)
_FLAGS = ("saturated", "clamped", "in_contact")


@contextmanager
def svg_everywhere(on: bool) -> Iterator[None]:
    """Within the block, :func:`save_figure` writes an SVG beside every PNG (``on``) or only where
    its caller asks for one."""
    before = _SVG_EVERYWHERE[0]
    _SVG_EVERYWHERE[0] = on
    try:
        yield
    finally:
        _SVG_EVERYWHERE[0] = before


def save_figure(fig: Figure, path: str, *, dpi: int, svg: bool | None = None, **options: Any) -> str:
    """Writes ``fig`` to ``path`` and, for a PNG with ``svg`` (None: only inside
    :func:`svg_everywhere`), an SVG beside it (``options``: those of ``Figure.savefig``), then
    closes it; returns ``path``."""
    import matplotlib.pyplot as plt

    fig.savefig(path, dpi=dpi, **options)
    if (_SVG_EVERYWHERE[0] if svg is None else svg) and path.endswith(".png"):
        fig.savefig(path[:-4] + ".svg", **options)
    plt.close(fig)
    return path


#: the width the report's page gives a figure [CSS px] (document.STYLE: 1100 px less the padding)
PAGE_PX = 1076


def printed_font_sizes(fig: Figure, dpi: float) -> list[float]:
    """The sizes [pt] of a figure's texts as the report shows it: its PNG at ``dpi`` drawn at its
    pixel size (96 px an inch), or shrunk to the page's width when wider."""
    from matplotlib.text import Text

    fig.canvas.draw()
    scale = min(float(dpi), PAGE_PX / fig.get_figwidth()) / 96.0
    return [float(t.get_fontsize()) * scale for t in fig.findobj(Text) if t.get_visible() and t.get_text().strip()]


def has_pyarrow() -> bool:
    try:
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        return False
    return True


def write_log(folder: str, stem: str, result: SimResult, stride: int = LOG_STRIDE) -> str:
    """Writes the log of a run (:meth:`xjoint.SimResult.columns`, every ``stride``-th row) as
    ``stem.parquet`` (zstd; t in float64, the flags as uint8, min_cable as int8, the rest in
    float32: 7 significant digits) or, without pyarrow, ``stem.csv.gz`` (9 digits); returns the
    file's name."""
    names, table = result.columns()
    rows = table[::stride]
    if not has_pyarrow():
        name = stem + ".csv.gz"
        with gzip.open(os.path.join(folder, name), "wt", encoding="utf-8") as f:
            np.savetxt(f, rows, delimiter=",", header=",".join(names), comments="", fmt="%.9g")
        return name
    import pyarrow as pa
    import pyarrow.parquet as pq

    columns: dict[str, Any] = {}
    for key, col in zip(names, rows.T):
        if key == "t":
            columns[key] = pa.array(col, pa.float64())
        elif key in _FLAGS:
            columns[key] = pa.array(col.astype(np.uint8))
        elif key == "min_cable":
            columns[key] = pa.array(col.astype(np.int8))
        else:
            columns[key] = pa.array(col.astype(np.float32))
    name = stem + ".parquet"
    pq.write_table(pa.table(columns), os.path.join(folder, name), compression="zstd", compression_level=9,
                   use_dictionary=False, use_byte_stream_split=True)
    return name
