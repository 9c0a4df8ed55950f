r"""What every figure of Li, Mazzoni, Song & Qian 2018 shares: the parameters, the one policy
per plant, the conditions, the batched simulation and the single-trial measures.

Parameters (paper, appendix; plants from :mod:`mjofc.models.li2018`): dt = 1 ms (Euler);
single-joint arm, hand position = 0.35 m · θ; modality 0 vision (τ = 100 ms), 1 proprioception
(τ = 50 ms); "hand invisible" = K_vision = 0 (§2.1); a target jump of +Δ is x ← x − Δ.

Choices (the paper leaves them open):

* Duration (single trials, Figs 3, 4–5, 9): first time after movement onset at which the hand
  speed stays below 0.05 m/s for 40 ms — the start of that quiet window
  (:func:`mjofc.tasks.analysis.submovements.movement_duration`). Trials that never settle in the window
  count as slower than the window (duration = +inf).
* Mean-velocity peaks: local maxima of the mean velocity above 5 % of its peak with a
  prominence of at least 1 % of the peak (a guard against Monte-Carlo wiggles: the s.e. of the
  1,000-trial mean velocity is < 0.3 % of the peak). A *plateau* ("shoulder") is a local
  maximum of the mean acceleration while the hand still decelerates (a < 0, before the velocity
  first returns to zero), with a prominence of at least 5 % of the peak deceleration.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.signal import find_peaks

from ....controllers.infinite_horizon import InfiniteHorizonPolicy, simulate_sde, solve_infinite_horizon
from ....models import li2018 as li
from ...analysis import submovements as sm
from ...outputs.executor import run_map
from ...sim.li_mujoco import point_mass_plant, run_li_mujoco, single_joint_plant
from .. import Claim

# --- parameters (Li et al. 2018, appendix and §2; choices in the module docstring) -----------
DT = 1e-3                      # s, Euler step (appendix)
F = li.FOREARM                 # m per rad: hand position = F·θ
VISION, PROPRIO = li.VISION, li.PROPRIOCEPTION
CHUNK = 500                    # trials per simulate_sde call (memory)

ARM_DISTANCE = 0.5             # m, single-joint reach (Figs 1–6: "initially 0.5 m away")
ENDPOINT_TIME = 1.0            # s, Fig. 1b end points
SPEED_THRESHOLD = 0.05         # m/s, single-trial duration criterion (§2.1)
HOLD = 0.040                   # s
N_SAMPLES = 20                 # sample trials drawn in the figures
PEAK_HEIGHT = 0.05             # local maxima above 5 % of the peak
PEAK_PROMINENCE = 0.01         # ... standing out by 1 % of the peak
SHOULDER_PROMINENCE = 0.05     # plateau: acceleration bump of 5 % of the peak deceleration

POLICY_LOG: list = []          # (condition, id(policy), fingerprint) per in-process simulation


# --- build and solve (once per plant) -------------------------------------------------------
@lru_cache(maxsize=None)
def policy(plant: str) -> InfiniteHorizonPolicy:
    """The single optimal (K, L) of ``"arm"`` (single-joint arm) or ``"point_mass"`` — solved
    once per process and reused by every condition."""
    plants = {"arm": li.single_joint_arm, "point_mass": li.point_mass}
    if plant not in plants:
        raise ValueError(f"plant must be one of {sorted(plants)}; got {plant!r}")
    return solve_infinite_horizon(**plants[plant]())


def fingerprint(pol: InfiniteHorizonPolicy) -> str:
    """A short hash of K and L: equal for the same policy, whichever process holds it."""
    return hashlib.sha1(np.ascontiguousarray(pol.K).tobytes() + np.ascontiguousarray(pol.L).tobytes()).hexdigest()[:16]


@dataclass(frozen=True)
class Condition:
    """One experimental condition: initial plant state (relative to the target), window,
    sensory gates (modality, start, end) and target jumps (time, delta)."""

    name: str
    x0: tuple
    duration: float
    gates: tuple = ()
    jumps: tuple = ()


def arm_state(position_m: float, n: int = 4) -> tuple:
    """A plant state at rest with the hand ``position_m`` along the path from the target."""
    x = np.zeros(n)
    x[0] = position_m / F
    return tuple(x)


def arm_jump(time: float, delta_m: float) -> tuple:
    """The target moves ``delta_m`` farther along the path (x ← x − Δ) at ``time``."""
    return (time, arm_state(delta_m))


def target_position(cond: Condition, t: np.ndarray, start_distance: float) -> np.ndarray:
    """Target position along the path (m) from the hand's start, over time."""
    target = np.full(t.shape, start_distance)
    for tj, d in cond.jumps:
        target = target + F * d[0] * (t >= tj - 1e-12)
    return target


