"""Closed loops of chapter 7: sampled-data NDI on the F-16 (E10, section 7.5) and the GHV
(E11, section 7.6) against the continuous baseline law (1.9)-(1.15) behind a sampler and
zero-order hold, flown by `ghv sim` of the experiment files (config/experiments/e10_*, e11_*),
variants by override layers as a user writes them.

Claims of the text (qualitative): E10 — the sampled-data law tracks at T = 0.1 s and 0.4 s
(degraded at 0.4 s), the continuous law with ZOH is fine at 0.1 s and unstable at 0.4 s; E11 —
the sampled-data law tracks at T = 0.01 s, its error grows with T (0.05, 0.1, 0.15 s) and it
stands a larger T than the continuous law. The other tests check this project's choices and
extensions (command limits, seeds, actuators), stated as such.

The tracking error is y − ym: the body rates against the reference-model output between the
samples (``analysis.metrics.reference_model_output``), at the plant's 10 ms outputs.
"""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from conftest import REPO
from ghv_ros.analysis.metrics import ise, rate_tracking_error, rate_tracking_stable, reference_model_output
from ghv_ros.control.linear_multistep import ADAMS_BASHFORTH_2
from ghv_ros.runtime.config_io import node_parameters
from ghv_ros.runtime.parameters import values_of
from ghv_ros.sim.divergence import DivergedError
from ghv_ros.sim.runner import run
from ghv_ros.stages.f16_plant import f16_trim
from ghv_ros.stages.reference import channel_commands, channels_parameters
from ghv_ros.stages.sampled_data_velocity_ndi import (SAMPLED_DATA_PARAMETERS, SampledDataVelocityNdiConfig,
                                                      sampled_data_controller)

DEG = math.pi / 180.0
BASE = REPO / "config/default.yaml"
E10_P_AMPLITUDE = 20.0 * DEG      # the files' roll-rate doublet, rad/s
E11_P_AMPLITUDE = 5.0 * DEG


def files_of(name: str) -> list[str]:
    return [str(BASE), str(REPO / "config/experiments" / f"{name}.yaml")]


def _yaml(value) -> str:
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_yaml(v) for v in value) + "]"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) and math.isnan(value):
        return ".nan"
    return repr(value)


def write_layer(folder: Path, sections: dict) -> Path:
    """A parameter file ``{node: {name: value}}`` (``/**`` for every node) in ``folder``."""
    text = "".join(f"{node}:\n  ros__parameters:\n" + "".join(f"    {k}: {_yaml(v)}\n" for k, v in params.items())
                   for node, params in sections.items())
    path = folder / f"layer_{abs(hash(text))}.yaml"
    path.write_text(text)
    return path


@dataclasses.dataclass
class Flight:
    """One `ghv sim` run of chapter 7 and its rate-tracking error y − ym at the 10 ms outputs
    (``analysis.metrics.rate_tracking_error``)."""

    t: np.ndarray
    error: np.ndarray             # (N, 3) y − ym, rad/s
    streams: dict
    diverged: DivergedError | None

    @property
    def y(self) -> np.ndarray:
        return self.streams["truth/state"]["x"][:, 6:9]

    def peak(self) -> np.ndarray:
        """max |y − ym| per axis, rad/s (inf if diverged)."""
        return np.full(3, np.inf) if self.diverged else np.max(np.abs(self.error), axis=0)

    def rms_after(self, t0: float) -> np.ndarray:
        if self.diverged:
            return np.full(3, np.inf)
        return np.sqrt(np.mean(self.error[self.t >= t0] ** 2, axis=0))

    def ise(self) -> np.ndarray:
        """(4.138) per axis, (rad/s)²·s (inf if diverged)."""
        if self.diverged:
            return np.full(3, np.inf)
        return np.array([ise(self.t, e) for e in self.error.T])

    @property
    def alpha(self) -> np.ndarray:
        return self.streams["truth/state"]["x"][:, 5]

    @property
    def airspeed(self) -> np.ndarray:
        return self.streams["truth/state"]["x"][:, 0]


