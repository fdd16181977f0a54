"""The world-frame pose geometry that the animation, the strip and the HTML player share."""

import numpy as np
import pytest

import hybridgait
from hybridgait.model import ThreeLinkBiped, load_robot
from hybridgait.viz.pose import (footprints, rotation, sample_at, surface_to_world, trajectory_poses,
                                 walker_poses)

DEG = np.pi / 180


@pytest.fixture(scope="module", params=["paper-fig4", "compass-gait"])
def walk(request):
    scenario = hybridgait.scenarios.load_scenario(request.param)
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
    # the point masses in the model's order, with their names and values
    assert p.mass_names == ("stance leg", "hip", "swing leg", "torso")
    np.testing.assert_allclose(p.mass_values, [1.0, 1.0, 1.0, 4.5])
    np.testing.assert_allclose(p.mass("hip", 7), p.hip[7], atol=1e-12)
    np.testing.assert_allclose(p.mass("torso", 7), p.masses[7, 3], atol=1e-12)


def test_links_join_feet_hip_and_torso():
    """The links in the model's coordinate order: stance leg foot to hip, swing leg foot to
    hip, torso hip to its mass; a leg link belongs to the physical leg of its group."""
    rng = np.random.default_rng(1)
    model = ThreeLinkBiped(M_T=4.5, slope=-10 * DEG)
    q = rng.uniform(-1.5, 1.5, size=(20, 3))
    step = np.arange(20) // 5
    p = walker_poses(model, q, rng.uniform(-2, 2, size=20), step=step)
    assert p.links.shape == (20, 3, 2, 2) and p.groups == ("stance", "swing", "body")
    np.testing.assert_allclose(p.links[:, 0, 0], p.stance_foot, atol=1e-12)
    np.testing.assert_allclose(p.links[:, 0, 1], p.hip, atol=1e-12)
    np.testing.assert_allclose(p.links[:, 1, 0], p.swing_foot, atol=1e-12)
    np.testing.assert_allclose(p.links[:, 1, 1], p.hip, atol=1e-12)
    np.testing.assert_allclose(p.links[:, 2, 0], p.hip, atol=1e-12)
    np.testing.assert_allclose(p.links[:, 2, 1], p.masses[:, 3], atol=1e-12)
    for i in range(20):
        assert p.stance_leg[i] == step[i] % 2
        assert p.leg_of(0, i) == step[i] % 2 and p.leg_of(1, i) == 1 - step[i] % 2 and p.leg_of(2, i) is None


def test_compass_gait_poses_agree_with_its_kinematics():
    """The same geometry for a robot without a torso: two legs, a hip mass, two leg masses."""
    rng = np.random.default_rng(2)
    model = load_robot("compass-gait", slope=-3 * DEG)
    q = rng.uniform(-0.6, 0.6, size=(30, 2))
    stance_x = rng.uniform(-2, 2, size=30)
    p = walker_poses(model, q, stance_x)
    R = rotation(model.slope)
    assert p.links.shape == (30, 2, 2, 2) and p.groups == ("stance", "swing")
    assert p.mass_names == ("stance leg", "hip", "swing leg") and p.masses.shape == (30, 3, 2)
    np.testing.assert_allclose(p.mass_values, [5.0, 10.0, 5.0])
    for i in range(30):
        shift = np.array([stance_x[i], 0.0])
        np.testing.assert_allclose(p.hip[i], R @ (model.hip_position(q[i]) + shift), atol=1e-12)
        np.testing.assert_allclose(p.swing_foot[i], R @ (model.swing_foot_position(q[i]) + shift), atol=1e-12)
        np.testing.assert_allclose(p.masses[i], (model.mass_positions(q[i]) + shift) @ R.T, atol=1e-12)
        np.testing.assert_allclose(p.links[i, 0], [p.stance_foot[i], p.hip[i]], atol=1e-12)
        np.testing.assert_allclose(p.links[i, 1], [p.swing_foot[i], p.hip[i]], atol=1e-12)
        # legs of 1 m, their masses 0.5 m from the hip
        assert np.linalg.norm(p.hip[i] - p.stance_foot[i]) == pytest.approx(1.0)
        assert np.linalg.norm(p.hip[i] - p.swing_foot[i]) == pytest.approx(1.0)
        assert np.linalg.norm(p.mass("stance leg", i) - p.hip[i]) == pytest.approx(0.5)
        assert np.linalg.norm(p.mass("swing leg", i) - p.hip[i]) == pytest.approx(0.5)
        np.testing.assert_allclose(p.mass("hip", i), p.hip[i], atol=1e-12)


def test_link_geometry_in_the_world_frame():
    """Leg lengths r, torso length l, and the torso's angle from world vertical q3 - slope."""
    model = ThreeLinkBiped(r=1.0, l=0.75, slope=25 * DEG)
    q = np.array([[11.25 * DEG, -15 * DEG, 110 * DEG]])
    p = walker_poses(model, q, 0.0)
    assert np.linalg.norm(p.hip[0] - p.stance_foot[0]) == pytest.approx(1.0)
    assert np.linalg.norm(p.hip[0] - p.swing_foot[0]) == pytest.approx(1.0)
    torso = p.links[0, p.groups.index("body"), 1]
    np.testing.assert_allclose(torso, p.mass("torso", 0), atol=1e-12)
    d = torso - p.hip[0]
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
    # as high above it as the model says (for paper-fig4 the switching surface is q1 = q1_ref,
    # so the foot need not be exactly on the surface then: draw what the numbers say)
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
