"""Pitch-rate command selection with a rate limit, (4.32)-(4.43), section 4.3.1.

The rate loop tracks q̇m = aq qm + bq qd (4.32); to make θ follow an ideal trajectory θ*d the
desired pitch rate is

    qd = sat_q̄d(θ̇*d + Kθ eθ),   eθ = θd − θ                                   (4.39), (4.42)

and the actual desired attitude θd equals θ*d while the limit is not reached, otherwise
moves at θ̇d = −Kθ eθ (4.41), so that ėθ = −Kθ eθ + eq (∓ q̄d in saturation) (4.40), (4.43).

Integration: θd is kept as θ*d + δ with the offset δ integrated by forward Euler at the sample
time: δ̇ = θ̇d − θ̇*d is 0 outside saturation, so θd = θ*d holds exactly there (no drift
from integrating θ̇*d numerically), and δ̇ = −Kθeθ − θ̇*d while saturated.
"""

from __future__ import annotations

from .validation import positive_scalar


class PitchRateCommand:
    """Desired pitch rate qd from an attitude trajectory θ*d with the rate limit q̄d.

    Parameters
    ----------
    k_theta : float
        Attitude gain Kθ > 0, 1/s (E5: 2).
    q_limit : float
        Pitch-rate limit q̄d > 0, rad/s.
    dt : float
        Sample time, s.

    Attributes
    ----------
    offset : float
        δ = θd − θ*d, rad (0 until the limit is first reached).
    """

    def __init__(self, k_theta: float, q_limit: float, dt: float):
        self.k_theta = positive_scalar("k_theta", k_theta)
        self.q_limit = positive_scalar("q_limit", q_limit)
        self.dt = positive_scalar("dt", dt)
        self.offset = 0.0
        self.last: dict[str, float] = {}

    def step(self, theta_star: float, theta_star_dot: float, theta: float) -> float:
        """One sample: return qd (rad/s) and advance θd.

        Parameters
        ----------
        theta_star, theta_star_dot : float
            Ideal desired attitude θ*d (rad) and its rate θ̇*d (rad/s).
        theta : float
            Measured pitch attitude θ, rad.
        """
        theta_d = theta_star + self.offset
        e_theta = theta_d - theta                                   # (4.34)
        demand = theta_star_dot + self.k_theta * e_theta            # (4.39)
        if demand > self.q_limit:
            q_d, theta_d_dot = self.q_limit, -self.k_theta * e_theta  # (4.41)-(4.42)
        elif demand < -self.q_limit:
            q_d, theta_d_dot = -self.q_limit, -self.k_theta * e_theta
        else:
            q_d, theta_d_dot = demand, theta_star_dot
        self.offset += self.dt * (theta_d_dot - theta_star_dot)
        self.last = {"theta_d": theta_d, "e_theta": e_theta, "q_d": q_d,
                     "saturated": float(abs(demand) > self.q_limit)}
        return float(q_d)

    def reset(self) -> None:
        """θd = θ*d again."""
        self.offset = 0.0
