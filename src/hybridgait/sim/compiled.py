"""The hybrid walk, compiled: ``walk_compiled`` is ``walk`` with the whole N-step loop in numba.

``walk_core`` runs swing phase (``rk_nb.integrate_swing``), impact (``impact_nb``) and
relabelling for every step without returning to the interpreter, on the packed rows of
``packing``; it is the plain loop of ``hybrid.walk`` decision for decision, so a walk ends
with the same outcome at the same step, and the records agree with the plain path's to the
integration tolerance (to rounding where both take the same steps). ``walk_compiled`` packs
the objects, calls it, and builds the same ``WalkResult``.

All compiled functions are cached on disk (numba ``cache=True``): the first process compiles
them once (tens of seconds), later processes load them (under a second). numba keys each
cached function on its own source file only: after editing a ``sim/*_nb.py`` kernel, delete
the ``.nbi``/``.nbc`` files under ``src/hybridgait`` so that its callers recompile too.

The hot kernels (``closed_loop_nb``, ``rk_nb``, ``linalg_nb``) are compiled without numba's
reference-counting runtime (``_nrt=False``): they cannot allocate, and reading the arrays of
the packed named tuples costs no atomic reference counts, which made the closed-loop
right-hand side five times slower when it did (measured: 2.4 us against 0.47 us).
"""

import numpy as np
from numba import njit

from .bdf_nb import integrate_swing_bdf
from .closed_loop_nb import new_work, point_advance
from .hybrid import SimulationOptions
from .impact_nb import IMPACT_VALID, impact_into, impact_violation
from .packing import controller_views, options_views, pack_controller, pack_options, pack_plant, plant_views
from .result import OUTCOMES, StepRecord, Trajectory, WalkResult
from .rk_nb import SWITCHED, integrate_swing
from .tableau import DOPRI5

OUTCOME_NAMES = tuple(OUTCOMES)
COMPLETED, NON_FINITE_STATE = OUTCOME_NAMES.index("completed"), OUTCOME_NAMES.index("non_finite_state")
# integrator status (rk_nb) -> outcome; status 0 is the switching surface, a step
STATUS_OUTCOME = (-1,) + tuple(OUTCOME_NAMES.index(name) for name in (
    "fell", "torque_limit_exceeded", "no_impact", "non_finite_state", "step_size_underflow", "step_limit_exceeded"))
METHODS = {"dopri5": 0, "bdf": 1}
BDF = METHODS["bdf"]
# impact_nb violation -> outcome
VIOLATION_OUTCOME = (COMPLETED,) + tuple(OUTCOME_NAMES.index(name) for name in
                                         ("negative_normal_impulse", "foot_slips", "stance_foot_stays"))


def record_layout(n, n_states, p, m):
    """Field name -> slice of a packed step record (a row of ``walk_core``'s ``records``)."""
    nx = 2 * n + n_states
    sizes = (("step_time", 1), ("t_impact", 1), ("pre", nx), ("post", nx), ("impulse", 2),
             ("output_error", p), ("output_error_rate", p), ("peak_torque", m),
             ("min_swing_foot_height", 1), ("step_length", 1))
    layout, o = {}, 0
    for name, size in sizes:
        layout[name] = slice(o, o + size)
        o += size
    return layout, o


