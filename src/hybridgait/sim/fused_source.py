"""The source of the closed loop generated for a robot's structure (``sim.fused``, whose notes
say what it is): its mass matrices, drifts and constant outputs the package's kernels run on
sympy symbols (``hybridgait.traced``) and printed, the linear algebra written out. Imported only
to write a module (sympy takes a third of a second to import)."""

import re

import numpy as np
import sympy as sp
from sympy.printing.precedence import PRECEDENCE
from sympy.printing.str import StrPrinter

from ..control.outputs import OUTPUTS, outputs_into
from ..model import kernels
from ..model.kernels import ROBOT
from ..traced import traced
from .fused import IMPORTS, elimination_order


class _Code:
    def __init__(self):
        self.lines = []

    def __call__(self, line, indent=1):
        self.lines.append("    " * indent + line)


class _Printer(StrPrinter):
    """Python source of an expression, small powers as products (``x*x``, not ``x**2``)."""

    def _print_Pow(self, expr):
        base, power = expr.as_base_exp()
        if power.is_Integer and 1 < power < 5:
            return "*".join([self.parenthesize(base, PRECEDENCE["Mul"])] * int(power))
        return super()._print_Pow(expr)


_PRINT = _Printer().doprint


def _symbols(name, pattern):
    """Symbols printed as the generated code's reads of array ``name`` where ``pattern`` holds, 0
    elsewhere (an object array of ``pattern``'s shape)."""
    out = np.zeros(pattern.shape, object)
    for index in zip(*np.nonzero(pattern)):
        out[index] = sp.Symbol(f"{name}[{', '.join(str(i) for i in index)}]")
    return out


def _angles(n):
    """``(s, c, dq, cd, sd)``: symbols for ``sin q``, ``cos q``, ``q'`` and the differences'
    cosines and sines (``cd_ij = cos(q_i - q_j)``, ``sd_ij = -sd_ji``), as the generated code
    names them."""
    s, c, dq = (np.array([sp.Symbol(f"{k}{i}") for i in range(n)], object) for k in ("s", "c", "dq"))
    cd, sd = np.ones((n, n), object), np.zeros((n, n), object)
    for i in range(n):
        for j in range(i):
            cd[i, j] = cd[j, i] = sp.Symbol(f"cd{i}_{j}")
            sd[i, j] = sp.Symbol(f"sd{i}_{j}")
            sd[j, i] = -sd[i, j]
    return s, c, dq, cd, sd


def _model(code, S, name, row, trig):
    """Lines computing ``name``'s mass matrix entries ``{name}M_i_j`` (lower triangle) and drift
    ``{name}f_i`` from the row ``row``: the kernels' own ``mass_matrix_into`` and ``drift_into``
    traced on symbols (``hybridgait.traced``), the entries the structure has zero dropped."""
    n = S.n
    arrays = {"W": ("W_", S.W), "V": ("V_", S.V), "J": ("J_", S.J), "w": ("w_", S.w), "u": ("uu_", S.u)}
    for field, (array, pattern) in arrays.items():
        if pattern.any():
            code(f"{array} = ROBOT.{field}({row})")
    code(f"g_, cs_, sn_ = ROBOT.g({row}), ROBOT.cos_slope({row}), ROBOT.sin_slope({row})")
    P = ROBOT.replaced(S.row, g=sp.Symbol("g_"), cos_slope=sp.Symbol("cs_"), sin_slope=sp.Symbol("sn_"),
                       across=int(S.V.any() or S.u.any()),
                       **{field: _symbols(array, pattern) for field, (array, pattern) in arrays.items()})
    s, c, dq, cd, sd = _angles(n)
    M, f = np.zeros((n, n), object), np.zeros(n, object)
    traced(kernels.mass_matrix_into, sp.sin, sp.cos)(P, cd, sd, M)
    traced(kernels.drift_into, sp.sin, sp.cos)(P, s, c, sd, dq, f)
    lines = [(f"{name}M_{i}_{j}", M[i, j]) for i in range(n) for j in range(i + 1) if S.M[i, j]]
    lines += [(f"{name}f_{i}", f[i]) for i in range(n)]
    for _, expr in lines:
        trig.uses(expr)
    for target, expr in lines:
        code(f"{target} = {_PRINT(sp.sympify(expr))}")


