"""Matched accuracy: the error of a walk against a tight reference, and the loosest tolerance
that reaches a target error.

The error of a walk is the largest absolute difference, over its 30 steps, in the step time
(s) and in the pre-impact state ``(q, q', z)`` (rad, rad/s, rad s) from the reference, a
compiled walk at ``rtol = 1e-13``. A walk with fewer steps has an infinite error.
"""

import time

import numpy as np

TOLERANCES = tuple(10.0 ** -k for k in range(4, 13))


def walk_error(times, states, reference):
    ref_times, ref_states = reference
    if len(times) != len(ref_times):
        return np.inf
    return float(max(np.max(np.abs(np.asarray(times) - ref_times)), np.max(np.abs(np.asarray(states) - ref_states))))


def timed(run, repeats):
    """``(best wall seconds over repeats, last result)``."""
    best, result = np.inf, None
    for _ in range(repeats):
        t = time.perf_counter()
        result = run()
        best = min(best, time.perf_counter() - t)
    return best, result


def timed_alternately(runs, repeats):
    """``[(best wall seconds, last result)]`` of each of ``runs``, called in turn ``repeats``
    times (A, B, A, B, ...), so that a stretch of a slower machine (shared with other jobs)
    falls on all of them alike."""
    best, results = [np.inf] * len(runs), [None] * len(runs)
    for _ in range(repeats):
        for i, run in enumerate(runs):
            t = time.perf_counter()
            results[i] = run()
            best[i] = min(best[i], time.perf_counter() - t)
    return list(zip(best, results))


def loosest_meeting(run, reference, targets, repeats=1, tolerances=TOLERANCES):
    """For each target error, ``(rtol, error, seconds)`` of the loosest tolerance meeting it.

    ``run(rtol)`` returns ``(step_times, pre_impact_states)``; ``atol = rtol / 10`` is the
    caller's business. Tolerances are tried from loose to tight and each is timed once
    (``repeats`` times, best kept), until every target is met.
    """
    found = {}
    for rtol in tolerances:
        seconds, (times, states) = timed(lambda: run(rtol), repeats)
        err = walk_error(times, states, reference)
        for target in targets:
            if target not in found and err <= target:
                found[target] = (rtol, err, seconds)
        if len(found) == len(targets):
            break
    return found
