"""The parameters, metrics and claims that both plants share (the Euclidean model and the MuJoCo
pair): each plant's runs give the same metric names, and each claim is written once, as a
function of those metrics.
"""

from __future__ import annotations

import numpy as np

from ....models.diedrichsen import FIELD_GAIN, STIFFNESS
from ...analysis.stats import spearman
from .. import Claim

__all__ = ["STIFFNESS", "FIELD_GAIN", "DIRECTIONS", "CURSORS", "PERTURBED", "ZERO", "COLORS", "PLANTS",
           "cursor_label", "gains_claims", "s1_metrics", "figS1_claims", "s3_metrics", "figS3_claims"]

# --- parameters (Diedrichsen 2007, Suppl.; chosen values in mjofc.models.diedrichsen) -------
# STIFFNESS: N/m, fitted stiffness of the perturbed (left) arm; FIELD_GAIN: N·s/m, |b| of the
# lateral field F_x = ±b v_y (chosen)
DIRECTIONS = ("leftward", "rightward")
CURSORS = ("one", "two")
PERTURBED = "L"
ZERO = 1e-9                         # "exactly zero": block-diagonal to rounding (values ~1e-17)
COLORS = {"leftward": "tab:red", "rightward": "tab:blue"}
PLANTS = ("linear", "mujoco")


def cursor_label(cursor: str) -> str:
    return "one cursor" if cursor == "one" else "two cursors"


# --- gains --------------------------------------------------------------------------------
def gains_claims(m: dict) -> list:
    """The gains' claims, from the metrics of either plant (``offdiag_gain_ratio_{one,two}_cursor``)."""
    one, two = m["offdiag_gain_ratio_one_cursor"], m["offdiag_gain_ratio_two_cursor"]
    return [
        Claim("two cursors: the gains are block-diagonal (between-hand blocks ≈ 0)", two < ZERO,
              f"ratio {two:.2e} < {ZERO:g}"),
        Claim("one cursor: the between-hand blocks are clearly non-zero", one > 0.1,
              f"ratio {one:.3f} > 0.1"),
    ]


# --- Fig. S1 ------------------------------------------------------------------------------
def s1_metrics(per: dict, peak: dict, trial_sd: dict, noisy_change: dict) -> dict:
    """The Fig. S1 metrics of either plant, from results per (cursor, direction): ``per``
    :class:`mjofc.tasks.experiments.diedrichsen.Corrections` (noise-free runs), ``peak`` the
    perturbed hand's largest lateral displacement from its no-field path (m, whole run),
    ``trial_sd`` the largest across-trial s.d. of its lateral velocity (m/s), ``noisy_change``
    the largest change of the unperturbed hand's position that the field causes in the noisy
    trials (m; field and no-field trials with the same random numbers)."""
    m = {}
    for c in CURSORS:
        cs = [per[c, d] for d in DIRECTIONS]
        m[f"within_correction_{c}_cursor"] = float(np.mean([x.within for x in cs]))
        m[f"between_correction_{c}_cursor"] = float(np.mean([x.between for x in cs])) + 0.0  # no "-0.0"
        m[f"between_peak_ratio_{c}_cursor"] = float(np.mean([x.peak_ratio for x in cs])) + 0.0
        for d in DIRECTIONS:
            m[f"within_correction_{c}_cursor_{d}"] = float(per[c, d].within)
            m[f"between_correction_{c}_cursor_{d}"] = float(per[c, d].between) + 0.0
            m[f"peak_lateral_displacement_{c}_cursor_{d}_m"] = float(peak[c, d])
            m[f"trial_sd_lateral_velocity_{c}_cursor_{d}_m_s"] = float(trial_sd[c, d])
            m[f"noisy_unperturbed_hand_max_change_{c}_cursor_{d}_m"] = float(noisy_change[c, d])
    m["stiffness_n_per_m"] = STIFFNESS
    m["field_gain_n_s_per_m"] = FIELD_GAIN
    return m


