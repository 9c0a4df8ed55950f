"""The parameters, metrics and claims that both plants share (the Euclidean model and the MuJoCo
pair): each plant's runs give the same metric names, and each claim is written once, as a
function of those metrics.

Kinds of claim (:class:`mjofc.tasks.reproductions.Claim`). ``paper``: a statement of the
supplement, quoted, with its criterion — a statistical one over the noisy trials (Fig. S1: a
correction differs from 0 by more than 3 standard errors), a rank trend with its p-value and
every step of the sweep (Fig. S3), or "non-zero", read as larger than double-precision rounding
(:data:`ZERO`). ``check``: what the model's structure forces — with two cursors A, B, H, Q, R
and both noises are block-diagonal across the hands, so the Riccati (S10) and Kalman
recursions keep every between-hand entry of L and K exactly zero, and the unperturbed hand
cannot respond to a field on the other one. ``departure``: the supplement's "all L_t have
nonzero off-diagonal entries" (one cursor), which its own equations make false at the last
steps (:func:`gains_claims`).

Two sizes of the one-cursor between-hand response (Fig. S1, noise-free, means over the field
directions; Euclidean model):

* ``between_correction`` (0.040) is a displacement share: the unperturbed hand's lateral
  displacement against the field, summed over the movement, as a fraction of the uncorrected
  perturbation Σ D0 (the displacement the field causes with neither feedback nor stiffness).
  The within-hand share is 0.91 on the same scale, so the other hand takes about 4 % of the
  share the perturbed hand takes.
* ``between_peak_ratio`` (0.53) and ``between_peak_velocity_ratio`` (0.50) are response sizes:
  the unperturbed hand's largest displacement (velocity change) against the field over the
  perturbed hand's largest displacement (velocity change) along it — against the perturbed
  hand's *remaining* displacement, not the uncorrected one, which is why they are an order of
  magnitude larger than the share. They are what Fig. S1C–D shows (the velocity traces).

The supplement does not define its "correction rate" by a formula (the main text is not among
the seeds). Its text speaks of one correction divided between the arm's mechanics and the two
hands — "As the arm stiffness of the perturbed hand increases, the within-hand correction rate
increases and the between-hand correction decreases because more of the correction is
performed by the mechanical resistance of the arm against perturbations. Thus, the exact
sharing of correction between the arms depends on the stiffness parameter" — which is a share
of the perturbation: the displacement shares ``within`` and ``between`` are read as Fig. S3's
correction rates; the peak ratios are reported beside them, and no claim turns on their size.
"""

from __future__ import annotations

import numpy as np

from ....models.diedrichsen import FIELD_GAIN, STIFFNESS
from ...analysis.stats import spearman
from .. import check, departure, paper

__all__ = ["STIFFNESS", "FIELD_GAIN", "DIRECTIONS", "CURSORS", "PERTURBED", "ZERO", "N_SE", "P_TREND",
           "COLORS", "PLANTS", "cursor_label", "step_gain_metrics", "gains_claims", "trial_corrections",
           "peak_velocity_ratio", "s1_metrics", "figS1_claims", "s3_metrics", "figS3_claims"]

# --- parameters (Diedrichsen 2007, Suppl.; chosen values in mjofc.models.diedrichsen) -------
# STIFFNESS: N/m, fitted stiffness of the perturbed (left) arm; FIELD_GAIN: N·s/m, |b| of the
# lateral field F_x = ±b v_y (chosen)
DIRECTIONS = ("leftward", "rightward")
CURSORS = ("one", "two")
PERTURBED = "L"
# zero to double-precision rounding: 1000 ε ≈ 2.2e-13 of the quantity's scale (the gains'
# ratios and the corrections are relative measures; the positions are ~0.1 m). A zero by
# structure comes out as 0.0 or ~1e-17 here; "non-zero" in the paper's sense is larger than this
ZERO = 1e3 * np.finfo(float).eps
N_SE = 3.0                          # "differs from 0": by more than 3 standard errors over trials
P_TREND = 0.01                      # a rank trend over the sweep: Spearman p < 0.01
COLORS = {"leftward": "tab:red", "rightward": "tab:blue"}
PLANTS = ("linear", "mujoco")

_WHERE_GAINS = "Suppl., Derivation of the Optimal Control Policy"
_WHERE_S1 = "Suppl., Force-Field Simulations, Fig. S1"
_WHERE_S3 = "Suppl., Sensitivity Analysis of Arm Stiffness, Fig. S3"


