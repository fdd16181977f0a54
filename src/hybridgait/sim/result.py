"""Per-step records and the result of a walk, with the JSON shape of the command line.

A walk's steps are rows of a table written by the compiled walk (``RECORD``, one row a step):
``StepTable`` is that table, with each column an array (``steps.step_time``,
``steps.pre_q``...) and each step a ``StepRecord`` built only when asked for (``steps[k]``,
iteration), so that a million steps take their rows' memory and no Python object each.
"""

import json
import math
from dataclasses import dataclass, field

import numpy as np

from ..layout import Layout
from ..outcomes import Outcome

RECORD = Layout("Record", """
    step_time:1               s, the swing phase's duration
    t_impact:1                s from the walk's start, the impact's time
    pre:nx                    the state (q, q', z) just before the impact
    post:nx                   the state just after it, relabelled, after the controller's after_impact
    impulse:2                 N s, (tangential, normal) impulse on the new stance foot, along and across the ground
    output_error:p            rad, y at the pre-impact state
    output_error_rate:p       rad/s, y' there
    peak_torque:m             N m, the largest |u_i| over the swing
    min_swing_foot_height:1   m, the swing foot's lowest height (negative: below the surface)
    step_length:1             m, the swing foot's advance along the base plane at the impact
    footfall:2                m, where it lands: (x along the base plane from the walk's start, y over it)
    ground:1                  rad, the ground's inclination there, relative to the base plane
    durations:nd              s, the time spent in each domain of the cycle (NaN: skipped)
    domain_force:nd,2         N, each domain's least normal force of the stance foot, of the held foot (inf: none)
    stance_force:3            over the swing: (least F_n N, most F_n N, largest |F_t| / F_n; inf where F_n <= 0)
    peak_power:m              W, the largest |u_i (B^T q')_i|
    peak_speed:m              rad/s, the largest |(B^T q')_i|
""", extern=("nx", "p", "m", "nd"))
#: a walk's summary: over its completed steps, and where it ended (``end_time``, s from its start)
SUMMARY = Layout("Summary", """
    max_output_error:1        the largest sqrt(|y|^2 + |y'|^2) at an impact
    peak_torque:m             N m, the largest |u_i|
    max_friction_ratio:1      the largest |F_t| / F_n
    min_normal_force:1        N, the least F_n
    min_swing_foot_height:1   m, the swing foot's lowest height
    end_time:1                s from the start, where the walk ended
    evaluations:1             right-hand-side evaluations of the closed loop
""", extern=("m",))


def _finite_or_none(v):
    """JSON has no infinity: a non-finite number is ``null``."""
    v = float(v)
    return v if math.isfinite(v) else None


