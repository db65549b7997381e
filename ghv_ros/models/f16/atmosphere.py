"""Air-data computer of the Stevens & Lewis F-16 model (the textbook's ``ADC``).

A troposphere fit with a constant-temperature stratosphere above 35 000 ft; constants from
``aero_tables.json`` (section ``atmosphere``)::

    tfac = 1 - 0.703e-5 h
    T    = 519 tfac   (h < 35 000 ft),   390   (h >= 35 000 ft)      [deg R]
    rho  = 2.377e-3 tfac**4.14                                      [slug/ft^3]
    M    = VT / sqrt(1.4 * 1716.3 * T)
    qbar = 0.5 rho VT**2                                            [lbf/ft^2]
    ps   = 1715 rho T                                               [lbf/ft^2]

The textbook keeps the density formula above the tropopause too; so does this module.
"""

from __future__ import annotations

import math

from .tables import load_json


class Atmosphere:
    """Textbook ``ADC``: Mach number and dynamic pressure from airspeed and altitude."""

    __slots__ = ("rho0", "tfac_lapse", "T0", "T_strat", "h_trop", "rho_exp", "gamma_R", "ps_const")

    def __init__(self, data: dict | None = None):
        c = (load_json("aero_tables.json") if data is None else data)["atmosphere"]["constants"]
        self.rho0 = float(c["rho0_slug_per_ft3"])
        self.tfac_lapse = float(c["tfac_lapse_per_ft"])
        self.T0 = float(c["T0_rankine"])
        self.T_strat = float(c["T_stratosphere_rankine"])
        self.h_trop = float(c["tropopause_ft"])
        self.rho_exp = float(c["density_exponent"])
        self.gamma_R = float(c["gamma_air"]) * float(c["R_air_ft2_per_s2_R"])
        self.ps_const = float(c["ps_constant"])

    def density(self, h_ft: float) -> float:
        """Air density rho, slug/ft^3, at altitude ``h_ft`` (ft, positive up)."""
        return self.rho0 * (1.0 - self.tfac_lapse * h_ft) ** self.rho_exp

    def temperature(self, h_ft: float) -> float:
        """Static temperature, deg Rankine."""
        return self.T0 * (1.0 - self.tfac_lapse * h_ft) if h_ft < self.h_trop else self.T_strat

    def speed_of_sound(self, h_ft: float) -> float:
        """Speed of sound, ft/s."""
        return math.sqrt(self.gamma_R * self.temperature(h_ft))

    def adc(self, vt_fps: float, h_ft: float) -> tuple[float, float]:
        """Mach number and dynamic pressure (lbf/ft^2) at true airspeed ``vt_fps`` (ft/s)."""
        tfac = 1.0 - self.tfac_lapse * h_ft
        T = self.T0 * tfac if h_ft < self.h_trop else self.T_strat
        rho = self.rho0 * tfac ** self.rho_exp
        return vt_fps / math.sqrt(self.gamma_R * T), 0.5 * rho * vt_fps * vt_fps

    def static_pressure(self, h_ft: float) -> float:
        """Static pressure ps = 1715 rho T, lbf/ft^2 (not used by the equations of motion)."""
        return self.ps_const * self.density(h_ft) * self.temperature(h_ft)
