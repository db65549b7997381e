"""SMSC (2.7)-(2.19) and BFSC (3.16)-(3.21) on a toy two-output plant written here.

Toy plant: ẋ = f(x) + gΛu + d(t), y = x (rad), f unknown through Cf̂ − Cf = Wᵀb (1.11).
Constraints are those of E2/E3 (2.52)/(3.57): y1 ("α") in [−4, 13] deg, y2 ("β") in [−4, 4]
deg, δ = 0.5 deg, so the outer limits are [−4.5, 13.5] and [−4.5, 4.5] deg.
"""

import numpy as np
import pytest

from ghv_ros.control.adaptive_estimates import AdaptiveEstimates
from ghv_ros.control.bfsc import BFSC
from ghv_ros.control.bounding_function import BoundingFunctionSet
from ghv_ros.control.reference_model import ReferenceModel
from ghv_ros.control.smsc import (SMSC, b_sc, inward_target, ksc_diagonal, modulation, sat,
                                  threshold_output, threshold_output_of_mode)
from ghv_ros.control.tracking_ndi import TrackingNDI
from ghv_ros.models.integrators import rk4_step

D2R = np.pi / 180.0
LAM = np.array([[0.8, 0.05], [0.0, 1.2]])
W_TRUE = np.array([[0.5, 0.1], [0.2, -0.3], [0.1, 0.0], [0.0, 0.4], [0.02, -0.01]])
G = np.eye(2)
Y_MAX, Y_MIN, DELTA = np.array([13.0, 4.0]) * D2R, np.array([-4.0, -4.0]) * D2R, np.full(2, 0.5 * D2R)
OUTER_HI, OUTER_LO = Y_MAX + DELTA, Y_MIN - DELTA
E3_SET = BoundingFunctionSet.from_table_deg([13, -4, 0.5, 4, -4, 0.5], rho_min=[2, 3], rho_max=[2, 3])
E4_RECOVERY = BoundingFunctionSet.from_table_deg([3.4, -1, 0.5, 1, -1, 0.5],
                                                 rho_min=[2, 2.35], rho_max=[2, 2.35])


def basis(x):
    return np.array([x[0], x[1], np.sin(x[0]), x[0] * x[1], 1.0])


def f_hat(x):
    return np.array([-0.5 * x[0] + 0.3 * x[1], 0.4 * x[0] - 1.0 * x[1]])


def f_true(x):
    return f_hat(x) - W_TRUE.T @ basis(x)


def estimates(known=False):
    if known:   # parameters known (adaptation negligible)
        return AdaptiveEstimates(5, 2, 2, 1e-12 * np.eye(5), 2.0, gamma_lambda=1e-12 * np.eye(2),
                                 dlambda_bound=0.45, w0=W_TRUE, dlambda0=LAM - np.eye(2))
    return AdaptiveEstimates(5, 2, 2, 20.0 * np.eye(5), 2.0, gamma_lambda=2.0 * np.eye(2),
                             dlambda_bound=0.45)


def make(kind, T, known=False, recovery=None, k_tracking=(1.0, 4.0), beyond_target="threshold"):
    ref = ReferenceModel(-np.eye(2), np.eye(2), T)                 # outer model (2.56)
    est = estimates(known)
    C = np.eye(2)
    if kind == "tracking":
        return TrackingNDI(C, np.diag(k_tracking), ref, est, T)
    if kind == "smsc":                                            # E2 gains and widths
        return SMSC(C, np.diag([1.0, 4.0]), np.diag([1.0, 4.0]), ref, est, T, Y_MAX, Y_MIN,
                    DELTA, np.full(2, 0.05 * D2R), 0.2, beyond_target=beyond_target)
    return BFSC(C, np.diag([1.0, 2.0]), ref, est, T, E3_SET, recovery)   # E3 gains


def simulate(law, r_fn, tf, T, disturbance=lambda t: np.zeros(2), unstart_rule=None):
    x, t, Y, flags = np.zeros(2), 0.0, [], []
    unstarted = False
    for _ in range(int(round(tf / T))):
        if unstart_rule is not None:
            unstarted = unstart_rule(x, unstarted)
            u = law.step(r_fn(t), x, f_hat(x), G, basis(x), unstarted=unstarted)
        else:
            u = law.step(r_fn(t), x, f_hat(x), G, basis(x))
        Y.append(x.copy())
        flags.append(unstarted)
        x = rk4_step(lambda tt, xx, uu: f_true(xx) + G @ LAM @ uu + disturbance(tt), t, x, u, T)
        t += T
    return np.array(Y), np.array(flags)


