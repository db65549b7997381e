"""Baseline tracking NDI adaptive law (1.9)-(1.15), section 1.3, generic in the level.

For a plant ẋ = f(x) + g(x)Λu, y = Cx (1.1)-(1.2) with ns ≥ m ≥ p, the law is

    u = [C g(x) Λ̂]† (ẏm − C f̂(x) + K e + ν),     e = ym − y (1.4),  ν = Ŵᵀ b(x) (1.12)
    Ŵ̇  = ΓW ProjM(Ŵ, b(x) eᵀ)                        (1.14)
    δΛ̂̇ = ΓΛ ProjM(δΛ̂, −g(x)ᵀ Cᵀ e uᵀ)               (1.15)

Sign of ν: (1.9) prints "K e − ν", but with Cf̂ − Cf = Wᵀb (1.11) and ν = Ŵᵀb (1.12) the error
dynamics (1.13) ė = −W̃ᵀb − Ke + Cg δΛ̃ u — on which Theorem 1 rests — need "+ν", the sign printed
in the BFSC law (3.16). We follow (1.13)/(3.16); the toy-plant test shows the printed sign
doubles the model error instead of cancelling it.

The same class serves both GHV levels of section 1.4.1: the position level (x = [φ θ ψ α β],
y = [α β], u = [pd qd rd], Λp = I3 known: ``gamma_lambda=None``; m = 3 > p = 2, so the right
pseudo-inverse is used) and the velocity level (y = [p q r], u = four surfaces, m = 4 > p = 3).
The caller supplies f̂(x), g(x) and b(x) of the level at each sample (see ``bases``).

Output-rate limit (optional, our addition; off by default): with
:meth:`TrackingNDI.set_output_rate_limit` the desired output rate of the law,
ẏd = v + C f̂ (v the bracket inverted in (1.9), (2.10), (3.16)), is clipped per output to
±limit before the inversion, u = [C g Λ̂]† (sat(ẏd) − C f̂). It keeps the rate that a cascade's
outer level asks of its inner level within what the inner level can stop (used on the GHV
β channel, see ``stages/position_ndi``); where |ẏd| ≤ limit the law is unchanged.

Sampling: ``step`` is called once per controller sample T. It returns u computed from the
current sample, then advances the reference model exactly (ZOH of r) and Ŵ, δΛ̂ by forward
Euler with projection (``adaptive_estimates``).
"""

from __future__ import annotations

import numpy as np

from .adaptive_estimates import AdaptiveEstimates
from .inversion import right_inverse
from .reference_model import ReferenceModel
from .validation import full_row_rank, positive_scalar, symmetric_positive_definite


