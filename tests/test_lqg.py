"""The generalized LQG solver against independent routes.

Routes: a literal transcription of Todorov's kalman_lqg.m; the classic LQG (textbook Riccati and
Kalman recursions) when the noise is additive; scipy's discrete algebraic Riccati solver in the
long-horizon limit; closed forms for one-step problems; the exact moment propagation and a Monte
Carlo average for the expected cost.
"""

import numpy as np
import pytest
import scipy.linalg

from mjofc.controllers.costs import CostBuilder, position_error, stop_error
from mjofc.controllers.delay import augment_delay, delay_matrices
from mjofc.controllers.linear_sim import moments, simulate
from mjofc.controllers.lqg import ConvergenceError, make_problem, solve_finite_horizon
from mjofc.controllers.open_loop import open_loop_policy, optimal_open_loop
from mjofc.models.linear import tj_point_masses

from reference_kalman_lqg import kalman_lqg


def random_problem(seed, n=4, m=2, p=3, N=25, n_C=2, n_D=1, noise=True):
    rng = np.random.default_rng(seed)
    A = np.eye(n) + 0.1 * rng.standard_normal((n, n))
    B = rng.standard_normal((n, m))
    H = rng.standard_normal((p, n))
    Q = np.zeros((N, n, n))
    E = rng.standard_normal((n, n))
    Q[-1] = E.T @ E
    Q[N // 2] = 0.3 * np.eye(n)
    R = 0.1 * np.eye(m)
    x1 = rng.standard_normal(n)
    S1 = 0.05 * np.eye(n)
    Cm = [0.3 * rng.standard_normal((m, m)) for _ in range(n_C)]  # Matlab form (m × m)
    D = [0.2 * rng.standard_normal((p, n)) for _ in range(n_D)]
    G0 = 0.1 * rng.standard_normal((n, n)) if noise else np.zeros((n, n))
    D0 = 0.3 * np.eye(p)
    E0 = 0.03 * rng.standard_normal((n, n)) if noise else np.zeros((n, n))
    return dict(A=A, B=B, H=H, Q=Q, R=R, x1=x1, S1=S1, Cm=Cm, D=D, C0=G0, D0=D0, E0=E0)


def solve_random(P, **kw):
    return solve_finite_horizon(
        P["A"], P["B"], P["H"], P["Q"], P["R"], P["x1"], P["S1"],
        C=[P["B"] @ c for c in P["Cm"]], D=P["D"], process_cov=P["C0"] @ P["C0"].T,
        sensor_cov=P["D0"] @ P["D0"].T, internal_cov=P["E0"] @ P["E0"].T, **kw)


def rel(a, b):
    return np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300)


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("init", ["kalman", "open_loop"])
def test_agrees_with_kalman_lqg_transcription(seed, init):
    """K, L and the expected cost agree with Todorov's algorithm to 1e-8 relative."""
    P = random_problem(seed)
    pol = solve_random(P, init=init)
    K, L, cost = kalman_lqg(P["A"], P["B"], P["Cm"], P["C0"], P["H"], P["D"], P["D0"], P["E0"],
                            P["Q"], P["R"], P["x1"], P["S1"], Init=0 if init == "open_loop" else 1)
    assert pol.converged
    assert rel(pol.K, K) < 1e-8
    assert rel(pol.L, L) < 1e-8
    assert abs(pol.expected_cost - cost[-1]) / cost[-1] < 1e-8
    # the first iteration is the same pass of the same algorithm
    assert abs(pol.cost_history[0] - cost[0]) / cost[0] < 1e-10


def test_both_initializations_reach_the_same_fixed_point():
    P = random_problem(3)
    a, b = solve_random(P, init="kalman"), solve_random(P, init="open_loop")
    assert rel(a.L, b.L) < 1e-8 and rel(a.K, b.K) < 1e-8
    assert abs(a.expected_cost - b.expected_cost) < 1e-10 * a.expected_cost


