"""GHV 6-DOF truth plant (ghv_ros.models.ghv.six_dof)."""

import math

import numpy as np
import pytest
from scipy.optimize import fsolve

from ghv_ros.models import _jit
from ghv_ros.models.atmosphere import us76
from ghv_ros.models.disturbances import DisturbancePulse, DisturbanceSchedule
from ghv_ros.models.ghv import six_dof
from ghv_ros.models.ghv.aero import load_terms
from ghv_ros.models.ghv.six_dof import Ghv6Dof
from ghv_ros.models.ghv.vehicle import GhvVehicle, x_cg_from_weight
from ghv_ros.models.integrators import rk4_step

H0 = 80_000.0
V0 = 6.0 * us76(H0).a


def trim(model):
    def res(z):
        a, de, th = z
        x = np.array([V0, 0, a, 0, 0, a, 0, 0, 0, 0, 0, H0])
        xd = model.derivatives(0.0, x, np.array([de, de, 0, 0, th]))
        return [xd[0], xd[5], xd[7]]

    a, de, th = fsolve(res, [0.035, 0.0, 0.3], xtol=1e-13)
    return (np.array([V0, 0, a, 0, 0, a, 0, 0, 0, 0, 0, H0]), np.array([de, de, 0, 0, th]))


@pytest.fixture(scope="module")
def plant():
    return Ghv6Dof()


@pytest.fixture(scope="module")
def trimmed(plant):
    return trim(plant)


def test_interface(plant):
    assert len(plant.state_names) == 12 and len(plant.input_names) == 5
    assert plant.state_names[0] == "VT_fps" and plant.state_names[5] == "alpha_rad"
    with pytest.raises(ValueError, match="shape"):
        plant.derivatives(0.0, np.zeros(9), np.zeros(5))


def test_level_trim_at_mach6_80kft_is_physical(plant, trimmed):
    x, u = trimmed
    assert 1.0 < math.degrees(x[5]) < 3.0
    assert abs(math.degrees(u[0])) < 20.0  # inside the database's ±20 deg data range
    assert 0.0 < u[4] < 1.0
    fm = plant.forces_and_moments(x, u)
    assert fm.mach == pytest.approx(6.0)
    assert 0.0 < fm.thrust_lbf < 330_000.0
    # Level flight: lift + thrust component balance the weight.
    L, D, _ = fm.lift_drag_side_lbf
    g = 32.174049 * (20_925_646.3 / (20_925_646.3 + H0)) ** 2  # inverse-square gravity
    assert L + fm.thrust_lbf * math.sin(x[5]) == pytest.approx(plant.vehicle.mass_slug * g,
                                                               rel=1e-9)
    assert np.allclose(plant.derivatives(0.0, x, u)[[0, 5, 7]], 0.0, atol=1e-9)


def test_symmetric_inputs_give_no_lateral_motion(plant, trimmed):
    x, u = trimmed
    u2 = u.copy()
    u2[:4] += np.radians([1.0, 1.0, -2.0, -2.0])  # symmetric elevon and ruddervator step
    xe = plant.rk4_steps(0.0, x, u2, 1e-3, 2000)
    assert abs(xe[5] - x[5]) > 1e-3  # the longitudinal motion did respond
    # φ, ψ, β, p, r, east stay at zero up to the database's 1e-18 rudder residuals
    assert np.all(np.abs(xe[[1, 3, 4, 6, 8]]) < 1e-12)
    assert abs(xe[10]) < 1e-8


def test_plus_z_force_raises_alpha_as_eq_1_32_says(plant, trimmed):
    """A +z (down) force at the c.g. adds Fz cosα/(m VT cosβ) to α̇ (eq. (1.32), α row).

    It pushes the vehicle down through the air, so the relative wind comes more from
    below and α *increases*. Section 3.7.3 says its +z pulse was meant to make α "more
    negative"; that contradicts the sign of FTz in its own eq. (1.32), which this plant
    follows (see the report of issue 3).
    """
    x, u = trimmed
    nominal = plant.rk4_steps(0.0, x, u, 1e-3, 300)
    xd0 = plant.derivatives(0.0, x, u)
    plant.force_ext_lbf = np.array([0.0, 0.0, 1250.0])
    try:
        xd = plant.derivatives(0.0, x, u)
        pushed = plant.rk4_steps(0.0, x, u, 1e-3, 300)
    finally:
        plant.force_ext_lbf = np.zeros(3)
    m = plant.vehicle.mass_slug
    assert xd[5] - xd0[5] == pytest.approx(1250.0 * math.cos(x[5]) / (m * x[0]), rel=1e-9)
    assert pushed[5] > nominal[5]
    # and a −z force lowers it
    plant.force_ext_lbf = np.array([0.0, 0.0, -1250.0])
    try:
        lifted = plant.rk4_steps(0.0, x, u, 1e-3, 300)
    finally:
        plant.force_ext_lbf = np.zeros(3)
    assert lifted[5] < nominal[5]


