"""Closed-loop steps/s on the MuJoCo two-link arm against raw ``Batch.step`` steps/s.

One run, side by side: 1,000 trials of the arm with delayed noisy sensors (4-step delay),
signal-dependent motor noise, a 13 N·s/m curl field through ``xfrc_applied``, time-varying
gains and the time-varying model A[t] of the arm linearized along its path (``arm_reach``'s default),
versus the same batch stepped with no controller. Prints the ratio as its last line,
``ratio=<number>`` (closed loop / raw; 1 would mean the controller costs nothing).

    python scripts/bench_closed_loop.py [--trials 1000] [--steps 60]
"""

from __future__ import annotations

import argparse
import time

import mujoco
import mujoco.batch
import numpy as np

from mjofc.tasks.sim.closed_loop import run_closed_loop
from mjofc.tasks.sim.perturbations import VelocityField, curl_field
from mjofc.tasks.experiments.reaching import arm_reach


def main(argv=None) -> float:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=60)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args(argv)
    reach = arm_reach(duration=(args.steps - 1) * 0.01, delay_steps=4, second_order_muscle=True)
    m, lqg, pol = reach.model, reach.lqg, reach.policy
    field = VelocityField(body="forearm", site="hand", matrix=curl_field(13.0))
    T, N = args.trials, args.steps
    best_cl, best_raw = np.inf, np.inf
    batch = mujoco.batch.Batch(m, T, persistent=True)  # the same batch for both, built once
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        run_closed_loop(lqg, m, pol, T, np.random.default_rng(0), perturbations=(field,), batch=batch)
        best_cl = min(best_cl, time.perf_counter() - t0)
        t0 = time.perf_counter()
        batch.reset()  # the closed loop resets the batch too: both sides time it
        for _ in range(N - 1):
            batch.step(stage=mujoco.mjtStage.mjSTAGE_ACC)
        best_raw = min(best_raw, time.perf_counter() - t0)
    steps = T * (N - 1)
    cl, raw = steps / best_cl, steps / best_raw
    print(f"two-link arm, {T} trials x {N - 1} steps (best of {args.repeats})")
    print(f"closed loop (sensors, delay, noise, curl field, time-varying L/K): {cl:,.0f} steps/s")
    print(f"raw Batch.step (same batch, stage ACC, no controller):           {raw:,.0f} steps/s")
    ratio = cl / raw
    print(f"ratio={ratio:.3f}")
    return ratio


if __name__ == "__main__":
    main()
