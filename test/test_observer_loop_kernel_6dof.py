"""The compiled E7 observer loop (ghv_ros/sim/observer_loop_kernel_6dof.py) against the
component loop it repeats (ghv_ros/sim/observer_loops.simulate): the same numbers, bit for bit.

Short episodes (the doublet starts at 0.5 s) of different axes, cells and loop options; full
40 s episodes (three axes and cells, and two diverging episodes of the E8 campaign, cell
ΔL1 = ΔY1 = −0.25) were compared the same way while writing the kernel: equal, bit for bit."""

import math

import numpy as np
import pytest

from ghv_ros.estimation.observer_gains import d2_gains
from ghv_ros.sim import observer_loop_kernel_6dof as kernel
from ghv_ros.sim.montecarlo_episodes import E8_METRICS, run_e8_episode
from ghv_ros.sim.observer_loops import LoopParams, run_loop

from observer_based_loops import plain_python_episode

SHORT = {"doublet_start_s": 0.5, "doublet_width_s": 2.0, "tf_s": 5.0}
KEYS = E8_METRICS + ("alpha_rms", "diverged", "diverged_at_s")


def _same(a, b):
    return a == b or (isinstance(a, float) and math.isnan(a) and math.isnan(b))


@pytest.mark.parametrize("params", [
    {"seed": 21, "axis": "phi", "delta_L1": -0.25, "delta_Y1": 0.25},
    {"seed": 22, "axis": "theta", "delta_L1": 0.125, "delta_Y1": -0.125, "estimator_nu": "nu1"},
    {"seed": 23, "axis": "psi", "delta_Y1": 0.25, "law_rates": "measured",
     "doublet_ramp_s": 0.0},
], ids=["phi", "theta-nu1", "psi-measured-rates-step"])
def test_fast_episode_equals_the_component_loop_bit_for_bit(params):
    p = dict(SHORT, **params)
    ref = run_e8_episode(dict(p), fast=False)
    fast = run_e8_episode(dict(p), fast=True)
    assert not ref["diverged"]
    assert {k: fast[k] for k in KEYS} == {k: ref[k] for k in KEYS}
    axis = params["axis"]
    assert ref["ise_alpha"] > 0.0 and ref["ise_beta"] > 0.0 and ref[f"ise_{axis}"] > 0.0


def _loop(**kw):
    d = dict(experiment="E7", case="doublet", estimator="observer", plant="six_dof",
             model_seed=None, cm_delta_bar_rule="20_percent_of_trim", amplitude_deg=4.0,
             sigma_vt_fps=9.0, sigma_rate_dps=0.4, sensor_seed=21, tf_s=2.0,
             doublet_start_s=0.5, doublet_width_s=1.0, doublet_ramp_s=1.0, doublet_axis="phi",
             assumed_scale={"CL1": 0.875, "CY1": 1.25})
    d.update(kw)
    return LoopParams.from_dict(d)


def test_error_signals_equal_the_reference_rows_sample_by_sample():
    """α̂ − α, β̂ − β, eΦ, er and the law's er of every sample, against LoopResult's rows."""
    p = _loop(model_seed=2, doublet_axis="theta")   # a Table 5.1 draw on top of the scaling
    r = run_loop(p)
    sig, T, div = kernel.run_signals(p)
    assert div is None and sig.shape == (11, r.t.size) and T == r.component.period_s
    rows = r.rows
    np.testing.assert_array_equal(sig[0], rows["x_hat"][:, 5] - rows["x"][:, 5])
    np.testing.assert_array_equal(sig[1], rows["x_hat"][:, 4] - rows["x"][:, 4])
    for j in range(3):
        np.testing.assert_array_equal(sig[2 + j], rows["err_ref"][:, j])
        np.testing.assert_array_equal(sig[5 + j], rows["rate_err"][:, j])
        np.testing.assert_array_equal(sig[8 + j], rows["rate_err_meas"][:, j])
    m = r.metrics()
    assert {k: m[k] for k in kernel.SUMMARY_KEYS} == kernel.run_summary(p)


def test_a_diverging_loop_stops_at_the_same_sample():
    """Observer gains of the wrong sign: the loop leaves its range early, in both."""
    p = _loop(observer_gains=(-d2_gains()).tolist(), tf_s=2.0)
    m = run_loop(p).metrics()
    f = kernel.run_summary(p)
    assert m["diverged"] and 0.0 < m["diverged_at_s"] < 2.0
    assert all(_same(f[k], m[k]) for k in kernel.SUMMARY_KEYS), (f, m)


def test_what_the_kernel_does_not_fly_runs_the_reference():
    assert kernel.unsupported_reason(_loop()) is None
    for kw, word in (({"estimator": "enkf"}, "estimator"), ({"case": "case1"}, "case"),
                     ({"component": {"k_phi": (4.0,) * 3}}, "component")):
        assert word in kernel.unsupported_reason(_loop(**kw))
    assert "experiment" in kernel.unsupported_reason(LoopParams(experiment="E5"))
    with pytest.raises(ValueError, match="estimator"):
        run_e8_episode(dict(SHORT, seed=1, axis="phi", estimator="enkf", tf_s=0.1), fast=True)
    with pytest.raises(ValueError, match="estimator"):
        kernel.run_summary(_loop(estimator="enkf"))


def test_plain_python_kernel_gives_the_same_numbers():
    """GHV_ROS_NO_NUMBA=1: the kernel runs as Python, still equal to the component loop."""
    fast, ref = plain_python_episode("run_e8_episode", {'seed': 5, 'axis': 'phi', 'delta_L1': 0.25, 'tf_s': 0.4, 'doublet_start_s': 0.05, 'doublet_width_s': 0.2, 'doublet_ramp_s': 0.1},
                                     ('ise_alpha', 'ise_beta', 'ise_phi', 'ise_p', 'ise_p_meas', 'alpha_rms'))
    assert fast == ref and ref[0] > 0.0
