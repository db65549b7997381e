"""The controller's assumed (estimated) GHV model: polynomial aero forms fitted to the truth.

The NDI laws of chapters 4-5 do not know the truth aerodynamics; they use the polynomial
forms of Assumptions 4.2.1 and 5.2.1 with estimated coefficients (the hats):

    CL  = CL0 + CL1 α                + εL(β)          (4.18), (5.4)
    CD  = CD0 + CD1 α + CD2 α²       + εD(β)          (4.19), (5.5)
    CY  = CY0 + CY1 β                + εY(α)          (5.6)
    C′l = Σ_{k=0..3} Clk β^k         + εl(α)          (5.7)
    C′m = Σ_{k=0..3} Cmk α^k         + εm(β)          (4.20), (5.8)
    C′n = Σ_{k=0..3} Cnk β^k         + εn(α)          (5.9)

with the rate damping Clp, Cmq, Cnr, the trim-deflection pitch term C̄m,δ (4.10)/(1.41) and
the control effectiveness H (4.11)/(1.42), so that (eq. (1.40))

    [b Cl, c̄ Cm, b Cn] = [b(C′l + b/(2VT) Clp p), c̄(C′m + c̄/(2VT) Cmq q + C̄m,δ),
                          b(C′n + b/(2VT) Cnr r)] + H u.

Fit (:func:`fit_assumed_coefficients`)
-------------------------------------
Coefficients are fitted by linear least squares to the truth database
(:class:`~ghv_ros.models.ghv.aero.GhvAero`, moments about the c.g.) at the trim Mach number
and airspeed, on an (α, β) grid around the flight condition, rates zero. Angles are in
**radians** in the polynomials. Default grid: α ∈ [−1, 12] deg (0.5 deg
steps), β ∈ [−4, 4] deg (1 deg steps). The α range is the NASA TM-102610 data grid the
winged-cone polynomials were fitted to (the database is "unreliable for α > 12 deg, α < 0
deg"; below −1 deg its CD turns negative, −0.049 at −4 deg, Mach 6); the dissertation's
experiments reach α ∈ [−4, 13] deg (the E2 constraint box), outside the data. |β| ≤ 4 deg
is the E2 β box. Choices made where the text is silent:

* CL, CD, CY are fitted with the surfaces at their trim values δ̄ (the polynomials of
  (5.4)-(5.6) have no δ term, so the trim deflection's force increment is absorbed in CL0,
  CD0, CY0);
* C′l, C′m, C′n are fitted with the surfaces at zero (C′ describes the α/β dependence);
  H = diag(b, c̄, b)·∂[Cl, Cm, Cn]/∂δ at the trim point (exact polynomial derivative), and
  C̄m,δ = Cm(ᾱ, δ̄) − Cm(ᾱ, 0) − (H δ̄)/c̄ is the constant that makes the affine-in-δ model
  C̄m,δ + H δ/c̄ reproduce the truth surface increment at the trim point (the dissertation's
  "effect of the control surface deflections on the total pitch moment at the trim
  condition" once H u is written with the total deflection u);
* Clp, Cmq, Cnr = ∂Cl/∂p̂, ∂Cm/∂q̂, ∂Cn/∂r̂ at the trim point (p̂ = p b/(2VT), ...); the truth
  cross terms Clr, Cnp are not in the assumed form and become model error.

The fit residuals ε of (5.10) are reported per coefficient (max and RMS over the grid) in a
:class:`FitReport`; ε̄ = max |ε|.

Vector fields
-------------
:class:`AssumedModel6Dof` gives f̂(x) and ĝ(x) of (1.43)-(1.45) and the two-loop split of
section 1.4.1: position level ẋp = fp(x) + gp(x) xr (1.46), (1.50), (1.51), velocity level
ẋv = fv(x) + gv(x) δ (1.48), (1.52), (1.53). :class:`AssumedModelLongitudinal` gives the
same for (4.12)-(4.14) and f̂q of (4.49). Thrust, mass, geometry, gravity and atmosphere are
taken as known exactly (Assumptions 4.2.2 / 5.2.2: "all other vehicle parameters contained
in f(x) are assumed to be known or measured perfectly"); the thrust needs the throttle,
which the VT PID sets and the controller knows. The force projections are those of
:class:`~ghv_ros.models.ghv.six_dof.Ghv6Dof` (which documents them): (1.30) with the side
force's Y sin β term and the wind-axis projection −FTz sin α sin β in (1.32); both vanish for
β = 0 or thrust along body x, where they reduce to the printed equations. So the assumed
model differs from the truth only through its coefficients (and the inertias when
perturbed).

Ordering of xp: (1.46) lists the position-level states as [φ, θ, ψ, α, β] but the rows of
fp (1.50) and gp (1.51) are printed in the order [φ, θ, ψ, β, α] (row 4 is the β̇ force term
and "sin α, 0, −cos α", row 5 the α̇ one), which is also the order of xa = [β, α] in (1.26).
The functions here follow (1.50)-(1.51): xp = [φ, θ, ψ, β, α].

Uncertainty (:func:`perturbed`)
-------------------------------
Seeded (numpy Generator) uniform perturbations of every estimated coefficient within the
Table 5.1 bounds (at least 20 % of the assumed value, as the text states the table values
are), of the inertias within the Table 5.1 inertia bounds, and of the control effectiveness
within the Assumption 5.2.3 bound Δḡr (E7: 0.2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ghv_ros.models.atmosphere import us76
from ghv_ros.models.ghv import state as sx
from ghv_ros.models.ghv.aero import GhvAero
from ghv_ros.models.ghv.vehicle import EARTH_RADIUS_FT, G0_FPS2, GhvVehicle

__all__ = [
    "AssumedCoefficients",
    "FitReport",
    "fit_assumed_coefficients",
    "AssumedModel6Dof",
    "AssumedModelLongitudinal",
    "TABLE_4_1",
    "TABLE_5_1",
    "perturbed",
    "assumed_models_at_trim",
]

LBM_FT2_TO_SLUG_FT2 = 1.0 / G0_FPS2
"""1 lbm·ft² in slug·ft² (Table 5.1 gives the inertia bounds in lbm·ft²)."""


@dataclass(frozen=True)
class AssumedCoefficients:
    """Estimated aerodynamic coefficients and inertias of the assumed model.

    Attributes
    ----------
    CL : ndarray (2,)   [CL0, CL1], CL1 per rad                     (4.18), (5.4)
    CD : ndarray (3,)   [CD0, CD1, CD2], per rad^k                  (4.19), (5.5)
    CY : ndarray (2,)   [CY0, CY1], per rad                         (5.6)
    Cl : ndarray (4,)   [Cl0..Cl3], β (rad) powers                  (5.7)
    Cm : ndarray (4,)   [Cm0..Cm3], α (rad) powers                  (4.20), (5.8)
    Cn : ndarray (4,)   [Cn0..Cn3], β (rad) powers                  (5.9)
    Clp, Cmq, Cnr : float   damping per unit p̂, q̂, r̂              (1.40)
    Cm_delta_bar : float    C̄m,δ                                    (1.41), (4.10)
    H : ndarray (3, 4)  control effectiveness, ft/rad, rows [b ∂Cl/∂δ, c̄ ∂Cm/∂δ, b ∂Cn/∂δ]
                        (1.42); the longitudinal H of (4.11) is ``H[1] / c̄``
    Ix, Iy, Iz, Ixz : float   inertias, slug·ft²                     (1.33)
    """

    CL: np.ndarray
    CD: np.ndarray
    CY: np.ndarray
    Cl: np.ndarray
    Cm: np.ndarray
    Cn: np.ndarray
    Clp: float
    Cmq: float
    Cnr: float
    Cm_delta_bar: float
    H: np.ndarray
    Ix: float
    Iy: float
    Iz: float
    Ixz: float

    @property
    def inertia_matrix(self) -> np.ndarray:
        """Î of (1.33), shape (3, 3), slug·ft²."""
        return np.array([[self.Ix, 0.0, -self.Ixz], [0.0, self.Iy, 0.0],
                         [-self.Ixz, 0.0, self.Iz]])

    def scalar_items(self) -> dict[str, float]:
        """Every estimated scalar by its Table 5.1 name (CL0, ..., Cnr, Cm_delta_bar, Ix...)."""
        d: dict[str, float] = {}
        for base, arr in (("CL", self.CL), ("CD", self.CD), ("CY", self.CY),
                          ("Cl", self.Cl), ("Cm", self.Cm), ("Cn", self.Cn)):
            for k, v in enumerate(arr):
                d[f"{base}{k}"] = float(v)
        for name in ("Clp", "Cmq", "Cnr", "Cm_delta_bar", "Ix", "Iy", "Iz", "Ixz"):
            d[name] = float(getattr(self, name))
        return d

    def with_scalars(self, values: dict[str, float], H: np.ndarray | None = None
                     ) -> "AssumedCoefficients":
        """Copy with the named scalars (names of :meth:`scalar_items`) and H replaced."""
        cur = self.scalar_items()
        unknown = set(values) - set(cur)
        if unknown:
            raise ValueError(f"unknown coefficient names {sorted(unknown)}; "
                             f"allowed: {sorted(cur)}")
        cur.update({k: float(v) for k, v in values.items()})
        arr = lambda base, n: np.array([cur[f"{base}{k}"] for k in range(n)])  # noqa: E731
        return AssumedCoefficients(
            CL=arr("CL", 2), CD=arr("CD", 3), CY=arr("CY", 2), Cl=arr("Cl", 4),
            Cm=arr("Cm", 4), Cn=arr("Cn", 4), Clp=cur["Clp"], Cmq=cur["Cmq"],
            Cnr=cur["Cnr"], Cm_delta_bar=cur["Cm_delta_bar"],
            H=np.array(self.H if H is None else H, dtype=float), Ix=cur["Ix"],
            Iy=cur["Iy"], Iz=cur["Iz"], Ixz=cur["Ixz"])

    # Polynomials of (5.4)-(5.9) without the ε terms; angles in rad.
    def CL_of(self, alpha):
        return self.CL[0] + self.CL[1] * alpha

    def CD_of(self, alpha):
        return self.CD[0] + self.CD[1] * alpha + self.CD[2] * alpha ** 2

    def CY_of(self, beta):
        return self.CY[0] + self.CY[1] * beta

    def Cl_prime(self, beta):
        return np.polynomial.polynomial.polyval(beta, self.Cl)

    def Cm_prime(self, alpha):
        return np.polynomial.polynomial.polyval(alpha, self.Cm)

    def Cn_prime(self, beta):
        return np.polynomial.polynomial.polyval(beta, self.Cn)


@dataclass(frozen=True)
class FitReport:
    """Fit residuals ε of (5.10) over the fitting grid, nondimensional.

    Attributes
    ----------
    eps_max : dict
        ε̄_i = max |truth − polynomial| over the grid, for i in L, D, Y, l, m, n.
    eps_rms : dict
        RMS of the same residuals.
    eps_max_near : dict
        max |ε| over the part of the grid within ±2 deg α and ±1 deg β of the trim point.
    alpha_range_deg, beta_range_deg : tuple
        Grid ranges, deg.
    mach, vt_fps, h_ft : float
        Flight condition of the fit.
    lateral_delta_bar : tuple
        The roll/yaw analogues of C̄m,δ (C̄l,δ, C̄n,δ); not in the assumed form (the text keeps
        only C̄m,δ), they vanish for a symmetric trim and are reported to show that.
    """

    eps_max: dict
    eps_rms: dict
    eps_max_near: dict
    alpha_range_deg: tuple
    beta_range_deg: tuple
    mach: float
    vt_fps: float
    h_ft: float
    lateral_delta_bar: tuple

    def summary(self) -> str:
        lines = [f"assumed-model fit at Mach {self.mach:.3f}, VT {self.vt_fps:.1f} ft/s, "
                 f"h {self.h_ft:.0f} ft; grid α {self.alpha_range_deg} deg, "
                 f"β {self.beta_range_deg} deg",
                 "  coeff   eps_max(grid)  eps_rms(grid)  eps_max(near trim)"]
        for k in ("L", "D", "Y", "l", "m", "n"):
            lines.append(f"  C{k:<5s} {self.eps_max[k]:13.3e}  {self.eps_rms[k]:13.3e}  "
                         f"{self.eps_max_near[k]:13.3e}")
        lines.append(f"  lateral C_delta_bar (l, n) = {self.lateral_delta_bar[0]:.2e}, "
                     f"{self.lateral_delta_bar[1]:.2e}")
        return "\n".join(lines)


def fit_assumed_coefficients(
    mach: float,
    vt_fps: float,
    h_ft: float,
    alpha_trim_rad: float,
    delta_trim_rad: np.ndarray,
    vehicle: GhvVehicle | None = None,
    aero: GhvAero | None = None,
    alpha_range_deg: tuple[float, float] = (-1.0, 12.0),
    beta_range_deg: tuple[float, float] = (-4.0, 4.0),
    n_alpha: int = 27,
    n_beta: int = 9,
) -> tuple[AssumedCoefficients, FitReport]:
    """Least-squares fit of the assumed polynomial coefficients to the truth database.

    Parameters
    ----------
    mach, vt_fps, h_ft : float
        Flight condition (Mach, ft/s, ft) at which the database is sampled.
    alpha_trim_rad : float
        Trim α, rad (for H, C̄m,δ and the rate derivatives).
    delta_trim_rad : array_like, shape (4,)
        Trim surfaces [δf,r, δf,l, δt,r, δt,l], rad.
    vehicle : GhvVehicle, optional
        Inertias and reference lengths; default ``GhvVehicle()``.
    aero : GhvAero, optional
        Truth aero evaluator (moments about the c.g.); default built from ``vehicle``.
    alpha_range_deg, beta_range_deg : (float, float)
        Grid ranges, deg (lower < upper; β range may be (0, 0) for a longitudinal fit).
    n_alpha, n_beta : int
        Grid points (n_alpha >= 5, n_beta >= 5 unless the β range is a single point).

    Returns
    -------
    (AssumedCoefficients, FitReport)
    """
    vehicle = GhvVehicle() if vehicle is None else vehicle
    if aero is None:
        aero = GhvAero("paper", vehicle.ruddervator_dihedral_deg, vehicle.x_cg_ft)
    if not alpha_range_deg[0] < alpha_range_deg[1]:
        raise ValueError(f"alpha_range_deg = {alpha_range_deg!r} must have lower < upper")
    if not beta_range_deg[0] <= beta_range_deg[1]:
        raise ValueError(f"beta_range_deg = {beta_range_deg!r} must have lower <= upper")
    if n_alpha < 5:
        raise ValueError(f"n_alpha = {n_alpha!r} must be >= 5")
    single_beta = beta_range_deg[0] == beta_range_deg[1]
    if not single_beta and n_beta < 5:
        raise ValueError(f"n_beta = {n_beta!r} must be >= 5")
    d_trim = np.asarray(delta_trim_rad, dtype=float).reshape(4)
    zero = np.zeros(4)
    alphas = np.radians(np.linspace(*alpha_range_deg, n_alpha))
    betas = np.radians(np.array([beta_range_deg[0]]) if single_beta
                       else np.linspace(*beta_range_deg, n_beta))
    A, B = np.meshgrid(alphas, betas, indexing="ij")
    a_flat, b_flat = A.ravel(), B.ravel()

    def truth(delta):
        """(n_points, 6) truth [CL, CD, CY, Cl, Cm, Cn] over the grid."""
        return np.array([aero.coefficients(mach, a, b, 0.0, 0.0, 0.0, vt_fps, delta)
                         for a, b in zip(a_flat, b_flat)])

    at_trim, at_zero = truth(d_trim), truth(zero)
    cl_t, cd_t, cy_t = at_trim[:, 0], at_trim[:, 1], at_trim[:, 2]
    cll_t, cm_t, cn_t = at_zero[:, 3], at_zero[:, 4], at_zero[:, 5]

    def lsq(var, degree, target):
        basis = np.vander(var, degree + 1, increasing=True)
        coef, *_ = np.linalg.lstsq(basis, target, rcond=None)
        return coef, target - basis @ coef

    fits = {
        "L": lsq(a_flat, 1, cl_t), "D": lsq(a_flat, 2, cd_t),
        "l": lsq(b_flat, 3, cll_t), "m": lsq(a_flat, 3, cm_t), "n": lsq(b_flat, 3, cn_t),
    }
    if single_beta:
        # No β variation: CY1 cannot be identified from the grid; take the local slope.
        h = 1e-4
        cy1 = (aero.coefficients(mach, alpha_trim_rad, h, 0, 0, 0, vt_fps, d_trim).CY
               - aero.coefficients(mach, alpha_trim_rad, -h, 0, 0, 0, vt_fps, d_trim).CY) / (2 * h)
        cy0 = float(np.mean(cy_t))
        fits["Y"] = (np.array([cy0, cy1]), cy_t - cy0)
    else:
        fits["Y"] = lsq(b_flat, 1, cy_t)

    near = (np.abs(a_flat - alpha_trim_rad) <= math.radians(2.0) + 1e-12) & (
        np.abs(b_flat) <= math.radians(1.0) + 1e-12)
    eps_max = {k: float(np.max(np.abs(r))) for k, (_, r) in fits.items()}
    eps_rms = {k: float(np.sqrt(np.mean(r ** 2))) for k, (_, r) in fits.items()}
    eps_near = {k: float(np.max(np.abs(r[near]))) if near.any() else float("nan")
                for k, (_, r) in fits.items()}

    # Control effectiveness and trim-deflection terms at the trim point.
    H = aero.moment_effectiveness(mach, alpha_trim_rad, 0.0, 0.0, 0.0, 0.0, vt_fps, d_trim)
    c_trim = aero.coefficients(mach, alpha_trim_rad, 0.0, 0.0, 0.0, 0.0, vt_fps, d_trim)
    c_zero = aero.coefficients(mach, alpha_trim_rad, 0.0, 0.0, 0.0, 0.0, vt_fps, zero)
    h_d = H @ d_trim
    cm_delta_bar = (c_trim.Cm - c_zero.Cm) - h_d[1] / vehicle.c_ft
    lat_bar = ((c_trim.Cl - c_zero.Cl) - h_d[0] / vehicle.b_ft,
               (c_trim.Cn - c_zero.Cn) - h_d[2] / vehicle.b_ft)

    # Rate damping: the database is linear in the nondimensional rates, so a central
    # difference is exact up to rounding.
    def rate_derivative(which, idx, ref_len):
        step = 1e-3  # rad/s
        rates = np.zeros(3)
        rates[which] = step
        cp = aero.coefficients(mach, alpha_trim_rad, 0.0, *rates, vt_fps, d_trim)[idx]
        cm = aero.coefficients(mach, alpha_trim_rad, 0.0, *(-rates), vt_fps, d_trim)[idx]
        hat_step = step * ref_len / (2.0 * vt_fps)
        return (cp - cm) / (2.0 * hat_step)

    coeffs = AssumedCoefficients(
        CL=fits["L"][0], CD=fits["D"][0], CY=fits["Y"][0], Cl=fits["l"][0],
        Cm=fits["m"][0], Cn=fits["n"][0],
        Clp=float(rate_derivative(0, 3, vehicle.b_ft)),
        Cmq=float(rate_derivative(1, 4, vehicle.c_ft)),
        Cnr=float(rate_derivative(2, 5, vehicle.b_ft)),
        Cm_delta_bar=float(cm_delta_bar), H=np.asarray(H, dtype=float),
        Ix=float(vehicle.Ixx), Iy=float(vehicle.Iyy), Iz=float(vehicle.Izz),
        Ixz=float(vehicle.Ixz))
    report = FitReport(eps_max=eps_max, eps_rms=eps_rms, eps_max_near=eps_near,
                       alpha_range_deg=tuple(alpha_range_deg),
                       beta_range_deg=tuple(beta_range_deg), mach=float(mach),
                       vt_fps=float(vt_fps), h_ft=float(h_ft),
                       lateral_delta_bar=tuple(float(v) for v in lat_bar))
    return coeffs, report


# ------------------------------------------------------------------------------------------
# Vector fields
# ------------------------------------------------------------------------------------------


def _gravity(h_ft: float) -> float:
    return G0_FPS2 * (EARTH_RADIUS_FT / (EARTH_RADIUS_FT + h_ft)) ** 2


def cross3(a, b) -> np.ndarray:
    """a × b of two 3-vectors: ``np.cross``'s own products and differences in plain floats (the
    same values, signed zeros included) at a tenth of its cost, which on 3-vectors is mostly
    argument handling (it was a quarter of a velocity-level control step)."""
    a0, a1, a2 = np.asarray(a, dtype=float).tolist()
    b0, b1, b2 = np.asarray(b, dtype=float).tolist()
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


@dataclass
class _Known:
    """Quantities the controller knows exactly (shared by both assumed models)."""

    vehicle: GhvVehicle = field(default_factory=GhvVehicle)

    def condition(self, vt: float, h: float) -> tuple[float, float]:
        """(q̄ lbf/ft², g ft/s²) at airspeed vt ft/s, altitude h ft."""
        atm = us76(h)
        return 0.5 * atm.rho * vt * vt, _gravity(h)

    def thrust(self, throttle: float, qbar: float) -> tuple[np.ndarray, np.ndarray]:
        """(F_T (3,) lbf, M_T (3,) lbf·ft), body axes: thrust along x, M_T = r_T × F_T."""
        f = np.array([float(self.vehicle.thrust_lbf(throttle, qbar)), 0.0, 0.0])
        return f, cross3(self.vehicle.thrust_point_ft, f)


class AssumedModel6Dof:
    """f̂(x), ĝ(x) of the 6-DOF GHV (1.43)-(1.45) and the split (1.46)-(1.53).

    All methods take the 6-DOF plant state ``x`` (12,) = [VT, φ, θ, ψ, β, α, p, q, r, north,
    east, h] (the altitude sets q̄ and g; north/east are unused; for an observer, pass the
    estimates of β, α in place of the truth, i.e. xc of (5.19)) and the throttle δth (thrust is
    known). The returned vectors are for the dissertation's 9-state x = [VT, Φ, xa, xr]
    (1.24): rows [VT ft/s², φ̇, θ̇, ψ̇, β̇, α̇ rad/s, ṗ, q̇, ṙ rad/s²].

    Parameters
    ----------
    coeffs : AssumedCoefficients
        Estimated coefficients and inertias.
    vehicle : GhvVehicle, optional
        Known mass, geometry and thrust model; default ``GhvVehicle()``.
    """

    def __init__(self, coeffs: AssumedCoefficients, vehicle: GhvVehicle | None = None):
        self.coeffs = coeffs
        self.known = _Known(GhvVehicle() if vehicle is None else vehicle)
        i_hat = coeffs.inertia_matrix
        if not np.all(np.linalg.eigvalsh(i_hat) > 0):
            raise ValueError("the assumed inertia matrix must be positive definite "
                             f"(Ix={coeffs.Ix}, Iy={coeffs.Iy}, Iz={coeffs.Iz}, Ixz={coeffs.Ixz})")
        self._i_inv = np.linalg.inv(i_hat)

    # -- pieces ---------------------------------------------------------------------------
    @staticmethod
    def _check(x):
        x = np.asarray(x, dtype=float)
        if x.shape != (12,):
            raise ValueError(f"x must have shape (12,) (Ghv6Dof state), got {x.shape}")
        if not x[sx.VT] > 0:
            raise ValueError(f"VT = {x[sx.VT]!r} ft/s must be > 0")
        return x

    def aero_forces(self, x: np.ndarray) -> tuple[float, float, float, float]:
        """Assumed (L, D, Y) lbf and q̄ lbf/ft² at x from (5.4)-(5.6)."""
        x = self._check(x)
        c = self.coeffs
        qbar, _ = self.known.condition(x[sx.VT], x[sx.H])
        qs = qbar * self.known.vehicle.S_ft2
        beta, alpha = x[sx.BETA], x[sx.ALPHA]
        return qs * c.CL_of(alpha), qs * c.CD_of(alpha), qs * c.CY_of(beta), qbar

    def moment_vector(self, x: np.ndarray) -> np.ndarray:
        """Ĝ of (5.43) plus the C̄m,δ term: the u-free part of (1.40), shape (3,), ft."""
        x = self._check(x)
        c = self.coeffs
        v = self.known.vehicle
        vt, beta, alpha, p, q, r = x[sx.VT], x[sx.BETA], x[sx.ALPHA], x[sx.P], x[sx.Q], x[sx.R]
        return np.array([
            v.b_ft * (c.Cl_prime(beta) + v.b_ft / (2 * vt) * c.Clp * p),
            v.c_ft * (c.Cm_prime(alpha) + v.c_ft / (2 * vt) * c.Cmq * q + c.Cm_delta_bar),
            v.b_ft * (c.Cn_prime(beta) + v.b_ft / (2 * vt) * c.Cnr * r),
        ])

    def force_terms(self, x: np.ndarray, throttle: float) -> np.ndarray:
        """Force parts of β̇ and α̇ (first bracket of (1.32) = last two rows of (1.50)), (2,)."""
        x = self._check(x)
        lift, drag, side, qbar = self.aero_forces(x)
        _, g = self.known.condition(x[sx.VT], x[sx.H])
        ft, _ = self.known.thrust(throttle, qbar)
        m = self.known.vehicle.mass_slug
        vt, phi, theta, beta, alpha = x[sx.VT], x[sx.PHI], x[sx.THETA], x[sx.BETA], x[sx.ALPHA]
        sa, ca, sb, cb = math.sin(alpha), math.cos(alpha), math.sin(beta), math.cos(beta)
        sp, cp, st, ct = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta)
        g2 = g * (ca * sb * st + cb * sp * ct - sa * sb * cp * ct)  # (1.35)
        g3 = g * (sa * st + ca * cp * ct)  # (1.36)
        # (1.32) prints "(FTx cos α − FTz sin α) sin β"; the projection of a body-z force on
        # the wind y axis is −FTz sin α sin β, as in Ghv6Dof (zero for thrust along x).
        f_beta = ((side + ft[1]) * cb + m * g2 - (ft[0] * ca + ft[2] * sa) * sb) / (m * vt)
        f_alpha = (-lift + m * g3 - ft[0] * sa + ft[2] * ca) / (m * vt * cb)
        return np.array([f_beta, f_alpha])

    def f_a_prime(self, x: np.ndarray, throttle: float) -> np.ndarray:
        """f̂′a(x) of (5.81), shape (2,) rad/s: the aero-angle force terms without the
        CY1 β and CL1 α parts, so that (5.80)
        ẋa = q̄S·diag(ĈY1 cos β/(m VT), −ĈL1/(m VT cos β))·xa + f̂′a + (rows 4-5 of gp)·xr."""
        x = self._check(x)
        vt, beta, alpha = x[sx.VT], x[sx.BETA], x[sx.ALPHA]
        qbar, _ = self.known.condition(vt, x[sx.H])
        qs = qbar * self.known.vehicle.S_ft2
        m = self.known.vehicle.mass_slug
        lin = qs * np.array([self.coeffs.CY[1] * math.cos(beta) / (m * vt) * beta,
                             -self.coeffs.CL[1] / (m * vt * math.cos(beta)) * alpha])
        return self.force_terms(x, throttle) - lin

    @staticmethod
    def kinematics(x: np.ndarray) -> np.ndarray:
        """gp(x) of (1.51), shape (5, 3): rows [φ̇, θ̇, ψ̇, β̇, α̇] per unit [p, q, r]."""
        phi, theta, beta, alpha = x[sx.PHI], x[sx.THETA], x[sx.BETA], x[sx.ALPHA]
        sp, cp, tt, sec = math.sin(phi), math.cos(phi), math.tan(theta), 1 / math.cos(theta)
        sa, ca, tb = math.sin(alpha), math.cos(alpha), math.tan(beta)
        return np.array([
            [1.0, tt * sp, tt * cp],
            [0.0, cp, -sp],
            [0.0, sp * sec, cp * sec],
            [sa, 0.0, -ca],
            [-tb * ca, 1.0, -tb * sa],
        ])

    # -- the dissertation's vectors -------------------------------------------------------
    def f_vt(self, x: np.ndarray, throttle: float) -> float:
        """f̂VT(x) of (1.30)/(1.44), ft/s² (with the Y sin β projection, see below)."""
        x = self._check(x)
        lift, drag, side, qbar = self.aero_forces(x)
        _, g = self.known.condition(x[sx.VT], x[sx.H])
        ft, _ = self.known.thrust(throttle, qbar)
        m = self.known.vehicle.mass_slug
        phi, theta, beta, alpha = x[sx.PHI], x[sx.THETA], x[sx.BETA], x[sx.ALPHA]
        sa, ca, sb, cb = math.sin(alpha), math.cos(alpha), math.sin(beta), math.cos(beta)
        sp, cp, st, ct = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta)
        g1 = g * (-ca * cb * st + sb * sp * ct + sa * cb * cp * ct)  # (1.34)
        # (1.30) keeps FT cos α cos β − D; the side force's projection Y sin β on the
        # velocity is kept as in Ghv6Dof (it vanishes at β = 0).
        return (ft[0] * ca * cb + ft[1] * sb + ft[2] * sa * cb + side * sb - drag) / m + g1

    def f_v(self, x: np.ndarray, throttle: float) -> np.ndarray:
        """fv(x) = f̂r(x) (1.52), (5.42): Î⁻¹(−ω×Îω + MT + q̄S Ĝ), shape (3,), rad/s²."""
        x = self._check(x)
        qbar, _ = self.known.condition(x[sx.VT], x[sx.H])
        _, mt = self.known.thrust(throttle, qbar)
        omega = x[sx.BODY_RATES]
        i_hat = self.coeffs.inertia_matrix
        gyro = cross3(omega, i_hat @ omega)  # the bracket of (1.33) = Î_M frr of (5.38)
        return self._i_inv @ (-gyro + mt
                              + qbar * self.known.vehicle.S_ft2 * self.moment_vector(x))

    def g_v(self, x: np.ndarray) -> np.ndarray:
        """gv(x) = ĝr(x) = Î⁻¹ q̄ S H (1.45), (1.53), shape (3, 4), rad/s² per rad."""
        x = self._check(x)
        qbar, _ = self.known.condition(x[sx.VT], x[sx.H])
        return self._i_inv @ (qbar * self.known.vehicle.S_ft2 * self.coeffs.H)

    def position_level(self, x: np.ndarray, throttle: float) -> tuple[np.ndarray, np.ndarray]:
        """(fp (5,), gp (5, 3)) of (1.50)-(1.51): ẋp = fp + gp·[p, q, r], xp = [φ, θ, ψ, β, α]."""
        x = self._check(x)
        fp = np.concatenate([np.zeros(3), self.force_terms(x, throttle)])
        return fp, self.kinematics(x)

    def velocity_level(self, x: np.ndarray, throttle: float) -> tuple[np.ndarray, np.ndarray]:
        """(fv (3,), gv (3, 4)) of (1.52)-(1.53): ẋv = [ṗ, q̇, ṙ] = fv + gv·δ."""
        return self.f_v(x, throttle), self.g_v(x)

    def f_hat(self, x: np.ndarray, throttle: float) -> np.ndarray:
        """f̂(x) of (1.43)-(1.44), shape (9,): [f̂VT, f̂Φ, f̂a, f̂r] (f̂Φ = AΦ xr, (1.31))."""
        x = self._check(x)
        fp, gp = self.position_level(x, throttle)
        kin = gp @ x[sx.BODY_RATES]
        return np.concatenate([[self.f_vt(x, throttle)], fp + kin, self.f_v(x, throttle)])

    def g_hat(self, x: np.ndarray) -> np.ndarray:
        """ĝ(x) of (1.43)-(1.44), shape (9, 4): zero except the last three rows ĝr."""
        g = np.zeros((9, 4))
        g[6:9] = self.g_v(x)
        return g

    def xdot(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Assumed ẋ = f̂ + ĝ δ for the 9-state x; u (5,) = [δ (4,), throttle]."""
        u = np.asarray(u, dtype=float)
        return self.f_hat(x, u[4]) + self.g_hat(x) @ u[:4]