def _constant_outputs(code, S):
    """Lines computing constant outputs ``y``, ``y'`` into ``SWING``'s rows: the package's own
    ``outputs_into`` traced on symbols; returns ``J_y``'s entries (expressions, None where zero).
    Constant outputs have no velocity term (asserted)."""
    n, p = S.n, S.p
    O = OUTPUTS.replaced(S.outputs_row, H0=_symbols("H", S.H), a=_symbols("a_", np.ones((p, 1), bool)))
    q = np.array([sp.Symbol(f"q{i}") for i in range(n)], object)
    dq = np.array([sp.Symbol(f"dq{i}") for i in range(n)], object)
    y, dy, bias, h, dh, ddh = (np.zeros(p, object) for _ in range(6))
    Jy = np.zeros((p, n), object)
    traced(outputs_into, sp.sin, sp.cos)(O, q, dq, h, dh, ddh, y, dy, Jy, bias)
    assert all(sp.sympify(b) == 0 for b in bias)
    for i in range(p):
        code(f"y[{i}] = {_PRINT(sp.sympify(y[i]))}")
        code(f"dy[{i}] = {_PRINT(sp.sympify(dy[i]))}")
    return lambda i, j: None if sp.sympify(Jy[i, j]) == 0 else _PRINT(sp.sympify(Jy[i, j]))


def _entry(name, i, j):
    return f"{name}M_{max(i, j)}_{min(i, j)}"


def _factor(code, S, name, order, L):
    """Lines factoring ``name``'s mass matrix ``M = L D L^T`` (``L`` unit lower triangular,
    ``{name}L_a_b`` in the elimination order; ``{name}r_a = 1 / D_a``): Cholesky's factor with no
    square roots."""
    n = S.n
    for j in range(n):
        for i in range(j + 1, n):          # E_ij = L_ij D_j first, then L_ij
            if L[i, j]:
                terms = [_entry(name, order[i], order[j]) if S.M[order[i], order[j]] else "0.0"]
                terms += [f"{name}L_{i}_{k} * {name}E_{j}_{k}" for k in range(j) if L[i, k] and L[j, k]]
                code(f"{name}E_{i}_{j} = " + " - ".join(terms))
        pivot = [_entry(name, order[j], order[j])] + [f"{name}L_{j}_{k} * {name}E_{j}_{k}" for k in range(j) if L[j, k]]
        code(f"{name}r_{j} = 1.0 / (" + " - ".join(pivot) + ")")
        for i in range(j + 1, n):
            if L[i, j]:
                code(f"{name}L_{i}_{j} = {name}E_{i}_{j} * {name}r_{j}")


def _solve(code, S, name, order, L, rhs, out):
    """Lines solving ``M x = b`` by the factor: ``rhs(i)`` the right side's entry ``i`` (an
    expression, or None for a structural zero), ``{out}_i`` the solution."""
    n = S.n
    nonzero = set()
    for a in range(n):                     # L z = P b
        base = rhs(order[a])
        subs = [f"{name}L_{a}_{k} * {out}z_{k}" for k in range(a) if L[a, k] and k in nonzero]
        if base is None and not subs:
            continue
        value = base if base is not None else "-" + subs.pop(0)
        code(f"{out}z_{a} = " + " - ".join([value] + subs))
        nonzero.add(a)
    for a in range(n - 1, -1, -1):         # L^T x = D^-1 z
        terms = [f"{out}z_{a} * {name}r_{a}" if a in nonzero else "0.0"] + [
            f"{name}L_{k}_{a} * {out}x_{k}" for k in range(a + 1, n) if L[k, a]]
        code(f"{out}x_{a} = " + " - ".join(terms))
    for a in range(n):
        code(f"{out}_{order[a]} = {out}x_{a}")


class _Trig:
    """The sines and cosines of differences, each pair formed once, where an expression uses it."""

    def __init__(self, code):
        self.code, self.done = code, set()

    def uses(self, expr):
        for symbol in sorted(sp.sympify(expr).free_symbols, key=str):
            match = re.fullmatch(r"[cs]d(\d+)_(\d+)", symbol.name)
            if match and match.groups() not in self.done:
                i, j = self.done.add(match.groups()) or match.groups()
                self.code(f"cd{i}_{j} = c{i} * c{j} + s{i} * s{j}")
                self.code(f"sd{i}_{j} = s{i} * c{j} - c{i} * s{j}")


