"""Diedrichsen 2007 (Suppl. S1–S10): model, Riccati check, the reproductions' claims as numbers,
the stiffness fit and its command, and bad input."""

import argparse
import json

import numpy as np
import pytest

from mjofc.controllers.linear_sim import moments
from mjofc.controllers.lqg import mean_path as lqg_mean_path
from mjofc.models import diedrichsen as dm
from mjofc.scripts import fit_stiffness as script
from mjofc.tasks.experiments import diedrichsen as de
from mjofc.tasks.experiments import stiffness_fit as sf
from mjofc.tasks.reproductions.diedrichsen2007 import euclidean, metrics

from reproduction_run import check_claim_records, run_checked


@pytest.fixture(scope="module")
def plant():
    return dm.bimanual_system()


@pytest.fixture(scope="module")
def policies():
    return {c: euclidean.controller(c) for c in ("one", "two")}


def run(name, tmp_path, trials):
    res = run_checked(name, tmp_path / name, trials=trials)
    check_claim_records(res.claims)
    return res


# --- model ---------------------------------------------------------------------------------
def test_state_layout_and_block_diagonal_system(plant):
    ix = plant.index
    assert plant.A.shape == (56, 56) and plant.B.shape == (56, 4) and plant.H.shape == (12, 56)
    assert ix["L.p"] == [0, 1] and ix["L.g"] == [8, 9] and ix["L.f4"] == [26, 27] and ix["R.p"] == [28, 29]
    L, R = ix["L"], ix["R"]
    # S6: A, B, H block-diagonal across hands
    assert not plant.A[np.ix_(L, R)].any() and not plant.A[np.ix_(R, L)].any()
    assert not plant.B[np.ix_(L, dm.CONTROL["R"])].any() and not plant.B[np.ix_(R, dm.CONTROL["L"])].any()
    assert not plant.H[np.ix_(dm.SENSOR["L"], R)].any() and not plant.H[np.ix_(dm.SENSOR["R"], L)].any()
    # the sensed state is the fourth stage (S5), the command drives the activation h (S2)
    sensed = sorted(np.flatnonzero(plant.H.any(axis=0)))
    assert sensed == sorted(ix["L.p4"] + ix["L.v4"] + ix["L.f4"] + ix["R.p4"] + ix["R.v4"] + ix["R.f4"])
    assert sorted(np.flatnonzero(plant.B.any(axis=1))) == ix["L.h"] + ix["R.h"]
    # S1–S3 coefficients at Δt = 10 ms
    assert plant.A[ix["L.v"][0], ix["L.f"][0]] == pytest.approx(0.01 / 0.5)
    assert plant.A[ix["L.f"][0], ix["L.h"][0]] == pytest.approx(0.25)
    assert plant.A[ix["L.p3"][1], ix["L.p2"][1]] == pytest.approx(0.01 / 0.015)
    np.testing.assert_allclose(plant.sensor_sd[:6], [0.02, 0.02, 0.2, 0.2, 1, 1])


def test_true_plant_adds_field_and_spring_on_the_left_hand_only(plant):
    tp = dm.perturbed_plant(plant, field_gain=5.0, stiffness=100.0)
    diff = np.argwhere(tp.A != plant.A)
    vx, vy, px = plant.index["L.v"][0], plant.index["L.v"][1], plant.index["L.p"][0]
    assert {tuple(d) for d in diff} == {(vx, vy), (vx, px), (vx, vx)}
    assert tp.A[vx, vy] == pytest.approx(0.01 * 5.0 / 0.5)          # Δt b / l
    assert tp.A[vx, px] == pytest.approx(-0.01 * 100.0 / 0.5)        # -Δt k / l
    assert dm.field_gain_for("leftward") == -dm.FIELD_GAIN


