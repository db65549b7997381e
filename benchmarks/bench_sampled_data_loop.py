"""Real-time factor of the chapter 7 closed loops (E10 F-16, E11 GHV), in-process.

Usage::

    python benchmarks/bench_sampled_data_loop.py [--sim-s 10] [--repeats 3]

Each run is ``ghv_ros.sim.sampled_data_loop.run_e10`` / ``run_e11``: the plant at a 1 ms
RK4 step (F-16: numba ``step_rk4_seq`` plus the surface actuators in Python; GHV: the
compiled ``FusedGhvPlant`` one step per call), the controller every T, every plant step
recorded. The real-time factor is simulated seconds per wall-clock second, best of
``repeats`` (other processes share the CPU); set-up (trim, assumed-model fit, numba
compilation) is done once and not timed.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from ghv_ros.sim.sampled_data_loop import f16_context, ghv_context, run_e10, run_e11  # noqa: E402


def best_rtf(run, sim_s: float, repeats: int) -> float:
    best = 0.0
    for _ in range(repeats):
        t0 = time.perf_counter()
        res = run()
        wall = time.perf_counter() - t0
        sim = float(res.t[-1])
        best = max(best, sim / wall)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sim-s", type=float, default=10.0)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    fc, gc = f16_context(), ghv_context()
    run_e10(0.1, t_final=0.5, context=fc)   # warm-up (first calls)
    run_e11(0.01, t_final=0.5, context=gc)
    cases = [
        ("E10 F-16 sampled_data T=0.1", lambda: run_e10(0.1, "sampled_data", a.sim_s, context=fc)),
        ("E10 F-16 sampled_data T=0.4", lambda: run_e10(0.4, "sampled_data", a.sim_s, context=fc)),
        ("E10 F-16 continuous_zoh T=0.1", lambda: run_e10(0.1, "continuous_zoh", a.sim_s, context=fc)),
        ("E11 GHV sampled_data T=0.01", lambda: run_e11(0.01, "sampled_data", a.sim_s, context=gc)),
        ("E11 GHV continuous_zoh T=0.01", lambda: run_e11(0.01, "continuous_zoh", a.sim_s, context=gc)),
        ("E11 GHV sampled_data T=0.15", lambda: run_e11(0.15, "sampled_data", a.sim_s, context=gc)),
    ]
    for name, run in cases:
        print(f"{name:34s} real-time factor {best_rtf(run, a.sim_s, a.repeats):7.1f}x")


if __name__ == "__main__":
    main()
