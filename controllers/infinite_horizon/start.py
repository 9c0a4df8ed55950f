r"""The start of the gain iteration of Li, Mazzoni, Song & Qian 2018 (eqs 2.10–2.13): the gains
of the additive-noise problem (Y = Z = F = 0, where eqs 2.10–2.11 reduce to the LQR and Kalman
gains of the starred system 2.4–2.6, from scipy's continuous Riccati solver), scaled back until
the closed loop with the multiplicative noise is mean-square stable; and the diagnoses that
name the true reason when no start exists: a mode that B* cannot reach or C* cannot see (PBH
test), or weights whose ratio puts the gains beyond double precision; and the test for a delay
τ_s (eq 2.3) so long that its pole is within rounding of 0.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from .operators import NotMeanSquareStable, steady_state

START_SCALES = tuple(2.0 ** -k for k in range(13))   # L, then K and L, scaled by 1 … 1/4096


def riccati_start(sys: dict, Qs: np.ndarray, R: np.ndarray):
    """(K, L): the Kalman and LQR gains of the additive-noise problem on the starred system.
    Raises ValueError naming why they do not exist."""
    N = sys["N"]
    As, Bs, Cs, Ds, Gs = sys["A_star"], sys["B_star"], sys["C_star"], sys["D_star"], sys["G_star"]
    I = np.eye(N)
    Vn = Ds @ Ds.T
    if np.linalg.matrix_rank(Vn) < Vn.shape[0]:
        raise ValueError(f"D* D*' is singular (rank {np.linalg.matrix_rank(Vn)} < {Vn.shape[0]}): every "
                         "sensed value needs additive sensor noise")
    eps_reg = 1e-12 * max(1.0, np.abs(Qs).max())
    try:
        with np.errstate(all="ignore"):
            X = scipy.linalg.solve_continuous_are(As, Bs, Qs + eps_reg * I, R)
            Pk = scipy.linalg.solve_continuous_are(As.T, Cs.T, Gs @ Gs.T + eps_reg * I, Vn)
        L = np.linalg.solve(R, Bs.T @ X)
        K = Pk @ Cs.T @ np.linalg.inv(Vn)
        if not (np.isfinite(L).all() and np.isfinite(K).all()):
            raise np.linalg.LinAlgError("the gains are not finite")
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise ValueError(f"no stabilizing Riccati solution to start from: {_riccati_failure(sys, Qs, R, exc)}") from None
    return K, L


def _unreached_mode(A: np.ndarray, B: np.ndarray):
    """An eigenvalue λ of A with Re λ >= 0 whose mode B does not reach (PBH: rank [A - λI, B] < n),
    or None."""
    n = A.shape[0]
    for lam in np.linalg.eigvals(A):
        if lam.real >= 0 and np.linalg.matrix_rank(np.hstack([A - lam * np.eye(n), B])) < n:
            return lam
    return None


def _riccati_failure(sys: dict, Qs: np.ndarray, R: np.ndarray, exc) -> str:
    """Why the Riccati start failed: structure (PBH tests on A*, B*, C*) or numbers."""
    As, Bs, Cs = sys["A_star"], sys["B_star"], sys["C_star"]
    lam = _unreached_mode(As, Bs)
    if lam is not None:
        return (f"(A*, B*) is not stabilizable: the mode λ = {lam:.3g} of A* has Re λ >= 0 and B* does not "
                "reach it (PBH test)")
    lam = _unreached_mode(As.T, Cs.T)
    if lam is not None:
        return (f"(A*, C*) is not detectable: the mode λ = {lam:.3g} of A* has Re λ >= 0 and C* does not "
                "see it (PBH test)")
    ratio = max(np.abs(Qs).max(), 1e-300) / np.linalg.eigvalsh(R).min()
    return (f"(A*, B*) is stabilizable and (A*, C*) detectable (PBH tests), so scipy's Riccati solver "
            f"failed on the numbers ({exc}): the largest entry of Q is {ratio:.0e} times the smallest "
            f"eigenvalue of R, which puts the LQR gains near {np.sqrt(ratio):.0e}; only the ratios of Q, "
            "U and R matter, so bring them within a range double precision can hold")


def stable_start(sys, K, L, V_blocks):
    """A mean-square-stable start for the iteration: the additive-noise LQR/Kalman gains, or,
    when the multiplicative noise (Y, Z, F) makes them unstable (high gains amplify
    control-dependent noise), the same gains scaled down — L alone first, then K and L
    together. Raises :class:`NotMeanSquareStable` when no scale in :data:`START_SCALES` gives a
    mean-square-stable loop (then no nearby gain is stable either: the noise is too large)."""
    last = None
    for scale_K in (False, True):
        for s in START_SCALES:
            Ks, Ls = (s * K if scale_K else K), s * L
            try:
                return Ks, Ls, steady_state(sys, Ks, Ls, V_blocks, check="full")
            except NotMeanSquareStable as exc:
                last = exc
    raise NotMeanSquareStable(
        f"no mean-square-stable start: the LQR/Kalman gains scaled by 1 … 1/{int(1 / START_SCALES[-1])} all give "
        f"a loop that is not mean-square stable ({last}); lower the multiplicative noise (Y, Z, F) or raise R") from None


def slow_delay(sys: dict, tau):
    """(s, τ_s) of the slowest delay whose pole -1/τ_s (eq 2.3) is within √eps of the imaginary axis
    on the scale ‖A*‖ of the starred system, or None. The Lyapunov operator of eq 2.13 is then
    singular to working precision, which is the likely reason when the iteration fails."""
    taus = [tau] * len(sys["columns"]) if tau is None or np.ndim(tau) == 0 else list(tau)
    scale = np.linalg.norm(sys["A_star"], 2)
    slow = [(float(t), s) for s, t in enumerate(taus) if t is not None]
    if not slow:
        return None
    t, s = max(slow)
    return (s, t) if 1.0 / t < np.sqrt(np.finfo(float).eps) * scale else None