def fly(name: str, folder: Path | None = None, **sections) -> Flight:
    """`ghv sim` of an experiment file, with ``sections`` ({node: {name: value}}) as a layer."""
    files = files_of(name) + ([str(write_layer(folder, sections))] if sections else [])
    try:
        res, diverged = run(files), None
    except DivergedError as exc:
        res, diverged = exc.result, exc
    bw = node_parameters(files, "velocity_ndi")["sampled_data.reference_bandwidth_rad_s"]
    t, e = rate_tracking_error(res.streams, bw)
    return Flight(t=t, error=e, streams=res.streams, diverged=diverged)


def is_stable(f: Flight, settle_from_s: float = 8.0) -> bool:
    """Not diverged, and ``analysis.metrics.rate_tracking_stable`` (peak below 5 deg/s, RMS from
    ``settle_from_s`` below 0.5 deg/s)."""
    return f.diverged is None and rate_tracking_stable(f.t, f.error, settle_from_s=settle_from_s)


def rate_layer(T: float) -> dict:
    return {"/**": {"graph.velocity_ndi_rate_hz": 1.0 / T}}


@pytest.fixture(scope="module")
def layers(tmp_path_factory):
    return tmp_path_factory.mktemp("layers")


@pytest.fixture(scope="module")
def e10_runs(layers):
    """The four E10 files flown for 15 s: 8 s after the last command change."""
    return {(law, T): fly(f"e10_f16_{law}_T0p{int(T * 10)}", layers, plant={"duration_s": 15.0})
            for law in ("sampled_data", "continuous_zoh") for T in (0.1, 0.4)}


def controller_of(name: str, **values):
    """The velocity node's controller of an experiment file (``sampled_data_controller``)."""
    files = files_of(name)
    vp = node_parameters(files, "velocity_ndi")
    v = {k.split(".", 1)[1]: val for k, val in values_of(vp, SAMPLED_DATA_PARAMETERS, "velocity_ndi").items()}
    v.update(values)
    flight = {k: vp[k] for k in ("f16.vt_fps", "f16.altitude_ft", "f16.xcg")}
    return sampled_data_controller(v, vp["law"], 0.1, flight)


@pytest.fixture(scope="module")
def f16():
    return f16_trim(750.0, 20_000.0, 0.25)


# ------------------------------------------------------------------------------ set-up
def test_the_e10_files_fly_the_7_5_2_rate_profile():
    """"a doublet command for the body-axis roll rate p and a step command and hold for the
    body-axis pitch rate q followed by a return to commanding q = 0 ... the pitch rate step
    command is given before the roll rate maneuver has been completed" (7.5.2; the amplitudes
    and times are this project's reading: the figures are lost)."""
    for name in ("e10_f16_sampled_data_T0p1", "e10_f16_continuous_zoh_T0p4"):
        rates = ("p", "q", "r")
        cmd = channel_commands(values_of(node_parameters(files_of(name), "reference"), channels_parameters(rates),
                                         "reference"), rates)
        traj = lambda t: np.array([cmd[c](t) for c in ("p", "q", "r")])  # noqa: E731
        amp_p, amp_q = E10_P_AMPLITUDE, 5.0 * DEG
        assert np.allclose(traj(0.5), 0.0)
        assert np.allclose(traj(2.0), [amp_p, 0.0, 0.0])          # doublet, first half
        assert np.allclose(traj(4.5), [-amp_p, amp_q, 0.0])       # q step starts before p ends
        assert np.allclose(traj(6.0), [0.0, amp_q, 0.0])          # q held
        assert np.allclose(traj(8.0), 0.0)                        # back to q = 0