def cursor_label(cursor: str) -> str:
    return "one cursor" if cursor == "one" else "two cursors"


# --- gains --------------------------------------------------------------------------------
def step_gain_metrics(within: np.ndarray, between: np.ndarray) -> dict:
    """Per-step measures of the one-cursor gains from the block norms of L[t] (N-1,) each:
    ``gain_steps`` (N-1); ``uncoupled_gain_count_one_cursor``, the number of L_t whose
    between-hand blocks are zero (≤ :data:`ZERO` of the within-hand ones; an L_t that is zero
    altogether counts); ``uncoupled_gain_steps_one_cursor``, the number of steps from the first
    such L_t to the end (the count when they are the last steps, larger when one lies earlier);
    ``min_step_gain_ratio_one_cursor``, the smallest between/within ratio before it."""
    coupled = between > ZERO * within
    first = int(np.argmin(coupled)) if not coupled.all() else coupled.size
    before = between[:first] / within[:first]
    return {"gain_steps": int(coupled.size), "uncoupled_gain_count_one_cursor": int((~coupled).sum()),
            "uncoupled_gain_steps_one_cursor": int(coupled.size - first),
            "min_step_gain_ratio_one_cursor": float(before.min()) if first else float("nan")}


def gains_claims(m: dict) -> list:
    """The gains' claims, from the metrics of either plant (``offdiag_gain_ratio_{one,two}_cursor``
    and :func:`step_gain_metrics`)."""
    one, two = m["offdiag_gain_ratio_one_cursor"], m["offdiag_gain_ratio_two_cursor"]
    n, tail = m["gain_steps"], m["uncoupled_gain_steps_one_cursor"]
    count, low = m["uncoupled_gain_count_one_cursor"], m["min_step_gain_ratio_one_cursor"]
    steps = f"t = {n - tail}–{n - 1}" if tail else "none"
    return [
        check("two cursors: every L_t is block-diagonal (between-hand blocks zero to rounding)", two <= ZERO,
              f"||between|| / ||within|| over all steps = {two:.1e} <= {ZERO:.1e}. The supplement's \"for the "
              "two-cursor cost function, all L_t are block-diagonal matrices\" holds by structure: A, B, H, Q, R "
              "and the noises are block-diagonal, so the Riccati recursion (S10) keeps the zeros"),
        paper("one cursor: dependent control — the gains couple the hands (between-hand blocks of L non-zero)",
              one > ZERO, f"||between|| / ||within|| over all steps = {one:.3f} (> {ZERO:.1e})",
              quote="The main prediction of optimal control theory, independent control for the two-cursor "
                    "condition, and dependent control in the one-cursor condition",
              where=_WHERE_GAINS,
              criterion=f"non-zero: the between/within norm ratio exceeds double-precision rounding ({ZERO:.1e})"),
        departure("one cursor: every L_t has non-zero between-hand (off-diagonal) entries", tail == 0,
                  f"the L_t without between-hand entries: {steps} of t = 0–{n - 1} ({count} step(s), Δt = 10 ms); "
                  f"at every earlier step the between/within ratio is >= {low:.3f}",
                  quote="for the one-cursor task, all $L_t$ have nonzero off-diagonal entries", where=_WHERE_GAINS,
                  reason="the supplement's own equations make the last L_t uncoupled: the one-cursor cost couples "
                         "the hands only through the cursor's position (S7 with the common spatial term; the "
                         "velocity cost is per hand), and a command reaches a hand's position only some steps "
                         "later (S2, S1: u → h → f → v → p, four steps with S1's explicit Euler; three on the "
                         "MuJoCo pair, whose semi-implicit Euler moves the position with the new velocity). So "
                         "the last 3 (MuJoCo: 2) L_t have no between-hand entries: L_{T-1} and L_{T-2} are zero "
                         "altogether (their commands reach neither p nor v by T) and, on the Euclidean model, "
                         "L_{T-3} acts on the velocities only. Evidence: the per-step block norms "
                         "(gains.png / gains_mujoco.png) and the Riccati recursion S10 written out "
                         "(tests/test_diedrichsen2007.py); every earlier L_t is coupled",
                  measured=tail, expected=(2, 3)),
    ]


