"""Linear reference model ẏm = Am ym + Bm r (1.3), (2.4), (3.4), discretised exactly.

The reference input r is held over each controller sample (zero-order hold), so the exact
discrete model is

    ym[k+1] = Φ ym[k] + Γd r[k],   Φ = exp(Am T),  Γd = ∫0^T exp(Am s) ds Bm,

obtained from one matrix exponential of the augmented matrix [[Am, Bm], [0, 0]]·T. No
integration error is introduced, whatever T.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm

from .validation import as_matrix, as_vector, hurwitz, positive_scalar


class ReferenceModel:
    """Exact zero-order-hold discretisation of ẏm = Am ym + Bm r.

    Parameters
    ----------
    Am : array_like, shape (p, p)
        Hurwitz state matrix, 1/s.
    Bm : array_like, shape (p, p)
        Input matrix, 1/s (E2 velocity level: Am = −10·I3, Bm = 10·I3).
    dt : float
        Controller sample time T, s (> 0).
    ym0 : array_like, shape (p,), optional
        Initial reference output (units of the output); zero if omitted.

    Attributes
    ----------
    ym : ndarray, shape (p,)
        Reference output at the current sample.
    """

    def __init__(self, Am, Bm, dt: float, ym0=None):
        Am_arr = as_matrix("Am", Am)
        p = Am_arr.shape[0]
        self.Am = hurwitz("Am", Am_arr, p)
        self.Bm = as_matrix("Bm", Bm, (p, p))
        self.dt = positive_scalar("dt", dt)
        self.p = p
        self._discretise()
        self.ym = np.zeros(p) if ym0 is None else as_vector("ym0", ym0, p).copy()

    def set_matrices(self, Am, Bm) -> None:
        """Replace Am (Hurwitz) and Bm (p×p, 1/s) between two samples (run-time tuning of the
        reference model): the current ym is kept, Φ and Γd are recomputed, and the next ``step``
        returns ẏm = Am ym + Bm r with the new matrices. Checked as at construction."""
        Am = hurwitz("Am", as_matrix("Am", Am, (self.p, self.p)), self.p)
        Bm = as_matrix("Bm", Bm, (self.p, self.p))
        self.Am, self.Bm = Am, Bm
        self._discretise()

    def _discretise(self) -> None:
        p = self.p
        aug = np.zeros((2 * p, 2 * p))
        aug[:p, :p] = self.Am
        aug[:p, p:] = self.Bm
        e = expm(aug * self.dt)
        self.Phi = e[:p, :p]
        self.Gamma_d = e[:p, p:]

    def derivative(self, ym: np.ndarray, r: np.ndarray) -> np.ndarray:
        """ẏm = Am ym + Bm r (1.3), shape (p,)."""
        return self.Am @ ym + self.Bm @ r

    def step(self, r) -> tuple[np.ndarray, np.ndarray]:
        """Return (ym[k], ẏm[k]) at the current sample and advance to k+1 with r held.

        Parameters
        ----------
        r : array_like, shape (p,)
            Reference input over [kT, (k+1)T).
        """
        r = np.asarray(r, dtype=float).reshape(self.p)
        ym = self.ym.copy()
        ymdot = self.derivative(ym, r)
        self.ym = self.Phi @ ym + self.Gamma_d @ r
        return ym, ymdot

    def steady_state(self, r) -> np.ndarray:
        """ym,ss = −Am⁻¹ Bm r for a constant r (Theorem 4)."""
        return -np.linalg.solve(self.Am, self.Bm @ np.asarray(r, dtype=float))

    def reset(self, ym0=None) -> None:
        """Restart the model from ``ym0`` (zero if omitted)."""
        self.ym = np.zeros(self.p) if ym0 is None else as_vector("ym0", ym0, self.p).copy()
