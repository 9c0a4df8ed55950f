"""Fault injection: a user's files are never deleted, a signal or a kill leaves no half-written
result behind, and a failed or diverged run is never reported as a success.

The user-file cases use real files and check their content afterwards; the signal cases run
``mjofc`` in a subprocess and stop it with SIGTERM, SIGINT or SIGKILL while it writes. Every run
is small (a fake reproduction, or a few trials of a short point-mass reach): the file runs in
well under a minute.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from mjofc.scripts.cli import main
from mjofc.tasks import reproductions
from mjofc.tasks.outputs import results
from mjofc.tasks.runs import task_run

from cli_helpers import one_error_line

RUN = ["run", "point_mass_reach", "--trials", "2", "--opt", "duration=0.2"]


@pytest.fixture
def no_simulation(monkeypatch):
    """Fail the test if the closed loop runs (a refused destination must be refused before it)."""
    def refuse(*args, **kwargs):
        raise AssertionError("simulated although a destination was refused")
    monkeypatch.setattr(task_run, "run_closed_loop", refuse)


def _earlier_results(out: Path, text: str = "earlier") -> Path:
    """A result folder written by mjofc (with its manifest) holding metrics.json = ``text``."""
    with results.StagedFolder(out) as stage:
        stage.path(out / "metrics.json").write_text(text)
    return out


def _hidden(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith(".") and p.name != results.MANIFEST)


def _fake(monkeypatch, trials: int = 2, fn=None):
    """Register a fast reproduction 'fake-rep' (writes one file and one claim)."""
    def write(ctx):
        (ctx.out / "part.txt").write_text("new")
        return {"trials": ctx.trials}, [reproductions.Claim("it ran", True)]

    reproductions.names()
    monkeypatch.setitem(reproductions._REGISTRY, "fake-rep", reproductions.Reproduction(
        "fake-rep", "A fake", "none", trials, fn or write))


# --- a user's files are never deleted ----------------------------------------------------
@pytest.mark.parametrize("files", [
    {"holiday_photo.png": b"\x89PNG my holiday", "metrics.json": b'{"mine": 1}'},  # names like results
    {"sub/wedding.png": b"\x89PNG wedding"},                                       # in a subfolder
])
def test_run_never_replaces_a_folder_with_the_users_files(tmp_path, capsys, no_simulation, files):
    out = tmp_path / "out"
    for name, data in files.items():
        (out / name).parent.mkdir(parents=True, exist_ok=True)
        (out / name).write_bytes(data)
    assert main(RUN + ["--out", str(out)]) == 2
    first = sorted(files)[0]
    assert f"holds files that mjofc did not write there (first: {first}" in one_error_line(capsys)
    for name, data in files.items():
        assert (out / name).read_bytes() == data


def test_two_earlier_result_folders_are_not_one_result_folder(tmp_path, capsys, no_simulation):
    nest = tmp_path / "nest" / "out"
    _earlier_results(nest / "a", "run a")
    _earlier_results(nest / "b", "run b")
    assert main(RUN + ["--out", str(nest)]) == 2
    assert "(first: a/.mjofc-manifest.json, and 3 more)" in one_error_line(capsys)
    assert (nest / "a" / "metrics.json").read_text() == "run a" and (nest / "b" / "metrics.json").read_text() == "run b"


def test_a_large_foreign_folder_is_refused_without_walking_all_of_it(tmp_path):
    out = tmp_path / "photos"
    out.mkdir()
    for i in range(1500):
        (out / f"IMG_{i:04d}.jpg").write_bytes(b"x")
    with pytest.raises(ValueError, match=r"\(first: IMG_0000.jpg, and 999\+ more\)"):
        results.check_output_folder(out)
    assert len(list(out.iterdir())) == 1500


def test_a_result_file_changed_since_is_the_users(tmp_path, capsys, no_simulation):
    out = _earlier_results(tmp_path / "out")
    (out / "metrics.json").write_text("earlier, with my notes")
    assert main(RUN + ["--out", str(out)]) == 2
    assert "metrics.json (changed since mjofc wrote it)" in one_error_line(capsys)
    assert (out / "metrics.json").read_text() == "earlier, with my notes"


def test_reproduce_keeps_the_users_pictures_and_report(tmp_path, capsys, monkeypatch):
    _fake(monkeypatch)
    photos = tmp_path / "photos"
    (photos / "fake-rep").mkdir(parents=True)
    (photos / "fake-rep" / "IMG_0001.png").write_bytes(b"\x89PNG beach")
    assert main(["reproduce", "fake-rep", "--out", str(photos)]) == 2
    assert "fake-rep' holds files that mjofc did not write there (first: IMG_0001.png)" in one_error_line(capsys)
    assert (photos / "fake-rep" / "IMG_0001.png").read_bytes() == b"\x89PNG beach"

    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "report.md").write_text("my own report")
    assert main(["reproduce", "fake-rep", "--out", str(mine)]) == 2
    assert "holds files that mjofc did not write there (first: report.md)" in one_error_line(capsys)
    assert (mine / "report.md").read_text() == "my own report" and not (mine / "fake-rep").exists()


def test_reproduce_rewrites_its_own_report_but_not_an_edited_one(tmp_path, capsys, monkeypatch):
    _fake(monkeypatch)
    out = tmp_path / "out"
    assert main(["reproduce", "fake-rep", "--out", str(out)]) == 0
    assert main(["reproduce", "fake-rep", "--out", str(out)]) == 0  # its own report: rewritten
    assert "fake-rep" in (out / "report.md").read_text()
    capsys.readouterr()
    (out / "report.html").write_text("<p>edited by hand</p>")
    assert main(["reproduce", "fake-rep", "--out", str(out)]) == 2
    assert "report.html" in one_error_line(capsys)
    assert (out / "report.html").read_text() == "<p>edited by hand</p>"


@pytest.mark.parametrize("command", ["run", "reproduce"])
def test_protected_folders_are_refused(tmp_path, capsys, monkeypatch, no_simulation, command):
    _fake(monkeypatch)
    home, work = tmp_path / "home", tmp_path / "home" / "projects" / "work"
    work.mkdir(parents=True)
    monkeypatch.setenv("HOME", str(home))
    monkeypatch.chdir(work)
    argv = RUN if command == "run" else ["reproduce", "fake-rep"]
    for out, message in [("/", "is the filesystem root"), (str(home), "is the home folder"),
                         (".", "is the current folder or one above it"),
                         ("..", "is the current folder or one above it")]:
        assert main(argv + ["--out", out]) == 2, out
        assert message in one_error_line(capsys)
    assert sorted(p.name for p in home.iterdir()) == ["projects"] and not any(work.iterdir())


def test_a_mount_point_is_refused_before_anything_runs(tmp_path, capsys, monkeypatch, no_simulation):
    out = tmp_path / "mnt"
    out.mkdir()
    real_ismount = os.path.ismount
    monkeypatch.setattr(os.path, "ismount", lambda p: os.path.realpath(p) == str(out) or real_ismount(p))
    assert main(RUN + ["--out", str(out)]) == 2
    assert "is a mount point, which cannot be replaced as a whole" in one_error_line(capsys)


def test_overlapping_destinations_are_refused_up_front(tmp_path, capsys, monkeypatch, no_simulation):
    monkeypatch.chdir(tmp_path)
    for video, out in [("same.mp4", "same.mp4"), ("v.mp4", "v.mp4/sub")]:  # the folder would replace the video
        assert main(RUN + ["--out", out, "--video", video]) == 2
        assert f"--video {video!r} and --out {out!r} overlap" in one_error_line(capsys)
    assert not any(tmp_path.iterdir())


def test_a_video_named_through_a_link_to_the_folder_is_staged_inside(tmp_path):
    real, link = tmp_path / "real", tmp_path / "link"
    _earlier_results(real)
    link.symlink_to(real, target_is_directory=True)
    with results.StagedFolder(link) as stage:
        staged = stage.path(real / "v.gif")  # the folder replaced is real/: the video goes with it
        assert stage.folder in staged.parents
        staged.write_bytes(b"GIF89a")
    assert (real / "v.gif").read_bytes() == b"GIF89a" and (real / "metrics.json").exists() is False


# --- half-written results: signals and kills ------------------------------------------------
_SLOW_REPRODUCE = """
import signal, sys, time
signal.signal(signal.SIGINT, signal.default_int_handler)  # also where the test runner ignores SIGINT
from mjofc.scripts.cli import main
from mjofc.tasks import reproductions

