"""Butcher tableaux as data. The stepping and interpolation code lives once, in ``runge_kutta``.

Dormand-Prince 5(4) (Dormand & Prince 1980, "A family of embedded Runge-Kutta formulae",
J. Comp. Appl. Math. 6), first same as last, with Shampine's fourth-order continuous
extension (Shampine 1986, Math. Comp. 46), the same arrays SciPy's ``RK45`` uses:
``y(t + theta h) = y + h K^T P [theta, theta^2, theta^3, theta^4]``.
"""

from dataclasses import dataclass

import numpy as np

from .runge_kutta import TABLEAU


@dataclass(frozen=True, eq=False)
class Tableau:
    name: str
    order: int          # order of the propagated solution
    error_order: int    # order of the embedded estimate
    C: np.ndarray
    A: np.ndarray
    B: np.ndarray
    E: np.ndarray       # B - B_hat, including the FSAL stage
    P: np.ndarray       # dense output coefficients (stages+1, degree)

    def method(self):
        """The tableau as the integrator takes it: a ``runge_kutta.TABLEAU`` row."""
        s = self.C.size
        A = np.zeros((s, s))
        A[:, :self.A.shape[1]] = self.A          # explicit: the stages' weights below the diagonal
        return TABLEAU.pack(error_order=self.error_order, C=self.C, A=A, B=self.B, E=self.E, P=self.P)


DOPRI5 = Tableau(
    name="dopri5",
    order=5,
    error_order=4,
    C=np.array([0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1]),
    A=np.array([
        [0, 0, 0, 0, 0],
        [1 / 5, 0, 0, 0, 0],
        [3 / 40, 9 / 40, 0, 0, 0],
        [44 / 45, -56 / 15, 32 / 9, 0, 0],
        [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0],
        [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
    ]),
    B=np.array([35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84]),
    E=np.array([-71 / 57600, 0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40]),
    P=np.array([
        [1, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
        [0, 0, 0, 0],
        [0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
        [0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
        [0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632],
        [0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
        [0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
    ]),
)
