"""Longitudinal GHV model of dissertation section 4.2, eqs. (4.1)-(4.14).

The model of section 4.2 is the 6-DOF model of section 1.4 with β = φ = ψ = p = r = 0. It is
built here from the same data as :mod:`ghv_ros.models.ghv.six_dof` (the winged-cone aero
evaluator :class:`~ghv_ros.models.ghv.aero.GhvAero` with β = p = r = 0, the vehicle constants
and the thrust model of :class:`~ghv_ros.models.ghv.vehicle.GhvVehicle`, the US76 atmosphere)
so that for symmetric flight it gives the same V̇T, θ̇, α̇, q̇ as the 6-DOF model.

State, x (5,) = [VT ft/s, θ rad, α rad, q rad/s, h ft]: the first four are eq. (4.1) in its
order; the altitude h is appended because q̄, Mach and thrust depend on it (the dissertation's
4-state model leaves it implicit; its simulation integrates it). ḣ = VT·sin γ, γ = θ − α.

Input, u (5,) = [δf,r, δf,l, δt,r, δt,l rad (positive trailing edge down), δth throttle]:
the four surfaces of eq. (4.2) plus the throttle that the separate VT PID drives (the thrust
FT of (4.3)-(4.6) depends on it).

Equations (body x forward, z down; thrust F_T = [FTx, 0, FTz] body axes):

    V̇T = (FTx cos α + FTz sin α)/m − D/m − g sin γ             (4.3)
    θ̇  = q                                                    (4.4)
    α̇  = (−L + m g cos γ − FTx sin α + FTz cos α)/(m VT) + q   (4.5)
    q̇  = (MT + q̄ S c̄ Cm)/Iy                                   (4.6)

with L = CL q̄ S (4.7), D = CD q̄ S (4.8) and Cm (4.9) about the c.g. (4.3) prints FT cos α,
i.e. thrust along body x (FTz = 0), which is what the vehicle model has; the FTz sin α term
makes (4.3) consistent with (4.5) and with (1.30) for a general thrust direction.

The control-affine form (4.12)-(4.14) ẋ = f(x) + g(x) u is given by :meth:`control_affine`:
gq(x) = q̄ S c̄ H / Iy with H = ∂Cm/∂δ (4.11) at the current point, and f the rest.
"""

from __future__ import annotations

import math

import numpy as np

from ghv_ros.models.atmosphere import us76
from ghv_ros.models.ghv.aero import GhvAero
from ghv_ros.models.ghv.state import (ALPHA, H, LON_ALPHA, LON_Q, LON_STATE_NAMES, LON_THETA,
                                      LON_VT, Q, THETA, VT)
from ghv_ros.models.ghv.vehicle import EARTH_RADIUS_FT, G0_FPS2, GhvVehicle

__all__ = ["GhvLongitudinal", "gravity_fps2"]


def gravity_fps2(h_ft: float) -> float:
    """Inverse-square gravity g = g0·(Re/(Re + h))², ft/s² (same law as the 6-DOF model)."""
    return G0_FPS2 * (EARTH_RADIUS_FT / (EARTH_RADIUS_FT + h_ft)) ** 2


