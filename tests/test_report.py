"""The HTML report is self-contained: no network references, the data it plays is the walk's."""

import json
import re

import numpy as np
import pytest

import hybridgait
from hybridgait.viz.pose import trajectory_poses
from hybridgait.viz.report import report_html


@pytest.fixture(scope="module")
def page():
    scenario = hybridgait.scenarios.load_scenario("paper-fig4")
    result = hybridgait.simulate(scenario, steps=3)
    return scenario, result, report_html(result, scenario)


def embedded(html):
    m = re.search(r'<script type="application/json" id="walk-data">(.*?)</script>', html, re.S)
    return json.loads(m.group(1))


def test_no_network_references(page):
    _, _, html = page
    assert not re.search(r"https?://", html)
    assert not re.search(r"<link\b", html, re.I)
    assert not re.search(r"<script[^>]*\bsrc=", html, re.I)
    for src in re.findall(r'\bsrc="([^"]*)"', html):
        assert src.startswith("data:image/"), src[:40]
    assert "@import" not in html and not re.search(r"url\((?!data:)", html)


def test_page_has_scenario_steps_figures_player(page):
    scenario, result, html = page
    assert "paper-fig4" in html and scenario.data[""]["description"][:30] in html
    assert html.count('<tr data-step="') == len(result.steps)
    assert html.count('src="data:image/png;base64,') >= 3 and 'src="data:image/svg+xml;base64,' in html
    for hook in ('id="walk-canvas"', 'id="play-button"', 'id="scrub"', 'id="speed"', 'id="step-number"',
                 'id="error-1"', 'id="error-canvas"'):
        assert hook in html
    assert "{{" not in html


def test_player_data_is_the_pose(page):
    scenario, result, html = page
    data = embedded(html)
    poses = trajectory_poses(scenario.plant_model(), result.trajectory)
    n = len(result.trajectory.t)
    assert len(data["t"]) == n and len(data["hip"]) == 2 * n
    np.testing.assert_allclose(np.reshape(data["hip"], (-1, 2)), poses.hip, atol=1e-4)
    np.testing.assert_allclose(np.reshape(data["torso"], (-1, 2)), poses.torso, atol=1e-4)
    np.testing.assert_allclose(data["impactTimes"], [s.t_impact for s in result.steps], atol=1e-6)
    e = np.degrees(result.trajectory.q[:, 2]) - 110.0
    np.testing.assert_allclose(data["errors"][0], e, atol=2e-3)
