"""The latency of the controllers through the C ABI drawn: :func:`latency_figure`."""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def latency_figure(hist_csv: str | os.PathLike[str]) -> Figure:
    """The latency histograms of ``xjoint-rt-latency --histogram FILE`` (the C ABI; ``hist_csv``
    is that file): one panel per timing (the controller step alone, the sensor chain plus the
    step), one line per case, the share of the control periods per log-spaced bin against the
    latency, both axes logarithmic so that the tail's few periods in a million show. Returns a
    new figure."""
    import csv
    from collections import defaultdict

    import matplotlib.pyplot as plt

    data: dict[tuple[str, str], list[tuple[float, float, int]]] = defaultdict(list)
    with open(hist_csv) as f:
        for row in csv.DictReader(f):
            data[(row["timing"], row["case"])].append((float(row["bin_low_us"]), float(row["bin_high_us"]), int(row["count"])))
    present = {t for t, _ in data}
    timings = [t for t in ("step", "sensors+step") if t in present] + sorted(present - {"step", "sensors+step"})
    fig, axes = plt.subplots(1, max(len(timings), 1), figsize=(6 * max(len(timings), 1), 4.4), sharey=True, squeeze=False)
    for ax, timing in zip(axes[0], timings):
        for (t, case), bins in sorted(data.items()):
            if t != timing:
                continue
            total = sum(c for _, _, c in bins)
            centres = [(lo * hi) ** 0.5 for lo, hi, _ in bins]
            ax.step(centres, [c / total for _, _, c in bins], where="mid", label=case)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("latency [us]")
        ax.set_title(f"{timing} (C ABI)", fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].set_ylabel("share of control periods per bin")
    axes[0][-1].legend(fontsize=9)
    fig.tight_layout()
    return fig


__all__ = ["latency_figure"]