@njit(cache=True)
def walk_core(plant_row, controller_row, options_row, switch_angle, x0, pre_impact, steps, method,
              tab_C, tab_A, tab_B, tab_E, tab_P, error_order, records, keep_all, final_state, summary, samples):
    """Walk ``steps`` steps from ``x0 = (q, dq, z)``; the compiled ``hybrid.walk``.

    ``method`` 0: the explicit Runge-Kutta pair of the tableau arrays; 1: BDF (``bdf_nb``).

    Step ``k``'s record goes to ``records[k]`` (``keep_all``) or always to ``records[0]``
    (the last step's record then stays there). ``summary`` receives the largest output error
    norm ``sqrt(|q_e|^2 + |q_e'|^2)`` at an impact and the peak ``|u_i|`` over the recorded
    steps. Returns ``(outcome, steps completed, final state written?, samples, n_samples)``;
    ``samples`` rows ``(t, x, u, step, stance_x)`` when ``options.sample_dt > 0``.
    """
    P, C, O = plant_views(plant_row), controller_views(controller_row), options_views(options_row)
    n, m = P.n, P.m
    nx, p = x0.size, C.H.shape[0]
    ws = new_work(P, C)
    x, x_minus = x0.copy(), np.empty(nx)
    q_plus, dq_plus, impulse = np.empty(n), np.empty(n), np.empty(2)
    peak = np.empty(m)
    tail = np.zeros(2)
    summary[:] = 0.0
    n_samples = np.int64(0)      # not a literal: one compiled integrator, not two
    if pre_impact:
        vy = impact_into(P, x[:n], x[n:2 * n], q_plus, dq_plus, impulse)
        bad = impact_violation(O, impulse, vy)
        if bad != IMPACT_VALID:
            final_state[:] = x
            return VIOLATION_OUTCOME[bad], 0, True, samples, n_samples
        x[:n], x[n:2 * n] = q_plus, dq_plus
        if C.reset_integral:
            x[2 * n:] = 0.0
    t_walk, stance_x = 0.0, 0.0
    for k in range(steps):
        tail[0], tail[1] = k, stance_x
        if method == BDF:
            status, t_step, lowest, samples, n_samples = integrate_swing_bdf(
                P, C, O, switch_angle, x, ws, x_minus, peak, samples, n_samples, t_walk, tail)
        else:
            status, t_step, lowest, samples, n_samples = integrate_swing(
                P, C, O, switch_angle, tab_C, tab_A, tab_B, tab_E, tab_P, error_order, x, ws, x_minus, peak,
                samples, n_samples, t_walk, tail)
        if status != SWITCHED:
            final_state[:] = x_minus
            return STATUS_OUTCOME[status], k, True, samples, n_samples
        vy = impact_into(P, x_minus[:n], x_minus[n:2 * n], q_plus, dq_plus, impulse)
        rec = records[k] if keep_all else records[0]
        step_length = point_advance(P.foot, x_minus[:n])
        rec[0], rec[1] = t_step, t_walk + t_step
        rec[2:2 + nx] = x_minus
        o = 2 + nx
        rec[o:o + n], rec[o + n:o + 2 * n] = q_plus, dq_plus
        if C.reset_integral:
            rec[o + 2 * n:o + nx] = 0.0
        else:
            rec[o + 2 * n:o + nx] = x_minus[2 * n:]
        o += nx
        rec[o:o + 2] = impulse
        o += 2
        e, de = rec[o:o + p], rec[o + p:o + 2 * p]
        norm2 = 0.0
        for i in range(p):
            a, b = -C.ref[i], 0.0
            for j in range(n):
                a += C.H[i, j] * x_minus[j]
                b += C.H[i, j] * x_minus[n + j]
            e[i], de[i] = a, b
            norm2 += a * a + b * b
        summary[0] = max(summary[0], np.sqrt(norm2))
        o += 2 * p
        rec[o:o + m] = peak
        for i in range(m):
            summary[1 + i] = max(summary[1 + i], peak[i])
        rec[o + m], rec[o + m + 1] = lowest, step_length
        t_walk += t_step
        stance_x += step_length
        x[:] = rec[2 + nx:2 + 2 * nx]
        bad = impact_violation(O, impulse, vy)
        if bad != IMPACT_VALID:
            final_state[:] = x_minus
            return VIOLATION_OUTCOME[bad], k + 1, True, samples, n_samples
        if not np.all(np.isfinite(x)):
            return NON_FINITE_STATE, k + 1, False, samples, n_samples
    final_state[:] = x
    return COMPLETED, steps, True, samples, n_samples


