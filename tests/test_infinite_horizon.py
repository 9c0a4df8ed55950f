"""Infinite-horizon OFC (Li et al. 2018) against independent routes: scipy's continuous Riccati
solvers, the Phillis (1985) equations, local optimality of the exact cost, and Euler–Maruyama."""

import sys
import warnings

import numpy as np
import pytest
import scipy.linalg

from mjofc.controllers.infinite_horizon import (NotMeanSquareStable, mean_square_radius, _bars,
                                                lyapunov_operator, simulate_sde, solve_infinite_horizon,
                                                augment)


def single_joint(Z_scale=1.0, Y_scale=1.0):
    """Li et al. 2018 appendix, eqs A.12–A.14 and the printed noise and cost matrices."""
    I_, b, ta, te = 0.25, 0.2, 0.03, 0.04
    a1 = b / (ta * te * I_)
    a2 = 1 / (ta * te) + (1 / ta + 1 / te) * b / I_
    a3 = b / I_ + 1 / ta + 1 / te
    A = np.array([[0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1], [0, -a1, -a2, -a3]])
    B = np.array([[0], [0], [0], [1 / (ta * te * I_)]])
    C = np.hstack([np.eye(3), np.zeros((3, 1))])
    Z1 = np.hstack([np.diag([0.03, 0.06, 0.3]), np.zeros((3, 1))]) / 2.5 * Z_scale
    D1 = np.diag([0.0005, 0.005, 0.025]) / 2.5
    kw = dict(C=[C, C], D=[D1, 2.5 * D1], Z=[Z1, 2.5 * Z1], tau=[0.1, 0.05], Y=0.02 * B * Y_scale,
              G=0.03 * np.eye(4))
    return A, B, np.diag([1, 0.01, 0, 0]), 1e-4 * np.eye(1), np.diag([1, 0.1, 0.01, 0]), kw


@pytest.fixture(scope="module")
def li_arm():
    A, B, Q, R, U, kw = single_joint()
    return solve_infinite_horizon(A, B, Q, R, U, **kw), (A, B, Q, R, U, kw)


def test_without_multiplicative_noise_and_delay_it_is_lqr_plus_kalman():
    A = np.array([[0.0, 1.0], [-1.0, -0.5]])
    B = np.array([[0.0], [1.0]])
    C, D, G = np.eye(2), 0.1 * np.eye(2), 0.2 * np.eye(2)
    Q, R = np.diag([1.0, 0.1]), 0.1 * np.eye(1)
    pol = solve_infinite_horizon(A, B, Q, R, 0.5 * np.eye(2), C=[C], D=[D], tau=[None], G=G)
    X = scipy.linalg.solve_continuous_are(A, B, Q, R)
    P = scipy.linalg.solve_continuous_are(A.T, C.T, G @ G.T, D @ D.T)
    assert np.allclose(pol.L, np.linalg.solve(R, B.T @ X), rtol=1e-8, atol=1e-10)
    assert np.allclose(pol.K, P @ C.T @ np.linalg.inv(D @ D.T), rtol=1e-8, atol=1e-10)
    assert pol.K.shape == (2, 2) and pol.L.shape == (1, 2)


def test_shapes_follow_the_paper(li_arm):
    pol, _ = li_arm
    n, p = 4, 3
    assert pol.K.shape == (3 * n, 2 * p) and pol.L.shape == (1, 3 * n)
    assert [c.stop - c.start for c in pol.columns] == [p, p]
    assert pol.A_star.shape == (3 * n, 3 * n) and pol.C_star.shape == (2 * p, 3 * n)
    # eq 2.4–2.6: the delay rows are the low-pass filters (2.3)
    assert np.allclose(pol.A_star[n:2 * n, :n], np.eye(n) / 0.1)
    assert np.allclose(pol.A_star[2 * n:, 2 * n:], -np.eye(n) / 0.05)


def test_cost_is_tr_VP_and_the_closed_loop_is_mean_square_stable(li_arm):
    pol, (A, B, Q, R, U, kw) = li_arm
    sys = augment(A, B, kw["C"], kw["D"], kw["Z"], kw["tau"], None, kw["Y"], kw["G"])
    Abar, mult, _ = _bars(sys, pol.K, pol.L)
    # the two stability tests agree: the radius < 1 and the full operator is Hurwitz
    assert mean_square_radius(Abar, mult) < 1
    assert np.linalg.eigvals(lyapunov_operator(Abar, mult)).real.max() < 0
    assert pol.cost > 0 and np.isfinite(pol.cost)


