"""A report of reproduction runs: ``OUT/report.md`` and ``OUT/report.html``.

``write_report(out_dir, results)`` takes the :class:`~mjofc.tasks.reproductions.Result` objects
of one ``mjofc reproduce`` call (their figures lie in ``out_dir/NAME/``) and lists, per
reproduction: title, source, figures (image links relative to ``out_dir``; ``<img>`` in HTML), a
table of its metrics (scalars in full, lists shortened, nested dicts flattened to ``a.b``) and
each claim with held/FAILED. Both files are written through :mod:`mjofc.tasks.outputs.results`
(atomic) and recorded in ``out_dir``'s manifest: an existing ``report.md`` or ``report.html`` is
overwritten only when mjofc wrote it and nobody changed it since (:func:`check_report` says so
before anything runs).
"""

from __future__ import annotations

import html
import json
import os
from pathlib import Path
from typing import Any, Iterable, Sequence

from mjofc.tasks.outputs.results import check_collection_folder, check_owned_files, write_owned
from mjofc.tasks.reproductions import summary_line, tally

__all__ = ["write_report", "check_report", "metric_rows", "format_value", "REPORT_FILES"]

REPORT_FILES = ("report.md", "report.html")

_LIST_HEAD = 3  # a list shows its first 3 entries, an ellipsis and its last entry


def format_value(value: Any) -> str:
    """One metric as short text: floats to 4 significant digits, lists shortened."""
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, (list, tuple)):
        items = [format_value(v) for v in value]
        if len(items) > _LIST_HEAD + 1:
            items = items[:_LIST_HEAD] + ["…", items[-1]]
        return f"[{', '.join(items)}] ({len(value)} values)"
    try:  # numpy scalars and arrays
        import numpy as np

        if isinstance(value, np.ndarray):
            return format_value(value.tolist())
        if isinstance(value, np.generic):
            return format_value(value.item())
    except ImportError:  # pragma: no cover - numpy is a dependency
        pass
    return str(value)


def metric_rows(metrics: dict, prefix: str = "") -> list[tuple[str, str]]:
    """(name, formatted value) rows; nested dicts are flattened to ``outer.inner``."""
    rows: list[tuple[str, str]] = []
    for key, value in metrics.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            rows.extend(metric_rows(value, prefix=f"{name}."))
        else:
            rows.append((name, format_value(value)))
    return rows


def _info(result) -> dict:
    """Title and source of a result: from the registry, else from its metrics.json."""
    info = {"title": "", "source": "", "trials": None, "seed": None, "plant": None}
    meta_path = Path(result.out) / "metrics.json"
    if meta_path.is_file():
        try:
            meta = json.loads(meta_path.read_text(encoding="utf-8"))
            info.update({k: meta.get(k, info[k]) for k in info})
        except (OSError, ValueError):
            pass
    if not info["title"]:
        try:
            from mjofc.tasks.reproductions import get

            rep = get(result.name)
            info["title"], info["source"] = rep.title, rep.source
        except (ImportError, ValueError):
            pass
    return info


def _judged(result) -> bool:
    """False for a run at fewer trials than its reproduction's minimum: claims "not judged"."""
    return getattr(result, "judged", True)


def _rel(path, out_dir: Path) -> str:
    return Path(os.path.relpath(Path(path).resolve(), out_dir.resolve())).as_posix()


def _md_cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


_SECTIONS = (("paper", "Paper claims"), ("departure", "Departures from the paper"),
             ("check", "Checks (hold by construction; not counted as reproduced)"))


def _mark(c, judged: bool) -> str:
    if not judged:
        return "not judged"
    if c.kind == "departure":
        return "as recorded" if c.as_recorded else "REGRESSED"
    return "held" if c.held else "FAILED"


