"""Sliding mode state constraint (SMSC) law (2.7)-(2.19), chapter 2.

The outputs must stay in the hypercube Y = [ymin − δ, ymax + δ]; inside the smaller hypercube
Y − ΔY = [ymin, ymax] the law is the tracking law of section 1.3. A modulation function
mᵢ ∈ [0, 1] (2.9) blends "tracking mode" (mᵢ = 0) into "state-constraining mode" (mᵢ = 1),
in which the output tracks the threshold yth (2.8) instead of ym.

Written with the ν sign that makes the error dynamics (2.20) hold (see ``tracking_ndi``; the
printed (2.10) uses ν → −ν, νSC = ν + KSC sat + bSC), the law is

    u = [CgΛ̂]† (ẏm − Cf̂ + ν + (I − M)K1 e + M(K2 eth − KSC sat(eth/εth) − bSC))
    Ŵ̇  = ΓW ProjM(Ŵ, b(x)[(I − M)e + M eth]ᵀ)                   (2.15)
    δΛ̂̇ = ΓΛ ProjM(δΛ̂, −gᵀCᵀ[(I − M)e + M eth]uᵀ)                (2.16)

with KSC of (2.17) and bSC of (2.40)-(2.42) and eth = yth − y (2.7), yth taken on the side
that sets the modulation (``threshold_output_of_mode``: (2.8) except when y lags ym into the
other half of the box), so that
ė = −W̃ᵀb − (I−M)K1e − M(K2 eth − KSC sat − bSC) + Cg δΛ̃ u  (2.20).

Option (ours, ``beyond_target="inward"``; default "threshold" = printed): once y is beyond Y,
the mode M = I of (2.9) aims at ym instead of yth wherever ym lies inside yth
(:func:`inward_target`). As printed it aims at the edge ymax + δ, which with K2 = K1 pulls a
disturbed output back less than the tracking law (E2 α disturbance case: α held at
13.5-13.9 deg for 1.3 s, against 0.16 s beyond Y for the tracking law).
"""

from __future__ import annotations

import numpy as np

from .adaptive_estimates import AdaptiveEstimates
from .reference_model import ReferenceModel
from .tracking_ndi import TrackingNDI
from .validation import as_vector, diagonal_positive, scalar_in

def threshold_output(y, y_max, y_min, delta) -> np.ndarray:
    """yth (2.8): ymax + δ if y is nearer ymax than ymin, else ymin − δ (ties go to ymax)."""
    y, y_max, y_min, delta = (np.asarray(v, dtype=float) for v in (y, y_max, y_min, delta))
    near_max = np.abs(y_max - y) <= np.abs(y_min - y)
    return np.where(near_max, y_max + delta, y_min - delta)


def threshold_output_of_mode(ym, y, y_max, y_min, delta) -> np.ndarray:
    """yth of the constraint side that the modulation function (2.9) acts on (used by the law).

    (2.8) picks the limit nearer to y. The modulation (2.9) is set mainly by ym, and the two
    only agree while y follows ym. When y lags ym by more than half the box (the β doublets
    on this package's GHV, whose lateral axes cannot follow the printed reference model: at
    the −10 deg half of a 10 deg doublet y was still at +1.2 deg when ym passed −4.5 deg),
    (2.8) points yth at the opposite limit and the constraining mode (m = 1) drives y to
    ymax + δ while ym goes to ymin − δ. Here the side is the one whose condition in (2.9)
    is active: y beyond a limit of Y first (y ≥ ymax + δ or y < ymin − δ, the disturbance
    case), then ym in or beyond a transition band (ym ≥ ymax or ym < ymin); otherwise the
    printed (2.8). Wherever y and ym are on the same side, this equals (2.8).
    """
    ym, y, y_max, y_min, delta = (np.asarray(v, dtype=float) for v in (ym, y, y_max, y_min, delta))
    printed = threshold_output(y, y_max, y_min, delta)
    by_ym = np.where(ym >= y_max, y_max + delta, np.where(ym < y_min, y_min - delta, printed))
    return np.where(y >= y_max + delta, y_max + delta,
                    np.where(y < y_min - delta, y_min - delta, by_ym))