def test_cost_history_falls_to_the_expected_cost():
    P = random_problem(4)
    pol = solve_random(P)
    h = pol.cost_history
    assert len(h) == pol.iterations > 2
    assert h[-1] == pol.expected_cost
    # The backward pass is optimal for its K, so each L update lowers the cost. The filter of
    # eq 2 is optimal only for unbiased estimators (it ignores the estimate/error cross moment),
    # so near the fixed point the cost may creep up slightly (here by at most 2e-8 relative,
    # against a 60 % fall over the first iterations); the first iterations must fall clearly.
    assert h[1] < h[0] and h[-1] < h[0]
    assert np.all(np.diff(h) <= 1e-6 * h[-1])


def classic_lqg(A, B, H, Q, R, x1, S1, W, V):
    """Textbook LQG: backward Riccati for L, forward predictor-form Kalman filter for K."""
    N = Q.shape[0]
    L = np.zeros((N - 1, B.shape[1], A.shape[0]))
    S = Q[-1]
    for t in range(N - 2, -1, -1):
        L[t] = np.linalg.solve(R + B.T @ S @ B, B.T @ S @ A)
        S = Q[t] + A.T @ S @ A - A.T @ S @ B @ L[t]
    K = np.zeros((N - 1, A.shape[0], H.shape[0]))
    P = S1
    for t in range(N - 1):
        K[t] = A @ P @ H.T @ np.linalg.inv(H @ P @ H.T + V)
        P = A @ P @ A.T + W - K[t] @ H @ P @ A.T
    return L, K


def test_additive_noise_is_classic_lqg_in_one_iteration():
    P = random_problem(5)
    W, V = P["C0"] @ P["C0"].T + 0.01 * np.eye(4), P["D0"] @ P["D0"].T
    pol = solve_finite_horizon(P["A"], P["B"], P["H"], P["Q"], P["R"], P["x1"], P["S1"],
                               process_cov=W, sensor_cov=V)
    L, K = classic_lqg(P["A"], P["B"], P["H"], P["Q"], P["R"], P["x1"], P["S1"], W, V)
    assert pol.iterations == 1
    assert rel(pol.L, L) < 1e-10 and rel(pol.K, K) < 1e-10
    # classic LQG expected cost: x1'S x1 + tr(S S1) + sum tr(S W) + estimation-error term,
    # checked through the independent moment propagation
    assert abs(moments(pol).expected_cost - pol.expected_cost) < 1e-10 * pol.expected_cost


def test_long_horizon_limit_matches_scipy_dare():
    """With a stationary cost over a long horizon, L[0] and the late K are the DARE gains."""
    rng = np.random.default_rng(6)
    n, m, p, N = 3, 2, 2, 400
    A = np.array([[1.0, 0.1, 0.0], [0.0, 0.95, 0.1], [0.0, 0.0, 0.8]])
    B = rng.standard_normal((n, m))
    H = rng.standard_normal((p, n))
    Qs, R = np.diag([1.0, 0.5, 0.1]), 0.2 * np.eye(m)
    W, V = 0.01 * np.eye(n), 0.04 * np.eye(p)
    Q = np.repeat(Qs[None], N, axis=0)
    pol = solve_finite_horizon(A, B, H, Q, R, np.ones(n), 0.1 * np.eye(n), process_cov=W, sensor_cov=V)
    S = scipy.linalg.solve_discrete_are(A, B, Qs, R)
    L_inf = np.linalg.solve(R + B.T @ S @ B, B.T @ S @ A)
    P = scipy.linalg.solve_discrete_are(A.T, H.T, W, V)  # prior error covariance of the predictor
    K_inf = A @ P @ H.T @ np.linalg.inv(H @ P @ H.T + V)
    assert rel(pol.L[0], L_inf) < 1e-8
    assert rel(pol.K[-1], K_inf) < 1e-8


