"""Summaries of a sweep table: the slope range a controller holds, the extent of a basin."""

from collections import deque

import numpy as np

HOLDS = ("converged", "walked")


def _records(columns, rows):
    return [dict(zip(columns, r)) for r in rows]


def _contiguous(values, ok, around):
    """The interval of consecutive grid ``values`` (sorted) with ``ok`` that contains the value
    nearest to ``around``; ``None`` when that value is not ok."""
    values = np.asarray(values, float)
    ok = np.asarray(ok, bool)
    k = int(np.argmin(np.abs(values - around)))
    if not ok[k]:
        return None
    lo = hi = k
    while lo > 0 and ok[lo - 1]:
        lo -= 1
    while hi < len(values) - 1 and ok[hi + 1]:
        hi += 1
    return float(values[lo]), float(values[hi])


def _longest(values, ok):
    """The longest run of consecutive ok grid values, ``(lo, hi)``, or None."""
    best, start = None, None
    for k, o in enumerate(list(ok) + [False]):
        if o and start is None:
            start = k
        elif not o and start is not None:
            if best is None or k - start > best[1] - best[0] + 1:
                best = (start, k - 1)
            start = None
    return None if best is None else (float(values[best[0]]), float(values[best[1]]))


def holding_ranges(columns, rows, x_key, at_key, at_values, panel_key="controller.kind", around=0.0,
                   holds=HOLDS):
    """For each ``panel_key`` value and each ``at_values`` (nearest grid value of ``at_key``):
    ``{"at": v, "range", "around", "all", "count"}``: ``range`` the longest contiguous interval
    of ``x_key`` whose walkers hold (status in ``holds``), ``around`` the contiguous interval
    that contains ``around`` (None if the walker at ``around`` does not hold), ``all`` the
    smallest and largest ``x_key`` that hold anywhere, ``count`` how many grid values hold."""
    recs = _records(columns, rows)
    panels = sorted({r.get(panel_key) for r in recs}, key=str) if panel_key in columns else [None]
    grid_at = np.array(sorted({r[at_key] for r in recs}), float)
    out = {}
    for p in panels:
        sub = [r for r in recs if panel_key not in columns or r[panel_key] == p]
        out[p] = []
        for want in at_values:
            at = float(grid_at[np.argmin(np.abs(grid_at - want))])
            line = sorted((r for r in sub if abs(r[at_key] - at) < 1e-12), key=lambda r: r[x_key])
            xs = [r[x_key] for r in line]
            ok = [r["status"] in holds for r in line]
            good = [x for x, o in zip(xs, ok) if o]
            out[p].append({"at": at, "range": _longest(xs, ok), "around": _contiguous(xs, ok, around) if xs else None,
                           "all": (min(good), max(good)) if good else None, "count": len(good)})
    return out


def slope_edges(columns, rows, x_key, panel_key="controller.kind", around=0.0, holds=HOLDS):
    """For each ``panel_key`` value of a sweep over ``x_key`` alone (the true slope):
    ``{"around", "below", "above"}``: the contiguous interval of ``x_key`` around ``around`` whose
    walkers hold (None if the walker at ``around`` does not), and the category (``status``:
    converged, walked, or the outcome that ended the walk) of the walker just below and just
    above it (None at the grid's end): what binds at each edge."""
    recs = _records(columns, rows)
    panels = sorted({r.get(panel_key) for r in recs}, key=str) if panel_key in columns else [None]
    out = {}
    for p in panels:
        line = sorted((r for r in recs if panel_key not in columns or r[panel_key] == p), key=lambda r: r[x_key])
        xs, ok = [r[x_key] for r in line], [r["status"] in holds for r in line]
        span = _contiguous(xs, ok, around) if xs else None
        edge = {}
        if span is not None:
            lo, hi = xs.index(span[0]), xs.index(span[1])
            edge = {"below": line[lo - 1]["status"] if lo > 0 else None,
                    "above": line[hi + 1]["status"] if hi + 1 < len(line) else None}
        out[p] = {"around": span, "below": edge.get("below"), "above": edge.get("above")}
    return out


def basin_extent(columns, rows, x_key, y_key, center=(0.0, 0.0), inside=("converged",)):
    """The extent of a basin of attraction on a 2-D grid of initial-state offsets.

    Returns ``{"fraction": share of grid points inside, "box": ((xmin, xmax), (ymin, ymax)) of
    all points inside, "component_box": the same for the 4-connected set of inside points that
    contains the grid point nearest ``center`` (None if that point is outside), "component_size",
    "x_interval"/"y_interval": the contiguous interval through the centre along each axis}``.
    """
    recs = _records(columns, rows)
    xs = np.array(sorted({r[x_key] for r in recs}), float)
    ys = np.array(sorted({r[y_key] for r in recs}), float)
    grid = np.zeros((len(xs), len(ys)), bool)
    xi = {v: i for i, v in enumerate(xs)}
    yi = {v: j for j, v in enumerate(ys)}
    for r in recs:
        if r["status"] in inside:
            grid[xi[float(r[x_key])], yi[float(r[y_key])]] = True
    out = {"fraction": float(grid.mean()) if grid.size else 0.0, "box": None, "component_box": None,
           "component_size": 0, "x_interval": None, "y_interval": None}
    if grid.any():
        I, J = np.nonzero(grid)
        out["box"] = ((float(xs[I.min()]), float(xs[I.max()])), (float(ys[J.min()]), float(ys[J.max()])))
    ci, cj = int(np.argmin(np.abs(xs - center[0]))), int(np.argmin(np.abs(ys - center[1])))
    if grid[ci, cj]:
        seen = np.zeros_like(grid)
        seen[ci, cj] = True
        todo = deque([(ci, cj)])
        while todo:
            i, j = todo.popleft()
            for a, b in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
                if 0 <= a < len(xs) and 0 <= b < len(ys) and grid[a, b] and not seen[a, b]:
                    seen[a, b] = True
                    todo.append((a, b))
        I, J = np.nonzero(seen)
        out["component_size"] = int(seen.sum())
        out["component_box"] = ((float(xs[I.min()]), float(xs[I.max()])), (float(ys[J.min()]), float(ys[J.max()])))
        out["x_interval"] = _contiguous(xs, grid[:, cj], center[0])
        out["y_interval"] = _contiguous(ys, grid[ci, :], center[1])
    return out
