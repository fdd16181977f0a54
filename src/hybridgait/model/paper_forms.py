"""The paper's printed closed forms, transcribed exactly, and their verdicts against the derivation.

Each printed expression of Weerakoon et al. (Section II: ``I``, ``G``, ``B``; Appendix A:
``Gamma(q, q')``; Section III: ``I_e``, ``I_z``, ``B_e``, the ``tau_u^z`` row, the
connection ``Gamma(q_s, omega_s)`` of the regularized error dynamics and the one of ``I_z``;
Appendix C: ``tau_e``, ``tau_z``, ``tau_g^e``, ``tau_g^z``) is compared numerically with
``hybridgait.model.derivation`` at random states and parameters. Where it disagrees and an
evident typo explains it, the corrected expression is compared too. Variables are the
paper's: ``q1``, ``alpha = 2(q1 - q3)``, ``beta = 2(q1 - q2)``, ``omega_e = q_e'``,
``omega_1 = q1'`` (the paper's ``\\dot q_1``).

``python -m hybridgait.model.paper_forms`` prints the verdict table as Markdown.
"""

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import sympy as sp

from . import derivation as d
from .derivation import (ALL_SYMBOLS, D, I_e, M_H, M_T, alpha, beta, dq1, dq2, dq3, g, l, lam, m,
                         omega_1, omega_e1, omega_e2, q1, q2, q3, r)

sin, cos = sp.sin, sp.cos
a, b, w1, we1, we2 = alpha, beta, omega_1, omega_e1, omega_e2

# -- Section II and Appendix A, in (q, q') ------------------------------------------------------
I_PRINTED = sp.Matrix([
    [(4 * M_H * r**2 + 4 * M_T * r**2 + 5 * m * r**2) / 4, -m * r**2 * cos(q1 - q2) / 2,
     M_T * l * r * cos(q1 - q3)],
    [-m * r**2 * cos(q1 - q2) / 2, m * r**2 / 4, 0],
    [M_T * l * r * cos(q1 - q3), 0, M_T * l**2]])
G_PRINTED = sp.Matrix([g * r * (2 * M_H + 2 * M_T + 3 * m) * sin(q1 - lam) / 2,
                       -g * m * r * sin(q2 - lam) / 2,
                       M_T * g * l * sin(q3 - lam)])
B_PRINTED = sp.Matrix([[-1, 0], [0, -1], [1, 1]])
GAMMA_SWING_PRINTED = sp.Matrix([
    [0, -m * r**2 * sin(q1 - q2) * dq2 / 2, M_T * l * r * sin(q1 - q3) * dq3],
    [m * r**2 * sin(q1 - q2) * dq1 / 2, 0, 0],
    [-M_T * l * r * sin(q1 - q3) * dq1, 0, 0]])

# -- Section III, in the paper's variables -------------------------------------------------------
I_E_PRINTED = sp.diag(l**2 * (4 * M_H + 2 * M_T * (1 - cos(a)) + m * (3 - 2 * cos(b))),
                      r**2 * (4 * M_H + 2 * M_T * (1 - cos(a)) + m * (3 - 2 * cos(b))))
I_Z_PRINTED = r**2 / 4 * (4 * M_H + 2 * M_T + 3 * m - 2 * M_T * cos(a) - 2 * m * cos(b))
B_E_PRINTED = sp.Matrix([
    [(4 * M_H + 3 * m - 2 * m * cos(b)) / M_T + 4 * (r + l * cos(a / 2)) / r,
     (4 * M_H + 3 * m - 2 * m * cos(b)) / M_T + 4 * (r + l * cos((a - b) / 2) + l * cos((a + b) / 2)) / r],
    [-4 * (l + r * cos(a / 2)) * (2 * cos(b / 2) + 1) / l,
     -4 * (4 * M_H + 2 * M_T + 5 * m - 2 * M_T * cos(a) + 2 * m * cos(b / 2)) / m
     - 4 * (r * cos(a / 2) + r * cos((a - b) / 2) + r * cos((a + b) / 2)) / l]])
