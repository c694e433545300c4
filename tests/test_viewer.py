"""The viewer in a real browser: Debian's chromium driven by selenium (the
test set-up installs both; no browser is downloaded)."""
from __future__ import annotations

import io
import json
import shutil
import time
from pathlib import Path

import numpy as np
import pytest

import hexcpg
from hexcpg.app.viewer import euler_to_quat
from hexcpg.core.trajectory import Trajectory

CHROMIUM, DRIVER = shutil.which("chromium"), shutil.which("chromedriver")
pytestmark = pytest.mark.skipif(not (CHROMIUM and DRIVER), reason="chromium and chromium-driver are not installed "
                                "(bash scripts/setup.sh --test installs them)")
SHOTS = Path(__file__).resolve().parents[1] / "runs" / "test-output"


@pytest.fixture(scope="module")
def browser():
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for a in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--window-size=1300,1000",
              "--use-angle=swiftshader", "--enable-unsafe-swiftshader"):
        opts.add_argument(a)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    d = webdriver.Chrome(service=Service(DRIVER), options=opts)
    yield d
    d.quit()


def open_page(browser, path: Path, timeout: float = 30.0) -> None:
    browser.get(path.resolve().as_uri())
    deadline = time.time() + timeout
    while time.time() < deadline:
        if browser.execute_script("return !!(window.hexcpgViewer && window.hexcpgViewer.ready)"):
            return
        time.sleep(0.05)
    raise AssertionError(f"{path} never became ready: {browser.get_log('browser')}")


def canvas_pixels(browser) -> np.ndarray:
    import matplotlib.image as mpimg
    el = browser.find_element("css selector", "#view3d canvas")
    return mpimg.imread(io.BytesIO(el.screenshot_as_png), format="png")[..., :3]


def save_shot(browser, name: str) -> None:
    SHOTS.mkdir(parents=True, exist_ok=True)
    browser.save_screenshot(str(SHOTS / name))


@pytest.fixture(scope="module")
def walk_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("walk")
    hexcpg.walk(d, gait="tripod", duration=6, video=False)
    return d


def test_the_page_loads_clean_draws_and_replays_the_recorded_pose(browser, walk_dir):
    page = walk_dir / "viewer.html"
    assert page.exists() and page.stat().st_size < 5e6
    open_page(browser, page)
    errors = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
    assert errors == [], errors
    assert browser.execute_script("return window.hexcpgViewer.has3d")  # WebGL (SwiftShader) works here
    v = "window.hexcpgViewer"
    browser.execute_script(f"{v}.seek(1.0)")
    first = canvas_pixels(browser)
    assert first.std() > 0.02  # not blank
    cursor_1 = browser.execute_script(f"return {v}.footfallCursor()")
    traj = Trajectory.from_csv(walk_dir / "trajectory.csv")
    for t in (0.0, 2.5, 4.86):
        shown = browser.execute_script(f"return {v}.seek({t})")
        pose = np.array(browser.execute_script(f"return {v}.bodyPose()"))
        i = int(np.argmin(np.abs(traj.t - shown)))
        assert abs(traj.t[i] - shown) < 1e-4 and abs(shown - t) <= 0.02
        np.testing.assert_allclose(pose[:3], traj.pos[i], atol=1e-5)  # float32 in the page
        q = euler_to_quat(traj.euler[i:i + 1])[0]
        assert min(np.abs(pose[3:] - q).max(), np.abs(pose[3:] + q).max()) < 1e-5
    later = canvas_pixels(browser)
    assert np.abs(later - first).mean() > 1e-3  # the picture changed with time
    assert browser.execute_script(f"return {v}.footfallCursor()") > cursor_1  # the cursor moved with it
    # clicking in a time panel moves the replay there
    panel = browser.find_element("css selector", "img.panel-picture[data-kind=footfall]")  # the picture shown
    from selenium.webdriver.common.action_chains import ActionChains
    ActionChains(browser).move_to_element_with_offset(panel, 0, 0).click().perform()  # the panel's middle
    assert abs(browser.execute_script(f"return {v}.time()") - 0.5 * traj.t[-1]) < 0.5
    # playing advances the clock
    browser.execute_script(f"{v}.seek(0); {v}.setSpeed(4); {v}.play()")
    time.sleep(0.6)
    assert browser.execute_script(f"return {v}.time()") > 0.5
    browser.execute_script(f"{v}.pause()")
    save_shot(browser, "viewer-tripod.png")


