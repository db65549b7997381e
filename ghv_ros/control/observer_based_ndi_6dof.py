"""Observer-based NDI adaptive Euler-angle law of chapter 5, (5.24)-(5.67), section 5.3.

VT, Φ = [φ, θ, ψ] and xr = [p, q, r] are measured; xa = [β, α] is replaced by the estimate
x̂a from an estimator (``ghv_ros.estimation``): the law is evaluated at xc = [VT, Φ, x̂a, xr]
(5.19). Per controller sample:

    xr,d = sat_x̄r,d(AΦ⁻¹(Φ̇*d + KΦ eΦ)),  Φ̇d per (5.33)           (5.31)-(5.34) (EulerRateCommand)
    ẋr,m = Am xr,m + Bm xr,d,  er = xr,m − xr,  eΦ = Φd − Φ       (5.24)-(5.26)
    u    = ĝr⁺(xc)[−f̂r(xc) + ẋr,m + (Kr + Kr1(xc)) er + eΦ + ν]  (5.41), ν = Ŵᵀ b(xc) (5.60)
    Ŵ̇   = ΓW ProjM(Ŵ, b(xc)(er + 2(x̂r − xr))ᵀ)                   (5.65)
    Kr1  = 5 γ η̄rᵀ η̄r I3                                          (5.125), η̄r of (5.121)

with the basis (5.57) and the aero-angle bound Xa(t) of Lemma 5.5.1 (5.101)-(5.105).

Weight normalisation (deviation, same reason as chapter 4, see
``observer_based_ndi_longitudinal``): column j of Ŵ is scaled by the known Îjj, i.e.
ν_j = Ŵ′ᵀ_j b / Îjj and Ŵ′̇ = ΓW ProjM(Ŵ′, b (er + 2(x̂r − xr))ᵀ Î_d⁻¹), Î_d = diag(Îx, Îy, Îz):
the printed law with the column gain ΓW/Îjj² on the printed weights. With the printed
scaling q̄S ≈ 5.3e6 lbf and ΓW = 1e-5 would give T·ΓW·b² ≈ 3e6 at T = 0.01 s.

Surface limit (deviation, in the spirit of the project's velocity-level component for
E1-E3): on this package's truth GHV a β or yaw-rate demand can ask for more yaw acceleration
than ±30 deg of surface gives; clipping the minimum-norm u element-wise then turns the yaw
demand into large spurious roll/pitch moments and the run diverges (measured: the E9 2.5 deg
β doublets). The rate law therefore splits (5.41) into

    u_hold = ĝr⁺(−f̂r + ν + d_q e_q),   u_acc = ĝr⁺(d_p e_p + d_r e_r),

where d = ẋr,m + (Kr + Kr1)er + eΦ is the acceleration demand (e_p, e_q, e_r unit vectors),
and commands u_hold + λ u_acc with the largest λ ∈ [0, 1] keeping every surface within the
limit. The pitch demand is never scaled: with the former 12 ft aft c.g. the pitch axis was
open-loop unstable (λ ≈ +2.1 1/s) and scaling it with the lateral demand lost pitch control
in the same E9 run (with the c.g. at the reference centre the short period is stable,
−0.147 ± 2.15j, but the rule is kept: pitch holds the trim and the α command).
λ = 1, i.e. the printed law, whenever the law is within the limits; if u_hold alone is
outside, u is clipped. While λ < 1 the adaptive law is frozen (the error is then due to the
limit, not to model error). ``surface_limit=None`` gives the printed law unchanged.

Units: rad, rad/s, ft/s, ft, slug·ft², lbf/ft²; surfaces rad.
"""

from __future__ import annotations

import math

import numpy as np

from .adaptive_estimates import AdaptiveEstimates
from .observer_based_ndi_longitudinal import projection_active
from .inversion import right_inverse
from .reference_model import ReferenceModel
from .validation import as_vector, diagonal_positive, positive_scalar, scalar_in

