"""Observer-based NDI adaptive pitch-attitude law of chapter 4, (4.32)-(4.66), section 4.3.

Only VT, θ, q are measured; α is replaced by an estimate α̂ supplied by an estimator (the
nonlinear observer of section 4.4 or the EnKF, in ``ghv_ros.estimation``), i.e. the law is
evaluated at xc = [VT, θ, α̂, q] (4.29). Per controller sample:

    qd  = sat_q̄d(θ̇*d + Kθ eθ)                                   (4.39)-(4.42) (command_selection)
    q̇m = aq qm + bq qd,  eq = qm − q,  eθ = θd − θ               (4.32)-(4.34)
    u   = ĝq⁺(xc) [−f̂q(xc) + q̇m + (Kq + Kq1(xc)) eq + eθ + ν]   (4.48), ν = Ŵᵀ b(xc) (4.59)
    Ŵ̇  = ΓW ProjM(Ŵ, b(xc)(eq + 2(q̂ − q)))                      (4.64)
    Kq1 = 5 γ η̄q²(t)                                              (4.115), η̄q of (4.111)

η̄q needs the bound a(t) ≥ |α(t)| of Lemma 4.5.1, (4.96)-(4.99), propagated here from known
parameters and measured signals (:class:`AlphaBound`). q̂ is the estimator's pitch rate; if
none is supplied q̂ = q is used (the 2(q̂ − q) term then vanishes).

Basis normalisation (deviation, see :func:`pitch_basis`): the basis (4.57) is divided by the
known Îy so that the weights are coefficient errors (dimensionless) instead of differences of
c/Iy ~ 1e-10; the printed ΓW is applied to those weights. With the printed basis in lbf·ft,
q̄Sc̄ ≈ 4.3e8 and ΓW = 1e-5 give T·ΓW·b² ≈ 2e10 at T = 0.01 s (the adaptive loop
ν̇ = ΓW‖b‖²e alone would ring at ~1e6 rad/s): no sampled implementation can run it.
Dividing by Îy is the printed law with the effective gain ΓW/Îy² on the printed weights.

Surfaces: u = ĝq⁺ v is the minimum-norm total deflection; it is not limited here (the
actuator model clips at ±30 deg; E5 commands stay below in the tests).

Units: rad, rad/s, ft/s, ft, slug·ft², lbf/ft²; surfaces rad (4 surfaces, total deflection).
"""

from __future__ import annotations

import math

import numpy as np

from .adaptive_estimates import AdaptiveEstimates
from .command_selection import PitchRateCommand
from .reference_model import ReferenceModel
from .validation import as_vector, positive_scalar, scalar_in

#: length of b(xc) of (4.57)
PITCH_BASIS_SIZE = 6


def projection_active(estimates: AdaptiveEstimates) -> bool:
    """True if a column of Ŵ lies outside Ω0 (h > 0), where ProjM can alter the update."""
    return any(b.h(estimates.W_hat[:, j]) > 0.0 for j, b in enumerate(estimates.w_bounds))


def pitch_basis(MT: float, qbar: float, VT: float, q: float, alpha_hat: float,
                S: float, c_bar: float, Iy_hat: float) -> np.ndarray:
    """b(xc) of (4.57) divided by Îy (see module docstring), shape (6,), rad/s² per unit weight.

    [MT, q̄Sc̄, q̄Sc̄² q/(2VT), q̄Sc̄ α̂, q̄Sc̄ α̂², q̄Sc̄ α̂³] / Îy; b1 = entries 0-2 (4.62),
    b2 = entries 3-5 (4.63).

    Parameters
    ----------
    MT : float
        Thrust pitching moment, ft·lbf.
    qbar : float
        Dynamic pressure, lbf/ft².
    VT : float
        Airspeed, ft/s (> 0).
    q : float
        Pitch rate, rad/s.
    alpha_hat : float
        Estimated angle of attack, rad.
    S, c_bar : float
        Reference area ft², chord ft.
    Iy_hat : float
        Assumed pitch inertia Îy, slug·ft².
    """
    qsc = qbar * S * c_bar
    return np.array([MT, qsc, qsc * c_bar * q / (2.0 * VT), qsc * alpha_hat,
                     qsc * alpha_hat**2, qsc * alpha_hat**3]) / Iy_hat


