"""mjofc: a MuJoCo testbed for optimal feedback control models of human movement.

The repository's top-level folders are this package's subpackages:

- :mod:`mjofc.models`      MJCF plants, linearization (``mjd_transitionFD``) and the LQG model
- :mod:`mjofc.controllers` solvers (finite-horizon generalized LQG, infinite horizon, tracking,
                           open loop) and the linear Monte Carlo
- :mod:`mjofc.tasks`       closed loop on the MuJoCo plant, dm-control environments and the
                           papers' reproductions
- :mod:`mjofc.scripts`     the ``mjofc`` command line and benchmarks

Batched arrays use one axis order everywhere: (trials, time, ...).

Rendering is headless: on Linux, importing this package sets ``MUJOCO_GL=egl`` unless the
variable already names a backend (``MUJOCO_GL=osmesa`` etc. are honoured). MuJoCo reads the
variable once, when it is first imported, and every submodule imports MuJoCo after this
package's ``__init__`` has run; a program that imports ``mujoco`` or ``dm_control`` itself
before ``mjofc`` must set ``MUJOCO_GL`` first.
"""

import os as _os
import sys as _sys

if _sys.platform.startswith("linux") and not _os.environ.get("MUJOCO_GL"):  # elsewhere MuJoCo refuses egl
    _os.environ["MUJOCO_GL"] = "egl"

__version__ = "0.1.0"
