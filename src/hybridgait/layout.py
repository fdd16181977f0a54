"""Flat float rows with named fields, declared once: the compiled code's only data format.

The compiled walk takes no Python objects. A robot, a controller's parameters, the
simulation options or a step record is one flat ``float64`` array (a batch of walkers is a
2-D array, one row each), and each owner declares the fields of its row once, as a
``Layout``, next to the kernels that read it::

    ROBOT = Layout("Robot", "n:int K:int g slope W:n,n w:n A:K,n")

A field is ``name`` (a float), ``name:int`` (a whole number, stored as a float) or
``name:d1,d2`` (an array whose dimensions are integer fields declared before it, or
integers). ``pack`` writes a row from named values; ``views`` (compiled with numba) returns
a named tuple of views into a row, with the arrays reshaped; ``read`` is the same in plain
Python. Functions compiled without numba's reference-counting runtime (``_nrt=False``, the
allocation-free kernels) call ``borrowed_views`` instead, the same views taking no
reference: a dispatcher compiled once in each mode would hand counted references to code
that never releases them, or release references it never took. Dimensions that are not fields of the row (a step record's sizes, say) are
``extern`` names that ``views`` and ``read`` take as arguments after the row.

``views`` is generated from the declaration (so the two can never disagree) and compiled by
the numba functions that call it; those callers live in files that numba caches, and a
change to a layout is a change to a source file, which renews the package's caches
(``_cache``). The generated function, ``<name>_views``, lives in the module that declares the
layout (numba rebuilds a cached function's environment from its module); layout names must be
unique.
"""

import sys
from collections import namedtuple

import numpy as np
from numba import njit


class LayoutError(ValueError):
    """Values that do not fit a layout."""


_NAMES = set()


class Layout:
    def __init__(self, name, spec, extern=()):
        if name in _NAMES:
            raise LayoutError(f"a layout named {name!r} exists already (the names must be unique)")
        _NAMES.add(name)
        self.name = name
        self.extern = tuple(extern)
        self.fields = []
        known = set(self.extern)
        for token in spec.split():
            field, _, shape = token.partition(":")
            if shape == "int":
                self.fields.append((field, "int"))
                known.add(field)
            elif shape:
                dims = tuple(int(d) if d.isdigit() else d for d in shape.split(","))
                missing = [d for d in dims if isinstance(d, str) and d not in known]
                if missing:
                    raise LayoutError(f"{name}.{field}: dimension {missing[0]!r} is not declared before it")
                self.fields.append((field, dims))
            else:
                self.fields.append((field, ()))
        self.names = tuple(f for f, _ in self.fields)
        self.Views = namedtuple(name, self.names)
        # generated into the declaring module's namespace: numba keys compiled code on a
        # function's module and name, and rebuilds a cached function's environment from its module
        namespace = sys._getframe(1).f_globals
        namespace[f"_{name}_Views"] = self.Views
        self.source = self._views_source(f"{name}_views") + "\n\n" + self._views_source(f"{name}_borrowed_views")
        exec(compile(self.source, f"<layout {name}>", "exec"), namespace)
        self.read = namespace[f"{name}_views"]
        self.views = njit(self.read)
        self.borrowed_views = njit(_nrt=False)(namespace[f"{name}_borrowed_views"])

    def _views_source(self, function):
        args = ", ".join(("row",) + self.extern)
        lines = [f"def {function}({args}):", "    o = 0"]
        for field, shape in self.fields:
            if shape == "int":
                lines += [f"    {field} = int(row[o])", "    o += 1"]
            elif shape == ():
                lines += [f"    {field} = row[o]", "    o += 1"]
            else:
                dims = ", ".join(str(d) for d in shape)
                size = " * ".join(str(d) for d in shape)
                view = f"row[o:o + {size}]" if len(shape) == 1 else f"row[o:o + {size}].reshape(({dims},))"
                lines += [f"    {field} = {view}", f"    o += {size}"]
        lines.append(f"    return _{self.name}_Views({', '.join(self.names)})")
        return "\n".join(lines) + "\n"

    def dims(self, values):
        """The integer dimensions of a row with these ``values`` (given, or read off the arrays)."""
        dims = {k: int(values[k]) for k in self.extern if k in values}
        for field, shape in self.fields:
            if shape == "int" and field in values:
                dims[field] = int(values[field])
        for field, shape in self.fields:
            if isinstance(shape, tuple) and shape and field in values:
                arr = np.asarray(values[field], dtype=float)
                if arr.ndim != len(shape):
                    raise LayoutError(f"{self.name}.{field}: expected {len(shape)} dimensions, got shape {arr.shape}")
                for d, size in zip(shape, arr.shape):
                    if isinstance(d, str):
                        if dims.setdefault(d, size) != size:
                            raise LayoutError(f"{self.name}.{field}: dimension {d} is {dims[d]} elsewhere, {size} here")
                    elif d != size:
                        raise LayoutError(f"{self.name}.{field}: expected size {d}, got {size}")
        return dims

    def size(self, **dims):
        """The length of a row with these dimensions."""
        total = 0
        for _, shape in self.fields:
            total += 1 if shape in ("int", ()) else int(np.prod([dims[d] if isinstance(d, str) else d for d in shape]))
        return total

    def columns(self, table, **dims):
        """The fields of a table of rows ``(N, size)`` as column blocks: ``(N,)`` for a scalar
        field, ``(N, size)`` for an array field flattened (no per-row Python objects)."""
        out, o = {}, 0
        for field, shape in self.fields:
            size = 1 if shape in ("int", ()) else int(np.prod([dims[d] if isinstance(d, str) else d for d in shape]))
            out[field] = table[:, o] if shape in ("int", ()) else table[:, o:o + size]
            o += size
        return self.Views(**out)

    def pack(self, **values):
        """One row from every field's value (integer fields may be left out when an array gives them)."""
        unknown = set(values) - set(self.names) - set(self.extern)
        if unknown:
            raise LayoutError(f"{self.name}: unknown field(s) {sorted(unknown)}")
        dims = self.dims(values)
        parts = []
        for field, shape in self.fields:
            if shape == "int":
                if field not in dims:
                    raise LayoutError(f"{self.name}: missing {field}")
                parts.append([float(dims[field])])
            elif field not in values:
                raise LayoutError(f"{self.name}: missing {field}")
            elif shape == ():
                parts.append([float(values[field])])
            else:
                expected = tuple(dims[d] if isinstance(d, str) else d for d in shape)
                arr = np.asarray(values[field], dtype=float)
                if arr.shape != expected:
                    raise LayoutError(f"{self.name}.{field}: expected shape {expected}, got {arr.shape}")
                parts.append(arr.ravel())
        return np.concatenate([np.asarray(p, dtype=float) for p in parts])
