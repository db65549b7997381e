"""Closed loops of experiments E1-E4: two-loop NDI (position -> velocity -> plant) on the 6-DOF GHV.

The experiments are their files in ``config/experiments/``, flown by ``ghv_ros.sim.runner.run``
(``ghv sim``, which the node graph equals bit for bit). A variant is the experiment file with a
small override file layered after it (later files win). Each run is flown once per module
(fixtures), over the shortest span that shows the point. The α, β peaks, surface activity and
unstart times of the full-length files are asserted in ``test_experiment_files.py``; this module
checks the mechanisms behind them, and the components the loops are made of.

The laws' internal quantities (tracking error to the reference model, SMSC modulation, BFSC F′
and loop gain, saturation, recovery set) are not streams of the runner: :func:`replayed_diagnostics`
steps the NDI component of the files again on the run's recorded inputs, which must reproduce the
recorded commands bit for bit, and returns its diagnostics.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import REPO, duration_layer
from ghv_ros.stages.assumed_model import controller_assumed_model
from ghv_ros.runtime.config_io import node_parameters
from ghv_ros.stages.plant import ACTUATOR_MODELS
from ghv_ros.stages.position_ndi import PositionNdiComponent, PositionNdiConfig
from ghv_ros.control.direction_preserving_ndi import DirectionPreservingTrackingNDI
from ghv_ros.stages.velocity_ndi import VelocityNdiConfig
from ghv_ros.control.adaptive_estimates import AdaptiveEstimates
from ghv_ros.control.reference_model import ReferenceModel
from ghv_ros.models.disturbances import parse_pulses
from ghv_ros.models.ghv.state import ALPHA, BETA
from ghv_ros.sim.runner import graph_parameters, run, stage_periods, two_loop_components

D2R = math.pi / 180.0
BASE = REPO / "config/default.yaml"
EXPERIMENTS = REPO / "config/experiments"


def experiment_files(name: str, *layers) -> list[str]:
    """config/default.yaml + config/experiments/<name>.yaml + the override files ``layers``."""
    return [str(BASE), str(EXPERIMENTS / f"{name}.yaml"), *(str(p) for p in layers)]


def ndi_components(files: list[str]):
    """(trim, position-level, velocity-level component) of the parameter files, built by the
    runner's own builder (the nodes' parameters, one assumed model of the files' seed)."""
    p_all = graph_parameters(files)
    return two_loop_components(p_all, stage_periods(files, p_all))


def replayed_diagnostics(files: list[str], streams: dict, level: str) -> dict[str, np.ndarray]:
    """Diagnostics of the ``level`` ("position" or "velocity") NDI component at each of its
    samples: the component of ``files`` stepped again on the run's recorded inputs (state
    estimate; reference and inlet status, or the body-rate command). It must give the recorded
    command bit for bit, so these are the diagnostics of the run itself."""
    _, pos, vel = ndi_components(files)
    x_hat = streams["estimate/state"]["x"]
    rates = streams["control/body_rate_command"]
    ref, inlet = streams["reference/command"], streams["inlet/status"]
    t = rates["t"]
    for s in (streams["estimate/state"], ref, inlet, streams["control/surface_command"]):
        assert np.array_equal(s["t"], t), "replay needs every stage at the same instants"
    if level == "position":
        recorded = rates["rates"]

        def step(k, tk):
            o = pos.step(tk, x_hat[k], [ref["alpha"][k], ref["beta"][k]], bool(inlet["unstarted"][k]))
            return o.body_rate_cmd, o.diagnostics
    elif level == "velocity":
        recorded = streams["control/surface_command"]["deflection"]

        def step(k, tk):
            o = vel.step(tk, x_hat[k], rates["rates"][k])
            return o.surfaces_rad, o.diagnostics
    else:
        raise ValueError(f"level = {level!r} must be 'position' or 'velocity'")
    rows: dict[str, list] = {}
    for k, tk in enumerate(t):
        command, diagnostics = step(k, float(tk))
        assert np.array_equal(command, recorded[k]), f"{level} replay differs at t = {tk:.2f} s"
        for key, value in diagnostics.items():
            rows.setdefault(key, []).append(value)
    out = {}
    for key, values in rows.items():
        try:
            out[key] = np.asarray(values, dtype=float)
        except ValueError:  # ragged (a key absent for some samples): not used here
            continue
    return out


