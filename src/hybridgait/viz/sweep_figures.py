"""Pictures of a sweep: outcome maps over two axes (one panel per controller), metric maps,
and basin plots. Each reads the sweep's table (its folder) grouped into cells by SQLite, so a
million-walker sweep draws from a few thousand cells. Degrees and the scenario keys label the
axes."""

import numpy as np

from ..outcomes import LABELS
from ..sweeps.store import metric_range, read_cells

#: the categories in drawing order (a sweep's walker that reached a contraction ball is ``converged``)
ORDER = ["converged", "walked"] + [o for o in LABELS if o not in ("completed", "reached_orbit")] + ["invalid_scenario"]
#: one colour per outcome, from Paul Tol's and Okabe & Ito's colour-blind-safe sets, chosen so
#: that every two differ by a CIELAB distance of at least 9 in normal vision and in simulated
#: protanopia, deuteranopia and tritanopia (Machado et al. 2009); the walking outcomes green
COLORS = {"converged": "#117733", "walked": "#44BB99", "fell": "#EE6677", "no_impact": "#CCBB44",
          "negative_normal_impulse": "#4477AA", "foot_slips": "#66CCEE", "stance_foot_stays": "#AA3377",
          "non_finite_state": "#332288", "step_size_underflow": "#999933", "step_limit_exceeded": "#882255",
          "torque_limit_exceeded": "#AA4499", "speed_limit_exceeded": "#EEDD88", "stance_foot_lifts": "#EE8866",
          "stance_foot_slips": "#009E73", "swing_foot_scuffs": "#D55E00", "invalid_scenario": "#BBBBBB"}
#: the metric maps a sweep draws, with their colour bars' labels (units)
METRICS = {"steps_completed": "steps completed", "final_step_time": "final step time (s)",
           "peak_torque": "peak torque (N m)", "max_friction_ratio": "max |F_t|/F_n over the stance"}
#: metrics drawn on a fixed range, larger values in the colour bar's "over" colour: a friction
#: ratio beyond 2 (infinite where the floor would have to pull the foot) needs no finer shade
METRIC_RANGES = {"max_friction_ratio": (0.0, 2.0)}


class Scale:
    """Where an axis draws its values. A uniform numeric grid is drawn to scale, each value the
    centre of a cell one step wide. Any other (non-uniform, or not numbers) is drawn as equal
    cells in the order of the values, each labelled with its value: a cell never covers a value
    that was not sampled (slopes 20, 25, 60 are three labelled cells, not 20 to 77.5 deg)."""

    def __init__(self, values):
        values = sorted(set(values), key=lambda v: (isinstance(v, str), v))
        numeric = all(isinstance(v, (int, float)) for v in values)
        v = np.asarray(values, float) if numeric else None
        self.values = values
        self.to_scale = numeric and (len(v) < 3 or np.allclose(np.diff(v), v[1] - v[0], rtol=1e-6, atol=0))
        self.positions = v if self.to_scale else np.arange(len(values), dtype=float)

    def index(self):
        return {v: i for i, v in enumerate(self.values)}

    @property
    def edges(self):
        p = self.positions
        if len(p) == 1:
            return np.array([p[0] - 0.5, p[0] + 0.5])
        half = 0.5 * (p[1] - p[0])
        return np.concatenate(([p[0] - half], 0.5 * (p[1:] + p[:-1]), [p[-1] + half]))

    def at(self, value):
        """The drawing coordinate of a value (between grid values: interpolated)."""
        return float(value) if self.to_scale else float(np.interp(value, self.values, self.positions))

    def label(self, set_ticks, key):
        """Label an axis (``set_ticks(ticks, labels)``) and return its title."""
        if self.to_scale:
            return key
        step = max(1, len(self.values) // 12)
        ticks = self.positions[::step]
        set_ticks(ticks, [f"{v:g}" if isinstance(v, float) else str(v) for v in self.values[::step]])
        return f"{key} (sampled values, not to scale)" if all(isinstance(v, (int, float)) for v in self.values) \
            else key


def _cells(table, x, y, panel, metrics=()):
    """``[(panel value, cells)]``: the table's cells over ``x`` and ``y`` (``store.read_cells``),
    one list per value of ``panel`` in order of its first sample (``[(None, cells)]`` without)."""
    keys = [x, y] if panel is None else [x, y, panel]
    cells = read_cells(table, keys, metrics)
    groups = {}
    for k, key in enumerate(cells["keys"]):
        groups.setdefault(key[2] if panel is not None else None, []).append(
            {"x": key[0], "y": key[1], **{name: cells[name][k] for name in cells if name != "keys"}})
    return list(groups.items())


def _grid(cells, xs, ys, value):
    """The (y, x) array of ``value`` over the cells of one panel (NaN where no sample is)."""
    Z = np.full((len(ys.values), len(xs.values)), np.nan)
    xi, yi = xs.index(), ys.index()
    for c in cells:
        Z[yi[c["y"]], xi[c["x"]]] = value(c)
    return Z


def _figure(n):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, n, figsize=(4.6 * n + 2.4, 4.2), squeeze=False, sharey=True)
    return fig, axes[0]


