"""A planar biped as a tree of rigid links, from its description (a robot file).

A robot file describes the *physical* robot: the segments of one leg from the hip down to
the foot (both legs alike), the links above the hip (a torso, ...), point masses at the hip,
and the actuated joints. This module turns it into the constant arrays of the equations of
motion in absolute angles (``kernels``), for the swing phase with the stance foot pinned at
the origin of the surface frame.

Coordinates ``q``, each an absolute angle from the surface normal, positive in the walking
direction: the stance leg's segments from the foot up, the swing leg's segments from the hip
down, then the bodies in file order. A segment's angle is the direction from its lower end to
its upper end (for a leg: towards the hip); a body's, from the joint with its parent to its
far end. With ``e(t) = (sin t, cos t)`` every point of the robot is then
``p = sum_i a_i e(q_i)`` for a constant row ``a``:

* stance segment ``k`` (from the foot): lower end ``sum_{j<k} L_j e(q_j)``, upper end ``+ L_k e(q_k)``;
  the hip is the upper end of the last one;
* swing segment ``k`` (from the hip): upper end the lower end of the one above, lower end
  ``- L_k e(q_k)``; the swing foot is the lower end of the last one;
* body ``b``: from its parent's far end (the hip for ``parent = "hip"``), far end ``+ L_b e(q_b)``.

A centre of mass lies ``com`` metres along its link's axis from the segment's *upper* joint for
a leg segment (from the hip for a thigh, from the knee for a shin, as in the Westervelt et al.
book and FROST), from the parent joint for a body, and ``com_across`` metres across it (default
0), towards ``e'(q) = (cos q, -sin q)`` as a contact's ``across`` (below): its rows are then
``a`` and ``b = com_across e_i``, ``p = a e(q) + b e'(q)``. ``inertia`` is about the centre of
mass.

Actuator ``between = [a, b]`` applies a torque ``u`` positive on link ``b`` and negative on
link ``a`` (generalized force ``u (e_b - e_a)`` in absolute angles, since the work is
``u (dq_b - dq_a)``); a joint of the leg gives two inputs, stance leg first. With
``gear_ratio`` ``N`` and ``rotor_inertia`` ``I_r`` the motor's reflected inertia adds
``I_r N^2 (e_b - e_a)(e_b - e_a)^T`` to the (constant part of the) mass matrix when asked for
(the rotor's own mass and gyroscopic terms are neglected).

A contact (``[[contact]]``) is the point ``along`` metres from its link's joint (a segment's
upper one, as ``com``; a body's parent joint) and ``across`` metres across it, towards
``e'(q) = (cos q, -sin q)`` (forward when the link points up): ``p = a e(q) + b e'(q)`` with
rows ``a``, ``b`` (``kernels.point_position``); on a leg segment it is two contacts, one per leg.
The contacts begin with the pinned one (the stance foot, at the origin) and the swing foot.

At impact the legs swap roles: ``R`` exchanges each stance segment's angle with the swing
segment of the same physical segment; bodies keep theirs.
"""

from dataclasses import dataclass

import numpy as np

from .expressions import ExpressionError, evaluate


class InvalidParameter(ValueError):
    """A robot description or parameter that no physical robot can have."""


@dataclass(frozen=True)
class Link:
    """One link of the tree for drawing and reporting: end rows (``p = a e(q)``) and its group."""

    name: str              # e.g. "stance thigh", "torso"
    group: str             # "stance", "swing", "body" or "spoke"
    lower: np.ndarray      # coefficient row of the end nearer the stance foot along the tree
    upper: np.ndarray      # row of the other end
    upper_across: np.ndarray = None   # that end's offset across the links (``kernels.point_position``), if any


@dataclass(frozen=True)
class Tree:
    """The arrays of one robot (see the module notes), and the names that go with them."""

    coordinates: tuple     # names of q_i
    inputs: tuple          # names of u_k
    coefficients: np.ndarray   # (K, n) rows of the point masses (centres of mass)
    coefficients_across: np.ndarray   # (K, n) their offsets across the links (``kernels.point_position``)
    masses: np.ndarray     # (K,)
    mass_names: tuple      # (K,)
    inertia: np.ndarray    # (n, n) constant part of the mass matrix: link and rotor inertias
    hip: np.ndarray        # (n,)
    swing_foot: np.ndarray # (n,)
    B: np.ndarray          # (n, m)
    relabel: np.ndarray    # (n, n)
    links: tuple           # Link, one per coordinate (a wheel: one per spoke)
    swing_foot_across: np.ndarray   # (n,) the swing foot's offset across the links (``kernels.point_position``)
    relabel_offset: np.ndarray      # (n,) q+ = relabel q- + relabel_offset
    contacts: tuple = ()   # (name, a, b) of each contact point: the pinned one, the swing foot, the file's
    ranges: np.ndarray = None   # (m, 2) rad, each actuated joint's range of motion (-inf, inf where none)


