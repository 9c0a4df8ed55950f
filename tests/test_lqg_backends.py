"""The two backends of the finite-horizon solver's passes (numba-compiled and interpreted)
against each other, against the expected costs of the benchmark problems and against the
transcription of Todorov's kalman_lqg.m.

The expected costs and iteration counts below are those the solver gave before its passes were
rewritten as kernels (the straightforward transcription of T&J Suppl. eqs 2–3), on the
problems of scripts/bench_solver.py.
"""

import numpy as np
import pytest

from mjofc.controllers import _lqg_passes
from mjofc.controllers.lqg import backward_pass, forward_pass, make_problem, solve_finite_horizon
from mjofc.scripts.bench_solver import full_problem, random_problem, via_point_problem

from reference_kalman_lqg import kalman_lqg

BACKENDS = ["numpy"] + (["numba"] if _lqg_passes.numba_available() else [])
needs_numba = pytest.mark.skipif(not _lqg_passes.numba_available(), reason="numba not installed")

# (problem, iterations, expected cost)
EXPECTED = {
    "via": (via_point_problem, 8, 0.0019069620362904868),
    "full": (full_problem, 97, 0.18471270458026906),
}


def solve(pr, **kw):
    return solve_finite_horizon(pr.A, pr.B, pr.H, pr.Q, pr.R, pr.x1, pr.S1, C=pr.C, D=pr.D,
                                process_cov=pr.process_cov, sensor_cov=pr.sensor_cov,
                                internal_cov=pr.internal_cov, **kw)


def rel(a, b):
    return np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300)


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_expected_iterations_and_costs(name, backend):
    build, iterations, cost = EXPECTED[name]
    pol = solve(build(), backend=backend)
    assert pol.converged and pol.iterations == iterations
    assert pol.expected_cost == pytest.approx(cost, rel=1e-12, abs=0)


@needs_numba
def test_expected_cost_of_the_telescopic_size_problem():
    pol = solve(random_problem(), backend="numba")
    assert pol.iterations == 11
    assert pol.expected_cost == pytest.approx(0.024881934266555578, rel=1e-12, abs=0)


