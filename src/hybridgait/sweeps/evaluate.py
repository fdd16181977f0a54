"""One chunk of a sweep: scenario overrides in, table rows out.

``evaluate_chunk`` is the only function a worker runs (local process, or Dask worker). It
takes plain data (the base scenario as a dict, the samples as ``(index, overrides)``) and
returns plain rows, so it pickles cheaply and its rows do not depend on where it ran.
"""

import dataclasses
import math

import numpy as np

from ..scenarios import Scenario, ScenarioError
from ..model import InvalidParameter
from ..sim import walk
from .spec import OFFSET_KEYS, VECTOR_OFFSET_KEYS

STATUSES = ("converged", "walked", "failed", "invalid")
METRIC_COLUMNS = (
    ("status", "TEXT"), ("outcome", "TEXT"), ("steps_completed", "INTEGER"), ("failed_at_step", "INTEGER"),
    ("final_step_time", "REAL"), ("step_time_change", "REAL"), ("state_change", "REAL"),
    ("output_error", "REAL"), ("peak_torque", "REAL"), ("final_dq1", "REAL"),
    ("max_friction_ratio", "REAL"), ("min_normal_force", "REAL"), ("min_swing_foot_height", "REAL"),
    ("peak_power", "REAL"), ("end_time", "REAL"), ("message", "TEXT"),
    ("run", "INTEGER"),   # the invocation that computed the row (table ``runs``: executor, path, ...)
)


def apply_overrides(base, overrides):
    """The scenario of one sample: scenario keys replaced, initial-state offsets added (degrees
    for angles, rad/s for rates) to the base's ``initial.q_deg`` / ``initial.dq``."""
    plain = {k: v for k, v in overrides.items() if k not in OFFSET_KEYS and k not in VECTOR_OFFSET_KEYS}
    scenario = base.with_overrides(plain) if plain else base
    if len(plain) == len(overrides):
        return scenario
    init = scenario.data["initial"]
    if "q_deg" in init:
        init = {"q_deg": list(init["q_deg"]), "dq": list(init["dq"])}
    else:                  # started on the zero dynamics: offsets from the state it gives
        setup = scenario.build(check_start=False)
        init = {"q_deg": [math.degrees(v) for v in setup.q0], "dq": [float(v) for v in setup.dq0]}
    touched = False
    for key, value in overrides.items():
        if key in OFFSET_KEYS:
            field_, i = OFFSET_KEYS[key]
            init[field_][i] += float(value)
            touched = True
        elif key in VECTOR_OFFSET_KEYS:
            field_ = VECTOR_OFFSET_KEYS[key]
            init[field_] = [a + float(b) for a, b in zip(init[field_], value)]
            touched = True
    if touched:
        scenario = scenario.with_overrides({"initial.q_deg": init["q_deg"], "initial.dq": init["dq"],
                                            "initial.zero_dynamics_dtheta": None})
    return scenario


def classify(result, steps, tolerance, window):
    """The row of one walk.

    ``converged``: all steps walked and, over the last ``window`` steps, every relative change
    from one step to the next of the step time (``|dT| / T``) and of the pre-impact state
    (``|dx|_2 / |x|_2``, ``x = (q, dq)``) is below ``tolerance``. ``walked``: all steps, not
    (yet) converged. ``failed``: the walk ended early with ``outcome`` in the step
    ``failed_at_step`` (0-based; equals the number of steps completed). Metrics over the
    completed steps; a non-finite one is null, but for ``max_friction_ratio``, infinite where
    the stance foot's normal force reached zero (the floor would have had to pull it).
    """
    recs = result.steps
    row = {"outcome": result.outcome, "steps_completed": len(recs), "failed_at_step": None,
           "final_step_time": None, "step_time_change": None, "state_change": None, "output_error": None,
           "peak_torque": None, "final_dq1": None, "max_friction_ratio": None, "min_normal_force": None,
           "min_swing_foot_height": None, "peak_power": None, "end_time": float(result.end_time),
           "message": result.message or None}
    if recs:
        last = recs[-1]
        row["final_step_time"] = float(last.step_time)
        row["output_error"] = float(np.sqrt(last.output_error @ last.output_error
                                            + last.output_error_rate @ last.output_error_rate))
        row["peak_torque"] = max(float(np.max(s.peak_torque, initial=0.0)) for s in recs)
        row["peak_power"] = max(float(np.max(s.peak_power, initial=0.0)) for s in recs)
        row["max_friction_ratio"] = max(float(s.stance_force[2]) for s in recs)
        row["min_normal_force"] = min(float(s.stance_force[0]) for s in recs)
        row["min_swing_foot_height"] = min(float(s.min_swing_foot_height) for s in recs)
        row["final_dq1"] = float(last.pre_dq[0])
    tail = recs[-window:] if window > 1 else recs[-2:]
    if len(tail) >= 2:
        dt = max(abs(b.step_time - a.step_time) / abs(b.step_time) for a, b in zip(tail, tail[1:]))
        dx = max(float(np.linalg.norm(np.concatenate((b.pre_q - a.pre_q, b.pre_dq - a.pre_dq)))
                       / np.linalg.norm(np.concatenate((b.pre_q, b.pre_dq)))) for a, b in zip(tail, tail[1:]))
        row["step_time_change"], row["state_change"] = float(dt), float(dx)
    if result.outcome == "completed" and len(recs) >= steps:
        ok = (row["step_time_change"] is not None and len(tail) >= min(window, 2)
              and row["step_time_change"] < tolerance and row["state_change"] < tolerance)
        row["status"] = "converged" if ok else "walked"
    else:
        row["status"] = "failed"
        row["failed_at_step"] = len(recs)
    for k, v in row.items():
        if isinstance(v, float) and not math.isfinite(v) and not (k == "max_friction_ratio" and v > 0):
            row[k] = None
    return row


def evaluate_sample(base, overrides, steps, tolerance, window):
    try:
        setup = apply_overrides(base, overrides).build(steps)
    except (ScenarioError, InvalidParameter) as exc:
        return {"status": "invalid", "outcome": "invalid_scenario", "steps_completed": 0, "message": str(exc)}
    problem = setup.problem.replace(options=dataclasses.replace(setup.options, sample_dt=None))
    result = walk(problem, setup.q0, setup.dq0, setup.steps, phase=setup.phase)
    return classify(result, steps, tolerance, window)


def evaluate_chunk(task):
    """Evaluate one chunk; ``task`` is the dict ``runner.make_task`` builds.

    Returns one dict per sample, ``{"idx": i, <metric columns>}`` (axis values are added by
    the runner).
    """
    base = Scenario(task["base"], task.get("source", "<sweep>"))
    rows = []
    for idx, overrides in task["samples"]:
        row = {c: None for c, _ in METRIC_COLUMNS}
        row.update(evaluate_sample(base, overrides, task["steps"], task["tolerance"], task["window"]))
        row["idx"] = idx
        rows.append(row)
    return rows