def slow(ctx):
    (ctx.out / "part.txt").write_text("half")
    print("READY", flush=True)
    time.sleep(60)
    return {}, []

reproductions._load_all = lambda: None
reproductions._REGISTRY.clear()
reproductions._REGISTRY["slow"] = reproductions.Reproduction("slow", "slow", "none", 2, slow)
sys.exit(main(["reproduce", "slow", "--out", sys.argv[1]]))
"""


def _start(code: str, *args) -> subprocess.Popen:
    env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    proc = subprocess.Popen([sys.executable, "-c", textwrap.dedent(code), *map(str, args)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env, cwd=str(Path(args[0]).parent))
    line = proc.stdout.readline()
    if "READY" not in line:
        proc.kill()
        raise AssertionError(f"the subprocess did not start: {line!r} {proc.stderr.read()}")
    return proc


@pytest.mark.parametrize("signum, status", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_removes_the_staging_folder_and_keeps_earlier_results(tmp_path, signum, status):
    out = tmp_path / "out"
    _earlier_results(out / "slow")
    proc = _start(_SLOW_REPRODUCE, out)
    assert any(p.name.endswith(".new") for p in out.iterdir())  # being written
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == status, err
    assert err.strip() == "mjofc: stopped; earlier results kept"
    assert _hidden(out) == []
    assert (out / "slow" / "metrics.json").read_text() == "earlier" and not (out / "slow" / "part.txt").exists()


_SLOW_RUN = """
import signal, sys, time
signal.signal(signal.SIGINT, signal.default_int_handler)  # also where the test runner ignores SIGINT
from mjofc.scripts.cli import main
from mjofc.tasks.runs import task_run

