"""After tools/bootstrap.sh, what the nodes and ``ghv sim`` run compiles no numba kernel.

The bootstrap compiles the kernels into the cache that the *installed* ghv_ros reads
(``ghv_ros/sim/warm_cache.py``; numba keys a kernel's cache folder on its source file's
directory, so the source tree has another one). tools/test.sh runs the ``pytest`` console
script, which keeps the repository off sys.path: this process imports the installed package, as
the node executables do. Here, in process, short runs of every installed experiment file (the
components of every node, as ``ghv sim`` builds them), the F-16 plant node's component and the
Monte Carlo episodes must take every kernel from that cache: numba's statistics count no
compilation in this process, and no file of the cache directory is added or rewritten.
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


def _cache_files() -> dict[str, tuple[int, int]]:
    root = warm_cache.cache_dir()
    return {str(p.relative_to(root)): (p.stat().st_size, p.stat().st_mtime_ns)
            for p in root.rglob("*") if p.is_file()}


def _compilations() -> dict[str, int]:
    """{kernel: compilations in this process} of every ghv_ros numba dispatcher (cache misses)."""
    from numba.core.dispatcher import Dispatcher

    out = {}
    for obj in gc.get_objects():
        module = getattr(getattr(obj, "py_func", None), "__module__", None) or ""
        if isinstance(obj, Dispatcher) and module.startswith("ghv_ros"):
            name = f"{obj.py_func.__module__}.{obj.py_func.__qualname__}"
            out[name] = out.get(name, 0) + sum(obj.stats.cache_misses.values())
    return out


def _assert_compiles_nothing(work, what: str) -> None:
    files, compiled = _cache_files(), _compilations()
    work()
    after, compiled_after = _cache_files(), _compilations()
    new = {k: n - compiled.get(k, 0) for k, n in compiled_after.items() if n > compiled.get(k, 0)}
    added = sorted(set(after) - set(files))
    rewritten = sorted(k for k in files if k in after and after[k] != files[k])
    assert not new and not added and not rewritten, (
        f"{what} compiled numba kernels that tools/bootstrap.sh did not "
        f"(ghv_ros/sim/warm_cache.py should run them): compiled in this process {new}; files "
        f"added to "
        f"{warm_cache.cache_dir()}: {added}; rewritten: {rewritten}")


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
        from ghv_ros.components.f16_plant import F16PlantComponent, F16PlantConfig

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
