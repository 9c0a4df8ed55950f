"""Bad input to the model layer (perturbations, sensor/muscle/noise models, linearize, assemble,
LQGModel, load_xml, result files): each case raises at construction or call time with an error
naming the argument, what it got and what it expects."""

import numpy as np
import pytest

from mjofc import models
from mjofc.models.linearize import linearize, site_ik
from mjofc.models.lqg_model import assemble
from mjofc.models.sensors import MotorNoise, MuscleStage, SensorModel
from mjofc.tasks.sim.perturbations import ConstantForce, PositionField, VelocityField, curl_field
from mjofc.tasks.outputs.results import to_jsonable, write_json

NAN, INF = float("nan"), float("inf")
SN = ("q_shoulder", "q_elbow")


@pytest.fixture(scope="module")
def arm():
    m = models.load("two_link_arm")
    return m, linearize(m, "start")


@pytest.fixture(scope="module")
def lqg(arm):
    m, lin = arm
    return assemble(m, lin, SensorModel(SN, [0.01, 0.01]), targets={"target": 2})


# --- perturbations -------------------------------------------------------------------------
@pytest.mark.parametrize("make, err, match", [
    (lambda: VelocityField("b", "s", matrix=np.ones((3, 2))), ValueError, r"matrix must be 2×2 .* or 3×3 .*got shape \(3, 2\)"),
    (lambda: VelocityField("b", "s", matrix=np.ones((2, 3))), ValueError, r"VelocityField matrix .*\(2, 3\)"),
    (lambda: VelocityField("b", "s", matrix=np.ones(3)), ValueError, r"VelocityField matrix .*\(3,\)"),
    (lambda: VelocityField("b", "s", matrix=np.full((2, 2), NAN)), ValueError, r"VelocityField matrix must be finite"),
    (lambda: VelocityField("b", "s", matrix="curl"), TypeError, r"VelocityField matrix must be numeric; got 'curl'"),
    (lambda: ConstantForce("b", "s", vector=(1, 2)), ValueError, r"ConstantForce vector must be 3 numbers .*\(2,\)"),
    (lambda: ConstantForce("b", "s", vector=(NAN, 0, 0)), ValueError, r"ConstantForce vector must be finite"),
    (lambda: PositionField("b", "s", stiffness=10, axis=(0, 0, 0)), ValueError, r"axis must be a non-zero 3-vector"),
    (lambda: PositionField("b", "s", stiffness=10, axis=(1, 0)), ValueError, r"PositionField axis must be 3 numbers"),
    (lambda: PositionField("b", "s", stiffness=NAN), ValueError, r"PositionField stiffness must be finite"),
    (lambda: PositionField("b", "s", stiffness="10"), TypeError, r"PositionField stiffness must be a real number"),
    (lambda: PositionField("b", "s", anchor=(0, INF, 0)), ValueError, r"PositionField anchor must be finite"),
    (lambda: VelocityField(3, "s"), TypeError, r"VelocityField body must be a body name \(str\); got 3"),
    (lambda: VelocityField("b", "s", trials=np.ones((2, 2))), ValueError, r"trials must be .* shape \(n_trials,\)"),
    (lambda: VelocityField("b", "s", trials=[1, NAN]), ValueError, r"VelocityField trials must be finite"),
    (lambda: VelocityField("b", "s", window=(0.3, 0.1)), ValueError, r"window must have a finite start before its end"),
    (lambda: VelocityField("b", "s", window=(NAN, 1)), ValueError, r"finite start"),
    (lambda: VelocityField("b", "s", window=(0.1, NAN)), ValueError, r"finite start before its end"),
    (lambda: VelocityField("b", "s", window=(-0.1, 1)), ValueError, r"0 <= start < end"),
    (lambda: ConstantForce("b", "s", window=(0.1,)), ValueError, r"ConstantForce window must be \(start, end\)"),
])
def test_bad_perturbations_are_refused_on_construction(make, err, match):
    with pytest.raises(err, match=match):
        make()


def test_valid_perturbations_are_unchanged():
    v = VelocityField("b", "s", matrix=curl_field(13.0), window=(0, 1), trials=[True, False])
    assert v.window == (0.0, 1.0)
    np.testing.assert_array_equal(v.force(np.zeros((1, 3)), np.array([[1.0, 2.0, 0.0]])), [[26.0, -13.0, 0.0]])
    assert ConstantForce("b", "s", vector=(1, 0, 0), window=(0.1, np.inf)).window == (0.1, np.inf)
    p = PositionField("b", "s", stiffness=-5.0, axis=(2.0, 0, 0))  # a divergent field is allowed
    np.testing.assert_allclose(p.force(np.array([[1.0, 1.0, 0.0]]), None), [[5.0, 0.0, 0.0]])