def inward_target(yth, ym, y, y_max, y_min, delta) -> np.ndarray:
    """yth, replaced by ym where y is beyond Y and ym lies inside yth (our option, not in (2.8)).

    Printed (2.8)-(2.9): once y passes ymax + δ (or ymin − δ) the mode M = I tracks
    yth = ymax + δ, the edge of Y, even when ym lies well inside, so with K2 = K1 the law
    pulls y back less than the tracking law would (E2 α disturbance case). With this target
    the constraining mode aims at whichever of ym and yth is further inside the box there,
    so it pulls back at least as hard as the tracking mode; elsewhere yth is unchanged.
    """
    yth, ym, y, y_max, y_min, delta = (np.asarray(v, dtype=float)
                                       for v in (yth, ym, y, y_max, y_min, delta))
    above = (y >= y_max + delta) & (ym < yth)
    below = (y < y_min - delta) & (ym > yth)
    return np.where(above | below, ym, yth)


def modulation(ym, y, y_max, y_min, delta) -> np.ndarray:
    """Modulation function mᵢ(ym,ᵢ) (2.9), element-wise, values in [0, 1].

    1 if ym or y is outside Y = [ymin − δ, ymax + δ); a linear ramp in ym across the
    transition bands [ymin − δ, ymin) and [ymax, ymax + δ); 0 inside [ymin, ymax).
    """
    ym = np.asarray(ym, dtype=float)
    y = np.asarray(y, dtype=float)
    lo, hi = y_min - delta, y_max + delta
    out = np.where(ym < y_min, (y_min - ym) / delta, 0.0)
    out = np.where(ym >= y_max, (ym - y_max) / delta, out)
    outside = (ym < lo) | (ym >= hi) | (y < lo) | (y >= hi)
    return np.where(outside, 1.0, np.clip(out, 0.0, 1.0))


def sat(v) -> np.ndarray:
    """Saturation (2.19): v where |v| < 1, sign(v) otherwise (element-wise)."""
    return np.clip(np.asarray(v, dtype=float), -1.0, 1.0)


def ksc_diagonal(ymdot, e, m, k1_diag, eps_m: float) -> np.ndarray:
    """Diagonal of the time-varying gain KSC (2.17): −mᵢ* |ẏm,ᵢ + (1 − mᵢ)K1,ᵢᵢ eᵢ|.

    mᵢ* = 1/mᵢ if mᵢ ≥ εm else 0, so the gain never exceeds 1/εm times its argument.
    """
    m = np.asarray(m, dtype=float)
    m_star = np.where(m >= eps_m, 1.0 / np.maximum(m, eps_m), 0.0)
    return -m_star * np.abs(ymdot + (1.0 - m) * k1_diag * e)


def b_sc(e, eth, m, k2_diag, ksc_diag, eps_m: float, eta_min) -> np.ndarray:
    """State-constraint vector bSC (2.40)-(2.42), with a floor on |ηᵢ|.

    γᵢ = eᵢ(1 − mᵢ)(−mᵢ(K2,ᵢᵢ eth,ᵢ − KSC,ᵢᵢ sign(eth,ᵢ))),
    ηᵢ = eth,ᵢ mᵢ² + eᵢ mᵢ(1 − mᵢ),
    bSC,ᵢ = −γᵢ/ηᵢ if εm < mᵢ < 1 and γᵢ > 0, else 0.

    ηᵢ changes sign inside the transition band whenever eᵢ and eth,ᵢ have opposite signs (y
    between ym and yth), so the printed −γᵢ/ηᵢ is unbounded there; sampled, it produced
    spikes of several rad/s in the toy-plant test. The denominator is therefore kept at
    least ``eta_min`` in magnitude (sign of ηᵢ kept): ηᵢbSC,ᵢ = −γᵢ still holds wherever
    |ηᵢ| ≥ eta_min, and bSC is bounded by γᵢ/eta_min elsewhere.
    """
    m = np.asarray(m, dtype=float)
    gamma = e * (1.0 - m) * (-m * (k2_diag * eth - ksc_diag * np.sign(eth)))
    eta = eth * m**2 + e * m * (1.0 - m)
    active = (m > eps_m) & (m < 1.0) & (gamma > 0.0)
    sign = np.where(eta >= 0.0, 1.0, -1.0)
    denom = sign * np.maximum(np.abs(eta), eta_min)
    return np.where(active, -gamma / denom, 0.0)


