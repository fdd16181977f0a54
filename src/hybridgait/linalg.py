"""Small dense linear algebra for the compiled path: LU with partial pivoting, in place.

The systems here are tiny (the ``n x n`` mass matrix, the ``p x p`` decoupling matrix, the
``(n + 4)`` impact system), so a plain Doolittle elimination with row pivoting (Golub & Van
Loan, *Matrix Computations*, Alg. 3.4.1, the algorithm LAPACK's ``getrf`` blocks) beats a call
into LAPACK and allocates nothing.
"""

from numba import njit


@njit(cache=True, _nrt=False)
def lu_factor(A, piv):
    """Overwrite ``A`` with its LU factors (unit lower ``L`` below the diagonal); row swaps in ``piv``."""
    n = A.shape[0]
    for k in range(n):
        p, amax = k, abs(A[k, k])
        for i in range(k + 1, n):
            if abs(A[i, k]) > amax:
                p, amax = i, abs(A[i, k])
        piv[k] = p
        if p != k:
            for j in range(n):
                A[k, j], A[p, j] = A[p, j], A[k, j]
        inv = 1.0 / A[k, k]
        for i in range(k + 1, n):
            A[i, k] *= inv
            lik = A[i, k]
            for j in range(k + 1, n):
                A[i, j] -= lik * A[k, j]


@njit(cache=True, _nrt=False)
def lu_solve(LU, piv, b):
    """Overwrite ``b`` with the solution of ``A x = b`` from ``lu_factor``'s output."""
    n = LU.shape[0]
    for k in range(n):
        p = piv[k]
        if p != k:
            b[k], b[p] = b[p], b[k]
    for i in range(n):
        s = b[i]
        for j in range(i):
            s -= LU[i, j] * b[j]
        b[i] = s
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, n):
            s -= LU[i, j] * b[j]
        b[i] = s / LU[i, i]


@njit(cache=True, _nrt=False)
def copy_into(dst, src, offset=0):
    """``dst[offset:offset + src.size] = src`` as a loop (numpy's slice assignment compiles its
    broadcasting checks and their error messages into every caller)."""
    for j in range(src.size):
        dst[offset + j] = src[j]


@njit(cache=True, _nrt=False)
def fill(dst, value):
    for j in range(dst.size):
        dst[j] = value
