"""What each scenario key means, in a line: the scenario file's reference page is generated
from these, the schema's checks (``schema.SCHEMA``, each with its ``rule``) and its defaults,
and the tests hold this table to exactly the schema's keys. The controllers' parameters carry
their own lines (``control.Parameter.doc``), the robots' parameters come from their files.
"""

HELP = {
    "": {
        "name": "the scenario's name (required), shown in tables and reports",
        "description": "one line on what the scenario is",
        "reading": "how it reads its source (parameters, the paper's ambiguities): shown in reports",
        "domain": "[[domain]] tables: the step's domains in order, each with its name, its exit (\"phase\": "
                  "the phase reaching exit_deg, no jump; \"touches\": the next domain's held contact reaching the "
                  "ground, its impact; \"stance_lifts\" or \"held_lifts\": a contact's normal force reaching zero "
                  "in double support; the last's \"step_end\": the step's guard and impact), the contact it holds "
                  "besides the stance foot (holds = [\"swing foot\"] or a [[contact]] of the robot file), the "
                  "controller parameters that differ in it (gains = { kd = ... }) and, past the first domain, the keys of "
                  "[outputs] that differ in it (outputs = { alpha_deg = ..., theta_plus_deg = ... }: their values, "
                  "not their kind or degree); in a domain that holds a contact, the outputs its controller zeroes "
                  "(controlled = [0, 2]: rows of [outputs] from 0, at most n - 2, the torques' remaining freedom "
                  "fixed by their least norm; default: all) and the motors that follow a designed torque there "
                  "(torque_curves = [{ motor = 4, bezier_nm = [...] }]: a motor by its column of the robot's B from "
                  "0, a Bezier curve of the domain's phase in N m; the other motors zero the controlled outputs); "
                  "default: one domain",
    },
    "robot": {
        "name": "a built-in robot (hybridgait robots) or a robot file, relative to the scenario's folder",
        "g": "gravity, m/s^2 (default: the robot file's, else 9.81)",
        "reflected_inertia": "rotor inertia reflected through the gears, I_r N^2 on each actuated joint's "
                             "relative rate, where the robot file gives one",
    },
    "plant": {},
    "plant.scale": {},          # its keys are the robot's parameters
    "controller": {
        "kind": "the law on the outputs: each kind's parameters are the keys below it",
        "slope_deg": "the slope the controller's nominal model believes in (it does not know the true one)",
    },
    "terrain": {
        "kind": '"slope": a plane; "profile": heights over it through the points x_m, height_m; "random": '
                'from each footfall a ray whose slope or height offset (vary) is drawn i.i.d.',
        "slope_deg": "the true slope of the ground's base plane, positive uphill (it tilts gravity in the "
                     "walker's frame; profiles and random rays are heights over it)",
        "x_m": "profile: the points along the base plane, strictly increasing (a riser is a steep segment), m",
        "height_m": "profile: the heights over the base plane at x_m, m; level beyond the ends",
        "vary": 'random: "slope": the ray from each footfall has a drawn slope; "height": it is level at a '
                'drawn offset from the footfall',
        "distribution": 'random: "normal" (mean: slope_deg, or no offset), "uniform" (low to high), '
                        '"list" (one of values, each equally likely)',
        "sigma_deg": "random slopes, normal: the standard deviation, deg",
        "sigma_m": "random heights, normal: the standard deviation, m",
        "low_deg": "random slopes, uniform: the lowest slope, deg",
        "high_deg": "random slopes, uniform: the highest slope, deg",
        "low_m": "random heights, uniform: the lowest offset, m",
        "high_m": "random heights, uniform: the highest offset, m",
        "values_deg": "random slopes, list: the slopes drawn from, deg",
        "values_m": "random heights, list: the offsets drawn from, m",
        "seed": "random: the seed; the ground of footfall k is a function of (seed, k) alone",
    },
    "outputs": {
        "kind": "the desired outputs h_d(theta) of the virtual constraints y = H0 q - h_d(theta)",
        "H0": "the controlled combinations of the coordinates, one row per output (default: the robot file's)",
        "phase": "the phase theta = phase . q (default: the robot file's, or q1)",
        "values_deg": "constant outputs: one value per output (default 0)",
        "torso_ref_deg": "constant outputs: the value of the output that is the torso's angle alone",
        "coefficients": "polynomial outputs: ascending powers of theta (radians), one row per output",
        "alpha_deg": "Bezier outputs: the control points, one row per output",
        "theta_plus_deg": "Bezier outputs: the phase at the start of a step",
        "theta_minus_deg": "Bezier outputs: the phase at the end of a step",
        "impact_invariant": "Bezier outputs: fix alpha_0, alpha_1 (and theta+) from alpha_M, alpha_M-1, so that "
                            "the zero dynamics are invariant under the impact",
    },
    "gait": {
        "guard": '"switch": the step ends where the phase reaches switch_deg upward (the paper\'s q1 = q1_ref); '
                 '"foot": where the swing foot reaches the surface moving down, at least min_step_m ahead',
        "switch_deg": "the switching value of the phase (guard \"switch\")",
        "min_step_m": "how far ahead of the stance foot a touchdown ends a step, m",
    },
    "initial": {
        "phase": '"swing": the state is a swing\'s first; "pre-impact": the walk starts with an impact at t = 0',
        "q_deg": "the coordinates, one per coordinate of the robot",
        "dq": "their rates, rad/s",
        "zero_dynamics_dtheta": "instead of q_deg and dq: the state on the zero dynamics with this phase rate "
                                "(rad/s), at the step's end or start as phase says",
        "domain": "the [[domain]] a swing starts in (a flat foot, double support: its contact held where q_deg "
                  "puts it); default: the step's first domain that holds only the stance foot",
    },
    "simulation": {
        "steps": "steps to walk",
        "rtol": "the integrator's relative tolerance",
        "atol": "the integrator's absolute tolerance",
        "event_tol": "how exactly an event (impact, fall, limit) is located in time, s",
        "max_step_time": "a step that has not ended by then ends the walk: no_impact, s",
        "fall_hip_height": "the hip's height along the surface normal below which the walker fell, m",
        "sample_dt": "the sampled trajectory's interval (figures, animations), s; \"none\": none recorded",
        "max_rk_steps": "integrator steps per swing phase before step_limit_exceeded",
        "method": '"auto" (from rtol 1e-6 up, at a 100x tighter rtol and atol, the exponential method where the '
                  'closed loop has fast output modes, else BDF; tighter Dopri5), "dopri5" (explicit Runge-Kutta '
                  '5(4)), "bdf" (variable-order implicit, for stiff loops) or "exponential" (the fast output modes '
                  'exactly, the rest explicitly)',
    },
    "impact": {
        "check_normal_impulse": "end the walk (negative_normal_impulse) where an impact's normal impulse is not "
                                "positive (the floor would pull the foot)",
        "check_stance_foot_lifts": "end the walk (stance_foot_stays) where the old stance foot would not move "
                                   "up off the floor after an impact",
    },
    "limits": {
        "profile": '"ideal" (the paper\'s model) or "realistic" (a real floor and motors): the defaults of the '
                   "[contact], [actuator] and robot.reflected_inertia keys",
    },
    "contact": {
        "friction": "the floor's Coulomb coefficient: the walk ends where the stance foot's force leaves the cone "
                    "(stance_foot_slips) or pulls (stance_foot_lifts); \"none\": a floor that holds any force; "
                    "inf: no slipping, but the floor cannot pull",
        "scuffing": '"ignore" (the paper\'s Assumption 1) or "fail": swing_foot_scuffs where the swing foot goes '
                    "below -clearance_m more than gait.min_step_m past its lift-off and behind gait.min_step_m "
                    "ahead of the stance foot",
        "clearance_m": "how far the swing foot may enter the floor, m",
    },
    "actuator": {
        "torque_limit": "N m on every actuator; \"none\": unlimited",
        "saturate": "true: torques clip at the limit, as a motor's do; false: torque_limit_exceeded ends the walk",
        "speed_limit": "rad/s on every actuated joint rate (B^T q'): speed_limit_exceeded; \"none\": unlimited",
    },
}
