"""The report driven in a real headless browser (Debian's chromium through chromedriver, no
browser downloads): it loads without console errors, the player moves the walker, scrubbing
to an impact shows the right step number, and the output errors and the stance foot's force
follow the player, with the friction cone's edges drawn where the floor has a mu; the passive
compass gait (two links, no outputs) plays as well."""

import base64
import hashlib
import os
import shutil
import tempfile
import time

import pytest

import hybridgait
from hybridgait.viz.report import write_report

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
CHROMEDRIVER = shutil.which("chromedriver") or ("/usr/bin/chromedriver" if os.path.exists("/usr/bin/chromedriver")
                                                else None)
selenium = pytest.importorskip("selenium", reason="selenium is not installed (pip install -e '.[test]')")
pytestmark = pytest.mark.skipif(not (CHROMIUM and CHROMEDRIVER),
                                reason="chromium and chromium-driver are not installed "
                                       "(apt-get install chromium chromium-driver; .ci/run does this)")

FLAGS = ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-dev-shm-usage", "--window-size=1200,1000")

RECORD_ERRORS = """
window.__errors = [];
window.addEventListener('error', function (e) { window.__errors.push(String(e.message)); });
var __origError = console.error;
console.error = function () { window.__errors.push(Array.prototype.join.call(arguments, ' ')); __origError.apply(console, arguments); };
"""


@pytest.fixture(scope="module")
def walk(tmp_path_factory):
    scenario = hybridgait.scenarios.load_scenario("paper-fig4")
    result = hybridgait.simulate(scenario, steps=5)
    path = write_report(result, scenario, tmp_path_factory.mktemp("report") / "walk.html")
    return result, path


@pytest.fixture(scope="module")
def browser():
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    os.environ["SE_OFFLINE"] = "true"   # selenium-manager must not download anything
    profile = tempfile.mkdtemp(prefix="hybridgait-chromium-")
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in FLAGS + (f"--user-data-dir={profile}",):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    driver.set_script_timeout(20)
    yield driver
    driver.quit()
    shutil.rmtree(profile, ignore_errors=True)


@pytest.fixture(scope="module")
def compass_walk(tmp_path_factory):
    scenario = hybridgait.scenarios.load_scenario("compass-gait")
    result = hybridgait.simulate(scenario, steps=3)
    path = write_report(result, scenario, tmp_path_factory.mktemp("report") / "compass.html")
    return result, path


@pytest.fixture(scope="module")
def friction_walk(tmp_path_factory):
    scenario = hybridgait.scenarios.load_scenario("grizzle2001").with_overrides({"limits.profile": "realistic"})
    result = hybridgait.simulate(scenario, steps=3)
    path = write_report(result, scenario, tmp_path_factory.mktemp("report") / "friction.html")
    return result, path


def _open(browser, path):
    """The report loaded and its scripts run. CI once read ``window.player`` undefined on the
    first page of a fresh browser (not reproduced here, under load either): the wait rules out a
    navigation that returned before the document completed, and assert_no_console_errors reads
    the errors first, so that a script error names itself."""
    from selenium.webdriver.support.ui import WebDriverWait

    browser.execute_cdp_cmd("Page.addScriptToEvaluateOnNewDocument", {"source": RECORD_ERRORS})
    browser.get(path.as_uri())
    WebDriverWait(browser, 20).until(lambda d: d.execute_script(
        "return document.readyState === 'complete' && window.__errors !== undefined"))
    return browser


@pytest.fixture()
def page(browser, walk):
    return _open(browser, walk[1])


FAKE_CLOCK = """
window.__frames = [];
window.requestAnimationFrame = function (cb) { window.__frames.push(cb); return window.__frames.length; };
window.cancelAnimationFrame = function (id) { window.__frames[id - 1] = null; };
window.__frame = function (now) {       // one animation frame at the page's time ``now`` (ms)
  var due = window.__frames; window.__frames = [];
  due.forEach(function (cb) { if (cb) { cb(now); } });
};
"""


@pytest.fixture()
def clocked_page(browser, walk):
    """The report with its animation frames driven by the test (``window.__frame(now)``), not by
    the machine's clock: what the player does per second of clock is then exact under any load."""
    script = browser.execute_cdp_cmd("Page.addScriptToEvaluateOnNewDocument", {"source": FAKE_CLOCK})
    yield _open(browser, walk[1])
    browser.execute_cdp_cmd("Page.removeScriptToEvaluateOnNewDocument", {"identifier": script["identifier"]})


