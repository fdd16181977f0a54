"""``hybridgait animate`` and ``hybridgait report`` from the command line."""

import subprocess
import sys

import pytest

from hybridgait.viz.animation import ffmpeg_available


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
    p = run("report", "paper-fig4", "--steps", "2", "--set", "plant.slope_deg=20", "--out", str(out))
    assert p.returncode == 0, p.stderr
    html = out.read_text()
    assert "<canvas" in html and "plant.slope_deg" in html and "20.0" in html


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
    p = run("report", "compass-gait", "--steps", "2", "--set", "plant.slope_deg=-4", "--out", str(page))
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
