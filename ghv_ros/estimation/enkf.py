"""Ensemble Kalman filter of (4.133)-(4.137), longitudinal (4.1) or 6-DOF (1.24) state.

Algorithm (one sample k, ensemble X of shape (N, n), rows = members x̂ⁱ):

* mean and sample covariance (4.133)-(4.134): x̂ = (1/N) Σ x̂ⁱ,
  P = (1/(N−1)) Σ (x̂ⁱ − x̂)(x̂ⁱ − x̂)ᵀ;
* forecast (4.135): each member through the assumed model ẋ = f̂(x) + ĝ(x) u over the
  sample interval (explicit Euler or Heun sub-steps, u held), plus process noise
  wⁱ ~ N(0, Qf) drawn per member and per sample;
* perturbed measurements (4.136): yⁱ = y + vⁱ, vⁱ ~ N(0, Rf);
* update (4.137): x̂ⁱ ← x̂ⁱ⁻ + P⁻Cᵀ(C P⁻ Cᵀ + Rf)⁻¹ (yⁱ − C x̂ⁱ⁻), with P⁻ the sample
  covariance of the forecast ensemble (the printed subscripts k−1 on P and on x̂ⁱ⁻ in
  (4.137) are read as the forecast at k, the standard EnKF);
* the estimate is the updated ensemble mean (4.133).

Everything is vectorised over the members (no per-member Python loop); the model is
:mod:`ghv_ros.estimation.batch_model`. Random numbers come from one numpy Generator seeded
from ``EnkfConfig.seed``.

Units and Qf, Rf
----------------
Internally ft/s, rad, rad/s, and ``EnkfConfig.qf`` / ``rf`` are in those units (variance per
sample). The dissertation prints Qf (4.131), (5.145), E9 and Rf (4.132), (5.146) without
units; :func:`experiment_noise` converts them reading the angle entries as deg², deg²/s²
(the same unit as its σq = 0.1 deg/s), per filter sample. With this reading, σ(α) of the
E5 process noise is 0.1 deg per 10 ms sample. ``angle_unit="rad"`` gives the other reading
(σ(α) 5.7 deg per sample: not usable). Reading the entries as continuous-time intensities
per second (per-sample Qf·T) was measured too (E5 α̂ converges, but NEES 15 for n = 4 and
E7 NEES 32 for n = 9: over-confident) and is not used. ``experiment_noise(...,
qf_variant="consistent")`` gives the Qf the closed loops use by default (its docstring has
the measured reasons); ``"printed"`` the values as printed.

Missing channels: a channel that is NaN at a sample is left out of that update (the filter
uses the rows of C and Rf of the channels present); with none present the sample is a pure
forecast.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ghv_ros.estimation.batch_model import LongitudinalBatch, SixDofBatch
from ghv_ros.estimation.interface import (EstimateOutput, altitude_for_qbar, fill_full_state,
                                          measured_vector, split_input)
from ghv_ros.models.ghv.state import ALPHA, BETA, P, PHI, PSI, Q, R, THETA, VT

__all__ = ["EnkfConfig", "EnsembleKalmanFilter", "experiment_noise", "MODEL_LAYOUT",
           "QF_VARIANTS", "HIGH_NOISE_RATE_QF_DPS2"]

#: Per model: (filter state -> Ghv6Dof index, measured channels, filter-state index of each).
MODEL_LAYOUT = {
    "longitudinal": ((VT, THETA, ALPHA, Q), ("airspeed", "theta", "q"), (0, 1, 3)),
    "six_dof": ((VT, PHI, THETA, PSI, BETA, ALPHA, P, Q, R),
                ("airspeed", "phi", "theta", "psi", "p", "q", "r"), (0, 1, 2, 3, 6, 7, 8)),
}


def _as_matrix(name: str, value, n: int) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if a.ndim == 1:
        if a.shape != (n,):
            raise ValueError(f"{name} diagonal must have shape ({n},), got {a.shape}")
        a = np.diag(a)
    if a.shape != (n, n):
        raise ValueError(f"{name} must have shape ({n},) or ({n}, {n}), got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite")
    return a


@dataclass
class EnkfConfig:
    """EnKF parameters.

    Attributes
    ----------
    model : str
        ``"longitudinal"`` (x = [VT, θ, α, q], y = [VT, θ, q]; E5) or ``"six_dof"``
        (x = [VT, φ, θ, ψ, β, α, p, q, r], y = [VT, φ, θ, ψ, p, q, r]; E7, E9).
    qf : array (n,) or (n, n)
        Process-noise covariance Qf per sample, internal units; symmetric PSD.
    rf : array (m,) or (m, m)
        Measurement-noise covariance Rf, internal units; symmetric positive definite
        (the update needs Rf non-singular, section 4.6).
    x0 : array (n,)
        Initial ensemble mean (filter-state order).
    p0_std : array (n,)
        Initial ensemble spread, 1-σ per state, >= 0.
    n_members : int
        Ensemble size N in [2, 100000] (dissertation: 100).
    period_s : float
        Sample time, s, in (0, 1].
    n_substeps : int
        Integration sub-steps per sample in [1, 1000].
    integrator : str
        ``"euler"`` or ``"heun"``.
    h_ft : float
        Altitude for q̄ when the altitude channel is not measured, ft.
    seed : int
        Seed of the numpy Generator, in [0, 2**63).
    """

    model: str = "longitudinal"
    qf: np.ndarray = field(default_factory=lambda: np.zeros(4))
    rf: np.ndarray = field(default_factory=lambda: np.ones(3))
    x0: np.ndarray = field(default_factory=lambda: np.array([5865.7, 0.0, 0.032, 0.0]))
    p0_std: np.ndarray = field(default_factory=lambda: np.zeros(4))
    n_members: int = 100
    period_s: float = 0.01
    n_substeps: int = 1
    integrator: str = "heun"
    h_ft: float = 80_000.0
    seed: int = 0

    def validate(self) -> None:
        if self.model not in MODEL_LAYOUT:
            raise ValueError(f"model = {self.model!r} must be one of {sorted(MODEL_LAYOUT)}")
        n = len(MODEL_LAYOUT[self.model][0])
        m = len(MODEL_LAYOUT[self.model][1])
        qf = _as_matrix("qf", self.qf, n)
        if not np.allclose(qf, qf.T, rtol=0.0, atol=1e-12 * max(1.0, np.abs(qf).max())):
            raise ValueError("qf must be symmetric")
        if np.linalg.eigvalsh(qf).min() < -1e-12 * max(1.0, np.abs(qf).max()):
            raise ValueError("qf must be positive semi-definite")
        rf = _as_matrix("rf", self.rf, m)
        if not np.allclose(rf, rf.T, rtol=0.0, atol=1e-12 * max(1.0, np.abs(rf).max())):
            raise ValueError("rf must be symmetric (Rf = E[v vᵀ])")
        try:
            np.linalg.cholesky(rf)
        except np.linalg.LinAlgError:
            raise ValueError("rf must be positive definite: the EnKF update needs a "
                             "non-singular Rf (section 4.6)") from None
        if np.asarray(self.x0, float).shape != (n,):
            raise ValueError(f"x0 must have shape ({n},) for model {self.model!r}")
        if not np.all(np.isfinite(self.x0)) or not float(self.x0[VT]) > 0:  # VT == LON_VT
            raise ValueError(f"x0 = {self.x0!r} must be finite with VT > 0")
        p0 = np.asarray(self.p0_std, float)
        if p0.shape != (n,) or not np.all(p0 >= 0) or not np.all(np.isfinite(p0)):
            raise ValueError(f"p0_std must have shape ({n},), finite, >= 0")
        if not (2 <= int(self.n_members) <= 100_000):
            raise ValueError(f"n_members = {self.n_members!r} must be in [2, 100000]")
        if not (0.0 < self.period_s <= 1.0):
            raise ValueError(f"period_s = {self.period_s!r} must be in (0, 1] s")
        if not (1 <= int(self.n_substeps) <= 1000):
            raise ValueError(f"n_substeps = {self.n_substeps!r} must be in [1, 1000]")
        if self.integrator not in ("euler", "heun"):
            raise ValueError(f"integrator = {self.integrator!r} must be 'euler' or 'heun'")
        if not (-16_000.0 <= self.h_ft <= 280_000.0):
            raise ValueError(f"h_ft = {self.h_ft!r} must be in [-16000, 280000] ft")
        if not (0 <= int(self.seed) < 2**63):
            raise ValueError(f"seed = {self.seed!r} must be in [0, 2**63)")


#: Qf variants of :func:`experiment_noise`
QF_VARIANTS = ("printed", "consistent")
#: rate entries of the "consistent" Qf of E7 in the high-noise case, (deg/s)² per sample (the
#: text: 4 in every case; reasons in :func:`experiment_noise`)
HIGH_NOISE_RATE_QF_DPS2 = 0.02


def experiment_noise(experiment: str, noise: str = "low", angle_unit: str = "deg",
                     qf_variant: str = "printed") -> tuple[np.ndarray, np.ndarray]:
    """(Qf diag, Rf diag) of the dissertation's EnKF runs, internal units.

    Parameters
    ----------
    experiment : str
        ``"E5"`` ((4.131)-(4.132)), ``"E7"`` ((5.145)-(5.146)) or ``"E9"`` (section 6.3).
    noise : str
        ``"low"`` (σ = 7.07 ft/s, 0.1 deg/s) or ``"high"`` (10 ft/s, 0.5 deg/s); E9 has
        one case (3.16 ft/s, 0.1 deg/s) and ignores it.
    angle_unit : str
        Unit the printed angle entries are read in: ``"deg"`` (default) or ``"rad"``.
    qf_variant : str
        ``"printed"``: Qf as printed for the experiment. ``"consistent"``: the E7 values
        (5.145) for every experiment (E5: VT 1, α 1e−3 deg², q 4 (deg/s)² of (5.145) with
        θ 1e−5 deg² of (4.131)); Rf unchanged. Why (measured in the closed loops of
        ``ghv_ros.sim.observer_loops``, benchmarks/observer_closed_loop.py): the three
        filters see the same vehicle and the same assumed-model errors, yet (4.131) and
        section 6.3 print α entries of 1e−2 deg² per sample (10× (5.145)) and VT entries of
        50 and 30 (ft/s)² (50×, 30×). With them α̂ random-walks at 1 deg/√s, faster than the
        pitch-moment information in q̇ corrects it: E5 α̂ settles on the lift model alone
        (last-quarter error 1.5 deg, the "does not converge" of the open-loop runs) and E9
        is over-confident (NEES 33 against 9). With (5.145) the E7 filter is consistent in
        closed loop (NEES 7.1 for n = 9); (5.145) on E5 and E9 gives converging α̂ with NEES
        4-5 (n = 4) and 12-13 (n = 9). The one-step error of the assumed model the filter
        really sees is far smaller than any of these (truth loop: 0.005-0.009 ft/s,
        1-3e−4 deg, 0.02-0.06 deg/s per 10 ms sample); what Qf must cover is the slowly
        varying bias of the perturbed coefficients, not white noise.

        E7 at high noise (σ 0.5 deg/s), "consistent" only: the rate entries are
        :data:`HIGH_NOISE_RATE_QF_DPS2` = 0.02 instead of 4 (deg/s)². Why (measured,
        benchmarks/observer_closed_loop.py): with 4 the filter's rate states are the sensors
        passed through (gain Qf/(Qf + Rf) = 0.94; x̂r − xr 0.47-0.53 deg/s RMS against σ = 0.5),
        and the law, which flies on the estimator's rates (``LoopParams.law_rates``), gets the
        full noise: in E7 the surface commands jitter 8 deg per 10 ms sample against the 1 deg
        the 100 deg/s actuators follow, and both cases diverge (19.8 s, 18.6 s), as they do with
        the measured rates and even with the true α, β. In that loop the filter's model predicts
        the rates to 0.02-0.07 deg/s per sample (one-step error on the truth, 1-σ), which 0.02
        (σ 0.14 deg/s) still covers: x̂r − xr 0.17-0.24 deg/s RMS, jitter 1.6-1.7 deg per
        sample, and over sensor seeds 7-13 both cases fly (14 of 14 runs: α̂ RMS ≤ 0.30, peak ≤
        0.85 deg, NEES 8.3 for n = 9). Larger entries fly worse (0.04: α̂ RMS ≤ 0.42, NEES 10.5;
        0.1: α̂ peak up to 1.3 deg, NEES 14); 0.2 and 0.4 lose case 2 for one of three seeds
        (0.4 flies case 1 4 deg RMS off in φ). E5 keeps the printed 4 at high noise: its law
        flies on it, and 0.02 trades the last quarter for RMS and peak (means of three sensor
        seeds, α̂ RMS 0.56 → 0.30 deg, peak 1.37 → 0.86, last quarter 0.43 → 0.47; with the
        table's seed 7, 0.37 / 0.80 / 0.38 → 0.34 / 0.93 / 0.51). At low noise the printed 4 is
        kept: there the sensor noise does not hurt the law, and a small rate entry moves the
        rates' model bias (a mean one-step error of up to −1 deg/s² in ṗ and q̇ with the
        perturbed model) into α̂ (E7 case 1 low, α̂ RMS 0.10 deg with 4, 0.16 with 0.1, 0.25
        with 0.04; means of three seeds). The entry is tied to the loop it was measured in: on a
        high-noise truth-estimator run like the one test_estimation_accuracy records (E7 case 1,
        16 s; the law on the measured rates: surface commands jitter 7.6 deg per sample, which
        the actuators do not follow) the model's one-step rate error is 1.0-1.1 deg/s, and there
        0.02 is over-confident (E7 high α̂ RMS 0.17 → 0.35 deg, last quarter 0.09 → 0.52, NEES
        15 → 25; that test's bounds still hold).
    """
    if angle_unit not in ("deg", "rad"):
        raise ValueError(f"angle_unit = {angle_unit!r} must be 'deg' or 'rad'")
    if qf_variant not in QF_VARIANTS:
        raise ValueError(f"qf_variant = {qf_variant!r} must be one of {QF_VARIANTS}")
    if noise not in ("low", "high"):
        raise ValueError(f"noise = {noise!r} must be 'low' or 'high'")
    sig_v, sig_w_deg = {"low": (7.07, 0.1), "high": (10.0, 0.5)}[noise]
    s = (math.pi / 180.0) ** 2 if angle_unit == "deg" else 1.0  # printed angle entries
    d2 = (math.pi / 180.0) ** 2  # the σ of the rate sensors is stated in deg/s
    if experiment == "E5":
        qf = [50.0, 1e-5 * s, 0.01 * s, 4.0 * s]
        rf = [sig_v ** 2, 1e-6 * s, sig_w_deg ** 2 * d2]
    elif experiment == "E7":
        qf = [1.0, 0.01 * s, 0.1 * s, 0.01 * s, 1e-4 * s, 1e-3 * s, 4.0 * s, 4.0 * s, 4.0 * s]
        rf = [sig_v ** 2] + [1e-6 * s] * 3 + [sig_w_deg ** 2 * d2] * 3
    elif experiment == "E9":
        # Section 6.3: σ = 3.16 ft/s and 0.1 deg/s (E[v²VT] is not printed: σ² is used).
        qf = [30.0, 1e-5 * s, 0.1 * s, 1e-5 * s, 1e-4 * s, 1e-2 * s, 4.0 * s, 4.0 * s,
              4.0 * s]
        rf = [3.16 ** 2] + [1e-6 * s] * 3 + [0.1 ** 2 * d2] * 3
    else:
        raise ValueError(f"experiment = {experiment!r} must be 'E5', 'E7' or 'E9'")
    if qf_variant == "consistent":
        # E7 at high noise only (docstring); E9 has one noise case (σ 0.1 deg/s)
        r = HIGH_NOISE_RATE_QF_DPS2 * d2 if (noise == "high" and experiment == "E7") else 4.0 * s
        q7 = [1.0, 0.01 * s, 0.1 * s, 0.01 * s, 1e-4 * s, 1e-3 * s, r, r, r]
        qf = [1.0, 1e-5 * s, 1e-3 * s, r] if experiment == "E5" else q7
    qf, rf_arr = np.array(qf), np.array(rf)
    return qf, rf_arr


class EnsembleKalmanFilter:
    """EnKF component (4.133)-(4.137).

    Parameters
    ----------
    config : EnkfConfig
    coeffs : AssumedCoefficients
        The filter's model coefficients (the assumed, possibly perturbed, model).
    vehicle : GhvVehicle, optional
        Known mass/geometry/thrust.

    Attributes
    ----------
    ensemble : ndarray (N, n)
        Current members, filter-state order.
    period_s : float
    channels : tuple of str
        Measured channels used, in innovation order.
    """

    def __init__(self, config: EnkfConfig, coeffs, vehicle=None):
        config.validate()
        self.config = config
        self.period_s = float(config.period_s)
        self._to12, self.channels, self._meas_idx = MODEL_LAYOUT[config.model]
        self._meas_idx = np.array(self._meas_idx)
        batch = LongitudinalBatch if config.model == "longitudinal" else SixDofBatch
        self.model = batch(coeffs, vehicle)
        n = self.model.n_states
        self.n = n
        self._rate_rows = [3] if config.model == "longitudinal" else [6, 7, 8]
        self._qf = _as_matrix("qf", config.qf, n)
        # Qf may be singular (PSD): factor it through its eigen-decomposition.
        w, v = np.linalg.eigh(self._qf)
        self._lq = v * np.sqrt(np.clip(w, 0.0, None))
        self._rf = _as_matrix("rf", config.rf, len(self.channels))
        self._rf_cache: dict = {}
        self.rng = np.random.default_rng(int(config.seed))
        self.reset()

    def reset(self) -> None:
        """Re-draw the initial ensemble around ``x0`` (continues the Generator stream)."""
        c = self.config
        n_mem = int(c.n_members)
        self.ensemble = (np.asarray(c.x0, float)[None, :]
                         + self.rng.standard_normal((n_mem, self.n)) * np.asarray(c.p0_std))
        self._t = None

    # -- pieces ---------------------------------------------------------------------------
    def mean(self) -> np.ndarray:
        """Ensemble mean (4.133), shape (n,)."""
        return self.ensemble.mean(axis=0)

    def covariance(self) -> np.ndarray:
        """Sample covariance (4.134), shape (n, n)."""
        a = self.ensemble - self.ensemble.mean(axis=0)
        return a.T @ a / (self.ensemble.shape[0] - 1)

    def _forecast(self, dt: float, surf: np.ndarray, thr: float, h: float,
                  nu: np.ndarray | None = None) -> None:
        c = self.config
        x = self.ensemble
        sub = dt / int(c.n_substeps)
        if nu is None:
            f = self.model.xdot
        else:
            rows = self._rate_rows

            def f(xx, surf_, thr_, h_):
                d = self.model.xdot(xx, surf_, thr_, h_)
                d[:, rows] -= nu
                return d
        for _ in range(int(c.n_substeps)):
            k1 = f(x, surf, thr, h)
            if c.integrator == "euler":
                x = x + sub * k1
            else:
                k2 = f(x + sub * k1, surf, thr, h)
                x = x + 0.5 * sub * (k1 + k2)
        # (4.135): process noise per member, covariance Qf
        x = x + self.rng.standard_normal(x.shape) @ self._lq.T
        self.ensemble = x

    def _rf_parts(self, ok: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(Rf, chol(Rf)) restricted to the channels present (cached per pattern)."""
        key = ok.tobytes()
        parts = self._rf_cache.get(key)
        if parts is None:
            rf = self._rf[np.ix_(ok, ok)]
            parts = (rf, np.linalg.cholesky(rf))
            self._rf_cache[key] = parts
        return parts

    def _update(self, y: np.ndarray) -> tuple[np.ndarray, float]:
        """(4.136)-(4.137) with the channels present in y; returns (innovation, NIS)."""
        ok = np.isfinite(y)
        x = self.ensemble
        n_mem = x.shape[0]
        mean = x.sum(axis=0) / n_mem
        innov = y - mean[self._meas_idx]  # NaN where not measured
        if not ok.any():
            return innov, math.nan
        idx = self._meas_idx[ok]
        rf, l_r = self._rf_parts(ok)
        a = x - mean
        a_y = a[:, idx]
        pht = a.T @ a_y / (n_mem - 1)  # P⁻Cᵀ, (n, m)
        s = pht[idx] + rf  # C P⁻ Cᵀ + Rf, (m, m)
        y_ok = y[ok]
        y_pert = y_ok + self.rng.standard_normal((n_mem, idx.size)) @ l_r.T  # (4.136)
        # one solve for the gain and the NIS: S⁻¹ [(P⁻Cᵀ)ᵀ, ν]
        sol = np.linalg.solve(s, np.column_stack([pht.T, innov[ok]]))
        self.ensemble = x + (y_pert - x[:, idx]) @ sol[:, :-1]  # (4.137)
        return innov, float(innov[ok] @ sol[:, -1])

    # -- component interface -------------------------------------------------------------
    def step(self, t: float, measurement: dict, u_applied, nu=None) -> EstimateOutput:
        """Forecast from the previous sample to t with ``u_applied``, update with the
        measurement at t (the first call only updates).

        ``nu``: optional adaptive term ν of the observer-based law ((4.59): scalar, the q
        row; (5.60): (3,), the p, q, r rows), rad/s²; the forecast then uses
        f̂ + ĝu − ν for the body rates, the prediction the law itself makes (see
        ``longitudinal_observer``, (4.86)). None: the assumed model alone (the text's EnKF).
        """
        surf, thr = split_input(u_applied)
        h = altitude_for_qbar(measurement, self.config.h_ft)
        nu_arr = None
        if nu is not None:
            nu_arr = np.asarray(nu, dtype=float).reshape(-1)
            if nu_arr.shape != (len(self._rate_rows),) or not np.all(np.isfinite(nu_arr)):
                raise ValueError(f"nu must be finite with {len(self._rate_rows)} entries")
        if self._t is not None:
            dt = float(t) - self._t
            if not dt > 0.0:
                raise ValueError(f"t = {t!r} must increase (previous {self._t!r})")
            self._forecast(dt, surf, thr, h, nu_arr)
        self._t = float(t)
        y = measured_vector(measurement, self.channels)
        innov, nis = self._update(y)
        xm = self.mean()
        finite = bool(np.all(np.isfinite(xm)))
        est = dict(zip(self._to12, xm.tolist()))
        x12, mask = fill_full_state(est, measurement, h)
        var = self.ensemble.var(axis=0, ddof=1)
        std = np.full(12, math.nan)
        std[list(self._to12)] = np.sqrt(var)
        diag = {"nis": nis, "n_measured": float(np.isfinite(y).sum()),
                "ensemble_finite": 1.0 if finite else 0.0,
                "passthrough_mask": mask, "altitude_used_ft": h}
        return EstimateOutput(x12, std, innov, diag)
