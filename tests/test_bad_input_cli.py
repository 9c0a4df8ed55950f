"""Bad input at the ``mjofc run`` / ``mjofc reproduce`` level: task option values refused with
their name (registry, task factories, target jumps), destinations checked before anything
runs, and result folders replaced whole or not at all (never new files beside stale ones)."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest
from dm_control.utils import containers

from mjofc.scripts.cli import main
from mjofc.tasks import reproductions
from mjofc.tasks.envs import registry
from mjofc.tasks.experiments import reaching
from mjofc.tasks.outputs import results
from mjofc.tasks.runs import task_run as experiment

from cli_helpers import one_error_line


def _snapshot(folder) -> dict:
    """{name: bytes} of the files in ``folder`` (its manifest included)."""
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def _no_leftovers(parent) -> None:
    """No staging folder or temporary file is left beside the results (a manifest is no leftover)."""
    hidden = [p.name for p in parent.iterdir() if p.name.startswith(".") and p.name != results.MANIFEST]
    assert not hidden, hidden


@pytest.fixture
def no_simulation(monkeypatch):
    """Fail the test if the closed loop runs (a bad destination must be refused before it)."""
    def refuse(*args, **kwargs):
        raise AssertionError("simulated although a destination was bad")
    monkeypatch.setattr(experiment, "run_closed_loop", refuse)


# --- task option values (--opt) ------------------------------------------------------------
@pytest.mark.parametrize("task, opts, message", [
    ("point_mass_reach", ["duration=abc"], "duration must be a finite number > 0 (s); got 'abc'"),
    ("point_mass_reach", ["duration=-1"], "duration must be a finite number > 0 (s); got -1"),
    ("point_mass_reach", ["duration=0.001"], "duration must be at least one time step of the model (dt = 0.01 s)"),
    ("point_mass_reach", ["sensor_noise=nan"], "sensor_noise must be a finite number >= 0; got 'nan'"),
    ("point_mass_reach", ["motor_noise=-1"], "motor_noise must be a finite number >= 0"),
    ("point_mass_reach", ["target=(1,2,3)"], "target must be (x, y) in m: 2 finite number(s); got (1, 2, 3)"),
    ("point_mass_reach", ["gate=(proprio,0,0.1)"],
     "gate must be (modality, start s, end s), e.g. ('proprio', 0.1, 0.3); got '(proprio,0,0.1)' "
     "(quote the modality name)"),
    ("point_mass_reach", ["gate=('proprio','a',0.1)"], "gate start must be a finite number; got 'a'"),
    ("point_mass_reach", ["field=spiral"], "field must be 'curl', 'left' or 'right'; got 'spiral'"),
    ("point_mass_reach", ["field_gain=inf"], "field_gain must be a finite number; got 'inf'"),
    ("point_mass_reach", ["seed=-1"], "not the task option 'seed'"),
    ("target_jump_reach", ["duration=0.1", "jump=(5,(0.01,0))"],
     "target jump time must be a number of seconds inside the trial (0 to 0.1 s, the end excluded); got 5.0"),
    ("target_jump_reach", ["duration=0.1", "jump=(0.05,(1,2,3))"],
     "jump of 'target': delta must be 2 finite number(s) (the size of the target block, or one for all); "
     "got (1.0, 2.0, 3.0)"),
    ("target_jump_reach", ["jump=0.2"], "jump must be (time s, delta), e.g. (0.2, (0.05, 0.0)); got 0.2"),
    ("arm_reach", ["direction=(0,0)"], "direction must be a non-zero (x, y) vector; got (0, 0)"),
    ("arm_reach", ["distance=-0.1"], "distance must be a finite number >= 0 (m); got -0.1"),
    ("single_joint_reach", ["target_angle=nan"], "target_angle must be a finite number (rad); got 'nan'"),
    ("bimanual_reach", ["field_gain=abc"], "field_gain must be a finite number; got 'abc'"),
])
def test_bad_option_value_is_one_line_naming_it(task, opts, message, tmp_path, capsys):
    out = tmp_path / "o"
    argv = ["run", task, "--trials", "2", "--out", str(out)]
    for o in opts:
        argv += ["--opt", o]
    assert main(argv) == 2
    assert message in one_error_line(capsys)
    assert not out.exists()


def test_registry_load_names_bad_values():
    with pytest.raises(ValueError, match=r"duration must be a finite number > 0 \(s\); got 'abc'"):
        registry.load("point_mass_reach", duration="abc")
    with pytest.raises(ValueError, match=r"motor_noise must be a finite number >= 0 .*; got -1"):
        registry.load("point_mass_reach", duration=0.1, motor_noise=-1)
    with pytest.raises(ValueError, match="field must be 'curl', 'left' or 'right'; got 'spiral'"):
        registry.load("point_mass_reach", duration=0.1, field="spiral")  # also with field_gain 0
    with pytest.raises(ValueError, match=r"unknown option \('colour'\); its options: target"):
        registry.load("point_mass_reach", colour=1)


def test_registry_load_turns_a_type_error_into_a_clear_message(monkeypatch):
    def fake(gain=1.0):
        return gain + 1

    suite = containers.TaggedTasks()
    suite.add()(fake)
    monkeypatch.setattr(registry, "SUITE", suite)
    with pytest.raises(ValueError, match=r"task 'fake': an option has a value of the wrong type .*"
                                         r"options given: gain='x'; .*defaults.*gain=1\.0"):
        registry.load("fake", gain="x")


@pytest.mark.parametrize("factory, kwargs, message", [
    (reaching.point_mass_reach, dict(delay_steps=1.5), "delay_steps must be an integer >= 0 (time steps); got 1.5"),
    (reaching.point_mass_reach, dict(delay_steps=True), "delay_steps must be an integer >= 0"),
    (reaching.point_mass_reach, dict(effort=0), "effort must be a finite number > 0 (N⁻² per s); got 0"),
    (reaching.point_mass_reach, dict(sensor_scale=float("nan")), "sensor_scale must be a finite number >= 0"),
    (reaching.arm_reach, dict(hold=0.001), "hold must be at least one time step of the model (dt = 0.01 s)"),
    (reaching.arm_reach, dict(model_noise=-1), "model_noise must be a finite number >= 0"),
    (reaching.arm_reach, dict(direction="up"), "direction must be a non-zero (x, y) vector: 2 finite number(s); "
                                               "got 'up'"),
    (reaching.single_joint_reach, dict(hold=0), "hold must be a finite number > 0 (s); got 0"),
    (reaching.pole_targets, dict(times=(0.5, 0.25)), "times must be finite increasing times >= 0 (s)"),
    (reaching.pole_targets, dict(offsets=(0.3,)), "offsets must be one height offset (m) per time in times"),
])
def test_reaching_factories_name_bad_arguments(factory, kwargs, message):
    with pytest.raises(ValueError) as info:
        factory(**kwargs)
    assert message in str(info.value)


def test_environment_refuses_a_jump_outside_the_trial_or_of_the_wrong_size():
    from mjofc.tasks.sim.runtime import TargetJump
    from mjofc.tasks.envs.environment import make_environment

    reach = reaching.point_mass_reach(duration=0.1)
    with pytest.raises(ValueError, match=r"target jump time must be .* inside the trial \(0 to 0\.1 s.*got 0\.1"):
        make_environment(reach, jumps=(TargetJump("target", 0.1, (0.01, 0.0)),))
    with pytest.raises(ValueError, match=r"delta must be 2 finite number\(s\) .*got \(0\.01, nan\)"):
        make_environment(reach, jumps=(TargetJump("target", 0.05, (0.01, float("nan"))),))
    env = make_environment(reach, jumps=(TargetJump("target", 0.05, (0.01,)),))  # one for all: accepted
    assert env.task.jumps[0].delta == (0.01,)


# --- destinations, before anything runs ----------------------------------------------------
def test_run_checks_destinations_before_simulating(tmp_path, capsys, no_simulation):
    afile = tmp_path / "afile"
    afile.write_text("keep me")
    cases = [
        (["--out", str(afile)], f"--out {str(afile)!r} exists and is not a folder"),
        (["--out", str(afile / "sub")], f"{str(afile)!r} is a file, not a folder"),
        (["--out", str(tmp_path / "o"), "--rerun", str(afile / "x.rrd")],
         f"--rerun {str(afile / 'x.rrd')!r}: {str(afile)!r} is a file, not a folder"),
        (["--out", str(tmp_path / "o"), "--rerun", str(tmp_path)], "--rerun must end in .rrd"),
        (["--out", str(tmp_path / "o"), "--video", str(afile / "x.gif")], "is a file, not a folder"),
    ]
    for extra, message in cases:
        assert main(["run", "point_mass_reach", "--trials", "2"] + extra) == 2
        assert message in one_error_line(capsys)
    assert afile.read_text() == "keep me"
    assert not (tmp_path / "o").exists()


def test_run_refuses_a_folder_with_other_files(tmp_path, capsys, no_simulation):
    out = tmp_path / "o"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    assert main(["run", "point_mass_reach", "--trials", "2", "--out", str(out)]) == 2
    line = one_error_line(capsys)
    assert "holds files that mjofc did not write there (first: notes.txt)" in line
    assert "move them away or give another folder" in line
    assert (out / "notes.txt").read_text() == "mine"


# --- whole or not at all -------------------------------------------------------------------
def test_run_failing_midway_leaves_the_earlier_folder(tmp_path, capsys, monkeypatch):
    out, rec = tmp_path / "o", tmp_path / "rec.rrd"  # the recording outside the folder
    assert main(["run", "point_mass_reach", "--trials", "2", "--out", str(out), "--rerun", str(rec)]) == 0
    before, rec_before = _snapshot(out), rec.read_bytes()
    assert set(before) == {"trials.npz", "metrics.json", "hand_paths.png", results.MANIFEST}
    capsys.readouterr()

    def full_disk(path, data):
        raise OSError(28, "No space left on device", str(path))

    monkeypatch.setattr(experiment, "write_json", full_disk)  # the last file: everything else is written
    assert main(["run", "point_mass_reach", "--trials", "2", "--seed", "7", "--out", str(out),
                 "--rerun", str(rec)]) == 3  # a runtime failure: not 1 ("a claim failed"), not 2 (bad input)
    assert "No space left on device" in one_error_line(capsys)
    assert _snapshot(out) == before and rec.read_bytes() == rec_before
    _no_leftovers(tmp_path)


def test_run_replaces_the_folder_whole(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["run", "point_mass_reach", "--trials", "2", "--out", str(out), "--rerun", str(out / "r.rrd")]) == 0
    assert (out / "r.rrd").is_file()
    assert main(["run", "point_mass_reach", "--trials", "2", "--seed", "7", "--out", str(out)]) == 0
    assert {p.name for p in out.iterdir()} == {"trials.npz", "metrics.json", "hand_paths.png",
                                               results.MANIFEST}  # no stale r.rrd
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["seed"] == 7 and metrics["files"]["trials"] == str(out / "trials.npz")
    assert json.loads(str(np.load(out / "trials.npz")["meta"]))["seed"] == 7
    assert oct(out.stat().st_mode & 0o777) == oct(0o777 & ~_umask())
    _no_leftovers(tmp_path)


def test_run_refuses_the_environment_seed_option(tmp_path, capsys, no_simulation):
    assert main(["run", "point_mass_reach", "--opt", "seed=99", "--out", str(tmp_path / "o")]) == 2
    assert "--seed" in one_error_line(capsys)


def test_run_into_a_folder_with_results_in_a_subfolder_is_accepted_again(tmp_path, capsys):
    out = tmp_path / "o"  # the recording in a subfolder of the results: its folder holds only results
    assert main(["run", "point_mass_reach", "--trials", "2", "--out", str(out), "--rerun", str(out / "rec" / "r.rrd")]) == 0
    assert main(["run", "point_mass_reach", "--trials", "2", "--out", str(out), "--rerun", str(out / "rec" / "r.rrd")]) == 0
    assert (out / "rec" / "r.rrd").is_file()
    (out / "rec" / "notes.txt").write_text("mine")  # but not a foreign file in it
    capsys.readouterr()
    assert main(["run", "point_mass_reach", "--trials", "2", "--out", str(out)]) == 2
    assert "rec/notes.txt" in one_error_line(capsys)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _fake_reproduction(monkeypatch, fail: bool):
    """Register a fast reproduction 'fake-rep' that saves a figure, then fails when ``fail``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    def fn(ctx):
        fig, ax = plt.subplots(figsize=(2, 2))
        ax.plot([0, ctx.seed])
        ctx.save_figure(fig, "line")
        if fail:
            raise ValueError("broken on purpose")
        return {"seed": ctx.seed}, [reproductions.Claim("it ran", True)]

    reproductions.names()  # load the registry first
    monkeypatch.setitem(reproductions._REGISTRY, "fake-rep", reproductions.Reproduction(
        "fake-rep", "A fake", "none", 2, fn))


