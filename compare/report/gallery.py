"""What ties the report's checks, figures and files together: which figure backs a check, which
file holds its data, each figure's caption, and the "Data" section (every output file, its
columns and their units, read from the files themselves).

Pure text: no drawing, no files written here (:mod:`.run_report` writes).
"""

from __future__ import annotations

import json

from rq4verify.vocabulary import COLUMN_UNIT

from ..verdicts.checks import check_margin
from .html import slug
from .style import axis_label

__all__ = ["MARGINS_FIGURE", "check_anchor", "check_figure", "check_data_file", "margin_rows",
           "figure_caption", "column_unit", "data_section_lines"]

#: The figure of every check against its tolerance: it backs the checks no other figure shows
#: (trim, identified modes, integrator bias, SAS design).
MARGINS_FIGURE = "check_margins"


def check_anchor(name: str) -> str:
    """The id of a check's row in the report's tables."""
    return "check-" + slug(name)


def _record(name: str) -> tuple:
    """What a check is about, from its name: ``("time", "elevator_step")``, ``("bode",
    "q_elevator")``, ``("modes", "")``, ``("sas_time", "elevator_step")`` or ``("", "")``."""
    parts = name.split(".") + ["", ""]
    if parts[0] == "time":
        return "time", parts[1]
    if parts[0] in ("bode", "bode_fit"):
        return "bode", parts[1]
    if parts[0] in ("modes", "modes_altitude_coupled"):
        return "modes", ""
    if parts[0] == "sas" and parts[1] == "time":
        return "sas_time", parts[2]
    return "", ""


def check_figure(name: str, figures) -> str:
    """The figure that shows the data of check ``name`` (one of ``figures``; else :data:`MARGINS_FIGURE`)."""
    kind, key = _record(name)
    want = "modes" if kind == "modes" else f"{kind}_{key}" if kind else None
    return want if want in figures else MARGINS_FIGURE


def check_data_file(name: str, files) -> str:
    """The output file (relative path, one of ``files``) holding the data behind check ``name``;
    ``summary.json`` (every check's value, tolerance and note) when no history does."""
    kind, key = _record(name)
    want = {"time": f"histories/{key}.csv", "bode": f"histories/frequency_response_{key}.csv"}.get(kind)
    return want if want in files else "summary.json"


def margin_rows(checks) -> list[tuple]:
    """``(stage, name, |value| / tolerance [%] or None, status)`` of every check, in report order."""
    out = []
    for k in checks:
        m = check_margin(k)
        pct = 100.0 * m if k.status != "not_judged" and m == m and m != float("inf") else None
        out.append((k.stage, k.name, pct, k.status))
    return out


_VERDICT = {"passed": "PASS", "failed": "**FAIL**", "not_judged": "**NOT JUDGED**"}


def _shows(name: str, result) -> str:
    """What figure ``name`` shows (one sentence)."""
    if name == "modes":
        return ("Eigenvalues of the analytic model (circles) and of JSBSim's linearization at the same trim "
                "(crosses), longitudinal and lateral-directional, on the s-plane.")
    if name == MARGINS_FIGURE:
        return ("Every check's |value| / tolerance in report order (log axis; the dashed line is the "
                "tolerance); hover a point for its check.")
    if name == "flying_qualities_cap_zeta":
        return "The short period on the CAP–ζ plane with the MIL-F-8785C Level 1–3 boundaries."
    if name == "flying_qualities_dutch_roll":
        return "The Dutch roll on the ωn–ζ plane with the MIL-F-8785C Level 1–3 boundaries."
    if name.startswith(("time_", "sas_time_")):
        cmp = next((c for c in result.time_comparisons if name.endswith(f"time_{c.surface}_{c.kind}")), None)
        what = cmp.label if cmp is not None else name.split("time_", 1)[1].replace("_", " ")
        model = f" ({cmp.model_label})" if cmp is not None else ""
        return (f"JSBSim against the linear model{model} after the {what}, one panel per compared channel; "
                f"the dotted line ends each channel's compared window.")
    if name.startswith(("bode_", "nichols_")):
        out, inp = name.split("_", 1)[1].rsplit("_", 1)
        kind = "Bode magnitude, phase and coherence" if name.startswith("bode_") else "Nichols chart"
        return (f"{kind} of {out}/{inp}: the linear model, the fit and the JSBSim estimate (H1, from the "
                f"frequency sweeps; hollow points: low coherence); the shaded band is compared.")
    return name.replace("_", " ") + "."


