"""The latency histograms of ``xjoint-rt-latency --histogram FILE`` as a figure
(:func:`xjoint.plots.latency_figure`, which the report uses too).

    python examples/c/plot_latency.py target/c/latency_hist.csv target/c/latency_hist.png
"""

import sys

import matplotlib

matplotlib.use("Agg")

from xjoint.plots import latency_figure  # noqa: E402

if __name__ == "__main__":
    latency_figure(sys.argv[1]).savefig(sys.argv[2], dpi=110)
    print(f"wrote {sys.argv[2]}")
