"""numba's cache follows the code's real dependencies (``hybridgait._cache``): an edit recompiles
the functions of the modules that import the edited one, and nothing else."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import hybridgait
from hybridgait import _cache, kernel
from hybridgait.scenarios import load_scenario
from hybridgait.sim.walk import walk_kernel

PACKAGE = Path(hybridgait.__file__).resolve().parent


def _module_file(k):
    return str(Path(sys.modules[k.py_func.__module__].__file__).resolve())


def _walk_kernels():
    return load_scenario("paper-fig4").build().problem.kernels()


def _edited(path):
    """``{path: content}``: the file with one more line, as an edit would leave it."""
    return {str(path): Path(path).read_bytes() + b"\n# an edit\n"}


def test_an_edit_of_a_controller_that_the_walk_does_not_run_leaves_its_cache_valid():
    passive = PACKAGE / "control" / "passive.py"
    for k in _walk_kernels():
        assert str(passive) not in _cache.closure(_module_file(k)), k.label
        assert _cache.stamp(_module_file(k), _edited(passive)) == _cache.stamp(_module_file(k)), k.label
    assert _cache.stamp(str(passive), _edited(passive)) != _cache.stamp(str(passive))


def test_an_edit_of_an_integration_method_that_the_walk_does_not_run_leaves_its_cache_valid():
    """The default walk runs Dopri5: BDF's and the exponential method's files are none of its
    kernels' dependencies (the walk's record of a walker, ``sim.walker``, is apart from the
    problem that chooses among the methods)."""
    for method in ("bdf.py", "exponential.py"):
        path = PACKAGE / "sim" / method
        for k in _walk_kernels():
            assert str(path) not in _cache.closure(_module_file(k)), (method, k.label)
            assert _cache.stamp(_module_file(k), _edited(path)) == _cache.stamp(_module_file(k)), (method, k.label)


def test_an_edit_of_a_callee_invalidates_its_callers_and_only_them():
    """The stale-cache guard: the robot's equations are compiled into the swing phase's kernels (the
    closed loop generated for the robot, ``sim.fused``, among them), the impact and the walk; the
    integrator calls them through a pointer, and the controller's law never."""
    equations = PACKAGE / "model" / "kernels.py"
    changed = {k.label for k in _walk_kernels()
               if _cache.stamp(_module_file(k), _edited(equations)) != _cache.stamp(_module_file(k))}
    fused = load_scenario("paper-fig4").build().problem.hooks.rhs.label
    assert fused.startswith("hybridgait.sim.fused_")
    assert changed == {fused, "hybridgait.sim.swing.swing_guard",
                       "hybridgait.sim.swing.swing_on_step", "hybridgait.sim.swing.swing_start",
                       "hybridgait.sim.impacts.foot_strike", "hybridgait.sim.walk.walk_core"}


def test_an_edit_of_the_controller_recompiles_its_law_and_the_closed_loop_it_is_compiled_into():
    """The generated closed loop compiles the package's law in (``sim.fused``): an edit of the
    geometric PID recompiles the two, not the walk, its guards or the integrator."""
    pid = PACKAGE / "control" / "geometric_pid.py"
    changed = {k.label for k in _walk_kernels()
               if _cache.stamp(_module_file(k), _edited(pid)) != _cache.stamp(_module_file(k))}
    fused = load_scenario("paper-fig4").build().problem.hooks.rhs.label
    assert changed == {fused, "hybridgait.control.geometric_pid.geometric_law",
                       "hybridgait.control.geometric_pid.geometric_after_impact"}


def test_an_edit_of_the_terrain_recompiles_what_calls_the_ground_not_the_integrator():
    """The integrator only hands the ground on (its type is ``terrain/signature.py``'s)."""
    terrain = PACKAGE / "terrain" / "kernels.py"
    changed = {k.label for k in _walk_kernels()
               if _cache.stamp(_module_file(k), _edited(terrain)) != _cache.stamp(_module_file(k))}
    assert "hybridgait.terrain.kernels.plane_ground" in changed and "hybridgait.sim.swing.swing_guard" in changed
    assert "hybridgait.sim.runge_kutta.integrate_rk" not in changed
    assert not any(label.startswith("hybridgait.control.") for label in changed)


