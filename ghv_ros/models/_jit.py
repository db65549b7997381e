"""Optional just-in-time compilation of the plant kernels with numba.

The GHV truth plant evaluates 973 polynomial terms four times per RK4 step and must run at
least 500× faster than real time at a 1 kHz step (``benchmarks/bench_ghv_plant.py``). Plain
Python cannot do that (about 0.1 ms per derivative: ~2× real time, measured); the same
kernels compiled by numba run the plant alone at ~600× (the benchmark prints the ratios). The kernels are therefore
written as plain, scalar, numba-compatible Python functions and decorated with :func:`njit`
from this module:

* if numba is importable (tested with numba 0.68.1) and the environment variable
  ``GHV_ROS_NO_NUMBA`` is not set to a non-empty value, they are compiled on first call;
* otherwise they run as ordinary Python, with identical results, only slower.

Compiled code is cached on disk (``numba`` ``cache=True``) in
``$XDG_CACHE_HOME/ghv_ros_numba/<hash of the model sources>`` unless ``NUMBA_CACHE_DIR`` is
set, so a process pays the compilation (about 25-30 s for the whole GHV plant on this
2-core machine) only once per source version; later imports load it in under a second.

The uncompiled function of a compiled kernel stays reachable as ``kernel.py_func`` (numba's
attribute); :func:`python_version` returns it in both cases, so tests and benchmarks can
compare the two.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path
from typing import Callable, TypeVar

F = TypeVar("F", bound=Callable)


def _source_fingerprint() -> str:
    """Hash of every kernel source file under ``ghv_ros/models``.

    numba's on-disk cache only checks the timestamp of the file that defines a function,
    not of the kernels it calls in other modules (``six_dof.ghv_rhs`` calls ``aero`` and
    ``atmosphere`` kernels), so an edit there could leave a stale compiled caller. Keying
    the cache folder on a hash of all model sources makes any edit start a fresh cache.
    """
    h = hashlib.sha256()
    for path in sorted(Path(__file__).resolve().parent.rglob("*.py")):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


#: :func:`_source_fingerprint` of this ghv_ros (it names numba's cache and the trim store's).
SOURCE_FINGERPRINT = _source_fingerprint()

try:  # pragma: no cover - exercised by whichever environment runs the tests
    if os.environ.get("GHV_ROS_NO_NUMBA"):
        raise ImportError("numba disabled by GHV_ROS_NO_NUMBA")
    import numba as _numba

    NUMBA_AVAILABLE = True
    NUMBA_VERSION = _numba.__version__
    if not os.environ.get("NUMBA_CACHE_DIR"):
        _base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
        _numba.config.CACHE_DIR = str(_base / "ghv_ros_numba" / SOURCE_FINGERPRINT)
except ImportError:  # pragma: no cover
    _numba = None
    NUMBA_AVAILABLE = False
    NUMBA_VERSION = None


def njit(func: F) -> F:
    """Compile ``func`` with ``numba.njit(cache=True, fastmath=False)`` when available.

    ``fastmath`` stays off so the compiled kernels give the same IEEE results as the Python
    ones (up to floating-point reassociation that LLVM does not do without it).
    """
    if _numba is None:
        return func
    return _numba.njit(cache=True, fastmath=False)(func)


def njit_inline(func: F) -> F:
    """As :func:`njit`, and inlined into its compiled callers at numba-IR level.

    For the small helpers called many times per right-hand side (dot products, power
    tables): inlining lets the compiler drop the per-call argument packing and reference
    counting of the array arguments.
    """
    if _numba is None:
        return func
    return _numba.njit(cache=True, fastmath=False, inline="always")(func)


def python_version(func: Callable) -> Callable:
    """The pure-Python function behind a kernel (itself if it was not compiled)."""
    return getattr(func, "py_func", func)