def figS1_claims(m: dict) -> list:
    """Fig. S1's claims, from the metrics of either plant (:func:`s1_metrics`)."""
    b2 = [m[f"between_correction_two_cursor_{d}"] for d in DIRECTIONS]
    b1 = [m[f"between_correction_one_cursor_{d}"] for d in DIRECTIONS]
    pr = m["between_peak_ratio_one_cursor"]
    n2 = max(m[f"noisy_unperturbed_hand_max_change_two_cursor_{d}_m"] for d in DIRECTIONS)
    n1 = min(m[f"noisy_unperturbed_hand_max_change_one_cursor_{d}_m"] for d in DIRECTIONS)
    w = [m[f"within_correction_{c}_cursor_{d}"] for c in CURSORS for d in DIRECTIONS]
    return [
        Claim("two cursors: the unperturbed hand does not correct (between-hand correction ≈ 0 in both "
              "fields; its noisy trials are unchanged by the field)",
              max(abs(v) for v in b2) < ZERO and n2 < ZERO,
              f"between {b2[0]:.1e} (leftward), {b2[1]:.1e} (rightward); noisy trials change by at most {n2:.1e} m"),
        Claim("one cursor: the unperturbed hand corrects, against the field (reducing the cursor error)",
              min(b1) > 0.01 and pr > 0.2 and n1 > 1e-4,
              f"between {b1[0]:.3f} (leftward), {b1[1]:.3f} (rightward) > 0.01; its peak displacement is "
              f"{pr:.2f} of the perturbed hand's (> 0.2); the field moves it by >= {n1:.1e} m in the noisy trials"),
        Claim("both: the perturbed hand corrects its own displacement (within-hand correction > 0.5)",
              min(w) > 0.5, "within " + ", ".join(f"{v:.3f}" for v in w) + " (one L, one R, two L, two R fields)"),
    ]


# --- Fig. S3 ------------------------------------------------------------------------------
def s3_metrics(ks, res: dict) -> dict:
    """The Fig. S3 metrics of either plant from a stiffness sweep ``res`` = {cursor: [{"within",
    "between", "peak_ratio"} per k in ks]}: ``*_vs_stiffness`` are the one-cursor values,
    ``*_vs_stiffness_two_cursor`` the two-cursor ones; ``trend_spearman`` the rank correlations
    of the one-cursor values with the stiffness."""
    metrics = {"stiffness_values": [float(k) for k in ks]}
    for c in CURSORS:
        suffix = "" if c == "one" else "_two_cursor"
        for q in ("within", "between", "peak_ratio"):
            key = f"{q}_vs_stiffness{suffix}" if q != "peak_ratio" else f"between_peak_ratio_vs_stiffness{suffix}"
            metrics[key] = [float(r[q]) + 0.0 for r in res[c]]
    metrics["trend_spearman"] = {"within_vs_stiffness": spearman(ks, metrics["within_vs_stiffness"]).rho,
                                 "between_vs_stiffness": spearman(ks, metrics["between_vs_stiffness"]).rho}
    return metrics


def figS3_claims(m: dict) -> list:
    """Fig. S3's claims, from the metrics of either plant (:func:`s3_metrics`)."""
    ks = m["stiffness_values"]
    rho_w, rho_b = m["trend_spearman"]["within_vs_stiffness"], m["trend_spearman"]["between_vs_stiffness"]
    b1, b2 = m["between_vs_stiffness"], m["between_vs_stiffness_two_cursor"]
    pr = m["between_peak_ratio_vs_stiffness"]
    w = np.asarray(m["within_vs_stiffness"])
    low = [f"{k:g}" for k, v in zip(ks, pr) if not v > 0.2]
    return [
        # 11 deterministic settings: a rank correlation of ±0.9 is a monotone trend, not chance
        Claim("within-hand correction rises with stiffness (one cursor)", rho_w > 0.9 and bool(np.all(np.diff(w) > 0)),
              f"Spearman rho = {rho_w:+.2f}, from {w[0]:.3f} to {w[-1]:.3f}"),
        Claim("between-hand correction falls with stiffness (one cursor)", rho_b < -0.9,
              f"Spearman rho = {rho_b:+.2f}, from {b1[0]:.3f} to {b1[-1]:.4f}"),
        Claim("one vs two cursors holds across the range: shared correction with one cursor, none with two",
              min(b1) > 0 and max(abs(v) for v in b2) < ZERO,
              f"one cursor: between >= {min(b1):.4f} > 0; two cursors: |between| <= {max(abs(v) for v in b2):.1e}"),
        Claim("one cursor, across the range: the unperturbed hand's peak displacement is more than 0.2 of "
              "the perturbed hand's", min(pr) > 0.2,
              f"peak ratio >= {min(pr):.2f}" + (f"; <= 0.2 at k = {', '.join(low)} N/m" if low else " > 0.2")),
    ]
