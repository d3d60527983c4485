"""The report of `make demo` (quick grids), written once: every preset and section in it, the
summary's rows pointing at sections that exist, numbered figures; then opened in a real browser
(headless Chromium from Debian, driven by selenium): every image loads, every link resolves,
no script error; screenshots of the top (the summary) are saved beside the report; a player of a
run: its slider moves the robot, play advances it (a screenshot mid-run)."""

import os
import re
import shutil

import pytest

import xjoint
from xjoint.cli import main
from xjoint.report.document import (
    TOLERANCE_KINDS,
    VERDICTS,
    Findings,
    Tolerance,
    assemble,
    decide,
    fact,
    findings_tables,
    grid,
    own,
    printed,
    summary_table,
)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    folder = tmp_path_factory.mktemp("report")
    assert main(["report", "-o", str(folder), "--quick"]) == 0
    return folder


@pytest.mark.slow
def test_report_has_every_preset_and_a_summary(report):
    index = (report / "index.html").read_text()
    for name in xjoint.presets():
        assert f"id='{name}'" in index
        assert os.path.exists(report / f"{name}-bent.png")
    # the design-study section: 3 x 3 designs in the quick report, their rows stored as Parquet
    assert "id='studies'" in index and "9 of 9 designs computed" in index
    assert os.path.exists(report / "study-3j3c-springs.png") and os.path.isdir(report / "study-3j3c-springs")
    # every CSV of the report parses: as many names in its header as values in its rows
    import csv

    for path in report.glob("*.csv"):
        with open(path) as fh:
            rows = list(csv.reader(fh))
        assert len(rows) > 1 and all(len(r) == len(rows[0]) for r in rows), path.name
    # the runs' logs: Parquet (pyarrow is installed with the test extras), every 5th control period
    import pyarrow.parquet as pq

    logs = sorted(report.glob("sim-*.parquet"))
    assert len(logs) >= 10 and not list(report.glob("sim-*.csv"))
    fig11 = pq.read_table(report / "sim-seed000-fig11-phfmc-wall-0.parquet")
    t = fig11.column("t").to_numpy()
    assert fig11.num_rows > 100 and abs((t[1] - t[0]) - 0.005) < 1e-9
    assert {"alpha0", "x", "y", "f0", "saturated"} <= set(fig11.column_names)
    # the report travels: the quick one within 60 % of make demo's budget (11.5 MB measured; the full report's
    # finer maps add about 3 MB of NPZ and SVG), no 2D player over 200 kB, no figure over 250 kB
    from xjoint.report._output import REPORT_BUDGET_MB, report_bytes

    made = [p for p in report.rglob("*") if p.is_file() and not p.name.startswith("screenshot-")]
    weight = sum(p.stat().st_size for p in made)
    assert weight <= 0.6 * REPORT_BUDGET_MB * 1e6, report_bytes(str(report))
    assert [p.name for p in report.glob("anim-*.html") if "spatial" not in p.name and p.stat().st_size > 200_000] == []
    assert [p.name for p in made if p.suffix == ".png" and p.stat().st_size > 250_000] == []
    # SVG only where the section asks (the maps), not beside every PNG
    assert os.path.exists(report / "stability-2j2c.svg") and not os.path.exists(report / "sim-seed000-fig13.svg")
    assert not os.path.exists(report / "2j2c-bent.svg")
    # MuJoCo: the cross-validation table holds on every preset
    mujoco = index[index.index("id='mujoco'"):]
    assert "Every difference is within its tolerance: yes" in mujoco and ">NO<" not in mujoco
    # the summary comes first (one screen: the counts per paper, the rules), links to each paper's findings,
    # which name the three papers; each row links to an existing anchor
    assert index.index("id='summary'") < index.index("id='findings'") < index.index("id='statics'") \
        < index.index("id='appendix'")
    top = index[index.index("id='summary'"):index.index("</section>", index.index("id='summary'"))]
    assert len(re.sub(r"<[^>]+>", "", top)) < 2500 and "<tr class='finding'" not in top
    for key in ("seed-000", "seed-001", "seed-003"):
        assert f"href='#findings-{key}'" in top and f"id='findings-{key}'" in index
    for title in ("Force Control of an Underactuated Tendon-Driven", "Control analysis of an underactuated bio-inspired",
                  "Identification and Control of a 3-X Cable-Driven"):
        assert title in index
    summary = index[index.index("id='findings'"):index.index("</section>", index.index("id='findings'"))]
    rows = re.findall(r"<tr class='finding'[^>]*>.*?</tr>", summary, re.S)
    assert len(rows) >= 40
    # every row's verdict follows its rule (checked here again from the values the row carries), and the
    # summary's counts are the rows'
    verdicts = [_check_verdict(row) for row in rows]
    totals = re.findall(r"<td>(\d+)</td>", re.search(r"<tr><td>all</td>((?:<td>\d+</td>)+)</tr>", top).group(1))
    assert [int(n) for n in totals] == [sum(v == verdict for v in verdicts) for verdict in VERDICTS] + [len(rows)]
    _check_tally(top, summary)
    # the items of the issue: the seeds' shares, 'not printed' for the prototype's, the experiments' errors
    assert re.search(r"<td>Figs\. 9 and 14</td><td>[^<]*CTC[^<]*</td><td>41\.8 %</td>", summary)
    assert re.search(r"<td>Figs\. 10 and 15</td><td>[^<]*PCTC[^<]*</td><td>6\.7 %</td>", summary)
    assert re.search(r"<td>Figs\. 18 and 19</td><td>[^<]*</td><td>not printed", summary)
    assert "0.4 / 2.0 mm (experiment)" in summary and "0.5 / 1.9 mm (experiment)" in summary
    assert "0.18, 0.55" in summary and "held out" not in index
    # seed 001 Fig. 8: the explanation's numbers are the run's
    fig8 = re.search(r"<td>Fig\. 8</td><td>2J2C, q = x: where the CTC.*?</tr>", summary, re.S).group(0)
    sat = re.search(r"our run saturates at ([\d.]+) deg, ([\d.]+) deg before the continuous-time boundary \(([\d.]+) deg\)",
                    fig8)
    assert sat and abs(float(sat.group(3)) - float(sat.group(1)) - float(sat.group(2))) < 0.11
    assert f"[{sat.group(1)}, " in fig8
    ids = set(re.findall(r"id='([^']+)'", index))
    targets = re.findall(r"href='#([^']+)'", index)
    assert targets and all(t in ids for t in targets), sorted(set(targets) - ids)
    # figures numbered 1, 2, ... in order, each with a caption, none inside another
    numbers = [int(n) for n in re.findall(r"<b>Figure (\d+)\.</b>", index)]
    assert numbers == list(range(1, len(numbers) + 1)) and len(numbers) >= 30
    assert "<img" not in re.sub(r"<figure id='figure-\d+'><img", "", index)  # every picture is a numbered figure
    assert "<figure><figure" not in index and index.count("<figure") == index.count("</figure>")
    prototype = re.search(r"<img src='stability-3j3c-prototype.png' alt='([^']*)'>", index).group(1)
    assert "1 -&gt; 3" in prototype and "stars" in prototype  # the whole caption, its arrow escaped
    # the figures of the papers' items, each with its SVG where the section asks for one
    for name in ("stability-2j2c", "stability-4j3c-wall", "stability-3j3c-prototype", "stability-4j3c-cobot",
                 "stability-6j4c-sections", "stability-4j3c-wall-ends", "sim-seed001-fig17", "sim-seed001-fig25",
                 "sim-seed000-fig13", "sim-seed000-fig14", "sim-seed003-fig10", "ident-3x-fig6",
                 "discussion-contact-spike", "discussion-cobot-oscillation", "sim-seed000-fig11-phfmc-wall"):
        assert os.path.exists(report / f"{name}.png"), name
        assert os.path.exists(report / f"{name}.svg") == name.startswith("stability-"), name
    # the items that were missing have their rows, and the disagreements their discussion
    for item in ("Fig. 4", "Fig. 13", "Fig. 14", "§VI", "Figs. 17-19", "Fig. 25", "Fig. 6", "Fig. 10", "§5.6",
                 "Figs. 11-12", "Figs. 15-17", "§5.2", "§5.3", "§5.4"):
        assert f"<td>{item}</td>" in summary, item
    assert "id='discussion'" in index and "id='alpha-hat-discussion'" in index
    # no hard-coded number hides in the discussion: its shares and spikes are the rows' numbers
    discussion = index[index.index("id='discussion'"):index.index("</section>", index.index("id='discussion'"))]
    spike = re.search(r"Our scenarios give the opposite: ([\d.]+) N for the admittance against ([\d.]+) N", discussion)
    assert spike and f"spike {spike.group(1)} N (admittance) vs {spike.group(2)} N (PHFMC)" in summary


