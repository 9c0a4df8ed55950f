r"""Li et al. 2018, §2.2, Fig. 6: an undetected target jump with the hand invisible (Goodale et
al. 1986), corrected by the same (K, L).

Choices (the paper leaves them open): the 50-ms blind window (both modalities off) is 0–50 ms
(movement starts at t = 0); the target jumps 0.05 m away from the hand at its midpoint, 25 ms.

Claims: "corrected" — the mean end point at 1 s, relative to its target, does not differ
between jump and no jump by 3 s.e. (no residue of the 50-mm jump is detectable; an
uncorrected jump would leave ≈ 170 s.e.). "Similar profiles" — both mean velocity profiles
are smooth and single-peaked (:func:`.common.velocity_features`: no second peak, no
plateau), the paper's own mark of kinematics similar to the no-jump condition (§2.2, early
jumps). The jump lengthens the movement slightly (it adds 5 cm), which the paper predicts
for an undetected jump (§3: a change of duration, unlike finite-horizon models);
durations and the profiles' correlation are reported, not claimed.
"""

from __future__ import annotations

import numpy as np

from .. import paper, reproduction
from .common import (ARM_DISTANCE, DT, ENDPOINT_TIME, PROPRIO, SE_CRITERION, VISION, Condition, arm_jump, arm_state,
                     durations, fingerprint, fingerprint_claim, mean_se, policy, simulate_conditions,
                     single_smooth_peak, velocity_features, z_score)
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
    mv, feats, bias = {}, {}, {}
    for c, r in zip(conds, res):
        e_end = r["e"][:, k_end]
        d = durations(np.abs(r["v"]))
        mv[c.name] = r["v"].mean(0)
        f = feats[c.name] = velocity_features(r["v"], r["a"])
        bias[c.name] = mean_se(e_end)
        metrics[f"final_error_{c.name}_m"] = float(np.mean(np.abs(e_end)))
        metrics[f"final_bias_{c.name}_m"] = float(e_end.mean())
        metrics[f"duration_{c.name}_s"] = float(np.mean(d[np.isfinite(d)]))
        metrics[f"peak_velocity_{c.name}"] = f["peak_velocity"]
        metrics[f"velocity_peaks_{c.name}"] = len(f["peaks"])
        metrics[f"velocity_plateaus_{c.name}"] = len(f["shoulders"])
        metrics[f"final_bias_se_{c.name}_m"] = bias[c.name][1]
    metrics["final_bias_difference_se"] = z_score(bias["jump"], bias["nojump"])
    metrics["velocity_profile_correlation"] = float(np.corrcoef(mv["jump"], mv["nojump"])[0, 1])
    metrics["policy_fingerprint"] = fingerprint(pol)
    plot_fig6(ctx, conds, res, BLIND)

    # claims (criteria: module docstring)
    z_bias = metrics["final_bias_difference_se"]
    claims = [
        paper("the undetected jump is corrected",
              abs(z_bias) < SE_CRITERION,
              f"mean end point {1e3 * metrics['final_bias_jump_m']:+.2f} ± {1e3 * bias['jump'][1]:.2f} mm from the new "
              f"target (jump {1e3 * FIG6_JUMP:.0f} mm), {1e3 * metrics['final_bias_nojump_m']:+.2f} ± "
              f"{1e3 * bias['nojump'][1]:.2f} mm without a jump: {z_bias:+.2f} s.e.; mean |error| "
              f"{1e3 * metrics['final_error_jump_m']:.2f} vs {1e3 * metrics['final_error_nojump_m']:.2f} mm",
              quote="corrected for the jump occurred during the 50 ms blind window",
              where="§2.2, Fig. 6",
              criterion="the mean end point at 1 s relative to its target differs between jump and no jump by less "
                        "than 3 standard errors of the difference"),
        paper("kinematics with and without the jump stay similar",
              single_smooth_peak(feats["jump"]) and single_smooth_peak(feats["nojump"]),
              f"peaks {metrics['velocity_peaks_jump']}/{metrics['velocity_peaks_nojump']}, plateaus "
              f"{metrics['velocity_plateaus_jump']}/{metrics['velocity_plateaus_nojump']} (jump/no jump); durations "
              f"{metrics['duration_jump_s']:.3f} vs {metrics['duration_nojump_s']:.3f} s; velocity correlation "
              f"{metrics['velocity_profile_correlation']:.3f}",
              quote="The model produced similar position and velocity profiles for the two conditions",
              where="§2.2, Fig. 6",
              criterion="both mean velocity profiles smooth and single-peaked (one peak, no plateau; a feature counts "
                        "above 3 standard errors of the trial mean), as the paper marks kinematics similar to no jump "
                        "(§2.2)"),
        fingerprint_claim([r["fingerprint"] for r in res]),
    ]
    return metrics, claims
