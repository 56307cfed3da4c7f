"""A JSBSim model of one's own, or of JSBSim's fleet, as the aircraft: resolve, load, configure, trim.

The option form (README, "Any JSBSim aircraft")::

    --aircraft jsbsim:NAME                      a model of the installed jsbsim package's fleet
    --aircraft jsbsim:NAME --jsbsim-root DIR    a model in a JSBSim root of one's own
                                                (DIR/aircraft/NAME/NAME.xml, as JSBSim lays it out)

:func:`resolve_model` turns it into a :class:`JsbsimModelSpec` (an unknown name gets the closest
names of that root); :func:`load_jsbsim_aircraft` loads it in a fresh ``FGFDMExec`` with its
sockets and output files disabled before loading (``disable_input()``/``disable_output()``: the
fleet's ``<input>`` and ``<output>`` elements would otherwise bind TCP/UDP ports and write CSV
files), JSBSim's log captured (:func:`rq4verify.nonlinear.fdm.recording_log`), and nothing written
anywhere: JSBSim only reads the root. :func:`trim_jsbsim` configures the model for level cruise
through its own controls and runs FGTrim's full trim (:class:`JsbsimTrim`).

Configuration for a level trim (each action is recorded in ``JsbsimTrim.configuration``):

* engines started and running: ``propulsion/set-running = -1`` (JSBSim's ``InitRunning`` of every
  engine); piston engines with both magnetos on (``propulsion/magneto_cmd = 3``), the starter off
  (``propulsion/starter_cmd = 0``) and the mixture at the engine's own best-power leaning for the
  altitude (``FGPiston::InitRunning``: 1.3 p/p_SL, at most 1); propellers at the maximum-rpm setting
  (``fcs/advance-cmd-norm[i] = 1``, the setting with the most thrust available) and unfeathered.
  After the trim every engine is checked running (JSBSim's running flag and positive thrust);
* gear and flaps up where they retract: ``gear/gear-cmd-norm = 0`` (``gear/gear-pos-norm = 0`` too
  when the gear is retractable but no FCS component moves it), ``fcs/flap-cmd-norm = 0``,
  speedbrake and spoilers 0;
* autopilot modes off: every writable property under ``ap/`` (or named ``*-ap-*``, ``*autopilot*``)
  whose name ends in ``hold``, ``-on``, ``_on``, ``-on-off``, ``engage`` or ``engaged`` and is not 0 at
  load is set to 0 (a hold mode drives the surfaces to a setpoint, which fights FGTrim and adds loops
  no bare-airframe linear model has). Stability augmentation (a yaw damper) is *not* switched off:
  it is measured as FCS feedback (:mod:`rq4verify.nonlinear.extract`).

Every property named in the configuration above is looked up before it is written: an absent one
is skipped (it is not part of that model), which the record says.
"""

from __future__ import annotations

import contextlib
import dataclasses
import difflib
import math
import os
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import jsbsim

from rq4verify._tempdirs import TempDir
from rq4verify.linear import units
from rq4verify.linear.errors import InputError, TrimError
from rq4verify.linear.flight_condition import FlightCondition

from .fdm import DEFAULT_DT_S, LogRecorder, recording_log
from .integration import VALIDATION_INTEGRATORS, IntegratorSet, apply_integrators
from .trim import TERRAIN_ELEVATION_M, TRIM_TOL_FT_S2, TRIM_TOL_RAD_S2

__all__ = ["JSBSIM_PREFIX", "ModelLoadError", "NoEngineError", "UndrivableModelError", "JsbsimModelSpec", "EngineInfo", "JsbsimAircraft", "JsbsimTrim",
           "InitFile", "InitFileInfo", "describe_initialization_files", "jsbsim_condition", "installed_root", "model_names", "is_jsbsim_aircraft", "resolve_model",
           "load_jsbsim_aircraft", "initialization_files", "condition_from_init_file",
           "trim_jsbsim", "jsbsim_version", "cruise_condition", "check_controls",
           "describe_initialization_files", "jsbsim_condition", "JsbsimTrimError", "CRUISE_LIFT_COEFFICIENTS"]

#: The prefix of ``--aircraft`` that selects a JSBSim model.
JSBSIM_PREFIX = "jsbsim:"


class ModelLoadError(InputError):
    """JSBSim does not load the model, or cannot evaluate it once loaded (its reason in one line)."""


class NoEngineError(InputError):
    """The model has no engine: FGTrim's throttle loop and FGLinearization need one."""


class UndrivableModelError(InputError):
    """A command FGTrim and FGLinearization drive is absent or moves nothing; ``prop`` names it
    (None where the message alone does)."""

    def __init__(self, message: str, prop: str | None = None):
        super().__init__(message)
        self.prop = prop

    def __reduce__(self):   # pickles back from a worker process
        return (type(self), (str(self), self.prop))


class JsbsimTrimError(TrimError):
    """FGTrim found no trim; ``cause`` says why in a few words (for counting failures alike).

    ``cause`` is, first that applies: ``engine not running`` (its running flag 0), ``throttle at
    its limit``, ``throttle at idle``, ``<command> at its limit``, ``engine running without
    thrust``, ``gear on the ground``, else FGTrim's own words (``udot doesn't appear to be
    trimmable``) or ``not converged``.
    """

    def __init__(self, message: str, cause: str):
        super().__init__(message)
        self.cause = cause

    def __reduce__(self):   # pickles back from a worker process
        return (type(self), (str(self), self.cause))


def jsbsim_version() -> str:
    """The installed JSBSim's version (e.g. ``"1.3.3"``)."""
    return str(getattr(jsbsim, "__version__", "unknown"))


def installed_root() -> Path:
    """The JSBSim root of the installed ``jsbsim`` package (its ``aircraft/`` holds the fleet)."""
    return Path(jsbsim.__file__).resolve().parent


def model_names(root: str | Path) -> list[str]:
    """Names of the models of a JSBSim root: ``aircraft/NAME/NAME.xml`` present, sorted."""
    folder = Path(root) / "aircraft"
    if not folder.is_dir():
        return []
    return sorted(p.name for p in folder.iterdir() if (p / f"{p.name}.xml").is_file())


