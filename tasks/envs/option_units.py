"""The unit of every option of every registered task, and each task's cost weights with their
scale against its effort cost: the table ``mjofc list`` prints under a task's options.

Plain data (no MuJoCo, no builders, no reproductions are imported), so listing stays fast.
:data:`OPTIONS` maps a task to {option: unit and meaning}; :data:`COSTS` to a line on the
weights its builder fixes. The conversions at a plant's Δt are those of
:mod:`mjofc.models.units`: a density σ (√s) is σ/√Δt per step, a reading s.d. stated at a
reference interval Δt_ref is ×√(Δt_ref/Δt) per reading, a weight per second w is w·Δt per step.
``tests/test_option_units.py`` checks that every option of every task has its entry.
"""

from __future__ import annotations

__all__ = ["OPTIONS", "COSTS", "lines"]

_GATE = "(modality, start s, end s): that modality's readings are ignored by the estimator over [start, end)"
_FIELD = "'curl', 'left' or 'right' at the hand"
_FIELD_GAIN = "N·s/m: curl F = field_gain·[0 1; −1 0]·v, lateral F_x = ±field_gain·v_y"
_TIMESTEP = "s, the plant's step (None: the MJCF's 10 ms); noises and weights are per second, converted at it"
_PM_MOTOR = "√s, density of the signal-dependent motor noise: motor_noise/√Δt per step (0.04: 40 % per 10-ms step)"
_PM_SENSOR = "σs, × the readings' s.d. [1 cm, 10 cm/s, 1 N] at 10-ms intervals (per reading at Δt ×√(10 ms/Δt))"

OPTIONS = {
    "point_mass_reach": {
        "target": "(x, y) m, the target (the mass starts at the origin)", "duration": "s",
        "motor_noise": _PM_MOTOR, "sensor_noise": _PM_SENSOR, "field": _FIELD, "field_gain": _FIELD_GAIN,
        "gate": _GATE, "timestep": _TIMESTEP,
    },
    "target_jump_reach": {
        "target": "(x, y) m, the target (the mass starts at the origin)",
        "jump": "(time s, (dx, dy) m): the target moves by (dx, dy) at that time", "duration": "s",
        "motor_noise": _PM_MOTOR, "sensor_noise": _PM_SENSOR, "gate": _GATE, "timestep": _TIMESTEP,
    },
    "single_joint_reach": {
        "target_angle": "rad (the hand, 0.35 m out, moves 0.35·θ m)", "duration": "s",
        "motor_noise": "fraction of the command per 1-ms step, Li et al. 2018's Δt (a density motor_noise·√(1 ms))",
        "jump": "(time s, Δθ rad): the target angle moves by Δθ at that time", "gate": _GATE,
        "timestep": "s, the plant's step (None: the MJCF's 1 ms); noises are stated per 1-ms step and converted "
                    "at it; the 21-ms latency must be a whole number of steps",
    },
    "arm_reach": {
        "direction": "(x, y), unitless: the reach's direction (normalized)", "distance": "m",
        "duration": "s",
        "motor_noise": "√s, density of the signal-dependent motor noise: motor_noise/√Δt per step "
                       "(0.02: 20 % per 10-ms step)",
        "field": _FIELD, "field_gain": _FIELD_GAIN, "gate": _GATE,
        "relinearize": "passes of linearization along the mean path (iterative LQG; 0: the start posture)",
        "timestep": _TIMESTEP,
    },
    "bimanual_reach": {
        "cursors": "1 (one cursor at the hands' mean) or 2 (one per hand)",
        "field": "'right' or 'left': the lateral field's sign on the left hand",
        "field_gain": "N·s/m: F_x = ±field_gain·v_y on the left hand",
        "stiffness": "N/m, a spring on the left hand (the plant only; the controller does not know it)",
    },
    "telescopic_targets": {"M": "number of 1-kg point masses on the pole (2M − 1 actuators)"},
    "reach": {
        "plant": "a registered plant or an MJCF path", "site": "the MJCF site that reaches",
        "target": "m, the site's offset from its start (x, y) or (x, y, z)", "duration": "s",
        "hold": "s, the final hold over which target and stop costs count",
        "target_size": "(along, across) half-widths, m; position weight 1/h² (m⁻²): the target's edge costs 1",
        "posture": "rad⁻² on the mean squared joint deviation from the start posture (redundant arms)",
        "stop": "s²/m² on the mean squared hand speed over the hold; 100: 0.1 m/s costs 1",
        "effort": "(N·m)⁻² s⁻¹ on ∫|u|² dt (per excitation² s⁻¹ for muscles); default by the plant: "
                  "0.1 for forces (1 N·m for 1 s costs 0.1), 1 for muscles",
        "motor_noise": "√s, density of the signal-dependent motor noise: motor_noise/√Δt per step "
                       "(0.02: 20 % per 10-ms step)",
        "sensor_noise": "× the readings' s.d. (0.005 rad, 0.05 rad/s, 0.5 N·m) at 10-ms intervals "
                        "(per reading at Δt ×√(10 ms/Δt))",
        "delay": "s, extra sensory delay (rounded to whole steps)", "field": _FIELD, "field_gain": _FIELD_GAIN,
        "pulse": "(t_start s, t_end s, (fx, fy[, fz]) N) at the hand",
        "relinearize": "the iterative-LQG driver's largest number of iterations (0: the start-posture model)",
        "timestep": "s, the plant's step (None: its own, 10 ms for the registered plants but single_joint_arm's "
                    "1 ms); noises and the effort weight are per second, converted at it",
        "tau": "s, the actuators' first-order time constant (None: the plant's own); for two_link_arm_muscles "
               "a linear first-order activation instead of MuJoCo's muscle dynamics",
    },
}

