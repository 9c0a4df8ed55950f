"""Compare the numbers of two result trees (``metrics.json`` files found under each): every
number must be identical (or within ``--rtol``). Used to check that a refactoring leaves the
reproductions' metrics unchanged::

    python -m mjofc.scripts.compare_metrics BEFORE_DIR AFTER_DIR [--rtol 0]

Prints one line per difference and exits 1 when any is found (a metric missing on one side
counts as a difference; the claims' texts and run times are not compared).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

SKIP = {"seconds", "elapsed_s", "created", "written_at", "time_s_wall"}


def _walk(a, b, where: str, rtol: float, out: list[str]) -> None:
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b), key=str):
            if k in SKIP:
                continue
            if k not in a or k not in b:
                out.append(f"{where}/{k}: only in {'after' if k in b else 'before'}")
            else:
                _walk(a[k], b[k], f"{where}/{k}", rtol, out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{where}: length {len(a)} -> {len(b)}")
        for i, (x, y) in enumerate(zip(a, b)):
            _walk(x, y, f"{where}[{i}]", rtol, out)
    elif isinstance(a, bool) or isinstance(b, bool) or isinstance(a, str) or isinstance(b, str) or a is None or b is None:
        if a != b and not (isinstance(a, str) and isinstance(b, str)):
            out.append(f"{where}: {a!r} -> {b!r}")
    elif isinstance(a, (int, float)) and isinstance(b, (int, float)):
        same = (a == b) or (math.isnan(a) and math.isnan(b)) or (rtol > 0 and math.isclose(a, b, rel_tol=rtol))
        if not same:
            out.append(f"{where}: {a!r} -> {b!r}")
    elif type(a) is not type(b):
        out.append(f"{where}: {type(a).__name__} -> {type(b).__name__}")


def compare(before: Path, after: Path, rtol: float = 0.0) -> list[str]:
    """The differences between the ``metrics.json`` numbers of two result trees."""
    diffs: list[str] = []
    files_a = {p.relative_to(before) for p in before.rglob("metrics.json")}
    files_b = {p.relative_to(after) for p in after.rglob("metrics.json")}
    for rel in sorted(files_a ^ files_b):
        diffs.append(f"{rel}: only in {'after' if rel in files_b else 'before'}")
    for rel in sorted(files_a & files_b):
        a = json.loads((before / rel).read_text())
        b = json.loads((after / rel).read_text())
        _walk(a.get("metrics", a), b.get("metrics", b), str(rel.parent), rtol, diffs)
    return diffs


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("before", type=Path)
    p.add_argument("after", type=Path)
    p.add_argument("--rtol", type=float, default=0.0)
    args = p.parse_args(argv)
    diffs = compare(args.before, args.after, args.rtol)
    for d in diffs:
        print(d)
    n = len(list(args.before.rglob("metrics.json")))
    print(f"{len(diffs)} difference(s) in {n} metrics file(s)")
    return 1 if diffs else 0


if __name__ == "__main__":
    sys.exit(main())