def test_e10_e11_files_hold_the_dissertations_parameters(f16):
    e10 = node_parameters(files_of("e10_f16_sampled_data_T0p4"), "velocity_ndi")
    assert e10["sampled_data.vehicle"] == "f16" and e10["sampled_data.lmm"] == "ab2"
    assert e10["sampled_data.G"] == 10.0 and tuple(e10["sampled_data.gamma_theta"]) == (0.01, 1.0, 1.0)  # (7.53)
    e11 = node_parameters(files_of("e11_ghv_sampled_data_T0p01"), "velocity_ndi")
    assert e11["sampled_data.vehicle"] == "ghv" and e11["sampled_data.G"] == 1.0
    assert tuple(e11["sampled_data.gamma_theta"]) == (1.0, 1.0, 1.0)                               # (7.54)
    assert e11["sampled_data.K"] == 7.5 and e11["sampled_data.lambda0"] == 1.1                      # E1/E2 baseline
    # F-16 flight condition and inertia-estimate errors of 7.5.1
    model, trim = f16
    assert trim.x[0] == pytest.approx(750.0) and trim.x[11] == pytest.approx(20000.0) and model.xcg == 0.25
    ctrl = controller_of("e10_f16_sampled_data_T0p4")
    J, Jh = ctrl.adapter.assumed.model.inertia, ctrl.adapter.assumed.inertia_hat
    assert [Jh[k] - J[k] for k in ("Jxx", "Jyy", "Jzz", "Jxz")] == pytest.approx([10, 20, 20, 5])
    assert ctrl.law.lmm is ADAMS_BASHFORTH_2
    assert ctrl.law.n_theta == 3 * 2 + 1 + 3 * 2 + 16 * 2      # φ of 7.5.1


@pytest.mark.parametrize("field, value, match", [
    ("period_s", 0.0, "period_s"), ("period_s", 2.0, "period_s"),
    ("gamma_theta", (1.0, 0.0, 1.0), "gamma_theta"), ("law", "pid", "law"),
    ("vehicle", "x15", "vehicle"), ("lmm", "rk4", "rk4"), ("eps_bar", 1.0, "eps_bar"),
    ("reference_bandwidth_rad_s", -1.0, "reference_bandwidth"), ("throttle_trim", 1.5, "throttle"),
    ("command_limits_deg", (-0.1,), "command_limits_deg"), ("gamma_w", (), "gamma_w"),
    ("differential_limit_deg", 28.28, "differential_limit_deg needs vehicle 'ghv'"),
])
def test_config_validation_names_the_parameter(field, value, match):
    with pytest.raises(ValueError, match=match):
        dataclasses.replace(SampledDataVelocityNdiConfig(), **{field: value})


def test_a_bad_value_in_a_file_is_refused_in_one_line_naming_the_parameter(layers):
    for params, words in (({"sampled_data.eps_bar": 1.5}, "parameter 'sampled_data.eps_bar' of node 'velocity_ndi'"),
                          ({"sampled_data.lmm": "rk4"}, "allowed: euler, ab2, ab3"),
                          ({"sampled_data.command_limits_deg": [0.1, 0.2]}, "command_limits_deg must hold 1 or m = 3"),
                          ({"kv_diag": [1.0, 1.0, 1.0]}, "has no parameter(s) ['kv_diag']"),
                          ({"sampled_data.vehicle": "ghv"}, "needs the plant's 'vehicle' = 'ghv6dof'")):
        with pytest.raises(ValueError) as err:
            run(files_of("e10_f16_sampled_data_T0p1") + [str(write_layer(layers, {"velocity_ndi": params}))])
        assert words in str(err.value) and "\n" not in str(err.value), err.value


def test_component_interface(f16):
    model, trim = f16
    ctrl = controller_of("e10_f16_sampled_data_T0p1")
    assert ctrl.period_s == 0.1
    out = ctrl.step(0.0, trim.x, [0.0, 0.0, 0.0])
    assert out.surfaces_rad.shape == (3,) and out.throttle == pytest.approx(trim.u[0])
    for key in ("y_rad_s", "y_star_rad_s", "e_rad_s", "v", "theta_norm", "a_n", "u"):
        assert key in out.diagnostics
    # surfaces are in F16Model input order [elevator, aileron, rudder]; u is [δa, δe, δr]
    u = out.diagnostics["u"]
    assert np.allclose(out.surfaces_rad, [u[1], u[0], u[2]])
    # at trim with a zero command the inversion asks for about the trim elevator
    assert out.surfaces_rad[0] == pytest.approx(trim.u[1], abs=2.0 * DEG)
    with pytest.raises(ValueError, match="increase"):
        ctrl.step(0.0, trim.x, [0.0, 0.0, 0.0])


