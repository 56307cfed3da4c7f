"""The linear models as files: A, B, C, D with names and units, the trim, modes, approximations.

:func:`build_export` collects, at one flight condition, the three models of
:mod:`rq4verify.linear.model` -- ``longitudinal`` (V, alpha, theta, q),
``longitudinal_altitude`` (+ h, with the ISA density gradient) and ``lateral``
(beta, p, r, phi, psi) -- with their state, input and output names and units,
the analytic trim they are linearized about, their modes and the reduced-order
mode approximations of :mod:`rq4verify.linear.approximations` beside the full
model. :func:`render` writes it in one of three formats:

States, inputs and outputs are named with their unit (:data:`rq4verify.vocabulary.MODEL_NAME_OF`:
``u_mps``, ``alpha_rad``, ``theta_rad``, ``q_rad_s``, ``h_m``, ``beta_rad``, ``p_rad_s``, ``r_rad_s``,
``phi_rad``, ``psi_rad``; inputs ``elevator_rad``, ``aileron_rad``, ``rudder_rad``, ``throttle``), the
names the time histories use with the models' SI-and-radian units.

``json``
    One object: ``models.<name>.{A, B, C, D, states, state_units, inputs,
    input_units, outputs, output_units, modes}``, ``trim``, ``condition``,
    ``approximations`` (a list), ``conventions``. Complex numbers as [re, im],
    undefined values (e.g. the damping ratio of a real mode) as null.
``mat``
    MATLAB 5 (``scipy.io.savemat``), readable by ``scipy.io.loadmat`` and MATLAB.
    One struct per model with the fields of MATLAB's ``ss`` properties::

        S = load('rq4a_mission.mat');  L = S.longitudinal;
        sys = ss(L.A, L.B, L.C, L.D, 'StateName', L.StateName, 'StateUnit', L.StateUnit, ...
                 'InputName', L.InputName, 'InputUnit', L.InputUnit, ...
                 'OutputName', L.OutputName, 'OutputUnit', L.OutputUnit);

    names and units are cell arrays of char (column); ``L.modes``, ``S.trim``,
    ``S.condition``, ``S.approximations`` (a struct with one field per
    approximation) and ``S.info`` are structs; undefined values are NaN.
``py``
    A Python module of literal values (no pickle: it can be read, diffed and
    reviewed) that rebuilds python-control ``StateSpace`` objects with named
    states, inputs and outputs: ``m.longitudinal()``, ``m.longitudinal_altitude()``,
    ``m.lateral()`` (or ``m.statespace(name)``), plus the dicts ``MODELS``,
    ``TRIM``, ``CONDITION``, ``MODES``, ``APPROXIMATIONS``. Floats are written
    with ``repr``, so the matrices are bit-identical to the exported ones.

States are perturbations from the trim, in SI units and radians; axes and signs
as in :mod:`rq4verify.linear.conventions`. Never imports JSBSim.
"""

from __future__ import annotations

import io
import pprint
from dataclasses import dataclass
from pathlib import Path

import control as ct
import numpy as np

from rq4verify._io import atomic_write_bytes
from rq4verify._text import json_text, mat_text, py_text
from rq4verify.vocabulary import MODEL_NAME_OF, model_name, short_names

from . import conventions as cv
from .aircraft_data import AircraftData
from .approximations import ModeApproximation, mode_approximations
from .errors import InputError
from .export_formats import EXPORT_FORMATS, format_from_path
from .flight_condition import FlightCondition
from .model import LinearModel, TrimPoint, build_linear_model, longitudinal_statespace
from .modes import Modes, identify_modes

__all__ = ["EXPORT_FORMATS", "EXPORT_SCHEMA", "ExportedStateSpace", "ModelExport", "build_export",
           "format_from_path", "render", "write_export"]

#: Version of the exported layout (bumped when a field changes meaning or moves).
EXPORT_SCHEMA = 1

