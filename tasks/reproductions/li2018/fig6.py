r"""Li et al. 2018, §2.2, Fig. 6: an undetected target jump with the hand invisible (Goodale et
al. 1986), corrected by the same (K, L).

Choices (the paper leaves them open): the 50-ms blind window (both modalities off) is 0–50 ms
(movement starts at t = 0); the target jumps 0.05 m away from the hand at its midpoint, 25 ms.
"""

from __future__ import annotations

import numpy as np

from .. import Claim, reproduction
from .common import (ARM_DISTANCE, DT, ENDPOINT_TIME, PROPRIO, VISION, Condition, arm_jump, arm_state, durations,
                     fingerprint, fingerprint_claim, policy, simulate_conditions, velocity_features)
from .figures import plot_fig6

# --- parameters (Li et al. 2018, §2.2, Fig. 6; choices in the module docstring) --------------
FIG6_JUMP = 0.05               # m, away from the hand
BLIND = (0.0, 0.05)            # s, both modalities off; the jump at the midpoint
FIG6_WINDOW = 1.2              # s


# --- build -----------------------------------------------------------------------------------
def blind_conditions():
    """No jump and a jump inside the blind window, hand invisible throughout."""
    x0 = arm_state(-ARM_DISTANCE)
    gates = ((VISION, 0.0, FIG6_WINDOW), (PROPRIO, *BLIND))
    mid = (BLIND[0] + BLIND[1]) / 2
    return [Condition("nojump", x0, FIG6_WINDOW, gates),
            Condition("jump", x0, FIG6_WINDOW, gates, (arm_jump(mid, FIG6_JUMP),))]


@reproduction("li2018-fig6", title="Undetected target jump with the hand invisible (Fig. 6)",
              source="Li, Mazzoni, Song & Qian 2018, §2.2, Fig. 6 (Goodale et al. 1986)", trials=1000, plants=("linear", "mujoco"))
def fig6(ctx):
    """Hand invisible throughout (K_vision = 0); both modalities off for 0–50 ms, during which
    the target jumps 0.05 m away (at 25 ms); jump versus no jump."""
    pol = policy("arm")
    conds = blind_conditions()
    res = simulate_conditions(pol, conds, ctx.trials, [[ctx.seed, 30, i] for i in range(2)], quick=ctx.quick, plant=ctx.plant)

    # measure
    k_end = int(round(ENDPOINT_TIME / DT))
    metrics = {}
    mv = {}
    for c, r in zip(conds, res):
        e_end = r["e"][:, k_end]
        d = durations(np.abs(r["v"]))
        mv[c.name] = r["v"].mean(0)
        f = velocity_features(mv[c.name])
        metrics[f"final_error_{c.name}_m"] = float(np.mean(np.abs(e_end)))
        metrics[f"final_bias_{c.name}_m"] = float(e_end.mean())
        metrics[f"duration_{c.name}_s"] = float(np.mean(d[np.isfinite(d)]))
        metrics[f"peak_velocity_{c.name}"] = f["peak_velocity"]
        metrics[f"velocity_peaks_{c.name}"] = len(f["peaks"])
    metrics["velocity_profile_correlation"] = float(np.corrcoef(mv["jump"], mv["nojump"])[0, 1])
    metrics["policy_fingerprint"] = fingerprint(pol)
    plot_fig6(ctx, conds, res, BLIND)

    # claims
    dd = abs(metrics["duration_jump_s"] - metrics["duration_nojump_s"]) / metrics["duration_nojump_s"]
    claims = [
        # corrected: the mean end point lies within 10 % of the jump of the new target, and the
        # end-point error is no larger than 1.25× that without a jump (s.e. ≈ 2–3 % at 1,000 trials)
        Claim("the undetected jump is corrected",
              abs(metrics["final_bias_jump_m"]) < 0.1 * FIG6_JUMP
              and metrics["final_error_jump_m"] < 1.25 * metrics["final_error_nojump_m"],
              f"mean end point {1e3 * metrics['final_bias_jump_m']:+.2f} mm from the new target (jump "
              f"{1e3 * FIG6_JUMP:.0f} mm); mean |error| {1e3 * metrics['final_error_jump_m']:.2f} vs "
              f"{1e3 * metrics['final_error_nojump_m']:.2f} mm without a jump"),
        # similar: durations within 10 %, velocity profiles correlated > 0.95, one peak each
        Claim("kinematics with and without the jump stay similar",
              dd < 0.10 and metrics["velocity_profile_correlation"] > 0.95
              and metrics["velocity_peaks_jump"] == metrics["velocity_peaks_nojump"] == 1,
              f"durations {metrics['duration_jump_s']:.3f} vs {metrics['duration_nojump_s']:.3f} s; "
              f"velocity correlation {metrics['velocity_profile_correlation']:.3f}; peaks "
              f"{metrics['velocity_peaks_jump']}/{metrics['velocity_peaks_nojump']}"),
        fingerprint_claim([r["fingerprint"] for r in res]),
    ]
    return metrics, claims
