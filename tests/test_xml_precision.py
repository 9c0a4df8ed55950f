"""MJCF text is written with exact numbers (MuJoCo's private XML-precision setting), and a MuJoCo
without that setting is a clear error instead of a silently rounded model."""

import re
from types import SimpleNamespace

import pytest

from mjofc import models


def test_xml_round_trips_exactly():
    text = models.xml("bimanual_pair")
    assert not re.search(r"0\.(785398|107071)(?!\d)", text)  # pi/4, a shoulder position: not rounded
    a, b = models.load("bimanual_pair"), models.load_xml(text)
    assert (a.body_pos == b.body_pos).all() and (a.key_qpos == b.key_qpos).all()


@pytest.mark.parametrize("library, named", [
    (None, "libmujoco could not be loaded"),
    (SimpleNamespace(_mjPRIVATE__get_xml_precision=lambda: 6), "libmujoco has no _mjPRIVATE__set_xml_precision"),
])
def test_missing_precision_symbol_is_a_clear_error(monkeypatch, library, named):
    monkeypatch.setattr(models, "_mujoco_library", lambda: library)
    with pytest.raises(RuntimeError, match=f"cannot write MJCF numbers exactly .*{named}.*6 significant digits"):
        models.xml("two_link_arm")
