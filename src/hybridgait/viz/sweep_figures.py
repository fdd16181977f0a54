"""Pictures of a sweep: outcome maps over two axes (one panel per controller), metric maps,
and basin plots. Degrees and the scenario keys label the axes."""

from collections import Counter

import numpy as np

from ..outcomes import LABELS

ORDER = ["converged", "walked"] + [o for o in LABELS if o != "completed"] + ["invalid_scenario"]
COLORS = {"converged": "#1a9850", "walked": "#a6d96a", "fell": "#d73027", "no_impact": "#fdae61",
          "negative_normal_impulse": "#f46d43", "foot_slips": "#fee08b", "stance_foot_stays": "#c51b7d",
          "non_finite_state": "#542788", "step_size_underflow": "#8073ac", "torque_limit_exceeded": "#4575b4",
          "speed_limit_exceeded": "#74add1", "stance_foot_lifts": "#8c510a", "stance_foot_slips": "#dfc27d",
          "swing_foot_scuffs": "#01665e", "invalid_scenario": "#bdbdbd"}


def label(rec):
    """The category a sample is drawn in: its status if it walked, else how it failed."""
    return rec["status"] if rec["status"] in ("converged", "walked") else rec["outcome"]


def _grid(recs, x, y, value):
    """Cells of the (x, y) grid; several samples per cell (further axes) are combined by ``value``."""
    xs = np.array(sorted({r[x] for r in recs}), float)
    ys = np.array(sorted({r[y] for r in recs}), float)
    cells = {}
    for r in recs:
        cells.setdefault((r[x], r[y]), []).append(r)
    Z = np.full((len(ys), len(xs)), np.nan)
    xi = {v: i for i, v in enumerate(xs)}
    yi = {v: j for j, v in enumerate(ys)}
    for (a, b), rs in cells.items():
        Z[yi[b], xi[a]] = value(rs)
    return xs, ys, Z


def _edges(v):
    if len(v) == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate(([2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]))


def _panels(recs, panel):
    if panel is None:
        return [(None, recs)]
    keys = list(dict.fromkeys(r[panel] for r in recs))
    return [(k, [r for r in recs if r[panel] == k]) for k in keys]


def _figure(n):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, n, figsize=(4.6 * n + 2.4, 4.2), squeeze=False, sharey=True)
    return plt, fig, axes[0]


def outcome_map(columns, rows, x, y, panel=None, path=None, title="", marks=()):
    """Categorical map of the outcome (converged, walked, or how it failed) over ``x`` and ``y``,
    one panel per value of ``panel``; the most frequent outcome where a cell holds several
    samples. ``marks``: ``(x, y, text)`` points drawn on every panel."""
    from matplotlib.colors import ListedColormap

    recs = [dict(zip(columns, r)) for r in rows]
    present = [c for c in ORDER if any(label(r) == c for r in recs)]
    code = {c: i for i, c in enumerate(present)}
    cmap = ListedColormap([COLORS.get(c, "#000000") for c in present] or ["#ffffff"])
    groups = _panels(recs, panel)
    plt, fig, axes = _figure(len(groups))
    for ax, (name, sub) in zip(axes, groups):
        xs, ys, Z = _grid(sub, x, y, lambda rs: code[Counter(label(r) for r in rs).most_common(1)[0][0]])
        ax.pcolormesh(_edges(xs), _edges(ys), Z, cmap=cmap, vmin=-0.5, vmax=max(len(present), 1) - 0.5)
        for mx, my, text in marks:
            ax.plot([mx], [my], "k+", ms=12, mew=2)
            if text:
                ax.annotate(text, (mx, my), textcoords="offset points", xytext=(6, 6), fontsize=8)
        ax.set_title(str(name) if name is not None else "")
        ax.set_xlabel(x)
    return _finish_outcome_figure(fig, axes, present, y, title, path)


def metric_map(columns, rows, x, y, metric, panel=None, path=None, title=""):
    """Heat map of a numeric column (mean over the samples of a cell), one panel per ``panel``."""
    recs = [dict(zip(columns, r)) for r in rows]
    groups = _panels(recs, panel)
    vals = [r[metric] for r in recs if r[metric] is not None]
    vmin, vmax = (min(vals), max(vals)) if vals else (0, 1)
    plt, fig, axes = _figure(len(groups))
    mesh = None
    for ax, (name, sub) in zip(axes, groups):
        def mean(rs):
            v = [r[metric] for r in rs if r[metric] is not None]
            return float(np.mean(v)) if v else np.nan
        xs, ys, Z = _grid(sub, x, y, mean)
        mesh = ax.pcolormesh(_edges(xs), _edges(ys), Z, cmap="viridis", vmin=vmin, vmax=vmax)
        ax.set_title(str(name) if name is not None else "")
        ax.set_xlabel(x)
    axes[0].set_ylabel(y)
    fig.subplots_adjust(right=1 - 1.3 / fig.get_figwidth(), wspace=0.08)
    cax = fig.add_axes([1 - 1.1 / fig.get_figwidth(), 0.15, 0.15 / fig.get_figwidth(), 0.7])
    fig.colorbar(mesh, cax=cax, label=metric)
    fig.suptitle(title)
    if path is not None:
        fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def basin_plot(columns, rows, x, y, extent, panel=None, path=None, title="", center=(0.0, 0.0)):
    """A basin of attraction: the outcome map over two initial-state offsets, the centre (the
    settled gait) marked, and the box of the connected basin around it drawn."""
    from matplotlib.patches import Rectangle

    recs = [dict(zip(columns, r)) for r in rows]
    groups = _panels(recs, panel)
    from matplotlib.colors import ListedColormap

    present = [c for c in ORDER if any(label(r) == c for r in recs)]
    code = {c: i for i, c in enumerate(present)}
    cmap = ListedColormap([COLORS.get(c, "#000000") for c in present])
    plt_, fig, axes = _figure(len(groups))
    for ax, (name, sub) in zip(axes, groups):
        xs, ys, Z = _grid(sub, x, y, lambda rs: code[Counter(label(r) for r in rs).most_common(1)[0][0]])
        ax.pcolormesh(_edges(xs), _edges(ys), Z, cmap=cmap, vmin=-0.5, vmax=len(present) - 0.5)
        ax.plot([center[0]], [center[1]], "k+", ms=14, mew=2)
        ext = extent.get(name) if isinstance(extent, dict) and name in extent else extent
        box = ext.get("component_box") if isinstance(ext, dict) else None
        if box:
            (x0, x1), (y0, y1) = box
            ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ec="k", ls="--", lw=1.2))
            ax.set_title(f"{name if name is not None else ''}  basin {ext['fraction']:.0%} of grid")
        else:
            ax.set_title(f"{name if name is not None else ''}  centre not in basin")
        ax.set_xlabel(x)
    return _finish_outcome_figure(fig, axes, present, y, title, path)


def _finish_outcome_figure(fig, axes, present, y, title, path):
    """The outcome legend, title and layout shared by the outcome and basin maps; save and close."""
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    axes[0].set_ylabel(y)
    fig.legend(handles=[Patch(color=COLORS.get(c, "#000"), label=c) for c in present], loc="center right",
               fontsize=8, frameon=False)
    fig.suptitle(title)
    fig.subplots_adjust(right=1 - 2.3 / fig.get_figwidth(), wspace=0.08)
    if path is not None:
        fig.savefig(path, dpi=130)
    plt.close(fig)
    return path