class SMSC(TrackingNDI):
    """SMSC adaptive controller (2.10), (2.15)-(2.19).

    Parameters
    ----------
    C, reference, estimates, dt :
        As for :class:`~ghv_ros.control.tracking_ndi.TrackingNDI`.
    K1, K2 : array_like, shape (p, p)
        Diagonal positive gains of the tracking and constraining modes, 1/s
        (E2 position level: K1,p = K2,p = diag(1, 4)).
    y_max, y_min : array_like, shape (p,)
        Inner-hypercube limits, ymin < ymax, output units (rad for α, β).
    delta : array_like, shape (p,)
        Transition widths δᵢ > 0 (E2: 0.5 deg).
    eps_th : array_like, shape (p,)
        Saturation widths εth,ᵢ > 0 (E2: 0.05 deg).
    eps_m : float
        Modulation floor εm ∈ (0, 1) of (2.17) (E2: 0.2).
    eta_min : array_like, shape (p,), optional
        Floor of |ηᵢ| in (2.42), output units (> 0); default ``eps_th`` (see :func:`b_sc`).
    beyond_target : {"threshold", "inward"}
        Target of the constraining mode once y is beyond Y: the printed yth (2.8)
        ("threshold", default) or :func:`inward_target` ("inward", our option).
    """

    BEYOND_TARGETS = ("threshold", "inward")

    def __init__(self, C, K1, K2, reference: ReferenceModel, estimates: AdaptiveEstimates,
                 dt: float, y_max, y_min, delta, eps_th, eps_m: float, eta_min=None,
                 beyond_target: str = "threshold"):
        super().__init__(C, K1, reference, estimates, dt)
        p = self.p
        self.K1 = self.K
        self.K2 = diagonal_positive("K2", K2, p)
        self.y_max = as_vector("y_max", y_max, p)
        self.y_min = as_vector("y_min", y_min, p)
        if np.any(self.y_min >= self.y_max):
            raise ValueError("y_min must be < y_max for every output")
        self.delta = as_vector("delta", delta, p)
        if np.any(self.delta <= 0.0):
            raise ValueError("delta must be > 0 for every output (transition width)")
        self.eps_th = as_vector("eps_th", eps_th, p)
        if np.any(self.eps_th <= 0.0):
            raise ValueError("eps_th must be > 0 for every output")
        self.eps_m = scalar_in("eps_m", eps_m, 0.0, 1.0, high_open=True)
        self.eta_min = self.eps_th.copy() if eta_min is None else as_vector("eta_min", eta_min, p)
        if np.any(self.eta_min <= 0.0):
            raise ValueError("eta_min must be > 0 for every output")
        if beyond_target not in self.BEYOND_TARGETS:
            raise ValueError(f"beyond_target = {beyond_target!r} must be one of "
                             f"{self.BEYOND_TARGETS}")
        self.beyond_target = beyond_target

    def _validate_gain(self, name: str, K) -> np.ndarray:
        return diagonal_positive("K1" if name == "K" else name, K, self.p)

    def set_gain(self, K) -> None:
        """Replace K1 (diagonal > 0, 1/s) between two samples (run-time tuning)."""
        super().set_gain(K)
        self.K1 = self.K

    def set_k2(self, K2) -> None:
        """Replace K2 (diagonal > 0, 1/s) of (2.10) between two samples (run-time tuning)."""
        self.K2 = diagonal_positive("K2", K2, self.p)

    def step(self, r, x, f_hat, g, b) -> np.ndarray:
        """One sample of the SMSC law; arguments and return as ``TrackingNDI.step``."""
        x, f_hat, g, b = self._check_inputs(x, f_hat, g, b)
        ym, ymdot = self.reference.step(r)
        y = self.C @ x
        e = ym - y                                                        # (2.3)
        yth = threshold_output_of_mode(ym, y, self.y_max, self.y_min,     # (2.8), side of
                                       self.delta)                        # the mode (2.9)
        if self.beyond_target == "inward":
            yth = inward_target(yth, ym, y, self.y_max, self.y_min, self.delta)
        eth = yth - y                                                     # (2.7)
        m = modulation(ym, y, self.y_max, self.y_min, self.delta)         # (2.9)
        k1, k2 = np.diag(self.K1), np.diag(self.K2)
        ksc = ksc_diagonal(ymdot, e, m, k1, self.eps_m)                   # (2.17)
        s = sat(eth / self.eps_th)                                        # (2.18)-(2.19)
        bsc = b_sc(e, eth, m, k2, ksc, self.eps_m, self.eta_min)          # (2.42)
        nu = self.estimates.nu(b)                                         # (2.14)
        v = ymdot - self.C @ f_hat + nu + (1.0 - m) * k1 * e + m * (k2 * eth - ksc * s - bsc)
        u = self._invert(g, self._limit_rate(v, f_hat))                   # (2.10)
        blended = (1.0 - m) * e + m * eth
        self.estimates.advance(np.outer(b, blended),                      # (2.15)
                               -np.outer(g.T @ (self.C.T @ blended), u),  # (2.16)
                               self.dt)
        self.last = {"y": y, "ym": ym, "ymdot": ymdot, "e": e, "eth": eth, "yth": yth,
                     "m": m, "ksc": ksc, "bsc": bsc, "nu": nu, "u": u}
        return u
