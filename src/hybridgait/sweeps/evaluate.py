"""One chunk of a sweep: scenario overrides in, table rows out.

``evaluate_chunk`` is the only function a worker runs (local process, or Dask worker). It
takes plain data (the base scenario as a dict, the samples as ``(index, overrides)``, a
contraction ball as lists) and returns plain rows, so it pickles cheaply and its rows do not
depend on where it ran. Samples that differ only in initial-state offsets share one built
problem and walk as one batch, each walker exactly as it would walk alone.
"""

import dataclasses
import json
import math

import numpy as np

from ..scenarios import Scenario, ScenarioError
from ..model import InvalidParameter
from ..sim.batch import walk_batch_rows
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


def split_overrides(overrides):
    """``(plain, offsets)``: a sample's scenario keys and its initial-state offsets."""
    plain = {k: v for k, v in overrides.items() if k not in OFFSET_KEYS and k not in VECTOR_OFFSET_KEYS}
    return plain, {k: v for k, v in overrides.items() if k not in plain}


def apply_overrides(base, overrides):
    """The scenario of one sample: scenario keys replaced, initial-state offsets added (degrees
    for angles, rad/s for rates) to the base's ``initial.q_deg`` / ``initial.dq``."""
    plain, offsets = split_overrides(overrides)
    return with_offsets(base.with_overrides(plain) if plain else base, offsets)


def with_offsets(scenario, offsets, start=None):
    """``scenario`` with the initial-state ``offsets`` added. A scenario started on the zero
    dynamics (no ``q_deg``, ``dq``) gets them added to the state it gives, ``start`` = ``(q0,
    dq0)`` where the caller has it already."""
    if not offsets:
        return scenario
    q_deg, dq = offset_start(start_lists(scenario, start), offsets)
    return scenario.with_overrides({"initial.q_deg": q_deg, "initial.dq": dq, "initial.zero_dynamics_dtheta": None})


def start_lists(scenario, start=None):
    """``(q_deg, dq)`` lists of the scenario's initial state, which offsets are added to: its
    ``initial.q_deg`` and ``initial.dq``, or (started on the zero dynamics) those of the state it
    gives (``start`` = ``(q0, dq0)``, or built here)."""
    init = scenario.data["initial"]
    if "q_deg" in init:
        return list(init["q_deg"]), list(init["dq"])
    if start is None:
        setup = scenario.build(check_start=False)
        start = setup.q0, setup.dq0
    return [math.degrees(v) for v in start[0]], [float(v) for v in start[1]]


def offset_start(lists, offsets):
    """``(q_deg, dq)`` lists with the initial-state ``offsets`` added (degrees, rad/s)."""
    q_deg, dq = list(lists[0]), list(lists[1])
    init = {"q_deg": q_deg, "dq": dq}
    for key, value in offsets.items():
        if key in OFFSET_KEYS:
            field_, i = OFFSET_KEYS[key]
            init[field_][i] += float(value)
        else:
            field_ = VECTOR_OFFSET_KEYS[key]
            init[field_][:] = [a + float(b) for a, b in zip(init[field_], value)]
    return q_deg, dq


def classify(result, steps, tolerance, window):
    """The row of one walk.

    ``converged``: all steps walked and, over the last ``window`` steps, every relative change
    from one step to the next of the step time (``|dT| / T``) and of the pre-impact state
    (``|dx|_2 / |x|_2``, ``x = (q, dq)``) is below ``tolerance``; or (early exit, outcome
    ``reached_orbit``) a pre-impact state entered the gait's contraction ball. ``walked``: all
    steps, not (yet) converged. ``failed``: the walk ended early with ``outcome`` in the step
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
    if result.outcome == "reached_orbit":       # in the gait's contraction ball: walks on to the gait
        row["status"] = "converged"
    elif result.outcome == "completed" and len(recs) >= steps:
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


def _invalid(exc):
    return {"status": "invalid", "outcome": "invalid_scenario", "steps_completed": 0, "message": str(exc)}


def evaluate_group(scenario, samples, steps, tolerance, window, ball=None, z0=None):
    """``{index: row}`` of ``samples`` (``[(index, offsets)]``) that differ from ``scenario``
    only in their initial-state offsets: its problem is built once and the walkers walked as
    one batch (``sim.batch.walk_batch_rows``, each walker exactly as ``walk`` walks it alone),
    with early exit at ``ball`` (a ``ContractionBall``) if given, and the controller's states
    starting at ``z0`` (None: the controller's own initial states). A sample whose start the
    scenario refuses is ``invalid``, with the scenario's message."""
    try:
        problem = scenario.problem()
    except (ScenarioError, InvalidParameter) as exc:
        return {idx: _invalid(exc) for idx, _ in samples}
    problem = problem.replace(options=dataclasses.replace(problem.options, sample_dt=None))
    rows, walkers, start, lists = {}, [], None, None
    for idx, offsets in samples:
        try:
            if start is None:
                start = scenario.initial_state(problem)
            if offsets:         # the sample's start, as with_offsets(scenario, offsets) would give it
                lists = start_lists(scenario, start) if lists is None else lists
                q0, dq0 = scenario.start_state(problem, *offset_start(lists, offsets))
            else:
                q0, dq0 = start
            scenario.check_start(problem, q0)
        except (ScenarioError, InvalidParameter) as exc:
            rows[idx] = _invalid(exc)
            continue
        walkers.append((idx, problem.initial_state(q0, dq0, z0), scenario.data["initial"]["phase"] == "pre-impact"))
    if walkers:
        batch = walk_batch_rows(problem, np.array([x for _, x, _ in walkers]), steps,
                                np.array([pre for _, _, pre in walkers]), records=True, workers=1, ball=ball)
        for k, (idx, _, _) in enumerate(walkers):
            rows[idx] = classify(batch.walk_result(k), steps, tolerance, window)
    return rows


def evaluate_chunk(task):
    """Evaluate one chunk; ``task`` is the dict ``runner.make_task`` builds.

    Returns one dict per sample, ``{"idx": i, <metric columns>}`` (axis values are added by
    the runner). The samples are walked in groups that share their scenario keys (one problem
    built and one batch walked per group: a grid over initial-state offsets is one group).
    """
    base = Scenario(task["base"], task.get("source", "<sweep>"))
    if task.get("ball") is None:
        ball = None
    else:
        from ..analysis.contraction import ContractionBall     # (SciPy's import, only for a basin)

        ball = ContractionBall.from_dict(task["ball"])
    groups = {}
    for idx, overrides in task["samples"]:
        plain, offsets = split_overrides(overrides)
        key = json.dumps(plain, sort_keys=True, default=str)
        groups.setdefault(key, (plain, []))[1].append((idx, offsets))
    found = {}
    for plain, samples in groups.values():
        try:
            scenario = base.with_overrides(plain) if plain else base
        except (ScenarioError, InvalidParameter) as exc:
            found.update({idx: _invalid(exc) for idx, _ in samples})
            continue
        found.update(evaluate_group(scenario, samples, task["steps"], task["tolerance"], task["window"], ball,
                                    task.get("z0")))
    rows = []
    for idx, _ in task["samples"]:
        row = {c: None for c, _ in METRIC_COLUMNS}
        row.update(found[idx])
        row["idx"] = idx
        rows.append(row)
    return rows