def test_reproduce_failing_midway_leaves_the_earlier_folder(tmp_path, capsys, monkeypatch):
    _fake_reproduction(monkeypatch, fail=False)
    assert main(["reproduce", "fake-rep", "--out", str(tmp_path)]) == 0
    folder = tmp_path / "fake-rep"
    before = _snapshot(folder)
    assert set(before) == {"line.png", "metrics.json", results.MANIFEST}
    capsys.readouterr()

    _fake_reproduction(monkeypatch, fail=True)  # a ValueError inside a reproduction is a bug, not bad input
    assert main(["reproduce", "fake-rep", "--seed", "3", "--out", str(tmp_path)]) == 4
    line = one_error_line(capsys)
    assert "internal error, a bug of mjofc (ValueError: broken on purpose)" in line
    assert f"the traceback is in {tmp_path / 'mjofc-error.log'}" in line
    assert "Traceback" in (tmp_path / "mjofc-error.log").read_text()
    assert _snapshot(folder) == before
    _no_leftovers(tmp_path)


def test_reproduction_run_returns_the_final_figure_paths(tmp_path, monkeypatch):
    _fake_reproduction(monkeypatch, fail=False)
    res = reproductions.run("fake-rep", tmp_path / "r", seed=1)
    assert res.out == tmp_path / "r" and res.figures == [tmp_path / "r" / "line.png"]
    assert res.figures[0].is_file()
    assert json.loads((tmp_path / "r" / "metrics.json").read_text())["figures"] == ["line.png"]
    _no_leftovers(tmp_path)


