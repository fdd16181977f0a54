"""Many walkers at once: ``walk_batch`` runs ``walk_core`` for each walker, in parallel threads.

Each walker is one call of the compiled walk (``compiled.walk_core``) on its own packed rows,
so a walker's result does not depend on the batch it is in: it is bit for bit what
``walk_compiled`` gives for it alone. The walkers are spread over the cores by a numba
``prange`` loop (threads share the input rows; no process start-up, no pickling).

Memory: per walker the batch keeps a summary (outcome, steps, final step time, last
pre-impact state, final state, largest output error at an impact, peak torques), a few dozen
floats. Per-step records, ``steps`` rows per walker, only with ``records=True``. A plant or
controller row given once is shared by every walker (broadcast), not copied.
"""

from dataclasses import dataclass

import numba
import numpy as np
from numba import njit, prange

from .compiled import OUTCOME_NAMES, method_code, record_layout, step_records, tableau_arrays, walk_core
from .hybrid import SimulationOptions
from .packing import pack_controller, pack_options, pack_plant
from .result import WalkResult
from .tableau import DOPRI5


@njit(cache=True, parallel=True)
def walk_batch_core(plants, controllers, options_row, switch_angles, x0, pre_impact, steps, method,
                    tab_C, tab_A, tab_B, tab_E, tab_P, error_order, records, keep_all,
                    outcome, steps_done, has_final, final_state, summary):
    """``walk_core`` for walker ``i`` on row ``i`` of every input (row 0 of a one-row input)."""
    N = x0.shape[0]
    for walker in prange(N):
        i = np.int64(walker)
        samples = np.empty((0, 1))
        o, k, f, _, _ = walk_core(
            plants[i if plants.shape[0] > 1 else 0], controllers[i if controllers.shape[0] > 1 else 0],
            options_row, switch_angles[i if switch_angles.size > 1 else 0], x0[i],
            pre_impact[i if pre_impact.size > 1 else 0], steps, method, tab_C, tab_A, tab_B, tab_E, tab_P, error_order,
            records[i], keep_all, final_state[i], summary[i], samples)
        outcome[i], steps_done[i], has_final[i] = o, k, f


@dataclass
class BatchResult:
    """Per-walker summaries (arrays with one row per walker) and, if asked, per-step records.

    ``outcome`` holds indices into ``OUTCOME_NAMES`` (``outcome_names`` gives the names).
    ``final_step_time`` and ``pre_impact_state`` are those of the last completed step,
    ``max_output_error`` the largest ``sqrt(|q_e|^2 + |q_e'|^2)`` at an impact and
    ``peak_torque`` the largest ``|u_i|`` over the completed steps; all NaN for a walker with
    no completed step, as is ``final_state`` where the walk has none.
    """

    outcome: np.ndarray
    steps_completed: np.ndarray
    final_step_time: np.ndarray
    pre_impact_state: np.ndarray
    final_state: np.ndarray
    max_output_error: np.ndarray
    peak_torque: np.ndarray
    n: int
    records: np.ndarray | None = None
    record_fields: dict | None = None

    @property
    def outcome_names(self):
        return [OUTCOME_NAMES[k] for k in self.outcome]

    def __len__(self):
        return self.outcome.size

    def walk_result(self, i, name=""):
        """Walker ``i`` as a ``WalkResult`` (needs ``records=True``)."""
        if self.records is None:
            raise ValueError("this batch kept no per-step records: run it with records=True")
        done = int(self.steps_completed[i])
        final = None if np.isnan(self.final_state[i]).all() else self.final_state[i].copy()
        return WalkResult(scenario=name, outcome=OUTCOME_NAMES[self.outcome[i]],
                          steps=step_records(self.records[i, :done], self.record_fields, self.n), final_state=final)


def _rows(a):
    a = np.ascontiguousarray(a, dtype=float)
    return a.reshape(1, -1) if a.ndim == 1 else a


