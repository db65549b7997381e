"""Nonlinear observer of section 4.4 (longitudinal GHV, y = [VT, θ, q], α unmeasured).

Observer state x̂ = [V̂T, θ̂, α̂, q̂] (4.68), with y − Cx̂ = [VT − V̂T, θ − θ̂, q − q̂] (4.67),
(4.69) and the gain rows Hi = [h1i, h2i, h3i] of Appendix D.1:

    dV̂T/dt = FT cos α̂/m − D̂(α̂)/m − g sin γ̂ + H_VT(y − Cx̂) + H_VT1(xc) ṼT      (4.71)
    dθ̂/dt  = q̂ + H_θ(y − Cx̂)                                                   (4.77)
    dα̂/dt  = −ĈL1 q̄S/(m VT) α̂ + f̂′α(xc) + q̂ + H_α(y − Cx̂)                       (4.81)
    dq̂/dt  = q̇m + (Kq + Kq1(xc)) eq + eθ + H_q(y − Cx̂) + H_q1(xc) q̃             (4.86)

with γ̂ = θ̂ − α̂, xc = [VT, θ, α̂, q] (4.29) (measured VT, θ, q), ṼT = V̂T − VT, q̃ = q̂ − q.
The time-varying gains (4.113)-(4.115) are H_VT1 = −γ η̄VT², H_q1 = −(5/2) γ η̄q²,
Kq1 = 5 γ η̄q² (Kq1 is the controller's, reported for it in the diagnostics), with the bounds
η̄VT (4.110), η̄q (4.111) built on the α bound a(t) of Lemma 4.5.1, integrated here:

    ȧ = −|ĈL1 − ΔC̄L1| q̄(VT,min)S/(m VT,min) a + f̄′α + |q|           (4.97), (4.99)
    a(0) = |α̂(0)| + α̃0,max                                               (4.98)

Pitch-rate prediction. (4.86) is the closed-loop pitch dynamics written with the
controller's own signals (q̇m, eq, eθ, Kq + Kq1). With the control law (4.48) applied,
ĝq u = −f̂q + q̇m + (Kq + Kq1) eq + eθ + ν, so (4.86) equals f̂q(xc) + ĝq(xc) u − ν, the
assumed-model prediction with the adaptive term ν = Ŵᵀb(xc) (4.59). :meth:`step` uses
(4.86) when the controller passes its signals (:class:`PitchControllerTerms`), otherwise
the assumed-model form with the applied surfaces (and ``nu``, default 0) — the form usable
with any controller, e.g. the recorded-input runs of the tests.

Sampling: the observer is continuous-time; each sample integrates it from the previous
sample time to t with one or more RK4 steps, holding u and the measurement taken at t.

Run-time check: HO of (4.90)-(4.91) is evaluated at xc every sample with the estimated
coefficients (Ĉm1 in place of the unknown Cm1) and its eigenvalues are reported in the
diagnostics (``HO_hurwitz``, ``HO_max_real_eig``, ``HO_sym_max_eig``), never raised.

Unknowns the text leaves open (config parameters): γ of (4.113)-(4.115); VT,min of (4.97);
the altitude for q̄ when it is not measured. Choices: VT,min = 5000 ft/s (trim 5866); the
bound a(t) is conservative (about 12-14 deg at the Mach 6 trim, where α = 2.40 deg), so
η̄VT ≈ 26-42 ft/s² and γ = 0.01 (default) gives H_VT1 ≈ −7 to −17 1/s next to h1VT = 15;
γ = 1 makes the observer stiff (H_VT1 ~ −1000 1/s). (4.111)'s "|α̂ᵏ + aᵏ|" is read as
|α̂|ᵏ + aᵏ, the bound of |α̂ᵏ − αᵏ|, and its last term as Δḡq |−q̄Sc̄/Îy Σ Ĉmk α̂ᵏ + ν2|, the
factor of (gq ĝq⁻¹ − 1) in ηq (4.66). When the gains make the observer stiff, the RK4
sub-steps per sample are raised so that |λ|h <= 1 (diagnostic ``rk4_substeps``).

Observability caveat: a constant pitch-moment bias (errors in Ĉm0, C̄m,δ) is equivalent, in
(4.81)/(4.86), to an α offset of bias/Ĉm1 (0.018 of C̄m,δ is about 14 deg); in the
dissertation's closed loop the adaptive weight W2 of (4.56) absorbs it through ν. Pass the
controller's ν (or its signals) when the assumed model carries such a bias.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from ghv_ros.estimation.batch_model import LongitudinalBatch
from ghv_ros.estimation.interface import (EstimateOutput, altitude_for_qbar, fill_full_state,
                                          measured_vector, split_input)
from ghv_ros.estimation.observer_gains import (D1_GAINS, adapt_coupling_signs, validate_gain_choice,
                                               hurwitz_diagnostics, n_rk4_substeps as _n_substeps)
from ghv_ros.models.ghv.assumed_model import (TABLE_4_1, AssumedModelLongitudinal,
                                              perturbation_bounds)
from ghv_ros.models.ghv.state import (ALPHA, LON_ALPHA, LON_FLIGHT_STATES, LON_Q, LON_THETA,
                                      LON_VT, Q, THETA, VT)

#: where the bound a(t) of Lemma 4.5.1 ((4.97)-(4.99)) sits in the integrated vector [x̂, a]
_BOUND = LON_Q + 1

__all__ = ["LongitudinalObserverConfig", "LongitudinalObserver", "PitchControllerTerms"]

CHANNELS = ("airspeed", "theta", "q")


class PitchControllerTerms(NamedTuple):
    """Controller signals of (4.86), all at the sample time.

    qm_dot : float   q̇m of the reference model (4.32), rad/s²
    e_q : float      eq = qm − q (4.33), rad/s
    e_theta : float  eθ = θd − θ (4.34), rad
    k_q : float      the constant gain Kq (the observer adds its Kq1), 1/s
    """

    qm_dot: float
    e_q: float
    e_theta: float
    k_q: float


@dataclass
class LongitudinalObserverConfig:
    """Parameters of the section 4.4 observer.

    Attributes
    ----------
    gains : ndarray (4, 3) or str
        H (rows [VT, θ, α, q], columns [VT, θ, q]); ``"D1"`` = Appendix D.1 as printed
        (default: HO is Hurwitz at the Mach 6 trim with this truth model, max Re λ =
        −0.238 1/s), ``"D1_sign_adapted"`` = D.1 with the α̃-q̃ coupling sign matched to Ĉm1
        (identical to D.1 whenever Ĉm1 < 0; see :mod:`ghv_ros.estimation.observer_gains`).
    gamma : float
        γ >= 0 of (4.113)-(4.115) (not given in the text; 0 disables the time-varying gains).
    alpha0_rad : float
        α̂(0), rad, in [−30, 30] deg (E5: the true α(0) + 0.5 deg); V̂T(0), θ̂(0), q̂(0) are
        the first measurement.
    alpha_tilde0_max_rad : float
        α̃0,max > 0 of Assumption 4.2.4 (E5: 1 deg).
    vt_min_fps : float
        VT,min of Assumption 4.2.1, ft/s, > 0.
    delta_g_bar : float
        Δḡq of (4.30), in [0, 1) (E5: 0.1).
    bounds : dict
        ΔC̄ by name as :data:`TABLE_4_1` (with the 20 % floor of
        :func:`perturbation_bounds` applied to the estimated coefficients).
    period_s : float
        Sample time, s, in (0, 1].
    n_substeps : int
        RK4 steps per sample, in [1, 1000].
    h_ft : float
        Altitude for q̄ when the altitude channel is not measured, ft.
    """

    gains: object = "D1"
    gamma: float = 0.01
    alpha0_rad: float = 0.0
    alpha_tilde0_max_rad: float = math.radians(1.0)
    vt_min_fps: float = 5000.0
    delta_g_bar: float = 0.1
    bounds: dict = field(default_factory=lambda: dict(TABLE_4_1))
    period_s: float = 0.01
    n_substeps: int = 1
    h_ft: float = 80_000.0

    def validate(self) -> None:
        validate_gain_choice(self.gains, ("D1", "D1_sign_adapted"), (4, 3), self.gamma)
        if not math.isfinite(self.alpha0_rad) or abs(self.alpha0_rad) > math.radians(30):
            raise ValueError(f"alpha0_rad = {self.alpha0_rad!r} must be in [-30, 30] deg")
        if not (0.0 < self.alpha_tilde0_max_rad < math.radians(30)):
            raise ValueError(f"alpha_tilde0_max_rad = {self.alpha_tilde0_max_rad!r} must be "
                             "in (0, 30 deg)")
        if not (0.0 < self.vt_min_fps < 30_000.0):
            raise ValueError(f"vt_min_fps = {self.vt_min_fps!r} must be in (0, 30000) ft/s")
        if not (0.0 <= self.delta_g_bar < 1.0):
            raise ValueError(f"delta_g_bar = {self.delta_g_bar!r} must be in [0, 1)")
        if not (0.0 < self.period_s <= 1.0):
            raise ValueError(f"period_s = {self.period_s!r} must be in (0, 1] s")
        if not (1 <= int(self.n_substeps) <= 1000):
            raise ValueError(f"n_substeps = {self.n_substeps!r} must be in [1, 1000]")
        if not (-16_000.0 <= self.h_ft <= 280_000.0):
            raise ValueError(f"h_ft = {self.h_ft!r} must be in [-16000, 280000] ft")


class LongitudinalObserver:
    """Section 4.4 observer as a component.

    Parameters
    ----------
    config : LongitudinalObserverConfig
    assumed : AssumedModelLongitudinal
        The controller's assumed model (Ĉ, Îy; thrust and geometry known).
    """

    channels = CHANNELS

    def __init__(self, config: LongitudinalObserverConfig, assumed: AssumedModelLongitudinal):
        config.validate()
        if not isinstance(assumed, AssumedModelLongitudinal):
            raise ValueError("assumed must be an AssumedModelLongitudinal")
        self.config = config
        self.assumed = assumed
        self.period_s = float(config.period_s)
        c = assumed.coeffs
        if isinstance(config.gains, str):
            self.gains = (D1_GAINS.copy() if config.gains == "D1"
                          else adapt_coupling_signs(D1_GAINS, c.Cm[1]))
        else:
            self.gains = np.array(config.gains, dtype=float)
        b = perturbation_bounds(c, config.bounds)
        self._d = b
        v = assumed.known.vehicle
        self._m, self._s, self._cbar = v.mass_slug, v.S_ft2, v.c_ft
        self._dIy = b.get("Iy", 0.0)
        if not self._dIy < c.Iy:
            raise ValueError("the Iy bound must be smaller than Îy")
        self._batch = LongitudinalBatch(c, v)
        self._rows = np.zeros((3, LON_Q + 1))
        self.x_hat = None  # [V̂T, θ̂, α̂, q̂]
        self.a = None  # a(t) of Lemma 4.5.1, rad
        self.n_substeps_used = 0
        self._t = None

    # -- the bounds and time-varying gains -------------------------------------------------
    def _eta_bars(self, alpha_hat: float, a: float, qbar: float, nu2: float) -> tuple[float, float]:
        """(η̄VT (4.110) ft/s², η̄q (4.111) rad/s²)."""
        c, d = self.assumed.coeffs, self._d
        qs = qbar * self._s
        eta_vt = qs / self._m * (d.get("CD1", 0.0) * a
                                 + (c.CD[2] + d.get("CD2", 0.0)) * a * a
                                 - c.CD[2] * alpha_hat * alpha_hat)
        qsc = qs * self._cbar
        s = 0.0
        for k in (2, 3):
            cmk = c.Cm[k]
            s += abs(cmk + d.get(f"Cm{k}", 0.0) * math.copysign(1.0, cmk)) * (
                abs(alpha_hat) ** k + a ** k)
        poly = sum(c.Cm[k] * alpha_hat ** k for k in (1, 2, 3))
        eta_q = qsc / (c.Iy - self._dIy) * s + self.config.delta_g_bar * abs(
            -qsc / c.Iy * poly + nu2)
        return eta_vt, eta_q

    def _a_dot(self, a: float, vt: float, q_meas: float, qbar: float, h: float,
               throttle: float) -> float:
        """(4.97)-(4.99)."""
        c, d = self.assumed.coeffs, self._d
        m, s = self._m, self._s
        rho, g = self._batch.condition(h)
        thrust = self.assumed.known.vehicle.thrust_lbf(throttle, qbar)  # ‖F_T‖ (along x)
        qbar_min = 0.5 * rho * self.config.vt_min_fps ** 2
        decay = abs(c.CL[1] - d.get("CL1", 0.0)) * qbar_min * s / (m * self.config.vt_min_fps)
        cl0 = c.CL[0] + d.get("CL0", 0.0) * math.copysign(1.0, c.CL[0])
        f_bar = (abs(cl0) * qbar * s + m * g + thrust) / (m * vt)
        return -decay * a + f_bar + abs(q_meas)

    def error_matrix(self, vt: float, h: float, extra_diag: tuple[float, float] = (0.0, 0.0)
                     ) -> np.ndarray:
        """HO of (4.90)-(4.91) at VT, h with the estimated coefficients, (4, 4) 1/s.

        ``extra_diag`` = (H_VT1, H_q1) adds the time-varying gains to the diagonal."""
        c = self.assumed.coeffs
        hg = self.gains
        qbar, _ = self.assumed.known.condition(vt, h)
        qs = qbar * self._s
        ho = -hg @ np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0], [0, 0, 0, 1.0]])
        ho[1, 3] += 1.0
        ho[2, 3] += 1.0
        ho[0, 2] = -qs / self._m * c.CD[1]
        ho[2, 2] = -qs / (self._m * vt) * c.CL[1]
        ho[3, 2] = qs * self._cbar / c.Iy * c.Cm[1]
        ho[0, 0] += extra_diag[0]
        ho[3, 3] += extra_diag[1]
        return ho

    # -- dynamics ---------------------------------------------------------------------------
    def _rhs(self, z, y, surf, thr, h, ctrl, nu, nu2):
        """d/dt [V̂T, θ̂, α̂, q̂, a] with y = [VT, θ, q] held (NaN channel: no correction)."""
        vt_hat, th_hat, al_hat, q_hat, a = z
        ok = np.isfinite(y)
        y_used = np.where(ok, y, [vt_hat, th_hat, q_hat])
        vt, th, q = y_used
        innov = y_used - np.array([vt_hat, th_hat, q_hat])
        corr = self.gains @ innov
        rho, _ = self._batch.condition(h)
        qbar = 0.5 * rho * vt * vt
        eta_vt, eta_q = self._eta_bars(al_hat, max(a, 0.0), qbar, nu2)
        gam = self.config.gamma
        h_vt1 = -gam * eta_vt * eta_vt  # (4.113)
        h_q1 = -2.5 * gam * eta_q * eta_q  # (4.114)
        k_q1 = 5.0 * gam * eta_q * eta_q  # (4.115)
        # One ensemble-model call (LongitudinalBatch = AssumedModelLongitudinal equations,
        # tested equal): row 0 at [VT, θ̂, α̂, q̂] gives (4.71) (q̄ from the measured VT,
        # γ̂ = θ̂ − α̂); row 1 at [VT, θ, α̂, q̂] gives −ĈL1 q̄S/(m VT) α̂ + f̂′α(xc) + q̂ of
        # (4.81); row 2 at xc = [VT, θ, α̂, q] (4.29) gives f̂q(xc) + ĝq(xc) u.
        rows = self._rows
        rows[:, LON_VT] = vt
        rows[:, LON_ALPHA] = al_hat
        rows[0, LON_THETA] = th_hat
        rows[1:3, LON_THETA] = th
        rows[0:2, LON_Q] = q_hat
        rows[2, LON_Q] = q
        d = self._batch.xdot(rows, surf, thr, h)
        vt_dot = d[0, LON_VT] + corr[LON_VT] + h_vt1 * (vt_hat - vt)
        th_dot = q_hat + corr[LON_THETA]  # (4.77)
        al_dot = d[1, LON_ALPHA] + corr[LON_ALPHA]  # (4.81)
        if ctrl is not None:  # (4.86)
            pred = ctrl.qm_dot + (ctrl.k_q + k_q1) * ctrl.e_q + ctrl.e_theta
        else:  # the same prediction through the assumed model, u applied
            pred = d[2, LON_Q] - nu
        q_dot = pred + corr[LON_Q] + h_q1 * (q_hat - q)
        a_dot = self._a_dot(max(a, 0.0), vt, q, qbar, h, thr)
        return np.array([vt_dot, th_dot, al_dot, q_dot, a_dot]), (eta_vt, eta_q, h_vt1,
                                                                    h_q1, k_q1, innov)

    def step(self, t: float, measurement: dict, u_applied, controller: PitchControllerTerms
             | None = None, nu: float = 0.0, nu2: float = 0.0) -> EstimateOutput:
        """Advance the observer to t and return the estimate.

        Parameters
        ----------
        t : float
            Sample time, s (increasing).
        measurement : dict
            Sensor channels (uses airspeed, theta, q; altitude for q̄ when present).
        u_applied : (surfaces (4,), throttle) or (5,)
            Input applied since the previous sample.
        controller : PitchControllerTerms, optional
            The controller's q̇m, eq, eθ, Kq: uses (4.86) literally.
        nu, nu2 : float
            ν = Ŵᵀb(xc) (4.59) and ν2 (4.61) of an adaptive controller, rad/s² (default 0).
        """
        surf, thr = split_input(u_applied)
        h = altitude_for_qbar(measurement, self.config.h_ft)
        y = measured_vector(measurement, CHANNELS)
        if self.x_hat is None:
            if not np.all(np.isfinite(y)):
                raise ValueError("the first measurement must contain airspeed, theta and q")
            a0 = self.config.alpha0_rad
            self.x_hat = np.array([y[0], y[1], a0, y[2]])
            self.a = abs(a0) + self.config.alpha_tilde0_max_rad  # (4.98)
        elif not float(t) > self._t:
            raise ValueError(f"t = {t!r} must increase (previous {self._t!r})")
        else:
            z = np.append(self.x_hat, self.a)
            k1, (_, _, h_vt1, h_q1, _, _) = self._rhs(z, y, surf, thr, h, controller, nu, nu2)
            n_sub = _n_substeps(float(t) - self._t, self.config.n_substeps,
                                max(abs(h_vt1 - self.gains[0, 0]), abs(h_q1) + 20.0))
            self.n_substeps_used = n_sub
            dt = (float(t) - self._t) / n_sub
            for i in range(n_sub):
                if i:
                    k1, _ = self._rhs(z, y, surf, thr, h, controller, nu, nu2)
                k2, _ = self._rhs(z + 0.5 * dt * k1, y, surf, thr, h, controller, nu, nu2)
                k3, _ = self._rhs(z + 0.5 * dt * k2, y, surf, thr, h, controller, nu, nu2)
                k4, _ = self._rhs(z + dt * k3, y, surf, thr, h, controller, nu, nu2)
                z = z + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            self.x_hat, self.a = z[LON_FLIGHT_STATES], float(z[_BOUND])
        self._t = float(t)
        _, (eta_vt, eta_q, h_vt1, h_q1, k_q1, _) = self._rhs(
            np.append(self.x_hat, self.a), y, surf, thr, h, controller, nu, nu2)
        innov = y - self.x_hat[[0, 1, 3]]
        vt_for_ho = y[0] if math.isfinite(y[0]) else self.x_hat[LON_VT]
        diag = hurwitz_diagnostics(self.error_matrix(vt_for_ho, h))
        diag.update(hurwitz_diagnostics(self.error_matrix(vt_for_ho, h, (h_vt1, h_q1)),
                                        "HO_with_tv"))
        x12, mask = fill_full_state({VT: self.x_hat[LON_VT], THETA: self.x_hat[LON_THETA],
                                     ALPHA: self.x_hat[LON_ALPHA], Q: self.x_hat[LON_Q]},
                                    measurement, h)
        diag.update({"rk4_substeps": float(self.n_substeps_used),
                     "alpha_bound_a_rad": self.a, "eta_bar_vt": eta_vt, "eta_bar_q": eta_q,
                     "H_vt1": h_vt1, "H_q1": h_q1, "K_q1": k_q1,
                     "lateral_filled_from_measurement": 1.0,
                     "passthrough_mask": mask, "altitude_used_ft": h})
        return EstimateOutput(x12, np.empty(0), innov, diag)