def test_one_step_closed_form_with_control_dependent_noise():
    """N = 2, scalar: x2 = a x + b u (1 + σ ε); cost q x2² + r u² → L = q a b / (r + q b²(1 + σ²))."""
    a, b, s, q, r, x = 0.8, 1.5, 0.6, 2.0, 0.3, 1.7
    Q = np.zeros((2, 1, 1))
    Q[1] = q
    pol = solve_finite_horizon([[a]], [[b]], [[1.0]], Q, [[r]], [x], [[0.0]], C=[[[s * b]]])
    L = q * a * b / (r + q * b * b * (1 + s * s))
    assert abs(pol.L[0, 0, 0] - L) < 1e-14
    cost = q * a * a * x * x - (q * a * b * x) ** 2 / (r + q * b * b * (1 + s * s))
    assert abs(pol.expected_cost - cost) < 1e-12


@pytest.mark.parametrize("seed", [0, 7])
def test_exact_moments_equal_solver_cost(seed):
    pol = solve_random(random_problem(seed))
    assert abs(moments(pol).expected_cost - pol.expected_cost) < 1e-10 * pol.expected_cost
    assert np.allclose(moments(pol).x_mean, pol.x_mean, atol=1e-12)


def test_monte_carlo_matches_exact_cost_and_final_covariance():
    pol = solve_random(random_problem(8))
    n_trials = 40_000
    tr = simulate(pol, n_trials, np.random.default_rng(0))
    se = tr.cost.std(ddof=1) / np.sqrt(n_trials)
    # 4 standard errors: a false alarm about once in 16,000 runs
    assert abs(tr.cost.mean() - pol.expected_cost) < 4 * se
    mo = moments(pol)
    cov_mc = np.cov(tr.x[:, -1].T)
    cov = mo.x_cov[-1]
    # sampling s.d. of a covariance entry: sqrt((S_ii S_jj + S_ij²)/n); allow 5 of them
    sd = np.sqrt((np.outer(np.diag(cov), np.diag(cov)) + cov ** 2) / n_trials)
    assert np.all(np.abs(cov_mc - cov) < 5 * sd)
    assert np.allclose(tr.x[:, -1].mean(0), mo.x_mean[-1], atol=5 * np.sqrt(np.diag(cov) / n_trials).max())


def test_same_seed_same_numbers():
    pol = solve_random(random_problem(9))
    a = simulate(pol, 50, np.random.default_rng(123))
    b = simulate(pol, 50, np.random.default_rng(123))
    c = simulate(pol, 50, np.random.default_rng(124))
    assert np.array_equal(a.x, b.x) and np.array_equal(a.cost, b.cost)
    assert not np.array_equal(a.x, c.x)


def test_disturbance_enters_the_plant_only_and_draws_nothing():
    """simulate's ``disturbance`` w (a kick): zero w gives the numbers of no w (every noise kind
    present, so the draws are unchanged); w at step s adds w[s] to x[s+1] and leaves all earlier
    states and the estimate x̂[s+1] as they were (the estimator does not know it); with the
    noise draws fixed the loop is linear, so 2 w gives twice the deviation."""
    pol = solve_random(random_problem(9))
    T, N, n = 30, pol.N, pol.problem.n
    base = simulate(pol, T, np.random.default_rng(5))
    zero = simulate(pol, T, np.random.default_rng(5), disturbance=np.zeros((T, N - 1, n)))
    assert all(np.array_equal(getattr(zero, k), getattr(base, k)) for k in ("x", "xhat", "u", "y", "cost"))
    s = 10
    w = np.zeros((T, N - 1, n))
    w[:, s] = np.random.default_rng(6).standard_normal((T, n))
    one = simulate(pol, T, np.random.default_rng(5), disturbance=w)
    two = simulate(pol, T, np.random.default_rng(5), disturbance=2 * w)
    assert np.array_equal(one.x[:, :s + 1], base.x[:, :s + 1])
    assert np.array_equal(one.xhat[:, :s + 2], base.xhat[:, :s + 2])
    assert not np.allclose(one.xhat[:, s + 2], base.xhat[:, s + 2])   # it learns of it from y[s+1]
    scale = np.abs(base.x).max()
    assert np.allclose(one.x[:, s + 1] - base.x[:, s + 1], w[:, s], rtol=0, atol=1e-12 * scale)
    assert np.allclose(two.x - base.x, 2 * (one.x - base.x), rtol=0, atol=1e-9 * scale)
    with pytest.raises(ValueError, match=r"disturbance must have shape \(n_trials, N-1, n\)"):
        simulate(pol, T, np.random.default_rng(5), disturbance=np.zeros((T, N, n)))


