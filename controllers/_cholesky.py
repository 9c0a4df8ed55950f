"""The Cholesky solve of the LQG filter gain, interpreted here and compiled in
:mod:`mjofc.controllers._lqg_numba` (the same LAPACK routines either way)."""

from __future__ import annotations

import scipy.linalg.lapack

__all__ = ["cho_solve"]


def cho_solve(S, Y):
    """S^{-1} Y for a symmetric positive definite S, or None when S is not positive definite.

    LAPACK's upper Cholesky factorization and solve (``dpotrf``/``dpotrs``, the routines of
    ``scipy.linalg.cho_factor``/``cho_solve``; 20× faster than an SVD); the compiled kernels
    call the same two routines (:mod:`mjofc.controllers._lqg_numba`)."""
    c, info = scipy.linalg.lapack.dpotrf(S, lower=0, clean=0)
    if info != 0:
        return None
    x, info = scipy.linalg.lapack.dpotrs(c, Y, lower=0)
    return x