def _check_tally(top: str, findings: str) -> None:
    """The summary's counts are its rows': per paper, each verdict's count (an empty cell: none) is
    the number of that paper's rows with that verdict; the count of compared rows per tolerance
    source is that of the rows whose kinds name it."""
    import html
    import json

    keys = re.findall(r"<h3 id='findings-([a-z0-9-]+)'>", findings)
    assert keys and keys == re.findall(r"<tr><td><a href='#findings-([a-z0-9-]+)'>", top)
    for key in keys:
        start = findings.index(f"id='findings-{key}'")
        end = findings.find("<h3", start + 1)
        part = findings[start:end if end > 0 else len(findings)]
        mine = [_check_verdict(r) for r in re.findall(r"<tr class='finding'[^>]*>.*?</tr>", part, re.S)]
        cells = re.search(rf"<tr><td><a href='#findings-{key}'>.*?</td>((?:<td>\d*</td>)+)</tr>", top).group(1)
        counts = [int(n or 0) for n in re.findall(r"<td>(\d*)</td>", cells)]
        assert counts == [sum(v == verdict for v in mine) for verdict in VERDICTS] + [len(mine)], key
    rows = re.findall(r"<tr class='finding'[^>]*>", findings)
    kinds = [json.loads(html.unescape(re.search(r"data-kinds='([^']*)'", r).group(1))) for r in rows
             if "data-verdict='not printed'" not in r]
    sources = re.search(r"The tolerances of the (\d+) compared rows.*?by source \(a row may add several\): (.*?)\.</p>",
                        top, re.S)
    assert sources and int(sources.group(1)) == len(kinds)
    shown = dict((k, int(n)) for k, n in re.findall(r"<i>([a-z ]+)</i> (\d+)", sources.group(2)))
    assert shown == {kind: sum(kind in k for k in kinds) for kind in TOLERANCE_KINDS}