def test_delay_augmentation_delays_the_reading_by_d_steps():
    plant = tj_point_masses(1, tau=(0.04,), motor_noise="independent")
    d = 3
    Aa, Ha, T = delay_matrices(plant.A, plant.H, d)
    rng = np.random.default_rng(0)
    xs = [rng.standard_normal(plant.n)]
    xa = T @ xs[0]
    readings = []
    for t in range(10):
        readings.append(Ha @ xa)
        u = rng.standard_normal(1)
        xs.append(plant.A @ xs[-1] + plant.B @ u)
        xa = Aa @ xa + np.vstack([plant.B, np.zeros((d * plant.H.shape[0], 1))]) @ u
        assert np.allclose(xa[: plant.n], xs[-1])
    for t in range(d, 10):
        assert np.allclose(readings[t], plant.H @ xs[t - d])


def test_delay_costs_more_and_keeps_the_cost_exact():
    plant = tj_point_masses(2, motor_noise="independent")
    n, N = plant.n, 40
    E = np.vstack([position_error(n, plant.index["pos"], coefficients=[[1, -1]]),
                   stop_error(n, plant.index["vel"], plant.index["force"])])
    Q = CostBuilder(n, N).add(-1, E, 1 / 3).Q
    x1 = np.zeros(n)
    x1[:2] = [-0.1, 0.1]
    base = make_problem(plant.A, plant.B, plant.H, Q, 0.002 / N * np.eye(2), x1, np.zeros((n, n)),
                        C=plant.C, sensor_cov=plant.sensor_cov)
    costs = []
    for d in (0, 2, 5):
        P = augment_delay(base, d)
        pol = solve_finite_horizon(P.A, P.B, P.H, P.Q, P.R, P.x1, P.S1, C=P.C, sensor_cov=P.sensor_cov)
        assert abs(moments(pol).expected_cost - pol.expected_cost) < 1e-10 * pol.expected_cost
        costs.append(pol.expected_cost)
    assert costs[0] < costs[1] < costs[2]


def test_open_loop_policy_and_optimal_open_loop_cost():
    P = random_problem(10)
    pol = solve_random(P)
    prob = pol.problem
    ol = optimal_open_loop(prob)
    assert np.all(ol.L == 0) and np.all(ol.K == 0)
    # feedback can only help: the optimal open-loop cost is higher than the LQG optimum
    assert moments(ol).expected_cost > pol.expected_cost
    # replaying the LQG mean command in open loop reproduces its mean path exactly
    u_mean = np.einsum("tmn,tn->tm", -pol.L, pol.x_mean[:-1])
    replay = open_loop_policy(prob, u_mean)
    assert np.allclose(moments(replay).x_mean, pol.x_mean, atol=1e-12)
    with pytest.raises(ValueError, match=r"u must have shape \(N-1, m\)"):
        open_loop_policy(prob, u_mean[:-1])


# --- bad input -------------------------------------------------------------------------------
def _good():
    P = random_problem(11)
    return dict(A=P["A"], B=P["B"], H=P["H"], Q=P["Q"], R=P["R"], x1=P["x1"], S1=P["S1"])