@pytest.mark.parametrize("terrain", [{"terrain": "ramp", "slope": 10.0}, {"terrain": "steps", "step_height": 0.02}])
def test_an_obstacle_appears_in_the_page(browser, tmp_path, terrain):
    hexcpg.walk(tmp_path, gait="tripod", duration=4, video=False, terrain_start=0.3, **terrain)
    open_page(browser, tmp_path / "viewer.html")
    assert browser.execute_script("return window.hexcpgViewer.obstacles") >= 1
    save_shot(browser, f"viewer-{terrain['terrain']}.png")


def test_a_turning_walk_shows_its_curved_pen(browser, tmp_path):
    hexcpg.walk(tmp_path, gait="tripod", duration=8, video=False, turn=0.6)
    open_page(browser, tmp_path / "viewer.html")
    v = "window.hexcpgViewer"
    end = browser.execute_script(f"return {v}.seek(100)")
    assert browser.execute_script(f"return {v}.penPoints()") == browser.execute_script(f"return {v}.frameCount")
    q = np.array(browser.execute_script(f"return {v}.bodyPose()"))[3:]
    yaw = np.degrees(2 * np.arctan2(q[3], q[0]))
    assert end > 7.9 and yaw > 45, yaw  # the pen turned left with the body
    save_shot(browser, "viewer-turning.png")


def test_a_sweep_folder_gets_a_table_a_scatter_and_replays(browser, tmp_path, hexcpg_run):
    exp = tmp_path / "small.toml"
    exp.write_text('[experiment]\nname = "small"\n[base]\nduration = 3.0\n[grid]\ncircuit = ["reference"]\n'
                   'phase = [60.0, 120.0, 180.0]\n[[points]]\ncircuit = "quadrature"\nphase = 90.0\n')
    rc, so, se = hexcpg_run("sweep", exp, "--workers", "1", "--keep-trajectories", "--out", tmp_path / "s")
    assert rc == 0, se
    rc, so, se = hexcpg_run("view", tmp_path / "s")
    assert rc == 0 and "4 point replays" in so, (so, se)
    open_page(browser, tmp_path / "s" / "viewer.html")
    v = "window.hexcpgViewer"
    assert browser.execute_script(f"return {v}.rows()") == 4
    # the first varied parameter is categorical (circuit): the scatter starts on the numeric one
    assert browser.execute_script("return document.querySelector('#sx').value") == "phase"
    assert browser.execute_script(f"return {v}.scatterPoints()") == 4
    browser.execute_script(f"{v}.sortBy('speed')")
    speeds = browser.execute_script(f"return {v}.order('speed')")
    assert speeds == sorted(speeds)
    link = browser.find_element("css selector", "#table a")
    replay = tmp_path / "s" / link.get_attribute("href").rsplit("/", 1)[1]
    open_page(browser, replay)
    assert browser.execute_script(f"return {v}.frameCount") > 100
    cells = browser.execute_script("return Array.from(document.querySelectorAll('#summary td')).map(t => t.textContent)")
    # the point's own results from its stored row (a 3 s walk may be too short for a gait class)
    assert cells[0].endswith(" m/s") and cells[4].endswith(" deg") and cells[5] in ("yes", "no"), cells


def test_bad_folders_are_one_line_and_no_viewer_writes_none(hexcpg_run, tmp_path):
    rc, so, se = hexcpg_run("view", tmp_path)
    assert rc == 2 and "has no trajectory.csv" in se and len(se.strip().splitlines()) == 1, se
    run = tmp_path / "run"
    rc, so, se = hexcpg_run("walk", "--duration", "2", "--no-video", "--no-viewer", "--out", run)
    assert rc == 0 and not (run / "viewer.html").exists(), se
    wrote = next(l for l in so.splitlines() if "wrote" in l)
    assert "summary.json" in wrote and "viewer.html" not in wrote
    (run / "trajectory.csv").write_text("t,x\n0,0\n")
    rc, so, se = hexcpg_run("view", run)
    assert rc == 2 and "trajectory.csv was changed after the walk wrote it" in se, se
    assert len(se.strip().splitlines()) == 1, se


