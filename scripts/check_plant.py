"""``mjofc check-plant FILE [--site NAME]``: the conventions an MJCF plant breaks
(:func:`mjofc.models.check`), and what :func:`mjofc.models.load` would change in it or why it
would refuse it (:mod:`mjofc.models.adapt`).

Exit status: 0 when the file follows every convention, 1 when it has problems (printed, one
per line), 2 for a file that cannot be read or parsed.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["add_parser", "run"]


def add_parser(sub):
    p = sub.add_parser("check-plant", help="list the conventions an MJCF plant breaks, and what loading it changes",
                       description="Check an MJCF file against mjofc's plant conventions (integrator, joints, "
                       "actuator dynamics, contacts, keyframe 'start', the hand site, sensors) and say what "
                       "mjofc.models.load would add or change, or why it would refuse the plant.",
                       epilog="Exit status: 0 no problems, 1 problems (listed), 2 a file that cannot be read.")
    p.add_argument("file", metavar="FILE", type=Path, help="an MJCF (.xml) file")
    p.add_argument("--site", metavar="NAME", default="hand", help="the hand site (default: hand)")
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    os.environ.setdefault("MUJOCO_GL", "egl")
    from mjofc import models

    path = args.file
    if not path.is_file():
        raise FileNotFoundError(f"MJCF file {str(path)!r} not found" + (" (it is a folder)" if path.is_dir() else ""))
    problems = models.check(path, args.site)  # a malformed file: ValueError, exit status 2
    if not problems:
        print(f"{path}: follows mjofc's plant conventions (hand site {args.site!r})")
        return 0
    print(f"{path}: {len(problems)} convention problem(s):")
    for line in problems:
        print(f"  - {line}")
    try:
        changes = models.adaptations(path, site=args.site)
    except ValueError as exc:
        print(f"mjofc.models.load refuses it: {' '.join(str(exc).split())}")
    else:
        print("mjofc.models.load would adapt it:" if changes else "mjofc.models.load changes nothing:")
        for line in changes:
            print(f"  - {line}")
    return 1
