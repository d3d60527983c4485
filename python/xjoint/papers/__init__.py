"""Reproductions of the three papers that specify xjoint, one module per paper, each
computing from the presets (and the scenario files of ``examples/``) as the paper states
them, with the paper's numbers beside them; nothing is tuned to match. They return
NumPy arrays, numbers and models; :mod:`xjoint.plots` draws them and :mod:`xjoint.report`
assembles them into the report.

- :mod:`xjoint.papers.seed000`: Testard et al. 2026, force control (PHFMC, admittance, cobot).
- :mod:`xjoint.papers.seed001`: Testard et al. 2024, underactuated robots, CTC and PCTC, statics
  and stability maps.
- :mod:`xjoint.papers.seed003`: Fasquelle et al. 2022, the 3-X robot: identification and the
  joint-space CTC with joint angles from the motor encoders.
"""

from __future__ import annotations

import os

#: the scenario files of the repository (one per experiment of the papers)
EXAMPLES = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", "..", "..", "examples"))

__all__ = ["EXAMPLES"]
