"""Engine of the Stevens & Lewis F-16: throttle gearing, power lag and thrust tables.

The engine state is the power level ``pow`` in percent (0..100; 50 % is military power).
Data and rules come from ``aero_tables.json`` (section ``engine``):

* ``tgear(thtl)``: commanded power, 64.94 thtl below thtl = 0.77, 217.38 thtl - 117.38 above;
* ``pdot(pow, cpow)``: first-order lag whose inverse time constant ``rtau`` depends on the
  power change, with afterburner light-up/shut-down by driving first toward 60 % / 40 %;
* ``thrust(pow, alt, mach)``: idle, military and maximum thrust tables [mach][altitude],
  linear interpolation/extrapolation, blended linearly in power on each side of 50 %.

Thrust acts along the body x axis through the c.g.
"""

from __future__ import annotations

from .tables import Table2D, UniformAxis, load_json


class Engine:
    """Textbook F-16 engine model (``TGEAR``, ``PDOT``, ``RTAU``, ``THRUST``)."""

    def __init__(self, data: dict | None = None):
        d = load_json("aero_tables.json") if data is None else data
        e = d["engine"]
        g = e["throttle_gearing_tgear"]["constants"]
        self.break_throttle = float(g["break_throttle"])
        self.slope_low = float(g["slope_low"])
        self.slope_high = float(g["slope_high"])
        self.offset_high = float(g["offset_high"])
        mach_axis = UniformAxis(d["axes"]["mach"]["values"], "mach")
        alt_axis = UniformAxis(d["axes"]["altitude_ft"]["values"], "altitude_ft")
        t = e["thrust_tables_lbf"]
        self.idle = Table2D(mach_axis, alt_axis, t["idle"])
        self.military = Table2D(mach_axis, alt_axis, t["military"])
        self.maximum = Table2D(mach_axis, alt_axis, t["maximum"])

    def tgear(self, throttle: float) -> float:
        """Commanded power, percent, for throttle position ``throttle`` (0..1)."""
        if throttle <= self.break_throttle:
            return self.slope_low * throttle
        return self.slope_high * throttle + self.offset_high

    @staticmethod
    def rtau(dp: float) -> float:
        """Inverse time constant of the power lag, 1/s, for a power change ``dp`` (percent)."""
        if dp <= 25.0:
            return 1.0
        if dp >= 50.0:
            return 0.1
        return 1.9 - 0.036 * dp

    def pdot(self, pow_pct: float, cpow_pct: float) -> float:
        """Rate of the engine power state, percent/s."""
        if cpow_pct >= 50.0:
            if pow_pct >= 50.0:
                target, tinv = cpow_pct, 5.0
            else:
                target = 60.0
                tinv = self.rtau(target - pow_pct)
        else:
            if pow_pct >= 50.0:
                target, tinv = 40.0, 5.0
            else:
                target = cpow_pct
                tinv = self.rtau(target - pow_pct)
        return tinv * (target - pow_pct)

    def thrust(self, pow_pct: float, alt_ft: float, mach: float) -> float:
        """Thrust, lbf, at power ``pow_pct`` (percent), altitude (ft) and Mach number."""
        t_mil = self.military(mach, alt_ft)
        if pow_pct < 50.0:
            t_idle = self.idle(mach, alt_ft)
            return t_idle + (t_mil - t_idle) * pow_pct * 0.02
        t_max = self.maximum(mach, alt_ft)
        return t_mil + (t_max - t_mil) * (pow_pct - 50.0) * 0.02
