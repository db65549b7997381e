"""Fill the on-disk caches that the first use of the installed package would otherwise fill.

Every numba kernel that the node processes, ``ghv sim`` and ``ghv montecarlo`` load is compiled
here once (``models/_jit.py``: cached on disk, keyed by the model sources), so that no node of
the first ``tools/sil.sh`` compiles while the graph is discovering itself or flying; and the
font list of matplotlib (``ghv analyze``) is built.

**Run it with the interpreter and the package that the nodes use:**
``.venv/bin/python -P -m ghv_ros.sim.warm_cache`` (tools/bootstrap.sh does, after installing
ghv_ros). numba files the cache of a kernel under a folder named after the *directory of its
source file* (``<cache>/<fingerprint>/models_<sha1 of that directory's path>/``), so the same
sources imported from the repository (``./ghv_ros``, which ``python -c`` or ``python -m`` with
the repository as working directory would import) and from the virtual environment
(``site-packages/ghv_ros``, which the node executables import) have two separate caches, and
warming the first leaves the second cold. ``-P`` keeps the working directory off ``sys.path``;
the module refuses to run on a ghv_ros that is not the installed one (``--source-tree`` warms
that one anyway).

What runs (:func:`warm`), each with the argument types the nodes and ``ghv sim`` use:

* ``ghv sim`` of every installed experiment file (``share/ghv_ros/config/experiments``), for
  :data:`SECONDS` of flight: the components of the graph's nodes (GHV 6-DOF and longitudinal
  plant, F-16 plant, sensors, truth / observer / EnKF estimators, tracking / SMSC / BFSC,
  observer-based and sampled-data laws, the unstart monitor), the controllers' assumed model
  and trim, with every file's own parameters (which select the compiled paths: unstart model on
  or off, disturbance pulses, actuator model, period);
* a short episode of each Monte Carlo study (E6, E8) with each estimator of
  ``ghv montecarlo --estimator``.

``test/test_numba_cache_warm.py`` checks that, after this, the same work adds no file to the
cache; ``benchmarks/bench_first_run.py`` measures a fresh clone's first and second main job.
"""

from __future__ import annotations

import argparse
import os
import sys
import sysconfig
import tempfile
import time
from pathlib import Path

#: simulated seconds of each experiment (E10's longest period, 0.4 s, gives two instants)
SECONDS = 0.5
#: ``ghv montecarlo --estimator`` choices
MONTECARLO_ESTIMATORS = ("observer", "enkf", "truth")


def package_dir() -> Path:
    """The directory of the ghv_ros package this interpreter imported."""
    import ghv_ros

    return Path(ghv_ros.__file__).resolve().parent


def is_installed() -> bool:
    """True when ghv_ros is imported from this interpreter's site-packages (what the node
    executables import), not from a source tree."""
    pkg = package_dir()
    for key in ("purelib", "platlib"):
        site = Path(sysconfig.get_paths()[key]).resolve()
        if pkg.parent == site:
            return True
    return False


def cache_dir() -> Path | None:
    """numba's cache directory for this ghv_ros (None without numba)."""
    from ghv_ros.models import _jit

    if not _jit.NUMBA_AVAILABLE:
        return None
    return Path(_jit._numba.config.CACHE_DIR)


def config_dir() -> Path:
    """The parameter files of this ghv_ros: the installed share directory (ament index), else
    the source tree's config/."""
    from ghv_ros.ament import ensure_ament_prefix_path

    if is_installed():
        ensure_ament_prefix_path()
        try:
            from ament_index_python.packages import get_package_share_directory

            path = Path(get_package_share_directory("ghv_ros")) / "config"
            if (path / "default.yaml").is_file():
                return path
        except Exception:  # noqa: BLE001 - fall back to the source tree below
            pass
    return package_dir().parent / "config"


def experiment_files() -> list[Path]:
    """Every experiment file of :func:`config_dir`, sorted."""
    return sorted((config_dir() / "experiments").glob("*.yaml"))


def fly_experiments(files, seconds: float = SECONDS) -> None:
    """``ghv sim`` (``sim.runner.run``) of each file layered on default.yaml, ``seconds`` long."""
    from ghv_ros.sim.runner import run

    default = config_dir() / "default.yaml"
    with tempfile.TemporaryDirectory(prefix="ghv_warm_") as tmp:
        layer = Path(tmp) / "duration.yaml"
        layer.write_text(f"plant:\n  ros__parameters:\n    duration_s: {seconds}\n")
        for f in files:
            try:
                run([str(default), str(f), str(layer)])
            except Exception as exc:  # noqa: BLE001 - name the file, then fail
                raise RuntimeError(f"ghv sim of {f} ({seconds} s) failed: {exc!r}") from exc