def test_minus_y_force_gives_negative_beta(plant, trimmed):
    x, u = trimmed
    plant.disturbance = DisturbanceSchedule([DisturbancePulse("y", 0.0, 1.0, -2000.0)])
    try:
        xd = plant.derivatives(0.5, x, u)
        xe = plant.rk4_steps(0.0, x, u, 1e-3, 200)
    finally:
        plant.disturbance = None
    m = plant.vehicle.mass_slug
    assert xd[4] == pytest.approx(-2000.0 / (m * x[0]), rel=1e-9)  # β̇ = Fy cosβ/(m VT)
    assert xe[4] < 0.0


def test_rk4_steps_equals_generic_rk4(plant, trimmed):
    x, u = trimmed
    u = u + np.array([0.01, -0.02, 0.01, 0.03, 0.0])
    xg = x.copy()
    for k in range(20):
        xg = rk4_step(plant.derivatives, k * 1e-3, xg, u, 1e-3)
    xf = plant.rk4_steps(0.0, x, u, 1e-3, 20)
    assert np.allclose(xf, xg, rtol=1e-13, atol=1e-10)


def test_python_and_compiled_kernels_agree(plant, trimmed):
    x, u = trimmed
    x = x + np.array([3.0, 0.01, 0.02, 0.03, 0.004, 0.01, 0.01, -0.02, 0.005, 0, 0, 50.0])
    py = _jit.python_version(six_dof.ghv_rhs)
    xd_py = np.empty(12)
    diag = np.empty(six_dof.N_DIAG)
    buf = np.empty(six_dof.N_BUF)
    py(*plant._tables, plant._prm, x, u, np.array([1.0, 2, 3]), np.array([4.0, 5, 6]), 0.0,
       xd_py, diag, buf)
    plant.force_ext_lbf = np.array([1.0, 2, 3])
    plant.moment_ext_lbf_ft = np.array([4.0, 5, 6])
    try:
        xd = plant.derivatives(0.0, x, u)
    finally:
        plant.force_ext_lbf = np.zeros(3)
        plant.moment_ext_lbf_ft = np.zeros(3)
    assert np.allclose(xd, xd_py, rtol=1e-12, atol=1e-15)


def test_moment_equation_with_product_of_inertia(trimmed):
    veh = GhvVehicle(Ixz=2.0e5, thrust_point_ft=np.array([0.0, 0.5, 2.0]))
    plant = Ghv6Dof(veh)
    x, u = trimmed
    x = x.copy()
    x[6:9] = [0.1, -0.05, 0.08]
    xd = plant.derivatives(0.0, x, u)
    fm = plant.forces_and_moments(x, u)
    I = veh.inertia_matrix
    w = x[6:9]
    # eq. (1.33): I ω̇ = M − ω × Iω
    assert np.allclose(I @ xd[6:9], fm.moment_body_lbf_ft - np.cross(w, I @ w), rtol=1e-10)
    # thrust moment M_T = r_T × (T, 0, 0)
    T = fm.thrust_lbf
    assert np.allclose(fm.thrust_moment_lbf_ft, np.cross([0.0, 0.5, 2.0], [T, 0, 0]))
    # aero moments are q̄S[b Cl, c̄ Cm, b Cn] about the c.g.
    qs = fm.qbar_psf * veh.S_ft2
    c = fm.coefficients
    aero_m = qs * np.array([veh.b_ft * c[3], veh.c_ft * c[4], veh.b_ft * c[5]])
    assert np.allclose(fm.moment_body_lbf_ft - fm.thrust_moment_lbf_ft, aero_m, rtol=1e-12)


def test_units_alpha_derivative_matches_database(plant, trimmed):
    """∂α̇/∂α from the plant vs −q̄S·CLα/(m VT), CLα from the database per degree × 180/π."""
    x, u = trimmed
    terms = load_terms("paper")
    a_deg = math.degrees(x[5])

    def clbv(ad):
        return sum(c * ad ** pw.get("alpha_deg", 0) * 6.0 ** pw.get("mach", 0)
                   for c, pw in terms["high"]["CL_bv"])

    def cl_elevons(ad, d_deg):
        tot = 0.0
        for comp, var in (("CL_RE", "delta_RE_deg"), ("CL_LE", "delta_LE_deg")):
            for c, pw in terms["high"][comp]:
                tot += c * ad ** pw.get("alpha_deg", 0) * 6.0 ** pw.get("mach", 0) * d_deg ** pw.get(var, 0)
        return tot

    d_deg = -math.degrees(u[0])  # TED rad -> database TEU deg
    cla_per_deg = ((clbv(a_deg + 1e-4) + cl_elevons(a_deg + 1e-4, d_deg))
                   - (clbv(a_deg - 1e-4) + cl_elevons(a_deg - 1e-4, d_deg))) / 2e-4
    fm = plant.forces_and_moments(x, u)
    qs = fm.qbar_psf * plant.vehicle.S_ft2
    m = plant.vehicle.mass_slug
    h = 1e-6
    xp, xm = x.copy(), x.copy()
    xp[5] += h
    xm[5] -= h
    xp[2] += h  # keep γ = θ − α fixed so gravity terms cancel
    xm[2] -= h
    dad = (plant.derivatives(0, xp, u)[5] - plant.derivatives(0, xm, u)[5]) / (2 * h)
    T = fm.thrust_lbf
    expected = -(qs * cla_per_deg * 180.0 / math.pi + T * math.cos(x[5])) / (m * x[0])
    assert dad == pytest.approx(expected, rel=2e-3)


