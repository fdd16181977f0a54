"""A planar biped's robot file from a URDF (``hybridgait robots import``).

The URDF is read by ``urdf_parser_py`` (ROS's reference parser, from PyPI). What it must be: a
tree whose root link is the trunk (the torso, or a hip mass), two leg chains hung from one point
of it (the hip; ``legs`` names their first links, the stance chain's first), each a line of
links down to a foot, and, above the hip, the root's other descendants as bodies. Every joint
turns about one axis ``n``, the same for all in the zero configuration (revolute or continuous),
or is ``fixed`` to a massless frame (a foot's marker); the legs are alike, link for link.

What is kept, in the plane normal to ``n`` (every vector below is the world frame's at the zero
configuration, its part along ``n`` dropped: a hip's width changes no planar motion):

* a segment's ``length``: from its joint to the next one down the chain, or for the last, to its
  foot: the origin of a massless child frame, else ``foot`` (a point in that link's frame), else
  the end of its visual cylinder farthest from its joint (FROST's ``five_link_walker.urdf`` has
  no foot frame: its shin's end is its cylinder's);
* ``com``, along that line from the segment's upper joint, ``com_across``, across it, positive
  forward when the link points up (forward: the walking direction, ``forward``, by default the
  URDF's x as ROS's REP 103 has it; up: across it in the plane, towards +z), ``mass``, and
  ``inertia``: ``n . I n`` about the centre of mass;
* a body's line: towards its child body's joint, or, for a leaf, towards the far end of its
  visual cylinder (without one: through its centre of mass, twice as long); a leaf's length is
  drawing only;
  a root whose centre of mass is the hip and which has no inertia about ``n`` is the ``[hip]``
  point mass;
* an actuator per joint that a ``<transmission>`` drives, ``between = [child, parent]``, its
  ``mechanicalReduction`` (ROS's older place for it, or its actuator's) as ``gear_ratio`` and
  FROST's ``motorInertia`` as ``rotor_inertia``: read from the transmission's element with
  ``xml.etree`` (``motorInertia`` is no URDF tag, so no parser keeps it).

Names: a leg segment's, an actuator's, are the two legs' names with the words that differ
(``right_thigh`` and ``left_thigh``: ``thigh``). Every number is a named parameter
(``m_thigh``, ``l_thigh``, ``c_thigh``, ``I_thigh``, ``gear_ratio_q1``, ...).
"""

import math
import re
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import numpy as np

from .tree import InvalidParameter

TOLERANCE = 1e-9            # m, rad: what counts as on a line, at a point, parallel


def _parser():
    try:
        from urdf_parser_py import urdf
        from urdf_parser_py.xml_reflection import core
    except ImportError:
        raise InvalidParameter("reading a URDF needs urdf_parser_py: pip install 'hybridgait[urdf]'") from None
    core.on_error = lambda message: None        # a tag it does not know (FROST's motorInertia) is not an error
    return urdf


def _rotation(origin):
    rpy = [0.0, 0.0, 0.0] if origin is None or origin.rpy is None else origin.rpy
    (cr, sr), (cp, sp), (cy, sy) = ((math.cos(a), math.sin(a)) for a in rpy)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _xyz(origin):
    return np.zeros(3) if origin is None or origin.xyz is None else np.array(origin.xyz, float)