def doublet(amp_deg):
    return lambda t: np.array([-amp_deg, amp_deg]) * D2R * (1.0 if (t % 20.0) < 10.0 else -1.0)


# -- SMSC building blocks ------------------------------------------------------------------
def test_modulation_function_2_9_regions():
    ymax, ymin, d = 1.0, -1.0, 0.2
    cases = [(0.0, 0.0, 0.0), (1.1, 0.0, 0.5), (1.3, 0.0, 1.0), (-1.1, 0.0, 0.5), (-1.25, 0.0, 1.0),
             (0.0, 1.25, 1.0), (0.0, -1.3, 1.0), (0.99, 0.0, 0.0), (1.0, 0.0, 0.0)]
    for ym, y, expected in cases:
        assert modulation(ym, y, ymax, ymin, d) == pytest.approx(expected)
    # continuous in ym across both bands
    ym = np.linspace(-1.5, 1.5, 3001)
    m = modulation(ym, 0.0, ymax, ymin, d)
    assert np.max(np.abs(np.diff(m))) < 0.01


def test_threshold_sat_ksc_bsc():
    np.testing.assert_allclose(threshold_output([0.5, -0.9], [1.0, 1.0], [-1.0, -1.0], [0.2, 0.2]),
                               [1.2, -1.2])
    np.testing.assert_allclose(sat([-3.0, -0.5, 0.2, 7.0]), [-1.0, -0.5, 0.2, 1.0])
    # (2.17): m* = 1/m above εm, 0 below
    k = ksc_diagonal(np.array([2.0, 2.0]), np.array([0.1, 0.1]), np.array([0.5, 0.1]),
                     np.array([1.0, 1.0]), 0.2)
    np.testing.assert_allclose(k, [-2.0 * abs(2.0 + 0.5 * 0.1), 0.0])
    # (2.42): bSC cancels γ (ηᵢ bSC,ᵢ = −γᵢ) when active
    e, eth, m = np.array([0.3]), np.array([-0.2]), np.array([0.5])
    k2, ksc = np.array([1.0]), np.array([-0.4])
    b = b_sc(e, eth, m, k2, ksc, 0.2, 1e-6)
    gamma = e * (1 - m) * (-m * (k2 * eth - ksc * np.sign(eth)))
    eta = eth * m**2 + e * m * (1 - m)
    assert gamma[0] > 0 and b[0] != 0.0
    np.testing.assert_allclose(eta * b, -gamma)
    assert b_sc(e, eth, np.array([1.0]), k2, ksc, 0.2, 1e-6)[0] == 0.0   # M = I: bSC = 0
    # |η| floor: η → 0 gives a bounded bSC of the right sign
    e0 = np.array([-eth[0] * m[0] / (1 - m[0])])          # makes η = 0 exactly
    b0 = b_sc(e0, eth, m, k2, ksc, 0.2, 1e-3)
    g0 = e0 * (1 - m) * (-m * (k2 * eth - ksc * np.sign(eth)))
    assert np.all(np.abs(b0) <= np.abs(g0) / 1e-3 + 1e-15)


def test_threshold_of_the_mode_follows_the_side_that_sets_the_modulation():
    """(2.8) picks the limit nearer to y; the law uses the side whose condition in (2.9) is
    active, which differs only when y and ym are on opposite halves of the box."""
    ymax, ymin, d = 1.0, -1.0, 0.2
    # y and ym on the same side: the printed (2.8)
    for ym, y in ((1.1, 0.8), (-1.3, -0.9), (0.0, 0.5), (0.0, -0.5), (1.5, 1.3)):
        assert threshold_output_of_mode(ym, y, ymax, ymin, d) == pytest.approx(
            threshold_output(y, ymax, ymin, d))
    # ym beyond ymin (m = 1 by ym) while y still lags near ymax: the min side, not (2.8)'s max
    assert threshold_output(0.6, ymax, ymin, d) == pytest.approx(1.2)
    assert threshold_output_of_mode(-1.3, 0.6, ymax, ymin, d) == pytest.approx(-1.2)
    assert threshold_output_of_mode(1.05, -0.6, ymax, ymin, d) == pytest.approx(1.2)
    # y itself outside Y (disturbance case) decides, whatever ym does
    assert threshold_output_of_mode(-1.3, 1.25, ymax, ymin, d) == pytest.approx(1.2)
    assert threshold_output_of_mode(1.3, -1.25, ymax, ymin, d) == pytest.approx(-1.2)


