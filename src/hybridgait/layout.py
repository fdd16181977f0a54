"""Flat float rows with named fields, declared once: the compiled code's only data format.

The compiled walk takes no Python objects. A robot, a controller's parameters, the
simulation options, a walker's scratch or a step record is one flat ``float64`` array (a
batch of walkers is a 2-D array, one row each), and each owner declares the fields of its row
once, as a ``Layout``, next to the kernels that read it, one field a line with its meaning::

    ROBOT = Layout("Robot", '''
        n:int     coordinates
        g         m/s^2, gravity
        W:n,n     A^T diag(m) A
    ''')

A field is ``name`` (a float), ``name:int`` (a whole number, stored as a float) or
``name:d1,d2`` (an array of one or two dimensions, each an integer field declared before it,
an ``extern`` size, or a number). ``pack`` writes a row from named values, ``read`` returns its
fields as NumPy views and ``columns`` a table's fields as column blocks.

**In compiled code** a layout is a module whose functions are its fields: ``ROBOT.W(row)`` is
the view of ``W`` in ``row`` (numba resolves ``ROBOT.W`` when it compiles; each accessor is an
intrinsic, a few loads in place, ``views.field_accessor``; without the JIT, the Python functions
of ``Layout.source``, which ``Layout.python`` holds in any case: ``traced`` calls them). A
row begins with the offsets of its array fields, written by ``pack``, so that an accessor is two
loads and no arithmetic over the sizes of the fields before it (that arithmetic, repeated in
every evaluation of the closed loop, measured 500 ns of its 1300). The views are borrowed
(``views``): no copy, no reference. A layout whose sizes are not all its own (``extern``, a
step record of which a walk writes one row a step) keeps no offsets, and its accessors take
the extern sizes after the row: ``RECORD.pre(row, nx, p, m)``.

Physically a row is ``[offsets of the array fields | ints and floats | arrays]``, each part in
declared order. Layout names are unique.
"""

import types as pytypes
from collections import namedtuple

import numpy as np
from numba.core import config

from .views import matrix_slice, vector_slice, field_accessor


class LayoutError(ValueError):
    """Values that do not fit a layout."""


_NAMES = set()
#: attributes of a Layout that no field may be named
_RESERVED = {"name", "extern", "fields", "names", "docs", "Fields", "offsets_stored", "source", "pack", "read",
             "size", "empty", "columns", "dims", "header", "pack_rows", "python"}


def _parse(name, spec, extern):
    lines = [line.strip() for line in spec.strip().splitlines()] if "\n" in spec.strip() else spec.split()
    fields, known = [], set(extern)
    for line in filter(None, lines):
        token, _, doc = line.partition(" ")
        field, _, shape = token.partition(":")
        if field in _RESERVED or field.startswith("_"):
            raise LayoutError(f"{name}.{field}: the name is taken by the layout itself")
        if shape == "int":
            fields.append((field, "int", doc.strip()))
            known.add(field)
        elif shape:
            dims = tuple(int(d) if d.isdigit() else d for d in shape.split(","))
            missing = [d for d in dims if isinstance(d, str) and d not in known]
            if missing:
                raise LayoutError(f"{name}.{field}: dimension {missing[0]!r} is not declared before it")
            if len(dims) > 2:
                raise LayoutError(f"{name}.{field}: at most two dimensions")
            fields.append((field, dims, doc.strip()))
        else:
            fields.append((field, (), doc.strip()))
    return fields


