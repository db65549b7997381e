"""Optional just-in-time compilation of the plant kernels with numba.

The GHV truth plant evaluates 972 polynomial terms four times per RK4 step and must run at
least 500× faster than real time at a 1 kHz step (``benchmarks/bench_ghv_plant.py``). Plain
Python cannot do that (about 0.3 ms per derivative, i.e. ~1× real time); the same kernels
compiled by numba do (see the benchmark for the measured ratio). The kernels are therefore
written as plain, scalar, numba-compatible Python functions and decorated with :func:`njit`
from this module:

* if numba is importable (tested with numba 0.68.1) and the environment variable
  ``GHV_ROS_NO_NUMBA`` is not set to a non-empty value, they are compiled on first call;
* otherwise they run as ordinary Python, with identical results, only slower.

The uncompiled function of a compiled kernel stays reachable as ``kernel.py_func`` (numba's
attribute); :func:`python_version` returns it in both cases, so tests and benchmarks can
compare the two.
"""

from __future__ import annotations

import os
from typing import Callable, TypeVar

F = TypeVar("F", bound=Callable)

try:  # pragma: no cover - exercised by whichever environment runs the tests
    if os.environ.get("GHV_ROS_NO_NUMBA"):
        raise ImportError("numba disabled by GHV_ROS_NO_NUMBA")
    import numba as _numba

    NUMBA_AVAILABLE = True
    NUMBA_VERSION = _numba.__version__
except ImportError:  # pragma: no cover
    _numba = None
    NUMBA_AVAILABLE = False
    NUMBA_VERSION = None


_FASTMATH = ({"contract", "reassoc", "arcp"} if os.environ.get("GHV_ROS_FASTMATH")
             else False)


def njit(func: F) -> F:
    """Compile ``func`` with ``numba.njit(cache=True, fastmath=False)`` when available.

    ``fastmath`` stays off so the compiled kernels give the same IEEE results as the Python
    ones (up to floating-point reassociation that LLVM does not do without it).
    """
    if _numba is None:
        return func
    return _numba.njit(cache=True, fastmath=_FASTMATH)(func)


def python_version(func: Callable) -> Callable:
    """The pure-Python function behind a kernel (itself if it was not compiled)."""
    return getattr(func, "py_func", func)
