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
