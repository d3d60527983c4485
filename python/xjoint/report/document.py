"""The report as a document: the papers it reproduces, the summary of findings (one row per
paper item: the paper's value, ours, the difference, a verdict, a link to the section), figures
numbered with captions, a two-level table of contents, the page's style.

Sections write plain HTML (``<h2>``/``<h3>`` headings, ``<img>`` whose ``alt`` is the caption)
and add their :class:`Finding` rows to a :class:`Findings`; :func:`assemble` numbers the
figures, gives the headings their anchors and builds the contents and the summary.
"""

from __future__ import annotations

import html
import re
from dataclasses import dataclass, field

#: The papers the report reproduces (the seed files of the specification), as cited.
PAPERS: dict[str, str] = {
    "seed 000": "N. J. S. Testard, C. Chevallereau, P. Wenger, <i>Force Control of an Underactuated Tendon-Driven "
                "Manipulator</i>, IEEE/ASME Transactions on Mechatronics, 2026 (in press)",
    "seed 001": "N. J. S. Testard, C. Chevallereau, P. Wenger, <i>Control analysis of an underactuated bio-inspired "
                "robot</i>, Robotica, 2024",
    "seed 003": "B. Fasquelle, P. Khanna, C. Chevallereau, D. Chablat, D. Creusot, S. Jolivet, P. Lemoine, P. Wenger, "
                "<i>Identification and Control of a 3-X Cable-Driven Manipulator Inspired From the Bird's Neck</i>, "
                "Journal of Mechanisms and Robotics, 2022",
}

VERDICTS = ("reproduced", "differs", "not reproducible", "held out")


@dataclass(frozen=True)
class Finding:
    """One row of the summary: a paper's item against ours."""

    paper: str
    """A key of :data:`PAPERS`."""
    item: str
    """The figure, table or section ("Fig. 8", "Table 1", "§5.1")."""
    shows: str
    paper_value: str
    ours: str
    difference: str
    verdict: str
    """One of :data:`VERDICTS`."""
    reason: str
    """One line: why it differs or cannot be reproduced (or how it was checked)."""
    anchor: str
    """The id of the section that shows it."""

    def __post_init__(self) -> None:
        if self.paper not in PAPERS:
            raise ValueError(f"Finding.paper: {self.paper!r} is not one of {', '.join(PAPERS)}")
        if self.verdict not in VERDICTS:
            raise ValueError(f"Finding.verdict: {self.verdict!r} is not one of {', '.join(VERDICTS)}")


@dataclass
class Findings:
    """The summary's rows, in the order the sections add them."""

    rows: list[Finding] = field(default_factory=list)

    def add(self, paper: str, item: str, shows: str, paper_value: str, ours: str, difference: str, verdict: str,
            reason: str, anchor: str) -> None:
        self.rows.append(Finding(paper, item, shows, paper_value, ours, difference, verdict, reason, anchor))


STYLE = (
    "body{font-family:sans-serif;max-width:1100px;margin:auto;padding:0 12px;line-height:1.4}"
    "figure{margin:12px 0}figure img{max-width:100%;height:auto;display:block}"
    "figcaption{font-size:0.9em;color:#333;margin-top:4px}"
    "pre{background:#f6f6f6;padding:8px;overflow-x:auto}table{border-collapse:collapse;margin:8px 0}"
    "td,th{border:1px solid #ccc;padding:3px 6px;vertical-align:top}table.m td{font-family:monospace}"
    "table.summary td:nth-child(7){white-space:nowrap}.reproduced{color:#106010}.differs{color:#a05000}"
    ".not-reproducible{color:#a00000}.held-out{color:#555}nav ul ul{font-size:0.92em}"
)


def _slug(text: str, taken: set[str]) -> str:
    base = re.sub(r"[^a-z0-9]+", "-", html.unescape(re.sub(r"<[^>]+>", "", text)).lower()).strip("-") or "section"
    slug, k = base, 2
    while slug in taken:
        slug, k = f"{base}-{k}", k + 1
    taken.add(slug)
    return slug


def _number_figures(body: str) -> tuple[str, int]:
    """Each ``<img>`` becomes a numbered figure whose caption is its ``alt`` text; the
    inline sizes go (the style sizes every figure to the page, keeping its aspect ratio)."""
    count = 0

    def figure(m: re.Match[str]) -> str:
        nonlocal count
        tag = m.group(0)
        src = re.search(r"src='([^']*)'", tag)
        alt = re.search(r"alt='([^']*)'", tag)
        if src is None:
            return tag
        count += 1
        caption = alt.group(1) if alt else src.group(1)
        return (f"<figure id='figure-{count}'><img src='{src.group(1)}' alt='{caption}'>"
                f"<figcaption><b>Figure {count}.</b> {caption} (<a href='{src.group(1)}'>{src.group(1)}</a>)"
                "</figcaption></figure>")

    return re.sub(r"<img [^>]*>", figure, body), count


