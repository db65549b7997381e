"""On-disk store of the level trims of the 6-DOF GHV (:func:`ghv_ros.models.ghv.trim.trim_level`).

Every node of a GHV graph that needs the trim (plant, reference, both NDI levels) and every
``ghv sim`` process solves the same least-squares problem at start-up, with the SciPy import and
the kernel loads it needs: a second or more of CPU per process, paid by every node of every
bring-up. A trim is a pure function of the flight condition, of the numbers the right-hand side
``ghv_rhs`` receives from the model (its parameter vector, its aerodynamic tables, the exogenous
force and moment at t = 0 and the unstart flag) and of the code that computes it, so it is
stored once and read back, bit for bit, by every later process.

The key (:func:`key`) is a SHA-256 of the model's arrays, the flight condition (exact doubles)
and the versions of Python, NumPy, SciPy and numba; the folder is named by the hash of every
source file under ``ghv_ros/models`` (``_jit.SOURCE_FINGERPRINT``, which also names numba's
cache). A change to any of them is another key or folder, so a stored trim is never used for
another model or code. A model that is not exactly a ``Ghv6Dof`` (a subclass may change
``derivatives``) has no key and is always solved. Files live in ``$XDG_CACHE_HOME/ghv_ros_trim/<fingerprint>/`` (default
``~/.cache``); they are written atomically; one that cannot be read is solved again and
replaced. ``GHV_ROS_NO_TRIM_CACHE`` set to a non-empty value turns the store off.
"""

from __future__ import annotations

import hashlib
import os
import sys
import tempfile
from importlib import metadata
from pathlib import Path

import numpy as np

#: The arrays of a stored trim (``GhvTrim`` fields), and its scalars.
_ARRAYS = ("x", "u", "residual")
_SCALARS = ("mach", "h_ft")


def enabled() -> bool:
    return not os.environ.get("GHV_ROS_NO_TRIM_CACHE")


def folder() -> Path:
    """Where the trims of this source version are stored."""
    from ghv_ros.models._jit import SOURCE_FINGERPRINT

    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "ghv_ros_trim" / SOURCE_FINGERPRINT


def _version(dist: str) -> str:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "absent"


def key(mach: float, h_ft: float, model) -> str | None:
    """The store key of the trim of ``model`` at ``mach``, ``h_ft`` (hex), or None when the
    model is not a plain ``Ghv6Dof``."""
    from ghv_ros.models._jit import NUMBA_AVAILABLE
    from ghv_ros.models.ghv.six_dof import Ghv6Dof

    if type(model) is not Ghv6Dof:
        return None
    h = hashlib.sha256()
    for text in (sys.version, np.__version__, _version("scipy"),
                 _version("numba") if NUMBA_AVAILABLE else "no numba"):
        h.update(text.encode() + b"\0")
    for array in (*model.defining_arrays(0.0), np.array([float(mach), float(h_ft)])):
        a = np.ascontiguousarray(array)
        h.update(str(a.dtype).encode() + str(a.shape).encode() + a.tobytes())
    return h.hexdigest()


def load(k: str):
    """The stored ``GhvTrim`` of key ``k``, or None (absent or unreadable)."""
    from ghv_ros.models.ghv.trim import GhvTrim

    path = folder() / f"{k}.npz"
    try:
        with np.load(path, allow_pickle=False) as f:
            arrays = {n: f[n].copy() for n in _ARRAYS}
            scalars = {n: float(f[n]) for n in _SCALARS}
    except (OSError, KeyError, ValueError):
        return None
    return GhvTrim(**arrays, **scalars)


def store(k: str, trim) -> None:
    """Write ``trim`` under key ``k`` (atomically); a store that cannot be written is skipped:
    the next process solves the trim again."""
    target = folder()
    tmp = None
    try:
        target.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=target, suffix=".tmp")
        with os.fdopen(fd, "wb") as f:
            np.savez(f, **{n: getattr(trim, n) for n in _ARRAYS + _SCALARS})
        os.replace(tmp, target / f"{k}.npz")
        tmp = None
    except OSError:
        pass
    finally:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
