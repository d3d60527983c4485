"""The report's C ABI section: the latency of every controller through the C ABI
(``crates/xjoint-c``), measured by ``xjoint-rt-latency`` (``examples/c/rt_latency.c``), which
``make demo`` runs before the report (10^5 periods per case, into the report's folder as
``c-latency.csv`` and ``c-latency-hist.csv``; ``make bench-c`` runs 10^6); drawn by
:func:`xjoint.plots.latency_figure`."""

from __future__ import annotations

import csv
import html
import os

from ..plots import latency_figure
from ._output import save_figure


def c_abi_section(folder: str) -> str:
    """The C ABI section's HTML: the latency table and histogram when ``folder`` holds
    ``c-latency.csv`` and ``c-latency-hist.csv`` (written by ``make demo``), else a note."""
    table_csv, hist_csv = os.path.join(folder, "c-latency.csv"), os.path.join(folder, "c-latency-hist.csv")
    head = ("<section id='c-abi'><h2>The controllers through the C ABI</h2><p>Every controller is callable from C and "
            "C++ (<code>crates/xjoint-c</code>, header <code>include/xjoint.h</code>; see the README's \"Deploying a "
            "controller\"): its step allocates nothing and takes no lock, and a C loop of seed 000 Fig. 11 logs what "
            "<code>xjoint simulate</code> logs, bit for bit (<code>make test</code>).</p>")
    if not (os.path.exists(table_csv) and os.path.exists(hist_csv)):
        return head + ("<p>Latency: not measured in this run (<code>make demo</code> measures it before writing the "
                       "report, <code>make bench-c</code> at full length).</p></section>")
    with open(table_csv) as f:
        rows = list(csv.DictReader(f))
    cells = "".join(
        f"<tr><td>{html.escape(r['case'])}</td><td>{r['steps']}</td>"
        + "".join(f"<td>{r[k] or '-'}</td>" for k in ("step_p50_us", "step_p99_us", "step_p999_us", "step_max_us",
                                                        "chain_p50_us", "chain_p99_us", "chain_p999_us", "chain_max_us"))
        + "</tr>" for r in rows)
    picture = "c-latency-hist.png"
    save_figure(latency_figure(hist_csv), os.path.join(folder, picture), dpi=110, svg=False)
    return (
        head + "<p>Latency of each control period, timed one by one with CLOCK_MONOTONIC in a closed loop against the "
        "C plant (the plant not timed), on this shared 2-core VM under normal scheduling [us]: the controller step alone, "
        "and the sensor chain (encoders, filters, estimator) plus the step. Seed 000 reports 40 us (PHFMC) and 60 us "
        "(admittance) per period in MATLAB. The first row, an empty timed region, is the machine's own jitter: the "
        "maxima of milliseconds come from the host, not from the step (see the README).</p>"
        "<table><tr><th>case</th><th>periods</th><th>step p50</th><th>p99</th><th>p99.9</th><th>max</th>"
        f"<th>sensors + step p50</th><th>p99</th><th>p99.9</th><th>max</th></tr>{cells}</table>"
        f"<img src='{picture}' alt='Latency histograms of the controller steps through the C ABI (share of the control "
        "periods per bin, log-log), the step alone and the sensor chain plus the step'></section>"
    )


__all__ = ["c_abi_section"]
