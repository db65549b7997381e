"""Observer-based NDI adaptive control with BFSC state constraints, chapter 6, (6.1)-(6.14).

The estimated aerodynamic angles x̂a = [β̂, α̂] are treated as truth (section 6.1) in both
loops, evaluated at xc = [VT, Φ, x̂a, xr] (5.19):

    position level (BFSC, (6.8), (6.12)-(6.14)), yp = [α, β], ŷp = [α̂, β̂], xp = [φ θ ψ β α]:
        [pd qd rd] = [Cp gp(xc)]†(ẏp,m − Cp f̂p(xc) + Kp êp + νp − F′*(ŷp)[ẏp,m + Kp yp,m])
        Ŵ̇p = ΓWp ProjM(Ŵp, bp(xc)(êpᵀ − ŷpᵀF′(ŷp))),  bp of (6.11) = (2.49) at x̂a
    velocity level ((6.9)): the chapter 5 rate law (5.41)/(5.65) with Kv, Kv1 = Kr1 (5.125)
    and no attitude term.

(6.6) prints ẏp,m = Ap,m yv,m + ...; the aerodynamic-angle reference model is
ẏp,m = Ap,m yp,m + Bp,m [αd βd] (a typo: yv,m ∈ R³ cannot multiply Ap,m ∈ R²ˣ²).
The position level is :class:`~ghv_ros.control.bfsc.BFSC` itself, fed ŷp; the bounding
functions are those of section 3.6 (constraints (3.57), ρα = 2, ρβ = 3).

Roll-angle hold (option, our addition; off by default): (6.8) asks two rates, α̇ and β̇, of
three commands [pd qd rd]; the right pseudo-inverse takes the minimum-norm solution and leaves
φ free (the text does not feed φ back in chapter 6, nor in chapters 1-3). With
``roll_hold_gain`` kφ > 0 the free direction n (unit null vector of Cp gp(xc)) is used to
hold the roll angle instead:

    x_rd = x_rd,(6.8) + w n,   w = (−kφ (φ − φ_hold) − f̂φ − gp,φ x_rd,(6.8)) / (gp,φ n)

so that the assumed φ̇ = f̂φ + gp,φ x_rd equals −kφ(φ − φ_hold) (f̂φ = 0: the Euler kinematics
(1.31) carry no drift) while Cp gp x_rd, i.e. the α̇, β̇ that (6.8) commands, is unchanged.
The adaptive law (6.12) does not depend on x_rd (δΛ̂p frozen, Λp = I3 known), so it is
unchanged too. Why (measured, E9 6 deg β doublet with 8 s halves and the 2 deg/s β̇ limit,
``test_control_observer_based_bfsc`` and ``observer_loops.run_e9``): with φ free the roll
angle reaches −5.8 deg (stand-in estimator), 8.6 deg (observer), −6.1 deg (truth); with
kφ = 1 1/s it stays within ±1.3, −1.3 / 2.0, ±1.3 deg. Without the β̇ limit (the printed
law) φ runs away in the same doublet (77-166 deg). φ_hold is the roll angle at the first
sample (wings level at trim).

Units: rad, rad/s; surfaces rad.
"""

from __future__ import annotations

import numpy as np

from .bases import position_level_basis
from .bfsc import BFSC
from .observer_based_ndi_6dof import ObserverBasedRateLaw

#: Cp of (6.3) for xp ordered [φ, θ, ψ, β, α] as AssumedModel6Dof.position_level returns it
C_P = np.array([[0.0, 0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0, 1.0, 0.0]])