def test_unstart_removes_thrust_and_raises_drag(trimmed):
    plant = Ghv6Dof()
    x, u = trimmed
    started = plant.forces_and_moments(x, u)
    unstarted = plant.forces_and_moments(x, u, unstarted=True)
    assert started.thrust_lbf > 0.0 and unstarted.thrust_lbf == 0.0
    assert unstarted.lift_drag_side_lbf[1] == pytest.approx(
        plant.vehicle.unstart_drag_factor * started.lift_drag_side_lbf[1])
    plant.inlet_unstarted = True
    # thrust (about 55,000 lbf at trim) lost and 25 % more drag on a 6,216 slug vehicle
    assert plant.derivatives(0, x, u)[0] < -9.0   # strong deceleration (ft/s²)


def test_unstart_model_drives_the_flag(trimmed):
    from ghv_ros.models.ghv.unstart import InletUnstartModel

    plant = Ghv6Dof()
    plant.unstart_model = InletUnstartModel()
    x, u = trimmed
    plant.rk4_steps(0.0, x, u, 1e-3, 1)
    assert plant.inlet_unstarted is False
    x_out = x.copy()
    x_out[5] = math.radians(15.0)  # beyond the outer ellipse (14.5 deg at Mach 6)
    plant.rk4_steps(0.0, x_out, u, 1e-3, 1)
    assert plant.inlet_unstarted is True
    assert plant.forces_and_moments(x, u).thrust_lbf == 0.0
    plant.rk4_steps(0.0, x, u, 1e-3, 1)  # α ≈ 1.8 deg: inside the inner ellipse
    assert plant.inlet_unstarted is False


def test_vehicle_validation():
    with pytest.raises(ValueError, match="weight_lb"):
        GhvVehicle(weight_lb=50_000.0)
    with pytest.raises(ValueError, match="thrust_max_lbf"):
        GhvVehicle(thrust_max_lbf=400_000.0)
    with pytest.raises(ValueError, match="Ixz"):
        GhvVehicle(Ixz=1e7)
    v = GhvVehicle()
    assert v.Ixx == pytest.approx(5.887e5, rel=1e-3) and v.Iyy == pytest.approx(5.787e6, rel=1e-3)
    assert v.x_cg_ft == 0.0                                   # at the moment reference centre
    assert x_cg_from_weight(200_000.0) == pytest.approx(12.06, abs=0.01)   # the winged cone