def test_inward_target_replaces_the_threshold_only_beyond_y_with_ym_inside():
    """Option ``beyond_target="inward"``: beyond Y the constraining mode aims at ym where ym
    lies inside yth; wherever y is inside Y, or ym at or beyond yth, yth is kept."""
    ymax, ymin, d = 1.0, -1.0, 0.2
    assert inward_target(1.2, 0.3, 1.25, ymax, ymin, d) == pytest.approx(0.3)    # beyond, ym in
    assert inward_target(-1.2, -0.3, -1.25, ymax, ymin, d) == pytest.approx(-0.3)
    assert inward_target(1.2, 1.5, 1.25, ymax, ymin, d) == pytest.approx(1.2)    # ym beyond yth
    assert inward_target(-1.2, -1.5, -1.25, ymax, ymin, d) == pytest.approx(-1.2)
    assert inward_target(1.2, 0.3, 1.1, ymax, ymin, d) == pytest.approx(1.2)     # y inside Y


def test_smsc_inward_target_pulls_back_a_disturbance_like_tracking_where_printed_holds_the_edge():
    """E2 α disturbance case in miniature: ym = 2 deg inside, a push of 0.5 rad/s for 1 s takes
    y beyond ymax + δ = 4.5 deg. As printed the mode M = I then tracks yth = 4.5 deg instead of
    ym, pulls back less and goes further (measured: peak 7.67 deg, 0.69 s beyond Y; tracking
    5.48 deg, 0.31 s); with the inward target it aims at ym and does as tracking (K2 = K1)."""
    T = 0.01
    push = lambda t: np.array([0.0, 0.5]) if 17.0 <= t < 18.0 else np.zeros(2)    # rad/s
    r = lambda t: np.array([0.0, 2.0]) * D2R

    def time_beyond(kind, **kw):
        Y, _ = simulate(make(kind, T, **kw), r, 22.0, T, disturbance=push)
        return np.sum(Y[:, 1] > OUTER_HI[1]) * T, Y[:, 1].max()

    t_track, pk_track = time_beyond("tracking")
    t_printed, pk_printed = time_beyond("smsc")
    t_inward, pk_inward = time_beyond("smsc", beyond_target="inward")
    assert pk_track > OUTER_HI[1] + 0.5 * D2R                  # the push leaves Y
    assert t_printed > t_track + 0.2 and pk_printed > pk_track + 1.0 * D2R   # printed: worse
    assert t_inward <= t_track + 1e-9 and pk_inward <= pk_track + 1e-9


# -- reduction to the tracking law ------------------------------------------------------------
@pytest.mark.parametrize("kind", ["smsc", "bfsc"])
def test_reduces_to_tracking_law_inside_the_constraints(kind):
    T = 0.01
    track = make("tracking", T, k_tracking=(1.0, 4.0) if kind == "smsc" else (1.0, 2.0))
    law = make(kind, T)
    Yt, _ = simulate(track, doublet(2.0), 30.0, T)
    Yc, _ = simulate(law, doublet(2.0), 30.0, T)
    np.testing.assert_allclose(Yc, Yt, atol=1e-13)


# -- constraint enforcement --------------------------------------------------------------------
def test_plain_tracking_exceeds_constraints_for_10_deg_command():
    Y, _ = simulate(make("tracking", 0.01), doublet(10.0), 30.0, 0.01)
    assert Y[:, 1].max() > OUTER_HI[1] + 5 * D2R and Y[:, 0].min() < OUTER_LO[0] - 5 * D2R


def test_smsc_keeps_outputs_in_y_with_known_parameters():
    T = 0.01
    Y, _ = simulate(make("smsc", T, known=True), doublet(10.0), 30.0, T)
    tol = 0.1 * D2R                                       # 2·εth: boundary layer plus chatter
    assert np.all(Y.max(axis=0) <= OUTER_HI + tol) and np.all(Y.min(axis=0) >= OUTER_LO - tol)
    assert Y[:, 1].max() > OUTER_HI[1] - 0.2 * D2R        # rides the constraint, not far inside


