"""Bounding functions of the BFSC law, Definition 3.3.1 and construction (3.7)-(3.15).

Each side j ∈ {min, max} of each constrained output is a function of a = y² (rad²):

    f(a) = 0                         a ≤ a_j = y_j²
    f(a) = φ1a⁴ + φ2a³ + φ3a² + φ4a + φ5          a_j < a ≤ a_th = y_th²     (3.9)
    f(a) = exp(ρa) − φ0              a > a_th                                 (3.8)

with y_th = ymax + δ or ymin − δ (2.8). The six constants φ0 … φ5 solve the linear system of
the six boundary conditions (3.10)-(3.13): value, first and second derivative zero at a_j and
matching the exponential at a_th. The solution is C² at both junctions.

Units: the constraint values are in rad, so a is in rad² and ρ in 1/rad². With the E3 values
(ρα = 2, δ = 0.5 deg) exp(ρa) stays O(1) near the constraint; read in deg² the same ρ would
give exp(2·13.5²) ≈ 1e158, so rad is the only consistent reading.

Side selection (deviation from a literal (3.7)): (3.7) picks the side through (2.8), i.e. the
nearer limit. Because f depends on y², that literal rule switches on the min-side function
whenever y lies between the midpoint (ymax + ymin)/2 and ymin with y² > ymin² — e.g. for E3's
α (ymin = −4, ymax = 13 deg) at 4 < α < 4.5 deg, far from any constraint — and f′ jumps at the
midpoint. We pick the side by the sign of y (max side for y ≥ 0, min side for y < 0), which
requires ymin < 0 < ymax (true for every set in the dissertation), coincides with (3.7)
wherever y is actually near a limit, and is continuous at y = 0 where both sides are zero.
"""

from __future__ import annotations

import numpy as np

from .validation import as_vector, positive_scalar


