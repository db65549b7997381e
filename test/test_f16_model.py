"""F-16 plant: table lookups, atmosphere, engine and the Table 3.5-2 derivative check."""

import math

import numpy as np
import pytest

from ghv_ros.models.f16.atmosphere import Atmosphere
from ghv_ros.models.f16.engine import Engine
from ghv_ros.models.f16.model import F16Model, controls_from_deg, moment_constants_from_inertia
from ghv_ros.models.f16.tables import AeroTables, Table2D, UniformAxis, load_json
from ghv_ros.models.integrators import rk4_step

VAL = load_json("validation.json")
AERO = load_json("aero_tables.json")


# ----------------------------------------------------------------------------- tables
def test_lookup_hits_breakpoints_and_interpolates():
    t = AeroTables()
    cm = AERO["tables"]["CM"]["values"]
    # at a breakpoint: the stored value (elevator 12 deg = row 3, alpha 20 deg = column 6)
    assert t.CM(20.0, 12.0) == pytest.approx(cm[3][6], abs=1e-15)
    # midway in both axes: mean of the four corners
    mid = 0.25 * (cm[3][6] + cm[3][7] + cm[4][6] + cm[4][7])
    assert t.CM(22.5, 18.0) == pytest.approx(mid, abs=1e-15)


def test_lookup_extrapolates_end_interval_linearly():
    t = AeroTables()
    cz = AERO["tables"]["CZ_alpha"]["values"]
    slope_hi = (cz[-1] - cz[-2]) / 5.0
    assert t.cz_alpha(50.0) == pytest.approx(cz[-1] + 5.0 * slope_hi, abs=1e-14)
    slope_lo = (cz[1] - cz[0]) / 5.0
    assert t.cz_alpha(-12.0) == pytest.approx(cz[0] - 2.0 * slope_lo, abs=1e-14)
    cx = AERO["tables"]["CX"]["values"]
    # elevator 25 deg is beyond the last breakpoint (24): extension of the 12..24 interval
    expect = cx[4][2] + (1.0 / 12.0) * (cx[4][2] - cx[3][2])
    assert t.CX(0.0, 25.0) == pytest.approx(expect, abs=1e-14)


def test_roll_and_yaw_tables_are_odd_in_beta():
    t = AeroTables()
    for a, b in [(7.0, 3.0), (28.6, 11.46), (-8.0, 27.0)]:
        assert t.CL(a, -b) == pytest.approx(-t.CL(a, b), abs=1e-15)
        assert t.CN(a, -b) == pytest.approx(-t.CN(a, b), abs=1e-15)
    # sign: the CL table at |beta| = 10, alpha = 0 is negative, so positive beta rolls left
    assert t.CL(0.0, 10.0) == pytest.approx(AERO["tables"]["CL_roll"]["values"][2][2])
    assert t.CL(0.0, -10.0) > 0.0


def test_axis_validation():
    with pytest.raises(ValueError, match="uniformly spaced"):
        UniformAxis([0.0, 1.0, 3.0], "x")
    ax = UniformAxis([0.0, 1.0], "x")
    with pytest.raises(ValueError, match="2 x 2"):
        Table2D(ax, ax, [[1.0, 2.0]])


# ----------------------------------------------------------------------------- atmosphere
def test_atmosphere_adc():
    a = Atmosphere()
    mach, qbar = a.adc(500.0, 0.0)
    assert qbar == pytest.approx(0.5 * 2.377e-3 * 500.0 ** 2)
    assert mach == pytest.approx(500.0 / math.sqrt(1.4 * 1716.3 * 519.0))
    # above the tropopause the temperature is 390 R and the density formula is kept
    mach, qbar = a.adc(800.0, 40000.0)
    assert mach == pytest.approx(800.0 / math.sqrt(1.4 * 1716.3 * 390.0))
    assert qbar == pytest.approx(0.5 * 2.377e-3 * (1 - 0.703e-5 * 40000.0) ** 4.14 * 800.0 ** 2)


