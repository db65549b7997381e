"""The compiled E5 observer loop (ghv_ros/sim/observer_loop_kernel.py) against the component
loop it repeats (ghv_ros/sim/observer_loops.simulate): the same numbers, bit for bit.

Short episodes (the doublet starts at 0.5 s) of different cells and loop options; the full
40 s episodes were compared the same way while writing the kernel (equal, bit for bit, for
three cells)."""

import math

import numpy as np
import pytest

from ghv_ros.sim import observer_loop_kernel as kernel
from ghv_ros.sim.montecarlo_episodes import E6_METRICS, run_e6_episode
from ghv_ros.sim.observer_loops import LoopParams, run_loop

from observer_based_loops import plain_python_episode

SHORT = {"doublet_start_s": 0.5, "doublet_width_s": 2.0, "tf_s": 5.0}
KEYS = E6_METRICS + ("alpha_rms", "diverged", "diverged_at_s")
D1 = np.array([[15.0, 0.01, 0.0], [1e-4, 20.0, 1.0], [0.001, 0.5, 0.75], [5e-5, 0.1, 10.0]])


def _same(a, b):
    return a == b or (isinstance(a, float) and math.isnan(a) and math.isnan(b))


@pytest.mark.parametrize("params", [
    {"seed": 11, "delta_L1": -0.25, "delta_mq": 0.25},
    {"seed": 12, "delta_L1": 0.125, "delta_mq": -0.125, "estimator_nu": "nu1"},
    {"seed": 13, "delta_L1": 0.25, "law_rates": "measured", "estimator_nu": False,
     "doublet_ramp_s": 0.0},
], ids=["ramped", "nu1", "measured-rates-step"])
def test_fast_episode_equals_the_component_loop_bit_for_bit(params):
    p = dict(SHORT, **params)
    ref = run_e6_episode(dict(p), fast=False)
    fast = run_e6_episode(dict(p), fast=True)
    assert not ref["diverged"]
    assert {k: fast[k] for k in KEYS} == {k: ref[k] for k in KEYS}
    assert ref["ise_alpha"] > 0.0 and ref["ise_theta"] > 0.0


def _loop(**kw):
    d = dict(experiment="E5", case="doublet", estimator="observer", plant="six_dof",
             model_seed=None, amplitude_deg=4.0, sigma_vt_fps=9.0, sigma_rate_dps=0.4,
             sensor_seed=21, tf_s=3.0, doublet_start_s=0.5, doublet_width_s=1.0,
             doublet_ramp_s=1.0, assumed_scale={"CL1": 0.875, "Cmq": 1.25})
    d.update(kw)
    return LoopParams.from_dict(d)


def test_error_signals_equal_the_reference_rows_sample_by_sample():
    """α̂ − α, eθ, eq and the law's eq of every sample, against LoopResult's rows."""
    p = _loop(model_seed=2)                  # a Table 4.1 draw on top of the scaling
    r = run_loop(p)
    sig, T, div = kernel.run_signals(p)
    assert div is None and sig.shape == (4, r.t.size) and T == r.component.period_s
    rows = r.rows
    np.testing.assert_array_equal(sig[0], rows["x_hat"][:, 5] - rows["x"][:, 5])
    np.testing.assert_array_equal(sig[1], rows["err_ref"][:, 0])
    np.testing.assert_array_equal(sig[2], rows["rate_err"][:, 0])
    np.testing.assert_array_equal(sig[3], rows["rate_err_meas"][:, 0])
    m = r.metrics()
    assert {k: m[k] for k in kernel.SUMMARY_KEYS} == kernel.run_summary(p)


def test_a_diverging_loop_stops_at_the_same_sample():
    """Observer gains of the wrong sign: α̂ leaves ±45 deg at 0.43 s (measured), in both."""
    p = _loop(observer_gains=(-D1).tolist(), tf_s=2.0)
    r = run_loop(p)
    m = r.metrics()
    f = kernel.run_summary(p)
    assert m["diverged"] and 0.0 < m["diverged_at_s"] < 2.0
    assert all(_same(f[k], m[k]) for k in kernel.SUMMARY_KEYS), (f, m)


def test_what_the_kernel_does_not_fly_runs_the_reference():
    assert kernel.unsupported_reason(_loop()) is None
    for kw, word in (({"estimator": "enkf"}, "estimator"), ({"plant": "longitudinal"}, "plant"),
                     ({"case": "ramp"}, "case"), ({"component": {"k_q": 10.0}}, "component")):
        assert word in kernel.unsupported_reason(_loop(**kw))
    assert "experiment" in kernel.unsupported_reason(LoopParams(experiment="E7"))
    with pytest.raises(ValueError, match="estimator"):
        run_e6_episode(dict(SHORT, seed=1, estimator="enkf", tf_s=0.1), fast=True)
    with pytest.raises(ValueError, match="estimator"):
        kernel.run_summary(_loop(estimator="enkf"))


def test_plain_python_kernel_gives_the_same_numbers():
    """GHV_ROS_NO_NUMBA=1: the kernel runs as Python, still equal to the component loop."""
    fast, ref = plain_python_episode("run_e6_episode", {'seed': 5, 'delta_L1': 0.25, 'tf_s': 0.6, 'doublet_start_s': 0.1, 'doublet_width_s': 0.25, 'doublet_ramp_s': 0.2},
                                     ('ise_alpha', 'ise_theta', 'ise_q', 'ise_q_meas', 'alpha_rms'))
    assert fast == ref and ref[0] > 0.0
