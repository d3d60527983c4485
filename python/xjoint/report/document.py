"""The report as a document: the papers it reproduces, the summary of findings (one row per
paper item: the paper's value, ours, the difference, a verdict, a link to the section), figures
numbered with captions, a two-level table of contents, the page's style.

Sections write plain HTML (``<h2>``/``<h3>`` headings, ``<img>`` whose ``alt`` is the caption)
and add their :class:`Finding` rows to a :class:`Findings`; :func:`assemble` numbers the
figures, gives the headings their anchors and builds the contents and the summary.
"""

from __future__ import annotations

import html
import json
import re
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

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

#: The verdicts and their rules: :func:`decide` applies them, the report prints them (its
#: "Verdict rules"), and the tests check every row of the report against them.
VERDICTS: dict[str, str] = {
    "reproduced": "the paper prints the value (or states the fact) and ours is within the tolerance of it",
    "differs": "ours is outside the tolerance and the row names a difference between the paper's setting and ours "
               "that explains it (explained: ...)",
    "not reproduced": "ours is outside the tolerance and nothing we know explains it, or we cannot compute the item",
    "consistency check": "the row tests our own equations or inputs (an identity of the paper, a model built to "
                         "have a property, a value we chose to meet the paper's); it holds within the tolerance "
                         "(if it fails: not reproduced)",
    "not printed": "the paper prints no number for the item (it draws it, or says nothing): ours is given, nothing "
                   "is compared",
}

#: Where a tolerance comes from: one of these kinds per part (the row names the details).
TOLERANCE_KINDS: dict[str, str] = {
    "printed precision": "half the last digit the paper prints (e.g. 45.8: +-0.05)",
    "grid resolution": "the step of our grid (a boundary located on it), or the share of a map's points next to "
                       "its stability boundary (half of them could change side)",
    "model difference": "a difference between the paper's model and ours, quantified in the row",
    "stated fact": "the paper states a fact (yes or no); ours states the same or not (our threshold, if the fact "
                   "needs one, is in the row)",
    "own equations": "a consistency check: numerical precision, or our own threshold, on our own equations",
}


@dataclass(frozen=True)
class Tolerance:
    """How far ours may be from the paper's value (absolute, in the row's unit; 0 for a fact) and
    where that comes from: the parts (kind of :data:`TOLERANCE_KINDS`, value, detail) add up."""

    parts: tuple[tuple[str, float, str], ...]

    def __post_init__(self) -> None:
        for kind, value, _ in self.parts:
            if kind not in TOLERANCE_KINDS:
                raise ValueError(f"Tolerance: {kind!r} is not one of {', '.join(TOLERANCE_KINDS)}")
            if not value >= 0.0:
                raise ValueError(f"Tolerance: {value!r} is not a non-negative number")

    @property
    def value(self) -> float:
        return float(sum(v for _, v, _ in self.parts))

    @property
    def kinds(self) -> tuple[str, ...]:
        return tuple(k for k, _, _ in self.parts)

    def __add__(self, other: Tolerance) -> Tolerance:
        return Tolerance(self.parts + other.parts)

    def text(self, unit: str = "") -> str:
        """The tolerance column: "+-0.15 deg (printed precision 0.05: 45.8; grid resolution 0.1: ...)",
        or "the same fact (detail)"."""
        details = "; ".join(d for _, _, d in self.parts if d)
        if set(self.kinds) == {"stated fact"}:
            return "the same fact" + (f" ({details})" if details else "")
        parts = "; ".join(f"{k} {v:.3g}" + (f": {d}" if d else "") for k, v, d in self.parts)
        return f"+-{self.value:.3g}{' ' + unit if unit else ''} ({parts})"


def printed(decimals: int, detail: str = "") -> Tolerance:
    """The paper's printed precision: half its last digit (``decimals`` after the point; 0 for
    an integer, -1 for tens)."""
    return Tolerance((("printed precision", 0.5 * 10.0 ** (-decimals), detail or f"printed to {decimals} decimals"),))


def grid(step: float, detail: str) -> Tolerance:
    """Our grid's resolution: ``step`` in the row's unit."""
    return Tolerance((("grid resolution", float(step), detail),))


def fact(detail: str = "") -> Tolerance:
    """A stated fact: ours must state the same (``detail``: our threshold, if the fact needs one)."""
    return Tolerance((("stated fact", 0.0, detail),))


def own(value: float, detail: str) -> Tolerance:
    """A consistency check of our own equations or inputs, within ``value``."""
    return Tolerance((("own equations", float(value), detail),))


def model_difference(value: float, detail: str) -> Tolerance:
    """A quantified difference between the paper's model and ours."""
    return Tolerance((("model difference", float(value), detail),))


#: a compared value: numbers (a float, a sequence or an array of them), a fact (a bool), or None (none)
Value = float | bool | Sequence[float] | np.ndarray | None


