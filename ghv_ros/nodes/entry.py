"""Entry points of the node executables (the console scripts ``plant``, ``sensors``, ...).

A node's modules take seconds to import (rclpy, numpy, numba, its models). Ctrl-C in a terminal
signals the launcher and every node at once, often while they still import: Python would then
print a ``KeyboardInterrupt`` traceback per node. This module is imported first and takes
SIGINT/SIGTERM from then on (a SIGINT that came during Python's own start-up, held back by the
launcher, too): a signal before the node's run loop has its own handlers
(``runtime.run``) ends the process at once, with one line and exit status 0, as a signal
during the run does. ``from ghv_ros.nodes.entry import plant`` gives ``ghv_ros.nodes.plant.main``.
"""

from __future__ import annotations

import importlib
import os
import signal


def _stop_before_start(signum, _frame) -> None:
    # No DDS participant exists yet (runtime.run replaces this handler before rclpy.init).
    os.write(2, f"[{_name}] stopped by {signal.Signals(signum).name} while starting\n".encode())
    os._exit(0)


_name = "ghv_ros"
for _sig in (signal.SIGINT, signal.SIGTERM):
    signal.signal(_sig, _stop_before_start)


def __getattr__(name: str):
    """The ``main`` of the node module ``name`` (imported when called)."""
    if name.startswith("_"):
        raise AttributeError(name)

    def main() -> int:
        global _name
        _name = name
        # The launcher starts a node with SIGINT blocked (Python's own start-up cannot take one
        # quietly): a Ctrl-C that came meanwhile is pending and arrives here, at the handler.
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
        return importlib.import_module(f"ghv_ros.nodes.{name}").main()

    return main
