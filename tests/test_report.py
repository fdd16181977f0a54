"""The HTML report is self-contained: no network references, the data it plays is the walk's,
for the three-link walker with its two outputs and for the passive compass gait with none."""

import json
import re

import numpy as np
import pytest

import hybridgait
from hybridgait.viz.pose import labelled_masses, trajectory_poses
from hybridgait.viz.report import report_html


@pytest.fixture(scope="module", params=["paper-fig4", "compass-gait"])
def page(request):
    scenario = hybridgait.scenarios.load_scenario(request.param)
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
    assert scenario.name in html and scenario.data[""]["description"][:30] in html
    assert html.count('<tr data-step="') == len(result.steps)
    assert html.count('src="data:image/png;base64,') >= 2 and 'src="data:image/svg+xml;base64,' in html
    for hook in ('id="walk-canvas"', 'id="play-button"', 'id="scrub"', 'id="speed"', 'id="step-number"',
                 'id="error-readouts"', 'id="error-canvas"'):
        assert hook in html
    # one readout per output, made by the player's script: #error-1, #error-2, ...
    assert 'value.id = "error-" + (k + 1);' in html
    n = result.trajectory.n
    captions = re.findall(r"<figcaption>(.*?)</figcaption>", html)
    assert f"Trajectory on (q1, dq1, dq{n})" in captions
    # the outputs figure only where there is something to show
    controlled = scenario.controller().outputs.p > 0
    assert ("Output errors and torques" in captions) == controlled
    assert html.count('src="data:image/png;base64,') == 2 + controlled   # step time, trajectory (+ outputs)
    assert "{{" not in html


def test_player_data_is_the_pose(page):
    scenario, result, html = page
    data = embedded(html)
    model = scenario.plant_model()
    poses = trajectory_poses(model, result.trajectory)
    n = len(result.trajectory.t)
    L, K = len(model.links), len(model.masses)
    assert len(data["t"]) == n and len(data["hip"]) == 2 * n
    np.testing.assert_allclose(np.reshape(data["hip"], (-1, 2)), poses.hip, atol=1e-4)
    np.testing.assert_allclose(np.reshape(data["stanceFoot"], (-1, 2)), poses.stance_foot, atol=1e-4)
    np.testing.assert_allclose(np.reshape(data["swingFoot"], (-1, 2)), poses.swing_foot, atol=1e-4)
    np.testing.assert_allclose(np.reshape(data["links"], (n, L, 2, 2)), poses.links, atol=1e-4)
    np.testing.assert_allclose(np.reshape(data["masses"], (n, K, 2)), poses.masses, atol=1e-4)
    assert data["linkGroups"] == list(poses.groups) and len(data["massSizes"]) == K
    assert data["stanceLeg"] == [int(k) for k in result.trajectory.step % 2]
    # the hip's and the bodies' masses are labelled with their values, not the legs'
    assert {int(k) for k in data["massLabels"]} == set(labelled_masses(model))
    for k, text in data["massLabels"].items():
        assert text == f"{poses.mass_names[int(k)]} {model.masses[int(k)]:.3g} kg"
    # heavier masses are drawn larger
    order = np.argsort(model.masses)
    assert np.all(np.diff(np.asarray(data["massSizes"])[order]) >= 0)
    np.testing.assert_allclose(data["impactTimes"], [s.t_impact for s in result.steps], atol=1e-6)
    np.testing.assert_allclose(np.reshape(data["footprints"], (-1, 2))[1:, 1],
                               np.reshape(data["footprints"], (-1, 2))[1:, 0] * np.tan(model.slope), atol=1e-4)
    assert data["slopeDeg"] == pytest.approx(np.degrees(model.slope), abs=1e-4)


def test_paper_fig4_errors_are_its_two_outputs():
    """paper-fig4's outputs: the torso's angle from its 110 deg reference, and q1 + q2."""
    scenario = hybridgait.scenarios.load_scenario("paper-fig4")
    result = hybridgait.simulate(scenario, steps=2)
    data = embedded(report_html(result, scenario))
    tr = result.trajectory
    assert data["errorLabels"] == ["q3 - h1", "q1 + q2"] and len(data["errors"]) == 2
    np.testing.assert_allclose(data["errors"][0], np.degrees(tr.q[:, 2]) - 110.0, atol=2e-3)
    np.testing.assert_allclose(data["errors"][1], np.degrees(tr.q[:, 0] + tr.q[:, 1]), atol=2e-3)
    # the torso link ends at the torso mass
    links = np.reshape(data["links"], (len(tr.t), 3, 2, 2))
    assert data["linkGroups"] == ["stance", "swing", "body"]
    np.testing.assert_allclose(links[:, 2, 1], np.reshape(data["masses"], (len(tr.t), 4, 2))[:, 3], atol=2e-4)


def test_compass_gait_has_no_errors_to_show():
    scenario = hybridgait.scenarios.load_scenario("compass-gait")
    result = hybridgait.simulate(scenario, steps=2)
    data = embedded(report_html(result, scenario))
    assert data["errors"] == [] and data["errorLabels"] == []
    assert data["linkGroups"] == ["stance", "swing"] and data["massLabels"] == {"1": "hip 10 kg"}
