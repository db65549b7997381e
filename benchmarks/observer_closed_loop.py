"""Closed-loop table of the observer-based NDI experiments with the real estimators.

Usage:
    python benchmarks/observer_closed_loop.py [--only E5,E7,E9] [--episodes N] [--no-extra]

For every case of E5 (section 4.6), E7 (5.6) and E9 (6.3) with the nonlinear observer and
the EnKF (and the truth baseline) it prints: α̂ and β̂ error (α̂ − α, β̂ − β) RMS / peak /
RMS over the last quarter / RMS over the settled samples (deg), the tracking RMS of the
commanded axes (deg), the EnKF's mean NEES over its state and over the aero angles with
their expected values, the divergence time if any, and the wall time of the run. The extra
rows show the reasons behind the defaults (printed EnKF Qf, printed ΔC̄m,δ, ν not passed,
the 6 s roll ramp and γ = 1e-3 in case 2, the printed rate entries of Qf in E7 at high
noise, E5 with the E7 high-noise rate entries). "E9 beta 6 lim+hold 8s" is the 6 deg β
doublet with 8 s halves and the E9 position-level options (β̇ limit 2 deg/s, roll hold
kφ = 1 1/s) of ``config/experiments/e09_observer_beta6.yaml``. The
law is fed the estimator's rate estimate (observer and EnKF, ``law_rates="auto"``, a
deviation); "meas. rates" rows feed it the measured rates as the text does. With
``--episodes N`` it also times N episodes each of ``run_e6_episode`` (the compiled loop of
``ghv_ros.sim.observer_loop_kernel``, then the component loop with ``fast=False``, and checks
they are equal) and likewise ``run_e8_episode`` (the compiled loop of
``ghv_ros.sim.observer_loop_kernel_6dof``, then ``fast=False``) (seconds per 40 s episode).
All runs are seeded: the same command prints the same numbers.
"""

from __future__ import annotations

import argparse
import math
import pathlib
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ghv_ros.estimation.enkf import experiment_noise  # noqa: E402
from ghv_ros.sim.montecarlo_episodes import run_e6_episode, run_e8_episode  # noqa: E402
from ghv_ros.sim.observer_loops import models_at_trim, run_loop  # noqa: E402

EST = ("observer", "enkf")


def main_cases():
    rows = []
    for noise in ("low", "high"):
        rows.append(("E5 ramp", dict(experiment="E5", estimator="truth", noise=noise)))
        for est in EST:
            rows.append(("E5 ramp", dict(experiment="E5", estimator=est, noise=noise)))
            if noise == "high":
                rows.append(("E5 ramp meas. rates", dict(experiment="E5", estimator=est,
                                                         noise=noise, law_rates="measured")))
    for case in ("case1", "case2"):
        for noise in ("low", "high"):
            rows.append((f"E7 {case}", dict(experiment="E7", case=case, estimator="truth",
                                            noise=noise)))
            for est in EST:
                rows.append((f"E7 {case}", dict(experiment="E7", case=case, estimator=est,
                                                noise=noise)))
                if noise == "high":
                    rows.append((f"E7 {case} meas. rates", dict(
                        experiment="E7", case=case, estimator=est, noise=noise,
                        law_rates="measured")))
    for which, amp, about in (("alpha", 3.0, "trim"), ("beta", 3.0, "trim"),
                              ("alpha", 6.0, "zero"), ("beta", 6.0, "trim")):
        for est in ("truth",) + EST:
            rows.append((f"E9 {which} {amp:.0f}deg/{about}", dict(
                experiment="E9", case=which, amplitude_deg=amp, doublet_about=about,
                estimator=est, noise="e9")))
    for est in ("truth",) + EST:   # the 6 deg β doublet as e09_observer_beta6.yaml flies it
        rows.append(("E9 beta 6 lim+hold 8s", dict(
            experiment="E9", case="beta", amplitude_deg=6.0, e9_doublet_width_s=8.0,
            beta_rate_limit_dps=2.0, roll_hold_gain=1.0, tf_s=20.0, estimator=est, noise="e9")))
    return rows


def extra_cases():
    rows = []
    for noise in ("low", "high"):
        rows.append(("E5 ramp Qf printed", dict(experiment="E5", estimator="enkf", noise=noise,
                                                enkf_qf_variant="printed")))
    for est in ("truth",) + EST:
        rows.append(("E5 ramp dCm,d 0.018", dict(experiment="E5", estimator=est,
                                                 cm_delta_bar_rule="table")))
    rows.append(("E5 ramp obs no nu", dict(experiment="E5", estimator="observer",
                                           estimator_nu=False)))
    rows.append(("E7 case1 Qf printed", dict(experiment="E7", estimator="enkf",
                                             enkf_qf_variant="printed")))
    for case in ("case1", "case2"):  # (5.145) as printed: rate entries 4 (deg/s)² at high noise
        rows.append((f"E7 {case} Qf printed", dict(experiment="E7", case=case, estimator="enkf",
                                                   noise="high", enkf_qf_variant="printed")))
    rows.append(("E5 ramp Qf,r 0.02", dict(experiment="E5", estimator="enkf", noise="high",
                                           enkf_qf=_qf_with_rate_entries("E5", 0.02))))
    rows.append(("E9 alpha 3 Qf printed", dict(experiment="E9", case="alpha", estimator="enkf",
                                               noise="e9", enkf_qf_variant="printed")))
    rows.append(("E7 case2 ramp 6 s", dict(experiment="E7", case="case2", roll_ramp_s=6.0,
                                           estimator="truth")))
    rows.append(("E7 case2 gamma 1e-3", dict(experiment="E7", case="case2", gamma_tv=1e-3,
                                             estimator="observer", noise="high",
                                             law_rates="estimated")))
    return rows