def _number(value, parameters, where):
    try:
        return evaluate(value, parameters, where)
    except ExpressionError as exc:
        raise InvalidParameter(str(exc)) from None


def _field(item, key, parameters, where, default=None, minimum=None, positive=False):
    if key not in item:
        if default is None:
            raise InvalidParameter(f"{where}: missing {key!r}")
        return float(default)
    value = _number(item[key], parameters, f"{where}.{key}")
    shown = f"{where}.{key} = {item[key]!r}" + ("" if isinstance(item[key], (int, float)) else f" = {value:g}")
    if positive and not value > 0:
        raise InvalidParameter(f"{shown} must be positive")
    if minimum is not None and value < minimum:
        raise InvalidParameter(f"{shown} must not be negative")
    return value


def build_tree(description, parameters, reflected_inertia=False):
    """The ``Tree`` of a validated robot description with these parameter values."""
    if "wheel" in description:
        return build_wheel(description["wheel"], parameters)
    legs, bodies, foot = description["leg"], description.get("body", []), description.get("foot")
    ns, nb = len(legs) + (foot is not None), len(bodies)
    n = 2 * ns + nb
    stance = list(range(ns - 1, -1, -1))          # coordinate of leg segment j (from the hip), stance leg
    swing = [ns + j for j in range(ns)]            # ... swing leg
    e = np.eye(n)
    rows, across, masses, names = [], [], [], []
    links = [None] * n
    inertia = np.zeros((n, n))
    seg = []
    joints = {}                 # link -> (its joint's row, its coordinate, +-1: along it from the joint, length)
    for j, s in enumerate(legs):
        where = f"leg[{j}] ({s['name']})"
        L = _field(s, "length", parameters, where, positive=True)
        mass = _field(s, "mass", parameters, where, minimum=0.0)
        com = _field(s, "com", parameters, where, minimum=0.0)
        if com > L:
            raise InvalidParameter(f"{where}.com = {com:g} m lies beyond the segment (length {L:g} m)")
        J = _field(s, "inertia", parameters, where, default=0.0, minimum=0.0)
        seg.append((s["name"], L, mass, com, _field(s, "com_across", parameters, where, default=0.0), J))
    heel = None
    if foot is not None:
        segment, heel = _foot(foot, parameters)
        seg.append(segment)
    # stance leg, from the foot up
    lower = np.zeros(n)
    for j in reversed(range(ns)):
        name, L, mass, com, com_across, J = seg[j]
        i = stance[j]
        upper = lower + L * e[i]
        links[i] = Link(f"stance {name}", "stance", lower, upper)
        joints[f"stance {name}"] = (upper, i, -1.0, L)
        rows.append(upper - com * e[i])
        across.append(com_across * e[i])
        masses.append(mass)
        names.append(f"stance {name}")
        inertia[i, i] += J
        lower = upper
    hip = lower.copy()
    rows.append(hip.copy())
    across.append(np.zeros(n))
    masses.append(_field(description.get("hip", {}), "mass", parameters, "hip", default=0.0, minimum=0.0))
    names.append("hip")
    # swing leg, from the hip down
    upper = hip
    for j in range(ns):
        name, L, mass, com, com_across, J = seg[j]
        i = swing[j]
        lower = upper - L * e[i]
        links[i] = Link(f"swing {name}", "swing", lower, upper)
        joints[f"swing {name}"] = (upper, i, -1.0, L)
        rows.append(upper - com * e[i])
        across.append(com_across * e[i])
        masses.append(mass)
        names.append(f"swing {name}")
        inertia[i, i] += J
        upper = lower
    swing_foot = upper.copy()
    # bodies
    far = {"hip": hip}
    body_index = {}
    for b, body in enumerate(bodies):
        where = f"body[{b}] ({body['name']})"
        parent = body.get("parent", "hip")
        if parent not in far:
            raise InvalidParameter(f"{where}.parent = {parent!r}: not 'hip' or an earlier body")
        L = _field(body, "length", parameters, where, positive=True)
        mass = _field(body, "mass", parameters, where, minimum=0.0)
        com = _field(body, "com", parameters, where, minimum=0.0)
        if com > L:
            raise InvalidParameter(f"{where}.com = {com:g} m lies beyond the link (length {L:g} m)")
        J = _field(body, "inertia", parameters, where, default=0.0, minimum=0.0)
        i = 2 * ns + b
        start = far[parent]
        links[i] = Link(body["name"], "body", start, start + L * e[i])
        joints[body["name"]] = (start, i, 1.0, L)
        far[body["name"]] = start + L * e[i]
        body_index[body["name"]] = i
        rows.append(start + com * e[i])
        across.append(_field(body, "com_across", parameters, where, default=0.0) * e[i])
        masses.append(mass)
        names.append(body["name"])
        inertia[i, i] += J
    # actuators
    segment_index = {name: j for j, (name, *_) in enumerate(seg)}
    columns, inputs, ranges = [], [], []
    for k, act in enumerate(description.get("actuator", [])):
        where = f"actuator[{k}] ({act['name']})"
        a, b = act["between"]
        N = _field(act, "gear_ratio", parameters, where, default=0.0, minimum=0.0)
        Ir = _field(act, "rotor_inertia", parameters, where, default=0.0, minimum=0.0)
        pairs = []
        if a in segment_index or b in segment_index:
            for leg_name, leg in (("stance", stance), ("swing", swing)):
                ends = [leg[segment_index[x]] if x in segment_index else body_index[x] for x in (a, b)]
                pairs.append((f"{leg_name} {act['name']}", ends))
        else:
            pairs.append((act["name"], [body_index[a], body_index[b]]))
        for label, (ia, ib) in pairs:
            col = e[ib] - e[ia]
            columns.append(col)
            inputs.append(label)
            ranges.append(np.radians(act["range_deg"]) if "range_deg" in act else (-np.inf, np.inf))
            if reflected_inertia:
                inertia += Ir * N * N * np.outer(col, col)
    relabel = np.zeros((n, n))
    for j in range(ns):
        relabel[stance[j], swing[j]] = relabel[swing[j], stance[j]] = 1.0
    for b in range(nb):
        relabel[2 * ns + b, 2 * ns + b] = 1.0
    contacts = _contacts(description.get("contact", []), parameters, joints, set(segment_index), swing_foot)
    if heel is not None:
        contacts += _points("heel", seg[-1][0], *heel, joints)
    keep = [k for k, mass in enumerate(masses) if mass > 0]
    coordinates = tuple(link.name for link in links)
    return Tree(coordinates=coordinates, inputs=tuple(inputs),
                coefficients=np.array([rows[k] for k in keep]).reshape(-1, n),
                coefficients_across=np.array([across[k] for k in keep]).reshape(-1, n),
                masses=np.array([masses[k] for k in keep]), mass_names=tuple(names[k] for k in keep),
                inertia=inertia, hip=hip, swing_foot=swing_foot,
                B=np.array(columns).T.reshape(n, len(columns)), relabel=relabel, links=tuple(links),
                swing_foot_across=np.zeros(n), relabel_offset=np.zeros(n), contacts=contacts,
                ranges=np.array(ranges, float).reshape(len(columns), 2))


