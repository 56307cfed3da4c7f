"""How results show themselves in a notebook: the rows and the HTML of ``to_dataframe()`` and
``_repr_html_()`` of the job results and the linear model.

Data in, text out: the rows of a check table and of a mode table (the columns of
:mod:`rq4verify.vocabulary`'s names, unit in each), the worst checks, and a small HTML page
(a verdict line, then titled tables). Text from the data file is escaped. JSBSim-free and
numpy-free (a floor below ``linear``: every layer's results use it); text through
:func:`rq4verify._text.html_text`.
"""

from __future__ import annotations

import math

from rq4verify._text import html_text

__all__ = ["CHECK_COLUMNS", "MODE_COLUMNS", "check_rows", "worst_checks", "mode_rows", "html_table",
           "result_html", "frame"]

#: Columns of a check table (``to_dataframe()`` of a job result).
CHECK_COLUMNS = ("name", "stage", "status", "value", "tolerance", "unit", "reference", "measured",
                 "not_judged", "note")
#: Columns of a mode table (``to_dataframe()`` of a linear model): the mode, its eigenvalue's
#: real and imaginary parts [1/s] and what describes it.
MODE_COLUMNS = ("mode", "eigenvalue_real_per_s", "eigenvalue_imag_rad_s", "wn_rad_s", "zeta", "tau_s",
                "period_s", "time_to_half_s", "time_to_double_s")
#: Rows a notebook table shows before it says how many more there are.
MAX_ROWS = 12
_STATUS_ORDER = {"failed": 0, "not_judged": 1, "passed": 2}


def check_rows(checks) -> list[dict]:
    """One row per :class:`~rq4verify.compare.verdicts.checks.Check`, the :data:`CHECK_COLUMNS`."""
    return [{"name": c.name, "stage": c.stage, "status": c.status, "value": c.value,
             "tolerance": c.tolerance, "unit": c.unit, "reference": c.reference, "measured": c.measured,
             "not_judged": c.not_judged, "note": c.note} for c in checks]


def _ratio(c) -> float:
    """|value| / tolerance: how much of its tolerance a check uses (inf without one)."""
    if c.value is None or c.tolerance is None or not c.tolerance:
        return math.inf
    return abs(c.value) / c.tolerance


def worst_checks(checks, n: int = 5) -> list:
    """The ``n`` worst checks: failed, then not judged, then passed, each by |value| / tolerance."""
    return sorted(checks, key=lambda c: (_STATUS_ORDER.get(c.status, 3), -_ratio(c)))[:n]


def mode_rows(modes) -> list[dict]:
    """One row per mode of a :class:`~rq4verify.linear.modes.Modes`, the :data:`MODE_COLUMNS`."""
    rows = []
    for name, m in modes.items():
        if m is None:
            continue
        lam = complex(m.eigenvalue)
        rows.append({"mode": name, "eigenvalue_real_per_s": lam.real, "eigenvalue_imag_rad_s": lam.imag,
                     "wn_rad_s": m.wn_rad_s, "zeta": m.zeta, "tau_s": m.tau_s, "period_s": m.period_s,
                     "time_to_half_s": m.time_to_half_s, "time_to_double_s": m.time_to_double_s})
    return rows


def _cell(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return "-" if math.isnan(v) else f"{v:.5g}"
    return html_text(str(v))


def html_table(rows: list[dict], columns=None, max_rows: int = MAX_ROWS) -> str:
    """``rows`` as an HTML table of ``columns`` (default: the first row's keys), at most ``max_rows``."""
    if not rows:
        return "<p>(none)</p>"
    columns = list(columns or rows[0])
    head = "".join(f"<th>{html_text(c)}</th>" for c in columns)
    body = "".join("<tr>" + "".join(f"<td>{_cell(r.get(c))}</td>" for c in columns) + "</tr>"
                   for r in rows[:max_rows])
    more = (f"<p>... and {len(rows) - max_rows} more (<code>to_dataframe()</code>)</p>"
            if len(rows) > max_rows else "")
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>{more}"


def result_html(title: str, verdict, sections) -> str:
    """A result's notebook display: ``title``, the verdict line (a
    :class:`~rq4verify.compare.verdicts.checks.Verdict`, or None) and ``(heading, html)`` sections."""
    colour = {"PASS": "#1a7f37", "FAIL": "#cf222e"}.get(getattr(verdict, "word", ""), "#9a6700")
    out = [f"<div><h4>{html_text(title)}</h4>"]
    if verdict is not None:
        out.append(f"<p><b style='color:{colour}'>{html_text(verdict.word)}</b>: "
                   f"{html_text(verdict.counts_text())}</p>")
    for heading, body in sections:
        out.append(f"<h5>{html_text(heading)}</h5>{body}")
    out.append("</div>")
    return "".join(out)


def frame(rows: list[dict], columns):
    """``rows`` as a pandas DataFrame with ``columns`` (empty rows: the columns all the same)."""
    import pandas as pd   # imported when used: the ground floor imports nothing numerical
    return pd.DataFrame(rows, columns=list(columns))