def source(S, digest):
    """The generated module's source for the structure ``S``."""
    n, m, p = S.n, S.m, S.p
    order, L = elimination_order(S.M)
    code = _Code()
    code("@kernel(RHS_SIGNATURE, description=\"the closed loop, fused\")", 0)
    code("def fused_rhs(system, t, x, out):", 0)
    code("data, W = system.data, system.work")
    code("s, c, u, acc, at = SWING.s(W), SWING.c(W), SWING.u(W), SWING.acc(W), SWING.at(W)")
    for i in range(n):
        code(f"q{i}, dq{i} = x[{i}], x[{n + i}]")
        code(f"s{i}, c{i} = sin(q{i}), cos(q{i})")
        code(f"s[{i}], c[{i}] = s{i}, c{i}")
    trig = _Trig(code)
    if p:
        code("q, dq = x[:%d], x[%d:%d]" % (n, n, 2 * n))
        code("domain = int(SWING.tail(W)[5])")
        code("y, dy, v = SWING.y(W), SWING.dy(W), SWING.v(W)")
        if S.constant:                     # y = H0 q - a: J_y = H0, no velocity term
            code("O = domain_outputs(data, domain)")
            code("H, a_ = OUTPUTS.H0(O), OUTPUTS.a(O)")
            Jy, bias = _constant_outputs(code, S), (lambda i: None)
        else:
            code("Jy, bias = SWING.Jy(W), SWING.bias(W)")
            code("outputs_into(domain_outputs(data, domain), q, dq, SWING.h(W), SWING.dh(W), SWING.ddh(W), y, dy, Jy, "
                 "bias)")
            Jy, bias = (lambda i, j: f"Jy[{i}, {j}]"), (lambda i: f"bias[{i}]")
        code(("_law" if S.law else "system.law") + f"(domain_params(data, domain), q, dq, s, c, y, dy, x[{2 * n}:], v, "
             "SWING.dz(W), "
             "SWING.law_work(W))")
        code("N = PROBLEM.nominal(data)")
        _model(code, S, "n", "N", trig)
        _factor(code, S, "n", order, L)
        code("NB = ROBOT.B(N)")
        _solve(code, S, "n", order, L, lambda i: f"nf_{i}", "Xf")
        for k in range(m):
            _solve(code, S, "n", order, L, lambda i, k=k: f"NB[{i}, {k}]" if S.B[i, k] else None, f"X{k}")
        for i in range(p):                 # A u = r: A = J_y M^-1 B, r = v - b - J_y M^-1 f
            terms = [f"v[{i}]"] + ([bias(i)] if bias(i) else []) + [f"{Jy(i, j)} * Xf_{j}" for j in range(n)
                                                                      if Jy(i, j)]
            code(f"r_{i} = " + " - ".join(terms))
            for k in range(m):
                code(f"A_{i}_{k} = " + (" + ".join(f"{Jy(i, j)} * X{k}_{j}" for j in range(n) if Jy(i, j)) or "0.0"))
        if p == 1:
            code("u[0] = r_0 / A_0_0")
        elif p == 2:                       # Cramer's rule
            code("det = 1.0 / (A_0_0 * A_1_1 - A_0_1 * A_1_0)")
            code("u[0] = (A_1_1 * r_0 - A_0_1 * r_1) * det")
            code("u[1] = (A_0_0 * r_1 - A_1_0 * r_0) * det")
        else:
            code("A = SWING.A(W)")
            for i in range(p):
                code(f"u[{i}] = r_{i}")
                for k in range(m):
                    code(f"A[{i}, {k}] = A_{i}_{k}")
            code(f"piv_out = pivots(system.ints, {n}, {p})[1]")
            code("lu_factor(A, piv_out)")
            code("lu_solve(A, piv_out, u)")
        code("L_ = PROBLEM.limits(data)")
        code("limit = LIMITS.torque_limit(L_)")
        code("if LIMITS.saturate(L_) != 0 and limit < inf:")
        for k in range(m):
            code(f"u[{k}] = min(max(u[{k}], -limit), limit)", 2)
    else:
        for k in range(m):
            code(f"u[{k}] = 0.0")
    code("P = PROBLEM.plant(data)")
    _model(code, S, "p", "P", trig)
    _factor(code, S, "p", order, L)
    code("PB = ROBOT.B(P)")
    for i in range(n):
        terms = [f"pf_{i}"] + [f"PB[{i}, {k}] * u[{k}]" for k in range(m) if S.B[i, k]]
        code(f"b_{i} = " + " + ".join(terms))
    _solve(code, S, "p", order, L, lambda i: f"b_{i}", "a")
    if p:
        code("dz = SWING.dz(W)")
        code(f"for i in range(x.size - {2 * n}):")
        code(f"out[{2 * n} + i] = dz[i]", 2)
    for i in range(n):
        code(f"out[{i}] = dq{i}")
        code(f"out[{n + i}] = a_{i}")
        code(f"acc[{i}] = a_{i}")
    code("for j in range(x.size):")
    code("at[j] = x[j]", 2)
    code("_counts(system.ints)[2] += 1")
    body = "\n".join(code.lines)
    used = set(re.findall(r"\w+", body))
    header = [f'"""Generated by {__name__} (do not edit: edit the generator). {digest}"""']
    for module, names in (("math", "cos, inf, sin"), *IMPORTS.items()):
        names = [name for name in names.split(", ") if name in used]
        if names:
            header.append(f"from {module} import {', '.join(names)}")
    if S.law is not None:                  # the controller's law, its own code compiled in
        module, name = S.law
        header += ["from numba import njit", f"from {module} import {name}", "",
                   f"_law = njit(_nrt=False, inline=\"always\")({name}.py_func)"]
    return "\n".join(header) + "\n\n\n" + body + "\n"