def _check_verdict(row: str) -> str:
    """A row of the findings: its verdict against the rules of document.VERDICTS, applied here to the
    values the row carries (data attributes), independently of document.decide; returns the verdict."""
    import html
    import json

    import numpy as np

    attrs = {k: html.unescape(v) for k, v in re.findall(r"data-([a-z]+)='([^']*)'", row)}
    paper, ours = json.loads(attrs["paper"]), json.loads(attrs["ours"])
    tolerance, kinds = float(attrs["tolerance"]), json.loads(attrs["kinds"])
    explained, verdict = attrs["explained"] == "1", attrs["verdict"]
    assert kinds and all(k in TOLERANCE_KINDS for k in kinds), row
    if paper is None or ours is None:
        within = False
    elif isinstance(paper, bool) or isinstance(ours, bool):
        within = paper is ours
    else:
        p, o = np.array(paper), np.array(ours)
        within = p.shape == o.shape and bool(np.all(np.abs(o - p) <= tolerance * (1 + 1e-9) + 1e-9 * max(1.0, np.abs(p).max())))
    if "own equations" in kinds:
        expected = "consistency check" if within else "not reproduced"
    elif paper is None:
        expected = "not printed"
    elif ours is None:
        expected = "not reproduced"
    else:
        expected = "reproduced" if within else ("differs" if explained else "not reproduced")
    assert verdict == expected, (row, expected)
    shown = re.search(r"<td class='[a-z-]+'>([^<]*)</td>", row).group(1)
    assert shown.startswith(verdict) and (verdict != "differs" or "(explained: " in shown), row
    tolerance_cell = re.findall(r"<td>([^<]*)</td>", row)[5]
    assert verdict == "not printed" or tolerance_cell.startswith(("+-", "the same fact")), row
    return verdict


