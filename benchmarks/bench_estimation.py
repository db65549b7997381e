"""Step time of each estimator (and, with --accuracy, the α̂/β̂ error tables of E5/E7).

Usage:
    python benchmarks/bench_estimation.py [--steps 2000] [--accuracy]

Prints the mean wall time of one ``step`` at 100 Hz on a steady flight at the Mach 6 /
80,000 ft trim with noisy E7 measurements, and its ratio to the 10 ms real-time budget.
Target (issue 6): the EnKF with N = 100 on the 6-DOF model at least 20x faster than real
time at 100 Hz on one core, i.e. < 0.5 ms per step. If filterpy is installed, its
EnsembleKalmanFilter (per-member Python loop) is timed on the same model for comparison.
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import pathlib
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ghv_ros.estimation.batch_model import SixDofBatch  # noqa: E402
from ghv_ros.estimation.enkf import EnkfConfig, EnsembleKalmanFilter, experiment_noise  # noqa: E402
from ghv_ros.estimation.longitudinal_observer import (LongitudinalObserver,  # noqa: E402
                                                      LongitudinalObserverConfig)
from ghv_ros.estimation.six_dof_observer import SixDofObserver, SixDofObserverConfig  # noqa: E402
from ghv_ros.estimation.truth import TruthEstimator  # noqa: E402
from ghv_ros.models.ghv.assumed_model import assumed_models_at_trim  # noqa: E402
from ghv_ros.models.sensors import SensorConfig, SensorModel  # noqa: E402

D2R = math.pi / 180.0
PERIOD = 0.01


def _measurements(tr, n):
    sens = SensorModel(SensorConfig(measured=("airspeed", "attitude", "rates"),
                                    std={"airspeed": 7.07, "p": 0.1 * D2R, "q": 0.1 * D2R,
                                         "r": 0.1 * D2R}, seed=1))
    names = ("airspeed", "phi", "theta", "psi", "beta", "alpha", "p", "q", "r")
    truth = {nm: float(tr.x[i]) for i, nm in enumerate(names)}
    truth["altitude"] = float(tr.x[11])
    return [sens.measure(truth) for _ in range(n)]


def _time(est, meas, u, **kw):
    est.step(0.0, meas[0], u, **kw)
    t0 = time.perf_counter()
    for k in range(1, len(meas)):
        est.step(k * PERIOD, meas[k], u, **kw)
    return (time.perf_counter() - t0) / (len(meas) - 1)


def _filterpy_time(tr, m6, n_steps):
    try:
        from filterpy.kalman import EnsembleKalmanFilter as FpEnKF
    except ImportError:
        return None
    qf, rf = experiment_noise("E7", "low")
    batch = SixDofBatch(m6.coeffs, m6.known.vehicle)
    u = tr.u

    def fx(x, dt):  # same Heun step as ours, one member at a time
        x2 = x[None, :]
        k1 = batch.xdot(x2, u[:4], u[4], 80_000.0)
        k2 = batch.xdot(x2 + dt * k1, u[:4], u[4], 80_000.0)
        return (x2 + 0.5 * dt * (k1 + k2))[0]

    c = np.zeros((7, 9))
    c[0, 0] = 1.0
    c[1:4, 1:4] = np.eye(3)
    c[4:7, 6:9] = np.eye(3)
    f = FpEnKF(x=tr.x[:9].copy(), P=np.diag(np.full(9, 1e-6)), dim_z=7, dt=PERIOD, N=100,
               hx=lambda x: c @ x, fx=fx)
    f.Q = np.diag(qf)
    f.R = np.diag(rf)
    z = c @ tr.x[:9]
    n = max(20, n_steps // 20)
    t0 = time.perf_counter()
    for _ in range(n):
        f.predict()
        f.update(z)
    return (time.perf_counter() - t0) / n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--accuracy", action="store_true",
                    help="also run the E5/E7 accuracy runs of test_estimation_accuracy.py")
    args = ap.parse_args()
    tr, m6, ml, _ = assumed_models_at_trim()
    meas = _measurements(tr, args.steps)
    u = tr.u
    qf5, rf5 = experiment_noise("E5", "low")
    qf7, rf7 = experiment_noise("E7", "low")
    p0_4 = np.array([7.0, 1e-4, D2R, 0.1 * D2R])
    p0_9 = np.array([7.0, 1e-4, 1e-4, 1e-4, 0.5 * D2R, D2R] + [0.1 * D2R] * 3)
    rows = [
        ("truth pass-through", TruthEstimator(), {"truth_x": tr.x}),
        ("longitudinal observer (4.4)",
         LongitudinalObserver(LongitudinalObserverConfig(alpha0_rad=tr.x[5]), ml), {}),
        ("6-DOF observer (5.4)",
         SixDofObserver(SixDofObserverConfig(xa0_rad=(0.0, tr.x[5])), m6), {}),
        ("EnKF longitudinal N=100 heun",
         EnsembleKalmanFilter(EnkfConfig(model="longitudinal", qf=qf5, rf=rf5,
                                         x0=tr.x[[0, 2, 5, 7]], p0_std=p0_4), ml.coeffs,
                              ml.known.vehicle), {}),
        ("EnKF 6-DOF N=100 heun",
         EnsembleKalmanFilter(EnkfConfig(model="six_dof", qf=qf7, rf=rf7, x0=tr.x[:9],
                                         p0_std=p0_9), m6.coeffs, m6.known.vehicle), {}),
        ("EnKF 6-DOF N=100 euler",
         EnsembleKalmanFilter(EnkfConfig(model="six_dof", qf=qf7, rf=rf7, x0=tr.x[:9],
                                         p0_std=p0_9, integrator="euler"), m6.coeffs,
                              m6.known.vehicle), {}),
    ]
    print(f"step time over {args.steps} steps at {1 / PERIOD:.0f} Hz (budget 10 ms/step)")
    for name, est, kw in rows:
        t = _time(est, meas, u, **kw)
        print(f"  {name:32s} {t * 1e3:8.3f} ms/step   {PERIOD / t:8.1f}x real time")
    t = _filterpy_time(tr, m6, args.steps)
    if t is None:
        print("  filterpy not installed: no library comparison")
    else:
        import filterpy
        print(f"  {'filterpy ' + filterpy.__version__ + ' EnKF 6-DOF N=100':32s} "
              f"{t * 1e3:8.3f} ms/step   {PERIOD / t:8.1f}x real time")
    if args.accuracy:
        spec = importlib.util.spec_from_file_location(
            "test_estimation_accuracy", ROOT / "test" / "test_estimation_accuracy.py")
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        print(mod.accuracy_table())


if __name__ == "__main__":
    main()
