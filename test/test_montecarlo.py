"""Monte Carlo engine (ghv_ros/sim/montecarlo.py) and the E6/E8 study definitions."""

import csv
import math
from collections import Counter

import numpy as np
import pytest

from ghv_ros.sim.montecarlo import format_tables, load_results, plan
from ghv_ros.sim.montecarlo_studies import E6, E8, GRID, study


def test_e6_and_e8_are_the_dissertations_grids():
    assert GRID == (-0.25, -0.125, 0.0, 0.125, 0.25)
    assert (E6.episodes_per_cell, E6.tf_s, E6.n_episodes) == (30, 40.0, 750)
    assert (E8.episodes_per_cell, E8.tf_s, E8.n_episodes) == (60, 40.0, 1500)
    assert (E6.rows.name, E6.cols.name, E8.rows.name, E8.cols.name) == \
        ("delta_mq", "delta_L1", "delta_Y1", "delta_L1")
    assert [m.key for m in E8.metrics] == ["ise_alpha_tilde", "ise_beta_tilde", "ise_e_phi",
                                           "ise_e_theta", "ise_e_psi", "ise_e_p", "ise_e_q", "ise_e_r"]


def test_plan_draws_within_the_stated_ranges_with_common_random_numbers():
    specs = plan(E6, seed=7)
    assert len(specs) == 750
    by_k = {}
    for s in specs:
        p = s.params
        assert 1.0 <= p["amplitude_deg"] <= 6.0 and 50.0 <= p["var_vt_fps2"] <= 100.0
        assert 0.01 <= p["var_rate_dps2"] <= 0.25 and p["tf_s"] == 40.0
        assert p["delta_mq"] == GRID[s.row] and p["delta_L1"] == GRID[s.col]
        draws = {k: v for k, v in p.items() if k not in ("delta_mq", "delta_L1")}
        # episode k is the same doublet, noise variances and seed in every cell
        assert by_k.setdefault(s.k, draws) == draws
    assert len({d["seed"] for d in by_k.values()}) == 30
    assert len({round(d["amplitude_deg"], 9) for d in by_k.values()}) == 30
    # the same seed plans the same study; another seed another one
    assert [s.params for s in plan(E6, seed=7)] == [s.params for s in specs]
    assert plan(E6, seed=8)[0].params["amplitude_deg"] != specs[0].params["amplitude_deg"]


def test_e8_splits_its_60_episodes_evenly_over_roll_pitch_yaw():
    specs = [s for s in plan(E8, seed=1) if (s.row, s.col) == (0, 0)]
    axes = Counter(s.params["axis"] for s in specs)
    assert axes == {"phi": 20, "theta": 20, "psi": 20}
    for s in specs:
        hi = 3.0 if s.params["axis"] == "psi" else 6.0
        assert 1.0 <= s.params["amplitude_deg"] <= hi
        assert 0.01 <= s.params["var_rate_dps2"] <= 0.25


def test_ramped_doublet_reversal_sets_the_slope_of_the_sign_change():
    from ghv_ros.scenarios.profiles import RampedDoublet

    old = RampedDoublet(2.0, start=5.0, width=10.0, ramp=2.0)        # reversal = ramp
    even = RampedDoublet(2.0, start=5.0, width=10.0, ramp=2.0, reversal=4.0)
    assert [c[0] for c in old.corners()] == [5.0, 7.0, 14.0, 16.0, 23.0, 25.0]
    assert [c[0] for c in even.corners()] == [5.0, 7.0, 13.0, 17.0, 23.0, 25.0]
    for d in (old, even):
        assert d(6.0) == 1.0 and d(10.0) == 2.0 and d(15.0) == 0.0 and d(20.0) == -2.0
        assert d(24.0) == -1.0 and d(4.0) == 0.0 and d(26.0) == 0.0
    # slopes: the former reversal 2A/ramp, the even one A/ramp like the entry and the exit
    assert math.isclose(old(14.5) - old(15.5), 2.0) and math.isclose(even(14.5) - even(15.5), 1.0)
    with pytest.raises(ValueError, match="reversal"):
        RampedDoublet(2.0, width=10.0, ramp=2.0, reversal=0.0)


def test_e8_yaw_draw_that_diverged_with_the_steep_reversal_flies():
    """Episode 8 of the E8 study (seed 1; ψ doublet of 2.84 deg), the centre cell: with the
    former doublet (the +A → −A reversal over 2 s: ψ̇*d steps by A per second, the law asks
    15·A deg/s² of yaw acceleration) a roll limit cycle starts at the reversal (14 s) and the
    loop diverges at 24.8 s (21.7-29.0 s over the 25 cells, as draws 11, 14, 41); with
    the reversal over 4 s (E8's default, every edge the slope A/ramp) it flies."""
    from ghv_ros.sim.montecarlo_episodes import run_e8_episode

    spec = next(s for s in plan(E8, seed=1) if (s.row, s.col, s.k) == (2, 2, 8))
    p = dict(spec.params)
    assert p["axis"] == "psi" and math.isclose(p["amplitude_deg"], 2.8378, abs_tol=1e-4)
    new = run_e8_episode(dict(p))
    assert not new["diverged"]
    assert new["ise_psi"] < 0.05 and new["ise_phi"] < 1.0 and new["ise_p"] < 20.0
    former = run_e8_episode(dict(p, doublet_reversal_s=2.0))
    assert former["diverged"] and 22.0 < former["diverged_at_s"] < 26.0


