"""The experiment files of config/experiments run in process (`ghv sim`) and show their point."""

import numpy as np
import pytest

from conftest import REPO
from ghv_ros.sim.runner import run

BASE = str(REPO / "config/default.yaml")


def sim(name, *layers):
    """``ghv sim`` of config/default.yaml + config/experiments/<name>.yaml (+ <layer>.yaml ...)."""
    return run([BASE] + [str(REPO / "config/experiments" / f"{n}.yaml") for n in (name,) + layers])


def angles_deg(res):
    x = res.streams["truth/state"]["x"]
    return np.degrees(x[:, 5]), np.degrees(x[:, 4])


def alpha_range_deg(name):
    a, _ = angles_deg(sim(name))
    return a.min(), a.max()


def surface_activity_deg(res):
    """Total variation of the four surface commands, deg (sum over samples and surfaces)."""
    d = np.degrees(res.streams["control/surface_command"]["deflection"])
    return float(np.abs(np.diff(d, axis=0)).sum())


def test_e2_e3_alpha10_constraint_laws_hold_alpha_where_tracking_is_stopped_by_authority():
    """Changed expectation (c.g. at the moment reference, measured with these files): the
    tracking law's α no longer passes αmin − δα = −4.5 deg: at α ≈ −4.47 deg the moment
    balance takes +30 deg of surface, so it stops at −4.47 deg with saturated surfaces. It
    still violates αmin = −4 deg; SMSC stays within 2 εth of −4.5 (−4.42), BFSC keeps the most
    margin (−4.23 deg)."""
    lo_track, hi_track = alpha_range_deg("e02_tracking_alpha10")
    lo_smsc, _ = alpha_range_deg("e02_smsc_alpha10")
    lo_bfsc, hi_bfsc = alpha_range_deg("e03_bfsc_alpha10")
    assert -4.55 < lo_track < -4.4  # violates alpha_min = -4, stopped by the surfaces
    assert lo_bfsc >= -4.5 and hi_bfsc <= 13.5
    assert lo_smsc > -4.5 - 2 * 0.05  # SMSC: within 2 eps_th of the box
    assert lo_bfsc > lo_smsc + 0.1 and lo_bfsc > lo_track + 0.2
    assert hi_track > 11.0 and hi_bfsc > 11.0  # the +10 deg half is flown (it is inside the box)


@pytest.fixture(scope="module")
def beta_doublets():
    return {(law, amp): sim(f"{'e03' if law == 'bfsc' else 'e02'}_{law}_beta{amp}")
            for amp in (6, 10) for law in ("tracking", "smsc", "bfsc")}


@pytest.mark.parametrize("amp", [6, 10])
def test_e2_e3_beta_doublets_constraint_laws_hold_beta_where_tracking_leaves(beta_doublets, amp):
    """Sections 2.5.1 / 3.6.1 on this vehicle (measured with these files, seed 1):
    tracking flies the doublet (|β| 6.0 / 10.0 deg); SMSC aims at ±(βmax + δ) = ±4.5 deg and its
    inner-loop lag carries it 0.1-0.2 deg beyond (max |β| 4.61 / 4.68 deg); BFSC stays inside
    with margin (4.35 / 4.45 deg); α stays within [−4.5, 13.5] deg with every law."""
    runs = {law: angles_deg(beta_doublets[(law, amp)]) for law in ("tracking", "smsc", "bfsc")}
    b_max = {law: np.abs(b).max() for law, (_, b) in runs.items()}
    _, b_trk = runs["tracking"]
    assert b_trk.max() > amp - 0.1                 # the + half is flown
    assert b_trk.min() < -5.9                      # far out of the box on the − half
    assert b_max["smsc"] < 4.5 + 0.25
    assert b_max["bfsc"] < 4.5
    assert b_max["bfsc"] < b_max["smsc"]           # BFSC keeps more separation (3.6.2)
    for law, (a, b) in runs.items():
        assert a.min() > -4.5 and a.max() < 13.5, law
        assert b.min() < -4.0 and b.max() > 4.0, law      # the constraint laws go to the limits
    for res in beta_doublets.values():
        d = np.degrees(res.streams["control/surface_command"]["deflection"])
        assert np.abs(d).max() <= 30.0 + 1e-9
        assert np.abs(d[:, 2] - d[:, 3]).max() <= 28.28 + 1e-9


