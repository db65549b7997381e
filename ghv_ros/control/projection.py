"""Projection operator, vector (1.17) and matrix (1.16), with norm-bound convex functions.

The adaptive laws (1.14)-(1.15), (2.15)-(2.16) and (3.19)-(3.20) all write
``Θ̂̇ = Γ ProjM(Θ̂, Y)``: the columns of the estimate are projected one by one so that each
column keeps a known norm bound (section 1.3.3; Lemma 1.3.2). For δΛ̂ ∈ R^{m×m} a column
bound below 1/m keeps Λ̂ = I + δΛ̂ invertible (Appendix B, Lemma B.0.1).

Convex bound function
---------------------
For a column bound θ_max > 0 and a tolerance ε ∈ (0, 1] we use

    h(θ) = ((1 + ε)‖θ‖² − θ_max²) / (ε θ_max²),       ∇h(θ) = 2(1 + ε) θ / (ε θ_max²)

so that Ω0 = {h ≤ 0} is the ball of radius θ_max/√(1+ε) (where Proj is the identity) and
Ω1 = {h ≤ 1} is exactly the ball of radius θ_max (the bound that must never be exceeded).

Gain weighting
--------------
With a non-scalar gain Γ (E2 uses ΓW,v = blkdiag(1e-5·I7, 1e-3·I10)) the printed product
Γ·Proj(θ̂, y) does not keep h ≤ 1: ∇hᵀΓ·Proj need not vanish on ∂Ω1. We therefore use the
Γ-weighted operator

    Proj_Γ(θ̂, y) = Γy − Γ∇h ∇hᵀ Γy h / (∇hᵀ Γ ∇h)   if h > 0 and yᵀΓ∇h > 0,  else Γy,

which equals Γ·Proj(θ̂, y) of (1.17) whenever Γ = γI and satisfies Lemma 1.3.1 in the
Γ⁻¹-weighted form that the Lyapunov proofs (1.20)-(1.23) use.

Fixed-step integration
----------------------
The laws run at a sample time T; the adaptive state is advanced with forward Euler, the
scheme of a digital controller holding its regressor over the sample (and the chapter-7
view of the controller as an explicit one-step update). Lemma 1.3.2 is a continuous-time
statement: an Euler step of size T can cross the curved boundary ∂Ω1 by O(T²) (tangential
motion) or by O(T) (a large outward step taken while h < 1). :func:`euler_projection_step`
therefore ends with the Euclidean projection onto Ω1 (a radial rescale of any column with
‖θ‖ > θ_max). Projection onto a convex set containing the true parameter never increases
the parameter error, so the Lyapunov argument is preserved at the discrete level.
"""

from __future__ import annotations

import numpy as np

from .validation import as_vector, scalar_in

#: default ε of the bound function (Ω0 radius = θ_max/√1.1 ≈ 0.953 θ_max)
DEFAULT_EPSILON = 0.1


class NormBound:
    """Convex bound function h(θ) keeping one column's Euclidean norm ≤ θ_max.

    Parameters
    ----------
    theta_max : float
        Radius of Ω1 = {h ≤ 1}, same units as the parameter column (> 0).
    epsilon : float
        Relative thickness of the projection layer, ε ∈ (0, 1]; Ω0 has radius
        θ_max/√(1+ε).
    """

    def __init__(self, theta_max: float, epsilon: float = DEFAULT_EPSILON):
        self.theta_max = scalar_in("theta_max", theta_max, 0.0, np.inf, high_open=True)
        self.epsilon = scalar_in("epsilon", epsilon, 0.0, 1.0)

    def h(self, theta: np.ndarray) -> float:
        """h(θ) of the module docstring (dimensionless; 0 on ∂Ω0, 1 on ∂Ω1)."""
        tm2 = self.theta_max**2
        return float(((1.0 + self.epsilon) * theta @ theta - tm2) / (self.epsilon * tm2))

    def grad(self, theta: np.ndarray) -> np.ndarray:
        """∇h(θ), shape like ``theta``."""
        return 2.0 * (1.0 + self.epsilon) * theta / (self.epsilon * self.theta_max**2)


