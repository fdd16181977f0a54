"""Compiled functions as values: each with one signature, compiled on first use, cached on disk.

A ``Kernel`` is what the compiled pieces of hybridgait are made of: a controller's law, the
swing phase's closed loop and its guards, an integration method, the hybrid walk. In compiled
code a kernel is a first-class function value (its numba type is ``FunctionType(signature)``,
numba's wrapper-address protocol), so a kernel that receives another as an argument (the walk
receives the integrator, the integrator the closed loop, the closed loop the law) calls it
through a pointer: each kernel is compiled once, on its own, and compiling or editing one never
recompiles another (but one: the closed loop generated for a robot, ``sim.fused``, compiles the
package's law in, 44 ns of its 220 an evaluation, so an edit of a controller's law recompiles it). (A kernel that calls a plain ``@njit`` function instead links that
function's code into its own, and numba optimizes and emits that code again in every caller:
in the first version, where the walk called everything directly, the first walk compiled for
241 s, most of it in code compiled over and over.)

A kernel passed to compiled code must be an argument (or a field of a record argument), not
a global of the caller: a global function value would be compiled into the caller as a raw
address, which numba's cache would then reload in another process.

Compiling takes seconds, so whoever listens (``listen``; the command line prints a line) hears
when any function of the package starts compiling (not when it loads from numba's cache), with
the time its last compilation took on this machine (``estimate``), kept in
``compile-seconds.json`` beside numba's cache. ``compile_all`` compiles several kernels at once
on several processes (they are independent).
"""

import functools
import importlib
import json
import os
import subprocess
import sys
import threading
import time
from contextlib import contextmanager
from pathlib import Path

from numba import njit
from numba.core import config
from numba.core import event as numba_event
from numba.core.types import FunctionType, WrapperAddressProtocol
from numba.experimental import function_type
from numba.extending import typeof_impl

_LISTENERS = []
_TIMES_FILE = Path(config.CACHE_DIR or Path(__file__).resolve().parent / "__pycache__") / "compile-seconds.json"
#: compile times measured on the machine that wrote it (a 2-core AMD EPYC: a copy of its
#: ``compile-seconds.json`` after a cold first walk), for sharing out a first compilation where
#: this machine has measured nothing yet; never shown as this machine's
_SHIPPED_FILE = Path(__file__).resolve().parent / "compile-estimates.json"


# -- compile times, and who hears of them -------------------------------------------------------

def _times():
    try:
        return json.loads(_TIMES_FILE.read_text())
    except (OSError, ValueError):
        return {}


@functools.lru_cache(maxsize=1)
def _shipped():
    try:
        return json.loads(_SHIPPED_FILE.read_text())
    except (OSError, ValueError):
        return {}


def _record_time(label, seconds):
    times = {**_times(), label: round(seconds, 1)}
    try:
        _TIMES_FILE.parent.mkdir(parents=True, exist_ok=True)
        tmp = _TIMES_FILE.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(json.dumps(times, indent=1, sort_keys=True))
        tmp.replace(_TIMES_FILE)
    except OSError:        # a read-only installation: no estimates kept
        pass


class Compilation:
    """What is being compiled: ``label`` (module.function), ``description``, ``estimate()``."""

    def __init__(self, py_func, description=""):
        self.label = f"{py_func.__module__}.{py_func.__qualname__}"
        self.description = description or py_func.__name__

    def estimate(self):
        """Seconds its last compilation took on this machine, or None."""
        return _times().get(self.label)

    def share_estimate(self):
        """``estimate()``, else the shipped one (``compile-estimates.json``), else 10 s: what
        ``compile_all`` balances its processes' shares by."""
        here = self.estimate()
        return here if here is not None else _shipped().get(self.label, 10.0)


def listen(callback):
    """Call ``callback(event, compilations)`` with ``event`` ``"start"`` before functions of the
    package compile (a list: several when ``compile_all`` compiles them together) and ``"end"``
    after; returns a function that stops it."""
    _LISTENERS.append(callback)
    return lambda: _LISTENERS.remove(callback)


def _notify(event, compilations):
    for listener in list(_LISTENERS):
        listener(event, compilations)