def is_jsbsim_aircraft(text) -> bool:
    """Whether an ``--aircraft`` value names a JSBSim model (``jsbsim:NAME``)."""
    return isinstance(text, str) and text.startswith(JSBSIM_PREFIX)


@dataclass(frozen=True)
class JsbsimModelSpec:
    """Which JSBSim model: its name and the JSBSim root it lives in.

    Attributes
    ----------
    name : str
        The model's folder and file name (``aircraft/NAME/NAME.xml``).
    root_dir : str
        The JSBSim root directory (absolute).
    installed : bool
        The root is the installed jsbsim package's (its fleet).
    """

    name: str
    root_dir: str
    installed: bool

    @property
    def label(self) -> str:
        """How the option names it: ``jsbsim:NAME`` (+ the root when it is one's own)."""
        return f"{JSBSIM_PREFIX}{self.name}" + ("" if self.installed else f" (root {self.root_dir})")

    @property
    def aircraft_dir(self) -> Path:
        return Path(self.root_dir) / "aircraft" / self.name

    @property
    def xml_path(self) -> Path:
        return self.aircraft_dir / f"{self.name}.xml"

    def to_dict(self) -> dict:
        return {"name": self.name, "root_dir": self.root_dir, "installed": self.installed,
                "label": self.label, "jsbsim_version": jsbsim_version()}


def resolve_model(text: str, jsbsim_root: str | Path | None = None) -> JsbsimModelSpec:
    """The model an ``--aircraft jsbsim:NAME`` (and ``--jsbsim-root DIR``) names.

    Raises
    ------
    InputError
        No name; the root is not a directory; no ``aircraft/NAME/NAME.xml`` in it (the message
        lists the closest names of that root, or says it has no models).
    """
    name = text[len(JSBSIM_PREFIX):] if is_jsbsim_aircraft(text) else str(text)
    name = name.strip()
    if not name or "/" in name or "\\" in name or name in (".", ".."):
        raise InputError(f"--aircraft {text!r}: give a model name after 'jsbsim:' (e.g. jsbsim:737); "
                         f"a model of one's own: --aircraft jsbsim:NAME --jsbsim-root DIR")
    installed = jsbsim_root is None
    root = installed_root() if installed else Path(jsbsim_root).expanduser()
    if not installed and not root.is_dir():
        raise InputError(f"--jsbsim-root '{root}' is not a directory; give a JSBSim root (the folder "
                         f"that holds aircraft/NAME/NAME.xml)")
    root = root.resolve()
    spec = JsbsimModelSpec(name=name, root_dir=str(root), installed=installed)
    if spec.xml_path.is_file():
        return spec
    known = model_names(root)
    where = "the installed jsbsim package" if installed else f"the JSBSim root '{root}'"
    if not known:
        raise InputError(f"no JSBSim model '{name}' in {where}: it has no aircraft/NAME/NAME.xml at "
                         f"all (is it a JSBSim root?)")
    by_lower = {k.lower(): k for k in known}
    close = difflib.get_close_matches(name.lower(), list(by_lower), n=5, cutoff=0.4)
    hint = (f"closest: {', '.join(by_lower[c] for c in close)}" if close
            else f"models there: {', '.join(known[:12])}{' ...' if len(known) > 12 else ''}")
    raise InputError(f"no JSBSim model '{name}' in {where} (no aircraft/{name}/{name}.xml); {hint}")


@dataclass(frozen=True)
class EngineInfo:
    """One engine of the model: its JSBSim type and its thruster's.

    ``kind``: ``turbine``, ``turboprop``, ``piston``, ``rocket``, ``electric`` (recognized by the
    properties each FGEngine subclass binds: n2, itt-c, map-inhg, isp; electric binds none of
    them); ``thruster``: ``propeller``, ``rotor`` (their rpm properties) or ``no rotor`` (a
    nozzle or JSBSim's direct thruster).
    """

    index: int
    kind: str
    thruster: str

    def prefix(self) -> str:
        return f"propulsion/engine[{self.index}]"

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def _engines(fdm: jsbsim.FGFDMExec) -> tuple[EngineInfo, ...]:
    pm = fdm.get_property_manager()
    out = []
    for i in range(fdm.get_propulsion().get_num_engines()):
        has = lambda leaf: pm.hasNode(f"propulsion/engine[{i}]/{leaf}")   # noqa: E731
        kind = ("turboprop" if has("itt-c") else "turbine" if has("n2") else
                "piston" if has("map-inhg") else "rocket" if has("isp") else "electric")
        thruster = ("propeller" if has("propeller-rpm") else "rotor" if has("rotor-rpm")
                    else "no rotor")
        out.append(EngineInfo(i, kind, thruster))
    return tuple(out)


class JsbsimAircraft:
    """A JSBSim model loaded in its own FGFDMExec (sockets and output disabled, log captured).

    Attributes
    ----------
    spec : JsbsimModelSpec
    fdm : jsbsim.FGFDMExec
    engines : tuple of EngineInfo
    log : LogRecorder
        JSBSim's messages while loading.
    dt_s : float
        Integration step [s].
    integrators : IntegratorSet
    title : str
        The model's ``<fdm_config name=...>`` (its own name for itself).
    """

    def __init__(self, spec: JsbsimModelSpec, fdm: jsbsim.FGFDMExec, log: LogRecorder, dt_s: float,
                 integrators: IntegratorSet, output_dir: TempDir | None = None):
        self.spec = spec
        self.output_dir = output_dir
        self.fdm = fdm
        self.log = log
        self.dt_s = dt_s
        self.integrators = integrators
        self.engines = _engines(fdm)
        self.title = _model_title(spec)
        self.name = spec.name
        #: Properties the model reads that JSBSim does not define, defined as 0 at load.
        self.created_properties: tuple[str, ...] = ()

    @contextlib.contextmanager
    def logged(self):
        """Route JSBSim's log into :attr:`log` while inside (it prints to the terminal otherwise)."""
        with recording_log() as rec:
            try:
                yield rec
            finally:
                self.log.records.extend(rec.records)

    def has(self, prop: str) -> bool:
        return self.fdm.get_property_manager().hasNode(prop)

    def node(self, prop: str):
        return self.fdm.get_property_manager().get_node(prop, False)

    def close(self) -> None:
        """Remove the temporary folder JSBSim's (disabled) output files were pointed at (idempotent)."""
        if self.output_dir is not None:
            self.output_dir.cleanup()

    def __enter__(self) -> "JsbsimAircraft":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _model_title(spec: JsbsimModelSpec) -> str:
    try:
        return ET.parse(spec.xml_path).getroot().get("name") or spec.name
    except (ET.ParseError, OSError):
        return spec.name


