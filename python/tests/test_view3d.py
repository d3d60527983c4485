"""The 3D player of spatial runs (xjoint.view3d): what it draws is the robot's geometry (the bar
tips of a planar robot's joints, the tendons' lengths), the page is self-contained and small,
and in headless Chromium (Debian's, driven by selenium) it draws with WebGL, the slider moves
the robot and dragging turns the camera, with no script error."""

import io
import math
import os
import shutil

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import xjoint
from xjoint import view3d
from xjoint.spatial import SpatialRun
from xjoint.trajectory import Trajectory


def _world(data, k):
    """The world positions (P, 3) of the player's points at frame k, as the page computes them."""
    f = np.asarray(data["frames"][k]).reshape(data["links"], 7)
    points = np.asarray(data["points"])
    links = points[:, 0].astype(int)
    rotation = Rotation.from_quat(f[links, :4])
    return rotation.apply(points[:, 1:]) + f[links, 4:]


def _run_of(robot, q):
    """A SpatialRun along the joint values q (N, n_dof), 10 ms apart (no controller: the geometry only)."""
    n = len(q)
    zeros = np.zeros((n, 3))
    return SpatialRun(t=np.arange(n) * 0.01, q=q, q_dot=np.zeros_like(q), outputs=zeros, reference=zeros,
                      tensions=np.zeros((n, robot.n_cables)), base_torque=np.zeros(n),
                      ee=np.array([robot.end_effector(x) for x in q]), saturated=np.zeros(n, dtype=bool))


def _ten_seconds():
    """A 10 s pick-and-place of the 4J3C robot on its base under PCTC on (x, y, z): 60 degrees
    one way, back, 45 degrees the other way, back (10 001 control periods)."""
    robot = xjoint.SpatialRobot.preset("4j3c-spatial")
    ctrl = xjoint.SpatialController(robot, outputs=("x", "y", "z"))
    q0 = np.r_[0.0, robot.rest_pose()]
    start = ctrl.task_values(q0, np.zeros(robot.n_dof))[0]
    radius = math.hypot(start[0], start[2]) - 0.02

    def around(deg, lower):
        a = math.atan2(-start[2], start[0]) + math.radians(deg)
        return np.array([radius * math.cos(a), start[1] - lower, -radius * math.sin(a)])

    path = (Trajectory(start).pause(0.5).then(around(60, 0.03), 2.0, "quintic").pause(1.0).then(start, 2.0, "quintic")
            .pause(0.5).then(around(-45, 0.02), 1.5, "quintic").pause(1.0).then(start, 1.5, "quintic"))
    run = xjoint.simulate_spatial(robot, ctrl, path, q0=q0)
    assert run.t[-1] == pytest.approx(10.0) and run.tracking_error.max() < 1e-3
    return robot, run


@pytest.fixture(scope="module")
def pick_and_place():
    return _ten_seconds()


@pytest.fixture(scope="module")
def page(pick_and_place, tmp_path_factory):
    robot, run = pick_and_place
    path = tmp_path_factory.mktemp("player3d") / "pick-and-place.html"
    view3d.write_spatial_player(path, robot, run, title="4j3c-spatial: pick and place <10 s>")
    return path


def test_the_bars_of_a_planar_robot_are_its_joint_points():
    planar = xjoint.Robot.preset("4j3c-force")
    robot = xjoint.SpatialRobot.from_planar(planar)
    alphas = planar.rest_pose() + np.outer(np.linspace(0.0, 0.3, 5), [0.1, -0.2, 0.3, -0.1])
    data = view3d.player_data(robot, _run_of(robot, alphas))
    assert len(data["frames"]) == 5 and data["links"] == 5
    for k, alpha in enumerate(alphas):
        world = _world(data, k)
        for j, (a, b, c, d) in enumerate(planar.joint_points(alpha)):
            base, top = data["bars"][2 * j], data["bars"][2 * j + 1]
            got = world[[base[0], base[1], top[0], top[1]]]
            np.testing.assert_allclose(got[:, :2], [a, b, c, d], atol=2e-5)  # the 5-decimal frames
            np.testing.assert_allclose(got[:, 2], 0.0, atol=1e-6)  # planar robots live in z = 0
            assert data["diagonals"][2 * j] == [base[0], top[1]] and data["diagonals"][2 * j + 1] == [base[1], top[0]]