def test_smsc_limits_violation_with_uncertain_parameters():
    """With 20 % model error the SMSC bound is ultimate (2.37)/(2.44), not strict: it stays
    within 0.6 deg of Y where tracking goes 5.5 deg beyond."""
    T = 0.01
    Y, _ = simulate(make("smsc", T), doublet(10.0), 30.0, T)
    assert np.all(Y.max(axis=0) <= OUTER_HI + 0.6 * D2R)
    assert np.all(Y.min(axis=0) >= OUTER_LO - 0.6 * D2R)


def test_bfsc_keeps_outputs_near_the_bound_with_uncertain_parameters():
    """Theorem 5 bounds y only through fb (a conservative bound). With 20 % model error and
    Kα = 1 the measured excursion past ymin − δ is 0.17 deg (SMSC: 0.43 deg); tracking goes
    5.5 deg past. Section 3.6.2: BFSC keeps more separation than SMSC."""
    T = 0.01
    Y, _ = simulate(make("bfsc", T), doublet(10.0), 30.0, T)
    Ys, _ = simulate(make("smsc", T), doublet(10.0), 30.0, T)

    def excursion(Y):
        return max(np.max(Y.max(axis=0) - OUTER_HI), np.max(OUTER_LO - Y.min(axis=0)))

    assert excursion(Y) < 0.25 * D2R
    assert excursion(Y) < excursion(Ys)
    assert Y[:, 1].max() > Y_MAX[1]                       # constraint active (not just tracking)


def test_bfsc_disturbance_rejection_where_tracking_violates():
    """E3 disturbance case in miniature: 4 deg command, a 1 s push at 17 s. (On this
    first-order toy SMSC in mode M = I has the same rejection as tracking, K2 = K1, and
    targets ymax + δ, so the toy cannot show the SMSC disturbance benefit of section 2.5.2.)"""
    kind = "bfsc"
    T = 0.01
    push = lambda t: np.array([0.0, 0.15]) if 17.0 <= t < 18.0 else np.zeros(2)   # rad/s
    r = lambda t: np.array([0.0, 4.0]) * D2R
    Yt, _ = simulate(make("tracking", T), r, 25.0, T, disturbance=push)
    Yc, _ = simulate(make(kind, T), r, 25.0, T, disturbance=push)
    assert Yt[:, 1].max() > OUTER_HI[1] + 0.5 * D2R
    assert Yc[:, 1].max() < OUTER_HI[1]


def test_bfsc_unstart_recovery_switch_section_3_7_2():
    """Command 8 deg; a push drives y1 past the 14.5 deg unstart limit. With the recovery set
    (3.58)-(3.59) the output is driven inside the 4.35 deg inner ellipse (restart), then the
    nominal set returns and tracking resumes; without it the inlet never restarts."""
    T = 0.01
    r = lambda t: np.array([8.0, 0.0]) * D2R
    push = lambda t: np.array([1.0, 0.0]) if 10.0 <= t < 10.3 else np.zeros(2)

    def rule(x, unstarted):          # hysteresis: unstart above 14.5 deg, restart below 4.35
        if not unstarted and x[0] > 14.5 * D2R:
            return True
        if unstarted and abs(x[0]) < 4.35 * D2R:
            return False
        return unstarted

    law = make("bfsc", T, known=True, recovery=E4_RECOVERY)
    Y, flags = simulate(law, r, 25.0, T, disturbance=push, unstart_rule=rule)
    on = np.flatnonzero(flags)
    assert on.size > 0, "the push must trigger an unstart"
    assert not flags[-1], "the inlet must restart"
    assert (on[-1] - on[0] + 1) * T < 3.0                 # restart within 3 s
    assert abs(Y[-1, 0] - 8.0 * D2R) < 0.1 * D2R          # tracking resumed
    assert np.all(Y[:, 1] < OUTER_HI[1])

    nominal_only = make("bfsc", T, known=True, recovery=E3_SET)       # "recovery" = nominal set
    _, flags2 = simulate(nominal_only, r, 25.0, T, disturbance=push, unstart_rule=rule)
    assert flags2[-1], "without the recovery set the output returns to 8 deg and stays unstarted"


def test_bfsc_requires_recovery_set_when_unstarted():
    law = make("bfsc", 0.01)
    with pytest.raises(ValueError, match="recovery"):
        law.step([0, 0], [0, 0], [0, 0], G, np.ones(5), unstarted=True)


