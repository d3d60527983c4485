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
    # MuJoCo: the cross-validation table holds on every preset
    mujoco = index[index.index("id='mujoco'"):]
    assert "Every difference is within its tolerance: yes" in mujoco and ">NO<" not in mujoco
    # the summary comes first, names the three papers, and each of its rows links to an existing anchor
    assert index.index("id='summary'") < index.index("id='statics'") < index.index("id='appendix'")
    for title in ("Force Control of an Underactuated Tendon-Driven", "Control analysis of an underactuated bio-inspired",
                  "Identification and Control of a 3-X Cable-Driven"):
        assert title in index
    summary = index[index.index("id='summary'"):index.index("</section>", index.index("id='summary'"))]
    rows = re.findall(r"<tr><td>seed \d{3}</td>", summary)
    assert len(rows) >= 20
    ids = set(re.findall(r"id='([^']+)'", index))
    targets = re.findall(r"href='#([^']+)'", index)
    assert targets and all(t in ids for t in targets), sorted(set(targets) - ids)
    # figures numbered 1, 2, ... in order, each with a caption
    numbers = [int(n) for n in re.findall(r"<b>Figure (\d+)\.</b>", index)]
    assert numbers == list(range(1, len(numbers) + 1)) and len(numbers) >= 30
    assert "<img" not in re.sub(r"<figure id='figure-\d+'><img", "", index)  # every picture is a numbered figure
    # the figures of the papers' items, each with its SVG where the style asks for one
    for name in ("stability-2j2c", "stability-4j3c-wall", "stability-3j3c-prototype", "stability-4j3c-cobot",
                 "stability-6j4c-sections", "stability-4j3c-wall-ends", "sim-seed001-fig17", "sim-seed001-fig25",
                 "sim-seed000-fig13", "sim-seed000-fig14", "sim-seed003-fig10", "ident-3x-fig6",
                 "discussion-contact-spike", "discussion-cobot-oscillation", "sim-seed000-fig11-phfmc-wall"):
        assert os.path.exists(report / f"{name}.png") and os.path.exists(report / f"{name}.svg"), name
    # the items that were missing have their rows, and the disagreements their discussion
    for item in ("Fig. 4", "Fig. 13", "Fig. 14", "§VI", "Figs. 17-19", "Fig. 25", "Fig. 6", "Fig. 10", "§5.6",
                 "Figs. 11-12", "Figs. 15-17"):
        assert f"<td>{item}</td>" in summary, item
    assert "id='discussion'" in index and "id='alpha-hat-discussion'" in index
    # no hard-coded number hides in the discussion: its shares and spikes are the rows' numbers
    discussion = index[index.index("id='discussion'"):index.index("</section>", index.index("id='discussion'"))]
    spike = re.search(r"Our scenarios give the opposite: ([\d.]+) N for the admittance against ([\d.]+) N", discussion)
    assert spike and f"spike {spike.group(1)} N (admittance) vs {spike.group(2)} N (PHFMC)" in summary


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
        assert driver.find_element("css selector", "#summary table.summary").is_displayed()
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
        assert frames >= 100
        driver.execute_script("const s = document.getElementById('slider'); s.value = Math.floor(arguments[0] / 2);"
                              "s.dispatchEvent(new Event('input'));", frames)
        middle = driver.execute_script("return document.getElementById('robot').dataset.ee;")
        assert middle != first, "the slider did not move the robot"
        assert driver.find_element("id", "time").text.endswith(" s")
        driver.save_screenshot(str(report / "screenshot-player.png"))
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