def test_verdicts_follow_their_rules():
    """decide: within the tolerance is reproduced, outside it differs with an explanation and not
    reproduced without; the paper's value missing: not printed; our own equations: a consistency
    check, or not reproduced when it fails; ours missing: not reproduced."""
    tol = printed(1) + grid(0.1, "step")
    assert abs(tol.value - 0.15) < 1e-12 and tol.kinds == ("printed precision", "grid resolution")
    assert decide((45.8, 73.4), (45.9, 73.3), tol) == "reproduced"
    assert decide((45.8, 73.4), (46.0, 73.2), tol) == "not reproduced"
    assert decide((45.8, 73.4), (46.0, 73.2), tol, explained="the inertia is assumed") == "differs"
    assert decide(-0.30, -0.32, printed(2)) == "not reproduced"  # one rule for both cells of seed 003 Table 3
    assert decide(None, 41.8, printed(1)) == "not printed"
    assert decide(16.0, None, printed(0), explained="x") == "not reproduced"
    assert decide(True, True, fact()) == "reproduced" and decide(True, False, fact()) == "not reproduced"
    assert decide([1.0, 0.0], [1.0, 1e-9], own(1e-6, "numerical")) == "consistency check"
    assert decide([1.0, 0.0], [1.0, 1e-3], own(1e-6, "numerical")) == "not reproduced"
    assert decide(True, True, own(0.0, "by construction")) == "consistency check"
    assert decide((1.0, 2.0), (1.0,), printed(1)) == "not reproduced"  # not the same quantity
    with pytest.raises(ValueError):
        Tolerance((("a hunch", 1.0, ""),))
    findings = Findings()
    findings.add("seed 001", "Fig. 1", "a", 41.8, 41.0, printed(1), anchor="x", explained="grid")
    findings.add("seed 003", "Fig. 2", "b", None, 3.0, printed(1), anchor="x")
    assert [f.verdict for f in findings.rows] == ["differs", "not printed"]
    top = summary_table(findings)
    assert "href='#findings-seed-001'" in top and "<tr><td>all</td><td>0</td><td>1</td><td>0</td><td>0</td><td>1</td>" in top
    assert "The tolerances of the 1 compared rows" in top and "<i>printed precision</i> 1, <i>grid resolution</i> 0" in top
    table = findings_tables(findings)
    _check_tally(top, table)
    assert "differs (explained: grid)" in table and "+-0.05 (printed precision" in table
    assert [_check_verdict(r) for r in re.findall(r"<tr class='finding'[^>]*>.*?</tr>", table, re.S)] == \
        ["differs", "not printed"]


def test_figures_are_numbered_whole_and_not_nested():
    """An alt text with '->' keeps its whole caption; a hand-written <figure> around an <img> gives
    one numbered figure with its own caption, not a figure in a figure."""
    body = ("<p>a</p><img src='a.png' alt='the way 1 -> 3 (green)'><p>b</p>"
            "<figure><img src='b.png' alt='b'><figcaption>the caption of b</figcaption></figure>"
            "<figure><img src='c.png' alt='c, no caption'></figure>")
    page = assemble("t", "", body, Findings(), "")
    assert page.count("<figure") == page.count("</figure>") == 3 and "<figure><figure" not in page
    assert "<b>Figure 1.</b> the way 1 -&gt; 3 (green) (" in page and "</figure> 3 (green)" not in page
    assert "<b>Figure 2.</b> the caption of b (" in page and "<b>Figure 3.</b> c, no caption (" in page


def test_logs_are_parquet_at_a_fifth_of_the_rate(tmp_path):
    """write_log: the run's columns, every 5th control period, float32 but for t; without pyarrow a
    gzip-compressed CSV with the same rows."""
    import gzip

    import numpy as np
    import pyarrow.parquet as pq

    from xjoint.report import _output

    robot = xjoint.Robot.preset("2j2c")
    ctrl = xjoint.Pctc(robot, outputs="x", omega=10.0)
    ref = xjoint.trajectory.quintic([robot.end_effector([0.0, 0.0])[0]], [robot.end_effector(np.radians([20, 20]))[0]],
                                    1.0)
    result = xjoint.simulate(robot, ctrl, ref, duration=0.5)
    name = _output.write_log(str(tmp_path), "run", result)
    table = pq.read_table(tmp_path / name)
    names, full = result.columns()
    assert name == "run.parquet" and table.column_names == names and table.num_rows == len(full[::5])
    assert np.allclose(table.column("alpha0").to_numpy(), full[::5, names.index("alpha0")], rtol=1e-6, atol=1e-7)
    assert str(table.schema.field("t").type) == "double" and str(table.schema.field("x").type) == "float"
    original = _output.has_pyarrow
    _output.has_pyarrow = lambda: False
    try:
        name = _output.write_log(str(tmp_path), "run", result)
    finally:
        _output.has_pyarrow = original
    with gzip.open(tmp_path / name, "rt") as f:
        lines = f.read().splitlines()
    assert name == "run.csv.gz" and lines[0].split(",") == names and len(lines) == 1 + len(full[::5])


