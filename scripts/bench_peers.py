"""mjofc's closed loop against MotorNet 0.3.0's torque and muscle arms on the same reach.

MotorNet lives in a virtual environment of its own, never a dependency of mjofc::

    python3 -m venv /tmp/motornet-venv
    /tmp/motornet-venv/bin/pip install torch==2.13.0   # this exact pin takes the CPU wheel; an
                                                       # unpinned torch pulls a multi-GB CUDA build
    /tmp/motornet-venv/bin/pip install motornet==0.3.0

    python -m mjofc.scripts.bench_peers [--motornet-python PATH] [--trials 1000] [--steps 60] [--repeats 5]

``--motornet-python`` (or the environment variable ``MJOFC_MOTORNET_PYTHON``; default
``/tmp/motornet-venv/bin/python``) is that environment's interpreter: MotorNet's side runs in a
subprocess of it (one torch thread, ``torch.set_num_threads(1)``, under ``torch.no_grad()``,
float32), which times one run per request, so that the two sides' runs interleave; the ratios
are of the medians.

The reach, on both sides: ``--trials`` trials of ``--steps`` time points at dt = 10 ms from the
posture shoulder 45°, elbow 90°; a 4-step sensory delay and sensor noise; signal-dependent motor
noise (σ = 0.2 per control, u_i (1 + σ ε_i)); an estimator of mjofc's size (n = 33 states:
x̂' = [x̂ u y] G[t], u = x̂ L[t], time-varying); every step's state, command, estimate and
reading recorded; once with a 13 N·s/m curl field on the hand, once without.

* mjofc: :func:`~mjofc.tasks.sim.closed_loop.run_closed_loop` of
  :func:`~mjofc.tasks.experiments.reaching.arm_reach` (``delay_steps=4``,
  ``second_order_muscle=True``) on MuJoCo's two-link arm, float64, its LQG policy and Kalman
  estimator, the field through ``xfrc_applied``; a new batch each run, as a user's call makes.
* MotorNet torque arm: ``motornet.effector.Reacher`` with ``motornet.muscle.ReluMuscle`` —
  MotorNet's two-link arm (``TwoDofArm``) driven by four actuators of constant moment arms
  (shoulder and elbow flexor, extensor) whose force is linear in their activation, i.e. joint
  torques through activation dynamics, as mjofc's arm; ``Effector.step(commands,
  endpoint_load=...)``; senses the joint state and the four forces (8).
* MotorNet muscle arm: ``motornet.effector.RigidTendonArm26`` with
  ``motornet.muscle.RigidTendonHillMuscle`` (six muscles); senses the joint state and the muscle
  lengths and velocities (16).
* Each arm also inside ``motornet.environment.Environment``, with MotorNet's own delays and noise
  (``proprioception_delay``, ``vision_delay``, ``proprioception_noise``, ``vision_noise``): its
  observation is the estimator's y.

MuJoCo's own stepping of the same batch on the closed loop's route, without a controller
(:func:`mjofc.scripts.bench_closed_loop.raw_batch`), is timed beside them: its ratios to MotorNet's
torque and muscle arms bound what any controller that steps MuJoCo's CPU batch once per control
update can reach against them (``Batch.step``: the fastest such route measured in
:mod:`mjofc.scripts.bench_closed_loop`; ``Batch.rollout`` is faster, but runs open loop).

Every MotorNet effector has joint damping 0.05 N·m·s/rad, as mjofc's arm, and takes the field
as ``endpoint_load``. MotorNet's estimator gains are seeded random matrices of the sizes above
(contracting, so that nothing diverges): the timing is of the loop, not of a policy. Goals:
mjofc / torque arm ≥ 1.0, mjofc / muscle arm ≥ 1.5. The load average is printed with the
numbers: on a shared machine the absolute figures move with it, the ratios less.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np

from mjofc.tasks.experiments.reaching import arm_reach
from mjofc.scripts.bench_closed_loop import raw_batch, route
from mjofc.tasks.sim.closed_loop import run_closed_loop
from mjofc.tasks.sim.perturbations import VelocityField, curl_field

__all__ = ["main", "MOTORNET_SIDE"]

DEFAULT_PYTHON = "/tmp/motornet-venv/bin/python"
FIELD = 13.0  # N·s/m, curl
ARMS = ("torque", "torque-env", "muscle", "muscle-env")

#: MotorNet's side, run by the MotorNet environment's python: argv[1] is the set-up (JSON); each
#: request line on stdin names an arm and the field; it answers one JSON line per request.
MOTORNET_SIDE = r'''
import json, sys, time
import numpy as np, torch, motornet as mn
cfg = json.loads(sys.argv[1])
torch.set_num_threads(1)
B, N, dt, d, n, sigma = cfg["trials"], cfg["steps"], cfg["dt"], cfg["delay"], cfg["n"], cfg["sigma"]
CURL = torch.tensor(cfg["curl"], dtype=torch.float32)
gen = torch.Generator().manual_seed(cfg["seed"])
Q0 = torch.tensor([[np.pi / 4, np.pi / 2, 0.0, 0.0]]).repeat(B, 1)


def gains(m, p):  # contracting estimator and feedback gains, time-varying as mjofc's
    Lt = 0.01 * torch.randn(N - 1, n, m, generator=gen)
    G = torch.cat([0.5 * torch.eye(n).expand(N - 1, n, n) + 0.01 * torch.randn(N - 1, n, n, generator=gen),
                   0.01 * torch.randn(N - 1, m + p, n, generator=gen)], dim=1).contiguous()
    return Lt, G


def torque_arm():  # MotorNet's torque-driven arm: four ReLU actuators with constant moment arms
    return mn.effector.Reacher(muscle=mn.muscle.ReluMuscle(), timestep=dt, damping=0.05,
                               muscle_kwargs={"max_isometric_force": [20.0] * 4})


def muscle_arm():
    return mn.effector.RigidTendonArm26(muscle=mn.muscle.RigidTendonHillMuscle(), timestep=dt, damping=0.05)


def senses_torque(eff):  # joint angles and velocities, actuator forces
    return torch.cat([eff.states["joint"], eff.states["muscle"][:, eff.force_index]], dim=1)


def senses_muscle(eff):  # joint angles and velocities, muscle lengths and velocities
    mus = eff.states["muscle"]
    return torch.cat([eff.states["joint"], mus[:, 1], mus[:, 2]], dim=1)


def closed_loop(eff, senses, Lt, G, field):
    m, p = Lt.shape[2], G.shape[1] - n - Lt.shape[2]
    sd = 0.01 * torch.ones(p)
    rec_s, rec_y = torch.empty(N, B, p), torch.empty(N - 1, B, p)
    rec_u, rec_x = torch.empty(N - 1, B, m), torch.empty(N, B, n)
    eff.reset(options={"batch_size": B, "joint_state": Q0})
    xhat, zero = torch.zeros(B, n), torch.zeros(B, 2)
    delay = [senses(eff)] * d  # the last d readings, oldest first
    for t in range(N - 1):
        s = senses(eff)
        rec_s[t], rec_x[t] = s, xhat
        delay.append(s)
        y = delay.pop(0) + sd * torch.randn(B, p, generator=gen)
        u = xhat @ Lt[t]
        xhat = torch.cat([xhat, u, y], dim=1) @ G[t]
        un = u * (1.0 + sigma * torch.randn(B, m, generator=gen))
        eff.step(un, endpoint_load=eff.states["cartesian"][:, 2:] @ CURL.T if field else zero)
        rec_u[t], rec_y[t] = un, y
    rec_s[N - 1], rec_x[N - 1] = senses(eff), xhat
    return float(eff.states["fingertip"].mean())


def environment_loop(env, senses, Lt, G, field):
    m, p = Lt.shape[2], G.shape[1] - n - Lt.shape[2]
    rec_y, rec_u, rec_x = torch.empty(N, B, p), torch.empty(N - 1, B, m), torch.empty(N, B, n)
    y, _ = env.reset(seed=cfg["seed"], options={"batch_size": B, "joint_state": Q0})
    xhat, zero = torch.zeros(B, n), torch.zeros(B, 2)
    for t in range(N - 1):
        rec_y[t], rec_x[t] = y, xhat
        u = xhat @ Lt[t]
        xhat = torch.cat([xhat, u, y], dim=1) @ G[t]
        un = u * (1.0 + sigma * torch.randn(B, m, generator=gen))
        y = env.step(un, endpoint_load=env.states["cartesian"][:, 2:] @ CURL.T if field else zero)[0]
        rec_u[t] = un
    rec_y[N - 1], rec_x[N - 1] = y, xhat
    return float(env.states["fingertip"].mean())


def environment(eff):
    return mn.environment.Environment(effector=eff, max_ep_duration=(N - 1) * dt, proprioception_delay=d * dt,
                                      vision_delay=d * dt, proprioception_noise=0.01, vision_noise=0.01,
                                      differentiable=True)


with torch.no_grad():
    env_t, env_m = environment(torque_arm()), environment(muscle_arm())
    runs = {"torque": (closed_loop, torque_arm(), senses_torque, gains(4, 8)),
            "muscle": (closed_loop, muscle_arm(), senses_muscle, gains(6, 16)),
            "torque-env": (environment_loop, env_t, None, gains(4, env_t.observation_space.shape[0])),
            "muscle-env": (environment_loop, env_m, None, gains(6, env_m.observation_space.shape[0]))}
    print(json.dumps({"ready": True, "torch": torch.__version__, "motornet": getattr(mn, "__version__", "?"),
                      "threads": torch.get_num_threads()}), flush=True)
    for line in sys.stdin:
        req = json.loads(line)
        fn, plant, senses, (Lt, G) = runs[req["arm"]]
        t0 = time.perf_counter()
        check = fn(plant, senses, Lt, G, req["field"])
        print(json.dumps({"seconds": time.perf_counter() - t0, "check": check}), flush=True)
'''


class MotorNet:
    """MotorNet's side, a subprocess of ``python``: :meth:`run` times one run there."""

    def __init__(self, python: str, cfg: dict):
        if not os.path.exists(python):
            raise SystemExit(f"no MotorNet environment at {python}: set it up as this script's docstring says, or "
                             "give its interpreter with --motornet-python (or MJOFC_MOTORNET_PYTHON)")
        self.proc = subprocess.Popen([python, "-c", MOTORNET_SIDE, json.dumps(cfg)], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, text=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
        self.info = self._answer()

    def _answer(self) -> dict:
        line = self.proc.stdout.readline()
        if not line:
            raise SystemExit(f"MotorNet's side stopped (exit status {self.proc.wait()}); see its error above")
        return json.loads(line)

    def run(self, arm: str, field: bool) -> float:
        self.proc.stdin.write(json.dumps({"arm": arm, "field": field}) + "\n")
        self.proc.stdin.flush()
        out = self._answer()
        if not np.isfinite(out["check"]):
            raise SystemExit(f"MotorNet's {arm} arm produced non-finite states")
        return out["seconds"]

    def close(self) -> None:
        self.proc.stdin.close()
        self.proc.wait()


def _load() -> str:
    return "load average %.2f %.2f %.2f" % os.getloadavg()


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(prog="python -m mjofc.scripts.bench_peers", description=__doc__.splitlines()[0])
    ap.add_argument("--motornet-python", default=os.environ.get("MJOFC_MOTORNET_PYTHON", DEFAULT_PYTHON))
    ap.add_argument("--trials", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=60)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--nthread", type=int, default=0, help="mjofc's batch threads (0: all CPUs, the default)")
    args = ap.parse_args(argv)
    T, N, dt, delay = args.trials, args.steps, 0.01, 4
    reach = arm_reach(duration=(N - 1) * dt, delay_steps=delay, second_order_muscle=True)
    field = (VelocityField(body="forearm", site="hand", matrix=curl_field(FIELD)),)
    cfg = dict(trials=T, steps=N, dt=dt, delay=delay, n=reach.lqg.n, sigma=0.2, seed=0,
               curl=curl_field(FIELD).tolist())
    mn = MotorNet(args.motornet_python, cfg)
    print(f"{_load()}; {os.cpu_count()} CPUs; MotorNet {mn.info['motornet']}, torch {mn.info['torch']} "
          f"({mn.info['threads']} thread); mjofc batch nthread={args.nthread}")

    def mjofc(perturbations):
        def run():
            t0 = time.perf_counter()
            run_closed_loop(reach.lqg, reach.model, reach.policy, T, np.random.default_rng(0),
                            perturbations=perturbations, nthread=args.nthread)
            return time.perf_counter() - t0
        return run

    def raw(perturbations):  # MuJoCo's own stepping of the same batch on the closed loop's route, no controller
        go = raw_batch(reach.model, reach.lqg.lin, T, N, args.nthread, False, route(reach, perturbations))

        def run():
            t0 = time.perf_counter()
            go()
            return time.perf_counter() - t0
        return run

    items = {}
    for with_field in (True, False):
        items[("mjofc", with_field)] = mjofc(field if with_field else ())
        items[("raw", with_field)] = raw(field if with_field else ())
        for arm in ARMS:
            items[(arm, with_field)] = (lambda a, f: lambda: mn.run(a, f))(arm, with_field)
    times = {k: [] for k in items}
    try:
        for run in items.values():
            run()  # warm-up
        for _ in range(args.repeats):
            for k, run in items.items():
                times[k].append(run())
    finally:
        mn.close()
    rate = {k: T * (N - 1) / statistics.median(v) for k, v in times.items()}
    names = {"mjofc": "mjofc closed loop (MuJoCo, LQG)", "raw": "  MuJoCo's Batch.step alone (no controller)",
             "torque": "MotorNet torque arm (Reacher, ReLU)",
             "torque-env": "  the same in its Environment", "muscle": "MotorNet muscle arm (RigidTendonArm26)",
             "muscle-env": "  the same in its Environment"}
    print(f"{T} trials x {N - 1} steps, dt {dt * 1e3:g} ms, {delay}-step delay; median of {args.repeats}, "
          f"interleaved; trial-steps/s; {_load()}")
    print(f"  {'':42s} {'curl field':>12s} {'no field':>12s}")
    for key, name in names.items():
        print(f"  {name:42s} {rate[(key, True)]:12,.0f} {rate[(key, False)]:12,.0f}")
    print(f"  {'ratios (of the medians)':46s} {'curl field':>10s} {'no field':>10s}   goal")
    for key, goal in (("torque", 1.0), ("torque-env", 1.0), ("muscle", 1.5), ("muscle-env", 1.5)):
        r = [rate[("mjofc", f)] / rate[(key, f)] for f in (True, False)]
        label = f"MotorNet {key.split('-')[0]} arm" + (" in its Environment" if key.endswith("env") else "")
        print(f"  mjofc / {label:38s} {r[0]:10.2f} {r[1]:10.2f}   >= {goal:g}")
    for key, which in (("torque", "first"), ("muscle", "third")):
        r = [rate[("raw", f)] / rate[(key, f)] for f in (True, False)]
        label = f"MuJoCo's step alone / MotorNet {key} arm"
        print(f"  {label:46s} {r[0]:10.2f} {r[1]:10.2f}   "
              f"(the ceiling of the {which} ratio)")
    return rate


if __name__ == "__main__":
    main()