class AssumedModelLongitudinal:
    """f̂(x), ĝ(x) of the longitudinal model (4.12)-(4.14) with (4.18)-(4.20) and f̂q (4.49).

    ``x`` (5,) = [VT ft/s, θ, α rad, q rad/s, h ft] (as :class:`GhvLongitudinal`; pass α̂ for
    xc of (4.29)); results are for the 4-state (4.1): rows [V̇T, θ̇, α̇, q̇].
    """

    def __init__(self, coeffs: AssumedCoefficients, vehicle: GhvVehicle | None = None):
        if not coeffs.Iy > 0:
            raise ValueError(f"Iy = {coeffs.Iy!r} must be > 0 slug·ft²")
        self.coeffs = coeffs
        self.known = _Known(GhvVehicle() if vehicle is None else vehicle)

    @staticmethod
    def _check(x):
        x = np.asarray(x, dtype=float)
        if x.shape != (5,):
            raise ValueError(f"x must have shape (5,) ([VT, θ, α, q, h]), got {x.shape}")
        if not x[sx.LON_VT] > 0:
            raise ValueError(f"VT = {x[sx.LON_VT]!r} ft/s must be > 0")
        return x

    def f_q(self, x: np.ndarray, throttle: float) -> float:
        """f̂q(x) of (4.45)/(4.49): Ĉq0 + q̄Sc̄/Îy (Σ Ĉmk α^k + c̄/(2VT) Ĉmq q), rad/s²."""
        x = self._check(x)
        c = self.coeffs
        v = self.known.vehicle
        vt, alpha, q = x[sx.LON_VT], x[sx.LON_ALPHA], x[sx.LON_Q]
        qbar, _ = self.known.condition(vt, x[sx.LON_H])
        _, mt = self.known.thrust(throttle, qbar)
        cq0 = (mt[1] + qbar * v.S_ft2 * v.c_ft * (c.Cm[0] + c.Cm_delta_bar)) / c.Iy  # (4.46)
        rest = c.Cm_prime(alpha) - c.Cm[0] + v.c_ft / (2 * vt) * c.Cmq * q
        return cq0 + qbar * v.S_ft2 * v.c_ft / c.Iy * rest

    def g_q(self, x: np.ndarray) -> np.ndarray:
        """ĝq(x) = q̄ S c̄ Ĥ / Îy (4.14), shape (4,), rad/s² per rad."""
        x = self._check(x)
        qbar, _ = self.known.condition(x[sx.LON_VT], x[sx.LON_H])
        # H of (4.11) is ∂Cm/∂δ; the 6-DOF H row already carries c̄.
        return qbar * self.known.vehicle.S_ft2 * self.coeffs.H[1] / self.coeffs.Iy

    def f_alpha_prime(self, x: np.ndarray, throttle: float) -> float:
        """f̂′α(x) of (4.80): α̇ = −ĈL1 q̄S/(m VT) α + f̂′α + q, rad/s."""
        x = self._check(x)
        vt, theta, alpha = x[sx.LON_VT], x[sx.LON_THETA], x[sx.LON_ALPHA]
        qbar, g = self.known.condition(vt, x[sx.LON_H])
        ft, _ = self.known.thrust(throttle, qbar)
        m = self.known.vehicle.mass_slug
        gam = theta - alpha
        return (-self.coeffs.CL[0] * qbar * self.known.vehicle.S_ft2 + m * g * math.cos(gam)
                - ft[0] * math.sin(alpha) + ft[2] * math.cos(alpha)) / (m * vt)

    def f_hat(self, x: np.ndarray, throttle: float) -> np.ndarray:
        """f̂(x) of (4.13), shape (4,): [f̂VT, q, f̂α + q, f̂q]."""
        x = self._check(x)
        c = self.coeffs
        vt, theta, alpha, q = x[sx.LON_VT], x[sx.LON_THETA], x[sx.LON_ALPHA], x[sx.LON_Q]
        qbar, g = self.known.condition(vt, x[sx.LON_H])
        ft, _ = self.known.thrust(throttle, qbar)
        m = self.known.vehicle.mass_slug
        s = self.known.vehicle.S_ft2
        gam = theta - alpha
        sa, ca = math.sin(alpha), math.cos(alpha)
        f_vt = (ft[0] * ca + ft[2] * sa) / m - c.CD_of(alpha) * qbar * s / m \
            - g * math.sin(gam)  # (4.3)
        f_al = (-c.CL_of(alpha) * qbar * s + m * g * math.cos(gam) - ft[0] * sa
                + ft[2] * ca) / (m * vt)  # (4.5) without q
        return np.array([f_vt, q, f_al + q, self.f_q(x, throttle)])

    def g_hat(self, x: np.ndarray) -> np.ndarray:
        """ĝ(x) of (4.13), shape (4, 4): zero except the q row ĝq (4.14)."""
        g = np.zeros((4, 4))
        g[3] = self.g_q(x)
        return g


