"""Robot files: a planar biped described in TOML, checked key by key.

A robot file (the built-in ones are in ``robots/`` beside this module)::

    name = "three-link"
    description = "..."
    g = 9.81                       # m/s^2 (optional)

    [parameters]                   # named numbers that link fields may use in arithmetic
    m = 1.0                        # (scenarios override them: robot.m, plant.scale.m)
    r = 1.0

    [hip]
    mass = "M_H"                   # point mass at the hip, kg (optional)

    [[leg]]                        # one leg's segments from the hip down; both legs alike
    name = "leg"
    length = "r"                   # m
    mass = "m"                     # kg
    com = "r / 2"                  # m from the segment's upper joint, along it
    com_across = 0.0               # m across it, positive forward (optional)
    inertia = 0.0                  # kg m^2 about the centre of mass (optional)

    [[body]]                       # links above the hip, each hung from "hip" or an earlier body
    name = "torso"
    length = "l"
    mass = "M_T"
    com = "l"                      # m from the joint with its parent

    [[actuator]]
    name = "hip"
    between = ["leg", "torso"]     # positive on the second link, negative on the first
    gear_ratio = 50                # optional: for the motor's reflected inertia
    rotor_inertia = 3.32e-4        # optional, kg m^2
    range_deg = [-120, 30]         # optional: the joint's range of motion, its angle (the second
                                   # link's less the first's) in deg; gait design keeps the gait inside it

    [foot]                         # optional: a foot below the lowest segment (at the ankle), both legs alike
    name = "foot"                  # its link (default "foot")
    ankle_height = "h_a"           # m, the ankle above the sole
    toe = "l_toe"                  # m, the toe ahead of the ankle along the sole: the leg's end point
    heel = "l_heel"                # m, the heel behind the ankle: the contacts "stance heel", "swing heel"
    mass = "m_f"                   # kg
    com_ahead = 0.05               # m ahead of the ankle (optional)
    com_height = 0.03              # m above the sole (optional)
    inertia = 0.004                # kg m^2 about the centre of mass (optional)

    [[contact]]                    # optional: a named point that a domain may hold on the ground
    name = "heel"                  # on a leg segment, one per leg: "stance heel", "swing heel"
    link = "leg"                   # a leg segment or a body
    along = "r"                    # m from the link's joint (a segment's upper one, as com), along it
    across = -0.05                 # m across it, positive forward (optional)

    [outputs]                      # optional defaults for a scenario's virtual constraints
    H0 = [[0, 0, 1], [1, 1, 0]]
    phase = [1, 0, 0]

A rimless wheel is one rigid body instead of legs (``tree.build_wheel``)::

    [wheel]
    spokes = 8
    length = "L"                   # m, each spoke
    hub_mass = "M"                 # kg, all of it at the hub
    inertia = 0.0                  # kg m^2 about the hub (optional)

Every robot has the contacts ``"stance foot"`` (pinned at the origin) and ``"swing foot"`` (a
wheel: ``"spoke 0"`` .. ``"spoke N-1"``); with a ``[foot]`` they are its toes, and its heels are
``"stance heel"`` and ``"swing heel"``; ``[[contact]]`` names more. An ankle is an
``[[actuator]]`` between the foot and the segment above it (none: a passive ankle). The coordinates, their
order and the geometry are those of ``tree``.
"""

import math
from importlib import resources

from ..toml_files import builtin_names, read_toml
from .tree import InvalidParameter

ROBOTS = resources.files(__package__).joinpath("robots")

TOP_KEYS = ("name", "description", "reference", "g", "parameters", "hip", "leg", "foot", "body", "actuator",
            "contact", "outputs", "wheel")
WHEEL_KEYS = ("spokes", "length", "hub_mass", "inertia")
LINK_KEYS = ("name", "length", "mass", "com", "com_across", "inertia")
FOOT_KEYS = ("name", "ankle_height", "toe", "heel", "mass", "com_ahead", "com_height", "inertia")
BODY_KEYS = LINK_KEYS + ("parent",)
ACTUATOR_KEYS = ("name", "between", "gear_ratio", "rotor_inertia", "range_deg")
CONTACT_KEYS = ("name", "link", "along", "across")
OUTPUT_KEYS = ("H0", "phase")
#: the contacts every legged robot has
FEET = ("stance foot", "swing foot")


def builtin_robots():
    return builtin_names(ROBOTS)


def _check_keys(item, allowed, where):
    if not isinstance(item, dict):
        raise InvalidParameter(f"{where}: expected a table")
    unknown = [k for k in item if k not in allowed]
    if unknown:
        raise InvalidParameter(f"{where}: unknown key {unknown[0]!r}; known keys: {', '.join(allowed)}")


def _name(item, where, taken, reserved=("hip",)):
    name = item.get("name")
    if not isinstance(name, str) or not name:
        raise InvalidParameter(f"{where}: missing 'name'")
    if name in taken or name in reserved:
        raise InvalidParameter(f"{where}: the name {name!r} is taken")
    taken.add(name)
    return name