class GhvLongitudinal:
    """Longitudinal GHV plant, eqs. (4.1)-(4.14), with the project's plant interface.

    Parameters
    ----------
    vehicle : GhvVehicle, optional
        Mass, inertia, c.g., geometry and thrust model; default ``GhvVehicle()``.
    aero : GhvAero, optional
        Aerodynamic evaluator; default ``GhvAero(variant, vehicle.ruddervator_dihedral_deg,
        vehicle.x_cg_ft)`` (moments about the c.g.).
    variant : str
        Aero database variant when ``aero`` is not given.
    """

    state_names = LON_STATE_NAMES
    input_names = ("delta_fr_rad", "delta_fl_rad", "delta_tr_rad", "delta_tl_rad",
                   "throttle")

    def __init__(self, vehicle: GhvVehicle | None = None, aero: GhvAero | None = None,
                 variant: str = "paper"):
        self.vehicle = GhvVehicle() if vehicle is None else vehicle
        if aero is None:
            aero = GhvAero(variant=variant,
                           ruddervator_dihedral_deg=self.vehicle.ruddervator_dihedral_deg,
                           x_cg_ft=self.vehicle.x_cg_ft)
        self.aero = aero

    # -- pieces ---------------------------------------------------------------------------
    def _condition(self, x):
        vt, _, alpha, q, h = (float(v) for v in x)
        if not (vt > 0.0):
            raise ValueError(f"VT = {vt!r} ft/s must be > 0")
        atm = us76(h)
        qbar = 0.5 * atm.rho * vt * vt
        return vt, alpha, q, h, atm.a, qbar

    def thrust(self, throttle: float, qbar_psf: float) -> tuple[float, float, float]:
        """Thrust along body x and its pitching moment: (FTx lbf, FTz lbf, MT ft·lbf)."""
        t = self.vehicle.thrust_lbf(throttle, qbar_psf)
        r = self.vehicle.thrust_point_ft
        # M_T = r × [T, 0, 0]: pitch component r_z·T.
        return t, 0.0, float(r[2]) * t

    def forces(self, x: np.ndarray, u: np.ndarray) -> dict[str, float]:
        """Aerodynamic and thrust quantities of (4.3)-(4.9) at (x, u).

        Returns
        -------
        dict
            ``mach``, ``qbar`` lbf/ft², ``L``, ``D`` lbf, ``CL``, ``CD``, ``Cm``, ``FTx``,
            ``FTz`` lbf, ``MT`` ft·lbf, ``g`` ft/s², ``gamma`` rad.
        """
        vt, alpha, q, h, a, qbar = self._condition(x)
        u = np.asarray(u, dtype=float)
        mach = vt / a
        c = self.aero.coefficients(mach, alpha, 0.0, 0.0, q, 0.0, vt, u[:4])
        ftx, ftz, mt = self.thrust(u[4], qbar)
        s = self.vehicle.S_ft2
        return {"mach": mach, "qbar": qbar, "L": c.CL * qbar * s, "D": c.CD * qbar * s,
                "CL": c.CL, "CD": c.CD, "Cm": c.Cm, "FTx": ftx, "FTz": ftz, "MT": mt,
                "g": gravity_fps2(h), "gamma": float(x[LON_THETA]) - alpha}

    # -- plant interface ------------------------------------------------------------------
    def derivatives(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """ẋ of eqs. (4.3)-(4.6) and ḣ, shape (5,); units as ``state_names`` per second."""
        f = self.forces(x, u)
        vt, alpha, q = float(x[LON_VT]), float(x[LON_ALPHA]), float(x[LON_Q])
        m = self.vehicle.mass_slug
        sa, ca = math.sin(alpha), math.cos(alpha)
        g, gam = f["g"], f["gamma"]
        vt_dot = (f["FTx"] * ca + f["FTz"] * sa) / m - f["D"] / m - g * math.sin(gam)
        alpha_dot = (-f["L"] + m * g * math.cos(gam) - f["FTx"] * sa
                     + f["FTz"] * ca) / (m * vt) + q
        q_dot = (f["MT"] + f["qbar"] * self.vehicle.S_ft2 * self.vehicle.c_ft * f["Cm"]) \
            / self.vehicle.Iyy
        h_dot = vt * math.sin(gam)
        return np.array([vt_dot, q, alpha_dot, q_dot, h_dot])

    def control_affine(self, x: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """f(x) and g(x) of (4.12)-(4.14) about the current deflection.

        g has one nonzero row, gq(x) = q̄ S c̄ H / Iy (4.14), H = ∂Cm/∂δ (4.11) at (x, u);
        f(x) = ẋ(x, u) − g(x)·δ, so ẋ = f + g δ holds exactly at u and to first order nearby.

        Returns
        -------
        f : ndarray, shape (5,)
        g : ndarray, shape (5, 4), rows [VT, θ, α, q, h], columns δf,r, δf,l, δt,r, δt,l
        """
        u = np.asarray(u, dtype=float)
        vt, alpha, q, _, a, qbar = self._condition(x)
        jac = self.aero.control_derivatives(vt / a, alpha, 0.0, 0.0, q, 0.0, vt, u[:4])
        g = np.zeros((5, 4))
        g[LON_Q] = qbar * self.vehicle.S_ft2 * self.vehicle.c_ft * jac[4] / self.vehicle.Iyy
        f = self.derivatives(0.0, x, u) - g @ u[:4]
        return f, g

    @staticmethod
    def from_six_dof_state(x12: np.ndarray) -> np.ndarray:
        """Longitudinal state [VT, θ, α, q, h] (5,) from a 6-DOF state (12,)."""
        x12 = np.asarray(x12, dtype=float)
        return np.array([x12[VT], x12[THETA], x12[ALPHA], x12[Q], x12[H]])

    @staticmethod
    def to_six_dof_state(x5: np.ndarray) -> np.ndarray:
        """6-DOF state (12,) with β = φ = ψ = p = r = 0, north = east = 0 from [VT, θ, α, q, h]."""
        x = np.zeros(12)
        x[VT], x[THETA], x[ALPHA], x[Q], x[H] = (float(v) for v in x5)
        return x