#: length of b(xc) of (5.57): MT (3), q̄S (1), q̄S/(2VT) xr (3), frr (4), q̄S x̂a^(1..3) (6)
RATE_BASIS_SIZE = 17
LBM_FT2_TO_SLUG_FT2 = 1.0 / 32.174048556430446


def attitude_kinematics(phi: float, theta: float) -> np.ndarray:
    """AΦ of Φ̇ = AΦ xr (5.27), (1.31), shape (3, 3)."""
    sp, cp, tt, sec = math.sin(phi), math.cos(phi), math.tan(theta), 1.0 / math.cos(theta)
    return np.array([[1.0, tt * sp, tt * cp], [0.0, cp, -sp], [0.0, sp * sec, cp * sec]])


def rate_basis(MT, qbar: float, VT: float, xr, beta_hat: float, alpha_hat: float,
               S: float) -> np.ndarray:
    """b(xc) of (5.57), shape (17,) (not normalised).

    [MTᵀ, q̄S, (q̄S/(2VT)) xrᵀ, frrᵀ, q̄S x̂a⁽¹⁾ᵀ, q̄S x̂a⁽²⁾ᵀ, q̄S x̂a⁽³⁾ᵀ] with
    frr = [pq, qr, pr, p² − r²] (5.39) and x̂a⁽ⁱ⁾ = [β̂ⁱ, α̂ⁱ] (5.58). b1 = entries 0-6 (5.63),
    b2 = entries 7-16 (5.64).
    """
    p, q, r = (float(v) for v in xr)
    qs = qbar * S
    return np.concatenate([
        np.asarray(MT, dtype=float).reshape(3), [qs], qs / (2.0 * VT) * np.array([p, q, r]),
        [p * q, q * r, p * r, p * p - r * r],
        qs * np.array([beta_hat, alpha_hat, beta_hat**2, alpha_hat**2, beta_hat**3,
                       alpha_hat**3])])


def largest_feasible_scale(u_hold: np.ndarray, u_acc: np.ndarray, limit: float) -> float:
    """Largest λ ∈ [0, 1] with |u_hold + λ u_acc| ≤ limit element-wise (0 if u_hold is outside)."""
    if np.any(np.abs(u_hold) > limit):
        return 0.0
    lam = 1.0
    for hold, acc in zip(u_hold, u_acc):
        if acc != 0.0:
            room = (limit - hold) if acc > 0.0 else (-limit - hold)
            lam = min(lam, room / acc)
    return max(0.0, lam)


class EulerRateCommand:
    """Desired body rates xr,d from an Euler-angle trajectory Φ*d with rate limits, (5.30)-(5.34).

    Φd = Φ*d + δ; δ̇(i) = 0 while element i of the demand AΦ⁻¹(Φ̇*d + KΦeΦ) is inside
    ±x̄r,d(i), and δ̇(i) = −KΦ(i,i)eΦ(i) − Φ̇*d(i) while it is saturated (5.33); forward Euler.

    Parameters
    ----------
    k_phi : array_like, shape (3, 3)
        Diagonal KΦ > 0, 1/s (E7: 5·I3).
    rate_limit : array_like, shape (3,)
        x̄r,d > 0, rad/s.
    dt : float
        Sample time, s.
    """

    def __init__(self, k_phi, rate_limit, dt: float):
        self.k_phi = np.diag(diagonal_positive("k_phi", k_phi, 3))
        self.rate_limit = as_vector("rate_limit", rate_limit, 3)
        if np.any(self.rate_limit <= 0):
            raise ValueError("rate_limit must be > 0 for p, q and r")
        self.dt = positive_scalar("dt", dt)
        self.offset = np.zeros(3)
        self.last: dict = {}

    def step(self, phi_star, phi_star_dot, Phi) -> np.ndarray:
        """Return xr,d (3,) rad/s and advance Φd; Φ*d, Φ̇*d, Φ measured (3,) rad, rad/s."""
        phi_star = np.asarray(phi_star, dtype=float).reshape(3)
        phi_star_dot = np.asarray(phi_star_dot, dtype=float).reshape(3)
        Phi = np.asarray(Phi, dtype=float).reshape(3)
        phi_d = phi_star + self.offset
        e_phi = phi_d - Phi                                              # (5.26)
        a_phi = attitude_kinematics(Phi[0], Phi[1])
        demand = np.linalg.solve(a_phi, phi_star_dot + self.k_phi * e_phi)   # (5.31)
        sat = np.abs(demand) > self.rate_limit
        x_rd = np.clip(demand, -self.rate_limit, self.rate_limit)         # (5.34)
        phi_d_dot = np.where(sat, -self.k_phi * e_phi, phi_star_dot)      # (5.33)
        self.offset = self.offset + self.dt * (phi_d_dot - phi_star_dot)
        self.last = {"phi_d": phi_d, "e_phi": e_phi, "x_rd": x_rd,
                     "saturated": sat.astype(float)}
        return x_rd


