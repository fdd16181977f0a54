"""The closed loop as straight-line code, generated for each robot's structure from its model.

``swing.swing_rhs`` is written once for every robot: loops over the rows of ``model.kernels.ROBOT``,
an LU factorization with pivoting of each mass matrix (the controller's model's and the
plant's), three solves, and the sines and cosines of every pair of angles. ``fused_rhs(problem)``
is the same closed loop written out for one robot's *structure* (its tree: which entries of
``W``, ``V``, ``J``, ``w``, ``u`` and ``B`` can be non-zero, whatever the parameters), as the
source of a kernel of ``system.RHS_SIGNATURE``:

* the mass matrices, drifts and constant outputs are the package's own kernels
  (``kernels.mass_matrix_into``, ``drift_into``, ``outputs.outputs_into``) run on sympy symbols
  (``hybridgait.traced``), printed as code (``fused_source``): the physics is written once;
* only the entries that can be non-zero are read (from the row, at run time: one kernel serves
  every parameter set of the robot, the controller's model and the plant alike);
* each mass matrix, symmetric positive definite, is solved by its Cholesky factor (as
  ``M = L D L^T``, no square roots, no pivoting), unrolled, in an elimination order that keeps
  the factor as sparse as the matrix (the least fill-in, greedily: for the paper's walker the
  swing leg first, which couples to the stance leg only, so that the factor fills nothing in;
  the stance leg first would couple the swing leg and the torso); the controller's model's
  factor solves for its drift and for every column of ``B``;
* the sines and cosines of the angles' differences are formed only where an entry needs them;
* constant outputs are inlined (``J_y = H0``, no velocity term), the decoupling matrix is solved
  by Cramer's rule up to 2 x 2 (the package's LU beyond), and the controller's law, a law of the
  package's, is compiled in from its own source (a user's own law is called through its
  pointer, as ``swing_rhs`` calls every law); other outputs are the package's ``outputs_into``.

What the fused kernel writes into the walker's scratch (``SWING``: the state it evaluated, ``s``,
``c``, ``u``, ``acc``) is what the guards and statistics read after it. Domains that hold a
contact keep ``swing.held_rhs``.

The structure of a robot is found by building it at its parameters and at a random perturbation
of them (each scaled by a factor in ``[1.1, 1.6]`` and moved by ``[0.01, 0.06]``, so that a zero
parameter becomes non-zero; drawn again where it builds no robot): an entry zero at both is zero
for every parameter set (each entry is a polynomial in the parameters). A robot that cannot be
built so perturbed is treated as dense (every entry read).

The generator is the source: the generated module is written into numba's cache folder (or,
where the installation cannot be written to, the user's cache folder), named by the structure's
hash, with the hash of what it compiles in (``dependencies``) in its first line, so an edit of
any of those rewrites it and numba, which caches its compiled code beside it, compiles it again;
a finder on ``sys.meta_path`` imports it by its name (``compile_all``'s processes do). A module
whose first line has the current hash is not generated again (nor sympy imported).
"""

import hashlib
import importlib
import importlib.abc
import importlib.util
import os
import sys
from pathlib import Path

import numpy as np
from numba.core import config

from .. import _cache

HERE = Path(__file__).resolve()
#: where the generated modules go: beside numba's cache, or (an installation that cannot be written
#: to, as numba does then) the user's cache folder
FOLDERS = (Path(config.CACHE_DIR or HERE.parent / "__pycache__") / "fused",
           Path.home() / ".cache" / "hybridgait" / "fused")

#: the generator of the modules' source (imported only to write one: it imports sympy)
SOURCE = "hybridgait.sim.fused_source"
#: what the generated module imports, by module
IMPORTS = {"hybridgait.control.outputs": "OUTPUTS, outputs_into", "hybridgait.kernel": "kernel",
           "hybridgait.linalg": "lu_factor, lu_solve", "hybridgait.model.kernels": "ROBOT",
           "hybridgait.sim.options": "LIMITS",
           "hybridgait.sim.swing": "PROBLEM, SWING, _counts, domain_outputs, domain_params, pivots",
           "hybridgait.sim.system": "RHS_SIGNATURE"}


