"""The node processes of a running `ghv launch` and their resident memory / CPU (psutil);
shared by the soak run and the graph benchmark."""

from __future__ import annotations

import os

import psutil

NODE_NAMES = ("plant", "sensors", "estimator", "position_ndi", "velocity_ndi", "unstart_monitor",
              "reference", "recorder")


def _node_of(proc: psutil.Process) -> str | None:
    try:
        argv = proc.cmdline()
    except (psutil.NoSuchProcess, psutil.AccessDenied):
        return None
    # The launcher starts each node by its executable name (a console script on PATH).
    for arg in argv[:2]:
        name = os.path.basename(arg)
        if name in NODE_NAMES:
            return name
    return None



def sample(launcher_pid: int) -> dict[str, tuple[float, float]]:
    """{node: (RSS MB, CPU seconds so far)} of the launcher's node processes."""
    out = {}
    try:
        children = psutil.Process(launcher_pid).children(recursive=True)
    except psutil.NoSuchProcess:
        return out
    for child in children:
        name = _node_of(child)
        if name:
            try:
                t = child.cpu_times()
                out[name] = (child.memory_info().rss / 2**20, t.user + t.system)
            except psutil.NoSuchProcess:
                pass
    return out