# --- Fig. S1 ------------------------------------------------------------------------------
def trial_corrections(sign: float, d0: float, field_p: np.ndarray, field_u: np.ndarray, base_p: np.ndarray,
                      base_u: np.ndarray) -> dict:
    """Within- and between-hand correction over noisy trials, with standard errors.

    ``field_p``, ``field_u`` (trials, W): lateral (x) positions (m) of the perturbed and the
    unperturbed hand over the movement window in the field trials; ``base_p``, ``base_u`` the
    same in the no-field trials; ``d0``: Σ D0 over the window (m, the uncorrected perturbation,
    signed along the field); ``sign``: the field's sign. The measures of
    :func:`mjofc.tasks.experiments.diedrichsen.correction_measures` with the field's effect taken
    as the difference of the trial means, field minus no-field: within = 1 - Δ_P / Σ D0,
    between = -Δ_U / Σ D0, Δ = mean_i(sign Σ_w x_i) over the field trials minus the same over
    the no-field trials. The standard error is that of two independent samples,
    √(s²_field/n + s²_no-field/n) / Σ D0 — what an experiment comparing field and no-field
    trials would see; here the two share their random numbers, so it overstates the Monte-Carlo
    error of the difference. {"within": (mean, se), "between": (mean, se)}."""
    def effect(f, b):
        a, c = sign * f.sum(axis=1), sign * b.sum(axis=1)
        return (a.mean() - c.mean()) / d0, np.sqrt(a.var(ddof=1) / a.size + c.var(ddof=1) / c.size) / abs(d0)

    (dp, sp), (du, su) = effect(field_p, base_p), effect(field_u, base_u)
    return {"within": (float(1.0 - dp), float(sp)), "between": (float(-du) + 0.0, float(su))}


def peak_velocity_ratio(sign: float, dv_p: np.ndarray, dv_u: np.ndarray) -> float:
    """The unperturbed hand's largest lateral-velocity change against the field over the perturbed
    hand's largest along it, over the movement window (``dv_*``: field minus no-field lateral
    velocity (W,), noise-free; Fig. S1D against S1C)."""
    return float(max(-(sign * dv_u).min(), 0.0) / (sign * dv_p).max()) + 0.0


def s1_metrics(per: dict, peak: dict, trial_sd: dict, noisy_change: dict, trial: dict, vel_ratio: dict) -> dict:
    """The Fig. S1 metrics of either plant, from results per (cursor, direction): ``per``
    :class:`mjofc.tasks.experiments.diedrichsen.Corrections` (noise-free runs), ``peak`` the
    perturbed hand's largest lateral displacement from its no-field path (m, whole run),
    ``trial_sd`` the largest across-trial s.d. of its lateral velocity (m/s), ``noisy_change``
    the largest change of the unperturbed hand's position that the field causes in the noisy
    trials (m; field and no-field trials with the same random numbers), ``trial`` the
    corrections over the noisy trials with their standard errors (:func:`trial_corrections`),
    ``vel_ratio`` the peak lateral-velocity ratio (:func:`peak_velocity_ratio`)."""
    m = {}
    for c in CURSORS:
        cs = [per[c, d] for d in DIRECTIONS]
        m[f"within_correction_{c}_cursor"] = float(np.mean([x.within for x in cs]))
        m[f"between_correction_{c}_cursor"] = float(np.mean([x.between for x in cs])) + 0.0  # no "-0.0"
        m[f"between_peak_ratio_{c}_cursor"] = float(np.mean([x.peak_ratio for x in cs])) + 0.0
        m[f"between_peak_velocity_ratio_{c}_cursor"] = float(np.mean([vel_ratio[c, d] for d in DIRECTIONS])) + 0.0
        for d in DIRECTIONS:
            m[f"within_correction_{c}_cursor_{d}"] = float(per[c, d].within)
            m[f"between_correction_{c}_cursor_{d}"] = float(per[c, d].between) + 0.0
            m[f"peak_lateral_displacement_{c}_cursor_{d}_m"] = float(peak[c, d])
            m[f"trial_sd_lateral_velocity_{c}_cursor_{d}_m_s"] = float(trial_sd[c, d])
            m[f"noisy_unperturbed_hand_max_change_{c}_cursor_{d}_m"] = float(noisy_change[c, d])
            for q in ("within", "between"):
                m[f"trial_{q}_correction_{c}_cursor_{d}"], m[f"trial_{q}_correction_se_{c}_cursor_{d}"] = trial[c, d][q]
    m["stiffness_n_per_m"] = STIFFNESS
    m["field_gain_n_s_per_m"] = FIELD_GAIN
    return m


def _in_se(m: dict, q: str, c: str, d: str) -> tuple[float, float]:
    return m[f"trial_{q}_correction_{c}_cursor_{d}"], m[f"trial_{q}_correction_se_{c}_cursor_{d}"]


