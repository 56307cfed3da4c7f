"""Reduced-order approximations of the classical modes, beside the full model.

Each approximation is a standard textbook reduction of the *same* linear model
(:mod:`rq4verify.linear.model`), taken from its state matrix, so that its error
against the full model measures the approximation alone. States, units and axes
as in :mod:`rq4verify.linear.conventions`; eigenvalues in [1/s].

Longitudinal (from the 4-state (V, alpha, theta, q) model):

``short_period_2state``
    States (alpha, q), constant speed: the alpha and q rows and columns of A.
    omega_n^2 = a_aa a_qq - a_aq a_qa, 2 zeta omega_n = -(a_aa + a_qq)
    (Etkin & Reid 1996, sec. 6.3; Nelson 1998, ch. 4, short-period approximation).
``phugoid_lanchester``
    omega_n = sqrt(2) g / V, zeta = C_D / (sqrt(2) C_L): Lanchester's constant-alpha,
    constant-energy phugoid (period T = pi sqrt(2) V/g, Etkin & Reid 1996 eq. (6.3,5)),
    with the constant-thrust damping 1/(sqrt(2) L/D) (Etkin & Reid 1996, sec. 6.3).
``phugoid_2state``
    States (V, theta) with alpha = 0 and alpha' = 0: the alpha row becomes the
    algebraic equation for q, the pitching-moment equation is dropped (the
    classical long-period approximation: omega_n^2 = -Z_u g/u_0,
    2 zeta omega_n = -X_u; Nelson 1998, ch. 4).
``phugoid_2state_quasistatic``
    States (V, theta) with alpha' = q' = 0 (quasi-static pitch equilibrium,
    residualization of alpha and q: A_ss - A_sf A_ff^-1 A_fs); the pitching
    moment's speed dependence is kept (Etkin & Reid 1996, sec. 6.3, the
    reasoning of eqs. (6.3,6)-(6.3,12)).

Lateral-directional (from the 4-state (beta, p, r, phi) model; psi is ignorable):

``dutch_roll_2state``
    States (beta, r): the sideslip-yaw oscillation with roll removed,
    omega_n^2 ~ V N_v / I_z, 2 zeta omega_n ~ -(N_r/I_z + Y_v/m)
    (Cook 2007, eq. (7.40); here with every term of the two rows kept and the
    inertia product through the primed derivatives).
``dutch_roll_3state``
    States (beta, p, r): phi (the bank-angle gravity coupling) removed, which
    leaves the Dutch roll and the roll subsidence (Cook 2007, ch. 7).
``roll_1state``
    p' = L'_p p: lambda_R = L'_p (Etkin & Reid 1996, eqs. (6.8,7)-(6.8,8)).
``roll_2state_mcruer``, ``spiral_2state_mcruer``
    McRuer's roll-spiral approximation: the side-force equation reduced to its
    kinematics (0 = -V r + g phi in level flight; Y_v, Y_p, Y_r and beta'
    neglected), rolling and yawing equations complete; the two roots approximate
    the roll and spiral modes (McRuer, Ashkenas & Graham 1973; Etkin & Reid
    1996, eqs. (6.8,9)-(6.8,11)).
``spiral_1state``
    beta' = p' = r' = 0 (residualization of beta, p, r), phi slow; with the
    side-force derivatives and the trim alpha set to zero this is
    lambda_S = (g/V)(L_b N_r - L_r N_b)/(L_p N_b - L_b N_p) (Cook 2007, ch. 7).

The error of each against the full model is the relative distance of its
eigenvalue from the full model's, and, per mode type, the relative error of
omega_n and the difference in zeta (oscillatory modes) or the relative error of
the time constant (real modes).

References
----------
Etkin, B. and Reid, L. D., *Dynamics of Flight: Stability and Control*, 3rd ed., Wiley, 1996.
Nelson, R. C., *Flight Stability and Automatic Control*, 2nd ed., McGraw-Hill, 1998.
Cook, M. V., *Flight Dynamics Principles*, 2nd ed., Butterworth-Heinemann, 2007.
McRuer, D., Ashkenas, I. and Graham, D., *Aircraft Dynamics and Automatic Control*,
Princeton University Press, 1973.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control as ct
import numpy as np
from rq4verify.vocabulary import short_names

from .modes import Mode

__all__ = ["ModeApproximation", "mode_approximations"]

_SOURCES = {
    "short_period_2state": "Etkin & Reid (1996) sec. 6.3; Nelson (1998) ch. 4: short-period "
                           "approximation, constant speed",
    "phugoid_lanchester": "Lanchester; Etkin & Reid (1996) eq. (6.3,5) (period) and sec. 6.3 "
                          "(zeta = 1/(sqrt(2) L/D), constant thrust)",
    "phugoid_2state": "Nelson (1998) ch. 4: long-period approximation (alpha = 0, pitching "
                      "moment equation dropped)",
    "phugoid_2state_quasistatic": "Etkin & Reid (1996) sec. 6.3, eqs. (6.3,6)-(6.3,12): "
                                  "quasi-static pitch equilibrium (here alpha' = q' = 0, all "
                                  "terms kept)",
    "dutch_roll_2state": "Cook (2007) eq. (7.40): sideslip-yaw approximation",
    "dutch_roll_3state": "Cook (2007) ch. 7: lateral model without the bank angle",
    "roll_1state": "Etkin & Reid (1996) eqs. (6.8,7)-(6.8,8): lambda_R = L'_p",
    "roll_2state_mcruer": "McRuer, Ashkenas & Graham (1973); Etkin & Reid (1996) eqs. "
                          "(6.8,9)-(6.8,11): roll-spiral approximation",
    "spiral_2state_mcruer": "McRuer, Ashkenas & Graham (1973); Etkin & Reid (1996) eqs. "
                            "(6.8,9)-(6.8,11): roll-spiral approximation",
    "spiral_1state": "Cook (2007) ch. 7: spiral approximation, all accelerations neglected",
}

_DESCRIPTIONS = {
    "short_period_2state": "states (alpha, q) at constant speed",
    "phugoid_lanchester": "omega_n = sqrt(2) g/V, zeta = C_D/(sqrt(2) C_L)",
    "phugoid_2state": "states (V, theta); alpha = 0 (alpha row gives q), pitching moment dropped",
    "phugoid_2state_quasistatic": "states (V, theta); alpha' = q' = 0 (alpha, q residualized)",
    "dutch_roll_2state": "states (beta, r); p = phi = 0",
    "dutch_roll_3state": "states (beta, p, r); phi = 0",
    "roll_1state": "state p; beta = r = phi = 0",
    "roll_2state_mcruer": "states (p, phi); side force reduced to 0 = -V r + g phi, beta algebraic",
    "spiral_2state_mcruer": "states (p, phi); side force reduced to 0 = -V r + g phi, beta algebraic",
    "spiral_1state": "state phi; beta' = p' = r' = 0 (beta, p, r residualized)",
}


@dataclass(frozen=True, eq=False)
class ModeApproximation:
    """One reduced-order approximation of one mode, with its error against the full model.

    Attributes
    ----------
    name : str
        Key of the approximation (e.g. ``"short_period_2state"``; see the module docstring).
    mode : str
        The mode approximated: ``short_period``, ``phugoid``, ``dutch_roll``, ``roll``
        or ``spiral``.
    description, source : str
        What is kept and neglected; the textbook form it is.
    states : tuple of str
        States of the reduced model (empty for a closed form).
    A : ndarray or None
        Reduced state matrix over ``states`` [SI, 1/s] (None for a closed form).
    eigenvalues : tuple of complex
        Every eigenvalue of the reduced model [1/s].
    approximate, full : Mode
        The approximated mode and the same mode of the full model.
    """

    name: str
    mode: str
    description: str
    source: str
    states: tuple[str, ...]
    A: np.ndarray | None
    eigenvalues: tuple[complex, ...]
    approximate: Mode
    full: Mode

    @property
    def eigenvalue_error_rel(self) -> float:
        """|lambda_approx - lambda_full| / |lambda_full| [-]."""
        return abs(self.approximate.eigenvalue - self.full.eigenvalue) / abs(self.full.eigenvalue)

    @property
    def wn_error_rel(self) -> float | None:
        """omega_n,approx / omega_n,full - 1 [-] (oscillatory modes whose approximation oscillates)."""
        if self.approximate.wn_rad_s is None or self.full.wn_rad_s is None:
            return None
        return self.approximate.wn_rad_s / self.full.wn_rad_s - 1.0

    @property
    def zeta_error(self) -> float | None:
        """zeta_approx - zeta_full [-]."""
        if self.approximate.zeta is None or self.full.zeta is None:
            return None
        return self.approximate.zeta - self.full.zeta

    @property
    def tau_error_rel(self) -> float | None:
        """tau_approx / tau_full - 1 [-] (real modes)."""
        if self.full.wn_rad_s is not None or self.approximate.wn_rad_s is not None:
            return None
        return self.approximate.tau_s / self.full.tau_s - 1.0

    def to_dict(self) -> dict:
        return {"name": self.name, "mode": self.mode, "description": self.description,
                "source": self.source, "states": list(self.states),
                "A": None if self.A is None else np.asarray(self.A).tolist(),
                "eigenvalues": list(self.eigenvalues),
                "approximate": self.approximate.to_dict(), "full": self.full.to_dict(),
                "eigenvalue_error_rel": self.eigenvalue_error_rel,
                "wn_error_rel": self.wn_error_rel, "zeta_error": self.zeta_error,
                "tau_error_rel": self.tau_error_rel}


# --- helpers -------------------------------------------------------------------------
def _a(sys: ct.StateSpace) -> tuple[np.ndarray, list[str]]:
    return np.asarray(sys.A, dtype=float), short_names(sys.state_labels)


def _block(A: np.ndarray, names: list[str], rows, cols) -> np.ndarray:
    return A[np.ix_([names.index(r) for r in rows], [names.index(c) for c in cols])]


def _residualize(A: np.ndarray, names: list[str], slow, fast) -> np.ndarray:
    """Fast states quasi-steady (their derivatives zero): A_ss - A_sf A_ff^-1 A_fs."""
    return (_block(A, names, slow, slow)
            - _block(A, names, slow, fast) @ np.linalg.solve(_block(A, names, fast, fast),
                                                             _block(A, names, fast, slow)))


def _pick(eig, full: Mode, oscillatory: bool) -> complex:
    """The eigenvalue of a reduced model that approximates ``full``.

    An oscillatory mode: the root with positive imaginary part nearest the full one
    (if the reduction lost the oscillation, the real root nearest it). A real mode:
    the real root nearest the full one.
    """
    eig = [complex(e) for e in eig]
    if oscillatory:
        upper = [e for e in eig if e.imag > 1e-12]
        cands = upper or [e for e in eig if abs(e.imag) <= 1e-12]
    else:
        cands = [e for e in eig if abs(e.imag) <= 1e-12] or eig
    return min(cands, key=lambda e: abs(e - full.eigenvalue))


def _approx(name: str, mode: str, full: Mode, states, A: np.ndarray | None, eig) -> ModeApproximation:
    lam = _pick(eig, full, full.wn_rad_s is not None)
    return ModeApproximation(name=name, mode=mode, description=_DESCRIPTIONS[name],
                             source=_SOURCES[name], states=tuple(states),
                             A=None if A is None else np.array(A, dtype=float),
                             eigenvalues=tuple(complex(e) for e in eig),
                             approximate=Mode.from_eigenvalue(mode, lam), full=full)


def _reduced(name: str, mode: str, full: Mode, states, A: np.ndarray) -> ModeApproximation:
    return _approx(name, mode, full, states, A, np.linalg.eigvals(A))


# --- longitudinal ----------------------------------------------------------------------
def _longitudinal(lon: ct.StateSpace, trim, modes) -> list[ModeApproximation]:
    A, n = _a(lon)
    out = []
    sp = ("alpha", "q")
    out.append(_reduced("short_period_2state", "short_period", modes.short_period, sp,
                        _block(A, n, sp, sp)))

    # Lanchester: omega = sqrt(2) g / V, zeta = CD / (sqrt(2) CL)
    g, V = trim.condition.gravity_mps2, trim.condition.speed_mps
    wn = math.sqrt(2.0) * g / V
    zeta = trim.CD / (math.sqrt(2.0) * trim.CL)
    lam = complex(-zeta * wn, wn * math.sqrt(max(0.0, 1.0 - zeta * zeta)))
    out.append(_approx("phugoid_lanchester", "phugoid", modes.phugoid, (), None,
                       (lam, lam.conjugate())))

    # classical 2-state: alpha = alpha' = 0 -> 0 = a_aV V + a_at theta + a_aq q gives q;
    # V' = a_VV V + a_Vt theta (+ a_Vq q), theta' = q
    sl = ("V", "theta")
    a_aV, a_at, a_aq = (_block(A, n, ("alpha",), (s,))[0, 0] for s in ("V", "theta", "q"))
    q_of = np.array([-a_aV / a_aq, -a_at / a_aq])            # q = q_of . (V, theta)
    A_vt = _block(A, n, ("V",), sl)[0] + _block(A, n, ("V",), ("q",))[0, 0] * q_of
    A2 = np.vstack([A_vt, q_of])
    out.append(_reduced("phugoid_2state", "phugoid", modes.phugoid, sl, A2))
    out.append(_reduced("phugoid_2state_quasistatic", "phugoid", modes.phugoid, sl,
                        _residualize(A, n, sl, ("alpha", "q"))))
    return out


# --- lateral -----------------------------------------------------------------------------
def _mcruer(A: np.ndarray, n: list[str], trim) -> np.ndarray:
    """McRuer's roll-spiral model over (p, phi) (Etkin & Reid 1996, eqs. (6.8,9)-(6.8,11)).

    The side-force row reduced to its kinematics, in body axes at the trim alpha:
    0 = sin(alpha0) p - cos(alpha0) r + (g cos(theta0)/V) phi, so r = c_p p + c_phi phi
    (level flight, alpha0 = 0: the textbook 0 = -u0 r + g phi). With
    phi' = p + tan(theta0) r, r' = c_p p' + c_phi phi' and the rolling and yawing
    rows p' = L_b beta + L_p p + L_r r, r' = N_b beta + N_p p + N_r r, beta is the
    algebraic unknown; eliminating it leaves a linear system in (p, phi).
    """
    c = trim.condition
    a0, th0 = trim.alpha_rad, trim.theta_rad
    c_p = math.tan(a0)
    c_phi = c.gravity_mps2 * math.cos(th0) / (c.speed_mps * math.cos(a0))
    L = {s: _block(A, n, ("p",), (s,))[0, 0] for s in ("beta", "p", "r")}
    N = {s: _block(A, n, ("r",), (s,))[0, 0] for s in ("beta", "p", "r")}
    t = _block(A, n, ("phi",), ("r",))[0, 0]      # tan(theta0)
    # as linear forms over (p, phi):
    r = np.array([c_p, c_phi])
    phidot = np.array([1.0, 0.0]) + t * r
    # c_p (L_b beta + L_p p + L_r r) + c_phi phidot = N_b beta + N_p p + N_r r
    # -> beta (N_b - c_p L_b) = c_p (L_p p + L_r r) + c_phi phidot - N_p p - N_r r
    e_p = np.array([1.0, 0.0])
    rhs = c_p * (L["p"] * e_p + L["r"] * r) + c_phi * phidot - N["p"] * e_p - N["r"] * r
    beta = rhs / (N["beta"] - c_p * L["beta"])
    pdot = L["beta"] * beta + L["p"] * e_p + L["r"] * r
    return np.vstack([pdot, phidot])


def _lateral(lat: ct.StateSpace, trim, modes) -> list[ModeApproximation]:
    A5, n5 = _a(lat)
    keep = [s for s in n5 if s != "psi"]
    A = _block(A5, n5, keep, keep)
    n = keep
    out = []
    for name, st in (("dutch_roll_2state", ("beta", "r")), ("dutch_roll_3state", ("beta", "p", "r"))):
        out.append(_reduced(name, "dutch_roll", modes.dutch_roll, st, _block(A, n, st, st)))
    out.append(_reduced("roll_1state", "roll", modes.roll, ("p",), _block(A, n, ("p",), ("p",))))
    Am = _mcruer(A, n, trim)
    out.append(_reduced("roll_2state_mcruer", "roll", modes.roll, ("p", "phi"), Am))
    out.append(_reduced("spiral_2state_mcruer", "spiral", modes.spiral, ("p", "phi"), Am))
    out.append(_reduced("spiral_1state", "spiral", modes.spiral, ("phi",),
                        _residualize(A, n, ("phi",), ("beta", "p", "r"))))
    return out


def mode_approximations(model) -> tuple[ModeApproximation, ...]:
    """Every approximation of the module docstring for a :class:`~rq4verify.linear.model.LinearModel`.

    The longitudinal ones come from its 4-state (V, alpha, theta, q) model (built at
    the same trim if ``model`` is altitude-coupled) and are compared with that
    model's modes; the lateral ones from its lateral model. A mode the full model
    does not have (e.g. a short period split into two real roots) is skipped.
    """
    from .model import longitudinal_statespace
    from .modes import identify_modes

    lon = model.longitudinal
    if model.altitude_coupled:
        lon = longitudinal_statespace(model.aircraft, model.trim, altitude_coupled=False)
    modes = identify_modes(lon, model.lateral)
    out = []
    if modes.short_period is not None and modes.phugoid is not None:
        out += _longitudinal(lon, model.trim, modes)
    if modes.dutch_roll is not None and modes.roll is not None and modes.spiral is not None:
        out += _lateral(model.lateral, model.trim, modes)
    return tuple(out)
