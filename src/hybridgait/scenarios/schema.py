"""The scenario file format: sections, keys, types and physical ranges, with clear errors.

A scenario is a TOML file with the sections below. Angles are in degrees at this edge
(keys ending in ``_deg``) and radians everywhere inside the library. Every key is checked:
an unknown key, a wrong type or a non-physical value raises ``ScenarioError`` naming the key.
The keys of ``[robot]`` and ``[plant.scale]`` are the chosen robot's parameters; those of
``[controller]`` include every registered controller's parameters. Defaults come from where
they are defined: the robot file, the controller classes, ``sim.options``.
"""

import dataclasses
import math

from ..control import CONTROLLER_KINDS, controller_parameters
from ..control.outputs import KINDS as OUTPUT_KINDS
from ..model.impact import ImpactChecks
from ..sim.domains import EXITS as DOMAIN_EXITS
from ..sim.options import MAX_STEP_TIME, MAX_STEPS, METHODS, MIN_SAMPLE_DT, MIN_STEP, SCUFFING, SimulationOptions
from ..terrain import DISTRIBUTIONS, VARY
from ..terrain import KINDS as TERRAIN_KINDS
from .profiles import PROFILE_KEYS, PROFILES


class ScenarioError(ValueError):
    """A scenario that cannot be run, with a message naming the key and the problem."""


def accepting(rule, check):
    """``check`` with ``check.rule``: what it accepts, in words (the file-format pages show it)."""
    check.rule = rule
    return check


def _number(key, value):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ScenarioError(f"{key}: expected a number, got {value!r}")
    if not math.isfinite(value):
        raise ScenarioError(f"{key}: must be finite, got {value!r}")
    return float(value)


def number(key, value):
    return _number(key, value)


number.rule = "a number"


def positive(key, value):
    v = _number(key, value)
    if v <= 0:
        raise ScenarioError(f"{key}: must be positive, got {v:g}")
    return v


positive.rule = "a number > 0"


def non_negative(key, value):
    v = _number(key, value)
    if v < 0:
        raise ScenarioError(f"{key}: must not be negative, got {v:g}")
    return v


non_negative.rule = "a number >= 0"


MAX_FRICTION = 100.0   # a Coulomb coefficient beyond any floor's (rubber on concrete is about 1)


def friction_coefficient(key, value):
    """A Coulomb coefficient: in ``[0, MAX_FRICTION]``, or ``inf`` (the foot never slips, yet the
    floor still cannot pull it: the walk ends ``stance_foot_lifts`` where the normal force vanishes)."""
    if isinstance(value, float) and value == math.inf:
        return value
    v = non_negative(key, value)
    if v > MAX_FRICTION:
        raise ScenarioError(f"{key}: must be at most {MAX_FRICTION:g}, or inf for a floor that never slips; got {v:g}")
    return v


friction_coefficient.rule = f"a number in [0, {MAX_FRICTION:g}], or inf"


def open_unit_interval(key, value):
    v = _number(key, value)
    if not 0 < v < 1:
        raise ScenarioError(f"{key}: must lie in (0, 1), got {v:g}")
    return v


open_unit_interval.rule = "a number in (0, 1)"


def at_least(low):
    def check(key, value):
        v = _number(key, value)
        if not v >= low:
            raise ScenarioError(f"{key}: must be at least {low:g}, got {v:g}")
        return v
    return accepting(f"a number >= {low:g}", check)


def positive_at_most(high):
    def check(key, value):
        v = positive(key, value)
        if v > high:
            raise ScenarioError(f"{key}: must be at most {high:g}, got {v:g}")
        return v
    return accepting(f"a number in (0, {high:g}]", check)


def angle_deg(limit):
    def check(key, value):
        v = _number(key, value)
        if abs(v) > limit:
            raise ScenarioError(f"{key}: {v:g} deg is outside [-{limit:g}, {limit:g}] deg "
                                f"(angles in scenario files are in degrees)")
        return v
    return accepting(f"degrees in [-{limit:g}, {limit:g}]", check)


def optional(check):
    def opt(key, value):
        if value is None or value == "none":
            return None
        return check(key, value)
    return accepting(f'{check.rule}, or "none"', opt)


def integer(low, high=None):
    def check(key, value):
        if isinstance(value, bool) or not isinstance(value, int):
            raise ScenarioError(f"{key}: expected an integer, got {value!r}")
        if value < low:
            raise ScenarioError(f"{key}: must be at least {low}, got {value}")
        if high is not None and value > high:
            raise ScenarioError(f"{key}: must be at most {high}, got {value}")
        return value
    return accepting(f"an integer >= {low}" if high is None else f"an integer in [{low}, {high}]", check)