def test_no_small_perturbation_of_K_or_L_lowers_the_exact_cost(li_arm):
    """Local optimality (the check the printed 2.10–2.11 would fail)."""
    pol, args = li_arm
    J0 = pol.evaluate()[2]
    assert J0 == pytest.approx(pol.cost, rel=1e-10)
    rng = np.random.default_rng(0)
    for _ in range(6):
        # entry-wise relative steps: K's entries span nine decades
        dK = rng.standard_normal(pol.K.shape) * np.abs(pol.K) * 1e-3
        dL = rng.standard_normal(pol.L.shape) * np.abs(pol.L) * 1e-3
        for sgn in (1, -1):
            # second order: the cost rises by O(1e-6) relative; allow rounding (1e-11)
            assert pol.evaluate(pol.K + sgn * dK, pol.L)[2] >= J0 * (1 - 1e-11)
            assert pol.evaluate(pol.K, pol.L + sgn * dL)[2] >= J0 * (1 - 1e-11)


def test_printed_gain_formula_is_not_stationary(li_arm):
    """Eq 2.11 as printed, (R + Y*'(S11 + S12)Y*)^{-1} B*'S11, applied to the optimum's S raises
    the exact cost by a third; the derived stationarity conditions (module doc) give the optimum
    back, and the paper's form with S11 + S22 is close (it also assumes P12 = P22, S12 = 0)."""
    from mjofc.controllers.infinite_horizon import _gains

    pol, (A, B, Q, R, U, kw) = li_arm
    N = pol.A_star.shape[0]
    S11, S12, S22 = pol.S[:N, :N], pol.S[:N, N:], pol.S[N:, N:]
    Y = pol.Y_star[0]
    printed = np.linalg.solve(pol.R + Y.T @ (S11 + S12) @ Y, pol.B_star.T @ S11)
    corrected = np.linalg.solve(pol.R + Y.T @ (S11 + S22) @ Y, pol.B_star.T @ S11)
    K_d, L_d = _gains(pol._system(), pol.P, pol.S, R)
    J = pol.cost
    assert pol.evaluate(pol.K, printed)[2] > 1.1 * J
    assert pol.evaluate(pol.K, corrected)[2] == pytest.approx(J, rel=1e-5)
    assert pol.evaluate(K_d, L_d)[2] == pytest.approx(J, rel=1e-10)


def test_Z_zero_gives_phillis():
    """Z = 0 is Phillis (1985). Without multiplicative noise the optimum is LQG on the starred
    system (scipy's Riccati gains give the same cost); with control-dependent noise Phillis's
    equations (K = P22 C*'(D*D*')^{-1}, L = (R + Y*'(S11 + S22)Y*)^{-1} B*'S11, iterated) reach
    the same steady-state cost as the general stationarity conditions."""
    for y_scale in (0.0, 1.0):
        A, B, Q, R, U, kw = single_joint(Z_scale=0.0, Y_scale=y_scale)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            pol = solve_infinite_horizon(A, B, Q, R, U, **kw)
        # gains that are stationary only to more than gain_tol are returned with a warning
        stalled = [w for w in caught if issubclass(w.category, RuntimeWarning) and "policy.residual" in str(w.message)]
        assert bool(stalled) == (pol.residual >= 1e-5), (pol.residual, [str(w.message) for w in caught])
        N = pol.A_star.shape[0]
        if y_scale == 0.0:
            X = scipy.linalg.solve_continuous_are(pol.A_star, pol.B_star, pol.Q_star + 1e-14 * np.eye(N), R)
            Pk = scipy.linalg.solve_continuous_are(pol.A_star.T, pol.C_star.T,
                                                   pol.G_star @ pol.G_star.T + 1e-14 * np.eye(N),
                                                   pol.D_star @ pol.D_star.T)
            K_lqg = Pk @ pol.C_star.T @ np.linalg.inv(pol.D_star @ pol.D_star.T)
            J_ref = pol.evaluate(K_lqg, np.linalg.solve(R, pol.B_star.T @ X))[2]
        else:
            K, L = pol.K.copy(), pol.L.copy()
            for _ in range(300):
                P, S, J_ref = pol.evaluate(K, L)
                Kn = P[N:, N:] @ pol.C_star.T @ np.linalg.inv(pol.D_star @ pol.D_star.T)
                Y = pol.Y_star[0]
                Ln = np.linalg.solve(R + Y.T @ (S[:N, :N] + S[N:, N:]) @ Y, pol.B_star.T @ S[:N, :N])
                done = max(np.abs(Kn - K).max() / np.abs(Kn).max(), np.abs(Ln - L).max() / np.abs(Ln).max()) < 1e-10
                K, L = K + 0.5 * (Kn - K), L + 0.5 * (Ln - L)
                if done:
                    break
        print(f"Y scale {y_scale}: J = {pol.cost:.12e}, reference {J_ref:.12e}, residual {pol.residual:.2g}")
        # the gains are not unique along directions of the estimate that never vary (a nearly
        # singular ⟨x̂*x̂*'⟩), so the costs are compared: equal to 1e-8 (the solver stops once a
        # step changes J by less than tol = 1e-10, so it may sit ~1e-10 above the limit)
        assert pol.cost == pytest.approx(J_ref, rel=1e-8)
        assert pol.cost <= J_ref * (1 + 1e-9)