class Flight:
    """``run`` of an experiment file (+ override files): truth, inlet status and commands at the
    plant's 10 ms samples; the NDI components' diagnostics on demand (``diagnostics(level)``)."""

    def __init__(self, name: str, *layers):
        self.files = experiment_files(name, *layers)
        self.streams = run(self.files).streams
        truth = self.streams["truth/state"]
        self.t, self.x = truth["t"], truth["x"]
        self.alpha_deg, self.beta_deg = np.degrees(self.x[:, ALPHA]), np.degrees(self.x[:, BETA])
        self.unstarted = self.streams["inlet/status"]["unstarted"].astype(bool)
        self.surfaces_deg = np.degrees(self.streams["control/surface_command"]["deflection"])
        self.actuators_deg = np.degrees(self.streams["truth/actuators"]["position"])
        self._diagnostics: dict[str, dict] = {}

    def diagnostics(self, level: str) -> dict[str, np.ndarray]:
        if level not in self._diagnostics:
            self._diagnostics[level] = replayed_diagnostics(self.files, self.streams, level)
        return self._diagnostics[level]

    def window(self, t0: float, t1: float) -> np.ndarray:
        return (self.t >= t0 - 1e-9) & (self.t < t1 - 1e-9)

    def k(self, t: float) -> int:
        """Index of the sample at time t (s)."""
        return int(np.argmin(np.abs(self.t - t)))


@pytest.fixture(scope="module")
def layer(tmp_path_factory):
    """``layer(name, text)``: an override parameter file (ROS format) in a module tmp dir;
    ``layer.span(seconds)``: one setting the plant's ``duration_s``."""
    d = tmp_path_factory.mktemp("layers")

    def write(name: str, text: str):
        path = d / f"{name}.yaml"
        path.write_text(text)
        return path

    write.span = lambda seconds: duration_layer(tmp_path_factory.mktemp("span"), seconds)
    return write


# ---------------------------------------------------------------------------------------------
# Config validation and small unit checks
# ---------------------------------------------------------------------------------------------

def test_configs_reject_out_of_range_parameters():
    with pytest.raises(ValueError, match="law"):
        PositionNdiConfig(law="pid")
    with pytest.raises(ValueError, match="eps_m"):
        PositionNdiConfig(law="smsc", eps_m=1.5)
    with pytest.raises(ValueError, match="constraints_deg"):
        PositionNdiConfig(law="bfsc", constraints_deg=(13, 4, 0.5, 4, -4, 0.5))
    with pytest.raises(ValueError, match="recovery"):
        PositionNdiConfig(law="smsc", recovery=True)
    with pytest.raises(ValueError, match="dlambda_bound"):
        VelocityNdiConfig(dlambda_bound=0.3)     # 1/m = 0.25 (Lemma B.0.1)
    with pytest.raises(ValueError, match="kv_diag"):
        VelocityNdiConfig(kv_diag=(7.5, 0.0, 7.5))


def test_experiment_files_carry_dissertation_parameters():
    """The E2-E4 files give the components the parameters of sections 1.4.1, 2.5, 3.6, 3.7."""
    _, pos, vel = ndi_components(experiment_files("e02_smsc_alpha10"))
    e2, v2 = pos.config, vel.config
    assert e2.law == "smsc" and e2.k_diag == (1.0, 4.0) and e2.k2_diag == (1.0, 4.0)   # (2.57)
    assert e2.gamma_w == 1e-4 and e2.eps_th_deg == 0.05                               # 2.5
    assert e2.eps_m == 0.2
    assert tuple(e2.constraints_deg) == (13.0, -4.0, 0.5, 4.0, -4.0, 0.5)            # (2.52)
    assert v2.kv_diag == (7.5, 7.5, 7.5) and v2.ref_pole == 10.0                     # (2.53-54)
    assert v2.gamma_w_blocks == (1e-5, 1e-3) and v2.gamma_lambda == 1e-5
    assert v2.lambda0 == 1.1                                                         # (1.54)
    e3 = ndi_components(experiment_files("e03_bfsc_alpha10"))[1].config
    assert e3.law == "bfsc" and e3.k_diag == (1.0, 2.0)
    assert (e3.rho_alpha, e3.rho_beta) == (2.0, 3.0)                                 # 3.6
    files = experiment_files("e04_bfsc_unstart_recovery")
    e4 = ndi_components(files)[1].config
    plant = node_parameters(files, "plant")
    assert e4.recovery and plant["unstart_enabled"]
    assert tuple(e4.recovery_constraints_deg) == (3.4, -1.0, 0.5, 1.0, -1.0, 0.5)
    assert tuple(e4.recovery_rho) == (2.0, 2.0, 2.35, 2.35)                          # (3.59)
    # E4 pulses: pitch moments in place of the text's 2500 / 500 lbf forces (see the files)
    assert parse_pulses(plant["disturbance_pulses"])(11.0)[1][1] == -1.0e7
    prevention = node_parameters(experiment_files("e04_bfsc_unstart_prevention"), "plant")
    assert parse_pulses(prevention["disturbance_pulses"])(11.0)[1][1] == -5.0e6
    assert plant["delay_s"] == 0.01                                                  # 1.4.1
    assert ACTUATOR_MODELS[plant.get("actuators", "dissertation")]["rate_limit_dps"] == 100.0
    # our additions (not in the text): β̇ limit of the position level, ruddervator differential
    assert e2.output_rate_limit_dps == (0.0, 2.0)
    assert v2.ruddervator_differential_limit_deg == 28.28


