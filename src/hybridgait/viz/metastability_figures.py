"""Pictures of a metastability study: the mean first-passage time against roughness (log
scale; Monte Carlo with its confidence interval, the Markov chain with its resolution interval,
an infinite MFPT drawn as an arrow at the top), and each roughness's quasi-stationary
distribution over the mesh, in the stance leg's angle and rate after the impact."""

import math

import numpy as np


def mfpt_figure(rows, path, title=""):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2), layout="constrained")
    r = np.array([row["roughness"] for row in rows])
    finite = [v for row in rows for v in (row["mfpt_monte_carlo"], row["mfpt_markov"]) if v is not None]
    top = 10 ** math.ceil(math.log10(max(finite))) * 10 if finite else 10.0
    for key, label, marker, shift in (("monte_carlo", "Monte Carlo", "o", -0.01), ("markov", "Markov chain", "s", 0.01)):
        width = max(r.max() - r.min(), 1e-12)
        x = r + shift * width
        for xi, row in zip(x, rows):
            v, (lo, hi) = row[f"mfpt_{key}"], (row[f"mfpt_{key}_interval"] or [None, None])
            if v is None:
                ax.annotate("", (xi, top), (xi, top / 3), arrowprops=dict(arrowstyle="->", color=f"C{shift > 0:d}"))
                continue
            ax.errorbar([xi], [v], yerr=[[v - (lo if lo is not None else v)], [(hi if hi is not None else top) - v]],
                        fmt=marker, color=f"C{shift > 0:d}", capsize=3)
        ax.plot([], [], marker, color=f"C{shift > 0:d}", label=label)
    ax.plot([], [], " ", label="arrow: never fell (infinite)")
    ax.set_yscale("log")
    ax.set_ylim(1, top)
    ax.set_xlabel(f"roughness ({rows[0]['unit']})")
    ax.set_ylabel("mean first-passage time (steps)")
    ax.set_title(title or "steps before a fall")
    ax.legend()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def quasi_stationary_figure(panels, n, path, title=""):
    """``panels``: ``(roughness label, mesh points (rows of the post-impact state), phi)``; ``n``
    the robot's coordinates (the stance angle is column 0, its rate column ``n``)."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(panels), figsize=(3.6 * len(panels), 3.4), layout="constrained", squeeze=False)
    for ax, (label, points, phi) in zip(axes[0], panels):
        order = np.argsort(phi)
        art = ax.scatter(np.degrees(points[order, 0]), points[order, n], c=phi[order], s=6, cmap="viridis")
        ax.set_title(label)
        ax.set_xlabel("stance angle after impact (deg)")
        fig.colorbar(art, ax=ax, label="quasi-stationary probability")
    axes[0][0].set_ylabel("its rate (rad/s)")
    fig.suptitle(title or "where the walker is, given that it has not fallen")
    fig.savefig(path, dpi=130)
    plt.close(fig)