def test_euler_maruyama_matches_the_steady_state_cost(li_arm):
    pol, _ = li_arm
    dt, burn, dur, T = 5e-4, 0.6, 1.6, 600
    tr = simulate_sde(pol, np.zeros(4), dur, T, np.random.default_rng(1), dt=dt)
    means = tr.cost_rate[:, int(burn / dt):].mean(axis=1)
    se = means.std(ddof=1) / np.sqrt(T)
    print(f"steady cost: Euler–Maruyama {means.mean():.4e} ± {se:.1e}, tr(VP) {pol.cost:.4e}")
    # 4 s.e. of sampling plus 2 % for the Euler step (dt = 0.5 ms against 30–100 ms time constants)
    assert abs(means.mean() - pol.cost) < 4 * se + 0.02 * pol.cost


def test_gating_and_jumps_in_the_sde_simulation(li_arm):
    pol, _ = li_arm
    x0 = np.array([-0.5 / 0.35, 0, 0, 0])  # start 0.5 m (hand) away from the target
    free = simulate_sde(pol, x0, 1.0, 20, np.random.default_rng(0))
    blind = simulate_sde(pol, x0, 1.0, 20, np.random.default_rng(0), gates=[(0, 0.0, 1.0), (1, 0.0, 1.0)])
    jump = simulate_sde(pol, x0, 1.0, 20, np.random.default_rng(0), jumps=[(0.3, np.array([0.1 / 0.35, 0, 0, 0]))])
    # the same fixed policy reaches the target, and corrects a jump of the target
    assert abs(free.x[:, -1, 0].mean()) < 0.02
    assert abs(jump.x[:, -1, 0].mean()) < 0.02
    assert np.allclose(jump.x[:, 300, 0] - free.x[:, 300, 0], -0.1 / 0.35, atol=1e-9)
    # without any feedback the estimate runs open loop: larger end-point spread
    assert blind.x[:, -1, 0].std() > free.x[:, -1, 0].std()


def test_unstable_riccati_start_is_scaled_back_and_the_optimum_is_the_closed_form():
    """dx = u dt + u dγ + 0.1 dω, cost x² + 0.01 u². The additive-noise LQR gain (10) is not
    mean-square stable (full state: needs 2L > L², L < 2), so the start is scaled back. With a
    near-perfect sensor the optimum is the control-dependent-noise Riccati solution: X² − X −
    0.01 = 0, L = X / (0.01 + X) = 0.99020, J = 0.01 X = 0.010099 (D = 1e-5 leaves relative gaps
    of 4e-5 in L and 1.5e-4 in J: the estimation error it allows and its U-weighted cost)."""
    A, B = np.array([[0.0]]), np.array([[1.0]])
    X = (1 + np.sqrt(1.04)) / 2
    assert 2 * 10.0 < 10.0 ** 2          # the LQR start is mean-square unstable
    pol = solve_infinite_horizon(A, B, np.eye(1), 0.01 * np.eye(1), 0.1 * np.eye(1), C=[np.eye(1)],
                                 D=[1e-5 * np.eye(1)], tau=[None], Y=np.eye(1), G=0.1 * np.eye(1))
    assert pol.L[0, 0] == pytest.approx(X / (0.01 + X), rel=1e-4)
    assert pol.cost == pytest.approx(0.01 * X, rel=5e-4)
    assert mean_square_radius(*_bars(pol._system(), pol.K, pol.L)[:2]) < 1


