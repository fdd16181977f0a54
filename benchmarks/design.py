"""How robust and how fast the gait design is: ``rabbit-walk`` from perturbed first guesses.

    python benchmarks/design.py [--guesses 20] [--seed 0]

Designs the built-in ``rabbit-walk`` (RABBIT, 0.75 m/s, 0.1 m clearance, realistic limits) with
SciPy's SLSQP (what ``hybridgait design`` uses) and with ``trust-constr`` from the design
file's first guess, then with SLSQP from ``--guesses`` perturbed first guesses: every free
Bezier control point moved by a uniform +-5 deg, ``theta-`` by +-2 deg and ``theta'-`` by
+-20 %. Reports for each: converged or not, the cost reached (the torque cost, N^2 m s), the
iterations, the evaluations and the wall time; then how many perturbed guesses converged and
whether they reached the same optimum (cost within 1e-6 relative of the unperturbed one).
"""

import argparse
import math
import time

import numpy as np
from scipy.optimize import minimize

from hybridgait.design.solve import _stacked, solve
from hybridgait.design.spec import load_design


def trust_constr(design, x0, max_iterations):
    design.scale = 1.0
    design.scale = design.raw_cost(design.gait(x0))
    calls = [0]

    def counted(f):
        def g(x):
            calls[0] += 1
            return f(x)
        return g

    began = time.perf_counter()
    res = minimize(counted(design.cost), x0, method="trust-constr",
                   constraints=[{"type": "eq", "fun": counted(lambda x: _stacked(design, x, True))},
                                {"type": "ineq", "fun": counted(lambda x: _stacked(design, x, False))}],
                   options=dict(maxiter=max_iterations * 3, gtol=1e-9, xtol=1e-12))
    seconds = time.perf_counter() - began
    feasible = design.binding(res.x)[1] <= 1e-6
    return res.success and feasible, design.raw_cost(design.gait(res.x)), res.nit, calls[0], seconds


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--guesses", type=int, default=20)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()
    spec = load_design("rabbit-walk")
    design, x0 = spec.problem()
    iterations = spec.settings["max_iterations"]
    base = solve(design, x0, iterations)
    print(f"SLSQP from the file's guess: {base.message}; cost {base.cost:.6g}, {base.iterations} iterations, "
          f"{base.evaluations} evaluations, {base.seconds:.1f} s")
    ok, cost, nit, calls, seconds = trust_constr(design, x0, iterations)
    print(f"trust-constr from the file's guess: {'converged' if ok else 'not converged'}; cost {cost:.6g}, "
          f"{nit} iterations, {calls} evaluations, {seconds:.1f} s")
    rng = np.random.default_rng(args.seed)
    p_out = design.p * (design.degree - 1)
    rows = []
    for k in range(args.guesses):
        x = x0.copy()
        x[:p_out] += np.radians(rng.uniform(-5.0, 5.0, p_out))
        x[-2] += math.radians(rng.uniform(-2.0, 2.0))
        x[-1] *= rng.uniform(0.8, 1.2)
        r = solve(design, x, iterations)
        same = r.converged and abs(r.cost / base.cost - 1.0) < 1e-6
        rows.append((r.converged, same, r.seconds, r.iterations))
        print(f"guess {k + 1}: {r.message}; cost {r.cost:.6g}{' (the same optimum)' if same else ''}, "
              f"{r.seconds:.1f} s")
    converged = sum(c for c, _, _, _ in rows)
    same = sum(s for _, s, _, _ in rows)
    times = [t for c, _, t, _ in rows if c]
    print(f"perturbed guesses: {converged} of {len(rows)} converged, {same} to the same optimum; "
          f"median time {np.median(times) if times else float('nan'):.1f} s, "
          f"median iterations {np.median([i for c, _, _, i in rows if c]) if times else float('nan'):.0f}")


if __name__ == "__main__":
    main()
