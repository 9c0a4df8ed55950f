r"""The generalized Lyapunov operators of Li, Mazzoni, Song & Qian 2018 (eqs A.2, A.4–A.5, 2.12,
2.13) and the mean-square stability test.

With the extended state X = [x*; e], e = x* - x̂*, and u = -L x̂* = -L 𝐉 X, 𝐉 = [I, -I]::

    dX = Ā X dt + Σ_i F̄_i X dβ_i + Σ_j Ȳ_j X dγ_j + Σ_s Z̄_s X dδ_s + Ḡ dω̄          (A.2)
    Ā  = [[A* - B*L, B*L], [0, A* - K C*]],   F̄_i = [[F_i*, 0], [F_i*, 0]],
    Ȳ_j = 𝐘_j (-L) 𝐉 with 𝐘_j = [Y_j*; Y_j*],  Z̄_s = -𝐄₂ K Z_s* 𝐄₁',
    Ḡ Ḡ' = [[G*G*', G*G*'], [G*G*', G*G*' + K D*D*' K']]

(𝐄₁ = [I; 0], 𝐄₂ = [0; I]; each modality has its own δ_s, so Z̄ is a *sum* over modalities).
The steady second moment P = ⟨XX'⟩ solves the generalized Lyapunov equation 2.13
``𝓛_P(P) + ḠḠ' = 0``, the multiplier S the adjoint equation 2.12 ``𝓛_P^†(S) + V = 0``, and
J = tr(V P) with V = 𝐐 + 𝐉'L'RL𝐉, 𝐐 = blockdiag(Q*, U*) (A.4–A.5).

Numerics: the generalized Lyapunov equations are solved exactly through the Kronecker-vectorized
system vec(𝓛(P)) = 𝓚 vec(P), 𝓚 = I⊗Ā + Ā⊗I + Σ F̄⊗F̄ + Σ Ȳ⊗Ȳ + Σ Z̄⊗Z̄, restricted to symmetric
P (the d(d+1)/2 unknowns of the lower triangle, d = 2N): a direct dense solve (300 unknowns for
the single-joint arm, 666 for the point mass) — exact, with no convergence condition of its own
(a Smith/Stein-type iteration would need the noise to be small). The restricted operator and its
adjoint are built entry by entry (:func:`folded_operators`, the same numbers as folding the
d² × d² Kronecker matrix, which is never formed), the adjoint from the operator by exact scalings. 𝓚's eigenvalues are the
mean-square stability test (the closed loop is mean-square stable iff 𝓚 is Hurwitz; the
eigenvalues of Ā alone are not enough when multiplicative noise is present), computed through
the equivalent spectral-radius test of :func:`mean_square_radius` (power iteration, with the
exact eigenproblem on symmetric matrices where it does not settle).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
import scipy.linalg

from .._lqg_passes import compiled

__all__ = ["NotMeanSquareStable", "lyapunov_operator", "generalized_lyapunov", "mean_square_radius",
           "steady_state"]


class NotMeanSquareStable(ValueError):
    """The closed loop (noise terms included) is not mean-square stable for these gains."""


def _cost_matrix(Qs: np.ndarray, Us: np.ndarray, R: np.ndarray):
    """V(L) of eq A.4: blockdiag(Q*, U*) + 𝐉'L'RL𝐉, 𝐉 = [I, -I]."""
    N = Qs.shape[0]
    Jm = np.hstack([np.eye(N), -np.eye(N)])
    Qbar = scipy.linalg.block_diag(Qs, Us)

    def V(L):
        return Qbar + Jm.T @ L.T @ R @ L @ Jm
    return V


def _bars(sys, K, L):
    """Ā, the multiplicative-noise matrices of A.2 and ḠḠ' for gains K, L."""
    N = sys["N"]
    As, Bs, Cs, Ds, Gs = sys["A_star"], sys["B_star"], sys["C_star"], sys["D_star"], sys["G_star"]
    I = np.eye(N)
    J = np.hstack([I, -I])
    Abar = np.block([[As - Bs @ L, Bs @ L], [np.zeros((N, N)), As - K @ Cs]])
    mult = []
    for Fi in sys["F_star"]:
        mult.append(np.block([[Fi, np.zeros((N, N))], [Fi, np.zeros((N, N))]]))
    for Yj in sys["Y_star"]:
        mult.append(np.vstack([Yj, Yj]) @ (-L) @ J)
    for Zs in sys["Z_star"]:
        if np.any(Zs):
            Zb = np.zeros((2 * N, 2 * N))
            Zb[N:, :N] = -K @ Zs
            mult.append(Zb)
    GG = Gs @ Gs.T
    GGbar = np.block([[GG, GG], [GG, GG + K @ Ds @ Ds.T @ K.T]])
    return Abar, mult, GGbar