def test_command_limits_make_the_history_match_the_applied_input(f16):
    """A 5 rad/s roll rate asks for far more than the 21.5 deg aileron: the clipped command and
    the stored v_n satisfy (7.13) together, and φ_n carries that v_n (an extension: the text's
    law has no saturation handling)."""
    model, trim = f16
    ctrl = controller_of("e10_f16_sampled_data_T0p1")
    x = trim.x.copy()
    x[6] = 5.0
    out = ctrl.step(0.0, x, [0.0, 0.0, 0.0])
    u = out.diagnostics["u"]
    assert out.diagnostics["command_limited"] == 1.0
    assert abs(u[0]) == pytest.approx(21.5 * DEG)
    law = ctrl.law
    f_hat, g, _ = ctrl.adapter.law_inputs(x, 0.0)
    e = out.diagnostics["e_rad_s"]
    assert np.allclose(g @ u + f_hat, (law.G @ e + out.diagnostics["v"]) / (0.1 * law.lmm.beta[0]))
    assert np.allclose(law._phi_prev[:, :3], out.diagnostics["v"])
    assert np.allclose(law._hist["v"][0], out.diagnostics["v"])
    unlimited = controller_of("e10_f16_sampled_data_T0p1", command_limits_deg=())
    assert abs(unlimited.step(0.0, x, [0.0, 0.0, 0.0]).diagnostics["u"][0]) > 22.0 * DEG


def test_sample_and_hold_semantics(e10_runs):
    """One command per sample instant nT, computed from y(nT) and the command of nT; the
    reference-model output between the samples starts from the law's y*_n at each of them."""
    f = e10_runs[("sampled_data", 0.4)]
    cmd, diag = f.streams["control/surface_command"], f.streams["control/velocity_diagnostics"]
    assert np.allclose(cmd["t"], 0.4 * np.arange(len(cmd["t"]))) and cmd["t"][-1] == pytest.approx(14.8)
    rows = np.searchsorted(f.t, diag["t"])
    assert np.array_equal(f.t[rows], diag["t"])
    assert np.array_equal(diag["e"], f.y[rows] - diag["y_star"])
    assert np.allclose(f.error[rows], f.y[rows] - diag["y_star"], rtol=0, atol=1e-15)  # ym(nT) = y*_n
    ref = f.streams["reference/command"]
    k = np.searchsorted(ref["t"], diag["t"])
    assert np.array_equal(np.column_stack([ref["p"], ref["q"], ref["r"]])[k], diag["r"])


# ------------------------------------------------------------------------------ E10
@pytest.mark.parametrize("T", [0.1, 0.4])
def test_e10_sampled_data_law_tracks(e10_runs, T):
    f = e10_runs[("sampled_data", T)]
    assert f.diverged is None
    peak = f.peak()
    assert peak[0] < (0.35 if T == 0.1 else 1.0) * E10_P_AMPLITUDE      # 20 deg/s doublet
    assert np.all(peak[1:] < 3.0 * DEG)
    assert np.all(f.rms_after(9.0) < 1.0 * DEG)                         # settles after the manoeuvre
    assert np.max(np.abs(f.y[:, 0])) > 0.9 * E10_P_AMPLITUDE            # it did roll


def test_e10_sampled_data_degrades_with_the_longer_period(e10_runs):
    assert e10_runs[("sampled_data", 0.4)].ise()[0] > 5.0 * e10_runs[("sampled_data", 0.1)].ise()[0]