def tv_problem(seed=0, n=5, m=2, p=3, N=15):
    """Time-varying A, control- and state-dependent noise, internal noise."""
    rng = np.random.default_rng(seed)
    A0 = np.eye(n) + 0.1 * rng.standard_normal((n, n))
    W = 0.05 * rng.standard_normal((n, n))
    A = np.stack([A0 + np.sin(0.3 * t) * W for t in range(N - 1)])
    B = rng.standard_normal((n, m))
    H = rng.standard_normal((p, n))
    Q = np.zeros((N, n, n))
    E = rng.standard_normal((n, n))
    Q[-1] = E.T @ E
    Q[N // 2] = 0.3 * np.eye(n)
    return make_problem(A, B, H, Q, 0.1 * np.eye(m), rng.standard_normal(n), 0.05 * np.eye(n),
                        C=[B @ (0.3 * rng.standard_normal((m, m))) for _ in range(2)],
                        D=[0.2 * rng.standard_normal((p, n))], sensor_cov=0.09 * np.eye(p),
                        process_cov=1e-3 * np.eye(n), internal_cov=1e-4 * np.eye(n))


@needs_numba
@pytest.mark.parametrize("init", ["kalman", "open_loop"])
@pytest.mark.parametrize("build", [via_point_problem, full_problem, tv_problem,
                                   lambda: random_problem(n=8, m=3, p=10, N=20)])
def test_compiled_and_interpreted_passes_agree(build, init):
    """The same kernels, compiled or not: the same iterations, gains and costs (bitwise on this
    machine's BLAS; 1e-13 allows for differently built BLAS libraries under numpy and scipy)."""
    pr = build()
    a, b = solve(pr, backend="numba", init=init), solve(pr, backend="numpy", init=init)
    assert a.iterations == b.iterations
    assert rel(a.L, b.L) < 1e-13 and rel(a.K, b.K) < 1e-13
    assert np.allclose(a.cost_history, b.cost_history, rtol=1e-13, atol=0)


@pytest.mark.parametrize("backend", BACKENDS)
def test_full_problem_agrees_with_kalman_lqg_transcription(backend):
    """Problem (b) against the literal transcription run for the same number of iterations
    (its own stopping rule, |Δcost| < 1e-15, stops this slow iteration at 74 with gains still
    moving at 1e-7): the same gains and the same cost after every iteration."""
    pr = full_problem()
    pol = solve(pr, backend=backend)
    Cm = [np.linalg.lstsq(pr.B, C, rcond=None)[0] for C in pr.C]  # C_i = B Cm_i
    assert max(rel(pr.B @ c, C) for c, C in zip(Cm, pr.C)) < 1e-12
    root = np.linalg.cholesky
    K, L, cost = kalman_lqg(pr.A, pr.B, Cm, root(pr.process_cov), pr.H, list(pr.D), root(pr.sensor_cov),
                            np.zeros((pr.n, pr.n)), pr.Q, pr.R, pr.x1, pr.S1, MaxIter=pol.iterations, Eps=0.0)
    assert len(cost) == pol.iterations
    assert rel(pol.K, K) < 1e-10 and rel(pol.L, L) < 1e-10
    assert np.allclose(pol.cost_history, cost, rtol=1e-12, atol=0)


@pytest.mark.parametrize("backend", BACKENDS)
def test_singular_innovation_covariance_takes_the_pseudo_inverse(backend):
    """S1 = 0 and no sensory noise: S = 0 at the first step, K[0] = 0 (kalman_lqg's pinv)."""
    rng = np.random.default_rng(3)
    n, m, p, N = 4, 2, 2, 12
    A = np.eye(n) + 0.1 * rng.standard_normal((n, n))
    B, H = rng.standard_normal((n, m)), rng.standard_normal((p, n))
    Q = np.zeros((N, n, n))
    Q[-1] = np.eye(n)
    Cm = [0.3 * rng.standard_normal((m, m))]
    G0 = 0.1 * np.eye(n)
    pol = solve_finite_horizon(A, B, H, Q, 0.1 * np.eye(m), rng.standard_normal(n), np.zeros((n, n)),
                               C=[B @ c for c in Cm], process_cov=G0 @ G0.T, backend=backend)
    K, L, cost = kalman_lqg(A, B, Cm, G0, H, [], np.zeros((p, p)), np.zeros((n, n)), Q,
                            0.1 * np.eye(m), pol.problem.x1, np.zeros((n, n)))
    assert np.all(pol.K[0] == 0)
    assert rel(pol.K, K) < 1e-8 and rel(pol.L, L) < 1e-8
    assert abs(pol.expected_cost - cost[-1]) / cost[-1] < 1e-10


def test_the_passes_check_their_gains_and_the_backend_name():
    pr = via_point_problem(N=6)
    with pytest.raises(ValueError, match="L"):
        forward_pass(pr, np.zeros((5, 2, 9)))
    with pytest.raises(ValueError, match="K"):
        backward_pass(pr, np.zeros((4, 10, 6)))
    with pytest.raises(TypeError, match="LQGProblem"):
        forward_pass("problem", np.zeros((5, 2, 10)))
    with pytest.raises(ValueError, match="backend"):
        solve(pr, backend="fortran")
    with pytest.raises(ValueError, match="backend"):
        forward_pass(pr, np.zeros((5, 2, 10)), backend="c")


def test_auto_falls_back_to_the_interpreted_kernels_without_numba(monkeypatch):
    monkeypatch.setattr(_lqg_passes, "numba_available", lambda: False)
    assert _lqg_passes.passes("auto") == (_lqg_passes.forward_kernel, _lqg_passes.backward_kernel)
    pr = via_point_problem(N=10)
    K = forward_pass(pr, np.zeros((9, 2, 10)))
    L, cost = backward_pass(pr, K)
    assert solve(pr).expected_cost == pytest.approx(solve(pr, backend="numpy").expected_cost, rel=0, abs=0)
    assert np.isfinite(cost) and L.shape == (9, 2, 10)


class _Counting(np.ndarray):
    """An array whose 2-D products add their 2abc floating-point operations to ``flops``."""

    flops = [0.0]

    def __matmul__(self, other):
        a, b = np.asarray(self), np.asarray(other)
        if a.ndim == 2 and b.ndim == 2:
            _Counting.flops[0] += 2.0 * a.shape[0] * a.shape[1] * b.shape[1]
        return np.matmul(a, b).view(_Counting)

    def __rmatmul__(self, other):
        return _Counting.__matmul__(np.asarray(other).view(_Counting), self)


def _additive_only():
    """The full problem's size without control- or state-dependent noise (C and D empty)."""
    pr = full_problem()
    return make_problem(pr.A, pr.B, pr.H, pr.Q, pr.R, pr.x1, pr.S1, process_cov=pr.process_cov,
                        sensor_cov=pr.sensor_cov)


@pytest.mark.parametrize("build", [via_point_problem, full_problem, random_problem, _additive_only])
def test_bench_solver_flop_count_is_the_kernels_products(build):
    """The benchmark's arithmetic rate rests on ``pass_flops``: it must count the products the
    interpreted kernels perform (counted here on arrays that tally each product), plus the
    Cholesky and LU solves' standard counts."""
    from mjofc.controllers.lqg import _pass_arrays
    from mjofc.scripts.bench_solver import pass_flops

    pr = build()
    arrays = [np.ascontiguousarray(a).view(_Counting) if isinstance(a, np.ndarray) and a.ndim >= 2 else a
              for a in _pass_arrays(pr)]
    T, n, m, p = pr.N - 1, pr.n, pr.m, pr.p
    _Counting.flops[0] = 0.0
    K = _lqg_passes.forward_kernel(*arrays[:8], *arrays[10:], np.zeros((T, m, n)).view(_Counting))
    _lqg_passes.backward_kernel(*arrays, np.asarray(K).view(_Counting))
    solves = T * (p**3 / 3 + 2 * p * p * n + 2 * m**3 / 3 + 2 * m * m * n)
    # the one product the tally misses: the backward pass's first D_j' Se D_j, with Se a plain zero array
    missed = 4.0 * n**3 * pr.D.shape[0]
    assert _Counting.flops[0] + solves + missed == pytest.approx(pass_flops(pr), rel=1e-12)