def _anchors_and_contents(body: str) -> tuple[str, str]:
    """Gives every h2 and h3 an id (its own, or one made from its text) and returns the body
    and a two-level table of contents."""
    taken = set(re.findall(r"id='([^']+)'", body))
    entries: list[tuple[int, str, str]] = []
    out = []
    pos = 0
    for m in re.finditer(r"(<section id='([^']+)'>)?<h([23])( id='([^']+)')?>(.*?)</h\3>", body):
        out.append(body[pos:m.start()])
        level, text = int(m.group(3)), m.group(6)
        anchor = m.group(5) or (m.group(2) if level == 2 and m.group(2) else _slug(text, taken))
        if m.group(1):
            out.append(m.group(1))
        out.append(f"<h{level} id='{anchor}'>{text}</h{level}>" if not (level == 2 and m.group(2) == anchor)
                   else f"<h{level}>{text}</h{level}>")
        entries.append((level, anchor, re.sub(r"<[^>]+>", "", text)))
        pos = m.end()
    out.append(body[pos:])
    toc, open_sub = ["<nav><h2>Contents</h2><ul>"], False
    for level, anchor, text in entries:
        if level == 2:
            if open_sub:
                toc.append("</ul></li>")
                open_sub = False
            toc.append(f"<li><a href='#{anchor}'>{text}</a>")
            toc.append("<ul>")
            open_sub = True
        else:
            toc.append(f"<li><a href='#{anchor}'>{text}</a></li>")
    if open_sub:
        toc.append("</ul></li>")
    toc.append("</ul></nav>")
    return "".join(out), "".join(toc).replace("<ul></ul>", "")


def summary_table(findings: Findings) -> str:
    """The summary section's HTML: the three papers, the count of each verdict, and one row per
    finding linking to its section."""
    rows = []
    for f in findings.rows:
        css = f.verdict.replace(" ", "-")
        rows.append(
            f"<tr><td>{f.paper}</td><td>{html.escape(f.item)}</td><td>{html.escape(f.shows)}</td>"
            f"<td>{html.escape(f.paper_value)}</td><td>{html.escape(f.ours)}</td><td>{html.escape(f.difference)}</td>"
            f"<td class='{css}'>{f.verdict}</td><td>{html.escape(f.reason)}</td><td><a href='#{f.anchor}'>section</a></td></tr>")
    counts = {v: sum(f.verdict == v for f in findings.rows) for v in VERDICTS}
    tally = ", ".join(f"{n} {v}" for v, n in counts.items() if n)
    return (
        "<section id='summary'><h2>Summary: the papers against xjoint</h2>"
        "<p>The papers this software implements and reproduces:</p><ul>"
        + "".join(f"<li><b>{key}</b>: {text}</li>" for key, text in PAPERS.items())
        + f"</ul><p>{len(findings.rows)} items: {tally}. 'held out': the paper's value is kept out of our copy on "
        "purpose (the software is checked against it from outside). Each row links to the section that shows it, "
        "where the settings the paper leaves unstated are given.</p>"
        "<table class='summary'><tr><th>paper</th><th>item</th><th>what it shows</th><th>paper</th><th>xjoint</th>"
        f"<th>difference</th><th>verdict</th><th>why / how</th><th></th></tr>{''.join(rows)}</table></section>"
    )


def assemble(title: str, intro: str, body: str, findings: Findings, appendix: str) -> str:
    """The whole page: title, introduction, the summary, the contents, the sections, the appendix
    (none if ``appendix`` is empty)."""
    page_body = summary_table(findings) + body
    if appendix:
        page_body += "<section id='appendix'><h2>Appendix: the built-in robots</h2>" + appendix + "</section>"
    page_body, _ = _number_figures(page_body)
    page_body, toc = _anchors_and_contents(page_body)
    after_summary = page_body.index("</section>") + len("</section>")  # the summary first, then the contents
    page_body = page_body[:after_summary] + toc + page_body[after_summary:]
    return (f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
            f"<style>{STYLE}</style></head><body><h1>{html.escape(title)}</h1>{intro}{page_body}</body></html>")


__all__ = ["PAPERS", "VERDICTS", "Finding", "Findings", "summary_table", "assemble"]
