"""Sampled-data NDI adaptive law (7.13), (7.18)-(7.19), (7.29)-(7.34), chapter 7.

The plant ẋ = f(x) + Λg(x)u, y = Cx (7.4)-(7.5) under a zero-order hold of period T is
modelled by an explicit LMM (7.10). With the control law

    u_n = [C g(x(nT))]† (−C f̂(x(nT)) + (G e(nT) + v_n)/(T β0)),   e(nT) = y(nT) − y*_n   (7.13)

each output obeys the linear-in-parameters model y_{n+1,i} = φ_{n,i}ᵀ Θᵢ (7.17), with regressor
(7.18) and unknown parameters (7.19). For a method with K past samples the regressor of output
i is

    φ_{n,i} = [v_nᵀ … v_{n−K}ᵀ, yᵢ(nT) … (only where α ≠ 0), (Ge(nT))ᵀ … (Ge((n−K)T))ᵀ,
               bᵀ(x(nT)) … bᵀ(x((n−K)T))]ᵀ

(with AB2 this is exactly the φ_{n,i} written in section 7.5.1; the width of S in (7.34),
p + (3K+2)p + (K+1)ℓ, would instead fit the full output vector y in φ, but (7.18), (7.19) and
7.5.1 all use the scalar yᵢ, which we follow), and the nominal parameters,
Λ̄ = I and W = 0, are Θᵢ = [(β_k/β0)eᵢᵀ …, −α_k …, (β_k/β0)eᵢᵀ …, 0 …]. The sign of the y
entries is −α_k because (7.10) has −Σ α_k y; (7.19) prints α_k.

Adaptive algorithm (7.32), once per sample, for each output:
    Θ̂_{n,i} = Θ̂_{n−1,i} + a_n φ_{n−1,i}(y_{n,i} − φ_{n−1,i}ᵀΘ̂_{n−1,i}) / (ΓΘ,ᵢ + φ_{n−1,i}ᵀφ_{n−1,i})
and the pseudo-control v_n solves y*_{n+1,i} = φ_{n,i}ᵀΘ̂_{n,i} for all i (7.31): a p×p linear
system whose matrix has rows rᵢᵀ = (SΘ̂_{n,i})ᵀ, the estimated coefficients of v_n.

Choice of a_n (7.33)-(7.34): a_n ∈ (ε̄, 2 − ε̄) such that the new coefficient matrix
R_{n−1} + a_n Q_n is non-singular. (7.34) prints "a_n is not an eigenvalue of −R⁻¹Q"; the
exact singular values of a_n are those with −1/a_n ∈ eig(R⁻¹Q). We test the intent directly:
a_n = 1 unless σ_min(R + a_n Q) falls below ``SINGULAR_TOL``·σ_max, otherwise the grid value
in (ε̄, 2 − ε̄) with the largest σ_min.

Start-up: before the first sample the past y, Ge and b are taken equal to the first sample
(the plant is assumed at rest), and the past v from inverting (7.13) with the previous input
``u_prev`` (zero if not given), so the history is consistent with the input actually held.
"""

from __future__ import annotations

import numpy as np

from .inversion import right_inverse
from .linear_multistep import ADAMS_BASHFORTH_2, LinearMultistep
from .validation import as_matrix, as_vector, full_row_rank, positive_scalar, scalar_in

#: relative σ_min below which the v-coefficient matrix counts as singular
SINGULAR_TOL = 1e-6