CONVENTIONS = {
    "states": "perturbations from the trim point; SI units and radians",
    "axes": "body axes: x forward, y right wing, z down; alpha = atan(w/u), beta = asin(v/V); "
            "Euler angles 3-2-1 (psi, theta, phi)",
    "names": "every state, input and output named with its SI unit (u_mps, alpha_rad, q_rad_s, "
             "elevator_rad; throttle [-]), the unit also in the *_units lists",
    "u_mps": "true airspeed perturbation [m/s] (to first order the stability-axis u)",
    "elevator": "positive trailing edge down (nose-down moment, Cm_de < 0) [rad]",
    "aileron": "positive gives a right-wing-down rolling moment (Cl_da > 0) [rad]",
    "rudder": "positive gives a nose-right yawing moment (Cn_dr > 0) [rad]",
    "Ixz": "+integral of x z dm (Ix p' - Ixz r' = L, Iz r' - Ixz p' = N)",
    "outputs": "outputs = states (C = I, D = 0)",
    "source": "rq4verify.linear.conventions",
}

_DESCRIPTIONS = {
    "longitudinal": "longitudinal, constant density: states (u_mps, alpha_rad, theta_rad, q_rad_s), "
                    "inputs elevator_rad and throttle [-] (thrust per throttle of the data's thrust law)",
    "longitudinal_altitude": "longitudinal with altitude h_m and the ISA density gradient: states "
                             "(u_mps, alpha_rad, theta_rad, q_rad_s, h_m), inputs elevator_rad and throttle [-]",
    "lateral": "lateral-directional: states (beta_rad, p_rad_s, r_rad_s, phi_rad, psi_rad), inputs "
               "(aileron_rad, rudder_rad)",
}


def _unit(name: str) -> str:
    units = dict(zip(cv.LONGITUDINAL_STATES, cv.LONGITUDINAL_STATE_UNITS))
    units.update(zip(cv.LATERAL_STATES, cv.LATERAL_STATE_UNITS))
    units[cv.ALTITUDE_STATE[0]] = cv.ALTITUDE_STATE[1]
    units.update(cv.INPUT_UNITS)
    return units[name]


@dataclass(frozen=True, eq=False)
class ExportedStateSpace:
    """One state-space model with names, units and modes (SI, rad).

    Attributes
    ----------
    name, description : str
    A, B, C, D : ndarray
        x' = A x + B u, y = C x + D u [SI].
    states, state_units, inputs, input_units, outputs, output_units : tuple of str
    modes : Modes
        Of this model (:func:`rq4verify.linear.modes.identify_modes`; the lateral
        modes with psi dropped).
    """

    name: str
    description: str
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: tuple[str, ...]
    state_units: tuple[str, ...]
    inputs: tuple[str, ...]
    input_units: tuple[str, ...]
    outputs: tuple[str, ...]
    output_units: tuple[str, ...]
    modes: Modes

    @classmethod
    def from_arrays(cls, name: str, description: str, A, B, C, D, states, state_units, inputs,
                    input_units, modes: Modes) -> "ExportedStateSpace":
        """A model given by its matrices, names and units (e.g. JSBSim's FGLinearization)."""
        return cls(name=name, description=description, A=np.array(A, dtype=float),
                   B=np.array(B, dtype=float), C=np.array(C, dtype=float), D=np.array(D, dtype=float),
                   states=tuple(states), state_units=tuple(state_units), inputs=tuple(inputs),
                   input_units=tuple(input_units), outputs=tuple(states),
                   output_units=tuple(state_units), modes=modes)

    @classmethod
    def from_statespace(cls, name: str, sys: ct.StateSpace, modes: Modes) -> "ExportedStateSpace":
        """The model of ``sys`` (the analytic model's state names) under the file names of
        :data:`rq4verify.vocabulary.MODEL_NAME_OF`: the unit in each name (``u_mps``, ``alpha_rad``,
        ``q_rad_s``, ``elevator_rad``), beside the same unit in the ``*_units`` lists."""
        states, inputs, outputs = (tuple(short_names(sys.state_labels)), tuple(short_names(sys.input_labels)),
                                   tuple(short_names(sys.output_labels)))
        named = lambda labels: tuple(model_name(x) for x in labels)   # noqa: E731
        return cls(name=name, description=_DESCRIPTIONS[name],
                   A=np.array(sys.A, dtype=float), B=np.array(sys.B, dtype=float),
                   C=np.array(sys.C, dtype=float), D=np.array(sys.D, dtype=float),
                   states=named(states), state_units=tuple(map(_unit, states)),
                   inputs=named(inputs), input_units=tuple(map(_unit, inputs)),
                   outputs=named(outputs), output_units=tuple(map(_unit, outputs)), modes=modes)

    def to_statespace(self) -> ct.StateSpace:
        """The python-control ``StateSpace`` (named states, inputs and outputs)."""
        return ct.ss(self.A, self.B, self.C, self.D, states=list(self.states),
                     inputs=list(self.inputs), outputs=list(self.outputs), name=self.name)

    def to_dict(self) -> dict:
        return {"description": self.description, "A": self.A.tolist(), "B": self.B.tolist(),
                "C": self.C.tolist(), "D": self.D.tolist(), "states": list(self.states),
                "state_units": list(self.state_units), "inputs": list(self.inputs),
                "input_units": list(self.input_units), "outputs": list(self.outputs),
                "output_units": list(self.output_units), "modes": self.modes.to_dict()}