class _Urdf:
    """The parsed tree, with every link's world frame at the zero configuration."""

    def __init__(self, path, forward):
        urdf = _parser()
        path = Path(path)
        if not path.is_file():
            raise InvalidParameter(f"{path}: {'not a file' if path.exists() else 'no such file'}")
        try:
            self.robot = urdf.URDF.from_xml_string(path.read_bytes())
        except Exception as exc:     # noqa: BLE001 - the parser raises what the XML makes it raise
            why = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise InvalidParameter(f"{path}: not a URDF file ({why})") from None
        self.path, self.Cylinder = path, urdf.Cylinder
        self.links = {link.name: link for link in self.robot.links}
        self.children = {name: [] for name in self.links}
        self.parent_joint = {}
        for joint in self.robot.joints:
            if joint.parent not in self.links or joint.child not in self.links:
                raise InvalidParameter(f"{path}: joint {joint.name!r} joins a link the file does not have")
            self.children[joint.parent].append(joint)
            self.parent_joint[joint.child] = joint
        roots = [name for name in self.links if name not in self.parent_joint]
        if len(roots) != 1:
            raise InvalidParameter(f"{path}: expected one root link, found {len(roots)} ({', '.join(roots)})")
        self.root = roots[0]
        self.frame = {self.root: (np.eye(3), np.zeros(3))}
        order = [self.root]
        for name in order:
            R, p = self.frame[name]
            for joint in self.children[name]:
                self.frame[joint.child] = (R @ _rotation(joint.origin), p + R @ _xyz(joint.origin))
                order.append(joint.child)
        self.axis = self._axis()
        self.forward = self.planar(np.asarray(forward, float))
        if np.linalg.norm(self.forward) <= TOLERANCE:
            raise InvalidParameter(f"forward {list(forward)}: it lies along the joints' axis, not in the walking plane")
        self.forward /= np.linalg.norm(self.forward)
        self.up = np.cross(self.axis, self.forward)       # in the plane, across forward: the one towards +z
        self.up *= -1.0 if self.up[2] < 0 else 1.0
        self.transmissions = self._transmissions()

    def _axis(self):
        axis = None
        for joint in self.robot.joints:
            if joint.type == "fixed":
                continue
            if joint.type not in ("revolute", "continuous"):
                raise InvalidParameter(f"{self.path}: joint {joint.name!r} is {joint.type}: a planar robot file takes "
                                       "revolute and continuous joints (and fixed frames)")
            R, _ = self.frame[joint.child]
            a = R @ np.array(joint.axis if joint.axis is not None else [1.0, 0.0, 0.0], float)
            a /= np.linalg.norm(a)
            if axis is None:
                axis = a
            elif np.linalg.norm(np.cross(axis, a)) > TOLERANCE:
                raise InvalidParameter(f"{self.path}: joint {joint.name!r} turns about {np.round(a, 6).tolist()}, not "
                                       f"{np.round(axis, 6).tolist()} as the others: the robot is not planar")
        if axis is None:
            raise InvalidParameter(f"{self.path}: no joint turns: a walker needs its legs' joints")
        return axis

    def _transmissions(self):
        """``{joint: (gear ratio, rotor inertia)}`` of the joints a transmission drives."""
        out = {}
        for element in ElementTree.fromstring(self.path.read_bytes()).iter("transmission"):
            joints = [j.get("name") for j in element.iter("joint")]
            ratio = element.findtext("mechanicalReduction") or element.findtext("actuator/mechanicalReduction")
            inertia = element.findtext("motorInertia") or element.findtext("actuator/motorInertia")
            try:
                values = tuple(None if v is None else float(v) for v in (ratio, inertia))
            except ValueError:
                raise InvalidParameter(f"{self.path}: transmission {element.get('name')!r}: mechanicalReduction "
                                       f"{ratio!r} or motorInertia {inertia!r} is not a number") from None
            for joint in joints:
                out[joint] = values
        return out

    def planar(self, v):
        """``v`` without its part along the axis."""
        return v - (v @ self.axis) * self.axis

    def com(self, name):
        """``(mass, world centre of mass, inertia about the axis)`` of a link (zeros: none)."""
        inertial = self.links[name].inertial
        if inertial is None or inertial.mass is None or inertial.mass == 0:
            return 0.0, self.frame[name][1], 0.0
        R, p = self.frame[name]
        Rc = R @ _rotation(inertial.origin)
        i = inertial.inertia
        I = np.array([[i.ixx, i.ixy, i.ixz], [i.ixy, i.iyy, i.iyz], [i.ixz, i.iyz, i.izz]], float)
        return float(inertial.mass), p + R @ _xyz(inertial.origin), float(self.axis @ (Rc @ I @ Rc.T) @ self.axis)

    def moving_children(self, name):
        """The joints below ``name`` that turn, and its massless fixed frames' world origins."""
        turning, frames = [], []
        for joint in self.children[name]:
            if joint.type != "fixed":
                turning.append(joint)
                continue
            mass = self.com(joint.child)[0]
            if mass > 0 or self.children[joint.child]:
                raise InvalidParameter(f"{self.path}: link {joint.child!r} is fixed to {name!r} and carries "
                                       f"{'mass' if mass > 0 else 'links'}: merge it into {name!r}")
            frames.append(self.frame[joint.child][1])
        return turning, frames

    def cylinder_end(self, name, start):
        """The end of the link's visual cylinder farthest from ``start`` (world, in the plane:
        ``start`` plus the planar offset), or None."""
        for visual in self.links[name].visuals:
            cylinder = visual.geometry
            if not isinstance(cylinder, self.Cylinder):
                continue
            R, p = self.frame[name]
            Rv = R @ _rotation(visual.origin)
            centre = p + R @ _xyz(visual.origin)
            half = 0.5 * cylinder.length * Rv[:, 2]
            ends = [self.planar(centre + sign * half - start) for sign in (-1.0, 1.0)]
            return start + max(ends, key=np.linalg.norm)
        return None


def _common_name(a, b):
    """``a`` and ``b`` with the words that differ removed (``right_thigh``, ``left_thigh``: ``thigh``)."""
    wa, wb = re.split(r"[_\-\s]+", a), re.split(r"[_\-\s]+", b)
    if len(wa) == len(wb):
        kept = [x for x, y in zip(wa, wb) if x == y]
        if kept:
            return "_".join(kept)
    return a


