"""Physical units of noise, cost weights and delays, converted to one time step Δt of a plant.

A discrete-time LQG model works per step: a noise s.d. per step, a cost weight per step, a delay
in steps. A model stated that way changes when the plant's ``timestep`` changes. The builders
state their noises and weights in physical units instead, and convert them at the plant's Δt
here, in one place:

* a white-noise *density* σ (units·√s: a signal-dependent motor noise in (fraction of the
  command)·√s, a sensor noise in (unit of the reading)·√s) becomes the s.d. σ/√Δt of one step's
  sample (:func:`sd_per_step`): the variance of a step's mean of white noise is σ²/Δt, so a
  shorter step carries more, smaller-weighted samples and the same information per second;
* a *diffusion* σ (units/√s, the process noise of a random walk: rad/s per √s on a velocity)
  becomes the s.d. σ·√Δt of one step's increment (:func:`increment_sd`);
* a sensor whose readings have s.d. σ_ref at a reference reading interval Δt_ref has the
  density σ_ref·√Δt_ref; at Δt its readings have s.d. σ_ref·√(Δt_ref/Δt) (:func:`reading_sd`);
* a running cost or effort weight per second w (cost per second per unit²) becomes the weight
  w·Δt of one step (:func:`weight_per_step`), so the summed cost approximates ∫ w x² dt;
* a duration in s becomes a number of steps round(T/Δt) (:func:`hold_steps`, :func:`delay_steps`).

The papers print per-step values at their own step (Todorov & Jordan 2002 and Diedrichsen 2007
at Δt = 10 ms; Li et al. 2018 at 1 ms); the builders convert them once from that step
(:data:`DT_REF` = 10 ms for the reaches of :mod:`mjofc.tasks.experiments.reaching`), so at the
papers' own step every matrix is the one the paper's numbers give.
"""

from __future__ import annotations

import math

__all__ = ["DT_REF", "sd_per_step", "increment_sd", "reading_sd", "weight_per_step", "hold_steps",
           "delay_steps"]

DT_REF = 0.01  # s: the step at which T&J 2002 and Diedrichsen 2007 print their per-step values


def _dt(dt: float) -> float:
    dt = float(dt)
    if not 0 < dt < math.inf:
        raise ValueError(f"time step dt must be finite and > 0 s; got {dt!r}")
    return dt


def sd_per_step(density: float, dt: float) -> float:
    """The s.d. of one step's sample of white noise of density ``density`` (units·√s):
    σ_step = density·√(1/Δt). A signal-dependent motor noise of density 0.02 √s is 20 % of
    the command per 10-ms step, 28 % per 5-ms step."""
    return density * math.sqrt(1.0 / _dt(dt))


def increment_sd(diffusion: float, dt: float) -> float:
    """The s.d. of one step's increment of a random walk of diffusion ``diffusion`` (units/√s):
    σ_step = diffusion·√Δt. A velocity process noise of 2 rad/s per √s is 0.2 rad/s per 10-ms
    step."""
    return diffusion * math.sqrt(_dt(dt))


def reading_sd(sd_ref, dt: float, dt_ref: float = DT_REF):
    """The s.d. per reading at interval Δt of a sensor whose readings have s.d. ``sd_ref`` at
    interval ``dt_ref`` (the same density sd_ref·√dt_ref, units·√s): sd_ref·√(dt_ref/Δt).
    Exactly ``sd_ref`` at Δt = dt_ref. Works on arrays."""
    return sd_ref * math.sqrt(_dt(dt_ref) / _dt(dt))


def weight_per_step(rate: float, dt: float) -> float:
    """The weight of one step of a running cost (or effort) of ``rate`` per second:
    w_step = rate·Δt, so Σ_t w_step x_t² ≈ ∫ rate·x² dt whatever Δt. An effort of 1e-3 (N·m)⁻² s⁻¹
    is 1e-5 (N·m)⁻² per 10-ms step."""
    return rate * _dt(dt)


def hold_steps(seconds: float, dt: float, name: str = "hold") -> int:
    """The last ``seconds`` s in steps, round(seconds/Δt), at least one (a shorter hold would
    weight no step); else a ValueError naming ``name``."""
    k = int(round(seconds / _dt(dt)))
    if k < 1:
        raise ValueError(f"{name} must be at least one time step of the model (dt = {dt:g} s); got {seconds!r}")
    return k


def delay_steps(seconds: float, dt: float, name: str = "delay") -> int:
    """A delay of ``seconds`` s in whole steps, round(seconds/Δt); a ValueError naming ``name``
    where it is negative or not a whole number of steps (within 1e-6 of a step)."""
    x = seconds / _dt(dt)
    k = int(round(x))
    if not (k >= 0 and abs(x - k) < 1e-6):
        raise ValueError(f"{name} must be a whole number >= 0 of time steps (dt = {dt:g} s); got {seconds!r} s")
    return k