@dataclass(frozen=True, eq=False)
class ModelExport:
    """Everything :func:`render` writes (see the module docstring).

    Attributes
    ----------
    aircraft_name, aircraft_title : str
    condition : FlightCondition
    trim : TrimPoint
        The analytic level trim the models are linearized about.
    models : tuple of ExportedStateSpace
        ``longitudinal``, ``longitudinal_altitude``, ``lateral``.
    approximations : tuple of ModeApproximation
    generator : str
        ``rq4-verify <version>``.
    """

    aircraft_name: str
    aircraft_title: str
    condition: FlightCondition
    trim: TrimPoint
    models: tuple[ExportedStateSpace, ...]
    approximations: tuple[ModeApproximation, ...]
    generator: str

    def model(self, name: str) -> ExportedStateSpace:
        """The model called ``name``; KeyError naming the ones there are."""
        for m in self.models:
            if m.name == name:
                return m
        raise KeyError(f"no model {name!r}; there are {', '.join(m.name for m in self.models)}")

    def to_dict(self) -> dict:
        trim = self.trim.to_dict()
        trim.pop("condition")
        return {"format": "rq4-verify linear model export", "schema": EXPORT_SCHEMA,
                "generator": self.generator, "aircraft": self.aircraft_name,
                "aircraft_title": self.aircraft_title, "condition": self.condition.to_dict(),
                "trim": trim, "conventions": dict(CONVENTIONS),
                "models": {m.name: m.to_dict() for m in self.models},
                "approximations": [_named_states(a.to_dict()) for a in self.approximations]}


def _named_states(d: dict) -> dict:
    """An approximation's dict with its states under the export's names (``alpha_rad``, ``q_rad_s``)."""
    return {**d, "states": [MODEL_NAME_OF.get(x, x) for x in d.get("states") or ()]}


def _generator() -> str:
    from importlib import metadata
    try:
        return f"rq4-verify {metadata.version('rq4-verify')}"
    except metadata.PackageNotFoundError:   # pragma: no cover - source tree without install
        return "rq4-verify (not installed)"


def build_export(aircraft: AircraftData, condition: FlightCondition,
                 extra_models: tuple[ExportedStateSpace, ...] = ()) -> ModelExport:
    """The three linear models at ``condition``'s analytic trim, with modes and approximations.

    The longitudinal models have the inputs elevator [rad] and throttle [-]. ``extra_models``
    are written after them (``rq4-verify export --aircraft jsbsim:NAME``: JSBSim's own
    linearization, ``jsbsim_fglinearization``, and its reduced rigid-body form).

    Raises
    ------
    TrimError
        No analytic level trim at ``condition``.
    """
    model: LinearModel = build_linear_model(aircraft, condition)
    lon = longitudinal_statespace(aircraft, model.trim, throttle=True)
    lon_h = longitudinal_statespace(aircraft, model.trim, altitude_coupled=True, throttle=True)
    models = (
        ExportedStateSpace.from_statespace("longitudinal", lon, model.modes),
        ExportedStateSpace.from_statespace("longitudinal_altitude", lon_h,
                                           identify_modes(lon_h, model.lateral)),
        ExportedStateSpace.from_statespace("lateral", model.lateral, model.modes),
        *extra_models,
    )
    return ModelExport(aircraft_name=aircraft.name, aircraft_title=aircraft.title,
                       condition=condition, trim=model.trim, models=models,
                       approximations=mode_approximations(model), generator=_generator())


