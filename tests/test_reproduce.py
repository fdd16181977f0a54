"""``reproduce`` reuses the data of finished parts (an interrupted run loses nothing) and turns
them into the report and the figures. The cached data here is from a small real run."""

import shutil
from pathlib import Path

import pytest

from hybridgait.analysis import reproduce as rp

DATA = Path(__file__).parent / "data" / "reproduce-small"


@pytest.mark.parametrize("key", ["pre_impact_dq1", "pre_impact_dtheta"])
def test_cached_parts_are_reused_and_the_report_written(tmp_path, monkeypatch, key):
    """With the HZD fixed point cached as before v0.2 (``pre_impact_dq1``) or as now."""
    shutil.copytree(DATA, tmp_path / "data")
    for path in (tmp_path / "data").glob("*.json"):
        path.write_text(path.read_text().replace('"pre_impact_dq1"', f'"{key}"'))

    def refuse(ctx, *args):
        raise AssertionError("a cached part was recomputed")
    monkeypatch.setattr(rp, "part_list", lambda: [(name, refuse) for name, _ in _names()])
    messages = []
    report = rp.reproduce(tmp_path, progress=messages.append, jobs=1)
    text = report.read_text()
    assert "| claim | paper | ours | command | verdict |" in text
    assert "26.74 deg" in text                      # lambda_max
    assert "HZD fixed point: pre-impact dq1 1.1662 rad/s" in text   # the cached HZD fixed point
    assert text.count("\n| ") >= 14                 # one row per claim
    for name in ("fig2", "fig3", "fig4", "fig5", "fig6", "slope-ranges", "restricted-map"):
        assert (tmp_path / "figures" / f"{name}.png").stat().st_size > 1000
        assert f"figures/{name}.png" in text
    assert any("cached" in m for m in messages)


_original_part_list = rp.part_list


def _names():
    return _original_part_list()


@pytest.mark.slow
def test_a_tiny_reproduction_runs_every_part_from_nothing(tmp_path):
    """Every part computed (no cache), on the smallest inputs the command takes; then a rerun
    computes nothing."""
    from hybridgait.cli import main

    args = ["reproduce", "--out", str(tmp_path), "--monte-carlo", "2", "--slope-min", "24", "--slope-max", "26",
            "--fig2-steps", "2", "--jobs", "1"]
    assert main(args) == 0
    text = (tmp_path / "REPRODUCTION.md").read_text()
    assert "| claim | paper | ours | command | verdict |" in text and "26.74 deg" in text
    parts = sorted(p.name for p in (tmp_path / "data").glob("*.json"))
    assert len(parts) == len(rp.part_list())
    stamps = {p: (tmp_path / "data" / p).stat().st_mtime_ns for p in parts}
    assert main(args) == 0
    assert {p: (tmp_path / "data" / p).stat().st_mtime_ns for p in parts} == stamps
