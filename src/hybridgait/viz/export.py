"""Write one walk to a folder: figures (PNG), the step table (CSV), the trajectory (NPZ) and
the result (JSON)."""

import csv
import json
from pathlib import Path

import numpy as np

from .walk_figures import outputs_figure, phase_portrait_figure, step_time_figure

def step_columns(n, p, m):
    """The header of ``steps.csv`` for ``n`` coordinates, ``p`` outputs and ``m`` inputs."""
    q = lambda name: [f"{name}{i + 1}" for i in range(n)]  # noqa: E731
    return (["index", "step_time", "t_impact"] + [c + "_pre" for c in q("q") + q("dq")]
            + [c + "_post" for c in q("q") + q("dq")] + ["impulse_t", "impulse_n"]
            + [f"q_e{i + 1}" for i in range(p)] + [f"dq_e{i + 1}" for i in range(p)]
            + [f"peak_u{i + 1}" for i in range(m)] + ["min_swing_foot_height", "step_length"])


def step_rows(result):
    for s in result.steps:
        yield [s.index, s.step_time, s.t_impact, *s.pre_q, *s.pre_dq, *s.post_q, *s.post_dq, *s.impulse,
               *s.output_error, *s.output_error_rate, *s.peak_torque, s.min_swing_foot_height, s.step_length]


def write_walk(result, scenario, out):
    """Write everything about ``result`` into folder ``out``; returns the paths written."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    csv_path = out / "steps.csv"
    with csv_path.open("w", newline="") as fh:
        writer = csv.writer(fh)
        c = scenario.controller()
        writer.writerow(step_columns(c.nominal.n, c.outputs.p, c.nominal.m))
        writer.writerows(step_rows(result))
    paths.append(csv_path)
    json_path = out / "result.json"
    json_path.write_text(json.dumps(result.to_dict(), indent=1))
    paths.append(json_path)
    if result.trajectory is not None:
        tr = result.trajectory
        npz = out / "trajectory.npz"
        np.savez_compressed(npz, t=tr.t, q=tr.q, dq=tr.dq, z=tr.x[:, 2 * tr.n:], u=tr.u, step=tr.step,
                            stance_x=tr.stance_x)
        paths.append(npz)
    figures = [("step_time.png", step_time_figure(result))] if result.steps else []
    if result.trajectory is not None and len(result.trajectory.t):
        figures.append(("phase_portrait.png", phase_portrait_figure(result)))
        controller = scenario.controller()
        if controller.outputs.p or controller.nominal.m:     # a passive walker has neither outputs nor torques
            figures.append(("outputs.png", outputs_figure(result, controller)))
    import matplotlib.pyplot as plt

    for name, fig in figures:
        fig.savefig(out / name, dpi=130)
        plt.close(fig)
        paths.append(out / name)
    return paths