def _one_line_reason(log: LogRecorder) -> str:
    texts = [" ".join(t.split()) for t in log.warnings()]
    if not texts:
        texts = [" ".join(t.split()) for _, t in log.records if t.strip()][-3:]
    text = " | ".join(t for t in texts if t) or "JSBSim gave no reason"
    return text if len(text) <= 600 else text[:597] + "..."


_MISSING = re.compile(r"property (\S+) does not exist")
#: How many absent properties :func:`_define_missing_properties` defines before giving up.
MAX_MISSING_PROPERTIES = 50


def _define_missing_properties(fdm: jsbsim.FGFDMExec, spec: JsbsimModelSpec) -> tuple[str, ...]:
    """Define (as 0) the properties a model reads that neither it nor JSBSim defines.

    Fleet models written for FlightGear read FlightGear's own properties (``/sim/...``,
    ``/controls/...``; the dr1, fokker100, f104 ...); JSBSim alone stops at the first evaluation
    with "The property X does not exist". FlightGear's value at rest is 0 for these switches and
    positions, so each is defined as 0 and the first evaluation repeated. Returns their names.

    Raises
    ------
    InputError
        Another JSBSim error at the first evaluation (its text in one line).
    """
    created = []
    for _ in range(MAX_MISSING_PROPERTIES):
        try:
            fdm.run_ic()
            return tuple(created)
        except (jsbsim.BaseError, RuntimeError) as exc:
            m = _MISSING.search(str(exc))
            if m is None:
                raise ModelLoadError(f"JSBSim cannot evaluate {spec.label}: {' '.join(str(exc).split())}") from None
            name = m.group(1)
            fdm[name] = 0.0
            created.append(name)
    raise ModelLoadError(f"{spec.label} reads more than {MAX_MISSING_PROPERTIES} properties that JSBSim "
                     f"does not define (the first: {', '.join(created[:5])})")


def load_jsbsim_aircraft(spec: JsbsimModelSpec, dt_s: float = DEFAULT_DT_S,
                         integrators: IntegratorSet = VALIDATION_INTEGRATORS) -> JsbsimAircraft:
    """Load ``spec`` in a fresh FGFDMExec (see the module docstring).

    Raises
    ------
    InputError
        JSBSim does not load the model (its reason in one line), or it has no engine (FGTrim's
        throttle loop and FGLinearization need one).
    """
    out = TempDir(f"jsbsim-output-{spec.name}")
    with recording_log() as rec:
        fdm = jsbsim.FGFDMExec(spec.root_dir)
        fdm.set_debug_level(0)
        fdm.disable_output()       # before loading: <output> would write files
        fdm.disable_input()        # and <input> would bind sockets (at run_ic)
        # a disabled <output> file is still created when run_ic initializes the output (JSBSim
        # 1.3.3, FGOutputFile::InitModel): pointed at a temporary folder, never the root
        fdm.set_output_path(str(out.path))
        fdm.set_dt(dt_s)
        try:
            ok = fdm.load_model(spec.name)
        except (jsbsim.BaseError, RuntimeError) as exc:
            ok = False
            rec.records.append((int(jsbsim.LogLevel.ERROR), str(exc)))
    if not ok:
        out.cleanup()
        raise ModelLoadError(f"JSBSim could not load {spec.label}: {_one_line_reason(rec)}")
    apply_integrators(fdm, integrators)
    fdm.set_dt(dt_s)
    model = JsbsimAircraft(spec, fdm, rec, dt_s, integrators, out)
    try:
        with model.logged():
            model.created_properties = _define_missing_properties(fdm, spec)
    except BaseException:
        model.close()
        raise
    if not model.engines:
        model.close()
        raise NoEngineError(f"{spec.label} has no engine: FGTrim's throttle loop and FGLinearization "
                         f"need one (gliders and unpowered bodies are not supported)")
    return model


# --- initialization files --------------------------------------------------------------------
#: An initialization file is airborne only if level flight at its speed needs C_L below this
#: (no wing flies above C_L ~ 2.5, a flapped airliner's maximum): a file that puts a slow
#: aircraft a metre above the runway is a ground initialization.
MAX_FLYING_CL = 2.5


class InitFileError(InputError):
    """An initialization file that gives no free-flight condition; ``reason`` says why, briefly."""

    def __init__(self, message: str, reason: str):
        super().__init__(message)
        self.reason = reason


@dataclass(frozen=True)
class InitFile:
    """A model's own initialization file (``aircraft/NAME/*.xml`` with an ``<initialize>`` root)."""

    name: str
    path: str

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def initialization_files(spec: JsbsimModelSpec) -> tuple[InitFile, ...]:
    """The initialization files of the model's folder, by name (without ``.xml``), sorted."""
    out = []
    for p in sorted(spec.aircraft_dir.glob("*.xml")):
        try:
            root = ET.parse(p).getroot()
        except (ET.ParseError, OSError):
            continue
        if root.tag == "initialize":
            out.append(InitFile(p.stem, str(p)))
    return tuple(out)