# --- simulate --------------------------------------------------------------------------------
def _simulate_condition(args):
    """Trials of one condition (module level: picklable). ``keep="arm"``: hand error
    e = F·θ (hand − target, m) and velocity F·θ̇ (trials, T+1); ``"mean"``: the trial mean of
    the plant's first four entries (T+1, 4)."""
    pol, cond, trials, seed, keep, plant = args
    POLICY_LOG.append((cond.name, id(pol), fingerprint(pol)))
    gates = [tuple(g) for g in cond.gates]
    jumps = [(t, np.asarray(d, float)) for t, d in cond.jumps]
    e, v, total, squares = [], [], 0.0, 0.0
    for c, a in enumerate(range(0, trials, CHUNK)):
        b = min(trials, a + CHUNK)
        rng = np.random.default_rng([*seed, c])
        if plant == "mujoco":  # the same policy on the MJCF plant in closed loop (mjofc.tasks.sim.li_mujoco)
            body = single_joint_plant() if keep == "arm" else point_mass_plant()
            tr = run_li_mujoco(pol, body, np.asarray(cond.x0, float), cond.duration, b - a, rng,
                               gates=gates, jumps=jumps)
        else:
            tr = simulate_sde(pol, np.asarray(cond.x0, float), cond.duration, b - a, rng, dt=DT,
                              gates=gates, jumps=jumps)
        if keep == "arm":
            e.append(F * tr.x[:, :, 0])
            v.append(F * tr.x[:, :, 1])
        else:
            total = total + tr.x[:, :, :4].sum(0)
            squares = squares + (tr.x[:, :, :4] ** 2).sum(0)
        del tr
    out = {"fingerprint": fingerprint(pol), "name": cond.name}
    if keep == "arm":
        out.update(e=np.concatenate(e), v=np.concatenate(v))
    else:
        mean = total / trials
        out.update(mean=mean, sd=np.sqrt(np.maximum(squares / trials - mean ** 2, 0.0) * trials / (trials - 1)))
    return out


def simulate_conditions(pol, conds, trials: int, seeds, *, keep: str = "arm", quick: bool = False,
                        plant: str = "linear") -> list:
    """Every condition with the same policy object, in parallel unless ``quick``; ``plant``:
    "linear" (Euler–Maruyama of eqs 2.5–2.8) or "mujoco" (the MJCF plant in closed loop)."""
    jobs = [(pol, c, trials, s, keep, plant) for c, s in zip(conds, seeds)]
    return run_map(_simulate_condition, jobs, label="li2018", processes=1 if quick else None)


def fingerprint_claim(fps) -> Claim:
    """The claim that one (K, L) drove every condition: one distinct fingerprint."""
    fps = sorted(set(fps))
    return Claim("one policy (K, L), solved once, drives every condition", len(fps) == 1,
                 f"{len(fps)} distinct (K, L) fingerprint(s): {', '.join(fps)}")


# --- measure ---------------------------------------------------------------------------------
def durations(speed: np.ndarray, threshold: float = SPEED_THRESHOLD) -> np.ndarray:
    """Single-trial durations (s); trials that never settle are +inf (slower than the window)."""
    d = sm.movement_durations(speed, DT, threshold=threshold, hold=HOLD)
    d[np.isnan(d)] = np.inf
    return d


def end_at_duration(e: np.ndarray, dur: np.ndarray) -> np.ndarray:
    """Each trial's value of ``e`` (trials, T+1) at its own duration (s); the last sample for
    trials that never settle (duration = +inf)."""
    last = e.shape[1] - 1
    k = np.full(dur.shape, last)
    fin = np.isfinite(dur)
    k[fin] = np.minimum(np.round(dur[fin] / DT).astype(int), last)
    return e[np.arange(e.shape[0]), k]


def velocity_features(v: np.ndarray) -> dict:
    """Peaks and plateaus (shoulders) of a mean velocity profile (module docstring)."""
    vmax = float(v.max())
    peaks, _ = find_peaks(v, height=PEAK_HEIGHT * vmax, prominence=PEAK_PROMINENCE * vmax)
    a = np.gradient(v, DT)
    main = int(np.argmax(v))
    back = np.flatnonzero(v[main:] <= 0)
    end = main + (int(back[0]) if back.size else v.size - main)
    decel = max(-float(a[main:end].min()), 1e-12) if end > main else 1e-12
    bumps, _ = find_peaks(a[main:end], prominence=SHOULDER_PROMINENCE * decel)
    shoulders = [int(main + b) for b in bumps if a[main + b] < 0]
    return {"peaks": [int(p) for p in peaks], "shoulders": shoulders, "peak_velocity": vmax}


def ordered(xs) -> bool:
    """Strictly increasing."""
    return all(a < b for a, b in zip(xs, xs[1:]))
