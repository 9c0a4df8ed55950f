r"""Li et al. 2018, §2.2, Figs 4–5: a target 0.5 m away jumps 0.1 m farther (Fig. 4) or nearer
(Fig. 5) at 0.1, 0.2, 0.3 or 0.4 s; the same (K, L) drives every condition.

Choices (the paper leaves them open): the no-jump rows put the target at the final distance,
0.6 m (Fig. 4 caption: "the no-jump condition with a distance of 0.6 m"; Fig. 5 "identical
format": 0.4 m). Durations, peaks and plateaus as in :mod:`.common`.
"""

from __future__ import annotations

import numpy as np

from .. import Claim, reproduction
from .common import (ARM_DISTANCE, Condition, arm_jump, arm_state, durations, fingerprint, fingerprint_claim, policy,
                     simulate_conditions, velocity_features)
from .figures import plot_jumps

# --- parameters (Li et al. 2018, §2.2, Figs 4–5) ----------------------------------------------
JUMP = 0.1                     # m
JUMP_TIMES = (0.1, 0.2, 0.3, 0.4)  # s
FIG45_WINDOW = 1.5             # s
DIRECTIONS = {"far": 1.0, "near": -1.0}


# --- build -----------------------------------------------------------------------------------
def jump_conditions(direction: str):
    """No jump (target at the final distance, Fig. 4 caption) then jumps at 0.1 … 0.4 s."""
    s = DIRECTIONS[direction]
    conds = [Condition(f"{direction}-nojump", arm_state(-(ARM_DISTANCE + s * JUMP)), FIG45_WINDOW)]
    conds += [Condition(f"{direction}-{tj:.1f}", arm_state(-ARM_DISTANCE), FIG45_WINDOW, (), (arm_jump(tj, s * JUMP),))
              for tj in JUMP_TIMES]
    return conds


def jump_seeds(ctx, direction):
    """The seeds of :func:`jump_conditions` (Figs 7–9 reuse the far-jump trials)."""
    return [[ctx.seed, 20 + int(DIRECTIONS[direction] > 0), i] for i in range(1 + len(JUMP_TIMES))]


@reproduction("li2018-fig4-5", title="Target jumps farther/nearer at 0.1–0.4 s, one policy (Figs 4–5)",
              source="Li, Mazzoni, Song & Qian 2018, §2.2, Figs 4–5", trials=1000, plants=("linear", "mujoco"))
def fig4_5(ctx):
    """A target 0.5 m away jumps 0.1 m farther (Fig. 4) or nearer (Fig. 5) at 0.1–0.4 s."""
    pol = policy("arm")
    metrics = {"jump_times_s": [0.0, *JUMP_TIMES]}
    fps = []
    for direction in DIRECTIONS:
        # simulate every condition with the one policy, then measure and plot
        conds = jump_conditions(direction)
        res = simulate_conditions(pol, conds, ctx.trials, jump_seeds(ctx, direction), quick=ctx.quick, plant=ctx.plant)
        fps += [r["fingerprint"] for r in res]
        f = [velocity_features(r["v"].mean(0)) for r in res]
        d = [durations(np.abs(r["v"])) for r in res]
        metrics[f"mean_duration_s_{direction}"] = [float(np.mean(x[np.isfinite(x)])) for x in d]
        metrics[f"unsettled_trials_{direction}"] = [int(np.isinf(x).sum()) for x in d]
        metrics[f"mean_velocity_peaks_{direction}"] = [len(x["peaks"]) for x in f]
        metrics[f"mean_velocity_plateaus_{direction}"] = [len(x["shoulders"]) for x in f]
        metrics[f"peak_mean_velocity_{direction}"] = [x["peak_velocity"] for x in f]
        plot_jumps(ctx, 4 if direction == "far" else 5, conds, res, ARM_DISTANCE + DIRECTIONS[direction] * JUMP)
    metrics["nojump_distance_m"] = {d: ARM_DISTANCE + s * JUMP for d, s in DIRECTIONS.items()}
    metrics["policy_fingerprint"] = fingerprint(pol)

    # claims
    def irregular(direction, i):
        return metrics[f"mean_velocity_peaks_{direction}"][i] >= 2 or metrics[f"mean_velocity_plateaus_{direction}"][i] >= 1

    late = [JUMP_TIMES.index(0.3) + 1, JUMP_TIMES.index(0.4) + 1]
    early = JUMP_TIMES.index(0.1) + 1
    detail = "; ".join(f"{d}: peaks {metrics[f'mean_velocity_peaks_{d}']}, plateaus {metrics[f'mean_velocity_plateaus_{d}']}"
                       for d in DIRECTIONS) + " (no jump, 0.1 … 0.4 s)"
    dur_detail = "; ".join(f"{d}: " + ", ".join(f"{x:.3f}" for x in metrics[f"mean_duration_s_{d}"]) for d in DIRECTIONS)
    claims = [
        Claim("an early jump (0.1 s) keeps a single smooth peak in the mean velocity",
              all(metrics[f"mean_velocity_peaks_{d}"][i] == 1 and metrics[f"mean_velocity_plateaus_{d}"][i] == 0
                  for d in DIRECTIONS for i in (0, early)), detail),
        *[Claim(f"late {d} jumps (0.3, 0.4 s) show a plateau or a second peak",
                all(irregular(d, i) for i in late), detail) for d in DIRECTIONS],
        Claim("late jumps (0.3, 0.4 s) take longer than no jump and an early (0.1 s) jump",
              all(min(metrics[f"mean_duration_s_{d}"][i] for i in late) >
                  max(metrics[f"mean_duration_s_{d}"][0], metrics[f"mean_duration_s_{d}"][early]) for d in DIRECTIONS),
              "mean durations (s), no jump, 0.1 … 0.4: " + dur_detail),
        fingerprint_claim(fps),
    ]
    return metrics, claims
