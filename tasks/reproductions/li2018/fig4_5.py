r"""Li et al. 2018, §2.2, Figs 4–5: a target 0.5 m away jumps 0.1 m farther (Fig. 4) or nearer
(Fig. 5) at 0.1, 0.2, 0.3 or 0.4 s; the same (K, L) drives every condition.

Choices (the paper leaves them open): the no-jump rows put the target at the final distance,
0.6 m (Fig. 4 caption: "the no-jump condition with a distance of 0.6 m"; Fig. 5 "identical
format": 0.4 m). "Early" is the 0.1-s jump, "late" the 0.3- and 0.4-s jumps (the paper names
neither; 0.2 s is in no claim). Durations, peaks and plateaus as in :mod:`.common` (a feature
counts when it stands 3 s.e. out of the trial mean); a duration difference holds at 3 s.e.
"""

from __future__ import annotations

import numpy as np

from .. import paper, reproduction
from .common import (ARM_DISTANCE, SE_CRITERION, Condition, arm_jump, arm_state, durations, fingerprint,
                     fingerprint_claim, mean_se, policy, simulate_conditions, single_smooth_peak, velocity_features,
                     z_score)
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
    fps, feats = [], {}
    for direction in DIRECTIONS:
        # simulate every condition with the one policy, then measure and plot
        conds = jump_conditions(direction)
        res = simulate_conditions(pol, conds, ctx.trials, jump_seeds(ctx, direction), quick=ctx.quick, plant=ctx.plant)
        fps += [r["fingerprint"] for r in res]
        f = feats[direction] = [velocity_features(r["v"], r["a"]) for r in res]
        d = [durations(np.abs(r["v"])) for r in res]
        dse = [mean_se(x) for x in d]
        metrics[f"mean_duration_s_{direction}"] = [m for m, _ in dse]
        metrics[f"mean_duration_se_s_{direction}"] = [e for _, e in dse]
        metrics[f"unsettled_trials_{direction}"] = [int(np.isinf(x).sum()) for x in d]
        metrics[f"mean_velocity_peaks_{direction}"] = [len(x["peaks"]) for x in f]
        metrics[f"mean_velocity_plateaus_{direction}"] = [len(x["shoulders"]) for x in f]
        metrics[f"peak_mean_velocity_{direction}"] = [x["peak_velocity"] for x in f]
        plot_jumps(ctx, 4 if direction == "far" else 5, conds, res, ARM_DISTANCE + DIRECTIONS[direction] * JUMP)
    metrics["nojump_distance_m"] = {d: ARM_DISTANCE + s * JUMP for d, s in DIRECTIONS.items()}
    metrics["policy_fingerprint"] = fingerprint(pol)

    # claims (criteria: module docstring)
    late = [JUMP_TIMES.index(0.3) + 1, JUMP_TIMES.index(0.4) + 1]
    early = JUMP_TIMES.index(0.1) + 1
    def irregular(direction, i):
        return not single_smooth_peak(feats[direction][i])

    def longer(direction, i, j):   # condition i takes longer than j, by more than 3 s.e.
        m, e = metrics[f"mean_duration_s_{direction}"], metrics[f"mean_duration_se_s_{direction}"]
        return z_score((m[i], e[i]), (m[j], e[j]))

    detail = "; ".join(f"{d}: peaks {metrics[f'mean_velocity_peaks_{d}']}, plateaus {metrics[f'mean_velocity_plateaus_{d}']}"
                       for d in DIRECTIONS) + " (no jump, 0.1 … 0.4 s)"
    z_longer = {d: min(longer(d, i, j) for i in late for j in (0, early)) for d in DIRECTIONS}
    metrics["late_minus_early_duration_se"] = z_longer
    dur_detail = "; ".join(f"{d}: " + ", ".join(f"{x:.3f}" for x in metrics[f"mean_duration_s_{d}"])
                           + f" (late minus no/early jump ≥ {z_longer[d]:.1f} s.e.)" for d in DIRECTIONS)
    feature = "a peak or plateau counts when its prominence exceeds 3 standard errors of the trial mean"
    claims = [
        paper("an early jump (0.1 s) keeps a single smooth peak in the mean velocity, as no jump does",
              all(single_smooth_peak(feats[d][i]) for d in DIRECTIONS for i in (0, early)), detail,
              quote="When the target jumped early during reaching, the kinematics were similar to those of the no-jump "
                    "condition, with smooth and single-peaked mean velocity profiles.",
              where="§2.2, Figs 4–5",
              criterion=f"one peak and no plateau in the mean velocity of the no-jump and 0.1-s conditions, far and "
                        f"near ({feature})"),
        *[paper(f"late {d} jumps (0.3, 0.4 s) show a plateau or a second peak",
                all(irregular(d, i) for i in late), detail,
                quote="irregular mean profiles with a plateau or a second peak when the target jumped late",
                where="§3 Discussion, of Figs 4–5 (also §2.2)",
                criterion=f"a second peak or a plateau in the mean velocity of both the 0.3- and the 0.4-s {d} jump "
                          f"({feature})") for d in DIRECTIONS],
        paper("late jumps (0.3, 0.4 s) take longer than no jump and an early (0.1 s) jump",
              all(z > SE_CRITERION for z in z_longer.values()),
              "mean durations (s), no jump, 0.1 … 0.4: " + dur_detail,
              quote="movement duration is not preset but an emergent property that depends on when and where the "
                    "target jumps",
              where="§3 Discussion (of the jump experiments, Figs 4–5)",
              criterion="each late-jump mean single-trial duration exceeds the no-jump and the 0.1-s ones by more "
                        "than 3 standard errors of the difference, far and near"),
        fingerprint_claim(fps),
    ]
    return metrics, claims