@pytest.mark.skipif(not shutil.which("firefox-esr"), reason="firefox-esr is not installed "
                    "(bash scripts/setup.sh --test installs it)")
def test_the_page_runs_in_firefox(walk_dir, tmp_path):
    # Debian packages no geckodriver, so Firefox's own headless screenshot mode: the page's script
    # must run there (headless Firefox offers no WebGL on this machine, so the 3D view says so and
    # the time panels still draw: the footfall diagram's black bars fill the right column)
    import subprocess

    import matplotlib.image as mpimg
    shot = tmp_path / "firefox.png"
    (tmp_path / "profile").mkdir()
    subprocess.run(["firefox-esr", "--headless", "--profile", str(tmp_path / "profile"), "--screenshot",
                    str(shot), "--window-size=1300,900", (walk_dir / "viewer.html").resolve().as_uri()],
                   capture_output=True, timeout=120, check=False)
    img = mpimg.imread(shot)[..., :3]
    right = img[40:200, 660:1230].mean(axis=2)
    assert (right < 0.2).mean() > 0.15, (right < 0.2).mean()  # the bars were drawn by the page's script
    SHOTS.mkdir(parents=True, exist_ok=True)
    shutil.copy(shot, SHOTS / "viewer-firefox.png")


# --- hostile names and values (issue 31): data goes into a page as text, never as HTML --------

HOSTILE = ('<img src=x onerror="window.__pwned=1">', "<!--<script>", "</script><b>x</b>", "a&amp;b")


def _assert_whole_and_harmless(browser, page: Path) -> None:
    open_page(browser, page)
    assert browser.execute_script("return window.__pwned === undefined"), "a hostile value ran script"
    # the page's only pictures are its own panels, drawn by its script
    assert browser.execute_script("return document.querySelectorAll('img:not(.panel-picture), b').length") == 0
    assert browser.execute_script("return [...document.querySelectorAll('img')].every(i => "
                                  "i.src.startsWith('data:image/png;base64,'))")
    assert browser.execute_script("return document.scripts.length") <= 2  # the data and the bundle at most
    errors = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
    assert errors == [], errors


def test_hostile_parameter_values_show_as_text_in_the_sweep_page(browser, tmp_path, hexcpg_run):
    from hexcpg.circuit.toml_io import spec_to_toml
    from hexcpg.sim.presets import reference_circuit
    text = spec_to_toml(reference_circuit(gait="tripod").spec)
    names = [f"{h.replace('/', '_')}.toml" for h in HOSTILE[:2]]
    for n in names:
        (tmp_path / n).write_text(text)
    grid = ", ".join(json.dumps(str(tmp_path / n)) for n in names)
    exp = tmp_path / "hostile.toml"
    exp.write_text(f'[base]\nduration = 1.0\n[grid]\ncircuit = [{grid}]\n')
    rc, so, se = hexcpg_run("sweep", exp, "--workers", "1", "--out", tmp_path / "s")
    assert rc == 0, se
    rc, so, se = hexcpg_run("view", tmp_path / "s")
    assert rc == 0, se
    page = tmp_path / "s" / "viewer.html"
    _assert_whole_and_harmless(browser, page)
    assert browser.execute_script("return window.hexcpgViewer.rows()") == 2
    cells = browser.execute_script("return Array.from(document.querySelectorAll('td')).map(td => td.textContent)")
    for n in names:
        assert str(tmp_path / n) in cells, (n, cells)


def test_a_hostile_gait_class_is_refused_or_shown_as_text(browser, tmp_path, hexcpg_run):
    from hexcpg.core.folders import update_manifest
    run = tmp_path / "run"
    hexcpg.walk(run, gait="tripod", duration=3, video=False)
    doc = json.loads((run / "gait.json").read_text())
    doc["metrics"]["gait_class"] = HOSTILE[0] + HOSTILE[2]
    (run / "gait.json").write_text(json.dumps(doc))
    rc, so, se = hexcpg_run("view", run)  # an edited file is refused: not part of the run any more
    assert rc == 2 and "gait.json was changed after the walk wrote it" in se, se
    update_manifest(run, ["gait.json"])  # a folder made hostile on purpose, its manifest to match
    rc, so, se = hexcpg_run("view", run)
    assert rc == 0, se
    _assert_whole_and_harmless(browser, run / "viewer.html")
    cells = browser.execute_script("return Array.from(document.querySelectorAll('#summary td')).map(td => td.textContent)")
    assert HOSTILE[0] + HOSTILE[2] in cells, cells