def test_reproduce_refuses_a_folder_with_other_files(tmp_path, capsys, monkeypatch):
    _fake_reproduction(monkeypatch, fail=False)
    (tmp_path / "fake-rep").mkdir()
    (tmp_path / "fake-rep" / "data.csv").write_text("mine")
    assert main(["reproduce", "fake-rep", "--out", str(tmp_path)]) == 2
    assert "holds files that mjofc did not write there (first: data.csv)" in one_error_line(capsys)
    assert (tmp_path / "fake-rep" / "data.csv").read_text() == "mine"
    with pytest.raises(ValueError, match=r"out '.*fake-rep' holds files that mjofc did not write there"):
        reproductions.run("fake-rep", tmp_path / "fake-rep")


def test_staged_folder_puts_the_earlier_folder_back_when_the_swap_fails(tmp_path, monkeypatch):
    out = tmp_path / "o"
    with results.StagedFolder(out) as earlier:
        earlier.path(out / "metrics.json").write_text("old")
    stage = results.StagedFolder(out, experiment.RUN_OUTPUTS)
    (stage.path(out / "metrics.json")).write_text("new")
    real_rename = os.rename

    def rename(src, dst):
        if os.path.basename(src) == stage.folder.name:  # renaming the new folder in fails
            raise OSError(18, "Invalid cross-device link", str(src))
        real_rename(src, dst)

    monkeypatch.setattr(os, "rename", rename)
    with pytest.raises(OSError, match="cross-device"):
        with stage:
            pass
    assert (out / "metrics.json").read_text() == "old"
    _no_leftovers(tmp_path)
