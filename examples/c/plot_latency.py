"""The latency histograms of ``xjoint-rt-latency --histogram FILE`` as a figure.

    python examples/c/plot_latency.py target/c/latency_hist.csv target/c/latency_hist.png

One panel per timing (the controller step alone, the sensor chain plus the step), one line
per case: the share of the control periods per bin (log-spaced, 10 per decade) against the
latency, both axes logarithmic, so that the tail's few periods in a million show.
"""

import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(src: str, out: str) -> int:
    data: dict[tuple[str, str], list[tuple[float, float, int]]] = defaultdict(list)
    with open(src) as f:
        for row in csv.DictReader(f):
            data[(row["timing"], row["case"])].append(
                (float(row["bin_low_us"]), float(row["bin_high_us"]), int(row["count"])))
    present = {t for t, _ in data}
    timings = [t for t in ("step", "sensors+step") if t in present] + sorted(present - {"step", "sensors+step"})
    fig, axes = plt.subplots(1, len(timings), figsize=(6 * len(timings), 4.2), sharey=True, squeeze=False)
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
        ax.set_title(f"{timing} (C ABI)")
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].set_ylabel("share of control periods per bin")
    axes[0][-1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