def tableau_arrays(tab):
    """The arguments ``(C, A, B, E, P, error_order)`` that ``walk_core`` takes for a tableau."""
    return (*(np.ascontiguousarray(a, dtype=float) for a in (tab.C, tab.A, tab.B, tab.E, tab.P)),
            tab.error_order)


def initial_state(controller, q0, dq0, z0=None):
    z = controller.initial_states() if z0 is None else np.asarray(z0, float)
    return np.concatenate((np.asarray(q0, float), np.asarray(dq0, float), z))


def step_records(records, layout, n):
    """``StepRecord`` objects from packed record rows."""
    out = []
    for k, rec in enumerate(records):
        f = {name: rec[s] for name, s in layout.items()}
        pre, post = f["pre"], f["post"]
        out.append(StepRecord(
            index=k, step_time=float(f["step_time"][0]), t_impact=float(f["t_impact"][0]),
            pre_q=pre[:n].copy(), pre_dq=pre[n:2 * n].copy(), pre_z=pre[2 * n:].copy(),
            post_q=post[:n].copy(), post_dq=post[n:2 * n].copy(), post_z=post[2 * n:].copy(),
            impulse=f["impulse"].copy(), output_error=f["output_error"].copy(),
            output_error_rate=f["output_error_rate"].copy(), peak_torque=f["peak_torque"].copy(),
            min_swing_foot_height=float(f["min_swing_foot_height"][0]), step_length=float(f["step_length"][0])))
    return out


def method_code(method):
    if method not in METHODS:
        raise ValueError(f"method must be one of {tuple(METHODS)}, got {method!r}")
    return METHODS[method]


def walk_compiled(plant, controller, switch_angle, q0, dq0, steps, phase="swing", z0=None,
                  options=SimulationOptions(), name="", method="dopri5"):
    """``hybridgait.sim.walk`` on the compiled path: same arguments, same ``WalkResult``.

    The sampled trajectory (``options.sample_dt``) is recorded too. ``method="dopri5"``
    (default) integrates as the plain path does (``sim.tableau.DOPRI5``); ``method="bdf"``
    uses variable-order BDF (``bdf_nb``), faster for errors around 1e-6 and looser
    (``benchmarks/stiff.py``), with records that agree with the plain path's only to the
    tolerance.
    """
    if phase not in ("swing", "pre-impact"):
        raise ValueError(f"phase must be 'swing' or 'pre-impact', got {phase!r}")
    code = method_code(method)
    x0 = initial_state(controller, q0, dq0, z0)
    n, m, p = plant.n, plant.B.shape[1], controller.outputs.H.shape[0]
    layout, width = record_layout(n, controller.n_states, p, m)
    records = np.empty((steps, width))
    final_state, summary = np.empty(x0.size), np.empty(1 + m)
    samples = np.empty((0, 1 + x0.size + m + 2))
    outcome, done, has_final, samples, n_samples = walk_core(
        pack_plant(plant), pack_controller(controller), pack_options(options), float(switch_angle), x0,
        phase == "pre-impact", int(steps), code, *tableau_arrays(DOPRI5), records, True, final_state, summary,
        samples)
    result = WalkResult(scenario=name, outcome=OUTCOME_NAMES[outcome], steps=step_records(records[:done], layout, n),
                        final_state=final_state if has_final else None)
    if n_samples:
        S = samples[:n_samples]
        nx = x0.size
        result.trajectory = Trajectory(t=S[:, 0], x=S[:, 1:1 + nx], u=S[:, 1 + nx:1 + nx + m],
                                       step=S[:, -2].astype(int), stance_x=S[:, -1], n=n)
    return result


def compilation_cached():
    """Whether the compiled walk is in numba's on-disk cache (False: the first call compiles it,
    which takes about a minute on two cores; True also where a custom ``NUMBA_CACHE_DIR`` hides it)."""
    import os
    from pathlib import Path

    if os.environ.get("NUMBA_CACHE_DIR"):
        return True
    return any((Path(__file__).parent / "__pycache__").glob("compiled.walk_core-*.nbi"))
