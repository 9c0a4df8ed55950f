"""The two passes of the generalized LQG iteration (Todorov & Jordan 2002 Suppl. eqs 2–3;
Todorov 2005 eqs 4.2–4.4 and 5.2–5.4) as two kernels, interpreted or compiled by numba.

Each kernel is plain Python over 2-D products (``@``), ``np.linalg.solve / pinv``, a Cholesky
solve (:func:`cho_solve`) and loops — a subset of numpy that numba compiles — so the compiled
and the interpreted pair are one source: :func:`passes` returns ``numba.njit`` of these
functions (``backend="numba"``, the default when numba imports) or the functions themselves
(``backend="numpy"``, the pure-numpy path). Both perform the same operations in the same order
on the same BLAS/LAPACK routines; on the benchmark problems and the arm their L, K and costs
are bitwise equal (``tests/test_lqg_backends.py``).

The arithmetic is that of :mod:`mjofc.controllers.lqg`'s equations with each product
re-associated so that the shared factors are computed once (A = A[t], K = K[t], L = L[t])::

    forward:   Σe H' → X = A (Σe H'), S = H (Σe H') + Ω_ω + Σ_j D_j (Σe + Σx̂ + Σx̂e + Σx̂e') D_j'
               Σe A' → (A - KH)(Σe A') and (KH)(Σe A')
               (A - BL) Σx̂e → ((A - BL) Σx̂e)(A - KH)' and ((A - BL) Σx̂e)(KH)'
    backward:  B'Sx → (B'Sx) A and (B'Sx) B;  A'Sx → ((A'Sx) B) L and (A'Sx)(A - BL)
               D_j' K'Se K D_j = (K D_j)' Se (K D_j)
               tr(Se K Ω_ω K') = Σ (Se K) ∘ (K Ω_ω),  tr(M N) = Σ M ∘ N' (a BLAS dot product)
               K H, K Ω_ω, K D_j for all t at once, before the recursion (K is fixed in the pass)

No product relies on Σe or Sx being symmetric: their rounding asymmetry then decays as in
the original recursion (through A - KH and A - BL) instead of growing with A.

``S^+`` is a Cholesky solve (:func:`cho_solve`) when S is positive definite and the
pseudo-inverse of ``kalman_lqg.m`` when it is not (e.g. Σe = 0 and no sensory noise). The
Cholesky route matters beyond speed: S can be ill-conditioned (sensor noises spanning four
decades on the arm), and an LU solve then leaves the iteration jittering at 1e-8 instead of
settling to 1e-15.

Array arguments, all float64 and C-contiguous (one compiled signature): A (T, n, n), B (T, n, m)
and C (T, k, n, m), each with T = 1 (stationary) or N - 1, H (p, n), D (q, p, n), the covariances Ω_ξ (n, n),
Ω_ω (p, p), Ω_η (n, n), Q (N, n, n), R (m, m), x1 (n,), S1 (n, n), L (N-1, m, n), K (N-1, n, p).
"""

from __future__ import annotations

import numpy as np

from ._cholesky import cho_solve

__all__ = ["forward_kernel", "backward_kernel", "cho_solve", "passes", "compiled", "numba_available", "BACKENDS"]

BACKENDS = ("auto", "numba", "numpy")


def forward_kernel(A, B, H, C, D, Wxi, Wom, Weta, x1, S1, L):
    """Filter gains K (N-1, n, p) optimal for the control gains L (T&J Suppl. eq 2)."""
    T = L.shape[0]
    n = B.shape[1]
    p = H.shape[0]
    tv, tvB, tvC = A.shape[0] > 1, B.shape[0] > 1, C.shape[0] > 1
    Ht = H.T
    K = np.zeros((T, n, p))
    SiE = S1.copy()
    SiX = np.outer(x1, x1)
    SiXE = np.zeros((n, n))
    for k in range(T):
        Ak = A[k] if tv else A[0]
        Bk = B[k] if tvB else B[0]
        Ck = C[k] if tvC else C[0]
        SEH = SiE @ Ht
        X = Ak @ SEH
        S = H @ SEH + Wom
        if D.shape[0] > 0:
            temp = SiE + SiX + SiXE + SiXE.T
            for j in range(D.shape[0]):
                S = S + D[j] @ temp @ D[j].T
        Kt = cho_solve(S, X.T)
        if Kt is None:  # S singular: the pseudo-inverse, as in kalman_lqg.m
            Kk = X @ np.linalg.pinv(S)
        else:
            Kk = Kt.T
        K[k] = Kk
        KH = Kk @ H
        AKH = Ak - KH
        SEA = SiE @ Ak.T
        newE = Weta + Wxi + AKH @ SEA
        if Ck.shape[0] > 0:
            LSiL = L[k] @ SiX @ L[k].T
            for i in range(Ck.shape[0]):
                newE = newE + Ck[i] @ LSiL @ Ck[i].T
        ABL = Ak - Bk @ L[k]
        P = ABL @ SiXE
        cross = P @ KH.T
        SiX = Weta + KH @ SEA + ABL @ SiX @ ABL.T + cross + cross.T
        SiE = newE
        SiXE = P @ AKH.T - Weta
    return K


