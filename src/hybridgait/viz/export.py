"""Write one walk to a folder: figures (PNG), the step table (CSV), the trajectory (NPZ, with
the stance foot's force ``force_t``, ``force_n``) and the result (JSON)."""

import csv
import json
from pathlib import Path

import numpy as np

from .walk_figures import outputs_figure, phase_portrait_figure, stance_force_figure, step_time_figure


def _numbered(name, k, suffix=""):
    return [f"{name}{i + 1}{suffix}" for i in range(k)]


def _column_groups(n, p, m):
    """The columns of ``steps.csv`` for ``n`` coordinates, ``p`` outputs and ``m`` inputs, in
    groups ``(headings, the values of a StepRecord under them)``: the header and the rows are
    both read from here."""
    state = lambda suffix: _numbered("q", n, suffix) + _numbered("dq", n, suffix)  # noqa: E731
    return (
        (["index", "step_time", "t_impact"], lambda s: [s.index, s.step_time, s.t_impact]),
        (state("_pre"), lambda s: [*s.pre_q, *s.pre_dq]),
        (state("_post"), lambda s: [*s.post_q, *s.post_dq]),
        (["impulse_t", "impulse_n"], lambda s: s.impulse),
        (_numbered("q_e", p) + _numbered("dq_e", p), lambda s: [*s.output_error, *s.output_error_rate]),
        (_numbered("peak_u", m), lambda s: s.peak_torque),
        (["min_swing_foot_height", "step_length"], lambda s: [s.min_swing_foot_height, s.step_length]),
        (["stance_force_min_normal", "stance_force_max_normal", "stance_force_max_friction_ratio"],
         lambda s: s.stance_force),
        (_numbered("peak_power", m), lambda s: s.peak_power),
        (_numbered("peak_speed", m), lambda s: s.peak_speed),
    )


def step_columns(n, p, m):
    """The header of ``steps.csv`` for ``n`` coordinates, ``p`` outputs and ``m`` inputs."""
    return [h for headings, _ in _column_groups(n, p, m) for h in headings]


def step_rows(result, n, p, m):
    """The rows of ``steps.csv`` under ``step_columns(n, p, m)``, one per step of ``result``."""
    groups = _column_groups(n, p, m)
    for s in result.steps:
        row = []
        for headings, values in groups:
            cells = list(values(s))
            if len(cells) != len(headings):
                raise ValueError(f"step {s.index}: {len(cells)} values for the columns {headings}")
            row += cells
        yield row


def write_walk(result, scenario, out):
    """Write everything about ``result`` into folder ``out``; returns the paths written."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    csv_path = out / "steps.csv"
    with csv_path.open("w", newline="") as fh:
        writer = csv.writer(fh)
        c = scenario.controller()
        shape = (c.nominal.n, c.outputs.p, c.nominal.m)
        writer.writerow(step_columns(*shape))
        writer.writerows(step_rows(result, *shape))
    paths.append(csv_path)
    json_path = out / "result.json"
    json_path.write_text(json.dumps(result.to_dict(), indent=1))
    paths.append(json_path)
    if result.trajectory is not None:
        tr = result.trajectory
        npz = out / "trajectory.npz"
        np.savez_compressed(npz, t=tr.t, q=tr.q, dq=tr.dq, z=tr.x[:, 2 * tr.n:], u=tr.u, step=tr.step,
                            stance_x=tr.stance_x, force_t=tr.force[:, 0], force_n=tr.force[:, 1], domain=tr.domain)
        paths.append(npz)
    figures = [("step_time.png", step_time_figure(result))] if result.steps else []
    if result.trajectory is not None and len(result.trajectory.t):
        figures.append(("phase_portrait.png", phase_portrait_figure(result)))
        figures.append(("stance_force.png", stance_force_figure(result, scenario.setting("contact.friction"))))
        controller = scenario.controller()
        if controller.outputs.p or controller.nominal.m:     # a passive walker has neither outputs nor torques
            figures.append(("outputs.png", outputs_figure(result, scenario.domain_outputs(),
                                                          controlled=scenario.controlled_outputs())))
    import matplotlib.pyplot as plt

    for name, fig in figures:
        fig.savefig(out / name, dpi=130)
        plt.close(fig)
        paths.append(out / name)
    return paths
