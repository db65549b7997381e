"""The experiment files of config/experiments run in process (`ghv sim`) and show their point."""

import numpy as np
import pytest

from conftest import REPO
from ghv_ros.sim.runner import run

BASE = str(REPO / "config/default.yaml")


def alpha_range_deg(name):
    res = run([BASE, str(REPO / "config/experiments" / f"{name}.yaml")])
    a = np.degrees(res.streams["truth/state"]["x"][:, 5])
    return a.min(), a.max()


def test_e2_e3_alpha10_constraint_laws_stay_in_the_box_where_tracking_leaves_it():
    lo_track, hi_track = alpha_range_deg("e02_tracking_alpha10")
    lo_smsc, _ = alpha_range_deg("e02_smsc_alpha10")
    lo_bfsc, hi_bfsc = alpha_range_deg("e03_bfsc_alpha10")
    assert lo_track < -4.5          # the unconstrained law leaves [-4.5, 13.5] deg
    assert lo_bfsc >= -4.5 and hi_bfsc <= 13.5
    assert lo_smsc > lo_track and lo_smsc > -4.5 - 2 * 0.05  # SMSC: within 2 eps_th of the box
    assert hi_track > 11.0 and hi_bfsc > 11.0  # the +10 deg half is flown (it is inside the box)


def test_unknown_component_parameter_in_an_experiment_file_is_refused(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("position_ndi:\n  ros__parameters:\n    k_diagonal: [1.0, 2.0]\n")
    with pytest.raises(ValueError, match="k_diagonal"):
        run([BASE, str(bad)])


def _inlet(name):
    res = run([BASE, str(REPO / "config/experiments" / f"{name}.yaml")])
    s = res.streams["inlet/status"]
    return s["t"], s["unstarted"].astype(bool), res


def test_e4_prevention_never_unstarts_and_recovery_unstarts_then_restarts():
    t, u, _ = _inlet("e04_bfsc_unstart_prevention")
    assert not u.any()
    t, u, res = _inlet("e04_bfsc_unstart_recovery")
    edges = np.flatnonzero(np.diff(u.astype(int)))
    assert len(edges) == 2 and u[edges[0] + 1] and not u[edges[1] + 1]  # one unstart, one restart
    t_unstart, t_restart = t[edges[0] + 1], t[edges[1] + 1]
    assert 10.8 <= t_unstart < 12.0 and 0.1 < t_restart - t_unstart < 3.0
    a = np.degrees(res.streams["truth/state"]["x"][:, 5])
    tt = res.streams["truth/state"]["t"]
    assert np.all(np.abs(np.diff(a[tt > t_restart + 2.0])) < 0.1)  # settled: tracking again


def test_disturbance_pulse_text_is_parsed_or_refused_with_the_format():
    from ghv_ros.models.disturbances import parse_pulses

    f, m = parse_pulses("z force 17 1 1250; y moment 1 2 -3")(17.5)
    assert f.tolist() == [0.0, 0.0, 1250.0] and m.tolist() == [0.0, 0.0, 0.0]
    with pytest.raises(ValueError, match="axis kind start_s"):
        parse_pulses("z force 17 1")
    with pytest.raises(ValueError, match="axis"):
        parse_pulses("w force 17 1 2")