def test_e2_smsc_with_a_lag_margin_holds_beta_inside_the_box(beta_doublets):
    """e02_smsc_beta_lag_margin.yaml (not the text's (2.52)): the design box Y = ±4.25 deg sits
    0.25 deg inside the hard ±4.5 deg limit, the overshoot that the 2 deg/s β-rate limit times
    the velocity level's ~0.1 s lag predicts (the printed box gives 4.61 / 4.68 deg, asserted
    above). Measured: max |β| 4.37 / 4.45 deg (6 / 10 deg doublets), α untouched."""
    for amp in (6, 10):
        res = sim(f"e02_smsc_beta{amp}", "e02_smsc_beta_lag_margin")
        a, b = angles_deg(res)
        _, b_text = angles_deg(beta_doublets[("smsc", amp)])
        assert np.abs(b_text).max() > 4.5                 # the printed box: just outside
        assert np.abs(b).max() < 4.5                      # with the margin: inside the hard box
        assert b.max() > 4.25 and b.min() < -4.2          # and it does press the design box
        assert a.min() > -4.5 and a.max() < 13.5


def test_e3_bfsc_limit_cycles_in_its_transition_band_on_this_vehicle(beta_doublets):
    """Not as in section 3.6.1 ("less chattering"), with the law as printed (checked against
    (3.7)-(3.21)): the surface activity (total variation of the four commands) of BFSC is 4 times
    SMSC's (measured 4134 / 4184 vs 1022 / 1306 deg, 6 / 10 deg) because it limit-cycles (0.6 deg
    peak to peak, 1.25 Hz) while β sits in its transition band [4, 4.5] deg. There (3.16)
    presents the output gain Kβ + (ẏm + Kβ ym)∂F′*/∂β = 35-41 / 35-68 1/s (Kβ = 2, ρβ = 3,
    δβ = 0.5 deg), above what this β loop carries (test_ghv_closed_loop.py::
    test_bfsc_beta_limit_cycle_is_the_loop_gain_of_its_transition_band: the tracking law with
    Kβ = 40 cycles the same way, with 16 it does not). Asserted so that a change shows up."""
    for amp in (6, 10):
        tv_smsc = surface_activity_deg(beta_doublets[("smsc", amp)])
        tv_bfsc = surface_activity_deg(beta_doublets[("bfsc", amp)])
        assert tv_bfsc > 3.0 * tv_smsc
        _, b = angles_deg(beta_doublets[("bfsc", amp)])
        t = beta_doublets[("bfsc", amp)].streams["truth/state"]["t"]
        hold = (t > 5.0) & (t < 9.0)                      # β held at the + limit
        assert 0.3 < np.ptp(b[hold]) < 1.0 and b[hold].min() > 3.5


def test_e3_bfsc_with_a_wider_beta_band_is_smoother_than_smsc(beta_doublets):
    """e03_bfsc_beta_wide_band.yaml (not the text's (3.57)): δβ = 1.5 deg, βmax = 3 deg, the same
    Y = ±4.5 deg. The band's gain drops to ≤ 14 1/s and the cycle goes: measured total variation
    778 / 840 deg against SMSC's 1022 / 1306 deg, |β| ≤ 3.60 / 3.92 deg, α 2.3-3.9 deg."""
    for amp in (6, 10):
        res = sim(f"e03_bfsc_beta{amp}", "e03_bfsc_beta_wide_band")
        a, b = angles_deg(res)
        t = res.streams["truth/state"]["t"]
        assert surface_activity_deg(res) < surface_activity_deg(beta_doublets[("smsc", amp)])
        assert np.ptp(b[(t > 5.0) & (t < 9.0)]) < 0.05          # no cycle in the hold
        assert np.abs(b).max() < 4.5 and b.max() > 3.0 and b.min() < -3.0
        assert a.min() > -4.5 and a.max() < 13.5


@pytest.fixture(scope="module")
def disturbance_cases():
    return {(law, ch): sim(f"{'e03' if law == 'bfsc' else 'e02'}_{law}_{ch}5_disturbance")
            for ch in ("alpha", "beta") for law in ("tracking", "smsc", "bfsc")}