def _numbers(v: Value) -> np.ndarray:
    return np.atleast_1d(np.asarray(v, dtype=float))


def holds(paper: Value, ours: Value, tolerance: Tolerance) -> bool:
    """Whether ours is within ``tolerance`` of the paper's value: the same truth value for a
    fact (bools), every number within ``tolerance.value`` for numbers (the same count of
    them); False when either is missing."""
    if paper is None or ours is None:
        return False
    if isinstance(paper, bool) or isinstance(ours, bool):
        return isinstance(paper, bool) and isinstance(ours, bool) and paper == ours
    p, o = _numbers(paper), _numbers(ours)
    if p.shape != o.shape or not (np.all(np.isfinite(p)) and np.all(np.isfinite(o))):
        return False
    slack = 1e-9 * max(1.0, float(np.abs(p).max()))  # the rounding of the last printed digit itself
    return bool(np.all(np.abs(o - p) <= tolerance.value + slack))


def decide(paper: Value, ours: Value, tolerance: Tolerance, explained: str | None = None) -> str:
    """The verdict of a row (:data:`VERDICTS`), from the paper's value (None: not printed), ours
    (None: not computed), the tolerance and where it comes from (its kinds), and the explanation
    of a difference, if the row has one: "own equations" makes a consistency check, a missing
    paper value "not printed", a missing value of ours "not reproduced"; otherwise within the
    tolerance is "reproduced", outside it "differs" with an explanation and "not reproduced"
    without."""
    within = holds(paper, ours, tolerance)
    if "own equations" in tolerance.kinds:
        return "consistency check" if within else "not reproduced"
    if paper is None:
        return "not printed"
    if ours is None:
        return "not reproduced"
    if within:
        return "reproduced"
    return "differs" if explained else "not reproduced"


def _difference(paper: Value, ours: Value, unit: str, digits: int) -> str:
    if paper is None or ours is None:
        return "-"
    if isinstance(paper, bool) or isinstance(ours, bool):
        return "same" if paper == ours else "opposite"
    p, o = _numbers(paper), _numbers(ours)
    if p.shape != o.shape:
        return "-"
    d = o - p
    u = f" {unit}" if unit else ""
    if d.size == 1:
        return f"{d[0]:+.{digits}f}{u}"
    if d.size > 3:
        return f"up to {np.abs(d).max():.2g}{u}"
    return "[" + ", ".join(f"{v:+.{digits}f}" for v in d) + f"]{u}"


def _show(v: Value, unit: str, digits: int) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    n = _numbers(v)
    u = f" {unit}" if unit else ""
    return (f"{n[0]:.{digits}f}" if n.size == 1 else "[" + ", ".join(f"{x:.{digits}f}" for x in n) + "]") + u


def _data(v: Value) -> str:
    """A value as the row's data attribute (JSON), for the tests to check the rule again."""
    if v is None or isinstance(v, bool):
        return json.dumps(v)
    return json.dumps([float(x) for x in _numbers(v)])


@dataclass(frozen=True)
class Finding:
    """One row of the summary: a paper's item against ours, its verdict decided by :func:`decide`."""

    paper: str
    """A key of :data:`PAPERS`."""
    item: str
    """The figure, table or section ("Fig. 8", "Table 1", "§5.1")."""
    shows: str
    paper_value: Value
    """The paper's printed value (numbers, or a fact as a bool), None if it prints none."""
    ours: Value
    tolerance: Tolerance
    anchor: str
    """The id of the section that shows it."""
    paper_text: str = ""
    """The paper's value as the row shows it (default: the numbers)."""
    ours_text: str = ""
    note: str = ""
    """How it was computed or checked (one line)."""
    explained: str | None = None
    """Why ours differs: a difference between the paper's setting and ours (None: none known)."""
    unit: str = ""
    digits: int = 2

    def __post_init__(self) -> None:
        if self.paper not in PAPERS:
            raise ValueError(f"Finding.paper: {self.paper!r} is not one of {', '.join(PAPERS)}")

    @property
    def verdict(self) -> str:
        return decide(self.paper_value, self.ours, self.tolerance, self.explained)

    @property
    def difference(self) -> str:
        return _difference(self.paper_value, self.ours, self.unit, self.digits)

    def shown(self) -> tuple[str, str]:
        """The paper's and our cells."""
        paper = self.paper_text or ("not printed" if self.paper_value is None else
                                    _show(self.paper_value, self.unit, self.digits))
        return paper, self.ours_text or _show(self.ours, self.unit, self.digits)


