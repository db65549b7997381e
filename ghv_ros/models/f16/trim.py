"""Steady-state trim of the F-16 model (Stevens & Lewis Section 3.6) with scipy.optimize.

Three kinds of trim, as in the textbook's trim program:

* ``"wings_level"``: straight flight at flight-path angle ``gamma`` (phi = 0, P = Q = R = 0);
* ``"coordinated_turn"``: steady turn at turn rate ``psi_dot`` with the textbook's
  turn-coordination constraint for phi and rate-of-climb constraint for theta;
* ``"pull_up"``: instantaneous wings-level pull-up at pitch rate ``q = theta_dot`` with
  theta = alpha + gamma (gamma = 0 by default), P = R = 0.

Unknowns: throttle, elevator, aileron, rudder, alpha, beta. The engine is in equilibrium with
the throttle (power = tgear(throttle)). The six equations solved are
VTdot = alphadot = betadot = Pdot = Qdot = Rdot = 0 (Levenberg-Marquardt on the residual;
converged trims have accelerations near 1e-14). The solver does not limit the throttle (the
published pull-up needs 1.023); ``limit_violations`` says which inputs, angles or flight
conditions of a solution lie outside the model (``TrimResult.violations``), and ``ghv trim``
reports a trim only when there is none.

Constraint equations (Stevens, Lewis & Johnson 3rd ed. Section 3.6):

rate of climb::

    a = cos(alpha) cos(beta),  b = sin(phi) sin(beta) + cos(phi) sin(alpha) cos(beta)
    tan(theta) = (a b + sin(gamma) sqrt(a^2 - sin^2(gamma) + b^2)) / (a^2 - sin^2(gamma))

turn coordination, with G = psi_dot VT / g::

    a = 1 - G tan(alpha) sin(beta),  b = sin(gamma)/cos(beta),  c = 1 + G^2 cos^2(beta)
    tan(phi) = G cos(beta)/cos(alpha) ((a - b^2) + b tan(alpha) sqrt(c (1 - b^2) + G^2 sin^2(beta)))
               / (a^2 - b^2 (1 + c tan^2(alpha)))

and body rates from the Euler-angle rates (phi_dot = theta_dot = 0 in a turn):
P = -psi_dot sin(theta), Q = psi_dot sin(phi) cos(theta), R = psi_dot cos(phi) cos(theta).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from ghv_ros.models.f16.state import ALPHA, BETA, H, P, POW, Q, R, VT

from .model import DEG2RAD, RAD2DEG, F16Model

TRIM_KINDS = ("wings_level", "coordinated_turn", "pull_up")
ACCEL_INDEX = (VT, ALPHA, BETA, P, Q, R)  # VTdot, alphadot, betadot, Pdot, Qdot, Rdot


@dataclass
class TrimResult:
    """A trim point.

    Attributes
    ----------
    x : ndarray (13,)
        Trimmed state (model units: ft/s, rad, rad/s, ft, percent).
    u : ndarray (4,)
        Trimmed input ``[throttle, elevator rad, aileron rad, rudder rad]``.
    residual : ndarray (6,)
        VTdot ft/s^2, alphadot rad/s, betadot rad/s, Pdot, Qdot, Rdot rad/s^2 at the trim.
    success : bool
        True when ``max_abs_residual <= tol``.
    kind : str
        Trim kind.
    violations : list of str
        What of the solution lies outside the model (``limit_violations``); empty for a trim
        within every limit.
    """

    x: np.ndarray
    u: np.ndarray
    residual: np.ndarray
    success: bool
    kind: str
    nfev: int = 0
    info: dict = field(default_factory=dict)
    violations: list = field(default_factory=list)

    @property
    def max_abs_residual(self) -> float:
        return float(np.max(np.abs(self.residual)))

    @property
    def u_deg(self) -> np.ndarray:
        """``[throttle, elevator deg, aileron deg, rudder deg]`` (textbook units)."""
        return np.array([self.u[0], self.u[1] * RAD2DEG, self.u[2] * RAD2DEG, self.u[3] * RAD2DEG])


def model_limits() -> dict[str, tuple[float, float]]:
    """The F-16 model's limits: inputs (throttle 0..1, surfaces in deg) from the vehicle data,
    alpha and beta (deg) and Mach and altitude (ft) from the ranges of its tables, engine power
    (percent) from its definition (0..100)."""
    from ghv_ros.models.f16.tables import load_json

    ctl = load_json("vehicle.json")["controls"]
    axes = load_json("aero_tables.json")["axes"]
    span = lambda name: (float(axes[name]["values"][0]), float(axes[name]["values"][-1]))  # noqa: E731
    return {"throttle": (ctl["throttle"]["min"], ctl["throttle"]["max"]),
            "elevator_deg": (ctl["elevator_deg"]["min"], ctl["elevator_deg"]["max"]),
            "aileron_deg": (ctl["aileron_deg"]["min"], ctl["aileron_deg"]["max"]),
            "rudder_deg": (ctl["rudder_deg"]["min"], ctl["rudder_deg"]["max"]),
            "alpha_deg": span("alpha_deg"), "beta_deg": span("beta_deg"),
            "mach": span("mach"), "altitude_ft": span("altitude_ft"), "power_pct": (0.0, 100.0)}


def limit_violations(model: F16Model, x, u) -> list[str]:
    """What of the trim state ``x`` (13,) and input ``u`` (4,) lies outside ``model_limits()``,
    one phrase each (e.g. "throttle 1.437 above its limit 1"); empty when nothing does."""
    mach, _ = model.atmosphere.adc(float(x[VT]), float(x[H]))
    values = {"throttle": float(u[0]), "elevator_deg": float(u[1]) * RAD2DEG,
              "aileron_deg": float(u[2]) * RAD2DEG, "rudder_deg": float(u[3]) * RAD2DEG,
              "alpha_deg": float(x[ALPHA]) * RAD2DEG, "beta_deg": float(x[BETA]) * RAD2DEG,
              "mach": float(mach), "altitude_ft": float(x[H]), "power_pct": float(x[POW])}
    out = []
    for name, (lo, hi) in model_limits().items():
        v = values[name]
        slack = 1e-9 * max(1.0, abs(lo), abs(hi))
        if v > hi + slack:
            out.append(f"{name} {v:.4g} above its limit {hi:g}")
        elif v < lo - slack:
            out.append(f"{name} {v:.4g} below its limit {lo:g}")
    return out


def climb_constraint_theta(alpha: float, beta: float, phi: float, gamma: float) -> float:
    """Pitch angle (rad) giving flight-path angle ``gamma`` (rate-of-climb constraint)."""
    a = math.cos(alpha) * math.cos(beta)
    b = math.sin(phi) * math.sin(beta) + math.cos(phi) * math.sin(alpha) * math.cos(beta)
    sg = math.sin(gamma)
    return math.atan((a * b + sg * math.sqrt(a * a - sg * sg + b * b)) / (a * a - sg * sg))


def turn_coordination_phi(alpha: float, beta: float, gamma: float, psi_dot: float,
                          vt: float, g: float) -> float:
    """Bank angle (rad) of a coordinated turn at rate ``psi_dot`` (rad/s)."""
    G = psi_dot * vt / g
    ta = math.tan(alpha)
    a = 1.0 - G * ta * math.sin(beta)
    b = math.sin(gamma) / math.cos(beta)
    c = 1.0 + G * G * math.cos(beta) ** 2
    num = (a - b * b) + b * ta * math.sqrt(c * (1.0 - b * b) + G * G * math.sin(beta) ** 2)
    den = a * a - b * b * (1.0 + c * ta * ta)
    return math.atan(G * math.cos(beta) / math.cos(alpha) * num / den)


def trim_state(model: F16Model, kind: str, vt: float, h: float, alpha: float, beta: float,
               throttle: float, gamma: float = 0.0, rate: float = 0.0, psi: float = 0.0) -> np.ndarray:
    """The 13-state vector that the constraints of ``kind`` assign to (alpha, beta, throttle)."""
    if kind == "coordinated_turn":
        phi = turn_coordination_phi(alpha, beta, gamma, rate, vt, model.g_fps2)
        theta = climb_constraint_theta(alpha, beta, phi, gamma)
        p = -rate * math.sin(theta)
        q = rate * math.sin(phi) * math.cos(theta)
        r = rate * math.cos(phi) * math.cos(theta)
    elif kind == "pull_up":
        phi = 0.0
        theta = alpha + gamma
        p, q, r = 0.0, rate, 0.0
    else:
        phi = 0.0
        theta = climb_constraint_theta(alpha, beta, phi, gamma)
        p = q = r = 0.0
    return np.array([vt, alpha, beta, phi, theta, psi, p, q, r, 0.0, 0.0, h,
                     model.engine.tgear(throttle)])


def _alpha_guess(model: F16Model, vt: float, h: float, load_factor: float) -> float:
    """Rough alpha (rad) from the lift needed, with CZ ~ -(0.1 + 3.6 alpha) (why: a start
    point on the right branch of the CZ curve, also at 45 deg)."""
    _, qbar = model.atmosphere.adc(vt, h)
    cl_req = model.weight_lbf * load_factor / (qbar * model.S_ft2)
    return min(max((cl_req - 0.1) / 3.6, -0.1), 0.8)


def trim(model: F16Model, vt: float, h: float, kind: str = "wings_level", gamma: float = 0.0,
         turn_rate: float = 0.0, pitch_rate: float = 0.0, psi: float = 0.0,
         guess: dict | None = None, tol: float = 1e-9) -> TrimResult:
    """Trim ``model`` at airspeed ``vt`` (ft/s) and altitude ``h`` (ft).

    Parameters
    ----------
    model : F16Model
        Carries the c.g. position.
    vt, h : float
        True airspeed (ft/s, > 0) and altitude (ft).
    kind : {"wings_level", "coordinated_turn", "pull_up"}
    gamma : float
        Flight-path angle, rad (wings-level and turn; pull-up uses theta = alpha + gamma).
    turn_rate : float
        psi_dot, rad/s (coordinated turn).
    pitch_rate : float
        Q = theta_dot, rad/s (pull-up).
    psi : float
        Heading put in the state, rad (does not affect the trim).
    guess : dict, optional
        Start values for any of ``throttle``, ``elevator_rad``, ``aileron_rad``,
        ``rudder_rad``, ``alpha_rad``, ``beta_rad``.
    tol : float
        Largest accepted |acceleration| for ``success`` (model units).

    Returns
    -------
    TrimResult
    """
    if kind not in TRIM_KINDS:
        raise ValueError(f"kind must be one of {TRIM_KINDS}, got {kind!r}")
    if not vt > 0.0:
        raise ValueError(f"vt must be > 0 ft/s, got {vt}")
    if kind == "coordinated_turn":
        rate = float(turn_rate)
        nz = math.sqrt(1.0 + (rate * vt / model.g_fps2) ** 2)
    elif kind == "pull_up":
        rate = float(pitch_rate)
        nz = 1.0 + rate * vt / model.g_fps2
    else:
        rate = 0.0
        nz = 1.0
    g = dict(guess or {})
    a0 = g.get("alpha_rad", _alpha_guess(model, vt, h, nz))

    def residual(z):
        thr, el_d, ail_d, rdr_d, alpha, beta = z
        x = trim_state(model, kind, vt, h, alpha, beta, thr, gamma, rate, psi)
        u = [thr, el_d * DEG2RAD, ail_d * DEG2RAD, rdr_d * DEG2RAD]
        xd = model.derivatives_seq(x.tolist(), u)
        return [xd[i] for i in ACCEL_INDEX]

    starts = [a0] + [a for a in (0.05, 0.3, 0.6, 0.8) if abs(a - a0) > 0.02]
    best = None
    for alpha_start in starts:
        z0 = [g.get("throttle", 0.5), g.get("elevator_rad", 0.0) * RAD2DEG,
              g.get("aileron_rad", 0.0) * RAD2DEG, g.get("rudder_rad", 0.0) * RAD2DEG,
              alpha_start, g.get("beta_rad", 0.0)]
        sol = least_squares(residual, z0, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15,
                            max_nfev=4000)
        res = np.asarray(residual(sol.x))
        if best is None or np.max(np.abs(res)) < np.max(np.abs(best[1])):
            best = (sol, res)
        if np.max(np.abs(res)) <= tol:
            break
    sol, res = best
    thr, el_d, ail_d, rdr_d, alpha, beta = sol.x
    x = trim_state(model, kind, vt, h, alpha, beta, thr, gamma, rate, psi)
    u = np.array([thr, el_d * DEG2RAD, ail_d * DEG2RAD, rdr_d * DEG2RAD])
    return TrimResult(x=x, u=u, residual=res, success=bool(np.max(np.abs(res)) <= tol),
                      kind=kind, nfev=int(sol.nfev), info={"nz_guess": nz},
                      violations=limit_violations(model, x, u))


def trim_wings_level(model: F16Model, vt: float, h: float, gamma: float = 0.0, **kw) -> TrimResult:
    """Wings-level trim at flight-path angle ``gamma`` (rad); see ``trim``."""
    return trim(model, vt, h, "wings_level", gamma=gamma, **kw)


def trim_coordinated_turn(model: F16Model, vt: float, h: float, turn_rate: float,
                          gamma: float = 0.0, **kw) -> TrimResult:
    """Coordinated turn at ``turn_rate`` = psi_dot (rad/s); see ``trim``."""
    return trim(model, vt, h, "coordinated_turn", gamma=gamma, turn_rate=turn_rate, **kw)


def trim_pull_up(model: F16Model, vt: float, h: float, pitch_rate: float, **kw) -> TrimResult:
    """Instantaneously level pull-up at pitch rate ``pitch_rate`` (rad/s); see ``trim``."""
    return trim(model, vt, h, "pull_up", pitch_rate=pitch_rate, **kw)
