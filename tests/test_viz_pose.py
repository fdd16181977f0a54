"""The world-frame pose geometry that the animation, the strip and the HTML player share."""

import numpy as np
import pytest

import hybridgait
from hybridgait.model import ThreeLinkBiped
from hybridgait.viz.pose import (footprints, rotation, sample_at, surface_to_world, trajectory_poses,
                                 walker_poses)

DEG = np.pi / 180


@pytest.fixture(scope="module")
def walk():
    scenario = hybridgait.scenarios.load_scenario("paper-fig4")
    return scenario, scenario.plant_model(), hybridgait.simulate(scenario, steps=4)


def test_gravity_points_down_the_page():
    for slope in (-0.3, 0.0, 25 * DEG):
        up_in_surface_frame = np.array([np.sin(slope), np.cos(slope)])  # tilted +slope from the normal
        np.testing.assert_allclose(rotation(slope) @ up_in_surface_frame, [0.0, 1.0], atol=1e-15)


def test_poses_agree_with_the_model_kinematics():
    rng = np.random.default_rng(0)
    model = ThreeLinkBiped(M_T=4.5, slope=25 * DEG)
    q = rng.uniform(-1.5, 1.5, size=(50, 3))
    stance_x = rng.uniform(-2, 2, size=50)
    p = walker_poses(model, q, stance_x)
    R = rotation(model.slope)
    for i in range(50):
        shift = np.array([stance_x[i], 0.0])
        np.testing.assert_allclose(p.hip[i], R @ (model.hip_position(q[i]) + shift), atol=1e-12)
        np.testing.assert_allclose(p.swing_foot[i], R @ (model.swing_foot_position(q[i]) + shift), atol=1e-12)
        np.testing.assert_allclose(p.masses[i], (model.mass_positions(q[i]) + shift) @ R.T, atol=1e-12)
        np.testing.assert_allclose(p.stance_foot[i], R @ shift, atol=1e-12)


def test_link_geometry_in_the_world_frame():
    """Leg lengths r, torso length l, and the torso's angle from world vertical q3 - slope."""
    model = ThreeLinkBiped(r=1.0, l=0.75, slope=25 * DEG)
    q = np.array([[11.25 * DEG, -15 * DEG, 110 * DEG]])
    p = walker_poses(model, q, 0.0)
    assert np.linalg.norm(p.hip[0] - p.stance_foot[0]) == pytest.approx(1.0)
    assert np.linalg.norm(p.hip[0] - p.swing_foot[0]) == pytest.approx(1.0)
    d = p.torso[0] - p.hip[0]
    assert np.linalg.norm(d) == pytest.approx(0.75)
    assert np.degrees(np.arctan2(d[0], d[1])) == pytest.approx(85.0)  # leaning far forward, as the numbers say


def test_trajectory_feet_stay_on_the_slope(walk):
    scenario, model, result = walk
    p = trajectory_poses(model, result.trajectory)
    t = np.tan(model.slope)
    np.testing.assert_allclose(p.stance_foot[:, 1], p.stance_foot[:, 0] * t, atol=1e-12)
    feet = footprints(model, result)
    assert len(feet) == len(result.steps) + 1
    np.testing.assert_allclose(feet[:, 1], feet[:, 0] * t, atol=1e-12)
    # at each impact the swing foot is at the next footprint's distance along the surface, and
    # as high above it as the model says (the switching surface is q1 = q1_ref, so the foot
    # need not be exactly on the surface then: draw what the numbers say)
    R = rotation(model.slope)
    for k, s in enumerate(result.steps):
        i = np.flatnonzero(result.trajectory.step == k)[-1]
        local = R.T @ p.swing_foot[i]
        assert local[0] == pytest.approx((R.T @ feet[k + 1])[0], abs=1e-9)
        assert local[1] == pytest.approx(model.swing_foot_position(s.pre_q)[1], abs=1e-9)
        if i + 1 < len(p):
            np.testing.assert_allclose(p.stance_foot[i + 1], feet[k + 1], atol=1e-9)
    assert set(p.stance_leg) == {0, 1}


def test_sample_at_shows_the_post_impact_sample_at_an_impact(walk):
    _, _, result = walk
    tr = result.trajectory
    t_imp = result.steps[0].t_impact
    assert tr.step[sample_at(tr.t, t_imp)] == 1
    assert tr.step[sample_at(tr.t, t_imp - 1e-6)] == 0
    assert sample_at(tr.t, -1.0) == 0 and sample_at(tr.t, 1e9) == len(tr.t) - 1


def test_surface_to_world_broadcasts():
    pts = surface_to_world(np.array([[[1.0, 0.0], [0.0, 1.0]]]), np.array([[2.0]]), 0.0)
    np.testing.assert_allclose(pts, [[[3.0, 0.0], [2.0, 1.0]]])