# ----------------------------------------------------------------------------- engine
def test_engine_rules():
    e = Engine()
    assert e.tgear(0.5) == pytest.approx(64.94 * 0.5)
    assert e.tgear(1.0) == pytest.approx(100.0)
    assert e.tgear(0.77) == pytest.approx(50.0038, abs=1e-4)
    assert e.rtau(10.0) == 1.0 and e.rtau(60.0) == 0.1 and e.rtau(30.0) == pytest.approx(0.82)
    # crossing military power: drive toward 60 % at rtau(60 - pow)
    assert e.pdot(40.0, 80.0) == pytest.approx(e.rtau(20.0) * 20.0)
    assert e.pdot(60.0, 30.0) == pytest.approx(5.0 * (40.0 - 60.0))
    assert e.pdot(70.0, 90.0) == pytest.approx(5.0 * 20.0)
    mil = AERO["engine"]["thrust_tables_lbf"]["military"]
    mx = AERO["engine"]["thrust_tables_lbf"]["maximum"]
    # at table points: 50 % is military, 100 % maximum (Mach 0.4 row 2, 20 000 ft column 2)
    assert e.thrust(50.0, 20000.0, 0.4) == pytest.approx(mil[2][2])
    assert e.thrust(100.0, 20000.0, 0.4) == pytest.approx(mx[2][2])


# ----------------------------------------------------------------------------- model
def _t352():
    c = VAL["table_3_5_2"]
    m = F16Model(xcg=c["xcg"])
    return m, np.array(c["state"]), controls_from_deg(*c["controls"]), c


def test_table_3_5_2_derivative_check():
    """All 13 derivatives within 1e-4 relative of the published Table 3.5-2."""
    m, x, u, c = _t352()
    xd = m.derivatives(0.0, x, u)
    pub = np.array(c["published_xdot"])
    rel = np.abs(xd / pub - 1.0)
    assert rel.max() < 1e-4, rel
    # and to 1e-9 of the double-precision reference vector of the data set
    ref = np.array(VAL["computed_with_this_data_set"]["table_3_5_2_xdot"])
    assert np.abs(xd / ref - 1.0).max() < 1e-9


def test_exact_inertia_constants_differ_as_documented():
    m, x, u, c = _t352()
    me = F16Model(xcg=c["xcg"], moment_constants="exact")
    ref = np.array(VAL["computed_with_this_data_set"]["table_3_5_2_xdot_inertia_matrix_form"])
    rel = np.abs(me.derivatives(0.0, x, u) / ref - 1.0)
    assert rel[6:9].max() < 1e-9 and rel.max() < 1e-7  # (VTdot of that reference: 5e-9)
    # and these constants miss the published Pdot by about 2e-4 (why the default is "published")
    pub = VAL["table_3_5_2"]["published_xdot"]
    assert abs(me.derivatives(0.0, x, u)[6] / pub[6] - 1.0) > 1e-4
    veh = load_json("vehicle.json")["inertia_slug_ft2"]
    cs = moment_constants_from_inertia(veh["Jxx"], veh["Jyy"], veh["Jzz"], veh["Jxz"])
    assert cs == pytest.approx([veh["derived_constants"][f"c{i}"] for i in range(1, 10)], rel=1e-12)


def test_residual_accelerations_at_published_trims():
    acc = VAL["trim_acceptance_used_here"]
    for tc in VAL["trim_cases"]:
        m = F16Model(xcg=tc["xcg"])
        xd = m.derivatives(0.0, np.array(tc["state"]), controls_from_deg(*tc["controls"]))
        ref = VAL["computed_with_this_data_set"]["trim_cases"][tc["name"]]["xdot_at_published_point"]
        assert np.allclose(xd, ref, rtol=1e-6, atol=1e-7), tc["name"]
        # the 4-digit published pull-up throttle leaves VTdot = -0.037 ft/s^2 (see data README)
        vt_tol = 0.05 if tc["name"] == "pull_up_xcg030" else acc["VTdot_ft_per_s2"]
        assert abs(xd[0]) < vt_tol, tc["name"]
        assert abs(xd[1]) < acc["alphadot_rad_per_s"] and abs(xd[2]) < acc["betadot_rad_per_s"]
        assert np.abs(xd[6:9]).max() < acc["PQRdot_rad_per_s2"], tc["name"]


def test_inputs_are_radians():
    m, x, u_rad, c = _t352()
    u_deg_as_rad = np.array(c["controls"], dtype=float)  # degrees wrongly passed as radians
    assert not np.allclose(m.derivatives(0.0, x, u_rad), m.derivatives(0.0, x, u_deg_as_rad))
    assert u_rad[1] == pytest.approx(math.radians(c["controls"][1]))