def proj(theta: np.ndarray, y: np.ndarray, bound: NormBound, gamma: np.ndarray | None = None):
    """Vector projection operator (1.17), Γ-weighted (see module docstring).

    Parameters
    ----------
    theta : ndarray, shape (a,)
        Current estimate θ̂ᵢ.
    y : ndarray, shape (a,)
        Un-projected update direction yᵢ.
    bound : NormBound
        Convex function h defining Ω0 ⊂ Ω1.
    gamma : ndarray, shape (a, a), optional
        Adaptive gain Γ = Γᵀ > 0; identity if omitted (then this is exactly (1.17)).

    Returns
    -------
    ndarray, shape (a,)
        Γ-weighted Proj(θ̂ᵢ, yᵢ), the rate θ̂̇ᵢ.
    """
    gy = y if gamma is None else gamma @ y
    hval = bound.h(theta)
    if hval <= 0.0:
        return gy
    grad = bound.grad(theta)
    outward = float(grad @ gy)  # yᵀΓ∇h (Γ symmetric)
    if outward <= 0.0:
        return gy
    g_grad = grad if gamma is None else gamma @ grad
    # remove the fraction h of the outward component (measured in the Γ metric)
    return gy - g_grad * (outward * hval / float(grad @ g_grad))


def proj_matrix(theta: np.ndarray, y: np.ndarray, bounds, gamma: np.ndarray | None = None):
    """Matrix projection operator (1.16): column-wise :func:`proj`.

    Parameters
    ----------
    theta, y : ndarray, shape (a, b)
        Estimate Θ̂ = [θ̂1 … θ̂b] and update direction Y = [y1 … yb].
    bounds : sequence of NormBound, length b
        One bound function per column.
    gamma : ndarray, shape (a, a), optional
        Adaptive gain applied to every column.

    Returns
    -------
    ndarray, shape (a, b)
        Γ ProjM(Θ̂, Y).
    """
    out = np.empty_like(theta, dtype=float)
    for j in range(theta.shape[1]):
        out[:, j] = proj(theta[:, j], y[:, j], bounds[j], gamma)
    return out


def clip_to_omega1(theta: np.ndarray, bounds) -> np.ndarray:
    """Euclidean projection of each column onto Ω1 = {‖θ‖ ≤ θ_max} (a radial rescale)."""
    out = np.array(theta, dtype=float, copy=True)
    for j in range(out.shape[1]):
        norm = np.linalg.norm(out[:, j])
        if norm > bounds[j].theta_max:
            out[:, j] *= bounds[j].theta_max / norm
    return out


def euler_projection_step(theta, y, bounds, gamma, dt: float) -> np.ndarray:
    """One fixed step Θ̂⁺ = Π_Ω1(Θ̂ + dt·Γ ProjM(Θ̂, Y)) (forward Euler, see module docstring).

    Parameters
    ----------
    theta, y : ndarray, shape (a, b)
    bounds : sequence of NormBound, length b
    gamma : ndarray, shape (a, a) or None
    dt : float
        Sample time T, s.

    Returns
    -------
    ndarray, shape (a, b)
        Estimate at the next sample, every column inside Ω1.
    """
    return clip_to_omega1(theta + dt * proj_matrix(theta, y, bounds, gamma), bounds)


def make_bounds(name: str, theta_max, columns: int, epsilon: float = DEFAULT_EPSILON):
    """Build one :class:`NormBound` per column from a scalar or a length-``columns`` vector."""
    tm = np.broadcast_to(np.asarray(theta_max, dtype=float), (columns,)) if np.ndim(theta_max) == 0 \
        else as_vector(name, theta_max, columns)
    bounds = []
    for j, value in enumerate(tm):
        if not (np.isfinite(value) and value > 0.0):
            raise ValueError(f"{name}[{j}] must be a finite column norm bound > 0; got {value!r}")
        bounds.append(NormBound(value, epsilon))
    return bounds


def check_inside(name: str, theta: np.ndarray, bounds) -> None:
    """Raise ValueError if an initial estimate has a column outside Ω1 (Lemma 1.3.2 needs θ̂(0) ∈ Ω1)."""
    for j in range(theta.shape[1]):
        norm = np.linalg.norm(theta[:, j])
        if norm > bounds[j].theta_max * (1.0 + 1e-12):
            raise ValueError(
                f"{name} column {j} has norm {norm:.6g} > its bound {bounds[j].theta_max:.6g}; "
                "the initial estimate must lie in Omega_1"
            )
