"""Finite-horizon LQG with signal-dependent noise (Todorov 2005; Todorov & Jordan 2002 Suppl. §1).

Model, discrete time, t = 1..N (N time points, N-1 controls)::

    x[t+1]    = A x[t] + B u[t] + sum_i eps_i C_i u[t] + xi[t]          control-dependent noise
    y[t]      = H x[t] + sum_j epsd_j D_j x[t] + omega[t]               state-dependent sensor noise
    xhat[t+1] = A xhat[t] + B u[t] + K[t] (y[t] - H xhat[t]) + eta[t]   predictor-form filter
    u[t]      = -L[t] xhat[t]
    x[1] ~ N(x1, S1),  xhat[1] = x1
    cost      = sum_{t<N} (x'Q[t]x + u'Ru) + x[N]'Q[N]x[N]

``eps_i``, ``epsd_j`` are scalar N(0, 1); ``xi ~ N(0, process_cov)``, ``omega ~ N(0, sensor_cov)``,
``eta ~ N(0, internal_cov)``. ``C_i`` is n×m (T&J's via-point task: C_1 = B·σu·I,
C_2 = B·[0 σu; -σu 0]); ``D_j`` is p×n.

The solver alternates the two passes of T&J Suppl. eqs 2–3 (Todorov 2005, eqs 5.2–5.4 and
4.2–4.4), exactly as Todorov's published ``kalman_lqg.m``:

* forward pass (eq 2), for the current L: the filter gain ::

      K[t] = A Σe H' (H Σe H' + Ω_ω + Σ_j D_j (Σe + Σx̂ + Σx̂e + Σx̂e') D_j')^+

  with the error covariance Σe, the non-centred second moment of the estimate Σx̂ and their
  cross moment Σx̂e propagated forward;
* backward pass (eq 3), for the new K: ::

      L[t] = (R + B'Sx B + Σ_i C_i'(Sx + Se) C_i)^{-1} B' Sx A
      Sx  <- Q[t] + A'Sx (A - B L[t]) + Σ_j D_j' K[t]' Se K[t] D_j
      Se  <- A'Sx B L[t] + (A - K[t]H)' Se (A - K[t]H)

The passes are two kernels (:mod:`mjofc.controllers._lqg_passes`) that numba compiles when it is
installed (``backend="numba"``, the default); ``backend="numpy"`` interprets the same source.

The cost-to-go ``v(x, e) = x'Sx x + e'Se e + s`` of the backward pass is *exact* for the pair
(K, L) it returns: with ``u = -L(x - e)`` the x–e cross terms cancel because
``(R + B'SxB + ΣC'(Sx+Se)C) L = B'Sx A``. So ``expected_cost = x1'Sx x1 + tr((Sx + Se) S1) + s``
is the number a Monte Carlo average of the cost converges to (checked in the tests against an
independent moment propagation, :func:`mjofc.controllers.linear_sim.moments`).

Array conventions: time is the leading axis of every time-varying array: ``Q`` (N, n, n),
``L`` (N-1, m, n), ``K`` (N-1, n, p), ``x_mean`` (N, n). Batched simulation results add a
leading trials axis: (trials, time, ...).

Time-varying dynamics: ``A`` may be a stack (N-1, n, n), ``A[t]`` taking x[t] to x[t+1] — a
nonlinear plant linearized along a nominal path (:func:`mjofc.models.lqg_model.along_path`;
the iterative LQG of Todorov & Li 2005 without its line search). Both passes above then read
A[t] at step t; with all A[t] equal the solution is the stationary one.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ._lqg_passes import BACKENDS, passes
from ._threads import one_blas_thread
from ._checks import (as_array, check_psd, check_shape, check_symmetric, cov_or_zero, positive_float,
                      stack_noise)

__all__ = [
    "ConvergenceError",
    "LQGProblem",
    "LinearPolicy",
    "FiniteHorizonPolicy",
    "StepMatrices",
    "make_problem",
    "solve_finite_horizon",
    "forward_pass",
    "backward_pass",
    "mean_commands",
]


class ConvergenceError(RuntimeError):
    """The iteration stopped at ``max_iter`` without meeting its tolerance.

    The last iterate is attached as ``.policy`` for inspection; do not use it as if optimal.
    """

    def __init__(self, message: str, policy=None):
        super().__init__(message)
        self.policy = policy


class StepMatrices:
    """A (n, n) or (N-1, n, n), B (n, m) or (N-1, n, m), C (k, n, m) or (N-1, k, n, m) read step by
    step: :class:`LQGProblem` and :class:`~mjofc.models.lqg_model.LQGModel`."""

    n = property(lambda self: self.A.shape[-1])
    m = property(lambda self: self.B.shape[-1])

    @property
    def time_varying(self) -> bool:
        """Whether A (or B) is a stack over steps, A[t] (N-1, n, n) (B[t] (N-1, n, m))."""
        return self.A.ndim == 3 or self.B.ndim == 3

    def A_at(self, t: int) -> np.ndarray:
        """A[t], the dynamics from step t to t + 1 (the one A where it does not vary)."""
        return self.A[t] if self.A.ndim == 3 else self.A

    def B_at(self, t: int) -> np.ndarray:
        """B[t], the command gain from step t to t + 1 (the one B where it does not vary)."""
        return self.B[t] if self.B.ndim == 3 else self.B

    def C_at(self, t: int) -> np.ndarray:
        """The control-dependent noise matrices (k, n, m) of step t."""
        return self.C[t] if self.C.ndim == 4 else self.C


@dataclass(frozen=True, eq=False)
class LQGProblem(StepMatrices):
    """A validated finite-horizon LQG problem (all arrays float, shapes checked).

    A (n, n) or time-varying (N-1, n, n), B (n, m) or time-varying (N-1, n, m), H (p, n),
    C (k, n, m) or time-varying (N-1, k, n, m), D (q, p, n), process_cov (n, n), sensor_cov
    (p, p), internal_cov (n, n), Q (N, n, n), R (m, m), x1 (n,), S1 (n, n).

    A time-varying B (a plant whose command gain changes along a path, e.g. MuJoCo's muscle
    activation, whose time constant depends on the excitation and the activation) comes with
    its control-dependent noise C[t]; the recursions are those of the stationary problem with
    A, B, C taken at step t (Todorov 2005, eqs 4.2–4.4 and 5.2–5.4 hold step by step).
    """

    A: np.ndarray
    B: np.ndarray
    H: np.ndarray
    C: np.ndarray
    D: np.ndarray
    process_cov: np.ndarray
    sensor_cov: np.ndarray
    internal_cov: np.ndarray
    Q: np.ndarray
    R: np.ndarray
    x1: np.ndarray
    S1: np.ndarray

    @property
    def p(self) -> int:
        return self.H.shape[0]

    @property
    def N(self) -> int:
        return self.Q.shape[0]


def make_problem(A, B, H, Q, R, x1, S1, *, C=(), D=(), process_cov=None, sensor_cov=None,
                 internal_cov=None) -> LQGProblem:
    """Validate the inputs of the generalized LQG problem once; return an :class:`LQGProblem`.

    Raises ``ValueError`` naming the argument for wrong shapes (n = 0 or m = 0 included),
    non-finite values, Q or R not symmetric, Q not PSD, R not positive definite, covariances not
    PSD, and N < 2; ``TypeError`` for complex arrays.
    """
    A = as_array("A", A, ndim=(2, 3))
    n = A.shape[-1]
    check_shape("A", A, A.shape[:-2] + (n, n), "square: state dimension n (or a stack (N-1, n, n))")
    if n == 0:
        raise ValueError("A must be n × n with n >= 1 states; got shape (0, 0)")
    B = as_array("B", B, ndim=(1, 2, 3))
    if B.ndim == 1:
        B = B[:, None]
    check_shape("B", B, B.shape[:-2] + (n, None), "n × m (or a stack (N-1, n, m))")
    m = B.shape[-1]
    if m == 0:
        raise ValueError(f"B must be n × m with m >= 1 controls; got shape {B.shape}")
    H = as_array("H", H, ndim=(1, 2))
    if H.ndim == 1:
        H = H[None, :]
    check_shape("H", H, (None, n), "p × n")
    p = H.shape[0]
    Q = as_array("Q", Q, ndim=3)
    if Q.shape[0] < 2:
        raise ValueError(
            f"Q must hold N >= 2 time points (N-1 controls and a terminal cost); got N = {Q.shape[0]}"
        )
    check_shape("Q", Q, (None, n, n), "(N, n, n) with Q[N-1] the terminal cost")
    if A.ndim == 3 and A.shape[0] != Q.shape[0] - 1:
        raise ValueError(f"a time-varying A must hold one matrix per step, (N-1, n, n) = "
                         f"{(Q.shape[0] - 1, n, n)} for the N = {Q.shape[0]} of Q; got {A.shape}")
    if B.ndim == 3 and B.shape[0] != Q.shape[0] - 1:
        raise ValueError(f"a time-varying B must hold one matrix per step, (N-1, n, m) = "
                         f"{(Q.shape[0] - 1, n, m)} for the N = {Q.shape[0]} of Q; got {B.shape}")
    check_psd("Q", Q)
    R = as_array("R", R, ndim=(0, 2))
    if R.ndim == 0:
        R = R * np.eye(m)
    check_shape("R", R, (m, m), "m × m effort weights")
    check_symmetric("R", R)
    check_psd("R", R, strict=True)
    x1 = as_array("x1", x1, ndim=(1, 2))
    if x1.ndim == 2 and x1.shape not in ((n, 1), (1, n)):
        raise ValueError(f"x1 must have shape (n,) = ({n},) (or ({n}, 1) / (1, {n})): the initial mean "
                         f"state; got {x1.shape}")
    x1 = x1.reshape(-1)
    check_shape("x1", x1, (n,), "initial mean state")
    S1 = as_array("S1", S1, ndim=2)
    check_shape("S1", S1, (n, n), "initial state covariance")
    check_psd("S1", S1)
    if isinstance(C, np.ndarray) and C.ndim == 4:  # time-varying: (N-1, k, n, m)
        Cs = as_array("C", C)
        check_shape("C", Cs, (Q.shape[0] - 1, None, n, m), "a stack (N-1, k, n, m) of the steps' C_i")
    else:
        Cs = stack_noise("C", C, (n, m))
    Ds = stack_noise("D", D, (p, n))
    return LQGProblem(
        A=A, B=B, H=H, C=Cs, D=Ds,
        process_cov=cov_or_zero("process_cov", process_cov, n),
        sensor_cov=cov_or_zero("sensor_cov", sensor_cov, p),
        internal_cov=cov_or_zero("internal_cov", internal_cov, n),
        Q=(Q + np.swapaxes(Q, 1, 2)) / 2, R=(R + R.T) / 2, x1=x1, S1=(S1 + S1.T) / 2,
    )


@dataclass(frozen=True, eq=False)
class LinearPolicy:
    """A time-varying linear feedback policy with its filter.

    ``u[t] = -L[t] xhat[t] + l[t]``;  ``xhat[t+1] = A xhat + B u + K[t](y - H xhat)``.
    L (N-1, m, n), K (N-1, n, p), l (N-1, m) feedforward (zero for the LQG optimum).
    ``problem`` is the model the policy was built for (its A, B, H form the internal model).
    """

    L: np.ndarray
    K: np.ndarray
    problem: LQGProblem
    l: np.ndarray = field(default=None)

    def __post_init__(self):
        """Check L, K, l against each other and the problem: (N-1, m, n), (N-1, n, p), (N-1, m)."""
        pr = self.problem
        if not isinstance(pr, LQGProblem):
            raise TypeError(f"problem must be an LQGProblem (from make_problem); got {type(pr).__name__}")
        N, n, m, p = pr.N, pr.n, pr.m, pr.p
        for name, shape, meaning in (("L", (N - 1, m, n), "(N-1, m, n) control gains"),
                                     ("K", (N - 1, n, p), "(N-1, n, p) filter gains"),
                                     ("l", (N - 1, m), "(N-1, m) feedforward")):
            value = getattr(self, name)
            if name == "l" and value is None:
                object.__setattr__(self, "l", np.zeros((N - 1, m)))
                continue
            arr = as_array(name, value, copy=False)
            check_shape(name, arr, shape, f"{meaning} for the problem's N = {N}, n = {n}, m = {m}, p = {p}")
            object.__setattr__(self, name, arr)

    @property
    def N(self) -> int:
        return self.L.shape[0] + 1


@dataclass(frozen=True, eq=False)
class FiniteHorizonPolicy(LinearPolicy):
    """Result of :func:`solve_finite_horizon`.

    cost_history: exact expected total cost after each iteration; expected_cost: the last;
    x_mean (N, n): the noise-free mean path; iterations: forward+backward passes done.
    """

    cost_history: np.ndarray = None
    expected_cost: float = float("nan")
    x_mean: np.ndarray = None
    iterations: int = 0
    converged: bool = True


def _kernel_arrays(problem: LQGProblem) -> tuple:
    """The problem's matrices, float64 and C-contiguous, A as a stack (T, n, n) (T = 1 when
    stationary), B and C as the problem holds them: A, B, H, C, D, Ω_ξ, Ω_ω, Ω_η, Q, R, x1, S1."""
    A = problem.A if problem.A.ndim == 3 else problem.A[None]
    return tuple(np.ascontiguousarray(a, dtype=float) for a in (
        A, problem.B, problem.H, problem.C, problem.D, problem.process_cov, problem.sensor_cov,
        problem.internal_cov, problem.Q, problem.R, problem.x1, problem.S1))


def _pass_arrays(problem: LQGProblem) -> tuple:
    """The matrices as the compiled passes take them (one signature): those of
    :func:`_kernel_arrays` with B (T, n, m) and C (T, k, n, m) stacks too."""
    arrays = list(_kernel_arrays(problem))
    if problem.B.ndim == 2:
        arrays[1] = arrays[1][None]
    if problem.C.ndim == 3:
        arrays[3] = arrays[3][None]
    return tuple(arrays)


def _gains(problem, name: str, value) -> np.ndarray:
    """Gains L or K checked against the problem (the compiled kernels do not check bounds)."""
    if not isinstance(problem, LQGProblem):
        raise TypeError(f"problem must be an LQGProblem (from make_problem); got {type(problem).__name__}")
    N, n, m, p = problem.N, problem.n, problem.m, problem.p
    shape = (N - 1, m, n) if name == "L" else (N - 1, n, p)
    arr = as_array(name, value, copy=False)
    check_shape(name, arr, shape, f"gains for the problem's N = {problem.N}, n = {problem.n}, "
                f"m = {problem.m}, p = {problem.p}")
    return np.ascontiguousarray(arr, dtype=float)


def forward_pass(problem: LQGProblem, L: np.ndarray, *, backend: str = "auto") -> np.ndarray:
    """The filter gains K (N-1, n, p) optimal for control gains L (T&J Suppl. eq 2).

    ``backend``: ``"numba"`` (compiled), ``"numpy"`` (the same kernel interpreted) or
    ``"auto"`` (numba when it imports); see :mod:`mjofc.controllers._lqg_passes`."""
    forward, _ = passes(backend)
    L = _gains(problem, "L", L)
    arrays = _pass_arrays(problem)
    return forward(*arrays[:8], *arrays[10:], L)


def backward_pass(problem: LQGProblem, K: np.ndarray, *, backend: str = "auto") -> tuple[np.ndarray, float]:
    """The control gains L (N-1, m, n) optimal for filter gains K, and the exact expected cost
    of the pair (K, L) (T&J Suppl. eq 3). ``backend`` as in :func:`forward_pass`."""
    _, backward = passes(backend)
    K = _gains(problem, "K", K)
    L, cost = backward(*_pass_arrays(problem), K)
    return L, float(cost)


def mean_path(problem: LQGProblem, L: np.ndarray, l: np.ndarray | None = None) -> np.ndarray:
    """The noise-free mean path x_mean (N, n) under u = -L xhat + l (E[e] = 0 so xhat = x)."""
    N = problem.N
    x = np.zeros((N, problem.n))
    x[0] = problem.x1
    for k in range(N - 1):
        u = -L[k] @ x[k] + (0.0 if l is None else l[k])
        x[k + 1] = problem.A_at(k) @ x[k] + problem.B_at(k) @ u
    return x


def mean_commands(policy: "FiniteHorizonPolicy") -> np.ndarray:
    """The noise-free commands (N-1, m) on a policy's mean path: u[t] = -L[t] x_mean[t] + l[t]
    (the nominal commands of a linearization along the path)."""
    return -np.einsum("tmn,tn->tm", policy.L, policy.x_mean[:-1]) + policy.l


def _last_change(history: list[float]) -> float:
    if len(history) < 2:
        return float("nan")
    return abs(history[-1] - history[-2]) / max(abs(history[-1]), 1e-300)


def _rel_change(new: np.ndarray, old: np.ndarray) -> float:
    scale = max(float(np.linalg.norm(new)), float(np.linalg.norm(old)), 1e-300)
    return float(np.linalg.norm(new - old)) / scale


def solve_finite_horizon(A, B=None, H=None, Q=None, R=None, x1=None, S1=None, *, C=(), D=(), process_cov=None,
                         sensor_cov=None, internal_cov=None, max_iter=500, rtol=1e-12, init="kalman",
                         on_max_iter="raise", backend="auto") -> FiniteHorizonPolicy:
    """Optimal filter gains K and control gains L for the generalized LQG problem, given as the
    matrices or as one :class:`LQGProblem` (``solve_finite_horizon(problem)``, e.g. of
    :meth:`mjofc.models.lqg_model.LQGModel.problem`; the same numbers as its matrices).

    Implements the iteration of Todorov & Jordan 2002 Suppl. eqs 2–3 (Todorov 2005), as in
    Todorov's ``kalman_lqg.m``: each iteration is a forward (filter) pass with the previous L,
    then a backward (control) pass with the new K. ``init="kalman"`` starts from L = 0 (the
    first K is the Kalman filter of the uncontrolled system); ``init="open_loop"`` starts from
    K = 0 (the first L is the optimal open-loop law).

    Convergence: the relative change of the exact expected cost between iterations is below
    ``rtol`` *and* the relative change (Frobenius norm) of both L and K is below ``100 * rtol``.
    The gain criterion matters because the cost is stationary at the optimum: its change is of
    the order of the square of the gains' change, so a cost criterion alone would stop with gains
    accurate only to about sqrt(rtol). Without multiplicative noise (C = D = ()) K does not
    depend on L and the ``init="kalman"`` iteration converges in one pass, which is returned.

    Arguments (n states, m controls, p sensors, N time points): A (n, n) or time-varying
    (N-1, n, n), B (n, m) or time-varying (N-1, n, m), H (p, n),
    Q (N, n, n) with Q[N-1] the terminal cost, R (m, m) positive definite, x1 (n,),
    S1 (n, n); C: sequence of n×m (or, with a time-varying B, an array (N-1, k, n, m)), D:
    sequence of p×n; covariances (n, n), (p, p), (n, n).

    ``backend``: ``"auto"`` (the passes compiled by numba when it imports, else interpreted),
    ``"numba"`` or ``"numpy"`` (the same kernels interpreted: the same numbers, slower on small
    problems; no compilation).

    Returns a :class:`FiniteHorizonPolicy` with L (N-1, m, n), K (N-1, n, p), cost_history,
    expected_cost, x_mean (N, n), iterations. Raises :class:`ConvergenceError` when
    ``max_iter`` is reached first (``on_max_iter="return"`` returns the last iterate, flagged
    ``converged=False``).
    """
    if init not in ("kalman", "open_loop"):
        raise ValueError(f"init must be 'kalman' or 'open_loop'; got {init!r}")
    if on_max_iter not in ("raise", "return"):
        raise ValueError(f"on_max_iter must be 'raise' or 'return'; got {on_max_iter!r}")
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {', '.join(map(repr, BACKENDS))}; got {backend!r}")
    if not (isinstance(max_iter, (int, np.integer)) and max_iter >= 1):
        raise ValueError(f"max_iter must be a positive integer; got {max_iter!r}")
    rtol = positive_float("rtol", rtol)
    rest = dict(B=B, H=H, Q=Q, R=R, x1=x1, S1=S1, process_cov=process_cov, sensor_cov=sensor_cov, internal_cov=internal_cov)
    if isinstance(A, LQGProblem):  # its own matrices, validated again at this boundary
        extra = [k for k, v in rest.items() if v is not None] + [k for k, v in (("C", C), ("D", D)) if len(v)]
        if extra:
            raise TypeError(f"solve_finite_horizon(problem) takes every matrix from the problem; got {', '.join(extra)} too")
        A, C, D, rest = A.A, A.C, A.D, {k: getattr(A, k) for k in rest}
    elif any(rest[k] is None for k in ("B", "H", "Q", "R", "x1", "S1")):
        raise TypeError("solve_finite_horizon needs an LQGProblem or the matrices A, B, H, Q, R, x1, S1")
    problem = make_problem(A, C=C, D=D, **rest)
    with one_blas_thread():  # (n × n) products with n ~ 10–60: one BLAS thread is fastest
        return _iterate(problem, max_iter=int(max_iter), rtol=float(rtol), init=init,
                        on_max_iter=on_max_iter, backend=backend)


def _iterate(problem: LQGProblem, *, max_iter: int, rtol: float, init: str, on_max_iter: str,
             backend: str):
    N, n, m, p = problem.N, problem.n, problem.m, problem.p
    forward, backward = passes(backend)
    arrays = _pass_arrays(problem)
    L = np.zeros((N - 1, m, n))
    K = np.zeros((N - 1, n, p))
    additive_only = problem.C.shape[0] == 0 and problem.D.shape[0] == 0
    history: list[float] = []
    converged = False
    for it in range(1, max_iter + 1):
        K_new = forward(*arrays[:8], *arrays[10:], L)
        if it == 1 and init == "open_loop":
            K_new = np.zeros_like(K_new)
        L_new, cost = backward(*arrays, K_new)
        cost = float(cost)
        if not np.isfinite(cost):
            raise FloatingPointError(
                f"expected cost became non-finite at iteration {it}; check that the problem is "
                "well scaled (Q, R, noise magnitudes) and that R is positive definite"
            )
        history.append(cost)
        dK, dL = _rel_change(K_new, K), _rel_change(L_new, L)
        K, L = K_new, L_new
        if it == 1 and additive_only and init == "kalman":
            converged = True
            break
        if it > 1:
            dc = abs(history[-1] - history[-2]) / max(abs(history[-1]), 1e-300)
            if dc < rtol and dK < 100 * rtol and dL < 100 * rtol:
                converged = True
                break
    policy = FiniteHorizonPolicy(
        L=L, K=K, problem=problem, cost_history=np.array(history),
        expected_cost=history[-1], x_mean=mean_path(problem, L), iterations=len(history),
        converged=converged,
    )
    if not converged and on_max_iter == "raise":
        raise ConvergenceError(
            f"solve_finite_horizon stopped at max_iter={max_iter} without meeting rtol={rtol:g}; "
            f"last relative cost change {_last_change(history):.3g}. "
            "Raise max_iter, loosen rtol, or pass on_max_iter='return' to inspect the iterate.",
            policy,
        )
    return policy
