"""Tracking NDI (1.9), (1.14)-(1.15) that keeps surface limits without turning the demand.

The velocity level asks u = [gv Λ̂v]† (ẏm − fv + Kv e + ν) (1.9). Where that u exceeds a
surface limit, clipping it element-wise changes the direction of the moment it makes: a yaw
demand turns partly into a pitch moment. :class:`DirectionPreservingTrackingNDI` splits the
pseudo-control into the part that holds the rates, v_hold = −fv + ν, and the acceleration
demand v_acc = ẏm + Kv e, and applies

    u = u_hold + λ u_acc,   λ = the largest value in [0, 1] that keeps every limit,

so the demanded ṗ : q̇ : ṙ ratio is kept; λ = 1 (the printed law) wherever the law is within
the limits. If u_hold alone exceeds a limit the result is clipped. While λ < 1 the adaptive
laws (1.14)-(1.15) are frozen: the error then comes from the limit, not from model error.

Limits: |u_i| ≤ ``limit`` (rad) and, optionally, |u[2] − u[3]| ≤ ``differential_limit`` (rad),
the ruddervator pair of the GHV (δ = [δf,r δf,l δt,r δt,l]). The design decision and its
measurements: ``docs/design/direction_preserving_allocation.md``.
"""

from __future__ import annotations

import numpy as np

from ghv_ros.control.tracking_ndi import TrackingNDI


class DirectionPreservingTrackingNDI(TrackingNDI):
    """Tracking law (1.9), (1.14)-(1.15) with the direction-preserving limit of the module
    docstring: ``limit`` rad on every control and, if ``differential_limit`` (rad) is given,
    |u[2] − u[3]| ≤ differential_limit (the ruddervator pair of the GHV)."""

    def __init__(self, *args, limit: float, differential_limit: float | None = None, **kwargs):
        super().__init__(*args, **kwargs)
        self.limit = float(limit)
        self.differential_limit = None if differential_limit is None else float(differential_limit)
        self.scale = 1.0
        rows, bounds = [np.eye(self.m)], [np.full(self.m, self.limit)]
        if self.differential_limit is not None:
            if self.m != 4:
                raise ValueError("differential_limit needs m = 4 controls (δf,r δf,l δt,r δt,l)")
            rows.append(np.array([[0.0, 0.0, 1.0, -1.0]]))
            bounds.append(np.array([self.differential_limit]))
        self._rows = np.vstack(rows)        # |rows @ u| <= bounds, element-wise
        self._bounds = np.concatenate(bounds)

    def step(self, r, x, f_hat, g, b) -> np.ndarray:
        x, f_hat, g, b = self._check_inputs(x, f_hat, g, b)
        ym, ymdot = self.reference.step(r)
        y = self.C @ x
        e = ym - y
        nu = self.estimates.nu(b)
        u_hold = self._invert(g, nu - self.C @ f_hat)                    # zero-acceleration part
        u_acc = self._invert(g, ymdot + self.K @ e)                       # demanded acceleration
        lam = self._largest_scale(u_hold, u_acc)
        u = u_hold + lam * u_acc                                          # (1.9) when lam = 1
        u_unlimited = u_hold + u_acc
        u = self._clip(u)
        self.scale = lam
        if lam >= 1.0:
            # Adaptation is frozen while the demand is scaled back (λ < 1): the error then
            # comes from the limit, not from model error, and adapting on it winds Ŵ up.
            self.estimates.advance(np.outer(b, e),                        # (1.14)
                                   -np.outer(g.T @ (self.C.T @ e), u), self.dt)  # (1.15)
        self.last = {"y": y, "ym": ym, "ymdot": ymdot, "e": e, "nu": nu, "u": u,
                     "u_unlimited": u_unlimited, "scale": lam}
        return u

    def _clip(self, u: np.ndarray) -> np.ndarray:
        """Element-wise limit, then the differential limit by moving the pair symmetrically
        about its mean (only needed when u_hold alone is outside the limits)."""
        u = np.clip(u, -self.limit, self.limit)
        if self.differential_limit is not None:
            d = u[2] - u[3]
            if abs(d) > self.differential_limit:
                mean = 0.5 * (u[2] + u[3])
                half = 0.5 * self.differential_limit * np.sign(d)
                u[2], u[3] = mean + half, mean - half
        return u

    def _largest_scale(self, u_hold: np.ndarray, u_acc: np.ndarray) -> float:
        """max λ ∈ [0, 1] with |rows @ (u_hold + λ u_acc)| ≤ bounds (0 if u_hold is out)."""
        h = self._rows @ u_hold
        a = self._rows @ u_acc
        if np.any(np.abs(h) > self._bounds):
            return 0.0
        lam = 1.0
        for hi, ai, li in zip(h, a, self._bounds):
            if ai > 0.0:
                lam = min(lam, (li - hi) / ai)
            elif ai < 0.0:
                lam = min(lam, (-li - hi) / ai)
        return max(0.0, lam)
