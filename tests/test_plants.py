"""A plant from elsewhere: ``mjofc.models.load(PATH)``, ``mjofc.models.check`` and
``mjofc check-plant``."""

from __future__ import annotations

import warnings

import mujoco
import numpy as np
import pytest

from mjofc import models
from mjofc.models import PlantAdaptedWarning
from mjofc.scripts.cli import main

# two hinges, plain motors, a hand site: what a plant written elsewhere typically has
ARM = """<mujoco model="arm">
  <option timestep="0.01" {option}/>
  <default><joint type="hinge" axis="0 0 1" damping="0.05"/><geom type="capsule" size="0.02"/></default>
  <worldbody><geom name="torso" type="sphere" size="0.05" pos="0 -0.1 0"/><body name="upper"><joint name="shoulder" {limit}/><geom fromto="0 0 0 0.3 0 0"/>
    <inertial pos="0.15 0 0" mass="1.9" diaginertia="1e-4 0.014 0.014"/>
    <body name="fore" pos="0.3 0 0"><joint name="elbow" {elbow}/><geom fromto="0 0 0 0.3 0 0"/>
      <inertial pos="0.15 0 0" mass="1.5" diaginertia="1e-4 0.018 0.018"/><site name="{site}" pos="0.3 0 0"/>
      <body name="tip" pos="0.3 0 0"><geom fromto="0 0 0 0.05 0 0"/></body>
  </body></body></worldbody>
  <actuator><motor joint="shoulder" {motor}/><{second} joint="elbow" name="elbow_motor"/></actuator>
  {key}
  <sensor>{sensor}</sensor>
</mujoco>"""
KEY = '<keyframe><key name="start" qpos="0.7854 1.5708"/></keyframe>'


def arm(tmp_path, name="arm.xml", *, option="", limit="", elbow="", site="hand", motor="", second="motor",
        key=KEY, sensor=""):
    path = tmp_path / name
    path.write_text(ARM.format(option=option, limit=limit, elbow=elbow, site=site, motor=motor, second=second,
                               key=key, sensor=sensor))
    return path


def test_the_built_in_plants_follow_the_conventions():
    for name in models.names():
        model = models.load(name)
        sites = [model.site(i).name for i in range(model.nsite)]
        site = "hand" if "hand" in sites else None
        assert models.check(model, site) == [], name
    assert models.check(models.load("bimanual_pair"), "left_hand") == []
    assert models.check(models.load("bimanual_pair")) == [
        "no site 'hand' (the hand): sites in this model: left_hand, right_hand"]


def test_a_plain_arm_gets_sensors_and_muscle_filters_and_is_told_so(tmp_path):
    path = arm(tmp_path, key="")
    with pytest.warns(PlantAdaptedWarning) as caught:
        model = models.load(path)
    text = str(caught[0].message)
    for said in ("plain motor(s) shoulder, elbow_motor turned into first-order muscle filters", "tau = 0.04 s",
                 "unnamed actuator(s) named after their joint: shoulder", "contacts disabled",
                 "keyframe 'start' added", "sensors added: q_shoulder, dq_shoulder, q_elbow"):
        assert said in text
    assert models.check(model) == []
    assert model.na == model.nu == 2
    assert list(model.actuator_dyntype) == [mujoco.mjtDyn.mjDYN_FILTEREXACT] * 2
    assert np.allclose(model.actuator_dynprm[:, 0], 0.04)
    assert model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    assert set(models.sensor_names(model)) >= {"q_shoulder", "dq_elbow", "force_shoulder", "force_elbow_motor",
                                               "hand_pos", "hand_vel"}
    assert "; ".join(models.adaptations(path)) == text.split("conventions: ", 1)[1]


def test_the_common_parameters_apply_to_a_file(tmp_path):
    path = arm(tmp_path)
    with pytest.warns(PlantAdaptedWarning, match="tau as given"):
        model = models.load(path, tau=[0.03, 0.05], damping=0.2, timestep=0.005, gravity=False)
    assert np.allclose(model.actuator_dynprm[:, 0], [0.03, 0.05])
    assert np.allclose(model.dof_damping, 0.2) and model.opt.timestep == 0.005
    assert np.allclose(model.opt.gravity, 0.0)
    assert models.parameters(str(path)) == ("timestep", "tau", "damping", "gravity", "site")
    with pytest.raises(ValueError, match="unknown parameter 'M' for the MJCF file"):
        models.load(path, M=3)


def test_a_file_that_follows_the_conventions_loads_without_a_word():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        model = models.load(str(models.MODEL_DIR / "two_link_arm.xml"), tau=0.05)
    assert np.allclose(model.actuator_dynprm[:, 0], 0.05) and models.check(model) == []


def test_another_hand_site_is_named(tmp_path):
    path = arm(tmp_path, site="tip_site")
    with pytest.raises(ValueError, match="no site 'hand' for the hand .sites: tip_site; add one or pass site=NAME"):
        models.load(path)
    with pytest.warns(PlantAdaptedWarning, match="tip_site_pos"):
        model = models.load(path, site="tip_site")
    assert models.check(model, "tip_site") == []


@pytest.mark.parametrize("change, reason", [
    (dict(option='integrator="RK4"'), "RK4 integrator"),
    (dict(elbow='type="ball"'), "ball or free joint"),
    (dict(second="position kp='10'"), "actuator 'elbow_motor' is not a force actuator"),
    (dict(sensor='<jointvel name="q_shoulder" joint="shoulder"/>'), "sensor 'q_shoulder' is not the jointpos sensor"),
])
def test_what_cannot_be_repaired_is_refused_with_the_reason(tmp_path, change, reason):
    path = arm(tmp_path, **change)
    with pytest.raises(ValueError, match=f"cannot be used: .*{reason}"):
        models.load(path)


def test_check_names_each_problem(tmp_path):
    raw = models.check(arm(tmp_path, limit='range="-1 2"', motor='ctrlrange="-1 1"', key=""))
    for said in ("actuator '#0' has no activation dynamics (a plain motor)", "actuator '#0' has a ctrl range",
                 "joint 'shoulder' has a range limit", "contacts enabled and 3 geom pair(s) can collide",
                 "no keyframe 'start'", "missing sensor(s) q_shoulder"):
        assert any(said in p for p in raw), (said, raw)
    with pytest.warns(PlantAdaptedWarning, match="ctrl range removed.*joint range limit.*kept on shoulder"):
        model = models.load(arm(tmp_path, "b.xml", limit='range="-1 2"', motor='ctrlrange="-1 1"'))
    assert [p for p in models.check(model) if "range" in p] == [
        "joint 'shoulder' has a range limit: its constraint force is not in the linear model (a movement that "
        "reaches the limit departs from the plan)"]


def test_check_plant_prints_the_problems_and_exits_by_them(tmp_path, capsys):
    assert main(["check-plant", str(models.MODEL_DIR / "two_link_arm.xml")]) == 0
    assert "follows mjofc's plant conventions" in capsys.readouterr().out
    assert main(["check-plant", str(arm(tmp_path))]) == 1
    out = capsys.readouterr().out
    assert "convention problem(s):" in out and "mjofc.models.load would adapt it:" in out
    assert main(["check-plant", str(arm(tmp_path, "rk4.xml", option='integrator="RK4"'))]) == 1
    assert "mjofc.models.load refuses it" in capsys.readouterr().out
    assert main(["check-plant", str(tmp_path / "missing.xml")]) == 2
    (tmp_path / "bad.xml").write_text("<mujoco><worldbody>")
    assert main(["check-plant", str(tmp_path / "bad.xml")]) == 2
    assert "malformed MJCF" in capsys.readouterr().err