def _chain(u, first, foot):
    """The links of the leg from ``first`` down: ``[(link, joint above it)]`` and the foot's world point."""
    if first not in u.links:
        raise InvalidParameter(f"{u.path}: no link named {first!r} (links: {', '.join(u.links)})")
    chain, name = [], first
    while True:
        chain.append(name)
        turning, frames = u.moving_children(name)
        if len(turning) > 1:
            raise InvalidParameter(f"{u.path}: the leg from {first!r} branches at {name!r} "
                                   f"({', '.join(j.child for j in turning)}): a leg is a line of links to a foot")
        if not turning:
            break
        name = turning[0].child
    R, p = u.frame[name]
    if frames:
        return chain, frames[0]
    if foot is not None:
        return chain, p + R @ np.asarray(foot, float)
    end = u.cylinder_end(name, p)
    if end is not None and np.linalg.norm(end - p) > TOLERANCE:
        return chain, end
    raise InvalidParameter(f"{u.path}: the leg from {first!r} ends at {name!r} with no foot: no massless frame fixed "
                           f"to it, no visual cylinder along it; give --foot X,Y,Z (m, in {name!r}'s frame)")


def _segment(u, name, upper, lower, leg):
    """``(length, mass, com, com_across, inertia)`` of the segment of link ``name`` from its joint
    ``upper`` to ``lower`` (a leg's: down the leg, the tree's angle pointing back up it)."""
    s = u.planar(lower - upper)
    length = float(np.linalg.norm(s))
    if length <= TOLERANCE:
        raise InvalidParameter(f"{u.path}: {'leg link' if leg else 'body'} {name!r} has no length in the plane")
    mass, c, inertia = u.com(name)
    if mass == 0:
        return length, 0.0, 0.0, 0.0, inertia
    d = -s / length if leg else s / length          # the link's direction, e(q)
    ahead = (d @ u.up) * u.forward - (d @ u.forward) * u.up     # e'(q): forward where d points up
    r = u.planar(c - upper)
    return length, mass, float(r @ s / length), float(r @ ahead), inertia


def import_urdf(path, legs, foot=None, name=None, forward=(1.0, 0.0, 0.0)):
    """The robot file's data (a dict for ``tomli_w``) of the URDF at ``path``; ``legs``: the first
    links of the stance and swing chains; ``foot``: the foot's point in a leg's last link (m), where
    the file has no foot frame; ``forward``: the walking direction in the URDF's frame (ROS's REP
    103: x). Raises ``InvalidParameter`` with one line naming the problem."""
    u = _Urdf(path, forward)
    if len(legs) != 2 or legs[0] == legs[1]:
        raise InvalidParameter(f"legs: expected the first links of the two legs, got {', '.join(legs) or 'none'}")
    chains = [_chain(u, first, foot) for first in legs]
    hips = []
    for first in legs:
        joint = u.parent_joint.get(first)
        if joint is None or joint.parent != u.root:
            raise InvalidParameter(f"{u.path}: leg {first!r} does not hang from the root link {u.root!r}")
        hips.append(u.frame[first][1])
    if np.linalg.norm(u.planar(hips[0] - hips[1])) > TOLERANCE:
        raise InvalidParameter(f"{u.path}: the legs hang from two points of {u.root!r}: a biped's legs share the hip")
    hip = hips[0]
    if len(chains[0][0]) != len(chains[1][0]):
        raise InvalidParameter(f"{u.path}: the legs have {len(chains[0][0])} and {len(chains[1][0])} links: "
                               "robot files take two legs alike")
    parameters, segments = {}, []
    for k, (a, b) in enumerate(zip(*(c[0] for c in chains))):
        rows = []
        for chain, foot_point in chains:
            link = chain[k]
            lower = u.frame[chain[k + 1]][1] if k + 1 < len(chain) else foot_point
            rows.append(_segment(u, link, u.frame[link][1], lower, True))
        if not np.allclose(rows[0], rows[1], rtol=1e-12, atol=TOLERANCE):
            raise InvalidParameter(f"{u.path}: leg links {a!r} and {b!r} differ (length, mass, com, com_across, "
                                   f"inertia {np.round(rows[0], 6).tolist()} and {np.round(rows[1], 6).tolist()}): "
                                   "robot files take two legs alike")
        segments.append(_link(parameters, _common_name(a, b), *rows[0]))
    bodies, hip_mass = _bodies(u, set(legs), hip, parameters)
    data = {"name": name or u.robot.name or Path(path).stem,
            "description": f"Imported from {Path(path).name} by hybridgait robots import "
                           f"(legs {legs[0]} and {legs[1]}).",
            "reference": str(Path(path).name), "parameters": parameters}
    if hip_mass > 0:
        parameters["M_hip"] = hip_mass
        data["hip"] = {"mass": "M_hip"}
    data["leg"] = segments
    if bodies:
        data["body"] = bodies
    actuators = _actuators(u, chains, segments, bodies, parameters)
    if actuators:
        data["actuator"] = actuators
    return data