class Layout(pytypes.ModuleType):
    def __init__(self, name, spec, extern=()):
        super().__init__(f"hybridgait.layout.{name}")
        if name in _NAMES:
            raise LayoutError(f"a layout named {name!r} exists already (the names must be unique)")
        _NAMES.add(name)
        self.name, self.extern = name, tuple(extern)
        parsed = _parse(name, spec, self.extern)
        self.fields = [(f, shape) for f, shape, _ in parsed]
        self.docs = {f: doc for f, _, doc in parsed}
        self.names = tuple(f for f, _ in self.fields)
        self.Fields = namedtuple(name, self.names)
        self.offsets_stored = not self.extern
        self._scalars = [f for f, shape in self.fields if shape in ("int", ())]
        self._arrays = [f for f, shape in self.fields if shape not in ("int", ())]
        self.header = len(self._arrays) if self.offsets_stored else 0
        self._position = {f: self.header + k for k, f in enumerate(self._scalars)}
        self._offsets_of = {}          # dims -> offsets, for rows packed again and again
        self.source = self._accessors_source()
        accessors = {}
        exec(compile(self.source, f"<layout {name}>", "exec"), accessors)
        accessors.update(vector_view=vector_slice, matrix_view=matrix_slice)
        self.python = pytypes.SimpleNamespace(**{f: accessors[f] for f in self.names})
        for field in self.names:
            setattr(self, field, accessors[field])
        if not config.DISABLE_JIT:
            for field, recipe in self._recipes().items():
                setattr(self, field, field_accessor(recipe, len(self.extern)))

    # -- the generated accessors ------------------------------------------------------------
    def _dim_source(self, d):
        if isinstance(d, int):
            return str(d)
        if d in self.extern:
            return d
        return f"int(row[{self._position[d]}])"

    def _term(self, d):
        if isinstance(d, int):
            return ("const", d)
        if d in self.extern:
            return ("extern", self.extern.index(d))
        return ("field", self._position[d])

    def _recipes(self):
        """What each accessor reads (``views.field_accessor``), the same as ``source`` says."""
        out, before = {}, []
        for k, field in enumerate(self._arrays):
            shape = dict(self.fields)[field]
            dims = tuple(self._term(d) for d in shape)
            start = ("field", k) if self.offsets_stored else ("sum", self.header + len(self._scalars), tuple(before))
            out[field] = ("array", start, dims)
            before.append(dims)
        for field in self._scalars:
            out[field] = ("int" if dict(self.fields)[field] == "int" else "float", self._position[field])
        return out

    def _accessors_source(self):
        args = ", ".join(("row",) + self.extern)
        lines = ["from hybridgait.views import matrix_view, vector_view", ""]
        offset = str(self.header + len(self._scalars))   # extern layouts: offsets by arithmetic
        for k, (field, shape) in enumerate(f for f in self.fields if f[1] not in ("int", ())):
            dims = [self._dim_source(d) for d in shape]
            start = f"int(row[{k}])" if self.offsets_stored else offset
            view = (f"vector_view(row, {start}, {dims[0]})" if len(dims) == 1 else
                    f"matrix_view(row, {start}, {dims[0]}, {dims[1]})")
            lines += [f"def {field}({args}):", f"    return {view}", ""]
            offset += " + " + " * ".join(dims)
        for field in self._scalars:
            shape = dict(self.fields)[field]
            value = f"row[{self._position[field]}]"
            lines += [f"def {field}({args}):", f"    return {'int(' + value + ')' if shape == 'int' else value}", ""]
        return "\n".join(lines)

    # -- Python --------------------------------------------------------------------------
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

    def _shape(self, shape, dims):
        try:
            return tuple(dims[d] if isinstance(d, str) else d for d in shape)
        except KeyError as missing:
            raise LayoutError(f"{self.name}: missing dimension {missing.args[0]}") from None

    def _offsets(self, dims):
        """``{array field: (offset, shape)}`` and the row's length."""
        key = tuple(sorted(dims.items()))
        if key not in self._offsets_of:
            self._offsets_of[key] = self._compute_offsets(dims)
        return self._offsets_of[key]

    def _compute_offsets(self, dims):
        out, o = {}, self.header + len(self._scalars)
        for field, shape in self.fields:
            if shape not in ("int", ()):
                sh = self._shape(shape, dims)
                out[field] = (o, sh)
                o += int(np.prod(sh))
        return out, o

    def size(self, **dims):
        """The length of a row with these dimensions."""
        return self._offsets(dims)[1]

    def empty(self, **dims):
        """A row of zeros with its offsets and integer fields written (scratch to fill)."""
        arrays, size = self._offsets(dims)
        row = np.zeros(size)
        for k, field in enumerate(self._arrays):
            if self.offsets_stored:
                row[k] = arrays[field][0]
        for field in self._scalars:
            if dict(self.fields)[field] == "int" and field in dims:
                row[self._position[field]] = dims[field]
        return row

    def pack(self, **values):
        """One row from every field's value (integer fields may be left out when an array gives them)."""
        unknown = set(values) - set(self.names) - set(self.extern)
        if unknown:
            raise LayoutError(f"{self.name}: unknown field(s) {sorted(unknown)}")
        dims = self.dims(values)
        row = self.empty(**dims)
        arrays, _ = self._offsets(dims)
        for field, shape in self.fields:
            if shape == "int":
                if field not in dims:
                    raise LayoutError(f"{self.name}: missing {field}")
                continue
            if field not in values:
                raise LayoutError(f"{self.name}: missing {field}")
            if shape == ():
                row[self._position[field]] = float(values[field])
                continue
            o, expected = arrays[field]
            arr = np.asarray(values[field], dtype=float)
            if arr.shape != expected:
                raise LayoutError(f"{self.name}.{field}: expected shape {expected}, got {arr.shape}")
            row[o:o + arr.size] = arr.ravel()
        return row

    def pack_rows(self, count, **values):
        """``count`` rows (a ``(count, size)`` table) from values each of which is one field's value
        or ``count`` of them along a first axis; every row has the dimensions of the first."""
        def one(field, value):
            shape = dict(self.fields)[field]
            value = np.asarray(value, dtype=float)
            many = shape not in ("int", ()) and value.ndim == len(shape) + 1 or shape == () and value.ndim == 1
            return value[0] if many else value

        first = self.pack(**{f: one(f, v) for f, v in values.items()})
        table = np.repeat(first[None, :], count, axis=0)
        arrays, _ = self._offsets(self.dims({f: one(f, v) for f, v in values.items()}))
        for field, value in values.items():
            shape = dict(self.fields)[field]
            value = np.asarray(value, dtype=float)
            if shape == () and value.ndim == 1:
                table[:, self._position[field]] = value
            elif shape not in ("int", ()) and value.ndim == len(shape) + 1:
                o, sh = arrays[field]
                if value.shape != (count, *sh):
                    raise LayoutError(f"{self.name}.{field}: expected {count} values of shape {sh}, got {value.shape}")
                table[:, o:o + int(np.prod(sh))] = value.reshape(count, -1)
        return table

    def _dims_of(self, row, dims):
        """``dims`` with the row's integer fields added."""
        dims = dict(dims)
        for field, shape in self.fields:
            if shape == "int" and field not in dims:
                dims[field] = int(row[self._position[field]])
        return dims

    def read(self, row, *extern):
        """The fields of ``row`` (NumPy views of its arrays; ints and floats as numbers)."""
        dims = self._dims_of(row, zip(self.extern, (int(e) for e in extern)))
        arrays, _ = self._offsets(dims)
        out = {}
        for field, shape in self.fields:
            if shape == "int":
                out[field] = dims[field]
            elif shape == ():
                out[field] = float(row[self._position[field]])
            else:
                o, sh = arrays[field]
                out[field] = row[o:o + int(np.prod(sh))].reshape(sh)
        return self.Fields(**out)

    def replaced(self, row, **values):
        """A copy of ``row`` as an object array with the named fields' entries replaced by
        ``values`` (a number or symbol for a float or int field, an array of them for an array
        field): a row of symbols for the kernels' traced source (``hybridgait.traced``)."""
        out = np.array(row, dtype=object)
        views = self.read(out)
        for field, value in values.items():
            if field in self._position:
                out[self._position[field]] = value
            else:
                getattr(views, field)[...] = value
        return out

    def columns(self, table, **dims):
        """The fields of a table of rows ``(N, size)`` as column blocks: ``(N,)`` for an int or a
        float, ``(N, size)`` for an array field flattened (no per-row Python objects)."""
        arrays, _ = self._offsets(self._dims_of(table[0], dims) if len(table) else dims)
        out = {}
        for field, shape in self.fields:
            if shape in ("int", ()):
                out[field] = table[:, self._position[field]]
            else:
                o, sh = arrays[field]
                out[field] = table[:, o:o + int(np.prod(sh))]
        return self.Fields(**out)

    def __repr__(self):
        return f"<Layout {self.name}: {' '.join(self.names)}>"