@pytest.mark.slow
def test_the_report_in_a_browser(report):
    webdriver = pytest.importorskip("selenium.webdriver")
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    driver_path = shutil.which("chromedriver")
    if chromium is None or driver_path is None:
        pytest.fail("headless Chromium is needed (make installs Debian's chromium and chromium-driver)")
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1280,1600", "--allow-file-access-from-files"):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(driver_path), options=options)
    try:
        driver.get((report / "index.html").as_uri())
        broken = driver.execute_script(
            "return Array.from(document.images).filter(i => !i.complete || i.naturalWidth === 0).map(i => i.src);")
        assert broken == []
        count = driver.execute_script("return document.images.length;")
        assert count >= 30
        # no picture stretched: each shown at its own aspect ratio
        stretched = driver.execute_script(
            "return Array.from(document.images).filter(i => Math.abs(i.width / i.height - i.naturalWidth / i.naturalHeight)"
            " > 0.02 * i.naturalWidth / i.naturalHeight).map(i => i.src);")
        assert stretched == []
        hrefs = driver.execute_script("return Array.from(document.links).map(a => a.getAttribute('href'));")
        for href in hrefs:
            if href.startswith("#"):
                assert driver.execute_script("return document.getElementById(arguments[0]) !== null;", href[1:]), href
            elif not re.match(r"[a-z]+:", href):
                assert os.path.exists(report / href), href
        errors = [e for e in driver.get_log("browser") if e["level"] == "SEVERE"]
        assert errors == []
        assert driver.find_element("css selector", "#summary table.tally").is_displayed()
        # the summary is one screen: it ends within the first 1000 px of the page
        bottom = driver.execute_script("return document.getElementById('summary').getBoundingClientRect().bottom;")
        assert bottom <= 1000, bottom
        driver.save_screenshot(str(report / "screenshot-summary.png"))
        driver.execute_script("document.getElementById('studies').scrollIntoView();")
        driver.save_screenshot(str(report / "screenshot-studies.png"))
        driver.execute_script("document.getElementById('discussion').scrollIntoView();")
        driver.save_screenshot(str(report / "screenshot-discussion.png"))
        # a player: it draws, the slider moves the robot, play advances it, no script error
        players = sorted(p.name for p in report.glob("anim-*.html"))
        assert "anim-seed000-fig11-phfmc-wall-0.html" in players and len(players) >= 10
        driver.get((report / "anim-seed000-fig11-phfmc-wall-0.html").as_uri())
        first = driver.execute_script("return document.getElementById('robot').dataset.ee;")
        frames = driver.execute_script("return window.xjointPlayer.frames;")
        assert frames >= 60  # the report's players keep fewer frames than xjoint view's
        driver.execute_script("const s = document.getElementById('slider'); s.value = Math.floor(arguments[0] / 2);"
                              "s.dispatchEvent(new Event('input'));", frames)
        middle = driver.execute_script("return document.getElementById('robot').dataset.ee;")
        assert middle != first, "the slider did not move the robot"
        assert driver.find_element("id", "time").text.endswith(" s")
        driver.save_screenshot(str(report / "screenshot-player.png"))
        # the springs the page draws are xjoint's zigzags between the bar tips it carries
        import json

        import numpy as np

        from xjoint.plots.robot import _zigzag

        page = (report / "anim-seed000-fig11-phfmc-wall-0.html").read_text()
        data = json.loads(re.search(r"id='xjoint-data'>(.*?)</script>", page, re.S).group(1).replace("<\\/", "</"))
        k = frames // 3
        drawn = driver.execute_script("return window.xjointPlayer.springs(arguments[0]);", k)
        bars = [np.asarray(j) for j in data["frames"][k]["bars"]]
        expected = [_zigzag(j[a], j[b]) for j in bars for a, b in ((0, 2), (1, 3))]
        assert len(drawn) == len(expected) == 2 * len(bars)
        assert all(np.allclose(d, e, atol=1e-12) for d, e in zip(drawn, expected))
        driver.find_element("id", "play").click()
        import time

        time.sleep(0.5)
        assert int(driver.execute_script("return +document.getElementById('slider').value;")) > frames // 2
        driver.find_element("id", "play").click()
        errors = [e for e in driver.get_log("browser") if e["level"] == "SEVERE"]
        assert errors == []
    finally:
        driver.quit()
    assert (report / "screenshot-summary.png").stat().st_size > 10_000
    assert (report / "screenshot-player.png").stat().st_size > 10_000
    keep = os.environ.get("XJOINT_SCREENSHOTS")  # a folder to keep the screenshots in (for the notes)
    if keep:
        os.makedirs(keep, exist_ok=True)
        for name in ("screenshot-summary.png", "screenshot-studies.png", "screenshot-discussion.png",
                     "screenshot-player.png"):
            shutil.copy(report / name, os.path.join(keep, name))