def test_solver_is_riccati_S10_and_the_kalman_filter(plant, policies):
    """Without multiplicative noise solve_finite_horizon is exactly S10 plus the Kalman filter."""
    for cursor, policy in policies.items():
        pr = policy.problem
        A, B, H, Q, R = pr.A, pr.B, pr.H, pr.Q, pr.R
        V = Q[-1]
        L = np.zeros_like(policy.L)
        for t in range(pr.N - 2, -1, -1):                           # S10, backwards in time
            L[t] = np.linalg.solve(R + B.T @ V @ B, B.T @ V @ A)
            V = A.T @ V @ A - A.T @ V @ B @ L[t] + Q[t]
        S = pr.S1.copy()
        K = np.zeros_like(policy.K)
        for t in range(pr.N - 1):                                   # predictor-form Kalman filter
            K[t] = A @ S @ H.T @ np.linalg.pinv(H @ S @ H.T + pr.sensor_cov)
            S = (A - K[t] @ H) @ S @ A.T + pr.process_cov
        # both are the same recursions; 1e-9 relative leaves room for summation order only
        assert np.linalg.norm(policy.L - L) <= 1e-9 * np.linalg.norm(L), cursor
        assert np.linalg.norm(policy.K - K) <= 1e-9 * np.linalg.norm(K), cursor


def test_unperturbed_reach_and_mean_path_match_the_library_moments(plant, policies):
    ix = plant.index
    for policy in policies.values():
        x = lqg_mean_path(policy.problem, policy.L)
        # 10-cm reach ends within 1 mm of the target, at rest (speed < 1 mm/s)
        for hand in dm.HANDS:
            assert x[-1, ix[f"{hand}.p"]] == pytest.approx([0.0, de.REACH], abs=1e-3)
            assert np.abs(x[-1, ix[f"{hand}.v"]]).max() < 1e-3
        # on the policy's own model the estimate is the state: the loop with the estimator gives
        # the controllers' mean path exactly
        np.testing.assert_array_equal(de.mean_path(policy, policy.problem.A)[0], x)
        true = de.true_problem(policy.problem, dm.perturbed_plant(plant, field_gain=-5.0, stiffness=129.9))
        x_field, _ = de.mean_path(policy, true.A)
        np.testing.assert_allclose(x_field, moments(policy, plant=true).x_mean, atol=1e-12)


# --- reproductions -------------------------------------------------------------------------
def test_gains_block_diagonal_for_two_cursors_only(tmp_path, policies):
    res = run("diedrichsen2007-gains", tmp_path, trials=2)
    m = res.metrics
    # block-diagonal A, B, Q, R, noise keep the zeros of the Riccati recursion exactly
    assert m["offdiag_gain_ratio_two_cursor"] < 1e-12
    # one cursor: between-hand blocks of the same order as the within-hand ones (0.86 here)
    assert m["offdiag_gain_ratio_one_cursor"] > 0.3
    # per step: the last three L_t have no between-hand entries (the last two are zero
    # altogether), every earlier one has
    within, between = euclidean.gain_block_norms(policies["one"].L)
    assert not between[-3:].any() and not within[-2:].any() and within[-3] > 0
    assert np.all(between[:-3] > 1e-6 * within[:-3])
    assert m["uncoupled_gain_steps_one_cursor"] == m["uncoupled_gain_count_one_cursor"] == 3
    assert m["min_step_gain_ratio_one_cursor"] == pytest.approx(np.min(between[:-3] / within[:-3]), rel=1e-12)
    assert res.all_held, [c for c in res.claims if not c.ok]
    assert {c.kind for c in res.claims} == {"check", "paper", "departure"}