class Structure:
    """Which entries of a robot's rows can be non-zero: ``W``, ``V``, ``J`` (n, n), ``w``, ``u``
    (n), ``B`` (n, m), booleans; ``n``, ``m``; its outputs' (``control.VirtualConstraints``, or
    None): ``p`` of them, ``constant`` (their kind), ``H`` (the pattern of their ``H0``)."""

    def __init__(self, robots, outputs=None, law=None):
        rows = [r for robot in robots for r in _variants(robot)]
        n, m = robots[0].n, robots[0].m
        if any(r is None for r in rows):
            full = np.ones((n, n), bool)
            self.W, self.V, self.J, self.w, self.u = full, full, full, np.ones(n, bool), np.ones(n, bool)
            self.B = np.ones((n, m), bool)
        else:
            self.W, self.V, self.J = (np.any([r[k] != 0 for r in rows], axis=0) for k in ("W", "V", "J"))
            self.w, self.u, self.B = (np.any([r[k] != 0 for r in rows], axis=0) for k in ("w", "u", "B"))
        self.n, self.m = n, m
        self.row = robots[0].row                           # a template (its sizes) for the traced model
        self.outputs_row = None if outputs is None else outputs.row
        self.M = self.W | self.V | self.J | self.J.T | np.eye(n, dtype=bool)
        self.p = 0 if outputs is None else outputs.p
        self.constant = outputs is not None and outputs.kind == "constant"
        self.H = np.zeros((self.p, n), bool) if outputs is None else np.asarray(outputs.H0) != 0
        #: ``(module, name)`` of the controller's law where it is a kernel of the package (its code is
        #: then compiled into the closed loop), else None (called through its pointer, as a law of a
        #: user's own)
        self.law = None
        module = sys.modules.get(getattr(law, "__module__", None) or "")
        name = getattr(getattr(law, "py_func", None), "__name__", None)
        ours = module is not None and module.__name__.startswith("hybridgait.")
        if self.p and ours and getattr(module, name or "", None) is law:       # (no outputs: no law called)
            self.law = (module.__name__, name)

    def key(self):
        bits = np.concatenate([a.ravel() for a in (self.W, self.V, self.J, self.w, self.u, self.B, self.H)]
                              + [[self.constant]]).astype(np.uint8)
        digest = hashlib.sha256(bits.tobytes() + repr(self.law).encode())
        return f"n{self.n}m{self.m}p{self.p}_" + digest.hexdigest()[:12]


def _variants(robot):
    """The rows of ``robot`` at its parameters and at a perturbation of them (None: none of 8
    drawn perturbations builds a robot, e.g. every one puts a centre of mass beyond its link)."""
    random = np.random.default_rng(20261224)
    for _ in range(8):
        changed = {k: v * random.uniform(1.1, 1.6) + random.uniform(0.01, 0.06) for k, v in robot.parameters.items()}
        try:
            return [_rows(robot), _rows(robot.replace(**changed))]
        except (ValueError, ZeroDivisionError, OverflowError):
            continue
    return [_rows(robot), None]


def _rows(robot):
    return {"W": robot.W, "V": robot.V, "J": robot.J, "w": robot.w, "u": robot.u, "B": np.asarray(robot.B)}


def elimination_order(pattern):
    """An order of the coordinates for Cholesky with little fill-in (greedy minimum degree, ties
    to the lower index), and the factor's pattern in that order."""
    n = pattern.shape[0]
    graph = {i: set(np.flatnonzero(pattern[i])) - {i} for i in range(n)}
    order = []
    while graph:
        i = min(graph, key=lambda k: (len(graph[k]), k))
        order.append(i)
        neighbours = graph.pop(i)
        for a in neighbours:
            graph[a] = (graph[a] | neighbours) - {a, i}
    P = pattern[np.ix_(order, order)].copy()
    for j in range(n):                     # fill-in of the factor, column by column
        rows = [i for i in range(j + 1, n) if P[i, j]]
        for a in rows:
            for b in rows:
                P[a, b] = True
    return order, np.tril(P)


def dependencies(S):
    """The hash of what the generated code for ``S`` compiles in: the modules it imports (the
    controller's law's among them) and this one, each with what it imports (``_cache.stamp``)."""
    digest = hashlib.sha256()
    for module in sorted(IMPORTS) + [__name__, SOURCE] + ([S.law[0]] if S.law else []):
        digest.update(_cache.stamp(importlib.util.find_spec(module).origin).encode())
    return digest.hexdigest()


def fused_rhs(problem):
    """The fused closed loop of ``problem``'s robot (plant and controller's model), generated,
    compiled and cached on first use."""
    S = Structure([problem.plant, problem.controller.nominal], problem.controller.outputs, problem.law)
    name = f"{__name__}_{S.key()}"
    if name not in sys.modules:
        stamp = f"structure {S.key()}, dependencies {dependencies(S)}"
        for folder in FOLDERS:
            path = folder / f"{name}.py"
            try:
                if not _stamped(path, stamp):      # written anew (numba recompiles a file that changed)
                    from .fused_source import source

                    folder.mkdir(parents=True, exist_ok=True)
                    tmp = path.with_suffix(f".{os.getpid()}.tmp")
                    tmp.write_text(source(S, stamp))
                    tmp.replace(path)
                break
            except OSError:
                continue
    return importlib.import_module(name).fused_rhs


def _stamped(path, stamp):
    """Whether the module at ``path`` was generated with ``stamp`` (its first line says so)."""
    try:
        with open(path) as f:
            return stamp in f.readline()
    except OSError:
        return False


class _Generated(importlib.abc.MetaPathFinder):
    """Finds the generated modules by name (``fused_rhs`` writes them; ``kernel.compile_all``'s
    processes import them so)."""

    def find_spec(self, name, path, target=None):
        if name.startswith(f"{__name__}_"):
            for folder in FOLDERS:
                file = folder / f"{name}.py"
                if file.is_file():
                    return importlib.util.spec_from_file_location(name, file)
        return None


sys.meta_path.append(_Generated())
