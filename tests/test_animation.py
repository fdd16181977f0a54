"""The animation draws the walker's pose: its artists carry the pose's coordinates (one line
per link, one marker per point mass), the masses appear at the pixels where the pose puts them
in their colours, and the GIF's frames show the walker at the frame's time. Both a three-link
walker with a torso and the two-link compass gait."""

import numpy as np
import pytest
from matplotlib.colors import to_rgb

import hybridgait
from hybridgait.viz import style
from hybridgait.viz.animation import IMPACT_FLASH, WalkScene, ffmpeg_available, frame_times, write_animation
from hybridgait.viz.pose import labelled_masses, sample_at, trajectory_poses

# the masses with a label (drawn in the body colour): the hip's and the bodies'
LABELLED = {"paper-fig4": ("hip", "torso"), "compass-gait": ("hip",)}


@pytest.fixture(scope="module", params=["paper-fig4", "compass-gait"])
def walk(request):
    scenario = hybridgait.scenarios.load_scenario(request.param)
    return scenario, scenario.plant_model(), hybridgait.simulate(scenario, steps=4)


@pytest.fixture(scope="module")
def scene(walk):
    _, model, result = walk
    s = WalkScene(result, model, title="test")
    yield s
    s.close()


def mass_colors(model):
    """(index, colour) of every point mass: the body colour for the labelled ones."""
    labelled = labelled_masses(model)
    return [(k, style.BODY_MASS_COLOR if k in labelled else style.LEG_MASS_COLOR)
            for k in range(len(model.masses))]


def color_at(image, col_row, radius=1):
    c, r = int(round(col_row[0])), int(round(col_row[1]))
    return image[r - radius: r + radius + 1, c - radius: c + radius + 1].reshape(-1, 3).mean(axis=0) / 255.0


def known_times(result):
    t0 = result.steps[0].t_impact
    return [0.0, 0.5 * (t0 + result.steps[1].t_impact), result.steps[1].t_impact + 0.02, result.trajectory.t[-1]]


def test_labelled_masses_are_the_hip_and_the_bodies(walk, scene):
    scenario, model, _ = walk
    names = scene.poses.mass_names
    assert tuple(names[k] for k in labelled_masses(model)) == LABELLED[scenario.name]
    assert sorted(scene.mass_labels) == labelled_masses(model)
    for k, text in scene.mass_labels.items():
        assert text.get_text() == f"{names[k]} {model.masses[k]:.3g} kg"


def test_artists_carry_the_pose(walk, scene):
    _, model, result = walk
    poses = trajectory_poses(model, result.trajectory)
    assert len(scene.links) == len(model.links) and len(scene.masses) == len(model.masses)
    for t in known_times(result):
        i = scene.draw(t)
        assert i == sample_at(result.trajectory.t, t)
        for k, artist in enumerate(scene.links):
            np.testing.assert_allclose(np.column_stack(artist.get_data()), poses.links[i, k])
            # the physical legs keep their colours across the relabelling
            leg = poses.leg_of(k, i)
            want = style.TORSO_COLOR if leg is None else style.LEG_COLORS[leg]
            assert to_rgb(artist.get_color()) == to_rgb(want)
        stance = poses.groups.index("stance")
        assert to_rgb(scene.links[stance].get_color()) == to_rgb(style.LEG_COLORS[result.trajectory.step[i] % 2])
        for k, artist in enumerate(scene.masses):
            np.testing.assert_allclose(np.column_stack(artist.get_data())[0], poses.masses[i, k])
        for k, text in scene.mass_labels.items():   # each label beside its mass
            assert np.linalg.norm(np.subtract(text.get_position(), poses.masses[i, k])) < 0.15
        assert f"step {result.trajectory.step[i] + 1:2d} / 4" in scene.clock.get_text()
        assert f"t = {result.trajectory.t[i]:5.2f} s" in scene.clock.get_text()
        # footprints: the first stance foot and one per impact so far
        impacts = sum(s.t_impact <= result.trajectory.t[i] for s in result.steps)
        assert len(scene.footprints.get_offsets()) == impacts + 1


