"""``hybridgait animate``, ``hybridgait report`` and ``hybridgait simulate --out`` (figures and
data: the step table, the trajectory with the stance foot's force) from the command line."""

import csv
import subprocess
import sys

import numpy as np
import pytest

import hybridgait
from hybridgait.viz.animation import ffmpeg_available
from hybridgait.viz.export import write_walk


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "hybridgait", *args], capture_output=True, text=True, cwd=cwd)


def test_animate_gif(tmp_path):
    out = tmp_path / "walk.gif"
    p = run("animate", "paper-fig4", "--steps", "2", "--fps", "10", "--out", str(out))
    assert p.returncode == 0, p.stderr
    assert out.read_bytes()[:6] == b"GIF89a" and f"wrote {out}" in p.stdout
    assert (tmp_path / "walk.mp4").exists() == ffmpeg_available()


def test_animate_no_mp4(tmp_path):
    p = run("animate", "paper-fig4", "--steps", "1", "--fps", "10", "--no-mp4", "--out", str(tmp_path / "w.gif"))
    assert p.returncode == 0, p.stderr
    assert not (tmp_path / "w.mp4").exists()


@pytest.mark.parametrize("ext", ["png", "svg", "pdf"])
def test_strip(tmp_path, ext):
    out = tmp_path / f"strip.{ext}"
    p = run("animate", "paper-fig4", "--steps", "3", "--strip", "--strip-steps", "2:3", "--out", str(out))
    assert p.returncode == 0, p.stderr
    assert out.stat().st_size > 1000


def test_report(tmp_path):
    out = tmp_path / "walk.html"
    p = run("report", "paper-fig4", "--steps", "2", "--set", "terrain.slope_deg=20", "--out", str(out))
    assert p.returncode == 0, p.stderr
    html = out.read_text()
    assert "<canvas" in html and "terrain.slope_deg" in html and "20.0" in html


def test_animate_strip_and_report_of_the_compass_gait(tmp_path):
    """The passive two-link walker through the same commands: a GIF, a strip, a page."""
    gif = tmp_path / "cg.gif"
    p = run("animate", "compass-gait", "--steps", "2", "--fps", "10", "--no-mp4", "--out", str(gif))
    assert p.returncode == 0, p.stderr
    assert gif.read_bytes()[:6] == b"GIF89a" and f"wrote {gif}" in p.stdout
    strip = tmp_path / "cg.svg"
    p = run("animate", "compass-gait", "--steps", "2", "--strip", "--out", str(strip))
    assert p.returncode == 0, p.stderr
    assert strip.read_bytes().startswith(b"<?xml") and strip.stat().st_size > 1000
    page = tmp_path / "cg.html"
    p = run("report", "compass-gait", "--steps", "2", "--set", "terrain.slope_deg=-4", "--out", str(page))
    assert p.returncode == 0, p.stderr
    html = page.read_text()
    assert "<canvas" in html and "compass-gait" in html and '"slopeDeg":-4.0' in html


@pytest.mark.parametrize("args", [
    ("animate", "paper-fig4", "--out", "walk.avi"),
    ("animate", "paper-fig4", "--strip", "--out", "strip.gif"),
    ("animate", "paper-fig4", "--strip", "--strip-steps", "5:9", "--steps", "3", "--out", "s.png"),
    ("animate", "paper-fig4", "--strip", "--strip-steps", "x", "--steps", "2", "--out", "s.png"),
    ("animate", "no-such-walker"),
    ("report", "paper-fig4", "--steps", "0"),
    ("report", "compass-gait", "--set", "robot.M_T=2"),
    ("animate", "compass-gait", "--set", "initial.q_deg=[15.0, -15.0, 100.0]"),
])
def test_refusals_are_one_line_exit_2(tmp_path, args):
    p = run(*args, cwd=tmp_path)
    assert p.returncode == 2 and "Traceback" not in p.stderr, p.stderr
    assert len(p.stderr.strip().splitlines()) == 1


OLD_COLUMNS = (["index", "step_time", "t_impact"]
               + [f"{c}{i}_{when}" for when in ("pre", "post") for c in ("q", "dq") for i in (1, 2, 3)]
               + ["impulse_t", "impulse_n", "q_e1", "q_e2", "dq_e1", "dq_e2", "peak_u1", "peak_u2",
                  "min_swing_foot_height", "step_length"])
