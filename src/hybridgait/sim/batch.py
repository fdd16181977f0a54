"""Many walkers at once: ``walk_batch`` runs the walk kernel for each walker, in parallel threads.

Each walker is one call of the compiled walk on its own problem row (``swing.PROBLEM``) and
scratch, so a walker's result does not depend on the batch it is in: it is bit for bit what
``walk`` gives for it alone. The walkers are spread over the cores by threads that take chunks
of them in turn (``batch_kernel`` releases the GIL; the threads share the input table; no
process start-up, no pickling, and walkers that fall at once do not leave a thread idle while
another walks its share). Where no row differs between the walkers, they all read the one
problem row.

Memory: per walker the batch keeps a summary (outcome, steps, final step time, last
pre-impact state, final state, largest output error at an impact, peak torques, stance-force
and swing-foot extremes, end time), a few dozen floats; per-step records, ``steps`` rows per
walker, only with ``records=True``.
"""

from dataclasses import dataclass

import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from numba import njit, types

from ..kernel import kernel
from ..outcomes import Outcome
from ..model.kernels import ROBOT
from ..terrain.kernels import TERRAIN
from .domains import visits
from .result import RECORD, SUMMARY, StepTable, WalkResult
from .swing import PROBLEM
from .system import System
from .walk import WALK_SIGNATURE, walk_kernel_of
from .walker import WALKER, Walker

_i, _v, _m = types.int64, types.float64[::1], types.float64[:, ::1]
BATCH_SIGNATURE = types.void(types.FunctionType(WALK_SIGNATURE), WALKER, _m, _m, types.boolean[::1], _i, _i, _i,
                             types.float64[:, :, ::1], types.boolean, _i[::1], _i[::1], types.boolean[::1], _m, _m, _m)
#: walkers a thread takes at a time (a Ctrl-C waits for the chunks being walked)
CHUNK = 4


@njit(cache=True)
def _walk_one(walk, walker, data, x0, pre_impact, steps, records, keep_all, final_state, summary, first_stance):
    """One walker of a batch: ``walker`` on ``data`` with scratch of its own, from ``first_stance``."""
    template = walker.system
    system = System(data, template.work.copy(), template.ints.copy(), template.law, template.ground)
    own = Walker(system, walker.hooks, walker.integrate, walker.method, walker.after_impact, walker.impact,
                 walker.ball)
    start = first_stance.copy()
    o, k, f, _ = walk(own, x0, pre_impact, steps, start, records, keep_all, final_state, summary, np.empty((0, 1)))
    return o, k, f


@kernel(BATCH_SIGNATURE, nrt=True, nogil=True, description="batches")
def batch_kernel(walk, walker, data, x0, pre_impact, first, last, steps, records, keep_all, outcome, steps_done,
                 has_final, final_state, summary, first_stance):
    """Walk walkers ``first`` to ``last - 1`` by ``walk`` on ``walker``'s hooks and methods, walker
    ``i`` on its own ``data[i]`` (or ``data[0]`` for all) with scratch of its own, from its own
    ``first_stance[i]`` (or ``first_stance[0]`` for all)."""
    for i in range(first, last):
        o, k, f = _walk_one(walk, walker, data[i if data.shape[0] > 1 else 0], x0[i],
                            pre_impact[i if pre_impact.size > 1 else 0], steps, records[i], keep_all, final_state[i],
                            summary[i], first_stance[i if first_stance.shape[0] > 1 else 0])
        outcome[i], steps_done[i], has_final[i] = o, k, f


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
    slopes: np.ndarray                 # rad, each walker's base plane (its plant's slope)
    cycle: tuple                       # the domains a step visits (``domains.visits``)
    terrain: object                    # the ground every walker walked on (None: each its own terrain row)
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
                          steps=StepTable(self.records[i, :done], self.sizes, 0, float(self.slopes[i]), self.cycle),
                          final_state=final, terrain=self.terrain,
                          end_time=float(self.end_time[i]))


def _stack(rows, what):
    try:
        return np.ascontiguousarray(np.array(rows, dtype=float).reshape(len(rows), -1))
    except ValueError:
        raise ValueError(f"the walkers of a batch need {what} of one size (one robot structure, one controller "
                         "kind)") from None


ROW_NAMES = ("plant", "nominal", "outputs", "params", "guard", "limits", "terrain")


