"""Static balance on a slope: the design notes' bound and what it allows.

With the stance leg and the swing leg together and the torso at ``q3_ref``, the paper
(Section III) states the static-balance condition::

    sin(q3_ref - lambda) / sin(lambda) >= (M_T + M_H + m) r / (M_T l) =: k.

For uphill slopes (``lambda > 0``) the left side is at most ``1 / sin(lambda)``, hence the
largest inclination any torso reference can balance is ``lambda_max = asin(1 / k)``
(26.7 deg for the paper's nominal robot), and on a given slope the admissible torso
references are ``q3_ref - lambda`` in ``[asin(k sin lambda), pi - asin(k sin lambda)]``.

The inequality is the paper's, taken literally; for ``lambda <= 0`` its left side is not
bounded that way (it changes sign), so ``torso_refs_for_slope`` only answers for
``lambda > 0`` and returns ``None`` otherwise.
"""

import math

PARAMETERS = ("m", "M_H", "M_T", "l", "r")


def applies(robot):
    """Whether ``robot`` is a three-link walker with the paper's parameters (the bound is theirs)."""
    return robot.n == 3 and set(PARAMETERS) <= set(robot.parameters)


def balance_ratio_bound(robot):
    """``k = (M_T + M_H + m) r / (M_T l)``."""
    m, M_H, M_T, l, r = (robot.parameters[k] for k in PARAMETERS)
    return (M_T + M_H + m) * r / (M_T * l)


def lambda_max(robot):
    """The largest uphill inclination (rad) that some torso reference balances; 0 if none."""
    k = balance_ratio_bound(robot)
    return math.asin(1.0 / k) if k >= 1.0 else math.pi / 2


def satisfies_static_balance(robot, torso_ref, slope):
    """The paper's inequality at ``(q3_ref, lambda)``, radians; ``slope`` must be non-zero."""
    return math.sin(torso_ref - slope) / math.sin(slope) >= balance_ratio_bound(robot)


def torso_refs_for_slope(robot, slope):
    """``(low, high)`` torso references (rad) satisfying the bound on an uphill ``slope``;
    ``None`` when no reference does, or for ``slope <= 0`` (see the module notes)."""
    if slope <= 0:
        return None
    s = balance_ratio_bound(robot) * math.sin(slope)
    if s > 1.0:
        return None
    a = math.asin(s)
    return slope + a, slope + math.pi - a
