"""Dynamic-inversion matrix inverse used by every NDI law: (·)† of (1.9), (2.10), (3.16), (7.13).

For the control-effectiveness product A = C g(x) Λ̂ ∈ R^{p×m} with m ≥ p and full row rank,
(·)† is the true inverse if m = p and the right pseudo-inverse A† = Aᵀ(AAᵀ)⁻¹ if m > p, the
minimum-norm u that achieves A u = v exactly.
"""

from __future__ import annotations

import numpy as np


def right_inverse(A: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Solve A u = v with the minimum-norm u.

    Parameters
    ----------
    A : ndarray, shape (p, m), m ≥ p, full row rank
    v : ndarray, shape (p,)

    Returns
    -------
    ndarray, shape (m,)
        u = A⁻¹ v (m = p) or Aᵀ(AAᵀ)⁻¹ v (m > p).

    Raises
    ------
    numpy.linalg.LinAlgError
        If A is singular (loss of control effectiveness): the law cannot invert the plant.
    """
    p, m = A.shape
    if m < p:
        raise ValueError(f"control effectiveness must have m >= p columns; got shape {A.shape}")
    if m == p:
        return np.linalg.solve(A, v)
    return A.T @ np.linalg.solve(A @ A.T, v)