def test_the_last_gains_are_uncoupled_by_the_supplements_equations(plant, policies):
    """The departure's reason, on the supplement's equations: a command u[t] reaches the hand's
    velocity at t+3 and its position at t+4 (S1–S2), and the one-cursor cost couples the hands
    only through their positions (and targets), so L_{T-3} (velocity only) and L_{T-2}, L_{T-1}
    (neither) carry no between-hand entries."""
    ix = plant.index
    A, B = plant.A, plant.B
    pv = ix["L.p"] + ix["L.v"]
    assert not (A @ B)[pv].any()                                       # u[t] -> x[t+2]: h, f only
    assert not (A @ A @ B)[ix["L.p"]].any() and (A @ A @ B)[ix["L.v"]].any()   # x[t+3]: v, not p
    assert (A @ A @ A @ B)[ix["L.p"]].any()                            # x[t+4]: p
    Q = policies["one"].problem.Q
    for t in (-1, -2, -3, -4):
        cross = Q[t][np.ix_(ix["L"], ix["R"])]
        assert cross.any() and set(np.flatnonzero(np.abs(cross).sum(axis=1))) <= set(ix["L.p"] + ix["L.g"])


def test_trial_corrections_are_the_difference_of_trial_means_with_its_standard_error():
    rng = np.random.default_rng(0)
    n, W, d0 = 400, 30, 2.0
    base_p, base_u = rng.normal(0.0, 0.1, (n, W)), rng.normal(0.0, 0.1, (n, W))
    field_p, field_u = base_p + 0.01, rng.normal(-0.002, 0.1, (n, W))       # a rightward field: sign +1
    t = metrics.trial_corrections(1.0, d0, field_p, field_u, base_p, base_u)
    a, b = field_u.sum(axis=1), base_u.sum(axis=1)
    assert t["between"][0] == pytest.approx(-(a.mean() - b.mean()) / d0, rel=1e-12)
    assert t["between"][1] == pytest.approx(np.sqrt(a.var(ddof=1) / n + b.var(ddof=1) / n) / d0, rel=1e-12)
    assert t["within"][0] == pytest.approx(1 - 0.01 * W / d0, rel=1e-9)
    # a leftward field: the same displacements mirrored give the same measures
    m = metrics.trial_corrections(-1.0, d0, -field_p, -field_u, -base_p, -base_u)
    assert m["between"] == pytest.approx(t["between"]) and m["within"] == pytest.approx(t["within"])


def test_figS1_unperturbed_hand_corrects_with_one_cursor_only(tmp_path):
    # 200 noisy trials (the reproduction's count): the claims' statistics; the rest is noise-free
    res = run("diedrichsen2007-figS1", tmp_path, trials=200)
    m = res.metrics
    assert abs(m["between_correction_two_cursor"]) < 1e-12          # exactly independent hands
    # one cursor: against the field (positive), 0.040 at the defaults: a share of the uncorrected
    # perturbation; as response sizes its peak displacement is 0.53 and its peak lateral-velocity
    # change 0.50 of the perturbed hand's
    assert m["between_correction_one_cursor"] > 0.02
    assert m["between_peak_ratio_one_cursor"] > 0.3 and m["between_peak_velocity_ratio_one_cursor"] > 0.3
    # the perturbed hand removes > 90 % of the uncorrected perturbation (0.912, 0.917), a bit
    # less with one cursor, where the other hand shares the correction
    assert 0.85 < m["within_correction_one_cursor"] < m["within_correction_two_cursor"] < 1.0
    # the noisy trials estimate the noise-free measures (the model is linear): within 3 s.e.
    for c in ("one", "two"):
        for d in ("leftward", "rightward"):
            for q in ("within", "between"):
                se = m[f"trial_{q}_correction_se_{c}_cursor_{d}"]
                assert 0 < se and abs(m[f"trial_{q}_correction_{c}_cursor_{d}"] - m[f"{q}_correction_{c}_cursor_{d}"]) < 3 * se
    # the field sign only mirrors the response (the model is symmetric in x)
    assert m["peak_lateral_displacement_one_cursor_leftward_m"] == pytest.approx(
        m["peak_lateral_displacement_one_cursor_rightward_m"], rel=1e-9)
    assert res.all_held, [c for c in res.claims if not c.ok]