# ------------------------------------------------------------------------------------------
# Uncertainty
# ------------------------------------------------------------------------------------------

#: Table 5.1 (dissertation p. ~10213): bounds ΔC̄ (nondimensional, angles in rad) and ΔĪ in
#: lbm·ft² (converted to slug·ft² where used).
TABLE_5_1 = {
    "CL0": 0.005, "CL1": 0.22,
    "CY0": 0.0001, "CY1": 0.06,
    "CD0": 0.002, "CD1": 0.006, "CD2": 0.02,
    "Cl0": 1e-6, "Cm0": 2e-4, "Cn0": 1e-6,
    "Cl1": 0.004, "Cl2": 1e-6, "Cl3": 1e-6,
    "Cm1": 0.005, "Cm2": 0.005, "Cm3": 0.05,
    "Cn1": 0.01, "Cn2": 1e-6, "Cn3": 1e-6,
    "Clp": 0.018, "Cmq": 0.018, "Cnr": 0.096,
    "Cm_delta_bar": 0.018,
    "Ix_lbm_ft2": 5.0, "Iy_lbm_ft2": 20.0, "Iz_lbm_ft2": 20.0, "Ixz_lbm_ft2": 10.0,
}
#: Table 4.1 (longitudinal): same names; ΔĪy = 10 lbm·ft²; CD2 bound 0.015.
TABLE_4_1 = {
    "CL0": 0.005, "CL1": 0.22, "CD0": 0.002, "CD1": 0.006, "CD2": 0.015,
    "Cm0": 2e-4, "Cm1": 0.005, "Cm2": 0.005, "Cm3": 0.05, "Cmq": 0.018,
    "Cm_delta_bar": 0.018, "Iy_lbm_ft2": 10.0,
}