class AlphaBound:
    """a(t) ≥ |α(t)| of Lemma 4.5.1, (4.96)-(4.99), from known parameters and measurements.

        ȧ = −|ĈL1 − ΔC̄L1| q̄(VT,min) S/(m VT,min) a + f̄′α + |q|,   a(0) = |α̂(0)| + α̃0,max
        f̄′α = (|ĈL0 + ΔC̄L0 sign ĈL0| q̄ S + m g + ‖FT‖)/(m VT)

    The linear ODE is advanced exactly over each sample with its input held.

    Parameters
    ----------
    CL0_hat, CL1_hat : float
        Assumed lift coefficients (CL1 per rad).
    dCL0, dCL1 : float
        Their bounds ΔC̄L0, ΔC̄L1 (Table 4.1), with ĈL1 − ΔC̄L1 ≠ 0.
    vt_min_fps : float
        VT,min of Assumption 4.2.1, ft/s (> 0).
    mass_slug, S_ft2 : float
        Known mass and reference area.
    alpha_hat0, alpha_err0_max : float
        α̂(0) and α̃0,max (4.31), rad.
    dt : float
        Sample time, s.
    """

    def __init__(self, CL0_hat, CL1_hat, dCL0, dCL1, vt_min_fps, mass_slug, S_ft2,
                 alpha_hat0, alpha_err0_max, dt):
        self.cl0_bound = abs(CL0_hat + dCL0 * math.copysign(1.0, CL0_hat))
        self.cl1_low = abs(CL1_hat - dCL1)
        if self.cl1_low <= 0.0:
            raise ValueError("|CL1_hat - dCL1| must be > 0 for a decaying bound a(t)")
        self.vt_min = positive_scalar("vt_min_fps", vt_min_fps)
        self.m = positive_scalar("mass_slug", mass_slug)
        self.S = positive_scalar("S_ft2", S_ft2)
        self.dt = positive_scalar("dt", dt)
        self.a = abs(float(alpha_hat0)) + scalar_in("alpha_err0_max", alpha_err0_max, 0.0, 1.0,
                                                    low_open=False)

    def step(self, rho: float, VT: float, qbar: float, g: float, thrust_norm: float,
             q: float) -> float:
        """Return a at this sample and advance it; ρ slug/ft³ gives q̄(VT,min) = ½ρVT,min²."""
        a_now = self.a
        k = self.cl1_low * 0.5 * rho * self.vt_min**2 * self.S / (self.m * self.vt_min)
        v = (self.cl0_bound * qbar * self.S + self.m * g + thrust_norm) / (self.m * VT) + abs(q)
        e = math.exp(-k * self.dt)
        self.a = e * self.a + (1.0 - e) / k * v
        return a_now