def from_profile(check):
    """``check``, or the value ``"profile"``: the ``[limits]`` profile's (see ``profiles``)."""
    def checked(key, value):
        return "profile" if value == "profile" else check(key, value)
    return accepting(f'{check.rule}, or "profile"', checked)


def choice(options):
    def check(key, value):
        if value not in options:
            raise ScenarioError(f"{key}: must be one of {', '.join(options)}; got {value!r}")
        return value
    return accepting("one of " + ", ".join(f'"{o}"' for o in options), check)


def boolean(key, value):
    if not isinstance(value, bool):
        raise ScenarioError(f"{key}: expected true or false, got {value!r}")
    return value


boolean.rule = "true or false"


def text(key, value):
    if not isinstance(value, str):
        raise ScenarioError(f"{key}: expected a string, got {value!r}")
    return value


text.rule = "a string"


def vector(element, length=None):
    def check(key, value):
        if not isinstance(value, (list, tuple)) or (length is not None and len(value) != length):
            what = f"a list of {length} numbers" if length is not None else "a list of numbers"
            raise ScenarioError(f"{key}: expected {what}, got {value!r}")
        return [element(f"{key}[{i}]", v) for i, v in enumerate(value)]
    return accepting(f"a list of {'' if length is None else f'{length} '}values, each {element.rule}", check)


def matrix(element):
    def check(key, value):
        if not isinstance(value, (list, tuple)) or not value or not all(isinstance(r, (list, tuple)) for r in value) \
                or len({len(r) for r in value}) != 1:
            raise ScenarioError(f"{key}: expected a list of rows of equal length, got {value!r}")
        return [[element(f"{key}[{i}][{j}]", v) for j, v in enumerate(r)] for i, r in enumerate(value)]
    return accepting(f"a list of rows of equal length, each value {element.rule}", check)


_RULES = {"number": number, "positive": positive, "non_negative": non_negative,
          "open_unit_interval": open_unit_interval}


def _parameter_check(spec):
    return choice(spec.rule) if isinstance(spec.rule, tuple) else _RULES[spec.rule]


DOMAIN_KEYS = ("name", "exit", "exit_deg", "holds", "gains", "outputs", "controlled", "torque_curves")
TORQUE_CURVE_KEYS = ("motor", "bezier_nm")
#: the keys of ``[outputs]`` that a domain's own ``outputs`` table may change (not their kind or sizes)
DOMAIN_OUTPUT_KEYS = ("values_deg", "torso_ref_deg", "coefficients", "alpha_deg", "theta_plus_deg", "theta_minus_deg")


def _table_keys(table, known, required, where):
    """Refuse a table with a key not in ``known`` or without one of ``required``, naming it."""
    unknown = [k for k in table if k not in known]
    if unknown:
        raise ScenarioError(f"{where}: unknown key {unknown[0]!r}; known keys: {', '.join(known)}")
    missing = [k for k in required if k not in table]
    if missing:
        raise ScenarioError(f"{where}: missing {missing[0]!r}")


