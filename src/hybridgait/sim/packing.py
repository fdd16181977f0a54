"""Plain float arrays from the model, controller and options objects, for the compiled path.

The compiled path (``hybridgait.sim.compiled``) takes no Python objects: each plant, each
controller and the simulation options become one flat ``float64`` array, and a batch of
walkers is a 2-D array with one such row per walker. The model stays generic: a plant row
carries ``W``, ``w``, ``J``, the coefficient rows ``A``, the hip and swing-foot rows, ``B``,
``R`` and the hip-based moments of the impact model, whatever ``n`` (a five-link walker is
another row length, not another code path).

Layouts (``pack_*`` writes them, the ``*_views`` functions read them inside compiled code)::

    plant       n, K, m, g, slope, M_total | W (n n) | w | J | A (K n) | hip | foot | B (n m) | R (n n)
                | W_h (n n) | w_h
    controller  kind, n_states, torque_limit, saturate, kp, kd, ki, metric, reset, p, n,
                m, M_H, M_T, l, r, alpha, epsilon | H (p n) | ref (p) | nominal plant
    options     rtol, atol, event_tol, max_step_time, fall_hip_height,
                positive_normal_impulse, friction, stance_foot_lifts, sample_dt, h_min, max_steps

``torque_limit`` is ``inf`` for none, ``friction`` ``nan`` for no check, ``sample_dt`` 0 for no
sampled trajectory; flags are 0.0 or 1.0.
"""

import math
from collections import namedtuple

import numpy as np
from numba import njit

from ..control import FiniteTimePFL, GeometricPID
from ..model.impact import floating_base_moments
from .rk import H_MIN

PLANT_HEADER = 6
CONTROLLER_HEADER = 18
KIND_GEOMETRIC, KIND_FINITE_TIME = 0.0, 1.0
METRIC_IDENTITY, METRIC_PAPER = 0.0, 1.0

Plant = namedtuple("Plant", "n m g slope total_mass W w J A hip foot B R W_h w_h cos_slope sin_slope")
Controller = namedtuple("Controller", "kind n_states torque_limit saturate kp kd ki metric reset_integral "
                                      "metric_parameters alpha epsilon H ref nominal")
Options = namedtuple("Options", "rtol atol event_tol max_step_time fall_hip_height positive_normal_impulse "
                                "friction stance_foot_lifts sample_dt h_min max_steps")


def pack_plant(plant):
    """One float row for a ``PlanarBiped`` (any number of links)."""
    A = np.asarray(plant.coefficients, float)
    W_h, w_h, total_mass = floating_base_moments(plant)
    header = [plant.n, A.shape[0], plant.B.shape[1], plant.g, plant.slope, total_mass]
    parts = (plant.W, plant.w, plant.link_inertia, A, plant.hip, plant.swing_foot, plant.B, plant.relabel, W_h, w_h)
    return np.concatenate([np.asarray(header, float)] + [np.asarray(a, float).ravel() for a in parts])


def pack_controller(controller):
    """One float row for a ``GeometricPID`` (PID or PD) or a ``FiniteTimePFL``."""
    if not isinstance(controller, (GeometricPID, FiniteTimePFL)):
        raise TypeError(f"the compiled path has no kernel for {type(controller).__name__}")
    nominal = controller.nominal
    limit = math.inf if controller.torque_limit is None else float(controller.torque_limit)
    kp = kd = ki = metric = reset = alpha = epsilon = 0.0
    metric_parameters = (0.0,) * 5
    if isinstance(controller, GeometricPID):
        kind = KIND_GEOMETRIC
        kp, kd, ki = controller.kp, controller.kd, controller.ki
        metric = METRIC_PAPER if controller.metric == "paper" else METRIC_IDENTITY
        reset = float(controller.integral_at_impact == "reset")
        if controller.metric == "paper":
            metric_parameters = (nominal.m, nominal.M_H, nominal.M_T, nominal.l, nominal.r)
    else:
        kind = KIND_FINITE_TIME
        alpha, epsilon = controller.alpha, controller.epsilon
    H = np.asarray(controller.outputs.H, float)
    header = [kind, controller.n_states, limit, float(controller.saturate), kp, kd, ki, metric, reset,
              H.shape[0], H.shape[1], *metric_parameters, alpha, epsilon]
    return np.concatenate((np.asarray(header, float), H.ravel(), np.asarray(controller.outputs.ref, float),
                           pack_plant(nominal)))


def pack_options(options):
    checks = options.impact_checks
    friction = math.nan if checks.friction is None else float(checks.friction)
    return np.array([options.rtol, options.atol, options.event_tol, options.max_step_time,
                     options.fall_hip_height, float(checks.positive_normal_impulse), friction,
                     float(checks.stance_foot_lifts), options.sample_dt or 0.0, H_MIN,
                     float(options.max_rk_steps)])


@njit(cache=True)
def _take(p, o, size):
    return p[o:o + size], o + size


@njit(cache=True)
def plant_views(p):
    """The ``Plant`` named tuple of views into a packed plant row (plus ``cos``, ``sin`` of the slope)."""
    n, K, m = int(p[0]), int(p[1]), int(p[2])
    o = PLANT_HEADER
    W, o = _take(p, o, n * n)
    w, o = _take(p, o, n)
    J, o = _take(p, o, n)
    A, o = _take(p, o, K * n)
    hip, o = _take(p, o, n)
    foot, o = _take(p, o, n)
    B, o = _take(p, o, n * m)
    R, o = _take(p, o, n * n)
    W_h, o = _take(p, o, n * n)
    w_h, o = _take(p, o, n)
    return Plant(n, m, p[3], p[4], p[5], W.reshape((n, n)), w, J, A.reshape((K, n)), hip, foot,
                 B.reshape((n, m)), R.reshape((n, n)), W_h.reshape((n, n)), w_h, math.cos(p[4]), math.sin(p[4]))


@njit(cache=True)
def controller_views(c):
    """The ``Controller`` named tuple of views into a packed controller row."""
    p_out, n = int(c[9]), int(c[10])
    o = CONTROLLER_HEADER
    H, o = _take(c, o, p_out * n)
    ref, o = _take(c, o, p_out)
    return Controller(c[0], int(c[1]), c[2], c[3] != 0.0, c[4], c[5], c[6], c[7], c[8] != 0.0, c[11:16],
                      c[16], c[17], H.reshape((p_out, n)), ref, plant_views(c[o:]))


@njit(cache=True)
def options_views(o):
    return Options(o[0], o[1], o[2], o[3], o[4], o[5] != 0.0, o[6], o[7] != 0.0, o[8], o[9], int(o[10]))
