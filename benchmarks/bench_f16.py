"""Real-time factor of the F-16 model alone, beside JSBSim's F-16, at the same step rate.

Usage::

    python benchmarks/bench_f16.py [--rate-hz 1000] [--sim-s 5] [--repeats 3]

Ours: ``F16Model`` trimmed at the E10 condition (VT 750 ft/s, h 20 000 ft, xcg 0.25),
classical RK4 at ``rate_hz`` with the inputs held, timed two ways:

* ``python fused``: ``F16Model.step_rk4_seq`` (scalar RK4 on Python floats, default
  backend, numpy/scipy only);
* ``python shared``: ``integrators.rk4_step(model.derivatives, ...)`` on numpy arrays, the
  path a generic plant component uses;
* ``python euler``: forward Euler, one derivative evaluation per step like JSBSim's own
  single-evaluation integration schemes (information only: the target is RK4);
* ``numba fused`` / ``numba shared`` / ``numba euler``: the same with ``F16Model(backend="numba")`` (optional
  dependency; skipped if numba is absent; its compile time is printed, not timed).

JSBSim (PyPI ``jsbsim``, benchmark-only dependency, 1.3.3 here): its bundled ``f16``
aircraft started at the same airspeed and altitude, ``FGFDMExec.run()`` at the same
``dt`` with its default integrators and flight-control system. If JSBSim is not installed
this says so and prints ours only.

The real-time factor is simulated seconds per wall-clock second; the best of ``repeats``
runs is kept for each (other processes share the CPU). Ratios > 1 mean ours is faster.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import numpy as np  # noqa: E402

from ghv_ros.models.f16.model import F16Model  # noqa: E402
from ghv_ros.models.f16.trim import trim_wings_level  # noqa: E402
from ghv_ros.models.integrators import rk4_step  # noqa: E402


def time_ours_fused(model, x0, u, dt, n):
    x, uu = tuple(x0.tolist()), tuple(u.tolist())
    step = model.step_rk4_seq
    t0 = time.perf_counter()
    for _ in range(n):
        x = step(x, uu, dt)
    return time.perf_counter() - t0, x


def time_ours_euler(model, x0, u, dt, n):
    """Forward Euler on tuples: one derivative evaluation per step, as JSBSim's schemes."""
    x, uu = tuple(x0.tolist()), tuple(u.tolist())
    f = model.derivatives_seq
    t0 = time.perf_counter()
    for _ in range(n):
        d = f(x, uu)
        x = tuple([a + dt * b for a, b in zip(x, d)])
    return time.perf_counter() - t0, x


def time_ours_shared(model, x0, u, dt, n):
    x = x0.copy()
    f = model.derivatives
    t0 = time.perf_counter()
    t = 0.0
    for _ in range(n):
        x = rk4_step(f, t, x, u, dt)
        t += dt
    return time.perf_counter() - t0, x


def make_jsbsim(dt, vt_fps, h_ft):
    os.environ.setdefault("JSBSIM_DEBUG", "0")  # JSBSim reads it at start-up: no banner
    try:
        import jsbsim
    except ImportError:
        return None, "jsbsim is not installed (pip install jsbsim==1.3.3)"
    root = jsbsim.get_default_root_dir()
    if not os.path.isfile(os.path.join(root, "aircraft", "f16", "f16.xml")):
        return None, f"jsbsim {jsbsim.__version__} found but it ships no f16 aircraft"
    fdm = jsbsim.FGFDMExec(root)
    fdm.set_debug_level(0)
    fdm.load_model("f16")
    fdm.set_dt(dt)
    fdm["ic/h-sl-ft"] = h_ft
    fdm["ic/vt-fps"] = vt_fps
    fdm["ic/gamma-deg"] = 0.0
    fdm.run_ic()
    return fdm, f"jsbsim {jsbsim.__version__}, aircraft f16"


def time_jsbsim(fdm, n):
    run = fdm.run
    t0 = time.perf_counter()
    for _ in range(n):
        run()
    return time.perf_counter() - t0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rate-hz", type=float, default=1000.0)
    ap.add_argument("--sim-s", type=float, default=5.0)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    dt = 1.0 / args.rate_hz
    n = int(round(args.sim_s * args.rate_hz))

    models = {"python": F16Model(xcg=0.25)}
    try:
        t0 = time.perf_counter()
        models["numba"] = F16Model(xcg=0.25, backend="numba")
        numba_note = f"numba backend compiled in {time.perf_counter() - t0:.2f} s (not timed)"
    except ValueError as exc:
        numba_note = f"numba backend not measured: {exc}"
    tr = trim_wings_level(models["python"], 750.0, 20000.0)
    x0, u = tr.x, tr.u
    fdm, jsb_note = make_jsbsim(dt, 750.0, 20000.0)

    best, final = {}, {}
    for _ in range(args.repeats):
        for name, model in models.items():
            for kind, timer in (("fused", time_ours_fused), ("shared", time_ours_shared),
                                ("euler", time_ours_euler)):
                w, xf = timer(model, x0, u, dt, n)
                key = f"{name} {kind}"
                best[key] = min(best.get(key, np.inf), w)
                final[key] = np.asarray(xf)
        if fdm is not None:
            fdm.run_ic()
            best["jsbsim"] = min(best.get("jsbsim", np.inf), time_jsbsim(fdm, n))

    sim_s = n * dt
    print(f"step rate {args.rate_hz:g} Hz, {n} steps ({sim_s:g} s simulated), best of {args.repeats}")
    print(numba_note)
    ref = final["python shared"]
    drift = max(abs(ref[0] - x0[0]), abs(ref[1] - x0[1]), abs(ref[7] - x0[7]))
    spread = max(np.max(np.abs(v - ref)) for k, v in final.items() if "euler" not in k)
    print(f"E10 trim held over the run: max |change| of VT, alpha, q = {drift:.2e}; "
          f"max difference between our RK4 variants {spread:.2e}")
    rtf = {k: sim_s / v for k, v in best.items()}
    for k, v in best.items():
        if k == "jsbsim":
            label = "JSBSim (its own integrators, FCS)"
        elif k.endswith("euler"):
            label = f"ours {k.split()[0]} Euler (1 eval/step)"
        else:
            label = f"ours {k} RK4"
        print(f"{label:36s}: {1e6 * v / n:8.2f} us/step   real-time factor {rtf[k]:8.1f}")
    if fdm is None:
        print(f"JSBSim: not measured ({jsb_note})")
        return
    print(f"JSBSim: {jsb_note}")
    for k in best:
        if k != "jsbsim":
            print(f"ratio ours {k:14s} / JSBSim (real-time factors): {rtf[k] / rtf['jsbsim']:6.2f}")


if __name__ == "__main__":
    main()
