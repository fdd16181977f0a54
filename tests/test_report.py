"""The HTML report is self-contained: no network references, the data it plays is the walk's
(poses, output errors, the stance foot's force), for the three-link walker with its two outputs
and for the passive compass gait with none."""

import json
import re

import numpy as np
import pytest

import hybridgait
from hybridgait.viz.pose import labelled_masses, trajectory_poses
from hybridgait.viz.report import player_data, report_html
from hybridgait.viz.walk_figures import stance_force_figure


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
                 'id="error-readouts"', 'id="error-canvas"', 'id="force-readouts"', 'id="force-canvas"'):
        assert hook in html
    # one readout per output, made by the player's script: #error-1, #error-2, ...
    assert 'id: "error-" + (k + 1)' in html
    n = result.trajectory.n
    captions = re.findall(r"<figcaption>(.*?)</figcaption>", html)
    assert f"Trajectory on (q1, dq1, dq{n})" in captions and "Stance-foot force" in captions
    # the outputs figure only where there is something to show
    controlled = scenario.controller().outputs.p > 0
    assert ("Output errors and torques" in captions) == controlled
    # step time, stance force, trajectory (+ outputs)
    assert html.count('src="data:image/png;base64,') == 3 + controlled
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


def test_player_data_has_the_stance_force(page):
    """The force the page plots is the trajectory's: F_n (N) and F_t / F_n at every sample; the
    built-in scenarios' floors are ideal (no mu)."""
    scenario, result, html = page
    data = embedded(html)
    force = result.trajectory.force
    assert len(data["normalForce"]) == len(data["frictionRatio"]) == len(result.trajectory.t)
    np.testing.assert_allclose(data["normalForce"], force[:, 1], atol=1e-3)
    assert np.all(force[:, 1] > 0)          # these walks press on the floor throughout
    np.testing.assert_allclose(data["frictionRatio"], force[:, 0] / force[:, 1], atol=1e-4)
    assert data["friction"] is None and scenario.setting("contact.friction") is None


def test_friction_coefficient_reaches_the_player():
    scenario = hybridgait.scenarios.load_scenario("grizzle2001").with_overrides({"limits.profile": "realistic"})
    result = hybridgait.simulate(scenario, steps=2)
    assert result.walked
    data = embedded(report_html(result, scenario))
    assert data["friction"] == pytest.approx(0.6)
    ratio = np.asarray(data["frictionRatio"])
    assert 0.3 < np.max(np.abs(ratio)) < 0.6     # inside the friction cone all along


def test_friction_ratio_is_null_where_the_foot_does_not_press():
    """JSON has no NaN: where F_n <= 0 the ratio is null (and the normal force stays)."""
    scenario = hybridgait.scenarios.load_scenario("paper-fig4")
    result = hybridgait.simulate(scenario, steps=1)
    force = result.trajectory.force
    force[3:6, 1] = [0.0, -12.5, -1e-9]
    data = player_data(result, scenario.plant_model(), scenario.domain_outputs(), 0.7)
    json.dumps(data, allow_nan=False)
    assert data["frictionRatio"][3:6] == [None, None, None]
    assert data["frictionRatio"][2] == pytest.approx(force[2, 0] / force[2, 1], abs=1e-4)
    assert data["normalForce"][3:6] == [0.0, -12.5, 0.0]
    assert data["friction"] == 0.7


def test_stance_force_figure_masks_the_ratio_and_draws_the_cone():
    scenario = hybridgait.scenarios.load_scenario("paper-fig4")
    result = hybridgait.simulate(scenario, steps=2)
    force = result.trajectory.force
    force[4, 1] = -3.0
    fig = stance_force_figure(result, friction=0.6)
    top, bottom = fig.axes
    np.testing.assert_allclose(top.lines[0].get_ydata(), force[:, 1])
    ratio = np.asarray(bottom.lines[0].get_ydata())
    assert np.isnan(ratio[4]) and np.count_nonzero(np.isnan(ratio)) == 1
    np.testing.assert_allclose(ratio[5:], force[5:, 0] / force[5:, 1])
    dashed = sorted(line.get_ydata()[0] for line in bottom.lines if line.get_linestyle() == "--")
    assert dashed == pytest.approx([-0.6, 0.6])
    impacts = [line for line in top.lines if line.get_linestyle() == ":"]
    assert [line.get_xdata()[0] for line in impacts] == pytest.approx([s.t_impact for s in result.steps])
    ideal = stance_force_figure(result)
    assert not [line for line in ideal.axes[1].lines if line.get_linestyle() == "--"]
    import matplotlib.pyplot as plt

    plt.close(fig)
    plt.close(ideal)