def test_e2_e3_disturbance_cases(disturbance_cases):
    """Section 2.5.2 / 3.6.2 with the files' equivalent force pulses, measured:
    α case (+z at 17 s, positive half): tracking 13.86 deg > αmax + δ; BFSC 13.46 deg, inside;
    SMSC 14.00 deg: as printed, once y passes ymax + δ its mode M = I tracks yth = 13.5 deg
    instead of ym = 7.4 deg with K2 = K1, which pulls back less than the tracking law (no
    benefit over tracking here, the toy-plant test of test_control_state_constraints shows
    the same). β case (−y at 20 s, negative half): tracking −5.44 deg (past the unstart value
    −5.4); SMSC −4.94, BFSC −4.61 deg: BFSC goes 0.11 deg past βmin − δβ (it was −4.48 deg
    before the truth's equivalent rudder was held at ±20 deg; stated as a shortfall)."""
    a = {law: angles_deg(disturbance_cases[(law, "alpha")])[0] for law in ("tracking", "smsc", "bfsc")}
    b = {law: angles_deg(disturbance_cases[(law, "beta")])[1] for law in ("tracking", "smsc", "bfsc")}
    assert a["tracking"].max() > 13.5 + 0.2
    assert a["bfsc"].max() < 13.5
    assert a["smsc"].max() > a["tracking"].max()     # SMSC's M = I mode, see the docstring
    assert b["tracking"].min() < -5.4
    assert -4.5 - 0.15 < b["bfsc"].min()
    assert b["tracking"].min() < b["smsc"].min() < b["bfsc"].min()
    # the pulse made the difference: before it the laws were at their usual places
    t_a = disturbance_cases[("tracking", "alpha")].streams["truth/state"]["t"]
    assert a["tracking"][t_a < 17.0].max() < 8.0
    t_b = disturbance_cases[("tracking", "beta")].streams["truth/state"]["t"]
    assert b["tracking"][t_b < 20.0].min() > -5.1


def test_e3_bfsc_with_the_wide_band_holds_beta_inside_the_box_in_the_disturbance_case(disturbance_cases):
    """e03_bfsc_beta_wide_band.yaml (not the text's (3.57); adopted for the doublets' limit cycle)
    also keeps the β disturbance case inside ±4.5 deg, where the printed band goes 0.11 deg past
    (asserted here); the α limits are unchanged, so the α case is the printed one."""
    _, b_printed = angles_deg(disturbance_cases[("bfsc", "beta")])
    assert b_printed.min() < -4.5
    a, b = angles_deg(sim("e03_bfsc_beta5_disturbance", "e03_bfsc_beta_wide_band"))
    print(f"BFSC wide band, beta pulse: beta {b.min():.2f} / {b.max():.2f} deg")
    assert -4.5 < b.min() < -3.0 and b.max() < 4.5
    assert a.min() > -4.5 and a.max() < 13.5


def time_beyond_y_s(res):
    """Time (s) with α outside [−4.5, 13.5] or |β| > 4.5 deg (10 ms samples)."""
    a, b = angles_deg(res)
    return float(((a > 13.5) | (a < -4.5) | (np.abs(b) > 4.5)).sum()) * 0.01


def test_e2_smsc_inward_target_pulls_the_alpha_disturbance_back_like_tracking(disturbance_cases):
    """e02_smsc_inward_target.yaml (not the text's (2.8)): beyond Y the constraining mode aims at
    ym (7.4 deg) instead of the edge 13.5 deg. Printed (asserted here): α 14.00 deg and 1.29 s
    beyond 13.5 deg (tracking 13.86 deg, 0.16 s); with the option 13.86 deg, 0.16 s, surface
    total variation 567 instead of 1217 deg. It is still 0.36 deg past Y: the 1-s +10 deg/s α̇
    pulse takes α there in the tracking mode (m = 0 while ym is inside), before any mode of
    (2.9) acts. The β disturbance case is sample-identical (ym is beyond yth there)."""
    printed = disturbance_cases[("smsc", "alpha")]
    track = disturbance_cases[("tracking", "alpha")]
    res = sim("e02_smsc_alpha5_disturbance", "e02_smsc_inward_target")
    a, _ = angles_deg(res)
    a_track, _ = angles_deg(track)
    assert time_beyond_y_s(printed) > 1.0                             # printed: held at the edge
    assert time_beyond_y_s(res) <= time_beyond_y_s(track) + 0.02
    assert a.max() <= a_track.max() + 0.01 < angles_deg(printed)[0].max()
    assert surface_activity_deg(res) < 0.6 * surface_activity_deg(printed)
    beta = sim("e02_smsc_beta5_disturbance", "e02_smsc_inward_target")
    assert np.array_equal(beta.streams["truth/state"]["x"],
                          disturbance_cases[("smsc", "beta")].streams["truth/state"]["x"])


