"""Step time of each control law at GHV-sized problems, and its ratio to the sample time.

Run:  python benchmarks/bench_control.py [--steps N]

Sizes follow section 2.5: position level ns = 5, m = 3, p = 2, nw = 5 (2.49); velocity level
ns = 3, m = 4, p = 3, nw = 17 (2.50); sampled-data law p = 3, m = 4, ℓ = 17, AB2 (E11).
The observer-based laws (E5 longitudinal (4.32)-(4.66), E7 6-DOF (5.24)-(5.67), E9 observer-based
BFSC, chapter 6) are timed inside a short closed loop with the truth estimator
(``sim.observer_loops.simulate``, ``--loop-s`` seconds): their step includes the command selection
and the assumed-model evaluation at the sample, as the nodes run them.
The printed ratio is (step time)/(sample time T = 0.01 s): the fraction of one controller
period of one CPU core that the law consumes (must be << 1 for real time).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from ghv_ros.control.adaptive_estimates import AdaptiveEstimates  # noqa: E402
from ghv_ros.control.bases import position_level_basis, velocity_level_basis  # noqa: E402
from ghv_ros.control.bfsc import BFSC  # noqa: E402
from ghv_ros.control.bounding_function import BoundingFunctionSet  # noqa: E402
from ghv_ros.control.reference_model import ReferenceModel  # noqa: E402
from ghv_ros.control.sampled_data_ndi import SampledDataNDI  # noqa: E402
from ghv_ros.control.smsc import SMSC  # noqa: E402
from ghv_ros.control.tracking_ndi import TrackingNDI  # noqa: E402

T = 0.01
D2R = np.pi / 180.0


def position_inputs(rng):
    x = np.array([0.01, 0.02, 0.0, 0.03, 0.01]) + rng.normal(size=5) * 1e-3
    g = rng.normal(size=(5, 3))
    return x, rng.normal(size=5) * 1e-3, g, position_level_basis(1500.0, 5800.0, x[3], x[4])


def velocity_inputs(rng):
    x = rng.normal(size=3) * 1e-2
    g = rng.normal(size=(3, 4))
    b = velocity_level_basis([1.0, 2.0, 3.0], 1500.0, 5800.0, *x, 0.03, 0.01)
    return x, rng.normal(size=3) * 1e-3, g, b


def build():
    C_p = np.zeros((2, 5))
    C_p[0, 3] = C_p[1, 4] = 1.0
    gamma_wv = np.diag(np.r_[np.full(7, 1e-5), np.full(10, 1e-3)])
    laws = {}
    laws["tracking (velocity level)"] = (TrackingNDI(
        np.eye(3), 7.5 * np.eye(3), ReferenceModel(-10 * np.eye(3), 10 * np.eye(3), T),
        AdaptiveEstimates(17, 3, 4, gamma_wv, 10.0, gamma_lambda=1e-5 * np.eye(4),
                          dlambda0=0.1 * np.eye(4)), T), velocity_inputs, 3)
    est_p = lambda: AdaptiveEstimates(5, 2, 3, 1e-4 * np.eye(5), 10.0)  # noqa: E731
    ref_p = lambda: ReferenceModel(-np.eye(2), np.eye(2), T)             # noqa: E731
    k = np.diag([1.0, 4.0])
    laws["SMSC (position level)"] = (SMSC(
        C_p, k, k, ref_p(), est_p(), T, np.array([13, 4]) * D2R, np.array([-4, -4]) * D2R,
        np.full(2, 0.5 * D2R), np.full(2, 0.05 * D2R), 0.2), position_inputs, 2)
    bset = BoundingFunctionSet.from_table_deg([13, -4, 0.5, 4, -4, 0.5], [2, 3], [2, 3])
    laws["BFSC (position level)"] = (BFSC(C_p, np.diag([1.0, 2.0]), ref_p(), est_p(), T, bset),
                                     position_inputs, 2)
    return laws


def time_law(law, inputs, p, steps, rng):
    data = [inputs(rng) for _ in range(steps)]
    r = np.full(p, 2.0 * D2R)
    t0 = time.perf_counter()
    for x, f, g, b in data:
        law.step(r, x, f, g, b)
    return (time.perf_counter() - t0) / steps


def time_sampled_data(steps, rng):
    law = SampledDataNDI(np.eye(3), np.eye(3), [1.0, 1.0, 1.0], 17, T)
    data = [velocity_inputs(rng) for _ in range(steps)]
    t0 = time.perf_counter()
    for x, f, g, b in data:
        law.step(x, f, g, b, np.zeros(3), np.full(3, 1e-3))
    return (time.perf_counter() - t0) / steps


def time_observer_based(experiment: str, case: str, loop_s: float) -> float:
    """Mean wall time of the observer-based law component's ``step`` in a closed loop."""
    from ghv_ros.stages.observer_based_law import LoopParams, law_component
    from ghv_ros.sim.observer_loops import simulate

    p = LoopParams(experiment=experiment, case=case, estimator="truth", tf_s=loop_s)
    comp = law_component(p)
    step, spent = comp.step, []

    def timed(*args, **kwargs):
        t0 = time.perf_counter()
        out = step(*args, **kwargs)
        spent.append(time.perf_counter() - t0)
        return out

    comp.step = timed
    simulate(comp, p)
    return float(np.mean(spent[10:]))  # the first samples include lazy set-up


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--loop-s", type=float, default=4.0,
                        help="closed-loop length for the observer-based laws, s")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    print(f"{'law':32s} {'step time (us)':>15s} {'step/T (T = 10 ms)':>20s}")
    results = {name: time_law(law, inp, p, args.steps, rng)
               for name, (law, inp, p) in build().items()}
    results["sampled-data NDI (AB2, p=3)"] = time_sampled_data(args.steps, rng)
    for name, exp, case in (("observer-based longitudinal (E5)", "E5", "ramp"),
                            ("observer-based 6-DOF (E7)", "E7", "case1"),
                            ("observer-based BFSC (E9)", "E9", "alpha")):
        results[name] = time_observer_based(exp, case, args.loop_s)
    for name, dt in results.items():
        print(f"{name:32s} {dt * 1e6:15.1f} {dt / T:20.4f}")


if __name__ == "__main__":
    main()