def _actuators(u, chains, segments, bodies, parameters):
    """An actuator per driven joint: the stance leg's (the swing leg's alike), the bodies'."""
    (stance, _), (swing, _) = chains
    root_body = bodies[0]["name"] if bodies and bodies[0]["name"] == u.root else None
    joints = []
    for k, link in enumerate(stance):
        joint, twin = u.parent_joint[link], u.parent_joint[swing[k]]
        if (joint.name in u.transmissions) != (twin.name in u.transmissions):
            raise InvalidParameter(f"{u.path}: joint {joint.name!r} is driven and {twin.name!r} is not (or the other "
                                   "way round): robot files take two legs alike")
        parent = segments[k - 1]["name"] if k else root_body
        joints.append((joint, _common_name(joint.name, twin.name), segments[k]["name"], parent))
    names = {b["name"] for b in bodies}
    for body in bodies:
        joint = u.parent_joint.get(body["name"])
        if joint is not None:
            joints.append((joint, joint.name, body["name"], joint.parent if joint.parent in names else None))
    out = []
    for joint, name, child, parent in joints:
        if joint.name not in u.transmissions:
            continue
        if parent is None:
            raise InvalidParameter(f"{u.path}: joint {joint.name!r} is driven against the root {u.root!r}, a hip "
                                   "point mass with no orientation of its own")
        actuator = {"name": name, "between": [child, parent]}
        for key, value in zip(("gear_ratio", "rotor_inertia"), u.transmissions[joint.name]):
            if value is not None:
                parameters[f"{key}_{name}"] = value
                actuator[key] = f"{key}_{name}"
        out.append(actuator)
    return out


def _link(parameters, name, length, mass, com, across, inertia):
    parameters.update({f"l_{name}": length, f"m_{name}": mass, f"c_{name}": com})
    link = {"name": name, "length": f"l_{name}", "mass": f"m_{name}", "com": f"c_{name}"}
    if abs(across) > TOLERANCE:
        parameters[f"d_{name}"] = across
        link["com_across"] = f"d_{name}"
    parameters[f"I_{name}"] = inertia
    return {**link, "inertia": f"I_{name}"}


def _bodies(u, legs, hip, parameters):
    """``(bodies, hip mass)``: the root and its descendants other than the legs, as bodies hung
    from the hip; a root whose centre of mass is the hip is the hip's point mass instead."""
    out = []
    mass, c, inertia = u.com(u.root)
    if np.linalg.norm(u.planar(c - hip)) > TOLERANCE:
        _body(u, u.root, hip, None, parameters, out, legs)
        return out, 0.0
    if inertia > 0:
        raise InvalidParameter(f"{u.path}: the root {u.root!r} has its centre of mass at the hip and an inertia of "
                               "its own: robot files take a hip point mass, or a body with a line")
    for joint in u.moving_children(u.root)[0]:
        if joint.child not in legs:
            _body(u, joint.child, u.frame[joint.child][1], None, parameters, out, legs)
    return out, mass


def _body(u, name, start, parent, parameters, out, legs):
    if name != u.root and np.linalg.norm(u.planar(u.frame[name][1] - start)) > TOLERANCE:
        raise InvalidParameter(f"{u.path}: body {name!r} hangs from a point that is not its parent's far end (or "
                               "the hip)")
    children = [j for j in u.moving_children(name)[0] if j.child not in legs]
    ends = [u.frame[j.child][1] for j in children]
    if any(np.linalg.norm(u.planar(e - ends[0])) > TOLERANCE for e in ends):
        raise InvalidParameter(f"{u.path}: the bodies below {name!r} hang from different points of it: robot files "
                               "hang them from its far end")
    lower = ends[0] if ends else u.cylinder_end(name, start)
    if lower is None or np.linalg.norm(u.planar(lower - start)) <= TOLERANCE:
        line = u.planar(u.com(name)[1] - start)
        if np.linalg.norm(line) <= TOLERANCE:
            raise InvalidParameter(f"{u.path}: body {name!r} has its centre of mass at its joint and nothing below "
                                   "it, nor a visual cylinder: no line to draw it along")
        lower = start + 2 * line
    body = _link(parameters, name, *_segment(u, name, start, lower, False))
    if parent is not None:
        body["parent"] = parent
    out.append(body)
    for joint in children:
        _body(u, joint.child, lower, name, parameters, out, legs)
