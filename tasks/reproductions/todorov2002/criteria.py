"""The statistical criteria of the Todorov & Jordan 2002 claims.

Where the paper prints a number, a claim tests that number at the paper's printed precision
(:func:`rounds_to`). Where it states a direction ("smaller", "increases", "elongated") without
a number, a claim on Monte Carlo trials holds when the effect exceeds ``Z = 3`` standard errors
over the trials, and a trend over a swept parameter holds when Spearman's ρ has the stated sign
with p < ``P_TREND`` = 0.01 (:func:`mjofc.tasks.analysis.stats.spearman`: scipy's p, from the
t approximation, which is rough for the 5–8 settings of a sweep). The standard errors
are delta-method (influence-function) estimates from the trials themselves, so they need no
Gaussian assumption: for a statistic that is a mean over trials of a per-trial quantity c_k
(to first order), s.e. = s.d.(c) / √n. Conditions compared on common random numbers are
paired trial by trial, which is valid whether or not their noise draws are shared.
"""

from __future__ import annotations

import numpy as np

Z = 3.0          # standard errors an effect must exceed
P_TREND = 0.01   # two-sided p of a claimed Spearman trend


def se_of_mean(c) -> float:
    """s.e. of the mean of per-trial values ``c`` (trials, ...) over axis 0: s.d. / √n."""
    c = np.asarray(c, float)
    return float(c.std(axis=0, ddof=1) / np.sqrt(c.shape[0]))


def log_sd_ratio(a, b) -> tuple[float, float]:
    """log(s.d.(a) / s.d.(b)) of paired samples ``a``, ``b`` (trials,) and its s.e.

    Influence of trial k: ½[(a_k − ā)²/var(a) − (b_k − b̄)²/var(b)] (delta method on the two
    variances of the same trials; their correlation is included)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    da, db = (a - a.mean()) ** 2, (b - b.mean()) ** 2
    va, vb = da.mean(), db.mean()
    c = 0.5 * (da / va - db / vb)
    return float(0.5 * np.log(a.var(ddof=1) / b.var(ddof=1))), se_of_mean(c)


def var_difference(a, b) -> tuple[float, float]:
    """var(a) − var(b) of paired samples (trials,) and its s.e. (influence (a_k − ā)² − (b_k − b̄)²)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    c = (a - a.mean()) ** 2 - (b - b.mean()) ** 2
    return float(a.var(ddof=1) - b.var(ddof=1)), se_of_mean(c)


def exceeds(effect: float, se: float, z: float = Z) -> bool:
    """The effect is positive by more than ``z`` standard errors."""
    return bool(effect > z * se)


def rounds_to(value: float, printed: float, decimals: int) -> bool:
    """``value`` rounds to the paper's ``printed`` number at its printed ``decimals``:
    |value − printed| < ½·10^−decimals."""
    return bool(abs(value - printed) < 0.5 * 10.0 ** -decimals)


def fmt_p(p: float) -> str:
    """A p-value for a claim's detail (scipy's t approximation is not meaningful below 1e-3)."""
    return "p<0.001" if p < 1e-3 else f"p={p:.2g}"


def trend(rho: float, p: float, sign: int) -> bool:
    """A Spearman trend of the given ``sign`` (+1 rises, −1 falls) with p < :data:`P_TREND`."""
    return bool(np.sign(rho) == sign and p < P_TREND)