@pytest.fixture()
def compass_page(browser, compass_walk):
    return _open(browser, compass_walk[1])


def canvas_digest(driver):
    url = driver.execute_script("return document.getElementById('walk-canvas').toDataURL('image/png')")
    return hashlib.sha256(base64.b64decode(url.split(",", 1)[1])).hexdigest()


def hip_pixel(driver):
    """The canvas's colour (r, g, b) where the player puts the hip (the view follows it)."""
    return driver.execute_script(
        "var c = document.getElementById('walk-canvas');"
        "var d = c.getContext('2d').getImageData(Math.round(c.width / 2), Math.round(0.38 * c.height), 1, 1).data;"
        "return [d[0], d[1], d[2]];")


BODY_MASS = [0xc0, 0x18, 0x2a]   # style.BODY_MASS_COLOR: the hip's mass


def text(driver, element_id):
    return driver.execute_script(f"return document.getElementById('{element_id}').textContent")


def assert_no_console_errors(page):
    assert page.execute_script("return window.__errors") == []
    severe = [e for e in page.get_log("browser") if e["level"] in ("SEVERE", "ERROR")]
    assert severe == []
    assert page.execute_script("return typeof window.player") == "object"


def test_loads_without_console_errors(page):
    assert_no_console_errors(page)
    assert text(page, "step-number") == "1" and text(page, "step-total") == "5"
    # one readout per output, labelled by the output
    readouts = page.execute_script("return Array.from(document.querySelectorAll('#error-readouts > span'))"
                                   ".map(function (s) { return s.textContent; })")
    assert len(readouts) == 2
    assert readouts[0].startswith("q3 - h1 = ") and readouts[1].startswith(", q1 + q2 = ")
    assert page.execute_script("return document.getElementById('error-3')") is None
    assert page.execute_script("return document.getElementById('error-canvas').parentNode.hidden") is False
    for t in (0.0, 0.6):
        page.execute_script("player.seek(arguments[0])", t)
        assert hip_pixel(page) == pytest.approx(BODY_MASS, abs=3)


def test_player_moves_the_walker(page):
    page.execute_script("player.seek(0.2)")
    before = canvas_digest(page)
    page.execute_script("player.play()")
    deadline = time.time() + 10
    while page.execute_script("return player.time()") < 0.7 and time.time() < deadline:
        time.sleep(0.05)
    page.execute_script("player.pause()")
    t = page.execute_script("return player.time()")
    assert t >= 0.7, "the player did not advance"
    assert not page.execute_script("return player.playing()")
    assert canvas_digest(page) != before
    assert float(text(page, "time-readout")) == pytest.approx(t, abs=0.006)
    # paused: nothing moves
    frozen = canvas_digest(page)
    time.sleep(0.3)
    assert canvas_digest(page) == frozen and page.execute_script("return player.time()") == t


def test_play_button_and_speed(clocked_page):
    """The play button starts the player at the chosen speed (walk seconds per second of the
    page's clock) and a second click pauses it, on a clock the test drives."""
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select

    page = clocked_page

    def played(speed, seconds):
        Select(page.find_element(By.ID, "speed")).select_by_value(speed)
        page.execute_script("player.seek(0)")
        page.find_element(By.ID, "play-button").click()
        assert page.execute_script("return player.playing()")
        page.execute_script("window.__frame(1000); window.__frame(1000 + 1000 * arguments[0])", seconds)
        t = page.execute_script("return player.time()")
        page.find_element(By.ID, "play-button").click()
        assert not page.execute_script("return player.playing()")
        page.execute_script("window.__frame(5000)")        # paused: a later frame moves nothing
        assert page.execute_script("return player.time()") == t
        return t

    assert played("0.25", 1.0) == pytest.approx(0.25, abs=1e-9)
    assert played("0.5", 1.0) == pytest.approx(0.5, abs=1e-9)
    assert played("2", 0.3) == pytest.approx(0.6, abs=1e-9)