class AeroAngleBound:
    """Xa(t) ≥ |xa(t)|, xa = [β, α], of Lemma 5.5.1, (5.101)-(5.105).

    Ẋa = Aa,max Xa + va,max(t), Xa(0) = |x̂a(0)| + x̃a,max, advanced exactly per sample
    (Aa,max is diagonal) with va,max held.

    Parameters
    ----------
    coeffs : AssumedCoefficients
        Ĉ values (CY0, CY1, CL0, CL1 used).
    bounds : dict
        ΔC̄ by name (Table 5.1 style: CY0, CY1, CL0, CL1).
    vt_min_fps : float
        VT,min, ft/s.
    d_beta : float
        dβ > 1 of (5.22) (E7: 1.2).
    mass_slug, S_ft2 : float
        Known mass, area.
    xa_hat0, xa_err0_max : array_like, shape (2,)
        x̂a(0) and x̃a,max (E7: [0.5, 1] deg), rad.
    dt : float
        Sample time, s.
    eps_bar : tuple of 2 floats
        ε̄Y, ε̄L of (5.10) (fit residual bounds; default 0).
    """

    def __init__(self, coeffs, bounds: dict, vt_min_fps, d_beta, mass_slug, S_ft2,
                 xa_hat0, xa_err0_max, dt, eps_bar=(0.0, 0.0)):
        self.d_beta = scalar_in("d_beta", d_beta, 1.0, 100.0)
        cy0, cy1 = coeffs.CY
        cl0, cl1 = coeffs.CL
        if not (cl1 > 0.0 > cy1):
            raise ValueError("Lemma 5.5.1 needs CL1 > 0 > CY1 (Assumption 5.2.1); "
                             f"got the assumed CL1 = {float(cl1)!r}, CY1 = {float(cy1)!r}")
        sgn = lambda v: math.copysign(1.0, v)  # noqa: E731
        # (5.103) as printed: |ĈY1 + ΔC̄Y1| and |ĈL1 − ΔC̄L1|, the smallest |CY1|, |CL1| the
        # bounds allow (ĈY1 < 0 < ĈL1): the slowest decay, so that Xa bounds |xa|
        self.k_beta = abs(cy1 + float(bounds.get("CY1", 0.0))) / self.d_beta
        self.k_alpha = abs(cl1 - float(bounds.get("CL1", 0.0)))
        if self.k_beta <= 0 or self.k_alpha <= 0:
            raise ValueError("the CY1 and CL1 bounds must leave a decaying Aa,max (5.103)")
        self.cy0 = abs(cy0 + float(bounds.get("CY0", 0.0)) * sgn(cy0)) + float(eps_bar[0])
        self.cl0 = abs(cl0 + float(bounds.get("CL0", 0.0)) * sgn(cl0)) + float(eps_bar[1])
        self.vt_min = positive_scalar("vt_min_fps", vt_min_fps)
        self.m = positive_scalar("mass_slug", mass_slug)
        self.S = positive_scalar("S_ft2", S_ft2)
        self.dt = positive_scalar("dt", dt)
        self.X = np.abs(as_vector("xa_hat0", xa_hat0, 2)) + as_vector("xa_err0_max", xa_err0_max, 2)
        s = math.sqrt(self.d_beta**2 - 1.0)
        self.rate_map = np.array([[1.0, 0.0, 1.0], [s, 1.0, s]])       # (5.104)

    def step(self, rho, VT, qbar, g, thrust_norm, xr) -> np.ndarray:
        """Return Xa = [Xβ, Xα] (rad) at this sample and advance it."""
        x_now = self.X.copy()
        scale = 0.5 * rho * self.vt_min**2 * self.S / (self.m * self.vt_min)
        k = scale * np.array([self.k_beta, self.k_alpha])                 # −Aa,max (5.103)
        common = self.m * g + thrust_norm
        f_bar = np.array([(qbar * self.S * self.cy0 + common) / (self.m * VT),
                          self.d_beta * (qbar * self.S * self.cl0 + common) / (self.m * VT)])
        v = f_bar + self.rate_map @ np.abs(np.asarray(xr, dtype=float))
        e = np.exp(-k * self.dt)
        self.X = e * self.X + (1.0 - e) / k * v
        return x_now