def test_masses_are_drawn_where_the_pose_puts_them(walk, scene):
    _, model, result = walk
    poses = trajectory_poses(model, result.trajectory)
    for t in known_times(result):
        i = scene.draw(t)
        image = scene.frame()
        for k, color in mass_colors(model):
            np.testing.assert_allclose(color_at(image, scene.pixel(poses.masses[i, k])), to_rgb(color), atol=0.03,
                                       err_msg=poses.mass_names[k])
        # the view follows the walker: the hip stays at the same place in the frame
        col, row = scene.pixel(poses.hip[i])
        assert col == pytest.approx(image.shape[1] / 2, abs=1) and row == pytest.approx(0.38 * image.shape[0], abs=1)


def test_impact_marker_after_each_impact_only(walk, scene):
    """After impact k its marker, until ``IMPACT_FLASH`` later; just before an impact, the marker of
    the one before where that came less than ``IMPACT_FLASH`` earlier, else none (steps within a
    sample of the boundary are not asked)."""
    _, _, result = walk
    dt = np.diff(result.trajectory.t).max()
    asked = 0
    for s in result.steps[:-1]:
        scene.draw(s.t_impact + 0.01)
        assert len(scene.impact.get_xdata()) == 1 and scene.impact_text.get_text() == f"impact {s.index + 1}"
        since = s.step_time - 0.01              # from the impact before (or the start) to just before this one
        if abs(since - IMPACT_FLASH) > 2 * dt:
            scene.draw(s.t_impact - 0.01)
            if s.index > 0 and since < IMPACT_FLASH:
                assert scene.impact_text.get_text() == f"impact {s.index}"
            else:
                assert len(scene.impact.get_xdata()) == 0 and scene.impact_text.get_text() == ""
            asked += 1
        scene.draw(s.t_impact + IMPACT_FLASH + 0.01)  # the marker has gone
        assert len(scene.impact.get_xdata()) == 0 and scene.impact_text.get_text() == ""
    assert asked >= 1


def test_gif_frames_show_the_walker_at_their_times(walk, tmp_path):
    from PIL import Image

    _, model, result = walk
    fps = 20.0
    paths = write_animation(result, model, tmp_path / "walk.gif", fps=fps, mp4=False)
    assert paths == [tmp_path / "walk.gif"]
    times = frame_times(result, fps)
    poses = trajectory_poses(model, result.trajectory)
    probe = WalkScene(result, model)  # the same layout, to map world points to pixels
    with Image.open(paths[0]) as gif:
        assert gif.n_frames == len(times)
        assert gif.size == tuple(probe.fig.canvas.get_width_height())
        assert gif.info["duration"] == 50
        gif.seek(len(times) - 1)
        assert gif.info["duration"] > 500  # the last frame is held
        for k in (0, len(times) // 3, 2 * len(times) // 3, len(times) - 1):
            gif.seek(k)
            frame = np.asarray(gif.convert("RGB"))
            i = probe.draw(times[k])
            for mass, color in mass_colors(model):
                np.testing.assert_allclose(color_at(frame, probe.pixel(poses.masses[i, mass])), to_rgb(color),
                                           atol=0.06)
            # and at the world point where the top labelled mass (the torso's, the compass gait's
            # hip) was a second earlier there is none
            top = labelled_masses(model)[-1]
            j = sample_at(poses.t, times[k] - 1.0)
            if np.linalg.norm(poses.masses[j, top] - poses.masses[i, top]) > 0.2:
                away = color_at(frame, probe.pixel(poses.masses[j, top]))
                assert np.abs(away - to_rgb(style.BODY_MASS_COLOR)).max() > 0.2
    probe.close()


@pytest.mark.skipif(not ffmpeg_available(), reason="ffmpeg is not installed")
def test_mp4_beside_the_gif_when_ffmpeg_is_present(walk, tmp_path):
    _, model, result = walk
    paths = write_animation(result, model, tmp_path / "walk.gif", fps=10)
    assert [p.suffix for p in paths] == [".gif", ".mp4"]
    head = paths[1].read_bytes()[:12]
    assert head[4:8] == b"ftyp"
