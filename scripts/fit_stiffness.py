"""``mjofc fit-stiffness DATA.csv [--out DIR]``: fit the perturbed arm's stiffness to data.

The least-squares fit of Diedrichsen 2007 (Suppl., "Sensitivity Analysis of Arm Stiffness"):
the observed lateral velocity of the perturbed (left) hand in a lateral force field against the
model's (two-cursor task by default), over the arm's stiffness. The fit itself is
:func:`mjofc.tasks.experiments.stiffness_fit.fit_stiffness`; this module reads the data file,
runs it, prints the result and (with ``--out``) writes ``DIR/fit.json`` and ``DIR/fit.png``.

Data file: CSV with a header row and (at least) the columns

    time_s                  time from movement start (s), strictly increasing, within 0..0.9 s
    lateral_velocity_m_s    lateral (x) velocity of the perturbed hand (m/s), positive rightward

one row per sample, at least 10 rows; other columns are ignored. Missing columns, empty or
non-numeric cells, NaN, non-monotonic time and too few samples are refused with a
``ValueError`` naming the problem, before anything is written.

Wiring (scripts/cli.py): ``fit_stiffness.add_parser(sub)`` adds the subcommand; it sets
``func=run``, which returns the exit status (0) and raises ``ValueError`` /
``FileNotFoundError`` for bad input (the CLI prints those as one ``mjofc: error:`` line).
"""

from __future__ import annotations

import argparse
import csv
import os
import sys
from pathlib import Path

import numpy as np

from ..controllers.errors import BadInput, run_phase

__all__ = ["COLUMNS", "add_parser", "load_velocity_csv", "run"]

COLUMNS = ("time_s", "lateral_velocity_m_s")
POOR_FIT_R2 = 0.5  # below this the fit is reported as poor (a warning; the result is still written)


def positive_number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a positive number; got {text!r}") from None
    if not (np.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be a positive number; got {text!r}")
    return value


def _non_negative_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number >= 0; got {text!r}") from None
    if not (np.isfinite(value) and value >= 0):
        raise argparse.ArgumentTypeError(f"must be a number >= 0; got {text!r}")
    return value


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Add ``fit-stiffness`` to an argparse ``subparsers`` object; return its parser."""
    from ..models import diedrichsen as dm
    from ..tasks.experiments import diedrichsen as de
    from ..tasks.experiments import stiffness_fit as sf

    p = subparsers.add_parser(
        "fit-stiffness", help="fit the perturbed arm's stiffness to a lateral-velocity trace "
        "(Diedrichsen 2007)",
        description="Least-squares fit of the stiffness of the perturbed (left) arm: the "
        "observed lateral velocity of the perturbed hand in a lateral force field against the "
        "model of Diedrichsen 2007 (Suppl. eqs S1-S10). DATA.csv needs a header with the columns "
        f"{COLUMNS[0]} (s from movement start, strictly increasing, within 0-{de.MT:g} s) and "
        f"{COLUMNS[1]} (m/s, positive rightward), at least {sf.MIN_FIT_SAMPLES} rows.",
        epilog="Writes DIR/fit.json and DIR/fit.png with --out; prints the fitted stiffness.")
    p.add_argument("data", metavar="DATA.csv",
                   help=f"CSV file with the columns {COLUMNS[0]},{COLUMNS[1]} (header row required)")
    p.add_argument("--out", metavar="DIR", default=None,
                   help="folder for fit.json and fit.png (default: print the result only)")
    p.add_argument("--field", choices=("rightward", "leftward"), default="rightward",
                   help="direction of the field the data were recorded in (default: %(default)s)")
    p.add_argument("--field-gain", metavar="B", type=positive_number, default=dm.FIELD_GAIN,
                   help="field gain b of F_x = ±b v_y in N·s/m (default: %(default)s)")
    p.add_argument("--cursor", choices=("two", "one"), default="two",
                   help="task the data come from: two cursors (as the paper) or one "
                   "(default: %(default)s)")
    p.add_argument("--min-stiffness", metavar="K", type=_non_negative_float, default=0.0,
                   help="lower end of the stiffness search in N/m (default: %(default)s)")
    p.add_argument("--max-stiffness", metavar="K", type=positive_number, default=5000.0,
                   help="upper end of the stiffness search in N/m (default: %(default)s)")
    p.set_defaults(func=run)
    return p


def load_velocity_csv(path) -> tuple[np.ndarray, np.ndarray]:
    """Read ``time_s`` and ``lateral_velocity_m_s`` from a CSV file; (time (n,), velocity (n,)).

    Empty cells and ``nan`` become NaN (refused later by the fit's checks, which name the
    column); :class:`~mjofc.controllers.errors.BadInput` (a ValueError) naming the file for a
    file without header, missing or repeated columns, a repeated header row, non-numeric cells,
    a cell too long for a CSV reader, text that is not UTF-8 or a file that cannot be read;
    ``FileNotFoundError`` when the file does not exist.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"data file {str(path)!r} does not exist or is not a file")
    try:
        with open(path, newline="", encoding="utf-8-sig") as f:
            return _read_columns(path, csv.reader(f))
    except UnicodeDecodeError as exc:
        raise BadInput(f"{path.name}: not UTF-8 text (byte {exc.start}: {exc.reason}); save the data file as "
                       "UTF-8 CSV") from None
    except csv.Error as exc:
        raise BadInput(f"{path.name}: not a readable CSV file ({exc}); is it the data file?") from None
    except OSError as exc:
        raise BadInput(f"{path.name}: cannot be read ({exc.strerror or exc})") from None


