"""The compiled :func:`mjofc.controllers._cholesky.cho_solve`: LAPACK's ``dpotrf``/``dpotrs``
from scipy's own LAPACK, called from numba-compiled code.

The routines are bound by symbol name (``llvmlite.binding.add_symbol`` with the addresses that
``scipy.linalg.cython_lapack`` exports, registered again in every process at import), so the
compiled kernels that call them can be cached on disk. Interpreted and compiled kernels thus call
the same two routines with the same arguments and get the same numbers.
"""

from __future__ import annotations

import llvmlite.binding
import numpy as np
from numba import types
from numba.extending import get_cython_function_address, overload

from ._cholesky import cho_solve

__all__: list = []

for _name in ("dpotrf", "dpotrs"):
    llvmlite.binding.add_symbol(f"mjofc_lapack_{_name}",
                                get_cython_function_address("scipy.linalg.cython_lapack", _name))
_ptr = types.voidptr
# dpotrf(uplo, n, a, lda, info); dpotrs(uplo, n, nrhs, a, lda, b, ldb, info): every argument a pointer
_dpotrf = types.ExternalFunction("mjofc_lapack_dpotrf", types.void(_ptr, _ptr, _ptr, _ptr, _ptr))
_dpotrs = types.ExternalFunction("mjofc_lapack_dpotrs",
                                 types.void(_ptr, _ptr, _ptr, _ptr, _ptr, _ptr, _ptr, _ptr))


@overload(cho_solve)
def _cho_solve_compiled(S, Y):
    def impl(S, Y):
        n = S.shape[0]
        a = np.asfortranarray(S)  # copies: LAPACK overwrites its arguments
        b = np.asfortranarray(Y)
        uplo = np.array([ord("U")], dtype=np.uint8)
        dims = np.array([n, Y.shape[1]], dtype=np.int32)
        info = np.zeros(1, dtype=np.int32)
        _dpotrf(uplo.ctypes, dims[:1].ctypes, a.ctypes, dims[:1].ctypes, info.ctypes)
        if info[0] != 0:
            return None
        _dpotrs(uplo.ctypes, dims[:1].ctypes, dims[1:].ctypes, a.ctypes, dims[:1].ctypes, b.ctypes,
                dims[:1].ctypes, info.ctypes)
        return b
    return impl