# --- formats -------------------------------------------------------------------------
def _render_json(e: ModelExport) -> bytes:
    return (json_text(e.to_dict(), indent=1)).encode("utf-8")


# MATLAB: structs from dicts, cell arrays of char from object arrays, NaN for None
def _mat(obj):
    if obj is None:
        return np.nan
    if isinstance(obj, str):
        return mat_text(obj)
    if isinstance(obj, dict):
        return {str(k): _mat(v) for k, v in obj.items()}
    if isinstance(obj, np.ndarray):
        return obj
    if isinstance(obj, (list, tuple)):
        if obj and all(isinstance(v, str) for v in obj):
            return _cellstr(obj)
        if all(isinstance(v, (int, float, complex, np.number)) or v is None for v in obj):
            return np.array([np.nan if v is None else v for v in obj])
        cell = np.empty((len(obj),), dtype=object)
        for i, v in enumerate(obj):
            cell[i] = _mat(v)
        return cell
    if isinstance(obj, bool):
        return np.array(obj)
    return obj


def _cellstr(names) -> np.ndarray:
    cell = np.empty((len(names), 1), dtype=object)
    for i, n in enumerate(names):
        cell[i, 0] = mat_text(n)
    return cell


#: Shared with the other .mat writer, ``rq4-verify export --run`` (:mod:`rq4verify.compare.report.run_export`).
mat_value, mat_cellstr, generator_name = _mat, _cellstr, _generator


def _mat_model(m: ExportedStateSpace) -> dict:
    return {"A": m.A, "B": m.B, "C": m.C, "D": m.D, "Name": mat_text(m.name), "Description": mat_text(m.description),
            "StateName": _cellstr(m.states), "StateUnit": _cellstr(m.state_units),
            "InputName": _cellstr(m.inputs), "InputUnit": _cellstr(m.input_units),
            "OutputName": _cellstr(m.outputs), "OutputUnit": _cellstr(m.output_units),
            "modes": _mat(_modes_with_complex(m.modes))}


def _modes_with_complex(modes: Modes) -> dict:
    out = {}
    for name, mode in modes.items():
        d = mode.to_dict()
        d["eigenvalue"] = complex(mode.eigenvalue)
        out[name] = d
    return out


def _render_mat(e: ModelExport) -> bytes:
    from scipy.io import savemat
    d = e.to_dict()
    approximations = {}
    for a in e.approximations:
        ad = _named_states(a.to_dict())
        ad["eigenvalues"] = np.array(a.eigenvalues, dtype=complex)
        ad["approximate"]["eigenvalue"] = complex(a.approximate.eigenvalue)
        ad["full"]["eigenvalue"] = complex(a.full.eigenvalue)
        ad["A"] = np.zeros((0, 0)) if a.A is None else a.A
        if not a.states:
            ad["states"] = np.empty((0, 1), dtype=object)
        approximations[a.name] = _mat(ad)
    content = {
        "info": _mat({"format": d["format"], "schema": float(EXPORT_SCHEMA),
                      "generator": d["generator"], "aircraft": d["aircraft"],
                      "aircraft_title": d["aircraft_title"], "conventions": d["conventions"],
                      "models": [m.name for m in e.models],
                      "undefined": "NaN marks an undefined value (e.g. zeta of a real mode)"}),
        "condition": _mat(d["condition"]),
        "trim": _mat(d["trim"]),
        "approximations": approximations,
        **{m.name: _mat_model(m) for m in e.models},
    }
    buf = io.BytesIO()
    savemat(buf, content, oned_as="column", do_compression=False)
    return buf.getvalue()