def domain_tables(key, value):
    """``[[domain]]`` tables: each a name, its exit (``"phase"`` at ``exit_deg``; ``"touches"``,
    the next domain's held contact touching the ground; ``"held_lifts"`` in a domain that
    ``holds`` a contact, ``"stance_lifts"`` in one that holds the swing foot; the step's guard,
    ``"step_end"``, for the last), the contacts it holds besides the stance foot, the
    controller parameters that differ in it (``gains``, checked when the controller is built)
    and, past the first domain (whose outputs are ``[outputs]``), keys of ``[outputs]`` that
    differ in it (``outputs``: ``DOMAIN_OUTPUT_KEYS``); in a domain that holds a contact, the
    outputs it controls (``controlled``: rows from 0, checked with the robot and the controller,
    ``sim.domains.controlled_rows``) and the motors that follow a torque curve of its phase
    (``torque_curves``, ``torque_curve_tables``)."""
    if not isinstance(value, list) or not value or not all(isinstance(d, dict) for d in value):
        raise ScenarioError(f"{key}: expected [[domain]] tables, one per domain of the step")
    out = []
    for i, d in enumerate(value):
        where = f"domain[{i}]"
        _table_keys(d, DOMAIN_KEYS, ("name", "exit"), where)
        text(f"{where}.name", d["name"])
        choice(DOMAIN_EXITS)(f"{where}.exit", d["exit"])
        holds = vector(text)(f"{where}.holds", d.get("holds", []))       # the robot's contacts: checked with it
        if (d["exit"] == "phase") != ("exit_deg" in d):
            raise ScenarioError(f"{where}.exit_deg: " + ("required for exit = \"phase\"" if d["exit"] == "phase"
                                                         else "only for exit = \"phase\""))
        gains = d.get("gains", {})
        if not isinstance(gains, dict):
            raise ScenarioError(f"{where}.gains: expected a table of the controller's parameters")
        outputs = d.get("outputs", {})
        if not isinstance(outputs, dict):
            raise ScenarioError(f"{where}.outputs: expected a table of keys of [outputs]")
        if outputs and i == 0:
            raise ScenarioError(f"{where}.outputs: the first domain's outputs are [outputs]; a later domain may "
                                "change them")
        unknown = [k for k in outputs if k not in DOMAIN_OUTPUT_KEYS]
        if unknown:
            raise ScenarioError(f"{where}.outputs: unknown key {unknown[0]!r}; a domain may change "
                                f"{', '.join(DOMAIN_OUTPUT_KEYS)}")
        outputs = {k: SCHEMA["outputs"][k](f"{where}.outputs.{k}", v) for k, v in outputs.items()}
        controlled = d.get("controlled")       # (None where parsed before: all outputs)
        controlled = None if controlled is None else tuple(vector(integer(0))(f"{where}.controlled", controlled))
        out.append({"name": d["name"], "exit": d["exit"], "gains": dict(gains), "holds": holds, "outputs": outputs,
                    "controlled": controlled,
                    "torque_curves": torque_curve_tables(f"{where}.torque_curves", d.get("torque_curves", [])),
                    **({"exit_deg": angle_deg(180.0)(f"{where}.exit_deg", d["exit_deg"])} if "exit_deg" in d else {})})
    return out


domain_tables.rule = "[[domain]] tables (name, exit, exit_deg, holds, gains, outputs, controlled, torque_curves)"


def torque_curve_tables(key, value):
    """A domain's ``torque_curves``: tables ``{motor = k, bezier_nm = [...]}``, the motor (from 0,
    in the robot's order, ``B``'s columns) and its curve's control points in N m (checked with the
    robot and the outputs: ``sim.domains.check_torque_curves``), as such tables."""
    if not isinstance(value, list) or not all(isinstance(t, dict) for t in value):
        raise ScenarioError(f"{key}: expected a list of tables {{ motor = 4, bezier_nm = [...] }}")
    out = []
    for i, t in enumerate(value):
        where = f"{key}[{i}]"
        _table_keys(t, TORQUE_CURVE_KEYS, TORQUE_CURVE_KEYS, where)
        points = vector(number)(f"{where}.bezier_nm", t["bezier_nm"])
        if not points:
            raise ScenarioError(f"{where}.bezier_nm: at least one control point")
        out.append({"motor": integer(0)(f"{where}.motor", t["motor"]), "bezier_nm": list(points)})
    return out

CONTROLLER_PARAMETERS = controller_parameters()
SIMULATION = {f.name: f.default for f in dataclasses.fields(SimulationOptions) if f.name != "impact_checks"}
IMPACT = {f.name: f.default for f in dataclasses.fields(ImpactChecks)}

#: sections whose keys are the robot's parameters (checked once the robot is known)
ROBOT_PARAMETER_SECTIONS = ("robot", "plant.scale")

