"""Nonlinear observer of section 5.4 (6-DOF GHV, y = [VT, Φ, xr], xa = [β, α] unmeasured).

Observer state x̂ = [V̂T, Φ̂, x̂a, x̂r] (5.69), y − Cx̂ = [VT − V̂T, Φ − Φ̂, xr − x̂r] (5.68),
(5.70), gains H of Appendix D.2 (rows [VT, φ, θ, ψ, β, α, p, q, r], columns [VT, φ, θ, ψ,
p, q, r]):

    dV̂T/dt = FT cos α̂ cos β̂/m − D̂(α̂)/m + ĝ1(α̂, β̂, Φ̂) + H_VT(y − Cx̂) + H_VT1 ṼT   (5.72)
    dΦ̂/dt  = AΦ x̂r + H_Φ(y − Cx̂)                                               (5.78)
    dx̂a/dt = q̄S diag(ĈY1 cos β̂/(m VT), −ĈL1/(m VT cos β̂)) x̂a + f̂′a(xc)
             + B(x̂a) x̂r + H_a(y − Cx̂)                                           (5.82)
    dx̂r/dt = ẋr,m + (Kr + Kr1) er + eΦ + H_r(y − Cx̂) + H_r1 x̃r                    (5.87)

with xc = [VT, Φ, x̂a, xr] (measured VT, Φ, xr), B the rows 4-5 of gp (1.51) at x̂a, AΦ
(1.31) at the measured Φ, ṼT = V̂T − VT, x̃r = x̂r − xr. Time-varying gains (5.123)-(5.125):
H_VT1 = −γ η̄VT², H_r1 = −(5/2) γ η̄rᵀη̄r I₃, Kr1 = 5 γ η̄rᵀη̄r I₃ (Kr1 reported for the
controller), with η̄VT (5.120) and η̄r (5.121) on the aerodynamic-angle bound Xa(t) of
Lemma 5.5.1, integrated here:

    Ẋa = Aa,max Xa + va,max(t),  Xa(0) = |x̂a(0)| + x̃a,max            (5.101)-(5.105)

Angular-rate prediction: as in the longitudinal observer, (5.87) equals the assumed-model
prediction f̂r(xc) + ĝr(xc) u − ν when the control law (5.41) is applied;
:meth:`SixDofObserver.step` uses (5.87) when the controller passes
:class:`RateControllerTerms`, otherwise the assumed-model form with the applied surfaces
(ν, default 0, from an adaptive controller).

HO of (5.92)-(5.93) is evaluated every sample at xc with the estimated coefficients (Ĉl1,
Ĉm1, Ĉn1 in place of the unknown ones) and its eigenvalues reported in the diagnostics.
Gains: ``"D2"`` as printed (default; HO Hurwitz at the Mach 6 trim, max Re λ = −0.226 1/s)
or ``"D2_sign_adapted"`` (see :mod:`ghv_ros.estimation.observer_gains`). γ, VT,min and ε̄L, ε̄Y are config parameters
(the text does not give γ). The bound Xa(t) of Lemma 5.5.1 is very conservative (about
25-45 deg for β and α at the Mach 6 trim: the 1/dβ factor and the |p|, |r| terms of
(5.104)), giving η̄VT ≈ 260-450 ft/s², hence the default γ = 1e-4 (H_VT1 ≈ −7 to −20 1/s).
(5.121) is read as in the longitudinal observer, with Î_M frr(xr) = −ω × Îω. RK4
sub-steps as the longitudinal observer. The same moment-bias caveat applies (Ĉl0, Ĉm0,
C̄m,δ, Ĉn0 are absorbed by the adaptive weights of the closed loop).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from ghv_ros.estimation.batch_model import SixDofBatch
from ghv_ros.estimation.interface import (EstimateOutput, altitude_for_qbar, fill_full_state,
                                          measured_vector, split_input)
from ghv_ros.estimation.observer_gains import (adapt_coupling_signs_6dof, d2_gains, validate_gain_choice,
                                               hurwitz_diagnostics, n_rk4_substeps as _n_substeps)
from ghv_ros.models.ghv.assumed_model import TABLE_5_1, AssumedModel6Dof, perturbation_bounds
from ghv_ros.models.ghv.state import (AERO_ANGLES, BETA, BODY_RATES, EULER, FLIGHT_STATES, H,
                                      N_FLIGHT_STATES, VT)

#: where the bound Xa(t) of Lemma 5.5.1 ((5.101)-(5.105)) sits in the integrated vector [x̂, Xa]
_XA_BOUND = slice(N_FLIGHT_STATES, N_FLIGHT_STATES + 2)

__all__ = ["SixDofObserverConfig", "SixDofObserver", "RateControllerTerms"]

CHANNELS = ("airspeed", "phi", "theta", "psi", "p", "q", "r")
_C = np.zeros((7, 9))  # C of (5.70)
_C[0, 0] = 1.0
_C[1:4, 1:4] = np.eye(3)
_C[4:7, 6:9] = np.eye(3)


class RateControllerTerms(NamedTuple):
    """Controller signals of (5.87) at the sample time.

    xr_m_dot : (3,)  ẋr,m of the rate reference model, rad/s²
    e_r : (3,)       er = xr,m − xr, rad/s
    e_phi : (3,)     eΦ, rad
    k_r : (3, 3)     the constant gain Kr (the observer adds its Kr1), 1/s
    """

    xr_m_dot: np.ndarray
    e_r: np.ndarray
    e_phi: np.ndarray
    k_r: np.ndarray


@dataclass
class SixDofObserverConfig:
    """Parameters of the section 5.4 observer.

    Attributes
    ----------
    gains : ndarray (9, 7) or str
        ``"D2"`` (Appendix D.2 as printed, default), ``"D2_sign_adapted"`` or an array.
    gamma : float
        γ >= 0 of (5.123)-(5.125) (not given in the text; 0 disables them).
    xa0_rad : (2,)
        x̂a(0) = [β̂(0), α̂(0)], rad (E7: truth + [0.1, 0.5] deg).
    xa_tilde0_max_rad : (2,)
        x̃a(t0)max of Assumption 5.2.5, rad (E7: [0.5, 1] deg), > 0.
    vt_min_fps : float
        VT,min, ft/s.
    d_beta : float
        dβ > 1 of Assumption 5.2.4 (E7: 1.2).
    delta_g_bar : float
        Δḡr in [0, 1) (E7: 0.2).
    eps_bar_L, eps_bar_Y : float
        ε̄L, ε̄Y of (5.105), >= 0 (the fit residual bounds; default 0).
    bounds : dict
        ΔC̄ and ΔĪ by name as :data:`TABLE_5_1`.
    period_s, n_substeps, h_ft
        As :class:`~ghv_ros.estimation.longitudinal_observer.LongitudinalObserverConfig`.
    """

    gains: object = "D2"
    gamma: float = 1e-4
    xa0_rad: tuple = (0.0, 0.0)
    xa_tilde0_max_rad: tuple = (math.radians(0.5), math.radians(1.0))
    vt_min_fps: float = 5000.0
    d_beta: float = 1.2
    delta_g_bar: float = 0.2
    eps_bar_L: float = 0.0
    eps_bar_Y: float = 0.0
    bounds: dict = field(default_factory=lambda: dict(TABLE_5_1))
    period_s: float = 0.01
    n_substeps: int = 1
    h_ft: float = 80_000.0

    def validate(self) -> None:
        validate_gain_choice(self.gains, ("D2", "D2_sign_adapted"), (9, 7), self.gamma)
        xa0 = np.asarray(self.xa0_rad, dtype=float)
        if xa0.shape != (2,) or not np.all(np.abs(xa0) <= math.radians(30)):
            raise ValueError(f"xa0_rad = {self.xa0_rad!r} must be 2 angles within ±30 deg")
        xm = np.asarray(self.xa_tilde0_max_rad, dtype=float)
        if xm.shape != (2,) or not np.all((xm > 0) & (xm < math.radians(30))):
            raise ValueError(f"xa_tilde0_max_rad = {self.xa_tilde0_max_rad!r} must be 2 "
                             "values in (0, 30 deg)")
        if not (0.0 < self.vt_min_fps < 30_000.0):
            raise ValueError(f"vt_min_fps = {self.vt_min_fps!r} must be in (0, 30000) ft/s")
        if not (1.0 < self.d_beta < 10.0):
            raise ValueError(f"d_beta = {self.d_beta!r} must be in (1, 10)")
        if not (0.0 <= self.delta_g_bar < 1.0):
            raise ValueError(f"delta_g_bar = {self.delta_g_bar!r} must be in [0, 1)")
        for name in ("eps_bar_L", "eps_bar_Y"):
            v = getattr(self, name)
            if not (v >= 0.0 and math.isfinite(v)):
                raise ValueError(f"{name} = {v!r} must be finite and >= 0")
        if not (0.0 < self.period_s <= 1.0):
            raise ValueError(f"period_s = {self.period_s!r} must be in (0, 1] s")
        if not (1 <= int(self.n_substeps) <= 1000):
            raise ValueError(f"n_substeps = {self.n_substeps!r} must be in [1, 1000]")
        if not (-16_000.0 <= self.h_ft <= 280_000.0):
            raise ValueError(f"h_ft = {self.h_ft!r} must be in [-16000, 280000] ft")


def _signed(c: float, d: float) -> float:
    """Ĉ + ΔC̄ sign(Ĉ): the coefficient pushed away from zero by its bound."""
    return c + d * math.copysign(1.0, c)


class SixDofObserver:
    """Section 5.4 observer as a component.

    Parameters
    ----------
    config : SixDofObserverConfig
    assumed : AssumedModel6Dof
    """

    channels = CHANNELS

    def __init__(self, config: SixDofObserverConfig, assumed: AssumedModel6Dof):
        config.validate()
        if not isinstance(assumed, AssumedModel6Dof):
            raise ValueError("assumed must be an AssumedModel6Dof")
        self.config = config
        self.assumed = assumed
        self.period_s = float(config.period_s)
        c = assumed.coeffs
        if isinstance(config.gains, str):
            g = d2_gains()
            self.gains = g if config.gains == "D2" else adapt_coupling_signs_6dof(
                g, c.Cm[1], c.Cn[1], float(config.xa0_rad[1]))
        else:
            self.gains = np.array(config.gains, dtype=float)
        self._d = perturbation_bounds(c, config.bounds)
        v = assumed.known.vehicle
        self._m, self._s, self._b, self._cbar = v.mass_slug, v.S_ft2, v.b_ft, v.c_ft
        d = self._d
        d_i = np.array([[d.get("Ix", 0.0), 0.0, d.get("Ixz", 0.0)],
                        [0.0, d.get("Iy", 0.0), 0.0],
                        [d.get("Ixz", 0.0), 0.0, d.get("Iz", 0.0)]])  # ΔĪ of (5.121)
        self._i_hat = c.inertia_matrix
        self._i_inv = np.linalg.inv(self._i_hat)
        i_low = self._i_hat - d_i
        if not np.all(np.linalg.eigvalsh(i_low) > 0):
            raise ValueError("Î − ΔĪ must be positive definite (inertia bounds too large)")
        self._i_low_inv = np.linalg.inv(i_low)
        self._batch = SixDofBatch(c, v)
        self._rows = np.zeros((3, N_FLIGHT_STATES))
        self.x_hat = None  # (9,) [V̂T, Φ̂, x̂a, x̂r]
        self.xa_bound = None  # Xa(t) of Lemma 5.5.1, (2,) rad
        self.n_substeps_used = 0
        self._t = None

    # -- bounds ------------------------------------------------------------------------------
    def _eta_bars(self, xa_hat, xa_bound, xr, qbar, nu2) -> tuple[float, np.ndarray]:
        """(η̄VT (5.120) ft/s², η̄r (5.121) (3,) rad/s²)."""
        c, d = self.assumed.coeffs, self._d
        qs = qbar * self._s
        beta_h, alpha_h = float(xa_hat[0]), float(xa_hat[1])
        xb, xa = float(xa_bound[0]), float(xa_bound[1])
        eta_vt = qs / self._m * (d.get("CD1", 0.0) * xa + (c.CD[2] + d.get("CD2", 0.0)) * xa * xa
                                 - c.CD[2] * alpha_h * alpha_h)
        s = np.zeros(3)
        for i in (2, 3):
            s[0] += self._b * abs(_signed(c.Cl[i], d.get(f"Cl{i}", 0.0))) * (abs(beta_h) ** i
                                                                              + xb ** i)
            s[1] += self._cbar * abs(_signed(c.Cm[i], d.get(f"Cm{i}", 0.0))) * (
                abs(alpha_h) ** i + xa ** i)
            s[2] += self._b * abs(_signed(c.Cn[i], d.get(f"Cn{i}", 0.0))) * (abs(beta_h) ** i
                                                                              + xb ** i)
        poly = np.array([self._b * sum(c.Cl[i] * beta_h ** i for i in (1, 2, 3)),
                         self._cbar * sum(c.Cm[i] * alpha_h ** i for i in (1, 2, 3)),
                         self._b * sum(c.Cn[i] * beta_h ** i for i in (1, 2, 3))])
        iw = self._i_hat @ xr
        gyro = -np.array([xr[1] * iw[2] - xr[2] * iw[1], xr[2] * iw[0] - xr[0] * iw[2],
                          xr[0] * iw[1] - xr[1] * iw[0]])  # Î_M frr(xr) = −ω × Îω (5.38)
        eta_r = np.abs(self._i_low_inv @ (qs * s)) + self.config.delta_g_bar * np.abs(
            self._i_inv @ gyro - self._i_inv @ (qs * poly) + nu2)
        return eta_vt, eta_r

    def _xa_bound_dot(self, xb, vt, xr, qbar, h, thr) -> np.ndarray:
        """(5.101)-(5.105)."""
        c, d, cfg = self.assumed.coeffs, self._d, self.config
        m, s = self._m, self._s
        rho, g = self._batch.condition(h)
        f_norm = self.assumed.known.vehicle.thrust_lbf(thr, qbar)  # ‖F_T‖, thrust along x
        qbar_min = 0.5 * rho * cfg.vt_min_fps ** 2
        k = qbar_min * s / (m * cfg.vt_min_fps)
        a_max = np.array([-abs(c.CY[1] + d.get("CY1", 0.0)) / cfg.d_beta,
                          -abs(c.CL[1] - d.get("CL1", 0.0))]) * k  # (5.103)
        f_bar = np.array([
            (qbar * s * abs(_signed(c.CY[0], d.get("CY0", 0.0)) + cfg.eps_bar_Y) + m * g + f_norm)
            / (m * vt),
            cfg.d_beta * (qbar * s * abs(_signed(c.CL[0], d.get("CL0", 0.0)) + cfg.eps_bar_L)
                          + m * g + f_norm) / (m * vt)])  # (5.105)
        w = 1.0 / math.sqrt(cfg.d_beta ** 2 - 1.0)
        ax = np.abs(xr)
        v_max = f_bar + np.array([ax[0] + ax[2], w * ax[0] + ax[1] + w * ax[2]])  # (5.104)
        return a_max * xb + v_max

    def error_matrix(self, xc12: np.ndarray, extra_diag=(0.0, 0.0)) -> np.ndarray:
        """HO of (5.92) at xc (12-state layout), (9, 9) 1/s; ``extra_diag`` = (H_VT1, h_r1)
        adds the time-varying gains (h_r1 on the three rate rows)."""
        c = self.assumed.coeffs
        qbar, _ = self.assumed.known.condition(xc12[VT], xc12[H])
        qs = qbar * self._s
        vt, beta = xc12[VT], xc12[BETA]
        ho = -self.gains @ _C
        ho[0, 4:6] = qs / self._m * np.array([0.0, -c.CD[1]])  # HO(1, 3)
        gp = self.assumed.kinematics(xc12)
        ho[1:4, 6:9] += gp[0:3]  # AΦ − h3Φ
        ho[4:6, 4:6] = qs / (self._m * vt) * np.diag(
            [c.CY[1] * math.cos(beta), -c.CL[1] / math.cos(beta)])  # HO(3, 3)
        ho[4:6, 6:9] += gp[3:5]  # HO(3, 4) − h3a
        ho[6:9, 4:6] = self._i_inv @ (qs * np.array([[self._b * c.Cl[1], 0.0],
                                                     [0.0, self._cbar * c.Cm[1]],
                                                     [self._b * c.Cn[1], 0.0]]))  # HO(4, 3)
        ho[0, 0] += extra_diag[0]
        ho[6:9, 6:9] += extra_diag[1] * np.eye(3)
        return ho

    # -- dynamics -----------------------------------------------------------------------------
    def _rhs(self, z, y, surf, thr, h, ctrl, nu, nu2):
        """d/dt [x̂ (9,), Xa (2,)] with y (7,) held (a NaN channel gets no correction)."""
        xh, xb = z[FLIGHT_STATES], np.maximum(z[_XA_BOUND], 0.0)
        ok = np.isfinite(y)
        yh = _C @ xh
        y_used = np.where(ok, y, yh)
        innov = y_used - yh
        corr = self.gains @ innov
        vt, phi_m, xr_m = y_used[0], y_used[1:4], y_used[4:7]
        rho, _ = self._batch.condition(h)
        qbar = 0.5 * rho * vt * vt
        eta_vt, eta_r = self._eta_bars(xh[AERO_ANGLES], xb, xr_m, qbar, nu2)
        gam = self.config.gamma
        h_vt1 = -gam * eta_vt * eta_vt  # (5.123)
        er2 = float(eta_r @ eta_r)
        h_r1 = -2.5 * gam * er2  # (5.124), times I₃
        k_r1 = 5.0 * gam * er2  # (5.125), times I₃
        out = np.empty(11)
        # One ensemble-model call (SixDofBatch = AssumedModel6Dof equations, tested equal):
        # row 0 at [VT, Φ̂, x̂a] for (5.72) (q̄ from the measured VT, α̂, β̂, Φ̂ in the force
        # projections and ĝ1); row 1 at [VT, Φ, x̂a, x̂r] for AΦ(Φ) x̂r of (5.78) and
        # f̂′a(xc) + q̄S diag(..) x̂a + B(x̂a) x̂r of (5.82); row 2 at xc (5.19) for f̂r + ĝr u.
        rows = self._rows
        rows[:, VT] = vt
        rows[0, EULER] = xh[EULER]
        rows[1:3, EULER] = phi_m
        rows[:, AERO_ANGLES] = xh[AERO_ANGLES]
        rows[0:2, BODY_RATES] = xh[BODY_RATES]
        rows[2, BODY_RATES] = xr_m
        d = self._batch.xdot(rows, surf, thr, h)
        out[VT] = d[0, VT] + corr[VT] + h_vt1 * (xh[VT] - vt)
        out[EULER] = d[1, EULER] + corr[EULER]
        out[AERO_ANGLES] = d[1, AERO_ANGLES] + corr[AERO_ANGLES]
        xc = np.concatenate([rows[2], [0.0, 0.0, h]])
        if ctrl is not None:  # (5.87)
            pred = (np.asarray(ctrl.xr_m_dot, float)
                    + (np.asarray(ctrl.k_r, float) + k_r1 * np.eye(3)) @ np.asarray(ctrl.e_r, float)
                    + np.asarray(ctrl.e_phi, float))
        else:
            pred = d[2, BODY_RATES] - nu
        out[BODY_RATES] = pred + corr[BODY_RATES] + h_r1 * (xh[BODY_RATES] - xr_m)
        out[_XA_BOUND] = self._xa_bound_dot(xb, vt, xr_m, qbar, h, thr)
        return out, (eta_vt, eta_r, h_vt1, h_r1, k_r1, xc)

    def step(self, t: float, measurement: dict, u_applied,
             controller: RateControllerTerms | None = None, nu=None, nu2=None
             ) -> EstimateOutput:
        """Advance the observer to t and return the estimate.

        Parameters
        ----------
        t : float
            Sample time, s (increasing).
        measurement : dict
            Uses airspeed, phi, theta, psi, p, q, r (altitude for q̄ when present).
        u_applied : (surfaces (4,), throttle) or (5,)
        controller : RateControllerTerms, optional
            Use (5.87) with the controller's signals.
        nu, nu2 : (3,), optional
            ν = Ŵᵀb(xc) and ν2 of an adaptive controller, rad/s² (default 0).
        """
        surf, thr = split_input(u_applied)
        nu = np.zeros(3) if nu is None else np.asarray(nu, dtype=float).reshape(3)
        nu2 = np.zeros(3) if nu2 is None else np.asarray(nu2, dtype=float).reshape(3)
        h = altitude_for_qbar(measurement, self.config.h_ft)
        y = measured_vector(measurement, CHANNELS)
        if self.x_hat is None:
            if not np.all(np.isfinite(y)):
                raise ValueError(f"the first measurement must contain {CHANNELS}")
            xa0 = np.asarray(self.config.xa0_rad, dtype=float)
            self.x_hat = np.concatenate([[y[0]], y[1:4], xa0, y[4:7]])
            self.xa_bound = np.abs(xa0) + np.asarray(self.config.xa_tilde0_max_rad)  # (5.102)
        elif not float(t) > self._t:
            raise ValueError(f"t = {t!r} must increase (previous {self._t!r})")
        else:
            z = np.concatenate([self.x_hat, self.xa_bound])
            args = (y, surf, thr, h, controller, nu, nu2)
            k1, (_, _, h_vt1, h_r1, _, _) = self._rhs(z, *args)
            n_sub = _n_substeps(float(t) - self._t, self.config.n_substeps,
                                max(abs(h_vt1 - self.gains[0, 0]), abs(h_r1) + 20.0))
            self.n_substeps_used = n_sub
            dt = (float(t) - self._t) / n_sub
            for i in range(n_sub):
                if i:
                    k1, _ = self._rhs(z, *args)
                k2, _ = self._rhs(z + 0.5 * dt * k1, *args)
                k3, _ = self._rhs(z + 0.5 * dt * k2, *args)
                k4, _ = self._rhs(z + dt * k3, *args)
                z = z + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            self.x_hat, self.xa_bound = z[FLIGHT_STATES], z[_XA_BOUND]
        self._t = float(t)
        _, (eta_vt, eta_r, h_vt1, h_r1, k_r1, xc) = self._rhs(
            np.concatenate([self.x_hat, self.xa_bound]), y, surf, thr, h, controller, nu, nu2)
        innov = y - _C @ self.x_hat
        diag = hurwitz_diagnostics(self.error_matrix(xc))
        diag.update(hurwitz_diagnostics(self.error_matrix(xc, (h_vt1, h_r1)), "HO_with_tv"))
        x12, mask = fill_full_state({i: float(v) for i, v in enumerate(self.x_hat)},
                                    measurement, h)
        diag.update({"rk4_substeps": float(self.n_substeps_used),
                     "xa_bound_rad": self.xa_bound.copy(), "eta_bar_vt": eta_vt,
                     "eta_bar_r": eta_r.copy(), "H_vt1": h_vt1, "H_r1": h_r1, "K_r1": k_r1,
                     "passthrough_mask": mask, "altitude_used_ft": h})
        return EstimateOutput(x12, np.empty(0), innov, diag)