def slow(*args, **kwargs):
    print("READY", flush=True)
    time.sleep(60)

task_run.run_closed_loop = slow
sys.exit(main(["run", "point_mass_reach", "--trials", "2", "--opt", "duration=0.2", "--out", sys.argv[1]]))
"""


def test_ctrl_c_during_a_run_is_one_line_and_status_130(tmp_path):
    out = _earlier_results(tmp_path / "out")
    proc = _start(_SLOW_RUN, out)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130 and err.strip() == "mjofc: stopped; earlier results kept", err
    assert (out / "metrics.json").read_text() == "earlier" and _hidden(tmp_path) == []


_KILLED_WHILE_STAGING = """
import sys, time
from pathlib import Path
from mjofc.tasks.outputs.results import StagedFolder

out = Path(sys.argv[1])
stage = StagedFolder(out)
stage.path(out / "metrics.json").write_text("half")
print("READY", flush=True)
time.sleep(60)
"""


def test_a_staging_folder_left_by_kill_9_is_removed_by_the_next_run(tmp_path):
    out = _earlier_results(tmp_path / "out")
    proc = _start(_KILLED_WHILE_STAGING, out)
    proc.kill()  # SIGKILL: nothing can clean up
    proc.communicate(timeout=30)
    left = _hidden(tmp_path)
    assert len(left) == 1 and left[0].startswith(".out.") and left[0].endswith(".new")
    live = tmp_path / ".out.live.new"  # a staging folder of a process that still runs: kept
    live.mkdir()
    results._mark(live, results._real(out))
    json_mark = json.loads((live / results.MANIFEST).read_text())
    json_mark["staging"]["pid"] = os.getppid()
    (live / results.MANIFEST).write_text(json.dumps(json_mark))
    foreign = tmp_path / ".out.user.new"  # not marked as ours: kept
    foreign.mkdir()
    (foreign / "keep.txt").write_text("mine")
    with results.StagedFolder(out) as stage:
        stage.path(out / "metrics.json").write_text("new")
    assert _hidden(tmp_path) == [".out.live.new", ".out.user.new"]
    assert (out / "metrics.json").read_text() == "new" and (foreign / "keep.txt").read_text() == "mine"


def test_results_of_a_commit_killed_between_its_renames_are_put_back(tmp_path):
    out = _earlier_results(tmp_path / "out")
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    trash = tmp_path / ".out.killed.old"
    trash.mkdir()
    os.rename(out, trash / "out")  # the earlier folder moved aside, the new one not yet in place
    results._mark(trash, results._real(out))
    mark = json.loads((trash / results.MANIFEST).read_text())
    mark["staging"]["pid"] = int(dead.stdout)
    (trash / results.MANIFEST).write_text(json.dumps(mark))
    stage = results.StagedFolder(out)
    assert (out / "metrics.json").read_text() == "earlier"
    stage.discard()
    assert _hidden(tmp_path) == []


def test_atomic_write_flushes_the_file_before_and_the_folder_after_the_rename(tmp_path, monkeypatch):
    events = []
    real_fsync, real_replace = os.fsync, os.replace
    monkeypatch.setattr(os, "fsync", lambda fd: (events.append(("fsync", os.path.isdir(f"/proc/self/fd/{fd}"))),
                                                 real_fsync(fd)))
    monkeypatch.setattr(os, "replace", lambda a, b: (events.append(("replace", None)), real_replace(a, b)))
    results.write_text(tmp_path / "a.txt", "x")
    assert events == [("fsync", False), ("replace", None), ("fsync", True)]


# --- a failed or diverged run is never a success -----------------------------------------
def test_a_diverging_run_is_written_as_not_valid_with_status_3(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(RUN[:2] + ["--trials", "2", "--opt", "field_gain=100", "--out", str(out)]) == 3
    err = capsys.readouterr().err
    line = [ln for ln in err.splitlines() if ln.startswith("mjofc:")]
    assert len(line) == 1 and "the run is not valid" in line[0] and "Traceback" not in err
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["valid"] is False and "times the linear model's expected cost" in metrics["invalid_reason"]


def test_a_run_in_a_moderate_field_stays_valid(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(RUN[:2] + ["--trials", "2", "--opt", "field_gain=13", "--out", str(out)]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["valid"] is True and metrics["invalid_reason"] is None


def test_simulation_diverged_is_one_line_naming_trial_and_step(tmp_path, capsys):
    assert main(RUN + ["--opt", "field_gain=1e6", "--out", str(tmp_path / "o")]) == 3
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.startswith("mjofc:")]
    assert len(lines) == 1 and "Traceback" not in err
    assert "diverged" in lines[0] and "in trial 0 at step" in lines[0]
    assert not (tmp_path / "o").exists()


def test_a_video_that_cannot_be_rendered_keeps_the_results(tmp_path, capsys, monkeypatch):
    from mjofc.tasks.outputs import render

    def broken(*args, **kwargs):
        raise RuntimeError("GLFW: no display\nat all")

    monkeypatch.setattr(render, "render_trials", broken)
    monkeypatch.setattr(render, "check_rendering", lambda *a, **k: None, raising=False)
    out = tmp_path / "o"
    assert main(RUN + ["--out", str(out), "--video", str(tmp_path / "v.mp4")]) == 3
    line = one_error_line(capsys)
    assert "could not be rendered (RuntimeError: GLFW: no display at all); the other results are written" in line
    metrics = json.loads((out / "metrics.json").read_text())
    assert "video" not in metrics["files"] and metrics["video_error"].startswith("RuntimeError")
    assert not (tmp_path / "v.mp4").exists() and _hidden(tmp_path) == []


def test_a_slowdown_no_video_can_show_is_refused_before_simulating(tmp_path, capsys, monkeypatch, no_simulation):
    from mjofc.tasks.outputs import render

    monkeypatch.setattr(render, "check_rendering", lambda *a, **k: None, raising=False)
    assert main(RUN + ["--out", str(tmp_path / "o"), "--video", str(tmp_path / "v.gif"), "--slowdown", "1e9"]) == 2
    assert "slowdown 1e+09 would show each 0.01-s simulation step for 1e+07 s of video" in one_error_line(capsys)


def test_too_many_trials_are_refused_within_seconds_saying_how_much_memory(tmp_path, capsys, monkeypatch):
    from mjofc.controllers import errors

    monkeypatch.setattr(errors, "available_memory", lambda: 2 * 10**9)
    assert main(RUN + ["--trials", "100000", "--out", str(tmp_path / "o")]) == 2
    line = one_error_line(capsys)
    assert "100000 trials of 21 steps would need about" in line and "2 GB are available" in line


def test_one_trial_has_no_standard_error(tmp_path, capsys):
    assert main(RUN[:2] + ["--trials", "1", "--opt", "duration=0.2", "--out", str(tmp_path / "o")]) == 0
    metrics = json.loads((tmp_path / "o" / "metrics.json").read_text())
    assert metrics["mean_cost_se"] is None


def test_a_reproduction_at_too_few_trials_is_not_judged(tmp_path, capsys, monkeypatch):
    _fake(monkeypatch, trials=1000)  # minimum 100 trials
    assert main(["reproduce", "fake-rep", "--trials", "2", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "[not judged] paper: it ran" in out and "claims not judged (fewer trials than its minimum of 100)" in out
    assert "in 0 reproduction(s)" in out and "not judged (fewer trials than their minimum): fake-rep" in out
    saved = json.loads((tmp_path / "fake-rep" / "metrics.json").read_text())
    assert saved["judged"] is False and saved["min_trials"] == 100
    assert "not judged" in (tmp_path / "report.md").read_text()
    assert main(["reproduce", "fake-rep", "--trials", "100", "--out", str(tmp_path)]) == 0
    assert "[held]" in capsys.readouterr().out


def test_a_bad_mjofc_processes_is_named(tmp_path, capsys, monkeypatch):
    _fake(monkeypatch)
    monkeypatch.setenv("MJOFC_PROCESSES", "abc")
    assert main(["reproduce", "fake-rep", "--out", str(tmp_path)]) == 2
    assert "MJOFC_PROCESSES must be a positive integer" in one_error_line(capsys)


def test_a_bogus_mujoco_gl_breaks_neither_help_nor_a_run(tmp_path):
    code = f"""
    import sys
    from mjofc.scripts.cli import main
    codes = [main(["--help"]),
             main({RUN!r} + ["--out", {str(tmp_path / "o")!r}]),
             main({RUN!r} + ["--out", {str(tmp_path / "v")!r}, "--video", {str(tmp_path / "v.gif")!r}])]
    print("CODES", codes)
    """
    env = dict(os.environ, MUJOCO_GL="bogus")
    done = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, env=env,
                          timeout=120, cwd=str(tmp_path))
    assert "CODES [0, 0, 2]" in done.stdout, done.stderr
    assert "MUJOCO_GL='bogus' is not an OpenGL backend" in done.stderr and "Traceback" not in done.stderr
    assert (tmp_path / "o" / "metrics.json").is_file() and not (tmp_path / "v").exists()


def test_run_map_names_a_bad_mjofc_processes(monkeypatch):
    """A bad MJOFC_PROCESSES reaching the Python API (not only the CLI) names the variable."""
    import pytest

    from mjofc.controllers.errors import BadInput
    from mjofc.tasks.outputs.executor import run_map

    monkeypatch.setenv("MJOFC_PROCESSES", "abc")
    with pytest.raises(BadInput, match="MJOFC_PROCESSES"):
        run_map(abs, [1, -2])
