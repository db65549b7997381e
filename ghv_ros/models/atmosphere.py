"""U.S. Standard Atmosphere 1976 (COESA) in the project's imperial units.

The GHV experiments all fly at Mach 6, 80,000 ft, so the plant needs density, temperature,
pressure and speed of sound at every derivative evaluation (four per RK4 step, 4,000 per
simulated second at 1 kHz). This module implements the 1976 standard's seven geopotential
layers below 84.852 km geopotential (86 km / 282,000 ft geometric) from the defining
constants, as plain scalar ``math`` code:

* geometric altitude h is converted to geopotential altitude H = r0·h / (r0 + h),
  r0 = 6,356,766 m (US76 eq. 18);
* in each layer T = Tb + Lb·(H − Hb) (US76 eq. 23) and
  p = pb·(Tb/T)^(g0·M0/(R*·Lb)) for Lb ≠ 0, p = pb·exp(−g0·M0·(H − Hb)/(R*·Tb)) for Lb = 0
  (US76 eqs. 33a, 33b);
* ρ = p·M0/(R*·T) (eq. 42), a = sqrt(γ·R*·T/M0) (eq. 50), γ = 1.4.

Why not a library: ``ambiance`` 1.3.1 (ICAO 1993, identical to US76 below 80 km) is array
oriented; one scalar call costs about 35 µs on this machine (measured), against about 1 µs
for :func:`us76` here in plain Python and a small fraction of that for ``us76_kernel``
compiled into the plant, which calls the atmosphere 4,000 times per simulated second. The tests compare this module with
``ambiance`` (when installed) and with published table values. Only the 1976 standard's
hydrostatic model is implemented: valid for −5,000 m ≤ h ≤ 86,000 m geometric; above or
below, a ValueError names the range.

Units: altitude ft (geometric, positive up), density slug/ft³, temperature °R, pressure
lbf/ft², speed of sound ft/s.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from ghv_ros.models._jit import njit, python_version

# Defining constants of US76 (SI), the conversions are exact by definition of the foot,
# pound-mass (0.45359237 kg) and standard gravity.
_G0 = 9.80665  # m/s², standard gravity
_R_STAR = 8_314.32  # J/(kmol·K), gas constant as defined by US76
_M0 = 28.9644  # kg/kmol, sea-level mean molecular weight
_R0 = 6_356_766.0  # m, effective Earth radius for the geopotential conversion
_GAMMA = 1.4
_FT = 0.3048  # m per ft
_SLUG = 14.593902937206364  # kg per slug (= lbf·s²/ft)
_LBF = 4.4482216152605  # N per lbf

_RHO_SI_TO_IMP = _FT**3 / _SLUG  # kg/m³ -> slug/ft³
_P_SI_TO_IMP = _FT**2 / _LBF  # Pa -> lbf/ft²
_K_TO_R = 1.8  # K -> °R

# Layer bases: geopotential altitude Hb (m) and lapse rate Lb (K/m), US76 Table 4.
_H_BASE = (0.0, 11_000.0, 20_000.0, 32_000.0, 47_000.0, 51_000.0, 71_000.0, 84_852.0)
_LAPSE = (-0.0065, 0.0, 0.001, 0.0028, 0.0, -0.0028, -0.002)

H_MIN_FT = -5_000.0 / _FT
"""Lowest geometric altitude accepted, ft (−5 km, the standard's lower limit)."""
H_MAX_FT = 86_000.0 / _FT
"""Highest geometric altitude accepted, ft (86 km geometric ≈ 84.852 km geopotential)."""


def _layer_bases() -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Base temperature (K) and pressure (Pa) of each layer, integrated up from sea level."""
    t_b = [288.15]
    p_b = [101_325.0]
    k = _G0 * _M0 / _R_STAR
    for i, lapse in enumerate(_LAPSE[:-1]):
        dh = _H_BASE[i + 1] - _H_BASE[i]
        t_top = t_b[i] + lapse * dh
        if lapse == 0.0:
            p_top = p_b[i] * math.exp(-k * dh / t_b[i])
        else:
            p_top = p_b[i] * (t_b[i] / t_top) ** (k / lapse)
        t_b.append(t_top)
        p_b.append(p_top)
    return tuple(t_b), tuple(p_b)


_T_BASE, _P_BASE = _layer_bases()
_K_HYDRO = _G0 * _M0 / _R_STAR  # K/m, the g0·M0/R* of eqs. 33a-b


class Atmosphere(NamedTuple):
    """Atmospheric state at one altitude (imperial units)."""

    rho: float
    """Density, slug/ft³."""
    T: float
    """Temperature, °R."""
    p: float
    """Static pressure, lbf/ft²."""
    a: float
    """Speed of sound, ft/s."""


def geopotential_altitude_m(h_ft: float) -> float:
    """Geopotential altitude H (m) of a geometric altitude h (ft), US76 eq. 18."""
    z = h_ft * _FT
    return _R0 * z / (_R0 + z)


@njit
def us76_kernel(h_ft: float) -> tuple[float, float, float, float]:
    """(ρ slug/ft³, T °R, p lbf/ft², a ft/s) at geometric altitude ``h_ft``; NaNs outside
    [H_MIN_FT, H_MAX_FT]. Scalar core shared by :func:`us76` and the compiled plant."""
    if not (H_MIN_FT <= h_ft <= H_MAX_FT):
        nan = math.nan
        return nan, nan, nan, nan
    z = h_ft * _FT
    hgp = _R0 * z / (_R0 + z)  # geopotential altitude, m (US76 eq. 18)
    # Layer index: the last base at or below H (layer 0 also covers H < 0).
    i = 0
    while i < 6 and hgp >= _H_BASE[i + 1]:
        i += 1
    lapse = _LAPSE[i]
    dh = hgp - _H_BASE[i]
    t_b = _T_BASE[i]
    t_k = t_b + lapse * dh
    if lapse == 0.0:
        p_pa = _P_BASE[i] * math.exp(-_K_HYDRO * dh / t_b)
    else:
        p_pa = _P_BASE[i] * (t_b / t_k) ** (_K_HYDRO / lapse)
    rho_si = p_pa * _M0 / (_R_STAR * t_k)
    a_si = math.sqrt(_GAMMA * _R_STAR * t_k / _M0)
    return rho_si * _RHO_SI_TO_IMP, t_k * _K_TO_R, p_pa * _P_SI_TO_IMP, a_si / _FT


def us76(h_ft: float) -> Atmosphere:
    """U.S. Standard Atmosphere 1976 at geometric altitude ``h_ft``.

    Parameters
    ----------
    h_ft : float
        Geometric altitude above mean sea level, ft, in [H_MIN_FT, H_MAX_FT]
        (−16,404 ft to 282,152 ft).

    Returns
    -------
    Atmosphere
        ``rho`` slug/ft³, ``T`` °R, ``p`` lbf/ft², ``a`` ft/s.

    Raises
    ------
    ValueError
        If ``h_ft`` is outside the standard's hydrostatic range or not finite.
    """
    h_ft = float(h_ft)
    if not (H_MIN_FT <= h_ft <= H_MAX_FT):
        raise ValueError(
            f"h_ft = {h_ft!r} is outside the US76 range [{H_MIN_FT:.0f}, {H_MAX_FT:.0f}] ft"
        )
    return Atmosphere(*_US76_PY(h_ft))


def dynamic_pressure(rho: float, V: float) -> float:
    """Dynamic pressure q̄ = ½ρV², lbf/ft², from ρ in slug/ft³ and V in ft/s."""
    return 0.5 * rho * V * V


# The public scalar function calls the uncompiled kernel: a numba dispatch costs more than
# the arithmetic here, and the compiled plant calls ``us76_kernel`` directly.
_US76_PY = python_version(us76_kernel)


def mach_number(V: float, a: float) -> float:
    """Mach number V/a (V and a in ft/s)."""
    return V / a
