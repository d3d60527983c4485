"""How the report writes its files: figures as palette PNG (an SVG beside it where the section asks
for one, or everywhere with ``write_report(svg=True)``), the runs' logs as Parquet (compressed
CSV without pyarrow) at a reduced rate, and the maps' arrays in float32, so that the report
travels (``make demo``: at most :data:`REPORT_BUDGET_MB`)."""

from __future__ import annotations

import gzip
import io
import os
from contextlib import contextmanager
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from collections.abc import Iterator

    from matplotlib.figure import Figure

    from ..sim import SimResult

#: the most ``make demo``'s report may weigh [MB, 10^6 bytes] (issue 32: "a report that travels");
#: the Makefile's demo target fails beyond it
REPORT_BUDGET_MB = 25

#: the colours of a report PNG: matplotlib's RGBA render quantised to a palette of this many
#: (Pillow's fast octree), about a third of the bytes; :func:`save_figure` checks the palette
#: image against the render (:data:`MIN_PSNR_DB`) and keeps the full-colour PNG where it is worse
PALETTE_COLOURS = 256
#: the least peak signal-to-noise ratio [dB] of a palette PNG against matplotlib's render (38 dB:
#: a root-mean-square error of 3 levels in 255, the anti-aliased edges' shades; the report's
#: figures measured 39-60 dB)
MIN_PSNR_DB = 38.0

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


def palette_png(render: bytes) -> tuple[bytes, float]:
    """A PNG (matplotlib's render) as a palette PNG of :data:`PALETTE_COLOURS` colours, and its
    peak signal-to-noise ratio against the render [dB] (inf: no colour changed)."""
    from PIL import Image

    image = Image.open(io.BytesIO(render))
    image.load()
    rgba = image.convert("RGBA")
    opaque = int(np.asarray(rgba)[..., 3].min()) == 255
    source = rgba.convert("RGB") if opaque else rgba
    quantised = source.quantize(PALETTE_COLOURS, method=Image.Quantize.FASTOCTREE)
    out = io.BytesIO()
    quantised.save(out, format="PNG", optimize=True)
    before = np.asarray(source, dtype=float)
    after = np.asarray(quantised.convert(source.mode), dtype=float)
    mse = float(np.mean((before - after) ** 2))
    return out.getvalue(), (float("inf") if mse == 0.0 else 10.0 * float(np.log10(255.0**2 / mse)))


def save_figure(fig: Figure, path: str, *, dpi: int, svg: bool | None = None, **options: Any) -> str:
    """Writes ``fig`` to ``path`` (a PNG: as a palette PNG, :func:`palette_png`, unless that
    loses more than :data:`MIN_PSNR_DB` allows) and, for a PNG with ``svg`` (None: only inside
    :func:`svg_everywhere`), an SVG beside it (``options``: those of ``Figure.savefig``), then
    closes it; returns ``path``."""
    import matplotlib.pyplot as plt

    if path.endswith(".png"):
        render = io.BytesIO()
        fig.savefig(render, format="png", dpi=dpi, **options)
        palette, psnr = palette_png(render.getvalue())
        with open(path, "wb") as f:
            f.write(palette if psnr >= MIN_PSNR_DB and len(palette) < render.tell() else render.getvalue())
    else:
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


def write_arrays(path: str, arrays: dict[str, Any]) -> str:
    """Writes ``arrays`` as a compressed NPZ with the float64 ones in float32 (7 significant
    digits: the maps' margins, determinants and angles are read at far less); returns ``path``."""
    stored: dict[str, Any] = {k: np.asarray(v, np.float32) if np.asarray(v).dtype == np.float64 else np.asarray(v)
                              for k, v in arrays.items()}
    np.savez_compressed(path, **stored)
    return path


def save_map(smap: Any, path: str) -> str:
    """Writes a :class:`xjoint.StabilityMap` as :meth:`xjoint.StabilityMap.save` does (the same
    arrays, the same names), in float32 (:func:`write_arrays`); returns ``path``."""
    import tempfile

    with tempfile.TemporaryDirectory() as scratch:
        full = os.path.join(scratch, "map.npz")
        smap.save(full)
        with np.load(full) as arrays:
            return write_arrays(path, dict(arrays))


def report_bytes(folder: str) -> dict[str, int]:
    """What a report weighs: the bytes of its files (every file under ``folder``), by extension
    (``"png"``, ``"html"``, ...; ``""`` for none)."""
    sizes: dict[str, int] = {}
    for root, _, names in os.walk(folder):
        for name in names:
            kind = name.rsplit(".", 1)[1] if "." in name else ""
            sizes[kind] = sizes.get(kind, 0) + os.path.getsize(os.path.join(root, name))
    return sizes


def check_budget(folder: str, budget_mb: float = REPORT_BUDGET_MB) -> str:
    """The report's weight against its budget (10^6 bytes a MB): a line to print when it is within,
    else :class:`SystemExit` naming the weight by extension (files left by an earlier run count too)."""
    sizes = report_bytes(folder)
    total = sum(sizes.values())
    detail = ", ".join(f"{kind or 'no extension'} {n / 1e6:.1f}" for kind, n in sorted(sizes.items(), key=lambda kv: -kv[1]))
    line = f"{folder}: {total / 1e6:.1f} MB (budget {budget_mb:g} MB; by extension, MB: {detail})"
    if total > budget_mb * 1e6:
        raise SystemExit(f"error: {line}: over its budget (files left by an earlier run count too: rm -rf {folder})")
    return line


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