def condition_from_init_file(model: JsbsimAircraft, init_name: str) -> FlightCondition:
    """The level-flight condition (geometric altitude, true airspeed) of an initialization file.

    JSBSim's own ``FGInitialCondition`` reads the file (any of its speed and altitude forms); its
    altitude above sea level and true airspeed become the condition (named after the file); attitude,
    flight path and turn in the file are not used (the trim is level and wings-level).

    Raises
    ------
    InputError
        Unknown name (the message lists the model's files), a file JSBSim cannot read, or a ground
        initialization: with the file's state a gear contact touches the ground (or the file
        starts below 1 m above it), which a free-flight trim cannot use.
    """
    files = {f.name: f for f in initialization_files(model.spec)}
    if init_name not in files:
        known = ", ".join(files) or "none"
        raise InputError(f"{model.spec.label} has no initialization file '{init_name}' (its files: "
                         f"{known})")
    fdm = model.fdm
    with recording_log() as rec:
        try:
            ok = fdm.load_ic(files[init_name].path, False)
        except (jsbsim.BaseError, RuntimeError) as exc:
            ok = False
            rec.records.append((int(jsbsim.LogLevel.ERROR), str(exc)))
        if ok:
            fdm["gear/gear-cmd-norm"] = 1.0 if model.has("gear/gear-cmd-norm") else 0.0
            fdm.run_ic()
    if not ok:
        raise InputError(f"JSBSim could not read initialization file '{init_name}' of "
                         f"{model.spec.label}: {_one_line_reason(rec)}")
    h_agl_m = fdm["position/h-agl-ft"] * units.M_PER_FT
    wow = _on_ground(model)
    h_m = fdm["position/h-sl-ft"] * units.M_PER_FT
    v_kt = fdm["velocities/vt-fps"] * units.M_PER_FT * units.KT_PER_MPS
    qS = fdm["aero/qbar-psf"] * fdm["metrics/Sw-sqft"]
    cl_needed = fdm["inertia/weight-lbs"] / qS if qS > 0.0 else math.inf
    if wow or h_agl_m < 1.0 or not cl_needed <= MAX_FLYING_CL:
        reason = (f"a ground initialization ({h_agl_m:.1f} m above the terrain, {v_kt:.1f} kt"
                  f"{', gear on the ground' if wow else ''}"
                  f"{f', level flight would need C_L = {cl_needed:.3g}' if cl_needed > MAX_FLYING_CL else ''})")
        raise InitFileError(f"initialization file '{init_name}' of {model.spec.label} is {reason}: a "
                            f"level trim needs free flight; use an airborne file or "
                            f"--altitude-m/--speed-kt", reason)
    return FlightCondition.from_isa(h_m, v_kt, name=init_name)


@dataclass(frozen=True)
class InitFileInfo:
    """What an initialization file gives: a free-flight condition, or why it cannot."""

    name: str
    airborne: bool
    altitude_m: float | None
    speed_kt: float | None
    reason: str = ""

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    def describe(self) -> str:
        if self.airborne:
            return f"{self.name} ({self.altitude_m:.0f} m, {self.speed_kt:.1f} kt TAS)"
        return f"{self.name} (not usable: {self.reason})"


def describe_initialization_files(spec: JsbsimModelSpec) -> tuple[InitFileInfo, ...]:
    """Every initialization file of the model, each read by JSBSim in a model of its own."""
    out = []
    for f in initialization_files(spec):
        try:
            with load_jsbsim_aircraft(spec) as probe:
                c = condition_from_init_file(probe, f.name)
            out.append(InitFileInfo(f.name, True, c.altitude_m, c.speed_kt))
        except InputError as exc:
            out.append(InitFileInfo(f.name, False, None, None, getattr(exc, "reason", str(exc))))
    return tuple(out)


def jsbsim_condition(spec: JsbsimModelSpec, init_name: str | None) -> tuple[FlightCondition, str]:
    """The condition of an initialization file (``None``: the model's first airborne one), read in
    a model of its own (an initialization file also sets JSBSim's engine-running flags, which a
    later ``run_ic`` would act on). Returns the condition and where it came from.

    Raises
    ------
    InputError
        Unknown or unusable file (the message lists the model's files and what each gives).
    """
    if init_name is not None:
        if init_name not in {f.name for f in initialization_files(spec)}:
            listed = "; ".join(f.describe() for f in describe_initialization_files(spec)) or "none"
            raise InputError(f"{spec.label} has no initialization file '{init_name}' (--condition); "
                             f"its files: {listed}")
        with load_jsbsim_aircraft(spec) as probe:
            return condition_from_init_file(probe, init_name), f"initialization file {init_name}"
    files = describe_initialization_files(spec)
    airborne = [f for f in files if f.airborne]
    if not airborne:
        listed = "; ".join(f.describe() for f in files) or "none"
        raise InputError(f"{spec.label} has no airborne initialization file (its files: {listed}); "
                         f"give --altitude-m and --speed-kt")
    f = airborne[0]
    return (FlightCondition.from_isa(f.altitude_m, f.speed_kt, name=f.name),
            f"initialization file {f.name} (the model's first airborne one)")


# --- configuration and trim ------------------------------------------------------------------
#: Autopilot properties: under ap/, or with -ap- / autopilot in the name ...
_AP_NAME = re.compile(r"(^ap/|[-_/]ap[-_]|autopilot)")
#: ... that engage a mode (their last element).
_AP_SWITCH = re.compile(r"(hold|[-_]on|on-off|engage|engaged)$")


def _autopilot_switches(fdm: jsbsim.FGFDMExec) -> list[str]:
    out = []
    for line in fdm.query_property_catalog("").splitlines():
        prop, _, access = line.strip().partition(" ")
        if "W" not in access or "R" not in access:
            continue
        if _AP_NAME.search(prop) and _AP_SWITCH.search(prop.rsplit("/", 1)[-1]):
            out.append(prop)
    return out


def _set(model: JsbsimAircraft, prop: str, value: float, record: list[str], why: str = "") -> None:
    if model.has(prop):
        model.fdm[prop] = value
        record.append(f"{prop} = {value:g}{f' ({why})' if why else ''}")