def _foot(foot, parameters):
    """The lowest leg segment of a ``[foot]`` table, ``(name, L, mass, com, com_across, inertia)``,
    and its heel's ``(along, across)`` (``_contacts``). The foot, flat, has its sole at
    ``ankle_height`` below the ankle, the toe (the leg's end point: the pinned contact) ``toe`` ahead
    of it and the heel ``heel`` behind; its segment runs from the toe up to the ankle, so that with
    ``T = (toe, -h)`` and a point ``d`` from the ankle (flat foot, surface frame) ``along = d . T /
    L`` and ``across = (d_x h + d_y toe) / L``, ``L = |T|``."""
    where = "foot"
    h = _field(foot, "ankle_height", parameters, where, positive=True)
    toe = _field(foot, "toe", parameters, where, minimum=0.0)
    back = _field(foot, "heel", parameters, where)
    if not back + toe > 0:
        raise InvalidParameter(f"foot: the heel ({back:g} m behind the ankle) is not behind the toe ({toe:g} m ahead "
                               "of it): a sole runs from the heel forward to the toe")
    mass = _field(foot, "mass", parameters, where, minimum=0.0)
    ahead = _field(foot, "com_ahead", parameters, where, default=0.0)
    height = _field(foot, "com_height", parameters, where, default=0.0, minimum=0.0)
    J = _field(foot, "inertia", parameters, where, default=0.0, minimum=0.0)
    L = float(np.hypot(toe, h))

    def frame(dx, dy):
        return (dx * toe - dy * h) / L, (dx * h + dy * toe) / L

    return (foot.get("name", "foot"), L, mass, *frame(ahead, height - h), J), frame(-back, -h)