class ObserverBasedRateLaw:
    """Rate loop of (5.41), (5.65) with the time-varying gain (5.125); shared with chapter 6 (6.9).

    Parameters
    ----------
    assumed : AssumedModel6Dof
        Assumed (perturbed) model: f̂r = f_v, ĝr = g_v at xc.
    bounds : dict
        Table 5.1 bounds by name (inertias as ``<I>_lbm_ft2``).
    Am, Bm : array_like, shape (3, 3)
        Rate reference model (5.24) (E7: −15·I3, 15·I3; E9: −10·I3, 10·I3).
    Kr : array_like, shape (3, 3)
        Diagonal gain Kr > 0 (E7: 15·I3; E9 Kv = diag(5, 10, 5)).
    gamma_w : array_like, shape (17,)
        Diagonal of ΓW (5.144), applied to the inertia-normalised weights.
    w_bound : float
        Column norm bound of Ŵ′.
    gamma_tv : float
        γ ≥ 0 of (5.125) (0: Kr1 off).
    delta_g_bar : float
        Δḡr (5.141).
    angle_bound : AeroAngleBound
        Xa(t) of Lemma 5.5.1.
    dt : float
        Sample time, s.
    surface_limit : float or None
        Surface position limit of the direction-preserving scaling (module docstring), rad
        (default 30 deg, the actuator limit); None: the printed law without scaling.
    """

    def __init__(self, assumed, bounds: dict, Am, Bm, Kr, gamma_w, w_bound: float,
                 gamma_tv: float, delta_g_bar: float, angle_bound: AeroAngleBound, dt: float,
                 surface_limit: float | None = math.radians(30.0)):
        self.assumed = assumed
        self.surface_limit = None if surface_limit is None else \
            scalar_in("surface_limit", surface_limit, 0.0, math.pi / 2)
        self.dt = positive_scalar("dt", dt)
        self.reference = ReferenceModel(Am, Bm, self.dt)
        if self.reference.p != 3:
            raise ValueError("Am must be 3x3 (p, q, r)")
        self.Kr = np.diag(diagonal_positive("Kr", Kr, 3))
        gw = as_vector("gamma_w", gamma_w, RATE_BASIS_SIZE)
        self.estimates = AdaptiveEstimates(RATE_BASIS_SIZE, 3, 4, np.diag(gw), w_bound)
        self.gamma_tv = scalar_in("gamma_tv", gamma_tv, 0.0, 1e6, low_open=False)
        self.delta_g_bar = scalar_in("delta_g_bar", delta_g_bar, 0.0, 1.0, low_open=False,
                                     high_open=True)
        if not isinstance(angle_bound, AeroAngleBound):
            raise ValueError("angle_bound must be an AeroAngleBound")
        self.angle_bound = angle_bound
        c = assumed.coeffs
        self.vehicle = assumed.known.vehicle
        self.i_hat = c.inertia_matrix
        self.i_hat_inv = np.linalg.inv(self.i_hat)
        self.i_diag = np.array([c.Ix, c.Iy, c.Iz])
        d = {k: float(bounds.get(f"{k}_lbm_ft2", 0.0)) * LBM_FT2_TO_SLUG_FT2
             for k in ("Ix", "Iy", "Iz", "Ixz")}
        d_i = np.array([[d["Ix"], 0.0, d["Ixz"]], [0.0, d["Iy"], 0.0], [d["Ixz"], 0.0, d["Iz"]]])
        self.i_low_inv = np.abs(np.linalg.inv(self.i_hat - d_i))
        sgn = lambda v: math.copysign(1.0, v)  # noqa: E731
        # |Ĉik + ΔC̄ik sign Ĉik|, k = 2, 3, of (5.121)
        self.coef_bound = {}
        for base in ("Cl", "Cm", "Cn"):
            coef = getattr(c, base)
            self.coef_bound[base] = np.array(
                [abs(coef[k] + float(bounds.get(f"{base}{k}", 0.0)) * sgn(coef[k]))
                 for k in (2, 3)])
        self.last: dict = {}

    def eta_bar(self, xc, qbar: float, X, nu2) -> np.ndarray:
        """η̄r(t) of (5.121), shape (3,), rad/s² (element-wise magnitude bound of ηr (5.67))."""
        c = self.assumed.coeffs
        v = self.vehicle
        beta, alpha = xc[4], xc[5]
        qs = qbar * v.S_ft2
        def tb(base, ang, big):
            return sum(self.coef_bound[base][j] * abs(ang**k + big**k)
                       for j, k in enumerate((2, 3)))
        first = self.i_low_inv @ (qs * np.array([v.b_ft * tb("Cl", beta, X[0]),
                                                 v.c_ft * tb("Cm", alpha, X[1]),
                                                 v.b_ft * tb("Cn", beta, X[0])]))
        omega = xc[6:9]
        gyro = self.i_hat_inv @ (-np.cross(omega, self.i_hat @ omega))   # Î⁻¹ÎM frr
        poly = np.array([v.b_ft * sum(c.Cl[i] * beta**i for i in (1, 2, 3)),
                         v.c_ft * sum(c.Cm[i] * alpha**i for i in (1, 2, 3)),
                         v.b_ft * sum(c.Cn[i] * beta**i for i in (1, 2, 3))])
        second = np.abs(-gyro - self.i_hat_inv @ (qs * poly) + nu2)
        return first + self.delta_g_bar * second

    def step(self, x_rd, xc, throttle: float, e_phi=None, xr_hat=None) -> np.ndarray:
        """One sample: surfaces (4,) rad from the desired rates x_rd (3,) rad/s at xc (12,).

        ``e_phi`` (3,) rad is the attitude error added to the pseudo-control (5.41) (None for
        (6.9), which has none); ``xr_hat`` (3,) is the estimator's rate estimate for (5.65)
        (None: x̂r = xr).
        """
        xc = np.asarray(xc, dtype=float).reshape(12)
        v = self.vehicle
        VT, h, xr = xc[0], xc[11], xc[6:9]
        qbar, g = self.assumed.known.condition(VT, h)
        ft, mt = self.assumed.known.thrust(throttle, qbar)
        xm, xm_dot = self.reference.step(x_rd)                          # (5.24)
        e_r = xm - xr                                                   # (5.25)
        b = rate_basis(mt, qbar, VT, xr, xc[4], xc[5], v.S_ft2)
        W = self.estimates.W_hat
        nu = (W.T @ b) / self.i_diag                                    # (5.60), normalised
        nu2 = (W[7:].T @ b[7:]) / self.i_diag                           # (5.62)
        rho = 2.0 * qbar / (VT * VT)
        X = self.angle_bound.step(rho, VT, qbar, g, float(np.linalg.norm(ft)), xr)
        eta = self.eta_bar(xc, qbar, X, nu2)
        k_r1 = 5.0 * self.gamma_tv * float(eta @ eta)                   # (5.125)
        f_v, g_v = self.assumed.velocity_level(xc, throttle)
        demand = xm_dot + (self.Kr + k_r1) * e_r
        if e_phi is not None:
            demand = demand + np.asarray(e_phi, dtype=float).reshape(3)
        pseudo = -f_v + nu + demand                                      # bracket of (5.41)
        # pitch first: its demand is never scaled (module docstring)
        u_hold = right_inverse(g_v, nu - f_v + demand * np.array([0.0, 1.0, 0.0]))
        u_acc = right_inverse(g_v, demand * np.array([1.0, 0.0, 1.0]))
        lam = 1.0 if self.surface_limit is None else \
            largest_feasible_scale(u_hold, u_acc, self.surface_limit)
        u = u_hold + lam * u_acc                                         # (5.41) when λ = 1
        if self.surface_limit is not None:
            u = np.clip(u, -self.surface_limit, self.surface_limit)
        if lam >= 1.0:
            obs = np.zeros(3) if xr_hat is None else 2.0 * (np.asarray(xr_hat, float) - xr)
            # (5.65), normalised columns (module docstring)
            self.estimates.advance(np.outer(b, (e_r + obs) / self.i_diag), None, self.dt)
        self.last = {"allocation_scale": lam, "x_rm": xm, "e_r": e_r, "nu": nu, "nu1": nu - nu2, "nu2": nu2,
                     "k_r1": k_r1,
                     "eta_bar_r": eta, "xa_bound": X, "pseudo_control": pseudo,
                     "w_col_norms": np.linalg.norm(W, axis=0),
                     "projection_active": float(projection_active(self.estimates))}
        return u


