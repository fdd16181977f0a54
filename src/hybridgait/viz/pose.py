"""The walker's pose in the world frame: the one place that turns a trajectory into drawable
geometry. The GIF/MP4 animation, the snapshot strip and the HTML player (as exported data)
all draw what this module computes.

The model works in the surface frame: x along the walking surface in the walking direction,
y along its normal, the current stance foot at the origin. Here a point ``p`` of the swing
phase whose stance foot sits at ``stance_x`` along the surface goes to the world frame as

    P = R(slope) (p + (stance_x, 0)),    R(a) = [[cos a, -sin a], [sin a, cos a]],

so the surface is drawn at its true inclination (uphill positive: the surface rises in the
walking direction) and gravity points straight down (-y). The origin of the world frame is
the first stance foot.

Leg labels swap at every impact (the relabelling ``R``); the physical leg that is the stance
leg in swing phase ``k`` is leg ``k % 2``, which lets a drawing keep one colour per leg.
"""

from dataclasses import dataclass

import numpy as np


def rotation(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


def surface_to_world(points, stance_x, slope):
    """Surface-frame points ``(..., 2)`` of phases with stance foot at ``stance_x`` (broadcast
    over the leading axes) to the world frame."""
    p = np.array(points, dtype=float, copy=True)
    p[..., 0] += np.asarray(stance_x, dtype=float)
    return p @ rotation(slope).T


def _positions(coefficients, q):
    """``sum_i a_i (sin q_i, cos q_i)`` for rows ``a`` of ``coefficients`` (k, n) and samples
    ``q`` (N, n): shape (N, k, 2). The vectorised form of ``kernels.point_position``."""
    s, c = np.sin(q), np.cos(q)
    return np.stack((s @ coefficients.T, c @ coefficients.T), axis=-1)


@dataclass
class Poses:
    """World-frame geometry of the walker at N samples (all arrays have N rows).

    ``stance_foot``, ``hip``, ``swing_foot``: (N, 2) link end points; ``masses``: (N, k, 2)
    the point masses in the model's order (for the three-link biped: stance-leg mass, hip
    ``M_H``, swing-leg mass, torso ``M_T``); ``torso``: (N, 2) the torso mass, end of the
    torso link; ``stance_leg``: (N,) which physical leg (0 or 1) is the stance leg.
    """

    t: np.ndarray
    step: np.ndarray
    stance_foot: np.ndarray
    hip: np.ndarray
    swing_foot: np.ndarray
    torso: np.ndarray
    masses: np.ndarray
    stance_leg: np.ndarray

    def __len__(self):
        return len(self.t)

    def at(self, i):
        """The pose of sample ``i`` as a dict of (2,) points (and the masses (k, 2))."""
        return {"stance_foot": self.stance_foot[i], "hip": self.hip[i], "swing_foot": self.swing_foot[i],
                "torso": self.torso[i], "masses": self.masses[i]}

    def links(self, i):
        """Polylines (stance leg, swing leg, torso) of sample ``i``, each (2, 2)."""
        return (np.array([self.stance_foot[i], self.hip[i]]), np.array([self.hip[i], self.swing_foot[i]]),
                np.array([self.hip[i], self.torso[i]]))


TORSO_MASS = 3  # row of the torso mass in ThreeLinkBiped's point masses
HIP_MASS = 1


def walker_poses(model, q, stance_x, t=None, step=None):
    """World-frame poses of ``model`` (a ``PlanarBiped``) at configurations ``q`` (N, n)
    with stance feet at ``stance_x`` (N,) along the surface."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    stance_x = np.broadcast_to(np.asarray(stance_x, dtype=float), (q.shape[0],))
    slope = model.slope
    rows = np.vstack((model.hip, model.swing_foot, model.coefficients))
    local = _positions(rows, q)
    world = surface_to_world(local, stance_x[:, None], slope)
    hip, swing_foot, masses = world[:, 0], world[:, 1], world[:, 2:]
    stance_foot = surface_to_world(np.zeros((q.shape[0], 2)), stance_x, slope)
    step = np.zeros(q.shape[0], dtype=int) if step is None else np.asarray(step, dtype=int)
    t = np.arange(q.shape[0], dtype=float) if t is None else np.asarray(t, dtype=float)
    return Poses(t=t, step=step, stance_foot=stance_foot, hip=hip, swing_foot=swing_foot,
                 torso=masses[:, TORSO_MASS], masses=masses, stance_leg=step % 2)


def trajectory_poses(model, trajectory):
    """Poses at every sample of a ``Trajectory``."""
    return walker_poses(model, trajectory.q, trajectory.stance_x, t=trajectory.t, step=trajectory.step)


def sample_at(times, t):
    """Index of the sample shown at time ``t``: the last sample with ``times <= t`` (at an
    impact, whose time appears twice, the post-impact sample)."""
    return np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 1)


def footprints(model, result):
    """World positions of the feet that touched the ground: the first stance foot and each
    impact point, in order (len = steps + 1)."""
    xs = np.concatenate(([0.0], np.cumsum([s.step_length for s in result.steps])))
    if result.trajectory is not None and len(result.trajectory.stance_x):
        xs = xs + result.trajectory.stance_x[0]
    return surface_to_world(np.stack((xs, np.zeros_like(xs)), axis=-1), 0.0, model.slope)


def ground_line(model, x_from, x_to):
    """World end points of the walking surface from ``x_from`` to ``x_to`` along it (m)."""
    return surface_to_world(np.array([[x_from, 0.0], [x_to, 0.0]]), 0.0, model.slope)