SCHEMA = {
    "": {"name": text, "description": text, "reading": text, "domain": domain_tables},
    "robot": {"name": text, "g": positive, "reflected_inertia": from_profile(boolean)},
    "plant": {},
    "plant.scale": {},
    "terrain": {"kind": choice(TERRAIN_KINDS), "slope_deg": angle_deg(60.0), "x_m": vector(number),
                "height_m": vector(number), "vary": choice(VARY), "distribution": choice(DISTRIBUTIONS),
                "sigma_deg": non_negative, "sigma_m": non_negative, "low_deg": angle_deg(60.0),
                "high_deg": angle_deg(60.0), "low_m": number, "high_m": number,
                "values_deg": vector(angle_deg(60.0)), "values_m": vector(number), "seed": integer(0, 2 ** 53 - 1)},
    "controller": {"kind": choice(CONTROLLER_KINDS), "slope_deg": angle_deg(60.0),
                   **{k: _parameter_check(spec) for k, spec in CONTROLLER_PARAMETERS.items()}},
    "outputs": {"kind": choice(tuple(OUTPUT_KINDS)), "H0": matrix(number), "phase": vector(number),
                "values_deg": vector(angle_deg(360.0)), "torso_ref_deg": optional(angle_deg(180.0)),
                "coefficients": matrix(number), "alpha_deg": matrix(angle_deg(360.0)),
                "theta_plus_deg": angle_deg(180.0), "theta_minus_deg": angle_deg(180.0),
                "impact_invariant": boolean},
    "gait": {"guard": choice(("switch", "foot")), "switch_deg": angle_deg(60.0), "min_step_m": positive},
    "initial": {"phase": choice(("swing", "pre-impact")), "q_deg": vector(angle_deg(180.0)),
                "dq": vector(number), "zero_dynamics_dtheta": number, "domain": text},
    "simulation": {"steps": integer(1, MAX_STEPS), "rtol": positive, "atol": positive,
                   "event_tol": positive, "max_step_time": positive_at_most(MAX_STEP_TIME),
                   "fall_hip_height": non_negative, "sample_dt": optional(at_least(MIN_SAMPLE_DT)),
                   "max_rk_steps": integer(1), "method": choice(METHODS)},
    "impact": {"check_normal_impulse": boolean, "check_stance_foot_lifts": boolean},
    "limits": {"profile": choice(PROFILES)},
    "contact": {"friction": from_profile(optional(friction_coefficient)), "scuffing": from_profile(choice(SCUFFING)),
                "clearance_m": from_profile(non_negative)},
    "actuator": {"torque_limit": from_profile(optional(positive)), "saturate": from_profile(boolean),
                 "speed_limit": from_profile(optional(positive))},
}

DEFAULTS = {
    "": {"description": "", "reading": ""},
    "robot": {"name": "three-link"},
    "plant": {},
    "plant.scale": {},
    "terrain": {"kind": "slope", "slope_deg": 0.0, "vary": "slope", "distribution": "normal", "seed": 0},
    "controller": {"kind": "geometric-pid", "slope_deg": 0.0,
                   **{k: spec.default for k, spec in CONTROLLER_PARAMETERS.items()}},
    "outputs": {"kind": "constant", "torso_ref_deg": None, "impact_invariant": False},
    "gait": {"guard": "switch", "switch_deg": 15.0, "min_step_m": MIN_STEP},
    "initial": {"phase": "swing"},
    "simulation": {**SIMULATION, "steps": 30, "sample_dt": 0.005},
    "impact": {"check_normal_impulse": IMPACT["positive_normal_impulse"],
               "check_stance_foot_lifts": IMPACT["stance_foot_lifts"]},
    "limits": {"profile": "ideal"},
    "contact": {},
    "actuator": {},
}
for _section, _key in PROFILE_KEYS:
    DEFAULTS[_section][_key] = "profile"

REQUIRED = {"": ("name",)}

#: keys that moved, with where to
MOVED = {("controller", "torso_ref_deg"): "outputs.torso_ref_deg",
         ("controller", "torque_limit"): "actuator.torque_limit",
         ("controller", "saturate"): "actuator.saturate",
         ("impact", "friction"): "contact.friction",
         ("plant", "slope_deg"): "terrain.slope_deg"}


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


def validate(data, robot_parameters):
    """Check a parsed scenario and return it complete (defaults filled), as flat sections.

    ``robot_parameters(name)`` gives the parameters (name -> default) of a robot by name or path.
    """
    flat = flatten(data)
    out = {section: dict(values) for section, values in DEFAULTS.items()}
    for section in SCHEMA:
        out.setdefault(section, {})
    robot_name = flat.get(("robot", "name"), DEFAULTS["robot"]["name"])
    params = robot_parameters(text("robot.name", robot_name))
    for (section, key), value in flat.items():
        dotted = f"{section}.{key}" if section else key
        if (section, key) in MOVED:
            raise ScenarioError(f"{dotted} is now {MOVED[(section, key)]}")
        checks = SCHEMA[section]
        if section in ROBOT_PARAMETER_SECTIONS and key not in checks:
            if key not in params:
                raise ScenarioError(f"unknown key {dotted!r}: robot {robot_name!r} has the parameters "
                                    f"{', '.join(params) or '(none)'}")
            out[section][key] = (positive if section == "plant.scale" else number)(dotted, value)
            continue
        if key not in checks:
            raise ScenarioError(f"unknown key {dotted!r}" + (f" in [{section}]" if section else "")
                                + f"; known keys: {', '.join(checks)}")
        out[section][key] = checks[key](dotted, value)
    for section, keys in REQUIRED.items():
        for key in keys:
            if key not in out[section]:
                raise ScenarioError(f"missing required key {(section + '.' if section else '') + key!r}")
    return out