def test_interface_and_lists():
    m, x, u, _ = _t352()
    assert len(m.state_names) == 13 and len(m.input_names) == 4
    assert m.derivatives_seq(x.tolist(), u.tolist()) == pytest.approx(m.derivatives(0, x, u).tolist())
    # the fused RK4 step equals the shared integrator
    a = rk4_step(m.derivatives, 0.0, x, u, 1e-3)
    b = m.step_rk4(x, u, 1e-3)
    assert np.allclose(a, b, rtol=1e-13, atol=1e-10)


def test_cg_shift_changes_pitching_moment_by_cz():
    x = np.array([500.0, 0.1, 0.05, 0, 0.1, 0, 0.1, 0.2, 0.1, 0, 0, 5000.0, 30.0])
    u = controls_from_deg(0.3, -2.0, 1.0, 3.0)
    c35 = F16Model(xcg=0.35).aero_coefficients(x, u)
    c30 = F16Model(xcg=0.30).aero_coefficients(x, u)
    # CMT(xcg) = CMT(xcgr) + CZT (xcgr - xcg);  CNT(xcg) = CNT(xcgr) - CYT (xcgr - xcg) cbar/b
    assert c30[4] == pytest.approx(c35[4] + c35[2] * 0.05, abs=1e-14)
    assert c30[5] == pytest.approx(c35[5] - c35[1] * 0.05 * 11.32 / 30.0, abs=1e-14)


def test_parameter_validation():
    with pytest.raises(ValueError, match="xcg"):
        F16Model(xcg=1.5)
    with pytest.raises(ValueError, match="moment_constants"):
        F16Model(moment_constants="bogus")
    with pytest.raises(ValueError, match="Jxx"):
        moment_constants_from_inertia(-1.0, 1.0, 1.0, 0.0)


def test_numba_backend_is_the_same_function():
    from ghv_ros.models._jit import NUMBA_AVAILABLE

    if not NUMBA_AVAILABLE:
        assert F16Model(backend="auto").backend == "python"
        with pytest.raises(ValueError, match="numba"):
            F16Model(backend="numba")
        pytest.skip("numba not importable or disabled by GHV_ROS_NO_NUMBA")
    m, x, u, c = _t352()
    mn = F16Model(xcg=c["xcg"], backend="numba")
    assert np.allclose(mn.derivatives(0.0, x, u), m.derivatives(0.0, x, u), rtol=1e-13, atol=0)
    assert np.allclose(mn.step_rk4(x, u, 1e-3), m.step_rk4(x, u, 1e-3), rtol=1e-14, atol=1e-12)
    assert mn.aero_coefficients(x, u) == pytest.approx(m.aero_coefficients(x, u), rel=1e-13)
    with pytest.raises(ValueError, match="backend"):
        F16Model(backend="fortran")
    # compiled once per configuration; "auto" picks numba when it is importable
    assert F16Model(xcg=c["xcg"], backend="numba")._rk4 is mn._rk4
    assert F16Model(xcg=c["xcg"], backend="auto").backend == "numba"


def test_elevator_step_response_has_book_signs():
    """From the E10 trim, trailing-edge-up elevator (negative) pitches the nose up."""
    from ghv_ros.models.f16.trim import trim_wings_level

    m = F16Model(xcg=0.25)
    tr = trim_wings_level(m, 750.0, 20000.0)
    u = tr.u.copy()
    u[1] -= math.radians(2.0)
    x = tr.x.copy()
    for _ in range(500):  # 0.5 s at 1 kHz
        x = m.step_rk4(x, u, 1e-3)
    assert x[7] > 0.02 and x[1] > tr.x[1] and x[4] > tr.x[4]
    # a symmetric input barely excites the lateral states: only through the engine rotor
    # (hx q in the roll and yaw equations), so r and beta grow with the sign of c9 hx q > 0
    lat = x[[2, 3, 5, 6, 8]]
    assert np.abs(lat).max() < 1e-3 and x[8] > 0.0
    m.hx = 0.0
    m._core, m._rk4 = m._build_backend("python")
    x = tr.x.copy()
    for _ in range(500):
        x = m.step_rk4(x, u, 1e-3)
    assert np.abs(x[[2, 3, 5, 6, 8]]).max() < 1e-14
