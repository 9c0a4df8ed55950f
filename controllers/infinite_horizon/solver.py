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

Iteration: start from the LQR/Kalman gains of the additive-noise problem (:mod:`.start`),
scaled back by powers of 2 when the multiplicative noise makes them mean-square unstable (high
LQR gains amplify control-dependent noise, while the optimum, which accounts for it, is
stable), then alternate (P, S) → (L, K). The gradients are exact, ∂J/∂L = 2 R̃ (L - L_new) M and
∂J/∂K = 2 S22 (K - K_new) W with R̃ = R + Σ_j Y_j*'(S11 + S12 + S21 + S22) Y_j*, so the update
(L_new - L, K_new - K) is a Newton step for the partial Hessians R̃ ⊗ M and S22 ⊗ W, which leave
out how P moves with the gains. A step along it is halved (to 2^-10) until J does not rise; a
step that raises J is never taken. Where M or S22 is nearly singular that model misjudges J and
no step works; then corrections with 10³-, 10⁶-, 10⁹-times wider cutoffs are tried, which
update only the well-determined directions and keep the gains' values along the others (each
a descent direction).

Converged when the update's predicted decrease of J, tr(R̃ ΔL M ΔL') + tr(S22 ΔK W ΔK') (the
Newton decrement), is below gain_tol² · J at the current gains and the step that led to them
lowered J by less than tol · J. A
relative gain change δ along directions that carry a share c of the cost counts as δ√c, so
gain_tol = √tol asks of the gains what tol asks of the cost (δJ ~ δgain²), and gain entries
that J cannot see (combinations of the estimate that barely vary) are not counted. If no step
lowers J any more while the last one changed it by less than tol, the gains no longer move but
the decrement is above gain_tol²·J: the solver returns them with a RuntimeWarning, and
``policy.residual`` (√(decrement/J) at the returned gains) says how far they are from
stationary; in every other case it raises.

The pseudo-inverses choose the gains where the cost does not determine them:

* L = Λ M⁺ (Λ = R̃⁻¹ B*'(S11 (P11 - P12) + S12 (P21 - P22))) gives L v = 0 for the directions v
  of x̂* that ⟨x̂*x̂*'⟩ = M does not reach (singular values at or below 1e-15 of the largest,
  numpy's cutoff): ``policy.L_free``;
* K = S22⁺ T W⁻¹ gives w'K = 0 for the directions w of the estimation error that the cost
  weighs at or below ``tol`` × the most weighted (eigenvalues of S22; e.g. the delayed copies of
  a state that no modality observes, eq 2.3): ``policy.K_free``. Along them S22 K W = T only
  gives a ratio of two vanishing numbers.

The update sets the gains along these directions to zero; the returned gains keep there what the
damped steps left (small, not optimized). The mean-square radius is checked for the initial and
the final gains.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from .._checks import as_array, check_psd, check_shape, positive_float, positive_int
from .._threads import one_blas_thread
from .operators import NotMeanSquareStable, _cost_matrix, steady_state
from .start import riccati_start, slow_delay, stable_start
from .system import augment

__all__ = ["InfiniteHorizonPolicy", "solve_infinite_horizon"]


@dataclass(frozen=True, eq=False)
class InfiniteHorizonPolicy:
    """Result of :func:`solve_infinite_horizon`.

    K (N, Σp) with columns grouped by modality, L (m, N), cost (steady-state J, eq 2.9), P and
    S (2N × 2N), the augmented matrices A_star, B_star, C_star, D_star, and the noise stacks
    F_star (nF, N, N), Y_star (nY, N, m), Z_star (f, Σp, N) (each modality's rows only),
    G_star (N, k); modality column slices ``columns``; ``iterations``. ``L_free`` (k_L, N) and
    ``K_free`` (k_K, N): orthonormal rows spanning the directions along which the solver *chose*
    the gains (minimum norm, L v = 0 and w'K = 0) because the cost does not determine them — the
    directions v of x̂* that ⟨x̂*x̂*'⟩ never reaches and the directions w of the estimation error
    that the cost does not weigh (module :mod:`.solver`); (0, N) when the gains are determined.
    The closed-loop response to a perturbation that puts x̂* along v (or e* along w) depends on
    this choice, not on the optimization. ``residual``: √(Newton decrement / J) of the
    stationarity update at the returned gains (below gain_tol when converged; above it only
    with the RuntimeWarning of a stalled iteration).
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
    L_free: np.ndarray
    K_free: np.ndarray
    residual: float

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


def _pinv(A: np.ndarray, rcond: float):
    """A⁺ with singular values at or below rcond × the largest dropped (numpy's pinv, step by
    step), and the dropped directions (orthonormal rows)."""
    u, sv, vt = np.linalg.svd(A, full_matrices=False)
    large = sv > rcond * sv.max(initial=0.0)
    inv = np.divide(1, sv, where=large, out=sv.copy())
    inv[~large] = 0
    return vt.T @ (inv[:, None] * u.T), vt[~large]


@dataclass(frozen=True)
class _Update:
    K: np.ndarray
    L: np.ndarray
    R_tilde: np.ndarray
    M: np.ndarray
    W: np.ndarray
    S22: np.ndarray
    L_free: np.ndarray
    K_free: np.ndarray


def _gains(sys, P, S, R, rcond: float = 1e-10, full: bool = False, *, M_rcond: float = 1e-15, K0=None, L0=None):
    """The stationarity conditions of J_a in L and K (module docstring): (K, L), or with ``full``
    the update with the metric matrices and the minimum-norm directions. ``rcond``: the relative
    weight below which a direction of S22 counts as unweighted (the solver passes ``tol``)."""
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
    Minv, L_free = _pinv(M, M_rcond)
    W = Ds @ Ds.T
    for Zs in sys["Z_star"]:
        W = W + Zs @ P11 @ Zs.T
    T = (S21 @ P12 + S22 @ P22) @ Cs.T
    S22inv, K_free = _pinv(S22, rcond)
    if K0 is None:   # minimum norm along the directions left out
        L = np.linalg.solve(lhs, rhs) @ Minv
        K = S22inv @ T @ np.linalg.pinv(W)
    else:            # a correction of (K0, L0) that keeps their values along those directions
        L = L0 + (np.linalg.solve(lhs, rhs) - L0 @ M) @ Minv
        K = K0 + S22inv @ (T - S22 @ K0 @ W) @ np.linalg.pinv(W)
    if not full:
        return K, L
    return _Update(K, L, lhs, M, W, S22, L_free, K_free)


def _update_change(g: _Update, K, L, cost: float) -> float:
    """√(decrease / J): the decrease of J that the quadratic model of the update predicts,
    tr(R̃ ΔL M ΔL') + tr(S22 ΔK W ΔK') (the Newton decrement of the partial Hessians R̃ ⊗ M and
    S22 ⊗ W), relative to J. A relative gain change δ along directions that carry a share c of the
    cost gives δ √c, so gain changes that J cannot see are not counted."""
    dK, dL = g.K - K, g.L - L
    dec = float(np.trace(g.S22 @ dK @ g.W @ dK.T)) + float(np.trace(g.R_tilde @ dL @ g.M @ dL.T))
    return float(np.sqrt(max(dec, 0.0) / cost)) if cost > 0 else (0.0 if dec <= 0 else float("inf"))


HALVINGS = 10   # a step along the update is halved at most this often (to 2^-10) ...
FALLBACKS = 3   # ... before corrections with cutoffs 10³, 10⁶, 10⁹ times wider are tried (as far)


def _search(sys, K, L, dK, dL, cost, V_blocks, halvings: int):
    """The longest step 1, 1/2, … 2^-halvings along (dK, dL) that does not raise the cost:
    (K, L, P, S, J) there, or None."""
    step = 1.0
    for _ in range(halvings + 1):
        Kc, Lc = K + step * dK, L + step * dL
        try:
            Pc, Sc, cc, _ = steady_state(sys, Kc, Lc, V_blocks)
            if cc <= cost:
                return Kc, Lc, Pc, Sc, cc
        except NotMeanSquareStable:
            pass
        step /= 2
    return None


def solve_infinite_horizon(A, B, Q, R, U, *, C, D, Z=None, tau=None, F=None, Y=None, G=None,
                           tol: float = 1e-10, gain_tol: float = 1e-5, max_iter: int = 500,
                           if_unconverged: str = "raise") -> InfiniteHorizonPolicy:
    """Optimal stationary K and L of Li et al. 2018 (eqs 2.10–2.13, derived in the module doc).

    A (n, n), B (n, m), Q, U (n, n) PSD, R (m, m) PD; per modality s: C[s] (p_s, n), D[s]
    (p_s, k_s), Z[s] (p_s, n) or None, tau[s] seconds or None (no delay; a single tau applies to
    every modality); F: n×n or a sequence of them, Y: n×m or a sequence (one scalar Wiener
    process each), G: n×k.

    Converged when the decrease of J that the stationarity update predicts at the current gains
    is below gain_tol² · J and the step that led to them lowered J by less than tol · J (module
    docstring); no other rule counts as converged, and no step that raises J is taken. An
    iteration in which nothing lowers J any more, after a last step below tol, returns its gains
    with a RuntimeWarning and ``policy.residual`` > gain_tol. ``if_unconverged="warn"`` returns
    the last iterate at ``max_iter`` the same way (for a deliberately truncated iteration; the
    default ``"raise"`` raises). With Q = U = 0 on a plant that is
    mean-square stable without control, the optimum is u = 0 (L = 0, J = 0) and K does not enter
    the cost: both are returned as 0 with every direction in ``L_free`` and ``K_free``.
    Directions in which the gains are not determined are reported in ``policy.L_free`` and
    ``policy.K_free``.

    Raises :class:`NotMeanSquareStable` (a ValueError) for a closed loop that is not mean-square
    stable, ``ValueError`` for bad shapes, for a system whose Riccati start does not exist
    (naming the mode that is not stabilizable or not detectable, or the weights' range), when
    the iteration fails with a delay τ_s long enough to be the likely reason (naming it), and
    for max_iter < 1 or tol, gain_tol not > 0; ``TypeError`` for arguments of the wrong kind;
    ``RuntimeError`` when ``max_iter`` is reached, or when no step lowers the cost while the last
    step still lowered it by tol or more.
    """
    max_iter = positive_int("max_iter", max_iter)
    tol = positive_float("tol", tol, "the relative cost change that counts as converged")
    gain_tol = positive_float("gain_tol", gain_tol, "the relative gain change that counts as converged")
    if if_unconverged not in ("raise", "warn"):
        raise ValueError(f"if_unconverged must be 'raise' or 'warn'; got {if_unconverged!r}")
    with one_blas_thread():
        return _solve(A, B, Q, R, U, C, D, Z, tau, F, Y, G, tol, gain_tol, max_iter, if_unconverged)


def _solve(A, B, Q, R, U, C, D, Z, tau, F, Y, G, tol, gain_tol, max_iter, if_unconverged):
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
    V_blocks = _cost_matrix(Qs, Us, R)

    def policy(K, L, P, S, cost, it, L_free, K_free, residual):
        return InfiniteHorizonPolicy(
            K=K, L=L, cost=cost, P=P, S=S, A_star=sys["A_star"], B_star=sys["B_star"], C_star=sys["C_star"],
            D_star=sys["D_star"], F_star=sys["F_star"], Y_star=sys["Y_star"], Z_star=sys["Z_star"],
            G_star=sys["G_star"], Q_star=Qs, U_star=Us, R=R, columns=sys["columns"], iterations=it, n=n,
            L_free=L_free, K_free=K_free, residual=residual)

    if not Q.any() and not U.any():
        K0, L0 = np.zeros((N, sys["C_star"].shape[0])), np.zeros((m, N))
        try:   # J = <u'Ru> >= 0, and u = 0 gives J = 0 where the uncontrolled loop is mean-square stable
            P, S, cost, _ = steady_state(sys, K0, L0, V_blocks, check="full")
        except NotMeanSquareStable:
            pass   # control is needed to stabilize: the iteration finds the cheapest
        else:      # x̂* never moves with K = 0, so neither gain is determined
            return policy(K0, L0, P, S, cost, 0, np.eye(N), np.eye(N), 0.0)
    try:
        K, L = riccati_start(sys, Qs, R)
        K, L, P, S, cost, it = _iterate(sys, K, L, R, V_blocks, tol, gain_tol, max_iter, if_unconverged)
        P, S, cost, _ = steady_state(sys, K, L, V_blocks, check="full")   # the final, full test
    except (ValueError, RuntimeError) as exc:
        slow = slow_delay(sys, tau)
        if slow is None:
            raise
        s, t = slow
        raise ValueError(
            f"solve_infinite_horizon failed ({exc}), and tau[{s}] = {t:.0e} s is the likely reason: the delay's "
            f"pole -1/τ = {-1 / t:.1e}/s is within √eps of 0 on the scale of A* ({np.linalg.norm(sys['A_star'], 2):.3g}/s), "
            "where the Lyapunov equation 2.13 is singular to working precision; use a shorter τ, or None for a "
            "modality whose delay does not matter") from None
    g = _gains(sys, P, S, R, tol, full=True)
    return policy(K, L, P, S, cost, it, g.L_free, g.K_free, _update_change(g, K, L, cost))


def _iterate(sys, K, L, R, V_blocks, tol, gain_tol, max_iter, if_unconverged):
    """The damped (P, S) → (L, K) iteration from a start (K, L); see the module docstring."""
    K, L, (P, S, cost, _) = stable_start(sys, K, L, V_blocks)
    dJ = change = float("inf")
    for it in range(1, max_iter + 1):
        g = _gains(sys, P, S, R, tol, full=True)
        change = _update_change(g, K, L, cost)
        if change < gain_tol and dJ < tol:   # the update from here is converged, and so was the last step
            return K, L, P, S, cost, it - 1
        # a converged update is tried at step 1 only: below that the cost changes at rounding level
        new = _search(sys, K, L, g.K - K, g.L - L, cost, V_blocks, 0 if change < gain_tol else HALVINGS)
        for k in range(1, FALLBACKS + 1):
            if new is not None or change < gain_tol:
                break
            # the update overshoots along directions where M or S22 is nearly singular (its model
            # of J ignores how P moves there): freeze those and take the rest, a descent direction
            c = _gains(sys, P, S, R, tol * 1e3 ** k, M_rcond=1e-15 * 1e3 ** k, K0=K, L0=L)
            new = _search(sys, K, L, c[0] - K, c[1] - L, cost, V_blocks, HALVINGS)
        if new is not None:
            dJ = (cost - new[4]) / cost
            K, L, P, S, cost = new
        elif change < gain_tol:
            dJ = 0.0
        elif dJ < tol:   # nothing lowers J any more, and the last step changed it by less than tol
            warnings.warn(
                f"solve_infinite_horizon: the cost has converged (J = {cost:.10g}: no step lowers it at iteration "
                f"{it}, the last one changed it by {dJ:.2g}) and the gains no longer move, but they satisfy the "
                f"stationarity conditions only to {change:.2g} > gain_tol = {gain_tol:g} (policy.residual): "
                "along some directions the gains are not determined to gain_tol at this precision",
                RuntimeWarning, stacklevel=4)
            return K, L, P, S, cost, it
        else:
            raise RuntimeError(
                f"solve_infinite_horizon: no step lowers the cost (J = {cost:.6g} at iteration {it}; steps down to "
                f"2^-{HALVINGS} along the stationarity update and {FALLBACKS} frozen-direction corrections) although "
                f"the last step still lowered it by {dJ:.2g} and the update would change the gains by {change:.3g} "
                f"> gain_tol = {gain_tol:g}")
    message = (f"solve_infinite_horizon did not converge in max_iter={max_iter} iterations (last relative changes: "
               f"cost {dJ:.3g}, gains {change:.3g} (policy.residual))")
    if if_unconverged == "warn":
        warnings.warn(message + "; returning the last iterate", RuntimeWarning, stacklevel=4)
        return K, L, P, S, cost, max_iter
    raise RuntimeError(message + "; raise max_iter or loosen tol, gain_tol")
