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