COSTS = {
    "point_mass_reach": "costs: position error 100 m⁻² s⁻¹ over the last 50 ms (velocity ×0.1 s, force ×0.01 m/N); "
                        "effort 1.96e-4 N⁻² s⁻¹ on ∫|u|² dt (T&J's r/N per 10-ms step as a rate): "
                        "a 1-cm error held 50 ms costs 5e-4, as much as 2.3 N held 0.5 s",
    "target_jump_reach": "costs: as point_mass_reach (100 m⁻² s⁻¹ over 50 ms; effort 1.96e-4 N⁻² s⁻¹)",
    "single_joint_reach": "costs: mean squared angle error over the last 0.1 s, 1 rad⁻² (velocity ×0.2 s); effort "
                          "1e-4 (N·m)⁻² on the time average of u² (R = r/N): a 0.01-rad error costs as much as "
                          "1 N·m held throughout",
    "arm_reach": "costs: joint-angle error 1e5 rad⁻² s⁻¹ over the last 0.1 s (velocity ×0.2 s); effort 1e-3 "
                 "(N·m)⁻² s⁻¹ on ∫|u|² dt: a 1-mrad error held 0.1 s costs 0.01, as much as 1 N·m for 10 s; "
                 "design process noise 0.1 rad/s per √s on the joint velocities",
    "bimanual_reach": "costs: Diedrichsen 2007 S7–S8 per 10-ms step as printed (the task has no timestep): "
                      "c_p = 40 m⁻², c_v = 5 s²/m² rising as e^{−(MT − t)/51 ms}; effort w_u = 5e-5 N⁻² on the "
                      "hand-force equivalent of the torques",
    "telescopic_targets": "costs: T&J Sim 7 at 10 ms, (height error)² m⁻² × 1/(P+2) at each of the P = 4 target "
                          "times (point costs, not per s); effort r/N with T&J's r = 2e-5 on their u, "
                          "r·(1 − e^{−Δt/τ})² = 9.8e-7 N⁻² on ctrl",
    "reach": "costs: the options above (effort per second, R = effort·Δt per step); the estimator's design "
             "process noise 2 rad/s per √s on the joint velocities (0.2 rad/s per 10-ms step)",
}


def lines(task: str) -> list[str]:
    """The lines ``mjofc list`` prints for ``task``: one per option (``seed`` aside), then its costs."""
    out = [f"{name:<12} {unit}" for name, unit in OPTIONS.get(task, {}).items()]
    return out + ([COSTS[task]] if task in COSTS else [])
