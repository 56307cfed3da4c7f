"""A run's data as one file: ``rq4-verify export --run DIR --format json|mat``.

Reads the output folder of ``rq4-verify run`` -- ``summary.json`` and ``histories/*.csv`` -- and
writes its time histories, its frequency responses and its step metrics as one JSON or MATLAB
file. Nothing in the folder is executed or unpickled: only CSV text (pandas) and JSON are read,
and only the one ``--out`` file is written (atomically).

Layout (the same in both formats)::

    info                 format, schema, generator, the source folder's aircraft and condition,
                         the unit convention (rq4verify.vocabulary.UNIT_CONVENTIONS["series"])
    time_histories.<record>        e.g. elevator_step
    frequency_responses.<channel>  e.g. q_elevator (output_input)
    step_metrics                   one row per step and channel (python-control step_info)

Each table is ``{name, columns, units, data}``: ``columns`` the column names in the CSV's order
(a cell array of char in MATLAB), ``units`` one field per column with its unit
(:func:`rq4verify.vocabulary.unit_of`), ``data`` one field per column holding the column (a
column vector in MATLAB; ``true``/``false`` of ``usable`` as 1/0; text columns as cell arrays).
The values are those of the CSVs, bit for bit (the CSVs hold ``repr`` floats). In MATLAB::

    S = load('run.mat');  H = S.time_histories.elevator_step;
    plot(H.data.t_s, H.data.q_dps, H.data.t_s, H.data.q_dps_linear); ylabel(H.units.q_dps)
"""

from __future__ import annotations

import io
import json
import re
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.io import savemat

from rq4verify._text import json_text
from rq4verify.errors import InputError
from rq4verify.linear.export import generator_name, mat_cellstr, mat_value, write_out_file
from rq4verify.vocabulary import UNIT_CONVENTIONS, unit_of

__all__ = ["RUN_EXPORT_FORMATS", "RUN_EXPORT_SCHEMA", "read_run", "render_run", "write_run_export"]

#: Formats of a run's export (a .py module is for the linear models only).
RUN_EXPORT_FORMATS = ("json", "mat")
#: Version of the layout above.
RUN_EXPORT_SCHEMA = 1
#: History files of a run that are frequency responses (the rest are time histories).
_FREQUENCY_PREFIX = "frequency_response_"
#: A MATLAB struct field: a letter, then letters, digits and _, at most 31 characters.
_MATLAB_FIELD = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,30}")


def _table(name: str, df: pd.DataFrame, source: str) -> dict:
    units = {}
    for c in df.columns:
        try:
            units[c] = unit_of(c)
        except KeyError as exc:
            raise InputError(f"{source}: column '{c}' is not a name of rq4verify.vocabulary ({exc}); "
                             f"give the --out folder of 'rq4-verify run' of this version") from None
    return {"name": name, "columns": list(df.columns), "units": units,
            "data": {c: df[c].to_numpy() for c in df.columns}}


def _read_json(path: Path) -> dict:
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise InputError(f"--run: cannot read '{path}' as JSON ({exc}); give the --out folder of "
                         f"'rq4-verify run'") from None
    if not isinstance(doc, dict):
        raise InputError(f"--run: '{path}' is not a run's summary (a JSON object)")
    return doc


