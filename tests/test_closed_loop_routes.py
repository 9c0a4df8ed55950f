"""Short cuts of the batched closed loop that must not change its numbers: the independent
motor noise without its products with zeros, a new batch used without a reset, and the last
state's hand readings from a forward pass that stops at the stage they need."""

from __future__ import annotations

import glob
import os

import mujoco
import mujoco.batch
import numpy as np
import pytest

from mjofc import models
from mjofc.models.sensors import MotorNoise
from mjofc.tasks.experiments.reaching import arm_reach
from mjofc.tasks.sim.closed_loop import _stage_of, run_closed_loop
from mjofc.tasks.sim.perturbations import VelocityField, curl_field


@pytest.mark.parametrize("m", [1, 2, 6])
def test_independent_motor_noise_short_cut_gives_the_products_numbers(m):
    noise = MotorNoise(0.3)
    Ms = noise.M(m)
    sigma = noise.diagonal(Ms)
    assert np.array_equal(sigma, np.full(m, 0.3))
    scales = 10.0 ** np.repeat(np.arange(-3, 3), 100)[:, None]  # commands from 1e-3 to 1e2
    u = np.random.default_rng(1).standard_normal((600, m)) * scales
    fast = noise.apply(u, np.random.default_rng(7), Ms, sigma)
    loop = noise.apply(u, np.random.default_rng(7), Ms)
    assert np.array_equal(fast, loop)
    assert not np.array_equal(loop, u)  # the noise is there


def test_motor_noise_without_the_diagonal_form_takes_the_products():
    assert MotorNoise(0.3, kind="circular").diagonal(MotorNoise(0.3, kind="circular").M(2)) is None
    coupled = MotorNoise(matrices=(np.array([[0.1, 0.05], [0.0, 0.1]]),))
    assert coupled.diagonal(coupled.M(2)) is None
    one_matrix = MotorNoise(matrices=(np.diag([0.1, 0.2]),))  # one ε for both actuators: not independent
    assert one_matrix.diagonal(one_matrix.M(2)) is None
    assert MotorNoise(0.0).diagonal(MotorNoise(0.0).M(2)) is None


# a model whose defaults are not zeros: a free joint (a unit quaternion in qpos0), a hinge with
# a non-zero reference, a mocap body off the origin, an inactive weld, user data, a keyframe
DEFAULTS_NOT_ZERO = """
<mujoco>
  <size nuserdata="3"/>
  <worldbody>
    <body name="mocap" mocap="true" pos="0.1 0.2 0.3"/>
    <body name="ball" pos="0 0 1"><freejoint/><geom size="0.1"/>
      <body pos="0.2 0 0"><joint name="h" type="hinge" ref="0.4"/><geom size="0.05"/></body>
    </body>
  </worldbody>
  <equality><weld body1="ball" active="false"/></equality>
  <actuator><general joint="h" dyntype="filterexact" dynprm="0.04"/></actuator>
  <keyframe><key name="start" qpos="0 0 2 1 0 0 0 0.3"/></keyframe>
</mujoco>
"""
MODELS = sorted(os.path.basename(p)[:-4] for p in glob.glob(os.path.join(os.path.dirname(models.__file__), "*.xml")))


@pytest.mark.parametrize("name", MODELS + ["defaults not zero"])
@pytest.mark.parametrize("persistent", [False, True])
def test_a_new_batch_starts_where_a_reset_puts_it(name, persistent):
    if name == "defaults not zero":
        model = mujoco.MjModel.from_xml_string(DEFAULTS_NOT_ZERO)
        assert np.any(model.qpos0) and np.any(model.body_pos[model.body("mocap").id])
    else:
        model = models.load(name)
    b = mujoco.batch.Batch(model, 3, nthread=1, persistent=persistent)
    fresh = np.array(b.state, copy=True)
    b.reset(stage=mujoco.mjtStage.mjSTAGE_NONE)
    assert np.array_equal(fresh, b.state)


def test_new_and_reused_batches_give_the_same_run_and_the_last_hand_reading_is_mj_forwards():
    reach = arm_reach(duration=0.2, delay_steps=4)
    field = (VelocityField(body="forearm", site="hand", matrix=curl_field(13.0)),)
    for pert in ((), field):
        new = run_closed_loop(reach.lqg, reach.model, reach.policy, 4, np.random.default_rng(3), perturbations=pert)
        used = mujoco.batch.Batch(reach.model, 4, nthread=1)
        used.step(nstep=3)  # a batch that has run before: reset by the closed loop
        again = run_closed_loop(reach.lqg, reach.model, reach.policy, 4, np.random.default_rng(3),
                                perturbations=pert, batch=used)
        for k, a in new.arrays().items():
            assert np.array_equal(a, again.arrays()[k]), k
        d = mujoco.MjData(reach.model)
        for i in range(4):  # the last state's hand reading, from a full forward pass
            d.qpos[:], d.qvel[:], d.act[:] = new.qpos[i, -1], new.qvel[i, -1], new.act[i, -1]
            mujoco.mj_forward(reach.model, d)
            assert np.array_equal(new.hand["hand"][i, -1], d.sensor("hand_pos").data)
            assert np.array_equal(new.hand_vel["hand"][i, -1], d.sensor("hand_vel").data)


def test_the_stage_of_sensor_rows():
    model = models.load("two_link_arm")
    rows = lambda name: np.arange(model.sensor(name).adr[0], model.sensor(name).adr[0] + model.sensor(name).dim[0])
    assert _stage_of(model, rows("hand_pos")) == mujoco.mjtStage.mjSTAGE_VEL
    assert _stage_of(model, np.concatenate([rows("hand_pos"), rows("hand_vel")])) == mujoco.mjtStage.mjSTAGE_VEL
    assert _stage_of(model, rows("force_elbow")) == mujoco.mjtStage.mjSTAGE_ACC
