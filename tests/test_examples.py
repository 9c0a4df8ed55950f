"""The example scripts of scripts/examples/, run as a new user runs them (a subprocess), at small
trial counts, with the numbers they are there to show."""

import os
import subprocess
import sys
from pathlib import Path

import pandas as pd

EXAMPLES = Path(__file__).resolve().parent.parent / "scripts" / "examples"


def _run(script: str, *args: str, cwd) -> str:
    env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    out = subprocess.run([sys.executable, str(EXAMPLES / script), *args], capture_output=True, text=True,
                         timeout=600, cwd=cwd, env=env)
    assert out.returncode == 0, out.stdout + out.stderr
    return out.stdout


def test_curl_field_sweep_peak_lateral_deviation_rises_with_the_gain(tmp_path):
    text = _run("curl_field_sweep.py", "--trials", "4", "--csv", "sweep.csv", cwd=tmp_path)
    table = pd.read_csv(tmp_path / "sweep.csv")
    assert table["field_gain"].tolist() == [0.0, 5.0, 10.0, 15.0]
    peak = table["hand_lateral_peak_m"]
    assert (peak.diff().dropna() > 0).all() and peak.iloc[-1] > 0.01, peak.tolist()  # to the right, rising
    assert "rises with the gain: True" in text


def _numbers(line: str) -> list[float]:
    import re

    return [float(v) for v in re.findall(r"-?\d+\.\d+", line)]


def test_three_link_reach_ends_on_the_target_and_the_driver_converges(tmp_path):
    """The user's own MJCF arm (plain motors, no sensors): told what was added, the driver
    converges, the mean hand end point on MuJoCo is within a few mm of the target."""
    text = _run("three_link_reach.py", "--trials", "20", cwd=tmp_path)
    assert text.splitlines()[-2].startswith("converged: a full step changed the path")
    last = text.splitlines()[-1]
    assert "iterative LQG converged: True" in last
    assert _numbers(last)[0] < 3.0, last  # mm


def test_narrow_vs_wide_the_wide_target_leaves_the_hand_off_the_line(tmp_path):
    """After the same push to the right the wide bar's lateral end deviation is clearly larger
    than the narrow target's (minimum intervention), both with their standard errors."""
    lines = [ln for ln in _run("narrow_vs_wide.py", "--trials", "20", cwd=tmp_path).splitlines()
             if "lateral end deviation" in ln]
    assert [ln.split()[0] for ln in lines] == ["narrow", "wide"]
    (narrow, narrow_se), (wide, wide_se) = (_numbers(ln.split("deviation")[1])[:2] for ln in lines)  # mm
    assert wide - narrow > 5 * (narrow_se ** 2 + wide_se ** 2) ** 0.5, lines
    assert wide > 10 and abs(narrow) < 5, lines
