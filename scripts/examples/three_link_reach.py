"""Your own plant: a planar three-link arm (shoulder, elbow, wrist) written here as MJCF — joints,
plain motors and a hand site, nothing else — reaching 10 cm forward in 0.5 s on MuJoCo. mjofc
adds the sensors and muscle filters (and says so), states the costs in task space and solves
them by iterative LQG along the mean path.    python scripts/examples/three_link_reach.py [--trials N]
"""
import sys
import tempfile
from pathlib import Path

from mjofc.tasks.runs.task_run import run_task

ARM = """<mujoco model="three_link">
  <option timestep="0.01"/>
  <default><joint type="hinge" axis="0 0 1" damping="0.05"/><geom type="capsule" size="0.02"/></default>
  <worldbody><body name="upper"><joint name="shoulder"/><geom fromto="0 0 0 0.3 0 0"/>
    <inertial pos="0.15 0 0" mass="1.9" diaginertia="1e-4 0.014 0.014"/>
    <body name="fore" pos="0.3 0 0"><joint name="elbow"/><geom fromto="0 0 0 0.26 0 0"/>
      <inertial pos="0.13 0 0" mass="1.3" diaginertia="1e-4 0.01 0.01"/>
      <body name="palm" pos="0.26 0 0"><joint name="wrist"/><geom fromto="0 0 0 0.08 0 0"/>
        <inertial pos="0.04 0 0" mass="0.4" diaginertia="1e-4 5e-4 5e-4"/><site name="hand" pos="0.08 0 0"/>
  </body></body></body></worldbody>
  <actuator><motor joint="shoulder"/><motor joint="elbow"/><motor joint="wrist"/></actuator>
  <keyframe><key name="start" qpos="0.7854 1.5708 0"/></keyframe>
</mujoco>"""


def main(trials=100, seed=0):
    with tempfile.TemporaryDirectory() as tmp:
        plant = Path(tmp, "three_link.xml")
        plant.write_text(ARM)
        run = run_task("reach", trials=trials, seed=seed, options=dict(plant=str(plant), target=(0.0, 0.1)))
    print(run.env.task.reach.ilqg.report())
    print(f"mean hand end point {1e3 * run['hand_end_error_mean_path_m']:.2f} mm from the target on MuJoCo "
          f"({trials} trials); iterative LQG converged: {run['ilqg_converged']} ({run['ilqg_iterations']} iterations)")
    return run


if __name__ == "__main__":
    main(int(sys.argv[sys.argv.index("--trials") + 1]) if "--trials" in sys.argv else 100)