class TrackingNDI:
    """Baseline tracking NDI adaptive controller (1.9), (1.14)-(1.15).

    Parameters
    ----------
    C : array_like, shape (p, ns)
        Output matrix, full row rank.
    K : array_like, shape (p, p)
        Error feedback gain K = Kᵀ > 0, 1/s (E2 velocity level: 7.5·I3).
    reference : ReferenceModel
        Reference model ẏm = Am ym + Bm r of the level, with the same sample time ``dt``.
    estimates : AdaptiveEstimates
        Ŵ (nw×p) and δΛ̂ (m×m) with their gains and bounds.
    dt : float
        Controller sample time T, s.
    """

    def __init__(self, C, K, reference: ReferenceModel, estimates: AdaptiveEstimates, dt: float):
        self.dt = positive_scalar("dt", dt)
        if not isinstance(reference, ReferenceModel):
            raise ValueError("reference must be a ReferenceModel")
        if not isinstance(estimates, AdaptiveEstimates):
            raise ValueError("estimates must be an AdaptiveEstimates")
        self.C = full_row_rank("C", C)
        self.p, self.ns = self.C.shape
        if reference.p != self.p:
            raise ValueError(f"reference must have p = {self.p} outputs; got {reference.p}")
        if abs(reference.dt - self.dt) > 1e-12 * self.dt:
            raise ValueError(f"reference.dt must equal dt = {self.dt}; got {reference.dt}")
        if estimates.p != self.p:
            raise ValueError(f"estimates must have p = {self.p} columns of W_hat; got {estimates.p}")
        # ns >= m of (1.1) is not required per level: the velocity level has ns = 3 states
        # and m = 4 surfaces; only m >= p (a right inverse of C g Λ̂) is (checked in estimates).
        self.K = self._validate_gain("K", K)
        self.reference = reference
        self.estimates = estimates
        self.m = estimates.m
        self.last: dict[str, np.ndarray] = {}
        self.output_rate_limit: np.ndarray | None = None

    def set_output_rate_limit(self, limit) -> None:
        """Clip the desired output rate ẏd = v + C f̂ to ±limit (p,) before the inversion
        (module docstring); an entry 0 or inf leaves that output unlimited, None removes it."""
        if limit is None:
            self.output_rate_limit = None
            return
        lim = np.asarray(limit, dtype=float).reshape(-1)
        if lim.size != self.p or np.any(np.isnan(lim)) or np.any(lim < 0.0):
            raise ValueError(f"output rate limit must be {self.p} numbers >= 0; got {limit!r}")
        self.output_rate_limit = np.where(lim > 0.0, lim, np.inf)

    def _validate_gain(self, name: str, K) -> np.ndarray:
        return symmetric_positive_definite(name, K, self.p)

    def set_gain(self, K) -> None:
        """Replace the error feedback gain K (p×p, 1/s; checked as at construction) between two
        samples (run-time tuning): the next ``step`` computes u with it."""
        self.K = self._validate_gain("K", K)

    # -- shared pieces -------------------------------------------------------------------------
    def _check_inputs(self, x, f_hat, g, b):
        x = np.asarray(x, dtype=float).reshape(self.ns)
        f_hat = np.asarray(f_hat, dtype=float).reshape(self.ns)
        g = np.asarray(g, dtype=float)
        if g.shape != (self.ns, self.m):
            raise ValueError(f"g must have shape {(self.ns, self.m)}; got {g.shape}")
        b = np.asarray(b, dtype=float).reshape(self.estimates.n_basis)
        return x, f_hat, g, b

    def _invert(self, g: np.ndarray, v: np.ndarray) -> np.ndarray:
        """u = [C g Λ̂]† v."""
        return right_inverse(self.C @ g @ self.estimates.Lambda_hat, v)

    def _limit_rate(self, v: np.ndarray, f_hat: np.ndarray) -> np.ndarray:
        """v with the desired output rate v + C f̂ clipped to ±output_rate_limit (if set)."""
        if self.output_rate_limit is None:
            return v
        cf = self.C @ f_hat
        return np.clip(v + cf, -self.output_rate_limit, self.output_rate_limit) - cf

    # -- law -------------------------------------------------------------------------------------
    def step(self, r, x, f_hat, g, b) -> np.ndarray:
        """One controller sample: command u from the current state, then advance the states.

        Parameters
        ----------
        r : array_like, shape (p,)
            Reference input (e.g. [αcmd βcmd] rad, or [pd qd rd] rad/s).
        x : array_like, shape (ns,)
            Measured state of the level.
        f_hat : array_like, shape (ns,)
            Assumed open-loop dynamics f̂(x).
        g : array_like, shape (ns, m)
            Known control effectiveness g(x).
        b : array_like, shape (nw,)
            Basis b(x).

        Returns
        -------
        ndarray, shape (m,)
            Control u held over the next sample.
        """
        x, f_hat, g, b = self._check_inputs(x, f_hat, g, b)
        ym, ymdot = self.reference.step(r)
        y = self.C @ x
        e = ym - y
        nu = self.estimates.nu(b)
        v = ymdot - self.C @ f_hat + self.K @ e + nu                      # (1.9), +ν per (1.13)
        u = self._invert(g, self._limit_rate(v, f_hat))
        y_w = np.outer(b, e)                                              # (1.14)
        y_l = -np.outer(g.T @ (self.C.T @ e), u)                          # (1.15)
        self.estimates.advance(y_w, y_l, self.dt)
        self.last = {"y": y, "ym": ym, "ymdot": ymdot, "e": e, "nu": nu, "u": u}
        return u