@dataclass
class Findings:
    """The summary's rows, in the order the sections add them."""

    rows: list[Finding] = field(default_factory=list)

    def add(self, paper: str, item: str, shows: str, paper_value: Value, ours: Value, tolerance: Tolerance, *,
            anchor: str, paper_text: str = "", ours_text: str = "", note: str = "", explained: str | None = None,
            unit: str = "", digits: int = 2) -> Finding:
        """Adds a row; its verdict follows from the values, the tolerance and the explanation."""
        row = Finding(paper, item, shows, paper_value, ours, tolerance, anchor, paper_text, ours_text, note, explained,
                      unit, digits)
        self.rows.append(row)
        return row


STYLE = (
    "body{font-family:sans-serif;max-width:1100px;margin:auto;padding:0 12px;line-height:1.4}"
    "figure{margin:12px 0}figure img{max-width:100%;height:auto;display:block}"
    "figcaption{font-size:0.9em;color:#333;margin-top:4px}"
    "pre{background:#f6f6f6;padding:8px;overflow-x:auto}table{border-collapse:collapse;margin:8px 0}"
    "td,th{border:1px solid #ccc;padding:3px 6px;vertical-align:top}table.m td{font-family:monospace}"
    "table.findings{font-size:0.88em}table.tally td{text-align:center}table.tally td:first-child{text-align:left}"
    ".reproduced{color:#106010}.differs{color:#a05000}.not-reproduced{color:#a00000}"
    ".consistency-check{color:#204080}.not-printed{color:#555}nav ul ul{font-size:0.92em}"
    "#summary ul.rules{margin:4px 0;font-size:0.92em}#summary p.sources{margin:4px 0;font-size:0.92em}"
    "div.stills{display:flex;flex-wrap:wrap;gap:8px}div.stills figure{margin:4px 0;width:340px}"
)


def _slug(text: str, taken: set[str]) -> str:
    base = re.sub(r"[^a-z0-9]+", "-", html.unescape(re.sub(r"<[^>]+>", "", text)).lower()).strip("-") or "section"
    slug, k = base, 2
    while slug in taken:
        slug, k = f"{base}-{k}", k + 1
    taken.add(slug)
    return slug


#: an ``<img>`` tag: its quoted attributes may hold a ">" (an alt text "1 -> 3")
_IMG = r"<img\s(?:[^>'\"]|'[^']*'|\"[^\"]*\")*>"
#: a picture: a hand-written ``<figure>`` around one ``<img>`` (and its ``<figcaption>``), or an ``<img>``
_PICTURE = re.compile(rf"<figure>\s*({_IMG})\s*(?:<figcaption>(.*?)</figcaption>)?\s*</figure>|({_IMG})", re.S)


def _number_figures(body: str) -> tuple[str, int]:
    """Each ``<img>`` becomes a numbered figure whose caption is its ``alt`` text (or the
    ``<figcaption>`` of a hand-written ``<figure>`` around it, which the numbered one replaces:
    figures do not nest); the inline sizes go (the style sizes every figure to the page,
    keeping its aspect ratio)."""
    count = 0

    def figure(m: re.Match[str]) -> str:
        nonlocal count
        tag = m.group(1) or m.group(3)
        src = re.search(r"src='([^']*)'", tag)
        alt = re.search(r"alt='([^']*)'", tag)
        if src is None:
            return m.group(0)
        count += 1
        alt_text = (alt.group(1) if alt else src.group(1)).replace("<", "&lt;").replace(">", "&gt;")
        caption = m.group(2) if m.group(2) else alt_text
        return (f"<figure id='figure-{count}'><img src='{src.group(1)}' alt='{alt_text}'>"
                f"<figcaption><b>Figure {count}.</b> {caption} (<a href='{src.group(1)}'>{src.group(1)}</a>)"
                "</figcaption></figure>")

    return _PICTURE.sub(figure, body), count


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


#: the short names of the papers in the summary
SHORT: dict[str, str] = {"seed 000": "Testard et al. 2026, force control",
                         "seed 001": "Testard et al. 2024, CTC and PCTC",
                         "seed 003": "Fasquelle et al. 2022, the 3-X robot"}


def _css(verdict: str) -> str:
    return verdict.replace(" ", "-")


