"""Constant observer gains of Appendix D and the run-time Hurwitz check of HO.

Appendix D prints the observer error-dynamics matrices HO of (4.91) and (5.93) with the
constant gains filled in; the gain matrices H (rows = observer states, columns = measured
outputs) are read off them here:

* D.1 (chapter 4, y = [VT, θ, q], x̂ = [V̂T, θ̂, α̂, q̂]): HO row VT = [−15, −0.01, ·, 0],
  row θ = [−1e−4, −20, 0, 0], row α = [−0.001, −0.5, ·, 0.25], row q = [−5e−5, −0.1, ·, −10],
  i.e. h_VT = [15, 0.01, 0], h_θ = [1e−4, 20, 1], h_α = [0.001, 0.5, 0.75],
  h_q = [5e−5, 0.1, 10] (the θ row's "0" in the q column is 1 − h3θ, the α row's 0.25 is
  1 − h3α).
* D.2 (chapter 5, y = [VT, Φ, xr], x̂ = [V̂T, Φ̂, x̂a, x̂r]): the h blocks as printed.

Sign adaptation (kept selectable, no longer the default): the printed gains were tuned for
the dissertation's AFRL GHV. The α̃-q̃ (β̃-r̃) coupling entries of HO stabilise the slow α̃
(β̃) mode only when they have the sign −sign(Ĉm1) (−sign(Ĉn1)). With the c.g. at the moment
reference centre (``GhvVehicle.x_cg_ft = 0``) the fitted Ĉm1 = −0.063 and Ĉn1 = +0.035 per
rad (statically stable in pitch and yaw), the printed signs are the stabilising ones and HO
of (4.91)/(5.93) at the Mach 6 trim is Hurwitz with the printed D.1 / D.2 gains (max Re λ
−0.238 / −0.226 1/s; ``test_estimation_observers`` measures it), so the printed gains are
the observers' default. With the earlier c.g. 12 ft aft (Ĉm1 = +0.0185) the printed D.1 gave
+0.0185 1/s; the adapted gains (every printed magnitude kept, only the sign of those coupling
entries flipped) remain for such models ("D1_sign_adapted", "D2_sign_adapted"). They equal
the printed gains whenever the signs already agree (D.2 up to the rounding of cos α_ref).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["D1_GAINS", "d2_gains", "adapt_coupling_signs", "adapt_coupling_signs_6dof",
           "hurwitz_diagnostics", "n_rk4_substeps", "MAX_RK4_SUBSTEPS"]

#: Cap on the RK4 sub-steps per sample (a diverging bound would otherwise stall the run).
MAX_RK4_SUBSTEPS = 200

#: H of (4.71), (4.77), (4.81), (4.86): rows [VT, θ, α, q], columns [VT, θ, q] (Appendix D.1).
D1_GAINS = np.array([
    [15.0, 0.01, 0.0],
    [1e-4, 20.0, 1.0],
    [0.001, 0.5, 0.75],
    [5e-5, 0.1, 10.0],
])


def d2_gains() -> np.ndarray:
    """H of (5.72), (5.78), (5.82), (5.87), Appendix D.2, shape (9, 7).

    Rows [VT, φ, θ, ψ, β, α, p, q, r]; columns [VT, φ, θ, ψ, p, q, r].
    """
    h = np.zeros((9, 7))
    h[0] = [15.0, 1e-4, 1e-2, 1e-4, 0.0, 0.0, 0.0]  # h1VT, h2VT, h3VT
    h[1:4, 0] = [0.0, 1e-4, 0.0]  # h1Φ
    h[1:4, 1:4] = np.diag([10.0, 20.0, 10.0])  # h2Φ
    h[1:4, 4:7] = [[0, 0, 0], [0, 1, 0], [0, 0, 0]]  # h3Φ
    h[4:6, 0] = [0.0, 1e-3]  # h1a
    h[4:6, 1:4] = [[0, 0, 0.01], [0, 0.5, 0]]  # h2a
    h[4:6, 4:7] = [[0, 0, 0.01], [0, 0.75, 0]]  # h3a
    h[6:9, 0] = [0.0, 5e-5, 0.0]  # h1r
    h[6:9, 1:4] = [[0, 0, 0], [0, 0.1, 0], [0, 0, 0]]  # h2r
    h[6:9, 4:7] = np.diag([20.0, 10.0, 20.0])  # h3r
    return h


def adapt_coupling_signs(gains: np.ndarray, cm1_hat: float) -> np.ndarray:
    """D.1 gains with the α̃-q̃ entry of HO, 1 − h3α, given the sign −sign(Ĉm1).

    The slow α̃ mode of (4.90) is, to first order in the small coupling,
    λα ≈ −ĈL1 q̄S/(m VT) + (1 − h3α)·(q̄Sc̄ Ĉm1/Îy)/h3q: it is stabilised by the coupling
    only when (1 − h3α) Ĉm1 < 0. Returns a copy; |1 − h3α| is kept.
    """
    g = np.array(gains, dtype=float, copy=True)
    coupling = abs(1.0 - g[2, 2])
    g[2, 2] = 1.0 + math.copysign(coupling, cm1_hat)
    return g


def adapt_coupling_signs_6dof(gains: np.ndarray, cm1_hat: float, cn1_hat: float,
                              alpha_ref_rad: float) -> np.ndarray:
    """D.2 gains with the α̃-q̃ and β̃-r̃ entries of HO(3,4) − h3a given the stabilising sign.

    α row: HO(3,4)[α, q] = 1 − h3a[α, q] gets −sign(Ĉm1) (as :func:`adapt_coupling_signs`).
    β row: HO(3,4)[β, r] = −cos α̂ − h3a[β, r] couples with HO(4,3)[r, β] ∝ Ĉn1; it is
    given the sign −sign(Ĉn1), magnitude |−cos α_ref − h3a[β, r]| kept (α_ref: trim α).
    """
    g = np.array(gains, dtype=float, copy=True)
    c_aq = abs(1.0 - g[5, 5])
    g[5, 5] = 1.0 + math.copysign(c_aq, cm1_hat)
    ca = math.cos(alpha_ref_rad)
    c_br = abs(-ca - g[4, 6])
    g[4, 6] = -ca + math.copysign(c_br, cn1_hat)
    return g


def validate_gain_choice(gains, presets: tuple[str, str], shape: tuple[int, int], gamma: float) -> None:
    """Check an observer's ``gains`` (a preset name or a finite array of ``shape``) and ``gamma``."""
    if isinstance(gains, str):
        if gains not in presets:
            raise ValueError(f"gains = {gains!r} must be '{presets[0]}', '{presets[1]}' "
                             f"or a ({shape[0]}, {shape[1]}) array")
    else:
        g = np.asarray(gains, dtype=float)
        if g.shape != shape or not np.all(np.isfinite(g)):
            raise ValueError(f"gains must be a finite ({shape[0]}, {shape[1]}) array, got shape {g.shape}")
    if not (gamma >= 0.0 and math.isfinite(gamma)):
        raise ValueError(f"gamma = {gamma!r} must be finite and >= 0")


