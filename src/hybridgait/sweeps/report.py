"""What a finished (or partial) sweep says: maps written beside its table and a summary.

The headline of a slope sweep is the range of true slopes each controller holds (walks all
its steps, converged or not) around the slope it assumes, at nominal parameters and at the
smallest and largest multipliers of the swept parameter (50% error either way for the
built-in sweeps); over the slope alone, that range and what ends the walks just beyond each of
its ends. The headline of a basin sweep is the basin's extent around the gait. Both
read the table grouped into cells of the pictures' axes (``store.read_cells``): where a cell
holds several samples (random draws, further axes) it counts as its most frequent category.
"""

import json
from pathlib import Path

from .analysis import basin_extent, holding_ranges, slope_edges
from .spec import OFFSET_KEYS, SweepSpec, load_sweep
from .store import count_by, read_cells, read_meta


def _cell_table(out, keys):
    """``(columns, rows)``: one row per cell of ``keys``, its ``status`` the cell's category."""
    cells = read_cells(out, keys)
    return list(keys) + ["status"], [(*k, c) for k, c in zip(cells["keys"], cells["category"])]


def _offset_axes(spec):
    """The grid axes of single-coordinate initial-state offsets: a basin's coordinates."""
    return [a.key for a in spec.axes if a.key in OFFSET_KEYS]


def summarize(spec, out):
    """A JSON-ready summary of the table in ``out``: counts per status and outcome, and the
    headline (``holding`` ranges for slope sweeps, ``basin`` extents for basin sweeps)."""
    if not isinstance(spec, SweepSpec):
        spec = load_sweep(spec, max_walkers=None)
    meta = read_meta(out)
    status = count_by(out, "status")
    rows = sum(status.values())
    summary = {"name": spec.name, "samples": len(spec), "rows": rows, "steps": spec.steps,
               "spec_hash": spec.spec_hash, "status": status, "outcome": count_by(out, "outcome")}
    x, y, panel = spec.map_axes()
    keys = [k for k in (x, y, panel) if k is not None]
    if x == "terrain.slope_deg" and y and y.startswith("plant.scale.") and rows:
        columns, cells = _cell_table(out, keys)
        around = spec.fixed.get("controller.slope_deg", spec.scenario["controller.slope_deg"])
        ys = sorted({r[1] for r in cells})
        at = sorted({ys[0], 1.0, ys[-1]})       # the extremes (50% error both ways for 0.5-1.5) and nominal
        summary["holding"] = {
            "slope_key": x, "parameter": y, "assumed_slope_deg": around,
            "panels": {str(k): v for k, v in holding_ranges(columns, cells, x, y, at, panel_key=panel or "",
                                                            around=around).items()}}
    if x == "terrain.slope_deg" and y is None and rows:     # the slope alone: each controller's range, its edges
        columns, cells = _cell_table(out, keys)
        around = spec.fixed.get("controller.slope_deg", spec.scenario["controller.slope_deg"])
        summary["holding"] = {"slope_key": x, "assumed_slope_deg": around,
                              "panels": {str(k): v for k, v in slope_edges(columns, cells, x, panel_key=panel or "",
                                                                           around=around).items()}}
    if spec.basin is not None and x and y and rows:
        columns, cells = _cell_table(out, keys)
        groups = {None: cells} if panel is None else {}
        if panel is not None:
            for r in cells:
                groups.setdefault(r[2], []).append(r)
        summary["basin"] = {"x": x, "y": y, "center": json.loads(meta["basin_center"]) if "basin_center" in meta else None,
                            "panels": {str(k): basin_extent(columns, v, x, y) for k, v in groups.items()},
                            "held": {str(k): basin_extent(columns, v, x, y, inside=("converged", "walked"))
                                     for k, v in groups.items()}}
        if "basin_ball" in meta:
            ball = json.loads(meta["basin_ball"])
            summary["basin"]["ball"] = {k: ball[k] for k in ("radius", "rate", "bound", "worst", "samples")}
    return summary


def write_figures(spec, out):
    """Outcome and metric maps (and the basin plots for basin sweeps) into ``out``; their paths."""
    from ..viz import sweep_figures as sf

    if not isinstance(spec, SweepSpec):
        spec = load_sweep(spec, max_walkers=None)
    out = Path(out)
    x, y, panel = spec.map_axes()
    rows = sum(count_by(out, "status").values())
    if not rows or x is None or y is None:
        return []
    title = f"{spec.name}: {rows} of {len(spec)} walkers, {spec.steps} steps"
    paths = [sf.outcome_map(out, x, y, panel, out / "outcome_map.png", title)]
    for metric in sf.METRICS:
        paths.append(sf.metric_map(out, x, y, metric, panel, out / f"{metric}_map.png", title))
    if spec.basin is not None:
        extent = summarize(spec, out)["basin"]["panels"]
        extent = {(None if k == "None" else k): v for k, v in extent.items()}
        paths.append(sf.basin_plot(out, x, y, extent if panel else extent[None], panel, out / "basin.png", title))
        offsets = _offset_axes(spec)
        if len(offsets) >= 3:
            paths.append(sf.basin_pairs(out, offsets, out / "basin_pairs.png", title))
    return paths