def _annotations(c) -> list[tuple[str, str]]:
    """The lines under a claim: the paper's sentence and where it stands, the criterion, and a
    departure's measured value, recorded range and reason."""
    out = []
    if c.quote:
        out.append(("paper", f"\u201c{c.quote}\u201d ({c.where})" if c.where else f"\u201c{c.quote}\u201d"))
    if c.criterion:
        out.append(("criterion", c.criterion))
    if c.kind == "departure":
        lo, hi = c.expected
        out.append(("measured", f"{c.measured:.4g} (recorded range {lo:.4g} to {hi:.4g})"))
        out.append(("why it departs", c.reason))
    return out


def _counts(r) -> tuple[str, str, str]:
    if not _judged(r):
        return ("not judged", "not judged", "not judged")
    t = tally(r.claims)
    return (f"{t['paper_held']}/{t['paper']}", f"{t['departures']} ({t['departures_as_recorded']}/{t['departures']})",
            f"{t['checks_held']}/{t['checks']}")


def _summary(results) -> str:
    return summary_line([c for r in results if _judged(r) for c in r.claims])


def _departure_list(results, *, markdown: bool) -> list[str]:
    items = [f"{r.name}: {c.text} — {c.reason}" for r in results if _judged(r) for c in r.claims
             if c.kind == "departure"]
    if not markdown:
        return items
    if not items:
        return []
    return ["**Departures from the papers** (the paper's claim does not come out; each is still measured "
            "every run and must stay within its recorded range):", ""] + [f"- {i}" for i in items] + [""]


def _markdown(out_dir: Path, results: Sequence, not_run: Sequence[str]) -> str:
    lines = ["# mjofc reproductions", "", f"{len(results)} reproduction(s); {_summary(results)}.", ""]
    if not_run:
        lines += [f"**Not run (the run stopped early):** {', '.join(not_run)}", ""]
    lines += _departure_list(results, markdown=True)
    lines += ["| reproduction | paper claims held | departures (as recorded) | checks held | seconds |",
              "|---|---|---|---|---|"]
    for r in results:
        lines.append(f"| [{r.name}](#{r.name}) | " + " | ".join(_counts(r)) + f" | {r.seconds:.1f} |")
    lines.append("")
    for r in results:
        info = _info(r)
        lines += [f"## {r.name}", "", f"**{info['title']}**", ""]
        if info["source"]:
            lines += [f"Source: {info['source']}", ""]
        params = [f"{k} {info[k]}" for k in ("trials", "seed", "plant") if info[k] is not None]
        lines += [f"Run: {', '.join(params + [f'{r.seconds:.1f} s'])}", ""]
        for kind, heading in _SECTIONS:
            claims = [c for c in r.claims if c.kind == kind]
            if not claims:
                continue
            lines += [f"### {heading}", ""]
            for c in claims:
                lines.append(f"- **[{_mark(c, _judged(r))}]** {c.text}" + (f" — {c.detail}" if c.detail else ""))
                for label, text in _annotations(c):
                    lines.append(f"  - {label}: {text}")
            lines.append("")
        if r.figures:
            lines += ["### Figures", ""]
            for f in r.figures:
                lines += [f"![{Path(f).stem}]({_rel(f, out_dir)})", ""]
        rows = metric_rows(r.metrics)
        if rows:
            lines += ["### Metrics", "", "| metric | value |", "|---|---|"]
            lines += [f"| {_md_cell(k)} | {_md_cell(v)} |" for k, v in rows]
            lines.append("")
    return "\n".join(lines) + "\n"


_CSS = """body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #ccc;padding:2px 8px;text-align:left}
.held{color:#176117;font-weight:bold}.failed{color:#b00;font-weight:bold}img{max-width:100%}
code{font-size:90%}"""