def _render_py(e: ModelExport) -> bytes:
    d = _pyable(e.to_dict())
    models = d["models"]
    c = e.condition
    # data-file text inside the module's string literals: escaped (rq4verify._text.py_text)
    title = py_text(f"Linear models of {e.aircraft_title} ({e.aircraft_name}) at {c.altitude_m:g} m, "
                    f"{c.speed_kt:.6g} kt TAS")
    fmt = lambda obj: pprint.pformat(obj, width=100, sort_dicts=False)   # noqa: E731
    text = f'''"""{title}.

Exported by {e.generator} (export schema {EXPORT_SCHEMA}). States are perturbations from TRIM,
in SI units and radians; axes and signs in CONVENTIONS; None marks an undefined value (e.g.
zeta of a real mode). Rebuild the python-control models with::

    import this_module as m
    lon = m.longitudinal()             # control.StateSpace, states {", ".join(e.model("longitudinal").states)}
    lon_h = m.longitudinal_altitude()  # + h, with the ISA density gradient
    lat = m.lateral()                  # states {", ".join(e.model("lateral").states)}

or use the literal values directly: MODELS[name]["A"] (lists of floats, written with
repr, so bit-identical to the exported model), MODES, TRIM, CONDITION, APPROXIMATIONS.
"""

from math import inf, nan  # noqa: F401  (a time constant of a neutral root is inf)

SCHEMA = {EXPORT_SCHEMA}
GENERATOR = "{py_text(e.generator)}"
AIRCRAFT = "{py_text(e.aircraft_name)}"
AIRCRAFT_TITLE = "{py_text(e.aircraft_title)}"

CONVENTIONS = {fmt(d["conventions"])}

CONDITION = {fmt(d["condition"])}

TRIM = {fmt(d["trim"])}

MODELS = {fmt(models)}

MODES = {{name: model["modes"] for name, model in MODELS.items()}}

APPROXIMATIONS = {fmt({a["name"]: a for a in d["approximations"]})}


def statespace(name):
    """The python-control StateSpace of MODELS[name] (named states, inputs, outputs)."""
    import control as ct
    import numpy as np
    m = MODELS[name]
    return ct.ss(np.array(m["A"], dtype=float), np.array(m["B"], dtype=float),
                 np.array(m["C"], dtype=float), np.array(m["D"], dtype=float),
                 states=m["states"], inputs=m["inputs"], outputs=m["outputs"], name=name)


def longitudinal():
    """{_DESCRIPTIONS["longitudinal"]}."""
    return statespace("longitudinal")


def longitudinal_altitude():
    """{_DESCRIPTIONS["longitudinal_altitude"]}."""
    return statespace("longitudinal_altitude")


def lateral():
    """{_DESCRIPTIONS["lateral"]}."""
    return statespace("lateral")
'''
    return text.encode("utf-8")


def _pyable(obj):
    """Plain Python literals: numpy to lists/floats, complex kept (repr is a literal)."""
    if isinstance(obj, dict):
        return {str(k): _pyable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_pyable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _pyable(obj.tolist())
    if isinstance(obj, (complex, np.complexfloating)):
        return complex(obj)
    if isinstance(obj, (float, np.floating)):
        return float(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


_RENDERERS = {"json": _render_json, "mat": _render_mat, "py": _render_py}


def render(export: ModelExport, fmt: str) -> bytes:
    """The bytes of ``export`` in format ``fmt`` (``json``, ``mat`` or ``py``)."""
    try:
        return _RENDERERS[fmt](export)
    except KeyError:
        raise InputError(f"export format must be one of {', '.join(EXPORT_FORMATS)}, got '{fmt}'") from None


def write_export(export: ModelExport, path: str | Path, fmt: str | None = None) -> Path:
    """Write ``export`` to ``path`` atomically (temporary file + rename); format from the suffix.

    Raises
    ------
    InputError
        Unknown or contradictory format, ``path`` is a directory or cannot be written.
    """
    p = Path(path)
    fmt = format_from_path(p, fmt)
    return write_out_file(p, fmt, lambda: render(export, fmt), "model")


def write_out_file(path: Path, fmt: str, data, stem: str) -> Path:
    """``data()`` (bytes) written to the file ``--out path`` atomically (temporary file + rename);
    InputError if ``path`` is a directory (the message suggests ``<stem>.<fmt>`` in it) or cannot
    be written. Shared with ``export --run`` (:mod:`rq4verify.compare.report.run_export`)."""
    p = Path(path)
    if p.is_dir():
        raise InputError(f"--out '{p}' is a directory; give a file name (e.g. {p / (stem + '.' + fmt)})")
    payload = data()
    try:
        return atomic_write_bytes(p, payload)
    except OSError as exc:
        raise InputError(f"cannot write --out '{p}': {exc.strerror or exc}; choose a writable "
                         f"file") from None