def _qf_with_rate_entries(experiment, rate_dps2):
    """The 'consistent' Qf of ``experiment`` with its rate entries set to ``rate_dps2``
    (deg/s)² per sample, as a diagonal override (E5 with the E7 high-noise rate entries)."""
    qf, _ = experiment_noise(experiment, "low", qf_variant="consistent")
    rates = [3] if experiment == "E5" else [6, 7, 8]
    qf[rates] = rate_dps2 * (math.pi / 180.0) ** 2
    return tuple(float(v) for v in qf)


def fmt(v, w=6, p=3):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return " " * (w - 1) + "-"
    return f"{v:{w}.{p}f}"


def track_rms(m):
    if m["experiment"] == "E5":
        return f"th {fmt(m.get('theta_rms'))}"
    if m["experiment"] == "E7":
        return f"ph {fmt(m.get('phi_rms'))} th {fmt(m.get('theta_rms'))}"
    return f"a {fmt(m.get('alpha_track_rms'))} b {fmt(m.get('beta_track_rms'))}"


def print_row(label, p, m, wall):
    nees = ""
    if "nees_mean" in m:
        nees = (f"{m['nees_mean']:7.2f}/{m['nees_dim']} {m['nees_aero_mean']:6.2f}/"
                f"{m['nees_aero_dim']}")
    div = "" if not m["diverged"] else f" DIVERGED at {m['diverged_at_s']:.2f} s"
    b = (f"{fmt(m.get('beta_rms'))} {fmt(m.get('beta_peak'))} {fmt(m.get('beta_late_rms'))}"
         if m["experiment"] != "E5" else " " * 20)
    print(f"{label:22s} {p['estimator']:8s} {p.get('noise', 'low'):4s} | "
          f"{fmt(m.get('alpha_rms'))} {fmt(m.get('alpha_peak'))} "
          f"{fmt(m.get('alpha_late_rms'))} {fmt(m.get('alpha_settled_rms'))} | {b} | "
          f"{track_rms(m):24s} | {nees:16s} | {wall:5.1f}s{div}", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default="E5,E7,E9", help="experiments to run")
    ap.add_argument("--episodes", type=int, default=0, help="time N E6 and N E8 episodes")
    ap.add_argument("--no-extra", action="store_true", help="skip the reason rows")
    args = ap.parse_args()
    only = set(args.only.split(","))
    models_at_trim()
    print("alpha/beta errors deg: RMS peak lastQ settled; tracking RMS deg (E5 theta_d - "
          "theta; E7 Phi_d - Phi; E9 reference model - truth); EnKF mean NEES/n (all states, "
          "aero angles); wall time of the run")
    print(f"{'case':22s} {'est':8s} {'nois':4s} | {'a RMS':>6s} {'peak':>6s} {'lastQ':>6s} "
          f"{'settl':>6s} | {'b RMS':>6s} {'peak':>6s} {'lastQ':>6s} | {'tracking RMS':24s} | "
          f"{'NEES':16s} |")
    rows = main_cases() + ([] if args.no_extra else extra_cases())
    for label, p in rows:
        if p["experiment"] not in only:
            continue
        t0 = time.perf_counter()
        m = run_loop(p).metrics()
        print_row(label, p, m, time.perf_counter() - t0)
    if args.episodes > 0:  # load (or compile) the compiled loops outside the timings
        run_e6_episode({"seed": 0, "tf_s": 0.1})
        run_e8_episode({"seed": 0, "axis": "phi", "tf_s": 0.1})
    fast_runs = {}
    for name, fn, extra in (("E6", run_e6_episode, {}),
                            ("E6 reference", lambda q: run_e6_episode(q, fast=False), {}),
                            ("E8", run_e8_episode, None),
                            ("E8 reference", lambda q: run_e8_episode(q, fast=False), None)):
        if args.episodes <= 0:
            break
        walls = []
        for i in range(args.episodes):
            params = {"seed": 100 + i, "delta_L1": 0.0}
            if extra is None:
                params["axis"] = ("phi", "theta", "psi")[i % 3]
            r = fn(params)
            if name in ("E6", "E8"):
                fast_runs[name, i] = r
            else:  # the compiled loop gives the same numbers
                f = fast_runs[name.split()[0], i]
                same = all(r[k] == f[k] for k in r if k.startswith("ise_"))
                print(f"  compiled {name.split()[0]} loop equal to the component loop: {same}")
            walls.append(r["wall_s"])
            keys = [k for k in r if k.startswith("ise_")]
            print(f"{name} episode seed {params['seed']}: " + " ".join(
                f"{k} {r[k]:.3f}" for k in keys) + f" | amplitude {r['amplitude_deg']:.2f} deg,"
                f" var VT {r['var_vt_fps2']:.1f}, var rate {r['var_rate_dps2']:.3f}, "
                f"diverged {r['diverged']}, {r['wall_s']:.2f} s", flush=True)
        print(f"{name}: {sum(walls) / len(walls):.2f} s per 40 s episode (mean of "
              f"{len(walls)}, one core)")


if __name__ == "__main__":
    main()
