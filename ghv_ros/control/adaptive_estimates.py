"""Adaptive state of the continuous NDI laws of chapters 1-3: Ŵ and δΛ̂ with projection.

Ŵ ∈ R^{nw×p} estimates the weights of Cf̂(x) − Cf(x) = Wᵀb(x) (1.11); δΛ̂ ∈ R^{m×m} estimates
δΛ in Λ = I + δΛ (1.6)-(1.7). Both are advanced at the controller sample time T by
:func:`~ghv_ros.control.projection.euler_projection_step` (forward Euler of Γ ProjM, then the
Euclidean projection onto Ω1; the module docstring of ``projection`` says why).

Step-size check: the Euler step of Ŵ̇ = ΓW b eᵀ closes a loop on e with gain about
λmax(ΓW)·‖b‖² (1/s); the discrete update is only stable while T·λmax(ΓW)·‖b‖² stays well
below 2 (the toy-plant tests diverge with a constant basis entry at ΓW = 500, T = 0.01 s).
:meth:`AdaptiveEstimates.euler_loop_gain` returns that number for a given b so a closed loop
can check it, e.g. with the thrust-moment entries of (2.50), which are large in ft·lbf.

Every column of δΛ̂ is bounded by a norm strictly below 1/m, which by Lemma B.0.1 keeps
Λ̂ = I + δΛ̂ invertible. If the effectiveness is known (the position level, Λp = I3 of
section 1.4.1) pass ``gamma_lambda=None``: δΛ̂ is then frozen at its initial value.
"""

from __future__ import annotations

import numpy as np

from .projection import DEFAULT_EPSILON, check_inside, euler_projection_step, make_bounds
from .validation import as_matrix, positive_scalar, symmetric_positive_definite