def fly_montecarlo_episodes(study: str = "both") -> None:
    """A 0.1 s episode of E6 and of E8 (``study`` "e6", "e8" or "both") with each estimator of
    ``ghv montecarlo``."""
    from ghv_ros.sim.montecarlo_episodes import run_e6_episode, run_e8_episode

    for est in MONTECARLO_ESTIMATORS:
        if study in ("e6", "both"):
            run_e6_episode({"seed": 1, "tf_s": 0.1, "estimator": est})
        if study in ("e8", "both"):
            run_e8_episode({"seed": 1, "axis": "phi", "tf_s": 0.1, "estimator": est})


def build_font_list() -> None:
    """matplotlib's font list (built on its first import, a few seconds; ``ghv analyze``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.font_manager  # noqa: F401


def _jobs() -> list[tuple[str, str]]:
    """The work, as (kind, argument) items that a worker process runs one by one. The first two
    compile disjoint kernels (the GHV plant and two-loop laws; the E6 Monte Carlo loop kernel),
    so that two workers do not compile the same kernel at the same time; the E8 loop kernel
    (6-DOF) next, each study's kernel being the longest single item; then every experiment."""
    files = [str(f) for f in experiment_files()]
    first = [f for f in files if Path(f).name.startswith("e01")][:1]
    return ([("experiment", f) for f in first]
            + [("montecarlo", "e6"), ("montecarlo", "e8"), ("fonts", "")]
            + [("experiment", f) for f in files if f not in first])


def _run_job(job: tuple[str, str]) -> tuple[str, float]:
    kind, arg = job
    t0 = time.monotonic()
    if kind == "experiment":
        fly_experiments([arg])
    elif kind == "montecarlo":
        fly_montecarlo_episodes(arg)
    else:
        build_font_list()
    return kind, time.monotonic() - t0


def warm(log=None, workers: int = 1) -> dict[str, float]:
    """Run every step; returns {step: seconds of work}. ``workers`` > 1: that many processes
    share the items (numba compiles on one core; the cache files are written atomically).
    ``log(text)`` reports each step."""
    names = {"experiment": f"ghv sim of {len(experiment_files())} experiment files ({SECONDS:g} s each)",
             "montecarlo": f"Monte Carlo episodes (E6, E8; {', '.join(MONTECARLO_ESTIMATORS)})",
             "fonts": "matplotlib font list"}
    jobs = _jobs()
    if workers > 1:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as pool:
            done = list(pool.map(_run_job, jobs))
    else:
        done = [_run_job(j) for j in jobs]
    times: dict[str, float] = {}
    for kind, seconds in done:
        times[names[kind]] = times.get(names[kind], 0.0) + seconds
    if log is not None:
        for name, seconds in times.items():
            log(f"{name}: {seconds:.1f} s of work")
    return times


def _count_files(path: Path | None) -> int:
    if path is None or not path.is_dir():
        return 0
    return sum(1 for p in path.rglob("*") if p.is_file())


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -P -m ghv_ros.sim.warm_cache",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--print-cache-dir", action="store_true",
                        help="print numba's cache directory of this ghv_ros and exit")
    parser.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1),
                        help="processes that share the work (default: 2, or 1 on one core)")
    parser.add_argument("--source-tree", action="store_true",
                        help="warm a ghv_ros imported from a source tree too (its cache is not "
                             "the one the installed node executables read)")
    args = parser.parse_args(argv)
    if args.print_cache_dir:
        print(cache_dir() or "")
        return 0
    if not (is_installed() or args.source_tree):
        print(f"warm_cache: ghv_ros is imported from {package_dir()}, not from this "
              f"interpreter's site-packages ({sysconfig.get_paths()['purelib']}); the node "
              "executables would not read what this compiles. Run it with `python -P` from the "
              "virtual environment (or pass --source-tree)", file=sys.stderr)
        return 2
    cache = cache_dir()
    where = (f"numba cache {cache}" if cache is not None
             else "numba not available: nothing to compile")
    before = _count_files(cache)

    def log(text: str) -> None:
        print(f"[warm_cache] {text}", file=sys.stderr, flush=True)

    log(f"ghv_ros {package_dir()}; {where}; {max(1, args.workers)} worker process(es)")
    t0 = time.monotonic()
    warm(log, max(1, args.workers))
    log(f"done in {time.monotonic() - t0:.1f} s; {_count_files(cache) - before} cache files added")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