def hurwitz_diagnostics(ho: np.ndarray, prefix: str = "HO") -> dict:
    """Run-time check of the observer error matrix.

    Returns a dict: ``<prefix>_hurwitz`` (1.0 if every eigenvalue has a negative real
    part), ``<prefix>_max_real_eig`` (1/s) and ``<prefix>_sym_max_eig`` (largest eigenvalue
    of HO + HOᵀ; (4.92)/(5.94) need it < 0).
    """
    if not np.all(np.isfinite(ho)):  # a diverged observer: report, do not raise
        return {f"{prefix}_hurwitz": 0.0, f"{prefix}_max_real_eig": math.nan,
                f"{prefix}_sym_max_eig": math.nan}
    max_re = float(np.max(np.linalg.eigvals(ho).real))
    sym = float(np.max(np.linalg.eigvalsh(ho + ho.T)))
    return {f"{prefix}_hurwitz": 1.0 if max_re < 0.0 else 0.0,
            f"{prefix}_max_real_eig": max_re,
            f"{prefix}_sym_max_eig": sym}


def n_rk4_substeps(dt: float, n_min: int, fastest_rate: float) -> int:
    """RK4 sub-steps for one sample so that |λ|·h <= 1 for the fastest observer rate.

    The time-varying gains H_VT1, H_q1 (H_r1) of (4.113)-(4.114)/(5.123)-(5.124) grow with
    the square of the bounds η̄ and can make the observer stiff; the sub-steps keep the
    explicit RK4 integration of the continuous observer stable (its stability limit is
    |λ|h ≈ 2.8). Capped at :data:`MAX_RK4_SUBSTEPS`.
    """
    if not math.isfinite(fastest_rate):
        return MAX_RK4_SUBSTEPS
    need = int(math.ceil(abs(fastest_rate) * dt / 1.0))
    return int(min(max(int(n_min), need, 1), MAX_RK4_SUBSTEPS))
