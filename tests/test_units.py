"""Physical units (:mod:`mjofc.models.units`): the conversions, and the reaches' model at any time step.

A builder that states its noises and weights per second (densities, diffusions, weights per s,
latencies in s) gives the same movement at Δt = 10 ms and 5 ms: the same end-point s.d. and
the same mean cost on MuJoCo within Monte Carlo error (criterion: the difference is within 3
combined standard errors; s.e. of a s.d. σ/√(2(n−1)), of a mean s/√n). A noise or weight left
per step would change with Δt by √2 or 2 and fail it.

The mean paths are printed, not asserted: the point mass's differs by about 2 mm between 10 and
5 ms (and 1.2 mm between 5 and 2.5 ms: the first-order discretization of the plant and of the
held command, not a unit), the arm's by 0.8 mm without the design process noise and 3 mm with it.
"""

import math

import numpy as np
import pytest

from mjofc.models import units


def test_conversions():
    assert units.sd_per_step(0.02, 0.01) == 0.2          # density 0.02 √s: 20 % per 10-ms step
    assert units.sd_per_step(0.02, 0.005) == pytest.approx(0.2 * math.sqrt(2))
    assert units.increment_sd(2.0, 0.01) == 0.2          # 2 rad/s per √s: 0.2 rad/s per 10-ms step
    assert units.increment_sd(2.0, 0.005) == pytest.approx(0.2 / math.sqrt(2))
    assert units.reading_sd(0.4, units.DT_REF) == 0.4    # exact at the reference step
    assert units.reading_sd(0.4, 0.005) == pytest.approx(0.4 * math.sqrt(2))
    assert units.weight_per_step(1e-3, 0.01) == 1e-5
    assert units.hold_steps(0.1, 0.005) == 20 and units.delay_steps(0.03, 0.005) == 6
    # the same information per second: variance per step / Δt of a reading, Δt · variance of a step's sample
    for dt in (0.01, 0.005, 0.001):
        assert units.sd_per_step(0.02, dt) ** 2 * dt == pytest.approx(0.02 ** 2)
        assert units.increment_sd(2.0, dt) ** 2 / dt == pytest.approx(4.0)
    with pytest.raises(ValueError, match="at least one time step"):
        units.hold_steps(0.001, 0.01)
    with pytest.raises(ValueError, match="whole number"):
        units.delay_steps(0.015, 0.01)
    with pytest.raises(ValueError, match="time step dt"):
        units.weight_per_step(1.0, 0.0)


def test_builders_at_the_reference_step_are_the_per_step_model():
    """At 10 ms the physical defaults are the per-step values the reaches always had."""
    from mjofc.tasks.experiments.reaching import SENSOR_SD, point_mass_reach

    r = point_mass_reach()
    assert r.model.opt.timestep == 0.01
    assert np.array_equal(r.policy.problem.R, 1e-4 / 51 * np.eye(2))  # T&J's R = r/N, N = 51
    assert r.lqg.motor_noise.sigma == 0.4
    assert np.array_equal(np.sqrt(np.diag(r.lqg.sensor_cov)), 0.4 * np.array([0.01, 0.01, 0.1, 0.1, 1.0, 1.0]))
    assert SENSOR_SD[0] == 0.005


def _run(build, dt, n, seed, **options):
    from mjofc.tasks.sim.closed_loop import run_closed_loop

    r = build(timestep=dt, **options)
    assert r.model.opt.timestep == dt
    out = run_closed_loop(r.lqg, r.model, r.policy, n, np.random.default_rng(seed))
    return out.hand["hand"][:, :, :2], out.cost


def _same_within_mc(build, n, **options):
    (h1, c1), (h2, c2) = _run(build, 0.01, n, 1, **options), _run(build, 0.005, n, 2, **options)
    sd1, sd2 = h1[:, -1].std(0, ddof=1), h2[:, -1].std(0, ddof=1)
    se_sd = np.hypot(sd1, sd2) / math.sqrt(2 * (n - 1))
    se_c = math.hypot(c1.std(ddof=1), c2.std(ddof=1)) / math.sqrt(n)
    path = np.linalg.norm(h1.mean(0) - h2.mean(0)[::2], axis=1).max()
    print(f"end sd 10 ms {sd1} 5 ms {sd2} (combined s.e. {se_sd}); mean cost {c1.mean():.5g} "
          f"vs {c2.mean():.5g} (combined s.e. {se_c:.3g}); max mean-path difference {path * 1e3:.2f} mm")
    assert np.all(np.abs(sd1 - sd2) <= 3 * se_sd)
    assert abs(c1.mean() - c2.mean()) <= 3 * se_c
    return path


def test_point_mass_same_at_5_ms_fast():
    from mjofc.tasks.experiments.reaching import point_mass_reach

    _same_within_mc(point_mass_reach, 200)


@pytest.mark.slow
@pytest.mark.parametrize("builder, options", [("point_mass_reach", {}), ("arm_reach", {"model_noise": 0.0})])
def test_reach_same_at_5_ms(builder, options):
    """The arm without the estimator's design process noise: with it (``model_noise`` 2 rad/s per
    √s) the realized cost still grows as Δt shrinks (the linear model's prediction 7.72, 8.62,
    9.43 at 10, 5, 2.5 ms), a dependence on Δt that the unit conversion does not remove."""
    from mjofc.tasks.experiments import reaching

    _same_within_mc(getattr(reaching, builder), 800, **options)