def test_smsc_validation():
    T = 0.01
    ref = ReferenceModel(-np.eye(2), np.eye(2), T)
    with pytest.raises(ValueError, match="K2"):
        SMSC(np.eye(2), np.eye(2), -np.eye(2), ref, estimates(), T, Y_MAX, Y_MIN, DELTA, [1, 1], 0.2)
    with pytest.raises(ValueError, match="eps_m"):
        SMSC(np.eye(2), np.eye(2), np.eye(2), ref, estimates(), T, Y_MAX, Y_MIN, DELTA, [1, 1], 1.5)
    with pytest.raises(ValueError, match="y_min"):
        SMSC(np.eye(2), np.eye(2), np.eye(2), ref, estimates(), T, Y_MIN, Y_MAX, DELTA, [1, 1], 0.2)
    with pytest.raises(ValueError, match="K1"):
        SMSC(np.eye(2), np.ones((2, 2)), np.eye(2), ref, estimates(), T, Y_MAX, Y_MIN, DELTA,
             [1, 1], 0.2)
    with pytest.raises(ValueError, match="beyond_target"):
        SMSC(np.eye(2), np.eye(2), np.eye(2), ref, estimates(), T, Y_MAX, Y_MIN, DELTA, [1, 1], 0.2,
             beyond_target="ym")


def _hold_equilibrium(y_ref_deg):
    """β at which (3.16) with ẏm = 0 and perfect inversion commands ẏ = 0:
    (1 − F′*(y)) ym = y, by bisection inside the β band [4, 4.5] deg."""
    ob = E3_SET.outputs[1]
    ym = y_ref_deg * D2R
    lo, hi = 4.0 * D2R, 4.5 * D2R
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        fp = ob.d1(mid)
        lo, hi = (mid, hi) if (ym / (1.0 + fp) - mid) > 0.0 else (lo, mid)
    return 0.5 * (lo + hi)


def test_bfsc_loop_gain_is_the_slope_of_3_16_and_large_in_the_e3_beta_band():
    """BFSC.loop_gain is −∂v/∂y of the bracket of (3.16) (central difference of the law's own
    output, with f̂, b held), and with the E3 values (Kβ = 2, ρβ = 3, δβ = 0.5 deg) it is
    35-39 1/s at the hold equilibria of 6 and 10 deg references (β = 4.13 / 4.24 deg) and up to
    41 / 68 1/s inside [4, 4.5] deg, i.e. 17-34 Kβ: the cause of the GHV limit cycle
    (test_ghv_closed_loop)."""
    import copy
    T = 0.01
    law = make("bfsc", T, known=True)

    def bracket(y, ym):
        w = copy.deepcopy(law)
        w.reference.ym = ym.copy()
        x = y.copy()
        u = w.step(ym, x, np.zeros(2), G, basis(np.zeros(2)))      # r = ym: ẏm = 0
        return LAM @ u                                             # CgΛ̂u = v (toy: g = I)

    gains = {}
    for y_ref in (6.0, 10.0):
        ym = np.array([0.0, y_ref]) * D2R
        y_eq = _hold_equilibrium(y_ref)
        for yb in (y_eq, 4.1 * D2R, 4.3 * D2R, -4.2 * D2R):
            y = np.array([0.0, yb])
            ym_s = ym * (1.0 if yb > 0 else -1.0)
            h = 1e-7
            num = -(bracket(y + [0, h], ym_s)[1] - bracket(y - [0, h], ym_s)[1]) / (2 * h)
            g = law.loop_gain(y, ym_s, np.zeros(2))[1]
            assert num == pytest.approx(g, rel=1e-5)
        g_eq = law.loop_gain(np.array([0.0, y_eq]), ym, np.zeros(2))[1]
        band = np.linspace(4.0, 4.5, 501) * D2R
        g_band = [law.loop_gain(np.array([0.0, b]), ym, np.zeros(2))[1] for b in band]
        gains[y_ref] = (np.degrees(y_eq), g_eq, max(g_band))
    assert 4.1 < gains[6.0][0] < 4.15 and 4.2 < gains[10.0][0] < 4.3
    assert 37.0 < gains[6.0][1] < 41.0 and 33.0 < gains[10.0][1] < 37.0
    assert gains[6.0][2] > 40.0 and gains[10.0][2] > 65.0
    # outside the bands the law presents K itself (the tracking law of section 1.3)
    assert law.loop_gain(np.array([0.0, 3.9 * D2R]), np.array([0.0, 6.0 * D2R]),
                         np.zeros(2))[1] == 2.0