def test_bad_input_names_the_problem():
    A, B, Q, R, U, kw = single_joint()
    with pytest.raises(ValueError, match=r"tau\[1\] must be a positive time constant"):
        solve_infinite_horizon(A, B, Q, R, U, **{**kw, "tau": [0.1, -0.05]})
    with pytest.raises(ValueError, match="D must have one entry per modality"):
        solve_infinite_horizon(A, B, Q, R, U, **{**kw, "D": kw["D"][:1]})
    with pytest.raises(ValueError, match=r"Z\[0\] must have shape \(3, 4\)"):
        solve_infinite_horizon(A, B, Q, R, U, **{**kw, "Z": [np.ones((2, 4)), kw["Z"][1]]})
    with pytest.raises(ValueError, match="R must be positive definite"):
        solve_infinite_horizon(A, B, Q, 0 * R, U, **kw)
    # an unstable mode that B cannot reach: no stabilizing Riccati solution
    A_bad = np.diag([1.0, -1.0])
    with pytest.raises(ValueError, match="unstabilizable|undetectable|stabilizing"):
        solve_infinite_horizon(A_bad, np.array([[0.0], [1.0]]), np.eye(2), np.eye(1), np.eye(2),
                               C=[np.eye(2)], D=[0.1 * np.eye(2)], G=0.1 * np.eye(2))
    # control-dependent noise so large that no gain is mean-square stable
    with pytest.raises(NotMeanSquareStable, match="mean-square"):
        solve_infinite_horizon(np.array([[0.5]]), np.array([[1.0]]), np.eye(1), 1e-6 * np.eye(1), np.eye(1),
                               C=[np.eye(1)], D=[0.1 * np.eye(1)], Y=5.0 * np.eye(1), G=0.1 * np.eye(1))


def test_a_gate_that_destabilizes_the_loop_is_named(li_arm):
    """Gating a sense off changes the closed loop the policy was optimized for. The Li arm
    stays stable with either modality off (every reproduction relies on it); a policy that
    leans on a modality's feedback diverges without it, and simulate_sde says so."""
    pol, _ = li_arm
    assert pol.mean_growth_rate() < 0
    assert pol.mean_growth_rate((0,)) < 0 and pol.mean_growth_rate((1,)) < 0
    # an unstable plant (dθ/dt = θ) held by feedback from a single modality
    A, B = np.array([[1.0]]), np.array([[1.0]])
    shaky = solve_infinite_horizon(A, B, np.eye(1), 0.01 * np.eye(1), np.eye(1), C=[np.eye(1)],
                                   D=[0.01 * np.eye(1)], tau=[0.02], G=0.01 * np.eye(1))
    assert shaky.mean_growth_rate() < 0 < shaky.mean_growth_rate((0,))
    rng = np.random.default_rng(0)
    with pytest.raises(FloatingPointError, match=r"modalities \[0\] off: growth rate"):
        simulate_sde(shaky, [0.1], 40.0, 4, rng, dt=1e-3, gates=[(0, 0.0, 40.0)])
    # a short gate is harmless
    tr = simulate_sde(shaky, [0.1], 1.0, 4, np.random.default_rng(0), dt=1e-3, gates=[(0, 0.2, 0.25)])
    assert np.isfinite(tr.x).all()


# --- the solver never accepts silently -------------------------------------------------------------

def _base_plant(**over):
    A = np.array([[0.0, 1.0], [-1.0, -0.5]])
    kw = dict(A=A, B=np.array([[0.0], [1.0]]), Q=np.diag([1.0, 0.1]), R=0.1 * np.eye(1), U=0.5 * np.eye(2),
              C=[np.eye(2)], D=[0.1 * np.eye(2)], G=0.2 * np.eye(2))
    return {**kw, **over}


