"""Total-velocity hold: the separate PID on throttle of dissertation section 1.4.

Section 1.4 (text lines ~1300-1310): "the total velocity, VT, is controlled using a
proportional-integral-derivative (PID) controller with the intention of maintaining airspeed.
The input to the controller is the desired total velocity, and the output is the air-fuel
equivalence ratio [...] translated into a throttle command, δth. [...] the PID controller is
considered separate from the NDI adaptive controller".

The dissertation prints no gains, no sample time and no limits for this PID, so they are ours:
the truth engine model here takes a throttle fraction in [0, 1] directly (no equivalence-ratio
stage), and the gains of :func:`ghv_vt_pid` were tuned here by pole placement on the speed
dynamics of this package's GHV (see :func:`pi_gains`) and checked in closed loop on the 6-DOF
model. The law is discrete and is meant to be stepped at its own sample time
(zero-order hold in between):

    e_k   = VT_cmd,k − VT_k                                        (ft/s)
    P_k   = Kp e_k
    D_k   = (τ D_{k−1} − Kd (VT_k − VT_{k−1})) / (τ + Ts)           derivative on measurement,
                                                                   first-order filter τ
    u_k   = sat(δth,trim + P_k + I_k + D_k, [δth,min, δth,max])
    I_{k+1} = I_k + Ki Ts e_k     only if that does not drive a saturated u_k further out
                                  (conditional-integration anti-windup), and I is clamped to
                                  the throttle range.
"""

from __future__ import annotations

import math
from numbers import Real

__all__ = ["VtPid", "ghv_vt_pid", "pi_gains", "GHV_VT_PID_GAINS"]


def _require(name: str, value: float, ok: bool, allowed: str) -> float:
    if not (isinstance(value, Real) and math.isfinite(value) and ok):
        raise ValueError(f"{name} = {value!r} is out of range; allowed: {allowed}")
    return float(value)


class VtPid:
    """Discrete PID from total-velocity error to throttle, with anti-windup and limits.

    Parameters
    ----------
    kp : float
        Proportional gain, throttle fraction per ft/s (>= 0).
    ki : float
        Integral gain, throttle fraction per (ft/s · s) (>= 0).
    kd : float
        Derivative gain on the measured VT, throttle fraction per ft/s² (>= 0).
    sample_time_s : float
        Sample time Ts, s (> 0).
    throttle_min, throttle_max : float
        Throttle limits, fraction, 0 <= min < max <= 1.
    throttle_trim : float
        Feed-forward throttle added to the PID sum (the trim throttle), within the limits.
    derivative_filter_s : float
        Time constant τ of the derivative filter, s (>= 0; 0 = unfiltered difference).
    """

    def __init__(
        self,
        kp: float,
        ki: float,
        kd: float,
        sample_time_s: float = 0.01,
        throttle_min: float = 0.0,
        throttle_max: float = 1.0,
        throttle_trim: float = 0.0,
        derivative_filter_s: float = 0.05,
    ) -> None:
        self.kp = _require("kp", kp, kp >= 0, ">= 0")
        self.ki = _require("ki", ki, ki >= 0, ">= 0")
        self.kd = _require("kd", kd, kd >= 0, ">= 0")
        self.sample_time_s = _require("sample_time_s", sample_time_s, sample_time_s > 0, "> 0 s")
        self.throttle_min = _require(
            "throttle_min", throttle_min, 0.0 <= throttle_min < 1.0, "0 <= throttle_min < 1")
        self.throttle_max = _require(
            "throttle_max", throttle_max, throttle_min < throttle_max <= 1.0,
            f"{throttle_min} < throttle_max <= 1")
        self.throttle_trim = _require(
            "throttle_trim", throttle_trim, throttle_min <= throttle_trim <= throttle_max,
            f"[{throttle_min}, {throttle_max}]")
        self.derivative_filter_s = _require(
            "derivative_filter_s", derivative_filter_s, derivative_filter_s >= 0, ">= 0 s")
        self.reset()

    def reset(self) -> None:
        """Zero the integral and derivative states; the next output is trim + P."""
        self._integral = 0.0
        self._derivative = 0.0
        self._vt_prev: float | None = None
        self._next_sample_t: float | None = None
        self.throttle = self.throttle_trim

    @property
    def integral(self) -> float:
        """Integral term I_k (throttle fraction)."""
        return self._integral

    def step(self, vt_cmd_fps: float, vt_fps: float) -> float:
        """Advance one sample: new throttle command (fraction) from VT command and measurement.

        Parameters
        ----------
        vt_cmd_fps : float
            Desired total velocity, ft/s.
        vt_fps : float
            Measured total velocity, ft/s.

        Returns
        -------
        float
            Throttle command δth in [throttle_min, throttle_max], held until the next sample.
        """
        ts = self.sample_time_s
        error = float(vt_cmd_fps) - float(vt_fps)
        if self._vt_prev is not None:
            tau = self.derivative_filter_s
            self._derivative = (tau * self._derivative
                                - self.kd * (float(vt_fps) - self._vt_prev)) / (tau + ts)
        self._vt_prev = float(vt_fps)

        unsat = self.throttle_trim + self.kp * error + self._integral + self._derivative
        throttle = min(max(unsat, self.throttle_min), self.throttle_max)

        # Conditional integration: freeze I while saturated and the error pushes outward.
        pushing_out = (unsat > self.throttle_max and error > 0) or (
            unsat < self.throttle_min and error < 0)
        if not pushing_out:
            self._integral += self.ki * ts * error
            # I alone never needs more than the full throttle range.
            lo = self.throttle_min - self.throttle_trim
            hi = self.throttle_max - self.throttle_trim
            self._integral = min(max(self._integral, lo), hi)
        self.throttle = throttle
        return throttle

    def update(self, t_s: float, vt_cmd_fps: float, vt_fps: float) -> float:
        """Call from a faster loop: steps only when a sample instant is reached, else holds.

        The first call samples at once; later ones at t0 + k·Ts (zero-order hold between).
        """
        if self._next_sample_t is None or t_s >= self._next_sample_t - 1e-9 * self.sample_time_s:
            self.step(vt_cmd_fps, vt_fps)
            base = t_s if self._next_sample_t is None else self._next_sample_t
            self._next_sample_t = base + self.sample_time_s
        return self.throttle