def perturbation_bounds(coeffs: AssumedCoefficients, magnitudes: dict | None = None,
                        min_relative: float = 0.2,
                        inertia_relative: float = 0.0) -> dict[str, float]:
    """Half-widths ΔC̄ of the uniform perturbation of each scalar, by name.

    Coefficients: max(table value, min_relative·|Ĉ|) (the text: "each uncertainty value
    listed is at least 20 % of the magnitude of the assumed value"; with this truth model
    some table values are below 20 %, so the floor is applied). Inertias: max(table value
    (lbm·ft² → slug·ft²), inertia_relative·|Î|); the default inertia_relative = 0 keeps the
    table (the text exempts the inertias from the 20 % rule; its bounds, 5-20 lbm·ft², are
    ~1e-6 of the inertias). Names absent from ``magnitudes`` are not perturbed.
    """
    if not (0.0 <= min_relative <= 1.0):
        raise ValueError(f"min_relative = {min_relative!r} must be in [0, 1]")
    if not (0.0 <= inertia_relative < 1.0):
        raise ValueError(f"inertia_relative = {inertia_relative!r} must be in [0, 1)")
    magnitudes = TABLE_5_1 if magnitudes is None else magnitudes
    values = coeffs.scalar_items()
    out: dict[str, float] = {}
    for name, mag in magnitudes.items():
        if not (mag >= 0):
            raise ValueError(f"magnitude of {name} = {mag!r} must be >= 0")
        if name.endswith("_lbm_ft2"):
            key = name[: -len("_lbm_ft2")]
            if key not in values:
                raise ValueError(f"unknown inertia {name!r}")
            out[key] = max(float(mag) * LBM_FT2_TO_SLUG_FT2,
                           inertia_relative * abs(values[key]))
        elif name in values:
            out[name] = max(float(mag), min_relative * abs(values[name]))
        else:
            raise ValueError(f"unknown coefficient {name!r}; allowed: {sorted(values)} "
                             "or inertias as '<I>_lbm_ft2'")
    return out


