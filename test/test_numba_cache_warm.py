"""After tools/bootstrap.sh, what the nodes and ``ghv sim`` run compiles no numba kernel.

The bootstrap compiles the kernels into the cache that the *installed* ghv_ros reads
(``ghv_ros/sim/warm_cache.py``; numba keys a kernel's cache folder on its source file's
directory, so the source tree has another one). tools/test.sh runs the ``pytest`` console
script, which keeps the repository off sys.path: this process imports the installed package, as
the node executables do. Here, in process, short runs of every installed experiment file (the
components of every node, as ``ghv sim`` builds them), the F-16 plant node's component and the
Monte Carlo episodes must take every kernel from that cache: numba's statistics count no
compilation in this process, and no cache file of a kernel it loaded is added or rewritten.
"""

from __future__ import annotations

import gc
from pathlib import Path

import pytest

from ghv_ros.sim import warm_cache

pytestmark = [
    pytest.mark.skipif(warm_cache.cache_dir() is None,
                       reason="numba is not available or disabled"),
    pytest.mark.skipif(not warm_cache.is_installed(),
                       reason="ghv_ros is imported from a source tree; the bootstrap warms the "
                              "installed package (run the tests with tools/test.sh or the venv's "
                              "pytest)"),
]


def _experiment_files() -> list[Path]:
    from ghv_ros.cli.main import _default_params  # the files `ghv launch` and `ghv sim` read

    return sorted((Path(_default_params()).parent / "experiments").glob("*.yaml"))


def _cache_files() -> dict[Path, tuple[int, int]]:
    root = warm_cache.cache_dir()
    return {p: (p.stat().st_size, p.stat().st_mtime_ns) for p in root.rglob("*") if p.is_file()}


def _kernels() -> dict[int, tuple]:
    """{id: (dispatcher, cache loads, compilations)} of every ghv_ros numba dispatcher."""
    from numba.core.dispatcher import Dispatcher

    out = {}
    for obj in gc.get_objects():
        if not isinstance(obj, Dispatcher):  # (getattr on any object may run its code: ctypes.CDLL)
            continue
        module = getattr(obj.py_func, "__module__", None) or ""
        if module.startswith("ghv_ros"):
            out[id(obj)] = (obj, sum(obj.stats.cache_hits.values()),
                            sum(obj.stats.cache_misses.values()))
    return out


def _name(disp) -> str:
    return f"{disp.py_func.__module__}.{disp.py_func.__qualname__}"


def _cache_file_prefix(disp) -> tuple[Path, str]:
    """The folder and the file-name prefix of a kernel's cache files (numba: module name,
    qualified name with ``<locals>`` as ``locals``, first line number)."""
    f = disp.py_func
    qualname = f.__qualname__.replace("<locals>", "locals")
    return (Path(disp.stats.cache_path),
            f"{f.__module__.rpartition('.')[2]}.{qualname}-{f.__code__.co_firstlineno}.")


def _assert_compiles_nothing(work, what: str) -> None:
    """``work()`` compiles no kernel in this process, and no cache file of a kernel this process
    has loaded is added or rewritten meanwhile (other test processes may use other kernels)."""
    files, kernels = _cache_files(), _kernels()
    work()
    after, kernels_after = _cache_files(), _kernels()
    compiled = {}
    for key, (disp, _, misses) in kernels_after.items():
        misses0 = kernels[key][2] if key in kernels else 0
        if misses > misses0:
            compiled[_name(disp)] = misses - misses0
    loaded = [d for d, hits, misses in kernels_after.values() if hits or misses]
    assert any(hits for _, hits, _ in kernels_after.values()), \
        f"no numba kernel was loaded from the disk cache in this process ({what})"
    prefixes = [_cache_file_prefix(d) for d in loaded]
    changed = sorted(str(p) for p, stamp in after.items() if files.get(p) != stamp
                     and any(p.parent == folder and p.name.startswith(prefix)
                             for folder, prefix in prefixes))
    assert not compiled and not changed, (
        f"{what} compiled numba kernels that tools/bootstrap.sh did not (ghv_ros/sim/"
        f"warm_cache.py should run them): compiled in this process {compiled}; cache files "
        f"added or rewritten: {changed}")


def test_every_experiment_file_is_covered_and_found():
    files = _experiment_files()
    assert len(files) >= 50, \
        f"only {len(files)} experiment files found: looking in the wrong place?"
    assert [f.name for f in files] == [f.name for f in warm_cache.experiment_files()]


@pytest.mark.parametrize("name", [f.name for f in _experiment_files()])
def test_a_short_in_process_run_of_an_experiment_compiles_nothing(name):
    path = next(f for f in _experiment_files() if f.name == name)
    _assert_compiles_nothing(lambda: warm_cache.fly_experiments([path]), f"ghv sim of {name}")


def test_the_f16_plant_node_component_compiles_nothing():
    def work():
        from ghv_ros.stages.f16_plant import F16PlantComponent, F16PlantConfig

        plant = F16PlantComponent(F16PlantConfig(vt_fps=750.0, altitude_ft=20_000.0, xcg=0.25))
        plant.set_command([0.0, 0.0, 0.0])
        plant.advance(10)

    _assert_compiles_nothing(work, "the F-16 plant component")


@pytest.mark.parametrize("estimator", warm_cache.MONTECARLO_ESTIMATORS)
def test_monte_carlo_episodes_compile_nothing(estimator):
    from ghv_ros.sim.montecarlo_episodes import run_e6_episode, run_e8_episode

    def work():
        run_e6_episode({"seed": 3, "tf_s": 0.1, "estimator": estimator})
        run_e8_episode({"seed": 3, "axis": "theta", "tf_s": 0.1, "estimator": estimator})

    _assert_compiles_nothing(work, f"Monte Carlo episodes with the {estimator} estimator")