def test_the_closure_follows_imports_of_modules_not_packages():
    walk = str(PACKAGE / "sim" / "walk.py")
    files = {Path(p).relative_to(PACKAGE).as_posix() for p in _cache.closure(walk)}
    assert {"sim/walk.py", "sim/swing.py", "model/kernels.py", "layout.py", "views.py"} <= files
    assert "control/__init__.py" not in files and "analysis/__init__.py" not in files


def test_the_walk_is_cached_with_the_dependency_stamp():
    walk_kernel.compile()
    assert walk_kernel.cached()
    assert isinstance(walk_kernel.dispatcher._cache._impl.locator, _cache.DependencyStamp)


RUN = """
import sys
from hybridgait import kernel
from hybridgait.scenarios import load_scenario
from hybridgait.simulate import simulate
compiled = []
kernel.listen(lambda event, cs: compiled.extend(c.label for c in cs) if event == "start" else None)
setup = load_scenario("paper-fig4").build(2, trajectory=False)
kernel.compile_all(setup.problem.kernels(), workers=1)
result = simulate("paper-fig4", steps=2, trajectory=False)
print(repr(result.step_times().tolist()))
print(" ".join(sorted(set(compiled))))
"""


@pytest.mark.slow
def test_editing_one_module_recompiles_only_what_depends_on_it(tmp_path):
    """A copy of the package with a cache of its own: walk (compiles everything), edit
    ``control/passive.py`` (nothing compiles again), edit ``sim/walk.py`` (the walk only)."""
    shutil.copytree(PACKAGE, tmp_path / "pkg" / "hybridgait", ignore=shutil.ignore_patterns("__pycache__"))
    env = {**os.environ, "PYTHONPATH": str(tmp_path / "pkg"), "NUMBA_CACHE_DIR": str(tmp_path / "cache")}

    def run():
        out = subprocess.run([sys.executable, "-c", RUN], capture_output=True, text=True, env=env, cwd=tmp_path,
                             timeout=900)
        assert out.returncode == 0, out.stderr
        times, labels = out.stdout.split("\n")[-3:-1]
        return times, set(labels.split())

    first_times, first = run()
    assert "hybridgait.sim.walk.walk_core" in first and any(k.startswith("hybridgait.sim.fused_") for k in first)
    with open(tmp_path / "pkg" / "hybridgait" / "control" / "passive.py", "a") as f:
        f.write("\n# an edit\n")
    times, again = run()
    assert (times, again) == (first_times, set())
    with open(tmp_path / "pkg" / "hybridgait" / "sim" / "walk.py", "a") as f:
        f.write("\n# an edit\n")
    times, again = run()
    assert times == first_times
    assert again == {"hybridgait.sim.walk.walk_core"}


def test_a_first_compilation_is_shared_out_by_the_shipped_compile_times(monkeypatch):
    """On a machine that has measured nothing, the shares follow ``compile-estimates.json``: the
    paper's walk's kernels split into two shares whose times differ by less than the smallest
    kernel of over a second (longest first, each to the lighter share), not into shares of equal
    count (which put the walk, the closed loop and the impact in one: 9.4 s against 15.4 s)."""
    monkeypatch.setattr(kernel, "_times", lambda: {})
    pending = _walk_kernels()
    shipped = kernel._shipped()
    assert all(k.label in shipped for k in pending), "the shipped estimates name the default walk's kernels"
    loads = [sum(shipped[k.label] for k in g) for g in kernel._shares(pending, 2)]
    assert abs(loads[0] - loads[1]) < min(t for k in pending if (t := shipped[k.label]) > 1.0)
