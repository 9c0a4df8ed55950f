"""The batched closed loop on MuJoCo against raw stepping, and how its rate scales.

    python -m mjofc.scripts.bench_closed_loop [--trials 1000] [--steps 60] [--repeats 5] [--nthread 0] [--quick]

The closed loop is the two-link arm of ``arm_reach`` with every feature on: a 4-step sensory
delay, sensor noise, signal-dependent motor noise, a second-order muscle, the estimator with
time-varying L[t], K[t] and the model A[t] linearized along the path; once with a 13 N·s/m curl
field on the hand (``xfrc_applied``), once without. Raw stepping is the same batch of arms with
no controller (reset, the start posture, ``N - 1`` steps), by four routes:

* ``Batch.step`` of a persistent batch (one ``MjData`` per trial) with ``mj_forward`` of every
  new state (``stage=mjSTAGE_ACC``), the route the closed loop used to take;
* ``Batch.step`` of the closed loop's own route (:func:`~mjofc.tasks.sim.closed_loop.stepping`:
  a batch with per-thread ``MjData``, ``stage`` ``mjSTAGE_VEL`` with the field, ``mjSTAGE_NONE``
  without) — the ratio "closed loop / raw stepping" is against this one;
* ``Batch.rollout`` of the ``N - 1`` steps in one call (open loop: a lower bound on the time);
* a plain Python loop of ``mj_step`` over one reused ``MjData`` per trial, trial after trial.

The six-muscle arm (``two_link_arm_muscles`` with its linear first-order activation, ``tau`` =
40 ms) and the torque arm each make a 10-cm rightward reach of the generic ``reach`` task (the
bounded iterative LQG, task-space costs, its default noises and delays): the time of each plan
(the driver's iterations, once, untimed warm-up first) and the muscle arm's closed-loop rate,
beside the torque arm's reach at the same trial count.

Then the time of a closed-loop step split into the ``Batch.step`` call and the rest (the
estimator, the sensor models, the noise draws, the records and the checks, in numpy, with the
run's set-up): with raw stepping's time R per step and the rest's time E, the ratio closed loop /
raw stepping is at most R / (R + E), as long as ``Batch.step`` inside the loop takes no less
than R. Then the closed loop's rate at 100 trials over its rate at
``--trials``, and the telescopic pole (Todorov & Jordan 2002 Sim 7, no sensory delay, so the
``mjSTAGE_ACC`` route) at M = 10 and M = 20 segments over M = 3 (trial-steps/s, ``--pole-trials``
trials). Each repeat runs every item once, in turn; the numbers are medians over the repeats,
in trial-steps per second, with the load average beside them: on a shared machine the absolute
figures move with the load, the ratios much less. The last line is
``ratio=<closed loop with the field / its raw stepping>``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
import warnings

import mujoco
import mujoco.batch
import numpy as np

from mjofc.tasks.experiments import reach as reach_task
from mjofc.tasks.experiments.reaching import arm_reach, pole_targets
from mjofc.tasks.sim.closed_loop import run_closed_loop, stepping
from mjofc.tasks.sim.perturbations import VelocityField, curl_field
from mjofc.tasks.sim.runtime import Sensorimotor

__all__ = ["main", "raw_batch", "route"]


def _load() -> str:
    return "load average %.2f %.2f %.2f" % os.getloadavg()


def route(reach, perturbations=()) -> mujoco.mjtStage:
    """The stage the closed loop of ``reach`` steps MuJoCo at with ``perturbations``
    (:func:`~mjofc.tasks.sim.closed_loop.stepping`)."""
    return stepping(reach.lqg, reach.model, Sensorimotor(reach.lqg, reach.model, 1, perturbations=perturbations))


def raw_batch(model, lin, T: int, N: int, nthread: int, persistent: bool, stage):
    """A run of raw stepping: ``T`` arms from the start posture, ``N - 1`` ``Batch.step`` calls at
    ``stage``, no controller (the closed loop's outputs bound, as it binds them)."""
    b = mujoco.batch.Batch(model, T, nthread=nthread, persistent=persistent)
    b.bind("sensordata"), b.bind("xipos")  # the outputs the closed loop binds, copied after each call
    qpos = b.bind("qpos")

    def run():
        b.reset(stage=mujoco.mjtStage.mjSTAGE_NONE)
        qpos[:] = lin.qpos0
        b.forward()
        for _ in range(N - 1):
            b.step(stage=stage)
    return run


def _raw_rollout(model, lin, T: int, N: int, nthread: int):
    b = mujoco.batch.Batch(model, T, nthread=nthread)
    qpos = b.bind("qpos")

    def run():
        b.reset(stage=mujoco.mjtStage.mjSTAGE_NONE)
        qpos[:] = lin.qpos0
        b.rollout(N - 1, record=("qpos", "sensordata"))
    return run


def _raw_mj_step(model, lin, T: int, N: int):
    datas = [mujoco.MjData(model) for _ in range(T)]

    def run():
        for d in datas:
            mujoco.mj_resetData(model, d)
            d.qpos[:] = lin.qpos0
            for _ in range(N - 1):
                mujoco.mj_step(model, d)
    return run


def _closed(reach, T: int, perturbations, nthread: int, n_steps=None):
    def run():
        run_closed_loop(reach.lqg, reach.model, reach.policy, T, np.random.default_rng(0), n_steps=n_steps,
                        perturbations=perturbations, nthread=nthread)
    return run


class _TimedBatch(mujoco.batch.Batch):
    """A batch that adds the seconds spent in its ``step`` calls to ``spent``."""

    def step(self, *args, **kwargs):
        t0 = time.perf_counter()
        super().step(*args, **kwargs)
        self.spent += time.perf_counter() - t0


def _split(reach, T: int, perturbations, nthread: int, repeats: int) -> tuple[float, float]:
    """Medians over ``repeats`` closed-loop runs of the µs per step spent in ``Batch.step`` and
    outside it (the estimator, the sensor models, the noise draws, the records, the checks, the
    run's set-up). The runs reuse one batch, so the set-up here includes its reset and not the
    construction of a new batch, which the timed closed-loop items pay."""
    m = reach.model
    b = _TimedBatch(m, T, nthread=nthread, persistent=route(reach, perturbations) == mujoco.mjtStage.mjSTAGE_ACC)
    inside, outside = [], []
    steps = reach.policy.L.shape[0]
    for _ in range(repeats + 1):  # the first: warm-up
        b.spent = 0.0
        t0 = time.perf_counter()
        run_closed_loop(reach.lqg, m, reach.policy, T, np.random.default_rng(0), perturbations=perturbations,
                        batch=b)
        total = time.perf_counter() - t0
        inside.append(b.spent / steps * 1e6)
        outside.append((total - b.spent) / steps * 1e6)
    return statistics.median(inside[1:]), statistics.median(outside[1:])


def _reach_plan(plant: str, N: int, **options):
    """The ``reach`` task's plan of a 10-cm rightward reach of ``N`` time points on ``plant``:
    (the TaskReach, seconds of the build: linearizations and the iterative LQG)."""
    duration = (N - 1) * 0.01
    kw = dict(target=(0.1, 0.0), duration=duration, hold=min(0.1, duration / 3), **options)
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the driver's own warning; its verdict is printed
        built = reach_task.build(plant, **kw)
    return built, time.perf_counter() - t0


def main(argv=None) -> float:
    ap = argparse.ArgumentParser(prog="python -m mjofc.scripts.bench_closed_loop", description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=60)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--nthread", type=int, default=0, help="threads of the batches (0: all CPUs, the default)")
    ap.add_argument("--pole-trials", type=int, default=200)
    ap.add_argument("--quick", action="store_true", help="small sizes, one repeat, no pole (a smoke test)")
    args = ap.parse_args(argv)
    if args.quick:
        args.trials, args.steps, args.repeats, args.pole_trials = 20, 10, 1, 0
    T, N, nt = args.trials, args.steps, args.nthread
    small = min(100, T)
    print(f"{_load()}; {os.cpu_count()} CPUs; mujoco {mujoco.__version__}; nthread={nt}")
    reach = arm_reach(duration=(N - 1) * 0.01, delay_steps=4, second_order_muscle=True)
    m, lin = reach.model, reach.lqg.lin
    field = (VelocityField(body="forearm", site="hand", matrix=curl_field(13.0)),)
    stage = {"field": route(reach, field), "no field": route(reach)}
    acc = mujoco.mjtStage.mjSTAGE_ACC
    items = {  # name: (run, trials, steps)
        "raw Batch.step, persistent, stage ACC": (raw_batch(m, lin, T, N, nt, True, acc), T, N),
        "raw Batch.step, route with the field": (raw_batch(m, lin, T, N, nt, False, stage["field"]), T, N),
        "raw Batch.step, route without": (raw_batch(m, lin, T, N, nt, False, stage["no field"]), T, N),
        "raw Batch.rollout": (_raw_rollout(m, lin, T, N, nt), T, N),
        "raw mj_step loop, MjData per trial": (_raw_mj_step(m, lin, T, N), T, N),
        "closed loop, curl field": (_closed(reach, T, field, nt), T, N),
        "closed loop, no field": (_closed(reach, T, (), nt), T, N),
        f"closed loop, curl field, {small} trials": (_closed(reach, small, field, nt), small, N),
        f"closed loop, no field, {small} trials": (_closed(reach, small, (), nt), small, N),
    }
    _reach_plan("two_link_arm", N)  # warm-up: the driver's kernels
    plans = {name: _reach_plan(plant, N, **opts) for name, plant, opts in
             (("torque arm", "two_link_arm", {}), ("muscle arm", "two_link_arm_muscles", {"tau": 0.04}))}
    for name, (built, _) in plans.items():
        items[f"closed loop, reach task, {name}"] = (_closed(built, T, (), nt), T, N)
    poles = {}
    if args.pole_trials:
        for M in (3, 10, 20):
            pole = pole_targets(M)
            poles[M] = f"closed loop, pole M = {M}"
            items[poles[M]] = (_closed(pole, args.pole_trials, (), nt), args.pole_trials, pole.policy.L.shape[0] + 1)
    times = {k: [] for k in items}
    for run, _, _ in items.values():
        run()  # warm-up
    for _ in range(args.repeats):
        for k, (run, _, _) in items.items():
            t0 = time.perf_counter()
            run()
            times[k].append(time.perf_counter() - t0)
    rate = {k: items[k][1] * (items[k][2] - 1) / statistics.median(v) for k, v in times.items()}
    print(f"two-link arm, {T} trials x {N - 1} steps, median of {args.repeats} (routes: with the field "
          f"{stage['field'].name}, without {stage['no field'].name}); {_load()}")
    for k, r in rate.items():
        print(f"  {k:44s} {r:12,.0f} trial-steps/s")
    cl, cl0 = rate["closed loop, curl field"], rate["closed loop, no field"]
    print("ratios (of the medians):")
    for name, raw in (("raw stepping (its route)", None), ("raw Batch.step persistent ACC", "raw Batch.step, persistent, stage ACC"),
                      ("raw Batch.rollout", "raw Batch.rollout"), ("raw mj_step loop", "raw mj_step loop, MjData per trial")):
        with_f = cl / rate[raw or "raw Batch.step, route with the field"]
        without = cl0 / rate[raw or "raw Batch.step, route without"]
        print(f"  closed loop / {name:30s} field {with_f:5.2f}   no field {without:5.2f}")
    print(f"  closed loop rate at {small} trials / at {T}:       field "
          f"{rate[f'closed loop, curl field, {small} trials'] / cl:5.2f}   no field "
          f"{rate[f'closed loop, no field, {small} trials'] / cl0:5.2f}")
    for name, pert in (("curl field", field), ("no field", ())):
        inside, outside = _split(reach, T, pert, nt, args.repeats)
        print(f"  closed loop, {name}, per step at {T} trials: Batch.step {inside:6.0f} µs, the rest "
              f"{outside:5.0f} µs with the run's set-up (share {outside / (inside + outside):.2f})")
    print(f"  muscle arm / torque arm, reach task, closed loop, no field, {T} trials: "
          f"{rate['closed loop, reach task, muscle arm'] / rate['closed loop, reach task, torque arm']:5.2f}")
    for name, (built, seconds) in plans.items():
        r = built.ilqg
        print(f"  iterative LQG plan of the reach, {name}: {seconds:.2f} s, {r.iterations} iterations, "
              f"{'converged' if r.converged else 'not converged'}")
    if poles:
        print(f"  pole M = 10 / M = 3, M = 20 / M = 3 ({args.pole_trials} trials): "
              f"{rate[poles[10]] / rate[poles[3]]:.2f}, {rate[poles[20]] / rate[poles[3]]:.2f}")
    ratio = cl / rate["raw Batch.step, route with the field"]
    print(_load())
    print(f"ratio={ratio:.3f}")
    return ratio


if __name__ == "__main__":
    main()
