"""Our versions of the paper's Figs. 2-6 and the comparison figures, from reproduction data."""

import math

import numpy as np

from .walk_figures import _pyplot

DEG = 180.0 / math.pi


def _steps(ax, series, label, **kw):
    ax.plot(np.arange(1, len(series) + 1), series, "o-", ms=3, lw=1.1, label=label, **kw)


def fig2(data):
    plt = _pyplot()
    fig = plt.figure(figsize=(10, 4), constrained_layout=True)
    ax = fig.add_subplot(1, 2, 1)
    for metric, color in (("identity", "#1f5fa8"), ("paper", "#d62728")):
        d = data.get(f"fig2-{metric}")
        if not d:
            continue
        _steps(ax, d["walk"]["step_times"], f"metric {metric}", color=color)
        if d["orbit"]["converged"]:
            ax.axhline(d["orbit"]["step_time"], color=color, ls=":", lw=0.9,
                       label=f"orbit ({metric}) {d['orbit']['step_time']:.3f} s")
    ax.axhline(0.56, color="k", ls="--", lw=0.8, label="paper: 0.56 s")
    ax.set_xlabel("step")
    ax.set_ylabel("step time (s)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    ax.set_title("Fig. 2a: step times from Z, dq1 = 1.168 rad/s")
    d = data.get("fig2-identity")
    if d and "trajectory" in d["walk"]:
        tr = d["walk"]["trajectory"]
        q, dq = np.array(tr["q"]), np.array(tr["dq"])
        ax3 = fig.add_subplot(1, 2, 2, projection="3d")
        ax3.plot(q[:, 0] * DEG, dq[:, 0], dq[:, 2], lw=0.7, color="#1f5fa8")
        ax3.scatter([q[0, 0] * DEG], [dq[0, 0]], [dq[0, 2]], s=40, facecolors="none", edgecolors="#d62728")
        ax3.set_xlabel("q1 (deg)")
        ax3.set_ylabel("dq1 (rad/s)")
        ax3.set_zlabel("dq3 (rad/s)")
        ax3.set_title("Fig. 2b: trajectory (identity metric)")
    return fig


def _step_time_figure(curves, title, legend_size=8):
    """Step time against step for ``(series, label, plot keywords)`` curves."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 3.4), constrained_layout=True)
    for series, label, kw in curves:
        _steps(ax, series, label, **kw)
    ax.set_xlabel("step")
    ax.set_ylabel("step time (s)")
    ax.legend(fontsize=legend_size)
    ax.grid(alpha=0.3)
    ax.set_title(title)
    return fig


def fig3(data):
    d = data["fig3-fig4"]
    return _step_time_figure([(d["fig3"]["step_times"], "nominal", dict(color="#1f5fa8")),
                              (d["fig4"]["step_times"], "true M_T x1.5", dict(color="#d62728"))],
                             "Fig. 3: 25 deg uphill, with and without parameter variation")


def fig4(data):
    plt = _pyplot()
    d = data["fig3-fig4"]["fig4"]
    fig, axes = plt.subplots(3, 1, figsize=(7, 6.4), constrained_layout=True)
    tr = d.get("trajectory")
    if tr:
        t, e = np.array(tr["t"]), np.array(tr["e"])
        for ax, i, label in ((axes[0], 0, "q3 - q3_ref (deg)"), (axes[1], 1, "q1 + q2 (deg)")):
            ax.plot(t, e[:, i] * DEG, lw=0.8, color="#1f5fa8")
            ax.axhline(0, color="k", lw=0.5)
            ax.set_ylabel(label)
            ax.set_xlabel("time (s)")
            ax.grid(alpha=0.3)
    axes[2].semilogy(np.arange(1, len(d["z_delta"]) + 1), d["z_delta"], "o-", ms=3, label="sqrt(|eta_e|^2+|dq_e|^2)")
    axes[2].semilogy(np.arange(1, len(d["euclidean"]) + 1), d["euclidean"], "s-", ms=3, label="sqrt(|q_e|^2+|dq_e|^2)")
    axes[2].axhline(1.5e-3, color="k", ls="--", lw=0.8, label="delta = 1.5e-3")
    axes[2].set_xlabel("step")
    axes[2].set_ylabel("distance to Z at impact")
    axes[2].legend(fontsize=7)
    axes[2].grid(alpha=0.3)
    axes[0].set_title("Fig. 4: output errors, true M_T x1.5")
    return fig


def fig5(data):
    d = data["slopes-geometric-pid"]["walks"]
    return _step_time_figure([(d[s]["step_times"], f"true {s} deg ({d[s]['outcome']})", {})
                              for s in ("10", "15", "20", "25", "30", "35") if s in d and d[s]["step_times"]],
                             "Fig. 5: unknown inclination (assumed 25 deg), M_T x1.5", legend_size=7)


def fig6(data):
    d = data["downhill"]["family"]
    return _step_time_figure([(w["step_times"], f"true {s} deg ({w['outcome']})", {})
                              for s, w in d.items() if w["step_times"]],
                             "Fig. 6: downhill (assumed -15 deg), M_T x1.5", legend_size=7)


def slope_ranges(data):
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 5.4), constrained_layout=True)
    labels = []
    rows = [(prefix, robot, suffix, floor) for suffix, floor in (("", "ideal"), ("-realistic", "realistic"))
            for prefix, robot in (("slopes-", "M_T x1.5"), ("slopes-nominal-", "nominal"))]
    for i, (prefix, robot, suffix, floor) in enumerate(rows):
        for j, (kind, name) in enumerate((("geometric-pid", "PID"), ("geometric-pd", "PD"), ("finite-time", "finite time"))):
            row = 3 * i + j
            labels.append(f"{name}, {robot}, {floor}")
            d = data.get(f"{prefix}{kind}{suffix}")
            if not d:
                continue
            for s, w in d["walks"].items():
                ax.plot(float(s), row, "s", ms=4, color="#2ca02c" if w["outcome"] == "completed" else "#d62728")
    ax.axvline(25, color="k", ls="--", lw=0.8)
    ax.axhline(5.5, color="0.5", lw=0.6)
    ax.set_yticks(range(len(labels)), labels)
    ax.invert_yaxis()
    ax.set_xlabel("true slope (deg), assumed 25 deg; green: walks 30 steps, red: fails")
    ax.grid(alpha=0.3)
    return fig


def rough_ground(data):
    """MFPT against roughness, one line per study of ``rough-ground.json`` (Monte Carlo, 95%)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.8, 6.4), constrained_layout=True)
    studies = data["rough-ground"]
    for k, study in enumerate(studies):
        rows = [r for r in study["rows"] if r["mfpt_monte_carlo"] is not None]
        x = [r["roughness"] + 0.015 * (k - (len(studies) - 1) / 2) for r in rows]    # apart, to be read
        y = [r["mfpt_monte_carlo"] for r in rows]
        low = [v - r["mfpt_monte_carlo_interval"][0] for v, r in zip(y, rows)]
        high = [(r["mfpt_monte_carlo_interval"][1] or v) - v for v, r in zip(y, rows)]
        ax.errorbar(x, y, yerr=[low, high], fmt="o-", capsize=3, label=study["label"].split(" (")[0])
    ax.set_yscale("log")
    ax.set_xlabel("roughness: sd of the slope between footfalls (deg)")
    ax.set_ylabel("mean first-passage time (steps, Monte Carlo, 95%)")
    ax.set_title("rough ground: steps before a fall")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=1)
    return fig


def restricted_map(data):
    from ..analysis.hzd import HybridZeroDynamics
    from ..scenarios import load_scenario
    from .orbit_figures import restricted_map_figure

    setup = load_scenario("paper-fig2").build()
    h = HybridZeroDynamics.of(setup.problem)
    return restricted_map_figure(h, h.fixed_point(), title="paper-fig2: HZD restricted map")


FIGURES = {"fig2": fig2, "fig3": fig3, "fig4": fig4, "fig5": fig5, "fig6": fig6, "slope-ranges": slope_ranges,
           "restricted-map": restricted_map, "rough-ground": rough_ground}


def write_figures(data, out):
    paths = {}
    (out / "figures").mkdir(parents=True, exist_ok=True)
    for name, make in FIGURES.items():
        try:
            fig = make(data)
        except KeyError:
            continue
        paths[name] = out / "figures" / f"{name}.png"
        fig.savefig(paths[name], dpi=120)
        _pyplot().close(fig)
    return paths