def _html(out_dir: Path, results: Sequence, not_run: Sequence[str]) -> str:
    e = html.escape
    parts = ["<!DOCTYPE html>", "<html><head><meta charset=\"utf-8\">",
             "<title>mjofc reproductions</title>", f"<style>{_CSS}</style></head><body>",
             "<h1>mjofc reproductions</h1>",
             f"<p>{len(results)} reproduction(s); {e(_summary(results))}.</p>"]
    if not_run:
        parts.append(f"<p><b>Not run (the run stopped early):</b> {e(', '.join(not_run))}</p>")
    deps = _departure_list(results, markdown=False)
    if deps:
        parts.append("<p><b>Departures from the papers</b> (the paper's claim does not come out; each still "
                     "measured every run):</p><ul>" + "".join(f"<li>{e(d)}</li>" for d in deps) + "</ul>")
    parts.append("<table><tr><th>reproduction</th><th>paper claims held</th><th>departures (as recorded)</th>"
                 "<th>checks held</th><th>seconds</th></tr>")
    for r in results:
        parts.append(f"<tr><td><a href=\"#{e(r.name)}\">{e(r.name)}</a></td>"
                     + "".join(f"<td>{e(x)}</td>" for x in _counts(r)) + f"<td>{r.seconds:.1f}</td></tr>")
    parts.append("</table>")
    for r in results:
        info = _info(r)
        parts += [f"<h2 id=\"{e(r.name)}\">{e(r.name)}</h2>", f"<p><b>{e(str(info['title']))}</b></p>"]
        if info["source"]:
            parts.append(f"<p>Source: {e(str(info['source']))}</p>")
        params = [f"{k} {info[k]}" for k in ("trials", "seed", "plant") if info[k] is not None]
        parts.append(f"<p>Run: {e(', '.join(params + [f'{r.seconds:.1f} s']))}</p>")
        for kind, heading in _SECTIONS:
            claims = [c for c in r.claims if c.kind == kind]
            if not claims:
                continue
            parts.append(f"<h3>{e(heading)}</h3><ul>")
            for c in claims:
                mark = _mark(c, _judged(r))
                cls = "held" if mark in ("held", "as recorded") else ("" if mark == "not judged" else "failed")
                detail = f" — {e(c.detail)}" if c.detail else ""
                notes = "".join(f"<li>{e(label)}: {e(text)}</li>" for label, text in _annotations(c))
                parts.append(f"<li><span class=\"{cls}\">[{e(mark)}]</span> {e(c.text)}{detail}"
                             + (f"<ul>{notes}</ul>" if notes else "") + "</li>")
            parts.append("</ul>")
        if r.figures:
            parts.append("<h3>Figures</h3>")
            for f in r.figures:
                rel = e(_rel(f, out_dir))
                parts.append(f"<p><a href=\"{rel}\"><img src=\"{rel}\" alt=\"{e(Path(f).stem)}\"></a></p>")
        rows = metric_rows(r.metrics)
        if rows:
            parts.append("<h3>Metrics</h3><table><tr><th>metric</th><th>value</th></tr>")
            parts += [f"<tr><td><code>{e(k)}</code></td><td>{e(v)}</td></tr>" for k, v in rows]
            parts.append("</table>")
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def write_report(out_dir, results: Iterable, *, not_run: Sequence[str] = ()) -> tuple[Path, Path]:
    """Write ``out_dir/report.md`` and ``out_dir/report.html`` for ``results``; return both paths.

    ``not_run``: names of reproductions that were asked for but did not run (an interrupted
    run), listed at the top.
    """
    out_dir = Path(out_dir)
    results = list(results)
    md, page = write_owned(out_dir, {"report.md": _markdown(out_dir, results, list(not_run)),
                                     "report.html": _html(out_dir, results, list(not_run))}, label="--out")
    return md, page


def check_report(out_dir, *, label: str = "--out") -> None:
    """Before anything runs: ``out_dir`` may receive the reproductions' folders and the report
    (not a protected folder; nothing in it that mjofc did not write, see
    :func:`mjofc.tasks.outputs.results.check_collection_folder`), and its ``report.md`` /
    ``report.html`` are absent or mjofc's own. Raises BadInput (a ValueError) naming the problem."""
    check_collection_folder(out_dir, label=label)
    check_owned_files(out_dir, REPORT_FILES, label=label)