def _configure(model: JsbsimAircraft, condition: FlightCondition, record: list[str]) -> None:
    """Gear and flaps up, autopilot modes off, engine controls for running (module docstring)."""
    fdm = model.fdm
    _set(model, "gear/gear-cmd-norm", 0.0, record, "gear up")
    for p in ("fcs/flap-cmd-norm", "fcs/speedbrake-cmd-norm", "fcs/spoiler-cmd-norm"):
        _set(model, p, 0.0, record)
    for p in _autopilot_switches(fdm):
        if fdm[p] != 0.0:
            v = fdm[p]
            fdm[p] = 0.0
            record.append(f"{p} = 0 (autopilot mode off; was {v:g})")
    pistons = [e for e in model.engines if e.kind == "piston"]
    if pistons:
        _set(model, "propulsion/magneto_cmd", 3.0, record, "both magnetos")
        _set(model, "propulsion/starter_cmd", 0.0, record, "starter off")
    for e in model.engines:
        if e.thruster == "propeller":
            _set(model, f"fcs/advance-cmd-norm[{e.index}]", 1.0, record, "maximum rpm")
            _set(model, f"fcs/feather-cmd-norm[{e.index}]", 0.0, record)


def _set_mixtures(model: JsbsimAircraft, condition: FlightCondition, record: list[str]) -> None:
    p_ratio = units.isa(condition.altitude_m)[1] / units.isa(0.0)[1]
    for e in model.engines:
        if e.kind == "piston":
            _set(model, f"fcs/mixture-cmd-norm[{e.index}]", min(1.0, 1.3 * p_ratio), record,
                 "best-power leaning 1.3 p/p_SL, as FGPiston::InitRunning")


@dataclass(frozen=True)
class EngineState:
    """One engine at the trim: running flag, thrust [N], throttle command and position [-]."""

    index: int
    kind: str
    thruster: str
    running: bool
    thrust_N: float
    throttle_cmd: float
    throttle_pos: float
    rpm: float | None

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def _engine_states(model: JsbsimAircraft) -> tuple[EngineState, ...]:
    fdm = model.fdm
    out = []
    for e in model.engines:
        p = e.prefix()
        rpm = None
        for leaf in ("propeller-rpm", "rotor-rpm", "engine-rpm"):
            if model.has(f"{p}/{leaf}"):
                rpm = fdm[f"{p}/{leaf}"]
                break
        # FGElectric keeps no running flag (it always gives its power): positive thrust is running
        flag = bool(fdm[f"{p}/set-running"]) or e.kind == "electric"
        out.append(EngineState(e.index, e.kind, e.thruster, flag,
                               fdm[f"{p}/thrust-lbs"] / units.LBF_PER_N,
                               fdm[f"fcs/throttle-cmd-norm[{e.index}]"],
                               fdm[f"fcs/throttle-pos-norm[{e.index}]"], rpm))
    return tuple(out)


#: The commands FGTrim's full trim moves (FGTrim.cpp), with their limits.
TRIM_CONTROLS = ("fcs/throttle-cmd-norm", "fcs/pitch-trim-cmd-norm", "fcs/aileron-cmd-norm",
                 "fcs/rudder-cmd-norm")
_ACCEL = (("udot", "accelerations/udot-ft_sec2", TRIM_TOL_FT_S2),
          ("vdot", "accelerations/vdot-ft_sec2", TRIM_TOL_FT_S2),
          ("wdot", "accelerations/wdot-ft_sec2", TRIM_TOL_FT_S2),
          ("pdot", "accelerations/pdot-rad_sec2", TRIM_TOL_RAD_S2),
          ("qdot", "accelerations/qdot-rad_sec2", TRIM_TOL_RAD_S2),
          ("rdot", "accelerations/rdot-rad_sec2", TRIM_TOL_RAD_S2))


@dataclass(frozen=True)
class JsbsimTrim:
    """A JSBSim model trimmed by FGTrim (full trim) in level flight (SI, rad).

    Attributes
    ----------
    condition : FlightCondition
        The requested condition (geometric altitude, TAS); ``gravity_mps2`` is G0 as asked.
    alpha_rad, beta_rad, theta_rad, phi_rad : float
    speed_mps, altitude_m, mach : float
    density_kg_m3, gravity_mps2 : float
        JSBSim's air density and gravitation at the trim.
    specific_force_mps2 : float
        |aerodynamic + propulsive force| / m at the trim [m/s^2]: the effective gravity level flight
        balances on JSBSim's rotating Earth (gravitation less the centrifugal term).
    commands : dict
        The trim controls FGTrim moved (:data:`TRIM_CONTROLS`) and their values [-].
    positions : dict
        Every ``fcs/*-pos-rad`` at the trim [rad].
    engines : tuple of EngineState
    residuals : dict
        udot, vdot, wdot [m/s^2], pdot, qdot, rdot [rad/s^2] after the trim.
    configuration : tuple of str
        What was set before the trim (module docstring).
    """

    condition: FlightCondition
    alpha_rad: float
    beta_rad: float
    theta_rad: float
    phi_rad: float
    speed_mps: float
    altitude_m: float
    mach: float
    density_kg_m3: float
    gravity_mps2: float
    specific_force_mps2: float
    commands: dict
    positions: dict
    engines: tuple
    residuals: dict
    configuration: tuple
    model: str = ""

    @property
    def thrust_N(self) -> float:
        return sum(e.thrust_N for e in self.engines)

    @property
    def throttle(self) -> float:
        """Engine 0's throttle command [-] (FGTrim moves every engine's together)."""
        return self.commands.get("fcs/throttle-cmd-norm[0]", float("nan"))

    @property
    def alpha_deg(self) -> float:
        return math.degrees(self.alpha_rad)

    def effective_condition(self) -> FlightCondition:
        """The condition at JSBSim's trim: its density and the specific force as gravity."""
        c = self.condition
        return FlightCondition.from_isa(self.altitude_m, self.speed_mps * units.KT_PER_MPS,
                                        density_kg_m3=self.density_kg_m3, name=c.name,
                                        gravity_mps2=self.specific_force_mps2)

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["condition"] = self.condition.to_dict()
        d["engines"] = [e.to_dict() for e in self.engines]
        d["thrust_N"] = self.thrust_N
        d["alpha_deg"] = self.alpha_deg
        d["theta_deg"] = math.degrees(self.theta_rad)
        return d