class BoundingFunction:
    """One side fʲ_b,ᵢ(y²) of (3.8) for one output.

    Parameters
    ----------
    y_j : float
        Limit where the function starts to rise (ymax or ymin), rad; y_j ≠ 0.
    y_th : float
        Threshold ymax + δ or ymin − δ, rad, with |y_th| > |y_j| and the same sign.
    rho : float
        Growth rate ρ > 0 of the exponential branch, 1/rad².

    Attributes
    ----------
    phi : ndarray, shape (6,)
        [φ0, φ1, φ2, φ3, φ4, φ5] solving (3.10)-(3.13).
    """

    def __init__(self, y_j: float, y_th: float, rho: float):
        self.y_j = float(y_j)
        self.y_th = float(y_th)
        if not (np.isfinite(self.y_j) and np.isfinite(self.y_th)) or self.y_j == 0.0:
            raise ValueError(f"y_j must be finite and non-zero; got {y_j!r}")
        if np.sign(self.y_th) != np.sign(self.y_j) or abs(self.y_th) <= abs(self.y_j):
            raise ValueError(
                f"y_th must have the sign of y_j and |y_th| > |y_j|; got y_j={y_j!r}, y_th={y_th!r}")
        self.rho = positive_scalar("rho", rho)
        self.a_j = self.y_j**2
        self.a_th = self.y_th**2
        self.phi = self._solve()
        self._check_monotone()

    def _solve(self) -> np.ndarray:
        """Solve the 6×6 system (3.10)-(3.13) for φ0 … φ5 with numpy.linalg.solve."""
        aj, at, rho = self.a_j, self.a_th, self.rho
        ex = np.exp(rho * at)

        def rows(a):
            value = [0.0, a**4, a**3, a**2, a, 1.0]                 # (3.9)
            first = [0.0, 4 * a**3, 3 * a**2, 2 * a, 1.0, 0.0]      # (3.14)
            second = [0.0, 12 * a**2, 6 * a, 2.0, 0.0, 0.0]         # (3.15)
            return value, first, second

        vj, dj, ddj = rows(aj)
        vt, dt_, ddt = rows(at)
        vt = list(vt)
        vt[0] = 1.0  # f_t(a_th) + φ0 = exp(ρ a_th)   (3.11)
        A = np.array([vj, dj, ddj, vt, dt_, ddt])
        rhs = np.array([0.0, 0.0, 0.0, ex, rho * ex, rho**2 * ex])
        # Equilibrate columns: the powers of a ~ 0.05 rad² span six decades.
        scale = np.max(np.abs(A), axis=0)
        sol = np.linalg.solve(A / scale, rhs)
        return sol / scale

    def _check_monotone(self) -> None:
        """Definition 3.3.1 needs f′ increasing: check f″ ≥ 0 across the transition."""
        a = np.linspace(self.a_j, self.a_th, 201)
        if np.min(self.d2(a)) < -1e-9 * max(1.0, np.max(np.abs(self.d2(a)))):
            raise ValueError(
                f"rho = {self.rho} is too large for the transition width "
                f"(a_th - a_j = {self.a_th - self.a_j:.3g} rad^2): f' would not be monotone "
                "(Definition 3.3.1); decrease rho or widen delta")

    def transition(self, a, deriv: int = 0):
        """Transition polynomial f_t (3.9) or its derivative (3.14)-(3.15) at a (any a)."""
        _, p1, p2, p3, p4, p5 = self.phi
        a = np.asarray(a, dtype=float)
        if deriv == 0:
            return (((p1 * a + p2) * a + p3) * a + p4) * a + p5
        if deriv == 1:
            return ((4 * p1 * a + 3 * p2) * a + 2 * p3) * a + p4
        if deriv == 2:
            return (12 * p1 * a + 6 * p2) * a + 2 * p3
        raise ValueError(f"deriv must be 0, 1 or 2; got {deriv!r}")

    def exponential(self, a, deriv: int = 0):
        """Exponential branch exp(ρa) − φ0 of (3.8) or its derivative at a (any a)."""
        a = np.asarray(a, dtype=float)
        ex = np.exp(self.rho * np.minimum(a, 700.0 / self.rho))  # no overflow warnings
        if deriv == 0:
            return ex - self.phi[0]
        if deriv in (1, 2):
            return self.rho**deriv * ex
        raise ValueError(f"deriv must be 0, 1 or 2; got {deriv!r}")

    def _piecewise(self, a, deriv: int):
        if isinstance(a, float):
            # One sample of a control law: the branch alone, in plain floats (the same IEEE
            # operations as the array path, so the same values, at a fraction of the cost).
            if a <= self.a_j:
                return 0.0
            if a <= self.a_th:
                return float(self.transition(a, deriv))
            return float(self.exponential(a, deriv))
        a = np.asarray(a, dtype=float)
        out = np.where(a <= self.a_j, 0.0,
                       np.where(a <= self.a_th, self.transition(a, deriv), self.exponential(a, deriv)))
        return out if out.ndim else float(out)

    def value(self, a):
        """fʲ_b(a), a = y² in rad² (scalar or array)."""
        return self._piecewise(a, 0)

    def d1(self, a):
        """f′ = dfʲ_b/da (with respect to y², as in (3.12), (3.17), (3.21)), 1/rad²·(units of f)."""
        return self._piecewise(a, 1)

    def d2(self, a):
        """f″ = d²fʲ_b/da²."""
        return self._piecewise(a, 2)