def test_the_tendons_around_the_axis_change_length_as_the_model_says():
    """Drawn through their guides, the tendons of the spatial neck lengthen and shorten by what
    the core's cable lengths say (docs/spatial.rst: exact for tendons straight from guide to guide)."""
    robot = xjoint.SpatialRobot.preset("neck-6j4c-spatial")
    q = np.array([np.zeros(7), [0.7, 0.2, 0.15, 0.25, -0.2, 0.1, 0.3]])
    data = view3d.player_data(robot, _run_of(robot, q))
    assert [len(c["points"]) for c in data["cables"]] == [7] * 4  # a guide on every link
    lengths = [[np.linalg.norm(np.diff(_world(data, k)[c["points"]], axis=0), axis=1).sum() for c in data["cables"]]
               for k in range(2)]
    np.testing.assert_allclose(np.subtract(*lengths[::-1]),
                               robot.cable_lengths(q[1, 1:]) - robot.cable_lengths(q[0, 1:]), atol=1e-4)
    assert [c["colour"] for c in data["cables"]] == ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e"]  # tab:... as CSS


def test_a_10_s_run_is_200_frames_in_a_small_self_contained_page(pick_and_place, page):
    robot, run = pick_and_place
    data = view3d.player_data(robot, run)
    assert len(run.t) == 10_001 and len(data["frames"]) == view3d.MAX_FRAMES == 200
    assert data["t"][0] == 0.0 and data["t"][-1] == 10.0
    np.testing.assert_allclose(data["ee"][-1], run.ee[-1], atol=1e-5)
    upto = np.asarray(data["trail_upto"])
    assert upto[0] == 1 and np.all(np.diff(upto) >= 0) and upto[-1] == len(data["trail"]) // 3 == view3d.TRAIL_SAMPLES
    assert data["up"] == [0.0, 1.0, 0.0] and data["gravity"] == [0.0, -1.0, 0.0] and data["base_axis"] == [0.0, 1.0, 0.0]
    text = page.read_text(encoding="utf-8")
    size = page.stat().st_size
    script = len(view3d.three_script().encode())
    assert 300_000 < script < 700_000 and size < script + 150_000, (script, size)  # three.js, and 200 frames in < 150 kB
    # everything inline: no file or address is loaded
    assert text.count("<script") == 3 and "<script src" not in text and "<link" not in text
    assert "<title>4j3c-spatial: pick and place &lt;10 s&gt;</title>" in text


def test_wrong_runs_are_refused_with_the_field(pick_and_place):
    robot, run = pick_and_place
    with pytest.raises(xjoint.XjointError) as e:
        view3d.player_data(robot, _run_of(xjoint.SpatialRobot.preset("neck-6j4c-spatial"), np.zeros((3, 7))))
    assert e.value.field == "run.q" and "(N, 5)" in e.value.reason
    with pytest.raises(xjoint.XjointError) as e:
        view3d.player_data(robot, run, frames=1)
    assert e.value.field == "frames"


def test_a_missing_bundle_says_how_to_build_it(monkeypatch, tmp_path):
    monkeypatch.setattr(view3d, "_PACKAGED", str(tmp_path / "none.js"))
    monkeypatch.setattr(view3d, "_CHECKOUT", str(tmp_path / "neither.js"))
    with pytest.raises(view3d.PlayerScriptMissing, match="make vendor"):
        view3d.three_script()
    bad = tmp_path / "bad.js"
    bad.write_text("var s = '</script>';")
    monkeypatch.setattr(view3d, "_PACKAGED", str(bad))
    with pytest.raises(RuntimeError, match="cannot be inlined"):
        view3d.three_script()


# ---- in the browser ----


@pytest.fixture(scope="module")
def browser():
    webdriver = pytest.importorskip("selenium.webdriver")
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    driver_path = shutil.which("chromedriver")
    if chromium is None or driver_path is None:
        pytest.fail("headless Chromium is needed (make installs Debian's chromium and chromium-driver)")
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    # no GPU here: WebGL on SwiftShader, Chromium's software renderer (which it asks to be named)
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader", "--window-size=1000,900",
                 "--allow-file-access-from-files"):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(driver_path), options=options)
    yield driver
    driver.quit()


