"""An identification checked against its data (:mod:`xjoint.ident`):
:func:`identification_figure`."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..ident import Samples


def identification_figure(samples: Samples, torques: Sequence[ArrayLike], constant: Sequence[ArrayLike],
                          growing: Sequence[ArrayLike], *, title: str | None = None) -> Figure:
    """Joint 1's torque and cable 1's tension rebuilt from the identified models against time
    (seed 003 Figs. 4, 5 and 7 style), three panels: ``torques`` = (Gamma_m = Z f, Gamma_rf with
    friction, Gamma_r without) of :func:`xjoint.ident.torque_reconstruction`; ``constant`` and
    ``growing`` = (from the forces, from the cable model) of
    :func:`xjoint.ident.tension_reconstruction` with the constant-stiffness cables and with the
    stiffness growing with tension. ``title`` heads the first panel. Returns a new figure."""
    import matplotlib.pyplot as plt

    gm, grf, gr = (np.asarray(v, dtype=float) for v in torques)
    fig, axes = plt.subplots(3, 1, figsize=(10, 8.5), sharex=True)
    axes[0].plot(samples.t, gm[:, 0], color="tab:blue", lw=2.5, alpha=0.6, label="Gamma_m = Z f")
    axes[0].plot(samples.t, grf[:, 0], color="tab:green", lw=0.9, label="Gamma_rf (with friction)")
    axes[0].plot(samples.t, gr[:, 0], color="tab:red", lw=0.9, label="Gamma_r (no friction)")
    axes[0].set_ylabel("joint 1 torque [N m]")
    if title is not None:
        axes[0].set_title(title, fontsize=9)
    for ax, pair, panel in ((axes[1], constant, "constant stiffness"), (axes[2], growing, "stiffness growing with tension")):
        forces, model = (np.asarray(v, dtype=float) for v in pair)
        ax.plot(samples.t, forces[:, 0], color="black", lw=0.9, label="from the forces (Eq. 55)")
        ax.plot(samples.t, model[:, 0], color="tab:orange", lw=0.9, label="from the cable model")
        ax.set_ylabel("cable 1 tension [N]")
        ax.set_title(panel, fontsize=9)
    for ax in axes:
        ax.legend(fontsize=9, loc="upper right")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    return fig


__all__ = ["identification_figure"]
