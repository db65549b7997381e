"""F-16 trim solver against the published trims (Tables 3.6-2, 3.6-3, Example 3.6-2) and E10."""

import math

import numpy as np
import pytest

from ghv_ros.models.f16.model import F16Model
from ghv_ros.models.f16.tables import load_json
from ghv_ros.models.f16.trim import (climb_constraint_theta, trim, trim_coordinated_turn,
                                     trim_pull_up, trim_wings_level, turn_coordination_phi)

VAL = load_json("validation.json")
CASES = {tc["name"]: tc for tc in VAL["trim_cases"]}
EXACT = VAL["computed_with_this_data_set"]["trim_cases"]


def _solve(tc):
    m = F16Model(xcg=tc["xcg"])
    rates = tc.get("target_rates", {})
    if "psi_dot_rad_per_s" in rates:
        return trim_coordinated_turn(m, 502.0, 0.0, rates["psi_dot_rad_per_s"], psi=tc["state"][5])
    if "theta_dot_rad_per_s" in rates:
        return trim_pull_up(m, 502.0, 0.0, rates["theta_dot_rad_per_s"])
    return trim_wings_level(m, 502.0, 0.0)


def _printed_tol(value):
    """Half a unit in the last printed decimal of a published number (as stored in JSON)."""
    text = repr(float(value))
    if "e" in text:
        mant, exp = text.split("e")
        decimals = len(mant.split(".")[1]) if "." in mant else 0
        return 0.5 * 10.0 ** (int(exp) - decimals)
    return 0.5 * 10.0 ** -len(text.split(".")[1])


@pytest.mark.parametrize("name", list(CASES))
def test_published_trim_reproduced(name):
    tc = CASES[name]
    r = _solve(tc)
    assert r.success and r.max_abs_residual < 1e-10
    pub_x, pub_u = np.array(tc["state"]), np.array(tc["controls"])
    pairs = [(r.u[0], pub_u[0]), (r.u_deg[1], pub_u[1]), (r.x[1], pub_x[1]), (r.x[4], pub_x[4]),
             (r.x[3], pub_x[3]), (r.x[6], pub_x[6]), (r.x[7], pub_x[7]), (r.x[8], pub_x[8])]
    for got, pub in pairs:
        if name.startswith("example"):
            # 7 digits, computed by the book in single precision: 2e-6 relative
            assert got == pytest.approx(pub, rel=2e-6, abs=1e-9), (name, got, pub)
        else:
            # 4 digits: within the published rounding
            assert abs(got - pub) <= _printed_tol(pub) + 1e-12, (name, got, pub)
    if "psi_dot_rad_per_s" in tc.get("target_rates", {}):
        # lateral controls of the turns: aileron to 2e-4 relative, rudder and beta to 4 digits
        assert r.u_deg[2] == pytest.approx(pub_u[2], rel=2e-4)
        assert r.u_deg[3] == pytest.approx(pub_u[3], rel=5e-4)
        assert r.x[2] == pytest.approx(pub_x[2], rel=2e-3)
    else:
        assert abs(r.x[2]) < 1e-4 and abs(r.u_deg[2]) < 1e-3 and abs(r.u_deg[3]) < 0.02
    # within the model's limits, but for the published pull-up's throttle (1.023, and the engine
    # power it commands), which the book prints above the throttle's range of 0..1
    over = ["throttle 1.023 above its limit 1", "power_pct 105.1 above its limit 100"]
    assert r.violations == (over if pub_u[0] > 1.0 else []), (name, r.violations)
    # the full solution equals the independent re-solution of the data set
    ex = EXACT[name]["nearest_exact_trim"]
    assert np.allclose(r.x, ex["state"], rtol=1e-7, atol=1e-9)
    assert np.allclose(r.u_deg, ex["controls"], rtol=1e-7, atol=1e-9)


def test_table_3_6_2_level_trims():
    m = F16Model(xcg=0.35)
    for vt, thr, alpha_deg, el_deg in VAL["table_3_6_2_level_trims"]["rows"]:
        r = trim(m, float(vt), 0.0)
        assert r.success, vt
        assert abs(r.u[0] - thr) <= _printed_tol(thr) + 1e-12, vt
        assert abs(math.degrees(r.x[1]) - alpha_deg) <= _printed_tol(alpha_deg) + 1e-12, vt
        assert abs(r.u_deg[1] - el_deg) <= _printed_tol(el_deg) + 1e-12, vt


def test_e10_trim():
    """E10: VT = 750 ft/s, h = 20 000 ft, xcg = 0.25 cbar, wings level."""
    m = F16Model(xcg=0.25)
    r = trim_wings_level(m, 750.0, 20000.0)
    assert r.success and r.max_abs_residual < 1e-10
    xd = m.derivatives(0.0, r.x, r.u)
    assert abs(xd[11]) < 1e-9  # level: no climb
    assert abs(xd[12]) < 1e-9  # engine settled
    assert r.x[4] == pytest.approx(r.x[1])  # gamma = 0
    # regression on the values reported for E10 (computed by this solver)
    assert r.u[0] == pytest.approx(0.330179, abs=2e-6)
    assert math.degrees(r.x[1]) == pytest.approx(1.77651, abs=2e-5)
    assert r.u_deg[1] == pytest.approx(-2.77063, abs=2e-5)


def test_constraints_match_textbook_turn():
    tc = CASES["example_3_6_2_coordinated_turn"]
    a, b = tc["state"][1], tc["state"][2]
    phi = turn_coordination_phi(a, b, 0.0, 0.3, 502.0, 32.17)
    assert phi == pytest.approx(tc["state"][3], rel=1e-6)
    assert climb_constraint_theta(a, b, phi, 0.0) == pytest.approx(tc["state"][4], rel=1e-6)
    # wings level, beta = 0: theta = alpha + gamma
    assert climb_constraint_theta(0.1, 0.0, 0.0, 0.05) == pytest.approx(0.15, abs=1e-12)


def test_climbing_trim_has_requested_flight_path():
    m = F16Model(xcg=0.35)
    r = trim_wings_level(m, 600.0, 10000.0, gamma=math.radians(5.0))
    assert r.success
    xd = m.derivatives(0.0, r.x, r.u)
    assert math.asin(xd[11] / 600.0) == pytest.approx(math.radians(5.0), rel=1e-9)


def test_trim_validation():
    m = F16Model()
    with pytest.raises(ValueError, match="kind"):
        trim(m, 500.0, 0.0, kind="loop")
    with pytest.raises(ValueError, match="vt"):
        trim(m, -1.0, 0.0)
