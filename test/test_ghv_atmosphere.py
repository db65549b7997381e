"""US76 atmosphere against published table values and the ambiance package."""

import math

import pytest

from ghv_ros.models.atmosphere import H_MAX_FT, dynamic_pressure, mach_number, us76

FT = 0.3048
SLUG_FT3 = 515.378818  # kg/m³ per slug/ft³
PSF = 47.880259  # Pa per lbf/ft²

# U.S. Standard Atmosphere 1976 (NOAA-S/T 76-1562), Table I, geometric altitude:
# z (m): T (K), p (Pa), rho (kg/m³)
US76_TABLE = {
    0.0: (288.150, 101_325.0, 1.2250),
    11_000.0: (216.774, 22_699.9, 0.36480),
    20_000.0: (216.650, 5_529.31, 0.088910),
    30_000.0: (226.509, 1_197.03, 0.018410),
    40_000.0: (250.350, 287.143, 3.9957e-3),
    50_000.0: (270.650, 79.7787, 1.0269e-3),
}


@pytest.mark.parametrize("z_m", sorted(US76_TABLE))
def test_published_table(z_m):
    t_k, p_pa, rho_si = US76_TABLE[z_m]
    atm = us76(z_m / FT)
    assert atm.T == pytest.approx(t_k * 1.8, rel=2e-5)
    assert atm.p == pytest.approx(p_pa / PSF, rel=2e-4)
    assert atm.rho == pytest.approx(rho_si / SLUG_FT3, rel=2e-4)
    assert atm.a == pytest.approx(math.sqrt(1.4 * 287.0531 * t_k) / FT, rel=1e-4)


def test_design_point_80kft():
    # Mach 6, 80,000 ft: rho = 8.571e-5 slug/ft³ (0.04417 kg/m³), a = 977.6 ft/s, q̄ ≈ 1474 psf
    atm = us76(80_000.0)
    assert atm.rho == pytest.approx(8.571e-5, rel=1e-3)
    assert atm.a == pytest.approx(977.6, rel=1e-3)
    v = 6.0 * atm.a
    assert mach_number(v, atm.a) == pytest.approx(6.0)
    assert dynamic_pressure(atm.rho, v) == pytest.approx(1474.5, rel=1e-3)


def test_against_ambiance():
    ambiance = pytest.importorskip("ambiance")
    for h_ft in (0.0, 30_000.0, 65_000.0, 80_000.0, 100_000.0, 150_000.0, 200_000.0):
        ref = ambiance.Atmosphere(h_ft * FT)
        atm = us76(h_ft)
        assert atm.T == pytest.approx(ref.temperature[0] * 1.8, rel=1e-9)
        # ambiance uses R = 287.05287 J/(kg K) (ICAO) vs US76's R*/M0: a few 1e-6 apart.
        assert atm.p == pytest.approx(ref.pressure[0] / PSF, rel=2e-5)
        assert atm.rho == pytest.approx(ref.density[0] / SLUG_FT3, rel=2e-5)
        assert atm.a == pytest.approx(ref.speed_of_sound[0] / FT, rel=2e-6)


def test_range_checked():
    with pytest.raises(ValueError, match="h_ft"):
        us76(H_MAX_FT + 1.0)
    with pytest.raises(ValueError, match="h_ft"):
        us76(-20_000.0)
    assert us76(150_000.0).rho > 0.0
