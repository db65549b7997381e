"""Real-time factor of the GHV 6-DOF truth plant at a 1 kHz RK4 step, one core.

Plant only (no controller): from a wings-level trim at Mach 6, 80,000 ft, the inputs are
held and the plant is integrated for ``SIM_S`` seconds of simulated time with dt = 1 ms.
Three versions of the same equations are timed in the same run:

1. simplest: the same kernels run as plain Python (numba disabled, in a subprocess) behind
   ``integrators.rk4_step``;
2. compiled right-hand side behind the generic ``integrators.rk4_step`` (NumPy step);
3. fused compiled RK4 loop, ``Ghv6Dof.rk4_steps`` (the simulator's fast path), called
   (a) once per 1 ms step, (b) once per 10 steps (a 100 Hz controller holding its command),
   (c) once for the whole run (plant only, no Python in the loop).

4. the whole plant step (input delay, actuators, unstart, RK4) as the plant component
   needs it: (a) the Python objects composed per step, (b) ``plant_loop.FusedGhvPlant``
   at 10 steps per call, (c) the same at 1 step per call.

It prints each version's real-time factor (simulated s per wall s), the ratios, and the
best of ``REPEATS`` timings (the machine is shared). Target: plant-only (3c) ≥ 500×.
Run: ``PYTHONPATH=. taskset -c 0 python benchmarks/bench_ghv_plant.py``.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import time

import numpy as np
from scipy.optimize import fsolve

from ghv_ros.models import _jit
from ghv_ros.models.actuators import SecondOrderActuators
from ghv_ros.models.atmosphere import us76
from ghv_ros.models.delay import InputDelay
from ghv_ros.models.ghv.plant_loop import FusedGhvPlant
from ghv_ros.models.ghv.unstart import InletUnstartModel
from ghv_ros.models.ghv.six_dof import Ghv6Dof
from ghv_ros.models.integrators import rk4_step

DT = 1e-3
SIM_S = 5.0


def trim(model: Ghv6Dof, mach=6.0, h_ft=80_000.0):
    """Level-flight trim: unknowns α, symmetric elevon δf, throttle; θ = α."""
    vt = mach * us76(h_ft).a

    def residual(z):
        a, de, th = z
        x = np.array([vt, 0, a, 0, 0, a, 0, 0, 0, 0, 0, h_ft])
        u = np.array([de, de, 0, 0, th])
        xd = model.derivatives(0.0, x, u)
        return [xd[0], xd[5], xd[7]]

    a, de, th = fsolve(residual, [0.035, 0.0, 0.3], xtol=1e-13)
    return (np.array([vt, 0, a, 0, 0, a, 0, 0, 0, 0, 0, h_ft]),
            np.array([de, de, 0, 0, th]))


REPEATS = 3


def best_of(fn, repeats=REPEATS):
    """(best wall time, result) over ``repeats`` calls."""
    best, out = float("inf"), None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def run_generic(model, f, x, u, n):
    t = 0.0
    for _ in range(n):
        x = rk4_step(f, t, x, u, DT)
        t += DT
    return x


def python_only(n_steps: int) -> None:
    """Child process of ``main``: time the uncompiled plant, print JSON [seconds, x]."""
    assert not _jit.NUMBA_AVAILABLE
    model = Ghv6Dof()
    x0, u0 = trim(model)
    t0 = time.perf_counter()
    x = run_generic(model, model.derivatives, x0.copy(), u0, n_steps)
    print(json.dumps([time.perf_counter() - t0, x.tolist()]))


def main():
    model = Ghv6Dof()
    x0, u0 = trim(model)
    print(f"numba: {_jit.NUMBA_VERSION}; trim alpha = {math.degrees(x0[5]):.3f} deg, "
          f"elevon = {math.degrees(u0[0]):.3f} deg, throttle = {u0[4]:.4f}")
    n = int(round(SIM_S / DT))
    model.rk4_steps(0.0, x0, u0, DT, 1)  # compile outside the timing

    # 3. fused compiled loop: (a) one call per step, (b) per 10 steps, (c) one call
    def per_call(k_steps):
        def run():
            x = x0.copy()
            for k in range(n // k_steps):
                x = model.rk4_steps(k * k_steps * DT, x, u0, DT, k_steps)
            return x
        return run

    t_fused, x_fused = best_of(per_call(1))
    t_fused10, x_fused10 = best_of(per_call(10))
    t_block, x_block = best_of(lambda: model.rk4_steps(0.0, x0, u0, DT, n))

    # 2. compiled rhs behind the generic NumPy RK4
    model.derivatives(0.0, x0, u0)
    t_gen, x_gen = best_of(lambda: run_generic(model, model.derivatives, x0.copy(), u0, n), 2)

    # 1. simplest: the same kernels as plain Python (numba disabled) behind the generic
    # RK4, in a subprocess (numba is chosen at import); a shorter run, scaled.
    n_py = max(1, n // 50)
    env = dict(os.environ, GHV_ROS_NO_NUMBA="1")
    res = subprocess.run([sys.executable, __file__, "--python-only", str(n_py)], env=env,
                         capture_output=True, text=True, check=True)
    t_py_short, x_py = json.loads(res.stdout.strip().splitlines()[-1])
    t_py = t_py_short * (n / n_py)
    x_py = np.array(x_py)
    x_ref = run_generic(model, model.derivatives, x0.copy(), u0, n_py)

    # 4. whole plant step: composed Python objects vs the fused loop
    def composed():
        act = SecondOrderActuators(n=4, initial_position_rad=u0[:4])
        delay = InputDelay(0.01, DT, initial=u0[:4])
        inlet = InletUnstartModel()
        x = x0.copy()
        for k in range(n):
            delayed = delay.push(u0[:4])
            u = np.concatenate([act.position, [u0[4]]])
            model.inlet_unstarted = inlet.update(x[0] / us76(float(x[11])).a, x[5], x[4])
            x = model.rk4_steps(k * DT, x, u, DT)
            act.step(delayed, DT)
        return x

    def fused_loop(k_steps):
        def run():
            plant = FusedGhvPlant(x0, u0[:4], u0[4], DT)
            for _ in range(n // k_steps):
                plant.advance(k_steps)
            return plant.x
        return run

    fused_loop(1)()  # compile
    t_comp, x_comp = best_of(composed, 2)
    t_loop10, x_loop10 = best_of(fused_loop(10))
    t_loop1, _ = best_of(fused_loop(1))
    model.inlet_unstarted = False

    rtf = {name: SIM_S / t for name, t in
           (("python", t_py), ("generic", t_gen), ("fused", t_fused), ("fused10", t_fused10),
            ("block", t_block), ("composed", t_comp), ("loop10", t_loop10),
            ("loop1", t_loop1))}
    print(f"simulated {SIM_S} s at dt = {DT * 1e3:g} ms ({n} RK4 steps)")
    print(f"1. pure-Python kernels + rk4_step : {rtf['python']:10.2f} x real time")
    print(f"2. compiled rhs + rk4_step        : {rtf['generic']:10.2f} x real time")
    print(f"3a. fused RK4, 1 step per call     : {rtf['fused']:10.2f} x real time")
    print(f"3b. fused RK4, 10 steps per call   : {rtf['fused10']:10.2f} x real time")
    print(f"3c. fused RK4, whole run in 1 call : {rtf['block']:10.2f} x real time")
    print(f"ratio 3c / 1 (simplest) = {rtf['block'] / rtf['python']:.0f}, "
          f"3b / 1 = {rtf['fused10'] / rtf['python']:.0f}, 3a / 1 = "
          f"{rtf['fused'] / rtf['python']:.0f}, 3c / 2 = {rtf['block'] / rtf['generic']:.1f}")
    print(f"4a. plant step, Python objects     : {rtf['composed']:10.2f} x real time")
    print(f"4b. plant step, fused, 10 per call : {rtf['loop10']:10.2f} x real time")
    print(f"4c. plant step, fused, 1 per call  : {rtf['loop1']:10.2f} x real time")
    print(f"ratio 4b / 4a = {rtf['loop10'] / rtf['composed']:.1f}, "
          f"max |x_4b - x_4a| = {np.max(np.abs(x_loop10 - x_comp)):.3e}")
    print(f"target plant-only (3c) >= 500x real time: "
          f"{'met' if rtf['block'] >= 500 else 'NOT met'}")
    print(f"max |x_fused - x_generic| = {np.max(np.abs(x_fused - x_gen)):.3e}, "
          f"|x_block - x_fused| = {np.max(np.abs(x_block - x_fused)):.3e}, "
          f"|x_fused10 - x_fused| = {np.max(np.abs(x_fused10 - x_fused)):.3e}, "
          f"plain Python vs compiled after {n_py} steps = {np.max(np.abs(x_py - x_ref)):.3e}")
    print(f"state after {SIM_S} s: VT = {x_fused[0]:.2f} ft/s, alpha = "
          f"{math.degrees(x_fused[5]):.4f} deg, q = {math.degrees(x_fused[7]):.4f} deg/s")


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--python-only":
        python_only(int(sys.argv[2]))
    else:
        main()
