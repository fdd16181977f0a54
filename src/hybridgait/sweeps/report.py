"""What a finished (or partial) sweep says: maps written beside its table and a summary.

The headline of a slope sweep is the range of true slopes each controller holds (walks all
its steps, converged or not) around the slope it assumes, at nominal parameters and at the
smallest and largest multipliers of the swept parameter (50% error either way for the
built-in sweeps). The headline
of a basin sweep is the basin's extent around the settled gait.
"""

import json
from pathlib import Path

from .analysis import basin_extent, holding_ranges
from .spec import SweepSpec, load_sweep
from .store import read_meta, read_table


def summarize(spec, out):
    """A JSON-ready summary of the table in ``out``: counts per status and outcome, and the
    headline (``holding`` ranges for slope sweeps, ``basin`` extents for basin sweeps)."""
    if not isinstance(spec, SweepSpec):
        spec = load_sweep(spec)
    columns, rows = read_table(out)
    meta = read_meta(out)
    recs = [dict(zip(columns, r)) for r in rows]
    summary = {"name": spec.name, "samples": len(spec), "rows": len(rows), "steps": spec.steps,
               "spec_hash": spec.spec_hash, "status": {}, "outcome": {}}
    for r in recs:
        summary["status"][r["status"]] = summary["status"].get(r["status"], 0) + 1
        summary["outcome"][r["outcome"]] = summary["outcome"].get(r["outcome"], 0) + 1
    x, y, panel = spec.map_axes()
    if x == "plant.slope_deg" and y and y.startswith("plant.scale.") and rows:
        around = spec.fixed.get("controller.slope_deg", spec.scenario["controller.slope_deg"])
        ys = sorted({r[y] for r in recs})
        at = sorted({ys[0], 1.0, ys[-1]})       # the extremes (50% error both ways for 0.5-1.5) and nominal
        summary["holding"] = {
            "slope_key": x, "parameter": y, "assumed_slope_deg": around,
            "panels": {str(k): v for k, v in holding_ranges(columns, rows, x, y, at, panel_key=panel or "",
                                                            around=around).items()}}
    if spec.basin is not None and x and y and rows:
        groups = {None: rows} if panel is None else {}
        if panel is not None:
            k = columns.index(panel)
            for r in rows:
                groups.setdefault(r[k], []).append(r)
        summary["basin"] = {"x": x, "y": y, "center": json.loads(meta["basin_center"]) if "basin_center" in meta else None,
                            "panels": {str(k): basin_extent(columns, v, x, y) for k, v in groups.items()},
                            "held": {str(k): basin_extent(columns, v, x, y, inside=("converged", "walked"))
                                     for k, v in groups.items()}}
    return summary


def write_figures(spec, out):
    """Outcome and metric maps (and the basin plot for basin sweeps) into ``out``; their paths."""
    from ..viz import sweep_figures as sf

    if not isinstance(spec, SweepSpec):
        spec = load_sweep(spec)
    out = Path(out)
    columns, rows = read_table(out)
    x, y, panel = spec.map_axes()
    if not rows or x is None or y is None:
        return []
    title = f"{spec.name}: {len(rows)} of {len(spec)} walkers, {spec.steps} steps"
    paths = [sf.outcome_map(columns, rows, x, y, panel, out / "outcome_map.png", title)]
    for metric in sf.METRICS:
        paths.append(sf.metric_map(columns, rows, x, y, metric, panel, out / f"{metric}_map.png", title))
    if spec.basin is not None:
        extent = summarize(spec, out)["basin"]["panels"]
        extent = {(None if k == "None" else k): v for k, v in extent.items()}
        paths.append(sf.basin_plot(columns, rows, x, y, extent if panel else extent[None], panel,
                                   out / "basin.png", title))
    return paths
