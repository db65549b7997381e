"""Real-time factor of the chapter 7 closed loops (E10 F-16, E11 GHV) in process (`ghv sim`).

Usage::

    python benchmarks/bench_sampled_data_loop.py [--sim-s 10] [--repeats 3]

Each run is ``ghv_ros.sim.runner.run`` of an experiment file (config/experiments/e10_*, e11_*)
with a layer setting ``duration_s``: the plant at a 1 ms RK4 step (F-16: numba
``step_rk4_seq`` plus the surface actuators in Python; GHV: the compiled ``FusedGhvPlant``),
outputs every 10 ms, the controller every T. The real-time factor is simulated seconds per
wall-clock second, best of ``repeats`` (other processes share the CPU); each run includes its
set-up (trim, assumed-model fit), after one untimed warm-up run of each file.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from ghv_ros.sim.runner import run  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
CASES = ("e10_f16_sampled_data_T0p1", "e10_f16_sampled_data_T0p4", "e10_f16_continuous_zoh_T0p1",
         "e11_ghv_sampled_data_T0p01", "e11_ghv_continuous_zoh_T0p01", "e11_ghv_sampled_data_T0p15")


def best_rtf(files: list[str], sim_s: float, repeats: int) -> float:
    run(files)  # warm-up (first calls)
    best = 0.0
    for _ in range(repeats):
        t0 = time.perf_counter()
        run(files)
        best = max(best, sim_s / (time.perf_counter() - t0))
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sim-s", type=float, default=10.0)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        layer = Path(tmp) / "duration.yaml"
        layer.write_text(f"plant:\n  ros__parameters:\n    duration_s: {a.sim_s!r}\n")
        for name in CASES:
            files = [str(REPO / "config/default.yaml"), str(REPO / "config/experiments" / f"{name}.yaml"), str(layer)]
            print(f"{name:34s} real-time factor {best_rtf(files, a.sim_s, a.repeats):7.1f}x")


if __name__ == "__main__":
    main()