class AdaptiveEstimates:
    """Ŵ and δΛ̂ of (1.14)-(1.15) / (2.15)-(2.16) / (3.19)-(3.20).

    Parameters
    ----------
    n_basis : int
        Number of basis functions nw (length of b(x)).
    p : int
        Number of controlled outputs.
    m : int
        Number of controls (m ≥ p).
    gamma_w : array_like, shape (nw, nw)
        ΓW = ΓWᵀ > 0.
    w_bound : float or array_like, shape (p,)
        Norm bound of each column of Ŵ (radius of Ω1), units of b-weights.
    gamma_lambda : array_like, shape (m, m) or None
        ΓΛ = ΓΛᵀ > 0, or None if Λ is known (δΛ̂ held constant).
    dlambda_bound : float or array_like, shape (m,), optional
        Norm bound of each column of δΛ̂, each in (0, 1/m) (Lemma B.0.1); default 0.99/m.
    w0 : array_like, shape (nw, p), optional
        Initial Ŵ (zero if omitted; E1-E3 use 0).
    dlambda0 : array_like, shape (m, m), optional
        Initial δΛ̂ (zero if omitted; E1-E3 use Λ̂v(0) = 1.1·I4, i.e. δΛ̂(0) = 0.1·I4).
    epsilon : float
        Projection layer thickness ε ∈ (0, 1].
    """

    def __init__(self, n_basis: int, p: int, m: int, gamma_w, w_bound, gamma_lambda=None,
                 dlambda_bound=None, w0=None, dlambda0=None, epsilon: float = DEFAULT_EPSILON):
        for name, val in (("n_basis", n_basis), ("p", p), ("m", m)):
            if int(val) != val or val < 1:
                raise ValueError(f"{name} must be a positive integer; got {val!r}")
        if m < p:
            raise ValueError(f"m must be >= p (ns >= m >= p); got m={m}, p={p}")
        self.n_basis, self.p, self.m = int(n_basis), int(p), int(m)
        self.gamma_w = symmetric_positive_definite("gamma_w", gamma_w, self.n_basis)
        self.w_bounds = make_bounds("w_bound", w_bound, self.p, epsilon)
        self.W_hat = np.zeros((self.n_basis, self.p)) if w0 is None else \
            as_matrix("w0", w0, (self.n_basis, self.p)).copy()
        check_inside("w0", self.W_hat, self.w_bounds)

        self.adapt_lambda = gamma_lambda is not None
        self.gamma_lambda = None if gamma_lambda is None else \
            symmetric_positive_definite("gamma_lambda", gamma_lambda, self.m)
        if dlambda_bound is None:
            dlambda_bound = 0.99 / self.m
        self.dlambda_bounds = make_bounds("dlambda_bound", dlambda_bound, self.m, epsilon)
        for j, b in enumerate(self.dlambda_bounds):
            if b.theta_max >= 1.0 / self.m:
                raise ValueError(
                    f"dlambda_bound[{j}] must be < 1/m = {1.0 / self.m:.6g} so that "
                    f"Lambda_hat stays invertible (Lemma B.0.1); got {b.theta_max:.6g}"
                )
        self.dLambda_hat = np.zeros((self.m, self.m)) if dlambda0 is None else \
            as_matrix("dlambda0", dlambda0, (self.m, self.m)).copy()
        check_inside("dlambda0", self.dLambda_hat, self.dlambda_bounds)

    def set_gains(self, gamma_w=None, gamma_lambda=None) -> None:
        """Replace ΓW and/or ΓΛ (symmetric positive definite, checked as at construction)
        between two samples (run-time tuning); the next ``advance`` uses them. The estimates
        and their projection bounds are unchanged. ΓΛ cannot be given when Λ is known
        (``gamma_lambda=None`` at construction)."""
        gw = None if gamma_w is None else symmetric_positive_definite("gamma_w", gamma_w, self.n_basis)
        gl = None
        if gamma_lambda is not None:
            if not self.adapt_lambda:
                raise ValueError("gamma_lambda: Λ is known (not adapted) in this law; it has no ΓΛ")
            gl = symmetric_positive_definite("gamma_lambda", gamma_lambda, self.m)
        if gw is not None:
            self.gamma_w = gw
        if gl is not None:
            self.gamma_lambda = gl

    @property
    def Lambda_hat(self) -> np.ndarray:
        """Λ̂ = I + δΛ̂ (1.7), shape (m, m)."""
        return np.eye(self.m) + self.dLambda_hat

    def nu(self, b: np.ndarray) -> np.ndarray:
        """Adaptive signal ν = Ŵᵀ b(x) (1.12), shape (p,)."""
        return self.W_hat.T @ b

    def euler_loop_gain(self, b: np.ndarray, dt: float) -> float:
        """T·λmax(ΓW)·‖b‖² (dimensionless): keep well below 2 for a stable Euler update."""
        return float(positive_scalar("dt", dt) * np.max(np.linalg.eigvalsh(self.gamma_w))
                     * float(np.asarray(b, dtype=float) @ np.asarray(b, dtype=float)))

    def advance(self, y_w: np.ndarray, y_lambda: np.ndarray | None, dt: float) -> None:
        """Advance Ŵ and δΛ̂ over one sample: Ŵ⁺ = Π(Ŵ + T ΓW ProjM(Ŵ, Y_W)), likewise δΛ̂.

        Parameters
        ----------
        y_w : ndarray, shape (nw, p)
            Un-projected direction of Ŵ̇ (e.g. b eᵀ in (1.14)).
        y_lambda : ndarray, shape (m, m) or None
            Un-projected direction of δΛ̂̇ (e.g. −gᵀCᵀ e uᵀ in (1.15)); ignored if Λ is known.
        dt : float
            Sample time T, s.
        """
        dt = positive_scalar("dt", dt)
        self.W_hat = euler_projection_step(self.W_hat, y_w, self.w_bounds, self.gamma_w, dt)
        if self.adapt_lambda and y_lambda is not None:
            self.dLambda_hat = euler_projection_step(
                self.dLambda_hat, y_lambda, self.dlambda_bounds, self.gamma_lambda, dt)