def _read_columns(path: Path, reader) -> tuple[np.ndarray, np.ndarray]:
    """The two columns of a CSV ``reader`` (see :func:`load_velocity_csv`)."""
    header = [h.strip() for h in next(reader, [])]
    if not any(header):
        raise BadInput(f"{path.name}: no header row; expected the columns {','.join(COLUMNS)}")
    missing = [c for c in COLUMNS if c not in header]
    if missing:
        raise BadInput(f"{path.name}: missing column(s) {', '.join(missing)}; expected "
                       f"{','.join(COLUMNS)}, found {','.join(header)}")
    for c in COLUMNS:
        where = [i + 1 for i, h in enumerate(header) if h == c]
        if len(where) > 1:
            raise BadInput(f"{path.name}: column {c} appears {len(where)} times in the header (columns "
                           f"{', '.join(map(str, where))}); keep one")
    index = {c: header.index(c) for c in COLUMNS}
    columns = {c: [] for c in COLUMNS}
    for row in reader:
        row_no = reader.line_num
        if not any(cell.strip() for cell in row):
            continue  # a blank line
        if [cell.strip() for cell in row] == header:
            raise BadInput(f"{path.name}, line {row_no}: the header row again (files joined?); remove it")
        for c in COLUMNS:
            cell = row[index[c]].strip() if index[c] < len(row) else ""
            if cell == "":
                columns[c].append(np.nan)
                continue
            try:
                columns[c].append(float(cell))
            except ValueError:
                shown = cell if len(cell) <= 40 else f"{cell[:40]}... ({len(cell)} characters)"
                raise BadInput(f"{path.name}, line {row_no}, column {c}: {shown!r} is not a number") from None
    return np.asarray(columns[COLUMNS[0]], float), np.asarray(columns[COLUMNS[1]], float)


def _figure(res, path_out: Path):
    import matplotlib
    if "matplotlib.pyplot" not in sys.modules and "MPLBACKEND" not in os.environ:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..tasks.outputs.results import save_figure

    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(11, 4.2))
    ax0.plot(res.time_s * 1000, res.observed, ".", color="0.4", label="data")
    ax0.plot(res.time_s * 1000, res.simulated, color="tab:red", label=f"model, k = {res.stiffness:.1f} N/m")
    ax0.set_xlabel("time (ms)"), ax0.set_ylabel("lateral velocity, perturbed hand (m/s)")
    ax0.legend(fontsize=8), ax0.grid(alpha=0.3)
    ax1.loglog(np.maximum(res.grid, 1.0), res.grid_sse, color="k")
    ax1.axvline(max(res.stiffness, 1.0), color="tab:red", ls="--", lw=1)
    ax1.set_xlabel("stiffness (N/m)"), ax1.set_ylabel("sum of squared residuals (m²/s²)"), ax1.grid(alpha=0.3)
    fig.suptitle("Stiffness fit (Diedrichsen 2007)")
    return save_figure(fig, path_out)


def run(args) -> int:
    """Run ``fit-stiffness`` for parsed ``args``; return the exit status (0).

    Everything is read, checked and fitted before anything is written (the folder ``--out`` is
    checked first: absent, empty or an earlier result of mjofc); the folder is then written
    whole or not at all (:class:`~mjofc.tasks.outputs.results.StagedFolder`: fit.png and
    fit.json appear together, or the earlier folder stays as it was).
    """
    from ..models import diedrichsen as dm
    from ..tasks.experiments import diedrichsen as de
    from ..tasks.experiments import stiffness_fit as sf
    from ..tasks.outputs.results import StagedFolder, check_output_folder, write_json

    if args.min_stiffness >= args.max_stiffness:
        raise ValueError(f"--min-stiffness ({args.min_stiffness:g}) must be below --max-stiffness "
                         f"({args.max_stiffness:g})")
    out = Path(args.out) if args.out is not None else None
    if out is not None:
        check_output_folder(out, label="--out")  # before any work: nothing of the user's is replaced
    time_s, velocity = load_velocity_csv(args.data)
    sf.check_velocity_data(time_s, velocity, horizon=de.MT, names=COLUMNS)
    with run_phase():  # the input is checked: what fails from here on is not bad input
        res = sf.fit_stiffness(time_s, velocity, field_gain=dm.field_gain_for(args.field, args.field_gain),
                               cursor=args.cursor, bounds=(args.min_stiffness, args.max_stiffness))
    print(f"fitted stiffness: {res.stiffness:.2f} N/m (rms residual {res.rms_residual:.4g} m/s, "
          f"R² {res.r_squared:.3f}, {res.n_samples} samples, {args.cursor}-cursor model, {args.field} field "
          f"b = {args.field_gain:g} N·s/m)")
    if res.r_squared < POOR_FIT_R2:
        print(f"warning: the fitted model explains only {100 * res.r_squared:.0f} % of the data's variance "
              f"(R² < {POOR_FIT_R2:g}); check the field direction and gain, the cursor condition and the "
              "time base of the data", file=sys.stderr)
    if res.at_bound:
        print(f"warning: the optimum lies on the search bound ({args.min_stiffness:g}-"
              f"{args.max_stiffness:g} N/m); widen --min-stiffness/--max-stiffness", file=sys.stderr)
    if out is not None:
        with run_phase(), StagedFolder(out, label="--out") as stage:
            _figure(res, stage.path(out / "fit.png"))
            write_json(stage.path(out / "fit.json"), {"data": str(args.data), "field": args.field, **res.to_dict()})
        print(f"wrote {out / 'fit.json'} and {out / 'fit.png'}")
    return 0
