"""Borrowed views into a flat ``float64`` buffer: what a compiled layout's field accessor returns.

``vector_view(buffer, offset, size)`` is ``buffer[offset:offset + size]`` and
``matrix_view(buffer, offset, rows, cols)`` is that slice reshaped to ``(rows, cols)``, C order.
In compiled code both build the array's header directly (a pointer, its shape and strides), with
no bounds normalization, no call into numba's reshape helper (a C function that costs about 100
ns: measured 2.5x the closed loop's cost when every field was reshaped on each evaluation) and
no reference: the view holds no reference to the buffer, so it must not outlive it or be
returned to Python. A view that would reach outside its buffer raises ``IndexError`` (one
comparison). Without the JIT (``NUMBA_DISABLE_JIT=1``) they are the NumPy slices.
"""

from numba import types
from numba.core import cgutils, config
from numba.extending import intrinsic
from numba.np.arrayobj import make_array


def vector_slice(buffer, offset, size):
    """``buffer[offset:offset + size]``."""
    return buffer[offset:offset + size]


def matrix_slice(buffer, offset, rows, cols):
    """``buffer[offset:offset + rows cols]`` as a ``(rows, cols)`` array in C order."""
    return buffer[offset:offset + rows * cols].reshape((rows, cols))


def _lower_view(context, builder, sig, args):
    dtype = sig.args[0].dtype
    buffer = make_array(sig.args[0])(context, builder, args[0])
    out = make_array(sig.return_type)(context, builder)
    itemsize = context.get_constant(types.intp, context.get_abi_sizeof(context.get_data_type(dtype)))
    shape = list(args[2:])
    end = builder.add(args[1], shape[0] if len(shape) == 1 else builder.mul(shape[0], shape[1]))
    outside = builder.or_(builder.icmp_signed("<", args[1], context.get_constant(types.intp, 0)),
                          builder.icmp_signed(">", end, buffer.nitems))
    with builder.if_then(outside, likely=False):
        context.call_conv.return_user_exc(builder, IndexError, ("a view reaches outside its buffer",))
    strides = [itemsize] if len(shape) == 1 else [builder.mul(shape[1], itemsize), itemsize]
    context.populate_array(out, data=builder.gep(buffer.data, [args[1]]), shape=cgutils.pack_array(builder, shape),
                           strides=cgutils.pack_array(builder, strides), itemsize=itemsize, meminfo=None)
    return out._getvalue()


def _signature(buffer, ndim):
    if not (isinstance(buffer, types.Array) and buffer.ndim == 1 and buffer.layout == "C"):
        raise TypeError(f"a view needs a 1-D C-contiguous array, got {buffer}")
    return types.Array(buffer.dtype, ndim, "C")(buffer, types.intp, *(types.intp for _ in range(ndim)))


@intrinsic
def _vector_intrinsic(typingctx, buffer, offset, size):
    return _signature(buffer, 1), _lower_view


@intrinsic
def _matrix_intrinsic(typingctx, buffer, offset, rows, cols):
    return _signature(buffer, 2), _lower_view


vector_view = vector_slice if config.DISABLE_JIT else _vector_intrinsic
matrix_view = matrix_slice if config.DISABLE_JIT else _matrix_intrinsic


# -- a layout's field accessors, as intrinsics: LLVM instructions straight from the layout ----------

def _value(context, builder, row_data, args, term):
    """An integer term of an accessor: ``("const", c)``, ``("field", j)`` (``int(row[j])``) or
    ``("extern", i)`` (the accessor's ``i``-th size argument)."""
    intp = context.get_value_type(types.intp)
    kind, v = term
    if kind == "const":
        return context.get_constant(types.intp, v)
    if kind == "field":
        return builder.fptosi(builder.load(builder.gep(row_data, [context.get_constant(types.intp, v)])), intp)
    return args[1 + v]


def _product(context, builder, row_data, args, terms):
    out = context.get_constant(types.intp, 1)
    for term in terms:
        out = builder.mul(out, _value(context, builder, row_data, args, term))
    return out


def field_accessor(recipe, n_extern):
    """An intrinsic ``accessor(row, *sizes)`` reading one field of a layout's row (``layout``):

    * ``("float", j)``: ``row[j]``;  ``("int", j)``: ``int(row[j])``;
    * ``("array", start, dims)``: the view of ``prod(dims)`` entries from ``start``, an integer
      term (``("field", k)`` where the row stores the field's offset) or ``("sum", c, products)``
      (``c`` plus the products of terms: the sizes of the fields before it), shaped ``dims``.

    Compiled as a handful of loads and integer operations in place (no call, no numba IR to
    inline: numba's IR inlining of the equivalent Python accessor cost 50-70 ms of compiling per
    use)."""
    kind = recipe[0]

    def lower(context, builder, sig, args):
        row = make_array(sig.args[0])(context, builder, args[0])
        if kind == "float":
            return builder.load(builder.gep(row.data, [context.get_constant(types.intp, recipe[1])]))
        if kind == "int":
            return _value(context, builder, row.data, args, ("field", recipe[1]))
        _, start, dims = recipe
        if start[0] == "sum":
            offset = context.get_constant(types.intp, start[1])
            for terms in start[2]:
                offset = builder.add(offset, _product(context, builder, row.data, args, terms))
        else:
            offset = _value(context, builder, row.data, args, start)
        shape = [_value(context, builder, row.data, args, d) for d in dims]
        return _lower_view(context, builder, sig.return_type(sig.args[0], types.intp, *shape), [args[0], offset, *shape])

    def typer(typingctx, row, *sizes):
        if not (isinstance(row, types.Array) and row.ndim == 1 and row.layout == "C") or len(sizes) != n_extern:
            return None
        result = (types.float64 if kind == "float" else types.intp if kind == "int" else
                  types.Array(row.dtype, len(recipe[2]), "C"))
        return result(row, *(types.intp for _ in sizes)), lower

    # numba reads an intrinsic's arguments off its typer's signature: spell them out
    names = ", ".join(["row"] + [f"size{i}" for i in range(n_extern)])
    namespace = {"typer": typer}
    exec(f"def accessor(typingctx, {names}):\n    return typer(typingctx, {names})\n", namespace)
    return intrinsic(namespace["accessor"])
