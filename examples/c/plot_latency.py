"""The latency histograms of ``xjoint-rt-latency --histogram FILE`` as a figure
(:func:`xjoint.plots.plot_latency`, which the report uses too).

    python examples/c/plot_latency.py target/c/latency_hist.csv target/c/latency_hist.png
"""

import sys

import matplotlib

matplotlib.use("Agg")

from xjoint.plots import plot_latency  # noqa: E402

if __name__ == "__main__":
    print(f"wrote {plot_latency(sys.argv[1], sys.argv[2])}")