def lyapunov_operator(Abar: np.ndarray, mult: Sequence[np.ndarray]) -> np.ndarray:
    """𝓚 with vec(Ā P + P Ā' + Σ M P M') = 𝓚 vec(P) (column-major vec)."""
    d = Abar.shape[0]
    I = np.eye(d)
    Kop = np.kron(I, Abar)
    Kop += np.kron(Abar, I)
    for M in mult:
        Kop += np.kron(M, M)
    return Kop


_SYM_INDEX: dict = {}


def _sym_index(d: int):
    """Index maps between vec (column-major, d²) and vech (lower triangle, d(d+1)/2)."""
    if d not in _SYM_INDEX:
        i, j = np.tril_indices(d)
        lower = j * d + i          # vec position of (i, j), i >= j
        upper = i * d + j          # vec position of (j, i)
        _SYM_INDEX[d] = (i, j, lower, upper)
    return _SYM_INDEX[d]


def _solve_folded(F: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """The symmetric X with F vech(X) + vech(Q) = 0 (F: an operator folded onto vech coordinates)."""
    d = Q.shape[0]
    i, j, lower, _ = _sym_index(d)
    x = np.linalg.solve(F, -Q.reshape(-1, order="F")[lower])
    X = np.zeros((d, d))
    X[i, j] = x
    X[j, i] = x
    return X


def folded_operators(Abar: np.ndarray, mult: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """𝓚 and its adjoint 𝓚' folded onto symmetric matrices (vech coordinates), the operators
    of eqs 2.13 and 2.12: the same numbers, bit for bit, as ``_fold(lyapunov_operator(Ā, mult))``
    and ``_fold(lyapunov_operator(Ā, mult).T)``, without forming the d² × d² Kronecker matrix.

    Entry ((i, j), (k, l)) of 𝓚 is 𝒦(ij, kl) = δ_jl Ā_ik + δ_ik Ā_jl + Σ_M M_jl M_ik (the
    terms summed in :func:`lyapunov_operator`'s order), folded as 𝒦(ij, kl) + 𝒦(ij, lk) for
    k ≠ l; only these d(d+1)/2 × d(d+1)/2 entries are computed (a quarter of the Kronecker
    matrix's). The adjoint needs no second build: 𝒦(kl, ji) = 𝒦(lk, ij) term by term, so
    fold(𝓚') = Λ⁻¹ fold(𝓚)' Λ with Λ = diag(1 on the diagonal entries, 2 off it) — scalings
    by powers of two, exact in floating point. The entries are computed by :func:`_folded_loops`,
    compiled by numba (about five times faster at d = 36 than numpy gathers of the same terms).
    """
    d = Abar.shape[0]
    i, j, _, _ = _sym_index(d)
    Ms = np.zeros((len(mult), d, d))
    for k, M in enumerate(mult):
        M = np.asarray(M, dtype=float)
        if M.shape != (d, d):
            raise ValueError(f"mult[{k}] must be a {d}×{d} matrix, as Ā; got shape {M.shape}")
        Ms[k] = M
    F = compiled(_folded_loops)(np.ascontiguousarray(Abar, dtype=float), Ms, i, j)
    lam = np.where(i != j, 2.0, 1.0)
    F_adj = F.T * lam[None, :]
    F_adj /= lam[:, None]
    return F, F_adj


def _folded_loops(A, Ms, i, j):
    """fold(𝓚) entry by entry: rows (i[a], j[a]), columns (k, l) = (i[c], j[c]); each entry's
    terms in :func:`lyapunov_operator`'s order, so the same numbers bit for bit as folding the
    Kronecker matrix. Compiled by numba (:func:`~mjofc.controllers._lqg_passes.compiled`), or
    interpreted (slow beyond a few dozen states) where numba does not import."""
    r = i.shape[0]
    F = np.empty((r, r))
    for a in range(r):
        ia, ja = i[a], j[a]
        for c in range(r):
            k, l = i[c], j[c]
            s = A[ia, k] * (1.0 if ja == l else 0.0)
            s += A[ja, l] * (1.0 if ia == k else 0.0)
            for m in range(Ms.shape[0]):
                s += Ms[m, ja, l] * Ms[m, ia, k]
            if k != l:   # the fold: + 𝒦(ij, lk)
                g = A[ia, l] * (1.0 if ja == k else 0.0)
                g += A[ja, k] * (1.0 if ia == l else 0.0)
                for m in range(Ms.shape[0]):
                    g += Ms[m, ja, k] * Ms[m, ia, l]
                s = s + g
            F[a, c] = s
    return F


def generalized_lyapunov(Abar, mult, Q, *, transpose=False):
    """The symmetric X with Ā X + X Ā' + Σ M X M' + Q = 0 (``transpose``: Ā' X + X Ā +
    Σ M' X M + Q = 0), solved exactly as a linear system on the d(d+1)/2 unknowns of X's lower
    triangle: the Kronecker operator 𝓚 restricted to symmetric matrices (vec X = 𝐃 vech X), a
    dense LU of size 300 for the single-joint arm (d = 24) and 666 for the point mass (d = 36),
    eight times cheaper than the full (d² × d²) system and without the convergence conditions
    of an iteration.
    """
    F, F_adj = folded_operators(Abar, mult)
    return _solve_folded(F_adj if transpose else F, Q)


def mean_square_radius(Abar, mult, *, iters: int = 300, tol: float = 1e-10) -> float:
    """Mean-square stability margin: ρ < 1 iff the closed loop, noise terms included, is
    mean-square stable (iff 𝓚 is Hurwitz).

    For Ā Hurwitz, 𝓚 = 𝓛_Ā + Π with Π(X) = Σ M X M' positive; 𝓚 is Hurwitz iff the spectral
    radius ρ of X ↦ -𝓛_Ā⁻¹(Π(X)) is below 1 (positive-operator theory, e.g. Damm 2004). ρ comes
    from power iteration on PSD matrices, each step one Bartels–Stewart solve, so no (2N)² × (2N)²
    eigenproblem is needed; it stops when two successive ratios agree to ``tol``. Where they do
    not within ``iters`` steps (another eigenvalue of modulus close to ρ, e.g. -ρ, keeps the ratio
    from settling), ρ is computed exactly as the largest eigenvalue modulus of the operator on the
    d(d+1)/2 symmetric unknowns (:func:`_radius_exact`). Returns inf when Ā itself is not
    Hurwitz. Raises ``RuntimeError`` when neither route gives ρ.
    """
    if np.linalg.eigvals(Abar).real.max() >= 0:
        return float("inf")
    if not mult:
        return 0.0
    d = Abar.shape[0]
    X = np.eye(d) / np.sqrt(d)
    rho = 0.0
    for _ in range(iters):
        Y = scipy.linalg.solve_continuous_lyapunov(Abar, -sum(M @ X @ M.T for M in mult))
        Y = (Y + Y.T) / 2
        nrm = np.linalg.norm(Y)
        if nrm == 0:
            return 0.0
        new = float(nrm / np.linalg.norm(X))
        X = Y / nrm
        if abs(new - rho) < tol * max(new, 1e-300):
            return new
        rho = new
    return _radius_exact(Abar, mult, iters)


EXACT_RADIUS_MAX = 5000   # symmetric unknowns d(d+1)/2 up to which the exact eigenproblem is solved


def _fold(Kop: np.ndarray, d: int) -> np.ndarray:
    """The operator vec(X) ↦ Kop vec(X) restricted to symmetric X, on vech coordinates."""
    i, j, lower, upper = _sym_index(d)
    off = i != j
    rows = Kop[lower]
    out = rows[:, lower].copy()             # the lower-triangle equations ...
    out[:, off] += rows[:, upper[off]]      # ... with X_ji = X_ij folded into the columns
    return out


def _radius_exact(Abar, mult, iters: int) -> float:
    """ρ(-𝓛_Ā⁻¹ Π) from the eigenvalues of the dense operator on symmetric matrices."""
    d = Abar.shape[0]
    if d * (d + 1) // 2 > EXACT_RADIUS_MAX:
        raise RuntimeError(f"mean_square_radius: power iteration did not converge in {iters} steps and the "
                           f"exact operator ({d * (d + 1) // 2} symmetric unknowns) is too large to decompose")
    Lop, _ = folded_operators(Abar, [])  # 𝓛_Ā and Π folded, without the d² × d² Kronecker matrices
    Pi, _ = folded_operators(np.zeros_like(Abar), mult)
    try:
        T = -np.linalg.solve(Lop, Pi)
        return float(np.abs(np.linalg.eigvals(T)).max())
    except np.linalg.LinAlgError as exc:
        raise RuntimeError(f"mean_square_radius: power iteration did not converge in {iters} steps and the "
                           f"exact eigenproblem failed ({exc})") from None


def steady_state(sys, K, L, V_blocks, *, check: str = "fast"):
    """(P, S, cost, λ) for gains K, L: eqs 2.13 and 2.12.

    ``check="full"``: λ is the mean-square radius (:func:`mean_square_radius`; the exact
    mean-square stability test) and λ >= 1 raises :class:`NotMeanSquareStable`; ``"fast"`` (inside the
    iteration) refuses a P that is not positive semi-definite or a non-positive cost (a zero cost
    only where V = 0), which a non-stable loop produces (λ = nan then).
    """
    Abar, mult, GGbar = _bars(sys, K, L)
    lam = float("nan")
    if check == "full":
        lam = mean_square_radius(Abar, mult)
        if lam == float("inf"):
            pole = np.linalg.eigvals(Abar)
            pole = pole[np.argmax(pole.real)]
            raise NotMeanSquareStable(
                f"the closed loop is not stable even without its noise: Ā (eq A.2) has the eigenvalue "
                f"{pole:.3g} with real part >= 0")
        if lam >= 1:
            raise NotMeanSquareStable(
                f"the closed loop is not mean-square stable (mean-square radius {lam:.3g} >= 1: the "
                "generalized Lyapunov operator, noise terms included, is not Hurwitz although Ā is): the "
                "multiplicative noise is too large for these gains")
    try:
        F, F_adj = folded_operators(Abar, mult)   # one operator for eq 2.13 and its adjoint, eq 2.12
        P = _solve_folded(F, GGbar)
        V = V_blocks(L)
        S = _solve_folded(F_adj, V)
    except (np.linalg.LinAlgError, ValueError, scipy.linalg.LinAlgError):
        raise NotMeanSquareStable("the generalized Lyapunov equation has no solution for these gains") from None
    cost = float(np.trace(V @ P))
    scale = max(np.abs(P).max(), 1e-300)
    if (not np.isfinite(cost) or cost < 0 or (cost == 0 and V.any())
            or np.linalg.eigvalsh(P).min() < -1e-8 * scale):
        raise NotMeanSquareStable("the gains give no positive semi-definite steady state (not mean-square stable)")
    return P, S, cost, lam