def _where(c: FlightCondition) -> str:
    name = f"'{c.name}' " if c.name != "custom" else ""
    return f"{name}({c.altitude_m:.0f} m, {c.speed_kt:.1f} kt TAS)"


def set_level_ic(fdm: jsbsim.FGFDMExec, condition: FlightCondition,
                 terrain_elevation_m: float = TERRAIN_ELEVATION_M) -> None:
    """Level, wings-level flight heading north over the equator at the condition (then run_ic)."""
    fdm["ic/terrain-elevation-ft"] = terrain_elevation_m * units.FT_PER_M
    for p, v in (("ic/lat-geod-rad", 0.0), ("ic/long-gc-rad", 0.0), ("ic/psi-true-rad", 0.0),
                 ("ic/phi-rad", 0.0), ("ic/beta-rad", 0.0), ("ic/p-rad_sec", 0.0),
                 ("ic/q-rad_sec", 0.0), ("ic/r-rad_sec", 0.0)):
        fdm[p] = v
    fdm["ic/h-sl-ft"] = condition.altitude_m * units.FT_PER_M
    fdm["ic/gamma-rad"] = 0.0
    fdm["ic/vt-fps"] = condition.speed_mps * units.FT_PER_M   # set last: TAS is held
    fdm.run_ic()


def _diagnose(model: JsbsimAircraft) -> tuple[list[str], str]:
    """Why a trim failed, as far as the state says: controls at their limit, engines not
    running; and the first of them in a few words (:attr:`JsbsimTrimError.cause`, "" if none)."""
    fdm = model.fdm
    out, causes, late = [], [], []
    for e in _engine_states(model):
        if not e.running:
            out.append(f"engine {e.index} ({e.kind}) not running (running flag 0, thrust {e.thrust_N:.0f} N)")
            causes.append("engine not running")
        elif not e.thrust_N > 0.0:
            out.append(f"engine {e.index} ({e.kind}) running without thrust (running flag 1, thrust "
                       f"{e.thrust_N:.0f} N)")
            late.append("engine running without thrust")
    thr = [fdm[f"fcs/throttle-cmd-norm[{e.index}]"] for e in model.engines]
    if max(thr) >= 0.999:
        out.append(f"throttle at its limit ({max(thr):.3f}: not enough thrust)")
        causes.append("throttle at its limit")
    elif min(thr) <= 0.001:
        out.append(f"throttle at idle ({min(thr):.3f}: too much thrust, or drag too low)")
        causes.append("throttle at idle")
    for p in TRIM_CONTROLS[1:]:
        if model.has(p) and abs(fdm[p]) >= 0.999:
            out.append(f"{p} at its limit ({fdm[p]:+.3f})")
            causes.append(f"{p} at its limit")
    causes += late      # no thrust at a throttle within its range: after the limits that explain it
    return out, causes[0] if causes else ""


#: FGTrim's own words for an axis it cannot trim (``src/initialization/FGTrim.cpp``).
_NOT_TRIMMABLE = re.compile(r"(\w+ doesn't appear to be trimmable)")


def trim_jsbsim(model: JsbsimAircraft, condition: FlightCondition,
                terrain_elevation_m: float = TERRAIN_ELEVATION_M) -> JsbsimTrim:
    """Configure ``model`` for level cruise and trim it (see :func:`_trim_jsbsim`); JSBSim's log
    goes into ``model.log``."""
    with model.logged():
        return _trim_jsbsim(model, condition, terrain_elevation_m)


def _trim_jsbsim(model: JsbsimAircraft, condition: FlightCondition,
                 terrain_elevation_m: float = TERRAIN_ELEVATION_M) -> JsbsimTrim:
    """Configure ``model`` for level cruise through its own controls and trim it (FGTrim mode 1).

    Raises
    ------
    InputError
        JSBSim's ISA is the only atmosphere: a non-ISA density is refused.
    TrimError
        FGTrim fails (its message, the residual accelerations, controls at their limits, engines
        not running), or it converges with an engine not running or a gear contact on the ground.
    """
    if not condition.density_is_isa:
        raise InputError(f"JSBSim uses ISA density; {_where(condition)} asks for "
                         f"{condition.density_kg_m3} kg/m^3 (drop --density-kg-m3)")
    fdm = model.fdm
    record: list[str] = [f"{p} = 0 (read by the model, defined by FlightGear, not by JSBSim)"
                         for p in model.created_properties]
    _configure(model, condition, record)
    for e in model.engines:
        fdm[f"fcs/throttle-cmd-norm[{e.index}]"] = 0.5
    for p in TRIM_CONTROLS[1:]:
        if model.has(p):
            fdm[p] = 0.0
    for p in ("fcs/elevator-cmd-norm", "fcs/roll-trim-cmd-norm", "fcs/yaw-trim-cmd-norm"):
        if model.has(p):
            fdm[p] = 0.0
    set_level_ic(fdm, condition, terrain_elevation_m)
    fdm["propulsion/set-running"] = -1
    record.append("propulsion/set-running = -1 (every engine started: InitRunning)")
    _set_mixtures(model, condition, record)
    for e in model.engines:                       # InitRunning leaves full throttle
        fdm[f"fcs/throttle-cmd-norm[{e.index}]"] = 0.5
    _crank(model, record)
    set_level_ic(fdm, condition, terrain_elevation_m)
    _gear_up(model, record)
    check_controls(model)
    where = _where(condition)
    try:
        with recording_log() as log:
            fdm.do_trim(1)
    except jsbsim.TrimFailureError as exc:
        said = "; ".join(" ".join(t.split()) for _, t in log.records if t.strip())
        bad = [f"{n} = {fdm[p]:.3g}" for n, p, tol in _ACCEL if not abs(fdm[p]) <= tol]
        why, cause = _diagnose(model)
        fgtrim = _NOT_TRIMMABLE.search(said)
        raise JsbsimTrimError(f"JSBSim FGTrim failed for {model.spec.label} at {where} ({exc}"
                              f"{'; ' + said if said else ''}): not converged: "
                              f"{', '.join(bad) or 'no residual above tolerance'}"
                              f"{'; ' + '; '.join(why) if why else ''} (alpha {fdm['aero/alpha-deg']:.2f} "
                              f"deg, throttle {fdm['fcs/throttle-cmd-norm']:.3f})",
                              cause or (fgtrim.group(1) if fgtrim else "not converged")) from None
    fdm.set_dt(model.dt_s)
    not_running = [e for e in _engine_states(model) if not e.running or not e.thrust_N > 0.0]
    if not_running:
        raise JsbsimTrimError(f"FGTrim converged for {model.spec.label} at {where} with engine(s) "
                              f"{', '.join(str(e.index) for e in not_running)} not running "
                              f"({'; '.join(_diagnose(model)[0])})", _diagnose(model)[1] or "engine not running")
    wow = _on_ground(model)
    if wow:
        raise JsbsimTrimError(f"no free-flight trim for {model.spec.label} at {where}: gear unit(s) "
                              f"{wow} on the ground", "gear on the ground")
    return read_jsbsim_trim(model, condition, tuple(record))