@dataclass
class StepRecord:
    index: int
    step_time: float
    t_impact: float
    pre_q: np.ndarray
    pre_dq: np.ndarray
    pre_z: np.ndarray
    post_q: np.ndarray
    post_dq: np.ndarray
    post_z: np.ndarray
    impulse: np.ndarray            # (tangential, normal) on the new stance foot, N s
    output_error: np.ndarray       # q_e at the pre-impact state, rad
    output_error_rate: np.ndarray  # q_e' at the pre-impact state, rad/s
    peak_torque: np.ndarray        # max |u_i| over the swing, N m
    min_swing_foot_height: float   # lowest swing-foot height during the swing, m (negative: scuffing)
    step_length: float             # swing-foot advance along the base plane at impact, m
    footfall: np.ndarray           # where it lands (x along the base plane from the walk's start, y over it), m
    ground_slope: float            # the ground's slope there (the base plane's and its own inclination), rad
    durations: np.ndarray          # s, the time spent in each domain of the cycle (NaN: skipped)
    domain_force: np.ndarray       # N, (least F_n of the stance foot, of the held foot) in each domain (inf: none)
    domains: tuple                 # the domains visited: (name, duration s, transition taken, least F_n stance, held)
    stance_force: np.ndarray       # over the swing: (min F_n, max F_n, max |F_t| / F_n), N, N, 1 (inf: F_n <= 0)
    peak_power: np.ndarray         # max |u_i (B^T q')_i| over the swing, W
    peak_speed: np.ndarray         # max |(B^T q')_i| over the swing, rad/s

    @property
    def min_normal_force(self):
        return float(self.stance_force[0])

    @property
    def max_friction_ratio(self):
        return float(self.stance_force[2])

    def to_dict(self):
        return {
            "index": self.index,
            "step_time": self.step_time,
            "pre_impact": {"q": self.pre_q.tolist(), "dq": self.pre_dq.tolist()},
            "post_impact": {"q": self.post_q.tolist(), "dq": self.post_dq.tolist()},
            "impulse": self.impulse.tolist(),
            "output_error": {
                "q_e": self.output_error.tolist(),
                "dq_e": self.output_error_rate.tolist(),
                "norm": float(np.sqrt(self.output_error @ self.output_error
                                      + self.output_error_rate @ self.output_error_rate)),
            },
            "stance_force": {"min_normal": _finite_or_none(self.stance_force[0]),
                             "max_normal": _finite_or_none(self.stance_force[1]),
                             "max_friction_ratio": _finite_or_none(self.stance_force[2])},
            "peak_torque": self.peak_torque.tolist(),
            "peak_power": self.peak_power.tolist(),
            "peak_speed": self.peak_speed.tolist(),
            "min_swing_foot_height": self.min_swing_foot_height,
            "step_length": self.step_length,
            "domains": [{"name": name, "duration": duration, "transition": transition,
                         "min_normal_force": {"stance": _finite_or_none(stance), "held": _finite_or_none(held)}}
                        for name, duration, transition, stance, held in self.domains],
            "terrain": {"footfall_x": float(self.footfall[0]), "footfall_height": float(self.footfall[1]),
                        "slope_deg": math.degrees(self.ground_slope)},
            "integral_state": {"pre_impact": self.pre_z.tolist(), "post_impact": self.post_z.tolist()},
        }


class StepTable:
    """A walk's steps: the record rows ``(steps, RECORD width)`` of a walker of ``sizes = (n,
    n_states, p, m)``, numbered from ``first``. ``len``, indexing and iteration give
    ``StepRecord`` objects (made on demand); the columns are arrays (``step_time``, ``t_impact``,
    ``step_length``, ``min_swing_foot_height``: ``(steps,)``; ``pre_q``, ``pre_dq``, ``pre_z``,
    ``post_q``, ``post_dq``, ``post_z``, ``impulse``, ``output_error``, ``output_error_rate``,
    ``peak_torque``, ``stance_force``, ``peak_power``, ``peak_speed``: ``(steps, size)``)."""

    def __init__(self, rows, sizes, first=0, slope=0.0, cycle=()):
        self.rows, self.sizes, self.first = rows, tuple(int(v) for v in sizes), first
        self.slope, self.cycle = slope, cycle
        n, n_z, p, m = self.sizes
        self._columns = RECORD.columns(rows, nx=2 * n + n_z, p=p, m=m, nd=len(cycle))

    def __len__(self):
        return self.rows.shape[0]

    def __getitem__(self, k):
        if isinstance(k, slice):
            return [self[i] for i in range(*k.indices(len(self)))]
        if k < 0:
            k += len(self)
        if not 0 <= k < len(self):
            raise IndexError(f"step index {k} out of range for {len(self)} steps")
        n = self.sizes[0]
        c = self._columns
        return StepRecord(
            index=self.first + k, step_time=float(c.step_time[k, 0]), t_impact=float(c.t_impact[k, 0]),
            pre_q=c.pre[k, :n].copy(), pre_dq=c.pre[k, n:2 * n].copy(), pre_z=c.pre[k, 2 * n:].copy(),
            post_q=c.post[k, :n].copy(), post_dq=c.post[k, n:2 * n].copy(), post_z=c.post[k, 2 * n:].copy(),
            impulse=c.impulse[k].copy(), output_error=c.output_error[k].copy(),
            output_error_rate=c.output_error_rate[k].copy(), peak_torque=c.peak_torque[k].copy(),
            min_swing_foot_height=float(c.min_swing_foot_height[k, 0]), step_length=float(c.step_length[k, 0]),
            stance_force=c.stance_force[k].copy(), peak_power=c.peak_power[k].copy(), peak_speed=c.peak_speed[k].copy(),
            footfall=c.footfall[k].copy(), ground_slope=self.slope + float(c.ground[k, 0]),
            durations=c.durations[k].copy(), domain_force=c.domain_force[k].reshape(-1, 2).copy(),
            domains=self._visits(c.durations[k], c.domain_force[k].reshape(-1, 2)))

    def _visits(self, durations, least):
        """``(domain, duration, transition, least normal forces)`` of the domains a step visited
        (a duration, not NaN); the last left by the step's impact (the cycle's last transition)."""
        visited = [(name, float(t), exit, float(least[k, 0]), float(least[k, 1]))
                   for k, ((name, exit), t) in enumerate(zip(self.cycle, durations)) if t == t]
        if visited:
            visited[-1] = (visited[-1][0], visited[-1][1], self.cycle[-1][1], *visited[-1][3:])
        return tuple(visited)

    def __iter__(self):
        return (self[k] for k in range(len(self)))

    def __getattr__(self, name):
        n = self.sizes[0]
        c = self.__dict__["_columns"]
        if name in ("step_time", "t_impact", "step_length", "min_swing_foot_height"):
            return getattr(c, name)[:, 0]
        if name in ("pre_q", "pre_dq", "pre_z", "post_q", "post_dq", "post_z"):
            block = c.pre if name.startswith("pre") else c.post
            part = name.split("_")[1]
            return block[:, :n] if part == "q" else block[:, n:2 * n] if part == "dq" else block[:, 2 * n:]
        if name in RECORD.names:
            return getattr(c, name)
        raise AttributeError(name)