def test_reduced_study_and_bad_names():
    s = study("e6", episodes=2, tf_s=3.0, rows=(0.0,), cols=(-0.25, 0.25), estimator="enkf")
    assert s.n_episodes == 4 and s.fixed["estimator"] == "enkf" and s.cols.values == (-0.25, 0.25)
    with pytest.raises(ValueError, match="e7"):
        study("e7")
    with pytest.raises(ValueError, match="estimator"):
        study("e6", estimator="kalman")


def test_tables_average_per_cell_and_mark_failed_episodes(tmp_path):
    s = study("e6", episodes=3, rows=(0.0, 0.25), cols=(0.0,))
    path = tmp_path / "r.csv"
    rows = []
    for i in range(2):
        for k in range(3):
            ok = not (i == 1 and k == 2)
            rows.append({"row": i, "col": 0, "k": k, "delta_mq": s.rows.values[i], "delta_L1": 0.0,
                         "ise_alpha_tilde": (i + 1) * (k + 1) if ok else "",
                         "ise_e_theta": 1.0, "ise_e_q": 2.0, "ise_e_q_meas": 3.0,
                         "status": "ok" if ok else "error",
                         "message": "" if ok else "DivergedError: test", "wall_s": 0.1})
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    res = load_results(s, path)
    assert res["ise_alpha_tilde"][0, 0] == pytest.approx((1 + 2 + 3) / 3)     # (4.139)
    assert res["ise_alpha_tilde"][1, 0] == pytest.approx((2 + 4) / 2)         # failure left out
    assert res["n_error"].tolist() == [[0], [1]] and res["n_ok"].tolist() == [[3], [2]]
    text = format_tables(s, path)
    assert "ΔL1 = +0" in text and "Δmq = +0.25" in text
    assert "3.00*" in text and "1 failed" in text
    assert not math.isnan(res["ise_e_q"][1, 0])
    assert np.all(res["ise_e_q"] == 2.0)


def test_e6_study_runs_real_episodes_resumes_and_gives_the_same_numbers_on_dask(tmp_path):
    """A reduced E6 (1 x 2 cells, 2 episodes of 6 s) through `ghv montecarlo`: the real
    observer-based closed loop per episode, on the local pool; the file cut after two rows is
    resumed by the same command; the same study on a Dask LocalCluster gives the same values."""
    import subprocess
    import sys

    base = [sys.executable, "-P", "-m", "ghv_ros.cli.main", "montecarlo", "e6", "--episodes", "2",
            "--tf", "6", "--rows=0", "--cols=-0.25,0.25", "--seed", "3", "--workers", "2"]
    local = tmp_path / "local.csv"
    r = subprocess.run(base + ["--out", str(local)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "ΔL1 = -0.25" in r.stdout and "4 of 4 done" in r.stdout, r.stdout
    rows = list(csv.DictReader(open(local)))
    assert len(rows) == 4 and all(x["status"] == "ok" for x in rows), rows
    assert all(float(x["ise_alpha_tilde"]) > 0.0 for x in rows)
    # common random numbers: episode k is the same doublet in both cells, yet the parameter
    # error changes the result
    by = {(x["col"], x["k"]): float(x["ise_alpha_tilde"]) for x in rows}
    assert by[("0", "0")] != by[("1", "0")]
    # stop after two episodes (cut the file), resume
    lines = open(local).read().splitlines()
    open(local, "w").write("\n".join(lines[:3]) + "\n")
    r = subprocess.run(base + ["--out", str(local)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0 and "resuming" in r.stderr and "2 of 4 episodes already done" in r.stderr
    resumed = {(x["col"], x["k"]): float(x["ise_alpha_tilde"]) for x in csv.DictReader(open(local))}
    assert resumed == by
    # Dask distributed, a LocalCluster of 2 worker processes
    dask_csv = tmp_path / "dask.csv"
    r = subprocess.run(base + ["--out", str(dask_csv), "--engine", "dask"], capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr[-3000:]
    on_dask = {(x["col"], x["k"]): float(x["ise_alpha_tilde"]) for x in csv.DictReader(open(dask_csv))}
    assert on_dask == by
    # a different definition on the same file is refused
    r = subprocess.run(base + ["--out", str(local), "--tf", "7"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "another study definition" in r.stderr