def perturbed(assumed, seed: int, magnitudes: dict | None = None, min_relative: float = 0.2,
              delta_g_bar: float = 0.2, inertia_relative: float = 0.0):
    """A seeded, uniformly perturbed copy of an assumed model (or of its coefficients).

    Each scalar Ĉ becomes Ĉ + ΔC̄·U(−1, 1) with the bounds of :func:`perturbation_bounds`;
    each row i of H is divided by k_i ~ U(1 − Δḡ, 1 + Δḡ), so that for the full-row-rank
    gr the product gr ĝr⁺ = diag(k) satisfies Assumption 5.2.3 / (4.28) with bound Δḡ (E7:
    Δḡr = 0.2; E5: Δḡq = 0.1).

    Parameters
    ----------
    assumed : AssumedCoefficients, AssumedModel6Dof or AssumedModelLongitudinal
    seed : int
        Seed of ``numpy.random.default_rng``; same seed, same perturbation.
    magnitudes : dict, optional
        Bounds by name (default :data:`TABLE_5_1`; use :data:`TABLE_4_1` for chapter 4).
    min_relative : float
        Relative floor of the coefficient bounds, in [0, 1] (default 0.2).
    delta_g_bar : float
        Control-effectiveness bound Δḡ, in [0, 1).
    inertia_relative : float
        Relative floor of the inertia bounds, in [0, 1) (default 0: Table 5.1 as printed).

    Returns
    -------
    Same type as ``assumed``.
    """
    if not (0.0 <= delta_g_bar < 1.0):
        raise ValueError(f"delta_g_bar = {delta_g_bar!r} must be in [0, 1)")
    if isinstance(assumed, AssumedCoefficients):
        coeffs, rebuild = assumed, None
    elif isinstance(assumed, (AssumedModel6Dof, AssumedModelLongitudinal)):
        coeffs, rebuild = assumed.coeffs, assumed
    else:
        raise ValueError("assumed must be AssumedCoefficients, AssumedModel6Dof or "
                         f"AssumedModelLongitudinal, got {type(assumed).__name__}")
    rng = np.random.default_rng(seed)
    bounds = perturbation_bounds(coeffs, magnitudes, min_relative, inertia_relative)
    values = coeffs.scalar_items()
    # Draw in a fixed (sorted) order so results do not depend on dict order.
    new = {name: values[name] + bounds[name] * rng.uniform(-1.0, 1.0)
           for name in sorted(bounds)}
    k = rng.uniform(1.0 - delta_g_bar, 1.0 + delta_g_bar, size=3)
    out = coeffs.with_scalars(new, H=coeffs.H / k[:, None])
    if rebuild is None:
        return out
    return type(rebuild)(out, rebuild.known.vehicle)


