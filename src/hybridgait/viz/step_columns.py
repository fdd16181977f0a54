"""The columns of a walk's step table, shared by the command line and the HTML report: what a
step did, what it asked of the floor (the stance force's range and friction ratio) and of the
actuators (peak torque and power), and how low the swing foot went."""

import numpy as np

DEG = 180.0 / np.pi


def _max_abs(a):
    return float(np.max(np.abs(a), initial=0.0))


#: ``(heading, unit, format, value of a StepRecord)``
STEP_COLUMNS = (
    ("time", "s", "{:.4f}", lambda s: s.step_time),
    ("length", "m", "{:.4f}", lambda s: s.step_length),
    ("q1\u207b", "deg", "{:.3f}", lambda s: s.pre_q[0] * DEG),
    ("dq1\u207b", "rad/s", "{:.4f}", lambda s: s.pre_dq[0]),
    ("|q_e|", "rad", "{:.2e}", lambda s: _max_abs(s.output_error)),
    ("|dq_e|", "rad/s", "{:.2e}", lambda s: _max_abs(s.output_error_rate)),
    ("impulse n", "N s", "{:.3f}", lambda s: s.impulse[1]),
    ("F_n min", "N", "{:.1f}", lambda s: s.stance_force[0]),
    ("F_n max", "N", "{:.1f}", lambda s: s.stance_force[1]),
    ("|F_t/F_n|", "", "{:.3f}", lambda s: s.stance_force[2]),
    ("|u| max", "N m", "{:.2f}", lambda s: _max_abs(s.peak_torque)),
    ("power max", "W", "{:.1f}", lambda s: _max_abs(s.peak_power)),
    ("foot min", "mm", "{:.3f}", lambda s: s.min_swing_foot_height * 1e3),
)


def step_cells(step):
    """The formatted cells of one step, in the order of ``STEP_COLUMNS``."""
    return [fmt.format(value(step)) for _, _, fmt, value in STEP_COLUMNS]


def text_table(result):
    """The step table as fixed-width text, headings and units on two lines."""
    cells = [step_cells(s) for s in result.steps]
    widths = [max([len(h), len(u)] + [len(row[k]) for row in cells])
              for k, (h, u, _, _) in enumerate(STEP_COLUMNS)]
    first = "step " + " ".join(h.rjust(w) for (h, _, _, _), w in zip(STEP_COLUMNS, widths))
    second = "     " + " ".join(u.rjust(w) for (_, u, _, _), w in zip(STEP_COLUMNS, widths))
    rows = [f"{s.index:4d} " + " ".join(c.rjust(w) for c, w in zip(row, widths))
            for s, row in zip(result.steps, cells)]
    return "\n".join([first, second.rstrip(), *rows])
