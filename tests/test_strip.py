"""Snapshot strips: the poses drawn are the pose function's, in PNG, SVG and PDF."""

import numpy as np
import pytest

import hybridgait
from hybridgait.viz.pose import trajectory_poses
from hybridgait.viz.strip import strip_figure, strip_samples, write_strip

MAGIC = {".png": b"\x89PNG", ".svg": b"<?xml", ".pdf": b"%PDF"}


@pytest.fixture(scope="module", params=["paper-fig4", "compass-gait"])
def walk(request):
    scenario = hybridgait.scenarios.load_scenario(request.param)
    return scenario.plant_model(), hybridgait.simulate(scenario, steps=3)


def test_samples_cover_the_steps_and_end_before_the_impact(walk):
    _, result = walk
    idx = strip_samples(result, 2, 3, per_step=5)
    assert len(idx) == 11 and np.all(np.diff(idx) > 0)
    assert set(result.trajectory.step[idx]) == {1, 2}
    assert result.trajectory.t[idx[-1]] == pytest.approx(result.steps[2].t_impact)
    with pytest.raises(ValueError):
        strip_samples(result, 3, 4)


def test_the_strip_draws_the_poses(walk):
    import matplotlib.pyplot as plt

    model, result = walk
    fig, idx = strip_figure(result, model, 1, 2, per_step=3)
    poses = trajectory_poses(model, result.trajectory)
    lines = [np.column_stack(l.get_data()) for l in fig.axes[0].lines if len(l.get_xdata()) == 2]
    assert poses.links.shape[1] == len(model.links)
    for i in idx:
        for link in poses.links[i]:
            assert any(l.shape == link.shape and np.allclose(l, link) for l in lines)
    # and nothing else of two points but the ground line and the walker's links
    assert len(lines) == 1 + len(idx) * len(model.links)
    plt.close(fig)


@pytest.mark.parametrize("ext", [".png", ".svg", ".pdf"])
def test_formats(walk, tmp_path, ext):
    model, result = walk
    out = write_strip(result, model, tmp_path / f"strip{ext}", 1, 2)
    assert out.read_bytes().startswith(MAGIC[ext])


def test_unknown_format(walk, tmp_path):
    model, result = walk
    with pytest.raises(ValueError):
        write_strip(result, model, tmp_path / "strip.jpg")