def figure_caption(name: str, result, checks, figures) -> str:
    """A figure's caption (Markdown): what it shows, the checks it backs with their verdicts
    (each linked to its row), the value of each time-domain check (the text the figure prints)."""
    backs = [k for k in checks if check_figure(k.name, figures) == name]
    if name.startswith("nichols_"):     # the Nichols chart shows the data of its Bode checks
        backs = [k for k in checks if check_figure(k.name, figures) == "bode_" + name[len("nichols_"):]]
    cells = []
    for k in backs:
        text = f"[{k.name}](#{check_anchor(k.name)}) {_VERDICT.get(k.status, k.status)}"
        if k.name.startswith("time.") and k.name.endswith(".nrmse") and k.value is not None:
            text += f" ({axis_label(k.name.split('.')[2])}: NRMSE {k.value:.2f} {k.unit})"
        cells.append(text)
    backs_text = (" Backs " + ("; ".join(cells)) + ".") if cells else " Backs no check (information)."
    return _shows(name, result) + backs_text


#: Units of column suffixes besides the vocabulary's history columns (longest first).
_SUFFIX_UNITS = (("_rad_s", "rad/s"), ("_kg_m3", "kg/m³"), ("_mps", "m/s"), ("_dps", "deg/s"), ("_db", "dB"),
                 ("_deg", "deg"), ("_rad", "rad"), ("_Pa", "Pa"), ("_kt", "kt"), ("_N", "N"), ("_m", "m"),
                 ("_s", "s"), ("_hz", "Hz"), ("_Hz", "Hz"))


def column_unit(column: str) -> str:
    """The unit of a column, read from its name (the vocabulary's, else its suffix; '-' none)."""
    base = column[: -len("_linear")] if column.endswith("_linear") else column
    if base in COLUMN_UNIT:
        return COLUMN_UNIT[base]
    for suffix, unit in _SUFFIX_UNITS:
        if base.endswith(suffix):
            return unit
    return "-"


def _what(path: str) -> str:
    if path.startswith("histories/frequency_response_"):
        key = path[len("histories/frequency_response_"):-4]
        return f"JSBSim frequency-response estimate of {key.replace('_', '/', 1)} (the frequency sweeps)"
    if path.startswith("histories/"):
        return (f"time history of the {path[10:-4].replace('_', ' ')}, deviations from trim: JSBSim, and the "
                f"linear model's columns (suffix _linear)")
    if path.startswith("figures/"):
        return "figure (SVG)"
    return {"summary.json": "every check, tolerance, mode, trim and timing of the run (the --json document)",
            "report.md": "this report as Markdown", "report.html": "this report",
            "plotly.min.js": "the interactive figures' library (Plotly.js, offline)"}.get(path, "")


def data_section_lines(files: dict) -> list[str]:
    """The report's "Data" section: one row per output file (relative path -> its text or
    bytes, or None for a file described by name only), with its columns and their units read
    from the file (a CSV's header row; a JSON document's top-level keys)."""
    lines = ["", "## Data", "",
             "Every file this run wrote in the report's folder, with its columns (the unit is in each "
             "column's name, and in brackets).", "",
             f"<!-- details: {len(files)} files -->",
             "| file | what | columns [unit] |", "|---|---|---|"]
    for path in sorted(files, key=lambda p: (p.count("/"), p)):
        body = files[path]
        cols = "-"
        if path.endswith(".csv") and body:
            text = body.decode() if isinstance(body, bytes) else body
            header = text.split("\n", 1)[0].strip().split(",")
            cols = ", ".join(f"{c} [{column_unit(c)}]" for c in header)
        elif path.endswith(".json") and body:
            text = body.decode() if isinstance(body, bytes) else body
            cols = "keys: " + ", ".join(json.loads(text))
        lines.append(f"| [{path}]({path}) | {_what(path)} | {cols} |")
    return lines