def figS1_claims(m: dict) -> list:
    """Fig. S1's claims, from the metrics of either plant (:func:`s1_metrics`)."""
    b2 = [m[f"between_correction_two_cursor_{d}"] for d in DIRECTIONS]
    n2 = max(m[f"noisy_unperturbed_hand_max_change_two_cursor_{d}_m"] for d in DIRECTIONS)
    b1 = {d: _in_se(m, "between", "one", d) for d in DIRECTIONS}
    w = {(c, d): _in_se(m, "within", c, d) for c in CURSORS for d in DIRECTIONS}
    share, within = m["between_correction_one_cursor"], m["within_correction_one_cursor"]
    return [
        check("two cursors: the unperturbed hand does not respond to the field (between-hand correction zero in "
              "both fields; its noisy trials unchanged by the field)",
              max(abs(v) for v in b2) <= ZERO and n2 <= ZERO,
              f"between {b2[0]:.1e} (leftward), {b2[1]:.1e} (rightward); the noisy trials change by at most "
              f"{n2:.1e} m (field and no-field trials with the same random numbers). By structure: with two "
              "cursors the hands' gains, filters and plants are independent"),
        paper("one cursor: the unperturbed hand shares the correction, against the field (reducing the cursor "
              "error), in both field directions",
              all(v > N_SE * se for v, se in b1.values()),
              "between-hand correction over the noisy trials " + ", ".join(
                  f"{v:.3f} ± {se:.3f} ({d})" for d, (v, se) in b1.items())
              + f" (mean ± s.e.; noise-free {share:.3f}). Sizes (noise-free): this is a displacement share, "
                f"{share:.3f} of the uncorrected perturbation against {within:.3f} for the perturbed hand "
                f"({100 * share / within:.1f} % of it); as a response size, the unperturbed hand's peak displacement "
                f"against the field is {m['between_peak_ratio_one_cursor']:.2f} of the perturbed hand's remaining "
                f"one and its peak lateral-velocity change {m['between_peak_velocity_ratio_one_cursor']:.2f} of "
                "the perturbed hand's (Fig. S1D against S1C); the supplement's correction rate is read as the "
                "share (see the module docstring)",
              quote="shared corrections in the one-cursor condition … lateral (x) velocity of the unperturbed "
                    "hand (D)",
              where=_WHERE_S1 + "D; Sensitivity Analysis of Arm Stiffness",
              criterion=f"in each field direction the between-hand correction over the noisy trials is > 0 by more "
                        f"than {N_SE:g} standard errors (field against no-field trials, independent-sample s.e.)"),
        paper("both cursor conditions: the perturbed hand corrects its own displacement (within-hand correction > 0) "
              "in both field directions",
              all(v > N_SE * se for v, se in w.values()),
              "within-hand correction over the noisy trials " + ", ".join(
                  f"{v:.3f} ± {se:.3f}" for v, se in w.values()) + " (one L, one R, two L, two R fields; mean ± "
              "s.e.); it counts the arm's stiffness with the feedback, as the supplement does (\"more of the "
              "correction is performed by the mechanical resistance of the arm\")",
              quote="Figure S1 shows the prediction of the model under the one- and two-object conditions. … "
                    "lateral (x) velocity of the perturbed hand (C)",
              where=_WHERE_S1 + "C",
              criterion=f"in all four conditions the within-hand correction over the noisy trials is > 0 by more "
                        f"than {N_SE:g} standard errors (field against no-field trials, independent-sample s.e.)"),
    ]


# --- Fig. S3 ------------------------------------------------------------------------------
def s3_metrics(ks, res: dict) -> dict:
    """The Fig. S3 metrics of either plant from a stiffness sweep ``res`` = {cursor: [{"within",
    "between", "peak_ratio"} per k in ks]}: ``*_vs_stiffness`` are the one-cursor values,
    ``*_vs_stiffness_two_cursor`` the two-cursor ones; ``trend_spearman`` the rank correlations
    of the one-cursor values with the stiffness, ``trend_spearman_two_cursor`` that of the
    two-cursor within-hand correction, ``trend_spearman_p`` their p-values."""
    metrics = {"stiffness_values": [float(k) for k in ks]}
    for c in CURSORS:
        suffix = "" if c == "one" else "_two_cursor"
        for q in ("within", "between", "peak_ratio"):
            key = f"{q}_vs_stiffness{suffix}" if q != "peak_ratio" else f"between_peak_ratio_vs_stiffness{suffix}"
            metrics[key] = [float(r[q]) + 0.0 for r in res[c]]
    trends = {key: spearman(ks, metrics[key]) for key in
              ("within_vs_stiffness", "between_vs_stiffness", "within_vs_stiffness_two_cursor")}
    metrics["trend_spearman"] = {k: trends[k].rho for k in ("within_vs_stiffness", "between_vs_stiffness")}
    metrics["trend_spearman_two_cursor"] = {"within_vs_stiffness": trends["within_vs_stiffness_two_cursor"].rho}
    metrics["trend_spearman_p"] = {k: t.p for k, t in trends.items()}
    return metrics


