"""Test session set-up: importing mjofc first sets ``MUJOCO_GL`` (headless EGL unless the user
chose a backend) before any test module imports mujoco or dm_control."""

import mjofc  # noqa: F401
