"""Narrow versus wide target with a mechanical pulse (after Nashed, Crevecoeur & Scott 2012): a
4-N push to the right for 70 ms early in a 10-cm forward reach of the two-link arm. A narrow
target makes the controller bring the hand back to the line; a wide bar tolerates lateral
error, so the optimal controller leaves it where the pulse put it (the minimum intervention
principle, Todorov & Jordan 2002).    python scripts/examples/narrow_vs_wide.py [--trials N]
"""
import sys

from mjofc.tasks.runs.task_run import run_task

TARGETS = {"narrow": (0.01, 0.01), "wide": (0.01, 0.1)}  # (along, across) half-widths of the target, m
PULSE = (0.1, 0.17, (4.0, 0.0))  # from 0.1 s to 0.17 s, 4 N along +x: to the right of the motion


def main(trials=100, seed=0):
    lateral = {}
    for name, size in TARGETS.items():
        run = run_task("reach", trials=trials, seed=seed, options=dict(target=(0.0, 0.1), target_size=size, pulse=PULSE))
        lateral[name] = (run["hand_lateral_end_m"], run["hand_lateral_end_m_se"])
        print(f"{name:6s} target, half-widths {size} m: lateral end deviation {1e3 * lateral[name][0]:5.1f} ± "
              f"{1e3 * lateral[name][1]:.1f} mm (s.e., {trials} trials; peak {1e3 * run['hand_lateral_peak_m']:.1f} mm)")
    return lateral


if __name__ == "__main__":
    main(int(sys.argv[sys.argv.index("--trials") + 1]) if "--trials" in sys.argv else 100)