class ObserverBasedBFSC:
    """Chapter 6 controller: BFSC position level on ŷp + observer-based rate level.

    Parameters
    ----------
    position_law : BFSC
        Built with C = :data:`C_P`, p = 2, m = 3, Kp (E9: diag(1, 2)), Ap,m = −I2, Bp,m = I2,
        ΓWp = 1e-3·I5 and δΛ̂ frozen (Λp = I3 known).
    rate_law : ObserverBasedRateLaw
        E9: Av,m = −10·I3, Bv,m = 10·I3, Kv = diag(5, 10, 5), ΓW,v (5.144).
    roll_hold_gain : float
        kφ of the roll-angle hold (module docstring), 1/s, in [0, 20]; 0 (default): the
        printed minimum-norm command of (6.8), φ free.
    """

    def __init__(self, position_law: BFSC, rate_law: ObserverBasedRateLaw,
                 roll_hold_gain: float = 0.0):
        if not isinstance(position_law, BFSC):
            raise ValueError("position_law must be a BFSC")
        if not isinstance(rate_law, ObserverBasedRateLaw):
            raise ValueError("rate_law must be an ObserverBasedRateLaw")
        if not np.array_equal(position_law.C, C_P):
            raise ValueError("position_law.C must be C_P "
                             "(yp = [alpha, beta] of xp = [phi, theta, psi, beta, alpha])")
        if abs(position_law.dt - rate_law.dt) > 1e-12:
            raise ValueError("position_law and rate_law must share dt")
        k = float(roll_hold_gain)
        if not (0.0 <= k <= 20.0):
            raise ValueError(f"roll_hold_gain = {roll_hold_gain!r} must lie in [0, 20] 1/s "
                             "(0: the printed minimum-norm command, phi free)")
        self.position_law = position_law
        self.rate_law = rate_law
        self.roll_hold_gain = k
        self.phi_hold: float | None = None
        self.dt = rate_law.dt
        self.last: dict = {}

    def _hold_roll(self, x_rd: np.ndarray, phi: float, fp: np.ndarray,
                   gp: np.ndarray) -> np.ndarray:
        """x_rd moved along the null space of Cp gp so that f̂φ + gp,φ x_rd = −kφ(φ − φ_hold)."""
        if self.phi_hold is None:
            self.phi_hold = phi
        n = np.linalg.svd(C_P @ gp)[2][-1]                # unit null vector of the 2×3 Cp gp
        g_phi = float(gp[0] @ n)
        if abs(g_phi) < 1e-6:
            return x_rd                                   # n does not move φ: nothing to add
        phi_dot = -self.roll_hold_gain * (phi - self.phi_hold)
        return x_rd + (phi_dot - fp[0] - float(gp[0] @ x_rd)) / g_phi * n

    def step(self, yp_cmd, x_meas, beta_hat: float, alpha_hat: float, throttle: float,
             xr_hat=None, unstarted: bool = False) -> np.ndarray:
        """One sample: surfaces (4,) rad.

        Parameters
        ----------
        yp_cmd : array_like, shape (2,)
            [αcmd, βcmd] rad, the input of the reference model (6.6).
        x_meas : array_like, shape (12,)
            Measured state (``Ghv6Dof.state_names``); β, α entries replaced by the estimates.
        beta_hat, alpha_hat : float
            Estimates, rad.
        throttle : float
            Throttle held over the sample.
        xr_hat : array_like, shape (3,), optional
            Estimator body rates for (5.65).
        unstarted : bool
            Selects the BFSC recovery bounding functions (section 3.7.2), if configured.
        """
        xc = np.array(x_meas, dtype=float).reshape(12)
        xc[4], xc[5] = beta_hat, alpha_hat
        assumed = self.rate_law.assumed
        fp, gp = assumed.position_level(xc, throttle)
        qbar, _ = assumed.known.condition(xc[0], xc[11])
        bp = position_level_basis(qbar, xc[0], alpha_hat, beta_hat)        # (6.11)
        xp = np.array([xc[1], xc[2], xc[3], beta_hat, alpha_hat])
        x_rd = self.position_law.step(yp_cmd, xp, fp, gp, bp, unstarted)   # (6.8), (6.12)
        if self.roll_hold_gain > 0.0:
            x_rd = self._hold_roll(x_rd, float(xc[1]), fp, gp)
        u = self.rate_law.step(x_rd, xc, throttle, e_phi=None, xr_hat=xr_hat)  # (6.9)
        pl = self.position_law.last
        self.last = {"yp_hat": pl["y"], "yp_m": pl["ym"], "e_p_hat": pl["e"],
                     "f_prime": pl["f_prime"], "nu_p": pl["nu"], "x_rd": x_rd,
                     **self.rate_law.last}
        return u