def test_view_writes_a_player_of_a_csv_and_of_a_scenario(tmp_path, capsys):
    """xjoint view: the player of a CSV of xjoint simulate (with its robot), and of every run of a
    scenario; a CSV without --robot, or not a run, is a one-line error."""
    import json

    examples = os.path.join(os.path.dirname(__file__), "..", "..", "examples")
    scenario = os.path.join(examples, "seed001-fig26-obstacle-3j3c.toml")
    assert main(["simulate", scenario, "-o", str(tmp_path)]) == 0
    csv_path = tmp_path / "seed001-fig26-obstacle-3j3c-0.csv"
    out = tmp_path / "run.html"
    assert main(["view", str(csv_path), "--robot", "3j3c-prototype", "-o", str(out)]) == 0
    page = out.read_text()
    assert "<script src" not in page and "http" not in page.split("<script")[1]  # self-contained
    data = json.loads(re.search(r"id='xjoint-data'>(.*?)</script>", page, re.S).group(1).replace("<\\/", "</"))
    assert len(data["frames"]) > 50 and len(data["frames"][0]["bars"]) == 3 and len(data["colours"]) == 3
    assert [s["title"] for s in data["series"]][:2] == ["x of the end effector [m]", "y of the end effector [m]"]
    assert main(["view", scenario, "-o", str(tmp_path / "players")]) == 0
    assert (tmp_path / "players" / "anim-seed001-fig26-obstacle-3j3c-0.html").exists()
    capsys.readouterr()
    assert main(["view", str(csv_path)]) == 2
    assert "needs --robot" in capsys.readouterr().err
    bad = tmp_path / "bad.csv"
    bad.write_text("a,b\n1,2\n")
    assert main(["view", str(bad), "--robot", "3j3c-prototype"]) == 2
    assert "not a run of xjoint simulate" in capsys.readouterr().err