def backward_kernel(A, B, H, C, D, Wxi, Wom, Weta, Q, R, x1, S1, K):
    """Control gains L (N-1, m, n) optimal for the filter gains K, and the exact expected cost
    of the pair (K, L) (T&J Suppl. eq 3)."""
    T = K.shape[0]
    n = B.shape[1]
    m = B.shape[2]
    p = H.shape[0]
    tv, tvB, tvC = A.shape[0] > 1, B.shape[0] > 1, C.shape[0] > 1
    # the products of K alone, for every step at once (one large product each)
    Kr = K.reshape(T * n, p)
    KH = (Kr @ H).reshape(T, n, n)
    KWom = (Kr @ Wom).reshape(T, n, p)
    KD = np.zeros((D.shape[0], T, n, n))
    for j in range(D.shape[0]):
        KD[j] = (Kr @ D[j]).reshape(T, n, n)
    WxiT = np.ascontiguousarray(Wxi.T).ravel()
    WT = np.ascontiguousarray((Weta + Wxi).T).ravel()
    L = np.zeros((T, m, n))
    Sx = Q[T].copy()
    Se = np.zeros((n, n))
    s = 0.0
    for k in range(T - 1, -1, -1):
        Ak = A[k] if tv else A[0]
        Bk = B[k] if tvB else B[0]
        Ck = C[k] if tvC else C[0]
        # tr(Sx Ω_ξ) + tr(Se (K Ω_ω K' + Ω_η + Ω_ξ))
        s += np.dot(Sx.ravel(), WxiT) + np.dot((Se @ K[k]).ravel(), KWom[k].ravel()) + np.dot(Se.ravel(), WT)
        BSx = Bk.T @ Sx
        BSxA = BSx @ Ak
        temp = R + BSx @ Bk
        if Ck.shape[0] > 0:
            SS = Sx + Se
            for i in range(Ck.shape[0]):
                temp = temp + Ck[i].T @ SS @ Ck[i]
        Lk = np.linalg.solve(temp, BSxA)
        L[k] = Lk
        AtSx = Ak.T @ Sx
        AKH = Ak - KH[k]
        newE = AtSx @ Bk @ Lk + AKH.T @ Se @ AKH
        Sx = Q[k] + AtSx @ (Ak - Bk @ Lk)
        for j in range(D.shape[0]):
            Sx = Sx + KD[j, k].T @ Se @ KD[j, k]
        Se = newE
    cost = s + np.dot(x1, Sx @ x1) + np.dot((Se + Sx).ravel(), np.ascontiguousarray(S1.T).ravel())
    return L, cost


_COMPILED: dict = {}


def compiled(fn):
    """``fn`` compiled by numba (``njit``, cached on disk after the first compilation), once per
    process; ``fn`` itself where numba does not import."""
    if fn not in _COMPILED:
        if not numba_available():
            return fn
        import numba

        _COMPILED[fn] = numba.njit(cache=True, nogil=True)(fn)
    return _COMPILED[fn]


def numba_available() -> bool:
    """Whether numba imports (the compiled passes are then the default)."""
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


def passes(backend: str = "auto"):
    """The pair (forward, backward) of kernels for ``backend``: ``"numba"`` (compiled, cached
    on disk after the first compilation), ``"numpy"`` (interpreted) or ``"auto"`` (numba when it
    imports)."""
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {', '.join(map(repr, BACKENDS))}; got {backend!r}")
    if backend == "numpy" or (backend == "auto" and not numba_available()):
        return forward_kernel, backward_kernel
    if not numba_available():
        raise ImportError("backend='numba' needs the numba package (pip install numba); "
                          "backend='numpy' runs the same passes without it")
    from . import _lqg_numba  # noqa: F401  (the compiled cho_solve)

    return compiled(forward_kernel), compiled(backward_kernel)
