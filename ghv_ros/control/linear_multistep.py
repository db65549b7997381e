"""Explicit linear multistep methods (LMMs) as data, (7.2) and (7.6), section 7.2.

A K-step explicit LMM with α1 = 1, β1 = 0 advances dz/dt = f(z, t) (7.1) as

    z_{n+1} = −Σ_{j=0..K} α_{−j} z_{n−j} + h Σ_{j=0..K} β_{−j} f_{n−j}        (7.6)

(indexing of (7.6): K + 1 past samples n, n−1, …, n−K). The coefficients are data, so the
sampled-data law of chapter 7 works with any of them: forward Euler, second-order
Adams-Bashforth (the dissertation's choice, α0 = −1, β0 = 3/2, β−1 = −1/2) or AB3.

Order conditions (with α1 = 1 and step indices k = 1, 0, −1, …, −K):
C0 = Σ αk = 0 and Cq = Σ k^q αk − q Σ k^(q−1) βk = 0 for q = 1 … order.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np


@dataclass(frozen=True)
class LinearMultistep:
    """Coefficients of an explicit LMM in the (7.6) form.

    Parameters
    ----------
    name : str
        Label.
    alpha : tuple of float
        (α0, α−1, …, α−K); α1 = 1 is implicit.
    beta : tuple of float
        (β0, β−1, …, β−K); β1 = 0 (explicit); β0 ≠ 0 is required by the control law (7.13).
    """

    name: str
    alpha: tuple
    beta: tuple

    def __post_init__(self):
        a = np.asarray(self.alpha, dtype=float)
        b = np.asarray(self.beta, dtype=float)
        if a.ndim != 1 or b.ndim != 1 or a.size == 0 or a.size != b.size:
            raise ValueError("alpha and beta must be 1-D with the same length K + 1 >= 1")
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
            raise ValueError("alpha and beta must be finite")
        if b[0] == 0.0:
            raise ValueError("beta[0] (β0) must be non-zero: the control law (7.13) divides by T·β0")
        if abs(1.0 + a.sum()) > 1e-12:
            raise ValueError("alpha must satisfy consistency C0 = 1 + Σα = 0 (α1 = 1)")

    @property
    def steps_back(self) -> int:
        """K: number of samples before n that the method uses."""
        return len(self.alpha) - 1

    def error_constants(self, q_max: int = 6) -> np.ndarray:
        """[C0, C1, …, C_qmax] of the order conditions (module docstring)."""
        K = self.steps_back
        k = np.array([1.0] + [-float(j) for j in range(K + 1)])   # step indices 1, 0, −1, …
        a = np.concatenate([[1.0], np.asarray(self.alpha, dtype=float)])
        b = np.concatenate([[0.0], np.asarray(self.beta, dtype=float)])
        consts = [a.sum()]
        for q in range(1, q_max + 1):
            kq1 = np.where(k == 0.0, 1.0 if q == 1 else 0.0, k ** (q - 1))
            consts.append(float(np.sum(k**q * a) - q * np.sum(kq1 * b)))
        return np.array(consts)

    def order(self, tol: float = 1e-12) -> int:
        """Largest q with C0 = … = Cq = 0."""
        c = self.error_constants()
        q = 0
        while q + 1 < c.size and abs(c[q + 1]) < tol:
            q += 1
        return q

    def advance(self, z_hist: np.ndarray, f_hist: np.ndarray, h: float) -> np.ndarray:
        """z_{n+1} from (7.6).

        Parameters
        ----------
        z_hist, f_hist : ndarray, shape (K + 1, n)
            Rows are samples n, n−1, …, n−K of z and of f.
        h : float
            Step, s.
        """
        a = np.asarray(self.alpha, dtype=float)
        b = np.asarray(self.beta, dtype=float)
        return -(a @ z_hist) + h * (b @ f_hist)

    def integrate(self, f: Callable[[float, np.ndarray], np.ndarray], t0: float, z_start,
                  h: float, n_steps: int) -> np.ndarray:
        """Integrate dz/dt = f(t, z) from K + 1 exact starting values.

        Parameters
        ----------
        z_start : array_like, shape (K + 1, n)
            z at t0, t0 + h, …, t0 + K h (starting values, e.g. the exact solution).
        n_steps : int
            Number of steps after the last starting value.

        Returns
        -------
        ndarray, shape (K + 1 + n_steps, n)
            z at t0 + j h.
        """
        K = self.steps_back
        z = [np.asarray(row, dtype=float) for row in np.atleast_2d(np.asarray(z_start, dtype=float))]
        if len(z) != K + 1:
            raise ValueError(f"z_start must hold K + 1 = {K + 1} starting values")
        fs = [np.asarray(f(t0 + j * h, z[j]), dtype=float) for j in range(K + 1)]
        for n in range(K, K + n_steps):
            zh = np.array(z[n - K:n + 1][::-1])
            fh = np.array(fs[n - K:n + 1][::-1])
            z.append(self.advance(zh, fh, h))
            fs.append(np.asarray(f(t0 + (n + 1) * h, z[-1]), dtype=float))
        return np.array(z)


EULER = LinearMultistep("euler", (-1.0,), (1.0,))
ADAMS_BASHFORTH_2 = LinearMultistep("ab2", (-1.0, 0.0), (1.5, -0.5))
ADAMS_BASHFORTH_3 = LinearMultistep("ab3", (-1.0, 0.0, 0.0), (23.0 / 12.0, -16.0 / 12.0, 5.0 / 12.0))

METHODS = {m.name: m for m in (EULER, ADAMS_BASHFORTH_2, ADAMS_BASHFORTH_3)}


def method(name: str) -> LinearMultistep:
    """Look a method up by name ("euler", "ab2", "ab3")."""
    try:
        return METHODS[name]
    except KeyError:
        raise ValueError(f"linear multistep method {name!r} is not known; allowed: {sorted(METHODS)}") from None
