"""The iterative LQG driver (``mjofc.controllers.ilqg``): pure matrices on a kinematic arm, then
the MJCF three-link arm on MuJoCo, where the plain relinearization oscillates."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from mjofc.controllers.ilqg import ILQGWarning, ilqg, plain_passes, solve
from mjofc.controllers.lqg import ConvergenceError, make_problem, mean_path

# a planar three-link arm (shoulder, elbow, wrist) as three joints with inertia I (u: torques),
# the hand's forward kinematics in the cost: linear dynamics, a nonlinear cost
LENGTHS, INERTIA = np.array([0.30, 0.26, 0.08]), np.array([0.15, 0.05, 0.002])
DT, N, n, m, C = 0.01, 51, 7, 3, 6        # state [q (3), dq (3), 1]
Q0 = np.array([np.pi / 4, np.pi / 2, 0.0])


def hand(q):
    a = np.cumsum(q, axis=-1)
    return np.stack([(LENGTHS * np.cos(a)).sum(-1), (LENGTHS * np.sin(a)).sum(-1)], -1)


def jacobian(q):
    a = np.cumsum(q)
    return np.array([[-(LENGTHS[j:] * np.sin(a[j:])).sum() for j in range(3)],
                     [(LENGTHS[j:] * np.cos(a[j:])).sum() for j in range(3)]])


GOAL = hand(Q0) + [0.0, 0.1]
A = np.eye(n)
A[:3, 3:6] = DT * np.eye(3)
B = np.zeros((n, m))
B[3:6] = DT * np.diag(1 / INERTIA)


def arm(posture: float, nonlinear: bool = True):
    """linearize, rollout, start path and hand distance of the kinematic arm: over the last 10
    steps (p - g)/1 cm and 0.1 × the hand velocity / 1 cm, effort 1e-3 ∫u² dt, ``posture``."""

    def linearize(x, u):
        Q = np.zeros((N, n, n))
        for t in range(N - 10, N):
            q = Q0 + (x[t, :3] if nonlinear else 0.0)
            J, E, Ev = jacobian(q), np.zeros((2, n)), np.zeros((2, n))
            E[:, :3], Ev[:, 3:6] = J, J
            E[:, C] = hand(q) - GOAL - (J @ x[t, :3] if nonlinear else 0.0)
            Q[t] = (E.T @ E + 0.01 * Ev.T @ Ev) / 0.01 ** 2 / 10
        Q[:, :3, :3] += posture / N * np.eye(3)
        x1 = np.eye(n)[C]
        return make_problem(A, B, np.eye(n)[:6], Q, 1e-3 * DT * np.eye(m), x1, np.zeros((n, n)),
                            sensor_cov=1e-6 * np.eye(6), process_cov=np.diag([0, 0, 0, 1e-4, 1e-4, 1e-4, 0]))

    def rollout(policy):  # the dynamics are linear: the model's mean path is the plant's run
        x = mean_path(policy.problem, policy.L, policy.l)
        return x, -np.einsum("tmn,tn->tm", policy.L, x[:-1]) + policy.l

    x0 = np.tile(np.eye(n)[C], (N, 1))
    return linearize, rollout, x0, np.zeros((N - 1, m))


def distance(a, b):
    return float(np.abs(hand(Q0 + a[:, :3]) - hand(Q0 + b[:, :3])).max())


DRIVER = dict(distance=distance, metric=np.diag([1.0, 1, 1, 0, 0, 0, 0]), const=C, path_tol=1e-4, cost_tol=1e-6)


def test_a_linear_problem_is_its_own_fixed_point():
    """With the cost linearized once (a linear-quadratic problem) the first full step leaves the
    path where it is: converged at iteration 1, the plain LQG optimum."""
    linearize, rollout, x0, u0 = arm(0.1, nonlinear=False)
    res = ilqg(linearize, rollout, x0, u0, **DRIVER)
    assert res.converged and res.iterations == 1 and res.history[1].step == 1.0
    assert np.allclose(res.policy.L, solve(linearize(x0, u0)).L, rtol=0, atol=1e-9)
    assert not np.any(res.policy.l)


def test_plain_passes_flip_the_wrist_where_the_driver_settles():
    """Without a posture cost the wrist is free but for the effort: the plain relinearization
    flips it by about 110 degrees on every pass and misses by more than 10 cm; the driver's
    measure falls by three orders of magnitude and the hand ends within a millimetre — and it
    says that it has not converged (the wrist still drifts along the flat null space)."""
    linearize, rollout, x0, u0 = arm(0.0)
    wrist, miss = [], []
    for pol in plain_passes(linearize, x0, u0, 6)[1:]:
        wrist.append(np.degrees(pol.x_mean[-1, 2]))
        miss.append(np.linalg.norm(hand(Q0 + pol.x_mean[-1, :3]) - GOAL))
    assert min(np.abs(np.diff(wrist))) > 90 and np.all(np.sign(np.diff(wrist))[1:] != np.sign(np.diff(wrist))[:-1])
    assert min(miss) > 0.1
    with pytest.warns(ILQGWarning, match="did not converge: max_iter = 20 reached"):
        res = ilqg(linearize, rollout, x0, u0, max_iter=20, **DRIVER)
    assert not res.converged
    assert np.linalg.norm(hand(Q0 + res.x_path[-1, :3]) - GOAL) < 1e-3
    assert res.history[-1].expected_cost < 1e-3 * res.history[0].expected_cost
    assert len(res.report().splitlines()) == res.iterations + 3 and "NOT converged" in res.report()


def test_with_a_posture_cost_it_converges_and_reports_each_iteration():
    linearize, rollout, x0, u0 = arm(0.1)
    res = ilqg(linearize, rollout, x0, u0, **DRIVER)
    assert res.converged and res.iterations <= 12, res.report()
    assert np.linalg.norm(hand(Q0 + res.x_path[-1, :3]) - GOAL) < 1e-4
    last = res.history[-1]
    assert last.step == 1.0 and last.mu == 0.0 and last.path_change <= 1e-4
    assert [h.iteration for h in res.history] == list(range(res.iterations + 1))
    assert res.report().splitlines()[-1].startswith("converged: a full step changed the path by")


def test_not_converging_raises_or_returns_when_asked():
    linearize, rollout, x0, u0 = arm(0.1)
    with pytest.raises(ConvergenceError, match="did not converge: max_iter = 2 reached") as err:
        ilqg(linearize, rollout, x0, u0, max_iter=2, on_fail="raise", **DRIVER)
    assert err.value.result.iterations == 2 and err.value.policy is err.value.result.policy
    res = ilqg(linearize, rollout, x0, u0, max_iter=2, on_fail="return", **DRIVER)
    assert not res.converged
    with pytest.raises(ValueError, match="metric and const go together"):
        ilqg(linearize, rollout, x0, u0, metric=np.eye(n))
    with pytest.raises(ValueError, match="on_fail must be"):
        ilqg(linearize, rollout, x0, u0, on_fail="ignore")


@pytest.mark.slow
def test_three_link_arm_on_mujoco_plain_oscillates_driver_converges(tmp_path):
    """The MJCF three-link arm of scripts/examples with a small posture cost (0.01): the plain
    passes flip the wrist by tens of degrees and miss by centimetres on MuJoCo; the driver
    converges and the closed loop (noise, delay, estimator) ends within a few mm."""
    import warnings

    from mjofc.models import PlantAdaptedWarning
    from mjofc.tasks.experiments import reach
    from mjofc.tasks.sim.closed_loop import run_closed_loop

    example = Path(__file__).resolve().parent.parent / "scripts" / "examples" / "three_link_reach.py"
    spec = importlib.util.spec_from_file_location("three_link_reach", example)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    path = tmp_path / "three_link.xml"
    path.write_text(module.ARM)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PlantAdaptedWarning)
        s = reach.setup(str(path), posture=0.01)
    wrist, miss = [], []
    for pol in s.plain(6)[1:]:
        x, _ = s.rollout(pol)
        wrist.append(np.degrees(x[-1, s.lqg0.blocks["qpos"]][2]))
        miss.append(np.linalg.norm(s.hand_path(x)[-1] - s.goal))
    assert np.ptp(wrist[1:]) > 30 and np.mean(miss[1:]) > 0.02, (wrist, miss)
    r = reach.solve_setup(s)
    assert r.ilqg.converged, r.ilqg.report()
    res = run_closed_loop(r.lqg, r.model, r.policy, 30, np.random.default_rng(0))
    assert np.linalg.norm(res.hand["hand"][:, -1].mean(0) - r.target) < 0.003