def _picture(element):
    """The element's screenshot as an (H, W, 3) array of 0..255."""
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(element.screenshot_as_png)).convert("RGB"), dtype=float)


def _changed(a, b):
    """The share of pixels that differ between two screenshots."""
    return float(np.mean(np.abs(a - b).max(axis=2) > 40))


def test_the_player_in_a_browser(browser, page, tmp_path):
    from selenium.webdriver.common.action_chains import ActionChains

    browser.get(page.as_uri())
    assert browser.execute_script("return window.xjointPlayer3d.frames;") == 200
    canvas = browser.find_element("id", "view")
    # the canvas is three.js's WebGL canvas (getContext returns the context it has, of its kind)
    assert browser.execute_script("const c = document.getElementById('view');"
                                  "return !!(c.getContext('webgl2') || c.getContext('webgl'));")
    start = _picture(canvas)
    # it draws: a white background with the grid, the robot's dark bars, the red end effector
    assert start.std() > 10
    dark = np.mean(start.max(axis=2) < 90)
    red = np.mean((start[:, :, 0] > 170) & (start[:, :, 1] < 80) & (start[:, :, 2] < 100))
    assert dark > 1e-3 and red > 1e-5, (dark, red)
    ee0 = browser.execute_script("return window.xjointPlayer3d.ee();")
    # upright: the end effector (18 cm above the base) is drawn above the base, on the canvas
    base, tip = (browser.execute_script("return window.xjointPlayer3d.project(arguments[0]);", p) for p in ([0, 0, 0], ee0))
    assert 0 < base[1] < 600 and 0 < tip[1] < base[1] - 100, (base, tip)
    # the end effector is where the run says, on the canvas: a red ball there
    column, row = (int(round(v)) for v in tip)
    assert start[row - 2:row + 3, column - 2:column + 3, 0].min() > 150 > start[row, column, 1], start[row, column]
    # the slider moves the robot: the end effector 60 degrees around the axis at 3 s
    browser.execute_script("const s = document.getElementById('slider'); s.value = 60; s.dispatchEvent(new Event('input'));")
    assert browser.find_element("id", "time").text == "t = 3.02 s"
    ee1 = browser.execute_script("return window.xjointPlayer3d.ee();")
    assert math.degrees(math.atan2(-ee1[2], ee1[0]) - math.atan2(-ee0[2], ee0[0])) == pytest.approx(60.0, abs=1.0)
    moved = _picture(canvas)
    assert _changed(start, moved) > 2e-3
    (tmp_path / "player3d.png").write_bytes(canvas.screenshot_as_png)
    # dragging the canvas turns the camera, not the robot
    camera = browser.execute_script("return window.xjointPlayer3d.camera();")
    ActionChains(browser).move_to_element(canvas).click_and_hold().move_by_offset(150, 40).release().perform()
    turned = browser.execute_script("return window.xjointPlayer3d.camera();")
    assert np.linalg.norm(np.subtract(turned, camera)) > 0.05, (camera, turned)
    assert browser.execute_script("return window.xjointPlayer3d.ee();") == ee1
    assert _changed(moved, _picture(canvas)) > 2e-3
    browser.find_element("id", "reset").click()
    np.testing.assert_allclose(browser.execute_script("return window.xjointPlayer3d.camera();"), camera, atol=1e-9)
    # play advances it, pause stops it
    browser.find_element("id", "play").click()
    import time

    time.sleep(0.6)
    browser.find_element("id", "play").click()
    assert int(browser.execute_script("return +document.getElementById('slider').value;")) > 60
    errors = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
    assert errors == []
    keep = os.environ.get("XJOINT_SCREENSHOTS")  # a folder to keep the screenshot in (for the notes)
    if keep:
        os.makedirs(keep, exist_ok=True)
        shutil.copy(tmp_path / "player3d.png", os.path.join(keep, "screenshot-player3d.png"))