def test_figures_of_the_papers_read_at_printed_size():
    """The figures this report draws for seed 001 Figs. 6-7, 12-13 and seed 000 Figs. 5, 7: every
    text at least 9 pt as the page shows them (at their dpi, shrunk to the page's width), and
    their legends beside the panels, not over them."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from xjoint.report._output import printed_font_sizes
    from xjoint.report.figures import friction_map_figure, sweep_2j2c_figure, wall_paths_figure

    a = np.arange(0.5, 90.0, 0.5)
    sweep = {"alpha_deg": a, "CTC": np.where((a > 46) & (a < 73), 50.0, -3.0), "PCTC": np.where(a > 72, 1.0, -2.0),
             "B_q": np.cos(np.radians(2 * a)), "K_q": np.sin(np.radians(a)) - 0.5, "B_q_prime": 1.0 / (a - 74.25)}
    f_v = np.logspace(-4, 1, 7)
    friction = {"alpha_deg": a, "f_v": f_v, "max_real": np.where(a[None, :] > 70 + 0 * f_v[:, None], 1.0, -1.0)}
    ys = np.linspace(0.1, 0.35, 26)
    curves = {"PHFMC (Fig. 5)": -np.ones(26), "admittance, M_d = 0.1 (Fig. 7)": np.where(ys < 0.2, 30.0, -1.0),
              "admittance, M_d = 1 (Fig. 7)": -2 * np.ones(26), "admittance, M_d = 10 (Fig. 7)": np.where(ys > 0.3, 2.0, -1.0)}
    for fig, dpi in ((sweep_2j2c_figure(sweep, {"CTC": (45.8, 73.4), "PCTC": (71.6, 77.1)}), 120),
                     (friction_map_figure(friction, (71.6, 77.1)), 120), (wall_paths_figure(ys, curves, -0.22), 110)):
        sizes = printed_font_sizes(fig, dpi)
        assert sizes and min(sizes) >= 9.0, (fig.axes[0].get_title(), min(sizes))
        renderer = fig.canvas.get_renderer()
        assert fig.legends and all(ax.get_legend() is None for ax in fig.axes)
        for legend in fig.legends:
            box = legend.get_window_extent(renderer)
            assert not any(box.overlaps(ax.get_window_extent(renderer)) for ax in fig.axes if ax.get_visible())
            assert not any(box.overlaps(t.get_window_extent(renderer)) for t in fig.texts)
        plt.close(fig)


def test_maps_and_robot_drawings_read_at_printed_size_with_keys_off_the_drawings():
    """The stability maps (seed 001 Figs. 9-19, seed 000 Fig. 8) at the report's dpi: every text at
    least 9 pt as the page shows them; the robot drawings' and the configuration figures' keys do not
    cover a panel."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from xjoint import plots
    from xjoint.report._output import printed_font_sizes

    robot = xjoint.Robot.preset("3j3c-degenerate")
    axis = np.radians(np.linspace(-60.0, 60.0, 5))
    maps = {law: xjoint.stability_map(robot, cls(robot, outputs="xy", omega=10.0), axes=[axis, axis])
            for law, cls in (("CTC", xjoint.TaskCtc), ("PCTC", xjoint.Pctc))}
    for fig, dpi in ((plots.map_figure(robot, maps, stars=[("rest", 0.0, 0.0, "black")]), 110),
                     (plots.map_figure(robot, {"PCTC": maps["PCTC"]}), 110)):
        sizes = printed_font_sizes(fig, dpi)
        assert sizes and min(sizes) >= 9.0, min(sizes)
        plt.close(fig)

    def renderer_of(f):
        f.canvas.draw()
        return f.canvas.get_renderer()

    drawing = plots.robot_figure(xjoint.Robot.preset("3j3c-prototype"), [0.3, 0.2, -0.5])
    renderer = renderer_of(drawing)
    ax = drawing.axes[0]
    legend = ax.get_legend()
    assert legend is not None and not legend.get_window_extent(renderer).overlaps(ax.get_window_extent(renderer))
    plt.close(drawing)
    proto = xjoint.Robot.preset("3j3c-prototype")
    conf = plots.configurations_figure(proto, {"1": [0.3, 0.2, -0.5], "2": [-0.2, 0.1, 0.4]}, paths=[("1", "2")],
                                       title="two configurations", extra={"2:where it ends": [-0.1, 0.1, 0.3]})
    renderer = renderer_of(conf)
    assert len(conf.legends) == 1 and all(a.get_legend() is None for a in conf.axes)
    box = conf.legends[0].get_window_extent(renderer)
    assert not any(box.overlaps(a.get_window_extent(renderer)) for a in conf.axes)
    labels = [t.get_text() for t in conf.legends[0].get_texts()]
    assert "where it ends" in labels and len(labels) == len(set(labels))
    plt.close(conf)


def test_a_player_opens_at_the_moment_that_matters(tmp_path):
    """view.key_moment: the first contact of a wall run, the first saturation of a diverging run; the
    player starts there and its still is written."""
    import json

    import numpy as np

    from xjoint import view
    from xjoint.scenario import load

    examples = os.path.join(os.path.dirname(__file__), "..", "..", "examples")
    run = load(os.path.join(examples, "seed001-fig8-2j2c.toml")).run()[0]  # the CTC: it diverges
    k, what = view.key_moment(run.result)
    assert "saturation" in what and run.result.saturated[k] and not run.result.saturated[:k].any()
    path = view.write_player(str(tmp_path / "p.html"), run.robot, run.result, title="fig 8", outputs="x")
    data = json.loads(re.search(r"id='xjoint-data'>(.*?)</script>", open(path).read(), re.S).group(1)
                      .replace("<\\/", "</"))
    assert data["start"] > 0 and data["t"][data["start"]] == run.result.t[k]  # that moment is a frame
    # the frames are downsampled at a stated rate; the springs are not carried, the page draws them from the bars
    page = open(path).read()
    stated = re.search(r"(\d+) frames of the robot, one every ([\d.]+) s of the run \(([\d.]+) frames per second", page)
    assert stated and int(stated.group(1)) == len(data["frames"]) <= view.MAX_FRAMES + 1
    assert abs(float(stated.group(2)) - (run.result.t[-1] - run.result.t[0]) / (len(data["frames"]) - 1)) < 0.01
    assert "springs" not in data["frames"][0] and len(data["plot_t"]) == len(data["series"][0]["lines"][0]["y"])
    from xjoint.plots.robot import _zigzag

    assert np.allclose(data["spring"], _zigzag(np.zeros(2), np.array([1.0, 0.0])))
    still, t, what_still = view.write_still(str(tmp_path / "p.png"), run.robot, run.result, title="fig 8")
    assert os.path.getsize(still) > 5_000 and t == pytest.approx(run.result.t[k]) and what_still == what
    track = view.Track.of(run.result)
    touching = np.zeros_like(track.f_ext)
    touching[30:, 0] = 2.0
    k2, what2 = view.key_moment(view.Track(track.t, track.alpha, track.ee, track.q_d, "", track.tensions, touching))
    assert (k2, what2) == (30, "the first contact")


