"""Many walkers at once: ``walk_batch`` runs ``walk.walk_core`` for each walker, in parallel threads.

Each walker is one call of the compiled walk on its own rows, so a walker's result does not
depend on the batch it is in: it is bit for bit what ``walk`` gives for it alone. The walkers
are spread over the cores by a numba ``prange`` loop (threads share the input rows; no
process start-up, no pickling). A row given once (one plant for every walker, say) is shared,
not copied.

Memory: per walker the batch keeps a summary (outcome, steps, final step time, last
pre-impact state, final state, largest output error at an impact, peak torques, stance-force
and swing-foot extremes, end time), a few dozen floats; per-step records, ``steps`` rows per
walker, only with ``records=True``.
"""

from dataclasses import dataclass

import numba
import numpy as np
from numba import njit, prange, typeof, types

from ..control.law import AFTER_IMPACT, LAW
from ..outcomes import Outcome
from .result import WalkResult
from .walk import METHODS, RECORD, SUMMARY, ball_row, compiled_entry, step_records, walk_core

_i, _v, _m = types.int64, types.float64[::1], types.float64[:, ::1]


def batch_signature(method):
    return types.void(LAW, AFTER_IMPACT, _m, _m, _m, _m, _m, _m, _v, _v, _i, _m, types.boolean[::1], _i, typeof(method),
                      types.float64[:, :, ::1], types.boolean, _i[::1], _i[::1], types.boolean[::1], _m, _m)


@njit(cache=True, parallel=True)
def _batch(law, after_impact, plants, nominals, outputs, params, guards, limits, options, ball, work_size, x0,
           pre_impact, steps, method, records, keep_all, outcome, steps_done, has_final, final_state, summary):
    N = x0.shape[0]
    for walker in prange(N):
        i = np.int64(walker)
        samples, start = np.empty((0, 1)), np.zeros(3)
        o, k, f, _, _ = walk_core(
            law, after_impact, plants[i if plants.shape[0] > 1 else 0], nominals[i if nominals.shape[0] > 1 else 0],
            outputs[i if outputs.shape[0] > 1 else 0], params[i if params.shape[0] > 1 else 0],
            guards[i if guards.shape[0] > 1 else 0], limits[i if limits.shape[0] > 1 else 0], options, ball, work_size,
            x0[i], pre_impact[i if pre_impact.size > 1 else 0], steps, method, start, records[i], keep_all,
            final_state[i], summary[i], samples)
        outcome[i], steps_done[i], has_final[i] = o, k, f


def _batch_entry(law, after_impact, plants, nominals, outputs, params, guards, limits, options, ball, work_size, x0,
                 pre_impact, steps, method, records, keep_all, outcome, steps_done, has_final, final_state, summary):
    """``_batch`` from Python (see ``walk.compiled_entry``)."""
    _batch(law, after_impact, plants, nominals, outputs, params, guards, limits, options, ball, work_size, x0,
           pre_impact, steps, method, records, keep_all, outcome, steps_done, has_final, final_state, summary)


@dataclass
class BatchResult:
    """Per-walker summaries (arrays with one row per walker) and, if asked, per-step records.

    ``outcome`` holds ``Outcome`` codes (``outcome_names`` gives the labels).
    ``final_step_time`` and ``pre_impact_state`` are those of the last completed step,
    ``max_output_error`` the largest ``sqrt(|y|^2 + |y'|^2)`` at an impact, ``peak_torque``
    the largest ``|u_i|``, ``max_friction_ratio`` the largest ``|F_t| / F_n``,
    ``min_normal_force`` the smallest ``F_n`` and ``min_swing_foot_height`` the lowest swing
    foot, over the completed steps; all NaN for a walker with no completed step, as is
    ``final_state`` where the walk has none. ``end_time`` (s) is where each walk ended.
    """

    outcome: np.ndarray
    steps_completed: np.ndarray
    final_step_time: np.ndarray
    pre_impact_state: np.ndarray
    final_state: np.ndarray
    max_output_error: np.ndarray
    peak_torque: np.ndarray
    max_friction_ratio: np.ndarray
    min_normal_force: np.ndarray
    min_swing_foot_height: np.ndarray
    end_time: np.ndarray
    sizes: tuple                       # (n, n_states, p, m)
    records: np.ndarray | None = None

    @property
    def outcome_names(self):
        return [Outcome(k).label for k in self.outcome]

    def __len__(self):
        return self.outcome.size

    def walk_result(self, i, name=""):
        """Walker ``i`` as a ``WalkResult`` (needs ``records=True``)."""
        if self.records is None:
            raise ValueError("this batch kept no per-step records: run it with records=True")
        done = int(self.steps_completed[i])
        final = None if np.isnan(self.final_state[i]).all() else self.final_state[i].copy()
        return WalkResult(scenario=name, outcome=Outcome(self.outcome[i]).label,
                          steps=step_records(self.records[i, :done], *self.sizes), final_state=final,
                          end_time=float(self.end_time[i]))


def _stack(rows, what):
    try:
        return np.ascontiguousarray(np.array(rows, dtype=float).reshape(len(rows), -1))
    except ValueError:
        raise ValueError(f"the walkers of a batch need {what} of one size (one robot structure, one controller "
                         "kind)") from None