def test_scrubbing_to_an_impact_shows_the_step_number(page, walk):
    result, _ = walk
    def scrub_to(t):
        page.execute_script("var s = document.getElementById('scrub'); s.value = arguments[0];"
                            "s.dispatchEvent(new Event('input', {bubbles: true}));", str(t))
        return text(page, "step-number")

    for s in result.steps[:-1]:
        # step k (1-based) ends with impact k; just after it the walker is in step k + 1
        assert scrub_to(s.t_impact + 0.002) == str(s.index + 2)
        assert scrub_to(s.t_impact - 0.003) == str(s.index + 1)
        page.execute_script("player.seek(player.impactTimes[arguments[0]])", s.index)  # exactly at the impact
        assert text(page, "step-number") == str(s.index + 2)
        row = page.execute_script("return document.querySelector('#step-table tr.current').dataset.step")
        assert row == str(s.index + 2)


def test_output_errors_follow_the_player(page, walk):
    import numpy as np

    result, _ = walk
    tr = result.trajectory
    for t in (0.1, 0.9, 1.7):
        page.execute_script("player.seek(arguments[0])", t)
        i = int(np.searchsorted(tr.t, t, side="right") - 1)
        e1 = np.degrees(tr.q[i, 2]) - 110.0
        e2 = np.degrees(tr.q[i, 0] + tr.q[i, 1])
        assert float(text(page, "error-1")) == pytest.approx(e1, abs=2e-3)
        assert float(text(page, "error-2")) == pytest.approx(e2, abs=2e-3)


def test_stance_force_follows_the_player(page, walk):
    import numpy as np

    result, _ = walk
    tr = result.trajectory
    assert_no_console_errors(page)
    readouts = page.execute_script("return Array.from(document.querySelectorAll('#force-readouts > span'))"
                                   ".map(function (s) { return s.textContent; })")
    assert len(readouts) == 2
    assert readouts[0].startswith("F_n = ") and readouts[0].endswith(" N")
    assert readouts[1].startswith(", F_t/F_n = ")
    assert page.execute_script("return document.getElementById('force-canvas').parentNode.hidden") is False
    shown = []
    for t in (0.1, 0.5, 0.9, 1.7):
        page.execute_script("player.seek(arguments[0])", t)
        i = int(np.searchsorted(tr.t, t, side="right") - 1)
        f_t, f_n = tr.force[i]
        assert float(text(page, "force-normal")) == pytest.approx(f_n, abs=0.051)
        assert float(text(page, "force-ratio")) == pytest.approx(f_t / f_n, abs=6e-4)
        shown.append((text(page, "force-normal"), text(page, "force-ratio")))
    assert len(set(shown)) == len(shown)
    assert page.execute_script("return window.__errors") == []


def click_chart(driver, canvas_id, fraction):
    """Click ``canvas_id`` at ``fraction`` of the way along its time axis (52 px from the left to
    10 px from the right, in canvas pixels)."""
    driver.execute_script(
        "var c = document.getElementById(arguments[0]), r = c.getBoundingClientRect();"
        "var x = 52 + arguments[1] * (c.width - 62);"
        "c.dispatchEvent(new MouseEvent('click', {bubbles: true, clientX: r.left + x * r.width / c.width,"
        " clientY: r.top + r.height / 2}));", canvas_id, fraction)


@pytest.mark.parametrize("canvas_id", ["error-canvas", "force-canvas"])
def test_clicking_a_chart_seeks(page, canvas_id):
    page.execute_script("player.seek(0)")
    duration = page.execute_script("return player.duration")
    before = text(page, "force-normal")
    click_chart(page, canvas_id, 0.75)
    assert page.execute_script("return player.time()") == pytest.approx(0.75 * duration, abs=0.01)
    assert text(page, "force-normal") != before
    assert float(text(page, "time-readout")) == pytest.approx(0.75 * duration, abs=0.01)


FRICTION_EDGE = [0xd6, 0x27, 0x28]


def friction_edge_pixels(driver):
    """How many pixels of the force chart's lower (ratio) panel, right of the cursor at the
    start, have the colour of the friction cone's edges."""
    driver.execute_script("player.seek(0)")
    return driver.execute_script(
        "var c = document.getElementById('force-canvas'), g = c.getContext('2d');"
        "var d = g.getImageData(80, c.height / 2, c.width - 80, c.height / 2).data, k = 0;"
        "for (var j = 0; j < d.length; j += 4) {"
        "  if (Math.abs(d[j] - arguments[0][0]) < 20 && Math.abs(d[j + 1] - arguments[0][1]) < 20"
        "      && Math.abs(d[j + 2] - arguments[0][2]) < 20) { k++; } }"
        "return k;", FRICTION_EDGE)