def _points(name, link, along, across, joints):
    """The contacts ``stance <name>`` and ``swing <name>`` at ``(along, across)`` of leg segment
    ``link`` (``_contacts``' rows)."""
    out = []
    for side in ("stance", "swing"):
        row, i, sense, _ = joints[f"{side} {link}"]
        e = np.eye(row.size)[i]
        out.append((f"{side} {name}", row + sense * along * e, across * e))
    return tuple(out)


def _contacts(tables, parameters, joints, segments, swing_foot):
    """The ``(name, a, b)`` of each contact: the stance foot, the swing foot, those of ``tables``
    (``[[contact]]``; ``joints``: each link's joint row, coordinate, sense and length)."""
    n = swing_foot.size
    e = np.eye(n)
    contacts = [("stance foot", np.zeros(n), np.zeros(n)), ("swing foot", swing_foot.copy(), np.zeros(n))]
    for k, contact in enumerate(tables):
        where = f"contact[{k}] ({contact['name']})"
        along = _field(contact, "along", parameters, where)
        across = _field(contact, "across", parameters, where, default=0.0)
        leg = contact["link"] in segments
        L = joints[f"stance {contact['link']}" if leg else contact["link"]][3]
        if not 0.0 <= along <= L:
            raise InvalidParameter(f"{where}.along = {along:g} m lies beyond its link (length {L:g} m)")
        if leg:
            contacts.extend(_points(contact["name"], contact["link"], along, across, joints))
        else:
            row, i, sense, _ = joints[contact["link"]]
            contacts.append((contact["name"], row + sense * along * e[i], across * e[i]))
    return tuple(contacts)


def build_wheel(wheel, parameters):
    """The ``Tree`` of a rimless wheel: one rigid body of ``spokes`` spokes of ``length``, its mass
    ``hub_mass`` at the hub (and ``inertia`` about it). One coordinate, the stance spoke's angle
    ``theta`` from the surface normal (the direction from its tip to the hub). With
    ``alpha = pi / spokes``, spoke ``k`` points from the hub at ``theta + pi - 2 alpha k``:
    its tip is at ``L (1 - cos 2 alpha k) e(theta) + L sin(2 alpha k) e'(theta)``; spoke 1, ahead,
    is the swing foot, and at its impact the wheel is relabelled ``theta+ = theta- - 2 alpha``."""
    where = "wheel"
    count = wheel.get("spokes")
    if isinstance(count, bool) or not isinstance(count, int) or count < 3:
        raise InvalidParameter(f"wheel.spokes = {count!r}: a rimless wheel needs a whole number of spokes, at least 3")
    L = _field(wheel, "length", parameters, where, positive=True)
    mass = _field(wheel, "hub_mass", parameters, where, positive=True)
    J = _field(wheel, "inertia", parameters, where, default=0.0, minimum=0.0)
    alpha = np.pi / count
    hub = np.array([L])
    links = tuple(Link(f"spoke {k}", "spoke", hub, np.array([L * (1.0 - np.cos(2 * alpha * k))]),
                       np.array([L * np.sin(2 * alpha * k)])) for k in range(count))
    return Tree(coordinates=("stance spoke",), inputs=(), coefficients=hub.reshape(1, 1),
                coefficients_across=np.zeros((1, 1)), masses=np.array([mass]),
                mass_names=("hub",), inertia=np.array([[J]]), hip=hub, swing_foot=links[1].upper,
                B=np.zeros((1, 0)), relabel=np.eye(1), links=links, swing_foot_across=links[1].upper_across,
                relabel_offset=np.array([-2.0 * alpha]),
                contacts=tuple((link.name, link.upper, link.upper_across) for link in links), ranges=np.zeros((0, 2)))