@dataclass
class Trajectory:
    """The continuous motion sampled on a uniform grid, plus each phase's end points.

    ``t`` (s, from the start of the walk), ``x`` rows ``(q, dq, z)``, ``u`` torques, ``force``
    the stance foot's ``(F_t, F_n)`` (N), ``step`` the index of the swing phase each sample
    belongs to, ``stance_x``, ``stance_y`` the position of that phase's stance foot (m, along the
    base plane and over it), ``domain`` the index of the domain of the cycle it is in.
    """

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    force: np.ndarray
    step: np.ndarray
    stance_x: np.ndarray
    stance_y: np.ndarray
    domain: np.ndarray
    n: int

    @property
    def q(self):
        return self.x[:, : self.n]

    @property
    def dq(self):
        return self.x[:, self.n: 2 * self.n]


@dataclass
class WalkResult:
    scenario: str
    outcome: str
    steps: StepTable | list = field(default_factory=list)
    trajectory: Trajectory | None = None
    final_state: np.ndarray | None = None
    message: str = ""
    evaluations: int = 0          # right-hand-side evaluations of the closed loop
    end_time: float = 0.0         # s from the start, where the walk ended (an event's time when it failed)
    limits: str = ""              # the limits profile it walked under (a scenario's ``limits_label``)
    terrain: object = None        # the ground it walked on (``hybridgait.terrain.Terrain``)

    @property
    def steps_completed(self):
        return len(self.steps)

    @property
    def walked(self):
        return self.outcome in ("completed", "reached_orbit")

    def headline(self):
        """``"fell after 1 step"``: the outcome and the steps completed, as a person reads them."""
        n = self.steps_completed
        return f"{self.outcome} after {n} step{'' if n == 1 else 's'}"

    def step_times(self):
        if isinstance(self.steps, StepTable):
            return self.steps.step_time.copy()
        return np.array([s.step_time for s in self.steps])

    def _head(self):
        return {
            "scenario": self.scenario,
            "outcome": self.outcome,
            "limits": self.limits,
            "terrain": None if self.terrain is None else self.terrain.describe(),
            "steps_completed": self.steps_completed,
            "end_time": self.end_time,
            "final_state": None if self.final_state is None else self.final_state.tolist(),
            "message": self.message or Outcome.from_label(self.outcome).description,
        }

    def to_dict(self):
        return {**self._head(), "steps": [s.to_dict() for s in self.steps]}

    def json_chunks(self):
        """``json.dumps(self.to_dict())`` in pieces, a step at a time (a long walk's JSON is
        never held whole)."""
        head = json.dumps(self._head())
        yield head[:-1] + ', "steps": ['
        for k, s in enumerate(self.steps):
            yield (", " if k else "") + json.dumps(s.to_dict())
        yield "]}"