def test_perturbed_model_uses_table_5_1_with_20_percent_floor():
    """Section 5.1 / Table 5.1: the controllers' model is the fit at trim with every coefficient
    moved within max(Table 5.1 bound, 20 % of its value), seeded (here seed 3)."""
    from ghv_ros.models.ghv.assumed_model import perturbation_bounds
    p = node_parameters(experiment_files("e01_tracking"), "position_ndi")
    min_relative = p["assumed.min_relative"]
    _, nominal = controller_assumed_model(6.0, 80_000.0, None, min_relative)
    _, pert = controller_assumed_model(6.0, 80_000.0, 3, min_relative)
    a, b = nominal.coeffs.scalar_items(), pert.coeffs.scalar_items()
    bounds = perturbation_bounds(nominal.coeffs)
    for k, half_width in bounds.items():
        if not k.startswith("I"):
            assert half_width >= 0.2 * abs(a[k]) - 1e-15          # "at least 20 %"
        assert abs(b[k] - a[k]) <= half_width + 1e-15
    moved = [abs(b[k] - a[k]) / abs(a[k]) for k in ("CL1", "Cm1", "Cn1", "Cl1")]
    assert max(moved) > 0.1                                       # a real perturbation
    _, again = controller_assumed_model(6.0, 80_000.0, 3, min_relative)
    assert again.coeffs.scalar_items() == b                       # seeded: reproducible


def test_position_level_minimum_norm_rates_have_no_stability_roll():
    """φ is not fed back: the pseudo-inverse of C gp gives p cos α + r sin α = 0 (1.51)."""
    tr, assumed = controller_assumed_model(6.0, 80_000.0, 1, 0.2)
    comp = PositionNdiComponent(PositionNdiConfig(law="tracking"), assumed)
    x = tr.x.copy()
    out = None
    for k in range(5):
        out = comp.step(0.01 * k, x, [x[5] + 2 * D2R, 1.0 * D2R], False, throttle=tr.u[4])
    p, q, r = out.body_rate_cmd
    a = x[5]
    assert abs(p * math.cos(a) + r * math.sin(a)) < 1e-12
    assert q > 0.0 and abs(r) > 0.0


def test_direction_preserving_allocation_keeps_limits_and_ratio():
    est = AdaptiveEstimates(1, 3, 4, np.eye(1) * 1e-9, 1.0, gamma_lambda=None)
    law = DirectionPreservingTrackingNDI(np.eye(3), 7.5 * np.eye(3), ReferenceModel(-10 * np.eye(3),
                             10 * np.eye(3), 0.01), est, 0.01, limit=30 * D2R)
    g = np.array([[-1.0, 1.0, -1.2, 1.2], [-80.0, -80.0, -56.0, -56.0], [0.2, -0.2, 1.5, -1.5]])
    f_hat = np.zeros(3)
    u = law.step([0.0, 0.0, 2.0], np.zeros(3), f_hat, g, np.zeros(1))   # huge yaw demand
    assert np.all(np.abs(u) <= 30 * D2R + 1e-12)
    assert 0.0 < law.scale < 1.0
    acc = g @ u
    assert abs(acc[1]) < 1e-9 * np.abs(acc).max()                        # no spurious pitch
    assert acc[2] > 0.0