def test_e2_smsc_with_a_disturbance_margin_holds_alpha_inside_the_box(disturbance_cases):
    """e02_smsc_alpha_disturbance_margin.yaml (not the text's box or K2): as printed SMSC is the
    tracking law until α reaches ymax + δ = 13.5 deg (ym = 7.4 deg inside, m = 0), so it cannot
    hold the hard limit against the +10 deg/s α̇ pulse (printed 14.00 deg, asserted here, tracking
    13.86). A design box αmax = 12.0 deg with K2,α = 4 (the β channel's) and the inward target
    acts before it: measured 13.03 deg. The inward target is needed: K2,α = 4 alone gives 14.49."""
    a_printed, _ = angles_deg(disturbance_cases[("smsc", "alpha")])
    a_track, _ = angles_deg(disturbance_cases[("tracking", "alpha")])
    assert a_printed.max() > 13.9 and a_track.max() > 13.5          # both leave Y
    res = sim("e02_smsc_alpha5_disturbance", "e02_smsc_alpha_disturbance_margin")
    a, b = angles_deg(res)
    assert 12.5 < a.max() < 13.5 and a.min() > -4.5               # pushed past the design box, inside Y
    assert np.abs(b).max() < 0.01                                  # the α case: β stays at 0


def test_e2_smsc_with_a_disturbance_margin_holds_beta_inside_the_box(disturbance_cases):
    """e02_smsc_beta_disturbance_margin.yaml (not the text's (2.52)): the −y pulse (β̇ = −1.72
    deg/s for 1 s) meets SMSC in its constraining mode with ẏm = 0, where KSC (2.17) is 0 and
    only K2,β eth = 4 eth pushes back: β settles |d|/K2 = 0.43 deg beyond yth (printed −4.94
    deg, asserted here). The design box yth = 4.5 − 0.25 (lag) − 0.43 = 3.8 deg (βmax = 3.3,
    δβ = 0.5) keeps the hard ±4.5 deg: measured −4.24 deg, and −3.85 / 4.00 deg in the
    6 / 10 deg doublets (which then hold |β| ≈ 3.9 deg, not 4.4-4.6)."""
    _, b_printed = angles_deg(disturbance_cases[("smsc", "beta")])
    assert b_printed.min() < -4.9
    res = sim("e02_smsc_beta5_disturbance", "e02_smsc_beta_disturbance_margin")
    a, b = angles_deg(res)
    t = res.streams["truth/state"]["t"]
    assert -4.5 < b.min() < -4.1                      # inside the hard box, and pushed
    assert b[t < 20.0].min() > -3.9                   # before the pulse: at the design box
    assert a.min() > -4.5 and a.max() < 13.5
    for amp in (6, 10):
        a, b = angles_deg(sim(f"e02_smsc_beta{amp}", "e02_smsc_beta_disturbance_margin"))
        assert np.abs(b).max() < 4.1 and b.max() > 3.8 and b.min() < -3.8
        assert a.min() > -4.5 and a.max() < 13.5


