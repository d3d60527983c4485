"""Tutorial 2, reproduce a figure of seed 001: Fig. 8 (the 2J2C robot driven along x into the zone
where the task-space CTC is unstable; the PCTC on the same path) from the scenario file the wheel
ships, and the linearised analysis behind it (Figs. 6-7: the largest real part of the closed-loop
poles along alpha_1 = alpha_2), against the paper's values.

Run by ``make docs`` in ``target/docs/src/_generated/tutorials/``: it writes ``seed001_figure-*.png`` and
``seed001_figure-output.txt``, which the page shows.
"""

import os

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402

from xjoint import scenario  # noqa: E402
from xjoint.papers import EXAMPLES, seed001  # noqa: E402
from xjoint.plots import runs_figure  # noqa: E402
from xjoint.report.figures import sweep_2j2c_figure  # noqa: E402

# --- Fig. 8: the scenario file, both variants (CTC, PCTC) --------------------------------------------------------------
path = os.path.join(EXAMPLES, "seed001-fig8-2j2c.toml")
sc = scenario.load(path)
runs = sc.run()
runs_figure(sc, runs).savefig("seed001_figure-fig8.png", dpi=100)
lines = [f"{sc.name}: {sc.description}"]
for run in runs:
    r = run.result
    if r.saturated.any():
        first = int(np.argmax(r.saturated))
        lines.append(f"{run.label}: the tensions first reach the 140 N saturation at t = {r.t[first]:.2f} s, "
                     f"alpha = {np.degrees(r.alpha[first]).round(1).tolist()} deg (paper: diverge at [47.2, 47.1] deg)")
    else:
        lines.append(f"{run.label}: never saturates; largest tension {r.tensions.max():.1f} N, "
                     f"final x error {abs(r.ee[-1, 0] - r.q_d[-1, 0]) * 1e3:.2f} mm")

# --- Figs. 6-7: the linearised closed loop along alpha_1 = alpha_2 (0.5 deg steps) --------------------------------------
sweep = seed001.sweep_2j2c(step_deg=0.5)
sweep_2j2c_figure(sweep, seed001.PAPER_2J2C_DEG).savefig("seed001_figure-sweep.png", dpi=120)
for name in ("CTC", "PCTC"):
    interval = seed001.unstable_interval(sweep["alpha_deg"], sweep[name])
    paper = seed001.PAPER_2J2C_DEG[name]
    ours = "none" if interval is None else f"[{interval[0]:.1f}, {interval[1]:.1f}]"
    lines.append(f"{name} unstable for alpha_1 = alpha_2 in {ours} deg (paper: [{paper[0]}, {paper[1]}] deg)")
with open("seed001_figure-output.txt", "w") as fh:
    fh.write("\n".join(lines) + "\n")
print("\n".join(lines))
ctc = next(r.result for r in runs if r.label == "CTC")
pctc = next(r.result for r in runs if r.label == "PCTC")
assert ctc.saturated.any() and not pctc.saturated.any()