FORCE_COLUMNS = ["stance_force_min_normal", "stance_force_max_normal", "stance_force_max_friction_ratio"]


def read_steps(path):
    with path.open(newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], [dict(zip(rows[0], row)) for row in rows[1:]], rows


def test_simulate_out_writes_the_stance_force_and_actuator_peaks(tmp_path):
    out = tmp_path / "walk"
    p = run("simulate", "grizzle2001", "--steps", "3", "--set", "limits.profile=realistic", "--out", str(out))
    assert p.returncode == 0, p.stderr
    for name in ("steps.csv", "result.json", "trajectory.npz", "step_time.png", "phase_portrait.png",
                 "stance_force.png", "outputs.png"):
        assert f"wrote {out / name}" in p.stdout and (out / name).stat().st_size > 0
    assert (out / "stance_force.png").read_bytes()[:4] == b"\x89PNG"
    scenario = hybridgait.scenarios.load_scenario("grizzle2001").with_overrides({"limits.profile": "realistic"})
    result = hybridgait.simulate(scenario, steps=3, trajectory=True)
    header, steps, rows = read_steps(out / "steps.csv")
    # the old columns first, in their order; the new ones after them
    assert header == OLD_COLUMNS + FORCE_COLUMNS + ["peak_power1", "peak_power2", "peak_speed1", "peak_speed2"]
    assert len(steps) == 3 and all(len(row) == len(header) for row in rows)
    for row, s in zip(steps, result.steps):
        assert float(row["step_time"]) == pytest.approx(s.step_time, rel=1e-9)
        assert float(row["peak_u2"]) == pytest.approx(s.peak_torque[1], rel=1e-9)
        assert float(row["step_length"]) == pytest.approx(s.step_length, rel=1e-9)
        assert [float(row[c]) for c in FORCE_COLUMNS] == pytest.approx(list(s.stance_force), rel=1e-9)
        assert [float(row[f"peak_power{i}"]) for i in (1, 2)] == pytest.approx(list(s.peak_power), rel=1e-9)
        assert [float(row[f"peak_speed{i}"]) for i in (1, 2)] == pytest.approx(list(s.peak_speed), rel=1e-9)
    first = steps[0]
    assert float(first["stance_force_min_normal"]) > 100 and 0 < float(first["stance_force_max_friction_ratio"]) < 0.6
    with np.load(out / "trajectory.npz") as npz:
        assert {"t", "q", "dq", "u", "step", "stance_x", "force_t", "force_n"} <= set(npz.files)
        np.testing.assert_allclose(npz["force_t"], result.trajectory.force[:, 0], rtol=1e-9)
        np.testing.assert_allclose(npz["force_n"], result.trajectory.force[:, 1], rtol=1e-9)
        assert npz["force_n"].shape == npz["t"].shape


def test_write_walk_of_a_passive_walker(tmp_path):
    """No motors, no outputs: no peak power or speed columns, but the stance force is there."""
    scenario = hybridgait.scenarios.load_scenario("compass-gait")
    result = hybridgait.simulate(scenario, steps=2, trajectory=True)
    paths = write_walk(result, scenario, tmp_path)
    assert {p.name for p in paths} == {"steps.csv", "result.json", "trajectory.npz", "step_time.png",
                                       "phase_portrait.png", "stance_force.png"}
    header, steps, _ = read_steps(tmp_path / "steps.csv")
    assert header[-5:] == ["min_swing_foot_height", "step_length"] + FORCE_COLUMNS
    assert not [c for c in header if c.startswith(("peak_u", "peak_power", "peak_speed", "q_e"))]
    for row, s in zip(steps, result.steps):
        assert float(row["stance_force_min_normal"]) == pytest.approx(s.stance_force[0], rel=1e-12)
        assert float(row["stance_force_max_normal"]) == pytest.approx(s.stance_force[1], rel=1e-12)
    with np.load(tmp_path / "trajectory.npz") as npz:
        np.testing.assert_array_equal(np.column_stack([npz["force_t"], npz["force_n"]]), result.trajectory.force)