def test_direction_preserving_allocation_keeps_the_ruddervator_differential_limit():
    """|δt,r − δt,l| ≤ differential_limit with the demanded ṗ : q̇ : ṙ ratio kept; the extra
    limit scales the yaw demand back further than the ±30 deg limits alone."""
    g = np.array([[-1.0, 1.0, -1.2, 1.2], [-80.0, -80.0, -56.0, -56.0], [0.2, -0.2, 1.5, -1.5]])

    def make(diff):
        est = AdaptiveEstimates(1, 3, 4, np.eye(1) * 1e-9, 1.0, gamma_lambda=None)
        ref = ReferenceModel(-10 * np.eye(3), 10 * np.eye(3), 0.01)
        return DirectionPreservingTrackingNDI(np.eye(3), 7.5 * np.eye(3), ref, est, 0.01,
                                              limit=30 * D2R, differential_limit=diff)

    free, lim = make(None), make(20 * D2R)
    u_free = free.step([0.0, 0.0, 2.0], np.zeros(3), np.zeros(3), g, np.zeros(1))
    u = lim.step([0.0, 0.0, 2.0], np.zeros(3), np.zeros(3), g, np.zeros(1))
    assert abs(u_free[2] - u_free[3]) > 20 * D2R                  # the case needs the limit
    assert abs(u[2] - u[3]) <= 20 * D2R + 1e-12
    assert np.all(np.abs(u) <= 30 * D2R + 1e-12)
    assert 0.0 < lim.scale < free.scale
    acc = g @ u
    assert abs(acc[1]) < 1e-9 * np.abs(acc).max() and acc[2] > 0.0
    # a rate-holding part outside the limits: clipped, the pair moved about its mean
    held = lim._clip(np.array([0.1, -0.1, 0.5, -0.4]))
    assert held[2] - held[3] == pytest.approx(20 * D2R)
    assert held[2] + held[3] == pytest.approx(0.1)
    with pytest.raises(ValueError, match="m = 4"):
        DirectionPreservingTrackingNDI(np.eye(3), 7.5 * np.eye(3),
                                       ReferenceModel(-10 * np.eye(3), 10 * np.eye(3), 0.01),
                                       AdaptiveEstimates(1, 3, 3, np.eye(1), 1.0), 0.01,
                                       limit=0.5, differential_limit=0.3)
    with pytest.raises(ValueError, match="ruddervator_differential_limit_deg"):
        VelocityNdiConfig(ruddervator_differential_limit_deg=61.0)