def test_converged_means_the_gains_converged_not_just_the_cost():
    """Regression: ten iterations with a flat cost counted as converged while the gains still
    moved. With a loose cost tolerance and a tight gain tolerance, the returned gains must be a
    fixed point of the stationarity conditions to gain_tol. For scalar gains the solver's measure
    is exact: √((R̃ ΔL² M + S22 ΔK² W) / J) < gain_tol."""
    A, B = np.array([[0.0]]), np.array([[1.0]])
    gain_tol = 1e-6
    pol = solve_infinite_horizon(A, B, np.eye(1), 0.01 * np.eye(1), 0.1 * np.eye(1), C=[np.eye(1)],
                                 D=[0.1 * np.eye(1)], tau=[None], Y=np.eye(1), G=0.1 * np.eye(1),
                                 tol=1e-3, gain_tol=gain_tol)
    from mjofc.controllers.infinite_horizon import _gains
    K_d, L_d = _gains(pol._system(), pol.P, pol.S, pol.R)
    P, S = pol.P, pol.S
    M = P[0, 0] - P[0, 1] - P[1, 0] + P[1, 1]
    R_tilde = pol.R[0, 0] + pol.Y_star[0, 0, 0] ** 2 * S.sum()
    W = pol.D_star[0, 0] ** 2
    decrement = R_tilde * M * (L_d - pol.L)[0, 0] ** 2 + S[1, 1] * W * (K_d - pol.K)[0, 0] ** 2
    assert np.sqrt(decrement / pol.cost) < gain_tol
    assert pol.residual == pytest.approx(np.sqrt(decrement / pol.cost), rel=1e-6, abs=1e-12)


def test_mean_square_radius_converges_where_power_iteration_oscillates():
    """Regression: after ``iters`` power steps the last ratio was returned unconverged. Here the
    operator X ↦ -𝓛_Ā⁻¹(M X M') has the eigenvalues ±c²/√8 (Ā = diag(-1, -2), M = c·[[0, 1],
    [1, 0]] swaps X11 and X22), so the norm ratio alternates forever; ρ = c²/√8 exactly."""
    c2 = np.sqrt(8) * 0.5
    Abar = np.diag([-1.0, -2.0])
    M = np.sqrt(c2) * np.array([[0.0, 1.0], [1.0, 0.0]])
    assert mean_square_radius(Abar, [M]) == pytest.approx(0.5, rel=1e-9)


def test_mean_square_radius_raises_when_it_cannot_converge():
    """Where power iteration has not settled and the exact operator is too large to decompose,
    the radius is not guessed."""
    rng = np.random.default_rng(0)
    d = 100                                   # 5050 symmetric unknowns
    Abar = -np.eye(d) + 0.1 * rng.standard_normal((d, d))
    with pytest.raises(RuntimeError, match="did not converge in 5 steps"):
        mean_square_radius(Abar, [0.3 * rng.standard_normal((d, d))], iters=5)


def test_a_truncated_iteration_raises_unless_asked_to_warn():
    """max_iter reached is an error; ``if_unconverged="warn"`` returns the last iterate with a
    RuntimeWarning and its residual above gain_tol."""
    A, B, Q, R, U, kw = single_joint()
    with pytest.raises(RuntimeError, match="did not converge in max_iter=3"):
        solve_infinite_horizon(A, B, Q, R, U, **kw, max_iter=3)
    with pytest.warns(RuntimeWarning, match="did not converge in max_iter=3"):
        pol = solve_infinite_horizon(A, B, Q, R, U, **kw, max_iter=3, if_unconverged="warn")
    assert pol.iterations == 3 and pol.residual > 1e-5
    with pytest.raises(ValueError, match="if_unconverged must be 'raise' or 'warn'"):
        solve_infinite_horizon(A, B, Q, R, U, **kw, if_unconverged="ignore")


def test_no_step_that_raises_the_cost_is_accepted(monkeypatch):
    """Regression: a step that still raised the cost after ten halvings was accepted. The costs of
    the accepted iterates (the steady states the next gain update starts from) never rise."""
    from mjofc.controllers.infinite_horizon import solver
    costs, accepted = {}, []
    real_ss, real_gains = solver.steady_state, solver._gains

    def ss(*a, **k):
        out = real_ss(*a, **k)
        costs[id(out[0])] = (out[0], out[2])
        return out

    def gains(sys, P, S, R, *a, **k):
        accepted.append(costs[id(P)][1])
        return real_gains(sys, P, S, R, *a, **k)

    for name, mod in list(sys.modules.items()):   # every module of the solver that evaluates costs
        if name.startswith("mjofc.controllers.infinite_horizon.") and getattr(mod, "steady_state", None) is real_ss:
            monkeypatch.setattr(mod, "steady_state", ss)
    monkeypatch.setattr(solver, "_gains", gains)
    A, B, Q, R, U, kw = single_joint()
    pol = solve_infinite_horizon(A, B, Q, R, U, **kw)
    assert len(accepted) > 5
    assert all(b <= a for a, b in zip(accepted, accepted[1:])), np.diff(accepted).max()
    assert pol.cost <= accepted[-1]