def test_unknown_component_parameter_in_an_experiment_file_is_refused(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("position_ndi:\n  ros__parameters:\n    k_diagonal: [1.0, 2.0]\n")
    with pytest.raises(ValueError, match="k_diagonal"):
        run([BASE, str(bad)])


def test_e9_observer_beta6_holds_beta_and_beta_hat_inside_the_box_and_equals_its_loop():
    """E9's 6 deg β doublet file (observer, β̇ limit 2 deg/s, roll hold kφ = 1 1/s, 8 s halves):
    β and β̂ stay inside ±4.5 deg, α within 1 deg of trim, φ within ±2.5 deg (measured β −4.30 /
    4.18, β̂ ±4.22, α 2.28 / 3.32, φ −1.29 / 2.00 deg), and `ghv sim` of the file is the
    in-process loop sample for sample. The same file without the two options (the printed
    (6.8)) loses the vehicle (β −5.4 deg, φ 77 deg)."""
    from ghv_ros.sim.observer_loops import run_e9
    res = sim("e09_observer_beta6")
    x, xh = res.streams["truth/state"]["x"], res.streams["estimate/state"]["x"]
    for b in (x[:, 4], xh[:, 4]):
        assert np.abs(b).max() < np.radians(4.5) and b.min() < np.radians(-4.0)
        assert b.max() > np.radians(4.0)
    assert np.abs(x[:, 5] - x[0, 5]).max() < np.radians(1.5)
    assert np.abs(x[:, 1]).max() < np.radians(2.5)
    loop = run_e9(estimator="observer", case="beta", amplitude_deg=6.0, e9_doublet_width_s=8.0,
                  beta_rate_limit_dps=2.0, roll_hold_gain=1.0, tf_s=20.0)
    n = loop.t.size
    assert not loop.diverged and x.shape[0] >= n
    assert np.array_equal(x[:n], loop.rows["x"])
    assert np.array_equal(res.streams["control/surface_command"]["deflection"][:n],
                          loop.rows["surfaces"])


def test_e9_position_level_options_out_of_range_are_refused_naming_the_parameter(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("/**:\n  ros__parameters:\n    observer_based.roll_hold_gain: 30.0\n")
    with pytest.raises(ValueError, match="roll_hold_gain"):
        run([BASE, str(REPO / "config/experiments/e09_observer_beta6.yaml"), str(bad)])
    # the observer_based.* schema decides in ghv sim as in the nodes: one line, node and range
    bad.write_text("/**:\n  ros__parameters:\n    observer_based.gamma_tv: -1.0\n")
    with pytest.raises(ValueError, match=r"parameter 'observer_based.gamma_tv' of node 'velocity_ndi' = -1.0 "
                                         r"is outside \[0, 1000\]"):
        run([BASE, str(REPO / "config/experiments/e07_observer_case1_low.yaml"), str(bad)])


def _inlet(name):
    res = sim(name)
    s = res.streams["inlet/status"]
    return s["t"], s["unstarted"].astype(bool), res


def test_e4_prevention_never_unstarts_and_recovery_unstarts_then_restarts():
    """Measured with these files: prevention (−5e6 lbf·ft pitch pulse) reaches outer-ellipse
    value 0.94 without unstart; recovery (−1e7 lbf·ft) unstarts at 11.00 s and restarts at
    12.08 s (1.08 s; the text: 0.83 s), then holds the command again."""
    from ghv_ros.models.ghv.unstart import InletUnstartModel

    t, u, res = _inlet("e04_bfsc_unstart_prevention")
    assert not u.any()
    x = res.streams["truth/state"]["x"]
    ell = max(InletUnstartModel().ellipse_value(6.0, a, b) for a, b in zip(x[:, 5], x[:, 4]))
    assert 0.9 < ell < 1.0
    t, u, res = _inlet("e04_bfsc_unstart_recovery")
    edges = np.flatnonzero(np.diff(u.astype(int)))
    assert len(edges) == 2 and u[edges[0] + 1] and not u[edges[1] + 1]  # one unstart, one restart
    t_unstart, t_restart = t[edges[0] + 1], t[edges[1] + 1]
    assert 10.8 <= t_unstart < 11.5 and 0.5 < t_restart - t_unstart < 1.5
    a, b = angles_deg(res)
    tt = res.streams["truth/state"]["t"]
    assert np.all(np.abs(np.diff(a[tt > t_restart + 2.0])) < 0.1)  # settled: tracking again
    k = np.searchsorted(tt, 16.9)
    assert abs(b[k] - 2.5) < 0.1 and abs(a[k] - (-3.4)) < 0.5     # back at the held point


def test_disturbance_pulse_text_is_parsed_or_refused_with_the_format():
    from ghv_ros.models.disturbances import parse_pulses

    f, m = parse_pulses("z force 17 1 1250; y moment 1 2 -3")(17.5)
    assert f.tolist() == [0.0, 0.0, 1250.0] and m.tolist() == [0.0, 0.0, 0.0]
    with pytest.raises(ValueError, match="axis kind start_s"):
        parse_pulses("z force 17 1")
    with pytest.raises(ValueError, match="axis"):
        parse_pulses("w force 17 1 2")


#: Files that are layers on another experiment file (their header says which), not experiments.
LAYERS = {"e02_smsc_beta_lag_margin", "e02_smsc_inward_target", "e02_smsc_beta_disturbance_margin",
          "e02_smsc_alpha_disturbance_margin", "e03_bfsc_beta_wide_band"}
EXPERIMENT_FILES = sorted(p.stem for p in (REPO / "config/experiments").glob("e*.yaml") if p.stem not in LAYERS)


def test_every_experiment_of_the_seed_guide_has_its_variants_as_files():
    """Issue 9: one file per experiment variant (command size, law, estimator, noise, sample time)."""
    want = {"e01_tracking"}
    want |= {f"e02_{law}_{axis}{amp}" for law in ("tracking", "smsc") for axis in ("alpha", "beta")
             for amp in (6, 10)}
    want |= {f"e02_{law}_{axis}5_disturbance" for law in ("tracking", "smsc") for axis in ("alpha", "beta")}
    want |= {f"e03_bfsc_{c}" for c in ("alpha6", "alpha10", "beta6", "beta10", "alpha5_disturbance",
                                       "beta5_disturbance")}
    want |= {"e04_bfsc_unstart_prevention", "e04_bfsc_unstart_recovery"}
    want |= {f"e05_{e}_{c}_{n}" for e in ("observer", "enkf") for c in ("ramp", "sinusoid") for n in ("low", "high")}
    want |= {f"e07_{e}_{c}_{n}" for e in ("observer", "enkf") for c in ("case1", "case2") for n in ("low", "high")}
    want |= {f"e09_{e}_{c}" for e in ("observer", "enkf") for c in ("alpha3", "beta3", "alpha6", "beta6")}
    want |= {f"e10_f16_{law}_T0p{t}" for law in ("sampled_data", "continuous_zoh") for t in (1, 4)}
    want |= {f"e11_ghv_sampled_data_T0p{t}" for t in ("01", "05", "1", "15")} | {
        "e11_ghv_continuous_zoh_T0p01", "e11_ghv_continuous_zoh_T0p1"}
    missing = sorted(want - set(EXPERIMENT_FILES))
    assert not missing, missing


@pytest.mark.parametrize("name", EXPERIMENT_FILES)
def test_every_experiment_file_runs_in_process(name, tmp_path):
    """Each file is valid for `ghv sim` (every node's section, every parameter) and flies its
    first 1.0 s (E10 at T = 0.4 s: two samples): finite truth, surface commands."""
    short = tmp_path / "short.yaml"
    short.write_text("plant:\n  ros__parameters:\n    duration_s: 1.0\n")
    res = run([BASE, str(REPO / "config/experiments" / f"{name}.yaml"), str(short)])
    x = res.streams["truth/state"]["x"]
    assert x.shape[0] >= 50 and np.all(np.isfinite(x)), name
    assert len(res.streams["control/surface_command"]["t"]) >= 2


def test_background_nodes_of_each_experiment_are_the_nodes_no_stage_reads():
    """``ghv launch`` lowers the priority of the nodes no stage waits for (``graph.background_nodes``):
    the recorder always; the sensors in the full-state-feedback experiments (E1-E4, E10, E11),
    not in the observer-based ones (E5, E7, E9), whose estimator or law reads the measurements."""
    from ghv_ros.runtime.config_io import node_parameters
    from ghv_ros.graph import NODES, background_nodes

    seen = set()
    for path in sorted((REPO / "config/experiments").glob("e*.yaml")):
        files = [BASE, str(path)]
        params = {n: node_parameters(files, n) for n in NODES}
        launched = node_parameters(files, "launcher", wildcard=False).get("nodes", list(NODES))
        bg = background_nodes(params, list(launched) + ["recorder"])
        observer_based = path.name[:3] in ("e05", "e07", "e09")
        assert bg == (["recorder"] if observer_based else ["sensors", "recorder"]), (path.name, bg)
        seen.add(path.name[:3])
    assert seen == {f"e{k:02d}" for k in (1, 2, 3, 4, 5, 7, 9, 10, 11)}
