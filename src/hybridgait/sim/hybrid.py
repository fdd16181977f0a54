"""The hybrid step loop: swing phase until the switching surface, impact, relabelling, repeat.

The switching surface is ``S = {q1 = q1_ref}``, crossed upward (the paper's eq. (S)). The
impact map is applied there whether or not the swing foot actually touches the ground (the
paper's Assumption 1); the swing foot's height is recorded so that scuffing and early or late
contact stay visible. A walk ends with a named outcome (``result.OUTCOMES``), never an
exception: a walker that falls is a result.
"""

from dataclasses import dataclass, field

import numpy as np

from ..model import ImpactChecks, impact_map
from ..model import kernels
from .result import StepRecord, Trajectory, WalkResult
from .rk import integrate
from .tableau import DOPRI5


@dataclass(frozen=True)
class SimulationOptions:
    rtol: float = 1e-9
    atol: float = 1e-10
    event_tol: float = 1e-12          # s, impact time accuracy on the dense output
    max_step_time: float = 5.0        # s, no impact by then: outcome "no_impact"
    fall_hip_height: float = 0.5      # m, hip height (along the surface normal) below which the walker fell
    sample_dt: float | None = None    # s, sampled trajectory (None: none recorded)
    max_rk_steps: int = 50_000        # integrator steps per swing phase before "step_limit_exceeded"
    impact_checks: ImpactChecks = field(default_factory=ImpactChecks)


def closed_loop(plant, controller):
    """``x' = f(t, x)`` for ``x = (q, dq, z)``: the plant driven by the controller."""
    n = plant.n

    def f(t, x):
        q, dq, z = x[:n], x[n:2 * n], x[2 * n:]
        u = controller.torque(q, dq, z)
        return np.concatenate((dq, plant.acceleration(q, dq, u), controller.state_rate(q, dq, z)))

    return f


def _events(plant, controller, switch_angle, options):
    n = plant.n
    hip = plant.hip
    A = plant.coefficients

    def switching(x):
        return x[0] - switch_angle

    def ground_clearance(x):
        q = x[:n]
        return min(float(np.sum(hip * np.cos(q))) - options.fall_hip_height, float(np.min(A @ np.cos(q))))

    events = [(switching, +1), (ground_clearance, -1)]
    if controller.torque_limit is not None and not controller.saturate:
        limit = controller.torque_limit

        def torque_margin(x):
            return limit - float(np.max(np.abs(controller.torque(x[:n], x[n:2 * n], x[2 * n:]))))

        events.append((torque_margin, -1))
    return events


EVENT_OUTCOME = {1: "fell", 2: "torque_limit_exceeded", "t_max": "no_impact",
                 "non_finite": "non_finite_state", "step_size_underflow": "step_size_underflow",
                 "step_limit": "step_limit_exceeded"}


def _swing_statistics(plant, controller, seg):
    """Peak torques and lowest swing-foot height over the accepted points and step midpoints."""
    n = plant.n
    t = np.asarray(seg.t)
    mid = seg.sample(0.5 * (t[:-1] + t[1:])) if len(t) > 1 else np.empty((0, len(seg.y[0])))
    X = np.vstack((np.asarray(seg.y), mid))
    foot = plant.swing_foot
    heights = np.cos(X[:, :n]) @ foot
    torques = np.array([controller.torque(x[:n], x[n:2 * n], x[2 * n:]) for x in seg.y])
    return np.max(np.abs(torques), axis=0), float(np.min(heights[1:])) if len(heights) > 1 else float(heights[0])


def _sample(plant, controller, seg, t0, dt, step, stance_x):
    n = plant.n
    t_end = seg.t[-1]
    times = np.append(np.arange(0.0, t_end, dt), t_end)
    X = seg.sample(times)
    U = np.array([controller.torque(x[:n], x[n:2 * n], x[2 * n:]) for x in X])
    return t0 + times, X, U, np.full(times.size, step), np.full(times.size, stance_x)


def walk(plant, controller, switch_angle, q0, dq0, steps, phase="swing", z0=None,
         options=SimulationOptions(), name=""):
    """Simulate ``steps`` steps from ``(q0, dq0)``.

    ``phase="swing"``: the state at ``t = 0`` of a swing phase (a post-impact state is one);
    ``phase="pre-impact"``: a state on the switching surface, impacted at ``t = 0`` first.
    """
    n = plant.n
    f = closed_loop(plant, controller)
    events = _events(plant, controller, switch_angle, options)
    z = controller.initial_states() if z0 is None else np.asarray(z0, float)
    q, dq = np.asarray(q0, float), np.asarray(dq0, float)
    result = WalkResult(scenario=name, outcome="completed")
    if phase == "pre-impact":
        imp = impact_map(plant, q, dq)
        bad = imp.violation(options.impact_checks)
        if bad:
            result.outcome = bad
            result.final_state = np.concatenate((q, dq, z))
            return result
        q, dq, z = imp.q, imp.dq, controller.states_after_impact(z)
    x = np.concatenate((q, dq, z))
    t_walk, stance_x = 0.0, 0.0
    samples = []
    for k in range(steps):
        status, seg = integrate(f, DOPRI5, 0.0, x, options.max_step_time, options.rtol, options.atol,
                                events=events, event_tol=options.event_tol, max_steps=options.max_rk_steps)
        if options.sample_dt:
            samples.append(_sample(plant, controller, seg, t_walk, options.sample_dt, k, stance_x))
        x_minus = seg.y[-1]
        if status != 0:
            result.outcome = EVENT_OUTCOME[status]
            result.final_state = x_minus
            break
        peak, lowest = _swing_statistics(plant, controller, seg)
        q_m, dq_m, z_m = x_minus[:n], x_minus[n:2 * n], x_minus[2 * n:]
        imp = impact_map(plant, q_m, dq_m)
        e, de = controller.output_error(q_m, dq_m)
        z_p = controller.states_after_impact(z_m)
        step_length = float(kernels.point_position(plant.swing_foot, q_m)[0])
        t_step = seg.t[-1]
        result.steps.append(StepRecord(
            index=k, step_time=t_step, t_impact=t_walk + t_step, pre_q=q_m.copy(), pre_dq=dq_m.copy(),
            pre_z=z_m.copy(), post_q=imp.q, post_dq=imp.dq, post_z=z_p.copy(), impulse=imp.impulse,
            output_error=e, output_error_rate=de, peak_torque=peak, min_swing_foot_height=lowest,
            step_length=step_length))
        t_walk += t_step
        stance_x += step_length
        x = np.concatenate((imp.q, imp.dq, z_p))
        bad = imp.violation(options.impact_checks)
        if bad:
            result.outcome = bad
            result.final_state = x_minus
            break
        if not np.all(np.isfinite(x)):
            result.outcome = "non_finite_state"
            break
    else:
        result.final_state = x
    if samples:
        t, X, U, S, P = (np.concatenate(parts) for parts in zip(*samples))
        result.trajectory = Trajectory(t=t, x=X, u=U, step=S, stance_x=P, n=n)
    return result