def read_run(run_dir: str | Path) -> dict:
    """The tables of the run folder ``run_dir`` (see the module docstring).

    Raises
    ------
    InputError
        ``run_dir`` is not the output folder of ``rq4-verify run`` (no ``summary.json`` or no
        ``histories/``), or a file in it cannot be read.
    """
    root = Path(run_dir)
    summary_path, hist_dir = root / "summary.json", root / "histories"
    if not root.is_dir() or not summary_path.is_file() or not hist_dir.is_dir():
        raise InputError(f"--run '{root}' is not the output folder of 'rq4-verify run' (it needs "
                         f"summary.json and histories/); give the folder 'rq4-verify run --out' wrote")
    summary = _read_json(summary_path)
    time_histories, frequency = {}, {}
    for path in sorted(hist_dir.glob("*.csv")):
        if not path.is_file():
            continue
        try:
            df = pd.read_csv(path)
        except (OSError, UnicodeDecodeError, ValueError) as exc:
            raise InputError(f"--run: cannot read '{path}' as CSV ({exc})") from None
        name = path.stem
        if name.startswith(_FREQUENCY_PREFIX):
            key = name[len(_FREQUENCY_PREFIX):]
            frequency[key] = _table(key, df, str(path))
        else:
            time_histories[name] = _table(name, df, str(path))
    steps = summary.get("step_metrics") or []
    step_rows = []
    for m in steps:
        row = {k: m[k] for k in ("record", "model", "channel", "unit")}
        for name in m["nonlinear"]:
            row[name] = m["nonlinear"][name]
            row[name + "_linear"] = m["linear"][name]
        step_rows.append(row)
    step_df = pd.DataFrame(step_rows)
    for c in step_df.columns:        # the metrics as numbers (None: undefined, NaN), the labels as text
        if c in step_df and unit_of(c) != "label":
            step_df[c] = step_df[c].astype(float)
    cond = summary.get("condition") or {}
    info = {"format": "rq4-verify run export", "schema": RUN_EXPORT_SCHEMA, "generator": generator_name(),
            "source": root.name, "aircraft": summary.get("aircraft"),
            "condition": {k: cond.get(k) for k in ("name", "altitude_m", "speed_kt", "speed_mps",
                                                   "density_kg_m3", "mach")},
            "verdict": summary.get("verdict"), "units": UNIT_CONVENTIONS["series"]}
    return {"info": info, "time_histories": time_histories, "frequency_responses": frequency,
            "step_metrics": _table("step_metrics", step_df, str(summary_path)) if steps else None}


def _json_column(values: np.ndarray) -> list:
    if values.dtype == bool:
        return [bool(v) for v in values]
    if values.dtype == object:
        return [None if (isinstance(v, float) and np.isnan(v)) else v for v in values]
    return [None if not np.isfinite(v) else float(v) for v in values.astype(float)]


def _json_table(t: dict) -> dict:
    return {**{k: t[k] for k in ("name", "columns", "units")},
            "data": {c: _json_column(v) for c, v in t["data"].items()}}


def _mat_field(name: str, where: str) -> str:
    if not _MATLAB_FIELD.fullmatch(name):
        raise InputError(f"--run: '{name}' in {where} is not a MATLAB field name (a letter, then "
                         f"letters, digits, _; at most 31 characters); export it as json")
    return name


def _mat_table(t: dict) -> dict:
    data = {}
    for c, v in t["data"].items():
        field = _mat_field(c, t["name"])
        if v.dtype == bool:
            data[field] = v.astype(np.uint8).reshape(-1, 1)
        elif v.dtype == object:
            data[field] = mat_cellstr(["" if (isinstance(x, float) and np.isnan(x)) else x for x in v])
        else:
            data[field] = v.astype(float).reshape(-1, 1)
    return {"name": mat_value(t["name"]), "columns": mat_cellstr(t["columns"]),
            "units": mat_value({_mat_field(c, t["name"]): u for c, u in t["units"].items()}), "data": data}


def render_run(run: dict, fmt: str) -> bytes:
    """The bytes of :func:`read_run`'s tables as ``json`` or ``mat`` (MATLAB 5, ``scipy.io.savemat``)."""
    if fmt not in RUN_EXPORT_FORMATS:
        raise InputError(f"export --run writes {' or '.join(RUN_EXPORT_FORMATS)}, not '{fmt}' (a .py "
                         f"module is for the linear models: export without --run)")
    groups = ("time_histories", "frequency_responses")
    if fmt == "json":
        doc = {"info": run["info"], **{g: {k: _json_table(t) for k, t in run[g].items()} for g in groups},
               "step_metrics": None if run["step_metrics"] is None else _json_table(run["step_metrics"])}
        return json_text(doc, indent=1).encode("utf-8")
    content = {"info": mat_value(run["info"]),
               **{g: {_mat_field(k, g): _mat_table(t) for k, t in run[g].items()} for g in groups}}
    if run["step_metrics"] is not None:
        content["step_metrics"] = _mat_table(run["step_metrics"])
    buf = io.BytesIO()
    savemat(buf, content, oned_as="column", do_compression=False)
    return buf.getvalue()


def write_run_export(run: dict, path: str | Path, fmt: str) -> Path:
    """Write :func:`read_run`'s ``run`` to the file ``path`` atomically (temporary file + rename)."""
    return write_out_file(Path(path), fmt, lambda: render_run(run, fmt), "run")