def walk_batch_packed(plant_rows, controller_rows, x0, steps, switch_angle, pre_impact=False,
                      options=SimulationOptions(), records=False, workers=None, method="dopri5"):
    """The packed entry point: rows from ``packing.pack_plant``/``pack_controller``.

    ``plant_rows`` (N or 1, Lp), ``controller_rows`` (N or 1, Lc), ``x0`` (N, 2n + n_z) swing
    states ``(q, dq, z)`` (pre-impact states where ``pre_impact``), ``switch_angle`` and
    ``pre_impact`` scalars or (N,). All walkers share ``n``, the inputs, outputs and the number
    of controller states. ``workers``: threads (default: numba's, all cores); ``method`` as
    for ``walk_compiled``.
    """
    code = method_code(method)
    if options.sample_dt:
        raise ValueError("batches record no sampled trajectories: set options.sample_dt to None")
    plants, controllers = _rows(plant_rows), _rows(controller_rows)
    x0 = np.ascontiguousarray(x0, dtype=float)
    if x0.ndim == 1:
        x0 = x0.reshape(1, -1)
    N = x0.shape[0]
    n, m = int(plants[0, 0]), int(plants[0, 2])
    p, n_states = int(controllers[0, 9]), int(controllers[0, 1])
    if x0.shape[1] != 2 * n + n_states:
        raise ValueError(f"initial states have {x0.shape[1]} entries, the walkers need {2 * n + n_states}")
    for rows, what in ((plants, "plant"), (controllers, "controller")):
        if rows.shape[0] not in (1, N):
            raise ValueError(f"{rows.shape[0]} {what} rows for {N} walkers")
    if np.any(controllers[:, 1] != n_states) or np.any(plants[:, 0] != n):
        raise ValueError("all walkers of a batch must have the same model size and controller states")
    switch_angles = np.ascontiguousarray(np.broadcast_to(np.asarray(switch_angle, float), (N,)) if np.ndim(switch_angle)
                                         else np.array([switch_angle], float))
    pre = np.ascontiguousarray(np.broadcast_to(np.asarray(pre_impact, bool), (N,)) if np.ndim(pre_impact)
                               else np.array([bool(pre_impact)]))
    fields, width = record_layout(n, n_states, p, m)
    recs = np.empty((N, steps if records else 1, width))
    outcome, done = np.empty(N, np.int64), np.empty(N, np.int64)
    has_final, final_state = np.empty(N, np.bool_), np.empty((N, x0.shape[1]))
    summary = np.empty((N, 1 + m))
    previous = numba.get_num_threads()
    if workers is not None:
        numba.set_num_threads(int(workers))
    try:
        walk_batch_core(plants, controllers, pack_options(options), switch_angles, x0, pre, int(steps), code,
                        *tableau_arrays(DOPRI5), recs, bool(records), outcome, done, has_final, final_state, summary)
    finally:
        numba.set_num_threads(previous)
    last = recs[np.arange(N), np.maximum(done - 1, 0) if records else 0]
    none = done == 0
    final_state[~has_final] = np.nan
    step_time, pre_state = last[:, fields["step_time"]][:, 0], last[:, fields["pre"]]
    for a in (step_time, pre_state, summary):
        a[none] = np.nan
    return BatchResult(
        outcome=outcome, steps_completed=done, final_step_time=step_time, pre_impact_state=pre_state,
        final_state=final_state, max_output_error=summary[:, 0], peak_torque=summary[:, 1:], n=n,
        records=recs if records else None, record_fields=fields if records else None)


def walk_batch(walkers, switch_angle, steps, options=SimulationOptions(), records=False, workers=None,
               method="dopri5"):
    """Walk every ``(plant, controller, q0, dq0[, phase[, z0]])`` of ``walkers`` ``steps`` steps.

    Each walker as ``walk_compiled(plant, controller, switch_angle, q0, dq0, steps, phase, z0,
    options, method=method)`` would walk it alone (``phase`` "swing" by default);
    ``switch_angle`` a scalar or one per walker. Returns a ``BatchResult``.
    """
    plants, controllers, x0, pre = [], [], [], []
    for w in walkers:
        plant, controller, q0, dq0 = w[:4]
        phase = w[4] if len(w) > 4 else "swing"
        if phase not in ("swing", "pre-impact"):
            raise ValueError(f"phase must be 'swing' or 'pre-impact', got {phase!r}")
        z0 = w[5] if len(w) > 5 and w[5] is not None else controller.initial_states()
        plants.append(pack_plant(plant))
        controllers.append(pack_controller(controller))
        x0.append(np.concatenate((np.asarray(q0, float), np.asarray(dq0, float), np.asarray(z0, float))))
        pre.append(phase == "pre-impact")
    if not x0:
        raise ValueError("walk_batch needs at least one walker")
    try:
        P, C, X = np.array(plants), np.array(controllers), np.array(x0)
    except ValueError:
        raise ValueError("all walkers of a batch must have the same model size and controller states") from None
    return walk_batch_packed(P, C, X, steps, switch_angle, np.array(pre), options, records, workers, method)