#: The commands FGTrim and FGLinearization drive, each checked to move something (check_controls).
DRIVEN_COMMANDS = ("fcs/pitch-trim-cmd-norm", "fcs/elevator-cmd-norm", "fcs/aileron-cmd-norm",
                   "fcs/rudder-cmd-norm")


def check_controls(model: JsbsimAircraft) -> None:
    """Every command FGTrim moves must move a surface, and the throttle the engines.

    With the trim status set (actuators act at once), each command of :data:`DRIVEN_COMMANDS` is
    stepped by 0.01 and some ``fcs/`` position (``*-pos-rad``, ``-pos-deg``, ``-pos-norm`` or an
    aerodynamic input of the model's own) must change; the throttle commands must change the thrust.

    Raises
    ------
    InputError
        Naming the property that drives nothing (or that the model lacks).
    """
    fdm = model.fdm
    watched = [line.strip().split(" ")[0] for line in fdm.query_property_catalog("fcs/").splitlines()]
    watched = [p for p in watched if p.startswith("fcs/") and "-pos" in p]

    def snapshot():
        fdm.set_trim_status(True)
        try:
            fdm.run_ic()
        finally:
            fdm.set_trim_status(False)
        return [fdm[p] for p in watched]
    for cmd in DRIVEN_COMMANDS:
        if not model.has(cmd):
            raise UndrivableModelError(f"{model.spec.label} cannot be driven: it has no '{cmd}' (FGTrim and "
                                  f"FGLinearization drive that property)", cmd)
        v0 = fdm[cmd]
        base = snapshot()
        fdm[cmd] = v0 + 0.01 if v0 < 0.99 else v0 - 0.01
        moved = snapshot()
        fdm[cmd] = v0
        snapshot()
        if base == moved:
            raise UndrivableModelError(f"{model.spec.label} cannot be driven: '{cmd}' moves no FCS position "
                                  f"(fcs/*-pos-*) with the FCS at its initial state; its FCS does not "
                                  f"connect that command to a surface", cmd)
    for e in model.engines:
        cmd = f"fcs/throttle-cmd-norm[{e.index}]"
        if not model.has(cmd):
            raise UndrivableModelError(f"{model.spec.label} cannot be driven: it has no '{cmd}'", cmd)


#: Cruise altitude [m] by engine kind for :func:`cruise_condition`: where each kind usually
#: cruises (piston below 2 km, turboprop about 5 km, jets about 9 km).
CRUISE_ALTITUDE_M = {"piston": 1500.0, "electric": 1500.0, "turboprop": 5000.0, "turbine": 9000.0,
                     "rocket": 9000.0}
#: Lift coefficient of the cruise condition [-] and the largest Mach number it may need.
CRUISE_CL, CRUISE_MAX_MACH = 0.4, 0.8
#: The lift coefficients a cruise condition is tried at, in order, when the one before does not
#: trim (:func:`cruise_condition`; the fleet table, :mod:`rq4verify.compare.runs.fleet`):
#: 0.4 first (a typical cruise C_L, inside every model's linear lift range); then slower, 0.6
#: and 0.8 (the fleet's commonest failure at 0.4 is FGTrim's "udot doesn't appear to be
#: trimmable" on propeller aircraft: the drag at that speed exceeds the thrust; a slower trim
#: needs less thrust, and C_L 0.8 stays below a clean wing's C_L,max of about 1.2); last faster,
#: 0.3 (for models whose tables are built for high-speed flight). Measured on the installed
#: fleet: the DHC6 fails at 0.4 (171.5 kt at 5000 m: udot not trimmable) and trims at 0.6
#: (140 kt, throttle 0.89); the f104 trims only at 0.3.
CRUISE_LIFT_COEFFICIENTS = (CRUISE_CL, 0.6, 0.8, 0.3)