def test_fused_plant_loop_equals_the_composed_python_objects(trimmed):
    """plant_loop.FusedGhvPlant vs delay + actuators + unstart + rk4_steps composed in
    Python in the same order, through a command doublet, a disturbance and an unstart."""
    from ghv_ros.models.actuators import SecondOrderActuators
    from ghv_ros.models.delay import InputDelay
    from ghv_ros.models.ghv.plant_loop import FusedGhvPlant
    from ghv_ros.models.ghv.unstart import InletUnstartModel

    x0, u0 = trimmed
    dt = 1e-3
    # pitch-moment pulses drive α past the outer ellipse (unstart at ~0.3 s), back inside
    # the inner one (restart at ~0.6 s); a +z force and a −y force on top
    sched = DisturbanceSchedule([DisturbancePulse("y", 0.05, 0.2, 4.0e7, kind="moment"),
                                 DisturbancePulse("y", 0.3, 0.2, -6.0e7, kind="moment"),
                                 DisturbancePulse("z", 0.1, 0.1, 2500.0),
                                 DisturbancePulse("y", 0.2, 0.1, -2000.0)])
    fused = FusedGhvPlant(x0, u0[:4], u0[4], dt, disturbance=sched)
    # the same sequence with the Python objects
    model = Ghv6Dof()
    model.disturbance = sched
    act = SecondOrderActuators(n=4, initial_position_rad=u0[:4])
    delay = InputDelay(0.01, dt, initial=u0[:4])
    inlet = InletUnstartModel()
    x = x0.copy()
    history = []
    for block in range(70):  # 70 calls of 10 steps: a 100 Hz controller
        cmd = u0[:4] + np.radians([2.0, 2.0, -3.0, 1.0]) * (1 if (block // 10) % 2 else -1)
        fused.set_command(cmd)
        fused.advance(10)
        for _ in range(10):
            t = (block * 10 + _) * dt
            delayed = delay.push(cmd)
            u = np.concatenate([act.position, [u0[4]]])
            model.inlet_unstarted = inlet.update(x[0] / us76(x[11]).a, x[5], x[4])
            x = model.rk4_steps(t, x, u, dt)
            act.step(delayed, dt)
        history.append(fused.inlet_unstarted)
        assert fused.inlet_unstarted == model.inlet_unstarted
        assert np.allclose(fused.x, x, rtol=1e-12, atol=1e-9)
        assert np.allclose(fused.actuators.position, act.position, rtol=0, atol=1e-14)
    assert any(history) and not history[-1]  # unstarted, then restarted
    assert fused.t == pytest.approx(0.7)


def test_units_elevon_moment_matches_database_per_degree_slope(plant, trimmed):
    """∂q̇/∂δf,r and ∂ṗ/∂δf,r (per rad) from the plant vs the database's per-degree elevon
    slopes × 180/π (sign: δ TED = −δRE TEU), with the c.g. transfer of the pitch moment."""
    x, u = trimmed
    terms = load_terms("paper")
    a_deg = math.degrees(x[5])
    d_deg = -math.degrees(u[0])  # database right-elevon deflection, TEU deg

    def comp(name, dd):
        return sum(c * a_deg ** pw.get("alpha_deg", 0) * 6.0 ** pw.get("mach", 0)
                   * dd ** pw.get("delta_RE_deg", 0) for c, pw in terms["high"][name])

    def slope(name):  # per degree of δRE
        return (comp(name, d_deg + 1e-4) - comp(name, d_deg - 1e-4)) / 2e-4

    veh = plant.vehicle
    sa, ca = math.sin(x[5]), math.cos(x[5])
    kz = veh.x_cg_ft / veh.c_ft
    dcm_deg = slope("Cm_RE") + kz * (slope("CD_RE") * sa + slope("CL_RE") * ca)
    dcl_deg = slope("Cl_RE")
    qs = plant.forces_and_moments(x, u).qbar_psf * veh.S_ft2
    expected_q = qs * veh.c_ft * dcm_deg * (-180.0 / math.pi) / veh.Iyy
    expected_p = qs * veh.b_ft * dcl_deg * (-180.0 / math.pi) / veh.Ixx
    h = 1e-6
    up, um = u.copy(), u.copy()
    up[0] += h
    um[0] -= h
    fd = (plant.derivatives(0, x, up) - plant.derivatives(0, x, um)) / (2 * h)
    assert fd[7] == pytest.approx(expected_q, rel=1e-5)
    assert fd[6] == pytest.approx(expected_p, rel=1e-5)
    assert fd[7] < 0.0 and fd[6] < 0.0  # TED right elevon: nose down, roll left


def test_plain_python_fallback_gives_the_same_numbers(plant, trimmed):
    """With GHV_ROS_NO_NUMBA=1 every kernel runs as plain Python: same derivatives, same
    RK4 steps (to round-off) as the compiled plant."""
    import json
    import os
    import subprocess
    import sys

    x, u = trimmed
    x = x + np.array([1.0, 0.02, 0.01, 0.01, 0.003, 0.01, 0.01, -0.02, 0.005, 0, 0, 10.0])
    script = (
        "import json, sys, numpy as np\n"
        "from ghv_ros.models import _jit\n"
        "from ghv_ros.models.ghv.six_dof import Ghv6Dof\n"
        "assert not _jit.NUMBA_AVAILABLE\n"
        "x, u = (np.array(v) for v in json.loads(sys.argv[1]))\n"
        "m = Ghv6Dof()\n"
        "print(json.dumps([m.derivatives(0.0, x, u).tolist(),"
        " m.rk4_steps(0.0, x, u, 1e-3, 5).tolist()]))\n")
    env = dict(os.environ, GHV_ROS_NO_NUMBA="1")
    res = subprocess.run([sys.executable, "-P", "-c", script, json.dumps([x.tolist(), u.tolist()])],
                         env=env, capture_output=True, text=True, check=True)
    xd_py, x5_py = (np.array(v) for v in json.loads(res.stdout))
    assert np.allclose(xd_py, plant.derivatives(0.0, x, u), rtol=1e-12, atol=1e-15)
    assert np.allclose(x5_py, plant.rk4_steps(0.0, x, u, 1e-3, 5), rtol=1e-13, atol=1e-10)