def test_e10_continuous_law_fine_at_0p1_unstable_at_0p4(e10_runs):
    fine = e10_runs[("continuous_zoh", 0.1)]
    assert fine.diverged is None and fine.peak()[0] < 0.35 * E10_P_AMPLITUDE
    assert np.all(fine.rms_after(9.0) < 1.0 * DEG)
    bad = e10_runs[("continuous_zoh", 0.4)]
    # diverged, or a growing lateral oscillation several times the command, still there long
    # after the last command change (7 s)
    assert bad.diverged or (bad.peak()[0] > 2.0 * E10_P_AMPLITUDE and bad.rms_after(9.0)[0] > 10.0 * DEG)
    assert np.sum(bad.ise()) > 20.0 * np.sum(e10_runs[("sampled_data", 0.4)].ise())


def test_e10_continuous_law_at_0p4_is_stable_with_a_lower_gain(layers):
    """Deviation from the text ("no set of gains was found for which the system did not
    diverge" at 2.5 Hz): with this F-16 model and reference model the continuous law with
    ZOH is unstable at T = 0.4 s for K = 7.5·I3 (and above) but stable for K = 5·I3."""
    f = fly("e10_f16_continuous_zoh_T0p4", layers, velocity_ndi={"sampled_data.K": 5.0},
            plant={"duration_s": 15.0})
    assert f.diverged is None and f.t[-1] == pytest.approx(15.0)
    assert f.peak()[0] < 0.35 * E10_P_AMPLITUDE


# ------------------------------------------------------------------------------ E11
SEED0 = {"velocity_ndi": {"assumed.uncertainty_seed": 0}}


def test_e11_sampled_data_tracks_at_0p01_and_rejects_model_error_better(layers):
    sd = fly("e11_ghv_sampled_data_T0p01", layers, **SEED0)
    ct = fly("e11_ghv_continuous_zoh_T0p01", layers, **SEED0)
    assert sd.diverged is None and ct.diverged is None
    assert sd.peak()[0] < 0.2 * E11_P_AMPLITUDE
    assert np.all(sd.peak()[1:] < 0.5 * DEG)
    assert np.all(sd.rms_after(8.0) < 0.05 * DEG)
    # the perturbed assumed model (Table 5.1) biases the pitch moment at trim: the one-step-ahead
    # law corrects it within samples, the continuous law's slow adaptation not
    assert sd.ise()[1] < 0.1 * ct.ise()[1]
    # the GHV (c.g. at the moment reference: statically stable) stays near its flight condition
    assert np.max(np.abs(sd.alpha - sd.alpha[0])) < 2.0 * DEG
    assert np.max(np.abs(sd.airspeed - sd.airspeed[0])) < 10.0


def test_e11_largest_stable_period_sweep(layers):
    """Section 7.6's sweep T = 0.05, 0.1, 0.15 s, extended to 0.2 and 0.5 s (assumed-model seed 0,
    measured): every T up to 0.2 s is stable; at 0.5 s the loop does not diverge within 10 s but
    keeps a roll-error oscillation after the last command and α leaves its trim by over 4 deg.
    The continuous law with ZOH fails earlier: stable at 0.1 s, not at 0.15 s."""
    runs = {T: fly("e11_ghv_sampled_data_T0p1", layers, **SEED0, **rate_layer(T)) for T in (0.05, 0.1, 0.15, 0.2, 0.5)}
    assert [is_stable(f) for f in runs.values()] == [True, True, True, True, False]
    slow = runs[0.5]
    assert slow.diverged is None
    assert slow.rms_after(8.0)[0] > 2.0 * 0.5 * DEG
    assert np.max(np.abs(slow.alpha - slow.alpha[0])) > 4.0 * DEG
    sums = [float(np.sum(runs[T].ise())) for T in (0.05, 0.1, 0.15, 0.2)]
    assert sums[0] < sums[1] < sums[2] < sums[3]                 # more oscillation as T grows
    ct = {T: fly("e11_ghv_continuous_zoh_T0p1", layers, **SEED0, **rate_layer(T)) for T in (0.1, 0.15)}
    assert is_stable(ct[0.1]) and not is_stable(ct[0.15])        # the continuous law fails earlier
    assert ct[0.15].peak()[0] > 5.0 * DEG