def test_direction_preserving_law_equals_printed_law_inside_limits():
    """λ = 1: the same u, Ŵ and δΛ̂ as TrackingNDI (1.9), (1.14)-(1.15)."""
    from ghv_ros.control.tracking_ndi import TrackingNDI
    rng = np.random.default_rng(0)
    g = np.array([[-1.0, 1.0, -1.2, 1.2], [-8.0, -8.0, -5.6, -5.6], [0.2, -0.2, 1.5, -1.5]])

    def make(cls, **kw):
        est = AdaptiveEstimates(4, 3, 4, 1e-2 * np.eye(4), 1.0, gamma_lambda=1e-2 * np.eye(4),
                                dlambda_bound=0.24, dlambda0=0.1 * np.eye(4))
        ref = ReferenceModel(-10 * np.eye(3), 10 * np.eye(3), 0.01)
        return cls(np.eye(3), 7.5 * np.eye(3), ref, est, 0.01, **kw)

    a, b = make(TrackingNDI), make(DirectionPreservingTrackingNDI, limit=30 * D2R)
    for _ in range(20):
        x, f, bb, r = (0.01 * rng.standard_normal(3), 0.05 * rng.standard_normal(3),
                       rng.standard_normal(4), 0.02 * rng.standard_normal(3))
        ua, ub = a.step(r, x, f, g, bb), b.step(r, x, f, g, bb)
        assert b.scale == 1.0
        np.testing.assert_allclose(ub, ua, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(b.estimates.W_hat, a.estimates.W_hat, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(b.estimates.dLambda_hat, a.estimates.dLambda_hat, rtol=1e-12)


# ---------------------------------------------------------------------------------------------
# E1: tracking NDI on both levels
# ---------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def e1():
    return Flight("e01_tracking")


def test_e1_tracks_alpha_then_beta_doublet(e1):
    """Section 1.4.1: the 4 deg α doublet (+4 on [1, 5) s, −4 on [5, 9) s) and then the 2 deg
    β doublet (+2 on [11, 15) s, −2 on [15, 19) s) are tracked. Measured (e01_tracking.yaml):
    α within 0.07 / 0.43 deg of the command at the end of each half, β within 0.04 / 0.07 deg;
    RMS error to the reference model 0.32 deg (α, 1-10 s) and 0.26 deg (β, 11-21 s), the
    largest 0.81 deg after the +2 -> −2 deg β switch; surface commands ≤ 21.5 deg."""
    r = e1
    e = np.degrees(np.abs(r.diagnostics("position")["tracking_error"]))
    cmd = r.streams["reference/command"]
    alpha_cmd, beta_cmd = np.degrees(cmd["alpha"]), np.degrees(cmd["beta"])
    # α doublet: at the end of each 4-s half α is at the command (trim ± 4 deg) within 0.5 deg.
    for t_end, sign in ((4.99, 1.0), (8.99, -1.0)):
        k = r.k(t_end)
        assert alpha_cmd[k] == pytest.approx(alpha_cmd[0] + sign * 4.0)
        assert abs(r.alpha_deg[k] - alpha_cmd[k]) < 0.5
    assert np.sqrt(np.mean(e[r.window(1.0, 10.0), 0] ** 2)) < 1.0
    # β doublet: β at the command within 0.3 deg at the end of each half, close to its reference model.
    for t_end, sign in ((14.99, 1.0), (18.99, -1.0)):
        k = r.k(t_end)
        assert beta_cmd[k] == pytest.approx(sign * 2.0)
        assert abs(r.beta_deg[k] - beta_cmd[k]) < 0.3
    assert np.sqrt(np.mean(e[r.window(11.0, 21.0), 1] ** 2)) < 0.5
    # the +2 -> −2 deg switch is the largest transient; it stays bounded and dies out
    assert e[:, 1].max() < 2.0
    assert abs(r.alpha_deg[-1] - alpha_cmd[0]) < 0.5
    assert abs(r.beta_deg[-1]) < 0.3
    assert np.abs(r.actuators_deg).max() <= 30.0 + 1e-9
    # the velocity level's Euler step stays in its stable range (adaptive_estimates.py)
    assert np.all(r.diagnostics("velocity")["euler_loop_gain"] < 2.0)


# ---------------------------------------------------------------------------------------------
# E2/E3: 10 deg α doublet (the α constraint αmin = −4 deg, δ = 0.5 deg)
# ---------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def alpha10(layer):
    """The three α 10 deg files to 13 s (the negative half ends at 11 s)."""
    span = layer.span(13.0)
    return {law: Flight(name, span) for law, name in (
        ("tracking", "e02_tracking_alpha10"), ("smsc", "e02_smsc_alpha10"), ("bfsc", "e03_bfsc_alpha10"))}


def test_state_constraints_hold_alpha_where_tracking_is_stopped_by_the_surfaces(alpha10):
    """Sections 2.5.1 / 3.6.1, 10 deg α doublet: the reference model goes to α_trim − 10 ≈ −7.5 deg
    on the negative half. What holds α there (the α minima are asserted in test_experiment_files):
    at α ≈ −4.47 deg the moment balance takes +30 deg of surface (the database's pitch moment at
    negative α), so the tracking law is stopped by the surface limits: below αmin = −4 deg for
    2.8 s, saturated for 2.4 s of [8, 11) s (measured). SMSC is in its constraining mode
    (m = 1); BFSC holds α by its bounding function (F′ > 0) with almost no saturation (0.05 s).
    All three leave a large error to the reference (−3.2 deg at 11 s)."""
    trk, smsc, bfsc = alpha10["tracking"], alpha10["smsc"], alpha10["bfsc"]
    neg = trk.window(8.0, 11.0)
    saturated = {law: 0.01 * np.sum(r.diagnostics("velocity")["saturated"][neg] > 0.5)
                 for law, r in alpha10.items()}
    # tracking: below αmin = −4 deg for over 2 s, at the authority floor with saturated surfaces
    assert np.sum(trk.alpha_deg < -4.0) * 0.01 > 2.0
    assert saturated["tracking"] > 2.0
    # the reference is far outside the box: all three laws leave a large error to it
    k = trk.k(10.99)
    for r in (trk, smsc, bfsc):
        assert np.degrees(r.diagnostics("position")["tracking_error"][k, 0]) < -2.5
    # SMSC tracks yth = αmin − δ in its constraining mode (2.9)
    assert smsc.diagnostics("position")["modulation"][neg, 0].max() == 1.0
    # BFSC: held by the law (F′ > 0, (3.16)) rather than by the surface limits
    assert bfsc.diagnostics("position")["f_prime"][neg, 0].max() > 0.0
    assert saturated["bfsc"] < 0.2
    for r in (trk, smsc, bfsc):
        assert r.alpha_deg.max() < 13.0 + 0.5
        assert np.abs(r.actuators_deg).max() <= 30.0 + 1e-9
        assert np.all(np.isfinite(r.x))
    # Positive half (trim + 10 ≈ 12.4 deg < αmax): all three laws track it alike.
    k = trk.k(5.99)
    for r in (smsc, bfsc):
        assert abs(r.alpha_deg[k] - trk.alpha_deg[k]) < 0.5


# ---------------------------------------------------------------------------------------------
# E2/E3: β doublets
# ---------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def beta6():
    """6 deg β doublet: BFSC as printed, and with the β band widened (same Y)."""
    return {"bfsc": Flight("e03_bfsc_beta6"),
            "bfsc_wide": Flight("e03_bfsc_beta6", EXPERIMENTS / "e03_bfsc_beta_wide_band.yaml")}


def _dominant_hz(t, y, t0, t1):
    w = (t >= t0) & (t < t1)
    yy = y[w] - y[w].mean()
    p = np.abs(np.fft.rfft(yy))
    return float(np.fft.rfftfreq(yy.size, t[1] - t[0])[1 + np.argmax(p[1:])])


def test_bfsc_beta_limit_cycle_is_the_loop_gain_of_its_transition_band(beta6, layer):
    """Why BFSC is not smoother than SMSC on the β doublets (section 3.6.1 says it is; the surface
    activity is asserted in test_experiment_files).

    The law is (3.16) as printed; in the band [4, 4.5] deg it presents the output feedback gain
    g = Kβ + (ẏm + Kβ ym) ∂F′*/∂β (``BFSC.loop_gain``), up to 41 1/s in the hold of the 6 deg
    doublet with Kβ = 2, ρβ = 3, δβ = 0.5 deg (Kβ outside the band). The inner loop cannot carry
    that: the plain tracking law with Kβ = 40 and β held at 4.2 deg limit-cycles like BFSC
    (measured: 0.61 vs 0.59 deg peak to peak, 1.29 vs 1.25 Hz, surfaces at ±30 deg), with
    Kβ = 16 it does not (0.01 deg). Widening the β band to δβ = 1.5 deg (βmax = 3, the same
    Y = ±4.5 deg, e03_bfsc_beta_wide_band.yaml) brings the band's gain to ≤ 14 1/s: no cycle
    (0.006 deg in the hold)."""
    bfsc, wide = beta6["bfsc"], beta6["bfsc_wide"]
    hold = bfsc.window(5.0, 9.0)                       # β held at the + limit
    g = bfsc.diagnostics("position")["loop_gain"][:, 1]
    assert g[hold].max() > 35.0 and np.all(g[~bfsc.window(3.0, 18.0)] == 2.0)
    ptp = np.ptp(bfsc.beta_deg[hold])
    f_cycle = _dominant_hz(bfsc.t, bfsc.beta_deg, 5.0, 9.0)
    assert 0.3 < ptp < 1.0 and 1.0 < f_cycle < 1.6
    # the same gain in a linear law on the same loop: the tracking file, β stepped to 4.2 deg
    span = layer.span(14.0)
    cycles = {}
    for k_beta in (16.0, 40.0):
        step = layer(f"beta_step_k{k_beta:g}",
                     "reference:\n  ros__parameters:\n    beta.shape: step\n    beta.amplitude_deg: 4.2\n"
                     "    beta.start_s: 1.0\n"
                     f"position_ndi:\n  ros__parameters:\n    k_diag: [1.0, {k_beta}]\n")
        r = Flight("e02_tracking_beta6", step, span)
        w = r.window(7.0, 14.0)
        cycles[k_beta] = (np.ptp(r.beta_deg[w]), _dominant_hz(r.t, r.beta_deg, 7.0, 14.0),
                          np.abs(r.surfaces_deg[w]).max())
    assert cycles[16.0][0] < 0.05
    ptp40, f40, surf40 = cycles[40.0]
    assert abs(ptp40 - ptp) < 0.2 and abs(f40 - f_cycle) < 0.3 and surf40 > 29.9
    # a wider band, lower gain: no cycle in the hold
    assert wide.diagnostics("position")["loop_gain"][:, 1].max() < 20.0
    assert np.ptp(wide.beta_deg[hold]) < 0.05


def test_beta_doublets_need_the_beta_rate_and_ruddervator_differential_limits(beta6, layer):
    """Why the β files set the two additions (measured, seed 1, with the truth's equivalent
    rudder held at the fitted ±20 deg, aero.py "Deflection range").

    β̇ unlimited: the SMSC 10 deg β doublet asks for more yaw acceleration than the surfaces
    give; the lateral axes saturate and the loop departs (diverged at 4.73 s). Differential
    limit off (60 deg = 2 × 30): the differential beyond 28.3 deg adds no yaw, and BFSC's limit
    cycle in its transition band drives it there (54.7 deg): the 6 deg doublet reaches
    β = −4.65 / +4.64 deg against −4.35 / +4.35 deg with the limit."""
    no_rate_limit = layer("no_beta_rate_limit",
                          "position_ndi:\n  ros__parameters:\n    output_rate_limit_dps: [0.0, 0.0]\n")
    with pytest.raises(FloatingPointError, match="diverged"):
        Flight("e02_smsc_beta10", no_rate_limit, layer.span(12.0))
    no_differential_limit = layer("no_differential_limit",
                                  "velocity_ndi:\n  ros__parameters:\n"
                                  "    ruddervator_differential_limit_deg: 60.0\n")
    limited = beta6["bfsc"]
    wide = Flight("e03_bfsc_beta6", no_differential_limit)
    assert np.abs(limited.beta_deg).max() < 4.5
    assert np.abs(wide.beta_deg).max() > np.abs(limited.beta_deg).max() + 0.2
    d = wide.surfaces_deg[:, 2] - wide.surfaces_deg[:, 3]
    assert np.abs(d).max() > 28.3


# ---------------------------------------------------------------------------------------------
# E4: BFSC with the inlet unstart model
# ---------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def e4_prevention(layer):
    return Flight("e04_bfsc_unstart_prevention", layer.span(14.0))


def test_e4_prevention_pulse_stays_inside_the_bfsc_box(e4_prevention):
    """Section 3.7.4, prevention (no unstart and the ellipse value are asserted in
    test_experiment_files): hold point α ≈ −3.4, β = 2.5 deg; through the −5e6 lbf·ft pitch-moment
    pulse at 10.8 s (our equivalent of the text's force, see the file) α stays inside the BFSC box
    (measured α ≥ −4.22 deg), β is held at 2.5 deg, the actuators within ±30 deg (23.3 deg)."""
    r = e4_prevention
    assert r.alpha_deg.min() > -4.5             # inside the BFSC box
    assert r.alpha_deg[r.window(10.8, 14.0)].min() < -3.9   # the pulse pushes toward it
    assert abs(r.beta_deg[r.k(10.0)] - 2.5) < 0.1
    assert np.abs(r.actuators_deg).max() <= 30.0 + 1e-9


def test_e4_text_disturbance_is_too_small_for_this_vehicle(layer):
    """Section 3.7.4's 2500 lbf +z force at the c.g. of a 200,000 lb vehicle: Δα̇ = F/(m VT)
    ≈ 7e-5 rad/s - no unstart, α within 0.002 deg of the undisturbed run (measured; documented
    deviation: the E4 files use pitch-moment pulses)."""
    span = layer.span(14.0)
    text = layer("text_force", 'plant:\n  ros__parameters:\n    disturbance_pulses: "z force 10.8 1.0 2500.0"\n')
    none = layer("no_pulse", 'plant:\n  ros__parameters:\n    disturbance_pulses: ""\n')
    r = Flight("e04_bfsc_unstart_recovery", text, span)
    undisturbed = Flight("e04_bfsc_unstart_recovery", none, span)
    assert not r.unstarted.any()
    assert np.abs(r.alpha_deg - undisturbed.alpha_deg).max() < 0.05
    assert not np.array_equal(r.x, undisturbed.x)      # the force is applied


@pytest.fixture(scope="module")
def e4_recovery(layer):
    return Flight("e04_bfsc_unstart_recovery", layer.span(17.0))


def test_e4_recovery_functions_act_while_unstarted_then_tracking_resumes(e4_recovery):
    """Section 3.7.2-3.7.4, recovery (the unstart and restart times are asserted in
    test_experiment_files): the −1e7 lbf·ft pitch-moment pulse (10.8 s, 1 s) unstarts the inlet
    at 11.00 s, restart at 12.08 s. The recovery bounding functions are in force exactly while
    unstarted; after the restart the inlet stays started and α returns to its reference model
    with Kα = 1 and the model error of the faster, descending flight: error 0.80 deg at 14.5 s,
    0.27 deg at 17 s (measured), β held at 2.5 deg."""
    r = e4_recovery
    edges = np.flatnonzero(np.diff(r.unstarted.astype(int)))
    assert len(edges) == 2 and r.unstarted[edges[0] + 1]        # one unstart, one restart
    k_restart = edges[1] + 1
    p = r.diagnostics("position")
    assert np.array_equal(p["recovery_active"] > 0.5, r.unstarted)
    assert not r.unstarted[k_restart:].any()
    e = np.degrees(np.abs(p["tracking_error"]))
    assert e[r.window(14.5, 17.0), 0].max() < 1.0
    assert e[r.window(16.5, 17.0), 0].max() < 0.3          # converging
    assert e[r.window(16.5, 17.0), 0].max() < 0.5 * e[r.window(14.5, 15.0), 0].max()
    assert e[r.window(14.5, 17.0), 1].max() < 0.1          # β held at 2.5 deg
    assert np.abs(r.actuators_deg).max() <= 30.0 + 1e-9


@pytest.fixture(scope="module")
def e4_held_unstarted(layer):
    """The recovery file with the unstart monitor's restart ellipse shrunk to 1 % (the monitor
    then reports "unstarted" from the pulse's unstart at 11.00 s to the end; the plant's inlet
    keeps its own hysteresis), to 14 s: with the recovery set, and with the nominal set only."""
    held = layer("monitor_holds_unstart", "unstart_monitor:\n  ros__parameters:\n    inner_scale: 0.01\n")
    nominal = layer("nominal_set_only", "position_ndi:\n  ros__parameters:\n    recovery: false\n")
    span = layer.span(14.0)
    return (Flight("e04_bfsc_unstart_recovery", held, span),
            Flight("e04_bfsc_unstart_recovery", held, nominal, span))


def test_e4_recovery_functions_drive_toward_the_recovery_box(e4_held_unstarted):
    """Section 3.7.2: what the recovery bounding functions (3.58)-(3.59) do while the inlet is
    unstarted. Recovery set α* ∈ [−1, 3.4] deg, β* ∈ [−1, 1] deg, δ* = 0.5 deg: BFSC settles at
    y = ym/(1 + F′(y)) (ẏm = 0 in (3.16)), inside the transition bands (measured over 13-14 s:
    α −1.44 to −1.19, β 1.25 deg). With the nominal set only, β stays near the held 2.5 deg
    (2.6-3.1 deg), outside the recovery box."""
    rec, nom = e4_held_unstarted
    late = rec.window(13.0, 14.0)
    for r in (rec, nom):
        assert r.unstarted[late].all() and r.unstarted[r.k(11.0)]
        assert not r.unstarted[r.window(0.0, 10.9)].any()
    assert np.all(rec.alpha_deg[late] > -2.2) and np.all(np.abs(rec.beta_deg[late]) < 1.5)
    assert np.all(nom.beta_deg[late] > 2.4)
    assert np.all(rec.diagnostics("position")["recovery_active"][late] == 1.0)
    assert np.all(nom.diagnostics("position")["recovery_active"] == 0.0)
    assert np.abs(rec.actuators_deg).max() <= 30.0 + 1e-9