def _draw(groups, x, y, what, value, **mesh):
    """One panel per group of cells (``_cells``), each the cells' ``value`` over ``x`` and ``y``
    on scales shared by all panels, titled with ``what`` and the panel; ``(fig, axes, panels,
    xs, ys, mesh)``."""
    every = [c for _, cells in groups for c in cells]
    xs, ys = Scale(c["x"] for c in every), Scale(c["y"] for c in every)
    fig, axes = _figure(len(groups))
    quad = None
    for ax, (name, cells) in zip(axes, groups):
        quad = ax.pcolormesh(xs.edges, ys.edges, _grid(cells, xs, ys, value), **mesh)
        ax.set_title(what if name is None else f"{what}: {name}", fontsize=10)
        ax.set_xlabel(xs.label(ax.set_xticks, x))
    axes[0].set_ylabel(ys.label(axes[0].set_yticks, y))
    return fig, axes, [name for name, _ in groups], xs, ys, quad


def _draw_outcomes(groups, x, y, what):
    """The outcome cells: each cell's category (``store.CATEGORY``: its status where it walked,
    else how it failed), the most frequent where a cell holds several samples."""
    from matplotlib.colors import ListedColormap

    drawn = {c["category"] for _, cells in groups for c in cells}
    present = [c for c in ORDER if c in drawn]
    code = {c: i for i, c in enumerate(present)}
    cmap = ListedColormap([COLORS[c] for c in present] or ["#ffffff"])
    return _draw(groups, x, y, what, lambda c: code[c["category"]], cmap=cmap, vmin=-0.5,
                 vmax=max(len(present), 1) - 0.5), present


def outcome_map(table, x, y, panel=None, path=None, title="", marks=()):
    """Categorical map of the outcome (converged, walked, or how it failed) over ``x`` and ``y``
    of the sweep table ``table`` (its folder or its ``sweep.sqlite``), one panel per value of
    ``panel``. ``marks``: ``(x, y, text)`` points drawn on every panel. With ``path`` the figure
    is written there and closed, and the path returned; without, the figure is returned (as from
    ``metric_map``, ``basin_plot`` and ``basin_pairs``)."""
    (fig, axes, _, xs, ys, _), present = _draw_outcomes(_cells(table, x, y, panel), x, y, "outcome")
    for ax in axes:
        for mx, my, text in marks:
            ax.plot([xs.at(mx)], [ys.at(my)], "k+", ms=12, mew=2)
            if text:
                ax.annotate(text, (xs.at(mx), ys.at(my)), textcoords="offset points", xytext=(6, 6), fontsize=8)
    return _finish_outcome_figure(fig, present, title, path)


def metric_map(table, x, y, metric, panel=None, path=None, title=""):
    """Heat map of a numeric column (mean over the samples of a cell), one panel per ``panel``;
    the colour bar labelled from ``METRICS`` (with its unit)."""
    import matplotlib

    what = METRICS[metric]
    low, high = metric_range(table, metric)
    vmin, vmax = METRIC_RANGES.get(metric, (0 if low is None else low, 1 if high is None else high))
    cmap = matplotlib.colormaps["viridis"].with_extremes(over="#D55E00")
    fig, axes, _, _, _, mesh = _draw(_cells(table, x, y, panel, (metric,)), x, y, what,
                                     lambda c: min(c[metric], 1e300),   # infinite: "over" (N x 1e300 still finite)
                                     cmap=cmap, vmin=vmin, vmax=vmax)
    fig.subplots_adjust(right=1 - 1.3 / fig.get_figwidth(), wspace=0.08)
    cax = fig.add_axes([1 - 1.1 / fig.get_figwidth(), 0.15, 0.15 / fig.get_figwidth(), 0.7])
    fig.colorbar(mesh, cax=cax, label=what, extend="max" if metric in METRIC_RANGES else "neither")
    return _save(fig, title, path)