class _Timer(numba_event.Listener):
    """Hears numba's compilations: reports and times those of the package's functions that do
    not happen inside another compilation or inside ``compile_all``."""

    def __init__(self):
        self.depth, self.quiet, self.started = 0, 0, []

    def on_start(self, event):
        self.depth += 1
        py_func = getattr(event.data.get("dispatcher"), "py_func", None)
        self.started.append(None)
        if self.depth == 1 and py_func is not None and py_func.__module__.split(".")[0] == __name__.split(".")[0]:
            compilation = Compilation(py_func, _DESCRIPTIONS.get(py_func, ""))
            self.started[-1] = (compilation, time.perf_counter())
            if not self.quiet:
                _notify("start", [compilation])

    def on_end(self, event):
        self.depth -= 1
        started = self.started.pop()
        if started is not None:
            compilation, began = started
            _record_time(compilation.label, time.perf_counter() - began)
            if not self.quiet:
                _notify("end", [compilation])


_TIMER = _Timer()
numba_event.register("numba:compile", _TIMER)
_DESCRIPTIONS = {}


@contextmanager
def _quiet():
    _TIMER.quiet += 1
    try:
        yield
    finally:
        _TIMER.quiet -= 1


# -- kernels --------------------------------------------------------------------------------------

class Kernel(WrapperAddressProtocol):
    """``py_func`` compiled for ``signature`` (``nrt=False``: without numba's reference-counting
    runtime, so it may not allocate; ``nogil``: called from Python it releases the GIL, so that
    threads run it at once). Calling it from Python compiles it on first use; passing it to
    compiled code passes the function itself."""

    def __init__(self, py_func, signature, nrt=False, description="", nogil=False):
        functools.update_wrapper(self, py_func)
        self.py_func, self._signature, self.nrt, self.nogil = py_func, signature, nrt, nogil
        self.compilation = Compilation(py_func, description)
        _DESCRIPTIONS[py_func] = self.compilation.description
        self._dispatcher, self._lock, self._compiled, self._addresses = None, threading.Lock(), None, None
        self.numba_type = FunctionType(signature)

    @property
    def label(self):
        return self.compilation.label

    @property
    def description(self):
        return self.compilation.description

    def estimate(self):
        return self.compilation.estimate()

    def signature(self):
        return self._signature

    @property
    def dispatcher(self):
        """numba's dispatcher of ``py_func`` (lazy: compiled by ``compile``)."""
        with self._lock:
            if self._dispatcher is None:
                self._dispatcher = njit(cache=True, _nrt=self.nrt, nogil=self.nogil)(self.py_func)
        return self._dispatcher

    def cached(self):
        """Whether it is compiled in this process or numba's disk cache holds it (so that
        ``compile`` only loads it)."""
        d = self.dispatcher
        if self._signature.args in d.overloads:
            return True
        try:
            cache = d._cache
            key = cache._index_key(self._signature, d.targetctx.codegen())
            return key in cache._cache_file._load_index()
        except (AttributeError, OSError, EOFError, ValueError):    # a numba whose cache works otherwise
            return False

    def compile(self):
        """Compile it, or load it from numba's cache."""
        d = self.dispatcher
        if self._signature.args not in d.overloads:
            with self._lock:
                d.compile(self._signature)
        self._compiled = d
        return self

    def addresses(self):
        """``(C wrapper, numba entry)``: the compiled function's two addresses (looked up once)."""
        if self._addresses is None:
            cres = self.compile().dispatcher.overloads[self._signature.args]
            self._addresses = (cres.library.get_pointer_to_function(cres.fndesc.llvm_cfunc_wrapper_name),
                               cres.library.get_pointer_to_function(cres.fndesc.llvm_func_name))
        return self._addresses

    def __wrapper_address__(self):
        return self.addresses()[0]

    def __call__(self, *args):
        if self._compiled is not None:
            return self._compiled(*args)
        if config.DISABLE_JIT:
            return self.py_func(*args)
        return self.compile().dispatcher(*args)

    def __repr__(self):
        return f"<Kernel {self.label}: {self._signature}>"


def _jit_address(original):
    """numba's ``_get_jit_address``, extended to kernels. numba calls a function value through its
    ``jit_addr`` with its own calling convention (an exception raised inside propagates, as from a
    direct call) and otherwise through ``c_addr``, the C wrapper (an exception is printed and
    lost; one more call): it takes the ``jit_addr`` from dispatchers only, so a kernel gives it here."""

    def get(func, sig):
        if isinstance(func, Kernel):
            return func.addresses()[1]
        return original(func, sig)

    return get


if hasattr(function_type, "_get_jit_address"):
    function_type._get_jit_address = _jit_address(function_type._get_jit_address)