def summary_table(findings: Findings) -> str:
    """The summary (one screen): per paper, the count of each verdict, linking to its table of
    findings; how many compared rows take their tolerance from each source; the verdict rules in
    one line each. Every count is counted from the rows."""
    head = "".join(f"<th class='{_css(v)}'>{v}</th>" for v in VERDICTS)
    rows = []
    for key in PAPERS:
        mine = [f for f in findings.rows if f.paper == key]
        if not mine:
            continue
        cells = "".join(f"<td>{sum(f.verdict == v for f in mine) or ''}</td>" for v in VERDICTS)
        rows.append(f"<tr><td><a href='#findings-{_css(key)}'>{key}</a>: {SHORT.get(key, '')}</td>{cells}"
                    f"<td>{len(mine)}</td></tr>")
    totals = "".join(f"<td>{sum(f.verdict == v for f in findings.rows)}</td>" for v in VERDICTS)
    compared = [f for f in findings.rows if f.verdict != "not printed"]
    sources = ", ".join(f"<i>{kind}</i> {sum(kind in f.tolerance.kinds for f in compared)}" for kind in TOLERANCE_KINDS)
    rules = "".join(f"<li><b class='{_css(v)}'>{v}</b>: {html.escape(rule)}</li>" for v, rule in VERDICTS.items())
    return (
        "<section id='summary'><h2>Summary: the papers against xjoint</h2>"
        f"<p>{len(findings.rows)} items of the three papers; each row's verdict is decided by code "
        "(<code>xjoint.report.document.decide</code>) from the paper's printed value, ours, and a tolerance whose "
        "source the row gives. <a href='#findings'>Every item</a>, by paper:</p>"
        f"<table class='tally'><tr><th>paper</th>{head}<th>items</th></tr>{''.join(rows)}"
        f"<tr><td>all</td>{totals}<td>{len(findings.rows)}</td></tr></table>"
        f"<p class='sources'>The tolerances of the {len(compared)} compared rows (the tolerance column of the tables), "
        f"by source (a row may add several): {sources}.</p>"
        f"<ul class='rules'>{rules}</ul></section>"
    )


def findings_tables(findings: Findings) -> str:
    """The findings section: the papers cited, the tolerance kinds, one table per paper (its
    rows carry their values as data attributes, for the tests to check each verdict's rule)."""
    parts = ["<section id='findings'><h2>The papers' items against xjoint</h2>"
             "<p>Tolerances: " + "; ".join(f"<i>{k}</i>: {html.escape(v)}" for k, v in TOLERANCE_KINDS.items())
             + ". Each row links to the section that shows it, where the settings the paper leaves unstated are "
             "given.</p>"]
    for key, citation in PAPERS.items():
        mine = [f for f in findings.rows if f.paper == key]
        if not mine:
            continue
        rows = []
        for f in mine:
            paper, ours = f.shown()
            verdict = f.verdict
            shown = verdict + (f" (explained: {html.escape(f.explained)})" if verdict == "differs" and f.explained else "")
            data = (f" data-paper='{html.escape(_data(f.paper_value), quote=True)}' "
                    f"data-ours='{html.escape(_data(f.ours), quote=True)}' data-tolerance='{f.tolerance.value!r}' "
                    f"data-kinds='{html.escape(json.dumps(list(f.tolerance.kinds)), quote=True)}' "
                    f"data-explained='{int(bool(f.explained))}' data-verdict='{verdict}'")
            rows.append(
                f"<tr class='finding'{data}><td>{html.escape(f.item)}</td><td>{html.escape(f.shows)}</td>"
                f"<td>{html.escape(paper)}</td><td>{html.escape(ours)}</td><td>{html.escape(f.difference)}</td>"
                f"<td>{'-' if verdict == 'not printed' else html.escape(f.tolerance.text(f.unit))}</td>"
                f"<td class='{_css(verdict)}'>{shown}</td>"
                f"<td>{html.escape(f.note)}</td><td><a href='#{f.anchor}'>section</a></td></tr>")
        parts.append(
            f"<h3 id='findings-{_css(key)}'>{key}: {SHORT.get(key, '')}</h3><p>{citation}.</p>"
            "<table class='findings'><tr><th>item</th><th>what it shows</th><th>paper</th><th>xjoint</th>"
            f"<th>difference</th><th>tolerance</th><th>verdict</th><th>how</th><th></th></tr>{''.join(rows)}</table>")
    parts.append("</section>")
    return "".join(parts)


def assemble(title: str, intro: str, body: str, findings: Findings, appendix: str) -> str:
    """The whole page: title, introduction, the summary (one screen), the contents, the
    findings by paper, the sections, the appendix (none if ``appendix`` is empty)."""
    page_body = summary_table(findings) + findings_tables(findings) + body
    if appendix:
        page_body += "<section id='appendix'><h2>Appendix: the built-in robots</h2>" + appendix + "</section>"
    page_body, _ = _number_figures(page_body)
    page_body, toc = _anchors_and_contents(page_body)
    after_summary = page_body.index("</section>") + len("</section>")  # the summary first, then the contents
    page_body = page_body[:after_summary] + toc + page_body[after_summary:]
    return (f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
            f"<style>{STYLE}</style></head><body><h1>{html.escape(title)}</h1>{intro}{page_body}</body></html>")


__all__ = ["PAPERS", "VERDICTS", "TOLERANCE_KINDS", "Tolerance", "Finding", "Findings", "decide", "holds", "printed",
           "grid", "fact", "own", "model_difference", "summary_table", "findings_tables", "assemble"]