def basin_plot(table, x, y, extent, panel=None, path=None, title="", center=(0.0, 0.0)):
    """A basin of attraction: the outcome map over two initial-state offsets, the centre (the
    gait) marked, and the box of the connected basin around it drawn."""
    from matplotlib.patches import Rectangle

    (fig, axes, names, xs, ys, _), present = _draw_outcomes(_cells(table, x, y, panel), x, y, "basin")
    for ax, name in zip(axes, names):
        ax.plot([xs.at(center[0])], [ys.at(center[1])], "k+", ms=14, mew=2)
        ext = extent.get(name) if isinstance(extent, dict) and name in extent else extent
        box = ext.get("component_box") if isinstance(ext, dict) else None
        head = "basin" if name is None else f"basin: {name}"
        if box:
            (x0, x1), (y0, y1) = box
            lo = (xs.at(x0) - 0.5 * _width(xs), ys.at(y0) - 0.5 * _width(ys))
            hi = (xs.at(x1) + 0.5 * _width(xs), ys.at(y1) + 0.5 * _width(ys))
            ax.add_patch(Rectangle(lo, hi[0] - lo[0], hi[1] - lo[1], fill=False, ec="k", ls="--", lw=1.2))
            ax.set_title(f"{head}, {ext['fraction']:.0%} of the grid", fontsize=10)
        else:
            ax.set_title(f"{head}, centre not in the basin", fontsize=10)
    return _finish_outcome_figure(fig, present, title, path)


def basin_pairs(table, keys, path=None, title="", center=None):
    """A basin over three or more offsets: for each pair of ``keys``, the share of walkers that
    converge (reach the gait) over all the other axes, on one colour scale; the centre (the
    gait, offsets ``center``, default zeros) marked."""
    import matplotlib.pyplot as plt

    pairs = [(a, b) for i, a in enumerate(keys) for b in keys[i + 1:]]
    cols = min(3, len(pairs))
    rows = -(-len(pairs) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols + 1.2, 3.6 * rows), squeeze=False,
                             constrained_layout=True)
    center = dict(zip(keys, center or [0.0] * len(keys)))
    quad = None
    for ax, (a, b) in zip(axes.ravel(), pairs):
        (_, cells), = _cells(table, a, b, None)
        xs, ys = Scale(c["x"] for c in cells), Scale(c["y"] for c in cells)
        quad = ax.pcolormesh(xs.edges, ys.edges, _grid(cells, xs, ys, lambda c: c["inside"]), cmap="viridis",
                             vmin=0.0, vmax=1.0)
        ax.plot([xs.at(center[a])], [ys.at(center[b])], "r+", ms=10, mew=2)
        ax.set_xlabel(xs.label(ax.set_xticks, a), fontsize=8)
        ax.set_ylabel(ys.label(ax.set_yticks, b), fontsize=8)
    for ax in axes.ravel()[len(pairs):]:
        ax.set_visible(False)
    fig.colorbar(quad, ax=axes, shrink=0.8, label="share of walkers that converge (over the other axes)")
    return _save(fig, title, path)


def _width(scale):
    """The width of one cell of ``scale``, in drawing coordinates."""
    return float(np.diff(scale.edges[:2])[0])


def _finish_outcome_figure(fig, present, title, path):
    """The outcome legend shared by the outcome and basin maps, then ``_save``."""
    from matplotlib.patches import Patch

    fig.legend(handles=[Patch(color=COLORS[c], label=c) for c in present], loc="center right",
               fontsize=8, frameon=False)
    fig.subplots_adjust(right=1 - 2.3 / fig.get_figwidth(), wspace=0.08)
    return _save(fig, title, path)


def _save(fig, title, path):
    """Written to ``path`` and closed (the path returned), or with no ``path`` the figure itself."""
    import matplotlib.pyplot as plt

    fig.suptitle(title)
    if path is None:
        return fig
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path
