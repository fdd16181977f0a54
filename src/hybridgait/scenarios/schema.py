"""The scenario file format: sections, keys, types and physical ranges, with clear errors.

A scenario is a TOML file with the sections below. Angles are in degrees at this edge
(keys ending in ``_deg``) and radians everywhere inside the library. Every key is checked:
an unknown key, a wrong type or a non-physical value raises ``ScenarioError`` naming the key.
"""

import math

from ..control import CONTROLLER_KINDS, METRICS
from ..control.base import INTEGRAL_AT_IMPACT


class ScenarioError(ValueError):
    """A scenario that cannot be run, with a message naming the key and the problem."""


def _number(key, value):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ScenarioError(f"{key}: expected a number, got {value!r}")
    if not math.isfinite(value):
        raise ScenarioError(f"{key}: must be finite, got {value!r}")
    return float(value)


def positive(key, value):
    v = _number(key, value)
    if v <= 0:
        raise ScenarioError(f"{key}: must be positive, got {v:g}")
    return v


def non_negative(key, value):
    v = _number(key, value)
    if v < 0:
        raise ScenarioError(f"{key}: must not be negative, got {v:g}")
    return v


def number(key, value):
    return _number(key, value)


def angle_deg(limit):
    def check(key, value):
        v = _number(key, value)
        if abs(v) > limit:
            raise ScenarioError(f"{key}: {v:g} deg is outside [-{limit:g}, {limit:g}] deg "
                                f"(angles in scenario files are in degrees)")
        return v
    return check


def optional(check):
    def opt(key, value):
        if value is None or value == "none":
            return None
        return check(key, value)
    return opt


def integer(low):
    def check(key, value):
        if isinstance(value, bool) or not isinstance(value, int):
            raise ScenarioError(f"{key}: expected an integer, got {value!r}")
        if value < low:
            raise ScenarioError(f"{key}: must be at least {low}, got {value}")
        return value
    return check


def choice(options):
    def check(key, value):
        if value not in options:
            raise ScenarioError(f"{key}: must be one of {', '.join(options)}; got {value!r}")
        return value
    return check


def boolean(key, value):
    if not isinstance(value, bool):
        raise ScenarioError(f"{key}: expected true or false, got {value!r}")
    return value


def text(key, value):
    if not isinstance(value, str):
        raise ScenarioError(f"{key}: expected a string, got {value!r}")
    return value


def vector(length, element):
    def check(key, value):
        if not isinstance(value, (list, tuple)) or len(value) != length:
            raise ScenarioError(f"{key}: expected a list of {length} numbers, got {value!r}")
        return [element(f"{key}[{i}]", v) for i, v in enumerate(value)]
    return check


PARAMETERS = ("m", "M_H", "M_T", "l", "r", "leg_inertia", "torso_inertia")

SCHEMA = {
    "": {"name": text, "description": text, "reading": text},
    "robot": {"m": positive, "M_H": non_negative, "M_T": positive, "l": positive, "r": positive,
              "g": positive, "leg_inertia": non_negative, "torso_inertia": non_negative},
    "plant": {"slope_deg": angle_deg(60.0)},
    "plant.scale": {p: positive for p in PARAMETERS},
    "controller": {"kind": choice(CONTROLLER_KINDS), "slope_deg": angle_deg(60.0),
                   "torso_ref_deg": angle_deg(180.0), "kp": positive, "kd": positive,
                   "ki": non_negative, "metric": choice(METRICS),
                   "integral_at_impact": choice(INTEGRAL_AT_IMPACT), "alpha": positive,
                   "epsilon": positive, "torque_limit": optional(positive), "saturate": boolean},
    "gait": {"switch_deg": angle_deg(60.0)},
    "initial": {"phase": choice(("swing", "pre-impact")), "q_deg": vector(3, angle_deg(180.0)),
                "dq": vector(3, number)},
    "simulation": {"steps": integer(1), "rtol": positive, "atol": positive,
                   "event_tol": positive, "max_step_time": positive,
                   "fall_hip_height": non_negative, "sample_dt": optional(positive),
                   "max_rk_steps": integer(1)},
    "impact": {"check_normal_impulse": boolean, "friction": optional(non_negative),
               "check_stance_foot_lifts": boolean},
}

DEFAULTS = {
    "": {"description": "", "reading": ""},
    "robot": {"m": 1.0, "M_H": 1.0, "M_T": 3.0, "l": 0.75, "r": 1.0, "g": 9.81,
              "leg_inertia": 0.0, "torso_inertia": 0.0},
    "plant": {"slope_deg": 0.0},
    "plant.scale": {p: 1.0 for p in PARAMETERS},
    "controller": {"kind": "geometric-pid", "slope_deg": 0.0, "torso_ref_deg": 105.0,
                   "kp": 1500.0, "kd": 1250.0, "ki": 120.0, "metric": "paper",
                   "integral_at_impact": "keep", "alpha": 0.9, "epsilon": 0.1,
                   "torque_limit": None, "saturate": True},
    "gait": {"switch_deg": 15.0},
    "initial": {"phase": "swing"},
    "simulation": {"steps": 30, "rtol": 1e-9, "atol": 1e-10, "event_tol": 1e-12,
                   "max_step_time": 5.0, "fall_hip_height": 0.5, "sample_dt": 0.005,
                   "max_rk_steps": 50_000},
    "impact": {"check_normal_impulse": True, "friction": None, "check_stance_foot_lifts": True},
}

REQUIRED = {"": ("name",), "initial": ("q_deg", "dq")}


def flatten(data, prefix=""):
    """``{"plant": {"scale": {"m": 2}}}`` -> ``{("plant.scale", "m"): 2}``, sections checked."""
    items = {}
    for key, value in data.items():
        section = f"{prefix}.{key}" if prefix else key
        if isinstance(value, dict):
            if section not in SCHEMA:
                raise ScenarioError(f"unknown section [{section}]; known: "
                                    + ", ".join(f"[{s}]" for s in SCHEMA if s))
            items.update(flatten(value, section))
        else:
            items[(prefix, key)] = value
    return items


def validate(data):
    """Check a parsed scenario and return it complete (defaults filled), as nested sections."""
    flat = flatten(data)
    out = {section: dict(values) for section, values in DEFAULTS.items()}
    for section in SCHEMA:
        out.setdefault(section, {})
    for (section, key), value in flat.items():
        checks = SCHEMA[section]
        dotted = f"{section}.{key}" if section else key
        if key not in checks:
            raise ScenarioError(f"unknown key {dotted!r}" + (f" in [{section}]" if section else "")
                                + f"; known keys: {', '.join(checks)}")
        out[section][key] = checks[key](dotted, value)
    for section, keys in REQUIRED.items():
        for key in keys:
            if key not in out[section]:
                raise ScenarioError(f"missing required key {(section + '.' if section else '') + key!r}")
    return out
