r"""The optimal stationary gains of Li, Mazzoni, Song & Qian 2018 (eqs 2.7–2.13 and A.1–A.11;
Phillis 1985): estimator and controller

    dx̂*  = (A* x̂* + B* u) dt + K (dy* - C* x̂* dt),   u = -L x̂*                 (2.7, 2.8)
    J     = lim ⟨x̃'U x̃ + x'Q x + u'R u⟩,               x̃ = x - x̂                  (2.9)

on the starred system of eqs 2.4–2.6 (:func:`~.system.augment`).

Derivation of the gains (from A.10, not copied from the printed 2.10–2.11)
-------------------------------------------------------------------------
With the extended state X = [x*; e] of eq A.2 (:mod:`.operators`), the steady second moment P
solves eq 2.13 and J = tr(V P) (A.4–A.5). Stationarity of J_a = tr(VP) + tr(S 𝓛(P)) (A.10) in P
gives the adjoint equation 2.12, ``𝓛_P^†(S) + V = 0``, for a *full* symmetric S. In L (P, S
fixed)::

    ∂J_a/∂L = 2 R L M - 2 𝐁'S P 𝐉' + 2 Σ_j 𝐘_j'S𝐘_j L M = 0,   M = 𝐉 P 𝐉' = ⟨x̂* x̂*'⟩, 𝐁 = [B*; 0]
    ⇒ L = (R + Σ_j Y_j*'(S11 + S12 + S21 + S22) Y_j*)^{-1} B*'(S11 (P11 - P12) + S12 (P21 - P22)) M^{-1}

and in K (W = D*D*' + Σ_s Z_s* P11 Z_s*')::

    ∂J_a/∂K = 2 S22 K W - 2 (S21 P12 + S22 P22) C*' = 0
    ⇒ K = S22^{-1} (S21 P12 + S22 P22) C*' W^{-1}

With the paper's assumptions (S12 = 0, the orthogonality P12 = P22, so M = P11 - P22) these
reduce to K = P22 C*' W^{-1} (eq 2.10) and L = (R + Y*'(S11 + **S22**)Y*)^{-1} B*'S11: the
printed ``S11 + S12`` cannot be right with the block-diagonal S of A.11 (it would drop the
error-block multiplier that the control-dependent noise of the estimate error feeds). The
solver uses the general forms above, which need neither assumption; the tests check that no
small perturbation of K or L lowers the exact cost.

Iteration: start from the LQR/Kalman gains of scipy's continuous Riccati solver — scaled back
by powers of 2 when the multiplicative noise makes them mean-square unstable
(:func:`_stable_start`; high LQR gains amplify control-dependent noise, while the optimum, which
accounts for it, is stable) — then alternate (P, S) → (L, K) until the relative change of both
gains is below ``tol``; the step is damped (halved) whenever a new pair is not mean-square
stable or raises the cost. The mean-square radius is checked for the initial and the final
gains.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .._checks import as_array, check_psd, check_shape, positive_float, positive_int
from .._threads import one_blas_thread
from .operators import NotMeanSquareStable, _cost_matrix, steady_state
from .system import augment

__all__ = ["InfiniteHorizonPolicy", "solve_infinite_horizon"]


@dataclass(frozen=True, eq=False)
class InfiniteHorizonPolicy:
    """Result of :func:`solve_infinite_horizon`.

    K (N, Σp) with columns grouped by modality, L (m, N), cost (steady-state J, eq 2.9), P and
    S (2N × 2N), the augmented matrices A_star, B_star, C_star, D_star, and the noise stacks
    F_star (nF, N, N), Y_star (nY, N, m), Z_star (f, Σp, N) (each modality's rows only),
    G_star (N, k); modality column slices ``columns``; ``iterations``.
    """

    K: np.ndarray
    L: np.ndarray
    cost: float
    P: np.ndarray
    S: np.ndarray
    A_star: np.ndarray
    B_star: np.ndarray
    C_star: np.ndarray
    D_star: np.ndarray
    F_star: np.ndarray
    Y_star: np.ndarray
    Z_star: np.ndarray
    G_star: np.ndarray
    Q_star: np.ndarray
    U_star: np.ndarray
    R: np.ndarray
    columns: tuple
    iterations: int
    n: int

    @property
    def K_by_modality(self) -> list[np.ndarray]:
        return [self.K[:, c] for c in self.columns]

    def gated_K(self, off=()) -> np.ndarray:
        """K with the columns of the modalities in ``off`` set to 0 (Li et al.'s K_s = 0)."""
        K = self.K.copy()
        for s in off:
            K[:, self.columns[s]] = 0.0
        return K

    def mean_closed_loop(self, off=()) -> np.ndarray:
        """M with d/dt E[x*; x̂*] = M E[x*; x̂*] under u = -L x̂*, the modalities in ``off`` gated
        (every noise increment has zero mean, so the means follow the noise-free loop)."""
        As, Bs, Cs, L = self.A_star, self.B_star, self.C_star, self.L
        Kg = self.gated_K(off)
        return np.block([[As, -Bs @ L], [Kg @ Cs, As - Bs @ L - Kg @ Cs]])

    def mean_growth_rate(self, off=()) -> float:
        """The largest real part (1/s) of the eigenvalues of :meth:`mean_closed_loop`: > 0 means
        that keeping the modalities in ``off`` gated lets the expected state grow like
        e^(rate·t) — the policy was optimized with every sense on."""
        return float(np.linalg.eigvals(self.mean_closed_loop(off)).real.max()) if self.A_star.size else 0.0

    def evaluate(self, K=None, L=None):
        """(P, S, J) of eqs 2.13, 2.12 and 2.9 for gains K, L (default: this policy's) on this
        policy's plant and cost — the exact steady-state cost of any mean-square stable pair.
        K (N*, Σp) and L (m, N*) have the shapes of this policy's."""
        if K is None:
            K = self.K
        else:
            K = as_array("K", K)
            check_shape("K", K, self.K.shape, "N* × Σp: augmented states × sensed values, as policy.K")
        if L is None:
            L = self.L
        else:
            L = as_array("L", L)
            check_shape("L", L, self.L.shape, "m × N*: controls × augmented states, as policy.L")
        P, S, J, _ = steady_state(self._system(), K, L, _cost_matrix(self.Q_star, self.U_star, self.R))
        return P, S, J

    def _system(self) -> dict:
        return dict(A_star=self.A_star, B_star=self.B_star, C_star=self.C_star, D_star=self.D_star,
                    F_star=self.F_star, Y_star=self.Y_star, Z_star=self.Z_star, G_star=self.G_star,
                    columns=self.columns, N=self.A_star.shape[0], n=self.n, m=self.B_star.shape[1])


def _gains(sys, P, S, R):
    """The stationarity conditions of J_a in L and K (module docstring)."""
    N = sys["N"]
    Bs, Cs, Ds = sys["B_star"], sys["C_star"], sys["D_star"]
    P11, P12, P21, P22 = P[:N, :N], P[:N, N:], P[N:, :N], P[N:, N:]
    S11, S12, S21, S22 = S[:N, :N], S[:N, N:], S[N:, :N], S[N:, N:]
    M = P11 - P12 - P21 + P22
    Ssum = S11 + S12 + S21 + S22
    lhs = R.copy()
    for Yj in sys["Y_star"]:
        lhs = lhs + Yj.T @ Ssum @ Yj
    rhs = Bs.T @ (S11 @ (P11 - P12) + S12 @ (P21 - P22))
    L = np.linalg.solve(lhs, rhs) @ np.linalg.pinv(M)
    W = Ds @ Ds.T
    for Zs in sys["Z_star"]:
        W = W + Zs @ P11 @ Zs.T
    T = (S21 @ P12 + S22 @ P22) @ Cs.T
    K = np.linalg.lstsq(S22, T, rcond=None)[0] @ np.linalg.pinv(W)
    return K, L


START_SCALES = tuple(2.0 ** -k for k in range(13))   # L, then K and L, scaled by 1 … 1/4096


def _stable_start(sys, K, L, V_blocks):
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


def solve_infinite_horizon(A, B, Q, R, U, *, C, D, Z=None, tau=None, F=None, Y=None, G=None,
                           tol: float = 1e-10, gain_tol: float = 1e-6,
                           max_iter: int = 500) -> InfiniteHorizonPolicy:
    """Optimal stationary K and L of Li et al. 2018 (eqs 2.10–2.13, derived in the module doc).

    A (n, n), B (n, m), Q, U (n, n) PSD, R (m, m) PD; per modality s: C[s] (p_s, n), D[s]
    (p_s, k_s), Z[s] (p_s, n) or None, tau[s] seconds or None (no delay; a single tau applies to
    every modality); F: n×n or a sequence
    of them, Y: n×m or a sequence (one scalar Wiener process each), G: n×k.
    Converged when, over one iteration, the relative change of the cost J is below ``tol`` and
    that of both L and K below ``gain_tol``: the cost is flat along directions of L that act on
    nearly collinear estimates (x̂ and its low-passed copies x̂_s), so gains are determined far
    less sharply than J (as in any stationary-point problem, δJ ~ δgain²); along combinations of
    the estimate that never vary (a singular ⟨x̂*x̂*'⟩) they are not determined at all, so ten
    consecutive iterations with a cost change below ``tol`` also count as converged. Raises
    :class:`NotMeanSquareStable` (a ValueError) for a closed loop that is not mean-square stable,
    ``ValueError`` for bad shapes and for a system whose Riccati start does not exist (not
    stabilizable or not detectable) and for max_iter < 1 or tol, gain_tol not > 0, ``TypeError``
    for arguments of the wrong kind, ``RuntimeError`` when ``max_iter`` is reached.
    """
    max_iter = positive_int("max_iter", max_iter)
    tol = positive_float("tol", tol, "the relative cost change that counts as converged")
    gain_tol = positive_float("gain_tol", gain_tol, "the relative gain change that counts as converged")
    with one_blas_thread():
        return _solve(A, B, Q, R, U, C, D, Z, tau, F, Y, G, tol, gain_tol, max_iter)


def _solve(A, B, Q, R, U, C, D, Z, tau, F, Y, G, tol, gain_tol, max_iter):
    sys = augment(A, B, C, D, Z, tau, F, Y, G)
    n, m, N = sys["n"], sys["m"], sys["N"]
    Q = as_array("Q", Q, ndim=2)
    check_shape("Q", Q, (n, n))
    check_psd("Q", Q)
    U = as_array("U", U, ndim=2)
    check_shape("U", U, (n, n))
    check_psd("U", U)
    R = as_array("R", R, ndim=(0, 2))
    R = R * np.eye(m) if R.ndim == 0 else R
    check_shape("R", R, (m, m))
    check_psd("R", R, strict=True)
    Qs = np.zeros((N, N))
    Qs[:n, :n] = Q
    Us = np.zeros((N, N))
    Us[:n, :n] = U
    I = np.eye(N)
    V_blocks = _cost_matrix(Qs, Us, R)

    As, Bs, Cs, Ds, Gs = sys["A_star"], sys["B_star"], sys["C_star"], sys["D_star"], sys["G_star"]
    # start: the LQR and Kalman gains of the additive-noise problem (Riccati)
    eps_reg = 1e-12 * max(1.0, np.abs(Qs).max())
    try:
        X = scipy.linalg.solve_continuous_are(As, Bs, Qs + eps_reg * I, R)
        Wn = Gs @ Gs.T + eps_reg * I
        Vn = Ds @ Ds.T
        if np.linalg.matrix_rank(Vn) < Vn.shape[0]:
            raise ValueError(f"D* D*' is singular (rank {np.linalg.matrix_rank(Vn)} < {Vn.shape[0]}): every "
                             "sensed value needs additive sensor noise")
        Pk = scipy.linalg.solve_continuous_are(As.T, Cs.T, Wn, Vn)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise ValueError(f"no stabilizing Riccati solution to start from ({exc}); the plant may be "
                         "unstabilizable from B or undetectable from C") from None
    L = np.linalg.solve(R, Bs.T @ X)
    K = Pk @ Cs.T @ np.linalg.inv(Vn)
    K, L, (P, S, cost, _) = _stable_start(sys, K, L, V_blocks)
    it, flat = 0, 0
    for it in range(1, max_iter + 1):
        K_new, L_new = _gains(sys, P, S, R)
        step = 1.0
        while True:
            Kc, Lc = K + step * (K_new - K), L + step * (L_new - L)
            try:
                Pc, Sc, cc, _ = steady_state(sys, Kc, Lc, V_blocks)
                if cc <= cost * (1 + 1e-12) or step < 1e-3:
                    break
            except NotMeanSquareStable:
                if step < 1e-3:
                    raise
            step /= 2
        dK = np.linalg.norm(Kc - K) / max(np.linalg.norm(Kc), 1e-300)
        dL = np.linalg.norm(Lc - L) / max(np.linalg.norm(Lc), 1e-300)
        dJ = abs(cc - cost) / cc
        K, L, P, S, cost = Kc, Lc, Pc, Sc, cc
        flat = flat + 1 if dJ < tol else 0
        if (dJ < tol and max(dK, dL) < gain_tol) or flat >= 10:
            P, S, cost, _ = steady_state(sys, K, L, V_blocks, check="full")  # the final, full test
            break
    else:
        raise RuntimeError(f"solve_infinite_horizon did not converge in max_iter={max_iter} iterations "
                           f"(last relative changes: cost {dJ:.3g}, gains {max(dK, dL):.3g}); raise max_iter or loosen tol")
    return InfiniteHorizonPolicy(
        K=K, L=L, cost=cost, P=P, S=S, A_star=As, B_star=Bs, C_star=Cs, D_star=Ds, F_star=sys["F_star"],
        Y_star=sys["Y_star"], Z_star=sys["Z_star"], G_star=Gs, Q_star=Qs, U_star=Us, R=R,
        columns=sys["columns"], iterations=it, n=n)