def walk_batch_rows(problem, x0, steps, pre_impact=False, rows=None, records=False, workers=None, ball=None):
    """The batch on rows: ``problem`` gives the controller kind, the options and the sizes;
    ``rows`` (a dict of ``plant``, ``nominal``, ``outputs``, ``params``, ``guard``, ``limits``,
    each (N or 1, L)) replaces its rows per walker; ``x0`` (N, 2n + n_z) the initial states
    (pre-impact states where ``pre_impact``, a scalar or (N,)). With ``ball`` (a
    ``ContractionBall``), a walker stops as soon as a pre-impact state enters it (outcome
    ``reached_orbit``: early exit)."""
    names = ("plant", "nominal", "outputs", "params", "guard", "limits")
    rows = {**dict(zip(names, problem.rows[:6])), **(rows or {})}
    stacked = [_stack(np.atleast_2d(rows[k]), k) for k in names]
    x0 = np.ascontiguousarray(np.atleast_2d(np.asarray(x0, dtype=float)))
    N = x0.shape[0]
    for k, r in zip(names, stacked):
        if r.shape[0] not in (1, N):
            raise ValueError(f"{r.shape[0]} {k} rows for {N} walkers")
    c = problem.controller
    n, n_z, p, m = problem.n, c.n_states, c.outputs.p, problem.plant.m
    if x0.shape[1] != 2 * n + n_z:
        raise ValueError(f"initial states have {x0.shape[1]} entries, the walkers need {2 * n + n_z}")
    if problem.options.sample_dt:
        raise ValueError("batches record no sampled trajectories: set options.sample_dt to None")
    pre = np.array(np.broadcast_to(np.asarray(pre_impact, bool), (N,)) if np.ndim(pre_impact)
                   else [bool(pre_impact)], dtype=np.bool_)
    width = RECORD.size(nx=x0.shape[1], p=p, m=m)
    recs = np.empty((N, steps if records else 1, width))
    outcome, done = np.empty(N, np.int64), np.empty(N, np.int64)
    has_final, final_state = np.empty(N, np.bool_), np.empty((N, x0.shape[1]))
    summary = np.empty((N, SUMMARY.size(m=m)))
    previous = numba.get_num_threads()
    if workers is not None:
        numba.set_num_threads(int(workers))
    try:
        method = METHODS[problem.options.integration[0]]
        compiled_entry(_batch_entry, batch_signature(method))(
            type(c).law, type(c).after_impact, *stacked, problem.rows[6], ball_row(ball, x0.shape[1]),
            c.work_size, x0, pre, int(steps), method, recs, bool(records), outcome, done, has_final, final_state,
            summary)
    finally:
        numba.set_num_threads(previous)
    last = recs[np.arange(N), np.maximum(done - 1, 0) if records else 0]
    columns = RECORD.columns(last, nx=x0.shape[1], p=p, m=m)
    none = done == 0
    final_state[~has_final] = np.nan
    step_time = columns.step_time[:, 0].copy()
    pre_state = columns.pre.copy()
    totals = SUMMARY.columns(summary, m=m)
    end_time = totals.end_time[:, 0].copy()
    for a in (step_time, pre_state, summary):
        a[none] = np.nan
    return BatchResult(outcome=outcome, steps_completed=done, final_step_time=step_time, pre_impact_state=pre_state,
                       final_state=final_state, max_output_error=totals.max_output_error[:, 0],
                       peak_torque=totals.peak_torque, max_friction_ratio=totals.max_friction_ratio[:, 0],
                       min_normal_force=totals.min_normal_force[:, 0],
                       min_swing_foot_height=totals.min_swing_foot_height[:, 0], end_time=end_time,
                       sizes=(n, n_z, p, m), records=recs if records else None)


def walk_batch(walkers, steps, records=False, workers=None, ball=None):
    """Walk every ``(problem, q0, dq0[, phase[, z0]])`` of ``walkers`` ``steps`` steps.

    The problems must share the robot's structure, the controller kind and its number of
    states, and the simulation options; each walker is walked as ``walk`` would walk it alone.
    Returns a ``BatchResult``.
    """
    if not walkers:
        raise ValueError("walk_batch needs at least one walker")
    first = walkers[0][0]
    rows = {k: [] for k in ("plant", "nominal", "outputs", "params", "guard", "limits")}
    x0, pre = [], []
    for w in walkers:
        problem, q0, dq0 = w[:3]
        phase = w[3] if len(w) > 3 else "swing"
        if phase not in ("swing", "pre-impact"):
            raise ValueError(f"phase must be 'swing' or 'pre-impact', got {phase!r}")
        if type(problem.controller) is not type(first.controller) or problem.options != first.options:
            raise ValueError("the walkers of a batch share the controller kind and the simulation options")
        for k, row in zip(rows, problem.rows[:6]):
            rows[k].append(row)
        x0.append(problem.initial_state(q0, dq0, w[4] if len(w) > 4 else None))
        pre.append(phase == "pre-impact")
    return walk_batch_rows(first, _stack(x0, "initial states"), steps, np.array(pre), rows, records, workers, ball)
