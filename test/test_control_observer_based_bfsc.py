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
aft c.g. β = 4 deg needed 33 deg). The text's 6 deg β doublet is still not flown, for the
transient yaw acceleration it asks (see the xfail reason of the last test), so the
β-constraint behaviour is shown with a 2.5 deg doublet in a reduced box (±1.5 deg, same
δβ = 0.5 deg and ρβ = 3), and the α constraint with a reduced box ([−1, 5] deg) about trim
(the text's 6 deg doublet about 0 deg does not reach the printed αmin here: see its test).
"""

import math

import numpy as np
import pytest

from observer_based_loops import DEG, EST_SIGMA, run_six_dof
from ghv_ros.components.observer_based_ndi import ObserverBasedNdiComponent, e9_config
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
           reference="trim", width=4.0):
    """Rows [t, αcmd, βcmd, α, β, f′α, f′β, α̂, β̂]; with ``allow_divergence`` a run whose state
    leaves the model's domain (VT = nan) returns the rows so far plus a nan row."""
    d = Doublet(amp_deg * DEG, 1.0, width)
    cfg = e9_config(seed=seed, beta_doublet=d if which == "beta" else None,
                    alpha_doublet=d if which == "alpha" else None, constraints_deg=box,
                    doublet_reference=reference)
    comp = ObserverBasedNdiComponent(cfg, models)
    rows = []
    try:
        run_six_dof(comp, tf, SIGMA_E9,
                    lambda t, x, out: np.r_[t, comp.command(t), x[5], x[4],
                                            out.diagnostics["f_prime"],
                                            out.diagnostics["yp_hat"]], seed=seed, log=rows)
    except ValueError:
        if not allow_divergence:
            raise
        rows.append(np.full(9, np.nan))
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


@pytest.mark.xfail(strict=True, reason="not the steady authority (13.4 deg of surface holds "
                   "beta = 6 deg) but the transient: the 6 deg step into the beta reference model "
                   "(Ap,m = -1) asks d(beta_m)/dt = 6 deg/s, i.e. r of about -6 deg/s through "
                   "Av,m = -10, 60 deg/s^2 of yaw acceleration at 0.71 deg of surface per deg/s^2: "
                   "~43 deg > 30; the allocation saturates at t = 1 s and roll and pitch are lost "
                   "within 2 s (truth estimator too, benchmarks/observer_closed_loop.py)")
def test_e9_6deg_beta_doublet_printed_constraints(models):
    """The text's 6 deg β doublet against the printed ±4 deg box: β (never measured) and β̂
    held inside the box to the δβ = 0.5 deg band and the estimate noise."""
    log = run_e9(models, 1, "beta", 6.0)
    beta, beta_hat = log[:, 4], log[:, 8]
    print(f"E9 6 deg beta doublet: beta [{beta.min() / DEG:.2f}, {beta.max() / DEG:.2f}] deg")
    margin = 3 * EST_SIGMA[1]
    assert np.all(np.isfinite(log))
    for b in (beta, beta_hat):
        assert np.abs(b).max() < 4.5 * DEG + margin
    assert np.abs(beta).max() > 3.0 * DEG                          # it does press the box
    assert log[:, 6].max() > 0.0                                    # bounding function acted
