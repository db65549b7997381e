"""Chapter 6 observer-based NDI with BFSC (6.1)-(6.14) and its E9 component.

Closed loops: see ``observer_based_loops`` (fused 6-DOF truth plant, VT and body-rate noise
σ = 3.16 ft/s, 0.1 deg/s as in section 6.3, stand-in α̂, β̂ with decaying 0.5 / 0.1 deg errors).
Doublets are about the trim point (α_trim = 2.40 deg, β = 0), half-period 4 s, unless a test
says "about zero" (the text's trim is α = 0, so its 6 deg α doublet commands +6 then −6 deg:
``doublet_reference="zero"``). Uncertainty: Table 5.1 with ΔC̄m,δ by the
"20_percent_of_trim" rule (the E9 default; see ``e9_config``).

Lateral authority (c.g. at the moment reference centre, see the last tests): holding a steady
β needs, with the minimum-norm allocation of (5.41), 7.8 / 9.7 / 13.4 / 20.9 / 24.7 deg of
surface at β = 3 / 4 / 6 / 10 / 12 deg, all inside the 30 deg limit (with the former 12 ft
aft c.g. β = 4 deg needed 33 deg). The text's 6 deg β doublet with the printed law
overshoots the β box (4 s halves) or is lost (8 s halves); it is flown inside the box with
the E9 options β̇ limit 2 deg/s and roll-angle hold kφ = 1 1/s (last tests). The
β-constraint behaviour of the printed law is shown with a 2.5 deg doublet in a reduced box
(±1.5 deg, same δβ = 0.5 deg and ρβ = 3), and the α constraint with a reduced box
([−1, 5] deg) about trim (the text's 6 deg doublet about 0 deg does not reach the printed
αmin here: see its test).
"""

import math

import numpy as np
import pytest

from observer_based_loops import DEG, EST_SIGMA, run_six_dof
from ghv_ros.stages.observer_based_ndi import ObserverBasedNdiComponent, e9_config
from ghv_ros.control.inversion import right_inverse
from ghv_ros.control.observer_based_bfsc import C_P, ObserverBasedBFSC
from ghv_ros.models.ghv.assumed_model import assumed_models_at_trim
from ghv_ros.scenarios.profiles import Doublet

SIGMA_E9 = (3.16, 0.1 * DEG)
PRINTED_BOX = (13.0, -4.0, 0.5, 4.0, -4.0, 0.5)


@pytest.fixture(scope="module")
def models():
    return assumed_models_at_trim(6.0, 80_000.0)


def run_e9(models, seed, which, amp_deg, box=PRINTED_BOX, tf=11.0, allow_divergence=False,
           reference="trim", width=4.0, **options):
    """Rows [t, αcmd, βcmd, α, β, f′α, f′β, α̂, β̂, φ]; with ``allow_divergence`` a run whose
    state leaves the model's domain (VT = nan) returns the rows so far plus a nan row.
    ``options``: further ``e9_config`` settings (the E9 position-level options)."""
    d = Doublet(amp_deg * DEG, 1.0, width)
    cfg = e9_config(seed=seed, beta_doublet=d if which == "beta" else None,
                    alpha_doublet=d if which == "alpha" else None, constraints_deg=box,
                    doublet_reference=reference, **options)
    comp = ObserverBasedNdiComponent(cfg, models)
    rows = []
    try:
        run_six_dof(comp, tf, SIGMA_E9,
                    lambda t, x, out: np.r_[t, comp.command(t), x[5], x[4],
                                            out.diagnostics["f_prime"],
                                            out.diagnostics["yp_hat"], x[1]], seed=seed, log=rows)
    except ValueError:
        if not allow_divergence:
            raise
        rows.append(np.full(10, np.nan))
    return np.array(rows)


