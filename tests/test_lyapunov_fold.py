"""The generalized Lyapunov operator folded onto symmetric matrices (Li et al. 2018, eqs 2.12–2.13):
the direct construction against the Kronecker matrix it replaces, and against scipy's Lyapunov
solver where there is no multiplicative noise."""

import numpy as np
import pytest
import scipy.linalg

from mjofc.controllers.infinite_horizon import generalized_lyapunov, lyapunov_operator
from mjofc.controllers.infinite_horizon import operators
from mjofc.controllers.infinite_horizon.operators import _fold, folded_operators


@pytest.mark.parametrize("n_mult", [0, 3])
@pytest.mark.parametrize("route", ["compiled", "interpreted"])
@pytest.mark.parametrize("d", [1, 2, 5, 12])
def test_folded_operators_equal_the_folded_kronecker_matrix_bit_for_bit(d, route, n_mult, monkeypatch):
    """Both routes: the loops compiled by numba (the default) and interpreted (without numba)."""
    if route == "interpreted":
        monkeypatch.setattr(operators, "compiled", lambda fn: fn)
    else:
        assert operators.compiled(operators._folded_loops) is not operators._folded_loops  # numba is a dependency
    rng = np.random.default_rng(d)
    A = rng.standard_normal((d, d))
    A[rng.random((d, d)) < 0.4] = 0.0
    mult = [rng.standard_normal((d, d)) for _ in range(3)]
    mult[0][:, : d // 2] = 0.0
    mult[1] = np.asfortranarray(mult[1])          # any memory layout
    mult = mult[:n_mult]
    F, F_adj = folded_operators(A, mult)
    Kop = lyapunov_operator(A, mult)
    assert np.array_equal(F, _fold(Kop, d))
    assert np.array_equal(F_adj, _fold(Kop.T, d))


def test_a_noise_matrix_of_the_wrong_shape_is_named():
    with pytest.raises(ValueError, match=r"mult\[1\] must be a 3×3 matrix, as Ā; got shape \(3,\)"):
        folded_operators(np.eye(3), [np.eye(3), np.ones(3)])


def test_generalized_lyapunov_solves_its_equation_and_its_adjoint():
    rng = np.random.default_rng(3)
    d = 6
    A = rng.standard_normal((d, d)) - 4 * np.eye(d)
    mult = [0.3 * rng.standard_normal((d, d)) for _ in range(2)]
    Q = rng.standard_normal((d, d))
    Q = Q @ Q.T
    X = generalized_lyapunov(A, mult, Q)
    res = A @ X + X @ A.T + sum(M @ X @ M.T for M in mult) + Q
    assert np.abs(res).max() < 1e-10 * np.abs(Q).max()
    Y = generalized_lyapunov(A, mult, Q, transpose=True)
    res = A.T @ Y + Y @ A + sum(M.T @ Y @ M for M in mult) + Q
    assert np.abs(res).max() < 1e-10 * np.abs(Q).max()
    # without multiplicative noise: scipy's Bartels–Stewart solver, an independent route
    X0 = generalized_lyapunov(A, [], Q)
    assert np.allclose(X0, scipy.linalg.solve_continuous_lyapunov(A, -Q), rtol=1e-10, atol=1e-12)
