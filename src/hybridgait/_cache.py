"""numba's disk cache, keyed on what each compiled function really depends on.

numba keys a cached function on the content of its own file only: a function whose file did
not change keeps the compiled code of everything it calls, even when a callee's file did (an
upgrade, or a developer's edit). Here the key of every function of the package is its file's
content and the content of every module of the package that its module imports, directly or
through others (``closure``): editing a module recompiles the functions of the modules that
import it, and nothing else. Editing ``control/passive.py`` leaves the walk's cache valid (no
module of the walk imports it); editing ``model/kernels.py`` recompiles everything that uses
the robot's equations.

A function's dependencies are found from the imports of its module: ``from ..a.b import x``
depends on ``a/b.py`` (and on ``a/b/x.py`` if ``x`` is a module), not on ``a/__init__.py``; a
module's imports inside functions count too. Kernels passed as function values (``kernel``)
are no dependency: they are called through a pointer, never compiled into their caller.

The key is installed as a cache locator ahead of numba's own (``install``): it stores in the same
folders as numba would (``__pycache__`` beside the file, or ``NUMBA_CACHE_DIR``) and changes only
the freshness stamp, which numba compares on load.
"""

import ast
import functools
import hashlib
from pathlib import Path

from numba.core import caching

PACKAGE = Path(__file__).resolve().parent
#: numba's cache implementation, whose locators are tried in order (``_CacheImpl`` before numba 0.62)
CACHE_IMPL = getattr(caching, "CacheImpl", None) or caching._CacheImpl


@functools.lru_cache(maxsize=None)
def _imports(path, stat):
    """The package modules (paths) that the module at ``path`` imports (``stat``: its mtime and size)."""
    package = Path(path).relative_to(PACKAGE).parts[:-1]
    out = set()
    for node in ast.walk(ast.parse(Path(path).read_text(), str(path))):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package[:len(package) - node.level + 1] + tuple(node.module.split(".") if node.module else ())
            elif node.module and node.module.split(".")[0] == PACKAGE.name:
                parts = tuple(node.module.split(".")[1:])
            else:
                continue
            for alias in node.names:
                out.add(_module_path(parts + (alias.name,)) or _module_path(parts))
        elif isinstance(node, ast.Import):
            for alias in node.names:
                names = alias.name.split(".")
                if names[0] == PACKAGE.name:
                    out.add(_module_path(tuple(names[1:])))
    out.discard(None)
    return frozenset(out)


def _module_path(parts):
    """The file of the package's module ``parts`` (a module or a package's ``__init__``), or None."""
    for candidate in (PACKAGE.joinpath(*parts).with_suffix(".py") if parts else None,
                      PACKAGE.joinpath(*parts, "__init__.py")):
        if candidate is not None and candidate.is_file():
            return str(candidate)
    return None


def _stat(path):
    st = Path(path).stat()
    return st.st_mtime_ns, st.st_size


@functools.lru_cache(maxsize=None)
def _content(path, stat):
    return Path(path).read_bytes()


def closure(path):
    """The package modules the module at ``path`` depends on, itself included (sorted paths)."""
    seen, todo = set(), [str(Path(path).resolve())]
    while todo:
        p = todo.pop()
        if p in seen:
            continue
        seen.add(p)
        todo.extend(_imports(p, _stat(p)) - seen)
    return sorted(seen)


def stamp(path, sources=None):
    """The hash of the contents of ``closure(path)``; ``sources`` maps a path to content that
    replaces the file's (what an edit would make of it)."""
    digest = hashlib.sha256()
    for p in closure(path):
        digest.update(str(Path(p).relative_to(PACKAGE)).encode())
        digest.update((sources or {}).get(p) or _content(p, _stat(p)))
    return digest.hexdigest()


class DependencyStamp(caching._CacheLocator):
    """numba's locator for a function of the package, with ``stamp`` as its freshness."""

    def __init__(self, inner, py_file):
        self._inner, self._py_file = inner, py_file

    def ensure_cache_path(self):
        self._inner.ensure_cache_path()

    def get_cache_path(self):
        return self._inner.get_cache_path()

    def get_disambiguator(self):
        return self._inner.get_disambiguator()

    def get_source_stamp(self):
        return stamp(self._py_file)

    @classmethod
    def from_function(cls, py_func, py_file):
        try:
            Path(py_file).resolve().relative_to(PACKAGE)
        except (ValueError, OSError):
            return None
        for other in CACHE_IMPL._locator_classes:
            if other is not cls:
                inner = other.from_function(py_func, py_file)
                if inner is not None:
                    return cls(inner, py_file)
        return None


def install():
    """Put ``DependencyStamp`` ahead of numba's locators (once)."""
    locators = CACHE_IMPL._locator_classes
    if DependencyStamp not in locators:
        locators.insert(0, DependencyStamp)
