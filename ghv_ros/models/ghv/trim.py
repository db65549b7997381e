"""Level-flight trim, numerical linearisation and the short-period / Dutch-roll modes of the GHV.

Every GHV experiment of the dissertation starts from "Mach 6 and 80,000 ft", level (section
1.4.1 and the setups of 2.5-7.6). This module finds that condition for the 6-DOF truth model
(:class:`ghv_ros.models.ghv.six_dof.Ghv6Dof`, state (12,) = [VT, φ, θ, ψ, β, α, p, q, r, north,
east, h], input (5,) = [δf,r, δf,l, δt,r, δt,l, δth]).

Trim definition
---------------
Wings-level, straight, level flight: φ = ψ = β = p = q = r = 0 and θ = α (flight-path angle
γ = θ − α = 0, so ḣ = 0 exactly). Unknowns: α, throttle δth and the four surfaces. Equations:
the six accelerations [V̇T, β̇, α̇, ṗ, q̇, ṙ] of (1.30)-(1.33) are zero.

The surfaces are redundant (four surfaces, three moments). The solution picked is the
**minimum-norm** one: the deflection vector δ (rad, shape (4,)) is orthogonal to the null space
of the 3×4 moment-effectiveness Jacobian ∂(ṗ, q̇, ṙ)/∂δ at the solution, i.e. the equation
``(I − J⁺J) δ = 0`` (J the Jacobian recomputed at each iterate, J⁺ its pseudo-inverse) is
appended to the six accelerations and the 10×6 system is solved by
``scipy.optimize.least_squares`` (Levenberg-Marquardt). For a left/right-symmetric vehicle this makes the right and left elevons equal and the two
ruddervators equal, and shares the pitch trim between elevons and ruddervators in proportion
to their pitch effectiveness (the first-order condition of min |δ|² subject to the pitch
balance).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ghv_ros.models.ghv.state import ALPHA, BETA, EAST, H, NORTH, P, PHI, PSI, Q, R, THETA, VT

__all__ = [
    "GhvTrim",
    "trim_level",
    "linearize",
    "Mode",
    "modes",
    "trim_report",
    "held_trim_drift",
    "STATE_INDEX",
    "ACCEL_INDICES",
]

#: Positions in the 6-DOF state vector (Ghv6Dof.state_names order).
STATE_INDEX = {"VT": VT, "phi": PHI, "theta": THETA, "psi": PSI, "beta": BETA, "alpha": ALPHA,
               "p": P, "q": Q, "r": R, "north": NORTH, "east": EAST, "h": H}
#: The accelerations that trim zeroes: V̇T (ft/s²), β̇, α̇ (rad/s), ṗ, q̇, ṙ (rad/s²).
ACCEL_INDICES = (VT, BETA, ALPHA, P, Q, R)
_MOMENT_ROWS = (P, Q, R)

MACH_RANGE = (5.0, 8.0)
TRIM_TOLERANCE = 1e-9
"""Largest accepted |acceleration| at a trim, in the units of :data:`ACCEL_INDICES`."""
ALTITUDE_RANGE_FT = (70_000.0, 100_000.0)
SURFACE_LIMIT_RAD = np.radians(30.0)
"""Actuator position limit of every GHV experiment (section 1.4.1: 30 deg)."""


@dataclass(frozen=True)
class GhvTrim:
    """A level-flight trim point of the 6-DOF GHV.

    Attributes
    ----------
    x : ndarray, shape (12,)
        Trim state [VT ft/s, φ, θ, ψ, β, α rad, p, q, r rad/s, north, east ft, h ft].
    u : ndarray, shape (5,)
        Trim input [δf,r, δf,l, δt,r, δt,l rad, δth throttle fraction].
    residual : ndarray, shape (6,)
        Accelerations left at the trim: [V̇T ft/s², β̇, α̇ rad/s, ṗ, q̇, ṙ rad/s²].
    mach : float
        Mach number.
    h_ft : float
        Altitude, ft.
    """

    x: np.ndarray
    u: np.ndarray
    residual: np.ndarray
    mach: float
    h_ft: float

    @property
    def alpha_deg(self) -> float:
        return float(np.degrees(self.x[STATE_INDEX["alpha"]]))

    @property
    def throttle(self) -> float:
        return float(self.u[4])

    @property
    def surfaces_deg(self) -> np.ndarray:
        return np.degrees(self.u[:4])

    @property
    def max_residual(self) -> float:
        return float(np.max(np.abs(self.residual)))


def _default_model():
    from ghv_ros.models.ghv.six_dof import Ghv6Dof

    return Ghv6Dof()


def _speed_of_sound_fps(h_ft: float) -> float:
    from ghv_ros.models.atmosphere import us76

    return float(us76(h_ft).a)


def _level_state(vt_fps: float, alpha_rad: float, h_ft: float) -> np.ndarray:
    x = np.zeros(12)
    x[STATE_INDEX["VT"]] = vt_fps
    x[STATE_INDEX["alpha"]] = alpha_rad
    x[STATE_INDEX["theta"]] = alpha_rad  # γ = 0
    x[STATE_INDEX["h"]] = h_ft
    return x


def _moment_jacobian(model, x: np.ndarray, u: np.ndarray, step_rad: float = 1e-5) -> np.ndarray:
    """Central-difference ∂(ṗ, q̇, ṙ)/∂δ, shape (3, 4), rad/s² per rad."""
    jac = np.empty((3, 4))
    for j in range(4):
        up, um = u.copy(), u.copy()
        up[j] += step_rad
        um[j] -= step_rad
        fp = model.derivatives(0.0, x, up)
        fm = model.derivatives(0.0, x, um)
        jac[:, j] = (fp[list(_MOMENT_ROWS)] - fm[list(_MOMENT_ROWS)]) / (2 * step_rad)
    return jac


def _null_space_part(jac: np.ndarray, delta: np.ndarray) -> np.ndarray:
    """Component of δ in the null space of the (3, 4) moment Jacobian, shape (4,).

    It is zero exactly when δ lies in the row space of the Jacobian, the first-order
    condition of the minimum-norm deflection; written as a projection so that it also
    holds if the Jacobian loses rank (e.g. a surface with no moment effect gets δ = 0).
    """
    return delta - np.linalg.pinv(jac, rcond=1e-9) @ (jac @ delta)


def trim_level(mach: float, h_ft: float, model=None) -> GhvTrim:
    """Trim the 6-DOF GHV for wings-level, straight and level flight.

    Parameters
    ----------
    mach : float
        Mach number, 5 <= mach <= 8.
    h_ft : float
        Altitude, ft, 70,000 <= h_ft <= 100,000.
    model : object, optional
        A 6-DOF plant with ``derivatives(t, x, u)`` in the ``Ghv6Dof`` layout; default
        ``Ghv6Dof()``.

    Returns
    -------
    GhvTrim
        Trim state, input and the residual accelerations.

    Raises
    ------
    ValueError
        Mach or altitude outside the range, no trim inside the throttle range [0, 1]
        (with the default vehicle: Mach 5 at 100,000 ft needs more than full throttle), or
        trim surfaces beyond the ±30 deg actuator limit.
    """
    if not (MACH_RANGE[0] <= mach <= MACH_RANGE[1]):
        raise ValueError(f"mach = {mach!r} is out of range; allowed: {MACH_RANGE[0]} to "
                         f"{MACH_RANGE[1]}")
    if not (ALTITUDE_RANGE_FT[0] <= h_ft <= ALTITUDE_RANGE_FT[1]):
        raise ValueError(f"h_ft = {h_ft!r} is out of range; allowed: {ALTITUDE_RANGE_FT[0]:.0f}"
                         f" to {ALTITUDE_RANGE_FT[1]:.0f} ft")
    model = _default_model() if model is None else model
    # A trim solved once is read back by every later process (models/ghv/trim_cache.py).
    from ghv_ros.models.ghv import trim_cache

    stored_as = trim_cache.key(mach, h_ft, model) if trim_cache.enabled() else None
    if stored_as is not None:
        stored = trim_cache.load(stored_as)
        if stored is not None:
            return stored
    trim = _solve_level(mach, h_ft, model)
    if stored_as is not None:
        trim_cache.store(stored_as, trim)
    return trim


def _solve_level(mach: float, h_ft: float, model) -> GhvTrim:
    """:func:`trim_level` solved (model given, ranges checked)."""
    from scipy.optimize import least_squares

    vt = float(mach) * _speed_of_sound_fps(h_ft)

    def unpack(z):
        x = _level_state(vt, z[0], h_ft)
        u = np.array([z[2], z[3], z[4], z[5], z[1]])
        return x, u

    def equations(z):
        x, u = unpack(z)
        xdot = model.derivatives(0.0, x, u)
        accel = xdot[list(ACCEL_INDICES)]
        null_part = _null_space_part(_moment_jacobian(model, x, u), u[:4])
        return np.concatenate([accel, null_part])

    # Start: 2 deg α, mid throttle, surfaces at zero (min-norm branch).
    z0 = np.array([np.radians(2.0), 0.2, 0.0, 0.0, 0.0, 0.0])
    sol = least_squares(equations, z0, method="lm", x_scale=np.array([0.01, 0.1, 0.01, 0.01,
                                                                      0.01, 0.01]),
                        xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=2000)
    x, u = unpack(sol.x)
    residual = model.derivatives(0.0, x, u)[list(ACCEL_INDICES)]
    # The plant clips the throttle to [0, 1]: a solution at (or beyond) a limit means the
    # thrust needed is out of reach and the remaining V̇T cannot be zeroed.
    if not (1e-9 < u[4] < 1.0 - 1e-9) or np.max(np.abs(residual)) > TRIM_TOLERANCE:
        raise ValueError(
            f"no level trim at mach = {mach}, h_ft = {h_ft}: solver ended at throttle "
            f"{u[4]:.6f} (allowed: strictly inside 0 to 1) with max |acceleration| "
            f"{np.max(np.abs(residual)):.2e} (tolerance {TRIM_TOLERANCE:.0e})")
    if np.max(np.abs(u[:4])) > SURFACE_LIMIT_RAD:
        raise ValueError(
            f"no level trim at mach = {mach}, h_ft = {h_ft}: surfaces "
            f"{np.degrees(u[:4]).round(2)} deg exceed the ±30 deg actuator limit")
    return GhvTrim(x=x, u=u, residual=residual, mach=float(mach), h_ft=float(h_ft))


def linearize(model, x: np.ndarray, u: np.ndarray, t: float = 0.0,
              rel_step: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """Jacobians A = ∂f/∂x, B = ∂f/∂u of ``model.derivatives`` by central differences.

    Parameters
    ----------
    model : object
        Plant with ``derivatives(t, x, u)``.
    x : ndarray, shape (n,)
        Linearisation state.
    u : ndarray, shape (m,)
        Linearisation input.
    t : float
        Time, s.
    rel_step : float
        Step for component i is ``rel_step * max(1, |x_i|)`` (same for u).

    Returns
    -------
    A : ndarray, shape (n, n)
    B : ndarray, shape (n, m)
    """
    x = np.asarray(x, float)
    u = np.asarray(u, float)

    def jac(vec, f_of):
        cols = []
        for i in range(vec.size):
            h = rel_step * max(1.0, abs(vec[i]))
            vp, vm = vec.copy(), vec.copy()
            vp[i] += h
            vm[i] -= h
            cols.append((f_of(vp) - f_of(vm)) / (2 * h))
        return np.column_stack(cols)

    a = jac(x, lambda xx: model.derivatives(t, xx, u))
    b = jac(u, lambda uu: model.derivatives(t, x, uu))
    return a, b


@dataclass(frozen=True)
class Mode:
    """A second-order mode: the pair of eigenvalues and its frequency and damping.

    The pair's characteristic polynomial is s² + 2ζωn s + ωn² with ``wn_squared`` = λ1 λ2
    (rad²/s²), ``wn_rad_s`` = sqrt(λ1 λ2) and ``zeta`` = −(λ1 + λ2)/(2 ωn). For a pair with
    λ1 λ2 <= 0 (a real root in the right half-plane: static instability, e.g. Cmα > 0 for the
    short period, Cnβ < 0 for the Dutch roll) there is no second-order mode: ``wn_rad_s``
    and ``zeta`` are NaN, ``wn_squared`` keeps the (negative) stiffness, ``oscillatory`` is
    False.
    """

    eigenvalues: tuple[complex, complex]
    wn_rad_s: float
    zeta: float
    oscillatory: bool
    wn_squared: float


def _mode_from_pair(l1: complex, l2: complex) -> Mode:
    prod = (l1 * l2).real
    total = (l1 + l2).real
    osc = abs(l1.imag) > 1e-12
    if prod <= 0:
        return Mode((complex(l1), complex(l2)), float("nan"), float("nan"), False, float(prod))
    wn = float(np.sqrt(prod))
    return Mode((complex(l1), complex(l2)), wn, float(-total / (2 * wn)), osc, float(prod))


def _pair_of_block(a: np.ndarray, idx: tuple[int, int]) -> tuple[complex, complex]:
    lam = np.linalg.eigvals(a[np.ix_(idx, idx)])
    return complex(lam[0]), complex(lam[1])


def modes(a: np.ndarray) -> dict[str, dict[str, Mode]]:
    """Short-period and Dutch-roll modes of a 6-DOF Jacobian A (12×12, Ghv6Dof order).

    Two estimates of each are returned:

    - ``"approx"``: the classical two-state approximations, eigenvalues of the (α, q) block
      (short period) and of the (β, r) block (Dutch roll);
    - ``"full"``: the pair of eigenvalues of the whole A nearest to the approximation (the
      full-model mode, including coupling with VT, θ, φ, p, h).

    Returns
    -------
    dict
        ``{"short_period": {"approx": Mode, "full": Mode}, "dutch_roll": {...}}``
    """
    a = np.asarray(a, float)
    if a.shape != (12, 12):
        raise ValueError(f"A has shape {a.shape}; allowed: (12, 12) (Ghv6Dof state order)")
    lam_full = np.linalg.eigvals(a)
    out: dict[str, dict[str, Mode]] = {}
    for name, idx in (("short_period", (STATE_INDEX["alpha"], STATE_INDEX["q"])),
                      ("dutch_roll", (STATE_INDEX["beta"], STATE_INDEX["r"]))):
        l1, l2 = _pair_of_block(a, idx)
        approx = _mode_from_pair(l1, l2)
        # Nearest full-model eigenvalues, one for each approximate root.
        pool = list(lam_full)
        picked = []
        for target in (l1, l2):
            k = int(np.argmin([abs(p - target) for p in pool]))
            picked.append(complex(pool.pop(k)))
        out[name] = {"approx": approx, "full": _mode_from_pair(*picked)}
    return out


def held_trim_drift(trim: GhvTrim, model=None, seconds: float = 10.0,
                    dt: float = 0.01) -> np.ndarray:
    """State change x(T) − x(0) after holding the trim input for ``seconds`` (RK4, step dt).

    The north position grows by VT·T by definition; every other entry measures how well the
    trim holds (the open-loop GHV is unstable, so residual accelerations grow).

    Returns
    -------
    ndarray, shape (12,)
        Drift in the state units.
    """
    from ghv_ros.models.integrators import rk4_step

    if not (seconds > 0 and dt > 0):
        raise ValueError(f"seconds = {seconds!r} and dt = {dt!r} must be > 0")
    model = _default_model() if model is None else model
    n = int(round(seconds / dt))
    x = trim.x.copy()
    if hasattr(model, "rk4_steps"):  # compiled fast path of Ghv6Dof, same arithmetic
        x = model.rk4_steps(0.0, x, trim.u, dt, n)
    else:
        for k in range(n):
            x = rk4_step(model.derivatives, k * dt, x, trim.u, dt)
    return x - trim.x


def _fmt_mode(m: Mode) -> str:
    eig = ", ".join(f"{z.real:+.4f}{z.imag:+.4f}j" for z in m.eigenvalues)
    if np.isnan(m.wn_rad_s):
        return f"aperiodic, statically unstable, ωn² = {m.wn_squared:+.4f} (λ = {eig})"
    return f"ωn = {m.wn_rad_s:.4f} rad/s, ζ = {m.zeta:+.4f} (λ = {eig})"


def trim_report(mach: float, h_ft: float, model=None) -> str:
    """Human-readable trim, residual and modes at (mach, h_ft); used by the ``ghv trim`` CLI."""
    model = _default_model() if model is None else model
    tr = trim_level(mach, h_ft, model)
    a, _ = linearize(model, tr.x, tr.u)
    md = modes(a)
    s = tr.surfaces_deg
    lines = [
        f"GHV level trim at Mach {mach:g}, {h_ft:,.0f} ft",
        f"  VT                 = {tr.x[VT]:.3f} ft/s",
        f"  alpha = theta      = {tr.alpha_deg:.5f} deg",
        f"  throttle           = {tr.throttle:.6f}",
        f"  delta_f,r  delta_f,l = {s[0]:+.5f}  {s[1]:+.5f} deg (elevons)",
        f"  delta_t,r  delta_t,l = {s[2]:+.5f}  {s[3]:+.5f} deg (ruddervators)",
        "  residual [VTdot ft/s2, betadot, alphadot rad/s, pdot, qdot, rdot rad/s2] =",
        "    " + " ".join(f"{v:+.2e}" for v in tr.residual),
        f"  max |residual|     = {tr.max_residual:.2e}",
    ]
    for name, label in (("short_period", "short period"), ("dutch_roll", "Dutch roll")):
        lines.append(f"  {label:12s} full model : {_fmt_mode(md[name]['full'])}")
        lines.append(f"  {label:12s} 2-state    : {_fmt_mode(md[name]['approx'])}")
    drift = held_trim_drift(tr, model, 10.0, 0.01)
    names = ("phi", "theta", "psi", "beta", "alpha", "p", "q", "r")
    k = max(names, key=lambda n: abs(drift[STATE_INDEX[n]]))
    lines.append(f"  drift over 10 s held (RK4, 10 ms): VT {drift[VT]:+.2e} ft/s, "
                 f"h {drift[STATE_INDEX['h']]:+.2e} ft, east {drift[STATE_INDEX['east']]:+.2e}"
                 f" ft, largest angle/rate: {k} {drift[STATE_INDEX[k]]:+.2e} rad(/s)")
    return "\n".join(lines)


if __name__ == "__main__":  # pragma: no cover - manual report: python -m ghv_ros.models.ghv.trim
    import sys

    args = [float(a) for a in sys.argv[1:3]]
    print(trim_report(*(args + [6.0, 80_000.0][len(args):])))