def test_figures_are_palette_pngs_that_look_like_their_render(tmp_path):
    """save_figure: a PNG of at most 256 colours, smaller than matplotlib's full-colour render, and
    within MIN_PSNR_DB of it (the error measured here from both decoded images); an SVG beside it
    only where asked."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from PIL import Image

    from xjoint.report import _output

    def figure():
        fig, (a, b) = plt.subplots(1, 2, figsize=(8, 3))
        t = np.linspace(0, 10, 500)
        for k in range(5):
            a.plot(t, np.sin(t + k), label=f"curve {k}")
        a.legend()
        b.pcolormesh(np.add.outer(np.linspace(-1, 1, 60), np.linspace(-1, 1, 80)), cmap="viridis")
        return fig

    render = io.BytesIO()
    fig = figure()
    fig.savefig(render, format="png", dpi=110)
    plt.close(fig)
    path = _output.save_figure(figure(), str(tmp_path / "f.png"), dpi=110)
    written = Image.open(path)
    assert written.mode == "P" and len(written.getcolors(maxcolors=256) or []) <= 256
    assert os.path.getsize(path) < 0.6 * render.tell()
    before = np.asarray(Image.open(render).convert("RGB"), dtype=float)
    after = np.asarray(written.convert("RGB"), dtype=float)
    assert before.shape == after.shape
    psnr = 10 * np.log10(255.0**2 / np.mean((before - after) ** 2))
    assert psnr >= _output.MIN_PSNR_DB, psnr
    assert not os.path.exists(tmp_path / "f.svg")
    _output.save_figure(figure(), str(tmp_path / "g.png"), dpi=110, svg=True)
    assert os.path.getsize(tmp_path / "g.svg") > 1000


def test_maps_are_saved_in_float32_with_the_same_arrays(tmp_path):
    """save_map: the arrays and names of StabilityMap.save, the float ones in float32 (equal to 7
    digits), the stable / unstable split and the status unchanged."""
    import numpy as np

    from xjoint.report._output import save_map

    robot = xjoint.Robot.preset("3j3c-degenerate")
    axis = np.radians(np.linspace(-60.0, 60.0, 7))
    smap = xjoint.stability_map(robot, xjoint.Pctc(robot, outputs="xy", omega=10.0), axes=[axis, axis])
    smap.save(str(tmp_path / "full.npz"))
    save_map(smap, str(tmp_path / "small.npz"))
    with np.load(tmp_path / "full.npz") as full, np.load(tmp_path / "small.npz") as small:
        assert sorted(full.files) == sorted(small.files) and "alpha" in small.files and "status" in small.files
        for key in full.files:
            a, b = full[key], small[key]
            assert a.shape == b.shape, key
            if a.dtype == np.float64:
                assert b.dtype == np.float32, key
                assert np.array_equal(np.isnan(a), np.isnan(b)), key
                assert np.allclose(b[~np.isnan(a)], a[~np.isnan(a)], rtol=1e-6, atol=1e-30), key
            else:
                assert b.dtype == a.dtype and np.array_equal(a, b), key
        assert np.array_equal(full["max_real"] < -1e-9, small["max_real"] < -1e-9)
    assert os.path.getsize(tmp_path / "small.npz") < os.path.getsize(tmp_path / "full.npz")


def test_the_report_budget_is_checked(tmp_path):
    """check_budget: the weight by extension; over the budget a SystemExit that says so."""
    from xjoint.report._output import check_budget, report_bytes

    (tmp_path / "a.png").write_bytes(b"x" * 600_000)
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "b.parquet").write_bytes(b"x" * 500_000)
    assert report_bytes(str(tmp_path)) == {"png": 600_000, "parquet": 500_000}
    assert "1.1 MB (budget 2 MB" in check_budget(str(tmp_path), 2)
    with pytest.raises(SystemExit, match=r"1\.1 MB \(budget 1 MB.*png 0\.6.*over its budget"):
        check_budget(str(tmp_path), 1)