@typeof_impl.register(Kernel)
def _typeof_kernel(value, context):
    """A kernel's numba type, made once (numba would build ``FunctionType(signature)`` at every call)."""
    return value.numba_type


def kernel(signature, nrt=False, description="", nogil=False):
    """Decorate a function to make it a ``Kernel`` of ``signature``."""
    return lambda py_func: Kernel(py_func, signature, nrt, description, nogil)


def as_kernel(function, signature):
    """``function`` as a kernel of ``signature``: itself if it is one (of that signature), else
    a numba dispatcher (a user's ``@njit(signature)`` function) wrapped."""
    if isinstance(function, Kernel):
        if function.signature() != signature:
            raise TypeError(f"{function.label} has the signature {function.signature()}, not {signature}")
        return function
    wrapped = Kernel(getattr(function, "py_func", function), signature, nrt=True)
    if hasattr(function, "overloads"):
        wrapped._dispatcher = function
    return wrapped


def prepare(kernels):
    """The kernels among ``kernels`` not yet compiled (not in numba's cache either), each once."""
    seen, out = set(), []
    for k in kernels:
        if id(k) not in seen and not k.cached():
            seen.add(id(k))
            out.append(k)
    return out


def package_kernels():
    """Every kernel the package defines (its modules imported)."""
    import pkgutil

    package = importlib.import_module(__name__.split(".")[0])
    found = {}
    for info in pkgutil.walk_packages(package.__path__, package.__name__ + "."):
        if info.name.endswith("__main__"):
            continue
        for value in vars(importlib.import_module(info.name)).values():
            if isinstance(value, Kernel):
                found[id(value)] = value
    return list(found.values())


def _shares(kernels, workers, cost=lambda k: k.compilation.share_estimate()):
    """``kernels`` in ``workers`` groups of about equal ``cost`` (estimated compile time: by
    default this machine's or the shipped one), longest first, each to the lightest group."""
    groups = [[] for _ in range(max(1, workers))]
    loads = [0.0] * len(groups)
    for k in sorted(kernels, key=lambda k: -cost(k)):
        i = loads.index(min(loads))
        groups[i].append(k)
        loads[i] += cost(k)
    return [g for g in groups if g]


def group_estimate(kernels, workers=None):
    """Seconds ``compile_all`` would take for these (pending) kernels, from their last
    compilations here, or None where one was never compiled here."""
    if any(k.estimate() is None for k in kernels):
        return None
    return max(sum(k.estimate() for k in g)
               for g in _shares(kernels, workers or os.cpu_count() or 1, cost=lambda k: k.estimate()))


def _importable(k):
    module = sys.modules.get(k.py_func.__module__)
    return module is not None and getattr(module, "__spec__", None) is not None and \
        any(v is k for v in vars(module).values())


def compile_all(kernels, workers=None):
    """Compile the kernels that are not compiled yet, on up to ``workers`` processes (default:
    one per core): the kernels are independent, so each process compiles a share into numba's
    disk cache and this one loads the others' shares from it. Listeners hear one ``"start"``
    and one ``"end"`` for all of them. Returns the kernels it compiled."""
    pending = prepare(kernels)
    if not pending:
        return []
    _notify("start", [k.compilation for k in pending])
    with _quiet():
        shares = _shares(pending, workers or os.cpu_count() or 1)
        others = [g for g in shares[1:] if all(_importable(k) for k in g)]
        mine = [k for g in shares if g not in others for k in g]
        procs = [subprocess.Popen([sys.executable, "-c", f"from {__name__} import compile_labels; import sys; "
                                   "compile_labels(sys.argv[1:])", *(f"{k.py_func.__module__}:{k.label}" for k in g)],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL) for g in others]
        try:
            for k in mine:
                k.compile()
            for p in procs:
                p.wait()
        finally:
            for p in procs:
                if p.poll() is None:
                    p.kill()
        for k in pending:        # the others' shares, from the cache (or compiled here if one failed)
            k.compile()
    _notify("end", [k.compilation for k in pending])
    return pending


def compile_labels(labels):
    """Compile the kernels named ``module:label`` (a process of ``compile_all``)."""
    for item in labels:
        module_name, _, label = item.partition(":")
        module = importlib.import_module(module_name)
        for value in vars(module).values():
            if isinstance(value, Kernel) and value.label == label:
                value.compile()