def test_friction_cone_is_drawn_where_the_floor_has_a_mu(browser, walk, friction_walk):
    result, path = friction_walk
    page = _open(browser, path)
    assert_no_console_errors(page)
    assert friction_edge_pixels(page) > 400      # two dashed lines across the panel
    legend = page.execute_script("return JSON.parse(document.getElementById('walk-data').textContent).friction")
    assert legend == pytest.approx(0.6)
    page.execute_script("player.seek(0.3)")
    assert float(text(page, "force-normal")) > 0
    page = _open(browser, walk[1])                # paper-fig4's ideal floor: no mu, no lines
    assert friction_edge_pixels(page) == 0


def test_player_stops_at_the_end(page):
    duration = page.execute_script("return player.duration")
    page.execute_script("player.seek(arguments[0]); player.play()", duration - 0.05)
    deadline = time.time() + 5
    while page.execute_script("return player.playing()") and time.time() < deadline:
        time.sleep(0.05)
    assert not page.execute_script("return player.playing()")
    assert page.execute_script("return player.time()") == pytest.approx(duration)
    assert text(page, "step-number") == "5"


def test_compass_gait_plays_without_outputs(compass_page, compass_walk):
    import numpy as np

    page = compass_page
    result, _ = compass_walk
    assert_no_console_errors(page)
    assert text(page, "step-number") == "1" and text(page, "step-total") == "3"
    # no outputs: no readouts, and the error chart is hidden
    assert page.execute_script("return document.querySelectorAll('#error-readouts > span').length") == 0
    assert page.execute_script("return document.getElementById('error-1')") is None
    assert page.execute_script("return document.getElementById('error-canvas').parentNode.hidden") is True
    # the stance force is there all the same
    assert page.execute_script("return document.getElementById('force-canvas').parentNode.hidden") is False
    page.execute_script("player.seek(0.3)")
    i = int(np.searchsorted(result.trajectory.t, 0.3, side="right") - 1)
    assert float(text(page, "force-normal")) == pytest.approx(result.trajectory.force[i, 1], abs=0.051)
    page.execute_script("player.seek(0.1)")
    before = canvas_digest(page)
    page.execute_script("player.seek(0.5)")
    assert canvas_digest(page) != before
    assert hip_pixel(page) == pytest.approx(BODY_MASS, abs=3)   # the hip mass is drawn at the hip
    for s in result.steps[:-1]:
        page.execute_script("player.seek(arguments[0])", s.t_impact + 0.002)
        assert text(page, "step-number") == str(s.index + 2)
        page.execute_script("player.seek(arguments[0])", s.t_impact - 0.003)
        assert text(page, "step-number") == str(s.index + 1)
    assert page.execute_script("return window.__errors") == []


@pytest.fixture(scope="module")
def fall_walk(tmp_path_factory):
    scenario = hybridgait.scenarios.load_scenario("paper-fig4").with_overrides({"terrain.slope_deg": 45.0})
    result = hybridgait.simulate(scenario, steps=5)
    path = write_report(result, scenario, tmp_path_factory.mktemp("report") / "fall.html")
    return result, path


def test_a_walker_that_falls_plays_to_its_fall(browser, fall_walk):
    result, path = fall_walk
    assert result.outcome == "fell"
    page = _open(browser, path)
    assert_no_console_errors(page)
    phases = result.steps_completed + 1                 # the swing it fell in is shown too
    assert text(page, "step-total") == str(phases)
    assert text(page, "outcome").startswith(result.headline())
    assert text(page, "ending-readout") == ""
    duration = page.execute_script("return player.duration")
    page.execute_script("player.seek(arguments[0])", duration)
    assert text(page, "step-number") == str(phases)
    assert text(page, "ending-readout") == f"fell in step {phases}"
    page.execute_script("player.seek(arguments[0])", duration - 0.05)
    assert text(page, "ending-readout") == ""
    rows = page.execute_script("return document.querySelectorAll('#step-table tbody tr').length")
    assert rows == result.steps_completed
    assert page.execute_script("return window.__errors") == []