def assumed_models_at_trim(mach: float = 6.0, h_ft: float = 80_000.0, model=None, **fit_kw):
    """Trim the 6-DOF truth, fit the assumed coefficients there and build both models.

    Returns
    -------
    (GhvTrim, AssumedModel6Dof, AssumedModelLongitudinal, FitReport)
    """
    from ghv_ros.models.ghv.six_dof import Ghv6Dof
    from ghv_ros.models.ghv.trim import trim_level

    model = Ghv6Dof() if model is None else model
    tr = trim_level(mach, h_ft, model)
    coeffs, report = fit_assumed_coefficients(
        tr.mach, tr.x[sx.VT], tr.h_ft, tr.x[sx.ALPHA], tr.u[:4], vehicle=model.vehicle, aero=model.aero,
        **fit_kw)
    return (tr, AssumedModel6Dof(coeffs, model.vehicle),
            AssumedModelLongitudinal(coeffs, model.vehicle), report)


def _main() -> None:  # pragma: no cover - manual report
    tr, m6, _, rep = assumed_models_at_trim()
    print(rep.summary())
    for k, v in m6.coeffs.scalar_items().items():
        print(f"  {k:13s} = {v:+.6e}")
    print("  H (ft/rad) =\n", np.array2string(m6.coeffs.H, precision=4))


if __name__ == "__main__":  # pragma: no cover
    _main()
