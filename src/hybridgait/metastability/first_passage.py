"""The mean first-passage time from Monte Carlo walks, with censoring.

A walk on rough ground that falls at its ``T``-th step took ``T`` steps, the fatal one
included; a walk stopped at the cap ``c`` while still walking is censored: it only says ``T >
c``. On metastable ground the chance of falling at each step is (after a transient of a few
steps) the same, ``p``, whatever happened before (Byl and Tedrake 2009: the quasi-stationary
distribution), so ``T`` is geometric and the maximum-likelihood estimate that uses the censored
walks too is ``p = F / S``, ``F`` falls in ``S`` steps walked by all walkers (fatal and
censored steps included): the MFPT is ``S / F``. Its interval is Garwood's exact interval for a
Poisson count ``F`` of exposure ``S`` (the falls of a small ``p``, Ulm 1990), inverted; with no
fall at all the MFPT is unbounded above (``None``) and its lower end ``S / (chi^2_{1-a/2}(2)/2)``.
The walkers start on the gait, not on the quasi-stationary distribution: the transient biases
the estimate by a fraction of a step per fall.
"""

from dataclasses import dataclass

from scipy.stats import chi2


@dataclass(frozen=True)
class FirstPassage:
    """Monte Carlo's tally: ``walkers``, ``falls`` (walks that ended before the cap), ``steps`` (all
    steps walked, fatal ones included), ``ends`` ({outcome label: walks}, reaching the cap not
    among them)."""

    walkers: int
    falls: int
    steps: int
    ends: dict

    @property
    def censored(self):
        return self.walkers - self.falls

    @property
    def mfpt(self):
        """Steps; None where no walker fell (unbounded)."""
        return self.steps / self.falls if self.falls else None

    def interval(self, confidence):
        """``(low, high)`` steps at ``confidence``; ``high`` None where unbounded."""
        a = 1.0 - confidence
        if self.steps == 0:
            return (None, None)
        low = 2.0 * self.steps / chi2.ppf(1.0 - a / 2.0, 2 * self.falls + 2)
        high = 2.0 * self.steps / chi2.ppf(a / 2.0, 2 * self.falls) if self.falls else None
        return (low, high)

    def plus(self, other):
        ends = dict(self.ends)
        for k, v in other.ends.items():
            ends[k] = ends.get(k, 0) + v
        return FirstPassage(self.walkers + other.walkers, self.falls + other.falls, self.steps + other.steps, ends)