TAU_U_Z_PRINTED = sp.Matrix([[-r / l * cos(a / 2) - 1, -2 * cos(b / 2) - r / l * cos(a / 2)]])
DA, DB = d.alpha_beta_rates()  # alpha', beta' along the motion
GAMMA_E_BRACKET = sp.Matrix([
    [M_T * l**2 * sin(a) * DA + m * l**2 * sin(b) * DB, m * l**2 * sin(b) * DA - M_T * r**2 * sin(a) * DB],
    [-m * l**2 * sin(b) * DA + M_T * r**2 * sin(a) * DB, M_T * r**2 * sin(a) * DA + m * r**2 * sin(b) * DB]])
#: Gamma(q_s, omega_s) = I_e^{-1} [bracket], as printed
GAMMA_E_PRINTED = I_E_PRINTED.inv() * GAMMA_E_BRACKET


def i_z_connection_term(theta_1):
    """Section III: ``I_z nabla omega_1 = I_z omega_1' - M_T r l sin(theta_1) omega_1^2``; the
    paper never defines ``theta_1``, so it is an argument here."""
    return -M_T * r * l * sin(theta_1)


# -- Appendix C: each form as a function of its corrections; all False is the print -------------
def tau_e1(fix_mass=False, fix_group=False):
    """``tau_e`` row 1. ``fix_mass``: ``4 M_H q1'^2 r -> 4 (M_H + M_T) q1'^2 r`` (sin(alpha/2)
    group); ``fix_group``: ``m omega_e2^2 r`` moved from the sin(alpha/2) group to the
    sin((alpha - beta)/2) group, whose bracket becomes ``m r (omega_e2 - q1')^2``."""
    k = 4 * M_H + (4 * M_T if fix_mass else 0)
    in_a, in_ab = (0, m * we2**2 * r) if fix_group else (m * we2**2 * r, 0)
    return -l * ((k * w1**2 * r + in_a + 3 * m * w1**2 * r) * sin(a / 2)
                 + 2 * m * w1**2 * r * sin(b - a / 2)
                 + (m * w1**2 * r - 2 * m * we2 * w1 * r + in_ab) * sin((a - b) / 2)
                 + 2 * M_T * l * we1**2 * sin(a)
                 + (2 * m * we2 * w1 * r - m * we2**2 * r - m * w1**2 * r) * sin((a + b) / 2))


def tau_e2():
    """``tau_e`` row 2 as printed."""
    return (4 * M_T * l * r * (sin(a / 2) + sin((a - b) / 2) + sin((a + b) / 2)) * we1**2
            + r**2 * ((8 * M_H * w1**2 + 4 * M_T * w1**2 - 2 * m * we2**2 + 8 * m * w1**2
                       + 4 * m * we2 * w1) * sin(b / 2)
                      + (4 * m * we2 * w1 - 2 * m * we2**2) * sin(b)
                      + 2 * M_T * w1**2 * sin(a) + 4 * M_T * w1**2 * sin(a - b / 2)))


def tau_z(fix_square=False, fix_cross=False):
    """``tau_z``. The bracket ``-(m omega_e2^2 - m q1'^2 + 2 m omega_e2 q1')`` should read
    ``-m (omega_e2 - q1')^2``: ``fix_square`` flips ``- m q1'^2``, ``fix_cross`` flips ``+ 2 m omega_e2 q1'``."""
    bracket = m * we2**2 + (1 if fix_square else -1) * m * w1**2 + (-2 if fix_cross else 2) * m * we2 * w1
    return M_T * l * r * sin(a / 2) * we1**2 + r**2 / 2 * (-bracket * sin(b / 2) + m * w1**2 * sin(b)
                                                       + M_T * w1**2 * sin(a))


def tau_ge1():
    """``tau_g^e`` row 1 as printed."""
    return g * l * (2 * (M_H + M_T + m) * sin(q1 + a / 2 - lam)
                    - m * sin(q1 + a / 2 - b - lam) + m * sin(q1 - a / 2 + b - lam)
                    - (2 * M_H + 2 * M_T + m) * sin(q1 - a / 2 - lam))