def test_e11_command_limits_keep_the_law_from_winding_up(layers):
    """Uncertainty draw 1 (the files' seed) biases the pitch moment so much that the law
    saturates the surfaces at 0.01 s: as printed (no limits) it winds up and stops tracking;
    with the clipped command fed back into its history (``sampled_data.command_limits_deg``) it
    stays bounded (it keeps touching the limits: roll chatter after 8 s, a weakness stated in
    docs/results.md). The clip includes the ruddervator differential limit (28.28 deg, where
    the truth's equivalent rudder is held); without it the law still tracks. An extension of
    the text, measured here."""
    printed = fly("e11_ghv_sampled_data_T0p01", layers, velocity_ndi={
        "sampled_data.command_limits_deg": [], "sampled_data.differential_limit_deg": math.nan},
        plant={"duration_s": 6.0})
    assert printed.diverged or printed.peak()[0] > 10.0 * DEG
    limited = fly("e11_ghv_sampled_data_T0p01")
    assert limited.diverged is None
    assert limited.streams["control/velocity_diagnostics"]["command_limited"].sum() > 0
    assert np.all(limited.peak() < 5.0 * DEG)
    assert np.all(limited.rms_after(8.0) < 1.5 * DEG)
    assert np.max(np.abs(limited.alpha - limited.alpha[0])) < 2.0 * DEG
    u = limited.streams["control/surface_command"]["deflection"]
    assert np.abs(u[:, 2] - u[:, 3]).max() <= 28.28 * DEG + 1e-12
    no_diff = fly("e11_ghv_sampled_data_T0p01", layers, velocity_ndi={"sampled_data.differential_limit_deg": math.nan})
    assert no_diff.diverged is None and np.all(no_diff.peak() < 5.0 * DEG)
    for seed in (2, 3):
        f = fly("e11_ghv_sampled_data_T0p01", layers, velocity_ndi={"assumed.uncertainty_seed": seed})
        assert f.diverged is None and np.all(f.peak() < 1.0 * DEG), seed


def test_e11_sampled_law_with_the_25hz_rate_limited_actuators_does_not_track(layers):
    """Documented limitation: the law as specified has no actuator model and no saturation
    handling. Behind the section 1.4.1 actuators (25 Hz, 100 deg/s) at 0.01 s it does not track:
    the surfaces sit at their limits in most samples and the roll-rate error is a multiple of
    the 5 deg/s command (measured)."""
    f = fly("e11_ghv_sampled_data_T0p01", layers, **SEED0, plant={"actuators": "dissertation", "duration_s": 6.0})
    assert not is_stable(f, settle_from_s=5.0)
    if f.diverged is None:
        assert f.streams["control/velocity_diagnostics"]["command_limited"].mean() > 0.9
        assert f.peak()[0] > 2.0 * E11_P_AMPLITUDE


def test_reference_model_output_is_refused_with_mismatched_samples():
    with pytest.raises(ValueError, match="t_samples"):
        reference_model_output([0.0], [0.0, 0.1], np.zeros((1, 3)), np.zeros((2, 3)), 2.5)
    with pytest.raises(ValueError, match="before the first sample"):
        reference_model_output([-0.1], [0.0], np.zeros((1, 3)), np.zeros((1, 3)), 2.5)


def test_runs_are_deterministic(e10_runs, layers):
    again = fly("e10_f16_sampled_data_T0p4", layers, plant={"duration_s": 15.0})
    first = e10_runs[("sampled_data", 0.4)]
    assert np.array_equal(again.streams["truth/state"]["x"], first.streams["truth/state"]["x"])
    assert np.array_equal(again.streams["control/surface_command"]["deflection"],
                          first.streams["control/surface_command"]["deflection"])
