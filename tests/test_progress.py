"""Progress on a terminal (mjofc.tasks.outputs.progress and the executor's bars): shown only on a
terminal, silenced by --quiet, and the stage named."""

import io
import time

import pytest

from mjofc.tasks.outputs import progress
from mjofc.tasks.outputs.executor import progress as bar


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


@pytest.fixture(autouse=True)
def _not_quiet():
    progress.set_quiet(False)
    yield
    progress.set_quiet(False)


def test_a_stage_names_itself_and_its_elapsed_time_on_a_terminal(monkeypatch):
    monkeypatch.setattr(progress, "REFRESH_S", 0.05)
    stream = _Terminal()
    with progress.stage("simulating 200 trials", stream=stream):
        time.sleep(0.2)
    text = stream.getvalue()
    assert "simulating 200 trials ... 00:00" in text
    assert text.count("simulating 200 trials") >= 2  # refreshed while the block ran


def test_nothing_off_a_terminal_or_when_quiet():
    off = io.StringIO()
    with progress.stage("solving", stream=off):
        pass
    assert list(bar(iter(range(3)), 3, "x", stream=off)) == [0, 1, 2] and off.getvalue() == ""
    progress.set_quiet(True)
    tty = _Terminal()
    with progress.stage("solving", stream=tty):
        pass
    assert list(bar(iter(range(3)), 3, "x", stream=tty)) == [0, 1, 2] and tty.getvalue() == ""
    progress.set_quiet(False)
    assert list(bar(iter(range(3)), 3, "frames", stream=tty)) == [0, 1, 2] and "frames" in tty.getvalue()


def test_a_failing_stage_stops_its_timer():
    stream = _Terminal()
    with pytest.raises(RuntimeError):
        with progress.stage("writing", stream=stream):
            raise RuntimeError("disk full")
    assert not any(t.name == "mjofc-progress" for t in __import__("threading").enumerate())