def tau_ge2(fix_pair=False, fix_coefficient=False, fix_lambda=False):
    """``tau_g^e`` row 2. ``fix_pair``: ``(M_T + M_T) sin(alpha - q1 - lambda)`` ->
    ``M_T [sin(alpha - q1 - lambda) + sin(alpha - beta/2 - q1 - lambda)]``; ``fix_coefficient``:
    ``-2 (M_H + M_T + m) -> -(2 M_H + M_T + 2 m)`` on ``sin(q1 - beta/2 - lambda)``;
    ``fix_lambda``: ``sin(X - q1 - lambda) -> sin(X - q1 + lambda)`` in the terms with ``-q1``."""
    s = lam if fix_lambda else -lam
    pair = (M_T * sin(a - q1 + s) + M_T * sin(a - b / 2 - q1 + s)) if fix_pair else (M_T + M_T) * sin(a - q1 + s)
    k = (2 * M_H + M_T + 2 * m) if fix_coefficient else 2 * (M_H + M_T + m)
    return -2 * g * r * (pair + m * sin(b - q1 + s)
                         + (2 * M_H + M_T + 3 * m) * sin(q1 + b / 2 - lam)
                         + (2 * M_H + M_T + 2 * m) * sin(q1 - lam)
                         - k * sin(q1 - b / 2 - lam)
                         + M_T * sin(q1 + a - b / 2 - lam))


def tau_gz(fix_lambda=False):
    """``tau_g^z``. ``fix_lambda``: ``sin(X - q1 - lambda) -> sin(X - q1 + lambda)``, X = alpha, beta."""
    s = lam if fix_lambda else -lam
    return -g * r / 2 * ((2 * M_H + M_T + 2 * m) * sin(q1 - lam) + M_T * sin(a - q1 + s) + m * sin(b - q1 + s))


#: verdict name -> (the form as a function of its corrections, number of corrections)
CORRECTED_FORMS = {"tau_e row 1": (tau_e1, 2), "tau_z": (tau_z, 2), "tau_g^e row 2": (tau_ge2, 3),
                   "tau_g^z": (tau_gz, 1)}


# -- numerical comparison -------------------------------------------------------------------------
def _f(expr):
    """A numeric function of one sample (a dict symbol -> float) from a sympy expression."""
    fn = sp.lambdify(ALL_SYMBOLS, expr, "numpy")
    return lambda s: np.asarray(fn(*(s[x] for x in ALL_SYMBOLS)), dtype=float)