def walk_batch_rows(problem, x0, steps, pre_impact=False, rows=None, records=False, workers=None, ball=None,
                    starts=None):
    """The batch on rows: ``problem`` gives the controller kind, the options, the sizes and the
    terrain's kind; ``rows`` (a dict of some of ``plant``, ``nominal``, ``outputs``, ``params``,
    ``guard``, ``limits``, ``terrain``, each (N or 1, L)) replaces its rows per walker (terrain
    rows of the problem's kind: random ground of other seeds, other profiles); ``x0`` (N, 2n +
    n_z) the initial states (pre-impact states where ``pre_impact``, a scalar or (N,)); ``starts``
    (N or 1, 9) where each walk starts (``WalkProblem.start``'s row: its stance foot, the ground's
    inclination under it, its domain), by default the problem's own. With ``ball`` (a
    ``ContractionBall``), a walker stops as soon as a pre-impact state enters it (outcome
    ``reached_orbit``: early exit)."""
    given = rows
    rows = {**problem.rows, **{k: _stack(np.atleast_2d(v), k) for k, v in (rows or {}).items()}}
    unknown = set(rows) - set(problem.rows)
    if unknown:
        raise ValueError(f"no rows named {sorted(unknown)}; the rows are {', '.join(ROW_NAMES)}")
    x0 = np.ascontiguousarray(np.atleast_2d(np.asarray(x0, dtype=float)))
    N = x0.shape[0]
    for k in ROW_NAMES:
        r = np.atleast_2d(rows[k])
        if r.shape[0] not in (1, N):
            raise ValueError(f"{r.shape[0]} {k} rows for {N} walkers")
        if r.shape[1] != problem.rows[k].size:
            raise ValueError(f"the walkers of a batch need {k} rows of one size (one robot structure, one "
                             "controller kind, one terrain kind)")
    if np.any(TERRAIN.columns(np.atleast_2d(rows["terrain"])).kind != TERRAIN.read(problem.rows["terrain"]).kind):
        raise ValueError("the walkers of a batch walk on one kind of terrain (the problem's)")
    n, n_z, p, m = problem.sizes
    if x0.shape[1] != problem.nx:
        raise ValueError(f"initial states have {x0.shape[1]} entries, the walkers need {problem.nx}")
    if problem.options.sample_dt:
        raise ValueError("batches record no sampled trajectories: set options.sample_dt to None")
    per_walker = any(np.ndim(rows[k]) == 2 and rows[k].shape[0] == N and N > 1 for k in ROW_NAMES)
    data = (PROBLEM.pack_rows(N, **{k: rows[k][0] if np.ndim(rows[k]) == 2 and rows[k].shape[0] == 1 else rows[k]
                                    for k in rows})
            if per_walker else problem.data[None, :].copy())
    pre = np.array(np.broadcast_to(np.asarray(pre_impact, bool), (N,)) if np.ndim(pre_impact)
                   else [bool(pre_impact)], dtype=np.bool_)
    nd = len(problem.domains)
    width = RECORD.size(nx=x0.shape[1], p=p, m=m, nd=nd)
    recs = np.empty((N, steps if records else 1, width))
    outcome, done = np.empty(N, np.int64), np.empty(N, np.int64)
    has_final, final_state = np.empty(N, np.bool_), np.empty((N, x0.shape[1]))
    summary = np.empty((N, SUMMARY.size(m=m)))
    walker = problem.walker(1, ball)
    # (a walker that starts with an impact enters the domain it leads to)
    start = np.ascontiguousarray(np.atleast_2d(problem.start("swing") if starts is None else starts), dtype=float)
    if start.shape[0] not in (1, N) or start.shape[1] != 9:
        raise ValueError(f"{start.shape[0]} starts of {start.shape[1]} for {N} walkers: one row of 9 each")

    walk = walk_kernel_of(problem)

    def run(first):
        batch_kernel(walk, walker, data, x0, pre, first, min(first + CHUNK, N), int(steps), recs,
                     bool(records), outcome, done, has_final, final_state, summary, start)

    run(0)                       # the first chunk here: what the threads call is compiled (or loaded) once
    pool = ThreadPoolExecutor(max(1, min(int(workers or os.cpu_count() or 1), -(-N // CHUNK))))
    futures = [pool.submit(run, first) for first in range(CHUNK, N, CHUNK)]
    try:
        for f in futures:
            f.result()
    finally:                     # an interrupt or an error: the chunks not started are not walked
        for f in futures:
            f.cancel()
        pool.shutdown(wait=True)
    last = recs[np.arange(N), np.maximum(done - 1, 0) if records else 0]
    columns = RECORD.columns(last, nx=x0.shape[1], p=p, m=m, nd=nd)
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
                       sizes=(n, n_z, p, m), records=recs if records else None,
                       slopes=np.broadcast_to([ROBOT.read(r).slope for r in np.atleast_2d(rows["plant"])], (N,)),
                       cycle=visits(problem.domains),
                       terrain=problem.terrain if "terrain" not in (given or {}) else None)


def walk_batch(walkers, steps, records=False, workers=None, ball=None):
    """Walk every ``(problem, q0, dq0[, phase[, z0]])`` of ``walkers`` ``steps`` steps.

    The problems must share the robot's structure, the controller kind and its number of
    states, and the simulation options; each walker is walked as ``walk`` would walk it alone.
    Returns a ``BatchResult``.
    """
    if not walkers:
        raise ValueError("walk_batch needs at least one walker")
    first = walkers[0][0]
    rows = {k: [] for k in ROW_NAMES}
    x0, pre = [], []
    for w in walkers:
        problem, q0, dq0 = w[:3]
        phase = w[3] if len(w) > 3 else "swing"
        if phase not in ("swing", "pre-impact"):
            raise ValueError(f"phase must be 'swing' or 'pre-impact', got {phase!r}")
        if type(problem.controller) is not type(first.controller) or problem.options != first.options:
            raise ValueError("the walkers of a batch share the controller kind and the simulation options")
        if not np.array_equal(problem.rows["terrain"], first.rows["terrain"]):
            raise ValueError("the walkers of a batch share the terrain (over their own slopes)")
        for k in ROW_NAMES:
            rows[k].append(problem.rows[k])
        x0.append(problem.initial_state(q0, dq0, w[4] if len(w) > 4 else None))
        pre.append(phase == "pre-impact")
    return walk_batch_rows(first, _stack(x0, "initial states"), steps, np.array(pre), rows, records, workers, ball)
