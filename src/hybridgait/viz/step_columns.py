"""The columns of a walk's step table, shared by the command line and the HTML report: what a
step did, what it asked of the floor (the stance force's range and friction ratio) and of the
actuators (peak torque and power), and how low the swing foot went; on ground other than a
plane, where each foot landed and the slope there; with several domains a step, the time in
each (``step_columns``). Steps are numbered from 1 wherever a person reads them (step k ends
with impact k; ``StepRecord.index`` is k - 1)."""

import numpy as np

DEG = 180.0 / np.pi


def _max_abs(a):
    return float(np.max(np.abs(a), initial=0.0))


#: ``(heading, unit, format, value of a StepRecord, meaning)``; "-": dimensionless. The output
#: errors span decades (large after a disturbance, 1e-6 on a settled gait): three significant
#: digits, without an exponent where one is not needed.
STEP_COLUMNS = (
    ("time", "s", "{:.4f}", lambda s: s.step_time, "the step's duration"),
    ("length", "m", "{:.4f}", lambda s: s.step_length, "the swing foot's advance along the surface"),
    ("q1\u207b", "deg", "{:.3f}", lambda s: s.pre_q[0] * DEG, "the first coordinate just before the impact"),
    ("dq1\u207b", "rad/s", "{:.4f}", lambda s: s.pre_dq[0], "its rate just before the impact"),
    ("max |q_e|", "deg", "{:.3g}", lambda s: _max_abs(s.output_error) * DEG,
     "the largest output error (virtual constraint) just before the impact"),
    ("max |dq_e|", "deg/s", "{:.3g}", lambda s: _max_abs(s.output_error_rate) * DEG, "the largest output error rate"),
    ("impulse n", "N s", "{:.3f}", lambda s: s.impulse[1], "the impact's normal impulse on the new stance foot"),
    ("F_n min", "N", "{:.1f}", lambda s: s.stance_force[0], "the stance foot's least normal force over the swing"),
    ("F_n max", "N", "{:.1f}", lambda s: s.stance_force[1], "its largest normal force"),
    ("|F_t/F_n|", "-", "{:.3f}", lambda s: s.stance_force[2],
     "the largest friction ratio the stance foot needed (dimensionless; inf where F_n <= 0)"),
    ("|u| max", "N m", "{:.2f}", lambda s: _max_abs(s.peak_torque), "the peak joint torque"),
    ("power max", "W", "{:.1f}", lambda s: _max_abs(s.peak_power), "the peak mechanical power of a joint"),
    ("foot min", "mm", "{:.3f}", lambda s: s.min_swing_foot_height * 1e3,
     "the swing foot's lowest height over the swing (negative: below the surface)"),
)


#: on ground other than a plane
TERRAIN_COLUMNS = (
    ("ground", "mm", "{:.2f}", lambda s: s.footfall[1] * 1e3,
     "the height over the base plane where the step's foot landed"),
    ("slope", "deg", "{:.2f}", lambda s: s.ground_slope * DEG, "the ground's slope there (positive uphill)"),
)


def _domain_column(k, name):
    return (f"t {name}", "s", "{:.4f}", lambda s: s.durations[k], f"the time the step spent in domain {name} "
            "(-: none, the step ended before it)")


def step_columns(result):
    """The columns of ``result``'s table: ``STEP_COLUMNS``, then ``TERRAIN_COLUMNS`` off the plane
    and one column a domain where a step has several."""
    columns = list(STEP_COLUMNS)
    if result.terrain is not None and not result.terrain.is_plane:
        columns += TERRAIN_COLUMNS
    cycle = getattr(result.steps, "cycle", ())
    if len(cycle) > 1:
        columns += [_domain_column(k, name) for k, (name, _) in enumerate(cycle)]
    return tuple(columns)


def _cell(fmt, value):
    """``fmt`` of ``value``; a value that rounds to zero is ``0``, never ``-0``; NaN is ``-``."""
    if value != value:
        return "-"
    text = fmt.format(value)
    return text[1:] if text.startswith("-") and not any(ch in "123456789" for ch in text.split("e")[0]) else text


def step_cells(step, columns=STEP_COLUMNS):
    """The formatted cells of one step, in the order of ``columns``."""
    return [_cell(fmt, value(step)) for _, _, fmt, value, _ in columns]


def legend(columns=STEP_COLUMNS):
    """What each column means, one line each: ``heading (unit): meaning``."""
    return ["step: the step's number, from 1 (step k ends with impact k)"] + [
        f"{h} ({u}): {meaning}" for h, u, _, _, meaning in columns]


def text_table_lines(result):
    """The step table as fixed-width text, line by line: headings and units on two lines, then
    one line a step (numbered from 1). Two passes over the steps (the columns' widths, then the
    lines), so that a long walk's table is never held whole."""
    columns = step_columns(result)
    widths = [max(len(h), len(u)) for h, u, *_ in columns]
    for s in result.steps:
        widths = [max(w, len(c)) for w, c in zip(widths, step_cells(s, columns))]
    yield "step " + " ".join(h.rjust(w) for (h, *_), w in zip(columns, widths))
    yield ("     " + " ".join(u.rjust(w) for (_, u, *_), w in zip(columns, widths))).rstrip()
    for s in result.steps:
        yield f"{s.index + 1:4d} " + " ".join(c.rjust(w) for c, w in zip(step_cells(s, columns), widths))


def text_table(result):
    """``text_table_lines`` joined."""
    return "\n".join(text_table_lines(result))