class ObserverBasedNDILongitudinal:
    """Chapter 4 observer-based NDI adaptive pitch-attitude controller.

    Parameters
    ----------
    assumed : AssumedModelLongitudinal
        Assumed (perturbed) model: f̂q (4.49), ĝq (4.14), coefficients and known vehicle.
    bounds : dict
        Table 4.1 bounds by coefficient name (``TABLE_4_1`` style; ``Iy_lbm_ft2`` in lbm·ft²).
    a_q, b_q : float
        Pitch-rate reference model (4.32), aq < 0 (E5: −15, 15), 1/s.
    k_q, k_theta : float
        Gains Kq > 0 (E5: 20) and Kθ > 0 (E5: 2), 1/s.
    q_limit : float
        Desired pitch-rate limit q̄d, rad/s.
    gamma_w : array_like, shape (6,)
        Diagonal of ΓW (applied to the Îy-normalised weights).
    w_bound : float
        Norm bound of Ŵ (coefficient units).
    gamma_tv : float
        γ > 0 of the time-varying gain (4.115); 0 switches Kq1 off.
    delta_g_bar : float
        Δḡq of (4.30) (E5: 0.1).
    vt_min_fps : float
        VT,min of Assumption 4.2.1.
    alpha_hat0, alpha_err0_max : float
        α̂(0) and α̃0,max (E5: 0.5 deg, 1 deg), rad.
    dt : float
        Controller sample time, s.
    """

    def __init__(self, assumed, bounds: dict, a_q: float, b_q: float, k_q: float,
                 k_theta: float, q_limit: float, gamma_w, w_bound: float, gamma_tv: float,
                 delta_g_bar: float, vt_min_fps: float, alpha_hat0: float,
                 alpha_err0_max: float, dt: float):
        self.assumed = assumed
        self.dt = positive_scalar("dt", dt)
        if not a_q < 0.0:
            raise ValueError(f"a_q must be < 0 (stable reference model (4.32)); got {a_q!r}")
        self.reference = ReferenceModel([[a_q]], [[b_q]], self.dt)
        self.k_q = positive_scalar("k_q", k_q)
        self.command = PitchRateCommand(k_theta, q_limit, self.dt)
        gw = as_vector("gamma_w", gamma_w, PITCH_BASIS_SIZE)
        self.estimates = AdaptiveEstimates(PITCH_BASIS_SIZE, 1, 4, np.diag(gw), w_bound)
        self.gamma_tv = scalar_in("gamma_tv", gamma_tv, 0.0, 1e6, low_open=False)
        self.delta_g_bar = scalar_in("delta_g_bar", delta_g_bar, 0.0, 1.0, low_open=False,
                                     high_open=True)
        c = assumed.coeffs
        self.vehicle = assumed.known.vehicle
        lbm = 1.0 / 32.174048556430446
        self.dIy = float(bounds.get("Iy_lbm_ft2", 0.0)) * lbm
        if not self.dIy < c.Iy:
            raise ValueError("the Iy bound must be smaller than Iy_hat")
        # |Ĉmk + ΔC̄mk sign Ĉmk| for k = 2, 3 (4.111)
        self.cm_bound = np.array([abs(c.Cm[k] + float(bounds.get(f"Cm{k}", 0.0))
                                      * math.copysign(1.0, c.Cm[k])) for k in (2, 3)])
        self.alpha_bound = AlphaBound(c.CL[0], c.CL[1], float(bounds.get("CL0", 0.0)),
                                      float(bounds.get("CL1", 0.0)), vt_min_fps,
                                      self.vehicle.mass_slug, self.vehicle.S_ft2,
                                      alpha_hat0, alpha_err0_max, self.dt)
        self.last: dict[str, float] = {}

    def eta_bar(self, qbar: float, alpha_hat: float, a: float, nu2: float) -> float:
        """η̄q(t) of (4.111), rad/s² (second term written from (4.66): |−q̄Sc̄/Îy ΣĈmkα̂ᵏ + ν2|)."""
        c = self.assumed.coeffs
        qsc = qbar * self.vehicle.S_ft2 * self.vehicle.c_ft
        first = qsc / (c.Iy - self.dIy) * sum(
            self.cm_bound[i] * abs(alpha_hat**k + a**k) for i, k in enumerate((2, 3)))
        poly = sum(c.Cm[k] * alpha_hat**k for k in (1, 2, 3))
        return float(first + self.delta_g_bar * abs(-qsc / c.Iy * poly + nu2))

    def step(self, theta_star: float, theta_star_dot: float, VT: float, theta: float,
             q: float, h: float, alpha_hat: float, throttle: float,
             q_hat: float | None = None) -> np.ndarray:
        """One sample of the law: surface command (4,) rad, then advance the internal states.

        Parameters
        ----------
        theta_star, theta_star_dot : float
            Ideal desired pitch attitude θ*d (rad) and its rate (rad/s).
        VT, theta, q, h : float
            Measured airspeed ft/s, pitch attitude rad, pitch rate rad/s, altitude ft.
        alpha_hat : float
            Estimated angle of attack α̂, rad.
        throttle : float
            Throttle held over the sample (the thrust and MT are known).
        q_hat : float, optional
            Estimator pitch rate q̂, rad/s (default q: no 2(q̂ − q) term in (4.64)).
        """
        xc = np.array([VT, theta, alpha_hat, q, h])                        # (4.29)
        v = self.vehicle
        c = self.assumed.coeffs
        qbar, g = self.assumed.known.condition(VT, h)
        ft, mt = self.assumed.known.thrust(throttle, qbar)
        q_d = self.command.step(theta_star, theta_star_dot, theta)        # (4.42)
        e_theta = self.command.last["e_theta"]
        qm, qm_dot = self.reference.step([q_d])                           # (4.32)
        e_q = float(qm[0]) - q                                            # (4.33)
        b = pitch_basis(mt[1], qbar, VT, q, alpha_hat, v.S_ft2, v.c_ft, c.Iy)
        w = self.estimates.W_hat[:, 0]
        nu = float(w @ b)                                                 # (4.59)
        nu2 = float(w[3:] @ b[3:])                                        # (4.61)
        nu1 = nu - nu2                                                    # Ŵ1ᵀb1, (4.62)
        rho = 2.0 * qbar / (VT * VT)
        a = self.alpha_bound.step(rho, VT, qbar, g, float(np.linalg.norm(ft)), q)
        eta = self.eta_bar(qbar, alpha_hat, a, nu2)
        k_q1 = 5.0 * self.gamma_tv * eta**2                               # (4.115)
        pseudo = (-self.assumed.f_q(xc, throttle) + float(qm_dot[0])
                  + (self.k_q + k_q1) * e_q + e_theta + nu)
        gq = self.assumed.g_q(xc)
        u = gq * (pseudo / float(gq @ gq))                                # (4.48), ĝq⁺
        obs = 0.0 if q_hat is None else 2.0 * (float(q_hat) - q)
        self.estimates.advance(b[:, None] * (e_q + obs), None, self.dt)   # (4.64)
        self.last = {"theta_d": self.command.last["theta_d"], "e_theta": e_theta,
                     "q_d": q_d, "q_m": float(qm[0]), "e_q": e_q, "pseudo_control": pseudo,
                     "nu": nu, "nu1": nu1, "nu2": nu2, "k_q1": k_q1, "eta_bar_q": eta, "alpha_bound": a,
                     "w_norm": float(np.linalg.norm(self.estimates.W_hat)),
                     "projection_active": float(projection_active(self.estimates)),
                     "rate_saturated": self.command.last["saturated"]}
        return u