# --- the viewer's controls (issue 28, point 6 in part) -------------------------------------------

def test_keys_step_once_whatever_has_focus_and_the_camera_stays_above_ground(browser, walk_dir):
    from selenium.webdriver.common.keys import Keys
    open_page(browser, walk_dir / "viewer.html")
    v = "window.hexcpgViewer"
    browser.execute_script(f"{v}.seek(1.0)")
    for control in ("#scrub", "#speed", "#follow", "#play"):
        el = browser.find_element("css selector", control)
        browser.execute_script("arguments[0].focus()", el)
        before = browser.execute_script(f"return {v}.frame()")
        el.send_keys(Keys.ARROW_RIGHT)
        assert browser.execute_script(f"return {v}.frame()") == before + 1, control  # one frame, not two
        el.send_keys(Keys.ARROW_LEFT)
        assert browser.execute_script(f"return {v}.frame()") == before, control
        el.send_keys(Keys.SPACE)
        assert browser.execute_script(f"return {v}.playing()"), control  # space plays after any control
        el.send_keys(Keys.SPACE)
        assert not browser.execute_script(f"return {v}.playing()"), control
    # paused: once the last change is drawn (the tick after it), nothing changes and nothing is drawn
    n0, deadline = -1, time.time() + 10
    while time.time() < deadline:
        n = browser.execute_script(f"return {v}.renderedFrames()")
        if n == n0:
            break
        n0 = n
        time.sleep(0.3)
    time.sleep(0.5)
    assert browser.execute_script(f"return {v}.renderedFrames()") == n0
    # an orbit that would take the camera under the floor stops above it
    if browser.execute_script(f"return {v}.has3d"):
        browser.execute_script(f"{v}.orbit(3.0)")
        assert browser.execute_script(f"return {v}.cameraAboveGround()")
        time.sleep(0.2)
        assert browser.execute_script(f"return {v}.renderedFrames()") > n0  # a change is drawn


def test_the_ground_has_a_grid_and_distance_marks_and_the_panels_ticks_and_keys(browser, walk_dir):
    open_page(browser, walk_dir / "viewer.html")
    v = "window.hexcpgViewer"
    from hexcpg.core.layout import LEGS
    assert browser.execute_script(f"return {v}.legs") == list(LEGS)  # the page's data carries the body's legs
    browser.execute_script(f"{v}.seek(4.0)")
    panels = browser.execute_script("return [...document.querySelectorAll('canvas.panel')].map(c => "
                                    "[c.dataset.kind, c.dataset.ticks || '', c.dataset.key || '', c.dataset.series || ''])")
    for kind, ticks, key, series in panels:
        labels = [float(x) for x in ticks.split(",") if x]
        assert len(labels) >= 3 and labels == sorted(labels) and labels[0] <= 1.0, (kind, ticks)  # a time axis
        if kind == "series":
            assert key.split(",") == series.split(","), (key, series)  # every line in the key, in its order
    browser.execute_script("document.getElementById('leg').value = 'RM'; "
                           "document.getElementById('leg').dispatchEvent(new Event('change'))")
    keys = browser.execute_script("return [...document.querySelectorAll('canvas.panel[data-joint]')]"
                                  ".map(c => c.dataset.key)")
    assert keys == ["hip_RM,hip_target_RM", "foot_RM,foot_target_RM"]
    if not browser.execute_script(f"return {v}.has3d"):
        pytest.skip("no WebGL in this browser: the 3D checks need it")
    ground = browser.execute_script(f"return {v}.ground()")
    x_end = browser.execute_script(f"{v}.seek(6.0); return {v}.bodyPose()[0]")
    assert ground["gridPlanes"] >= 1
    assert ground["distanceMarks"][0] <= 0 and ground["distanceMarks"][-1] >= x_end  # marks along the whole walk
    lo, hi = browser.execute_script(f"return {v}.groundContrast()")
    assert hi - lo > 60, (lo, hi)  # grid lines show on the ground in front of the camera, not only far away
    save_shot(browser, "viewer-ground-grid.png")