# --- sensor, muscle and motor-noise models -------------------------------------------------
@pytest.mark.parametrize("kw, err, match", [
    (dict(sensors="q_shoulder", noise_sd=[0.1]), TypeError, r"SensorModel 'sensors': sensors must be a tuple .*\('q_shoulder',\)"),
    (dict(sensors=(1, 2), noise_sd=[0.1, 0.1]), TypeError, r"sensors must be sensor names \(str\)"),
    (dict(sensors=SN, noise_sd=[NAN, 0.01], name="proprio"), ValueError, r"SensorModel 'proprio'.*noise_sd.*finite.*nan"),
    (dict(sensors=SN, noise_sd=[INF, 0.01]), ValueError, r"SensorModel 'sensors'.*noise_sd.*finite.*inf"),
    (dict(sensors=SN, noise_sd="ab"), TypeError, r"noise_sd must be numbers; got 'ab'"),
    (dict(sensors=SN, noise_sd=[0.1, 0.1], filter_taus=(NAN,)), ValueError, r"filter_taus\) must be finite and > 0"),
    (dict(sensors=SN, noise_sd=[0.1, 0.1], filter_taus=(0.0,)), ValueError, r"filter_taus\) must be finite and > 0"),
    (dict(sensors=SN, noise_sd=[0.1, 0.1], delay_steps=True), TypeError, r"delay_steps must be a non-negative integer.*True"),
    (dict(sensors=SN, noise_sd=[0.1, 0.1], delay_steps=1.5), TypeError, r"delay_steps must be a non-negative integer.*1.5"),
    (dict(sensors=SN, noise_sd=[0.1, 0.1], delay_steps=-1), ValueError, r"delay_steps must be a non-negative integer.*-1"),
    (dict(sensors=SN, noise_sd=[0.1, 0.1], delay_steps=2, filter_taus=0.05), ValueError, r"not both"),
    (dict(sensors=SN, noise_sd=[0.1, 0.1], name=None), TypeError, r"SensorModel name must be a str"),
])
def test_bad_sensor_models_are_refused(kw, err, match):
    with pytest.raises(err, match=match):
        SensorModel(**kw)


def test_a_scalar_filter_tau_is_one_stage():
    sm = SensorModel(SN, [0.1, 0.1], filter_taus=0.05)
    assert sm.filter_taus == (0.05,) and sm.n_states(0.01) == 2


@pytest.mark.parametrize("make, err, match", [
    (lambda: MotorNoise(-0.5), ValueError, r"MotorNoise sigma must be finite and >= 0; got -0.5"),
    (lambda: MotorNoise(NAN), ValueError, r"MotorNoise sigma must be finite and >= 0; got nan"),
    (lambda: MotorNoise("0.1"), TypeError, r"MotorNoise sigma must be a real number"),
    (lambda: MotorNoise(0.0, kind="foo"), ValueError, r"kind must be one of 'independent', 'circular'; got 'foo'"),
    (lambda: MotorNoise(matrices=(np.full((2, 2), NAN),)), ValueError, r"matrices\[0\] must be a finite square"),
    (lambda: MuscleStage("0.04"), TypeError, r"MuscleStage tau must be a real number \(s\); got '0.04'"),
    (lambda: MuscleStage(0), ValueError, r"tau must be finite and > 0 s; got 0"),
    (lambda: MuscleStage(NAN), ValueError, r"tau must be finite and > 0 s; got nan"),
])
def test_bad_muscle_and_motor_noise_are_refused(make, err, match):
    with pytest.raises(err, match=match):
        make()


# --- linearize, site_ik --------------------------------------------------------------------
@pytest.mark.parametrize("args, kw, err, match", [
    (("start",), dict(ctrl=[NAN, NAN]), ValueError, r"ctrl must be finite"),
    (("start",), dict(eps=0), ValueError, r"eps must be finite and > 0"),
    (("start",), dict(eps=-1.0), ValueError, r"eps must be finite and > 0"),
    (("start",), dict(eps="1e-6"), TypeError, r"eps must be a real number"),
    (((np.full(2, NAN), np.zeros(2), np.zeros(2)),), {}, ValueError, r"state qpos must be finite"),
    (((np.zeros(2), np.zeros(2)),), {}, ValueError, r"tuple \(qpos, qvel, act\) of 3 arrays; got a tuple of 2"),
    ((3,), {}, TypeError, r"state must be a keyframe name \(str\), None or a tuple .*got 3"),
])
def test_bad_operating_points_are_refused(arm, args, kw, err, match):
    with pytest.raises(err, match=match):
        linearize(arm[0], *args, **kw)


@pytest.mark.parametrize("target, q0, match", [
    ([0.0, 0.5, 0.1], None, r"site_ik target must be 2 finite numbers"),
    ([NAN, 0.5], None, r"site_ik target must be 2 finite numbers"),
    ([0.0, 0.5], np.zeros(5), r"site_ik qpos_init must be 2 finite numbers \(nq\); got shape \(5,\)"),
])
def test_bad_site_ik_input_is_refused(arm, target, q0, match):
    m, lin = arm
    with pytest.raises(ValueError, match=match):
        site_ik(m, "hand", target, lin.qpos0 if q0 is None else q0)