def pi_gains(thrust_per_throttle_fps2: float, bandwidth_rad_s: float,
             zeta: float) -> tuple[float, float]:
    """PI gains placing the poles of the speed loop at s² + 2ζω s + ω² = 0.

    Near trim the speed dynamics are, to first order, V̇T ≈ b·δth + (terms that cancel): the
    drag and the q̄-proportional thrust both scale with VT², so ∂V̇T/∂VT ≈ 2(T − D)/(m VT) = 0
    at trim, and b = ∂V̇T/∂δth = C_T,max q̄ cos α / m. With u = Kp e + Ki ∫e the loop is
    s² + b Kp s + b Ki = 0, hence Kp = 2ζω/b, Ki = ω²/b.

    Parameters
    ----------
    thrust_per_throttle_fps2 : float
        b, ft/s² per unit throttle (> 0).
    bandwidth_rad_s : float
        ω, rad/s (> 0).
    zeta : float
        ζ (> 0).

    Returns
    -------
    (kp, ki)
    """
    b = _require("thrust_per_throttle_fps2", thrust_per_throttle_fps2,
                 thrust_per_throttle_fps2 > 0, "> 0 ft/s²")
    w = _require("bandwidth_rad_s", bandwidth_rad_s, bandwidth_rad_s > 0, "> 0 rad/s")
    z = _require("zeta", zeta, zeta > 0, "> 0")
    return 2.0 * z * w / b, w * w / b


# Tuned for the GHV of this package at Mach 6, 80,000 ft (the dissertation prints no gains):
# b = C_T,max q̄ cos α / m = 100 ft² · 1,480 lbf/ft² · cos 1.84° / 6,216 slug = 23.8 ft/s² per
# unit throttle; ω = 0.3 rad/s, ζ = 1 (kept low so the E5/E7 VT noise, σ up to 10 ft/s, moves
# the throttle by at most ~0.25 if the PID is fed the noisy measurement); no derivative term
# (the speed plant is first order; D would only amplify that noise).
GHV_VT_PID_B_FPS2 = 23.8
GHV_VT_PID_BANDWIDTH_RAD_S = 0.3
GHV_VT_PID_ZETA = 1.0
_KP, _KI = pi_gains(GHV_VT_PID_B_FPS2, GHV_VT_PID_BANDWIDTH_RAD_S, GHV_VT_PID_ZETA)
GHV_VT_PID_GAINS = {"kp": _KP, "ki": _KI, "kd": 0.0}
"""Tuned gains: kp ≈ 0.0252 per ft/s, ki ≈ 0.00378 per ft, kd = 0."""


def ghv_vt_pid(throttle_trim: float, sample_time_s: float = 0.01) -> VtPid:
    """The VT-hold PID with the gains tuned for the GHV at Mach 6, 80,000 ft (not printed in
    the dissertation; see :data:`GHV_VT_PID_GAINS` and ``test/test_vt_pid.py``).

    Parameters
    ----------
    throttle_trim : float
        Trim throttle (fraction), e.g. ``trim_level(6, 80000).u[4]``.
    sample_time_s : float
        Sample time, s.
    """
    return VtPid(kp=GHV_VT_PID_GAINS["kp"], ki=GHV_VT_PID_GAINS["ki"], kd=GHV_VT_PID_GAINS["kd"],
                 sample_time_s=sample_time_s, throttle_trim=throttle_trim)