class ObserverBasedNDI6Dof:
    """Chapter 5 controller: Euler-angle command selection (5.31)-(5.34) + rate law (5.41).

    Parameters
    ----------
    command : EulerRateCommand
    rate_law : ObserverBasedRateLaw
        Both with the same sample time.
    """

    def __init__(self, command: EulerRateCommand, rate_law: ObserverBasedRateLaw):
        if abs(command.dt - rate_law.dt) > 1e-12:
            raise ValueError("command and rate_law must share dt")
        self.command = command
        self.rate_law = rate_law
        self.dt = command.dt
        self.last: dict = {}

    def step(self, phi_star, phi_star_dot, x_meas, beta_hat: float, alpha_hat: float,
             throttle: float, xr_hat=None) -> np.ndarray:
        """One sample: surfaces (4,) rad.

        Parameters
        ----------
        phi_star, phi_star_dot : array_like, shape (3,)
            Ideal desired Euler angles Φ*d (rad) and rates (rad/s).
        x_meas : array_like, shape (12,)
            Measured state in ``Ghv6Dof.state_names`` order; its β, α entries are ignored
            and replaced by β̂, α̂ (xc of (5.19)).
        beta_hat, alpha_hat : float
            Aerodynamic-angle estimates, rad.
        throttle : float
            Throttle held over the sample.
        xr_hat : array_like, shape (3,), optional
            Estimator body rates for (5.65).
        """
        xc = np.array(x_meas, dtype=float).reshape(12)
        xc[4], xc[5] = beta_hat, alpha_hat
        x_rd = self.command.step(phi_star, phi_star_dot, xc[1:4])
        e_phi = self.command.last["e_phi"]
        u = self.rate_law.step(x_rd, xc, throttle, e_phi=e_phi, xr_hat=xr_hat)
        self.last = {**self.command.last, **self.rate_law.last}
        return u
