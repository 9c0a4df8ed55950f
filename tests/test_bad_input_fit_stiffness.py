"""Bad input to ``mjofc fit-stiffness``: data files that a CSV reader chokes on are named in one
line, and the result folder (fit.png with fit.json) is written whole or not at all."""

from __future__ import annotations

import numpy as np
import pytest

from mjofc.scripts import fit_stiffness
from mjofc.scripts.cli import main
from mjofc.tasks.outputs import results

from cli_helpers import one_error_line

HEADER = "time_s,lateral_velocity_m_s"


def _rows(n: int = 20) -> str:
    return "".join(f"{0.01 * i:.2f},{0.001 * i:.4f}\n" for i in range(n))


@pytest.mark.parametrize("text, message", [
    (HEADER + "\n0.0," + "9" * 200_000 + "\n" + _rows(),
     "data.csv: not a readable CSV file (field larger than field limit (131072))"),
    (HEADER + "\n" + HEADER + "\n" + _rows(), "data.csv, line 2: the header row again (files joined?); remove it"),
    (HEADER + "\n" + _rows(10) + HEADER + "\n" + _rows(10), "data.csv, line 12: the header row again"),
    (HEADER + "," + HEADER + "\n" + _rows(),
     "data.csv: column time_s appears 2 times in the header (columns 1, 3); keep one"),
    (HEADER + "\n0.0,0." + "1" * 100 + "x\n", "data.csv, line 2, column lateral_velocity_m_s: '0." + "1" * 38
     + "... (103 characters)' is not a number"),
])
def test_bad_csv_files_are_one_line_naming_the_file(tmp_path, capsys, text, message):
    data = tmp_path / "data.csv"
    data.write_text(text)
    assert main(["fit-stiffness", str(data)]) == 2
    assert message in one_error_line(capsys)


def test_a_file_that_is_not_utf8_is_named(tmp_path, capsys):
    data = tmp_path / "latin1.csv"
    data.write_bytes((HEADER + "\n" + _rows() + "# température\n").encode("latin-1"))
    assert main(["fit-stiffness", str(data)]) == 2
    assert "latin1.csv: not UTF-8 text (byte " in one_error_line(capsys)


def test_an_unreadable_file_is_named(tmp_path, capsys):
    import os

    data = tmp_path / "locked.csv"
    data.write_text(HEADER + "\n" + _rows())
    data.chmod(0)
    if os.access(data, os.R_OK):
        pytest.skip("running as a user who may read any file")
    assert main(["fit-stiffness", str(data)]) == 2
    assert "locked.csv: cannot be read (Permission denied)" in one_error_line(capsys)


def _trace(path):
    from mjofc.tasks.reproductions.diedrichsen2007.fit import synthetic_observation

    t, v = synthetic_observation(20, np.random.default_rng(0), stiffness=129.9)
    path.write_text(HEADER + "\n" + "".join(f"{a},{b}\n" for a, b in zip(t, v)))
    return path


def test_a_folder_with_the_users_files_is_refused_before_the_fit(tmp_path, capsys, monkeypatch):
    out = tmp_path / "fit"
    out.mkdir()
    (out / "fit.png").write_bytes(b"\x89PNG my own figure")

    def refuse(*args, **kwargs):
        raise AssertionError("fitted although the destination was refused")

    monkeypatch.setattr(fit_stiffness, "load_velocity_csv", refuse)
    assert main(["fit-stiffness", str(tmp_path / "none.csv"), "--out", str(out)]) == 2
    assert "holds files that mjofc did not write there (first: fit.png)" in one_error_line(capsys)
    assert (out / "fit.png").read_bytes() == b"\x89PNG my own figure"


def test_the_figure_and_the_fit_are_written_together_or_not_at_all(tmp_path, capsys, monkeypatch):
    """fit.json that cannot be written: the earlier fit.png stays (both are staged together)."""
    out = tmp_path / "fit"
    with results.StagedFolder(out) as stage:
        stage.path(out / "fit.png").write_bytes(b"earlier figure")
        stage.path(out / "fit.json").write_text("{}")
    real = results.write_json

    def full_disk(path, data):
        if str(path).endswith("fit.json"):
            raise OSError(28, "No space left on device", str(path))
        return real(path, data)

    monkeypatch.setattr(results, "write_json", full_disk)
    assert main(["fit-stiffness", str(_trace(tmp_path / "data.csv")), "--out", str(out)]) == 3
    assert "No space left on device" in capsys.readouterr().err
    assert (out / "fit.png").read_bytes() == b"earlier figure" and (out / "fit.json").read_text() == "{}"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]