def validate_robot(data, source):
    """The description (a dict) of a robot file, its structure checked; values are checked when
    the tree is built with concrete parameters."""
    _check_keys(data, TOP_KEYS, source)
    if not isinstance(data.get("name"), str):
        raise InvalidParameter(f"{source}: missing 'name'")
    params = data.get("parameters", {})
    _check_keys(params, tuple(params), f"{source} [parameters]")
    for key, value in params.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise InvalidParameter(f"{source} [parameters] {key}: expected a finite number, got {value!r}")
    if "wheel" in data:
        _check_keys(data["wheel"], WHEEL_KEYS, f"{source} [wheel]")
        others = [k for k in ("hip", "leg", "foot", "body", "actuator", "contact") if k in data]
        if others:
            raise InvalidParameter(f"{source}: a [wheel] is one rigid body; it takes no {others[0]!r}")
        _check_outputs(data, 1, source)
        return _check_g(data, source)
    legs = data.get("leg")
    if not isinstance(legs, list) or not legs:
        raise InvalidParameter(f"{source}: a robot needs at least one [[leg]] segment")
    taken = set()
    for k, seg in enumerate(legs):
        _check_keys(seg, LINK_KEYS, f"{source} leg[{k}]")
        _name(seg, f"{source} leg[{k}]", taken)
    for k, body in enumerate(data.get("body", [])):
        _check_keys(body, BODY_KEYS, f"{source} body[{k}]")
        _name(body, f"{source} body[{k}]", taken)
    if "foot" in data:
        _check_keys(data["foot"], FOOT_KEYS, f"{source} [foot]")
        data["foot"].setdefault("name", "foot")
        _name(data["foot"], f"{source} [foot]", taken)
        for key in ("ankle_height", "toe", "heel"):
            if key not in data["foot"]:
                raise InvalidParameter(f"{source} [foot]: missing {key!r} (a foot stands on its heel and toe)")
    _check_keys(data.get("hip", {}), ("mass",), f"{source} [hip]")
    links = {seg["name"] for seg in _segments(data)} | {b["name"] for b in data.get("body", [])}
    actuators = set()
    for k, act in enumerate(data.get("actuator", [])):
        where = f"{source} actuator[{k}]"
        _check_keys(act, ACTUATOR_KEYS, where)
        _name(act, where, actuators, reserved=())
        between = act.get("between")
        if not (isinstance(between, list) and len(between) == 2 and all(b in links for b in between)):
            raise InvalidParameter(f"{where}.between: expected two link names of {sorted(links)}, got {between!r}")
        if between[0] == between[1]:
            raise InvalidParameter(f"{where}.between: a joint needs two different links, got {between!r}")
        if "range_deg" in act:
            _check_range(act["range_deg"], f"{where}.range_deg")
    _check_contacts(data, source)
    _check_outputs(data, 2 * len(_segments(data)) + len(data.get("body", [])), source)
    return _check_g(data, source)


def _segments(data):
    """A leg's segments from the hip down: the ``[[leg]]`` tables, then the ``[foot]``."""
    return data["leg"] + ([data["foot"]] if "foot" in data else [])


def _check_range(value, where):
    """A joint's range of motion: two angles in degrees, increasing, within one turn."""
    ok = (isinstance(value, list) and len(value) == 2
          and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value))
    if not ok:
        raise InvalidParameter(f"{where}: expected [low, high] in degrees, got {value!r}")
    if not value[0] < value[1]:
        raise InvalidParameter(f"{where}: the low end must lie below the high, got {value!r}")
    if max(abs(v) for v in value) > 360:
        raise InvalidParameter(f"{where}: angles in degrees within one turn, got {value!r}")


def _check_contacts(data, source):
    """``[[contact]]``: each named, on a link of the robot, its names (one per leg on a segment)
    none of another contact's."""
    segments = [seg["name"] for seg in _segments(data)]
    bodies = [b["name"] for b in data.get("body", [])]
    taken = set(FEET) | ({"stance heel", "swing heel"} if "foot" in data else set())
    for k, contact in enumerate(data.get("contact", [])):
        where = f"{source} contact[{k}]"
        _check_keys(contact, CONTACT_KEYS, where)
        link = contact.get("link")
        if link not in segments + bodies:
            raise InvalidParameter(f"{where}.link: expected a link of {segments + bodies}, got {link!r}")
        if "along" not in contact:
            raise InvalidParameter(f"{where}: missing 'along'")
        name = contact.get("name")
        if not isinstance(name, str) or not name:
            raise InvalidParameter(f"{where}: missing 'name'")
        names = [f"{leg} {name}" for leg in ("stance", "swing")] if link in segments else [name]
        clash = [x for x in names if x in taken]
        if clash:
            raise InvalidParameter(f"{where}: the contact name {clash[0]!r} is taken")
        taken.update(names)


def _check_outputs(data, n, source):
    outputs = data.get("outputs", {})
    _check_keys(outputs, OUTPUT_KEYS, f"{source} [outputs]")
    if "phase" in outputs and (not isinstance(outputs["phase"], list) or len(outputs["phase"]) != n):
        raise InvalidParameter(f"{source} [outputs] phase: expected {n} numbers (one per coordinate)")
    if "H0" in outputs and (not isinstance(outputs["H0"], list)
                            or any(not isinstance(r, list) or len(r) != n for r in outputs["H0"])):
        raise InvalidParameter(f"{source} [outputs] H0: expected rows of {n} numbers (one per coordinate)")


def _check_g(data, source):
    g = data.get("g", 9.81)
    if isinstance(g, bool) or not isinstance(g, (int, float)) or not g > 0:
        raise InvalidParameter(f"{source}: g must be a positive number, got {g!r}")
    return data


def load_robot_file(name_or_path):
    """A built-in robot by name (see ``builtin_robots``) or a robot TOML file by path: its
    validated description."""
    data, source, _ = read_toml(name_or_path, ROBOTS, "robot", InvalidParameter)
    return validate_robot(data, source)
