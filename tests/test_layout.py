"""Flat rows declared once: ``pack``, ``read`` and the compiled accessors agree, field by field."""

import numpy as np
import pytest
from numba import njit

from hybridgait.layout import Layout, LayoutError

ROBOT = Layout("TestRobot", """
    n:int    a size
    K:int    another
    g        a float
    W:n,n    a matrix
    w:n      a vector
    A:K,n    a matrix of the other size
    pair:2   a vector of a fixed size
""")
RECORD = Layout("TestRecord", "t:1 pre:nx impulse:2", extern=("nx",))


@njit(_nrt=False)
def _sum_in_compiled_code(row):
    n, K = ROBOT.n(row), ROBOT.K(row)
    return n, K, ROBOT.g(row), ROBOT.W(row).sum(), ROBOT.w(row).sum(), ROBOT.A(row)[K - 1, n - 1], ROBOT.pair(row)[1]


@njit(_nrt=False)
def _write_in_compiled_code(row, nx):
    RECORD.impulse(row, nx)[1] = 7.0
    return RECORD.pre(row, nx).sum()


def test_pack_then_views_in_python_and_in_compiled_code():
    W, w, A = np.arange(9.0).reshape(3, 3), np.array([1.0, 2.0, 3.0]), np.arange(12.0).reshape(4, 3)
    row = ROBOT.pack(g=9.81, W=W, w=w, A=A, pair=[5.0, 6.0])
    assert row.size == ROBOT.size(n=3, K=4) == 4 + 2 + 1 + 9 + 3 + 12 + 2     # four offsets, then the fields
    v = ROBOT.read(row)
    assert (v.n, v.K, v.g) == (3, 4, 9.81)
    np.testing.assert_array_equal(v.W, W)
    np.testing.assert_array_equal(v.A, A)
    assert _sum_in_compiled_code(row) == (3, 4, 9.81, W.sum(), w.sum(), A[3, 2], 6.0)


def test_views_are_views_and_extern_dimensions_are_arguments():
    row = np.zeros(RECORD.size(nx=3))
    v = RECORD.read(row, 3)
    v.pre[:] = [1.0, 2.0, 3.0]
    v.t[0] = 0.5
    assert row.tolist() == [0.5, 1.0, 2.0, 3.0, 0.0, 0.0]
    assert _write_in_compiled_code(row, 3) == 6.0 and row[-1] == 7.0


def test_the_docs_of_the_fields_are_kept():
    assert ROBOT.docs["W"] == "a matrix" and ROBOT.docs["n"] == "a size"


def test_a_table_of_rows_packs_each_rows_values():
    plants = np.arange(2 * 3.0).reshape(2, 3)
    table = ROBOT.pack_rows(2, g=[1.0, 2.0], W=np.eye(3), w=plants, A=np.ones((1, 3)), pair=[0.0, 0.0])
    for k in range(2):
        np.testing.assert_array_equal(table[k], ROBOT.pack(g=k + 1.0, W=np.eye(3), w=plants[k], A=np.ones((1, 3)),
                                                           pair=[0.0, 0.0]))


@pytest.mark.parametrize("values, words", [
    (dict(g=1.0, W=np.eye(3), w=np.ones(2), A=np.ones((1, 3)), pair=[0, 0]), ["dimension n", "3", "2"]),
    (dict(g=1.0, W=np.eye(3), w=np.ones(3), A=np.ones((1, 3))), ["missing pair"]),
    (dict(g=1.0, W=np.eye(3), w=np.ones(3), A=np.ones((1, 3)), pair=[0, 0, 0]), ["pair", "size 2"]),
    (dict(g=1.0, W=np.eye(3), w=np.ones(3), A=np.ones(3), pair=[0, 0]), ["A", "2 dimensions"]),
    (dict(g=1.0, h=2.0), ["unknown field", "h"]),
])
def test_values_that_do_not_fit_are_refused(values, words):
    with pytest.raises(LayoutError) as err:
        ROBOT.pack(**values)
    for word in words:
        assert word in str(err.value)


def test_a_dimension_must_be_declared_before_use_and_names_are_unique():
    with pytest.raises(LayoutError, match="dimension 'n'"):
        Layout("TestBad", "W:n,n n:int")
    with pytest.raises(LayoutError, match="exists already"):
        Layout("Robot", "g")


def test_columns_of_a_table_are_the_rows_fields_stacked():
    rows = [RECORD.pack(nx=2, t=[float(k)], pre=[k, -k], impulse=[0.5 * k, 1.0]) for k in range(4)]
    table = np.array(rows)
    cols = RECORD.columns(table, nx=2)
    for k, row in enumerate(rows):
        v = RECORD.read(row, 2)
        np.testing.assert_array_equal(cols.t[k], v.t)
        np.testing.assert_array_equal(cols.pre[k], v.pre)
        np.testing.assert_array_equal(cols.impulse[k], v.impulse)