def random_samples(n, seed=0):
    """``n`` random states and parameters; ``q2, q3, q'`` consistent with the paper's variables."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        s = {m: rng.uniform(0.3, 5), M_H: rng.uniform(0, 5), M_T: rng.uniform(0.3, 5), l: rng.uniform(0.2, 1.5),
             r: rng.uniform(0.3, 1.5), g: rng.uniform(1, 20), lam: rng.uniform(-0.6, 0.6),
             d.J_L: 0.0, d.J_T: 0.0, q1: rng.uniform(-np.pi, np.pi), alpha: rng.uniform(-np.pi, np.pi),
             beta: rng.uniform(-np.pi, np.pi), omega_e1: rng.uniform(-3, 3), omega_e2: rng.uniform(-3, 3),
             omega_1: rng.uniform(-3, 3)}
        s[q2], s[q3] = s[q1] - s[beta] / 2, s[q1] - s[alpha] / 2
        s[dq1], s[dq2], s[dq3] = s[omega_1], s[omega_e2] - s[omega_1], s[omega_e1]
        out.append(s)
    return out


def relative_error(derived, printed, samples):
    """``max |printed - derived| / max |derived|`` over the samples (vectors compared entrywise)."""
    dv = [derived(s) for s in samples]
    pv = [printed(s) for s in samples]
    scale = max(float(np.max(np.abs(x))) for x in dv) or 1.0
    return max(float(np.max(np.abs(p - x))) for p, x in zip(pv, dv)) / scale


@dataclass(frozen=True)
class Verdict:
    name: str
    source: str
    agrees: bool                 # as printed
    error: float                 # relative error as printed
    fix: str = ""                # the evident typo and its correction, or the reading tried
    agrees_fixed: bool | None = None
    error_fixed: float | None = None
    note: str = ""


TOLERANCE = 1e-9


def _input_map():
    """``M(s)`` and ``d xi'' / d u = J^{-1} M^{-1} B`` of the derived swing dynamics, numerically."""
    sd = d.swing_dynamics()
    fM = _f(d.paper_layout(sd.M))
    Jinv_B = np.linalg.inv(np.array(d.decoupled_form().J, dtype=float)), np.array(sd.B, dtype=float)
    return fM, lambda s: Jinv_B[0] @ np.linalg.solve(fM(s), Jinv_B[1])


def _comparisons():
    """``(name, source, derived, printed, fixed or None, fix, note)`` for every printed form."""
    sd = d.swing_dynamics()
    df = d.decoupled_form()
    fM, input_map = _input_map()
    fIe, fIz = _f(I_E_PRINTED), _f(I_Z_PRINTED)
    gamma_lc = _f(I_e.inv() * d.output_levi_civita())
    q1_frozen = {omega_1: 0}
    rows = [
        ("I (mass-inertia tensor)", "Sec. II", _f(d.paper_layout(sd.M)), _f(I_PRINTED), None, "", ""),
        ("G (gravity, right-hand side)", "Sec. II", _f(sd.G), _f(G_PRINTED), None, "", ""),
        ("B (input matrix)", "Sec. II", _f(sd.B), _f(B_PRINTED), None, "", ""),
        ("Gamma(q, q') of the swing dynamics", "App. A", _f(d.paper_layout(sd.C)), _f(GAMMA_SWING_PRINTED),
         None, "", "equals the Christoffel form C(q, q')"),
        ("D = 16 det M / (M_T m l^2 r^4)", "Sec. III", lambda s: 16 * np.linalg.det(fM(s)) / (
            s[M_T] * s[m] * s[l]**2 * s[r]**4), _f(D), None, "", ""),
        ("I_e (through I_e^{-1} B_e = d omega_e'/du)", "Sec. III", lambda s: input_map(s)[:2],
         lambda s: np.linalg.solve(fIe(s), _f(B_E_PRINTED)(s)), None, "",
         "choice-free check of I_e with the printed B_e"),
        ("I_z (through I_z^{-1} tau_u^z = d omega_1'/du)", "Sec. III", lambda s: input_map(s)[2],
         lambda s: _f(TAU_U_Z_PRINTED)(s)[0] / fIz(s), None, "",
         "choice-free check of I_z with the printed tau_u^z row"),
    ]
    for i in range(2):
        for j in range(2):
            rows.append((f"B_e{i + 1}{j + 1}", "Sec. III", _f(df.B_e[i, j]), _f(B_E_PRINTED[i, j]), None, "", ""))
    rows += [
        ("tau_u^z row", "Sec. III", _f(df.tau_u_z), _f(TAU_U_Z_PRINTED), None, "", ""),
        ("tau_e row 1", "App. C (tau_e)", _f(df.tau_e[0]), _f(tau_e1()), _f(tau_e1(True, True)),
         "4 M_H q1'^2 r -> 4 (M_H + M_T) q1'^2 r, and m omega_e2^2 r belongs to the sin((alpha-beta)/2) "
         "group, not to sin(alpha/2): there the bracket is m r (omega_e2 - q1')^2", ""),
        ("tau_e row 2", "App. C (tau_e)", _f(df.tau_e[1]), _f(tau_e2()), None, "", ""),
        ("tau_z", "App. C (tau_z)", _f(df.tau_z), _f(tau_z()), _f(tau_z(True, True)),
         "-(m omega_e2^2 - m q1'^2 + 2 m omega_e2 q1') -> -m (omega_e2 - q1')^2 (two signs)", ""),
        ("tau_g^e row 1", "App. C (tau_g^e)", _f(df.tau_g_e[0]), _f(tau_ge1()), None, "", ""),
        ("tau_g^e row 2", "App. C (tau_g^e)", _f(df.tau_g_e[1]), _f(tau_ge2()),
         _f(tau_ge2(True, True, True)),
         "(M_T + M_T) sin(alpha - q1 - lambda) -> "
         "M_T [sin(alpha - q1 + lambda) + sin(alpha - beta/2 - q1 + lambda)]; "
         "-2(M_H + M_T + m) -> -(2 M_H + M_T + 2 m); m sin(beta - q1 - lambda) -> m sin(beta - q1 + lambda)",
         "all three corrections are needed (any two fail)"),
        ("tau_g^z", "App. C (tau_g^z)", _f(df.tau_g_z), _f(tau_gz()), _f(tau_gz(True)),
         "sin(alpha - q1 - lambda), sin(beta - q1 - lambda) -> "
         "sin(alpha - q1 + lambda), sin(beta - q1 + lambda)",
         "as printed it agrees on flat ground (lambda = 0) only"),
        ("Gamma(q_s, omega_s) vs Levi-Civita of I_e on G_e", "Sec. III", gamma_lc, _f(GAMMA_E_PRINTED),
         _f(GAMMA_E_PRINTED.subs(q1_frozen)), "reading: omega_s = (alpha', beta') with q1' = 0, i.e. -2 omega_e",
         "derived: the Levi-Civita connection of I_e(.; q1) with q1 frozen; "
         "the printed one also carries q1' through omega_s"),
        ("Gamma(q_s, omega_s): compatible with I_e along the motion", "Sec. III",
         _f((I_e.diff(alpha) * DA + I_e.diff(beta) * DB) / 2),
         _f((I_E_PRINTED * GAMMA_E_PRINTED + (I_E_PRINTED * GAMMA_E_PRINTED).T) / 2), None, "",
         "sym(I_e Gamma) = I_e'/2, so d/dt(w^T I_e w / 2) = w^T I_e (w' + Gamma w)"),
        ("I_z connection term -M_T r l sin(theta_1)", "Sec. III", _f(d.zero_dynamics_christoffel()),
         _f(i_z_connection_term(alpha)), _f(i_z_connection_term(alpha / 2)),
         "theta_1 is undefined; read as alpha (as printed column) and as alpha/2 (fixed column): neither",
         "derived: (1/2) dI_z/dq1 = r^2 (M_T sin alpha + 2 m sin beta) / 2; no reading found"),
    ]
    return rows


@lru_cache(maxsize=None)
def paper_verdicts(n_samples=40, seed=0):
    """Every printed closed form against the derivation: a tuple of ``Verdict``."""
    samples = random_samples(n_samples, seed)
    out = []
    for name, source, derived, printed, fixed, fix, note in _comparisons():
        err = relative_error(derived, printed, samples)
        err_fixed = relative_error(derived, fixed, samples) if fixed is not None else None
        out.append(Verdict(name=name, source=source, agrees=err < TOLERANCE, error=err, fix=fix,
                           agrees_fixed=None if err_fixed is None else err_fixed < TOLERANCE,
                           error_fixed=err_fixed, note=note))
    return tuple(out)


def verdict_table_markdown(verdicts=None):
    """The verdicts as a Markdown table."""
    verdicts = paper_verdicts() if verdicts is None else verdicts
    yes = {True: "agrees", False: "**disagrees**", None: ""}

    def err(x):  # rounding-level errors vary with the platform's libm/BLAS: not printed
        return "< 1e-12" if x < 1e-12 else f"{x:.1e}"

    lines = ["| printed form | where | as printed (rel. error) | fix or reading "
             "| with the fix (rel. error) | note |",
             "|---|---|---|---|---|---|"]
    for v in verdicts:
        fixed = "" if v.agrees_fixed is None else f"{yes[v.agrees_fixed]} ({err(v.error_fixed)})"
        cells = (v.name, v.source, f"{yes[v.agrees]} ({err(v.error)})", v.fix, fixed, v.note)
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":  # pragma: no cover
    print(verdict_table_markdown())