def figS3_claims(m: dict) -> list:
    """Fig. S3's claims, from the metrics of either plant (:func:`s3_metrics`)."""
    ks = m["stiffness_values"]
    rho, p = m["trend_spearman"], m["trend_spearman_p"]
    rho_w2 = m["trend_spearman_two_cursor"]["within_vs_stiffness"]
    w1, w2 = np.asarray(m["within_vs_stiffness"]), np.asarray(m["within_vs_stiffness_two_cursor"])
    b1, b2 = np.asarray(m["between_vs_stiffness"]), m["between_vs_stiffness_two_cursor"]
    pr = np.asarray(m["between_peak_ratio_vs_stiffness"])
    span = f"{ks[0]:g}–{ks[-1]:g} N/m, {len(ks)} values"
    rises = (np.all(np.diff(w1) > 0) and np.all(np.diff(w2) > 0) and rho["within_vs_stiffness"] > 0
             and rho_w2 > 0 and max(p["within_vs_stiffness"], p["within_vs_stiffness_two_cursor"]) < P_TREND)
    falls = np.all(np.diff(b1) < 0) and rho["between_vs_stiffness"] < 0 and p["between_vs_stiffness"] < P_TREND
    return [
        paper("within-hand correction rises with stiffness (both cursor conditions)", rises,
              f"one cursor: {w1[0]:.3f} → {w1[-1]:.3f}, Spearman ρ = {rho['within_vs_stiffness']:+.2f} "
              f"(p = {p['within_vs_stiffness']:.1e}); two cursors: {w2[0]:.3f} → {w2[-1]:.3f}, ρ = {rho_w2:+.2f} "
              f"(p = {p['within_vs_stiffness_two_cursor']:.1e}); rises at every step of the sweep: "
              f"{bool(np.all(np.diff(w1) > 0))} (one), {bool(np.all(np.diff(w2) > 0))} (two); {span}",
              quote="As the arm stiffness of the perturbed hand increases, the within-hand correction rate increases",
              where=_WHERE_S3,
              criterion=f"rises at every step of the sweep, and Spearman ρ > 0 with p < {P_TREND:g}, in both "
                        "cursor conditions (noise-free values)"),
        paper("between-hand correction falls with stiffness (one cursor)", falls,
              f"{b1[0]:.3f} → {b1[-1]:.4f}, Spearman ρ = {rho['between_vs_stiffness']:+.2f} "
              f"(p = {p['between_vs_stiffness']:.1e}); falls at every step: {bool(np.all(np.diff(b1) < 0))}; {span}",
              quote="and the between-hand correction decreases because more of the correction is performed by the "
                    "mechanical resistance of the arm against perturbations",
              where=_WHERE_S3,
              criterion=f"falls at every step of the sweep, and Spearman ρ < 0 with p < {P_TREND:g} (noise-free "
                        "values; with two cursors it is zero throughout, a check)"),
        paper("one cursor, across the range: the unperturbed hand shares the correction at every stiffness",
              bool(np.all(b1 > ZERO) and np.all(pr > ZERO)),
              f"between-hand correction >= {b1.min():.4f} and the peak-displacement ratio >= {pr.min():.3f} over "
              f"{span}. The supplement's \"(in the correct order of magnitude)\" compares with the measured data, "
              "which are not available; it is not tested",
              quote="shared corrections in the one-cursor condition (in the correct order of magnitude) is stable "
                    "across a wide range of parameters",
              where=_WHERE_S3,
              criterion=f"at every stiffness of the sweep the between-hand correction and the unperturbed hand's "
                        f"peak displacement against the field are non-zero (> {ZERO:.1e}, double-precision rounding) "
                        "and positive"),
        check("two cursors, across the range: no sharing (between-hand correction zero at every stiffness)",
              max(abs(v) for v in b2) <= ZERO,
              f"|between| <= {max(abs(v) for v in b2):.1e} over {span}. The supplement's \"no sharing of the "
              "correction in the two-cursor condition\" holds by structure (independent hands)"),
    ]