def test_figS3_stiffness_trends(tmp_path):
    res = run("diedrichsen2007-figS3", tmp_path, trials=2)
    m = res.metrics
    w, b = np.asarray(m["within_vs_stiffness"]), np.asarray(m["between_vs_stiffness"])
    assert len(w) == len(b) == len(m["stiffness_values"]) == 11
    # deterministic: strictly monotone, and over a wide range (0 -> 3200 N/m)
    assert np.all(np.diff(w) > 0) and np.all(np.diff(b) < 0)
    assert np.all(np.diff(m["within_vs_stiffness_two_cursor"]) > 0)
    assert w[0] < 0.5 < 0.99 < w[-1] and b[0] > 0.1 > 0.01 > b[-1] > 0
    assert max(abs(v) for v in m["between_vs_stiffness_two_cursor"]) < 1e-12
    assert max(m["trend_spearman_p"].values()) < 0.01
    assert res.all_held, [c for c in res.claims if not c.ok]


def test_fit_reproduction_recovers_the_stiffness(tmp_path):
    # 1,000 trials: the mean trace's sampling error gives the fit a standard error of ~1.8 N/m
    # (1.4 %); over 34 seeds the error in units of it had mean 0.1 and s.d. 0.9 (calibrated)
    res = run("diedrichsen2007-fit", tmp_path, trials=1000)
    m = res.metrics
    assert m["true_stiffness"] == 129.9
    assert m["fit_error_se"] == pytest.approx((m["fitted_stiffness"] - 129.9) / m["fitted_stiffness_se"], rel=1e-12)
    assert abs(m["fit_error_se"]) < 3
    assert [c.kind for c in res.claims] == ["check"]
    assert res.all_held


# --- the fit and its command ---------------------------------------------------------------
@pytest.fixture(scope="module")
def clean_trace(plant, policies):
    r = de.field_response(policies["two"], plant, field_gain=5.0, stiffness=129.9)
    return r.time, r.field[:, plant.index["L.v"][0]]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_fit_recovers_a_known_stiffness_from_noisy_data(plant, policies, clean_trace, seed):
    t, v = clean_trace
    # white noise of s.d. 0.02 m/s, 18 % of the 0.11 m/s peak; errors were < 1 % over 10 seeds
    noisy = v + np.random.default_rng(seed).normal(0.0, 0.02, v.size)
    res = sf.fit_stiffness(t, noisy, field_gain=5.0, policy=policies["two"], plant=plant)
    assert res.stiffness == pytest.approx(129.9, rel=0.05)
    assert not res.at_bound and res.rms_residual == pytest.approx(0.02, rel=0.3)
    # R² = 1 - SSE/SST: the noise variance is (0.02 / 0.10)² = 4 % of the trace's: R² 0.96-0.97 (> 0.8)
    assert res.r_squared > 0.8


def test_fit_to_data_the_model_cannot_describe_warns(tmp_path, clean_trace, capsys):
    """Data that are noise alone: any stiffness fits badly; the command still writes the
    result but warns with the fraction of variance explained."""
    t, _ = clean_trace
    noise = np.random.default_rng(0).normal(0.0, 0.05, t.size)
    data = _write(tmp_path / "noise.csv", "time_s,lateral_velocity_m_s", list(zip(t, noise)))
    args, _ = _parse(["fit-stiffness", str(data)])
    assert args.func(args) == 0
    captured = capsys.readouterr()
    assert "R² " in captured.out and "warning: the fitted model explains only" in captured.err


def _parse(argv):
    parser = argparse.ArgumentParser(prog="mjofc")
    sub = parser.add_subparsers(dest="command")
    p = script.add_parser(sub)
    return parser.parse_args(argv), p


def _write(path, header, rows):
    path.write_text(header + "\n" + "\n".join(",".join(str(c) for c in r) for r in rows) + "\n")
    return path


def test_fit_stiffness_command_writes_the_fit(tmp_path, clean_trace, capsys):
    t, v = clean_trace
    data = _write(tmp_path / "data.csv", "time_s,lateral_velocity_m_s,extra", [(a, b, 1) for a, b in zip(t, v)])
    args, p = _parse(["fit-stiffness", str(data), "--out", str(tmp_path / "out")])
    assert args.func(args) == 0
    saved = json.loads((tmp_path / "out" / "fit.json").read_text())
    assert saved["stiffness_n_per_m"] == pytest.approx(129.9, rel=1e-3)   # noise-free data
    assert (tmp_path / "out" / "fit.png").stat().st_size > 10_000
    assert "fitted stiffness: 129.9" in capsys.readouterr().out
    # every option documents itself
    assert all(a.help for a in p._actions if not isinstance(a, argparse._HelpAction))