class OutputBoundingFunction:
    """fb,ᵢ(yᵢ²) of (3.7) for one output: a max side and a min side (selected by sign of y).

    Parameters
    ----------
    y_max, y_min : float
        Limits, rad, with y_min < 0 < y_max (see module docstring).
    delta : float
        δᵢ > 0, rad.
    rho_max, rho_min : float
        Growth rates of each side, 1/rad².
    """

    def __init__(self, y_max: float, y_min: float, delta: float, rho_max: float, rho_min: float):
        if not (float(y_min) < 0.0 < float(y_max)):
            raise ValueError(
                f"y_min < 0 < y_max is required (bounding functions act on y^2); "
                f"got y_min={y_min!r}, y_max={y_max!r}")
        self.delta = positive_scalar("delta", delta)
        self.max_side = BoundingFunction(y_max, y_max + self.delta, rho_max)
        self.min_side = BoundingFunction(y_min, y_min - self.delta, rho_min)

    def _eval(self, y, method: str):
        if isinstance(y, float):  # np.float64 too: one sample (see BoundingFunction._piecewise)
            side = self.max_side if y >= 0.0 else self.min_side
            return getattr(side, method)(float(y * y))
        y = np.asarray(y, dtype=float)
        a = y**2
        upper = getattr(self.max_side, method)(a)
        lower = getattr(self.min_side, method)(a)
        out = np.where(y >= 0.0, upper, lower)
        return out if out.ndim else float(out)

    def value(self, y):
        """fb(y²)."""
        return self._eval(y, "value")

    def d1(self, y):
        """f′b(y²) = dfb/d(y²)."""
        return self._eval(y, "d1")

    def d2(self, y):
        """f″b(y²)."""
        return self._eval(y, "d2")

    def f_prime_star_slope(self, y):
        """∂F′*/∂y = 2y f″b(y²) / (1 + f′b(y²))², 1/rad: the slope of the diagonal entry of (3.17)
        with respect to the output itself (chain rule through a = y²)."""
        y = np.asarray(y, dtype=float)
        out = 2.0 * y * self.d2(y) / (1.0 + self.d1(y)) ** 2
        return out if np.ndim(out) else float(out)


class BoundingFunctionSet:
    """Bounding functions of all p constrained outputs: F′(y) (3.21) and F′*(y) (3.17).

    Parameters
    ----------
    y_max, y_min, delta : array_like, shape (p,)
        Limits and transition widths, rad.
    rho_max, rho_min : array_like, shape (p,)
        Growth rates, 1/rad².
    """

    def __init__(self, y_max, y_min, delta, rho_max, rho_min):
        y_max = as_vector("y_max", y_max)
        p = y_max.size
        y_min = as_vector("y_min", y_min, p)
        delta = as_vector("delta", delta, p)
        rho_max = as_vector("rho_max", rho_max, p)
        rho_min = as_vector("rho_min", rho_min, p)
        self.p = p
        self.outputs = [OutputBoundingFunction(y_max[i], y_min[i], delta[i], rho_max[i], rho_min[i])
                        for i in range(p)]

    @classmethod
    def from_table_deg(cls, table_deg, rho_min, rho_max):
        """Build from the dissertation's [ymax,1 ymin,1 δ1 ymax,2 ymin,2 δ2 …] in deg (3.57), (3.58).

        ``rho_min`` and ``rho_max`` are per output, 1/rad² (E3: ρα = 2, ρβ = 3;
        E4 recovery (3.59): ρ*,min/max α = 2, ρ*,min/max β = 2.35).
        """
        t = np.deg2rad(as_vector("table_deg", table_deg))
        if t.size % 3:
            raise ValueError("table_deg must hold triples [ymax ymin delta] per output")
        t = t.reshape(-1, 3)
        return cls(t[:, 0], t[:, 1], t[:, 2], rho_max, rho_min)

    def values(self, y) -> np.ndarray:
        """[fb,ᵢ(yᵢ²)], shape (p,)."""
        return np.array([o.value(y[i]) for i, o in enumerate(self.outputs)])

    def f_prime(self, y) -> np.ndarray:
        """Diagonal of F′(y) (3.21), shape (p,)."""
        return np.array([o.d1(y[i]) for i, o in enumerate(self.outputs)])

    def f_prime_star(self, y) -> np.ndarray:
        """Diagonal of F′*(y) = F′(I + F′)⁻¹ (3.17), values in [0, 1), shape (p,)."""
        fp = self.f_prime(y)
        return fp / (1.0 + fp)

    def f_prime_star_slope(self, y) -> np.ndarray:
        """Diagonal of ∂F′*/∂y (1/rad), shape (p,); see :meth:`OutputBoundingFunction.f_prime_star_slope`."""
        return np.array([o.f_prime_star_slope(y[i]) for i, o in enumerate(self.outputs)])