# --- assemble and LQGModel -----------------------------------------------------------------
def test_a_linearization_of_another_model_is_refused(arm):
    m, _ = arm
    other = linearize(models.load("point_mass_1d"))
    with pytest.raises(ValueError, match=r"linearization does not match the model: state size \(2nv \+ na\) 3 vs 6; "
                                         r"controls \(nu\) 1 vs 2; sensor readings \(nsensordata\) 9 vs 12"):
        assemble(m, other, SensorModel(SN, [0.1, 0.1]))


@pytest.mark.parametrize("kw, match", [
    (dict(sensors=["q_shoulder"]), r"sensors must be SensorModel objects"),
    (dict(muscle=0.04), r"muscle must be a MuscleStage or None"),
    (dict(motor_noise=0.1), r"motor_noise must be a MotorNoise"),
])
def test_assemble_refuses_wrong_types(arm, kw, match):
    m, lin = arm
    args = dict(sensors=SensorModel(SN, [0.1, 0.1])) | kw
    with pytest.raises(TypeError, match=match):
        assemble(m, lin, args.pop("sensors"), **args)


@pytest.mark.parametrize("call, match", [
    (lambda q: q.quantity("hand_pos", [5]), r"components of sensor 'hand_pos' must be indices 0 to 2 \(it reads 3"),
    (lambda q: q.quantity("hand_pos", [0.5]), r"components of sensor 'hand_pos' must be indices"),
    (lambda q: q.quantity({"hand_pos": NAN}), r"coefficient of sensor 'hand_pos' must be a finite number"),
    (lambda q: q.error("hand_pos", [1, 2]), r"target of 'hand_pos' must be a number, 3 numbers .*got shape \(2,\)"),
    (lambda q: q.error("hand_pos", [NAN, 0], [0, 1]), r"target of 'hand_pos' must be finite"),
    (lambda q: q.initial_state(target=[1, 2, 3]), r"initial_state target must be a number or 2 numbers .*\(3,\)"),
    (lambda q: q.initial_state(target=[NAN, 0]), r"initial_state target must be finite"),
])
def test_bad_lqg_model_queries_are_refused(lqg, call, match):
    with pytest.raises(ValueError, match=match):
        call(lqg)


def test_valid_lqg_model_queries_are_unchanged(lqg):
    E = lqg.error("hand_pos", [0.1, 0.2], [0, 1])
    np.testing.assert_array_equal(E, lqg.quantity("hand_pos", [0, 1]) - np.outer([0.1, 0.2], lqg.x0))
    np.testing.assert_array_equal(lqg.quantity("hand_pos", [-1]), lqg.quantity("hand_pos", [2]))
    x = lqg.initial_state(target=[0.1, 0.5])
    assert x[lqg.blocks["target"]].tolist() == [0.1, 0.5]


# --- load_xml, result files ----------------------------------------------------------------
@pytest.mark.parametrize("arg, err, match", [
    (None, TypeError, r"load_xml takes MJCF text \(str\); got NoneType"),
    (b"<mujoco/>", TypeError, r"got bytes; decode it first"),
    (models.MODEL_DIR / "two_link_arm.xml", TypeError, r"not a path .*read_text\(\)"),
    (str(models.MODEL_DIR / "two_link_arm.xml"), ValueError, r"takes MJCF text, not a file path .*read_text\(\)"),
    ("<mujoco><option timestep='-1'/></mujoco>", ValueError, r"<option timestep> must be finite and > 0 s; got -1"),
    ("<mujoco><option timestep='0'/></mujoco>", ValueError, r"<option timestep> must be finite and > 0 s; got 0"),
])
def test_load_xml_refuses_bad_input(arg, err, match):
    with pytest.raises(err, match=match):
        models.load_xml(arg)


@pytest.mark.parametrize("data, err, match", [
    ({"metrics": {"a": NAN}}, ValueError, r"non-finite number \(nan\) at metrics\.a to a result file"),
    ({"a": np.array([1.0, INF])}, ValueError, r"non-finite number \(inf\) at a\[1\]"),
    ({"a": [{"b": {1, 2}}]}, TypeError, r"cannot write set at a\[0\]\.b to JSON"),
])
def test_result_files_name_the_key_of_a_bad_value(tmp_path, data, err, match):
    with pytest.raises(err, match=match):
        write_json(tmp_path / "m.json", data)
    assert not list(tmp_path.iterdir())  # nothing written


def test_to_jsonable_is_unchanged_for_valid_values():
    assert to_jsonable({"a": (1, np.float32(2)), "b": np.array([[1, 2]]), "c": np.array(3.0), 4: [True, None]}) == \
        {"a": [1, 2.0], "b": [[1, 2]], "c": 3.0, "4": [True, None]}
