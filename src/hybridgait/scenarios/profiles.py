"""The limits profiles: what an ideal model allows (the paper's), and what a real robot on a
real floor would.

``ideal`` is the paper's model: a floor that holds any force, scuffing ignored (its
Assumption 1), actuators without limits, no rotor inertia.

``realistic`` is derived, for any robot, from published numbers of a real one. RABBIT
(Chevallereau et al. 2003) is the one five-link biped whose actuator bounds are public in a
gait-design code: FROST's RABBIT example bounds the joint torques to 100 N m and the rates to
20 rad/s (``example/rabbit/model/get_bounds.m``), for a 32 kg robot with 0.8 m legs. Another
robot gets those bounds scaled by dynamic similarity (Froude scaling: a robot ``k`` times as
long and ``mu`` times as heavy walking the same gait at the same Froude number needs torques
scaled by ``mu k`` and rates by ``k^-1/2``)::

    torque_limit = 100 N m * (M L) / (32 kg * 0.8 m),   speed_limit = 20 rad/s * sqrt(0.8 m / L),

``M`` the robot's total mass and ``L`` its leg length (the hip's height over the stance foot
with the legs straight). For the paper's robot (6 kg, 1 m) that is 23.4 N m and 17.9 rad/s,
about what holding its 3 kg torso horizontal takes (22.1 N m); for Grizzle et al.'s (35 kg,
1 m) 137 N m. The torques saturate, as a motor's do. The floor: Coulomb friction 0.6, the low
end of a rubber sole on a dry floor (0.6 to 0.8), so a gait that holds there holds on most
floors. The swing foot may graze the floor by 1 mm but go no deeper (scuffing fails,
clearance 1 mm): a rubber sole gives that much, and a walker without knees cannot do better,
its swing foot necessarily touching the floor where its legs pass each other (the grazing that
every model of such a walker ignores; the three-link gaits here graze it by under a micrometre,
by their tracking error). Rotor inertia reflected through the gears is part of the robot
where its file gives one (``robot.reflected_inertia``).
"""

import numpy as np

PROFILES = ("ideal", "realistic")

RABBIT_TORQUE = 100.0     # N m, FROST's RABBIT example
RABBIT_SPEED = 20.0       # rad/s, FROST's RABBIT example
RABBIT_MASS = 32.0        # kg: 12 + 2 (6.8 + 3.2)
RABBIT_LEG = 0.8          # m: thigh 0.4 + shin 0.4
FRICTION = 0.6
CLEARANCE = 0.001         # m

def leg_length(robot):
    """The hip's height over the stance foot with every link of the legs straight (m)."""
    return float(np.sum(np.abs(robot.hip)))


IDEAL = {("robot", "reflected_inertia"): False, ("contact", "friction"): None, ("contact", "scuffing"): "ignore",
         ("contact", "clearance_m"): 0.0, ("actuator", "torque_limit"): None, ("actuator", "saturate"): True,
         ("actuator", "speed_limit"): None}
REALISTIC = {("robot", "reflected_inertia"): True, ("contact", "friction"): FRICTION, ("contact", "scuffing"): "fail",
             ("contact", "clearance_m"): CLEARANCE, ("actuator", "saturate"): True}


#: the keys a profile sets (each one's default in a scenario is "profile": the profile's value)
PROFILE_KEYS = tuple(IDEAL)


def profile_value(profile, section, key, robot):
    """The value of ``section.key`` under ``profile``; ``robot()`` builds the robot (the
    controller's nominal model) where the value depends on it."""
    if profile == "ideal":
        return IDEAL[(section, key)]
    if (section, key) in REALISTIC:
        return REALISTIC[(section, key)]
    r = robot()
    L = leg_length(r)
    if key == "torque_limit":
        return RABBIT_TORQUE * r.total_mass * L / (RABBIT_MASS * RABBIT_LEG)
    return RABBIT_SPEED * float(np.sqrt(RABBIT_LEG / L))