def cruise_condition(model: JsbsimAircraft, lift_coefficient: float = CRUISE_CL) -> FlightCondition:
    """A cruise condition derived from the model itself (for models without an airborne file).

    Altitude by the first engine's kind (:data:`CRUISE_ALTITUDE_M`); the true airspeed at which
    level flight needs C_L = ``lift_coefficient`` (default :data:`CRUISE_CL`, a typical cruise
    lift coefficient, well inside the linear lift range and above the drag bucket's low-speed
    side; :data:`CRUISE_LIFT_COEFFICIENTS` is the order the fleet table tries them in),
    V = sqrt(2 W / (rho S C_L)) with the weight and wing area JSBSim loaded, at most Mach
    :data:`CRUISE_MAX_MACH` (a higher need lowers the altitude in 1 km steps until it fits).
    The condition is named ``cruise`` (``cruise_cl0.6`` for a C_L other than the default).
    """
    if not 0.0 < lift_coefficient <= MAX_FLYING_CL:
        raise InputError(f"cruise lift coefficient {lift_coefficient!r}: give one in (0, {MAX_FLYING_CL}]")
    fdm = model.fdm
    W = fdm["inertia/weight-lbs"] / units.LBF_PER_N
    S = fdm["metrics/Sw-sqft"] / units.SQFT_PER_M2
    h = CRUISE_ALTITUDE_M.get(model.engines[0].kind if model.engines else "turbine", 9000.0)
    while True:
        rho = units.isa_density_kg_m3(h)
        V = math.sqrt(2.0 * W / (rho * S * lift_coefficient))
        if V <= CRUISE_MAX_MACH * units.isa_speed_of_sound_mps(h) or h <= 0.0:
            break
        h = max(0.0, h - 1000.0)
    name = "cruise" if lift_coefficient == CRUISE_CL else f"cruise_cl{lift_coefficient:g}"
    return FlightCondition.from_isa(h, min(V, CRUISE_MAX_MACH * units.isa_speed_of_sound_mps(h))
                                    * units.KT_PER_MPS, name=name)


#: Longest cranking with the starter [s of simulated time] for an engine InitRunning left stopped.
CRANK_TIME_S = 10.0


def _crank(model: JsbsimAircraft, record: list[str]) -> None:
    """Start with the starter every engine that JSBSim's InitRunning left stopped.

    Some piston models need their engine cranked (their own start logic keeps it stopped after
    InitRunning): the starter is engaged (``propulsion/starter_cmd = 1``) and the model flown from
    the initial condition until every engine runs (at most :data:`CRANK_TIME_S`), then the starter
    is released; the trim starts again from the initial condition.
    """
    fdm = model.fdm
    stopped = [e for e in _engine_states(model) if not e.running]
    if not stopped or not model.has("propulsion/starter_cmd"):
        return
    fdm["propulsion/starter_cmd"] = 1.0
    steps = int(round(CRANK_TIME_S / model.dt_s))
    t = 0.0
    for k in range(steps):
        fdm.run()
        if all(e.running for e in _engine_states(model)):
            t = (k + 1) * model.dt_s
            break
    fdm["propulsion/starter_cmd"] = 0.0
    running = [e.index for e in _engine_states(model) if e.running]
    record.append(f"starter engaged for {t:.2f} s: engine(s) {', '.join(str(e.index) for e in stopped)} "
                  f"stopped after InitRunning; running after cranking: {running or 'none'}")


def _on_ground(model: JsbsimAircraft) -> list[int]:
    """Indices of the gear contacts that touch the ground (weight on wheels)."""
    fdm = model.fdm
    return [i for i in range(int(fdm["gear/num-units"]))
            if model.has(f"gear/unit[{i}]/WOW") and fdm[f"gear/unit[{i}]/WOW"]]


def _gear_up(model: JsbsimAircraft, record: list[str]) -> None:
    """``gear/gear-pos-norm = 0`` when a retractable gear is down and no FCS component moves it."""
    fdm = model.fdm
    if not model.has("gear/gear-pos-norm") or fdm["gear/gear-pos-norm"] == 0.0:
        return
    fdm.set_trim_status(True)     # a gear actuator acts at once while the trim status is set
    fdm.run_ic()
    fdm.set_trim_status(False)
    if fdm["gear/gear-pos-norm"] != 0.0 and _retractable(model):
        fdm["gear/gear-pos-norm"] = 0.0
        record.append("gear/gear-pos-norm = 0 (retractable gear that no FCS component moves)")


def _retractable(model: JsbsimAircraft) -> bool:
    try:
        root = ET.parse(model.spec.xml_path).getroot()
    except (ET.ParseError, OSError):
        return False
    return any((c.findtext("retractable") or "0").strip() in ("1", "true", "TRUE")
               for c in root.iter("contact"))


def read_jsbsim_trim(model: JsbsimAircraft, condition: FlightCondition,
                     configuration: tuple = ()) -> JsbsimTrim:
    """The current (trimmed) state of ``model`` as a :class:`JsbsimTrim`."""
    fdm = model.fdm
    ft = units.M_PER_FT
    mass_kg = fdm["inertia/mass-slugs"] / units.SLUG_PER_KG
    f = [fdm[f"forces/fb{c}-aero-lbs"] + fdm[f"forces/fb{c}-prop-lbs"] for c in "xyz"]
    specific = math.sqrt(sum(x * x for x in f)) / units.LBF_PER_N / mass_kg
    cat = fdm.query_property_catalog("-pos-rad").splitlines()
    positions = {}
    for line in cat:
        prop = line.strip().split(" ")[0]
        if prop.startswith("fcs/") and prop.endswith("-pos-rad") and "/mag-" not in prop:
            positions[prop] = fdm[prop]
    commands = {p: fdm[p] for p in TRIM_CONTROLS[1:] if model.has(p)}
    for e in model.engines:
        commands[f"fcs/throttle-cmd-norm[{e.index}]"] = fdm[f"fcs/throttle-cmd-norm[{e.index}]"]
    residuals = {f"{n}_{'mps2' if 'ft' in p else 'rad_s2'}": fdm[p] * (ft if "ft" in p else 1.0)
                 for n, p, _ in _ACCEL}
    return JsbsimTrim(
        condition=condition, alpha_rad=fdm["aero/alpha-rad"], beta_rad=fdm["aero/beta-rad"],
        theta_rad=fdm["attitude/theta-rad"], phi_rad=fdm["attitude/phi-rad"],
        speed_mps=fdm["velocities/vt-fps"] * ft, altitude_m=fdm["position/h-sl-ft"] * ft,
        mach=fdm["velocities/mach"], density_kg_m3=fdm["atmosphere/rho-slugs_ft3"] * units.KGM3_PER_SLUGFT3,
        gravity_mps2=fdm["accelerations/gravity-ft_sec2"] * ft, specific_force_mps2=specific,
        commands=commands, positions=positions, engines=_engine_states(model), residuals=residuals,
        configuration=tuple(configuration), model=model.spec.label)