def test_minimum_norm_gains_are_reported(li_arm):
    """Where the pseudo-inverses leave a direction at minimum norm (L along directions of x̂* that
    ⟨x̂*x̂*'⟩ never visits, K along error directions the cost does not weigh), the result names
    those directions, and the cost does not depend on the gains along them. On the Li arm these
    are the delayed copies of the fourth state (no modality observes it, eq 2.3)."""
    pol, _ = li_arm
    N = pol.A_star.shape[0]
    assert pol.L_free.shape[1] == N and pol.K_free.shape[1] == N
    assert pol.K_free.shape[0] >= 1
    assert np.allclose(pol.K_free @ pol.K_free.T, np.eye(len(pol.K_free)))
    M = pol.P[:N, :N] - pol.P[:N, N:] - pol.P[N:, :N] + pol.P[N:, N:]
    for v in pol.L_free:
        assert v @ M @ v <= 1e-12 * np.linalg.eigvalsh(M).max()
    # the cost does not see K along K_free: its minimum-norm projection, or ten times the
    # component, changes J by rounding only (J is resolved to tol = 1e-10; 1e-9 leaves room)
    along = pol.K_free.T @ (pol.K_free @ pol.K)
    for K in (pol.K - along, pol.K + 10 * along):
        assert abs(pol.evaluate(K=K)[2] / pol.cost - 1) < 1e-9
    assert pol.residual < 1e-5      # converged: the default gain_tol
    # a well-posed problem leaves nothing free
    full = solve_infinite_horizon(**_base_plant(tau=[None]))
    assert full.L_free.shape == (0, 2) and full.K_free.shape == (0, 2)


def test_nothing_penalized_on_a_stable_plant_is_no_control():
    """Regression: Q = U = 0 on a stable plant raised NotMeanSquareStable (1e-12 solved). With
    nothing but effort in the cost the optimum is u = 0 (L = 0, J = 0); K does not enter the cost,
    so it is left at minimum norm (0) and reported free in every direction."""
    pol = solve_infinite_horizon(**_base_plant(Q=np.zeros((2, 2)), U=np.zeros((2, 2))))
    assert pol.cost == 0 and not pol.L.any() and not pol.K.any()
    assert pol.K_free.shape == (2, 2) and pol.L_free.shape == (2, 2)
    tiny = solve_infinite_horizon(**_base_plant(Q=1e-12 * np.eye(2), U=1e-12 * np.eye(2)))
    assert 0 < tiny.cost < 1e-11 and np.abs(tiny.L).max() < 1e-4


def test_a_delay_too_long_to_matter_is_solved_or_named():
    """Regression: τ = 1e9 s was reported as 'mean-square radius inf'. A sense delayed by 30
    years carries no information for the steady state: on the damped oscillator the solver now
    finds J equal to the cost without any feedback (C = 0); on the Li arm, whose rates are 10³
    times faster, the iteration fails and the message names the delay as the reason."""
    far = solve_infinite_horizon(**_base_plant(tau=[1e9]))
    blind = solve_infinite_horizon(**_base_plant(C=[np.zeros((2, 2))], tau=[None]))
    assert far.cost == pytest.approx(blind.cost, rel=1e-8)
    A, B, Q, R, U, kw = single_joint()
    with pytest.raises(ValueError, match=r"tau\[0\] = 1e\+09 s is the likely reason") as info:
        solve_infinite_horizon(A, B, Q, R, U, **{**kw, "tau": [1e9, 0.05]})
    assert "radius inf" not in str(info.value)


def test_a_cost_scale_beyond_double_precision_is_not_called_unstabilizable():
    """Regression: Q·1e150 was reported as 'the plant may be unstabilizable'; the plant is
    stabilizable and detectable, and the message says the weights are out of range."""
    with pytest.raises(ValueError, match=r"stabilizable and .*detectable") as info:
        solve_infinite_horizon(**_base_plant(Q=1e150 * np.diag([1.0, 0.1])))
    assert "unstabilizable" not in str(info.value) and "1e+151" in str(info.value)