def _call(**over):
    args = _good()
    kw = {k: over.pop(k) for k in list(over) if k in ("C", "D", "process_cov", "sensor_cov",
                                                      "internal_cov", "max_iter", "rtol", "init")}
    args.update(over)
    return solve_finite_horizon(args["A"], args["B"], args["H"], args["Q"], args["R"], args["x1"],
                                args["S1"], **kw)


@pytest.mark.parametrize("over, message", [
    (dict(A=np.eye(4)[:3]), r"A must have shape \(4, 4\)|A must have shape"),
    (dict(B=np.ones((3, 2))), r"B must have shape \(4, any\)"),
    (dict(H=np.ones((3, 5))), r"H must have shape \(any, 4\)"),
    (dict(Q=np.zeros((1, 4, 4))), r"N >= 2"),
    (dict(Q=np.zeros((10, 3, 3))), r"Q must have shape \(any, 4, 4\)"),
    (dict(Q=np.tile(np.triu(np.ones((4, 4))), (10, 1, 1))), r"Q must be symmetric"),
    (dict(Q=np.tile(-np.eye(4), (10, 1, 1))), r"Q\[0\] must be positive semi-definite"),
    (dict(R=np.array([[1.0, 0.5], [0.0, 1.0]])), r"R must be symmetric"),
    (dict(R=np.zeros((2, 2))), r"R must be positive definite"),
    (dict(R=np.diag([1.0, -1.0])), r"R must be positive definite"),
    (dict(x1=np.ones(3)), r"x1 must have shape \(4,\)"),
    (dict(S1=-np.eye(4)), r"S1 must be positive semi-definite"),
    (dict(sensor_cov=np.diag([1.0, -1.0, 1.0])), r"sensor_cov must be positive semi-definite"),
    (dict(process_cov=np.ones((3, 3))), r"process_cov must have shape \(4, 4\)"),
    (dict(C=[np.ones((4, 3))]), r"C\[0\] must have shape \(4, 2\)"),
    (dict(D=[np.ones((2, 4))]), r"D\[0\] must have shape \(3, 4\)"),
    (dict(A=np.full((4, 4), np.nan)), r"A contains a non-finite value"),
    (dict(init="random"), r"init must be 'kalman' or 'open_loop'"),
])
def test_bad_input_names_the_argument(over, message):
    with pytest.raises(ValueError, match=message):
        _call(**over)


def test_max_iter_without_convergence_is_reported():
    P = random_problem(12)
    with pytest.raises(ConvergenceError, match="max_iter=2") as info:
        solve_random(P, max_iter=2)
    assert info.value.policy is not None and not info.value.policy.converged
    pol = solve_random(P, max_iter=2, on_max_iter="return")
    assert not pol.converged and pol.iterations == 2


def test_the_problem_object_gives_the_numbers_of_its_matrices():
    """solve_finite_horizon(problem) equals the call with every matrix of the problem; mixing the
    two ways (a problem and a matrix) is refused."""
    P = random_problem(4)
    C = [P["B"] @ c for c in P["Cm"]]
    prob = make_problem(P["A"], P["B"], P["H"], P["Q"], P["R"], P["x1"], P["S1"], C=C, D=P["D"],
                        process_cov=P["C0"] @ P["C0"].T, sensor_cov=P["D0"] @ P["D0"].T,
                        internal_cov=P["E0"] @ P["E0"].T)
    a, b = solve_random(P), solve_finite_horizon(prob)
    assert np.array_equal(a.L, b.L) and np.array_equal(a.K, b.K) and a.expected_cost == b.expected_cost
    with pytest.raises(TypeError, match="got R too"):
        solve_finite_horizon(prob, R=P["R"])
    with pytest.raises(TypeError, match="an LQGProblem or the matrices"):
        solve_finite_horizon(P["A"], P["B"])