def test_position_level_is_6_8_with_the_bounding_term(models):
    """[Cp gp(xc)] x_rd = ẏp,m − Cp f̂p(xc) + Kp êp + νp − F′*(ŷp)[ẏp,m + Kp yp,m] (6.8),
    evaluated on the estimates, with the bounding function active (α̂ beyond αmax)."""
    comp = ObserverBasedNdiComponent(e9_config(seed=4, constraints_deg=(2.0, -1.0, 0.5,
                                                                        4.0, -4.0, 0.5)), models)
    law = comp.law
    assert isinstance(law, ObserverBasedBFSC)
    x = comp.trim.x.copy()
    a_hat, b_hat = 2.2 * DEG, 0.3 * DEG
    r = np.array([x[5], 0.0])
    pos = law.position_law
    ym = pos.reference.ym.copy()
    out = comp.step(0.0, x, a_hat, b_hat, command=r)
    d = out.diagnostics
    assert d["f_prime"][0] > 0.0 and d["f_prime"][1] == 0.0
    xc = x.copy()
    xc[4], xc[5] = b_hat, a_hat
    fp, gp = law.rate_law.assumed.position_level(xc, out.throttle)
    ym_dot = pos.reference.derivative(ym, r)
    fps = d["f_prime"] / (1 + d["f_prime"])
    k = np.array([1.0, 2.0])
    v = ym_dot - C_P @ fp + k * d["e_p_hat"] + d["nu_p"] - fps * (ym_dot + k * ym)
    np.testing.assert_allclose(C_P @ gp @ d["x_rd"], v, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(d["e_p_hat"], ym - [a_hat, b_hat], atol=1e-15)   # êp on ŷp


def test_component_validates_experiment():
    with pytest.raises(ValueError, match="experiment"):
        e9_config(experiment="E10").validate()


def test_e9_6deg_alpha_doublet_printed_constraints(models):
    """The text's 6 deg α doublet (about α = 0: +6 then −6 deg) in the printed box [−4, 13] deg.
    The box is not reached: α settles at −2.7 deg for the −6 deg half (measured; 8 s halves
    give the same −2.7 deg, and so does the truth estimator). Below α ≈ −1 deg, outside the
    α range [−1, 12] deg the assumed model is fitted on (the winged-cone data are "unreliable
    for α < 0"), the pitch-rate loop leaves a steady q error of 3.3 deg/s (q_d = −3.8 deg/s,
    q = −0.55 deg/s with 12 deg of surface); the law has no integral action. About this
    vehicle's trim (2.4 deg) the doublet spans [−3.6, 8.4] deg, inside the box as well. The
    α constraint is exercised by the reduced-box test below."""
    log = run_e9(models, 1, "alpha", 6.0, reference="zero")
    alpha, alpha_hat = log[:, 3], log[:, 7]
    print(f"E9 6 deg alpha doublet about 0, printed box: alpha [{alpha.min() / DEG:.2f}, "
          f"{alpha.max() / DEG:.2f}] deg (command [{log[:, 1].min() / DEG:.2f}, "
          f"{log[:, 1].max() / DEG:.2f}])")
    assert log[:, 1].min() < -5.9 * DEG and log[:, 1].max() > 5.9 * DEG
    assert alpha.max() > 5.5 * DEG                                  # upper half tracked
    assert -3.2 * DEG < alpha.min() < -2.2 * DEG                    # the lower half's offset
    margin = 3 * EST_SIGMA[0]
    for a in (alpha, alpha_hat):
        assert a.min() > -4.5 * DEG - margin and a.max() < 13.5 * DEG
    assert np.abs(log[:, 4]).max() < 0.5 * DEG


@pytest.mark.parametrize("seed", [1, 2])
def test_e9_alpha_held_inside_reduced_box(models, seed):
    """Box α ∈ [−1, 5] deg (δ 0.5, ρα 2): the 6 deg doublet (to 7.84 / −4.16 deg) is held
    inside [−1.5, 5.5] deg, the true α (never measured) and α̂ to within 3σ of the estimate
    noise."""
    log = run_e9(models, seed, "alpha", 6.0, box=(5.0, -1.0, 0.5, 4.0, -4.0, 0.5))
    alpha, alpha_hat = log[:, 3], log[:, 7]
    print(f"E9 alpha box [-1, 5], seed {seed}: alpha [{alpha.min() / DEG:.2f}, "
          f"{alpha.max() / DEG:.2f}] deg, alpha_hat [{alpha_hat.min() / DEG:.2f}, "
          f"{alpha_hat.max() / DEG:.2f}] deg")
    margin = 3 * EST_SIGMA[0]          # α̂ carries white noise that no law can keep inside
    for a in (alpha, alpha_hat):
        assert a.max() < 5.5 * DEG + margin and a.min() > -1.5 * DEG - margin
    assert alpha.max() > 4.5 * DEG and alpha.min() < -0.5 * DEG       # it does press the box
    assert log[:, 5].max() > 0.0                                     # bounding function acted


def test_e9_beta_2deg_doublet_tracks_unmeasured_beta(models):
    log = run_e9(models, 2, "beta", 2.0)
    t, beta, cmd = log[:, 0], log[:, 4], log[:, 2]
    print(f"E9 2 deg beta doublet: beta [{beta.min() / DEG:.2f}, {beta.max() / DEG:.2f}] deg")
    late_plus = (t > 4.0) & (t < 5.0)
    late_minus = (t > 8.0) & (t < 9.0)
    assert np.abs(beta[late_plus] - cmd[late_plus]).max() < 0.4 * DEG
    assert np.abs(beta[late_minus] - cmd[late_minus]).max() < 0.4 * DEG
    assert np.abs(log[:, 5:7]).max() == 0.0                          # inside the box: pure tracking


@pytest.mark.parametrize("seed", [1, 3])
def test_e9_beta_held_inside_reduced_box_where_unconstrained_exceeds(models, seed):
    """2.5 deg β doublet, box ±1.5 deg (δβ 0.5, ρβ 3): β and β̂ stay within ±2 deg (to 3σ of
    the estimate noise); with the box moved out of the way (±10 deg) the same law goes beyond
    it (or diverges)."""
    box = run_e9(models, seed, "beta", 2.5, box=(13.0, -4.0, 0.5, 1.5, -1.5, 0.5))
    beta, beta_hat = box[:, 4], box[:, 8]
    free = run_e9(models, seed, "beta", 2.5, box=(13.0, -4.0, 0.5, 10.0, -10.0, 0.5),
                  allow_divergence=True)
    diverged = not np.all(np.isfinite(free))
    free_peak = np.inf if diverged else np.abs(free[:, 4]).max()
    print(f"E9 beta box 1.5, seed {seed}: beta [{beta.min() / DEG:.2f}, {beta.max() / DEG:.2f}]"
          f" deg; unconstrained peak {free_peak / DEG:.2f} deg")
    assert np.abs(beta_hat).max() < 2.0 * DEG + 3 * EST_SIGMA[1]
    assert np.abs(beta).max() < 2.0 * DEG + 3 * EST_SIGMA[1]
    assert box[:, 6].max() > 0.0
    assert free_peak > 2.1 * DEG


def test_steady_beta_up_to_12_deg_is_within_the_surface_limit(models):
    """Lateral authority with the c.g. at the moment reference centre: u = ĝr⁺(−f̂r) holding β
    (the rest at trim) needs 7.8 / 9.7 / 13.4 / 20.9 / 24.7 deg of surface at 3 / 4 / 6 / 10 /
    12 deg, inside 30 deg (the former 12 ft aft c.g. needed 33 deg at 4 deg, 46 at 6)."""
    tr, m6, _, _ = models
    need = {}
    for b in (3.0, 4.0, 6.0, 10.0, 12.0):
        x = tr.x.copy()
        x[4] = b * DEG
        fv, gv = m6.velocity_level(x, tr.u[4])
        need[b] = math.degrees(np.abs(right_inverse(gv, -fv)).max())
    print("surface to hold beta (deg):", {b: round(v, 1) for b, v in need.items()})
    vals = list(need.values())
    assert all(a < b for a, b in zip(vals, vals[1:])) and vals[-1] < 30.0
    assert need[6.0] == pytest.approx(13.4, abs=0.5)


#: the E9 position-level options the 6 deg β doublet flies with (e09_observer_beta6.yaml)
BETA6_OPTIONS = dict(position_rate_limit_dps=(0.0, 2.0), roll_hold_gain=1.0)


def test_roll_hold_moves_the_rate_command_only_along_the_null_space_of_cp_gp(models):
    """The roll-angle hold leaves the α̇, β̇ that (6.8) commands, Cp gp x_rd, unchanged and
    makes the assumed φ̇ = gp,φ x_rd equal −kφ(φ − φ_hold) (φ_hold: φ of the first sample)."""
    outs = {}
    for k in (0.0, 1.0):
        comp = ObserverBasedNdiComponent(e9_config(seed=4, roll_hold_gain=k), models)
        x = comp.trim.x.copy()
        comp.step(0.0, x, x[5], x[4], command=np.array([x[5], x[4]]))   # φ_hold = trim φ
        x[1] += 3.0 * DEG                                                # then φ off by 3 deg
        a_hat, b_hat = x[5] + 0.2 * DEG, 0.3 * DEG
        out = comp.step(0.01, x, a_hat, b_hat, command=np.array([x[5], 2.0 * DEG]))
        xc = x.copy()
        xc[4], xc[5] = b_hat, a_hat
        _, gp = comp.law.rate_law.assumed.position_level(xc, out.throttle)
        outs[k] = (out.diagnostics["x_rd"], gp)
    (x0, gp0), (x1, gp1) = outs[0.0], outs[1.0]
    np.testing.assert_allclose(gp0, gp1)
    np.testing.assert_allclose(C_P @ gp1 @ x1, C_P @ gp0 @ x0, rtol=1e-10, atol=1e-14)
    assert gp1[0] @ x1 == pytest.approx(-1.0 * 3.0 * DEG, rel=1e-9)
    assert abs(gp0[0] @ x0 + 3.0 * DEG) > 1e-3                        # printed law: φ free


def test_e9_position_level_options_are_validated():
    for bad, key in ((dict(roll_hold_gain=-1.0), "roll_hold_gain"),
                     (dict(roll_hold_gain=50.0), "roll_hold_gain"),
                     (dict(position_rate_limit_dps=(0.0, -2.0)), "position_rate_limit_dps"),
                     (dict(position_rate_limit_dps=(2.0,)), "position_rate_limit_dps")):
        with pytest.raises(ValueError, match=key):
            e9_config(**bad).validate()
    from ghv_ros.stages.observer_based_ndi import e7_config
    with pytest.raises(ValueError, match="E9"):
        e7_config(roll_hold_gain=1.0).validate()


def test_e9_6deg_beta_doublet_printed_law_leaves_the_box(models):
    """The printed law (6.8) (no β̇ limit, φ free) on the text's 6 deg β doublet: with 4 s
    halves β and β̂ overshoot −4.5 deg (measured −4.98 / −4.99 deg) and φ swings to 14 deg;
    with 8 s halves the loop is lost (β −10 deg, α 21 deg, φ past 1000 deg by 17 s), or
    diverges. The ±6 deg step into the β reference model asks ~6 deg/s of β̇ at once, more
    yaw acceleration than the 30 deg surfaces give (the allocation saturates)."""
    margin = 3 * EST_SIGMA[1]
    short = run_e9(models, 1, "beta", 6.0, allow_divergence=True)
    fin = short[np.isfinite(short[:, 0])]
    print(f"E9 6 deg beta, printed law, 4 s halves: beta [{fin[:, 4].min() / DEG:.2f}, "
          f"{fin[:, 4].max() / DEG:.2f}] deg, phi [{fin[:, 9].min() / DEG:.2f}, "
          f"{fin[:, 9].max() / DEG:.2f}] deg")
    assert (not np.all(np.isfinite(short))) or np.abs(fin[:, 4]).max() > 4.5 * DEG + margin
    long = run_e9(models, 1, "beta", 6.0, tf=19.0, width=8.0, allow_divergence=True)
    fin = long[np.isfinite(long[:, 0])]
    print(f"E9 6 deg beta, printed law, 8 s halves: beta [{fin[:, 4].min() / DEG:.2f}, "
          f"{fin[:, 4].max() / DEG:.2f}] deg, phi [{fin[:, 9].min() / DEG:.2f}, "
          f"{fin[:, 9].max() / DEG:.2f}] deg")
    assert (not np.all(np.isfinite(long))) or (np.abs(fin[:, 4]).max() > 6.0 * DEG
                                               and np.abs(fin[:, 9]).max() > 45.0 * DEG)


@pytest.mark.parametrize("width", [4.0, 8.0])
def test_e9_6deg_beta_doublet_printed_constraints(models, width):
    """The text's 6 deg β doublet against the printed ±4 deg box, with the E9 options β̇ limit
    2 deg/s and roll-angle hold kφ = 1 1/s: β (never measured) and β̂ held inside the box to the
    δβ = 0.5 deg band and the estimate noise, α inside [−4.5, 13.5] deg (it stays within
    1 deg of trim), φ within ±3 deg. With 8 s halves both halves press the box (β reaches
    4.3 deg each side; with 4 s halves the 2 deg/s limit leaves −3.99 deg at the end of the
    lower half). Without the roll hold φ reaches −5.8 deg (8 s halves), with it ±1.3 deg."""
    tf = 2 * width + 3.0
    log = run_e9(models, 1, "beta", 6.0, tf=tf, width=width, **BETA6_OPTIONS)
    alpha, beta, alpha_hat, beta_hat, phi = log[:, 3], log[:, 4], log[:, 7], log[:, 8], log[:, 9]
    print(f"E9 6 deg beta doublet, {width:g} s halves, beta-dot limit + roll hold: beta "
          f"[{beta.min() / DEG:.2f}, {beta.max() / DEG:.2f}], beta_hat [{beta_hat.min() / DEG:.2f}"
          f", {beta_hat.max() / DEG:.2f}], alpha [{alpha.min() / DEG:.2f}, "
          f"{alpha.max() / DEG:.2f}], phi [{phi.min() / DEG:.2f}, {phi.max() / DEG:.2f}] deg")
    margin = 3 * EST_SIGMA[1]
    assert np.all(np.isfinite(log))
    for b in (beta, beta_hat):
        assert np.abs(b).max() < 4.5 * DEG + margin
    for a in (alpha, alpha_hat):
        assert -4.5 * DEG - 3 * EST_SIGMA[0] < a.min() and a.max() < 13.5 * DEG
    assert np.abs(alpha - alpha[0]).max() < 1.5 * DEG
    assert np.abs(phi).max() < 3.0 * DEG
    assert beta.max() > 4.0 * DEG and beta.min() < -3.5 * DEG         # it does press the box
    if width == 8.0:
        assert beta.min() < -4.0 * DEG
    assert log[:, 6].max() > 0.0                                      # bounding function acted


def test_e9_6deg_beta_doublet_roll_hold_keeps_phi_near_level(models):
    """Same doublet (8 s halves) with the β̇ limit alone: it also stays inside the box, but φ
    drifts further (measured −5.8 deg against ±1.3 deg with the hold)."""
    no_hold = run_e9(models, 1, "beta", 6.0, tf=19.0, width=8.0,
                     position_rate_limit_dps=(0.0, 2.0))
    hold = run_e9(models, 1, "beta", 6.0, tf=19.0, width=8.0, **BETA6_OPTIONS)
    peak = {k: np.abs(v[:, 9]).max() / DEG for k, v in (("no hold", no_hold), ("hold", hold))}
    print("E9 6 deg beta, phi peak (deg):", {k: round(v, 2) for k, v in peak.items()})
    assert peak["no hold"] > 2.0 * peak["hold"]