class SampledDataNDI:
    """Sampled-data NDI adaptive controller of chapter 7.

    Parameters
    ----------
    C : array_like, shape (p, ns)
        Output matrix, full row rank.
    G : array_like, shape (p, p)
        Constant feedback gain (E10: 10·I3; E11: I3).
    gamma_theta : array_like, shape (p,)
        ΓΘ,ᵢ ∈ (0, ∞) (E10: (0.01, 1, 1); E11: (1, 1, 1)).
    n_basis : int
        Length ℓ of b(x).
    dt : float
        Control sample time T, s.
    lmm : LinearMultistep
        Explicit LMM (default Adams-Bashforth 2, the dissertation's choice).
    eps_bar : float
        ε̄ ∈ (0, 1) of (7.33).
    theta0 : array_like, shape (p, n_theta), optional
        Initial Θ̂ (rows per output); nominal parameters if omitted.
    """

    def __init__(self, C, G, gamma_theta, n_basis: int, dt: float,
                 lmm: LinearMultistep = ADAMS_BASHFORTH_2, eps_bar: float = 0.1, theta0=None):
        self.C = full_row_rank("C", C)
        self.p, self.ns = self.C.shape
        self.G = as_matrix("G", G, (self.p, self.p))
        self.gamma_theta = as_vector("gamma_theta", gamma_theta, self.p)
        if np.any(self.gamma_theta <= 0.0):
            raise ValueError("gamma_theta must be > 0 for every output (0 < ΓΘ,i < ∞)")
        if int(n_basis) != n_basis or n_basis < 0:
            raise ValueError(f"n_basis must be a non-negative integer; got {n_basis!r}")
        self.n_basis = int(n_basis)
        self.dt = positive_scalar("dt", dt)
        if not isinstance(lmm, LinearMultistep):
            raise ValueError("lmm must be a LinearMultistep")
        self.lmm = lmm
        self.eps_bar = scalar_in("eps_bar", eps_bar, 0.0, 1.0, high_open=True)
        self.K = lmm.steps_back
        self._alpha = np.asarray(lmm.alpha, dtype=float)
        self._beta = np.asarray(lmm.beta, dtype=float)
        self._y_lags = np.flatnonzero(self._alpha != 0.0)  # lags j with α_{−j} ≠ 0
        nk, p = self.K + 1, self.p
        self.n_theta = p * nk + self._y_lags.size + p * nk + self.n_basis * nk
        self.theta_nominal = self._nominal_theta()
        self.theta_hat = self.theta_nominal.copy() if theta0 is None else \
            as_matrix("theta0", theta0, (p, self.n_theta)).copy()
        self._a_grid = np.linspace(self.eps_bar, 2.0 - self.eps_bar, 41)[1:-1]
        self.reset_history()

    # -- parameter layout ----------------------------------------------------------------------
    def _nominal_theta(self) -> np.ndarray:
        """Θᵢ of (7.19) for Λ̄ = I, W = 0 (rows per output)."""
        p, nk = self.p, self.K + 1
        ratios = self._beta / self._beta[0]
        theta = np.zeros((p, self.n_theta))
        for i in range(p):
            ei = np.eye(p)[i]
            v_part = np.concatenate([r * ei for r in ratios])
            y_part = -self._alpha[self._y_lags]
            ge_part = v_part.copy()
            b_part = np.zeros(self.n_basis * nk)
            theta[i] = np.concatenate([v_part, y_part, ge_part, b_part])
        return theta

    def apply_realised_pseudo_control(self, v) -> None:
        """Replace v_n of the last ``step`` by the pseudo-control the *applied* command realises.

        When the command is limited (clipped to the surface stops), the data of the next update
        (7.32) and of the next solve (7.31) must be what the plant received: v_n is row 0 of the
        v history and the first p entries of each row of φ_n (7.18).
        """
        if self._hist is None:
            raise RuntimeError("apply_realised_pseudo_control needs a previous step()")
        v = np.asarray(v, dtype=float).reshape(self.p)
        self._hist["v"][0] = v
        self._phi_prev[:, :self.p] = v
        self.last["v"] = v
        self.last["phi"][:, :self.p] = v

    def reset_history(self) -> None:
        """Forget the past samples (the next ``step`` re-initialises them)."""
        self._hist = None
        self._phi_prev = None
        self.n = 0

    def _regressor(self, i: int, v_hist, y_hist, ge_hist, b_hist) -> np.ndarray:
        """φ_{n,i} (7.18); histories are arrays with rows n, n−1, …, n−K."""
        return np.concatenate([v_hist.ravel(), y_hist[self._y_lags, i], ge_hist.ravel(),
                               b_hist.ravel()])

    # -- adaptive algorithm ----------------------------------------------------------------------
    def _choose_a(self, R: np.ndarray, Q: np.ndarray) -> float:
        """a_n of (7.33)-(7.34): 1 unless R + aQ is (near) singular."""
        def quality(a):
            s = np.linalg.svd(R + a * Q, compute_uv=False)
            return s[-1] / max(s[0], np.finfo(float).tiny)
        if quality(1.0) >= SINGULAR_TOL:
            return 1.0
        scores = [quality(a) for a in self._a_grid]
        return float(self._a_grid[int(np.argmax(scores))])

    def _adapt(self, y: np.ndarray) -> float:
        """(7.32) for every output with the measurement y_n; returns the a_n used."""
        phi = self._phi_prev                          # shape (p, n_theta)
        pred = np.einsum("ij,ij->i", phi, self.theta_hat)
        norm = self.gamma_theta + np.einsum("ij,ij->i", phi, phi)
        delta = phi * ((y - pred) / norm)[:, None]    # un-scaled update of each Θ̂ᵢ
        R = self.theta_hat[:, :self.p]                # rows rᵢᵀ = (SΘ̂_{n−1,i})ᵀ
        Q = delta[:, :self.p]                         # rows qᵢᵀ
        a = self._choose_a(R, Q)
        self.theta_hat = self.theta_hat + a * delta
        return a

    # -- law --------------------------------------------------------------------------------------
    def step(self, x, f_hat, g, b, y_star, y_star_next, u_prev=None) -> np.ndarray:
        """One control sample n.

        Parameters
        ----------
        x : array_like, shape (ns,)
            Measured state x(nT).
        f_hat : array_like, shape (ns,)
            Assumed f̂(x(nT)).
        g : array_like, shape (ns, m)
            Known g(x(nT)), C g of full row rank.
        b : array_like, shape (ℓ,)
            Basis b(x(nT)).
        y_star, y_star_next : array_like, shape (p,)
            Desired outputs y*_n and y*_{n+1}.
        u_prev : array_like, shape (m,), optional
            Input held before the first sample (start-up only).

        Returns
        -------
        ndarray, shape (m,)
            u_n, held over [nT, (n+1)T).
        """
        x = np.asarray(x, dtype=float).reshape(self.ns)
        f_hat = np.asarray(f_hat, dtype=float).reshape(self.ns)
        g = np.asarray(g, dtype=float)
        if g.ndim != 2 or g.shape[0] != self.ns:
            raise ValueError(f"g must have shape ({self.ns}, m); got {g.shape}")
        b = np.asarray(b, dtype=float).reshape(self.n_basis)
        y_star = np.asarray(y_star, dtype=float).reshape(self.p)
        y_star_next = np.asarray(y_star_next, dtype=float).reshape(self.p)

        y = self.C @ x
        e = y - y_star
        ge = self.G @ e
        cg = self.C @ g
        cf = self.C @ f_hat
        tb0 = self.dt * self._beta[0]
        nk = self.K + 1

        a_used = np.nan
        if self._hist is None:
            u0 = np.zeros(g.shape[1]) if u_prev is None else as_vector("u_prev", u_prev, g.shape[1])
            v_past = tb0 * (cg @ u0 + cf) - ge        # inverse of (7.13) for the held input
            self._hist = {"v": np.tile(v_past, (nk, 1)), "y": np.tile(y, (nk, 1)),
                          "ge": np.tile(ge, (nk, 1)), "b": np.tile(b, (nk, 1))}
        else:
            a_used = self._adapt(y)
        h = self._hist
        # shift histories: row 0 becomes sample n (v_n is filled after solving (7.31))
        y_hist = np.vstack([y, h["y"][:-1]])
        ge_hist = np.vstack([ge, h["ge"][:-1]])
        b_hist = np.vstack([b, h["b"][:-1]])
        v_hist = np.vstack([np.zeros(self.p), h["v"][:-1]])

        phi = np.array([self._regressor(i, v_hist, y_hist, ge_hist, b_hist) for i in range(self.p)])
        R = self.theta_hat[:, :self.p]
        rest = np.einsum("ij,ij->i", phi, self.theta_hat)   # v_n entries are zero in phi
        v = np.linalg.solve(R, y_star_next - rest)          # (7.31)
        phi[:, :self.p] = v
        u = right_inverse(cg, -cf + (ge + v) / tb0)          # (7.13)

        v_hist[0] = v
        self._hist = {"v": v_hist, "y": y_hist, "ge": ge_hist, "b": b_hist}
        self._phi_prev = phi
        self.n += 1
        self.last = {"y": y, "e": e, "v": v, "u": u, "a": a_used, "phi": phi.copy()}
        return u