@pytest.mark.parametrize("header, rows, message", [
    ("time_s,velocity", [(0.01 * i, 0.0) for i in range(20)],
     "missing column(s) lateral_velocity_m_s"),
    ("time_s,lateral_velocity_m_s", [(0.01 * i, 0.0) for i in range(10)] + [(0.05, 0.0)] + [(0.2 + 0.01 * i, 0) for i in range(5)],
     "time_s must increase strictly: sample 10 (0.05 s) does not follow sample 9 (0.09 s)"),
    ("time_s,lateral_velocity_m_s", [(0.01 * i, "nan" if i == 3 else 0.0) for i in range(20)],
     "lateral_velocity_m_s has 1 NaN/inf or missing value(s), the first at sample 3"),
    ("time_s,lateral_velocity_m_s", [(0.01 * i, "" if i == 4 else 0.0) for i in range(20)],
     "lateral_velocity_m_s has 1 NaN/inf or missing value(s), the first at sample 4"),
    ("time_s,lateral_velocity_m_s", [(0.01 * i, 0.0) for i in range(5)],
     "too few samples for the stiffness fit: 5; need at least 10"),
    ("time_s,lateral_velocity_m_s", [(0.01 * i, "fast" if i == 2 else 0.0) for i in range(20)],
     "line 4, column lateral_velocity_m_s: 'fast' is not a number"),
    ("time_s,lateral_velocity_m_s", [(0.1 * i, 0.0) for i in range(20)],
     "time_s must lie within the simulated movement, 0 to 0.9 s"),
])
def test_bad_data_files_are_refused_and_nothing_is_written(tmp_path, header, rows, message):
    data = _write(tmp_path / "bad.csv", header, rows)
    out = tmp_path / "out"
    args, _ = _parse(["fit-stiffness", str(data), "--out", str(out)])
    with pytest.raises(ValueError) as exc:
        args.func(args)
    assert message in str(exc.value)
    assert not out.exists()


def test_missing_data_file_and_bad_bounds(tmp_path):
    args, _ = _parse(["fit-stiffness", str(tmp_path / "none.csv")])
    with pytest.raises(FileNotFoundError, match="does not exist"):
        args.func(args)
    args, _ = _parse(["fit-stiffness", str(tmp_path / "none.csv"), "--min-stiffness", "10",
                      "--max-stiffness", "5"])
    with pytest.raises(ValueError, match="must be below --max-stiffness"):
        args.func(args)


def test_divergent_stiffness_and_field_gain_are_refused(plant, policies, clean_trace):
    with pytest.raises(ValueError, match="stiffness 25000 N/m makes the plant diverge"):
        dm.perturbed_plant(plant, stiffness=25000.0)
    with pytest.raises(ValueError, match="stiffness must be a finite number >= 0"):
        dm.perturbed_plant(plant, stiffness=-1.0)
    # b = 1,000 N·s/m drives the hand metres off: refused rather than measured
    with pytest.raises(ValueError, match="closed loop diverges with stiffness 129.9 N/m and field "
                                         "gain 1000 N·s/m: the left hand is more than 1 m"):
        de.field_response(policies["two"], plant, field_gain=1000.0)
    t, v = clean_trace
    with pytest.raises(ValueError, match="makes the plant diverge"):
        sf.fit_stiffness(t, v, field_gain=5.0, bounds=(0, 30000), policy=policies["two"], plant=plant)
    with pytest.raises(ValueError, match="field_gain must be a finite, non-zero number"):
        sf.fit_stiffness(t, v, field_gain=0.0, policy=policies["two"], plant=plant)
