"""Bounding function state constraint (BFSC) law (3.16)-(3.21), chapter 3, with the inlet-unstart
recovery switch of section 3.7.2.

    u = [CgΛ̂]† (ẏm − Cf̂ + K e + ν − F′*(y)[ẏm + K ym])            (3.16)
    Ŵ̇  = ΓW ProjM(Ŵ, b(x)(eᵀ − yᵀF′(y)))                          (3.19)
    δΛ̂̇ = ΓΛ ProjM(δΛ̂, g(x)ᵀCᵀ(−e uᵀ + F′(y) y uᵀ))               (3.20)

with F′ = diag(f′b,ᵢ(yᵢ²)) (3.21) and F′* = F′(I + F′)⁻¹ (3.17); the bounding functions are
built in ``bounding_function``. Where every f′b,ᵢ = 0 the law is the tracking law of section 1.3.

Loop gain in the transition band (a consequence of (3.16), not a deviation): with perfect
inversion and ν ≈ 0 the law commands ẏd = ẏm + K(ym − y) − F′*(y)(ẏm + K ym), so the output
feedback gain it presents, linearised at fixed ym, ẏm, is

    gᵢ = −∂ẏd,ᵢ/∂yᵢ = Kᵢᵢ + (ẏm,ᵢ + Kᵢᵢ ym,ᵢ) ∂F′*ᵢ/∂yᵢ,   ∂F′*ᵢ/∂yᵢ = 2yᵢ f″b,ᵢ/(1 + f′b,ᵢ)²   (1/s)

(:meth:`BFSC.loop_gain`; the position-level component reports it in its diagnostics). Outside the bands it is K; inside,
F′* climbs from 0 to about ρ/(1 + ρ) across δ, so the second term is about
K ym ρ/((1 + ρ)δ) times a shape factor. With the E3 values (Kβ = 2, ρβ = 3, δβ = 0.5 deg) and
a reference held at 6 or 10 deg it is 39 / 35 1/s at the hold equilibrium (β = 4.13 / 4.24 deg)
and up to 41 / 68 1/s inside [4, 4.5] deg, i.e. 17-34 times Kβ.

Recovery (section 3.7.2): while the inlet is unstarted the law uses a second, tighter set of
bounding functions (the inner ellipse; E4: (3.58)-(3.59)); after restart it returns to the
nominal set. The switch is the ``unstarted`` input flag of :meth:`BFSC.step`, set by whoever
models or detects the unstart. The bounding functions are evaluated analytically, so the
switch never differentiates a discontinuity (the argument closing section 3.7.2).
"""

from __future__ import annotations

import numpy as np

from .adaptive_estimates import AdaptiveEstimates
from .bounding_function import BoundingFunctionSet
from .reference_model import ReferenceModel
from .tracking_ndi import TrackingNDI
from .validation import diagonal_positive


class BFSC(TrackingNDI):
    """BFSC adaptive controller.

    Parameters
    ----------
    C, reference, estimates, dt :
        As for :class:`~ghv_ros.control.tracking_ndi.TrackingNDI`.
    K : array_like, shape (p, p)
        Diagonal positive feedback gain, 1/s (E3 position level: diag(1, 2)).
    bounding : BoundingFunctionSet
        Nominal (preventive) bounding functions of the p outputs (E3: (3.57), ρα = 2, ρβ = 3).
    recovery : BoundingFunctionSet, optional
        Recovery bounding functions used while ``unstarted`` is True (E4: (3.58)-(3.59)).
    """

    def __init__(self, C, K, reference: ReferenceModel, estimates: AdaptiveEstimates, dt: float,
                 bounding: BoundingFunctionSet, recovery: BoundingFunctionSet | None = None):
        super().__init__(C, K, reference, estimates, dt)
        for name, bset in (("bounding", bounding), ("recovery", recovery)):
            if bset is None and name == "recovery":
                continue
            if not isinstance(bset, BoundingFunctionSet):
                raise ValueError(f"{name} must be a BoundingFunctionSet")
            if bset.p != self.p:
                raise ValueError(f"{name} must bound p = {self.p} outputs; got {bset.p}")
        self.bounding = bounding
        self.recovery = recovery

    def _validate_gain(self, name: str, K) -> np.ndarray:
        return diagonal_positive(name, K, self.p)

    def active_set(self, unstarted: bool) -> BoundingFunctionSet:
        """Bounding functions in force: the recovery set while unstarted (section 3.7.2)."""
        if unstarted:
            if self.recovery is None:
                raise ValueError("unstarted=True needs a recovery BoundingFunctionSet")
            return self.recovery
        return self.bounding

    def step(self, r, x, f_hat, g, b, unstarted: bool = False) -> np.ndarray:
        """One sample of the BFSC law.

        Arguments and return as ``TrackingNDI.step``, plus ``unstarted`` (bool): True while the
        inlet is unstarted, which selects the recovery bounding functions.
        """
        x, f_hat, g, b = self._check_inputs(x, f_hat, g, b)
        ym, ymdot = self.reference.step(r)
        y = self.C @ x
        e = ym - y
        bset = self.active_set(bool(unstarted))
        fp = bset.f_prime(y)                                              # (3.21)
        fps = fp / (1.0 + fp)                                             # (3.17)
        k = np.diag(self.K)
        nu = self.estimates.nu(b)
        v = ymdot - self.C @ f_hat + k * e + nu - fps * (ymdot + k * ym)
        u = self._invert(g, self._limit_rate(v, f_hat))                   # (3.16)
        self.estimates.advance(np.outer(b, e - fp * y),                   # (3.19)
                               np.outer(g.T @ (self.C.T @ (-e + fp * y)), u),  # (3.20)
                               self.dt)
        self.last = {"y": y, "ym": ym, "ymdot": ymdot, "e": e, "f_prime": fp,
                     "f_prime_star": fps, "nu": nu, "u": u,
                     "unstarted": bool(unstarted)}
        return u

    def loop_gain(self, y, ym, ymdot, unstarted: bool = False) -> np.ndarray:
        """Output feedback gain of (3.16) linearised in y at fixed ym, ẏm (module docstring), 1/s.

        Parameters
        ----------
        y, ym, ymdot : array_like, shape (p,)
            Output, reference-model output (rad) and its derivative (rad/s).
        unstarted : bool
            Selects the recovery bounding functions, as in :meth:`step`.

        Returns
        -------
        ndarray, shape (p,)
            gᵢ = Kᵢᵢ + (ẏm,ᵢ + Kᵢᵢ ym,ᵢ) ∂F′*ᵢ/∂yᵢ.
        """
        y, ym, ymdot = (np.asarray(v, dtype=float).reshape(self.p) for v in (y, ym, ymdot))
        k = np.diag(self.K)
        return k + (ymdot + k * ym) * self.active_set(bool(unstarted)).f_prime_star_slope(y)
